"""The geometric footprint of a flight against an independent numpy ray cast and against
eq:FOVerror1 where the two must agree."""

from __future__ import annotations

import numpy as np
import pytest
import wingslevel as wl


def _rotation(e: np.ndarray) -> np.ndarray:
    e0, e1, e2, e3 = e / np.linalg.norm(e)
    return np.array(
        [
            [e0**2 + e1**2 - e2**2 - e3**2, 2 * (e1 * e2 - e0 * e3), 2 * (e1 * e3 + e0 * e2)],
            [2 * (e1 * e2 + e0 * e3), e0**2 - e1**2 + e2**2 - e3**2, 2 * (e2 * e3 - e0 * e1)],
            [2 * (e1 * e3 - e0 * e2), 2 * (e2 * e3 + e0 * e1), e0**2 - e1**2 - e2**2 + e3**2],
        ]
    )


@pytest.fixture(scope="module")
def flight(aerosonde: wl.Aircraft) -> wl.FlightResult:
    plan = wl.plans.rectangle()
    return wl.Simulator(
        aerosonde, wl.autopilots.aotc(), plan, wl.Wind((0, 3, 0), "light", seed=2)
    ).run(120.0, record_every=10)


def test_footprint_matches_an_independent_ray_cast(flight: wl.FlightResult) -> None:
    h = 450.0
    fp = flight.footprint(h, pitch_tilt_rad=0.05, roll_tilt_rad=-0.03)
    chi = flight.track_course()
    # camera axis tilted like the body: R_y(pitch) R_x(roll) (0, 0, 1)
    cp, sp, cr, sr = np.cos(0.05), np.sin(0.05), np.cos(-0.03), np.sin(-0.03)
    cam = (
        np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        @ [0, 0, 1.0]
    )
    for i in range(0, len(flight.t), 7):
        b = _rotation(flight.state[i, 6:10]) @ cam
        north, east = h * b[0] / b[2], h * b[1] / b[2]
        along = north * np.cos(chi[i]) + east * np.sin(chi[i])
        cross = -north * np.sin(chi[i]) + east * np.cos(chi[i]) + flight.lateral_error[i]
        assert fp[i, 0] == pytest.approx(along, abs=1e-6)
        assert fp[i, 1] == pytest.approx(cross, abs=1e-6)


def test_footprint_reduces_to_eq_foverror1(flight: wl.FlightResult) -> None:
    # Remove pitch and heading error from the recorded attitude: then the footprint's cross
    # part is exactly e_right - h tan(phi) (right-positive form of eq:FOVerror1).
    chi = flight.track_course()
    level = flight.state.copy()
    for i, (phi, c) in enumerate(zip(flight.phi, chi, strict=True)):
        sp, cp = np.sin(phi / 2), np.cos(phi / 2)
        ss, cs = np.sin(c / 2), np.cos(c / 2)
        level[i, 6:10] = [cs * cp, cs * sp, ss * sp, ss * cp]
    adjusted = wl.FlightResult(**{**flight.__dict__, "state": level})
    fp = adjusted.footprint(450.0)
    np.testing.assert_allclose(fp[:, 1], flight.image_error(450.0, "right"), atol=1e-6)
    np.testing.assert_allclose(fp[:, 0], 0.0, atol=1e-6)
    # banking right moves the image centre to the left
    right_bank = flight.phi > 0.05
    assert np.all(fp[right_bank, 1] - flight.lateral_error[right_bank] < 0)


def test_footprint_bad_input(flight: wl.FlightResult) -> None:
    with pytest.raises(ValueError, match="agl_m"):
        flight.footprint(-1.0)
    with pytest.raises(ValueError, match="pitch_tilt"):
        flight.footprint(100.0, pitch_tilt_rad=float("nan"))
