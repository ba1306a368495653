"""``python -m wheelclimb_sim.identification nominal|sensitivity|fit|blocks|sample|centred``.

Prints the figures of docs/identification.md: the targets of today's nominal elastic rig, a
one-at-a-time sweep of each unknown to both its bounds (``--at KEY=VALUE`` moves the baseline),
the bounded least-squares fit of every target (residuals scaled by the targets' tolerances),
the fits of the 3.4.2 block and the Process C block by differential evolution and their
combination, a Latin-hypercube sample of the box with its plausible members (every scaled
residual within 1), and Process C's bump run from the centre. One process; set
NUMBA_NUM_THREADS=1 to keep it on one core.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np
from scipy.optimize import differential_evolution, least_squares
from scipy.stats import qmc

from wheelclimb_sim.identification import unknowns as unk
from wheelclimb_sim.identification.measure import BLOCKS, bump_run, measure, peak_to_peak_m
from wheelclimb_sim.identification.targets import IDENTIFICATION_TARGETS, scaled_residuals
from wheelclimb_sim.parameters import load_parameters

BASE = "scale_rig"
SHORT = ("pause", "contact", "peakL", "decel", "LV+3", "LV0", "LV-3", "Vcrit")


def _evaluate(
    vector: np.ndarray, blocks: tuple[str, ...] = BLOCKS
) -> tuple[dict, dict, np.ndarray]:
    measured, response = measure(unk.candidate(load_parameters(BASE), vector), blocks)
    keys = tuple(t.key for t in IDENTIFICATION_TARGETS if t.key in measured)
    return measured, response, scaled_residuals(measured, keys)


def _row(label: str, measured: dict, response: dict, residuals: np.ndarray) -> str:
    cells = " ".join(f"{measured[t.key]:7.3g}" for t in IDENTIFICATION_TARGETS)
    return (f"{label:34s} {cells}  |r|max {np.max(np.abs(residuals)):5.2f} "
            f"sum r^2 {np.sum(residuals**2):7.2f}  {response['outcome']}")  # fmt: skip


def _header() -> str:
    report = " ".join(f"{t.report:7.3g}" for t in IDENTIFICATION_TARGETS)
    tol = " ".join(f"{t.tolerance:7.3g}" for t in IDENTIFICATION_TARGETS)
    names = " ".join(f"{s:>7s}" for s in SHORT)
    return f"{'':34s} {names}\n{'report':34s} {report}\n{'tolerance (+-)':34s} {tol}"


def _label(vector: np.ndarray) -> str:
    return ", ".join(f"{key} {value:.4g}" for key, value in unk.values(vector).items())


def nominal() -> None:
    vector = unk.nominal_vector()
    print(_header())
    print(_row("nominal", *_evaluate(vector)))
    print("nominal unknowns: " + _label(vector))


def sensitivity(at: dict[str, float]) -> None:
    """Each unknown to its lower and upper bound, the others nominal or as ``at`` sets them."""
    base = unk.nominal_vector()
    for key, value in at.items():
        k = unk.UNKNOWN_KEYS.index(key)
        base[k] = unk.UNKNOWNS[k].to_vector(value)
    print("baseline: " + _label(base))
    lower, upper = unk.vector_bounds()
    print(_header())
    measured0, response0, r0 = _evaluate(base)
    print(_row("nominal", measured0, response0, r0))
    for k, u in enumerate(unk.UNKNOWNS):
        for end, bound in (("lower", lower[k]), ("upper", upper[k])):
            vector = base.copy()
            vector[k] = bound
            label = f"{u.key[:22]} {end} {u.from_vector(bound):.3g}"
            print(_row(label, *_evaluate(vector)), flush=True)


def _hypercube(n: int, seed: int) -> np.ndarray:
    lower, upper = unk.vector_bounds()
    return qmc.scale(qmc.LatinHypercube(d=len(lower), seed=seed).random(n), lower, upper)


def fit(starts: int, seed: int = 18) -> np.ndarray:
    """Bounded trust-region least squares on the scaled residuals, from the best (least sum of
    squares) of ``starts`` Latin-hypercube points and the nominal vector."""
    lower, upper = unk.vector_bounds()
    candidates = np.vstack([unk.nominal_vector(), _hypercube(starts, seed)])
    costs = [float(np.sum(_evaluate(x)[2] ** 2)) for x in candidates]
    start = np.clip(candidates[int(np.argmin(costs))], lower + 1e-9, upper - 1e-9)
    print(f"start: the best of the nominal vector and {starts} Latin-hypercube points (seed "
          f"{seed}), sum r^2 {min(costs):.2f}: " + _label(start))  # fmt: skip
    history = []

    def residuals(vector: np.ndarray) -> np.ndarray:
        r = _evaluate(vector)[2]
        history.append(float(np.sum(r**2)))
        return r

    # The held runs and bisections make the residuals piecewise constant on the small scale:
    # differences over 2 % of each bound's width, not the machine-epsilon default.
    step = 0.02 * (upper - lower) / np.maximum(np.abs(start), 1e-12)
    solution = least_squares(residuals, start, bounds=(lower, upper), diff_step=step,
                             x_scale=upper - lower, max_nfev=60)  # fmt: skip
    r = _evaluate(solution.x)[2]
    print(f"least_squares: {solution.message} ({len(history)} evaluations; sum r^2 "
          f"{history[0]:.2f} at the start, {np.sum(r**2):.2f} at the end)")  # fmt: skip
    _table(solution.x)
    return solution.x


def _table(vector: np.ndarray) -> None:
    """The identification table of a vector: every target, report, tolerance, fit, residual."""
    measured, response, r = _evaluate(vector)
    print("vector: " + _label(vector))
    print(f"{'target':50s} {'report':>7s} {'tol':>6s} {'fit':>8s} {'resid':>6s}")
    for t, rk in zip(IDENTIFICATION_TARGETS, r, strict=True):
        print(f"{t.label + ' (' + t.unit + ')':50s} {t.report:7.3g} {t.tolerance:6.3g} "
              f"{measured[t.key]:8.3g} {rk:+6.2f}")  # fmt: skip
    print(f"sum r^2 {np.sum(r**2):.2f}, max |r| {np.max(np.abs(r)):.2f}")
    others = {k: response[k] for k in ("outcome", "pulse_50_ms", "phase_one_pulse_50_ms")}
    print(f"3.4.2 run, not fitted: {others}")


# Per block: its targets' measurement and the unknowns that move them (the sensitivity table).
BLOCK_UNKNOWNS = {
    "rig": ("wheel_lateral_stiffness_npm", "wheel_loss_factor", "friction_coefficient",
            "contact_restitution", "initial_lateral_offset_m", "held_force_n"),
    "limits": ("wheel_lateral_stiffness_npm", "friction_coefficient"),
    "processc": ("primary_yaw_stiffness_nmprad",),
}  # fmt: skip


def block_fit(block: str, base: np.ndarray, maxiter: int, seed: int = 18) -> np.ndarray:
    """Differential evolution (bounded, no polish) of one block's targets over its unknowns, the
    other unknowns as in ``base``; prints the block's best and returns the whole vector."""
    free = [unk.UNKNOWN_KEYS.index(key) for key in BLOCK_UNKNOWNS[block]]
    lower, upper = unk.vector_bounds()
    count = 0

    def cost(x: np.ndarray) -> float:
        nonlocal count
        count += 1
        vector = base.copy()
        vector[free] = x
        return float(np.sum(_evaluate(vector, (block,))[2] ** 2))

    result = differential_evolution(cost, list(zip(lower[free], upper[free], strict=True)),
                                    maxiter=maxiter, popsize=6, seed=seed, polish=False,
                                    tol=1e-3)  # fmt: skip
    best = base.copy()
    best[free] = result.x
    measured, _, r = _evaluate(best, (block,))
    cells = ", ".join(
        f"{k} {measured[k]:.3g} ({rk:+.2f})" for k, rk in zip(measured, r, strict=True)
    )
    print(f"block {block}: {count} evaluations, sum r^2 {result.fun:.3f}: {cells}")
    print("  " + ", ".join(f"{unk.UNKNOWN_KEYS[k]} {unk.UNKNOWNS[k].from_vector(best[k]):.4g}"
                           for k in free))  # fmt: skip
    return best


