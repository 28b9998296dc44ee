"""The flight-dynamics core through Python: published values, invariants and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import wingslevel as wl


def test_presets_and_parameters(aerosonde: wl.Aircraft) -> None:
    assert set(wl.Aircraft.presets()) >= {"aerosonde", "aerosonde_weak_sideforce"}
    assert aerosonde.jx == pytest.approx(0.8244)
    assert aerosonde.mass["m"] == 11.0
    assert aerosonde["stall.m"] == 50.0
    weak = wl.Aircraft.preset("aerosonde_weak_sideforce")
    assert weak.c_y_beta == pytest.approx(0.3 * aerosonde.c_y_beta)
    with pytest.raises(AttributeError, match="ambiguous"):
        _ = aerosonde.m
    with pytest.raises(wl.ParameterError, match="aerosonde_weak_sideforce"):
        wl.Aircraft.preset("cessna")


def test_toml_round_trip_and_validation(aerosonde: wl.Aircraft) -> None:
    for name in wl.Aircraft.presets():
        ac = wl.Aircraft.preset(name)
        assert wl.Aircraft.from_toml(ac.to_toml()) == ac
    text = aerosonde.to_toml()
    with pytest.raises(wl.ParameterError, match="wingspan"):
        wl.Aircraft.from_toml(text.replace("[mass]\n", "[mass]\nwingspan = 3.0\n"))
    with pytest.raises(wl.ParameterError, match=r"mass\.m"):
        wl.Aircraft.from_toml(text.replace("m = 11.0", "m = 0.0"))
    with pytest.raises(ValueError, match="positive definite"):
        wl.Aircraft.from_toml(text.replace("jxz = 0.1204", "jxz = 5.0"))


def test_trim_matches_published_values(trim25: wl.Trim) -> None:
    assert trim25.residual < 1e-10
    assert trim25.alpha == pytest.approx(0.0501070, rel=1e-4)
    assert trim25.theta == pytest.approx(0.0501070, rel=1e-4)
    de, da, dr, dt = trim25.inputs
    assert de == pytest.approx(-0.125044, rel=1e-4)
    assert da == pytest.approx(0.0018375, rel=1e-4)
    assert dt == pytest.approx(0.676776, rel=1e-4)
    assert dr == pytest.approx(-0.000293, abs=5e-7)
    assert trim25.phi == pytest.approx(-1.66e-4, abs=5e-7)


def test_linear_model_coefficients_and_modes(aerosonde: wl.Aircraft, trim25: wl.Trim) -> None:
    lm = wl.linear_model(aerosonde, trim25)
    assert lm.a_phi1 == pytest.approx(22.6289, rel=1e-4)
    assert lm.a_phi2 == pytest.approx(130.884, rel=1e-4)
    assert lm.a_psi1 == pytest.approx(1.22765, rel=1e-4)
    assert lm.a_psi2 == pytest.approx(-24.8813, rel=1e-4)
    assert lm.a_beta1 == pytest.approx(0.77677, rel=1e-4)
    a, b = lm.lateral_ss()
    assert a.shape == (5, 5) and b.shape == (5, 2)
    ev = np.linalg.eigvals(a)
    for want in (-22.44, complex(-1.14, 4.66), 0.089):
        assert np.min(np.abs(ev - want)) < 0.01, (want, ev)
    np.testing.assert_allclose(
        np.sort_complex(ev), np.sort_complex(lm.lateral_eigenvalues()), atol=1e-9
    )
    al, _ = lm.longitudinal_ss()
    evl = np.linalg.eigvals(al)
    for want in (complex(-4.88, 9.87), complex(-0.105, 0.489)):
        assert np.min(np.abs(evl - want)) < 0.01, (want, evl)


def test_ratc_gains_formula() -> None:
    kp, kd = wl.ratc_gains(1.22765, -24.8813, 2.0, 0.8)
    assert kp == pytest.approx(4.0 / -24.8813)
    assert kd == pytest.approx((2 * 0.8 * 2.0 - 1.22765) / -24.8813)
    with pytest.raises(ValueError, match="omega_n"):
        wl.ratc_gains(1.0, -20.0, 0.0, 0.7)
    with pytest.raises(ValueError, match="a_psi2"):
        wl.ratc_gains(1.0, 0.0, 1.0, 0.7)


def test_trim_is_an_equilibrium_of_step(aerosonde: wl.Aircraft, trim25: wl.Trim) -> None:
    d = wl.Dynamics(aerosonde, dt=0.01)
    x = trim25.state
    for _ in range(100):
        x = d.step(x, trim25.inputs)
    assert x[0] == pytest.approx(25.0, abs=1e-6)  # 1 s north at 25 m/s
    np.testing.assert_allclose(x[3:], trim25.state[3:], atol=1e-9)
    dx = d.derivatives(trim25.state, trim25.inputs)
    assert np.max(np.abs(dx[3:6])) < 1e-10 and np.max(np.abs(dx[10:])) < 1e-10
    fm = d.forces_moments(trim25.state, trim25.inputs, np.zeros(3))
    assert fm.shape == (6,)
    # the forces balance: weight + aero + thrust sum to zero for the trim
    assert np.max(np.abs(fm[:3])) < 1e-8


def test_step_batch_matches_step_and_works_in_place(
    aerosonde: wl.Aircraft, trim25: wl.Trim
) -> None:
    d = wl.Dynamics(aerosonde)
    rng = np.random.default_rng(3)
    n = 600  # more than one parallel chunk
    xs = np.tile(trim25.state, (n, 1))
    xs[:, 3] += rng.normal(0.0, 1.0, n)
    us = np.tile(trim25.inputs, (n, 1))
    us[:, 1] += rng.normal(0.0, 0.02, n)
    wind = rng.normal(0.0, 2.0, (n, 3))
    out = d.step_batch(xs, us, wind)
    for i in (0, 255, 256, 599):
        np.testing.assert_array_equal(out[i], d.step(xs[i], us[i], wind[i]))
    xs2 = xs.copy()
    ret = d.step_batch(xs2, us, wind, inplace=True)
    assert ret is xs2
    np.testing.assert_array_equal(xs2, out)


@pytest.mark.parametrize(
    ("call", "exc", "match"),
    [
        (lambda d, x, u: d.step(x[:12], u), ValueError, "state"),
        (lambda d, x, u: d.step(x, u[:3]), ValueError, "inputs"),
        (lambda d, x, u: d.step(np.full(13, np.nan), u), ValueError, "finite"),
        (lambda d, x, u: d.step(x, [0, 0, 0, 1.5]), ValueError, "delta_t"),
        (lambda d, x, u: d.step(x, u, [0, math.inf, 0]), ValueError, "wind_ned"),
        (lambda d, x, u: d.step(np.zeros(13), u), wl.StateError, "quaternion"),
        (lambda d, x, u: d.step(["a"] * 13, u), (TypeError, ValueError), "float|str|could not"),
        (lambda d, x, u: d.step_batch(np.zeros((3, 12)), np.zeros((3, 4))), ValueError, "states"),
        (lambda d, x, u: d.step_batch(np.tile(x, (3, 1)), np.zeros((2, 4))), ValueError, "rows"),
        (
            lambda d, x, u: d.step_batch(
                np.tile(x, (2, 1)).astype(np.float32), np.tile(u, (2, 1)), inplace=True
            ),
            TypeError,
            "float64",
        ),
    ],
)
def test_bad_input_is_refused_with_a_named_argument(
    aerosonde: wl.Aircraft, trim25: wl.Trim, call, exc, match
) -> None:
    d = wl.Dynamics(aerosonde)
    with pytest.raises(exc, match=match):
        call(d, trim25.state, trim25.inputs)


def test_bad_construction_is_refused(aerosonde: wl.Aircraft) -> None:
    with pytest.raises(ValueError, match="dt"):
        wl.Dynamics(aerosonde, dt=0.0)
    with pytest.raises(ValueError, match="va"):
        wl.trim(aerosonde, -5.0)
    with pytest.raises(wl.SynthesisError):
        wl.trim(aerosonde, 5.0)  # below stall speed
    with pytest.raises(ValueError, match="radius"):
        wl.trim(aerosonde, 25.0, radius=0.0)


def test_coordinated_turn_trim(aerosonde: wl.Aircraft) -> None:
    t = wl.trim(aerosonde, 25.0, radius=150.0)
    assert t.residual < 1e-10
    assert t.phi == pytest.approx(math.atan(25.0**2 / (9.81 * 150.0)), abs=0.03)
    left = wl.trim(aerosonde, 25.0, radius=-150.0)
    assert left.phi < 0 < t.phi
