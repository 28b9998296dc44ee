"""No silent nonsense: every public numeric call refuses what it cannot compute, naming
the user's argument, with a WingslevelError that is also the matching built-in."""

from __future__ import annotations

import math
import threading
from collections.abc import Callable

import numpy as np
import pytest
import wingslevel as wl
from wingslevel.envs import ImageSurveyEnv, ImageSurveyVectorEnv


@pytest.fixture(scope="module")
def ac() -> wl.Aircraft:
    return wl.Aircraft.preset("aerosonde")


@pytest.fixture(scope="module")
def dyn(ac: wl.Aircraft) -> wl.Dynamics:
    return wl.Dynamics(ac)


@pytest.fixture(scope="module")
def trimmed(ac: wl.Aircraft) -> tuple[np.ndarray, np.ndarray]:
    t = wl.trim(ac, 25.0)
    return np.array(t.state), np.array(t.inputs)


# --- step and step_batch refuse the same things ---------------------------------------


def _bad_cases(x: np.ndarray, u: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, type]]:
    spin = x.copy()
    spin[10] = 1.6e16  # p: the attitude quaternion comes out zero
    nan = x.copy()
    nan[3] = math.nan
    zero_q = x.copy()
    zero_q[6:10] = 0.0
    big_a = u.copy()
    big_a[1] = 10.0  # aileron 10 rad, limit 30 deg
    throttle = u.copy()
    throttle[3] = 1.5
    return [
        (spin, u, wl.StateError),
        (nan, u, wl.StateError),
        (zero_q, u, wl.StateError),
        (x, big_a, wl.ParameterError),
        (x, throttle, wl.ParameterError),
    ]


def test_step_refuses_a_state_whose_quaternion_collapses(
    dyn: wl.Dynamics, trimmed: tuple[np.ndarray, np.ndarray]
) -> None:
    """x[10] = 1.6e16 used to return a zero quaternion without error."""
    x, u = trimmed
    x = x.copy()
    x[10] = 1.6e16
    with pytest.raises(wl.StateError, match="p, q, r"):
        dyn.step(x, u)


def test_step_batch_refuses_exactly_what_step_refuses(
    dyn: wl.Dynamics, trimmed: tuple[np.ndarray, np.ndarray]
) -> None:
    """step_batch used to return NaN rows where step raised."""
    x, u = trimmed
    for bad_x, bad_u, err in _bad_cases(x, u):
        with pytest.raises(err):
            dyn.step(bad_x, bad_u)
        xs = np.stack([x, bad_x, x])
        us = np.stack([u, bad_u, u])
        with pytest.raises(err, match=r"\[1[],]|row 1"):
            dyn.step_batch(xs, us)
        keep = xs.copy()
        with pytest.raises(err):
            dyn.step_batch(xs, us, inplace=True)
        # a refused batch leaves the states as they were
        np.testing.assert_array_equal(np.nan_to_num(xs), np.nan_to_num(keep))
    # and good rows still step like step
    out = dyn.step_batch(np.stack([x, x]), np.stack([u, u]))
    np.testing.assert_array_equal(out[0], dyn.step(x, u))


def test_step_batch_over_several_chunks_refuses_the_first_row_of_the_first_check(
    dyn: wl.Dynamics, trimmed: tuple[np.ndarray, np.ndarray]
) -> None:
    """Rows are checked in parallel chunks of 256: the error is still the one a row-by-row
    check gives (every state, then every input, then every wind, then every new state),
    and a refused batch changes no row of any chunk, also those already stepped."""
    x, u = trimmed
    n = 700  # three chunks
    xs0 = np.tile(x, (n, 1))
    xs0[:, 0] = np.arange(n)
    us0 = np.tile(u, (n, 1))
    ws0 = np.tile([0.0, 2.0, 0.0], (n, 1))

    def refused(edit: Callable[[np.ndarray, np.ndarray, np.ndarray], None]) -> str:
        xs, us, ws = xs0.copy(), us0.copy(), ws0.copy()
        edit(xs, us, ws)
        keep = xs.copy()
        with pytest.raises(wl.WingslevelError) as new:
            dyn.step_batch(xs, us, ws)
        with pytest.raises(type(new.value)) as inplace:
            dyn.step_batch(xs, us, ws, inplace=True)
        assert str(inplace.value) == str(new.value)
        np.testing.assert_array_equal(np.nan_to_num(xs), np.nan_to_num(keep))
        return str(new.value)

    def late_state_early_input(xs: np.ndarray, us: np.ndarray, ws: np.ndarray) -> None:
        us[3, 1] = 10.0
        xs[660, 6:10] = 0.0

    assert "states[660]" in refused(late_state_early_input)

    def two_inputs(xs: np.ndarray, us: np.ndarray, ws: np.ndarray) -> None:
        us[650, 3] = 1.5
        us[300, 1] = 10.0

    assert "inputs[300]" in refused(two_inputs)

    def wind(xs: np.ndarray, us: np.ndarray, ws: np.ndarray) -> None:
        ws[520, 2] = math.inf

    assert "`wind_ned`[520" in refused(wind)

    def spins(xs: np.ndarray, us: np.ndarray, ws: np.ndarray) -> None:
        xs[690, 10] = 1.6e16
        xs[400, 11] = 1.6e16

    message = refused(spins)  # refused after the step
    assert "row 400 of `states`" in message or "states[400] (p, q, r)" in message
    # the same rows accepted step as step does, row by row
    out = dyn.step_batch(xs0, us0, ws0)
    for i in (0, 255, 256, 699):
        np.testing.assert_array_equal(out[i], dyn.step(xs0[i], us0[i], ws0[i]))


