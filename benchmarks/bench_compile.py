"""What the first ``allocate`` call costs: numba compilation cold, and loading from its cache.

Issue 12: "state what the first call costs to compile, keep it under 10 s for qp + lp at one m,
cached for later processes (under 50 ms)". For each robot (square m = 2, spidar m = 3, cogiro
m = 6) this benchmark starts fresh Python processes with an empty numba cache directory
(``NUMBA_CACHE_DIR``, so nothing compiled earlier is reused) and, in each, times with
``time.process_time()`` (CPU seconds of the process, all threads):

* ``import``: ``import cddr_opt``;
* ``numba start-up``: the process's first compiled call, ``robot.structure_matrix`` of one pose
  (numba initialises its typing and target contexts on the first dispatch of any compiled
  function, about 0.3 s once per process, then loads or compiles the geometry kernel);
* ``qp one pose``, then ``lp one pose``: the first ``allocate(robot, q, w, method)`` of one pose;
* ``qp batch``, then ``lp batch``: the first ``allocate`` of a 10,000-pose batch (the batch
  path; what the one-pose call compiled already is reused).

The first process compiles (``cold``); a second process on the same cache directory loads the
compiled code (``cached``). ``qp + lp`` sums the four calls. The floors are the issue's: 10 s
cold and 50 ms cached for qp + lp at one m.

Run ``python benchmarks/bench_compile.py [--robots square spidar cogiro]``; results are written
with :func:`results_io.write_results` to ``benchmarks/results/compile.json``. The cold runs take
their compile time in CPU (about a minute per robot on the 2-core development machine).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from results_io import write_results

COLD_FLOOR_S = 10.0
CACHED_FLOOR_S = 0.05

#: Run in the child process: prints one JSON object of CPU seconds.
CHILD = r"""
import json, sys, time
t0 = time.process_time()
import numpy as np
import cddr_opt
from cddr_opt import CableRobot, allocate
out = {"import": time.process_time() - t0}
name = sys.argv[1]
robot = CableRobot.paper_square() if name == "square" else CableRobot.preset(name)
rng = np.random.default_rng(0)
c = robot.centroid
if robot.dof == 2:
    Q = c + rng.uniform(-0.1, 0.1, (10_000, 2))
    W = rng.normal(size=(10_000, 2))
    lo, hi = 0.1, 10.0
elif robot.dof == 3:
    Q = c + rng.uniform(-0.1, 0.1, (10_000, 3))
    W = rng.normal(size=(10_000, 3))
    lo, hi = 0.1, 10.0
else:
    Q = np.column_stack([np.zeros((10_000, 2)), np.full(10_000, 2.0), np.zeros((10_000, 3))])
    Q[:, :3] += rng.uniform(-0.2, 0.2, (10_000, 3))
    W = robot.holding_wrench(Q)
    lo, hi = 100.0, 5000.0
t = time.process_time()
robot.structure_matrix(Q[:1])  # numba's one-off start-up, with the cached geometry kernel
out["numba start-up"] = time.process_time() - t
for label, q, w in (("one pose", Q[0], W[0]), ("batch", Q, W)):
    for method in ("qp", "lp"):
        t = time.process_time()
        res = allocate(robot, q, w, method, t_min=lo, t_max=hi)
        out[f"{method} {label}"] = time.process_time() - t
        assert np.all(np.asarray(res.feasible)), (method, label)
print(json.dumps(out))
"""


def run_child(robot: str, cache: str) -> dict[str, float]:
    """One fresh interpreter on the cache directory ``cache``: its CPU seconds per step."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    done = subprocess.run([sys.executable, "-c", CHILD, robot], env=env, check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="*", default=["square", "spidar", "cogiro"])
    args = ap.parse_args()
    rows = []
    for robot in args.robots:
        with tempfile.TemporaryDirectory(prefix="cddr-numba-") as cache:
            for phase in ("cold", "cached"):
                t = run_child(robot, cache)
                total = t["qp one pose"] + t["lp one pose"] + t["qp batch"] + t["lp batch"]
                floor = COLD_FLOOR_S if phase == "cold" else CACHED_FLOOR_S
                row = {"robot": robot, "phase": phase, "import_s": t["import"],
                       "numba_startup_s": t["numba start-up"],
                       "qp_one_pose_s": t["qp one pose"], "lp_one_pose_s": t["lp one pose"],
                       "qp_batch_s": t["qp batch"], "lp_batch_s": t["lp batch"],
                       "qp_plus_lp_s": total, "floor_s": floor, "meets_floor": total <= floor}
                rows.append(row)
                print(f"{robot:7s} {phase:6s} import {t['import']:.2f} s, numba start-up "
                      f"{t['numba start-up']:.2f} s, qp + lp "
                      f"{total:.3f} s CPU (one pose {t['qp one pose']:.3f} + "
                      f"{t['lp one pose']:.3f}, batch {t['qp batch']:.3f} + "
                      f"{t['lp batch']:.3f})", flush=True)
    write_results("compile", rows, {"robots": args.robots, "floor_cold_s": COLD_FLOOR_S,
                                    "floor_cached_s": CACHED_FLOOR_S})


if __name__ == "__main__":
    main()
