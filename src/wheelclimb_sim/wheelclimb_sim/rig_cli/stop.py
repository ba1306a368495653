"""``wheelclimb-rig stop``: end the run in progress (StopRun)."""

from __future__ import annotations

import argparse
import json
import sys

from wheelclimb_sim.rig.messages import STOP_RUN_SERVICE
from wheelclimb_sim.rig_cli.client import (
    SERVICE_WAIT_S,
    STOP_WAIT_S,
    NoAnswerError,
    RigClient,
    seconds,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "stop",
        help="end the run in progress (StopRun)",
        description=(
            f"Calls {STOP_RUN_SERVICE} (wheelclimb_msgs/srv/StopRun) and prints the rig's "
            "answer. Waits at most --wait-s for the service, then exits 2 with one line, and "
            f"{STOP_WAIT_S:g} s for the answer, then exits 1 with one line. Exit 0 when the rig "
            "answered, also with no run in progress (its message says so)."
        ),
    )
    parser.add_argument(
        "--wait-s", type=seconds, default=SERVICE_WAIT_S, help="longest wait for the service [s]"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=stop)


def stop(args: argparse.Namespace) -> int:
    from wheelclimb_msgs.srv import StopRun

    with RigClient() as rig:
        try:
            response = rig.call(
                StopRun, STOP_RUN_SERVICE, StopRun.Request(), args.wait_s, STOP_WAIT_S
            )
        except NoAnswerError as error:  # a TimeoutError, an OSError: not the exit 2 of no service
            print(f"wheelclimb-rig stop: error: {error}", file=sys.stderr)
            return 1
    answer = {"success": response.success, "run_id": response.run_id, "message": response.message}
    print(json.dumps(answer) if args.json else response.message)
    return 0
