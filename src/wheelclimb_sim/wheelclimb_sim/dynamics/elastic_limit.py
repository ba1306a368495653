"""The elastic model's own quasisteady limit: its static equilibria under a growing lateral force.

Process A (report 2.1) asks for the largest lateral force on the wheelset that a steady rolling
equilibrium sustains. :mod:`wheelclimb_sim.quasisteady` answers it with the report's balance, eqs
(2.1)-(2.3): the climbing tread lifted, the lateral force at the contacts' level, the vertical load
fixed at the centre. This module answers it for the elastic dynamic model itself
(``elastic_equations.evaluate``, the same right-hand side as :func:`simulate.simulate`): at rest in
every velocity but the axle's, the lateral, vertical, roll, axle-spin, truck and rail balances are
solved for y, Omega, y_t, z, phi and the rails' deflections, and the force F is followed by
pseudo-arclength continuation (Keller) until it passes its largest value, the fold (located, as a
derailment on the equilibria is, on the step that passes it by bisection along the arclength: to
dF/ds = 0). Both wheels' tread and flange branches carry load as they do in a run; the lateral force
acts at ``lateral_load_height_m``; the vertical load and roll restraint are the primary suspension's
(eq 3.28). Beyond the fold no equilibrium exists and a slow ramp departs: by climbing the flange
(the climbing tread unloaded) or by tipping about the climbing rail (the other wheel unloaded).
docs/quasisteady.md, "The limit of the elastic model's own balance".
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from wheelclimb_sim.contact.branches import builtin_branches
from wheelclimb_sim.dynamics import elastic_equations as eq
from wheelclimb_sim.dynamics import equations_of_motion as eom
from wheelclimb_sim.dynamics.excitation import ramp
from wheelclimb_sim.dynamics.outcomes import EVENT_DERAIL_LEFT, EVENT_MAX_ANGLE_LEFT
from wheelclimb_sim.dynamics.simulate import Scenario, run_inputs, simulate
from wheelclimb_sim.parameters import ParameterSet

# Unknowns (positions; every velocity is zero) and the balance that fixes each.
_FREE = (
    eom.S_Y, eom.S_OMEGA, eom.S_YT, eq.S_Z, eq.S_ROLL, eq.S_YR0, eq.S_YR1, eq.S_ZR0, eq.S_ZR1,
)  # fmt: skip
_BALANCE = (
    eom.S_VY, eom.S_OMEGA, eom.S_VYT, eq.S_VZ, eq.S_VROLL, eq.S_VYR0, eq.S_VYR1, eq.S_VZR0,
    eq.S_VZR1,
)  # fmt: skip
RESIDUAL_TOL = 1e-10  # balances in units of the axle load
MAX_NEWTON = 12
MAX_STEPS = 4000
MIN_STEP = 1e-9  # the smallest continuation step, a fraction of ``max_step``
BISECTIONS = 30  # the limit located on its step to 2^-30 of the step
FD_STEP = 1e-7  # forward-difference step of the Jacobian, scaled units
SETTLE_S = 2.0  # a yawed wheelset's run without force before the path starts (rig: ~0.3 s)
_VELOCITIES = (
    eom.S_VY, eom.S_PSIDOT, eom.S_VYT, eq.S_VZ, eq.S_VROLL, eq.S_VYR0, eq.S_VYR1, eq.S_VZR0,
    eq.S_VZR1,
)  # fmt: skip
# With a series lateral compliance (wheel_lateral_stiffness_npm > 0) the treads' deflections are
# unknowns too, fixed by the treads' lateral balances.
_TREAD_FREE = (eq.S_U0, eq.S_U1)
_TREAD_BALANCE = (eq.S_VU0, eq.S_VU1)
_TREAD_VELOCITIES = (eq.S_VU0, eq.S_VU1)
UNLOADED_FRACTION = 1e-3  # a contact below 0.1 % of the axle load counts as unloaded


@dataclass(frozen=True)
class ElasticLimit:
    """The limit of the static equilibria and the path that leads to it.

    ``load_factor`` is |F| / F_z0 at the limit: the fold (``end`` "fold": no equilibrium at a
    larger force) or where the equilibria reach the outcome's derailment (``end`` "derailed":
    the flange tip or the stop displacement, outcomes.py), whichever comes first. ``axle_lv``
    and ``wheel_lv`` are the contact forces' L/V there (eqs 2.4, 2.5; L toward the track centre,
    the climbing wheel's for the wheel). ``mode`` says which contact had unloaded there:
    "climb" (the climbing wheel's tread: the report's two-point contact, eq 2.3), "tip" (the
    other wheel: the wheelset pivots about the climbing rail), "none".
    ``wheel_lift_load_factor`` is where the other wheel first unloads (NaN: never; located
    on its step as the limit is). Path arrays are per equilibrium, in order of the
    arclength, the last one the limit; ``normal_force_n`` has one row per equilibrium and the
    columns left tread, left flange, right tread, right flange.
    """

    load_factor: float
    axle_lv: float
    wheel_lv: float
    mode: str
    end: str
    wheel_lift_load_factor: float
    passed_max_angle: bool
    applied_force_n: np.ndarray
    lateral_m: np.ndarray
    roll_rad: np.ndarray
    normal_force_n: np.ndarray
    axle_lv_path: np.ndarray
    wheel_lv_path: np.ndarray


def _far_wheel_unloaded(normal_n: np.ndarray, side: int, loaded_n: float) -> float:
    """>= 0 when both contacts of the wheel that does not climb carry under ``loaded_n``
    (``normal_n``: left tread, left flange, right tread, right flange)."""
    other = 2 * (1 - side)
    return loaded_n - max(normal_n[other], normal_n[other + 1])


class _NotFiniteError(ValueError):
    """The right-hand side is not finite at the state (elastic_equations.evaluate: a state that
    is not finite, as a diverged Newton iterate; the contact tables clamp at their edges)."""


class _Balance:
    """The static residual of the elastic right-hand side at a lateral force, scaled."""

    def __init__(self, args: tuple, x0: np.ndarray, params: ParameterSet, side: int) -> None:
        self.p = args[0]
        self.args = args
        self.x = x0.copy()
        self.toward = 1.0 - 2.0 * side  # the climbing rail's direction in y (right: -1)
        self.side = side
        self.fz0 = params.axle_load_n
        self.loaded_n = UNLOADED_FRACTION * self.fz0  # a contact carrying less is unloaded
        p = self.p
        length = 0.05 * params.stop_lateral_displacement_m  # 1 mm full scale, 0.2 mm rig
        half_gauge = 0.5 * builtin_branches(params.profile_pair).pair.gauge_m
        tread = params.wheel_lateral_stiffness_npm > 0.0
        self.free = list(_FREE + (_TREAD_FREE if tread else ()))
        self.balance = list(_BALANCE + (_TREAD_BALANCE if tread else ()))
        self.scales = np.array(
            [length, 1e-3 * x0[eom.S_OMEGA], length, length, length / half_gauge]
            + [length] * (4 + (2 if tread else 0))
        )
        omega_lever = p[eom.P_V] / x0[eom.S_OMEGA]  # the rolling radius
        self.weights = (
            np.array(
                [p[eom.P_MASS], p[eom.P_IYY] / omega_lever, p[eom.P_TRUCK_MASS], p[eom.P_MASS],
                 p[eom.P_IXX] / half_gauge, p[eq.P_RAIL_MY], p[eq.P_RAIL_MY], p[eq.P_RAIL_MZ],
                 p[eq.P_RAIL_MZ]] + ([p[eq.P_WHEEL_M]] * 2 if tread else [])
            )
            / self.fz0
        )  # fmt: skip
        self.origin = x0[self.free].copy()
        self.dxdt = np.empty(eq.N_STATE)
        self.out = np.empty(eq.N_OUTPUTS)

    def state(self, w: np.ndarray) -> np.ndarray:
        self.x[self.free] = self.origin + w[:-1] * self.scales
        self.p[eom.P_FORCE_BASE] = self.toward * w[-1] * self.fz0
        return self.x

    def residual(self, w: np.ndarray) -> np.ndarray:
        eq.evaluate(0.0, self.state(w), self.args, self.dxdt, self.out)
        if not np.all(np.isfinite(self.dxdt)):
            raise _NotFiniteError("the static balance is not finite at the state")
        return self.weights * self.dxdt[self.balance]

    def jacobian(self, w: np.ndarray, g: np.ndarray) -> np.ndarray:
        jac = np.empty((g.size, w.size))
        for k in range(w.size):
            shifted = w.copy()
            shifted[k] += FD_STEP
            jac[:, k] = (self.residual(shifted) - g) / FD_STEP
        return jac

    def far_wheel_unloaded(self, w: np.ndarray) -> float:
        """>= 0 when both contacts of the wheel that does not climb are unloaded."""
        return _far_wheel_unloaded(self.observe(w)[0], self.side, self.loaded_n)

    def observe(self, w: np.ndarray) -> tuple[np.ndarray, float, float, bool, float]:
        """Branch normal forces, axle and climbing-wheel L/V, past the maximum-angle point, the
        derailment event's value (outcomes.py: > 0 past the flange tip or the stop)."""
        self.residual(w)
        out = self.out
        climbing = self.side
        lateral = np.array([out[eom.O_L0], out[eom.O_L0 + 1]])  # toward the track centre
        vertical = np.array([out[eom.O_V0], out[eom.O_V0 + 1]])
        net = lateral[climbing] - lateral[1 - climbing]  # as RunResult.axle_lv
        normal = out[eq.O_NB : eq.O_NB + 4].copy()
        events = self.args[1][2, eq.M_EVENTS :]
        return (
            normal,
            float(net / vertical.sum()),
            float(lateral[climbing] / vertical[climbing]),
            bool(events[EVENT_MAX_ANGLE_LEFT + climbing] > 0.0),
            float(events[EVENT_DERAIL_LEFT + climbing]),
        )


