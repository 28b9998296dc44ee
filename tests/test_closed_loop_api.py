"""Closed-loop flights through the Python API: the paper's qualitative findings, the table
layout, determinism and bad input."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import numpy as np
import pytest
import wingslevel as wl
from wingslevel.compare import paper_tables
from wingslevel.testing import assert_flights_equal

WIND = (0.0, 3.0, 0.0)  # 3 m/s from the west


def fly(ac: wl.Aircraft, ap: wl.AutopilotSpec, plan: wl.Plan, seed: int = 1) -> wl.FlightResult:
    return wl.Simulator(ac, ap, plan, wl.Wind(WIND, "light", seed=seed)).run()


def test_ratc_trades_tracking_for_roll_and_image_error(aerosonde: wl.Aircraft) -> None:
    plan = wl.plans.rectangle()
    a = fly(aerosonde, wl.autopilots.aotc(), plan).stats().set_index("segment").loc["whole"]
    r = fly(aerosonde, wl.autopilots.ratc(), plan).stats().set_index("segment").loc["whole"]
    assert r.roll_rms_deg < a.roll_rms_deg / 2, (a.roll_rms_deg, r.roll_rms_deg)
    assert r.img450_rms_m < a.img450_rms_m / 2, (a.img450_rms_m, r.img450_rms_m)
    assert r.lat_std_m > a.lat_std_m, (a.lat_std_m, r.lat_std_m)


def test_stats_layout_and_identities(aerosonde: wl.Aircraft) -> None:
    res = fly(aerosonde, wl.autopilots.aotc(), wl.plans.circle())
    assert res.end == "plan_finished"
    st = res.stats(agl_m=(150, 450), convention="paper")
    assert st.attrs["convention"] == "paper" and set(st["convention"]) == {"paper"}
    paper = paper_tables()
    shared_cols = [c for c in paper.columns if c not in ("flight",)]
    assert set(shared_cols) <= set(st.columns)
    w = st.set_index("segment").loc["whole"]
    assert w.img450_rms_m == pytest.approx(np.hypot(w.img450_mean_m, w.img450_std_m), rel=1e-9)
    # conventions differ only in the sign of the means; the API default is "right"
    right = res.stats().set_index("segment").loc["whole"]
    assert right.convention == "right"
    assert right.img450_mean_m == pytest.approx(-w.img450_mean_m)
    assert right.img450_std_m == pytest.approx(w.img450_std_m)
    # in a clockwise orbit AOTC banks right: image error mean ~ h tan(phi_mean), paper sign
    assert w.roll_mean_deg > 5
    assert w.img450_mean_m == pytest.approx(450 * np.tan(np.radians(w.roll_mean_deg)), rel=0.1)
    df = res.to_pandas()
    assert len(df) == len(res.t) and {"phi", "beta", "delta_r", "lateral_error"} <= set(df.columns)


def test_batch_equals_single_runs(aerosonde: wl.Aircraft) -> None:
    plan = wl.plans.figure_eight()
    sims = [
        wl.Simulator(aerosonde, wl.autopilots.ratc(), plan, wl.Wind(WIND, "light", seed=s))
        for s in (1, 2, 3)
    ]
    batch = wl.run_batch(sims, 60.0)
    for s, b in zip((1, 2, 3), batch, strict=True):
        single = wl.Simulator(
            aerosonde, wl.autopilots.ratc(), plan, wl.Wind(WIND, "light", seed=s)
        ).run(60.0)
        np.testing.assert_array_equal(single.state, b.state)
    assert not np.array_equal(batch[0].state, batch[1].state)


def test_one_aircraft_object_at_two_steps_flies_each_step() -> None:
    """Simulators built from one `Aircraft` share its model per step: a batch mixing two
    steps flies each simulator at its own, equal to one built from a fresh object."""
    air = wl.Aircraft.preset("aerosonde")
    plan = wl.plans.circle(turns=None)
    sims = [wl.Simulator(air, wl.autopilots.aotc(), plan, None, dt) for dt in (0.01, 0.02, 0.01)]
    batch = wl.run_batch(sims, 2.0, False)
    assert [len(b.t) for b in batch] == [200, 100, 200]
    for dt, b in zip((0.01, 0.02), batch, strict=False):
        fresh = wl.Aircraft.preset("aerosonde")
        alone = wl.Simulator(fresh, wl.autopilots.aotc(), plan, None, dt).run(2.0, False)
        np.testing.assert_array_equal(alone.state, b.state)
    np.testing.assert_array_equal(batch[0].state, batch[2].state)


@pytest.mark.parametrize(
    ("duration", "until_plan_end", "every"),
    [(3600.0, True, 25), (2.0, False, 1), (0.05, False, 10)],
)
def test_batch_results_equal_single_runs_field_by_field(
    aerosonde: wl.Aircraft, duration: float, until_plan_end: bool, every: int
) -> None:
    """Short histories come stacked from Rust and are cut per flight (nine flights: the
    reshaped path for equal lengths): plans ending at different times (ragged), equal
    lengths, and no samples at all; every field of every result as a single run gives it."""

    def make() -> list[wl.Simulator]:
        return [
            wl.Simulator(
                aerosonde,
                wl.autopilots.ratc(),
                wl.plans.circle(turns=turns),
                wl.Wind(WIND, "light", seed=i) if i % 2 else None,
            )
            for i, turns in enumerate((0.05, 0.15, 0.1, 0.2, 0.05, 0.1, 0.05, 0.15, 0.1))
        ]

    batch = wl.run_batch(make(), duration, until_plan_end, every)
    singles = [s.run(duration, until_plan_end, every) for s in make()]
    assert len(batch) == len(singles)
    lengths = {len(b.t) for b in batch}
    assert (len(lengths) > 1) == until_plan_end
    for b, s in zip(batch, singles, strict=True):
        assert_flights_equal(b, s)
    assert wl.run_batch([], duration, until_plan_end, every) == []


def test_batch_results_pickle_and_copy_as_plain_single_flights(aerosonde: wl.Aircraft) -> None:
    """Short batch histories share stacked columns; a result pickled or copied holds only
    its own flight, as a plain FlightResult equal field by field."""
    sims = [
        wl.Simulator(aerosonde, wl.autopilots.aotc(), wl.plans.circle(turns=None), None)
        for _ in range(16)
    ]
    batch = wl.run_batch(sims, 2.0, record_every=1)
    one = batch[3]
    own = sum(getattr(one, k).nbytes for k in ("t", "state", "inputs", "euler", "commands"))
    blob = pickle.dumps(one)
    assert len(blob) < 3 * own  # not the 16 flights' columns
    for copy_ in (pickle.loads(blob), copy.deepcopy(one), copy.copy(one)):
        assert type(copy_) is wl.FlightResult
        assert_flights_equal(copy_, one)
    # fields can be set and replaced as on any FlightResult
    changed = dataclasses.replace(one, end="duration", autopilot="mine")
    assert changed.autopilot == "mine"
    np.testing.assert_array_equal(changed.state, one.state)
    one.autopilot = "renamed"
    assert one.autopilot == "renamed" and batch[4].autopilot != "renamed"
    # each flight's arrays are its own rows, and its segments list its own copy
    assert one.t.shape == (200,) and batch[4].state.shape == (200, 13)
    one.segments.clear()
    assert wl.run_batch([sims[3]], 0.1)[0].segments


def test_batch_takes_any_iterable_of_simulators(aerosonde: wl.Aircraft) -> None:
    def make() -> list[wl.Simulator]:
        return [
            wl.Simulator(aerosonde, wl.autopilots.ratc(), wl.plans.circle(turns=None), None)
            for _ in range(3)
        ]

    want = wl.run_batch(make(), 0.5)
    for sims in (iter(make()), tuple(make()), (s for s in make())):
        got = wl.run_batch(sims, 0.5, progress=isinstance(sims, tuple))
        assert len(got) == 3
        for a, b in zip(got, want, strict=True):
            np.testing.assert_array_equal(a.state, b.state)


def test_user_gains_are_accepted(aerosonde: wl.Aircraft) -> None:
    synthesized = wl.autopilots.ratc().gains(aerosonde)
    spec = wl.autopilots.ratc(gains=synthesized)
    a = wl.Simulator(aerosonde, spec, wl.plans.rectangle()).run(30.0)
    b = wl.Simulator(aerosonde, wl.autopilots.ratc(), wl.plans.rectangle()).run(30.0)
    np.testing.assert_array_equal(a.state, b.state)
    with pytest.raises(ValueError, match="unknown gain"):
        wl.autopilots.ratc(gains={"rudder_magic": 1.0})


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: wl.autopilots.blended(1.5), "kappa"),
        (lambda: wl.plans.circle(radius_m=-10), "radius"),
        (lambda: wl.plans.figure_eight(side_m=100, fillet_radius_m=120), "radius"),
        (lambda: wl.Wind((0, 0, 0), "hurricane"), "gusts"),
        (lambda: wl.autopilots.ratc(heading_wn=0.0), "heading_wn"),
        (lambda: wl.autopilots.aotc(slew_rate_rad_s=-1.0), "rate"),
    ],
)
def test_bad_closed_loop_input(build, match) -> None:
    with pytest.raises(ValueError, match=match):
        build()


def test_simulator_type_checks(aerosonde: wl.Aircraft) -> None:
    with pytest.raises(TypeError, match="plan"):
        wl.Simulator(aerosonde, wl.autopilots.ratc(), "rectangle")  # type: ignore[arg-type]
    sim = wl.Simulator(aerosonde, wl.autopilots.ratc(), wl.plans.rectangle())
    with pytest.raises(ValueError, match="duration"):
        sim.run(-1.0)


def test_compare_job_runs_and_reports_ratios(tmp_path) -> None:
    from wingslevel import compare

    res = compare.run_compare(seeds=(1,), progress=False)
    assert set(res.table.flight) == {1, 2, 3}
    assert not res.warnings, res.warnings
    # the paper's qualitative finding on roll holds on every plan: RATC rolls less on every
    # row, by half or more on the four main segments (the GoPro window is not fitted)
    assert (res.ratios.roll_rms_sim > 1).all(), res.ratios
    main = [
        (f, s) in set(compare.MAIN_SEGMENTS)
        for f, s in zip(res.ratios.flight, res.ratios.segment, strict=True)
    ]
    assert (res.ratios.roll_rms_sim[main] > 1.5).all(), res.ratios
    # every simulated ratio is computed (img450 is the column the paper also has)
    sim_cols = [c for c in res.ratios.columns if c.endswith("_sim")]
    assert res.ratios[sim_cols].notna().all().all(), res.ratios
    files = compare.write_outputs(res, tmp_path)
    assert any(f.suffix == ".png" for f in files) and (tmp_path / "flight_tables.csv").exists()
    assert "Minion" in (tmp_path / "tables.txt").read_text()


def test_compare_cli_states_conditions_and_ratc_options(tmp_path, capsys) -> None:
    from wingslevel import compare

    prof = wl.profiles.load("designed/flight2").replace(
        **{"autopilot.ratc.moment_compensation": True, "plan.laps": 1.0}
    )
    path = tmp_path / "mc.toml"
    path.write_text(prof.to_toml())
    argv = ["--out", str(tmp_path), "--seeds", "1", "--wind", "2", "--gusts", "none"]
    assert compare.main([*argv, "--quiet", "--no-figures", "--profile", str(path)]) == 0
    text = capsys.readouterr().out
    assert "wind 2 m/s from 270 deg, gusts x0 of Dryden light" in text
    assert "RATC options beyond the paper: moment_compensation" in text
    with pytest.raises(SystemExit):
        compare.main([*argv, "--seeds", "0"])


def test_plot_and_progress_bar(aerosonde: wl.Aircraft, capsys) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sims = [
        wl.Simulator(aerosonde, wl.autopilots.ratc(), wl.plans.circle(), seed=s) for s in (1, 2)
    ]
    rs = wl.run_batch(sims, 20.0, progress=True)
    assert "flights" in capsys.readouterr().err
    fig = rs[0].plot()
    assert len(fig.axes) == 7
    plt.close(fig)


def test_course_compensation_removes_most_of_ratcs_standing_offset(aerosonde: wl.Aircraft) -> None:
    # The paper's RATC commands psi_c = chi_c; course = heading + sideslip (+ crab), so in the
    # orbit it settles outside the circle. Commanding psi_c = chi_c - (chi - psi) removes
    # the measured difference: the spread and the mean offset must both shrink a lot.
    plan = wl.plans.circle()
    wind = wl.Wind(WIND, "light", seed=1)
    plain = wl.Simulator(aerosonde, wl.autopilots.ratc(), plan, wind).run()
    comp = wl.Simulator(aerosonde, wl.autopilots.ratc(course_compensation=True), plan, wind).run()
    p = plain.stats(convention="right").set_index("segment").loc["whole"]
    c = comp.stats(convention="right").set_index("segment").loc["whole"]
    assert comp.end == "plan_finished"
    assert abs(c.lat_mean_m) < 0.6 * abs(p.lat_mean_m), (p.lat_mean_m, c.lat_mean_m)
    assert c.lat_std_m < 0.5 * p.lat_std_m, (p.lat_std_m, c.lat_std_m)
    assert c.roll_rms_deg < 5.0  # still wings level


def test_moment_compensation_flies_ratc_wings_level(aerosonde: wl.Aircraft) -> None:
    # Plain RATC holds the wings level only through a standing bank error against the
    # dihedral moment C_ell_beta beta of its skidding turns; the aileron feed-forward of
    # moment_compensation cancels it (and the rudder the weathercock moment), so the roll
    # RMS and the image error at 450 m must fall a lot, the plan still flown to the end.
    plan = wl.plans.rectangle()
    plain = fly(aerosonde, wl.autopilots.ratc(), plan)
    comp = fly(aerosonde, wl.autopilots.ratc(moment_compensation=True), plan)
    p = plain.stats().set_index("segment").loc["whole"]
    c = comp.stats().set_index("segment").loc["whole"]
    assert comp.end == "plan_finished"
    assert c.roll_rms_deg < 0.25 * p.roll_rms_deg, (p.roll_rms_deg, c.roll_rms_deg)
    assert c.img450_rms_m < 0.5 * p.img450_rms_m, (p.img450_rms_m, c.img450_rms_m)
    assert float(np.max(np.abs(comp.lateral_error))) < 80.0  # the RATC tube


def test_moment_compensation_saturates_the_weak_sideforce_rudder() -> None:
    # Finding, asserted so that a change shows up: with a third of the Aerosonde's side
    # force the RATC turns need 30-45 deg of sideslip; cancelling the weathercock moment
    # then asks for more rudder than there is, and the track is lost on the rectangle.
    ac = wl.Aircraft.preset("aerosonde_weak_sideforce")
    plan = wl.plans.rectangle()
    plain = fly(ac, wl.autopilots.ratc(), plan)
    comp = fly(ac, wl.autopilots.ratc(moment_compensation=True), plan)
    limit = ac.delta_r_max
    sat = [float(np.mean(np.abs(r.to_pandas().delta_r) >= limit - 1e-9)) for r in (plain, comp)]
    assert sat[1] > 0.25 > sat[0], sat
    lat = [float(np.std(r.lateral_error)) for r in (plain, comp)]
    assert lat[1] > 2.0 * lat[0], lat


def test_default_names_state_the_options() -> None:
    assert wl.autopilots.ratc().name == "RATC"
    assert wl.autopilots.aotc().name == "AOTC"
    spec = wl.autopilots.ratc(moment_compensation=True, slew_rate_rad_s=np.radians(20.0))
    assert spec.name == "RATC (slewing, moment compensation)"
    assert wl.autopilots.ratc(course_compensation=True, name="mine").name == "mine"


@pytest.mark.parametrize(("flight", "plan"), [(1, "figure_eight"), (3, "rectangle")])
def test_paper_image_error_ratio_on_the_stand_in(flight: int, plan: str) -> None:
    """The paper's main finding as a ratio from its own tables: AOTC's image RMS at 450 m
    over RATC's (flight 1: 1.93, the two halves pooled; flight 3: 2.19). The Minion
    stand-in (preset aerosonde_weak_sideforce) with the textbook design reproduces it within 20 %. (Flight 2, the circle, does not:
    the paper's 3.66 against 1.1 here, and is not asserted.)"""
    paper = paper_tables()
    rows = paper[paper.flight == flight]
    if flight == 1:  # two halves of equal length: pool the mean squares
        rms = rows.groupby("controller")["img450_rms_m"].apply(lambda v: np.sqrt((v**2).mean()))
    else:
        rms = rows[rows.segment == "whole"].set_index("controller")["img450_rms_m"]
    want = rms["AOTC"] / rms["RATC"]
    ac = wl.Aircraft.preset("aerosonde_weak_sideforce")
    p = getattr(wl.plans, plan)()
    got = {
        name: fly(ac, getattr(wl.autopilots, name)(), p).stats().set_index("segment")
        for name in ("aotc", "ratc")
    }
    ratio = got["aotc"].loc["whole", "img450_rms_m"] / got["ratc"].loc["whole", "img450_rms_m"]
    assert ratio == pytest.approx(want, rel=0.2), (ratio, want)
