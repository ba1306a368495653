"""Quasisteady (Process A) derailment limit, report eqs (2.1)-(2.5).

Three kinds of test: the equilibrium algebra on a small analytic flange geometry (where each
balance can be checked against its equation); the report's statements on the built-in profile
pairs with the rigid WHSET table's climb path (today's limits, kept for comparison), and with the
elastic contact's branch path (the default), tolerances from docs/quasisteady.md.
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
from wheelclimb_sim.contact import creep_tables
from wheelclimb_sim.parameters import load_parameters
from wheelclimb_sim.quasisteady import (
    QuasisteadyModel,
    derailment_limit,
    nadal_limit,
    reversed_nadal_limit,
    steady_state,
)

from wheelclimb_sim import quasisteady

MU = 0.3
AXLE_LOAD_N = 1.36e5  # Table 3.1 F_z0


class FlangeGeometry:
    """Analytic two-point contact: left wheel on a 1:20 tread, right wheel on a flange whose
    contact angle peaks at DELTA_MAX at Y_PEAK (a parabola in y); fields as ContactState."""

    DELTA_MAX = np.deg2rad(60.0)
    Y_START, Y_PEAK, Y_TIP = -0.008, -0.012, -0.016
    R0 = 0.4572

    y_grid_m = 5e-4 * np.arange(-40, 41)
    contact_jumps = ()
    flange_contact_y_m = np.array([-Y_START, Y_START])
    flange_tip_y_m = np.array([-Y_TIP, Y_TIP])
    max_contact_angle_y_m = np.array([-Y_PEAK, Y_PEAK])
    max_contact_angle_rad = np.array([DELTA_MAX, DELTA_MAX])

    def evaluate(self, y_m: np.ndarray) -> SimpleNamespace:
        y = np.asarray(y_m, dtype=float)
        ones = np.ones((*y.shape, 2))
        right = self.DELTA_MAX - 1.0e4 * (y - self.Y_PEAK) ** 2
        delta = np.stack([np.full(y.shape, 0.05), right], axis=-1)
        radius = self.R0 + np.stack([0.05 * y, -0.05 * y + 0.5 * (y - self.Y_START)], axis=-1)
        return SimpleNamespace(
            contact_angle_rad=delta,
            rolling_radius_m=radius,
            contact_lateral_m=np.stack([0.7175 - 0.0 * y, 0.7175 + 0.0 * y], axis=-1),
            roll_rad=0.0 * y,
            hertz_rho_m=np.stack([np.full(y.shape, 0.30), np.full(y.shape, 0.02)], axis=-1),
            hertz_theta_rad=np.deg2rad(
                np.stack([np.full(y.shape, 60.0), np.full(y.shape, 15.0)], -1)
            ),
            spin_per_m=np.sin(delta) / radius * np.array([1.0, -1.0]) * ones,
            axis_ratio=np.stack([np.full(y.shape, 1.5), np.full(y.shape, 8.0)], axis=-1),
            flange_contact=delta > 0.25,
        )


@pytest.fixture(scope="module")
def analytic_model() -> QuasisteadyModel:
    return QuasisteadyModel(
        path=quasisteady.RigidClimbPath(FlangeGeometry()),
        creep=creep_tables.default_creep_table(),
        friction_coefficient=MU,
        youngs_modulus_pa=2.0e11,
        poisson_ratio=0.3,
        axle_load_n=AXLE_LOAD_N,
    )


def test_balances_hold_at_the_solution(analytic_model: QuasisteadyModel) -> None:
    # Each balance of Fig. 2.1 checked on its own equation; the solver's tolerance is 1e-9
    # relative on F_3 and ~1e-14 of the bracket on the axle speed, so 1e-6 is loose.
    y = np.array([-0.010, -0.012, -0.014])
    psi = np.deg2rad(np.array([-1.0, 0.0, 1.0]))
    state = steady_state(analytic_model, y, psi, eta=0.2)
    delta = analytic_model.path.evaluate(y).contact_angle_rad
    alpha = delta * np.array([-1.0, 1.0])  # alpha_1 = -delta_0, alpha_2 = delta_1
    n3, f1, f2 = state.normal_force_n, state.f1, state.f2
    vertical = n3 * (np.cos(alpha) - MU * f2 * np.sin(alpha))  # eq (2.2) terms
    np.testing.assert_allclose(vertical, state.vertical_force_n, rtol=1e-6)
    np.testing.assert_allclose(vertical.sum(-1), AXLE_LOAD_N, rtol=1e-6)
    # roll, eq (2.3) with equal L_i: V_right - V_left = eta F_z0
    np.testing.assert_allclose(vertical[:, 1] - vertical[:, 0], 0.2 * AXLE_LOAD_N, rtol=1e-6)
    radius = analytic_model.path.evaluate(y).rolling_radius_m
    pitch = (f1 * n3 * radius).sum(-1) / (n3 * radius).sum(-1)
    np.testing.assert_allclose(pitch, 0.0, atol=1e-9)  # eq (3.21), steady
    lateral = (n3 * (MU * f2 * np.cos(alpha) + np.sin(alpha))).sum(-1)  # eq (2.1)
    np.testing.assert_allclose(state.axle_lv, lateral / AXLE_LOAD_N, rtol=1e-9)
    np.testing.assert_allclose(state.applied_lateral_force_n, lateral, rtol=1e-9)


def test_eq_2_4_weights_match_the_force_balance(analytic_model: QuasisteadyModel) -> None:
    # eq (2.4): L/V_axle = l2 Gamma_1 + l1 Gamma_2 + eta/2 (Gamma_2 - Gamma_1), l_i = 1/2 here
    eta = -0.3
    state = steady_state(analytic_model, -0.012, np.deg2rad(0.5), eta=eta)
    gamma_1 = -state.wheel_lv[..., 0]  # wheel_lv holds L toward the track centre per wheel
    gamma_2 = state.wheel_lv[..., 1]
    expected = 0.5 * gamma_1 + 0.5 * gamma_2 + 0.5 * eta * (gamma_2 - gamma_1)
    np.testing.assert_allclose(state.axle_lv, expected, rtol=1e-12)


def test_large_positive_yaw_gives_nadal_on_the_analytic_flange(
    analytic_model: QuasisteadyModel,
) -> None:
    # Section 2.1: for large yaw eq (2.5) approaches Nadal. At 3-5 deg the lateral creepage
    # sin(psi)/cos(60 deg) >= 0.1 saturates f_2,2 to -1 up to the longitudinal share, so the
    # wheel limit is within 1 % of Nadal at the 60 deg maximum contact angle (closed form 0.942).
    limit = derailment_limit(analytic_model, np.deg2rad([3.0, 5.0]))
    nadal = float(nadal_limit(FlangeGeometry.DELTA_MAX, MU))
    assert nadal == pytest.approx((np.tan(np.pi / 3) - MU) / (1 + MU * np.tan(np.pi / 3)))
    np.testing.assert_allclose(limit.wheel_lv_limit, nadal, rtol=1e-2)
    # the limit sits at the maximum contact angle within the fine search step
    np.testing.assert_allclose(limit.y_limit_m, FlangeGeometry.Y_PEAK, atol=2e-4)
    assert limit.nadal_limit == pytest.approx(nadal)


def test_large_negative_yaw_gives_reversed_nadal_on_the_analytic_flange(
    analytic_model: QuasisteadyModel,
) -> None:
    # f_2,2 -> +1 (creep saturated the other way): (tan d + mu)/(1 - mu tan d) = 4.230 for
    # d = 60 deg, mu = 0.3 (closed form). The normal force is larger there, so the saturation is
    # slower: within 3 % at -5 deg.
    limit = derailment_limit(analytic_model, np.deg2rad([-5.0]))
    reversed_nadal = float(reversed_nadal_limit(FlangeGeometry.DELTA_MAX, MU))
    assert reversed_nadal == pytest.approx(4.2300, rel=1e-4)
    np.testing.assert_allclose(limit.wheel_lv_limit, reversed_nadal, rtol=3e-2)


def test_reversed_nadal_is_infinite_when_the_flange_self_locks() -> None:
    # mu tan d >= 1: no finite L/V makes the wheel climb with the creep holding it down.
    assert reversed_nadal_limit(np.deg2rad(75.0), 0.3) == np.inf
    assert reversed_nadal_limit(np.deg2rad(70.0), 0.3) == pytest.approx(
        (np.tan(np.deg2rad(70.0)) + 0.3) / (1 - 0.3 * np.tan(np.deg2rad(70.0)))
    )


class SteepFlangeGeometry(FlangeGeometry):
    """The analytic flange at the AAR flange angle, 75 deg: mu tan d = 1.12 > 1 for mu = 0.3."""

    DELTA_MAX = np.deg2rad(75.0)
    max_contact_angle_rad = np.array([DELTA_MAX, DELTA_MAX])


def test_self_locking_flange_gives_an_infinite_limit(analytic_model: QuasisteadyModel) -> None:
    # At -5 deg the creep holds the wheel down (f_2,2 -> +1) and cos d - mu f_2 sin d < 0 at
    # 75 deg: no normal force up to 100 x the wheel load carries it (the ellipse would have to
    # grow until f_2,2 < cot(75 deg)/mu = 0.89). A wheelset that cannot pass one position cannot
    # climb: the limit is +inf. At +5 deg it stays finite (Nadal 1.63, within 2 %).
    model = dataclasses.replace(
        analytic_model, path=quasisteady.RigidClimbPath(SteepFlangeGeometry())
    )
    limit = derailment_limit(model, np.deg2rad([-5.0, 5.0]))
    assert limit.axle_lv_limit[0] == np.inf
    assert limit.wheel_lv_limit[0] == np.inf
    assert limit.wheel_lv_limit[1] == pytest.approx(
        float(nadal_limit(np.deg2rad(75.0), MU)), rel=2e-2
    )
    state = steady_state(model, SteepFlangeGeometry.Y_PEAK, np.deg2rad(-5.0))
    assert bool(state.self_locking)


def test_positive_eta_raises_the_axle_limit_not_the_wheel_limit(
    analytic_model: QuasisteadyModel,
) -> None:
    # Section 2.3 / Fig 2.4: eta > 0 loads the climbing wheel, raising the axle L/V; the wheel
    # L/V changes only through f_2,2. Saturated (+3 deg): wheel limit equal within 1 %.
    psi = np.deg2rad([-1.0, 0.0, 3.0])
    low = derailment_limit(analytic_model, psi, eta=-0.3)
    high = derailment_limit(analytic_model, psi, eta=0.3)
    assert np.all(high.axle_lv_limit > low.axle_lv_limit)
    assert high.wheel_lv_limit[-1] == pytest.approx(low.wheel_lv_limit[-1], rel=1e-2)


@pytest.mark.parametrize("eta", [-0.6, 0.0, 0.35, 0.9])
def test_roll_moment_parameter_inverts_the_wheel_loads(eta: float) -> None:
    # eta from the loads eq (2.4)'s definition gives (unequal contact distances, as in flange
    # contact) is the eta they were made with, to rounding.
    lateral_m = np.array([0.74, 0.69])
    loads = quasisteady.vertical_wheel_loads_n(lateral_m, 1.3e5, eta)
    assert quasisteady.roll_moment_parameter(loads, lateral_m) == pytest.approx(eta, abs=1e-12)
    with pytest.raises(ValueError, match="positive sum"):
        quasisteady.roll_moment_parameter(np.array([0.0, 0.0]), lateral_m)


def test_wheel_lift_eta_is_rejected(analytic_model: QuasisteadyModel) -> None:
    with pytest.raises(ValueError, match="lifts a wheel"):
        steady_state(analytic_model, -0.012, 0.0, eta=1.5)


def test_bad_input_is_rejected(analytic_model: QuasisteadyModel) -> None:
    with pytest.raises(ValueError, match="finite"):
        steady_state(analytic_model, np.nan, 0.0)
    with pytest.raises(ValueError, match="finite"):
        steady_state(analytic_model, -0.012, 0.0, eta=np.inf)
    with pytest.raises(ValueError, match="friction_coefficient"):
        dataclasses.replace(analytic_model, friction_coefficient=-0.1)
    with pytest.raises(ValueError, match="poisson_ratio"):
        dataclasses.replace(analytic_model, poisson_ratio=0.5)


def test_non_convergence_raises(
    analytic_model: QuasisteadyModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(quasisteady, "MAX_OUTER_ITERATIONS", 1)
    with pytest.raises(ValueError, match="did not converge"):
        steady_state(analytic_model, -0.012, np.deg2rad(-0.5))


def test_angle_of_attack_from_rep103_yaw() -> None:
    # docs/architecture.md: psi_report = -yaw_rad (right wheel climbs), +yaw_rad (left climbs)
    assert quasisteady.angle_of_attack_rad(0.01) == pytest.approx(-0.01)
    assert quasisteady.angle_of_attack_rad(0.01, "left") == pytest.approx(0.01)
    with pytest.raises(ValueError, match="climbing_wheel"):
        quasisteady.angle_of_attack_rad(0.01, "front")


# --- the report's pair (built-in geometry, FASTSIM tables) --------------------------------------

YAW_GRID_DEG = np.array([-5.0, -3.0, -2.0, -1.4, -1.0, -0.7, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 5.0])


@pytest.fixture(scope="module")
def full_scale() -> QuasisteadyModel:
    """The rigid table's path: the limits the rigid WHSET model gives (docs/quasisteady.md)."""
    return quasisteady.model_from_parameters(load_parameters("full_scale"), "rigid")


