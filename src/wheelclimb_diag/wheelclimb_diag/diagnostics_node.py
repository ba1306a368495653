"""``diagnostics_node``: the lateral-velocity derailment alarm over ROS 2 (report 4.6).

Wiring only; the algorithm is :class:`~wheelclimb_diag.detection.Detector`, the same per-sample
code as ``wheelclimb-diag detect``, so the alarms equal the offline function's on the same samples.

Topics:

- subscribes ``/wheelclimb/imu`` (sensor_msgs/Imu): ``linear_acceleration.<imu_axis>`` times
  ``imu_sign`` is the lateral acceleration (REP-103 y, left +), ``header.stamp`` its time;
  an Imu whose ``header.frame_id`` is not ``frame_id`` (when that parameter is set) is refused
  with ERROR. Reliable QoS, depth 1000 (2.5 s at 400 Hz: a node stalled on a busy machine
  catches up instead of losing samples), unless ``imu_best_effort`` (for sensor-data drivers).
- the input is one stream, as on a train, whose accelerometer carries no run id: the node
  needs no run ids (the rig's /wheelclimb/state is not read) and leaves the alarm's ``run_id``
  empty. A gap longer than ``max_gap_s`` restarts the detector (the rig's runs lie at least
  0.1 s apart, so each run starts afresh); who wants a run's alarms takes those stamped within
  the run's first and last sample stamps (the rig's StartRun response gives them).
- publishes ``/wheelclimb/alarm`` (wheelclimb_msgs/DerailmentAlarm), reliable, transient local,
  depth 1, so a late subscriber gets the current state at once: on every change of state or
  peaks, and on every sample when ``publish_every_sample`` (for latency measurement); the header
  stamp is the Imu sample's, so every alarm is in the samples' one time base: a STALE for silence
  is stamped just after the last sample received, the first STALE (no input yet) 0
  (node_status.stale_stamp_ns; never the node's clock, so the wall clock never mixes in).
- publishes ``/wheelclimb/lateral_velocity`` (geometry_msgs/Vector3Stamped: ``vector.y`` is the
  estimated lateral velocity [m/s], REP-103; x and z are 0). Stamped, so a plot or a latency
  measurement lines it up with the Imu sample it came from.
- publishes ``/diagnostics`` (diagnostic_msgs/DiagnosticArray), one status "wheelclimb_diag:
  lateral velocity alarm": every ``diagnostics_period_s`` and at once when the level worsens,
  with the worst level since the last report (OK, WARN, ERROR; STALE only when no Imu message at
  all arrived for ``stale_timeout_s``: a stream of rejected samples reports their ERROR or WARN)
  and key values (state, sample rate, velocity, issue counts, last issue).

When no Imu message has come for ``stale_timeout_s`` (wall time, also under ``use_sim_time``) the
alarm is republished as STALE (the detector itself resumes with the next sample; a gap longer
than ``max_gap_s`` restarts it). Rejected samples are no silence: the detector's own output for
them is published (STALE while NORMAL, an event state held).

The simulator's runs (and ``rig_node``'s) start at the actuator trigger, with the wheelset already
moving, so by default the bias is the known ``bias_mps2`` (0) and the warm-up is 17 samples for
the rate (replayed into the detector at its end, lateral_velocity.py);
``estimate_bias:=true`` learns it from the first ``warmup_samples``, which must then be at rest
(a real rig's lead-in).

Parameters (declared with descriptors and ranges; a set that fails the detector's own checks is
refused with the reason): see :data:`PARAMETERS`. A change of the detector's parameters rebuilds
it, which would drop the peaks of an event under way and lower its alarm; so while the alarm is
in an event state (FLANGE_CONTACT ... DERAILING) and input flows, such a change is refused with
that reason (set it again once the alarm is NORMAL, or the input has gone STALE). Parameters the
detector does not hold (``frame_id``, ``imu_axis``, ``stale_timeout_s``, ...) apply at once.
"""

from __future__ import annotations

import dataclasses
import time

from wheelclimb_sim.node_parameters import ParameterSpec, declare_parameters, exit_if_help
from wheelclimb_sim.rig.messages import IMU_TOPIC, stamp_ns

from wheelclimb_diag.detection import (
    IMU_AXES,
    Detector,
    DetectorOutput,
    DetectorSettings,
    imu_lateral_accel_mps2,
)
from wheelclimb_diag.lateral_velocity import (
    DEFAULT_CUTOFF_HZ,
    DEFAULT_ORDER,
    DEFAULT_WARMUP_SAMPLES,
)
from wheelclimb_diag.node_status import (
    LEVEL_RANK,
    STALE,
    LevelWindow,
    silence,
    stale_stamp_ns,
    stamp_s,
)
from wheelclimb_diag.peak_counter import AlarmState, PeakCounterSettings
from wheelclimb_diag.sample_checks import ERROR, ISSUE_KINDS, OK, WARN, SampleVerdict

