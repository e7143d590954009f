"""Benchmark workloads as plain arrays: the paper's circle task (section 5) and the methods mix.

Everything here returns NumPy arrays or frozen dataclasses of arrays, so the CLI tables, the
plots and the notebooks read the same numbers.

* :func:`circle_task`, :func:`circle_velocity`, :func:`circle_weights`: the circle of section 5
  (centre at the base centroid, radius ``r = 0.2165 m``, polar angle ``phi`` from 0 to 360 deg
  measured counterclockwise from the right horizontal).
* :func:`paper_study`: the 3- vs 4-cable comparison of Figs. 7-9 for the paper's forces, with
  the energy measures the paper does not compute (winch work, copper-loss proxy).
* :func:`methods_workloads`: the seeded pose/force/bound mixes of ``cddr-bench methods``.

Sign convention for winch work
------------------------------
Cable ``i`` is paid out at the rate ``L_dot_i = M_i x_dot`` (6) [m/s] while it carries tension
``t_i`` [N]. A winch reeling cable in (``L_dot_i < 0``) against the tension does positive work
on the cable, so the mechanical power winch ``i`` delivers is ``P_i = -t_i * L_dot_i`` [W].
``P_i < 0`` is regenerative: the cable drives the winch. Since ``S = -M^T`` (9),
``sum_i P_i = -T . (M x_dot) = (S T) . x_dot = F_R . x_dot``: the winches together deliver exactly
the power the end-effector does on the environment, so over the closed circle with a constant
``F_R`` the *net* winch work is zero for every robot and every allocation. What differs is how
much positive work the winches do (``W+``) while others absorb it (``W- = -W+`` over a closed
path): without regeneration or energy sharing between winches, ``W+`` is what the drives must
supply. The copper-loss proxy is ``integral of sum_i t_i^2 dt`` [N^2 s] (motor current is
proportional to torque, hence to tension, and copper loss to current squared).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..allocation import Allocation, allocate
from ..robot import CableRobot

__all__ = [
    "PAPER_CIRCLE_RADIUS",
    "PAPER_FORCES",
    "ForceRun",
    "PaperStudy",
    "RobotRun",
    "SlackSwitch",
    "Workload",
    "circle_mean",
    "circle_task",
    "circle_velocity",
    "circle_weights",
    "methods_workloads",
    "paper_study",
    "slack_mask",
    "slack_switches",
    "winch_power",
]

#: Circle radius of section 5 [m]: three quarters of the triangle's inradius (rounded).
PAPER_CIRCLE_RADIUS = 0.2165
#: The constant forces of Figs. 9a-c [N].
PAPER_FORCES: tuple[tuple[float, float], ...] = ((0.0, 1.0), (0.707, 0.707), (1.0, 0.0))
#: Smallest polar-angle step accepted [deg] (at most 360 000 poses per circle).
MIN_STEP_DEG = 1e-3


def _positive(value: object, name: str, unit: str) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number [{unit}], got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a positive finite number [{unit}], got {value!r}")
    return v


# ---------------------------------------------------------------------------- the circle
def circle_task(
    robot: CableRobot,
    radius: float = PAPER_CIRCLE_RADIUS,
    step_deg: float = 1.0,
    center: object = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The circle task of section 5 (Figs. 5-6).

    Parameters
    ----------
    robot
        The robot whose base centroid is the default centre.
    radius
        Circle radius ``r`` [m] (paper: 0.2165 m).
    step_deg
        Polar-angle step [deg], ``0.001 <= step_deg <= 90``. The samples are
        ``0, step, 2 step, ...`` and always end at exactly 360 deg (a shorter last step if
        ``step_deg`` does not divide 360), so the path is closed.
    center
        Circle centre ``(2,)`` [m]; default the centroid of the anchors.

    Returns
    -------
    phi_deg : ndarray ``(N,)``
        Polar angle [deg], from 0 to 360 inclusive.
    X : ndarray ``(N, 2)``
        End-effector positions ``c + r (cos phi, sin phi)`` [m].
    """
    radius = _positive(radius, "radius", "m")
    step = _positive(step_deg, "step", "deg")
    if not MIN_STEP_DEG <= step <= 90.0:
        raise ValueError(f"step must be between {MIN_STEP_DEG:g} and 90 deg, got {step_deg!r}")
    c = robot.centroid if center is None else np.asarray(center, dtype=float)
    if c.shape != (2,) or not np.all(np.isfinite(c)):
        raise ValueError(f"center must be a finite (x, y) point [m], got {center!r}")
    k = math.floor(360.0 / step * (1.0 + 1e-12))
    phi = step * np.arange(k + 1, dtype=float)
    if 360.0 - phi[-1] > 1e-9:
        phi = np.append(phi, 360.0)
    else:
        phi[-1] = 360.0
    a = np.deg2rad(phi)
    X = c + radius * np.column_stack([np.cos(a), np.sin(a)])
    return phi, X