def sample(n: int, seed: int = 19) -> None:
    """A Latin hypercube over the box; the plausible members and each unknown's range in them."""
    points = _hypercube(n, seed)
    print(_header())
    residuals = []
    for k, x in enumerate(points):
        measured, response, r = _evaluate(x)
        residuals.append(r)
        print(_row(f"point {k}", measured, response, r), flush=True)
        print("    " + _label(x))
    residuals = np.array(residuals)
    worst = np.max(np.abs(residuals), axis=1)
    plausible = worst <= 1.0
    print(f"{n} Latin-hypercube points (seed {seed}): {int(plausible.sum())} plausible "
          f"(every |r| <= 1); best max |r| {worst.min():.2f}")  # fmt: skip
    within = np.abs(residuals) <= 1.0
    for k, t in enumerate(IDENTIFICATION_TARGETS):
        print(f"  {t.label:44s} within tolerance in {int(within[:, k].sum()):4d} of {n}")
    for k, u in enumerate(unk.UNKNOWNS):
        if plausible.any():
            values = [u.from_vector(x) for x in points[plausible, k]]
            print(f"  {u.key:30s} plausible range {min(values):.3g} - {max(values):.3g}")
    best = points[int(np.argmin(np.sum(residuals**2, axis=1)))]
    print("  least sum r^2 point: " + _label(best))


