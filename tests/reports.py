"""Lookups into a ``cddr-bench`` JSON report (shared by the CLI tests)."""

from __future__ import annotations


def table(rep: dict, name: str) -> list[dict]:
    """The rows of the one table called ``name``."""
    (t,) = [t for t in rep["tables"] if t["name"] == name]
    return t["rows"]


def row(rows: list[dict], **match) -> dict:
    """The one row whose columns equal ``match``."""
    (r,) = [r for r in rows if all(r[k] == v for k, v in match.items())]
    return r
