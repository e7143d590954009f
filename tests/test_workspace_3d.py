"""Workspace analysis of any robot (issue 13): wrench sets, zonotope, metrics and 3-D grids.

References: scipy/HiGHS LPs per pose and per vertex, scipy's Qhull on the tension box's
corners, the planar module (regression reference for 2T) and analytic workspaces (the planar
point's statics workspace is the anchors' convex hull, a SPIDAR cube's is the open cube).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from cddr_opt import CableRobot, wrench_closure
from cddr_opt import workspace as ws
from cddr_opt.geometry import pose_geometry
from cddr_opt.statics import column_subsets, holding_wrench
from cddr_opt.workspace import WrenchSet


def _lp_feasible(S: np.ndarray, w: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    """Independent reference: is there lo <= t <= hi with S t = w (HiGHS)?"""
    n = S.shape[1]
    res = linprog(np.zeros(n), A_eq=S, b_eq=w,
                  bounds=[(a, b if np.isfinite(b) else None)
                          for a, b in zip(lo, hi, strict=True)],
                  method="highs")
    return bool(res.status == 0)


def _random_poses(robot: CableRobot, k: int, seed: int, spread: float = 0.8,
                  angle: float = 0.3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    A = robot.anchors
    lo, hi = A.min(axis=0), A.max(axis=0)
    c, h = (lo + hi) / 2, (hi - lo) / 2
    P = c + rng.uniform(-spread, spread, (k, robot.dim)) * h
    if robot.motion == "3R3T":
        return np.hstack([P, rng.uniform(-angle, angle, (k, 3))])
    if robot.motion == "1R2T":
        return np.hstack([P, rng.uniform(-0.5, 0.5, (k, 1))])
    return P


# ---------------------------------------------------------------------------- wrench sets
def test_wrench_set_constructors_and_errors() -> None:
    B = WrenchSet.box([-1, 0, -2], [1, 1, 2])
    assert B.points.shape == (8, 3) and B.dim == 3
    assert np.isclose(B.support([1.0, 1.0, 1.0]), 4.0)
    E = WrenchSet.ellipsoid([1.0, 0.0], [2.0, 1.0])
    assert np.isclose(E.support([1.0, 0.0]), 3.0) and np.isclose(E.support([0.0, 1.0]), 1.0)
    with pytest.raises(ValueError, match="empty"):
        WrenchSet.box([1.0, 0.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="non-negative"):
        WrenchSet.ball(-1.0, [0, 0, 0])
    with pytest.raises(ValueError, match="dimension 2"):
        ws.wrench_feasible_any(CableRobot.preset("spidar"), [0, 0, 0], WrenchSet.ball(1, [0, 0]))


# ---------------------------------------------------------------------------- 2T regression
def test_planar_point_matches_the_planar_module() -> None:
    sq = CableRobot.paper_square()
    X = _random_poses(sq, 40, 1)
    for W, F in ((WrenchSet.ball(0.3, (0.1, 0.0)), ws.ForceSet.disc(0.3, (0.1, 0.0))),
                 (WrenchSet.box([0.4, 0.2]), ws.ForceSet.box(0.4, 0.2))):
        a = ws.capacity_margin_any(sq, X, W, t_min=0.1, t_max=3.0)
        b = ws.capacity_margin(sq, X, F, t_min=0.1, t_max=3.0)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ws.tension_factor_any(sq, X), ws.tension_factor(sq, X),
                               rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(ws.condition_number_any(sq, X), ws.condition_number(sq, X),
                               rtol=1e-9)


def test_planar_point_closure_is_the_anchors_convex_hull() -> None:
    sq = CableRobot.paper_square()
    h = sq.anchors.max()
    xs = np.linspace(-1.2 * h, 1.2 * h, 37)
    X = np.array([(x, y) for y in xs for x in xs])
    values, valid = ws.evaluate_poses(sq, X, ["wrench_closure", "tension_factor"])
    inside = (np.abs(X) < h - 1e-12).all(axis=1)
    assert np.array_equal(values["wrench_closure"], inside & valid)
    assert np.array_equal(values["tension_factor"][valid] > 0, inside[valid])


# ---------------------------------------------------------------------------- exactness vs LP
@pytest.mark.parametrize("name", ["spidar", "ipanema3", "cogiro", "kntu"])
def test_wrench_feasible_matches_lp_per_vertex(name: str) -> None:
    robot = CableRobot.preset(name)
    m = robot.dof
    Q = _random_poses(robot, 25, 2, spread=0.9, angle=0.2)
    if name == "cogiro":  # suspended: anchors at z = 5.4 m, platform below them
        Q[:, 2] = np.random.default_rng(0).uniform(0.5, 4.5, 25)
    scale = 0.02 * float(np.max(robot.t_max[np.isfinite(robot.t_max)], initial=100.0))
    half = np.full(m, scale)
    half[robot.dim:] *= 0.1  # moments [N m]: a tenth of the forces
    W = WrenchSet.box(half)
    got = ws.wrench_feasible_any(robot, Q, W)
    G = pose_geometry(robot, Q)
    hw = holding_wrench(robot, Q)
    for p in range(Q.shape[0]):
        ref = all(_lp_feasible(G.S[p], hw[p] + v, robot.t_min, robot.t_max) for v in W.points)
        assert got[p] == ref, (name, p)
    assert got.any() and (name == "spidar" or not got.all())


@pytest.mark.parametrize("name", ["spidar", "ipanema3"])
def test_margin_is_the_radius_of_the_largest_feasible_ball(name: str) -> None:
    robot = CableRobot.preset(name)
    t_max = 50.0 if name == "spidar" else None
    Q = _random_poses(robot, 20, 3)
    c = np.zeros(robot.dof)
    mg = ws.capacity_margin_any(robot, Q, WrenchSet.point(c), t_max=t_max, moment_length=1.0)
    for p in np.flatnonzero(mg > 1e-3):
        r = mg[p]
        assert ws.wrench_feasible_any(robot, Q[p], WrenchSet.ball(0.99 * r, c), t_max=t_max,
                                      moment_length=1.0)
        assert not ws.wrench_feasible_any(robot, Q[p], WrenchSet.ball(1.01 * r, c),
                                          t_max=t_max, moment_length=1.0)


def test_tension_factor_matches_lp_and_closure() -> None:
    robot = CableRobot.preset("ipanema3")
    Q = _random_poses(robot, 30, 4)
    tf = ws.tension_factor_any(robot, Q)
    G = pose_geometry(robot, Q)
    n = robot.n_cables
    for p in range(Q.shape[0]):
        # max s  s.t.  S t = 0, s <= t_i <= 1
        c = np.zeros(n + 1)
        c[-1] = -1.0
        A_eq = np.hstack([G.S[p], np.zeros((6, 1))])
        A_ub = np.hstack([-np.eye(n), np.ones((n, 1))])
        res = linprog(c, A_ub=A_ub, b_ub=np.zeros(n), A_eq=A_eq, b_eq=np.zeros(6),
                      bounds=[(0, 1)] * n + [(0, 1)], method="highs")
        assert np.isclose(tf[p], -res.fun, atol=1e-7), p
    assert np.array_equal(tf > 1e-9, wrench_closure(robot, Q))


def test_available_wrenches_match_qhull_of_the_tension_box() -> None:
    robot = CableRobot.preset("cogiro")
    q = np.array([0.3, -0.2, 1.2, 0.05, -0.03, 0.1])
    Z = ws.available_wrenches(robot, q)
    S, lo, hi = Z.S[0], robot.t_min, robot.t_max
    n = robot.n_cables
    corners = np.array([[hi[i] if (k >> i) & 1 else lo[i] for i in range(n)]
                        for k in range(2 ** n)]) @ S.T
    hull = ConvexHull(corners)
    ref = np.unique(np.round(corners[hull.vertices], 6), axis=0)
    got = np.unique(np.round(Z.vertices(0), 6), axis=0)
    assert np.array_equal(ref, got)
    # every Qhull facet (unit normal, offset) is one of the facets found by hyperplane shifting
    N, off = Z.normals[0][Z.facet[0]], Z.offsets[0][Z.facet[0]]
    for eq in hull.equations:
        d = np.linalg.norm(N - eq[:-1], axis=1) + np.abs(off + eq[-1]) / np.abs(eq[-1]).clip(1)
        assert d.min() < 1e-6
    rng = np.random.default_rng(5)
    P = corners[rng.integers(0, 256, 30)] * rng.uniform(0.8, 1.2, (30, 1))
    for w in P:
        assert bool(Z.contains(w)[0]) == _lp_feasible(S, w, lo, hi)


# ---------------------------------------------------------------------------- grids
def test_spidar_closure_workspace_is_the_open_cube() -> None:
    robot = CableRobot.preset("spidar")
    xs = ws.grid_axis(-0.7, 0.7, num=15)  # includes +-0.5: the cube's faces
    g = ws.evaluate_grid_3d(robot, xs, xs, xs, ["wrench_closure", "tension_factor"])
    assert g.shape == (15, 15, 15)
    Z, Y, X = np.meshgrid(xs, xs, xs, indexing="ij")
    inside = (np.abs(X) < 0.5 - 1e-9) & (np.abs(Y) < 0.5 - 1e-9) & (np.abs(Z) < 0.5 - 1e-9)
    assert np.array_equal(g["wrench_closure"], inside & g.valid)
    assert np.isclose(g.fraction("wrench-closure"), np.count_nonzero(inside) / 15 ** 3)
    assert g.cell_volume == pytest.approx(0.1 ** 3)
    # the corners are anchors: per-pose status, never an exception
    assert not g.valid[2, 2, 2] and np.isnan(g["tension_factor"][12, 12, 12])
    assert np.count_nonzero(~g.valid) == 8


def test_grid_layout_matches_evaluate_poses() -> None:
    robot = CableRobot.preset("ipanema3")
    xs, ys, zs = ws.grid_axis(-2, 2, num=5), ws.grid_axis(-1, 1, num=3), np.array([1.0, 2.0])
    o = np.array([0.05, 0.0, -0.1])
    g = ws.evaluate_grid_3d(robot, xs, ys, zs, orientation=o,
                            wrench_set=WrenchSet.box(np.full(6, 50.0)))
    for iz, iy, ix in [(0, 0, 0), (1, 2, 4), (0, 1, 3)]:
        q = np.concatenate([[xs[ix], ys[iy], zs[iz]], o])
        v, _ = ws.evaluate_poses(robot, q, list(g.metrics),
                                 wrench_set=WrenchSet.box(np.full(6, 50.0)))
        for k, arr in g.metrics.items():
            assert np.allclose(arr[iz, iy, ix], v[k][0], equal_nan=True), k
    go = ws.evaluate_orientation_grid(robot, [0.0, 0.0, 1.5], [-0.2, 0.0, 0.2], [0.0, 0.1],
                                      [-0.1, 0.1], "capacity_margin",
                                      wrench_set=np.zeros(6))
    assert go.shape == (2, 2, 3) and go.axes == ("alpha", "beta", "gamma")
    q = [0.0, 0.0, 1.5, 0.2, 0.1, -0.1]
    assert np.isclose(go["capacity_margin"][0, 1, 2],
                      ws.capacity_margin_any(robot, q, np.zeros(6)))


def test_weight_shifts_the_required_set() -> None:
    robot = CableRobot.preset("cogiro")
    q = np.array([0.0, 0.0, 1.5, 0.0, 0.0, 0.0])
    with_w = ws.capacity_margin_any(robot, q, np.zeros(6))
    hw = holding_wrench(robot, q)
    without = ws.capacity_margin_any(robot, q, hw, include_weight=False)
    assert np.isclose(with_w, without)
    assert ws.wrench_feasible_any(robot, q, np.zeros(6))


def test_bad_input_one_line_errors() -> None:
    robot = CableRobot.preset("spidar")
    with pytest.raises(ValueError, match="inverted"):
        ws.grid_axis(1.0, 0.0, num=3, name="x")
    with pytest.raises(ValueError, match="empty"):
        ws.grid_axis(1.0, 1.0, num=3)
    with pytest.raises(ValueError, match="non-empty"):
        ws.evaluate_grid_3d(robot, [], [0.0], [0.0])
    with pytest.raises(ValueError, match="increasing"):
        ws.evaluate_grid_3d(robot, [1.0, 0.0], [0.0], [0.0])
    with pytest.raises(ValueError, match=r"1,000,000,000 poses needs about .* GB"):
        big = ws.grid_axis(0, 1, num=1000)
        ws.evaluate_grid_3d(robot, big, big, big, "wrench_closure")
    with pytest.raises(ValueError, match="unknown metric 'volume'"):
        ws.evaluate_poses(robot, [0, 0, 0], "volume")
    with pytest.raises(ValueError, match="needs a wrench set"):
        ws.evaluate_poses(robot, [0, 0, 0], "capacity-margin")
    with pytest.raises(ValueError, match="spatial robot"):
        ws.evaluate_grid_3d(CableRobot.paper_square(), [0.0], [0.0], [0.0])
    with pytest.raises(ValueError, match="no orientation"):
        ws.evaluate_grid_3d(robot, [0.0], [0.0], [0.0], orientation=[0, 0, 0])
    with pytest.raises(ValueError, match="t_min > t_max"):
        ws.evaluate_poses(robot, [0, 0, 0], "tension_factor", t_min=2.0, t_max=1.0)
    assert ws.grid_axis(-4, 4, step=0.1).size == 81  # MATLAB's -4:0.1:4


def test_single_pose_is_a_batch_of_one() -> None:
    robot = CableRobot.preset("ipanema3")
    Q = _random_poses(robot, 6, 7)
    W = WrenchSet.ellipsoid(np.zeros(6), np.full(6, 40.0))
    batch = ws.capacity_margin_any(robot, Q, W)
    alone = [ws.capacity_margin_any(robot, q, W) for q in Q]
    np.testing.assert_array_equal(batch, alone)


# ---------------------------------------------------------------------------- plots
def test_boundary_of_the_spidar_cube_and_plots() -> None:
    from cddr_opt.plotting import workspace3d as p3

    robot = CableRobot.preset("spidar")
    xs = ws.grid_axis(-0.7, 0.7, num=15)
    g = ws.evaluate_grid_3d(robot, xs, xs, xs, ["wrench_closure", "tension_factor"])
    verts, faces = p3.boundary_mesh(g, "wrench_closure")
    # the surface passes half-way between the last inside (0.4) and first outside (0.5) cells
    np.testing.assert_allclose(np.abs(verts).max(axis=1), 0.45, atol=1e-9)
    assert faces.shape[1] == 3 and faces.max() < verts.shape[0]
    fig = p3.plot_boundary(g, "wrench-closure")
    assert "wrench-closure" in fig.axes[0].get_title()
    fig = p3.plot_slice(g, "tension_factor", axis="y", value=0.1)
    assert "y = 0.1" in fig.axes[0].get_title()
    with pytest.raises(ValueError, match="axis must be one of"):
        p3.plot_slice(g, "tension_factor", axis="w")
    with pytest.raises(ValueError, match="was not computed"):
        p3.plot_boundary(g, "capacity_margin")


def test_null_space_margin_kernel_equals_the_direct_kernel() -> None:
    from cddr_opt.workspace import wrench as wr

    robot = CableRobot.preset("cogiro")  # n - m + 1 = 3 < m - 1 = 5: the null-space kernel
    Q = _random_poses(robot, 200, 8, spread=0.6, angle=0.2)
    G = pose_geometry(robot, Q)
    f = wr._row_factors(robot, wr.moment_length(robot))
    S = np.ascontiguousarray(G.S * f[None, :, None])
    W = WrenchSet.ellipsoid(np.full(6, 5.0), np.full(6, 30.0))
    lo, hi = wr._bounds(robot, None, None)  # the arrays' types capacity_margin_any passes
    got = wr._margin(S, f, lo, hi, W, None, 1e-9)
    out, found = np.empty(200), np.empty(200, dtype=bool)
    Ws = W.scaled(f)
    wr._margin_kernel(S, column_subsets(8, 5), lo, hi - lo, np.isfinite(hi), Ws.points,
                      Ws.shape, True, np.zeros((0, 6)), 1e-9, out, found)
    assert found.all()
    np.testing.assert_allclose(got, out, rtol=1e-10, atol=1e-9)
