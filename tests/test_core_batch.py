"""The batch path of :mod:`cddr_opt.allocation.core`: ``build_problem``'s geometry and
validation, ``verify_tensions`` and ``finalize``, against direct formulas (einsum, broadcasting)
written here, on batches larger than one block (``core.CHUNK``)."""

from __future__ import annotations

import numpy as np
import pytest

from cddr_opt import CableRobot, SingularPoseError, allocate
from cddr_opt.allocation import core
from cddr_opt.allocation.core import (
    FAILED,
    FEASIBLE,
    INFEASIBLE,
    OPTIMAL,
    MethodOutput,
    build_problem,
    finalize,
    verify_tensions,
)

SQUARE = CableRobot.paper_square()
N_BIG = 2 * core.CHUNK + 37  # three blocks, the last one partial


def reference_check(S, F, lo, hi, T, tol):
    """The output check written directly: (N, n) broadcasting and einsum."""
    r = np.einsum("pij,pj->pi", S, T) - F
    res = np.hypot(r[:, 0], r[:, 1])
    viol = np.maximum(np.maximum(lo - T, T - hi).max(axis=1), 0.0)
    bmax = np.where(np.isfinite(hi), hi, lo).max(axis=1)
    scale = np.hypot(F[:, 0], F[:, 1]) + np.abs(T).sum(axis=1) + bmax
    finite = np.all(np.isfinite(T), axis=1)
    return res, viol, finite & (res <= tol * scale) & (viol <= tol * scale)


@pytest.fixture
def poses():
    rng = np.random.default_rng(7)
    x = rng.uniform(-0.3, 0.3, (N_BIG, 2))
    ang = rng.uniform(0, 2 * np.pi, N_BIG)
    return x, np.column_stack([np.cos(ang), np.sin(ang)])


def test_geometry_matches_definition(poses):
    """S (9) and the lengths (1): the definition -(x - a_i) / l_i to the last bit or two (the
    lengths are sqrt(dx^2 + dy^2), not hypot), unit columns."""
    x, f = poses
    pb = build_problem(SQUARE.anchors, x, f, 0.1, 10.0)
    d = x[:, None, :] - SQUARE.anchors[None]
    L = np.hypot(d[..., 0], d[..., 1])
    S = -(d / L[..., None]).transpose(0, 2, 1)
    assert pb.S.shape == (N_BIG, 2, 4) and pb.S.flags.c_contiguous
    assert np.allclose(pb.S, S, rtol=5e-16, atol=0) and np.allclose(pb.lengths, L, rtol=5e-16)
    assert np.all(np.abs(np.hypot(pb.S[:, 0], pb.S[:, 1]) - 1.0) <= 5e-16)
    assert np.allclose(pb.S, SQUARE.structure_matrix(x), rtol=0, atol=1e-15)
    assert pb.t_min.shape == pb.t_max.shape == (N_BIG, 4)
    assert np.all(pb.t_min == 0.1) and np.all(pb.t_max == 10.0)
    assert not pb.t_min.flags.writeable and not pb.t_max.flags.writeable


@pytest.mark.parametrize("scale", [1e-120, 1e-30, 1e30, 1e120])
def test_geometry_at_extreme_scales(poses, scale):
    """Robots of any size: the same unit columns (the squares would underflow or overflow
    outside [1e-100, 1e100] m, where hypot is used) and lengths scaled with the robot."""
    x, f = poses
    ref = build_problem(SQUARE.anchors, x, f)
    pb = build_problem(SQUARE.anchors * scale, x * scale, f)
    assert np.allclose(pb.S, ref.S, rtol=0, atol=2e-15)
    assert np.allclose(pb.lengths, ref.lengths * scale, rtol=1e-14, atol=0)


def test_bound_errors_on_every_shape(poses):
    """The checks on the (1, n) base of shared bounds give the (N, n) messages."""
    x, f = poses
    A = SQUARE.anchors
    with pytest.raises(ValueError, match=r"t_min > t_max for cable 3: 5 N > 4 N"):
        build_problem(A, x, f, [0, 0, 5, 5], [9, 9, 4, 4])
    per_pose = np.full((N_BIG, 4), 9.0)
    per_pose[N_BIG - 2, 1] = 0.05  # in the last block
    with pytest.raises(ValueError, match=r"t_min > t_max for cable 2: 0.1 N > 0.05 N"):
        build_problem(A, x, f, 0.1, per_pose)
    lo = np.zeros((N_BIG, 4))
    lo[core.CHUNK + 3, 0] = np.nan
    with pytest.raises(ValueError, match="t_min contains NaN"):
        build_problem(A, x, f, lo, 10.0)
    with pytest.raises(ValueError, match="t_max cannot be -inf"):
        build_problem(A, x, f, 0.0, [1, 1, -np.inf, 1])
    with pytest.raises(ValueError, match=r"t_min must be non-negative.*got -1"):
        build_problem(A, x, f, [0, -1, 0, 0], 10.0)
    with pytest.raises(ValueError, match="t_min must be finite"):
        build_problem(A, x, f, [0, np.inf, 0, 0], np.inf)
    with pytest.raises(ValueError, match=r"t_max must be a scalar, shape \(4,\)"):
        build_problem(A, x, f, 0.0, np.ones((2, 4)))


