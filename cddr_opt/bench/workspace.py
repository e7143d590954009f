"""``cddr-bench workspace``: workspace maps of a planar cable robot.

Evaluates the statics (wrench-closure) workspace of a preset or a robot file on a grid over the
anchors' bounding box and reports its area as a fraction of the base polygon.
"""

from __future__ import annotations

import argparse

import numpy as np

from ..robot import CableRobot
from .report import Report, Table, environment_metadata

HELP = "workspace maps: statics, wrench-feasible and capacity-margin (area fractions, PNGs)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_mutually_exclusive_group()
    g.add_argument("--robot-preset", choices=("triangle", "square"), default="square",
                   help="one of the paper's robots (default: square)")
    g.add_argument("--robot", metavar="FILE", default=None,
                   help="a robot model file (TOML or JSON, see CableRobot.save)")
    parser.add_argument("--grid", type=int, default=200, metavar="N",
                        help="grid points per axis (default: 200)")


def run(args: argparse.Namespace) -> Report:
    robot = CableRobot.load(args.robot) if args.robot else CableRobot.preset(args.robot_preset)
    if args.grid < 2:
        raise ValueError(f"--grid must be at least 2, got {args.grid}")
    lo, hi = robot.anchors.min(axis=0), robot.anchors.max(axis=0)
    n = args.grid
    xs = lo[0] + (np.arange(n) + 0.5) * (hi[0] - lo[0]) / n
    ys = lo[1] + (np.arange(n) + 0.5) * (hi[1] - lo[1]) / n
    X = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    inside = robot.in_statics_workspace(X)
    from scipy.spatial import ConvexHull

    cell = (hi[0] - lo[0]) * (hi[1] - lo[1]) / n**2
    area = ConvexHull(robot.anchors).volume
    t = Table("areas", "Workspace areas (fraction of the base polygon)",
              ["workspace", "area_m2", "fraction"])
    t.add(workspace="statics", area_m2=float(inside.sum() * cell),
          fraction=float(inside.sum() * cell / area))
    meta = environment_metadata(robot=robot.name, grid=n)
    return Report("workspace", meta, [t])
