"""Reindexing a bag whose writer died (``wheelclimb-bag reindex``, as ``ros2 bag reindex``).

A writer killed mid-run (SIGKILL, power loss) leaves its MCAP files without summary, footer or
closing magic and the bag without metadata.yaml. Each ``.mcap`` is cut back to its last complete
record and closed with a DataEnd and a Footer record (no summary: readers scan it), then every
file is read to rebuild metadata.yaml (topics, types, QoS, counts, times). SQLite files are
opened once read-write, which rolls back a transaction the writer left unfinished (its hot
journal), so every commit is kept whole. What the writer had flushed
is kept: with the recorder's flush period (``bag_writer.FLUSH_PERIOD_NS``) at most its last half
second is lost.
"""

from __future__ import annotations

import re
import sqlite3
import struct
from pathlib import Path

from rosbags.rosbag2 import Reader
from wheelclimb_sim.bag_files import STORAGE_SUFFIXES

from wheelclimb_bag.writing.metadata import (
    FileSummary,
    TopicSummary,
    bag_information,
    write_metadata,
)

MCAP_MAGIC = b"\x89MCAP0\r\n"
_OP_FOOTER, _OP_DATA_END = 0x02, 0x0F
_CLOSING = (
    bytes([_OP_DATA_END])
    + struct.pack("<QI", 4, 0)
    + bytes([_OP_FOOTER])
    + struct.pack("<QQQI", 20, 0, 0, 0)
    + MCAP_MAGIC
)


def repair_mcap(path: Path) -> bool:
    """Close an MCAP file cut short after its last complete record; False if it was whole."""
    data = path.read_bytes()
    if not data.startswith(MCAP_MAGIC):
        raise ValueError(f"{path}: not an MCAP file")
    if len(data) >= 2 * len(MCAP_MAGIC) + 37 and data.endswith(MCAP_MAGIC):
        return False
    end = offset = len(MCAP_MAGIC)
    while offset + 9 <= len(data):
        op, length = data[offset], struct.unpack_from("<Q", data, offset + 1)[0]
        if op in (_OP_FOOTER, _OP_DATA_END) or offset + 9 + length > len(data):
            break
        offset += 9 + length
        end = offset
    with path.open("r+b") as handle:
        handle.truncate(end)
        handle.seek(end)
        handle.write(_CLOSING)
    return True


def recover_sqlite(path: Path) -> None:
    """Roll back what a dead writer left uncommitted in an SQLite file (its hot journal)."""
    try:
        connection = sqlite3.connect(path)
        try:
            (result,) = connection.execute("PRAGMA quick_check").fetchone()
        finally:
            connection.close()
    except sqlite3.DatabaseError as error:
        raise ValueError(f"{path}: not a readable SQLite file: {error}") from None
    if result != "ok":
        raise ValueError(f"{path}: damaged SQLite file: {result}")


def storage_files(bag: Path) -> tuple[str, list[Path]]:
    """The storage id and the files of a bag directory, in split order (``<name>_<n>``)."""
    for storage, suffix in STORAGE_SUFFIXES.items():
        files = list(bag.glob(f"*{suffix}"))
        if files:

            def split_index(path: Path) -> tuple[int, str]:
                match = re.search(r"_(\d+)$", path.stem)
                return (int(match.group(1)) if match else -1, path.name)

            return storage, sorted(files, key=split_index)
    raise ValueError(f"{bag}: no .mcap or .db3 file: not a bag")


def summarize_file(path: Path, topics: dict[str, TopicSummary]) -> FileSummary:
    """Count the messages of one storage file into ``topics``; its FileSummary."""
    summary = FileSummary(path.name)
    try:
        with Reader(path) as reader:
            by_id = {}
            for connection in reader.connections:
                topic = topics.setdefault(
                    connection.topic,
                    TopicSummary(
                        connection.topic,
                        connection.msgtype,
                        connection.digest,
                        list(connection.ext.offered_qos_profiles),
                        connection.ext.serialization_format,
                    ),
                )
                by_id[connection.id] = topic
            for connection, timestamp, _ in reader.messages():
                by_id[connection.id].count += 1
                summary.add(timestamp)
    except Exception as error:  # rosbags raises its own classes for damaged files
        raise ValueError(f"{path}: unreadable after repair: {error}") from None
    return summary


def reindex(bag: str | Path) -> dict[str, object]:
    """Repair the files of ``bag`` and rewrite its metadata.yaml; returns that information."""
    bag = Path(bag)
    if not bag.is_dir():
        raise ValueError(f"{bag}: no such bag directory")
    storage, files = storage_files(bag)
    for path in files:
        if storage == "mcap":
            repair_mcap(path)
        else:
            recover_sqlite(path)
    topics: dict[str, TopicSummary] = {}
    summaries = [summarize_file(path, topics) for path in files]
    information = bag_information(storage, summaries, list(topics.values()))
    write_metadata(bag, information)
    return information