def circle_velocity(phi_deg: np.ndarray, speed: float) -> np.ndarray:
    """End-effector velocity ``x_dot`` [m/s] tracing the circle counterclockwise at ``speed``."""
    v = _positive(speed, "speed", "m/s")
    a = np.deg2rad(np.asarray(phi_deg, dtype=float))
    return v * np.column_stack([-np.sin(a), np.cos(a)])


def circle_weights(phi_deg: np.ndarray) -> np.ndarray:
    """Trapezoid weights [deg] of the samples: ``sum(w * f)`` integrates ``f`` over ``phi``."""
    phi = np.asarray(phi_deg, dtype=float)
    d = np.diff(phi)
    w = np.zeros_like(phi)
    w[:-1] += d / 2.0
    w[1:] += d / 2.0
    return w


def circle_mean(phi_deg: np.ndarray, values: np.ndarray, where: np.ndarray | None = None) -> float:
    """Average of ``values`` over the circle (trapezoid in ``phi``), over ``where`` only."""
    w = circle_weights(phi_deg)
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v) if where is None else (np.asarray(where, bool) & np.isfinite(v))
    if not np.any(ok & (w > 0)):
        return float("nan")
    return float(np.sum(w[ok] * v[ok]) / np.sum(w[ok]))


# ---------------------------------------------------------------------------- slack cables
def slack_mask(tensions: np.ndarray, t_min: object, force: object, tol: float = 1e-8) -> np.ndarray:
    """Cables at their lower bound: ``t_i - t_min_i <= tol * max(1, |f|)`` (NaN rows: False)."""
    T = np.asarray(tensions, dtype=float)
    lo = np.broadcast_to(np.asarray(t_min, dtype=float), T.shape)
    f = np.atleast_2d(np.asarray(force, dtype=float))
    scale = np.maximum(1.0, np.hypot(f[:, 0], f[:, 1]))[:, None]
    with np.errstate(invalid="ignore"):
        return (T - lo) <= tol * scale


@dataclass(frozen=True)
class SlackSwitch:
    """The slack-cable set changes at ``phi_deg`` from ``before`` to ``after`` (1-based)."""

    phi_deg: float
    before: tuple[int, ...]
    after: tuple[int, ...]

    def __str__(self) -> str:
        def s(c: tuple[int, ...]) -> str:
            return "+".join(map(str, c)) or "none"

        return f"{self.phi_deg:g} ({s(self.before)}->{s(self.after)})"


def _cables(code: int, n: int) -> tuple[int, ...]:
    return tuple(i + 1 for i in range(n) if code >> i & 1)


