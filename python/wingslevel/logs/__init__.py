"""Flight logs: load autopilot logs, measure flight-line and image errors, fit models.

``load`` reads ``.tlog``, DataFlash ``.bin`` and PX4 ``.ulg`` logs onto the autopilot boot
clock, and ``FlightLog.from_frame`` builds the same log from any table of signals (CSV);
``flightline_errors`` / ``image_error`` / ``segment_stats`` measure the lateral and image
errors per leg and turn; ``fit_yaw`` / ``fit_roll`` / ``fit_log`` fit the eq:gen51 models with
identifiability checks and ``gains_from_fit`` gives the eq:gen61c gains.
"""

from __future__ import annotations

from wingslevel.errors import (
    IdentifiabilityError,
    LogFormatError,
    MissingMessageError,
    ServoMappingError,
)

from .fit import (
    FitResult,
    check_closed_loop,
    fit_axis,
    fit_log,
    fit_roll,
    fit_yaw,
    gains_from_fit,
    ratc_gains,
)
from .flight_frame import flight_frame
from .flight_log import FlightLog
from .flightline import flightline_errors, image_error, lateral_error, segment_stats
from .frame import log_from_frame
from .load import load
from .mission import mission_from_targets, nav_waypoints
from .servo import ServoChannel
from .ulog_writer import write_ulog

__all__ = [
    "FitResult",
    "FlightLog",
    "IdentifiabilityError",
    "LogFormatError",
    "MissingMessageError",
    "ServoChannel",
    "ServoMappingError",
    "check_closed_loop",
    "fit_axis",
    "fit_log",
    "fit_roll",
    "fit_yaw",
    "flight_frame",
    "flightline_errors",
    "gains_from_fit",
    "image_error",
    "lateral_error",
    "load",
    "log_from_frame",
    "mission_from_targets",
    "nav_waypoints",
    "ratc_gains",
    "segment_stats",
    "write_ulog",
]
