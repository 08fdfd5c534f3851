"""Where compiled (numba) code and other caches live.

Numba's on-disk cache only notices changes to the file that holds a cached function, not to
the functions it calls from other modules; a cache folder keyed by a hash of all of sim_core's
sources makes every change to the package start from a clean cache. The folder is
``$KARMAN_HOME/cache`` (default ``<repository>/var/cache``), never the shared data folder.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def karman_home() -> Path:
    """The data directory: ``KARMAN_HOME`` or ``<repository>/var``, as an absolute path."""
    env = os.environ.get("KARMAN_HOME")
    return Path(env).expanduser().resolve() if env else (PACKAGE_DIR.parent / "var").resolve()


def cache_dir(kind: str) -> Path:
    """``<home>/cache/<kind>``, created if needed."""
    path = karman_home() / "cache" / kind
    path.mkdir(parents=True, exist_ok=True)
    return path


def _source_hash() -> str:
    h = hashlib.sha1()
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        h.update(path.relative_to(PACKAGE_DIR).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


def configure_numba_cache() -> None:
    """Point numba's cache at a folder keyed by the package sources, unless the user chose one."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    try:
        target = cache_dir("numba") / _source_hash()
    except OSError:
        return  # read-only install: numba falls back to its own default location
    os.environ["NUMBA_CACHE_DIR"] = str(target)
    if "numba" in sys.modules:
        from numba.core import config  # deferred: at module level it would load numba for all

        config.CACHE_DIR = str(target)
