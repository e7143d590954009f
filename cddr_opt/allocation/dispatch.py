"""``allocate``: build the problem once, solve the valid poses at unit scale, verify.

A :class:`~cddr_opt.CableRobot` with ``"qp"`` or ``"lp"`` and default options (a control
loop's single pose, or a batch of poses) runs the compiled robot driver of
:mod:`.kernels.pose`: geometry, input check, unit scale, the kernel, scale back and
verification of each pose in one compiled routine, a single pose as a batch of one, a batch
on blocks of poses on every core. The answers are bit-identical to the general path's below
(and a pose alone to its row in a batch); a single pose with invalid input or one the kernel
cannot certify, and every other call, take the general path (a batch's uncertified poses
alone are re-solved by it, with its retry backend).

The steps, each in one place: :func:`~cddr_opt.allocation.problem.build_problem` (geometry,
bounds, per-pose validity, the unit-scale factors), the registry's check that the method is
defined for the problem's ``(m, n)``, the method on the valid poses of the unit-scale problem,
the answers scaled back (exactly: the factors are powers of two), invalid poses given status
``invalid input``, and :func:`~cddr_opt.allocation.result.finalize` (``S t = w`` and the bounds
checked at ``verify_tol`` of the problem's scale before anything is called feasible).
"""

from __future__ import annotations

import math
import struct
import time

import numpy as np
from numpy.typing import ArrayLike

from .._validation import kernel_array
from ..geometry import GEOMETRY_RTOL, geometry_scale
from ..models.robot import CableRobot
from .kernels.pose import (
    GEOMETRY_TAGS,
    INFO_FIELDS,
    MOTION_CODES,
    drive_lp,
    drive_qp,
    pack_robot,
    run_driver,
)
from .problem import AllocationProblem, RobotLike, _bound_base, build_problem, make_bounds
from .registry import MethodInfo, OptionValue, method_info
from .result import DEFAULT_VERIFY_TOL, Allocation, MethodOutput, empty_output, finalize
from .status import _STATUS_NAMES, FEASIBLE, INVALID, OPTIMAL, STATUSES, Status

__all__ = ["allocate", "solve_problem"]


def _robot_bounds(robot: RobotLike, q: ArrayLike | None, t_min: ArrayLike | None,
                  t_max: ArrayLike | None) -> tuple[ArrayLike, ArrayLike]:
    """Return the bounds to use: the caller's, else the robot's limits, else ``0`` and ``inf``."""
    if t_min is None:
        t_min = getattr(robot, "t_min", 0.0) if q is not None else 0.0
        if t_min is None or isinstance(robot, np.ndarray):
            t_min = 0.0
    if t_max is None:
        t_max = getattr(robot, "t_max", np.inf) if q is not None else np.inf
        if t_max is None or isinstance(robot, np.ndarray):
            t_max = np.inf
    return t_min, t_max


