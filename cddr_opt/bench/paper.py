"""The paper's section 5, reproduced and checked: the 3- vs 4-cable robots on the circle task.

The end-effector traces a circle about the base centroid (r = 0.2165 m, phi = 0..360 deg) while
exerting a constant force F_R = (0, 1), (0.707, 0.707) or (1, 0) N; the triangle (L_B = 1 m)
and the equal-area square (L_B = 0.6580 m) do the same task. Tables: the tension 1-norm
||T||_1 over the circle (Figs. 9a-c), which cables sit at t_min ("zero-tension") and where that
set switches (Figs. 7b, 8b), the cable lengths (Figs. 7a, 8a), and, beyond the paper, the
mechanical work of the winches and a copper-loss proxy at a stated speed. Each of the paper's
claims is checked on the computed data.

Winch work sign convention: winch i delivers power P_i = -t_i * dL_i/dt [W] (positive while it
reels cable in against the tension, negative = regenerative while the cable is paid out under
tension). W+ and W- are the integrals of the positive and negative parts, summed over the
winches; W+ + W- = F_R . (x_end - x_start) = 0 on the closed circle. Copper-loss proxy:
integral of sum t_i^2 dt [N^2 s].

Examples:
  cddr-bench paper
  cddr-bench paper --method lp --t-min 0.1 --plots figures/
  cddr-bench paper --robot my_robot.toml --format json --out paper.json
"""

from __future__ import annotations

import argparse
import inspect
import math
from pathlib import Path

import numpy as np

from ..allocation import method_info
from ..robot import CableRobot
from .report import Claim, Report, Table, environment_metadata
from .tasks import PAPER_CIRCLE_RADIUS, PAPER_FORCES, PaperStudy, RobotRun, paper_study

__all__ = ["HELP", "add_arguments", "build_report", "run"]

HELP = "the paper's 3- vs 4-cable circle study (section 5, Figs. 5-9), claims checked"

#: Paper's claims about the slack cables hold for the force F_R = (0, 1).
_UP = (0.0, 1.0)


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..allocation import available_methods

    p.add_argument("--method", default="paper",
                   help=f"allocation method: {', '.join(available_methods())} (default: paper)")
    p.add_argument("--solver", default=None, metavar="NAME",
                   help="backend for methods with a solver= option (e.g. --method qp "
                   "--solver osqp)")
    p.add_argument("--t-min", type=_float, default=0.0, metavar="N",
                   help="lower tension bound on every cable [N] (default: 0)")
    p.add_argument("--t-max", type=_float, default=math.inf, metavar="N",
                   help="upper tension bound on every cable [N] (default: inf)")
    p.add_argument("--step", type=_float, default=1.0, metavar="DEG",
                   help="polar-angle step along the circle [deg], 0.001..90 (default: 1)")
    p.add_argument("--radius", type=_float, default=PAPER_CIRCLE_RADIUS, metavar="M",
                   help=f"circle radius [m] (default: {PAPER_CIRCLE_RADIUS}, the paper's)")
    p.add_argument("--speed", type=_float, default=0.1, metavar="M/S",
                   help="end-effector speed along the circle for the winch work and the "
                   "copper-loss proxy [m/s] (default: 0.1)")
    p.add_argument("--robot", type=Path, default=None, metavar="FILE",
                   help="a saved robot model (TOML/JSON, CableRobot.save) compared with the "
                   "paper's two robots; it traces the circle about its own anchor centroid")
    p.add_argument("--plots", type=Path, default=None, metavar="DIR",
                   help="write PNG figures like Figs. 5-9 to DIR")


# ---------------------------------------------------------------------------- formatting
def _force_label(f: tuple[float, float] | np.ndarray) -> str:
    return f"({float(f[0]):g}, {float(f[1]):g})"


def _cables(c: tuple[int, ...]) -> str:
    return "+".join(map(str, c)) if c else "none"


def _pct(x: float) -> float:
    return 100.0 * x


