"""What the live view bridges to Foxglove, without ROS: the channel table, schemas, log times.

Every bridged topic becomes a Foxglove channel of message encoding ``cdr`` whose schema (encoding
``ros2msg``) is the message's full definition: its own fields, then each type it uses after a
line of 80 ``=`` and ``MSG: pkg/Type`` (the text rosbag2 stores in MCAP, which Foxglove reads).
The serialized bytes received are logged as they are. A message's log time is its header stamp
(the sample's time, on the rig's /clock or the bag's); a topic whose stamp is another node's
clock or that has no header is logged at the latest sample stamp seen, so that every channel is
on the samples' time base whether or not /clock is published (a bag played without ``--clock``);
only before any sample stamp came is the view node's clock taken (:class:`TimeBase`).
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

ROS2MSG = "ros2msg"
CDR = "cdr"
HEADER = "header"  # log time: the message's header stamp
CLOCK = "clock"  # log time: the latest sample stamp seen (the view's clock before any)
NS = 1_000_000_000
#: The CDR encapsulation kinds (first two bytes, big-endian) whose first bytes after the header
#: are the message's first field: plain CDR and plain XCDR2, each big-endian (even) and
#: little-endian (odd). Parameter-list and delimited encodings put a member header or a length
#: there, not the stamp.
ENCAPSULATIONS = frozenset((0x0000, 0x0001, 0x0006, 0x0007))
ENCAPSULATION_BYTES = 4
_STAMP = struct.Struct("<iI"), struct.Struct(">iI")  # builtin_interfaces/Time: sec, nanosec


@dataclass(frozen=True)
class Bridged:
    """One topic the view passes through: name, ROS type, QoS wanted, where its log time is.

    ``latched``: subscribed reliable and transient local (a late view gets the current state);
    ``best_effort``: a sample stream (a view never slows its publisher down); else reliable.
    """

    topic: str
    msgtype: str
    log_time: str
    latched: bool = False
    best_effort: bool = False

    def __post_init__(self) -> None:
        if self.log_time not in (HEADER, CLOCK):
            raise ValueError(f"{self.topic}: log_time must be {HEADER!r} or {CLOCK!r}")
        if self.msgtype.count("/") != 2:
            raise ValueError(f"{self.topic}: type {self.msgtype!r} is not pkg/msg/Type")
        if self.latched and self.best_effort:
            raise ValueError(f"{self.topic}: a latched topic is subscribed reliable")


#: The topics a test engineer watches. The campaign publishes its speed, run and decision only as
#: JSON events on its status topic (std_msgs/String); the view also derives plottable channels
#: from them (wheelclimb_view.derived).
BRIDGED: tuple[Bridged, ...] = (
    Bridged("/wheelclimb/alarm", "wheelclimb_msgs/msg/DerailmentAlarm", HEADER, latched=True),
    Bridged("/wheelclimb/lateral_velocity", "geometry_msgs/msg/Vector3Stamped", HEADER,
            best_effort=True),
    Bridged("/wheelclimb/wheel_forces", "wheelclimb_msgs/msg/WheelRailForces", HEADER,
            best_effort=True),
    Bridged("/wheelclimb/pulse_scores", "wheelclimb_msgs/msg/PulseScore", HEADER),
    Bridged("/wheelclimb/campaign/status", "std_msgs/msg/String", CLOCK, latched=True),
    Bridged("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", CLOCK),
)  # fmt: skip


@cache
def schema_text(msgtype: str) -> str:
    """The ``ros2msg`` schema of ``msgtype`` (``pkg/msg/Type``): its definition and every type it
    depends on, as rosbag2 writes it into MCAP. Raises ValueError for a type not known here."""
    from rosbags.typesys import TypesysError
    from wheelclimb_sim.typestore import wheelclimb_typestore

    try:
        text, _ = wheelclimb_typestore().generate_msgdef(msgtype, ros_version=2)
    except (KeyError, TypesysError):
        raise ValueError(f"type {msgtype} has no definition here") from None
    return text


def header_stamp_ns(cdr: bytes | memoryview) -> int:
    """The stamp of the ``std_msgs/Header`` that begins a serialized message [ns].

    Raises ValueError for an unknown encapsulation, a buffer too short or a nanosecond field out
    of range (not a header)."""
    if len(cdr) < ENCAPSULATION_BYTES + _STAMP[0].size:
        raise ValueError(f"{len(cdr)} bytes: too short for an encapsulation and a stamp")
    kind = int.from_bytes(cdr[:2], "big")
    if kind not in ENCAPSULATIONS:
        raise ValueError(f"unknown CDR encapsulation 0x{kind:04x}")
    layout = _STAMP[0] if kind & 1 else _STAMP[1]
    sec, nanosec = layout.unpack_from(cdr, ENCAPSULATION_BYTES)
    if nanosec >= NS:
        raise ValueError(f"nanosec {nanosec} out of range: no header stamp here")
    return sec * NS + nanosec


class TimeBase:
    """Log times on the samples' time base: each HEADER message at its header stamp, everything
    else at the latest (largest) header stamp seen; the clock, read only then, before any."""

    def __init__(self, clock_ns: Callable[[], int]) -> None:
        self._clock_ns = clock_ns
        self.latest_ns: int | None = None
        self._warned: set[str] = set()

    def latest(self) -> int:
        """The latest sample stamp seen [ns]; the clock's reading before any."""
        return self._clock_ns() if self.latest_ns is None else self.latest_ns

    def log_time(self, channel: Bridged, cdr: bytes | memoryview) -> tuple[int, str | None]:
        """The log time of one message [ns] and, the first time a HEADER channel's bytes hold no
        readable stamp (an encapsulation other than plain CDR or XCDR2, too short), the warning
        to give once: such a message takes :meth:`latest`, and one stamped 0 (unstamped, or a
        node's STALE before any sample) the latest sample stamp, or 0 before any."""
        if channel.log_time == CLOCK:
            return self.latest(), None
        try:
            stamp = header_stamp_ns(cdr)
        except ValueError as error:
            warning = None
            if channel.topic not in self._warned:
                self._warned.add(channel.topic)
                warning = f"{channel.topic}: {error}; logged at the latest sample stamp"
            return self.latest(), warning
        if not stamp:  # unstamped, or stamped at the samples' origin: never the node's clock
            return (self.latest_ns or 0), None
        self.latest_ns = stamp if self.latest_ns is None else max(self.latest_ns, stamp)
        return stamp, None
