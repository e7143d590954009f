"""The bounded dual simplex behind the ``lp`` kernel: its paths, against HiGHS and direct checks.

:mod:`cddr_opt.allocation.kernels.dual_simplex` is the engine of ``solve_linear``; these tests
aim at its individual paths (ties and degenerate pivots, the Farkas row of an empty ratio test,
the shifted costs and primal clean-up for ``t_max = inf`` with negative costs, rank-deficient
``S``, square and wide ``S``, the re-inversion fallback) with references independent of it:
HiGHS (``scipy.optimize.linprog``) and NumPy checks of every returned vector.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from test_kernel_lp import check_farkas, check_tensions

from cddr_opt.allocation.kernels.dual_simplex import _invert, dual_simplex, layout, scratch_size
from cddr_opt.allocation.kernels.feasibility import max_pivots
from cddr_opt.allocation.kernels.linear import solve_linear
from cddr_opt.allocation.kernels.simplex import INFEASIBLE_P1
from cddr_opt.allocation.status import INFEASIBLE, OPTIMAL, UNBOUNDED

SEED = 515
RTOL = 1e-9
CODES = {0: OPTIMAL, 2: INFEASIBLE, 3: UNBOUNDED}


def against_highs(S, w, lo, hi, cost):
    """Solve with the kernel, compare statuses and optima with HiGHS pose by pose, check all."""
    N, m, n = S.shape
    lo = np.broadcast_to(lo, (N, n))
    hi = np.broadcast_to(hi, (N, n))
    cost = np.broadcast_to(cost, (N, n))
    res = solve_linear(S, w, lo, hi, cost)
    for p in range(N):
        bounds = [(a, None if np.isinf(b) else b) for a, b in zip(lo[p], hi[p], strict=True)]
        ref = linprog(cost[p], A_eq=S[p], b_eq=w[p], bounds=bounds, method="highs")
        assert res.status[p] == CODES[ref.status], (p, ref.status, res.status[p])
        if ref.status == 0:
            assert abs(res.objective[p] - ref.fun) <= RTOL * max(1.0, abs(ref.fun)), p
    opt = res.status == OPTIMAL
    if opt.any():
        check_tensions(S[opt], w[opt], lo[opt], hi[opt], res.tensions[opt])
        assert (res.certificate[opt] <= 1e-10).all()
    inf = res.status == INFEASIBLE
    if inf.any():
        assert res.farkas is not None
        check_farkas(S[inf], w[inf], lo[inf], hi[inf], res.farkas[inf])
    assert (res.iterations <= 2 * max_pivots(m, n)).all()
    return res


def test_degenerate_ties():
    """Repeated cables (equal columns and costs: every ratio test ties) and zero wrenches."""
    rng = np.random.default_rng(SEED)
    N, m = 40, 3
    base = rng.normal(size=(N, m, 4))
    S = np.concatenate([base, base, base[:, :, :2]], axis=2)  # n = 10, columns repeated
    lo, hi = np.full(10, 0.2), np.full(10, 3.0)
    lo[::2] = 0.0
    w = rng.normal(size=(N, m)) * 2.0
    w[:8] = np.einsum("pkj,j->pk", S[:8], lo)  # every cable at t_min: a degenerate vertex
    w[8:16] = np.einsum("pkj,j->pk", S[8:16], np.full(10, 1.0))  # tied optima
    res = against_highs(S, w, lo, hi, np.ones(10))
    assert (res.status[:16] == OPTIMAL).all() and (res.status == INFEASIBLE).sum() >= 5
    assert np.allclose(res.tensions[:8], lo, atol=1e-12)


@pytest.mark.parametrize(("m", "n"), [(1, 1), (2, 2), (3, 3), (6, 6), (2, 16), (6, 16)])
def test_square_and_wide(m, n):
    """``n = m`` (one basis: the answer is ``S^-1 w`` or nothing) and ``n = 16``."""
    rng = np.random.default_rng(SEED + m * n)
    N = 30
    S = rng.normal(size=(N, m, n))
    t = rng.uniform(0.5, 2.0, size=(N, n))
    w = np.einsum("pkj,pj->pk", S, t)
    w[N // 2:] += rng.normal(size=(N - N // 2, m)) * 3.0  # many of these are infeasible
    res = against_highs(S, w, np.full(n, 0.1), np.full(n, 3.0), rng.uniform(0.5, 2.0, n))
    assert (res.status[: N // 2] == OPTIMAL).all()


def test_negative_costs_finite_bounds():
    """Negative costs with finite ``t_max``: the start puts those cables at ``t_max``."""
    rng = np.random.default_rng(SEED + 1)
    N, m, n = 40, 3, 7
    S = rng.normal(size=(N, m, n))
    w = rng.normal(size=(N, m)) * 2.0
    cost = rng.normal(size=(N, n))
    res = against_highs(S, w, np.zeros(n), np.full(n, 2.0), cost)
    assert (res.status == OPTIMAL).sum() >= 10
    opt = res.status == OPTIMAL
    assert (res.tensions[opt][cost[opt] < 0] > 0).any()


def test_infinite_t_max_primal_cleanup():
    """``t_max = inf`` with negative costs: shifted dual phase, then the primal clean-up.

    Both outcomes of the clean-up occur: bounded optima (a cable with a negative cost held by
    the other constraints) and unbounded LPs (a null-space direction along it).
    """
    # bounded by hand: t1 + t2 = 1, t >= 0, min -t1 + t2 -> t = (1, 0), objective -1
    res = solve_linear([[[1.0, 1.0]]], [[1.0]], [0.0, 0.0], [np.inf, np.inf], [-1.0, 1.0])
    assert res.status[0] == OPTIMAL
    assert np.allclose(res.tensions[0], [1.0, 0.0]) and np.isclose(res.objective[0], -1.0)
    rng = np.random.default_rng(SEED + 2)
    N, m, n = 60, 2, 5
    S = rng.normal(size=(N, m, n))
    S[: N // 2, :, :3] = np.abs(S[: N // 2, :, :3])  # positive columns: t_max = inf bounded
    S[N // 2:, :, 1] = -2.0 * S[N // 2:, :, 0]  # t = (2, 1, 0, ..) s: unbounded, cost -1 a step
    w = np.einsum("pkj,pj->pk", S, rng.uniform(0.2, 1.0, size=(N, n)))
    hi = np.full((N, n), 4.0)
    hi[:, :3] = np.inf
    cost = np.ones((N, n))
    cost[:, 0] = -1.0
    res = against_highs(S, w, np.zeros(n), hi, cost)
    assert (res.status[N // 2:] == UNBOUNDED).all() and (res.status == OPTIMAL).sum() >= 10
    assert (res.objective[res.status == UNBOUNDED] == -np.inf).all()


def test_rank_deficient():
    """A zero row, dependent rows and a rank-one ``S`` at m = 6: artificials stay basic."""
    rng = np.random.default_rng(SEED + 3)
    N, m, n = 36, 6, 8
    S = rng.normal(size=(N, m, n))
    S[:12, 5] = 0.0
    S[12:24, 4] = S[12:24, 0] - 2.0 * S[12:24, 1]
    S[24:] = rng.normal(size=(12, m, 1)) * rng.normal(size=(12, 1, n))
    t = rng.uniform(0.5, 1.5, size=(N, n))
    w = np.einsum("pkj,pj->pk", S, t)
    w[::3] += rng.normal(size=(12, m))  # out of the range of S: infeasible
    res = against_highs(S, w, np.zeros(n), np.full(n, 2.0), np.ones(n))
    assert (res.status[1::3] == OPTIMAL).all() and (res.status[::3] == INFEASIBLE).all()


def test_ill_conditioned_basis():
    """Nearly parallel cables (condition ~1e9): the answer still checks at rounding level."""
    rng = np.random.default_rng(SEED + 4)
    N, m, n = 30, 3, 6
    S = rng.normal(size=(N, m, n))
    S[:, :, 1] = S[:, :, 0] + 1e-9 * rng.normal(size=(N, m))
    t = rng.uniform(0.5, 1.5, size=(N, n))
    w = np.einsum("pkj,pj->pk", S, t)
    res = solve_linear(S, w, np.zeros(n), np.full(n, 2.0))
    assert (res.status == OPTIMAL).all()
    check_tensions(S, w, np.zeros(n), np.full(n, 2.0), res.tensions, rtol=1e-12)


def test_farkas_row_at_unit_scale():
    """An empty dual ratio test returns ``z`` with ``z . b > max_box z . A x`` (the engine)."""
    m, n = 2, 3
    nf, ni = scratch_size(m, n)
    F = np.zeros(nf)
    K = np.zeros(ni, dtype=np.int64)
    ob, olb, oub, oc, _, oy, *_ = layout(m, n)
    A = np.array([[1.0, 0.5, -0.2], [0.1, 1.0, 0.3]])
    b = np.array([5.0, 0.2])  # far outside A [0, 1]^3
    F[: m * n] = A.ravel()
    F[ob:ob + m] = b
    F[olb:olb + n] = 0.0
    F[oub:oub + n] = 1.0
    F[oc:oc + n] = 1.0
    out = dual_simplex(F, K, m, n, 100)
    assert out[0] == INFEASIBLE_P1
    z = F[oy:oy + m]
    g = z @ A
    assert z @ b > np.where(g > 0, g, 0.0).sum() + 1e-6


def test_invert_fallback():
    """The re-inversion fallback gives ``B^{-1}`` of the basis columns, or False if singular."""
    rng = np.random.default_rng(SEED + 5)
    m, n = 4, 6
    nf, ni = scratch_size(m, n)
    F = np.zeros(nf)
    K = np.zeros(ni, dtype=np.int64)
    *_, oBi, _, _, _, ocol = layout(m, n)
    A = rng.normal(size=(m, n))
    F[: m * n] = A.ravel()
    K[m:m + n] = -1
    K[:m] = [3, 0, n + 2, 5]  # three cables and the artificial column of row 2
    for k in range(m):
        if K[k] < n:
            K[m + K[k]] = k
    assert _invert(F, K, m, n, oBi, ocol)
    B = np.column_stack([A[:, j] if j < n else np.eye(m)[:, j - n] for j in K[:m]])
    Binv = F[oBi:oBi + m * m].reshape(m, m)
    assert np.allclose(Binv @ B, np.eye(m), atol=1e-12)
    for k in range(m):  # the positions follow the renumbered basis
        if K[k] < n:
            assert K[m + K[k]] == k
    A[:, 5] = A[:, 0] + A[:, 3]  # singular: cable 5 = cable 0 + cable 3 and ...
    A[:, 0] = A[:, 3]  # ... cable 0 = cable 3
    F[: m * n] = A.ravel()
    assert not _invert(F, K, m, n, oBi, ocol)
