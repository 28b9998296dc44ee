"""Gymnasium environments: ``wingslevel/ImageSurvey-v0`` and its native vector env."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import wingslevel
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from wingslevel.envs import OBS_NAMES, ImageSurveyEnv, ImageSurveyVectorEnv

ENV_ID = "wingslevel/ImageSurvey-v0"


def test_make_returns_the_env_and_check_env_passes() -> None:
    env = gym.make(ENV_ID)
    assert isinstance(env.unwrapped, ImageSurveyEnv)
    check_env(env.unwrapped)  # warnings are errors (pyproject filterwarnings)
    for mode, n in (("all", 4), ("assisted", 2)):
        e = gym.make(ENV_ID, action_mode=mode, plan="circle", gusts="light", wind_mps=3.0)
        assert e.action_space.shape == (n,)
        check_env(e.unwrapped)


def test_observation_names_and_bounds_are_finite() -> None:
    env = ImageSurveyEnv()
    assert env.OBS_NAMES == OBS_NAMES
    assert len(OBS_NAMES) == env.observation_space.shape[0] == 19
    assert env.observation_space.dtype == np.float32
    assert np.all(np.isfinite(env.observation_space.low))
    assert np.all(np.isfinite(env.observation_space.high))
    i = OBS_NAMES.index("lateral_error")
    assert env.observation_space.high[i] == pytest.approx(100.0)


@pytest.mark.parametrize("mode", ["lateral", "all", "assisted"])
def test_random_rollouts_stay_in_the_box(mode: str) -> None:
    env = gym.make(ENV_ID, action_mode=mode, gusts="moderate", wind_mps=5.0, plan="rectangle")
    space = env.observation_space
    env.action_space.seed(3)
    obs, _ = env.reset(seed=3)
    episodes, steps = 0, 0
    while steps < 4000:
        assert obs.dtype == np.float32 and np.all(np.isfinite(obs)) and space.contains(obs)
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        steps += 1
        assert np.isfinite(r)
        assert isinstance(info["lateral_error"], float) and isinstance(info["segment"], int)
        assert info["segment_kind"] in ("line", "fillet", "orbit")
        if term or trunc:
            episodes += 1
            obs, _ = env.reset()
    assert space.contains(obs)
    if mode != "assisted":
        assert episodes >= 1  # random surfaces lose control (the assisted autopilot copes)


# entries of the observation recomputed here from the raw state, independently of observe()
_RAW = ("phi", "theta", "p", "q", "r", "va", "alpha", "beta", "lateral_error", "image_error")


def _raw_observation(env: ImageSurveyEnv, info: dict, wind_ned: tuple) -> dict[str, float]:
    """The unclipped values behind the observation, from ``env.state`` and ``info``.

    Euler angles from the quaternion (scalar first), air data from ``Dynamics.air_data`` in
    the steady wind, lateral and image error from ``info`` (documented as unclipped).
    """
    x = env.state
    e0, e1, e2, e3 = x[6:10]
    phi = math.atan2(2 * (e0 * e1 + e2 * e3), e0**2 + e3**2 - e1**2 - e2**2)
    theta = math.asin(max(-1.0, min(1.0, 2 * (e0 * e2 - e1 * e3))))
    va, alpha, beta = _DYN.air_data(x, wind_ned)
    return dict(
        zip(
            _RAW,
            (phi, theta, *x[10:13], va, alpha, beta, info["lateral_error"], info["image_error"]),
            strict=True,
        )
    )


_DYN = wingslevel.Dynamics(wingslevel.Aircraft.preset("aerosonde"))


def test_raw_observations_in_controlled_flight_lie_inside_the_bounds() -> None:
    """The box is wide enough: flown by the autopilot, no raw value needs clipping.

    Checked on the values before clipping (recomputed from the state), so the test can
    fail: a too-narrow bound, or an observation that is not the quantity it names.
    """
    env = ImageSurveyEnv(plan="rectangle", wind_mps=3.0, action_mode="assisted")
    lo, hi = env.observation_space.low, env.observation_space.high
    idx = [OBS_NAMES.index(n) for n in _RAW]
    obs, info = env.reset(seed=4)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(1500):
        raw = _raw_observation(env, info, (0.0, 3.0, 0.0))
        for name, k in zip(_RAW, idx, strict=True):
            assert lo[k] < raw[name] < hi[k], (name, raw[name], lo[k], hi[k])
            # inside the box the observation is the raw value (to float32)
            assert obs[k] == pytest.approx(raw[name], rel=1e-5, abs=1e-5), name
        obs, _, term, trunc, info = env.step(zero)
        if term or trunc:
            break


def test_raw_values_outside_the_bounds_are_clipped_or_terminate() -> None:
    """With random surfaces the raw values do leave the box; then the observation sits on
    the bound (never NaN, never past it), and leaving the tube terminates."""
    env = ImageSurveyEnv(
        plan="rectangle", wind_mps=5.0, gusts="none", action_mode="lateral", tube_m=15.0
    )
    lo, hi = env.observation_space.low, env.observation_space.high
    idx = [OBS_NAMES.index(n) for n in _RAW]
    env.action_space.seed(0)
    outside = 0
    obs, info = env.reset(seed=0)
    for _ in range(3000):
        obs, _, term, trunc, info = env.step(env.action_space.sample())
        raw = _raw_observation(env, info, (0.0, 5.0, 0.0))
        for name, k in zip(_RAW, idx, strict=True):
            if raw[name] >= hi[k]:
                outside += 1
                assert obs[k] == hi[k], name
            elif raw[name] <= lo[k]:
                outside += 1
                assert obs[k] == lo[k], name
        if abs(info["lateral_error"]) > hi[OBS_NAMES.index("lateral_error")]:
            assert term and info["failure"] == "tube"
        if term or trunc:
            obs, info = env.reset()
    assert outside > 0  # the case under test happened


def test_seeded_resets_are_reproducible() -> None:
    def roll(seed: int) -> tuple[np.ndarray, list[float]]:
        env = gym.make(ENV_ID, gusts="light", wind_mps=3.0)
        obs0, _ = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        rs = [env.step(rng.uniform(-0.2, 0.2, 2).astype(np.float32))[1] for _ in range(200)]
        return np.concatenate([obs0, env.unwrapped.state]), rs

    a, ra = roll(7)
    b, rb = roll(7)
    c, _ = roll(8)
    np.testing.assert_array_equal(a, b)
    assert ra == rb
    assert not np.array_equal(a, c)


def test_hard_over_rudder_terminates() -> None:
    env = gym.make(ENV_ID, plan="rectangle")
    env.reset(seed=0)
    for _ in range(5000):
        _, r, term, trunc, info = env.step(np.array([0.0, 1.0], np.float32))
        if term:
            break
    assert term and not trunc
    assert info["failure"] in ("tube", "bank", "stall", "altitude", "airspeed")
    assert r < 0.0  # failure penalty
    assert env.unwrapped.time < 60.0


def test_tube_and_time_limits() -> None:
    env = gym.make(ENV_ID, tube_m=5.0, init_lateral_m=4.9, action_mode="assisted")
    failures = set()
    for seed in range(6):
        env.reset(seed=seed)
        for _ in range(3000):
            _, _, term, trunc, info = env.step(np.array([0.0, -1.0], np.float32))
            if term or trunc:
                failures.add(info["failure"])
                break
    assert "tube" in failures
    env = gym.make(ENV_ID, action_mode="assisted", max_episode_s=2.0)
    env.reset(seed=0)
    n = 0
    while True:
        _, _, term, trunc, _ = env.step(np.zeros(2, np.float32))
        n += 1
        if term or trunc:
            break
    assert trunc and not term and n == 100  # 2 s at 50 Hz


def test_plan_end_terminates_without_failure() -> None:
    env = gym.make(ENV_ID, action_mode="assisted", plan="circle", init_lateral_m=0.0)
    env.reset(seed=0)
    for _ in range(100_000):
        _, r, term, trunc, info = env.step(np.zeros(2, np.float32))
        if term or trunc:
            break
    assert term and not trunc and info["failure"] == "" and r > 0.0


@pytest.mark.parametrize("autopilot", ["aotc", "ratc"])
def test_assisted_zero_action_is_the_autopilot_simulator(autopilot: str) -> None:
    dec = 3
    env = ImageSurveyEnv(
        autopilot=autopilot,
        plan="rectangle",
        action_mode="assisted",
        wind_mps=3.0,
        gusts="light",
        decimation=dec,
        init_lateral_m=0.0,
        init_course_rad=0.0,
        init_bank_rad=0.0,
    )
    _, info = env.reset(seed=11)
    plan = wingslevel.plans.rectangle()
    spec = getattr(wingslevel.autopilots, autopilot)()
    wind = wingslevel.Wind((0.0, 3.0, 0.0), "light", info["gust_seed"], plan.altitude_m)
    sim = wingslevel.Simulator(wingslevel.Aircraft.preset("aerosonde"), spec, plan, wind)
    np.testing.assert_array_equal(env.state, sim.state)
    res = sim.run(30.0, record_every=dec)
    for k in range(len(res.t)):
        _, _, term, _, _ = env.step(np.zeros(2, np.float32))
        assert not term
        np.testing.assert_array_equal(env.state, res.state[k])
    assert len(res.t) == 30.0 / (0.01 * dec) // 1


def _sync(n: int, **kw: object) -> SyncVectorEnv:
    return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync", **kw)


def test_make_vec_returns_the_native_vector_env() -> None:
    venv = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, ImageSurveyVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.observation_space.shape == (3, 19)
    assert venv.action_space.shape == (3, 2)


@pytest.mark.parametrize("kw", [{}, {"action_mode": "all", "gusts": "light", "wind_mps": 4.0}])
def test_vector_env_equals_sync_vector_env_across_autoresets(kw: dict[str, object]) -> None:
    n = 4
    # A narrow tube and large initial offsets: episodes end often, at different steps.
    kw = {**kw, "tube_m": 15.0, "init_lateral_m": 14.0, "max_episode_s": 6.0}
    native = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **kw)
    sync = _sync(n, **kw)
    on, oi = native.reset(seed=5)
    sn, si = sync.reset(seed=5)
    np.testing.assert_array_equal(on, sn)
    rng = np.random.default_rng(1)
    resets = 0
    for _ in range(800):
        a = rng.uniform(-0.6, 0.6, size=native.action_space.shape).astype(np.float32)
        on, rn, tn, trn, oi = native.step(a)
        sn, rs, ts, trs, si = sync.step(a)
        np.testing.assert_array_equal(on, sn)
        np.testing.assert_array_equal(rn, rs)
        np.testing.assert_array_equal(tn, ts)
        np.testing.assert_array_equal(trn, trs)
        assert set(oi) == set(si)
        for key, v in si.items():
            np.testing.assert_array_equal(oi[key], v, err_msg=key)
            assert oi[key].dtype == v.dtype, key
        resets += int(np.sum(tn | trn))
    assert resets >= 2 * n  # autoresets happened and were followed


def test_vector_env_per_env_seeds_and_thread_independence() -> None:
    a = ImageSurveyVectorEnv(num_envs=70, gusts="light")  # >= 64: parallel path
    b = ImageSurveyVectorEnv(num_envs=2, gusts="light")
    oa, _ = a.reset(seed=[100 + i for i in range(70)])
    ob, _ = b.reset(seed=[100 + 68, 100 + 69])
    np.testing.assert_array_equal(oa[68:], ob)
    act = np.full((70, 2), 0.05, np.float32)
    for _ in range(50):
        oa = a.step(act)[0]
        ob = b.step(act[:2])[0]
    np.testing.assert_array_equal(oa[68:], ob)
    assert not np.array_equal(oa[0], oa[1])


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"action_mode": "elevator"}, "action_mode"),
        ({"plan": "triangle"}, "plan"),
        ({"aircraft": "cessna"}, "aircraft"),
        ({"autopilot": "pid"}, "autopilot"),
        ({"gusts": "severe"}, "gusts"),
        ({"wind_mps": float("nan")}, "wind_mps"),
        ({"dt": 0.0}, "dt"),
        ({"decimation": 0}, "decimation"),
        ({"decimation": 1.5}, "decimation"),
        ({"tube_m": -1.0}, "tube_m"),
        ({"agl_m": -5.0}, "agl_m"),
        ({"phi_limit_rad": 2.0}, "phi_limit"),
        ({"max_episode_s": 0.0}, "max_episode_s"),
        ({"assist_scale": 1.5}, "assist_scale"),
        ({"w_effort": -1.0}, "w_effort"),
        ({"va_min": 30.0, "va_max": 20.0}, "va_max"),
        ({"image_scale_m": "big"}, "image_scale_m"),
        ({"bogus": 1}, "bogus"),
        ({"render_mode": "human"}, "render_mode"),
    ],
)
def test_bad_options_raise_value_error_naming_the_option(kw: dict[str, object], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        ImageSurveyEnv(**kw)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=name):
        ImageSurveyVectorEnv(2, **kw)  # type: ignore[arg-type]


def test_bad_actions_raise() -> None:
    env = ImageSurveyEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0.0]))
    obs, *_ = env.step([2.0, -7.0])  # clipped, lists accepted
    assert obs[OBS_NAMES.index("aileron")] == 1.0 and obs[OBS_NAMES.index("rudder")] == -1.0
    venv = ImageSurveyVectorEnv(2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        venv.step(np.zeros((3, 2), np.float32))


def test_env_options_are_checked_once_by_the_core() -> None:
    """The gust names, the step and the failure names come from the core (Python kept
    copies: its step range was (0, 0.1], the model's is [1e-5, 1] s)."""
    import inspect

    from wingslevel.envs import FAILURE_NAMES

    assert FAILURE_NAMES[0] == "" and "tube" in FAILURE_NAMES and "diverged" in FAILURE_NAMES
    with pytest.raises(wingslevel.ParameterError, match=r"`gusts` = \"stormy\""):
        ImageSurveyEnv(gusts="stormy")
    with pytest.raises(wingslevel.ParameterError, match=r"`dt` = 2"):
        ImageSurveyEnv(dt=2.0)
    env = ImageSurveyEnv(dt=0.2, decimation=1, plan="circle")
    assert env.observation_space.contains(env.reset(seed=0)[0])
    # The two constructors share their defaults.
    single = inspect.signature(ImageSurveyEnv.__init__).parameters
    vector = inspect.signature(ImageSurveyVectorEnv.__init__).parameters
    shared = set(single) & set(vector) - {"self", "task"}
    assert {"aircraft", "autopilot", "plan", "wind_mps", "gusts", "dt"} <= shared
    for name in shared:
        assert single[name].default == vector[name].default, name
