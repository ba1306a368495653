"""``wheelclimb-diag detect`` on CSV recordings and rosbag2 bags."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from wheelclimb_diag.cli import main
from wheelclimb_diag.detection import detect
from wheelclimb_diag.velocity_shapes import GENERIC_SHAPES, velocity_and_acceleration

FS_HZ = 400.0


def recording(name: str = "double", direction: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A closed-form shape sampled at the rig's 400 Hz, with the rig's 0.05 m/s^2 noise."""
    t_s = np.arange(600) / FS_HZ
    _, accel = velocity_and_acceleration(t_s, 0.5, GENERIC_SHAPES[name])
    return t_s, direction * accel + np.random.default_rng(7).normal(0.0, 0.05, t_s.size)


def write_csv(path: Path, t_s: np.ndarray, accel: np.ndarray, names=("t_s", "lateral_accel_mps2")):
    # The simulator's recording has more columns than the detector reads (yaw_rad etc.).
    rows = [f"{names[0]},yaw_rad,{names[1]}"]
    rows += [f"{t!r},0.0,{a!r}" for t, a in zip(t_s.tolist(), accel.tolist(), strict=True)]
    path.write_text("\n".join(rows) + "\n")
    return path


def run_json(capsys, *argv: str) -> dict:
    assert main(["detect", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_on_the_simulator_csv_equals_the_offline_function(tmp_path, capsys) -> None:
    t_s, accel = recording("double", -1.0)
    out = run_json(capsys, "--csv", str(write_csv(tmp_path / "run.csv", t_s, accel)))
    expected = detect(t_s, accel)  # the CSV keeps every digit (repr), so the same samples
    assert out["state"] == "MARGINAL" and out["classification"] == "marginal"
    assert out["peaks"] == [
        {"t_s": p.t_s, "lateral_velocity_mps": p.lateral_velocity_mps} for p in expected.peaks
    ]
    assert [tr["state"] for tr in out["transitions"]] == [
        "STALE", "NORMAL", "FLANGE_CONTACT", "CLIMBING", "MARGINAL"
    ]  # fmt: skip
    assert all(p["lateral_velocity_mps"] < 0 for p in out["peaks"])  # the right rail: -y
    assert out["samples"] == 600 and out["issues"]["accepted"] == 600


def test_csv_cut_mid_row_is_read_up_to_its_last_whole_row(tmp_path, capsys) -> None:
    # A recorder killed mid-row: the whole rows are detected on, with a warning for the rest.
    t_s, accel = recording("double")
    path = write_csv(tmp_path / "run.csv", t_s, accel)
    whole = path.read_bytes()
    path.write_bytes(whole[: whole.rindex(b",")])  # the last row lost its last cell
    with pytest.warns(UserWarning, match="cut short"):
        out = run_json(capsys, "--csv", str(path))
    assert out["samples"] == 599
    path.write_bytes(whole[:-1])  # a whole last row without its newline is kept, with a warning
    with pytest.warns(UserWarning, match="no newline: kept"):
        assert run_json(capsys, "--csv", str(path))["samples"] == 600


def test_other_column_names_and_text_output(tmp_path, capsys) -> None:
    t_s, accel = recording("single")
    path = write_csv(tmp_path / "run.csv", t_s, accel, names=("time", "ay"))
    assert (
        main(["detect", "--csv", str(path), "--time-column", "time", "--accel-column", "ay"]) == 0
    )
    text = capsys.readouterr().out
    assert "final state: SINGLE_PEAK (nonderailment)" in text
    assert "peak 1: +" in text and "mm/s" in text


def test_known_bias_and_rate_skip_the_warm_up(tmp_path, capsys) -> None:
    t_s, accel = recording("single")
    path = write_csv(tmp_path / "run.csv", t_s, accel)
    out = run_json(capsys, "--csv", str(path), "--bias-mps2", "0", "--sample-rate-hz", "400")
    # Warm-up is the first sample only: NORMAL from the second stamp, 1 / 400 s.
    assert out["transitions"][1] == {"t_s": 0.0025, "state": "NORMAL", "reason": "no flange event"}


def test_bad_values_are_reported_not_fatal(tmp_path, capsys) -> None:
    t_s, accel = recording("single")
    accel[300] = np.nan
    out = run_json(capsys, "--csv", str(write_csv(tmp_path / "run.csv", t_s, accel)))
    assert out["issues"]["non_finite"] == 1
    assert out["state"] == "SINGLE_PEAK"


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("t_s,other\n0,1\n", "missing column(s) lateral_accel_mps2"),
        ("t_s,lateral_accel_mps2\n", "no data rows"),
        ("t_s,lateral_accel_mps2\n0,abc\n", "column lateral_accel_mps2"),
    ],
)
def test_bad_csv_is_a_clear_error(tmp_path, capsys, content: str, message: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(content)
    assert main(["detect", "--csv", str(path)]) == 2
    assert message in capsys.readouterr().err


def test_bad_options_are_errors(tmp_path, capsys) -> None:
    path = write_csv(tmp_path / "run.csv", *recording())
    assert main(["detect", "--csv", str(path), "--order", "1"]) == 2
    assert "order must be an integer from 2" in capsys.readouterr().err
    assert main(["detect", "--csv", str(path), "--saturation-mps2", "-1"]) == 2
    assert "--saturation-mps2 must be finite and positive" in capsys.readouterr().err


def write_bag(path: Path, t_s: np.ndarray, accel: np.ndarray, axis: str, sign: float) -> Path:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    imu_type = types["sensor_msgs/msg/Imu"]
    vector3 = types["geometry_msgs/msg/Vector3"]
    with Writer(path, version=9) as writer:
        connection = writer.add_connection("/wheelclimb/imu", imu_type.__msgtype__, typestore=store)
        for t, a in zip(t_s.tolist(), accel.tolist(), strict=True):
            stamp_ns = round(t * 1e9)
            components = {"x": 0.0, "y": 0.0, "z": 9.81, axis: sign * a}
            message = imu_type(
                header=types["std_msgs/msg/Header"](
                    stamp=types["builtin_interfaces/msg/Time"](
                        sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9
                    ),
                    frame_id="wheelset",
                ),
                orientation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                orientation_covariance=np.full(9, -1.0),
                angular_velocity=vector3(x=0.0, y=0.0, z=0.0),
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=vector3(**components),
                linear_acceleration_covariance=np.zeros(9),
            )
            writer.write(connection, stamp_ns, store.serialize_cdr(message, imu_type.__msgtype__))
    return path


def test_bag_with_a_remapped_accelerometer_axis(tmp_path, capsys) -> None:
    t_s, accel = recording("double")
    # An accelerometer whose x axis points to the right: lateral = -x.
    bag = write_bag(tmp_path / "bag", t_s, accel, axis="x", sign=-1.0)
    out = run_json(capsys, "--bag", str(bag), "--imu-axis", "x", "--imu-sign", "-1")
    assert out["classification"] == "marginal"
    expected = detect(np.round(t_s * 1e9) * 1e-9, accel)  # stamps carried as integer ns
    assert [p["lateral_velocity_mps"] for p in out["peaks"]] == pytest.approx(
        [p.lateral_velocity_mps for p in expected.peaks], abs=1e-9
    )


def test_unreadable_bag_and_missing_topic(tmp_path, capsys) -> None:
    (tmp_path / "empty").mkdir()
    assert main(["detect", "--bag", str(tmp_path / "empty")]) == 2
    assert "not a rosbag2 bag" in capsys.readouterr().err
    bag = write_bag(tmp_path / "bag", *recording(), axis="y", sign=1.0)
    assert main(["detect", "--bag", str(bag), "--topic", "/other"]) == 2
    assert "no topic /other" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["detect", "score"])
def test_a_bag_whose_recorder_was_killed_points_to_reindex(tmp_path, capsys, command) -> None:
    bag = write_bag(tmp_path / "bag", *recording(), axis="y", sign=1.0)
    (bag / "metadata.yaml").unlink()  # as a killed recorder leaves it
    assert main([command, "--bag", str(bag)]) == 2
    err = capsys.readouterr().err
    assert f"run `wheelclimb-bag reindex {bag}` first" in err
    assert err.count("\n") == 1  # one line, not rosbags' traceback
