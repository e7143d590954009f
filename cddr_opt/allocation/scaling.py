"""Unit-scale solving: ``S t = f`` with bounds is homogeneous in ``(f, t_min, t_max, t_ref)``.

The exact batch kernels certify their answers with tolerances that hold a 1 N floor (a backward
error of about 1e-10 N). A micro-newton problem solved as it stands would then be decided to
within the floor rather than to its own scale. The helpers here solve such poses as their
unit-scale twins and scale the answers back, so that every method is scale-invariant (tested
in ``tests/test_allocation.py::test_scale_invariance``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["UNIT_RANGE", "feasible", "force_scale", "run_kernel"]

#: Force scales [N] outside this range are solved normalised to unit scale.
UNIT_RANGE = (1e-3, 1e3)


def force_scale(force: np.ndarray, t_min: np.ndarray, t_max: np.ndarray) -> np.ndarray:
    """``max(|f|_inf, largest finite t_max, largest t_min)`` per pose [N], shape ``(N,)``.

    Bounds shared by every pose (stride-0 views) are reduced once, on their single row.
    """
    from .core import _row_base

    t_min, t_max = _row_base(np.asarray(t_min)), _row_base(np.asarray(t_max))
    finite_hi = np.where(np.isfinite(t_max), t_max, 0.0).max(axis=1)
    fa = np.abs(force)
    bound = np.maximum(finite_hi, t_min.max(axis=1))
    return np.maximum(np.maximum(fa[:, 0], fa[:, 1]), bound)


def feasible(S: np.ndarray, force: np.ndarray, t_min: np.ndarray, t_max: np.ndarray
             ) -> np.ndarray:
    """Scale-free exact feasibility: :func:`cddr_opt.allocation.batch.feasible` at unit scale."""
    from .batch import feasible as exact_feasible

    t_min = np.broadcast_to(t_min, S.shape[:1] + S.shape[2:])
    t_max = np.broadcast_to(t_max, t_min.shape)
    s = force_scale(force, t_min, t_max)
    s = np.where(s > 0, s, 1.0)[:, None]
    return exact_feasible(S, force / s, t_min / s, t_max / s)


def run_kernel(S: np.ndarray, force: np.ndarray, t_min: np.ndarray, t_max: np.ndarray,
               kernel: Callable, obj_power: int, dual_power: int,
               per_pose: dict | None = None, **kw: Any):
    """Call a batch kernel, solving the poses with an extreme force scale at unit scale.

    Parameters
    ----------
    kernel
        ``kernel(S, f, t_min, t_max, **kw) -> BatchSolution``.
    obj_power, dual_power
        How the objective and the dual scale with the force scale (``t -> s t``).
    per_pose
        Inputs that scale with the poses: name -> ``(value or None, power)``, e.g.
        ``{"t_ref": (t_ref, 1)}``; values broadcastable to ``(N, n)`` or ``(N, 2)``.
    kw
        Other kernel inputs; ``(N, ...)`` arrays are subset with the poses.

    Returns
    -------
    tensions, status, objective, dual, iterations
    """
    per_pose = {k: v for k, v in (per_pose or {}).items() if v[0] is not None}
    scale = force_scale(force, t_min, t_max)
    odd = (scale > 0) & ((scale < UNIT_RANGE[0]) | (scale > UNIT_RANGE[1]))
    sol = kernel(S, force, t_min, t_max, **kw, **{k: v for k, (v, _) in per_pose.items()})
    if not np.any(odd):
        return sol.tensions, sol.status, sol.objective, sol.dual, sol.iterations
    N = S.shape[0]
    sc = scale[odd]
    col = sc[:, None]

    def sub(v: Any, power: int = 0) -> Any:
        arr = np.asarray(v, dtype=float)
        if arr.ndim == 2 and arr.shape[0] == N:
            arr = arr[odd]
        return arr / col**power if arr.ndim == 2 and power else arr

    kw_sub = {k: (sub(v) if isinstance(v, np.ndarray) else v) for k, v in kw.items()}
    pp_sub = {k: sub(np.broadcast_to(np.asarray(v, float), (N, np.shape(v)[-1])), p)
              for k, (v, p) in per_pose.items()}
    part = kernel(S[odd], force[odd] / col, t_min[odd] / col, t_max[odd] / col,
                  **kw_sub, **pp_sub)
    T, status, obj = sol.tensions.copy(), sol.status.copy(), sol.objective.copy()
    dual, its = sol.dual.copy(), sol.iterations.copy()
    T[odd] = part.tensions * col
    status[odd] = part.status
    obj[odd] = part.objective * sc**obj_power
    dual[odd] = part.dual * col**dual_power
    its[odd] = part.iterations
    return T, status, obj, dual, its
