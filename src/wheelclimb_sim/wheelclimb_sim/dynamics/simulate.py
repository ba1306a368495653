"""Run the dynamic wheelclimb model (WHSET) for one scenario or an ensemble (docs/dynamics.md).

``simulate(scenario, params) -> RunResult``: the continuous-time truth sampled on a uniform grid
(default 2 kHz) from the integrator's dense output - state, accelerations, normal, creep, lateral
and vertical wheel forces, wheel and axle L/V, contact angles, flange climb, contact flags - plus
the physics outcome (:mod:`wheelclimb_sim.dynamics.outcomes`) and the located event times. A run
stops at complete derailment (the flange tip or WHSET's stop displacement), as WHSET stops at 20 mm.

``simulate_ensemble(scenarios, params) -> list[RunResult]`` advances many scenarios at once: one
compiled loop over scenarios (numba ``prange``, each scenario with its own adaptive step), sharing
the geometry and creep tables.
"""

from __future__ import annotations

import functools
import hashlib
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numba
import numpy as np

from wheelclimb_sim.contact import (
    CONTACT_MODELS,
    DEFAULT_CONTACT_MODEL,
    branches,
    creep_forces,
    creep_tables,
    creepages,
    fastsim,
    hertz,
)
from wheelclimb_sim.contact import geometry as contact_geometry
from wheelclimb_sim.contact.creep_tables import default_creep_table
from wheelclimb_sim.contact.geometry import (
    FIELD_INDEX,
    ContactGeometry,
    builtin_geometry,
    default_step_m,
)
from wheelclimb_sim.contact.hertz import hertz_table_arrays
from wheelclimb_sim.contact.profiles import builtin_pair
from wheelclimb_sim.dynamics import (
    elastic_contact,
    elastic_equations,
    elastic_model,
    excitation,
    integrator,
    kinematics,
    normal_forces,
    outcomes,
)
from wheelclimb_sim.dynamics import equations_of_motion as eom
from wheelclimb_sim.dynamics.excitation import (
    ForceProgram,
    TrackAlignment,
    stack_programs,
    straight_track,
)
from wheelclimb_sim.dynamics.integrator import (
    STATUS_FINISHED,
    STATUS_MESSAGES,
    STATUS_TERMINAL_EVENT,
    check_settings,
    dopri5,
    unpack,
)
from wheelclimb_sim.dynamics.outcomes import N_EVENTS, TERMINAL_EVENTS, Outcome, classify
from wheelclimb_sim.parameters import ParameterSet

Process = Literal["B", "C"]
AxleSpeed = Literal["free", "fixed"]
ContactModel = Literal["elastic", "rigid"]
Side = Literal["left", "right"]

# Contact angle below its maximum by less than this still counts as "at the maximum" (a straight
# flange face has a plateau of maximum angle; the climb is past it where the angle starts to fall).
MAX_ANGLE_PLATEAU_RAD = 2e-3
DEFAULT_SAMPLE_RATE_HZ = 2000.0
DEFAULT_RTOL = 1e-6
MAX_STEP_S = 2e-3
H_INIT_S = 1e-5
MAX_CROSSINGS = 1024  # ~90 in a 60 s oscillating run; an overflow fails the run
MAX_STEPS = 50_000_000


