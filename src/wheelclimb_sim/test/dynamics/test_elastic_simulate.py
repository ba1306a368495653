"""The elastic-contact model against closed forms (issue 11 items 1, 3, 4, 5, 6).

A wheelset resting on its treads: each wheel carries half the axle load, its overlap from
Hertz (N = E* C' delta_n^1.5, the branch table's C'), each rail deflected by F / k. Small
vertical oscillation on stiff rails: omega = sqrt(k_lin / m), k_lin = sum 1.5 F_z / d + K_z.
Impacts: restitution 1 conserves the rebound speed; Hunt-Crossley's e against an independent
solve of the same one-degree-of-freedom equation. A steady lateral push: the rails' lateral
deflections carry the push, sum k y_r = F.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy import optimize
from scipy.integrate import solve_ivp
from wheelclimb_sim.dynamics import elastic_equations as eq
from wheelclimb_sim.dynamics import elastic_model
from wheelclimb_sim.dynamics import equations_of_motion as eom
from wheelclimb_sim.dynamics import simulate as sim
from wheelclimb_sim.dynamics.excitation import process_b_test, step
from wheelclimb_sim.parameters import load_parameters

RIG = load_parameters("scale_rig")
FULL = load_parameters("full_scale")
# Rails that neither move nor ring in the frequency band of the wheelset on its treads
# (10 kHz against ~110 Hz), no damping anywhere but the contact's own, and friction too small
# for the creep forces to take energy from a bounce (mu N = 4 mN).
STIFF_RAILS = {
    "rail_lateral_stiffness_npm": 1e14,
    "rail_lateral_modal_mass_kg": 1e6,
    "rail_lateral_damping_nspm": 0.0,
    "rail_vertical_stiffness_npm": 1e14,
    "rail_vertical_modal_mass_kg": 1e6,
    "rail_vertical_damping_nspm": 0.0,
    "primary_vertical_damping_nspm": 0.0,
    "contact_restitution": 1.0,
    "friction_coefficient": 1e-4,
}


def rest(params, duration_s=0.05, **changes):
    scenario = sim.Scenario(contact_model="elastic",
        force=step(0.0, target="wheelset"), duration_s=duration_s, process="B",
        initial_lateral_m=0.0, axle_speed="fixed", sample_rate_hz=20000.0, **changes,
    )  # fmt: skip
    return scenario


def free_run(params, scenario, vz0=0.0, dz0=0.0):
    """A run from the static equilibrium with a vertical kick or offset (model internals)."""
    model, args = sim._prepared(scenario, params)
    x0, atol, dt, _ = sim._settings(scenario, params, model, args)
    x0[eq.S_VZ] += vz0
    x0[eq.S_Z] += dz0
    raw = sim._run_elastic(args, x0, scenario.duration_s, scenario.rtol, atol, dt)
    result = sim._result(scenario, model, args, raw, 0.0)
    return result, x0, args


@pytest.mark.parametrize("params", [RIG, FULL], ids=["rig", "full_scale"])
def test_wheelset_at_rest_carries_half_the_axle_load_per_wheel(params):
    run = sim.simulate(rest(params, 0.02), params)
    half = 0.5 * params.axle_load_n
    # Within 2e-5: the primary vertical spring is unloaded at the closed-form centred z, which
    # ignores the rails' sub-micrometre lateral spread (0.7 N of 68 kN at full scale).
    np.testing.assert_allclose(run.vertical_force_n[0], [half, half], rtol=2e-5)
    # Each rail deflected by its wheel's vertical force over its stiffness (F / k).
    rails = run.state[0, [eq.S_ZR0, eq.S_ZR1]]
    expected = -run.vertical_force_n[0] / params.rail_vertical_stiffness_npm
    np.testing.assert_allclose(rails, expected, rtol=1e-6)
    # The overlap is Hertz's for that normal force with the tread's C' (branch table).
    model, _ = sim._prepared(run.scenario, params)
    y_rel = run.state[0, eom.S_Y] - run.state[0, eq.S_YR0]
    tread = model.elastic.branches.evaluate(y_rel, run.state[0, eq.S_ROLL], 0)
    e_star = params.youngs_modulus_pa / (2.0 * (1.0 - params.poisson_ratio**2))
    normal = run.outputs["normal_force_left_tread_n"][0]
    approach = (normal / (e_star * tread.hertz_stiffness_per_pa[0])) ** (2.0 / 3.0)
    overlap = approach / math.cos(tread.contact_angle_rad[0])
    assert run.outputs["overlap_left_tread_m"][0] == pytest.approx(overlap, rel=1e-9)
    # And nothing moves: the equilibrium is the model's (vertical velocity stays ~0).
    assert np.abs(run.state[:, eq.S_VZ]).max() < 1e-6 * overlap / 1e-3


def test_vertical_bounce_frequency_is_sqrt_k_over_m():
    params = dataclasses.replace(RIG, **STIFF_RAILS)
    scenario = rest(params, 0.1)
    run, x0, _ = free_run(params, scenario, dz0=1e-7)  # 1 % of the ~13 um overlap
    overlap = run.outputs["overlap_left_tread_m"][0] - 1e-7
    # dF_z/dd = 1.5 F_z / d per wheel (d the vertical overlap; F_z = N cos delta, delta_n = d
    # cos delta), both wheels, plus the primary vertical spring.
    k_lin = 2.0 * 1.5 * (0.5 * params.axle_load_n) / overlap
    k_lin += params.primary_vertical_stiffness_npm
    expected = math.sqrt(k_lin / params.wheelset_mass_kg)
    z = run.state[:, eq.S_Z] - (x0[eq.S_Z] - 1e-7)
    t = run.time_s
    up = np.flatnonzero((z[:-1] < 0.0) & (z[1:] >= 0.0))
    crossings = t[up] - z[up] * (t[up + 1] - t[up]) / (z[up + 1] - z[up])
    assert crossings.size >= 8
    measured = 2.0 * math.pi / np.mean(np.diff(crossings))
    assert measured == pytest.approx(expected, rel=0.01)


def _bounces(run, params):
    """Vertical velocities at each separation and landing of the wheelset (both treads): the
    sample's velocity carried to the overlap's zero crossing by the flight's deceleration."""
    # Signed overlap (the output is clipped at 0): the rails stand still, y and roll stay 0.
    z = run.state[:, eq.S_Z]
    overlap = z[0] + run.outputs["overlap_left_tread_m"][0] - z
    vz, t = run.state[:, eq.S_VZ], run.time_s
    flight = -params.axle_load_n / params.wheelset_mass_kg  # the load acts as gravity

    def at_crossing(k):  # the crossing lies between samples k and k + 1
        t0 = t[k] + overlap[k] / (overlap[k] - overlap[k + 1]) * (t[k + 1] - t[k])
        inside = k + 1 if overlap[k] > 0.0 else k  # the sample in flight next to the crossing
        return vz[inside] + flight * (t0 - t[inside])

    loaded = overlap > 0.0
    leave = [at_crossing(k) for k in np.flatnonzero(loaded[:-1] & ~loaded[1:])]
    land = [at_crossing(k) for k in np.flatnonzero(~loaded[:-1] & loaded[1:])]
    return np.array(leave), np.array(land)