@pytest.fixture(scope="module")
def full_scale_limit(full_scale: QuasisteadyModel) -> quasisteady.QuasisteadyLimit:
    return derailment_limit(full_scale, np.deg2rad(YAW_GRID_DEG))


def _at(limit: quasisteady.QuasisteadyLimit, yaw_deg: float) -> int:
    return int(np.flatnonzero(np.isclose(np.rad2deg(limit.angle_of_attack_rad), yaw_deg))[0])


@pytest.mark.slow
def test_large_positive_yaw_tends_to_nadal(full_scale_limit: quasisteady.QuasisteadyLimit) -> None:
    # Section 2.1: eq (2.5) approaches Nadal at large yaw. Closed form at the contact angle of the
    # limit position (the largest the geometry table resolves on the flange, 61.9 deg: Nadal
    # 1.008); at +5 deg f_2,2 = -0.993, so within 1 %, and closer than at +2 deg.
    limit = full_scale_limit
    nadal = limit.nadal_limit_at_limit
    gap = np.abs(limit.wheel_lv_limit / nadal - 1.0)
    assert gap[_at(limit, 5.0)] < 1e-2
    assert gap[_at(limit, 5.0)] < gap[_at(limit, 2.0)]
    # the geometry's maximum contact angle (the 75 deg flange angle) sits inside the table cell
    # of the tread-to-flange jump; the search sees at most the first flange node's angle
    assert np.rad2deg(limit.max_contact_angle_rad) == pytest.approx(75.0, abs=0.5)
    assert np.rad2deg(limit.searched_max_contact_angle_rad) == pytest.approx(61.9, abs=1.0)
    assert limit.nadal_limit == pytest.approx(float(nadal_limit(limit.max_contact_angle_rad, MU)))


