"""Compiled exact bounded weighted minimum 2-norm kernel for any wrench dimension m = 1..6.

Every pose ``p`` of a batch is the strictly convex QP

    min  sum_i w_i^2 (t_i - r_i)^2   s.t.   S_p t = f_p,   t_min_i <= t_i <= t_max_i

with ``S_p`` the ``m x n`` structure matrix, ``w`` positive weights, ``r`` the reference
tensions (``t_ref``) and ``t_max`` possibly infinite. :func:`solve_norm2` solves it pose by
pose in compiled code (numba, ``nogil``, blocks of poses on every core) and returns a
:class:`~cddr_opt.allocation.kernels.result.KernelResult`.

The method (one implementation for a single pose and a batch alike)
-------------------------------------------------------------------
* **Dual semismooth Newton.** For a multiplier ``lambda`` (m,) of ``S t = f`` the Lagrangian's
  minimiser over the box is ``t(lambda) = clip(r + S^T lambda / w^2, t_min, t_max)``; the dual
  function ``q(lambda)`` is concave, piecewise quadratic, with gradient ``f - S t(lambda)``.
  Any ``lambda`` with ``S t(lambda) = f`` is optimal and ``t(lambda)`` is the unique optimum:
  the bounds and the sign conditions of the KKT system hold by construction, so the residual
  ``|S t(lambda) - f|`` is the whole certificate (:data:`DEFAULT_TOL`). Each Newton step solves
  the ``m x m`` system of the current free set ``H_F d = f - S t`` exactly (an ``L D L^T``
  factorisation, :mod:`._linalg`), so it stops at rounding level as soon as the free set is
  right; where ``H_F`` is singular only its null direction is regularised. An exact line
  search on the piecewise-quadratic ``q`` (Armijo test, then the root of the piecewise-linear
  ``phi'``) keeps the method globally convergent. The start is the free set guessed from the
  unbounded solution (the cables it leaves within their bounds plus the ``m`` largest), solved
  exactly, or, with ``dual0`` (a control loop's previous multipliers), the free set those
  induce. Every iterate that is not certified, the start included, is tested as a Farkas
  direction (below): on an infeasible pose the multipliers run off along a separating
  direction, and the test reuses the projections ``s_i . lambda`` of the evaluation (one pass
  over the cables, no products), so most infeasible poses are decided at the start.
* **Exact finite fallback: the dual active-set method of Goldfarb and Idnani** (Math.
  Programming 27, 1983). A pose that Newton has not certified after ``max_iter`` steps, or
  whose ``S`` is rank deficient, is solved by it in the variables ``y = w (t - r)`` (identity
  Hessian): starting from the unconstrained minimum it adds the equations one by one, then the
  most violated bound, dropping bounds whose multiplier would turn negative. Each full step
  raises the dual objective, so it finishes after finitely many steps (capped at
  ``10 (n + m) + 20``) with the optimum or with a proof of infeasibility: a violated
  constraint that lies in the span of the active ones with no bound left to drop. Dependent
  rows of ``S`` (rank deficiency) are such constraints too: consistent ones (within the
  tolerance) are skipped, inconsistent ones prove the wrench outside the range of ``S``. Its
  multipliers are then polished by up to three Newton steps.
* **Certificates.** ``OPTIMAL`` means ``|S t - f|_1 <= tol * scale`` with
  ``scale = 1 N + |f|_1 + sum_i |s_i|_1 |t_i|`` [N] (a backward error: the exact optimum for a
  wrench within ``tol * scale`` of ``f``, bounds met exactly) and the KKT sign conditions:
  for a Newton answer ``t = t(lambda)``, so they hold by construction; for an answer of the
  active-set method (whose ``t(lambda)`` may cancel digits where ``lambda`` is large against
  ``t``: nearly antiparallel free cables, issue 12's weighted case) the bound multipliers
  ``mu = w^2 (t - r) - S^T lambda`` are checked to vanish on free cables and to have the
  right signs at the bounds, within ``tol`` of the size of their terms. The relative residual
  is written to ``certificate``. ``INFEASIBLE`` means a Farkas direction ``d`` (in
  ``farkas``) was found and checked: ``d . f > h(d) = sum_i max(d . s_i t_min_i, d . s_i
  t_max_i)``, i.e. ``f`` lies outside the zonotope ``S [t_min, t_max]``; ``certificate`` is
  then the margin relative to ``|d|_inf scale``. Infeasibility is never inferred from running
  out of iterations: a pose neither certified nor proved infeasible is ``FAILED`` (not
  observed in the tests or the benchmark).

For two rows this reproduces the NumPy kernel ``min_norm2`` (now the test oracle
``tests/oracles/batch2.py``; same statuses,
tensions within ~1e-12 relative), except that rank-deficient poses (all cables parallel),
which that kernel leaves ``FAILED``, are decided here.

Compilation. The hot part (start, Newton with its evaluation and line search, the ``L D L^T``
solves) has one specialisation per ``m`` (the number of dimensions of a tag array fixes ``m``
at compile time, so the short loops over wrench components are unrolled); the rarely run part
(:func:`_fallback`: the active-set method, its primal answer and Farkas test, and the
projections) takes ``m`` as a run-time integer and is compiled once for every ``m``
(:func:`._linalg.dim`): its loops of fixed length would not pay for their compile time. Newton
and the start are inlined at their one call site each (a call with two dozen array arguments
cost 30-100 ns per pose). What the compile time grows with is numba's work per basic block
and statement (each loop is several blocks) and LLVM's per library (a callee's code is
optimised again in every caller it is linked into); inlining a large callee costs more than
it saves, so only Newton and the start are inlined. So the scratch vectors are rows of five
arrays (one view per line, the fallback takes the arrays and makes the views of its own rows
only when it runs) and loops are fused where the arithmetic stays the same. Everything is
compiled on the first call at that ``m`` and cached on disk (``cache=True``) for later
processes. Parallel batches run blocks of poses on a thread pool (the compiled code releases
the GIL) rather than a ``prange`` driver, which would add a second compilation.

Cold compile cost (self CPU time per compiled function, fresh cache, 2-core machine shared
with other jobs, load average about 2; ``NUMBA_CACHE_DIR=$(mktemp -d) python
benchmarks/profile_compile.py "solve_norm2(S, w, 0.1, 10.0)" "import numpy as np; from
cddr_opt.allocation.kernels import solve_norm2; S=np.random.default_rng(0).normal(size=(5, 2,
4)); w=np.ones(2)"``, the team's tool on numba's compile events): m = 2 in all 10.3-10.5 s,
of which :func:`_solve_range` (with the inlined start and Newton) 4.2 s, :func:`_fallback`
3.3 s, ``ldl_factor`` 0.74 s (two signatures: the tag for the hot part, an integer for the
fallback), ``_line_search`` 0.44 s, ``ldl_solve`` 0.38 s (two), ``_evaluate`` 0.37 s,
``_farkas_margin`` 0.22 s, ``_project`` 0.11 s; m = 6 11.2 s. The code before these changes,
in the same run: 12.0 s at m = 2 (``_solve_range`` 5.5, ``_dual_active_set`` 2.5,
``_primal_answer`` 1.1, the rest as above) and 12.5 s at m = 6. A later process loads one
``m`` from the cache in about 0.25 s of CPU time, most of it numba's one-time start-up.
``python -m cddr_opt.allocation.kernels`` warms every ``m`` (``.ci/run`` does).

Speed: ``benchmarks/bench_kernels.py`` (results in ``benchmarks/results/kernels_qp.json``).
CPU time per pose on one thread (its ``kernel_cpu_us_per_pose_one_thread``, 200,000 poses of
each workload, best of 5, load average about 4): m = 2 (square, n = 4) 0.34 us, m = 3 (spidar,
n = 8, binding bounds) 0.82 us, m = 6 (CoGiRo, n = 8) 1.14 us; the code before the changes
above, in the same run: 0.41, 1.26 and 1.74 us (identical statuses and tensions). The
compile-time changes above left the speed as it was (``_solve_range`` on one thread, 200,000
poses, best of 5, load average about 2): 0.332, 0.773 and 1.106 us against 0.335, 0.779 and
1.128 us before them in the same run, with bit-identical statuses, tensions and iteration
counts; one pose in a ``_solve_range`` call 2.05 us (m = 2) and 2.93 us (m = 6) against 2.07
and 3.03 us (five scratch arrays instead of nine).

Units: tensions and wrenches in newtons [N] (torque rows [N m]); ``S`` has unit force columns
and moment rows [m]; ``lambda`` in [N/N] (the objective's gradient with respect to ``f`` is
``2 lambda``).
"""

