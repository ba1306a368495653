"""``criteria_node``: every L/V pulse scored live (ROS 2 wiring of :mod:`wheelclimb_diag.scoring`).

Subscribes wheelclimb_msgs/WheelRailForces on ``/wheelclimb/wheel_forces`` (stamped samples),
the yaw from sensor_msgs/Imu on ``/wheelclimb/imu`` (orientation) or from the rig's
wheelclimb_msgs/WheelsetState on ``/wheelclimb/state`` (which also gives the forward speed);
publishes a wheelclimb_msgs/PulseScore on ``/wheelclimb/pulse_scores`` as each pulse ends
and a running summary on ``/diagnostics`` once a second. A criterion that cannot be evaluated on
a pulse (a window not yet full, the other wheel not measured) is left out of its criterion arrays.

The input is one stream, as on a train, whose force channels carry no run id: the node needs no
run ids (the state's speed and yaw are read, its ``run_id`` is not) and leaves the score's
``run_id`` empty. A gap longer than ``max_gap_s`` scores a pulse still open as incomplete and
starts afresh (the rig's runs lie at least 0.1 s apart); so does silence: when no forces have
come for ``input_end_s`` (wall time) a pulse still open is scored as incomplete, the data having
ended inside it, as ``wheelclimb-diag score`` does at the end of a recording. Who wants a run's
pulses takes those whose end (the score's stamp) lies within the run's first and last sample
stamps (the rig's StartRun response gives them). An accepted parameter change also scores a
pulse still open, then starts afresh.

``/diagnostics`` reports the worst level since the previous report and the node's total counts,
also across parameter changes (:class:`~wheelclimb_diag.node_status.ScoringSummary`); STALE
only when no WheelRailForces message at all arrived for :data:`STALE_TIMEOUT_S`: rejected samples
report their ERROR or WARN.
"""

from __future__ import annotations

import math
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import Imu
from wheelclimb_sim.node_parameters import ParameterSpec, declare_parameters, exit_if_help
from wheelclimb_sim.rig.messages import FORCES_TOPIC
from wheelclimb_sim.spin import spin_node

from wheelclimb_diag import scoring, standards
from wheelclimb_diag.force_samples import forces_sample
from wheelclimb_diag.node_status import STALE, ScoringSummary, StreamWatch
from wheelclimb_diag.sample_checks import ERROR, OK, WARN
from wheelclimb_msgs.msg import PulseScore, WheelRailForces, WheelsetState

