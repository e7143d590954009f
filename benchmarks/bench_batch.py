"""Benchmark of the exact batch kernels (issue 4) against the alternatives a user has.

On ``--n-poses`` random poses inside the paper's square robot (uniform, with a margin) with
random unit forces and ``t_min = 0.1 N``, ``t_max = 10 N``, it times in one run:

* the compiled batch kernels of :mod:`cddr_opt.allocation.kernels` (``solve_norm2``,
  ``solve_linear``, ``solve_linf``, ``feasible``: what ``allocate(..., solver="batch")`` runs),
  the paper's cable-pair method and the pseudoinverse, on the
  structure matrices computed once (and, separately, the geometry and whole ``allocate`` calls);
* on subsets, per-pose solvers of the same QP (``min |t|^2``) and LP (``min sum t``): DAQP
  through its own API (``daqp.solve`` and a reused ``daqp.Model``), ``qpsolvers.solve_qp(...,
  solver="daqp")``, proxsuite's ``BatchQP`` solved by ``solve_in_parallel`` on both cores, and a
  cvxpy parametrized problem (DPP) solved by Clarabel in a loop;
* the largest deviation of the kernels from Clarabel at tight tolerance, the peak memory of a
  full-size call (tracemalloc) and the latency of single-pose ``allocate`` calls.

Run ``python benchmarks/bench_batch.py [--n-poses 1000000] [--quick]``; it prints Markdown
tables and writes its rows (``section``: kernels, alternatives, checks, trajectories) with
:func:`results_io.write_results` to ``benchmarks/results/batch.json``, from which
``benchmarks/make_tables.py`` generates the tables of ``benchmarks/README.md``. Timings of
the kernels, the geometry, whole ``allocate`` calls and the cheap per-pose loops (DAQP,
qpsolvers) are the best of ``--repeats`` runs; proxsuite and cvxpy run once.
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import resource
import sys
import time
import tracemalloc
import warnings
from functools import partial

import numpy as np

from cddr_opt import CableRobot, allocate
from cddr_opt.allocation.kernels.feasibility import feasible as kernel_feasible
from cddr_opt.allocation.kernels.linear import solve_linear
from cddr_opt.allocation.kernels.linf import solve_linf
from cddr_opt.allocation.kernels.norm2 import solve_norm2
from cddr_opt.allocation.methods.paper import pair_tensions
from cddr_opt.allocation.methods.pinv import pinv_tensions
from cddr_opt.allocation.problem import build_problem

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_tables import format_cell
from results_io import write_results

T_MIN, T_MAX = 0.1, 10.0
#: The bounds as (1, n) rows of the square's 4 cables (the compiled kernels' shared-row form).
LO, HI = np.full((1, 4), T_MIN), np.full((1, 4), T_MAX)


def square_workload(n_poses: int, seed: int, margin: float = 0.01):
    """Poses uniform inside the paper's square (``margin`` [m] from its sides), unit forces."""
    robot = CableRobot.paper_square()
    rng = np.random.default_rng(seed)
    half = float(np.max(robot.anchors[:, 0])) - margin
    x = rng.uniform(-half, half, (n_poses, 2))
    ang = rng.uniform(0.0, 2.0 * np.pi, n_poses)
    force = np.column_stack([np.cos(ang), np.sin(ang)])
    return robot, x, force


def best_of(fn, repeats: int) -> tuple[float, object]:
    """Best wall time [s] of ``repeats`` calls, and the last result."""
    best, out = np.inf, None
    for _ in range(repeats):
        gc.collect()
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def peak_memory(fn) -> float:
    """Peak memory [MB] traced while ``fn`` runs, above what was allocated before."""
    gc.collect()
    tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return (peak - base) / 1e6


# ---------------------------------------------------------------------------- baselines
def daqp_loop(S, F, lp: bool = False, model: bool = False):
    """Per-pose DAQP through its own API; returns tensions (NaN where it fails)."""
    import daqp

    N, _, n = S.shape
    H = None if lp else np.eye(n)
    c = np.ones(n) if lp else np.zeros(n)
    sense = np.array([0] * n + [5, 5], dtype=np.int32)  # bounds, then 2 equalities
    lo, hi = np.full(n, T_MIN), np.full(n, T_MAX)
    T = np.full((N, n), np.nan)
    if model:
        m = daqp.Model()
        m.setup(H, c, S[0], np.concatenate([hi, F[0]]), np.concatenate([lo, F[0]]), sense)
        for i in range(N):
            m.update(A=S[i], bupper=np.concatenate([hi, F[i]]),
                     blower=np.concatenate([lo, F[i]]))
            x, _, flag, _ = m.solve()
            if flag == 1:
                T[i] = x
        return T
    for i in range(N):
        x, _, flag, _ = daqp.solve(H, c, S[i], np.concatenate([hi, F[i]]),
                                   np.concatenate([lo, F[i]]), sense)
        if flag == 1:
            T[i] = x
    return T


