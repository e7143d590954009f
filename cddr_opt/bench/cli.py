"""``cddr-bench``: the toolkit's command line.

Each subcommand lives in its own module of :mod:`cddr_opt.bench` exposing ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> Report``. This module wires them together, renders
the report in the chosen format, and turns user errors into one clear line and a non-zero exit.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from typing import NoReturn

from .report import FORMATS

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

#: Subcommand name -> module in cddr_opt.bench.
SUBCOMMANDS = {"paper": "paper", "methods": "methods", "workspace": "workspace"}


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (and exit status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", choices=FORMATS, default="markdown",
                   help="output format (default: markdown, printed)")
    p.add_argument("--out", type=Path, default=None, metavar="FILE",
                   help="write the report to FILE instead of standard output")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="cddr-bench",
        description="Benchmarks of planar cable-direct-driven robots (Williams & Gallina 2001 "
        "and beyond): the paper's 3- vs 4-cable study, tension-allocation methods compared, "
        "and workspace maps.",
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"cddr-opt {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, modname in SUBCOMMANDS.items():
        mod = importlib.import_module(f"{__package__}.{modname}")
        p = sub.add_parser(name, help=mod.HELP, description=mod.__doc__,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        _add_common(p)
        p.set_defaults(_module=mod)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        report = args._module.run(args)
        text = report.render(args.format)
        if args.out is not None:
            if not args.out.parent.is_dir():
                raise CliError(f"--out: directory {str(args.out.parent)!r} does not exist")
            args.out.write_text(text, encoding="utf-8")
            print(f"cddr-bench {args.command}: wrote {args.out}", file=sys.stderr)
        else:
            sys.stdout.write(text)
    except (CliError, ValueError, TypeError, OSError, ImportError) as exc:
        print(f"cddr-bench {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"cddr-bench {args.command}: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"cddr-bench {args.command}: error: not enough memory for this workload",
              file=sys.stderr)
        return 2
    except Exception as exc:  # a bug: still one line, and a non-zero exit
        print(f"cddr-bench {args.command}: internal error ({type(exc).__name__}): {exc}; "
              "please report it", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