def _below_share(phi: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Share of the circle (trapezoid weights) where ``a < b`` among samples where both exist."""
    from .tasks import circle_weights

    w = circle_weights(phi)
    ok = np.isfinite(a) & np.isfinite(b)
    if not np.any(ok):
        return float("nan")
    return float(np.sum(w[ok & (a < b)]) / np.sum(w[ok]))


def _same_phi(r1: RobotRun, r2: RobotRun) -> bool:
    return r1.phi_deg.shape == r2.phi_deg.shape and np.allclose(r1.phi_deg, r2.phi_deg)


# ---------------------------------------------------------------------------- report
def build_report(study: PaperStudy, command: str = "paper", **meta: object) -> Report:
    """Tables and claims of the paper study (every number read from ``study``)."""
    from .tasks import circle_mean

    tri = study.robots[0]
    backends = sorted({fr.allocation.backend for r in study.robots for fr in r.runs})
    report = Report(command, environment_metadata(
        method=study.method, backend=",".join(backends), t_min=study.t_min,
        t_max=study.t_max if math.isfinite(study.t_max) else "inf", radius_m=study.radius,
        step_deg=study.step_deg,
        speed_m_s=study.speed, robots=", ".join(f"{r.name} ({r.n_cables} cables)"
                                                for r in study.robots),
        **meta,
    ))

    norms = Table(
        "norms",
        "Tension 1-norm over the circle (Figs. 9a-c) and the cables at t_min (Figs. 7b, 8b)",
        ["F_R [N]", "robot", "cables", "feasible [%]", "mean norm1 [N]", "min norm1 [N]",
         "max norm1 [N]", "below triangle [% of circle]", "slack cables [% of circle]",
         "slack switches phi [deg]"],
        notes="norm1 = ||T||_1 = sum_i |t_i| [N], the paper's energy proxy; mean over the "
        "circle (trapezoid in phi) and min/max over the samples, feasible poses only. "
        "'below triangle': share of the circle where the robot needs a smaller norm1 than the "
        "3-cable triangle. Slack cables: cables at t_min (the paper's zero-tension cables), "
        "with their share of the circle; a switch 'phi (a->b)' is where the slack set changes.",
    )
    for k, f in enumerate(study.forces):
        ref = tri.runs[k]
        for r in study.robots:
            fr = r.runs[k]
            n1 = fr.norm1
            below = (float("nan") if r is tri or not _same_phi(r, tri)
                     else _pct(_below_share(r.phi_deg, n1, ref.norm1)))
            sets = "; ".join(f"{_cables(c)} ({_pct(s):.1f}%)" for c, s in
                             fr.slack_sets(r.phi_deg))
            norms.add(**{
                "F_R [N]": _force_label(f), "robot": r.name, "cables": r.n_cables,
                "feasible [%]": _pct(circle_mean(r.phi_deg, fr.feasible.astype(float))),
                "mean norm1 [N]": circle_mean(r.phi_deg, n1),
                "min norm1 [N]": float(np.nanmin(n1)) if np.any(fr.feasible) else math.nan,
                "max norm1 [N]": float(np.nanmax(n1)) if np.any(fr.feasible) else math.nan,
                "below triangle [% of circle]": below,
                "slack cables [% of circle]": sets or "none",
                "slack switches phi [deg]": "; ".join(map(str, fr.switches)) or "none",
            })
    report.tables.append(norms)

    lengths = Table(
        "lengths",
        "Cable lengths over the circle (Figs. 7a, 8a)",
        ["robot", "cables", "mean L [m]", "min L [m]", "max L [m]", "largest stroke [m]",
         "mean L below triangle [% of circle]"],
    )
    for r in study.robots:
        L = r.lengths
        below = (float("nan") if r is tri or not _same_phi(r, tri)
                 else _pct(_below_share(r.phi_deg, L.mean(axis=1), tri.lengths.mean(axis=1))))
        lengths.add(**{
            "robot": r.name, "cables": r.n_cables,
            "mean L [m]": circle_mean(r.phi_deg, L.mean(axis=1)),
            "min L [m]": float(L.min()), "max L [m]": float(L.max()),
            "largest stroke [m]": float(np.max(L.max(axis=0) - L.min(axis=0))),
            "mean L below triangle [% of circle]": below,
        })
    report.tables.append(lengths)

    duration = 2.0 * math.pi * study.radius / study.speed
    energy = Table(
        "energy",
        f"Winch work and copper-loss proxy at {study.speed:g} m/s (beyond the paper)",
        ["F_R [N]", "robot", "W+ [J]", "W- [J]", "W net [J]", "F_R.dx [J]", "copper [N^2 s]",
         "W+ vs triangle [%]", "copper vs triangle [%]"],
        notes=f"The circle is traced counterclockwise in {duration:.4g} s. Winch power "
        "P_i = -t_i dL_i/dt [W]: positive while winch i reels cable in against its tension, "
        "negative (regenerative) while the cable is paid out under tension. W+ and W- "
        "integrate the positive and negative parts over time, summed over the winches; "
        "W net = W+ + W- must equal F_R.dx, the work done on the environment (zero on a "
        "closed path). copper = integral of sum t_i^2 dt, a proxy for the motors' copper "
        "loss (it scales as 1/speed; the work does not depend on the speed).",
    )
    for k, f in enumerate(study.forces):
        ref = tri.runs[k]
        for r in study.robots:
            fr = r.runs[k]
            energy.add(**{
                "F_R [N]": _force_label(f), "robot": r.name, "W+ [J]": fr.work_positive,
                "W- [J]": fr.work_negative, "W net [J]": fr.work_net,
                "F_R.dx [J]": fr.work_environment, "copper [N^2 s]": fr.copper,
                "W+ vs triangle [%]": _pct(fr.work_positive / ref.work_positive),
                "copper vs triangle [%]": _pct(fr.copper / ref.copper),
            })
    report.tables.append(energy)
    report.claims.extend(_claims(study))
    return report


def _fmt(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.4g}"


def _versus(labels: list[str], new: list[float], ref: list[float], unit: str) -> str:
    """``"(0, 1): 1.575 vs 2.035 N; ..."`` (the robot compared first, the triangle second)."""
    return "; ".join(f"{lab}: {_fmt(b)} vs {_fmt(a)} {unit}"
                     for lab, a, b in zip(labels, ref, new, strict=True))


def _claims(study: PaperStudy) -> list[Claim]:
    from .tasks import circle_mean

    tri, sq = study.robots[0], study.robots[1]
    tol_phi = max(study.step_deg, 1e-6)
    claims: list[Claim] = []
    mean3 = [circle_mean(tri.phi_deg, fr.norm1) for fr in tri.runs]
    mean4 = [circle_mean(sq.phi_deg, fr.norm1) for fr in sq.runs]
    all_feasible = all(np.all(fr.feasible) for r in (tri, sq) for fr in r.runs)
    labels = [_force_label(f) for f in study.forces]
    ok = all_feasible and all(b < a for a, b in zip(mean3, mean4, strict=True))
    claims.append(Claim(
        "4-cable tensions are lower: mean norm1 over the circle, square < triangle, "
        "for every F_R (Figs. 9a-c)", ok,
        _versus(labels, mean4, mean3, "N") + ("" if all_feasible else "; some poses infeasible"),
    ))
    shares = [_below_share(tri.phi_deg, s.norm1, t.norm1) if _same_phi(tri, sq) else math.nan
              for t, s in zip(tri.runs, sq.runs, strict=True)]
    claims.append(Claim(
        "4-cable tensions are lower at every phi, for every F_R", all_feasible
        and all(s == 1.0 for s in shares),
        "square below triangle on " + "; ".join(f"{lab}: {_pct(s):.1f}%"
                                                for lab, s in zip(labels, shares, strict=True))
        + " of the circle",
    ))
    if _UP in [tuple(f) for f in study.forces]:
        k = [tuple(f) for f in study.forces].index(_UP)
        fr = tri.runs[k]
        sw = fr.switches
        want = [((1,), (2,), 90.0), ((2,), (1,), 270.0)]
        ok = bool(np.all(fr.feasible)) and len(sw) == 2 and all(
            s.before == b and s.after == a and abs(s.phi_deg - p) <= tol_phi
            for s, (b, a, p) in zip(sw, want, strict=True))
        claims.append(Claim(
            "3-cable robot, F_R = (0, 1): the zero-tension (t_min) cable alternates between "
            "cables 1 and 2, switching at phi = 90 and 270 deg (Fig. 7b)", ok,
            "computed switches: " + ("; ".join(f"{s} deg" for s in sw) or "none")
            + f" (tolerance {tol_phi:g} deg)",
        ))
        fr4 = sq.runs[k]
        always12 = bool(np.all(fr4.feasible)) and bool(np.all(fr4.slack == [True, True, False,
                                                                            False]))
        sets = "; ".join(f"{_cables(c)} ({_pct(s):.1f}%)" for c, s in fr4.slack_sets(sq.phi_deg))
        claims.append(Claim(
            "4-cable robot, F_R = (0, 1): the zero-tension (t_min) cables are always 1 and 2 "
            "(Fig. 8b)", always12, f"cables at t_min: {sets or 'none'}",
        ))
    L3 = circle_mean(tri.phi_deg, tri.lengths.mean(axis=1))
    L4 = circle_mean(sq.phi_deg, sq.lengths.mean(axis=1))
    shareL = (_below_share(tri.phi_deg, sq.lengths.mean(axis=1), tri.lengths.mean(axis=1))
              if _same_phi(tri, sq) else math.nan)
    claims.append(Claim(
        "4-cable lengths are generally shorter (mean cable length over the circle, and "
        "shorter on most of it; Figs. 7a, 8a)", L4 < L3 and shareL > 0.5,
        f"mean {L4:.4f} vs {L3:.4f} m; longest {sq.lengths.max():.4f} vs "
        f"{tri.lengths.max():.4f} m; square's mean length below the triangle's on "
        f"{_pct(shareL):.1f}% of the circle",
    ))
    nets = [(r.name, fr) for r in study.robots for fr in r.runs]
    worst = max(abs(fr.work_net - fr.work_environment) for _, fr in nets)
    scale = max(1.0, max(abs(fr.work_positive) for _, fr in nets))
    claims.append(Claim(
        "sign-convention check: the net winch work equals the work on the environment "
        "F_R . dx (zero on the closed circle), every robot and force",
        math.isfinite(worst) and worst <= 1e-9 * scale,
        f"largest abs(W net - F_R.dx) = {_fmt(worst)} J",
    ))
    for label, attr, unit in (("positive winch work W+", "work_positive", "J"),
                              ("copper-loss proxy integral of sum t_i^2 dt", "copper", "N^2 s")):
        a = [getattr(fr, attr) for fr in tri.runs]
        b = [getattr(fr, attr) for fr in sq.runs]
        claims.append(Claim(
            f"the 4-cable advantage holds for the {label}, for every F_R",
            all(math.isfinite(x) and math.isfinite(y) and y < x for x, y in zip(a, b, strict=True)),
            _versus(labels, b, a, unit),
        ))
    for r in study.robots[2:]:
        m = [circle_mean(r.phi_deg, fr.norm1) for fr in r.runs]
        feas = all(np.all(fr.feasible) for fr in r.runs)
        claims.append(Claim(
            f"{r.name} ({r.n_cables} cables) needs a lower mean norm1 than the triangle, "
            "for every F_R", feas and all(b < a for a, b in zip(mean3, m, strict=True)),
            _versus(labels, m, mean3, "N") + ("" if feas else "; some poses infeasible"),
        ))
    return claims


# ---------------------------------------------------------------------------- run
def _options(method: str, solver: str | None) -> dict:
    info = method_info(method)  # ValueError naming the valid methods
    if solver is None:
        return {}
    if "solver" not in inspect.signature(info.solve).parameters:
        raise ValueError(f"method {method!r} has no solver option (backends: "
                         f"{', '.join(info.backends) or 'none'})")
    return {"solver": solver}


def _robots(path: Path | None) -> list[CableRobot]:
    robots = [CableRobot.paper_triangle(), CableRobot.paper_square()]
    if path is not None:
        extra = CableRobot.load(path)
        names = {r.name for r in robots}
        if extra.name in names:
            extra = CableRobot(extra.anchors, name=f"{extra.name} ({path.name})")
        robots.append(extra)
    return robots


def run(args: argparse.Namespace) -> Report:
    options = _options(args.method, args.solver)
    robots = _robots(args.robot)
    study = paper_study(robots, PAPER_FORCES, method=args.method, t_min=args.t_min,
                        t_max=args.t_max, radius=args.radius, step_deg=args.step,
                        speed=args.speed, **options)
    meta: dict[str, object] = {}
    if args.solver:
        meta["solver"] = args.solver
    report = build_report(study, **meta)
    if args.plots is not None:
        from ..plotting.paper import save_paper_figures

        files = save_paper_figures(study, args.plots)
        report.metadata["plots"] = ", ".join(str(f) for f in files)
    return report
