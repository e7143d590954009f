"""Position and velocity kinematics, singularities (paper section 3, eqs. (1)-(7))."""

from __future__ import annotations

import math
from itertools import permutations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cddr_opt import CableRobot, InconsistentLengthsError, SingularPoseError
from cddr_opt import kinematics as kin

H = 0.329  # half side of the paper square [m]
R_IN, R_OUT = math.sqrt(3) / 6, 1 / math.sqrt(3)  # triangle inradius, circumradius [m]


def angles_by_hand(anchors: np.ndarray, x: np.ndarray) -> np.ndarray:
    """(2) written out per cable with math.atan2, shifted into [0, 2 pi)."""
    out = []
    for ax, ay in anchors:
        t = math.atan2(x[1] - ay, x[0] - ax)
        out.append(t + 2 * math.pi if t < 0 else t)
    return np.array(out)


def edge_points(robot: CableRobot, ts=(0.1, 0.37, 0.5, 0.83)) -> np.ndarray:
    """Points on every edge A_i A_{i+1} of the base polygon (interior of each edge)."""
    A = robot.anchors
    B = np.roll(A, -1, axis=0)
    return np.concatenate([A + t * (B - A) for t in ts])


# ---------------------------------------------------------------------------- (1), (2)
def test_lengths_and_angles_by_hand(triangle, square):
    # triangle centroid: every cable is a circumradius long, angles 30, 150, 270 deg
    np.testing.assert_allclose(triangle.cable_lengths([0.0, 0.0]), [R_OUT] * 3, rtol=1e-15)
    np.testing.assert_allclose(
        triangle.cable_angles([0.0, 0.0]), np.radians([30, 150, 270]), rtol=1e-15
    )
    # square centre: half diagonals at 45, 135, 225, 315 deg
    np.testing.assert_allclose(square.cable_lengths([0.0, 0.0]), [H * math.sqrt(2)] * 4)
    np.testing.assert_allclose(square.cable_angles([0, 0]), np.radians([45, 135, 225, 315]))
    # midpoint of the square's base edge: 0.329, 0.329, 0.329 sqrt(5) twice
    np.testing.assert_allclose(
        square.cable_lengths([0.0, -H]), [H, H, H * math.sqrt(5), H * math.sqrt(5)], rtol=1e-15
    )
    a = math.degrees(math.atan2(2.0, 1.0))  # 63.43 deg
    np.testing.assert_allclose(
        square.cable_angles([0.0, -H]), np.radians([0.0, 180.0, 180.0 + a, 360.0 - a])
    )
    # the triangle at (0.1, 0.2): lengths by Pythagoras on hand-written differences
    x = (0.1, 0.2)
    hand = [math.hypot(0.6, 0.2 + R_IN), math.hypot(-0.4, 0.2 + R_IN), math.hypot(0.1, 0.2 - R_OUT)]
    np.testing.assert_allclose(triangle.cable_lengths(x), hand, rtol=1e-15)
    np.testing.assert_allclose(triangle.cable_angles(x), angles_by_hand(triangle.anchors, x))


def test_lengths_at_an_anchor_are_zero(square):
    np.testing.assert_allclose(
        square.cable_lengths(square.anchors[0]), [0.0, 0.658, 0.658 * math.sqrt(2), 0.658]
    )


@pytest.mark.parametrize("deg", [0, 30, 90, 120, 180, 210, 270, 300, 359.9])
def test_angles_are_quadrant_correct(square, deg):
    # a pose at polar angle deg seen from anchor 3 must give theta_3 = deg in [0, 360)
    phi = math.radians(deg)
    x = square.anchors[2] + 0.2 * np.array([math.cos(phi), math.sin(phi)])
    assert square.cable_angles(x)[2] == pytest.approx(phi, abs=1e-14)


