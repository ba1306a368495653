"""``wheelclimb-diag score``: every L/V pulse of a recording scored (report section 4).

Reads a CSV with a header row (``--csv``) or the WheelRailForces of a bag (``--bag``). CSV:
required columns: ``t_s``, ``lv`` (climbing wheel L/V),
``lateral_n``, ``vertical_n`` (climbing wheel L and V); optional: ``speed_mps``, ``yaw_rad``
(REP-103), ``axle_lv``, ``other_lv`` (the other wheel's L/V, positive toward its own track
centre). The simulator's CSV (``wheelclimb_sim.rig.recording.CsvRecorder``) has all of these except
``other_lv``, and per-wheel ``left_lv``/``right_lv``: the side whose L/V is the ``lv`` column is
the climbing one, and the other side's L/V becomes ``other_lv``
(:mod:`wheelclimb_diag.force_samples`). Bag: each WheelRailForces message as ``criteria_node``
takes it (the climbing wheel from its ``climbing_wheel`` unless ``--climbing-wheel``; speed and
yaw from the last /wheelclimb/state before it in the bag, ``--speed-mps`` (default 0, the
node's) before the first). The samples go through the same
:class:`~wheelclimb_diag.scoring.PulseScorer` as the ``criteria_node``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from wheelclimb_diag import force_samples, scoring, standards
from wheelclimb_diag.csv_columns import read_columns

FORCES_TOPIC = "/wheelclimb/wheel_forces"
STATE_TOPIC = "/wheelclimb/state"
WHEELS = {1: "left", 2: "right"}  # WheelRailForces.WHEEL_LEFT, WHEEL_RIGHT


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "score",
        help="score every L/V pulse of a CSV recording against the report's and standards' limits",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--csv", type=Path, help="recording (CSV with header)")
    source.add_argument("--bag", type=Path, help="rosbag2 directory with WheelRailForces")
    parser.add_argument("--topic", default=FORCES_TOPIC, help="bag topic of the forces")
    parser.add_argument("--signal", choices=scoring.SIGNALS, default="lv", help="what to segment")
    parser.add_argument(
        "--threshold",
        type=float,
        help="TAT threshold in the signal's unit (default 0.5 for lv, 0.3 for axle_lv; required"
        " for lateral_force, in N)",
    )
    parser.add_argument("--release", type=float, help="pulse end level (default threshold/2)")
    parser.add_argument("--tnp-percent", type=float, default=50.0, help="N of TNP [%%]")
    parser.add_argument(
        "--max-tail-s", type=float, default=scoring.MAX_TAIL_S,
        help="a fall not back to zero this long after the pulse's end closes it, TAZ truncated"
        " (as criteria_node's max_tail_s) [s]",
    )  # fmt: skip
    parser.add_argument(
        "--speed-mps", type=float, help="forward speed when the CSV has no speed_mps column"
    )
    parser.add_argument(
        "--params",
        help="parameter set (scale_rig, full_scale or a YAML path) whose quasisteady limit scales"
        " the pulses at their yaw; without it no scaling",
    )
    parser.add_argument(
        "--climbing-wheel", choices=("right", "left"),
        help="which wheel the lv column belongs to (turns yaw into angle of attack); default: the"
        " side whose left_lv/right_lv column equals lv, else right",
    )  # fmt: skip
    parser.add_argument(
        "--flange-angle-deg", type=float, default=75.0, help="flange angle for Nadal/FRA [deg]"
    )
    parser.add_argument(
        "--friction", type=float, default=0.5, help="friction coefficient for Nadal/Weinstock"
    )
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.set_defaults(func=run)


def read_samples(
    path: Path, speed_mps: float | None
) -> tuple[list[scoring.ForceSample], str | None]:
    """The CSV's rows as ForceSamples and the climbing side found from the per-wheel columns;
    ValueError naming what is missing or malformed."""
    columns = read_columns(path, force_samples.REQUIRED, force_samples.OPTIONAL)
    if "speed_mps" not in columns and speed_mps is None:
        raise ValueError(f"{path}: no speed_mps column; give --speed-mps for distance windows")
    return force_samples.force_samples(columns, speed_mps)


def read_bag_samples(
    path: Path, topic: str, speed_mps: float | None, climbing: str | None
) -> tuple[list[scoring.ForceSample], str]:
    """The bag's WheelRailForces as ForceSamples, as criteria_node forms them from the same
    messages in the same order; and the climbing side of the last one."""
    from rosbags.highlevel import AnyReader
    from wheelclimb_sim.bag_files import check_bag_path
    from wheelclimb_sim.typestore import wheelclimb_typestore

    samples: list[scoring.ForceSample] = []
    speed, yaw, side = (speed_mps or 0.0), 0.0, climbing or "right"
    check_bag_path(path)
    try:
        with AnyReader([path], default_typestore=wheelclimb_typestore()) as reader:
            forces = [c for c in reader.connections if c.topic == topic]
            if not forces:
                topics = sorted({c.topic for c in reader.connections})
                raise ValueError(f"{path}: no topic {topic} in the bag; it has {topics}")
            wanted = forces + [c for c in reader.connections if c.topic == STATE_TOPIC]
            for connection, _, raw in reader.messages(connections=wanted):
                message = reader.deserialize(raw, connection.msgtype)
                if connection.topic == STATE_TOPIC:
                    speed, yaw = message.forward_speed_mps, message.yaw_rad
                    continue
                side = climbing or WHEELS.get(message.climbing_wheel, side)
                samples.append(force_samples.forces_sample(message, side, speed, yaw))
    except ValueError:
        raise
    except Exception as error:  # rosbags raises its own error classes for a damaged bag
        raise ValueError(f"{path}: unreadable bag: {error}") from None
    if not samples:
        raise ValueError(f"{path}: {topic} has no messages")
    return samples, side


def run(args: argparse.Namespace) -> int:
    if args.speed_mps is not None and not (math.isfinite(args.speed_mps) and args.speed_mps > 0):
        raise ValueError(f"--speed-mps must be finite and positive, got {args.speed_mps}")
    config = scoring.ScoringConfig(
        signal=args.signal,
        threshold=args.threshold,
        release=args.release,
        tnp_percent=args.tnp_percent,
        max_tail_s=args.max_tail_s,
        standards=standards.StandardsConfig(
            flange_angle_rad=math.radians(args.flange_angle_deg),
            friction_coefficient=args.friction,
        ),
    )
    if args.csv is not None:
        samples, side = read_samples(args.csv, args.speed_mps)
    else:
        samples, side = read_bag_samples(args.bag, args.topic, args.speed_mps, args.climbing_wheel)
    climbing = args.climbing_wheel or side or "right"
    if args.signal == "axle_lv" and all(math.isnan(s.axle_lv) for s in samples):
        raise ValueError(f"{args.csv or args.bag}: --signal axle_lv needs an axle_lv column")
    limit = (
        None
        if args.params is None
        else scoring.quasisteady_limit_at_yaw(args.params, args.signal, climbing)
    )
    result = scoring.score_recording(samples, config, limit)
    if args.json:
        print(
            json.dumps(
                {
                    "pulses": [p.as_dict() for p in result.pulses],
                    "diagnostics": result.diagnostics,
                }
            )
        )
        return 0
    source = args.csv or args.bag
    print(f"{len(result.pulses)} pulse(s) of {args.signal} in {source} ({len(samples)} samples)")
    for n, pulse in enumerate(result.pulses, 1):
        idx = pulse.indices
        state = ("" if pulse.complete else " (incomplete)") + (
            " (TAZ truncated: no zero before the rise)" if pulse.taz_truncated else ""
        )
        print(
            f"#{n} {pulse.t_start_s:.4f}-{pulse.t_end_s:.4f} s{state}: peak {idx.peak:.3g},"
            f" TAZ {idx.taz_s * 1e3:.1f} ms, TAT {idx.tat_s * 1e3:.1f} ms,"
            f" TNP{idx.tnp_percent:g} {idx.tnp_s * 1e3:.1f} ms, t1 {idx.t_jnr_s * 1e3:.1f} ms,"
            f" area {idx.area_lv_s:.4g} s, momentum {idx.momentum_ns:.4g} N s"
        )
        for name, verdict in pulse.verdicts.items():
            if verdict.passed is None:
                print(f"    {name:15s} not evaluated: {verdict.note}")
            else:
                word = "pass" if verdict.passed else "FAIL"
                print(f"    {name:15s} {word}  {verdict.value:.3g} vs limit {verdict.limit:.3g}")
        for issue in pulse.issues:
            print(f"    note: {issue}")
    if result.diagnostics["last_issue"]:
        print(
            f"input: {result.diagnostics['level']}, last issue: {result.diagnostics['last_issue']}"
        )
    return 0
