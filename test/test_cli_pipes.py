"""A closed stdout (``wheelclimb-sim geometry --json | head``) ends every command-line tool
quietly: exit code 141 (a shell's for SIGPIPE), nothing on stderr (wheelclimb_sim.subcommands)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

pytest.importorskip("ament_index_python", reason="system tests need the built workspace")

pytestmark = pytest.mark.ros

BAG = Path(__file__).resolve().parents[1] / "bags" / "rig_b_marginal"
INFO = ["info", str(BAG), "--json"]
#: (package, tool, arguments, PYTHONUNBUFFERED): buffered, the closed pipe shows at the tool's
#: last flush; unbuffered, at its first write (argparse's --help output is flushed at the end).
CASES = [
    ("wheelclimb_sim", "wheelclimb-sim", ["geometry", "--json"], ""),
    ("wheelclimb_diag", "wheelclimb-diag", ["detect", "--bag", str(BAG), "--json"], ""),
    ("wheelclimb_bag", "wheelclimb-bag", INFO, ""),
    ("wheelclimb_bag", "wheelclimb-bag", INFO, "1"),
    ("wheelclimb_campaign", "wheelclimb-campaign", ["--help"], ""),
]


@pytest.mark.parametrize(
    ("package", "name", "arguments", "unbuffered"),
    CASES,
    ids=[f"{c[1]}-{c[2][0]}{'-unbuffered' if c[3] else ''}" for c in CASES],
)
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
    assert code == 141


def test_an_open_pipe_still_gets_the_whole_output(executable, ros_env):
    result = subprocess.run(
        [executable("wheelclimb_bag", "wheelclimb-bag"), *INFO],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.rstrip().endswith("}")
