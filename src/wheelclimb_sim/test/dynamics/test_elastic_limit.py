"""The elastic model's own quasisteady limit (dynamics/elastic_limit.py) against closed forms, the
report's balance and slow ramps of the same model (docs/validation.md, "Quasi-static")."""

from __future__ import annotations

import dataclasses
import math
import types

import numpy as np
import pytest
from wheelclimb_sim.contact.branches import builtin_branches
from wheelclimb_sim.dynamics import elastic_equations as eq
from wheelclimb_sim.dynamics import elastic_limit as elastic_limit_module
from wheelclimb_sim.dynamics import equations_of_motion as eom
from wheelclimb_sim.dynamics import simulate as sim
from wheelclimb_sim.dynamics.elastic_limit import elastic_limit, ramp_departure_index
from wheelclimb_sim.dynamics.excitation import ramp
from wheelclimb_sim.parameters import load_parameters

from wheelclimb_sim import quasisteady

RIG = load_parameters("scale_rig")
FULL = load_parameters("full_scale")


@pytest.fixture(scope="module")
def rig_limit():
    return elastic_limit(RIG)


def test_the_path_starts_centred_with_equal_treads(rig_limit) -> None:
    # Symmetric pair, zero yaw, no force: both treads carry the same load, no flange (closed
    # form; the Newton residual is 1e-10 of the axle load).
    first = rig_limit.normal_force_n[0]
    assert abs(rig_limit.applied_force_n[0]) < 1e-9 * RIG.axle_load_n
    assert abs(rig_limit.lateral_m[0]) < 1e-9
    assert first[0] == pytest.approx(first[2], rel=1e-6)
    assert first[1] == 0.0 and first[3] == 0.0


def test_rig_climbs_at_the_limit_of_the_reports_balance(rig_limit) -> None:
    # With the lateral force at the gimbal's roll axis (App. B: colinear with the contact
    # points), the wheelset climbs as eq (2.3) assumes: the climbing tread unloads, the other
    # wheel keeps its load, and the fold lies within 5 % (the tolerance) of the report's
    # balance on the same branches (quasisteady.py, eta = 0). What remains (3 % axle) is the
    # flange's lateral force acting below the roll axis and the suspension's vertical spring.
    assert rig_limit.end == "fold" and rig_limit.mode == "climb"
    assert math.isnan(rig_limit.wheel_lift_load_factor)
    report = quasisteady.derailment_limit(quasisteady.model_from_parameters(RIG, "elastic"), 0.0)
    assert rig_limit.axle_lv == pytest.approx(float(report.axle_lv_limit[0]), rel=0.05)
    assert rig_limit.wheel_lv == pytest.approx(float(report.wheel_lv_limit[0]), rel=0.05)


def test_a_force_at_the_axle_tips_the_free_wheelset() -> None:
    # The frictionless roll balance about the axle: the flange's lateral force, one rolling
    # radius r below the axle, loads the climbing tread, so the other wheel unloads first and
    # the wheelset tips about the climbing rail. It lifts where F r ~ F_z0 L (L the tread
    # contact's lever): at most that, and at least 10 % below it, since the climbing wheel's
    # load moves onto its flange contact, inside and below the tread's (branch tables).
    params = dataclasses.replace(RIG, lateral_load_height_m=0.0)
    limit = elastic_limit(params)
    assert limit.mode == "tip" and limit.end == "derailed"
    tread = builtin_branches(params.profile_pair).evaluate(0.0, 0.0, 0)
    overturning = float(tread.contact_lateral_m[0] / -tread.contact_vertical_m[0])
    assert 0.9 * overturning < limit.wheel_lift_load_factor < overturning
    assert limit.load_factor > limit.wheel_lift_load_factor


def test_the_derailed_limit_does_not_depend_on_the_continuation_step() -> None:
    # Full scale tips to the 20 mm stop. The limit is located on the path where the stop is
    # reached, so five times coarser steps (max_step 1 against the default 0.2) give the same
    # force, L/V and mode to 1e-5 (the located point is within 2^-30 of a step of the stop,
    # and the path's equilibria are the same curve: Newton residual 1e-10 F_z0). The L/V of the
    # equilibrium after the crossing moved by 0.15 % between these steps.
    fine, coarse = elastic_limit(FULL), elastic_limit(FULL, max_step=1.0)
    assert fine.end == coarse.end == "derailed" and fine.mode == coarse.mode == "tip"
    assert coarse.load_factor == pytest.approx(fine.load_factor, rel=1e-5)
    assert coarse.axle_lv == pytest.approx(fine.axle_lv, rel=1e-5)
    assert coarse.wheel_lv == pytest.approx(fine.wheel_lv, rel=1e-5)
    assert abs(fine.lateral_m[-1]) == pytest.approx(FULL.stop_lateral_displacement_m, rel=1e-5)


