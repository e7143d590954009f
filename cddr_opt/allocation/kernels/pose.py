"""The compiled drivers of ``allocate(robot, q, w, "qp"/"lp")`` and the one output check.

A robot's ``qp`` or ``lp`` allocation, for one pose or a batch, runs as *one* compiled driver
per method (:func:`drive_qp`, :func:`drive_lp`) over a range of poses ``[p0, p1)``, in chunks
of :data:`_CHUNK` poses, each chunk from its poses to its verified answers:

* geometry: the pattern's routine of :mod:`cddr_opt.geometry` (``_point2``, ``_point3``,
  ``_planar_body``, ``_spatial_body``), chosen while numba types the driver by the type of
  the pattern's tag (:data:`GEOMETRY_TAGS`, :func:`pattern_geometry`), so a driver compiles
  and links its robot's routine only;
* the input check of the front end (finite pose and wrench, ``0 <= t_min <= t_max``,
  ``t_min`` finite, no cable of zero length): a pose that fails it gets status ``invalid
  input`` (flag 1; a single pose's caller raises the general path's message instead);
* the unit-scale normalisation of :func:`~cddr_opt.allocation.problem.force_scale` (a power
  of two, exact);
* the kernel's own per-pose range routine on the chunk's valid poses:
  :func:`.norm2._solve_range` (``qp``) or :func:`.linear._linear_range` (``lp``), called with
  the argument types the kernels' own entry points use (one compiled signature each);
* the scale back (exact) and :func:`verify_pose`, the check that
  :func:`~cddr_opt.allocation.result.verify_tensions` runs on every pose of the general path
  (:func:`verify_range`); poses the kernel leaves ``solver failed``/``verification failed``
  are flagged (2) for the caller's retry backend.

A single pose is a batch of one (``p0 = 0, p1 = 1``); a batch runs the same driver on blocks
of poses on every core (:func:`run_driver`, through :func:`.simplex.run_blocks`). So a pose
alone and the same pose in a batch give bit-identical tensions, statuses, residuals,
violations, duals and iteration counts, and both equal the general path's answer
(``tests/test_latency_path.py``). numba's dispatch costs about 0.1 us an array argument, so
the robot's constants (motion code, anchors, attachments, tolerances) are one packed float
array (:func:`pack_robot`), the outputs two arrays (tensions, and one row block of
multipliers and :data:`INFO_FIELDS`), and :func:`drive_qp` makes the kernel's tag of ``m``
from the pattern's (:func:`m_tag`).

Compilation: :func:`drive_qp` is specialised per motion pattern (and so per ``m``, as
:func:`.norm2._solve_range`), :func:`drive_lp` per motion pattern (its kernel once for every
``m``), :func:`verify_range` once. A driver links the kernel it calls, and numba optimises and
generates machine code for the linked kernel again inside the driver: with every callee
cached, compiling :func:`drive_qp` alone still costs about 2.5-3 s of CPU time. Measured in
a fresh cache on the 2-core development machine (load average about 1, CPU time, numba's
``numba:compile`` events of the first call): the first
``allocate(robot, q, w, "qp")`` at ``m = 2`` costs about 17.5 s (the kernel
``_solve_range`` 4.6 s, its exact fallback ``_fallback`` 3.7 s, the LDL helpers 1.3 s, the
Newton helpers 1.3 s; the driver itself 2.5 s; :func:`_front` 1.1 s, :func:`_back` 0.7 s,
:func:`_scratch` with NumPy's allocators 1.1 s, :func:`verify_pose` 0.45 s, the robot's
geometry routine 0.4 s), the first ``"lp"`` 12-15.5 s more (``_linear_range`` with its
inlined dual simplex 8-9.5 s, :func:`drive_lp` 3.1 s, the rest 2.6 s; the front is
shared). Batches then compile nothing more. A program
that uses robots of several motion patterns compiles each further pattern's drivers on its
first use (about 4 s of CPU for qp and 4.5 s for lp, measured for spidar, KNTU and CoGiRo
after the square: the drivers are relinked for the pattern's geometry), cached afterwards.
Before this layout the first qp call cost 23-24
s: the four geometry routines were compiled (1.5 s) where one is used, ``verify_pose`` twice
(a ``Literal[int]`` signature), and a helper returning a 19-array tuple added 1.3 s.
:func:`warm` compiles the drivers of every pattern and ``python -m cddr_opt.allocation.kernels``
calls it; a later process loads them from numba's cache (about 0.05 s for qp, 0.02 s for lp).

Caveat for maintainers (as in :mod:`.linear`): numba's cache does not track calls across
modules, so after editing :mod:`cddr_opt.geometry`, :mod:`.norm2`, :mod:`.linear` or
:mod:`.simplex` delete this module's entries of numba's cache directory too, or the drivers
keep running the old code (``tests/test_latency_path.py`` then finds the driver and the
general path apart).

Cost (``benchmarks/bench_latency.py`` and ``benchmarks/bench_allocate.py``, results in
``benchmarks/results/latency.json`` and ``allocate.json``; the README's tables):

* a batch: every step runs on the thread pool, nothing per pose on one thread; the outputs
  are written in place (tensions ``(N, n)``, the multipliers and info as rows of one array),
  so the caller's fields need no copies (one ``(N, n + m + 6)`` row a pose, copied out into
  the fields, cost 70-160 ms on 1M poses, a third of the solve).
* one pose (CPU time at load average about 1, best of 7 x 20,000 calls):
  ``allocate(robot, q, w, "qp")`` about 7.1-7.4 us at ``m = 2`` (paper's square) and 8.5 us
  at ``m = 6`` (CoGiRo), against 5.0 / 5.3 us for one bare ``daqp.solve`` of the same QP.
  The compiled call is 2.6 / 3.5 us: numba's dispatch of seven arrays and two integers
  about 0.85 us, this module's scratch, geometry, check and verification about 0.8 us, the
  kernel's per-pose routine 0.75 / 1.3 us. The Python side of :func:`~cddr_opt.allocate`
  is about 4.5 us: the cached plan (``dispatch._plan``: driver,
  packed robot, bound rows) 0.2 us, the input check and the ``(1, k)`` views of the
  caller's pose and wrench 0.75 us, the two output arrays 0.55 us, reading the info back
  0.2 us (one ``struct`` unpack of the ``aux`` buffer; ``tolist`` of a view was 0.4 us),
  the :class:`~cddr_opt.allocation.result.Allocation` with its extras 1.2 us, the
  clock 0.2 us, function calls the rest.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit
from numba.extending import overload

from ...geometry import _planar_body, _point2, _point3, _spatial_body
from ...models.robot import DIM, DOF
from ..status import FAILED, FEASIBLE, INVALID, OPTIMAL, UNVERIFIED
from .linear import _linear_range
from .norm2 import DEFAULT_MAX_ITER, _solve_range
from .norm2 import DEFAULT_TOL as QP_TOL
from .simplex import DEFAULT_TOL as LP_TOL
from .simplex import run_blocks

__all__ = ["GEOMETRY_TAGS", "INFO_FIELDS", "MOTION_CODES", "ROBOT_HEADER", "drive_lp", "drive_qp",
           "pack_robot", "pattern_geometry", "run_driver", "verify_pose", "verify_range", "warm"]

#: Motion pattern -> the driver's geometry code.
MOTION_CODES = {"2T": 0, "3T": 1, "1R2T": 2, "3R3T": 3}
#: The last six rows of the drivers' ``aux`` output ``(m + 6, N)``, one value a pose each.
INFO_FIELDS = ("status", "objective", "residual", "violation", "iterations", "flag")
#: ``flag`` values: 0 answered; 1 invalid input (status ``invalid input``; a single pose's
#: caller raises the general path's message); 2 the kernel left the pose ``solver failed`` or
#: ``verification failed`` (the caller's retry backend decides).
FLAG_OK, FLAG_INVALID, FLAG_RETRY = 0, 1, 2
#: Entries of the packed robot array before the anchors: geometry code, zero-length tolerance
#: [m], verification tolerance, the LP pivot cap (:func:`pack_robot`).
ROBOT_HEADER = 4
#: Force scales [N] outside this range are normalised (as :data:`problem.UNIT_RANGE`).
_UNIT_LO, _UNIT_HI = 1e-3, 1e3
#: Poses per chunk of a driver call (scratch allocated once a chunk).
_CHUNK = 256


#: Per motion code (:data:`MOTION_CODES`), a tag whose number of dimensions is the code + 1:
#: the drivers take it, so numba compiles (and links) only the robot's own geometry routine
#: (:func:`pattern_geometry`; the four together cost about 1.5 s of a first call).
GEOMETRY_TAGS = tuple(np.zeros((1,) * (code + 1)) for code in range(4))
_ROUTINES: tuple[Callable[..., None], ...] = (_point2, _point3, _planar_body, _spatial_body)


def pattern_geometry(gt: np.ndarray, X: np.ndarray, A: np.ndarray, B: np.ndarray, tiny: float,
                     L: np.ndarray, U: np.ndarray, S: np.ndarray, valid: np.ndarray) -> None:
    """Cable lengths ``L``, unit vectors ``U``, structure matrices ``S`` of poses ``X``.

    The routine of :mod:`cddr_opt.geometry` for the motion code ``gt.ndim - 1``, from Python
    or (resolved while numba types the caller, by :func:`_pattern_geometry`) compiled code.

    Parameters
    ----------
    gt : ndarray
        :data:`GEOMETRY_TAGS` entry.
    X : ndarray ``(k, dof)``
        Poses [m, rad].
    A, B : ndarray ``(n, d)``
        Anchors and attachment points [m].
    tiny : float
        Cable length [m] at or below which a pose is invalid.
    L, U, S, valid : ndarray
        Written: lengths ``(k, n)`` [m], unit vectors ``(k, d, n)`` (bodies), structure
        matrices ``(k, m, n)`` and whether each pose is valid ``(k,)``.
    """
    code = gt.ndim - 1
    if gt.ndim <= 2:  # the point patterns: no attachment points, no unit vectors
        _ROUTINES[code](X, A, tiny, L, S, valid)
    else:
        _ROUTINES[code](X, A, B, tiny, L, U, S, valid)


@overload(pattern_geometry, jit_options={"nogil": True, "error_model": "numpy"})
def _pattern_geometry(gt, X, A, B, tiny, L, U, S, valid):
    """Compile :func:`pattern_geometry`: the tag's type picks the routine while typing."""
    routine = _ROUTINES[gt.ndim - 1]
    if gt.ndim <= 2:
        return lambda gt, X, A, B, tiny, L, U, S, valid: routine(X, A, tiny, L, S, valid)
    return lambda gt, X, A, B, tiny, L, U, S, valid: routine(X, A, B, tiny, L, U, S, valid)