def test_aileron_beyond_its_limit_is_refused_with_the_limit(
    dyn: wl.Dynamics, trimmed: tuple[np.ndarray, np.ndarray]
) -> None:
    """Documented rule: Dynamics.step refuses deflections beyond the aircraft's limits."""
    x, u = trimmed
    u = u.copy()
    u[1] = 10.0
    with pytest.raises(wl.ParameterError, match=r"delta_a.*limits\.delta_a_max") as e:
        dyn.step(x, u)
    assert f"{math.radians(30):.4f}" in str(e.value)
    u[1] = math.radians(30)  # at the limit: accepted
    assert np.all(np.isfinite(dyn.step(x, u)))


def test_step_batch_names_a_1d_argument(
    dyn: wl.Dynamics, trimmed: tuple[np.ndarray, np.ndarray]
) -> None:
    x, u = trimmed
    with pytest.raises(TypeError, match=r"`states`.*2-D"):
        dyn.step_batch(x, u[None])
    with pytest.raises(TypeError, match=r"`inputs`.*2-D"):
        dyn.step_batch(x[None], u)


@pytest.mark.parametrize("method", ["derivatives", "forces_moments", "air_data"])
def test_model_outputs_are_checked_like_step(
    dyn: wl.Dynamics, trimmed: tuple[np.ndarray, np.ndarray], method: str
) -> None:
    """Huge finite inputs used to give inf/NaN silently."""
    x, u = trimmed
    huge = x * 1e200
    with pytest.raises(wl.SimulationDiverged, match=method):
        if method == "air_data":
            dyn.air_data(huge)
        else:
            getattr(dyn, method)(huge, u)
    # ordinary values still pass
    assert np.all(np.isfinite(dyn.derivatives(x, u)))


# --- trim, synthesis ------------------------------------------------------------------


def test_trim_beyond_the_elevator_limit_is_an_error_naming_it(ac: wl.Aircraft) -> None:
    """trim(ac, 15) reported success with the elevator at -0.584 rad, beyond 0.524."""
    with pytest.raises(wl.SynthesisError, match=r"delta_e.*limits\.delta_e_max = 0\.5236"):
        wl.trim(ac, 15.0)
    t = wl.trim(ac, 15.0, strict=False)
    assert abs(t.inputs[0]) > math.radians(30)
    assert len(t.limit_violations) == 1 and "delta_e" in t.limit_violations[0]
    assert wl.trim(ac, 25.0).limit_violations == []


def test_huge_loop_targets_refuse_instead_of_infinite_gains(ac: wl.Aircraft) -> None:
    with pytest.raises(wl.SynthesisError, match="heading loop"):
        wl.synthesize(ac, autopilot=wl.autopilots.ratc(heading_wn=1e300))
    with pytest.raises(wl.ParameterError, match="omega_n"):
        wl.ratc_gains(1.0, -20.0, 1e160, 0.7)
    with pytest.raises(wl.ParameterError, match="omega_n"):
        wl.roll_gains(1.0, 1e-10, 1e155, 0.7)
    # finite inputs still give the closed form k_p = wn^2 / a2
    kp, _ = wl.ratc_gains(1.0, -20.0, 2.0, 0.7)
    assert kp == pytest.approx(4.0 / -20.0, rel=1e-15)


# --- plans ----------------------------------------------------------------------------