def allocate(
    robot: RobotLike,
    q: ArrayLike | None = None,
    w: ArrayLike | None = None,
    method: str = "qp",
    t_min: ArrayLike | None = None,
    t_max: ArrayLike | None = None,
    *,
    verify_tol: float = DEFAULT_VERIFY_TOL,
    **options: OptionValue,
) -> Allocation:
    """Cable tensions that apply the wrench ``w`` at poses ``q`` within ``[t_min, t_max]``.

    Parameters
    ----------
    robot : CableRobot or ndarray
        A :class:`~cddr_opt.CableRobot` of any motion pattern; an ``(n, 2)`` anchor array (a
        planar point robot); or, with ``q=None``, raw structure matrices ``S`` ``(m, n)`` or
        ``(N, m, n)`` with ``m = 1..6``.
    q : array_like or None
        Pose ``(dof,)`` or batch ``(N, dof)`` [m, rad] (``(x, y)`` for the paper's robots);
        None with raw ``S``.
    w : array_like
        The wrench the cables apply, ``S t = w`` (9): ``(m,)`` or ``(N, m)`` [N, N m] (the
        paper's force ``f`` for ``m = 2``).
    method : str
        A registered method (:func:`~cddr_opt.available_methods`): ``"qp"`` (default),
        ``"lp"``, ``"linf"``, ``"paper"``, ``"pinv"``, ``"cvxpy"``, ``"closed-form"``,
        ``"polygon"``, ``"margin"``, ...
    t_min, t_max : float or array_like, optional
        Tension bounds [N]: scalars, ``(n,)`` or ``(N, n)``; ``t_max`` may be ``inf``.
        Default: the robot's own limits (``robot.t_min``, ``robot.t_max``), else 0 and inf.
    verify_tol : float
        Relative tolerance of the output check on ``|S t - w|`` and the bounds (of
        ``|w| + sum |t_i| + max finite bound``).
    **options
        Passed to the method (e.g. ``solver="clarabel"`` for ``"qp"``). ``x=`` and ``force=``
        are accepted as the planar API's names of ``q`` and ``w``.

    Returns
    -------
    Allocation
        Unbatched fields for a single pose, arrays for a batch.

    Raises
    ------
    ValueError
        An unknown method, a method not defined for the problem's ``m`` and ``n`` (the
        message says what it serves), bad shapes or values (for a batch, a pose's own invalid
        values give it status ``invalid input`` instead).
    SingularPoseError
        A single pose with a cable of zero length.
    TypeError
        Non-numeric input or an unknown option.
    """
    if ((method == "qp" or method == "lp") and not options
            and verify_tol == DEFAULT_VERIFY_TOL and type(robot) is CableRobot):
        fast = _one_pose(robot, q, w, method, t_min, t_max)
        if fast is None and q is not None:
            fast = _robot_batch(robot, q, w, method, t_min, t_max)
        if fast is not None:
            return fast
    if "x" in options:
        if q is not None:
            raise TypeError("allocate() got the pose twice (q and x)")
        q = options.pop("x")  # type: ignore[assignment]
    if "force" in options:
        if w is not None:
            raise TypeError("allocate() got the wrench twice (w and force)")
        w = options.pop("force")  # type: ignore[assignment]
    if w is None:
        raise TypeError("allocate() needs the wrench w (the force f for planar robots)")
    info = method_info(method)
    if not (isinstance(verify_tol, (int, float)) and not isinstance(verify_tol, bool)
            and verify_tol > 0):
        raise ValueError(f"verify_tol must be a positive number, got {verify_tol!r}")
    lo, hi = _robot_bounds(robot, q, t_min, t_max)
    problem = build_problem(robot, q, w, lo, hi, invalid="mark")
    return solve_problem(problem, info, float(verify_tol), options)


def _variant(info: MethodInfo, options: dict) -> str | None:
    for key in info.variants:
        if key in options and isinstance(options[key], str):
            return options[key]
    return None


def solve_problem(
    problem: AllocationProblem, info: MethodInfo, verify_tol: float = DEFAULT_VERIFY_TOL,
    options: dict | None = None,
) -> Allocation:
    """Run a registered method on a built problem and verify its answer.

    Parameters
    ----------
    problem : AllocationProblem
        From :func:`~cddr_opt.allocation.problem.build_problem` (``invalid="mark"`` for
        per-pose statuses).
    info : MethodInfo
        The method.
    verify_tol : float
        Relative tolerance of the output check.
    options : dict, optional
        The method's options.

    Returns
    -------
    Allocation
    """
    options = dict(options or {})
    info.check(problem.dof, problem.n_cables, _variant(info, options))
    work = problem if problem.all_valid else problem.subset(problem.valid)
    scale = work.scale if info.normalise else None
    if scale is not None:
        options = _scaled_options(info, options, scale, work.n_poses, work.n_cables)
        work = work.unit()
    start = time.perf_counter()
    if work.n_poses == 0:
        out = empty_output(work, info.default_backend or info.name)
    else:
        out = info.solve(work, **options)
    elapsed = time.perf_counter() - start
    if scale is not None:
        out = _scale_back(out, scale, info.name)
    if not problem.all_valid:
        out = _scatter(out, problem.valid)
    return finalize(problem, out, info.name, elapsed, verify_tol)


