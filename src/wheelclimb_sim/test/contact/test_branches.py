"""Contact branches: closed forms on a cone, agreement with the rigid two-point solution, the
flange branch of the report's pair, slopes, symmetry, the kernel, and the overlap sharing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cone_pair import LAMBDA, cone_on_crown
from wheelclimb_sim.contact import branches as cb
from wheelclimb_sim.contact.geometry import GapSolver, builtin_geometry


@pytest.fixture(scope="module")
def cone() -> cb.ContactBranches:
    return cb.ContactBranches(cone_on_crown(), y_step_m=5e-4, roll_step_rad=2e-3)


@pytest.fixture(scope="module")
def full() -> cb.ContactBranches:
    return cb.builtin_branches("full_scale")


def test_cone_tread_gap_and_angles_closed_forms(cone):
    # A cone's surface is a straight line: shifting it by y lowers the gap by its slope,
    # gap_left = -lambda y, gap_right = +lambda y; rolling it by phi turns its slope angle by
    # phi, so the contact angles are atan(lambda) +- phi (left/right).
    y = np.linspace(-0.006, 0.006, 25)
    left, right = cone.evaluate(y, 0.0, 0), cone.evaluate(y, 0.0, 1)
    np.testing.assert_allclose(left.gap_m[:, cb.TREAD], -LAMBDA * y, atol=2e-8)
    np.testing.assert_allclose(right.gap_m[:, cb.TREAD], LAMBDA * y, atol=2e-8)
    roll = np.linspace(-0.02, 0.02, 9)
    angle_left = cone.evaluate(0.0, roll, 0).contact_angle_rad[:, cb.TREAD]
    angle_right = cone.evaluate(0.0, roll, 1).contact_angle_rad[:, cb.TREAD]
    np.testing.assert_allclose(angle_left, math.atan(LAMBDA) + roll, atol=2e-5)
    np.testing.assert_allclose(angle_right, math.atan(LAMBDA) - roll, atol=2e-5)


def test_flangeless_wheel_has_no_flange_facts_and_a_distant_flange_branch(cone):
    assert math.isnan(cone.flange_max_angle_rad)
    state = cone.evaluate(0.0, 0.0, 0)
    assert state.gap_m[cb.FLANGE] > 1e-3  # capped far away: never in contact


@pytest.mark.parametrize("name", ["full_scale", "scale_rig"])
def test_branches_touch_where_the_rigid_two_point_solution_touches(name):
    # Independent reference: the rigid table solves roll and z so that each wheel's least gap is
    # zero (root finding, geometry.py). At its (y, roll, z) the lower branch gap + z must vanish
    # on both wheels, to 2 % of the Hertz approach at the tread (12.8 um on the rig, ~90 um at
    # full scale; elastic-contact.md), with the same contact angle. Cells at the rigid table's
    # contact jump are left out: the rigid table interpolates across the jump there.
    rigid, table = builtin_geometry(name), cb.builtin_branches(name)
    step = rigid.y_grid_m[1] - rigid.y_grid_m[0]
    y = np.linspace(-0.95, 0.95, 1501) * rigid.y_grid_m[-1]
    keep = np.all([np.abs(y - jump) > 2 * step for jump in rigid.contact_jumps], axis=0)
    y = y[keep]
    state = rigid.evaluate(y)
    tolerance = 0.02 * (12.8e-6 if name == "scale_rig" else 90e-6)
    for side in (0, 1):
        found = table.evaluate(y, state.roll_rad, side)
        lower = np.argmin(found.gap_m, axis=-1)
        gap = np.take_along_axis(found.gap_m, lower[:, None], -1)[:, 0] + state.z_m
        angle = np.take_along_axis(found.contact_angle_rad, lower[:, None], -1)[:, 0]
        assert np.max(np.abs(gap)) < tolerance
        np.testing.assert_allclose(angle, state.contact_angle_rad[:, side], atol=math.radians(0.1))


def test_flange_branch_rises_to_the_face_angle_and_falls_on_the_tip(full):
    # The report's AAR 1:20 wheel has a 75 deg flange face; past the face, on the tip arc, the
    # angle falls to zero at the apex (contact_geometry.md). Beyond the rigid table's tread-to-
    # flange jump the flange is the lower branch, a true tangency; along y (roll 0) its angle is
    # unimodal with its peak at the face angle (shape-preserving interpolation: no overshoot).
    assert math.degrees(full.flange_max_angle_rad) == pytest.approx(75.0, abs=0.05)
    jump = max(builtin_geometry("full_scale").contact_jumps)
    y = np.linspace(jump, full.y_grid_m[-1], 4000)
    flange = full.evaluate(y, 0.0, 0)
    angle = flange.contact_angle_rad[:, cb.FLANGE]
    peak = int(np.argmax(angle))
    assert angle[peak] == pytest.approx(full.flange_max_angle_rad, abs=math.radians(0.05))
    # To the scatter of the profile's own sampled surface angle on the face (4e-5 rad), which
    # the flange angle follows (the table stores its departure from it).
    assert np.all(np.diff(angle[: peak + 1]) > -1e-4)
    assert np.all(np.diff(angle[peak:]) < 1e-4)
    wheel_y = flange.wheel_local_y_m[:, cb.FLANGE]
    assert wheel_y[peak] > full.flange_max_angle_wheel_y_m - 0.5e-3  # the face, not the tip
    near_apex = np.abs(wheel_y - full.flange_tip_wheel_y_m) < 1e-3
    assert near_apex.any() and np.all(np.abs(angle[near_apex]) < math.radians(10.0))


def test_flange_point_near_the_maximum_angle_point_is_the_direct_solves():
    # The 'passed the maximum-angle point' event reads the flange point's wheel coordinate from
    # the table. Reference: the direct least-gap search on every wheel sample (GapSolver, four
    # times the table's density, no interpolation) on the rig's climbing (right) wheel, over the
    # (y_rel, roll) patch of its flange climb. Where the point is within 30 um of the face's end
    # the table's error stays below a quarter of the kink's jump across one cell (20 um: the
    # coordinate's slope falls from 1 on the face to R_tip / (R_tip + R_corner) = 0.6 on the tip
    # arc, 0.4 x 100 um along y plus 35 um/mrad x 1.4 mrad along roll, over 4), its median below
    # the 5 um the table's wheel samples lie apart on the face: far below the 40-115 um by which
    # climbs at different table steps differ (validation.md, "Converged truth").
    table = cb.builtin_branches("scale_rig")
    solver = GapSolver(table.pair)
    y = np.linspace(-2.6e-3, -1.2e-3, 57)
    roll = np.linspace(-0.014, 0.002, 17)
    direct = np.array(
        [[solver.contact(1, a, b, table.split_wheel_y_m).wheel_local_y_m for b in roll] for a in y]
    )
    near = np.abs(direct - table.flange_max_angle_wheel_y_m) < 30e-6
    assert near.sum() > 20  # the patch holds the face's end
    grid_y, grid_roll = np.meshgrid(y, roll, indexing="ij")
    found = table.evaluate(grid_y, grid_roll, 1).wheel_local_y_m[..., cb.FLANGE]
    error = np.abs(found - direct)[near]
    assert np.max(error) < 20e-6
    assert np.median(error) < 5e-6


def test_flange_angle_keeps_the_face_angle_up_to_the_faces_end():
    # The flange angle has a kink where the contact leaves the 75 deg face for the tip arc (the
    # wheel's curvature jumps from 0 to 350 1/m); interpolated across a table cell it was rounded
    # by up to 0.4-0.5 deg at the rig's default steps (0.26 deg at half steps) on the face's last
    # 30 um, and climbs that linger there moved with the steps (validation.md, "Converged
    # truth"). Stored relative to the wheel's surface angle at the contact point, it keeps the
    # direct solve's angle (GapSolver on every wheel sample, no interpolation) to 0.1 deg: the
    # direct solve itself scatters by 0.04 deg about the face angle plus roll (its least gap
    # found among the wheel's samples). Same patch as the test above.
    table = cb.builtin_branches("scale_rig")
    solver = GapSolver(table.pair)
    rng = np.random.default_rng(1)
    y, roll = rng.uniform(-2.35e-3, -2.0e-3, 600), rng.uniform(-4e-3, 0.0, 600)
    direct = [solver.contact(1, a, b, table.split_wheel_y_m) for a, b in zip(y, roll, strict=True)]
    from_end = np.array([c.wheel_local_y_m for c in direct]) - table.flange_max_angle_wheel_y_m
    on_face_end = (from_end > 0.0) & (from_end < 30e-6)
    assert on_face_end.sum() > 20
    angle = table.evaluate(y, roll, 1).contact_angle_rad[:, cb.FLANGE]
    error = angle - np.array([c.rail_angle_rad for c in direct])
    assert np.max(np.abs(error[on_face_end])) < math.radians(0.1)


def test_gap_slopes_are_the_tables_derivatives(full):
    # The envelope-theorem slopes stored with each branch are the gap interpolant's derivatives
    # at the nodes (by construction) and, between nodes, to the interpolation error
    # of the slope field: within 1 % at nine in ten random points (larger only in the cells
    # where a branch point passes the tread/flange split or a profile's arc ends).
    rng = np.random.default_rng(3)
    for side in (0, 1):
        iy = rng.integers(5, full.y_grid_m.size - 5, 30)
        ir = rng.integers(5, full.roll_grid_rad.size - 5, 30)
        y, roll = full.y_grid_m[iy], full.roll_grid_rad[ir]
        for at_nodes in (True, False):
            h = 1e-10 if at_nodes else 1e-7  # across a C1 (not C2) node: keep h small
            if not at_nodes:
                y = y + rng.uniform(0.0, 1.0, y.size) * (full.y_grid_m[1] - full.y_grid_m[0])
                roll = roll + rng.uniform(0.0, 1.0, y.size) * 1e-3
            base = full.evaluate(y, roll, side)
            dy = full.evaluate(y + h, roll, side).gap_m - full.evaluate(y - h, roll, side).gap_m
            dr = full.evaluate(y, roll + h, side).gap_m - full.evaluate(y, roll - h, side).gap_m
            for numeric, stored in (
                (dy / (2 * h), base.dgap_dy),
                (dr / (2 * h), base.dgap_droll_m),
            ):
                error = np.abs(numeric - stored) / (np.abs(stored) + 1e-2)
                if at_nodes:
                    assert np.max(error) < 1e-4
                else:
                    assert np.quantile(error, 0.9) < 0.01


def test_wheels_are_mirror_images(full):
    y = np.linspace(-0.05, 0.05, 41)
    roll = np.linspace(0.03, -0.03, 41)
    left, right = full.evaluate(y, roll, 0), full.evaluate(-y, -roll, 1)
    np.testing.assert_allclose(left.gap_m, right.gap_m, atol=1e-9)
    np.testing.assert_allclose(left.contact_angle_rad, right.contact_angle_rad, atol=1e-7)
    np.testing.assert_allclose(left.contact_lateral_m, -right.contact_lateral_m, atol=1e-9)
    np.testing.assert_allclose(left.dgap_dy, -right.dgap_dy, atol=1e-6)
    np.testing.assert_allclose(left.dgap_droll_m, -right.dgap_droll_m, atol=1e-7)
    np.testing.assert_allclose(left.saddle_gap_m, right.saddle_gap_m, atol=1e-9)


def test_kernel_is_c1_across_nodes_and_clamps(full):
    data = full.kernel_data()
    table, y0, dy, r0 = data[:4]
    out = np.empty(cb.N_COLUMNS)

    def at(y: float, roll: float) -> np.ndarray:
        cb.evaluate_branches(*data, 0, y, roll, out)
        return out.copy()

    def node(i: int, j: int) -> np.ndarray:
        # The stored angles are departures from the rolled wheel surface angle (module doc).
        values = table[0, i, j, 0].copy()
        angle, wheel_y = list(cb._ANGLE_COLUMNS), list(cb._WHEEL_Y_COLUMNS)
        values[angle] = cb._slope_angle(
            values[angle]
            + cb._surface_angles(
                *full.kernel_data()[5:], 0, values[wheel_y], np.full(2, full.roll_grid_rad[j])
            )
        )
        return values

    node_y, node_r = full.y_grid_m[150], full.roll_grid_rad[20]
    np.testing.assert_allclose(at(node_y, node_r), node(150, 20), rtol=1e-12, atol=1e-15)
    eps = 1e-9 * dy
    below, above = at(node_y - eps, node_r), at(node_y + eps, node_r)
    np.testing.assert_allclose(below, above, rtol=1e-6, atol=1e-12)
    slope_below = (at(node_y - eps, node_r) - at(node_y - 1e3 * eps, node_r)) / (999 * eps)
    slope_above = (at(node_y + 1e3 * eps, node_r) - at(node_y + eps, node_r)) / (999 * eps)
    scale = np.abs(table[0, 150, 20, 1]) + 1.0
    assert np.all(np.abs(slope_below - slope_above) < 1e-3 * scale)
    np.testing.assert_array_equal(at(y0 - 1.0, r0 - 1.0), node(0, 0))


def test_evaluate_rejects_bad_input_and_builds_are_cached(full):
    with pytest.raises(ValueError, match="finite"):
        full.evaluate(math.nan, 0.0, 0)
    with pytest.raises(ValueError, match="outside the table"):
        full.evaluate(1.0, 0.0, 0)
    with pytest.raises(ValueError, match="outside the table"):
        full.evaluate(0.0, 0.5, 1)
    with pytest.raises(ValueError, match="side"):
        full.evaluate(0.0, 0.0, 2)
    with pytest.raises(ValueError, match="step scale"):
        cb.ContactBranches.from_pair(full.pair, step_scale=0.0)
    with pytest.raises(ValueError, match="y step"):
        cb.ContactBranches(full.pair, y_step_m=1.0)
    assert cb.ContactBranches.from_pair(full.pair) is cb.ContactBranches.from_pair(full.pair)


# -- sharing the overlap between the branches ---------------------------------------------------


def test_apart_branches_each_take_their_own_overlap():
    # Saddle above the rail (2 mm) after the shift: independent overlaps, zero where apart.
    assert cb.branch_penetrations(-1e-5, -2e-5, 2e-3, 0.0) == pytest.approx((1e-5, 2e-5))
    assert cb.branch_penetrations(-1e-5, 3e-5, 2e-3, 0.0) == pytest.approx((1e-5, 0.0))
    assert cb.branch_penetrations(1e-5, 3e-5, 2e-3, 0.0) == (0.0, 0.0)


def test_merged_lobes_keep_their_depths_below_the_saddle_and_share_the_rest():
    # Saddle 1e-5 under the rail: common part c = 1e-5, lobes 2e-5 and 1e-5 below the saddle,
    # c shared (2e-5 + c) : (1e-5 + c) = 3 : 2.
    d = cb.branch_penetrations(-3e-5, -2e-5, -1e-5, 0.0)
    assert d == pytest.approx((2e-5 + 0.6e-5, 1e-5 + 0.4e-5))
    assert sum(d) == pytest.approx(4e-5)  # the total is the deepest overlap plus the other lobe
    # The same at a shift of the wheelset: only gap + shift matters.
    assert cb.branch_penetrations(-2e-5, -1e-5, 0.0, -1e-5) == pytest.approx(d)


def test_sharing_is_continuous():
    # Lipschitz with constant 2 in every input: random pairs of nearby inputs.
    rng = np.random.default_rng(7)
    for _ in range(2000):
        g0, g1 = rng.uniform(-5e-5, 5e-5, 2)
        saddle = max(g0, g1) + rng.uniform(0.0, 5e-5)
        shift = rng.uniform(-5e-5, 5e-5)
        step = rng.normal(0.0, 1e-9, 4)
        a = np.array(cb.branch_penetrations(g0, g1, saddle, shift))
        b = np.array(
            cb.branch_penetrations(
                g0 + step[0], g1 + step[1], max(saddle + step[2], g0, g1), shift + step[3]
            )
        )
        assert np.all(np.abs(a - b) <= 2.0 * np.abs(step).sum() + 1e-18)
