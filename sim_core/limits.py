"""Physical ranges of input values, shared by the vehicle schema, the mission criteria, the
dispersion spec and the service's request models.

A value outside its range is not a design but a typing slip or a probe (a point mass of 1e308 kg,
a parachute that opens after an infinite lag, a reliability of 1e-320): flown, it gives a verdict
that means nothing, so it is refused where it is read. The ranges are wide enough for any rocket
this project models and narrow enough to keep every computation finite. This module imports
nothing, so that any other can use it without import cost.
"""

from __future__ import annotations

#: Reliability a campaign may set out to demonstrate, inclusive: below 0.5 a "qualification"
#: accepts failing more often than not; above 0.99999 the runs needed (about 2.3e5 at 90 %
#: confidence with no failure) exceed any campaign.
RELIABILITY_RANGE = (0.5, 0.99999)
#: Largest acceptable consumer risk (1 − confidence), inclusive: 1e-4 is 99.99 % confidence;
#: above 0.5 the demonstration is weaker than a coin toss.
CONSUMER_RISK_RANGE = (1e-4, 0.5)

MAX_MASS_KG = 1e6  # the heaviest launch vehicles are ~3e6 kg fuelled; a component is far less
MAX_LENGTH_M = 1e3  # vehicle dimensions and stations
MAX_DISTANCE_M = 1e7  # ranges on the ground and apogees (10 000 km)
MAX_PRESSURE_PA = 1e9  # 1 GPa: ten times the highest tank or chamber pressures
MAX_AREA_M2 = 1e4  # parachute drag areas, injector areas
MAX_INERTIA_KGM2 = 1e12  # MAX_MASS_KG at MAX_LENGTH_M
MAX_VOLUME_M3 = 1e3
MAX_DENSITY_KGM3 = 1e5  # the densest elements are ~2.3e4 kg/m³
MAX_TEMPERATURE_K = 1e4
MAX_MASS_FLOW_KGS = 1e5
MAX_TIME_S = 3600.0  # durations such as an engine's start-up
MAX_PARACHUTE_LAG_S = 60.0  # inflation takes seconds; a minute is already a failed parachute
MAX_STABILITY_CAL = 100.0
MAX_SCALE = 100.0  # aerodynamic coefficient multipliers
MAX_WIND_SPEED_MPS = 200.0  # above the strongest jet streams (~100 m/s)
