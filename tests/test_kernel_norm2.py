"""Tests of the compiled min 2-norm kernel (cddr_opt.allocation.kernels.norm2) for m = 1..6.

References are independent of the kernel: Clarabel through qpsolvers at tight tolerances, an
exhaustive active-set enumeration written here with numpy.linalg (n <= 6), scipy's HiGHS
(linprog) for the exact feasibility status, the NumPy two-row kernel of
cddr_opt.allocation.batch (m = 2), the exact optimum of issue 12's weighted case, and checks of
the KKT conditions and Farkas certificates computed here from the definitions.
"""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from cddr_opt.allocation.kernels import KernelResult, solve_norm2
from cddr_opt.allocation.kernels import norm2 as kn
from cddr_opt.allocation.status import FAILED, INFEASIBLE, OPTIMAL

qpsolvers = pytest.importorskip("qpsolvers")
sparse = pytest.importorskip("scipy.sparse")

INF = np.inf


# ---------------------------------------------------------------------------- problems
def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-2, keepdims=True)


def structure(rng: np.random.Generator, N: int, m: int, n: int) -> np.ndarray:
    """Random cable-robot-like structure matrices (N, m, n).

    m = 1: columns +-1 times a positive size; m = 2, 3: unit force columns (planar / spatial
    point); m = 6: unit forces u_i with moments b_i x u_i of attachment points b_i (|b| < 0.3 m).
    """
    if m == 1:
        sign = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
        return (sign * rng.uniform(0.5, 1.5, (N, n)))[:, None, :]
    if m in (2, 3):
        return unit(rng.normal(size=(N, m, n)))
    if m == 6:
        u = unit(rng.normal(size=(N, 3, n)))
        b = rng.uniform(-0.3, 0.3, (N, 3, n))
        return np.concatenate([u, np.cross(b, u, axis=1)], axis=1)
    raise ValueError(m)


