"""Benchmark of the compiled LP kernels (``lp``: min 1-norm, ``linf``: min largest tension).

Workloads (issue 12):

* ``m2_square``: m = 2, n = 4, ``--n-poses`` random poses in the paper's square (anchors at
  (+-0.329, +-0.329) m), random forces uniform in [-5, 5]^2 N, bounds 0.1..10 N;
* ``m3_spidar``: m = 3, n = 8, the ``spidar`` preset (anchors at the corners of a 1 m cube
  centred at the origin), a point at ``--few`` positions within 0.2 m of the centre, random
  forces (normal, 8 N a component), bounds 1..10 N (binding on most poses);
* ``m6_cogiro``: m = 6, n = 8, the ``cogiro`` preset (issue 11's numbers; poses through
  ``CableRobot.structure_matrix``, rotations by scipy's ``Rotation``) at ``--few`` poses within
  0.3 m and 5 deg of ``(0, 0, 2, 0, 0, 0)``, the holding wrench of its 91.058 kg platform plus
  uniform random +-600 N / +-200 N m, bounds 100..5000 N.

Per workload and kernel, in one run: the kernel's rate on all poses (best of ``--repeats``,
every core), for ``lp`` also its CPU time a pose on one thread (``time.process_time``, best of
``--repeats``: the measure the shared machine's load disturbs least), a direct
``daqp.solve`` loop on the first ``--daqp-poses`` poses of the same
problem (DAQP solves LPs: ``H = None``; the min-max LP has the extra variable ``tau`` and the
rows ``t_i - tau <= 0``), their ratio and status agreement, and the largest relative
difference of the optimal values from HiGHS (``scipy.optimize.linprog``) on the first
``--highs-poses`` poses; for reference, DAQP's QP (min 2-norm) loop rate, and for m = 2 the
vectorised 2-row NumPy kernels (``tests/oracles/batch2.py``: ``min_norm1``, ``min_inf``). The
machine's load average is recorded with the results (the machine is shared).

Run ``python benchmarks/bench_kernels_lp.py [--n-poses 1000000] [--quick]``; results are
written with :func:`results_io.write_results` to ``benchmarks/results/kernels_lp.json``.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time

import numpy as np
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from cddr_opt import CableRobot
from cddr_opt.allocation.kernels.feasibility import max_pivots
from cddr_opt.allocation.kernels.linear import _linear_range, solve_linear, warm
from cddr_opt.allocation.kernels.linf import solve_linf
from cddr_opt.allocation.kernels.simplex import as_batch
from cddr_opt.allocation.status import OPTIMAL

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
sys.path.insert(0, os.path.join(os.path.dirname(_HERE), "tests"))
# today's 2-row NumPy kernels, kept as test oracles under tests/oracles/
from oracles import batch2 as batch  # noqa: E402
from results_io import write_results  # noqa: E402


# ---------------------------------------------------------------------------- workloads
def square(N: int, rng: np.random.Generator, few: int):
    """The paper square: random poses and forces, bounds 0.1..10 N."""
    a = 0.329
    anchors = np.array([[-a, -a], [a, -a], [a, a], [-a, a]])
    x = rng.uniform(-a, a, (N, 2))
    u = anchors[None] - x[:, None]
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    return np.ascontiguousarray(u.transpose(0, 2, 1)), rng.uniform(-5, 5, (N, 2)), 0.1, 10.0


def tiled(S_few: np.ndarray, N: int) -> np.ndarray:
    """``N`` poses cycling through the structure matrices of a few poses."""
    return np.ascontiguousarray(S_few[np.arange(N) % len(S_few)])


def spidar(N: int, rng: np.random.Generator, few: int):
    """The spidar preset at a few points near the centre; random forces; bounds 1..10 N."""
    robot = CableRobot.preset("spidar")
    S = tiled(robot.structure_matrix(rng.uniform(-0.2, 0.2, (few, 3))), N)
    return S, rng.normal(size=(N, 3)) * 8.0, 1.0, 10.0


def cogiro(N: int, rng: np.random.Generator, few: int):
    """The cogiro preset at a few poses near (0, 0, 2); holding wrench plus a disturbance."""
    robot = CableRobot.preset("cogiro")
    q = np.column_stack([rng.uniform(-0.3, 0.3, (few, 2)), 2.0 + rng.uniform(-0.3, 0.3, few),
                         rng.uniform(-5, 5, (few, 3)) * np.pi / 180])
    # the preset's Euler convention is scipy's intrinsic XYZ; check it on the first pose
    R = Rotation.from_euler("XYZ", q[0, 3:]).as_matrix()
    b = robot.attachments @ R.T
    u = robot.anchors - (q[0, :3] + b)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    S_few = robot.structure_matrix(q)
    assert np.allclose(S_few[0], np.vstack([u.T, np.cross(b, u).T]), atol=1e-12)
    idx = np.arange(N) % few
    hold = robot.holding_wrench(q)[idx]
    dist = np.concatenate([rng.uniform(-600, 600, (N, 3)), rng.uniform(-200, 200, (N, 3))], 1)
    return tiled(S_few, N), hold + dist, 100.0, 5000.0


WORKLOADS = {"m2_square": square, "m3_spidar": spidar, "m6_cogiro": cogiro}


# ---------------------------------------------------------------------------- baselines
def daqp_loop(S, W, lo: float, hi: float, kind: str) -> tuple[float, np.ndarray]:
    """``daqp.solve`` pose by pose; ``kind`` "lp" (min 1-norm), "linf" or "qp" (min 2-norm).

    Returns the time [s] and the optimal values (NaN where DAQP reports no solution).
    """
    import daqp

    N, m, n = S.shape
    val = np.full(N, np.nan)
    if kind == "linf":  # variables (t, tau); rows t_i - tau <= 0, then S t = w
        c = np.r_[np.zeros(n), 1.0]
        top = np.hstack([np.eye(n), -np.ones((n, 1))])
        sense = np.array([0] * (n + 1) + [0] * n + [5] * m, dtype=np.int32)
        bu0 = np.r_[np.full(n, hi), hi, np.zeros(n)]
        bl0 = np.r_[np.full(n, lo), lo, np.full(n, -1e30)]
        t0 = time.perf_counter()
        for i in range(N):
            A = np.vstack([top, np.hstack([S[i], np.zeros((m, 1))])])
            _, f, flag, _ = daqp.solve(None, c, A, np.r_[bu0, W[i]], np.r_[bl0, W[i]], sense)
            if flag == 1:
                val[i] = f
        return time.perf_counter() - t0, val
    H = None if kind == "lp" else np.eye(n)
    c = np.ones(n) if kind == "lp" else np.zeros(n)
    sense = np.array([0] * n + [5] * m, dtype=np.int32)
    bu0, bl0 = np.full(n, hi), np.full(n, lo)
    t0 = time.perf_counter()
    for i in range(N):
        _, f, flag, _ = daqp.solve(H, c, S[i], np.r_[bu0, W[i]], np.r_[bl0, W[i]], sense)
        if flag == 1:
            val[i] = f
    return time.perf_counter() - t0, val


def highs_values(S, W, lo: float, hi: float, kind: str) -> np.ndarray:
    """Optimal values by HiGHS (``linprog``), NaN where infeasible."""
    N, m, n = S.shape
    out = np.full(N, np.nan)
    for i in range(N):
        if kind == "lp":
            r = linprog(np.ones(n), A_eq=S[i], b_eq=W[i], bounds=[(lo, hi)] * n, method="highs")
        else:
            r = linprog(np.r_[np.zeros(n), 1.0], A_ub=np.hstack([np.eye(n), -np.ones((n, 1))]),
                        b_ub=np.zeros(n), A_eq=np.hstack([S[i], np.zeros((m, 1))]), b_eq=W[i],
                        bounds=[(lo, hi)] * n + [(None, None)], method="highs")
        if r.status == 0:
            out[i] = r.fun
    return out


def best_of(fn, repeats: int):
    """Best wall time of ``repeats`` calls, and the last result."""
    best, out = np.inf, None
    for _ in range(repeats):
        gc.collect()
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def lp_cpu_per_pose(S, W, lo_v, hi_v, repeats: int) -> float:
    """CPU time a pose [us] of the ``lp`` kernel's driver on the calling thread (best of runs).

    ``time.process_time`` around one single-threaded call over every pose: the number the
    shared machine's load disturbs least (a rate on ``k`` idle cores is about ``k`` over it).
    """
    S_a, W_a, lo_a, hi_a, c_a = as_batch(S, W, lo_v, hi_v)
    N, m, n = S_a.shape
    outs = (np.empty((N, n)), np.empty(N, dtype=np.int8), np.empty(N), np.empty((N, m)),
            np.empty(N, dtype=np.int64), np.empty(N), np.empty((N, m)))
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        _linear_range(S_a, W_a, lo_a, hi_a, c_a, 1e-10, max_pivots(m, n), 0, N, *outs)
        best = min(best, time.process_time() - t0)
    return best / N * 1e6


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark and write ``benchmarks/results/kernels_lp.json``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-poses", type=int, default=1_000_000, help="poses per workload")
    ap.add_argument("--daqp-poses", type=int, default=5_000, help="poses of the DAQP loops")
    ap.add_argument("--highs-poses", type=int, default=300, help="poses checked with HiGHS")
    ap.add_argument("--few", type=int, default=16, help="distinct poses for m = 3 and m = 6")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=20010909)
    ap.add_argument("--quick", action="store_true", help="10x fewer poses everywhere")
    ap.add_argument("--workloads", nargs="*", default=list(WORKLOADS))
    args = ap.parse_args(argv)
    k = 10 if args.quick else 1
    N, n_daqp, n_highs = args.n_poses // k, args.daqp_poses // k, max(args.highs_poses // k, 10)
    t0 = time.perf_counter()
    warm()
    warm_s = time.perf_counter() - t0
    load0 = os.getloadavg()
    rows = []
    for name in args.workloads:
        rng = np.random.default_rng(args.seed)
        S, W, lo, hi = WORKLOADS[name](N, rng, args.few)
        n = S.shape[2]
        lo_v, hi_v = np.full(n, lo), np.full(n, hi)
        t_qp, _ = daqp_loop(S[:n_daqp], W[:n_daqp], lo, hi, "qp")
        for kind, solve in (("lp", solve_linear), ("linf", solve_linf)):
            t, res = best_of(lambda solve=solve, S=S, W=W, lo_v=lo_v, hi_v=hi_v:
                             solve(S, W, lo_v, hi_v), args.repeats)
            t_d, val_d = daqp_loop(S[:n_daqp], W[:n_daqp], lo, hi, kind)
            opt = res.status == OPTIMAL
            sub = opt[:n_daqp]
            agree = float(np.mean(sub == np.isfinite(val_d)))
            both = sub & np.isfinite(val_d)
            obj = res.objective[:n_daqp]
            daqp_diff = float(np.max(np.abs(obj[both] - val_d[both]) / np.abs(val_d[both]),
                                     initial=0.0))
            ref = highs_values(S[:n_highs], W[:n_highs], lo, hi, kind)
            h_ok = np.isfinite(ref)
            highs_agree = bool(np.array_equal(h_ok, opt[:n_highs]))
            hb = h_ok & opt[:n_highs]
            highs_diff = float(np.max(np.abs(res.objective[:n_highs][hb] - ref[hb])
                                      / np.maximum(np.abs(ref[hb]), 1.0), initial=0.0))
            row = {
                "workload": name, "kernel": kind, "m": S.shape[1], "n": n, "poses": N,
                "kernel_s": t, "kernel_poses_per_s": N / t,
                "daqp_poses": n_daqp, "daqp_s": t_d, "daqp_poses_per_s": n_daqp / t_d,
                "ratio_vs_daqp": (N / t) / (n_daqp / t_d),
                "daqp_qp_poses_per_s": n_daqp / t_qp,
                "optimal_fraction": float(opt.mean()),
                "mean_pivots": float(res.iterations.mean()),
                "status_agreement_daqp": agree, "max_rel_diff_daqp": daqp_diff,
                "highs_poses": n_highs, "status_equal_highs": highs_agree,
                "max_rel_diff_highs": highs_diff,
            }
            if kind == "lp":
                row["kernel_cpu_us_per_pose_1thread"] = lp_cpu_per_pose(S, W, lo_v, hi_v,
                                                                        args.repeats)
            if name == "m2_square":
                ref_fn = batch.min_norm1 if kind == "lp" else batch.min_inf
                t_b, rb = best_of(lambda ref_fn=ref_fn, S=S, W=W, lo=lo, hi=hi:
                                  ref_fn(S, W, lo, hi), 1)
                row["numpy_batch_poses_per_s"] = N / t_b
                row["ratio_vs_numpy_batch"] = t_b / t
                row["status_equal_numpy_batch"] = bool(np.array_equal(rb.status, res.status))
            rows.append(row)
            print(f"{name:10s} {kind:4s} {N / t / 1e6:6.2f} M poses/s  "
                  f"DAQP {n_daqp / t_d / 1e3:7.1f} k/s  x{row['ratio_vs_daqp']:6.1f}  "
                  f"optimal {opt.mean():.3f}  HiGHS diff {highs_diff:.1e} "
                  f"(statuses equal: {highs_agree})", flush=True)
    params = {"n_poses": N, "daqp_poses": n_daqp, "highs_poses": n_highs, "few": args.few,
              "repeats": args.repeats, "seed": args.seed, "quick": args.quick,
              "warm_s": warm_s, "loadavg_start": list(load0),
              "loadavg_end": list(os.getloadavg()), "threads": os.cpu_count()}
    path = write_results("kernels_lp", rows, params)
    print(f"load average {load0[0]:.2f} -> {os.getloadavg()[0]:.2f}; results in {path}")


if __name__ == "__main__":
    main()
