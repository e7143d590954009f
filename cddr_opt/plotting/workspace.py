"""Figures of workspace analyses: metric maps and available force sets (they only read results).

Figures are built with :class:`matplotlib.figure.Figure` (no pyplot state, no GUI backend), so
they work in scripts, tests and the CLI alike; pass ``ax=`` to draw into your own axes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from ..workspace import METRICS, AvailableForces, WorkspaceGrid, as_force_set

__all__ = ["draw_robot", "plot_available_forces", "plot_workspace_map", "save_figure"]

_CMAPS = {"capacity_margin": "RdBu", "tension_factor": "viridis",
          "condition_number": "magma_r", "singularity": "cividis"}


def _axes(ax, figsize=(5.6, 4.8)):
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def draw_robot(ax, anchors: np.ndarray, labels: bool = True) -> None:
    """Draw the base polygon (convex hull of the anchors) and the anchors ``A_i`` [m]."""
    from ..workspace import _convex_hull

    A = np.asarray(anchors, dtype=float)
    hull = _convex_hull(A)
    if hull.shape[0] >= 3:
        ax.add_patch(Polygon(hull, closed=True, fill=False, ec="k", lw=1.2, label="base polygon"))
    ax.plot(A[:, 0], A[:, 1], "ks", ms=6, label="anchors")
    if labels:
        c = A.mean(axis=0)
        for i, a in enumerate(A):
            d = a - c
            d = d / (np.linalg.norm(d) or 1.0)
            ax.annotate(f"$A_{{{i + 1}}}$", a, xytext=10 * d, textcoords="offset points",
                        ha="center", va="center", fontsize=9)


def plot_workspace_map(grid: WorkspaceGrid, metric: str, ax=None, title: str | None = None,
                       clip: float | None = None):
    """Colour map of one grid metric with a labelled colour bar, the anchors and the base polygon.

    Boolean metrics (``"statics"``, ``"feasible"``) use two colours with a yes/no colour bar; the
    capacity margin a diverging map centred on 0 N (``+inf``, the whole-plane available set, is
    drawn at the top colour); poses on anchors are left blank.

    Parameters
    ----------
    grid
        A :class:`~cddr_opt.workspace.WorkspaceGrid`.
    metric
        One of its computed metrics.
    ax
        Axes to draw into (default: a new figure).
    title
        Axes title (default: the metric's label, robot and settings).
    clip
        Upper limit of the colour scale (values above it get the top colour).

    Returns
    -------
    matplotlib.figure.Figure
    """
    label, unit, _ = METRICS[metric]
    data = np.ma.masked_array(np.asarray(grid[metric], dtype=float), mask=~grid.valid)
    fig, ax = _axes(ax)
    extend = "neither"
    if metric in ("statics", "feasible"):
        cmap = ListedColormap(["#d9d9d9", "#2b8cbe"])
        norm = BoundaryNorm([-0.5, 0.5, 1.5], 2)
        mesh = ax.pcolormesh(grid.xs, grid.ys, data, cmap=cmap, norm=norm, shading="nearest")
        cb = fig.colorbar(mesh, ax=ax, ticks=[0, 1])
        cb.ax.set_yticklabels(["no", "yes"])
    else:
        finite = data[np.isfinite(data.filled(np.nan))]
        lo = float(finite.min()) if finite.size else 0.0
        hi = float(finite.max()) if finite.size else 1.0
        if clip is not None:
            hi = min(hi, float(clip))
        has_inf = bool(np.any(np.isposinf(data.filled(0.0))))
        if has_inf and metric == "capacity_margin":  # +inf (any force) gets the top colour
            hi = max(hi, abs(lo), 1e-12)
        if has_inf or (clip is not None and finite.size and finite.max() > clip):
            extend = "max"
        shown = np.ma.masked_invalid(np.ma.where(np.isposinf(data), hi, data))
        if metric == "capacity_margin":
            a = max(abs(lo), abs(hi), 1e-12)
            vmin, vmax = (-a if lo >= 0 else lo), (a if hi <= 0 else hi)
            norm = TwoSlopeNorm(0.0, vmin, vmax)
        elif metric == "condition_number":
            from matplotlib.colors import LogNorm

            norm = LogNorm(1.0, max(hi, 1.0 + 1e-9))
        else:
            norm = None
            shown = np.ma.clip(shown, lo, hi)
        mesh = ax.pcolormesh(grid.xs, grid.ys, shown, cmap=_CMAPS.get(metric, "viridis"),
                             norm=norm, shading="nearest",
                             **({} if norm is not None else {"vmin": lo, "vmax": hi}))
        cb = fig.colorbar(mesh, ax=ax, extend=extend)
        if metric == "capacity_margin":
            cb.set_ticks(np.unique(np.r_[np.linspace(vmin, 0.0, 3), np.linspace(0.0, vmax, 4)]))
            if finite.size and lo < 0 < hi:
                ax.contour(grid.xs, grid.ys, data.filled(np.nan), levels=[0.0], colors="k",
                           linewidths=0.8, linestyles="--")
        if has_inf:
            unit = f"{unit}; top colour: +inf" if unit else "top colour: +inf"
    cb.set_label(f"{label} [{unit}]" if unit else label)
    draw_robot(ax, grid.anchors)
    # leave room around the grid for the anchor labels (a top anchor's label met the title)
    span = max(np.ptp(grid.xs), np.ptp(grid.ys))
    pad = 0.08 * span
    ax.set_xlim(grid.xs.min() - pad, grid.xs.max() + pad)
    ax.set_ylim(grid.ys.min() - pad, grid.ys.max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title is None:
        title = f"{grid.robot_name}: {label}"
        if METRICS[metric][2] and grid.force_set is not None:
            title += f"\n{grid.force_set.describe()}, {_bounds_text(grid)}"
    ax.set_title(title, fontsize=10)
    return fig


def _bounds_text(grid: WorkspaceGrid) -> str:
    lo, hi = np.unique(grid.t_min), np.unique(grid.t_max)
    lo_s = f"{lo[0]:g}" if lo.size == 1 else "per cable"
    hi_s = (("inf" if np.isinf(hi[0]) else f"{hi[0]:g}") if hi.size == 1 else "per cable")
    return f"t in [{lo_s}, {hi_s}] N"


def plot_available_forces(Z: AvailableForces, i: int = 0, force_set: object = None, ax=None,
                          clip: float | None = None, title: str | None = None):
    """The available force set ``S [t_min, t_max]`` at pose ``i``, with a required set overlaid.

    Parameters
    ----------
    Z
        From :func:`~cddr_opt.workspace.available_forces`.
    i
        Pose index.
    force_set
        Required forces (:class:`~cddr_opt.workspace.ForceSet`, a force or forces) [N], drawn
        over ``Z``; the capacity margin is shown in the legend.
    clip
        Half-width [N] of the drawn window; needed when ``Z`` is unbounded (``t_max = inf``),
        where the figure shows ``Z`` intersected with that square.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _axes(ax, figsize=(5.0, 4.8))
    bounded = bool(Z.bounded[i])
    if not bounded and clip is None:
        W = as_force_set(force_set) if force_set is not None else None
        clip = 2.0 * max(W.extent if W is not None else 1.0, 1.0)
    P = Z.polygon(i, clip=None if bounded else clip)
    lab = "available forces $S\\,[t_{min}, t_{max}]$" + ("" if bounded else " (clipped)")
    if P.shape[0] >= 3:
        ax.add_patch(Polygon(P, closed=True, fc="#9ecae1", ec="#08519c", lw=1.2, alpha=0.8,
                             label=lab))
    else:
        ax.plot(P[:, 0], P[:, 1], "-o", color="#08519c", label=lab)
    ext = float(np.max(np.abs(P))) if P.size else 1.0
    if force_set is not None:
        W = as_force_set(force_set)
        m = float(Z.margin(W)[i])
        mtxt = "inf" if np.isinf(m) else f"{m:.3g}"
        wl = f"required: {W.describe()}\ncapacity margin {mtxt} N"
        if W.kind == "disc":
            ax.add_patch(Circle(W.points[0], W.radius, fc="#fdae6b", ec="#a63603", alpha=0.6,
                                lw=1.2, label=wl))
        else:
            B = W.boundary()
            if B.shape[0] >= 3:
                ax.add_patch(Polygon(B, closed=True, fc="#fdae6b", ec="#a63603", alpha=0.6,
                                     lw=1.2, label=wl))
            else:
                ax.plot(B[:, 0], B[:, 1], "-o", color="#a63603", label=wl)
        ext = max(ext, W.extent)
    ax.plot([0], [0], "k+", ms=8)
    lim = 1.1 * (clip if clip is not None and not bounded else ext)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("$f_x$ [N]")
    ax.set_ylabel("$f_y$ [N]")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7, framealpha=0.9)
    if title is None:
        lo, hi = np.unique(Z.t_min[i]), np.unique(Z.t_max[i])
        hs = ("inf" if np.isinf(hi[0]) else f"{hi[0]:g}") if hi.size == 1 else "per cable"
        ls = f"{lo[0]:g}" if lo.size == 1 else "per cable"
        xi = np.where(np.abs(Z.x[i]) < 1e-12, 0.0, Z.x[i])
        title = (f"available forces at x = ({xi[0]:.3g}, {xi[1]:.3g}) m, "
                 f"t in [{ls}, {hs}] N")
    ax.set_title(title, fontsize=10)
    return fig


def save_figure(fig, path: str | Path, dpi: int = 120) -> Path:
    """Write a figure as PNG (creating the folder) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path

