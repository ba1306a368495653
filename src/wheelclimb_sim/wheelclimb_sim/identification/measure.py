"""The identification targets measured on a candidate rig (elastic model, docs/identification.md).

- The 3.4.2 run: the actuator opened and held at 0 deg (Process B), the wheelset released from
  its start offset near the left rail, through the Phase Two chain (100 Hz, 400 Hz); the pause,
  the flange-contact period, peak L and the deceleration as ``rig/summary.py`` defines them.
- The quasisteady axle L/V limits at +3 / 0 / -3 deg: the elastic model's own fold
  (``dynamics/elastic_limit.py``), followed up to four axle loads (a property of wheel and rail,
  not of the actuator's 90 N).
- Process C's critical speed: no force, from 1.5 mm toward the left rail (the fixture's start,
  fixed: not the 3.4.2 run's nuisance offset) over a 0.5 mm misalignment bump 1 m long, 5 s; the
  lowest speed at which the lateral motion 4-5 s after the start keeps half of its first
  second's peak-to-peak (bisection on 1-12.2 m/s to 0.1 m/s).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from wheelclimb_sim.dynamics.elastic_limit import elastic_limit
from wheelclimb_sim.dynamics.excitation import misalignment_bump, process_b_test, step
from wheelclimb_sim.dynamics.simulate import Scenario, simulate
from wheelclimb_sim.identification.unknowns import Candidate
from wheelclimb_sim.parameters import ParameterSet
from wheelclimb_sim.rig.measurement_chain import PHASE_ONE, PHASE_TWO, chain_from_parameters
from wheelclimb_sim.rig.samples import (
    INTEGRATED_CHANNELS,
    N_MEASURED,
    RigSampler,
    rig_geometry,
    run_truth,
)
from wheelclimb_sim.rig.summary import pulse_duration_s, summarize

HELD_RUN_S = 1.0
LIMIT_ANGLES_DEG = {"axle_lv_plus3": 3.0, "axle_lv_zero": 0.0, "axle_lv_minus3": -3.0}
LIMIT_FORCE_AXLE_LOADS = 4.0
BUMP_M, BUMP_LENGTH_M, BUMP_RUN_S = 0.5e-3, 1.0, 5.0
CRITICAL_SPEED_RANGE_MPS = (1.0, 12.2)  # App. B.1: the carriage's largest speed 12.2 m/s
CRITICAL_SPEED_STEP_MPS = 0.1
KEPT_FRACTION = 0.5
# Process C runs start where the rig's fixture holds the wheelset, near the left rail (3.4.2, B.5),
# as validate_dynamics' processc block does; from the centre the elastic rig does not hunt at any
# speed up to 12.2 m/s (docs/identification.md).
PROCESS_C_START_M = 1.5e-3  # of the first second's peak-to-peak, 4-5 s after the start


def rig_rows(run, params: ParameterSet, chain_kwargs: dict) -> dict:
    """A right-climbing run's sample rows (rig/samples.py COLUMNS) through the given chain."""
    chain = chain_from_parameters(
        params, N_MEASURED, **chain_kwargs, integrated_channels=INTEGRATED_CHANNELS
    )
    sampler = RigSampler(params, rig_geometry(run, params), "right", chain=chain)
    return sampler.push(run.time_s, run_truth(run))


def held_step_run(params: ParameterSet, force_n: float, contact: str, duration_s: float = 1.0):
    """Report 3.4.2's derailing input: the actuator opened and held (a step through its lag),
    the wheelset released from the stop near the left rail, 0 deg, Process B."""
    test = process_b_test(params, force_n, duration_s)
    return simulate(
        Scenario(force=test.force, duration_s=duration_s, process="B", contact_model=contact,
                 initial_lateral_m=test.initial_lateral_offset_m, sample_rate_hz=4000.0),
        params,
    )  # fmt: skip


def rig_response(candidate: Candidate) -> dict[str, float | str]:
    """The 3.4.2 figures of the candidate's held-step run (NaN where the run has none), with its
    outcome and, beside them, the 50 % width of L and the Phase One chain's (held-out) figures."""
    params = candidate.params
    run = held_step_run(params, candidate.held_force_n, "elastic", HELD_RUN_S)
    rows = rig_rows(run, params, PHASE_TWO)
    s = summarize(rows, "right", wheel_lv_limit=None)
    pause = s["flange_contact_pause_ms"]
    contact_t = rows["t_s"][rows["right_flange_contact"]]
    phase_one = rig_rows(run, params, PHASE_ONE)
    return {
        "outcome": run.outcome.outcome,
        "pause_ms": math.nan if pause is None else float(pause),
        "contact_ms": 1e3 * float(contact_t[-1] - contact_t[0]) if contact_t.size else math.nan,
        "peak_lateral_n": float(s["peak_lateral_force_n"]),
        "decel_g": float(s["peak_lateral_decel_g"]),
        "pulse_50_ms": 1e3 * float(s["lateral_force_pulse_s"]),
        "phase_one_pulse_50_ms": 1e3
        * pulse_duration_s(phase_one["t_s"], phase_one["right_lateral_n"], 0.5),
        "min_axle_speed_ratio": float(s["min_axle_speed_ratio"]),
    }


