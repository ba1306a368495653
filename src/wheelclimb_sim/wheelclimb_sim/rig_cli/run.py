"""``wheelclimb-rig run``: one run of the rig, its summary when it has ended."""

from __future__ import annotations

import argparse
import json
import sys

from wheelclimb_sim.rig.messages import START_RUN_SERVICE, STOP_RUN_SERVICE
from wheelclimb_sim.rig.start_run import INPUT_SHAPES, format_summary, request_fields, run_summary
from wheelclimb_sim.rig_cli.client import SERVICE_WAIT_S, STOP_WAIT_S, NoAnswerError, RigClient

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
            "5 s is gone (exit 1). Ctrl-C or a run given up stops the run (StopRun). Exit 0: "
            "the run completed; 1: refused, stopped or given up; 2: bad options or no service."
        ),
    )
    parser.add_argument(
        "--params", default="", help="parameter set (scale_rig, full_scale, a YAML path); "
        "empty: the rig's parameter_set"
    )  # fmt: skip
    parser.add_argument("--run-id", default="", help="run id; empty: the rig names the run")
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
        "--wait-s", type=float, default=SERVICE_WAIT_S, help="longest wait for the service [s]"
    )
    parser.add_argument(
        "--answer-s", type=float, default=ANSWER_WAIT_S, help="longest wait for the answer [s]"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from wheelclimb_msgs.srv import StartRun, StopRun

    fields = request_fields(args)
    fields["input_shape"] = getattr(StartRun.Request, f"INPUT_{fields['input_shape'].upper()}")
    with RigClient() as rig:
        try:
            response = rig.call(
                StartRun, START_RUN_SERVICE, StartRun.Request(**fields), args.wait_s, args.answer_s
            )
        except (NoAnswerError, KeyboardInterrupt) as why:
            # The run may still be going: stop it (bounded), unless the rig is gone.
            stopped = ""
            if not getattr(why, "gone", False):
                try:
                    rig.call(StopRun, STOP_RUN_SERVICE, StopRun.Request(), STOP_WAIT_S, STOP_WAIT_S)
                    stopped = "; run stopped"
                except TimeoutError:
                    stopped = "; StopRun unanswered"
            reason = str(why) or "interrupted"
            print(f"wheelclimb-rig run: error: {reason}{stopped}", file=sys.stderr)
            return 1
    summary = run_summary(response)
    print(json.dumps(summary) if args.json else format_summary(summary))
    return 0 if summary["success"] else 1
