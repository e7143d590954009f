"""Maximum margin (the ``margin`` method): ``max s, S t = w, t_min + s <= t <= t_max - s``.

The most central tensions in the infinity norm: every cable as far as possible from going
slack or saturating; the optimal ``s*`` is the largest uniform tightening of the bounds the
pose tolerates. Exact, for any wrench dimension ``m = 1..6`` and any rank of ``S``; needs
finite ``t_max``. With ``t = t_min + s + v`` each pose is the LP

    min -s   s.t.   S v + (S 1) s = w - S t_min,   v_i + 2 s + q_i = t_max_i - t_min_i,
    0 <= v_i <= t_max_i - t_min_i,   0 <= s <= min_i (t_max_i - t_min_i) / 2,   q >= 0

(``m + n`` rows, ``2 n + 1`` columns), solved by the bounded simplex of :mod:`.simplex` from the
basis of the slacks ``q_i`` plus one artificial column per wrench row (``m + n`` rows: the
driver the min-max kernel used before it moved to its own ``m``-row method, :mod:`.linf`).
With ``s >= 0`` the LP is feasible exactly
where the pose is, so infeasible poses are reported ``INFEASIBLE`` with a verified Farkas
direction (:mod:`.feasibility`) instead of a negative margin. The answer is certified like the
``lp`` kernel's (:mod:`.linear`); the objective reported is the margin
``min_i min(t_i - t_min_i, t_max_i - t_i)`` of the verified tensions. The margin is unique,
the tensions need not be: the kernel returns a vertex.

Costs: the engine of :mod:`.linear`. This driver compiles on its first call and is cached on
disk; a cold first call (fresh process, empty ``NUMBA_CACHE_DIR``) compiles it with the generic
engine and the feasibility kernel's phase 1 behind the Farkas certificate: about 55 s of CPU
time on the shared 2-core development machine at load average 3.7 (the min-max kernel, which
shared this driver before, now has its own, :mod:`.linf`).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..status import FAILED, OPTIMAL, UNVERIFIED
from .feasibility import _check_tol, certify_infeasible, max_pivots
from .result import KernelResult
from .simplex import (
    DEFAULT_TOL,
    INFEASIBLE_P1,
    OPTIMAL_LP,
    as_batch,
    check_tensions,
    pose_scales,
    run_kernel,
    scratch,
    simplex,
    store,
)

__all__ = ["solve_margin"]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _setup(S, w, lo, hi, p, pb, m, n, inv_s, inv_t, A, b, lb, ub, c, basis, atup):
    """Write pose ``p``'s margin LP at unit scale into scratch.

    Columns: the ``n`` cables ``v = t - t_min - s``, the margin ``s`` and the ``n`` slacks
    ``q``, basic at the start.
    """
    r = m + n
    nc = 2 * n + 1
    for k in range(r):
        for j in range(nc):
            A[k, j] = 0.0
    s_hi = np.inf
    for j in range(n):
        lb[j] = 0.0
        ub[j] = (hi[pb, j] - lo[pb, j]) * inv_t
        s_hi = min(s_hi, 0.5 * ub[j])
        atup[j] = False
        c[j] = 0.0
    for k in range(m):
        row = 0.0
        rhs = w[p, k] * inv_s * inv_t
        for j in range(n):
            a = S[p, k, j] * inv_s
            A[k, j] = a
            row += a
            rhs -= a * (lo[pb, j] * inv_t)
        A[k, n] = row  # S (t_min + s 1 + v) = w
        b[k] = rhs
        basis[k] = -1
    lb[n] = 0.0
    ub[n] = s_hi
    c[n] = -1.0
    atup[n] = False
    for i in range(n):
        A[m + i, i] = 1.0
        A[m + i, n] = 2.0  # v_i + 2 s + q_i = t_max_i - t_min_i
        A[m + i, n + 1 + i] = 1.0
        b[m + i] = ub[i]
        lb[n + 1 + i] = 0.0
        ub[n + 1 + i] = np.inf
        c[n + 1 + i] = 0.0
        atup[n + 1 + i] = False
        basis[m + i] = n + 1 + i


@njit(cache=True, nogil=True, error_model="numpy")
def _margin_range(S, w, lo, hi, tol, max_iter, p0, p1, T_out, status, obj, dual, its, cert,
                  farkas):
    """Poses ``p0 <= p < p1`` of a margin batch on one thread.

    (The per-pose code is written out in the loop rather than called, as in
    :mod:`.linear`: passing the scratch arrays to a call costs a quarter of the solve.)
    """
    m = S.shape[1]
    n = S.shape[2]
    r = m + n
    nc = 2 * n + 1
    A, b, lb, ub, c, basis, atup, T, beta, pos, d, cw, x, y, M, piv, sgn = scratch(r, nc)
    F = scratch(m, n)
    zero = np.zeros((1, n))
    t = np.empty(n)
    lam = np.empty(m)
    z = np.empty(m)
    shared = lo.shape[0] == 1
    for p in range(p0, p1):
        pb = 0 if shared else p
        s_s, s_t = pose_scales(S, w, lo, hi, p, pb, m, n)
        inv_s = 1.0 / s_s
        _setup(S, w, lo, hi, p, pb, m, n, inv_s, 1.0 / s_t, A, b, lb, ub, c, basis, atup)
        out, it, viol, gap, dinf = simplex(A, b, lb, ub, c, basis, atup, r, nc, m, tol, max_iter,
                                           T, beta, pos, d, cw, x, y, M, piv, sgn)
        st = FAILED
        ob = np.nan
        ce = np.nan
        if out == OPTIMAL_LP:
            for j in range(n):
                t[j] = lo[pb, j] + (x[n] + x[j]) * s_t
            ok, _ = check_tensions(S, w, lo, hi, t, p, pb, m, n, s_t, tol)
            st = UNVERIFIED
            if ok and viol <= tol and gap <= tol and dinf <= tol:
                st = OPTIMAL
                ce = gap
                ob = np.inf
                for j in range(n):
                    ob = min(ob, t[j] - lo[pb, j], hi[pb, j] - t[j])
                for k in range(m):
                    lam[k] = -sgn[k] * y[k] * inv_s  # the margin is minus the LP's optimum
        elif out == INFEASIBLE_P1:
            st, ce, it2 = certify_infeasible(S, w, lo, hi, zero, p, pb, m, n, tol, max_iter, F,
                                             t, z)
            it += it2
        store(p, st, ob, ce, it, t, lam, z, m, n, T_out, status, obj, dual, its, cert, farkas)


def solve_margin(S: ArrayLike, w: ArrayLike, lo: ArrayLike, hi: ArrayLike, *,
                 tol: float = DEFAULT_TOL) -> KernelResult:
    """Maximum-margin tensions (``max s`` with ``lo + s <= t <= hi - s``) for a batch, exact.

    Parameters
    ----------
    S : array_like ``(N, m, n)``
        Structure matrices (m = 1..6, any rank) [-, m].
    w : array_like ``(N, m)``
        Required wrenches [N, N m].
    lo, hi : array_like ``(n,)``, ``(1, n)`` or ``(N, n)``
        Tension bounds [N]; ``hi`` must be finite.
    tol : float
        Relative tolerance of the checks (:data:`~.simplex.DEFAULT_TOL`).

    Returns
    -------
    KernelResult
        ``objective`` the margin ``s* = min_i min(t_i - lo_i, hi_i - t_i)`` [N] (``>= 0``);
        ``dual`` the multipliers of ``S t = w`` (the gradient of ``s*`` with respect to
        ``w``); ``certificate`` the relative duality gap (OPTIMAL) or the Farkas margin
        (INFEASIBLE, direction in ``farkas``). Statuses ``OPTIMAL``, ``INFEASIBLE``,
        ``FAILED``, ``UNVERIFIED`` (not expected).

    Raises
    ------
    ValueError
        Bad shapes, non-finite ``S``/``w``/``lo``/``hi``, ``lo > hi``, or ``tol`` outside
        (0, 1e-3].
    """
    tol = _check_tol(tol)
    S_a, w_a, lo_a, hi_a, _ = as_batch(S, w, lo, hi, finite_hi=True)
    N, m, n = S_a.shape
    args = (S_a, w_a, lo_a, hi_a, tol, max_pivots(m + n, 2 * n + 1))
    return run_kernel(_margin_range, args, N, m, n)