def axle_lv_limits(params: ParameterSet) -> dict[str, float]:
    """The elastic model's quasisteady axle L/V limit per angle; +inf where no fold is found
    below LIMIT_FORCE_AXLE_LOADS axle loads, NaN where the path has no static start."""
    wide = dataclasses.replace(
        params, actuator_max_force_n=LIMIT_FORCE_AXLE_LOADS * params.axle_load_n
    )
    limits = {}
    for key, angle_deg in LIMIT_ANGLES_DEG.items():
        try:
            limits[key] = elastic_limit(wide, angle_of_attack_rad=math.radians(angle_deg)).axle_lv
        except ValueError as error:  # no fold: beyond any force; no start: not measured
            limits[key] = math.inf if "no fold" in str(error) else math.nan
    return limits


def bump_run(params: ParameterSet, speed_mps: float, start_m: float = PROCESS_C_START_M):
    """Process C's run of the critical speed: no force, the bump, from ``start_m``."""
    return simulate(
        Scenario(force=step(0.0, target="wheelset"), duration_s=BUMP_RUN_S, process="C",
                 forward_speed_mps=speed_mps, sample_rate_hz=500.0, contact_model="elastic",
                 track=misalignment_bump(BUMP_M, BUMP_LENGTH_M), initial_lateral_m=start_m),
        params,
    )  # fmt: skip


def peak_to_peak_m(run, start_s: float, end_s: float) -> float:
    """Peak-to-peak lateral displacement between two times of a run."""
    inside = (run.time_s >= start_s) & (run.time_s <= end_s)
    return float(np.ptp(run.lateral_displacement_m[inside]))


def _hunting_kept(params: ParameterSet, speed_mps: float) -> bool:
    run = bump_run(params, speed_mps)
    if run.outcome.outcome == "complete":
        return True
    first = peak_to_peak_m(run, 0.0, 1.0)
    return peak_to_peak_m(run, BUMP_RUN_S - 1.0, BUMP_RUN_S) >= KEPT_FRACTION * first


def critical_speed_mps(params: ParameterSet) -> float:
    """Lowest speed at which Process C's bump response keeps hunting (module docstring); +inf
    if none up to the carriage's largest speed, the range's low end if hunting already there."""
    low, high = CRITICAL_SPEED_RANGE_MPS
    if _hunting_kept(params, low):
        return low
    if not _hunting_kept(params, high):
        return math.inf
    while high - low > CRITICAL_SPEED_STEP_MPS:
        middle = 0.5 * (low + high)
        if _hunting_kept(params, middle):
            high = middle
        else:
            low = middle
    return 0.5 * (low + high)


RIG_KEYS = ("pause_ms", "contact_ms", "peak_lateral_n", "decel_g")
BLOCKS = ("rig", "limits", "processc")  # 3.4.2's run, the quasisteady limits, the critical speed


def measure(
    candidate: Candidate, blocks: tuple[str, ...] = BLOCKS
) -> tuple[dict[str, float], dict[str, float | str]]:
    """The identification targets (targets.TARGET_KEYS) of a candidate's blocks, and the 3.4.2
    run's other figures (its outcome, the 50 % width, the Phase One pulse; empty without the
    rig block): the latter never fitted.

    Raises:
        ValueError: a block not in BLOCKS.
    """
    unknown = sorted(set(blocks) - set(BLOCKS))
    if unknown:
        raise ValueError(f"unknown blocks {unknown}: choose from {BLOCKS}")
    measured: dict[str, float] = {}
    response: dict[str, float | str] = {}
    if "rig" in blocks:
        response = rig_response(candidate)
        measured |= {key: float(response[key]) for key in RIG_KEYS}
    if "limits" in blocks:
        measured |= axle_lv_limits(candidate.params)
    if "processc" in blocks:
        measured["critical_speed_mps"] = critical_speed_mps(candidate.params)
    return measured, response
