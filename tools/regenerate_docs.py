"""``make docs``: regenerate every generated figure the docs state, in one command.

Writes, from the tree as it is (seeded runs; run from the repository root after ``. ./env.sh``):

- study: ``wheelclimb-diag study --out src/wheelclimb_diag/docs/study`` (the committed study
  page and its figures; seeded, so a fresh run gives the same page: README's tools block runs
  it on every ``make test`` and compares it with the committed page, :func:`compare_pages`);
- campaigns: ``python src/wheelclimb_campaign/benchmarks/campaigns.py``'s table, between the
  ``generated`` markers of campaign.md (real-time nodes: not compared by a test);
- speed: ``python src/wheelclimb_sim/benchmarks/bench_simulate.py``'s one-run ratios, between
  the ``generated`` markers of README.md (timings on a shared machine: not compared by a test).

``--only study|campaigns|speed`` regenerates one part; ``--check-study PAGE`` compares a fresh
study page with the committed one and exits 1 naming the first difference.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY_DIR = ROOT / "src/wheelclimb_diag/docs/study"
STUDY_PAGE = STUDY_DIR / "README.md"
CAMPAIGN_PAGE = ROOT / "src/wheelclimb_campaign/docs/campaign.md"
README = ROOT / "README.md"
#: Numbers on the pages are printed to 3-4 significant digits; a fresh seeded run on another
#: machine may round a last digit the other way (floating point), so numbers agree within this
#: relative tolerance and all other text exactly.
RELATIVE_TOLERANCE = 2e-3
NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def compared_lines(text: str) -> list[str]:
    """The lines of a study page that a fresh run must reproduce: all but the provenance line
    ("Made by ... in N s. Simulator: commit ...") and the figures."""
    return [
        line
        for line in text.splitlines()
        if line.strip() and not line.startswith("Made by") and not line.startswith("![")
    ]


def compare_pages(fresh: str, record: str) -> str | None:
    """None when the pages agree (numbers within :data:`RELATIVE_TOLERANCE`), else the first
    difference."""
    fresh_lines, record_lines = compared_lines(fresh), compared_lines(record)
    if len(fresh_lines) != len(record_lines):
        return f"{len(fresh_lines)} lines against the record's {len(record_lines)}"
    for number, (got, want) in enumerate(zip(fresh_lines, record_lines, strict=True), 1):
        if NUMBER.sub("#", got) != NUMBER.sub("#", want):
            return f"line {number} differs:\n  fresh:  {got}\n  record: {want}"
        for a, b in zip(NUMBER.findall(got), NUMBER.findall(want), strict=True):
            if abs(float(a) - float(b)) > RELATIVE_TOLERANCE * max(abs(float(b)), 1e-12):
                return f"line {number}: {a} against the record's {b}:\n  {got}"
    return None


def check_study(page: Path) -> int:
    """Compare a fresh study page with the committed one; 0 when they agree."""
    difference = compare_pages(page.read_text(), STUDY_PAGE.read_text())
    if difference is not None:
        print(f"{page} against {STUDY_PAGE}: {difference}\n(make docs)", file=sys.stderr)
        return 1
    print(f"{page} agrees with {STUDY_PAGE.relative_to(ROOT)}")
    return 0


def run(command: list[str]) -> str:
    print("$", " ".join(command), file=sys.stderr, flush=True)
    return subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.PIPE, text=True).stdout


def regenerate_study() -> None:
    run(["wheelclimb-diag", "study", "--out", str(STUDY_DIR.relative_to(ROOT))])


def replace_generated(page: Path, name: str, text: str) -> None:
    """Put ``text`` between ``<!-- generated: NAME -->`` and ``<!-- end generated: NAME -->``."""
    start, end = f"<!-- generated: {name} -->", f"<!-- end generated: {name} -->"
    content = page.read_text()
    if content.count(start) != 1 or content.count(end) != 1:
        raise SystemExit(f"{page}: needs one {start} ... {end} pair")
    head, rest = content.split(start)
    _, tail = rest.split(end)
    page.write_text(f"{head}{start}\n{text.strip()}\n{end}{tail}")


def campaigns_text(output: str) -> str:
    """The generated part of campaign.md from ``campaigns.py``'s output: its table, its count
    of complete derailments and the simulator's commit."""
    lines = output.splitlines()
    model = next(line for line in lines if line.startswith("simulator:"))
    model = " ".join(model.split()[1:5])  # "wheelclimb_sim at <commit> <date>": not its subject
    table = [line for line in lines if line.startswith("|")]
    summary = [line for line in lines if line.startswith("campaigns that")]
    command = "`python src/wheelclimb_campaign/benchmarks/campaigns.py`"
    return "\n".join([f"Printed by {command} (`make docs`) on {model}:", "", *table, "", *summary])