DESCRIPTION = (
    "Every L/V pulse scored live: forces from /wheelclimb/wheel_forces, yaw and speed from "
    "/wheelclimb/state or /wheelclimb/imu; publishes /wheelclimb/pulse_scores and /diagnostics."
)
#: The node's parameters; ranges are checked by rclpy.
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("signal", "lv", "lv, axle_lv or lateral_force"),
    ParameterSpec(
        "threshold", 0.0, "TAT threshold, signal unit; 0: 0.5 for lv, 0.3 for axle_lv", (0.0, 1e6)
    ),
    ParameterSpec("release", 0.0, "pulse end level; 0: half the threshold", (0.0, 1e6)),
    ParameterSpec("tnp_percent", 50.0, "N of TNP [%]", (1.0, 100.0)),
    ParameterSpec(
        "max_gap_s", 0.05, "longest gap that keeps the stream continuous [s]", (1e-4, 10.0)
    ),
    ParameterSpec(
        "flange_angle_deg", 75.0, "flange angle for Nadal, Weinstock, FRA [deg]", (1.0, 89.0)
    ),
    ParameterSpec("friction_coefficient", 0.5, "mu for Nadal and Weinstock", (0.0, 2.0)),
    ParameterSpec(
        "speed_mps", 0.0, "forward speed until /wheelclimb/state gives one [m/s]", (0.0, 200.0)
    ),
    ParameterSpec("climbing_wheel", "auto", "auto (from the message), right or left"),
    ParameterSpec("yaw_source", "state", "state (/wheelclimb/state) or imu (/wheelclimb/imu)"),
    ParameterSpec("params", "", "parameter set for the quasisteady scaling; empty: none"),
    ParameterSpec(
        "max_tail_s",
        0.5,
        "a fall not back to zero this long after the pulse's end: scored, TAZ truncated [s]",
        (1e-3, 60.0),
    ),
    ParameterSpec(
        "input_end_s",
        0.5,
        "no forces for this long (wall time): an open pulse is scored [s]",
        (0.01, 60.0),
    ),
    ParameterSpec(
        "best_effort_input",
        False,
        "subscribe best effort (sensor-data publishers)",
        read_only=True,
    ),
)
_LEVELS = {
    OK: DiagnosticStatus.OK,
    WARN: DiagnosticStatus.WARN,
    ERROR: DiagnosticStatus.ERROR,
    STALE: DiagnosticStatus.STALE,
}
DIAGNOSTICS_PERIOD_S = 1.0
#: How often silence is checked for (input_end_s) [s].
INPUT_END_CHECK_S = 0.05
#: No forces message at all for this long: STALE (one period: "nothing came since the last one").
STALE_TIMEOUT_S = DIAGNOSTICS_PERIOD_S


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Yaw about +z (REP-103) of an orientation quaternion [rad]."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def score_message(score: scoring.PulseScore) -> PulseScore:
    """A PulseScore message of a scored pulse (stamp: the sample that ended the pulse)."""
    idx = score.indices
    msg = PulseScore()
    # The ending sample's own stamp in integer ns (a float second at 1.7e9 s holds ~240 ns);
    # sec floors, nanosec in [0, 1e9): also a stamp before the epoch (a recording's own clock).
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(score.end_stamp_ns, 10**9)
    msg.signal = score.signal
    msg.t_start_s, msg.t_end_s = score.t_start_s, score.t_end_s
    msg.yaw_rad, msg.speed_mps = score.yaw_rad, score.speed_mps
    msg.peak, msg.taz_s, msg.threshold, msg.tat_s = idx.peak, idx.taz_s, idx.threshold, idx.tat_s
    msg.tnp_percent, msg.tnp_s = idx.tnp_percent, idx.tnp_s
    msg.area_lv_s, msg.momentum_ns = idx.area_lv_s, idx.momentum_ns
    msg.mean_lv_over_tat = idx.mean_lv_over_tat
    msg.mean_lateral_n_over_tat = idx.mean_lateral_n_over_tat
    msg.t_jnr_s = idx.t_jnr_s
    msg.exceedance_threshold = list(idx.exceedance_threshold)
    msg.exceedance_time_s = list(idx.exceedance_time_s)
    msg.quasisteady_limit = score.quasisteady_limit
    msg.peak_scaled = score.peak_scaled
    msg.mean_lv_over_tat_scaled = score.mean_lv_over_tat_scaled
    applied = {name: v for name, v in score.verdicts.items() if v.passed is not None}
    msg.criterion = list(applied)
    msg.criterion_value = [float(v.value) for v in applied.values()]
    msg.criterion_limit = [float(v.limit) for v in applied.values()]
    msg.criterion_pass = [bool(v.passed) for v in applied.values()]
    return msg


