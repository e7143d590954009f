"""The general path's single-pose shortcuts give exactly what its batch code gives.

A single pose skips some array work on the general path of ``allocate`` (scalar bounds made
directly, the unit scale from Python floats, one-pose verification on scalars, bounds
broadcast once per problem). Each shortcut is checked here against the vectorised code it
replaces: a batch of two copies of the pose, or the bounds given as arrays.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cddr_opt import CableRobot, allocate
from cddr_opt.allocation.problem import _unit_scale, build_problem, make_bounds

SQUARE = CableRobot.paper_square()
X0, F0 = [0.05, -0.02], [0.3, 0.4]


@pytest.mark.parametrize(("lo", "hi"), [(0.1, 10.0), (0, 1), (-0.0, 2.5), (3.0, math.inf),
                                        (1e-9, 1e-7), (2.0, 2.0)])
def test_scalar_bounds_equal_array_bounds(lo: float, hi: float) -> None:
    a, va = make_bounds(lo, hi, 3, 4, per_pose=True)
    b, vb = make_bounds(np.full(4, float(lo)), np.full(4, float(hi)), 3, 4, per_pose=True)
    for x, y in ((a.lo, b.lo), (a.hi, b.hi)):
        assert x.shape == y.shape == (1, 4)
        assert not x.flags.writeable
        np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(np.signbit(x), np.signbit(y))  # -0.0 is kept
    np.testing.assert_array_equal(va, vb)


@pytest.mark.parametrize(("lo", "hi", "err"), [
    (5, 1.0, "t_min > t_max for cable 1: 5 N > 1 N"),
    (-1, 1.0, "t_min must be non-negative"),
    (math.nan, 1.0, "t_min contains NaN"),
    (math.inf, math.inf, "t_min must be finite"),
    (0.0, math.nan, "t_max contains NaN"),
    (10 ** 400, 1.0, None),
])
def test_scalar_bounds_keep_the_general_messages(lo: float, hi: float, err: str | None) -> None:
    with pytest.raises((ValueError, OverflowError)) as exc:
        make_bounds(lo, hi, 1, 4, per_pose=False)
    with pytest.raises(exc.type) as ref:  # the same bounds as arrays: the general code
        make_bounds(np.full(4, lo, dtype=object), hi, 1, 4, per_pose=False)
    assert str(exc.value) == str(ref.value)
    if err is not None:
        assert err in str(exc.value)


@pytest.mark.parametrize("scale", [1e-12, 1e-6, 1e-3, 0.3, 1.0, 1e3, 1e3 * (1 + 1e-15), 1e6,
                                   1e15])
@pytest.mark.parametrize("hi", [10.0, math.inf])
def test_single_pose_unit_scale_is_the_batch_one(scale: float, hi: float) -> None:
    force = np.array([[0.3, -0.4]]) * scale
    bounds, valid = make_bounds(0.1 * scale, hi * scale, 1, 4, per_pose=False)
    one = _unit_scale(force, bounds, valid)
    two = _unit_scale(np.repeat(force, 2, axis=0), bounds, np.ones(2, dtype=bool))
    if two is None:
        assert one is None
    else:
        assert one is not None
        np.testing.assert_array_equal(one, two[:1])
        sc = max(0.4 * scale, 0.1 * scale, hi * scale if math.isfinite(hi) else 0.0)
        assert 0.5 < sc / one[0] <= 1.0  # a power of two bringing the scale into (1/2, 1]
        assert math.frexp(one[0])[0] == 0.5


def test_bounds_are_broadcast_once_per_problem() -> None:
    p = build_problem(SQUARE, np.zeros((5, 2)), F0, 0.1, 10.0)
    assert p.t_min is p.t_min and p.t_max is p.t_max
    assert p.t_min.shape == (5, 4) and not p.t_min.flags.writeable
    np.testing.assert_array_equal(p.t_min, np.full((5, 4), 0.1))
    one = build_problem(SQUARE, X0, F0, 0.1, 10.0)
    assert one.t_min is one.bounds.lo  # one pose: the shared row itself
    lo, hi = one.bounds._c_rows()
    assert lo.flags.writeable and lo.flags.c_contiguous
    np.testing.assert_array_equal(lo, one.bounds.lo)
    np.testing.assert_array_equal(hi, one.bounds.hi)
    assert one.bounds._c_rows()[0] is lo


@pytest.mark.parametrize("method", ["pinv", "linf", "margin", "closed-form", "paper",
                                    "puncture"])
@pytest.mark.parametrize(("f", "lo", "hi"), [(F0, 0.1, 10.0), ([3e5, 4e5], 0.1, 1e7),
                                             ([3e-6, 4e-6], 1e-7, 1e-5), ([30.0, 40.0], 0.1,
                                                                           10.0)])
def test_single_pose_is_its_row_in_a_batch(method: str, f: list[float], lo: float,
                                           hi: float) -> None:
    one = allocate(SQUARE, X0, f, method, lo, hi)
    batch = allocate(SQUARE, [X0, X0], [f, f], method, lo, hi)
    np.testing.assert_array_equal(one.tensions, batch.tensions[0])
    assert one.feasible == bool(batch.feasible[0])
    assert one.status == batch.status[0]
    for name in ("objective", "residual", "bound_violation"):
        a, b = getattr(one, name), float(getattr(batch, name)[0])
        assert isinstance(a, float)
        assert (math.isnan(a) and math.isnan(b)) or a == b
    assert one.backend == batch.backend


def test_single_pose_bad_wrench_raises() -> None:
    with pytest.raises(ValueError, match="force must be finite"):
        allocate(SQUARE, X0, [math.nan, 0.0], "pinv", 0.1, 10.0)
    with pytest.raises(ValueError, match="force must be finite"):  # a batch of one, shared f
        allocate(SQUARE, [X0], [[math.nan, 0.0]], "pinv", 0.1, 10.0)
    marked = allocate(SQUARE, [X0, X0], [[math.nan, 0.0], F0], "linf", 0.1, 10.0)
    assert marked.status[0] == "invalid input" and bool(marked.feasible[1])
