"""Available-wrench sets of any robot (2T, 3T, 1R2T, 3R3T) and the metrics they give.

For a pose with structure matrix ``S`` ``(m, n)`` and tensions ``t_min <= t <= t_max`` the
*available-wrench set* is the zonotope ``Z = S [t_min, t_max]^n`` (plus the cone of the pull
directions of cables with ``t_max = inf``). Its facets are found by **hyperplane shifting**
(Bouchard, Gosselin & Moore 2010; Gouttefarde & Krut 2010): every facet of a zonotope in
``R^m`` is parallel to ``m - 1`` linearly independent generators, so its normal ``u`` is the
unit vector orthogonal to one ``(m - 1)``-subset of the columns ``s_i`` (``C(n, m - 1)``
subsets, both signs), and the hyperplane with that normal is shifted to the support value

    h_Z(u) = sum_i [ t_min,i (u.s_i) + (t_max,i - t_min,i) max(u.s_i, 0) ],

``+inf`` when ``u.s_i > 0`` for a cable with ``t_max,i = inf``. The normals are computed by a
compiled kernel (numba, one Gaussian elimination with full pivoting per subset, parallel over
poses); everything else is batched NumPy over the poses of a chunk.

A convex required set ``W`` is inside ``Z`` exactly when ``h_W(u) <= h_Z(u)`` on every facet
normal (:func:`wrench_feasible`, exact for polytopes given by vertices or a box, and for
ellipsoids, whose support function ``u.c + |L^T u|`` is exact too). The **capacity margin**
(Guay, Cardou, Cruz-Ruiz & Caro 2014) is ``min_facets (h_Z(u) - h_W(u))``: the radius of the
largest ball around every point of ``W`` that stays in ``Z`` when positive, minus the largest
facet violation when negative.

**Weighting of forces and moments.** Rows ``d..m`` of ``S`` (moments [N m per N]) and the
moment components of ``W`` are divided by a characteristic length ``L`` [m]
(``moment_length``; default the platform size ``max_i |b_i|``, 1 m for point robots). Margins
are then in newtons: a moment of ``L`` N m weighs as much as a force of 1 N. Facet normals
reported by :class:`AvailableWrenches` are in the unscaled wrench space.

The **tension factor** (Pham et al. 2009) ``max {min t / max t : S t = 0, t >= 0}`` follows
from the same normals without an LP: ``TF >= k`` iff ``0 in S [k, 1]^n`` iff
``P(u) - k Q(u) >= 0`` on every facet normal, with ``P = sum max(u.s_i, 0)`` and
``Q = sum max(-u.s_i, 0)``; hence ``TF = min(1, min_u P(u) / Q(u))`` (row scaling does not
change it). The **condition number** is ``sigma_max / sigma_min`` of the scaled ``S``.

Where ``S`` has rank below ``m`` the zonotope is flat; the left singular vector of the
smallest singular value is added as a normal candidate (both signs), so a full-dimensional
``W`` is correctly reported infeasible with a negative margin.

References
----------
P. Bouchard, C. Gosselin, B. Moore, "On the ability of a cable-driven robot to generate a
prescribed set of wrenches", ASME J. Mechanisms Robotics 2(1), 011010, 2010.
F. Guay, P. Cardou, A. L. Cruz-Ruiz, S. Caro, "Measuring how well a structure supports varying
external wrenches", New Advances in Mechanisms, Transmissions and Applications, 2014.
C. B. Pham, S. H. Yeo, G. Yang, I.-M. Chen, "Workspace analysis of fully restrained
cable-driven manipulators", Robotics and Autonomous Systems 57(9), 2009.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from ..geometry import PoseGeometry, pose_geometry
from ..models import CableRobot
from ..statics import column_subsets, eliminate_rows, subset_normal

if TYPE_CHECKING:
    #: A :class:`WrenchSet`, one wrench ``(m,)`` or listed wrenches ``(k, m)`` [N, N m].
    WrenchSetLike: TypeAlias = "WrenchSet | ArrayLike"

__all__ = [
    "AvailableWrenches",
    "WrenchSet",
    "as_wrench_set",
    "available_wrenches",
    "capacity_margin_any",
    "condition_number_any",
    "facet_normals",
    "tension_factor_any",
    "wrench_feasible_any",
]

#: Default tolerance: relative support-function slack of the feasibility test, and the
#: threshold ``u.s_i > tol`` of a direction opening into an unbounded cable's cone.
DEFAULT_TOL = 1e-9


# ---------------------------------------------------------------------------- wrench sets
@dataclass(frozen=True, eq=False)
class WrenchSet:
    """A convex set ``W`` of wrenches [N, N m] the cables must be able to apply to the platform.

    Build it with :meth:`box`, :meth:`vertices`, :meth:`ellipsoid`, :meth:`ball` or
    :meth:`point`. Wrenches follow ``S t = w`` (the wrench the cables apply, the convention
    of :func:`cddr_opt.allocate`); the robot's weight is added per pose by the metrics
    (``include_weight``).

    Attributes
    ----------
    kind : str
        ``"polytope"`` (the convex hull of ``points``) or ``"ellipsoid"``
        (``{centre + L z : |z| <= 1}``).
    points : ndarray ``(k, m)``
        Vertices [N, N m] (polytope) or the centre as one row (ellipsoid).
    shape : ndarray ``(m, m)``
        ``L`` of an ellipsoid (zeros for polytopes).
    """

    kind: str
    points: NDArray[np.float64]
    shape: NDArray[np.float64]

    def __post_init__(self) -> None:
        """Validate kind, points and shape; store them read-only."""
        if self.kind not in ("polytope", "ellipsoid"):
            raise ValueError(f"WrenchSet kind must be 'polytope' or 'ellipsoid', got {self.kind!r}")
        pts = np.array(self.points, dtype=float, ndmin=2)
        if pts.ndim != 2 or pts.shape[0] < 1 or not 1 <= pts.shape[1] <= 6:
            raise ValueError(f"wrench-set points must have shape (k, m) with m in 1..6, "
                             f"got {pts.shape}")
        L = np.array(self.shape, dtype=float)
        if L.shape != (pts.shape[1], pts.shape[1]):
            raise ValueError(f"wrench-set shape matrix must be ({pts.shape[1]}, "
                             f"{pts.shape[1]}), got {L.shape}")
        if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(L))):
            raise ValueError("wrench-set points and shape must be finite")
        if self.kind == "ellipsoid" and pts.shape[0] != 1:
            raise ValueError("an ellipsoid wrench set has exactly one centre")
        for a in (pts, L):
            a.setflags(write=False)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "shape", L)

    @property
    def dim(self) -> int:
        """Wrench dimension ``m``."""
        return int(self.points.shape[1])

    @classmethod
    def box(cls, lo: ArrayLike, hi: ArrayLike | None = None) -> WrenchSet:
        """Build the box ``lo <= w <= hi`` [N, N m] (its ``2^m`` corners).

        Parameters
        ----------
        lo, hi : array_like ``(m,)``
            Corners; with ``hi`` omitted, ``lo`` holds half-widths ``a >= 0`` (``[-a, a]``).

        Returns
        -------
        WrenchSet
            A polytope.

        Raises
        ------
        ValueError
            For ``lo > hi``, negative half-widths or non-finite values.
        """
        a = np.atleast_1d(np.asarray(lo, dtype=float))
        if hi is None:
            if np.any(a < 0):
                raise ValueError(f"box half-widths must be non-negative [N, N m], got {a}")
            lo_a, hi_a = -a, a
        else:
            lo_a, hi_a = a, np.atleast_1d(np.asarray(hi, dtype=float))
        if lo_a.ndim != 1 or lo_a.shape != hi_a.shape:
            raise ValueError(f"box corners must be two vectors of one length, got "
                             f"{lo_a.shape} and {hi_a.shape}")
        if not (np.all(np.isfinite(lo_a)) and np.all(np.isfinite(hi_a))):
            raise ValueError("box corners must be finite")
        if np.any(lo_a > hi_a):
            i = int(np.argmax(lo_a > hi_a))
            raise ValueError(f"box is empty: lo > hi in component {i + 1} "
                             f"({lo_a[i]:g} > {hi_a[i]:g})")
        m = lo_a.size
        corners = np.array([[hi_a[j] if (k >> j) & 1 else lo_a[j] for j in range(m)]
                            for k in range(2 ** m)])
        return cls("polytope", corners, np.zeros((m, m)))

    @classmethod
    def vertices(cls, points: ArrayLike) -> WrenchSet:
        """Build the convex hull of listed wrenches ``(k, m)`` [N, N m].

        Parameters
        ----------
        points : array_like ``(k, m)``
            Wrenches, any number ``k >= 1``.

        Returns
        -------
        WrenchSet
            A polytope.
        """
        pts = np.array(points, dtype=float, ndmin=2)
        return cls("polytope", pts, np.zeros((pts.shape[-1],) * 2))

    @classmethod
    def point(cls, wrench: ArrayLike) -> WrenchSet:
        """Build the set of one wrench ``(m,)`` [N, N m].

        Parameters
        ----------
        wrench : array_like ``(m,)``
            The wrench.

        Returns
        -------
        WrenchSet
            A polytope of one vertex.
        """
        w = np.asarray(wrench, dtype=float)
        if w.ndim != 1:
            raise ValueError(f"a wrench must have shape (m,), got {w.shape}")
        return cls.vertices(w[None, :])

    @classmethod
    def ellipsoid(cls, centre: ArrayLike, radii: ArrayLike) -> WrenchSet:
        """Build an ellipsoid ``{c + L z : |z| <= 1}`` [N, N m].

        Parameters
        ----------
        centre : array_like ``(m,)``
            Centre ``c``.
        radii : array_like ``(m,)`` or ``(m, m)``
            Semi-axes along the coordinate axes (non-negative), or the matrix ``L``.

        Returns
        -------
        WrenchSet
            An ellipsoid (a disc for ``m = 2``).

        Raises
        ------
        ValueError
            For negative radii or shapes that do not match the centre.
        """
        c = np.atleast_1d(np.asarray(centre, dtype=float))
        r = np.asarray(radii, dtype=float)
        if r.ndim <= 1:
            r = np.broadcast_to(r, c.shape)
            if np.any(r < 0):
                raise ValueError(f"ellipsoid radii must be non-negative [N, N m], got {r}")
            r = np.diag(r)
        return cls("ellipsoid", c[None, :], r)

    @classmethod
    def ball(cls, radius: float, centre: ArrayLike) -> WrenchSet:
        """Build the ball ``|w - c| <= radius`` [N, N m] (a disc for ``m = 2``).

        Parameters
        ----------
        radius : float
            Radius, finite and non-negative.
        centre : array_like ``(m,)``
            Centre (fixes ``m``).

        Returns
        -------
        WrenchSet
            An ellipsoid with ``L = radius I``.
        """
        r = float(radius)
        if not math.isfinite(r) or r < 0:
            raise ValueError(f"ball radius must be a finite non-negative value, got {r}")
        c = np.atleast_1d(np.asarray(centre, dtype=float))
        return cls.ellipsoid(c, np.full(c.shape, r))

    def support(self, U: ArrayLike) -> NDArray[np.float64]:
        """Evaluate ``h_W(u) = max_{w in W} u.w`` [N, N m] for directions ``(..., m)``.

        Parameters
        ----------
        U : array_like ``(..., m)``
            Directions (any length).

        Returns
        -------
        ndarray ``(...)``
        """
        U = np.asarray(U, dtype=float)
        if self.kind == "ellipsoid":
            return U @ self.points[0] + np.linalg.norm(U @ self.shape, axis=-1)
        return np.max(U @ self.points.T, axis=-1)

    def scaled(self, factors: ArrayLike) -> WrenchSet:
        """Return the image of ``W`` under ``diag(factors)`` (used to weight moment rows).

        Parameters
        ----------
        factors : array_like ``(m,)``
            Positive per-component factors.

        Returns
        -------
        WrenchSet
        """
        f = np.asarray(factors, dtype=float)
        return WrenchSet(self.kind, self.points * f, f[:, None] * self.shape)

    @property
    def extent(self) -> float:
        """Largest wrench magnitude in the set [N, N m] (an upper bound for ellipsoids)."""
        return float(np.max(np.linalg.norm(self.points, axis=1))
                     + np.linalg.norm(self.shape, 2))

    def describe(self) -> str:
        """Describe the set in one line.

        Returns
        -------
        str
        """
        if self.kind == "ellipsoid":
            return f"ellipsoid around {np.round(self.points[0], 6).tolist()} in R^{self.dim}"
        if self.points.shape[0] == 1:
            return f"wrench {np.round(self.points[0], 6).tolist()}"
        return f"convex hull of {self.points.shape[0]} wrenches in R^{self.dim}"


def as_wrench_set(value: WrenchSetLike, m: int) -> WrenchSet:
    """Convert a wrench-set argument to a :class:`WrenchSet` of dimension ``m``.

    Parameters
    ----------
    value
        A :class:`WrenchSet`, a planar :class:`~cddr_opt.ForceSet` (for ``m = 2``), one
        wrench ``(m,)`` or wrenches ``(k, m)`` [N, N m].
    m
        The robot's wrench dimension.

    Returns
    -------
    WrenchSet

    Raises
    ------
    TypeError
        For ``None`` or an unsupported type.
    ValueError
        For a set of another dimension.
    """
    from .planar import ForceSet

    if value is None:
        raise TypeError("a wrench set is required (WrenchSet.box/vertices/ellipsoid/ball)")
    if isinstance(value, ForceSet):
        if value.kind == "disc":
            W = WrenchSet.ball(value.radius, value.points[0])
        else:
            W = WrenchSet.vertices(value.points)
    elif isinstance(value, WrenchSet):
        W = value
    else:
        arr = np.asarray(value, dtype=float)
        W = WrenchSet.vertices(arr if arr.ndim == 2 else arr.reshape(1, -1))
    if W.dim != m:
        raise ValueError(f"the wrench set has dimension {W.dim}, the robot's wrenches {m}")
    return W


# ---------------------------------------------------------------------------- facet normals
@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def _normals_kernel(S, subsets, U, ok):  # pragma: no cover - compiled
    """Fill ``U (N, K, m)`` with the unit normal of each subset of columns, ``ok`` its rank."""
    N, m, _ = S.shape
    K = subsets.shape[0]
    for p in prange(N):
        W = np.empty((max(m - 1, 1), m))
        piv = np.empty(m, dtype=np.int64)
        y = np.empty(m)
        for s in range(K):
            ok[p, s] = subset_normal(S, p, subsets[s], W, piv, y)
            for c in range(m):
                U[p, s, c] = y[c] if ok[p, s] else 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _support_w(y, sign, Wp, WL, ellipsoid, shift, p):  # pragma: no cover - compiled
    """``h_W(sign y) + sign y.shift[p]`` of a polytope (vertices ``Wp``) or an ellipsoid."""
    m = y.shape[0]
    h = -np.inf
    if ellipsoid:
        h = 0.0
        for c in range(m):
            h += sign * y[c] * Wp[0, c]
        q = 0.0
        for j in range(m):
            v = 0.0
            for c in range(m):
                v += y[c] * WL[c, j]
            q += v * v
        h += np.sqrt(q)
    else:
        for k in range(Wp.shape[0]):
            v = 0.0
            for c in range(m):
                v += sign * y[c] * Wp[k, c]
            h = max(h, v)
    if shift.shape[0] > 0:
        for c in range(m):
            h += sign * y[c] * shift[p, c]
    return h


@njit(cache=True, nogil=True, error_model="numpy")
def _null_setup(S, p, Nb, M, E, G, piv, z):  # pragma: no cover - compiled
    """Null-space basis ``Nb (n, r)`` of ``S[p]`` and ``M = (S S^T)^-1 S``; False if rank < m.

    ``Nb`` by :func:`~cddr_opt.statics.eliminate_rows` and back substitution, ``M``
    by a Cholesky factorisation of ``S S^T``. With them the facet normal of a subset ``J`` of
    ``m - 1`` columns is found from its complement ``C`` (``r + 1`` columns): ``a = S^T u``
    vanishes on ``J`` and lies in the row space of ``S``, i.e. ``a_C`` is orthogonal to the
    rows ``C`` of ``Nb``, and then ``u = M[:, C] a_C``.
    """
    m, n = S.shape[1], S.shape[2]
    r = n - m
    for i in range(m):
        for c in range(n):
            E[i, c] = S[p, i, c]
    if not eliminate_rows(E, m, n, piv):
        return False
    for k in range(r):
        for c in range(n):
            z[c] = 0.0
        z[piv[m + k]] = 1.0
        for i in range(m - 1, -1, -1):
            acc = 0.0
            for cc in range(i + 1, n):
                acc += E[i, piv[cc]] * z[piv[cc]]
            z[piv[i]] = -acc / E[i, piv[i]]
        for c in range(n):
            Nb[c, k] = z[c]
    # G = S S^T, Cholesky in place (lower), then M = G^-1 S column by column
    for i in range(m):
        for j in range(i + 1):
            acc = 0.0
            for c in range(n):
                acc += S[p, i, c] * S[p, j, c]
            G[i, j] = acc
    for j in range(m):
        d = G[j, j]
        for k in range(j):
            d -= G[j, k] * G[j, k]
        if d <= 1e-20 * max(G[0, 0], 1e-300):
            return False
        d = np.sqrt(d)
        G[j, j] = d
        for i in range(j + 1, m):
            acc = G[i, j]
            for k in range(j):
                acc -= G[i, k] * G[j, k]
            G[i, j] = acc / d
    for c in range(n):
        for i in range(m):
            acc = S[p, i, c]
            for k in range(i):
                acc -= G[i, k] * M[k, c]
            M[i, c] = acc / G[i, i]
        for i in range(m - 1, -1, -1):
            acc = M[i, c]
            for k in range(i + 1, m):
                acc -= G[k, i] * M[k, c]
            M[i, c] = acc / G[i, i]
    return True


@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def _margin_null_kernel(S, comps, lo, rng, finite, Wp, WL, ellipsoid, shift, tol,
                        out, found):  # pragma: no cover - compiled
    """:func:`_margin_kernel` through the null space: cheaper when ``n - m + 1 < m - 1``."""
    N, m, n = S.shape
    r = n - m
    K = comps.shape[0]
    for p in prange(N):
        Nb = np.empty((n, max(r, 1)))
        M = np.empty((m, n))
        E = np.empty((m, n))
        G = np.empty((m, m))
        piv = np.empty(n, dtype=np.int64)
        z = np.empty(n)
        if not _null_setup(S, p, Nb, M, E, G, piv, z):
            found[p] = False
            out[p] = np.nan
            continue
        T = np.empty((1, r + 1, max(r, 1)))
        Wt = np.empty((max(r, 1), r + 1))
        pv = np.empty(r + 1, dtype=np.int64)
        aC = np.empty(r + 1)
        y = np.empty(m)
        a = np.empty(n)
        rows = np.arange(r)
        best = np.inf
        any_ok = False
        for s in range(K):
            C = comps[s]
            # a_C orthogonal to the rows C of Nb: the normal of the r columns Nb[C, :]^T
            for j in range(r + 1):
                for k in range(r):
                    T[0, j, k] = Nb[C[j], k]
            if r == 0:
                aC[0] = 1.0
            elif not subset_normal(T, 0, rows, Wt, pv, aC):
                continue
            for c in range(m):
                acc = 0.0
                for j in range(r + 1):
                    acc += M[c, C[j]] * aC[j]
                y[c] = acc
            nrm = 0.0
            for c in range(m):
                nrm += y[c] * y[c]
            nrm = np.sqrt(nrm)
            if nrm == 0.0:
                continue
            any_ok = True
            for c in range(m):
                y[c] /= nrm
            for i in range(n):
                a[i] = 0.0
            for j in range(r + 1):
                a[C[j]] = aC[j] / nrm
            hp = 0.0
            hm = 0.0
            open_p = False
            open_m = False
            for i in range(n):
                hp += lo[i] * a[i] + rng[i] * max(a[i], 0.0)
                hm += -lo[i] * a[i] + rng[i] * max(-a[i], 0.0)
                if not finite[i]:
                    if a[i] > tol:
                        open_p = True
                    if a[i] < -tol:
                        open_m = True
            if not open_p:
                best = min(best, hp - _support_w(y, 1.0, Wp, WL, ellipsoid, shift, p))
            if not open_m:
                best = min(best, hm - _support_w(y, -1.0, Wp, WL, ellipsoid, shift, p))
        out[p] = best
        found[p] = any_ok


@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def _margin_kernel(S, subsets, lo, rng, finite, Wp, WL, ellipsoid, shift, tol,
                   out, found):  # pragma: no cover - compiled
    """Capacity margin of each pose: ``min`` over facet normals ``+-u`` of ``h_Z - h_W``."""
    N, m, n = S.shape
    K = subsets.shape[0]
    for p in prange(N):
        W = np.empty((max(m - 1, 1), m))
        piv = np.empty(m, dtype=np.int64)
        y = np.empty(m)
        best = np.inf
        any_ok = False
        for s in range(K):
            if not subset_normal(S, p, subsets[s], W, piv, y):
                continue
            any_ok = True
            hp = 0.0
            hm = 0.0
            open_p = False
            open_m = False
            for i in range(n):
                a = 0.0
                for c in range(m):
                    a += y[c] * S[p, c, i]
                hp += lo[i] * a + rng[i] * max(a, 0.0)
                hm += -lo[i] * a + rng[i] * max(-a, 0.0)
                if not finite[i]:
                    if a > tol:
                        open_p = True
                    if a < -tol:
                        open_m = True
            if not open_p:
                best = min(best, hp - _support_w(y, 1.0, Wp, WL, ellipsoid, shift, p))
            if not open_m:
                best = min(best, hm - _support_w(y, -1.0, Wp, WL, ellipsoid, shift, p))
        out[p] = best
        found[p] = any_ok


def facet_normals(S: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.bool_],
                                         NDArray[np.int64]]:
    """Compute the candidate facet normals of ``S [t_min, t_max]^n`` by hyperplane shifting.

    Parameters
    ----------
    S : array_like ``(N, m, n)``
        Structure matrices (finite), ``m >= 2``.

    Returns
    -------
    U : ndarray ``(N, K, m)``
        Unit normals orthogonal to each ``(m - 1)``-subset of columns, ``K = C(n, m - 1)``
        (each stands for the pair ``+-u``).
    ok : ndarray ``(N, K)`` of bool
        False where the subset is linearly dependent (no normal; ``U`` is zero there).
    subsets : ndarray ``(K, m - 1)``
        The column indices of each subset.
    """
    S = np.ascontiguousarray(S, dtype=float)
    N, m, n = S.shape
    subsets = column_subsets(n, m - 1)
    U = np.empty((N, subsets.shape[0], m))
    ok = np.empty((N, subsets.shape[0]), dtype=np.bool_)
    if N and subsets.shape[0]:
        _normals_kernel(S, subsets, U, ok)
    return U, ok, subsets


# ---------------------------------------------------------------------------- the problem
@dataclass(frozen=True, eq=False)
class _Batch:
    """Scaled structure matrices of the valid poses and their normals (internal)."""

    S: NDArray[np.float64]      # (N, m, n) scaled (moment rows / L)
    U: NDArray[np.float64]      # (N, K2, m) candidate normals, +u and -u (and svd fallback)
    ok: NDArray[np.bool_]       # (N, K2)
    sv: NDArray[np.float64]     # (N, m) singular values of the scaled S
    factors: NDArray[np.float64]  # (m,) row scaling (1 for force rows, 1/L for moment rows)


def moment_length(robot: CableRobot, value: float | None = None) -> float:
    """Return the characteristic length [m] that weighs moments against forces.

    Parameters
    ----------
    robot
        The robot.
    value
        A length [m] (positive, finite), or ``None``: the platform size ``max_i |b_i|``
        (1 m for point robots or a platform of zero size).

    Returns
    -------
    float
        ``L`` [m]: moment rows are divided by it.
    """
    if value is not None:
        L = float(value)
        if not math.isfinite(L) or L <= 0:
            raise ValueError(f"moment_length must be a positive finite length [m], got {value!r}")
        return L
    if robot.is_point:
        return 1.0
    return float(np.max(np.linalg.norm(robot.attachments, axis=1))) or 1.0


def _row_factors(robot: CableRobot, L: float) -> NDArray[np.float64]:
    f = np.ones(robot.dof)
    f[robot.dim:] = 1.0 / L
    return f


def _batch(robot: CableRobot, S: NDArray[np.float64], L: float) -> _Batch:
    """Scale ``S`` (valid poses only) and compute its normals with the rank fallback."""
    f = _row_factors(robot, L)
    return _batch_scaled(np.ascontiguousarray(S * f[None, :, None]), f)


def _batch_scaled(Ss: NDArray[np.float64], f: NDArray[np.float64]) -> _Batch:
    """Compute the normals of scaled ``Ss`` and the singular direction where rank < ``m``."""
    Ss = np.ascontiguousarray(Ss)
    N, m, _ = Ss.shape
    U, ok, _ = facet_normals(Ss)
    if N:
        Ul, sv, _ = np.linalg.svd(Ss)
    else:
        Ul, sv = np.zeros((0, m, m)), np.zeros((0, m))
    deficient = sv[:, -1] <= 1e-10 * np.maximum(sv[:, 0], 1e-300)
    extra = Ul[:, :, -1][:, None, :]
    U2 = np.concatenate([U, -U, extra, -extra], axis=1)
    ok2 = np.concatenate([ok, ok, deficient[:, None], deficient[:, None]], axis=1)
    return _Batch(Ss, U2, ok2, sv, f)


def _bounds(robot: CableRobot, t_min: ArrayLike | None, t_max: ArrayLike | None
            ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    n = robot.n_cables
    lo = robot.t_min if t_min is None else np.broadcast_to(np.asarray(t_min, float), (n,))
    hi = robot.t_max if t_max is None else np.broadcast_to(np.asarray(t_max, float), (n,))
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    if lo.shape != (n,) or hi.shape != (n,):
        raise ValueError(f"tension bounds must be scalars or ({n},)")
    if not np.all(np.isfinite(lo)) or np.any(np.isnan(hi)) or np.any(hi == -np.inf):
        raise ValueError("t_min must be finite and t_max finite or +inf [N]")
    if np.any(lo > hi):
        i = int(np.argmax(lo > hi))
        raise ValueError(f"t_min > t_max for cable {i + 1}: {lo[i]:g} N > {hi[i]:g} N")
    return lo, hi


def _support_Z(b: _Batch, lo: NDArray[np.float64], hi: NDArray[np.float64], tol: float
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``h_Z(u)`` ``(N, K2)`` of every candidate normal, and ``a = u.s_i`` ``(N, K2, n)``."""
    a = np.einsum("pkm,pmn->pkn", b.U, b.S)
    finite = np.isfinite(hi)
    rng = np.where(finite, hi - lo, 0.0)
    h = a @ lo + np.maximum(a, 0.0) @ rng
    opens = np.any((a > tol) & ~finite, axis=2)
    return np.where(opens, np.inf, h), a