def test_overflowing_waypoint_legs_are_refused() -> None:
    with pytest.raises(wl.ParameterError, match=r"points.*overflow"):
        wl.plans.waypoints([(1e308, 0.0), (-1e308, 0.0)])
    with pytest.raises(wl.ParameterError, match="points"):
        wl.plans.waypoints([(0.0, 0.0), (1e300, 1e300), (0.0, 1.0)])
    with pytest.raises(wl.ParameterError, match="center"):
        wl.plans.rectangle(center=(1e308, 1e308))


def test_rectangle_errors_name_the_rectangle_keywords() -> None:
    with pytest.raises(wl.ParameterError, match="`length_m`") as e:
        wl.plans.rectangle(length_m=1e-9)
    assert "points" not in str(e.value)
    with pytest.raises(wl.ParameterError, match="`fillet_radius_m`") as e:
        wl.plans.rectangle(fillet_radius_m=300.0)
    assert "`radius_m`" not in str(e.value)


def test_waypoints_with_three_values_name_the_point() -> None:
    with pytest.raises(wl.ParameterError, match=r"`points\[0\]`"):
        wl.plans.waypoints([(0, 0, 100), (100, 0, 100)])  # type: ignore[list-item]


def test_a_circle_tighter_than_the_minimum_turn_is_refused(ac: wl.Aircraft) -> None:
    """circle(radius_m=5) with AOTC used to "finish" after 17 s at 127 m error."""
    r_min = 25.0**2 / (9.81 * math.tan(math.radians(45.0)))  # 63.7 m
    with pytest.raises(wl.ParameterError, match=r"radius_m.*63\.7") as e:
        wl.Simulator(ac, wl.autopilots.aotc(), wl.plans.circle(radius_m=5.0))
    assert f"{r_min:.1f}" in str(e.value)
    with pytest.raises(wl.ParameterError, match="radius_m"):
        ImageSurveyEnv(plan=wl.plans.circle(radius_m=5.0))
    wl.Simulator(ac, wl.autopilots.aotc(), wl.plans.circle(radius_m=64.0))


# --- autopilot options ----------------------------------------------------------------


def test_loop_errors_name_the_loop_keyword() -> None:
    with pytest.raises(wl.ParameterError, match=r"`roll_wn` = -1 \(roll loop"):
        wl.autopilots.ratc(roll_wn=-1)
    with pytest.raises(wl.ParameterError, match="`heading_zeta`"):
        wl.autopilots.ratc(heading_zeta=0.0)
    with pytest.raises(wl.ParameterError, match=r"`slew_rate_rad_s` = -1.*rad/s"):
        wl.autopilots.ratc(slew_rate_rad_s=-1)


def test_autopilot_ranges_are_the_cores_and_name_the_keyword(ac: wl.Aircraft) -> None:
    """The Python layer used to re-check the bank limit as (0, 85 deg] while the core
    allows (0, 1.5) rad: one check now, the core's, in the user's keywords."""
    spec = wl.autopilots.aotc(phi_max_rad=1.49)  # 85.4 deg: refused by the old re-check
    wl.Simulator(ac, spec, wl.plans.circle(radius_m=300.0))
    for bad in (1.5, 0.0, float("nan")):
        with pytest.raises(wl.ParameterError, match=r"`phi_max_rad` = .*\(0, 1\.5\) rad"):
            wl.autopilots.aotc(phi_max_rad=bad)
    with pytest.raises(wl.ParameterError, match=r"`slew_tau_s` = -1.*>= 0 s"):
        wl.autopilots.ratc(slew_rate_rad_s=0.3, slew_tau_s=-1.0)
    with pytest.raises(wl.ParameterError, match=r"`slew_tau_s` = -1"):
        wl.autopilots.ratc(slew_tau_s=-1.0)
    with pytest.raises(wl.ParameterError, match=r"`w_chi` = 0\.5.*>= 1"):
        wl.autopilots.aotc(w_chi=0.5)


def test_explicit_gains_combine_with_roll_ki(ac: wl.Aircraft) -> None:
    """ratc(roll_ki=0.5, gains=...) used to drop roll_ki silently."""
    base = dict(wl.autopilots.ratc().gains(ac))
    base.pop("roll_ki", None)
    spec = wl.autopilots.ratc(roll_ki=0.5, gains=base)
    assert spec.gains(ac)["roll_ki"] == 0.5
    with pytest.raises(wl.ParameterError, match="roll_ki"):
        wl.autopilots.ratc(roll_ki=0.5, gains={**base, "roll_ki": 0.25})