@dataclass(frozen=True)
class Scenario:
    """One run. Forces and yaw in REP-103 except ``angle_of_attack_rad`` (report convention).

    - ``process``: "B" yaw locked at the angle of attack; "C" yaw free on the primary yaw spring,
      starting at the angle of attack.
    - ``angle_of_attack_rad``: the report's psi, positive when the climbing wheel is steered into
      its rail; REP-103 yaw = -psi when the right wheel climbs, +psi when the left one does.
    - ``force``: applied lateral force program (excitation.py: step/pulse/ramp/time series, with
      its actuator lag and its target, "truck" or "wheelset"). Negative pushes to the right.
    - ``track``: lateral alignment met at the forward speed (default straight).
    - ``initial_lateral_m``: wheelset (and truck) y at t = 0; None: the parameter set's offset.
    - ``geometry_step_m``: grid step of the contact geometry table; None: the pair's default
      (``contact_geometry.default_step_m``, WHSET's ~0.5 mm at full scale). A numerical setting
      like ``rtol``: runs near the flange's contact-point jump depend on it (docs/validation.md).
    - ``contact_model``: "elastic" (free vertical and roll motion, tread and flange branches
      with Hertz normal forces from overlap, compliant rails) or "rigid" (WHSET's two-point
      constraint contact); default ``contact.DEFAULT_CONTACT_MODEL``, docs/dynamics.md.
    - ``contact_step_scale``: a factor on the contact tables' default steps (the elastic model's
      branch tables; the rigid table's step when ``geometry_step_m`` is None).
    """

    force: ForceProgram
    duration_s: float
    process: Process = "B"
    axle_speed: AxleSpeed = "free"
    angle_of_attack_rad: float = 0.0
    climbing_side: Side = "right"
    forward_speed_mps: float | None = None
    track: TrackAlignment = field(default_factory=straight_track)
    track_start_distance_m: float = 0.0
    initial_lateral_m: float | None = None
    gyroscopic: bool = True
    rtol: float = DEFAULT_RTOL
    sample_rate_hz: float = DEFAULT_SAMPLE_RATE_HZ
    geometry_step_m: float | None = None
    contact_model: ContactModel = DEFAULT_CONTACT_MODEL
    contact_step_scale: float = 1.0

    def __post_init__(self) -> None:
        if self.process not in ("B", "C"):
            raise ValueError(f"process must be 'B' or 'C', got {self.process!r}")
        if self.axle_speed not in ("free", "fixed"):
            raise ValueError(f"axle_speed must be 'free' or 'fixed', got {self.axle_speed!r}")
        if self.climbing_side not in ("left", "right"):
            raise ValueError(f"climbing_side must be 'left' or 'right', got {self.climbing_side!r}")
        if self.force.batch_shape != ():
            raise ValueError("a Scenario takes one force program (use simulate_ensemble)")
        checks = {
            "duration_s": self.duration_s,
            "angle_of_attack_rad": self.angle_of_attack_rad,
            "sample_rate_hz": self.sample_rate_hz,
        }
        for name, value in checks.items():
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
        if not 0.0 < self.duration_s <= 60.0:
            raise ValueError(f"duration_s must be in (0, 60] s, got {self.duration_s}")
        if abs(self.angle_of_attack_rad) > math.radians(10.0):
            raise ValueError("angle_of_attack_rad outside the small-angle model (|psi| <= 10 deg)")
        if not 10.0 <= self.sample_rate_hz <= 1e5:
            raise ValueError(f"sample_rate_hz must be in [10, 1e5], got {self.sample_rate_hz}")
        step = self.geometry_step_m
        if step is not None and not (math.isfinite(step) and 1e-6 <= step <= 5e-3):
            raise ValueError(f"geometry_step_m must be None or in [1e-6, 5e-3] m, got {step}")
        if self.contact_model not in CONTACT_MODELS:
            model = self.contact_model
            raise ValueError(f"contact_model must be 'elastic' or 'rigid', got {model!r}")
        scale = self.contact_step_scale
        if not (math.isfinite(scale) and 0.05 <= scale <= 20.0):
            raise ValueError(f"contact_step_scale must be in [0.05, 20], got {scale}")

    @property
    def yaw_rad(self) -> float:
        """Initial (Process B: locked) REP-103 yaw from the report's angle of attack."""
        sign = -1.0 if self.climbing_side == "right" else 1.0
        return sign * self.angle_of_attack_rad


