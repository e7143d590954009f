"""The feasible-polygon method for ``n = m + 2`` cables (the 4-cable planar robot).

Gouttefarde, Lamaury, Reichert & Bruckmann 2015, "A versatile tension distribution algorithm for
n-DOF parallel robots driven by n+2 cables", *IEEE Transactions on Robotics* 31(6), 1444-1457.

With two degrees of actuation redundancy the general solution (10) of ``S t = f`` is (13):
``t = t_p + N lambda``, with the particular solution ``t_p = S^+ f`` and an orthonormal basis
``N`` (``n x 2``) of the null space of ``S`` (the paper's kernel vectors ``N, M`` and scalars
``alpha, beta``, orthonormalised). The tension bounds become ``2 n`` half-planes in the plane of
``lambda``,

    ``N_i . lambda <= t_max_i - t_p_i``  and  ``-N_i . lambda <= t_p_i - t_min_i``,

whose intersection is the *feasible polygon*: every point of it gives valid tensions and every
valid tension vector is one of its points. It is empty exactly when the pose cannot produce the
force within the bounds (status ``infeasible``), bounded when every ``t_max`` is finite, and an
unbounded (but pointed, since ``N`` has full column rank) polygon when some ``t_max = inf``.

How the vertices are found (:func:`feasible_polygon`). Not by walking the boundary as in the
paper, but by enumeration with bounded work: all ``C(2n, 2)`` pairwise intersections of the
constraint lines (28 for ``n = 4``) are computed at once for the whole batch, those satisfying
every constraint within a tolerance are kept, coincident ones (three or more lines through a
vertex) are merged, and the rest are ordered counterclockwise by angle about their mean. A
polygon's vertices are exactly the feasible intersections of two non-parallel constraint lines,
so this is exact up to rounding and always terminates.

The three solutions (``objective=``):

* ``"centroid"`` (default; Gouttefarde et al.'s choice): the area centroid of the polygon, a
  point well inside it that varies continuously with the pose and the force. It needs a bounded
  polygon: with an infinite ``t_max`` it raises a ValueError. A degenerate polygon (a point or a
  segment, e.g. when ``t_min_i = t_max_i``) gets the mean of its vertices.
* ``"norm1"``: the minimum 1-norm ``sum t = sum t_p + (N^T 1) . lambda``, a linear objective
  bounded below by ``sum t_min``, so its minimum over a non-empty pointed polygon is attained at
  a vertex: the best vertex is the exact optimum (also for unbounded polygons).
* ``"norm2"``: the minimum 2-norm. Since ``t_p`` lies in the row space of ``S`` and ``N`` is
  orthonormal, ``||t||^2 = ||t_p||^2 + ||lambda||^2``: the optimum is the point of the polygon
  nearest to the origin. By the KKT conditions it has 0, 1 or 2 active constraints, so it is the
  origin (if feasible: then ``t = S^+ f``, the pinv answer), or the foot of the perpendicular
  from the origin to one constraint line (if feasible), or a vertex: the feasible candidate of
  smallest norm among these ``1 + 2n + (#vertices)`` points is the exact optimum.

``norm1`` and ``norm2`` answers have status ``optimal``; ``centroid`` answers ``feasible`` (the
centroid optimises nothing; its reported objective is ``||t||_1`` [N], the paper's energy
proxy). The registry marks the method ``optimal=False`` because of the default.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from ..problem import AllocationProblem, _as_bounds
from ..registry import OptionValue, Shapes, register_method, warn_ignored
from ..result import MethodOutput
from ..status import FEASIBLE, INFEASIBLE, OPTIMAL, OUTSIDE

__all__ = ["OBJECTIVES", "FeasiblePolygon", "feasible_polygon", "solve_polygon"]

#: The solutions the method can return, the default first.
OBJECTIVES = ("centroid", "norm1", "norm2")

#: Default relative tolerance [-] on the constraints (scaled by max(|f|, largest bound)).
DEFAULT_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class FeasiblePolygon:
    """The feasible polygons of a batch of poses in null-space coordinates ``lambda`` [N].

    Attributes
    ----------
    vertices : ndarray ``(N, K, 2)``
        Vertices ``lambda`` [N], counterclockwise, padded with NaN after ``n_vertices[p]``;
        ``K = max(2 n, most vertices found)`` (``2 n`` unless rounding splits a vertex).
    n_vertices : ndarray ``(N,)`` of int
        Number of vertices (0: empty polygon, the pose is infeasible).
    basis : ndarray ``(N, n, 2)``
        The orthonormal null-space basis ``N`` of ``S`` used in ``t = t_p + N lambda`` (13).
    particular : ndarray ``(N, n)``
        The particular solution ``t_p = S^+ f`` [N] (10).
    A, b : ndarray ``(N, 2n, 2)``, ``(N, 2n)``
        The half-planes ``A lambda <= b``: rows ``N_i`` (``b = t_max_i - t_p_i``) then ``-N_i``
        (``b = t_p_i - t_min_i``); an infinite ``t_max_i`` gives a zero row with ``b = inf``.
    bounded : ndarray ``(N,)`` of bool
        Whether every ``t_max`` of the pose is finite (then the polygon is bounded).
    tol : ndarray ``(N,)``
        Absolute constraint tolerance [N] used for each pose.
    rank_deficient : ndarray ``(N,)`` of bool
        Poses whose ``S`` has rank < 2 (no 2-D null space; their polygon is left empty).
    """

    vertices: np.ndarray
    n_vertices: np.ndarray
    basis: np.ndarray
    particular: np.ndarray
    A: np.ndarray
    b: np.ndarray
    bounded: np.ndarray
    tol: np.ndarray
    rank_deficient: np.ndarray

    @property
    def empty(self) -> np.ndarray:
        """Whether each polygon is empty (no tensions within the bounds produce the force)."""
        return self.n_vertices == 0

    def tensions(self, lam: np.ndarray) -> np.ndarray:
        """``t = t_p + N lambda`` (13) [N] for ``lam`` of shape ``(N, 2)`` or ``(N, K, 2)``."""
        lam = np.asarray(lam, dtype=float)
        if lam.ndim == 2:
            return self.particular + np.einsum("pij,pj->pi", self.basis, lam)
        return self.particular[:, None, :] + np.einsum("pij,pkj->pki", self.basis, lam)

    def vertex_tensions(self) -> np.ndarray:
        """Return the tensions [N] at the vertices, ``(N, K, n)`` (NaN padded)."""
        return self.tensions(self.vertices)

    def contains(self, lam: np.ndarray, tol: float | np.ndarray | None = None) -> np.ndarray:
        """Whether ``lam`` ``(N, 2)`` satisfies every half-plane within ``tol`` [N]."""
        tol = self.tol if tol is None else np.broadcast_to(tol, self.tol.shape)
        return _inside(self.A, self.b, np.asarray(lam, dtype=float)[:, None, :], tol)[:, 0]

    def area(self) -> np.ndarray:
        """Polygon areas [N^2] (shoelace formula); 0 for empty or degenerate polygons.

        Unbounded polygons raise a ValueError (their area is infinite).
        """
        self._require_bounded("area")
        return _shoelace(self.vertices, self.n_vertices)[0]

    def centroid(self) -> np.ndarray:
        """Area centroids ``(N, 2)`` [N]; NaN for empty polygons (Gouttefarde et al. 2015).

        A degenerate polygon (point or segment, zero area) gets the mean of its vertices.
        Unbounded polygons raise a ValueError.
        """
        self._require_bounded("centroid")
        return _shoelace(self.vertices, self.n_vertices)[1]

    def _require_bounded(self, what: str) -> None:
        if not np.all(self.bounded | self.empty):
            raise ValueError(
                f"the {what} of the feasible polygon needs a finite t_max for every cable: with "
                "t_max = inf the polygon is unbounded (use objective='norm1' or 'norm2', which "
                "remain well defined, or pass a finite t_max)"
            )


def _problem_scale(force: np.ndarray, t_min: np.ndarray, t_max: np.ndarray) -> np.ndarray:
    bmax = np.where(np.isfinite(t_max), t_max, t_min).max(axis=1)
    # relative to the problem's own scale (no 1 N floor: S t = f is homogeneous in (f, t))
    scale = np.maximum(np.sqrt(np.einsum("pi,pi->p", force, force)), bmax)
    return np.where(scale > 0, scale, 1.0)


def _inside(A: np.ndarray, b: np.ndarray, pts: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """``all(A p <= b + tol)`` for points ``pts`` ``(N, K, 2)`` -> ``(N, K)``."""
    lhs = A[:, None, :, 0] * pts[:, :, None, 0] + A[:, None, :, 1] * pts[:, :, None, 1]
    return np.all(lhs - b[:, None, :] <= tol[:, None, None], axis=2)


def _along(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Return ``a[p, idx[p, k]]`` for ``a`` ``(N, C)`` or ``(N, C, d)`` and ``idx`` ``(N, C)``.

    ``np.take_along_axis`` on axis 1 as one fancy index (the same gather, a third of its cost
    on a single pose).
    """
    return a[np.arange(a.shape[0])[:, None], idx]