def test_the_far_wheel_lift_does_not_depend_on_the_continuation_step() -> None:
    # Full scale with a journal-spring K_phi tips: the far (left) wheel unloads on the way to
    # the stop. Its lift is located on its step as the limit is, so max_step 1 and 0.2 agree
    # to 1e-5 (before, the first lifted equilibrium: 1.5888 and 1.5569 F_z0), and it divides
    # the path: the far wheel carries more than 0.1 % of the axle load (UNLOADED_FRACTION) at
    # every equilibrium below it and less at every one above.
    params = dataclasses.replace(FULL, primary_roll_stiffness_nmprad=2e6)
    fine, coarse = elastic_limit(params), elastic_limit(params, max_step=1.0)
    lift = fine.wheel_lift_load_factor
    assert coarse.wheel_lift_load_factor == pytest.approx(lift, rel=1e-5)
    far = fine.normal_force_n[:, :2].max(axis=1) / params.axle_load_n
    factor = fine.applied_force_n / params.axle_load_n
    assert np.all(far[factor < lift] > 1e-3) and np.all(far[factor > lift] < 1e-3)
    assert lift < fine.load_factor


@pytest.fixture(scope="module")
def rig_limit_at_3_deg():
    return elastic_limit(RIG, math.radians(3.0))


@pytest.mark.parametrize("max_step", [1.0, 5.0, 300.0])
def test_the_fold_does_not_depend_on_the_continuation_step(rig_limit_at_3_deg, max_step) -> None:
    # The rig at +3 deg climbs to a fold in 40 default steps (max_step 0.2). The fold is located
    # on the step that passes it, where dF/ds = 0, so coarser steps give the same force and L/V
    # to 1e-5 (within 2^-30 of the step, on the same curve of equilibria), and it is the largest
    # force on the path. The parabola through the three largest points put it 1.1 % (max_step
    # 1: its vertex extrapolated past its points) and 2.2 % (5: nearly flat) too high, and
    # failed on a path of two points (300).
    fine = rig_limit_at_3_deg
    coarse = elastic_limit(RIG, math.radians(3.0), max_step=max_step)
    assert fine.end == coarse.end == "fold" and fine.mode == coarse.mode == "climb"
    assert coarse.load_factor == pytest.approx(fine.load_factor, rel=1e-5)
    assert coarse.axle_lv == pytest.approx(fine.axle_lv, rel=1e-5)
    assert coarse.wheel_lv == pytest.approx(fine.wheel_lv, rel=1e-5)
    largest = coarse.applied_force_n.max() / RIG.axle_load_n
    assert coarse.load_factor == pytest.approx(largest, rel=1e-12)


@pytest.mark.parametrize(("params", "rate"), [(FULL, 1.0e5), (RIG, 3.0)], ids=["full_scale", "rig"])
def test_slow_ramp_derails_at_the_limit_of_its_own_balance(params, rate: float) -> None:
    # Issue 11 "Quasi-static": a slow ramp derails at the quasisteady limit of the same contact
    # within 5 % (the tolerance), force and L/V. Full scale tips (force at the journals,
    # the printed K_phi); the rig climbs. The rig's faster 30 N/s ramp is 8 % above in force:
    # the climb's lateral creep resists its speed (docs/validation.md).
    limit = elastic_limit(params)
    run = sim.simulate(
        sim.Scenario(
            force=ramp(-rate, target="wheelset"),
            duration_s=0.99 * params.actuator_max_force_n / rate,
            process="B",
            initial_lateral_m=0.0,
            sample_rate_hz=1000.0,
            contact_model="elastic",
        ),
        params,
    )
    assert run.outcome.outcome == "complete"
    k = ramp_departure_index(run)
    lateral = run.lateral_force_n[k]
    load = (lateral[1] - lateral[0]) / params.axle_load_n
    assert load == pytest.approx(limit.load_factor, rel=0.05)
    assert run.axle_lv[k] == pytest.approx(limit.axle_lv, rel=0.05)
    assert run.wheel_lv[k, 1] == pytest.approx(limit.wheel_lv, rel=0.05)
    assert np.all(run.time_s[: k + 1] < run.outcome.derailment_s)


