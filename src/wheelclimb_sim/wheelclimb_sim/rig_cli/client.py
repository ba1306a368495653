"""One service call to the rig, every wait bounded and named (the thin ROS part of
``wheelclimb-rig``; :mod:`wheelclimb_sim.rig.start_run` is the pure part)."""

from __future__ import annotations

import argparse
import math
import os
import time

from wheelclimb_sim.rig.messages import STATUS_NAME, status_run_id

#: Default longest wait for the rig's service to appear [s]: discovery on loopback takes well
#: under a second once the node is up, and the command must give up within 10 s.
SERVICE_WAIT_S = 5.0
#: A service the graph no longer shows for this long during a call has gone [s].
GONE_S = 2.0
#: The rig's /diagnostics status (every second, also while it runs) silent this long during a
#: call: the rig is gone [s]. A killed process leaves the graph only when its DDS lease ends
#: (~20 s); its heartbeat stops at once.
HEARTBEAT_S = 5.0
#: Longest wait for StopRun's answer after a run given up (timeout, Ctrl-C) [s].
STOP_WAIT_S = 2.0
#: Longest wait for the rig's status, published once a second [s].
STATUS_WAIT_S = 1.5


def seconds(text: str) -> float:
    """An argparse type: a finite duration > 0 [s]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"{text} s: must be finite and > 0")
    return value


class ServiceMissingError(TimeoutError):
    """The service did not appear within the wait."""


class NoAnswerError(TimeoutError):
    """The call was made but no answer came within the wait (or the rig went away: ``gone``)."""

    def __init__(self, message: str, gone: bool = False) -> None:
        super().__init__(message)
        self.gone = gone


def type_name(service_type) -> str:
    """``package/srv/Name`` of a generated service class."""
    return f"{service_type.__module__.split('.')[0]}/srv/{service_type.__name__}"


class RigClient:
    """A short-lived node for calls to the rig; a context manager (rclpy inited and shut down).

    Ctrl-C arrives as KeyboardInterrupt (rclpy's own SIGINT handler is not installed), so the
    caller can still stop a run on the way out.
    """

    def __enter__(self) -> RigClient:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.signals import SignalHandlerOptions

        rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
        self._rclpy = rclpy
        self.node = rclpy.create_node(f"wheelclimb_rig_{os.getpid()}")
        self.heartbeat_s: float | None = None  # when the rig's status last came (monotonic)
        self.running: str | None = None  # the run it said is running ("": idle; None: unheard)
        self._clients: dict = {}
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 10)
        return self

    def _on_diagnostics(self, array) -> None:
        for status in array.status:
            if status.name == STATUS_NAME:
                self.heartbeat_s = time.monotonic()
                try:
                    self.running = status_run_id(status.message)
                except ValueError:
                    self.running = None

    def __exit__(self, *_exc) -> None:
        self.node.destroy_node()
        self._rclpy.try_shutdown()

    def status(self, wait_s: float = STATUS_WAIT_S) -> str | None:
        """The run the rig's next status says is running ("": idle), spinning at most
        ``wait_s`` for it; None when none came."""
        asked_s = time.monotonic()
        deadline = asked_s + wait_s
        while (self.heartbeat_s is None or self.heartbeat_s < asked_s) and (
            time.monotonic() < deadline
        ):
            self._rclpy.spin_once(self.node, timeout_sec=0.05)
        return (
            self.running if self.heartbeat_s is not None and self.heartbeat_s >= asked_s else None
        )

    def service(self, service_type, name: str, wait_s: float):
        """The client of ``name`` (made once), its service there.

        Raises:
            ServiceMissingError: no such service within ``wait_s``.
        """
        client = self._clients.get(name)
        if client is None:
            client = self._clients[name] = self.node.create_client(service_type, name)
        if not client.wait_for_service(timeout_sec=wait_s):
            domain = os.environ.get("ROS_DOMAIN_ID", "0")
            raise ServiceMissingError(
                f"no {name} service ({type_name(service_type)}) after waiting {wait_s:g} s: "
                f"is rig_node running on ROS_DOMAIN_ID {domain}?"
            )
        return client

    def call(self, service_type, name: str, request, wait_s: float, answer_s: float):
        """Call ``name`` and return its response.

        Raises:
            ServiceMissingError: no such service within ``wait_s``.
            NoAnswerError: no response within ``answer_s`` of the request, or the rig gone
                meanwhile (its service out of the graph for ``GONE_S``, or its status, once
                heard, silent for ``HEARTBEAT_S``).
        """
        client = self.service(service_type, name, wait_s)
        future = client.call_async(request)
        deadline = time.monotonic() + answer_s
        gone_since = None
        while not future.done():
            self._rclpy.spin_once(self.node, timeout_sec=0.05)
            now = time.monotonic()
            if client.service_is_ready():
                gone_since = None
            elif gone_since is None:
                gone_since = now
            elif now - gone_since > GONE_S:
                raise NoAnswerError(f"{name} went away before answering (rig_node stopped?)", True)
            if self.heartbeat_s is not None and now - self.heartbeat_s > HEARTBEAT_S:
                raise NoAnswerError(
                    f"no status from rig_node on /diagnostics for {HEARTBEAT_S:g} s while "
                    f"waiting for {name}: rig_node gone?",
                    True,
                )
            if now > deadline and not future.done():
                future.cancel()
                raise NoAnswerError(f"no answer from {name} within {answer_s:g} s of the request")
        return future.result()
