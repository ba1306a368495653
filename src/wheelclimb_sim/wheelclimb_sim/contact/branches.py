"""Contact branches of each wheel for the elastic contact: tread and flange, against (y_rel, roll).

The rigid table (``geometry.py``) solves roll and vertical position so that both wheels touch
at one point each; here they are free. For one wheel at lateral position ``y_rel`` relative to
its rail (REP-103, + left) and wheelset roll ``phi`` (about +x), the undeformed vertical gap
between the wheel and rail profiles, taken at every wheel sample, has a least value on the
tread (wheel-local y on the field side of the flange root) and one on the flange (the rest):
the two BRANCHES of that wheel, each with its own contact point, angle, rolling radius,
curvatures and Hertz constant. A vertical displacement of the wheelset moves every gap alike, so
the table needs only (y_rel, phi) (docs/contact_geometry.md, "Contact branches"):

    g_ij = gap_m[i, j](y_rel_i, phi) + (z - z_rail_i)        (< 0: the profiles overlap)

``gap_m`` is zero for the tread of the centred wheelset at rest (y = phi = z = 0). The
partial derivatives of the gap at the fixed contact point (the envelope theorem: the least gap
moves with its point frozen),

    d gap / d y_rel = -dZ_rail/dY,     d gap / d phi = (Y_c - y) + dZ_rail/dY (Z_c - Z_axle),

are the contact's kinematics (the report's eqs 3.4-3.5 per contact, as in ``geometry.py``), and
also the table's exact slopes for ``gap_m``. Between the two branch points the largest gap is the
SADDLE: where it lies under the rail the two lobes of overlap have merged, and
:func:`branch_penetrations` shares the overlap so that a branch point crossing the tread/flange
split, or two lobes merging, changes no force abruptly.

Interpolation: bicubic Hermite (C1) on a uniform (y_rel, phi) grid, node slopes exact for the
gap and shape-preserving for the other fields. The contact angle is stored as its departure from
the wheel's surface angle at the contact point turned by the roll, delta - (alpha_w(s) -+ phi)
(zero at a tangency), and the kernel adds back alpha_w at the interpolated wheel coordinate s:
the angle's kinks where the wheel's arcs meet (the flange face's end, where the angle leaves
its 75 deg plateau for the tip arc) then sit at their place on the profile instead of being
rounded across a table cell at any step (alpha_w: cubic Hermite through the wheel's samples,
PCHIP slopes). :func:`evaluate_branches` (numba) is
the kernel the right-hand side calls, :meth:`ContactBranches.evaluate` the same kernel for arrays.
Outside the grid the kernel clamps to the edge (the caller's outcome events end a run before).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import PchipInterpolator

from wheelclimb_sim.contact import table_cache
from wheelclimb_sim.contact.geometry import (
    DEFAULT_FLANGE_ANGLE_THRESHOLD_RAD,
    ContactGeometry,
    GapSolver,
    _pair_key,
    default_step_m,
)
from wheelclimb_sim.contact.hertz import hertz_geometry, hertz_stiffness_coefficient
from wheelclimb_sim.contact.profiles import ProfilePair, builtin_pair

TREAD, FLANGE = 0, 1
N_BRANCHES = 2
BRANCH_FIELDS = (
    "gap_m",
    "contact_angle_rad",
    "rolling_radius_m",
    "contact_lateral_m",  # Y_c - y: lateral lever from the axle centre (signed)
    "contact_vertical_m",  # Z_c - Z_axle: vertical lever from the axle centre (< 0)
    "wheel_rolling_curvature_per_m",
    "wheel_transverse_curvature_per_m",
    "rail_transverse_curvature_per_m",
    "hertz_rho_m",
    "hertz_theta_rad",
    "hertz_stiffness_per_pa",  # C' (m^0.5): N = E* C' delta_n^1.5
    "dgap_dy",
    "dgap_droll_m",
    "wheel_local_y_m",  # the contact's wheel-profile coordinate (+ toward the field)
)
BRANCH_INDEX = {name: index for index, name in enumerate(BRANCH_FIELDS)}
N_BRANCH_FIELDS = len(BRANCH_FIELDS)
SADDLE_COLUMN = N_BRANCHES * N_BRANCH_FIELDS  # the saddle gap follows both branches' columns
N_COLUMNS = SADDLE_COLUMN + 1
#: Roll range of the table (rad): flange climb to the tip rolls a wheelset by flange height over
#: gauge, 0.018 rad at both scales; twice that is kept.
ROLL_RANGE_RAD = 0.04
#: Every how many of the rigid solver's wheel samples the branch search uses (3.6 um apart on
#: the rig's wheel, 18 um at full scale, before the parabola refines the least gap).
_WHEEL_SAMPLE_STRIDE = 4
#: Gaps are capped (fraction of the flange height) so far-off points keep finite table values.
_GAP_CAP_FLANGE_HEIGHTS = 1.0
#: Floor of the lateral relative curvature for Hertz where a branch point is not a true
#: minimum (an end of its branch's wheel region, or conforming surfaces), as a fraction of the
#: rolling curvature; such points carry no overlap of their own (branch_penetrations).
_LATERAL_CURVATURE_FLOOR = 1.0e-3
_THETA_MARGIN_RAD = 1.1e-2  # inside the Hertz coefficient table's (0.01, pi - 0.01)


def column(branch: int, name: str) -> int:
    """Column of field ``name`` of ``branch`` in the kernel's output row."""
    return branch * N_BRANCH_FIELDS + BRANCH_INDEX[name]


