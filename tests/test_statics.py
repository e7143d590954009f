"""Statics (paper section 4): structure matrix (9), null spaces (10)-(18), statics workspace."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from cddr_opt import CableRobot, SingularPoseError
from cddr_opt import statics as stat

H = 0.329  # half side of the paper square [m]


def theta(anchors: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Cable angles (2) by math.atan2, one pose and cable at a time: ``(N, n)``."""
    return np.array([[math.atan2(y - ay, x - ax) for ax, ay in anchors] for x, y in X])


def sector_points(anchors: np.ndarray, sector: int, rng, count: int) -> np.ndarray:
    """Uniform points strictly inside the triangle (A_s, A_{s+1}, diagonal crossing)."""
    a, b = anchors[sector - 1], anchors[sector % 4]
    c = diagonal_crossing(anchors)
    w = rng.dirichlet([1.0, 1.0, 1.0], count)
    return w[:, :1] * a + w[:, 1:2] * b + w[:, 2:] * c


def diagonal_crossing(A: np.ndarray) -> np.ndarray:
    """Intersection of A1A3 and A2A4 by solving A1 + s (A3 - A1) = A2 + u (A4 - A2)."""
    s, _ = np.linalg.solve(np.column_stack([A[2] - A[0], A[1] - A[3]]), A[1] - A[0])
    return A[0] + s * (A[2] - A[0])


def lp_positive_kernel(S: np.ndarray) -> bool:
    """Independent test: is there t >= 1 with S t = 0 (scipy HiGHS)? With rank S = 2 this is
    equivalent to the cable directions positively spanning the plane."""
    n = S.shape[1]
    res = linprog(np.zeros(n), A_eq=S, b_eq=np.zeros(2), bounds=[(1.0, None)] * n,
                  method="highs")
    assert res.status in (0, 2), res.message
    return res.status == 0


# ---------------------------------------------------------------------------- (9)
def test_structure_matrix_is_minus_M_transpose(triangle, square, random_layout, rng):
    for robot in (triangle, square, random_layout(5)):
        X = rng.uniform(-1.0, 1.0, size=(50, 2))
        S = robot.structure_matrix(X)
        assert S.shape == (50, 2, robot.n_cables)
        np.testing.assert_array_equal(S, -np.swapaxes(robot.inverse_jacobian(X), 1, 2))
        np.testing.assert_array_equal(robot.structure_matrix(X[4]), S[4])
        th = theta(robot.anchors, X)
        np.testing.assert_allclose(S, -np.stack([np.cos(th), np.sin(th)], axis=1), atol=1e-15)


def test_structure_matrix_at_the_square_centre_by_hand(square):
    r = 1 / math.sqrt(2)
    expected = -r * np.array([[1.0, -1.0, -1.0, 1.0], [1.0, 1.0, -1.0, -1.0]])
    np.testing.assert_allclose(square.structure_matrix([0.0, 0.0]), expected, atol=1e-16)


# ---------------------------------------------------------------------------- (10)
@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_null_space_is_an_orthonormal_kernel_basis(random_layout, rng, n):
    robot = random_layout(n)
    X = rng.uniform(-1.0, 1.0, size=(40, 2))
    N = robot.null_space(X)
    assert N.shape == (40, n, n - 2)
    np.testing.assert_allclose(np.einsum("pki,pkj->pij", N, N),
                               np.broadcast_to(np.eye(n - 2), (40, n - 2, n - 2)), atol=1e-13)
    np.testing.assert_allclose(np.einsum("pik,pkj->pij", robot.structure_matrix(X), N), 0.0,
                               atol=1e-13)
    assert robot.null_space(X[0]).shape == (n, n - 2)


def test_null_space_needs_redundancy():
    with pytest.raises(ValueError, match="2 cables has no redundancy"):
        CableRobot([[0.0, 0.0], [1.0, 0.0]]).null_space([0.5, 0.5])


