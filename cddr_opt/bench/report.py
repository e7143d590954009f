"""Result tables for the CLI: one schema rendered as Markdown, CSV or JSON.

A :class:`Report` holds named :class:`Table` objects (rows of scalars with a fixed column list)
and metadata recording where the numbers came from (versions, machine, seed, command line).

JSON schema (``schema = "cddr-opt.report/1"``)::

    {"schema": "cddr-opt.report/1", "command": str, "metadata": {...},
     "tables": [{"name": str, "title": str, "columns": [str, ...],
                 "rows": [{column: value, ...}, ...], "notes": str}, ...],
     "claims": [{"claim": str, "holds": bool, "detail": str}, ...]}

Values are numbers, strings, booleans or ``null`` (a non-finite or missing number). ``notes``
(possibly empty) states conventions the numbers depend on (units, signs).

CSV: one block per table, a line ``# table: <name>`` (then ``# notes: ...`` if any) then a
header row and the data rows; metadata lines start with ``# ``; the claims come last as a table
named ``claims``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import platform
import sys
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import Any

__all__ = ["FORMATS", "SCHEMA", "Claim", "Report", "Table", "environment_metadata"]

SCHEMA = "cddr-opt.report/1"
FORMATS = ("markdown", "csv", "json")


@dataclass
class Table:
    """Rows of scalars (numbers, strings, bools) under a fixed list of columns."""

    name: str
    title: str
    columns: list[str]
    rows: list[dict[str, Any]] = field(default_factory=list)
    notes: str = ""

    def add(self, **row: Any) -> None:
        missing = set(self.columns) - set(row)
        extra = set(row) - set(self.columns)
        if missing or extra:
            raise ValueError(
                f"table {self.name!r}: missing {sorted(missing)}, extra {sorted(extra)}"
            )
        self.rows.append({c: _plain(row[c]) for c in self.columns})


@dataclass
class Claim:
    """A statement checked on computed data."""

    claim: str
    holds: bool
    detail: str = ""


@dataclass
class Report:
    command: str
    metadata: dict[str, Any]
    tables: list[Table] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)

    def table(self, name: str) -> Table:
        for t in self.tables:
            if t.name == name:
                return t
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA,
            "command": self.command,
            "metadata": self.metadata,
            "tables": [
                {"name": t.name, "title": t.title, "columns": t.columns, "rows": t.rows,
                 "notes": t.notes}
                for t in self.tables
            ],
            "claims": [{"claim": c.claim, "holds": bool(c.holds), "detail": c.detail}
                       for c in self.claims],
        }

    def render(self, fmt: str) -> str:
        if fmt == "json":
            return json.dumps(self.to_dict(), indent=2, allow_nan=False, default=str) + "\n"
        if fmt == "csv":
            return self._csv()
        if fmt == "markdown":
            return self._markdown()
        raise ValueError(f"unknown format {fmt!r}; choose from {', '.join(FORMATS)}")

    def _csv(self) -> str:
        buf = io.StringIO()
        buf.write(f"# schema: {SCHEMA}\n# command: {self.command}\n")
        for k, v in self.metadata.items():
            buf.write(f"# {k}: {v}\n")
        for t in self.tables:
            buf.write(f"# table: {t.name}\n")
            if t.notes:
                buf.write(f"# notes: {' '.join(t.notes.split())}\n")
            w = csv.DictWriter(buf, fieldnames=t.columns, lineterminator="\n")
            w.writeheader()
            for r in t.rows:
                w.writerow({k: "" if v is None else v for k, v in r.items()})
        if self.claims:
            buf.write("# table: claims\n")
            w = csv.writer(buf, lineterminator="\n")
            w.writerow(["claim", "holds", "detail"])
            for c in self.claims:
                w.writerow([c.claim, c.holds, c.detail])
        return buf.getvalue()

    def _markdown(self) -> str:
        out = [f"# cddr-bench {self.command}", ""]
        for t in self.tables:
            out += [f"## {t.title}", ""]
            if t.notes:
                out += [t.notes, ""]
            out += ["| " + " | ".join(map(_cell, t.columns)) + " |",
                    "|" + "|".join("---" for _ in t.columns) + "|"]
            for r in t.rows:
                out.append("| " + " | ".join(_cell(_fmt(r[c])) for c in t.columns) + " |")
            out.append("")
        if self.claims:
            out += ["## Claims checked on the computed data", "", "| claim | holds | detail |",
                    "|---|---|---|"]
            for c in self.claims:
                out.append(f"| {_cell(c.claim)} | {'yes' if c.holds else 'NO'} | "
                           f"{_cell(c.detail)} |")
            out.append("")
        meta = ", ".join(f"{k}={v}" for k, v in self.metadata.items())
        out += [f"<sub>{meta}</sub>", ""]
        return "\n".join(out)


def _plain(v: Any) -> Any:
    """Convert NumPy scalars to Python ones; non-finite floats become None (JSON null)."""
    if hasattr(v, "item") and not isinstance(v, (str, bytes)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _cell(text: str) -> str:
    """A Markdown table cell: pipes escaped, no line breaks."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _fmt(v: Any) -> str:
    """Five significant digits; scientific notation below 1e-3 and from 1e7."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if v == 0:
            return "0"
        a = abs(v)
        if a < 1e-3 or a >= 1e7:
            return f"{v:.3e}"
        return f"{v:.0f}" if a >= 1e4 else f"{v:.5g}"
    return str(v)


def environment_metadata(seed: int | None = None, **extra: Any) -> dict[str, Any]:
    """Versions, machine and seed to record with every result."""
    import numpy
    import scipy

    from .. import __version__

    meta: dict[str, Any] = {
        "cddr_opt": __version__,
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "machine": f"{platform.machine()} {platform.system()} {platform.release()}",
        "processor": platform.processor() or platform.machine(),
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
    if seed is not None:
        meta["seed"] = seed
    meta.update(extra)
    return meta
