"""Exceptions of the flight-log subpackage.

The project-wide classes live in :mod:`wingslevel.errors`; when that module is not
available (the subpackage used or tested on its own) local classes with exactly the same
names and bases are defined instead, so ``except LogFormatError`` works either way.
"""

from __future__ import annotations

try:  # pragma: no cover - depends on which parts of the package are installed
    from wingslevel.errors import (  # type: ignore[import-not-found, unused-ignore]
        LogFormatError,
        ParameterError,
        WingslevelError,
    )
except ImportError:  # pragma: no cover - exercised when the subpackage stands alone

    class WingslevelError(Exception):  # type: ignore[no-redef]
        """Base class of every error raised by wingslevel."""

    class LogFormatError(ValueError, WingslevelError):  # type: ignore[no-redef]
        """A flight log that cannot be read: unreadable, truncated or corrupt."""

    class ParameterError(ValueError, WingslevelError):  # type: ignore[no-redef]
        """An invalid parameter value."""


class MissingMessageError(LogFormatError):
    """The log lacks the message type(s) a requested quantity needs.

    Parameters
    ----------
    message : str
        Human-readable explanation.
    message_types : tuple of str
        The MAVLink / DataFlash message types that would have provided the quantity.
    """

    def __init__(self, message: str, message_types: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.message_types = tuple(message_types)


class ServoMappingError(ParameterError):
    """A servo channel whose function is unknown or cannot be used.

    Parameters
    ----------
    message : str
        Human-readable explanation.
    channel : int
        The 1-based output channel concerned.
    """

    def __init__(self, message: str, channel: int) -> None:
        super().__init__(message)
        self.channel = channel


class IdentifiabilityError(WingslevelError, ArithmeticError):
    """Data that cannot identify the requested model (see ``FitResult.reasons``)."""


__all__ = [
    "IdentifiabilityError",
    "LogFormatError",
    "MissingMessageError",
    "ParameterError",
    "ServoMappingError",
    "WingslevelError",
]
