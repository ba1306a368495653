"""The rig's messages of one sample row, as plain nested dicts (no ROS import).

One mapping from a sample row (``rig_samples.COLUMNS``) to the fields of the three topics the
instrumented rig publishes, shared by the live node (rclpy messages) and the bag writer (rosbags
messages), so a bag and a live run carry the same numbers:

- ``/wheelclimb/imu`` (sensor_msgs/Imu): lateral acceleration in ``linear_acceleration.y``, the
  REP-103 yaw as a quaternion about z in ``orientation``, the yaw rate in ``angular_velocity.z``;
  covariances zero (unknown is -1 in element 0 by the Imu convention; zero says "not estimated"
  but the values are valid, as a simulated rig's are);
- ``/wheelclimb/wheel_forces`` (wheelclimb_msgs/WheelRailForces);
- ``/wheelclimb/state`` (wheelclimb_msgs/WheelsetState), the simulation truth.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

IMU_TOPIC = "/wheelclimb/imu"
FORCES_TOPIC = "/wheelclimb/wheel_forces"
STATE_TOPIC = "/wheelclimb/state"
START_RUN_SERVICE = "/wheelclimb/start_run"
STOP_RUN_SERVICE = "/wheelclimb/stop_run"
#: The name of the rig's status on /diagnostics (once a second, also during a run).
STATUS_NAME = "wheelclimb rig"
#: How its message begins while a run is published (:func:`status_message`).
RUNNING = "running "

# WheelsetState.OUTCOME_* by the names outcomes.Outcome uses.
OUTCOME_CODES = {
    "undecided": 0,
    "nonderailment": 1,
    "marginal": 2,
    "complete": 3,
    "no_flange_contact": 4,
}

_WHEEL_QUANTITIES = ("lateral_n", "vertical_n", "normal_n", "contact_angle_rad", "lv")


def header_fields(t_s: float, frame_id: str) -> dict:
    """std_msgs/Header of a stamp in seconds (finite, >= 0)."""
    if not (math.isfinite(t_s) and t_s >= 0.0):
        raise ValueError(f"sample time must be finite and >= 0, got {t_s}")
    ns = round(t_s * 1e9)
    return {
        "stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000},
        "frame_id": frame_id,
    }


def status_message(run_id: str) -> str:
    """The message of the rig's /diagnostics status: ``running <id>`` while a run is being
    published (``run_id`` not empty), else ``idle``."""
    return f"{RUNNING}{run_id}" if run_id else "idle"


def status_run_id(message: str) -> str:
    """The run a rig status ``message`` (:func:`status_message`) says is running; "" for idle.
    Raises ValueError for a message that is neither."""
    if message == "idle":
        return ""
    if message.startswith(RUNNING) and len(message) > len(RUNNING):
        return message[len(RUNNING) :]
    raise ValueError(f"not a rig status: {message!r}")


def stamp_ns(stamp) -> int:
    """A ``builtin_interfaces/Time`` (``sec``, ``nanosec``) in ns: the inverse of the stamps
    :func:`header_fields` writes."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def imu_fields(row: Mapping[str, float], header: dict) -> dict:
    yaw = float(row["yaw_rad"])
    return {
        "header": header,
        "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)},
        "angular_velocity": {"x": 0.0, "y": 0.0, "z": float(row["yaw_rate_radps"])},
        "linear_acceleration": {"x": 0.0, "y": float(row["lateral_accel_mps2"]), "z": 0.0},
    }


def forces_fields(row: Mapping[str, float], header: dict) -> dict:
    fields = {
        f"{side}_{q}": float(row[f"{side}_{q}"])
        for side in ("left", "right")
        for q in _WHEEL_QUANTITIES
    }
    fields.update(
        header=header, axle_lv=float(row["axle_lv"]), climbing_wheel=int(row["climbing_wheel"])
    )
    return fields


def state_fields(
    row: Mapping[str, float], header: dict, run_id: str, outcome: str = "undecided"
) -> dict:
    if outcome not in OUTCOME_CODES:
        raise ValueError(f"outcome must be one of {sorted(OUTCOME_CODES)}, got {outcome!r}")
    return {
        "header": header,
        "run_id": run_id,
        "lateral_displacement_m": float(row["true_lateral_displacement_m"]),
        "lateral_velocity_mps": float(row["true_lateral_velocity_mps"]),
        "lateral_acceleration_mps2": float(row["true_lateral_acceleration_mps2"]),
        "yaw_rad": float(row["true_yaw_rad"]),
        "yaw_rate_radps": float(row["true_yaw_rate_radps"]),
        "axle_speed_ratio": float(row["axle_speed_ratio"]),
        "truck_lateral_displacement_m": float(row["truck_lateral_displacement_m"]),
        "forward_speed_mps": float(row["speed_mps"]),
        "flange_climb_height_m": float(row["flange_climb_height_m"]),
        "left_flange_contact": bool(row["left_flange_contact"]),
        "right_flange_contact": bool(row["right_flange_contact"]),
        "contact_lost": bool(row["contact_lost"]),
        "outcome": OUTCOME_CODES[outcome],
    }


def sample_messages(
    row: Mapping[str, float], run_id: str, *, time_offset_s: float = 0.0, frame_id: str = "wheelset"
) -> dict[str, dict]:
    """The three topics' fields of one sample row, stamped ``time_offset_s + row['t_s']``."""
    header = header_fields(time_offset_s + float(row["t_s"]), frame_id)
    return {
        IMU_TOPIC: imu_fields(row, header),
        FORCES_TOPIC: forces_fields(row, header),
        STATE_TOPIC: state_fields(row, header, run_id),
    }
