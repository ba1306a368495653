"""``wheelclimb-sim simulate``: one dynamic wheelclimb run, summary, and its recordings."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from wheelclimb_sim.contact import CONTACT_MODELS, DEFAULT_CONTACT_MODEL
from wheelclimb_sim.dynamics.simulate import DEFAULT_RTOL
from wheelclimb_sim.identification.family import FAMILY
from wheelclimb_sim.parameters import load_parameters
from wheelclimb_sim.quasisteady import (
    angle_of_attack_rad,
    derailment_limit,
    model_from_parameters,
)
from wheelclimb_sim.rig.recording import BagRecorder, CsvRecorder
from wheelclimb_sim.rig.runs import RunRequest
from wheelclimb_sim.rig.runs import run as rig_run
from wheelclimb_sim.rig.summary import summarize

SUMMARY_ORDER = (
    "outcome",
    "max_flange_climb_mm",
    "max_lateral_displacement_mm",
    "peak_wheel_lv",
    "peak_axle_lv",
    "peak_lateral_force_n",
    "lateral_force_pulse_s",
    "flange_contact_pause_ms",
    "peak_lateral_decel_g",
    "min_axle_speed_ratio",
    "max_abs_yaw_mrad",
    "time_wheel_lv_above_quasisteady_s",
    "simulated_s",
    "wall_s",
)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate",
        help="one dynamic wheelclimb run (elastic or WHSET's rigid contact + the rig's chain)",
        description=(
            "Run one scenario: the report's Process B rig test (--force-n: the wheelset starts "
            "near the left rail and the actuator pushes it toward the RIGHT, climbing, rail) or "
            "the full-scale step on the truck frame (--truck-force-n). Prints the summary; "
            "records a rosbag2 bag (MCAP), a CSV and a plot on request."
        ),
    )
    parser.add_argument("--params", default="scale_rig", help="parameter set name or YAML path")
    parser.add_argument(
        "--process",
        choices=("B", "C"),
        help="B: yaw locked at --yaw-deg; C: yaw free on the primary yaw spring (default: B for "
        "--force-n, C for --truck-force-n, as the report's full-scale runs)",
    )
    parser.add_argument(
        "--yaw-deg",
        type=float,
        default=0.0,
        help="angle of attack in the REPORT's convention (positive steers the climbing, right, "
        "wheel into its rail; REP-103 yaw = -angle) [deg]",
    )
    force = parser.add_mutually_exclusive_group(required=True)
    force.add_argument(
        "--force-n", type=float, help="actuator force on the wheelset toward the right rail [N]"
    )
    force.add_argument(
        "--truck-force-n", type=float, help="step force on the truck toward the right rail [N]"
    )
    parser.add_argument("--hold-s", type=float, default=0.2, help="actuator command duration [s]")
    parser.add_argument("--rise-s", type=float, default=0.0, help="command rise time [s]")
    parser.add_argument("--release-s", type=float, default=0.0, help="command release time [s]")
    parser.add_argument("--speed-mps", type=float, help="forward speed (default: the set's) [m/s]")
    parser.add_argument("--duration-s", type=float, default=0.6, help="simulated time [s]")
    parser.add_argument(
        "--axle-speed", choices=("free", "fixed"), default="free", help="axle speed DOF"
    )
    parser.add_argument(
        "--misalignment-mm",
        type=float,
        default=0.0,
        help="perturbed track section: lateral misalignment amplitude (+ left) [mm]",
    )
    parser.add_argument("--misalignment-length-m", type=float, default=1.0, help="its length [m]")
    parser.add_argument(
        "--misalignment-start-m", type=float, default=0.0, help="its start ahead of t=0 [m]"
    )
    parser.add_argument(
        "--contact-model",
        choices=CONTACT_MODELS,
        default=DEFAULT_CONTACT_MODEL,
        help="elastic: tread and flange contacts from overlap, free vertical and roll motion, "
        "compliant rails; rigid: WHSET's two-point constraint (docs/dynamics.md); default "
        f"{DEFAULT_CONTACT_MODEL}",
    )
    parser.add_argument(
        "--rtol", type=float, default=DEFAULT_RTOL, help="integrator relative tolerance"
    )
    parser.add_argument(
        "--contact-step-scale",
        type=float,
        default=1.0,
        help="factor on the contact tables' default steps (0.5: half the steps), for checking "
        "a run's convergence",
    )
    parser.add_argument(
        "--phase-one", action="store_true", help="Phase One chain: 25 Hz filters, 200 Hz"
    )
    parser.add_argument("--noise", action="store_true", help="add the set's sensor noise/bias")
    parser.add_argument("--seed", type=int, default=0, help="noise seed")
    parser.add_argument("--no-quasisteady", action="store_true", help="skip the L/V limit")
    parser.add_argument("--run-id", default="run", help="run id in the bag")
    parser.add_argument("--out", type=Path, help="write a rosbag2 bag (MCAP) directory")
    parser.add_argument("--csv", type=Path, help="write the samples as CSV")
    parser.add_argument("--plot", type=Path, help="write the time histories as PNG")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--family", action="store_true",
        help="run the scenario on every member of the family of rigs (identification/family.py; "
        "--params and --contact-model are the members'): one summary per member, no recordings",
    )  # fmt: skip
    parser.set_defaults(func=run)


def _request(args: argparse.Namespace) -> RunRequest:
    """The run request of the command line: a Process B actuator pulse on the wheelset, or the
    report's full-scale step on the truck frame (no actuator lag)."""
    common = {
        "forward_speed_mps": 0.0 if args.speed_mps is None else args.speed_mps,
        "yaw_angle_of_attack_rad": math.radians(args.yaw_deg),
        "axle_speed": args.axle_speed,
        "force_rise_s": args.rise_s,
        "track_misalignment_m": 1e-3 * args.misalignment_mm,
        "track_misalignment_length_m": args.misalignment_length_m,
        "track_misalignment_start_m": args.misalignment_start_m,
        "duration_s": args.duration_s,
    }
    if args.force_n is not None:
        if args.force_n < 0.0:
            raise ValueError(f"--force-n must be >= 0 (toward the right rail), got {args.force_n}")
        return RunRequest(
            process=args.process or "B",
            input_shape="pulse",
            force_amplitude_n=args.force_n,
            force_hold_s=args.hold_s,
            force_release_s=args.release_s,
            force_target="wheelset",
            **common,
        )
    if args.truck_force_n < 0.0:
        raise ValueError(f"--truck-force-n must be >= 0, got {args.truck_force_n}")
    return RunRequest(
        process=args.process or "C",
        input_shape="step",
        force_amplitude_n=args.truck_force_n,
        force_target="truck",
        **common,
    )