@dataclass(frozen=True)
class RunResult:
    """Truth of one run on the uniform sample grid (SI, REP-103; per-wheel (..., 2) left/right).

    ``outputs[name]`` holds every channel of ``equations_of_motion.OUTPUT_NAMES``; the
    properties below are the ones the report plots. Lateral forces L are the rail's force on the
    wheel, positive toward the track centre; vertical forces V positive up.
    """

    scenario: Scenario
    time_s: np.ndarray
    state: np.ndarray  # (n, 7) in equations_of_motion.STATE_NAMES order
    outputs: dict[str, np.ndarray]
    outcome: Outcome
    final_time_s: float
    nominal_axle_speed_radps: float
    centred_rolling_radius_m: float
    flange_angle_threshold_rad: float
    accepted_steps: int
    rejected_steps: int
    rhs_evaluations: int
    wall_s: float
    # A contact ellipse beyond the creep table's a/b range (fastsim.AXIS_RATIO_MIN..MAX) at some
    # sample: its creep coefficients were taken at the table's edge (flange contact near the tip).
    creep_axis_ratio_clipped: bool

    def _pair(self, base: str) -> np.ndarray:
        return np.stack([self.outputs[f"{base}_left_n"], self.outputs[f"{base}_right_n"]], -1)

    @property
    def lateral_displacement_m(self) -> np.ndarray:
        return self.state[:, eom.S_Y]

    @property
    def truck_lateral_displacement_m(self) -> np.ndarray:
        return self.state[:, eom.S_YT]

    @property
    def yaw_rad(self) -> np.ndarray:
        return self.state[:, eom.S_PSI]

    @property
    def axle_speed_ratio(self) -> np.ndarray:
        """Omega / (V / r0) (report Fig 3.6)."""
        return self.state[:, eom.S_OMEGA] / self.nominal_axle_speed_radps

    @property
    def lateral_acceleration_mps2(self) -> np.ndarray:
        return self.outputs["lateral_acceleration_mps2"]

    @property
    def normal_force_n(self) -> np.ndarray:
        return self._pair("normal_force")

    @property
    def lateral_force_n(self) -> np.ndarray:
        return self._pair("lateral_force")

    @property
    def vertical_force_n(self) -> np.ndarray:
        return self._pair("vertical_force")

    @property
    def contact_angle_rad(self) -> np.ndarray:
        o = self.outputs
        return np.stack([o["contact_angle_left_rad"], o["contact_angle_right_rad"]], -1)

    @property
    def flange_climb_m(self) -> np.ndarray:
        """Rolling radius minus the centred rolling radius r0 (docs/architecture.md)."""
        o = self.outputs
        radii = np.stack([o["rolling_radius_left_m"], o["rolling_radius_right_m"]], -1)
        return radii - self.centred_rolling_radius_m

    @property
    def flange_contact(self) -> np.ndarray:
        return self.contact_angle_rad > self.flange_angle_threshold_rad

    @property
    def contact_loss(self) -> np.ndarray:
        return self.normal_force_n <= 0.0

    @property
    def wheel_lv(self) -> np.ndarray:
        """L/V of each wheel (eq 3.30); 0 while the wheel is unloaded (as WHSET's STORE)."""
        vertical = self.vertical_force_n
        safe = np.where(vertical > 0.0, vertical, 1.0)
        return np.where(vertical > 0.0, self.lateral_force_n / safe, 0.0)

    @property
    def climbing_index(self) -> int:
        side = self.outcome.climbing_side or self.scenario.climbing_side
        return 0 if side == "left" else 1

    @property
    def axle_lv(self) -> np.ndarray:
        """Net lateral rail force on the axle toward the climbing rail's wheel, over total V;
        0 while both wheels are unloaded (the convention of :attr:`wheel_lv`)."""
        lateral = self.lateral_force_n
        climbing = self.climbing_index
        net = lateral[:, climbing] - lateral[:, 1 - climbing]
        total = self.vertical_force_n.sum(axis=-1)
        return np.where(total > 0.0, net / np.where(total > 0.0, total, 1.0), 0.0)


@dataclass(frozen=True)
class _Model:
    """Everything a run needs besides the scenario: tables and geometry facts."""

    geometry: ContactGeometry
    static_args: tuple  # rigid: (columns, g_start, g_step, g_values, g_slopes, hertz, creep)
    thresholds: tuple[float, float, float, float, float, float]
    centred_z_m: float
    elastic: elastic_model.ElasticModel | None = None  # its static_args replace the rigid ones


def _max_angle_end_m(geometry: ContactGeometry, side: int) -> float:
    """Lateral displacement where the climbing contact has passed its maximum contact angle.

    Taken on the interpolated table the model integrates (a tread-to-flange jump is spread over
    one grid cell there): going outward from flange contact, the contact angle rises to its
    maximum, may hold it on a straight flange face, then falls toward the flange tip; the climb
    is past the maximum-angle point where the angle has fallen MAX_ANGLE_PLATEAU_RAD below the
    maximum.
    """
    start = geometry.flange_contact_y_m[side]
    end = geometry.y_grid_m[-1] if side == 0 else geometry.y_grid_m[0]
    ys = np.linspace(start, end, 20_000)
    angles = geometry.evaluate(ys).contact_angle_rad[:, side]
    peak = int(np.argmax(angles))
    below = np.flatnonzero(angles[peak:] < angles[peak] - MAX_ANGLE_PLATEAU_RAD)
    if below.size == 0:
        raise ValueError("contact angle never falls past its maximum inside the geometry table")
    return float(ys[peak + below[0]])


