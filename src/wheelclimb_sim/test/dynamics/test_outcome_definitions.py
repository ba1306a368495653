"""The other definitions of a marginal derailment on synthetic trajectories (closed forms)."""

import numpy as np
import pytest
from wheelclimb_sim.dynamics.outcome_definitions import (
    DEFINITIONS,
    climb_fraction,
    reclassify,
    tread_lifted,
)

# A flange 1.5 mm high above its first touch (the 1/5 rig's is 1.46 mm), at a 92 mm radius.
R_TOUCH_M, R_TIP_M = 0.0924, 0.0939


def climb(peak_fraction: float) -> np.ndarray:
    """A half-sine climb of the rolling radius to ``peak_fraction`` of the flange and back."""
    phase = np.linspace(0.0, np.pi, 201)
    return R_TOUCH_M + peak_fraction * (R_TIP_M - R_TOUCH_M) * np.sin(phase)


def test_climb_fraction_is_the_peak_rise_over_the_flange_height():
    # The half sine peaks at its middle sample exactly: the fraction is the amplitude.
    assert climb_fraction(climb(0.4), R_TOUCH_M, R_TIP_M) == pytest.approx(0.4, abs=1e-12)
    assert climb_fraction(climb(1.0), R_TOUCH_M, R_TIP_M) == pytest.approx(1.0, abs=1e-12)


def test_a_wheel_below_its_flange_touch_has_climbed_nothing():
    on_tread = np.full(50, R_TOUCH_M - 2e-3)
    assert climb_fraction(on_tread, R_TOUCH_M, R_TIP_M) == 0.0


def test_a_climb_of_40_percent_is_marginal_at_one_third_and_not_at_one_half():
    fraction = climb_fraction(climb(0.4), R_TOUCH_M, R_TIP_M)
    assert reclassify("climb_1/3", "nonderailment", fraction, lifted=True) == "marginal"
    assert reclassify("climb_1/2", "nonderailment", fraction, lifted=True) == "nonderailment"
    # Today's marginal (past the maximum-angle point) is demoted below half the flange height.
    assert reclassify("climb_1/2", "marginal", fraction, lifted=True) == "nonderailment"


def test_a_climb_of_60_percent_is_marginal_under_both_fractions():
    fraction = climb_fraction(climb(0.6), R_TOUCH_M, R_TIP_M)
    for definition in ("climb_1/3", "climb_1/2"):
        assert reclassify(definition, "nonderailment", fraction, lifted=False) == "marginal"


def test_todays_definition_keeps_todays_outcome():
    for outcome in ("nonderailment", "marginal"):
        assert reclassify("max_angle", outcome, 0.9, lifted=True) == outcome


def test_wheel_lift_follows_the_tread_alone():
    assert reclassify("wheel_lift", "nonderailment", 0.0, lifted=True) == "marginal"
    assert reclassify("wheel_lift", "marginal", 0.9, lifted=False) == "nonderailment"


@pytest.mark.parametrize("definition", DEFINITIONS)
@pytest.mark.parametrize("outcome", ("complete", "undecided", "no_flange_contact"))
def test_no_definition_moves_the_outcomes_it_does_not_decide(definition, outcome):
    assert reclassify(definition, outcome, 0.0, lifted=True) == outcome
    assert reclassify(definition, outcome, 0.9, lifted=False) == outcome


def test_tread_lift_needs_an_unloaded_tread_while_the_flange_carries():
    t = np.linspace(0.0, 1.0, 101)
    flange = np.where(t > 0.3, 20.0, 0.0)
    tread = 22.0 - 0.5 * flange - 5.0 * np.sin(np.pi * t)  # at least 7 N: both carry
    assert not tread_lifted(tread, flange)
    lifted = np.where((t > 0.5) & (t < 0.6), 0.0, tread)  # 0.1 s on the flange alone
    assert tread_lifted(lifted, flange)
    # Both unloaded (the wheel in the air) is contact loss, not a climb on the flange.
    assert not tread_lifted(np.zeros(101), np.zeros(101))


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="finite"):
        climb_fraction(np.array([R_TOUCH_M, np.nan]), R_TOUCH_M, R_TIP_M)
    with pytest.raises(ValueError, match="exceed"):
        climb_fraction(climb(0.4), R_TIP_M, R_TOUCH_M)
    with pytest.raises(ValueError, match="one shape"):
        tread_lifted(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="definition"):
        reclassify("climb_2/3", "marginal", 0.5, lifted=False)
    with pytest.raises(ValueError, match="climbed_fraction"):
        reclassify("climb_1/3", "marginal", -0.1, lifted=False)
