"""Statics (paper section 4, eqs. (8)-(18)) and wrench closure for every motion pattern.

The statics equations (8)-(9) are ``S t = w`` with the structure matrix ``S`` (``m x n``) and
cable tensions ``t`` [N]: ``w`` is the wrench the cables apply to the platform about its
reference point, world frame. For the paper's 2T robots ``S = [-L_hat_1 ... -L_hat_n]``
(2 x n) ``= -M^T`` with ``M`` the inverse Jacobian (6), and ``w = f`` is the force the
end-effector exerts on the environment; those functions take the anchors ``(n, 2)`` [m].

For any :class:`~cddr_opt.CableRobot`: :func:`holding_wrench` (the ``w`` that holds the
platform under gravity and an external wrench) and :func:`wrench_closure` (the statics
workspace generalised: every wrench reachable with strictly positive tensions; for 2T it
agrees with :func:`in_statics_workspace`).
"""

from __future__ import annotations

from itertools import combinations
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ._validation import as_poses
from .kinematics import (
    SingularPoseError,
    _check_pairs,
    _pose_vectors,
    _unit_rows,
    cable_vectors,
)

if TYPE_CHECKING:
    from .models.robot import CableRobot

__all__ = [
    "SQUARE_SECTOR_PAIRS",
    "holding_wrench",
    "in_statics_workspace",
    "kernel_sign_test",
    "kernel_vector",
    "max_direction_gap",
    "null_space",
    "pair_null_basis",
    "sector_basis",
    "square_sector",
    "structure_matrix",
    "wrench_closure",
]


def _out(arr: np.ndarray, single: bool):
    return arr[0] if single else arr


def structure_matrix(anchors: np.ndarray, x: ArrayLike) -> np.ndarray:
    """Structure matrix ``S`` (9): columns ``-L_hat_i`` [-], shape ``(2, n)`` or ``(N, 2, n)``."""
    M, single = _unit_rows(anchors, x)
    return _out(np.ascontiguousarray(-np.swapaxes(M, -1, -2)), single)


def null_space(anchors: np.ndarray, x: ArrayLike) -> np.ndarray:
    """Orthonormal basis of the null space of ``S`` (10), shape ``(n, n-2)`` or ``(N, n, n-2)``.

    Computed by a batched SVD. Where ``S`` has full rank 2 (every pose not on a line through all
    anchors) the basis has ``n - 2`` columns: the degree of actuation redundancy.
    """
    S = structure_matrix(anchors, x)
    Sb = S[None] if S.ndim == 2 else S
    n = Sb.shape[-1]
    if n <= 2:
        raise ValueError("a robot with 2 cables has no redundancy: the null space is empty")
    _, _, vh = np.linalg.svd(Sb, full_matrices=True)
    N = np.swapaxes(vh[:, 2:, :], -1, -2)
    return N[0] if S.ndim == 2 else N


def kernel_vector(anchors: np.ndarray, x: ArrayLike) -> np.ndarray:
    """Kernel vector (12) for one degree of redundancy (``n = 3``), ``n_i = (-1)^(i+1) |S_i|``.

    ``|S_i|`` is the determinant of ``S`` with column ``i`` removed; for the 3-cable robot this
    is ``(sin(theta_3 - theta_2), sin(theta_1 - theta_3), sin(theta_2 - theta_1))``. Shape
    ``(3,)`` or ``(N, 3)``; not normalised.
    """
    if anchors.shape[0] != 3:
        raise ValueError(
            f"kernel_vector (12) is for one degree of redundancy (3 cables), got {anchors.shape[0]}"
            "; use null_space for any n"
        )
    S = structure_matrix(anchors, x)
    Sb = S[None] if S.ndim == 2 else S
    cols = [(1, 2), (0, 2), (0, 1)]
    out = np.empty((Sb.shape[0], 3))
    for i, (a, b) in enumerate(cols):
        det = Sb[:, 0, a] * Sb[:, 1, b] - Sb[:, 0, b] * Sb[:, 1, a]
        out[:, i] = (-1) ** i * det
    return out[0] if S.ndim == 2 else out


