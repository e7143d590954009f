"""The min-max kernel (``linf``: smallest largest tension) against HiGHS, with direct checks.

The reference is HiGHS (``scipy.optimize.linprog``) on the original ``(m + n)``-row LP
``min tau, S t = w, t_i <= tau, t_min <= t <= t_max``; every returned tension vector, Farkas
direction and multiplier is checked here in NumPy, independently of the kernel.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from cddr_opt.allocation.kernels.feasibility import max_pivots
from cddr_opt.allocation.kernels.linf import solve_linf
from cddr_opt.allocation.status import INFEASIBLE, OPTIMAL

SEED = 20261216
RTOL = 1e-9


def highs_linf(S, w, lo, hi, **options):
    """HiGHS on the min-max LP of one pose: ``(status, optimum)``, 0 optimal, 2 infeasible."""
    m, n = S.shape
    bounds = [(a, None if np.isinf(b) else b) for a, b in zip(lo, hi, strict=True)]
    res = linprog(np.r_[np.zeros(n), 1.0], A_ub=np.hstack([np.eye(n), -np.ones((n, 1))]),
                  b_ub=np.zeros(n), A_eq=np.hstack([S, np.zeros((m, 1))]), b_eq=w,
                  bounds=[*bounds, (None, None)], method="highs",
                  options=options or None)
    return res.status, res.fun


def check_answer(S, w, lo, hi, res):
    """Statuses and optima equal to HiGHS; tensions, certificates and Farkas directions valid."""
    N, m, n = S.shape
    lo = np.broadcast_to(lo, (N, n))
    hi = np.broadcast_to(hi, (N, n))
    for p in range(N):
        status, fun = highs_linf(S[p], w[p], lo[p], hi[p])
        assert status in (0, 2)
        assert res.status[p] == (OPTIMAL if status == 0 else INFEASIBLE), (p, status)
        if status == 0:
            assert abs(res.objective[p] - fun) <= RTOL * max(1.0, abs(fun)), (p, fun)
    opt = res.status == OPTIMAL
    t = res.tensions[opt]
    assert np.isfinite(t).all()
    assert (t >= lo[opt]).all() and (t <= hi[opt]).all()
    r = np.abs(np.einsum("pkj,pj->pk", S[opt], t) - w[opt]).sum(1)
    scale = np.abs(w[opt]).sum(1) + np.einsum("pkj,pj->p", np.abs(S[opt]), np.abs(t))
    assert (r <= 1e-10 * scale + 1e-300).all()
    np.testing.assert_array_equal(res.objective[opt], t.max(1, initial=-np.inf))
    assert (res.certificate[opt] <= 1e-10).all()
    assert (res.iterations <= 2 * max_pivots(m + n, 2 * n + 1) + 2 * max_pivots(m, n)).all()
    inf = res.status == INFEASIBLE
    z = res.farkas[inf]
    g = np.einsum("pk,pkj->pj", z, S[inf])
    gs = np.einsum("pk,pkj->pj", np.abs(z), np.abs(S[inf]))
    assert not ((g > 1e-9 * gs) & np.isinf(hi[inf])).any()
    support = np.where(g > 0, g * np.where(np.isinf(hi[inf]), 0.0, hi[inf]), g * lo[inf]).sum(1)
    assert (np.einsum("pk,pk->p", z, w[inf]) > support).all()
    assert (res.certificate[inf] > 0).all()
    assert np.isnan(res.tensions[~opt]).all() and np.isnan(res.dual[~opt]).all()
    assert np.isnan(res.farkas[~inf]).all()
    return opt, inf


def random_batch(rng, m, n, N, *, infinite=False, rank_deficient=False):
    """Random poses; two thirds of the wrenches produced by admissible tensions (feasible)."""
    S = rng.normal(size=(N, m, n))
    if rank_deficient and m > 1:
        S[: N // 3, -1] = 1.5 * S[: N // 3, 0]  # dependent rows
        S[N // 3: 2 * N // 3, -1] = 0.0  # a zero row
    lo = rng.uniform(0.0, 2.0, size=(N, n))
    hi = lo + rng.uniform(0.2, 6.0, size=(N, n))
    t_in = lo + rng.uniform(0, 1, size=(N, n)) * (hi - lo)
    w = np.einsum("pkj,pj->pk", S, t_in)
    k = N // 3
    w[:k] += rng.normal(size=(k, m)) * rng.choice([0.1, 1.0, 5.0], size=(k, 1)) * n
    if infinite:
        hi[:, rng.permutation(n)[: max(1, n // 2)]] = np.inf
    return S, w, lo, hi


CASES = [(1, 1), (1, 4), (2, 1), (2, 2), (2, 4), (2, 7), (3, 2), (3, 3), (3, 8), (3, 16), (6, 3),
         (6, 6), (6, 8), (6, 12), (6, 16), (4, 10), (5, 7)]


@pytest.mark.parametrize(("m", "n"), CASES)
def test_against_highs(m, n):
    rng = np.random.default_rng(SEED + 10 * m + n)
    S, w, lo, hi = random_batch(rng, m, n, 40)
    opt, inf = check_answer(S, w, lo, hi, solve_linf(S, w, lo, hi))
    assert opt.sum() >= 20 and (m == n or inf.sum() >= 1)


@pytest.mark.parametrize(("m", "n"), [(1, 3), (2, 5), (3, 8), (6, 10)])
def test_infinite_t_max(m, n):
    rng = np.random.default_rng(SEED + 100 * m + n)
    S, w, lo, hi = random_batch(rng, m, n, 40, infinite=True)
    opt, _ = check_answer(S, w, lo, hi, solve_linf(S, w, lo, hi))
    assert opt.sum() >= 20
    hi_all = np.full(n, np.inf)  # no upper bound at all: tau is only bounded below
    check_answer(S, w, lo, hi_all, solve_linf(S, w, lo, hi_all))


@pytest.mark.parametrize(("m", "n"), [(2, 4), (3, 6), (6, 9)])
def test_rank_deficient(m, n):
    rng = np.random.default_rng(SEED + 1000 * m + n)
    S, w, lo, hi = random_batch(rng, m, n, 45, rank_deficient=True)
    opt, inf = check_answer(S, w, lo, hi, solve_linf(S, w, lo, hi))
    assert opt[:30].sum() >= 10 and inf[:30].sum() >= 3  # dependent rows: both kinds occur


def test_degenerate_ties():
    """Duplicate cables, fixed cables (t_min = t_max), shared bounds equal for every cable and
    wrenches produced by all-equal tensions: many cables tie at the optimum."""
    rng = np.random.default_rng(SEED + 7)
    N, m, n = 60, 3, 8
    S = rng.normal(size=(N, m, n))
    S[:, :, 4:] = S[:, :, :4]  # every cable twice
    lo = np.full(n, 1.0)
    hi = np.full(n, 4.0)
    w = np.einsum("pkj,j->pk", S, np.full(n, 2.5))
    w[::3] = np.einsum("pkj,pj->pk", S[::3], rng.choice([1.0, 4.0], size=(N // 3, n)))
    res = solve_linf(S, w, lo, hi)
    opt, _ = check_answer(S, w, lo, hi, res)
    assert opt.all()
    lo2 = lo.copy()
    hi2 = hi.copy()
    lo2[2] = hi2[2] = 3.0  # a fixed cable
    w2 = w + S[:, :, 2] * (3.0 - 2.5)
    check_answer(S, w2, lo2, hi2, solve_linf(S, w2, lo2, hi2))


@pytest.mark.parametrize("kind", ["large_tensions", "tiny_wrench", "column_scales"])
def test_badly_scaled(kind):
    """Tensions 1e6 times the wrench scale, wrenches 1e-6 of the bounds' scale, and cable
    columns of sizes 1e-3..1e3: statuses and optima still equal HiGHS's (the kernel scales each
    pose to unit size; its checks are relative)."""
    rng = np.random.default_rng(SEED + len(kind))
    N, m, n = 40, 6, 10
    S, w, lo, hi = random_batch(rng, m, n, N)
    if kind == "large_tensions":
        S, lo, hi, w = S * 1e-3, lo * 1e6, hi * 1e6, w * 1e3
    elif kind == "tiny_wrench":
        lo, hi, w = lo * 1e4, hi * 1e4, w * 1e4
        w[::2] *= 1e-6
    else:
        S = S * 10.0 ** rng.uniform(-3, 3, size=(N, 1, n))
        w = np.einsum("pkj,pj->pk", S, lo + rng.uniform(size=lo.shape) * (hi - lo))
    check_answer(S, w, lo, hi, solve_linf(S, w, lo, hi))


def test_nearly_dependent_rows():
    """Rows of ``S`` equal up to 1e-7: HiGHS at its default tolerances returns tensions with a
    residual above 1e-10 (and a lower optimum); at tight tolerances it agrees with the kernel,
    whose answer passes its own checks, up to the conditioning of these poses."""
    rng = np.random.default_rng(SEED + 5)
    N, m, n = 40, 6, 8
    S, _, lo, hi = random_batch(rng, m, n, N)
    S[:, -1] = S[:, 0] + 1e-7 * rng.normal(size=(N, n))
    w = np.einsum("pkj,pj->pk", S, lo + rng.uniform(size=lo.shape) * (hi - lo))
    res = solve_linf(S, w, lo, hi)
    assert (res.status == OPTIMAL).all() and (res.certificate <= 1e-10).all()
    tight = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
    for p in range(N):
        status, fun = highs_linf(S[p], w[p], lo[p], hi[p], **tight)
        assert status == 0 and res.objective[p] == pytest.approx(fun, rel=1e-7)
    r = np.abs(np.einsum("pkj,pj->pk", S, res.tensions) - w).sum(1)
    scale = np.abs(w).sum(1) + np.einsum("pkj,pj->p", np.abs(S), res.tensions)
    assert (r <= 1e-10 * scale).all()


@pytest.mark.parametrize(("m", "n"), [(2, 3), (3, 5), (4, 6), (6, 8)])
def test_degenerate_integer_data(m, n):
    """Small-integer ``S``, bounds and tensions (some ``t_max = inf``, some ``t_min = t_max``):
    ties everywhere, which take the kernel through its rarer vertex changes (a cable at a bound
    pinning ``tau``, the pinned cable released, ``tau`` leaving the basis at a bound)."""
    rng = np.random.default_rng(SEED + 17 * m + n)
    N = 150
    S = rng.integers(-2, 3, size=(N, m, n)).astype(float)
    lo = rng.integers(0, 3, size=(N, n)).astype(float)
    hi = lo + rng.integers(0, 4, size=(N, n)).astype(float)
    hi[rng.uniform(size=(N, n)) < 0.15] = np.inf
    t = lo + rng.integers(0, 4, size=(N, n)) * np.where(np.isinf(hi), 1.0, (hi - lo) / 3)
    w = np.einsum("pkj,pj->pk", S, t)
    w[::5] += rng.integers(-2, 3, size=w[::5].shape)
    opt, inf = check_answer(S, w, lo, hi, solve_linf(S, w, lo, hi))
    assert opt.sum() >= N // 2 and inf.sum() >= 1


def test_zero_wrench_and_zero_matrix():
    """``w = 0``: the optimum is reached at ``t_min`` if ``S t_min = 0``; a zero ``S`` with
    ``w = 0`` is feasible at any tensions (optimum ``max t_min``), with ``w != 0`` infeasible."""
    S = np.zeros((3, 2, 4))
    S[0] = [[1.0, -1.0, 1.0, -1.0], [1.0, 1.0, -1.0, -1.0]]
    w = np.zeros((3, 2))
    w[2] = [1.0, 0.0]
    lo = np.array([0.5, 0.5, 0.5, 0.5])
    hi = np.array([2.0, 2.0, 2.0, 3.0])
    res = solve_linf(S, w, lo, hi)
    check_answer(S, w, lo, hi, res)
    np.testing.assert_array_equal(res.status, [OPTIMAL, OPTIMAL, INFEASIBLE])
    assert res.objective[0] == pytest.approx(0.5) and res.objective[1] == pytest.approx(0.5)


def test_multipliers_are_the_gradient():
    """On poses with a locally linear optimum, ``dual . dw`` is the change of the HiGHS optimum
    for a small change ``dw`` of the wrench (central differences)."""
    rng = np.random.default_rng(SEED + 11)
    S, w, lo, hi = random_batch(rng, 3, 7, 30)
    res = solve_linf(S, w, lo, hi)
    checked = 0
    for p in np.flatnonzero(res.status == OPTIMAL):
        dw = rng.normal(size=3)
        h = 1e-5 * (1.0 + np.abs(w[p]).max())
        f0 = highs_linf(S[p], w[p], lo[p], hi[p])
        fp = highs_linf(S[p], w[p] + h * dw, lo[p], hi[p])
        fm = highs_linf(S[p], w[p] - h * dw, lo[p], hi[p])
        if fp[0] or fm[0]:
            continue
        if abs((fp[1] - f0[1]) - (f0[1] - fm[1])) > 1e-9 * max(1.0, abs(f0[1])):
            continue  # a kink of the value function: the multipliers are not unique there
        assert res.dual[p] @ dw == pytest.approx((fp[1] - fm[1]) / (2 * h), rel=1e-5, abs=1e-7)
        checked += 1
    assert checked >= 10


@settings(max_examples=25, deadline=None)
@given(m=st.sampled_from([2, 3, 6]), extra=st.integers(0, 6), seed=st.integers(0, 2**31),
       infinite=st.booleans())
def test_property_highs_and_cable_order(m, extra, seed, infinite):
    """Any random batch: the answer equals HiGHS's, and renumbering the cables permutes the
    problem without changing a status or an optimum (beyond rounding)."""
    rng = np.random.default_rng(seed)
    n = m + extra
    S, w, lo, hi = random_batch(rng, m, n, 6, infinite=infinite)
    res = solve_linf(S, w, lo, hi)
    check_answer(S, w, lo, hi, res)
    perm = rng.permutation(n)
    alt = solve_linf(S[:, :, perm], w, lo[:, perm], hi[:, perm])
    np.testing.assert_array_equal(alt.status, res.status)
    opt = res.status == OPTIMAL
    np.testing.assert_allclose(alt.objective[opt], res.objective[opt], rtol=1e-11)


def test_single_pose_is_the_batch():
    """A pose alone and inside a batch gives bit-identical answers (one implementation)."""
    rng = np.random.default_rng(SEED + 3)
    S, w, lo, hi = random_batch(rng, 6, 8, 12)
    res = solve_linf(S, w, lo, hi)
    for p in range(12):
        one = solve_linf(S[p:p + 1], w[p:p + 1], lo[p], hi[p])
        assert one.status[0] == res.status[p]
        np.testing.assert_array_equal(one.tensions[0], res.tensions[p])
        np.testing.assert_array_equal(one.objective[0], res.objective[p])
        np.testing.assert_array_equal(one.dual[0], res.dual[p])


def test_bad_input():
    S = np.ones((1, 2, 3))
    w = np.zeros((1, 2))
    with pytest.raises(ValueError, match="t_min must not exceed t_max"):
        solve_linf(S, w, np.full(3, 2.0), np.ones(3))
    with pytest.raises(ValueError, match="S must be finite"):
        solve_linf(np.full((1, 2, 3), np.nan), w, np.zeros(3), np.ones(3))
    with pytest.raises(ValueError, match="tol"):
        solve_linf(S, w, np.zeros(3), np.ones(3), tol=0.5)
    with pytest.raises(ValueError, match="rows"):
        solve_linf(np.ones((1, 7, 8)), np.zeros((1, 7)), np.zeros(8), np.ones(8))
