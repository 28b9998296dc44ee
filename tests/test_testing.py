"""``wingslevel.testing``: the pytest plugin and the assertion helpers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import wingslevel as wl
from wingslevel.compare import paper_tables
from wingslevel.testing import assert_flights_equal, assert_trim_holds, assert_within_paper

pytest_plugins = ["pytester"]


def _flight(seed: int = 1, seconds: float = 5.0) -> wl.FlightResult:
    ac = wl.Aircraft.preset("aerosonde")
    wind = wl.Wind((0.0, 3.0, 0.0), "light", seed=seed)
    return wl.Simulator(ac, wl.autopilots.ratc(), wl.plans.rectangle(), wind).run(seconds)


def test_flights_equal_passes_for_the_same_seed_and_names_the_difference() -> None:
    a, b = _flight(), _flight()
    assert_flights_equal(a, b)
    c = dataclasses.replace(b, state=b.state.copy())
    c.state[200, 4] = np.nextafter(c.state[200, 4], np.inf)  # one bit of one value
    with pytest.raises(AssertionError, match=r"`state` at 1 place\(s\), first \(200, 4\)"):
        assert_flights_equal(a, c)
    assert_flights_equal(a, c, rtol=1e-12)
    with pytest.raises(AssertionError, match="`t` shape"):
        assert_flights_equal(a, _flight(seconds=4.0))
    with pytest.raises(AssertionError, match="`state`"):
        assert_flights_equal(a, _flight(seed=2))


def test_trim_holds_for_a_trim_and_not_for_a_perturbed_one(aerosonde, trim25) -> None:
    assert_trim_holds(aerosonde, trim25)

    @dataclasses.dataclass
    class Fake:
        state: np.ndarray
        inputs: np.ndarray
        va: float = 25.0

    bad_inputs = trim25.inputs.copy()
    bad_inputs[0] += 0.05  # 3 degrees more elevator: pitches
    with pytest.raises(AssertionError, match="not an equilibrium: q_dot"):
        assert_trim_holds(aerosonde, Fake(trim25.state, bad_inputs))  # type: ignore[arg-type]


def _paper_like(scale: float) -> tuple:
    paper = paper_tables()
    row = paper[(paper.flight == 2) & (paper.controller == "AOTC")].copy()
    for col in ("img450_rms_m", "roll_std_deg"):
        row[col] = row[col] * scale
    return row


@pytest.mark.parametrize(("scale", "ok"), [(1.0, True), (1.9, True), (0.55, True), (2.1, False)])
def test_within_paper_band(scale: float, ok: bool) -> None:
    stats = _paper_like(scale)
    if ok:
        assert_within_paper(stats, 2, controller="AOTC")
    else:
        with pytest.raises(AssertionError, match=r"img450_rms_m: .* \(paper 96.2\)"):
            assert_within_paper(stats, 2, controller="AOTC")


def test_within_paper_refuses_unknown_rows() -> None:
    with pytest.raises(wl.WingslevelError, match="no paper row"):
        assert_within_paper(_paper_like(1.0), 7, controller="AOTC")
    with pytest.raises(ValueError, match="`factor`"):
        assert_within_paper(_paper_like(1.0), 2, controller="AOTC", factor=1.0)


def test_plugin_fixtures_in_a_user_suite(pytester: pytest.Pytester) -> None:
    pytester.makeconftest('pytest_plugins = ["wingslevel.testing"]\n')
    pytester.makepyfile(
        """
        import wingslevel as wl
        from wingslevel.testing import assert_flights_equal, assert_trim_holds

        def test_fixtures(wl_aircraft, wl_trim, wl_flight):
            assert wl_aircraft.name == "aerosonde"
            assert_trim_holds(wl_aircraft, wl_trim)
            assert wl_flight.t[-1] > 19.9 and wl_flight.autopilot == "RATC"
            again = wl.Simulator(
                wl_aircraft, wl.autopilots.ratc(), wl.plans.rectangle(),
                wl.Wind((0.0, 3.0, 0.0), "light", seed=1),
            ).run(20.0)
            assert_flights_equal(wl_flight, again)
        """
    )
    res = pytester.runpytest_inprocess("-p", "no:cacheprovider", "-p", "no:nbmake")
    res.assert_outcomes(passed=1)


def test_assert_flights_equal_compares_every_field() -> None:
    from wingslevel import testing

    fields = {f.name for f in dataclasses.fields(wl.FlightResult)}
    assert set(testing._ARRAYS) | set(testing._OTHERS) == fields
