"""``wheelclimb-rig run``: one run of the rig, its summary when it has ended."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from wheelclimb_sim.rig.messages import START_RUN_SERVICE, STOP_RUN_SERVICE
from wheelclimb_sim.rig.start_run import (
    INPUT_SHAPES,
    format_summary,
    request_fields,
    run_summary,
    shell_run_id,
    stop_decision,
)
from wheelclimb_sim.rig_cli.client import (
    SERVICE_WAIT_S,
    STOP_WAIT_S,
    NoAnswerError,
    RigClient,
    seconds,
)

#: Default longest wait for the run's answer [s]: the rig answers once its last sample is out,
#: duration / real_time_factor after the simulation (seconds on the elastic model).
ANSWER_WAIT_S = 60.0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run",
        help="one run of a running rig_node (StartRun), its summary when it has ended",
        description=(
            f"Calls {START_RUN_SERVICE} (wheelclimb_msgs/srv/StartRun) on a running "
            "rig_node, waits for the run to end and prints its summary: the truth (the "
            "simulator's outcome), the first and last sample stamps, the sample count. Waits at "
            "most --wait-s for the service (then exit 2) and --answer-s for the answer (then "
            "exit 1), with one line saying which; a rig whose status on /diagnostics stops for "
            "5 s is gone (exit 1). A rig busy with another run is left alone (exit 1). Ctrl-C or "
            "a run given up stops the run (StopRun) when the rig's status says it is this one. "
            "Exit 0: the run completed; 1: refused, busy, stopped or given up; 2: bad options or "
            "no service."
        ),
    )
    parser.add_argument(
        "--params", default="", help="parameter set (scale_rig, full_scale, a YAML path); "
        "empty: the rig's parameter_set"
    )  # fmt: skip
    parser.add_argument(
        "--run-id", default="", help="run id (it fixes the run's noise); empty: "
        "shell-<UTC time>-<pid>, this command's own"
    )  # fmt: skip
    parser.add_argument(
        "--process", choices=("B", "C"), default="B", help="B: yaw locked; C: yaw free"
    )
    parser.add_argument(
        "--speed-mps", type=float, default=0.0, help="forward speed; 0: the set's [m/s]"
    )
    parser.add_argument(
        "--yaw-deg",
        type=float,
        default=0.0,
        help="angle of attack, report convention (positive steers the climbing, right, wheel "
        "into its rail) [deg]",
    )
    parser.add_argument("--input", choices=INPUT_SHAPES, default="pulse", help="force input")
    parser.add_argument(
        "--force-n", type=float, default=0.0, help="force amplitude toward the right rail [N]"
    )
    parser.add_argument("--rise-s", type=float, default=0.0, help="force rise time [s]")
    parser.add_argument("--hold-s", type=float, default=0.1, help="force hold time [s]")
    parser.add_argument("--release-s", type=float, default=0.0, help="force release time [s]")
    parser.add_argument(
        "--misalignment-mm",
        type=float,
        default=0.0,
        help="perturbed track section: lateral misalignment amplitude (+ left); 0: none [mm]",
    )
    parser.add_argument("--misalignment-length-m", type=float, default=1.0, help="its length [m]")
    parser.add_argument(
        "--duration-s", type=float, default=0.0, help="simulated time; 0: the rig's default [s]"
    )
    parser.add_argument(
        "--wait-s", type=seconds, default=SERVICE_WAIT_S, help="longest wait for the service [s]"
    )
    parser.add_argument(
        "--answer-s", type=seconds, default=ANSWER_WAIT_S, help="longest wait for the answer [s]"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from wheelclimb_msgs.srv import StartRun, StopRun

    fields = request_fields(args)
    fields["input_shape"] = getattr(StartRun.Request, f"INPUT_{fields['input_shape'].upper()}")
    own = fields["run_id"] = fields["run_id"] or shell_run_id(time.time(), os.getpid())
    with RigClient() as rig:
        rig.service(StartRun, START_RUN_SERVICE, args.wait_s)
        running = rig.status()
        if running:  # another run's StartRun would queue ours behind it
            print(f"wheelclimb-rig run: error: rig busy with run {running}", file=sys.stderr)
            return 1
        try:
            response = rig.call(
                StartRun, START_RUN_SERVICE, StartRun.Request(**fields), args.wait_s, args.answer_s
            )
        except (NoAnswerError, KeyboardInterrupt) as why:
            # The run may still be going: stop it (bounded) if the rig says it is this one.
            reason = str(why) or "interrupted"
            note = "" if getattr(why, "gone", False) else stop_decision(own, rig.status())
            if note is None:
                try:
                    rig.call(StopRun, STOP_RUN_SERVICE, StopRun.Request(), STOP_WAIT_S, STOP_WAIT_S)
                    note = f"run {own} stopped"
                except TimeoutError:
                    note = "StopRun unanswered"
            print(f"wheelclimb-rig run: error: {reason}" + (f"; {note}" if note else ""),
                  file=sys.stderr)  # fmt: skip
            return 1
    summary = run_summary(response)
    print(json.dumps(summary) if args.json else format_summary(summary))
    return 0 if summary["success"] else 1
