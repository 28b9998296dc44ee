"""Endless missions (DO_JUMP for ever, LOITER_UNLIM) are flown until the duration limit:
the unrolled loop outlasts the flight and stays bounded.

Independent anchor: the circuit's length. A square of side L flown at airspeed V in wind
W takes at least 4 L / (V + W) per lap, so covering T s takes at least
T (V + W) / (4 L) laps; the unrolling must give no fewer, and no more than the bound
(1.1 T + 120 s) allows plus a lap."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import wingslevel as wl
from wingslevel import missions as ms
from wingslevel.missions.cli import main

HOME = (47.0, 8.0, 500.0)


def _wp(jid: int, n: float, e: float) -> dict:
    la, lo, _ = ms.ned_to_geodetic(n, e, 0.0, HOME)
    return {
        "type": "SimpleItem",
        "command": 16,
        "frame": 3,
        "doJumpId": jid,
        "params": [0, 0, 0, None, float(la), float(lo), 150.0],
        "autoContinue": True,
    }


def _write_plan(path: Path, items: list[dict]) -> Path:
    """Write a QGroundControl ``.plan`` of ``items`` (home ``HOME``) to ``path``."""
    doc = {
        "fileType": "Plan",
        "version": 1,
        "mission": {"version": 2, "plannedHomePosition": list(HOME), "items": items},
    }
    path.write_text(json.dumps(doc))
    return path


def _circuit(tmp: Path, side: float = 1000.0) -> Path:
    items = [
        _wp(1, 0.0, 0.0),
        _wp(2, side, 0.0),
        _wp(3, side, side),
        _wp(4, 0.0, side),
        _wp(5, 0.0, 0.0),
        {
            "type": "SimpleItem",
            "command": 177,
            "frame": 2,
            "doJumpId": 6,
            "params": [2, -1, 0, 0, 0, 0, 0],
            "autoContinue": True,
        },
    ]
    return _write_plan(tmp / "circuit.plan", items)


@pytest.mark.parametrize(("duration", "wind"), [(600.0, 0.0), (3 * 3600.0, 5.0)])
def test_endless_loop_is_unrolled_to_the_duration(
    tmp_path: Path, duration: float, wind: float
) -> None:
    side, va = 1000.0, 25.0
    m = ms.load(_circuit(tmp_path, side), max_duration_s=duration, wind_mps=wind)
    assert m.end == "duration"
    assert any("endless DO_JUMP loop unrolled" in n for n in m.notes), m.notes
    laps = (len(m.legs) - 1) / 4  # the first leg is the flight to the first corner
    need = duration * (va + wind) / (4 * side)
    most = (1.1 * duration + 120.0) * (va + wind) / (4 * side) + 1
    assert need <= laps <= most, (laps, need, most)
    assert len(m.legs) <= ms.sequence.MAX_LEGS


def test_endless_circuit_flies_to_the_duration_limit(tmp_path: Path) -> None:
    rc = main(
        [str(_circuit(tmp_path, 600.0)), "--max-duration-s", "400", "--out", str(tmp_path / "o")]
    )
    assert rc == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["end"] == "duration" and s["mission_end"] == "duration"
    assert s["flight_s"] == pytest.approx(400.0, abs=0.05)
    assert any("duration limit (400 s)" in n for n in s["notes"])


def test_loiter_unlim_is_flown_until_the_duration(tmp_path: Path) -> None:
    items = [
        _wp(1, 500.0, 0.0),
        {
            "type": "SimpleItem",
            "command": 17,
            "frame": 3,
            "doJumpId": 2,
            "params": [
                0,
                0,
                150,
                None,
                *map(float, ms.ned_to_geodetic(500.0, 400.0, 0, HOME)[:2]),
                150.0,
            ],
            "autoContinue": True,
        },
    ]
    m = ms.load(_write_plan(tmp_path / "loiter.plan", items), max_duration_s=300.0)
    assert m.end == "loiter_unlim"
    r = wl.Simulator(wl.Aircraft.preset("aerosonde"), wl.autopilots.aotc(), m.plan).run(300.0)
    assert r.end == "duration" and r.t[-1] == pytest.approx(300.0, abs=0.02)
    # on the orbit at the end: 150 m from its centre (within the guidance's settling)
    n, e = r.state[-1, 0], r.state[-1, 1]
    assert math.hypot(n - 500.0, e - 400.0) == pytest.approx(150.0, abs=10.0)
