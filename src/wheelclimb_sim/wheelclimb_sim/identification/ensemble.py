"""The family's run matrices on worker processes, each run read under every outcome definition.

A job is one member's chunk of run requests; a worker process runs its jobs on one numba thread
(``simulate_ensemble``'s prange would otherwise start a thread per core in every worker) and
keeps its contact tables from the table cache between jobs (``simulate``'s model cache).
Workers are spawned, not forked: a fork of a process whose numba threads already ran is unsafe.
"""

from __future__ import annotations

import dataclasses
import itertools
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from typing import NamedTuple

import numba
import numpy as np

from wheelclimb_sim.dynamics import elastic_equations
from wheelclimb_sim.dynamics import equations_of_motion as eom
from wheelclimb_sim.dynamics import outcome_definitions as od
from wheelclimb_sim.dynamics.simulate import RunResult, _model, geometry_step_m, simulate_ensemble
from wheelclimb_sim.identification.family import FAMILY, Member
from wheelclimb_sim.parameters import load_parameters
from wheelclimb_sim.rig.runs import RunRequest, scenario_for

_SIDE = {"left": 0, "right": 1}


class RunClasses(NamedTuple):
    """One run's outcome under every definition (od.DEFINITIONS order) and what decides them."""

    classes: tuple[str, ...]
    climbed_fraction: float
    tread_lifted: bool
    simulated_s: float


def flange_radii_m(geometry, side: int) -> tuple[float, float]:
    """(first flange touch, flange tip) rolling radii of one wheel (side 0 left, 1 right) on a
    contact geometry table: the table spreads the tread-to-flange jump over one cell, so the
    flange's first radius is read one cell past the flange-contact displacement."""
    outward = 1.0 if side == 0 else -1.0
    grid = geometry.y_grid_m
    touch = geometry.flange_contact_y_m[side] + outward * (grid[1] - grid[0])
    r_touch = float(geometry.evaluate(touch).rolling_radius_m[side])
    return r_touch, float(geometry.evaluate(geometry.flange_tip_y_m[side]).rolling_radius_m[side])


def read_run(run: RunResult, geometry) -> RunClasses:
    """Climbed fraction, tread lift and the classes of one run (the climbing wheel's)."""
    outcome = run.outcome.outcome
    side = _SIDE.get(run.outcome.climbing_side or "")
    fraction, lifted = 0.0, False
    if side is not None:
        grid = geometry.y_grid_m
        relative_y = run.state[:, eom.S_Y] - run.outputs["track_lateral_m"]
        if run.scenario.contact_model == "elastic":  # the tread's own rail and series spring
            relative_y = (relative_y - run.state[:, elastic_equations.S_YR0 + 2 * side]
                          + run.state[:, elastic_equations.S_U0 + 2 * side])  # fmt: skip
        radius = geometry.evaluate(np.clip(relative_y, grid[0], grid[-1])).rolling_radius_m
        r_touch, r_tip = flange_radii_m(geometry, side)
        fraction = od.climb_fraction(radius[:, side], r_touch, r_tip)
        name = ("left", "right")[side]
        tread = run.outputs.get(f"normal_force_{name}_tread_n")
        if tread is None:  # rigid contact: one point per wheel, on the flange past the jump
            lifted = outcome != "no_flange_contact"
        else:
            lifted = od.tread_lifted(tread, run.outputs[f"normal_force_{name}_flange_n"])
    classes = tuple(od.reclassify(d, outcome, fraction, lifted) for d in od.DEFINITIONS)
    return RunClasses(classes, fraction, lifted, run.final_time_s)


def member_runs(member: Member, requests: list[RunRequest]) -> list[RunClasses]:
    """One member's runs of ``requests`` (one ensemble), each read by :func:`read_run`."""
    params = load_parameters(member.params)
    scenarios = [
        dataclasses.replace(scenario_for(r, params), contact_model=member.contact_model)
        for r in requests
    ]
    runs = simulate_ensemble(scenarios, params)
    geometry = _model(params, geometry_step_m(scenarios[0], params)).geometry
    return [read_run(run, geometry) for run in runs]


def _one_thread() -> None:
    numba.set_num_threads(1)


def _job(member_name: str, requests: list[RunRequest]) -> list[RunClasses]:
    member = next(m for m in FAMILY if m.name == member_name)
    return member_runs(member, requests)


def family_runs(
    requests: list[RunRequest],
    members: tuple[Member, ...] = FAMILY,
    workers: int = 2,
    chunks_per_member: int = 2,
) -> tuple[dict[str, list[RunClasses]], float]:
    """Every member's runs of ``requests`` on ``workers`` processes (0: here, on this process's
    numba threads), each member split into ``chunks_per_member`` jobs.

    Returns:
        (runs per member name in request order, wall seconds).
    Raises:
        ValueError: no requests, a negative worker count or fewer than one chunk.
    """
    if not requests or workers < 0 or chunks_per_member < 1:
        raise ValueError("family_runs needs requests, workers >= 0 and chunks_per_member >= 1")
    start = time.perf_counter()
    if workers == 0:
        out = {m.name: member_runs(m, requests) for m in members}
        return out, time.perf_counter() - start
    bounds = np.linspace(0, len(requests), chunks_per_member + 1).astype(int)
    chunks = [requests[a:b] for a, b in itertools.pairwise(bounds) if b > a]
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=context, initializer=_one_thread) as pool:
        futures = {m.name: [pool.submit(_job, m.name, chunk) for chunk in chunks] for m in members}
        out = {name: [run for f in jobs for run in f.result()] for name, jobs in futures.items()}
    return out, time.perf_counter() - start
