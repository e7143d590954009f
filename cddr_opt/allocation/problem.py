"""The allocation problem: structure matrices, wrenches and tension bounds, validated once.

Every allocation method solves, for each pose ``p`` of a batch,

    find t  with  S_p t = w_p  (8)-(9)  and  t_min <= t <= t_max,

with ``S_p`` the ``(m, n)`` structure matrix of the pose (``m`` the wrench dimension, 1..6;
``m = 2`` for the paper's planar point robots) and ``w_p`` the wrench the cables apply [N] (or
[N, N m]). :func:`build_problem` turns what the user gave (a robot and poses, an anchor array
and poses, or raw structure matrices) into an :class:`AllocationProblem`:

* the geometry of each pose computed once (``S``, cable lengths);
* the bounds as one explicit :class:`Bounds` object, a shared ``(1, n)`` row or per-pose
  ``(N, n)`` rows, validated once;
* per-pose validity: in a batch, a pose with a zero-length cable, a NaN or infinite value or
  ``t_min > t_max`` is marked invalid (status ``invalid input``) and the rest is solved; a
  single pose raises the error instead;
* the scale normalisation, once: ``S t = w`` with bounds is homogeneous in ``(w, t_min,
  t_max)``, so a pose whose force scale is far from 1 N is solved as its unit-scale twin
  (:meth:`AllocationProblem.unit`), divided by a power of two (exact, so the answer scales back
  without rounding). Methods and kernels therefore only ever see force scales in
  :data:`UNIT_RANGE`.

What one pose costs here
------------------------
A single pose through the general path of :func:`~cddr_opt.allocate` (every call but
``"qp"``/``"lp"`` with default options on a robot) is a batch of one through the same code,
so its cost is mostly NumPy calls on one-row arrays. What does not depend on the pose is
remembered, each cache keyed so that it cannot serve stale data:

* valid shared bounds (:func:`make_bounds`) by their values: scalars by value and sign
  (``-0.0`` is not ``0.0``), ``(n,)``/``(1, n)`` rows by their bytes and shape, so a robot's
  limits, another robot's, and an array changed in place after a call are each their own
  entry; the stored rows are private read-only copies (never the caller's array; their views
  cannot be made writeable, so no caller's write reaches another call), invalid bounds are
  never stored, at most 256 entries. A remembered :class:`Bounds` keeps its derived values
  (the compiled check's rows, :attr:`Bounds.bounded_above`, :meth:`Bounds.first_row_scale`,
  one pose's :meth:`Bounds.scaled` per factor);
* :func:`~cddr_opt.geometry.geometry_scale` by the bytes of the anchors and attachments;
* the default fields of the ``qp``/``lp``/``linf`` options by ``(value, N, n)`` and the
  polygon's pairs of constraint lines per ``m`` (in their method modules).

A single pose's masks are read as Python booleans (``valid[0]``, the wrench's finiteness
from its list) instead of reductions. No compiled code changed (no compile time added).

What a call costs, per method and robot, next to one ``daqp.solve``: the table of
``benchmarks/README.md`` generated from ``benchmarks/results/latency_general.json``
(``python benchmarks/bench_latency.py --general``). Measured when these caches were added
(old and new code in alternating runs; every answer bit-identical on random single poses and
batches of every method): :func:`build_problem` of one pose went from 70-80 to 17-20 us, and
a call of ``"lp"``/``"linf"``/``"margin"`` from about 160-170 to 75-95 us on the square. What
is left is the method's own work (the compiled kernels' Python wrappers; NumPy linear algebra
for ``pinv``, ``closed-form``, ``polygon``, ``puncture``; qpsolvers for per-pose backends),
the verification and the dispatch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import _as_float_array as _float_array
from .._validation import as_anchors, pose_array
from ..geometry import GEOMETRY_RTOL, anchor_geometry, geometry_scale, pose_geometry
from ..kinematics import SingularPoseError
from ..models.robot import CableRobot

__all__ = [
    "CHUNK",
    "MAX_DOF",
    "UNIT_RANGE",
    "AllocationProblem",
    "Bounds",
    "RobotLike",
    "build_problem",
    "force_scale",
]

#: Poses per block in the 2T geometry and the output checks of a batch.
CHUNK = 8192
#: The largest wrench dimension (a spatial rigid body).
MAX_DOF = 6
#: Force scales [N] outside this range are solved normalised to unit scale.
UNIT_RANGE = (1e-3, 1e3)

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
#: A robot model, its anchors ``(n, 2)`` [m], or (with no poses) structure matrices.
RobotLike = CableRobot | ArrayLike


def _all(v: BoolArray) -> bool:
    """``bool(v.all())`` of a 1-D mask; one pose's without the reduction (~1.3 us)."""
    return bool(v[0]) if v.shape[0] == 1 else bool(v.all())