def _newton(balance: _Balance, w: np.ndarray, extra) -> tuple[np.ndarray, bool]:
    """Newton on the balance and one extra scalar equation ``extra(w) -> (value, gradient)``."""
    for _ in range(MAX_NEWTON):
        g = balance.residual(w)
        e, grad = extra(w)
        if np.max(np.abs(g)) < RESIDUAL_TOL and abs(e) < RESIDUAL_TOL:
            return w, True
        jac = np.vstack([balance.jacobian(w, g), grad])
        try:
            step = np.linalg.solve(jac, -np.append(g, e))
        except np.linalg.LinAlgError:
            return w, False
        w = w + step
    g = balance.residual(w)
    return w, bool(np.max(np.abs(g)) < RESIDUAL_TOL)


def _corrected(balance: _Balance, w: np.ndarray, tangent: np.ndarray, ds: float):
    """Keller's step: the predictor ``w + ds tangent`` corrected by Newton on the balance and
    the arclength equation. The equilibrium and "", or None and why not."""
    predicted = w + ds * tangent
    try:
        w_new, ok = _newton(balance, predicted, lambda v: (tangent @ (v - predicted), tangent))
    except _NotFiniteError:
        return None, "the right-hand side is not finite there"
    return (w_new, "") if ok else (None, "Newton does not converge")


