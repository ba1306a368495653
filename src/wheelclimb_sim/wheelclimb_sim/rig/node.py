"""``rig_node``: the simulated instrumented rig over ROS 2 (wiring only; physics in rig_runs).

Services:
- ``/wheelclimb/start_run`` (wheelclimb_msgs/srv/StartRun): simulates the run, then publishes its
  samples at the rig's rate, paced by ``real_time_factor`` (1 = real time, 0 = as fast as
  possible); the response, with the outcome and the stamps of the run's first and last published
  samples, comes when the last sample is out (``success`` false, "stopped" in the message, when
  the run was cut short by StopRun or a shutdown: no outcome to judge). Consumers take the
  topics as one stream and attribute what they publish to runs by those stamps.
- ``/wheelclimb/stop_run`` (wheelclimb_msgs/srv/StopRun): ends the publication of a run.

Topics (docs/architecture.md, rig_messages): ``/wheelclimb/imu`` (sensor_msgs/Imu),
``/wheelclimb/wheel_forces`` (WheelRailForces), ``/wheelclimb/state`` (WheelsetState; a last
message carries the outcome), ``/clock`` (rosgraph_msgs/Clock, parameter ``publish_clock``) and
``/diagnostics``.

Parameters: :data:`PARAMETERS` (docs/parameters.md, "rig_node's parameters"; ``rig_node --help``;
an example file in config/rig_node.yaml).

Stamps are simulated time on one clock that runs on from run to run (each run starts
``run_gap_s`` after the previous one ended), so subscribers never see time go backwards; with
``publish_clock`` that clock is on ``/clock`` for ``use_sim_time`` subscribers.
"""

from __future__ import annotations

import itertools
import threading
import time
from collections.abc import Mapping

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from wheelclimb_msgs.msg import WheelRailForces, WheelsetState
from wheelclimb_msgs.srv import StartRun, StopRun
from wheelclimb_sim.contact import CONTACT_MODELS, DEFAULT_CONTACT_MODEL
from wheelclimb_sim.matching import matched_counts, wait_matched_and_held
from wheelclimb_sim.node_parameters import ParameterSpec, declare_parameters, exit_if_help
from wheelclimb_sim.parameters import load_parameters
from wheelclimb_sim.rig.messages import (
    FORCES_TOPIC,
    IMU_TOPIC,
    OUTCOME_CODES,
    START_RUN_SERVICE,
    STATE_TOPIC,
    STATUS_NAME,
    STOP_RUN_SERVICE,
    sample_messages,
    state_fields,
    status_message,
)
from wheelclimb_sim.rig.runs import RunRequest, run, run_seed
from wheelclimb_sim.spin import spin_node

INPUT_SHAPES = {
    StartRun.Request.INPUT_PULSE: "pulse",
    StartRun.Request.INPUT_STEP: "step",
    StartRun.Request.INPUT_RAMP: "ramp",
}
SAMPLE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=2000, reliability=ReliabilityPolicy.RELIABLE
)
STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=2000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


def fill(message, fields: Mapping):
    """Set a ROS message's fields from nested dicts (rig_messages' form); return the message."""
    for name, value in fields.items():
        if isinstance(value, Mapping):
            fill(getattr(message, name), value)
        else:
            setattr(message, name, value)
    return message