@pytest.mark.parametrize("max_step", [0.0, -0.2, math.nan])
def test_a_step_that_is_not_positive_is_refused(max_step: float) -> None:
    # Zero or NaN never advanced the path ("no fold within 4000 continuation steps"); a negative
    # step walked it backwards to a stall at a negative force.
    with pytest.raises(ValueError, match="max_step must be a positive"):
        elastic_limit(RIG, max_step=max_step)


def test_a_run_that_never_derails_has_no_departure():
    # A ramp that stays on its equilibria has not left them: an error, not sample 0.
    run = types.SimpleNamespace(
        outcome=types.SimpleNamespace(derailment_s=math.nan, outcome="nonderailment")
    )
    with pytest.raises(ValueError, match="never derails"):
        ramp_departure_index(run)


def _tables_ending_at(monkeypatch, edge_m: float) -> None:
    """A right-hand side that is NaN beyond |y| = edge_m, as for contact tables that end there
    (the real ones clamp at their edges, +-14.8 mm on the rig; evaluate gives NaN for a state
    that is not finite, as a diverged Newton iterate)."""
    evaluate = eq.evaluate

    def ending(t, x, args, dxdt, out):
        evaluate(t, x, args, dxdt, out)
        if abs(x[eom.S_Y]) > edge_m:
            dxdt[:] = np.nan

    monkeypatch.setattr(eq, "evaluate", ending)


def test_a_step_past_the_tables_edge_is_halved(rig_limit, monkeypatch) -> None:
    # Tables ending at the rig's 4 mm stop (the outcome derails there anyway): the path to the
    # fold (y ~ 2.2 mm) stays inside, but with coarse steps (max_step 5: three right-hand sides
    # past the edge on the way, 18 Dec; max_step 1 no longer passes it since the contact angle is
    # stored relative to the wheel's surface angle) a corrector overshoots past 4 mm. Halving
    # the step reaches the same fold as the default steps do, to 1e-5 (the fold is located on
    # its step: test_the_fold_does_not_depend_on_the_continuation_step).
    _tables_ending_at(monkeypatch, RIG.stop_lateral_displacement_m)
    coarse = elastic_limit(RIG, max_step=5.0)
    assert coarse.end == "fold" and coarse.mode == "climb"
    assert coarse.load_factor == pytest.approx(rig_limit.load_factor, rel=1e-5)
    assert np.all(np.abs(coarse.lateral_m) <= RIG.stop_lateral_displacement_m)


def test_tables_that_end_before_the_limit_stall_the_path_clearly(monkeypatch) -> None:
    # Tables ending at 1.5 mm, inside the flangeway (flange contact at 2.17 mm): no step passes
    # the edge, the step is halved to its floor and the error says where and why.
    _tables_ending_at(monkeypatch, 1.5e-3)
    with pytest.raises(ValueError, match=r"stalls at F / F_z0 .*not finite there"):
        elastic_limit(RIG)


def test_a_settle_run_that_ends_off_the_flange_is_refused(monkeypatch) -> None:
    # At +3 deg the rig's wheelset first touches its flange at 0.097 s and bounces off it until
    # ~0.33 s (the settle run's normal forces); a 0.12 s settle ends in the air, mid-bounce, with
    # no equilibrium near: the error says so (it said "no static equilibrium without force").
    monkeypatch.setattr(elastic_limit_module, "SETTLE_S", 0.12)
    with pytest.raises(ValueError, match="settle run without force ends off the flange"):
        elastic_limit(RIG, math.radians(3.0))


def test_a_settle_run_that_derails_is_refused() -> None:
    # WHSET's stop set inside the flangeway (1 mm; flange contact at 2.17 mm): the yawed
    # wheelset's run without force reaches it, derailed before any force.
    params = dataclasses.replace(
        RIG, stop_lateral_displacement_m=1e-3, initial_lateral_offset_m=0.5e-3
    )
    with pytest.raises(ValueError, match="settle run without force derails at"):
        elastic_limit(params, math.radians(3.0))
