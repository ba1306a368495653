"""No sample lost to discovery: ``wheelclimb-bag play`` started beside a freshly started
diagnostics node (no ``--delay``) waits for it and delivers the whole bag, every try.

Before the player waited, about half such tries delivered nothing: a one-second bag was over
before DDS had matched the player's publishers with the node's subscriptions. Five tries, each
its own consumer pair (test/consumer_pair.py: a diagnostics_node and a criteria_node) and its own
topic names, the shipped bags in turn; each player is started (a new process, not yet
discovered) once this test's listener hears the pairs' alarms.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", reason="system tests need the built workspace (make test)")

from ros_support import node_executable, spin_until, start, stop  # noqa: E402
from test_bag_playback import offline_answers  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]
BAGS = sorted(p for p in (Path(__file__).resolve().parents[1] / "bags").iterdir() if p.is_dir())
TRIES = 5
TOPICS = ("imu", "wheel_forces", "state", "alarm", "pulse_scores")
#: The player's own default (5 s) is for a person at a terminal; on a loaded test machine the
#: start of a node pair takes longer, and this test is about waiting, not about that bound.
WAIT_S = 60.0


def remaps(run: int) -> list[str]:
    return [f"/wheelclimb/{t}:=/discovery_{run}/{t}" for t in TOPICS]


def test_a_bag_played_into_fresh_nodes_gives_the_offline_alarms_every_try(ros_env):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from wheelclimb_msgs.msg import DerailmentAlarm

    bags = [BAGS[run % len(BAGS)] for run in range(TRIES)]
    expected = {bag: offline_answers(bag)[0] for bag in BAGS}  # a lost bag gives none of them
    rclpy.init()
    listener = rclpy.create_node("play_discovery_test")
    alarms: list[list] = [[] for _ in range(TRIES)]
    latched = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
    for run in range(TRIES):
        listener.create_subscription(DerailmentAlarm, f"/discovery_{run}/alarm",
                                     alarms[run].append, latched)  # fmt: skip
    pair = Path(__file__).with_name("consumer_pair.py")
    bag_tool = node_executable("wheelclimb_bag", "wheelclimb-bag")
    consumers, players = [], []
    try:
        for run in range(TRIES):
            ros_args = ["--ros-args", "-p", "stale_timeout_s:=30.0"]
            ros_args += [a for r in remaps(run) for a in ("-r", r)]
            consumers.append(start([sys.executable, pair, *ros_args], ros_env))
        # This listener must hear every alarm: its subscription is matched (the node's latched
        # first alarm came) before anything is played. The players, new processes, are not.
        heard = spin_until(listener, lambda: all(alarms), 60.0)
        assert heard, [len(a) for a in alarms]
        for run in range(TRIES):
            players.append(start([bag_tool, "play", bags[run], "--wait-for-subscribers-timeout",
                                  str(WAIT_S), "--remap", *remaps(run)[:3]], ros_env))  # fmt: skip
        outputs = []
        for player in players:
            player.wait(timeout=WAIT_S + 30.0)
            outputs.append(stop(player, interrupt=False))

        def changes(run: int) -> list[tuple[float, int]]:
            out: list[tuple[float, int]] = []
            for alarm in alarms[run]:
                if alarm.state != DerailmentAlarm.STALE and (not out or out[-1][1] != alarm.state):
                    out.append((alarm.header.stamp.sec + alarm.header.stamp.nanosec * 1e-9,
                                alarm.state))  # fmt: skip
            return out

        spin_until(listener, lambda: all(len(changes(r)) >= len(expected[bags[r]])
                                         for r in range(TRIES)), 10.0)  # fmt: skip
        spin_until(listener, lambda: False, 0.5)  # nothing more may come
    finally:
        for process in consumers:
            stop(process, timeout_s=20.0)
        listener.destroy_node()
        rclpy.try_shutdown()
    for run, output in enumerate(outputs):
        assert "waiting up to" in output and "(all there)" in output, output
        assert f"/discovery_{run}/imu 2/1" in output, output  # both nodes of the pair read it
        live, transitions = changes(run), expected[bags[run]]
        assert [s for _, s in live] == [s for _, s in transitions], (run, live, transitions)
        np.testing.assert_allclose([t for t, _ in live], [t for t, _ in transitions], atol=1e-9)