class CriteriaNode(Node):
    """Parameters, topics and QoS around one :class:`~wheelclimb_diag.scoring.PulseScorer`."""

    def __init__(self) -> None:
        super().__init__("criteria_node")
        values = declare_parameters(self, PARAMETERS)
        self._yaw_rad = 0.0
        self._speed_mps: float | None = None
        self._climbing = "right"
        # The parameter values, kept as accepted (the per-sample path reads them from here).
        self._values = values
        self._scorer = self._make_scorer(self._values)
        self._summary = ScoringSummary()
        self._watch = StreamWatch("WheelRailForces", FORCES_TOPIC, self._values["input_end_s"])
        self._published = 0
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE
        )
        inputs = qos_profile_sensor_data if values["best_effort_input"] else qos
        self._scores = self.create_publisher(PulseScore, "/wheelclimb/pulse_scores", qos)
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(WheelRailForces, FORCES_TOPIC, self._on_forces, inputs)
        self.create_subscription(WheelsetState, "/wheelclimb/state", self._on_state, inputs)
        self.create_subscription(Imu, "/wheelclimb/imu", self._on_imu, inputs)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self.create_timer(INPUT_END_CHECK_S, self._check_input_end)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        # Waiting for the stream without end (a watching node stays up): said, and STALE on
        # /diagnostics until forces come.
        self.get_logger().info(
            "waiting for wheelclimb_msgs/WheelRailForces on /wheelclimb/wheel_forces; "
            "/diagnostics is STALE until then"
        )

    def _make_scorer(self, values: dict) -> scoring.PulseScorer:
        """A scorer for the given parameter values; ValueError when they do not fit together."""
        if values["climbing_wheel"] not in ("auto", "right", "left"):
            raise ValueError("climbing_wheel must be auto, right or left")
        if values["yaw_source"] not in ("state", "imu"):
            raise ValueError("yaw_source must be state or imu")
        config = scoring.ScoringConfig(
            signal=values["signal"],
            threshold=values["threshold"] or None,
            release=values["release"] or None,
            tnp_percent=values["tnp_percent"],
            max_gap_s=values["max_gap_s"],
            max_tail_s=values["max_tail_s"],
            standards=standards.StandardsConfig(
                flange_angle_rad=math.radians(values["flange_angle_deg"]),
                friction_coefficient=values["friction_coefficient"],
            ),
        )
        if not values["params"]:
            return scoring.PulseScorer(config, None)
        # The angle of attack is yaw seen from the climbing wheel: one curve per side, the
        # side chosen per pulse from the wheel that is climbing then.
        by_wheel = {
            wheel: scoring.quasisteady_limit_at_yaw(values["params"], values["signal"], wheel)
            for wheel in ("right", "left")
        }
        return scoring.PulseScorer(config, lambda yaw_rad: by_wheel[self._climbing](yaw_rad))

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        values = {**self._values, **{p.name: p.value for p in parameters}}
        try:
            scorer = self._make_scorer(values)
        except (ValueError, OSError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._values = values
        # New settings: a pulse still open is scored, then afresh.
        self._publish_scores(self._scorer.finish())
        self._summary.retire(self._scorer)
        self._scorer = scorer
        return SetParametersResult(successful=True)

    def _on_state(self, msg: WheelsetState) -> None:
        self._speed_mps = msg.forward_speed_mps
        if self._values["yaw_source"] == "state":
            self._yaw_rad = msg.yaw_rad

    def _check_input_end(self) -> None:
        """No forces for ``input_end_s``: the data ended inside a pulse still open, score it."""
        now = time.monotonic()
        last = self._summary.last_received_s
        if last is not None and now - last > self._values["input_end_s"]:
            self._publish_scores(self._scorer.finish())
        self._watch.timeout_s = self._values["input_end_s"]
        line = self._watch.check(now)
        if line is not None:
            self.get_logger().info(line)

    def _publish_scores(self, scores: list[scoring.PulseScore]) -> None:
        for score in scores:
            self._scores.publish(score_message(score))
            self._published += 1

    def _on_imu(self, msg: Imu) -> None:
        if self._values["yaw_source"] == "imu":
            q = msg.orientation
            self._yaw_rad = yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def _on_forces(self, msg: WheelRailForces) -> None:
        now = time.monotonic()
        line = self._watch.received(now)
        if line is not None:
            self.get_logger().info(line)
        self._summary.received(now)
        choice = self._values["climbing_wheel"]
        if choice != "auto":
            self._climbing = choice
        elif msg.climbing_wheel == WheelRailForces.WHEEL_LEFT:
            self._climbing = "left"
        elif msg.climbing_wheel == WheelRailForces.WHEEL_RIGHT:
            self._climbing = "right"
        speed = self._speed_mps
        if speed is None:
            speed = self._values["speed_mps"]
        self._publish_scores(
            self._scorer.push(forces_sample(msg, self._climbing, speed, self._yaw_rad))
        )

    def _publish_diagnostics(self) -> None:
        level, message, values = self._summary.report(
            self._scorer, time.monotonic(), STALE_TIMEOUT_S
        )
        values.update(published=self._published)
        status = DiagnosticStatus(
            level=_LEVELS[level],
            name="criteria_node: pulse scoring",
            message=message,
            hardware_id="instrumented wheelset",
            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics.publish(array)


def main(args: list[str] | None = None) -> int:
    exit_if_help(args, "criteria_node", DESCRIPTION, PARAMETERS)
    return spin_node(CriteriaNode, args)
