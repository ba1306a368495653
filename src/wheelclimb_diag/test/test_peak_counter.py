"""The alarm state machine on closed-form lateral-velocity shapes (report 4.6, Fig. 4.16)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from wheelclimb_diag.peak_counter import AlarmState, PeakCounter, PeakCounterSettings
from wheelclimb_diag.velocity_shapes import GENERIC_SHAPES, shape_end_s, velocity_and_acceleration

FS_HZ = 400.0
START_S = 0.2
S = AlarmState
# The impact shape (0.1, 0.05), (0.02, 0.02): the 20 % drop to 40 mm/s is reached tau = 0.02 / pi
# arccos(1 - 2 x 10 / 30) = 7.8 ms into the fall; the first 400 Hz stamp after it confirms the
# peak, the no-return clock starts on the next stamp and runs moving_hold_s = 20 ms.
_CONFIRM_S = START_S + 0.1 + 0.02 / np.pi * np.arccos(1.0 - 2.0 * 10.0 / 30.0)
NO_RETURN_S = np.ceil(_CONFIRM_S * FS_HZ) / FS_HZ + 1.0 / FS_HZ + 0.02


def run(segments, direction: float = 1.0, duration_s: float = 1.0, noise_mps: float = 0.0):
    """Feed a shape's exact velocity; return the counter and its distinct states in order."""
    t_s = np.arange(round(duration_s * FS_HZ)) / FS_HZ
    velocity, _ = velocity_and_acceleration(t_s, START_S, segments)
    velocity = direction * velocity + np.random.default_rng(3).normal(0.0, noise_mps, t_s.size)
    counter = PeakCounter()
    states = [S.NORMAL]
    for t, v in zip(t_s, velocity, strict=True):
        state = counter.update(float(t), float(v))
        if state != states[-1]:
            states.append(state)
    return counter, states


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_single_peak_is_a_nonderailment(direction: float) -> None:
    counter, states = run(GENERIC_SHAPES["single"], direction)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.SINGLE_PEAK]
    assert counter.direction == direction
    # The crest of the shape: 50 mm/s at the end of the 0.1 s rise, exact on the 400 Hz grid.
    (peak,) = counter.peaks
    assert peak.lateral_velocity_mps == pytest.approx(direction * 0.05, abs=1e-12)
    assert peak.t_s == pytest.approx(START_S + 0.1, abs=1.0 / FS_HZ)


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_double_peak_is_marginal(direction: float) -> None:
    counter, states = run(GENERIC_SHAPES["double"], direction)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.CLIMBING, S.MARGINAL]
    # Peaks at the shape's crests: 50 mm/s at 0.1 s, 40 mm/s at 0.1 + 0.02 + 0.01 + 0.1 s.
    assert [p.lateral_velocity_mps for p in counter.peaks] == pytest.approx(
        [direction * 0.05, direction * 0.04], abs=1e-12
    )
    assert counter.peaks[1].t_s == pytest.approx(START_S + 0.23, abs=1.0 / FS_HZ)


def test_a_small_second_crest_is_no_double_peak() -> None:
    # Dip to 8 mm/s, a rise to 17 mm/s (above valley + 0.15 p1 = 15.5 mm/s: CLIMBING), a
    # second crest of 0.34 p1 < second_peak_fraction 0.35, return: SINGLE_PEAK (the crest is
    # counted, the verdict is a nonderailment).
    shape = [(0.1, 0.05), (0.02, 0.008), (0.05, 0.017), (0.05, -0.01), (0.1, 0.0)]
    counter, states = run(shape)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.CLIMBING, S.SINGLE_PEAK]
    assert counter.peak_count == 2
    assert "below second_peak_fraction" in counter.reason


def test_growing_velocity_is_derailing_with_warning_before_the_end() -> None:
    segments = GENERIC_SHAPES["complete"]
    t_s = np.arange(round(shape_end_s(START_S, segments) * FS_HZ)) / FS_HZ
    velocity, _ = velocity_and_acceleration(t_s, START_S, segments)
    counter = PeakCounter()
    first_s: dict[AlarmState, float] = {}
    for t, v in zip(t_s, velocity, strict=True):
        first_s.setdefault(counter.update(float(t), float(v)), float(t))
    assert counter.state == S.DERAILING
    # CLIMBING by "no return" (the dip to 20 mm/s stays above 0.3 x 50 mm/s) before the rise
    # rule (valley + 0.15 x 50 = 27.5 mm/s, 31 ms after the valley): NO_RETURN_S, derived below.
    assert first_s[S.CLIMBING] == pytest.approx(NO_RETURN_S, abs=1.5 / FS_HZ)
    # Derailing at 1.0 x 50 = 50 mm/s: 30/130 of the way from the valley.
    tau_s = 0.2 / np.pi * np.arccos(1.0 - 2.0 * 30.0 / 130.0)
    assert first_s[S.DERAILING] == pytest.approx(START_S + 0.12 + tau_s, abs=1.5 / FS_HZ)
    assert "derailing" in counter.reason


