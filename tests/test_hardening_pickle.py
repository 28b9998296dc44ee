"""Every core object pickles, and an unpickled object flies bit for bit like the original."""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import pickle

import gymnasium as gym
import numpy as np
import pytest
import wingslevel as wl
from wingslevel.envs import ImageSurveyEnv, ImageSurveyVectorEnv


def _rt(obj: object) -> object:
    return pickle.loads(pickle.dumps(obj))


@pytest.fixture(scope="module")
def ac() -> wl.Aircraft:
    return wl.Aircraft.preset("aerosonde")


def _same_flight(a: wl.FlightResult, b: wl.FlightResult) -> None:
    for k in ("t", "state", "inputs", "commands", "lateral_error", "wind_ned"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
    assert a.end == b.end


def test_aircraft_round_trip_is_equal(ac: wl.Aircraft) -> None:
    assert _rt(ac) == ac
    for name in wl.Aircraft.presets():
        a = wl.Aircraft.preset(name)
        assert _rt(a) == a


PLANS = {
    "figure_eight": lambda: wl.plans.figure_eight(side_m=600.0, center=(10.0, -5.0)),
    "circle": lambda: wl.plans.circle(radius_m=250.0, clockwise=False, turns=None),
    "rectangle": lambda: wl.plans.rectangle(heading_rad=0.3, repeat=True),
    "waypoints": lambda: wl.plans.waypoints([(0, 0), (500, 0), (500, 400)], fillet_radius_m=100),
    "dubins": lambda: wl.plans.dubins([(0, 0, 0), (600, 300, 1.5)]),
}


@pytest.mark.parametrize("kind", sorted(PLANS))
def test_plan_round_trip_has_equal_segments(kind: str) -> None:
    p = PLANS[kind]()
    q = _rt(p)
    assert q.segments() == p.segments()
    assert (q.label, q.altitude_m, q.airspeed_mps, q.start()) == (
        p.label,
        p.altitude_m,
        p.airspeed_mps,
        p.start(),
    )


def test_specs_winds_and_flights_round_trip_bit_for_bit(ac: wl.Aircraft) -> None:
    specs = [
        wl.autopilots.ratc(),
        wl.autopilots.aotc(slew_rate_rad_s=0.0872664626, roll_ki=0.1, course_compensation=True),
        wl.autopilots.blended(0.4, heading_wn=1.2, name="mine"),
        wl.autopilots.ratc(gains=dict(wl.autopilots.ratc().gains(ac)), roll_ki=0.2),
    ]
    winds = [
        wl.Wind((1.0, 3.0, 0.0), gusts="light", seed=4),
        wl.Wind.dryden((0.0, 2.0, 0.0), (200.0, 200.0, 50.0), (1.0, 1.0, 0.5), seed=9),
    ]
    for spec in specs:
        s2 = _rt(spec)
        assert (s2.name, s2.kappa, s2.slewing) == (spec.name, spec.kappa, spec.slewing)
        assert s2.gains(ac) == spec.gains(ac)
    for w in winds:
        w2 = _rt(w)
        assert (w2.steady_ned, w2.gusts, w2.seed) == (w.steady_ned, w.gusts, w.seed)
    plan = wl.plans.rectangle()
    for spec, w in zip(specs[:2], winds, strict=True):
        a = wl.Simulator(ac, spec, plan, w).run(40.0)
        b = wl.Simulator(_rt(ac), _rt(spec), _rt(plan), _rt(w)).run(40.0)
        _same_flight(a, b)


def test_trim_linear_model_dynamics_round_trip(ac: wl.Aircraft) -> None:
    t = wl.trim(ac, 25.0, radius=200.0)
    t2 = _rt(t)
    np.testing.assert_array_equal(t2.state, t.state)
    np.testing.assert_array_equal(t2.inputs, t.inputs)
    lm = wl.linear_model(ac, t)
    lm2 = _rt(lm)
    for a, b in zip(lm.lateral_ss(), lm2.lateral_ss(), strict=True):
        np.testing.assert_array_equal(a, b)
    d = wl.Dynamics(ac, dt=0.02)
    d2 = _rt(d)
    assert d2.dt == 0.02
    np.testing.assert_array_equal(d2.step(t.state, t.inputs), d.step(t.state, t.inputs))


def test_simulator_and_results_round_trip(ac: wl.Aircraft) -> None:
    w = wl.Wind((0.0, 3.0, 0.0), gusts="moderate", seed=3)
    sim = wl.Simulator(ac, wl.autopilots.aotc(), wl.plans.circle(), w, seed=11)
    copy = _rt(sim)
    a = sim.run(30.0)
    _same_flight(_rt(a), a)
    _same_flight(copy.run(30.0), a)
    # mid-flight: refused, not silently restarted
    with pytest.raises(TypeError, match="start of a flight"):
        pickle.dumps(sim)
    sim.reset(seed=5)
    again = _rt(sim)
    _same_flight(again.run(10.0), sim.run(10.0))


def test_environments_round_trip(ac: wl.Aircraft) -> None:
    env = ImageSurveyEnv(aircraft=ac, plan=wl.plans.circle(), wind_mps=2.0, max_episode_s=5.0)
    env2 = _rt(env)
    o1, _ = env.reset(seed=3)
    o2, _ = env2.reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
    a = np.full(env.action_space.shape, 0.1, dtype=np.float32)
    np.testing.assert_array_equal(env.step(a)[0], env2.step(a)[0])
    venv = ImageSurveyVectorEnv(num_envs=3, aircraft=ac, plan=wl.plans.circle())
    venv2 = _rt(venv)
    np.testing.assert_array_equal(venv.reset(seed=1)[0], venv2.reset(seed=1)[0])


def _make_env() -> gym.Env:
    return ImageSurveyEnv(
        aircraft=wl.Aircraft.preset("aerosonde"),
        autopilot=wl.autopilots.ratc(),
        plan=wl.plans.circle(radius_m=200.0),
        max_episode_s=2.0,
    )


def test_spawn_async_vector_env_with_object_options() -> None:
    """AsyncVectorEnv(context="spawn") pickles the env factories and their objects."""
    venv = gym.vector.AsyncVectorEnv([_make_env, _make_env], context="spawn")
    try:
        obs, _ = venv.reset(seed=0)
        local = _make_env()
        o0, _ = local.reset(seed=0)
        np.testing.assert_array_equal(obs[0], o0)
        obs, *_ = venv.step(np.zeros((2, *local.action_space.shape), dtype=np.float32))
        assert np.all(np.isfinite(obs))
    finally:
        venv.close()


def _fly(sims: list[wl.Simulator]) -> list[wl.FlightResult]:
    return wl.run_batch(sims, 20.0)


def test_spawn_process_pool_runs_run_batch_bit_identically(ac: wl.Aircraft) -> None:
    def make() -> list[wl.Simulator]:
        w = wl.Wind((0.0, 3.0, 0.0), gusts="light", seed=2)
        return [wl.Simulator(ac, wl.autopilots.ratc(), wl.plans.rectangle(), w) for _ in range(2)]

    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
        remote = pool.submit(_fly, make()).result(timeout=120)
    for a, b in zip(remote, _fly(make()), strict=True):
        _same_flight(a, b)


def test_plan_from_legs_round_trip() -> None:
    from wingslevel import _core

    legs = [
        {
            "kind": "line",
            "start": (0.0, 0.0),
            "end": (600.0, 0.0),
            "altitude_m": 150.0,
            "airspeed_mps": 25.0,
            "seq": 1,
            "imaging": True,
        },
        {
            "kind": "line",
            "start": (600.0, 300.0),
            "end": (0.0, 300.0),
            "altitude_m": 150.0,
            "airspeed_mps": 25.0,
            "seq": 2,
            "imaging": True,
        },
    ]
    plan, _ = _core.plan_legs(legs)
    again = _rt(plan)
    assert isinstance(again, type(plan))
    assert again.segments() == plan.segments()


@pytest.mark.parametrize("change", ["set_plan", "set_wind", "set_gains", "set_autopilot"])
def test_simulator_changed_after_construction_is_refused(ac: wl.Aircraft, change: str) -> None:
    """A set_* call at time 0 leaves the construction arguments stale: pickling must refuse
    instead of rebuilding the simulator as it was built."""
    sim = wl.Simulator(ac, wl.autopilots.aotc(), wl.plans.circle(), None, seed=1)
    calls = {
        "set_plan": lambda: sim.set_plan(wl.plans.rectangle()),
        "set_wind": lambda: sim.set_wind(wl.Wind((0.0, 5.0, 0.0))),
        "set_gains": lambda: sim.set_gains({"roll_kp": 0.5}),
        "set_autopilot": lambda: sim.set_autopilot(wl.autopilots.ratc()),
    }
    pickle.dumps(sim)  # as built: pickles
    calls[change]()
    assert sim.time == 0.0
    with pytest.raises(TypeError, match=f"changed by {change}"):
        pickle.dumps(sim)
