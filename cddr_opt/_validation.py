"""Input checks shared by every module (kept at the bottom of the dependency graph)."""

from __future__ import annotations

import numpy as np

__all__ = ["as_anchors", "as_poses", "as_vectors"]


def _as_float_array(value: object, name: str) -> np.ndarray:
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be an array of numbers, got {type(value).__name__}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of numbers: {exc}") from None
    return arr


def as_anchors(anchors: object) -> np.ndarray:
    """Validate an ``(n, 2)`` array of anchor points [m] and return a read-only copy."""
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


def as_poses(x: object, name: str = "x") -> tuple[np.ndarray, bool]:
    """Return poses as an ``(N, 2)`` float array and whether the input was a single pose."""
    arr = _as_float_array(x, name)
    if arr.ndim == 1:
        if arr.shape != (2,):
            raise ValueError(f"{name} must have shape (2,) or (N, 2), got {arr.shape}")
        single = True
        arr = arr[None, :]
    elif arr.ndim == 2:
        if arr.shape[1] != 2:
            raise ValueError(f"{name} must have shape (2,) or (N, 2), got {arr.shape}")
        single = False
    else:
        raise ValueError(f"{name} must have shape (2,) or (N, 2), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.all(np.isfinite(arr), axis=1))[0, 0])
        where = "" if single else f" (pose {bad})"
        raise ValueError(f"{name} must be finite{where}: got {arr[bad].tolist()}")
    return arr, single


def as_vectors(v: object, n_rows: int, width: int, name: str) -> np.ndarray:
    """Broadcast ``(width,)`` or ``(n_rows, width)`` input to ``(n_rows, width)``, finite."""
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
