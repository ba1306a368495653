"""The live view's channel table, ros2msg schemas and log times, without ROS.

The schemas are checked with the independent reader Foxglove's Python tools use (mcap_ros2):
each decodes bytes serialized by another serializer (rosbags) back to the same fields.
"""

from __future__ import annotations

import numpy as np
import pytest
from mcap_ros2._dynamic import generate_dynamic
from wheelclimb_sim.typestore import build_message, wheelclimb_typestore
from wheelclimb_view.channels import (
    BRIDGED,
    CLOCK,
    HEADER,
    NS,
    Bridged,
    TimeBase,
    header_stamp_ns,
    schema_text,
)

SEPARATOR = "=" * 80


def alarm_cdr(sec: int, nanosec: int, little_endian: bool = True) -> bytes:
    store = wheelclimb_typestore()
    msgtype = "wheelclimb_msgs/msg/DerailmentAlarm"
    fields = {
        "header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": "wheelset"},
        "run_id": "", "state": 4, "peak_count": 2,
        "peak_lateral_velocity_mps": np.array([0.061, -0.025]),
        "peak_times_s": np.array([1.25, 1.5]),
        "reason": "second peak then return",
    }  # fmt: skip
    message = build_message(store, msgtype, fields)
    return bytes(store.serialize_cdr(message, msgtype, little_endian=little_endian))


def test_the_stamp_is_read_from_the_serialized_header_in_either_byte_order():
    assert header_stamp_ns(alarm_cdr(12, 345_000_000)) == 12 * NS + 345_000_000
    assert header_stamp_ns(alarm_cdr(12, 345_000_000, little_endian=False)) == 12_345_000_000
    assert header_stamp_ns(alarm_cdr(-1, 5)) == -NS + 5  # before the epoch: sec is signed


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (b"\x00\x01\x00\x00\x01", "too short"),
        (b"\x00\x20\x00\x00" + bytes(8), "encapsulation 0x0020"),
        (b"\x00\x01\x00\x00" + (1).to_bytes(4, "little") + NS.to_bytes(4, "little"), "nanosec"),
    ],
)
def test_bytes_that_hold_no_header_stamp_are_refused(data, match):
    with pytest.raises(ValueError, match=match):
        header_stamp_ns(data)


def with_encapsulation(cdr: bytes, kind: int) -> bytes:
    return kind.to_bytes(2, "big") + cdr[2:]


@pytest.mark.parametrize("kind", [0x0000, 0x0001, 0x0006, 0x0007])
def test_plain_cdr_and_plain_xcdr2_are_read(kind):
    little = bool(kind & 1)
    cdr = with_encapsulation(alarm_cdr(12, 345_000_000, little_endian=little), kind)
    assert header_stamp_ns(cdr) == 12_345_000_000


@pytest.mark.parametrize("kind", [0x0002, 0x0003, 0x0008, 0x0009, 0x000A, 0x000B])
def test_parameter_list_and_delimited_encapsulations_hold_no_stamp_there(kind):
    # PL_CDR, delimited and parameter-list XCDR2: a member header or a length follows
    cdr = with_encapsulation(alarm_cdr(12, 345_000_000, little_endian=bool(kind & 1)), kind)
    with pytest.raises(ValueError, match=f"encapsulation 0x{kind:04x}"):
        header_stamp_ns(cdr)


class FakeClock:
    def __init__(self) -> None:
        self.reads = 0

    def __call__(self) -> int:
        self.reads += 1
        return 99


def test_every_channel_is_on_the_samples_time_base_the_clock_only_before_any():
    stamped = Bridged("/a", "wheelclimb_msgs/msg/DerailmentAlarm", HEADER)
    clocked = Bridged("/b", "diagnostic_msgs/msg/DiagnosticArray", CLOCK)
    clock = FakeClock()
    times = TimeBase(clock)
    # Stamped 0 before any sample (the diagnostics node's first STALE): 0, not the clock.
    assert times.log_time(stamped, alarm_cdr(0, 0)) == (0, None)
    assert times.log_time(clocked, b"") == (99, None)  # before any sample: the clock
    assert times.log_time(stamped, alarm_cdr(3, 7)) == (3 * NS + 7, None)
    assert times.log_time(stamped, alarm_cdr(2, 0)) == (2 * NS, None)  # late: its own stamp
    assert times.log_time(clocked, b"") == (3 * NS + 7, None)  # the latest sample stamp
    assert times.log_time(stamped, alarm_cdr(0, 0)) == (3 * NS + 7, None)  # not stamped
    assert clock.reads == 1  # read only before the first stamp, never per sample


def test_bytes_without_a_readable_stamp_take_the_latest_with_one_warning():
    stamped = Bridged("/a", "wheelclimb_msgs/msg/DerailmentAlarm", HEADER)
    times = TimeBase(FakeClock())
    times.log_time(stamped, alarm_cdr(3, 0))
    parameter_list = with_encapsulation(alarm_cdr(5, 0), 0x0003)
    log_time, warning = times.log_time(stamped, parameter_list)
    assert log_time == 3 * NS
    assert warning == "/a: unknown CDR encapsulation 0x0003; logged at the latest sample stamp"
    assert times.log_time(stamped, parameter_list) == (3 * NS, None)  # said once


def test_every_schema_decodes_what_another_serializer_wrote():
    msgtype = "wheelclimb_msgs/msg/DerailmentAlarm"
    text = schema_text(msgtype)
    own, *dependencies = text.split(f"{SEPARATOR}\n")
    assert own.startswith("uint8 NORMAL=0\n")  # the constants too
    assert "\nstd_msgs/Header header\n" in own
    assert [d.splitlines()[0] for d in dependencies] == [
        "MSG: std_msgs/Header", "MSG: builtin_interfaces/Time"]  # fmt: skip
    decoded = generate_dynamic(msgtype, text)[msgtype](alarm_cdr(12, 345_000_000))
    assert (decoded.header.stamp.sec, decoded.header.stamp.nanosec) == (12, 345_000_000)
    assert (decoded.state, decoded.peak_count, decoded.reason) == (4, 2, "second peak then return")
    np.testing.assert_array_equal(decoded.peak_lateral_velocity_mps, [0.061, -0.025])
    np.testing.assert_array_equal(decoded.peak_times_s, [1.25, 1.5])


@pytest.mark.parametrize("channel", BRIDGED, ids=[c.topic for c in BRIDGED])
def test_every_bridged_type_has_a_schema_the_reader_parses(channel):
    decoders = generate_dynamic(channel.msgtype, schema_text(channel.msgtype))
    assert channel.msgtype in decoders


def test_the_table_names_each_topic_once_and_stamps_only_samples():
    topics = [c.topic for c in BRIDGED]
    assert len(set(topics)) == len(topics)
    assert {c.topic for c in BRIDGED if c.log_time == CLOCK} == {
        "/diagnostics",  # stamped with its publisher's clock, not necessarily /clock
        "/wheelclimb/campaign/status",  # no header
    }


def test_a_type_without_definition_and_bad_entries_are_refused():
    with pytest.raises(ValueError, match="no definition"):
        schema_text("wheelclimb_msgs/msg/NoSuchType")
    with pytest.raises(ValueError, match="log_time"):
        Bridged("/a", "std_msgs/msg/String", "receipt")
    with pytest.raises(ValueError, match="pkg/msg/Type"):
        Bridged("/a", "std_msgs/String", CLOCK)
    with pytest.raises(ValueError, match="reliable"):
        Bridged("/a", "std_msgs/msg/String", CLOCK, latched=True, best_effort=True)
