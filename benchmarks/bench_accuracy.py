"""Accuracy of ``allocate`` against independent solvers at tight tolerance, per wrench dimension.

Issue 12's accuracy row: for each of m = 2, 3 and 6, ``--poses`` random poses (default 1e5)
through the public :func:`cddr_opt.allocate`, compared pose by pose with

* ``qp`` (bounded minimum 2-norm): Clarabel's own API at ``tol_gap_abs = tol_gap_rel =
  tol_feas = 1e-12``; the optimum is unique, so the tensions are compared. An interior-point
  answer is accurate to about the square root of its tolerance in the tensions near a bound,
  so the reference is also *polished* (:func:`polish`): solved exactly on Clarabel's active
  set, and used where it provably satisfies the KKT conditions (``polished`` counts those
  poses; the others keep Clarabel's answer). Both deviations are reported (``max_rel_error``
  against the polished reference, ``max_rel_error_raw`` against Clarabel's own answer);
* ``lp`` (minimum 1-norm) and ``linf`` (minimum largest tension): HiGHS (``highspy``, its own
  API, primal and dual feasibility tolerances 1e-10); LP optima need not be unique, so the
  optimal values are compared.

Errors are relative to the pose's force scale ``max(|w|_inf, max finite t_max, max t_min)``
[N] (:func:`cddr_opt.allocation.problem.force_scale`), the scale every verification in the
toolkit uses. Statuses are compared too: a pose is a *status mismatch* when one side calls it
solved and the other infeasible (Clarabel or HiGHS at its iteration limit counts as
"reference failed" and is left out, and counted).

Workloads (the robots of the kernel benchmarks, as presets):

* ``square`` (m = 2, n = 4): the paper's square, poses uniform in the inner 95 % of the frame,
  forces uniform in a disc of 5 N, bounds 0.1..10 N;
* ``spidar`` (m = 3, n = 8): poses uniform in the inner 0.8 m cube, normal forces of 8 N a
  component, bounds 1..10 N (binding on about half of the poses);
* ``cogiro`` (m = 6, n = 8): x, y in [-2, 2] m, z in [1, 3] m, Euler angles within 10 deg, the
  holding wrench plus uniform random +-600 N / +-200 N m, the preset's 100..5000 N.

Run ``python benchmarks/bench_accuracy.py [--poses 100000] [--quick]``; results are written
with :func:`results_io.write_results` to ``benchmarks/results/accuracy.json``. The reference
loops dominate the run time (about 1-3 minutes per robot at 1e5 poses).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from cddr_opt import CableRobot, allocate
from cddr_opt.allocation.problem import force_scale

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from results_io import write_results

#: Relative accuracy the issue asks for.
FLOOR = 1e-9


# ---------------------------------------------------------------------------- workloads
def square(N: int, rng: np.random.Generator):
    """The paper's square, random poses and forces, bounds 0.1..10 N."""
    robot = CableRobot.paper_square()
    lo, hi = robot.anchors.min(axis=0), robot.anchors.max(axis=0)
    c, h = (lo + hi) / 2, 0.95 * (hi - lo) / 2
    Q = c + rng.uniform(-1, 1, (N, 2)) * h
    r, a = 5.0 * np.sqrt(rng.uniform(size=N)), rng.uniform(0, 2 * np.pi, N)
    return robot, Q, np.column_stack([r * np.cos(a), r * np.sin(a)]), 0.1, 10.0


def spidar(N: int, rng: np.random.Generator):
    """The spidar preset (1 m cube), binding bounds 1..10 N."""
    robot = CableRobot.preset("spidar")
    Q = rng.uniform(-0.4, 0.4, (N, 3)) + robot.centroid
    return robot, Q, rng.normal(size=(N, 3)) * 8.0, 1.0, 10.0


def cogiro(N: int, rng: np.random.Generator):
    """CoGiRo: holding wrench plus random +-600 N / +-200 N m, bounds 100..5000 N."""
    robot = CableRobot.preset("cogiro")
    Q = np.column_stack([rng.uniform(-2, 2, N), rng.uniform(-2, 2, N), rng.uniform(1, 3, N),
                         np.deg2rad(rng.uniform(-10, 10, (N, 3)))])
    W = robot.holding_wrench(Q) + np.column_stack([rng.uniform(-600, 600, (N, 3)),
                                                   rng.uniform(-200, 200, (N, 3))])
    return robot, Q, W, float(robot.t_min[0]), float(robot.t_max[0])


WORKLOADS = {"square": square, "spidar": spidar, "cogiro": cogiro}