def _required(robot: CableRobot, W: WrenchSet, Q: NDArray[np.float64], include_weight: bool
              ) -> NDArray[np.float64] | None:
    """Per-pose shift of the required set: the holding wrench of the weight (or None)."""
    if not include_weight or robot.mass == 0.0:
        return None
    from ..statics import holding_wrench

    return np.asarray(holding_wrench(robot, Q), dtype=float).reshape(Q.shape[0], -1)


def _margin(S: NDArray[np.float64], factors: NDArray[np.float64], lo: NDArray[np.float64],
            hi: NDArray[np.float64], W: WrenchSet, shift: NDArray[np.float64] | None,
            tol: float) -> NDArray[np.float64]:
    """Capacity margin [N] (scaled units) of scaled structure matrices ``S (N, m, n)``.

    The compiled kernel runs over the ``C(n, m - 1)`` subsets; poses where every subset is
    dependent (rank of ``S`` below ``m - 1``) fall back to the NumPy path with the singular
    direction (:func:`_batch`).
    """
    N, m, n = S.shape
    Ws = W.scaled(factors)
    sh = np.zeros((0, m)) if shift is None else np.ascontiguousarray(shift * factors)
    finite = np.isfinite(hi)
    rng = np.where(finite, hi - lo, 0.0)
    out = np.empty(N)
    found = np.zeros(N, dtype=np.bool_)
    args = (lo, rng, finite, np.ascontiguousarray(Ws.points), np.ascontiguousarray(Ws.shape),
            Ws.kind == "ellipsoid", sh, tol)
    if N and n - m + 1 < m - 1:  # through the null space: (r + 1)-subsets, r = n - m
        _margin_null_kernel(S, column_subsets(n, n - m + 1), *args, out, found)
    todo = np.flatnonzero(~found)
    if todo.size:
        o2, f2 = np.empty(todo.size), np.empty(todo.size, dtype=np.bool_)
        sh2 = sh[todo] if sh.shape[0] else sh
        _margin_kernel(np.ascontiguousarray(S[todo]), column_subsets(n, m - 1), *args[:6], sh2, tol,
                       o2, f2)
        out[todo], found[todo] = o2, f2
    bad = np.flatnonzero(~found)
    if bad.size:
        b = _batch_scaled(S[bad], factors)
        hz, _ = _support_Z(b, lo, hi, tol)
        hw = Ws.support(b.U)
        if shift is not None:
            hw = hw + np.einsum("pkm,pm->pk", b.U, sh[bad])
        with np.errstate(invalid="ignore"):
            gap = np.where(b.ok, hz - hw, np.inf)
        out[bad] = gap.min(axis=1)
    return out


