"""wheelclimb-rig against a rig_node started from the shipped parameters file, with the live
alarm listening: the run's summary, no rig, and one time base on /wheelclimb/alarm."""

from __future__ import annotations

import json
import subprocess
import time

import pytest

rclpy = pytest.importorskip("rclpy", reason="system tests need the built workspace (make test)")

from ros_support import spin_until, start, stop  # noqa: E402
from wheelclimb_sim.rig.messages import stamp_ns  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]
#: wheelclimb-rig's default --wait-s is 5 s; two interpreter starts (ros2-from-pypi.md) on a
#: loaded machine stay well inside the issue's 10 s.
NO_RIG_BOUND_S = 10.0
RUN = ["run", "--force-n", "50", "--hold-s", "0.1", "--speed-mps", "3", "--yaw-deg", "0"]
DURATION_S = 0.5  # of each run here: 201 samples at the rig's 400 Hz
STALE_WAIT_S = 1.5  # > the diagnostics node's stale_timeout_s 0.5 s (wall) plus its 50 ms check


def test_without_a_rig_it_exits_nonzero_within_10_s_naming_the_service(executable, ros_env):
    # Discovery off: no rig_node (of this session or another) can answer.
    env = dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE="OFF")
    begin = time.monotonic()
    result = subprocess.run(
        [executable("wheelclimb_sim", "wheelclimb-rig"), *RUN, "--json"],
        env=env,
        capture_output=True,
        text=True,
        timeout=30,
    )
    took_s = time.monotonic() - begin
    print(f"wheelclimb-rig without a rig: exit {result.returncode} after {took_s:.2f} s")
    assert result.returncode != 0
    assert took_s < NO_RIG_BOUND_S
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "/wheelclimb/start_run" in lines[0] and "5 s" in lines[0], lines
    assert result.stdout == ""


@pytest.fixture(scope="module")
def rig(executable, ros_env):
    """rig_node from the installed example parameters file, diagnostics_node on the wall clock
    (no use_sim_time: the case where its own clock differs from the samples'), a listener."""
    from ament_index_python.packages import get_package_share_directory
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from wheelclimb_msgs.msg import DerailmentAlarm

    example = f"{get_package_share_directory('wheelclimb_sim')}/config/rig_node.yaml"
    rig_process = start(
        [executable("wheelclimb_sim", "rig_node"), "--ros-args", "--params-file", example],
        ros_env,
    )
    diagnostics = start([executable("wheelclimb_diag", "diagnostics_node")], ros_env)
    rclpy.init()
    node = rclpy.create_node("rig_cli_test")
    alarms: list = []
    latched = QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    node.create_subscription(DerailmentAlarm, "/wheelclimb/alarm", alarms.append, latched)
    yield node, alarms, rig_process
    node.destroy_node()
    rclpy.try_shutdown()
    print(stop(diagnostics)[-2000:])
    print(stop(rig_process)[-2000:])


