"""The campaign's fail-safe over real DDS (issue 13 "Fail-safe"): diagnostics_node killed
mid-campaign, its input stopped, a node in ERROR: the campaign stops within 1 s of the STALE or
ERROR and never starts another run.

Each test runs ``wheelclimb-campaign run`` against rig_node (real time) and diagnostics_node,
lets the first run pass (NORMAL: the campaign steps up), and breaks something during the second.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time

import pytest

rclpy = pytest.importorskip("rclpy", reason="system tests need the built workspace (make test)")

from ros_support import spin_until, start, stop  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]
SPEEDS = ("2", "3", "4")  # 2 mm over 1 m at yaw 0: no flange contact (the model's truth)
#: The watch's heartbeat timeout (liveness.LivenessSettings): the diagnostics node's status is due
#: every 1 s, so a dead node is noticed 2 s after its last status at the latest.
HEARTBEAT_TIMEOUT_S = 2.0
#: The campaign starts with the nodes: the rig's first start (its model compiled, tables built)
#: may take a minute on a loaded machine, longer than a user's campaign waits (wait_s, 4 s).
START_WAIT_S = 120.0
SAMPLE_TIMEOUT_S = 0.75  # liveness.LivenessSettings: the rig's samples silent that long


class Observer:
    """The test's side: the campaign's events, the alarms and the statuses, with arrival times."""

    def __init__(self) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import Imu
        from std_msgs.msg import String

        from wheelclimb_msgs.msg import DerailmentAlarm

        self.node = rclpy.create_node("campaign_test")
        latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
        self.events: list[tuple[float, dict]] = []
        self.alarms: list[tuple[float, int]] = []
        self.errors: list[float] = []
        self.node.create_subscription(
            String, "/wheelclimb/campaign/status",
            lambda m: self.events.append((time.monotonic(), json.loads(m.data))), latched,
        )  # fmt: skip
        self.node.create_subscription(
            DerailmentAlarm, "/wheelclimb/alarm",
            lambda m: self.alarms.append((time.monotonic(), m.state)), latched,
        )  # fmt: skip
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_status, 100)
        self.imu = self.node.create_publisher(Imu, "/wheelclimb/imu", 100)

    def _on_status(self, array) -> None:
        from diagnostic_msgs.msg import DiagnosticStatus

        if any(s.level == DiagnosticStatus.ERROR for s in array.status):
            self.errors.append(time.monotonic())

    def named(self, event: str) -> list[tuple[float, dict]]:
        return [(t, e) for t, e in self.events if e["event"] == event]

    def wait_for_run(self, number: int, timeout_s: float = 150.0) -> None:
        """Wait until the campaign's run ``number`` is under way: a live alarm after its start
        (its samples flow; each run lasts 2 s)."""
        from wheelclimb_msgs.msg import DerailmentAlarm

        def live() -> bool:
            starts = self.named("start_run")
            return len(starts) >= number and any(
                t > starts[number - 1][0] and state != DerailmentAlarm.STALE
                for t, state in self.alarms
            )

        assert spin_until(self.node, live, timeout_s), self.events


@pytest.fixture(scope="module")
def rig_node(ros_env, executable):
    """One rig for the module (its model takes seconds to load); restarted after a test
    killed it."""
    command = [executable("wheelclimb_sim", "rig_node"), "--ros-args",
               "-p", "real_time_factor:=1.0"]  # fmt: skip
    processes = [start(command, ros_env)]

    def alive():
        if processes[-1].poll() is not None:
            processes.append(start(command, ros_env))
        return processes[-1]

    yield alive
    for process in processes:
        stop(process)


@pytest.fixture
def rig(ros_env, executable, tmp_path, rig_node):
    """rig_node and a fresh diagnostics_node running, the campaign started; yields (processes,
    observer, campaign process, report folder)."""
    rig = rig_node()
    diagnostics = start([executable("wheelclimb_diag", "diagnostics_node")], ros_env)
    rclpy.init()
    observer = Observer()
    out = tmp_path / "report"
    campaign = subprocess.Popen(
        [str(executable("wheelclimb_campaign", "wheelclimb-campaign")), "run",
         "--speeds-mps", *SPEEDS, "--misalignment-mm", "2", "--misalignment-length-m", "1.0",
         "--duration-s", "2", "--wait-s", str(START_WAIT_S),
         "--out", str(out), "--json", "--label", "failsafe"],
        env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        yield {"rig": rig, "diagnostics": diagnostics}, observer, campaign, out
    finally:
        if campaign.poll() is None:
            campaign.kill()
            campaign.wait()
        observer.node.destroy_node()
        rclpy.try_shutdown()
        stop(diagnostics)


def finish(observer: Observer, campaign: subprocess.Popen) -> dict:
    """Let the campaign end; its --json result."""
    assert spin_until(observer.node, lambda: campaign.poll() is not None, 60.0), "still running"
    out, err = campaign.communicate()
    assert campaign.returncode == 3, err  # a fail-safe stop
    spin_until(observer.node, lambda: False, 0.3)
    return json.loads(out)


def check_stopped(observer: Observer, result: dict, trigger_s: float, limit_s: float) -> None:
    """One stop event, ``limit_s`` or less after ``trigger_s``; run 2 the last, never a third."""
    (stop_s, event), *more = observer.named("stop")
    assert event["kind"] == "fail_safe", event
    # Both this test and the campaign receive the trigger: either may have it first.
    assert -0.05 <= stop_s - trigger_s <= limit_s, (stop_s - trigger_s, event)
    assert not more
    assert len(observer.named("start_run")) == 2, observer.events
    assert [r["speed_mps"] for r in result["runs"]] == [2.0, 3.0]
    assert result["runs"][0]["alarm"] == "NORMAL"  # the first run passed: the campaign stepped up
    assert result["stopped_at_mps"] == 3.0 and result["safe_speed_mps"] == 2.0
    assert result["reason"].startswith("fail-safe")


def test_diagnostics_node_killed_mid_campaign(rig):
    processes, observer, campaign, _ = rig
    observer.wait_for_run(2)
    processes["diagnostics"].send_signal(signal.SIGKILL)
    killed_s = time.monotonic()
    result = finish(observer, campaign)
    # Nothing says STALE for a dead node: the campaign notices its overdue status (due every
    # 1 s, so STALE 1 s after the last) and stops at once: within 1 s of that.
    check_stopped(observer, result, killed_s, HEARTBEAT_TIMEOUT_S + 0.2)
    assert "diagnostics_node silent" in result["reason"]


def test_a_node_in_error(rig):
    from sensor_msgs.msg import Imu

    _, observer, campaign, out = rig
    observer.wait_for_run(2)
    bad = Imu()
    bad.header.stamp.sec = 10**6  # far from the rig's stamps, so no other issue comes first
    bad.header.frame_id = "wheelset"
    bad.linear_acceleration.y = math.nan
    observer.imu.publish(bad)  # a broken accelerometer: the diagnostics node reports ERROR
    assert spin_until(observer.node, lambda: observer.errors, 10.0)
    result = finish(observer, campaign)
    check_stopped(observer, result, observer.errors[0], 1.0)
    assert "ERROR" in result["reason"]
    report = json.loads((out / "campaign.json").read_text())
    assert report["details"][-1]["decision"] == "fail_safe"
    assert os.path.isdir(out / "runs" / "failsafe-01-2mps")  # each run's bag


def test_its_input_stopped_mid_run(rig):
    from wheelclimb_msgs.msg import DerailmentAlarm

    processes, observer, campaign, _ = rig
    observer.wait_for_run(2)
    processes["rig"].send_signal(signal.SIGKILL)  # the rig dies: no more samples, no result
    killed_s = time.monotonic()
    assert spin_until(
        observer.node,
        lambda: any(
            t > killed_s and state == DerailmentAlarm.STALE for t, state in observer.alarms
        ),
        10.0,
    )
    result = finish(observer, campaign)
    # Either the alarm's STALE (0.5 s after the last sample) without the result within 0.5 s,
    # the rig's samples silent for 0.75 s, or, on a loaded machine whose last status came
    # late, the rig's /diagnostics status silent for 2 s (liveness.LivenessSettings): whichever
    # rule sees it first, within the bound.
    check_stopped(observer, result, killed_s, SAMPLE_TIMEOUT_S + 0.5)
    reasons = ("STALE", "samples stopped", "rig_node silent")
    assert any(reason in result["reason"] for reason in reasons), result["reason"]


def test_operator_mode_steps_on_a_train_without_a_rig(ros_env, executable, tmp_path):
    """No rig: the operator marks each run's start and end; the runs' windows come from the Imu
    stamps between the marks. A single peak steps up, a double peak stops."""
    from std_msgs.msg import String
    from test_diagnostics_node import FS_HZ, Harness, samples

    diagnostics = start([executable("wheelclimb_diag", "diagnostics_node")], ros_env)
    rclpy.init()
    harness = Harness()
    observer = Observer()
    marks = observer.node.create_publisher(String, "/wheelclimb/campaign/operator", 10)
    campaign = subprocess.Popen(
        [str(executable("wheelclimb_campaign", "wheelclimb-campaign")), "run", "--operator",
         "--speeds-mps", "2", "3", "4", "--out", str(tmp_path / "report"), "--json",
         "--no-record", "--wait-s", str(START_WAIT_S)],
        env=ros_env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        harness.wait_for_node()
        for number, (shape, offset_s) in enumerate((("single", 0.0), ("double", 3.0)), start=1):
            assert spin_until(observer.node, lambda n=number: len(observer.named("start_run")) >= n,
                              60.0), observer.events  # fmt: skip
            spin_until(observer.node, lambda: marks.get_subscription_count() > 0, 10.0)
            marks.publish(String(data="start"))
            spin_until(observer.node, lambda: False, 0.3)
            t_s, accel = samples(shape)
            harness.publish_run(t_s + offset_s, accel, rate_hz=FS_HZ)
            marks.publish(String(data="end"))
        result = finish_ok(observer, campaign)
    finally:
        if campaign.poll() is None:
            campaign.kill()
            campaign.wait()
        harness.node.destroy_node()
        observer.node.destroy_node()
        rclpy.try_shutdown()
        stop(diagnostics)
    assert [r["alarm"] for r in result["runs"]] == ["SINGLE_PEAK", "MARGINAL"]
    assert result["stopped_at_mps"] == 3.0 and result["safe_speed_mps"] == 2.0
    # Fig 4.16's double peak passes through CLIMBING (no return after the first peak): the
    # campaign stops there, at once, before the MARGINAL.
    assert "CLIMBING" in result["reason"] and result["runs"][0]["truth"] is None


def finish_ok(observer: Observer, campaign: subprocess.Popen) -> dict:
    assert spin_until(observer.node, lambda: campaign.poll() is not None, 60.0), "still running"
    out, err = campaign.communicate()
    assert campaign.returncode == 0, err
    return json.loads(out)


def test_the_campaign_hears_a_sensor_data_imu():
    """Issue 13 review: the campaign took the Imu reliable only, so a best-effort
    (sensor-data) accelerometer publisher, the usual on a train, delivered nothing and operator
    mode found no run window. Best-effort subscriptions hear both kinds."""
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu
    from wheelclimb_campaign.ros.node import CampaignNode

    rclpy.init()
    try:
        campaign = CampaignNode(operator=True)
        sensor = rclpy.create_node("sensor_data_imu")
        imu = sensor.create_publisher(Imu, "/wheelclimb/imu", qos_profile_sensor_data)
        campaign.marks.append("start")  # the operator started the run
        message = Imu()
        message.header.frame_id = "wheelset"

        def heard() -> bool:
            message.header.stamp.nanosec += 2_500_000  # 400 Hz
            imu.publish(message)
            return bool(campaign.imu_stamps)

        assert spin_until(campaign, heard, 10.0), "no Imu sample reached the campaign"
        sensor.destroy_node()
        campaign.destroy_node()
    finally:
        rclpy.try_shutdown()
