"""The command line's registry (sim_core/cli/__init__.py): every sub-command module of the package
is registered with the uniform ``add_arguments(parser)`` / ``run(args)`` pair, ``--help`` lists
them all, and a sub-command module that cannot be imported stops the command line with its own
error instead of vanishing from ``--help``."""

from __future__ import annotations

import importlib
import importlib.abc
import pkgutil
import sys

import pytest

import sim_core.cli as cli

EXPECTED = ["fly", "aero", "weather", "mc", "optimize"]


def test_the_registry_lists_every_sub_command_module_in_help_order():
    modules = {m.name for m in pkgutil.iter_modules(cli.__path__)}
    assert [name for name, _ in cli.SUBCOMMANDS] == EXPECTED
    assert {module.__name__ for _, module in cli.SUBCOMMANDS} == {
        f"sim_core.cli.{name}" for name in modules
    }


@pytest.mark.parametrize(("name", "module"), cli.SUBCOMMANDS, ids=[n for n, _ in cli.SUBCOMMANDS])
def test_every_sub_command_has_add_arguments_run_and_a_help_line(name, module):
    assert callable(module.add_arguments) and callable(module.run)
    assert module.__doc__ and module.__doc__.strip().splitlines()[0]
    args = cli.build_parser().parse_args([name, "x.json"])
    assert args.command == name and args.func is module.run


def test_help_lists_every_sub_command(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert "{" + ",".join(EXPECTED) + "}" in out
    for _, module in cli.SUBCOMMANDS:
        assert module.__doc__.strip().splitlines()[0].split()[0] in out


class _Broken(importlib.abc.MetaPathFinder):
    """Makes ``sim_core.cli.weather`` fail to import as a missing dependency would."""

    def find_spec(self, fullname, path=None, target=None):  # noqa: ANN001, ANN201
        if fullname == "sim_core.cli.weather":
            raise ImportError("No module named 'a_missing_dependency'")
        return None


def test_a_sub_command_that_fails_to_import_stops_the_command_line(monkeypatch):
    for name in [m for m in sys.modules if m == "sim_core.cli" or m.startswith("sim_core.cli.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(sys, "meta_path", [_Broken(), *sys.meta_path])
    with pytest.raises(ImportError, match="a_missing_dependency"):
        importlib.import_module("sim_core.cli")
    assert "sim_core.cli" not in sys.modules  # nothing half-built is left to run without it