def _scaled_options(info: MethodInfo, options: dict, scale: np.ndarray, N: int, n: int
                    ) -> dict:
    """Options that scale with the wrench (``t_ref``, warm starts), divided per pose."""
    out = dict(options)
    for name, power in info.scaled_options.items():
        v = out.get(name)
        if v is None or isinstance(v, (str, bytes)):
            continue
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            continue  # the method reports the bad type
        if arr.ndim > 2 or (arr.ndim == 2 and arr.shape[0] not in (1, N)):
            continue  # a wrong shape: the method reports it
        if arr.ndim == 0:  # one value for every cable: (N, n) rows after scaling
            arr = np.broadcast_to(arr, (n,))
        out[name] = arr / (scale ** power)[:, None]
    return out


def _scale_back(out: MethodOutput, scale: np.ndarray, name: str) -> MethodOutput:
    """Return a unit-scale output at the problem's own scale (multiplications by powers of two)."""
    if out.objective_power is None:
        raise RuntimeError(f"method {name!r} is normalised but its output does not say how its "
                           "objective scales (objective_power)")
    col = scale[:, None]
    N = scale.shape[0]
    extras = dict(out.extras)
    for key, power in out.extras_power.items():
        v = extras.get(key)
        if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == N:
            extras[key] = v * (scale ** power).reshape(N, *([1] * (v.ndim - 1)))
    obj = out.objective * scale ** out.objective_power
    return MethodOutput(out.tensions * col, out.status, obj, out.backend, extras,
                        out.objective_power, out.extras_power)


def _scatter(out: MethodOutput, valid: np.ndarray) -> MethodOutput:
    """Spread the output of the valid poses over the whole batch.

    Invalid poses get status ``invalid input`` (NaN tensions); per-pose extras are padded (NaN,
    or 0 for integers).
    """
    N = valid.shape[0]
    idx = np.flatnonzero(valid)
    k = idx.shape[0]
    n = out.tensions.shape[1]
    T = np.full((N, n), np.nan)
    T[idx] = out.tensions
    status = np.full(N, INVALID, dtype=np.int8)
    status[idx] = out.status
    obj = np.full(N, np.nan)
    obj[idx] = out.objective
    extras = {}
    for key, v in out.extras.items():
        if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == k and k != N:
            if v.dtype.kind == "f":
                full = np.full((N, *v.shape[1:]), np.nan)
            else:
                full = np.zeros((N, *v.shape[1:]), dtype=v.dtype)
            full[idx] = v
            extras[key] = full
        else:
            extras[key] = v
    return MethodOutput(T, status, obj, out.backend, extras, out.objective_power,
                        out.extras_power)


# ---------------------------------------------------------------------------- robot driver
#: Per robot (by identity): what the compiled drivers need, computed once.
_ROBOTS: dict[int, tuple] = {}
#: Whether a status code means verified tensions (``Status.feasible``), by code.
_FEASIBLE = tuple(s.feasible for s in STATUSES)
#: A single pose's ``extras["iterations"]`` by count: one read-only ``(1,)`` array each.
_ITERATIONS: dict[int, np.ndarray] = {}
#: Single-pose plans (:func:`_plan`) by ``(id(robot), method)`` or ``(id(robot), method,
#: bound keys)`` (:func:`_bound_key`), at most 256.
_PLANS: dict[tuple, tuple] = {}
_F8 = np.dtype(np.float64)
#: A single pose's :data:`INFO_FIELDS` as Python floats, read from its ``aux`` buffer in one call
#: (half the cost of ``aux[m:, 0].tolist()``).
_INFO = struct.Struct(f"@{len(INFO_FIELDS)}d")


def _readonly(a: np.ndarray) -> np.ndarray:
    """Return a read-only view of ``a`` made read-only: shared between calls, never writeable.

    (An array that owns its data can be set writeable again; a view of a read-only base
    cannot, so no caller's write reaches another call's result.)
    """
    a.flags.writeable = False
    return a.view()