#: The wrench dimension of each motion code.
_M_OF_CODE = tuple(DOF[motion] for motion in MOTION_CODES)


def m_tag(gt: np.ndarray) -> np.ndarray:
    """Return the qp kernel's tag of ``m`` (:data:`.norm2._M_TAGS`) for a pattern's tag ``gt``.

    Parameters
    ----------
    gt : ndarray
        :data:`GEOMETRY_TAGS` entry.

    Returns
    -------
    ndarray
        Zeros of shape ``(1,) * m``, ``m`` the pattern's wrench dimension.
    """
    return np.zeros((1,) * _M_OF_CODE[gt.ndim - 1])


@overload(m_tag, jit_options={"nogil": True, "error_model": "numpy"})
def _m_tag(gt):
    """Compile :func:`m_tag`: ``m`` is known from the tag's type while typing the caller."""
    shape = (1,) * _M_OF_CODE[gt.ndim - 1]
    return lambda gt: np.zeros(shape)


@njit(cache=True, nogil=True, error_model="numpy")
def verify_pose(S, F, lo, hi, T, p, pb, tol):  # pragma: no cover - compiled
    """Return ``(residual, violation, ok)`` of pose ``p`` (bounds row ``pb``).

    ``residual = |S t - w|_2`` [N] (``sqrt`` of the sum of squares; ``hypot`` where the
    squares would overflow or underflow), ``violation`` the largest
    ``max(t_min - t, t - t_max, 0)`` [N]; ``ok`` when both are within ``tol (|w|_2 + sum_i
    |t_i| + max_i b_i)`` with ``b_i = t_max_i`` where finite else ``t_min_i``, and every
    tension finite.
    """
    m = S.shape[1]
    n = S.shape[2]
    res2 = 0.0
    fn2 = 0.0
    for a in range(m):
        r = 0.0
        for j in range(n):
            r += S[p, a, j] * T[p, j]
        r -= F[p, a]
        res2 += r * r
        fn2 += F[p, a] * F[p, a]
    if 1e-290 < res2 < 1e290:
        res = math.sqrt(res2)
    else:  # squares that overflow or underflow (or NaN): the hypot chain
        res = 0.0
        for a in range(m):
            r = 0.0
            for j in range(n):
                r += S[p, a, j] * T[p, j]
            res = math.hypot(res, r - F[p, a])
    if 1e-290 < fn2 < 1e290:
        fn = math.sqrt(fn2)
    else:
        fn = 0.0
        for a in range(m):
            fn = math.hypot(fn, F[p, a])
    viol = 0.0
    asum = 0.0
    bm = -np.inf
    for j in range(n):
        t = T[p, j]
        a, b = lo[pb, j] - t, t - hi[pb, j]
        if a != a or b != b:
            viol = np.nan  # NaN propagates, as np.maximum
        elif viol == viol:
            viol = max(viol, a, b)
        asum += abs(t)
        b = hi[pb, j] if abs(hi[pb, j]) < np.inf else lo[pb, j]
        bm = max(bm, b)
    allowed = tol * (fn + asum + bm)
    ok = abs(asum) < np.inf and res <= allowed and viol <= allowed
    return res, viol, ok