# ---------------------------------------------------------------------------- references
def clarabel_qp(S: np.ndarray, W: np.ndarray, lo: float, hi: float):
    """Clarabel at 1e-12, pose by pose: ``(T, solved, failed)`` of min |t|^2."""
    import clarabel
    import scipy.sparse as sp

    N, m, n = S.shape
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-12
    settings.tol_ktratio = 1e-10
    settings.max_iter = 400
    P = sp.csc_matrix(np.eye(n))
    q = np.zeros(n)
    cones = [clarabel.ZeroConeT(m), clarabel.NonnegativeConeT(2 * n)]
    G = np.vstack([-np.eye(n), np.eye(n)])
    h = np.concatenate([np.full(n, -lo), np.full(n, hi)])
    T = np.full((N, n), np.nan)
    solved = np.zeros(N, dtype=bool)
    failed = np.zeros(N, dtype=bool)
    for i in range(N):
        A = sp.csc_matrix(np.vstack([S[i], G]))
        sol = clarabel.DefaultSolver(P, q, A, np.concatenate([W[i], h]), cones,
                                     settings).solve()
        status = str(sol.status)
        if status == "Solved":
            T[i], solved[i] = np.asarray(sol.x), True
        elif status != "PrimalInfeasible":
            failed[i] = True
    return T, solved, failed