def regenerate_campaigns() -> None:
    output = run([sys.executable, "src/wheelclimb_campaign/benchmarks/campaigns.py"])
    replace_generated(CAMPAIGN_PAGE, "campaigns", campaigns_text(output))


def speed_text(output: str, load: tuple[float, float]) -> str:
    """README's speed line from ``bench_simulate.py``'s output: ratios of figures measured in
    the same run (elastic against rigid, against solve_ivp, ensemble against sequential) and the
    right-hand-side evaluations (deterministic), with the load average before and after."""
    factor, evaluations, speed_up, rate = {}, {}, [], {}
    for line in output.splitlines():
        one = re.match(r"\s+(full|rig) .*, (elastic|rigid)\s+\S+\s+(\S+)\s+\S+\s+(\d+)", line)
        if one:
            factor[one.group(1), one.group(2)] = float(one.group(3))
            evaluations[one.group(1), one.group(2)] = int(one.group(4))
        speed_up += [float(x) for x in re.findall(r"speed-up ([\d.]+)x", line)]
        ensemble = re.match(
            r"\s+(elastic|rigid) (simulate_ensemble|sequential)( simulate)?\s+\S+\s+(\S+)", line
        )
        if ensemble:
            rate[ensemble.group(1), ensemble.group(2)] = float(ensemble.group(4))

    def ratio(scale: str) -> str:
        return f"{factor[scale, 'elastic'] / factor[scale, 'rigid']:.2f}"

    def gain(model: str) -> str:
        return f"{rate[model, 'simulate_ensemble'] / rate[model, 'sequential']:.1f}x"

    return (
        f"- Speed: one warm elastic run goes at {ratio('rig')} times the rigid one's real-time"
        f" factor on the rig and {ratio('full')} times at full scale (right-hand-side"
        f" evaluations per simulated second, which do not depend on the machine:"
        f" {evaluations['rig', 'elastic']} against {evaluations['rig', 'rigid']} on the rig,"
        f" {evaluations['full', 'elastic']} against {evaluations['full', 'rigid']} at full"
        f" scale); at full scale it is {speed_up[0]:.1f}x as fast as scipy's solve_ivp (RK45) on"
        f" the same right-hand side (rigid: {speed_up[1]:.1f}x), and an ensemble"
        f" (simulate_ensemble) {gain('elastic')} as fast as the same runs one by one (rigid:"
        f" {gain('rigid')}). All from one run of"
        " `python src/wheelclimb_sim/benchmarks/bench_simulate.py 50` (`make docs`) at load"
        f" average {load[0]:.1f} to {load[1]:.1f} on the shared 2-core machine; the absolute"
        " real-time factors it prints move with that load (validation.md, Speed)."
    )


def regenerate_speed() -> None:
    before = os.getloadavg()[0]
    output = run([sys.executable, "src/wheelclimb_sim/benchmarks/bench_simulate.py", "50"])
    (ROOT / "log").mkdir(exist_ok=True)
    (ROOT / "log/bench_simulate.txt").write_text(output)
    text = speed_text(output, (before, os.getloadavg()[0]))
    replace_generated(README, "speed", textwrap.fill(text, 100, subsequent_indent="  "))


PARTS = {"study": regenerate_study, "campaigns": regenerate_campaigns, "speed": regenerate_speed}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=sorted(PARTS), help="regenerate one part")
    parser.add_argument("--check-study", type=Path, metavar="PAGE", help="compare a fresh page")
    args = parser.parse_args()
    if args.check_study is not None:
        return check_study(args.check_study)
    if shutil.which("wheelclimb-diag") is None:
        raise SystemExit("regenerate_docs: run after `. ./env.sh`")
    for name in [args.only] if args.only else PARTS:
        PARTS[name]()
    return 0


if __name__ == "__main__":
    sys.exit(main())
