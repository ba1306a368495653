"""wheelclimb-rig's pure part: options to StartRun fields, the response to a summary."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import pytest
import wheelclimb_sim.rig_cli as rig_cli
from wheelclimb_sim.rig.messages import status_message, status_run_id
from wheelclimb_sim.rig.start_run import (
    format_summary,
    request_fields,
    run_summary,
    shell_run_id,
    stop_decision,
)
from wheelclimb_sim.rig_cli import run as run_command
from wheelclimb_sim.subcommands import build_parser


def parse(*argv: str):
    return build_parser(rig_cli, "wheelclimb-rig", "test").parse_args(["run", *argv])


def test_options_map_to_the_request_fields_in_si():
    options = "--force-n 50 --hold-s 0.1 --speed-mps 3 --yaw-deg -3 --misalignment-mm 2 "
    options += "--misalignment-length-m 1.5 --input ramp --process C --params full_scale "
    fields = request_fields(parse(*options.split(), "--run-id", "r7", "--duration-s", "2"))
    assert fields == {
        "parameter_set": "full_scale",
        "run_id": "r7",
        "process": "C",
        "forward_speed_mps": 3.0,
        "yaw_angle_of_attack_rad": pytest.approx(math.radians(-3.0), rel=1e-15),
        "input_shape": "ramp",
        "force_amplitude_n": 50.0,
        "force_rise_s": 0.0,
        "force_hold_s": 0.1,
        "force_release_s": 0.0,
        "track_misalignment_m": pytest.approx(2e-3, rel=1e-15),
        "track_misalignment_length_m": 1.5,
        "duration_s": 2.0,
    }


def test_defaults_leave_the_choices_to_the_rig():
    """Empty set and run id, speed and duration 0: the rig's own (StartRun.srv)."""
    fields = request_fields(parse())
    assert (fields["parameter_set"], fields["run_id"]) == ("", "")
    assert fields["forward_speed_mps"] == fields["duration_s"] == 0.0
    assert (fields["process"], fields["input_shape"], fields["force_hold_s"]) == ("B", "pulse", 0.1)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("--force-n", "-1"), "--force-n must be >= 0"),
        (("--duration-s", "nan"), "--duration-s must be finite"),
        (("--speed-mps", "inf"), "--speed-mps must be finite"),
        (("--hold-s", "-0.1"), "--hold-s must be >= 0"),
    ],
)
def test_bad_values_are_refused_with_the_option_named(argv, message):
    with pytest.raises(ValueError, match=message):
        request_fields(parse(*argv))


def test_negative_yaw_and_misalignment_are_values_not_errors():
    fields = request_fields(parse("--yaw-deg", "-3", "--misalignment-mm", "-2"))
    assert fields["track_misalignment_m"] == pytest.approx(-2e-3, rel=1e-15)


def _response(**overrides):
    stamp = SimpleNamespace
    fields = {
        "success": True,
        "message": "run run-0002: marginal, 401 of 401 samples published",
        "run_id": "run-0002",
        "outcome": 2,
        "max_flange_climb_m": 0.0037,
        "peak_wheel_lv": 2.3,
        "samples_published": 401,
        "first_sample_stamp": stamp(sec=1, nanosec=500_000_000),
        "last_sample_stamp": stamp(sec=2, nanosec=500_000_001),
    }
    return SimpleNamespace(**(fields | overrides))


def test_summary_gives_truth_stamps_and_samples():
    summary = run_summary(_response())
    assert summary["truth"] == "marginal"  # OUTCOME_MARGINAL = 2 (WheelsetState.msg)
    assert summary["samples"] == 401
    assert summary["first_sample_stamp_ns"] == 1_500_000_000
    assert summary["last_sample_stamp_ns"] == 2_500_000_001  # exact, not through a float
    assert summary["last_sample_stamp_s"] == pytest.approx(2.500000001, abs=1e-12)
    assert summary["max_flange_climb_mm"] == pytest.approx(3.7, rel=1e-12)
    assert json.loads(json.dumps(summary)) == summary


def test_a_run_with_no_sample_has_no_stamps_nor_peaks():
    summary = run_summary(_response(success=False, outcome=0, samples_published=0))
    assert summary["truth"] == "undecided"
    assert summary["first_sample_stamp_s"] is None and summary["peak_wheel_lv"] is None
    assert "first_sample_stamp_s     -" in format_summary(summary)


def test_an_unknown_outcome_code_is_named_not_hidden():
    assert run_summary(_response(outcome=9))["truth"] == "unknown code 9"


def test_text_summary_prints_stamps_to_the_nanosecond():
    text = format_summary(run_summary(_response()))
    assert "last_sample_stamp_s      2.500000001" in text.splitlines()
    assert "truth                    marginal" in text.splitlines()


def test_help_names_the_service_and_its_bound():
    parser = build_parser(rig_cli, "wheelclimb-rig", "test")
    text = parser._subparsers._group_actions[0].choices["run"].format_help()
    assert "/wheelclimb/start_run" in text
    assert f"(default: {run_command.SERVICE_WAIT_S})" in text


@pytest.mark.parametrize("value", ["nan", "inf", "0", "-1", "x"])
@pytest.mark.parametrize("option", ["--wait-s", "--answer-s"])
def test_waits_must_be_finite_and_positive(option, value, capsys):
    with pytest.raises(SystemExit) as exit_info:
        parse(option, value)
    assert exit_info.value.code == 2
    assert option in capsys.readouterr().err


def test_a_run_not_named_gets_its_own_id():
    # 2026-12-25 00:10:00 UTC, pid 4242
    assert shell_run_id(1_798_157_400.0, 4242) == "shell-20261225T001000Z-4242"


def test_the_rig_status_names_the_run_it_publishes():
    assert status_run_id(status_message("c-01-2mps")) == "c-01-2mps"
    assert status_run_id(status_message("")) == ""
    for bad in ("running ", "busy", ""):
        with pytest.raises(ValueError, match="not a rig status"):
            status_run_id(bad)


def test_a_run_given_up_is_stopped_only_when_the_rig_runs_it():
    own = "shell-20261225T001000Z-4242"
    assert stop_decision(own, own) is None  # stop it
    busy = stop_decision(own, "c-01-2mps")  # the campaign's run: leave it alone
    assert busy.startswith("rig busy with run c-01-2mps; not stopped")
    assert "nothing stopped" in stop_decision(own, None)
    assert "idle" in stop_decision(own, "")


def test_stop_unanswered_exits_1_not_the_2_of_no_service(monkeypatch, capsys):
    pytest.importorskip("wheelclimb_msgs", reason="needs the built workspace")
    from wheelclimb_sim.rig_cli import stop as stop_command
    from wheelclimb_sim.rig_cli.client import NoAnswerError

    class Unanswered:
        def __enter__(self):
            return self

        def __exit__(self, *_exc):
            return None

        def call(self, *_args):
            raise NoAnswerError("no answer from /wheelclimb/stop_run within 2 s of the request")

    monkeypatch.setattr(stop_command, "RigClient", Unanswered)
    args = build_parser(rig_cli, "wheelclimb-rig", "test").parse_args(["stop"])
    assert args.func(args) == 1
    assert capsys.readouterr().err.strip() == (
        "wheelclimb-rig stop: error: no answer from /wheelclimb/stop_run within 2 s of the request"
    )
