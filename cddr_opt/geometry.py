"""One geometry for every layer: cable lengths, unit vectors and structure matrices of poses.

:func:`pose_geometry` is the only place where the toolkit turns poses into cable geometry;
kinematics, statics, allocation and the workspace all read its :class:`PoseGeometry`.

For a pose with platform position ``p`` and rotation ``R`` (identity for the point patterns,
``Rz(theta)`` for 1R2T, ``Rx(alpha) Ry(beta) Rz(gamma)`` for 3R3T) cable ``i`` runs from the
platform point ``p + R b_i`` to the frame anchor ``a_i``:

- length ``l_i = |a_i - p - R b_i|`` [m] (the inverse kinematics; (1) of the paper for 2T),
- unit vector ``u_i = (a_i - p - R b_i) / l_i`` (the direction the cable pulls the platform),
- structure-matrix column ``u_i`` (2T, 3T), ``[u_i; ((R b_i) x u_i)_z]`` (1R2T) or
  ``[u_i; (R b_i) x u_i]`` (3R3T): the wrench of a unit tension about ``p``, world frame.

One tolerance decides "pose on an attachment" (a zero-length cable, whose direction is
undefined): ``l_i <= GEOMETRY_RTOL * scale`` with ``scale`` the largest anchor or attachment
coordinate magnitude [m] (1 if all are zero). Such poses, and poses with non-finite entries, get
``valid = False`` and NaN in the affected columns of ``units`` and ``S``; the batch never raises
for them. Lengths are ``sqrt(sum of squares)``, with a scaled form where the squares would
overflow or underflow (within an ulp of ``hypot``).

The work runs in compiled loops (numba, one per pattern) over preallocated arrays; for the
point patterns ``S`` and ``units`` are the same array (the columns are the unit vectors).
The 3R3T kernel evaluates ``R = Rx(alpha) Ry(beta) Rz(gamma)`` from the cosines and sines of
the angles in the loop: it is scipy's ``Rotation.from_euler("XYZ", ...)`` matrix (the tests
compare them to 1e-15), but scipy 1.17 spends about 4 us a rotation building it, 4 s per
million poses against about 0.2 s for the whole kernel. :func:`rotations` (scipy) gives the
matrices themselves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ._validation import kernel_array, pose_array

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

    from .models.robot import CableRobot

__all__ = [
    "GEOMETRY_RTOL",
    "PoseGeometry",
    "anchor_geometry",
    "geometry_scale",
    "make_pose",
    "pose_geometry",
    "rotations",
]

#: Relative tolerance of "pose on an attachment": a cable of length <= GEOMETRY_RTOL * scale.
GEOMETRY_RTOL = 1e-12


@dataclass(frozen=True, eq=False)
class PoseGeometry:
    """Cable geometry of a batch of poses (the output of :func:`pose_geometry`).

    Attributes
    ----------
    q : ndarray
        ``(N, dof)`` poses.
    lengths : ndarray
        ``(N, n)`` cable lengths [m].
    units : ndarray
        ``(N, d, n)`` unit vectors ``u_i`` (columns), from the platform point toward the anchor.
    S : ndarray
        ``(N, m, n)`` structure matrices, C-contiguous float64 (for 2T/3T the same array as
        ``units``).
    valid : ndarray
        ``(N,)`` bool: False where a cable has zero length or the pose is not finite.
    single : bool
        Whether one pose ``(dof,)`` was passed.
    """

    q: NDArray[np.float64]
    lengths: NDArray[np.float64]
    units: NDArray[np.float64]
    S: NDArray[np.float64]
    valid: NDArray[np.bool_]
    single: bool

    def __repr__(self) -> str:
        """One line: the batch size, the shape of ``S`` and how many poses are valid."""
        return (f"PoseGeometry(N={self.q.shape[0]}, S={self.S.shape}, "
                f"valid={int(np.count_nonzero(self.valid))})")


#: :func:`geometry_scale` by the bytes of a robot's anchors and attachments (at most 64).
_SCALES: dict[tuple[bytes, bytes], float] = {}
_F8 = np.dtype(np.float64)


def geometry_scale(robot: CableRobot) -> float:
    """Return the length scale [m] of the "pose on an attachment" tolerance.

    Parameters
    ----------
    robot
        The robot.

    Returns
    -------
    float
        Largest anchor or attachment coordinate magnitude, or 1 if all are zero.

    Notes
    -----
    Remembered by the values themselves: the key is the bytes of the float64 anchors and
    attachments (the scale depends on nothing else), so it cannot be stale for another robot
    or for arrays changed in place, and costs about 0.5 us a call instead of 7 us.
    """
    A, B = robot.anchors, robot.attachments
    key = None
    if type(A) is np.ndarray and type(B) is np.ndarray and A.dtype is _F8 and B.dtype is _F8:
        key = (A.tobytes(), B.tobytes())
        s = _SCALES.get(key)
        if s is not None:
            return s
    s = max(float(np.max(np.abs(A))), float(np.max(np.abs(B)))) or 1.0
    if key is not None:
        if len(_SCALES) >= 64:
            _SCALES.clear()
        _SCALES[key] = s
    return s


def rotations(q: ArrayLike, motion: str) -> NDArray[np.float64]:
    """Platform rotation matrices ``R`` of poses (world from body frame).

    Parameters
    ----------
    q
        ``(N, dof)`` poses (finite).
    motion
        ``"1R2T"``: ``R = Rz(theta)`` ``(N, 2, 2)``; ``"3R3T"``: intrinsic XYZ Euler angles,
        ``R = Rx(alpha) Ry(beta) Rz(gamma)`` ``(N, 3, 3)`` (scipy ``Rotation.from_euler``);
        point patterns: identity ``(N, d, d)``.

    Returns
    -------
    ndarray
        The rotation matrices.
    """
    Q = np.asarray(q, dtype=float)
    N = Q.shape[0]
    if motion == "1R2T":
        c, s = np.cos(Q[:, 2]), np.sin(Q[:, 2])
        return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], 1)
    if motion == "3R3T":
        from scipy.spatial.transform import Rotation

        if N == 0:
            return np.empty((0, 3, 3))
        return np.ascontiguousarray(Rotation.from_euler("XYZ", Q[:, 3:6]).as_matrix())
    d = 2 if motion == "2T" else 3
    return np.broadcast_to(np.eye(d), (N, d, d))


@njit(cache=True, nogil=True, error_model="numpy")
def _length(v0: float, v1: float, v2: float) -> float:  # pragma: no cover - compiled
    s = v0 * v0 + v1 * v1 + v2 * v2
    if 1e-290 < s < 1e290:
        return np.sqrt(s)
    big = max(abs(v0), abs(v1), abs(v2))
    if big == 0.0 or not big < np.inf:
        return big if big == big else np.nan
    a, b, c = v0 / big, v1 / big, v2 / big
    return big * np.sqrt(a * a + b * b + c * c)


@njit(cache=True, nogil=True, error_model="numpy")
def _point2(X, A, tiny, L, U, valid):  # pragma: no cover - compiled
    N, n = L.shape
    for p in range(N):
        x0, x1 = X[p, 0], X[p, 1]
        ok = (x0 - x0 == 0.0) and (x1 - x1 == 0.0)
        for i in range(n):
            dx, dy = A[i, 0] - x0, A[i, 1] - x1
            s = dx * dx + dy * dy
            ln = np.sqrt(s) if 1e-290 < s < 1e290 else _length(dx, dy, 0.0)
            L[p, i] = ln
            if ln > tiny:
                U[p, 0, i] = dx / ln
                U[p, 1, i] = dy / ln
            else:
                U[p, 0, i] = np.nan
                U[p, 1, i] = np.nan
                ok = False
        valid[p] = ok


@njit(cache=True, nogil=True, error_model="numpy")
def _point3(X, A, tiny, L, U, valid):  # pragma: no cover - compiled
    N, n = L.shape
    for p in range(N):
        x0, x1, x2 = X[p, 0], X[p, 1], X[p, 2]
        ok = (x0 - x0 == 0.0) and (x1 - x1 == 0.0) and (x2 - x2 == 0.0)
        for i in range(n):
            dx, dy, dz = A[i, 0] - x0, A[i, 1] - x1, A[i, 2] - x2
            ln = _length(dx, dy, dz)
            L[p, i] = ln
            if ln > tiny:
                U[p, 0, i] = dx / ln
                U[p, 1, i] = dy / ln
                U[p, 2, i] = dz / ln
            else:
                U[p, 0, i] = np.nan
                U[p, 1, i] = np.nan
                U[p, 2, i] = np.nan
                ok = False
        valid[p] = ok


@njit(cache=True, nogil=True, error_model="numpy")
def _planar_body(X, A, B, tiny, L, U, S, valid):  # pragma: no cover - compiled
    N, n = L.shape
    for p in range(N):
        x0, x1, th = X[p, 0], X[p, 1], X[p, 2]
        ok = (x0 - x0 == 0.0) and (x1 - x1 == 0.0) and (th - th == 0.0)
        c, s = np.cos(th), np.sin(th)
        for i in range(n):
            r0 = c * B[i, 0] - s * B[i, 1]  # R b_i
            r1 = s * B[i, 0] + c * B[i, 1]
            dx, dy = A[i, 0] - x0 - r0, A[i, 1] - x1 - r1
            ln = _length(dx, dy, 0.0)
            L[p, i] = ln
            if ln > tiny:
                u0, u1 = dx / ln, dy / ln
            else:
                u0 = u1 = np.nan
                ok = False
            U[p, 0, i] = u0
            U[p, 1, i] = u1
            S[p, 0, i] = u0
            S[p, 1, i] = u1
            S[p, 2, i] = r0 * u1 - r1 * u0
        valid[p] = ok


@njit(cache=True, nogil=True, error_model="numpy")
def _spatial_body(X, A, B, tiny, L, U, S, valid):  # pragma: no cover - compiled
    N, n = L.shape
    for p in range(N):
        ok = True
        for k in range(6):
            ok = ok and (X[p, k] - X[p, k] == 0.0)
        ca, sa = np.cos(X[p, 3]), np.sin(X[p, 3])
        cb, sb = np.cos(X[p, 4]), np.sin(X[p, 4])
        cg, sg = np.cos(X[p, 5]), np.sin(X[p, 5])
        # R = Rx(alpha) Ry(beta) Rz(gamma), as scipy's Rotation.from_euler("XYZ")
        R00, R01, R02 = cb * cg, -cb * sg, sb
        R10, R11, R12 = ca * sg + sa * sb * cg, ca * cg - sa * sb * sg, -sa * cb
        R20, R21, R22 = sa * sg - ca * sb * cg, sa * cg + ca * sb * sg, ca * cb
        for i in range(n):
            r0 = R00 * B[i, 0] + R01 * B[i, 1] + R02 * B[i, 2]
            r1 = R10 * B[i, 0] + R11 * B[i, 1] + R12 * B[i, 2]
            r2 = R20 * B[i, 0] + R21 * B[i, 1] + R22 * B[i, 2]
            dx = A[i, 0] - X[p, 0] - r0
            dy = A[i, 1] - X[p, 1] - r1
            dz = A[i, 2] - X[p, 2] - r2
            ln = _length(dx, dy, dz)
            L[p, i] = ln
            if ln > tiny:
                u0, u1, u2 = dx / ln, dy / ln, dz / ln
            else:
                u0 = u1 = u2 = np.nan
                ok = False
            U[p, 0, i] = u0
            U[p, 1, i] = u1
            U[p, 2, i] = u2
            S[p, 0, i] = u0
            S[p, 1, i] = u1
            S[p, 2, i] = u2
            S[p, 3, i] = r1 * u2 - r2 * u1  # (R b_i) x u_i
            S[p, 4, i] = r2 * u0 - r0 * u2
            S[p, 5, i] = r0 * u1 - r1 * u0
        valid[p] = ok


def pose_geometry(robot: CableRobot, q: ArrayLike) -> PoseGeometry:
    """Cable lengths, unit vectors and structure matrices of a batch of poses.

    Parameters
    ----------
    robot
        Any :class:`~cddr_opt.CableRobot`.
    q
        ``(dof,)`` or ``(N, dof)`` poses: 2T ``(x, y)``, 3T ``(x, y, z)`` [m], 1R2T
        ``(x, y, theta)``, 3R3T ``(x, y, z, alpha, beta, gamma)`` (intrinsic XYZ Euler angles
        [rad]). Non-finite poses are allowed and reported per pose.

    Returns
    -------
    PoseGeometry
        ``lengths`` ``(N, n)`` [m], ``units`` ``(N, d, n)``, ``S`` ``(N, m, n)`` and ``valid``
        ``(N,)``; see the module docstring for the equations and the tolerance.

    Raises
    ------
    TypeError
        If ``q`` is not numbers.
    ValueError
        If ``q`` has the wrong width for the robot's motion pattern.

    Examples
    --------
    >>> from cddr_opt import CableRobot
    >>> from cddr_opt.geometry import pose_geometry
    >>> g = pose_geometry(CableRobot.paper_square(), [[0.0, 0.0], [0.329, 0.329]])
    >>> g.valid.tolist()
    [True, False]
    """
    Q, single = pose_array(q, robot.dof, "q")
    L, U, S, valid = _compute(robot.motion, robot.anchors, robot.attachments,
                              GEOMETRY_RTOL * geometry_scale(robot), Q)
    return PoseGeometry(Q, L, U, S, valid, single)


def anchor_geometry(anchors: ArrayLike, x: ArrayLike
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """:func:`pose_geometry` of a point robot given by its anchors only (the paper's API).

    Parameters
    ----------
    anchors
        ``(n, d)`` validated anchors [m], ``d`` = 2 or 3.
    x
        ``(N, d)`` positions [m].

    Returns
    -------
    lengths : ndarray
        ``(N, n)`` [m].
    units : ndarray
        ``(N, d, n)``: the structure matrices of the point (NaN columns for zero lengths).
    valid : ndarray
        ``(N,)`` bool.
    """
    A = np.asarray(anchors, dtype=float)
    X = np.asarray(x, dtype=float)
    d = A.shape[1]
    scale = float(np.max(np.abs(A))) or 1.0
    L, U, _, valid = _compute("2T" if d == 2 else "3T", A, np.zeros_like(A),
                              GEOMETRY_RTOL * scale, X)
    return L, U, valid


def _compute(motion: str, anchors: np.ndarray, attachments: np.ndarray, tiny: float,
             Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Run the pattern's kernel: ``(L, U, S, valid)`` of ``(N, dof)`` poses ``Q``."""
    Q = kernel_array(Q)  # read-only poses (a design task's) copied: the kernels' one type
    A = np.ascontiguousarray(anchors, dtype=np.float64)
    N, n, d = Q.shape[0], A.shape[0], A.shape[1]
    L = np.empty((N, n))
    U = np.empty((N, d, n))
    valid = np.empty(N, dtype=np.bool_)
    if motion == "2T":
        _point2(Q, A, tiny, L, U, valid)
        return L, U, U, valid
    if motion == "3T":
        _point3(Q, A, tiny, L, U, valid)
        return L, U, U, valid
    m = Q.shape[1]
    S = np.empty((N, m, n))
    B = np.ascontiguousarray(attachments, dtype=np.float64)
    if motion == "1R2T":
        _planar_body(Q, A, B, tiny, L, U, S, valid)
        return L, U, S, valid
    _spatial_body(Q, A, B, tiny, L, U, S, valid)
    return L, U, S, valid


def make_pose(robot: CableRobot, position: ArrayLike, rotation: ArrayLike | Rotation | None = None
              ) -> NDArray[np.float64]:
    """Build pose coordinates ``q`` from a position and an orientation in any usual form.

    Parameters
    ----------
    robot
        The robot (its motion pattern decides the pose layout).
    position
        ``(d,)`` or ``(N, d)`` platform reference point(s) [m].
    rotation
        Point patterns: ``None``. 1R2T: the angle ``theta`` [rad] (a number or ``(N,)``) or
        rotation matrices ``(2, 2)``/``(N, 2, 2)``. 3R3T: a
        ``scipy.spatial.transform.Rotation`` (one or a stack), rotation matrices
        ``(3, 3)``/``(N, 3, 3)``, unit quaternions ``(4,)``/``(N, 4)`` in scipy's scalar-last
        order ``(x, y, z, w)``, or intrinsic XYZ Euler angles ``(3,)``/``(N, 3)`` [rad].
        ``None``: no rotation.

    Returns
    -------
    ndarray
        ``(dof,)`` for one position, ``(N, dof)`` for a batch.

    Raises
    ------
    ValueError
        Shapes that fit no form above, non-finite values, matrices that are not rotations.
    """
    from scipy.spatial.transform import Rotation

    from ._validation import as_float_array

    d, m = robot.dim, robot.dof
    P, single = pose_array(position, d, "position")
    if not np.all(np.isfinite(P)):
        raise ValueError("position must be finite")
    N = P.shape[0]
    if robot.is_point or rotation is None:
        if robot.is_point and rotation is not None:
            raise ValueError(f"a {robot.motion} robot is a point: it has no rotation")
        out = np.zeros((N, m))
        out[:, :d] = P
        return out[0] if single else out
    if robot.motion == "1R2T":
        R = as_float_array(rotation, "rotation")
        if R.shape[-2:] == (2, 2):
            Rs = R.reshape(-1, 2, 2)
            if not np.allclose(np.einsum("pij,pkj->pik", Rs, Rs), np.eye(2), atol=1e-9) or \
                    np.any(np.linalg.det(Rs) <= 0):
                raise ValueError("rotation matrices must be proper rotations (R R^T = I, det 1)")
            theta = np.arctan2(Rs[:, 1, 0], Rs[:, 0, 0])
        else:
            theta = R.reshape(-1)
    else:
        if isinstance(rotation, Rotation):
            rot = rotation
        else:
            R = as_float_array(rotation, "rotation")
            if not np.all(np.isfinite(R)):
                raise ValueError("rotation must be finite")
            if R.shape[-2:] == (3, 3):
                Rs = R.reshape(-1, 3, 3)
                if not np.allclose(np.einsum("pij,pkj->pik", Rs, Rs), np.eye(3), atol=1e-9) \
                        or np.any(np.linalg.det(Rs) <= 0):
                    raise ValueError("rotation matrices must be proper rotations "
                                     "(R R^T = I, det 1)")
                rot = Rotation.from_matrix(Rs)
            elif R.shape[-1] == 4:
                rot = Rotation.from_quat(R.reshape(-1, 4))
            elif R.shape[-1] == 3:
                rot = Rotation.from_euler("XYZ", R.reshape(-1, 3))
            else:
                raise ValueError("rotation must be a scipy Rotation, (3, 3) matrices, (4,) "
                                 f"quaternions or (3,) Euler angles, got shape {R.shape}")
        theta = np.atleast_2d(rot.as_euler("XYZ"))
    theta = np.asarray(theta, dtype=float).reshape(-1, m - d)
    if not np.all(np.isfinite(theta)):
        raise ValueError("rotation must be finite")
    if theta.shape[0] not in (1, N) and N != 1:
        raise ValueError(f"{theta.shape[0]} rotations for {N} positions")
    n_out = max(N, theta.shape[0])
    out = np.zeros((n_out, m))
    out[:, :d] = P
    out[:, d:] = theta
    return out[0] if single and theta.shape[0] == 1 else out
