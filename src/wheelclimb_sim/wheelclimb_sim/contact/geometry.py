"""Rigid-wheelset contact geometry against lateral displacement (section 3.2, WHRAILA and GEOM).

Yaw is neglected as in the report; both wheels touch their rails at one point each (two-point
contact of the wheelset). For each lateral displacement ``y`` (REP-103, + left) the roll angle
``phi`` and the vertical displacement ``z`` are solved so that the minimum vertical clearance is
zero on both sides, then the contact points give the fields of ``ContactState``
(docs/architecture.md): contact angles delta_i, rolling radii r_v,i, lateral positions L_i, the
curvatures 1/R1 = cos(delta)/r, 1/R1', 1/R2', the Hertz parameters of eq (3.12) (from
``hertz.py``) and the spin sin(delta)/r of eq (3.9).

The derivatives of roll and vertical displacement (eqs 3.4, 3.5) come from the contact
kinematics, not from differencing: keeping both contacts while the wheelset moves by dy needs,
for each contact i at (Y_i, Z_i) on a rail of slope Z'_i = dZ/dY (track frame, axle centre at
(y, Z_c)),

    dz/dy + [(Y_i - y) + Z'_i (Z_i - Z_c)] dphi/dy = Z'_i ,

two linear equations for dz/dy and dphi/dy. Second derivatives are the shape-preserving (PCHIP)
slopes of those exact first derivatives on the grid.

Interpolation: one uniform grid of ``y`` (0.5 mm by default; WHRAILA used 0.51 mm) holding, for
every column of ``FIELD_INDEX``, node values and d/dy slopes (exact for roll and z, PCHIP for the
rest), evaluated by the cubic Hermite kernel :func:`interpolate_fields` (numba), which is C1.
``evaluate()`` uses the same kernel. Outside the grid the kernel CLAMPS to the end values (no
extrapolation); callers compare ``y`` with ``y_grid_m[0]``/``y_grid_m[-1]`` (``evaluate`` raises).
A contact-point jump (tread to flange, two-point contact of one wheel) is located by bisection and
reported in ``contact_jumps``; there the fields change within one grid cell.

Branch: where several (roll, z) satisfy both contacts at one ``y`` (the geometry folds once the
flange angle exceeds atan((L_1 + L_2) / r), ~72.5 deg on a 36 in wheel: the axle then moves back
toward the centre while the flange climbs), the table follows the branch continued from the
centre, i.e. what a quasi-static lateral push passes through; at the end of the tread branch the
wheelset snaps onto the flange (roll and z jump too). ``max_contact_angle_rad`` includes the
flange's angle in that two-point contact. docs/contact_geometry.md explains and lists the facts.
"""

from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline, PchipInterpolator
from scipy.optimize import brentq, minimize_scalar

from wheelclimb_sim.contact import table_cache
from wheelclimb_sim.contact.hertz import hertz_coefficients, hertz_geometry
from wheelclimb_sim.contact.profiles import (
    LEFT,
    RIGHT,
    Profile,
    ProfilePair,
    builtin_pair,
    place_on_side,
)

PER_WHEEL_FIELDS = (
    ("contact_angle", "_rad"),
    ("rolling_radius", "_m"),
    ("contact_lateral", "_m"),
    ("wheel_rolling_curvature", "_per_m"),
    ("wheel_transverse_curvature", "_per_m"),
    ("rail_transverse_curvature", "_per_m"),
    ("hertz_rho", "_m"),
    ("hertz_theta", "_rad"),
    ("hertz_a_coeff", ""),
    ("hertz_b_coeff", ""),
    ("axis_ratio", ""),
    ("spin", "_per_m"),
    ("wheel_contact_lateral", "_m"),  # wheel-local y of the contact point (+ toward the field)
)
SCALAR_FIELDS = ("roll_rad", "droll_dy_per_m", "d2roll_dy2_per_m2", "z_m", "dz_dy", "d2z_dy2_per_m")
_SIDES = (LEFT, RIGHT)  # index 0 = left wheel (report's wheel 1), 1 = right wheel
FIELD_INDEX: dict[str, int] = {
    name: index
    for index, name in enumerate(
        list(SCALAR_FIELDS)
        + [f"{base}_{side}{unit}" for base, unit in PER_WHEEL_FIELDS for side in _SIDES]
    )
}
N_FIELDS = len(FIELD_INDEX)
DEFAULT_STEP_M = 5.0e-4  # grid step at full scale (WHRAILA: 0.51 mm)
FULL_SCALE_RADIUS_M = 0.4572  # 36 in wheel: the step scales with the nominal rolling radius
DEFAULT_FLANGE_ANGLE_THRESHOLD_RAD = 0.25  # wheel surface angle where the flange begins
_ROLL_BRACKET_START_RAD = 1e-5
_ROLL_BRACKET_MAX_RAD = 0.2
_SAMPLES_PER_CURVE = 8000
_JUMP_TOLERANCE_M = 1e-8


