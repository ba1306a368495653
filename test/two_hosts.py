"""Two hosts on one machine: a train and a control car in two Linux network namespaces.

:class:`HostPair` makes two namespaces joined by a veth pair of their own (addresses only inside
them, loopback up in each), starts processes in either (``ip netns exec``) with discovery
limited to that link (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, the other end in
``ROS_STATIC_PEERS``), sets the link down and up, and removes everything in :meth:`remove`.
Needs root and iproute2's ``ip``; :func:`unavailable` says why not when they are missing.
Used by test/test_two_hosts.py and src/wheelclimb_campaign/benchmarks/link_faults.py.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
import subprocess
import threading
import time
from pathlib import Path

#: 0 deg, 2 mm over 1 m: no flange contact at 2-4 m/s, every run NORMAL.
QUIET = ("--speeds-mps", "2", "3", "4", "--yaw-deg", "0", "--misalignment-mm", "2")
START_WAIT_S = "120"  # a campaign may start while the rig still compiles its model
RIG_RUN = re.compile(r"run (\S+?):? .*?(\d+) of (\d+) samples published")
NETNS_WAIT_S = 5.0
PREFIX = "wheelclimb-"  # namespace names: wheelclimb-<pid>-<hex>-train / -car
ADDRESSES = {"train": "10.203.20.1", "car": "10.203.20.2"}  # a /30 inside the namespaces only
OBSERVER = Path(__file__).with_name("two_hosts_observer.py")


def unavailable() -> str | None:
    """Why namespaces cannot be made here (no ``ip``, not root), None when they can."""
    if shutil.which("ip") is None:
        return "needs iproute2's `ip` (apt-get install iproute2)"
    if os.geteuid() != 0:
        return "needs root to create network namespaces"
    return None


def host_tx_packets() -> dict[str, int]:
    """Packets sent so far by each of this (the host's) namespace's interfaces but loopback."""
    counters = {}
    for interface in Path("/sys/class/net").iterdir():
        if interface.name != "lo":
            counters[interface.name] = int((interface / "statistics/tx_packets").read_text())
    return counters


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True)


def _remove_orphans() -> None:
    """Namespaces a killed earlier run left behind (its pid gone)."""
    names = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    for line in names.splitlines():
        name = line.split()[0] if line.strip() else ""
        parts = name.split("-")
        orphan = len(parts) == 4 and parts[1].isdigit() and not Path(f"/proc/{parts[1]}").exists()
        if name.startswith(PREFIX) and orphan:
            subprocess.run(["ip", "netns", "del", name], capture_output=True)


class Output:
    """A process's output lines with their arrival (monotonic [s]), read by a thread."""

    def __init__(self, process: subprocess.Popen) -> None:
        self.lines: list[tuple[float, str]] = []
        self._thread = threading.Thread(target=self._read, args=(process,), daemon=True)
        self._thread.start()

    def _read(self, process: subprocess.Popen) -> None:
        for line in process.stdout:
            self.lines.append((time.monotonic(), line.rstrip("\n")))

    def text(self) -> str:
        return "\n".join(line for _, line in self.lines)

    def wait_for(self, needle: str, timeout_s: float) -> float | None:
        """Arrival of the first line holding ``needle``, waiting up to ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while True:
            hit = next((t for t, line in self.lines if needle in line), None)
            if hit is not None or time.monotonic() > deadline:
                return hit
            time.sleep(0.02)

    def events(self) -> list[dict]:
        """The JSON lines (the observer's), each with its ``t`` (monotonic [s])."""
        return [json.loads(line) for _, line in self.lines if line.startswith("{")]


class HostPair:
    """Two namespaces, ``train`` and ``car``, joined by a veth pair; see the module doc."""

    def __init__(self, base_env: dict[str, str]) -> None:
        _remove_orphans()
        tag = f"{os.getpid()}-{secrets.token_hex(3)}"
        self.netns = {side: f"{PREFIX}{tag}-{side}" for side in ADDRESSES}
        self.veth = {side: f"wc{side[0]}{secrets.token_hex(4)}" for side in ADDRESSES}
        self.base_env = base_env
        self.processes: list[subprocess.Popen] = []
        try:
            for name in self.netns.values():
                _ip("netns", "add", name)
            _ip("link", "add", self.veth["train"], "type", "veth", "peer", "name", self.veth["car"])
            for side, name in self.netns.items():
                _ip("link", "set", self.veth[side], "netns", name)
                _ip("-n", name, "addr", "add", f"{ADDRESSES[side]}/30", "dev", self.veth[side])
                _ip("-n", name, "link", "set", "lo", "up")
                _ip("-n", name, "link", "set", self.veth[side], "up")
        except BaseException:
            self.remove()
            raise

    def env(self, side: str) -> dict[str, str]:
        """Discovery limited to the link: loopback, and the other end as a static peer."""
        peer = next(address for s, address in ADDRESSES.items() if s != side)
        env = dict(self.base_env, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        env.update(ROS_STATIC_PEERS=peer, PYTHONUNBUFFERED="1", RCUTILS_LOGGING_BUFFERED_STREAM="0")
        return env

    def start(self, side: str, command: list, **env: str) -> tuple[subprocess.Popen, Output]:
        """Run ``command`` in ``side``'s namespace; its output (stdout and stderr) read live."""
        process = subprocess.Popen(
            ["ip", "netns", "exec", self.netns[side], *map(str, command)],
            env=dict(self.env(side), **env),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            text=True,
        )
        self.processes.append(process)
        deadline = time.monotonic() + NETNS_WAIT_S  # `ip` enters the namespace, then execs
        while self.in_host_namespace() and time.monotonic() < deadline:
            time.sleep(0.001)
        return process, Output(process)

    def observe(self) -> tuple[subprocess.Popen, Output]:
        """The control car's observer (two_hosts_observer.py): the campaign's events and the
        first Imu sample after each start, as JSON lines."""
        process, output = self.start("car", ["python", OBSERVER])
        if output.wait_for('"ready"', 60.0) is None:
            raise RuntimeError(f"the observer did not start:\n{output.text()}")
        return process, output

    def link(self, up: bool) -> None:
        """Set the train's end of the link up or down."""
        _ip("-n", self.netns["train"], "link", "set", self.veth["train"], "up" if up else "down")

    def interfaces(self, side: str) -> list[str]:
        """The interfaces in ``side``'s namespace."""
        out = subprocess.run(["ip", "-n", self.netns[side], "-o", "link"], capture_output=True,
                             text=True, check=True).stdout  # fmt: skip
        return sorted(line.split(":")[1].strip().split("@")[0] for line in out.splitlines())

    def veth_tx_packets(self) -> int:
        """Packets the train's end of the link has sent."""
        out = subprocess.run(
            ["ip", "netns", "exec", self.netns["train"], "cat",
             f"/sys/class/net/{self.veth['train']}/statistics/tx_packets"],
            capture_output=True, text=True, check=True,
        ).stdout  # fmt: skip
        return int(out)

    def in_host_namespace(self) -> list[int]:
        """The pids of the running processes started here that are in the host's namespace."""
        host = os.readlink("/proc/self/ns/net")
        pids = []
        for process in self.processes:
            try:
                if process.poll() is None and os.readlink(f"/proc/{process.pid}/ns/net") == host:
                    pids.append(process.pid)
            except FileNotFoundError:  # ended meanwhile
                pass
        return pids

    def remove(self) -> None:
        """Kill what runs in the namespaces, then delete them (the veth pair goes with them)."""
        for process in self.processes:
            if process.poll() is None:
                process.kill()
            process.wait()
        for name in self.netns.values():
            subprocess.run(["ip", "netns", "del", name], capture_output=True)


class Train:
    """The train side in ``hosts``' train namespace: rig_node (real time), diagnostics_node,
    criteria_node; ``executable(package, name)`` resolves a node as ``ros2 run`` does."""

    def __init__(self, hosts: HostPair, executable) -> None:
        self.hosts, self.executable = hosts, executable
        self.start_rig()
        self.start_diagnostics()
        self.criteria = hosts.start("train", [executable("wheelclimb_diag", "criteria_node")])[0]

    def start_rig(self) -> None:
        command = [self.executable("wheelclimb_sim", "rig_node"), "--ros-args",
                   "-p", "real_time_factor:=1.0"]  # fmt: skip
        self.rig, self.rig_out = self.hosts.start("train", command)

    def start_diagnostics(self) -> None:
        command = [self.executable("wheelclimb_diag", "diagnostics_node")]
        self.diagnostics = self.hosts.start("train", command)[0]

    def runs(self, label: str) -> dict[str, tuple[int, int]]:
        """(samples published, the run's samples) per run whose id starts with ``label``, in
        order (the rig's log)."""
        return {m[1]: (int(m[2]), int(m[3])) for _, line in self.rig_out.lines
                if (m := RIG_RUN.search(line)) and m[1].startswith(label)}  # fmt: skip


def start_campaign(hosts: HostPair, executable, side: str, out, label: str, *args: str):
    """Start ``wheelclimb-campaign run --json`` in ``side``'s namespace: (process, output)."""
    command = [executable("wheelclimb_campaign", "wheelclimb-campaign"), "run", *args,
               "--misalignment-length-m", "1.0", "--out", out, "--json", "--label", label,
               "--wait-s", START_WAIT_S]  # fmt: skip
    return hosts.start(side, command)


def events(observer: Output, since_s: float, name: str) -> list[dict]:
    """The observer's events ``name`` that arrived after ``since_s``."""
    return [e for e in observer.events() if e["t"] >= since_s and e["event"] == name]


def wait_event(observer: Output, since_s: float, name: str, timeout_s: float = 150.0) -> dict:
    """The first event ``name`` after ``since_s``; TimeoutError after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not (found := events(observer, since_s, name)):
        if time.monotonic() > deadline:
            raise TimeoutError(f"no {name} event in {timeout_s:g} s:\n{observer.text()}")
        time.sleep(0.01)
    return found[0]


def in_a_run(hosts: HostPair, executable, observer: Output, out, label: str, duration_s: str):
    """A quiet campaign started in the control car, once its first run's samples arrive there:
    (when it was started, its process, its output)."""
    since = time.monotonic()
    process, output = start_campaign(hosts, executable, "car", out, label, *QUIET,
                                     "--duration-s", duration_s)  # fmt: skip
    wait_event(observer, since, "first_sample")
    return since, process, output


def finish(process: subprocess.Popen, output: Output, timeout_s: float = 120.0):
    """The campaign's exit code and its --json result (None when it printed none)."""
    process.wait(timeout=timeout_s)
    time.sleep(0.1)  # the reader thread's last lines
    line = next((ln for _, ln in output.lines if ln.startswith('{"stopped_at_mps"')), None)
    return process.returncode, None if line is None else json.loads(line)


def link_down(hosts: HostPair, seconds: float) -> float:
    """Set the link down for ``seconds``, then up again; when it went down."""
    down_s = time.monotonic()
    hosts.link(up=False)
    time.sleep(seconds)
    hosts.link(up=True)
    return down_s