def slack_switches(
    phi_deg: np.ndarray, slack: np.ndarray, max_tie: int = 2
) -> tuple[SlackSwitch, ...]:
    """Where the set of slack cables changes along the closed circle.

    A short run (at most ``max_tie`` samples) whose slack set contains both neighbours' sets is a
    tie point (e.g. both cables 1 and 2 at ``t_min`` at ``phi = 90 deg`` for the triangle with
    ``F_R = (0, 1)``): the switch is placed at its centre. Otherwise a switch is placed midway
    between the last sample of one set and the first of the next. Rows with NaN tensions count
    as "no slack cable". The last sample is dropped if it repeats the first (``phi = 360``).
    """
    phi = np.asarray(phi_deg, dtype=float)
    S = np.asarray(slack, dtype=bool)
    if phi.size > 1 and abs(phi[-1] - phi[0] - 360.0) < 1e-9:
        phi, S = phi[:-1], S[:-1]
    N, n = S.shape
    codes = S.astype(np.int64) @ (1 << np.arange(n, dtype=np.int64))
    starts = np.flatnonzero(codes != np.roll(codes, 1))
    if starts.size < 2:
        return ()
    m = starts.size
    lengths = (np.roll(starts, -1) - starts) % N
    rc = codes[starts]
    tie = np.zeros(m, dtype=bool)
    for j in range(m):
        p, q = rc[j - 1], rc[(j + 1) % m]
        tie[j] = lengths[j] <= max_tie and (rc[j] & (p | q)) == (p | q) and p != q

    def centre(j: int) -> float:
        a, b = phi[starts[j]], phi[(starts[j] + lengths[j] - 1) % N]
        return float((a + ((b - a) % 360.0) / 2.0) % 360.0)

    out: list[SlackSwitch] = []
    for j in range(m):
        if tie[j]:
            continue
        k = (j + 1) % m
        if tie[k]:
            after = rc[(k + 1) % m]
            if after != rc[j]:
                out.append(SlackSwitch(centre(k), _cables(rc[j], n), _cables(after, n)))
        else:
            a, b = phi[starts[k] - 1], phi[starts[k]]
            mid = (a + ((b - a) % 360.0) / 2.0) % 360.0
            out.append(SlackSwitch(float(mid), _cables(rc[j], n), _cables(rc[k], n)))
    return tuple(sorted(out, key=lambda s: s.phi_deg))


def winch_power(tensions: np.ndarray, cable_rates: np.ndarray) -> np.ndarray:
    """Mechanical power of each winch ``P_i = -t_i L_dot_i`` [W] (positive: reeling in)."""
    return -np.asarray(tensions, dtype=float) * np.asarray(cable_rates, dtype=float)


# ---------------------------------------------------------------------------- the study
@dataclass(frozen=True, eq=False)
class ForceRun:
    """One robot exerting one constant force along the circle.

    Attributes
    ----------
    force : ndarray ``(2,)``
        ``F_R`` [N].
    allocation : Allocation
        The batched result of :func:`cddr_opt.allocate` over the circle.
    norm1 : ndarray ``(N,)``
        ``||T||_1`` [N] (NaN where infeasible), the paper's energy proxy (Figs. 9a-c).
    slack : ndarray ``(N, n)`` of bool
        Cables at ``t_min`` (the paper's "zero-tension" cables).
    switches : tuple of SlackSwitch
        Where the slack set changes along the circle.
    power : ndarray ``(N, n)``
        Winch power ``P_i = -t_i L_dot_i`` [W].
    work_positive, work_negative, work_net : float
        ``sum_i integral max(P_i, 0) dt``, ``sum_i integral min(P_i, 0) dt`` and their sum [J]
        (NaN unless every pose is feasible).
    work_environment : float
        ``F_R . (x_end - x_start)`` [J], which ``work_net`` must equal (0 on the closed circle).
    copper : float
        ``integral of sum_i t_i^2 dt`` [N^2 s] (NaN unless every pose is feasible).
    """

    force: np.ndarray
    allocation: Allocation
    norm1: np.ndarray
    slack: np.ndarray
    switches: tuple[SlackSwitch, ...]
    power: np.ndarray
    work_positive: float
    work_negative: float
    work_net: float
    work_environment: float
    copper: float

    @property
    def tensions(self) -> np.ndarray:
        return self.allocation.tensions

    @property
    def feasible(self) -> np.ndarray:
        return np.asarray(self.allocation.feasible, dtype=bool)

    def slack_sets(self, phi_deg: np.ndarray) -> list[tuple[tuple[int, ...], float]]:
        """The distinct slack sets (1-based cables) on feasible poses, with their share of the
        circle (trapezoid weights in ``phi``, so each set's share is a fraction of 360 deg)."""
        n = self.slack.shape[1]
        w = circle_weights(phi_deg)
        codes = self.slack.astype(np.int64) @ (1 << np.arange(n, dtype=np.int64))
        feas = self.feasible
        total = float(np.sum(w))
        out = []
        for c in np.unique(codes[feas]):
            share = float(np.sum(w[feas & (codes == c)])) / total
            out.append((_cables(int(c), n), share))
        return sorted(out, key=lambda cs: -cs[1])


