"""The cable-robot model: frame anchors, platform attachments, limits and inertial data.

One class, :class:`CableRobot`, models every motion pattern of the toolkit:

===========  =========================  ====  =====================================
pattern      pose ``q``                 m     column ``i`` of ``S`` (``m x n``)
===========  =========================  ====  =====================================
``"2T"``     ``(x, y)`` [m]             2     ``u_i``
``"3T"``     ``(x, y, z)`` [m]          3     ``u_i``
``"1R2T"``   ``(x, y, theta)``          3     ``[u_i; ((R b_i) x u_i)_z]``
``"3R3T"``   ``(x, y, z, a, b, g)``     6     ``[u_i; (R b_i) x u_i]``
===========  =========================  ====  =====================================

``u_i`` is the unit vector from the platform attachment point ``p + R b_i`` toward the frame
anchor ``a_i``: the direction cable ``i`` pulls the platform, so ``S t = w`` is the wrench
[N, N m] the cables apply to the platform about its reference point ``p``, in the world frame.
For ``2T`` this is the paper's (9): ``u_i = -L_hat_i``. Orientation of ``3R3T``: intrinsic XYZ
Euler angles [rad], ``R = Rx(alpha) Ry(beta) Rz(gamma)`` (scipy's
``Rotation.from_euler("XYZ", ...)``, CASPR's SPATIAL_EULER_XYZ); of ``1R2T``: the angle
``theta`` [rad] about ``z``.

Validation (a ``ValueError`` naming the thing): anchors and attachments of the right shape
``(n, d)`` (``d = 2`` for 2T/1R2T, 3 for 3T/3R3T), finite, at least 2 cables, no two cables
identical (same anchor and attachment), and no degenerate layout:

- point robots (2T, 3T) without gravity: the anchors must span ``min(n - 1, d)`` dimensions
  (no three collinear planar anchors, no four coplanar spatial ones): otherwise every cable
  pulls toward one line or plane and no pose resists a force away from it. With gravity (a
  suspended robot, whose weight does that job) such layouts are allowed.
- rigid bodies: the anchors and the attachments must each not all coincide (1R2T) or be
  collinear (3R3T); otherwise a rotation of the platform about that point or line leaves every
  cable length unchanged and is never controlled.

Fewer cables than ``m + 1`` are allowed for modelling (a suspended or under-constrained robot):
:func:`cddr_opt.wrench_closure` reports ``False`` for them. A robot of **two cables** is
supported everywhere in this model (the 2-cable planar robot of the paper's introduction; its
statics workspace is empty, since two directions cannot positively span the plane, so
allocation answers "outside the statics workspace" for it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import kinematics as _kin
from .. import statics as _st
from .._validation import as_anchors, as_float_array

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

    from ..geometry import PoseGeometry
    from ..kinematics import ForwardKinematics, Pairs
    from .files import ModelData

__all__ = ["DOF", "MOTIONS", "PAPER_SQUARE_SIDE", "PAPER_TRIANGLE_SIDE", "CableRobot"]

#: Side of the paper's triangle [m] (section 5).
PAPER_TRIANGLE_SIDE = 1.0
#: Side of the square with the triangle's area [m]; the paper rounds it to 0.6580.
PAPER_SQUARE_SIDE = 0.6580

#: The motion patterns and their degrees of freedom ``m`` (rows of the structure matrix).
DOF: dict[str, int] = {"2T": 2, "3T": 3, "1R2T": 3, "3R3T": 6}
#: Motion patterns, in order of their pose width.
MOTIONS: tuple[str, ...] = tuple(DOF)
#: Space dimension ``d`` of each pattern (columns of the anchors and attachments).
DIM: dict[str, int] = {"2T": 2, "3T": 3, "1R2T": 2, "3R3T": 3}

Motion = Literal["2T", "3T", "1R2T", "3R3T"]


def _regular_polygon(n: int, side: float) -> np.ndarray:
    """Vertices [m] of the regular ``n``-gon of Figs. 1-2 with its symmetries exact in floats.

    The trigonometric vertices are off by a few ulp, so the base edge ``A_1 A_2`` would not be
    exactly horizontal and a point on an edge would not be exactly singular (7). Coordinates
    whose magnitudes agree to 1e-12 of the circumradius are given one common value (``side/2``,
    the inradius or the circumradius when one of them is in the group), which makes the mirror
    symmetry about the y axis, the point symmetry of even ``n`` and the quarter-turn symmetry of
    ``n = 4k`` exact: the square is ``(+-side/2, +-side/2)``.
    """
    R = side / (2.0 * math.sin(math.pi / n))
    ang = -math.pi / 2 - math.pi / n + 2.0 * math.pi * np.arange(n) / n
    anchors = R * np.column_stack([np.cos(ang), np.sin(ang)])
    mag = np.abs(anchors).ravel()
    exact = [0.0, side / 2.0, side / (2.0 * math.tan(math.pi / n)), R]
    if n == 4:
        exact[2] = side / 2.0  # tan(pi/4) is not exactly 1 in floating point
    order = np.argsort(mag, kind="stable")
    groups = np.split(order, np.flatnonzero(np.diff(mag[order]) > 1e-12 * R) + 1)
    snapped = mag.copy()
    for g in groups:  # bounded: at most 2n groups
        near = [v for v in exact if abs(v - mag[g[0]]) <= 1e-12 * R]
        snapped[g] = near[0] if near else float(np.mean(mag[g]))
    return np.where(anchors < 0, -1.0, 1.0) * snapped.reshape(n, 2)


def _read_only(arr: np.ndarray) -> NDArray[np.float64]:
    """Return a read-only view of a private read-only copy (it cannot be made writeable).

    (An array that owns its data can be set writeable again; a view of a read-only base
    cannot. The compiled paths remember per-robot constants, so a robot must stay as built.)
    """
    out = np.array(arr, dtype=float)  # a copy
    out.setflags(write=False)
    return out.view()


def _affine_rank(points: np.ndarray, ref: float) -> int:
    """Dimension of the affine hull of ``points`` ``(n, d)``, singular values > 1e-9 ``ref``."""
    if points.shape[0] < 2 or ref <= 0.0:
        return 0
    sv = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return int(np.sum(sv > 1e-9 * ref))


def _spread(points: np.ndarray) -> float:
    """Largest singular value of the centred points [m] (0 for coincident points)."""
    if points.shape[0] < 2:
        return 0.0
    return float(np.linalg.svd(points - points.mean(axis=0), compute_uv=False)[0])


def _points(value: ArrayLike, name: str, n: int | None, d: int, motion: str) -> np.ndarray:
    """``(n, d)`` finite points [m]; messages name ``name`` and the first bad row (1-based)."""
    arr = as_float_array(value, name)
    want = f"(n, {d})" if n is None else f"({n}, {d})"
    if arr.ndim != 2 or arr.shape[1] != d or (n is not None and arr.shape[0] != n):
        raise ValueError(f"{name} of a {motion} robot must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ValueError(f"{name} must be finite; {name[:-1]} {bad + 1} is {arr[bad].tolist()}")
    return arr


def _limits(value: ArrayLike, name: str, n: int) -> np.ndarray:
    arr = as_float_array(value, name)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    elif arr.shape != (n,):
        raise ValueError(f"{name} must be a number or have shape ({n},), got {arr.shape}")
    if np.any(np.isnan(arr)):
        raise ValueError(f"{name} must not be NaN (cable {int(np.argmax(np.isnan(arr))) + 1})")
    return arr


def _scalar(value: float, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    out = float(value)
    if not math.isfinite(out) or out < 0.0:
        raise ValueError(f"{name} must be a finite non-negative number, got {out}")
    return out


@dataclass(frozen=True, eq=False, init=False, repr=False)
class CableRobot:
    """A cable-driven robot: a platform held by ``n`` cables from fixed frame anchors.

    Parameters
    ----------
    anchors
        ``(n, d)`` frame anchor points ``a_i`` [m], in cable order; ``d = 2`` for the planar
        patterns (2T, 1R2T), 3 for the spatial ones (3T, 3R3T).
    name
        A label used in tables and plots.
    motion
        ``"2T"`` (planar point, the paper's robots), ``"3T"`` (spatial point), ``"1R2T"``
        (planar rigid body) or ``"3R3T"`` (spatial rigid body). ``None``: ``"2T"`` for
        ``d = 2``, ``"3T"`` for ``d = 3``.
    attachments
        ``(n, d)`` platform attachment points ``b_i`` in the body frame [m]. ``None``: all at
        the platform's reference point (required for the point patterns).
    t_min, t_max
        Per-cable tension limits [N]: a number or ``(n,)``; ``0 <= t_min <= t_max``,
        ``t_max`` may be ``inf``.
    mass
        Platform mass [kg]; 0 is the paper's massless end effector.
    com
        ``(d,)`` centre of mass in the body frame [m] (rigid bodies; ``None``: the origin).
    inertia
        Rigid bodies: 1R2T ``Izz`` [kg m^2] (a number); 3R3T the ``(3, 3)`` inertia tensor
        about the COM in the body frame [kg m^2] (symmetric, positive semidefinite).
        ``None``: zero.
    gravity
        ``(d,)`` gravitational acceleration [m/s^2]. ``None``: ``(0, 0, -9.81)`` for the
        spatial patterns, ``(0, 0)`` for the planar ones (a horizontal plane; a vertical plane
        states its in-plane gravity, e.g. ``(0, -9.81)``).
    units
        Length unit; only ``"m"`` (SI throughout).

    Attributes
    ----------
    motion : str
        The motion pattern.
    dof : int
        Degrees of freedom ``m`` = rows of the structure matrix: 2T 2, 3T 3, 1R2T 3, 3R3T 6.
    dim : int
        Space dimension ``d`` (2 or 3).
    n_cables : int
        Number of cables ``n``.
    anchors, attachments : ndarray
        ``(n, d)`` read-only [m].
    t_min, t_max : ndarray
        ``(n,)`` read-only [N].
    mass : float
        [kg].
    com : ndarray
        ``(d,)`` [m].
    inertia : float or ndarray or None
        1R2T: float [kg m^2]; 3R3T: ``(3, 3)`` [kg m^2]; point robots: ``None``.
    gravity : ndarray
        ``(d,)`` [m/s^2].

    Raises
    ------
    TypeError
        Non-numeric arrays, a non-string name.
    ValueError
        Wrong shapes for the pattern, non-finite values, fewer than 2 cables, identical cables,
        degenerate layouts (see the module docstring), bad limits or inertial data.

    Examples
    --------
    >>> from cddr_opt import CableRobot
    >>> robot = CableRobot.regular(3, 1.0)
    >>> robot.cable_lengths([0.0, 0.0]).round(4)
    array([0.5774, 0.5774, 0.5774])
    >>> CableRobot([[0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1]], mass=1.0).dof
    3
    """

    anchors: NDArray[np.float64]
    name: str
    motion: str
    attachments: NDArray[np.float64]
    t_min: NDArray[np.float64]
    t_max: NDArray[np.float64]
    mass: float
    com: NDArray[np.float64]
    inertia: float | NDArray[np.float64] | None
    gravity: NDArray[np.float64]
    units: str

    def __init__(
        self,
        anchors: ArrayLike,
        name: str = "robot",
        *,
        motion: str | None = None,
        attachments: ArrayLike | None = None,
        t_min: ArrayLike = 0.0,
        t_max: ArrayLike = math.inf,
        mass: float = 0.0,
        com: ArrayLike | None = None,
        inertia: ArrayLike | None = None,
        gravity: ArrayLike | None = None,
        units: str = "m",
    ) -> None:
        if not isinstance(name, str):
            raise TypeError(f"name must be a string, got {type(name).__name__}")
        if units != "m":
            raise ValueError(f"units must be 'm' (SI throughout), got {units!r}")
        raw = as_float_array(anchors, "anchors")
        if motion is None:
            if raw.ndim == 2 and raw.shape[1] == 3:
                motion = "3T"
            elif raw.ndim == 2 and raw.shape[1] == 2:
                motion = "2T"
            else:
                raise ValueError(f"anchors must have shape (n, 2) or (n, 3), got {raw.shape}")
        if motion not in DOF:
            raise ValueError(f"unknown motion {motion!r}; choose from {list(MOTIONS)}")
        d = DIM[motion]
        point = motion in ("2T", "3T")
        if raw.ndim == 2 and raw.shape[1] == d and raw.shape[0] < 2:
            raise ValueError(f"a {motion} cable robot needs at least 2 cables, got {raw.shape[0]}")
        A = _points(raw, "anchors", None, d, motion)
        n = A.shape[0]
        B = np.zeros((n, d)) if attachments is None else _points(
            attachments, "attachments", n, d, motion)
        if point and np.any(B != 0.0):
            raise ValueError(
                f"a {motion} robot is a point: its attachments must be zero; use motion="
                f"{'1R2T' if d == 2 else '3R3T'!r} for a platform with attachment points")
        g = np.zeros(d) if gravity is None and d == 2 else (
            np.array([0.0, 0.0, -9.81]) if gravity is None else as_float_array(gravity, "gravity"))
        if g.shape != (d,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be {d} finite numbers [m/s^2], got {g.tolist()}")
        c = np.zeros(d) if com is None else as_float_array(com, "com")
        if c.shape != (d,) or not np.all(np.isfinite(c)):
            raise ValueError(f"com must be {d} finite numbers [m], got {c.tolist()}")
        if point and np.any(c != 0.0):
            raise ValueError(f"a {motion} robot is a point mass: com must be zero")
        m = _scalar(mass, "mass")
        inertia_ = self._inertia(inertia, motion)
        lo, hi = _limits(t_min, "t_min", n), _limits(t_max, "t_max", n)
        for k in range(n):  # bounded: n cables
            if not (math.isfinite(lo[k]) and lo[k] >= 0.0):
                raise ValueError(f"t_min must be finite and >= 0 [N]; cable {k + 1}: {lo[k]}")
            if not hi[k] >= lo[k] or hi[k] <= 0.0:
                raise ValueError(f"t_max must be positive and >= t_min [N]; cable {k + 1}: "
                                 f"t_min {lo[k]}, t_max {hi[k]}")
        if motion == "2T" and g[0] == 0.0 and g[1] == 0.0:
            A = as_anchors(A)  # the paper's model, with its messages
        else:
            self._check_layout(A, B, motion, bool(np.any(g != 0.0)))
        for key, value in (("anchors", _read_only(A)), ("name", name), ("motion", motion),
                           ("attachments", _read_only(B)), ("t_min", _read_only(lo)),
                           ("t_max", _read_only(hi)), ("mass", m), ("com", _read_only(c)),
                           ("inertia", inertia_), ("gravity", _read_only(g)), ("units", units)):
            object.__setattr__(self, key, value)

    def __reduce__(self) -> tuple[Callable[..., CableRobot], tuple[dict[str, Any]]]:
        """Pickle through the constructor (read-only arrays and validation survive)."""
        return _rebuild, ({f.name: getattr(self, f.name) for f in fields(self)},)

    @staticmethod
    def _inertia(inertia: ArrayLike | None, motion: str) -> float | NDArray[np.float64] | None:
        if motion in ("2T", "3T"):
            if inertia is not None:
                raise ValueError(f"a {motion} robot is a point mass: it has no inertia")
            return None
        if motion == "1R2T":
            if inertia is None:
                return 0.0
            arr = as_float_array(inertia, "inertia")
            if arr.shape != () or not math.isfinite(float(arr)) or float(arr) < 0.0:
                raise ValueError(f"inertia of a 1R2T robot is Izz, a finite number >= 0 "
                                 f"[kg m^2], got {arr.tolist()}")
            return float(arr)
        if inertia is None:
            return _read_only(np.zeros((3, 3)))
        arr = as_float_array(inertia, "inertia")
        if arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
            raise ValueError(f"inertia of a 3R3T robot must be a finite (3, 3) tensor [kg m^2], "
                             f"got shape {arr.shape}")
        scale = max(float(np.max(np.abs(arr))), 1e-300)
        if np.max(np.abs(arr - arr.T)) > 1e-12 * scale:
            raise ValueError("inertia must be symmetric")
        if np.min(np.linalg.eigvalsh(arr)) < -1e-12 * scale:
            raise ValueError("inertia must be positive semidefinite")
        return _read_only(arr)

    @staticmethod
    def _check_layout(A: np.ndarray, B: np.ndarray, motion: str, gravity: bool) -> None:
        """Identical cables and degenerate layouts (see the module docstring)."""
        n, d = A.shape
        scale = max(float(np.max(np.abs(A))), float(np.max(np.abs(B))), 1e-300)
        P = np.hstack([A, B])
        diff = np.max(np.abs(P[:, None, :] - P[None, :, :]), axis=-1)
        iu, ju = np.triu_indices(n, k=1)
        same = diff[iu, ju] <= 1e-12 * scale
        if np.any(same):
            k = int(np.argmax(same))
            i, j = int(iu[k]) + 1, int(ju[k]) + 1
            if motion in ("2T", "3T"):
                raise ValueError(f"anchors {i} and {j} coincide at {A[i - 1].tolist()}; "
                                 "every cable needs its own anchor")
            raise ValueError(f"cables {i} and {j} are identical (same anchor and attachment)")
        ref = max(_spread(A), _spread(B))
        if motion in ("2T", "3T"):
            need = min(n - 1, d)
            if not gravity and _affine_rank(A, ref) < need:
                what = "one line" if need == 2 else "one plane"
                raise ValueError(
                    f"all {n} anchors lie on {what}: every cable pulls towards it, so no pose "
                    "resists a force away from it (give the model gravity if it is a suspended "
                    "robot)")
            return
        need, what = (1, "coincide") if motion == "1R2T" else (2, "lie on one line")
        for pts, label in ((A, "anchors"), (B, "attachments")):
            if _affine_rank(pts, ref) < need:
                raise ValueError(
                    f"all {label} {what}: a rotation of the platform about that "
                    f"{'point' if need == 1 else 'line'} keeps every cable length, so the "
                    "orientation is never controlled")

    # ------------------------------------------------------------------ construction
    @classmethod
    def regular(cls, n: int, side: float, name: str | None = None) -> CableRobot:
        """Regular ``n``-gon of side ``side`` [m] (Figs. 1-2), a 2T robot.

        Centroid at the origin, cable 1 at the bottom-left vertex, cable 2 at the bottom-right,
        numbered counterclockwise, so the edge ``A_1 A_2`` is horizontal at the bottom.

        Parameters
        ----------
        n
            Number of cables (vertices), ``n >= 3``.
        side
            Side length [m].
        name
            Label; default ``"regular-n (side s m)"``.

        Returns
        -------
        CableRobot
            The 2T robot.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"n must be an integer, got {type(n).__name__}")
        if n < 3:
            raise ValueError(f"a regular polygon needs n >= 3 vertices, got {n}")
        side = float(side)
        if not math.isfinite(side) or side <= 0:
            raise ValueError(f"side must be a positive finite length [m], got {side}")
        return cls(_regular_polygon(n, side), name=name or f"regular-{n} (side {side:g} m)")

    @classmethod
    def paper_triangle(cls) -> CableRobot:
        """Build the paper's 3-cable robot: equilateral triangle with ``L_B = 1 m`` (section 5).

        Returns
        -------
        CableRobot
            The 2T triangle named ``"triangle"``.
        """
        return cls.regular(3, PAPER_TRIANGLE_SIDE, name="triangle")

    @classmethod
    def paper_square(cls) -> CableRobot:
        """Build the paper's 4-cable robot: the square of the triangle's area, ``L_B = 0.6580 m``.

        Returns
        -------
        CableRobot
            The 2T square named ``"square"``.
        """
        return cls.regular(4, PAPER_SQUARE_SIDE, name="square")

    @classmethod
    def preset(cls, name: str) -> CableRobot:
        """Build a named preset from :data:`cddr_opt.models.presets.PRESETS`.

        Parameters
        ----------
        name
            ``"triangle"`` or ``"square"`` (the paper's robots) or another registered preset.

        Returns
        -------
        CableRobot
            A new robot.

        Raises
        ------
        ValueError
            For an unknown name (the message lists the known ones).
        """
        from .presets import PRESETS

        if name not in PRESETS:
            raise ValueError(f"unknown robot preset {name!r}; choose from {sorted(PRESETS)}")
        return PRESETS[name]()

    @classmethod
    def from_caspr(cls, bodies_xml: str | Path, cables_xml: str | Path,
                   cable_set: str | None = None) -> CableRobot:
        """Import a single-body CASPR model (``bodies.xml`` and ``cables.xml``).

        Parameters
        ----------
        bodies_xml, cables_xml
            Paths of CASPR's body and cable model files.
        cable_set
            The cable set id to read; ``None``: the file's default set.

        Returns
        -------
        CableRobot
            The robot; see :mod:`cddr_opt.models.caspr`.
        """
        from .caspr import from_caspr

        return from_caspr(bodies_xml, cables_xml, cable_set)

    # ------------------------------------------------------------------ files
    def to_dict(self) -> ModelData:
        """Return the model as a plain dict in the file schema (:mod:`cddr_opt.models.files`).

        Returns
        -------
        dict
            JSON/TOML-ready entries; ``t_max = inf`` entries are ``float("inf")``.
        """
        from .files import robot_to_dict

        return robot_to_dict(self)

    @classmethod
    def from_dict(cls, data: ModelData) -> CableRobot:
        """Build a robot from a dict in the file schema (any ``schema_version`` up to the current).

        Parameters
        ----------
        data
            The entries (see :mod:`cddr_opt.models.files`).

        Returns
        -------
        CableRobot
            The robot.
        """
        from .files import robot_from_dict

        return robot_from_dict(data)

    def save(self, path: str | Path) -> Path:
        """Write the model as TOML (``.toml``) or JSON (any other suffix).

        Parameters
        ----------
        path
            Target file.

        Returns
        -------
        Path
            The path written.
        """
        from .files import save_robot

        return save_robot(self, path)

    @classmethod
    def load(cls, path: str | Path) -> CableRobot:
        """Read a model written by :meth:`save` or by hand (TOML or JSON, by the suffix).

        Parameters
        ----------
        path
            The file.

        Returns
        -------
        CableRobot
            The robot.

        Raises
        ------
        FileNotFoundError
            If the file does not exist (the message names it).
        ValueError
            Any other problem (unreadable, not UTF-8, malformed, bad entries, invalid robot);
            the message starts with the file's path.
        """
        from .files import load_robot

        return load_robot(path)

    # ------------------------------------------------------------------ basic properties
    @property
    def n_cables(self) -> int:
        """Number of cables ``n``."""
        return int(self.anchors.shape[0])

    @property
    def dof(self) -> int:
        """Degrees of freedom ``m`` (rows of ``S``): 2T 2, 3T 3, 1R2T 3, 3R3T 6."""
        return DOF[self.motion]

    @property
    def dim(self) -> int:
        """Space dimension ``d``: 2 for 2T/1R2T, 3 for 3T/3R3T."""
        return DIM[self.motion]

    @property
    def is_point(self) -> bool:
        """Whether the platform is a point (2T, 3T)."""
        return self.motion in ("2T", "3T")

    @property
    def centroid(self) -> NDArray[np.float64]:
        """Centroid of the frame anchors [m] (the paper's origin for regular polygons)."""
        return self.anchors.mean(axis=0)

    def __repr__(self) -> str:
        """One line: name, motion and number of cables."""
        return (f"CableRobot(name={self.name!r}, motion={self.motion!r}, "
                f"n_cables={self.n_cables})")

    def _planar(self, what: str) -> None:
        if self.motion != "2T":
            raise ValueError(f"{what} is defined for 2T robots (the paper's planar point); "
                             f"this robot is {self.motion}")

    # ------------------------------------------------------------------ geometry
    def geometry(self, q: ArrayLike) -> PoseGeometry:
        """Lengths, unit vectors and ``S`` of poses: :func:`cddr_opt.geometry.pose_geometry`.

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` poses.

        Returns
        -------
        PoseGeometry
            Per-pose validity instead of exceptions.
        """
        from ..geometry import pose_geometry

        return pose_geometry(self, q)

    def pose(self, position: ArrayLike, rotation: ArrayLike | Rotation | None = None
             ) -> NDArray[np.float64]:
        """Build pose coordinates from a position and an orientation in any usual form.

        See :func:`cddr_opt.geometry.make_pose`: for 3R3T ``rotation`` may be a scipy
        ``Rotation``, rotation matrices, scalar-last quaternions or XYZ Euler angles.

        Parameters
        ----------
        position
            ``(d,)`` or ``(N, d)`` [m].
        rotation
            The orientation(s); ``None`` for none.

        Returns
        -------
        ndarray
            ``(dof,)`` or ``(N, dof)`` poses.
        """
        from ..geometry import make_pose

        return make_pose(self, position, rotation)

    def structure_matrix(self, q: ArrayLike) -> NDArray[np.float64]:
        """Structure matrix ``S`` ``(m, n)`` or ``(N, m, n)``: ``S t = w`` (paper (9) for 2T).

        Column ``i`` is the wrench of a unit tension in cable ``i`` on the platform about its
        reference point, world frame (see the module docstring); ``S = -J^T`` with ``J`` the
        twist-form Jacobian (:meth:`jacobian` with ``angular="world"``).

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` finite poses.

        Returns
        -------
        ndarray
            ``(m, n)`` for one pose, ``(N, m, n)`` for a batch.

        Raises
        ------
        SingularPoseError
            Where a cable has zero length (no direction).
        ValueError
            Wrong pose width, non-finite poses.
        """
        if self.motion == "2T":
            return _st.structure_matrix(self.anchors, q)
        G = _kin.checked_geometry(self, q)
        return G.S[0] if G.single else G.S

    # ------------------------------------------------------------------ kinematics (sec. 3)
    def cable_lengths(self, q: ArrayLike) -> NDArray[np.float64]:
        """Inverse position kinematics: cable lengths ``|a_i - p - R b_i|`` [m] ((1) for 2T).

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` finite poses.

        Returns
        -------
        ndarray
            ``(n,)`` or ``(N, n)`` [m]; a zero length (pose on an anchor) is allowed here.
        """
        if self.motion == "2T":
            return _kin.cable_lengths(self.anchors, q)
        G = _kin.checked_geometry(self, q, allow_zero=True)
        return G.lengths[0] if G.single else G.lengths

    def inverse_kinematics(self, q: ArrayLike) -> NDArray[np.float64]:
        """Inverse kinematics: the cable lengths [m] of poses (same as :meth:`cable_lengths`).

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` finite poses.

        Returns
        -------
        ndarray
            ``(n,)`` or ``(N, n)`` [m].
        """
        return self.cable_lengths(q)

    def cable_vectors(self, q: ArrayLike) -> NDArray[np.float64]:
        """Cable vectors ``a_i - p - R b_i`` [m], from the platform point to the anchor.

        (The paper's vector ``L_i`` of (1) points the other way, ``x - A_i``.)

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` finite poses.

        Returns
        -------
        ndarray
            ``(n, d)`` or ``(N, n, d)`` [m].
        """
        G = _kin.checked_geometry(self, q, allow_zero=True)
        V = np.ascontiguousarray(np.swapaxes(np.nan_to_num(G.units) * G.lengths[:, None, :], 1, 2))
        return V[0] if G.single else V

    def unit_vectors(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the unit vectors ``u_i`` along the cables, from the platform toward the anchor.

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` finite poses.

        Returns
        -------
        ndarray
            ``(n, d)`` or ``(N, n, d)`` [-] (for 2T: ``-L_hat_i`` of (2)).

        Raises
        ------
        SingularPoseError
            Where a cable has zero length.
        """
        G = _kin.checked_geometry(self, q)
        U = np.ascontiguousarray(np.swapaxes(G.units, 1, 2))
        return U[0] if G.single else U

    def jacobian(self, q: ArrayLike, angular: str = "euler") -> NDArray[np.float64]:
        """Jacobian ``J`` with ``L_dot = J q_dot`` (:func:`cddr_opt.kinematics.jacobian`).

        ``angular="world"`` gives the twist form, ``J = -S^T``; ``"euler"`` (default) the rates
        of the pose coordinates (different only for 3R3T). For 2T, ``J`` is ``M`` of (6).

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` finite poses.
        angular
            ``"euler"`` or ``"world"``.

        Returns
        -------
        ndarray
            ``(n, m)`` or ``(N, n, m)``.
        """
        return _kin.jacobian(self, q, angular)

    def forward_kinematics(self, lengths: ArrayLike, pair: tuple[int, int] = (0, 1),
                           tol: float = 1e-6, return_residual: bool = False, *,
                           q0: ArrayLike | None = None, max_iterations: int = 100
                           ) -> (NDArray[np.float64] | tuple[NDArray[np.float64],
                                                            NDArray[np.float64]]
                                 | ForwardKinematics):
        """Compute the pose from measured cable lengths.

        For a 2T robot without ``q0`` this is the paper's two-circle solution (3) with the
        consistency check (1), as before: it returns the position(s) (and, with
        ``return_residual``, the per-cable mismatch) and raises
        :class:`~cddr_opt.InconsistentLengthsError` beyond ``tol``. Otherwise (any pattern, or
        2T with ``q0``) it is the least-squares solution over all cables
        (:func:`cddr_opt.kinematics.solve_forward_kinematics`: trilateration for 3T, then
        Levenberg-Marquardt from ``q0``), returned as a :class:`~cddr_opt.kinematics.
        ForwardKinematics` with residuals and a convergence status.

        Parameters
        ----------
        lengths
            ``(n,)`` or ``(N, n)`` [m].
        pair, tol, return_residual
            Options of the 2T closed form (3) (see
            :func:`cddr_opt.kinematics.forward_kinematics`); positional as before.
        q0
            ``(dof,)`` or ``(N, dof)`` initial guess (keyword); the solution nearest it is
            returned.
        max_iterations
            Bound on Levenberg-Marquardt steps per pose.

        Returns
        -------
        ndarray, tuple or ForwardKinematics
            See above.

        Raises
        ------
        TypeError
            If a non-2T robot gets closed-form options (an initial guess passed positionally
            lands in ``pair``: pass it as ``q0=``).
        """
        if self.motion != "2T" and (tuple(np.ravel(pair)) != (0, 1) or return_residual):
            raise TypeError(f"pair and return_residual are options of the 2T closed form (3); "
                            f"pass the initial guess of a {self.motion} robot as q0=...")
        if self.motion == "2T" and q0 is None:
            return _kin.forward_kinematics(self.anchors, lengths, pair, tol, return_residual)
        return _kin.solve_forward_kinematics(self, lengths, q0, max_iterations)

    def forward_velocity(self, q: ArrayLike, l_dot: ArrayLike, method: str | None = None,
                         pair: tuple[int, int] = (0, 1), tol: float = 1e-9,
                         angular: str = "euler"
                         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Platform velocity from cable rates ``l_dot`` [m/s]; returns ``(q_dot, residual)``.

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` poses.
        l_dot
            ``(n,)`` or ``(N, n)`` cable rates [m/s].
        method
            2T: ``"pair"`` (default: the square system of two cables) or ``"pinv"``
            (:func:`cddr_opt.kinematics.forward_velocity`). Other patterns: ``"pinv"`` only
            (the least-squares solution, :func:`cddr_opt.kinematics.solve_forward_velocity`).
        pair
            The two cables of the 2T ``"pair"`` method.
        tol
            Singularity threshold.
        angular
            3R3T: ``"euler"`` (Euler-angle rates, default) or ``"world"`` (angular velocity).

        Returns
        -------
        q_dot, residual : ndarray
            ``(dof,)``/``(N, dof)`` and ``J q_dot - l_dot`` [m/s].
        """
        if self.motion == "2T":
            return _kin.forward_velocity(self.anchors, q, l_dot, method or "pair", pair, tol)
        if method not in (None, "pinv"):
            raise ValueError(f"forward velocity of a {self.motion} robot uses method 'pinv', "
                             f"got {method!r}")
        return _kin.solve_forward_velocity(self, q, l_dot, angular, tol)

    def holding_wrench(self, q: ArrayLike, external: ArrayLike | None = None
                       ) -> NDArray[np.float64]:
        """Return the wrench the cables must apply to hold the platform static at poses ``q``.

        See :func:`cddr_opt.statics.holding_wrench`: ``w = -(m g; (R c) x m g) - external``.

        Parameters
        ----------
        q
            ``(dof,)`` or ``(N, dof)`` poses.
        external
            ``(m,)`` or ``(N, m)`` wrench the environment applies to the platform about its
            reference point, world frame [N, N m]; ``None``: none.

        Returns
        -------
        ndarray
            ``(m,)`` or ``(N, m)`` [N, N m]: pass it to ``allocate(robot, q, w)``.
        """
        return _st.holding_wrench(self, q, external)

    def cable_angles(self, x: ArrayLike) -> NDArray[np.float64]:
        """Cable angles (2) in ``[0, 2 pi)`` [rad] (2T only).

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].

        Returns
        -------
        ndarray
            ``(n,)`` or ``(N, n)`` [rad].
        """
        self._planar("cable_angles")
        return _kin.cable_angles(self.anchors, x)

    def forward_kinematics_lsq(self, lengths: ArrayLike, iterations: int = 8
                               ) -> tuple[NDArray[np.float64], NDArray[np.float64] | float]:
        """Least-squares position from all (noisy) lengths (2T); returns ``(x, rms residual)``.

        Parameters
        ----------
        lengths
            ``(n,)`` or ``(N, n)`` [m].
        iterations
            Gauss-Newton steps.

        Returns
        -------
        x : ndarray
            ``(2,)`` or ``(N, 2)`` [m].
        rms : float or ndarray
            Root-mean-square length residual [m].
        """
        self._planar("forward_kinematics_lsq (use forward_kinematics with q0)")
        return _kin.forward_kinematics_lsq(self.anchors, lengths, iterations)

    def inverse_jacobian(self, x: ArrayLike) -> NDArray[np.float64]:
        """Inverse velocity Jacobian ``M`` (6) of a 2T robot, ``L_dot = M x_dot``.

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].

        Returns
        -------
        ndarray
            ``(n, 2)`` or ``(N, n, 2)`` [-].
        """
        self._planar("inverse_jacobian (use jacobian)")
        return _kin.inverse_jacobian(self.anchors, x)

    def cable_rates(self, x: ArrayLike, x_dot: ArrayLike) -> NDArray[np.float64]:
        """Cable rates ``M x_dot`` (6) [m/s] of a 2T robot.

        Parameters
        ----------
        x, x_dot
            Positions [m] and velocities [m/s], ``(2,)`` or ``(N, 2)``.

        Returns
        -------
        ndarray
            ``(n,)`` or ``(N, n)`` [m/s].
        """
        self._planar("cable_rates (use jacobian)")
        return _kin.cable_rates(self.anchors, x, x_dot)

    def singularity_measure(self, x: ArrayLike, pairs: Pairs = None
                            ) -> NDArray[np.float64] | float:
        """``min |sin(theta_k - theta_j)|`` over the pairs (7) (2T; default: polygon edges).

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].
        pairs
            Cable pairs; see :func:`cddr_opt.kinematics.singularity_measure`.

        Returns
        -------
        float or ndarray
            In ``[0, 1]``.
        """
        self._planar("singularity_measure")
        return _kin.singularity_measure(self.anchors, x, pairs)

    def is_singular(self, x: ArrayLike, pairs: Pairs = None, tol: float = 1e-9
                    ) -> NDArray[np.bool_] | bool:
        """Whether :meth:`singularity_measure` is at most ``tol`` (2T).

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].
        pairs
            Cable pairs (default: polygon edges).
        tol
            Threshold [-].

        Returns
        -------
        bool or ndarray
            Per pose.
        """
        self._planar("is_singular")
        return _kin.is_singular(self.anchors, x, pairs, tol)

    # ------------------------------------------------------------------ statics (sec. 4)
    def null_space(self, x: ArrayLike) -> NDArray[np.float64]:
        """Orthonormal null-space basis of ``S`` (10) (2T).

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].

        Returns
        -------
        ndarray
            ``(n, n-2)`` or ``(N, n, n-2)``.
        """
        self._planar("null_space")
        return _st.null_space(self.anchors, x)

    def kernel_vector(self, x: ArrayLike) -> NDArray[np.float64]:
        """Kernel vector (12) of a 3-cable 2T robot.

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].

        Returns
        -------
        ndarray
            ``(3,)`` or ``(N, 3)``.
        """
        self._planar("kernel_vector")
        return _st.kernel_vector(self.anchors, x)

    def sector_basis(self, x: ArrayLike, sector: int
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the square's sector null-space basis ``(N, M)`` (15)-(18) (2T, 4 cables).

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].
        sector
            1-4 (Fig. 4).

        Returns
        -------
        tuple of ndarray
            The vectors ``N`` and ``M``.
        """
        self._planar("sector_basis")
        return _st.sector_basis(self.anchors, x, sector)

    def in_statics_workspace(self, x: ArrayLike, tol: float = 1e-9) -> NDArray[np.bool_] | bool:
        """Whether all planar forces are reachable with strictly positive tensions (11)-(18).

        For any motion pattern use :func:`cddr_opt.wrench_closure`, which agrees with this for
        2T.

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].
        tol
            Angular tolerance [rad] on the largest gap between pull directions.

        Returns
        -------
        bool or ndarray
            Per pose.
        """
        self._planar("in_statics_workspace (use cddr_opt.wrench_closure)")
        return _st.in_statics_workspace(self.anchors, x, tol)

    def contains(self, x: ArrayLike, margin: float = 0.0) -> NDArray[np.bool_] | bool:
        """Whether poses are strictly inside the convex hull of the anchors by ``margin`` [m].

        A pose within rounding (1e-12 of the robot's size) of an edge counts as on the edge, not
        inside, matching :meth:`in_statics_workspace` and :meth:`singularity_measure` there.
        2T only.

        Parameters
        ----------
        x
            ``(2,)`` or ``(N, 2)`` positions [m].
        margin
            Distance [m] from the boundary.

        Returns
        -------
        bool or ndarray
            Per pose.
        """
        from scipy.spatial import ConvexHull

        from .._validation import as_poses

        self._planar("contains")
        X, single = as_poses(x)
        if self.n_cables == 2:  # a segment has no interior
            inside = np.zeros(X.shape[0], dtype=bool)
            return bool(inside[0]) if single else inside
        eq = ConvexHull(self.anchors).equations
        size = float(np.max(np.linalg.norm(self.anchors - self.centroid, axis=1)))
        inside = np.all(X @ eq[:, :2].T + eq[:, 2] < -margin - 1e-12 * size, axis=1)
        return bool(inside[0]) if single else inside


def _rebuild(kwargs: dict[str, Any]) -> CableRobot:
    """Rebuild a pickled :class:`CableRobot` through its constructor."""
    return CableRobot(**kwargs)
