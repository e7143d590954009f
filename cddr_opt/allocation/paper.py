"""The paper's tension methods (section 4.2): the null-space method and the cable-pair method.

* One degree of redundancy (``n = 3``), section 4.2.1: ``T = S^+ F_R + alpha N`` (11) with the
  kernel vector ``N`` (12). Inside the statics workspace all ``n_i`` share a sign; with ``N``
  made positive, every tension grows with ``alpha``, so the ``alpha`` that brings the smallest
  tension (relative to its bound) down to ``t_min`` is the smallest tension vector of the whole
  solution line: it minimises every component at once, hence also the 1-norm. If that vector
  exceeds ``t_max`` nothing on the line can satisfy the bounds, and the pose is *infeasible*.
* Two or more degrees of redundancy (the 4-cable robot), section 4.2.2: choose two active
  cables, set the others to ``t_min``, move their known pull to the right-hand side of (9b) and
  solve the reduced 2x2 system.

How the cable pair is chosen. Write ``t = t_min + s`` with ``s >= 0``; the active pair must
produce the shifted force ``g = f - S t_min`` with non-negative ``s``. The pull directions
``u_i = -L_hat_i`` (the columns of ``S``) are sorted by angle; the pair is the two angularly
neighbouring directions on either side of ``g``: the cables most nearly aligned with the force
*that can produce it with non-negative tensions* (two directions both on one side of ``g``, even
if nearer in angle, would need a negative tension). This is the paper's "two cables that align
most nearly with the Cartesian force direction", made precise.

Why it equals the minimum 1-norm LP (for ``t_max = inf``): the LP dual is
``max g . lambda`` s.t. ``u_i . lambda <= 1``, whose feasible set is the polar of the convex hull
of the unit vectors ``u_i``. All ``u_i`` lie on the unit circle, so every pair of angular
neighbours is an edge of that hull and its polar vertex is dual feasible whenever the origin is
inside the hull (the statics workspace). The bracketing pair is primal feasible by construction,
so it is optimal. ``tests/test_paper.py`` checks this against HiGHS on the paper's circle task.
"""

from __future__ import annotations

import numpy as np

from .core import (
    BOUNDS_EXCEEDED,
    FEASIBLE,
    INFEASIBLE,
    OUTSIDE,
    AllocationProblem,
    MethodOutput,
    register_method,
    warn_ignored,
)
from .pinv import pinv_tensions

__all__ = ["bracketing_pair", "null_space_tensions", "pair_tensions", "solve_paper"]

_TWO_PI = 2.0 * np.pi


def _kernel_vector_3(S: np.ndarray) -> np.ndarray:
    """``n_i = (-1)^(i+1) |S_i|`` (12) for a batch of ``2 x 3`` structure matrices."""
    def det(a: int, b: int) -> np.ndarray:
        return S[:, 0, a] * S[:, 1, b] - S[:, 0, b] * S[:, 1, a]

    return np.stack([det(1, 2), -det(0, 2), det(0, 1)], axis=1)