def qpsolvers_daqp_loop(S, F):
    import qpsolvers

    N, _, n = S.shape
    H, q, lo, hi = np.eye(n), np.zeros(n), np.full(n, T_MIN), np.full(n, T_MAX)
    T = np.full((N, n), np.nan)
    for i in range(N):
        x = qpsolvers.solve_qp(H, q, A=S[i], b=F[i], lb=lo, ub=hi, solver="daqp")
        if x is not None:
            T[i] = x
    return T


def proxsuite_batch(S, F):
    """proxsuite dense ``BatchQP`` with tight tolerances, solved on both cores.

    Returns ``(setup_time, solve_time, T)``: building the batch is a Python loop over poses,
    ``solve_in_parallel`` is the C++ part; the solve time alone is its best case.
    """
    from proxsuite import proxqp

    N, _, n = S.shape
    H, g, C = np.eye(n), np.zeros(n), np.eye(n)
    lo, hi = np.full(n, T_MIN), np.full(n, T_MAX)
    t0 = time.perf_counter()
    qps = proxqp.dense.BatchQP()
    for i in range(N):
        qp = qps.init_qp_in_place(n, 2, n)
        qp.settings.eps_abs = 1e-9
        qp.settings.eps_rel = 0.0
        qp.settings.max_iter = 1000  # infeasible poses otherwise run for seconds
        qp.init(H, g, S[i], F[i], C, lo, hi)
    setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    proxqp.dense.solve_in_parallel(qps, num_threads=2)
    solve = time.perf_counter() - t0
    T = np.array([qps.get(i).results.x for i in range(N)])
    solved = np.array([qps.get(i).results.info.status == proxqp.PROXQP_SOLVED for i in range(N)])
    T[~solved] = np.nan
    return setup, solve, T


def cvxpy_loop(S, F, lp: bool = False):
    """A cvxpy parametrized problem (DPP) solved by Clarabel pose by pose; the one-off
    compilation (a first solve) is done before the timed loop. Returns ``(seconds, T)``."""
    import cvxpy as cp

    N, _, n = S.shape
    Sp, fp, t = cp.Parameter((2, n)), cp.Parameter(2), cp.Variable(n)
    obj = cp.sum(t) if lp else cp.sum_squares(t)
    prob = cp.Problem(cp.Minimize(obj), [Sp @ t == fp, t >= T_MIN, t <= T_MAX])
    Sp.value, fp.value = S[0], F[0]
    prob.solve(solver=cp.CLARABEL)
    t0 = time.perf_counter()
    T = np.full((N, n), np.nan)
    for i in range(N):
        Sp.value, fp.value = S[i], F[i]
        prob.solve(solver=cp.CLARABEL)
        if prob.status == "optimal":
            T[i] = t.value
    return time.perf_counter() - t0, T


def clarabel_reference(S, F, lp: bool = False):
    """Clarabel (its own API) at tight tolerance, pose by pose: the accuracy reference."""
    import clarabel
    import scipy.sparse as sp

    N, _, n = S.shape
    P = sp.csc_matrix((n, n)) if lp else sp.csc_matrix(2.0 * np.eye(n))
    q = np.ones(n) if lp else np.zeros(n)
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = 1e-13
    settings.tol_feas = 1e-13
    settings.tol_ktratio = 1e-10
    settings.max_iter = 400
    cones = [clarabel.ZeroConeT(2), clarabel.NonnegativeConeT(2 * n)]
    G = np.vstack([-np.eye(n), np.eye(n)])
    h = np.concatenate([np.full(n, -T_MIN), np.full(n, T_MAX)])
    T = np.full((N, n), np.nan)
    for i in range(N):
        A = sp.csc_matrix(np.vstack([S[i], G]))
        solver = clarabel.DefaultSolver(P, q, A, np.concatenate([F[i], h]), cones, settings)
        sol = solver.solve()
        if str(sol.status) in ("Solved", "AlmostSolved"):
            T[i] = np.asarray(sol.x)
    return T