#: Alarm states of an event under way: detector parameters are not changed in them.
EVENT_STATES = frozenset(AlarmState) - {AlarmState.NORMAL, AlarmState.STALE}
DESCRIPTION = (
    "The live derailment alarm: lateral acceleration from /wheelclimb/imu, high-pass filtered and "
    "integrated, its peaks counted; publishes /wheelclimb/alarm, /wheelclimb/lateral_velocity and "
    "/diagnostics."
)
STATUS_NAME = "wheelclimb_diag: lateral velocity alarm"
_COUNTER_DEFAULTS = PeakCounterSettings()
_DETECTOR_DEFAULTS = DetectorSettings()


def _counter_spec(name: str) -> ParameterSpec:
    """A peak-counter threshold as a parameter (every field of PeakCounterSettings is one)."""
    if name.endswith("_fraction"):
        high = 100.0 if name == "derailing_fraction" else 1.0
    else:
        high = 60.0 if name.endswith("_s") else 10.0
    return ParameterSpec(
        name,
        getattr(_COUNTER_DEFAULTS, name),
        f"peak counter: {name} (wheelclimb_diag.peak_counter.PeakCounterSettings)",
        (0.0, high),
    )


COUNTER_FIELDS = tuple(f.name for f in dataclasses.fields(PeakCounterSettings))
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("imu_axis", "y", f"accelerometer axis that is lateral, one of {IMU_AXES}"),
    ParameterSpec(
        "imu_sign", 1, "+1 if imu_axis points left (REP-103 +y), -1 if right", (-1, 1, 2)
    ),
    ParameterSpec("frame_id", "", "expected Imu header.frame_id; empty: not checked"),
    ParameterSpec(
        "imu_best_effort",
        False,
        "subscribe to the Imu best-effort (sensor-data drivers)",
        read_only=True,
    ),
    ParameterSpec("cutoff_hz", DEFAULT_CUTOFF_HZ, "high-pass cut-off [Hz]", (0.001, 100.0)),
    ParameterSpec("order", DEFAULT_ORDER, "high-pass order", (2, 8, 1)),
    ParameterSpec(
        "warmup_samples",
        DEFAULT_WARMUP_SAMPLES,
        "samples averaged for bias and rate",
        (2, 100000, 1),
    ),
    ParameterSpec(
        "sample_rate_hz", 0.0, "filter design rate [Hz]; 0: from the stamps", (0.0, 100000.0)
    ),
    ParameterSpec(
        "estimate_bias", False, "learn the accelerometer bias from the first samples (at rest)"
    ),
    ParameterSpec("bias_mps2", 0.0, "known bias when estimate_bias is false [m/s^2]", (-1e3, 1e3)),
    ParameterSpec(
        "max_gap_s",
        _DETECTOR_DEFAULTS.max_gap_s,
        "longest interval bridged without restart [s]",
        (1e-4, 10.0),
    ),
    ParameterSpec(
        "saturation_limit_mps2", 0.0, "accelerometer range [m/s^2]; 0: no check", (0.0, 1e5)
    ),
    *(_counter_spec(name) for name in COUNTER_FIELDS),
    ParameterSpec("stale_timeout_s", 0.5, "no Imu message for this long: STALE [s]", (0.01, 60.0)),
    ParameterSpec(
        "publish_every_sample", False, "publish the alarm on every sample, not only on change"
    ),
    ParameterSpec("diagnostics_period_s", 1.0, "period of /diagnostics [s]", (0.05, 60.0)),
)


def detector_settings(values: dict) -> DetectorSettings:
    """DetectorSettings from parameter values; ValueError with the reason when inconsistent."""
    if values["imu_axis"] not in IMU_AXES:
        raise ValueError(f"imu_axis must be one of {IMU_AXES}, got {values['imu_axis']!r}")
    if values["imu_sign"] not in (1, -1):
        raise ValueError(f"imu_sign must be +1 or -1, got {values['imu_sign']}")
    settings = DetectorSettings(
        cutoff_hz=float(values["cutoff_hz"]),
        order=int(values["order"]),
        warmup_samples=int(values["warmup_samples"]),
        sample_rate_hz=float(values["sample_rate_hz"]) or None,
        bias_mps2=None if values["estimate_bias"] else float(values["bias_mps2"]),
        max_gap_s=float(values["max_gap_s"]),
        saturation_limit_mps2=float(values["saturation_limit_mps2"]) or None,
        counter=PeakCounterSettings(**{name: float(values[name]) for name in COUNTER_FIELDS}),
    )
    Detector(settings)  # every check the detector's parts make at construction
    return settings


