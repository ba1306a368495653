"""A data logger's CSV as a bag of the rig's topics, so a real rig's or train's recording goes
down the same path as a simulated one (``wheelclimb-bag import-csv``).

Columns (names given by the user; units converted to SI here, at the edge): time, lateral
acceleration of the wheelset (REP-103 +y, left, after ``accel_sign``), optionally yaw (REP-103)
and yaw rate, optionally lateral and vertical force of each wheel (L positive toward the track
centre, V positive pushing the wheel up, as WheelRailForces). Written:

- ``/wheelclimb/imu`` (sensor_msgs/Imu), every row: the fields of the rig's Imu
  (:func:`wheelclimb_sim.rig.messages.imu_fields`); yaw rate from its column, else the
  derivative of the yaw (``numpy.gradient``), else 0;
- ``/wheelclimb/wheel_forces`` (WheelRailForces), when all four force columns are given: L/V per
  wheel (0 for an unloaded wheel, V <= 0, as the rig's channel), axle L/V toward the climbing
  wheel (the rig's formula), the climbing wheel as given; normal force and contact angle are not
  measured by a logger: NaN.

Stamps and receive times are the logger's time [s] plus ``time_offset_s``; rows must be in time
order, finite, and a bag is written only when every row is good (nothing is written otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from wheelclimb_diag.csv_columns import read_columns
from wheelclimb_sim.rig.messages import FORCES_TOPIC, IMU_TOPIC, header_fields, imu_fields
from wheelclimb_sim.typestore import build_message, wheelclimb_typestore

from wheelclimb_bag.writing.bag_writer import BagWriter

STANDARD_GRAVITY_MPS2 = 9.80665  # CGPM 1901
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
ACCEL_UNITS = {"mps2": 1.0, "g": STANDARD_GRAVITY_MPS2}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
FORCE_UNITS = {"N": 1.0, "kN": 1e3, "lbf": 4.4482216152605}  # lbf: NIST SP 811
WHEEL_CODES = {"left": 1, "right": 2}  # WheelRailForces.WHEEL_*
FORCE_KEYS = ("left_lateral", "left_vertical", "right_lateral", "right_vertical")
COLUMN_KEYS = ("time", "accel", "yaw", "yaw_rate", *FORCE_KEYS)  # each --KEY-column of the CLI


@dataclass(frozen=True)
class LoggerColumns:
    """Column names (None: not in the file) and their units."""

    time: str = "t_s"
    accel: str = "lateral_accel_mps2"
    yaw: str | None = None
    yaw_rate: str | None = None
    left_lateral: str | None = None
    left_vertical: str | None = None
    right_lateral: str | None = None
    right_vertical: str | None = None
    time_unit: str = "s"
    accel_unit: str = "mps2"
    accel_sign: float = 1.0
    angle_unit: str = "rad"
    force_unit: str = "N"

    def __post_init__(self) -> None:
        for name, table in (
            ("time_unit", TIME_UNITS),
            ("accel_unit", ACCEL_UNITS),
            ("angle_unit", ANGLE_UNITS),
            ("force_unit", FORCE_UNITS),
        ):
            if getattr(self, name) not in table:
                raise ValueError(f"{name} must be one of {sorted(table)}")
        if self.accel_sign not in (1.0, -1.0):
            raise ValueError("accel_sign must be +1 or -1")
        forces = [getattr(self, k) for k in FORCE_KEYS]
        if any(forces) and not all(forces):
            raise ValueError("give all four force columns (left/right lateral and vertical)")

    @property
    def has_forces(self) -> bool:
        return self.left_lateral is not None


def read_logger_csv(path: Path, columns: LoggerColumns) -> dict[str, np.ndarray]:
    """The CSV's rows in SI: ``t_s``, ``lateral_accel_mps2``, ``yaw_rad``, ``yaw_rate_radps``
    and, with forces, ``<side>_lateral_n`` / ``<side>_vertical_n``. ValueError naming the file
    and what is wrong (missing column, non-finite cell, time not increasing)."""
    # Every column named is required: a yaw column the file lacks is an error, not zero yaw.
    required = [getattr(columns, k) for k in COLUMN_KEYS if getattr(columns, k)]
    options = {getattr(columns, k): f"--{k.replace('_', '-')}-column" for k in COLUMN_KEYS}
    raw = read_columns(path, required, options=options)
    for name, values in raw.items():
        if not np.all(np.isfinite(values)):
            row = int(np.flatnonzero(~np.isfinite(values))[0]) + 2
            raise ValueError(f"{path}: column {name}: not a finite number in line {row}")
    t_s = raw[columns.time] * TIME_UNITS[columns.time_unit]
    if np.any(np.diff(t_s) <= 0.0):
        row = int(np.flatnonzero(np.diff(t_s) <= 0.0)[0]) + 3
        raise ValueError(f"{path}: time does not increase at line {row}")
    angle = ANGLE_UNITS[columns.angle_unit]
    yaw = raw[columns.yaw] * angle if columns.yaw in raw else np.zeros_like(t_s)
    if columns.yaw_rate in raw:
        yaw_rate = raw[columns.yaw_rate] * angle
    elif columns.yaw in raw and t_s.size > 1:
        yaw_rate = np.gradient(yaw, t_s)
    else:
        yaw_rate = np.zeros_like(t_s)
    accel = columns.accel_sign * raw[columns.accel] * ACCEL_UNITS[columns.accel_unit]
    rows = {"t_s": t_s, "lateral_accel_mps2": accel, "yaw_rad": yaw, "yaw_rate_radps": yaw_rate}
    if columns.has_forces:
        scale = FORCE_UNITS[columns.force_unit]
        for key in FORCE_KEYS:
            rows[f"{key}_n"] = raw[getattr(columns, key)] * scale
    return rows


def forces_message_fields(row: dict[str, float], header: dict, climbing: str) -> dict:
    """WheelRailForces fields of one logger row (see the module docstring)."""
    fields: dict[str, object] = {"header": header, "climbing_wheel": WHEEL_CODES[climbing]}
    for side in ("left", "right"):
        lateral, vertical = row[f"{side}_lateral_n"], row[f"{side}_vertical_n"]
        fields.update({
            f"{side}_lateral_n": lateral,
            f"{side}_vertical_n": vertical,
            f"{side}_normal_n": math.nan,
            f"{side}_contact_angle_rad": math.nan,
            f"{side}_lv": lateral / vertical if vertical > 0.0 else 0.0,
        })  # fmt: skip
    total = row["left_vertical_n"] + row["right_vertical_n"]
    sign = 1.0 if climbing == "right" else -1.0
    net = sign * (row["right_lateral_n"] - row["left_lateral_n"])
    fields["axle_lv"] = net / total if total > 0.0 else 0.0
    return fields


def import_csv(
    csv_path: Path,
    bag_path: Path,
    columns: LoggerColumns,
    *,
    climbing: str = "right",
    frame_id: str = "wheelset",
    time_offset_s: float = 0.0,
    storage: str = "mcap",
) -> int:
    """Write the logger's CSV as a new bag; returns the number of rows."""
    if climbing not in WHEEL_CODES:
        raise ValueError(f"climbing wheel must be one of {sorted(WHEEL_CODES)}")
    if not (math.isfinite(time_offset_s) and time_offset_s >= 0.0):
        raise ValueError(f"time offset must be finite and >= 0, got {time_offset_s}")
    if bag_path.exists():
        raise ValueError(f"{bag_path} exists already: not overwriting it")
    rows = read_logger_csv(csv_path, columns)  # every row checked before anything is written
    if rows["t_s"][0] + time_offset_s < 0.0:
        raise ValueError(f"{csv_path}: time before 0 s; give a time offset that makes it >= 0")
    store = wheelclimb_typestore()
    writer = BagWriter(bag_path, store, storage=storage)
    imu = writer.add_topic(IMU_TOPIC, "sensor_msgs/msg/Imu")
    if columns.has_forces:
        forces = writer.add_topic(FORCES_TOPIC, "wheelclimb_msgs/msg/WheelRailForces")
    n = rows["t_s"].size
    for i in range(n):
        row = {name: float(values[i]) for name, values in rows.items()}
        header = header_fields(row["t_s"] + time_offset_s, frame_id)
        stamp_ns = header["stamp"]["sec"] * 1_000_000_000 + header["stamp"]["nanosec"]
        messages = [(imu, "sensor_msgs/msg/Imu", imu_fields(row, header))]
        if columns.has_forces:
            fields = forces_message_fields(row, header, climbing)
            messages.append((forces, "wheelclimb_msgs/msg/WheelRailForces", fields))
        for topic, msgtype, fields in messages:
            message = build_message(store, msgtype, fields)
            writer.write(topic, stamp_ns, store.serialize_cdr(message, msgtype))
    writer.close()
    return n