# ---------------------------------------------------------------------------------------------
# Compiled interpolation kernel (shared by evaluate() and the dynamic model)


@numba.njit(cache=True)
def interpolate_fields(y_m, start_m, step_m, values, slopes, out):
    """Cubic Hermite interpolation of all columns at one ``y_m`` into ``out[n_fields]``.

    ``values``/``slopes`` are ``[n_points, n_fields]`` node values and d/dy slopes on the uniform
    grid ``start_m + i * step_m``. Beyond the grid the end values are returned (clamped).
    """
    n = values.shape[0]
    u = (y_m - start_m) / step_m
    if u <= 0.0:
        u = 0.0
    elif u >= n - 1:
        u = n - 1.0
    k = min(int(u), n - 2)
    t = u - k
    t2 = t * t
    t3 = t2 * t
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = (t3 - 2.0 * t2 + t) * step_m
    h01 = 3.0 * t2 - 2.0 * t3
    h11 = (t3 - t2) * step_m
    for j in range(values.shape[1]):
        out[j] = (
            h00 * values[k, j]
            + h10 * slopes[k, j]
            + h01 * values[k + 1, j]
            + h11 * slopes[k + 1, j]
        )


@numba.njit(cache=True)
def _interpolate_many(y_m, start_m, step_m, values, slopes, out):
    for i in range(y_m.shape[0]):
        interpolate_fields(y_m[i], start_m, step_m, values, slopes, out[i])


# ---------------------------------------------------------------------------------------------
# Contact state and table


@dataclass(frozen=True)
class ContactState:
    """Contact geometry at one or more lateral displacements (docs/architecture.md contract)."""

    contact_angle_rad: NDArray[np.float64]
    rolling_radius_m: NDArray[np.float64]
    contact_lateral_m: NDArray[np.float64]
    roll_rad: NDArray[np.float64]
    droll_dy_per_m: NDArray[np.float64]
    d2roll_dy2_per_m2: NDArray[np.float64]
    z_m: NDArray[np.float64]
    dz_dy: NDArray[np.float64]
    d2z_dy2_per_m: NDArray[np.float64]
    wheel_rolling_curvature_per_m: NDArray[np.float64]
    wheel_transverse_curvature_per_m: NDArray[np.float64]
    rail_transverse_curvature_per_m: NDArray[np.float64]
    hertz_rho_m: NDArray[np.float64]
    hertz_theta_rad: NDArray[np.float64]
    hertz_a_coeff: NDArray[np.float64]
    hertz_b_coeff: NDArray[np.float64]
    axis_ratio: NDArray[np.float64]
    spin_per_m: NDArray[np.float64]
    flange_contact: NDArray[np.bool_]


@dataclass(frozen=True)
class _Curve:
    """Dense samples of a profile's interpolating spline (local frame) and their properties."""

    lateral_m: NDArray[np.float64]
    vertical_m: NDArray[np.float64]
    angle_rad: NDArray[np.float64]  # atan(-dz/dy): surface angle, + when z grows toward -y
    curvature_per_m: NDArray[np.float64]  # signed, positive convex for the profile's body


def _sample(profile: Profile) -> _Curve:
    """Arc-length cubic spline through the profile points, sampled densely."""
    points = np.column_stack((profile.lateral_m, profile.vertical_m))
    chord = np.hypot(*np.diff(points, axis=0).T)
    keep = np.concatenate(([True], chord > 1e-9))
    points = points[keep]
    if points.shape[0] < 4:
        raise ValueError(f"profile {profile.name!r}: fewer than 4 distinct points")
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))))
    spline = CubicSpline(arc, points)
    s = np.linspace(0.0, arc[-1], _SAMPLES_PER_CURVE)
    (y, z), (dy, dz), (ddy, ddz) = (spline(s, nu).T for nu in (0, 1, 2))
    direction = np.where(dy < 0.0, -1.0, 1.0)  # orient every sample along +y
    graph_curvature = direction * (dy * ddz - dz * ddy) / np.hypot(dy, dz) ** 3
    # local z is downward: a rail (body below, z > surface) is convex where z'' > 0, a wheel
    # (body above) where z'' < 0
    convex = graph_curvature if profile.kind == "rail" else -graph_curvature
    angle = -np.arctan2(direction * dz, direction * dy)
    return _Curve(y, z, angle, convex)


