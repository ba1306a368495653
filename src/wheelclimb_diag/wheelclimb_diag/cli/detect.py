"""``wheelclimb-diag detect``: the lateral-velocity derailment alarm run offline (report 4.6).

Reads the wheelset's lateral acceleration from a CSV recording (the simulator's, columns ``t_s``
and ``lateral_accel_mps2`` by default) or from the sensor_msgs/Imu messages of a rosbag2
(``--bag``, header stamps), and runs the same per-sample code as ``diagnostics_node``
(:class:`~wheelclimb_diag.detection.Detector`). Prints the final alarm state, every peak of the
lateral velocity and every change of state; ``--json`` prints one object
``{"state", "classification", "peaks": [{"t_s", "lateral_velocity_mps"}], "transitions":
[{"t_s", "state", "reason"}], "samples", "issues"}``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from wheelclimb_diag.csv_columns import finite_or_none, read_columns
from wheelclimb_diag.detection import (
    IMU_AXES,
    DetectionResult,
    DetectorSettings,
    detect,
    imu_lateral_accel_mps2,
)
from wheelclimb_diag.lateral_velocity import DEFAULT_CUTOFF_HZ, DEFAULT_ORDER

IMU_TOPIC = "/wheelclimb/imu"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "detect",
        help="lateral-velocity peak alarm (single/double peak) on a CSV or bag recording",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--csv", type=Path, help="recording (CSV with a header row)")
    source.add_argument("--bag", type=Path, help="rosbag2 directory with sensor_msgs/Imu")
    parser.add_argument("--time-column", default="t_s", help="CSV stamp column [s]")
    parser.add_argument(
        "--accel-column", default="lateral_accel_mps2", help="CSV lateral acceleration [m/s^2]"
    )
    parser.add_argument("--topic", default=IMU_TOPIC, help="bag topic of the Imu messages")
    parser.add_argument(
        "--imu-axis", choices=IMU_AXES, default="y", help="Imu axis that is lateral (bag)"
    )
    parser.add_argument(
        "--imu-sign", type=float, choices=(1.0, -1.0), default=1.0,
        help="+1 if that axis points left (REP-103 +y), -1 if right (bag)",
    )  # fmt: skip
    parser.add_argument(
        "--cutoff-hz", type=float, default=DEFAULT_CUTOFF_HZ,
        help=f"high-pass cut-off [Hz] (default {DEFAULT_CUTOFF_HZ}: rig; 0.1 at full scale)",
    )  # fmt: skip
    parser.add_argument("--order", type=int, default=DEFAULT_ORDER, help="high-pass order (>= 2)")
    bias = parser.add_mutually_exclusive_group()
    bias.add_argument(
        "--bias-mps2", type=float, default=0.0,
        help="known accelerometer bias [m/s^2] (default 0: the simulator's records start at the"
        " trigger, with no rest to learn it from)",
    )  # fmt: skip
    bias.add_argument(
        "--estimate-bias", action="store_true",
        help="learn the bias from the first 64 samples instead (the record must start at rest)",
    )  # fmt: skip
    parser.add_argument(
        "--sample-rate-hz", type=float, help="filter design rate [Hz] (default: from the stamps)"
    )
    parser.add_argument(
        "--saturation-mps2", type=float, help="accelerometer range [m/s^2]; samples at it rejected"
    )
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.set_defaults(func=run)


def read_csv(path: Path, time_column: str, accel_column: str) -> tuple[np.ndarray, np.ndarray]:
    """Stamps [s] and lateral accelerations [m/s^2] of a CSV; ValueError naming what is wrong."""
    options = {time_column: "--time-column", accel_column: "--accel-column"}
    columns = read_columns(path, (time_column, accel_column), options=options)
    return columns[time_column], columns[accel_column]


def read_bag(path: Path, topic: str, axis: str, sign: float) -> tuple[np.ndarray, np.ndarray]:
    """Header stamps [s] and signed lateral accelerations [m/s^2] of a bag's Imu messages."""
    from rosbags.highlevel import AnyReader
    from wheelclimb_sim.bag_files import check_bag_path
    from wheelclimb_sim.typestore import wheelclimb_typestore

    stamps, accel = [], []
    check_bag_path(path)
    try:
        with AnyReader([path], default_typestore=wheelclimb_typestore()) as reader:
            connections = [c for c in reader.connections if c.topic == topic]
            if not connections:
                topics = sorted({c.topic for c in reader.connections})
                raise ValueError(f"{path}: no topic {topic} in the bag; it has {topics}")
            types = {c.msgtype for c in connections}
            if types != {"sensor_msgs/msg/Imu"}:
                raise ValueError(f"{path}: {topic} carries {sorted(types)}, not sensor_msgs/Imu")
            for connection, _, raw in reader.messages(connections=connections):
                message = reader.deserialize(raw, connection.msgtype)
                stamp = message.header.stamp
                stamps.append(stamp.sec + stamp.nanosec * 1e-9)
                accel.append(imu_lateral_accel_mps2(message.linear_acceleration, axis, sign))
    except ValueError:
        raise
    except Exception as error:  # rosbags raises its own error classes for a damaged bag
        raise ValueError(f"{path}: unreadable bag: {error}") from None
    if not stamps:
        raise ValueError(f"{path}: {topic} has no messages")
    return np.array(stamps), np.array(accel)


def to_json(result: DetectionResult) -> dict:
    """The JSON object ``detect --json`` prints (non-finite numbers as null)."""
    return {
        "state": result.final_state.name,
        "classification": result.classification,
        "peaks": [
            {"t_s": p.t_s, "lateral_velocity_mps": p.lateral_velocity_mps} for p in result.peaks
        ],
        "transitions": [
            {"t_s": finite_or_none(tr.t_s), "state": tr.state.name, "reason": tr.reason}
            for tr in result.transitions
        ],
        "samples": int(result.t_s.size),
        "issues": result.issue_counts,
    }


def run(args: argparse.Namespace) -> int:
    if args.saturation_mps2 is not None and not (
        math.isfinite(args.saturation_mps2) and args.saturation_mps2 > 0.0
    ):
        raise ValueError(
            f"--saturation-mps2 must be finite and positive, got {args.saturation_mps2}"
        )
    if args.csv is not None:
        t_s, accel = read_csv(args.csv, args.time_column, args.accel_column)
    else:
        t_s, accel = read_bag(args.bag, args.topic, args.imu_axis, args.imu_sign)
    settings = DetectorSettings(
        cutoff_hz=args.cutoff_hz,
        order=args.order,
        sample_rate_hz=args.sample_rate_hz,
        bias_mps2=None if args.estimate_bias else args.bias_mps2,
        saturation_limit_mps2=args.saturation_mps2,
    )
    result = detect(t_s, accel, settings)
    if args.json:
        print(json.dumps(to_json(result)))
        return 0
    print(f"final state: {result.final_state.name} ({result.classification})")
    print(f"samples: {result.t_s.size}")
    for i, peak in enumerate(result.peaks, start=1):
        print(f"peak {i}: {peak.lateral_velocity_mps * 1e3:+.1f} mm/s at {peak.t_s:.4f} s")
    for transition in result.transitions:
        print(f"{transition.t_s:10.4f} s  {transition.state.name:<15} {transition.reason}")
    issues = {kind: n for kind, n in result.issue_counts.items() if kind != "accepted" and n}
    if issues:
        print("input issues: " + ", ".join(f"{kind} {n}" for kind, n in issues.items()))
    return 0