def test_angles_in_range_and_batch_shapes(triangle, square, rng):
    for robot in (triangle, square):
        n = robot.n_cables
        X = rng.uniform(-1.5, 1.5, size=(200, 2))
        th = robot.cable_angles(X)
        assert th.shape == (200, n)
        assert np.all(th >= 0.0) and np.all(th < 2 * np.pi)
        L = robot.cable_lengths(X)
        assert L.shape == (200, n) and robot.cable_lengths(X[0]).shape == (n,)
        np.testing.assert_allclose(robot.cable_lengths(X[7]), L[7], rtol=0, atol=0)
        np.testing.assert_array_equal(robot.cable_angles(X[7]), th[7])
        # (2) is the direction of (1): A_i + L_i (cos, sin) = x
        rebuilt = robot.anchors + L[..., None] * np.stack([np.cos(th), np.sin(th)], axis=-1)
        np.testing.assert_allclose(rebuilt, np.broadcast_to(X[:, None], rebuilt.shape), atol=1e-14)
        assert robot.inverse_jacobian(X).shape == (200, n, 2)
        assert robot.inverse_jacobian(X[0]).shape == (n, 2)
        assert np.shape(robot.singularity_measure(X)) == (200,)
        assert isinstance(robot.singularity_measure(X[0]), float)
        assert robot.cable_lengths(np.zeros((0, 2))).shape == (0, n)
    # poses exactly on the axes through an anchor: 0, pi/2, pi, 3 pi/2, never 2 pi
    ay = triangle.anchors[0, 1]
    P = np.array([[-0.3, ay], [-0.5, 0.1], [-0.7, ay], [-0.5, ay - 0.1]])
    np.testing.assert_array_equal(triangle.cable_angles(P)[:, 0], np.pi * np.arange(4) / 2)


@pytest.mark.parametrize(
    ("x", "exc", "msg"),
    [
        ([0.0, 0.0, 0.0], ValueError, r"shape \(2,\) or \(N, 2\)"),
        ([[0.0, 0.0, 0.0]], ValueError, r"shape \(2,\) or \(N, 2\)"),
        (np.zeros((2, 2, 2)), ValueError, r"shape \(2,\) or \(N, 2\)"),
        ([0.0, np.nan], ValueError, "must be finite"),
        ([[0.0, 0.0], [np.inf, 0.0]], ValueError, r"finite \(pose 1\)"),
        ("0 0", TypeError, "array of numbers"),
    ],
)
def test_bad_poses(triangle, x, exc, msg):
    with pytest.raises(exc, match=msg):
        triangle.cable_lengths(x)


@pytest.mark.parametrize(
    "call",
    [
        lambda r, x: r.cable_angles(x),
        lambda r, x: r.inverse_jacobian(x),
        lambda r, x: r.cable_rates(x, [0.1, 0.0]),
        lambda r, x: r.forward_velocity(x, np.zeros(r.n_cables)),
        lambda r, x: r.forward_velocity(x, np.zeros(r.n_cables), method="pinv"),
        lambda r, x: r.singularity_measure(x),
        lambda r, x: r.structure_matrix(x),
    ],
)
def test_pose_on_an_anchor_is_an_error_not_nan(square, call):
    with pytest.raises(SingularPoseError, match="at anchor 3: cable 3 has zero length"):
        call(square, square.anchors[2])
    with pytest.raises(SingularPoseError, match=r"\(pose 1\) is at anchor 1"):
        call(square, np.array([[0.0, 0.0], square.anchors[0]]))


# ---------------------------------------------------------------------------- (3)
ALL_PAIRS_3 = list(permutations(range(3), 2))
ALL_PAIRS_4 = list(permutations(range(4), 2))


@pytest.mark.parametrize("pair", ALL_PAIRS_3)
def test_fk_round_trip_triangle_every_pair(triangle, interior_poses, pair):
    X = interior_poses(triangle, 100)
    L = triangle.cable_lengths(X)
    np.testing.assert_allclose(triangle.forward_kinematics(L, pair=pair), X, atol=1e-12)
    x1 = triangle.forward_kinematics(L[3], pair=pair)
    assert x1.shape == (2,)
    np.testing.assert_allclose(x1, X[3], atol=1e-12)


@pytest.mark.parametrize("pair", ALL_PAIRS_4)
def test_fk_round_trip_square_every_pair(square, interior_poses, pair):
    # pairs (0, 2) and (1, 3) are the diagonals: avoid poses within 2 cm of them
    X = interior_poses(square, 300)
    j, k = pair
    s = kin.pair_sines(square.anchors, X)[:, j, k]
    X = X[np.abs(s) > 0.05]
    L = square.cable_lengths(X)
    Y, res = square.forward_kinematics(L, pair=pair, return_residual=True)
    np.testing.assert_allclose(Y, X, atol=1e-11)
    assert res.shape == L.shape and np.abs(res).max() < 1e-11