class DiagnosticsSummary:
    """What /diagnostics reports: worst level since the last report, counts, last values.

    Every Imu message received, whatever its verdict, counts as input (``received_s``): STALE
    means silence (:func:`~wheelclimb_diag.node_status.silence`), never rejected samples.
    """

    def __init__(self) -> None:
        self.window = LevelWindow()  # the worst level since the last report, and its issue
        self.last_issue: str | None = None
        self.last_output: DetectorOutput | None = None
        self.last_received_s: float | None = None
        self.wrong_frame = 0
        self.reported_level = STALE  # before the first report: nothing received yet

    def observe(self, output: DetectorOutput, received_s: float) -> bool:
        """Note one sample's outcome, received at ``received_s`` (monotonic); whether to publish
        at once (:meth:`note`)."""
        self.last_output = output
        return self.note(output.verdict.level, output.verdict.issue, received_s)

    def note(self, level: str, issue: str | None, received_s: float) -> bool:
        """Note a message's level and issue; whether to publish at once: the level got worse
        than the last report's, or is WARN/ERROR after a STALE report (STALE ranks above ERROR,
        but it said that nothing arrived, and now something wrong does)."""
        self.last_received_s = received_s
        if issue:
            self.last_issue = issue
        self.window.note(level, issue)
        if self.reported_level == STALE:
            return self.window.level != OK
        return LEVEL_RANK[self.window.level] > LEVEL_RANK[self.reported_level]

    def report(self, detector: Detector, now_s: float, timeout_s: float) -> tuple[str, str, dict]:
        """(level, message, key values) for one status at ``now_s`` (monotonic); starts a new
        reporting window."""
        silent = silence(self.last_received_s, now_s, timeout_s, "Imu")
        level, worst_issue = self.window.take()
        level = STALE if silent else level
        out = self.last_output
        if silent:
            message = silent
        elif level != OK and worst_issue:
            message = worst_issue  # a later, milder issue does not hide the worst one's
        else:
            message = detector.reason
        values = {
            "state": detector.state.name,
            "reason": detector.reason,
            "lateral_velocity_mps": (
                "" if out is None or out.lateral_velocity_mps is None
                else f"{out.lateral_velocity_mps:.6g}"
            ),
            "sample_rate_hz": f"{detector.estimator.sample_rate_hz or 0.0:.6g}",
            "bias_mps2": f"{detector.estimator.bias_mps2 or 0.0:.6g}",
            "peak_count": str(detector.counter.peak_count),
            "restarts": str(detector.restarts),
            "accepted": str(detector.guard.counts["accepted"]),
            **{kind: str(detector.guard.counts[kind]) for kind in ISSUE_KINDS},
            "wrong_frame": str(self.wrong_frame),
            "last_issue": self.last_issue or "",
        }  # fmt: skip
        self.reported_level = level
        return level, message, values