def trajectory_rows(repeats: int) -> list[list[str]]:
    """Batch vs sequential (cold / warm-started) min 2-norm along the paper's circle and a
    random walk in the square: time per pose and Newton steps."""
    robot = CableRobot.paper_square()
    phi = np.deg2rad(np.arange(0.0, 360.0, 1.0))
    circle = 0.2165 * np.column_stack([np.cos(phi), np.sin(phi)])
    rng = np.random.default_rng(1)
    walk = np.clip(np.cumsum(rng.normal(scale=0.002, size=(2000, 2)), axis=0), -0.3, 0.3)
    rows = []
    for name, path in (("circle 1 deg", circle), ("random walk", walk)):
        for force in ((0.0, 1.0), (0.707, 0.707)):
            pb = build_problem(robot.anchors, path, force, T_MIN, T_MAX)
            row = {"section": "trajectories", "case": f"{name}, f = {force}",
                   "poses": pb.n_poses}
            for key, fn in (("batch", partial(_batch_steps, pb)),
                            ("cold", partial(_sequential_steps, pb, False)),
                            ("warm", partial(_sequential_steps, pb, True))):
                t, its = best_of(fn, repeats)
                row[f"{key}_us_per_pose"] = t / pb.n_poses * 1e6
                row[f"{key}_mean_steps"] = float(its.mean())
            rows.append(row)
    return rows


def _batch_steps(pb) -> np.ndarray:
    return solve_norm2(pb.S, pb.force, LO, HI).iterations


def _sequential_steps(pb, warm: bool) -> np.ndarray:
    """Pose by pose, as a control loop would; ``warm``: start from the previous pose's dual."""
    lam, its = None, np.empty(pb.n_poses, dtype=np.int64)
    for k in range(pb.n_poses):
        s = solve_norm2(pb.S[k:k + 1], pb.force[k:k + 1], LO, HI, dual0=lam)
        its[k] = s.iterations[0]
        if warm and s.status[0] == 0:
            lam = s.dual[0:1].copy()
    return its


