"""A compiled bounded-variable primal simplex for one small dense LP (the LP kernels' engine).

The margin and feasibility kernels (:mod:`.margin`, :mod:`.feasibility`; the ``lp`` kernel,
:mod:`.linear`, has its own one-phase dual simplex, :mod:`.dual_simplex`, and the min-max
kernel, :mod:`.linf`, its own m-row simplex; both share this module's pose helpers) write their
pose's problem into preallocated scratch as

    min c^T x   s.t.   A x = b  (r rows),   lb <= x <= ub   (lb finite, ub may be inf)

and calls :func:`simplex`. The method is the textbook two-phase primal simplex with bounded
variables on a dense tableau ``T = B^{-1} [A | I]`` (``r <= m + n`` rows, a few hundred
entries; every pivot is one pass over it):

* Phase 1 starts from the basis of one artificial column per row that has no slack column in
  the basis (rows are sign-flipped so the artificials start non-negative) and minimises their
  sum, the 1-norm of the residual ``b - A x`` over the box. Its optimum is zero iff the box
  meets ``A x = b``; otherwise its final duals ``y`` are a Farkas certificate:
  ``y^T b > max_{lb <= x <= ub} y^T A x`` (strong duality of the phase-1 LP, whose dual is
  ``max_{|y|_inf <= 1} y^T b - max_box y^T A x``). Artificials left basic at zero (dependent
  rows, rank-deficient ``A``) stay basic, fixed at zero, in phase 2.
* Phase 2 minimises ``c^T x`` from the phase-1 basis, artificials fixed at zero.
* Pricing is Dantzig's (largest reduced cost) with a two-pass Harris ratio test (the leaving
  row among the near-ties is the one with the largest pivot); after ``2 r + 2`` degenerate
  pivots in a phase it switches for good to Bland's rule (smallest eligible index, exact ratio
  test with ties to the smallest index), which cannot cycle. Every phase is capped at
  ``max_iter`` pivots (status ``ITER_LIMIT``; never reached in the tests) so every loop has a
  fixed bound; no decision is taken by running out of iterations.
* The answer is then read from the final tableau when that is exact to rounding (``lp``
  kernel, every row with an artificial column: ``B^{-1}`` is the tableau's artificial block;
  kept only if its residual on the original data is at rounding level and its gap and bound
  violation are below ``tol / 100``), and otherwise recomputed from the final basis on the
  original data (an ``r x r`` LU with partial pivoting: ``x_B = B^{-1} (b - N x_N)``,
  ``y = B^{-T} c_B``), so the rounding of the pivots does not accumulate into it. The LU
  costs about a quarter of a small pose's solve, hence the tableau path first (statuses
  unchanged on the benchmark workloads; objectives within 3e-14, tensions 2e-13 and
  multipliers 2e-12 of the LU's, relative to their largest entry). Its relative
  duality gap
  ``(c^T x - q(y)) / scale`` with ``q(y) = b^T y + sum_j min(d_j lb_j, d_j ub_j)``,
  ``d = c - A^T y``, is returned as the certificate (zero exactly at an optimum; an infinite
  ``ub_j`` with ``d_j < 0`` is a dual infeasibility, reported separately).

The callers scale each pose to unit size first (``A`` by ``max |S_ij|``, tensions by the
problem's tension scale, costs by ``max |c|``), so the fixed tolerances below are relative
ones. All functions are ``@njit(cache=True, nogil=True,
error_model="numpy")`` over scratch arrays passed in (no allocation, no array views in the
loops).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..._validation import kernel_array
from ..status import INFEASIBLE, OPTIMAL
from ._threads import n_threads
from .result import KernelResult

__all__ = [
    "DEFAULT_TOL",
    "INFEASIBLE_P1",
    "ITER_LIMIT",
    "MAX_CABLES",
    "MAX_ROWS",
    "OPTIMAL_LP",
    "SINGULAR",
    "UNBOUNDED_LP",
    "simplex",
    "unit_scale",
]

#: Default relative tolerance of the LP kernels' checks: the residual ``|S t - w|_1 <= tol *
#: (|w|_1 + sum_i |s_i|_1 |t_i|)`` (a backward error), bound violations ``<= tol`` times the
#: tension scale before the tensions are clipped into the box, and the relative duality gap.
DEFAULT_TOL = 1e-10
#: Largest wrench dimension ``m`` the kernels accept.
MAX_ROWS = 6
#: Largest number of cables ``n`` the kernels accept (the scratch is sized per call; the bound
#: only keeps the dense tableau small).
MAX_CABLES = 64

#: Internal outcomes of :func:`simplex` (mapped to :mod:`cddr_opt.allocation.status` codes by
#: the callers after their own verification).
OPTIMAL_LP = 0
INFEASIBLE_P1 = 1
UNBOUNDED_LP = 2
ITER_LIMIT = 3
SINGULAR = 4

#: Pivot tolerance on tableau entries (the problem is at unit scale).
_PIV_TOL = 1e-9
#: Reduced-cost tolerance (costs at unit scale).
_DUAL_TOL = 1e-11
#: Harris primal feasibility tolerance of the ratio test (values at unit scale).
_FEAS_TOL = 1e-12
#: A step below this counts as degenerate.
_DEGEN_STEP = 1e-13
#: Relative residual (a backward error) below which phase 2 keeps the tableau's answer instead
#: of recomputing it from an LU of the basis: a few units of rounding of a unit-scale pose.
_FAST_RES = 1e-14


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def unit_scale(v: float) -> float:
    """``v`` as a divisor that brings a quantity of size ``v`` to unit size (1 for 0 or inf).

    (A power of two would make the scaling exact, but ``math.frexp`` costs ~20 ns in numba,
    a tenth of a small pose's whole solve; the scaling's rounding is harmless.)
    """
    if v > 0.0 and v < np.inf:
        return v
    return 1.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _reduced_costs(T, d, c, basis, pos, r, ncol):
    """``d_j = c_j - c_B^T T[:, j]`` for every column (0 for basic ones)."""
    for j in range(ncol):
        if pos[j] >= 0:
            d[j] = 0.0
            continue
        s = c[j]
        for k in range(r):
            s -= c[basis[k]] * T[k, j]
        d[j] = s


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _pivot(T, d, r, ncol, rr, q):
    """Pivot the tableau and the reduced-cost row on entry ``(rr, q)``."""
    inv = 1.0 / T[rr, q]
    for j in range(ncol):
        T[rr, j] *= inv
    T[rr, q] = 1.0
    for k in range(r):
        if k == rr:
            continue
        f = T[k, q]
        if f != 0.0:
            for j in range(ncol):
                T[k, j] -= f * T[rr, j]
            T[k, q] = 0.0
    f = d[q]
    if f != 0.0:
        for j in range(ncol):
            d[j] -= f * T[rr, j]
    d[q] = 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _row_limit(a, value, lo, hi, slack):
    """Return the step at which a basic value changing by ``-a`` per unit step hits a bound.

    ``inf`` if ``|a|`` is below the pivot tolerance or the bound it moves to is infinite.
    """
    if a > _PIV_TOL:
        return (value - lo + slack) / a
    if a < -_PIV_TOL and hi < np.inf:
        return (hi - value + slack) / (-a)
    return np.inf


@njit(cache=True, nogil=True, error_model="numpy")
def _phase(T, beta, basis, pos, atup, d, lb, ub, c, r, ncol, nprice, max_iter):
    """One simplex phase from the current basis; returns ``(outcome, pivots)``.

    ``nprice``: only columns ``j < nprice`` may enter. Outcome ``OPTIMAL_LP``,
    ``UNBOUNDED_LP`` (an entering column with no blocking row and no finite range) or
    ``ITER_LIMIT``.
    """
    _reduced_costs(T, d, c, basis, pos, r, ncol)
    bland = False
    degenerate = 0
    for it in range(max_iter):
        # pricing: the entering column
        q = -1
        best = 0.0
        for j in range(nprice):
            if pos[j] >= 0 or not ub[j] > lb[j]:
                continue
            v = d[j] if atup[j] else -d[j]
            if v > _DUAL_TOL:
                if bland:
                    q = j
                    break
                if v > best:
                    best = v
                    q = j
        if q < 0:
            return OPTIMAL_LP, it
        dirn = -1.0 if atup[q] else 1.0
        rng = ub[q] - lb[q]
        # ratio test; a basic variable changes by -dirn * T[k, q] per unit step
        rr = -1
        theta = rng
        if not bland:
            # Harris pass 1: the largest step with every basic value within _FEAS_TOL of its
            # bounds; pass 2: among the rows blocking within it, the largest pivot
            thmax = rng
            for k in range(r):
                lim = _row_limit(dirn * T[k, q], beta[k], lb[basis[k]], ub[basis[k]],
                                 _FEAS_TOL)
                if lim < thmax:
                    thmax = lim
            if thmax == np.inf:
                return UNBOUNDED_LP, it
            if rng > thmax:  # a row blocks before the entering column's own range
                amax = 0.0
                for k in range(r):
                    a = dirn * T[k, q]
                    lim = _row_limit(a, beta[k], lb[basis[k]], ub[basis[k]], 0.0)
                    if lim <= thmax and abs(a) > amax:
                        amax = abs(a)
                        rr = k
                        theta = lim
        else:  # Bland: the exact smallest ratio, ties to the smallest basic index
            for k in range(r):
                lim = max(_row_limit(dirn * T[k, q], beta[k], lb[basis[k]], ub[basis[k]], 0.0),
                          0.0)
                if lim < theta or (lim == theta and rr >= 0 and basis[k] < basis[rr]):
                    theta = lim
                    rr = k
            if theta == np.inf:
                return UNBOUNDED_LP, it
        if theta < 0.0:
            theta = 0.0
        # move
        for k in range(r):
            beta[k] -= dirn * T[k, q] * theta
        if rr < 0:  # bound flip of the entering column
            atup[q] = not atup[q]
        else:
            bk = basis[rr]
            xq = (ub[q] if atup[q] else lb[q]) + dirn * theta
            a = dirn * T[rr, q]
            atup[bk] = a < 0.0  # a basic value rising to its upper bound leaves at it
            atup[q] = False
            _pivot(T, d, r, ncol, rr, q)
            beta[rr] = xq
            pos[bk] = -1
            pos[q] = rr
            basis[rr] = q
        if theta <= _DEGEN_STEP:
            degenerate += 1
            if degenerate > 2 * r + 2:
                bland = True
    return ITER_LIMIT, max_iter


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _lu_solve(M, piv, r, rhs, transpose):
    """Solve ``M z = rhs`` (or ``M^T z = rhs``) in place in ``rhs`` from an LU of ``M``.

    ``M`` holds the LU factors with row permutation ``piv`` (from :func:`_lu`).
    """
    if not transpose:
        for k in range(r):  # apply the permutation
            p = piv[k]
            if p != k:
                tmp = rhs[k]
                rhs[k] = rhs[p]
                rhs[p] = tmp
        for k in range(r):  # L (unit diagonal)
            s = rhs[k]
            for i in range(k):
                s -= M[k, i] * rhs[i]
            rhs[k] = s
        for k in range(r - 1, -1, -1):  # U
            s = rhs[k]
            for i in range(k + 1, r):
                s -= M[k, i] * rhs[i]
            rhs[k] = s / M[k, k]
    else:
        for k in range(r):  # U^T
            s = rhs[k]
            for i in range(k):
                s -= M[i, k] * rhs[i]
            rhs[k] = s / M[k, k]
        for k in range(r - 1, -1, -1):  # L^T
            s = rhs[k]
            for i in range(k + 1, r):
                s -= M[i, k] * rhs[i]
            rhs[k] = s
        for k in range(r - 1, -1, -1):  # the inverse permutation
            p = piv[k]
            if p != k:
                tmp = rhs[k]
                rhs[k] = rhs[p]
                rhs[p] = tmp


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _lu(M, piv, r):
    """LU factorisation with partial pivoting of ``M[:r, :r]`` in place; False if singular."""
    for k in range(r):
        p = k
        big = abs(M[k, k])
        for i in range(k + 1, r):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                p = i
        if not big > 0.0:
            return False
        piv[k] = p
        if p != k:
            for j in range(r):
                tmp = M[k, j]
                M[k, j] = M[p, j]
                M[p, j] = tmp
        inv = 1.0 / M[k, k]
        for i in range(k + 1, r):
            f = M[i, k] * inv
            M[i, k] = f
            if f != 0.0:
                for j in range(k + 1, r):
                    M[i, j] -= f * M[k, j]
    return True


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def recompute(A, b, lb, ub, c, basis, atup, r, nc, x, y, M, piv):
    """Values ``x`` of every column and duals ``y`` from the basis, on the original ``A``.

    Non-basic columns sit at their bounds; ``x_B = B^{-1} (b - N x_N)``, ``y = B^{-T} c_B``
    with ``B`` the basic columns of ``[A | I]``. False if ``B`` is singular.
    """
    ncol = nc + r
    for j in range(ncol):
        x[j] = ub[j] if atup[j] else lb[j]
    for k in range(r):
        x[basis[k]] = 0.0
    for k in range(r):
        bk = basis[k]
        for i in range(r):
            if bk < nc:
                M[i, k] = A[i, bk]
            else:
                M[i, k] = 1.0 if i == bk - nc else 0.0
    for i in range(r):
        s = b[i]
        for j in range(nc):
            xj = x[j]
            if xj != 0.0:
                s -= A[i, j] * xj
        y[i] = s
    if not _lu(M, piv, r):
        return False
    _lu_solve(M, piv, r, y, False)
    for k in range(r):
        x[basis[k]] = y[k]
    for k in range(r):
        y[k] = c[basis[k]]
    _lu_solve(M, piv, r, y, True)
    return True


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _gap(A, b, lb, ub, c, x, y, r, nc):
    """Relative duality gap of ``(x, y)`` and the largest dual infeasibility (unit scale).

    Columns with ``ub = inf`` and a negative reduced cost make ``q(y) = -inf``; their largest
    ``-d_j`` is returned as the dual infeasibility (and ``lb_j`` used in ``q``). The gap is
    relative to the sum of the absolute terms plus ``sum_j |c_j| max(|lb_j|, |ub_j|)`` (``|x_j|``
    for an infinite ``ub_j``): the objective's size over the box, so that a degenerate optimum
    of value zero (``w = 0``) is judged against the problem's cost scale, not against the
    rounding-level terms of its own (non-unique) duals.
    """
    gap = 0.0
    scale = 0.0
    dinf = 0.0
    for k in range(r):
        gap -= b[k] * y[k]
        scale += abs(b[k] * y[k])
    for j in range(nc):
        dj = c[j]
        for k in range(r):
            dj -= A[k, j] * y[k]
        gap += c[j] * x[j]
        box = max(abs(lb[j]), abs(ub[j]) if ub[j] < np.inf else abs(x[j]))
        scale += abs(c[j] * x[j]) + abs(c[j]) * box
        if dj >= 0.0 or ub[j] == np.inf:
            if dj < 0.0 and -dj > dinf:
                dinf = -dj
            bound = lb[j]
        else:
            bound = ub[j]
        gap -= dj * bound
        scale += abs(dj * bound)
    if scale > 0.0:
        return abs(gap) / scale, dinf
    return abs(gap), dinf


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _residual_ok(A, b, x, basis, r, nc, tol):
    """Tell whether the basic artificials (the residual of ``A x = b``) are small enough.

    The bound is ``tol * (|b|_1 + sum_j |A_j|_1 |x_j|)``.
    """
    infeas = 0.0
    scale = 0.0
    for k in range(r):
        scale += abs(b[k])
        if basis[k] >= nc:
            infeas += abs(x[basis[k]])
    for j in range(nc):
        xj = x[j]
        if xj != 0.0:
            s = 0.0
            for k in range(r):
                s += abs(A[k, j])
            scale += s * abs(xj)
    return infeas <= tol * scale


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def phase1(A, b, lb, ub, basis, atup, r, nc, nart, tol, max_iter, T, beta, pos, d, cw, x, y, M,
           piv, sgn):
    """Phase 1 for ``A x = b, lb <= x <= ub`` from the caller's starting basis.

    Parameters
    ----------
    A, b : ``(>= r, >= nc)``, ``(>= r,)``
        The rows (unit scale). Rows whose ``basis[k] = -1`` start with their artificial column
        basic and are sign-flipped here (``A``, ``b`` modified in place) so that it starts
        non-negative; the other rows start with the column ``basis[k]``, which must be a unit
        column ``e_k`` with a value within its bounds.
    lb, ub : ``(>= nc + r,)``
        Bounds of the ``nc`` structural columns (entries ``nc..nc + r - 1``, the artificials,
        are set here).
    basis : ``(>= r,)`` int64; atup : ``(>= nc + r,)`` bool
        Starting basis (see above) and which non-basic columns start at their upper bound.
    nart : int
        Only the first ``nart`` rows may start with their artificial column; the tableau holds
        just those ``nart`` artificial columns (the min-max and margin LPs start their ``n``
        coupling rows from slacks: a quarter less work a pivot).
    tol : float
        Phase-1 optimum accepted as feasible: ``<= tol * (|b|_1 + sum_j |A_j|_1 |x_j|)``.
    max_iter : int
        Pivot cap of the phase.
    T, beta, pos, d, cw, x, y, M, piv, sgn
        Scratch: tableau ``(>= r, >= nc + r)``, basic values, column positions, reduced costs,
        working costs, column values ``x`` ``(>= nc + r,)`` and duals ``y`` ``(>= r,)`` of the
        sign-flipped rows (outputs), LU ``(>= r, >= r)`` and its pivots, and the row signs
        ``sgn`` ``(>= r,)`` (output: the dual of original row ``k`` is ``sgn[k] * y[k]``).

    Returns
    -------
    outcome, pivots : int, int
        ``OPTIMAL_LP`` (feasible: ``x`` holds the tableau's values of a witness; recompute them
        with :func:`recompute` before use), ``INFEASIBLE_P1`` (``y`` with ``sgn`` is a Farkas
        vector), ``ITER_LIMIT`` or ``SINGULAR``.
    """
    ncol = nc + nart
    # start: structural columns at their bounds, artificials for the rows without a slack
    for j in range(nc):
        pos[j] = -1
    for k in range(r):
        lb[nc + k] = 0.0
        ub[nc + k] = np.inf
        pos[nc + k] = -1
        atup[nc + k] = False
    for k in range(r):
        if basis[k] >= 0:
            pos[basis[k]] = k
    for k in range(r):
        s = b[k]
        for j in range(nc):
            if pos[j] < 0:
                s -= A[k, j] * (ub[j] if atup[j] else lb[j])
        sgn[k] = 1.0
        if basis[k] < 0:
            if k >= nart:  # no artificial column for this row: a caller's error
                return SINGULAR, 0
            if s < 0.0:
                sgn[k] = -1.0
                s = -s
                b[k] = -b[k]
                for j in range(nc):
                    A[k, j] = -A[k, j]
            basis[k] = nc + k
            pos[nc + k] = k
        else:
            ub[nc + k] = 0.0  # the artificial of a row with a slack basis never enters
        beta[k] = s
    for k in range(r):
        for j in range(nc):
            T[k, j] = A[k, j]
        for j in range(nc, ncol):
            T[k, j] = 1.0 if j - nc == k else 0.0
    # phase 1: minimise the sum of the artificials
    for j in range(ncol):
        cw[j] = 1.0 if j >= nc else 0.0
    out, it1 = _phase(T, beta, basis, pos, atup, d, lb, ub, cw, r, ncol, ncol, max_iter)
    if out != OPTIMAL_LP:
        return ITER_LIMIT, it1
    # decide on the tableau's values; confirm an infeasible verdict (and get its Farkas duals)
    # on the values recomputed from the basis
    for j in range(ncol):
        x[j] = ub[j] if atup[j] else lb[j]
    for k in range(r):
        x[basis[k]] = beta[k]
    if _residual_ok(A, b, x, basis, r, nc, tol):
        return OPTIMAL_LP, it1
    if not recompute(A, b, lb, ub, cw, basis, atup, r, nc, x, y, M, piv):
        return SINGULAR, it1
    if _residual_ok(A, b, x, basis, r, nc, tol):
        return OPTIMAL_LP, it1
    return INFEASIBLE_P1, it1


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tableau_residual_ok(A, b, x, r, nc):
    """Tell whether ``|A x + x_art - b|_1 <= _FAST_RES (|b|_1 + sum_j |A_j|_1 |x_j|)``."""
    res = 0.0
    scale = 0.0
    for k in range(r):
        s = x[nc + k] - b[k]
        scale += abs(b[k]) + abs(x[nc + k])
        for j in range(nc):
            v = A[k, j] * x[j]
            s += v
            scale += abs(v)
        res += abs(s)
    return res <= _FAST_RES * scale


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _clip_basic(x, lb, ub, basis, r, nc):
    """Clip the basic structural values into their boxes; return the largest violation."""
    viol = 0.0
    for k in range(r):
        bk = basis[k]
        if bk < nc:
            if x[bk] < lb[bk]:
                viol = max(viol, lb[bk] - x[bk])
                x[bk] = lb[bk]
            elif x[bk] > ub[bk]:
                viol = max(viol, x[bk] - ub[bk])
                x[bk] = ub[bk]
    return viol


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def phase2(A, b, lb, ub, c, basis, atup, r, nc, nart, max_iter, T, beta, pos, d, cw, x, y, M,
           piv, tol):
    """Phase 2 of :func:`phase1`'s feasible basis: ``min c^T x`` with the artificials at zero.

    When every row has an artificial column (``nart == r``, the ``lp`` kernel) the tableau
    holds ``B^{-1}`` in its artificial columns, so the answer is first read from the tableau
    (``x_B = beta``, ``y = B^{-T} c_B``) and accepted if its residual on the original data is
    at rounding level (:data:`_FAST_RES`) and its bound violation and duality gap are below
    ``tol / 100``; otherwise (and always when ``nart < r``) it is recomputed with an LU of the
    basis, as the tableau's rounding is then not small enough to trust.

    Returns ``(outcome, pivots, bound_violation, gap, dual_infeasibility)`` with outcome
    ``OPTIMAL_LP``, ``UNBOUNDED_LP``, ``ITER_LIMIT`` or ``SINGULAR``; ``x`` and ``y`` hold the
    recomputed answer and its duals (of the sign-flipped rows). The bound violation (of the
    recomputed basic values, before they are clipped into their boxes), the relative duality
    gap and the dual infeasibility are at unit scale.
    """
    ncol = nc + nart
    # phase 2: the artificials fixed at zero (basic ones stay, at their rounding-level values)
    for k in range(r):
        ub[nc + k] = 0.0
    for j in range(ncol):
        cw[j] = c[j] if j < nc else 0.0
    out, its = _phase(T, beta, basis, pos, atup, d, lb, ub, cw, r, ncol, nc, max_iter)
    if out != OPTIMAL_LP:
        return out, its, 0.0, np.nan, np.nan
    if nart == r:
        for j in range(ncol):
            x[j] = ub[j] if atup[j] else lb[j]
        for k in range(r):
            x[basis[k]] = beta[k]
        for k in range(r):
            s = 0.0
            for i in range(r):
                s += cw[basis[i]] * T[i, nc + k]
            y[k] = s
        if _tableau_residual_ok(A, b, x, r, nc):
            viol = _clip_basic(x, lb, ub, basis, r, nc)
            gap, dinf = _gap(A, b, lb, ub, cw, x, y, r, nc)
            if viol <= 0.01 * tol and gap <= 0.01 * tol and dinf <= 0.01 * tol:
                return OPTIMAL_LP, its, viol, gap, dinf
    if not recompute(A, b, lb, ub, cw, basis, atup, r, nc, x, y, M, piv):
        return SINGULAR, its, 0.0, np.nan, np.nan
    # clip the recomputed basic values into their boxes for the gap (the caller verifies
    # the tensions again on the original data)
    viol = _clip_basic(x, lb, ub, basis, r, nc)
    gap, dinf = _gap(A, b, lb, ub, cw, x, y, r, nc)
    return OPTIMAL_LP, its, viol, gap, dinf



@njit(cache=True, nogil=True, error_model="numpy")
def simplex(A, b, lb, ub, c, basis, atup, r, nc, nart, tol, max_iter, T, beta, pos, d, cw, x,
            y, M, piv, sgn):
    """Both phases: ``min c^T x, A x = b, lb <= x <= ub`` from the caller's starting basis.

    Arguments as for :func:`phase1` and :func:`phase2`; returns :func:`phase2`'s tuple (with
    the pivots of both phases), or ``(outcome, pivots, 0, nan, nan)`` when phase 1 does not
    end feasible (``INFEASIBLE_P1``: ``y`` with ``sgn`` is a Farkas vector).
    """
    out, it1 = phase1(A, b, lb, ub, basis, atup, r, nc, nart, tol, max_iter, T, beta, pos, d, cw,
                      x, y, M, piv, sgn)
    if out != OPTIMAL_LP:
        return out, it1, 0.0, np.nan, np.nan
    out, it2, viol, gap, dinf = phase2(A, b, lb, ub, c, basis, atup, r, nc, nart, max_iter, T, beta,
                                       pos, d, cw, x, y, M, piv, tol)
    return out, it1 + it2, viol, gap, dinf


# ============================================================================ shared pose helpers
@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def scratch(r, nc):
    """Scratch arrays for :func:`simplex` with ``r`` rows and ``nc`` structural columns.

    Returns ``(A, b, lb, ub, c, basis, atup, T, beta, pos, d, cw, x, y, M, piv, sgn)``.
    """
    ncol = nc + r
    return (np.zeros((r, nc)), np.zeros(r), np.zeros(ncol), np.zeros(ncol), np.zeros(ncol),
            np.zeros(r, dtype=np.int64), np.zeros(ncol, dtype=np.bool_), np.zeros((r, ncol)),
            np.zeros(r), np.zeros(ncol, dtype=np.int64), np.zeros(ncol), np.zeros(ncol),
            np.zeros(ncol), np.zeros(r), np.zeros((r, r)), np.zeros(r, dtype=np.int64),
            np.ones(r))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def bounds_scale(lo, hi, pb, n):
    """``max(|t_min|_inf, |t_max|_inf)`` of bounds row ``pb`` (finite bounds only) [N]."""
    tmax = 0.0
    for j in range(n):
        v = abs(lo[pb, j])
        if v > tmax:
            tmax = v
        v = abs(hi[pb, j])
        if v > tmax and v < np.inf:
            tmax = v
    return tmax


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def wrench_scales(S, w, p, m, n, bmax):
    """:func:`pose_scales` with the bounds' part ``bmax`` (:func:`bounds_scale`) given."""
    smax = 0.0
    for k in range(m):
        for j in range(n):
            v = abs(S[p, k, j])
            if v > smax:
                smax = v
    s_s = unit_scale(smax)
    tmax = 0.0
    for k in range(m):
        v = abs(w[p, k])
        if v > tmax:
            tmax = v
    return s_s, unit_scale(max(tmax / s_s, bmax))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def pose_scales(S, w, lo, hi, p, pb, m, n):
    """Scales of pose ``p``: ``max |S|`` and the tension scale.

    The tension scale is that of ``max(|w|_inf / max|S|, |t_min|_inf, |t_max|_inf)`` (finite
    bounds only) [N]; ``pb`` is the bounds row of the pose.
    """
    return wrench_scales(S, w, p, m, n, bounds_scale(lo, hi, pb, n))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def check_tensions(S, w, lo, hi, t, p, pb, m, n, s_t, tol):
    """Verify tensions ``t`` of pose ``p`` on the original data; clips them into the box.

    Bounds may be broken by at most ``tol * s_t`` before clipping, and the clipped tensions
    must meet ``|S t - w|_1 <= tol * (|w|_1 + sum_i |s_i|_1 |t_i|)``. Returns ``(ok, rel)``
    with ``rel`` the relative residual.
    """
    ok = True
    for j in range(n):
        v = t[j]
        if v < lo[pb, j]:
            if lo[pb, j] - v > tol * s_t:
                ok = False
            t[j] = lo[pb, j]
        elif v > hi[pb, j]:
            if v - hi[pb, j] > tol * s_t:
                ok = False
            t[j] = hi[pb, j]
        elif not v == v:
            ok = False
    res = 0.0
    scale = 0.0
    for k in range(m):
        s = -w[p, k]
        scale += abs(w[p, k])
        for j in range(n):
            v = S[p, k, j] * t[j]
            s += v
            scale += abs(v)
        res += abs(s)
    if not res <= tol * scale:
        ok = False
    rel = res / scale if scale > 0.0 else res
    return ok, rel


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def farkas_margin(S, w, lo, hi, z, p, pb, m, n, tol):
    """Relative margin of a Farkas direction ``z`` for pose ``p`` (normalises ``z`` in place).

    ``(z . w - max_{lo <= t <= hi} z . S t) / scale`` with ``scale`` the sum of the absolute
    terms; positive proves that no ``t`` in the box gives ``S t = w``. A cable with an
    infinite ``t_max`` and ``z . s_i > tol |z|.|s_i|`` makes the maximum infinite (margin
    ``-inf``); below that, ``z . s_i`` counts as zero rounding.
    """
    zmax = 0.0
    for k in range(m):
        if abs(z[k]) > zmax:
            zmax = abs(z[k])
    if not (zmax > 0.0 and zmax < np.inf):
        return -np.inf
    for k in range(m):
        z[k] = z[k] / zmax
    marg = 0.0
    scale = 0.0
    for k in range(m):
        marg += z[k] * w[p, k]
        scale += abs(z[k] * w[p, k])
    for j in range(n):
        g = 0.0
        gs = 0.0
        for k in range(m):
            g += z[k] * S[p, k, j]
            gs += abs(z[k] * S[p, k, j])
        if g > 0.0:
            if hi[pb, j] == np.inf:
                if g > tol * gs:
                    return -np.inf
                h = g * lo[pb, j]
            else:
                h = g * hi[pb, j]
        else:
            h = g * lo[pb, j]
        marg -= h
        scale += abs(h)
    if scale > 0.0:
        return marg / scale
    return -np.inf


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def store(p, st, ob, ce, it, t, lam, z, m, n, T_out, status, obj, dual, its, cert, farkas):
    """Write pose ``p``'s answer: tensions and multipliers where optimal, Farkas where not."""
    status[p] = st
    obj[p] = ob
    cert[p] = ce
    its[p] = it
    for j in range(n):
        T_out[p, j] = t[j] if st == OPTIMAL else np.nan
    for k in range(m):
        dual[p, k] = lam[k] if st == OPTIMAL else np.nan
        farkas[p, k] = z[k] if st == INFEASIBLE else np.nan


