"""The unknowns of the rig's identification: each physical, bounded (docs/parameters.md).

A candidate is a vector in :data:`UNKNOWNS` order; :func:`candidate` turns it into the parameter
set and the nuisance settings of the 3.4.2 run (its held force, its start offset). Stiffnesses
vary on a log scale (``log=True``: the vector holds log10 of the value).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from wheelclimb_sim.parameters import ParameterSet


@dataclass(frozen=True)
class Unknown:
    """One bounded unknown; ``lower``/``upper`` in its own unit (not log10)."""

    key: str
    unit: str
    lower: float
    upper: float
    nominal: float  # today's scale_rig value (or the nearest inside the bounds)
    log: bool = False

    def to_vector(self, value: float) -> float:
        return math.log10(value) if self.log else value

    def from_vector(self, coordinate: float) -> float:
        return 10.0**coordinate if self.log else coordinate

    @property
    def vector_bounds(self) -> tuple[float, float]:
        return self.to_vector(self.lower), self.to_vector(self.upper)


UNKNOWNS = (
    # The upper bound stands for "none" (today's model): in series with the flange's Hertz contact
    # and the rail (6.8e5 N/m together) 1e7 N/m softens them by 6 %.
    Unknown("wheel_lateral_stiffness_npm", "N/m", 3e4, 1e7, 1e7, log=True),
    Unknown("wheel_loss_factor", "-", 0.005, 0.2, 0.02),
    Unknown("friction_coefficient", "-", 0.2, 0.52, 0.3),
    Unknown("contact_restitution", "-", 0.5, 0.95, 0.8),
    Unknown("primary_yaw_stiffness_nmprad", "N m/rad", 20.0, 400.0, 50.0, log=True),
    Unknown("initial_lateral_offset_m", "m", 0.5e-3, 2.0e-3, 1.5e-3),
    Unknown("held_force_n", "N", 50.0, 90.0, 80.0),
)
UNKNOWN_KEYS = tuple(unknown.key for unknown in UNKNOWNS)


@dataclass(frozen=True)
class Candidate:
    """A parameter set and the 3.4.2 run's nuisance settings."""

    params: ParameterSet
    held_force_n: float


def nominal_vector() -> np.ndarray:
    return np.array([u.to_vector(u.nominal) for u in UNKNOWNS])


def vector_bounds() -> tuple[np.ndarray, np.ndarray]:
    lower, upper = zip(*(u.vector_bounds for u in UNKNOWNS), strict=True)
    return np.array(lower), np.array(upper)


def values(vector: np.ndarray) -> dict[str, float]:
    """The unknowns' values (own units) of a vector.

    Raises:
        ValueError: wrong length, or a coordinate outside its bounds.
    """
    vector = np.asarray(vector, dtype=float)
    if vector.shape != (len(UNKNOWNS),):
        raise ValueError(f"expected {len(UNKNOWNS)} coordinates, got shape {vector.shape}")
    lower, upper = vector_bounds()
    outside = [u.key for u, x, lo, hi in zip(UNKNOWNS, vector, lower, upper, strict=True)
               if not lo - 1e-12 <= x <= hi + 1e-12]  # fmt: skip
    if outside:
        raise ValueError(f"outside their bounds: {outside}")
    return {u.key: u.from_vector(x) for u, x in zip(UNKNOWNS, vector, strict=True)}


def candidate(base: ParameterSet, vector: np.ndarray) -> Candidate:
    """The candidate rig of a vector: the series compliance's damper from its loss factor at the
    wheelset-on-spring frequency, b = eta sqrt(k m_w) (hysteretic b = eta k / omega)."""
    v = values(vector)
    stiffness = v["wheel_lateral_stiffness_npm"]
    damping = v["wheel_loss_factor"] * math.sqrt(stiffness * base.wheelset_mass_kg)
    params = dataclasses.replace(
        base,
        name=f"{base.name}+identified",
        wheel_lateral_stiffness_npm=stiffness,
        wheel_lateral_damping_nspm=damping,
        friction_coefficient=v["friction_coefficient"],
        contact_restitution=v["contact_restitution"],
        primary_yaw_stiffness_nmprad=v["primary_yaw_stiffness_nmprad"],
        initial_lateral_offset_m=v["initial_lateral_offset_m"],
    )
    return Candidate(params, v["held_force_n"])
