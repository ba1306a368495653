"""The shipped bags played one after another into ONE long-running diagnostics_node (issue 20):
each play must give the alarm transitions of ``wheelclimb-diag detect --bag``.

The node's alarm is one continuous stream with no run ids, and every bag's stamps start at 0,
so a play's alarms are told apart by order: a play's segment is the alarms heard after the
previous segment, up to the first STALE that follows one of its non-STALE alarms (the STALE for
silence, published ``stale_timeout_s`` after its last sample). A play gave detect's answer when
(:func:`judge`):

- its changes of state, from the STALE before it, with their stamps (within 1 ns), equal detect
  --bag's transitions after its warm-up STALE (test_bag_playback.offline_answers); every alarm
  is stamped within the bag's Imu span, and a STALE inside it only at the first sample (the
  restarted detector's warm-up, published when the peaks before it differed);
- the closing STALE is stamped 1 us after the bag's last Imu stamp (node_status.stale_stamp_ns:
  the last sample reached the node) and carries detect's peaks;
- the node's /diagnostics counts grew by exactly the bag's Imu count accepted and by no gap,
  bridged, repeated, non-finite, saturated or wrong-frame sample (no sample lost), and by at
  most one backwards jump (the restart at the bag's start).

:class:`LongRunning` runs the node (with the criteria_node beside it, as on the train:
test/consumer_pair.py, so the player finds a reader of each topic it waits for) and the listener
(test/alarm_listener.py) on one host, or in
the control car's namespace of a :class:`two_hosts.HostPair` with the player (``wheelclimb-bag
play``, a new process each play, waiting for its subscriber) in the train's, standing in for the
train's DAQ. Used by test/test_play_long_running.py and
src/wheelclimb_bag/benchmarks/play_repeat.py.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

from ros_support import ctrl_c, node_executable
from test_bag_playback import BAGS, offline_answers
from two_hosts import HostPair, Output

LISTENER = Path(__file__).with_name("alarm_listener.py")
PAIR = Path(__file__).with_name("consumer_pair.py")  # diagnostics_node and criteria_node
STALE = 6  # wheelclimb_msgs/DerailmentAlarm.STALE
STALE_AFTER_NS = 1000  # node_status.STALE_AFTER_NS
#: A new player process and its discovery of the node, on a loaded machine or across the link.
WAIT_S = 60.0
#: The player's run, the node's stale_timeout_s (0.5 s) and the listener's receipt.
SEGMENT_TIMEOUT_S = 30.0
NO_SAMPLE_ISSUES = ("gap", "bridged", "repeated", "non_finite", "saturated", "wrong_frame")


@dataclasses.dataclass(frozen=True)
class Expected:
    """What ``detect --bag`` gives for a bag, and its Imu stamps."""

    transitions: list[tuple[float, int]]  # (stamp [s], state) after the warm-up STALE
    peaks: list[float]  # [m/s]
    first_ns: int
    last_ns: int
    samples: int

    @classmethod
    def of(cls, bag: Path) -> Expected:
        from wheelclimb_diag.cli.detect import read_bag

        transitions, peaks, _ = offline_answers(bag)
        stamps_s, _ = read_bag(bag, "/wheelclimb/imu", "y", 1.0)
        first_ns, last_ns = (round(float(t) * 1e9) for t in (stamps_s[0], stamps_s[-1]))
        return cls(transitions, peaks, first_ns, last_ns, len(stamps_s))


def judge(alarms: list[dict], before: dict, after: dict, expected: Expected) -> str | None:
    """None when a play's segment of alarms (the closing STALE last) and the node's
    /diagnostics values before and after it give detect's answer (module doc), else why not."""
    *inside, closing = alarms
    live: list[tuple[float, int]] = []
    state = STALE
    for alarm in inside:
        stamp_ns = alarm["stamp_ns"]
        if not expected.first_ns <= stamp_ns <= expected.last_ns:
            return f"alarm {alarm} stamped outside the bag's span"
        if alarm["state"] == STALE and stamp_ns != expected.first_ns:
            return f"STALE inside the play: {alarm}"
        if alarm["peaks"] != expected.peaks[: len(alarm["peaks"])]:
            return f"peaks {alarm['peaks']} at {stamp_ns} ns are not detect's {expected.peaks}"
        if alarm["state"] != state:
            state = alarm["state"]
            live.append((stamp_ns * 1e-9, state))
    same = len(live) == len(expected.transitions) and all(
        s == w and abs(t - v) <= 1e-9
        for (t, s), (v, w) in zip(live, expected.transitions, strict=True)
    )
    if not same:
        return f"transitions {live} != detect's {expected.transitions}"
    if closing["stamp_ns"] != expected.last_ns + STALE_AFTER_NS:
        return f"closing STALE at {closing['stamp_ns']} ns, last sample {expected.last_ns} ns"
    if closing["peaks"] != expected.peaks or inside[-1]["peaks"] != expected.peaks:
        return f"peaks {inside[-1]['peaks']} / {closing['peaks']} != detect's {expected.peaks}"
    keys = ("accepted", "backwards", *NO_SAMPLE_ISSUES)
    grown = {key: int(after[key]) - int(before[key]) for key in keys}
    if (
        grown["accepted"] != expected.samples
        or grown["backwards"] > 1
        or any(grown[key] for key in NO_SAMPLE_ISSUES)
    ):
        return f"diagnostics counts grew by {grown}, the bag has {expected.samples} samples"
    return None


