"""A bag opened for playback: checked, its topics selected, its messages in receive order.

Everything that can be wrong with a bag is said here, before anything is published: a missing
path, a directory without metadata.yaml (a recorder that died: ``wheelclimb-bag reindex``), an
empty bag, a truncated or corrupt file, a requested topic the bag does not have.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import Reader
from wheelclimb_sim.bag_files import check_bag_path


@dataclass(frozen=True)
class BagTopic:
    """One topic of a bag: name, type, the QoS profiles its publishers offered, count."""

    name: str
    msgtype: str
    offered_qos: tuple[Qos, ...]
    count: int


def open_reader(path: str | Path) -> Reader:
    """An open rosbags Reader of a bag directory (or one storage file); ValueError saying
    what is wrong with the bag."""
    path = Path(path)
    check_bag_path(path)
    try:
        reader = Reader(path)
        reader.open()
    except Exception as error:  # rosbags' own error classes, OSError, YAML errors
        raise ValueError(f"{path}: unreadable bag: {error}") from None
    return reader


class BagSource:
    """The messages of a bag, optionally restricted to some topics, in receive-time order."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.reader = open_reader(self.path)
        if self.reader.message_count == 0:
            self.reader.close()
            raise ValueError(f"{self.path}: the bag has no messages")
        self.topics: dict[str, BagTopic] = {}
        for name, info in self.reader.topics.items():
            qos = []
            for connection in info.connections:
                qos.extend(connection.ext.offered_qos_profiles)
            self.topics[name] = BagTopic(name, info.msgtype or "", tuple(qos), info.msgcount)
        self.start_ns: int = self.reader.start_time
        self.end_ns: int = self.reader.end_time  # rosbags: one past the last message

    def select(self, topics: Sequence[str] = (), exclude: str = "") -> list[BagTopic]:
        """The topics to play: every topic, or those matching ``topics`` (names or regular
        expressions, matched in full), less those ``exclude`` (a regular expression) matches.
        ValueError for a pattern that matches nothing or a bad expression."""
        try:
            patterns = [re.compile(p) for p in topics]
            excluded = re.compile(exclude) if exclude else None
        except re.error as error:
            raise ValueError(f"bad topic expression: {error}") from None
        names = sorted(self.topics)
        for pattern, text in zip(patterns, topics, strict=True):
            if not any(pattern.fullmatch(n) for n in names):
                raise ValueError(f"{self.path}: no topic {text} in the bag; it has {names}")
        chosen = [
            self.topics[n]
            for n in names
            if (not patterns or any(p.fullmatch(n) for p in patterns))
            and not (excluded and excluded.fullmatch(n))
        ]
        if not chosen:
            raise ValueError(f"{self.path}: no topic left to play (it has {names})")
        return chosen

    def messages(
        self, topics: Sequence[str], start_ns: int, stop_ns: int
    ) -> Iterator[tuple[str, int, bytes]]:
        """(topic, receive time [ns], serialized message) in [start_ns, stop_ns)."""
        wanted = set(topics)
        connections: list[Connection] = [c for c in self.reader.connections if c.topic in wanted]
        for connection, timestamp, raw in self.reader.messages(
            connections=connections, start=start_ns, stop=stop_ns
        ):
            yield connection.topic, timestamp, raw

    def close(self) -> None:
        self.reader.close()
