"""The survey-aware scheme (``wl.autopilots.survey``): RATC on imaging lines only,
bumpless hand-overs, hand-back with hysteresis, events, image offset against AOTC, and the
motor energy against the trim's power."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
import wingslevel as wl
from wingslevel import _core
from wingslevel import missions as ms

HOME = (47.0, 8.0, 500.0)


def _row(seq: int, cmd: int, frame: int, p: list[float], n: float = 0.0, e: float = 0.0) -> str:
    la, lo = (0.0, 0.0)
    alt = 0.0
    if cmd == 16:
        la, lo, _ = ms.ned_to_geodetic(n, e, 0.0, HOME)
        alt = 150.0
    return "\t".join(
        str(v) for v in [seq, 0, frame, cmd, *p, f"{float(la):.8f}", f"{float(lo):.8f}", alt, 1]
    )


def lawnmower(tmp: Path, lines: int = 4, length: float = 1200.0, spacing: float = 300.0) -> Path:
    """A fixed-wing lawnmower (north-south lines of ``length``), camera on per transect."""
    home = ["0", "1", "0", "16", "0", "0", "0", "0", f"{HOME[0]}", f"{HOME[1]}", f"{HOME[2]}", "1"]
    rows = ["\t".join(home)]
    seq = 1
    half = length / 2
    rows.append(_row(seq, 16, 3, [0, 0, 0, 0], -half - 300.0, 0.0))
    seq += 1
    for k in range(lines):
        e = k * spacing
        a, b = (-half, half) if k % 2 == 0 else (half, -half)
        rows.append(_row(seq, 16, 3, [0, 0, 0, 0], a, e))
        seq += 1
        rows.append(_row(seq, 206, 0, [40.0, 0, 1, 0]))
        seq += 1
        rows.append(_row(seq, 16, 3, [0, 0, 0, 0], b, e))
        seq += 1
        rows.append(_row(seq, 206, 0, [0, 0, 0, 0]))
        seq += 1
    p = tmp / "lawnmower.txt"
    p.write_text("QGC WPL 110\n" + "\n".join(rows) + "\n")
    return p


@pytest.fixture(scope="module")
def mission(tmp_path_factory: pytest.TempPathFactory) -> ms.Mission:
    return ms.load(lawnmower(tmp_path_factory.mktemp("survey")), agl_m=450.0)


def _fly(m: ms.Mission, ap: wl.AutopilotSpec, seed: int, gusts: str = "light") -> wl.FlightResult:
    ac = wl.Aircraft.preset("aerosonde")
    wind = wl.Wind((0.0, 3.0, 0.0), gusts, seed=seed, agl_m=450.0)
    return wl.Simulator(ac, ap, m.plan, wind, seed=seed).run(3600.0)


def line_offsets(m: ms.Mission, r: wl.FlightResult, settle_s: float = 10.0) -> np.ndarray:
    """|image-centre offset| of the photos on straight mission legs, leaving out the
    ``settle_s`` after each segment change and each survey event."""
    ph = ms.photos(r, m)
    ph = ph[~ph["gated"] & ~ph["transition"]]
    seg_t = r.t[1:][np.diff(r.segment.astype(int)) != 0]
    switches = np.concatenate([seg_t, [e["t_s"] for e in r.events]])
    t = ph["t_s"].to_numpy()
    keep = np.ones(len(t), dtype=bool)
    for ts in switches:
        keep &= ~((t >= ts) & (t < ts + settle_s))
    return np.abs(ph["centre_offset_m"].to_numpy()[keep])


def test_survey_flies_ratc_only_on_imaging_lines(mission: ms.Mission) -> None:
    r = _fly(mission, wl.autopilots.survey(), seed=1)
    kinds = [e["kind"] for e in r.events]
    # four imaging lines: RATC engaged on each, released at each end but the last (the
    # plan ends on it)
    assert kinds.count("engage") == 4, r.events
    assert kinds.count("release") == 3, r.events
    img = {k for k, s in enumerate(r.segments) if s.get("imaging") and not s["transition"]}
    for e in r.events:
        if e["kind"] == "engage":
            assert e["segment"] in img
        assert e["reason"]
    # between an engage and its release the wings are level (|phi| small), outside the
    # aircraft banks to turn
    phi = np.degrees(r.euler[:, 0])
    on = np.zeros(len(r.t), dtype=bool)
    t_on = None
    for e in r.events:
        if e["kind"] in ("engage", "re_engage"):
            t_on = e["t_s"]
        elif e["kind"] in ("release", "hand_back") and t_on is not None:
            on |= (r.t >= t_on + 3.0) & (r.t < e["t_s"])
            t_on = None
    assert on.any() and np.abs(phi[on]).max() < 3.0, np.abs(phi[on]).max()
    assert np.abs(phi[~on]).max() > 20.0  # the turns are banked


def test_survey_median_offset_at_most_half_of_aotc(mission: ms.Mission) -> None:
    """Issue 10's aim: 1.2 km lawnmower, 450 m AGL, 3 m/s crosswind, light gusts, 3 seeds,
    straight legs only, 10 s after each switch left out."""
    med = {}
    for name, ap in [("aotc", wl.autopilots.aotc()), ("survey", wl.autopilots.survey())]:
        off = np.concatenate([line_offsets(mission, _fly(mission, ap, s)) for s in (1, 2, 3)])
        assert len(off) > 60
        med[name] = float(np.median(off))
    assert med["survey"] <= 0.5 * med["aotc"], med


def _switch_steps(r: wl.FlightResult, window_s: float = 0.3) -> np.ndarray:
    """Largest per-step change of (phi_c, delta_a, delta_r), deg, within ``window_s`` of
    each survey event."""
    phi_c = np.degrees(r.commands[:, 1])
    da = np.degrees(r.inputs[:, 1])
    dr = np.degrees(r.inputs[:, 2])
    out = np.zeros(3)
    for e in r.events:
        if e["kind"] not in ("engage", "re_engage", "hand_back"):
            continue  # a release coincides with the path change of the next segment
        k = np.flatnonzero((r.t >= e["t_s"] - 0.02) & (r.t <= e["t_s"] + window_s))
        for j, col in enumerate((phi_c, da, dr)):
            out[j] = max(out[j], np.abs(np.diff(col[k])).max())
    return out


def test_handover_is_bumpless_hard_switch_steps(mission: ms.Mission) -> None:
    """Documented tolerance: per 10 ms step within 0.3 s of an engage or hand-back, the
    bank command and both surfaces change by at most 0.3 deg with the 2 s ramp; a hard
    switch (ramp 0) steps by several times more. Steady 3 m/s crosswind without gusts,
    so the measure is the switch's and not the sideslip hold's response to gusts."""
    soft = _switch_steps(_fly(mission, wl.autopilots.survey(), seed=2, gusts="none"))
    hard = _switch_steps(_fly(mission, wl.autopilots.survey(ramp_s=0.0), seed=2, gusts="none"))
    assert np.all(soft <= 0.3), soft
    assert np.all(hard > 4 * soft), (soft, hard)


def test_hand_back_on_large_heading_error_and_reengage(mission: ms.Mission) -> None:
    """A heading-error threshold below the settled RATC's errors in gusts forces hand-backs;
    RATC re-engages only after the on threshold has held (hysteresis), and the third
    hand-back on a leg aborts RATC there."""
    ap = wl.autopilots.survey(
        heading_error_off_rad=np.radians(1.0),
        heading_error_on_rad=np.radians(0.5),
        engage_s=0.5,
        max_handbacks=3,
    )
    r = _fly(mission, ap, seed=3, gusts="moderate")
    ev = r.events
    kinds = [e["kind"] for e in ev]
    assert "hand_back" in kinds and "re_engage" in kinds and "abort" in kinds, kinds
    for a, b in itertools.pairwise(ev):
        assert b["t_s"] >= a["t_s"]
        if a["kind"] == "hand_back" and b["kind"] == "re_engage":
            assert b["t_s"] - a["t_s"] >= 0.5 - 1e-9  # the dwell
    hb = [e for e in ev if e["kind"] == "hand_back"]
    assert all("heading error" in e["reason"] for e in hb)
    # never more than max_handbacks hand-backs on one segment
    for s in {e["segment"] for e in hb}:
        assert sum(e["segment"] == s for e in hb) <= 3


def test_survey_options_are_checked() -> None:
    with pytest.raises(wl.ParameterError, match="heading_error_on"):
        wl.autopilots.survey(
            heading_error_on_rad=np.radians(30.0), heading_error_off_rad=np.radians(20.0)
        )
    with pytest.raises(wl.ParameterError, match="max_handbacks"):
        wl.autopilots.survey(max_handbacks=0)
    with pytest.raises(wl.ParameterError, match="ramp_s"):
        wl.autopilots.survey(ramp_s=-1.0)
    # plans without imaging tags: the survey scheme is AOTC with the sideslip hold
    ac = wl.Aircraft.preset("aerosonde")
    plan = wl.plans.rectangle()
    a = wl.Simulator(ac, wl.autopilots.survey(), plan).run(30.0)
    b = wl.Simulator(
        ac,
        wl.autopilots.aotc(
            aotc_rudder="sideslip_hold", course_compensation=True, moment_compensation=True
        ),
        plan,
    ).run(30.0)
    assert a.events == []
    np.testing.assert_array_equal(a.state, b.state)


def test_motor_energy_equals_trim_power_times_time() -> None:
    """Independent anchor: at the 25 m/s trim, the book's motor equations give Omega from
    the torque balance, i = (V_in - K_Q Omega)/R and P = V_in i; a calm, straight, level
    flight at trim draws P * T."""
    ac = wl.Aircraft.preset("aerosonde")
    tr = wl.trim(ac, 25.0)
    dt_t = float(tr.inputs[3])
    # the 2nd-edition motor by hand (Beard & McLain 2nd ed., eq. 4.19-4.20)
    d = 0.508
    ct = (0.005230, 0.004970, -0.01664)
    kq = 60.0 / (2 * math.pi * 145.0)
    rm, i0, vmax, rho = 0.042, 1.5, 44.4, 1.2682
    va = 25.0
    v_in = vmax * dt_t
    a = rho * d**5 * ct[0] / (4 * math.pi**2)
    b = rho * d**4 * ct[1] * va / (2 * math.pi) + kq**2 / rm
    c = rho * d**3 * ct[2] * va**2 - kq * v_in / rm + kq * i0
    omega = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    p_trim = v_in * (v_in - kq * omega) / rm
    assert 100.0 < p_trim < 5000.0
    plan = wl.plans.waypoints([(0.0, 0.0), (5000.0, 0.0)], altitude_m=150.0, airspeed_mps=25.0)
    r = wl.Simulator(ac, wl.autopilots.aotc(), plan).run(60.0, until_plan_end=False)
    en = ms.flight_energy(r, ac)
    assert en is not None
    assert en.power_w[5:] == pytest.approx(p_trim, rel=1e-3)
    assert en.energy_wh == pytest.approx(p_trim * 60.0 / 3600.0, rel=1e-3)
    # no tagged imaging line on a plain waypoint plan
    assert en.imaging_km == 0.0 and math.isnan(en.energy_wh_per_km)
    with pytest.raises(ValueError, match="same length"):
        _core.motor_power(ac, [25.0], [0.5, 0.6])


def test_cli_survey_scheme_writes_energy_and_events(tmp_path: Path) -> None:
    import json

    from wingslevel.missions.cli import main

    src = lawnmower(tmp_path, lines=2, length=800.0)
    out = tmp_path / "out"
    rc = main([str(src), "--scheme", "survey", "--wind", "3", "--agl-m", "450", "--out", str(out)])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["scheme"] == "survey"
    assert s["energy_wh"] > 0 and s["energy_wh_per_km"] > 0
    # on the lines alone: 1.6 km at about the trim's power and 25 m/s (well under the
    # whole flight's energy per line km, which carries the transit and turns)
    assert 0 < s["imaging_wh_per_km"] < s["energy_wh_per_km"]
    # imaging line flown: about 2 x 800 m
    assert s["imaging_km"] == pytest.approx(1.6, rel=0.1)
    assert s["survey_events"]["engage"] == 2
    assert (out / "events.csv").is_file()


def test_events_in_batches_equal_single_runs(mission: ms.Mission) -> None:
    ac = wl.Aircraft.preset("aerosonde")

    def sim(seed: int) -> wl.Simulator:
        wind = wl.Wind((0.0, 3.0, 0.0), "light", seed=seed, agl_m=450.0)
        return wl.Simulator(ac, wl.autopilots.survey(), mission.plan, wind, seed=seed)

    single = [sim(s).run(3600.0) for s in (1, 2)]
    batch = wl.run_batch([sim(s) for s in (1, 2)], 3600.0)
    for a, b in zip(single, batch, strict=True):
        assert a.events and a.events == b.events
        np.testing.assert_array_equal(a.state, b.state)
    # thinned, the batch comes stacked: each flight's events are cut from one list
    thin = wl.run_batch([sim(s) for s in (1, 2)], 3600.0, record_every=500)
    assert type(thin[0]).__name__ == "_StackedFlightResult"
    assert [b.events for b in thin] == [a.events for a in single]
    # a second run without reset reports only its own events
    s = sim(1)
    first = s.run(120.0, until_plan_end=False)
    second = s.run(3600.0)
    assert first.events + second.events == single[0].events
    # the same in batches: thinned (short histories, stacked columns) and every step
    for every in (100, 1):
        s = sim(1)
        first = wl.run_batch([s], 120.0, until_plan_end=False, record_every=every)[0]
        second = wl.run_batch([s], 3600.0, record_every=every)[0]
        assert first.events and first.events + second.events == single[0].events


def test_survey_spec_pickles_as_the_survey_scheme(mission: ms.Mission) -> None:
    """A pickled survey spec is rebuilt by its own call (not as its AOTC base): the
    unpickled copy flies the same flight, events included, bit for bit."""
    import pickle

    ap = wl.autopilots.survey(ramp_s=1.5, max_handbacks=2)
    copy = pickle.loads(pickle.dumps(ap))
    assert copy.name == ap.name
    a, b = _fly(mission, ap, seed=2), _fly(mission, copy, seed=2)
    assert a.events and a.events == b.events
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.inputs, b.inputs)


def test_survey_engages_on_transects_cut_into_collinear_pieces() -> None:
    """The vendored MAVSDK survey (a multirotor plan) triggers through its turnarounds, so
    each 55 m transect is three collinear imaging segments of 10, 35 and 10 m (0.4, 1.4
    and 0.4 s at 25 m/s), each shorter than the 2 s engage dwell. The dwell runs on over
    the pieces of one line: RATC engages 2 s after the line starts (it never did while
    the dwell restarted per piece). The second transect is re-acquired late and its
    pieces last 1.9 s in all, under the dwell; with a 0.5 s dwell both engage."""
    data = Path(__file__).resolve().parents[1] / "data" / "missions"
    m = ms.load(data / "mavsdk_qgroundcontrol_sample_with_survey.plan", agl_m=150.0)
    ac = wl.Aircraft.preset("aerosonde")
    wind = wl.Wind((0.0, 3.0, 0.0), "light", seed=2, agl_m=150.0)
    segs = m.plan.segments()
    lines = [k for k, s in enumerate(segs) if s["imaging"] and not s["transition"]]
    # two runs of three consecutive pieces
    runs = [lines[:3], lines[3:]]
    assert all(r == list(range(r[0], r[0] + 3)) for r in runs), lines
    r = wl.Simulator(ac, wl.autopilots.survey(), m.plan, wind, seed=2).run(3600.0)
    k = r.segment.astype(int)
    starts = [float(r.t[np.flatnonzero(k == run[0])[0]]) for run in runs]
    piece_s = [np.ptp(r.t[k == j]) for j in runs[0]]
    assert max(piece_s) < 2.0  # every piece is shorter than the dwell
    eng = [e for e in r.events if e["kind"] == "engage"]
    assert len(eng) == 1 and eng[0]["segment"] in runs[0], r.events
    # within three 10 ms steps (events carry the step's start time, records its end)
    assert eng[0]["t_s"] - starts[0] == pytest.approx(2.0, abs=0.03)
    r = wl.Simulator(ac, wl.autopilots.survey(engage_s=0.5), m.plan, wind, seed=2).run(3600.0)
    eng = [e for e in r.events if e["kind"] == "engage"]
    assert [e["segment"] in run for e, run in zip(eng, runs, strict=True)] == [True, True]
