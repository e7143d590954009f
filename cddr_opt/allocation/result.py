"""What a method returns, what the user gets, and the check in between.

A method returns a :class:`MethodOutput` (always batched, at the unit scale of the problem it
was given); :func:`finalize` checks it against the problem -- ``S t = w`` and the bounds, at
:data:`DEFAULT_VERIFY_TOL` of the problem's own scale -- and packages it as an
:class:`Allocation`. Nothing is called feasible before that check.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import kernel_array
from .kernels.pose import verify_range
from .problem import AllocationProblem
from .status import _STATUS_NAMES, FAILED, FEASIBLE, OPTIMAL, STATUSES, UNVERIFIED, Status

__all__ = [
    "DEFAULT_VERIFY_TOL",
    "Allocation",
    "MethodOutput",
    "empty_output",
    "finalize",
    "verify_tensions",
]

#: Default relative tolerance of the output check (of ``|w| + sum |t_i| + max finite bound``).
DEFAULT_VERIFY_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class MethodOutput:
    """What a method returns to :func:`~cddr_opt.allocate` (always batched).

    Attributes
    ----------
    tensions : ndarray ``(N, n)``
        [N], NaN where there is no answer.
    status : ndarray ``(N,)`` of int8
        Codes of :class:`~cddr_opt.allocation.status.Status`.
    objective : ndarray ``(N,)``
        The method's objective at its answer (NaN if none).
    backend : str
        The solver that produced it.
    extras : dict
        Anything else worth keeping (duals, iteration counts, chosen cable pairs, ...).
    objective_power : int or None
        How the objective scales when the wrench and bounds are scaled by ``s`` (``s^p``):
        1 for linear costs, 2 for squared norms; None if unknown (the method is then never
        run on a rescaled problem).
    extras_power : mapping of str to int
        The same for the array extras that scale (e.g. ``{"dual": 1}``); others are kept.
    """

    tensions: NDArray[np.float64]
    status: NDArray[np.int8]
    objective: NDArray[np.float64]
    backend: str
    extras: dict = field(default_factory=dict)
    objective_power: int | None = None
    extras_power: Mapping[str, int] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Allocation:
    """Cable tensions for one pose or a batch, with their own checks.

    Attributes
    ----------
    tensions : ndarray
        ``(n,)`` or ``(N, n)`` [N]; NaN rows where no valid answer exists.
    feasible : bool or ndarray of bool
        True where the tensions passed the check ``|S t - w| <= tol`` and the bounds.
    status : Status or ndarray of str
        Why (see :class:`Status`); a batch holds the string values (Python ``str`` in an
        object array: ``status == "optimal"`` compares elementwise).
    objective : float or ndarray
        The method's objective at the answer (NaN where infeasible).
    residual : float or ndarray
        ``|S t - w|_2`` [N] of the returned tensions (NaN where infeasible).
    bound_violation : float or ndarray
        Largest ``max(t_min - t, t - t_max, 0)`` [N] (NaN where infeasible).
    method, backend : str
        Which method and solver produced the answer.
    solve_time : float
        Wall time [s] of the method on the whole batch (geometry excluded).
    extras : dict
        Method-specific data (duals, chosen cables, iteration counts, ...).
    """

    tensions: NDArray[np.float64]
    feasible: bool | NDArray[np.bool_]
    status: Status | NDArray[np.object_]
    objective: float | NDArray[np.float64]
    residual: float | NDArray[np.float64]
    bound_violation: float | NDArray[np.float64]
    method: str
    backend: str
    solve_time: float
    extras: dict = field(default_factory=dict, repr=False)

    @classmethod
    def one_pose(cls, tensions: NDArray[np.float64], feasible: bool, status: Status,
                 objective: float, residual: float, bound_violation: float, method: str,
                 backend: str, solve_time: float, extras: dict) -> Allocation:
        """Build the result of one pose from checked values, without the dataclass ``__init__``.

        The frozen dataclass's ``__init__`` sets its ten fields one ``object.__setattr__`` at a
        time (~2 us, a fifth of a control loop's single-pose call); this writes the instance
        dictionary directly (~0.5 us). The values are those ``__init__`` would take (the single-pose
        path of :func:`~cddr_opt.allocate` passes exactly the types :func:`finalize` does).

        Parameters
        ----------
        tensions : ndarray ``(n,)``
            [N].
        feasible : bool
            Whether the tensions passed the check.
        status : Status
            The pose's status.
        objective, residual, bound_violation : float
            As the fields [N^2 or N, N, N].
        method, backend : str
            The method and solver.
        solve_time : float
            [s].
        extras : dict
            Method-specific data.

        Returns
        -------
        Allocation
        """
        obj = object.__new__(cls)
        d = obj.__dict__  # item by item: ~2x faster than update() with keywords
        d["tensions"] = tensions
        d["feasible"] = feasible
        d["status"] = status
        d["objective"] = objective
        d["residual"] = residual
        d["bound_violation"] = bound_violation
        d["method"] = method
        d["backend"] = backend
        d["solve_time"] = solve_time
        d["extras"] = extras
        return obj

    @property
    def n_poses(self) -> int:
        """Number of poses (1 for a single pose)."""
        return 1 if self.tensions.ndim == 1 else int(self.tensions.shape[0])

    @property
    def norm1(self) -> float | NDArray[np.float64]:
        """``||t||_1`` [N], the paper's energy proxy (section 5)."""
        return np.abs(self.tensions).sum(axis=-1)

    def status_counts(self) -> dict[str, int]:
        """How many poses ended in each status."""
        vals, counts = np.unique(np.atleast_1d(np.asarray(self.status, dtype=str)),
                                 return_counts=True)
        return {str(v): int(c) for v, c in zip(vals, counts, strict=True)}

    def __repr__(self) -> str:
        """One line: method, backend and status (one pose) or the feasible count (a batch)."""
        if self.n_poses == 1 and self.tensions.ndim == 1:
            t = np.array2string(self.tensions, precision=6)
            return (f"Allocation(method={self.method!r}, backend={self.backend!r}, "
                    f"status={str(self.status)!r}, tensions={t})")
        return (f"Allocation(method={self.method!r}, backend={self.backend!r}, "
                f"n_poses={self.n_poses}, feasible={int(np.sum(self.feasible))}/{self.n_poses})")


def verify_tensions(
    problem: AllocationProblem, tensions: ArrayLike, tol: float = DEFAULT_VERIFY_TOL
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Residual ``|S t - w|_2`` [N], bound violation [N], and whether both are within ``tol``.

    Parameters
    ----------
    problem : AllocationProblem
        The batch (at its original scale).
    tensions : array_like ``(N, n)``
        Tensions [N] to check.
    tol : float
        Relative tolerance: the allowed error is ``tol * (|w|_2 + sum_i |t_i| + max finite
        bound)`` [N], with no absolute floor (a micro-newton problem is checked as strictly as
        a kilo-newton one).

    Returns
    -------
    residual, violation : ndarray ``(N,)``
    ok : ndarray ``(N,)`` of bool
        A row with a NaN or infinite tension (or ``sum_i |t_i|`` overflowing) is never ok.

    Notes
    -----
    Each pose is checked by the compiled :func:`~cddr_opt.allocation.kernels.pose.verify_pose`,
    the check the single-pose drivers run too (one implementation).
    """
    T = np.asarray(tensions, dtype=float)
    N, n = problem.n_poses, problem.n_cables
    if T.shape != (N, n):
        raise ValueError(f"tensions must have shape ({N}, {n}), got {T.shape}")
    res, viol = np.empty(N), np.empty(N)
    ok = np.empty(N, dtype=bool)
    lo, hi = problem.bounds._c_rows()
    with np.errstate(invalid="ignore", over="ignore"):  # NaN/inf rows fail the test
        verify_range(kernel_array(problem.S), kernel_array(problem.force), lo, hi,
                     kernel_array(T), float(tol), res, viol, ok)
    return res, viol, ok


def finalize(
    problem: AllocationProblem, out: MethodOutput, method: str, elapsed: float,
    verify_tol: float = DEFAULT_VERIFY_TOL,
) -> Allocation:
    """Check a method's output against ``problem`` and package it as an :class:`Allocation`.

    Poses the method calls optimal or feasible whose tensions fail :func:`verify_tensions`
    become ``verification failed``; every pose without verified tensions gets NaN tensions,
    objective, residual and violation.
    """
    if problem.single:
        return _finalize_one(problem, out, method, elapsed, verify_tol)
    T = np.array(out.tensions, dtype=float, copy=True)
    status = np.array(out.status, dtype=np.int8, copy=True)
    obj = np.array(out.objective, dtype=float, copy=True)
    claimed = (status == OPTIMAL) | (status == FEASIBLE)
    res, viol, ok = verify_tensions(problem, T, verify_tol)
    status[claimed & ~ok] = UNVERIFIED
    feasible = claimed & ok
    drop = ~feasible
    T[drop] = np.nan
    obj[drop] = np.nan
    res[drop] = np.nan
    viol[drop] = np.nan
    return Allocation(T, feasible, _STATUS_NAMES.take(status), obj, res, viol, method,
                      out.backend, elapsed, dict(out.extras))


def _finalize_one(problem: AllocationProblem, out: MethodOutput, method: str, elapsed: float,
                  verify_tol: float) -> Allocation:
    """:func:`finalize` of a single pose: the same checks on Python scalars (no masking).

    The pose's rows go to :func:`verify_tensions`' compiled check directly (it needs no
    ``np.errstate``): about 6 us less a call; a wrong shape still gets its message.
    """
    T = np.array(out.tensions, dtype=float, copy=True)
    code = int(out.status[0])
    if T.shape == (1, problem.n_cables):
        res, viol, ok = np.empty(1), np.empty(1), np.empty(1, dtype=bool)
        lo, hi = problem.bounds._c_rows()
        verify_range(kernel_array(problem.S), kernel_array(problem.force), lo, hi, T,
                     float(verify_tol), res, viol, ok)
    else:
        res, viol, ok = verify_tensions(problem, T, verify_tol)  # raises its message
    claimed = code == OPTIMAL or code == FEASIBLE
    if claimed and not ok[0]:
        code = UNVERIFIED
    feasible = claimed and bool(ok[0])
    if feasible:
        obj, r, v = float(out.objective[0]), float(res[0]), float(viol[0])
    else:
        T[0] = np.nan
        obj = r = v = math.nan
    return Allocation.one_pose(T[0], feasible, STATUSES[code], obj, r, v, method, out.backend,
                               elapsed, dict(out.extras))


def empty_output(problem: AllocationProblem, backend: str, code: int = FAILED) -> MethodOutput:
    """Return an output with no answer anywhere (status ``code``) for methods to fill in."""
    N, n = problem.n_poses, problem.n_cables
    return MethodOutput(np.full((N, n), np.nan), np.full(N, code, dtype=np.int8),
                        np.full(N, np.nan), backend)