@pytest.mark.parametrize("n", [3, 4, 5, 7])
def test_fk_round_trip_random_layouts(random_layout, rng, n):
    for _ in range(5):
        robot = random_layout(n)
        X = rng.uniform(-1.2, 1.2, size=(200, 2))  # inside and outside the polygon
        j, k = rng.choice(n, size=2, replace=False)
        sin_jk = kin.pair_sines(robot.anchors, X)[:, j, k]
        X = X[(np.abs(sin_jk) > 0.02) & (robot.cable_lengths(X).min(axis=1) > 0.01)]
        got = robot.forward_kinematics(robot.cable_lengths(X), pair=(j, k))
        np.testing.assert_allclose(got, X, atol=1e-9)


def test_fk_keeps_the_root_inside_and_can_leave_it(triangle):
    # inside: the mirror image about A1A2 is outside, FK returns the inside root
    x = np.array([0.12, -0.1])
    mirror = np.array([0.12, 2 * triangle.anchors[0, 1] - x[1]])
    L = triangle.cable_lengths(x)
    np.testing.assert_allclose(triangle.cable_lengths(mirror)[:2], L[:2])  # same pair lengths
    np.testing.assert_allclose(triangle.forward_kinematics(L), x, atol=1e-14)
    assert triangle.contains(triangle.forward_kinematics(L))
    # consistent lengths of a pose outside the polygon give that pose back (cable 3 decides)
    np.testing.assert_allclose(
        triangle.forward_kinematics(triangle.cable_lengths(mirror)), mirror, atol=1e-14
    )


def test_fk_inconsistent_lengths_name_the_worst_cable(triangle, square):
    L = square.cable_lengths([0.05, -0.1])
    bad = L + np.array([0.0, 0.0, 0.002, 0.01])
    with pytest.raises(InconsistentLengthsError, match=r"cable 4 is .*mismatch -0.01 m > tol") as e:
        square.forward_kinematics(bad)
    assert "from cables 1 and 2" in str(e.value)
    with pytest.raises(InconsistentLengthsError, match="cable 3 is"):
        square.forward_kinematics(L + np.array([0.0, 0.0, 0.01, 0.002]))
    with pytest.raises(InconsistentLengthsError, match=r"cable 1 is .* from cables 3 and 4"):
        square.forward_kinematics(L + np.array([0.01, 0.0, 0.0, 0.0]), pair=(2, 3))
    batch = np.vstack([L, L, bad])
    with pytest.raises(InconsistentLengthsError, match="pose 2, cable 4"):
        square.forward_kinematics(batch)
    assert issubclass(InconsistentLengthsError, ValueError)
    # within tol: accepted, and the residual reports the mismatch
    L3 = triangle.cable_lengths([0.0, 0.0]) + np.array([0.0, 0.0, 1e-7])
    x, res = triangle.forward_kinematics(L3, return_residual=True)
    np.testing.assert_allclose(x, 0.0, atol=1e-15)
    np.testing.assert_allclose(res, [0, 0, -1e-7], atol=1e-15)
    with pytest.raises(InconsistentLengthsError, match="cable 3"):
        triangle.forward_kinematics(L3, tol=1e-8)


def test_fk_circles_that_do_not_meet(triangle):
    # 0.3 + 0.4 < |A1 A2| = 1: apart by 0.3 m; 0.1 inside 0.95 around anchors 1 m apart
    with pytest.raises(InconsistentLengthsError, match=r"cables 1 and 2 do not intersect \(miss"
                       r" by 0.3 m\)"):
        triangle.forward_kinematics([0.3, 0.4, 0.5])
    with pytest.raises(InconsistentLengthsError, match=r"do not intersect \(miss by 0.05 m\)"):
        triangle.forward_kinematics([2.05, 1.0, 0.5])
    with pytest.raises(InconsistentLengthsError, match=r"\(pose 1\)"):
        triangle.forward_kinematics([[R_OUT] * 3, [0.3, 0.4, 0.5]])


def test_fk_on_the_pair_line_tolerates_tiny_length_errors(triangle):
    # on the base edge the circles of cables 1, 2 are tangent; lengths 1e-9 m short still meet
    # within tol = 1e-6 m (the gap is 2e-9 m), and the position comes back on the edge
    x = np.array([0.1, triangle.anchors[0, 1]])
    L = triangle.cable_lengths(x) - np.array([1e-9, 1e-9, 0.0])
    np.testing.assert_allclose(triangle.forward_kinematics(L), x, atol=1e-8)