def _refuse_existing(*paths: Path | None) -> None:
    for path in paths:
        if path is not None and path.exists():
            raise ValueError(f"{path} exists already, not overwriting")


def run(args: argparse.Namespace) -> int:
    if args.family:
        return _run_family(args)
    _refuse_existing(args.out, args.csv)
    summary, rows, result, side, limit = _summary(
        args, load_parameters(args.params), args.contact_model
    )
    _record(args, rows, summary, result, side, limit)
    if args.json:
        print(json.dumps(summary))
    else:
        for key, value in summary.items():
            print(f"{key:36s} {value if value is not None else '-'}")
    return 0


def _run_family(args: argparse.Namespace) -> int:
    """The scenario on every family member: one JSON object per line, or one row each."""
    if any(path is not None for path in (args.out, args.csv, args.plot)):
        raise ValueError("--family writes no recordings: drop --out, --csv and --plot")
    shown = ("outcome", "peak_lateral_force_n", "flange_contact_pause_ms", "peak_lateral_decel_g",
             "peak_wheel_lv", "max_lateral_displacement_mm")  # fmt: skip
    if not args.json:
        print(f"{'member':16s} " + " ".join(f"{key:>{max(len(key), 13)}s}" for key in shown))
    for member in FAMILY:
        summary = _summary(args, load_parameters(member.params), member.contact_model)[0]
        summary = {"member": member.name, "provenance": member.provenance} | summary
        if args.json:
            print(json.dumps(summary))
        else:
            cells = " ".join(f"{_cell(summary[key]):>{max(len(key), 13)}s}" for key in shown)
            print(f"{member.name:16s} {cells}")
    return 0