def _robot_entry(robot: CableRobot) -> tuple | None:
    """Return the cached driver inputs of ``robot``, or None where no driver serves it."""
    key = id(robot)
    entry = _ROBOTS.get(key)
    if entry is not None and entry[0] is robot:
        return entry
    from .kernels.feasibility import max_pivots
    from .kernels.simplex import MAX_CABLES

    m, n = robot.dof, robot.n_cables
    if n > MAX_CABLES:  # the LP kernel's limit: the general path says so
        return None
    try:
        for name in ("qp", "lp"):
            method_info(name).check(m, n, None)
    except ValueError:
        return None
    lo, hi = _robot_bounds(robot, 0.0, None, None)
    bnd = np.ascontiguousarray(np.array([np.broadcast_to(lo, (n,)), np.broadcast_to(hi, (n,))],
                                        dtype=float).reshape(2, 1, n))
    rob = pack_robot(MOTION_CODES[robot.motion], robot.anchors, robot.attachments,
                     GEOMETRY_RTOL * geometry_scale(robot), DEFAULT_VERIFY_TOL, max_pivots(m, n))
    entry = (robot, rob, bnd, m, n, robot.dof, drive_qp, drive_lp,
             GEOMETRY_TAGS[MOTION_CODES[robot.motion]])
    if len(_ROBOTS) >= 64:
        _ROBOTS.clear()
    _ROBOTS[key] = entry
    return entry


def _plan(robot: CableRobot, method: str, t_min: ArrayLike | None,
          t_max: ArrayLike | None) -> tuple | None:
    """Return what one pose of ``robot`` needs besides ``q`` and ``w``, or None (general path).

    ``(robot, driver, packed robot, geometry tag, bounds (2, 1, n), m, n, dof, is_qp)``; the
    bounds are the robot's limits, or the caller's scalars or ``(n,)`` rows.
    """
    if method != "qp" and method != "lp":
        return None
    entry = _robot_entry(robot)
    if entry is None:
        return None
    _, rob, bnd, m, n, dof, drive_qp, drive_lp, gt = entry
    if t_min is not None or t_max is not None:
        bnd = _bound_rows(bnd, t_min, t_max, n)
        if bnd is None:
            return None
    qp = method == "qp"
    return (robot, drive_qp if qp else drive_lp, rob, gt, bnd, m, n, dof, qp)