_ANGLE_COLUMNS = (column(TREAD, "contact_angle_rad"), column(FLANGE, "contact_angle_rad"))
_WHEEL_Y_COLUMNS = (column(TREAD, "wheel_local_y_m"), column(FLANGE, "wheel_local_y_m"))


# ---------------------------------------------------------------------------------------------
# Kernels


@numba.njit(cache=True)
def _hermite_basis(t, h):
    t2 = t * t
    t3 = t2 * t
    return (
        2.0 * t3 - 3.0 * t2 + 1.0,
        (t3 - 2.0 * t2 + t) * h,
        3.0 * t2 - 2.0 * t3,
        (t3 - t2) * h,
    )


@numba.njit(cache=True)
def _cell(value, start, step, n):
    u = (value - start) / step
    if u <= 0.0:
        u = 0.0
    elif u >= n - 1:
        u = n - 1.0
    k = min(int(u), n - 2)
    return k, u - k


@numba.njit(cache=True)
def _surface_angle_rad(wheel_y_m, wheel_angle_rad, wheel_angle_slope, side, local_y_m, roll_rad):
    """The wheel's surface angle at wheel-local ``local_y_m`` in the track frame (rolled): cubic
    Hermite (C1) through the wheel's samples with their (PCHIP) slopes, clamped at its ends."""
    n = wheel_y_m.shape[0]
    k = min(max(np.searchsorted(wheel_y_m, local_y_m) - 1, 0), n - 2)
    h = wheel_y_m[k + 1] - wheel_y_m[k]
    a0, a1, b0, b1 = _hermite_basis(min(max((local_y_m - wheel_y_m[k]) / h, 0.0), 1.0), h)
    angle = (
        a0 * wheel_angle_rad[k] + a1 * wheel_angle_slope[k]
        + b0 * wheel_angle_rad[k + 1] + b1 * wheel_angle_slope[k + 1]
    )  # fmt: skip
    return angle + (1.0 - 2.0 * side) * roll_rad


@numba.njit(cache=True)
def _surface_angles(wheel_y_m, wheel_angle_rad, wheel_angle_slope, side, local_y_m, roll_rad):
    """:func:`_surface_angle_rad` of each (local_y_m, roll_rad) pair (1-D arrays)."""
    out = np.empty(local_y_m.shape[0])
    for k in range(out.shape[0]):
        out[k] = _surface_angle_rad(
            wheel_y_m, wheel_angle_rad, wheel_angle_slope, side, local_y_m[k], roll_rad[k]
        )
    return out


def _slope_angle(angle_rad):
    """``angle_rad`` as the slope angle of a line, in [-pi/2, pi/2) (the rail angles' range)."""
    return (angle_rad + 0.5 * math.pi) % math.pi - 0.5 * math.pi


