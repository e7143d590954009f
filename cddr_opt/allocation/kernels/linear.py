"""Linear-cost tensions (the ``lp`` method): ``min c^T t, S t = w, t_min <= t <= t_max``, exact.

With the default cost ``c = 1`` and ``t_min >= 0`` this is the minimum 1-norm allocation (the
paper's energy proxy, section 5; for ``t_max = inf`` it equals the cable-pair method 4.2.2 on
the planar robots). Any wrench dimension ``m = 1..6`` and up to
:data:`~.simplex.MAX_CABLES` cables, any rank of ``S``.

Each pose is solved by the one-phase bounded dual simplex of :mod:`.dual_simplex` on ``m``
rows and ``n`` columns (explicit ``m x m`` basis inverse; no phase 1: with every cable boxed
the artificial start is dual feasible), at unit scale, and its answer is *certified* before it
is called ``OPTIMAL``: the tensions are read from the final basis (refined until their residual
is at rounding level), checked on the original data (bounds; ``|S t - w|_1 <= tol (|w|_1 +
sum_i |s_i|_1 |t_i|)``), and the relative duality gap of ``(t, lambda)`` with ``lambda =
B^{-T} c_B`` must be at most ``tol`` with ``lambda`` dual feasible (reduced costs ``c_i - s_i
. lambda`` ``>= 0`` at ``t_min``, ``<= 0`` at ``t_max``, ``0`` between, none negative on a
cable with ``t_max = inf``). Infeasible poses carry a Farkas direction (the row of ``B^{-1}``
at which the dual ratio test finds no entering cable), verified on the original data by
:func:`~.simplex.farkas_margin`. With ``t_max = inf`` and negative costs the dual phase runs
on costs shifted to zero and a primal simplex with the true costs finishes from its basis,
detecting unbounded LPs (a negative cost on a cable with ``t_max = inf`` and a direction of
the null space of ``S`` to exploit it: ``UNBOUNDED``) exactly. LP optima need not be unique:
the kernel returns a vertex (a basic solution: at most ``m`` cables strictly between their
bounds).

Costs, measured on the shared 2-core development machine (numba 0.68, load average 2-3 from
the other engineers; CPU time of one thread, best of 5, ``time.process_time``):

* per pose, on the workloads of ``benchmarks/bench_kernels_lp.py`` (2e5 poses each, every
  kernel cache cleared before the run): m = 2, n = 4 (square, bounds 0.1..10 N) 0.34 us;
  m = 3, n = 8 (spidar, 1..10 N) 0.98 us; m = 6, n = 8 (cogiro, 100..5000 N) 1.85 us (0.69 /
  1.32 / 2.50 us with the previous two-phase tableau engine). Pivots a pose 2.02 / 3.75 /
  6.16, all of them in the dual phase. The rate on ``k`` threads is about ``k`` over these.
* compilation: one compilation serves every ``m`` and ``n`` (run-time sizes). Cold, self CPU
  a compiled function (``NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/profile_compile.py
  "_linear_range(*args, 0, N, *outs)" "<imports; m = 3, n = 8 arrays; run-time ints>"``, the
  entry the drivers of :mod:`.pose` use): :func:`_linear_range` 8.0-8.6 s, ``_primal``
  0.9-1.0 s, ``_invert`` 0.5-0.6 s, ``_refine`` 0.25 s, ``_duals`` 0.13 s, NumPy's allocation
  implementations 0.5 s: 10.3-11.1 s in all (the rest of the LP kernels, :mod:`.linf` and
  :mod:`.feasibility`, compile separately). Of ``_linear_range``'s share (numba's
  ``numba:run_pass`` events): native lowering 3.4 s (LLVM about 2.1 s of it), numba's inliner
  2.2 s, typing 0.8 s, SSA 0.8 s. The inliner copies the inlined engine's IR block by block,
  each copy with the engine's whole variable scope (``copy_ir`` in
  ``numba/core/inline_closurecall.py``), so its cost grows as the engine's blocks times its
  variables; LLVM's optimisation level matters little (``NUMBA_OPT=1``, tried only to locate
  the cost, saved 0.4 s of 8.8). Everything is cached on disk (``cache=True``) and ``python
  -m cddr_opt.allocation.kernels`` (:func:`cddr_opt.allocation.kernels.warm`) warms it.
* measured and rejected (same runs, caches cleared; CPU a pose at m = 2 / 3 / 6 relative to
  this version): the engine as a plain compiled call a pose (compile 8.4 s in all instead of
  10.8, but +18% / +5% / 0%: each call passes the two scratch arrays through numba's calling
  convention); the engine's body written into ``_linear_range`` (no inliner: 8.9 s, +8% /
  +8% / +4%); the engine as two separately inlined halves (start and pivots, answer: 1.0 s
  less, +6% / +1% / -1%; with ``_duals`` inlined too +3% / +2% / -1%); ``_duals`` inlined
  (+4% / +2% / 0%); ``layout`` and ``_eliminate`` left to LLVM to inline (0.9 s less, +6% /
  +2% / -3%); a branch-free leaving row and ratio test (conditions joined with ``&``,
  artificial bounds stored: +22% / +2% / +1%; the pivot row of basic columns too: +25% / +9%
  / +12%); the tensions, multipliers and Farkas vector in the float scratch (one allocation:
  0.3 s less, +15% / +10% / +5%); a crash basis (the ``m`` cables most aligned with the
  start's residual pivoted in, a dual feasible start as every cable is boxed: pivots 0.25 /
  1.11 / 1.50, statuses equal, tensions within 4e-13 relative, but the crash costs as much
  as the pivots it saves: +18% / +1% / 0%); earlier, exact dual steepest edge (2% fewer
  pivots at m = 6, 15% more time) and bound flipping in the ratio test (pivots 3.75 -> 2.87
  at m = 3, 20% more time). The time a pose follows LLVM's code generation for the whole
  inlined function (one function of several thousand LLVM instructions): changes that remove
  work moved it by up to +15%, so any change here must be timed with every kernel cache
  cleared, next to this version in the same run (a pivot costs about 0.15 us at m = 3, the
  answer and its checks about 0.3 us).
* a later process's first call (cache load, numba's start-up, the input check): about 0.24 s
  CPU, as before.
* one call for one pose: ~26 us (best of repeats, load ~4), almost all of it Python-side
  shape handling, the compiled input check and numba's dispatch of 16 arguments (the solve
  itself is under 2 us).
* throughput on every core: ``benchmarks/bench_kernels_lp.py`` (results in
  ``benchmarks/results/kernels_lp.json``, with the load average of the run, and the CPU time
  a pose on one thread).

Caveat for maintainers: numba's cache does not track calls across modules, so after editing
:mod:`.dual_simplex` or :mod:`.simplex` delete the cached LP kernels (the ``dual_simplex``,
``simplex``, ``linear``, ``linf``, ``margin``, ``feasibility`` and ``pose`` entries of numba's
cache directory, ``NUMBA_CACHE_DIR``, in its ``kernels_<hash>`` folder) before testing or
timing, or the callers keep running the old engine (a timing of an edited
:mod:`.dual_simplex` against a stale ``_linear_range`` measures the old code).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..status import FAILED, INFEASIBLE, OPTIMAL, UNBOUNDED, UNVERIFIED
from .dual_simplex import dual_simplex, layout
from .feasibility import FARKAS_EPS, _check_tol, max_pivots
from .result import KernelResult
from .simplex import (
    DEFAULT_TOL,
    INFEASIBLE_P1,
    OPTIMAL_LP,
    UNBOUNDED_LP,
    as_batch,
    bounds_scale,
    check_tensions,
    farkas_margin,
    run_kernel,
    store,
    unit_scale,
    wrench_scales,
)

__all__ = ["solve_linear", "warm"]



@njit(cache=True, nogil=True, error_model="numpy")
def _linear_range(S, w, lo, hi, cost, tol, max_iter, p0, p1, T_out, status, obj, dual, its,
                  cert, farkas):
    """Poses ``p0 <= p < p1`` on one thread, with one set of scratch (two flat arrays).

    Each pose is written at unit scale into the scratch and solved by
    :func:`~.dual_simplex.dual_simplex`; its answer is then verified on the original data.
    """
    m = S.shape[1]
    n = S.shape[2]
    nf = m * n + m * m + 4 * m + 6 * n
    F = np.zeros(nf)
    K = np.zeros(m + 2 * n, dtype=np.int64)
    ob, olb, oub, oc, ox, oy, _, _, _, _, _ = layout(m, n)
    t = np.empty(n)
    lam = np.empty(m)
    z = np.empty(m)
    lo_shared = lo.shape[0] == 1
    c_shared = cost.shape[0] == 1
    s_c = 1.0
    bmax = bounds_scale(lo, hi, 0, n)  # shared bounds: their scale once
    for p in range(p0, p1):
        pb = 0 if lo_shared else p
        pc = 0 if c_shared else p
        if not lo_shared:
            bmax = bounds_scale(lo, hi, pb, n)
        s_s, s_t = wrench_scales(S, w, p, m, n, bmax)
        if p == p0 or not c_shared:  # a shared cost row is scaled once
            cmax = 0.0
            for j in range(n):
                v = abs(cost[pc, j])
                if v > cmax:
                    cmax = v
            s_c = unit_scale(cmax)
            inv_c = 1.0 / s_c
            for j in range(n):
                F[oc + j] = cost[pc, j] * inv_c
        inv_s = 1.0 / s_s
        inv_t = 1.0 / s_t
        for k in range(m):
            for j in range(n):
                F[k * n + j] = S[p, k, j] * inv_s
            F[ob + k] = (w[p, k] * inv_s) * inv_t
        for j in range(n):
            F[olb + j] = lo[pb, j] * inv_t
            F[oub + j] = hi[pb, j] * inv_t
        out, it, viol, gap, dinf = dual_simplex(F, K, m, n, max_iter)
        st = FAILED
        ob_ = np.nan
        ce = np.nan
        if out == OPTIMAL_LP:
            for j in range(n):
                t[j] = F[ox + j] * s_t
            ok, _ = check_tensions(S, w, lo, hi, t, p, pb, m, n, s_t, tol)
            st = UNVERIFIED
            if ok and viol <= tol and gap <= tol and dinf <= tol:
                st = OPTIMAL
                ce = gap
                ob_ = 0.0
                for j in range(n):
                    ob_ += cost[pc, j] * t[j]
                f = s_c / s_s
                for k in range(m):
                    lam[k] = F[oy + k] * f
        elif out == INFEASIBLE_P1:
            for k in range(m):
                z[k] = F[oy + k]
            rel = farkas_margin(S, w, lo, hi, z, p, pb, m, n, tol)
            if rel > FARKAS_EPS:
                st = INFEASIBLE
                ce = rel
        elif out == UNBOUNDED_LP:
            st = UNBOUNDED
            ob_ = -np.inf
        store(p, st, ob_, ce, it, t, lam, z, m, n, T_out, status, obj, dual, its, cert, farkas)


def solve_linear(S: ArrayLike, w: ArrayLike, lo: ArrayLike, hi: ArrayLike,
                 cost: ArrayLike | None = None, *, tol: float = DEFAULT_TOL) -> KernelResult:
    """Minimum linear-cost tensions for a batch of poses (default: minimum 1-norm), exact.

    Solves ``min c^T t`` s.t. ``S t = w``, ``lo <= t <= hi`` for every pose.

    Parameters
    ----------
    S : array_like ``(N, m, n)``
        Structure matrices (m = 1..6, any rank) [-, m].
    w : array_like ``(N, m)``
        Required wrenches [N, N m].
    lo, hi : array_like ``(n,)``, ``(1, n)`` or ``(N, n)``
        Tension bounds [N]; ``hi`` may be ``inf``.
    cost : array_like ``(n,)``, ``(1, n)`` or ``(N, n)``, optional
        Linear cost ``c`` (default 1: the minimum 1-norm) [1/N].
    tol : float
        Relative tolerance of the checks (:data:`~.simplex.DEFAULT_TOL`).

    Returns
    -------
    KernelResult
        ``objective = c^T t``; ``dual`` the multipliers ``lambda`` of ``S t = w`` (the
        gradient of the optimal cost with respect to ``w``); ``certificate`` the relative
        duality gap (OPTIMAL) or the Farkas margin (INFEASIBLE, direction in ``farkas``);
        ``iterations`` the simplex pivots. Statuses ``OPTIMAL``, ``INFEASIBLE``,
        ``UNBOUNDED`` (objective ``-inf``), ``FAILED`` or ``UNVERIFIED`` (an answer that
        failed its check; not expected).

    Raises
    ------
    ValueError
        Bad shapes, non-finite ``S``/``w``/``lo``/``cost``, NaN or ``-inf`` in ``hi``,
        ``lo > hi``, or ``tol`` outside (0, 1e-3].
    """
    tol = _check_tol(tol)
    S_a, w_a, lo_a, hi_a, c_a = as_batch(S, w, lo, hi, cost)
    N, m, n = S_a.shape
    args = (S_a, w_a, lo_a, hi_a, c_a, tol, max_pivots(m, n))
    return run_kernel(_linear_range, args, N, m, n)


def warm() -> None:
    """Compile (or load from numba's on-disk cache) every LP kernel: lp, linf, margin, feasibility.

    The LP kernels take ``m`` and ``n`` as run-time sizes, so one compilation serves every
    wrench dimension and every batch size (large batches run the same compiled driver on
    several threads, :func:`~.simplex.run_blocks`).
    """
    from .feasibility import feasible
    from .linf import solve_linf
    from .margin import solve_margin

    S = np.array([[[1.0, -1.0, 0.5], [0.2, 0.3, -1.0]]])
    w = np.array([[0.1, -0.2]])
    lo, hi = np.zeros(3), np.ones(3)
    for solve in (solve_linear, solve_linf, solve_margin, feasible):
        solve(S, w, lo, hi)