def _rail_surface(rail: Profile, inclination_rad: float) -> _Curve:
    """Upper envelope of the canted rail (visible from above), top at z = 0, and its gauge y."""
    curve = _sample(rail.rotated(-inclination_rad))
    z = curve.vertical_m - curve.vertical_m.min()
    y = curve.lateral_m
    width = (y.max() - y.min()) / _SAMPLES_PER_CURVE
    bins = np.floor((y - y.min()) / width).astype(int)
    lowest = np.full(bins.max() + 1, np.inf)
    np.minimum.at(lowest, bins, z)
    visible = z <= lowest[bins] + 1e-12
    order = np.argsort(y[visible])
    idx = np.flatnonzero(visible)[order]
    unique = np.concatenate(([True], np.diff(y[idx]) > 0.0))
    idx = idx[unique]
    return _Curve(y[idx], z[idx], curve.angle_rad[idx], curve.curvature_per_m[idx])


def _gauge_point(rail: Profile, inclination_rad: float, gauge_height_m: float) -> float:
    """Most gauge-side local y where the canted rail crosses gauge_height below its top."""
    curve = _sample(rail.rotated(-inclination_rad))
    depth = curve.vertical_m - curve.vertical_m.min() - gauge_height_m
    crossing = np.flatnonzero(np.sign(depth[:-1]) != np.sign(depth[1:]))
    if crossing.size == 0:
        raise ValueError(f"rail {rail.name!r} does not reach the gauge height {gauge_height_m} m")
    y0, y1 = curve.lateral_m[crossing], curve.lateral_m[crossing + 1]
    d0, d1 = depth[crossing], depth[crossing + 1]
    return float(np.min(y0 + (y1 - y0) * d0 / (d0 - d1)))


@dataclass(frozen=True)
class _Contact:
    """One wheel's contact at a solved position (track frame unless 'local')."""

    gap_m: float
    lateral_track_m: float  # Y of the contact point
    vertical_track_m: float  # Z of the contact point
    wheel_local_y_m: float
    wheel_local_z_m: float
    wheel_curvature_per_m: float
    rail_angle_rad: float  # delta
    rail_curvature_per_m: float


def _refined_minimum(gap: NDArray) -> tuple[int, float, float]:
    """Index k of the smallest sample, the parabola vertex offset u in [-1/2, 1/2] (samples)
    through k-1, k, k+1, and the vertex value: the clearance to sub-sample accuracy."""
    k = int(np.argmin(gap))
    if 0 < k < gap.size - 1 and math.isfinite(gap[k - 1] + gap[k + 1]):
        curvature = gap[k - 1] - 2.0 * gap[k] + gap[k + 1]
        if curvature > 0.0:
            u = 0.5 * (gap[k - 1] - gap[k + 1]) / curvature
            return k, u, float(gap[k] - 0.25 * (gap[k - 1] - gap[k + 1]) * u)
    return k, 0.0, float(gap[k])


