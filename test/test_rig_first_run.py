"""rig_node's first run is not published into nothing: a StartRun that arrives while nothing
subscribes to the Imu waits (``first_run_subscriber_wait_s``) until it has a subscription and
every one known on the Imu and the wheel forces is matched and held: each sample reaches them."""

from __future__ import annotations

import pytest

rclpy = pytest.importorskip("rclpy", reason="system tests need the built workspace (make test)")

from ros_support import spin_until, start, stop  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_a_run_started_before_the_imu_subscription_matched_arrives_whole(executable, ros_env):
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    from wheelclimb_msgs.msg import WheelRailForces
    from wheelclimb_msgs.srv import StartRun

    rig = start([executable("wheelclimb_sim", "rig_node"), "--ros-args",
                 "-p", "real_time_factor:=0.0",
                 "-p", "first_run_subscriber_wait_s:=30.0"], ros_env)  # fmt: skip
    rclpy.init()
    node = rclpy.create_node("rig_first_run_test")
    try:
        client = node.create_client(StartRun, "/wheelclimb/start_run")
        assert client.wait_for_service(timeout_sec=120.0), "start_run never appeared"
        # The run asked for while nothing subscribes to the Imu, the subscription made a second
        # later: the rig, publishing as fast as it can, would be done long before.
        future = client.call_async(StartRun.Request(forward_speed_mps=3.0, duration_s=0.5))
        spin_until(node, lambda: False, 1.0)
        assert not future.done(), future.result()
        keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                              reliability=ReliabilityPolicy.RELIABLE)  # fmt: skip
        forces: list[WheelRailForces] = []
        node.create_subscription(WheelRailForces, "/wheelclimb/wheel_forces", forces.append,
                                 keep_all)  # fmt: skip
        spin_until(node, lambda: False, 1.5)  # > the 1 s hold: forces alone do not start it
        assert not future.done(), "published before the Imu had a subscriber"
        imu: list[Imu] = []
        node.create_subscription(Imu, "/wheelclimb/imu", imu.append, keep_all)
        assert spin_until(node, future.done, 60.0), "start_run did not answer"
        reply = future.result()
        assert reply.success, reply.message
        assert spin_until(node, lambda: min(len(imu), len(forces)) >= reply.samples_published, 10.0)
        spin_until(node, lambda: False, 0.3)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        output = stop(rig)
    assert reply.samples_published > 150  # 0.5 s at the rig's 400 Hz
    assert len(imu) == len(forces) == reply.samples_published
    assert imu[0].header.stamp == reply.first_sample_stamp
    assert "first run: subscribers /wheelclimb/imu 1, /wheelclimb/wheel_forces 1 after" in output
    assert "(matched and held; bound 30 s)" in output, output
