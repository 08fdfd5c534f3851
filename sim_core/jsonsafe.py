"""Values that strict JSON and the service's databases accept, from whatever a computation returns.

One function, :func:`json_safe`, used by the library (the qualification snapshot) and by the
service (run rows, snapshots, API answers). It imports nothing heavy, so the API can import it
at start-up without loading the flight core.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

__all__ = ["json_safe"]


def json_safe(value: Any) -> Any:
    """A copy that strict JSON (and Postgres) accept.

    Mappings become dicts with string keys; lists, tuples and numpy arrays become lists; numpy
    scalars become Python numbers; NaN and ±inf become None; NUL characters are dropped from
    strings (Postgres refuses them in text); booleans, None and integers are kept, and any other
    object becomes its ``str``.
    """
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, str):
        return value.replace("\x00", "")
    if hasattr(value, "tolist"):  # numpy scalar (a Python number) or array (nested lists)
        return json_safe(value.tolist())
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value) if math.isfinite(value) else None
    return str(value)