@pytest.mark.slow
def test_large_negative_yaw_tends_to_the_opposite_saturation(
    full_scale: QuasisteadyModel, full_scale_limit: quasisteady.QuasisteadyLimit
) -> None:
    # Section 2.2 states L/V_axle = 3.1 at large negative yaw. Our model tends instead to eq (2.4)
    # with both wheels' lateral creep saturated the other way (f_2,i = +1): the climbing wheel
    # at (tan d + mu)/(1 - mu tan d) = 4.97 for d = 61.9 deg, the tread wheel at about +mu, so
    # the axle at ~2.7 (docs/quasisteady.md: the report's 3.1 is this wheel value at d ~ 55 deg).
    limit = full_scale_limit
    i = _at(limit, -5.0)
    reversed_nadal = limit.reversed_nadal_limit_at_limit[i]
    assert limit.wheel_lv_limit[i] == pytest.approx(reversed_nadal, rel=1e-2)
    delta = limit.contact_angle_rad[i]
    saturated = quasisteady.wheel_lv_ratio(delta * np.array([-1.0, 1.0]), MU)  # Gamma_1, Gamma_2
    lateral_m = full_scale.path.evaluate(limit.y_limit_m[i]).contact_lateral_m
    shares = quasisteady.vertical_wheel_loads_n(lateral_m, 1.0, 0.0)  # eq (2.4) l_2, l_1
    assert limit.axle_lv_limit[i] == pytest.approx(float(shares @ saturated), rel=1e-2)
    assert limit.axle_lv_limit[i] == pytest.approx(2.68, rel=2e-2)
    assert not np.isfinite(limit.reversed_nadal_limit)  # at 75 deg mu tan d > 1: self-locking


