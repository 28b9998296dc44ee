"""Shared fixtures (the Aerosonde and its 25 m/s trim) and the hypothesis profiles.

Nothing here reads outside the repository: a clean clone runs every test. The extra checks
on the GPL-only files of ``../shared/data`` (marker ``needs_shared``, and the log tests that
use the ``cmac`` / ``porter`` fixtures) are deselected when that folder is absent, with a
summary line; generated stand-ins (tests/logs, tests/missions/standins.py) cover the same
features and run everywhere.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import wingslevel as wl
from hypothesis import HealthCheck, Phase, settings

# Property-test profiles. "ci" (the default) is derandomized: the same examples on every run,
# quick enough for every commit. "nightly" (``--hypothesis-profile=nightly``) draws 15,000
# examples per property (over 100,000 API calls across tests/test_properties.py).
settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=40,
    deadline=None,
    database=None,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],  # no shrinking: quick xfails
    report_multiple_bugs=False,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "nightly",
    max_examples=15_000,
    deadline=None,
    report_multiple_bugs=False,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# API calls checked by tests/test_properties.py, summed over the session and printed at the end
# (the nightly profile's ">= 100,000 calls" is read from this line).
_PROPERTY_CALLS = [0]


@pytest.fixture(scope="session")
def property_calls() -> list[int]:
    """The session's counter of API calls checked by the property tests."""
    return _PROPERTY_CALLS


SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
_REAL_LOG_FIXTURES = {"cmac", "porter"}  # tests/logs/conftest.py: the GPL tlogs
_LEFT_OUT: list[str] = []


def _shared_folder(item: pytest.Item) -> str | None:
    mark = item.get_closest_marker("needs_shared")
    if mark is not None:
        return str(mark.args[0])
    if _REAL_LOG_FIXTURES & set(getattr(item, "fixturenames", ())):
        return "logs"
    return None


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Leave out the checks on ../shared's GPL files when that folder is absent."""
    gone = []
    for it in items:
        folder = _shared_folder(it)
        if folder is not None and not (SHARED_DATA / folder).is_dir():
            gone.append(it)
    if gone:
        config.hook.pytest_deselected(items=gone)
        items[:] = [it for it in items if it not in gone]
        _LEFT_OUT.extend(it.nodeid for it in gone)


def pytest_sessionfinish(session: pytest.Session) -> None:
    """Under pytest-xdist (a worker): hand the counts below to the controller, which prints them."""
    out = getattr(session.config, "workeroutput", None)
    if out is not None:
        out["wl_property_calls"] = _PROPERTY_CALLS[0]
        out["wl_left_out"] = list(_LEFT_OUT)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node: object, error: object) -> None:
    """Under pytest-xdist (the controller): gather each worker's counts (every worker
    collects every test, so the checks left out are the union, the calls the sum)."""
    out = getattr(node, "workeroutput", {})
    _PROPERTY_CALLS[0] += int(out.get("wl_property_calls", 0))
    _LEFT_OUT.extend(n for n in out.get("wl_left_out", ()) if n not in _LEFT_OUT)


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    """Print the property tests' call total (when they ran) and the checks left out."""
    if _PROPERTY_CALLS[0]:
        terminalreporter.write_line(f"test_properties: {_PROPERTY_CALLS[0]} API calls checked")
    if _LEFT_OUT:
        terminalreporter.write_line(
            f"{len(_LEFT_OUT)} checks on GPL files of {SHARED_DATA} left out (folder absent); "
            "their generated stand-ins ran"
        )


@pytest.fixture(scope="session")
def standin_files(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The generated stand-ins of the GPL-only missions (tests/missions/standins.py), written
    once: name -> (path, the truth their writer returned)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "standins", Path(__file__).parent / "missions" / "standins.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.write_all(tmp_path_factory.mktemp("standins"))


@pytest.fixture(scope="session")
def aerosonde() -> wl.Aircraft:
    return wl.Aircraft.preset("aerosonde")


@pytest.fixture(scope="session")
def trim25(aerosonde: wl.Aircraft) -> wl.Trim:
    return wl.trim(aerosonde, 25.0)