# ---------------------------------------------------------------------------- (11)-(12)
def test_kernel_vector_is_the_papers_sines(triangle, random_layout, rng):
    for robot in (triangle, random_layout(3)):
        X = rng.uniform(-1.0, 1.0, size=(60, 2))
        t1, t2, t3 = theta(robot.anchors, X).T
        paper = np.column_stack([np.sin(t3 - t2), np.sin(t1 - t3), np.sin(t2 - t1)])  # (12)
        n = robot.kernel_vector(X)
        np.testing.assert_allclose(n, paper, atol=1e-14)
        np.testing.assert_allclose(np.einsum("pij,pj->pi", robot.structure_matrix(X), n), 0.0,
                                   atol=1e-14)
        # it spans the same line as the SVD basis
        N = robot.null_space(X)[..., 0]
        cos = np.abs(np.sum(N * n, axis=1)) / np.linalg.norm(n, axis=1)
        np.testing.assert_allclose(cos, 1.0, atol=1e-12)


def test_kernel_vector_signs_in_the_triangle(triangle, interior_poses):
    # inside: all three components positive (section 4.2.1); on an edge one of them is zero
    n = triangle.kernel_vector(interior_poses(triangle, 300, margin=1e-3))
    assert np.all(n > 0)
    # on the base edge at (0.2, y_B): theta_1 = 0, theta_2 = pi, so n_3 = sin(pi) = 0 exactly
    ay = triangle.anchors[0, 1]
    t3 = math.atan2(ay - triangle.anchors[2, 1], 0.2)
    on_base = triangle.kernel_vector([0.2, ay])
    np.testing.assert_allclose(on_base, [math.sin(t3 - math.pi), -math.sin(t3), 0.0], atol=1e-15)
    assert on_base[2] == 0.0 and on_base[0] > 0 and on_base[1] > 0
    # outside: two components share a sign and the third has the other (section 4.2.1)
    out = triangle.kernel_vector([[0.0, -0.5], [0.6, 0.3], [-0.6, 0.3], [0.0, 1.0], [2.0, 2.0]])
    assert np.all(out != 0) and np.all(np.abs(np.sign(out).sum(axis=1)) == 1)


def test_kernel_vector_needs_three_cables(square):
    with pytest.raises(ValueError, match=r"one degree of redundancy \(3 cables\), got 4"):
        square.kernel_vector([0.0, 0.0])
    for x in ([0.0, 0.0], square.anchors):  # also when every pose is on an anchor
        with pytest.raises(ValueError, match=r"kernel-sign test .* is for 3 cables, got 4"):
            stat.kernel_sign_test(square.anchors, x)


# ---------------------------------------------------------------------------- (15)-(18)
def paper_sector_basis(X: np.ndarray, A: np.ndarray, sector: int):
    """(15) as printed and (16)-(18) rebuilt from its pattern (Cramer's rule on the sector's
    base-edge cables); the damaged text of (16)-(18) shows the same sines and denominators."""
    t1, t2, t3, t4 = theta(A, X).T
    s = np.sin
    z, o = np.zeros_like(t1), np.ones_like(t1)
    if sector == 1:
        d = s(t2 - t1)
        N = [s(t4 - t2) / d, s(t1 - t4) / d, z, o]
        M = [s(t3 - t2) / d, s(t1 - t3) / d, o, z]
    elif sector == 2:
        d = s(t3 - t2)
        N = [z, s(t4 - t3) / d, s(t2 - t4) / d, o]
        M = [o, s(t1 - t3) / d, s(t2 - t1) / d, z]
    elif sector == 3:
        d = s(t4 - t3)
        N = [z, o, s(t2 - t4) / d, s(t3 - t2) / d]
        M = [o, z, s(t1 - t4) / d, s(t3 - t1) / d]
    else:
        d = s(t4 - t1)
        N = [s(t3 - t4) / d, z, o, s(t1 - t3) / d]
        M = [s(t2 - t4) / d, o, z, s(t1 - t2) / d]
    return np.column_stack(N), np.column_stack(M)