@pytest.mark.slow
def test_trend_with_yaw_follows_fig_2_6(full_scale_limit: quasisteady.QuasisteadyLimit) -> None:
    # Fig 2.6 / 2.4: the limit falls monotonically from negative to positive yaw, the transition
    # between -2 and -0.5 deg. Monotone to the solver's tolerance; the half-way point between
    # the -5 and +5 deg plateaus lies inside the report's transition band.
    for values in (full_scale_limit.axle_lv_limit, full_scale_limit.wheel_lv_limit):
        assert np.all(np.diff(values) < 1e-6)
        middle = 0.5 * (values[0] + values[-1])
        crossing = np.interp(-middle, -values, YAW_GRID_DEG)
        assert -2.0 <= crossing <= -0.5


@pytest.mark.slow
def test_full_scale_zero_yaw_and_50_mrad(full_scale: QuasisteadyModel) -> None:
    # Section 3.3.3: "falls from 2.0 to 0.8 as psi_w increases from 0 to 50 mrad". Ours falls
    # from 1.39 to 1.02 (climbing wheel; axle 0.70 to 0.37): the floor is Nadal at the 61.9 deg
    # resolved flange angle, the report's 0.8 is Nadal at ~55 deg (docs/quasisteady.md). The
    # numbers are our converged solution; 2 % covers the table interpolation.
    limit = derailment_limit(full_scale, np.array([0.0, 0.050]))
    np.testing.assert_allclose(limit.wheel_lv_limit, [1.389, 1.020], rtol=2e-2)
    np.testing.assert_allclose(limit.axle_lv_limit, [0.699, 0.368], rtol=2e-2)
    assert limit.wheel_lv_limit[1] < limit.wheel_lv_limit[0]


