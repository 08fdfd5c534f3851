"""The aerodynamic models against measurements and another code, with the data they are checked on.

The data sets ship with the package (``sim_core/validation/data/``, package data), so the
comparisons run from an installed ``sim_core`` as from the repository:
``data_path("wind_tunnel/arcas_robin.json")`` is the Arcas Robin tunnel data set, whatever the
working folder. Folders: ``wind_tunnel/`` (NASA and NACA tunnel readings and the vehicle files of
their models; provenance in each file), ``rasaero/`` (a RASAero II export of RocketPy's Calisto
and its vehicle files; provenance in its README.md) and ``motors/`` (the placeholder motor those
vehicle files name).

Modules (imported on their own; importing this package loads none of them):
:mod:`.wind_tunnel` (normal force and CP, roll damping, flared cone, TN 3527 bodies),
:mod:`.forebody_drag` (zero-lift drag), :mod:`.high_alpha` (normal force at 6–21°),
:mod:`.code_comparison` (against RASAero II).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["data_path"]


def data_path(name: str) -> Path:
    """The file or folder ``name`` (a ``/``-separated path inside ``sim_core/validation/data/``,
    e.g. ``"rasaero/calisto.json"``) of the shipped validation data; ``FileNotFoundError`` names
    the data folder when there is none such."""
    root = resources.files(__name__).joinpath("data")
    if not isinstance(root, Path):  # a zip import: the vehicle files name their neighbours by path
        raise FileNotFoundError(f"validation data must be installed as files, not in {root}")
    path = root.joinpath(*name.split("/"))
    if not path.exists():
        raise FileNotFoundError(f"no validation data {name!r} in {root}")
    return path
