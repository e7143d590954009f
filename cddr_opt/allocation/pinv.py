"""The pseudoinverse baseline (10) with ``z = 0``: the unbounded minimum 2-norm tensions."""

from __future__ import annotations

import numpy as np

from .core import (
    BOUNDS_EXCEEDED,
    FEASIBLE,
    OUTSIDE,
    AllocationProblem,
    MethodOutput,
    register_method,
    warn_ignored,
)

__all__ = ["pinv_tensions", "solve_pinv"]


def pinv_tensions(S: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``S^+ f = S^T (S S^T)^-1 f`` (10) for a batch; also ``det(S S^T)``.

    Uses the closed-form 2x2 inverse so the whole batch is a few array operations.
    """
    a = np.einsum("pj,pj->p", S[:, 0], S[:, 0])
    b = np.einsum("pj,pj->p", S[:, 0], S[:, 1])
    c = np.einsum("pj,pj->p", S[:, 1], S[:, 1])
    det = a * c - b * b
    safe = np.where(det > 0, det, 1.0)
    fx, fy = force[:, 0], force[:, 1]
    lam0 = (c * fx - b * fy) / safe
    lam1 = (a * fy - b * fx) / safe
    T = S[:, 0] * lam0[:, None] + S[:, 1] * lam1[:, None]
    return T, det


@register_method(
    "pinv",
    description="Pseudoinverse S^+ f (10) with z = 0: minimum 2-norm, bounds not enforced; "
    "feasible only where it already respects them (the baseline).",
    backends=("numpy",),
    default_backend="numpy",
    optimal=False,
)
def solve_pinv(problem: AllocationProblem, **options) -> MethodOutput:
    """Baseline: feasible where ``S^+ f`` happens to satisfy the bounds, else bounds exceeded.

    The raw (possibly negative) tensions are kept in ``extras["raw_tensions"]``.
    """
    warn_ignored(options, "pinv")
    raw, det = pinv_tensions(problem.S, problem.force)
    rank2 = det > 1e-24
    inside = np.all((raw >= problem.t_min - 1e-12) & (raw <= problem.t_max + 1e-12), axis=1)
    status = np.where(inside, FEASIBLE, BOUNDS_EXCEEDED).astype(np.int8)
    status[~rank2] = OUTSIDE
    T = np.clip(raw, problem.t_min, problem.t_max)  # only rounding-level moves on feasible rows
    obj = np.einsum("pj,pj->p", T, T)
    return MethodOutput(T, status, obj, "numpy", {"raw_tensions": raw})
