"""metadata.yaml of a rosbag2 bag, version 9 (what ``ros2 bag`` of Jazzy reads).

Written by the recorder when it closes and by ``reindex`` from the files of a bag whose writer
died; atomically (a temporary file renamed over it), so a reader never sees half a file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import dump_qos_v9
from ruamel.yaml import YAML

VERSION = 9


@dataclass
class TopicSummary:
    """One topic of a bag: what metadata.yaml says of it."""

    name: str
    msgtype: str
    digest: str
    qos: list[Qos] = field(default_factory=list)
    serialization_format: str = "cdr"
    count: int = 0


@dataclass
class FileSummary:
    """One storage file of a bag: name relative to the bag, first and last receive time [ns]."""

    name: str
    start_ns: int = 2**63 - 1
    end_ns: int = 0
    count: int = 0

    def add(self, timestamp_ns: int) -> None:
        self.start_ns = min(self.start_ns, timestamp_ns)
        self.end_ns = max(self.end_ns, timestamp_ns)
        self.count += 1

    def window(self) -> tuple[int, int]:
        """(start, duration) [ns]; (0, 0) for a file without messages."""
        return (self.start_ns, self.end_ns - self.start_ns) if self.count else (0, 0)


def bag_information(
    storage: str, files: list[FileSummary], topics: list[TopicSummary]
) -> dict[str, object]:
    """The ``rosbag2_bagfile_information`` mapping of a bag made of ``files``."""
    used = [f for f in files if f.count]
    start = min((f.start_ns for f in used), default=0)
    end = max((f.end_ns for f in used), default=0)
    return {
        "version": VERSION,
        "storage_identifier": storage,
        "relative_file_paths": [f.name for f in files],
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(f.count for f in files),
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.msgtype,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": dump_qos_v9(t.qos),
                    "type_description_hash": t.digest,
                },
                "message_count": t.count,
            }
            for t in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "files": [
            {
                "path": f.name,
                "starting_time": {"nanoseconds_since_epoch": f.window()[0]},
                "duration": {"nanoseconds": f.window()[1]},
                "message_count": f.count,
            }
            for f in files
        ],
        "custom_data": None,
        "ros_distro": "jazzy",
    }


def dump_yaml(data: object) -> str:
    """YAML text as rosbags and rosbag2 write it (block style)."""
    from io import StringIO

    yaml = YAML(typ="safe")
    yaml.default_flow_style = False
    stream = StringIO()
    yaml.dump(data, stream)
    return stream.getvalue()


def write_metadata(bag: Path, information: dict[str, object]) -> None:
    """Write ``bag/metadata.yaml`` atomically."""
    text = dump_yaml({"rosbag2_bagfile_information": information})
    temporary = bag / "metadata.yaml.tmp"
    temporary.write_text(text, encoding="utf-8")
    temporary.replace(bag / "metadata.yaml")