class GapSolver:
    """Clearance and contact search of one wheel/rail pair (both sides, mirror images)."""

    def __init__(self, pair: ProfilePair) -> None:
        self.pair = pair
        self.wheel = _sample(pair.wheel)
        self.rail = _rail_surface(pair.rail, pair.rail_inclination_rad)
        self.gauge_y = _gauge_point(pair.rail, pair.rail_inclination_rad, pair.gauge_height_m)
        self.back_y = float(pair.wheel.lateral_m.min())
        self.r0 = pair.nominal_rolling_radius_m
        apex = int(np.argmax(self.wheel.vertical_m))
        self.apex_y = float(self.wheel.lateral_m[apex])
        self.flange_height_m = float(self.wheel.vertical_m[apex])
        self._wheelset_frame = []  # wheel samples about the axle centre, per side
        for side in _SIDES:
            ws_y, ws_z = place_on_side(
                self.wheel.lateral_m, self.wheel.vertical_m, side, self.back_y,
                pair.back_to_back_m / 2.0,
            )  # fmt: skip
            self._wheelset_frame.append((ws_y, ws_z - self.r0))  # taping line at radius r0

    def flange_root_y(self, threshold_rad: float) -> float:
        """Wheel-local y where the flange begins: going from the taping line toward the flange,
        the first point whose surface angle exceeds threshold_rad (-inf: no flange)."""
        toward_flange = np.flatnonzero(self.wheel.lateral_m <= 0.0)
        order = toward_flange[np.argsort(-self.wheel.lateral_m[toward_flange])]
        steep = order[self.wheel.angle_rad[order] > threshold_rad]
        return float(self.wheel.lateral_m[steep[0]]) if steep.size else -math.inf

    def _wheel_track(self, side: int, y: float, roll: float) -> tuple[NDArray, NDArray]:
        """Wheel samples in the track frame for the wheelset at (y, roll), before lowering."""
        ws_y, ws_z = self._wheelset_frame[side]
        c, s = math.cos(roll), math.sin(roll)
        return c * ws_y - s * ws_z + y, s * ws_y + c * ws_z + self.r0

    def _rail_local_y(self, side: int, track_y: NDArray) -> NDArray:
        sign = 1.0 if side == 0 else -1.0
        return sign * track_y - self.pair.gauge_m / 2.0 + self.gauge_y

    def gaps(self, side: int, y: float, roll: float) -> tuple[NDArray, NDArray, NDArray]:
        track_y, track_z = self._wheel_track(side, y, roll)
        local_y = self._rail_local_y(side, track_y)
        rail_z = np.interp(local_y, self.rail.lateral_m, self.rail.vertical_m, np.inf, np.inf)
        return rail_z + track_z, track_y, track_z  # Z_wheel - Z_rail (rail_z is depth, + down)

    def min_gap(self, side: int, y: float, roll: float) -> float:
        return _refined_minimum(self.gaps(side, y, roll)[0])[2]

    def contact(
        self, side: int, y: float, roll: float, flange_root_y: float | None = None
    ) -> _Contact:
        """The contact (least clearance) of one wheel; with flange_root_y, the least clearance
        of the flange alone (wheel-local y below the flange root)."""
        gap, track_y, track_z = self.gaps(side, y, roll)
        if flange_root_y is not None:
            gap = np.where(self.wheel.lateral_m < flange_root_y, gap, np.inf)
        k, u, g = _refined_minimum(gap)
        if not math.isfinite(g):
            raise ValueError(f"no wheel/rail overlap at y = {y:.6g} m: the wheel left the rail")
        j = min(max(k + 1 if u >= 0.0 else k - 1, 0), gap.size - 1)
        w = abs(u)

        def at(values: NDArray) -> float:
            return float((1.0 - w) * values[k] + w * values[j])

        contact_y = at(track_y)
        local_y = self._rail_local_y(side, np.array(contact_y))
        return _Contact(
            gap_m=float(g),
            lateral_track_m=contact_y,
            vertical_track_m=at(track_z),
            wheel_local_y_m=at(self.wheel.lateral_m),
            wheel_local_z_m=at(self.wheel.vertical_m),
            wheel_curvature_per_m=at(self.wheel.curvature_per_m),
            rail_angle_rad=float(np.interp(local_y, self.rail.lateral_m, self.rail.angle_rad)),
            rail_curvature_per_m=float(
                np.interp(local_y, self.rail.lateral_m, self.rail.curvature_per_m)
            ),
        )

    def roll(self, y: float, guess_rad: float = 0.0) -> float:
        """Roll angle at which both wheels have the same clearance (both touch after lowering).

        In flange contact the clearance difference is not monotonic in roll, so several roots
        exist; the physical one is continuous in y: the root nearest ``guess_rad`` (the
        neighbour's roll, extrapolated), found by widening a bracket around it.
        """

        def difference(roll: float) -> float:
            return self.min_gap(0, y, roll) - self.min_gap(1, y, roll)

        d_guess = difference(guess_rad)
        if d_guess == 0.0:
            return guess_rad
        width = _ROLL_BRACKET_START_RAD
        while width <= _ROLL_BRACKET_MAX_RAD:
            roots = []
            for end in (guess_rad - width, guess_rad + width):
                d_end = difference(end)
                if math.isfinite(d_end) and math.isfinite(d_guess) and d_end * d_guess <= 0.0:
                    low, high = sorted((guess_rad, end))
                    roots.append(float(brentq(difference, low, high, xtol=1e-15, rtol=1e-14)))
            if roots:  # the root nearest the guess, whichever side it is on (mirror symmetry)
                return min(roots, key=lambda root: abs(root - guess_rad))
            width *= 2.0
        raise ValueError(f"no roll angle gives contact on both wheels at y = {y:.6g} m")

    def solve(self, y: float, guess_rad: float = 0.0) -> tuple[float, _Contact, _Contact]:
        roll = self.roll(y, guess_rad)
        return roll, self.contact(0, y, roll), self.contact(1, y, roll)


