"""Summary figures of one run from its sampled channels (``rig_samples.COLUMNS``).

Definitions (report section in brackets; "climbing wheel" is the run's climbing side):

- ``max_flange_climb_mm``: largest flange climb height of the climbing wheel (rolling radius at
  contact minus r0, truth).
- ``max_lateral_displacement_mm``: largest |wheelset lateral displacement relative to the
  track| (truth).
- ``peak_wheel_lv``, ``peak_axle_lv``, ``peak_lateral_force_n``: largest measured climbing-wheel
  L/V, axle L/V and climbing-wheel lateral force L (3.4.2, Figs 3.13, 3.17).
- ``lateral_force_pulse_s``: width of the climbing wheel's lateral-force pulse, the contiguous
  time around its peak above half the peak (the 50 % level of the JNR duration, 4.1); crossings
  interpolated linearly between samples. The report's "about 40 msec" pulse (3.4.2) is "the
  period that the wheel is in flange contact": compare it with ``flange_contact_s``.
- ``flange_contact_pause_ms``: the pause at flange contact (3.4.2: the wheelset "makes flange
  contact on the right rail, where it pauses for about 22 msec. After the wheel has climbed the
  rail, lateral displacement increases rapidly"): from the climbing wheel's first flange contact
  until its lateral displacement relative to the track runs past its value at that contact,
  toward the climbing rail, by ``TAKEOFF_FRACTION`` of the travel from the run's start to that
  contact (truth; crossing interpolated). Rebounds and ringing on the flange stay inside the
  pause. Null without flange contact, for a run that starts in it, and when the displacement
  never runs past (the wheelset stays at the flange or returns: no climb took off).
- ``peak_lateral_decel_g``: most negative measured lateral acceleration toward the climbing
  rail, in g (3.4.2, Fig 3.16: "about -0.2 g").
- ``min_axle_speed_ratio``: smallest Omega / (V / r0) (3.3.2: drops ~3 % in flange contact).
- ``max_abs_yaw_mrad``: largest |wheelset yaw| (3.3.2: < 0.5 mrad at full scale).
- ``flange_contact_s``: total time the climbing wheel is in flange contact (its contact angle
  above the geometry's flange threshold); the report's "period that the wheel is in flange
  contact (about 40 msec)" of 3.4.2, beside the pulse's 50 % width.
- ``time_wheel_lv_above_quasisteady_s``: time the measured climbing-wheel L/V exceeds the
  quasisteady wheel L/V limit at the run's angle of attack (3.3.2: ~0.05 s without derailing);
  null when no limit is given.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

STANDARD_GRAVITY_MPS2 = 9.80665
PULSE_LEVEL = 0.5  # of the peak: pulse duration (as the JNR criterion's 50 % level)
# Of the travel to flange contact (3.7 mm on the rig): a run past the contact displacement by
# 10 % of it (0.37 mm) is the take-off; it exceeds the flange's elastic give at the rig's forces
# (the Hertz flange in series with the rail, 6.8e5 N/m: 0.3 mm at 205 N) and the 75 deg face's
# lateral extent (0.21 mm), though not by much at the largest forces.
TAKEOFF_FRACTION = 0.1


def _crossing_time(t: np.ndarray, y: np.ndarray, i: int, level: float) -> float:
    """Time where ``y`` crosses ``level`` between samples i and i + 1 (linear)."""
    y0, y1 = y[i], y[i + 1]
    return float(t[i] + (level - y0) / (y1 - y0) * (t[i + 1] - t[i]))


def pulse_duration_s(t_s: np.ndarray, signal: np.ndarray, level_fraction: float) -> float:
    """Length of the contiguous interval around the peak where ``signal`` exceeds
    ``level_fraction`` x its peak (0 for a non-positive peak)."""
    peak_index = int(np.argmax(signal))
    peak = float(signal[peak_index])
    if peak <= 0.0:
        return 0.0
    level = level_fraction * peak
    below = signal < level
    before = np.flatnonzero(below[:peak_index])
    after = np.flatnonzero(below[peak_index:])
    start = (
        float(t_s[0]) if before.size == 0
        else _crossing_time(t_s, signal, int(before[-1]), level)
    )  # fmt: skip
    end = (
        float(t_s[-1]) if after.size == 0
        else _crossing_time(t_s, signal, peak_index + int(after[0]) - 1, level)
    )  # fmt: skip
    return end - start


def flange_contact_pause_s(
    t_s: np.ndarray,
    toward_m: np.ndarray,
    in_contact: np.ndarray,
    takeoff_fraction: float = TAKEOFF_FRACTION,
) -> float:
    """The pause at the first flange contact (see the module docstring); ``toward_m`` is the
    lateral displacement relative to the track, positive toward the climbing rail."""
    contact = np.flatnonzero(in_contact)
    if contact.size == 0 or contact[0] == 0:
        return math.nan
    first = int(contact[0])
    travel = float(toward_m[first] - toward_m[0])
    if not travel > 0.0:
        return math.nan
    level = float(toward_m[first]) + takeoff_fraction * travel
    past = np.flatnonzero(toward_m[first:] > level)
    if past.size == 0:
        return math.nan
    i = first + int(past[0]) - 1
    return _crossing_time(t_s, toward_m, i, level) - float(t_s[first])


def summarize(
    rows: Mapping[str, np.ndarray],
    climbing_side: str,
    *,
    wheel_lv_limit: float | None,
) -> dict[str, float | None]:
    """The summary figures above from sample columns; NaN results become None (JSON null)."""
    if climbing_side not in ("left", "right"):
        raise ValueError(f"climbing_side must be 'left' or 'right', got {climbing_side!r}")
    t = np.asarray(rows["t_s"], dtype=float)
    if t.size < 2:
        raise ValueError("a summary needs at least two samples")
    toward = -1.0 if climbing_side == "right" else 1.0
    relative = rows["true_lateral_displacement_m"] - rows["track_lateral_m"]
    in_contact = np.asarray(rows[f"{climbing_side}_flange_contact"], dtype=bool)
    lv = np.asarray(rows["lv"], dtype=float)
    sample_s = float(np.median(np.diff(t)))
    if wheel_lv_limit is None:
        above = math.nan
    else:
        above = float(np.count_nonzero(lv > wheel_lv_limit)) * sample_s
    figures = {
        "max_flange_climb_mm": 1e3 * float(np.max(rows["flange_climb_height_m"])),
        "max_lateral_displacement_mm": 1e3 * float(np.max(np.abs(relative))),
        "peak_wheel_lv": float(np.max(lv)),
        "peak_axle_lv": float(np.max(rows["axle_lv"])),
        "peak_lateral_force_n": float(np.max(rows["lateral_n"])),
        "lateral_force_pulse_s": pulse_duration_s(t, np.asarray(rows["lateral_n"]), PULSE_LEVEL),
        "flange_contact_pause_ms": 1e3 * flange_contact_pause_s(t, toward * relative, in_contact),
        "peak_lateral_decel_g": float(np.min(toward * np.asarray(rows["lateral_accel_mps2"])))
        / STANDARD_GRAVITY_MPS2,
        "min_axle_speed_ratio": float(np.min(rows["axle_speed_ratio"])),
        "max_abs_yaw_mrad": 1e3 * float(np.max(np.abs(rows["true_yaw_rad"]))),
        "flange_contact_s": float(np.count_nonzero(in_contact)) * sample_s,
        "time_wheel_lv_above_quasisteady_s": above,
    }
    return {key: (None if math.isnan(value) else value) for key, value in figures.items()}
