"""``campaign`` node: steps the forward speed from run to run on the live alarm (report 4.6).

Wiring only: the rules are :mod:`~wheelclimb_campaign.rules` and :mod:`~wheelclimb_campaign.watch`,
the course :class:`~wheelclimb_campaign.campaign.Campaign`, the report and plots pure modules.

Subscribes (raw, each run recorded into its own bag through
:class:`wheelclimb_bag.writing.bag_writer.BagWriter`, the recorder's, stamped with the time of
receipt):
``/wheelclimb/alarm``, ``/wheelclimb/pulse_scores``, ``/wheelclimb/lateral_velocity``,
``/diagnostics``, ``/wheelclimb/state`` (the rig's truth), ``/wheelclimb/imu`` and
``/wheelclimb/wheel_forces``. Calls ``/wheelclimb/start_run`` for each run (the response gives the
run's first and last sample stamps: what is stamped between them is the run's) and
``/wheelclimb/stop_run`` on a fail-safe stop. Publishes its events on
``/wheelclimb/campaign/status`` (std_msgs/String, one JSON object each: ``{"event": "next_speed"
| "start_run" | "run_done" | "stop", ...}``), reliable, transient local.

Operator mode (a real train, no rig): the node announces the next speed, then waits for the
operator's "start" and "end" (a std_msgs/String on ``/wheelclimb/campaign/operator``, or Enter
on the terminal); the run's window is the first to the last Imu stamp received between them.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.srv import GetParameters
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu
from std_msgs.msg import String
from wheelclimb_diag.peak_counter import AlarmState

from wheelclimb_campaign.campaign import Campaign
from wheelclimb_campaign.evidence import (
    AlarmSeen,
    PulseSeen,
    RunEnd,
    RunWindow,
    diagnosed_through,
    stamp_ns,
)
from wheelclimb_campaign.liveness import (
    RIG_PING_SERVICE,
    START_RUN_SERVICE,
    GraphView,
    Liveness,
)
from wheelclimb_campaign.progress import ProgressBar
from wheelclimb_campaign.rules import FAIL_SAFE, fail_safe
from wheelclimb_campaign.settings import CampaignSettings
from wheelclimb_campaign.watch import LiveWatch, WatchSettings
from wheelclimb_msgs.msg import DerailmentAlarm, PulseScore, WheelRailForces, WheelsetState
from wheelclimb_msgs.srv import StartRun, StopRun

OUTCOME_NAMES = {
    WheelsetState.OUTCOME_UNKNOWN: "undecided",
    WheelsetState.OUTCOME_NONDERAILMENT: "nonderailment",
    WheelsetState.OUTCOME_MARGINAL: "marginal",
    WheelsetState.OUTCOME_COMPLETE: "complete",
    WheelsetState.OUTCOME_NO_FLANGE_CONTACT: "no_flange_contact",
}
TOPICS = {  # topic -> (message class, its type name in the bag)
    "/wheelclimb/alarm": (DerailmentAlarm, "wheelclimb_msgs/msg/DerailmentAlarm"),
    "/wheelclimb/pulse_scores": (PulseScore, "wheelclimb_msgs/msg/PulseScore"),
    "/wheelclimb/lateral_velocity": (Vector3Stamped, "geometry_msgs/msg/Vector3Stamped"),
    "/diagnostics": (DiagnosticArray, "diagnostic_msgs/msg/DiagnosticArray"),
    "/wheelclimb/state": (WheelsetState, "wheelclimb_msgs/msg/WheelsetState"),
    "/wheelclimb/imu": (Imu, "sensor_msgs/msg/Imu"),
    "/wheelclimb/wheel_forces": (WheelRailForces, "wheelclimb_msgs/msg/WheelRailForces"),
}
STATUS_TOPIC = "/wheelclimb/campaign/status"
OPERATOR_TOPIC = "/wheelclimb/campaign/operator"
STOP_RUN_WAIT_S = 0.5
PING_WAIT_S = 0.5  # longest wait for rig_node's answer before a run (a round trip on a link)
#: Longest wait beyond settle_s for the diagnostics node to reach the run's last sample (its Imu
#: queue holds 2.5 s at 400 Hz); then the alarm is late (rules.judge_run).
CATCH_UP_S = 3.0
#: After the lateral velocity of the last sample, its alarm (published just after it) may follow.
LAST_ALARM_S = 0.2
GRAPH_PERIOD_S = 0.1  # how often the watch looks at the ROS graph
LATCHED_S = 0.3  # after the train side is there: for the alarm's latched state
SAMPLE_TOPICS = frozenset({"/wheelclimb/imu", "/wheelclimb/wheel_forces"})  # the rig's samples


def qos(depth: int, latched: bool = False, best_effort: bool = False) -> QoSProfile:
    """Reliable by default; ``best_effort`` matches reliable and best-effort (sensor data)
    publishers alike."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class CampaignNode(Node):
    """Collects what the nodes publish (and records it), watches for a fail-safe stop."""

    def __init__(self, watch: WatchSettings | None = None, operator: bool = False) -> None:
        super().__init__("campaign")
        self.watch = LiveWatch(watch, Liveness(rig=not operator))
        self._graph_due_s = 0.0
        self.alarms: list[AlarmSeen] = []
        self.pulses: list[PulseSeen] = []
        self.velocity: list[tuple[float, float]] = []
        self.last_velocity_ns: int | None = None
        self.truth_ids: list[tuple[int, str]] = []
        self.imu_stamps: list[int] = []
        self.bag = None
        self.marks: list[str] = []  # the operator's "start" / "end"
        self.stopped_event: dict | None = None
        for topic, (cls, _) in TOPICS.items():
            # The rig's samples best effort: over a link that drops, late samples are no use
            # and a reliable reader would have them resent; the alarm latched (its state).
            profile = qos(1000, latched=topic == "/wheelclimb/alarm",
                          best_effort=topic in SAMPLE_TOPICS)  # fmt: skip
            self.create_subscription(cls, topic, self._receiver(topic, cls), profile, raw=True)
        self.start_client = self.create_client(StartRun, START_RUN_SERVICE)
        self.stop_client = self.create_client(StopRun, "/wheelclimb/stop_run")
        self.ping_client = self.create_client(GetParameters, RIG_PING_SERVICE)
        self.status_pub = self.create_publisher(String, STATUS_TOPIC, qos(100, latched=True))
        self.create_subscription(String, OPERATOR_TOPIC, self._on_operator, qos(10))

    def _receiver(self, topic: str, cls):
        handle = {
            "/wheelclimb/alarm": self._on_alarm,
            "/wheelclimb/pulse_scores": self._on_pulse,
            "/wheelclimb/lateral_velocity": self._on_velocity,
            "/diagnostics": self._on_diagnostics,
            "/wheelclimb/state": self._on_state,
            "/wheelclimb/imu": self._on_imu,
        }.get(topic)

        sample = topic in SAMPLE_TOPICS

        def receive(raw: bytes) -> None:
            if sample:
                self.watch.liveness.sample(time.monotonic())
            if self.bag is not None:
                writer, index = self.bag
                writer.write(index[topic], self.get_clock().now().nanoseconds, raw)
            if handle is not None and (self.operator or handle != self._on_imu):
                handle(deserialize_message(raw, cls))

        return receive

    def _on_alarm(self, msg: DerailmentAlarm) -> None:
        state = AlarmState(msg.state)
        self.alarms.append(AlarmSeen(stamp_ns(msg.header.stamp), state,
                                     tuple(msg.peak_lateral_velocity_mps),
                                     tuple(msg.peak_times_s), msg.reason))  # fmt: skip
        self._after(self.watch.alarm(state, time.monotonic()))

    def _on_pulse(self, msg: PulseScore) -> None:
        verdicts = dict(zip(msg.criterion, msg.criterion_pass, strict=True))
        self.pulses.append(PulseSeen(stamp_ns(msg.header.stamp), msg.signal, msg.peak,
                                     msg.tat_s, msg.t_jnr_s, verdicts))  # fmt: skip

    def _on_velocity(self, msg: Vector3Stamped) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        self.velocity.append((t_ns * 1e-9, msg.vector.y))
        self.last_velocity_ns = max(t_ns, self.last_velocity_ns or t_ns)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        now = time.monotonic()
        for status in msg.status:
            level = status.level  # a ``byte`` field: bytes of length 1 in rclpy
            level = level[0] if isinstance(level, bytes) else int(level)
            self._after(self.watch.status(status.name, level, status.message, now))

    def _on_state(self, msg: WheelsetState) -> None:
        self.truth_ids.append((stamp_ns(msg.header.stamp), msg.run_id))

    def _on_imu(self, msg: Imu) -> None:
        if self.marks and self.marks[-1] == "start":
            self.imu_stamps.append(stamp_ns(msg.header.stamp))

    def _on_operator(self, msg: String) -> None:
        if msg.data.strip() in ("start", "end"):
            self.marks.append(msg.data.strip())

    def _after(self, failure) -> None:
        """Announce a stop the moment the watch decides it."""
        if failure is not None and self.stopped_event is None:
            latency = time.monotonic() - (self.watch.trigger_s or time.monotonic())
            self.stopped_event = {
                "event": "stop",
                "kind": failure.kind,
                "reason": failure.reason,
                "after_trigger_s": latency,
            }
            self.announce(self.stopped_event)

    def announce(self, event: dict) -> None:
        self.status_pub.publish(String(data=json.dumps(event)))

    @property
    def operator(self) -> bool:
        """Operator mode: no rig (its status, service and samples are not expected)."""
        return not self.watch.liveness.rig

    @operator.setter
    def operator(self, value: bool) -> None:
        self.watch.liveness.rig = not value

    def check(self) -> None:
        now = time.monotonic()
        if now >= self._graph_due_s:
            self._graph_due_s = now + GRAPH_PERIOD_S
            self.watch.liveness.graph(GraphView(
                self.start_client.service_is_ready(),
                self.count_publishers("/wheelclimb/imu"),
                self.count_publishers("/wheelclimb/alarm"),
            ))  # fmt: skip
        self._after(self.watch.check(now))

    def wait_for_train(self, wait_s: float, settle_s: float) -> None:
        """Spin until nothing a run needs is missing (a rig busy with a run not this campaign's
        counts as missing, and is followed by ``settle_s``, as a run of its own would be),
        saying what is awaited; RuntimeError after ``wait_s``."""
        deadline = time.monotonic() + wait_s
        said = None
        busy = False
        while missing := self.watch.liveness.missing(time.monotonic(), busy_counts=True):
            if time.monotonic() > deadline:
                raise RuntimeError(f"gave up after {wait_s:g} s: {missing}")
            if missing != said:
                said = missing
                print(f"waiting (at most {wait_s:g} s): {missing}", file=sys.stderr, flush=True)
            busy = busy or bool(self.watch.liveness.rig_busy_with)
            self.spin_for(0.05)
        self.watch.liveness.arm()
        self.spin_for(settle_s if busy else LATCHED_S)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self, timeout_sec=0.01)
            self.check()

    def stop_rig(self) -> None:
        """Ask the rig to end the run in progress (fail-safe), waiting briefly for its answer."""
        if self.stop_client.service_is_ready():
            self._call(self.stop_client, StopRun.Request(), STOP_RUN_WAIT_S)

    def confirm_rig(self):
        """Just before a run: the watch's failure when rig_node does not answer a harmless
        request (its parameters) within PING_WAIT_S, else None."""
        if self._call(self.ping_client, GetParameters.Request(), PING_WAIT_S):
            return None
        why = f"rig_node did not answer within {PING_WAIT_S:g} s (link down?)"
        return self.watch.fail(fail_safe(why), time.monotonic())

    def _call(self, client, request, wait_s: float) -> bool:
        """Call ``client``, spinning at most ``wait_s``; whether the answer came."""
        future = client.call_async(request)
        end = time.monotonic() + wait_s
        while not future.done() and time.monotonic() < end:
            rclpy.spin_once(self, timeout_sec=0.01)
        if not future.done():
            client.remove_pending_request(future)
        return future.done()

    def settle(self, settle_s: float, window: RunWindow | None) -> None:
        """Wait ``settle_s``, then on (at most CATCH_UP_S) until the diagnostics node's lateral
        velocity reaches the run's last sample, and LAST_ALARM_S more for that sample's alarm
        when it came late; the judging is the rules' (diagnosed_through)."""
        self.spin_for(settle_s)
        if window is None or window.empty or diagnosed_through(window, self.last_velocity_ns):
            return
        deadline = time.monotonic() + CATCH_UP_S
        while time.monotonic() < deadline:
            self.spin_for(0.02)
            if diagnosed_through(window, self.last_velocity_ns):
                self.spin_for(LAST_ALARM_S)
                return

    def truth_run_ids(self, window: RunWindow) -> frozenset[str]:
        return frozenset(run_id for t_ns, run_id in self.truth_ids if window.holds(t_ns))


