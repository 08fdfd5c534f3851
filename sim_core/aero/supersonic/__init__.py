"""Supersonic normal force, centre of pressure, roll and wave drag (Mach ≳ 1.2 to 6).

Three pieces, all vectorised over Mach and derived in the thesis (Rose 2021 §3.1.8); each module's
docstring gives its method in full, its sources and the checks it passes:

1. **Cones** (:mod:`.cone`: :func:`cone_at_incidence`, :class:`ConeTable`, :func:`cone_table`):
   the Taylor–Maccoll solution (thesis Eq. 3.121–3.131) and, integrated along it, Stone's
   first-order yawed-cone perturbation (the theory behind Kopal's MIT cone tables), tabulated once
   per process (and cached on disk) over M 1.1–6.6 × δ/δ_detach and read by bicubic splines.

2. **Bodies of revolution** (:mod:`.body`: :func:`body_outline`, :func:`body_supersonic`): the
   second-order shock-expansion method of Syvertson & Dennis (NACA TN 3527 / Report 1328, 1957;
   thesis Eq. 3.132–3.142): a sharp tip cone read from the cone table, then Prandtl–Meyer corners
   and frusta relaxing towards their tangent cones; normal force, its moments and wave drag.
   Boattails take their lift from linear theory (:mod:`.linear`: :func:`crossflow_loading`,
   Tsien's cross-flow march of supersonic doublets, checked against his closed-form cone).

3. **Fins** (:mod:`.fins`: :func:`fin_supersonic`, :func:`busemann_arrays`,
   :func:`strip_pressure_difference`, :func:`subsonic_edge_factor`): Busemann strip theory with the
   load from both surfaces (thesis Eq. 3.84–3.107), the tip Mach cone carrying half the strip
   pressure (Barrowman 1967) and a linear-theory factor behind subsonic leading edges; normal
   force, centre of pressure, roll forcing and damping, thickness wave drag.

:mod:`.gas` holds the vectorised gas dynamics they share (γ, the Prandtl–Meyer function and its
inverse, a C² clamp).

Conventions as in barrowman.py: CNα per radian on A_ref = π d_ref²/4, stations in metres aft of
the nose tip, roll moments on A_ref·d_ref; γ = 1.4.
"""

from __future__ import annotations

from .body import BodySupersonic, body_outline, body_supersonic
from .cone import ConeAtIncidence, ConeTable, cone_at_incidence, cone_table
from .fins import (
    FinSupersonic,
    busemann_arrays,
    fin_supersonic,
    strip_pressure_difference,
    subsonic_edge_factor,
)
from .gas import inverse_prandtl_meyer_rad, prandtl_meyer_rad
from .linear import crossflow_loading, segment_potential

__all__ = [
    "BodySupersonic",
    "ConeAtIncidence",
    "ConeTable",
    "FinSupersonic",
    "body_outline",
    "body_supersonic",
    "busemann_arrays",
    "cone_at_incidence",
    "cone_table",
    "crossflow_loading",
    "fin_supersonic",
    "inverse_prandtl_meyer_rad",
    "prandtl_meyer_rad",
    "segment_potential",
    "strip_pressure_difference",
    "subsonic_edge_factor",
]
