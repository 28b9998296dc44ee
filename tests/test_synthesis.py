"""Gain synthesis reports every loop's gains and its designed closed-loop poles; the poles
are checked here against the closed-loop characteristic polynomials built independently
from the linear-model coefficients."""

from __future__ import annotations

import numpy as np
import pytest
import wingslevel as wl


def _roots(coeffs: list[float]) -> np.ndarray:
    return np.sort_complex(np.roots(coeffs))


def test_reported_poles_are_the_closed_loop_roots(aerosonde: wl.Aircraft, trim25: wl.Trim) -> None:
    lm = wl.linear_model(aerosonde, trim25)
    rep = wl.synthesize(aerosonde, 25.0)
    # roll: s^2 + (a_phi1 + a_phi2 kd) s + a_phi2 kp
    g = rep["roll"]["gains"]
    want = _roots([1.0, lm.a_phi1 + lm.a_phi2 * g["kd"], lm.a_phi2 * g["kp"]])
    np.testing.assert_allclose(np.sort_complex(rep["roll"]["poles"]), want, atol=1e-9)
    # heading (eq:gen81)
    g = rep["heading"]["gains"]
    want = _roots([1.0, lm.a_psi1 + lm.a_psi2 * g["kd"], lm.a_psi2 * g["kp"]])
    np.testing.assert_allclose(np.sort_complex(rep["heading"]["poles"]), want, atol=1e-9)
    assert g["kp"] < 0 and g["kd"] < 0  # the sign of a_psi2
    # pitch: s^2 + (a_theta1 + a_theta3 kd) s + (a_theta2 + a_theta3 kp)
    g = rep["pitch"]["gains"]
    want = _roots([1.0, lm.a_theta1 + lm.a_theta3 * g["kd"], lm.a_theta2 + lm.a_theta3 * g["kp"]])
    np.testing.assert_allclose(np.sort_complex(rep["pitch"]["poles"]), want, atol=1e-9)
    # AOTC course PI on chi/phi = g/(Vg s) with a unity inner loop: s^2 + g kp/Vg s + g ki/Vg
    g = rep["course"]["gains"]
    want = _roots([1.0, 9.81 * g["kp"] / 25.0, 9.81 * g["ki"] / 25.0])
    np.testing.assert_allclose(np.sort_complex(rep["course"]["poles"]), want, atol=1e-9)
    # airspeed PI on a_V2/(s + a_V1): s^2 + (a_V1 + a_V2 kp) s + a_V2 ki
    g = rep["airspeed"]["gains"]
    want = _roots([1.0, lm.a_v1 + lm.a_v2 * g["kp"], lm.a_v2 * g["ki"]])
    np.testing.assert_allclose(np.sort_complex(rep["airspeed"]["poles"]), want, atol=1e-9)


def test_synthesis_follows_the_autopilot_spec(aerosonde: wl.Aircraft) -> None:
    rep = wl.synthesize(aerosonde, 25.0, wl.autopilots.ratc(heading_wn=3.0, heading_zeta=0.7))
    assert rep["heading"]["omega_n"] == 3.0 and rep["heading"]["zeta"] == 0.7
    spec_gains = wl.autopilots.ratc(heading_wn=3.0, heading_zeta=0.7).gains(aerosonde)
    assert spec_gains["heading_kp"] == pytest.approx(rep["heading"]["gains"]["kp"])
    with pytest.raises(wl.SynthesisError):
        wl.synthesize(aerosonde, 5.0)  # no trim below stall speed