def _readonly(a: np.ndarray) -> np.ndarray:
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


def _frozen(a: np.ndarray) -> np.ndarray:
    """Return a read-only view of a private read-only float64 copy of ``a``.

    For the bounds :func:`make_bounds` remembers and shares between calls: no caller can make
    the view writeable again (``setflags(write=True)`` raises, its base is read-only), so no
    caller's write reaches another call.
    """
    own = np.array(a, dtype=np.float64, order="C")
    own.flags.writeable = False
    return own.view()


@dataclass(frozen=True, eq=False)
class Bounds:
    """Tension bounds [N]: one shared row ``(1, n)`` or one row per pose ``(N, n)``.

    Attributes
    ----------
    lo, hi : ndarray ``(B, n)``
        ``t_min`` and ``t_max`` [N] (read-only), ``B = 1`` (shared by every pose) or ``N``;
        ``hi`` may be ``inf``.
    """

    lo: FloatArray
    hi: FloatArray

    @property
    def shared(self) -> bool:
        """Whether one row serves every pose."""
        return int(self.lo.shape[0]) == 1

    @property
    def n_cables(self) -> int:
        """Number of cables ``n``."""
        return int(self.lo.shape[1])

    def full(self, N: int) -> tuple[FloatArray, FloatArray]:
        """``(t_min, t_max)`` as ``(N, n)`` arrays (read-only broadcast views when shared).

        The rows themselves when they already have ``N`` rows (a single pose, or per-pose
        bounds); the broadcast views of a shared row are made once per ``N`` (``np.broadcast_to``
        costs ~8 us, and methods read the bounds several times a call).
        """
        lo = self.lo
        if lo.shape[0] == N or lo.shape[0] != 1:
            return lo, self.hi
        cache = self.__dict__.get("_full")
        if cache is None or cache[0] != N:
            n = lo.shape[1]
            cache = (N, np.broadcast_to(lo, (N, n)), np.broadcast_to(self.hi, (N, n)))
            object.__setattr__(self, "_full", cache)  # a cache of derived views, not a field
        return cache[1], cache[2]

    def _c_rows(self) -> tuple[FloatArray, FloatArray]:
        """``(lo, hi)`` as C-contiguous writeable float64 copies, the compiled kernels' one type.

        Made once per :class:`Bounds` (the rows are read-only, and a read-only array is another
        compiled type). Private: only the compiled output check reads them (it never writes);
        remembered bounds are shared between calls.
        """
        rows = self.__dict__.get("_kernel_rows")
        if rows is None:
            rows = (np.array(self.lo, dtype=np.float64, order="C"),
                    np.array(self.hi, dtype=np.float64, order="C"))
            object.__setattr__(self, "_kernel_rows", rows)  # a cache, not a field
        return rows

    def first_row_scale(self) -> float:
        """``max(largest finite t_max, largest t_min, 0)`` [N] of the first row, remembered.

        The bounds' part of a single pose's force scale (:func:`force_scale`), made once per
        :class:`Bounds` (shared bounds are remembered across calls by :func:`make_bounds`).
        """
        sc = self.__dict__.get("_first_row_scale")
        if sc is None:
            sc = max(max((v for v in self.hi[0].tolist() if math.isfinite(v)), default=0.0),
                     max(self.lo[0].tolist(), default=0.0), 0.0)
            object.__setattr__(self, "_first_row_scale", sc)  # a cache, not a field
        return sc

    def take(self, idx: NDArray[np.bool_] | NDArray[np.intp]) -> Bounds:
        """Return the bounds of the poses ``idx`` (a boolean mask or indices); shared rows stay."""
        if self.shared:
            return self
        return Bounds(_readonly(self.lo[idx]), _readonly(self.hi[idx]))

    def scaled(self, s: FloatArray) -> Bounds:
        """Return the bounds divided by ``s`` ``(N,)`` (one factor per pose): per-pose rows.

        One pose's scaled bounds are remembered per factor (with its sign) on a shared row:
        a robot's limits outside the unit range are scaled once, not on every call.
        """
        col = np.asarray(s, dtype=float)[:, None]
        if col.shape[0] == 1 and self.lo.shape[0] == 1:
            v = float(col[0, 0])
            key = (v, math.copysign(1.0, v))
            hit = self.__dict__.get("_scaled")
            if hit is not None and hit[0] == key:
                return hit[1]
            # remembered (and so shared between calls, as self may be): frozen as make_bounds'
            out = Bounds(_frozen(self.lo / col), _frozen(self.hi / col))
            object.__setattr__(self, "_scaled", (key, out))  # a cache, not a field
            return out
        lo, hi = self.full(col.shape[0])
        return Bounds(_readonly(lo / col), _readonly(hi / col))

    @property
    def bounded_above(self) -> bool:
        """Whether every ``t_max`` is finite (found once per :class:`Bounds`)."""
        b = self.__dict__.get("_bounded_above")
        if b is None:
            b = bool(np.all(np.isfinite(self.hi)))
            object.__setattr__(self, "_bounded_above", b)  # a cache, not a field
        return b


