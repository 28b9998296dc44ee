"""Benchmarks of the closed loop from Python (pytest-benchmark).

Run the timings with ``pytest tests/benchmarks --benchmark-only``; CI runs this file once
with ``--benchmark-disable`` (each benchmarked call is then made once and the assertions
still check the results). Figures are recorded in BENCHMARKS.md ("Closed loop").

Groups:
- ``closed_loop_flight``: the issue's 10-minute flight, ``Simulator(aerosonde, ratc(),
  circle(turns=None)).run(600)`` at dt = 0.01 (60,000 steps, every step recorded), and
  the same-process baseline: a minimal closed loop written in numpy (a trivial linear
  13-state model under state feedback, one RK4 step per control update), per step.
- ``closed_loop_batch``: ``wl.run_batch`` of N distinct aircraft (own gust seed, 3 m/s
  wind from the west plus light gusts), each flown 1 s (100 steps) further per call,
  recording one sample; ``extra_info["aircraft_steps"]`` is 100 N.

For orientation (quoted in issue 3, not measured here): the book's Python reference
simulator does about 4,000 closed-loop steps/s on this machine.
"""

from __future__ import annotations

import numpy as np
import pytest
import wingslevel as wl

DT = 0.01
FLIGHT_S = 600.0
BATCH_S = 1.0
BATCH_STEPS = round(BATCH_S / DT)
N_BATCH = [1, 16, 256, 4096]
BOOK_REFERENCE_STEPS_PER_S = 4000.0  # quoted from issue 3, not measured


def circle_sim(aerosonde: wl.Aircraft, wind: wl.Wind | None = None) -> wl.Simulator:
    return wl.Simulator(aerosonde, wl.autopilots.ratc(), wl.plans.circle(turns=None), wind, DT)


def gusty(seed: int) -> wl.Wind:
    return wl.Wind(steady_ned=(0.0, 3.0, 0.0), gusts="light", seed=seed)


# --- the 10-minute flight ---------------------------------------------------------------


@pytest.mark.benchmark(group="closed_loop_flight")
def test_flight_10_minutes(benchmark, aerosonde) -> None:
    sim = circle_sim(aerosonde)

    def fly() -> wl.FlightResult:
        sim.reset()
        return sim.run(FLIGHT_S)

    n = round(FLIGHT_S / DT)
    benchmark.extra_info["aircraft_steps"] = n
    r = benchmark(fly)
    assert r.end == "duration"  # an orbit for ever never finishes
    assert r.t.shape == (n,) and r.state.shape == (n, 13) and r.commands.shape == (n, 6)
    assert r.t[-1] == pytest.approx(FLIGHT_S)
    assert np.isfinite(r.state).all()
    # RATC holds the circle: wings near level, lateral error bounded once captured.
    late = r.t > 60.0
    assert np.abs(r.lateral_error[late]).max() < 80.0
    assert np.abs(r.altitude - 150.0).max() < 10.0
    # Deterministic: the same flight again, bit for bit.
    again = fly()
    np.testing.assert_array_equal(again.state, r.state)
    np.testing.assert_array_equal(again.lateral_error, r.lateral_error)


@pytest.mark.benchmark(group="closed_loop_flight")
def test_flight_10_minutes_record_every_100(benchmark, aerosonde) -> None:
    """The same flight keeping one sample a second: the recording's share of the cost."""
    sim = circle_sim(aerosonde)

    def fly() -> wl.FlightResult:
        sim.reset()
        return sim.run(FLIGHT_S, record_every=100)

    r = benchmark(fly)
    assert r.t.shape == (600,)
    full = circle_sim(aerosonde).run(FLIGHT_S)
    np.testing.assert_array_equal(r.state, full.state[99::100])


@pytest.mark.benchmark(group="closed_loop_flight")
def test_baseline_numpy_closed_loop_step(benchmark) -> None:
    """One step of a minimal closed loop in numpy: u = -K x, RK4 of x' = A x + B u."""
    rng = np.random.default_rng(0)
    a_mat = -0.1 * np.eye(13) + 0.05 * rng.standard_normal((13, 13))
    b_mat = rng.standard_normal((13, 4))
    k_mat = 0.1 * b_mat.T
    x0 = rng.standard_normal(13)

    def step(x: np.ndarray) -> np.ndarray:
        u = np.clip(-k_mat @ x, -1.0, 1.0)
        bu = b_mat @ u
        k1 = a_mat @ x + bu
        k2 = a_mat @ (x + 0.5 * DT * k1) + bu
        k3 = a_mat @ (x + 0.5 * DT * k2) + bu
        k4 = a_mat @ (x + DT * k3) + bu
        return x + (DT / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)

    benchmark.extra_info["aircraft_steps"] = 1
    out = benchmark(step, x0)
    assert out.shape == (13,)
    np.testing.assert_array_equal(out, step(x0))
    assert not np.array_equal(out, x0)


# --- batches -------------------------------------------------------------------------------

_FLEETS: dict[int, list[wl.Simulator]] = {}


def fleet(aerosonde: wl.Aircraft, n: int) -> list[wl.Simulator]:
    if n not in _FLEETS:
        _FLEETS[n] = [circle_sim(aerosonde, gusty(i)) for i in range(n)]
    return _FLEETS[n]


@pytest.mark.benchmark(group="closed_loop_batch")
@pytest.mark.parametrize("n", N_BATCH)
def test_run_batch(benchmark, aerosonde, n: int) -> None:
    sims = fleet(aerosonde, n)
    benchmark.extra_info["aircraft_steps"] = n * BATCH_STEPS
    # Timed: the fleet keeps flying, 1 s further per call, one sample kept per aircraft.
    out = benchmark(wl.run_batch, sims, BATCH_S, False, BATCH_STEPS)
    assert len(out) == n
    assert all(r.t.shape == (1,) and np.isfinite(r.state).all() for r in out)
    # Batched equals one by one, bit for bit, from the same starts.
    check = sorted({0, n // 2, n - 1})
    for i in range(n):
        sims[i].reset(seed=i)
    batched = wl.run_batch(sims, BATCH_S, False, 1)
    for i in check:
        one = circle_sim(aerosonde, gusty(i))
        one.reset(seed=i)
        single = one.run(BATCH_S, False, 1)
        np.testing.assert_array_equal(batched[i].state, single.state)
        np.testing.assert_array_equal(batched[i].wind_ned, single.wind_ned)
    if n > 1:  # distinct seeds give distinct gusts
        assert not np.array_equal(batched[0].wind_ned, batched[-1].wind_ned)
