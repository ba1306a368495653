"""Other definitions of a marginal derailment, beside today's (issue 18, deliverable 5).

Today's outcome (``outcomes.classify``) calls a run marginal when its contact passed the flange
face's maximum-contact-angle point and came back. The report's observers judged by eye; these
definitions re-read the same run from its trajectory. Every definition keeps ``complete``
(flange tip or stop reached), ``undecided`` and ``no_flange_contact`` as today's outcome gives
them, and only moves runs between ``nonderailment`` and ``marginal``:

| definition | marginal when the climbing wheel, in flange contact, ... |
| --- | --- |
| ``max_angle`` | passed the maximum-contact-angle point and came back (today's) |
| ``climb_1/3``, ``climb_1/2`` | climbed at least that fraction of its flange height |
| ``wheel_lift`` | had its tread unloaded while the flange carried it |

The climbed fraction of the flange height is ``(r - r_contact) / (r_tip - r_contact)`` on the
climbing wheel's rolling radius ``r`` at its contact point: ``r_contact`` where the flange
first touches, ``r_tip`` at the flange tip.
"""

from __future__ import annotations

import numpy as np

#: Fractions of the flange height of the ``climb_*`` definitions.
CLIMB_FRACTIONS = {"climb_1/3": 1.0 / 3.0, "climb_1/2": 0.5}
DEFINITIONS = ("max_angle", *CLIMB_FRACTIONS, "wheel_lift")
_MOVABLE = ("nonderailment", "marginal")


def climb_fraction(
    rolling_radius_m: np.ndarray, flange_contact_radius_m: float, flange_tip_radius_m: float
) -> float:
    """The largest climbed fraction of the flange height over a run (0 if it never climbed).

    Args:
        rolling_radius_m: the climbing wheel's contact rolling radius per sample (m).
        flange_contact_radius_m: its rolling radius where the flange first touches (m).
        flange_tip_radius_m: its rolling radius at the flange tip (m).
    Raises:
        ValueError: no samples, non-finite values, or a tip not above the contact radius.
    """
    radius = np.asarray(rolling_radius_m, dtype=float)
    if radius.size == 0 or not np.all(np.isfinite(radius)):
        raise ValueError("rolling_radius_m must be a non-empty array of finite values")
    height = flange_tip_radius_m - flange_contact_radius_m
    if not (np.isfinite(height) and height > 0.0):
        raise ValueError(
            f"flange tip radius {flange_tip_radius_m!r} m must exceed the flange contact radius "
            f"{flange_contact_radius_m!r} m"
        )
    return max(0.0, float((radius.max() - flange_contact_radius_m) / height))


def tread_lifted(tread_normal_n: np.ndarray, flange_normal_n: np.ndarray) -> bool:
    """True when, in some sample, the tread carries nothing while the flange carries load.

    Args:
        tread_normal_n, flange_normal_n: the climbing wheel's normal force per sample on its
            tread and flange branches (N), of one length.
    Raises:
        ValueError: arrays of different shapes or with non-finite values.
    """
    tread = np.asarray(tread_normal_n, dtype=float)
    flange = np.asarray(flange_normal_n, dtype=float)
    finite = np.all(np.isfinite(tread)) and np.all(np.isfinite(flange))
    if tread.shape != flange.shape or not finite:
        raise ValueError("tread and flange normal forces must be finite arrays of one shape")
    return bool(np.any((tread <= 0.0) & (flange > 0.0)))


def reclassify(definition: str, outcome: str, climbed_fraction: float, lifted: bool) -> str:
    """A run's outcome under ``definition`` (one of DEFINITIONS).

    Args:
        definition: the definition of a marginal derailment.
        outcome: today's outcome of the run (outcomes.OUTCOMES).
        climbed_fraction: climb_fraction of the run's climbing wheel.
        lifted: tread_lifted of the run's climbing wheel.
    Raises:
        ValueError: an unknown definition or a negative or non-finite fraction.
    """
    if definition not in DEFINITIONS:
        raise ValueError(f"definition must be one of {DEFINITIONS}, got {definition!r}")
    if not (np.isfinite(climbed_fraction) and climbed_fraction >= 0.0):
        raise ValueError(f"climbed_fraction must be finite and >= 0, got {climbed_fraction!r}")
    if definition == "max_angle" or outcome not in _MOVABLE:
        return outcome
    if definition == "wheel_lift":
        return "marginal" if lifted else "nonderailment"
    return "marginal" if climbed_fraction >= CLIMB_FRACTIONS[definition] else "nonderailment"