from __future__ import annotations

import functools
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..._validation import kernel_array
from ..status import FAILED, INFEASIBLE, OPTIMAL
from ._linalg import ldl_factor, ldl_solve
from ._threads import n_threads as _n_threads
from .result import KernelResult

__all__ = ["DEFAULT_MAX_ITER", "DEFAULT_TOL", "MAX_M", "solve_norm2", "warm"]

#: Relative tolerance of the certificate (see the module docstring).
DEFAULT_TOL = 1e-10
#: Newton steps before the exact active-set method decides a pose.
DEFAULT_MAX_ITER = 8
#: Largest wrench dimension served.
MAX_M = 6
#: Floor of the certificate's force scale [N] (as in :mod:`cddr_opt.allocation.batch`).
_FORCE_FLOOR = 1.0
#: A free-set pivot below this times trace(A) (A the all-free matrix) is singular (rounding
#: level: a larger threshold regularises genuine, nearly antiparallel free cables and stalls).
_PIV_TOL = 1e-13
#: An all-free pivot below this times trace(A): S is treated as rank deficient (active-set method).
_RANK_TOL = 1e-10
#: Curvature added along a singular direction, relative to the all-free curvature there.
_REG = 1e-4
#: Newton steps that polish the active-set method's multipliers.
_POLISH_STEPS = 3
#: Two constraint normals are dependent in the active-set method when the projection of one
#: off the span of the others is below this times its norm.
_DEP_TOL = 1e-12
#: Poses per task of the thread pool (a few tasks per thread balance the load).
_BLOCK = 4096
#: Batches up to this size run in the calling thread (no thread hand-off).
_SERIAL_MAX = 1024
#: A Farkas margin above this (relative) is beyond rounding: infeasibility proved.
_FARKAS_ROUND = 1e-13
#: Relative size of ``d . s_i`` treated as zero in a Farkas certificate (see _farkas_margin).
_FARKAS_ZERO = 1e-12


# ============================================================================ per-pose parts
@njit(cache=True, nogil=True, error_model="numpy")
def _evaluate(lam, sp, fv, lo, hi, r, w2i, sn, z, t, g, H, sg, mt):  # pragma: no cover
    """Evaluate the dual at ``lambda`` and return ``(|g|_1, scale, q(lambda))``.

    Fills ``z = r + S^T lambda / w^2``, ``t = clip(z)``, ``g = f - S t``, the free-set matrix
    ``H`` (lower triangle) and ``sg = S^T lambda`` (for the Farkas test of ``lambda``).
    """
    m = mt.ndim
    n = sp.shape[1]
    q = 0.0
    scale = _FORCE_FLOOR
    for a in range(m):
        g[a] = fv[a]
        q += lam[a] * fv[a]
        scale += abs(fv[a])
        for b in range(a + 1):
            H[a, b] = 0.0
    for i in range(n):
        s = 0.0
        for a in range(m):
            s += sp[a, i] * lam[a]
        sg[i] = s
        zi = r[i] + s * w2i[i]
        free = False
        if zi <= lo[i]:
            ti = lo[i]
        elif zi >= hi[i]:
            ti = hi[i]
        else:
            ti = zi
            free = True
        z[i] = zi
        t[i] = ti
        for a in range(m):
            g[a] -= sp[a, i] * ti
        scale += sn[i] * abs(ti)
        dt = ti - r[i]
        q += (0.5 * dt * dt - (zi - r[i]) * ti) / w2i[i]
        if free:
            wi = w2i[i]
            for a in range(m):
                sa = sp[a, i] * wi
                for b in range(a + 1):
                    H[a, b] += sa * sp[b, i]
    res = 0.0
    for a in range(m):
        res += abs(g[a])
    return res, scale, q