@njit(cache=True, nogil=True, error_model="numpy")
def verify_range(S, F, lo, hi, T, tol, res, viol, ok):  # pragma: no cover - compiled
    """Run :func:`verify_pose` on every pose (bounds ``(1, n)`` shared or ``(N, n)``)."""
    shared = lo.shape[0] == 1
    for p in range(S.shape[0]):
        r, v, k = verify_pose(S, F, lo, hi, T, p, 0 if shared else p, tol)
        res[p] = r
        viol[p] = v
        ok[p] = k


@njit(cache=True, nogil=True, error_model="numpy")
def _scratch(k, m, n, d, dof):  # pragma: no cover - compiled
    """Return one chunk's scratch (``k`` poses) as C arrays.

    (Plain allocations, about 20 ns each: carving one block into views cost as much at run
    time, with three times the compile time.)
    """
    rows_n = np.empty((3, k, n))
    rows_m = np.empty((4, k, m))
    rows_1 = np.empty((3, k))
    L, lo, hi = rows_n[0], rows_n[1], rows_n[2]
    Fo, fu, lam, fk = rows_m[0], rows_m[1], rows_m[2], rows_m[3]
    sv, ob, ce = rows_1[0], rows_1[1], rows_1[2]
    wt = np.ones((1, n))
    ref = np.zeros((1, n))
    return (np.empty((k, dof)), L, np.empty((k, d, n)), np.empty((k, m, n)), lo, hi, Fo, fu, lam,
            fk, sv, ob, ce, wt, ref, np.empty((0, m)), np.empty(k, dtype=np.int64),
            np.empty(k, dtype=np.int64), np.empty(k, dtype=np.int8), np.empty(k, dtype=np.bool_))


