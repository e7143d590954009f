"""Benchmark of the compiled min 2-norm kernel (``qp`` rows) against a direct DAQP loop.

Workloads (issue 12):

* ``m2_square``: m = 2, n = 4, ``--n-poses`` random poses inside the paper's square (1 cm from
  its sides), random unit forces, bounds 0.1..10 N;
* ``m3_spidar``: m = 3, n = 8, a point robot with anchors at the corners of a 1 m cube centred
  at the origin, poses in the inner 0.8 m cube, random forces (normal, 8 N), bounds 1..10 N
  (binding);
* ``m6_cogiro``: m = 6, n = 8, CoGiRo's anchors and attachments (issue 11, the LIRMM survey),
  poses x, y in [-2, 2] m, z in [1, 3] m, Euler angles within 10 deg, the holding wrench of
  91.058 kg (COM (-0.034, -0.013, 0.264) m) plus uniform random +-600 N / +-200 N m, bounds
  100..5000 N.

Per workload, in one run: the kernel's rate on all poses (best of ``--repeats``, both cores),
its CPU time per pose (all threads; less sensitive to other jobs on the machine than the
wall-clock rate) and on one thread (``norm2._solve_range`` over all poses in one call, best of
``--repeats``),
``daqp.solve`` in a Python loop on the first ``--daqp-poses`` poses (same problem: identity
Hessian, the bounds and ``S t = w``), the ratio, the status agreement and largest tension
difference with DAQP on that subset; for m = 2 also today's NumPy kernel
``batch.min_norm2`` (``tests/oracles/batch2.py``).
Single-pose latency: the median of ``--latency-calls`` calls of
``solve_norm2`` on one pose (m = 2 and m = 6), next to one bare ``daqp.solve``.

Run ``python benchmarks/bench_kernels.py [--n-poses 1000000] [--quick]``; results are written
with :func:`results_io.write_results` to ``benchmarks/results/kernels_qp.json``.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation

from cddr_opt.allocation.kernels import norm2, solve_norm2
from cddr_opt.allocation.status import INFEASIBLE, OPTIMAL

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
sys.path.insert(0, os.path.join(os.path.dirname(_HERE), "tests"))
from oracles import batch2 as batch  # noqa: E402  (today's 2-row NumPy kernels, test oracles)
from results_io import write_results  # noqa: E402

COGIRO_A = np.array([
    (-7.1775, -5.4361, 5.3911), (-7.4594, -5.1504, 5.3999), (-7.3911, 5.1940, 5.3976),
    (-7.1026, 5.4753, 5.4094), (7.2398, 5.3759, 5.4093), (7.5208, 5.0851, 5.4200),
    (7.4461, -5.2539, 5.3874), (7.1608, -5.5342, 5.3973)])
COGIRO_B = np.array([
    (0.5032, -0.4928, 0), (-0.5097, 0.3508, 0.9976), (-0.5032, -0.2700, 0),
    (0.4960, 0.3561, 0.9996), (-0.5032, 0.4928, 0), (0.4998, -0.3404, 0.9991),
    (0.5021, 0.2750, -0.0007), (-0.5045, -0.3463, 0.9976)])
COGIRO_MASS, COGIRO_COM = 91.058, np.array([-0.034, -0.013, 0.264])


# ---------------------------------------------------------------------------- workloads
def square(N: int, rng: np.random.Generator):
    """Paper square (anchors at (+-0.5, +-0.5) m), poses 1 cm inside, unit forces."""
    anchors = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    x = rng.uniform(-0.49, 0.49, (N, 2))
    u = anchors[None] - x[:, None]  # (N, n, 2)
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    ang = rng.uniform(0, 2 * np.pi, N)
    return (np.ascontiguousarray(u.transpose(0, 2, 1)),
            np.column_stack([np.cos(ang), np.sin(ang)]), 0.1, 10.0)


def spidar(N: int, rng: np.random.Generator):
    corners = np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)
                        for sz in (-0.5, 0.5)])
    p = rng.uniform(-0.4, 0.4, (N, 3))
    u = corners[None] - p[:, None]
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    return np.ascontiguousarray(u.transpose(0, 2, 1)), rng.normal(size=(N, 3)) * 8.0, 1.0, 10.0


def cogiro(N: int, rng: np.random.Generator):
    p = np.column_stack([rng.uniform(-2, 2, N), rng.uniform(-2, 2, N), rng.uniform(1, 3, N)])
    R = Rotation.from_euler("XYZ", rng.uniform(-10, 10, (N, 3)), degrees=True).as_matrix()
    Rb = np.einsum("pij,nj->pni", R, COGIRO_B)  # (N, n, 3)
    u = COGIRO_A[None] - (p[:, None] + Rb)
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    S = np.concatenate([u, np.cross(Rb, u)], axis=2).transpose(0, 2, 1)
    g = np.array([0.0, 0.0, -9.81]) * COGIRO_MASS
    moment = np.cross(np.einsum("pij,j->pi", R, COGIRO_COM), g)
    hold = -np.concatenate([np.broadcast_to(g, (N, 3)), moment], axis=1)  # S t = -gravity
    dist = np.concatenate([rng.uniform(-600, 600, (N, 3)), rng.uniform(-200, 200, (N, 3))], 1)
    return np.ascontiguousarray(S), hold + dist, 100.0, 5000.0


# ---------------------------------------------------------------------------- baselines
def daqp_loop(S, F, lo: float, hi: float):
    """``daqp.solve`` pose by pose: min |t|^2 / 2 s.t. S t = w, lo <= t <= hi."""
    import daqp

    N, m, n = S.shape
    H, c = np.eye(n), np.zeros(n)
    sense = np.array([0] * n + [5] * m, dtype=np.int32)
    lo_v, hi_v = np.full(n, lo), np.full(n, hi)
    T = np.full((N, n), np.nan)
    t0 = time.perf_counter()
    for i in range(N):
        x, _, flag, _ = daqp.solve(H, c, S[i], np.concatenate([hi_v, F[i]]),
                                   np.concatenate([lo_v, F[i]]), sense)
        if flag == 1:
            T[i] = x
    return time.perf_counter() - t0, T


def best_of(fn, repeats: int):
    best, out = np.inf, None
    for _ in range(repeats):
        gc.collect()
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def cpu_one_thread(S, F, lo: float, hi: float, repeats: int) -> float:
    """CPU time [us] per pose of the compiled range routine in this thread, best of ``repeats``.

    ``norm2._solve_range`` over all poses in one call (no thread pool): the measure the team
    uses on a shared machine (CPU time of one thread is less sensitive to other jobs than a
    wall-clock rate; rate on 2 threads ~= 2 / this value M poses/s).
    """
    N, m, n = S.shape
    row = np.ones((1, n))
    args = (S, F, lo * row, hi * row, row, 0.0 * row, norm2._NO_DUAL[m], norm2.DEFAULT_TOL,
            norm2.DEFAULT_MAX_ITER, np.empty((N, n)), np.empty(N, dtype=np.int8), np.empty(N),
            np.empty((N, m)), np.empty(N, dtype=np.int64), np.empty(N), np.empty((N, m)),
            norm2._M_TAGS[m])
    best = np.inf
    for _ in range(repeats):
        gc.collect()
        c0 = time.process_time()
        norm2._solve_range(0, N, *args)
        best = min(best, time.process_time() - c0)
    return best / N * 1e6


def latency(S1, F1, lo, hi, calls: int) -> tuple[float, float]:
    """Median [us] of ``solve_norm2`` on one pose, and of one bare ``daqp.solve``."""
    import daqp

    solve_norm2(S1, F1, lo, hi)
    ts = []
    for _ in range(calls):
        t0 = time.perf_counter()
        solve_norm2(S1, F1, lo, hi)
        ts.append(time.perf_counter() - t0)
    _, m, n = S1.shape
    H, c = np.eye(n), np.zeros(n)
    sense = np.array([0] * n + [5] * m, dtype=np.int32)
    bu = np.concatenate([np.full(n, hi), F1[0]])
    bl = np.concatenate([np.full(n, lo), F1[0]])
    td = []
    for _ in range(calls):
        t0 = time.perf_counter()
        daqp.solve(H, c, S1[0], bu, bl, sense)
        td.append(time.perf_counter() - t0)
    return float(np.median(ts) * 1e6), float(np.median(td) * 1e6)


# ---------------------------------------------------------------------------- main
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-poses", type=int, default=1_000_000)
    ap.add_argument("--daqp-poses", type=int, default=20_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--latency-calls", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="100k poses, 2k DAQP poses")
    args = ap.parse_args()
    if args.quick:
        args.n_poses, args.daqp_poses, args.latency_calls = 100_000, 2_000, 300
    rng = np.random.default_rng(args.seed)
    rows = []
    load = os.getloadavg()[0]
    for name, make, floor, ratio_floor in (("m2_square", square, 5e6, 25.0),
                                           ("m3_spidar", spidar, 2e6, None),
                                           ("m6_cogiro", cogiro, 1e6, 6.0)):
        S, F, lo, hi = make(args.n_poses, rng)
        N, m, n = S.shape
        c0 = time.process_time()
        w0 = time.perf_counter()
        solve_norm2(S[:1], F[:1], lo, hi)  # compile or load from the cache
        first = time.perf_counter() - w0
        first_cpu = time.process_time() - c0
        t_k, res = best_of(lambda S=S, F=F, lo=lo, hi=hi: solve_norm2(S, F, lo, hi),
                           args.repeats)
        c0 = time.process_time()
        solve_norm2(S, F, lo, hi)
        cpu_us = (time.process_time() - c0) / N * 1e6  # CPU time of all threads, per pose
        cpu_1t = cpu_one_thread(S, F, lo, hi, args.repeats)
        k = min(args.daqp_poses, N)
        t_d, T_d = daqp_loop(S[:k], F[:k], lo, hi)
        ok_d = np.isfinite(T_d[:, 0])
        ok_k = res.status[:k] == OPTIMAL
        both = ok_d & ok_k
        diff = np.abs(res.tensions[:k][both] - T_d[both]).max() if both.any() else np.nan
        rate, rate_d = N / t_k, k / t_d
        row = {
            "workload": name, "m": m, "n": n, "n_poses": N, "t_min": lo, "t_max": hi,
            "kernel_s": t_k, "kernel_poses_per_s": rate, "kernel_cpu_us_per_pose": cpu_us,
            "kernel_cpu_us_per_pose_one_thread": cpu_1t,
            "daqp_poses": k, "daqp_poses_per_s": rate_d, "ratio_vs_daqp": rate / rate_d,
            "optimal_fraction": float(np.mean(res.status == OPTIMAL)),
            "infeasible_fraction": float(np.mean(res.status == INFEASIBLE)),
            "failed": int(np.sum((res.status != OPTIMAL) & (res.status != INFEASIBLE))),
            "status_agreement_daqp": float(np.mean(ok_d == ok_k)),
            "max_abs_diff_daqp_N": diff,
            "mean_iterations": float(res.iterations.mean()),
            "max_certificate": float(np.max(res.certificate[res.status == OPTIMAL])),
            "first_call_s": first, "first_call_cpu_s": first_cpu,
            "floor_poses_per_s": floor, "meets_rate_floor": bool(rate >= floor),
            "floor_ratio_vs_daqp": ratio_floor,
            "meets_ratio_floor": None if ratio_floor is None else bool(rate / rate_d
                                                                       >= ratio_floor),
        }
        if m == 2:
            t_b, ref = best_of(lambda S=S, F=F, lo=lo, hi=hi: batch.min_norm2(S, F, lo, hi),
                               1)
            row["numpy_batch_poses_per_s"] = N / t_b
            row["ratio_vs_numpy_batch"] = t_b / t_k
            row["status_equal_numpy_batch"] = bool(np.array_equal(ref.status, res.status))
            okb = ref.status == OPTIMAL
            row["max_abs_diff_numpy_batch_N"] = float(
                np.abs(ref.tensions[okb] - res.tensions[okb]).max())
        if m in (2, 6):
            lat, lat_d = latency(S[:1], F[:1], lo, hi, args.latency_calls)
            row["single_pose_median_us"] = lat
            row["daqp_single_median_us"] = lat_d
            row["floor_single_us"] = 5.0 if m == 2 else 10.0
            row["meets_single_floor"] = bool(lat <= row["floor_single_us"])
        rows.append(row)
        print({k_: (float(f"{v:.4g}") if isinstance(v, float) else v) for k_, v in row.items()},
              flush=True)
    params = {"n_poses": args.n_poses, "daqp_poses": args.daqp_poses,
              "repeats": args.repeats, "latency_calls": args.latency_calls, "seed": args.seed,
              "load_average_1min_at_start": load,
              "load_average_1min_at_end": os.getloadavg()[0]}
    path = write_results("kernels_qp", rows, params)
    print(f"written {path}")


if __name__ == "__main__":
    main()
