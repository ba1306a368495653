"""Error-controlled Runge-Kutta integration with dense output and events (report 3.2.1, DERK).

WHSET integrated its state equations with DERK, a sixth-order Runge-Kutta routine of the IBM
library, with a fixed error bound per step. Here the analogue is the Dormand-Prince 5(4) pair
(Hairer, Norsett, Wanner, "Solving ODEs I", section II.5) with its fourth-order continuous
extension, compiled with numba:

- local error control on the embedded 4th-order solution, mixed norm
  ``sqrt(mean((err_i / (atol_i + rtol max(|x0_i|, |x1_i|)))**2)) <= 1`` over the components
  with a finite ``atol`` (an infinite one marks a state held constant: not error-controlled),
  step factor
  ``0.9 err**-0.2`` limited to [0.2, 5]; deterministic (no randomness, no wall-clock logic);
- the solution is sampled on a uniform time grid from the dense output (no step-size clipping for
  output, so the samples do not perturb the error control);
- events: a user function ``event_fn(t, x, args, g)`` fills event values ``g``; a sign change
  between two accepted steps is located on the dense output by bisection to ``1e-12`` of the step;
  every crossing is recorded (time, event index, direction +1 up / -1 down); a crossing of a
  terminal event ends the integration at the located time (as WHSET stops at 20 mm).

The right-hand side ``rhs(t, x, args, dxdt)`` and ``event_fn`` are numba-compiled functions passed
as arguments; ``args`` is a tuple of arrays/scalars that they unpack themselves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

# Dormand-Prince 5(4) tableau.
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0
_A64, _A65 = 49.0 / 176.0, -5103.0 / 18656.0
_A71, _A73, _A74 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0
_A75, _A76 = -2187.0 / 6784.0, 11.0 / 84.0
# Fifth-order weights minus embedded fourth-order weights (error estimate).
_E1, _E3, _E4 = 71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0
_E5, _E6, _E7 = -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0
# Continuous extension (dense output) coefficients.
_D1, _D3 = -12715105075.0 / 11282082432.0, 87487479700.0 / 32700410799.0
_D4, _D5 = -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0
_D6, _D7 = -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0

STATUS_FINISHED = 0
STATUS_TERMINAL_EVENT = 1
STATUS_STEP_UNDERFLOW = 2
STATUS_TOO_MANY_STEPS = 3
STATUS_NONFINITE = 4
STATUS_TOO_MANY_CROSSINGS = 5
STATUS_MESSAGES = {
    STATUS_FINISHED: "reached the end time",
    STATUS_TERMINAL_EVENT: "stopped at a terminal event",
    STATUS_STEP_UNDERFLOW: "step size fell below 1e-12 s: the right-hand side is discontinuous "
    "or the tolerance unreachable",
    STATUS_TOO_MANY_STEPS: "more than max_steps accepted steps",
    STATUS_NONFINITE: "the state or its derivative became NaN/Inf",
    STATUS_TOO_MANY_CROSSINGS: "more than max_crossings event crossings: a crossing, possibly "
    "the terminal one, could not be recorded",
}

_SAFETY, _FAC_MIN, _FAC_MAX = 0.9, 0.2, 5.0
_H_MIN = 1e-12


@numba.njit(cache=True)
def _dense(theta: float, r1, r2, r3, r4, r5, out) -> None:
    """Evaluate the continuous extension at fraction ``theta`` of the step into ``out``."""
    one_minus = 1.0 - theta
    for i in range(out.shape[0]):
        out[i] = r1[i] + theta * (r2[i] + one_minus * (r3[i] + theta * (r4[i] + one_minus * r5[i])))


def _dopri5(
    rhs,
    event_fn,
    args,
    t0: float,
    x0,
    t_end: float,
    rtol: float,
    atol,
    h_init: float,
    h_max: float,
    sample_dt: float,
    n_events: int,
    terminal,
    max_crossings: int,
    max_steps: int,
):
    """Integrate ``dx/dt = rhs(t, x)`` from ``t0`` to ``t_end``; see the module docstring.

    Returns ``(n_samples, samples, crossing_t, crossing_event, crossing_dir, n_crossings, status,
    t_final, x_final, n_accepted, n_rejected, n_rhs)``; ``samples[k]`` is the state at
    ``t0 + k sample_dt`` for ``k < n_samples``.
    """
    n = x0.shape[0]
    n_max_samples = int(np.floor((t_end - t0) / sample_dt + 1e-9)) + 1
    samples = np.empty((n_max_samples, n))
    crossing_t = np.empty(max_crossings)
    crossing_event = np.empty(max_crossings, dtype=np.int64)
    crossing_dir = np.empty(max_crossings, dtype=np.int64)
    n_cross = 0
    n_controlled = 0
    for i in range(n):
        if np.isfinite(atol[i]):
            n_controlled += 1
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    k5 = np.empty(n)
    k6 = np.empty(n)
    k7 = np.empty(n)
    xs = np.empty(n)
    x1 = np.empty(n)
    r1 = np.empty(n)
    r2 = np.empty(n)
    r3 = np.empty(n)
    r4 = np.empty(n)
    r5 = np.empty(n)
    xe = np.empty(n)
    g_old = np.empty(max(n_events, 1))
    g_new = np.empty(max(n_events, 1))
    g_mid = np.empty(max(n_events, 1))
    x = x0.copy()
    t = t0
    rhs(t, x, args, k1)
    n_rhs = 1
    if n_events > 0:
        event_fn(t, x, args, g_old)
    samples[0, :] = x
    n_samples = 1
    h = min(h_init, h_max, t_end - t0)
    n_acc = 0
    n_rej = 0
    status = STATUS_FINISHED
    for i in range(n):
        if not np.isfinite(x[i]) or not np.isfinite(k1[i]):
            status = STATUS_NONFINITE
    while status == STATUS_FINISHED and t < t_end - 1e-14 * max(1.0, abs(t_end)):
        if n_acc >= max_steps:
            status = STATUS_TOO_MANY_STEPS
            break
        if h < _H_MIN:
            status = STATUS_STEP_UNDERFLOW
            break
        h = min(h, t_end - t)
        for i in range(n):
            xs[i] = x[i] + h * _A21 * k1[i]
        rhs(t + _C2 * h, xs, args, k2)
        for i in range(n):
            xs[i] = x[i] + h * (_A31 * k1[i] + _A32 * k2[i])
        rhs(t + _C3 * h, xs, args, k3)
        for i in range(n):
            xs[i] = x[i] + h * (_A41 * k1[i] + _A42 * k2[i] + _A43 * k3[i])
        rhs(t + _C4 * h, xs, args, k4)
        for i in range(n):
            xs[i] = x[i] + h * (_A51 * k1[i] + _A52 * k2[i] + _A53 * k3[i] + _A54 * k4[i])
        rhs(t + _C5 * h, xs, args, k5)
        for i in range(n):
            xs[i] = x[i] + h * (
                _A61 * k1[i] + _A62 * k2[i] + _A63 * k3[i] + _A64 * k4[i] + _A65 * k5[i]
            )
        rhs(t + h, xs, args, k6)
        for i in range(n):
            x1[i] = x[i] + h * (
                _A71 * k1[i] + _A73 * k3[i] + _A74 * k4[i] + _A75 * k5[i] + _A76 * k6[i]
            )
        rhs(t + h, x1, args, k7)
        n_rhs += 6
        err = 0.0
        finite = True
        for i in range(n):
            e = h * (
                _E1 * k1[i] + _E3 * k3[i] + _E4 * k4[i] + _E5 * k5[i] + _E6 * k6[i] + _E7 * k7[i]
            )
            scale = atol[i] + rtol * max(abs(x[i]), abs(x1[i]))
            err += (e / scale) ** 2
            if not np.isfinite(x1[i]) or not np.isfinite(k7[i]):
                finite = False
        err = np.sqrt(err / n_controlled)
        if not finite:
            if h <= _H_MIN * 10.0:
                status = STATUS_NONFINITE
                break
            h *= _FAC_MIN
            n_rej += 1
            continue
        if err > 1.0:
            h *= max(_FAC_MIN, _SAFETY * err**-0.2)
            n_rej += 1
            continue
        # Accepted: build the dense output of this step.
        for i in range(n):
            r1[i] = x[i]
            r2[i] = x1[i] - x[i]
            r3[i] = h * k1[i] - r2[i]
            r4[i] = r2[i] - h * k7[i] - r3[i]
            r5[i] = h * (
                _D1 * k1[i] + _D3 * k3[i] + _D4 * k4[i] + _D5 * k5[i] + _D6 * k6[i] + _D7 * k7[i]
            )
        t_new = t + h
        t_stop = t_new
        if n_events > 0:
            event_fn(t_new, x1, args, g_new)
            # Locate every sign change in this step; the earliest terminal one ends the run.
            overflow = False
            for j in range(n_events):
                if (g_old[j] < 0.0) != (g_new[j] < 0.0):
                    lo, hi = 0.0, 1.0
                    for _ in range(45):
                        mid = 0.5 * (lo + hi)
                        _dense(mid, r1, r2, r3, r4, r5, xe)
                        event_fn(t + mid * h, xe, args, g_mid)
                        if (g_mid[j] < 0.0) == (g_old[j] < 0.0):
                            lo = mid
                        else:
                            hi = mid
                    t_cross = t + hi * h
                    if n_cross < max_crossings:
                        crossing_t[n_cross] = t_cross
                        crossing_event[n_cross] = j
                        crossing_dir[n_cross] = 1 if g_new[j] >= 0.0 else -1
                        n_cross += 1
                    else:
                        overflow = True
                    if terminal[j] and t_cross < t_stop:
                        t_stop = t_cross
                        status = STATUS_TERMINAL_EVENT
            if overflow:  # a lost crossing would change the outcome: fail, never guess
                status = STATUS_TOO_MANY_CROSSINGS
        # Samples inside (t, t_stop].
        while n_samples < n_max_samples:
            ts = t0 + n_samples * sample_dt
            if ts > t_stop + 1e-12 * sample_dt:
                break
            _dense((ts - t) / h, r1, r2, r3, r4, r5, xe)
            samples[n_samples, :] = xe
            n_samples += 1
        n_acc += 1
        if status == STATUS_TERMINAL_EVENT:
            _dense((t_stop - t) / h, r1, r2, r3, r4, r5, x)
            t = t_stop
            break
        t = t_new
        for i in range(n):
            x[i] = x1[i]
            k1[i] = k7[i]
        if n_events > 0:
            for j in range(n_events):
                g_old[j] = g_new[j]
        fac = _FAC_MAX if err == 0.0 else min(_FAC_MAX, max(_FAC_MIN, _SAFETY * err**-0.2))
        h = min(h * fac, h_max)
    return (
        n_samples,
        samples,
        crossing_t,
        crossing_event,
        crossing_dir,
        n_cross,
        status,
        t,
        x,
        n_acc,
        n_rej,
        n_rhs,
    )


# Compiled without caching: numba cannot cache a function specialised on dispatcher arguments
# across processes (every process misses the cache, and saving an index that already holds such
# an entry fails with "underlying object has vanished"). A model caches its own driver that
# calls this with its right-hand side as a global (simulate.py), which caches the inlined stepper.
dopri5 = numba.njit(_dopri5)


@dataclass(frozen=True)
class IntegrationResult:
    """Outcome of one :func:`integrate` call (SI units)."""

    time_s: np.ndarray
    state: np.ndarray
    crossing_time_s: np.ndarray
    crossing_event: np.ndarray
    crossing_direction: np.ndarray
    status: int
    final_time_s: float
    final_state: np.ndarray
    accepted_steps: int
    rejected_steps: int
    rhs_evaluations: int


def check_settings(
    rtol: float, atol: np.ndarray, t0: float, t_end: float, sample_dt: float
) -> None:
    """Raise ValueError for tolerances or times that cannot give a meaningful integration."""
    if not (np.isfinite(rtol) and 1e-13 <= rtol < 1.0):
        raise ValueError(f"rtol must be in [1e-13, 1), got {rtol}")
    if np.any(np.isnan(atol)) or np.any(atol <= 0.0) or not np.any(np.isfinite(atol)):
        raise ValueError(
            "atol must be positive for every state component (infinite: not controlled) and "
            "finite for at least one"
        )
    if not (np.isfinite(t0) and np.isfinite(t_end) and t_end > t0):
        raise ValueError(f"need finite times with t_end > t0, got t0={t0}, t_end={t_end}")
    if not (np.isfinite(sample_dt) and 0.0 < sample_dt <= t_end - t0):
        raise ValueError(f"sample_dt must be in (0, t_end - t0], got {sample_dt}")


def unpack(raw: tuple, t0: float, sample_dt: float) -> IntegrationResult:
    """Turn the tuple returned by :func:`dopri5` into an :class:`IntegrationResult`."""
    (n_samples, samples, c_t, c_ev, c_dir, n_cross, status, t_f, x_f, n_acc, n_rej, n_rhs) = raw
    # Crossings of one step are recorded per event; put them in time order.
    order = np.argsort(c_t[:n_cross], kind="stable")
    c_t, c_ev, c_dir = c_t[:n_cross][order], c_ev[:n_cross][order], c_dir[:n_cross][order]
    return IntegrationResult(
        time_s=t0 + sample_dt * np.arange(n_samples),
        state=samples[:n_samples].copy(),
        crossing_time_s=c_t[:n_cross].copy(),
        crossing_event=c_ev[:n_cross].copy(),
        crossing_direction=c_dir[:n_cross].copy(),
        status=int(status),
        final_time_s=float(t_f),
        final_state=np.array(x_f),
        accepted_steps=int(n_acc),
        rejected_steps=int(n_rej),
        rhs_evaluations=int(n_rhs),
    )


def integrate(
    rhs,
    event_fn,
    args: tuple,
    t0: float,
    x0: np.ndarray,
    t_end: float,
    *,
    rtol: float,
    atol: np.ndarray,
    sample_dt: float,
    h_max: float,
    h_init: float = 1e-5,
    terminal: np.ndarray | None = None,
    n_events: int = 0,
    max_crossings: int = 64,
    max_steps: int = 10_000_000,
) -> IntegrationResult:
    """Integrate one system with :func:`dopri5`; ValueError on bad settings or solver failure."""
    x0 = np.asarray(x0, dtype=np.float64)
    atol = np.broadcast_to(np.asarray(atol, dtype=np.float64), x0.shape).copy()
    check_settings(rtol, atol, t0, t_end, sample_dt)
    if not np.all(np.isfinite(x0)):
        raise ValueError("initial state contains NaN/Inf")
    if terminal is None:
        terminal = np.zeros(max(n_events, 1), dtype=np.bool_)
    raw = dopri5(
        rhs, event_fn, args, float(t0), x0, float(t_end), float(rtol), atol, float(h_init),
        float(h_max), float(sample_dt), int(n_events), np.asarray(terminal, dtype=np.bool_),
        int(max_crossings), int(max_steps),
    )  # fmt: skip
    result = unpack(raw, t0, sample_dt)
    if result.status not in (STATUS_FINISHED, STATUS_TERMINAL_EVENT):
        raise ValueError(
            f"integration failed at t={result.final_time_s:.6g} s: {STATUS_MESSAGES[result.status]}"
        )
    return result
