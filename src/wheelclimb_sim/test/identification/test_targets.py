"""Identification targets, unknowns and family: residual scaling, the two lists kept apart,
bounds, members."""

import math

import numpy as np
import pytest
from wheelclimb_sim.contact import CONTACT_MODELS
from wheelclimb_sim.identification import unknowns as unk
from wheelclimb_sim.identification.family import FAMILY
from wheelclimb_sim.identification.targets import (
    HELD_OUT_CLAIMS,
    IDENTIFICATION_TARGETS,
    MISSING_RESIDUAL,
    TARGET_KEYS,
    scaled_residuals,
)
from wheelclimb_sim.parameters import BUILTIN_NAMES, load_parameters

REPORT = {t.key: t.report for t in IDENTIFICATION_TARGETS}


def test_the_report_itself_has_zero_residuals():
    np.testing.assert_array_equal(scaled_residuals(REPORT), np.zeros(len(TARGET_KEYS)))


def test_a_residual_counts_tolerances():
    # 3.4.2's peak L: 75 N +-15 N, so 105 N is two tolerances high, 60 N one low.
    for value, expected in ((105.0, 2.0), (60.0, -1.0)):
        r = scaled_residuals(REPORT | {"peak_lateral_n": value})
        assert r[TARGET_KEYS.index("peak_lateral_n")] == pytest.approx(expected)
        assert np.count_nonzero(r) == 1


def test_missing_and_infinite_measurements_count_far_outside():
    measured = dict(REPORT)
    del measured["pause_ms"]
    measured["axle_lv_minus3"] = math.inf
    measured["decel_g"] = math.nan
    r = dict(zip(TARGET_KEYS, scaled_residuals(measured), strict=True))
    assert r["pause_ms"] == r["decel_g"] == r["axle_lv_minus3"] == MISSING_RESIDUAL


def test_an_unknown_measurement_is_refused():
    with pytest.raises(ValueError, match="not identification targets"):
        scaled_residuals(REPORT | {"double_peak": 1.0})


def test_held_out_claims_are_not_targets():
    assert not {c.key for c in HELD_OUT_CLAIMS} & set(TARGET_KEYS)
    assert all(t.tolerance > 0.0 for t in IDENTIFICATION_TARGETS)


def test_the_nominal_vector_is_inside_its_bounds_and_round_trips():
    vector = unk.nominal_vector()
    values = unk.values(vector)
    assert values == pytest.approx({u.key: u.nominal for u in unk.UNKNOWNS})
    lower, upper = unk.vector_bounds()
    assert np.all(lower < upper)
    assert unk.UNKNOWNS[0].vector_bounds == pytest.approx((math.log10(3e4), 7.0))


def test_a_candidate_sets_the_damper_from_the_loss_factor():
    base = load_parameters("scale_rig")
    vector = unk.nominal_vector()
    vector[unk.UNKNOWN_KEYS.index("wheel_lateral_stiffness_npm")] = 5.0  # 1e5 N/m
    vector[unk.UNKNOWN_KEYS.index("wheel_loss_factor")] = 0.1
    candidate = unk.candidate(base, vector)
    p = candidate.params
    assert p.wheel_lateral_stiffness_npm == pytest.approx(1e5)
    # b = eta sqrt(k m_w) = 0.1 sqrt(1e5 x 11.2) = 105.8 N s/m
    assert p.wheel_lateral_damping_nspm == pytest.approx(0.1 * math.sqrt(1e5 * 11.2))
    assert candidate.held_force_n == 80.0
    assert p.friction_coefficient == base.friction_coefficient


def test_a_vector_outside_its_bounds_is_refused():
    vector = unk.nominal_vector()
    vector[unk.UNKNOWN_KEYS.index("friction_coefficient")] = 0.6
    with pytest.raises(ValueError, match="friction_coefficient"):
        unk.values(vector)
    with pytest.raises(ValueError, match="coordinates"):
        unk.values(vector[:-1])


def test_every_family_member_is_a_built_in_set_and_contact_model():
    assert len({member.name for member in FAMILY}) == len(FAMILY)
    for member in FAMILY:
        assert member.params in BUILTIN_NAMES
        assert member.contact_model in CONTACT_MODELS
        assert member.provenance