@dataclass(frozen=True, eq=False)
class AllocationProblem:
    """A batch of allocation problems with their geometry computed once.

    Attributes
    ----------
    S : ndarray ``(N, m, n)``
        Structure matrices (9), C-contiguous: column ``i`` is the wrench of a unit tension in
        cable ``i`` (NaN columns on invalid poses).
    force : ndarray ``(N, m)``
        Wrench ``w`` in ``S t = w`` [N] (for ``m = 2`` the paper's force ``f``).
    bounds : Bounds
        The tension bounds [N], shared or per pose.
    valid : ndarray ``(N,)`` of bool
        False for poses with invalid input (they get status ``invalid input``).
    single : bool
        Whether the user passed one pose (results are then unbatched).
    x : ndarray ``(N, dof)`` or None
        Poses (None for raw structure matrices).
    lengths : ndarray ``(N, n)`` or None
        Cable lengths (1) [m] (None for raw structure matrices).
    anchors : ndarray or None
        The robot's frame anchors [m] (None for raw structure matrices).
    scale : ndarray ``(N,)`` or None
        Powers of two that bring each pose to unit force scale (1 where it already is); None
        when every pose is already at unit scale.
    """

    S: FloatArray
    force: FloatArray
    bounds: Bounds
    valid: BoolArray
    single: bool = False
    x: FloatArray | None = None
    lengths: FloatArray | None = None
    anchors: FloatArray | None = None
    scale: FloatArray | None = None

    @property
    def n_poses(self) -> int:
        """Number of poses ``N``."""
        return int(self.S.shape[0])

    @property
    def dof(self) -> int:
        """Wrench dimension ``m`` (rows of ``S``)."""
        return int(self.S.shape[1])

    @property
    def n_cables(self) -> int:
        """Number of cables ``n``."""
        return int(self.S.shape[2])

    @property
    def wrench(self) -> FloatArray:
        """The required wrench ``w`` ``(N, m)`` (the same array as :attr:`force`)."""
        return self.force

    @property
    def t_min(self) -> FloatArray:
        """Lower bounds ``(N, n)`` [N] (a read-only broadcast view when shared)."""
        return self.bounds.full(self.S.shape[0])[0]

    @property
    def t_max(self) -> FloatArray:
        """Upper bounds ``(N, n)`` [N]; may be ``inf``."""
        return self.bounds.full(self.S.shape[0])[1]

    @property
    def bounded_above(self) -> bool:
        """Whether every ``t_max`` is finite."""
        return self.bounds.bounded_above

    @property
    def all_valid(self) -> bool:
        """Whether every pose has valid input."""
        return _all(self.valid)

    def subset(self, mask: ArrayLike) -> AllocationProblem:
        """Return the sub-batch selected by a boolean mask or an index array (never single)."""
        mask = np.asarray(mask)
        if mask.dtype != np.bool_:
            mask = mask.astype(np.intp)
        sc = None if self.scale is None else self.scale[mask]
        if sc is not None and np.all(sc == 1.0):
            sc = None
        return AllocationProblem(
            np.ascontiguousarray(self.S[mask]), self.force[mask], self.bounds.take(mask),
            self.valid[mask], False,
            None if self.x is None else self.x[mask],
            None if self.lengths is None else self.lengths[mask], self.anchors, sc,
        )

    def unit(self) -> AllocationProblem:
        """Return the problem at unit force scale: ``w / s`` and bounds ``/ s`` per pose.

        The scaling is exact (``s`` is a power of two); ``self`` is returned when every pose is
        already at unit scale.
        """
        if self.scale is None:
            return self
        s = self.scale
        return AllocationProblem(self.S, _readonly(self.force / s[:, None]),
                                 self.bounds.scaled(s), self.valid, self.single, self.x,
                                 self.lengths, self.anchors, None)