def geometry_step_m(scenario: Scenario, params: ParameterSet) -> float:
    """The contact geometry table step a scenario runs with (its own, or the pair's default)."""
    if scenario.geometry_step_m is not None:
        return scenario.geometry_step_m
    return default_step_m(builtin_pair(params.profile_pair)) * scenario.contact_step_scale


@functools.lru_cache(maxsize=8)
def _model(
    params: ParameterSet, step_m: float | None = None, elastic_scale: float | None = None
) -> _Model:
    # By default the pair's default table (contact_geometry.default_step_m: WHSET's ~0.5 mm at
    # full scale, the same relative resolution on the 1/5 rig), the one the rig's samples are
    # taken with.
    geometry = builtin_geometry(params.profile_pair, step_m)
    columns = np.array([FIELD_INDEX[name] for name in eom.GEOMETRY_FIELDS], dtype=np.int64)
    start, step, values, slopes = geometry.kernel_data()
    static = (
        columns, start, step, values, slopes,
        *hertz_table_arrays(), *default_creep_table().kernel_arrays(),
    )  # fmt: skip
    stop = params.stop_lateral_displacement_m
    flange = geometry.flange_contact_y_m
    angle_end = (_max_angle_end_m(geometry, 0), _max_angle_end_m(geometry, 1))
    tip = geometry.flange_tip_y_m
    derail = (min(abs(tip[0]), stop), -min(abs(tip[1]), stop))
    if not (0 < flange[0] < angle_end[0] and angle_end[1] < flange[1] < 0):
        raise ValueError(f"geometry of {params.profile_pair!r}: flange facts out of order")
    thresholds = (flange[0], flange[1], angle_end[0], angle_end[1], derail[0], derail[1])
    centred_z = float(geometry.evaluate(0.0).z_m)
    if elastic_scale is None:
        return _Model(geometry, static, thresholds, centred_z)
    elastic = elastic_model.build(params, elastic_scale)
    return _Model(geometry, elastic.static_args, thresholds, centred_z, elastic)