@pytest.mark.parametrize(
    ("lengths", "msg"),
    [
        ([0.5, 0.5], r"shape \(3,\) or \(N, 3\)"),
        ([[[0.5, 0.5, 0.5]]], r"shape \(3,\) or \(N, 3\)"),
        ([0.5, -0.5, 0.5], "finite and non-negative"),
        ([0.5, np.nan, 0.5], "finite and non-negative"),
    ],
)
def test_fk_bad_lengths(triangle, lengths, msg):
    with pytest.raises(ValueError, match=msg):
        triangle.forward_kinematics(lengths)
    if "shape" not in msg:
        with pytest.raises(ValueError, match=msg):
            triangle.forward_kinematics_lsq(lengths)


@pytest.mark.parametrize("pair", [(0, 0), (0, 3), (-1, 1), (0, 1.5), "12"])
def test_fk_bad_pair(triangle, pair):
    with pytest.raises(ValueError, match=r"cable pair|pairs must be"):
        triangle.forward_kinematics([R_OUT] * 3, pair=pair)


def test_fk_two_cable_robot():
    robot = CableRobot([[0.0, 0.0], [1.0, 0.0]])
    X = np.array([[0.3, 0.4], [0.5, 2.0], [-0.5, 0.1], [1.5, 1e-3]])
    L = robot.cable_lengths(X)
    np.testing.assert_allclose(L[0], [0.5, math.hypot(0.7, 0.4)])
    np.testing.assert_allclose(robot.forward_kinematics(L), X, atol=1e-12)
    # the root left of A1 -> A2 whichever order the pair is named in
    np.testing.assert_allclose(robot.forward_kinematics(L, pair=(1, 0)), X, atol=1e-12)
    with pytest.raises(ValueError, match="n >= 3"):
        robot.forward_kinematics_lsq(L)


def test_fk_least_squares_with_noise(square, interior_poses, rng):
    X = interior_poses(square, 400, margin=0.03)
    L = square.cable_lengths(X)
    sigma = 1e-4
    noise = sigma * rng.standard_normal(L.shape)
    Y, rms = square.forward_kinematics_lsq(L + noise)
    assert Y.shape == (400, 2) and rms.shape == (400,)
    assert np.abs(Y - X).max() < 10 * sigma
    # the estimate is optimal: never worse than the true pose, and stationary (J^T r = 0)
    rms_true = np.sqrt(np.mean(noise**2, axis=1))
    assert np.all(rms <= rms_true + 1e-15)
    r = square.cable_lengths(Y) - (L + noise)
    grad = np.einsum("pki,pk->pi", square.inverse_jacobian(Y), r)
    assert np.abs(grad).max() < 1e-12
    # residual of the noise size: E[rms^2] = sigma^2 (n - 2) / n for 2 fitted unknowns
    ratio = np.mean(rms**2) / (sigma**2 * (4 - 2) / 4)
    assert 0.8 < ratio < 1.2
    # exact lengths: exact answer, zero residual; a single pose gives a float
    y1, r1 = square.forward_kinematics_lsq(L[0])
    np.testing.assert_allclose(y1, X[0], atol=1e-14)
    assert isinstance(r1, float) and r1 < 1e-14


# ---------------------------------------------------------------------------- (6)
def test_inverse_jacobian_matches_finite_differences(triangle, square, random_layout,
                                                     interior_poses):
    h = 1e-6
    for robot in (triangle, square, random_layout(5)):
        X = interior_poses(robot, 50)
        M = robot.inverse_jacobian(X)
        for c in range(2):
            e = np.zeros(2)
            e[c] = h
            fd = (robot.cable_lengths(X + e) - robot.cable_lengths(X - e)) / (2 * h)
            np.testing.assert_allclose(M[..., c], fd, atol=1e-9)
        # rows are (cos theta_i, sin theta_i) of (2)
        th = robot.cable_angles(X)
        np.testing.assert_allclose(M, np.stack([np.cos(th), np.sin(th)], -1), atol=1e-15)


def test_cable_rates_are_M_times_velocity(square, interior_poses, rng):
    X = interior_poses(square, 20)
    V = rng.standard_normal((20, 2))
    np.testing.assert_allclose(
        square.cable_rates(X, V), np.einsum("pij,pj->pi", square.inverse_jacobian(X), V)
    )
    # one velocity broadcast over the batch; directional finite difference of (1)
    h = 1e-6
    fd = (square.cable_lengths(X + h * V[0]) - square.cable_lengths(X - h * V[0])) / (2 * h)
    np.testing.assert_allclose(square.cable_rates(X, V[0]), fd, atol=1e-9)


@pytest.mark.parametrize("method_pair", [("pair", (0, 1)), ("pair", (1, 2)), ("pair", (2, 0)),
                                         ("pinv", (0, 1))])