# ---------------------------------------------------------------------------- scale
def force_scale(force: ArrayLike, t_min: ArrayLike, t_max: ArrayLike) -> FloatArray:
    """``max(|w|_inf, largest finite t_max, largest t_min)`` per pose [N], shape ``(N,)``.

    Bounds may be ``(1, n)`` (shared: reduced once) or ``(N, n)``.
    """
    F = np.asarray(force, dtype=float)
    lo = np.asarray(t_min, dtype=float)
    hi = np.asarray(t_max, dtype=float)
    bound = np.maximum(np.where(np.isfinite(hi), hi, 0.0).max(axis=1, initial=0.0),
                       lo.max(axis=1, initial=0.0))
    fa = np.abs(F).max(axis=1, initial=0.0) if F.shape[1] else np.zeros(F.shape[0])
    return np.maximum(fa, bound)


def _unit_scale(force: FloatArray, bounds: Bounds, valid: BoolArray) -> FloatArray | None:
    """Return powers of two ``s`` ``(N,)`` bringing every pose's scale into the unit range.

    ``force_scale / s`` lies in :data:`UNIT_RANGE` for the poses outside it (``s = 1``
    elsewhere); None when no pose needs it.
    """
    N = force.shape[0]
    if N == 0:
        return None
    if N == 1:  # one pose: the same maxima in Python floats (max is exact), no ufunc calls
        if not valid[0]:
            return None
        sc = max(max(map(abs, force[0].tolist()), default=0.0), bounds.first_row_scale())
        if sc == 0.0 or UNIT_RANGE[0] <= sc <= UNIT_RANGE[1]:
            return None
        return np.array([math.ldexp(1.0, math.frexp(sc)[1])])
    with np.errstate(invalid="ignore"):
        sc = force_scale(force, bounds.lo, bounds.hi)
        odd = (sc > 0) & ((sc < UNIT_RANGE[0]) | (sc > UNIT_RANGE[1])) & valid
    if not odd.any():
        return None
    s = np.ones(force.shape[0])
    _, e = np.frexp(sc[odd])
    s[odd] = np.ldexp(1.0, e)  # s in (sc, 2 sc]: sc / s in (1/2, 1]
    return s


# ---------------------------------------------------------------------------- bounds
_SCALARS = (float, int)
#: Valid shared bounds by value (:func:`make_bounds`), at most :data:`_BOUNDS_SIZE`.
_BOUNDS: dict[tuple, Bounds] = {}
_BOUNDS_SIZE = 256


def _all_true(N: int) -> BoolArray:
    """Return ``np.ones(N, dtype=bool)`` (a quarter of its cost: no ``copyto`` round trip)."""
    out = np.empty(N, dtype=bool)
    out.fill(True)
    return out


def _remember(key: tuple, bounds: Bounds) -> Bounds:
    """Store valid shared bounds under the key of their values and return them."""
    if len(_BOUNDS) >= _BOUNDS_SIZE:
        _BOUNDS.clear()
    _BOUNDS[key] = bounds
    return bounds


