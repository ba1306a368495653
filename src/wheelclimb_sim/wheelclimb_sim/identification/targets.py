"""The rig's measured responses: what the identification fits, and what it never sees.

Two lists, kept apart so a reader sees which measurements the fit used
(docs/identification.md): :data:`IDENTIFICATION_TARGETS` (the report's 3.4.2 figures, the
quasisteady limits of 4.2, Process C's critical speed of 4.4), each with a tolerance read from
the report's "about", and :data:`HELD_OUT_CLAIMS`, the claims the identified models are judged on
afterwards. Pure: no simulation here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

# Scaled residual of a target the candidate's run did not produce (no pause: it never took off;
# no fold: no limit): ten tolerances, far outside any band yet finite for the optimiser.
MISSING_RESIDUAL = 10.0


@dataclass(frozen=True)
class Target:
    """One measured figure of the report; ``tolerance`` is the half-width of its band."""

    key: str
    label: str
    report: float
    tolerance: float
    unit: str
    source: str
    tolerance_reason: str


_TIMING = "the report's 'about' on a 400 Hz trace read from a figure: +-25 %"
IDENTIFICATION_TARGETS = (
    Target(
        "pause_ms",
        "pause at flange contact",
        22.0,
        6.0,
        "ms",
        "3.4.2, Fig 3.11",
        f"{_TIMING}, at least two samples (5 ms)",
    ),
    Target(
        "contact_ms",
        "lateral force pulse (flange contact period)",
        40.0,
        10.0,
        "ms",
        "3.4.2, Fig 3.13",
        _TIMING,
    ),
    Target(
        "peak_lateral_n",
        "peak lateral wheel force",
        75.0,
        15.0,
        "N",
        "3.4.2, Fig 3.13",
        "'about 75 N': the C.2 calibration's +-10 % and the reading, +-20 %",
    ),
    Target(
        "decel_g",
        "peak lateral deceleration",
        -0.2,
        0.05,
        "g",
        "3.4.2, Fig 3.16",
        "'about -0.2 g', one digit: +-0.05 g",
    ),
    Target(
        "axle_lv_plus3",
        "quasisteady axle L/V limit, +3 deg",
        0.4,
        0.1,
        "-",
        "4.2, Fig 2.6",
        "one decimal, read from measurements (Fig 2.6): +-0.1",
    ),
    Target(
        "axle_lv_zero",
        "quasisteady axle L/V limit, 0 deg",
        0.6,
        0.1,
        "-",
        "4.2, Fig 2.6",
        "as above",
    ),
    Target(
        "axle_lv_minus3",
        "quasisteady axle L/V limit, -3 deg",
        3.1,
        0.5,
        "-",
        "4.2, 2.2",
        "the large-negative-yaw asymptote of 2.2, sensitive to self-locking: +-0.5",
    ),
    Target(
        "critical_speed_mps",
        "Process C critical speed",
        6.0,
        1.0,
        "m/s",
        "4.4",
        "'near 6 m/s': +-1 m/s",
    ),
)
TARGET_KEYS = tuple(target.key for target in IDENTIFICATION_TARGETS)


@dataclass(frozen=True)
class Claim:
    """A statement of the report that the fit never sees, judged on the identified models."""

    key: str
    source: str
    statement: str


HELD_OUT_CLAIMS = (
    Claim(
        "appendix_a",
        "App. A, 4.3",
        "the 112 events' indices (PEAK axle L/V, TAT, AREA-L/V, "
        "MOMENTUM, TJNR) per class and yaw, through the Phase One chain",
    ),
    Claim(
        "table_4_2",
        "Table 4.2",
        "all three outcomes at each of +3 / 0 / -3 deg (10/19/1, "
        "9/13/17, 8/21/14 nonderailment / marginal / complete)",
    ),
    Claim(
        "double_peak",
        "4.6",
        "two lateral-velocity peaks in marginal runs, one in "
        "nonderailments; a velocity that 'does not return to zero' in complete ones",
    ),
    Claim(
        "widening_25hz",
        "3.4.2",
        "the ~40 ms pulse reads as ~100 ms through Phase One's 25 Hz filters",
    ),
    Claim(
        "lv_second_peak", "3.4.2, Fig 3.17", "a second L/V peak from the dip of the vertical force"
    ),
    Claim("axle_speed_drop", "3.3.2", "the axle speed drops in flange contact"),
    Claim("limit_cycle", "4.4", "Process C limit cycle about +-0.5 mm, axle L/V +-0.4"),
)


def scaled_residuals(
    measured: Mapping[str, float], keys: tuple[str, ...] = TARGET_KEYS
) -> np.ndarray:
    """(measured - report) / tolerance per identification target of ``keys`` (in that order).

    A target missing from ``measured`` or not finite counts :data:`MISSING_RESIDUAL`, signed
    as the measurement's infinity when it is one (a limit beyond any force: +).

    Raises:
        ValueError: a key of ``measured`` is not a target.
    """
    unknown = sorted((set(measured) | set(keys)) - set(TARGET_KEYS))
    if unknown:
        raise ValueError(f"not identification targets: {unknown}")
    by_key = {target.key: target for target in IDENTIFICATION_TARGETS}
    residuals = np.empty(len(keys))
    for k, key in enumerate(keys):
        target = by_key[key]
        value = measured.get(key, math.nan)
        if math.isfinite(value):
            residuals[k] = (value - target.report) / target.tolerance
        else:
            residuals[k] = -MISSING_RESIDUAL if value == -math.inf else MISSING_RESIDUAL
    return residuals