DESCRIPTION = (
    "The simulated instrumented rig: each StartRun on /wheelclimb/start_run (wheelclimb-rig run) "
    "simulates one run and publishes its samples on /wheelclimb/imu, /wheelclimb/wheel_forces, "
    "/wheelclimb/state and /clock; /wheelclimb/stop_run ends it."
)
#: The node's parameters (docs/parameters.md, "rig_node's parameters", is generated from them).
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "parameter_set",
        "scale_rig",
        "physical parameter set: built-in name (scale_rig, full_scale) or YAML path",
    ),
    ParameterSpec(
        "real_time_factor",
        1.0,
        "publication pace: 1 real time, 2 twice as fast, 0 as fast as possible [-]",
        (0.0, 100.0),
    ),
    ParameterSpec("publish_clock", True, "publish the samples' time on /clock"),
    ParameterSpec("measurement_noise", True, "add the parameter set's sensor noise and bias"),
    ParameterSpec(
        "noise_seed",
        0,
        "seed of the runs' noise, combined with each run id (rig.runs.run_seed)",
        (0, 2**31 - 1, 1),
    ),
    ParameterSpec("force_target", "wheelset", "where the lateral force acts: wheelset or truck"),
    ParameterSpec(
        "default_duration_s", 1.0, "simulated run length when a request asks none [s]", (0.01, 60.0)
    ),
    ParameterSpec(
        "run_gap_s",
        0.5,
        "stamp gap from one run's last sample to the next's first [s]",
        (0.1, 60.0),
    ),
    ParameterSpec(
        "track_misalignment_start_m",
        0.5,
        "distance from the run's start to the perturbed track section [m]",
        (0.0, 1e4),
    ),
    ParameterSpec("frame_id", "wheelset", "header.frame_id of the published samples"),
    ParameterSpec(
        "first_run_subscriber_wait_s",
        5.0,
        "first run: longest wait for the Imu and wheel-forces subscribers before publishing [s]",
        (0.0, 600.0),
    ),
    ParameterSpec(
        "contact_model",
        DEFAULT_CONTACT_MODEL,
        "wheel/rail contact model: " + " or ".join(CONTACT_MODELS),
    ),
)


