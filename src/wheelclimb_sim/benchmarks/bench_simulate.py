"""Speed of the dynamic wheelclimb model against scipy's solve_ivp on the same right-hand side.

Prints, from ONE run of this script, for the elastic contact model beside the rigid (WHSET) one:
- one warm run at each scale, 1 s simulated (full scale: 30 kN step on the truck, non-derailing;
  rig: 60 N Process B pulse held 0.1 s, a flange impact): real-time factor (simulated s per wall
  s) of simulate(), accepted steps per simulated second and right-hand-side evaluations; at full
  scale also scipy.integrate.solve_ivp(RK45) on the same compiled right-hand side at the same
  rtol/atol, with the max lateral displacements;
- an ensemble of N full-scale scenarios (default 400; step amplitudes spread over the outcomes)
  through simulate_ensemble(): run-seconds per wall second, beside N sequential simulate() calls
  extrapolated from the first 50;
- the family's rig matrix (validate_alarm.py's 540 runs, every K-th for a shorter bench): one
  member (nominal_elastic) and the family (identification/family.py), each on one core (one
  process, one numba thread), on this process's numba threads (prange) and on worker processes
  (identification/ensemble.py), in run-seconds per wall second.

Usage: python src/wheelclimb_sim/benchmarks/bench_simulate.py [N_ENSEMBLE] [--matrix-every K]
[--workers W] [--only-matrix]
Compilation happens in a warm-up before any timing (numba caches it on disk).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp
from wheelclimb_sim.dynamics import elastic_equations, equations_of_motion
from wheelclimb_sim.dynamics import simulate as sim
from wheelclimb_sim.dynamics.excitation import process_b_test, step
from wheelclimb_sim.dynamics.outcomes import OUTCOMES
from wheelclimb_sim.parameters import load_parameters

FULL = load_parameters("full_scale")
RIG = load_parameters("scale_rig")
DURATION_S = 1.0
ENSEMBLE_DURATION_S = 0.5
MODELS = ("elastic", "rigid")


def scenario(force_n: float, duration_s: float, sample_rate_hz: float = 2000.0) -> sim.Scenario:
    return sim.Scenario(
        force=step(force_n, target="truck"), duration_s=duration_s, process="C",
        sample_rate_hz=sample_rate_hz,
    )  # fmt: skip


def rig_scenario() -> sim.Scenario:
    return sim.Scenario(force=process_b_test(RIG, 60.0, 0.1).force, duration_s=DURATION_S)


def time_simulate(sc: sim.Scenario, params, repeats: int = 5) -> tuple[float, sim.RunResult]:
    sim.simulate(sc, params)  # warm-up: compile / load caches, build tables
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = sim.simulate(sc, params)
        walls.append(time.perf_counter() - start)
    return statistics.median(walls), result


def time_solve_ivp(sc: sim.Scenario, params) -> tuple[float, float, int]:
    model, args = sim._prepared(sc, params)
    x0, atol, _, _ = sim._settings(sc, params, model, args)
    equations = elastic_equations if sc.contact_model == "elastic" else equations_of_motion
    dxdt = np.empty(x0.shape[0])

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        equations.state_derivative(t, x, args, dxdt)
        return dxdt.copy()

    start = time.perf_counter()
    solution = solve_ivp(
        rhs, (0.0, sc.duration_s), x0, method="RK45", rtol=sc.rtol, atol=atol,
        max_step=sim.MAX_STEP_S, dense_output=True,
    )  # fmt: skip
    grid = np.linspace(0.0, sc.duration_s, int(sc.duration_s * sc.sample_rate_hz) + 1)
    y_max = float(np.abs(solution.sol(grid)[equations_of_motion.S_Y]).max())
    wall = time.perf_counter() - start
    if not solution.success:
        raise RuntimeError(f"solve_ivp failed: {solution.message}")
    return wall, y_max, int(solution.nfev)


def one_runs() -> None:
    print(f"one warm run, {DURATION_S} s simulated, rtol {sim.DEFAULT_RTOL}")
    print(
        f"  {'':28}{'wall s':>9}{'RT factor':>11}{'steps/s':>9}{'RHS evals':>11}"
        f"{'max |y| mm':>12}{'outcome':>15}"
    )
    for label, params, base in (("full scale 30 kN", FULL, scenario(-3.0e4, DURATION_S)),
                                ("rig 60 N 0.1 s", RIG, rig_scenario())):  # fmt: skip
        for model in MODELS:
            sc = dataclasses.replace(base, contact_model=model)
            wall, result = time_simulate(sc, params)
            y_max = float(np.abs(result.lateral_displacement_m).max())
            print(
                f"  {label + ', ' + model:28}{wall:9.4f}{DURATION_S / wall:11.1f}"
                f"{result.accepted_steps / result.final_time_s:9.0f}{result.rhs_evaluations:11d}"
                f"{1e3 * y_max:12.4f}{result.outcome.outcome:>15}"
            )
            if params is FULL:
                ivp_wall, ivp_y_max, ivp_nfev = time_solve_ivp(sc, params)
                differ = abs(y_max - ivp_y_max) / ivp_y_max
                print(
                    f"  {'  solve_ivp RK45, same RHS':28}{ivp_wall:9.4f}"
                    f"{DURATION_S / ivp_wall:11.1f}{'':9}{ivp_nfev:11d}{1e3 * ivp_y_max:12.4f}"
                    f"   speed-up {ivp_wall / wall:.1f}x, max |y| differ {differ:.1e}"
                )


def ensembles(n_ensemble: int) -> None:
    forces = np.linspace(-2.0e4, -1.2e5, n_ensemble)
    print(f"ensemble: {n_ensemble} full-scale scenarios x {ENSEMBLE_DURATION_S} s (runs stop at "
          f"derailment); prange threads: {sim.numba.get_num_threads()}")  # fmt: skip
    print(f"  {'':30}{'wall s':>10}{'run-s/wall-s':>14}")
    for model in MODELS:
        scenarios = [
            dataclasses.replace(scenario(float(f), ENSEMBLE_DURATION_S, 500.0), contact_model=model)
            for f in forces
        ]
        sim.simulate_ensemble(scenarios[:2], FULL)  # warm-up
        start = time.perf_counter()
        runs = sim.simulate_ensemble(scenarios, FULL)
        ensemble_wall = time.perf_counter() - start
        simulated = sum(r.final_time_s for r in runs)
        head = scenarios[:50]
        start = time.perf_counter()
        sequential = [sim.simulate(s, FULL) for s in head]
        sequential_wall = (time.perf_counter() - start) * len(scenarios) / len(head)
        simulated_head = sum(r.final_time_s for r in sequential) * len(scenarios) / len(head)
        outcomes = {name: sum(r.outcome.outcome == name for r in runs) for name in OUTCOMES}
        print(f"  {model + ' simulate_ensemble':30}{ensemble_wall:10.3f}"
              f"{simulated / ensemble_wall:14.1f}")  # fmt: skip
        print(
            f"  {model + ' sequential simulate':30}{sequential_wall:10.3f}"
            f"{simulated_head / sequential_wall:14.1f}  (extrapolated from {len(head)})"
        )
        print(f"    outcomes: {outcomes}")


def family_matrices(every: int, workers: int) -> None:
    from wheelclimb_diag.study.matrix import GRIDS, all_runs
    from wheelclimb_sim.identification.ensemble import family_runs
    from wheelclimb_sim.identification.family import FAMILY

    requests = [r for _, r in all_runs(GRIDS["default"])][::every]
    member = tuple(m for m in FAMILY if m.name == "nominal_elastic")
    threads = sim.numba.get_num_threads()
    print(f"rig matrix: every {every}th of the 540 runs ({len(requests)}), load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}; worker processes include their "
          f"start and table loading")  # fmt: skip
    print(f"  {'':44}{'wall s':>9}{'run-s/wall-s':>14}")
    family_runs(requests[:2], FAMILY, workers=0)  # warm-up: compile / load caches, build tables
    for label, members in (("one member (nominal_elastic)", member), ("family", FAMILY)):
        cases = (("one core", 0, 1), (f"{threads} numba threads", 0, threads),
                 (f"{workers} processes", workers, 1))  # fmt: skip
        for how, n_workers, n_threads in cases:
            sim.numba.set_num_threads(n_threads)
            runs, wall = family_runs(requests, members, workers=n_workers)
            simulated = sum(run.simulated_s for member_runs in runs.values() for run in member_runs)
            print(f"  {label + ', ' + how:44}{wall:9.2f}{simulated / wall:14.1f}")
        sim.numba.set_num_threads(threads)
    print(f"  load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("n_ensemble", nargs="?", type=int, default=400)
    parser.add_argument("--matrix-every", type=int, default=5, help="every K-th matrix run")
    parser.add_argument("--workers", type=int, default=2, help="worker processes")
    parser.add_argument("--only-matrix", action="store_true", help="the family matrices only")
    args = parser.parse_args()
    if not args.only_matrix:
        one_runs()
        ensembles(args.n_ensemble)
    family_matrices(args.matrix_every, args.workers)
