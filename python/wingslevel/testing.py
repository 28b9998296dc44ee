"""Test helpers for users' own pytest suites: fixtures and assertions.

Enable the fixtures in a ``conftest.py``::

    pytest_plugins = ["wingslevel.testing"]

Fixtures (all session-scoped, so cheap to use in many tests):

- ``wl_aircraft``: the Aerosonde preset;
- ``wl_trim``: its wings-level trim at 25 m/s;
- ``wl_flight``: a 20 s seeded RATC flight of a rectangle in a 3 m/s crosswind with light
  gusts (seed 1), the same bits on every run.

Assertions (plain functions, usable without pytest):

- :func:`assert_flights_equal`: two flights bit-identical (or within tolerances);
- :func:`assert_trim_holds`: a trim is an equilibrium (derivatives, and a short flight);
- :func:`assert_within_paper`: a flight's statistics within a factor of the paper's tables.

This module needs pytest (a test dependency), which it imports.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pytest

import wingslevel as wl
from wingslevel.conventions import ESTIMATE_COLUMNS, HISTORY_COLUMNS

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "assert_flights_equal",
    "assert_trim_holds",
    "assert_within_paper",
    "wl_aircraft",
    "wl_flight",
    "wl_trim",
]

_ARRAYS = (*HISTORY_COLUMNS, *ESTIMATE_COLUMNS, "beta_est")
#: The other fields of a flight, compared with ``==``.
_OTHERS = ("end", "autopilot", "plan", "aircraft", "command_names", "segments", "events")


def assert_flights_equal(
    a: wl.FlightResult, b: wl.FlightResult, *, rtol: float = 0.0, atol: float = 0.0
) -> None:
    """Assert two flights are equal: every field (histories, estimated columns, end
    reason, names, segments and events).

    Parameters
    ----------
    a, b : FlightResult
        The flights.
    rtol, atol : float
        Tolerances for the float histories; the default 0 asks for identical bits (the
        determinism guarantee: same inputs and seed, same results).

    Raises
    ------
    AssertionError
        Naming the first field that differs, the first sample and the largest difference.
    """
    for name in _OTHERS:
        va, vb = getattr(a, name), getattr(b, name)
        if va != vb:
            raise AssertionError(f"flights differ in `{name}`: {va!r} != {vb!r}")
    for name in _ARRAYS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        if x.shape != y.shape:
            raise AssertionError(f"flights differ in `{name}` shape: {x.shape} != {y.shape}")
        if x.dtype != y.dtype:
            raise AssertionError(f"flights differ in `{name}` dtype: {x.dtype} != {y.dtype}")
        if (rtol == 0.0 and atol == 0.0) or x.dtype.kind not in "fc":
            same = (x == y) | (np.isnan(x) & np.isnan(y)) if x.dtype.kind == "f" else x == y
        else:
            same = np.isclose(x, y, rtol=rtol, atol=atol, equal_nan=True)
        if not np.all(same):
            bad = np.argwhere(~same)
            first = tuple(int(i) for i in bad[0])
            diff = np.max(np.abs(x.astype(float) - y.astype(float)))
            raise AssertionError(
                f"flights differ in `{name}` at {len(bad)} place(s), first {first} "
                f"(t = {float(a.t[first[0]]):.3f} s): {x[first]!r} != {y[first]!r}; "
                f"largest difference {diff:.3g}"
            )


def assert_trim_holds(
    aircraft: wl.Aircraft,
    trim: wl.Trim,
    *,
    tol: float = 1e-6,
    seconds: float = 2.0,
    drift: float = 0.05,
    dt: float = 0.01,
) -> None:
    """Assert a trim is an equilibrium of the aircraft.

    Two checks: the body accelerations and angular accelerations at the trim state
    (``Dynamics.derivatives``, entries 3..5 and 10..12) are below ``tol`` (m/s^2, rad/s^2),
    and ``seconds`` of open-loop flight from it keep the airspeed within ``drift`` m/s and
    the body rates within ``drift`` rad/s of their trim values.

    Parameters
    ----------
    aircraft : Aircraft
        The aircraft the trim is for.
    trim : Trim
        From :func:`wingslevel.trim`.
    tol : float
        Largest acceleration allowed at the trim point.
    seconds : float
        Length of the open-loop check flight, s.
    drift : float
        Largest change of airspeed (m/s) and body rates (rad/s) over that flight.
    dt : float
        Integration step, s.

    Raises
    ------
    AssertionError
        Naming the worst derivative or drift.
    """
    d = wl.Dynamics(aircraft, dt=dt)
    x0 = np.asarray(trim.state, dtype=float)
    u = np.asarray(trim.inputs, dtype=float)
    xdot = d.derivatives(x0, u)
    acc = np.concatenate([xdot[3:6], xdot[10:13]])
    names = ["u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot"]
    k = int(np.argmax(np.abs(acc)))
    if not abs(acc[k]) <= tol:
        raise AssertionError(
            f"trim at va = {trim.va:g} m/s is not an equilibrium: {names[k]} = {acc[k]:.3g} "
            f"(> {tol:g})"
        )
    x = x0.copy()
    va0 = d.air_data(x0)[0]
    for _ in range(max(1, round(seconds / dt))):
        x = d.step(x, u)
    va = d.air_data(x)[0]
    if not abs(va - va0) <= drift:
        raise AssertionError(
            f"airspeed drifts from {va0:.3f} to {va:.3f} m/s in {seconds:g} s from trim"
        )
    dw = np.abs(x[10:13] - x0[10:13])
    if not np.all(dw <= drift):
        raise AssertionError(f"body rates drift by {dw.max():.3g} rad/s in {seconds:g} s from trim")


def assert_within_paper(
    result: wl.FlightResult | pd.DataFrame,
    flight: int,
    *,
    controller: str | None = None,
    segment: str = "whole",
    columns: Sequence[str] = ("img450_rms_m", "roll_std_deg"),
    factor: float = 2.0,
) -> None:
    """Assert a flight's statistics are within ``factor`` of the paper's flight tables.

    Each column must lie in ``[paper / factor, paper * factor]`` (use spread-type columns:
    standard deviations and RMS values; means may be near zero and change sign).

    Parameters
    ----------
    result : FlightResult or DataFrame
        A flight, or its ``stats()`` table (paper sign convention).
    flight : int
        The paper's flight plan: 1 (figure eight), 2 (circle), 3 (rectangle).
    controller : {"AOTC", "RATC"}, optional
        Default: the flight's autopilot name.
    segment : str
        The paper's row (``"whole"``; flight 1 has ``"first_half"`` / ``"second_half"``)
        and the stats row compared with it.
    columns : sequence of str
        Columns of ``paper_flight_tables.csv`` to compare.
    factor : float
        Allowed ratio (> 1).

    Raises
    ------
    AssertionError
        Listing every column outside its band with the paper's value and the flight's.
    ArgumentError
        For an unknown flight / controller / segment / column, or ``factor <= 1``.
    """
    from wingslevel.compare import paper_tables
    from wingslevel.errors import ArgumentError

    if not (math.isfinite(factor) and factor > 1.0):
        raise ArgumentError(f"`factor` must be a finite ratio > 1, got {factor}")
    if isinstance(result, wl.FlightResult):
        controller = controller or result.autopilot
        stats = result.stats(convention="paper")  # set beside the paper: its sign
    else:
        stats = result
    if controller is None:
        raise ArgumentError("`controller` is needed when `result` is a stats table")
    paper = paper_tables()
    rows = paper[
        (paper["flight"] == flight)
        & (paper["controller"] == controller.upper())
        & (paper["segment"] == segment)
    ]
    if rows.empty:
        have = sorted(set(zip(paper["flight"], paper["segment"], paper["controller"], strict=True)))
        raise ArgumentError(
            f"no paper row for flight {flight!r}, segment {segment!r}, controller "
            f"{controller!r}; the rows are {have}"
        )
    got_rows = stats[stats["segment"] == segment]
    if got_rows.empty:
        raise ArgumentError(
            f"`segment` = {segment!r} is not in the flight's stats (has {list(stats['segment'])})"
        )
    bad = []
    for col in columns:
        if col not in paper.columns or col not in stats.columns:
            raise ArgumentError(f"`columns`: {col!r} is not a column of both tables")
        ref = float(rows[col].iloc[0])
        got = float(got_rows[col].iloc[0])
        lo, hi = sorted((ref / factor, ref * factor))
        if not lo <= got <= hi:
            bad.append(f"{col}: {got:.4g} not in [{lo:.4g}, {hi:.4g}] (paper {ref:g})")
    if bad:
        raise AssertionError(
            f"flight {flight} {controller} {segment} outside a factor {factor:g} of the "
            "paper: " + "; ".join(bad)
        )


@pytest.fixture(scope="session")
def wl_aircraft() -> wl.Aircraft:
    """The Aerosonde preset."""
    return wl.Aircraft.preset("aerosonde")


@pytest.fixture(scope="session")
def wl_trim(wl_aircraft: wl.Aircraft) -> wl.Trim:
    """The Aerosonde's wings-level trim at 25 m/s."""
    return wl.trim(wl_aircraft, 25.0)


@pytest.fixture(scope="session")
def wl_flight(wl_aircraft: wl.Aircraft) -> wl.FlightResult:
    """A 20 s seeded RATC rectangle in a 3 m/s crosswind with light gusts (seed 1)."""
    wind = wl.Wind((0.0, 3.0, 0.0), "light", seed=1)
    sim = wl.Simulator(wl_aircraft, wl.autopilots.ratc(), wl.plans.rectangle(), wind)
    return sim.run(20.0)