def _row(v: ArrayLike, k: int) -> np.ndarray | None:
    """Return one pose's ``k`` numbers as a ``(1, k)`` C float64 array, or None.

    A C-contiguous, aligned, writeable float64 vector is used in place (a view: the driver
    only reads it, without the GIL); other arrays, lists and tuples are converted. None for
    anything that is not ``k`` numbers in one dimension (the general path then gives its
    message).
    """
    if type(v) is np.ndarray:
        if v.ndim != 1 or v.shape[0] != k:
            return None
        if v.dtype is _F8 and v.flags.carray:  # C-contiguous, aligned, writeable
            return v[None]
    elif type(v) is not list and type(v) is not tuple:
        return None
    elif len(v) != k:
        return None
    try:
        a = np.array(v, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    return a[None] if a.ndim == 1 else None


def _one_pose(robot: CableRobot, q: ArrayLike | None, w: ArrayLike | None, method: str,
              t_min: ArrayLike | None, t_max: ArrayLike | None) -> Allocation | None:
    """Allocate one pose in one compiled call (:mod:`.kernels.pose`), or None.

    Serves ``"qp"`` and ``"lp"`` with default options for a :class:`CableRobot`, one pose
    (a list, tuple or 1-D array of the robot's width), one wrench, and bounds None (the
    robot's limits), scalars or ``(n,)`` arrays. None (the general path, with its checks and
    messages) for anything else, for invalid input, and for a pose the kernel could not
    certify (the general path's retry backend decides). The driver is the batch path's own
    (:func:`_robot_batch` runs it on blocks of poses), so the answer is bit-identical to the
    pose's row in a batch. What does not depend on the pose (the packed robot, the bounds'
    rows, the driver) is looked up once per ``(robot, method, t_min, t_max)`` (:func:`_plan`).
    """
    # the plan of (robot, method, bounds): a robot's plans hold it, so its id is not reused
    # while they exist; array bounds are not cached (looked up on every call)
    key: tuple | None
    if t_min is None and t_max is None:
        key = (id(robot), method)
    else:
        try:
            key = (id(robot), method, _bound_key(t_min), _bound_key(t_max))
        except TypeError:
            key = None
    plan = _PLANS.get(key) if key is not None else None
    if plan is None:
        plan = _plan(robot, method, t_min, t_max)
        if plan is None:
            return None
        if key is not None:
            if len(_PLANS) >= 256:
                _PLANS.clear()
            _PLANS[key] = plan
    _, drive, rob, gt, bnd, m, n, dof, qp = plan
    # the pose and the wrench: C float64 vectors in place ((1, k) views: the driver only
    # reads them), anything else through _row
    X: np.ndarray | None
    F: np.ndarray | None
    if (type(q) is np.ndarray and type(w) is np.ndarray and q.dtype is _F8
            and w.dtype is _F8 and q.shape == (dof,) and w.shape == (m,)
            and q.flags.carray and w.flags.carray):  # C-contiguous, aligned, writeable
        X, F = q[None], w[None]
    else:
        X, F = _row(q, dof), _row(w, m)  # type: ignore[arg-type]
        if X is None or F is None:
            return None
    T = np.empty((1, n))
    aux = np.empty((m + len(INFO_FIELDS), 1))  # multipliers, then INFO_FIELDS
    start = time.perf_counter()
    drive(rob, gt, X, F, bnd, 0, 1, T, aux)
    elapsed = time.perf_counter() - start
    # (aux is C float64; NumPy's stubs do not declare its buffer protocol to this Python)
    st, obj, res, viol, its, flag = _INFO.unpack_from(aux, 8 * m)  # type: ignore[arg-type]
    if flag != 0.0:  # invalid input, or the retry backend decides
        return None
    if qp:
        it_arr = _ITERATIONS.get(its)
        if it_arr is None:
            it_arr = _ITERATIONS[int(its)] = _readonly(np.array([its], dtype=np.int64))
        extras: dict = {"dual": aux[:m].T, "iterations": it_arr, "retried": 0}
    else:
        extras = {"dual": aux[:m].T, "retried": 0}
    code = int(st)
    return Allocation.one_pose(T[0], _FEASIBLE[code], STATUSES[code], obj, res, viol, method,
                               "batch", elapsed, extras)


def _bound_rows(default: np.ndarray, t_min: ArrayLike | None, t_max: ArrayLike | None,
                n: int) -> np.ndarray | None:
    """Return the ``(2, 1, n)`` rows of a single pose's bounds, or None (the general path).

    ``default`` holds the robot's limits (for a bound given as None). The bounds take the
    general path's own reading (:func:`~cddr_opt.allocation.problem._bound_base`: a scalar,
    ``(n,)`` or ``(1, n)``); None for anything it rejects or for an invalid value (not
    finite ``t_min``, a negative one, ``t_min > t_max``), so that the general path raises its
    message.
    """
    try:
        lo = default[0] if t_min is None else _bound_base(t_min, 1, n, "t_min")
        hi = default[1] if t_max is None else _bound_base(t_max, 1, n, "t_max")
    except (TypeError, ValueError):
        return None
    rows = np.empty((2, 1, n))
    rows[0] = lo
    rows[1] = hi
    with np.errstate(invalid="ignore"):
        if not (np.isfinite(rows[0]).all() and (rows[0] >= 0.0).all()
                and (rows[1] >= rows[0]).all()):
            return None
    return rows


def _bound_key(value: ArrayLike | None) -> object:
    """Return a plan-cache key of a bound: None, an ``int``, a float with its sign; else raise.

    Values that compare equal but read differently are not one key: ``10 + 0j == 10.0``
    (the general path rejects the complex number), ``-0.0 == 0.0`` (the sign reaches the
    tensions). TypeError for anything else (arrays, NumPy scalars but ``float64``): not cached.
    """
    if value is None or type(value) is int:
        return value
    if type(value) is float or type(value) is np.float64:
        return (float(value), math.copysign(1.0, value))
    raise TypeError("not a cacheable bound")


def _robot_batch(robot: CableRobot, q: ArrayLike | None, w: ArrayLike | None, method: str,
                 t_min: ArrayLike | None, t_max: ArrayLike | None) -> Allocation | None:
    """Allocate a batch of a robot's poses with the compiled driver on every core, or None.

    Serves ``"qp"`` and ``"lp"`` with default options for poses ``(N, dof)``, wrenches
    ``(m,)`` or ``(N, m)`` and any bounds the general path takes (validated by
    :func:`~cddr_opt.allocation.problem.make_bounds`, which raises the general path's
    messages for a shared row). Each pose runs the single-pose driver (geometry, input check,
    unit scale, kernel, scale back, verification; invalid input gets status ``invalid
    input``); poses the kernel leaves ``solver failed``/``verification failed`` are re-solved
    by the general path (its retry backend), exactly as there. None (the general path) for
    any other input.
    """
    plan = _plan(robot, method, None, None)
    if plan is None:
        return None
    _, _, rob, _, bnd, m, n, dof, _ = plan
    try:
        X = np.asarray(q, dtype=np.float64)
        F = np.asarray(w, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    if X.ndim != 2 or X.shape[1] != dof or X.shape[0] == 0:
        return None
    N = X.shape[0]
    if F.shape == (m,) or F.shape == (1, m):
        F = F.reshape(1, m)
        if not np.isfinite(F).all():
            return None  # the general path raises (not one pose's fault)
    elif F.shape != (N, m):
        return None
    if t_min is not None or t_max is not None:
        lo = bnd[0, 0] if t_min is None else t_min
        hi = bnd[1, 0] if t_max is None else t_max
        try:
            bounds, _ = make_bounds(lo, hi, N, n, per_pose=True)
        except (TypeError, ValueError):
            return None  # the general path raises its message
        bnd = np.stack([bounds.lo, bounds.hi])
    X, F = kernel_array(X), kernel_array(F)
    start = time.perf_counter()
    T, D, info = run_driver(method, rob, X, F, bnd, m)
    status = info[0].astype(np.int8)
    retry = np.flatnonzero(info[5] == 2.0)
    if retry.size:
        _retry_poses(robot, method, X, F, bnd, retry, T, status, info)
    elapsed = time.perf_counter() - start
    extras: dict = {"dual": D}
    if method == "qp":
        extras["iterations"] = info[4].astype(np.int64)
    extras["retried"] = int(retry.size)
    feasible = (status == OPTIMAL) | (status == FEASIBLE)
    return Allocation(T, feasible, _STATUS_NAMES.take(status), info[1], info[2], info[3],
                      method, "batch", elapsed, extras)


def _retry_poses(robot: CableRobot, method: str, X: np.ndarray, F: np.ndarray, bnd: np.ndarray,
                 idx: np.ndarray, T: np.ndarray, status: np.ndarray, info: np.ndarray) -> None:
    """Re-solve poses ``idx`` by the general path (its retry backend) and write their answers."""
    sub = solve_problem(build_problem(robot, X[idx], F if F.shape[0] == 1 else F[idx],
                                      bnd[0] if bnd.shape[1] == 1 else bnd[0][idx],
                                      bnd[1] if bnd.shape[1] == 1 else bnd[1][idx],
                                      invalid="mark"), method_info(method))
    T[idx] = sub.tensions
    status[idx] = [Status(s).code for s in np.atleast_1d(sub.status)]
    info[1, idx] = sub.objective
    info[2, idx] = sub.residual
    info[3, idx] = sub.bound_violation
