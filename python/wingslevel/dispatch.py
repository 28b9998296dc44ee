"""The instruction-set level that the Rust core's lane code runs on.

The core compiles its RK4, gusts, air data, control laws and filters once per level (SSE2,
the x86-64 baseline; AVX2; AVX-512) and picks one at run time: AVX2 where the processor has
it, else SSE2 (AVX-512 only when forced, as it was measured slower). Every level performs the
same IEEE operations in the same order, with no fused multiply-add, so **results are
bit-identical on every level and every machine**; only the speed differs. A sweep spread
over machines with different processors therefore agrees bit for bit, and forcing a level
is a way to check that, or to compare speeds.

The level can also be forced before the first flight by the environment variable
``WINGSLEVEL_ISA`` (``sse2``, ``avx2``, ``avx512`` or ``auto``; an unknown value, or a level
the processor lacks, means ``auto``). :func:`set_isa` overrides it and refuses what it cannot
honour.

Examples
--------
>>> import wingslevel as wl
>>> wl.isa() in wl.isa_levels()
True
>>> wl.set_isa("sse2")  # every later flight of this process on the baseline
>>> wl.isa()
'sse2'
>>> wl.set_isa(None)  # back to WINGSLEVEL_ISA or the preferred level
"""

from __future__ import annotations

import warnings

from wingslevel import _core
from wingslevel.errors import WingslevelTypeError, WingslevelWarning

__all__ = ["isa", "isa_levels", "set_isa"]


def _check_environment() -> None:
    """Warn once, at import, when ``WINGSLEVEL_ISA`` asks for what the core cannot honour
    (the core then uses the preferred level without a word)."""
    problem = _core.isa_env_problem()
    if problem is not None:
        warnings.warn(problem, WingslevelWarning, stacklevel=2)


_check_environment()


def isa() -> str:
    """The level the core runs on now.

    Returns
    -------
    str
        ``"sse2"``, ``"avx2"`` or ``"avx512"``.
    """
    return _core.isa_active()


def isa_levels() -> list[str]:
    """The levels this processor can run, lowest first.

    Returns
    -------
    list of str
        Always starts with ``"sse2"`` (on processors other than x86-64, the portable code
        carries that name and is the only level).
    """
    return _core.isa_levels()


def set_isa(isa: str | None) -> None:
    """Force the level for the whole process, or release it.

    Results do not depend on the level (see the module notes), only the speed does. The
    setting is process-wide and applies from the next step on, also to simulators and
    environments built before it.

    Parameters
    ----------
    isa : str or None
        ``"sse2"``, ``"avx2"`` or ``"avx512"`` (any case), one of :func:`isa_levels`;
        ``None`` goes back to ``WINGSLEVEL_ISA``, or to the preferred level.

    Raises
    ------
    ParameterError
        For an unknown name, or a level this processor lacks (the message lists the
        levels it has).
    WingslevelTypeError
        If `isa` is neither a string nor ``None``.
    """
    if isa is not None and not isinstance(isa, str):
        raise WingslevelTypeError(
            f"`isa` must be a level name (str) or None, got {type(isa).__name__}"
        )
    _core.set_isa(isa)
