"""Shared fixtures: the Aerosonde, its 25 m/s trim and the data folder beside the repo."""

from __future__ import annotations

from pathlib import Path

import pytest
import wingslevel as wl

SHARED = Path(__file__).resolve().parents[1].parent / "shared"


@pytest.fixture(scope="session")
def aerosonde() -> wl.Aircraft:
    return wl.Aircraft.preset("aerosonde")


@pytest.fixture(scope="session")
def trim25(aerosonde: wl.Aircraft) -> wl.Trim:
    return wl.trim(aerosonde, 25.0)


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    if not SHARED.is_dir():
        pytest.skip(f"shared data folder not found at {SHARED}")
    return SHARED
