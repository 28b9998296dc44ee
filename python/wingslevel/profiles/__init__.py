"""Named flight profiles: one flight's set-up (airframe, actuators, sensors, wind, plan,
guidance, gains per scheme, duration, statistics window, seeds) as a TOML file.

Shipped profiles live in ``wingslevel/profiles/data`` (copy one and edit it):

* ``paper/flight1`` .. ``paper/flight3``: the paper's three flight tests, calibrated by
  ``wingslevel calibrate`` (see :mod:`wingslevel.calibration`); ``"paper"`` names the set;
* ``designed/flight1`` .. ``designed/flight3``: the textbook design (the library's default
  gains and plans, the ``aerosonde_weak_sideforce`` stand-in); ``"designed"`` names the set.

Examples
--------
>>> import wingslevel as wl
>>> p = wl.profiles.load("paper/flight2")
>>> p["plan"]["kind"]
'circle'
>>> sim = wl.Simulator.from_profile(p, scheme="ratc")
"""

from __future__ import annotations

from wingslevel.profiles.build import (
    actuators_for,
    aircraft_for,
    autopilot_for,
    build_simulator,
    plan_for,
    sensors_for,
    wind_for,
)
from wingslevel.profiles.catalog import SETS, data_dir, load, load_set, names
from wingslevel.profiles.profile import Profile
from wingslevel.profiles.schema import GUST_NAMES, SCHEMA

__all__ = [
    "GUST_NAMES",
    "SCHEMA",
    "SETS",
    "Profile",
    "actuators_for",
    "aircraft_for",
    "autopilot_for",
    "build_simulator",
    "data_dir",
    "load",
    "load_set",
    "names",
    "plan_for",
    "sensors_for",
    "wind_for",
]