def model_parameters(scenario: Scenario, params: ParameterSet, model: _Model) -> np.ndarray:
    """The parameter vector of equations_of_motion (P_* indices) for one scenario."""
    speed = (
        params.forward_speed_mps
        if scenario.forward_speed_mps is None
        else (scenario.forward_speed_mps)
    )
    if not (math.isfinite(speed) and 0.0 < speed <= params.max_forward_speed_mps):
        raise ValueError(
            f"forward speed {speed} m/s outside (0, {params.max_forward_speed_mps}] m/s"
        )
    breakpoints, _, _, base, tau = scenario.force.kernel_args()
    p = np.zeros(eom.N_PARAMS)
    p[eom.P_MASS] = params.wheelset_mass_kg
    p[eom.P_TRUCK_MASS] = params.truck_mass_kg
    p[eom.P_IXX] = params.wheelset_roll_inertia_kgm2
    p[eom.P_IYY] = params.wheelset_spin_inertia_kgm2
    p[eom.P_IZZ] = params.wheelset_yaw_inertia_kgm2
    p[eom.P_MU] = params.friction_coefficient
    p[eom.P_E] = params.youngs_modulus_pa
    p[eom.P_NU] = params.poisson_ratio
    p[eom.P_G] = params.shear_modulus_pa
    p[eom.P_FZ0] = params.axle_load_n
    p[eom.P_V] = speed
    p[eom.P_KY] = params.primary_lateral_stiffness_npm
    p[eom.P_BY] = params.primary_lateral_damping_nspm
    p[eom.P_KZ] = params.primary_vertical_stiffness_npm
    p[eom.P_BZ] = params.primary_vertical_damping_nspm
    p[eom.P_KPHI] = params.primary_roll_stiffness_nmprad
    p[eom.P_BPHI] = params.primary_roll_damping_nmsprad
    p[eom.P_KPSI] = params.primary_yaw_stiffness_nmprad
    p[eom.P_BPSI] = params.primary_yaw_damping_nmsprad
    p[eom.P_BOMEGA] = params.axle_drag_damping_nmsprad
    p[eom.P_PSIT] = params.truck_yaw_rad
    p[eom.P_MZ0] = params.steering_moment_nm
    p[eom.P_MXX0] = params.roll_moment_nm
    p[eom.P_Z0] = model.centred_z_m
    p[eom.P_YAW_FREE] = 1.0 if scenario.process == "C" else 0.0
    p[eom.P_AXLE_FREE] = 1.0 if scenario.axle_speed == "free" else 0.0
    p[eom.P_GYRO] = 1.0 if scenario.gyroscopic else 0.0
    p[eom.P_WHEELSET_SHARE] = 1.0 if scenario.force.target == "wheelset" else 0.0
    p[eom.P_FORCE_BASE] = base
    p[eom.P_TAU] = tau
    grid_start, grid_step, _ = scenario.track.kernel_args()
    p[eom.P_TRACK_START] = scenario.track_start_distance_m
    p[eom.P_TRACK_GRID_START] = grid_start
    p[eom.P_TRACK_GRID_STEP] = grid_step
    p[eom.P_FLANGE_L : eom.P_DERAIL_R + 1] = model.thresholds
    # A piecewise-linear command is largest at a breakpoint or at the end of the run.
    times = np.append(breakpoints[breakpoints < scenario.duration_s], scenario.duration_s)
    largest = float(np.max(np.abs(scenario.force.command(times))))
    if largest > params.actuator_max_force_n:
        raise ValueError(
            f"applied force command reaches {largest:.6g} N, beyond the actuator limit "
            f"actuator_max_force_n = {params.actuator_max_force_n} N of {params.name!r}"
        )
    return p


def _initial_state(scenario: Scenario, params: ParameterSet, model: _Model) -> np.ndarray:
    y0 = (
        params.initial_lateral_offset_m
        if scenario.initial_lateral_m is None
        else (scenario.initial_lateral_m)
    )
    if not (math.isfinite(y0) and model.thresholds[1] < y0 < model.thresholds[0]):
        raise ValueError(f"initial lateral displacement {y0} m is not on the treads")
    x0 = np.zeros(eom.N_STATE)
    x0[eom.S_Y] = y0
    x0[eom.S_YT] = y0
    x0[eom.S_PSI] = scenario.yaw_rad
    speed = (
        params.forward_speed_mps
        if scenario.forward_speed_mps is None
        else (scenario.forward_speed_mps)
    )
    x0[eom.S_OMEGA] = speed / model.geometry.centred_rolling_radius_m
    return x0


def absolute_tolerances(rtol: float, model: _Model, speed: float) -> np.ndarray:
    """Per-component absolute tolerances: rtol times the state's scale.

    Scales: lateral displacements the flange clearance, lateral velocities clearance x 10/s,
    axle speed V/r0, yaw 1 mrad, yaw rate 10 mrad/s.
    """
    clearance = abs(model.thresholds[0])
    scale = np.array(
        [
            clearance,
            10.0 * clearance,
            speed / model.geometry.centred_rolling_radius_m,
            1e-3,
            1e-2,
            clearance,
            10.0 * clearance,
        ]
    )
    return rtol * scale


def _run_args(scenario: Scenario, params: ParameterSet, model: _Model) -> tuple:
    p = model_parameters(scenario, params, model)
    breakpoints, slopes, jumps, _, _ = scenario.force.kernel_args()
    _, _, coefficients = scenario.track.kernel_args()
    # Rows 0-2: geometry at y, y + dy, y - dy; row 3: evaluation memory (warm start, events).
    work = np.zeros((4, max(len(FIELD_INDEX), eom.M_TRACK + 1)))
    work[3, eom.M_TIME] = np.nan  # nothing evaluated yet
    if model.elastic is not None:
        p = elastic_model.parameters(p, scenario, params, model.elastic)
        work = elastic_model.work_array()
    return (p, work, breakpoints, slopes, jumps, coefficients, *model.static_args)


