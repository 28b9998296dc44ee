"""The conventions of wingslevel, stated once: units, keyword names, signs, segment kinds.

Every function, table, CSV file and plot of the package follows this page; the README
links here (``help(wingslevel.conventions)``).

Units
-----
- SI throughout: metres, seconds, kilograms, m/s, rad/s.
- **Angles are in radians** by default: states, results, histories, options.
- A keyword carries its unit in its name wherever the bare name could mislead:

  - an angle keyword ends in ``_rad`` (``phi_max_rad``, ``heading_rad``,
    ``phi_limit_rad``), an angular rate in ``_rad_s`` (``slew_rate_rad_s``);
  - a keyword **in degrees** always ends in ``_deg`` (``_deg_s`` for rates): only where
    the source is in degrees (autopilot logs and mission files, ``turn_tol_deg``,
    ``throws_deg``);
  - lengths and times that a reader might take for something else end in ``_m``,
    ``_s`` or ``_mps`` (``agl_m``, ``ramp_s``, ``slew_tau_s``).

  The rule is checked by ``tests/test_conventions.py`` over every public signature.
- Statistic tables give lengths in m (``*_m`` columns) and angles in degrees (``*_deg``
  columns), as the paper's tables do.

Height above ground
-------------------
One keyword: ``agl_m`` (m above flat ground), a number or a sequence of numbers where
several heights are tabulated (``FlightResult.stats(agl_m=(150, 450))``); in the logs'
functions ``agl_m="log"`` takes the logged height. ``agl``, ``agls`` and ``agl_offset``
are deprecated aliases (:data:`RENAMES`).

Sign convention
---------------
Two conventions exist for the lateral and the image-centre errors:

- ``"right"`` (the **default of every API function**): positive when the aircraft or the
  image centre is RIGHT of the desired track, looking along the direction of travel. The
  image error of a nadir camera is ``e_right - h tan(phi)`` (a right bank points the camera
  left). This is the convention of the state, of ``FlightResult.lateral_error``, of the
  environments' observations, of the Rust core (``image::Convention::RightPositive``) and
  of ``docs/physics.md`` (in the repository); choosing it for the API means a number
  never changes sign between the state it came from and the table it lands in.
- ``"paper"``: the paper's eq:FOVerror1, ``Error_total = Error_lateral + h tan(phi)`` with
  the lateral error positive LEFT of the track, i.e. the negative. Tables set beside the
  paper's (:mod:`wingslevel.compare`, ``wingslevel compare``, notebook 02) always use it
  and say so.

Standard deviations and RMS do not depend on the convention; only means flip. Every
statistics table carries a ``convention`` column and ``DataFrame.attrs["convention"]``;
every axis label names it (:func:`label`).

Roll is positive right wing down; sideslip positive with the wind from the right; course
and heading from north, positive towards east.

Segment kinds
-------------
:data:`KIND_NAMES`: the kind codes of ``FlightResult.kind`` and of the environments'
``segment_kind`` (0 line, 1 fillet, 2 orbit). Logs label samples ``"leg"`` and
``"turn"`` (:data:`LOG_KIND_NAMES`).

Flight tables
-------------
One schema for simulated flights and logs, computed in Rust
(``wingslevel._core.flight_table``): ``n``, per height ``img{h}_mean_m``,
``img{h}_std_m``, ``img{h}_rms_m``, then ``lat_mean_m``, ``lat_std_m``, ``lat_rms_m``,
``roll_mean_deg``, ``roll_std_deg``, ``roll_rms_deg``, ``beta_mean_deg``,
``beta_std_deg``. Standard deviations are population (1 sigma).

State and history layout
------------------------
:data:`STATE_NAMES`: the 13 state columns ``(p_n, p_e, p_d, u, v, w, e0, e1, e2, e3, p,
q, r)`` of every state array; :data:`INPUT_NAMES`: ``(delta_e, delta_a, delta_r,
delta_t)``; :data:`HISTORY_COLUMNS`: the 13 history arrays of a flight;
:data:`ESTIMATE_COLUMNS`: the 6 estimated arrays (the truth when flown without sensors).

Renames
-------
A renamed keyword keeps its old name as a deprecated alias (``DeprecationWarning``) for
one minor version; :data:`RENAMES` lists them and ``CHANGELOG.md`` says when they go.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable, Mapping
from typing import Any, Literal, TypeVar

from wingslevel import _core
from wingslevel.errors import ParameterError

__all__ = [
    "DEFAULT_CONVENTION",
    "ESTIMATE_COLUMNS",
    "HISTORY_COLUMNS",
    "INPUT_NAMES",
    "KIND_NAMES",
    "LOG_KIND_NAMES",
    "RENAMES",
    "STATE_NAMES",
    "Convention",
    "check_convention",
    "label",
    "renamed",
]

#: The two sign conventions of lateral and image errors (see the module docstring).
Convention = Literal["right", "paper"]

#: The default of every API function (right-positive, as the state and the core).
DEFAULT_CONVENTION: Convention = "right"

#: Segment kind codes: ``KIND_NAMES[code]`` (``FlightResult.kind``, env ``segment_kind``).
KIND_NAMES: tuple[str, ...] = tuple(_core.KIND_NAMES)

#: Segment kinds of the logs' flight-line errors.
LOG_KIND_NAMES: tuple[str, ...] = ("leg", "turn")

#: The 13 columns of a state: NED position (m), body velocity (m/s), attitude quaternion,
#: body rates (rad/s).
STATE_NAMES: tuple[str, ...] = (
    "p_n",
    "p_e",
    "p_d",
    "u",
    "v",
    "w",
    "e0",
    "e1",
    "e2",
    "e3",
    "p",
    "q",
    "r",
)

#: The 13 history columns of a flight, as the core returns them and in the order of the
#: first fields of :class:`wingslevel.FlightResult` (stated here once).
HISTORY_COLUMNS: tuple[str, ...] = (
    "t",
    "state",
    "inputs",
    "euler",
    "va",
    "alpha",
    "beta",
    "chi",
    "commands",
    "segment",
    "kind",
    "lateral_error",
    "wind_ned",
)

#: The 6 estimated columns of a flight (:class:`wingslevel.FlightResult`): what the autopilot
#: flew on, as the core returns them for a flight with sensors. Without sensors each is the
#: truth: ``est_position`` the position columns of ``state``, the others the history
#: column without ``est_``. ``beta_est`` (the paper's sideslip estimate, course minus
#: heading) is not among them: every flight has it.
ESTIMATE_COLUMNS: tuple[str, ...] = (
    "est_euler",
    "est_chi",
    "est_position",
    "est_va",
    "est_beta",
    "est_lateral_error",
)

#: The 4 control inputs: elevator, aileron, rudder (rad), throttle (0..1).
INPUT_NAMES: tuple[str, ...] = ("delta_e", "delta_a", "delta_r", "delta_t")

#: Deprecated keyword -> (new keyword, conversion of the old value to the new unit), per
#: function (qualified name). Filled by :func:`renamed`.
RENAMES: dict[str, dict[str, str]] = {}

_LABELS = {
    "right": "right of track +",
    "paper": "paper: left of track +",
}


def check_convention(convention: object, name: str = "convention") -> Convention:
    """Return ``convention`` if it is ``"right"`` or ``"paper"``, else raise.

    Parameters
    ----------
    convention : object
        The value given.
    name : str
        The keyword, for the message.

    Returns
    -------
    {"right", "paper"}

    Raises
    ------
    ParameterError
        Naming the keyword and the allowed values.
    """
    if convention not in ("right", "paper"):
        raise ParameterError(f"`{name}` must be 'right' or 'paper', got {convention!r}")
    return convention  # type: ignore[return-value]


def label(convention: Convention) -> str:
    """The short name of a convention for axis labels and table headers.

    Parameters
    ----------
    convention : {"right", "paper"}

    Returns
    -------
    str
        ``"right of track +"`` or ``"paper: left of track +"``.
    """
    return _LABELS[check_convention(convention)]


F = TypeVar("F", bound=Callable[..., Any])


def _identity(v: Any) -> Any:
    return v


def _deg_to_rad(v: Any) -> Any:
    return None if v is None else math.radians(v)


#: Conversions a renamed keyword may need.
CONVERT: Mapping[str, Callable[[Any], Any]] = {"same": _identity, "deg->rad": _deg_to_rad}


def renamed(**old_to_new: str | tuple[str, str]) -> Callable[[F], F]:
    """Decorator: accept the old keyword names of a function as deprecated aliases.

    Each keyword maps an old name to the new one, or to ``(new, conversion)`` with a key
    of :data:`CONVERT` (``"deg->rad"`` for a keyword that moved from degrees to radians).
    Calling with an old name warns (``DeprecationWarning``, naming both) and passes the
    converted value under the new name; giving both names is an error.

    Parameters
    ----------
    **old_to_new : str or (str, str)

    Returns
    -------
    callable
        The decorator.
    """
    table = {
        old: (new, "same") if isinstance(new, str) else (new[0], new[1])
        for old, new in old_to_new.items()
    }

    def deco(fn: F) -> F:
        RENAMES[fn.__qualname__] = {old: new for old, (new, _) in table.items()}

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            for old, (new, conv) in table.items():
                if old in kwargs:
                    if new in kwargs:
                        raise ParameterError(
                            f"{fn.__name__}(): give `{new}` only (`{old}` is its deprecated alias)"
                        )
                    unit = " (now in radians)" if conv == "deg->rad" else ""
                    warnings.warn(
                        f"{fn.__name__}(): `{old}` is deprecated, use `{new}`{unit}; the old "
                        "name goes in the next minor version",
                        DeprecationWarning,
                        stacklevel=2,
                    )
                    kwargs[new] = CONVERT[conv](kwargs.pop(old))
            return fn(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return deco