def test_pause_at_flange_contact_is_not_rest() -> None:
    # The report's ~22 ms pause at flange contact of a derailing wheel (3.4.2): zero velocity
    # for 22 ms, then the climb. rest_hold_s (70 ms) must not call it a return.
    _, states = run([(0.1, 0.05), (0.02, 0.0), (0.022, 0.0), (0.1, 0.1)], duration_s=0.6)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.CLIMBING, S.DERAILING]


def test_slow_decline_before_contact_is_no_flange_contact() -> None:
    # The force released before contact: the wheelset coasts, its velocity falls from 45 to
    # 30 mm/s over 0.1 s (no impact: 20 % takes 60 ms > first_drop_s), then the flange stops it
    # in 20 ms. One peak, the impact's: the largest velocity in the first_drop_s (30 ms) before
    # the drop, between 30 mm/s and v(0.17 s) = 45 - 15 (1 - cos(0.7 pi)) / 2 = 33.09 mm/s.
    counter, states = run([(0.1, 0.045), (0.1, 0.03), (0.02, 0.0)], duration_s=0.8)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.SINGLE_PEAK]
    (peak,) = counter.peaks
    assert 0.03 <= peak.lateral_velocity_mps <= 0.03309
    assert START_S + 0.17 - 1.0 / FS_HZ <= peak.t_s <= START_S + 0.2 + 1.0 / FS_HZ


def test_oscillation_below_the_rest_level_is_not_climbing() -> None:
    # After the impact a rebound to -6 mm/s (not past -7.5: no immediate return) and back up to
    # +4 mm/s: a rise of 10 mm/s (over 0.15 x 50 = 7.5) but below the rest level
    # max(0.15 x 50, 5) = 7.5 mm/s: no CLIMBING, and the rest hold then gives SINGLE_PEAK.
    swing = [(0.1, 0.05), (0.02, -0.004), (0.03, -0.006), (0.03, 0.004), (0.05, 0.0)]
    _, states = run(swing, duration_s=0.6)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.SINGLE_PEAK]


def test_steady_motion_after_the_impact_is_climbing() -> None:
    # The impact slows the wheelset from 50 to 20 mm/s and it keeps moving at 20 mm/s: 0.4 x p1
    # >= moving_fraction 0.3 for moving_hold_s (20 ms) -> CLIMBING, without a second rise.
    t_s = np.arange(round(0.6 * FS_HZ)) / FS_HZ
    velocity, _ = velocity_and_acceleration(t_s, START_S, [(0.1, 0.05), (0.02, 0.02)])
    counter = PeakCounter()
    first_s: dict[AlarmState, float] = {}
    for t, v in zip(t_s, velocity, strict=True):
        first_s.setdefault(counter.update(float(t), float(v)), float(t))
    assert list(first_s) == [S.NORMAL, S.FLANGE_CONTACT, S.CLIMBING]
    assert first_s[S.CLIMBING] == pytest.approx(NO_RETURN_S, abs=1.5 / FS_HZ)
    assert "did not return" in counter.reason


def test_rebound_from_the_flange_is_an_immediate_return() -> None:
    _, states = run([(0.1, 0.05), (0.02, -0.02)], duration_s=0.34)
    # Reversal to -20 mm/s <= -0.25 x 50 mm/s: return without waiting for rest_hold_s.
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.SINGLE_PEAK]


def test_noise_and_small_irregularity_motions_raise_no_event() -> None:
    # 3 mm/s noise (2.3 x the rig's estimator noise) and 8 mm/s sways: all below min_peak_mps.
    sway = [(0.1, 0.008), (0.1, -0.008), (0.1, 0.008), (0.1, 0.0)]
    _, states = run(sway, noise_mps=0.0005)
    assert states == [S.NORMAL]
    _, states = run([], noise_mps=0.003)
    assert states == [S.NORMAL]


def test_oscillation_after_a_single_peak_makes_no_double_peak() -> None:
    # Hunting after flange contact: +50, -30, +30 mm/s swings. Each swing is a flange contact of
    # its own (the counter re-arms at once after a single peak), none a climb or a double peak.
    swings = [(0.1, 0.05), (0.05, -0.03), (0.1, 0.03), (0.1, -0.03), (0.1, 0.03), (0.05, 0.0)]
    _, states = run(swings)
    assert set(states) == {S.NORMAL, S.FLANGE_CONTACT, S.SINGLE_PEAK}
    assert states[-1] == S.SINGLE_PEAK and states.count(S.FLANGE_CONTACT) >= 2


def test_rebound_onto_the_other_flange_is_counted_at_once() -> None:
    # A single peak to the left, then at once 40 mm/s to the right and an impact there: the
    # second contact is seen although the velocity never rested in between.
    _, states = run([(0.1, 0.05), (0.02, 0.0), (0.05, -0.04), (0.02, 0.0)], duration_s=0.8)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.SINGLE_PEAK, S.FLANGE_CONTACT, S.SINGLE_PEAK]