@pytest.mark.parametrize("sector", [1, 2, 3, 4])
def test_sector_bases_match_the_paper(square, rng, sector):
    X = sector_points(square.anchors, sector, rng, 200)
    N, M = square.sector_basis(X, sector)
    Np, Mp = paper_sector_basis(X, square.anchors, sector)
    np.testing.assert_allclose(N, Np, atol=1e-13)
    np.testing.assert_allclose(M, Mp, atol=1e-13)


@pytest.mark.parametrize("sector", [1, 2, 3, 4])
def test_sector_bases_are_non_negative_kernel_bases_in_their_sector(square, rng, sector):
    X = sector_points(square.anchors, sector, rng, 2000)
    assert np.all(stat.square_sector(square.anchors, X) == sector)
    N, M = square.sector_basis(X, sector)
    S = square.structure_matrix(X)
    for V in (N, M):  # near the base edge the entries grow like 1/sin: relative residual
        res = np.linalg.norm(np.einsum("pij,pj->pi", S, V), axis=1)
        assert np.all(res <= 1e-14 * (1.0 + np.linalg.norm(V, axis=1)))
    # (14): N and M are independent, and non-negative: strictly positive on the base-edge
    # cables inside the open sector, 0/1 on the two free cables
    assert np.all(np.abs(N[:, :, None] * M[:, None, :] - N[:, None, :] * M[:, :, None])
                  .max(axis=(1, 2)) > 1e-3)
    j, k = stat.SQUARE_SECTOR_PAIRS[sector]
    assert np.all(N[:, [j, k]] > 0) and np.all(M[:, [j, k]] > 0)
    free = [i for i in range(4) if i not in (j, k)]
    assert sorted(map(tuple, np.unique(N[:, free], axis=0).tolist())) in ([(0, 1)], [(1, 0)])
    # another sector's basis has a negative component somewhere in this sector
    other = sector % 4 + 1
    No, Mo = square.sector_basis(X, other)
    assert min(No.min(), Mo.min()) < -0.1


def test_sector_bases_on_the_internal_edges(square):
    # the paper: sector triangles include their internal (diagonal) edges; non-negative there
    for sector in (1, 2, 3, 4):
        a = square.anchors[sector - 1]
        b = square.anchors[sector % 4]
        P = np.concatenate([np.outer(np.linspace(0.05, 0.95, 7), v) for v in (a, b)])
        N, M = square.sector_basis(P, sector)
        assert N.min() >= -1e-15 and M.min() >= -1e-15


def test_sector_basis_errors(square, triangle):
    with pytest.raises(ValueError, match="sector must be 1, 2, 3 or 4, got 5"):
        square.sector_basis([0.0, 0.0], 5)
    with pytest.raises(ValueError, match="4-cable robot"):
        triangle.sector_basis([0.0, 0.0], 1)
    with pytest.raises(SingularPoseError, match=r"cables 1 and 2 are collinear.*\(7\)"):
        square.sector_basis([0.0, -H], 1)  # on the base edge