@njit(cache=True, nogil=True, error_model="numpy")
def _line_search(zp, d, slope0, sp, lo, hi, w2i, ev_a, ev_s, mt):  # pragma: no cover
    """Exact maximiser ``alpha > 0`` of ``phi(alpha) = q(lambda + alpha d)``.

    Returns ``(alpha, unbounded)``.

    ``phi'(alpha) = d.f - sum_i sig_i clip(z_i + alpha c_i, l_i, u_i)`` (``sig_i = s_i . d``,
    ``c_i = sig_i / w_i^2``, ``z`` at ``lambda``) is non-increasing and piecewise linear: cable
    ``i`` adds ``-sig_i c_i`` to its slope while it is free. The ``<= 2n`` events are sorted and
    the root found on the bracketing segment. ``unbounded``: ``phi'`` stays positive for ever
    (``d`` is then a candidate Farkas direction).
    """
    m = mt.ndim
    n = sp.shape[1]
    s0 = 0.0
    s_inf = 0.0
    ne = 0
    for i in range(n):
        sg = 0.0
        for a in range(m):
            sg += sp[a, i] * d[a]
        c = sg * w2i[i]
        kap = sg * c
        if c > 0.0:
            enter = (lo[i] - zp[i]) / c
            leave = (hi[i] - zp[i]) / c
            if hi[i] == np.inf:
                s_inf -= kap
        elif c < 0.0:
            enter = (hi[i] - zp[i]) / c
            leave = (lo[i] - zp[i]) / c
        else:
            continue
        if enter <= 0.0 and leave > 0.0:
            s0 -= kap
        if enter > 0.0:
            ev_a[ne] = enter
            ev_s[ne] = -kap
            ne += 1
        if leave > 0.0 and leave < np.inf:
            ev_a[ne] = leave
            ev_s[ne] = kap
            ne += 1
    for k in range(1, ne):  # insertion sort of the events (ne <= 2n)
        ak = ev_a[k]
        sk = ev_s[k]
        j = k - 1
        while j >= 0 and ev_a[j] > ak:
            ev_a[j + 1] = ev_a[j]
            ev_s[j + 1] = ev_s[j]
            j -= 1
        ev_a[j + 1] = ak
        ev_s[j + 1] = sk
    a_prev = 0.0
    dphi = slope0
    s = s0
    for k in range(ne):
        dk = dphi + s * (ev_a[k] - a_prev)
        if dk <= 0.0:
            alpha = a_prev + dphi / -s
            if not np.isfinite(alpha):
                alpha = max(2.0 * a_prev, 1.0)
            return alpha, False
        dphi = dk
        a_prev = ev_a[k]
        s += ev_s[k]
    # beyond the last event only cables rising towards t_max = inf are free
    if s_inf < 0.0:
        alpha = a_prev + dphi / -s_inf
        if np.isfinite(alpha):
            return alpha, False
    return max(2.0 * a_prev, 1.0), True


@njit(cache=True, nogil=True, error_model="numpy")
def _project(d, sp, sg, m):  # pragma: no cover - compiled
    """Write the projections ``sg_i = s_i . d`` of a direction ``d`` on the cables."""
    for i in range(sp.shape[1]):
        si = 0.0
        for a in range(m):
            si += sp[a, i] * d[a]
        sg[i] = si


@njit(cache=True, nogil=True, error_model="numpy")
def _farkas_margin(d, fv, lo, hi, sn, sg, m, n):  # pragma: no cover - compiled
    """Return the Farkas margin ``(d . f - h(d)) / (|d|_inf scale)`` of a direction ``d``.

    ``sg`` holds the projections ``s_i . d`` (:func:`_project`; :func:`_evaluate` leaves them
    for ``d = lambda``, so the test of an iterate is one pass over the cables, no products).

    ``h`` is the zonotope's support function; the margin is ``-inf`` where ``h(d) = inf`` (an
    unbounded cable with ``d . s_i > 0``) or ``d`` is zero.

    A projection ``d . s_i`` below ``_FARKAS_ZERO |d|_inf |s_i|_1`` on a cable without upper
    bound counts as zero: the certificate then holds for ``S`` perturbed at that relative level
    (rounding), as every floating-point certificate does.
    """
    dn = 0.0
    df = 0.0
    sc = _FORCE_FLOOR
    for a in range(m):
        dn = max(dn, abs(d[a]))
        df += d[a] * fv[a]
        sc += abs(fv[a])
    if not (dn > 0.0 and dn < np.inf):
        return -np.inf
    h = 0.0
    for i in range(n):
        si = sg[i]
        if si > 0.0 and hi[i] == np.inf:
            if si > _FARKAS_ZERO * dn * sn[i]:
                return -np.inf
            ti = lo[i]  # zero to rounding (a cable free at the ray): no contribution
        elif si > 0.0:
            ti = hi[i]
        else:
            ti = lo[i]
        h += si * ti
        sc += sn[i] * abs(ti)
    return (df - h) / (dn * sc)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _start(lam, guess, sp, fv, lo, hi, r, w2i, trA, z, free, b, H, L, D, A, v,
           mt):  # pragma: no cover - compiled
    """Replace ``lam`` by the exact multipliers of the free set it induces; False if singular.

    The free set of ``lambda`` goes into ``free`` (``0`` at t_min, ``1`` free, ``2`` at t_max,
    from ``z = r + S^T lambda / w^2``); with ``guess`` the ``m`` largest cables below
    ``t_max`` are free too (the default start). The system is ``H_F lam = f - S_fixed
    t_fixed - S_F r_F``. Returns False (``lam`` untouched) where ``H_F`` is singular or the
    answer is not finite.
    """
    m = mt.ndim
    n = sp.shape[1]
    for i in range(n):
        s = 0.0
        for a in range(m):
            s += sp[a, i] * lam[a]
        z[i] = r[i] + s * w2i[i]
    for a in range(m):
        b[a] = fv[a]
        for c in range(a + 1):
            H[a, c] = 0.0
    for i in range(n):
        if z[i] >= hi[i]:
            fi = 2
        elif z[i] > lo[i]:
            fi = 1
        elif guess:
            larger = 0
            for j in range(n):
                if z[j] < hi[j] and z[j] > z[i]:
                    larger += 1
            fi = 1 if larger < m else 0
        else:
            fi = 0
        free[i] = fi
        if fi == 1:
            vi = r[i]
            wi = w2i[i]
            for a in range(m):
                sa = sp[a, i] * wi
                for c in range(a + 1):
                    H[a, c] += sa * sp[c, i]
        elif fi == 2:
            vi = hi[i]
        else:
            vi = lo[i]
        for a in range(m):
            b[a] -= sp[a, i] * vi
    if ldl_factor(H, L, D, A, _PIV_TOL * trA, 0.0, v, mt) > 0:
        return False
    ldl_solve(L, D, b, v, mt)
    for a in range(m):
        if not np.isfinite(v[a]):
            return False
    for a in range(m):
        lam[a] = v[a]
    return True


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _newton(lam, n_steps, tol, trA, sp, fv, lo, hi, r, w2i, sn, z, t, zp, g, d, plam, H, L, D,
            A, v, ev_a, ev_s, sg, mt):  # pragma: no cover - compiled
    """Semismooth Newton on the dual from ``lam`` (updated in place); at most ``n_steps`` steps.

    Returns ``(code, steps, res, scale, margin)``: code 0 certified (``t`` holds the tensions),
    1 proved infeasible (``d`` holds the Farkas direction, ``margin`` its checked margin), 2
    not decided. Every iterate that is not certified is tested as a Farkas direction (on an
    infeasible pose the multipliers run off along a separating direction; the test comes with
    the projections of the evaluation, see :func:`_farkas_margin`), the start included.
    """
    m = mt.ndim
    n = sp.shape[1]
    have_prev = False
    q_prev = 0.0
    slope_prev = 0.0
    res0 = 0.0
    piv = _PIV_TOL * trA
    it = 0
    # one evaluation per pass (one copy of it in the compiled code); what the pass evaluates:
    # 0 a Newton iterate (or the start), 1 the line search's point, 2 a polishing step's
    # point, 3 the point before that polishing step (restored)
    mode = 0
    while True:
        res, scale, q = _evaluate(lam, sp, fv, lo, hi, r, w2i, sn, z, t, g, H, sg, mt)
        if mode == 2:
            if res < res0:
                return 0, it, res, scale, np.nan
            for a in range(m):
                lam[a] = plam[a]
            mode = 3
            continue
        if mode == 3:
            return 0, it, res, scale, np.nan
        conv = res <= tol * scale
        if mode == 0 and have_prev and not conv and q < q_prev + 1e-4 * slope_prev:
            alpha, unbounded = _line_search(zp, d, slope_prev, sp, lo, hi, w2i, ev_a, ev_s, mt)
            if unbounded:
                _project(d, sp, sg, sp.shape[0])
                mg_d = _farkas_margin(d, fv, lo, hi, sn, sg, sp.shape[0], n)
                if mg_d > tol:
                    return 1, it, res, scale, mg_d
            for a in range(m):
                lam[a] = plam[a] + alpha * d[a]
            mode = 1
            continue
        if conv:
            if res > 1e-3 * tol * scale:
                # polishing step (iterative refinement), kept where it lowers the residual
                ldl_factor(H, L, D, A, piv, _REG, v, mt)
                ldl_solve(L, D, g, d, mt)
                for a in range(m):
                    plam[a] = lam[a]
                    lam[a] = lam[a] + d[a]
                res0 = res
                mode = 2
                continue
            return 0, it, res, scale, np.nan
        mg = _farkas_margin(lam, fv, lo, hi, sn, sg, sp.shape[0], n)
        if mg > tol:
            for a in range(m):
                d[a] = lam[a]
            return 1, it, res, scale, mg
        if it == n_steps:
            break
        ldl_factor(H, L, D, A, piv, _REG, v, mt)
        ldl_solve(L, D, g, d, mt)
        slope = 0.0
        for a in range(m):
            slope += g[a] * d[a]
        if not np.isfinite(slope):
            break
        for i in range(n):
            zp[i] = z[i]
        for a in range(m):
            plam[a] = lam[a]
            lam[a] = lam[a] + d[a]
        q_prev = q
        slope_prev = slope
        have_prev = True
        it += 1
        mode = 0
    return 2, n_steps, res, scale, np.nan


