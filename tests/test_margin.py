"""The maximum-margin method against hand values, cvxpy/Clarabel and exact feasibility."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest
from problems import feasible_reference, random_layout, random_problems

from cddr_opt import CableRobot, allocate

SQUARE = CableRobot.paper_square()


def test_square_centre_hand_values():
    """At the centre with bounds [0, 10]: f = 0 gives t = 5 everywhere (margin 5); f = (0, 1)
    needs t3 + t4 - t1 - t2 = sqrt2 and by symmetry t1 = t2 = a, t3 = t4 = a + 1/sqrt2, so the
    margin is max_a min(a, 10 - a - 1/sqrt2) = (10 - 1/sqrt2) / 2."""
    a = allocate(SQUARE, [0.0, 0.0], [0.0, 0.0], "margin", 0.0, 10.0)
    np.testing.assert_allclose(a.tensions, 5.0, atol=1e-9)
    assert a.objective == pytest.approx(5.0)
    b = allocate(SQUARE, [0.0, 0.0], [0.0, 1.0], "margin", 0.0, 10.0)
    assert b.objective == pytest.approx((10 - 1 / np.sqrt(2)) / 2, abs=1e-9)
    t = b.tensions
    assert min(t.min(), 10 - t.max()) == pytest.approx(b.objective, abs=1e-9)


def _cvxpy_margin(S, f, lo, hi):
    t, s = cp.Variable(S.shape[1]), cp.Variable()
    prob = cp.Problem(cp.Maximize(s), [S @ t == f, t >= lo + s, t <= hi - s])
    prob.solve(solver="CLARABEL", tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11)
    return s.value


@pytest.mark.parametrize("n", [3, 4, 6])
def test_random_against_cvxpy_and_feasibility(n):
    rng = np.random.default_rng(20 + n)
    robot = {4: SQUARE}.get(n) or random_layout(rng, n)
    X, F, lo, hi = random_problems(rng, robot, 40)
    a = allocate(robot, X, F, "margin", lo, hi)
    S = robot.structure_matrix(X)
    feas = feasible_reference(S, F, lo, hi)
    np.testing.assert_array_equal(a.feasible, feas)
    assert 0 < feas.sum() < len(X)
    for p in np.flatnonzero(feas)[:15]:
        ref = _cvxpy_margin(S[p], F[p], lo[p], hi[p])
        assert a.objective[p] == pytest.approx(ref, abs=1e-7)
        t = a.tensions[p]
        assert min((t - lo[p]).min(), (hi[p] - t).min()) == pytest.approx(ref, abs=1e-7)


def test_needs_finite_t_max():
    with pytest.raises(ValueError, match="finite t_max"):
        allocate(SQUARE, [0.0, 0.0], [0.0, 1.0], "margin", 0.0, np.inf)