def test_square_sector_assignment(square, rng):
    A = square.anchors
    for s in (1, 2, 3, 4):
        assert np.all(stat.square_sector(A, sector_points(A, s, rng, 200)) == s)
    # half-diagonals go to the next sector counterclockwise; the centre goes to I
    h = 0.1
    diag = np.array([[h, -h], [h, h], [-h, h], [-h, -h], [0.0, 0.0]])
    np.testing.assert_array_equal(stat.square_sector(A, diag), [2, 3, 4, 1, 1])
    assert isinstance(stat.square_sector(A, [0.0, -0.2]), int)
    # outside the square: the wedge beyond each edge
    np.testing.assert_array_equal(
        stat.square_sector(A, [[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]), [1, 2, 3, 4]
    )


def test_square_sector_general_convex_quadrilaterals(random_layout, rng):
    for _ in range(5):
        robot = random_layout(4, convex=True)
        A = robot.anchors
        for s in (1, 2, 3, 4):
            assert np.all(stat.square_sector(A, sector_points(A, s, rng, 100)) == s)
        # clockwise numbering of the same quadrilateral: sector I is still at edge A1 A2
        cw = A[[0, 3, 2, 1]]
        for s in (1, 2, 3, 4):
            assert np.all(stat.square_sector(cw, sector_points(cw, s, rng, 100)) == s)


def test_square_sector_rejects_other_layouts(triangle):
    with pytest.raises(ValueError, match="4-cable robots"):
        stat.square_sector(triangle.anchors, [0.0, 0.0])
    crossed = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])  # bow-tie numbering
    with pytest.raises(ValueError, match="convex quadrilateral"):
        stat.square_sector(crossed, [0.5, 0.2])


def test_square_centre_null_space(square):
    """At the centre of the square the paper (end of section 4.2.2) says "the basis of the null
    space is made up by only one vector N = {1 1 1 1}^T because the rank of S degenerates to one".

    That is not what happens: opposite cables are collinear there (L_hat_3 = -L_hat_1,
    L_hat_4 = -L_hat_2) but the two diagonals are perpendicular, so S keeps rank 2 and its null
    space is two-dimensional, spanned by (1, 0, 1, 0) and (0, 1, 0, 1). {1 1 1 1} lies in it (and
    is strictly positive), so the paper's conclusion stands: the centre is in the statics
    workspace.
    """
    S = square.structure_matrix([0.0, 0.0])
    assert np.linalg.matrix_rank(S) == 2
    N = square.null_space([0.0, 0.0])
    assert N.shape == (4, 2)
    P = N @ N.T  # projector onto the null space
    for v in ([1, 0, 1, 0], [0, 1, 0, 1], [1, 1, 1, 1]):
        v = np.array(v, dtype=float)
        np.testing.assert_allclose(S @ v, 0.0, atol=1e-15)
        np.testing.assert_allclose(P @ v, v, atol=1e-15)
    np.testing.assert_allclose(P, 0.5 * np.array([[1, 0, 1, 0], [0, 1, 0, 1]] * 2), atol=1e-15)
    assert square.in_statics_workspace([0.0, 0.0])
    # and every sector's basis is valid there (all four give (1,0,1,0)/(0,1,0,1) pairs)
    for s in (1, 2, 3, 4):
        N, M = square.sector_basis([0.0, 0.0], s)
        assert N.min() >= -1e-15 and M.min() >= -1e-15
        np.testing.assert_allclose(P @ N, N, atol=1e-15)


# ---------------------------------------------------------------------------- workspace
def test_direction_gap_by_hand(triangle, square):
    assert stat.max_direction_gap(triangle.anchors, [0.0, 0.0]) == pytest.approx(2 * math.pi / 3)
    assert stat.max_direction_gap(square.anchors, [0.0, 0.0]) == pytest.approx(math.pi / 2)
    assert stat.max_direction_gap(square.anchors, [0.1, -H]) == pytest.approx(math.pi, abs=1e-15)
    assert stat.max_direction_gap(square.anchors, [0.1, -H - 0.1]) > math.pi


