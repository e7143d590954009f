"""Figures of the paper's section 5 (Figs. 5-9), drawn from a
:class:`~cddr_opt.bench.tasks.PaperStudy`.

The functions only read computed results. Each takes an optional Matplotlib ``ax`` (use
``plt.subplots()`` in a notebook); without one it draws on a new :class:`matplotlib.figure.Figure`
that is not attached to pyplot, so nothing here changes the global backend.
:func:`save_paper_figures` writes the PNG files used by ``cddr-bench paper --plots DIR``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from ..bench.tasks import PaperStudy, RobotRun
    from ..robot import CableRobot

__all__ = [
    "plot_lengths",
    "plot_norm_comparison",
    "plot_task",
    "plot_tensions",
    "save_paper_figures",
]

#: Line styles per cable, echoing the paper (solid, long dash, short dash, asterisks).
_STYLES = [
    {"linestyle": "-"},
    {"linestyle": (0, (8, 3))},
    {"linestyle": (0, (3, 2))},
    {"linestyle": "none", "marker": "*", "markersize": 4, "markevery": 6},
    {"linestyle": "-."},
    {"linestyle": ":"},
]


def _style(i: int) -> dict:
    return dict(_STYLES[i % len(_STYLES)])


def _new_axes(figsize: tuple[float, float] = (6.4, 4.0)) -> Axes:
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot()


def _phi_axis(ax: Axes) -> None:
    ax.set_xlim(0, 360)
    ax.set_xticks(np.arange(0, 361, 45))
    ax.set_xlabel(r"polar angle $\phi$ [deg]")
    ax.grid(True, alpha=0.3)


def _legend_right(ax: Axes) -> None:
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)


def _force_text(force: np.ndarray) -> str:
    return rf"$F_R = ({force[0]:g},\ {force[1]:g})^T$ N"


def plot_task(
    robot: CableRobot, X: np.ndarray, force: np.ndarray | None = None, ax: Axes | None = None,
    title: str | None = None, center: np.ndarray | None = None,
) -> Axes:
    """Robot and circle task to scale (Figs. 5-6): base polygon, numbered anchors, the circle
    ``X (N, 2)`` [m] about ``center`` (default: the anchors' centroid), the cables at the start
    point ``X[0]`` (``phi = 0``) and the force ``F_R``.
    """
    from scipy.spatial import ConvexHull

    ax = ax or _new_axes((5.2, 6.0))
    A = robot.anchors
    hull = A[ConvexHull(A).vertices]
    ring = np.vstack([hull, hull[:1]])
    ax.plot(ring[:, 0], ring[:, 1], color="0.2", lw=1.5, label="base polygon")
    ax.plot(X[:, 0], X[:, 1], color="tab:blue", lw=1.5, label="task circle")
    c = robot.centroid if center is None else np.asarray(center, dtype=float)
    p = X[0]
    for i, a in enumerate(A):
        ax.plot([a[0], p[0]], [a[1], p[1]], color="tab:orange", lw=1.0,
                label="cables at $\\phi = 0$" if i == 0 else None)
        off = a - robot.centroid
        off = 14.0 * off / max(np.linalg.norm(off), 1e-12)
        ax.annotate(f"$A_{i + 1}$", a, xytext=tuple(off), textcoords="offset points",
                    ha="center", va="center", fontsize=10, annotation_clip=False)
    ax.plot(*A.T, "s", color="0.2", ms=5)
    ax.plot(*p, "o", color="tab:red", ms=6, label="end-effector")
    ax.plot(*c, "+", color="0.4", ms=8)
    r = float(np.linalg.norm(p - c))
    ax.annotate("", xy=p, xytext=c, arrowprops={"arrowstyle": "-", "color": "0.4", "lw": 0.8})
    ax.annotate(f"r = {r:.4g} m", (c + p) / 2, textcoords="offset points", xytext=(0, 4),
                ha="center", fontsize=8, color="0.3")
    if force is not None and np.any(force):
        f = np.asarray(force, dtype=float)
        size = float(np.ptp(A, axis=0).max())
        d = 0.15 * size * f / np.linalg.norm(f)
        ax.annotate("", xy=p + d, xytext=p,
                    arrowprops={"arrowstyle": "-|>", "color": "tab:green", "lw": 1.5})
        ax.annotate(r"$F_R$", p + d, textcoords="offset points", xytext=(4, 2), fontsize=9,
                    color="tab:green")
    pad = 0.08 * float(np.ptp(A, axis=0).max())
    ax.set_xlim(A[:, 0].min() - pad, A[:, 0].max() + pad)
    ax.set_ylim(A[:, 1].min() - pad, A[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)
    ax.set_title(title or f"{robot.name}: {robot.n_cables}-cable robot and circle task (to scale)")
    return ax


def plot_lengths(run: RobotRun, ax: Axes | None = None, title: str | None = None) -> Axes:
    """Cable lengths ``L_i`` (1) [m] against ``phi`` (Figs. 7a, 8a)."""
    ax = ax or _new_axes()
    for i in range(run.n_cables):
        ax.plot(run.phi_deg, run.lengths[:, i], label=f"$L_{i + 1}$", **_style(i))
    _phi_axis(ax)
    ax.set_ylabel("cable length [m]")
    _legend_right(ax)
    ax.set_title(title or f"{run.name}: cable lengths along the circle")
    return ax


def plot_tensions(
    run: RobotRun, force_index: int = 0, ax: Axes | None = None, title: str | None = None
) -> Axes:
    """Cable tensions ``t_i`` [N] against ``phi`` for one force (Figs. 7b, 8b); infeasible poses
    leave gaps. Slack-set switches are marked with vertical lines."""
    ax = ax or _new_axes()
    fr = run.runs[force_index]
    for i in range(run.n_cables):
        ax.plot(run.phi_deg, fr.tensions[:, i], label=f"$t_{i + 1}$", **_style(i))
    for s in fr.switches:
        ax.axvline(s.phi_deg, color="0.6", lw=0.8, ls=":")
    _phi_axis(ax)
    ax.set_ylabel("cable tension [N]")
    if np.any(fr.feasible):  # a small margin below 0 keeps the slack (zero) cables visible
        lo, hi = float(np.nanmin(fr.tensions)), float(np.nanmax(fr.tensions))
        ax.set_ylim(min(0.0, lo) - 0.04 * max(hi - min(0.0, lo), 1e-12), None)
    _legend_right(ax)
    method = fr.allocation.method
    ax.set_title(title or f"{run.name}: tensions for {_force_text(fr.force)} ({method})")
    return ax


def plot_norm_comparison(
    study: PaperStudy, force_index: int = 0, ax: Axes | None = None, title: str | None = None
) -> Axes:
    """``||T||_1`` [N] against ``phi`` for every robot of the study, one force (Figs. 9a-c)."""
    ax = ax or _new_axes()
    styles = ["-", (0, (8, 3)), (0, (3, 2)), "-."]
    for k, r in enumerate(study.robots):
        fr = r.runs[force_index]
        ax.plot(r.phi_deg, fr.norm1, ls=styles[k % len(styles)], lw=1.6,
                label=f"{r.name} ({r.n_cables} cables)")
    _phi_axis(ax)
    ax.set_ylabel(r"$\|T\|_1$ [N]")
    ax.set_ylim(bottom=0.0)
    _legend_right(ax)
    f = np.asarray(study.forces[force_index])
    ax.set_title(title or rf"Tension 1-norm, {_force_text(f)} ({study.method})")
    return ax


def _save(ax: Axes, path: Path) -> Path:
    ax.figure.savefig(path, dpi=120)
    return path


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() else "-" for ch in name).strip("-").lower() or "robot"


def save_paper_figures(study: PaperStudy, outdir: str | Path) -> list[Path]:
    """Write the figures of ``cddr-bench paper --plots DIR`` and return their paths.

    ``fig5_task_triangle.png``, ``fig6_task_square.png`` (to scale, with ``F_R = (0, 1)``),
    ``fig7a_lengths_triangle.png``, ``fig7b_tensions_triangle.png``,
    ``fig8a_lengths_square.png``, ``fig8b_tensions_square.png`` (the first force of the study),
    ``fig9a_norms.png``, ``fig9b_norms.png``, ``fig9c_norms.png`` (one per force), and for each
    further robot ``task_<name>.png``, ``lengths_<name>.png``, ``tensions_<name>.png``.
    """
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    f0 = np.asarray(study.forces[0])
    for k, r in enumerate(study.robots):
        slug = _slug(r.name)
        if k < 2:
            fig = ("5", "6")[k]
            a, b = ("7a", "7b") if k == 0 else ("8a", "8b")
            names = (f"fig{fig}_task_{slug}.png", f"fig{a}_lengths_{slug}.png",
                     f"fig{b}_tensions_{slug}.png")
        else:
            names = (f"task_{slug}.png", f"lengths_{slug}.png", f"tensions_{slug}.png")
        files.append(_save(plot_task(r.robot, r.X, f0, center=r.center), out / names[0]))
        files.append(_save(plot_lengths(r), out / names[1]))
        files.append(_save(plot_tensions(r, 0), out / names[2]))
    for j in range(len(study.forces)):
        suffix = "abcdefghij"[j] if j < 10 else str(j)
        files.append(_save(plot_norm_comparison(study, j), out / f"fig9{suffix}_norms.png"))
    return files