def _bound_array(value: ArrayLike, name: str) -> np.ndarray:
    """Return a bound as a float64 array of its own shape (TypeError for non-numbers)."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a number or an array of numbers")
    try:
        return np.asarray(value, dtype=float)
    except OverflowError:
        raise ValueError(f"{name} is too large for a float64 [N]") from None
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number or an array of numbers") from None


def _is_row(arr: np.ndarray, n: int) -> bool:
    """Whether a bound array is one shared row: a scalar, ``(n,)`` or ``(1, n)``."""
    return arr.ndim == 0 or arr.shape == (n,) or arr.shape == (1, n)


def _bound_base(value: ArrayLike, N: int, n: int, name: str) -> np.ndarray:
    """Return a bound as given, reshaped to its base ``(1, n)`` or ``(N, n)``.

    A scalar, ``(n,)`` or ``(1, n)`` bound becomes one shared ``(1, n)`` row.
    """
    arr = _bound_array(value, name)
    if _is_row(arr, n):
        return np.broadcast_to(arr, (1, n))
    if arr.shape == (N, n):
        return arr
    raise ValueError(f"{name} must be a scalar, shape ({n},) or ({N}, {n}); got {arr.shape}")


def _bound_errors(base: np.ndarray, name: str, allow_inf: bool) -> tuple[BoolArray, list[str]]:
    """Rows of ``base`` with an invalid value, and the message of the first kind found."""
    nan = np.isnan(base)
    bad_inf = base == -np.inf if allow_inf else np.isinf(base)
    neg = base < 0
    rows = (nan | bad_inf | neg).any(axis=1)
    msgs = []
    if nan.any():
        msgs.append(f"{name} contains NaN")
    elif bad_inf.any():
        msgs.append(f"{name} cannot be -inf" if allow_inf else f"{name} must be finite")
    elif neg.any():
        msgs.append(f"{name} must be non-negative: cables can only pull "
                    f"(got {base[neg].min():g})")
    return rows, msgs


def _as_bounds(value: ArrayLike, N: int, n: int, name: str, allow_inf: bool) -> np.ndarray:
    """Return a validated bound as the documented ``(N, n)`` (read-only broadcast) view.

    Raises ValueError on NaN, ``-inf`` (or any infinity when ``allow_inf`` is False) and
    negative values.
    """
    base = _bound_base(value, N, n, name)
    _, msgs = _bound_errors(base, name, allow_inf)
    if msgs:
        raise ValueError(msgs[0])
    return np.broadcast_to(base, (N, n))


def make_bounds(
    t_min: ArrayLike, t_max: ArrayLike, N: int, n: int, per_pose: bool
) -> tuple[Bounds, BoolArray]:
    """Return validated :class:`Bounds` and the per-pose validity of their rows.

    A shared row with an invalid value always raises (it is not one pose's fault); per-pose
    rows raise only when ``per_pose`` is False (a single pose), else their poses are marked.
    """
    key: tuple | None = None
    if type(t_min) in _SCALARS and type(t_max) in _SCALARS:  # two valid numbers: two rows
        try:
            lo_v, hi_v = float(t_min), float(t_max)  # type: ignore[arg-type]
        except OverflowError:
            lo_v = hi_v = math.nan  # an int too large: _bound_array below raises its message
        if math.isfinite(lo_v) and 0.0 <= lo_v <= hi_v:
            key = (n, lo_v, math.copysign(1.0, lo_v), hi_v, math.copysign(1.0, hi_v))
            cached = _BOUNDS.get(key)
            if cached is None:
                cached = _remember(key, Bounds(_frozen(np.full((1, n), lo_v)),
                                               _frozen(np.full((1, n), hi_v))))
            return cached, _all_true(N)
    lo_a = _bound_array(t_min, "t_min")
    if _is_row(lo_a, n):  # one shared row each: remembered by their values
        hi_a = _bound_array(t_max, "t_max")
        if _is_row(hi_a, n):
            key = (n, lo_a.shape, lo_a.tobytes(), hi_a.shape, hi_a.tobytes())
            cached = _BOUNDS.get(key)
            if cached is not None:
                return cached, _all_true(N)
        t_max = hi_a
    lo = _bound_base(lo_a, N, n, "t_min")
    hi = _bound_base(t_max, N, n, "t_max")
    with np.errstate(invalid="ignore"):  # NaN compares False: the detailed checks below
        clean = bool(np.isfinite(lo).all() and (lo >= 0).all() and (hi >= lo).all())
    if clean:  # every value valid (the common case): three reductions, no messages
        if lo.shape[0] != hi.shape[0]:
            lo, hi = (np.ascontiguousarray(np.broadcast_to(b, (N, n))) for b in (lo, hi))
        if key is not None:  # two shared rows: copies of the values (the caller's may change)
            return (_remember(key, Bounds(_frozen(lo), _frozen(hi))),
                    _all_true(N))
        return (Bounds(_readonly(np.ascontiguousarray(lo)), _readonly(np.ascontiguousarray(hi))),
                _all_true(N))
    bad_lo, msg_lo = _bound_errors(lo, "t_min", allow_inf=False)
    bad_hi, msg_hi = _bound_errors(hi, "t_max", allow_inf=True)
    with np.errstate(invalid="ignore"):
        cross = lo > hi
    msg_cross = []
    if cross.any():
        p, i = np.argwhere(cross)[0]
        lo_b, hi_b = np.broadcast_arrays(lo, hi)
        msg_cross = [f"t_min > t_max for cable {i + 1}: {lo_b[p, i]:g} N > {hi_b[p, i]:g} N"]
    valid = _all_true(N)
    for bad, msgs in ((bad_lo, msg_lo), (bad_hi, msg_hi), (cross.any(axis=1), msg_cross)):
        if not msgs:
            continue
        if bad.shape[0] == 1 or not per_pose:  # a shared row, or a single pose: raise
            raise ValueError(msgs[0])
        valid &= ~bad
    if lo.shape[0] == hi.shape[0]:
        lo_r, hi_r = np.ascontiguousarray(lo), np.ascontiguousarray(hi)
    else:  # one shared, one per pose: both per pose
        lo_r, hi_r = (np.ascontiguousarray(np.broadcast_to(b, (N, n))) for b in (lo, hi))
    return Bounds(_readonly(lo_r), _readonly(hi_r)), valid


# ---------------------------------------------------------------------------- geometry
def _as_structure(S: ArrayLike) -> tuple[FloatArray, bool]:
    """Raw structure matrices ``(m, n)`` or ``(N, m, n)`` as a contiguous ``(N, m, n)``."""
    arr = _float_array(S, "S")
    single = arr.ndim == 2
    if single:
        arr = arr[None]
    if arr.ndim != 3:
        raise ValueError(f"S must have shape (m, n) or (N, m, n), got {arr.shape}")
    m, n = arr.shape[1:]
    if not 1 <= m <= MAX_DOF:
        raise ValueError(f"S must have m = 1..{MAX_DOF} rows (the wrench dimension), got {m}")
    if n < 1:
        raise ValueError("S must have at least one column (one cable)")
    return np.ascontiguousarray(arr), single


def _as_wrench(force: ArrayLike, N: int, m: int, name: str = "force") -> FloatArray:
    F = _float_array(force, name)
    if F.shape == (m,) or F.shape == (1, m):
        F = F.reshape(1, m)
        return F if N == 1 else np.broadcast_to(F, (N, m))
    if F.shape == (N, m):
        return F
    raise ValueError(f"{name} must have shape ({m},) or ({N}, {m}), got {F.shape}")


def _robot_geometry(
    robot: CableRobot, q: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray, bool, float]:
    """Return ``(X, S, lengths, valid, single, tiny)`` of a robot of any motion pattern.

    From the one geometry (:func:`cddr_opt.geometry.pose_geometry`); ``tiny`` is its
    zero-length tolerance. Planar point poses are read as ``x`` (the paper's API and its
    messages).
    """
    single = None
    if robot.motion == "2T":
        q, single = pose_array(q, 2, "x")  # non-finite poses: the geometry marks them
    g = pose_geometry(robot, q)
    tiny = GEOMETRY_RTOL * geometry_scale(robot) if not _all(g.valid) else 0.0
    return (g.q, np.ascontiguousarray(g.S), g.lengths, np.asarray(g.valid, dtype=bool),
            bool(g.single) if single is None else single, tiny)


def build_problem(
    robot: RobotLike,
    x: ArrayLike | None,
    force: ArrayLike,
    t_min: ArrayLike = 0.0,
    t_max: ArrayLike = np.inf,
    *,
    invalid: str = "raise",
) -> AllocationProblem:
    """Validate the inputs and compute each pose's geometry once (lengths, ``S``).

    Parameters
    ----------
    robot : CableRobot, ndarray
        A robot of any motion pattern, an ``(n, 2)`` anchor array (planar point robot), or --
        with ``x=None`` -- raw structure matrices ``S`` ``(m, n)`` or ``(N, m, n)``.
    x : array_like or None
        Poses ``(dof,)`` or ``(N, dof)`` [m, rad]; None with raw ``S``.
    force : array_like
        Wrench ``w`` ``(m,)`` or ``(N, m)`` [N, N m].
    t_min, t_max : float or array_like
        Bounds [N]: scalars, ``(n,)`` or ``(N, n)``; ``t_max`` may be ``inf``.
    invalid : {"raise", "mark"}
        What a batch does with a pose whose input is invalid (a cable of zero length, a
        non-finite value, ``t_min > t_max``): raise (the default, as for a single pose), or
        mark it in :attr:`AllocationProblem.valid` (what :func:`allocate` does). A single
        pose always raises.

    Returns
    -------
    AllocationProblem

    Raises
    ------
    SingularPoseError
        A pose on an anchor (a single pose, or ``invalid="raise"``).
    ValueError, TypeError
        Wrong shapes or types, NaN values, negative bounds or ``t_min > t_max``.
    """
    if invalid not in ("raise", "mark"):
        raise ValueError(f"invalid must be 'raise' or 'mark', got {invalid!r}")
    anchors = None
    geom_msg, singular = None, False
    if x is None:
        if isinstance(robot, CableRobot):
            raise TypeError("a robot needs poses q; pass q=None only with structure matrices S")
        S, single = _as_structure(robot)
        X = L = None
        valid = cast(BoolArray, np.isfinite(S).all(axis=(1, 2)))
        if not _all(valid):
            geom_msg = f"S must be finite (pose {int(np.argmin(valid))} has NaN or infinity)"
    else:
        if isinstance(robot, CableRobot):
            X, S, L, valid, single, tiny = _robot_geometry(robot, x)
            anchors = robot.anchors
        else:  # an anchor array: the paper's planar point robot
            anchors = as_anchors(robot)
            X, single = pose_array(x, 2, "x")
            L, S, valid = anchor_geometry(anchors, X)
            tiny = GEOMETRY_RTOL * (float(np.max(np.abs(anchors))) or 1.0)
        if not _all(valid):
            p = int(np.argmin(valid))
            if np.isfinite(X[p]).all():
                i = int(np.argmax(L[p] <= tiny))
                if X.shape[1] == 2 and anchors.shape[1] == 2:
                    geom_msg = (f"pose {X[p].tolist()} is at anchor {i + 1}: cable {i + 1} has "
                                "no direction")
                else:
                    geom_msg = (f"pose {X[p].tolist()} puts cable {i + 1} at zero length: it "
                                "has no direction")
                singular = True
            else:
                where = "" if single else f" (pose {p})"
                name = "x" if X.shape[1] == 2 else "q"
                geom_msg = f"{name} must be finite{where}: got {X[p].tolist()}"
    N, m, n = S.shape
    per_pose = invalid == "mark" and not single
    F = _as_wrench(force, N, m)
    if N == 1:  # one pose: a non-finite wrench raises below, no per-pose mask needed
        fin_all = all(map(math.isfinite, F[0].tolist()))
    else:
        fin = np.isfinite(F).all(axis=1) if N else np.ones(0, dtype=bool)
        fin_all = bool(fin.all())
    if geom_msg is not None and not per_pose:
        if singular:
            raise SingularPoseError(geom_msg)
        raise ValueError(geom_msg)
    if not fin_all:
        if not per_pose or N == 1 or F.strides[0] == 0:  # a shared wrench: not one pose's fault
            raise ValueError("force must be finite, got NaN or infinity")
        valid = valid & fin
    bounds, bvalid = make_bounds(t_min, t_max, N, n, per_pose)
    valid = valid & bvalid
    F = _readonly(F)
    scale = _unit_scale(F, bounds, valid)
    return AllocationProblem(S, F, bounds, valid, single, X, L, anchors, scale)
