"""Sideslip-augmented yaw fit on nonlinear-simulator tlogs (with AOA_SSA), and AOA_SSA loading.

Model (``fit_yaw(..., beta="auto")`` when the log has sideslip that identifies it)::

    psi_ddot = -a1 psi_dot + a2 delta_r + c_beta beta + c_p p + c_da delta_a + d,
    c_beta = (1/2) rho Va^2 S b C_r_beta   (Aerosonde: C_r_beta = 0.031017, c_beta = 19.58)

Measured (seeds 0-3, 100 s, 50 Hz, AOA_SSA noise 0.3 deg), relative to ``wl.linear_model``:

1. The colleague's excitation (rudder 4-8 Hz, aileron 3-6 Hz; ``test_nonlinear_synthetic``):
   sideslip is NOT usable. Above the dutch roll the rudder makes sideslip only through its
   side force, ``beta ~ Y_dr delta_r / (j omega Va)``: ~0.01 deg, 30x below the sensor noise
   (filtered SNR ~1.0), and in phase with ``r``, which is why eq:gen51's ``a1`` is biased
   (a_psi1 + 0.118 in the limit). ``"auto"`` therefore fits eq:gen51 and says why; the bias
   remains (a_psi1 +18.6, +8.6, +18.8, +5.4 %; a_psi2 +2.2..+2.6 %); ``beta=True`` is
   refused (c_beta -96..-103 %, i.e. attenuated to zero by the noise; a_psi1 +16..+27 %).
2. Broad-band excitation through the dutch roll (rudder 0.2-8 Hz, aileron 0.3-6 Hz, same
   amplitudes): 1-2 deg of sideslip. eq:gen51 is far off (a_psi1 +57..+102 %, a_psi2
   -28..+17 %); the augmented fit gives a_psi1 -3.1..+0.9 %, a_psi2 -0.10..-0.03 %,
   c_beta -2.8..-1.5 % (asserted: 5 %, 5 %, 5 %). ``beta`` alone (``cross=False``) is not
   enough: at these frequencies the rudder-driven roll rate (C_r_p p) and the wings-level
   aileron feedback (C_r_delta_a delta_a), the other two terms of eq:gen51's d, are as
   large, and omitting them leaves a_psi1 off by 15-30 % (asserted > 5 %).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import wingslevel as wl
from wingslevel.logs import fit_log, load
from wingslevel.logs.cli import main
from wingslevel.logs.synthetic import simulate_nonlinear, write_tlog

SEEDS = (0, 1, 2, 3)
C_R_BETA = 0.031017
BROAD = {"rudder_band_hz": (0.2, 8.0), "aileron_band_hz": (0.3, 6.0)}


@pytest.fixture(scope="module")
def aerosonde():
    ac = wl.Aircraft.preset("aerosonde")
    lm = wl.linear_model(ac, wl.trim(ac, 25.0))
    d = ac.to_dict()
    c_beta = 0.5 * d["air"]["rho"] * 25.0**2 * d["geometry"]["s"] * d["geometry"]["b"] * C_R_BETA
    return ac, lm, c_beta


def _log(tmp_path_factory, ac, seed: int, tag: str, **kw):
    truth = simulate_nonlinear(ac, 100.0, 50.0, seed, **kw)
    path = tmp_path_factory.mktemp(f"{tag}{seed}") / "nl.tlog"
    write_tlog(path, truth, seed=100 + seed)
    return truth, load(path)


@pytest.fixture(scope="module", params=SEEDS)
def high(request, tmp_path_factory, aerosonde):
    return _log(tmp_path_factory, aerosonde[0], request.param, "hi")


@pytest.fixture(scope="module", params=SEEDS)
def broad(request, tmp_path_factory, aerosonde):
    return _log(tmp_path_factory, aerosonde[0], request.param, "bb", **BROAD)


def _err(got: float, true: float) -> float:
    return got / true - 1.0


def test_c_beta_is_the_linear_model(aerosonde) -> None:
    _, lm, c_beta = aerosonde
    a, _ = lm.lateral_ss()  # states v p r phi psi: N_v per m/s, beta ~ v / Va
    assert a[2, 0] * 25.0 == pytest.approx(c_beta, rel=1e-4)


def test_tlog_carries_sideslip(high) -> None:
    truth, log = high
    ss = log.sideslip
    assert len(ss) == len(truth)
    assert log.rate_hz("sideslip") == pytest.approx(50.0, rel=1e-3)
    t0 = log.attitude.index[0]
    assert ss.index[0] == pytest.approx(t0, abs=1e-6)
    noise = ss["ssa"].to_numpy() - truth["beta"].to_numpy()
    assert np.std(noise) == pytest.approx(math.radians(0.3), rel=0.1)
    assert np.std(ss["aoa"].to_numpy() - truth["alpha"].to_numpy()) < math.radians(0.4)


def test_high_frequency_excitation_falls_back(high, aerosonde) -> None:
    _, lm, _ = aerosonde
    log = high[1]
    auto = fit_log(log, "yaw")
    base = fit_log(log, "yaw", beta=False)
    assert auto.identifiable and not auto.augmented
    assert auto.a1 == base.a1 and auto.a2 == base.a2
    assert auto.diagnostics["snr_beta"] < 2.0
    assert any("sideslip not excited" in n for n in auto.notes)
    # the weathercock bias of eq:gen51 remains (docstring)
    assert 0.04 < _err(base.a1, lm.a_psi1) < 0.35
    assert abs(_err(base.a2, lm.a_psi2)) < 0.05
    forced = fit_log(log, "yaw", beta=True)
    assert not forced.identifiable
    assert any("sideslip not excited" in r for r in forced.reasons)


def test_broad_excitation_augmented_fit(broad, aerosonde) -> None:
    ac, lm, c_beta = aerosonde
    r = fit_log(broad[1], "yaw", aircraft=ac)
    assert r.identifiable, r.reasons
    assert r.augmented and r.notes == []
    assert r.model == (
        "psi_ddot = -a1 psi_dot + a2 delta_r + c_beta beta + c_p p + c_da delta_a + d"
    )
    e1, e2 = _err(r.a1, lm.a_psi1), _err(r.a2, lm.a_psi2)
    eb = _err(r.terms["c_beta"], c_beta)
    assert abs(e1) < 0.05, f"a_psi1 {e1:+.2%}"
    assert abs(e2) < 0.05, f"a_psi2 {e2:+.2%}"
    assert abs(eb) < 0.05, f"c_beta {eb:+.2%}"
    assert r.terms["C_r_beta"] == pytest.approx(C_R_BETA, rel=0.06)
    lo, hi = r.ci["c_beta"]
    assert lo < r.terms["c_beta"] < hi
    for k in ("vif_rate", "vif_u", "vif_beta", "vif_p", "vif_da"):
        assert r.diagnostics[k] < 10.0
    assert r.diagnostics["snr_beta"] > 5.0


def test_broad_excitation_without_beta_is_biased(broad, aerosonde) -> None:
    _, lm, _ = aerosonde
    base = fit_log(broad[1], "yaw", beta=False)
    assert _err(base.raw["a1"], lm.a_psi1) > 0.3
    only_beta = fit_log(broad[1], "yaw", beta=True, cross=False)
    assert only_beta.model == "psi_ddot = -a1 psi_dot + a2 delta_r + c_beta beta + d"
    assert abs(_err(only_beta.raw["a1"], lm.a_psi1)) > 0.05


def test_roll_default_unchanged(broad) -> None:
    r = fit_log(broad[1], "roll")
    assert not r.augmented
    assert r.model == "phi_ddot = -a1 phi_dot + a2 delta_a + d"


def test_cmac_aoa_ssa(cmac) -> None:
    ss = cmac.sideslip
    assert len(ss) == 604
    assert list(ss.columns) == ["aoa", "ssa"]
    assert ss["ssa"].abs().max() < math.radians(20.0)
    assert ss["ssa"].abs().max() > math.radians(5.0)  # radians, not degrees
    att = cmac.attitude.index
    assert att.min() - 1.0 < ss.index.min() and ss.index.max() < att.max() + 1.0
    r = fit_log(cmac, "yaw")
    assert not r.identifiable  # 3.3 Hz: still refused


def test_cli_prints_model(broad, capsys) -> None:
    log = broad[1]
    assert main([str(log.path), "--wn", "6", "--zeta", "0.9"]) == 0
    out = capsys.readouterr().out
    assert "c_beta" in out and "fitted model: sideslip-augmented" in out
    assert main([str(log.path), "--beta", "off"]) == 0
    assert "fitted model: eq:gen51" in capsys.readouterr().out
