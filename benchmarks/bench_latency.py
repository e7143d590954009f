"""Single-pose latency of ``allocate`` (a control loop's call), against DAQP on the same pose.

    python benchmarks/bench_latency.py [--poses 200] [--seed 3] [--general]

Two robots: the paper's square (m = 2, n = 4; random pose inside it, random unit force, t in
[0.1, 10] N) and CoGiRo (m = 6, n = 8; random pose near the centre, holding wrench plus a random
+-600 N / +-200 N m wrench, the robot's own limits 100..5000 N). For each of ``--poses`` poses
the best of 3 repeats of 30 calls is that pose's time; the table reports the median and the
90th percentile over the poses of ``allocate(robot, q, w, "qp")`` and ``"lp"`` end to end
(geometry, unit scale, kernel, verification: one compiled call of the robot driver of
:mod:`cddr_opt.allocation.kernels.pose`, the driver a batch runs on blocks of poses),
and of one bare ``daqp.solve`` call on the same QP in the same run (the baseline, its
constraint vectors built outside the timed call; the ratio is the median of allocate over the
median of DAQP). Results, with the load average during the run, are written to
``benchmarks/results/latency.json``.

``--general`` times instead the general path of ``allocate`` for one pose
(:func:`~cddr_opt.allocation.problem.build_problem`, the method, the verification): the
methods of :data:`GENERAL_CALLS` (``qp`` with DAQP per pose, ``lp`` with a ``verify_tol``,
``linf``, ``pinv``, the paper's method on the square, ``closed-form``, ``polygon``,
``margin``, ``puncture``), next to the same ``daqp.solve`` baseline, with the CPU time per call
(``time.process_time``, best of 3 repeats of 30 calls per pose; the machine may be shared),
written to ``benchmarks/results/latency_general.json``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from results_io import write_results

from cddr_opt import CableRobot, allocate

#: The general-path calls of ``--general``: the call's arguments, method, options.
GENERAL_CALLS = (
    ("'qp', solver='daqp'", "qp", {"solver": "daqp"}),
    ("'lp', verify_tol=1e-8", "lp", {"verify_tol": 1e-8}),
    ("'linf'", "linf", {}),
    ("'pinv'", "pinv", {}),
    ("'paper'", "paper", {}),
    ("'closed-form'", "closed-form", {}),
    ("'polygon'", "polygon", {}),
    ("'margin'", "margin", {}),
    ("'puncture'", "puncture", {}),
)


def per_pose_times(fn, items, number=30, repeat=3, clock=timeit.default_timer) -> np.ndarray:
    return np.array([min(timeit.Timer(lambda a=a: fn(*a), timer=clock).repeat(repeat, number))
                     / number * 1e6 for a in items])


def workload(name: str, N: int, rng: np.random.Generator):
    """Poses, wrenches and bounds of one robot."""
    if name == "square":
        sq = CableRobot.paper_square()  # with limits 0.1..10 N, as DAQP's problem
        robot = CableRobot(sq.anchors, name="square", t_min=0.1, t_max=10.0)
        half = 0.329 - 0.01
        Q = rng.uniform(-half, half, (N, 2))
        ang = rng.uniform(0.0, 2.0 * np.pi, N)
        W = np.column_stack([np.cos(ang), np.sin(ang)])
        return robot, Q, W, np.full(robot.n_cables, 0.1), np.full(robot.n_cables, 10.0)
    robot = CableRobot.preset("cogiro")
    Q = np.zeros((N, 6))
    Q[:, :3] = rng.uniform(-1.0, 1.0, (N, 3)) * [2.0, 1.5, 0.5] + [0.0, 0.0, 2.0]
    Q[:, 3:] = rng.uniform(-0.05, 0.05, (N, 3))
    W = robot.holding_wrench(Q) + rng.uniform(-1, 1, (N, 6)) * [600, 600, 600, 200, 200, 200]
    return robot, Q, W, robot.t_min, robot.t_max


def daqp_times(S: np.ndarray, W: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               clock=timeit.default_timer) -> np.ndarray:
    import daqp

    n, m = S.shape[2], S.shape[1]
    H, c = np.eye(n), np.zeros(n)
    sense = np.array([0] * n + [5] * m, dtype=np.int32)  # bounds, then m equalities

    def call(Sp, upper, lower):
        return daqp.solve(H, c, Sp, upper, lower, sense)

    # the constraint vectors built outside the timed call: one bare solve
    return per_pose_times(call, [(np.ascontiguousarray(Sp), np.concatenate([hi, wp]),
                                  np.concatenate([lo, wp])) for Sp, wp in zip(S, W, strict=True)],
                          clock=clock)


def general_rows(poses: int, rng: np.random.Generator) -> list[dict]:
    """CPU time a call of the general path for each method of :data:`GENERAL_CALLS`."""
    from cddr_opt.allocation.registry import method_info

    rows = []
    for name in ("square", "cogiro"):
        robot, Q, W, lo, hi = workload(name, poses, rng)
        S = robot.structure_matrix(Q)
        d_us = daqp_times(S, W, np.asarray(lo, float), np.asarray(hi, float), time.process_time)
        d_med = float(np.median(d_us))
        rows.append({"robot": name, "m": robot.dof, "n": robot.n_cables,
                     "call": "daqp.solve (baseline)", "median_us": d_med,
                     "p90_us": float(np.percentile(d_us, 90)), "ratio_vs_daqp": 1.0})
        for label, method, options in GENERAL_CALLS:
            if not method_info(method).serves(robot.dof, robot.n_cables):
                continue

            def call(q, w, m=method, o=options, r=robot):
                return allocate(r, q, w, m, **o)

            call(Q[0], W[0])  # load what the method compiles or imports once
            us = per_pose_times(call, list(zip(Q, W, strict=True)), clock=time.process_time)
            rows.append({"robot": name, "m": robot.dof, "n": robot.n_cables,
                         "call": f"allocate(robot, q, w, {label})",
                         "median_us": float(np.median(us)),
                         "p90_us": float(np.percentile(us, 90)),
                         "ratio_vs_daqp": float(np.median(us)) / d_med})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=200)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--general", action="store_true",
                    help="time the general path of allocate (other methods and options)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.general:
        load0 = os.getloadavg()[0]
        rows = general_rows(args.poses, rng)
        load = [load0, os.getloadavg()[0]]
        path = write_results("latency_general", rows, {
            "poses": args.poses, "seed": args.seed, "number": 30, "repeat": 3,
            "clock": "process_time", "load_average_1min": load, "cpus": os.cpu_count()})
        print(f"# general-path single-pose CPU time, {args.poses} poses per robot (best of 3 x "
              f"30 calls per pose; 1-min load average {load[0]:.1f} -> {load[1]:.1f}); "
              f"written to {path}")
        _print_table(rows)
        return
    load0 = os.getloadavg()[0]
    rows = []
    for name in ("square", "cogiro"):
        robot, Q, W, lo, hi = workload(name, args.poses, rng)
        S = robot.structure_matrix(Q)
        for method in ("qp", "lp"):
            allocate(robot, Q[0], W[0], method)  # load the compiled kernel once
        d_us = daqp_times(S, W, np.asarray(lo, float), np.asarray(hi, float))
        d_med = float(np.median(d_us))
        rows.append({"robot": name, "m": robot.dof, "n": robot.n_cables,
                     "call": "daqp.solve (baseline)", "median_us": d_med,
                     "p90_us": float(np.percentile(d_us, 90)), "ratio_vs_daqp": 1.0})
        for method in ("qp", "lp"):
            us = per_pose_times(lambda q, w, m=method, r=robot: allocate(r, q, w, m),
                                list(zip(Q, W, strict=True)))
            rows.append({"robot": name, "m": robot.dof, "n": robot.n_cables,
                         "call": f"allocate(robot, q, w, '{method}')",
                         "median_us": float(np.median(us)),
                         "p90_us": float(np.percentile(us, 90)),
                         "ratio_vs_daqp": float(np.median(us)) / d_med})
    load = [load0, os.getloadavg()[0]]
    path = write_results("latency", rows, {"poses": args.poses, "seed": args.seed,
                                           "number": 30, "repeat": 3,
                                           "load_average_1min": load, "cpus": os.cpu_count()})
    print(f"# single-pose latency, {args.poses} poses per robot (best of 3 x 30 calls per "
          f"pose; 1-min load average {load[0]:.1f} -> {load[1]:.1f}); written to {path}")
    _print_table(rows)


def _print_table(rows: list[dict]) -> None:
    print("| robot | call | median [us] | p90 [us] | median / DAQP |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['robot']} (m={r['m']}, n={r['n']}) | {r['call']} | {r['median_us']:.1f} | "
              f"{r['p90_us']:.1f} | {r['ratio_vs_daqp']:.1f} |")


if __name__ == "__main__":
    main()