def kernel_sign_test(
    anchors: np.ndarray, x: ArrayLike, tol: float = 1e-12
) -> bool | NDArray[np.bool_]:
    """Statics-workspace test (11)-(12) for 3 cables: all ``n_i > tol`` or all ``n_i < -tol``.

    A strict inequality: a zero component (a pose on an edge) fails the test (section 4.2.1).
    A pose on an anchor (a vertex of the polygon, where (12) is undefined) also fails it.
    """
    if anchors.shape[0] != 3:
        raise ValueError(
            f"the kernel-sign test (11)-(12) is for 3 cables, got {anchors.shape[0]}; "
            "use in_statics_workspace for any n"
        )
    X, single = as_poses(x)
    _, _, at = _pose_vectors(anchors, X)
    off = ~np.any(at, axis=1)
    res = np.zeros(X.shape[0], dtype=bool)
    if np.any(off):
        N = kernel_vector(anchors, X[off])
        res[off] = np.all(N > tol, axis=-1) | np.all(N < -tol, axis=-1)
    return bool(res[0]) if single else res


def max_direction_gap(anchors: np.ndarray, x: ArrayLike) -> np.ndarray | float:
    """Largest angular gap [rad] between consecutive cable pull directions ``-L_hat_i``.

    The pull directions positively span the plane (every force is reachable with strictly
    positive tensions) if and only if this gap is strictly less than ``pi``.
    """
    d, _, single = cable_vectors(anchors, x)
    g = _direction_gap(d)
    return float(g[0]) if single else g


def _direction_gap(d: np.ndarray) -> np.ndarray:
    """Largest gap [rad] between the pull directions ``-d_i`` of ``(N, n, 2)`` cable vectors."""
    ang = np.sort(np.arctan2(-d[..., 1], -d[..., 0]), axis=-1)
    gaps = np.diff(ang, axis=-1)
    wrap = ang[..., :1] + 2.0 * np.pi - ang[..., -1:]
    return np.concatenate([gaps, wrap], axis=-1).max(axis=-1)


def in_statics_workspace(
    anchors: np.ndarray, x: ArrayLike, tol: float = 1e-9
) -> bool | NDArray[np.bool_]:
    """Whether every planar force is reachable with strictly positive tensions (section 4).

    The general test for any ``n``: the cable pull directions positively span the plane, i.e. no
    angular gap between them reaches ``pi - tol`` (:func:`max_direction_gap`). For 3 cables this
    is equivalent to the kernel-sign test (11)-(12) (:func:`kernel_sign_test`). A pose on an
    anchor is a vertex of the base polygon and is not in the workspace (``False``, so a grid
    through the vertices works).

    Returns a bool for one pose, a bool array ``(N,)`` for a batch.
    """
    X, single = as_poses(x)
    d, _, at = _pose_vectors(anchors, X)
    off = ~np.any(at, axis=1)
    res = np.zeros(X.shape[0], dtype=bool)
    if np.any(off):
        res[off] = _direction_gap(d[off]) < np.pi - tol
    return bool(res[0]) if single else res


def pair_null_basis(anchors: np.ndarray, x: ArrayLike, pair: tuple[int, int]) -> np.ndarray:
    """Null-space basis built on a cable pair by Cramer's rule, as in (15)-(18).

    For each cable ``f`` outside ``pair = (j, k)`` the basis vector has ``t_f = 1``, zero on the
    other free cables, and on the pair the solution of ``S_jk (t_j, t_k) = -S_f``:
    ``t_j = sin(theta_f - theta_k) / sin(theta_k - theta_j)``,
    ``t_k = sin(theta_j - theta_f) / sin(theta_k - theta_j)``.
    Columns are ordered by the free cable index; shape ``(n, n-2)`` or ``(N, n, n-2)``.
    Raises :class:`~cddr_opt.kinematics.SingularPoseError` (a ``ValueError``) where the pair is
    collinear (7).
    """
    u, single = _unit_rows(anchors, x)
    n = u.shape[1]
    ((j, k),) = _check_pairs([pair], n)

    def sin_diff(a, b):  # sin(theta_a - theta_b)
        return u[:, a, 1] * u[:, b, 0] - u[:, a, 0] * u[:, b, 1]

    den = sin_diff(k, j)
    if np.any(np.abs(den) <= 1e-14):
        p = int(np.argmax(np.abs(den) <= 1e-14))
        where = "" if single else f" (pose {p})"
        raise SingularPoseError(
            f"cables {j + 1} and {k + 1} are collinear{where}, a singular pose (7): "
            "the pair basis is undefined"
        )
    free = [i for i in range(n) if i not in (j, k)]
    B = np.zeros((u.shape[0], n, len(free)))
    for c, f in enumerate(free):
        B[:, f, c] = 1.0
        B[:, j, c] = sin_diff(f, k) / den
        B[:, k, c] = sin_diff(j, f) / den
    return _out(B, single)