def clarabel(S, f, lo, hi, r=None, w=None):
    """Clarabel (interior point) at 1e-12 tolerances; None if it finds no solution."""
    n = S.shape[1]
    w = np.ones(n) if w is None else w
    r = np.zeros(n) if r is None else r
    fin = np.isfinite(hi)
    G = sparse.csc_matrix(np.vstack([-np.eye(n), np.eye(n)[fin]]))
    h = np.concatenate([-lo, hi[fin]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return qpsolvers.solve_qp(sparse.csc_matrix(np.diag(w**2)), -(w**2) * r, G=G, h=h,
                                  A=sparse.csc_matrix(S), b=f, solver="clarabel",
                                  tol_gap_abs=1e-12,
                                  tol_gap_rel=1e-12, tol_feas=1e-12, max_iter=500)


def lp_feasible(S, f, lo, hi) -> bool:
    """Exact feasibility by HiGHS: some lo <= t <= hi with S t = f."""
    bounds = [(a, None if np.isinf(b) else b) for a, b in zip(lo, hi, strict=True)]
    res = linprog(np.zeros(S.shape[1]), A_eq=S, b_eq=f, bounds=bounds, method="highs")
    return res.status == 0


def enumerate_qp(S, f, lo, hi, r, w):
    """Exhaustive active-set enumeration: every (lower, free, upper) assignment whose
    equality-constrained solution (lstsq) satisfies all KKT conditions. None if infeasible."""
    m, n = S.shape
    for code in itertools.product((0, 1, 2), repeat=n):
        code = np.array(code)
        if np.any((code == 2) & ~np.isfinite(hi)):
            continue
        F = code == 1
        t = np.where(code == 0, lo, np.where(code == 2, hi, 0.0)).astype(float)
        SF = S[:, F]
        rhs = f - S[:, ~F] @ t[~F] - SF @ r[F]
        lam = np.zeros(m)
        if F.any():
            # in y = w (t - r): the minimum-norm solution of (S_F / w_F) y = rhs (SVD), and
            # the multipliers from y = (S_F / w_F)^T lambda
            A = SF / w[F]
            y, *_ = np.linalg.lstsq(A, rhs, rcond=None)
            lam, *_ = np.linalg.lstsq(A.T, y, rcond=None)
            t[F] = r[F] + y / w[F]
        size = 1 + np.abs(f).sum() + np.abs(t).sum() + np.abs(r[F]).sum()  # t_F = r_F + ...
        if np.abs(S @ t - f).sum() > 1e-9 * size:
            continue
        mu = w**2 * (t - r) - S.T @ lam  # bound multipliers: >= 0 at lo, <= 0 at hi
        tol = 1e-9 * (1 + np.abs(t).max() + np.abs(w**2 * r).max())
        if np.any(t[F] < lo[F] - tol) or np.any(t[F] > hi[F] + tol):
            continue
        if np.any(mu[code == 0] < -tol) or np.any(mu[code == 2] > tol):
            continue
        return t
    return None


def check_certificates(res: KernelResult, S, F, lo, hi, r=None, w=None, tol=1e-10):
    """The kernel's claims, checked from the definitions: KKT for optimal poses, Farkas for
    infeasible ones."""
    N, m, n = S.shape
    lo = np.broadcast_to(lo, (N, n))
    hi = np.broadcast_to(hi, (N, n))
    r = np.zeros((N, n)) if r is None else np.broadcast_to(r, (N, n))
    w = np.ones((N, n)) if w is None else np.broadcast_to(w, (N, n))
    ok = res.status == OPTIMAL
    t, lam = res.tensions[ok], res.dual[ok]
    Sk, Fk = S[ok], np.broadcast_to(F, (N, m))[ok]
    resid = np.abs(np.einsum("pij,pj->pi", Sk, t) - Fk).sum(1)
    scale = 1 + np.abs(Fk).sum(1) + np.einsum("pij,pj->p", np.abs(Sk), np.abs(t))
    assert np.all(resid <= tol * scale)
    assert np.all(t >= lo[ok]) and np.all(t <= hi[ok])
    # stationarity and complementarity: the bound multipliers mu = w^2 (t - r) - S^T lambda
    # vanish on free cables, are >= 0 at t_min and <= 0 at t_max (relative to their terms)
    e = w[ok] ** 2 * (t - r[ok])
    sl = np.einsum("pij,pi->pj", Sk, lam)
    mu = e - sl
    size = np.abs(e) + np.einsum("pij,pi->pj", np.abs(Sk), np.abs(lam)) + 1e-300
    at_lo, at_hi = t == lo[ok], t == hi[ok]
    viol = np.where(at_lo, np.maximum(-mu, 0), np.where(at_hi, np.maximum(mu, 0), np.abs(mu)))
    assert np.all(viol <= 1e-9 * size)
    assert np.all(res.certificate[ok] <= tol)
    np.testing.assert_allclose(res.objective[ok], ((w[ok] * (t - r[ok])) ** 2).sum(1),
                               rtol=1e-12)
    bad = res.status == INFEASIBLE
    d = res.farkas[bad]
    sig = np.einsum("pij,pi->pj", S[bad], d)
    # d . s_i at rounding level (1e-12 of |d| |s_i|) counts as zero where t_max is infinite
    dn = np.abs(d).max(1, keepdims=True) * np.abs(S[bad]).sum(1)
    sig = np.where((np.abs(sig) <= 1e-12 * dn) & np.isinf(hi[bad]), 0.0, sig)
    with np.errstate(invalid="ignore"):
        h = np.where(sig > 0, sig * hi[bad], sig * lo[bad]).sum(1)
    assert np.all(np.einsum("pi,pi->p", np.broadcast_to(F, (N, m))[bad], d) > h)
    assert np.all(res.certificate[bad] > 0)
    assert np.all(np.isnan(res.tensions[~ok]))


# ---------------------------------------------------------------------------- m = 2 parity
def paper_square_batch(N: int, seed: int):
    from cddr_opt import CableRobot

    robot = CableRobot.paper_square()
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.45, 0.45, (N, 2))
    ang = rng.uniform(0, 2 * np.pi, N)
    F = np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(0.2, 3.0, (N, 1))
    return robot.structure_matrix(x), F, rng


@pytest.mark.parametrize(("lo", "hi", "weighted"), [(0.1, 10.0, False), (0.1, 3.0, True),
                                                    (0.0, INF, False), (0.5, INF, True)])
def test_m2_reproduces_numpy_kernel(lo, hi, weighted):
    from oracles import batch2 as batch
    S, F, rng = paper_square_batch(3000, seed=1)
    N, _, n = S.shape
    r = rng.uniform(0, 2, (N, n)) if weighted else None
    w = rng.uniform(0.3, 3, (N, n)) if weighted else None
    got = solve_norm2(S, F, lo, hi, weights=w, t_ref=r)
    ref = batch.min_norm2(S, F, lo, hi, t_ref=r, weights=w)
    assert np.array_equal(got.status, ref.status)
    assert (got.status == OPTIMAL).sum() > 100
    ok = got.status == OPTIMAL
    scale = 1 + np.abs(ref.tensions[ok]).max(1, keepdims=True)
    assert np.abs(got.tensions[ok] - ref.tensions[ok]).max() <= 1e-12 * scale.max()
    np.testing.assert_allclose(got.dual[ok], ref.dual[ok], rtol=1e-9, atol=1e-12)
    check_certificates(got, S, F, lo, hi, r, w)


# ---------------------------------------------------------------------------- issue 12 cases
def test_issue12_weighted_case_exact_optimum():
    a = np.array([[-36.096653754203004, 26.148108250821636],
                  [-27.311596244097757, -8.092555599466998],
                  [1.781164719311411, -44.14981388620586],
                  [35.767659681559714, -31.921284287570455],
                  [33.71664606728183, -9.317750235704521]])
    x = np.array([-31.580777702986932, 8.53724006681948])
    f = np.array([0.00138955107632977, -0.00138411674318506])
    w = np.array([0.10894726379510923, 7.797716403647577, 1.135598505918447,
                  0.1699605334893268, 0.6318362410831048])
    r = np.array([45.477778766624944, 43.12743685975083, 5.651234881057049, 38.61025370359382,
                  7.471551162673934])
    u = a - x
    S = (u / np.linalg.norm(u, axis=1, keepdims=True)).T[None]
    res = solve_norm2(S, f, 0.0, 39.043269665831005, weights=w, t_ref=r)
    assert res.status[0] == OPTIMAL
    np.testing.assert_allclose(res.tensions[0], [3.640302052582916, 3.641988078941707, 0, 0, 0],
                               rtol=1e-12, atol=1e-12)
    check_certificates(res, S, f, 0.0, 39.043269665831005, r, w)


@pytest.mark.parametrize("ratio", [1e3, 1e5, 1e8])
def test_large_tension_ratio_no_miss(ratio):
    """Tensions 1e3..1e8 times the force and the lower bounds (a large reference tension,
    no upper bound): every pose feasible, every answer the enumeration's optimum."""
    rng = np.random.default_rng(int(np.log10(ratio)))
    N, m, n = 30, 2, 5
    S = structure(rng, N, m, n)
    F = rng.normal(size=(N, m))
    lo = rng.uniform(0, 1, (N, n))
    r = ratio * rng.uniform(0.5, 1.5, (N, n))
    w = rng.uniform(0.2, 5, (N, n))
    res = solve_norm2(S, F, lo, INF, weights=w, t_ref=r)
    check_certificates(res, S, F, lo, INF, r, w)
    for p in range(N):
        feas = lp_feasible(S[p], F[p], lo[p], np.full(n, INF))
        assert (res.status[p] == OPTIMAL) == feas
        if feas:
            ref = enumerate_qp(S[p], F[p], lo[p], np.full(n, INF), r[p], w[p])
            assert ref is not None
            # the reference's own rounding: t_F = r_F + S_F^T lambda / w^2 cancels digits of r
            tol = 1e-9 * np.abs(ref).max() + 1e-14 * np.abs(r[p]).max()
            assert np.abs(res.tensions[p] - ref).max() <= tol
    assert (res.status == OPTIMAL).sum() >= N // 2
    assert np.nanmax(res.tensions) > 0.3 * ratio  # tensions ratio times the force and bounds


@pytest.mark.parametrize("ratio", [1e4, 1e8])
def test_large_tension_ratio_bounded(ratio):
    """Nearly antiparallel cable pairs: internal forces ``ratio`` times the wrench are needed
    to meet large lower bounds; statuses equal HiGHS's, tensions equal Clarabel's."""
    rng = np.random.default_rng(7)
    N, n = 25, 4
    S = np.empty((N, 2, n))
    for p in range(N):
        th = rng.uniform(0, 2 * np.pi)
        e = 1.0 / ratio
        angs = np.array([th, th + np.pi + e, th + np.pi / 2, th + 1.5 * np.pi - e])
        S[p] = np.vstack([np.cos(angs), np.sin(angs)])
    F = rng.normal(size=(N, 2))
    lo, hi = 0.0, 3.0 * ratio
    res = solve_norm2(S, F, lo, hi)
    check_certificates(res, S, F, lo, hi)
    for p in range(N):
        feas = lp_feasible(S[p], F[p], np.zeros(n), np.full(n, hi))
        assert (res.status[p] == OPTIMAL) == feas
        if feas:
            ref = enumerate_qp(S[p], F[p], np.zeros(n), np.full(n, hi), np.zeros(n), np.ones(n))
            assert np.abs(res.tensions[p] - ref).max() <= 1e-9 * np.abs(ref).max()


# ---------------------------------------------------------------------------- any m
@pytest.mark.parametrize("max_iter", [kn.DEFAULT_MAX_ITER, 0])  # Newton; the active-set method
@pytest.mark.parametrize(("m", "n"), [(1, 3), (2, 4), (3, 5), (3, 8), (6, 8), (6, 12)])
def test_against_clarabel_and_highs(m, n, max_iter):
    rng = np.random.default_rng(100 * m + n)
    N = 40
    S = structure(rng, N, m, n)
    lo = rng.uniform(0.0, 0.5, (N, n))
    hi = np.where(rng.random((N, n)) < 0.2, INF, lo + rng.uniform(1.0, 4.0, (N, n)))
    F = rng.normal(size=(N, m)) * rng.uniform(0.5, 2.5, (N, 1))
    # half the wrenches from tensions inside the bounds (feasible), half random
    t0 = lo + rng.uniform(0, 1, (N, n)) * np.where(np.isinf(hi), 3.0, hi - lo)
    F[::2] = np.einsum("pij,pj->pi", S, t0)[::2]
    r = rng.uniform(0, 2, (N, n))
    w = rng.uniform(0.5, 2.0, (N, n))
    res = solve_norm2(S, F, lo, hi, weights=w, t_ref=r, max_iter=max_iter)
    check_certificates(res, S, F, lo, hi, r, w)
    n_opt = 0
    for p in range(N):
        feas = lp_feasible(S[p], F[p], lo[p], hi[p])
        assert res.status[p] == (OPTIMAL if feas else INFEASIBLE)
        if feas:
            n_opt += 1
            ref = clarabel(S[p], F[p], lo[p], hi[p], r[p], w[p])
            assert ref is not None
            scale = 1 + np.abs(ref).max()
            assert np.abs(res.tensions[p] - ref).max() <= 1e-9 * scale
    assert 5 <= n_opt <= N - 1  # both kinds of pose are exercised


@pytest.mark.parametrize(("m", "n"), [(1, 4), (2, 5), (3, 5), (3, 6)])
def test_against_enumeration_binding_bounds(m, n):
    rng = np.random.default_rng(7 * m + n)
    N = 25
    S = structure(rng, N, m, n)
    lo = np.full((N, n), 0.2)
    hi = np.full((N, n), 1.5)
    F = rng.normal(size=(N, m)) * 1.2
    r = rng.uniform(0, 1.5, (N, n))
    w = rng.uniform(0.5, 2.0, (N, n))
    for max_iter in (kn.DEFAULT_MAX_ITER, 0):  # Newton, and the active-set method alone
        res = solve_norm2(S, F, lo, hi, weights=w, t_ref=r, max_iter=max_iter)
        check_certificates(res, S, F, lo, hi, r, w)
        for p in range(N):
            ref = enumerate_qp(S[p], F[p], lo[p], hi[p], r[p], w[p])
            if ref is None:
                assert res.status[p] == INFEASIBLE
            else:
                assert res.status[p] == OPTIMAL
                assert np.abs(res.tensions[p] - ref).max() <= 1e-9 * (1 + np.abs(ref).max())


def test_sixteen_cables_m6():
    rng = np.random.default_rng(16)
    N, m, n = 20, 6, 16
    S = structure(rng, N, m, n)
    F = rng.normal(size=(N, m)) * 3
    F[::2] = np.einsum("pij,pj->pi", S, rng.uniform(0.1, 2.0, (N, n)))[::2]
    res = solve_norm2(S, F, 0.1, 2.0)
    check_certificates(res, S, F, 0.1, 2.0)
    for p in range(N):
        feas = lp_feasible(S[p], F[p], np.full(n, 0.1), np.full(n, 2.0))
        assert res.status[p] == (OPTIMAL if feas else INFEASIBLE)
        if feas:
            ref = clarabel(S[p], F[p], np.full(n, 0.1), np.full(n, 2.0))
            assert np.abs(res.tensions[p] - ref).max() <= 1e-9 * (1 + np.abs(ref).max())
    assert (res.status == OPTIMAL).sum() >= 5


# ---------------------------------------------------------------------------- rank deficiency
def test_rank_deficient_rows():
    """A raw S with a dependent row (row 3 = row 1 + row 2): consistent wrenches are solved as
    the two-row problem, inconsistent ones proved infeasible."""
    rng = np.random.default_rng(3)
    N, n = 30, 5
    S2 = structure(rng, N, 2, n)
    S3 = np.concatenate([S2, S2[:, :1] + S2[:, 1:2]], axis=1)
    F2 = rng.normal(size=(N, 2))
    F3 = np.column_stack([F2, F2.sum(1)])
    two = solve_norm2(S2, F2, 0.1, 3.0)
    three = solve_norm2(S3, F3, 0.1, 3.0)
    assert np.array_equal(two.status, three.status)
    ok = two.status == OPTIMAL
    assert ok.sum() > 5
    np.testing.assert_allclose(three.tensions[ok], two.tensions[ok], atol=1e-12)
    check_certificates(three, S3, F3, 0.1, 3.0)
    off = F3.copy()
    off[:, 2] += 0.1
    bad = solve_norm2(S3, off, 0.1, 3.0)
    assert np.all(bad.status == INFEASIBLE)
    check_certificates(bad, S3, off, 0.1, 3.0)


def test_rank_deficient_columns_and_square_centre():
    """All cables parallel (rank 1): along the line feasible and optimal, across infeasible;
    the paper square's centre (opposite cables, n = 4) is an ordinary pose."""
    s = np.array([0.6, 0.8])
    S = np.stack([s, -s, 2 * s], axis=1)[None].repeat(2, 0)
    F = np.array([0.5 * s, [0.8, -0.6]])
    res = solve_norm2(S, F, 0.0, INF)
    assert list(res.status) == [OPTIMAL, INFEASIBLE]
    ref = clarabel(S[0], F[0], np.zeros(3), np.full(3, INF))
    np.testing.assert_allclose(res.tensions[0], ref, atol=1e-9)
    check_certificates(res, S, F, 0.0, INF)
    from cddr_opt import CableRobot

    Sc = CableRobot.paper_square().structure_matrix(np.zeros((1, 2)))
    Fc = np.array([[0.3, -0.7]])
    res = solve_norm2(Sc, Fc, 0.1, 5.0)
    assert res.status[0] == OPTIMAL
    np.testing.assert_allclose(res.tensions[0], clarabel(Sc[0], Fc[0], np.full(4, 0.1),
                                                         np.full(4, 5.0)), atol=1e-9)


# ---------------------------------------------------------------------------- one implementation
def test_single_pose_bit_identical_to_batch():
    """A pose alone, in a small batch (calling thread) and in a large one (thread pool)."""
    rng = np.random.default_rng(5)
    N = kn._SERIAL_MAX * 3 + 7
    for m, n in ((2, 4), (6, 8)):
        S = structure(rng, N, m, n)
        F = rng.normal(size=(N, m))
        big = solve_norm2(S, F, 0.1, 3.0)
        small = solve_norm2(S[:50], F[:50], 0.1, 3.0)
        for p in (0, 17, 49):
            one = solve_norm2(S[p:p + 1], F[p], 0.1, 3.0)
            for res in (big, small):
                assert np.array_equal(one.tensions[0], res.tensions[p], equal_nan=True)
                assert np.array_equal(one.dual[0], res.dual[p], equal_nan=True)
                assert one.status[0] == res.status[p]
        assert (big.status == OPTIMAL).any() and (big.status == INFEASIBLE).any()


def test_warm_start():
    S, F, _ = paper_square_batch(400, seed=9)
    cold = solve_norm2(S, F, 0.1, 4.0)
    warm = solve_norm2(S, F, 0.1, 4.0, dual0=cold.dual)  # NaN rows: default start
    assert np.array_equal(warm.status, cold.status)
    ok = cold.status == OPTIMAL
    np.testing.assert_allclose(warm.tensions[ok], cold.tensions[ok], atol=1e-13)
    assert np.all(warm.iterations[ok] == 0)
    # a neighbouring pose's dual (a control loop): same answers as a cold start
    shifted = solve_norm2(S[1:], F[1:], 0.1, 4.0, dual0=cold.dual[:-1])
    assert np.array_equal(shifted.status, cold.status[1:])
    np.testing.assert_allclose(shifted.tensions, cold.tensions[1:], atol=1e-11)


@pytest.mark.parametrize(("m", "n"), [(1, 3), (2, 4), (3, 8), (6, 8), (6, 12)])
def test_far_infeasible_decided_at_start_with_exact_margin(m, n):
    """A wrench far outside the zonotope (finite bounds) is proved infeasible by the start's
    multipliers, before any Newton step, and the certificate is the Farkas margin of the
    direction returned, recomputed here from its definition."""
    rng = np.random.default_rng(40 + m)
    N = 500
    S = structure(rng, N, m, n)
    u = rng.normal(size=(N, m))
    F = 1e3 * u / np.linalg.norm(u, axis=1, keepdims=True)
    lo, hi = 0.5, 10.0
    res = solve_norm2(S, F, lo, hi)
    assert np.all(res.status == INFEASIBLE)
    assert np.all(res.iterations == 0)
    check_certificates(res, S, F, np.full(n, lo), np.full(n, hi))
    d = res.farkas
    sig = np.einsum("pij,pi->pj", S, d)
    tb = np.where(sig > 0, hi, lo)  # the support point of the zonotope in direction d
    h = (sig * tb).sum(1)
    scale = 1 + np.abs(F).sum(1) + (np.abs(S).sum(1) * tb).sum(1)
    margin = ((d * F).sum(1) - h) / (np.abs(d).max(1) * scale)
    np.testing.assert_allclose(res.certificate, margin, rtol=1e-9)
    assert np.all(margin > kn.DEFAULT_TOL)


def test_shared_and_per_pose_inputs_agree():
    rng = np.random.default_rng(2)
    N, m, n = 50, 3, 6
    S = structure(rng, N, m, n)
    F = rng.normal(size=(N, m))
    lo, hi = np.full(n, 0.1), np.full(n, 2.0)
    w, r = rng.uniform(0.5, 2, n), rng.uniform(0, 1, n)
    a = solve_norm2(S, F, lo, hi, weights=w, t_ref=r)
    b = solve_norm2(S, F, np.tile(lo, (N, 1)), np.tile(hi, (N, 1)), weights=np.tile(w, (N, 1)),
                    t_ref=np.tile(r, (N, 1)))
    assert np.array_equal(a.tensions, b.tensions, equal_nan=True)
    assert np.array_equal(a.status, b.status)
    # read-only and broadcast inputs (copied to one compiled type) give the same answers
    Sr = S.copy()
    Sr.flags.writeable = False
    c = solve_norm2(Sr, np.broadcast_to(F, F.shape), np.broadcast_to(lo, (N, n)), hi,
                    weights=w, t_ref=r)
    assert np.array_equal(a.tensions, c.tensions, equal_nan=True)


def test_errors_and_empty_batch():
    S = np.ones((2, 2, 3))
    with pytest.raises(ValueError, match="shape"):
        solve_norm2(np.ones((2, 3)), np.zeros(2), 0, 1)
    with pytest.raises(ValueError, match="1 to 6 rows"):
        solve_norm2(np.ones((1, 7, 8)), np.zeros(7), 0, 1)
    with pytest.raises(ValueError, match="w must have shape"):
        solve_norm2(S, np.zeros(3), 0, 1)
    with pytest.raises(ValueError, match="lo must have shape"):
        solve_norm2(S, np.zeros(2), np.zeros(4), 1)
    with pytest.raises(ValueError, match="tol"):
        solve_norm2(S, np.zeros(2), 0, 1, tol=0.1)
    with pytest.raises(ValueError, match="max_iter"):
        solve_norm2(S, np.zeros(2), 0, 1, max_iter=-1)
    with pytest.raises(ValueError, match="dual0"):
        solve_norm2(S, np.zeros(2), 0, 1, dual0=np.zeros(3))
    with pytest.raises(TypeError, match="weights"):
        solve_norm2(S, np.zeros(2), 0, 1, weights="heavy")
    res = solve_norm2(np.zeros((0, 3, 4)), np.zeros((0, 3)), 0, 1)
    assert res.tensions.shape == (0, 4) and res.dual.shape == (0, 3)


def test_nan_input_is_failed_not_answered():
    S = structure(np.random.default_rng(0), 3, 2, 4)
    S[1, 0, 0] = np.nan
    res = solve_norm2(S, np.array([0.3, 0.2]), 0.1, 2.0)
    assert res.status[1] == FAILED and np.all(np.isnan(res.tensions[1]))
    assert res.status[0] == OPTIMAL


# ---------------------------------------------------------------------------- properties
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(m=st.sampled_from([2, 3, 6]), extra=st.integers(1, 4), seed=st.integers(0, 2**31),
       lo=st.floats(0.0, 0.5), width=st.floats(0.5, 5.0), size=st.floats(0.01, 4.0))
def test_property_status_is_exact_feasibility(m, extra, seed, lo, width, size):
    rng = np.random.default_rng(seed)
    n = m + extra
    S = structure(rng, 1, m, n)
    F = rng.normal(size=(1, m)) * size
    res = solve_norm2(S, F, lo, lo + width)
    check_certificates(res, S, F, lo, lo + width)
    feas = lp_feasible(S[0], F[0], np.full(n, lo), np.full(n, lo + width))
    assert res.status[0] == (OPTIMAL if feas else INFEASIBLE)


@settings(max_examples=30, deadline=None)
@given(m=st.sampled_from([2, 3, 6]), seed=st.integers(0, 2**31),
       c=st.sampled_from([1e-6, 1e-2, 10.0, 1e4]))
def test_property_homogeneous_and_permutation_equivariant(m, seed, c):
    """Scaling (f, bounds, t_ref) by c scales the tensions by c; permuting the cables permutes
    them."""
    rng = np.random.default_rng(seed)
    n = m + 3
    S = structure(rng, 1, m, n)
    F = rng.normal(size=(1, m))
    lo, hi, r = np.full(n, 0.1), np.full(n, 3.0), rng.uniform(0, 1, n)
    w = rng.uniform(0.5, 2, n)
    base = solve_norm2(S, F, lo, hi, weights=w, t_ref=r)
    scaled = solve_norm2(S, c * F, c * lo, c * hi, weights=w, t_ref=c * r)
    perm = rng.permutation(n)
    permuted = solve_norm2(S[:, :, perm], F, lo[perm], hi[perm], weights=w[perm], t_ref=r[perm])
    assert base.status[0] == permuted.status[0]
    if base.status[0] == OPTIMAL:
        # the certificate's 1 N floor makes tiny scales looser: compare at the base's scale
        tol = 1e-9 * (1 + np.abs(base.tensions).max()) * max(1.0, 1.0 / c)
        assert scaled.status[0] == OPTIMAL
        assert np.abs(scaled.tensions[0] / c - base.tensions[0]).max() <= tol
        np.testing.assert_allclose(permuted.tensions[0], base.tensions[0, perm], atol=1e-12)


def test_dim_of_tags_and_integers():
    """The dimension rule of the compiled linear algebra (tag arrays and integers alike)."""
    from cddr_opt.allocation.kernels._linalg import dim

    for m in range(1, kn.MAX_M + 1):
        assert dim(kn._M_TAGS[m]) == m
        assert dim(m) == m
        assert dim(np.int64(m)) == m
