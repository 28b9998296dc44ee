"""A :class:`~wingslevel.logs.FlightLog` from any table of time-stamped signals.

:func:`log_from_frame` (also ``FlightLog.from_frame``) turns a pandas DataFrame (a CSV from a
flight-test system, a MATLAB export, motion capture) into the same FlightLog the log loaders
give, so :func:`~wingslevel.logs.fit_roll`, :func:`~wingslevel.logs.fit_yaw`,
:func:`~wingslevel.logs.fit_log` and ``wingslevel fit data.csv`` work on it;
:func:`read_table` reads such a table from a CSV or MATLAB ``.mat`` file.

Signals (the canonical names; ``columns`` maps them to the frame's own column names):

==============  =======================================================  ==============
signal          meaning                                                  unit group
==============  =======================================================  ==============
``t``           time stamp (required)                                    ``time``
``roll``        bank angle phi                                           ``angle``
``pitch``       pitch angle theta                                        ``angle``
``yaw``         heading psi                                              ``angle``
``p, q, r``     body rates (roll, pitch, yaw rate)                       ``rate``
``aileron``     aileron deflection                                       ``angle``
``elevator``    elevator deflection                                      ``angle``
``rudder``      rudder deflection                                        ``angle``
``throttle``    throttle, 0..1                                           (none)
``airspeed``    airspeed                                                 ``speed``
``groundspeed`` groundspeed                                              ``speed``
``beta``        sideslip angle                                           ``angle``
``lat, lon``    position, degrees                                        (deg)
``alt``         altitude above mean sea level                            (m)
``n, e``        local north / east position                              (m)
``mode``        flight-mode name (strings)                               (none)
==============  =======================================================  ==============

Required: ``t`` and either the body rates ``p``/``r`` or the angles ``roll``/``yaw`` (rates
are then differentiated from the angles, with a note). A roll fit needs ``p`` (or ``roll``)
and ``aileron``; a yaw fit needs ``r`` (or ``yaw``) and ``rudder``. Missing ``roll`` /
``pitch`` are taken as 0 (level flight; a note says so), which makes the Euler rates equal
to the body rates. Surface deflections are taken with the sign they have in the data; give
them with the sign the loaders' ``surfaces`` frames use, so fitted coefficients compare.

Units (``units``: keys are a unit group or a single signal name, the latter winning):
``time`` in ``"s"`` (default), ``"ms"``, ``"us"``; ``angle`` in ``"rad"`` (default) or
``"deg"``; ``rate`` in ``"rad/s"`` (default) or ``"deg/s"``; ``speed`` in ``"m/s"``
(default), ``"km/h"`` or ``"kn"``.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from wingslevel.errors import ParameterError

from .flight_log import FlightLog
from .signal_table import SIGNAL_GROUPS, UNIT_FACTORS

__all__ = ["SIGNAL_GROUPS", "UNIT_FACTORS", "log_from_frame", "read_table"]


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a table of signals: ``.csv`` (pandas) or a MATLAB ``.mat`` file.

    A ``.mat`` file (MATLAB v4 to v7.2, through :func:`scipy.io.loadmat`) gives one column
    per numeric vector variable (row or column vector, or a struct's vector fields, named
    ``struct.field``); the vectors must share one length (the most common length wins and
    the others are left out).

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    DataFrame

    Raises
    ------
    ParameterError
        For an unreadable file, a v7.3 (HDF5) ``.mat`` file, or one without vectors.
    """
    p = Path(path)
    if p.suffix.lower() != ".mat":
        try:
            return pd.read_csv(p)
        except (OSError, ValueError) as exc:
            raise ParameterError(f"{p}: cannot read as CSV: {exc}") from exc
    from scipy.io import loadmat

    try:
        mat = loadmat(p, squeeze_me=True, struct_as_record=False)
    except NotImplementedError as exc:  # v7.3 files are HDF5
        raise ParameterError(
            f"{p.name}: MATLAB v7.3 (HDF5) files are not read; save with -v7 or export CSV"
        ) from exc
    except (OSError, ValueError) as exc:
        raise ParameterError(f"{p}: cannot read as a MATLAB file: {exc}") from exc
    cols: dict[str, np.ndarray] = {}
    for key, val in mat.items():
        if key.startswith("__"):
            continue
        fields = (
            {f"{key}.{f}": getattr(val, f) for f in val._fieldnames}
            if hasattr(val, "_fieldnames")
            else {key: val}
        )
        for name, v in fields.items():
            arr = np.asarray(v)
            if arr.ndim == 1 and arr.size > 1 and np.issubdtype(arr.dtype, np.number):
                cols[name] = arr.astype(float)
    if not cols:
        raise ParameterError(f"{p.name}: no numeric vectors in the MATLAB file")
    n = Counter(v.size for v in cols.values()).most_common(1)[0][0]
    return pd.DataFrame({k: v for k, v in cols.items() if v.size == n})


def log_from_frame(
    df: pd.DataFrame,
    *,
    columns: Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    home: tuple[float, float, float] | None = None,
    name: str = "frame",
) -> FlightLog:
    """Build a FlightLog from a DataFrame of time-stamped signals (module notes).

    Parameters
    ----------
    df : DataFrame
        One row per sample. Columns with the canonical signal names are used as they are;
        others are named in ``columns``.
    columns : mapping of str to str, optional
        Canonical signal -> column of ``df`` (e.g. ``{"t": "time_ms", "p": "gyro_x"}``).
    units : mapping of str to str, optional
        Unit per group (``{"angle": "deg", "rate": "deg/s", "time": "ms"}``) or per signal
        (``{"rudder": "deg"}``); defaults s, rad, rad/s, m/s.
    home : (lat, lon, alt) tuple, optional
        Home for the local frame when ``lat``/``lon`` are given (default: the first fix).
    name : str
        Name the log reports (its ``path``).

    Returns
    -------
    FlightLog
        ``format == "frame"``; frames ``attitude``, and when the signals are there
        ``surfaces``, ``airspeed``, ``groundspeed``, ``sideslip``, ``position``.

    Raises
    ------
    ParameterError
        For an unknown signal or unit, a column that is missing or not numeric, or a frame
        without time or without rates / angles.
    """
    return FlightLog.from_frame(df, columns=columns, units=units, home=home, name=name)