def _result(
    scenario: Scenario,
    model: _Model,
    args: tuple,
    raw: tuple,
    wall_s: float,
) -> RunResult:
    sample_dt = 1.0 / scenario.sample_rate_hz
    run = unpack(raw, 0.0, sample_dt)
    if run.status not in (STATUS_FINISHED, STATUS_TERMINAL_EVENT):
        raise ValueError(
            f"integration failed at t={run.final_time_s:.6g} s: {STATUS_MESSAGES[run.status]}"
        )
    elastic = scenario.contact_model == "elastic"
    equations = elastic_equations if elastic else eom
    outputs, _ = equations.sampled_outputs(run.time_s, run.state, args)
    initial_g = np.empty(N_EVENTS)
    equations.event_values(0.0, run.state[0], args, initial_g)
    outcome = classify(initial_g, run.crossing_time_s, run.crossing_event, run.crossing_direction)
    p = args[0]
    if elastic:
        clipped = bool(np.any(outputs[:, elastic_equations.O_CLIPPED] > 0.0))
    else:
        relative_y = run.state[:, eom.S_Y] - outputs[:, eom.O_TRACK]
        grid = model.geometry.y_grid_m
        ratio = model.geometry.evaluate(np.clip(relative_y, grid[0], grid[-1])).axis_ratio
        clipped = bool(np.any((ratio > fastsim.AXIS_RATIO_MAX) | (ratio < fastsim.AXIS_RATIO_MIN)))
    return RunResult(
        scenario=scenario,
        time_s=run.time_s,
        state=run.state,
        outputs={name: outputs[:, k].copy() for k, name in enumerate(equations.OUTPUT_NAMES)},
        outcome=outcome,
        final_time_s=run.final_time_s,
        nominal_axle_speed_radps=p[eom.P_V] / model.geometry.centred_rolling_radius_m,
        centred_rolling_radius_m=model.geometry.centred_rolling_radius_m,
        flange_angle_threshold_rad=model.geometry.flange_angle_threshold_rad,
        accepted_steps=run.accepted_steps,
        rejected_steps=run.rejected_steps,
        rhs_evaluations=run.rhs_evaluations,
        wall_s=wall_s,
        creep_axis_ratio_clipped=clipped,
    )


def _settings(scenario: Scenario, params: ParameterSet, model: _Model, args: tuple):
    x0 = _initial_state(scenario, params, model)
    atol = absolute_tolerances(scenario.rtol, model, args[0][eom.P_V])
    if scenario.contact_model == "elastic":
        rigid = model.geometry.evaluate(x0[eom.S_Y])
        x0 = elastic_model.initial_state(
            x0, args, float(rigid.z_m) - model.centred_z_m, float(rigid.roll_rad)
        )
        atol = elastic_model.absolute_tolerances(atol, scenario.rtol, params)
    sample_dt = 1.0 / scenario.sample_rate_hz
    check_settings(scenario.rtol, atol, 0.0, scenario.duration_s, sample_dt)
    n_samples = int(np.floor(scenario.duration_s / sample_dt + 1e-9)) + 1
    return x0, atol, sample_dt, n_samples


@numba.njit(cache=True)
def _run_model(args, x0, t_end, rtol, atol, sample_dt):
    """The stepper specialised on the WHSET right-hand side (cached with it inlined)."""
    return dopri5(
        eom.state_derivative, eom.event_values, args, 0.0, x0, t_end, rtol, atol, H_INIT_S,
        MAX_STEP_S, sample_dt, N_EVENTS, TERMINAL_EVENTS, MAX_CROSSINGS, MAX_STEPS,
    )  # fmt: skip


@numba.njit(cache=True)
def _run_elastic(args, x0, t_end, rtol, atol, sample_dt):
    """The stepper specialised on the elastic-contact right-hand side."""
    return dopri5(
        elastic_equations.state_derivative, elastic_equations.event_values, args, 0.0, x0,
        t_end, rtol, atol, H_INIT_S, MAX_STEP_S, sample_dt, N_EVENTS, TERMINAL_EVENTS,
        MAX_CROSSINGS, MAX_STEPS,
    )  # fmt: skip


