"""The robot model: anchor points, presets, and model files."""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import kinematics as _kin
from . import statics as _st
from ._validation import as_anchors

__all__ = ["PAPER_SQUARE_SIDE", "PAPER_TRIANGLE_SIDE", "CableRobot"]

#: Side of the paper's triangle [m] (section 5).
PAPER_TRIANGLE_SIDE = 1.0
#: Side of the square with the triangle's area [m]; the paper rounds it to 0.6580.
PAPER_SQUARE_SIDE = 0.6580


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


def _toml_string(text: str) -> str:
    """A TOML basic string for ``text``: escape quotes, backslashes and control characters.

    (``json.dumps`` is not a TOML writer: it escapes characters outside the BMP as UTF-16
    surrogate pairs, which TOML rejects.)
    """
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


@dataclass(frozen=True, eq=False)
class CableRobot:
    """A planar cable-direct-driven robot: a point end-effector held by ``n`` cables.

    Parameters
    ----------
    anchors
        ``(n, 2)`` fixed anchor points ``A_i`` [m], in cable order. Any layout with ``n >= 2``
        distinct anchors not all on one line.
    name
        A label used in tables and plots.

    Examples
    --------
    >>> from cddr_opt import CableRobot
    >>> robot = CableRobot.regular(3, 1.0)
    >>> robot.cable_lengths([0.0, 0.0]).round(4)
    array([0.5774, 0.5774, 0.5774])
    """

    anchors: np.ndarray
    name: str = "robot"
    _meta: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "anchors", as_anchors(self.anchors))
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {type(self.name).__name__}")

    # ------------------------------------------------------------------ construction
    @classmethod
    def regular(cls, n: int, side: float, name: str | None = None) -> CableRobot:
        """Regular ``n``-gon of side ``side`` [m] (Figs. 1-2).

        Centroid at the origin, cable 1 at the bottom-left vertex, cable 2 at the bottom-right,
        numbered counterclockwise, so the edge ``A_1 A_2`` is horizontal at the bottom.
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
        """The paper's 3-cable robot: equilateral triangle with ``L_B = 1 m`` (section 5)."""
        return cls.regular(3, PAPER_TRIANGLE_SIDE, name="triangle")

    @classmethod
    def paper_square(cls) -> CableRobot:
        """The paper's 4-cable robot: the square of the triangle's area, ``L_B = 0.6580 m``."""
        return cls.regular(4, PAPER_SQUARE_SIDE, name="square")

    @classmethod
    def preset(cls, name: str) -> CableRobot:
        """A named preset: ``"triangle"`` or ``"square"`` (the paper's robots)."""
        presets = {"triangle": cls.paper_triangle, "square": cls.paper_square}
        if name not in presets:
            raise ValueError(f"unknown robot preset {name!r}; choose from {sorted(presets)}")
        return presets[name]()

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict:
        return {"name": self.name, "units": "m", "anchors": self.anchors.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> CableRobot:
        if not isinstance(data, dict):
            raise ValueError("a robot description must be a table/object with 'anchors'")
        if "anchors" not in data:
            raise ValueError("robot description has no 'anchors' entry (a list of [x, y] in m)")
        units = data.get("units", "m")
        if units != "m":
            raise ValueError(f"robot files use metres; got units = {units!r}")
        unknown = set(data) - {"name", "units", "anchors", "description"}
        if unknown:
            raise ValueError(f"unknown entries in robot description: {sorted(unknown)}")
        name = data.get("name", "robot")
        if not isinstance(name, str):
            raise ValueError(f"robot name must be a string, got {name!r}")
        return cls(data["anchors"], name=name)

    def save(self, path: str | Path) -> Path:
        """Write the model as TOML (``.toml``) or JSON (any other suffix)."""
        path = Path(path)
        if path.suffix.lower() == ".toml":
            rows = ",\n".join(f"  [{x!r}, {y!r}]" for x, y in self.anchors.tolist())
            text = (
                "# cddr-opt robot model: anchor points A_i [m], in cable order\n"
                f"name = {_toml_string(self.name)}\nunits = \"m\"\nanchors = [\n{rows},\n]\n"
            )
        else:
            text = json.dumps(self.to_dict(), indent=2) + "\n"
        path.write_text(text, encoding="utf-8")
        return path

    @classmethod
    def load(cls, path: str | Path) -> CableRobot:
        """Read a model written by :meth:`save` (TOML or JSON, chosen by the suffix).

        Every problem with the file (unreadable, not UTF-8, malformed, missing or bad entries,
        an invalid robot) is a ``ValueError`` whose message starts with the file's path.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ValueError(f"cannot read robot file {str(path)!r}: {exc.strerror}") from None
        except UnicodeDecodeError as exc:
            raise ValueError(f"robot file {str(path)!r} is not UTF-8 text: {exc}") from None
        try:
            if path.suffix.lower() == ".toml":
                if sys.version_info >= (3, 11):
                    import tomllib
                else:  # pragma: no cover - exercised on Python 3.10 only
                    import tomli as tomllib
                data = tomllib.loads(text)
            else:
                data = json.loads(text)
        except ValueError as exc:
            raise ValueError(f"robot file {str(path)!r} is not valid: {exc}") from None
        try:
            return cls.from_dict(data)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"robot file {str(path)!r}: {exc}") from None

    # ------------------------------------------------------------------ geometry
    @property
    def n_cables(self) -> int:
        return int(self.anchors.shape[0])

    @property
    def centroid(self) -> np.ndarray:
        """Centroid of the anchor polygon [m] (the paper's origin for regular polygons)."""
        return self.anchors.mean(axis=0)

    def __repr__(self) -> str:
        return f"CableRobot(name={self.name!r}, n_cables={self.n_cables})"

    # ------------------------------------------------------------------ kinematics (sec. 3)
    def cable_lengths(self, x):
        """Cable lengths (1) [m]; see :func:`cddr_opt.kinematics.cable_lengths`."""
        return _kin.cable_lengths(self.anchors, x)

    def cable_angles(self, x):
        """Cable angles (2) in ``[0, 2 pi)`` [rad]."""
        return _kin.cable_angles(self.anchors, x)

    def forward_kinematics(self, lengths, pair=(0, 1), tol=1e-6, return_residual=False):
        """Position from lengths by (3) and the check (1); see the kinematics module."""
        return _kin.forward_kinematics(self.anchors, lengths, pair, tol, return_residual)

    def forward_kinematics_lsq(self, lengths, iterations=8):
        """Least-squares position from all (noisy) lengths; returns ``(x, rms residual)``."""
        return _kin.forward_kinematics_lsq(self.anchors, lengths, iterations)

    def inverse_jacobian(self, x):
        """Inverse velocity Jacobian ``M`` (6), ``L_dot = M x_dot``."""
        return _kin.inverse_jacobian(self.anchors, x)

    def cable_rates(self, x, x_dot):
        """Cable rates ``M x_dot`` (6) [m/s]."""
        return _kin.cable_rates(self.anchors, x, x_dot)

    def forward_velocity(self, x, L_dot, method="pair", pair=(0, 1), tol=1e-9):
        """``x_dot`` from ``L_dot`` by a cable pair or the pseudoinverse; returns residual too."""
        return _kin.forward_velocity(self.anchors, x, L_dot, method, pair, tol)

    def singularity_measure(self, x, pairs=None):
        """``min |sin(theta_k - theta_j)|`` over the pairs (7) (default: polygon edges)."""
        return _kin.singularity_measure(self.anchors, x, pairs)

    def is_singular(self, x, pairs=None, tol=1e-9):
        return _kin.is_singular(self.anchors, x, pairs, tol)

    # ------------------------------------------------------------------ statics (sec. 4)
    def structure_matrix(self, x):
        """Structure matrix ``S = -M^T`` (9), ``(2, n)`` or ``(N, 2, n)``."""
        return _st.structure_matrix(self.anchors, x)

    def null_space(self, x):
        """Orthonormal null-space basis of ``S`` (10)."""
        return _st.null_space(self.anchors, x)

    def kernel_vector(self, x):
        """Kernel vector (12) of a 3-cable robot."""
        return _st.kernel_vector(self.anchors, x)

    def sector_basis(self, x, sector):
        """The square's sector null-space basis ``(N, M)`` (15)-(18)."""
        return _st.sector_basis(self.anchors, x, sector)

    def in_statics_workspace(self, x, tol=1e-9):
        """Whether all planar forces are reachable with strictly positive tensions (11)-(18)."""
        return _st.in_statics_workspace(self.anchors, x, tol)

    def contains(self, x, margin: float = 0.0):
        """Whether poses are strictly inside the convex hull of the anchors by ``margin`` [m].

        A pose within rounding (1e-12 of the robot's size) of an edge counts as on the edge, not
        inside, matching :meth:`in_statics_workspace` and :meth:`singularity_measure` there.
        """
        from scipy.spatial import ConvexHull

        from ._validation import as_poses

        X, single = as_poses(x)
        if self.n_cables == 2:  # a segment has no interior
            inside = np.zeros(X.shape[0], dtype=bool)
            return bool(inside[0]) if single else inside
        eq = ConvexHull(self.anchors).equations
        size = float(np.max(np.linalg.norm(self.anchors - self.centroid, axis=1)))
        inside = np.all(X @ eq[:, :2].T + eq[:, 2] < -margin - 1e-12 * size, axis=1)
        return bool(inside[0]) if single else inside
