"""is_rtps: which Ethernet frames carry DDS's wire protocol (synthetic frames, no root)."""

from __future__ import annotations

import pytest
from rtps_sniffer import is_rtps

ETHERNET = bytes(12)  # destination and source addresses


def ipv4(payload: bytes, protocol: int = 17, fragment_offset: int = 0) -> bytes:
    header = bytearray(20)
    header[0] = 0x45  # version 4, 5 words
    header[6:8] = fragment_offset.to_bytes(2, "big")
    header[9] = protocol
    return ETHERNET + b"\x08\x00" + bytes(header) + payload


def udp(payload: bytes) -> bytes:
    return bytes(8) + payload


@pytest.mark.parametrize(
    ("frame", "rtps"),
    [
        (ipv4(udp(b"RTPS\x02\x03\x01\x0f")), True),
        (ipv4(udp(b"GET / HTTP/1.1")), False),
        (ipv4(b"\x00" * 20 + b"RTPS", protocol=6), False),  # TCP
        (ipv4(udp(b"RTPS"), fragment_offset=185), False),  # a later fragment has no UDP header
        (ETHERNET + b"\x86\xdd" + bytes([0x60] + [0] * 5 + [17] + [0] * 33) + udp(b"RTPS"), True),
        (ETHERNET + b"\x81\x00\x00\x01" + ipv4(udp(b"RTPS"))[12:], True),  # VLAN-tagged
        (ETHERNET + b"\x08\x06" + bytes(28), False),  # ARP
        (ETHERNET[:6], False),  # runt
    ],
)
def test_frames_with_an_rtps_header_in_udp_are_told_apart(frame, rtps):
    assert is_rtps(frame) is rtps