@njit(cache=True, nogil=True, error_model="numpy")
def _front(rob, gt, X, F, bnd, c0, Xc, L, U, S, lo, hi, Fo, fu, sv, idx,
           valid):  # pragma: no cover - compiled
    """Geometry, input check and unit scale of poses ``c0 .. c0 + k``; return how many are valid.

    The valid poses are packed to the front (``idx`` their offsets in the chunk): ``S``, the
    wrench ``Fo`` [N] and at unit scale ``fu``, the bounds ``lo``, ``hi`` divided by the pose's
    power of two ``sv`` (:func:`~cddr_opt.allocation.problem.force_scale`, exact).
    """
    k, dof = Xc.shape
    m, n = S.shape[1], S.shape[2]
    tiny = rob[1]
    d = U.shape[1]
    A = rob[ROBOT_HEADER:ROBOT_HEADER + n * d].reshape((n, d))
    B = rob[ROBOT_HEADER + n * d:ROBOT_HEADER + 2 * n * d].reshape((n, d))
    for i in range(k):
        for a in range(dof):
            Xc[i, a] = X[c0 + i, a]
    pattern_geometry(gt, Xc, A, B, tiny, L, U, S, valid)
    shared = bnd.shape[1] == 1
    one_f = F.shape[0] == 1
    kv = 0
    for i in range(k):
        p = c0 + i
        pb = 0 if shared else p
        pf = 0 if one_f else p
        # the front end's check: finite wrench, 0 <= t_min <= t_max, t_min finite; and
        # force_scale = max(|w|_inf, largest finite t_max, largest t_min)
        ok = valid[i]
        sc = 0.0
        for a in range(m):  # the wrench read once (the caller's array, read without the GIL)
            v = F[pf, a]
            Fo[kv, a] = v
            ok = ok and abs(v) < np.inf
            sc = max(sc, abs(v))
        for j in range(n):
            lj, hj = bnd[0, pb, j], bnd[1, pb, j]
            ok = ok and abs(lj) < np.inf and lj >= 0.0 and hj >= lj
            sc = max(sc, lj)
            if abs(hj) < np.inf:
                sc = max(sc, hj)
        if not ok:
            continue
        s = 1.0
        if sc > 0.0 and (sc < _UNIT_LO or sc > _UNIT_HI):
            s = math.ldexp(1.0, math.frexp(sc)[1])  # s in (sc, 2 sc]: exact scaling
        if kv != i:
            for a in range(m):
                for j in range(n):
                    S[kv, a, j] = S[i, a, j]
        if s == 1.0:  # x / 1 == x: the division skipped, bit for bit the same
            for a in range(m):
                fu[kv, a] = Fo[kv, a]
            for j in range(n):
                lo[kv, j] = bnd[0, pb, j]
                hi[kv, j] = bnd[1, pb, j]
        else:
            for a in range(m):
                fu[kv, a] = Fo[kv, a] / s
            for j in range(n):
                lo[kv, j] = bnd[0, pb, j] / s
                hi[kv, j] = bnd[1, pb, j] / s
        sv[kv] = s
        idx[kv] = i
        kv += 1
    return kv


