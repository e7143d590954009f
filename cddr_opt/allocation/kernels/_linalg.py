"""Small dense symmetric solves for the compiled kernels (numba, no allocation, no views).

The matrices are ``m x m`` with ``m <= 6`` (the wrench dimension), stored in preallocated
``(m, m)`` scratch arrays of which only the lower triangle is read. The factorisation is the
square-root-free Cholesky ``H = L D L^T`` (``L`` unit lower triangular): backward stable for a
symmetric positive (semi)definite ``H`` without pivoting, so the residual of a solve is
``O(eps |H| |x|)`` however ill-conditioned ``H`` is.

A pivot at or below ``piv_tol`` (absolute: the caller scales it, e.g. by the trace of the
all-free matrix) marks a direction in which ``H`` is singular. :func:`ldl_factor` can replace
such a pivot ``k`` by ``reg * v^T A v`` with ``v = L^{-T} e_k`` -- the null direction of the
factorised part -- and ``A`` a reference matrix (the all-free Hessian of a kernel). That is a
rank-one change ``H + delta (L e_k)(L e_k)^T`` outside the range of ``H``: for a right-hand side
in the range of ``H`` the solve stays the exact (minimum-change) solution, and only the
component along the null direction is regularised. Shared by the kernels of this package.

The dimension argument ``mt`` of every routine is read through :func:`dim`: a tag array with
``m`` dimensions gives one specialisation per ``m`` (hot code: loops of fixed length,
unrolled), an integer ``m`` one specialisation that serves every ``m`` (rarely run code, whose
fixed-length loops would not pay for their compile time).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

__all__ = ["dim", "ldl_factor", "ldl_solve"]


def dim(mt: np.ndarray | int) -> int:
    """Return the dimension ``m`` a tag array or an integer stands for.

    Parameters
    ----------
    mt : ndarray or int
        A tag array with ``m`` dimensions (``np.zeros((1,) * m)``): in compiled code ``m`` is
        then a compile-time constant (one specialisation per ``m``, loops of fixed length, for
        hot code); or the integer ``m`` (one specialisation for every ``m``, for rarely run
        code whose fixed-length loops would not pay for their compile time).

    Returns
    -------
    int
        ``m``. (Compiled code uses the overload below; this is the same rule in Python.)
    """
    if isinstance(mt, np.ndarray):
        return mt.ndim
    return int(mt)


@overload(dim)
def _dim_overload(mt):  # pragma: no cover - compiled
    """Implement :func:`dim` in compiled code: the tag's ``ndim`` as a constant, or the integer."""
    if isinstance(mt, types.Array):
        m = mt.ndim
        return lambda mt: m
    if isinstance(mt, types.Integer):
        return lambda mt: mt
    return None


@njit(cache=True, nogil=True, error_model="numpy")
def ldl_factor(H, L, D, A, piv_tol, reg, v, mt):  # pragma: no cover - compiled
    """Factor ``H = L D L^T`` in place into ``L`` (unit lower) and ``D``; count small pivots.

    Parameters
    ----------
    H : (m, m) float64 array, lower triangle read (not modified).
    L, D : (m, m) and (m,) float64 scratch arrays, overwritten with the factors.
    A : (m, m) float64 array, lower triangle read: the reference matrix of the regularisation.
    piv_tol : float, pivots ``<= piv_tol`` (or NaN) count as zero.
    reg : float, if > 0 a zero pivot ``k`` is replaced by ``reg * v^T A v``
        (``v = L^{-T} e_k``); if 0 it is left as computed.
    v : (m,) float64 scratch.
    mt : an array with ``m`` dimensions (e.g. ``np.zeros((1,) * m)``): its ``ndim`` is the
        dimension, a compile-time constant (one specialisation per ``m``, loops of fixed
        length); or the integer ``m`` (one specialisation for every ``m``), see :func:`dim`.

    Returns
    -------
    int, the number of pivots ``<= piv_tol``.
    """
    m = dim(mt)
    small = 0
    for k in range(m):
        d = H[k, k]
        for j in range(k):
            d -= L[k, j] * L[k, j] * D[j]
        if not d > piv_tol:
            small += 1
            if reg > 0.0:
                # null direction of the factorised part: L^T v = e_k, v_j = 0 for j > k
                for j in range(k + 1):
                    v[j] = 0.0
                v[k] = 1.0
                for j in range(k - 1, -1, -1):
                    s = 0.0
                    for i in range(j + 1, k + 1):
                        s -= L[i, j] * v[i]
                    v[j] = s
                c = 0.0
                for i in range(k + 1):
                    for j in range(k + 1):
                        aij = A[i, j] if i >= j else A[j, i]
                        c += v[i] * aij * v[j]
                d = reg * c
        D[k] = d
        L[k, k] = 1.0
        for i in range(k + 1, m):
            s = H[i, k]
            for j in range(k):
                s -= L[i, j] * L[k, j] * D[j]
            L[i, k] = s / d if d != 0.0 else 0.0
    return small


@njit(cache=True, nogil=True, error_model="numpy")
def ldl_solve(L, D, b, x, mt):  # pragma: no cover - compiled
    """Solve ``L D L^T x = b`` (factors from :func:`ldl_factor`); ``x`` may alias ``b``."""
    m = dim(mt)
    for i in range(m):
        s = b[i]
        for j in range(i):
            s -= L[i, j] * x[j]
        x[i] = s
    for i in range(m):
        x[i] = x[i] / D[i]
    for i in range(m - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, m):
            s -= L[j, i] * x[j]
        x[i] = s