def centred() -> None:
    """Process C's bump run from the centre instead of the fixture's start: the peak-to-peak
    lateral motion per second of the 5 s run, per yaw spring and speed."""
    base = load_parameters(BASE)
    print("Process C from the centre, 0.5 mm bump: y peak-to-peak [um] in seconds 0-1 ... 4-5")
    for stiffness in (20.0, 50.0, 200.0):
        params = dataclasses.replace(base, primary_yaw_stiffness_nmprad=stiffness)
        for speed in (3.0, 6.0, 10.0, 12.2):
            run = bump_run(params, speed, start_m=0.0)
            cells = " ".join(f"{1e6 * peak_to_peak_m(run, a, a + 1.0):7.2f}" for a in range(5))
            print(
                f"  K_psi {stiffness:5.0f} N m/rad, {speed:4.1f} m/s: {cells}  "
                f"{run.outcome.outcome}"
            )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m wheelclimb_sim.identification")
    parser.add_argument(
        "command", choices=("nominal", "sensitivity", "fit", "blocks", "sample", "centred")
    )
    parser.add_argument("--maxiter", type=int, default=12, help="blocks: generations")
    parser.add_argument("n", nargs="?", type=int, default=64,
                        help="fit: Latin-hypercube starts; sample: points")  # fmt: skip
    parser.add_argument("--at", nargs="*", default=[], metavar="KEY=VALUE",
                        help="sensitivity: the baseline's unknowns other than nominal")  # fmt: skip
    args = parser.parse_args(argv)
    at = {}
    for item in args.at:
        key, _, value = item.partition("=")
        if key not in unk.UNKNOWN_KEYS:
            parser.error(f"--at: {key!r} is not one of {unk.UNKNOWN_KEYS}")
        at[key] = float(value)
    if args.command == "nominal":
        nominal()
    elif args.command == "sensitivity":
        sensitivity(at)
    elif args.command == "fit":
        fit(args.n)
    elif args.command == "centred":
        centred()
    elif args.command == "blocks":
        vector = unk.nominal_vector()
        for block in ("rig", "processc"):
            vector = block_fit(block, vector, args.maxiter)
        print("the blocks' fits combined:")
        _table(vector)
    else:
        sample(args.n)
    return 0


if __name__ == "__main__":
    sys.exit(main())
