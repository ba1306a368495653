"""Playback of a bag at its recorded timing (the core of ``bag_player``; no ROS import).

Each message is handed to ``publish`` at its recorded receive time, scaled by the rate, from a
:class:`~wheelclimb_bag.reading.read_ahead.ReadAheadQueue`; :class:`Player` runs in a thread of
its own and is controlled from others (pause, resume, toggle, play next, seek, set rate), as
``ros2 bag play``'s player is. The window played is ``[start + start_offset, start +
start_offset + playback_duration)`` of the bag's receive times (the whole bag by default).

Before the first message, the player waits (by default) until each played topic has the
subscribers it expects (:func:`expected_subscribers`) or ``wait_for_subscribers_timeout_s`` has
passed: a bag published before DDS has matched its subscribers is lost to them, and a short bag
is over before discovery ends. ``wait_for_subscribers=0`` publishes at once, as ``ros2 bag play``.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from rosbags.interfaces import Qos

from wheelclimb_bag.reading.clock import PlaybackClock, check_rate
from wheelclimb_bag.reading.qos import load_overrides, playback_qos
from wheelclimb_bag.reading.read_ahead import END, ReadAheadQueue
from wheelclimb_bag.reading.source import BagSource, BagTopic

NS = 1_000_000_000
#: Played topics the project's nodes consume, and the node that does: each waits for
#: ``wait_for_subscribers`` subscribers by default.
KNOWN_CONSUMERS = {
    "/wheelclimb/imu": "diagnostics_node",
    "/wheelclimb/wheel_forces": "criteria_node",
}


def parse_remaps(remaps: Sequence[str]) -> dict[str, str]:
    """``from:=to`` pairs as a mapping; ValueError for one without ``:=``."""
    result = {}
    for remap in remaps:
        old, sep, new = remap.partition(":=")
        if not (sep and old and new):
            raise ValueError(f"remap {remap!r} is not FROM:=TO")
        result[old] = new
    return result


@dataclass(frozen=True)
class PlayOptions:
    """What ``ros2 bag play`` takes, in SI units; checked on construction."""

    rate: float = 1.0
    loop: bool = False
    start_offset_s: float = 0.0
    delay_s: float = 0.0
    start_paused: bool = False
    playback_duration_s: float = 0.0  # 0: to the end
    topics: tuple[str, ...] = ()
    exclude: str = ""
    remap: tuple[str, ...] = ()
    clock_hz: float = 0.0  # 0: no /clock
    qos_profile_overrides_path: str = ""
    read_ahead_queue_size: int = 1000
    wait_for_subscribers: int = 1  # per topic (expected_subscribers); 0: publish at once
    wait_for_subscribers_timeout_s: float = 5.0
    remaps: dict[str, str] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_rate(self.rate)
        names = ("start_offset_s", "delay_s", "playback_duration_s", "clock_hz",
                 "wait_for_subscribers_timeout_s")  # fmt: skip
        for name in names:
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
        if self.read_ahead_queue_size < 1:
            raise ValueError("read_ahead_queue_size must be >= 1")
        if self.wait_for_subscribers < 0:
            raise ValueError(f"wait_for_subscribers must be >= 0, got {self.wait_for_subscribers}")
        object.__setattr__(self, "remaps", parse_remaps(self.remap))


@dataclass(frozen=True)
class PlayTopic:
    """A topic as played: the name published on (after remapping), type, QoS."""

    bag_name: str
    name: str
    msgtype: str
    qos: Qos


def play_topics(source: BagSource, options: PlayOptions) -> list[PlayTopic]:
    """The topics to publish, remapped, each with its QoS (the recorded profile, overridden)."""
    chosen: list[BagTopic] = source.select(options.topics, options.exclude)
    unknown = set(options.remaps) - {t.name for t in chosen}
    if unknown:
        raise ValueError(f"remap of {sorted(unknown)}, which is not played")
    profiles = {t.name: playback_qos(t.offered_qos) for t in chosen}
    if options.qos_profile_overrides_path:
        profiles = load_overrides(options.qos_profile_overrides_path, profiles)
    return [
        PlayTopic(t.name, options.remaps.get(t.name, t.name), t.msgtype, profiles[t.name])
        for t in chosen
    ]


def expected_subscribers(topics: Sequence[PlayTopic], count: int) -> dict[str, int]:
    """Subscribers to wait for on each played topic (the name published on): ``count`` on each
    topic with a known consumer (:data:`KNOWN_CONSUMERS`, by its name in the bag), or on every
    topic when none has one; 0 on the others. Empty when ``count`` is 0 (no wait)."""
    if not count:
        return {}
    consumed = {t.name for t in topics if t.bag_name in KNOWN_CONSUMERS}
    return {t.name: count if t.name in consumed or not consumed else 0 for t in topics}


def waiting_line(expected: dict[str, int], timeout_s: float) -> str:
    """The line said before waiting for subscribers."""
    wanted = ", ".join(f"{topic} ({n})" for topic, n in expected.items() if n)
    return (
        f"bag_player: waiting up to {timeout_s:g} s for subscribers of {wanted} before playing"
        " (--no-wait-for-subscribers: publish at once)"
    )


def reached_line(
    counts: dict[str, int],
    expected: dict[str, int],
    waited_s: float,
    settled: bool,
    ended_by: str | None = None,
) -> str:
    """The line said after waiting: subscribers reached per played topic, and whether every
    expected one came and the matching ``settled`` (matched and held) before the wait ended,
    or which service call (``ended_by``) ended it first."""
    reached = ", ".join(
        f"{topic} {n}" + (f"/{expected[topic]}" if expected.get(topic) else "")
        for topic, n in counts.items()
    )
    short = [t for t, n in expected.items() if counts.get(t, 0) < n]
    if ended_by is not None:
        verdict = f"the wait ended by {ended_by}"
    elif short:
        verdict = f"missing on {', '.join(short)}; playing anyway"
    elif not settled:
        verdict = "not all matched and held in time; playing anyway"
    else:
        verdict = "all there"
    return f"bag_player: after {waited_s:.1f} s, subscribers {reached} ({verdict})"


class Player:
    """Plays ``topics`` of ``source`` through ``publish(topic index, bytes)``."""

    def __init__(
        self,
        source: BagSource,
        topics: Sequence[PlayTopic],
        options: PlayOptions,
        publish: Callable[[int, bytes], None],
        now_ns: Callable[[], int] = time.monotonic_ns,
    ) -> None:
        self.source = source
        self.topics = list(topics)
        self.options = options
        self._publish = publish
        self._now = now_ns
        self.start_ns = source.start_ns + round(options.start_offset_s * NS)
        if self.start_ns >= source.end_ns:
            raise ValueError(
                f"start offset {options.start_offset_s} s is past the bag's end"
                f" ({(source.end_ns - source.start_ns) / NS:.3f} s)"
            )
        duration = round(options.playback_duration_s * NS)
        self.stop_ns = min(source.end_ns, self.start_ns + duration) if duration else source.end_ns
        self._index = {t.bag_name: i for i, t in enumerate(self.topics)}
        names = [t.bag_name for t in self.topics]
        self._queue = ReadAheadQueue(
            lambda start: source.messages(names, start, self.stop_ns),
            options.read_ahead_queue_size,
        )
        self._cond = threading.Condition()
        self.clock = PlaybackClock(self.start_ns, now_ns(), options.rate, options.start_paused)
        self._next_requests = 0
        self._next_played = threading.Event()
        self._stopped = False
        self.published = 0
        self.error: ValueError | None = None
        self.finished = threading.Event()

    # -- control (any thread) --------------------------------------------------------------
    def pause(self) -> None:
        with self._cond:
            if not self.clock.paused:
                self.clock.pause(self._now())
            self._cond.notify_all()

    def resume(self) -> None:
        with self._cond:
            if self.clock.paused:
                self.clock.resume(self._now())
            self._cond.notify_all()

    def toggle_paused(self) -> None:
        if self.clock.paused:
            self.resume()
        else:
            self.pause()

    def set_rate(self, rate: float) -> None:
        with self._cond:
            self.clock.set_rate(rate, self._now())
            self._cond.notify_all()

    def seek(self, bag_ns: int) -> None:
        """Go on from bag time ``bag_ns`` (clamped to the window played)."""
        bag_ns = min(max(bag_ns, self.start_ns), self.stop_ns - 1)
        with self._cond:
            self._queue.restart(bag_ns)
            self.clock.jump(bag_ns, self._now())
            self._cond.notify_all()

    def play_next(self, timeout_s: float = 1.0) -> bool:
        """While paused, publish the next message now; True if one was published."""
        with self._cond:
            if not self.clock.paused:
                return False
            self._next_played.clear()
            self._next_requests += 1
            self._cond.notify_all()
        return self._next_played.wait(timeout_s)

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._cond.notify_all()

    def bag_time_ns(self) -> int:
        with self._cond:
            return min(self.clock.bag_time(self._now()), self.stop_ns)

    # -- the playback thread ---------------------------------------------------------------
    def run(self) -> None:
        """Play to the end of the window (again and again with ``loop``) or until stopped."""
        try:
            if self._wait_until(self._now() + round(self.options.delay_s * NS)):
                with self._cond:
                    self.clock.jump(self.start_ns, self._now())
                    self._queue.restart(self.start_ns)
                self._play()
        except ValueError as error:  # the bag's files failed mid-read
            self.error = error
        finally:
            self._queue.close()
            self.finished.set()

    def _wait_until(self, steady_ns: int) -> bool:
        with self._cond:
            while not self._stopped and (remaining := steady_ns - self._now()) > 0:
                self._cond.wait(remaining / NS)
            return not self._stopped

    def _play(self) -> None:
        while not self._stopped:
            item = self._queue.get(timeout_s=0.1)
            if item is None:
                continue
            generation, topic, timestamp, raw = item
            if topic == END:
                if not self.options.loop:
                    return
                with self._cond:
                    self._queue.restart(self.start_ns)
                    self.clock.jump(self.start_ns, self._now())
                continue
            if self._wait_for(generation, timestamp):
                self._publish(self._index[topic], raw)
                self.published += 1
                if self._next_requests:
                    with self._cond:
                        self._next_requests -= 1
                        self.clock.jump(timestamp, self._now())
                    self._next_played.set()

    def _wait_for(self, generation: int, timestamp: int) -> bool:
        """Wait until ``timestamp`` is due; False if the message is to be dropped (a seek
        started a new generation) or playback stopped."""
        with self._cond:
            while not self._stopped and generation == self._queue.generation:
                if self.clock.paused:
                    if self._next_requests:
                        return True
                    self._cond.wait(0.1)
                    continue
                remaining = self.clock.steady_time(timestamp) - self._now()
                if remaining <= 0:
                    return True
                self._cond.wait(remaining / NS)
            return False
