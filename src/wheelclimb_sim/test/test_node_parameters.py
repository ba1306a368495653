"""One parameter table per node: --help from it before rclpy, defaults and ranges shown."""

from __future__ import annotations

import pytest
from wheelclimb_sim.node_parameters import (
    ParameterSpec,
    exit_if_help,
    format_default,
    parameters_text,
)

SPECS = (
    ParameterSpec("real_time_factor", 1.0, "pace [-]", (0.0, 100.0)),
    ParameterSpec("noise_seed", 0, "seed", (0, 2**31 - 1, 1)),
    ParameterSpec("frame_id", "", "frame", read_only=True),
    ParameterSpec("publish_clock", True, "clock"),
)


@pytest.mark.parametrize("flag", ["-h", "--help"])
def test_help_flag_prints_defaults_and_exits_0(capsys, flag):
    with pytest.raises(SystemExit) as stop:
        exit_if_help(["rig_node", flag], "rig_node", "The rig.", SPECS)
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert "usage: rig_node" in out and "The rig." in out
    assert "real_time_factor  1.0 [0..100]  pace [-]" in out
    assert "noise_seed        0 [0..2147483647]  seed" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["rig_node"],
        ["rig_node", "--ros-args", "-p", "real_time_factor:=2.0"],
        ["rig_node", "--ros-args", "-r", "__node:=-h"],  # a ROS argument, not a help flag
    ],
)
def test_no_help_flag_before_ros_args_returns(argv):
    assert exit_if_help(argv, "rig_node", "The rig.", SPECS) is None


def test_defaults_are_written_as_ros_arguments_take_them():
    written = [format_default(v) for v in (True, False, "", [2.0, 3.0], 0.5)]
    assert written == ["true", "false", "''", "[2.0, 3.0]", "0.5"]


def test_read_only_parameters_say_so():
    assert "frame_id          ''  frame (read at start)" in parameters_text(SPECS)
