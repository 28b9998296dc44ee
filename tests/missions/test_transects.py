"""Regenerating a QGC survey's items when ``TransectStyleComplexItem.Items`` is missing.

Independent anchor: the stored ``Items`` of the original files (what QGC generated), read
back after removing them from a copy; and the geometry of a synthetic rectangle (bearing,
spacing, turnaround length) from QGC's documented semantics."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from wingslevel import missions as ms
from wingslevel.errors import MissionFormatError
from wingslevel.missions.transects import survey_transects

DATA = Path(__file__).resolve().parents[1] / "data" / "missions"
SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "missions"


def _strip_items(src: Path, dst: Path) -> Path:
    doc = json.loads(src.read_text())
    for it in doc["mission"]["items"]:
        if it.get("type") == "ComplexItem":
            del it["TransectStyleComplexItem"]["Items"]
    dst.write_text(json.dumps(doc))
    return dst


def _check_same_items(src: Path, tmp: Path) -> ms.Mission:
    orig = ms.load(src)
    regen = ms.load(_strip_items(src, tmp / src.name))
    assert any("regenerated from the polygon" in n for n in regen.notes), regen.notes
    a, b = orig.items, regen.items
    assert [x.command for x in a] == [x.command for x in b]
    assert [x.frame for x in a] == [x.frame for x in b]
    for x, y in zip(a, b, strict=True):
        # camera distance and the trigger-once flag (on the stop items, d = 0, QGC wrote
        # p3 = 1 or 0 by QGC version); altitude
        k = 3 if x.command != 206 or x.params[0] > 0 else 2
        np.testing.assert_allclose(x.params[:k], y.params[:k], equal_nan=True)
        if x.command == 16:
            assert y.alt == x.alt
            dn = (x.lat - y.lat) * 111_320.0
            de = (x.lon - y.lon) * 111_320.0 * math.cos(math.radians(x.lat))
            assert math.hypot(dn, de) < 0.01, (x.source, dn, de)
    # and the flown legs are the same
    np.testing.assert_allclose(
        orig.legs[["start_n", "start_e", "end_n", "end_e"]].to_numpy(),
        regen.legs[["start_n", "start_e", "end_n", "end_e"]].to_numpy(),
        atol=0.01,
    )
    return regen


def test_mavsdk_survey_regenerated_equals_its_stored_items(tmp_path: Path) -> None:
    """Turnarounds with the camera on through them (206 after the first turnaround and each
    entry, one 206(0) at the end), angle 90, TSCI v1."""
    _check_same_items(DATA / "mavsdk_qgroundcontrol_sample_with_survey.plan", tmp_path)


@pytest.mark.needs_shared("missions")
def test_uavrmp_survey_regenerated_equals_its_stored_items(tmp_path: Path) -> None:
    """21 transects, angle 236 (folded to 56), entry BottomRight, camera on and off per
    transect, 8-vertex polygon (GPL file: only where ../shared is present)."""
    src = SHARED / "uavrmp_tutdata_qgc_survey.plan"
    if not src.exists():
        pytest.skip(f"{src} absent (GPL-licensed, not vendored)")
    _check_same_items(src, tmp_path)


def _bearing_len(
    a: tuple[float, float], b: tuple[float, float], lat0: float
) -> tuple[float, float]:
    dn = (b[0] - a[0]) * 111_320.0
    de = (b[1] - a[1]) * 111_320.0 * math.cos(math.radians(lat0))
    return math.degrees(math.atan2(de, dn)) % 360.0, math.hypot(dn, de)


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0, 236.0])
def test_synthetic_rectangle_lines_follow_the_angle_and_spacing(angle: float) -> None:
    """QGC's semantics: lines at the bearing ``angle`` (mod 180), ``spacing`` apart, a
    lawnmower (alternate directions), extended by the turnaround at both ends."""
    lat0, lon0 = 47.0, 8.0
    dn, de = 600.0 / 111_320.0, 800.0 / (111_320.0 * math.cos(math.radians(lat0)))
    poly = [(lat0 + dn, lon0), (lat0 + dn, lon0 + de), (lat0, lon0 + de), (lat0, lon0)]
    lines = survey_transects(poly, angle, 50.0, turnaround_m=20.0)
    assert len(lines) >= 10
    want = angle % 180.0
    for k, ln in enumerate(lines):
        assert [p[2] for p in ln] == ["turnaround", "entry", "exit", "turnaround"]
        b, _ = _bearing_len(ln[0][:2], ln[-1][:2], lat0)
        assert min(abs(b - want) % 180.0, 180.0 - abs(b - want) % 180.0) < 0.05, (k, b)
        _, ta = _bearing_len(ln[0][:2], ln[1][:2], lat0)
        assert ta == pytest.approx(20.0, rel=2e-3)
        if k:
            b_prev, _ = _bearing_len(lines[k - 1][0][:2], lines[k - 1][-1][:2], lat0)
            assert abs(((b - b_prev + 180.0) % 360.0) - 180.0) > 179.0  # reversed: lawnmower
            # spacing: distance of this line's entry from the previous line
            p, q = lines[k - 1][1][:2], lines[k - 1][2][:2]
            r = ln[1][:2]
            ux = np.array(_en(q, lat0)) - np.array(_en(p, lat0))
            v = np.array(_en(r, lat0)) - np.array(_en(p, lat0))
            d = abs(ux[0] * v[1] - ux[1] * v[0]) / np.linalg.norm(ux)
            assert d == pytest.approx(50.0, rel=3e-3), (k, d)


def _en(p: tuple[float, float], lat0: float) -> tuple[float, float]:
    return ((p[1] - 8.0) * 111_320.0 * math.cos(math.radians(lat0)), (p[0] - lat0) * 111_320.0)


def test_regeneration_refuses_what_it_does_not_reproduce(tmp_path: Path) -> None:
    src = DATA / "mavsdk_qgroundcontrol_sample_with_survey.plan"
    doc = json.loads(src.read_text())
    cplx = next(it for it in doc["mission"]["items"] if it.get("type") == "ComplexItem")
    del cplx["TransectStyleComplexItem"]["Items"]
    cplx["TransectStyleComplexItem"]["HoverAndCapture"] = True
    p = tmp_path / "hover.plan"
    p.write_text(json.dumps(doc))
    with pytest.raises(MissionFormatError, match=r"mission.items\[1\].*HoverAndCapture"):
        ms.load(p)
    cplx["TransectStyleComplexItem"]["HoverAndCapture"] = False
    cplx["complexItemType"] = "CorridorScan"
    p.write_text(json.dumps(doc))
    with pytest.raises(MissionFormatError, match="corridor scan"):
        ms.load(p)


def test_min_turn_radius_is_the_cores_turn_with_the_presets_gravity() -> None:
    """Beard & McLain eq. 9.14 at the downwind ground speed; the mission loader used to keep
    its own copy with another gravity (9.80665 against the presets' 9.81)."""
    import inspect
    import math

    import pytest
    import wingslevel as wl
    from wingslevel.missions import min_turn_radius

    assert wl._core.G_DEFAULT == wl.Aircraft.preset("aerosonde").to_dict()["air"]["g"]
    want = 28.0**2 / (9.81 * math.tan(math.radians(45.0)))
    assert min_turn_radius(25.0, 45.0, wind_mps=-3.0) == pytest.approx(want, rel=1e-12)
    with pytest.raises(wl.ParameterError, match="airspeed_mps"):
        min_turn_radius(0.0)
    with pytest.raises(wl.ParameterError, match=r"`max_bank_deg` = 90.*\(0, 90\)"):
        min_turn_radius(25.0, 90.0)
    sig = inspect.signature(wl._core.min_turn_radius)
    assert sig.parameters["g_mps2"].default == wl._core.G_DEFAULT
