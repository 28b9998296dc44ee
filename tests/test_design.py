"""Tests of wingslevel.design: python-control models of the loops (paper eq:gen51 - eq:gen81)."""

from __future__ import annotations

import itertools
import math

import control as ct
import numpy as np
import pytest
import wingslevel
from wingslevel import design

VA = 25.0
HEADING_SPECS = [(0.5, 0.3), (1.0, 0.707), (2.0, 0.9), (3.0, 1.5), (0.8, 0.1)]
ROLL_SPECS = [(5.0, 0.5), (10.0, 0.707), (15.0, 0.9), (20.0, 2.0)]


@pytest.fixture(scope="module")
def lm() -> wingslevel.LinearModel:
    ac = wingslevel.Aircraft.preset("aerosonde")
    return wingslevel.linear_model(ac, wingslevel.trim(ac, VA))


def _pole_error(actual: np.ndarray, expected: np.ndarray) -> float:
    """Largest distance from each expected pole to its nearest actual pole (and vice versa)."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    d = np.abs(actual[:, None] - expected[None, :])
    return float(max(d.min(axis=0).max(), d.min(axis=1).max()))


def _coeffs(tf: ct.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    num, den = tf.num_array[0, 0], tf.den_array[0, 0]
    return np.trim_zeros(np.asarray(num, float), "f"), np.asarray(den, float) / den[0]


# --------------------------------------------------------------------------- synthesis


@pytest.mark.parametrize(("omega_n", "zeta"), HEADING_SPECS)
def test_heading_poles_are_the_designed_ones(
    lm: wingslevel.LinearModel, omega_n: float, zeta: float
) -> None:
    k_p, k_d, cl = design.design_heading(lm, omega_n, zeta)
    assert lm.a_psi2 < 0.0
    assert k_p < 0.0  # k_p = wn^2 / a_psi2 with a_psi2 < 0
    assert k_p == pytest.approx(omega_n**2 / lm.a_psi2, rel=1e-12)
    assert k_d == pytest.approx((2 * zeta * omega_n - lm.a_psi1) / lm.a_psi2, rel=1e-12)
    err = _pole_error(ct.poles(cl), design.second_order_poles(omega_n, zeta))
    assert err < 1e-9


@pytest.mark.parametrize(("omega_n", "zeta"), ROLL_SPECS)
def test_roll_poles_are_the_designed_ones(
    lm: wingslevel.LinearModel, omega_n: float, zeta: float
) -> None:
    k_p, _, cl = design.design_roll(lm, omega_n, zeta)
    assert lm.a_phi2 > 0.0 and k_p > 0.0
    err = _pole_error(ct.poles(cl), design.second_order_poles(omega_n, zeta))
    assert err < 1e-9


def test_heading_gains_are_negative_for_the_aerosonde(lm: wingslevel.LinearModel) -> None:
    # a_psi2 < 0, so both gains are negative whenever 2 zeta wn > a_psi1.
    k_p, k_d, _ = design.design_heading(lm, 1.0, 0.707)
    assert k_p < 0.0 and k_d < 0.0


def test_second_order_poles_are_roots_of_the_reference(lm: wingslevel.LinearModel) -> None:
    for wn, z in HEADING_SPECS + ROLL_SPECS:
        ref = design.second_order(wn, z)
        assert _pole_error(ct.poles(ref), design.second_order_poles(wn, z)) < 1e-9 * wn
        assert ct.dcgain(ref) == pytest.approx(1.0, abs=1e-12)


# ---------------------------------------------------------------- feedback vs closed form


def _loops(
    lm: wingslevel.LinearModel,
) -> list[tuple[str, ct.TransferFunction, ct.TransferFunction]]:
    kh = wingslevel.ratc_gains(lm.a_psi1, lm.a_psi2, 1.2, 0.8)
    kr = wingslevel.roll_gains(lm.a_phi1, lm.a_phi2, 12.0, 0.7)
    # Pitch PD (Beard): kp = (wn^2 - a2) / a3, kd = (2 zeta wn - a1) / a3.
    wn, z = 15.0, 0.7
    kq = ((wn**2 - lm.a_theta2) / lm.a_theta3, (2 * z * wn - lm.a_theta1) / lm.a_theta3)
    return [
        ("heading", design.heading_closed_loop(lm, *kh), design.heading_closed_form(lm, *kh)),
        ("roll", design.roll_closed_loop(lm, *kr), design.roll_closed_form(lm, *kr)),
        ("pitch", design.pitch_closed_loop(lm, *kq), design.pitch_closed_form(lm, *kq)),
    ]


@pytest.mark.parametrize("index", [0, 1, 2], ids=["heading", "roll", "pitch"])
def test_feedback_loop_equals_closed_form(lm: wingslevel.LinearModel, index: int) -> None:
    _, fb, cf = _loops(lm)[index]
    assert fb.input_labels == cf.input_labels and fb.output_labels == cf.output_labels
    # Second order, no zero: the derivative acts on the measured rate.
    assert len(ct.poles(fb)) == 2 and len(ct.zeros(fb)) == 0
    assert _pole_error(ct.poles(fb), ct.poles(cf)) < 1e-9
    assert ct.dcgain(fb) == pytest.approx(ct.dcgain(cf), rel=1e-12)
    t = np.linspace(0.0, 10.0, 2001)
    y_fb = ct.step_response(fb, t).outputs
    y_cf = ct.step_response(cf, t).outputs
    np.testing.assert_allclose(y_fb, y_cf, rtol=0.0, atol=1e-10)


def test_heading_closed_loop_has_unit_dc_gain(lm: wingslevel.LinearModel) -> None:
    _, _, cl = design.design_heading(lm, 1.0, 0.7)
    assert ct.dcgain(cl) == pytest.approx(1.0, abs=1e-12)


def test_pitch_dc_gain_is_k_theta_dc(lm: wingslevel.LinearModel) -> None:
    k_p, k_d = -2.0, -0.5
    cl = design.pitch_closed_loop(lm, k_p, k_d)
    expected = k_p * lm.a_theta3 / (lm.a_theta2 + k_p * lm.a_theta3)
    assert ct.dcgain(cl) == pytest.approx(expected, rel=1e-12)


# --------------------------------------------------------------------------- step response


def _horizon(ref: dict[str, float]) -> float:
    """A simulation length that covers both the peak and the settling time."""
    peak = ref["PeakTime"] if math.isfinite(ref["PeakTime"]) else 0.0
    return 1.5 * max(ref["SettlingTime"], peak)


def _slope_bound(omega_n: float, zeta: float) -> float:
    """Upper bound of |dy/dt| for the unit step response of the second-order model."""
    return omega_n / math.sqrt(1.0 - zeta**2) if zeta < 1.0 else omega_n


@pytest.mark.parametrize(("omega_n", "zeta"), [(0.5, 0.3), (1.0, 0.5), (1.0, 0.707), (2.0, 0.9)])
def test_step_info_matches_second_order(
    lm: wingslevel.LinearModel, omega_n: float, zeta: float
) -> None:
    _, _, cl = design.design_heading(lm, omega_n, zeta)
    ref = design.step_info_second_order(omega_n, zeta)
    dt = 1e-4 / omega_n
    t = np.arange(0.0, _horizon(ref), dt)
    info = ct.step_info(cl, timepts=t)
    overshoot = 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))
    assert info["Overshoot"] == pytest.approx(overshoot, rel=1e-5)
    assert info["PeakTime"] == pytest.approx(
        math.pi / (omega_n * math.sqrt(1 - zeta**2)), abs=2 * dt
    )
    assert ref["Overshoot"] == pytest.approx(overshoot, rel=1e-12)
    # Sampled times are within two samples of the exact ones, sampled values within what
    # the response can move in one sample.
    for key in ("RiseTime", "SettlingTime", "PeakTime"):
        assert info[key] == pytest.approx(ref[key], abs=2 * dt), key
    for key in ("Peak", "SettlingMax", "SettlingMin", "SteadyStateValue"):
        assert info[key] == pytest.approx(ref[key], abs=_slope_bound(omega_n, zeta) * dt), key
    # The rise time scales as 1 / omega_n: omega_n t_r depends on zeta only.
    ref_unit = design.step_info_second_order(1.0, zeta)
    assert omega_n * ref["RiseTime"] == pytest.approx(ref_unit["RiseTime"], rel=1e-9)
    # Nise's fit of the normalised 10-90 % rise time (a few per cent for zeta < 0.9).
    nise = 1.76 * zeta**3 - 0.417 * zeta**2 + 1.039 * zeta + 1.0
    assert omega_n * info["RiseTime"] == pytest.approx(nise, rel=0.03)


@pytest.mark.parametrize("zeta", [0.1, 0.2, 0.5, 0.8, 0.99, 1.0, 1.3, 3.0])
def test_step_info_second_order_agrees_with_sampled_step_info(zeta: float) -> None:
    wn = 2.0
    dt = 2e-4 / wn
    ref = design.step_info_second_order(wn, zeta)
    t = np.arange(0.0, _horizon(ref), dt)
    info = ct.step_info(design.second_order(wn, zeta), timepts=t)
    for key in ("RiseTime", "SettlingTime"):
        assert info[key] == pytest.approx(ref[key], abs=2 * dt), key
    for key in ("Overshoot", "Undershoot", "SteadyStateValue"):
        assert info[key] == pytest.approx(ref[key], abs=1e-6), key
    for key in ("SettlingMin", "SettlingMax"):
        assert info[key] == pytest.approx(ref[key], abs=_slope_bound(wn, zeta) * dt), key
    if ref["Overshoot"] > 1e-3:  # a flat peak has no well-defined sampled peak time
        assert info["PeakTime"] == pytest.approx(ref["PeakTime"], abs=2 * dt)
        assert info["Peak"] == pytest.approx(ref["Peak"], abs=1e-8)
    if zeta >= 1.0:
        assert math.isinf(ref["PeakTime"]) and ref["Peak"] == 1.0
    if zeta <= 0.2:  # light damping: 2 % settling time near 4 / (zeta wn)
        assert ref["SettlingTime"] == pytest.approx(4.0 / (zeta * wn), rel=0.1)


# --------------------------------------------------------------------------- state space


def _drop_integrators(poles: np.ndarray) -> np.ndarray:
    """Remove the pure-integrator eigenvalues (psi in lateral, h in longitudinal)."""
    return poles[np.abs(poles) > 1e-6]


def test_lateral_modes_match_published(lm: wingslevel.LinearModel) -> None:
    sys = design.lateral_ss(lm)
    poles = _drop_integrators(ct.poles(sys))
    published = np.array([-22.44, -1.14 + 4.66j, -1.14 - 4.66j, 0.089])
    assert _pole_error(poles, published) < 0.01


def test_longitudinal_modes_match_published(lm: wingslevel.LinearModel) -> None:
    sys = design.longitudinal_ss(lm)
    poles = _drop_integrators(ct.poles(sys))
    published = np.array([-4.88 + 9.87j, -4.88 - 9.87j, -0.105 + 0.489j, -0.105 - 0.489j])
    assert _pole_error(poles, published) < 0.01


def test_state_space_names(lm: wingslevel.LinearModel) -> None:
    lat_s, lat_i, lon_s, lon_i = lm.names()
    lat, lon = design.lateral_ss(lm), design.longitudinal_ss(lm)
    assert lat.state_labels == list(lat_s) == ["v", "p", "r", "phi", "psi"]
    assert lat.input_labels == list(lat_i) == ["delta_a", "delta_r"]
    assert lat.output_labels == list(lat_s)
    assert lon.state_labels == list(lon_s) == ["u", "w", "q", "theta", "h"]
    assert lon.input_labels == list(lon_i) == ["delta_e", "delta_t"]
    a, b = lm.lateral_ss()
    np.testing.assert_array_equal(lat.A, a)
    np.testing.assert_array_equal(lat.B, b)


# --------------------------------------------------------------------------- plants


def test_yaw_plant_coefficients(lm: wingslevel.LinearModel) -> None:
    num, den = _coeffs(design.yaw_plant(lm))
    np.testing.assert_array_equal(num, [lm.a_psi2])
    np.testing.assert_array_equal(den, [1.0, lm.a_psi1, 0.0])


@pytest.mark.parametrize(
    ("name", "inp", "out", "num", "den"),
    [
        ("roll_plant", "delta_a", "phi", ["a_phi2"], [1.0, "a_phi1", 0.0]),
        ("sideslip_plant", "delta_r", "beta", ["a_beta2"], [1.0, "a_beta1"]),
        ("pitch_plant", "delta_e", "theta", ["a_theta3"], [1.0, "a_theta1", "a_theta2"]),
        ("airspeed_plant", "delta_t", "va", ["a_v2"], [1.0, "a_v1"]),
        ("yaw_plant", "delta_r", "psi", ["a_psi2"], [1.0, "a_psi1", 0.0]),
    ],
)
def test_plant_coefficients_and_names(
    lm: wingslevel.LinearModel,
    name: str,
    inp: str,
    out: str,
    num: list[object],
    den: list[object],
) -> None:
    plant = getattr(design, name)(lm)

    def value(c: object) -> float:
        return float(getattr(lm, c)) if isinstance(c, str) else float(c)  # type: ignore[arg-type]

    n, d = _coeffs(plant)
    np.testing.assert_array_equal(n, [value(c) for c in num])
    np.testing.assert_array_equal(d, [value(c) for c in den])
    assert plant.input_labels == [inp] and plant.output_labels == [out]


def test_course_plant() -> None:
    plant = design.course_plant(20.0, g=9.8)
    num, den = _coeffs(plant)
    np.testing.assert_allclose(num, [9.8 / 20.0], rtol=1e-15)
    np.testing.assert_array_equal(den, [1.0, 0.0])
    assert plant.input_labels == ["phi"] and plant.output_labels == ["chi"]


# --------------------------------------------------------------------------- outer loops


def test_course_closed_loop(lm: wingslevel.LinearModel) -> None:
    g, vg = design.G, VA
    wn_phi, z_phi, w_chi, z_chi = 12.0, 0.8, 10.0, 0.9
    kp_phi, kd_phi = wingslevel.roll_gains(lm.a_phi1, lm.a_phi2, wn_phi, z_phi)
    wn_chi = wn_phi / w_chi
    kp_chi, ki_chi = 2 * z_chi * wn_chi * vg / g, wn_chi**2 * vg / g
    cl = design.course_closed_loop(lm, kp_phi, kd_phi, kp_chi, ki_chi, vg)
    assert cl.input_labels == ["chi_c"] and cl.output_labels == ["chi"]
    # Successive loop closure: (s^2 + 2 z wn s + wn^2) s^2 + (g / Vg) wn^2 (kp s + ki).
    roll = np.array([1.0, 2 * z_phi * wn_phi, wn_phi**2])
    expected = np.polyadd(
        np.polymul(roll, [1.0, 0.0, 0.0]), g / vg * wn_phi**2 * np.array([kp_chi, ki_chi])
    )
    _, den = _coeffs(cl)
    np.testing.assert_allclose(den, expected, rtol=1e-12)
    assert ct.dcgain(cl) == pytest.approx(1.0, abs=1e-12)


def test_course_loop_approaches_design_with_bandwidth_separation(
    lm: wingslevel.LinearModel,
) -> None:
    # Successive loop closure is exact only for an ideal roll loop: the slow closed-loop
    # poles tend to the course design poles as the separation W grows (error ~ 2 / W).
    g, vg, wn_phi, z_phi, z_chi = design.G, VA, 12.0, 0.8, 0.9
    kp_phi, kd_phi = wingslevel.roll_gains(lm.a_phi1, lm.a_phi2, wn_phi, z_phi)
    errors = []
    for w_chi in (20.0, 50.0, 100.0, 300.0):
        wn_chi = wn_phi / w_chi
        kp_chi, ki_chi = 2 * z_chi * wn_chi * vg / g, wn_chi**2 * vg / g
        cl = design.course_closed_loop(lm, kp_phi, kd_phi, kp_chi, ki_chi, vg)
        slow = np.array(sorted(ct.poles(cl), key=abs)[:2])
        errors.append(_pole_error(slow, design.second_order_poles(wn_chi, z_chi)) / wn_chi)
    assert all(a > b for a, b in itertools.pairwise(errors))
    assert errors[-1] < 0.01


def test_altitude_closed_loop(lm: wingslevel.LinearModel) -> None:
    kp_t, kd_t = -3.0, -0.6
    k_dc = kp_t * lm.a_theta3 / (lm.a_theta2 + kp_t * lm.a_theta3)
    wn_h, z_h = 1.0, 0.8
    kp_h, ki_h = 2 * z_h * wn_h / (k_dc * lm.va), wn_h**2 / (k_dc * lm.va)
    cl = design.altitude_closed_loop(lm, kp_t, kd_t, kp_h, ki_h)
    assert cl.input_labels == ["h_c"] and cl.output_labels == ["h"]
    assert ct.dcgain(cl) == pytest.approx(1.0, abs=1e-12)
    pitch = np.array([1.0, lm.a_theta1 + kd_t * lm.a_theta3, lm.a_theta2 + kp_t * lm.a_theta3])
    expected = np.polyadd(
        np.polymul(pitch, [1.0, 0.0, 0.0]),
        kp_t * lm.a_theta3 * lm.va * np.array([kp_h, ki_h]),
    )
    _, den = _coeffs(cl)
    np.testing.assert_allclose(den, expected, rtol=1e-12)
    assert np.all(ct.poles(cl).real < 0.0)


@pytest.mark.parametrize(("omega_n", "zeta"), [(1.0, 0.7), (2.0, 1.2)])
def test_airspeed_closed_loop_poles(
    lm: wingslevel.LinearModel, omega_n: float, zeta: float
) -> None:
    k_p = (2 * zeta * omega_n - lm.a_v1) / lm.a_v2
    k_i = omega_n**2 / lm.a_v2
    cl = design.airspeed_closed_loop(lm, k_p, k_i)
    assert cl.input_labels == ["va_c"] and cl.output_labels == ["va"]
    assert _pole_error(ct.poles(cl), design.second_order_poles(omega_n, zeta)) < 1e-9
    assert ct.dcgain(cl) == pytest.approx(1.0, abs=1e-12)


# --------------------------------------------------------------------------- bad inputs


@pytest.mark.parametrize(
    ("omega_n", "zeta", "arg"),
    [
        (0.0, 0.7, "omega_n"),
        (-1.0, 0.7, "omega_n"),
        (math.nan, 0.7, "omega_n"),
        (math.inf, 0.7, "omega_n"),
        (1.0, 0.0, "zeta"),
        (1.0, -0.5, "zeta"),
        (1.0, math.nan, "zeta"),
        (1.0, 11.0, "zeta"),
    ],
)
def test_bad_spec_raises_value_error_naming_argument(
    lm: wingslevel.LinearModel, omega_n: float, zeta: float, arg: str
) -> None:
    pattern = f"`{arg}`"
    for call in (
        design.design_heading,
        design.design_roll,
    ):
        with pytest.raises(ValueError, match=pattern):
            call(lm, omega_n, zeta)
    for call2 in (design.second_order, design.second_order_poles, design.step_info_second_order):
        with pytest.raises(ValueError, match=pattern):
            call2(omega_n, zeta)


def test_bad_arguments_name_themselves(lm: wingslevel.LinearModel) -> None:
    with pytest.raises(ValueError, match="`vg`"):
        design.course_plant(0.0)
    with pytest.raises(ValueError, match="`g`"):
        design.course_plant(25.0, g=-9.81)
    with pytest.raises(ValueError, match="`k_p`"):
        design.heading_closed_loop(lm, math.nan, 0.0)
    with pytest.raises(ValueError, match="`k_d`"):
        design.roll_closed_form(lm, 1.0, math.inf)
    with pytest.raises(ValueError, match="`course_ki`"):
        design.course_closed_loop(lm, 1.0, 0.1, 1.0, math.nan, 25.0)
    with pytest.raises(ValueError, match="`vg`"):
        design.course_closed_loop(lm, 1.0, 0.1, 1.0, 0.1, -25.0)
    with pytest.raises(ValueError, match="`settling_threshold`"):
        design.step_info_second_order(1.0, 0.7, settling_threshold=1.5)
    with pytest.raises(ValueError, match="`rise_time_limits`"):
        design.step_info_second_order(1.0, 0.7, rise_time_limits=(0.9, 0.1))
    with pytest.raises(ValueError, match="`a_psi2`"):
        wingslevel.ratc_gains(lm.a_psi1, 0.0, 1.0, 0.7)
