"""The Foxglove client of test/foxglove_client (node.js, @foxglove/ws-protocol) for the live
view's test and benchmark: start it, read what it saw."""

from __future__ import annotations

import base64
import json
import os
import shutil
import socket
import subprocess
from dataclasses import dataclass
from pathlib import Path

CLIENT_DIR = Path(__file__).resolve().with_name("foxglove_client")


def client_missing() -> str | None:
    """Why the client cannot run here (no node, ``npm ci`` not run), or None."""
    if shutil.which("node") is None:
        return "node (node.js) is not installed"
    if not (CLIENT_DIR / "node_modules" / "@foxglove" / "ws-protocol").is_dir():
        return "test/foxglove_client has no node_modules: run make setup (npm ci)"
    return None


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def start_client(url: str, out: Path, *topics: str) -> subprocess.Popen:
    """The client connected to ``url``, subscribed to ``topics`` (none: all), writing its JSON
    lines to ``out``."""
    handle = out.open("w")
    return subprocess.Popen(
        ["node", str(CLIENT_DIR / "client.mjs"), url, *topics],
        stdout=handle,
        stderr=subprocess.STDOUT,
        env=dict(os.environ),
        cwd=CLIENT_DIR,
    )


def stop_client(client: subprocess.Popen | None) -> None:
    """End the client (it closes its connection on SIGTERM) and wait for it."""
    if client is not None:
        client.terminate()
        client.wait(timeout=10)


@dataclass
class Seen:
    """What the client printed: channels by topic, and messages (topic, log time [ns], time of
    receipt [Unix ns], payload)."""

    channels: dict[str, dict]
    messages: list[tuple[str, int, int, bytes]]
    other: list[str]

    def of(self, topic: str) -> list[tuple[int, int, bytes]]:
        return [(t, r, d) for name, t, r, d in self.messages if name == topic]


def read_seen(out: Path) -> Seen:
    """Parse the client's output; lines that are no JSON record (errors) are kept in ``other``."""
    channels: dict[str, dict] = {}
    messages: list[tuple[str, int, int, bytes]] = []
    other: list[str] = []
    for line in out.read_text().splitlines():
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            other.append(line)
            continue
        if record.get("kind") == "channel":
            channels[record["topic"]] = record
        elif record.get("kind") == "message":
            payload = base64.b64decode(record["data"])
            messages.append((record["topic"], int(record["logTimeNs"]),
                             int(record["receivedUnixNs"]), payload))  # fmt: skip
    return Seen(channels, messages, other)
