"""Command line: ``python -m sim_core fly|aero|weather|mc|optimize ...``.

Bad vehicle input prints the field-level message and exits with status 2 (no traceback).

Each sub-command is one module of this package with ``add_arguments(parser)`` (its arguments)
and ``run(args) -> int`` (the exit status); the first line of its docstring is its line in
``--help``. :data:`SUBCOMMANDS` lists them in ``--help`` order. They are imported like any
module, so one that cannot be imported stops the command line with its traceback instead of
vanishing from ``--help``. To add one: write the module, add it to :data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
import sys
from types import ModuleType

from ..vehicle import VehicleError
from . import aero, fly, mc, optimize, weather

SUBCOMMANDS: list[tuple[str, ModuleType]] = [
    ("fly", fly),
    ("aero", aero),
    ("weather", weather),
    ("mc", mc),
    ("optimize", optimize),
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command of :data:`SUBCOMMANDS`."""
    parser = argparse.ArgumentParser(prog="python -m sim_core", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, module in SUBCOMMANDS:
        p = sub.add_parser(name, help=module.__doc__.strip().splitlines()[0])
        module.add_arguments(p)
        p.set_defaults(func=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except VehicleError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