#: Cable pairs (0-based) spanning the square's sectors I-IV (Fig. 4): the sector's base edge.
SQUARE_SECTOR_PAIRS = {1: (0, 1), 2: (1, 2), 3: (2, 3), 4: (3, 0)}
#: Free cables (0-based) of the paper's vectors ``(N, M)`` in (15)-(18).
_SECTOR_FREE = {1: (3, 2), 2: (3, 0), 3: (1, 0), 4: (2, 1)}


def _cross(p: np.ndarray, q: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``(q - p) x (X - p)``: positive where ``X`` is left of the line ``p -> q``."""
    return (q[0] - p[0]) * (X[..., 1] - p[1]) - (q[1] - p[1]) * (X[..., 0] - p[0])


def square_sector(anchors: np.ndarray, x: ArrayLike) -> int | NDArray[np.int_]:
    """Sector number 1-4 (Fig. 4) of poses in a 4-cable robot numbered as in Fig. 2.

    The sectors are the four triangles cut by the diagonals ``A_1 A_3`` and ``A_2 A_4``: I at the
    base edge ``A_1 A_2``, II at ``A_2 A_3``, III at ``A_3 A_4`` and IV at ``A_4 A_1`` (for poses
    outside the quadrilateral, the wedges beyond those edges). A pose on a half-diagonal goes to
    the next sector in the numbering, counterclockwise in Fig. 2 (on ``P A_2`` to II, ``P A_3`` to
    III, ``P A_4`` to IV, ``P A_1`` to I); the diagonals' crossing ``P`` (the square's centre)
    goes to I. Any convex quadrilateral numbered around its boundary (either sense) is accepted;
    other layouts raise ``ValueError``.
    """
    if anchors.shape[0] != 4:
        raise ValueError("square sectors are defined for 4-cable robots")
    A = anchors
    a2, a4 = _cross(A[0], A[2], A[1]), _cross(A[0], A[2], A[3])
    a1, a3 = _cross(A[1], A[3], A[0]), _cross(A[1], A[3], A[2])
    if not (a2 * a4 < 0 and a1 * a3 < 0):
        raise ValueError(
            "square sectors need the 4 anchors numbered around a convex quadrilateral "
            "(the diagonals A1A3 and A2A4 must cross)"
        )
    X, single = as_poses(x)
    eps = 1e-12 * _scale2(A)
    # orient so that A_2 is on the negative side of A_1 -> A_3 and A_1 positive of A_2 -> A_4
    s13 = _cross(A[0], A[2], X) * np.sign(a4)
    s24 = _cross(A[1], A[3], X) * np.sign(a1)
    s13 = np.where(np.abs(s13) <= eps, 0.0, s13)
    s24 = np.where(np.abs(s24) <= eps, 0.0, s24)
    sec = np.select(
        [(s13 <= 0) & (s24 > 0), (s13 < 0) & (s24 <= 0), (s13 >= 0) & (s24 < 0), (s13 > 0)],
        [1, 2, 3, 4],
        default=1,  # the crossing of the diagonals
    )
    return int(sec[0]) if single else sec


def _scale2(anchors: np.ndarray) -> float:
    """Squared size of the anchor layout [m^2], the scale of :func:`_cross`."""
    return float(np.max(np.sum((anchors - anchors.mean(axis=0)) ** 2, axis=1)))


def sector_basis(anchors: np.ndarray, x: ArrayLike, sector: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the null-space basis ``(N, M)`` (15)-(18) of the 4-cable robot in a sector 1-4.

    (15) is given in the paper; (16)-(18) follow the same pattern (Cramer's rule on the two
    cables of the sector's base edge). Inside its sector both vectors are non-negative, which is
    the paper's proof that the whole square is the statics workspace.
    """
    if anchors.shape[0] != 4:
        raise ValueError("sector bases (15)-(18) are for the 4-cable robot")
    if sector not in SQUARE_SECTOR_PAIRS:
        raise ValueError(f"sector must be 1, 2, 3 or 4, got {sector!r}")
    B = pair_null_basis(anchors, x, SQUARE_SECTOR_PAIRS[sector])
    j, k = SQUARE_SECTOR_PAIRS[sector]
    free = [i for i in range(4) if i not in (j, k)]
    fN, fM = _SECTOR_FREE[sector]
    return B[..., free.index(fN)], B[..., free.index(fM)]


