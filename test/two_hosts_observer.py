"""The control car's observer for the two-host tests: prints JSON lines, each with ``t``, the
monotonic arrival time [s] (one clock for every namespace of the machine): the campaign's events
(/wheelclimb/campaign/status) and ``{"event": "first_sample"}`` for the first Imu sample after
each start_run. Ends on SIGINT or SIGTERM."""

from __future__ import annotations

import json
import time

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import Imu
from std_msgs.msg import String


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("two_hosts_observer")
    waiting = [False]

    def say(event: dict) -> None:
        print(json.dumps(dict(event, t=time.monotonic())), flush=True)

    def on_status(message: String) -> None:
        event = json.loads(message.data)
        waiting[0] = waiting[0] or event["event"] == "start_run"
        say(event)

    def on_imu(_: Imu) -> None:
        if waiting[0]:
            waiting[0] = False
            say({"event": "first_sample"})

    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
    node.create_subscription(String, "/wheelclimb/campaign/status", on_status, latched)
    node.create_subscription(Imu, "/wheelclimb/imu", on_imu, qos_profile_sensor_data)
    say({"event": "ready"})
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