# ---------------------------------------------------------------------------- report
def table(rows: list[dict]) -> str:
    """A Markdown table of ``rows`` (the keys of the first row but ``section``)."""
    head = [k for k in dict.fromkeys(k for r in rows for k in r) if k != "section"]
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    out += ["| " + " | ".join(format_cell(r.get(k), k) for k in head) + " |" for r in rows]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-poses", type=int, default=1_000_000)
    ap.add_argument("--quick", action="store_true",
                    help="100k poses and 10x smaller baseline subsets (a smoke run)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    N = 100_000 if args.quick else args.n_poses
    k = 10 if args.quick else 1
    n_daqp, n_qps, n_prox, n_cvx, n_ref = (20_000 // k, 5_000 // k, 20_000 // k, 300 // k,
                                           10_000 // k)
    warnings.filterwarnings("ignore")
    robot, x, force = square_workload(N, args.seed)
    print(f"# bench_batch: {N:,} poses, square robot, unit forces, t in [{T_MIN}, {T_MAX}] N")
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()},"
          f" numpy {np.__version__}")

    t_geo, problem = best_of(lambda: build_problem(robot.anchors, x, force, T_MIN, T_MAX),
                             args.repeats)
    S, F = problem.S, problem.force
    kernels = {
        "min_norm2 (qp)": lambda: solve_norm2(S, F, LO, HI),
        "min_norm1 (lp)": lambda: solve_linear(S, F, LO, HI),
        "min_inf (linf)": lambda: solve_linf(S, F, LO, HI),
        "feasible": lambda: kernel_feasible(S, F, LO, HI).feasible,
        "paper pair_tensions": lambda: pair_tensions(problem),
        "pinv_tensions": lambda: pinv_tensions(S, F),
    }
    times, results = {}, {}
    for name, fn in kernels.items():
        times[name], results[name] = best_of(fn, args.repeats)
    sol2, sol1 = results["min_norm2 (qp)"], results["min_norm1 (lp)"]
    feas = sol2.status == 0

    # ------------------------------------------------------------ baselines on subsets
    sub = slice(0, n_daqp)
    base = {}
    # warm-ups (imports, first-call set-up, cvxpy's one-off DPP compilation) are not timed
    daqp_loop(S[:2], F[:2])
    qpsolvers_daqp_loop(S[:2], F[:2])
    # the cheap loops are timed best of --repeats too, like the kernels (their best case)
    t, T_daqp = best_of(lambda: daqp_loop(S[sub], F[sub]), args.repeats)
    base["DAQP direct (daqp.solve), QP"] = (n_daqp, t, T_daqp)
    t, T_daqpm = best_of(lambda: daqp_loop(S[sub], F[sub], model=True), args.repeats)
    base["DAQP direct (daqp.Model reused), QP"] = (n_daqp, t, T_daqpm)
    t, T_daqp_lp = best_of(lambda: daqp_loop(S[sub], F[sub], lp=True), args.repeats)
    base["DAQP direct (daqp.solve), LP"] = (n_daqp, t, T_daqp_lp)
    t, T_qps = best_of(lambda: qpsolvers_daqp_loop(S[:n_qps], F[:n_qps]), args.repeats)
    base["qpsolvers.solve_qp(solver='daqp'), QP"] = (n_qps, t, T_qps)
    setup, solve, T_prox = proxsuite_batch(S[:n_prox], F[:n_prox])
    base["proxsuite BatchQP, solve_in_parallel (2 threads), QP"] = (n_prox, solve, T_prox)
    fidx = np.flatnonzero(feas[:n_prox])
    _, solve_f, _ = proxsuite_batch(S[fidx], F[fidx])
    base["proxsuite BatchQP, feasible poses only, QP"] = (fidx.size, solve_f, None)
    base["proxsuite BatchQP setup (Python loop), QP"] = (n_prox, setup, None)
    t_cvx, T_cvx = cvxpy_loop(S[:n_cvx], F[:n_cvx])
    base["cvxpy DPP + Clarabel loop, QP"] = (n_cvx, t_cvx, T_cvx)
    t_cvx_lp, T_cvx_lp = cvxpy_loop(S[:n_cvx], F[:n_cvx], lp=True)
    base["cvxpy DPP + Clarabel loop, LP"] = (n_cvx, t_cvx_lp, T_cvx_lp)

    per_pose = {name: t / n for name, (n, t, _) in base.items()}
    ref_daqp = min(per_pose["DAQP direct (daqp.solve), QP"],
                   per_pose["DAQP direct (daqp.Model reused), QP"])
    ref_prox = min(per_pose["proxsuite BatchQP, solve_in_parallel (2 threads), QP"],
                   per_pose["proxsuite BatchQP, feasible poses only, QP"])
    ref_cvx = per_pose["cvxpy DPP + Clarabel loop, QP"]

    rows: list[dict] = []
    for name, t in times.items():
        pp = t / N
        rows.append({"section": "kernels", "case": name, "poses": N, "time_s": t,
                     "poses_per_s": N / t, "vs_daqp": ref_daqp / pp, "vs_proxsuite": ref_prox / pp,
                     "vs_cvxpy": ref_cvx / pp})
    rows.append({"section": "kernels", "case": "geometry: build_problem (lengths, S)", "poses": N,
                 "time_s": t_geo, "poses_per_s": N / t_geo})
    for method in ("qp", "lp", "paper", "pinv"):
        t_all, _ = best_of(lambda m=method: allocate(robot, x, force, m, T_MIN, T_MAX),
                           args.repeats)
        rows.append({"section": "kernels", "case": f"allocate(method={method!r}) end to end",
                     "poses": N, "time_s": t_all, "poses_per_s": N / t_all})
    for name, (n, t, _) in base.items():
        rows.append({"section": "alternatives", "case": name, "poses": n, "time_s": t,
                     "us_per_pose": t / n * 1e6, "poses_per_s": n / t})

    # ------------------------------------------------------------ accuracy
    Tq = clarabel_reference(S[:n_ref], F[:n_ref])
    Tl = clarabel_reference(S[:n_ref], F[:n_ref], lp=True)
    both = np.all(np.isfinite(Tq), axis=1) & sol2.optimal[:n_ref]
    dev2 = np.max(np.abs(sol2.tensions[:n_ref][both] - Tq[both]))
    agree = np.mean(np.isfinite(Tq[:, 0]) == sol2.optimal[:n_ref])
    bl = np.all(np.isfinite(Tl), axis=1) & sol1.optimal[:n_ref]
    dev1_obj = np.max(np.abs(sol1.objective[:n_ref][bl] - Tl[bl].sum(1)))
    dev1_t = np.max(np.abs(sol1.tensions[:n_ref][bl] - Tl[bl]))
    cert = sol2.certificate  # the kernels' own KKT residual and duality gap (relative)
    lpc = sol1.certificate
    dev_d = np.nanmax(np.abs(T_daqp - sol2.tensions[sub]))
    dev_p = np.nanmax(np.abs(T_prox - sol2.tensions[:n_prox]))
    dev_c = np.nanmax(np.abs(T_cvx - sol2.tensions[:n_cvx]))
    checks = [
        ("min_norm2 vs Clarabel (tol 1e-13): max abs(dt) [N]", n_ref, dev2),
        ("min_norm2 status agrees with Clarabel (solved / infeasible): share", n_ref, agree),
        ("min_norm1 vs Clarabel LP: max abs(d objective) [N]", n_ref, dev1_obj),
        ("min_norm1 vs Clarabel LP: max abs(dt) [N]", n_ref, dev1_t),
        ("min_norm2 certificate: max relative KKT residual", N,
         np.nanmax(np.where(sol2.optimal, cert, np.nan))),
        ("min_norm1 certificate: max relative duality gap", N,
         np.nanmax(np.where(sol1.optimal, lpc, np.nan))),
        ("DAQP direct vs min_norm2: max abs(dt) [N]", n_daqp, dev_d),
        ("proxsuite BatchQP vs min_norm2: max abs(dt) [N]", n_prox, dev_p),
        ("cvxpy + Clarabel vs min_norm2: max abs(dt) [N]", n_cvx, dev_c),
        ("infeasible poses (exact test)", N, int((~feas).sum())),
        ("min_norm2 Newton steps: mean", N, float(sol2.iterations.mean())),
        ("min_norm2 Newton steps: max", N, int(sol2.iterations.max())),
    ]

    # ------------------------------------------------------------ memory and latency
    mem2 = peak_memory(lambda: solve_norm2(S, F, LO, HI))
    mem1 = peak_memory(lambda: solve_linear(S, F, LO, HI))
    mem_alloc = peak_memory(lambda: allocate(robot, x, force, "qp", T_MIN, T_MAX))
    maxrss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    x1, f1 = x[0].copy(), force[0].copy()
    p1 = build_problem(robot.anchors, x1, f1, T_MIN, T_MAX)

    def latency(fn, reps=3000):
        for _ in range(200):
            fn()
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(reps):
                fn()
            best = min(best, (time.perf_counter() - t0) / reps)
        return best * 1e6

    checks += [
        ("peak memory of min_norm2 on the batch (tracemalloc) [MB]", N, mem2),
        ("peak memory of min_norm1 on the batch (tracemalloc) [MB]", N, mem1),
        ("peak memory of allocate(robot, x, f, 'qp') on the batch: geometry, kernel, checks, "
         "Allocation [MB]", N, mem_alloc),
        ("process max RSS of this whole benchmark (everything it keeps) [MB]", None, maxrss),
        ("allocate(robot, x, f, method='qp'), one pose [us]", 1,
         latency(lambda: allocate(robot, x1, f1, 'qp', T_MIN, T_MAX))),
        ("allocate(robot, x, f, method='lp'), one pose [us]", 1,
         latency(lambda: allocate(robot, x1, f1, 'lp', T_MIN, T_MAX))),
        ("allocate(robot, x, f, method='pinv'), one pose [us]", 1,
         latency(lambda: allocate(robot, x1, f1, 'pinv', T_MIN, T_MAX))),
        ("solve_norm2 kernel on one pose (general front end) [us]", 1,
         latency(lambda: solve_norm2(p1.S, p1.force, p1.t_min, p1.t_max))),
        ("solve_linear kernel on one pose (general front end) [us]", 1,
         latency(lambda: solve_linear(p1.S, p1.force, p1.t_min, p1.t_max))),
        ("DAQP direct, one pose (daqp.solve) [us]", 1,
         per_pose["DAQP direct (daqp.solve), QP"] * 1e6),
    ]
    rows += [{"section": "checks", "case": c, "poses": n, "value": v} for c, n, v in checks]
    rows += trajectory_rows(args.repeats)
    for section in ("kernels", "alternatives", "checks", "trajectories"):
        print(f"\n## {section}\n")
        print(table([r for r in rows if r["section"] == section]))
    write_results("batch", rows, {"n_poses": N, "repeats": args.repeats, "seed": args.seed,
                                  "t_min": T_MIN, "t_max": T_MAX, "quick": args.quick,
                                  "load_average_1min": os.getloadavg()[0]})

if __name__ == "__main__":
    main()
