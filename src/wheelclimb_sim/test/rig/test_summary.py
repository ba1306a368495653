"""Summary figures from sample columns, against hand-built signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from wheelclimb_sim.rig import summary as run_summary
from wheelclimb_sim.rig.samples import COLUMNS

DT_S = 1.0 / 400.0


def _rows(n: int) -> dict[str, np.ndarray]:
    rows = {name: np.zeros(n) for name in COLUMNS}
    rows["t_s"] = np.arange(n) * DT_S
    rows["axle_speed_ratio"] = np.ones(n)
    rows["right_flange_contact"] = np.zeros(n, dtype=bool)
    return rows


def test_triangle_pulse_duration_is_half_its_base() -> None:
    # A symmetric triangle of base 80 ms exceeds half its peak for exactly 40 ms; the crossings
    # fall on sample points here, so linear interpolation is exact.
    t = np.arange(401) * DT_S
    triangle = np.clip(1.0 - np.abs(t - 0.5) / 0.04, 0.0, None) * 75.0
    assert run_summary.pulse_duration_s(t, triangle, 0.5) == pytest.approx(0.040, abs=1e-12)
    # Off-grid crossings: a half-sine of 40 ms is above half its peak for 2/3 of it (26.7 ms);
    # the linear interpolation error at 2.5 ms samples is well under 0.5 ms.
    half_sine = np.where(np.abs(t - 0.5013) < 0.02, np.cos(np.pi * (t - 0.5013) / 0.04), 0.0)
    assert run_summary.pulse_duration_s(t, half_sine, 0.5) == pytest.approx(0.040 * 2 / 3, abs=5e-4)
    assert run_summary.pulse_duration_s(t, -triangle, 0.5) == 0.0


def test_pause_is_the_displacement_held_at_flange_contact_until_the_climb_takes_off() -> None:
    # Report 3.4.2: flange contact after a 4 mm travel (sample 100), the displacement held there
    # (a 0.2 mm rebound and return inside), then it runs on at 1 mm per sample from sample 120.
    # Take-off at 10 % of the travel, 0.4 mm past the contact: reached 0.4 samples after sample
    # 120, so the pause is 20.4 samples = 51 ms.
    n = 200
    t = np.arange(n) * DT_S
    toward = np.empty(n)
    toward[:100] = np.linspace(0.0, 4.0e-3, 101)[:100]
    toward[100:121] = 4.0e-3 - 0.2e-3 * np.sin(np.pi * np.arange(21) / 20)
    toward[121:] = 4.0e-3 + 1.0e-3 * np.arange(1, n - 120)
    contact = np.arange(n) >= 100
    pause = run_summary.flange_contact_pause_s(t, toward, contact)
    assert pause == pytest.approx(20.4 * DT_S, abs=1e-12)
    # A take-off margin of 20 % (0.8 mm) is reached 0.8 samples after sample 120.
    assert run_summary.flange_contact_pause_s(t, toward, contact, 0.2) == pytest.approx(
        20.8 * DT_S, abs=1e-12
    )
    # No flange contact, contact from the start, or a wheelset that stays at the flange: no pause.
    assert math.isnan(run_summary.flange_contact_pause_s(t, toward, np.zeros(n, dtype=bool)))
    assert math.isnan(run_summary.flange_contact_pause_s(t, toward, np.ones(n, dtype=bool)))
    toward[121:] = 4.0e-3 + 0.1e-3  # pressed 0.1 mm into the flange's give, no climb
    assert math.isnan(run_summary.flange_contact_pause_s(t, toward, contact))


def test_summarize_picks_the_figures() -> None:
    rows = _rows(400)
    rows["lv"][100:120] = 1.5  # 20 samples above a limit of 1.2: 50 ms
    rows["lv"][150] = 2.5
    rows["axle_lv"][150] = 1.1
    rows["lateral_n"][150] = 75.0
    rows["lateral_accel_mps2"][150] = 0.2 * run_summary.STANDARD_GRAVITY_MPS2  # +y: decelerating
    rows["axle_speed_ratio"][200] = 0.97  # a motion toward the right rail
    rows["true_yaw_rad"][10] = -4e-4
    rows["true_lateral_displacement_m"][300] = -0.0039
    rows["track_lateral_m"][300] = 0.0001
    rows["flange_climb_height_m"][300] = 0.0021
    summary = run_summary.summarize(rows, "right", wheel_lv_limit=1.2)
    assert summary["time_wheel_lv_above_quasisteady_s"] == pytest.approx(0.0525, abs=1e-12)
    assert summary["peak_wheel_lv"] == 2.5
    assert summary["peak_axle_lv"] == 1.1
    assert summary["peak_lateral_force_n"] == 75.0
    assert summary["peak_lateral_decel_g"] == pytest.approx(-0.2, rel=1e-12)
    assert summary["min_axle_speed_ratio"] == 0.97
    assert summary["max_abs_yaw_mrad"] == pytest.approx(0.4, rel=1e-12)
    assert summary["max_lateral_displacement_mm"] == pytest.approx(4.0, rel=1e-12)
    assert summary["max_flange_climb_mm"] == pytest.approx(2.1, rel=1e-12)
    assert summary["flange_contact_pause_ms"] is None  # no flange contact flagged
    assert summary["flange_contact_s"] == 0.0
    rows["right_flange_contact"][50:66] = True  # 16 samples: 40 ms
    assert run_summary.summarize(rows, "right", wheel_lv_limit=None)[
        "flange_contact_s"
    ] == pytest.approx(0.040, abs=1e-12)
    assert (
        run_summary.summarize(rows, "right", wheel_lv_limit=None)[
            "time_wheel_lv_above_quasisteady_s"
        ]
        is None
    )
    # Seen from a left-climbing run, +y acceleration is toward the climbing rail.
    assert run_summary.summarize(rows, "left", wheel_lv_limit=None)["peak_lateral_decel_g"] == 0.0
    with pytest.raises(ValueError, match="climbing_side"):
        run_summary.summarize(rows, "up", wheel_lv_limit=None)