@lru_cache(maxsize=32)
def _pairs(m: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.triu_indices(m, k=1)`` (read-only, made once per ``m``: ~20 us a call)."""
    iu, ju = np.triu_indices(m, k=1)
    iu.setflags(write=False)
    ju.setflags(write=False)
    return iu, ju


def _shoelace(V: np.ndarray, count: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Areas and area centroids of counterclockwise NaN-padded polygons ``(N, K, 2)``."""
    K = V.shape[1]
    idx = np.arange(K)[None, :]
    valid = idx < count[:, None]
    safe_count = np.maximum(count, 1)
    Vz = np.where(valid[..., None], V, 0.0)
    mean = Vz.sum(axis=1) / safe_count[:, None]
    W = np.where(valid[..., None], V - mean[:, None, :], 0.0)  # shifted for accuracy
    nxt = np.where(idx + 1 < count[:, None], idx + 1, 0)
    Wn = _along(W, nxt)
    cross = np.where(valid, W[..., 0] * Wn[..., 1] - W[..., 1] * Wn[..., 0], 0.0)
    area2 = cross.sum(axis=1)
    diam2 = np.max(np.sum(W * W, axis=2), axis=1)
    degenerate = (count < 3) | (area2 <= 1e-12 * diam2)
    safe = np.where(degenerate, 1.0, area2)
    c = np.einsum("pk,pkd->pd", cross, W + Wn) / (3.0 * safe[:, None])
    centroid = mean + np.where(degenerate[:, None], 0.0, c)
    centroid[count == 0] = np.nan
    area = np.where(degenerate, 0.0, 0.5 * area2)
    return area, centroid


def _null_space(S: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orthonormal null-space basis ``(N, n, n-m)``, ``S^+ f`` and a rank-deficiency mask."""
    m = S.shape[1]
    if S.shape[0] == 0:
        n = S.shape[2]
        return np.zeros((0, n, n - m)), np.zeros((0, n)), np.zeros(0, dtype=bool)
    U, s, vh = np.linalg.svd(S, full_matrices=True)
    rank_def = s[:, m - 1] <= 1e-12 * np.maximum(s[:, 0], 1e-300)
    s_safe = np.where(rank_def[:, None], 1.0, s)
    coef = np.einsum("pij,pi->pj", U, force) / s_safe  # U^T f / sigma
    tp = np.einsum("pkj,pk->pj", vh[:, :m, :], coef)  # V_1 Sigma^-1 U^T f
    basis = np.swapaxes(vh[:, m:, :], 1, 2)
    return basis, tp, rank_def


#: Poses per chunk of the vertex enumeration (bounds the temporaries to a few tens of MB).
_CHUNK = 4096


def _vertices(
    A: np.ndarray, b: np.ndarray, tol_abs: np.ndarray, rank_def: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Ordered, merged vertices ``(N, C, 2)`` (NaN padded) and counts of ``A lambda <= b``."""
    m = A.shape[1]
    # every pairwise intersection of the m constraint lines, for the whole chunk at once
    iu, ju = _pairs(m)
    Ai, Aj, bi, bj = A[:, iu], A[:, ju], b[:, iu], b[:, ju]
    det = Ai[..., 0] * Aj[..., 1] - Ai[..., 1] * Aj[..., 0]
    scale = np.hypot(Ai[..., 0], Ai[..., 1]) * np.hypot(Aj[..., 0], Aj[..., 1])
    ok = (np.abs(det) > 1e-12 * scale) & np.isfinite(bi) & np.isfinite(bj)
    ok &= ~rank_def[:, None]
    dsafe = np.where(ok, det, 1.0)
    bi0, bj0 = np.where(ok, bi, 0.0), np.where(ok, bj, 0.0)
    P = np.stack([(bi0 * Aj[..., 1] - bj0 * Ai[..., 1]) / dsafe,
                  (Ai[..., 0] * bj0 - Aj[..., 0] * bi0) / dsafe], axis=2)  # (N, C, 2)
    ok &= _inside(A, b, P, tol_abs)
    # order the feasible intersections by angle about their mean (counterclockwise)
    C = P.shape[1]
    cnt = ok.sum(axis=1)
    mean = np.where(ok[..., None], P, 0.0).sum(axis=1) / np.maximum(cnt, 1)[:, None]
    ang = np.arctan2(P[..., 1] - mean[:, None, 1], P[..., 0] - mean[:, None, 0])
    order = np.argsort(np.where(ok, ang, np.inf), axis=1, kind="stable")
    P = _along(P, order)
    ok = _along(ok, order)
    # merge coincident intersections (three or more lines through a vertex): around a convex
    # polygon they are neighbours in angle (the last valid one wraps around to the first)
    idx = np.arange(C)[None, :]
    prev = np.where(idx == 0, np.maximum(cnt - 1, 0)[:, None], idx - 1)
    gap = np.linalg.norm(P - _along(P, prev), axis=2)
    dup = ok & (gap <= 10.0 * tol_abs[:, None]) & ((idx > 0) | (cnt[:, None] > 1))
    dup[:, 0] &= ~np.all(dup | ~ok, axis=1)  # all candidates coincide: keep one point
    keep = ok & ~dup
    order = np.argsort(~keep, axis=1, kind="stable")  # kept first, order preserved
    V = _along(P, order)
    count = keep.sum(axis=1)
    V[idx >= count[:, None]] = np.nan
    return V, count


def _polygon_arrays(
    S: np.ndarray, force: np.ndarray, t_min: np.ndarray, t_max: np.ndarray, tol: float
) -> FeasiblePolygon:
    n = S.shape[2]
    basis, tp, rank_def = _null_space(S, force)
    finite = np.isfinite(t_max)
    A = np.concatenate([np.where(finite[..., None], basis, 0.0), -basis], axis=1)  # (N, 2n, 2)
    b = np.concatenate([np.where(finite, t_max - tp, np.inf), tp - t_min], axis=1)
    tol_abs = tol * _problem_scale(force, t_min, t_max)
    parts = [_vertices(A[k:k + _CHUNK], b[k:k + _CHUNK], tol_abs[k:k + _CHUNK],
                       rank_def[k:k + _CHUNK]) for k in range(0, S.shape[0], _CHUNK)]
    count = np.concatenate([c for _, c in parts])
    K = max(2 * n, int(count.max(initial=0)))
    V = np.concatenate([v[:, :K] for v, _ in parts], axis=0)
    return FeasiblePolygon(V, count, basis, tp, A, b, np.all(finite, axis=1), tol_abs, rank_def)


def _as_batch(S: ArrayLike, force: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(S, (str, bytes)) or isinstance(force, (str, bytes)):
        raise TypeError("S and force must be arrays of numbers")
    S = np.asarray(S, dtype=float)
    if S.ndim == 2:
        S = S[None]
    if S.ndim != 3 or not 1 <= S.shape[1] <= 6:
        raise ValueError(f"S must have shape (m, n) or (N, m, n) with m = 1..6, got {S.shape}")
    N, m = S.shape[:2]
    F = np.asarray(force, dtype=float)
    if F.shape == (m,):
        F = np.broadcast_to(F, (N, m))
    elif F.ndim == 2 and F.shape[1] == m and F.shape[0] in (1, N):
        F = np.broadcast_to(F, (N, m))
    else:
        raise ValueError(f"force must have shape ({m},) or ({N}, {m}), got {F.shape}")
    if not (np.all(np.isfinite(S)) and np.all(np.isfinite(F))):
        raise ValueError("S and force must be finite")
    return S, np.asarray(F)


def feasible_polygon(
    problem: AllocationProblem | np.ndarray,
    force: ArrayLike | None = None,
    t_min: ArrayLike = 0.0,
    t_max: ArrayLike = np.inf,
    *,
    tol: float = DEFAULT_TOL,
) -> FeasiblePolygon:
    """Compute the feasible polygon of null-space coordinates of each pose (Gouttefarde 2015).

    The set of ``lambda`` with ``t_min <= t_p + N lambda <= t_max``, where ``t_p = S^+ f`` and
    ``N`` is an orthonormal null-space basis of ``S`` (the parametrisation (13) of (10)).

    Parameters
    ----------
    problem : AllocationProblem or ndarray
        A batch from :func:`~cddr_opt.allocation.build_problem` (then ``force``, ``t_min`` and
        ``t_max`` are taken from it and must not be given), or structure matrices ``S`` (9) of
        shape ``(2, 4)`` or ``(N, 2, 4)``.
    force : array_like ``(2,)`` or ``(N, 2)``
        Forces [N] (with an ``S`` array).
    t_min, t_max : float or array_like
        Bounds [N]: scalars, ``(n,)`` or ``(N, n)``; ``t_max`` may be ``inf``.
    tol : float
        Relative tolerance on the constraints, scaled by ``max(|f|, largest finite bound)``.

    Returns
    -------
    FeasiblePolygon
        Always batched (a single ``S`` gives a batch of one). ``.vertices`` ``(N, K, 2)``
        counterclockwise with NaN padding and ``.n_vertices``; ``.basis``, ``.particular``.

    Raises
    ------
    ValueError
        Wrong shapes, ``n != 4`` (the null space must be 2-D), NaN input, ``t_min > t_max``,
        negative bounds, or an ``S`` of rank < 2.
    """
    if not (isinstance(tol, (int, float)) and np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a positive number, got {tol!r}")
    if isinstance(problem, AllocationProblem):
        if force is not None:
            raise ValueError("give either an AllocationProblem or (S, force, t_min, t_max)")
        S, F, tmin, tmax = problem.S, problem.force, problem.t_min, problem.t_max
        m, n = S.shape[1:]
    else:
        if force is None:
            raise ValueError("feasible_polygon(S, force, t_min, t_max) needs a force")
        S, F = _as_batch(problem, force)
        N, m, n = S.shape
        tmin = _as_bounds(t_min, N, n, "t_min", allow_inf=False)
        tmax = _as_bounds(t_max, N, n, "t_max", allow_inf=True)
        if np.any(tmin > tmax):
            p, i = np.argwhere(tmin > tmax)[0]
            raise ValueError(f"t_min > t_max for cable {i + 1}: {tmin[p, i]:g} > {tmax[p, i]:g}")
    if n != m + 2:
        raise ValueError(
            f"the feasible polygon needs n = m + 2 = {m + 2} cables (a 2-D null space); "
            f"got n = {n}"
        )
    poly = _polygon_arrays(S, F, tmin, tmax, float(tol))
    if not isinstance(problem, AllocationProblem) and np.any(poly.rank_deficient):
        p = int(np.argmax(poly.rank_deficient))
        raise ValueError(f"S of pose {p} has rank < {m}: its null space is not 2-dimensional")
    return poly


def _min_norm_point(poly: FeasiblePolygon) -> np.ndarray:
    """Return the point of each polygon nearest to the origin, ``(N, 2)`` (NaN if empty)."""
    A, b = poly.A, poly.b
    a2 = np.einsum("pcd,pcd->pc", A, A)
    line_ok = (a2 > 0) & np.isfinite(b)
    feet = A * (np.where(line_ok, b, 0.0) / np.where(line_ok, a2, 1.0))[..., None]
    N = A.shape[0]
    cands = np.concatenate([np.zeros((N, 1, 2)), feet, poly.vertices], axis=1)
    valid = np.concatenate(
        [np.ones((N, 1), dtype=bool), line_ok, np.isfinite(poly.vertices[..., 0])], axis=1
    )
    safe = np.where(valid[..., None], cands, 0.0)
    valid &= _inside(A, b, safe, poly.tol)
    norm2 = np.where(valid, np.einsum("pkd,pkd->pk", safe, safe), np.inf)
    best = np.argmin(norm2, axis=1)
    lam = safe[np.arange(N), best]
    lam[~np.any(valid, axis=1) | poly.empty] = np.nan
    return lam


def _min_sum_vertex(poly: FeasiblePolygon) -> np.ndarray:
    """Return the vertex minimising ``sum t = sum t_p + (N^T 1) . lambda``, ``(N, 2)``."""
    c = poly.basis.sum(axis=1)  # N^T 1
    val = np.einsum("pkd,pd->pk", np.nan_to_num(poly.vertices, nan=0.0), c)
    val = np.where(np.isfinite(poly.vertices[..., 0]), val, np.inf)
    best = np.argmin(val, axis=1)
    return poly.vertices[np.arange(val.shape[0]), best]


@register_method(
    "polygon",
    description="Gouttefarde et al. 2015 feasible polygon for n = m + 2 cables: exact vertices "
    "of the null-space polygon of (13); centroid (default), min 1-norm or min 2-norm from it.",
    backends=("numpy",),
    default_backend="numpy",
    optimal=False,
    objective=None,
    variants={"objective": OBJECTIVES},
    variant_objectives={"norm1": "norm1", "norm2": "norm2"},
    shapes=(Shapes(redundancy=2),),
    finite_tmax_variants=("centroid",),
    needs_finite_tmax=True,
    normalise=True,
)
def solve_polygon(
    problem: AllocationProblem, objective: str = "centroid", tol: float = DEFAULT_TOL,
    **options: OptionValue,
) -> MethodOutput:
    """Allocate by the feasible-polygon method, vectorised over the batch.

    Parameters
    ----------
    problem : AllocationProblem
        A batch for a 4-cable robot.
    objective : {"centroid", "norm1", "norm2"}
        Which point of the polygon to return (see the module docstring).
    tol : float
        Relative constraint tolerance of :func:`feasible_polygon`.

    Returns
    -------
    MethodOutput
        Status ``infeasible`` where the polygon is empty, ``optimal`` (norm1, norm2) or
        ``feasible`` (centroid) elsewhere. Objective: ``||t||_1`` [N] for norm1 and centroid,
        ``||t||_2^2`` [N^2] for norm2. ``extras``: ``vertices`` ``(N, K, 2)`` (NaN padded),
        ``n_vertices``, ``null_space`` ``(N, 4, 2)``, ``particular`` ``(N, 4)``, ``lambda``
        ``(N, 2)``, ``objective``.

    Raises
    ------
    ValueError
        An unknown objective, ``n != 4``, or ``objective="centroid"`` with an infinite ``t_max``.
    """
    warn_ignored(options, "polygon")
    if not isinstance(objective, str) or objective not in OBJECTIVES:
        raise ValueError(
            f"unknown polygon objective {objective!r}; use one of {', '.join(OBJECTIVES)}"
        )
    if problem.n_cables != problem.dof + 2:
        raise ValueError(f"the polygon method needs n = m + 2 = {problem.dof + 2} cables, got "
                         f"{problem.n_cables}")
    if objective == "centroid" and not problem.bounded_above:
        raise ValueError(
            "objective='centroid' needs a finite t_max for every cable: with t_max = inf the "
            "feasible polygon is unbounded and has no centroid; pass a finite t_max or use "
            "objective='norm1' or 'norm2'"
        )
    poly = feasible_polygon(problem, tol=tol)
    if objective == "centroid":
        lam = poly.centroid()
        code = FEASIBLE
    elif objective == "norm1":
        lam = _min_sum_vertex(poly)
        code = OPTIMAL
    else:
        lam = _min_norm_point(poly)
        code = OPTIMAL
    N = problem.n_poses
    found = ~poly.empty & np.all(np.isfinite(lam), axis=1)
    T = poly.tensions(np.where(found[:, None], lam, 0.0))
    T = np.clip(T, problem.t_min, problem.t_max)  # moves of at most tol on valid rows
    T[~found] = np.nan
    status = np.full(N, INFEASIBLE, dtype=np.int8)
    status[found] = code
    status[poly.rank_deficient] = OUTSIDE
    if objective == "norm2":
        obj = np.einsum("pj,pj->p", T, T)
    else:
        obj = T.sum(axis=1)
    extras = {
        "vertices": poly.vertices,
        "n_vertices": poly.n_vertices,
        "null_space": poly.basis,
        "particular": poly.particular,
        "lambda": np.where(found[:, None], lam, np.nan),
        "objective": objective,
    }
    return MethodOutput(T, status, obj, "numpy", extras,
                        objective_power=2 if objective == "norm2" else 1,
                        extras_power={"vertices": 1, "particular": 1, "lambda": 1})