def test_undamped_impact_conserves_the_rebound_speed():
    params = dataclasses.replace(RIG, **STIFF_RAILS)
    run, _, _ = free_run(params, rest(params, 0.1), vz0=-0.05)
    leave, land = _bounces(run, params)
    assert leave.size >= 2 and land.size >= 2
    # Restitution 1: each landing speed comes back at the next separation (energy conserved).
    np.testing.assert_allclose(leave[1:], -land[: leave.size - 1], rtol=1e-3)


def test_hunt_crossley_restitution_matches_its_one_degree_of_freedom_equation():
    e, v_ref = 0.8, 0.05
    params = dataclasses.replace(
        RIG, **{**STIFF_RAILS, "contact_restitution": e, "contact_restitution_speed_mps": v_ref}
    )
    run, x0, args = free_run(params, rest(params, 0.1), vz0=-0.05)
    leave, land = _bounces(run, params)
    ratio = leave[1] / -land[0]
    # The same impact as one equation: m z'' = 2 F_z(d, d') - F_z0 - K_z (z - z0), with
    # F_z = cos(delta) K (d cos delta)^1.5 (1 + alpha cos(delta) d'), from the landing speed.
    p = args[0]
    tread = sim._prepared(run.scenario, params)[0].elastic.branches.evaluate(0.0, 0.0, 0)
    c = math.cos(tread.contact_angle_rad[0])
    k = p[eq.P_ESTAR] * tread.hertz_stiffness_per_pa[0]
    alpha = p[eq.P_ALPHA]
    m = params.wheelset_mass_kg

    def rhs(_, u):
        d, d_dot = u  # overlap and its rate
        n = k * (max(d, 0.0) * c) ** 1.5 * max(0.0, 1.0 + alpha * c * d_dot) if d > 0 else 0.0
        spring = params.primary_vertical_stiffness_npm * (x0[eq.S_Z] - p[eom.P_Z0] - d)
        return [d_dot, -(2.0 * c * n - params.axle_load_n - spring) / m]

    def separated(_, u):
        return u[0] if u[1] < 0.0 else 1.0

    separated.terminal = True
    reference = solve_ivp(
        rhs, (0.0, 0.05), [1e-12, -land[0]], events=separated, rtol=1e-10, atol=1e-14
    )
    expected = -reference.y_events[0][0][1] / -land[0]
    assert ratio == pytest.approx(expected, rel=0.01)
    # Hunt-Crossley's first-order relation gives e at v_ref; at this landing speed ~e.
    assert ratio == pytest.approx(e, abs=0.05)