def test_statics_workspace_of_the_triangle_is_its_open_interior(triangle):
    A = triangle.anchors
    g = np.linspace(-0.7, 0.7, 57)
    X = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    # signed distances to the three edge lines (positive inside)
    B = np.roll(A, -1, axis=0)
    e = B - A
    dist = e[:, 0] * (X[:, None, 1] - A[:, 1]) - e[:, 1] * (X[:, None, 0] - A[:, 0])  # |e| = 1
    clear = np.abs(dist).min(axis=1) > 1e-9  # the grid points clear of the edge lines
    X, inside = X[clear], np.all(dist[clear] > 0, axis=1)
    edges = np.concatenate([A + t * e for t in np.linspace(0.05, 0.95, 11)])
    P = np.concatenate([X, edges, A, [[0.0, 0.0]]])
    expected = np.concatenate([inside, np.zeros(len(edges) + 3, bool), [True]])
    assert inside.sum() > 300 and (~inside).sum() > 1000
    np.testing.assert_array_equal(triangle.in_statics_workspace(P), expected)
    np.testing.assert_array_equal(stat.kernel_sign_test(A, P), expected)  # (11)-(12)
    np.testing.assert_array_equal(triangle.contains(P), expected)


def test_statics_workspace_of_the_square_is_its_open_interior(square):
    # grid in steps of L_B / 20 that lands exactly on the edges, the corners and the centre
    steps = np.arange(-15, 16)
    ix, iy = (a.ravel() for a in np.meshgrid(steps, steps))
    X = np.column_stack([H * (ix / 10), H * (iy / 10)])
    expected = (np.abs(ix) < 10) & (np.abs(iy) < 10)
    on_edge = np.maximum(np.abs(ix), np.abs(iy)) == 10
    assert on_edge.sum() == 80 and expected[np.flatnonzero((ix == 0) & (iy == 0))[0]]
    assert np.all(np.abs(X[on_edge]).max(axis=1) == H)  # exactly on the edges
    np.testing.assert_array_equal(square.in_statics_workspace(X), expected)
    assert not square.in_statics_workspace(square.anchors).any()
    assert square.in_statics_workspace([0.0, 0.0]) is True


def test_two_cable_robot_has_no_statics_workspace(rng):
    robot = CableRobot([[0.0, 0.0], [1.0, 0.0]])
    assert not robot.in_statics_workspace(rng.uniform(-1, 1, size=(100, 2))).any()


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_statics_workspace_agrees_with_an_lp_on_random_layouts(random_layout, rng, n):
    for _ in range(3):
        robot = random_layout(n)
        X = rng.uniform(-1.1, 1.1, size=(30, 2))
        gap = stat.max_direction_gap(robot.anchors, X)
        X = X[np.abs(gap - np.pi) > 1e-6]  # clear of the boundary
        got = robot.in_statics_workspace(X)
        S = robot.structure_matrix(X)
        lp = np.array([lp_positive_kernel(s) and np.linalg.matrix_rank(s) == 2 for s in S])
        np.testing.assert_array_equal(got, lp)
        np.testing.assert_array_equal(got, robot.contains(X))  # = open interior of the hull
        if n == 3:
            np.testing.assert_array_equal(stat.kernel_sign_test(robot.anchors, X), got)


# ---------------------------------------------------------------------------- properties
coord = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(anchors=st.lists(st.tuples(coord, coord), min_size=3, max_size=6),
       x=st.tuples(coord, coord))
def test_property_statics_invariants_on_random_layouts(anchors, x):
    A = np.array(anchors)
    n = len(A)
    try:
        robot = CableRobot(A)
    except ValueError:
        assume(False)
    x = np.array(x)
    assume(robot.cable_lengths(x).min() > 1e-6)
    S = robot.structure_matrix(x)
    np.testing.assert_allclose(S, -robot.inverse_jacobian(x).T, atol=0)
    assume(np.linalg.svd(S, compute_uv=False)[1] > 1e-6)
    N = robot.null_space(x)
    np.testing.assert_allclose(N.T @ N, np.eye(n - 2), atol=1e-12)
    np.testing.assert_allclose(S @ N, 0.0, atol=1e-12)
    gap = stat.max_direction_gap(A, x)
    assume(abs(gap - math.pi) > 1e-7)
    inside = robot.in_statics_workspace(x)
    assert inside == robot.contains(x)
    if n == 3:
        assert stat.kernel_sign_test(A, x) == inside