@njit(cache=True, nogil=True, error_model="numpy")
def _back(rob, bnd, c0, k, kv, S, Fo, sv, idx, Tk, st, ob, lam, its, obj_power, dual_power,
          T, aux):  # pragma: no cover - compiled
    """Scale the chunk's answers back, verify them (:func:`verify_pose`), write ``T``, ``aux``.

    ``T[p]``: the tensions; ``aux[:, p]``: the multipliers (``m``), then :data:`INFO_FIELDS`.
    """
    m, n = S.shape[1], S.shape[2]
    c = m  # the first info row
    vtol = rob[2]
    shared = bnd.shape[1] == 1
    lo_o = bnd[0]
    hi_o = bnd[1]
    v = c0 - c0  # a run-time zero: a literal 0 would compile verify_pose a second time
    for i in range(k):
        p = c0 + i
        if v == kv or idx[v] != i:  # invalid input
            for j in range(n):
                T[p, j] = np.nan
            for a in range(m):
                aux[a, p] = np.nan
            aux[c, p] = INVALID
            aux[c + 1, p] = np.nan
            aux[c + 2, p] = np.nan
            aux[c + 3, p] = np.nan
            aux[c + 4, p] = 0.0
            aux[c + 5, p] = FLAG_INVALID
            continue
        s = sv[v]
        sd = s if dual_power == 1 else 1.0
        for a in range(m):
            aux[a, p] = lam[v, a] * sd
        aux[c + 4, p] = its[v]
        code = st[v]
        feas = False
        res = viol = np.nan
        flag = FLAG_OK
        if code == FAILED or code == UNVERIFIED:  # the retry backend decides
            flag = FLAG_RETRY
        else:
            if s != 1.0:
                for j in range(n):
                    Tk[v, j] = Tk[v, j] * s
            res, viol, ok = verify_pose(S, Fo, lo_o, hi_o, Tk, v, 0 if shared else p, vtol)
            claimed = code == OPTIMAL or code == FEASIBLE
            if claimed and not ok:
                code = UNVERIFIED
            feas = claimed and ok
        if feas:
            for j in range(n):
                T[p, j] = Tk[v, j]
            aux[c + 1, p] = ob[v] * (s * s if obj_power == 2 else s)
            aux[c + 2, p] = res
            aux[c + 3, p] = viol
        else:
            for j in range(n):
                T[p, j] = np.nan
            aux[c + 1, p] = np.nan
            aux[c + 2, p] = np.nan
            aux[c + 3, p] = np.nan
        aux[c, p] = code
        aux[c + 5, p] = flag
        v += 1