_slope_angle_kernel = numba.njit(cache=True)(_slope_angle)


@numba.njit(cache=True)
def evaluate_branches(
    table, y0_m, dy_m, roll0_rad, droll_rad, wheel_y_m, wheel_angle_rad, wheel_angle_slope,
    side, y_rel_m, roll_rad, out,
):  # fmt: skip
    """Both branches of wheel ``side`` at (y_rel, roll) into ``out[N_COLUMNS]`` (bicubic C1).

    ``table[side, iy, iroll, d, column]`` holds node values (d = 0), d/dy (1), d/droll (2) and
    d2/dy droll (3) on the uniform grid ``y0 + iy dy``, ``roll0 + iroll droll``; clamped at
    its edges. The angle columns hold the departure from the wheel's surface angle
    (``wheel_angle_rad`` and its slope at ascending ``wheel_y_m``), added back here (module
    docstring).
    """
    ny = table.shape[1]
    nr = table.shape[2]
    i, t = _cell(y_rel_m, y0_m, dy_m, ny)
    j, u = _cell(roll_rad, roll0_rad, droll_rad, nr)
    a0, a1, b0, b1 = _hermite_basis(t, dy_m)
    c0, c1, d0, d1 = _hermite_basis(u, droll_rad)
    n00 = table[side, i, j]
    n10 = table[side, i + 1, j]
    n01 = table[side, i, j + 1]
    n11 = table[side, i + 1, j + 1]
    for col in range(table.shape[4]):
        out[col] = (
            c0 * (a0 * n00[0, col] + a1 * n00[1, col] + b0 * n10[0, col] + b1 * n10[1, col])
            + c1 * (a0 * n00[2, col] + a1 * n00[3, col] + b0 * n10[2, col] + b1 * n10[3, col])
            + d0 * (a0 * n01[0, col] + a1 * n01[1, col] + b0 * n11[0, col] + b1 * n11[1, col])
            + d1 * (a0 * n01[2, col] + a1 * n01[3, col] + b0 * n11[2, col] + b1 * n11[3, col])
        )
    clamped_roll = roll0_rad + (j + u) * droll_rad
    for branch in range(N_BRANCHES):
        out[_ANGLE_COLUMNS[branch]] = _slope_angle_kernel(
            out[_ANGLE_COLUMNS[branch]]
            + _surface_angle_rad(
                wheel_y_m,
                wheel_angle_rad,
                wheel_angle_slope,
                side,
                out[_WHEEL_Y_COLUMNS[branch]],
                clamped_roll,
            )
        )


@numba.njit(cache=True)
def branch_penetrations(tread_gap_m, flange_gap_m, saddle_gap_m, shift_m):
    """Vertical overlaps (>= 0) of the tread and flange branches after the shift z - z_rail.

    Apart (saddle above the rail): each branch's own overlap, max(0, -(g_j + shift)). Merged
    (the saddle under the rail by c = -(saddle + shift) > 0, one patch from tread to flange):
    each lobe keeps its depth below the saddle, p_j = saddle - g_j, and the common part c is
    shared in the proportion (p_j + c) : (p_k + c). Both forms agree at c = 0; the result is
    Lipschitz in every input (constant 2), so no force jumps when load passes from tread to
    flange, when a branch point crosses the split, or when the lobes merge.
    """
    common = -(saddle_gap_m + shift_m)
    if common <= 0.0:
        return max(0.0, -(tread_gap_m + shift_m)), max(0.0, -(flange_gap_m + shift_m))
    p_tread = max(0.0, saddle_gap_m - tread_gap_m)
    p_flange = max(0.0, saddle_gap_m - flange_gap_m)
    w_tread = (p_tread + common) / (p_tread + p_flange + 2.0 * common)
    return p_tread + w_tread * common, p_flange + (1.0 - w_tread) * common


@numba.njit(cache=True)
def _evaluate_many(
    table, y0, dy, r0, dr, wheel_y, wheel_angle, wheel_slope, side, y_rel, roll, out
):
    for k in range(y_rel.shape[0]):
        evaluate_branches(
            table, y0, dy, r0, dr, wheel_y, wheel_angle, wheel_slope, side, y_rel[k], roll[k],
            out[k],
        )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# Building


