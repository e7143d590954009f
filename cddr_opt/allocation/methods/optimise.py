"""Optimisation-based allocation: ``qp``, ``lp``, ``linf`` and ``cvxpy``.

Each method accepts ``solver=``: ``"batch"`` (the default: the compiled exact kernels of
:mod:`cddr_opt.allocation.kernels`, one per algorithm for any ``m``, a single pose being a
batch of one) or a per-pose backend:

* ``qp``: every installed qpsolvers backend (``"osqp"``, ``"clarabel"``, ``"daqp"``, ``"proxqp"``,
  ``"quadprog"``, ``"highs"``, ``"scs"``, ...) and ``"cvxpy"``;
* ``lp`` and ``linf``: ``"highs"`` (highspy's simplex) and ``"cvxpy"`` (Clarabel);
* ``cvxpy``: any solver cvxpy has installed (``solver=``, default Clarabel).

Per-pose backends loop over the poses in Python: they are the references and the baselines
that the batch kernels are measured against, not the fast path. Their tolerances are set tight
(:data:`TIGHT_QP_OPTIONS`) so every backend agrees with the exact optimum to about 1e-6 N or
better; user options override them. A backend that reports no solution is classified with the
exact feasibility test: ``infeasible`` if no tensions exist, ``solver failed`` otherwise. The
rare poses a batch kernel cannot certify (``solver failed``/``verification failed``) are
re-solved by :data:`RETRY_BACKEND` (counted in ``extras["retried"]``).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..._highs import new_highs
from ..feasibility import compiled_kernel, exact_feasible
from ..kernels import KernelResult
from ..problem import AllocationProblem
from ..registry import OptionValue, backend_installed, register_method, warn_ignored
from ..result import MethodOutput
from ..status import FAILED, INFEASIBLE, OPTIMAL, UNBOUNDED, UNVERIFIED

__all__ = [
    "QP_BACKENDS",
    "TIGHT_QP_OPTIONS",
    "exact_feasible",
    "solve_cvxpy",
    "solve_linf",
    "solve_lp",
    "solve_qp",
]

#: Tolerances of each qpsolvers backend, chosen so that answers match the exact optimum.
TIGHT_QP_OPTIONS: dict[str, dict[str, Any]] = {
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 200000},
    "clarabel": {"tol_gap_abs": 1e-11, "tol_gap_rel": 1e-11, "tol_feas": 1e-11},
    "daqp": {"primal_tol": 1e-10, "dual_tol": 1e-10},
    "proxqp": {"eps_abs": 1e-11, "eps_rel": 0.0, "max_iter": 1000},
    "quadprog": {},
    "highs": {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    "scs": {"eps_abs": 1e-11, "eps_rel": 1e-11, "max_iters": 200000},
    "piqp": {"eps_abs": 1e-11, "eps_rel": 1e-11},
    "ecos": {"abstol": 1e-11, "reltol": 1e-11, "feastol": 1e-11},
    "cvxopt": {"abstol": 1e-11, "reltol": 1e-11, "feastol": 1e-11},
    "qpalm": {"eps_abs": 1e-11, "eps_rel": 1e-11},
    "qpoases": {},
    "gurobi": {},
    "mosek": {},
}
QP_BACKENDS: tuple[str, ...] = ("batch", *TIGHT_QP_OPTIONS, "cvxpy")
#: The per-pose backend that re-solves the poses a batch kernel could not certify.
RETRY_BACKEND = {"qp": "clarabel", "lp": "highs", "linf": "highs"}
LP_BACKENDS: tuple[str, ...] = ("batch", "highs", "cvxpy")

_INSTALL_HINT = {
    "cvxpy": "pip install cvxpy clarabel",
    "highs": "pip install highspy",
    "proxqp": "pip install proxsuite",
}


def _check_backend(name: object, valid: tuple[str, ...], method: str) -> str:
    if not isinstance(name, str) or name not in valid:
        raise ValueError(
            f"unknown solver {name!r} for method {method!r}; valid: {', '.join(valid)}"
        )
    if name == "batch":
        return name
    installed = backend_installed(name)
    if installed and name in TIGHT_QP_OPTIONS and method == "qp":
        import qpsolvers

        installed = name in qpsolvers.available_solvers
    if not installed:
        hint = _INSTALL_HINT.get(name, f"pip install qpsolvers[{name}]")
        raise ValueError(f"solver {name!r} is not installed ({hint})")
    return name


def _kernel(name: str) -> Callable[..., KernelResult] | None:
    """Return the compiled batch kernel of method ``name``, or None where none serves it.

    ``name`` is ``"qp"``, ``"lp"``, ``"linf"`` or ``"margin"``
    (:data:`~cddr_opt.allocation.feasibility.COMPILED_KERNELS`). A kernel found is
    remembered (its module's import is looked up once, not ~3 us on every call).
    """
    kernel = _KERNELS.get(name)
    if kernel is None:
        kernel = compiled_kernel(name)
        if kernel is not None:
            _KERNELS[name] = kernel
    return kernel


_KERNELS: dict[str, Callable[..., KernelResult]] = {}


def batch_available(method: str, m: int) -> bool:
    """Whether ``solver="batch"`` serves method ``method`` for wrench dimension ``m``."""
    return 1 <= m <= 6 and _kernel(method) is not None


def _default_solver(solver: str | None, method: str, m: int) -> str:
    if solver is None:
        return "batch"
    if solver == "batch" and not batch_available(method, m):
        raise ValueError(
            f"the compiled batch kernel of method {method!r} is not available (numba missing?); "
            f"use a per-pose backend such as solver={RETRY_BACKEND[method]!r}"
        )
    return solver


def _constant(value: float, N: int, n: int) -> np.ndarray:
    """Return the read-only ``(N, n)`` broadcast of ``value``: an option's default field.

    Remembered by ``(value, N, n)`` (at most 64; ``np.broadcast_to`` costs ~4 us a call).
    """
    key = (value, N, n)
    arr = _CONSTANTS.get(key)
    if arr is None:
        if len(_CONSTANTS) >= 64:
            _CONSTANTS.clear()
        arr = _CONSTANTS[key] = np.broadcast_to(np.asarray(value, dtype=float), (N, n))
    return arr


_CONSTANTS: dict[tuple[float, int, int], np.ndarray] = {}


def _classify_failures(problem: AllocationProblem, status: np.ndarray) -> None:
    """Turn ``FAILED`` into ``INFEASIBLE`` where the exact test says no tensions exist."""
    if status.shape[0] == 1 and status[0] != FAILED:  # one pose: its code, no mask
        return
    failed = status == FAILED
    if np.any(failed):
        feas = exact_feasible(problem.subset(failed))
        idx = np.flatnonzero(failed)
        status[idx[~feas]] = INFEASIBLE


def _per_pose_loop(
    problem: AllocationProblem, solve_one: Callable[[int], np.ndarray | None]
) -> tuple[np.ndarray, np.ndarray]:
    N, n = problem.n_poses, problem.n_cables
    T = np.full((N, n), np.nan)
    status = np.full(N, FAILED, dtype=np.int8)
    for p in range(N):
        t = solve_one(p)
        if t is not None and np.all(np.isfinite(t)):
            T[p] = t
            status[p] = OPTIMAL
    _classify_failures(problem, status)
    return T, status


def _weights_and_ref(
    problem: AllocationProblem, weights: object, t_ref: object
) -> tuple[np.ndarray, np.ndarray]:
    N, n = problem.n_poses, problem.n_cables

    def as_field(v: object, default: float, name: str) -> np.ndarray:
        if v is None:  # the default: finite (and positive for the weights)
            return _constant(default, N, n)
        arr = np.asarray(v, dtype=float)
        try:
            arr = np.broadcast_to(arr, (N, n))
        except ValueError:
            raise ValueError(f"{name} must be a scalar, ({n},) or ({N}, {n})") from None
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite")
        return arr

    w = as_field(weights, 1.0, "weights")
    if weights is not None and np.any(w <= 0):
        raise ValueError("weights must be strictly positive")
    return w, as_field(t_ref, 0.0, "t_ref")


# ---------------------------------------------------------------------------- qp
def _batch(method: str, problem: AllocationProblem, **kw: OptionValue) -> KernelResult:
    """Run the compiled batch kernel of ``method`` on a unit-scale problem (any ``m``)."""
    kernel = _kernel(method)
    if kernel is None:  # pragma: no cover - numba is a dependency
        raise ValueError(f"the compiled batch kernel of method {method!r} is not available")
    if "lam0" in kw:  # the compiled kernel's name of the warm-start dual
        kw["dual0"] = kw.pop("lam0")
    return kernel(problem.S, np.ascontiguousarray(problem.force), problem.bounds.lo,
                  problem.bounds.hi, **{k: v for k, v in kw.items() if v is not None})


def _retry(method: str, problem: AllocationProblem, sol: KernelResult,
           options: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Re-solve the poses the batch left ``solver failed`` or ``verification failed``.

    They are solved again by :data:`RETRY_BACKEND` (a safety net: ``extras["retried"]`` counts
    them); returns the batch answer with those poses replaced.
    """
    T, status, obj = sol.tensions, sol.status, sol.objective
    if status.shape[0] == 1 and status[0] != FAILED and status[0] != UNVERIFIED:
        return T, status, obj, 0  # one certified pose: its code, no masks
    bad = (status == FAILED) | (status == UNVERIFIED)
    backend = RETRY_BACKEND[method]
    if not bad.any() or not backend_installed(backend):
        return T, status, obj, 0
    T, status, obj = T.copy(), status.copy(), obj.copy()
    solve = {"qp": solve_qp, "lp": solve_lp, "linf": solve_linf}[method]
    N = problem.n_poses
    sub = {k: (np.asarray(v)[bad] if np.ndim(v) == 2 and np.shape(v)[0] == N else v)
           for k, v in options.items()}
    out = solve(problem.subset(bad), solver=backend, **sub)
    T[bad], status[bad], obj[bad] = out.tensions, out.status, out.objective
    return T, status, obj, int(bad.sum())


@register_method(
    "qp",
    description="Minimise ||W (t - t_ref)||^2 subject to S t = w and t_min <= t <= t_max "
    "(exact batch kernel, or any qpsolvers backend / cvxpy per pose).",
    backends=QP_BACKENDS,
    default_backend="batch",
    objective="norm2",
    warm_start=True,
    scaled_options={"t_ref": 1, "lam0": 1},
    normalise=True,
)
def solve_qp(
    problem: AllocationProblem,
    solver: str | None = None,
    weights: ArrayLike | None = None,
    t_ref: ArrayLike | None = None,
    solver_options: dict | None = None,
    **options: OptionValue,
) -> MethodOutput:
    """Bounded weighted minimum 2-norm tensions.

    Parameters
    ----------
    problem : AllocationProblem
        The batch (at unit scale).
    solver : str, optional
        ``"batch"`` (the compiled exact kernel; default), a qpsolvers backend name, or
        ``"cvxpy"``.
    weights : float or array_like, optional
        Positive diagonal of ``W``: scalar, ``(n,)`` or ``(N, n)``. Default 1.
    t_ref : float or array_like, optional
        Reference tensions [N] (e.g. a mid-range value for a stiffer, more central solution).
    solver_options : dict, optional
        Native options passed to the backend, overriding :data:`TIGHT_QP_OPTIONS`.
    **options
        ``lam0`` (``solver="batch"`` only): initial dual ``(m,)`` or ``(N, m)`` (a warm
        start, e.g. the previous pose's ``extras["dual"]``).

    Returns
    -------
    MethodOutput
        Objective ``||W (t - t_ref)||^2`` [N^2]; ``extras["dual"]`` and ``["iterations"]``
        for the batch kernel.
    """
    solver = _default_solver(solver, "qp", problem.dof)
    lam0 = options.pop("lam0", None) if solver == "batch" else None
    warn_ignored(options, "qp")
    solver = _check_backend(solver, QP_BACKENDS, "qp")
    if solver == "batch":  # validates weights and t_ref itself
        sol = _batch("qp", problem, t_ref=t_ref, lam0=lam0,
                     weights=None if weights is None else np.asarray(weights, dtype=float))
        T, status, obj, retried = _retry("qp", problem, sol, {"weights": weights,
                                                              "t_ref": t_ref})
        return MethodOutput(T, status, obj, "batch",
                            {"dual": sol.dual, "iterations": sol.iterations,
                             "retried": retried},
                            objective_power=2, extras_power={"dual": 1})
    w, r = _weights_and_ref(problem, weights, t_ref)
    if solver == "cvxpy":
        T, status, _ = _cvxpy_loop(problem, "sum_squares", w, r, None, solver_options)
    else:
        import qpsolvers

        opts = {**TIGHT_QP_OPTIONS.get(solver, {}), **(solver_options or {})}
        ub_all_inf = bool(np.all(np.isinf(problem.t_max)))
        sparse = solver in qpsolvers.sparse_solvers and solver not in qpsolvers.dense_solvers
        if sparse:
            import scipy.sparse as sp
        if solver == "highs":
            new_highs()  # highspy prints its banner once per process: on the first Highs()

        def one(p: int) -> np.ndarray | None:
            w2 = w[p] ** 2
            P, A = np.diag(2.0 * w2), problem.S[p]
            if sparse:
                P, A = sp.csc_matrix(P), sp.csc_matrix(A)
            qp = qpsolvers.Problem(
                P=P, q=-2.0 * w2 * r[p], A=A, b=problem.force[p],
                lb=problem.t_min[p], ub=None if ub_all_inf else problem.t_max[p],
            )
            try:
                with warnings.catch_warnings():  # status is reported per pose instead
                    warnings.simplefilter("ignore")
                    res = qpsolvers.solve_problem(qp, solver=solver, **opts)
            except Exception:  # a backend error on one pose is that pose's failure
                return None
            return res.x if res.found else None

        T, status = _per_pose_loop(problem, one)
    obj = np.sum((w * (T - r)) ** 2, axis=1)
    return MethodOutput(T, status, obj, solver, objective_power=2)


# ---------------------------------------------------------------------------- lp / linf
def _highs_loop(problem: AllocationProblem, cost: np.ndarray, minmax: bool) -> tuple:
    """Per-pose HiGHS simplex on one model whose coefficients and bounds change per pose.

    ``minmax``: add a variable ``s`` with ``t_i - s <= 0`` and minimise ``s`` (the inf-norm).
    """
    import highspy

    N, n, m = problem.n_poses, problem.n_cables, problem.dof
    inf = highspy.kHighsInf
    h = new_highs()
    h.setOptionValue("primal_feasibility_tolerance", 1e-10)
    h.setOptionValue("dual_feasibility_tolerance", 1e-10)
    nv = n + 1 if minmax else n
    lp = highspy.HighsLp()
    lp.num_col_ = nv
    lp.num_row_ = m + (n if minmax else 0)
    lp.col_cost_ = np.zeros(nv)
    lp.col_lower_ = np.zeros(nv)
    lp.col_upper_ = np.full(nv, inf)
    rows_lo = np.zeros(lp.num_row_)
    rows_hi = np.zeros(lp.num_row_)
    # column-wise dense pattern: column i has rows 0..m-1 (and row m+i for the minmax link)
    starts, index, value = [0], [], []
    for i in range(n):
        index += list(range(m)) + ([m + i] if minmax else [])
        value += [1.0] * m + ([1.0] if minmax else [])
        starts.append(len(index))
    if minmax:
        index += list(range(m, m + n))
        value += [-1.0] * n
        starts.append(len(index))
        rows_lo[m:] = -inf
    lp.row_lower_ = rows_lo
    lp.row_upper_ = rows_hi
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.array(starts, dtype=np.int32)
    lp.a_matrix_.index_ = np.array(index, dtype=np.int32)
    lp.a_matrix_.value_ = np.array(value)
    h.passModel(lp)
    if minmax:
        h.changeColCost(n, 1.0)
    T = np.full((N, n), np.nan)
    status = np.full(N, FAILED, dtype=np.int8)
    idx = np.arange(n, dtype=np.int32)
    rows = np.arange(m, dtype=np.int32)
    ok = highspy.HighsModelStatus.kOptimal
    unb = (highspy.HighsModelStatus.kUnbounded,)
    infeas = (highspy.HighsModelStatus.kInfeasible,)
    for p in range(N):
        S = problem.S[p]
        for k in range(m):
            for i in range(n):
                h.changeCoeff(k, i, S[k, i])
        hi = np.where(np.isfinite(problem.t_max[p]), problem.t_max[p], inf)
        h.changeColsBounds(n, idx, problem.t_min[p], hi)
        if not minmax:
            h.changeColsCost(n, idx, cost[p])
        h.changeRowsBounds(m, rows, problem.force[p], problem.force[p])
        h.run()
        st = h.getModelStatus()
        if st == ok:
            T[p] = np.asarray(h.getSolution().col_value)[:n]
            status[p] = OPTIMAL
        elif st in unb:
            status[p] = UNBOUNDED
        elif st in infeas:
            status[p] = INFEASIBLE
    _classify_failures(problem, status)
    return T, status


def _cost(problem: AllocationProblem, cost: object) -> np.ndarray:
    N, n = problem.n_poses, problem.n_cables
    if cost is None:  # the 1-norm
        return _constant(1.0, N, n)
    c = np.asarray(cost, dtype=float)
    try:
        c = np.broadcast_to(c, (N, n))
    except ValueError:
        raise ValueError(f"cost must be a scalar, ({n},) or ({N}, {n})") from None
    if not np.all(np.isfinite(c)):
        raise ValueError("cost must be finite")
    return c


@register_method(
    "lp",
    description="Minimise c^T t (default the 1-norm, the paper's energy proxy) subject to "
    "S t = f and the bounds (exact batch kernel, HiGHS or cvxpy per pose).",
    backends=LP_BACKENDS,
    default_backend="batch",
    objective="norm1",
    normalise=True,
)
def solve_lp(
    problem: AllocationProblem,
    solver: str | None = None,
    cost: ArrayLike | None = None,
    solver_options: dict | None = None,
    **options: OptionValue,
) -> MethodOutput:
    """Bounded minimum-cost tensions.

    Parameters
    ----------
    problem : AllocationProblem
        The batch (at unit scale).
    solver : str, optional
        ``"batch"`` (the compiled exact kernel; default), ``"highs"`` or ``"cvxpy"``.
    cost : float or array_like, optional
        ``c`` (scalar, ``(n,)`` or ``(N, n)``); default 1 (the 1-norm).
    solver_options : dict, optional
        Native options of the cvxpy backend.
    **options
        None (an unknown option is a TypeError).

    Returns
    -------
    MethodOutput
        Objective ``c^T t`` [N]; ``extras["dual"]`` for the batch kernel.
    """
    warn_ignored(options, "lp")
    solver = _check_backend(_default_solver(solver, "lp", problem.dof), LP_BACKENDS, "lp")
    c = _cost(problem, cost)
    if solver == "batch":
        sol = _batch("lp", problem, cost=c)
        T, status, obj, retried = _retry("lp", problem, sol, {"cost": cost})
        return MethodOutput(T, status, obj, "batch", {"dual": sol.dual, "retried": retried},
                            objective_power=1, extras_power={"dual": 0})
    if solver == "highs":
        T, status = _highs_loop(problem, c, minmax=False)
    else:
        T, status, _ = _cvxpy_loop(problem, "linear", None, None, c, solver_options)
    return MethodOutput(T, status, np.sum(c * T, axis=1), solver, objective_power=1)


@register_method(
    "linf",
    description="Minimise the largest tension max_i t_i subject to S t = f and the bounds.",
    backends=LP_BACKENDS,
    default_backend="batch",
    objective="linf",
    normalise=True,
)
def solve_linf(
    problem: AllocationProblem, solver: str | None = None, solver_options: dict | None = None,
    **options: OptionValue,
) -> MethodOutput:
    """Minimum infinity-norm tensions (the most even load on the winches).

    The optimum is often not unique (only the largest tension is fixed); the batch kernel and
    the backends may return different optimal tensions with the same objective.

    Parameters
    ----------
    problem : AllocationProblem
        The batch (at unit scale).
    solver : str, optional
        ``"batch"`` (the compiled exact kernel; default), ``"highs"`` or ``"cvxpy"``.
    solver_options : dict, optional
        Native options of the cvxpy backend.
    **options
        None (an unknown option is a TypeError).

    Returns
    -------
    MethodOutput
        Objective ``max_i t_i`` [N].
    """
    warn_ignored(options, "linf")
    solver = _check_backend(_default_solver(solver, "linf", problem.dof), LP_BACKENDS, "linf")
    if solver == "batch":
        sol = _batch("linf", problem)
        T, status, obj, retried = _retry("linf", problem, sol, {})
        return MethodOutput(T, status, obj, "batch", {"dual": sol.dual, "retried": retried},
                            objective_power=1, extras_power={"dual": 0})
    if solver == "highs":
        T, status = _highs_loop(problem, np.zeros((problem.n_poses, problem.n_cables)), True)
    else:
        T, status, _ = _cvxpy_loop(problem, "max", None, None, None, solver_options)
    return MethodOutput(T, status, np.max(T, axis=1), solver, objective_power=1)


# ---------------------------------------------------------------------------- cvxpy
#: Tight Clarabel settings for the cvxpy loop.
CVXPY_CLARABEL_OPTIONS = {"tol_gap_abs": 1e-11, "tol_gap_rel": 1e-11, "tol_feas": 1e-11}


def _cvxpy_loop(
    problem: AllocationProblem,
    kind: str | Callable,
    w: np.ndarray | None,
    r: np.ndarray | None,
    c: np.ndarray | None,
    solver_options: dict | None,
    cvxpy_solver: str = "CLARABEL",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Build one parametrized cvxpy problem and re-solve it for every pose."""
    import cvxpy as cp

    N, n = problem.n_poses, problem.n_cables
    t = cp.Variable(n, name="t")
    S = cp.Parameter((problem.dof, n), name="S")
    f = cp.Parameter(problem.dof, name="f")
    lo = cp.Parameter(n, name="t_min")
    finite_hi = np.isfinite(problem.t_max)
    has_hi = bool(np.any(finite_hi))
    # upper bounds only on cables whose t_max is finite: mask * t <= mask * t_max (DPP), so
    # an unbounded objective stays unbounded instead of stopping at a finite stand-in
    hi = cp.Parameter(n, name="t_max") if has_hi else None
    mask = cp.Parameter(n, nonneg=True, name="finite_t_max") if has_hi else None
    cons = [S @ t == f, t >= lo]
    if has_hi:
        cons.append(cp.multiply(mask, t) <= hi)
    params: dict[str, Any] = {}
    if kind == "sum_squares":
        # W (t - r) = W t - (W r): two parameters that never multiply each other (DPP)
        wp, wrp = cp.Parameter(n, nonneg=True), cp.Parameter(n)
        objective = cp.sum_squares(cp.multiply(wp, t) - wrp)
        params = {"w": wp, "wr": wrp}
    elif kind == "linear":
        cpar = cp.Parameter(n)
        objective = cpar @ t
        params = {"c": cpar}
    elif kind == "max":
        objective = cp.max(t)
    elif callable(kind):
        objective = kind(t)
        if not isinstance(objective, cp.Expression):
            raise TypeError("the cvxpy objective callable must return a cvxpy expression of t")
    else:  # pragma: no cover - internal
        raise ValueError(kind)
    prob = cp.Problem(cp.Minimize(objective), cons)
    if not prob.is_dcp():
        raise ValueError("the cvxpy objective is not convex (DCP) in the tensions")
    opts = dict(CVXPY_CLARABEL_OPTIONS) if cvxpy_solver.upper() == "CLARABEL" else {}
    opts.update(solver_options or {})
    T = np.full((N, n), np.nan)
    status = np.full(N, FAILED, dtype=np.int8)
    objs = np.full(N, np.nan)
    for p in range(N):
        S.value = problem.S[p]
        f.value = problem.force[p]
        lo.value = problem.t_min[p]
        if hi is not None and mask is not None:
            hi.value = np.where(finite_hi[p], problem.t_max[p], 0.0)
            mask.value = finite_hi[p].astype(float)
        if w is not None and r is not None and "w" in params:
            params["w"].value = w[p]
            params["wr"].value = w[p] * r[p]
        if c is not None and "c" in params:
            params["c"].value = c[p]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prob.solve(solver=cvxpy_solver, **opts)
        except cp.error.SolverError:
            continue
        if prob.status == cp.OPTIMAL and t.value is not None:
            T[p] = t.value
            status[p] = OPTIMAL
            objs[p] = prob.value
        elif prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            status[p] = INFEASIBLE
        elif prob.status in (cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
            status[p] = UNBOUNDED
    _classify_failures(problem, status)
    return T, status, objs


@register_method(
    "cvxpy",
    description="Any convex objective written in cvxpy over the tension variable, with S t = f "
    "and the bounds; one parametrized problem re-solved per pose.",
    backends=("cvxpy",),
    default_backend="cvxpy",
)
def solve_cvxpy(
    problem: AllocationProblem,
    objective: Callable | None = None,
    solver: str = "CLARABEL",
    solver_options: dict | None = None,
    **options: OptionValue,
) -> MethodOutput:
    """Allocation with a user-written convex objective.

    Parameters
    ----------
    objective
        ``objective(t) -> cvxpy expression`` with ``t`` the ``cvxpy.Variable(n)`` of tensions,
        e.g. ``lambda t: cp.sum_squares(t) + 0.1 * cp.norm1(t)``. Default: ``cp.sum_squares``.
        It must not create parameters of its own; constants are fine.
    solver
        A solver cvxpy has installed (``cvxpy.installed_solvers()``; default Clarabel with
        tight tolerances).
    solver_options
        Native options for that solver.
    """
    warn_ignored(options, "cvxpy")
    if not backend_installed("cvxpy"):
        raise ValueError("method 'cvxpy' needs cvxpy (pip install cvxpy clarabel)")
    import cvxpy as cp

    if objective is None:
        objective = cp.sum_squares
    if not callable(objective):
        raise TypeError("objective must be a callable t -> cvxpy expression")
    if not isinstance(solver, str) or solver.upper() not in cp.installed_solvers():
        raise ValueError(f"unknown or missing cvxpy solver {solver!r}; installed: "
                         f"{', '.join(cp.installed_solvers())}")
    T, status, objs = _cvxpy_loop(problem, objective, None, None, None, solver_options,
                                  cvxpy_solver=solver.upper())
    return MethodOutput(T, status, objs, f"cvxpy-{solver.lower()}")