# ---------------------------------------------------------------------------- any motion pattern
def holding_wrench(robot: CableRobot, q: ArrayLike, external: ArrayLike | None = None
                   ) -> NDArray[np.float64]:
    """Return the wrench ``w`` the cables must apply so the platform is static at poses ``q``.

    Sign convention: ``S t = w`` is the wrench of the cables on the platform about its
    reference point ``p``, world frame. Gravity acts at the centre of mass ``p + R c`` with the
    force ``m g``, i.e. the wrench ``(m g; (R c) x m g)`` about ``p``; ``external`` is the
    wrench that the environment applies to the platform about ``p`` (a tool force, a payload).
    Static equilibrium is ``w + (m g; (R c) x m g) + external = 0``, so

    ``w = -(m g; (R c) x m g) - external``

    (forces [N], moments [N m]; for 1R2T the moment is the ``z`` component
    ``(R c)_x (m g)_y - (R c)_y (m g)_x``, for the point patterns there is none). For the
    paper's massless 2T robots ``w = -external``, the force the end effector exerts on the
    environment (the ``f`` of (8)).

    Parameters
    ----------
    robot
        Any robot.
    q
        ``(dof,)`` or ``(N, dof)`` finite poses.
    external
        ``(m,)`` or ``(N, m)`` external wrench on the platform [N, N m]; ``None``: zero.

    Returns
    -------
    ndarray
        ``(m,)`` or ``(N, m)`` [N, N m].

    Raises
    ------
    ValueError
        Bad poses or external wrenches.
    """
    from ._validation import pose_array
    from .geometry import rotations

    m, d = robot.dof, robot.dim
    Q, single = as_poses(q, "q", m)
    N = Q.shape[0]
    fg = robot.mass * robot.gravity  # [N]
    w = np.zeros((N, m))
    w[:, :d] = -fg
    if not robot.is_point and robot.mass != 0.0 and np.any(robot.com != 0.0):
        rc = np.einsum("pij,j->pi", rotations(Q, robot.motion), robot.com)
        if robot.motion == "1R2T":
            w[:, 2] = -(rc[:, 0] * fg[1] - rc[:, 1] * fg[0])
        else:
            w[:, 3:] = -np.cross(rc, fg)
    if external is not None:
        ext, _ = pose_array(external, m, "external")
        if ext.shape[0] not in (1, N):
            raise ValueError(f"external must have shape ({m},) or ({N}, {m}), got {ext.shape}")
        if not np.all(np.isfinite(ext)):
            raise ValueError("external wrench must be finite")
        w = w - ext
    w += 0.0  # no negative zeros in the components gravity does not touch
    return w[0] if single else w


