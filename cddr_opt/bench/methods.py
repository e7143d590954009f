"""Every registered allocation method and backend on the same seeded workloads.

Workloads per robot (default: the paper's triangle and square): the paper's circle task for the
three forces of Figs. 9a-c; random interior poses with random forces and bounds; near-singular
poses just inside an edge; and infeasible cases (tight t_max). See
cddr_opt.bench.tasks.methods_workloads for the exact distributions.

References, computed once per workload and independent of the methods measured: scipy's
linprog (HiGHS) per pose gives the exact feasibility answer, the minimum 1-norm and the minimum
largest tension; Clarabel through qpsolvers at tight tolerance gives the minimum 2-norm.

Per method/backend/robot: feasible share and agreement with the exact feasibility answer
(missed = feasible problems the method did not solve; false = "feasible" answers where no
tensions exist), largest relative gap to the exact optimum of the method's own objective (for
optimisers: qp/cvxpy sum t_i^2, lp sum t_i, linf max t_i), median excess of the 1-norm over
its minimum, largest residual |S t - f| and bound violation, largest tension change between
neighbouring samples of the circle (continuity), median solve time of single-pose calls and the
throughput of whole-batch calls (poses per second). A method that cannot run on a robot is
reported as n/a with the reason; a method that raises is reported with its error.

Examples:
  cddr-bench methods
  cddr-bench methods --methods qp,lp --n-random 1000 --seed 3 --format csv --out methods.csv
"""

from __future__ import annotations

import argparse
import inspect
import math
import sys
import time
import warnings
from dataclasses import dataclass, field
from importlib import metadata as _md
from pathlib import Path

import numpy as np

from ..allocation import allocate, available_methods, method_info
from ..robot import CableRobot
from .report import Report, Table, environment_metadata
from .tasks import Workload, methods_workloads

__all__ = [
    "HELP",
    "OBJECTIVES",
    "MethodResult",
    "Reference",
    "add_arguments",
    "build_report",
    "compare_methods",
    "method_backends",
    "reference_solutions",
    "run",
]

HELP = "every allocation method and backend on the same workloads: accuracy, feasibility, speed"

#: Objective of each optimiser with its default options: key of :class:`Reference`, label.
OBJECTIVES: dict[str, tuple[str, str]] = {
    "qp": ("min_l2sq", "sum t_i^2"),
    "cvxpy": ("min_l2sq", "sum t_i^2"),
    "lp": ("min_l1", "sum t_i"),
    "linf": ("min_linf", "max t_i"),
}

#: Clarabel settings of the 2-norm reference (tighter than any backend's default).
_CLARABEL_REF = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12,
                 "max_iter": 500}

_PACKAGES = ("qpsolvers", "osqp", "clarabel", "daqp", "proxsuite", "quadprog", "highspy",
             "cvxpy", "matplotlib")


def _objective(kind: str, T: np.ndarray) -> np.ndarray:
    if kind == "min_l2sq":
        return np.sum(T**2, axis=1)
    if kind == "min_l1":
        return np.sum(T, axis=1)
    return np.max(T, axis=1)


# ---------------------------------------------------------------------------- references
@dataclass(frozen=True, eq=False)
class Reference:
    """Exact answers for one workload ``(N,)``: NaN where infeasible or where the reference
    solver failed (``failed``)."""

    feasible: np.ndarray
    failed: np.ndarray
    min_l1: np.ndarray
    min_linf: np.ndarray
    min_l2sq: np.ndarray
    batch_feasible: np.ndarray | None = None