def test_forward_velocity_recovers_x_dot(triangle, square, interior_poses, rng, method_pair):
    method, pair = method_pair
    for robot in (triangle, square):
        X = interior_poses(robot, 100)
        j, k = pair
        X = X[np.abs(kin.pair_sines(robot.anchors, X)[:, j, k]) > 0.05]
        V = rng.standard_normal(X.shape)
        Ld = robot.cable_rates(X, V)
        got, res = robot.forward_velocity(X, Ld, method=method, pair=pair)
        np.testing.assert_allclose(got, V, atol=1e-12)
        assert res.shape == Ld.shape and np.abs(res).max() < 1e-12
        g1, r1 = robot.forward_velocity(X[0], Ld[0], method=method, pair=pair)
        assert g1.shape == (2,) and r1.shape == (robot.n_cables,)


def test_forward_velocity_residual_flags_inconsistent_rates(square):
    x = np.array([0.05, -0.1])
    M = square.inverse_jacobian(x)
    v = np.array([0.2, -0.3])
    delta = np.array([0.0, 0.0, 0.01, 0.0])
    Ld = M @ v + delta
    got, res = square.forward_velocity(x, Ld, method="pair", pair=(0, 1))
    np.testing.assert_allclose(got, v, atol=1e-15)  # rows 1, 2 are untouched
    np.testing.assert_allclose(res, -delta, atol=1e-15)  # the neglected rows show the error
    got, res = square.forward_velocity(x, Ld, method="pinv")
    ref, *_ = np.linalg.lstsq(M, Ld, rcond=None)
    np.testing.assert_allclose(got, ref, atol=1e-15)
    np.testing.assert_allclose(res, M @ ref - Ld, atol=1e-15)
    assert np.linalg.norm(res) > 1e-3 and np.abs(M.T @ res).max() < 1e-15