@njit(cache=True, nogil=True, error_model="numpy")
def drive_qp(rob, gt, X, F, bnd, p0, p1, T, aux):  # pragma: no cover - compiled
    """Solve poses ``p0 <= p < p1`` of a robot's ``qp`` (unit weights, ``t_ref = 0``).

    From the pose to the verified answer: geometry, input check, unit scale, the kernel's own
    per-pose routine :func:`.norm2._solve_range`, scale back, :func:`verify_pose`.

    Parameters
    ----------
    rob : ndarray
        The robot, packed by :func:`pack_robot`.
    gt : ndarray
        :data:`GEOMETRY_TAGS` of the robot's motion pattern.
    X : ndarray ``(N, dof)``
        Poses [m, rad].
    F : ndarray ``(N, m)`` or ``(1, m)``
        Wrenches [N, N m] (one row: shared by every pose).
    bnd : ndarray ``(2, B, n)``
        ``t_min`` and ``t_max`` rows [N], ``B = 1`` (shared) or ``N``.
    p0, p1 : int
        The poses to solve.
    T : ndarray ``(N, n)``
        Written: the verified tensions [N] (NaN where none).
    aux : ndarray ``(m + 6, N)``
        Written, a column a pose: the multipliers of ``S t = w`` (at the problem's scale),
        then :data:`INFO_FIELDS` (status code, objective [N^2], residual [N], bound violation
        [N], iterations, flag).
    """
    mt = m_tag(gt)  # the kernel's tag of m, from the pattern's (one argument fewer)
    # integers as run-time values: a literal argument (``0``, a global, ``mt.ndim``) would
    # make numba compile the callee again for ``Literal[int]`` argument types (``_front``
    # is shared with drive_lp this way)
    m = F.shape[1]
    zero = p0 - p0
    max_iter = zero + DEFAULT_MAX_ITER
    n, dof = bnd.shape[2], X.shape[1]
    d = (rob.shape[0] - ROBOT_HEADER) // (2 * n)  # the anchors' dimension
    for c0 in range(p0, p1, _CHUNK):
        k = min(c0 + _CHUNK, p1) - c0
        (Xc, Tk, U, S, lo, hi, Fo, fu, lam, fk, sv, ob, ce, wt, ref, d0, idx, its, st,
         valid) = _scratch(k, m, n, d, dof)
        kv = _front(rob, gt, X, F, bnd, c0, Xc, Tk, U, S, lo, hi, Fo, fu, sv, idx, valid)
        _solve_range(zero, kv, S, fu, lo, hi, wt, ref, d0, QP_TOL, max_iter, Tk, st, ob, lam,
                     its, ce, fk, mt)
        _back(rob, bnd, c0, k, kv, S, Fo, sv, idx, Tk, st, ob, lam, its, zero + 2, zero + 1,
              T, aux)


