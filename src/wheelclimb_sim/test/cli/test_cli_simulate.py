"""``wheelclimb-sim simulate``: JSON summary, recordings, plot, errors."""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from wheelclimb_sim.cli import main
from wheelclimb_sim.cli.simulate import SUMMARY_ORDER
from wheelclimb_sim.contact import DEFAULT_CONTACT_MODEL
from wheelclimb_sim.dynamics.outcomes import OUTCOMES
from wheelclimb_sim.identification.family import FAMILY
from wheelclimb_sim.parameters import load_parameters
from wheelclimb_sim.quasisteady import derailment_limit, model_from_parameters
from wheelclimb_sim.rig.recording import FORCES_TOPIC, IMU_TOPIC, STATE_TOPIC, read_csv

RIG_RUN = ["simulate", "--params", "scale_rig", "--process", "B", "--yaw-deg", "0"]
RIG_RUN += ["--force-n", "40", "--hold-s", "0.2", "--speed-mps", "3", "--duration-s", "0.4"]


def _json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    """One rig run with every recording (the first run builds the model: slow)."""
    out = tmp_path_factory.mktemp("cli")
    argv = [*RIG_RUN, "--out", str(out / "bag"), "--csv", str(out / "run.csv")]
    argv += ["--plot", str(out / "run.png"), "--no-quasisteady", "--json"]
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        assert main(argv) == 0
    return json.loads(stdout.getvalue()), out


@pytest.mark.slow
def test_json_summary_has_the_issue_fields(recorded: tuple[dict, Path]) -> None:
    summary, _ = recorded
    assert set(SUMMARY_ORDER) <= set(summary)
    assert summary["outcome"] in OUTCOMES
    assert 0.0 < summary["simulated_s"] <= 0.4
    # Process B locks the yaw at the requested 0 deg.
    assert summary["max_abs_yaw_mrad"] == 0.0
    assert (summary["sample_rate_hz"], summary["filter_cutoff_hz"]) == (400.0, 100.0)
    # Pushed from +1.5 mm to the right rail: beyond its flange contact at about -2.1 mm.
    assert summary["max_lateral_displacement_mm"] > 2.0
    assert summary["time_wheel_lv_above_quasisteady_s"] is None  # --no-quasisteady


@pytest.mark.slow
def test_recordings_hold_every_sample(recorded: tuple[dict, Path]) -> None:
    summary, out = recorded
    n = summary["samples"]
    columns = read_csv(out / "run.csv")
    assert columns["t_s"].size == n
    assert np.max(columns["lv"]) == pytest.approx(summary["peak_wheel_lv"], rel=1e-12)
    with Reader(out / "bag") as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts == {IMU_TOPIC: n, FORCES_TOPIC: n, STATE_TOPIC: n + 1}
    assert (out / "run.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_phase_one_chain_attenuates_the_force_peak(
    recorded: tuple[dict, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    # Report 3.4.2: the 25 Hz chain of Phase One attenuates and widens the force pulse.
    summary, _ = recorded
    phase_one = _json(capsys, [*RIG_RUN, "--phase-one", "--no-quasisteady", "--json"])
    assert (phase_one["sample_rate_hz"], phase_one["filter_cutoff_hz"]) == (200.0, 25.0)
    assert phase_one["peak_lateral_force_n"] < summary["peak_lateral_force_n"]
    assert phase_one["lateral_force_pulse_s"] > summary["lateral_force_pulse_s"]


@pytest.mark.slow
def test_text_output_and_quasisteady_limit(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*RIG_RUN]) == 0
    text = capsys.readouterr().out
    for key in SUMMARY_ORDER:
        assert key in text
    assert "quasisteady_wheel_lv_limit" in text


@pytest.mark.slow
def test_quasisteady_limit_is_the_climbing_wheels(capsys: pytest.CaptureFixture[str]) -> None:
    # At -1 deg a weak push lets the creep steer the rigid model's wheelset onto the LEFT rail
    # (the elastic model's rig stop at the start offset keeps it off); the limit in the summary
    # is then the left wheel's, at its own angle of attack +1 deg (quasisteady.
    # angle_of_attack_rad), not the requested -1 deg of the right wheel (4.3 instead of 1.06).
    argv = [*RIG_RUN[:6], "-1", "--force-n", "10", "--hold-s", "0.2", "--duration-s", "1.0"]
    argv += ["--contact-model", "rigid"]
    summary = _json(capsys, [*argv, "--json"])
    assert summary["climbing_side"] == "left"
    model = model_from_parameters(load_parameters("scale_rig"), "rigid")
    expected = float(derailment_limit(model, math.radians(1.0)).wheel_lv_limit[0])
    assert summary["quasisteady_wheel_lv_limit"] == pytest.approx(expected, rel=1e-12)
    assert summary["time_wheel_lv_above_quasisteady_s"] > 0.0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--force-n", "500"], "actuator limit"),
        (["--force-n", "nan"], "finite"),
        (["--force-n", "40", "--yaw-deg", "30"], "small-angle"),
        (["--truck-force-n", "-5"], "--truck-force-n"),
    ],
)
def test_bad_input_exits_2(
    extra: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", "--params", "scale_rig", *extra, "--no-quasisteady"]) == 2
    assert message in capsys.readouterr().err


def test_existing_output_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "run.csv").write_text("keep me\n", encoding="utf-8")
    argv = ["simulate", "--force-n", "40", "--csv", str(tmp_path / "run.csv")]
    assert main(argv) == 2
    assert "exists already" in capsys.readouterr().err
    assert (tmp_path / "run.csv").read_text(encoding="utf-8") == "keep me\n"