def _crossings_on_step(balance: _Balance, w, tangent, ds, w_new, after, lift: bool) -> dict | None:
    """What the step from w to w_new (tangent there: after) passed, each as (arclength on the
    step, equilibrium there): the limits "derailed" (the outcome's derailment: flange tip or
    stop displacement) and "fold" (the force past its largest, the climbing flange loaded);
    with ``lift``, "lift" where the far wheel unloads. None when one cannot be located."""
    seen = balance.observe(w_new)
    flange = seen[0][2 * balance.side + 1]
    crossed = {}
    if lift and balance.far_wheel_unloaded(w_new) >= 0.0:
        crossed["lift"] = _crossing(balance, w, tangent, ds, w_new, balance.far_wheel_unloaded)
    if seen[4] > 0.0:
        crossed["derailed"] = _crossing(
            balance, w, tangent, ds, w_new, lambda v: balance.observe(v)[4]
        )
    if after[-1] < 0.0 and w_new[-1] > 0.0 and flange > balance.loaded_n:
        crossed["fold"] = _crossing(
            balance, w, tangent, ds, w_new, lambda v: -_tangent(balance, v, tangent)[-1]
        )
    return None if None in crossed.values() else crossed


def _crossing(balance: _Balance, w, tangent, ds: float, found, value) -> tuple | None:
    """Where ``value`` (< 0 at w, >= 0 at the step's end ``found``) crosses zero on the step
    from w: the arclength on the step and the equilibrium there, by bisection along the
    arclength (each trial corrected onto the equilibria as a step is), so that the limit does
    not depend on the continuation step. Without a sign change at w, the equilibrium nearest w;
    None when a trial does not converge."""
    lo, hi = 0.0, ds
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        trial, _ = _corrected(balance, w, tangent, mid)
        if trial is None:
            return None
        if value(trial) >= 0.0:
            hi, found = mid, trial
        else:
            lo = mid
    return hi, found