def cli_run(node, executable, env, *options: str) -> dict:
    """wheelclimb-rig run ... --json while this node spins (it hears the alarms meanwhile)."""
    process = subprocess.Popen(
        [executable("wheelclimb_sim", "wheelclimb-rig"), *RUN, *options, "--json"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert spin_until(node, lambda: process.poll() is not None, 120.0), "wheelclimb-rig hung"
    out, err = process.communicate()
    assert process.returncode == 0, err
    return json.loads(out)


def wire(node, alarms, executable, env, attempts: int = 5) -> list[dict]:
    """Short runs until the diagnostics node has heard one (its subscription seen in the graph
    does not mean the rig's samples reach it yet: DDS discovers per pair; tools/demo.py); their
    summaries."""
    summaries = []
    for _ in range(attempts):
        summaries.append(cli_run(node, executable, env, "--duration-s", "0.1", "--force-n", "0"))
        spin_until(node, lambda: False, 0.2)
        first, last = summaries[-1]["first_sample_stamp_ns"], summaries[-1]["last_sample_stamp_ns"]
        if any(first <= stamp_ns(a.header.stamp) <= last for a in alarms):
            return summaries
    pytest.fail(f"the rig's samples did not reach diagnostics_node in {attempts} runs")


def test_a_run_from_the_shell_then_a_stale_period_then_another_in_one_time_base(
    rig, executable, ros_env
):
    from rcl_interfaces.srv import GetParameters, ListParameters
    from wheelclimb_sim.rig.node import PARAMETERS

    from wheelclimb_msgs.msg import DerailmentAlarm

    node, alarms, rig_process = rig
    # The node came up from the example file (a bad value would have ended it) with its values.
    client = node.create_client(GetParameters, "/rig_node/get_parameters")
    assert client.wait_for_service(timeout_sec=120.0), rig_process.poll()
    future = client.call_async(GetParameters.Request(names=["run_gap_s", "contact_model"]))
    assert spin_until(node, future.done, 10.0)
    assert [v.double_value for v in future.result().values[:1]] == [0.5]
    assert future.result().values[1].string_value == "rigid"
    # Its declared parameters are the documented table's (docs/parameters.md is generated from
    # PARAMETERS), beside the two every rclpy node has.
    lister = node.create_client(ListParameters, "/rig_node/list_parameters")
    assert lister.wait_for_service(timeout_sec=10.0)
    listed = lister.call_async(ListParameters.Request())
    assert spin_until(node, listed.done, 10.0)
    rclpy_own = {"use_sim_time", "start_type_description_service"}
    assert set(listed.result().result.names) - rclpy_own == {spec.name for spec in PARAMETERS}
    assert spin_until(node, lambda: bool(alarms), 30.0), "no alarm from diagnostics_node"
    wiring = wire(node, alarms, executable, ros_env)

    first = cli_run(node, executable, ros_env, "--duration-s", str(DURATION_S), "--run-id", "a")
    spin_until(node, lambda: False, STALE_WAIT_S)
    second = cli_run(node, executable, ros_env, "--duration-s", str(DURATION_S), "--run-id", "b")
    spin_until(node, lambda: False, STALE_WAIT_S)

    # The summary: the truth, the stamps, the samples (the rig's 400 Hz over 0.5 s, both ends).
    for summary, run_id in ((first, "a"), (second, "b")):
        assert summary["success"] and summary["run_id"] == run_id
        assert summary["truth"] in ("nonderailment", "marginal", "complete", "no_flange_contact")
        assert summary["samples"] == 201
        span_ns = summary["last_sample_stamp_ns"] - summary["first_sample_stamp_ns"]
        assert span_ns == round(DURATION_S * 1e9)
    # The rig's clock runs on from run to run: run_gap_s (0.5 s, the example file) between them.
    assert second["first_sample_stamp_ns"] - first["last_sample_stamp_ns"] == 500_000_000

    stamps = [stamp_ns(a.header.stamp) for a in alarms]
    states = [a.state for a in alarms]
    # One clock: every stamp is the samples' (from the first wiring run's first sample to just
    # after the second run's last), but for the first STALE, before any sample, stamped 0 (no
    # time yet). The wall clock (~1.8e9 s) the STALEs carried before is nowhere.
    assert stamps[0] == 0 and states[0] == DerailmentAlarm.STALE
    lowest, highest = wiring[0]["first_sample_stamp_ns"], second["last_sample_stamp_ns"] + 1000
    outside = [s for s in stamps[1:] if not lowest <= s <= highest]
    assert not outside, outside
    assert stamps == sorted(stamps), "stamps went backwards"
    # The stale period between the runs: a STALE just after the first run's last sample, so
    # neither run's window holds it; both runs had live alarms.
    stale = [s for s, st in zip(stamps, states, strict=True) if st == DerailmentAlarm.STALE]
    assert first["last_sample_stamp_ns"] + 1000 in stale
    assert second["last_sample_stamp_ns"] + 1000 in stale
    for summary in (first, second):
        window = [
            st
            for s, st in zip(stamps, states, strict=True)
            if summary["first_sample_stamp_ns"] <= s <= summary["last_sample_stamp_ns"]
        ]
        assert any(st != DerailmentAlarm.STALE for st in window), (summary, window)
    # The peak count agrees with the state on every alarm of the runs.
    for alarm in alarms:
        if alarm.state in (DerailmentAlarm.NORMAL, DerailmentAlarm.STALE):
            continue
        assert alarm.peak_count >= (2 if alarm.state == DerailmentAlarm.MARGINAL else 1), alarm


def wait_until_under_way(node, timeout_s: float = 30.0) -> None:
    """Spin until the rig publishes a run's Imu samples (a loaded machine's CLI start-up and
    service discovery can take seconds: a fixed pause did not always see the run begin)."""
    from sensor_msgs.msg import Imu

    samples: list = []
    subscription = node.create_subscription(Imu, "/wheelclimb/imu", samples.append, 10)
    try:
        assert spin_until(node, lambda: bool(samples), timeout_s), "the run never began"
    finally:
        node.destroy_subscription(subscription)


def test_a_rig_busy_with_another_run_is_left_alone(rig, executable, ros_env):
    """Someone else's run (the campaign's) under way: wheelclimb-rig run neither queues a run
    behind it nor stops it, and says which run holds the rig."""
    from wheelclimb_msgs.srv import StartRun

    node, _, _ = rig
    client = node.create_client(StartRun, "/wheelclimb/start_run")
    assert client.wait_for_service(timeout_sec=30.0)
    theirs = client.call_async(StartRun.Request(run_id="campaign-run", duration_s=10.0))
    wait_until_under_way(node)  # real time: 10 s, beyond the CLI start-up
    result = subprocess.run(
        [executable("wheelclimb_sim", "wheelclimb-rig"), *RUN, "--answer-s", "1"],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert lines == ["wheelclimb-rig run: error: rig busy with run campaign-run"], lines
    assert spin_until(node, theirs.done, 30.0), "the other run never ended"
    assert theirs.result().success, theirs.result().message  # not stopped
    node.destroy_client(client)


def test_a_rig_killed_during_a_run_is_noticed_within_its_heartbeat_bound(rig, executable, ros_env):
    """Last in the module: it kills the module's rig. A killed process stays in the DDS graph
    until its lease ends (~20 s); its status on /diagnostics stops at once."""
    import signal

    from wheelclimb_sim.rig_cli.client import HEARTBEAT_S

    node, _, rig_process = rig
    process = subprocess.Popen(
        [executable("wheelclimb_sim", "wheelclimb-rig"), *RUN, "--duration-s", "30"],
        env=ros_env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_until_under_way(node)  # real time: 30 s to go
    assert process.poll() is None, process.communicate()
    rig_process.send_signal(signal.SIGKILL)
    killed_s = time.monotonic()
    assert spin_until(node, lambda: process.poll() is not None, 30.0), "wheelclimb-rig hung"
    took_s = time.monotonic() - killed_s
    print(f"wheelclimb-rig ended {took_s:.2f} s after the rig was killed")
    _, err = process.communicate()
    assert process.returncode == 1
    assert took_s < HEARTBEAT_S + 3.0  # the heartbeat's bound, its 1 s period, start-up slack
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "rig_node gone" in lines[0], lines