def rig_run(node: CampaignNode, settings: CampaignSettings, speed: float, run_id: str):
    """One run through StartRun: its RunEnd, or None when the result is missing or late (the
    watch's failure, if any, is in ``node.watch.failure``)."""
    fields = settings.start_run_fields(speed, run_id)
    node.watch.liveness.run_started(time.monotonic())
    future = node.start_client.call_async(StartRun.Request(**fields))
    deadline = time.monotonic() + settings.duration_s + settings.result_margin_s
    while not future.done():
        rclpy.spin_once(node, timeout_sec=0.01)
        node.check()
        failure = node.watch.failure
        if failure is not None and failure.kind == FAIL_SAFE:
            node.stop_rig()
            return None
        if time.monotonic() > deadline:
            node._after(node.watch.fail(fail_safe("the run's result is late"), time.monotonic()))
            node.stop_rig()
            return None
    node.watch.run_ended()
    reply = future.result()
    return reply, RunWindow.of(reply)


def operator_run(node: CampaignNode, speed: float, run_id: str):
    """One run on a train: wait for the operator's start and end; the window from the Imu."""
    print(f"next speed {speed:g} m/s: Enter (or 'start' on {OPERATOR_TOPIC}) when the run begins",
          file=sys.stderr, flush=True)  # fmt: skip
    node.marks.clear()
    node.imu_stamps.clear()
    for mark in ("start", "end"):
        while not node.marks or node.marks[-1] != mark:
            rclpy.spin_once(node, timeout_sec=0.02)
            node.check()
            if node.watch.failure is not None and node.watch.failure.kind == FAIL_SAFE:
                return None
        if mark == "start":
            print("running: Enter (or 'end') when the run is over", file=sys.stderr, flush=True)
    node.watch.run_ended()
    stamps = node.imu_stamps
    window = RunWindow(min(stamps), max(stamps)) if stamps else RunWindow(1, 0)
    return run_id, window, len(stamps)


