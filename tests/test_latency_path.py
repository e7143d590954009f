"""The robot path of ``allocate`` (qp, lp): one compiled driver (:mod:`.allocation.kernels.pose`).

A single pose is the driver on a batch of one, a batch the same driver on blocks of poses:
bit-identical tensions, status, objective, residual, violation, dual and iterations to the
pose's row of a batch, and the batch bit-identical to the general path (problem built in
NumPy, the kernel's own entry point, the NumPy-side scaling and verification), for qp and
lp, m = 2, 3, 6, every motion pattern, at any force scale, with invalid poses; the same
errors as the general path on bad input; the same result types.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cddr_opt import CableRobot, allocate
from cddr_opt.allocation import dispatch
from cddr_opt.allocation.problem import build_problem
from cddr_opt.allocation.registry import method_info
from cddr_opt.allocation.result import verify_tensions
from cddr_opt.allocation.status import Status
from cddr_opt.kinematics import SingularPoseError


def _robot(name: str) -> CableRobot:
    return CableRobot.paper_square() if name == "square" else CableRobot.preset(name)


def _poses(robot: CableRobot, N: int, rng: np.random.Generator) -> np.ndarray:
    """Poses inside the frame: the anchors' centre plus +-20 % of their span; small angles."""
    Q = np.zeros((N, robot.dof))
    c = robot.anchors.mean(axis=0)
    span = np.ptp(robot.anchors, axis=0)
    Q[:, :robot.dim] = c + rng.uniform(-0.2, 0.2, (N, robot.dim)) * span
    if robot.dof > robot.dim:
        Q[:, robot.dim:] = rng.uniform(-0.05, 0.05, (N, robot.dof - robot.dim))
    return Q


ROBOTS = ["square", "spidar", "kntu", "cogiro"]  # m = 2 (2T), 3 (3T), 3 (1R2T), 6 (3R3T)
BOUNDS = [(None, None), (0.1, 10.0), "arrays"]


def _bounds(robot: CableRobot, kind: object) -> tuple:
    if kind == "arrays":
        n = robot.n_cables
        return np.linspace(0.0, 0.5, n), np.linspace(20.0, 40.0, n)
    return kind  # type: ignore[return-value]


def _same(a: float, b: float) -> bool:
    return a == b or (np.isnan(a) and np.isnan(b))