#: Poses below which a batch runs on the calling thread only.
PARALLEL_MIN = 4096
_POOL: list[ThreadPoolExecutor] = []


def run_blocks(kernel: Callable[..., None], args: tuple, outs: tuple, N: int) -> None:
    """Run ``kernel(*args, p0, p1, *outs)`` over ``[0, N)`` on every core.

    The compiled drivers release the GIL (``nogil=True``), so a pool of Python threads runs
    them in parallel on contiguous blocks of poses (4 blocks a thread, for balance). This
    replaces a ``prange`` driver, whose parallel lowering cost another 7-13 s of compilation
    per kernel on the development machine for no speed gain; small batches (under
    :data:`PARALLEL_MIN` poses) run on the calling thread without any launch cost.
    """
    workers = n_threads()
    if N < PARALLEL_MIN or workers == 1:
        if N:
            kernel(*args, 0, N, *outs)
        return
    if not _POOL:
        _POOL.append(ThreadPoolExecutor(max_workers=workers,
                                        thread_name_prefix="cddr-lp-kernel"))
    nblock = min(4 * workers, N // 1024)
    edges = np.linspace(0, N, nblock + 1).astype(np.int64)
    futures = [_POOL[0].submit(kernel, *args, int(a), int(b), *outs)
               for a, b in itertools.pairwise(edges)]
    for f in futures:
        f.result()


def run_kernel(kernel: Callable[..., None], args: tuple, N: int, m: int, n: int) -> KernelResult:
    """Allocate a :class:`KernelResult`'s arrays and fill them with :func:`run_blocks`."""
    outs = (np.empty((N, n)), np.empty(N, dtype=np.int8), np.empty(N), np.empty((N, m)),
            np.empty(N, dtype=np.int64), np.empty(N), np.empty((N, m)))
    run_blocks(kernel, args, outs, N)
    T, status, obj, dual, its, cert, farkas = outs
    return KernelResult(T, status, obj, dual, its, cert, farkas)


_INPUT_ERRORS = ("S must be finite", "w must be finite", "t_min must be finite",
                 "t_max must not be NaN or -inf", "t_max must be finite",
                 "t_min must not exceed t_max", "cost must be finite")


@njit(cache=True, nogil=True, error_model="numpy")
def _input_error(S, w, lo, hi, c, finite_hi):
    """Return the inputs' first problem as a 1-based index into ``_INPUT_ERRORS`` (0: none).

    One compiled pass instead of a dozen NumPy reductions (~15 us for a single pose).
    """
    for v in S.ravel():
        if not np.isfinite(v):
            return 1
    for v in w.ravel():
        if not np.isfinite(v):
            return 2
    for v in lo.ravel():
        if not np.isfinite(v):
            return 3
    for v in hi.ravel():
        if v != v or v == -np.inf:
            return 4
        if finite_hi and v == np.inf:
            return 5
    lf = lo.ravel()
    hf = hi.ravel()
    for i in range(lf.size):
        if lf[i] > hf[i]:
            return 6
    for v in c.ravel():
        if not np.isfinite(v):
            return 7
    return 0


def as_batch(S: ArrayLike, w: ArrayLike, lo: ArrayLike, hi: ArrayLike,
             cost: ArrayLike | None = None,
             *, finite_hi: bool = False) -> tuple[np.ndarray, ...]:
    """Return validated C-contiguous float64 ``S (N, m, n)``, ``w (N, m)``, ``lo, hi (B, n)``.

    Also ``cost (B, n)`` (default ones) as the fifth array. Bounds and cost of shape ``(n,)``
    are one shared row. Raises ValueError naming the offending input. Every array returned is
    writeable (a read-only input is copied): numba compiles a kernel once per combination of
    read-only flags, so this keeps the LP kernels at the one compiled type ``warm`` covers.
    """
    S = kernel_array(S)
    if S.ndim != 3:
        raise ValueError(f"S must have shape (N, m, n), got {S.shape}")
    N, m, n = S.shape
    if not 1 <= m <= MAX_ROWS:
        raise ValueError(f"S must have 1..{MAX_ROWS} rows (the wrench dimension m), got {m}")
    if not 1 <= n <= MAX_CABLES:
        raise ValueError(f"S must have 1..{MAX_CABLES} columns (cables), got {n}")
    w = kernel_array(w)
    if w.shape != (N, m):
        raise ValueError(f"w must have shape ({N}, {m}), got {w.shape}")
    def rows(v: ArrayLike, name: str) -> np.ndarray:
        a = kernel_array(v)
        if a.ndim == 1:
            a = a.reshape(1, -1)
        if a.ndim != 2 or a.shape[1] != n or a.shape[0] not in (1, N):
            raise ValueError(f"{name} must have shape (1, {n}) or ({N}, {n}), got {a.shape}")
        return a

    lo_a = rows(lo, "t_min")
    hi_a = rows(hi, "t_max")
    if lo_a.shape[0] != hi_a.shape[0]:  # the shared row repeated (a new, writeable array)
        lo_a = lo_a if lo_a.shape[0] == N else np.repeat(lo_a, N, axis=0)
        hi_a = hi_a if hi_a.shape[0] == N else np.repeat(hi_a, N, axis=0)
    c_a = rows(np.ones(n) if cost is None else cost, "cost")
    code = _input_error(S, w, lo_a, hi_a, c_a, finite_hi)
    if code:
        raise ValueError(_INPUT_ERRORS[code - 1])
    return S, w, lo_a, hi_a, c_a
