"""A listener for the long-running playback checks: prints JSON lines, each with ``t``, the
monotonic arrival time [s]: ``{"alarm": ...}`` for every /wheelclimb/alarm (state, stamp [ns],
peaks [m/s], reason) and ``{"diagnostics": ...}`` for every /diagnostics status of the
diagnostics node (its key values). Ends on SIGINT."""

from __future__ import annotations

import json
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from wheelclimb_diag.diagnostics_node import STATUS_NAME
from wheelclimb_sim.spin import spin_node

from wheelclimb_msgs.msg import DerailmentAlarm


def say(event: dict) -> None:
    print(json.dumps(dict(event, t=time.monotonic())), flush=True)


def on_alarm(message: DerailmentAlarm) -> None:
    stamp_ns = message.header.stamp.sec * 10**9 + message.header.stamp.nanosec
    peaks = list(message.peak_lateral_velocity_mps)
    say({"alarm": {"state": message.state, "stamp_ns": stamp_ns, "peaks": peaks,
                   "reason": message.reason}})  # fmt: skip


def on_diagnostics(message: DiagnosticArray) -> None:
    for status in message.status:
        if status.name == STATUS_NAME:
            say({"diagnostics": {kv.key: kv.value for kv in status.values}})


def make_node():
    """The listener node; rclpy must be initialised."""
    node = rclpy.create_node("alarm_listener")
    latched = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
    node.create_subscription(DerailmentAlarm, "/wheelclimb/alarm", on_alarm, latched)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 100)
    return node


if __name__ == "__main__":
    raise SystemExit(spin_node(make_node))