def test_after_a_double_peak_the_return_stroke_is_not_a_new_event() -> None:
    # "double" ends with a -20 mm/s return stroke; add one of -30 mm/s right after MARGINAL:
    # no rest for rearm_s before it, so no new event.
    _, states = run([*GENERIC_SHAPES["double"][:-1], (0.05, -0.03), (0.1, 0.0)])
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.CLIMBING, S.MARGINAL]


def test_a_new_event_after_rest_starts_from_flange_contact() -> None:
    single = GENERIC_SHAPES["single"]
    later = [*single, (0.2, 0.0), (0.1, -0.06), (0.02, 0.0)]  # rest 0.2 s > rearm_s, then right
    counter, states = run(later)
    assert states == [S.NORMAL, S.FLANGE_CONTACT, S.SINGLE_PEAK, S.FLANGE_CONTACT, S.SINGLE_PEAK]
    assert counter.direction == -1
    assert counter.peaks[0].lateral_velocity_mps == pytest.approx(-0.06, abs=1e-12)


def test_reset_forgets_the_event() -> None:
    counter, _ = run(GENERIC_SHAPES["double"])
    counter.reset()
    assert (counter.state, counter.peak_count, counter.direction) == (S.NORMAL, 0, 0)


def test_states_match_the_message_constants() -> None:
    # wheelclimb_msgs/msg/DerailmentAlarm.msg: NORMAL=0 ... STALE=6.
    assert [s.value for s in S] == list(range(7))
    assert [s.name for s in S] == [
        "NORMAL", "FLANGE_CONTACT", "SINGLE_PEAK", "CLIMBING", "MARGINAL", "DERAILING", "STALE"
    ]  # fmt: skip


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"min_peak_mps": 0.0}, "min_peak_mps must be finite and positive"),
        ({"rest_hold_s": math.nan}, "rest_hold_s"),
        ({"rest_fraction": 1.5}, "between 0 and 1"),
        ({"peak_drop_fraction": 0.0}, "between 0 and 1"),
        ({"rest_fraction": 0.5, "peak_drop_fraction": 0.6}, "must lie below"),
    ],
)
def test_bad_settings_raise(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        PeakCounterSettings(**kwargs)


def test_non_finite_velocity_raises() -> None:
    with pytest.raises(ValueError, match="finite"):
        PeakCounter().update(0.0, math.nan)


#: Peaks each state may carry (the event it describes): NORMAL none, MARGINAL two or more.
PEAKS_OF_STATE = {
    S.NORMAL: range(0, 1),
    S.FLANGE_CONTACT: range(1, 2),
    S.SINGLE_PEAK: range(1, 100),
    S.CLIMBING: range(1, 100),
    S.DERAILING: range(1, 100),
    S.MARGINAL: range(2, 100),
}


def test_a_state_held_into_the_next_event_keeps_its_peaks() -> None:
    # The rebound of test_rebound_onto_the_other_flange_is_counted_at_once: while the second
    # contact's crest builds, the alarm is still SINGLE_PEAK and must still say one peak (it
    # said 0: the new event's empty list, the elastic model's SINGLE_PEAK with peaks=0).
    t_s = np.arange(round(0.8 * FS_HZ)) / FS_HZ
    segments = [(0.1, 0.05), (0.02, 0.0), (0.05, -0.04), (0.02, 0.0)]
    velocity, _ = velocity_and_acceleration(t_s, START_S, segments)
    counter = PeakCounter()
    seen = []
    for t, v in zip(t_s, velocity, strict=True):
        state = counter.update(float(t), float(v))
        seen.append((state, counter.peak_count, counter.peaks[-1].t_s if counter.peaks else None))
        assert counter.peak_count in PEAKS_OF_STATE[state], (t, state, counter.peak_count)
    # Until the second contact is confirmed, the peak shown is the first crest's (0.3 s).
    second_contact = [s[0] for s in seen].index(
        S.FLANGE_CONTACT, [s[0] for s in seen].index(S.SINGLE_PEAK)
    )
    held = {peak_t for state, _, peak_t in seen[:second_contact] if state == S.SINGLE_PEAK}
    assert held == {seen[second_contact - 1][2]}
    assert seen[second_contact - 1][2] == pytest.approx(START_S + 0.1, abs=1.0 / FS_HZ)
    assert counter.confirmed == 2 and counter.peak_count == 1
    assert counter.peaks[0].lateral_velocity_mps == pytest.approx(-0.04, abs=1e-12)


@pytest.mark.parametrize("shape", sorted(GENERIC_SHAPES))
@pytest.mark.parametrize("noise_mps", [0.0, 0.003])
def test_peak_count_agrees_with_the_state_on_every_sample(shape: str, noise_mps: float) -> None:
    t_s = np.arange(round(1.0 * FS_HZ)) / FS_HZ
    velocity, _ = velocity_and_acceleration(t_s, START_S, GENERIC_SHAPES[shape])
    velocity = velocity + np.random.default_rng(5).normal(0.0, noise_mps, t_s.size)
    counter = PeakCounter()
    for t, v in zip(t_s, velocity, strict=True):
        state = counter.update(float(t), float(v))
        assert counter.peak_count in PEAKS_OF_STATE[state], (t, state, counter.peak_count)
