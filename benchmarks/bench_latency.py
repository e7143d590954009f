"""Single-pose latency of ``allocate`` (a control loop's call), against DAQP on the same pose.

    python benchmarks/bench_latency.py [--poses 200] [--seed 3]

For each of ``--poses`` random poses inside the paper's square robot (random unit force,
t in [0.1, 10] N) the best of 3 repeats of 30 calls is taken as that pose's time; the table
reports the median and the 90th percentile over the poses, for list and NumPy inputs, and the
same statistics of one direct ``daqp.solve`` call on the same QP (a lower bound for any
Python-level call into a compiled solver).
"""

from __future__ import annotations

import argparse
import timeit

import numpy as np

from cddr_opt import CableRobot, allocate

T_MIN, T_MAX = 0.1, 10.0


def per_pose_times(fn, items, number=30, repeat=3) -> np.ndarray:
    return np.array([min(timeit.repeat(lambda a=a: fn(*a), number=number, repeat=repeat))
                     / number * 1e6 for a in items])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=200)
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    robot = CableRobot.paper_square()
    rng = np.random.default_rng(args.seed)
    half = 0.329 - 0.01
    X = rng.uniform(-half, half, (args.poses, 2))
    ang = rng.uniform(0.0, 2.0 * np.pi, args.poses)
    F = np.column_stack([np.cos(ang), np.sin(ang)])
    rows = []
    for method in ("qp", "lp"):
        for kind in ("list", "ndarray"):
            items = [(x.tolist(), f.tolist()) if kind == "list" else (x, f)
                     for x, f in zip(X, F, strict=True)]
            us = per_pose_times(lambda x, f, m=method: allocate(robot, x, f, m, T_MIN, T_MAX),
                                items)
            rows.append((f"allocate(robot, x, f, '{method}') with {kind} inputs", us))
    try:
        import daqp

        S = robot.structure_matrix(X)
        n = robot.n_cables
        H, c = np.eye(n), np.zeros(n)
        lo, hi = np.full(n, T_MIN), np.full(n, T_MAX)
        sense = np.array([0] * n + [5, 5], dtype=np.int32)  # bounds, then 2 equalities

        def daqp_call(Sp, fp):
            return daqp.solve(H, c, Sp, np.concatenate([hi, fp]), np.concatenate([lo, fp]),
                              sense)

        us = per_pose_times(daqp_call, [(np.ascontiguousarray(Sp), fp)
                                        for Sp, fp in zip(S, F, strict=True)])
        rows.append(("daqp.solve on the same QP (reference)", us))
    except ImportError:  # pragma: no cover - DAQP is a dependency
        pass
    print(f"# single-pose latency, {args.poses} poses of the square robot, t in [{T_MIN}, "
          f"{T_MAX}] N (best of 3 x 30 calls per pose)")
    print("| call | median [us] | p90 [us] |")
    print("|---|---|---|")
    for name, us in rows:
        print(f"| {name} | {np.median(us):.1f} | {np.percentile(us, 90):.1f} |")


if __name__ == "__main__":
    main()
