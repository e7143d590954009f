"""Maximum-margin allocation: the tensions farthest from their nearest bound.

``max s`` subject to ``S t = f`` (9) and ``t_min + s <= t <= t_max - s``: the most central
answer in the sense of the infinity norm, which keeps every winch as far as possible from
going slack or saturating (a "safe" distribution; the criterion behind CASPR's optimally-safe
solver, solved here exactly as a linear programme). The optimal margin ``s*`` is itself a
useful per-pose number: ``s* >= 0`` exactly where the pose is feasible, and ``s*`` is the
largest uniform tightening of the bounds the pose tolerates.

The margin is unique but the tensions need not be; among the tensions with the optimal margin
the HiGHS simplex returns a vertex. Requires finite ``t_max`` (with an infinite upper bound the
margin is unbounded inside the statics workspace).
"""

from __future__ import annotations

import numpy as np

from ..._highs import new_highs
from ..problem import AllocationProblem
from ..registry import OptionValue, register_method, warn_ignored
from ..result import MethodOutput
from ..status import FAILED, INFEASIBLE, OPTIMAL
from .optimise import _kernel

__all__ = ["solve_margin"]


@register_method(
    "margin",
    description="Maximise the smallest distance of any tension to its bounds (max s with "
    "t_min + s <= t <= t_max - s, S t = w); exact compiled LP (batch) or per-pose HiGHS; "
    "needs finite t_max.",
    backends=("batch", "highs"),
    default_backend="batch",
    objective="margin",
    needs_finite_tmax=True,
    normalise=True,
)
def solve_margin(
    problem: AllocationProblem, solver: str = "batch", **options: OptionValue
) -> MethodOutput:
    """Maximum-margin tensions, any wrench dimension ``m``.

    Parameters
    ----------
    problem : AllocationProblem
        The batch (finite ``t_max``).
    solver : {"batch", "highs"}
        The compiled exact simplex kernel over the batch (default), or HiGHS per pose.
    **options
        None (an unknown option is a TypeError).

    Returns
    -------
    MethodOutput
        The objective is the margin ``s*`` [N] (also ``extras["margin"]``).

    Raises
    ------
    ValueError
        Some ``t_max`` is infinite.
    """
    warn_ignored(options, "margin")
    if solver not in ("batch", "highs"):
        raise ValueError(f"unknown solver {solver!r} for method 'margin'; valid: batch, highs")
    if not problem.bounded_above:
        raise ValueError("method 'margin' needs a finite t_max for every cable (the margin "
                         "to an infinite bound is unbounded)")
    kernel = _kernel("margin") if solver == "batch" else None
    if kernel is not None:
        sol = kernel(problem.S, np.ascontiguousarray(problem.force), problem.bounds.lo,
                     problem.bounds.hi)
        margin = np.where(sol.status == OPTIMAL, sol.objective, np.nan)
        return MethodOutput(sol.tensions, sol.status, margin, "batch",
                            {"margin": margin, "dual": sol.dual}, objective_power=1,
                            extras_power={"margin": 1, "dual": 0})
    import highspy

    N, n, m = problem.n_poses, problem.n_cables, problem.dof
    inf = highspy.kHighsInf
    h = new_highs()
    h.setOptionValue("primal_feasibility_tolerance", 1e-10)
    h.setOptionValue("dual_feasibility_tolerance", 1e-10)
    # variables (t_1..t_n, s); rows: S t = w (m), t_i - s >= t_min_i (n), t_i + s <= t_max_i (n)
    lp = highspy.HighsLp()
    lp.num_col_ = n + 1
    lp.num_row_ = m + 2 * n
    lp.col_cost_ = np.r_[np.zeros(n), -1.0]  # maximise s
    lp.col_lower_ = np.r_[np.full(n, -inf), -inf]
    lp.col_upper_ = np.full(n + 1, inf)
    starts, index, value = [0], [], []
    for i in range(n):
        index += [*range(m), m + i, m + n + i]
        value += [1.0] * (m + 2)
        starts.append(len(index))
    index += list(range(m, m + n)) + list(range(m + n, m + 2 * n))
    value += [-1.0] * n + [1.0] * n
    starts.append(len(index))
    lp.row_lower_ = np.zeros(m + 2 * n)
    lp.row_upper_ = np.zeros(m + 2 * n)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.array(starts, dtype=np.int32)
    lp.a_matrix_.index_ = np.array(index, dtype=np.int32)
    lp.a_matrix_.value_ = np.array(value)
    h.passModel(lp)
    rows_lo = np.arange(m, m + n, dtype=np.int32)
    rows_hi = np.arange(m + n, m + 2 * n, dtype=np.int32)
    eq = np.arange(m, dtype=np.int32)
    T = np.full((N, n), np.nan)
    margin = np.full(N, np.nan)
    status = np.full(N, FAILED, dtype=np.int8)
    ok = highspy.HighsModelStatus.kOptimal
    for p in range(N):
        S = problem.S[p]
        for k in range(m):
            for i in range(n):
                h.changeCoeff(k, i, S[k, i])
        h.changeRowsBounds(m, eq, problem.force[p], problem.force[p])
        h.changeRowsBounds(n, rows_lo, problem.t_min[p], np.full(n, inf))
        h.changeRowsBounds(n, rows_hi, np.full(n, -inf), problem.t_max[p])
        h.run()
        if h.getModelStatus() != ok:
            continue
        x = np.asarray(h.getSolution().col_value)
        scale = max(float(np.abs(problem.force[p]).max()), float(problem.t_max[p].max()))
        if x[n] < -1e-9 * scale:  # the best margin is negative: no tensions within bounds
            status[p] = INFEASIBLE
            continue
        T[p], margin[p], status[p] = np.clip(x[:n], problem.t_min[p], problem.t_max[p]), \
            x[n], OPTIMAL
    return MethodOutput(T, status, margin, "highs", {"margin": margin}, objective_power=1,
                        extras_power={"margin": 1})