def _cell(value) -> str:
    if value is None:
        return "-"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _summary(args: argparse.Namespace, params, contact_model: str):
    """One run of the command line's scenario on a parameter set and contact model: its summary,
    sample rows, result, climbing side and quasisteady wheel L/V limit (None if not available)."""
    request = _request(args)
    start = time.perf_counter()
    numerics = {
        "contact_model": contact_model,
        "rtol": args.rtol,
        "contact_step_scale": args.contact_step_scale,
    }
    finished = rig_run(
        request, params, noise=args.noise, seed=args.seed, phase_one=args.phase_one,
        numerics=numerics,
    )  # fmt: skip
    result, rows, side = finished.result, finished.rows, finished.climbing_side
    chain = finished.chain
    wall_s = time.perf_counter() - start
    limit, limit_error = None, None
    if not args.no_quasisteady:
        try:
            model = model_from_parameters(params, result.scenario.contact_model)
            # The angle of attack of the wheel that climbed (the request's is the right one's).
            angle = float(angle_of_attack_rad(result.scenario.yaw_rad, side))
            limit = float(derailment_limit(model, angle).wheel_lv_limit[0])
        except ValueError as error:  # the run stands; say why its limit is missing
            limit_error = f"quasisteady limit not available: {error}"
            print(f"wheelclimb-sim simulate: warning: {limit_error}", file=sys.stderr)
    summary = {
        "outcome": result.outcome.outcome,
        **summarize(rows, side, wheel_lv_limit=limit),
        "simulated_s": result.final_time_s,
        "wall_s": wall_s,
    }
    summary = {key: summary[key] for key in SUMMARY_ORDER} | {
        "flange_contact_s": summary["flange_contact_s"],
        "parameter_set": params.name,
        "contact_model": result.scenario.contact_model,
        "rtol": result.scenario.rtol,
        "contact_step_scale": result.scenario.contact_step_scale,
        "process": request.process,
        "climbing_side": side,
        "quasisteady_wheel_lv_limit": limit,
        "quasisteady_error": limit_error,
        "samples": int(rows["t_s"].size),
        "sample_rate_hz": chain.sample_rate_hz,
        "filter_cutoff_hz": chain.analog.cutoff_hz,
        "creep_axis_ratio_clipped": result.creep_axis_ratio_clipped,
    }
    if result.creep_axis_ratio_clipped:
        print(
            "wheelclimb-sim simulate: note: a contact ellipse went beyond the creep table's a/b "
            "range; its creep coefficients were taken at the table's edge",
            file=sys.stderr,
        )
    return summary, rows, result, side, limit


def _record(args, rows, summary, result, side, limit) -> None:
    if args.out is not None:
        bag = BagRecorder(args.out, run_id=args.run_id)
        bag.write_rows(rows)
        bag.close(summary["outcome"])
    if args.csv is not None:
        csv = CsvRecorder(args.csv)
        csv.write_rows(rows)
        csv.close()
    if args.plot is not None:
        from wheelclimb_sim.rig.plot import plot_run

        index = 0 if side == "left" else 1
        normal = result.normal_force_n
        truth = {
            "lateral_displacement_m": result.lateral_displacement_m,
            "truck_lateral_displacement_m": result.truck_lateral_displacement_m,
            "track_lateral_m": result.outputs["track_lateral_m"],
            "axle_speed_ratio": result.axle_speed_ratio,
            "yaw_rad": result.yaw_rad,
            "climbing_normal_force_n": normal[:, index],
            "other_normal_force_n": normal[:, 1 - index],
            "climbing_wheel_lv": result.wheel_lv[:, index],
        }
        plot_run(
            args.plot,
            rows,
            result.time_s,
            truth,
            title=f"{summary['parameter_set']}, Process {summary['process']}: {summary['outcome']}",
            wheel_lv_limit=limit,
        )
