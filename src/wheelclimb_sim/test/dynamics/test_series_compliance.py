"""The series lateral compliance between each tread and the wheelset (elastic model).

Closed forms: in static equilibrium the tread's spring, the contact and the rail's spring are in
series and carry one lateral force, so k_u u_i = F_y,i = -k_r y_r,i (the deflections in the ratio
k_r / k_u, i.e. 1/k = 1/k_u + 1/k_r for the pair). Without the compliance (k_u = 0) the treads'
states take no part: the run does not depend on the tread's mass or damper by one bit. A very
stiff compliance tends to the model without it.
"""

import dataclasses

import numpy as np
import pytest
from wheelclimb_sim.dynamics import elastic_equations as eq
from wheelclimb_sim.dynamics.elastic_limit import elastic_limit
from wheelclimb_sim.dynamics.excitation import process_b_test
from wheelclimb_sim.dynamics.simulate import Scenario, simulate
from wheelclimb_sim.parameters import load_parameters

RIG = load_parameters("scale_rig")


def held(params, force_n, duration_s=1.0):
    test = process_b_test(params, force_n, duration_s)
    scenario = Scenario(force=test.force, duration_s=duration_s, process="B",
                        contact_model="elastic", initial_lateral_m=test.initial_lateral_offset_m,
                        sample_rate_hz=4000.0)  # fmt: skip
    return simulate(scenario, params)


def compliant(stiffness_npm, damping_ratio=0.2, params=RIG):
    damping = 2.0 * damping_ratio * np.sqrt(stiffness_npm * params.wheel_tread_mass_kg)
    return dataclasses.replace(
        params, wheel_lateral_stiffness_npm=stiffness_npm, wheel_lateral_damping_nspm=damping
    )


def test_the_nominal_sets_have_no_series_compliance():
    assert RIG.wheel_lateral_stiffness_npm == 0.0
    assert load_parameters("full_scale").wheel_lateral_stiffness_npm == 0.0


def test_without_the_compliance_the_treads_take_no_part():
    # 40 N held at 0 deg: in flange contact (not derailing), where the tread's states would act.
    base = held(RIG, 40.0, 0.4)
    other = held(dataclasses.replace(RIG, wheel_tread_mass_kg=5.0, wheel_lateral_damping_nspm=9.0),
                 40.0, 0.4)  # fmt: skip
    np.testing.assert_array_equal(base.state, other.state)
    assert np.all(base.state[:, [eq.S_U0, eq.S_VU0, eq.S_U1, eq.S_VU1]] == 0.0)
    assert base.lateral_force_n[:, 1].max() > 20.0  # the flange was loaded


def test_series_springs_carry_one_force_at_rest():
    params = compliant(1e5)
    run = held(params, 40.0)
    assert run.outcome.outcome == "nonderailment"
    x, lateral = run.state[-1], run.lateral_force_n[-1]
    for side, (u, rail) in enumerate(((eq.S_U0, eq.S_YR0), (eq.S_U1, eq.S_YR1))):
        tread_force = params.wheel_lateral_stiffness_npm * x[u]
        rail_force = params.rail_lateral_stiffness_npm * x[rail]
        # lateral_force_n is positive toward the track centre: -y on the left wheel, +y right.
        toward_y = (-1.0, 1.0)[side] * lateral[side]
        assert tread_force == pytest.approx(toward_y, rel=2e-3, abs=5e-3)
        assert rail_force == pytest.approx(-toward_y, rel=2e-3, abs=5e-3)
    assert lateral[1] > 30.0  # the right flange carries the push


def test_a_very_stiff_compliance_tends_to_none():
    # k_u 1e8 N/m in series with the contact and rail (~7e5 N/m together) softens them ~0.7 %.
    force = 40.0
    base, stiff = held(RIG, force, 0.3), held(compliant(1e8), force, 0.3)
    assert stiff.outcome.outcome == base.outcome.outcome
    peak = base.lateral_force_n[:, 1].max()
    assert stiff.lateral_force_n[:, 1].max() == pytest.approx(peak, rel=0.02)
    y_peak = np.abs(base.lateral_displacement_m).max()
    assert np.abs(stiff.lateral_displacement_m).max() == pytest.approx(y_peak, rel=0.01)


def test_the_compliance_softens_the_flange_impact():
    # 40 N held: without the compliance the flange impact peaks at ~127 N; the 1e5 N/m series
    # spring (4x softer than contact and rail together) lowers it by more than a third.
    base, soft = held(RIG, 40.0, 0.3), held(compliant(1e5), 40.0, 0.3)
    assert soft.lateral_force_n[:, 1].max() < 0.65 * base.lateral_force_n[:, 1].max()


def test_the_static_limit_barely_moves_with_the_compliance():
    # The fold is a balance of forces; a series spring only shifts the wheelset's position.
    base, soft = elastic_limit(RIG), elastic_limit(compliant(1e5))
    assert soft.end == base.end
    assert soft.load_factor == pytest.approx(base.load_factor, rel=5e-3)
