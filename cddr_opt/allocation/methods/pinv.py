"""The pseudoinverse baseline (10) with ``z = 0``: the unbounded minimum 2-norm tensions.

``S^+ w = S^T (S S^T)^-1 w`` for any wrench dimension ``m``: the closed-form 2x2 inverse on
cable-major chunks for ``m = 2``, a batched SVD otherwise (rank ``m`` required: a pose whose
``S`` has lower rank is outside the statics workspace).
"""

from __future__ import annotations

import numpy as np

from ..problem import AllocationProblem
from ..registry import OptionValue, register_method, warn_ignored
from ..result import MethodOutput
from ..status import BOUNDS_EXCEEDED, FEASIBLE, OUTSIDE

__all__ = ["pinv_chunk", "pinv_tensions", "solve_pinv"]


_CHUNK = 16384  # poses per chunk: the working set of a chunk stays in L2 cache


def pinv_chunk(
    Ux: np.ndarray, Uy: np.ndarray, fx: np.ndarray, fy: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Compute ``S^+ f`` (10) in the cable-major layout.

    ``Ux, Uy`` are the rows ``(n, c)`` of ``S``, ``fx, fy`` the force components ``(c,)``.
    Returns the tensions ``(n, c)`` and ``det(S S^T)`` ``(c,)``.
    """
    a = (Ux * Ux).sum(axis=0)
    b = (Ux * Uy).sum(axis=0)
    c = (Uy * Uy).sum(axis=0)
    det = a * c - b * b
    safe = np.where(det > 0, det, 1.0)
    lam0 = (c * fx - b * fy) / safe
    lam1 = (a * fy - b * fx) / safe
    T = Ux * lam0
    T += Uy * lam1
    return T, det


#: Relative singular-value threshold of "S has full row rank" (``sigma_min / sigma_max``).
RANK_RTOL = 1e-12


def pinv_general(S: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``S^+ w`` for ``(N, m, n)`` structure matrices of any ``m`` (batched SVD).

    Returns the tensions ``(N, n)`` and whether each ``S`` has full row rank ``m``.
    """
    N, m, n = S.shape
    if N == 0:
        return np.zeros((0, n)), np.zeros(0, dtype=bool)
    U, sv, vh = np.linalg.svd(S, full_matrices=False)  # (N, m, k), (N, k), (N, k, n)
    k = sv.shape[1]
    full = (k == m) & (sv[:, -1] > RANK_RTOL * np.maximum(sv[:, 0], 1e-300))
    inv = np.where(sv > RANK_RTOL * np.maximum(sv[:, :1], 1e-300), 1.0 / np.where(sv > 0, sv,
                                                                              1.0), 0.0)
    coef = np.einsum("pik,pi->pk", U, force) * inv
    return np.einsum("pkj,pk->pj", vh, coef), full


def pinv_tensions(
    S: np.ndarray, force: np.ndarray, chunk: int = _CHUNK
) -> tuple[np.ndarray, np.ndarray]:
    """Compute ``S^+ f = S^T (S S^T)^-1 f`` (10) and ``det(S S^T)`` for planar poses.

    ``S`` is a batch ``(N, 2, n)``.

    Uses the closed-form 2x2 inverse on cable-major chunks of ``chunk`` poses, so each chunk is
    a few contiguous array operations.
    """
    N, n = S.shape[0], S.shape[2]
    T = np.empty((N, n))
    det = np.empty(N)
    for s in range(0, N, chunk):
        e = min(s + chunk, N)
        U = np.ascontiguousarray(S[s:e].transpose(1, 2, 0))  # (2, n, c)
        Tc, det[s:e] = pinv_chunk(U[0], U[1], force[s:e, 0], force[s:e, 1])
        T[s:e] = Tc.T
    return T, det


@register_method(
    "pinv",
    description="Pseudoinverse S^+ f (10) with z = 0: minimum 2-norm, bounds not enforced; "
    "feasible only where it already respects them (the baseline).",
    backends=("numpy",),
    default_backend="numpy",
    optimal=False,
    normalise=True,
)
def solve_pinv(problem: AllocationProblem, **options: OptionValue) -> MethodOutput:
    """Baseline: feasible where ``S^+ f`` happens to satisfy the bounds, else bounds exceeded.

    Parameters
    ----------
    problem : AllocationProblem
        The batch (any ``m``).
    **options
        None (an unknown option is a TypeError).

    Returns
    -------
    MethodOutput
        Status ``outside statics workspace`` where ``S`` has rank < m.

    ``bounds exceeded`` says only that the pseudoinverse answer breaks a bound; whether other
    tensions exist is not checked here (that would cost more than the method): use ``lp`` or
    :func:`cddr_opt.allocation.feasibility.feasible` for the exact answer.

    The raw (possibly negative) tensions are kept in ``extras["raw_tensions"]``.
    """
    warn_ignored(options, "pinv")
    if problem.dof == 2:
        raw, det = pinv_tensions(problem.S, problem.force)
        rank2 = det > 1e-24
    else:
        raw, rank2 = pinv_general(problem.S, problem.force)
    # rounding slack relative to the pose's force scale (S t = f is homogeneous in (f, t))
    lo, hi = problem.bounds.lo, problem.bounds.hi  # (1, n) shared or (N, n): they broadcast
    bmax = np.where(np.isfinite(hi), hi, lo).max(axis=1)
    slack = (1e-12 * np.maximum(np.abs(problem.force).max(axis=1), bmax))[:, None]
    inside = ((raw >= lo - slack) & (raw <= hi + slack)).all(axis=1)
    status = np.where(inside, FEASIBLE, BOUNDS_EXCEEDED).astype(np.int8)
    status[~rank2] = OUTSIDE
    T = np.clip(raw, lo, hi)  # only rounding-level moves on feasible rows
    obj = np.einsum("pj,pj->p", T, T)
    return MethodOutput(T, status, obj, "numpy", {"raw_tensions": raw}, objective_power=2,
                        extras_power={"raw_tensions": 1})
