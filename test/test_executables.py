"""Every node and tool resolves the way `ros2 run` finds it, and answers --help with defaults."""

from __future__ import annotations

import subprocess
import time

import pytest

pytest.importorskip("ament_index_python", reason="system tests need the built workspace")

pytestmark = pytest.mark.ros

TOOLS = [
    ("wheelclimb_sim", "wheelclimb-sim"),
    ("wheelclimb_diag", "wheelclimb-diag"),
    ("wheelclimb_campaign", "wheelclimb-campaign"),
    ("wheelclimb_bag", "wheelclimb-bag"),
    ("wheelclimb_sim", "wheelclimb-rig"),
]
# Each executable, a help flag, and a default its help must show (a subcommand's for the tools).
HELP_CASES = [
    ("wheelclimb_sim", "rig_node", [], "real_time_factor            1.0 [0..100]"),
    ("wheelclimb_diag", "diagnostics_node", [], "stale_timeout_s        0.5"),
    ("wheelclimb_diag", "criteria_node", [], "tnp_percent           50.0"),
    ("wheelclimb_campaign", "campaign", [], "out_dir                campaign_report"),
    ("wheelclimb_bag", "bag_player", [], "rate                        1.0"),
    ("wheelclimb_view", "live_view", [], "port                8765"),
    ("wheelclimb_sim", "wheelclimb-sim", ["simulate"], "(default: 0.6)"),
    ("wheelclimb_diag", "wheelclimb-diag", ["detect"], "(default: y)"),
    ("wheelclimb_campaign", "wheelclimb-campaign", ["run"], "(default: scale_rig)"),
    ("wheelclimb_bag", "wheelclimb-bag", ["import-csv"], "(default: t_s)"),
    ("wheelclimb_sim", "wheelclimb-rig", ["run"], "(default: 5.0)"),
]
#: A node asked for help answers before rclpy starts; 20 s leaves a loaded machine's two
#: interpreter starts (ros2-from-pypi.md) far behind, a node left spinning is caught by it.
HELP_TIMEOUT_S = 20.0


@pytest.mark.parametrize(("package", "name"), TOOLS)
def test_tool_resolves_and_prints_help(executable, ros_env, package, name):
    result = subprocess.run(
        [executable(package, name), "--help"],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    assert name in result.stdout


@pytest.mark.parametrize(("package", "name", "command", "default"), HELP_CASES)
def test_help_shows_defaults_and_exits(executable, ros_env, package, name, command, default):
    """--help (-h: node_parameters' unit tests) answers with a default and exits 0."""
    start = time.monotonic()
    result = subprocess.run(
        [executable(package, name), *command, "--help"],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=HELP_TIMEOUT_S,
    )
    print(f"{name} --help: {time.monotonic() - start:.2f} s")
    assert result.returncode == 0, result.stderr
    # The columns widen with the longest parameter name: compare with white space folded.
    assert " ".join(default.split()) in " ".join(result.stdout.split()), result.stdout


def test_unknown_executable_is_a_clear_error(executable):
    with pytest.raises(FileNotFoundError, match="no executable"):
        executable("wheelclimb_sim", "no_such_node")
