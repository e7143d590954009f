"""The compiled types the warm-up (``python -m cddr_opt.warm``) covers are the ones calls reach.

numba compiles a kernel once per combination of argument types, the read-only flag included,
so a read-only input (a robot's frozen bounds, a result's arrays) must not start a new
compilation of an LP kernel (10-40 s cold each): :func:`~cddr_opt.allocation.kernels.simplex.
as_batch` hands the kernels writeable arrays, the type the warm-up compiles.
"""

from __future__ import annotations

import numpy as np
import pytest

from cddr_opt.allocation.kernels import feasibility, linear, linf, margin

SOLVERS = [
    (linear.solve_linear, linear._linear_range),
    (linf.solve_linf, linf._linf_range),
    (margin.solve_margin, margin._margin_range),
    (feasibility.feasible, feasibility._feasible_range),
]


def _frozen(a: np.ndarray) -> np.ndarray:
    out = np.array(a)
    out.setflags(write=False)
    return out


@pytest.mark.parametrize(("solve", "kernel"), SOLVERS, ids=["lp", "linf", "margin", "feasible"])
def test_read_only_inputs_reuse_the_kernels_compiled_type(solve, kernel) -> None:
    S = np.array([[[1.0, -1.0, 0.5], [0.2, 0.3, -1.0]], [[1.0, 0.0, -1.0], [0.0, 1.0, -1.0]]])
    w = np.array([[0.1, -0.2], [0.3, 0.1]])
    lo, hi = np.full(3, 0.1), np.full(3, 2.0)
    want = solve(S, w, lo, hi)
    compiled = set(kernel.signatures)
    got = solve(_frozen(S), _frozen(w), _frozen(lo), _frozen(hi[None, :]))
    assert set(kernel.signatures) == compiled  # no new specialisation for read-only arrays
    per_pose = solve(S, w, lo, np.tile(hi, (2, 1)))  # a shared t_min row, t_max per pose
    assert set(kernel.signatures) == compiled
    np.testing.assert_array_equal(per_pose.tensions, want.tensions)
    np.testing.assert_array_equal(got.status, want.status)
    np.testing.assert_array_equal(got.tensions, want.tensions)


@pytest.mark.parametrize("m", [0, 7, 2.0, "3", True])
def test_warm_rejects_a_dimension_that_is_not_1_to_6(m) -> None:
    from cddr_opt.warm import warm

    with pytest.raises(ValueError, match="m must be a wrench dimension"):
        warm(m)


def test_warm_command_reads_its_dimensions() -> None:
    from cddr_opt.warm import _dimensions, main

    assert _dimensions([]) == [None]  # no argument: every dimension (CI's call)
    assert _dimensions(["2", "6"]) == [2, 6]
    for argv in (["x"], ["7"], ["0"], ["2", "-1"]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
