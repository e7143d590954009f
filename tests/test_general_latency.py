"""The general path's per-call caches never serve stale data.

``allocate`` on the general path remembers a few things that do not depend on the pose: the
geometry scale of a robot (:func:`cddr_opt.geometry.geometry_scale`, by the bytes of its
anchors and attachments) and valid shared tension bounds
(:func:`cddr_opt.allocation.problem.make_bounds`, by their values). Each cache is checked
here against a second robot, a robot with other limits, arrays passed and then changed in
place, values that compare equal but differ (``-0.0``), and the uncached code (per-pose bound
rows, which are never remembered).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cddr_opt import CableRobot, allocate
from cddr_opt.allocation import problem as problem_mod
from cddr_opt.allocation.problem import build_problem, force_scale, make_bounds
from cddr_opt.geometry import geometry_scale

SQUARE = CableRobot.paper_square()
X0, F0 = [0.05, -0.02], [0.3, 0.4]


def _direct_scale(robot: CableRobot) -> float:
    return max(float(np.max(np.abs(robot.anchors))),
               float(np.max(np.abs(robot.attachments)))) or 1.0


def test_geometry_scale_is_per_robot() -> None:
    small = CableRobot(SQUARE.anchors * 0.5)
    big = CableRobot.preset("cogiro")
    for robot in (SQUARE, small, big, SQUARE, small, big):
        assert geometry_scale(robot) == _direct_scale(robot)
    assert geometry_scale(small) == 0.5 * geometry_scale(SQUARE)
    # the same anchors with platform attachments: the attachments count
    body = CableRobot(SQUARE.anchors, motion="1R2T", attachments=SQUARE.anchors * 3.0)
    assert geometry_scale(body) == 3.0 * geometry_scale(SQUARE) == _direct_scale(body)


def test_geometry_scale_follows_anchors_changed_in_place() -> None:
    # a CableRobot's arrays cannot be made writeable (tests/test_robot.py); a duck-typed
    # robot's float64 arrays can change in place: the cache is keyed by their values
    class Like:
        anchors = np.array(SQUARE.anchors, dtype=np.float64)
        attachments = np.zeros_like(SQUARE.anchors)

    robot = Like()
    before = geometry_scale(robot)  # type: ignore[arg-type]
    robot.anchors[0, 0] = -7.0
    assert geometry_scale(robot) == 7.0 != before  # type: ignore[arg-type]
    robot.anchors[0, 0] = SQUARE.anchors[0, 0]
    assert geometry_scale(robot) == before  # type: ignore[arg-type]


def test_geometry_scale_of_other_array_types() -> None:
    class Like:  # duck-typed robot with float32 arrays: computed, never cached wrongly
        anchors = np.array([[1.5, 0.0], [0.0, -2.5]], dtype=np.float32)
        attachments = np.zeros((2, 2), dtype=np.float32)

    assert geometry_scale(Like()) == 2.5  # type: ignore[arg-type]


def test_bounds_cache_copies_the_callers_arrays() -> None:
    lo, hi = np.full(4, 0.1), np.full(4, 10.0)
    a, _ = make_bounds(lo, hi, 1, 4, per_pose=False)
    lo[:] = 0.5  # the caller changes its array after the call
    hi[0] = 3.0
    np.testing.assert_array_equal(a.lo, np.full((1, 4), 0.1))
    np.testing.assert_array_equal(a.hi, np.full((1, 4), 10.0))
    b, _ = make_bounds(lo, hi, 1, 4, per_pose=False)
    np.testing.assert_array_equal(b.lo, np.full((1, 4), 0.5))
    np.testing.assert_array_equal(b.hi, [[3.0, 10.0, 10.0, 10.0]])
    assert not np.shares_memory(b.lo, lo) and not b.lo.flags.writeable


def test_allocate_sees_bounds_changed_in_place() -> None:
    lo = np.full(4, 0.1)
    first = allocate(SQUARE, X0, F0, "linf", lo, 10.0)
    lo[:] = 2.0
    second = allocate(SQUARE, X0, F0, "linf", lo, 10.0)
    fresh = allocate(SQUARE, [X0, X0], [F0, F0], "linf", np.full((2, 4), 2.0), 10.0)
    assert np.all(second.tensions >= 2.0) and not np.array_equal(first.tensions,
                                                                  second.tensions)
    np.testing.assert_array_equal(second.tensions, fresh.tensions[0])


@pytest.mark.parametrize("method", ["pinv", "linf", "qp", "closed-form", "margin"])
def test_robots_with_other_limits_get_their_own_bounds(method: str) -> None:
    robots = [CableRobot(SQUARE.anchors, t_min=lo, t_max=hi)
              for lo, hi in ((0.1, 10.0), (1.0, 10.0), (0.1, 4.0), (0.1, 10.0))]
    opts = {"solver": "daqp"} if method == "qp" else {}
    rng = np.random.default_rng(5)
    for _ in range(3):
        for robot in robots:  # alternate robots: no cache may carry one robot's limits over
            x, f = rng.uniform(-0.25, 0.25, 2), rng.uniform(-1.0, 1.0, 2)
            one = allocate(robot, x, f, method, **opts)
            # the same pose with per-pose bound rows (never cached), in a batch of two
            lo2 = np.repeat(robot.t_min[None], 2, axis=0)
            hi2 = np.repeat(robot.t_max[None], 2, axis=0)
            ref = allocate(robot, [x, x], [f, f], method, lo2, hi2, **opts)
            np.testing.assert_array_equal(one.tensions, ref.tensions[0])
            assert one.status == ref.status[0]
            if one.feasible:
                assert np.all(one.tensions >= robot.t_min - 1e-9)
                assert np.all(one.tensions <= robot.t_max + 1e-9)


@pytest.mark.parametrize(("lo", "hi"), [(0.0, 1.0), (-0.0, 1.0), (0.0, -0.0), (-0.0, 0.0),
                                        (-0.0, -0.0), (0, 1), (1, 1.0), (0.5, math.inf)])
def test_scalar_bounds_keep_their_sign_and_value(lo: float, hi: float) -> None:
    for _ in range(2):  # the second call is served from the cache
        b, valid = make_bounds(lo, hi, 3, 4, per_pose=True)
        assert valid.tolist() == [True] * 3
        for got, want in ((b.lo, lo), (b.hi, hi)):
            ref = np.full((1, 4), float(want))
            np.testing.assert_array_equal(got, ref)
            np.testing.assert_array_equal(np.signbit(got), np.signbit(ref))
            assert not got.flags.writeable


@pytest.mark.parametrize(("lo", "hi"), [
    (np.array([0.0, -0.0, 0.0, 0.0]), np.array([1.0, 2.0, 3.0, 4.0])),
    (np.array([-0.0, 0.0, 0.0, 0.0]), np.array([1.0, 2.0, 3.0, 4.0])),
    (np.array([[0.1, 0.2, 0.3, 0.4]]), 5.0),
    (0.1, [[5.0, 6.0, 7.0, 8.0]]),
    (np.array(0.25), np.array([1.0, 2.0, 3.0, 4.0])),
])
def test_array_bounds_cached_equal_uncached(lo: object, hi: object) -> None:
    N = 3
    ref_lo = np.broadcast_to(np.asarray(lo, dtype=float), (N, 4))
    ref_hi = np.broadcast_to(np.asarray(hi, dtype=float), (N, 4))
    for _ in range(2):
        b, valid = make_bounds(lo, hi, N, 4, per_pose=True)  # type: ignore[arg-type]
        assert b.shared and valid.all() and valid.shape == (N,)
        lo_f, hi_f = b.full(N)
        for got, want in ((lo_f, ref_lo), (hi_f, ref_hi)):
            np.testing.assert_array_equal(got, want)
            np.testing.assert_array_equal(np.signbit(got), np.signbit(want))
    # per-pose rows (the uncached code) give the same values
    c, _ = make_bounds(np.array(ref_lo), np.array(ref_hi), N, 4, per_pose=True)
    np.testing.assert_array_equal(c.lo, b.full(N)[0])
    np.testing.assert_array_equal(c.hi, b.full(N)[1])


def test_other_cable_counts_are_other_entries() -> None:
    a, _ = make_bounds(0.1, 10.0, 1, 4, per_pose=False)
    b, _ = make_bounds(0.1, 10.0, 1, 8, per_pose=False)
    assert a.lo.shape == (1, 4) and b.lo.shape == (1, 8)
    c, _ = make_bounds(np.full(4, 0.1), np.full(4, 10.0), 1, 4, per_pose=False)
    d, _ = make_bounds(np.full(8, 0.1), np.full(8, 10.0), 1, 8, per_pose=False)
    assert c.lo.shape == (1, 4) and d.lo.shape == (1, 8)


@pytest.mark.parametrize(("lo", "hi", "err"), [
    (np.array([0.1, -1.0, 0.1, 0.1]), 1.0, "t_min must be non-negative"),
    (np.array([0.1, 0.1, 0.1, math.nan]), 1.0, "t_min contains NaN"),
    (0.1, np.array([1.0, 1.0, 0.05, 1.0]), "t_min > t_max for cable 3"),
    (np.full(3, 0.1), 1.0, "t_min must be a scalar, shape (4,) or (1, 4); got (3,)"),
])
def test_invalid_bounds_are_never_cached(lo: object, hi: object, err: str) -> None:
    for _ in range(2):  # the second call raises the same message: nothing was remembered
        with pytest.raises(ValueError) as exc:
            make_bounds(lo, hi, 1, 4, per_pose=False)  # type: ignore[arg-type]
        assert err in str(exc.value)


def test_bound_messages_keep_their_order() -> None:
    # t_min's shape error comes before t_max's type error, as in the uncached code
    with pytest.raises(ValueError, match="t_min must be a scalar"):
        make_bounds(np.zeros(3), "x", 1, 4, per_pose=False)
    with pytest.raises(TypeError, match="t_max must be a number or an array of numbers"):
        make_bounds(np.zeros(4), "x", 1, 4, per_pose=False)
    with pytest.raises(TypeError, match="t_min must be a number or an array of numbers"):
        make_bounds(b"x", np.zeros(4), 1, 4, per_pose=False)


def test_bounds_cache_is_bounded() -> None:
    for k in range(problem_mod._BOUNDS_SIZE + 10):
        make_bounds(0.001 * k, 10.0, 1, 4, per_pose=False)
        make_bounds(np.full(4, 0.001 * k), np.full(4, 10.0), 1, 4, per_pose=False)
    assert len(problem_mod._BOUNDS) <= problem_mod._BOUNDS_SIZE
    b, _ = make_bounds(0.0015, 10.0, 1, 4, per_pose=False)
    np.testing.assert_array_equal(b.lo, np.full((1, 4), 0.0015))


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
def test_first_row_scale_is_the_force_scale_of_the_bounds(scale: float) -> None:
    for lo, hi in ((0.1, 10.0), (0.1, math.inf), (0.0, 0.0), (np.array([0.1, 0.2, 3.0, 0.0]),
                                                              np.array([1.0, math.inf, 4.0,
                                                                        2.0]))):
        b, _ = make_bounds(np.asarray(lo) * scale, np.asarray(hi) * scale, 1, 4, False)
        assert b.first_row_scale() == float(force_scale(np.zeros((1, 2)), b.lo, b.hi)[0])
        assert b.first_row_scale() is b.first_row_scale()  # remembered


def test_shared_bounds_serve_problems_of_any_size() -> None:
    one = build_problem(SQUARE, X0, F0, 0.1, 10.0)
    many = build_problem(SQUARE, np.zeros((5, 2)), F0, 0.1, 10.0)
    again = build_problem(SQUARE, X0, F0, 0.1, 10.0)
    assert one.t_min.shape == (1, 4) and many.t_min.shape == (5, 4)
    assert again.t_min.shape == (1, 4)
    np.testing.assert_array_equal(many.t_max, np.full((5, 4), 10.0))


def test_single_pose_wrench_checks_unchanged() -> None:
    with pytest.raises(ValueError, match="force must be finite"):
        allocate(SQUARE, X0, [math.inf, 0.0], "pinv", 0.1, 10.0)
    with pytest.raises(ValueError, match="force must be finite"):
        allocate(SQUARE, [X0], [[0.0, math.nan]], "linf", 0.1, 10.0)
    with pytest.raises(ValueError, match=r"x must be finite: got \[nan, 0.0\]"):
        allocate(SQUARE, [math.nan, 0.0], F0, "pinv", 0.1, 10.0)
    with pytest.raises(TypeError, match="x must be an array of numbers"):
        allocate(SQUARE, "ab", F0, "pinv", 0.1, 10.0)
    with pytest.raises(ValueError, match=r"x must have shape \(2,\) or \(N, 2\)"):
        allocate(SQUARE, [0.0, 0.0, 0.0], F0, "pinv", 0.1, 10.0)


def test_default_option_fields_fit_every_batch() -> None:
    from cddr_opt.allocation.methods.optimise import _constant

    for N, n in ((1, 4), (3, 4), (1, 8), (3, 4)):  # remembered by (value, N, n)
        for value in (1.0, 0.0):
            c = _constant(value, N, n)
            assert c.shape == (N, n) and not c.flags.writeable
            np.testing.assert_array_equal(c, np.full((N, n), value))


@pytest.mark.parametrize("N", [1, 3, 1])
def test_default_weights_and_cost_are_the_explicit_ones(N: int) -> None:
    rng = np.random.default_rng(N)
    X, F = rng.uniform(-0.25, 0.25, (N, 2)), rng.uniform(-1.0, 1.0, (N, 2))
    x, f = (X[0], F[0]) if N == 1 else (X, F)
    for method, default, explicit in (("qp", {"solver": "daqp"},
                                       {"solver": "daqp", "weights": 1.0, "t_ref": 0.0}),
                                      ("lp", {"solver": "highs"},
                                       {"solver": "highs", "cost": 1.0}),
                                      ("lp", {"verify_tol": 1e-8},
                                       {"verify_tol": 1e-8, "cost": np.ones(4)})):
        a = allocate(SQUARE, x, f, method, 0.1, 10.0, **default)
        b = allocate(SQUARE, x, f, method, 0.1, 10.0, **explicit)
        np.testing.assert_array_equal(a.tensions, b.tensions)
        np.testing.assert_array_equal(a.objective, b.objective)
    with pytest.raises(ValueError, match="weights must be strictly positive"):
        allocate(SQUARE, x, f, "qp", 0.1, 10.0, solver="daqp", weights=0.0)


def test_bounded_above_is_per_bounds() -> None:
    a, _ = make_bounds(0.1, 10.0, 1, 4, per_pose=False)
    b, _ = make_bounds(0.1, math.inf, 1, 4, per_pose=False)
    c, _ = make_bounds(np.zeros((2, 4)), np.array([[1.0] * 4, [1.0, 1.0, 1.0, math.inf]]), 2, 4,
                       per_pose=True)
    for _ in range(2):
        assert a.bounded_above and not b.bounded_above and not c.bounded_above
    with pytest.raises(ValueError, match="needs a finite t_max"):
        allocate(SQUARE, X0, F0, "margin", 0.1, math.inf)
    assert allocate(SQUARE, X0, F0, "margin", 0.1, 10.0).feasible


@pytest.mark.parametrize("N", [0, 1, 5])
def test_polygon_gather_and_pairs_are_numpys(N: int) -> None:
    from cddr_opt.allocation.methods.polygon import _along, _pairs

    rng = np.random.default_rng(N)
    P, ok = rng.normal(size=(N, 7, 2)), rng.normal(size=(N, 7)) > 0
    order = np.argsort(rng.normal(size=(N, 7)), axis=1)
    np.testing.assert_array_equal(_along(P, order),
                                  np.take_along_axis(P, order[..., None], axis=1))
    np.testing.assert_array_equal(_along(ok, order), np.take_along_axis(ok, order, axis=1))
    for m in (4, 8, 4):
        iu, ju = _pairs(m)
        ref = np.triu_indices(m, k=1)
        np.testing.assert_array_equal(iu, ref[0])
        np.testing.assert_array_equal(ju, ref[1])
        assert not iu.flags.writeable and not ju.flags.writeable


def test_scaled_bounds_are_per_factor() -> None:
    b, _ = make_bounds(np.array([100.0, 200.0, 300.0, 400.0]), 5000.0, 1, 4, per_pose=False)
    for s in (8192.0, 4096.0, 8192.0, 0.5, -0.0, 0.0, -0.0):
        with np.errstate(divide="ignore", invalid="ignore"):
            got = b.scaled(np.array([s]))
            want_lo, want_hi = b.lo / s, b.hi / s
        np.testing.assert_array_equal(got.lo, want_lo)
        np.testing.assert_array_equal(got.hi, want_hi)
        np.testing.assert_array_equal(np.signbit(got.hi), np.signbit(want_hi))
    two = b.scaled(np.array([2.0, 4.0]))  # a batch: per-pose rows, never remembered
    np.testing.assert_array_equal(two.hi, [[2500.0] * 4, [1250.0] * 4])
    cogiro = CableRobot.preset("cogiro")  # limits 100..5000 N: every pose is rescaled
    q = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    w = cogiro.holding_wrench(q)
    for f in (w, 1e-3 * w, w):
        one = allocate(cogiro, q, f, "linf", 100.0, np.full(8, 5000.0))
        ref = allocate(cogiro, [q, q], [f, f], "linf", np.full((2, 8), 100.0), 5000.0)
        np.testing.assert_array_equal(one.tensions, ref.tensions[0])
        assert one.status == ref.status[0]


@pytest.mark.parametrize("t", [[0.5, 0.5, 0.5, 0.5], [1.0, 2.0, 3.0, 4.0], [0.1, math.nan, 1.0,
                                                                             1.0]])
def test_single_pose_finalize_is_the_batch_check(t: list[float]) -> None:
    from cddr_opt.allocation.result import MethodOutput, finalize
    from cddr_opt.allocation.status import OPTIMAL

    one = build_problem(SQUARE, X0, F0, 0.1, 10.0)
    two = build_problem(SQUARE, [X0, X0], [F0, F0], 0.1, 10.0)
    exact = allocate(SQUARE, X0, F0, "lp", 0.1, 10.0).tensions
    for T in (np.array([t]), exact[None]):
        a = finalize(one, MethodOutput(T, np.array([OPTIMAL], dtype=np.int8), np.ones(1), "x"),
                     "m", 0.0)
        b = finalize(two, MethodOutput(np.repeat(T, 2, axis=0),
                                       np.full(2, OPTIMAL, dtype=np.int8), np.ones(2), "x"),
                     "m", 0.0)
        np.testing.assert_array_equal(a.tensions, b.tensions[0])
        assert a.status == b.status[0] and a.feasible == bool(b.feasible[0])
        for name in ("residual", "bound_violation", "objective"):
            x, y = getattr(a, name), float(getattr(b, name)[0])
            assert (math.isnan(x) and math.isnan(y)) or x == y
    with pytest.raises(ValueError, match=r"tensions must have shape \(1, 4\), got \(1, 3\)"):
        finalize(one, MethodOutput(np.zeros((1, 3)), np.array([OPTIMAL], dtype=np.int8),
                                   np.ones(1), "x"), "m", 0.0)


def test_kernel_lookup_is_the_registrys() -> None:
    from cddr_opt.allocation.feasibility import compiled_kernel
    from cddr_opt.allocation.methods.optimise import _kernel

    for name in ("qp", "lp", "linf", "margin", "qp"):
        assert _kernel(name) is compiled_kernel(name) is not None
    assert _kernel("no-such-method") is None


def test_remembered_bounds_cannot_be_written_by_a_caller() -> None:
    # shared bounds are remembered across calls: a caller's write must not reach them
    p = build_problem(SQUARE, X0, F0, 0.2, 10.0)
    for a in (p.bounds.lo, p.bounds.hi):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a.setflags(write=True)
    q = build_problem(SQUARE, X0, F0, [0.2, 0.3, 0.2, 0.3], np.full(4, 9.0))
    with pytest.raises(ValueError):
        q.bounds.lo.setflags(write=True)
    assert not hasattr(p.bounds, "kernel_rows")  # the compiled check's rows are private
    res = allocate(SQUARE, X0, F0, "linf", 0.2, 10.0)
    assert res.status == "optimal"
    assert np.all(res.tensions >= 0.2) and np.all(res.tensions <= 10.0)


def test_scalar_bound_cache_separates_signed_zeros() -> None:
    # each order on its own: the second call must not be served the first's entry
    a, _ = make_bounds(0.0, 1.0, 1, 4, per_pose=False)
    b, _ = make_bounds(-0.0, 1.0, 1, 4, per_pose=False)
    assert not np.signbit(a.lo).any() and np.signbit(b.lo).all()
    c, _ = make_bounds(-0.0, 2.0, 1, 4, per_pose=False)
    d, _ = make_bounds(0.0, 2.0, 1, 4, per_pose=False)
    assert np.signbit(c.lo).all() and not np.signbit(d.lo).any()


def test_a_bound_too_large_for_a_float_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="t_min is too large"):
        allocate(SQUARE, X0, F0, "linf", 10**400, 10**401)
    with pytest.raises(ValueError, match="t_max is too large"):
        allocate(SQUARE, X0, F0, "linf", 0.1, 10**400)


def test_remembered_scaled_bounds_cannot_be_written_by_a_caller() -> None:
    # CoGiRo's limits are outside the unit range: one pose's scaled bounds are remembered
    robot = CableRobot.preset("cogiro")
    q = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    unit = build_problem(robot, q, robot.holding_wrench(q)).unit()
    for a in (unit.bounds.lo, unit.bounds.hi):
        with pytest.raises(ValueError):
            a.setflags(write=True)
    again = build_problem(robot, q, robot.holding_wrench(q)).unit()
    assert again.bounds is unit.bounds  # the same remembered object: it must stay intact