@pytest.mark.slow
def test_rig_limits_against_section_4_2() -> None:
    # Section 4.2 quotes the rig's quasisteady (axle) limits 0.4 at +3 deg, 0.6 at 0 deg and
    # 3.1 at -3 deg. Ours agree within 15 % at +3 and 0 deg; at -3 deg ours is 2.5, 10-25 %
    # below (the opposite-saturation value at the resolved flange angle, docs/quasisteady.md).
    model = quasisteady.model_from_parameters(load_parameters("scale_rig"), "rigid")
    limit = derailment_limit(model, np.deg2rad([3.0, 0.0, -3.0]))
    np.testing.assert_allclose(limit.axle_lv_limit[:2], [0.4, 0.6], rtol=0.15)
    assert 0.75 * 3.1 <= limit.axle_lv_limit[2] <= 0.9 * 3.1


@pytest.mark.slow
def test_insensitive_to_axle_load(full_scale: QuasisteadyModel) -> None:
    # Fig 2.2: both criteria insensitive to vertical load, minor variation only for
    # -1.4 < psi < 0 deg. Ours: halving or 1.5 x the load changes the limits by < 0.5 % at
    # -3, 0 and +3 deg (saturated creep and the zero-yaw spin balance scale with the load),
    # and by up to ~20 % in the transition (-1 deg), where the creep is not saturated.
    psi = np.deg2rad([-3.0, -1.0, 0.0, 3.0])
    base = derailment_limit(full_scale, psi)
    for factor in (0.5, 1.5):
        varied = derailment_limit(
            dataclasses.replace(full_scale, axle_load_n=factor * full_scale.axle_load_n), psi
        )
        change = np.abs(varied.axle_lv_limit / base.axle_lv_limit - 1.0)
        assert np.all(change[[0, 2, 3]] < 5e-3)
        assert 0.05 < change[1] < 0.25


@pytest.mark.slow
def test_roll_moment_effect_fig_2_4(full_scale: QuasisteadyModel) -> None:
    # Fig 2.4: positive eta raises the axle limit at every yaw; the wheel limit is nearly
    # insensitive (within 1 % once the creep saturates, +-3 deg), varying only through f_2,2
    # in -1 < psi < 1 deg (ours: up to ~20 % there for eta = -+0.3).
    psi = np.deg2rad([-3.0, -1.0, 0.0, 1.0, 3.0])
    low = derailment_limit(full_scale, psi, eta=-0.3)
    high = derailment_limit(full_scale, psi, eta=0.3)
    assert np.all(high.axle_lv_limit > low.axle_lv_limit)
    assert np.all(np.abs(high.wheel_lv_limit[[0, -1]] / low.wheel_lv_limit[[0, -1]] - 1) < 1e-2)


@pytest.mark.slow
def test_limit_curve_interpolates_the_solution() -> None:
    # The cached interpolant equals the solver at its nodes and stays within 1 % between them
    # away from the transition (+1.1 deg); out-of-range angles are refused.
    params = load_parameters("full_scale")
    curve = quasisteady.quasisteady_limit_curve(params, contact_model="rigid")
    assert quasisteady.quasisteady_limit_curve(params, contact_model="rigid") is curve  # once
    model = quasisteady.model_from_parameters(params, "rigid")
    psi = np.deg2rad([-3.0, 1.1])
    direct = derailment_limit(model, psi)
    axle, wheel = curve(psi)
    np.testing.assert_allclose(axle, direct.axle_lv_limit, rtol=1e-2)
    np.testing.assert_allclose(wheel, direct.wheel_lv_limit, rtol=1e-2)
    with pytest.raises(ValueError, match="within"):
        curve(np.deg2rad(6.0))
    with pytest.raises(ValueError, match="finite"):
        curve(np.nan)


