"""Faults between the train and the control car, many tries each (issue 20.4, issue 21.2): how
soon the campaign stops fail-safe, beside the bound it states (liveness.LivenessSettings).

Run as root: ``. ./env.sh && python src/wheelclimb_campaign/benchmarks/link_faults.py
[--tries 10] [--kill-tries 5]`` (about 4-6 minutes). Makes two network namespaces joined by a
veth pair of its own (test/two_hosts.py; removed at the end, also on failure), the train side
in one (rig_node real time, diagnostics_node, criteria_node, the recorder), the campaign in the
other, discovery limited to that link, and prints per fault every try's stop latency, how many
stopped fail-safe within the bound, and whether the train's bag holds every sample the rig
published. Faults: no rig_node at all (the campaign must exit within 10 s), the link down 2 s
mid-run, rig_node killed (SIGKILL) during a run and between runs (restarted after each).
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "test"))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(101, 200)))

import two_hosts  # noqa: E402
from ros_support import ctrl_c, node_executable  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402

LINK_DOWN_S = 2.0
#: (fault, bound [s] from the fault to the stop, where it comes from)
BOUNDS = {
    "link down mid-run": (1.5, "the rig's samples silent 0.75 s in a run, the loop's"),
    "rig killed during a run": (5.0, "issue 21; the samples silent 0.75 s"),
    "rig killed between runs": (5.0, "issue 21; the rig's status silent 2 s"),
}


def stop_after(observer, since_s: float, fault_s: float) -> tuple[float | None, str]:
    """Seconds from the fault to the campaign's fail-safe stop event (None: no such stop)."""
    stops = two_hosts.events(observer, since_s, "stop")
    if not stops or stops[0]["kind"] != "fail_safe":
        return None, str(stops)
    return stops[0]["t"] - fault_s, stops[0]["reason"]


def no_rig_default(hosts: two_hosts.HostPair, out: Path) -> None:
    """A campaign with nothing on the other side of the link, its default wait."""
    start = time.monotonic()
    command = [node_executable("wheelclimb_campaign", "wheelclimb-campaign"), "run",
               "--speeds-mps", "2", "--out", out / "norig", "--json"]  # fmt: skip
    process, output = hosts.start("car", command)
    process.wait(timeout=60)
    time.sleep(0.1)
    last = output.lines[-1][1] if output.lines else ""
    print(f"no rig_node: exit code {process.returncode} after {time.monotonic() - start:.1f} s "
          f"(bound 10 s): {last}", flush=True)  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tries", type=int, default=10, help="link-down tries")
    parser.add_argument("--kill-tries", type=int, default=5, help="rig kills of each kind")
    args = parser.parse_args()
    why = two_hosts.unavailable()
    if why is not None:
        print(f"link_faults: {why}", file=sys.stderr)
        return 2
    out = Path(tempfile.mkdtemp(prefix="wheelclimb_link_faults_"))
    hosts = two_hosts.HostPair(dict(os.environ, PYTHONUNBUFFERED="1"))
    latencies: dict[str, list[float | None]] = {fault: [] for fault in BOUNDS}
    try:
        no_rig_default(hosts, out)
        train = two_hosts.Train(hosts, node_executable)
        if not train.rig_out.wait_for("rig ready", 300.0):
            raise RuntimeError(train.rig_out.text())
        observer = hosts.observe()[1]
        bag = out / "train_bag"
        recorder, recorder_out = hosts.start("train", [
            node_executable("wheelclimb_bag", "wheelclimb-bag"), "record", "-o", bag,
            "/wheelclimb/imu", "/wheelclimb/wheel_forces", "/wheelclimb/state"])  # fmt: skip
        if not recorder_out.wait_for("recording /wheelclimb/imu", 60.0):
            raise RuntimeError(recorder_out.text())
        for i in range(args.tries):
            since, process, output = two_hosts.in_a_run(
                hosts, node_executable, observer, out / f"link{i}", f"link{i}", "2"
            )
            time.sleep(0.3)  # samples flowing
            down_s = two_hosts.link_down(hosts, LINK_DOWN_S)
            two_hosts.finish(process, output)
            latency, reason = stop_after(observer, since, down_s)
            latencies["link down mid-run"].append(latency)
            print(f"link down mid-run, try {i + 1}: stop after {latency} s: {reason}", flush=True)
            train.rig_out.wait_for(f"run link{i}-01-2mps", 10.0)
        ctrl_c(recorder)
        with Reader(bag) as reader:
            recorded = {c.topic: c.msgcount for c in reader.connections}
        published = sum(n for n, _ in train.runs("link").values())
        for i in range(args.kill_tries):
            for fault in ("rig killed during a run", "rig killed between runs"):
                during = fault.endswith("during a run")
                label = f"kill{i}{'during' if during else 'between'}"
                if during:
                    since, process, output = two_hosts.in_a_run(
                        hosts, node_executable, observer, out / label, label, "2"
                    )
                    time.sleep(0.3)
                else:
                    since = time.monotonic()
                    process, output = two_hosts.start_campaign(
                        hosts, node_executable, "car", out / label, label, *two_hosts.QUIET
                    )
                    train.rig_out.wait_for(f"run {label}-01-2mps", 150.0)  # settling
                train.rig.send_signal(signal.SIGKILL)
                killed_s = time.monotonic()
                two_hosts.finish(process, output)
                latency, reason = stop_after(observer, since, killed_s)
                if latency is None:
                    reason = output.text()[-2000:]
                latencies[fault].append(latency)
                print(f"{fault}, try {i + 1}: stop after {latency} s: {reason}", flush=True)
                # A new rig's stamps start again at 0: new consumers too, or the criteria node
                # reports time going backwards (ERROR) and stops the next try before its fault.
                train.rig.wait()
                ctrl_c(train.diagnostics)
                ctrl_c(train.criteria)
                train = two_hosts.Train(hosts, node_executable)
                train.rig_out.wait_for("rig ready", 300.0)
    finally:
        hosts.remove()
    print()
    print("| fault | tries | stopped fail-safe within the bound | bound [s] | from | "
          "stop after the fault [s]: median, max |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for fault, values in latencies.items():
        bound, source = BOUNDS[fault]
        known = sorted(v for v in values if v is not None)
        within = sum(0.0 < v <= bound for v in known)  # not before the fault (another cause)
        spread = f"{known[len(known) // 2]:.2f}, {known[-1]:.2f}" if known else "-"
        print(f"| {fault} | {len(values)} | {within} of {len(values)} | {bound:g} | {source} | "
              f"{spread} |")  # fmt: skip
    print()
    imu, forces = recorded.get("/wheelclimb/imu", 0), recorded.get("/wheelclimb/wheel_forces", 0)
    print(f"train's bag over the {args.tries} link-down tries: {imu} Imu and {forces} force "
          f"samples recorded, {published} published by the rig: "
          f"{'complete' if imu == forces == published else 'INCOMPLETE'}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