@njit(cache=True, nogil=True, error_model="numpy")
def _fallback(tol, full, trA, fl, vm, mm, X, ist):  # pragma: no cover - compiled
    """Decide one pose by the Goldfarb-Idnani dual active-set method in ``y = w (t - r)``.

    ``min |y|^2 / 2`` s.t. ``M y = g`` (``M = S / w``, ``g = f - S r``), ``a <= y <= b``.
    With ``full`` (``S`` of full rank) the method starts with every equation active, from the
    minimum-norm solution ``y = M^T lam0``, ``lam0 = (M M^T)^{-1} g`` (the state its first
    ``m`` steps would reach); otherwise it adds the equations one by one (dependent ones are
    skipped if met, else prove infeasibility).

    Returns ``(gi, code, steps, res, scale, margin, kkt, trA)``. ``gi``: 0 optimum (``lam``
    its multipliers, ``st`` its active bounds), 1 infeasible (``d`` the Farkas direction of
    the dual ray, ``lam`` the multipliers reached), 2 step cap reached. ``code`` 0 where the
    optimum's tensions (in ``t``) are certified in the primal (``kkt`` the larger of the
    relative residual and stationarity), 1 where the Farkas direction's margin (``margin``)
    exceeds ``tol``, else 2. ``trA`` the trace of ``A``: without ``full``, ``A`` is made
    definite (``+ tr A / m I``), the reference of the Newton regularisation that polishes.

    The optimum's tensions are refined and certified in the primal. Where the optimal
    multipliers are large against the tensions (nearly antiparallel free cables with a large
    reference), ``t(lambda)`` cancels digits and cannot meet the certificate although the
    primal point does. So the point is refined on its free cables (``S t = f`` by the
    minimum-norm correction in ``y``, twice), the bounds are set exactly, and the KKT
    conditions are checked directly: the residual ``|S t - f|_1 <= tol * scale`` and the
    bound multipliers ``mu_i = w_i^2 (t_i - r_i) - s_i . lambda`` (zero on free cables,
    >= 0 at ``t_min``, <= 0 at ``t_max``) within ``tol`` of the size of their terms.

    The scratch arrays are those of :func:`_solve_range` (rows as listed there; the views of
    the fallback's own rows are made here, only for the poses that need it). ``m`` is a
    run-time integer (``X.shape[1]``): the fallback is compiled once for every ``m`` (its loops
    of fixed length would not pay for their compile time).
    """
    lo = fl[0]
    hi = fl[1]
    r = fl[2]
    wt = fl[3]
    sn = fl[5]
    t = fl[7]
    y = fl[9]
    ya = fl[10]
    yb = fl[11]
    ub = fl[12]
    npv = fl[13]
    zv = fl[14]
    rb = fl[15]
    sg = fl[16]
    fv = vm[0]
    lam = vm[1]
    g = vm[2]
    v = vm[6]
    d = vm[7]  # fd
    lam_e = vm[8]
    c_e = vm[9]
    b_e = vm[10]
    gv = vm[11]
    lam0 = vm[12]
    DG = vm[15]
    A = mm[0]
    G = mm[3]
    LG = mm[4]
    sp = X[0]
    M = X[1]
    st = ist[0]
    eq = ist[1]
    m, n = sp.shape
    if not full:
        add = 1.0
        if (trA > 0.0) & (trA < np.inf):
            add = trA / m
        trA = 0.0
        for a in range(m):
            A[a, a] += add
            trA += A[a, a]
    for i in range(n):
        w = wt[i]
        s = 0.0
        for a in range(m):
            M[a, i] = sp[a, i] / w
            s += M[a, i] * lam0[a]
        y[i] = s if full else 0.0  # (lam0 is set with full only)
        st[i] = 0
        ub[i] = 0.0
        ya[i] = w * (lo[i] - r[i])
        yb[i] = w * (hi[i] - r[i])
    for a in range(m):
        s = fv[a]
        for i in range(n):
            s -= sp[a, i] * r[i]
        gv[a] = s
        eq[a] = a  # (read only below n_eq: the start with every equation active)
        lam_e[a] = lam0[a]
    n_eq = m if full else 0
    next_eq = n_eq
    have_p = False
    kind = 0  # the candidate: 0 an equation, 1 a lower bound, 2 an upper bound
    idx = 0
    sign = 1.0
    rhs = 0.0
    u_p = 0.0
    gi = 2
    cap = 10 * (n + m) + 20
    steps = cap
    for step in range(cap):
        if not have_p:
            if next_eq < m:
                kind = 0
                idx = next_eq
                next_eq += 1
                s = gv[idx]
                for i in range(n):
                    s -= M[idx, i] * y[i]
                sign = 1.0 if s >= 0.0 else -1.0
                rhs = sign * gv[idx]
                for i in range(n):
                    npv[i] = sign * M[idx, i]
            else:
                best = 0.0
                idx = -1
                for i in range(n):
                    vl = ya[i] - y[i]
                    vu = y[i] - yb[i]
                    if st[i] == 0:
                        if (vl > best) & (vl > 1e-14 * (abs(ya[i]) + abs(y[i]))):
                            best = vl
                            idx = i
                            kind = 1
                        if (vu > best) & (vu > 1e-14 * (abs(yb[i]) + abs(y[i]))):
                            best = vu
                            idx = i
                            kind = 2
                    npv[i] = 0.0
                if idx >= 0:
                    npv[idx] = 3.0 - 2.0 * kind  # +1 at a lower bound, -1 at an upper one
                    rhs = ya[idx] if kind == 1 else -yb[idx]
            have_p = True
            u_p = 0.0
        # Gram matrix of the active equations on the free coordinates (padded to m x m with the
        # identity), factorised: the projections below and, at the optimum (no violated bound
        # left, idx < 0), the primal answer; z starts as the candidate's normal
        n_free = 0
        for k in range(m):
            for k2 in range(k + 1):
                G[k, k2] = 0.0
            G[k, k] = 1.0 if k >= n_eq else 0.0
            c_e[k] = 0.0
        for i in range(n):
            zv[i] = npv[i]
            if st[i] == 0:
                n_free += 1
                for k in range(n_eq):
                    mk = M[eq[k], i]
                    for k2 in range(k + 1):
                        G[k, k2] += mk * M[eq[k2], i]
        ldl_factor(G, LG, DG, G, 0.0, 0.0, v, m)
        if idx < 0:
            gi = 0
            steps = step
            break
        # z = the part of the candidate's normal off the span of the active normals (on the
        # free coordinates), c its coefficients on the equations
        for _ in range(2):  # the projection twice: "twice is enough" (re-orthogonalisation)
            for k in range(m):
                s = 0.0
                for i in range(n):
                    if (st[i] == 0) & (k < n_eq):
                        s += M[eq[k], i] * zv[i]
                b_e[k] = s
            ldl_solve(LG, DG, b_e, v, m)
            for k in range(n_eq):
                c_e[k] += v[k]
            for i in range(n):
                if st[i] == 0:
                    mc = 0.0
                    for k in range(n_eq):
                        mc += M[eq[k], i] * v[k]
                    zv[i] -= mc
        zz = 0.0
        nn = 0.0
        t1 = np.inf
        kdrop = -1
        viol = rhs  # the candidate's violation rhs - n . y
        for i in range(n):
            nn += npv[i] * npv[i]
            viol -= npv[i] * y[i]
            if st[i] == 0:
                zz += zv[i] * zv[i]
            else:
                mc = 0.0
                for k in range(n_eq):
                    mc += M[eq[k], i] * c_e[k]
                rb[i] = (npv[i] - mc) if st[i] == 1 else (mc - npv[i])
                if rb[i] > 0.0:
                    ratio = ub[i] / rb[i]
                    if ratio < t1:
                        t1 = ratio
                        kdrop = i
        # no free direction is left when the free coordinates are no more than the equations
        dependent = (n_free <= n_eq) | (not zz > _DEP_TOL * _DEP_TOL * nn)
        t2 = np.inf
        tstep = t1
        if dependent:
            if kind == 0:
                # a dependent equation: skipped if met within the tolerance
                sc = _FORCE_FLOOR
                for a in range(m):
                    sc += abs(fv[a])
                for i in range(n):
                    sc += sn[i] * abs(r[i] + y[i] / wt[i])
                if abs(viol) <= tol * sc:
                    have_p = False
                    continue
            if kdrop < 0:
                gi = 1
                steps = step
                break
        else:
            t2 = viol / zz
            tstep = min(t1, t2)
        for k in range(n_eq):
            lam_e[k] -= tstep * c_e[k]
        for i in range(n):
            if st[i] != 0:
                ub[i] -= tstep * rb[i]
            elif not dependent:
                y[i] += tstep * zv[i]
        u_p += tstep
        if (not dependent) & (t2 <= t1):
            if kind == 0:
                eq[n_eq] = idx
                lam_e[n_eq] = sign * u_p
                n_eq += 1
            else:
                st[idx] = kind
                ub[idx] = u_p
                y[idx] = ya[idx] if kind == 1 else yb[idx]
            have_p = False
        else:
            st[kdrop] = 0
            ub[kdrop] = 0.0
    # the multipliers of the active equations and, infeasible, the dual ray (the candidate's
    # normal off the active equations)
    for a in range(m):
        lam[a] = 0.0
        d[a] = 0.0
    for k in range(n_eq):
        lam[eq[k]] = lam_e[k]
        d[eq[k]] -= c_e[k]
    code = 2
    res = np.nan
    scale = np.nan
    margin = np.nan
    kkt = -np.inf
    if gi == 1:
        if kind == 0:
            d[idx] += sign
        _project(d, sp, sg, m)
        margin = _farkas_margin(d, fv, lo, hi, sn, sg, m, n)
        if margin > tol:
            code = 1
    if gi == 0:
        # the primal answer on the factorised Gram matrix of the optimum's active set
        for i in range(n):
            ti = r[i] + y[i] / wt[i]
            if st[i] == 1:
                ti = lo[i]
            elif st[i] == 2:
                ti = hi[i]
            t[i] = ti
        for it in range(3):  # residual and refinement (twice), then the final residual
            for a in range(m):
                s = fv[a]
                for i in range(n):
                    s -= sp[a, i] * t[i]
                g[a] = s
            if it == 2:
                break
            for k in range(m):
                b_e[k] = g[eq[k]] if k < n_eq else 0.0
            ldl_solve(LG, DG, b_e, v, m)
            for i in range(n):
                if st[i] == 0:
                    dy = 0.0
                    for k in range(n_eq):
                        dy += M[eq[k], i] * v[k]
                    t[i] = min(max(t[i] + dy / wt[i], lo[i]), hi[i])
        res = 0.0
        scale = _FORCE_FLOOR
        for a in range(m):
            res += abs(g[a])
            scale += abs(fv[a])
        stat = 0.0
        for i in range(n):
            scale += sn[i] * abs(t[i])
            sl = 0.0
            size = 0.0
            for a in range(m):
                sl += sp[a, i] * lam[a]
                size += abs(sp[a, i] * lam[a])
            e = (t[i] - r[i]) * wt[i] * wt[i]
            mu = e - sl
            size += abs(e)
            viol = max(mu, 0.0)
            if st[i] == 0:
                viol = abs(mu)
            elif st[i] == 1:
                viol = max(-mu, 0.0)
            if size > 0.0:
                stat = max(stat, viol / size)
        if (res <= tol * scale) & (stat <= tol):
            code = 0
            kkt = max(res / scale, stat)
    return gi, code, steps, res, scale, margin, kkt, trA