# -- the elastic contact's climb path ---------------------------------------------


@pytest.fixture(scope="module")
def elastic_full_scale() -> QuasisteadyModel:
    return quasisteady.model_from_parameters(load_parameters("full_scale"), "elastic")


@pytest.mark.slow
def test_elastic_path_climbs_over_the_75_deg_face(elastic_full_scale: QuasisteadyModel) -> None:
    # The branch path follows the flange branch from the tread's lift-off to the tip: the
    # search reaches the AAR wheel's 75 deg face (the rigid table's fold hides it: 61.9 deg),
    # and at its first node the climbing tread has just lifted (both contacts of the right
    # wheel touch there: the report's two-point contact).
    path = elastic_full_scale.path
    assert path.contact_model == "elastic"
    nodes = path.search_nodes()
    angle = path.evaluate(nodes).contact_angle_rad[:, 1]
    assert np.rad2deg(angle.max()) == pytest.approx(75.0, abs=0.2)
    assert np.rad2deg(path.max_contact_angle_rad) == pytest.approx(75.0, abs=0.2)
    assert np.all(np.diff(nodes) < 0.0)  # roll falls as the right wheel rises
    table = path.branches
    first = path.evaluate(nodes[0])
    right = table.evaluate(first.lateral_m, first.roll_rad, 1)
    left = table.evaluate(first.lateral_m, first.roll_rad, 0)
    z = -left.gap_m[0]
    assert right.gap_m[0] + z == pytest.approx(0.0, abs=2e-5)  # tread at lift-off (< 1 step)
    assert right.gap_m[1] + z == pytest.approx(0.0, abs=1e-9)  # flange touching


@pytest.mark.slow
def test_elastic_limits_nadal_at_75_deg_and_self_locking(
    elastic_full_scale: QuasisteadyModel,
) -> None:
    # Large positive yaw: eq (2.5) tends to Nadal at the resolved 75 deg (closed form
    # (tan 75 - mu)/(1 + mu tan 75) = 1.617 at mu = 0.3), within 1 % at +5 deg. Negative yaw:
    # the creep saturates the other way and mu tan 75 = 1.12 > 1 self-locks the flange: no
    # lateral force makes it climb (the report's 3.1 at large negative yaw is the value at
    # about 55 deg, docs/quasisteady.md). Zero yaw: 2.50, the figure printed beside the
    # report's 2.0 (converged in the table step to 0.5 %, docs/quasisteady.md).
    limit = derailment_limit(elastic_full_scale, np.deg2rad([5.0, 0.0, -3.0]))
    mu = elastic_full_scale.friction_coefficient
    nadal_75 = float(nadal_limit(np.deg2rad(75.0), mu))
    assert limit.wheel_lv_limit[0] == pytest.approx(nadal_75, rel=1e-2)
    assert limit.wheel_lv_limit[1] == pytest.approx(2.50, rel=2e-2)
    assert np.isinf(limit.wheel_lv_limit[2]) and np.isinf(limit.axle_lv_limit[2])


@pytest.mark.slow
def test_elastic_rig_axle_limits_and_the_curve_past_self_locking() -> None:
    # Section 4.2's rig limits 0.4 / 0.6 / 3.1 at +3 / 0 / -3 deg, against the elastic path's
    # 0.68 / 1.27 / self-locked (docs/quasisteady.md says why they differ); the cached curve
    # returns +inf where the flange self-locks and the solver's values elsewhere.
    params = load_parameters("scale_rig")
    model = quasisteady.model_from_parameters(params, "elastic")
    limit = derailment_limit(model, np.deg2rad([3.0, 0.0, -3.0]))
    np.testing.assert_allclose(limit.axle_lv_limit[:2], [0.678, 1.267], rtol=2e-2)
    assert np.isinf(limit.axle_lv_limit[2])
    curve = quasisteady.quasisteady_limit_curve(params, contact_model="elastic")
    axle, _ = curve(np.deg2rad([3.0, 0.0, -3.0]))
    np.testing.assert_allclose(axle[:2], limit.axle_lv_limit[:2], rtol=1e-2)
    assert np.isinf(axle[2])
