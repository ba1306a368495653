"""The elastic-contact model's right-hand side: free vertical and roll motion, compliant rails.

WHSET's seven states (``equations_of_motion.STATE_NAMES``, same order) plus the wheelset's
vertical displacement z and roll phi and, per rail, a lateral and a vertical modal mass on a
spring and damper (docs/dynamics.md, "Elastic contact"). Per wheel the tread and flange branches
(``contact/branches.py``) give each contact's gap at the wheel's lateral position relative to
its own (deflected) rail; the overlap after the shift ``z - z_rail`` gives its normal force
(:mod:`wheelclimb_sim.dynamics.elastic_contact`), its ellipse the creep forces (the Kalker
tables of the rigid model, creepages of eqs 3.7-3.9 per contact). Balances (REP-103, SI):

    m_w y_ddot   = sum F_y + F_sy + s F_a + F_stop
    m_w z_ddot   = sum F_z - F_z0 - K_z (z - z_0) - B_z z_dot                          (3.19)
    I_xx phi_ddot = sum M_x + M_xx0 - K_phi phi - B_phi phi_dot + g I_yy Omega psi_dot (3.20)
                    - h_s (F_sy + s F_a)
    I_zz psi_ddot = sum M_z + K_psi (psi_t - psi) - B_psi psi_dot + M_z0 - g I_yy Omega phi_dot
    I_yy Omega_dot = sum M_spin - B_Omega Omega                                         (3.21)
    m_r,y (y_r,i_ddot + y_track_ddot) = -k_r,y y_r,i - b_r,y y_r,i_dot - F_y,i   (rail i lateral)
    m_r,z z_r,i_ddot = -k_r,z z_r,i - b_r,z z_r,i_dot - F_z,i                    (rail i vertical)
    m_u (y_ddot + u_i_ddot) = F_y,i - k_u u_i - b_u u_i_dot           (tread i, when k_u > 0)

With a series lateral compliance (``wheel_lateral_stiffness_npm`` k_u > 0) each wheel's tread is a
mass m_u at y + u_i on a spring and damper to the wheelset: its contacts see the tread's lateral
position, and ``sum F_y`` above becomes ``sum (k_u u_i + b_u u_i_dot)``; the contacts' moments act
on the wheelset as before. Without it (k_u = 0) the u states stay zero and take no part.

``F_z0`` is the axle load set through the linkage (the rig's 44 N), independent of the moving
mass m_w, and ``z_0`` the static z of the centred wheelset (the suspension's spring carries
exactly ``F_z0`` there, as in the rigid model). ``h_s`` is the height above the axle centre
where the lateral suspension force F_sy and the applied force reach the wheelset
(``lateral_load_height_m``: 0 at the journals, eq 3.25's r-bar F_SY; the rig's gimbal roll axis
through the contact points, App. B); the suspension stretches with that point's lateral motion,
F_sy = K_y (y_t - y + h_s phi) + B_y (y_t_dot - y_dot + h_s phi_dot). ``F_stop`` is the rig's
one-sided lateral stop (B.5, 4.4): a spring and damper at the start offset that only pushes.
The truck lateral equation is WHSET's (eq 3.29).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from wheelclimb_sim.contact.branches import (
    BRANCH_INDEX,
    N_BRANCH_FIELDS,
    N_COLUMNS,
    SADDLE_COLUMN,
    branch_penetrations,
    evaluate_branches,
)
from wheelclimb_sim.contact.creep_forces import creep_forces_kernel
from wheelclimb_sim.contact.creepages import creepages
from wheelclimb_sim.contact.fastsim import AXIS_RATIO_MAX, AXIS_RATIO_MIN
from wheelclimb_sim.contact.hertz import contact_semi_axes_kernel
from wheelclimb_sim.dynamics import equations_of_motion as eom
from wheelclimb_sim.dynamics.elastic_contact import (
    contact_frame,
    hunt_crossley_force,
    point_velocity,
    wheelset_loads,
)
from wheelclimb_sim.dynamics.excitation import applied_force_n, track_lateral
from wheelclimb_sim.dynamics.outcomes import (
    EVENT_DERAIL_LEFT,
    EVENT_FLANGE_LEFT,
    EVENT_LOAD_LEFT,
    EVENT_MAX_ANGLE_LEFT,
    N_EVENTS,
)

S_Z, S_VZ, S_ROLL, S_VROLL = 7, 8, 9, 10
S_YR0, S_VYR0, S_YR1, S_VYR1 = 11, 12, 13, 14
S_ZR0, S_VZR0, S_ZR1, S_VZR1 = 15, 16, 17, 18
S_U0, S_VU0, S_U1, S_VU1 = 19, 20, 21, 22
N_STATE = 23
STATE_NAMES = (
    *eom.STATE_NAMES,
    "wheelset_vertical_displacement_m",
    "wheelset_vertical_velocity_mps",
    "wheelset_roll_rad",
    "wheelset_roll_rate_radps",
    "rail_left_lateral_displacement_m",
    "rail_left_lateral_velocity_mps",
    "rail_right_lateral_displacement_m",
    "rail_right_lateral_velocity_mps",
    "rail_left_vertical_displacement_m",
    "rail_left_vertical_velocity_mps",
    "rail_right_vertical_displacement_m",
    "rail_right_vertical_velocity_mps",
    "tread_left_lateral_deflection_m",
    "tread_left_lateral_deflection_rate_mps",
    "tread_right_lateral_deflection_m",
    "tread_right_lateral_deflection_rate_mps",
)

# Parameters beyond the rigid model's vector (eom.P_*; simulate.model_parameters fills both).
(
    P_RAIL_MY, P_RAIL_KY, P_RAIL_BY, P_RAIL_MZ, P_RAIL_KZ, P_RAIL_BZ, P_ESTAR, P_ALPHA,
    P_HOLD_Y, P_HOLD_SIGN, P_HOLD_K, P_HOLD_B, P_MAXANG_WHEEL_Y, P_TIP_WHEEL_Y, P_STOP,
    P_LOAD_HEIGHT, P_WHEEL_K, P_WHEEL_B, P_WHEEL_M,
) = range(eom.N_PARAMS, eom.N_PARAMS + 19)  # fmt: skip
N_PARAMS = eom.N_PARAMS + 19

# The rigid model's truth channels (per-wheel totals: normal force the sum over branches,
# contact angle, radius and creepages weighted by normal force), then the branches' own.
BRANCH_OUTPUTS = (
    "normal_force_left_tread_n",
    "normal_force_left_flange_n",
    "normal_force_right_tread_n",
    "normal_force_right_flange_n",
    "contact_angle_left_flange_rad",
    "contact_angle_right_flange_rad",
    "overlap_left_tread_m",
    "overlap_left_flange_m",
    "overlap_right_tread_m",
    "overlap_right_flange_m",
    "flange_wheel_y_left_m",
    "flange_wheel_y_right_m",
    "stop_force_n",
    "creep_axis_ratio_clipped",  # 1: a loaded ellipse beyond the creep table's a/b range
)
OUTPUT_NAMES = (*eom.OUTPUT_NAMES, *BRANCH_OUTPUTS)
N_OUTPUTS = len(OUTPUT_NAMES)
O_NB = eom.N_OUTPUTS  # normal_force_left_tread_n; + 2 side + branch
O_DELTA_F = O_NB + 4
O_OVERLAP = O_NB + 6
O_FLANGE_Y = O_NB + 10
O_STOP = O_NB + 12
O_CLIPPED = O_NB + 13

# Evaluation memory (work row 2): time, state, event values of the last evaluation.
M_TIME = 0
M_STATE = 1
M_EVENTS = M_STATE + N_STATE
WORK_WIDTH = max(N_COLUMNS, M_EVENTS + N_EVENTS, 54)

_GAP = BRANCH_INDEX["gap_m"]
_ANGLE = BRANCH_INDEX["contact_angle_rad"]
_RADIUS = BRANCH_INDEX["rolling_radius_m"]
_LEVER_Y = BRANCH_INDEX["contact_lateral_m"]
_LEVER_Z = BRANCH_INDEX["contact_vertical_m"]
_RHO = BRANCH_INDEX["hertz_rho_m"]
_THETA = BRANCH_INDEX["hertz_theta_rad"]
_STIFF = BRANCH_INDEX["hertz_stiffness_per_pa"]
_WHEEL_Y = BRANCH_INDEX["wheel_local_y_m"]


@numba.njit(cache=True)
def evaluate(t, x, args, dxdt, out):
    """Fill ``dxdt`` and (if sized) ``out`` (OUTPUT_NAMES) at (t, x); events into memory."""
    (p, work, f_break, f_slope, f_jump, track_coefficients, table, ty0, tdy, tr0, tdr, twy, twa,
     tws, h_theta0, h_dtheta, h_log_a, h_log_b,
     c_log_axis, c_log_c, c_grid, c_f1, c_f2) = args  # fmt: skip
    y, vy, omega, psi, psidot = x[eom.S_Y], x[eom.S_VY], x[eom.S_OMEGA], x[eom.S_PSI], x[4]
    z, vz, roll, vroll = x[S_Z], x[S_VZ], x[S_ROLL], x[S_VROLL]
    speed = p[eom.P_V]
    mu = p[eom.P_MU]
    applied = applied_force_n(t, f_break, f_slope, f_jump, p[eom.P_FORCE_BASE], p[eom.P_TAU])
    track_y, track_vy, track_ay = track_lateral(
        t, speed, p[eom.P_TRACK_START], p[eom.P_TRACK_GRID_START], p[eom.P_TRACK_GRID_STEP],
        track_coefficients,
    )  # fmt: skip
    memory = work[2]
    if not (math.isfinite(y) and math.isfinite(roll) and math.isfinite(track_y)):
        dxdt[:] = np.nan  # the integrator reports a non-finite state; the tables are not read
        return
    # Per contact (side, branch): normal force, frame, lever, radius, creep inputs.
    # Scratch (work row 3), index 2 side + branch: no allocation in the right-hand side.
    scratch = work[3]
    normal = scratch[0:4]
    elastic = scratch[4:8]
    angle = scratch[8:12]
    radius = scratch[12:16]
    lever_y = scratch[16:20]
    lever_z = scratch[20:24]
    along = scratch[24:28]
    overlap = scratch[28:32]
    overlap_sign = scratch[32:36]
    xi = scratch[36:40]
    eta = scratch[40:44]
    wheel_y = scratch[44:46]
    force_y = scratch[46:48]
    force_z = scratch[48:50]
    long_side = scratch[50:52]
    lat_side = scratch[52:54]
    for k in range(46, 54):
        scratch[k] = 0.0
    compliant = p[P_WHEEL_K] > 0.0  # the treads on their series springs (else: rigid, u = 0)
    for side in range(2):
        sign = 1.0 - 2.0 * side
        row = work[side]
        y_rel = y - track_y - x[S_YR0 + 2 * side]
        vy_rel = vy - track_vy - x[S_VYR0 + 2 * side]
        if compliant:
            y_rel += x[S_U0 + 2 * side]
            vy_rel += x[S_VU0 + 2 * side]
        evaluate_branches(table, ty0, tdy, tr0, tdr, twy, twa, tws, side, y_rel, roll, row)
        shift = z - x[S_ZR0 + 2 * side]
        overlap[2 * side + 0], overlap[2 * side + 1] = branch_penetrations(
            row[_GAP], row[N_BRANCH_FIELDS + _GAP], row[SADDLE_COLUMN], shift
        )
        vz_rel = vz - x[S_VZR0 + 2 * side]
        wheel_y[side] = row[N_BRANCH_FIELDS + _WHEEL_Y]
        for branch in range(2):
            base = branch * N_BRANCH_FIELDS
            overlap_sign[2 * side + branch] = -(row[base + _GAP] + shift)
            delta = row[base + _ANGLE]
            n_y, n_z, t_y, t_z = contact_frame(sign, delta)
            ly, lz = row[base + _LEVER_Y], row[base + _LEVER_Z]
            pvy, pvz = point_velocity(vy_rel, vz_rel, vroll, ly, lz)
            approach = overlap[2 * side + branch] * math.cos(delta)
            # A contact whose ellipse is not defined (rho <= 0) carries no load.
            stiffness = p[P_ESTAR] * max(row[base + _STIFF], 0.0)
            if row[base + _RHO] <= 0.0:
                stiffness = 0.0
            normal[2 * side + branch] = hunt_crossley_force(
                stiffness, approach, -(pvy * n_y + pvz * n_z), p[P_ALPHA]
            )
            elastic[2 * side + branch] = hunt_crossley_force(stiffness, approach, 0.0, 0.0)
            angle[2 * side + branch] = delta
            radius[2 * side + branch] = row[base + _RADIUS]
            lever_y[2 * side + branch] = ly
            lever_z[2 * side + branch] = lz
            along[2 * side + branch] = pvy * t_y + pvz * t_z
    # Creep per branch pair (left, right) with each contact's own angle, radius, lever, spin.
    m_roll = m_yaw = m_spin = 0.0
    clipped = 0.0
    for branch in range(2):
        xi[branch], xi[2 + branch], eta[branch], eta[2 + branch] = creepages(
            speed, omega, psi, psidot, radius[branch], radius[2 + branch],
            lever_y[branch], -lever_y[2 + branch], angle[branch], angle[2 + branch],
            along[branch], along[2 + branch],
        )  # fmt: skip
    for side in range(2):
        sign = 1.0 - 2.0 * side
        base_row = work[side]
        for branch in range(2):
            n = normal[2 * side + branch]
            if n <= 0.0:
                continue
            base = branch * N_BRANCH_FIELDS
            a, b = contact_semi_axes_kernel(
                elastic[2 * side + branch], base_row[base + _RHO], base_row[base + _THETA],
                p[eom.P_E], p[eom.P_NU], h_theta0, h_dtheta, h_log_a, h_log_b,
            )  # fmt: skip
            if not AXIS_RATIO_MIN <= a / b <= AXIS_RATIO_MAX:
                clipped = 1.0
            spin = sign * math.sin(angle[2 * side + branch]) / radius[2 * side + branch]
            f_long, f_lat, _, _ = creep_forces_kernel(
                xi[2 * side + branch], -eta[2 * side + branch], spin, a, b, mu, n, p[eom.P_G],
                p[eom.P_NU], c_log_axis, c_log_c, c_grid, c_f1, c_f2,
            )  # fmt: skip
            f_lat = -f_lat  # the tables' lateral axis points toward the right rail
            n_y, n_z, t_y, t_z = contact_frame(sign, angle[2 * side + branch])
            fy, fz, mx, mz, ms = wheelset_loads(
                n, f_lat, f_long, n_y, n_z, t_y, t_z, lever_y[2 * side + branch],
                lever_z[2 * side + branch], radius[2 * side + branch],
            )  # fmt: skip
            force_y[side] += fy
            force_z[side] += fz
            long_side[side] += f_long
            lat_side[side] += f_lat
            m_roll += mx
            m_yaw += mz
            m_spin += ms
    gyro = p[eom.P_GYRO]
    # The suspension's (linkage's) spring and damper act at h_s: they stretch with the lateral
    # motion of the wheelset's point there, y - h_s phi (a symmetric stiffness with the roll
    # term below).
    h_s = p[P_LOAD_HEIGHT]
    f_sy = p[eom.P_KY] * (x[eom.S_YT] - (y - h_s * roll)) + p[eom.P_BY] * (
        x[eom.S_VYT] - (vy - h_s * vroll)
    )
    # The rig's one-sided stop: pushes back once the wheelset passes hold_stop_y.
    stop = 0.0
    if p[P_HOLD_K] > 0.0:
        depth = p[P_HOLD_SIGN] * (y - p[P_HOLD_Y])
        if depth > 0.0:
            stop = -p[P_HOLD_SIGN] * max(
                0.0, p[P_HOLD_K] * depth + p[P_HOLD_B] * p[P_HOLD_SIGN] * vy
            )
    mass = p[eom.P_MASS]
    lateral_load = f_sy + p[eom.P_WHEELSET_SHARE] * applied
    # The contacts' lateral forces reach the wheelset directly, or through the treads' springs.
    wheel_y_force = force_y[0] + force_y[1]
    if compliant:
        wheel_y_force = 0.0
        for side in range(2):
            k = S_U0 + 2 * side
            wheel_y_force += p[P_WHEEL_K] * x[k] + p[P_WHEEL_B] * x[k + 1]
    ay = (wheel_y_force + lateral_load + stop) / mass
    spring = p[eom.P_KZ] * (z - p[eom.P_Z0])  # P_Z0: static z of the centred wheelset
    az = (force_z[0] + force_z[1] - p[eom.P_FZ0] - spring - p[eom.P_BZ] * vz) / mass
    aroll = (
        m_roll + p[eom.P_MXX0] - p[eom.P_KPHI] * roll - p[eom.P_BPHI] * vroll
        + gyro * p[eom.P_IYY] * omega * psidot - h_s * lateral_load
    ) / p[eom.P_IXX]  # fmt: skip
    dxdt[eom.S_Y] = vy
    dxdt[eom.S_VY] = ay
    dxdt[eom.S_OMEGA] = 0.0
    if p[eom.P_AXLE_FREE] > 0.0:
        dxdt[eom.S_OMEGA] = (m_spin - p[eom.P_BOMEGA] * omega) / p[eom.P_IYY]
    dxdt[eom.S_PSI] = 0.0
    dxdt[eom.S_PSIDOT] = 0.0
    if p[eom.P_YAW_FREE] > 0.0:
        dxdt[eom.S_PSI] = psidot
        dxdt[eom.S_PSIDOT] = (
            m_yaw + p[eom.P_KPSI] * (p[eom.P_PSIT] - psi) - p[eom.P_BPSI] * psidot
            + p[eom.P_MZ0] - gyro * p[eom.P_IYY] * omega * vroll
        ) / p[eom.P_IZZ]  # fmt: skip
    dxdt[eom.S_YT] = x[eom.S_VYT]
    dxdt[eom.S_VYT] = (-f_sy + (1.0 - p[eom.P_WHEELSET_SHARE]) * applied) / p[eom.P_TRUCK_MASS]
    dxdt[S_Z] = vz
    dxdt[S_VZ] = az
    dxdt[S_ROLL] = vroll
    dxdt[S_VROLL] = aroll
    for side in range(2):
        k = S_YR0 + 2 * side
        dxdt[k] = x[k + 1]
        dxdt[k + 1] = (-p[P_RAIL_KY] * x[k] - p[P_RAIL_BY] * x[k + 1] - force_y[side]) / p[
            P_RAIL_MY
        ] - track_ay
        k = S_ZR0 + 2 * side
        dxdt[k] = x[k + 1]
        dxdt[k + 1] = (-p[P_RAIL_KZ] * x[k] - p[P_RAIL_BZ] * x[k + 1] - force_z[side]) / p[
            P_RAIL_MZ
        ]
        # Tread i at y + u_i: m_u (y_ddot + u_ddot) = F_y,i - k_u u_i - b_u u_dot_i.
        k = S_U0 + 2 * side
        dxdt[k] = 0.0
        dxdt[k + 1] = 0.0
        if compliant:
            dxdt[k] = x[k + 1]
            plate = p[P_WHEEL_K] * x[k] + p[P_WHEEL_B] * x[k + 1]
            dxdt[k + 1] = (force_y[side] - plate) / p[P_WHEEL_M] - ay
    # Events (outcomes.py) of this (t, x): flange overlap, past the flange's maximum-angle point
    # while touching it, flange tip or stop displacement, wheel touching its rail.
    memory[M_TIME] = t
    memory[M_STATE : M_STATE + N_STATE] = x
    for side in range(2):
        sign = 1.0 - 2.0 * side
        touching = overlap_sign[2 * side + 1]
        passed = min(touching, p[P_MAXANG_WHEEL_Y] - wheel_y[side])
        tip = min(touching, p[P_TIP_WHEEL_Y] - wheel_y[side])
        beyond = sign * (y - track_y) - p[P_STOP]
        memory[M_EVENTS + EVENT_FLANGE_LEFT + side] = touching
        memory[M_EVENTS + EVENT_MAX_ANGLE_LEFT + side] = passed
        memory[M_EVENTS + EVENT_DERAIL_LEFT + side] = max(tip, beyond)
        memory[M_EVENTS + EVENT_LOAD_LEFT + side] = max(overlap_sign[2 * side + 0], touching)
    if out.shape[0] >= N_OUTPUTS:
        _outputs(out, x, p, normal, angle, radius, xi, eta, overlap, wheel_y, force_y, force_z,
                 long_side, lat_side, ay, az, aroll, applied, track_y, f_sy, stop)  # fmt: skip
        out[O_CLIPPED] = clipped


@numba.njit(cache=True)
def _weighted(values, weights, side):
    k = 2 * side
    total = weights[k] + weights[k + 1]
    if total <= 0.0:
        return values[k]
    return (weights[k] * values[k] + weights[k + 1] * values[k + 1]) / total


@numba.njit(cache=True)
def _outputs(out, x, p, normal, angle, radius, xi, eta, overlap, wheel_y, force_y, force_z,
             long_side, lat_side, ay, az, aroll, applied, track_y, f_sy, stop):  # fmt: skip
    out[eom.O_AY] = ay
    for side in range(2):
        sign = 1.0 - 2.0 * side
        total = normal[2 * side] + normal[2 * side + 1]
        out[eom.O_N0 + side] = total
        out[eom.O_N0_FREE + side] = total
        out[eom.O_F1_0 + side] = long_side[side]
        out[eom.O_F2_0 + side] = lat_side[side]
        # Rail on wheel, lateral positive toward the track centre, vertical positive up.
        out[eom.O_L0 + side] = -sign * force_y[side]
        out[eom.O_V0 + side] = force_z[side]
        out[eom.O_DELTA0 + side] = _weighted(angle, normal, side)
        out[eom.O_R0 + side] = _weighted(radius, normal, side)
        out[eom.O_XI0 + side] = _weighted(xi, normal, side)
        out[eom.O_ETA0 + side] = _weighted(eta, normal, side)
        for branch in range(2):
            out[O_NB + 2 * side + branch] = normal[2 * side + branch]
            out[O_OVERLAP + 2 * side + branch] = overlap[2 * side + branch]
        out[O_DELTA_F + side] = angle[2 * side + 1]
        out[O_FLANGE_Y + side] = wheel_y[side]
    out[eom.O_ROLL] = x[S_ROLL]
    out[eom.O_Z] = x[S_Z]
    out[eom.O_AZ] = az
    out[eom.O_AROLL] = aroll
    out[eom.O_FORCE] = applied
    out[eom.O_TRACK] = track_y
    out[eom.O_FSY] = f_sy
    out[eom.O_ITER] = 0.0
    out[O_STOP] = stop


@numba.njit(cache=True)
def state_derivative(t, x, args, dxdt):
    """Right-hand side for the integrator (outputs not kept)."""
    evaluate(t, x, args, dxdt, np.empty(0))


@numba.njit(cache=True)
def event_values(t, x, args, g):
    """The event functions of :mod:`wheelclimb_sim.dynamics.outcomes` at (t, x)."""
    memory = args[1][2]
    same = memory[M_TIME] == t
    for i in range(N_STATE):
        same = same and memory[M_STATE + i] == x[i]
    if not same:
        evaluate(t, x, args, np.empty(N_STATE), np.empty(0))
    for k in range(N_EVENTS):
        g[k] = memory[M_EVENTS + k]


@numba.njit(cache=True)
def sampled_outputs(times, states, args):
    """OUTPUT_NAMES channels and state derivatives at each sampled state."""
    n = times.shape[0]
    outputs = np.empty((n, N_OUTPUTS))
    derivatives = np.empty((n, N_STATE))
    for k in range(n):
        evaluate(times[k], states[k], args, derivatives[k], outputs[k])
    return outputs, derivatives
