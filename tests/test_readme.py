"""The README's Python examples run as written, and its quick start is the two commands CI uses."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_readme_python_blocks_run(index):
    code = _blocks("python")[index]
    exec(compile(code, f"README.md python block {index}", "exec"), {"__name__": "readme"})


def test_quick_start_is_two_commands():
    quick = README.read_text(encoding="utf-8").split("## Quick start", 1)[1]
    commands = [ln for ln in _blocks_in(quick)[0].splitlines() if ln.strip()]
    assert len(commands) == 2
    assert "cddr-bench paper" in commands[0]
    assert "pytest" in commands[1] and ".[dev]" in commands[1]
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert "-m pytest" in ci and ".[dev]" in ci and "cddr-bench\" paper" in ci


def _blocks_in(text: str) -> list[str]:
    return re.findall(r"```bash\n(.*?)```", text, flags=re.S)