class RigNode(Node):
    def __init__(self) -> None:
        super().__init__("rig_node")
        declare_parameters(self, PARAMETERS)
        params = load_parameters(self.get_parameter("parameter_set").value)
        self.add_on_set_parameters_callback(self._check_parameters)
        # Compile the model before offering the services: a client's first run is then as fast
        # as any other (the first compilation takes tens of seconds, later starts load a cache).
        warm_up_start = time.monotonic()
        run(RunRequest(duration_s=0.01), params, noise=False, numerics=self._numerics())
        self.get_logger().info(f"model ready in {time.monotonic() - warm_up_start:.1f} s")

        self.imu_pub = self.create_publisher(Imu, IMU_TOPIC, SAMPLE_QOS)
        self.forces_pub = self.create_publisher(WheelRailForces, FORCES_TOPIC, SAMPLE_QOS)
        self.state_pub = self.create_publisher(WheelsetState, STATE_TOPIC, STATE_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_service(
            StartRun,
            START_RUN_SERVICE,
            self._start_run,
            callback_group=MutuallyExclusiveCallbackGroup(),
        )
        self.create_service(
            StopRun, STOP_RUN_SERVICE, self._stop_run, callback_group=ReentrantCallbackGroup()
        )
        self._stop = threading.Event()
        self._current_run_id = ""
        self._run_numbers = itertools.count(1)
        self._clock_s = 0.0
        self._first_run = True
        self._last = {"run_id": "", "outcome": "none yet", "samples": 0, "wall_s": 0.0}
        self.create_timer(1.0, self._publish_diagnostics, callback_group=ReentrantCallbackGroup())
        self.get_logger().info(
            f"rig ready: parameter set {params.name!r}, {params.sample_rate_hz:g} Hz"
        )

    def _numerics(self) -> dict[str, object]:
        return {"contact_model": self._value("contact_model")}

    def _check_parameters(self, parameters) -> SetParametersResult:
        for parameter in parameters:
            if parameter.name == "parameter_set":
                try:
                    load_parameters(parameter.value)
                except (ValueError, OSError) as error:
                    return SetParametersResult(successful=False, reason=str(error))
            if parameter.name == "contact_model" and parameter.value not in CONTACT_MODELS:
                return SetParametersResult(
                    successful=False, reason=f"contact_model must be one of {CONTACT_MODELS}"
                )
            if parameter.name == "force_target" and parameter.value not in ("wheelset", "truck"):
                return SetParametersResult(
                    successful=False, reason="force_target must be wheelset or truck"
                )
        return SetParametersResult(successful=True)

    def _value(self, name: str):
        return self.get_parameter(name).value

    def _request(self, request: StartRun.Request) -> RunRequest:
        if request.input_shape not in INPUT_SHAPES:
            raise ValueError(f"input_shape {request.input_shape} is not one of {INPUT_SHAPES}")
        process = request.process or "B"
        if process not in ("B", "C"):
            raise ValueError(f"process must be B or C, got {process!r}")
        return RunRequest(
            forward_speed_mps=request.forward_speed_mps,
            yaw_angle_of_attack_rad=request.yaw_angle_of_attack_rad,
            process=process,
            input_shape=INPUT_SHAPES[request.input_shape],
            force_amplitude_n=request.force_amplitude_n,
            force_rise_s=request.force_rise_s,
            force_hold_s=request.force_hold_s,
            force_release_s=request.force_release_s,
            force_target=self._value("force_target"),
            track_misalignment_m=request.track_misalignment_m,
            track_misalignment_length_m=request.track_misalignment_length_m,
            track_misalignment_start_m=self._value("track_misalignment_start_m"),
            duration_s=request.duration_s or self._value("default_duration_s"),
        )

    def _start_run(self, request: StartRun.Request, response: StartRun.Response):
        number = next(self._run_numbers)
        run_id = request.run_id or f"run-{number:04d}"
        response.run_id = run_id
        # From here a stop request applies to this run, also while it is being simulated.
        self._stop.clear()
        self._current_run_id = run_id
        try:
            params = load_parameters(request.parameter_set or self._value("parameter_set"))
            rig_run = run(
                self._request(request),
                params,
                noise=self._value("measurement_noise"),
                seed=run_seed(self._value("noise_seed"), run_id),
                numerics=self._numerics(),
            )
        except (ValueError, RuntimeError, OSError) as error:
            response.success = False
            response.message = f"run {run_id} not started: {error}"
            self._current_run_id = ""
            self.get_logger().error(response.message)
            return response
        if self._first_run:
            self._first_run = False
            self._wait_for_sample_subscribers()
        wall_start = time.monotonic()
        published, first, last = self._publish_run(rig_run.rows, run_id, rig_run.outcome)
        self._current_run_id = ""
        complete = published == rig_run.sample_count
        outcome = rig_run.outcome if complete else "undecided"
        # A run cut short (StopRun, shutdown) is no run to judge: its outcome is unknown.
        response.success = complete
        response.outcome = OUTCOME_CODES[outcome]
        response.samples_published = published
        # Peaks of what subscribers saw: the published samples only.
        if published:
            fill(response.first_sample_stamp, first)
            fill(response.last_sample_stamp, last)
            climb = rig_run.rows["flange_climb_height_m"][:published]
            response.max_flange_climb_m = float(max(climb.max(), 0.0))
            response.peak_wheel_lv = float(rig_run.rows["lv"][:published].max())
        response.message = (
            f"run {run_id}: {outcome}, {published} of {rig_run.sample_count} samples published"
            if complete
            else f"run {run_id} stopped: {published} of {rig_run.sample_count} samples published"
        )
        self._last = {
            "run_id": run_id,
            "outcome": outcome,
            "samples": published,
            "wall_s": time.monotonic() - wall_start,
        }
        self.get_logger().info(response.message)
        return response

    def _wait_for_sample_subscribers(self) -> None:
        """Before the first run: wait (at most ``first_run_subscriber_wait_s``, or until a
        StopRun) until DDS has matched every subscriber the graph knows of on the Imu (at least
        one: the diagnostics') and the wheel-forces topics, and that held
        (wheelclimb_sim.matching); samples published before that are lost to the subscribers
        not matched yet."""
        publishers = ((self.imu_pub, 1), (self.forces_pub, 0))

        def poll() -> tuple[int, ...] | None:
            return matched_counts(
                (self.count_subscribers(p.topic_name), p.get_subscription_count(), minimum)
                for p, minimum in publishers
            )

        def step() -> bool:
            time.sleep(0.01)
            return not self._stop.is_set() and rclpy.ok()

        bound_s = self._value("first_run_subscriber_wait_s")
        begun = time.monotonic()
        settled = wait_matched_and_held(poll, step, bound_s)
        found = ", ".join(f"{p.topic_name} {p.get_subscription_count()}" for p, _ in publishers)
        self.get_logger().info(
            f"first run: subscribers {found} after {time.monotonic() - begun:.2f} s "
            f"({'matched and held' if settled else 'not settled'}; bound {bound_s:g} s)"
        )

    def _publish_run(self, rows: Mapping, run_id: str, outcome: str) -> tuple[int, dict, dict]:
        """Publish the rows paced by real_time_factor; return how many went out and the stamps
        (``builtin_interfaces/Time`` fields) of the first and the last of them."""
        factor = self._value("real_time_factor")
        publish_clock = self._value("publish_clock")
        frame_id = self._value("frame_id")
        offset = self._clock_s
        wall_start = time.monotonic()
        count = rows["t_s"].size
        published = 0
        state = None
        first_stamp = last_stamp = {"sec": 0, "nanosec": 0}
        for i in range(count):
            if self._stop.is_set() or not rclpy.ok():
                break
            row = {name: column[i] for name, column in rows.items()}
            if factor > 0.0:
                delay = wall_start + float(row["t_s"]) / factor - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
            fields = sample_messages(row, run_id, time_offset_s=offset, frame_id=frame_id)
            if publish_clock:
                self.clock_pub.publish(
                    fill(Clock(), {"clock": fields[IMU_TOPIC]["header"]["stamp"]})
                )
            # The state (truth, with the run id) first; consumers do not need it to tell runs
            # apart: the response's first/last sample stamps do that.
            state = fields[STATE_TOPIC]
            self.state_pub.publish(fill(WheelsetState(), state))
            self.imu_pub.publish(fill(Imu(), fields[IMU_TOPIC]))
            self.forces_pub.publish(fill(WheelRailForces(), fields[FORCES_TOPIC]))
            last_stamp = fields[IMU_TOPIC]["header"]["stamp"]
            first_stamp = first_stamp if published else last_stamp
            published += 1
        if state is not None and published == count:
            last = {name: column[count - 1] for name, column in rows.items()}
            final = state_fields(last, state["header"], run_id, outcome)
            self.state_pub.publish(fill(WheelsetState(), final))
        if count:
            self._clock_s = offset + float(rows["t_s"][count - 1]) + self._value("run_gap_s")
        return published, first_stamp, last_stamp

    def destroy_node(self) -> None:
        self._stop.set()  # a run being published ends at its next sample
        super().destroy_node()

    def _stop_run(self, request: StopRun.Request, response: StopRun.Response):
        response.run_id = self._current_run_id
        response.success = bool(self._current_run_id)
        response.message = (
            f"stopping {self._current_run_id}" if response.success else "no run in progress"
        )
        self._stop.set()
        return response

    def _publish_diagnostics(self) -> None:
        status = DiagnosticStatus(
            level=DiagnosticStatus.OK,
            name=STATUS_NAME,
            hardware_id="simulated rig",
            message=status_message(self._current_run_id),
            values=[KeyValue(key=k, value=str(v)) for k, v in self._last.items()]
            + [KeyValue(key="parameter_set", value=self._value("parameter_set"))],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diagnostics_pub.publish(array)


def main(args=None) -> int:
    exit_if_help(args, "rig_node", DESCRIPTION, PARAMETERS)
    # Three threads: the run being published, the stop service, and the diagnostics timer.
    return spin_node(RigNode, args, threads=3)


if __name__ == "__main__":
    raise SystemExit(main())