def reference_solutions(w: Workload, progress: object = None) -> Reference:
    """Per-pose exact references (scipy linprog HiGHS, Clarabel via qpsolvers) for ``w``."""
    import qpsolvers
    import scipy.sparse as sp
    from scipy.optimize import linprog

    S = w.robot.structure_matrix(w.x)
    N, n = w.t_min.shape
    feas = np.zeros(N, dtype=bool)
    failed = np.zeros(N, dtype=bool)
    l1 = np.full(N, np.nan)
    linf = np.full(N, np.nan)
    l2 = np.full(N, np.nan)
    A_ub = np.hstack([np.eye(n), -np.ones((n, 1))])
    P = sp.csc_matrix(2.0 * np.eye(n))
    for p in range(N):
        hi = [None if math.isinf(u) else float(u) for u in w.t_max[p]]
        bounds = list(zip(w.t_min[p].tolist(), hi, strict=True))
        r = linprog(np.ones(n), A_eq=S[p], b_eq=w.force[p], bounds=bounds, method="highs")
        if r.status == 0:
            feas[p] = True
            l1[p] = r.fun
            r2 = linprog(np.r_[np.zeros(n), 1.0], A_ub=A_ub, b_ub=np.zeros(n),
                         A_eq=np.hstack([S[p], np.zeros((2, 1))]), b_eq=w.force[p],
                         bounds=[*bounds, (None, None)], method="highs")
            linf[p] = r2.fun if r2.status == 0 else np.nan
            ub = None if all(h is None for h in hi) else np.where(np.isinf(w.t_max[p]), 1e30,
                                                                  w.t_max[p])
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # a failure shows as NaN, not a warning
                    x = qpsolvers.solve_qp(P, np.zeros(n), A=sp.csc_matrix(S[p]),
                                           b=w.force[p], lb=w.t_min[p], ub=ub,
                                           solver="clarabel", **_CLARABEL_REF)
            except Exception:  # a reference failure is recorded, not fatal
                x = None
            l2[p] = float(x @ x) if x is not None else np.nan
        elif r.status != 2:
            failed[p] = True
        if progress is not None:
            progress.update(1)  # type: ignore[attr-defined]
    batch = None
    try:
        from ..allocation.batch import feasible as batch_feasible

        batch = np.asarray(batch_feasible(S, w.force, w.t_min, w.t_max), dtype=bool)
    except ImportError:
        pass
    return Reference(feas, failed, l1, linf, l2, batch)


# ---------------------------------------------------------------------------- methods
def method_backends(method: str) -> list[tuple[str, dict]]:
    """``(backend label, options)`` for each installed backend of ``method``.

    Methods with several backends and a ``solver=`` option get one entry per installed backend
    (qpsolvers backends only if qpsolvers can use them); others run once with their defaults.
    """
    info = method_info(method)
    takes_solver = "solver" in inspect.signature(info.solve).parameters
    if takes_solver and len(info.backends) > 1:
        out = []
        for b in info.installed_backends():
            out.append((b, {"solver": b}))
        return out
    return [(info.default_backend or (info.backends[0] if info.backends else "default"), {})]


@dataclass
class WorkloadResult:
    """One method/backend on one workload."""

    workload: str
    poses: int
    feasible: np.ndarray | None = None
    residual: float = math.nan
    violation: float = math.nan
    gap: float = math.nan
    excess_l1: np.ndarray | None = None
    jump: float = math.nan
    solve_time: float = math.nan
    agree: np.ndarray | None = None
    missed: int = 0
    false_feasible: int = 0
    error: str = ""


@dataclass
class MethodResult:
    """One method/backend on one robot, over every workload (``workloads``)."""

    method: str
    backend: str
    robot: str
    objective: str
    optimal: bool
    workloads: list[WorkloadResult] = field(default_factory=list)
    single_times: np.ndarray | None = None
    na: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def poses(self) -> int:
        return sum(w.poses for w in self.workloads)

    def _cat(self, attr: str) -> np.ndarray:
        parts = [getattr(w, attr) for w in self.workloads if getattr(w, attr) is not None]
        return np.concatenate(parts) if parts else np.zeros(0)

    @property
    def feasible_share(self) -> float:
        f = self._cat("feasible")
        return float(f.mean()) if f.size else math.nan

    @property
    def agreement(self) -> float:
        a = self._cat("agree")
        return float(a.mean()) if a.size else math.nan

    def worst(self, attr: str) -> float:
        vals = [getattr(w, attr) for w in self.workloads if math.isfinite(getattr(w, attr))]
        return max(vals) if vals else math.nan

    @property
    def throughput(self) -> float:
        ok = [w for w in self.workloads if math.isfinite(w.solve_time) and not w.error]
        t = sum(w.solve_time for w in ok)
        return sum(w.poses for w in ok) / t if ok and t > 0 else math.nan

    @property
    def errors(self) -> list[str]:
        """Errors, one entry per distinct message: ``"circle, random: ValueError: ..."``."""
        by_msg: dict[str, list[str]] = {}
        for w in self.workloads:
            if w.error:
                by_msg.setdefault(w.error, []).append(w.workload)
        return [f"{', '.join(names)}: {msg}" for msg, names in by_msg.items()]