def _key_marks(node: CampaignNode) -> None:
    """Enter on the terminal gives the operator's next mark."""
    for _ in sys.stdin:
        node.marks.append("end" if node.marks and node.marks[-1] == "start" else "start")


def run_campaign(node: CampaignNode, settings: CampaignSettings, out_dir: Path,
                 record: bool = True, progress: ProgressBar | None = None) -> Campaign:  # fmt: skip
    """Step through the speeds until a rule stops the campaign; each run recorded in a bag."""
    from wheelclimb_bag.writing.bag_writer import BagWriter
    from wheelclimb_sim.typestore import wheelclimb_typestore

    campaign = Campaign(settings)
    prefix = settings.label or "campaign"
    if node.operator and sys.stdin.isatty():
        threading.Thread(target=_key_marks, args=(node,), daemon=True).start()
    node.wait_for_train(settings.wait_s, settings.settle_s)
    while (speed := campaign.next_speed_mps()) is not None:
        index = len(campaign.runs) + 1
        run_id = f"{prefix}-{index:02d}-{speed:g}mps"
        if progress:
            progress.update(index - 1, speed, "starting")
        node.announce({"event": "next_speed", "speed_mps": speed, "run_id": run_id})
        forbidden = node.watch.start_run(time.monotonic())
        if forbidden is None and not node.operator:
            forbidden = node.confirm_rig()
        if forbidden is not None:
            node._after(forbidden)
            campaign.refuse_start(forbidden)
            break
        bag_path = None
        if record:
            bag_path = out_dir / "runs" / run_id
            bag_path.parent.mkdir(parents=True, exist_ok=True)
            writer = BagWriter(bag_path, wheelclimb_typestore())
            node.bag = (writer, {t: writer.add_topic(t, name) for t, (_, name) in TOPICS.items()})
        node.announce({"event": "start_run", "speed_mps": speed, "run_id": run_id})
        end = None
        if node.operator:
            got = operator_run(node, speed, run_id)
            if got is not None:
                _, window, count = got
                end = RunEnd(run_id, True, "operator", window, count)
        else:
            got = rig_run(node, settings, speed, run_id)
            if got is not None:
                reply, window = got
                end = RunEnd(
                    reply.run_id, reply.success, reply.message, window, reply.samples_published,
                    OUTCOME_NAMES.get(reply.outcome, "undecided"), reply.max_flange_climb_m,
                    reply.peak_wheel_lv, node.truth_run_ids(window),
                )  # fmt: skip
        if progress:
            progress.update(index - 1, speed, "settling")
        failed = node.watch.failure is not None and node.watch.failure.kind == FAIL_SAFE
        if failed:
            node.spin_for(0.3)
        else:
            node.settle(settings.settle_s, None if end is None else end.window)
        if end is not None and not node.operator:  # truth ids of samples that came late too
            end = dataclasses.replace(end, truth_run_ids=node.truth_run_ids(end.window))
        velocity = np.array(node.velocity).reshape(-1, 2).T
        decision = campaign.record_run(
            run_id, end, node.alarms, node.pulses, (velocity[0], velocity[1]),
            node.watch.failure, None if bag_path is None else str(bag_path), node.last_velocity_ns,
        )  # fmt: skip
        if node.bag is not None:
            node.bag[0].close()
            node.bag = None
        node.announce({"event": "run_done", "speed_mps": speed, "run_id": run_id,
                       "decision": decision.kind, "reason": decision.reason})  # fmt: skip
        if not decision.step_up:
            node._after(decision)
        if progress:
            progress.update(index, speed, decision.reason)
    return campaign


