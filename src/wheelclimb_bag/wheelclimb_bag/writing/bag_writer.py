"""A rosbag2 bag written the way ``ros2 bag record`` writes one: split files, crash-safe.

Files are ``<bag name>_<n>.mcap`` (or ``.db3``) in the bag directory, a new one when the current
one would exceed ``max_duration_ns`` of receive time or ``max_size_bytes``; every file carries
the definitions of the message types it holds (MCAP schemas, the SQLite ``message_definitions``
table), and metadata.yaml (version 9) is written on :meth:`BagWriter.close`.

Crash safety: :meth:`BagWriter.flush` makes every message written so far durable in the file
(MCAP: the pending chunk is closed and the file flushed to the OS; SQLite: a commit). The
recorder flushes every :data:`FLUSH_PERIOD_NS` of receive time and on a wall-clock timer, so a
writer killed at any moment loses at most that much; :mod:`wheelclimb_bag.writing.reindex` makes
such a bag readable again.
"""

from __future__ import annotations

from pathlib import Path, PosixPath

from rosbags.interfaces import Connection, ConnectionExtRosbag2, MessageDefinition, Qos
from rosbags.interfaces import MessageDefinitionFormat as Format
from rosbags.rosbag2.enums import CompressionMode
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer
from rosbags.typesys import TypesysError
from rosbags.typesys.store import Typestore
from wheelclimb_sim.bag_files import STORAGE_SUFFIXES

from wheelclimb_bag.writing.metadata import (
    FileSummary,
    TopicSummary,
    bag_information,
    dump_yaml,
    write_metadata,
)

FLUSH_PERIOD_NS = 500_000_000  # at most half a second of data is lost when the writer dies
_STORAGE_WRITERS = {"mcap": McapWriter, "sqlite3": Sqlite3Writer}


class _FileName(PosixPath):
    """The rosbags storage writers put their file at ``path / f"{path.name}.<ext>"``; this path
    names the bag directory's file ``<its name>.<ext>`` instead (rosbag2's split names)."""

    def __truediv__(self, name: str) -> Path:
        return Path(self.parent, name)


class BagWriter:
    """Writes serialized messages into a new rosbag2 bag directory ``path``."""

    def __init__(
        self,
        path: str | Path,
        typestore: Typestore,
        *,
        storage: str = "mcap",
        max_duration_ns: int = 0,
        max_size_bytes: int = 0,
    ) -> None:
        if storage not in _STORAGE_WRITERS:
            raise ValueError(f"storage must be one of {sorted(_STORAGE_WRITERS)}, got {storage!r}")
        if max_duration_ns < 0 or max_size_bytes < 0:
            raise ValueError("split limits must be >= 0 (0: no split)")
        self.path = Path(path)
        if self.path.exists():
            raise ValueError(f"{self.path} exists already: not overwriting it")
        self.path.mkdir(parents=True)
        self.typestore = typestore
        self.storage = storage
        self.max_duration_ns = max_duration_ns
        self.max_size_bytes = max_size_bytes
        self.topics: list[TopicSummary] = []
        self.files: list[FileSummary] = []
        self._definitions: list[MessageDefinition] = []
        self._connections: list[Connection] = []
        self._writer: McapWriter | Sqlite3Writer | None = None
        self._last_flush_ns: int | None = None
        self._open_file()

    def add_topic(self, name: str, msgtype: str, qos: list[Qos] | tuple[Qos, ...] = ()) -> int:
        """Register a topic; returns its index for :meth:`write`. ValueError for a type the
        typestore has no definition of."""
        if any(t.name == name for t in self.topics):
            raise ValueError(f"topic {name} added twice")
        try:
            text, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
            digest = self.typestore.hash_rihs01(msgtype)
        except (KeyError, TypesysError):
            raise ValueError(f"{name}: type {msgtype} has no definition here") from None
        self.topics.append(TopicSummary(name, msgtype, digest, list(qos)))
        self._definitions.append(MessageDefinition(Format.MSG, text))
        self._register(len(self.topics) - 1)
        return len(self.topics) - 1

    def write(self, topic: int, timestamp_ns: int, data: bytes | memoryview) -> None:
        """Append one serialized (CDR) message received at ``timestamp_ns``."""
        current = self.files[-1]
        if current.count and (
            (self.max_duration_ns and timestamp_ns - current.start_ns > self.max_duration_ns)
            or (self.max_size_bytes and self.file_size() >= self.max_size_bytes)
        ):
            self._close_file()
            self._open_file()
            current = self.files[-1]
        self._writer.write(self._connections[topic], timestamp_ns, data)
        current.add(timestamp_ns)
        self.topics[topic].count += 1
        if self._last_flush_ns is None:
            self._last_flush_ns = timestamp_ns
        elif timestamp_ns - self._last_flush_ns >= FLUSH_PERIOD_NS:
            self.flush()
            self._last_flush_ns = timestamp_ns

    def file_size(self) -> int:
        """Bytes of the current file, with what is still buffered (MCAP: the open chunk and its
        message index, 16 bytes a message)."""
        if isinstance(self._writer, McapWriter):
            chunk = self._writer.chunk
            pending = sum(len(offsets) for offsets in chunk.msgs.values())
            return self._writer.bio.tell() + chunk.bio.tell() + 16 * pending
        return self._writer.path.stat().st_size

    def flush(self) -> None:
        """Make every message written so far durable in the current file."""
        writer = self._writer
        if isinstance(writer, McapWriter):
            if writer.chunk.bio.tell():
                writer.close_chunk()
            writer.bio.flush()
        elif writer is not None:
            writer.conn.commit()

    def close(self) -> None:
        """Close the last file and write metadata.yaml."""
        if self._writer is None:
            return
        self._close_file()
        write_metadata(self.path, bag_information(self.storage, self.files, self.topics))

    def _open_file(self) -> None:
        name = f"{self.path.name}_{len(self.files)}"
        self._writer = _STORAGE_WRITERS[self.storage](
            _FileName(self.path / name), CompressionMode.NONE
        )
        self.files.append(FileSummary(name + STORAGE_SUFFIXES[self.storage]))
        self._connections = []
        for index in range(len(self.topics)):
            self._register(index)
        self.flush()

    def _register(self, index: int) -> None:
        topic = self.topics[index]
        connection = Connection(
            id=index + 1,
            topic=topic.name,
            msgtype=topic.msgtype,
            msgdef=self._definitions[index],
            digest=topic.digest,
            msgcount=0,
            ext=ConnectionExtRosbag2(topic.serialization_format, list(topic.qos)),
            owner=self,
        )
        if all(c.msgtype != topic.msgtype for c in self._connections):
            self._writer.add_msgtype(connection)
        self._writer.add_connection(connection, dump_yaml(dump_qos_v9(topic.qos)).strip())
        self._connections.append(connection)

    def _close_file(self) -> None:
        information = bag_information(self.storage, self.files, self.topics)
        self._writer.close(9, dump_yaml(information).strip())
        self._writer = None
