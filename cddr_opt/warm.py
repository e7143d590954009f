"""``python -m cddr_opt.warm``: compile (warm numba's on-disk cache of) every compiled kernel.

numba compiles a kernel on its first call in a process unless its on-disk cache (``cache=True``,
``NUMBA_CACHE_DIR``; see :mod:`cddr_opt._numba_cache`) holds it already, and it compiles one
specialisation per combination of argument types (dtype, dimensions, layout and the read-only
flag). :func:`warm` makes one small call through the public API of every layer that has
compiled code, so the specialisations it compiles are the ones a user's calls reach:

* allocation: every kernel for every wrench dimension
  (:func:`cddr_opt.allocation.kernels.warm`) and the robot drivers of ``allocate``
  (:func:`cddr_opt.allocation.kernels.pose.warm`);
* geometry: :func:`cddr_opt.geometry.pose_geometry` for each motion pattern (2T, 3T, 1R2T,
  3R3T);
* statics: :func:`cddr_opt.statics.wrench_closure`;
* workspace: :func:`~cddr_opt.workspace.wrench.capacity_margin_any` (the direct and the
  null-space kernels), :func:`~cddr_opt.workspace.wrench.facet_normals` and
  :func:`~cddr_opt.workspace.interference.cable_distances`;
* dynamics: :func:`~cddr_opt.dynamics.simulate` (the integrator, the tension check),
  :func:`~cddr_opt.dynamics.inverse_dynamics`, :func:`~cddr_opt.dynamics.forward_dynamics` and
  the energies.

Cost on the development machine (2 shared cores, empty cache; CPU time of the compilations,
numba's ``numba:compile`` events as in ``benchmarks/profile_compile.py``): 145 s for the
allocation kernels, 27 s for the rest (the workspace margin kernels 11 s, the integrator 6 s);
180 s wall-clock for the whole command. A later run only loads the cache. CI runs this once
before the tests (``.ci/run``), and the test suite then compiles nothing it warmed.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

__all__ = ["main", "warm"]


def _warm_geometry_statics_workspace() -> None:
    """Geometry, statics and workspace kernels through their public functions."""
    from . import CableRobot
    from .geometry import make_pose, pose_geometry
    from .statics import wrench_closure
    from .workspace.interference import cable_distances
    from .workspace.wrench import WrenchSet, capacity_margin_any, facet_normals

    square = CableRobot.paper_square()
    for robot in (square, CableRobot.preset("spidar"), CableRobot.preset("kntu"),
                  CableRobot.preset("cogiro")):
        q = np.array(make_pose(robot, robot.centroid), dtype=float)
        pose_geometry(robot, q)
        wrench_closure(robot, q)
        facet_normals(pose_geometry(robot, q[None, :]).S)
        box = WrenchSet.box(-np.ones(robot.dof), np.ones(robot.dof))
        capacity_margin_any(robot, q, box)
        cable_distances(robot, q)


def _warm_dynamics() -> None:
    """Dynamics kernels: one short simulation and the equations of motion."""
    from . import CableRobot, dynamics
    from .geometry import make_pose

    robot = CableRobot.preset("kntu")
    q = np.array(make_pose(robot, robot.centroid), dtype=float)
    sim = dynamics.simulate(robot, dynamics.Trajectory.quintic(q, q, 0.004), dt=1e-3)
    zero = np.zeros_like(q)
    dynamics.inverse_dynamics(robot, q, zero, zero)
    dynamics.forward_dynamics(robot, q, zero, sim.tensions[0])
    dynamics.kinetic_energy(robot, sim.q, sim.q_d)
    dynamics.potential_energy(robot, sim.q)


def warm(m: int | None = None) -> None:
    """Compile (or load from numba's on-disk cache) every kernel a user's calls reach.

    Parameters
    ----------
    m : int, optional
        Wrench dimension of the allocation kernels, 1..6 (the robot drivers: 2, 3, 6); None
        warms all of them. The geometry, statics, workspace and dynamics kernels serve every
        ``m`` with one compilation and are always warmed.

    Raises
    ------
    ValueError
        ``m`` not None and not an integer 1..6.
    """
    if m is not None and (type(m) is not int or not 1 <= m <= 6):
        raise ValueError(f"m must be a wrench dimension 1..6 or None, got {m!r}")
    from .allocation.kernels import pose
    from .allocation.kernels import warm as warm_allocation

    warm_allocation(m)
    pose.warm(m)
    _warm_geometry_statics_workspace()
    _warm_dynamics()


def _dimensions(argv: list[str]) -> list[int | None]:
    """Return the command's wrench dimensions (``[None]``: all); exit 2 on anything but 1..6."""
    ap = argparse.ArgumentParser(prog="python -m cddr_opt.warm",
                                 description="Compile (warm numba's cache of) every kernel.")
    ap.add_argument("m", nargs="*", type=int,
                    help="wrench dimensions 1..6 of the allocation kernels (default: all)")
    ms = ap.parse_args(argv).m
    for m in ms:  # (argparse's choices= rejects an empty list on Python < 3.12)
        if not 1 <= m <= 6:
            ap.error(f"argument m: {m} is not a wrench dimension 1..6")
    return list(ms) or [None]


def main(argv: list[str]) -> int:
    """Warm every kernel (allocation kernels for the wrench dimensions given, default all).

    Parameters
    ----------
    argv : list of str
        Wrench dimensions ``m`` of the allocation kernels (none: all).

    Returns
    -------
    int
        Exit status 0; the time taken is printed (argparse exits with status 2 on a
        dimension that is not 1..6).
    """
    ms = _dimensions(argv)
    t0 = time.perf_counter()
    for m in ms:
        warm(m)
    print(f"cddr_opt kernels ready ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
