"""Input checks shared by every module (kept at the bottom of the dependency graph).

Every check raises a ``TypeError`` (not numbers) or ``ValueError`` (wrong shape, not finite,
degenerate) whose message names the offending argument and, where there is one, the anchor,
cable or pose (1-based cables and anchors, 0-based poses).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["as_anchors", "as_float_array", "as_poses", "as_vectors", "pose_array"]


def kernel_array(a: ArrayLike) -> NDArray[np.float64]:
    """Return ``a`` as a C-contiguous, writeable float64 array (copied only where needed).

    The one argument type of the compiled kernels: numba compiles a kernel once per
    combination of dtype, layout and read-only flag, so a read-only or strided input would
    cost another compilation (seconds to tens of seconds) where this costs a copy.
    """
    arr = np.ascontiguousarray(a, dtype=np.float64)
    return arr if arr.flags.writeable else arr.copy()


def as_float_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """``value`` as a float array; ``TypeError`` naming ``name`` if it is not numbers.

    Parameters
    ----------
    value
        Anything NumPy reads as an array of numbers (not a string).
    name
        The argument's name, used in the message.

    Returns
    -------
    ndarray
        A float64 array (a view of ``value`` when it already is one).

    Raises
    ------
    TypeError
        For strings, ragged sequences and other non-numbers.
    """
    return _as_float_array(value, name)


def pose_array(q: ArrayLike, dof: int, name: str = "q") -> tuple[NDArray[np.float64], bool]:
    """Poses as an ``(N, dof)`` float array and whether one pose ``(dof,)`` was given.

    Non-finite values are allowed here (batch functions report them per pose); the shape is
    checked.

    Parameters
    ----------
    q
        One pose ``(dof,)`` or a batch ``(N, dof)``.
    dof
        The pose width (the motion pattern's degrees of freedom).
    name
        The argument's name, used in the message.

    Returns
    -------
    poses : ndarray
        ``(N, dof)`` float64 (``N = 1`` for one pose).
    single : bool
        Whether ``q`` was one pose.

    Raises
    ------
    TypeError
        If ``q`` is not numbers.
    ValueError
        If ``q`` has the wrong width or number of dimensions.
    """
    arr = _as_float_array(q, name)
    if arr.ndim == 1 and arr.shape == (dof,):
        return arr[None, :], True
    if arr.ndim == 2 and arr.shape[1] == dof:
        return arr, False
    raise ValueError(f"{name} must have shape ({dof},) or (N, {dof}), got {arr.shape}")


def _as_float_array(value: ArrayLike, name: str) -> np.ndarray:
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be an array of numbers, got {type(value).__name__}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of numbers: {exc}") from None
    return arr


def as_anchors(anchors: ArrayLike) -> np.ndarray:
    """Validate an ``(n, 2)`` array of planar anchor points [m] and return a read-only copy.

    The paper's model: ``n >= 2`` distinct anchors, not all on one line when ``n >= 3``.

    Parameters
    ----------
    anchors
        ``(n, 2)`` anchor points [m] (or a ``CableRobot``-like object is *not* accepted here).

    Returns
    -------
    ndarray
        A read-only float64 copy.

    Raises
    ------
    TypeError
        If the anchors are not numbers.
    ValueError
        Wrong shape, fewer than 2, non-finite, coincident or collinear anchors.
    """
    arr = _as_float_array(anchors, "anchors")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"anchors must have shape (n, 2), got {arr.shape}")
    n = arr.shape[0]
    if n < 2:
        raise ValueError(f"a planar cable robot needs at least 2 cables, got {n}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ValueError(f"anchors must be finite; anchor {bad + 1} is {arr[bad].tolist()}")
    scale = max(float(np.max(np.abs(arr - arr.mean(axis=0)))), 1e-300)
    diff = np.linalg.norm(arr[:, None, :] - arr[None, :, :], axis=-1)
    iu, ju = np.triu_indices(n, k=1)
    close = diff[iu, ju] <= 1e-12 * scale
    if np.any(close):
        k = int(np.argmax(close))
        raise ValueError(
            f"anchors {iu[k] + 1} and {ju[k] + 1} coincide at {arr[iu[k]].tolist()}; "
            "every cable needs its own anchor"
        )
    if n >= 3:
        # Two anchors always lie on one line; the 2-cable robot is allowed (issue 2: n >= 2).
        centred = arr - arr.mean(axis=0)
        sv = np.linalg.svd(centred, compute_uv=False)
        if sv[1] <= 1e-9 * sv[0]:
            raise ValueError(
                f"all {n} anchors lie on one line: every cable pulls towards one side of it, "
                "so no pose can resist all planar forces with positive tensions, and the two "
                "mirror poses about the line have the same cable lengths"
            )
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def as_poses(x: ArrayLike, name: str = "x", dof: int = 2) -> tuple[np.ndarray, bool]:
    """Return finite poses as an ``(N, dof)`` float array and whether one pose was given.

    Parameters
    ----------
    x
        One pose ``(dof,)`` or a batch ``(N, dof)`` (default ``dof = 2``: planar points [m]).
    name
        The argument's name, used in the message.
    dof
        The pose width.

    Returns
    -------
    poses : ndarray
        ``(N, dof)`` float64.
    single : bool
        Whether ``x`` was one pose.

    Raises
    ------
    ValueError
        Wrong shape, or a non-finite pose (the message names the first one).
    """
    arr, single = pose_array(x, dof, name)
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.all(np.isfinite(arr), axis=1))[0, 0])
        where = "" if single else f" (pose {bad})"
        raise ValueError(f"{name} must be finite{where}: got {arr[bad].tolist()}")
    return arr, single


def as_vectors(v: ArrayLike, n_rows: int, width: int, name: str) -> np.ndarray:
    """Broadcast ``(width,)`` or ``(n_rows, width)`` input to ``(n_rows, width)``, finite.

    Parameters
    ----------
    v
        The vectors.
    n_rows, width
        The target shape.
    name
        The argument's name, used in the message.

    Returns
    -------
    ndarray
        ``(n_rows, width)`` float64 (possibly a read-only broadcast view).

    Raises
    ------
    ValueError
        Wrong shape or non-finite values.
    """
    arr = _as_float_array(v, name)
    if arr.ndim == 1:
        if arr.shape != (width,):
            raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {arr.shape}")
        arr = np.broadcast_to(arr, (n_rows, width))
    elif arr.ndim == 2:
        if arr.shape[1] != width or arr.shape[0] not in (1, n_rows):
            raise ValueError(
                f"{name} must have shape ({width},) or ({n_rows}, {width}), got {arr.shape}"
            )
        arr = np.broadcast_to(arr, (n_rows, width))
    else:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got NaN or infinity")
    return arr
