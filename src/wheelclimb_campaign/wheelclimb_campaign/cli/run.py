"""``wheelclimb-campaign run``: step the forward speed from run to run over a perturbed track
section until the live alarm says the derailment limit is near (report 4.6).

Against a running ``rig_node`` and ``diagnostics_node`` (and ``criteria_node`` for the pulse
verdicts): each run is started through StartRun, recorded as a bag, and judged from the alarms
stamped within it. Step up while the alarm stays NORMAL or SINGLE_PEAK; stop at the first MARGINAL
(the last speed before it is the safe one), at once on CLIMBING or DERAILING, and fail-safe (never
stepping up) when the alarm is STALE or absent, a node reports ERROR, a run's result is missing or
late, or the run ids disagree. Writes ``campaign.json``, ``campaign.md``, ``lateral_velocity.png``,
``peaks_vs_speed.png`` and ``runs/<run id>/`` (bags) into ``--out``. ``--json`` prints
``{"stopped_at_mps", "reason", "safe_speed_mps", "runs": [{"speed_mps", "alarm", "peaks",
"truth"}]}``. Exit code 0, or 3 after a fail-safe stop.

``--operator``: a real train, no rig: the next speed is announced, the operator says when the
run starts and ends (Enter, or "start"/"end" on /wheelclimb/campaign/operator).
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path


def register(subparsers) -> None:
    from wheelclimb_campaign.settings import CampaignSettings

    parser = subparsers.add_parser(
        "run",
        help="step the speed from run to run until the alarm says the limit is near",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--params", default="scale_rig", help="parameter set (name or YAML path)")
    parser.add_argument("--speeds-mps", type=float, nargs="+", required=True,
                        help="forward speeds, rising, one run each [m/s]")  # fmt: skip
    parser.add_argument("--yaw-deg", type=float, default=0.0,
                        help="angle of attack, report convention: positive steers the climbing "
                        "wheel into its rail [deg]")  # fmt: skip
    parser.add_argument("--misalignment-mm", type=float, default=0.0,
                        help="perturbed section: lateral misalignment toward the climbing (right) "
                        "rail [mm]")  # fmt: skip
    parser.add_argument("--misalignment-length-m", type=float, default=1.0,
                        help="its length along the track [m]")  # fmt: skip
    parser.add_argument(
        "--force-n",
        type=float,
        default=0.0,
        help="optional lateral force pulse toward the climbing rail [N]",
    )
    parser.add_argument("--hold-s", type=float, default=0.1, help="its hold time [s]")
    parser.add_argument("--duration-s", type=float, default=1.0, help="each run's length [s]")
    parser.add_argument("--out", type=Path, required=True, help="report folder")
    parser.add_argument("--label", default="campaign", help="run ids start with it")
    parser.add_argument("--no-record", action="store_true", help="no bag per run")
    parser.add_argument("--operator", action="store_true",
                        help="a real train: the operator starts and ends each run")  # fmt: skip
    parser.add_argument(
        "--result-margin-s",
        type=float,
        default=CampaignSettings.result_margin_s,
        help="wall time a run's result may take beyond its duration [s]",
    )
    parser.add_argument(
        "--wait-s",
        type=float,
        default=CampaignSettings.wait_s,
        help="longest wait at the start for the rig and the diagnostics [s]",
    )
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from wheelclimb_campaign.settings import CampaignSettings

    settings = CampaignSettings(
        speeds_mps=tuple(args.speeds_mps),
        params=args.params,
        yaw_rad=math.radians(args.yaw_deg),
        track_misalignment_m=-1e-3 * args.misalignment_mm,  # REP-103: the right rail at -y
        track_misalignment_length_m=args.misalignment_length_m,
        force_n=args.force_n,
        hold_s=args.hold_s,
        duration_s=args.duration_s,
        result_margin_s=args.result_margin_s,
        wait_s=args.wait_s,
        label=args.label,
    )
    if args.out.exists() and any(args.out.iterdir()):
        raise ValueError(f"{args.out} is not empty: choose a new report folder")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    import rclpy

    from wheelclimb_campaign.plots import write_plots
    from wheelclimb_campaign.progress import ProgressBar
    from wheelclimb_campaign.report import write_report
    from wheelclimb_campaign.ros.node import CampaignNode, run_campaign
    from wheelclimb_campaign.rules import FAIL_SAFE
    from wheelclimb_campaign.simulator import simulator_model

    rclpy.init()
    node = CampaignNode(operator=args.operator)
    progress = ProgressBar(len(settings.speeds_mps))
    try:
        campaign = run_campaign(node, settings, args.out, not args.no_record, progress)
    except RuntimeError as error:
        raise ValueError(str(error)) from None
    finally:
        progress.close()
        node.destroy_node()
        rclpy.try_shutdown()
    report = write_report(campaign, args.out, model=simulator_model())
    write_plots(campaign, args.out)
    result = campaign.result()
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{settings.describe()}\nreason: {report['reason']}")
        for r in result["runs"]:
            print(f"  {r['speed_mps']:6g} m/s  alarm {r['alarm']:<15} peaks {r['peaks']}  "
                  f"truth {r['truth']}")  # fmt: skip
        print(f"safe speed: {result['safe_speed_mps']} m/s; report in {args.out}")
    failed = campaign.stop is not None and campaign.stop.kind == FAIL_SAFE
    return 3 if failed else 0