def _tension_factor(b: _Batch, tol: float) -> NDArray[np.float64]:
    a = np.einsum("pkm,pmn->pkn", b.U, b.S)
    P = np.where(a > tol, a, 0.0).sum(axis=2)
    Qn = np.where(a < -tol, -a, 0.0).sum(axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(b.ok & (Qn > 0), P / Qn, np.inf)
    tf = np.clip(ratio.min(axis=1), 0.0, 1.0) if ratio.shape[1] else np.zeros(ratio.shape[0])
    return np.where(np.isinf(ratio.min(axis=1, initial=np.inf)), 0.0, tf)


def feasible_tol(lo: NDArray[np.float64], hi: NDArray[np.float64], W: WrenchSet | None,
                 tol: float) -> float:
    """Absolute slack [N] below which a negative margin still counts as feasible.

    Parameters
    ----------
    lo, hi
        Tension bounds [N].
    W
        The required set (its extent sets the scale), or ``None``.
    tol
        Relative tolerance.

    Returns
    -------
    float
        ``tol * max(1, largest finite bound, extent of W)`` [N].
    """
    big = np.where(np.isfinite(hi), hi, lo)
    ext = 0.0 if W is None else W.extent
    return tol * max(1.0, float(np.max(big, initial=0.0)), ext)


# ---------------------------------------------------------------------------- public metrics
def _prepare(robot: CableRobot, q: ArrayLike, moment_len: float | None
             ) -> tuple[PoseGeometry, NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Geometry, valid indices, scaled ``S`` of the valid poses and the row factors."""
    if not isinstance(robot, CableRobot):
        raise TypeError(f"robot must be a CableRobot, got {type(robot).__name__}")
    G = pose_geometry(robot, q)
    idx = np.flatnonzero(G.valid)
    f = _row_factors(robot, moment_length(robot, moment_len))
    return G, idx, np.ascontiguousarray(G.S[idx] * f[None, :, None]), f


def _scatter(N: int, idx: NDArray[np.int64], values: NDArray[np.float64], single: bool
             ) -> float | NDArray[np.float64]:
    out = np.full(N, np.nan)
    out[idx] = values
    return float(out[0]) if single else out


def capacity_margin_any(
    robot: CableRobot, q: ArrayLike, wrench_set: WrenchSetLike, *,
    t_min: ArrayLike | None = None, t_max: ArrayLike | None = None,
    include_weight: bool = True, moment_length: float | None = None, tol: float = DEFAULT_TOL,
) -> float | NDArray[np.float64]:
    """Compute the capacity margin [N] of a required wrench set at each pose (any robot).

    Parameters
    ----------
    robot
        Any :class:`~cddr_opt.CableRobot`.
    q
        Pose ``(dof,)`` or poses ``(N, dof)``.
    wrench_set
        Required wrenches (:class:`WrenchSet`, a wrench ``(m,)`` or wrenches ``(k, m)``)
        [N, N m], applied by the cables (``S t = w``).
    t_min, t_max
        Tension bounds [N] (default: the robot's).
    include_weight
        Add the wrench that holds the robot's weight (:func:`cddr_opt.statics.holding_wrench`)
        to every wrench of the set.
    moment_length
        Characteristic length [m] weighing moments against forces (see the module docstring).
    tol
        Threshold of an unbounded cable's cone.

    Returns
    -------
    float or ndarray ``(N,)``
        Signed margin [N] (moments divided by ``moment_length``); NaN at invalid poses
        (non-finite, or on an attachment).
    """
    G, idx, Ss, f = _prepare(robot, q, moment_length)
    W = as_wrench_set(wrench_set, robot.dof)
    lo, hi = _bounds(robot, t_min, t_max)
    shift = _required(robot, W, G.q[idx], include_weight)
    return _scatter(G.q.shape[0], idx, _margin(Ss, f, lo, hi, W, shift, tol), G.single)


def wrench_feasible_any(
    robot: CableRobot, q: ArrayLike, wrench_set: WrenchSetLike, *,
    t_min: ArrayLike | None = None, t_max: ArrayLike | None = None,
    include_weight: bool = True, moment_length: float | None = None, tol: float = DEFAULT_TOL,
) -> bool | NDArray[np.bool_]:
    """Tell whether every wrench of the set is available with tensions in the bounds (exact).

    Parameters
    ----------
    robot, q, wrench_set, t_min, t_max, include_weight, moment_length
        As :func:`capacity_margin_any`.
    tol
        Relative slack: a margin ``>= -tol * scale`` counts as feasible (:func:`feasible_tol`).

    Returns
    -------
    bool or ndarray ``(N,)`` of bool
        False at invalid poses.
    """
    G, idx, Ss, f = _prepare(robot, q, moment_length)
    W = as_wrench_set(wrench_set, robot.dof)
    lo, hi = _bounds(robot, t_min, t_max)
    shift = _required(robot, W, G.q[idx], include_weight)
    out = np.zeros(G.q.shape[0], dtype=bool)
    out[idx] = _margin(Ss, f, lo, hi, W, shift, tol) >= -feasible_tol(lo, hi, W, tol)
    return bool(out[0]) if G.single else out


def tension_factor_any(robot: CableRobot, q: ArrayLike, tol: float = DEFAULT_TOL
                       ) -> float | NDArray[np.float64]:
    """Compute the tension factor [-] ``max {min t / max t : S t = 0, t >= 0}`` (any robot).

    Parameters
    ----------
    robot
        Any robot.
    q
        Pose or poses.
    tol
        Threshold on ``u.s_i`` counted as zero.

    Returns
    -------
    float or ndarray ``(N,)``
        In ``[0, 1]``, positive exactly in the wrench-closure workspace; NaN at invalid poses.
    """
    G, idx, Ss, f = _prepare(robot, q, None)
    return _scatter(G.q.shape[0], idx, _tension_factor(_batch_scaled(Ss, f), tol), G.single)


def condition_number_any(robot: CableRobot, q: ArrayLike, moment_length: float | None = None
                         ) -> float | NDArray[np.float64]:
    """Compute ``sigma_max / sigma_min`` [-] of ``S`` with moment rows divided by ``L``.

    Parameters
    ----------
    robot
        Any robot.
    q
        Pose or poses.
    moment_length
        Characteristic length [m] (see the module docstring).

    Returns
    -------
    float or ndarray ``(N,)``
        ``inf`` where ``S`` is rank deficient; NaN at invalid poses.
    """
    G, idx, Ss, _ = _prepare(robot, q, moment_length)
    sv = np.linalg.svd(Ss, compute_uv=False) if idx.size else np.zeros((0, robot.dof))
    return _scatter(G.q.shape[0], idx, _condition(sv), G.single)


def _condition(sv: NDArray[np.floating]) -> NDArray[np.float64]:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(sv[:, -1] > 1e-12 * sv[:, 0], sv[:, 0] / sv[:, -1], np.inf)


# ---------------------------------------------------------------------------- the set itself
@dataclass(frozen=True, eq=False)
class AvailableWrenches:
    """The available-wrench set ``Z = S [t_min, t_max]^n`` of a batch of poses (H-form).

    ``Z = {w : normals[p, j] . w <= offsets[p, j] for facets j}`` (rows where ``facet`` is
    True); the unscaled wrench space [N, N m], unit normals.

    Attributes
    ----------
    S : ndarray ``(N, m, n)``
        Structure matrices (NaN at invalid poses).
    t_min, t_max : ndarray ``(n,)``
        Tension bounds [N].
    normals : ndarray ``(N, F, m)``
        Unit facet-normal candidates (hyperplane shifting, both signs).
    offsets : ndarray ``(N, F)``
        Support values ``h_Z`` along the normals [N, N m] (``inf``: unbounded direction).
    facet : ndarray ``(N, F)`` of bool
        Which candidates are facet normals (independent subsets; finite offset).
    valid : ndarray ``(N,)`` of bool
        Poses with a defined geometry.
    """

    S: NDArray[np.float64]
    t_min: NDArray[np.float64]
    t_max: NDArray[np.float64]
    normals: NDArray[np.float64]
    offsets: NDArray[np.float64]
    facet: NDArray[np.bool_]
    valid: NDArray[np.bool_]

    def contains(self, w: ArrayLike, tol: float = DEFAULT_TOL) -> NDArray[np.bool_]:
        """Tell whether wrenches ``(N, m)`` (or one ``(m,)`` for all poses) lie in ``Z``.

        Parameters
        ----------
        w : array_like
            Wrenches [N, N m].
        tol : float
            Relative slack on the facet inequalities.

        Returns
        -------
        ndarray ``(N,)`` of bool
        """
        wa = np.broadcast_to(np.asarray(w, dtype=float), (self.S.shape[0], self.S.shape[1]))
        lhs = np.einsum("pfm,pm->pf", self.normals, wa)
        scale = tol * max(1.0, float(np.max(np.abs(wa), initial=0.0)),
                          float(np.max(np.where(np.isfinite(self.t_max), self.t_max,
                                                self.t_min))))
        with np.errstate(invalid="ignore"):
            bad = self.facet & (lhs > self.offsets + scale)
        return self.valid & ~np.any(bad, axis=1)

    def vertices(self, i: int = 0) -> NDArray[np.float64]:
        """Return the vertices ``(k, m)`` [N, N m] of ``Z`` at pose ``i`` (finite bounds).

        Every vertex of a zonotope lies on a facet, and the face with normal ``u`` is the
        image of the tension box with ``t_j`` at the bound that maximises ``u.s_j`` for the
        cables off the facet's subset; the candidates (``2^(m-1)`` per facet) are reduced to
        the extreme points by scipy's Qhull.

        Parameters
        ----------
        i : int
            Pose index.

        Returns
        -------
        ndarray ``(k, m)``

        Raises
        ------
        ValueError
            For an invalid pose or an unbounded ``Z`` (``t_max = inf``).
        """
        from scipy.spatial import ConvexHull

        if not self.valid[i]:
            raise ValueError(f"pose {i} has no geometry (non-finite or on an attachment)")
        if not np.all(np.isfinite(self.t_max)):
            raise ValueError("the available-wrench set is unbounded (t_max = inf): no vertices")
        S = self.S[i]
        m = S.shape[0]
        lo, rng = self.t_min, self.t_max - self.t_min
        cands = []
        scale = max(float(np.abs(S).max()), 1e-300)
        for j in np.flatnonzero(self.facet[i]):
            a = self.normals[i, j] @ S
            free = np.flatnonzero(np.abs(a) <= 1e-9 * scale * np.linalg.norm(self.normals[i, j]))
            t0 = lo + rng * (a > 0)
            for bits in range(2 ** free.size):
                t = t0.copy()
                for k, c in enumerate(free):
                    t[c] = lo[c] + rng[c] * ((bits >> k) & 1)
                cands.append(S @ t)
        P = np.unique(np.round(np.array(cands), 12), axis=0)
        if P.shape[0] <= m:
            return P
        try:
            return P[ConvexHull(P).vertices]
        except Exception:  # a flat zonotope: Qhull needs full dimension
            return P


def available_wrenches(robot: CableRobot, q: ArrayLike, *, t_min: ArrayLike | None = None,
                       t_max: ArrayLike | None = None, tol: float = DEFAULT_TOL
                       ) -> AvailableWrenches:
    """Compute the available-wrench set (facets by hyperplane shifting) at each pose.

    Parameters
    ----------
    robot
        Any :class:`~cddr_opt.CableRobot`.
    q
        Pose ``(dof,)`` or poses ``(N, dof)``.
    t_min, t_max
        Tension bounds [N] (default: the robot's).
    tol
        Threshold of an unbounded cable's cone.

    Returns
    -------
    AvailableWrenches
        Facets in the unscaled wrench space; :meth:`AvailableWrenches.vertices` for vertices.
    """
    G, idx, Ss, f = _prepare(robot, q, None)
    b = _batch_scaled(Ss, f)
    lo, hi = _bounds(robot, t_min, t_max)
    hz, _ = _support_Z(b, lo, hi, tol)
    N, F, m = G.q.shape[0], b.U.shape[1], robot.dof
    # back to unscaled wrenches: u'.(D w) <= h  <=>  (D u').w <= h, normalised
    nrm = b.U * b.factors
    length = np.linalg.norm(nrm, axis=2)
    length = np.where(length > 0, length, 1.0)
    normals = np.zeros((N, F, m))
    offsets = np.full((N, F), np.inf)
    facet = np.zeros((N, F), dtype=bool)
    normals[idx] = nrm / length[..., None]
    offsets[idx] = hz / length
    facet[idx] = b.ok & np.isfinite(hz)
    return AvailableWrenches(G.S, lo, hi, normals, offsets, facet, G.valid)