class LongRunning:
    """One diagnostics_node and the alarm listener for every play (module doc); ``hosts``: in
    its car namespace, the players in its train namespace. :meth:`close` stops them."""

    def __init__(self, env: dict[str, str], hosts: HostPair | None = None) -> None:
        self.env, self.hosts = env, hosts
        self.processes: list[subprocess.Popen] = []
        self.expected = {bag: Expected.of(bag) for bag in BAGS}
        self.bag_tool = node_executable("wheelclimb_bag", "wheelclimb-bag")
        self._start("car", [sys.executable, PAIR])
        _, self.heard = self._start("car", [sys.executable, LISTENER])
        deadline = time.monotonic() + WAIT_S
        while not (self._events(0, "alarm") and self._events(0, "diagnostics")):
            if time.monotonic() > deadline:
                raise RuntimeError(f"no alarm and diagnostics heard:\n{self.heard.text()}")
            time.sleep(0.05)

    def _start(self, side: str, command: list) -> tuple[subprocess.Popen, Output]:
        if self.hosts is not None:
            return self.hosts.start(side, command)
        process = subprocess.Popen([str(c) for c in command], env=self.env, text=True,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL)  # fmt: skip
        self.processes.append(process)
        return process, Output(process)

    def _events(self, since: int, kind: str) -> list[tuple[int, dict]]:
        """(line index, event) of the listener's ``kind`` events from line ``since`` on."""
        lines = self.heard.lines[since:]
        return [(since + i, json.loads(line)[kind]) for i, (_, line) in enumerate(lines)
                if line.startswith(f'{{"{kind}"')]  # fmt: skip

    def _segment(self, since: int) -> tuple[int, list[dict]] | None:
        """(index of the closing STALE, the segment's alarms) from line ``since``, or None."""
        alarms, started = [], False
        for index, alarm in self._events(since, "alarm"):
            alarms.append(alarm)
            started = started or alarm["state"] != STALE
            if started and alarm["state"] == STALE:
                return index, alarms
        return None

    def play(self, bag: Path, rate: float) -> str | None:
        """Play ``bag`` at ``rate`` into the node: None when it gave detect's answer, else why
        not (:func:`judge`, or the player's or the stream's failure)."""
        why = self._play(bag, rate)
        if why is not None:
            self._quiet()
        return why

    def _play(self, bag: Path, rate: float) -> str | None:
        since = len(self.heard.lines)
        before = self._events(0, "diagnostics")[-1][1]
        command = [self.bag_tool, "play", bag, "--rate", f"{rate:g}",
                   "--wait-for-subscribers-timeout", f"{WAIT_S:g}"]  # fmt: skip
        player, said = self._start("train", command)
        player.wait(timeout=WAIT_S + SEGMENT_TIMEOUT_S)
        time.sleep(0.05)  # the reader thread's last lines
        if player.returncode != 0 or "(all there)" not in said.text():
            return f"player exit {player.returncode}: {said.text()[-400:]}"
        deadline = time.monotonic() + SEGMENT_TIMEOUT_S
        while True:
            found = self._segment(since)
            after = found and self._events(found[0], "diagnostics")
            if after:
                return judge(found[1], before, after[0][1], self.expected[bag])
            if time.monotonic() > deadline:
                return f"no closing STALE and diagnostics heard: {self._events(since, 'alarm')}"
            time.sleep(0.02)

    def _quiet(self, quiet_s: float = 2.0) -> None:
        """After a failed play: wait until the listener has heard no alarm for ``quiet_s``, so
        what is left of that play is not taken for the next one's."""
        while True:
            alarms = [t for t, line in self.heard.lines if line.startswith('{"alarm"')]
            if not alarms or time.monotonic() - alarms[-1] >= quiet_s:
                return
            time.sleep(0.1)

    def output(self) -> str:
        """What the listener printed."""
        return self.heard.text()

    def close(self) -> None:
        """Stop the node and the listener (Ctrl-C; the namespaces' processes: HostPair.remove)."""
        for process in self.processes:
            ctrl_c(process)
