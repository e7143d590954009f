"""End-to-end batch rate of ``allocate(robot, Q, W, "qp"/"lp")``, against a ``daqp.solve`` loop.

    python benchmarks/bench_allocate.py [--n-poses 1000000] [--daqp-poses 20000] [--quick]

What a user's batch call costs from the robot's poses to the verified answers (geometry, input
check, unit scale, kernel, scale back, verification, the :class:`~cddr_opt.Allocation`: the
compiled driver of :mod:`cddr_opt.allocation.kernels.pose` on every core), on three robots:

* ``m2_square``: the paper's square (m = 2, n = 4), poses 1 cm inside the anchors, unit forces
  in random directions, bounds 0.1..10 N (issue 12's floor: >= 3 M poses/s for ``qp``);
* ``m3_spidar``: the spidar preset (m = 3, n = 8, anchors at the corners of a 1 m cube), poses
  within +-0.4 m of the centre, wrenches N(0, 8 N) per component, bounds 1..10 N (binding);
* ``m6_cogiro``: the CoGiRo preset (m = 6, n = 8), poses in its workspace with tilts up to
  +-0.05 rad, holding wrench plus uniform +-600 N / +-200 N m, its limits 100..5000 N.

Each case reports the best of ``--repeats`` runs: wall time (the rate in M poses/s, on every
core the process may use) and CPU time per pose (all threads; on a loaded machine the CPU time
is the steadier number: rate on k free cores ~= k / CPU us per pose). The baseline, in the same
run, is ``daqp.solve`` in a Python loop on the first ``--daqp-poses`` poses (the same QP:
minimum 2-norm, bounds and ``S t = w``, its structure matrices computed outside the timed
loop); ``ratio_vs_daqp`` is the rate of ``allocate`` over the loop's rate (for ``lp`` too: the
loop is the same QP baseline). The statuses of ``allocate`` on the loop's poses are compared
with DAQP's (optimal where DAQP finds a solution). Results, with the load average of the run,
go to ``benchmarks/results/allocate.json``.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from results_io import write_results

from cddr_opt import CableRobot, allocate

#: Issue 12's floor of the end-to-end qp rate [poses/s] (m = 2 only).
FLOORS = {"m2_square": 3e6}


def square(N: int, rng: np.random.Generator):
    """Paper square, poses 1 cm inside the anchors, unit forces, bounds 0.1..10 N."""
    robot = CableRobot.paper_square()
    half = 0.329 - 0.01
    Q = rng.uniform(-half, half, (N, 2))
    ang = rng.uniform(0.0, 2.0 * np.pi, N)
    return robot, Q, np.column_stack([np.cos(ang), np.sin(ang)]), 0.1, 10.0


def spidar(N: int, rng: np.random.Generator):
    """Spidar (cube corners), poses within +-0.4 m, random wrenches, bounds 1..10 N."""
    robot = CableRobot.preset("spidar")
    return robot, rng.uniform(-0.4, 0.4, (N, 3)), rng.normal(size=(N, 3)) * 8.0, 1.0, 10.0


def cogiro(N: int, rng: np.random.Generator):
    """CoGiRo: holding wrench plus +-600 N / +-200 N m, its own limits."""
    robot = CableRobot.preset("cogiro")
    Q = np.zeros((N, 6))
    Q[:, :3] = rng.uniform(-1.0, 1.0, (N, 3)) * [2.0, 1.5, 0.5] + [0.0, 0.0, 2.0]
    Q[:, 3:] = rng.uniform(-0.05, 0.05, (N, 3))
    W = robot.holding_wrench(Q) + rng.uniform(-1, 1, (N, 6)) * [600, 600, 600, 200, 200, 200]
    return robot, Q, W, 100.0, 5000.0


def daqp_loop(S: np.ndarray, F: np.ndarray, lo: float, hi: float) -> tuple[float, np.ndarray]:
    """Wall time of ``daqp.solve`` pose by pose (min |t|^2 / 2, S t = w, bounds), and success."""
    import daqp

    N, m, n = S.shape
    H, c = np.eye(n), np.zeros(n)
    sense = np.array([0] * n + [5] * m, dtype=np.int32)
    lo_v, hi_v = np.full(n, lo), np.full(n, hi)
    found = np.zeros(N, dtype=bool)
    t0 = time.perf_counter()
    for i in range(N):
        _, _, flag, _ = daqp.solve(H, c, S[i], np.concatenate([hi_v, F[i]]),
                                   np.concatenate([lo_v, F[i]]), sense)
        found[i] = flag == 1
    return time.perf_counter() - t0, found


def best_of(fn, repeats: int) -> tuple[float, float, object]:
    """Best wall time [s], best CPU time [s] (all threads) and the last result of ``fn``."""
    wall, cpu, out = np.inf, np.inf, None
    for _ in range(repeats):
        out = None
        gc.collect()
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-poses", type=int, default=1_000_000)
    ap.add_argument("--daqp-poses", type=int, default=20_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="100k poses, 2k DAQP poses")
    args = ap.parse_args()
    if args.quick:
        args.n_poses, args.daqp_poses = 100_000, 2_000
    rng = np.random.default_rng(args.seed)
    load0 = os.getloadavg()[0]
    rows = []
    for name, make in (("m2_square", square), ("m3_spidar", spidar), ("m6_cogiro", cogiro)):
        robot, Q, W, lo, hi = make(args.n_poses, rng)
        N, m, n = Q.shape[0], robot.dof, robot.n_cables
        k = min(args.daqp_poses, N)
        S = robot.structure_matrix(Q[:k])
        t_d, found = daqp_loop(S, W[:k], lo, hi)
        rate_d = k / t_d
        for method in ("qp", "lp"):
            allocate(robot, Q[:8], W[:8], method, lo, hi)  # compile or load from the cache
            case = (robot, Q, W, method, lo, hi)
            wall, cpu, res = best_of(lambda c=case: allocate(*c), args.repeats)
            rate = N / wall
            opt = np.asarray(res.status[:k] == "optimal")
            row = {"workload": name, "m": m, "n": n, "call": f"allocate(robot, Q, W, '{method}')",
                   "n_poses": N, "seconds": wall, "poses_per_s": rate,
                   "cpu_us_per_pose": cpu / N * 1e6,
                   "daqp_poses": k, "daqp_poses_per_s": rate_d, "ratio_vs_daqp": rate / rate_d,
                   "optimal_fraction": float(np.mean(res.status == "optimal")),
                   "status_agreement_daqp": float(np.mean(opt == found)),
                   "retried": int(res.extras["retried"])}
            if method == "qp" and name in FLOORS:
                row["floor_poses_per_s"] = FLOORS[name]
            rows.append(row)
    load = [load0, os.getloadavg()[0]]
    path = write_results("allocate", rows, {"n_poses": args.n_poses,
                                            "daqp_poses": args.daqp_poses,
                                            "repeats": args.repeats, "seed": args.seed,
                                            "load_average_1min": load, "cpus": os.cpu_count()})
    print(f"# allocate end to end, {args.n_poses} poses a workload (best of {args.repeats}; "
          f"1-min load average {load[0]:.1f} -> {load[1]:.1f}); written to {path}")
    print("| workload | call | M poses/s | CPU us/pose | x DAQP loop | optimal | agree DAQP |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['workload']} (m={r['m']}, n={r['n']}) | {r['call']} | "
              f"{r['poses_per_s'] / 1e6:.2f} | {r['cpu_us_per_pose']:.3f} | "
              f"{r['ratio_vs_daqp']:.1f} | {r['optimal_fraction']:.3f} | "
              f"{r['status_agreement_daqp']:.4f} |")


if __name__ == "__main__":
    main()
