"""The identification's measurements on the elastic rig (docs/identification.md)."""

import dataclasses

from wheelclimb_sim.identification.measure import (
    CRITICAL_SPEED_STEP_MPS,
    RIG_KEYS,
    _hunting_kept,
    critical_speed_mps,
    measure,
)
from wheelclimb_sim.identification.targets import scaled_residuals
from wheelclimb_sim.identification.unknowns import Candidate
from wheelclimb_sim.parameters import load_parameters

RIG = load_parameters("scale_rig")


def test_a_stiffer_yaw_spring_raises_the_critical_speed():
    # 4.4: the critical speed is a yaw-spring property; 50 N m/rad hunts from ~3 m/s, 200 from
    # ~9 m/s (docs/identification.md, sensitivity); the bisection's bracket holds on both sides.
    soft = critical_speed_mps(RIG)
    stiff = critical_speed_mps(dataclasses.replace(RIG, primary_yaw_stiffness_nmprad=200.0))
    assert 2.0 < soft < 5.0
    assert soft + 3.0 < stiff < 12.2
    assert _hunting_kept(RIG, soft + CRITICAL_SPEED_STEP_MPS)
    assert not _hunting_kept(RIG, soft - CRITICAL_SPEED_STEP_MPS)


def test_the_identified_rig_reproduces_three_of_the_four_342_figures():
    # scale_rig_fit_342 (docs/identification.md, "The fit"): the 3.4.2 run at its fitted held
    # force derails; contact period, peak L and deceleration inside their bands; the pause is
    # below its band (the conflict of pause and force through the series compliance).
    params = load_parameters("scale_rig_fit_342")
    measured, response = measure(Candidate(params, 50.56), ("rig",))
    assert response["outcome"] == "complete"
    r = dict(zip(RIG_KEYS, scaled_residuals(measured, RIG_KEYS), strict=True))
    assert abs(r["contact_ms"]) <= 1.0
    assert abs(r["peak_lateral_n"]) <= 1.0
    assert abs(r["decel_g"]) <= 1.0
    assert r["pause_ms"] < -1.0