def test_a_force_is_required(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as error:
        main(["simulate", "--params", "scale_rig"])
    assert error.value.code == 2
    assert "--force-n" in capsys.readouterr().err


@pytest.mark.slow
def test_full_scale_step_on_the_truck(capsys: pytest.CaptureFixture[str]) -> None:
    # Report 3.3: a step force on the truck frame, yaw free on the stiff primary yaw spring.
    argv = ["simulate", "--params", "full_scale", "--truck-force-n", "60000"]
    summary = _json(capsys, [*argv, "--duration-s", "0.3", "--no-quasisteady", "--json"])
    assert summary["process"] == "C"
    assert summary["outcome"] in OUTCOMES
    assert summary["parameter_set"] == "full_scale"
    # The wheelset started centred and was pushed toward the right rail's flange (10.6 mm).
    assert summary["max_lateral_displacement_mm"] > 10.0


@pytest.mark.slow
def test_json_names_the_contact_model_and_its_numerics(capsys: pytest.CaptureFixture[str]) -> None:
    # Item 9 of issue 11: a run's convergence can be checked from the command line. A coarser
    # table (scale 2) is as good a check of the echo as a finer one and builds in a quarter of
    # the time; the limit is not what this asks (--no-quasisteady).
    elastic = [*RIG_RUN, "--contact-model", "elastic", "--rtol", "1e-7", "--json"]
    summary = _json(capsys, [*elastic, "--contact-step-scale", "2", "--no-quasisteady"])
    assert (summary["contact_model"], summary["rtol"], summary["contact_step_scale"]) == (
        "elastic", 1e-7, 2.0,
    )  # fmt: skip
    default = _json(capsys, [*RIG_RUN, "--json"])
    assert default["contact_model"] == DEFAULT_CONTACT_MODEL == "rigid"


def test_bad_contact_step_scale_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*RIG_RUN, "--contact-step-scale", "0"]) != 0
    assert "contact_step_scale" in capsys.readouterr().err


def test_family_runs_every_member(capsys: pytest.CaptureFixture[str]) -> None:
    # One JSON line per member of identification/family.py, each on its own set and contact.
    argv = [*RIG_RUN, "--family", "--json", "--no-quasisteady"]
    assert main(argv) == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [line["member"] for line in lines] == [member.name for member in FAMILY]
    for line, member in zip(lines, FAMILY, strict=True):
        assert line["contact_model"] == member.contact_model
        assert line["parameter_set"] == load_parameters(member.params).name
        assert line["outcome"] in OUTCOMES
    # The members differ: the identified rig's series compliance softens the flange impact.
    by_name = {line["member"]: line for line in lines}
    assert (
        by_name["fit_342"]["peak_lateral_force_n"]
        < by_name["nominal_elastic"]["peak_lateral_force_n"]
    )


def test_family_refuses_recordings(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*RIG_RUN, "--family", "--csv", str(tmp_path / "run.csv")]) == 2
    assert "--family writes no recordings" in capsys.readouterr().err
