"""What a run of the elastic-contact model needs besides the rigid model's inputs (simulate.py).

The branch tables of the profile pair (``contact/branches.py``) at a step scale, the parameter
vector's elastic part (``elastic_equations.P_*``), the initial state in static equilibrium, the
absolute tolerances of the added states.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

from wheelclimb_sim.contact.branches import (
    BRANCH_INDEX,
    ContactBranches,
    builtin_branches,
    evaluate_branches,
)
from wheelclimb_sim.contact.creep_tables import default_creep_table
from wheelclimb_sim.contact.hertz import hertz_table_arrays
from wheelclimb_sim.dynamics import elastic_equations as eq
from wheelclimb_sim.dynamics import equations_of_motion as eom
from wheelclimb_sim.dynamics.elastic_contact import hunt_crossley_alpha
from wheelclimb_sim.parameters import ParameterSet

_TIP_REACHED_M = 0.0  # the flange point at the tip apex: the wheel rides on the rail's top


@dataclass(frozen=True)
class ElasticModel:
    """Branch tables and their kernel arrays for one parameter set and step scale."""

    branches: ContactBranches
    static_args: tuple  # (table, y0, dy, roll0, droll, hertz..., creep...)


@functools.lru_cache(maxsize=8)
def build(params: ParameterSet, step_scale: float) -> ElasticModel:
    branches = builtin_branches(params.profile_pair, step_scale)
    static = (
        *branches.kernel_data(), *hertz_table_arrays(), *default_creep_table().kernel_arrays(),
    )  # fmt: skip
    return ElasticModel(branches, static)


def work_array() -> np.ndarray:
    """Rows 0-1: both wheels' branch rows; row 2: evaluation memory (nothing evaluated yet);
    row 3: the right-hand side's scratch."""
    work = np.zeros((4, eq.WORK_WIDTH))
    work[2, eq.M_TIME] = np.nan
    return work


def parameters(rigid_p: np.ndarray, scenario, params: ParameterSet, model: ElasticModel):
    """The elastic model's parameter vector: the rigid one (eom.P_*) and eq.P_*."""
    p = np.zeros(eq.N_PARAMS)
    p[: eom.N_PARAMS] = rigid_p
    p[eq.P_RAIL_MY] = params.rail_lateral_modal_mass_kg
    p[eq.P_RAIL_KY] = params.rail_lateral_stiffness_npm
    p[eq.P_RAIL_BY] = params.rail_lateral_damping_nspm
    p[eq.P_RAIL_MZ] = params.rail_vertical_modal_mass_kg
    p[eq.P_RAIL_KZ] = params.rail_vertical_stiffness_npm
    p[eq.P_RAIL_BZ] = params.rail_vertical_damping_nspm
    p[eq.P_ESTAR] = params.youngs_modulus_pa / (2.0 * (1.0 - params.poisson_ratio**2))
    p[eq.P_ALPHA] = hunt_crossley_alpha(
        params.contact_restitution, params.contact_restitution_speed_mps
    )
    p[eq.P_HOLD_Y] = _initial_y(scenario, params)
    p[eq.P_HOLD_SIGN] = 1.0 if scenario.climbing_side == "right" else -1.0
    p[eq.P_HOLD_K] = params.hold_stop_stiffness_npm
    p[eq.P_HOLD_B] = params.hold_stop_damping_nspm
    p[eq.P_MAXANG_WHEEL_Y] = model.branches.flange_max_angle_wheel_y_m
    p[eq.P_TIP_WHEEL_Y] = model.branches.flange_tip_wheel_y_m + _TIP_REACHED_M
    p[eq.P_STOP] = params.stop_lateral_displacement_m
    p[eq.P_LOAD_HEIGHT] = params.lateral_load_height_m
    p[eq.P_WHEEL_K] = params.wheel_lateral_stiffness_npm
    p[eq.P_WHEEL_B] = params.wheel_lateral_damping_nspm
    p[eq.P_WHEEL_M] = params.wheel_tread_mass_kg
    p[eom.P_Z0] = _centred_static_z(p, model)
    return p


def _centred_static_z(p: np.ndarray, model: ElasticModel) -> float:
    """z of the centred wheelset at rest: each tread carries half the axle load vertically,
    its overlap from Hertz, plus the rail's vertical deflection (both closed forms)."""
    tread = model.branches.evaluate(0.0, 0.0, 0)
    delta = float(tread.contact_angle_rad[0])
    vertical = 0.5 * p[eom.P_FZ0]
    normal = vertical / math.cos(delta)
    stiffness = p[eq.P_ESTAR] * float(tread.hertz_stiffness_per_pa[0])
    overlap = (normal / stiffness) ** (2.0 / 3.0) / math.cos(delta)
    return -float(tread.gap_m[0]) - overlap - vertical / p[eq.P_RAIL_KZ]


