"""import-csv: a logger's units become SI, forces become the rig's L/V, and the imported bag
gives the offline alarm the same answer as the CSV it came from."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from wheelclimb_bag.importing.logger_csv import (
    STANDARD_GRAVITY_MPS2,
    LoggerColumns,
    import_csv,
)
from wheelclimb_sim.typestore import wheelclimb_typestore

KN_COLUMNS = LoggerColumns(
    time="time_ms", accel="ay_g", yaw="yaw_deg", time_unit="ms", accel_unit="g",
    accel_sign=-1.0, angle_unit="deg", force_unit="kN", left_lateral="L1", left_vertical="V1",
    right_lateral="L2", right_vertical="V2",
)  # fmt: skip


def read(bag) -> dict[str, list]:
    store = wheelclimb_typestore()
    out: dict[str, list] = {}
    with Reader(bag) as reader:
        for connection, timestamp, raw in reader.messages():
            message = store.deserialize_cdr(raw, connection.msgtype)
            out.setdefault(connection.topic, []).append((timestamp, message))
    return out


def test_units_forces_and_stamps(tmp_path):
    csv = tmp_path / "log.csv"
    csv.write_text(
        "time_ms,ay_g,yaw_deg,L1,V1,L2,V2\n10,0.5,1.0,0.2,10,3,12\n12.5,-0.25,2.0,0.1,10,6,0\n"
    )
    assert import_csv(csv, tmp_path / "bag", KN_COLUMNS) == 2
    messages = read(tmp_path / "bag")
    (t0, imu0), (t1, imu1) = messages["/wheelclimb/imu"]
    assert (t0, t1) == (10_000_000, 12_500_000)
    assert imu0.header.stamp.nanosec == 10_000_000 and imu0.header.frame_id == "wheelset"
    # g to m/s^2 (CGPM), the sign turns a right-pointing axis into REP-103 +y.
    assert imu0.linear_acceleration.y == pytest.approx(-0.5 * STANDARD_GRAVITY_MPS2, rel=1e-15)
    assert 2 * math.atan2(imu0.orientation.z, imu0.orientation.w) == pytest.approx(
        math.radians(1.0), rel=1e-12
    )
    # Yaw rate from the yaw's derivative: 1 deg in 2.5 ms.
    assert imu1.angular_velocity.z == pytest.approx(math.radians(1.0) / 2.5e-3, rel=1e-12)
    (_, f0), (_, f1) = messages["/wheelclimb/wheel_forces"]
    assert (f0.right_lateral_n, f0.right_vertical_n) == (3000.0, 12000.0)
    assert f0.right_lv == pytest.approx(0.25) and f0.left_lv == pytest.approx(0.02)
    # Axle L/V toward the climbing (right) wheel: (L2 - L1) / (V1 + V2), the rig's formula.
    assert f0.axle_lv == pytest.approx((3 - 0.2) / 22)
    assert f1.right_lv == 0.0  # an unloaded wheel, as the rig's channel writes it
    assert math.isnan(f0.left_normal_n) and f0.climbing_wheel == 2


def test_the_imported_bag_alarms_as_the_csv_does(tmp_path):
    from wheelclimb_diag.cli.detect import read_bag
    from wheelclimb_diag.detection import detect
    from wheelclimb_diag.velocity_shapes import GENERIC_SHAPES, velocity_and_acceleration

    t_s = 1.0 + np.arange(600) / 400.0
    _, accel = velocity_and_acceleration(t_s, 1.5, GENERIC_SHAPES["double"])
    csv = tmp_path / "run.csv"
    rows = zip(t_s.tolist(), accel.tolist(), strict=True)
    csv.write_text("t,a\n" + "".join(f"{t!r},{a!r}\n" for t, a in rows))
    import_csv(csv, tmp_path / "bag", LoggerColumns(time="t", accel="a"))
    bag_t, bag_a = read_bag(tmp_path / "bag", "/wheelclimb/imu", "y", 1.0)
    np.testing.assert_array_equal(bag_a, accel)
    np.testing.assert_allclose(bag_t, t_s, atol=1e-9)  # stamps are whole nanoseconds
    assert detect(bag_t, bag_a).classification == detect(t_s, accel).classification == "marginal"


@pytest.mark.parametrize(
    ("text", "columns", "match"),
    [
        (
            "t_s,x\n0,1\n",
            LoggerColumns(),
            r"missing column\(s\) lateral_accel_mps2.*--accel-column",
        ),
        (
            "t_ms,ay\n0,1\n",
            LoggerColumns(accel="ay"),
            r"column\(s\) t_s; .*with --time-column NAME$",
        ),
        (
            "t_s,ay\n0,1\n",
            LoggerColumns(accel="ay", yaw="yaw"),  # named but absent: not a zero yaw
            r"column\(s\) yaw; .*--yaw-column NAME$",
        ),
        ("t_s,lateral_accel_mps2\n0,1\n0.1,nan\n", LoggerColumns(), "not a finite number"),
        ("t_s,lateral_accel_mps2\n0,1\n0,2\n", LoggerColumns(), "does not increase"),
        ("t_s,lateral_accel_mps2\n", LoggerColumns(), "no data rows"),
    ],
)
def test_bad_logger_files_write_nothing(tmp_path, text, columns, match):
    csv = tmp_path / "log.csv"
    csv.write_text(text)
    with pytest.raises(ValueError, match=match):
        import_csv(csv, tmp_path / "bag", columns)
    assert not (tmp_path / "bag").exists()


def test_half_the_force_columns_or_an_unknown_unit_is_refused():
    with pytest.raises(ValueError, match="all four"):
        LoggerColumns(left_lateral="L1")
    with pytest.raises(ValueError, match="force_unit"):
        LoggerColumns(force_unit="kip")