# ============================================================================ drivers
@njit(cache=True, nogil=True, error_model="numpy")
def _solve_range(i0, i1, S, f, lo_all, hi_all, wt_all, ref_all, dual0, tol, max_iter, T, status,
                 obj, lam_out, its, cert, fk, mt):  # pragma: no cover - compiled
    """Solve poses ``i0 <= p < i1`` and write their rows of every output.

    One function for the whole range (scratch allocated once, no per-pose call): the call
    depth of the compiled code is what its compile time grows with. The vectors live in the
    rows of five scratch arrays (the output reads the tensions, multipliers and Farkas
    direction from their rows, or from a row of NaN).
    """
    m = mt.ndim
    n = S.shape[2]
    fl = np.empty((20, 2 * n))
    vm = np.empty((17, m))
    X = np.empty((2, m, n))
    mm = np.empty((6, m, m))
    ist = np.empty((2, max(n, m)), dtype=np.int64)
    # rows of fl: lo, hi, r, wt, w2i (1 / w^2), sn (|s_i|_1), z, t, zp, the fallback's y, ya,
    # yb, ub, npv, zv, rb, then sg, a row of NaN, ev_a, ev_s (the line search's 2 n events);
    # of vm: fv, lam, g, d, plam, b, v, the fallback's fd, lam_e, c_e, b_e, gv, then lam0, a
    # row of NaN, D, DG, DA; of mm: A, H, L, G, LG, LA; of X: sp (S of the pose), M; of ist: st
    # (the free set, active bounds), eq (active equations). One view per line (a tuple of
    # views costs compile time); the fallback makes the views of its own rows.
    lo = fl[0]
    hi = fl[1]
    r = fl[2]
    wt = fl[3]
    w2i = fl[4]
    sn = fl[5]
    z = fl[6]
    t = fl[7]
    zp = fl[8]
    sg = fl[16]
    ev_a = fl[18]
    ev_s = fl[19]
    fv = vm[0]
    lam = vm[1]
    g = vm[2]
    d = vm[3]
    plam = vm[4]
    b = vm[5]
    v = vm[6]
    lam0 = vm[12]
    D = vm[14]
    DA = vm[16]
    A = mm[0]
    H = mm[1]
    L = mm[2]
    LA = mm[5]
    sp = X[0]
    st = ist[0]
    for i in range(n):
        fl[17, i] = np.nan
    for a in range(m):
        vm[13, a] = np.nan
    # per-cable rows: copied (and 1 / w^2 computed) only where they change
    varying = ((lo_all.shape[0] > 1) | (hi_all.shape[0] > 1) | (wt_all.shape[0] > 1)
               | (ref_all.shape[0] > 1))
    # step counts as run-time integers (a literal argument would compile another specialisation)
    no_steps = max_iter - max_iter
    for p in range(i0, i1):
        pf = min(p, f.shape[0] - 1)  # row p of a per-pose input, row 0 of a shared one
        for a in range(m):
            fv[a] = f[pf, a]
            for c in range(a + 1):
                A[a, c] = 0.0
        if (p == i0) | varying:
            pl = min(p, lo_all.shape[0] - 1)
            ph = min(p, hi_all.shape[0] - 1)
            pr = min(p, ref_all.shape[0] - 1)
            pw = min(p, wt_all.shape[0] - 1)
            for i in range(n):
                lo[i] = lo_all[pl, i]
                hi[i] = hi_all[ph, i]
                r[i] = ref_all[pr, i]
                wi = wt_all[pw, i]
                wt[i] = wi
                w2i[i] = 1.0 / (wi * wi)
        for i in range(n):
            w2 = w2i[i]
            s1 = 0.0
            for a in range(m):
                sa = S[p, a, i]
                sp[a, i] = sa
                s1 += abs(sa)
            sn[i] = s1
            for a in range(m):
                sa = sp[a, i] * w2
                for c in range(a + 1):
                    A[a, c] += sa * sp[c, i]
        trA = 0.0
        for a in range(m):
            trA += A[a, a]
        # the all-free matrix factorised once (LA, DA): rank test and the unbounded solution
        full_rank = (trA > 0.0) & (trA < np.inf)
        if full_rank:
            full_rank = ldl_factor(A, LA, DA, A, _RANK_TOL * trA, 0.0, v, mt) == 0
        # stage 0: the warm start (the free set the given multipliers induce, solved exactly;
        # kept if certified); 1: the default start (the unbounded solution, then the free set
        # guessed from it); 2: the exact finite method decides, Newton polishes its answer.
        # One call site of Newton (inlined into this loop once).
        stage = 2
        if full_rank:
            stage = 1
            if dual0.shape[0] > 0:
                pd = min(p, dual0.shape[0] - 1)
                stage = 0
                for a in range(m):
                    lam[a] = dual0[pd, a]
                    if not np.isfinite(lam[a]):
                        stage = 1
        steps = 0
        code = 2
        res = np.nan
        scale = np.nan
        margin = np.nan
        kkt = -np.inf  # the active-set answer's KKT residual (Newton answers: res / scale)
        prov = 3  # the row of vm with the Farkas direction: 3 Newton's d, 7 the fallback's fd
        gi = 2
        while True:
            go = True
            n_st = max_iter * min(stage, 1)  # (stage 0: no steps)
            if stage == 1:
                for a in range(m):
                    s = fv[a]
                    for i in range(n):
                        s -= sp[a, i] * r[i]
                    b[a] = s
                ldl_solve(LA, DA, b, lam0, mt)  # kept: the active-set method starts there too
                for a in range(m):
                    lam[a] = lam0[a]
            if stage < 2:
                if (stage == 0) | (n > m):
                    # (the default start keeps the unbounded solution where H_F is singular)
                    go = _start(lam, stage == 1, sp, fv, lo, hi, r, w2i, trA, z, st, b, H, L, D,
                                A, v, mt) | (stage == 1)
            else:
                # (full rank: from the equality-constrained minimum lam0 of the default start)
                gi, code, gsteps, res, scale, margin, kkt, trA = _fallback(
                    tol, full_rank, trA, fl, vm, mm, X, ist)
                steps += gsteps
                prov = 7
                # polish the multipliers (or, for a wrench within the tolerance band outside the
                # feasible set, try to certify the tensions they give for a wrench within tol)
                go = (code == 2) & (gi != 2)
                n_st = no_steps + _POLISH_STEPS
            code2 = 2
            k2 = 0
            mg = np.nan
            if go:
                code2, k2, res, scale, mg = _newton(lam, n_st, tol, trA, sp, fv, lo, hi, r, w2i,
                                                    sn, z, t, zp, g, d, plam, H, L, D, A, v, ev_a,
                                                    ev_s, sg, mt)
            if stage < 2:
                if go:
                    code, steps, margin = code2, k2, mg
                if (code == 0) | ((stage == 1) & (code == 1)):
                    break
                stage += 1
                continue
            steps += k2
            if code2 == 0:
                code = 0
            elif code2 == 1:
                code = 1
                margin = mg
                prov = 3
            elif (gi == 1) & (margin > _FARKAS_ROUND):
                code = 1
            break
        # the output: rows of the scratch arrays (no views made per pose), NaN rows unless
        # optimal (tensions, multipliers) or infeasible (the Farkas direction)
        trow = 17
        lrow = 13
        frow = 13
        sc = FAILED
        cv = np.nan
        if code == 0:
            trow = 7  # t
            lrow = 1  # lam
            sc = OPTIMAL
            cv = max(res / scale, kkt)
        elif code == 1:
            frow = prov
            sc = INFEASIBLE
            cv = margin
        o = 0.0
        for i in range(n):
            ti = fl[trow, i]
            T[p, i] = ti
            e = wt[i] * (ti - r[i])
            o += e * e
        for a in range(m):
            lam_out[p, a] = vm[lrow, a]
            fk[p, a] = vm[frow, a]
        status[p] = sc
        obj[p] = o
        cert[p] = cv
        its[p] = steps


