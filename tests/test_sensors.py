"""Sensors, estimator and servo dynamics through the Python API."""

from __future__ import annotations

import numpy as np
import pytest
import wingslevel as wl
from wingslevel.testing import assert_flights_equal


@pytest.fixture(scope="module")
def setup() -> tuple[wl.Aircraft, wl.Plan, wl.Wind]:
    return (
        wl.Aircraft.preset("aerosonde"),
        wl.plans.rectangle(),
        wl.Wind((0.0, 3.0, 0.0), gusts="light", seed=2),
    )


def test_ideal_sensors_are_the_flight_without_them(setup) -> None:
    ac, plan, w = setup
    a = wl.Simulator(ac, wl.autopilots.ratc(), plan, w).run(40.0, False)
    b = wl.Simulator(ac, wl.autopilots.ratc(), plan, w, sensors="ideal").run(40.0, False)
    assert np.array_equal(a.state, b.state) and np.array_equal(a.inputs, b.inputs)
    # without sensors the estimate is the truth, and the paper's beta is course - heading
    assert np.array_equal(b.est_euler, b.euler)
    want = np.angle(np.exp(1j * (b.chi - b.euler[:, 2])))
    assert np.allclose(b.beta_est, want)


def test_vn200_flight_carries_truth_and_estimate(setup) -> None:
    ac, plan, w = setup
    r = wl.Simulator(ac, wl.autopilots.ratc(), plan, w, sensors="vn200").run(60.0, False)
    n = len(r.t)
    assert r.est_euler.shape == (n, 3) and r.est_position.shape == (n, 3)
    assert r.beta_est.shape == (n,)
    roll_err = np.degrees(r.euler[:, 0] - r.est_euler[:, 0])
    assert 0.0 < np.sqrt(np.mean(roll_err**2)) < 1.0
    pos_err = np.hypot(*(r.state[:, :2] - r.est_position[:, :2]).T)
    assert 0.0 < pos_err.mean() < 10.0
    est = r.stats(source="estimate", start_s=20.0)
    tru = r.stats(source="truth", start_s=20.0)
    assert list(est.columns) == list(tru.columns)
    assert not np.allclose(est["lat_std_m"], tru["lat_std_m"])
    with pytest.raises(ValueError, match="source"):
        r.stats(source="onboard")  # type: ignore[arg-type]


def test_batch_with_sensors_equals_single_runs(setup) -> None:
    ac, plan, w = setup
    sims = [wl.Simulator(ac, wl.autopilots.ratc(), plan, w, sensors="hobby") for _ in range(3)]
    batch = wl.run_batch(sims, 20.0, False)
    one = wl.Simulator(ac, wl.autopilots.ratc(), plan, w, sensors="hobby").run(20.0, False)
    for r in batch:
        assert np.array_equal(r.state, one.state)
        assert np.array_equal(r.est_euler, one.est_euler)


@pytest.mark.parametrize("mix", ["all", "mixed"])
def test_thinned_batch_with_sensors_equals_single_runs_field_by_field(setup, mix: str) -> None:
    """Short histories of flights with sensors come stacked with their estimated columns
    (``all``); a batch that mixes sensors and none comes flight by flight (``mixed``).
    Either way every field of every result is the single run's."""
    ac, plan, w = setup
    presets = ["vn200", "hobby", "vn200"] if mix == "all" else ["vn200", "ideal", "hobby"]

    def make() -> list[wl.Simulator]:
        return [wl.Simulator(ac, wl.autopilots.ratc(), plan, w, sensors=p) for p in presets]

    batch = wl.run_batch(make(), 12.0, False, record_every=10)
    singles = [s.run(12.0, False, record_every=10) for s in make()]
    for b, one in zip(batch, singles, strict=True):
        assert_flights_equal(b, one)
    # the estimate is not the truth with sensors
    assert not np.array_equal(batch[0].est_euler, batch[0].euler)
    assert not np.array_equal(batch[2].est_position, batch[2].state[:, :3])


def test_actuators_change_the_flight_and_refuse_bad_values(setup) -> None:
    ac, plan, w = setup
    a = wl.Simulator(ac, wl.autopilots.aotc(), plan, w).run(20.0, False)
    servo = wl.Actuators(tau_s=0.08, rate_limit_deg_s=60.0, delay_s=0.03, limit_deg=25.0)
    b = wl.Simulator(ac, wl.autopilots.aotc(), plan, w, actuators=servo).run(20.0, False)
    assert not np.array_equal(a.inputs, b.inputs)
    # surface rates never exceed the limit (the recorded inputs are what the servos did)
    rate = np.abs(np.diff(b.inputs[:, :3], axis=0)) / 0.01
    assert rate.max() <= np.radians(60.0) * (1 + 1e-9)
    assert np.abs(b.inputs[:, :3]).max() <= np.radians(25.0) + 1e-12
    with pytest.raises(ValueError, match="tau_s"):
        wl.Actuators(tau_s=-1.0)
    with pytest.raises(ValueError, match="sensors"):
        wl.Simulator(ac, wl.autopilots.aotc(), plan, w, sensors="perfect")


def test_custom_sensor_suite(setup) -> None:
    ac, plan, w = setup
    suite = wl.Sensors("hobby", gps_rate_hz=1.0, gps_latency_s=0.2)
    assert suite.preset == "hobby"
    r = wl.Simulator(ac, wl.autopilots.aotc(), plan, w, sensors=suite).run(20.0, False)
    h = wl.Simulator(ac, wl.autopilots.aotc(), plan, w, sensors="hobby").run(20.0, False)
    assert r.est_euler.shape == h.est_euler.shape
    assert not np.array_equal(r.est_position, h.est_position)
    with pytest.raises(ValueError, match=r"gps\.rate_hz"):
        wl.Sensors("vn200", gps_rate_hz=0.0)
    with pytest.raises(ValueError, match="preset"):
        wl.Sensors("ideal")


def test_chapter8_estimator_is_selectable_and_flies(setup) -> None:
    ac, plan, w = setup
    s8 = wl.Sensors("vn200", estimator="beard_ch8")
    assert s8.estimator == "beard_ch8" and wl.Sensors("vn200").estimator == "es_ekf"
    r8 = wl.Simulator(ac, wl.autopilots.aotc(), plan, w, sensors=s8).run(60.0, False)
    re = wl.Simulator(ac, wl.autopilots.aotc(), plan, w, sensors="vn200").run(60.0, False)
    # another filter, another estimate (same sensors and seed)
    assert not np.array_equal(r8.est_euler, re.est_euler)
    # the book's filter gives the autopilot beta = 0 (its assumption), so the recorded
    # estimate's attitude still tracks the truth within a few degrees on AOTC
    roll_err = np.degrees(r8.euler[20:, 0] - r8.est_euler[20:, 0])
    assert np.sqrt(np.mean(roll_err**2)) < 3.0
    with pytest.raises(ValueError, match="estimator"):
        wl.Sensors("vn200", estimator="kalman")


def test_profile_selects_the_estimator() -> None:
    p = wl.profiles.load("paper/flight2").replace(**{"sensors.estimator": "beard_ch8"})
    s = wl.profiles.sensors_for(p)
    assert isinstance(s, wl.Sensors) and s.estimator == "beard_ch8"
    with pytest.raises(ValueError, match="estimator"):
        wl.profiles.load("paper/flight2").replace(**{"sensors.estimator": "kalman"})
