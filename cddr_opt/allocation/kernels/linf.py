"""Minimum largest tension (the ``linf`` method): ``min max_i t_i, S t = w, t_min <= t <= t_max``.

Exact, for any wrench dimension ``m = 1..6`` and any rank of ``S``. Each pose is the LP

    min tau   s.t.   S t = w,   t_i - tau + s_i = 0,   t_min <= t <= t_max,   s >= 0,
    max_i t_min_i <= tau <= max_i t_max_i

(``m + n`` rows), solved by a bounded primal simplex that keeps only an ``m x m`` basis: the
``n`` coupling rows are represented implicitly (a *variable upper bound* ``t_i <= tau`` in the
sense of Schrage, 1975). At a vertex every cable is in one of five states,

* ``LO`` / ``HI``: ``t_i`` non-basic at ``t_min_i`` / ``t_max_i`` (its slack ``s_i`` basic);
* ``TIED``: ``t_i = tau`` (``t_i`` basic, ``s_i`` non-basic at 0);
* ``BASIC``: ``t_i`` and ``s_i`` basic (``t_i`` a column of the reduced basis);
* ``PIN``: ``t_i`` at a bound and ``s_i = 0``, so ``tau = t_i`` (at most one such cable),

and ``tau`` is basic (*free*, in the reduced basis with the aggregated column
``a_T = sum_{TIED} s_i``), pinned by a ``PIN`` cable, or non-basic at one of its bounds.
Substituting the tied cables leaves ``m`` rows whose basis columns are the ``BASIC`` cables'
``s_i``, ``a_T`` when ``tau`` is free, and the artificials still basic: an ``m x m`` matrix
``M`` whose explicit inverse is updated by one column replacement a pivot (plus an elementary
column operation when a cable ties to or unties from the free ``tau``). Pricing is one
product ``g = S^T y`` with ``y = M^{-T} c_M``, the ratio test runs over the cables' bounds and
slacks, so a pivot costs ``O(m^2 + m n)`` instead of the ``(m + n) x (2 n + m + 1)`` tableau
pass of the generic engine (:mod:`.simplex`).

* Phase 1 is the box-feasibility LP ``S t = w, t_min <= t <= t_max`` (``tau`` absent, i.e.
  ``+inf``) from one artificial column per row, minimising their sum; a positive optimum is
  infeasibility, and its duals ``y`` a Farkas direction, accepted only once checked on the
  original data (:func:`~.simplex.farkas_margin`, margin above
  :data:`~.feasibility.FARKAS_EPS`), first from the updated inverse, else recomputed on a
  fresh basis with iterative refinement; a pose for which neither checks is ``FAILED`` (never
  seen on 10^6 random, rank-deficient and benchmark poses). Artificials that leave never
  re-enter; those left basic at zero (rank-deficient ``S``) stay, fixed at zero.
* Phase 2 starts from ``tau = max_i t_i`` of the phase-1 vertex (the cable attaining it tied,
  pinned, or ``tau`` at a bound) and minimises ``tau``.
* Dantzig pricing and a two-pass Harris ratio test (largest pivot among the near-ties); after
  ``2 (m + n) + 2`` degenerate pivots in a phase, Bland's rule (smallest index among the
  variables ``t_1..t_n, s_1..s_n, tau, artificials``, exact ratio test), which cannot cycle.
  Every phase is capped at :func:`~.feasibility.max_pivots` pivots (status ``FAILED``, never
  reached in the tests): a bounded number of steps.

Certificate, checked before a pose is called ``OPTIMAL``: the values and duals are recomputed
from the final basis and the original (scaled) data (``x_M = M^-1 (b - non-basic part)``, first
with the updated inverse; if that answer fails a check, on a freshly built ``M`` with two steps
of iterative refinement); the tensions are checked on the original data
(:func:`~.simplex.check_tensions`) and the objective reported is ``max_i t_i`` of the checked
tensions; the duals ``(y, u)`` of the full LP (``u_i = -s_i . y`` for tied cables, clipped to
``u <= 0``, so that any rounding still gives a valid bound) give the LP's dual bound, and the
relative duality gap ``(max_i t_i - dual bound) / scale`` must be at most ``tol`` with no dual
infeasibility above ``tol``. The min-max optimum is rarely unique (only the largest tension is
fixed): the kernel returns a vertex.

Costs (2-core shared machine, numba 0.68, load average about 3.5 while measuring): CPU time
per pose on one thread, best of 3, over 40,000 poses of each ``benchmarks/bench_kernels_lp.py``
workload (batches of 4,000: the single-thread path), against the former driver (the
``(m + n)``-row LP on the generic tableau simplex of :mod:`.simplex`) in the same run;
statuses identical on every pose, optima within 7e-14 relative:

==========================  ==================  ==================
workload                    before [us / pose]  after [us / pose]
==========================  ==================  ==================
m = 2, n = 4 (square)       1.97 (3.7 pivots)   0.54 (2.4 pivots)
m = 3, n = 8 (spidar)       5.56 (7.5 pivots)   1.67 (5.3 pivots)
m = 6, n = 8 (cogiro)       9.62 (10.4 pivots)  3.19 (7.3 pivots)
==========================  ==================  ==================

* compilation: one compiled driver (run-time ``m`` and ``n``: one compilation serves every
  wrench dimension), on the first call, cached on disk (``cache=True``). A cold first call
  (fresh process, empty ``NUMBA_CACHE_DIR``) costs about 13 s of CPU time under that load,
  the input check (:func:`~.simplex.as_batch`) included; the former driver cost 49 s the same
  way, as it linked the generic engine and the feasibility kernel's phase 1. The margin
  kernel (:mod:`.margin`) keeps the former driver and compiles separately. Cached load in a
  later process: about 0.25 s of CPU time for the first call, most of it numba's loading of
  the cached input check and driver.
* the small helpers are inlined and the per-pose code is written out in the block driver
  (each call that passes arrays costs reference counting); the only called function,
  :func:`_refined_solve`, is on the rare path.

Caveat for maintainers: the driver inlines :func:`~.simplex.pose_scales`,
:func:`~.simplex.check_tensions`, :func:`~.simplex.farkas_margin` and
:func:`~.simplex.store`, and numba's cache does not track calls across modules: after editing
those, delete this module's entries of numba's cache directory (``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..status import FAILED, INFEASIBLE, OPTIMAL, UNVERIFIED
from .feasibility import FARKAS_EPS, _check_tol, max_pivots
from .result import KernelResult
from .simplex import (
    DEFAULT_TOL,
    as_batch,
    check_tensions,
    farkas_margin,
    pose_scales,
    run_kernel,
    store,
)

__all__ = ["solve_linf"]

# cable states
_LO = 0
_HI = 1
_TIED = 2
_BASIC = 3
_PIN = 4
# states of tau: absent (phase 1), basic in M, non-basic at a bound, pinned by a PIN cable
_TNONE = 0
_TFREE = 1
_TLO = 2
_THI = 3
_TPIN = 4
# entering variables: t_q (from LO/HI), s_q (untie a TIED cable), tau, t_d of the PIN cable
_ET = 0
_ES = 1
_ETAU = 2
_EPT = 3
#: Slot kind of the free ``tau`` column in ``M`` (cables are ``j >= 0``, artificials
#: ``-2 - k``).
_KTAU = -1

#: Pivot tolerance on the direction's entries (unit scale).
_PIV_TOL = 1e-9
#: Reduced-cost tolerance (unit scale).
_DUAL_TOL = 1e-11
#: Harris primal feasibility tolerance of the ratio test (unit scale).
_FEAS_TOL = 1e-12
#: A step below this counts as degenerate.
_DEGEN_STEP = 1e-13
#: Smallest pivot accepted in a column replacement of the basis inverse.
_REPL_TOL = 1e-12


@njit(cache=True, nogil=True, error_model="numpy")
def _refined_solve(At, sgn, kind, st, Minv, rhs, x, Mf, aT, res, transpose):
    """``x = M^-1 rhs`` (``M^-T rhs`` if ``transpose``) on a freshly built basis ``M``.

    ``M`` is rebuilt into ``Mf`` from the slot kinds (cable columns, ``a_T`` recomputed into
    ``aT`` from the tied cables, artificials ``sgn_k e_k``); the solve is the updated inverse
    ``Minv`` followed by two steps of iterative refinement against ``Mf``. Only for answers
    that failed their checks with the updated inverse alone (not called in the common path).
    """
    m = Minv.shape[0]
    n = At.shape[0]
    for k in range(m):
        aT[k] = 0.0
    for j in range(n):
        if st[j] == _TIED:
            for k in range(m):
                aT[k] += At[j, k]
    for r in range(m):
        c0 = kind[r]
        for k in range(m):
            if c0 >= 0:
                Mf[k, r] = At[c0, k]
            elif c0 == _KTAU:
                Mf[k, r] = aT[k]
            else:
                Mf[k, r] = sgn[k] if k == -2 - c0 else 0.0
    for k in range(m):
        x[k] = 0.0
        res[k] = rhs[k]
    for _ in range(3):
        for r in range(m):
            s = 0.0
            for k in range(m):
                s += (Minv[k, r] if transpose else Minv[r, k]) * res[k]
            x[r] += s
        for k in range(m):
            s = rhs[k]
            for r in range(m):
                s -= (Mf[r, k] if transpose else Mf[k, r]) * x[r]
            res[k] = s


@njit(cache=True, nogil=True, error_model="numpy")
def _linf_range(S, w, lo, hi, tol, max_iter, p0, p1, T_out, status, obj, dual, its, cert,
                farkas):
    """Poses ``p0 <= p < p1`` of a min-max batch on one thread (see the module docstring).

    The per-pose code is written out in the loop (passing scratch arrays to a call costs
    reference counting, ~0.3 us a call).
    """
    m = S.shape[1]
    n = S.shape[2]
    At = np.empty((n, m))  # S^T at unit scale (contiguous columns of S)
    b = np.empty(m)
    lb = np.empty(n)
    ub = np.empty(n)
    t = np.empty(n)
    g = np.empty(n)
    st = np.empty(n, dtype=np.int64)
    slot_of = np.empty(n, dtype=np.int64)
    kind = np.empty(m, dtype=np.int64)
    xs = np.empty(m)
    dxs = np.empty(m)
    sgn = np.empty(m)
    Minv = np.empty((m, m))
    Mf = np.empty((m, m))
    aT = np.empty(m)
    y = np.empty(m)
    col = np.empty(m)
    alpha = np.empty(m)
    rhs = np.empty(m)
    res = np.empty(m)
    nmax = 2 * n + 2 * m + 1  # ratio-test constraints
    cid = np.empty(nmax, dtype=np.int64)
    cv = np.empty(nmax)
    crt = np.empty(nmax)
    cbl = np.empty(nmax)
    cbh = np.empty(nmax)
    to = np.empty(n)
    lam = np.empty(m)
    z = np.empty(m)
    shared = lo.shape[0] == 1
    for p in range(p0, p1):
        pb = 0 if shared else p
        s_s, s_t = pose_scales(S, w, lo, hi, p, pb, m, n)
        inv_s = 1.0 / s_s
        inv_t = 1.0 / s_t
        tau_lo = -np.inf
        tau_hi = -np.inf
        for j in range(n):
            lb[j] = lo[pb, j] * inv_t
            ub[j] = hi[pb, j] * inv_t
            tau_lo = max(tau_lo, lb[j])
            tau_hi = max(tau_hi, ub[j])
            st[j] = _LO
            t[j] = lb[j]
        # phase-1 start: cables at t_min, one artificial (sign sgn_k) per row
        for k in range(m):
            r0 = w[p, k] * inv_s * inv_t
            b[k] = r0
            for j in range(n):
                a = S[p, k, j] * inv_s
                At[j, k] = a
                r0 -= a * lb[j]
            sgn[k] = 1.0 if r0 >= 0.0 else -1.0
            xs[k] = abs(r0)
            kind[k] = -2 - k
            aT[k] = 0.0
            for i in range(m):
                Minv[k, i] = 0.0
            Minv[k, k] = sgn[k]
        tstate = _TNONE
        r_tau = -1
        pin = -1  # the PIN cable, if any
        pin_up = False
        tau = 0.0
        phase = 1
        bland = False
        degenerate = 0
        npiv = 0
        it_phase = 0
        out = -1  # 0 optimal, 1 infeasible, 2 failed
        for _ in range(2 * max_iter + 2):
            # ---------------------------------------------------------------- duals, pricing
            ynz = False
            for k in range(m):
                y[k] = 0.0
            if phase == 1:
                for r in range(m):
                    if kind[r] <= -2:
                        ynz = True
                        for k in range(m):
                            y[k] += Minv[r, k]
            elif tstate == _TFREE:
                ynz = True
                for k in range(m):
                    y[k] = Minv[r_tau, k]
            sum_t = 0.0
            for j in range(n):
                s = 0.0
                if ynz:
                    for k in range(m):
                        s += At[j, k] * y[k]
                g[j] = s
                if st[j] == _TIED:
                    sum_t += s
            u_pin = sum_t - 1.0  # the PIN cable's coupling dual (phase 2: c_tau = 1)
            q = -1
            etype = -1
            dirn = 0.0
            best = 0.0
            bidx = 1 << 30
            for j in range(n):
                sj = st[j]
                if sj == _LO or sj == _HI:
                    if not ub[j] > lb[j]:
                        continue
                    v, ix, e = (g[j] if sj == _LO else -g[j]), j, _ET
                    dj = 1.0 if sj == _LO else -1.0
                elif sj == _TIED:
                    v, ix, e, dj = -g[j], n + j, _ES, 1.0
                else:
                    continue
                if v > _DUAL_TOL and ((bland and ix < bidx) or (not bland and v > best)):
                    best, bidx = v, ix
                    q, etype, dirn = j, e, dj
            if pin >= 0:  # the pinned cable leaves its bound, tau with it
                # (s_d never enters: with tau pinned y = 0, so its reduced cost is 1 > 0)
                dd = -g[pin] - u_pin
                v = dd if pin_up else -dd
                if (ub[pin] > lb[pin] and v > _DUAL_TOL
                        and ((bland and pin < bidx) or (not bland and v > best))):
                    best, bidx = v, pin
                    q, etype, dirn = pin, _EPT, (-1.0 if pin_up else 1.0)
            if tstate == _TLO or tstate == _THI:
                dtau_rc = 1.0 - sum_t
                v = -dtau_rc if tstate == _TLO else dtau_rc
                if v > _DUAL_TOL and tau_hi > tau_lo and ((bland and 2 * n < bidx)
                                                          or (not bland and v > best)):
                    q, etype = -1, _ETAU
                    dirn = 1.0 if tstate == _TLO else -1.0
            if etype < 0:
                if phase == 2:
                    out = 0
                    break
                # end of phase 1: feasible iff the basic artificials are at rounding level
                infeas = 0.0
                scale = 0.0
                for k in range(m):
                    scale += abs(b[k])
                    if kind[k] <= -2:
                        infeas += abs(xs[k])
                for j in range(n):
                    s = 0.0
                    for k in range(m):
                        s += abs(At[j, k])
                    scale += s * abs(t[j])
                if not infeas <= tol * scale:
                    out = 1
                    break
                # phase 2 from tau = max_j t_j
                jmax = 0
                for j in range(n):
                    if t[j] > t[jmax] or (t[j] == t[jmax] and st[j] == _BASIC
                                          and st[jmax] != _BASIC):
                        jmax = j
                tau = t[jmax]
                if st[jmax] == _BASIC:
                    st[jmax] = _TIED
                    r_tau = slot_of[jmax]
                    kind[r_tau] = _KTAU
                    for k in range(m):
                        aT[k] = At[jmax, k]
                    tstate = _TFREE
                elif st[jmax] == _LO or tau <= tau_lo:
                    tau = tau_lo
                    tstate = _TLO
                elif tau >= tau_hi:
                    tau = tau_hi
                    tstate = _THI
                else:
                    st[jmax] = _PIN
                    pin = jmax
                    pin_up = True
                    tstate = _TPIN
                phase = 2
                bland = False
                degenerate = 0
                it_phase = 0
                continue
            if it_phase >= max_iter:
                out = 2
                break
            # ---------------------------------------------------------------- direction
            for k in range(m):
                if etype == _ET:
                    col[k] = At[q, k]
                elif etype == _ES:
                    col[k] = -At[q, k]
                elif etype == _EPT:
                    col[k] = At[q, k] + aT[k]
                else:
                    col[k] = aT[k]
            for r in range(m):
                s = 0.0
                for k in range(m):
                    s += Minv[r, k] * col[k]
                alpha[r] = s
                dxs[r] = -dirn * s
            if tstate == _TFREE:
                dtau = dxs[r_tau]
            elif etype == _ETAU or etype == _EPT:
                dtau = dirn
            else:
                dtau = 0.0
            if etype == _ET or etype == _EPT:
                rng = ub[q] - lb[q]
            elif etype == _ETAU:
                rng = tau_hi - tau_lo
            else:
                rng = np.inf
            # ---------------------------------------------------------------- ratio test
            # the basic variables that move, as constraints c (the Bland order): t_j in its
            # bounds (c = j), s_j = tau - t_j >= 0 (n + j), tau (2 n), the artificial of slot
            # r (2 n + 1 + r); gathered first (value, rate, bounds), then one pass stores each
            # blocking step and pivot size, and Harris's bound (the smallest step with every
            # value within _FEAS_TOL of its bounds) decides between them
            nb = 0
            for r in range(m):
                c0 = kind[r]
                if c0 >= 0:
                    cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = (c0, t[c0], dxs[r], lb[c0],
                                                                  ub[c0])
                    nb += 1
                    if phase == 2:
                        cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = (n + c0, tau - t[c0],
                                                                      dtau - dxs[r], 0.0, np.inf)
                        nb += 1
                elif c0 == _KTAU:
                    cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = 2 * n, tau, dtau, tau_lo, tau_hi
                    nb += 1
                else:
                    cid[nb], cv[nb], crt[nb], cbl[nb] = 2 * n + 1 + r, xs[r], dxs[r], 0.0
                    cbh[nb] = np.inf if phase == 1 else 0.0
                    nb += 1
            if phase == 2 and dtau != 0.0:
                if tstate == _TPIN:
                    cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = 2 * n, tau, dtau, tau_lo, tau_hi
                    nb += 1
                for j in range(n):
                    sj = st[j]
                    if sj == _TIED:
                        rate = dtau - 1.0 if (etype == _ES and j == q) else dtau
                        cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = j, t[j], rate, lb[j], ub[j]
                        nb += 1
                    elif sj == _LO or sj == _HI:
                        rate = dtau - dirn if (etype == _ET and j == q) else dtau
                        cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = (n + j, tau - t[j], rate,
                                                                      0.0, np.inf)
                        nb += 1
            elif phase == 2 and etype == _ES:
                cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = q, t[q], -1.0, lb[q], ub[q]
                nb += 1
            elif phase == 2 and etype == _ET:
                cid[nb], cv[nb], crt[nb], cbl[nb], cbh[nb] = n + q, tau - t[q], -dirn, 0.0, np.inf
                nb += 1
            thmax = rng
            for i in range(nb):
                rate = crt[i]
                if rate < -_PIV_TOL:
                    inv = -1.0 / rate
                    ex = (cv[i] - cbl[i]) * inv
                elif rate > _PIV_TOL and cbh[i] < np.inf:
                    inv = 1.0 / rate
                    ex = (cbh[i] - cv[i]) * inv
                else:
                    crt[i] = 0.0  # does not block
                    continue
                cv[i] = ex  # the exact step
                sl = ex + _FEAS_TOL * inv
                if sl < thmax:
                    thmax = sl
            lv = -1
            up = False
            theta = rng
            if bland:  # the exact smallest step, ties to the smallest index
                for i in range(nb):
                    if crt[i] != 0.0:
                        ex = max(cv[i], 0.0)
                        if ex < theta or (ex == theta and lv >= 0 and cid[i] < lv):
                            theta = ex
                            lv = cid[i]
                            up = crt[i] > 0.0
            elif rng > thmax:  # a constraint blocks first: the largest pivot within Harris's
                amax = 0.0
                for i in range(nb):
                    if crt[i] != 0.0 and cv[i] <= thmax and abs(crt[i]) > amax:
                        amax = abs(crt[i])
                        theta = cv[i]
                        lv = cid[i]
                        up = crt[i] > 0.0
            if theta == np.inf:
                out = 2  # unbounded direction: impossible for these LPs (numerical trouble)
                break
            if theta < 0.0:
                theta = 0.0
            # ---------------------------------------------------------------- move
            for r in range(m):
                c0 = kind[r]
                if c0 >= 0:
                    t[c0] += theta * dxs[r]
                elif c0 <= -2:
                    xs[r] += theta * dxs[r]
            if etype == _ET or etype == _EPT:
                t[q] += theta * dirn
            elif etype == _ES:
                t[q] += theta * (dtau - 1.0)
            tau += theta * dtau
            # ---------------------------------------------------------------- new states
            was_free = tstate == _TFREE
            leave = -1  # slot of M that changes
            newcol = -3  # its new column: a cable, or _KTAU
            own = False  # the entering cable's own pair pivots (no slot changes)
            pre = -1  # a BASIC cable tying to the free tau (a column operation first)
            newpin = -1
            tau_out = False
            if lv < 0:  # bound flip of the entering variable
                if etype == _ET:
                    st[q] = _HI if dirn > 0.0 else _LO
                    t[q] = ub[q] if dirn > 0.0 else lb[q]
                elif etype == _ETAU:
                    tstate = _THI if dirn > 0.0 else _TLO
                    tau = tau_hi if dirn > 0.0 else tau_lo
                else:  # _EPT: the pinned cable to its other bound
                    pin_up = dirn > 0.0
                    t[q] = ub[q] if pin_up else lb[q]
                    tau = t[q]
            else:
                if lv < n:  # t_j reaches a bound
                    j = lv
                    bnd = ub[j] if up else lb[j]
                    t[j] = bnd
                    if st[j] == _BASIC:
                        st[j] = _HI if up else _LO
                        leave = slot_of[j]
                    else:  # a tied cable
                        for k in range(m):
                            aT[k] -= At[j, k]
                        if j == q and etype == _ES:
                            st[j] = _HI if up else _LO
                            own = True
                        else:
                            st[j] = _PIN
                            newpin = j
                            pin_up = up
                            tau = bnd
                elif lv < 2 * n:  # s_j reaches 0: t_j = tau
                    j = lv - n
                    if st[j] == _BASIC:
                        st[j] = _TIED
                        for k in range(m):
                            aT[k] += At[j, k]
                        leave = slot_of[j]
                        if was_free:
                            pre = j
                    elif j == q and etype == _ET:
                        st[j] = _TIED
                        for k in range(m):
                            aT[k] += At[j, k]
                        own = True
                    else:  # a cable at a bound meets tau
                        pin_up = st[j] == _HI
                        st[j] = _PIN
                        newpin = j
                        tau = t[j]
                elif lv == 2 * n:  # tau reaches a bound
                    tau = tau_hi if up else tau_lo
                    tau_out = True
                    if was_free:
                        leave = r_tau
                else:
                    leave = lv - 2 * n - 1
                    xs[leave] = 0.0
                if newpin >= 0 and was_free:
                    leave = r_tau
                if not own:
                    if etype == _ET or etype == _ES:
                        st[q] = _BASIC
                        newcol = q
                        if etype == _ES:
                            for k in range(m):
                                aT[k] -= At[q, k]
                    else:
                        if etype == _EPT:
                            st[q] = _TIED
                            for k in range(m):
                                aT[k] += At[q, k]
                        if not tau_out and newpin < 0:
                            newcol = _KTAU
                if etype == _EPT:
                    pin = -1
                if tau_out:
                    tstate = _THI if up else _TLO
                elif newpin >= 0:
                    tstate = _TPIN
                    pin = newpin
                elif etype == _ETAU or etype == _EPT:
                    tstate = _TFREE
                # ------------------------------------------------------------ update M^-1
                ok = True
                if pre >= 0:
                    sp = slot_of[pre]
                    for k in range(m):
                        Minv[sp, k] -= Minv[r_tau, k]
                if own:
                    if tstate == _TFREE:
                        newcol = _KTAU
                        leave = r_tau
                if (leave >= 0) != (newcol != -3):
                    ok = False
                elif leave >= 0:
                    # the direction's M^-1 column is the new column's unless M^-1 or a_T
                    # changed since (a column operation; a cable tying to tau)
                    if own or pre >= 0 or (newcol == _KTAU and n <= lv < 2 * n):
                        for k in range(m):
                            col[k] = aT[k] if newcol == _KTAU else At[newcol, k]
                        for r in range(m):
                            s = 0.0
                            for k in range(m):
                                s += Minv[r, k] * col[k]
                            alpha[r] = s
                    elif etype == _ES:  # the column of s_q is minus the cable's
                        for r in range(m):
                            alpha[r] = -alpha[r]
                    pv = alpha[leave]
                    if not abs(pv) > _REPL_TOL:
                        ok = False
                    else:
                        inv = 1.0 / pv
                        for k in range(m):
                            Minv[leave, k] *= inv
                        for r in range(m):
                            if r != leave:
                                f = alpha[r]
                                if f != 0.0:
                                    for k in range(m):
                                        Minv[r, k] -= f * Minv[leave, k]
                        kind[leave] = newcol
                        if newcol == _KTAU:
                            r_tau = leave
                        else:
                            slot_of[newcol] = leave
                    if ok and etype == _ES and was_free and tstate == _TFREE and not own:
                        sq = slot_of[q]
                        for k in range(m):
                            Minv[sq, k] += Minv[r_tau, k]
                if not ok:
                    out = 2
                    break
                if tstate != _TFREE:
                    r_tau = -1
            for j in range(n):
                if st[j] == _TIED:
                    t[j] = tau
            npiv += 1
            it_phase += 1
            if theta <= _DEGEN_STEP:
                degenerate += 1
                if degenerate > 2 * (m + n) + 2:
                    bland = True
        # -------------------------------------------------------------------- answer
        st_p = FAILED
        ob = np.nan
        ce = np.nan
        if out == 0:
            # x_M = M^-1 (b - the non-basic part), from the original (scaled) data: first with
            # the updated inverse alone; if that answer fails its checks, again with up to
            # two steps of iterative refinement on a freshly built M
            for k in range(m):
                s = b[k]
                for j in range(n):
                    sj = st[j]
                    if sj == _LO or sj == _HI or sj == _PIN:
                        s -= At[j, k] * t[j]
                    elif sj == _TIED and tstate != _TFREE:
                        s -= At[j, k] * tau
                rhs[k] = s
            for attempt in range(2):
                if attempt == 0:
                    for r in range(m):
                        s = 0.0
                        for k in range(m):
                            s += Minv[r, k] * rhs[k]
                        xs[r] = s
                    for k in range(m):
                        y[k] = Minv[r_tau, k] if tstate == _TFREE else 0.0
                else:
                    _refined_solve(At, sgn, kind, st, Minv, rhs, xs, Mf, aT, res, False)
                    for r in range(m):
                        rhs[r] = 1.0 if r == r_tau else 0.0
                    if tstate == _TFREE:
                        _refined_solve(At, sgn, kind, st, Minv, rhs, y, Mf, aT, res, True)
                for r in range(m):
                    c0 = kind[r]
                    if c0 >= 0:
                        t[c0] = xs[r]
                    elif c0 == _KTAU:
                        tau = xs[r]
                for j in range(n):
                    if st[j] == _TIED:
                        t[j] = tau
                    to[j] = t[j] * s_t
                ok, _ = check_tensions(S, w, lo, hi, to, p, pb, m, n, s_t, tol)
                st_p = UNVERIFIED
                # dual bound of the full LP: y.b + sum_j min(d_j lb_j, d_j ub_j) over t and tau
                sum_u = 0.0
                for j in range(n):
                    s = 0.0
                    for k in range(m):
                        s += At[j, k] * y[k]
                    g[j] = s
                    if st[j] == _TIED:
                        sum_u -= s
                primal = -np.inf
                for j in range(n):
                    primal = max(primal, to[j] * inv_t)
                dual_obj = 0.0
                scale = 0.0
                for k in range(m):
                    dual_obj += b[k] * y[k]
                    scale += abs(b[k] * y[k])
                dinf = 0.0
                u_sum = 0.0
                for j in range(n):
                    if st[j] == _TIED:
                        u = min(-g[j], 0.0)
                    elif st[j] == _PIN:
                        u = min(-sum_u - 1.0, 0.0)
                    else:
                        u = 0.0
                    u_sum += u
                    dj = -g[j] - u
                    if dj >= 0.0 or ub[j] == np.inf:
                        if dj < 0.0:
                            dinf = max(dinf, -dj)
                        bnd = lb[j]
                    else:
                        bnd = ub[j]
                    dual_obj += dj * bnd
                    scale += abs(dj * bnd)
                dtc = 1.0 + u_sum
                if dtc >= 0.0 or tau_hi == np.inf:
                    if dtc < 0.0:
                        dinf = max(dinf, -dtc)
                    bnd = tau_lo
                else:
                    bnd = tau_hi
                dual_obj += dtc * bnd
                scale += abs(dtc * bnd) + abs(primal) + max(abs(tau_lo), abs(primal) if
                                                             tau_hi == np.inf else abs(tau_hi))
                gap = abs(primal - dual_obj)
                gap = gap / scale if scale > 0.0 else gap
                if ok and gap <= tol and dinf <= tol:
                    st_p = OPTIMAL
                    ce = gap
                    ob = -np.inf
                    for j in range(n):
                        ob = max(ob, to[j])
                    for k in range(m):
                        lam[k] = y[k] * inv_s
                    break
        elif out == 1:
            # the phase-1 duals, from the updated inverse, then refined on a fresh basis
            for attempt in range(2):
                if attempt == 1:
                    for r in range(m):
                        rhs[r] = 1.0 if kind[r] <= -2 else 0.0
                    _refined_solve(At, sgn, kind, st, Minv, rhs, y, Mf, aT, res, True)
                for k in range(m):
                    z[k] = y[k]
                rel = farkas_margin(S, w, lo, hi, z, p, pb, m, n, tol)
                if rel > FARKAS_EPS:
                    st_p = INFEASIBLE
                    ce = rel
                    break
        store(p, st_p, ob, ce, npiv, to, lam, z, m, n, T_out, status, obj, dual, its, cert,
              farkas)


def solve_linf(S: ArrayLike, w: ArrayLike, lo: ArrayLike, hi: ArrayLike, *,
               tol: float = DEFAULT_TOL) -> KernelResult:
    """Tensions with the smallest largest tension ``max_i t_i`` for a batch of poses, exact.

    Parameters
    ----------
    S : array_like ``(N, m, n)``
        Structure matrices (m = 1..6, any rank) [-, m].
    w : array_like ``(N, m)``
        Required wrenches [N, N m].
    lo, hi : array_like ``(n,)``, ``(1, n)`` or ``(N, n)``
        Tension bounds [N]; ``hi`` may be ``inf``.
    tol : float
        Relative tolerance of the checks (:data:`~.simplex.DEFAULT_TOL`).

    Returns
    -------
    KernelResult
        ``objective = max_i t_i`` [N]; ``dual`` the multipliers of ``S t = w`` (the gradient
        of the optimal largest tension with respect to ``w``); ``certificate`` the relative
        duality gap (OPTIMAL) or the Farkas margin (INFEASIBLE, direction in ``farkas``);
        ``iterations`` the simplex pivots. Statuses ``OPTIMAL``, ``INFEASIBLE``, ``FAILED``,
        ``UNVERIFIED`` (an answer that failed its check; not expected).

    Raises
    ------
    ValueError
        Bad shapes, non-finite ``S``/``w``/``lo``, NaN or ``-inf`` in ``hi``, ``lo > hi``, or
        ``tol`` outside (0, 1e-3].
    """
    tol = _check_tol(tol)
    S_a, w_a, lo_a, hi_a, _ = as_batch(S, w, lo, hi)
    N, m, n = S_a.shape
    args = (S_a, w_a, lo_a, hi_a, tol, max_pivots(m + n, 2 * n + 1))
    return run_kernel(_linf_range, args, N, m, n)