@dataclass(frozen=True)
class BranchState:
    """Both branches of one wheel at one or more (y_rel, roll): fields of shape (..., 2)."""

    fields: dict[str, NDArray[np.float64]]  # BRANCH_FIELDS -> (..., N_BRANCHES)
    saddle_gap_m: NDArray[np.float64]

    def __getattr__(self, name: str) -> NDArray[np.float64]:
        try:
            return self.fields[name]
        except KeyError:
            raise AttributeError(name) from None


def _slot_minimum(gap: NDArray, mask: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Per row of ``gap`` (n_y, n_samples): index k of the least gap among ``mask`` samples, the
    neighbour j and weight w toward it of the parabola's vertex, and the vertex gap."""
    masked = np.where(mask, gap, np.inf)
    rows = np.arange(gap.shape[0])
    k = np.argmin(masked, axis=1)
    last = gap.shape[1] - 1
    km, kp = np.maximum(k - 1, 0), np.minimum(k + 1, last)
    g0, gm, gp = masked[rows, k], masked[rows, km], masked[rows, kp]
    with np.errstate(invalid="ignore"):
        curvature = gm - 2.0 * g0 + gp
        inner = (k > 0) & (k < last) & np.isfinite(gm + gp) & (curvature > 0.0)
        u = np.where(inner, 0.5 * (gm - gp) / np.where(inner, curvature, 1.0), 0.0)
        vertex = np.where(inner, g0 - 0.25 * (gm - gp) * u, g0)
    j = np.where(u >= 0.0, kp, km)
    return k, j, np.abs(u), vertex


def _saddles(gap: NDArray, k_tread: NDArray, k_flange: NDArray) -> NDArray:
    """Largest gap between the two branch points of each row."""
    out = np.empty(gap.shape[0])
    for row, (a, b) in enumerate(zip(k_tread, k_flange, strict=True)):
        lo, hi = (a, b) if a <= b else (b, a)
        out[row] = gap[row, lo : hi + 1].max()
    return out


class ContactBranches:
    """Tread and flange branch tables of both wheels of one pair (module docstring).

    Facts: ``y_grid_m``, ``roll_grid_rad``, ``split_wheel_y_m`` (wheel-local y of the
    tread/flange split, the flange root), ``flange_max_angle_rad`` (the flange's largest
    surface angle, the 75 deg face), ``flange_max_angle_wheel_y_m`` (wheel-local y where the
    flange leaves that angle toward its tip: the maximum-angle point of item 6),
    ``flange_tip_wheel_y_m``, ``centred_rolling_radius_m`` and ``flange_height_m``.
    """

    NOT_STORED = ("pair",)  # by table_cache: given

    def __init__(
        self,
        pair: ProfilePair,
        y_step_m: float | None = None,
        roll_step_rad: float | None = None,
        flange_angle_threshold_rad: float = DEFAULT_FLANGE_ANGLE_THRESHOLD_RAD,
    ) -> None:
        if y_step_m is None:
            y_step_m = default_steps(pair)[0]
        if roll_step_rad is None:
            roll_step_rad = default_roll_step_rad(pair, y_step_m)
        if not (math.isfinite(y_step_m) and 1e-6 <= y_step_m <= 5e-3):
            raise ValueError(f"y step must lie in [1e-6, 5e-3] m, got {y_step_m}")
        if not (math.isfinite(roll_step_rad) and 1e-5 <= roll_step_rad <= 1e-2):
            raise ValueError(f"roll step must lie in [1e-5, 1e-2] rad, got {roll_step_rad}")
        self.pair = pair
        solver = GapSolver(pair)
        self.split_wheel_y_m = solver.flange_root_y(flange_angle_threshold_rad)
        self.flange_height_m = solver.flange_height_m
        self.flange_tip_wheel_y_m = solver.apex_y
        wheel = solver.wheel
        face = (wheel.lateral_m < self.split_wheel_y_m) & (wheel.lateral_m > solver.apex_y)
        self.flange_max_angle_rad = self.flange_max_angle_wheel_y_m = math.nan  # no flange
        if face.any():
            self.flange_max_angle_rad = float(wheel.angle_rad[face].max())
            near_max = face & (wheel.angle_rad >= self.flange_max_angle_rad - 1e-3)
            self.flange_max_angle_wheel_y_m = float(wheel.lateral_m[near_max].min())
        rigid = ContactGeometry.from_pair(pair)  # its y range: past both flange tips
        y_half = 1.2 * rigid.y_grid_m[-1]
        ny = 2 * math.ceil(y_half / y_step_m) + 1
        nr = 2 * math.ceil(ROLL_RANGE_RAD / roll_step_rad) + 1
        self.y_grid_m = y_step_m * (np.arange(ny) - (ny - 1) // 2)
        self.roll_grid_rad = roll_step_rad * (np.arange(nr) - (nr - 1) // 2)
        values = np.empty((2, ny, nr, N_COLUMNS))
        for side in (0, 1):
            for j, roll in enumerate(self.roll_grid_rad):
                values[side, :, j] = self._rows(solver, side, float(roll))
        centre = values[0, (ny - 1) // 2, (nr - 1) // 2, column(TREAD, "gap_m")]
        for branch in (TREAD, FLANGE):
            values[..., column(branch, "gap_m")] -= centre
        values[..., SADDLE_COLUMN] -= centre
        self.wheel_y_m, order = np.unique(wheel.lateral_m, return_index=True)  # ascending
        # Continuous where the profile's tangent turns past vertical (angles are mod pi).
        self.wheel_angle_rad = np.unwrap(wheel.angle_rad[order], period=math.pi)
        self.wheel_angle_slope = PchipInterpolator(self.wheel_y_m, self.wheel_angle_rad)(
            self.wheel_y_m, 1
        )
        roll_at = np.broadcast_to(self.roll_grid_rad, (ny, nr)).ravel()
        for side in (0, 1):
            for branch in (TREAD, FLANGE):
                angle = values[side, ..., column(branch, "contact_angle_rad")]
                wheel_y = values[side, ..., column(branch, "wheel_local_y_m")].ravel()
                surface = _surface_angles(*self._wheel_angle_data(), side, wheel_y, roll_at)
                angle[:] = _slope_angle(angle - surface.reshape(ny, nr))
        self.centred_rolling_radius_m = float(
            values[0, (ny - 1) // 2, (nr - 1) // 2, column(TREAD, "rolling_radius_m")]
        )
        self._table = _hermite_table(values, self.y_grid_m, self.roll_grid_rad)

    def _rows(self, solver: GapSolver, side: int, roll: float) -> NDArray:
        """Table rows of one side at one roll, for every y of the grid."""
        every = slice(None, None, _WHEEL_SAMPLE_STRIDE)
        wheel, rail = solver.wheel, solver.rail
        wheel_y, wheel_z = wheel.lateral_m[every], wheel.vertical_m[every]
        wheel_curvature = wheel.curvature_per_m[every]
        on_flange = wheel_y < self.split_wheel_y_m
        ws_y, ws_z = (coordinate[every] for coordinate in solver._wheelset_frame[side])
        c, s = math.cos(roll), math.sin(roll)
        track_y = (c * ws_y - s * ws_z)[None, :] + self.y_grid_m[:, None]
        track_z = s * ws_y + c * ws_z + solver.r0
        local_y = solver._rail_local_y(side, track_y)
        rail_depth = np.interp(local_y, rail.lateral_m, rail.vertical_m, np.inf, np.inf)
        gap = rail_depth + track_z[None, :]
        cap = _GAP_CAP_FLANGE_HEIGHTS * solver.flange_height_m
        rows = np.empty((self.y_grid_m.size, N_COLUMNS))
        sign = 1.0 if side == 0 else -1.0
        k_of = {}
        for branch, mask in ((TREAD, ~on_flange), (FLANGE, on_flange)):
            k, j, w, vertex = _slot_minimum(gap, mask[None, :])
            k_of[branch] = k
            rows_idx = np.arange(gap.shape[0])

            def at(values: NDArray, k=k, j=j, w=w, rows_idx=rows_idx) -> NDArray:
                v = values if values.ndim == 2 else np.broadcast_to(values, gap.shape)
                return (1.0 - w) * v[rows_idx, k] + w * v[rows_idx, j]

            contact_y = at(track_y)
            contact_z = at(track_z)
            rail_local = solver._rail_local_y(side, contact_y)
            delta = np.interp(rail_local, rail.lateral_m, rail.angle_rad)
            rail_curvature = np.interp(rail_local, rail.lateral_m, rail.curvature_per_m)
            radius = solver.r0 + at(wheel_z)
            wheel_transverse = at(wheel_curvature)
            rolling = np.cos(delta) / radius
            lateral = np.maximum(
                wheel_transverse + rail_curvature, _LATERAL_CURVATURE_FLOOR * rolling
            )
            rho, theta = hertz_geometry(rolling, lateral, 0.0)
            theta = np.clip(theta, _THETA_MARGIN_RAD, math.pi - _THETA_MARGIN_RAD)
            slope = sign * np.tan(delta)  # dZ/dY of the rail at the contact
            lever_y = contact_y - self.y_grid_m
            lever_z = contact_z - solver.r0
            capped = ~(vertex < cap)  # far off (or no rail below): constant, never in contact
            slope = np.where(capped, 0.0, slope)
            lever_for_roll = np.where(capped, 0.0, lever_y + slope * lever_z)
            fields = {
                "gap_m": np.where(capped, cap, vertex),
                "contact_angle_rad": delta,
                "rolling_radius_m": radius,
                "contact_lateral_m": lever_y,
                "contact_vertical_m": lever_z,
                "wheel_rolling_curvature_per_m": rolling,
                "wheel_transverse_curvature_per_m": wheel_transverse,
                "rail_transverse_curvature_per_m": rail_curvature,
                "hertz_rho_m": rho,
                "hertz_theta_rad": theta,
                "hertz_stiffness_per_pa": hertz_stiffness_coefficient(rho, theta),
                "dgap_dy": -slope,
                "dgap_droll_m": lever_for_roll,
                "wheel_local_y_m": at(wheel_y),
            }
            for name, value in fields.items():
                rows[:, column(branch, name)] = value
        saddle = _saddles(np.minimum(gap, cap), k_of[TREAD], k_of[FLANGE])
        rows[:, SADDLE_COLUMN] = saddle
        return rows

    # -- use ------------------------------------------------------------------------------

    def _wheel_angle_data(self) -> tuple[NDArray, NDArray, NDArray]:
        return self.wheel_y_m, self.wheel_angle_rad, self.wheel_angle_slope

    def kernel_data(self) -> tuple:
        """(table, y0_m, dy_m, roll0_rad, droll_rad, wheel_y_m, wheel_angle_rad,
        wheel_angle_slope) for :func:`evaluate_branches`."""
        y, r = self.y_grid_m, self.roll_grid_rad
        steps = float(y[0]), float(y[1] - y[0]), float(r[0]), float(r[1] - r[0])
        return self._table, *steps, *self._wheel_angle_data()

    def evaluate(self, y_rel_m: ArrayLike, roll_rad: ArrayLike, side: int) -> BranchState:
        """Both branches of wheel ``side`` (0 left, 1 right) at (y_rel, roll), any shapes."""
        if side not in (0, 1):
            raise ValueError(f"side must be 0 (left) or 1 (right), got {side!r}")
        y, roll = np.broadcast_arrays(
            np.asarray(y_rel_m, dtype=float), np.asarray(roll_rad, dtype=float)
        )
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(roll))):
            raise ValueError("lateral position and roll must be finite (NaN or Inf given)")
        for name, value, grid in (("y_rel", y, self.y_grid_m), ("roll", roll, self.roll_grid_rad)):
            if value.size and (value.min() < grid[0] or value.max() > grid[-1]):
                raise ValueError(f"{name} outside the table [{grid[0]:.6g}, {grid[-1]:.6g}]")
        out = np.empty((y.size, N_COLUMNS))
        _evaluate_many(*self.kernel_data(), side, y.ravel().copy(), roll.ravel().copy(), out)
        out = out.reshape((*y.shape, N_COLUMNS))
        fields = {
            name: np.stack([out[..., column(b, name)] for b in (TREAD, FLANGE)], axis=-1)
            for name in BRANCH_FIELDS
        }
        return BranchState(fields, out[..., SADDLE_COLUMN])

    @classmethod
    def from_pair(cls, pair: ProfilePair, step_scale: float = 1.0) -> ContactBranches:
        """Cached build at the default steps times ``step_scale``."""
        if not (math.isfinite(step_scale) and 0.05 <= step_scale <= 20.0):
            raise ValueError(f"contact step scale must lie in [0.05, 20], got {step_scale}")
        return _cached_build(_pair_key(pair), pair, float(step_scale))

    @classmethod
    def restored(cls, pair: ProfilePair, state: dict[str, object]) -> ContactBranches:
        """The tables whose attributes but ``NOT_STORED`` are ``state`` (what table_cache
        stores)."""
        tables = cls.__new__(cls)
        vars(tables).update(state, pair=pair)
        return tables


#: The y step as a fraction of the rigid table's (geometry.default_step_m): 0.05 mm on the rig,
#: 0.25 mm at full scale, so that the 75 deg face (0.21 mm wide on the rig) spans four cells; at
#: two its end was rounded (74.3-74.7 deg) and climbs reaching it moved their peak |y| by up to
#: 3.9 % with the steps halved (docs/validation.md, "Converged truth").
Y_STEP_FRACTION = 0.5


def default_steps(pair: ProfilePair, step_scale: float = 1.0) -> tuple[float, float]:
    """The tables' (y step m, roll step rad), each the default times ``step_scale``."""
    y_step_m = Y_STEP_FRACTION * default_step_m(pair)
    return y_step_m * step_scale, default_roll_step_rad(pair, y_step_m) * step_scale


def default_roll_step_rad(pair: ProfilePair, y_step_m: float) -> float:
    """Roll step: 4 y_step / gauge (0.7 mrad at both scales by default), where a wheel's
    contact moves by about twice the y step; the gap's exact roll slope keeps the Hermite error
    far below."""
    return 4.0 * y_step_m / pair.gauge_m


def _hermite_table(values: NDArray, y: NDArray, roll: NDArray) -> NDArray:
    """Node values and slopes (d/dy, d/droll, cross) for the bicubic kernel, table layout.

    The gap takes its exact slopes (and the roll difference of its y slope as the cross term);
    the other fields take shape-preserving (PCHIP) slopes along each axis and no cross term, so
    that, e.g., the wheel coordinate of the flange point, whose slope changes where the point
    passes from the root arc to the face and on to the tip arc, never overshoots.
    """
    d_y = PchipInterpolator(y, values, axis=1).derivative()(y)
    d_r = PchipInterpolator(roll, values, axis=2).derivative()(roll)
    cross = np.zeros_like(values)
    for branch in (TREAD, FLANGE):
        gap = column(branch, "gap_m")
        d_y[..., gap] = values[..., column(branch, "dgap_dy")]
        d_r[..., gap] = values[..., column(branch, "dgap_droll_m")]
        cross[..., gap] = np.gradient(d_y[..., gap], roll, axis=2)
    return np.ascontiguousarray(np.stack((values, d_y, d_r, cross), axis=3))


_CACHE: dict[tuple[str, float], ContactBranches] = {}


def _cached_build(key: str, pair: ProfilePair, step_scale: float) -> ContactBranches:
    """Once per process in memory, once per machine on disk (table_cache.py)."""
    if (key, step_scale) not in _CACHE:
        y_step, roll_step = default_steps(pair, step_scale)
        settings = {"pair": key, "y_step_m": y_step, "roll_step_rad": roll_step}
        _CACHE[key, step_scale] = table_cache.load_or_build(
            "branches",
            settings,
            lambda: ContactBranches(pair, y_step, roll_step),
            lambda state: ContactBranches.restored(pair, state),
        )
    return _CACHE[key, step_scale]


@functools.cache
def builtin_branches(name: str, step_scale: float = 1.0) -> ContactBranches:
    """Branch tables of a built-in pair (profiles.builtin_pair), once per process and scale."""
    return ContactBranches.from_pair(builtin_pair(name), step_scale)