@dataclass(frozen=True, eq=False)
class RobotRun:
    """One robot on the circle: geometry shared by every force (Figs. 5-8).

    ``phi_deg (N,)`` [deg], ``X (N, 2)`` [m], ``x_dot (N, 2)`` [m/s], ``time (N,)`` [s],
    ``lengths (N, n)`` (1) [m], ``cable_rates (N, n)`` (6) [m/s], ``runs`` one per force.
    """

    robot: CableRobot
    center: np.ndarray
    phi_deg: np.ndarray
    X: np.ndarray
    x_dot: np.ndarray
    time: np.ndarray
    lengths: np.ndarray
    cable_rates: np.ndarray
    runs: tuple[ForceRun, ...] = field(default_factory=tuple)

    @property
    def name(self) -> str:
        return self.robot.name

    @property
    def n_cables(self) -> int:
        return self.robot.n_cables

    def run(self, force: object) -> ForceRun:
        """The run of the force ``(2,)`` (matched to 1e-12 N)."""
        f = np.asarray(force, dtype=float)
        for r in self.runs:
            if np.allclose(r.force, f, rtol=0, atol=1e-12):
                return r
        raise KeyError(f"no run with force {f.tolist()}")


@dataclass(frozen=True, eq=False)
class PaperStudy:
    """The 3- vs 4-cable comparison of section 5 (and any further robots)."""

    method: str
    t_min: float
    t_max: float
    radius: float
    step_deg: float
    speed: float
    forces: tuple[tuple[float, float], ...]
    robots: tuple[RobotRun, ...]

    def robot(self, name: str) -> RobotRun:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(f"no robot named {name!r}; have {[r.name for r in self.robots]}")


def _integrate(t: np.ndarray, y: np.ndarray) -> float:
    return float(np.sum((y[1:] + y[:-1]) * np.diff(t)) / 2.0)


def _force_run(
    robot: CableRobot, phi: np.ndarray, X: np.ndarray, time: np.ndarray, rates: np.ndarray,
    force: np.ndarray, method: str, t_min: float, t_max: float, options: dict,
) -> ForceRun:
    try:
        alloc = allocate(robot, X, force, method=method, t_min=t_min, t_max=t_max, **options)
    except ValueError as exc:  # say which robot of the study could not be served
        raise ValueError(f"robot {robot.name!r}: {exc}") from exc
    T = alloc.tensions
    feas = np.asarray(alloc.feasible, dtype=bool)
    norm1 = np.where(feas, np.abs(T).sum(axis=1), np.nan)
    slack = slack_mask(T, t_min, force) & feas[:, None]
    switches = slack_switches(phi, slack)
    P = winch_power(T, rates)
    if np.all(feas):
        wp = _integrate(time, np.clip(P, 0.0, None).sum(axis=1))
        wn = _integrate(time, np.clip(P, None, 0.0).sum(axis=1))
        cu = _integrate(time, (T**2).sum(axis=1))
    else:
        wp = wn = cu = float("nan")
    env = float(force @ (X[-1] - X[0]))
    return ForceRun(force, alloc, norm1, slack, switches, P, wp, wn, wp + wn, env, cu)