@njit(cache=True, nogil=True, error_model="numpy")
def drive_lp(rob, gt, X, F, bnd, p0, p1, T, aux):  # pragma: no cover - compiled
    """Solve poses ``p0 <= p < p1`` of a robot's ``lp`` (minimum 1-norm).

    As :func:`drive_qp` with :func:`.linear._linear_range` (the kernel compiled once for every
    ``m``: ``m`` is ``F``'s width; the driver once per motion pattern, by ``gt``);
    ``iterations`` are the simplex pivots, the objective in [N].
    """
    # the chunk's set-up repeats drive_qp's on purpose: a helper returning the scratch as one
    # tuple of twenty arrays cost about 0.6 us a chunk (a single pose's call) and 1.3 s to compile
    m = F.shape[1]
    max_piv = int(rob[3])
    zero = p0 - p0  # run-time integers (see drive_qp)
    n, dof = bnd.shape[2], X.shape[1]
    d = (rob.shape[0] - ROBOT_HEADER) // (2 * n)  # the anchors' dimension
    for c0 in range(p0, p1, _CHUNK):
        k = min(c0 + _CHUNK, p1) - c0
        (Xc, Tk, U, S, lo, hi, Fo, fu, lam, fk, sv, ob, ce, wt, _, _, idx, its, st,
         valid) = _scratch(k, m, n, d, dof)
        kv = _front(rob, gt, X, F, bnd, c0, Xc, Tk, U, S, lo, hi, Fo, fu, sv, idx, valid)
        _linear_range(S, fu, lo, hi, wt, LP_TOL, max_piv, zero, kv, Tk, st, ob, lam, its, ce, fk)
        _back(rob, bnd, c0, k, kv, S, Fo, sv, idx, Tk, st, ob, lam, its, zero + 1, zero, T,
              aux)


def pack_robot(code: int, anchors: np.ndarray, attachments: np.ndarray, tiny: float,
               verify_tol: float, max_pivots: int) -> np.ndarray:
    """Return a robot's constant driver input: one float64 array (one argument to dispatch).

    Parameters
    ----------
    code : int
        :data:`MOTION_CODES` of the robot's motion pattern.
    anchors, attachments : ndarray ``(n, d)``
        Frame anchors and platform attachment points [m].
    tiny : float
        Cable length [m] at or below which a pose is on an attachment (invalid).
    verify_tol : float
        Relative tolerance of the output check.
    max_pivots : int
        The LP kernel's pivot cap for the robot's ``(m, n)``.

    Returns
    -------
    ndarray
        ``[code, tiny, verify_tol, max_pivots, anchors.ravel(), attachments.ravel()]``.
    """
    head = np.array([code, tiny, verify_tol, max_pivots], dtype=np.float64)
    return np.concatenate([head, np.asarray(anchors, dtype=np.float64).ravel(),
                           np.asarray(attachments, dtype=np.float64).ravel()])