def _prepared(scenario: Scenario, params: ParameterSet) -> tuple[_Model, tuple]:
    """The model of a scenario (its contact model and table steps) and its run arguments."""
    step = scenario.geometry_step_m
    if step is None and scenario.contact_model == "rigid" and scenario.contact_step_scale != 1.0:
        step = geometry_step_m(scenario, params)
    model = _model(params, step, _elastic_scale(scenario))
    return model, _run_args(scenario, params, model)


def _elastic_scale(scenario: Scenario) -> float | None:
    return scenario.contact_step_scale if scenario.contact_model == "elastic" else None


def run_inputs(scenario: Scenario, params: ParameterSet) -> tuple[tuple, np.ndarray]:
    """The right-hand side's arguments and the initial state (at rest, in static equilibrium for
    the elastic model) of a scenario, as :func:`simulate` builds them."""
    model, args = _prepared(scenario, params)
    return args, _settings(scenario, params, model, args)[0]


def simulate(scenario: Scenario, params: ParameterSet) -> RunResult:
    """Run one scenario; see the module docstring. ValueError on bad input or solver failure."""
    start = time.perf_counter()
    model, args = _prepared(scenario, params)
    x0, atol, sample_dt, _ = _settings(scenario, params, model, args)
    runner = _run_elastic if scenario.contact_model == "elastic" else _run_model
    raw = runner(args, x0, scenario.duration_s, scenario.rtol, atol, sample_dt)
    return _result(scenario, model, args, raw, time.perf_counter() - start)


@numba.njit(cache=True, parallel=True)
def _ensemble_kernel(
    runner, p_all, work_all, f_break, f_slope, f_jump, track_coefficients, static, x0_all,
    t_end_all, rtol_all, atol_all, sample_dt_all, n_samples_max,
):  # fmt: skip
    n_runs = p_all.shape[0]
    samples = np.full((n_runs, n_samples_max, x0_all.shape[1]), np.nan)
    n_samples = np.zeros(n_runs, dtype=np.int64)
    crossings = np.zeros((n_runs, MAX_CROSSINGS))
    crossing_events = np.zeros((n_runs, MAX_CROSSINGS), dtype=np.int64)
    crossing_dirs = np.zeros((n_runs, MAX_CROSSINGS), dtype=np.int64)
    n_cross = np.zeros(n_runs, dtype=np.int64)
    status = np.zeros(n_runs, dtype=np.int64)
    t_final = np.zeros(n_runs)
    x_final = np.zeros_like(x0_all)
    stats = np.zeros((n_runs, 3), dtype=np.int64)
    for i in numba.prange(n_runs):
        args = (p_all[i], work_all[i], f_break[i], f_slope[i], f_jump[i], track_coefficients[i])
        args = args + static
        raw = runner(args, x0_all[i], t_end_all[i], rtol_all[i], atol_all[i], sample_dt_all[i])
        n = raw[0]
        samples[i, :n] = raw[1][:n]
        n_samples[i] = n
        nc = raw[5]
        crossings[i, :nc] = raw[2][:nc]
        crossing_events[i, :nc] = raw[3][:nc]
        crossing_dirs[i, :nc] = raw[4][:nc]
        n_cross[i] = nc
        status[i] = raw[6]
        t_final[i] = raw[7]
        x_final[i] = raw[8]
        stats[i, 0], stats[i, 1], stats[i, 2] = raw[9], raw[10], raw[11]
    return (
        n_samples, samples, crossings, crossing_events, crossing_dirs, n_cross, status, t_final,
        x_final, stats,
    )  # fmt: skip


def _pad_tracks(rows: list[np.ndarray], grid_steps_m: list[float]) -> np.ndarray:
    """Track coefficient tables of one length: a shorter table goes on with flat segments at
    its end value, which is what excitation.track_lateral holds beyond a table's end."""
    width = max(r.shape[0] for r in rows)
    out = np.zeros((len(rows), width, 4))
    for i, (r, step_m) in enumerate(zip(rows, grid_steps_m, strict=True)):
        out[i, : r.shape[0]] = r
        c0, c1, c2, c3 = r[-1]
        out[i, r.shape[0] :, 0] = c0 + step_m * (c1 + step_m * (c2 + step_m * c3))
    return out