def paper_study(
    robots: list[CableRobot] | tuple[CableRobot, ...] | None = None,
    forces: tuple[tuple[float, float], ...] | list = PAPER_FORCES,
    method: str = "paper",
    t_min: float = 0.0,
    t_max: float = math.inf,
    radius: float = PAPER_CIRCLE_RADIUS,
    step_deg: float = 1.0,
    speed: float = 0.1,
    **options: object,
) -> PaperStudy:
    """Run the circle task of section 5 for each robot and force.

    Parameters
    ----------
    robots
        Default: the paper's triangle (``L_B = 1 m``) and square (``L_B = 0.6580 m``). Each robot
        traces the circle about its own anchor centroid.
    forces
        Constant forces ``F_R`` [N] (default: those of Figs. 9a-c).
    method, t_min, t_max, **options
        Passed to :func:`cddr_opt.allocate` (bounds [N], equal for every cable).
    radius, step_deg
        See :func:`circle_task`.
    speed
        Tangential speed [m/s] of the end-effector (for the winch work and copper-loss proxy;
        the work does not depend on it in this quasi-static model, the copper proxy scales as
        ``1 / speed``).
    """
    if robots is None:
        robots = (CableRobot.paper_triangle(), CableRobot.paper_square())
    speed = _positive(speed, "speed", "m/s")
    t_min = float(t_min)
    t_max = float(t_max)
    if not math.isfinite(t_min) or t_min < 0:
        raise ValueError(f"t_min must be a non-negative finite tension [N], got {t_min:g}")
    if math.isnan(t_max) or t_max <= 0 or t_max < t_min:
        raise ValueError(f"t_max must be positive and at least t_min [N], got {t_max:g}")
    F = [np.asarray(f, dtype=float) for f in forces]
    for f in F:
        if f.shape != (2,) or not np.all(np.isfinite(f)):
            raise ValueError(f"each force must be a finite (fx, fy) pair [N], got {f.tolist()}")
    runs = []
    for robot in robots:
        phi, X = circle_task(robot, radius, step_deg)
        V = circle_velocity(phi, speed)
        time = np.deg2rad(phi) * radius / speed
        rates = robot.cable_rates(X, V)
        lengths = robot.cable_lengths(X)
        fr = tuple(_force_run(robot, phi, X, time, rates, f, method, t_min, t_max, dict(options))
                   for f in F)
        runs.append(RobotRun(robot, robot.centroid, phi, X, V, time, lengths, rates, fr))
    return PaperStudy(method, t_min, t_max, float(radius), float(step_deg), speed,
                      tuple(tuple(map(float, f)) for f in F), tuple(runs))


# ---------------------------------------------------------------------------- methods mix
@dataclass(frozen=True, eq=False)
class Workload:
    """A batch of allocation problems for ``cddr-bench methods``.

    ``x (N, 2)`` [m], ``force (N, 2)`` [N], ``t_min``/``t_max (N, n)`` [N]; ``path (N,)`` labels
    poses that follow each other along a path (consecutive poses with the same label >= 0 are
    neighbours, used for the continuity measure); -1 for unordered poses.
    """

    name: str
    description: str
    robot: CableRobot
    x: np.ndarray
    force: np.ndarray
    t_min: np.ndarray
    t_max: np.ndarray
    path: np.ndarray

    @property
    def n_poses(self) -> int:
        return int(self.x.shape[0])


def _inside_poses(robot: CableRobot, rng: np.random.Generator, n: int, margin: float) -> np.ndarray:
    lo, hi = robot.anchors.min(axis=0), robot.anchors.max(axis=0)
    out = np.empty((0, 2))
    for _ in range(1000):  # bounded: acceptance is at least ~1/3 for any triangle in its box
        P = rng.uniform(lo, hi, size=(max(2 * n, 16), 2))
        out = np.vstack([out, P[robot.contains(P, margin=margin)]])
        if out.shape[0] >= n:
            return out[:n]
    raise ValueError(f"robot {robot.name!r} has no interior at margin {margin:g} m")


def _random_forces(rng: np.random.Generator, n: int, lo: float, hi: float) -> np.ndarray:
    a = rng.uniform(0.0, 2.0 * np.pi, n)
    m = rng.uniform(lo, hi, n)
    return m[:, None] * np.column_stack([np.cos(a), np.sin(a)])


def _inradius(robot: CableRobot) -> float:
    from scipy.spatial import ConvexHull

    eq = ConvexHull(robot.anchors).equations
    return float(np.min(-(eq[:, :2] @ robot.centroid + eq[:, 2])))