def test_steady_lateral_push_is_carried_by_the_rails_springs():
    force = -15.0  # toward the right rail, below the quasisteady limit at 0 deg (~26 N)
    scenario = sim.Scenario(contact_model="elastic",
        force=step(force, target="wheelset", time_constant_s=0.05), duration_s=1.5, process="B",
        sample_rate_hz=1000.0,
    )  # fmt: skip
    run = sim.simulate(scenario, RIG)
    assert run.outcome.outcome == "nonderailment"
    rails = run.state[-1, [eq.S_YR0, eq.S_YR1]]
    assert RIG.rail_lateral_stiffness_npm * rails.sum() == pytest.approx(force, rel=0.01)
    # Each rail: its own wheel's lateral force (REP-103 -F_y,i) over k.
    wheel_y = np.array([-1.0, 1.0]) * run.lateral_force_n[-1]  # F_y of each wheel, REP-103
    np.testing.assert_allclose(
        RIG.rail_lateral_stiffness_npm * rails, -wheel_y, rtol=0.01, atol=0.01 * abs(force)
    )


def test_rig_stop_holds_the_wheelset_until_the_actuator_pushes():
    # B.5: before the pulse the wheelset rests at its start offset near the left rail; a yaw
    # that steers it further left (-3 deg for the right wheel) only presses it onto the stop,
    # by the creep force over the stop's stiffness (at most mu F_z0 = 13 N / 1e6 N/m = 13 um).
    test = process_b_test(RIG, 0.0, 0.1)
    scenario = sim.Scenario(contact_model="elastic",
        force=test.force, duration_s=0.5, process="B", angle_of_attack_rad=math.radians(-3.0),
        sample_rate_hz=1000.0,
    )  # fmt: skip
    offset = RIG.initial_lateral_offset_m
    held = sim.simulate(scenario, RIG)
    assert held.lateral_displacement_m.max() <= offset + 2e-5  # 13 um + the first overshoot
    assert held.outputs["stop_force_n"].min() < -1.0  # pushing toward the right rail
    free = sim.simulate(scenario, dataclasses.replace(RIG, hold_stop_stiffness_npm=0.0))
    assert free.lateral_displacement_m.max() > offset + 3e-4


def test_rigid_and_elastic_runs_agree_before_flange_contact():
    # Same scenario, the model named: before any flange contact (a 20 N pulse) both contacts
    # give about the same lateral motion (the treads' geometry is the same profiles'; the
    # elastic model's lateral load at the gimbal's roll axis changes little on the treads).
    test = process_b_test(RIG, 20.0, 0.1)
    base = sim.Scenario(
        contact_model="elastic",
        force=test.force,
        duration_s=0.4,
        process="B",
        sample_rate_hz=1000.0,
    )
    elastic = sim.simulate(base, RIG)
    rigid = sim.simulate(dataclasses.replace(base, contact_model="rigid"), RIG)
    assert elastic.state.shape[1] == eq.N_STATE and rigid.state.shape[1] == eom.N_STATE
    y, y_rigid = elastic.lateral_displacement_m, rigid.lateral_displacement_m
    assert np.abs(y - y_rigid).max() < 0.05 * np.ptp(y_rigid)


_RIG_IMPACT = (
    "with the linkage's lateral forces at the gimbal's roll axis (App. B, lateral_load_height_m)"
    " the creep-driven flange impact at +3 deg (51 mm/s) ends 50 um past the 75 deg face's end"
    " at the default table steps and 49 um at half steps (marginal; 18 Dec 2026, a2ce3af's"
    " default; 6650119: unchanged); with them at the axle it stopped 59 um short"
    " (docs/validation.md, No force, no derailment)"
)