def run_driver(method: str, rob: np.ndarray, X: np.ndarray, F: np.ndarray, bnd: np.ndarray,
               m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run a driver on every pose of a batch, in blocks on every core (large batches).

    Parameters
    ----------
    method : {"qp", "lp"}
        The driver.
    rob : ndarray
        From :func:`pack_robot`.
    X, F, bnd : ndarray
        C-contiguous, writeable float64 poses ``(N, dof)``, wrenches ``(N, m)`` or ``(1, m)``
        and bounds ``(2, B, n)`` (see :func:`drive_qp`).
    m : int
        The wrench dimension.

    Returns
    -------
    T, D, info : ndarray
        Tensions ``(N, n)`` [N]; multipliers ``(N, m)`` and :data:`INFO_FIELDS` ``(6, N)``,
        views of one ``(m + 6, N)`` block the driver writes (``D`` Fortran-ordered).

    Raises
    ------
    ValueError
        Arrays that do not fit the packed robot and each other, or are not C-contiguous,
        writeable float64 (the drivers' one compiled type).
    """
    code = int(rob[0]) if rob.ndim == 1 and rob.size > ROBOT_HEADER else -1
    arrays = (rob, X, F, bnd)
    if not all(isinstance(a, np.ndarray) and a.dtype == np.float64 and a.flags.carray
               for a in arrays) or not 0 <= code < len(_M_OF_CODE):
        raise ValueError("run_driver needs C-contiguous, writeable float64 arrays and a robot "
                         "from pack_robot")
    N = X.shape[0] if X.ndim == 2 else -1
    n = bnd.shape[2] if bnd.ndim == 3 else -1
    d = (rob.size - ROBOT_HEADER) // (2 * n) if n > 0 else 0
    if not (m == _M_OF_CODE[code] and X.shape[1:] == (m,) and F.ndim == 2
            and F.shape[1] == m and F.shape[0] in (1, N) and bnd.shape[:2] in ((2, 1), (2, N))
            and rob.size == ROBOT_HEADER + 2 * n * d and d in (2, 3)):
        raise ValueError(f"run_driver: shapes do not fit the robot (m = {_M_OF_CODE[code]}): "
                         f"X {X.shape}, F {F.shape}, bounds {bnd.shape}, m = {m}")
    T = np.empty((N, n))
    aux = np.empty((m + len(INFO_FIELDS), N))
    head = (rob, GEOMETRY_TAGS[code], X, F, bnd)
    if method == "qp":
        run_blocks(drive_qp, head, (T, aux), N)
    else:
        run_blocks(drive_lp, head, (T, aux), N)
    return T, aux[:m].T, aux[m:]


def warm(m: int | None = None) -> None:
    """Compile (or load from the cache) the drivers for ``m`` (2, 3, 6; all if None).

    Each motion pattern of that wrench dimension gets its drivers (:data:`GEOMETRY_TAGS`).

    Parameters
    ----------
    m : int, optional
        Wrench dimension of the robots to serve (2T: 2, 3T and 1R2T: 3, 3R3T: 6).
    """
    for motion, code in MOTION_CODES.items():
        k, d = DOF[motion], DIM[motion]
        if m is not None and k != m:
            continue
        n = k + 2
        A = np.zeros((n, d))
        A[:, 0] = np.cos(np.arange(n))
        A[:, 1] = np.sin(np.arange(n))
        rob = pack_robot(code, A, np.zeros((n, d)), 1e-12, 1e-9, 50 * (k + n) + 100)
        X = np.zeros((1, k))  # dof = m for every pattern
        F = np.zeros((1, k))
        bnd = np.zeros((2, 1, n))
        bnd[1] = 1.0
        run_driver("qp", rob, X, F, bnd, k)
        run_driver("lp", rob, X, F, bnd, k)
        S = np.zeros((1, k, n))
        verify_range(S, F, bnd[0], bnd[1], np.zeros((1, n)), 1e-9, np.empty(1), np.empty(1),
                     np.empty(1, dtype=np.bool_))