def _node_row(solver: GapSolver, y: float, guess_rad: float) -> tuple[NDArray, list[_Contact]]:
    """Node values at y (Hertz columns still empty) and the two contacts."""
    roll, *contacts = solver.solve(y, guess_rad)
    z = -0.5 * (contacts[0].gap_m + contacts[1].gap_m)  # equal to the root tolerance
    axle_z = solver.r0 + z
    row = np.full(N_FIELDS, np.nan)
    matrix, rhs = np.empty((2, 2)), np.empty(2)
    for side, contact in enumerate(contacts):
        sign = 1.0 if side == 0 else -1.0
        slope = sign * math.tan(contact.rail_angle_rad)  # dZ/dY of the rail at the contact
        matrix[side] = (
            1.0,
            (contact.lateral_track_m - y) + slope * (contact.vertical_track_m - axle_z),
        )
        rhs[side] = slope
        name = _SIDES[side]
        radius = solver.r0 + contact.wheel_local_z_m
        delta = contact.rail_angle_rad
        row[FIELD_INDEX[f"contact_angle_{name}_rad"]] = delta
        row[FIELD_INDEX[f"rolling_radius_{name}_m"]] = radius
        row[FIELD_INDEX[f"contact_lateral_{name}_m"]] = abs(contact.lateral_track_m - y)
        row[FIELD_INDEX[f"wheel_rolling_curvature_{name}_per_m"]] = math.cos(delta) / radius
        row[FIELD_INDEX[f"wheel_transverse_curvature_{name}_per_m"]] = contact.wheel_curvature_per_m
        row[FIELD_INDEX[f"rail_transverse_curvature_{name}_per_m"]] = contact.rail_curvature_per_m
        row[FIELD_INDEX[f"spin_{name}_per_m"]] = sign * math.sin(delta) / radius
        row[FIELD_INDEX[f"wheel_contact_lateral_{name}_m"]] = contact.wheel_local_y_m
    dz_dy, droll_dy = np.linalg.solve(matrix, rhs)
    row[FIELD_INDEX["roll_rad"]] = roll
    row[FIELD_INDEX["z_m"]] = z
    row[FIELD_INDEX["droll_dy_per_m"]] = droll_dy
    row[FIELD_INDEX["dz_dy"]] = dz_dy
    return row, contacts


def _add_hertz(rows: NDArray, y_grid: NDArray) -> None:
    for name in _SIDES:
        col = {base: FIELD_INDEX[f"{base}_{name}{unit}"] for base, unit in PER_WHEEL_FIELDS}
        try:
            rho, theta = hertz_geometry(
                rows[:, col["wheel_rolling_curvature"]],
                rows[:, col["wheel_transverse_curvature"]],
                rows[:, col["rail_transverse_curvature"]],
            )
            a, b = hertz_coefficients(theta)
        except ValueError as error:
            lateral = (
                rows[:, col["wheel_transverse_curvature"]]
                + rows[:, col["rail_transverse_curvature"]]
            )
            worst = float(y_grid[int(np.argmin(lateral))])
            raise ValueError(f"{name} wheel near y = {worst:.6g} m: {error}") from None
        rows[:, col["hertz_rho"]] = rho
        rows[:, col["hertz_theta"]] = theta
        rows[:, col["hertz_a_coeff"]] = a
        rows[:, col["hertz_b_coeff"]] = b
        rows[:, col["axis_ratio"]] = a / b


def _pchip_slopes(y: NDArray, values: NDArray) -> NDArray:
    return PchipInterpolator(y, values, axis=0).derivative()(y)