def _measure(
    res: MethodResult, w: Workload, ref: Reference, opts: dict
) -> WorkloadResult:
    out = WorkloadResult(w.name, w.n_poses)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            a = allocate(w.robot, w.x, w.force, method=res.method, t_min=w.t_min,
                         t_max=w.t_max, **opts)
        except Exception as exc:  # a method that raises is reported, not fatal
            out.error = f"{type(exc).__name__}: {exc}"
            return out
        finally:
            for c in caught:
                msg = f"warning: {c.message}"
                if msg not in res.notes:
                    res.notes.append(msg)
    feas = np.asarray(a.feasible, dtype=bool)
    out.feasible = feas
    out.solve_time = a.solve_time
    known = ~ref.failed
    out.agree = (feas == ref.feasible)[known]
    out.missed = int(np.sum(ref.feasible & ~feas))
    out.false_feasible = int(np.sum(feas & ~ref.feasible & known))
    if np.any(feas):
        out.residual = float(np.nanmax(a.residual))
        out.violation = float(np.nanmax(a.bound_violation))
    both = feas & ref.feasible & np.isfinite(ref.min_l1)
    if np.any(both):
        out.excess_l1 = (np.sum(a.tensions[both], axis=1) / np.maximum(ref.min_l1[both], 1e-300)
                         - 1.0)
    key = OBJECTIVES.get(res.method, (None,))[0] if res.optimal else None
    if key is not None:
        r = getattr(ref, key)
        ok = feas & np.isfinite(r)
        if np.any(ok):
            obj = _objective(key, a.tensions[ok])
            out.gap = float(np.max(np.abs(obj - r[ok]) / np.maximum(1.0, np.abs(r[ok]))))
    same = (w.path[1:] == w.path[:-1]) & (w.path[1:] >= 0) & feas[1:] & feas[:-1]
    if np.any(same):
        d = np.abs(np.diff(a.tensions, axis=0))[same]
        out.jump = float(np.max(d))
    return out


def _single_times(res: MethodResult, w: Workload, opts: dict, k: int) -> np.ndarray:
    times = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for p in range(min(k, w.n_poses)):
            try:
                a = allocate(w.robot, w.x[p], w.force[p], method=res.method,
                             t_min=w.t_min[p], t_max=w.t_max[p], **opts)
            except Exception:  # already reported by the batch run
                return np.zeros(0)
            times.append(a.solve_time)
    return np.asarray(times)


def compare_methods(
    robots: list[CableRobot],
    workloads: dict[str, list[Workload]],
    methods: list[str] | None = None,
    backends: list[str] | None = None,
    n_timing: int = 20,
    progress: bool | None = None,
) -> tuple[list[MethodResult], dict[str, list[Reference]]]:
    """Run every method/backend on every workload of every robot.

    Parameters
    ----------
    robots
        The robots, keyed in ``workloads`` by name.
    workloads
        ``robot name -> list of Workload`` (see :func:`~cddr_opt.bench.tasks.methods_workloads`).
    methods, backends
        Restrict to these methods / backend labels (default: all registered / installed).
    n_timing
        Single-pose calls (on the ``random`` workload, or the first one) for the median time.
    progress
        Show a tqdm bar on standard error (``None``: only if it is a terminal and the run takes
        more than 2 s).

    Returns
    -------
    results, references
        One :class:`MethodResult` per method/backend/robot; the references per robot.
    """
    from tqdm import tqdm

    names = methods if methods is not None else available_methods()
    for m in names:
        method_info(m)  # ValueError naming the valid methods
    plan = []
    for m in names:
        for label, opts in method_backends(m):
            if backends is None or label in backends:
                plan.append((m, label, opts))
    if backends is not None and not plan:
        raise ValueError(f"no installed backend among {', '.join(backends)} for methods "
                         f"{', '.join(names)}")
    total = sum(w.n_poses for r in robots for w in workloads[r.name])
    total += len(plan) * sum(len(workloads[r.name]) + 1 for r in robots)
    bar = tqdm(total=total, desc="cddr-bench methods", unit="step", file=sys.stderr,
               delay=2.0, disable=(None if progress is None else not progress), leave=False)
    refs: dict[str, list[Reference]] = {}
    try:
        for r in robots:
            bar.set_postfix_str(f"exact references, {r.name}")
            refs[r.name] = [reference_solutions(w, bar) for w in workloads[r.name]]
        results: list[MethodResult] = []
        for m, label, opts in plan:
            info = method_info(m)
            for r in robots:
                bar.set_postfix_str(f"{m}/{label}, {r.name}")
                res = MethodResult(m, label, r.name, OBJECTIVES.get(m, ("", "-"))[1]
                                   if info.optimal else "-", info.optimal)
                results.append(res)
                wl = workloads[r.name]
                if info.n_cables is not None and r.n_cables not in info.n_cables:
                    res.na = (f"n/a: needs {' or '.join(map(str, info.n_cables))} cables, "
                              f"{r.name} has {r.n_cables}")
                    bar.update(len(wl) + 1)
                    continue
                for w, ref in zip(wl, refs[r.name], strict=True):
                    res.workloads.append(_measure(res, w, ref, opts))
                    bar.update(1)
                timing = next((w for w in wl if w.name == "random"), wl[0])
                if not res.errors:
                    res.single_times = _single_times(res, timing, opts, n_timing)
                bar.update(1)
    finally:
        bar.close()
    return results, refs