# ---------------------------------------------------------------------------- hyperplanes
@njit(cache=True, nogil=True, error_model="numpy")
def eliminate_rows(W, rows, cols, piv):  # pragma: no cover - compiled
    """Row-reduce ``W[:rows, :cols]`` in place; False if its rank is below ``rows``.

    Gaussian elimination with column pivoting: row ``r`` pivots on its largest remaining entry
    (rank test ``1e-10``: the entries are unit vectors or moments scaled to them), so after the
    call row ``r`` is zero in the columns ``piv[:r]`` and ``piv`` orders the pivot columns first.
    """
    for c in range(cols):
        piv[c] = c
    for r in range(rows):
        best, bc = 0.0, -1
        for cc in range(r, cols):
            v = abs(W[r, piv[cc]])
            if v > best:
                best, bc = v, cc
        if best <= 1e-10:
            return False
        tmpi = piv[r]
        piv[r] = piv[bc]
        piv[bc] = tmpi
        pc = piv[r]
        pr = W[r, pc]
        for rr in range(r + 1, rows):
            f = W[rr, pc] / pr
            if f != 0.0:
                for cc in range(r + 1, cols):
                    W[rr, piv[cc]] -= f * W[r, piv[cc]]
                W[rr, pc] = 0.0
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def subset_normal(S, p, cols, W, piv, y):  # pragma: no cover - compiled
    """Write into ``y`` the unit normal of the columns ``cols`` of ``S[p]``; False if dependent.

    :func:`eliminate_rows` on the ``(m-1) x m`` matrix of the columns, then back substitution
    with the last column free.
    """
    m = S.shape[1]
    k1 = m - 1
    for r in range(k1):
        for c in range(m):
            W[r, c] = S[p, c, cols[r]]
    if not eliminate_rows(W, k1, m, piv):
        return False
    for c in range(m):
        y[c] = 0.0
    y[piv[m - 1]] = 1.0
    for r in range(k1 - 1, -1, -1):
        acc = W[r, piv[m - 1]]
        for cc in range(r + 1, k1):
            acc += W[r, piv[cc]] * y[piv[cc]]
        y[piv[r]] = -acc / W[r, piv[r]]
    nrm = 0.0
    for c in range(m):
        nrm += y[c] * y[c]
    nrm = np.sqrt(nrm)
    for c in range(m):
        y[c] /= nrm
    return True


def column_subsets(n: int, k: int) -> NDArray[np.int64]:
    """Every ``k``-subset of ``range(n)`` in lexicographic order, as rows of an int array."""
    rows = list(combinations(range(n), k))
    return np.array(rows, dtype=np.int64).reshape(len(rows), k)


@njit(cache=True, nogil=True, error_model="numpy")
def _closure_kernel(S, subsets, tol, out):  # pragma: no cover - compiled
    """Wrench closure by enumeration of the candidate extreme rays of ``{y: S^T y >= 0}``.

    Each ``m - 1`` columns of ``S`` of full rank span a hyperplane; its normal ``y``
    (:func:`subset_normal`) or ``-y`` is a ray of the cone when every column lies on one side
    of it (within ``tol``): then the columns do not positively span the wrench space.
    """
    N, m, n = S.shape
    K = subsets.shape[0]
    W = np.empty((max(m - 1, 1), m))
    y = np.empty(m)
    piv = np.empty(m, dtype=np.int64)
    for p in range(N):
        closed = True
        for s in range(K):
            if not subset_normal(S, p, subsets[s], W, piv, y):
                continue  # a dependent subset spans no extreme ray
            lo, hi = 0.0, 0.0
            for i in range(n):
                v = 0.0
                for c in range(m):
                    v += S[p, c, i] * y[c]
                lo = min(lo, v)
                hi = max(hi, v)
            if lo >= -tol or hi <= tol:
                closed = False
                break
        out[p] = closed