def null_space_tensions(
    problem: AllocationProblem, tol: float = 1e-12
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Section 4.2.1 for a batch of 3-cable poses: tensions and integer status codes."""
    S, f = problem.S, problem.force
    tp, _ = pinv_tensions(S, f)  # particular solution S^+ F_R of (11)
    N = _kernel_vector_3(S)
    sign = np.sign(N[:, :1])
    Np = N * np.where(sign == 0, 1.0, sign)
    inside = np.all(Np > tol, axis=1)  # kernel-sign test (11)-(12)
    Ns = np.where(inside[:, None], Np, 1.0)
    alpha = ((problem.t_min - tp) / Ns).max(axis=1)
    T = tp + alpha[:, None] * Ns
    # the component that set alpha is exactly t_min up to rounding: snap it
    T = np.maximum(T, problem.t_min)
    over = np.any(T > problem.t_max, axis=1)
    status = np.full(T.shape[0], FEASIBLE, dtype=np.int8)
    status[over] = INFEASIBLE
    status[~inside] = OUTSIDE
    return T, status, {"alpha": alpha, "kernel_vector": N}


def bracketing_pair(S: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The angular neighbours ``(j, k)`` of direction ``g`` among the columns of ``S``.

    ``j`` is the nearest pull direction clockwise of ``g`` (or on it), ``k`` the nearest
    counterclockwise. Returns ``(j, k, span)`` where ``span`` is the counterclockwise angle from
    ``u_j`` to ``u_k`` [rad]; ``g`` is in the cone of the pair iff ``span <= pi``.
    """
    ang = np.arctan2(S[:, 1], S[:, 0])  # (N, n)
    ga = np.arctan2(g[:, 1], g[:, 0])[:, None]
    ccw = np.mod(ang - ga, _TWO_PI)  # offset counterclockwise from g
    cw = np.mod(ga - ang, _TWO_PI)  # offset clockwise from g
    j = np.argmin(cw, axis=1)
    k = np.argmin(np.where(np.arange(S.shape[2]) == j[:, None], np.inf, ccw), axis=1)
    rows = np.arange(S.shape[0])
    span = cw[rows, j] + ccw[rows, k]
    return j, k, span


def pair_tensions(problem: AllocationProblem) -> tuple[np.ndarray, np.ndarray, dict]:
    """Section 4.2.2 for a batch: the cable-pair method with the others at ``t_min``."""
    S, tmin = problem.S, problem.t_min
    N = S.shape[0]
    rows = np.arange(N)
    g = problem.force - np.einsum("pij,pj->pi", S, tmin)
    j, k, span = bracketing_pair(S, g)
    a, b = S[rows, :, j], S[rows, :, k]  # (N, 2) columns of the reduced system
    det = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    safe = np.where(np.abs(det) > 1e-14, det, 1.0)
    sj = (g[:, 0] * b[:, 1] - g[:, 1] * b[:, 0]) / safe  # Cramer's rule
    sk = (a[:, 0] * g[:, 1] - a[:, 1] * g[:, 0]) / safe
    zero_g = np.hypot(g[:, 0], g[:, 1]) <= 1e-15
    # collinear pair (span == pi or 0): g lies along u_j, carried by cable j alone
    along = np.abs(det) <= 1e-14
    gn = np.hypot(g[:, 0], g[:, 1])
    sj = np.where(along, gn * (np.einsum("pi,pi->p", a, g) > 0), sj)
    sk = np.where(along, 0.0, sk)
    sj = np.where(zero_g, 0.0, sj)
    sk = np.where(zero_g, 0.0, sk)
    T = tmin.copy()
    T[rows, j] += np.maximum(sj, 0.0)
    T[rows, k] += np.maximum(sk, 0.0)
    cone_ok = (span <= np.pi + 1e-12) | zero_g
    status = np.full(N, FEASIBLE, dtype=np.int8)
    status[np.any(T > problem.t_max, axis=1)] = BOUNDS_EXCEEDED
    status[~cone_ok] = INFEASIBLE
    return T, status, {"pair": np.stack([j, k], axis=1)}


@register_method(
    "paper",
    description="Williams & Gallina 2001, section 4.2: null-space method (11)-(12) for 3 "
    "cables; cable-pair method for 4+ cables (two bracketing cables active, the rest at t_min).",
    backends=("numpy",),
    default_backend="numpy",
    optimal=False,
)
def solve_paper(problem: AllocationProblem, variant: str | None = None, **options) -> MethodOutput:
    """The paper's method, vectorised over the batch.

    Parameters
    ----------
    variant
        ``"null-space"`` (section 4.2.1, 3 cables only) or ``"pair"`` (section 4.2.2, any
        ``n >= 2``). Default: null-space for 3 cables, pair otherwise.

    Statuses: ``outside statics workspace`` where the kernel-sign test fails (null-space);
    ``infeasible`` where no tensions on the solution line respect ``t_max`` (null-space) or the
    force is outside the cone of the cables (pair); ``bounds exceeded`` where the pair's answer
    breaks ``t_max`` (other allocations may still exist: try ``"lp"``).
    """
    warn_ignored(options, "paper")
    n = problem.n_cables
    if variant is None:
        variant = "null-space" if n == 3 else "pair"
    if variant == "null-space":
        if n != 3:
            raise ValueError(f"the null-space variant (11)-(12) needs 3 cables, got {n}")
        T, status, extras = null_space_tensions(problem)
    elif variant == "pair":
        T, status, extras = pair_tensions(problem)
    else:
        raise ValueError(f"unknown paper variant {variant!r}; use 'null-space' or 'pair'")
    extras["variant"] = variant
    return MethodOutput(T, status, np.abs(T).sum(axis=1), "numpy", extras)
