"""A member's runs read under every outcome definition (identification/ensemble.py)."""

import math

import pytest
from wheelclimb_sim.dynamics.outcome_definitions import DEFINITIONS
from wheelclimb_sim.identification.ensemble import family_runs
from wheelclimb_sim.identification.family import FAMILY
from wheelclimb_sim.rig.runs import RunRequest

NOMINAL = tuple(m for m in FAMILY if m.name == "nominal_elastic")
# From the 540-run matrix (docs/identification.md): 90 N held 0.4 s at +3 deg derails on every
# member; 20 N held 50 ms at -3 deg never reaches the nominal member's flange.
DERAILS = RunRequest(forward_speed_mps=3.0, yaw_angle_of_attack_rad=math.radians(3.0),
                     force_amplitude_n=90.0, force_hold_s=0.4, duration_s=1.0)  # fmt: skip
NO_CONTACT = RunRequest(forward_speed_mps=3.0, yaw_angle_of_attack_rad=math.radians(-3.0),
                        force_amplitude_n=20.0, force_hold_s=0.05, duration_s=1.0)  # fmt: skip


def test_a_derailment_stops_at_the_rigs_stop_under_every_definition():
    runs, _ = family_runs([DERAILS, NO_CONTACT], NOMINAL, workers=0)
    derails, no_contact = runs["nominal_elastic"]
    assert derails.classes == ("complete",) * len(DEFINITIONS)
    # The 4 mm stop is 0.79 of the flange's 1.33 mm above its first touch (the outcomes block
    # prints it); the run stops within a sample of it.
    assert derails.climbed_fraction == pytest.approx(0.79, abs=0.02)
    assert derails.tread_lifted
    assert no_contact.classes == ("no_flange_contact",) * len(DEFINITIONS)
    assert no_contact.climbed_fraction == 0.0 and not no_contact.tread_lifted


def test_the_pool_needs_requests_and_workers():
    with pytest.raises(ValueError, match="requests"):
        family_runs([], NOMINAL)
    with pytest.raises(ValueError, match="workers"):
        family_runs([DERAILS], NOMINAL, workers=-1)