def _initial_y(scenario, params: ParameterSet) -> float:
    if scenario.initial_lateral_m is None:
        return params.initial_lateral_offset_m
    return scenario.initial_lateral_m


_FREE = (eq.S_Z, eq.S_ROLL, eq.S_YR0, eq.S_YR1, eq.S_ZR0, eq.S_ZR1)


def initial_state(
    rigid_x0: np.ndarray, args: tuple, rigid_z_m: float, rigid_roll_rad: float
) -> np.ndarray:
    """WHSET's initial state with z, roll, the rails' (and treads') deflections in equilibrium.

    The vertical, roll and rail balances at rest (velocities zero) are solved by Powell's hybrid
    method on the compiled right-hand side, from the rigid contact's z and roll at the initial
    lateral position less the rails' static deflection; a failure raises ValueError.
    """
    p = args[0]
    x = np.zeros(eq.N_STATE)
    x[: eom.N_STATE] = rigid_x0
    wheel = 0.5 * p[eom.P_FZ0]
    rail_z = -wheel / p[eq.P_RAIL_KZ]
    branch_data = args[6:14]  # ContactBranches.kernel_data()
    row = np.empty(branch_data[0].shape[-1])
    evaluate_branches(*branch_data, 0, x[eom.S_Y], rigid_roll_rad, row)
    hertz = (wheel / (p[eq.P_ESTAR] * row[BRANCH_INDEX["hertz_stiffness_per_pa"]])) ** (2.0 / 3.0)
    lateral = 0.1 * wheel / p[eq.P_RAIL_KY]  # tread contact: creep and N sin(delta) only
    z_guess = rigid_z_m + rail_z - hertz
    free = list(_FREE)
    scales = [abs(z_guess), 1e-4, lateral, lateral, abs(rail_z), abs(rail_z)]
    guess = [z_guess, rigid_roll_rad, 0.0, 0.0, rail_z, rail_z]
    masses = [p[eom.P_MASS], p[eom.P_IXX]] + [p[eq.P_RAIL_MY]] * 2 + [p[eq.P_RAIL_MZ]] * 2
    tread = p[eq.P_WHEEL_K] > 0.0
    if tread:  # the treads' deflections balance their contacts' lateral forces at rest
        free += [eq.S_U0, eq.S_U1]
        scales += [0.1 * wheel / p[eq.P_WHEEL_K]] * 2
        guess += [0.0, 0.0]
        masses += [p[eq.P_WHEEL_M]] * 2
    scales, weights = np.array(scales), np.array(masses) / wheel
    guess = np.array(guess) / scales
    dxdt = np.empty(eq.N_STATE)

    def residual(u: np.ndarray) -> np.ndarray:
        x[free] = u * scales
        eq.evaluate(0.0, x, args, dxdt, np.empty(0))
        balance = dxdt[[k + 1 for k in free]]
        if tread:  # a tread's own balance, without the wheelset's (unbalanced) lateral motion
            balance[-2:] += dxdt[eom.S_VY]
        return weights * balance

    solution = root(residual, guess, method="hybr", options={"xtol": 1e-12})
    # The residual decides: hybr may stop short of its xtol ("not making good progress") at a
    # root it already holds to rounding (fine tables: residual 1e-14).
    if not np.all(np.abs(residual(solution.x)) <= 1e-8):  # NaN fails too
        raise ValueError(
            f"no static equilibrium of the elastic contact: {solution.message} "
            f"(residual {residual(solution.x)})"
        )
    x[free] = solution.x * scales
    args[1][2, eq.M_TIME] = np.nan
    return x


def absolute_tolerances(rigid_atol: np.ndarray, rtol: float, params: ParameterSet) -> np.ndarray:
    """Rigid tolerances, then the added states': displacements scaled by a tenth of the flange
    clearance (rig: 0.2 mm, so rtol 1e-6 holds the ~13 um static overlap to ~2e-5), velocities
    by that over 1 ms (the contact modes' time scale). Tighter scales change the peak lateral
    displacement by < 1e-6 relative and cost 25 % more steps (docs/dynamics.md). The treads'
    deflections are scaled as the rails'; without a series compliance they are held at zero and
    left out of the error norm (infinite tolerance, integrator.py)."""
    clearance = rigid_atol[eom.S_Y] / rtol
    length = 0.1 * clearance
    roll = length / (0.5 * _gauge(params))
    scale = np.array([length, 1e3 * length, roll, 1e3 * roll] + [length, 1e3 * length] * 6)
    if params.wheel_lateral_stiffness_npm <= 0.0:
        scale[-4:] = np.inf
    return np.concatenate([rigid_atol, rtol * scale])


def _gauge(params: ParameterSet) -> float:
    return builtin_branches(params.profile_pair).pair.gauge_m
