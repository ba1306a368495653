"""A closed stdout (``wheelclimb-sim geometry --json | head``) ends every command-line tool
quietly: exit code 141 (a shell's for SIGPIPE), nothing on stderr (wheelclimb_sim.subcommands)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

pytest.importorskip("ament_index_python", reason="system tests need the built workspace")

pytestmark = pytest.mark.ros

BAG = Path(__file__).resolve().parents[1] / "bags" / "rig_b_marginal"
COMMANDS = [
    ("wheelclimb_sim", "wheelclimb-sim", ["geometry", "--json"]),
    ("wheelclimb_diag", "wheelclimb-diag", ["detect", "--bag", str(BAG), "--json"]),
    ("wheelclimb_bag", "wheelclimb-bag", ["info", str(BAG), "--json"]),
    ("wheelclimb_campaign", "wheelclimb-campaign", ["--help"]),  # argparse's own output
]
#: argparse's help ignores a failed write itself (exit 0); the closed pipe then shows at the
#: tool's last flush only when stdout is buffered (exit 141).
HELP_CODES = {"": 141, "1": 0}


@pytest.mark.parametrize("unbuffered", ["", "1"], ids=["buffered", "unbuffered"])
@pytest.mark.parametrize(("package", "name", "arguments"), COMMANDS, ids=[c[1] for c in COMMANDS])
def test_a_closed_pipe_ends_the_tool_quietly(
    executable, ros_env, package, name, arguments, unbuffered
):
    env = {**ros_env, "PYTHONUNBUFFERED": unbuffered}
    process = subprocess.Popen(
        [executable(package, name), *arguments],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    process.stdout.close()  # before the tool writes its first byte: every write meets EPIPE
    try:
        stderr = process.stderr.read()
        code = process.wait(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
    assert stderr == ""
    assert code == (HELP_CODES[unbuffered] if arguments == ["--help"] else 141)


def test_an_open_pipe_still_gets_the_whole_output(executable, ros_env):
    result = subprocess.run(
        [executable("wheelclimb_bag", "wheelclimb-bag"), "info", str(BAG), "--json"],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.rstrip().endswith("}")