@pytest.mark.parametrize(
    ("params", "angle"),
    [
        pytest.param(RIG, 3.0, marks=pytest.mark.xfail(strict=True, reason=_RIG_IMPACT)),
        (RIG, -3.0),
        (FULL, 3.0),
        (FULL, -3.0),
    ],
    ids=["rig+3", "rig-3", "full_scale+3", "full_scale-3"],
)
def test_no_force_no_derailment_with_the_yaw_locked(params, angle):
    # Issue 11 "No force, no derailment": yaw locked at +-3 deg, no applied force, straight
    # track: the quasisteady limits there are above zero, so no 2 s run may pass the flange's
    # maximum-angle point. +3 deg steers the climbing wheel into its rail: it does reach it.
    scenario = sim.Scenario(
        contact_model="elastic",
        force=step(0.0, target="wheelset"),
        duration_s=2.0,
        process="B",
        angle_of_attack_rad=math.radians(angle),
        sample_rate_hz=500.0,
    )
    run = sim.simulate(scenario, params)
    assert math.isnan(run.outcome.max_angle_passed_s), run.outcome
    if angle > 0.0:
        assert run.outcome.outcome == "nonderailment"


def test_outcomes_on_the_resolved_flange():
    # Issue 11 item 6, in the middle of their bands (validate_dynamics.py map): at 0 deg a 60 N
    # pulse held 0.1 s is a nonderailment (flange contact that never passes the maximum-angle
    # point), at +3 deg 40 N held 0.1 s a complete derailment, with its events in order: flange
    # contact, past the maximum-angle point, the tip or the stop displacement.
    test = process_b_test(RIG, 60.0, 0.1)
    base = sim.Scenario(
        contact_model="elastic",
        force=test.force,
        duration_s=1.0,
        process="B",
        sample_rate_hz=2000.0,
    )
    safe = sim.simulate(base, RIG)
    assert safe.outcome.outcome == "nonderailment"
    touching = safe.outputs["normal_force_right_flange_n"] > 0.0
    model, _ = sim._prepared(base, RIG)
    face_end = model.elastic.branches.flange_max_angle_wheel_y_m
    assert touching.any()
    assert safe.outputs["flange_wheel_y_right_m"][touching].min() > face_end
    derailing = sim.simulate(
        dataclasses.replace(
            base, force=process_b_test(RIG, 40.0, 0.1).force, angle_of_attack_rad=math.radians(3)
        ),
        RIG,
    )
    o = derailing.outcome
    assert o.outcome == "complete" and o.climbing_side == "right"
    assert o.flange_contact_s < o.max_angle_passed_s < o.derailment_s
    assert derailing.final_time_s == pytest.approx(o.derailment_s, abs=1e-9)


def test_static_equilibrium_is_judged_by_its_residual(monkeypatch):
    # Powell's hybrid method can stop short of its xtol ("not making good progress") at a root it
    # already holds to rounding (the rig at half table steps: residual 1e-14): the start is
    # accepted on its residual (< 1e-8 of the axle load) whatever the solver's flag; a point
    # that is no equilibrium (the solver's guess returned as it is) is refused.
    scenario = rest(RIG, 0.01)
    reference = sim.run_inputs(scenario, RIG)[1]

    def flagged(*a, **kw):
        solution = optimize.root(*a, **kw)
        solution.success = False
        return solution

    monkeypatch.setattr(elastic_model, "root", flagged)
    np.testing.assert_allclose(sim.run_inputs(scenario, RIG)[1], reference, atol=1e-12)

    def stuck(fun, guess, **kw):
        return optimize.OptimizeResult(x=guess, success=False, message="stuck")

    monkeypatch.setattr(elastic_model, "root", stuck)
    with pytest.raises(ValueError, match="no static equilibrium"):
        sim.run_inputs(scenario, RIG)


def test_the_suspension_stretches_at_the_lateral_load_height():
    # eq docstring: F_sy = K_y (y_t - y + h_s phi) + B_y (y_t_dot - y_dot + h_s phi_dot), the
    # spring at the rig's gimbal roll axis (h_s = -r0) moving with the wheelset's point there,
    # so that its roll moment -h_s F_sy and its lateral force come from one potential. Closed
    # form to rounding (1e-9 relative).
    scenario = sim.Scenario(contact_model="elastic", force=step(0.0), duration_s=0.1, process="B")
    args, x0 = sim.run_inputs(scenario, RIG)
    h_s = RIG.lateral_load_height_m
    assert h_s < 0.0

    def suspension_force(changes):
        x = x0.copy()
        for index, value in changes.items():
            x[index] += value
        outputs, _ = eq.sampled_outputs(np.zeros(1), x[None, :], args)
        return outputs[0, eom.O_FSY]

    base = suspension_force({})
    roll, roll_rate = 1e-3, 0.1
    by_roll = suspension_force({eq.S_ROLL: roll}) - base
    by_rate = suspension_force({eq.S_VROLL: roll_rate}) - base
    assert by_roll == pytest.approx(RIG.primary_lateral_stiffness_npm * h_s * roll, rel=1e-9)
    assert by_rate == pytest.approx(RIG.primary_lateral_damping_nspm * h_s * roll_rate, rel=1e-9)