class ContactGeometry:
    """Precomputed contact geometry table of one pair; see the module docstring.

    Table-level facts (tuples are (left, right)): ``y_grid_m``, ``flange_contact_y_m``,
    ``max_contact_angle_y_m``, ``max_contact_angle_rad``, ``flange_tip_y_m``, ``contact_jumps``
    (y of each contact-point jump), ``centred_rolling_radius_m`` (the report's r0), and
    ``flange_angle_threshold_rad`` (contact angle above which a contact counts as flange contact).
    """

    NOT_STORED = ("pair", "_solver")  # by table_cache: given, and made afresh from the pair

    def __init__(
        self,
        pair: ProfilePair,
        step_m: float | None = None,
        y_max_m: float | None = None,
        flange_angle_threshold_rad: float = DEFAULT_FLANGE_ANGLE_THRESHOLD_RAD,
    ) -> None:
        if step_m is None:
            step_m = default_step_m(pair)
        if not (math.isfinite(step_m) and 1e-6 <= step_m <= 5e-3):
            raise ValueError(f"step must lie in [1e-6, 5e-3] m, got {step_m}")
        if not (math.isfinite(flange_angle_threshold_rad) and 0 < flange_angle_threshold_rad < 1.5):
            raise ValueError("flange angle threshold must lie in (0, 1.5) rad")
        if y_max_m is not None and not (math.isfinite(y_max_m) and y_max_m >= 4.0 * step_m):
            raise ValueError(f"y_max must be finite and at least 4 steps, got {y_max_m}")
        self.pair = pair
        self.flange_angle_threshold_rad = flange_angle_threshold_rad
        solver = GapSolver(pair)
        self._solver = solver
        self.flange_root_y_m = solver.flange_root_y(flange_angle_threshold_rad)
        rows, contact_y, wheel_y = self._solve_grid(solver, step_m, y_max_m)
        count = rows.shape[0]
        y_grid = step_m * (np.arange(count) - (count - 1) // 2)
        self.y_grid_m = y_grid
        z0 = rows[(count - 1) // 2, FIELD_INDEX["z_m"]]
        rows[:, FIELD_INDEX["z_m"]] -= z0
        self.centred_axle_height_m = solver.r0 + z0
        _add_hertz(rows, y_grid)
        for first, second in (("droll_dy_per_m", "d2roll_dy2_per_m2"), ("dz_dy", "d2z_dy2_per_m")):
            rows[:, FIELD_INDEX[second]] = _pchip_slopes(y_grid, rows[:, FIELD_INDEX[first]])
        slopes = _pchip_slopes(y_grid, rows)
        slopes[:, FIELD_INDEX["roll_rad"]] = rows[:, FIELD_INDEX["droll_dy_per_m"]]
        slopes[:, FIELD_INDEX["z_m"]] = rows[:, FIELD_INDEX["dz_dy"]]
        slopes[:, FIELD_INDEX["droll_dy_per_m"]] = rows[:, FIELD_INDEX["d2roll_dy2_per_m2"]]
        slopes[:, FIELD_INDEX["dz_dy"]] = rows[:, FIELD_INDEX["d2z_dy2_per_m"]]
        self._values = np.ascontiguousarray(rows)
        self._slopes = np.ascontiguousarray(slopes)
        self.centred_rolling_radius_m = float(
            rows[(count - 1) // 2, FIELD_INDEX["rolling_radius_left_m"]]
        )
        self.contact_jumps = self._find_jumps(contact_y)
        self._table_facts(rows, wheel_y)

    # -- building -------------------------------------------------------------------------

    @staticmethod
    def _solve_grid(
        solver: GapSolver, step_m: float, y_max_m: float | None
    ) -> tuple[NDArray, NDArray, NDArray]:
        """Rows on a grid symmetric about y = 0, to y_max or past both flange tips + a margin.

        Marches outward from the centre on each side, each roll root continued from the last
        two (linear extrapolation). Returns rows, contact-point track Y (n, 2) and the contact
        points' wheel-local y (n, 2).
        """
        limit = 0.25 * solver.pair.gauge_m
        margin = 0.2 * solver.flange_height_m
        halves: list[list[tuple[NDArray, list[_Contact]]]] = [[], []]
        tip: list[float | None] = [None, None]
        while True:
            for side in (0, 1):
                half = halves[side]
                y = (1.0 if side == 0 else -1.0) * len(half) * step_m
                if abs(y) > limit:
                    raise ValueError(f"flange tip not reached within |y| <= {limit:.4g} m")
                rolls = [row[FIELD_INDEX["roll_rad"]] for row, _ in half[-2:]]
                guess = 2.0 * rolls[1] - rolls[0] if len(rolls) == 2 else (rolls or [0.0])[0]
                half.append(_node_row(solver, y, guess))
                if tip[side] is None and half[-1][1][side].wheel_local_y_m <= solver.apex_y:
                    tip[side] = y
            y_end = (len(halves[0]) - 1) * step_m
            if y_max_m is not None:
                if y_end >= y_max_m - 1e-12:
                    break
            elif all(t is not None and y_end >= abs(t) + margin for t in tip):
                break
        ordered = halves[1][:0:-1] + halves[0]
        rows = np.array([row for row, _ in ordered])
        lateral = np.array([[c.lateral_track_m for c in contacts] for _, contacts in ordered])
        wheel_y = np.array([[c.wheel_local_y_m for c in contacts] for _, contacts in ordered])
        return rows, lateral, wheel_y

    def _solve_at(self, y: float) -> tuple[float, _Contact, _Contact]:
        """Direct solve between grid nodes on the branch the grid follows: the roll continued
        (first order) from the neighbouring node on the centre side, as the outward march does.
        """
        u = (y - self.y_grid_m[0]) / (self.y_grid_m[1] - self.y_grid_m[0])
        k = int(np.clip(math.floor(u) if y >= 0.0 else math.ceil(u), 0, self.y_grid_m.size - 1))
        roll = self._values[k, FIELD_INDEX["roll_rad"]]
        slope = self._values[k, FIELD_INDEX["droll_dy_per_m"]]
        return self._solver.solve(y, float(roll + slope * (y - self.y_grid_m[k])))

    def _two_point_flange(self, jump_y: float, side: int) -> tuple[float, float]:
        """(gap_m, contact angle) of the flange touch in the two-point contact at a jump: the
        state just on the centre side, where the tread still carries the wheel."""
        y = jump_y - math.copysign(_JUMP_TOLERANCE_M, jump_y)
        roll = self._solve_at(y)[0]
        contact = self._solver.contact(side, y, roll, self.flange_root_y_m)
        return contact.gap_m - self._solver.min_gap(side, y, roll), contact.rail_angle_rad

    def _find_jumps(self, contact_y: NDArray) -> tuple[float, ...]:
        """y of every contact-point jump: a cell where a contact moves by more than the threshold
        relative to the wheelset, located by bisection to _JUMP_TOLERANCE_M."""
        y_grid = self.y_grid_m
        threshold = max(10.0 * (y_grid[1] - y_grid[0]), 0.004 * self._solver.r0)
        jumps = []
        for side in (0, 1):
            relative = contact_y[:, side] - y_grid
            for k in np.flatnonzero(np.abs(np.diff(relative)) > threshold):
                low, high = float(y_grid[k]), float(y_grid[k + 1])
                while high - low > _JUMP_TOLERANCE_M:
                    mid = 0.5 * (low + high)
                    moved = self._solve_at(mid)[1 + side].lateral_track_m - mid - relative[k]
                    if abs(moved) < 0.5 * abs(relative[k + 1] - relative[k]):
                        low = mid
                    else:
                        high = mid
                jumps.append(0.5 * (low + high))
        return tuple(sorted(jumps))

    def _table_facts(self, rows: NDArray, wheel_y: NDArray) -> None:
        flange_y, max_y, max_angle, tip_y = [], [], [], []
        apex_y = self._solver.apex_y
        for side, name in enumerate(_SIDES):
            order = np.argsort(self.y_grid_m * (1.0 if side == 0 else -1.0))
            order = order[self.y_grid_m[order] * (1.0 if side == 0 else -1.0) >= 0.0]
            ys = self.y_grid_m[order]
            angles = rows[order, FIELD_INDEX[f"contact_angle_{name}_rad"]]
            flange_y.append(self._flange_contact(ys, wheel_y[order, side] - self.flange_root_y_m))
            k = int(np.argmax(angles))
            span = sorted((ys[max(k - 1, 0)], ys[min(k + 1, ys.size - 1)]))
            best = minimize_scalar(
                lambda y, side=side: -self._solve_at(y)[1 + side].rail_angle_rad,
                bounds=span,
                method="bounded",
                options={"xatol": 1e-8},
            )
            candidates = [(float(-best.fun), float(best.x))]
            for jump in self.contact_jumps:
                if (jump > 0.0) == (side == 0):
                    gap, angle = self._two_point_flange(jump, side)
                    if gap < 1e-5 * self._solver.r0:  # the flange touches: two-point contact
                        candidates.append((angle, jump))
            angle, where = max(candidates)
            max_angle.append(angle)
            max_y.append(where)
            local = wheel_y[order, side] - apex_y
            past = np.flatnonzero(local <= 0.0)
            if past.size == 0 or past[0] == 0:
                tip_y.append(math.nan)
            else:
                j = past[0]
                tip_y.append(float(np.interp(0.0, local[[j, j - 1]], ys[[j, j - 1]])))
        self.flange_contact_y_m = tuple(flange_y)
        self.max_contact_angle_y_m = tuple(max_y)
        self.max_contact_angle_rad = tuple(max_angle)
        self.flange_tip_y_m = tuple(tip_y)

    def _flange_contact(self, ys: NDArray, beyond_root: NDArray) -> float:
        """First y (outward from the centre) with the contact on the flange (wheel-local y past
        the flange root); the jump position when the contact gets there by a jump."""
        on_flange = np.flatnonzero(beyond_root < 0.0)
        if on_flange.size == 0 or on_flange[0] == 0:
            return math.nan
        k = on_flange[0]
        low, high = sorted((ys[k - 1], ys[k]))
        inside = [j for j in self.contact_jumps if low <= j <= high]
        if inside:
            return inside[0]
        return float(np.interp(0.0, beyond_root[[k, k - 1]], ys[[k, k - 1]]))

    # -- use ------------------------------------------------------------------------------

    def kernel_data(self) -> tuple[float, float, NDArray[np.float64], NDArray[np.float64]]:
        """(start_m, step_m, values[n_points, n_fields], slopes[...]) for interpolate_fields."""
        return (
            float(self.y_grid_m[0]),
            float(self.y_grid_m[1] - self.y_grid_m[0]),
            self._values,
            self._slopes,
        )

    def evaluate(self, y_m: ArrayLike) -> ContactState:
        """Contact state at lateral displacement(s) y_m (m, REP-103 + left), any shape."""
        y = np.asarray(y_m, dtype=float)
        if not np.all(np.isfinite(y)):
            raise ValueError("lateral displacement must be finite (NaN or Inf given)")
        if y.size and (y.min() < self.y_grid_m[0] or y.max() > self.y_grid_m[-1]):
            raise ValueError(
                f"lateral displacement outside the table [{self.y_grid_m[0]:.6g}, "
                f"{self.y_grid_m[-1]:.6g}] m"
            )
        flat = np.ascontiguousarray(y.ravel())
        out = np.empty((flat.size, N_FIELDS))
        start, step, values, slopes = self.kernel_data()
        _interpolate_many(flat, start, step, values, slopes, out)
        columns = out.reshape((*y.shape, N_FIELDS))

        def field(name: str) -> NDArray:
            return columns[..., FIELD_INDEX[name]]

        def pair_of(base: str, unit: str) -> NDArray:
            return np.stack([field(f"{base}_{side}{unit}") for side in _SIDES], axis=-1)

        per_wheel = {f"{base}{unit}": pair_of(base, unit) for base, unit in PER_WHEEL_FIELDS}
        wheel_lateral = per_wheel.pop("wheel_contact_lateral_m")
        return ContactState(
            **{name: field(name) for name in SCALAR_FIELDS},
            **per_wheel,
            flange_contact=wheel_lateral < self.flange_root_y_m,
        )

    def flange_climb_height_m(self, y_m: ArrayLike) -> NDArray[np.float64]:
        """Per-wheel rolling radius minus the centred rolling radius r0 (..., 2)."""
        return self.evaluate(y_m).rolling_radius_m - self.centred_rolling_radius_m

    @classmethod
    def from_pair(
        cls,
        pair: ProfilePair,
        step_m: float | None = None,
        y_max_m: float | None = None,
        flange_angle_threshold_rad: float = DEFAULT_FLANGE_ANGLE_THRESHOLD_RAD,
    ) -> ContactGeometry:
        """Cached build: the same pair geometry and settings return the same table."""
        step = default_step_m(pair) if step_m is None else step_m
        return _cached_build(_pair_key(pair), pair, step, y_max_m, flange_angle_threshold_rad)

    @classmethod
    def restored(cls, pair: ProfilePair, state: dict[str, object]) -> ContactGeometry:
        """The table whose attributes but ``NOT_STORED`` are ``state`` (what table_cache
        stores); the solver is made afresh from the pair."""
        table = cls.__new__(cls)
        vars(table).update(state, pair=pair, _solver=GapSolver(pair))
        return table


def _pair_key(pair: ProfilePair) -> str:
    digest = hashlib.sha1()
    for profile in (pair.wheel, pair.rail):
        digest.update(profile.lateral_m.tobytes())
        digest.update(profile.vertical_m.tobytes())
    numbers = (
        pair.gauge_m,
        pair.gauge_height_m,
        pair.back_to_back_m,
        pair.nominal_rolling_radius_m,
        pair.rail_inclination_rad,
    )
    digest.update(np.array(numbers).tobytes())
    return digest.hexdigest()


_CACHE: dict[tuple, ContactGeometry] = {}


def _cached_build(
    key: str, pair: ProfilePair, step_m: float, y_max_m: float | None, threshold: float
) -> ContactGeometry:
    """Once per process in memory, once per machine on disk (table_cache.py)."""
    full_key = (key, step_m, y_max_m, threshold)
    if full_key not in _CACHE:
        settings = {"pair": key, "step_m": step_m, "y_max_m": y_max_m, "threshold_rad": threshold}
        _CACHE[full_key] = table_cache.load_or_build(
            "geometry",
            settings,
            lambda: ContactGeometry(pair, step_m, y_max_m, threshold),
            lambda state: ContactGeometry.restored(pair, state),
        )
    return _CACHE[full_key]


def default_step_m(pair: ProfilePair) -> float:
    """0.5 mm at full scale, scaled with the nominal rolling radius (0.1 mm on the 1/5 rig)."""
    return DEFAULT_STEP_M * min(1.0, pair.nominal_rolling_radius_m / FULL_SCALE_RADIUS_M)


def builtin_geometry(name: str, step_m: float | None = None) -> ContactGeometry:
    """Contact geometry of a built-in pair (profiles.builtin_pair), built once per process and
    step; the default step, given or not (None), is one table."""
    if step_m is not None and step_m == default_step_m(builtin_pair(name)):
        step_m = None
    return _builtin_geometry(name, step_m)


@functools.cache
def _builtin_geometry(name: str, step_m: float | None) -> ContactGeometry:
    return ContactGeometry.from_pair(builtin_pair(name), step_m)