def _tangent(balance: _Balance, w: np.ndarray, previous: np.ndarray) -> np.ndarray:
    jac = balance.jacobian(w, balance.residual(w))
    tangent = np.linalg.solve(np.vstack([jac, previous]), np.append(np.zeros(jac.shape[0]), 1.0))
    return tangent / np.linalg.norm(tangent)


def elastic_limit(
    params: ParameterSet,
    angle_of_attack_rad: float = 0.0,
    climbing_side: str = "right",
    contact_step_scale: float = 1.0,
    max_step: float = 0.2,
) -> ElasticLimit:
    """The elastic model's quasisteady limit (the fold of its static equilibria) at an angle of
    attack, yaw locked (Process B's settings of a slow ramp on the wheelset from the centre).

    At zero yaw the path starts at the centre toward the climbing rail (the centred equilibrium
    may be unstable: the spin creep's negative lateral stiffness). A yawed wheelset's lateral
    creep takes it to a flange (on the rig at -3 deg it stays on the treads), so it is first
    let settle for ``SETTLE_S`` in a run without force (checked: ``_settled``), and the path
    starts from there toward larger force. A step whose Newton fails or meets a right-hand side
    that is not finite is halved. Raises ValueError when the equilibria end before a limit (no
    step down to ``MIN_STEP`` succeeds, or the actuator's largest force is reached first).
    """
    if not max_step > 0.0:  # also NaN
        raise ValueError(f"max_step must be a positive arclength step, got {max_step!r}")
    scenario = Scenario(
        force=ramp(0.0, target="wheelset"), duration_s=1.0, process="B",
        angle_of_attack_rad=angle_of_attack_rad, climbing_side=climbing_side,
        initial_lateral_m=0.0, contact_model="elastic", contact_step_scale=contact_step_scale,
    )  # fmt: skip
    args, x0 = run_inputs(scenario, params)
    if angle_of_attack_rad != 0.0:
        x0 = _settled(scenario, params)
    args = (args[0].copy(), args[1].copy(), *args[2:])
    side = 1 if climbing_side == "right" else 0
    balance = _Balance(args, x0, params, side)
    n = len(balance.free) + 1
    w = np.zeros(n)
    fixed = np.zeros(n)
    fixed[-1] = 1.0
    w, ok = _newton(balance, w, lambda v: (v[-1], fixed))
    if not ok:
        raise ValueError("no static equilibrium of the elastic model without lateral force")
    toward = np.zeros(n)
    if angle_of_attack_rad == 0.0:
        toward[0] = balance.toward  # toward the climbing rail (the centre may be unstable)
    else:
        toward[-1] = 1.0
    tangent = _tangent(balance, w, toward)
    points, observed = [w], [balance.observe(w)]
    ds = 0.02 * max_step
    largest = params.actuator_max_force_n / params.axle_load_n
    lift = math.nan  # where the far wheel unloads
    for _ in range(MAX_STEPS):
        w_new, failure = _corrected(balance, w, tangent, ds)
        if w_new is not None:
            after = _tangent(balance, w_new, tangent)
            crossed = _crossings_on_step(balance, w, tangent, ds, w_new, after, math.isnan(lift))
            if crossed is None:
                w_new, failure = None, "a limit on the step cannot be located"
        if w_new is None:  # halve the step, down to MIN_STEP
            ds *= 0.5
            if ds < MIN_STEP * max_step:
                raise ValueError(
                    f"the continuation of the static equilibria stalls at F / F_z0 {w[-1]:.4g} "
                    f"(y {balance.state(w)[eom.S_Y]:.4g} m): {failure} down to a step of {ds:.1e}"
                )
            continue
        lifts = crossed.pop("lift", None)
        end = min(crossed, key=lambda e: crossed[e][0], default="")  # the first limit on the step
        if lifts is not None and (not end or lifts[0] <= crossed[end][0]):
            lift = float(lifts[1][-1])
        if end:  # ends the path
            points.append(crossed[end][1])
            observed.append(balance.observe(points[-1]))
            break
        w, tangent = w_new, after
        points.append(w)
        observed.append(balance.observe(w))
        if w[-1] > largest:
            raise ValueError(f"no fold below the actuator's largest force ({largest:.3g} F_z0)")
        ds = min(1.5 * ds, max_step)
    else:
        raise ValueError(f"no fold within {MAX_STEPS} continuation steps")
    return _result(np.array(points), observed, end, lift, balance, params)