# ============================================================================ threads
_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def _run(N: int, args: tuple) -> None:
    """Run :func:`_solve_range` over ``N`` poses, on a thread pool for large batches.

    Small batches run in this thread, large ones in blocks on a pool of threads (the compiled
    code releases the GIL, ``nogil=True``).

    A thread pool over the ``nogil`` kernel rather than numba's ``parallel=True`` / ``prange``:
    the same parallel speed (each pose is independent, blocks of :data:`_BLOCK` poses), with
    no second compilation (a ``prange`` driver adds about 5 s of compile time per ``m``).
    """
    global _POOL
    if N <= _SERIAL_MAX:
        _solve_range(0, N, *args)
        return
    k = _n_threads()
    if k == 1:
        _solve_range(0, N, *args)
        return
    if _POOL is None:
        with _POOL_LOCK:
            if _POOL is None:
                _POOL = ThreadPoolExecutor(max_workers=k, thread_name_prefix="cddr-kernel")
    nb = max(k, min(8 * k, (N + _BLOCK - 1) // _BLOCK))
    edges = np.linspace(0, N, nb + 1).astype(np.int64)
    futures = [_POOL.submit(_solve_range, int(edges[j]), int(edges[j + 1]), *args)
               for j in range(nb) if edges[j + 1] > edges[j]]
    for fut in futures:
        fut.result()


# ============================================================================ public
#: One array per m whose number of dimensions is m: ``mt.ndim`` is a compile-time constant in
#: the compiled code (one specialisation per m, loops of fixed length), and an array argument
#: is typed by numba's fast path (a tuple of length m is typed ~10x slower per call).
_M_TAGS = tuple(np.zeros((1,) * m) for m in range(MAX_M + 1))
_NO_DUAL = tuple(np.empty((0, m)) for m in range(MAX_M + 1))


@functools.lru_cache(maxsize=128)
def _const_row(value: float, n: int) -> np.ndarray:
    """Return a ``(1, n)`` row of ``value``, shared by calls (the single-pose fast path).

    The kernel never writes its inputs. Writeable, as every kernel input: numba compiles
    read-only arrays as another type (a second compilation).
    """
    return np.full((1, n), value)


def _rows(value: ArrayLike | None, N: int, n: int, name: str, default: float) -> np.ndarray:
    """Return a per-cable input as a C-contiguous float64 ``(1, n)`` or ``(N, n)`` array."""
    if value is None:
        return _const_row(default, n)
    if type(value) is float or type(value) is int:
        return _const_row(float(value), n)
    if (type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == 2
            and value.shape[1] == n and value.flags.c_contiguous and value.flags.writeable
            and (value.shape[0] == N or value.shape[0] == 1)):
        return value
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number or an array of numbers") from None
    if arr.ndim == 0 or arr.shape == (n,):
        arr = np.broadcast_to(arr, (1, n))
    elif arr.ndim == 2 and arr.shape[1] == n and arr.shape[0] in (1, N):
        if arr.shape[0] == N and N > 1 and arr.strides[0] == 0:
            arr = arr[:1]  # one row broadcast over the poses
    else:
        raise ValueError(f"{name} must have shape ({n},), (1, {n}) or ({N}, {n}), "
                         f"got {arr.shape}")
    return kernel_array(arr)


def solve_norm2(
    S: ArrayLike,
    w: ArrayLike,
    lo: ArrayLike,
    hi: ArrayLike,
    weights: ArrayLike | None = None,
    t_ref: ArrayLike | None = None,
    *,
    tol: float = DEFAULT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
    dual0: ArrayLike | None = None,
) -> KernelResult:
    """Exact bounded weighted minimum 2-norm tensions for a batch of poses (compiled).

    Solves ``min sum_i w_i^2 (t_i - r_i)^2`` s.t. ``S t = w``, ``lo <= t <= hi`` for each pose
    (the bounded version of the pseudoinverse solution, eq. (10) of the paper, for ``r = 0``
    and unit weights). See the module docstring for the method and its certificates.

    Parameters
    ----------
    S : array_like, shape (N, m, n)
        Structure matrices, m = 1..6 wrench rows, n >= 1 cables (any finite values).
    w : array_like, shape (N, m) or (m,)
        Required wrench per pose [N] / [N m].
    lo, hi : array_like, shape (n,), (1, n) or (N, n)
        Tension bounds [N], ``lo <= hi``; ``hi`` may be ``inf``.
    weights : array_like, shape (n,), (1, n) or (N, n), optional
        Positive weights ``w_i`` of the cables (default 1).
    t_ref : array_like, shape (n,), (1, n) or (N, n), optional
        Reference tensions ``r`` [N] (default 0).
    tol : float, optional
        Relative tolerance of the certificate, in (0, 1e-3) (default :data:`DEFAULT_TOL`).
    max_iter : int, optional
        Newton steps before the exact active-set method decides a pose (default
        :data:`DEFAULT_MAX_ITER`; 0 sends every pose to it).
    dual0 : array_like, shape (N, m) or (m,), optional
        Warm start: multipliers (e.g. the previous step's ``dual`` in a control loop). The free
        set they induce is solved exactly and kept if certified; NaN rows use the default
        start.

    Returns
    -------
    KernelResult
        ``tensions`` (N, n) [N] (NaN rows unless ``OPTIMAL``); ``status`` int8 codes
        ``OPTIMAL``, ``INFEASIBLE`` or ``FAILED``; ``objective`` ``sum_i w_i^2 (t_i - r_i)^2``
        [N^2]; ``dual`` ``lambda`` (N, m) with ``t = clip(r + S^T lambda / w^2, lo, hi)``;
        ``iterations`` Newton plus active-set steps; ``certificate`` the relative KKT
        residual that was checked (optimal poses: ``|S t - w|_1 / scale``, and for answers of
        the active-set method also the relative stationarity residual of the bound
        multipliers) or the relative Farkas margin (infeasible poses); ``farkas`` (N, m) the
        separating direction of infeasible poses.

    Raises
    ------
    ValueError
        If a shape does not match, m is not in 1..6, ``tol`` or ``max_iter`` is out of range.
    TypeError
        If an input is not numeric.

    Notes
    -----
    Inputs are assumed finite with ``lo <= hi`` and positive weights (the allocation front end
    validates them and gives invalid poses their own status): a pose with NaN input comes out
    ``FAILED``, never as tensions.
    """
    try:
        Sa = kernel_array(np.asarray(S, dtype=np.float64))
        f = np.asarray(w, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("S and w must be arrays of numbers") from None
    if Sa.ndim != 3:
        raise ValueError(f"S must have shape (N, m, n), got {Sa.shape}")
    N, m, n = Sa.shape
    if not 1 <= m <= MAX_M:
        raise ValueError(f"S must have 1 to {MAX_M} rows (wrench dimension m), got m = {m}")
    if n < 1:
        raise ValueError("S needs at least one column (cable)")
    if f.shape == (m,):
        f = f.reshape(1, m)
    elif f.ndim != 2 or f.shape[1] != m or f.shape[0] not in (1, N):
        raise ValueError(f"w must have shape ({m},) or ({N}, {m}), got {f.shape}")
    f = kernel_array(f)
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not 0 < tol < 1e-3:
        raise ValueError(f"tol must be a number in (0, 1e-3), got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) \
            or not 0 <= max_iter <= 10_000:
        raise ValueError(f"max_iter must be an integer in [0, 10000], got {max_iter!r}")
    lo_a = _rows(lo, N, n, "lo", 0.0)
    hi_a = _rows(hi, N, n, "hi", np.inf)
    wt_a = _rows(weights, N, n, "weights", 1.0)
    ref_a = _rows(t_ref, N, n, "t_ref", 0.0)
    if dual0 is None:
        d0 = _NO_DUAL[m]
    else:
        d0 = np.asarray(dual0, dtype=np.float64)
        if d0.shape == (m,):
            d0 = d0.reshape(1, m)
        elif d0.ndim != 2 or d0.shape[1] != m or d0.shape[0] not in (1, N):
            raise ValueError(f"dual0 must have shape ({m},) or ({N}, {m}), got {d0.shape}")
        d0 = kernel_array(d0)
    T = np.empty((N, n))
    status = np.empty(N, dtype=np.int8)
    obj = np.empty(N)
    lam = np.empty((N, m))
    its = np.empty(N, dtype=np.int64)
    cert = np.empty(N)
    fk = np.empty((N, m))
    if N:
        args = (Sa, f, lo_a, hi_a, wt_a, ref_a, d0, float(tol), int(max_iter), T, status, obj,
                lam, its, cert, fk, _M_TAGS[m])
        _run(N, args)
    return KernelResult(T, status, obj, lam, its, cert, fk)


def warm(m: int | None = None) -> None:
    """Compile (or load from the cache) the kernel for wrench dimension ``m`` (all if None).

    Parameters
    ----------
    m : int, optional
        The wrench dimension, 1..6; None warms every one.
    """
    ms = range(1, MAX_M + 1) if m is None else (m,)
    for k in ms:
        S = np.zeros((_SERIAL_MAX + 1, k, k + 1))
        for a in range(k):
            S[:, a, a] = 1.0
            S[:, a, k] = -1.0
        solve_norm2(S[:1], np.zeros(k), 0.0, 1.0)
        solve_norm2(S, np.zeros(k), 0.0, 1.0)
