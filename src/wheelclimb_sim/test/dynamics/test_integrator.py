"""Dormand-Prince 5(4) integrator: accuracy, dense output, events, errors."""

import numba
import numpy as np
import pytest
from wheelclimb_sim.dynamics.integrator import STATUS_TERMINAL_EVENT, integrate


@numba.njit(cache=True)
def oscillator(t, x, args, dxdt):
    omega = args[0]
    dxdt[0] = x[1]
    dxdt[1] = -omega * omega * x[0]


@numba.njit(cache=True)
def position_event(t, x, args, g):
    g[0] = x[0]  # zero crossing of the position
    g[1] = x[0] - args[1]  # reaching a level: terminal in the tests that use it


OMEGA = 2.0 * np.pi * 3.0


def run(rtol, t_end=1.0, terminal=(False, False), level=2.0, sample_dt=1e-3):
    return integrate(
        oscillator, position_event, (OMEGA, level), 0.0, np.array([1.0, 0.0]), t_end,
        rtol=rtol, atol=np.array([rtol, rtol * OMEGA]), sample_dt=sample_dt, h_max=0.1,
        terminal=np.array(terminal), n_events=2,
    )  # fmt: skip


def test_matches_closed_form_and_error_scales_with_tolerance():
    # Closed form x = cos(omega t); dense-output samples on the uniform grid included.
    errors = []
    for rtol in (1e-6, 1e-9):
        result = run(rtol)
        exact = np.cos(OMEGA * result.time_s)
        errors.append(np.max(np.abs(result.state[:, 0] - exact)))
    assert errors[0] < 1e-4
    assert errors[1] < 1e-7
    # Fifth-order method: a 1000x tighter tolerance buys at least 100x accuracy.
    assert errors[1] < errors[0] / 100.0


def test_uniform_samples_cover_the_interval():
    result = run(1e-8, t_end=0.5, sample_dt=2e-3)
    assert result.time_s.shape == (251,)
    np.testing.assert_allclose(np.diff(result.time_s), 2e-3, rtol=1e-12)


def test_events_located_on_dense_output():
    # x = cos(omega t) crosses zero at (k + 1/2) pi / omega, alternately downward and upward.
    result = run(1e-9)
    zero = result.crossing_event == 0
    expected = (np.arange(zero.sum()) + 0.5) * np.pi / OMEGA
    np.testing.assert_allclose(result.crossing_time_s[zero], expected, atol=1e-9)
    assert list(result.crossing_direction[zero][:2]) == [-1, 1]
    assert zero.sum() == 6  # three periods in 1 s


def test_terminal_event_stops_the_run():
    # Level -0.5 is reached first at t = acos(-0.5)/omega = (2 pi / 3) / omega.
    result = run(1e-9, terminal=(False, True), level=-0.5)
    assert result.status == STATUS_TERMINAL_EVENT
    t_hit = (2.0 * np.pi / 3.0) / OMEGA
    assert result.final_time_s == pytest.approx(t_hit, abs=1e-9)
    assert result.final_state[0] == pytest.approx(-0.5, abs=1e-8)
    assert result.time_s[-1] <= t_hit


def test_more_crossings_than_recordable_fail_the_run():
    # Six zero crossings in 1 s (three periods) with room for three: a lost crossing could be the
    # terminal one and change the outcome, so the run fails with a clear message.
    with pytest.raises(ValueError, match="more than max_crossings"):
        integrate(
            oscillator, position_event, (OMEGA, 2.0), 0.0, np.array([1.0, 0.0]), 1.0,
            rtol=1e-9, atol=np.array([1e-9, 1e-9 * OMEGA]), sample_dt=1e-3, h_max=0.1,
            terminal=np.array([False, False]), n_events=2, max_crossings=3,
        )  # fmt: skip


def test_deterministic():
    a, b = run(1e-7), run(1e-7)
    np.testing.assert_array_equal(a.state, b.state)
    assert a.accepted_steps == b.accepted_steps


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": float("nan")}, "rtol"),
        ({"t_end": -1.0}, "t_end"),
        ({"sample_dt": 0.0}, "sample_dt"),
    ],
)
def test_bad_settings_raise(kwargs, message):
    settings = {"rtol": 1e-6, "t_end": 1.0, "sample_dt": 1e-3} | kwargs
    with pytest.raises(ValueError, match=message):
        integrate(
            oscillator, position_event, (OMEGA, 2.0), 0.0, np.array([1.0, 0.0]),
            settings["t_end"], rtol=settings["rtol"], atol=np.array([1e-6, 1e-6]),
            sample_dt=settings["sample_dt"], h_max=0.1, n_events=2,
        )  # fmt: skip


def test_nan_initial_state_raises():
    with pytest.raises(ValueError, match="NaN"):
        integrate(
            oscillator, position_event, (OMEGA, 2.0), 0.0, np.array([np.nan, 0.0]), 1.0,
            rtol=1e-6, atol=np.array([1e-6, 1e-6]), sample_dt=1e-3, h_max=0.1, n_events=2,
        )  # fmt: skip


@numba.njit(cache=True)
def oscillator_and_constant(t, x, args, dxdt):
    oscillator(t, x[:2], args, dxdt[:2])
    dxdt[2] = 0.0


def test_a_state_with_infinite_tolerance_is_left_out_of_the_error_norm():
    # A held-constant third component with atol = inf must not change a single step: the norm's
    # mean runs over the two controlled components only (elastic model: a rigid tread).
    plain = run(1e-7)
    padded = integrate(
        oscillator_and_constant, position_event, (OMEGA, 2.0), 0.0, np.array([1.0, 0.0, 0.0]),
        1.0, rtol=1e-7, atol=np.array([1e-7, 1e-7 * OMEGA, np.inf]), sample_dt=1e-3, h_max=0.1,
        terminal=np.array((False, False)), n_events=2,
    )  # fmt: skip
    np.testing.assert_array_equal(padded.state[:, :2], plain.state)
    assert padded.accepted_steps == plain.accepted_steps
    assert np.all(padded.state[:, 2] == 0.0)


@pytest.mark.parametrize("atol", [[np.nan, 1e-6], [np.inf, np.inf], [0.0, 1e-6]])
def test_tolerances_that_control_nothing_raise(atol):
    with pytest.raises(ValueError, match="atol"):
        integrate(
            oscillator, position_event, (OMEGA, 2.0), 0.0, np.array([1.0, 0.0]), 1.0,
            rtol=1e-6, atol=np.array(atol), sample_dt=1e-3, h_max=0.1, n_events=2,
        )  # fmt: skip