def methods_workloads(
    robot: CableRobot,
    seed: int = 0,
    n_random: int = 200,
    n_edge: int = 50,
    n_infeasible: int = 50,
    step_deg: float = 4.0,
    radius: float = PAPER_CIRCLE_RADIUS,
) -> list[Workload]:
    """The seeded workloads of ``cddr-bench methods`` for one robot.

    * ``circle``: the paper's circle (radius ``radius`` about the centroid, step ``step_deg``)
      for each force of Figs. 9a-c, ``t_min = 0``, ``t_max = 10 N`` (never active for the
      paper's robots, but finite so that methods needing a mid-range tension can run); one
      path per force.
    * ``random``: poses uniform in the base polygon (5 % of the inradius away from the edges),
      forces of random direction and magnitude 0.2-2 N, per-cable ``t_min`` uniform in 0-0.3 N
      and ``t_max = t_min + U(0.5, 5) N``: a mix of feasible and infeasible problems.
    * ``near-singular``: poses at distances ``10^U(-6, -2)`` times the inradius inside an edge
      (where the structure matrix nearly loses rank (7)), random unit forces, ``t_min = 0``,
      ``t_max = 1e4 N``: ill-conditioned, with tensions up to ~1e6 N where the force pulls
      across the edge (infeasible there) and moderate ones where it does not.
    * ``infeasible``: random interior poses and unit forces with a tight
      ``t_max = U(0.05, 0.3) N`` on every cable: mostly infeasible.

    The generator is ``numpy.random.default_rng(seed)`` (same seed, same workloads).
    """
    for value, name in ((n_random, "n-random"), (n_edge, "n-edge"), (n_infeasible, "n-infeasible")):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
    rng = np.random.default_rng(seed)
    n = robot.n_cables
    out: list[Workload] = []
    phi, X = circle_task(robot, radius, step_deg)
    if not np.all(robot.contains(X)):
        raise ValueError(f"the circle of radius {radius:g} m leaves robot {robot.name!r}")
    m = phi.size
    Xc = np.vstack([X] * len(PAPER_FORCES))
    Fc = np.repeat(np.asarray(PAPER_FORCES), m, axis=0)
    out.append(Workload(
        "circle", f"paper circle r={radius:g} m, step {step_deg:g} deg, 3 forces, t_max 10 N",
        robot, Xc, Fc, np.zeros((Xc.shape[0], n)), np.full((Xc.shape[0], n), 10.0),
        np.repeat(np.arange(len(PAPER_FORCES)), m),
    ))
    rin = _inradius(robot)
    if n_random:
        Xr = _inside_poses(robot, rng, n_random, 0.05 * rin)
        lo = rng.uniform(0.0, 0.3, (n_random, n))
        out.append(Workload(
            "random", "interior poses, random forces 0.2-2 N and bounds", robot, Xr,
            _random_forces(rng, n_random, 0.2, 2.0), lo,
            lo + rng.uniform(0.5, 5.0, (n_random, 1)), np.full(n_random, -1),
        ))
    if n_edge:
        k = robot.n_cables
        edge = rng.integers(0, k, n_edge)
        a, b = robot.anchors[edge], robot.anchors[(edge + 1) % k]
        s = rng.uniform(0.05, 0.95, n_edge)[:, None]
        on = a + s * (b - a)
        inward = robot.centroid - on
        inward /= np.linalg.norm(inward, axis=1, keepdims=True)
        tangent = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
        normal = inward - np.sum(inward * tangent, axis=1, keepdims=True) * tangent
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        d = rin * 10.0 ** rng.uniform(-6.0, -2.0, n_edge)
        Xe = on + d[:, None] * normal
        out.append(Workload(
            "near-singular", "1e-6..1e-2 inradius inside an edge, unit forces, t_max 1e4 N",
            robot, Xe, _random_forces(rng, n_edge, 1.0, 1.0), np.zeros((n_edge, n)),
            np.full((n_edge, n), 1e4), np.full(n_edge, -1),
        ))
    if n_infeasible:
        Xi = _inside_poses(robot, rng, n_infeasible, 0.05 * rin)
        out.append(Workload(
            "infeasible", "interior poses, unit forces, tight t_max 0.05-0.3 N", robot, Xi,
            _random_forces(rng, n_infeasible, 1.0, 1.0), np.zeros((n_infeasible, n)),
            np.repeat(rng.uniform(0.05, 0.3, (n_infeasible, 1)), n, axis=1),
            np.full(n_infeasible, -1),
        ))
    return out