# ---------------------------------------------------------------------------- report
def _pct(x: float) -> float:
    return 100.0 * x


def build_report(
    results: list[MethodResult], workloads: dict[str, list[Workload]],
    refs: dict[str, list[Reference]], **meta: object,
) -> Report:
    """The tables of ``cddr-bench methods`` (every number read from ``results``)."""
    versions = {}
    for pkg in _PACKAGES:
        try:
            versions[pkg] = _md.version(pkg)
        except _md.PackageNotFoundError:
            versions[pkg] = "not installed"
    report = Report("methods", environment_metadata(
        **meta, reference="scipy linprog HiGHS (feasibility, min sum t, min max t); Clarabel "
        "via qpsolvers, tol 1e-12 (min sum t^2)",
        packages=", ".join(f"{k} {v}" for k, v in versions.items()),
    ))
    t = Table(
        "methods", "Methods and backends on the same workloads",
        ["method", "backend", "robot", "poses", "feasible [%]", "agrees with exact [%]",
         "missed", "false feasible", "objective", "max rel. gap", "norm1 over min [%]",
         "max residual [N]", "max bound violation [N]", "max circle jump [N]",
         "median 1-pose time [us]", "batch poses/s", "note"],
        notes="agrees with exact: the method's feasible/not answer equals the exact LP "
        "feasibility test. missed: feasible problems it did not solve; false feasible: "
        "answers where no tensions exist. max rel. gap: largest |objective - exact optimum| "
        "/ max(1, |optimum|) of the method's own objective (optimisers only). norm1 over "
        "min: median excess of sum t_i over the minimum 1-norm. max circle jump: largest "
        "change of one tension between neighbouring circle samples. 1-pose time: median "
        "solve time of single-pose calls (geometry excluded); poses/s: whole-batch calls.",
    )
    for res in results:
        ex = [w.excess_l1 for w in res.workloads if w.excess_l1 is not None]
        excess = _pct(float(np.median(np.concatenate(ex)))) if ex else math.nan
        st = res.single_times
        note = res.na or "; ".join(res.errors + res.notes)
        t.add(**{
            "method": res.method, "backend": res.backend, "robot": res.robot,
            "poses": res.poses, "feasible [%]": _pct(res.feasible_share),
            "agrees with exact [%]": _pct(res.agreement),
            "missed": sum(w.missed for w in res.workloads) if res.workloads else None,
            "false feasible": (sum(w.false_feasible for w in res.workloads)
                               if res.workloads else None),
            "objective": res.objective, "max rel. gap": res.worst("gap"),
            "norm1 over min [%]": excess, "max residual [N]": res.worst("residual"),
            "max bound violation [N]": res.worst("violation"),
            "max circle jump [N]": res.worst("jump"),
            "median 1-pose time [us]": (1e6 * float(np.median(st)) if st is not None
                                        and st.size else math.nan),
            "batch poses/s": res.throughput, "note": note or "",
        })
    report.tables.append(t)

    wt = Table("workloads", "Workloads and their exact feasibility",
               ["robot", "workload", "poses", "exact feasible [%]", "reference failures",
                "batch.feasible agrees [%]", "description"])
    for name, wl in workloads.items():
        for w, ref in zip(wl, refs[name], strict=True):
            agree = (math.nan if ref.batch_feasible is None
                     else _pct(float(np.mean(ref.batch_feasible[~ref.failed]
                                             == ref.feasible[~ref.failed]))))
            wt.add(**{"robot": name, "workload": w.name, "poses": w.n_poses,
                      "exact feasible [%]": _pct(float(ref.feasible.mean())),
                      "reference failures": int(ref.failed.sum()),
                      "batch.feasible agrees [%]": agree, "description": w.description})
    report.tables.append(wt)

    bt = Table("by_workload", "Feasibility and accuracy per workload",
               ["method", "backend", "robot", "workload", "feasible [%]",
                "agrees with exact [%]", "missed", "max rel. gap", "batch time [ms]", "error"])
    for res in results:
        for w in res.workloads:
            bt.add(**{
                "method": res.method, "backend": res.backend, "robot": res.robot,
                "workload": w.workload,
                "feasible [%]": _pct(float(w.feasible.mean())) if w.feasible is not None
                else math.nan,
                "agrees with exact [%]": _pct(float(w.agree.mean())) if w.agree is not None
                and w.agree.size else math.nan,
                "missed": w.missed if not w.error else None, "max rel. gap": w.gap,
                "batch time [ms]": 1e3 * w.solve_time, "error": w.error,
            })
    report.tables.append(bt)
    return report