# --- simulator ------------------------------------------------------------------------


def test_reset_without_a_seed_keeps_the_simulators_seed(ac: wl.Aircraft) -> None:
    """reset() used to reseed the gusts with 0."""
    wind = wl.Wind((0.0, 3.0, 0.0), gusts="light", seed=7)
    sim = wl.Simulator(ac, wl.autopilots.ratc(), wl.plans.circle(), wind)
    first = sim.run(5.0)
    sim.reset()
    again = sim.run(5.0)
    np.testing.assert_array_equal(first.state, again.state)
    sim.reset(seed=0)
    other = sim.run(5.0)
    assert not np.array_equal(first.state, other.state)


def test_run_batch_names_a_bad_element() -> None:
    with pytest.raises(TypeError, match=r"`simulators`\[0\].*int"):
        wl.run_batch([1, 2])  # type: ignore[list-item]


def test_sharing_a_simulator_between_threads_says_so(ac: wl.Aircraft) -> None:
    sim = wl.Simulator(ac, wl.autopilots.ratc(), wl.plans.circle(turns=None))
    errors: list[BaseException] = []
    started = threading.Event()

    def fly() -> None:
        started.set()
        sim.run(2000.0, record_every=1000)

    t = threading.Thread(target=fly)
    t.start()
    started.wait()
    deadline = 0
    while t.is_alive() and not errors and deadline < 200:
        try:
            sim.run(0.01)
        except RuntimeError as e:
            errors.append(e)
        deadline += 1
    t.join()
    assert errors, "the second run never overlapped the first"
    assert "another thread" in str(errors[0])
    assert "Already borrowed" not in str(errors[0])
    assert isinstance(errors[0], wl.ConcurrentUseError) and isinstance(errors[0], RuntimeError)


# --- environments ---------------------------------------------------------------------


def test_env_step_before_reset_and_after_termination_raises() -> None:
    env = ImageSurveyEnv(plan=wl.plans.circle(), max_episode_s=0.2)
    with pytest.raises(wl.StateError, match="reset"):
        env.step(np.zeros(env.action_space.shape))
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(np.zeros(env.action_space.shape))
        done = term or trunc
    with pytest.raises(wl.StateError, match="reset"):
        env.step(np.zeros(env.action_space.shape))
    env.reset(seed=1)
    env.step(np.zeros(env.action_space.shape))


@pytest.mark.parametrize("n", [10**12, 10**9])
def test_vector_env_too_large_is_refused_naming_num_envs(n: int) -> None:
    """ImageSurveyVectorEnv(10**12) used to abort the interpreter."""
    with pytest.raises(wl.ParameterError, match="num_envs"):
        ImageSurveyVectorEnv(num_envs=n)


# --- the exception hierarchy -----------------------------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        lambda ac: wl.Simulator(ac, wl.autopilots.ratc(), wl.plans.circle()).run(-1.0),
        lambda ac: wl.Wind(gusts="stormy"),
        lambda ac: wl.plans.circle(radius_m=-1.0),
        lambda ac: wl.Dynamics(ac).step(np.zeros(12), np.zeros(4)),
        lambda ac: wl.Wind(steady_ned=(math.nan, 0.0, 0.0)),
        lambda ac: wl.trim(ac, -5.0),
    ],
)
def test_bad_input_errors_are_wingslevel_errors_and_value_errors(ac: wl.Aircraft, call) -> None:
    with pytest.raises(wl.WingslevelError) as e:
        call(ac)
    assert isinstance(e.value, ValueError)


def test_start_is_trimmed_for_a_steady_crosswind(ac: wl.Aircraft) -> None:
    """The aircraft used to start with 6.8 deg of sideslip in a 3 m/s crosswind."""
    wind = wl.Wind((0.0, 3.0, 0.0))
    sim = wl.Simulator(ac, wl.autopilots.aotc(), wl.plans.rectangle(), wind)
    r = sim.run(0.01)
    # first recorded step: no sideslip, airspeed of the plan, ground track along the
    # first leg (course 0 for the default rectangle)
    assert abs(r.beta[0]) < 1e-4
    assert r.va[0] == pytest.approx(25.0, abs=1e-3)
    assert abs(r.chi[0]) < 1e-4
    # wind triangle: heading crabbed into the wind by asin(3 / 25)
    assert r.euler[0, 2] == pytest.approx(-math.asin(3.0 / 25.0), abs=1e-3)
