"""The docs' shell examples run as written (tools/doc_blocks.py says how they are marked).

Every ``sh`` block of README.md and the pages it links is marked; each ``run`` block runs in a
temporary directory that has ``env.sh`` (sourcing the repository's) and ``bags/`` (the
repository's), under bash with ``set -e -o pipefail`` (every command must succeed, not just the
last), on this test session's ROS_DOMAIN_ID, loopback only; its ``check`` lines test what the
text promises.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from doc_blocks import Block, doc_pages, parse_marker, script, sh_blocks
from regenerate_docs import campaigns_text, compare_pages, speed_text

ROOT = Path(__file__).resolve().parents[1]
BLOCK_TIMEOUT_S = 300.0


def all_blocks() -> list[Block]:
    return [b for page in doc_pages(ROOT) for b in sh_blocks(page, (ROOT / page).read_text())]


def test_every_sh_block_of_the_docs_is_marked_run_or_skip_with_a_reason():
    blocks = all_blocks()
    assert len(blocks) >= 8  # README's and campaign.md's, as of issue 21
    unmarked = [b.name for b in blocks if b.marker is None]
    assert unmarked == [], "add <!-- doc-test: run --> or <!-- doc-test: skip: REASON -->"
    for block in blocks:
        if block.marker.action == "run":
            script(block)  # every replace target is in its block
    checks = [c for b in blocks if b.marker.action == "run" for c in b.marker.check]
    assert any("--check-study" in c for c in checks)  # the study page is compared on each run


def test_the_pages_are_readme_and_its_links():
    pages = {str(p) for p in doc_pages(ROOT)}
    assert {"README.md", "bags/README.md", "src/wheelclimb_diag/docs/study/README.md"} <= pages
    assert "src/wheelclimb_campaign/docs/campaign.md" in pages


def test_marker_parsing_and_its_errors():
    marker = parse_marker(
        "<!-- doc-test: run\ngiven: touch a\nreplace: --n 100 => --n 2\ncheck: test -f b\n-->"
    )
    assert marker.given == ("touch a",)
    assert marker.replace == (("--n 100", "--n 2"),)
    assert marker.check == ("test -f b",)
    assert parse_marker("<!-- doc-test: skip: needs a rig -->").reason == "needs a rig"
    for bad in (
        "<!-- doc-test: skip -->",  # no reason
        "<!-- doc-test: maybe -->",
        "<!-- doc-test: run\nrun: x\n-->",
        "<!-- doc-test: run\nreplace: a -> b\n-->",
    ):
        with pytest.raises(ValueError):
            parse_marker(bad)


def test_an_unmarked_block_and_a_missing_replace_target_are_found():
    page = (
        "text\n\n```sh\necho hi\n```\n<!-- doc-test: run\nreplace: bye => x\n-->\n```sh\nls\n```\n"
    )
    first, second = sh_blocks(Path("p.md"), page)
    assert (first.marker, first.line) == (None, 3)
    with pytest.raises(ValueError, match="'bye' is not in the block"):
        script(second)


def test_a_fresh_page_agrees_within_the_tolerance_and_differs_beyond_it():
    record = "Made by x in 22 s.\n\n| PEAK | 88.0 % | 0.5059 |\n![f](f.png)\n"
    assert compare_pages("Made by y in 40 s.\n| PEAK | 88.0 % | 0.5060 |\n", record) is None
    assert "0.5079" in compare_pages("Made by x.\n| PEAK | 88.0 % | 0.5079 |\n", record)
    assert "differs" in compare_pages("Made by x.\n| TAT | 88.0 % | 0.5059 |\n", record)
    assert "lines" in compare_pages("Made by x.\n", record)


def run_blocks() -> list[Block]:
    return [b for b in all_blocks() if b.marker is not None and b.marker.action == "run"]


@pytest.mark.ros
@pytest.mark.parametrize("block", run_blocks(), ids=lambda b: b.name)
def test_the_block_runs_as_written(block, tmp_path, ros_env):
    (tmp_path / "env.sh").write_text(f'. "{ROOT}/env.sh"\n')
    (tmp_path / "bags").symlink_to(ROOT / "bags")
    text = f"set -e -o pipefail\n. ./env.sh\nROOT={ROOT}\n{script(block)}"
    result = subprocess.run(
        ["bash", "-c", text],
        cwd=tmp_path,
        env={**ros_env, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"},
        capture_output=True,
        text=True,
        timeout=BLOCK_TIMEOUT_S,
    )
    assert result.returncode == 0, f"{block.name}:\n{text}\n{result.stdout[-3000:]}{result.stderr}"


def test_the_generated_speed_line_reads_the_benchmark_s_own_columns():
    # A real output of bench_simulate.py 50 (24 Dec 2026, load average ~7).
    output = (ROOT / "test/data/bench_simulate_output.txt").read_text()
    line = speed_text(output, (6.6, 7.7))
    assert "0.96 times the rigid one's real-time factor on the rig" in line  # 25.8 / 27.0
    assert "0.38 times at full scale" in line  # 13.0 / 34.6
    assert "8443 against 3151 on the rig, 10657 against 3937 at full scale" in line
    assert "3.9x as fast as scipy's solve_ivp" in line and "(rigid: 5.4x)" in line
    assert "ensemble (simulate_ensemble) 1.3x" in line  # 9.2 / 7.0 run-s per wall s
    assert "load average 6.6 to 7.7" in line


def test_the_generated_campaign_table_is_the_command_s_own():
    output = (
        "simulator: wheelclimb_sim at 4d5b029 2026-12-24 a long subject\n"
        "6 campaigns, speeds 2 3 m/s, 67 s; reports in /tmp/x\n\n| campaign | stopped |\n"
        "|---|---|\n| yaw +0 deg | - |\n\ncampaigns that reached a complete derailment: 0 of 6\n"
    )
    text = campaigns_text(output)
    assert "on wheelclimb_sim at 4d5b029 2026-12-24:" in text
    assert "| yaw +0 deg | - |" in text and text.endswith("0 of 6")
    assert "subject" not in text and "67 s" not in text