def _lp_closure(S: np.ndarray, tol: float) -> bool:
    """Exact LP test of one ``S`` (HiGHS): rank ``m`` and ``max_t min_i t_i > tol``.

    The LP maximises ``s`` over ``(t, s)`` with ``S t = 0``, ``sum t = 1``, ``t >= 0``,
    ``t_i >= s``; infeasible means no non-negative null vector at all.
    """
    from scipy.optimize import linprog

    m, n = S.shape
    if np.linalg.matrix_rank(S, tol=1e-9 * max(float(np.abs(S).max()), 1e-300)) < m:
        return False
    c = np.zeros(n + 1)
    c[-1] = -1.0
    A_eq = np.vstack([np.hstack([S, np.zeros((m, 1))]), np.hstack([np.ones(n), 0.0])])
    b_eq = np.concatenate([np.zeros(m), [1.0]])
    A_ub = np.hstack([-np.eye(n), np.ones((n, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(n), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(0, None)] * n + [(None, None)], method="highs")
    if res.status not in (0, 2):  # pragma: no cover - HiGHS failure on a bounded LP
        raise RuntimeError(f"HiGHS failed on the wrench-closure LP: {res.message}")
    return bool(res.status == 0 and -res.fun > tol)


def wrench_closure(robot: CableRobot, q: ArrayLike, tol: float = 1e-9,
                   method: str = "enumerate") -> NDArray[np.bool_] | bool:
    """Whether every wrench is reachable with strictly positive tensions (wrench closure).

    The statics workspace of the paper (section 4) generalised to any motion pattern: ``S``
    ``(m, n)`` has full rank ``m`` and a strictly positive null vector, i.e. its columns
    positively span ``R^m``. By Stiemke's alternative this fails exactly when some ``y != 0``
    has ``S^T y >= 0``; the cone ``{y : S^T y >= 0}`` is pointed when ``S`` has rank ``m``, so
    it is ``{0}`` unless it has an extreme ray, which is orthogonal to ``m - 1`` linearly
    independent columns. The test enumerates those ``C(n, m - 1)`` candidate rays (compiled,
    per pose) and reports closure when for each one some column lies strictly on either side
    (beyond ``tol``, relative: the columns are unit vectors or moments of the platform size).
    Exact up to ``tol``; for 2T it agrees with :func:`in_statics_workspace`.

    Parameters
    ----------
    robot
        Any robot.
    q
        ``(dof,)`` or ``(N, dof)`` poses; non-finite poses and poses on an attachment are not
        in the workspace (``False``).
    tol
        Tolerance on ``s_i . y`` for unit ``y`` [N per N of tension] (``"enumerate"``), or on
        the smallest tension of the normalised null vector (``"lp"``).
    method
        ``"enumerate"`` (default: the compiled batched test above) or ``"lp"``: one exact
        HiGHS LP per pose, ``max s`` over ``S t = 0``, ``sum t = 1``, ``t_i >= s >= ...`` (a
        Python loop over poses: a reference for tests and benchmarks, not for large batches).

    Returns
    -------
    bool or ndarray
        ``(N,)`` bool (a bool for one pose). ``False`` everywhere for ``n < m + 1`` cables.
    """
    from .geometry import pose_geometry

    if method not in ("enumerate", "lp"):
        raise ValueError(f"unknown wrench-closure method {method!r}; use 'enumerate' or 'lp'")
    G = pose_geometry(robot, q)
    m, n = robot.dof, robot.n_cables
    N = G.q.shape[0]
    out = np.zeros(N, dtype=bool)
    if method == "lp":
        for p in np.flatnonzero(G.valid):  # the reference: one LP per pose
            out[p] = n >= m + 1 and _lp_closure(G.S[p], tol)
        return bool(out[0]) if G.single else out
    if n >= m + 1 and N:
        idx = np.flatnonzero(G.valid)
        S = np.ascontiguousarray(G.S[idx])
        if not robot.is_point:  # moments in units of the platform size: scale-free columns
            size = float(np.max(np.linalg.norm(robot.attachments, axis=1))) or 1.0
            S = S.copy()
            S[:, robot.dim:, :] /= size
        sv = np.linalg.svd(S, compute_uv=False) if S.size else np.zeros((0, m))
        full = sv[:, -1] > 1e-9 * np.maximum(sv[:, 0], 1e-300)
        res = np.zeros(idx.size, dtype=bool)
        sub = np.flatnonzero(full)
        if sub.size:
            part = np.empty(sub.size, dtype=bool)
            _closure_kernel(np.ascontiguousarray(S[sub]), column_subsets(n, m - 1), tol, part)
            res[sub] = part
        out[idx] = res
    return bool(out[0]) if G.single else out
