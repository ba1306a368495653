"""Imu-to-screen latency through the live view, beside a plain rclpy subscriber, in one run.

Run (built workspace, ``make setup`` for the node.js client):
``. ./env.sh && python src/wheelclimb_view/benchmarks/bench_view_latency.py``.

On a private ROS domain over loopback, this process publishes sensor_msgs/Imu at ``--rate-hz``
into a ``diagnostics_node`` process, which answers each with a stamped lateral velocity. Two
receivers of that same answer, on the same run:

- baseline: a plain rclpy subscription in this process (Imu -> diagnostics_node -> rclpy);
- the view: a ``live_view`` process bridging it to a Foxglove WebSocket client
  (test/foxglove_client, @foxglove/ws-protocol under node.js), the screen's end of the chain
  (Imu -> diagnostics_node -> live_view -> WebSocket -> client).

Per message, latency is the receipt's wall-clock time (CLOCK_REALTIME in both processes) minus
the Imu's publication time, matched by stamp. Prints p50 and p99 of both and the view's excess.
The first ``--skip`` answers (discovery, warm-up) are not counted.
"""

from __future__ import annotations

import argparse
import os
import random
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "test"))
VELOCITY = "/wheelclimb/lateral_velocity"


def percentiles(name: str, latencies_ns: np.ndarray, expected: int) -> float:
    """Print p50 and p99 [ms]; return p99."""
    p50, p99 = np.percentile(latencies_ns * 1e-6, [50, 99])
    print(f"  {name:<52} p50 {p50:7.3f} ms   p99 {p99:7.3f} ms   "
          f"({latencies_ns.size} of {expected} answers)")  # fmt: skip
    return p99


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rate-hz", type=float, default=400.0, help="Imu rate (the rig's)")
    parser.add_argument("--samples", type=int, default=4000)
    parser.add_argument("--skip", type=int, default=400, help="first answers not counted")
    args = parser.parse_args()
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 100)))
    import rclpy
    from foxglove_support import client_missing, free_port, read_seen, start_client, stop_client
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from ros_support import node_executable, start, stop
    from sensor_msgs.msg import Imu
    from wheelclimb_diag.velocity_shapes import GENERIC_SHAPES, velocity_and_acceleration

    if client_missing():
        raise SystemExit(f"bench_view_latency: {client_missing()}")
    port = free_port()
    env = dict(os.environ)
    processes = [
        start([node_executable("wheelclimb_diag", "diagnostics_node")], env),
        start([node_executable("wheelclimb_view", "live_view"), "--ros-args",
               "-p", f"port:={port}"], env),
    ]  # fmt: skip
    rclpy.init()
    node = rclpy.create_node("wheelclimb_bench_view_latency")
    reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    publisher = node.create_publisher(Imu, "/wheelclimb/imu", reliable)
    received: dict[int, int] = {}

    def on_velocity(message) -> None:
        now = time.time_ns()
        received.setdefault(message.header.stamp.sec * 10**9 + message.header.stamp.nanosec, now)

    subscription = node.create_subscription(Vector3Stamped, VELOCITY, on_velocity, reliable)
    out = Path(tempfile.mkdtemp(prefix="bench_view_latency_")) / "client.jsonl"
    client = None
    sent: dict[int, int] = {}
    t_s = np.arange(args.samples) / args.rate_hz
    _, accel = velocity_and_acceleration(t_s, 2.0, GENERIC_SHAPES["double"])
    accel += np.random.default_rng(0).normal(0.0, 0.05, t_s.size)
    print(f"Imu -> lateral velocity at {args.rate_hz:g} Hz, {args.samples} messages, "
          f"domain {os.environ['ROS_DOMAIN_ID']}:")  # fmt: skip
    try:
        deadline = time.monotonic() + 60.0
        while not (
            publisher.get_subscription_count()
            and subscription.get_publisher_count()
            and node.count_subscribers(VELOCITY) >= 2  # this process's and live_view's
        ):
            rclpy.spin_once(node, timeout_sec=0.05)
            if time.monotonic() > deadline:
                raise RuntimeError("diagnostics_node or live_view did not come up within 60 s")
        # live_view's server is up before its subscriptions are: the client connects at once.
        client = start_client(f"ws://127.0.0.1:{port}", out, VELOCITY)
        while VELOCITY not in read_seen(out).channels:
            time.sleep(0.1)
            if time.monotonic() > deadline or client.poll() is not None:
                raise RuntimeError(f"the client saw no {VELOCITY} channel: {out.read_text()}")
        time.sleep(1.0)  # the client's subscription reaches the server
        message = Imu()
        message.header.frame_id = "wheelset"
        start_s = time.perf_counter()
        for i, a in enumerate(accel.tolist()):
            key = round((1.0 + i / args.rate_hz) * 1e9)
            message.header.stamp.sec, message.header.stamp.nanosec = divmod(key, 10**9)
            message.linear_acceleration.y = a
            sent[key] = time.time_ns()
            publisher.publish(message)
            while (remaining := start_s + (i + 1) / args.rate_hz - time.perf_counter()) > 0.0:
                rclpy.spin_once(node, timeout_sec=remaining)
        drain = time.monotonic() + 1.0
        while time.monotonic() < drain:
            rclpy.spin_once(node, timeout_sec=0.01)
    finally:
        stop_client(client)
        node.destroy_node()
        rclpy.try_shutdown()
        for process in processes:
            stop(process)
    keys = sorted(sent)[args.skip :]
    expected = len(keys)
    screen = {t: r for t, r, _ in read_seen(out).of(VELOCITY)}
    plain = np.array([received[k] - sent[k] for k in keys if k in received])
    view = np.array([screen[k] - sent[k] for k in keys if k in screen])
    plain_p99 = percentiles("baseline: plain rclpy subscriber", plain, expected)
    view_p99 = percentiles("live_view -> Foxglove WebSocket client (node.js)", view, expected)
    print(f"  view's added latency at p99: {view_p99 - plain_p99:+.3f} ms")


if __name__ == "__main__":
    main()