# ---------------------------------------------------------------------------- CLI
def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _names(text: str) -> list[str]:
    names = [s.strip() for s in text.split(",") if s.strip()]
    if not names:
        raise argparse.ArgumentTypeError("expected a comma-separated list of names")
    return names


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=_int, default=0, help="random seed of the workloads "
                   "(default: 0)")
    p.add_argument("--n-random", type=_int, default=200, metavar="N",
                   help="random poses per robot (default: 200)")
    p.add_argument("--n-edge", type=_int, default=50, metavar="N",
                   help="near-singular poses per robot (default: 50)")
    p.add_argument("--n-infeasible", type=_int, default=50, metavar="N",
                   help="tight-bound cases per robot (default: 50)")
    p.add_argument("--step", type=_float, default=4.0, metavar="DEG",
                   help="polar-angle step of the circle workload [deg] (default: 4)")
    p.add_argument("--methods", "--method", dest="methods", type=_names, default=None,
                   metavar="A,B",
                   help="only these methods, comma-separated (default: every registered "
                   "method); --method is accepted too, as in 'cddr-bench paper'")
    p.add_argument("--backends", type=_names, default=None, metavar="A,B",
                   help="only these backends (default: every installed backend)")
    p.add_argument("--robot", type=Path, default=None, metavar="FILE",
                   help="also run on a saved robot model (TOML/JSON)")
    p.add_argument("--n-timing", type=_int, default=20, metavar="N",
                   help="single-pose calls for the median time (default: 20)")
    p.add_argument("--no-progress", action="store_true", help="never show a progress bar")


def run(args: argparse.Namespace) -> Report:
    if args.n_timing < 1:
        raise ValueError(f"--n-timing must be at least 1, got {args.n_timing}")
    for name in ("n_random", "n_edge", "n_infeasible"):
        if getattr(args, name) < 0:
            raise ValueError(f"--{name.replace('_', '-')} must be >= 0, got {getattr(args, name)}")
    robots = [CableRobot.paper_triangle(), CableRobot.paper_square()]
    if args.robot is not None:
        extra = CableRobot.load(args.robot)
        if extra.name in {r.name for r in robots}:
            extra = CableRobot(extra.anchors, name=f"{extra.name} ({args.robot.name})")
        robots.append(extra)
    workloads = {r.name: methods_workloads(r, seed=args.seed, n_random=args.n_random,
                                           n_edge=args.n_edge, n_infeasible=args.n_infeasible,
                                           step_deg=args.step) for r in robots}
    start = time.perf_counter()
    results, refs = compare_methods(robots, workloads, args.methods, args.backends,
                                    args.n_timing, False if args.no_progress else None)
    return build_report(results, workloads, refs, seed=args.seed, n_random=args.n_random,
                        n_edge=args.n_edge, n_infeasible=args.n_infeasible,
                        step_deg=args.step, wall_time_s=round(time.perf_counter() - start, 2))
