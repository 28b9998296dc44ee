"""Benchmarks of the open-loop stepper from Python (pytest-benchmark).

Run the timings with ``pytest tests/benchmarks --benchmark-only``; CI runs this file once
with ``--benchmark-disable`` (every benchmarked call is then made once and the assertions
still check the results). Figures are recorded in BENCHMARKS.md.

Groups:
- ``step``: ``Dynamics.step`` per call (13-vector in, 13-vector out), against two numpy
  "do-nothing" baselines in the same process: ``np.add`` on a 13-vector and one RK4 step of
  a trivial linear 13-state model written in numpy.
- ``step_batch``: one step of N aircraft, N = 1, 256, 4096, 65536, into a new array or in
  place; ``extra_info["aircraft_steps"]`` is N, so aircraft-steps/s = N / time.
"""

from __future__ import annotations

import numpy as np
import pytest
import wingslevel

N_BATCH = [1, 256, 4096, 65536]


@pytest.fixture(scope="module")
def dyn() -> wingslevel.Dynamics:
    return wingslevel.Dynamics(wingslevel.Aircraft.preset("aerosonde"), 0.01)


@pytest.fixture(scope="module")
def trimmed(dyn: wingslevel.Dynamics) -> wingslevel.Trim:
    return wingslevel.trim(dyn.aircraft, 25.0)


def fleet(trimmed: wingslevel.Trim, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """N distinct aircraft near the 25 m/s trim: states (N, 13), inputs (N, 4), winds (N, 3)."""
    k = np.arange(n, dtype=np.float64)
    states = np.tile(trimmed.state, (n, 1))
    states[:, 0] = 10.0 * k
    states[:, 4] = 0.5 * np.sin(0.37 * k)
    states[:, 10] = 0.2 * np.cos(0.11 * k)
    inputs = np.tile(trimmed.inputs, (n, 1))
    inputs[:, 1] += 0.02 * np.sin(0.7 * k)
    winds = np.column_stack([np.cos(0.3 * k), np.full(n, 3.0), -0.1 * np.sqrt(k)])
    return states, inputs, winds


def sample_rows(n: int) -> np.ndarray:
    """Rows checked against ``step``: all of a small batch, a spread sample of a large one."""
    if n <= 256:
        return np.arange(n)
    rng = np.random.default_rng(2)
    return np.unique(np.concatenate([[0, 255, 256, n // 2, n - 1], rng.integers(0, n, 64)]))


# --- single step -------------------------------------------------------------------------


@pytest.mark.benchmark(group="step")
def test_step(benchmark, dyn, trimmed) -> None:
    x, u = trimmed.state, trimmed.inputs
    out = benchmark(dyn.step, x, u)
    assert out.shape == (13,)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, dyn.step(x, u))
    # Trimmed: one step of 0.01 s flies 0.25 m north and changes little else.
    assert out[0] == pytest.approx(0.25, rel=1e-3)
    np.testing.assert_allclose(out[3:], x[3:], atol=1e-6)


@pytest.mark.benchmark(group="step")
def test_step_wind(benchmark, dyn, trimmed) -> None:
    x, u = trimmed.state, trimmed.inputs
    wind = np.array([0.0, 3.0, 0.0])
    out = benchmark(dyn.step, x, u, wind)
    np.testing.assert_array_equal(out, dyn.step(x, u, wind))
    assert not np.array_equal(out, dyn.step(x, u))


@pytest.mark.benchmark(group="step")
def test_baseline_numpy_add(benchmark) -> None:
    """The do-nothing floor of a numpy call on a 13-vector."""
    a = np.linspace(0.0, 1.0, 13)
    b = np.ones(13)
    out = benchmark(np.add, a, b)
    np.testing.assert_array_equal(out, a + 1.0)


@pytest.mark.benchmark(group="step")
def test_baseline_numpy_rk4(benchmark) -> None:
    """One RK4 step of a trivial linear 13-state model x' = A x, written in numpy."""
    rng = np.random.default_rng(0)
    a_mat = -np.eye(13) + 0.01 * rng.standard_normal((13, 13))
    x0 = rng.standard_normal(13)
    dt = 0.01

    def rk4(x: np.ndarray) -> np.ndarray:
        k1 = a_mat @ x
        k2 = a_mat @ (x + 0.5 * dt * k1)
        k3 = a_mat @ (x + 0.5 * dt * k2)
        k4 = a_mat @ (x + dt * k3)
        return x + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)

    out = benchmark(rk4, x0)
    # Fourth order: matches the matrix exponential to ~dt^5.
    w, v = np.linalg.eig(a_mat * dt)
    exact = (v @ np.diag(np.exp(w)) @ np.linalg.inv(v) @ x0).real
    np.testing.assert_allclose(out, exact, atol=1e-10)


# --- batches -----------------------------------------------------------------------------


@pytest.mark.benchmark(group="step_batch")
@pytest.mark.parametrize("n", N_BATCH)
def test_step_batch_new_array(benchmark, dyn, trimmed, n: int) -> None:
    states, inputs, winds = fleet(trimmed, n)
    before = states.copy()
    benchmark.extra_info["aircraft_steps"] = n
    out = benchmark(dyn.step_batch, states, inputs, winds)
    assert out.shape == (n, 13)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(states, before)  # input untouched
    for i in sample_rows(n):
        np.testing.assert_array_equal(out[i], dyn.step(states[i], inputs[i], winds[i]))


@pytest.mark.benchmark(group="step_batch")
@pytest.mark.parametrize("n", N_BATCH)
def test_step_batch_inplace(benchmark, dyn, trimmed, n: int) -> None:
    states, inputs, _ = fleet(trimmed, n)
    # Correctness on a copy first: in place equals the new-array form, row for row.
    check = states.copy()
    ret = dyn.step_batch(check, inputs, inplace=True)
    assert ret is check
    np.testing.assert_array_equal(check, dyn.step_batch(states, inputs))
    for i in sample_rows(n):
        np.testing.assert_array_equal(check[i], dyn.step(states[i], inputs[i]))
    # Timed: the fleet keeps flying in the same buffer, step after step.
    buf = states.copy()
    benchmark.extra_info["aircraft_steps"] = n
    ret = benchmark(dyn.step_batch, buf, inputs, inplace=True)
    assert ret is buf
    assert buf.shape == (n, 13)
    assert np.isfinite(buf).all()
    assert not np.array_equal(buf, states)