def main(args=None) -> int:
    """``ros2 run wheelclimb_campaign campaign --ros-args -p speeds_mps:=[2.0,3.0] ...``."""
    import math

    from wheelclimb_sim.node_parameters import ParameterSpec, exit_if_help

    from wheelclimb_campaign.plots import write_plots
    from wheelclimb_campaign.report import write_report
    from wheelclimb_campaign.simulator import simulator_model

    d = CampaignSettings  # its fields' defaults
    declared = {
        "params": d.params, "speeds_mps": [2.0, 3.0, 4.0, 5.0, 6.0], "yaw_deg": 0.0,
        "misalignment_mm": 0.0, "misalignment_length_m": d.track_misalignment_length_m,
        "force_n": d.force_n, "hold_s": d.hold_s, "duration_s": d.duration_s,
        "result_margin_s": d.result_margin_s, "wait_s": d.wait_s,
        "out_dir": "campaign_report", "record": True, "operator": False,
    }  # fmt: skip
    specs = [
        ParameterSpec(name, v, "see wheelclimb-campaign run --help") for name, v in declared.items()
    ]
    exit_if_help(args, "campaign", "A speed-stepping campaign on the live alarm.", specs)
    rclpy.init(args=args)
    node = CampaignNode()
    values = {name: node.declare_parameter(name, v).value for name, v in declared.items()}
    node.operator = values["operator"]
    try:
        settings = CampaignSettings(
            speeds_mps=tuple(float(v) for v in values["speeds_mps"]),
            params=values["params"],
            yaw_rad=math.radians(values["yaw_deg"]),
            track_misalignment_m=-1e-3 * values["misalignment_mm"],
            track_misalignment_length_m=values["misalignment_length_m"],
            force_n=values["force_n"],
            hold_s=values["hold_s"],
            duration_s=values["duration_s"],
            result_margin_s=values["result_margin_s"],
            wait_s=values["wait_s"],
        )
        out_dir = Path(values["out_dir"])
        progress = ProgressBar(len(settings.speeds_mps))
        try:
            campaign = run_campaign(node, settings, out_dir, values["record"], progress)
        finally:
            progress.close()
        write_report(campaign, out_dir, model=simulator_model())
        write_plots(campaign, out_dir)
        print(json.dumps(campaign.result()))
    except (ValueError, RuntimeError, OSError) as error:
        node.get_logger().error(str(error))
        return 2
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