@pytest.mark.parametrize("method", ["qp", "lp"])
@pytest.mark.parametrize("kind", BOUNDS, ids=["robot", "scalars", "arrays"])
@pytest.mark.parametrize("name", ROBOTS)
def test_one_pose_bit_identical_to_its_batch_row(name, kind, method):
    robot = _robot(name)
    rng = np.random.default_rng(7)
    N = 24
    Q = _poses(robot, N, rng)
    lo, hi = _bounds(robot, kind)
    # half the poses: random wrenches at force scales 1e-7 to 1e6 N (the unit-scale
    # normalisation runs on most); the other half S t of tensions within the bounds (feasible)
    W = rng.normal(size=(N, robot.dof)) * 10.0 ** rng.integers(-7, 7, (N, 1))
    t_lo = np.broadcast_to(robot.t_min if lo is None else lo, (robot.n_cables,))
    t_hi = np.broadcast_to(robot.t_max if hi is None else hi, (robot.n_cables,))
    t_hi = np.where(np.isfinite(t_hi), t_hi, t_lo + 10.0)
    T = rng.uniform(t_lo, t_hi, (N // 2, robot.n_cables))
    W[::2] = (robot.structure_matrix(Q[::2]) @ T[..., None])[..., 0]
    batch = allocate(robot, Q, W, method, lo, hi)
    for i in range(N):
        for q, w in ((Q[i].tolist(), W[i].tolist()), (Q[i], W[i]), (tuple(Q[i]), W[i])):
            one = allocate(robot, q, w, method, lo, hi)
            np.testing.assert_array_equal(one.tensions, batch.tensions[i])
            assert one.status == Status(batch.status[i])
            assert one.feasible is bool(batch.feasible[i])
            for f in ("objective", "residual", "bound_violation"):
                assert _same(getattr(one, f), getattr(batch, f)[i]), f
            np.testing.assert_array_equal(one.extras["dual"][0], batch.extras["dual"][i])
            if method == "qp":
                assert one.extras["iterations"][0] == batch.extras["iterations"][i]
    assert (batch.status == "optimal").any()


@pytest.mark.parametrize("method", ["qp", "lp"])
@pytest.mark.parametrize("name", ROBOTS)
def test_one_pose_runs_the_compiled_driver(name, method, monkeypatch):
    """The common call never builds a problem (so it is the driver), and types are as before."""
    robot = _robot(name)
    q = _poses(robot, 1, np.random.default_rng(1))[0]
    w = np.zeros(robot.dof)
    w[0] = 0.01
    if name == "cogiro":
        w = robot.holding_wrench(q)
    ref = allocate(robot, q, w, method)

    def fail(*args, **kw):
        raise AssertionError("the general path ran")

    monkeypatch.setattr(dispatch, "build_problem", fail)
    one = allocate(robot, q.tolist(), w.tolist(), method)
    assert isinstance(one.status, Status)
    assert isinstance(one.feasible, bool)
    assert isinstance(one.objective, float) and isinstance(one.residual, float)
    assert isinstance(one.bound_violation, float) and isinstance(one.solve_time, float)
    assert one.tensions.shape == (robot.n_cables,) and one.tensions.dtype == np.float64
    assert one.extras["dual"].shape == (1, robot.dof)
    assert set(one.extras) == set(ref.extras)
    assert one.method == method and one.backend == "batch"
    again = dataclasses.replace(one)  # a regular instance of the frozen dataclass
    assert again.status == one.status and again.extras is one.extras
    with pytest.raises(dataclasses.FrozenInstanceError):
        one.tensions = None  # type: ignore[misc]
    np.testing.assert_array_equal(one.tensions, ref.tensions)


@pytest.mark.parametrize("name", ROBOTS)
def test_one_pose_matches_daqp(name):
    """Against an independent solver (DAQP through qpsolvers, the general per-pose path)."""
    pytest.importorskip("daqp")
    robot = _robot(name)
    rng = np.random.default_rng(3)
    Q = _poses(robot, 8, rng)
    lo, hi = 1.0, 2000.0
    W = (robot.structure_matrix(Q) @ rng.uniform(5.0, 50.0, (8, robot.n_cables, 1)))[..., 0]
    for q, w in zip(Q, W, strict=True):
        one = allocate(robot, q, w, "qp", lo, hi)
        ref = allocate(robot, q, w, "qp", lo, hi, solver="daqp")
        assert one.status == Status.OPTIMAL and ref.status == Status.OPTIMAL
        np.testing.assert_allclose(one.tensions, ref.tensions, rtol=1e-6, atol=1e-6)
        lp = allocate(robot, q, w, "lp", lo, hi)
        ref_lp = allocate(robot, q, w, "lp", lo, hi, solver="highs")
        np.testing.assert_allclose(lp.objective, ref_lp.objective, rtol=1e-8)


def _general_error(robot, q, w, t_min, t_max):
    try:
        build_problem(robot, q, w, 0.0 if t_min is None else t_min,
                      np.inf if t_max is None else t_max)
    except (ValueError, TypeError) as exc:
        return type(exc), str(exc)
    raise AssertionError("the general path accepted bad input")


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_bad_input_gets_the_general_messages(method):
    sq = CableRobot.paper_square()
    a = sq.anchors[1].tolist()
    cases = [
        (a, [0.0, 1.0], None, None, SingularPoseError),
        ([0.0, np.nan], [0.0, 1.0], None, None, ValueError),
        ([0.0, 0.0], [np.inf, 1.0], None, None, ValueError),
        ([0.0, 0.0], [0.0, 1.0], 2.0, 1.0, ValueError),
        ([0.0, 0.0], [0.0, 1.0], -1.0, 1.0, ValueError),
        ([0.0, 0.0], [0.0, 1.0], 0.0, np.nan, ValueError),
        ([0.0, 0.0, 0.0], [0.0, 1.0], None, None, ValueError),
        ([0.0, 0.0], [0.0, 1.0, 2.0], None, None, ValueError),
        (["a", 0.0], [0.0, 1.0], None, None, TypeError),
    ]
    for q, w, lo, hi, kind in cases:
        with pytest.raises(kind) as info:
            allocate(sq, q, w, method, lo, hi)
        etype, msg = _general_error(sq, q, w, lo, hi)
        assert isinstance(info.value, etype) and str(info.value) == msg, (q, w, lo, hi)


def test_infeasible_and_outside_scale_poses():
    sq = CableRobot.paper_square()
    out = allocate(sq, [0.1, 0.0], [0.0, 1.0], "qp", 0.1, 0.2)
    assert out.status == Status.INFEASIBLE and out.feasible is False
    assert np.isnan(out.tensions).all() and np.isnan(out.residual)
    # issue 12: a scalar t_ref at large force used to raise; the fast path serves 1e150 N too
    big = allocate(sq, [0.05, -0.02], [0.0, 1e150], "qp")
    assert big.status == Status.OPTIMAL
    assert big.residual <= 1e-9 * 1e150 * 10


def test_compiled_verification_against_numpy():
    """The compiled check (both paths) against the formula written out in NumPy."""
    rng = np.random.default_rng(5)
    robot = CableRobot.preset("cogiro")
    Q = _poses(robot, 200, rng)
    W = rng.normal(size=(200, 6)) * 100.0
    p = build_problem(robot, Q, W, 1.0, rng.uniform(50.0, 60.0, (200, 8)))
    T = rng.uniform(0.0, 70.0, (200, 8))
    T[::7, 3] = np.nan
    res, viol, ok = verify_tensions(p, T, 1e-2)
    r = np.einsum("pij,pj->pi", p.S, T) - p.force
    np.testing.assert_allclose(res, np.linalg.norm(r, axis=1), rtol=1e-13)
    v = np.maximum(p.t_min - T, T - p.t_max).max(axis=1)
    np.testing.assert_allclose(viol, np.maximum(v, 0.0), rtol=1e-15)
    bm = np.where(np.isfinite(p.t_max), p.t_max, p.t_min).max(axis=1)
    allowed = 1e-2 * (np.linalg.norm(p.force, axis=1) + np.abs(T).sum(axis=1) + bm)
    expect = np.isfinite(T).all(axis=1) & (res <= allowed) & (viol <= allowed)
    np.testing.assert_array_equal(ok, expect)
    assert not ok[::7].any()


def _general(robot, Q, W, method, lo, hi):
    """The general path on the same input (NumPy problem, kernel entry point, finalize)."""
    lo = robot.t_min if lo is None else lo
    hi = robot.t_max if hi is None else hi
    problem = build_problem(robot, Q, W, lo, hi, invalid="mark")
    return dispatch.solve_problem(problem, method_info(method))


def _assert_same_batch(a, b):
    for f in ("tensions", "objective", "residual", "bound_violation", "feasible"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
    assert (a.status == b.status).all()
    assert a.status.dtype == b.status.dtype == object
    assert set(a.extras) == set(b.extras)
    np.testing.assert_array_equal(a.extras["dual"], b.extras["dual"])
    if "iterations" in b.extras:
        np.testing.assert_array_equal(a.extras["iterations"], b.extras["iterations"])
        assert a.extras["iterations"].dtype == np.int64
    assert a.extras["retried"] == b.extras["retried"]
    assert (a.method, a.backend) == (b.method, b.backend)


@pytest.mark.parametrize("method", ["qp", "lp"])
@pytest.mark.parametrize("kind", [*BOUNDS, "per pose"], ids=["robot", "scalars", "arrays",
                                                              "per-pose"])
@pytest.mark.parametrize("name", ROBOTS)
def test_batch_driver_bit_identical_to_the_general_path(name, kind, method, monkeypatch):
    """More poses than a driver chunk and than one block of the thread pool, invalid ones too."""
    robot = _robot(name)
    rng = np.random.default_rng(17)
    N = 4500  # above simplex.PARALLEL_MIN: blocks on the thread pool
    Q = _poses(robot, N, rng)
    W = rng.normal(size=(N, robot.dof)) * 10.0 ** rng.integers(-7, 7, (N, 1))
    if kind == "per pose":
        lo = rng.uniform(0.0, 1.0, (N, robot.n_cables))
        hi = lo + rng.uniform(0.0, 50.0, (N, robot.n_cables))
    else:
        lo, hi = _bounds(robot, kind)
    # half the wrenches S t of tensions within the bounds: many optimal poses
    e_lo = np.broadcast_to(robot.t_min if lo is None else lo, (N, robot.n_cables))[::2]
    e_hi = np.broadcast_to(robot.t_max if hi is None else hi, (N, robot.n_cables))[::2]
    T = rng.uniform(e_lo, np.where(np.isfinite(e_hi), e_hi, e_lo + 10.0))
    W[::2] = (robot.structure_matrix(Q[::2]) @ T[..., None])[..., 0]
    if kind == "per pose":
        hi[::97, 0] = np.inf
        lo[3, 1] = hi[3, 1] + 1.0  # t_min > t_max: this pose alone is invalid
        hi[4, 2] = np.nan
    Q[5, 0] = np.nan  # a pose with NaN
    W[6, 1] = np.inf  # a wrench with infinity
    Q[7, :robot.dim] = robot.anchors[0] - robot.attachments[0]  # a cable of zero length
    if robot.dof > robot.dim:
        Q[7, robot.dim:] = 0.0
    ref = _general(robot, Q, W, method, lo, hi)
    calls = []
    real = dispatch.build_problem
    monkeypatch.setattr(dispatch, "build_problem", lambda *a, **k: calls.append(1) or real(*a, **k))
    got = allocate(robot, Q, W, method, lo, hi)
    assert not calls  # the compiled driver served the batch
    _assert_same_batch(got, ref)
    bad = [5, 6, 7] + ([3, 4] if kind == "per pose" else [])
    assert (got.status[bad] == "invalid input").all()
    assert (got.status == "optimal").sum() > N // 20


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_batch_driver_shared_wrench_and_lists(method):
    """A wrench ``(m,)`` shared by every pose, and poses given as a nested list."""
    robot = _robot("spidar")
    Q = _poses(robot, 40, np.random.default_rng(2))
    w = [0.5, -2.0, 9.0]
    got = allocate(robot, Q.tolist(), w, method, 0.5, 30.0)
    _assert_same_batch(got, _general(robot, Q, w, method, 0.5, 30.0))
    one = allocate(robot, Q[3], w, method, 0.5, 30.0)
    np.testing.assert_array_equal(one.tensions, got.tensions[3])


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_batch_driver_errors_are_the_general_paths(method):
    """Bad batch input the general path raises for (not one pose's fault) raises the same."""
    sq = CableRobot.paper_square()
    Q = np.zeros((3, 2))
    cases = [
        (Q, [np.nan, 1.0], None, None),  # a shared wrench with NaN
        (Q, np.zeros((3, 2)), -1.0, 1.0),  # a shared negative t_min
        (Q, np.zeros((3, 2)), 2.0, 1.0),  # shared t_min > t_max
        (Q, np.zeros((3, 2)), 0.0, np.full(4, np.nan)),
        (Q, np.zeros((2, 2)), None, None),  # wrong number of wrenches
        (np.zeros((3, 3)), np.zeros((3, 2)), None, None),  # wrong pose width
    ]
    for q, w, lo, hi in cases:
        with pytest.raises((ValueError, TypeError)) as info:
            allocate(sq, q, w, method, lo, hi)
        etype, msg = _general_error(sq, q, w, lo, hi)
        assert isinstance(info.value, etype) and str(info.value) == msg, (w, lo, hi)


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_retry_writes_the_general_paths_answers(method):
    """The retry hand-off (poses a kernel leaves failed): the general path's rows, written in."""
    robot = _robot("cogiro")
    rng = np.random.default_rng(8)
    Q = _poses(robot, 30, rng)
    W = robot.holding_wrench(Q) + rng.uniform(-50, 50, (30, 6))
    X = np.ascontiguousarray(Q)
    F = np.ascontiguousarray(W)
    bnd = np.array([np.broadcast_to(robot.t_min, (8,)), np.broadcast_to(robot.t_max, (8,))])
    bnd = np.ascontiguousarray(bnd.reshape(2, 1, 8))
    idx = np.array([2, 11, 29])
    T = np.full((30, 8), -1.0)
    status = np.full(30, -1, dtype=np.int8)
    info = np.full((6, 30), -1.0)
    dispatch._retry_poses(robot, method, X, F, bnd, idx, T, status, info)
    ref = _general(robot, Q[idx], W[idx], method, None, None)
    np.testing.assert_array_equal(T[idx], ref.tensions)
    assert [Status(s).code for s in ref.status] == status[idx].tolist()
    np.testing.assert_array_equal(info[1, idx], ref.objective)
    np.testing.assert_array_equal(info[2, idx], ref.residual)
    assert (T[[0, 1, 3]] == -1.0).all()


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_one_pose_from_many_threads(method):
    """Threads calling at once (the driver runs without the GIL) each get their own pose's answer.

    The inputs are the callers' own arrays, read in place by the driver; its outputs are new
    arrays per call.
    """
    from concurrent.futures import ThreadPoolExecutor

    robot = _robot("cogiro")
    rng = np.random.default_rng(21)
    Q = np.zeros((64, 6))  # CoGiRo's workspace (as benchmarks/bench_latency.py)
    Q[:, :3] = rng.uniform(-1.0, 1.0, (64, 3)) * [2.0, 1.5, 0.5] + [0.0, 0.0, 2.0]
    Q[:, 3:] = rng.uniform(-0.05, 0.05, (64, 3))
    W = robot.holding_wrench(Q) + rng.uniform(-100.0, 100.0, (64, 6))
    batch = allocate(robot, Q, W, method)

    def solve(i: int) -> np.ndarray:
        return np.array([allocate(robot, Q[i], W[i], method).tensions for _ in range(20)])

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(solve, range(64)))
    for i, T in enumerate(results):
        np.testing.assert_array_equal(T, np.broadcast_to(batch.tensions[i], T.shape))
    assert (batch.status == "optimal").any()


@pytest.mark.parametrize("name", ROBOTS)
def test_pattern_geometry_is_the_robots_structure_matrix(name):
    """The drivers' geometry (chosen by the pattern's tag) from Python equals the robot's own."""
    from cddr_opt.allocation.kernels.pose import GEOMETRY_TAGS, MOTION_CODES, pattern_geometry

    robot = _robot(name)
    Q = _poses(robot, 7, np.random.default_rng(3))
    k, n, d = len(Q), robot.n_cables, robot.anchors.shape[1]
    L, U, S = np.empty((k, n)), np.empty((k, d, n)), np.empty((k, robot.dof, n))
    valid = np.empty(k, dtype=np.bool_)
    pattern_geometry(GEOMETRY_TAGS[MOTION_CODES[robot.motion]], Q, robot.anchors,
                     robot.attachments, 1e-12, L, U, S, valid)
    assert valid.all()
    np.testing.assert_allclose(S, robot.structure_matrix(Q), rtol=0, atol=1e-14)


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_plan_cache_never_accepts_what_the_general_path_rejects(method):
    """A bound equal to a cached plan's but read differently still gets the general error."""
    sq = CableRobot.paper_square()
    q, w = [0.05, -0.02], [0.0, 1.0]
    assert allocate(sq, q, w, method, 0.0, 10.0).feasible  # caches the (0.0, 10.0) plan
    for hi in (10 + 0j, np.str_("10"), b"10", [10.0], np.array([10.0]), "10", [[10.0] * 5]):
        etype, msg = _general_error(sq, q, w, 0.0, hi)
        with pytest.raises(etype) as info:
            allocate(sq, q, w, method, 0.0, hi)
        assert str(info.value) == msg, hi


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_signed_zero_bounds_are_their_own_plans(method):
    """t_min = -0.0 and 0.0 compare equal; each single pose is still its own batch row."""
    sq = CableRobot.paper_square()
    q, w = np.array([0.05, -0.02]), np.array([0.0, 1.0])
    for lo in (-0.0, 0.0, -0.0):
        one = allocate(sq, q, w, method, lo, 5.0)
        row = allocate(sq, q[None], w, method, lo, 5.0).tensions[0]
        assert one.tensions.tobytes() == row.tobytes(), lo


@pytest.mark.parametrize("method", ["qp", "lp"])
def test_one_pose_input_layouts(method):
    """Read-only, unaligned, strided, big-endian, list and tuple poses: the batch row, unchanged
    input, and no new compiled driver signature."""
    from cddr_opt.allocation.kernels import pose

    robot = _robot("spidar")
    rng = np.random.default_rng(4)
    Q = _poses(robot, 3, rng)
    W = rng.normal(size=(3, robot.dof))
    batch = allocate(robot, Q, W, method, 0.5, 30.0)
    drive = pose.drive_qp if method == "qp" else pose.drive_lp
    q, w = Q[1].copy(), W[1].copy()
    ro = q.copy()
    ro.flags.writeable = False
    raw = bytearray(8 * robot.dof + 1)
    un = np.frombuffer(raw, dtype=np.float64, count=robot.dof, offset=1)
    un[:] = q
    allocate(robot, q, w, method, 0.5, 30.0)
    signatures = len(drive.signatures)
    for x in (q, ro, un, np.repeat(q, 2)[::2], q.astype(">f8"), q.tolist(), tuple(q)):
        before = np.array(x, copy=True)
        one = allocate(robot, x, w, method, 0.5, 30.0)
        assert one.tensions.tobytes() == batch.tensions[1].tobytes(), type(x)
        np.testing.assert_array_equal(np.asarray(x), before)
    assert len(drive.signatures) == signatures


def test_run_driver_rejects_arrays_that_do_not_fit():
    """A wrench of the wrong width, a bounds block of the wrong shape, a non-float array."""
    from cddr_opt.allocation.kernels.pose import run_driver

    _, rob, bnd, *_ = dispatch._robot_entry(CableRobot.paper_square())
    X = np.zeros((3, 2))
    with pytest.raises(ValueError, match="shapes do not fit"):
        run_driver("qp", rob, X, np.ones((3, 1)), bnd, 1)
    with pytest.raises(ValueError, match="shapes do not fit"):
        run_driver("lp", rob, X, np.ones((3, 2)), np.ascontiguousarray(bnd[:, :, :3]), 2)
    with pytest.raises(ValueError, match="float64"):
        run_driver("qp", rob, X.astype(np.float32), np.ones((3, 2)), bnd, 2)
    T, D, info = run_driver("qp", rob, X + 0.01, np.tile([0.0, 1.0], (3, 1)), bnd, 2)
    assert T.shape == (3, 4) and D.shape == (3, 2) and info.shape == (6, 3)


def test_motion_tables_agree_with_the_models():
    """The drivers' pattern codes, m tags and geometry tags agree with the robot models."""
    from cddr_opt.allocation.kernels import norm2, pose
    from cddr_opt.models.robot import DOF

    assert set(pose.MOTION_CODES) == set(DOF)
    for motion, code in pose.MOTION_CODES.items():
        tag = pose.GEOMETRY_TAGS[code]
        assert tag.ndim == code + 1
        assert pose.m_tag(tag).shape == norm2._M_TAGS[DOF[motion]].shape


def test_a_single_poses_shared_iteration_count_cannot_be_written() -> None:
    # one read-only (1,) array per count is shared by every single-pose qp result
    robot = CableRobot.paper_square()
    a = allocate(robot, [0.05, -0.02], [0.3, 0.4], "qp")
    b = allocate(robot, [0.05, -0.02], [0.3, 0.4], "qp")
    assert a.extras["iterations"].base is b.extras["iterations"].base
    with pytest.raises(ValueError):
        a.extras["iterations"].setflags(write=True)