def simulate_ensemble(scenarios: list[Scenario], params: ParameterSet) -> list[RunResult]:
    """Run many scenarios at once (numba prange over scenarios, each with its own steps)."""
    if not scenarios:
        raise ValueError("simulate_ensemble needs at least one scenario")
    start = time.perf_counter()
    tables = {(geometry_step_m(s, params), _elastic_scale(s)) for s in scenarios}
    if len(tables) > 1:
        shared = sorted(tables, key=str)
        raise ValueError(f"an ensemble shares one contact model and geometry_step_m, got {shared}")
    runner = _run_elastic if scenarios[0].contact_model == "elastic" else _run_model
    model, _ = _prepared(scenarios[0], params)
    run_args = [_run_args(s, params, model) for s in scenarios]
    settings = [_settings(s, params, model, a) for s, a in zip(scenarios, run_args, strict=True)]
    for s in scenarios:
        if s.force.target != scenarios[0].force.target:
            raise ValueError("an ensemble shares one force target")
    forces = stack_programs([s.force for s in scenarios])
    coefficients = _pad_tracks(
        [a[5] for a in run_args], [float(a[0][eom.P_TRACK_GRID_STEP]) for a in run_args]
    )
    sample_dt = np.array([st[2] for st in settings])
    n_max = max(st[3] for st in settings)
    raw = _ensemble_kernel(
        runner, np.stack([a[0] for a in run_args]), np.stack([a[1] for a in run_args]),
        np.ascontiguousarray(forces.breakpoint_s), np.ascontiguousarray(forces.slope_change_nps),
        np.ascontiguousarray(forces.jump_n), coefficients, tuple(run_args[0][6:]),
        np.stack([st[0] for st in settings]), np.array([s.duration_s for s in scenarios]),
        np.array([s.rtol for s in scenarios]), np.stack([st[1] for st in settings]),
        sample_dt, n_max,
    )  # fmt: skip
    wall = (time.perf_counter() - start) / len(scenarios)
    n_samples, samples, c_t, c_e, c_d, n_c, status, t_f, x_f, stats = raw
    results = []
    for i, scenario in enumerate(scenarios):
        args = list(run_args[i])
        args[2], args[3], args[4] = (
            np.ascontiguousarray(forces.breakpoint_s[i]),
            np.ascontiguousarray(forces.slope_change_nps[i]),
            np.ascontiguousarray(forces.jump_n[i]),
        )
        args[0] = run_args[i][0].copy()
        args[0][eom.P_FORCE_BASE] = forces.base_n[i]
        one = (
            n_samples[i], samples[i], c_t[i], c_e[i], c_d[i], n_c[i], status[i], t_f[i], x_f[i],
            stats[i, 0], stats[i, 1], stats[i, 2],
        )  # fmt: skip
        results.append(_result(scenario, model, tuple(args), one, wall))
    return results


# numba's on-disk cache of a function is invalidated only by changes to that function's own
# source file, not to the kernels it compiles in (geometry, Hertz, creep tables, excitation,
# the model's pieces). Every cached kernel on the model's call path is therefore flushed when
# any of these sources changes; the fingerprint is kept beside numba's cache files.
_KERNEL_MODULES = (
    contact_geometry, creep_forces, creep_tables, creepages, excitation, fastsim, hertz,
    integrator, kinematics, normal_forces, outcomes, eom, branches, elastic_contact,
    elastic_equations,
)  # fmt: skip
_THIS_MODULE = sys.modules[__name__]


def _refresh_stale_kernel_caches() -> None:
    digest = hashlib.sha1()
    for module in (*_KERNEL_MODULES, _THIS_MODULE):
        digest.update(Path(module.__file__).read_bytes())
    fingerprint = digest.hexdigest()
    try:
        stamp = Path(_run_model._cache.cache_path) / "whset_kernels.sha1"
        if stamp.is_file() and stamp.read_text(encoding="ascii") == fingerprint:
            return
        for module in (*_KERNEL_MODULES, _THIS_MODULE):
            for value in vars(module).values():
                cache = getattr(value, "_cache", None)
                if isinstance(value, numba.core.registry.CPUDispatcher) and cache is not None:
                    cache.flush()
        stamp.write_text(fingerprint, encoding="ascii")
    except OSError:
        pass  # read-only install: the installed sources do not change under their caches


_refresh_stale_kernel_caches()