def _settled(scenario: Scenario, params: ParameterSet) -> np.ndarray:
    """The state a yawed wheelset reaches in ``SETTLE_S`` without force, velocities zeroed.
    ValueError when that run derails, ends past the maximum-angle point or off the flange it
    touched (still bouncing): it gives no equilibrium to start the path from."""
    run = simulate(dataclasses.replace(scenario, duration_s=SETTLE_S), params)
    o = run.outcome
    flange = max(run.outputs[f"normal_force_{side}_flange_n"][-1] for side in ("left", "right"))
    why = ""
    if o.outcome == "complete":
        why = f"derails at {o.derailment_s:.3f} s"
    elif o.outcome == "undecided":
        why = f"climbs past the maximum-angle point at {o.max_angle_passed_s:.3f} s"
    elif math.isfinite(o.flange_contact_s) and flange < UNLOADED_FRACTION * params.axle_load_n:
        why = f"ends off the flange it touched at {o.flange_contact_s:.3f} s (still bouncing)"
    if why:
        raise ValueError(f"the {SETTLE_S:g} s settle run without force {why}: no equilibrium to "
                         "start the path from")  # fmt: skip
    x0 = run.state[-1].copy()
    x0[list(_VELOCITIES + _TREAD_VELOCITIES)] = 0.0
    return x0


def _result(points, observed: list, end: str, lift: float, balance, params) -> ElasticLimit:
    factor = points[:, -1]
    normal = np.array([o[0] for o in observed])
    axle = np.array([o[1] for o in observed])
    wheel = np.array([o[2] for o in observed])
    if _far_wheel_unloaded(normal[-1], balance.side, balance.loaded_n) >= 0.0:  # at the limit
        mode = "tip"
    elif normal[-1, 2 * balance.side] < balance.loaded_n:
        mode = "climb"
    else:
        mode = "none"
    states = [balance.state(w).copy() for w in points]
    return ElasticLimit(
        load_factor=float(factor[-1]),
        axle_lv=float(axle[-1]),
        wheel_lv=float(wheel[-1]),
        mode=mode,
        end=end,
        wheel_lift_load_factor=lift,
        passed_max_angle=bool(observed[-1][3]),
        applied_force_n=factor * params.axle_load_n,
        lateral_m=np.array([x[eom.S_Y] for x in states]),
        roll_rad=np.array([x[eq.S_ROLL] for x in states]),
        normal_force_n=normal,
        axle_lv_path=axle,
        wheel_lv_path=wheel,
    )


def ramp_departure_index(run) -> int:
    """Sample where a slow ramp's run (a RunResult) leaves its equilibria: the largest net
    lateral contact force toward the climbing rail before the derailment event (past a fold
    the force the contacts carry falls as the wheelset accelerates away; on equilibria that
    reach the derailment, the last sample before it). ValueError for a run that never derails:
    it has not left them."""
    if not math.isfinite(run.outcome.derailment_s):
        raise ValueError(f"the run never derails ({run.outcome.outcome}): no departure to find")
    lateral = run.lateral_force_n
    climbing = run.climbing_index
    net = lateral[:, climbing] - lateral[:, 1 - climbing]
    before = run.time_s < run.outcome.derailment_s
    return int(np.argmax(np.where(before, net, -np.inf)))