def test_forward_velocity_singular_pair(triangle):
    x = np.array([0.1, triangle.anchors[0, 1]])  # on edge A1 A2: cables 1, 2 collinear
    with pytest.raises(SingularPoseError, match=r"singular \(7\).*cables 1 and 2"):
        triangle.forward_velocity(x, [0.1, -0.1, 0.2])
    with pytest.raises(SingularPoseError, match="cables 2 and 1"):
        triangle.forward_velocity(x, [0.1, -0.1, 0.2], pair=(1, 0))
    # another pair and the pseudoinverse are regular there
    v = np.array([0.3, -0.2])
    Ld = triangle.cable_rates(x, v)
    np.testing.assert_allclose(triangle.forward_velocity(x, Ld, pair=(0, 2))[0], v, atol=1e-14)
    np.testing.assert_allclose(triangle.forward_velocity(x, Ld, method="pinv")[0], v, atol=1e-14)
    # two cables on their anchors' line: M has rank 1, the pseudoinverse is singular too
    two = CableRobot([[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(SingularPoseError, match="rank < 2"):
        two.forward_velocity([0.5, 0.0], [0.0, 0.0], method="pinv")
    with pytest.raises(ValueError, match="unknown forward velocity method 'svd'"):
        triangle.forward_velocity([0.0, 0.0], [0, 0, 0], method="svd")
    with pytest.raises(ValueError, match=r"L_dot must have shape \(3,\)"):
        triangle.forward_velocity([0.0, 0.0], [0, 0])


# ---------------------------------------------------------------------------- (7)
def test_singularity_measure_is_zero_on_the_edges(triangle, square):
    for robot in (triangle, square):
        P = edge_points(robot)
        m = robot.singularity_measure(P)
        assert np.all(m <= 1e-15)
        assert np.all(robot.is_singular(P))
    # axis-aligned edges (the triangle's base, all the square's) are exactly singular
    assert np.all(triangle.singularity_measure(edge_points(triangle)[::3]) == 0.0)
    assert np.all(square.singularity_measure(edge_points(square)) == 0.0)


def test_singularity_measure_is_positive_inside(triangle, square, interior_poses):
    for robot in (triangle, square):
        X = interior_poses(robot, 500, margin=1e-3)
        m = robot.singularity_measure(X)
        assert np.all(m > 0) and np.all(m <= 1)
        assert not np.any(robot.is_singular(X))
    # the triangle centroid: every pair 120 deg apart
    assert triangle.singularity_measure([0.0, 0.0]) == pytest.approx(math.sin(2 * math.pi / 3))
    # square centre: adjacent cables at right angles; the diagonal pairs are collinear there
    assert square.singularity_measure([0.0, 0.0]) == pytest.approx(1.0)
    assert square.singularity_measure([0.0, 0.0], pairs="all") == pytest.approx(0.0, abs=1e-15)


def test_singularity_measure_equals_paper_sines_for_three_cables(triangle, random_layout, rng):
    for robot in (triangle, random_layout(3)):
        X = rng.uniform(-1.0, 1.0, size=(100, 2))
        th = np.array([angles_by_hand(robot.anchors, x) for x in X])
        t1, t2, t3 = th.T
        paper = np.min(np.abs([np.sin(t2 - t1), np.sin(t3 - t2), np.sin(t1 - t3)]), axis=0)
        np.testing.assert_allclose(robot.singularity_measure(X), paper, atol=1e-14)
        np.testing.assert_allclose(robot.singularity_measure(X, pairs="all"), paper, atol=1e-14)


def test_pair_sines_are_the_2x2_determinants_of_M(square, rng):
    X = rng.uniform(-0.3, 0.3, size=(10, 2))
    M = square.inverse_jacobian(X)
    s = kin.pair_sines(square.anchors, X)
    for j, k in permutations(range(4), 2):
        np.testing.assert_allclose(s[:, j, k], np.linalg.det(M[:, [j, k], :]), atol=1e-15)


def test_default_pairs_follow_the_polygon_not_the_numbering(square):
    # the square numbered across its diagonals: still zero exactly on the edges, not inside
    crossed = CableRobot(square.anchors[[0, 2, 1, 3]])
    assert kin.hull_pairs(crossed.anchors) == [(0, 2), (2, 1), (1, 3), (3, 0)]
    assert kin.hull_pairs(square.anchors) == kin.adjacent_pairs(4)
    assert np.all(crossed.singularity_measure(edge_points(square)) == 0.0)
    assert crossed.singularity_measure([0.1, 0.1]) > 0.5  # on a diagonal, inside
    assert kin.hull_pairs(CableRobot([[0, 0], [1, 0]]).anchors) == [(0, 1)]
    # an anchor inside the hull is on no edge
    inner = CableRobot([[0, 0], [2, 0], [1, 0.5], [1, 2]])
    assert kin.hull_pairs(inner.anchors) == [(0, 1), (1, 3), (3, 0)]


def test_singularity_measure_bad_pairs(triangle):
    np.testing.assert_allclose(
        triangle.singularity_measure([0.1, 0.0], pairs=np.array([[0, 1], [1, 2]])),
        triangle.singularity_measure([0.1, 0.0], pairs=[(0, 1), (1, 2)]),
    )
    with pytest.raises(ValueError, match="at least one cable pair"):
        triangle.singularity_measure([0.0, 0.0], pairs=[])
    with pytest.raises(ValueError, match="not two integer cable indices"):
        triangle.singularity_measure([0.0, 0.0], pairs=[(0, 1.5)])
    with pytest.raises(TypeError, match="pairs must be"):
        triangle.singularity_measure([0.0, 0.0], pairs=3)


# ---------------------------------------------------------------------------- properties
coord = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(
    anchors=st.lists(st.tuples(coord, coord), min_size=3, max_size=6),
    x=st.tuples(coord, coord),
    data=st.data(),
)
def test_property_fk_inverts_lengths_on_random_layouts(anchors, x, data):
    A = np.array(anchors)
    n = len(A)
    assume(np.min(np.linalg.norm(A[:, None] - A[None], axis=-1) + 9 * np.eye(n)) > 0.1)
    assume(np.linalg.svd(A - A.mean(0), compute_uv=False)[1] > 0.05)
    robot = CableRobot(A)
    x = np.array(x)
    assume(robot.cable_lengths(x).min() > 0.02)
    j, k = data.draw(st.sampled_from([(a, b) for a in range(n) for b in range(n) if a != b]))
    assume(abs(kin.pair_sines(A, x)[j, k]) > 0.02)
    np.testing.assert_allclose(robot.forward_kinematics(robot.cable_lengths(x), (j, k)), x,
                               atol=1e-9)
    np.testing.assert_allclose(robot.forward_kinematics_lsq(robot.cable_lengths(x))[0], x,
                               atol=1e-9)
    v = np.array([0.3, -0.7])
    got, res = robot.forward_velocity(x, robot.cable_rates(x, v), pair=(j, k))
    np.testing.assert_allclose(got, v, atol=1e-9)
    assert np.abs(res).max() < 1e-9
