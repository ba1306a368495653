"""Campaigns on the simulated rig (issue 13 "Campaign on the simulated rig"): where each stops,
the simulator's truth at that speed and at every earlier one, and how many reached a complete
derailment before stopping.

Run: ``. ./env.sh && python src/wheelclimb_campaign/benchmarks/campaigns.py [--out DIR]``
(about 2-3 minutes). Starts rig_node (real time), diagnostics_node and criteria_node on a
domain of its own (loopback only), then runs one campaign per (yaw, track perturbation) of the
grid below, speeds 2 to 8 m/s, through the same code as ``wheelclimb-campaign run``; prints a
Markdown table and the simulator's commit the figures came from, and writes each campaign's
report folder under ``--out``. It runs unchanged on whatever simulator the tree holds.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(101, 200)))

SPEEDS_MPS = (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0)
#: (yaw, report convention [deg], misalignment toward the climbing rail [mm], its length [m])
GRID = (
    (0.0, 2.0, 1.0),
    (0.0, 3.0, 0.5),
    (-1.0, 2.0, 1.0),
    (-1.0, 3.0, 0.5),
    (1.0, 2.0, 1.0),
    (1.0, 3.0, 0.5),
)
UNSAFE = {"marginal", "complete"}
START_WAIT_S = 120.0  # the nodes start with the script: the rig's first start may take a minute


def executable(package: str, name: str) -> str:
    from ament_index_python.packages import get_package_prefix

    return str(Path(get_package_prefix(package)) / "lib" / package / name)


def start_nodes(real_time_factor: float) -> list[subprocess.Popen]:
    commands = [
        [executable("wheelclimb_sim", "rig_node"), "--ros-args",
         "-p", f"real_time_factor:={real_time_factor}"],
        [executable("wheelclimb_diag", "diagnostics_node")],
        [executable("wheelclimb_diag", "criteria_node")],
    ]  # fmt: skip
    return [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for c in commands]  # fmt: skip


def summary_row(label: str, result: dict) -> tuple[str, int]:
    """A Markdown row of one campaign, and 1 if it reached a complete derailment."""
    runs = result["runs"]
    truths = " ".join(f"{r['speed_mps']:g}:{r['truth']}" for r in runs)
    alarms = " ".join(f"{r['speed_mps']:g}:{r['alarm']}" for r in runs)
    complete = any(r["truth"] == "complete" for r in runs)
    passed_unsafe = [r["speed_mps"] for r in runs[:-1] if r["truth"] in UNSAFE]
    note = ""
    if passed_unsafe:
        speeds = " ".join(f"{v:g}" for v in passed_unsafe)
        note = f"stepped up past {speeds} m/s (truth marginal or complete, the alarm missed it); "
    if runs and runs[-1]["truth"] == "complete":
        before = [r["truth"] for r in runs[:-1]]
        if not any(t in UNSAFE for t in before):
            last_safe = runs[-2]["speed_mps"] if len(runs) > 1 else None
            note += (f"no marginal speed between {last_safe:g} and {runs[-1]['speed_mps']:g} m/s"
                     if last_safe is not None else "complete at the first speed")  # fmt: skip
    stopped = result["stopped_at_mps"]
    safe = result["safe_speed_mps"]
    return (
        f"| {label} | {'-' if stopped is None else f'{stopped:g}'} | "
        f"{'-' if safe is None else f'{safe:g}'} | {result['reason']} | {alarms} | {truths} | "
        f"{'yes' if complete else 'no'} | {note} |",
        int(complete),
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="report folders (default: a temporary one)")
    parser.add_argument("--real-time-factor", type=float, default=1.0, help="rig pace")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="wheelclimb_campaigns_"))

    import rclpy
    from wheelclimb_campaign.report import write_report
    from wheelclimb_campaign.ros.node import CampaignNode, run_campaign
    from wheelclimb_campaign.settings import CampaignSettings
    from wheelclimb_campaign.simulator import simulator_model

    model = simulator_model()
    processes = start_nodes(args.real_time_factor)
    rclpy.init()
    rows, completes = [], 0
    start = time.perf_counter()
    try:
        for yaw_deg, amplitude_mm, length_m in GRID:
            label = f"yaw {yaw_deg:+g} deg, {amplitude_mm:g} mm over {length_m:g} m"
            settings = CampaignSettings(
                speeds_mps=SPEEDS_MPS,
                yaw_rad=math.radians(yaw_deg),
                track_misalignment_m=-1e-3 * amplitude_mm,
                track_misalignment_length_m=length_m,
                label=f"yaw{yaw_deg:+g}_{amplitude_mm:g}mm_{length_m:g}m",
                wait_s=START_WAIT_S,
            )
            node = CampaignNode()
            try:
                campaign = run_campaign(node, settings, out / settings.label, record=True)
            finally:
                node.destroy_node()
            result = write_report(campaign, out / settings.label, model=model)
            row, complete = summary_row(label, result)
            rows.append(row)
            completes += complete
            print(f"done: {label}: {result['reason']}", file=sys.stderr, flush=True)
    finally:
        rclpy.try_shutdown()
        for process in processes:
            process.send_signal(2)
        for process in processes:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
    elapsed = time.perf_counter() - start
    print(f"simulator: {model}")
    print(f"{len(rows)} campaigns, speeds {' '.join(f'{v:g}' for v in SPEEDS_MPS)} m/s, "
          f"{elapsed:.0f} s; reports in {out}")  # fmt: skip
    print()
    print(
        "| campaign | stopped at [m/s] | safe [m/s] | reason | alarm per speed | truth per speed "
        "| complete reached | note |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for row in rows:
        print(row)
    print()
    print(f"campaigns that reached a complete derailment before stopping: {completes} of "
          f"{len(rows)} (aim: none)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