def polish(S: np.ndarray, W: np.ndarray, T: np.ndarray, lo: float, hi: float,
           scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clarabel's answers solved exactly on their active set, where that is provably optimal.

    For bands of 1e-6, 1e-8 and 1e-10 of the scale, the cables Clarabel leaves within the band
    of a bound are fixed there and the others solved exactly (``t_F = S_F^T lambda``,
    ``S_F t_F = w - S_B t_B``); the first candidate that satisfies the KKT conditions (bounds
    and ``S t = w`` to 1e-12 of the scale, stationarity of the free cables and the signs of the
    bound multipliers ``t_i - s_i . lambda`` to 1e-10) is the unique optimum and replaces
    Clarabel's answer. Returns the answers and which poses were polished.
    """
    P = T.copy()
    done = np.zeros(len(T), dtype=bool)
    for i in np.flatnonzero(np.isfinite(T[:, 0])):
        t, sc, Si = T[i], scale[i], S[i]
        for band in (1e-6, 1e-8, 1e-10):
            at_lo, at_hi = t - lo <= band * sc, hi - t <= band * sc
            free = ~(at_lo | at_hi)
            x = np.where(at_lo, lo, hi).astype(float)
            rhs = W[i] - Si[:, ~free] @ x[~free]
            if free.any():
                lam = np.linalg.lstsq(Si[:, free] @ Si[:, free].T, rhs, rcond=None)[0]
                x[free] = Si[:, free].T @ lam
            else:
                lam = np.linalg.lstsq(Si.T, x, rcond=None)[0]
            mu = x - Si.T @ lam  # >= 0 at t_min, <= 0 at t_max, 0 on the free cables
            tol = 1e-12 * sc
            if (np.all(x >= lo - tol) and np.all(x <= hi + tol)
                    and np.abs(Si @ x - W[i]).max() <= tol
                    and np.all(np.abs(mu[free]) <= 1e-10 * sc)
                    and np.all(mu[at_lo & ~at_hi] >= -1e-10 * sc)
                    and np.all(mu[at_hi & ~at_lo] <= 1e-10 * sc)):
                P[i], done[i] = x, True
                break
    return P, done


def highs_lp(S: np.ndarray, W: np.ndarray, lo: float, hi: float, minmax: bool):
    """HiGHS (highspy) pose by pose: ``(objective, solved, failed)`` of min 1-norm or min max."""
    import highspy

    from cddr_opt._highs import new_highs

    N, m, n = S.shape
    inf = highspy.kHighsInf
    obj = np.full(N, np.nan)
    solved = np.zeros(N, dtype=bool)
    failed = np.zeros(N, dtype=bool)
    h = new_highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("primal_feasibility_tolerance", 1e-10)
    h.setOptionValue("dual_feasibility_tolerance", 1e-10)
    nc = n + 1 if minmax else n
    cost = np.zeros(nc)
    if minmax:
        cost[n] = 1.0
    else:
        cost[:] = 1.0
    col_lo = np.full(nc, lo)
    col_hi = np.full(nc, hi)
    for i in range(N):
        rows = [S[i]] if not minmax else [np.hstack([S[i], np.zeros((m, 1))]),
                                          np.hstack([np.eye(n), -np.ones((n, 1))])]
        A = np.vstack(rows)
        r_lo = np.concatenate([W[i], np.full(A.shape[0] - m, -inf)])
        r_hi = np.concatenate([W[i], np.zeros(A.shape[0] - m)])
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = nc, A.shape[0]
        lp.col_cost_, lp.col_lower_, lp.col_upper_ = cost, col_lo, col_hi
        lp.row_lower_, lp.row_upper_ = r_lo, r_hi
        lp.a_matrix_.format_ = highspy.MatrixFormat.kRowwise
        nz = np.nonzero(A)
        lp.a_matrix_.start_ = np.concatenate([[0], np.cumsum(np.count_nonzero(A, axis=1))])
        lp.a_matrix_.index_ = nz[1].astype(np.int32)
        lp.a_matrix_.value_ = A[nz]
        h.clearModel()
        h.passModel(lp)
        h.run()
        status = h.getModelStatus()
        if status == highspy.HighsModelStatus.kOptimal:
            obj[i], solved[i] = h.getInfo().objective_function_value, True
        elif status != highspy.HighsModelStatus.kInfeasible:
            failed[i] = True
    return obj, solved, failed


# ---------------------------------------------------------------------------- one workload
def compare(name: str, method: str, robot, Q, W, lo, hi, S, scale):
    """Run ``allocate`` and its reference on the same poses; one results row."""
    t0 = time.perf_counter()
    res = allocate(robot, Q, W, method, t_min=lo, t_max=hi)
    t_alloc = time.perf_counter() - t0
    ours = np.asarray(res.feasible, dtype=bool)
    t0 = time.perf_counter()
    if method == "qp":
        T_raw, solved, failed = clarabel_qp(S, W, lo, hi)
        T_ref, polished = polish(S, W, T_raw, lo, hi, scale)
        reference = "Clarabel 1e-12"
        ok = ours & solved
        err = np.abs(res.tensions[ok] - T_ref[ok]).max(axis=1) / scale[ok]
        raw = np.abs(res.tensions[ok] - T_raw[ok]).max(axis=1) / scale[ok]
        n_polished = int(polished[ok].sum())
    else:
        ob_ref, solved, failed = highs_lp(S, W, lo, hi, minmax=method == "linf")
        reference = "HiGHS"
        ok = ours & solved
        err = np.abs(np.asarray(res.objective)[ok] - ob_ref[ok]) / scale[ok]
        raw = err
        n_polished = None
    t_ref = time.perf_counter() - t0
    compared = ~failed
    mismatch = int(np.count_nonzero(ours[compared] != solved[compared]))
    worst = float(err.max()) if err.size else 0.0
    return {"robot": name, "m": robot.dof, "n": robot.n_cables, "method": method,
            "reference": reference, "poses": len(Q), "solved": int(ok.sum()),
            "infeasible": int(np.count_nonzero(~ours & ~solved & compared)),
            "reference_failed": int(failed.sum()), "status_mismatch": mismatch,
            "max_rel_error": worst,
            "median_rel_error": float(np.median(err)) if err.size else 0.0,
            "max_rel_error_raw": float(raw.max()) if raw.size else 0.0,
            "polished": n_polished,
            "floor_rel_error": FLOOR, "meets_floor": bool(worst <= FLOOR and mismatch == 0),
            "allocate_s": t_alloc, "reference_s": t_ref}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=100_000, help="poses per robot")
    ap.add_argument("--methods", nargs="*", default=["qp", "lp", "linf"])
    ap.add_argument("--robots", nargs="*", default=list(WORKLOADS))
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--quick", action="store_true", help="2,000 poses per robot")
    args = ap.parse_args()
    N = 2_000 if args.quick else args.poses
    rows = []
    for k, name in enumerate(args.robots):
        robot, Q, W, lo, hi = WORKLOADS[name](N, np.random.default_rng(args.seed + k))
        S = robot.structure_matrix(Q)
        scale = force_scale(W, np.full((1, robot.n_cables), lo),
                            np.full((1, robot.n_cables), hi))
        for method in args.methods:
            row = compare(name, method, robot, Q, W, lo, hi, S, scale)
            rows.append(row)
            print(f"{name:7s} m={row['m']} {method:5s} vs {row['reference']:15s} "
                  f"solved {row['solved']:7d}  mismatches {row['status_mismatch']}  "
                  f"ref failed {row['reference_failed']}  max rel err "
                  f"{row['max_rel_error']:.2e} (raw {row['max_rel_error_raw']:.1e})  "
              f"({row['reference_s']:.0f} s reference)",
                  flush=True)
    write_results("accuracy", rows, {"poses": N, "seed": args.seed, "methods": args.methods,
                                     "robots": args.robots, "floor_rel_error": FLOOR})


if __name__ == "__main__":
    main()
