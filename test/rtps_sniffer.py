"""Counting the DDS (RTPS) packets an interface carries, with a raw packet socket (root).

The two-host tests assert that no DDS packet leaves the namespaces and loopback: packet
counters alone cannot say that on a machine where other processes talk, so :class:`RtpsSniffer`
reads every frame of the host's own interfaces while the tests run and counts those whose UDP
payload begins with RTPS's magic (the DDS wire protocol, OMG DDSI-RTPS 2.x, section 8.3.3).
"""

from __future__ import annotations

import socket
import threading
from collections import Counter
from pathlib import Path

ETH_P_ALL = 0x0003
ETHERTYPE_VLAN, ETHERTYPE_IPV4, ETHERTYPE_IPV6 = 0x8100, 0x0800, 0x86DD
UDP = 17
RTPS_MAGIC = b"RTPS"


def is_rtps(frame: bytes) -> bool:
    """True for an Ethernet frame carrying a UDP datagram that starts with an RTPS header (the
    first fragment of a fragmented one included)."""
    l3, ethertype = 14, int.from_bytes(frame[12:14], "big")
    if ethertype == ETHERTYPE_VLAN:
        l3, ethertype = 18, int.from_bytes(frame[16:18], "big")
    if ethertype == ETHERTYPE_IPV4 and len(frame) > l3 + 9:
        protocol, l4 = frame[l3 + 9], l3 + (frame[l3] & 0x0F) * 4
        if int.from_bytes(frame[l3 + 6 : l3 + 8], "big") & 0x1FFF:  # a later fragment
            return False
    elif ethertype == ETHERTYPE_IPV6 and len(frame) > l3 + 40:
        protocol, l4 = frame[l3 + 6], l3 + 40
    else:
        return False
    return protocol == UDP and frame[l4 + 8 : l4 + 12] == RTPS_MAGIC


def up_interfaces() -> list[str]:
    """This namespace's interfaces that are up (IFF_UP), loopback left out: a down one carries
    nothing, and a packet socket on it fails with ENETDOWN."""
    return sorted(
        path.name
        for path in Path("/sys/class/net").iterdir()
        if path.name != "lo" and int((path / "flags").read_text(), 16) & 0x1
    )


class RtpsSniffer:
    """RTPS packets seen on ``interfaces`` (sent or received) between :meth:`start` and
    :meth:`stop`, per interface, in :attr:`counts`; a socket that failed meanwhile (the
    interface went down), in :attr:`errors`."""

    def __init__(self, interfaces: list[str]) -> None:
        self.interfaces = interfaces
        self.counts: Counter[str] = Counter()
        self.frames: Counter[str] = Counter()
        self.errors: dict[str, str] = {}
        self._stopped = threading.Event()
        self._threads: list[threading.Thread] = []

    def start(self) -> RtpsSniffer:
        for name in self.interfaces:
            sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
            sock.bind((name, 0))
            sock.settimeout(0.2)
            thread = threading.Thread(target=self._read, args=(sock, name), daemon=True)
            thread.start()
            self._threads.append(thread)
        return self

    def _read(self, sock: socket.socket, name: str) -> None:
        with sock:
            while not self._stopped.is_set():
                try:
                    frame = sock.recv(65535)
                except TimeoutError:
                    continue
                except OSError as error:
                    self.errors[name] = str(error)
                    return
                self.frames[name] += 1
                if is_rtps(frame):
                    self.counts[name] += 1

    def stop(self) -> Counter[str]:
        self._stopped.set()
        for thread in self._threads:
            thread.join(timeout=2.0)
        return self.counts
