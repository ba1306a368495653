"""Helpers the system tests share: resolving node executables, running processes, waiting."""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Callable
from pathlib import Path


def node_executable(package: str, executable: str) -> Path:
    """Path of ``executable`` of ``package`` as ``ros2 run`` finds it.

    ``ros2 run`` looks the package's prefix up in the ament index and runs
    ``<prefix>/lib/<package>/<executable>``; this does the same.
    """
    from ament_index_python.packages import get_package_prefix

    path = Path(get_package_prefix(package)) / "lib" / package / executable
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"{package}/{executable}: no executable at {path}")
    return path


def start(command: list[str | os.PathLike], env: dict[str, str]) -> subprocess.Popen:
    """Start a process whose output the test can read after it ends."""
    return subprocess.Popen(
        [str(c) for c in command],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def stop(process: subprocess.Popen, timeout_s: float = 10.0, interrupt: bool = True) -> str:
    """Interrupt a process (as Ctrl-C would; ``interrupt=False``: it was interrupted already, a
    second Ctrl-C would break its shutdown), wait for it, return what it printed."""
    if interrupt:
        ctrl_c(process, timeout_s)
    output, _ = process.communicate()
    return output


def ctrl_c(process: subprocess.Popen, timeout_s: float = 10.0) -> None:
    """Interrupt a running process (SIGINT), kill it if it has not ended after ``timeout_s``."""
    if process.poll() is None:
        process.send_signal(2)
        try:
            process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def spin_until(node, condition: Callable[[], bool], timeout_s: float) -> bool:
    """Spin ``node`` until ``condition()`` holds or ``timeout_s`` passes; return whether it held."""
    import rclpy

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        rclpy.spin_once(node, timeout_sec=0.05)
    return condition()


def multicast_packets_sent() -> int:
    """IPv4 and IPv6 multicast datagrams this machine has sent on all interfaces
    (/proc/net/netstat IpExt OutMcastPkts, /proc/net/snmp6 Ip6OutMcastPkts)."""
    lines = Path("/proc/net/netstat").read_text().splitlines()
    ipv4 = None
    for header, values in zip(lines[::2], lines[1::2], strict=True):
        if header.startswith("IpExt:"):
            fields = dict(zip(header.split()[1:], values.split()[1:], strict=True))
            ipv4 = int(fields["OutMcastPkts"])
    if ipv4 is None:
        raise RuntimeError("/proc/net/netstat has no IpExt line")
    snmp6 = Path("/proc/net/snmp6")
    ipv6 = 0
    if snmp6.exists():
        counters = dict(line.split() for line in snmp6.read_text().splitlines() if line.strip())
        ipv6 = int(counters.get("Ip6OutMcastPkts", 0))
    return ipv4 + ipv6
