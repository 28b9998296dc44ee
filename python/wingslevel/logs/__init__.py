"""Flight logs: load autopilot logs, measure flight-line and image errors, fit models."""

from __future__ import annotations

from ._errors import (
    IdentifiabilityError,
    LogFormatError,
    MissingMessageError,
    ServoMappingError,
)
from .load import FlightLog, load
from .mission import mission_from_targets, nav_waypoints
from .servo import ServoChannel

__all__ = [
    "FlightLog",
    "IdentifiabilityError",
    "LogFormatError",
    "MissingMessageError",
    "ServoChannel",
    "ServoMappingError",
    "load",
    "mission_from_targets",
    "nav_waypoints",
]
