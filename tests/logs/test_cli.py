"""Smoke tests of ``wingslevel fit``."""

from __future__ import annotations

from conftest import BIN408, log_path
from wingslevel.logs.cli import main


def test_cli_synthetic_prints_gains(synthetic, capsys, tmp_path) -> None:
    path, _ = synthetic
    png = tmp_path / "fit.png"
    rc = main([str(path), "--wn", "3", "--zeta", "0.7", "--axis", "both", "--plot", str(png)])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert out.count("k_p =") == 2
    assert "matches the design" in out
    assert png.stat().st_size > 1000


def test_cli_ground_log_says_not_identifiable(capsys) -> None:
    rc = main([str(log_path(BIN408)), "--wn", "3"])
    out = capsys.readouterr().out
    assert rc == 2
    assert "NOT IDENTIFIABLE" in out and "on the ground" in out
    assert "k_p =" not in out


def test_cli_unreadable_log(tmp_path, capsys) -> None:
    bad = tmp_path / "x.tlog"
    bad.write_bytes(b"\x00" * 5)
    assert main([str(bad)]) == 1
    assert "x.tlog" in capsys.readouterr().err