def test_pose_at_anchor_in_a_later_block(poses):
    x, f = poses
    x = x.copy()
    x[core.CHUNK + 5] = SQUARE.anchors[1]
    x[core.CHUNK + 9] = SQUARE.anchors[0]
    with pytest.raises(SingularPoseError, match=r"at anchor 2: cable 2 has no direction"):
        build_problem(SQUARE.anchors, x, f, 0.0, 10.0)


@pytest.mark.parametrize("shared", [True, False])
def test_verify_matches_direct_formula(poses, shared):
    """Random tensions (some exact, some off, NaN and inf rows), shared or per-pose bounds with
    infinite upper bounds: the blockwise check equals the direct formula."""
    x, f = poses
    rng = np.random.default_rng(3)
    if shared:
        lo, hi = np.array([0.1, 0.0, 0.2, 0.1]), np.array([10.0, np.inf, 5.0, 10.0])
    else:
        lo = rng.uniform(0, 0.5, (N_BIG, 4))
        hi = np.where(rng.random((N_BIG, 4)) < 0.3, np.inf, rng.uniform(1, 8, (N_BIG, 4)))
    pb = build_problem(SQUARE.anchors, x, f, lo, hi)
    out = allocate(SQUARE, x, f, "qp", lo, hi)
    T = np.where(np.isfinite(out.tensions), out.tensions, 1.0)
    T[::7] += rng.normal(scale=1e-5, size=T[::7].shape)  # some outside tol
    T[::11] *= 1 + 1e-9  # some inside
    T[5, 2] = np.nan
    T[6, 1] = np.inf
    T[7, 0] = -np.inf
    T[8, 3] = 1e308  # |t| sums overflow
    T[8, 2] = 1e308
    lo_f, hi_f = np.broadcast_to(lo, T.shape), np.broadcast_to(hi, T.shape)
    for tol in (1e-6, 1e-12):
        res, viol, ok = verify_tensions(pb, T, tol)
        with np.errstate(invalid="ignore", over="ignore"):
            rres, rviol, rok = reference_check(pb.S, pb.force, lo_f, hi_f, T, tol)
        fin = np.all(np.isfinite(T), axis=1)
        assert np.allclose(res[fin], rres[fin], rtol=1e-12, atol=1e-15)
        assert np.array_equal(viol[fin], rviol[fin])
        rok[8] = False  # the direct formula's scale is inf there: it would accept 1e308 N
        assert np.array_equal(ok, rok)
        assert not ok[[5, 6, 7, 8]].any()
    assert 0 < ok.sum() < N_BIG


def test_finalize_statuses(poses):
    """finalize: claimed answers that pass are kept, others become 'verification failed';
    unclaimed rows are NaN whatever the method put there; the method's arrays are not changed."""
    x, f = poses
    pb = build_problem(SQUARE.anchors, x, f, 0.1, 10.0)
    good = allocate(SQUARE, x, f, "qp", 0.1, 10.0)
    T = np.where(np.isfinite(good.tensions), good.tensions, 0.5)
    status = np.where(good.feasible, OPTIMAL, INFEASIBLE).astype(np.int8)
    status[1::4] = np.where(good.feasible[1::4], FEASIBLE, FAILED)
    T[3] += 1.0  # claimed but wrong
    status[3] = OPTIMAL
    obj = np.ones(N_BIG)
    out = MethodOutput(T.copy(), status.copy(), obj.copy(), "test")
    a = finalize(pb, out, "qp", 0.0, 1e-6)
    assert np.array_equal(out.tensions, T) and np.array_equal(out.status, status)
    claimed = (status == OPTIMAL) | (status == FEASIBLE)
    expect_ok = claimed.copy()
    expect_ok[3] = False
    assert np.array_equal(a.feasible, expect_ok)
    assert a.status[3] == "verification failed"
    assert np.array_equal(a.status[~claimed], np.where(status[~claimed] == FAILED,
                                                       "solver failed", "infeasible"))
    assert set(a.status[expect_ok]) <= {"optimal", "feasible"}
    assert np.all(np.isnan(a.tensions[~expect_ok])) and np.all(np.isnan(a.objective[~expect_ok]))
    assert np.all(np.isnan(a.residual[~expect_ok])) and np.all(np.isnan(a.bound_violation[
        ~expect_ok]))
    assert np.array_equal(a.tensions[expect_ok], T[expect_ok])
    assert np.all(a.residual[expect_ok] <= 1e-12)
    assert all(type(s) is str for s in a.status[:100])
    assert np.array_equal(a.status == "optimal", (status == OPTIMAL) & expect_ok)


def test_batch_equals_single_poses(poses):
    """The batch path and one-pose calls give the same answers and statuses."""
    x, f = poses
    k = slice(0, 40)
    for method in ("qp", "lp", "pinv"):
        b = allocate(SQUARE, x[k], f[k], method, 0.1, 10.0)
        for i in range(40):
            s = allocate(SQUARE, x[i], f[i], method, 0.1, 10.0)
            assert s.status == b.status[i]
            assert np.allclose(s.tensions, b.tensions[i], rtol=0, atol=1e-12, equal_nan=True)