def make_node(args=None):
    """The node with its parameters, topics, timers; rclpy must be initialised."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Vector3Stamped
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.clock import Clock, ClockType
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Header

    from wheelclimb_msgs.msg import DerailmentAlarm

    levels = {
        OK: DiagnosticStatus.OK,
        WARN: DiagnosticStatus.WARN,
        ERROR: DiagnosticStatus.ERROR,
        STALE: DiagnosticStatus.STALE,
    }
    node = Node("diagnostics_node")
    values = declare_parameters(node, PARAMETERS)
    state = {
        "values": values,
        "detector": Detector(detector_settings(values)),
        "summary": DiagnosticsSummary(),
        "stale_published": False,
        "last_diagnostics_monotonic": 0.0,
        "last_published": None,
        "last_stamp_ns": None,  # of the last Imu message received
    }

    def on_set(parameters) -> SetParametersResult:
        merged = dict(state["values"])
        merged.update({p.name: p.value for p in parameters})
        try:
            settings = detector_settings(merged)
        except (ValueError, TypeError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        detector: Detector = state["detector"]
        if settings != detector.settings:
            if detector.state in EVENT_STATES and not state["stale_published"]:
                return SetParametersResult(
                    successful=False,
                    reason=(
                        f"alarm is {detector.state.name}: detector parameters are not changed "
                        "during an event (its peaks would be lost); set them again once the "
                        "alarm is NORMAL or STALE"
                    ),
                )
            state["detector"] = Detector(settings)
        state["values"] = merged
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)

    alarm_qos = QoSProfile(
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    alarm_pub = node.create_publisher(DerailmentAlarm, "/wheelclimb/alarm", alarm_qos)
    velocity_pub = node.create_publisher(Vector3Stamped, "/wheelclimb/lateral_velocity", 10)
    diagnostics_pub = node.create_publisher(DiagnosticArray, "/diagnostics", 10)

    def stale_header(last_stamp_ns: int | None) -> Header:
        """A STALE alarm's header: in the samples' time (node_status.stale_stamp_ns)."""
        header = Header()
        header.stamp.sec, header.stamp.nanosec = divmod(stale_stamp_ns(last_stamp_ns), 10**9)
        return header

    alarm_message = DerailmentAlarm()  # reused: only the fields change from one to the next
    velocity_message = Vector3Stamped()

    def publish_alarm(header, alarm_state: AlarmState, reason: str) -> None:
        peaks = state["detector"].counter.peaks
        alarm_message.header = header
        alarm_message.state = int(alarm_state)
        alarm_message.peak_count = len(peaks)
        alarm_message.peak_lateral_velocity_mps = [p.lateral_velocity_mps for p in peaks]
        alarm_message.peak_times_s = [p.t_s for p in peaks]
        alarm_message.reason = reason
        alarm_pub.publish(alarm_message)
        state["last_published"] = (alarm_state, len(peaks))

    def publish_diagnostics() -> None:
        now = time.monotonic()
        level, text, key_values = state["summary"].report(
            state["detector"], now, state["values"]["stale_timeout_s"]
        )
        status = DiagnosticStatus(
            level=levels[level],
            name=STATUS_NAME,
            message=text,
            hardware_id="wheelset lateral accelerometer",
            values=[KeyValue(key=k, value=v) for k, v in key_values.items()],
        )
        array = DiagnosticArray()
        array.header.stamp = node.get_clock().now().to_msg()
        array.status = [status]
        diagnostics_pub.publish(array)
        state["last_diagnostics_monotonic"] = now

    def on_imu(message: Imu) -> None:
        detector: Detector = state["detector"]
        values = state["values"]
        summary: DiagnosticsSummary = state["summary"]
        received_s = time.monotonic()
        if state["last_stamp_ns"] is None or state["stale_published"]:
            node.get_logger().info(
                f"Imu samples on {IMU_TOPIC} from stamp {stamp_s(message.header.stamp):.6f} s"
            )
        state["stale_published"] = False
        state["last_stamp_ns"] = stamp_ns(message.header.stamp)
        t_s = stamp_s(message.header.stamp)
        expected_frame = values["frame_id"]
        if expected_frame and message.header.frame_id != expected_frame:
            summary.wrong_frame += 1
            issue = f"Imu frame {message.header.frame_id!r} is not {expected_frame!r}"
            output = detector.reject(t_s, SampleVerdict(False, ERROR, issue, False))
        else:
            accel = imu_lateral_accel_mps2(
                message.linear_acceleration, values["imu_axis"], float(values["imu_sign"])
            )
            output = detector.step(t_s, accel)
        if output.lateral_velocity_mps is not None:
            velocity_message.header = message.header
            velocity_message.vector.y = output.lateral_velocity_mps
            velocity_pub.publish(velocity_message)
        current = (output.state, detector.counter.peak_count)
        if values["publish_every_sample"] or current != state["last_published"]:
            publish_alarm(message.header, output.state, output.reason)
        if summary.observe(output, received_s):
            publish_diagnostics()

    def on_timer() -> None:
        now = time.monotonic()
        last = state["summary"].last_received_s
        values = state["values"]
        stale = last is not None and now - last > values["stale_timeout_s"]
        if stale and not state["stale_published"]:
            publish_alarm(
                stale_header(state["last_stamp_ns"]),
                AlarmState.STALE,
                f"no Imu sample for {values['stale_timeout_s']} s",
            )
            publish_diagnostics()
            state["stale_published"] = True
            node.get_logger().info(
                f"no Imu sample on {IMU_TOPIC} for {values['stale_timeout_s']} s: alarm STALE, "
                "waiting for the next"
            )
        if now - state["last_diagnostics_monotonic"] >= values["diagnostics_period_s"]:
            publish_diagnostics()

    imu_qos = (
        qos_profile_sensor_data
        if values["imu_best_effort"]
        else QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    )
    node.create_subscription(Imu, IMU_TOPIC, on_imu, imu_qos)
    # Staleness is wall time: on a simulated clock (use_sim_time) that stops with its source,
    # a ROS-time timer would stop too and never report the silence.
    node.create_timer(0.05, on_timer, clock=Clock(clock_type=ClockType.STEADY_TIME))
    # The current state at once for anyone listening (STALE: no input yet, stamped 0).
    publish_alarm(stale_header(None), AlarmState.STALE, "no input yet")
    # A node that watches a stream waits for it without end: it says so, and its alarm and
    # /diagnostics read STALE until samples come (no exit: the alarm must stay up).
    node.get_logger().info(
        f"waiting for sensor_msgs/Imu on {IMU_TOPIC}; the alarm is STALE until then"
    )
    return node


def main(args=None) -> int:
    from wheelclimb_sim.spin import spin_node

    exit_if_help(args, "diagnostics_node", DESCRIPTION, PARAMETERS)
    return spin_node(make_node, args)


if __name__ == "__main__":
    raise SystemExit(main())
