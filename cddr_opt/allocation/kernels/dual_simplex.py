"""A compiled bounded dual simplex for one small LP ``min c^T x, A x = b, lb <= x <= ub`` (m rows).

The engine of the ``lp`` kernel (:mod:`.linear`). The problem has ``m <= 6`` rows and ``n``
structural columns at unit scale (the caller divides ``A`` by ``max |S_ij|``, the values by
the tension scale and the costs by ``max |c|``), ``lb`` finite and ``ub`` possibly infinite.

* Revised form: the ``m x m`` basis inverse ``B^{-1}`` is kept explicitly and updated by one
  rank-one (Gauss-Jordan) step a pivot; the pivot row ``rho^T A`` (``m n`` flops) and column
  ``B^{-1} a_q`` (``m^2``) are formed as needed, so a pivot costs about ``m (n + 2 m)`` flops
  instead of a pass over an ``m x (n + m)`` tableau, and no phase 1 is needed:
* One phase. The start is the basis of one artificial column per row (fixed at zero, so it
  leaves and never re-enters): ``B^{-1}`` the identity, ``y = 0``, reduced costs ``d = c``, and each
  non-basic cable at the bound that matches the sign of its cost (``t_max`` where ``c_j < 0``,
  else ``t_min``). With every variable boxed that basis is *dual feasible*, whatever ``c``; the
  dual simplex then keeps dual feasibility and removes primal infeasibility: the leaving row
  is the basic value farthest outside its box (Dantzig's rule; exact dual steepest edge, the
  infeasibility relative to the norm of the row of ``B^{-1}``, saved 2% of the pivots at
  m = 6 and cost 15% more time), the entering column comes from a two-pass Harris ratio test
  on the reduced costs (largest pivot among the near-ties), without divisions.
* Infeasibility: when the ratio test finds no entering column, row ``r`` of ``B^{-1}`` proves
  that ``A x = b`` has no solution in the box: ``rho = e_r^T B^{-1}`` with the sign of the
  leaving direction is a Farkas vector (``rho^T b > max_box rho^T A x``), returned in ``y``
  and verified by the caller on the original data.
* ``t_max = inf`` with a negative cost breaks dual feasibility of the start: those costs are
  shifted to zero for the dual phase, and the true costs are then restored and optimised by a
  primal simplex from the dual phase's (primal feasible) basis, which also detects an
  unbounded LP exactly (an entering column with no blocking row and no finite range).
* Degeneracy: after ``2 m + 2`` consecutive degenerate pivots a phase switches for good to
  Bland's rule (smallest index among the eligible rows and the tied ratios, exact ratio
  test), which cannot cycle; each phase is capped at ``max_iter`` pivots (``ITER_LIMIT``,
  never reached in the tests).
* The answer is read from the final basis and checked before it is returned: ``x_B`` as
  updated by the pivots, with a step of iterative refinement (``x_B += B^{-1} (b - A x)``)
  when its residual on ``A`` is above rounding level, and a fresh Gauss-Jordan inverse of the
  basis columns (partial pivoting) when that is not enough;
  ``y = B^{-T} c_B``; then the relative duality gap and the dual infeasibility of ``(x, y)``
  on the unshifted costs and bounds (see :func:`.simplex._gap`), for the caller to certify.
  A gap above rounding level (:data:`_GAP_RETRY`: the incrementally updated reduced costs
  drifted, seen with nearly parallel cables) is removed by the primal simplex on fresh duals
  from that basis, which is primal feasible.

The scratch is two flat arrays (floats ``F``, integers ``K``, :func:`scratch_size`) so that a
call passes few arrays (each passed array costs reference counting on every call).

Compilation (cold, self CPU a function, ``benchmarks/profile_compile.py`` on
:func:`.linear._linear_range`, see :mod:`.linear`): :func:`dual_simplex` is inlined into
``_linear_range`` (numba's inliner alone costs about 2.2 s there, as the engine's IR is copied
block by block with its whole variable scope) and compiled with it (8.0-8.6 s together with the
pose loop and its checks); the rare paths are compiled apart, ``_primal`` 0.9-1.0 s,
``_invert`` 0.5-0.6 s, ``_refine`` 0.25 s, ``_duals`` 0.13 s. As a plain call a pose the
engine compiles 2.4 s faster but costs 18% more time a pose at m = 2 (5% at m = 3); the other
splits measured are listed in :mod:`.linear`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .simplex import (
    INFEASIBLE_P1,
    ITER_LIMIT,
    OPTIMAL_LP,
    SINGULAR,
    UNBOUNDED_LP,
)

__all__ = ["dual_simplex", "scratch_size"]

#: Pivot tolerance on ``|alpha|`` (unit scale).
_PIV_TOL = 1e-9
#: Harris relaxation of the dual ratio test and the primal pricing tolerance (unit scale).
_DUAL_TOL = 1e-11
#: A basic value outside its box by more than this is primal infeasible (unit scale).
_PRIMAL_TOL = 1e-12
#: A dual step below this counts as degenerate.
_DEGEN_STEP = 1e-13
#: Relative residual (a backward error) up to which the recomputed basic values are kept.
_FAST_RES = 1e-14
#: Relative duality gap above which the fresh duals of the final basis are polished by the
#: primal simplex (the updated reduced costs drift when nearly parallel cables tie).
_GAP_RETRY = 1e-13


def scratch_size(m: int, n: int) -> tuple[int, int]:
    """Return the lengths of the float and integer scratch of :func:`dual_simplex`."""
    return m * n + m * m + 4 * m + 6 * n, m + 2 * n


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def layout(m, n):
    """Offsets into the float scratch ``F``: ``(b, lb, ub, c, x, y, Binv, xB, d, alpha, col)``.

    ``A`` (row-major, ``m x n``) starts at 0; the caller writes ``A, b, lb, ub, c`` and reads
    the answer ``x`` (``n`` values) and ``y`` (``m`` duals, or the Farkas vector).
    """
    ob = m * n
    olb = ob + m
    oub = olb + n
    oc = oub + n
    ox = oc + n
    oy = ox + n
    oBi = oy + m
    oxB = oBi + m * m
    od = oxB + m
    oal = od + n
    return ob, olb, oub, oc, ox, oy, oBi, oxB, od, oal, oal + n


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _eliminate(F, oBi, ocol, r, m):
    """Update ``B^{-1}`` (at ``F[oBi:]``, row-major) for column ``F[ocol:]`` entering at row r."""
    inv = 1.0 / F[ocol + r]
    rr = oBi + r * m
    for i in range(m):
        F[rr + i] *= inv
    for k in range(m):
        if k == r:
            continue
        f = F[ocol + k]
        if f != 0.0:
            rk = oBi + k * m
            for i in range(m):
                F[rk + i] -= f * F[rr + i]


@njit(cache=True, nogil=True, error_model="numpy")
def _invert(F, K, m, n, oBi, ocol):
    """Recompute ``B^{-1}`` from the basis columns (rare fallback); False if ``B`` is singular.

    Gauss-Jordan from the identity: each basis column in turn is pivoted in at the free row
    with its largest entry (partial pivoting), and the basis is renumbered to match.
    """
    for k in range(m):
        for i in range(m):
            F[oBi + k * m + i] = 1.0 if i == k else 0.0
    done = 0  # bit k set: row k holds a pivoted column
    order = K[:m].copy()
    for c in range(m):
        bk = order[c]
        for k in range(m):
            s = 0.0
            for i in range(m):
                s += F[oBi + k * m + i] * (F[i * n + bk] if bk < n else (1.0 if i == bk - n
                                                                          else 0.0))
            F[ocol + k] = s
        r = -1
        big = 0.0
        for k in range(m):
            if not (done >> k) & 1 and abs(F[ocol + k]) > big:
                big = abs(F[ocol + k])
                r = k
        if r < 0 or not big > _PIV_TOL * 1e-3:
            return False
        done |= 1 << r
        _eliminate(F, oBi, ocol, r, m)
        K[r] = bk
        if bk < n:
            K[m + bk] = r
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _duals(F, K, m, n, oc, oy, oBi):
    """``y = B^{-T} c_B`` into ``F[oy:]`` (artificial columns cost nothing)."""
    for i in range(m):
        s = 0.0
        for k in range(m):
            bk = K[k]
            if bk < n:
                s += F[oc + bk] * F[oBi + k * m + i]
        F[oy + i] = s


@njit(cache=True, nogil=True, error_model="numpy")
def _refine(F, K, m, n, oBi, ox, oy, oal, ocol):
    """One step of iterative refinement of the basic values and the duals.

    ``x_B += B^{-1} r`` with the residual ``r = b - A x`` in ``F[ocol:]``, and ``y += B^{-T}
    d_B`` with the basic columns' reduced costs ``d_B = c_B - B^T y`` (in ``F[oal:]`` for the
    cables; ``-y_k`` for the artificial column of row ``k``).
    """
    for k in range(m):
        bk = K[k]
        if bk < n:
            s = 0.0
            for i in range(m):
                s += F[oBi + k * m + i] * F[ocol + i]
            F[ox + bk] += s
    for i in range(m):
        s = 0.0
        for k in range(m):
            bk = K[k]
            s += F[oBi + k * m + i] * (F[oal + bk] if bk < n else -F[oy + bk - n])
        F[ocol + i] = s
    for i in range(m):
        F[oy + i] += F[ocol + i]


@njit(cache=True, nogil=True, error_model="numpy")
def _primal(F, K, m, n, max_iter):
    """Primal simplex with the true costs from a primal feasible basis (rare path).

    Reduced costs are recomputed from ``y = B^{-T} c_B`` every pivot. Returns ``(outcome,
    pivots)`` with outcome ``OPTIMAL_LP``, ``UNBOUNDED_LP`` or ``ITER_LIMIT``.
    """
    _, olb, oub, oc, _, oy, oBi, oxB, _, _, ocol = layout(m, n)
    bland = False
    degenerate = 0
    for it in range(max_iter):
        _duals(F, K, m, n, oc, oy, oBi)
        q = -1
        best = 0.0
        for j in range(n):
            if K[m + j] >= 0 or not F[oub + j] > F[olb + j]:
                continue
            dj = F[oc + j]
            for k in range(m):
                dj -= F[k * n + j] * F[oy + k]
            v = dj if K[m + n + j] else -dj
            if v > _DUAL_TOL and (v > best or q < 0):
                best = v
                q = j
                if bland:
                    break
        if q < 0:
            return OPTIMAL_LP, it
        dirn = -1.0 if K[m + n + q] else 1.0
        for k in range(m):
            s = 0.0
            for i in range(m):
                s += F[oBi + k * m + i] * F[i * n + q]
            F[ocol + k] = s
        theta = F[oub + q] - F[olb + q]
        rr = -1
        for k in range(m):
            a = dirn * F[ocol + k]
            bk = K[k]
            lo = F[olb + bk] if bk < n else 0.0
            hi = F[oub + bk] if bk < n else 0.0
            lim = np.inf
            if a > _PIV_TOL:
                lim = max((F[oxB + k] - lo) / a, 0.0)
            elif a < -_PIV_TOL and hi < np.inf:
                lim = max((hi - F[oxB + k]) / (-a), 0.0)
            if lim < theta or (lim == theta and rr >= 0 and bk < K[rr]):
                theta = lim
                rr = k
        if theta == np.inf:
            return UNBOUNDED_LP, it
        for k in range(m):
            F[oxB + k] -= dirn * theta * F[ocol + k]
        if rr < 0:
            K[m + n + q] = 1 - K[m + n + q]
        else:
            bk = K[rr]
            xq = (F[oub + q] if K[m + n + q] else F[olb + q]) + dirn * theta
            if bk < n:
                K[m + bk] = -1
                K[m + n + bk] = 1 if dirn * F[ocol + rr] < 0.0 else 0
            K[m + n + q] = 0
            _eliminate(F, oBi, ocol, rr, m)
            F[oxB + rr] = xq
            K[m + q] = rr
            K[rr] = q
        if theta <= _DEGEN_STEP:
            degenerate += 1
            if degenerate > 2 * m + 2:
                bland = True
        else:
            degenerate = 0
    return ITER_LIMIT, max_iter


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def dual_simplex(F, K, m, n, max_iter):
    """Solve the LP written into ``F`` (see :func:`layout`); ``K`` is integer scratch.

    Returns ``(outcome, pivots, bound_violation, gap, dual_infeasibility)``: outcome
    ``OPTIMAL_LP`` (``x`` and ``y`` in ``F`` from the final basis, ``x`` refined until its
    residual is at rounding level; the largest bound violation of the basic values (not
    clipped), the relative duality gap and the dual infeasibility are at unit scale),
    ``INFEASIBLE_P1`` (``y`` holds a Farkas vector ``z`` with ``z . b > max_box z . A x``),
    ``UNBOUNDED_LP``, ``ITER_LIMIT`` or ``SINGULAR``.
    """
    ob, olb, oub, oc, ox, oy, oBi, oxB, od, oal, ocol = layout(m, n)
    # start: every row on its artificial column; cables at the bound their cost points to
    shifted = False
    for j in range(n):
        K[m + j] = -1
        cj = F[oc + j]
        if cj < 0.0 and F[oub + j] == np.inf:
            cj = 0.0
            shifted = True
        F[od + j] = cj
        K[m + n + j] = 1 if cj < 0.0 else 0
        F[ox + j] = F[oub + j] if cj < 0.0 else F[olb + j]
    for k in range(m):
        K[k] = n + k
        s = F[ob + k]
        for j in range(n):
            s -= F[k * n + j] * F[ox + j]
        F[oxB + k] = s
        for i in range(m):
            F[oBi + k * m + i] = 1.0 if i == k else 0.0
    bland = False
    degenerate = 0
    its = max_iter
    out = ITER_LIMIT
    for it in range(max_iter):
        # leaving row: the basic value farthest outside its box (Bland: smallest index)
        r = -1
        best = 0.0
        to_up = False
        for k in range(m):
            bk = K[k]
            v = F[oxB + k]
            lo = F[olb + bk] if bk < n else 0.0
            hi = F[oub + bk] if bk < n else 0.0
            if v < lo - _PRIMAL_TOL:
                e = lo - v
                up = False
            elif v > hi + _PRIMAL_TOL:
                e = v - hi
                up = True
            else:
                continue
            if bland:
                if r < 0 or bk < K[r]:
                    r = k
                    to_up = up
            elif e > best:
                best = e
                r = k
                to_up = up
        if r < 0:
            out = OPTIMAL_LP
            its = it
            break
        sg = 1.0 if to_up else -1.0
        # pivot row alpha_j = rho . A_j of the non-basic cables, signed by the leaving side
        # (stored with the sign of the cable's bound: eligible when > 0), and the ratio test
        # on the reduced costs (d_j - t alpha_j keeps its sign): Harris's bound in the same
        # pass, then the largest pivot among the ratios within it (Bland: exact ratios, ties
        # to the smallest index)
        rho = oBi + r * m
        tnum = np.inf  # Harris's bound tnum / tden (no division in the loops)
        tden = 1.0
        for j in range(n):
            if K[m + j] >= 0:
                continue
            a = 0.0
            for k in range(m):
                a += F[rho + k] * F[k * n + j]
            a *= sg
            F[oal + j] = a
            if K[m + n + j]:
                a = -a
            if a > _PIV_TOL and F[oub + j] > F[olb + j]:
                dj = -F[od + j] if K[m + n + j] else F[od + j]
                num = max(dj, 0.0) if bland else dj + _DUAL_TOL
                if num * tden < tnum * a:
                    tnum = num
                    tden = a
        q = -1
        if tnum < np.inf:
            amax = 0.0
            for j in range(n):
                if K[m + j] >= 0:
                    continue
                a = -F[oal + j] if K[m + n + j] else F[oal + j]
                if a > _PIV_TOL and F[oub + j] > F[olb + j]:
                    dj = -F[od + j] if K[m + n + j] else F[od + j]
                    if bland:
                        if max(dj, 0.0) * tden <= tnum * a:
                            q = j
                            break
                    elif dj * tden <= tnum * a and a > amax:
                        amax = a
                        q = j
        if q < 0:  # dual unbounded: row r is a Farkas certificate
            for k in range(m):
                F[oy + k] = sg * F[rho + k]
            return INFEASIBLE_P1, it, 0.0, np.nan, np.nan
        # entering column, primal and dual steps
        for k in range(m):
            s = 0.0
            for i in range(m):
                s += F[oBi + k * m + i] * F[i * n + q]
            F[ocol + k] = s
        arq = F[ocol + r]
        bk = K[r]
        lo = F[olb + bk] if bk < n else 0.0
        hi = F[oub + bk] if bk < n else 0.0
        thp = (F[oxB + r] - (hi if to_up else lo)) / arq
        xq = (F[oub + q] if K[m + n + q] else F[olb + q]) + thp
        for k in range(m):
            F[oxB + k] -= thp * F[ocol + k]
        F[oxB + r] = xq
        thd = F[od + q] / arq
        for j in range(n):
            if K[m + j] < 0:
                F[od + j] -= thd * sg * F[oal + j]
        F[od + q] = 0.0
        if bk < n:
            F[od + bk] = -thd
            K[m + bk] = -1
            K[m + n + bk] = 1 if to_up else 0
        K[m + n + q] = 0
        K[m + q] = r
        K[r] = q
        _eliminate(F, oBi, ocol, r, m)
        if abs(thd) <= _DEGEN_STEP:
            degenerate += 1
            if degenerate > 2 * m + 2:
                bland = True
        else:
            degenerate = 0
    if out != OPTIMAL_LP:
        return out, its, 0.0, np.nan, np.nan
    if shifted:
        out, it2 = _primal(F, K, m, n, max_iter)
        its += it2
        if out != OPTIMAL_LP:
            return out, its, 0.0, np.nan, np.nan
    viol = 0.0
    gap = 0.0
    dinf = 0.0
    for _round in range(2):
        # the answer from the final basis: x (non-basic cables at their bounds), y = B^{-T} c_B
        for j in range(n):
            k = K[m + j]
            if k >= 0:
                F[ox + j] = F[oxB + k]
            else:
                F[ox + j] = F[oub + j] if K[m + n + j] else F[olb + j]
        _duals(F, K, m, n, oc, oy, oBi)
        for attempt in range(5):
            # residual b - A x (in the column scratch) and its scale, then one pass over the
            # columns: bound violation of the basic values, reduced costs and the duality gap (as
            # simplex._gap: q(y) = b^T y + sum_j min(d_j lb_j, d_j ub_j))
            gap = 0.0
            scale = 0.0
            rscale = 0.0
            dinf = 0.0
            viol = 0.0
            dbad = False  # a basic cable's reduced cost above rounding: y is not B^-T c_B
            res = 0.0
            for k in range(m):  # row by row (sums in registers)
                v = F[ob + k]
                rscale += abs(v)
                v2 = v * F[oy + k]
                gap -= v2
                scale += abs(v2)
                for j in range(n):
                    v2 = F[k * n + j] * F[ox + j]
                    v -= v2
                    rscale += abs(v2)
                F[ocol + k] = v
                res += abs(v)
            for j in range(n):
                cj = F[oc + j]
                xj = F[ox + j]
                lj = F[olb + j]
                uj = F[oub + j]
                dj = cj
                dscale = abs(cj)
                for k in range(m):
                    v = F[k * n + j] * F[oy + k]
                    dj -= v
                    dscale += abs(v)
                if K[m + j] >= 0:
                    viol = max(viol, lj - xj, xj - uj)
                    F[oal + j] = dj
                    if abs(dj) > _FAST_RES * dscale:
                        dbad = True
                gap += cj * xj
                box = max(abs(lj), abs(uj) if uj < np.inf else abs(xj))
                scale += abs(cj * xj) + abs(cj) * box
                if dj >= 0.0 or uj == np.inf:
                    if dj < 0.0 and -dj > dinf:
                        dinf = -dj
                    bound = lj
                else:
                    bound = uj
                gap -= dj * bound
                scale += abs(dj * bound)
            if (res <= _FAST_RES * rscale and not dbad) or attempt == 4:
                break
            if attempt == 1:  # the updated inverse is not accurate enough: a fresh one
                if not _invert(F, K, m, n, oBi, ocol):
                    return SINGULAR, its, 0.0, np.nan, np.nan
                for k in range(m):
                    if K[k] < n:
                        F[ox + K[k]] = 0.0
                _duals(F, K, m, n, oc, oy, oBi)
            else:  # a step of iterative refinement of x and y
                _refine(F, K, m, n, oBi, ox, oy, oal, ocol)
        gap = abs(gap) / scale if scale > 0.0 else abs(gap)
        if gap <= _GAP_RETRY or shifted:
            break
        # the updated reduced costs drifted (a near-tie of nearly parallel cables): finish
        # with the primal simplex on fresh duals from this (primal feasible) basis
        out, it2 = _primal(F, K, m, n, max_iter)
        its += it2
        shifted = True
        if out != OPTIMAL_LP:
            return out, its, 0.0, np.nan, np.nan
    return OPTIMAL_LP, its, viol, gap, dinf
