"""``wheelclimb-rig``'s pure part: StartRun request fields from the command line, and the
summary of the rig's response (no ROS import; the calls are in :mod:`wheelclimb_sim.rig_cli`)."""

from __future__ import annotations

import argparse
import math
import time

from wheelclimb_sim.rig.messages import OUTCOME_CODES, stamp_ns

#: The rig's outcome codes (WheelsetState.OUTCOME_*) by number.
OUTCOME_NAMES = {code: name for name, code in OUTCOME_CODES.items()}
INPUT_SHAPES = ("pulse", "step", "ramp")
NS = 10**9


def request_fields(args: argparse.Namespace) -> dict[str, object]:
    """wheelclimb_msgs/srv/StartRun request fields from ``wheelclimb-rig run``'s options (SI;
    ``input_shape`` by name, see :data:`INPUT_SHAPES`).

    Raises:
        ValueError: a value that is not finite, or negative where the rig takes none.
    """
    numbers = {
        "--speed-mps": args.speed_mps,
        "--yaw-deg": args.yaw_deg,
        "--force-n": args.force_n,
        "--rise-s": args.rise_s,
        "--hold-s": args.hold_s,
        "--release-s": args.release_s,
        "--misalignment-mm": args.misalignment_mm,
        "--misalignment-length-m": args.misalignment_length_m,
        "--duration-s": args.duration_s,
    }
    for option, value in numbers.items():
        if not math.isfinite(value):
            raise ValueError(f"{option} must be finite, got {value}")
        if option not in ("--yaw-deg", "--misalignment-mm") and value < 0.0:
            raise ValueError(f"{option} must be >= 0, got {value}")
    if args.input not in INPUT_SHAPES:
        raise ValueError(f"--input must be one of {INPUT_SHAPES}, got {args.input!r}")
    return {
        "parameter_set": args.params,
        "run_id": args.run_id,
        "process": args.process,
        "forward_speed_mps": float(args.speed_mps),
        "yaw_angle_of_attack_rad": math.radians(args.yaw_deg),
        "input_shape": args.input,
        "force_amplitude_n": float(args.force_n),
        "force_rise_s": float(args.rise_s),
        "force_hold_s": float(args.hold_s),
        "force_release_s": float(args.release_s),
        "track_misalignment_m": 1e-3 * args.misalignment_mm,
        "track_misalignment_length_m": float(args.misalignment_length_m),
        "duration_s": float(args.duration_s),
    }


def shell_run_id(now_s: float, pid: int) -> str:
    """The run id ``wheelclimb-rig run`` gives a run not named with --run-id: its own, so it can
    tell its run from anyone else's (``shell-<UTC time>-<pid>``)."""
    return f"shell-{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime(now_s))}-{pid}"


def stop_decision(own: str, running: str | None) -> str | None:
    """What to do with a run given up (timeout, Ctrl-C), from the run the rig's status says is
    running: None when it is ``own`` (stop it), else why not to stop anything."""
    if running == own:
        return None
    if running:
        return f"rig busy with run {running}; not stopped (this run's request may still be queued)"
    if running is None:
        return "no status from the rig; nothing stopped"
    return "the rig is idle; nothing to stop"


def run_summary(response) -> dict[str, object]:
    """The run's summary from a StartRun response: truth (the rig's outcome), the first and last
    sample stamps (ns and s; None when no sample went out), the sample count and the peaks."""
    samples = int(response.samples_published)
    first_ns = stamp_ns(response.first_sample_stamp) if samples else None
    last_ns = stamp_ns(response.last_sample_stamp) if samples else None
    return {
        "run_id": response.run_id,
        "success": bool(response.success),
        "truth": OUTCOME_NAMES.get(response.outcome, f"unknown code {response.outcome}"),
        "samples": samples,
        "first_sample_stamp_ns": first_ns,
        "last_sample_stamp_ns": last_ns,
        "first_sample_stamp_s": None if first_ns is None else first_ns / NS,
        "last_sample_stamp_s": None if last_ns is None else last_ns / NS,
        "max_flange_climb_mm": 1e3 * response.max_flange_climb_m if samples else None,
        "peak_wheel_lv": response.peak_wheel_lv if samples else None,
        "message": response.message,
    }


def format_summary(summary: dict[str, object]) -> str:
    """One ``key value`` line per entry ('-' for None), stamps in seconds to the nanosecond."""
    lines = []
    for key, value in summary.items():
        if value is None:
            text = "-"
        elif key.endswith("_stamp_s"):
            text = f"{value:.9f}"
        elif isinstance(value, float):
            text = f"{value:.6g}"
        else:
            text = str(value)
        lines.append(f"{key:24s} {text}")
    return "\n".join(lines)
