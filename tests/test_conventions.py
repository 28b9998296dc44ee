"""The one convention set (wingslevel.conventions) applied to the public API.

- every public keyword that is an angle carries its unit (``_rad``/``_deg``, rates
  ``_rad_s``/``_deg_s``), introspected from the signatures;
- one height keyword (``agl_m``);
- every renamed keyword still works under its old name, warns, and gives equal results;
- one list of segment kinds, one sign-convention default.
"""

from __future__ import annotations

import inspect
import math
import warnings
from collections.abc import Callable, Iterator
from types import ModuleType

import numpy as np
import pandas as pd
import pytest
import wingslevel as wl
from wingslevel import conventions, logs, plots
from wingslevel.compare import window_stats

#: Words that make a keyword an angle (or an angular rate).
ANGLE_WORDS = {
    "phi",
    "theta",
    "psi",
    "chi",
    "beta",
    "alpha",
    "bank",
    "heading",
    "course",
    "angle",
    "tilt",
    "sideslip",
    "slew",
}
#: Suffixes of keywords that name an angle word but are not angles (gains, flags, laws).
NOT_ANGLE = (
    "_wn",
    "_zeta",
    "_ki",
    "_kp",
    "_kd",
    "_phi",  # k_p_phi, k_d_phi: gains of the roll loop
    "_compensation",
    "_rudder",
    "_slack",
    "_s",
    "_m",
    "_hz",
)
#: Prefixes of keywords that are not angles: gains, flags, bandwidth ratios.
NOT_ANGLE_PREFIX = ("k_", "use_", "w_")
UNIT_SUFFIXES = ("_rad", "_deg", "_rad_s", "_deg_s")

#: Array arguments that are whole histories in the library's units (stated on the page):
#: the state names of STATE_NAMES and of FlightResult, not options.
ARRAY_ARGS = {"phi", "beta", "chi", "alpha", "theta", "psi", "est_chi", "est_beta", "beta_est"}


def _public_modules() -> list[ModuleType]:
    from wingslevel import compare, design, envs, missions, sim, sweeps, testing, tuning

    mods = [wl, wl.autopilots, wl.plans, logs, plots, compare, design, envs, sim, testing]
    return [*mods, tuning, sweeps, missions]


def _callables() -> Iterator[tuple[str, Callable[..., object]]]:
    seen: set[int] = set()
    for mod in _public_modules():
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name, None)
            if obj is None or id(obj) in seen:
                continue
            seen.add(id(obj))
            if inspect.isclass(obj):
                for mname, m in vars(obj).items():
                    if callable(m) and (not mname.startswith("_") or mname == "__init__"):
                        yield f"{mod.__name__}.{name}.{mname}", m
            elif callable(obj):
                yield f"{mod.__name__}.{name}", obj


def _parameters(fn: Callable[..., object]) -> list[str]:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return []
    return [p for p in sig.parameters if p not in ("self", "cls", "args", "kwargs")]


def _is_angle_keyword(name: str) -> bool:
    words = set(name.split("_"))
    if not words & ANGLE_WORDS:
        return False
    if name in ARRAY_ARGS or name.startswith(NOT_ANGLE_PREFIX):
        return False
    return not name.endswith(NOT_ANGLE) or name.endswith(UNIT_SUFFIXES)


def test_the_rule_recognises_what_it_should() -> None:
    # the classifier itself: angles without a unit are caught, gains are not angles
    assert _is_angle_keyword("phi_max")
    assert _is_angle_keyword("heading")
    assert _is_angle_keyword("slew_rate")
    assert not _is_angle_keyword("roll_wn")
    assert not _is_angle_keyword("heading_zeta")
    assert not _is_angle_keyword("course_compensation")
    assert not _is_angle_keyword("delta_t")
    assert not _is_angle_keyword("k_p_phi")
    assert _is_angle_keyword("chi_inf")


def test_every_public_angle_keyword_carries_its_unit() -> None:
    checked, bad = 0, []
    for qual, fn in _callables():
        for p in _parameters(fn):
            if _is_angle_keyword(p):
                checked += 1
                if not p.endswith(UNIT_SUFFIXES):
                    bad.append(f"{qual}({p})")
    assert checked >= 10, checked  # the walk did find the angle keywords
    assert not bad, bad


def test_one_height_keyword() -> None:
    bad = [
        f"{qual}({p})"
        for qual, fn in _callables()
        for p in _parameters(fn)
        if p in ("agl", "agls", "agl_offset", "height", "h")
    ]
    assert not bad, bad


def test_deprecated_names_are_listed_and_not_in_signatures() -> None:
    assert conventions.RENAMES["blended"] == {
        "phi_max_deg": "phi_max_rad",
        "slew_rate_deg_s": "slew_rate_rad_s",
    }
    assert "FlightResult.stats" in conventions.RENAMES
    for qual, fn in _callables():
        old = conventions.RENAMES.get(getattr(fn, "__qualname__", ""), {})
        assert not set(old) & set(_parameters(fn)), qual


def test_segment_kinds_are_one_list() -> None:
    from wingslevel import sim
    from wingslevel.envs import KIND_NAMES as env_kinds

    assert sim.KIND_NAMES is conventions.KIND_NAMES is env_kinds
    # and the Rust environment reports the same names for the codes it records
    env = wl.envs.ImageSurveyEnv(plan="circle")
    _, info = env.reset(seed=0)
    assert info["segment_kind"] in conventions.KIND_NAMES


def test_history_columns_are_the_first_fields_of_flight_result() -> None:
    import dataclasses

    names = [f.name for f in dataclasses.fields(wl.FlightResult)]
    assert tuple(names[: len(conventions.HISTORY_COLUMNS)]) == conventions.HISTORY_COLUMNS
    assert len(conventions.HISTORY_COLUMNS) == 13
    assert len(conventions.STATE_NAMES) == 13


def test_estimate_columns_are_fields_of_flight_result() -> None:
    import dataclasses

    names = {f.name for f in dataclasses.fields(wl.FlightResult)}
    assert set(conventions.ESTIMATE_COLUMNS) <= names
    assert len(conventions.ESTIMATE_COLUMNS) == 6
    assert all(c.startswith("est_") for c in conventions.ESTIMATE_COLUMNS)


def test_sign_convention_default_and_labels() -> None:
    for fn in (
        wl.FlightResult.image_error,
        wl.FlightResult.stats,
        logs.image_error,
        logs.segment_stats,
        logs.lateral_error,
        plots.image_error,
        plots.lateral_error,
        plots.compare_figure,
    ):
        default = inspect.signature(fn).parameters["convention"].default
        assert default == conventions.DEFAULT_CONVENTION == "right", fn
    assert "right" in conventions.label("right") and "left" in conventions.label("paper")
    with pytest.raises(wl.ParameterError, match="convention"):
        conventions.check_convention("left")


@pytest.fixture(scope="module")
def flight() -> wl.FlightResult:
    ac = wl.Aircraft.preset("aerosonde")
    return wl.Simulator(ac, wl.autopilots.aotc(), wl.plans.circle()).run(40.0)


def _warns(fn: Callable[[], object], old: str) -> object:
    with pytest.warns(DeprecationWarning, match=old):
        return fn()


def test_deprecated_autopilot_aliases_warn_and_give_equal_specs() -> None:
    ac = wl.Aircraft.preset("aerosonde")
    new = wl.autopilots.ratc(phi_max_rad=math.radians(30.0), slew_rate_rad_s=math.radians(20))
    old = _warns(lambda: wl.autopilots.ratc(phi_max_deg=30.0, slew_rate_deg_s=20.0), "_deg")
    assert old.gains(ac) == new.gains(ac)  # type: ignore[attr-defined]
    plan = wl.plans.rectangle()
    a = wl.Simulator(ac, new, plan).run(30.0)
    b = wl.Simulator(ac, old, plan).run(30.0)  # type: ignore[arg-type]
    np.testing.assert_array_equal(a.state, b.state)
    s_new = wl.autopilots.survey(heading_error_off_rad=math.radians(25.0))
    s_old = _warns(lambda: wl.autopilots.survey(heading_error_off_deg=25.0), "heading_error")
    assert repr(s_old) == repr(s_new)
    with pytest.raises(wl.ParameterError, match="only"):
        wl.autopilots.ratc(phi_max_deg=30.0, phi_max_rad=0.5)


def test_deprecated_height_aliases_warn_and_give_equal_results(flight) -> None:
    new = flight.stats(agl_m=(150, 450))
    old = _warns(lambda: flight.stats(agl=(150, 450)), "`agl`")
    pd.testing.assert_frame_equal(new, old)  # type: ignore[arg-type]
    m = flight.t >= 10
    a = window_stats(flight, m, agl_m=(150.0,))
    b = _warns(lambda: window_stats(flight, m, agl=(150.0,)), "`agl`")
    assert a == b


def test_deprecated_log_aliases(flight) -> None:
    t = np.arange(5.0)
    errors = pd.DataFrame(
        {
            "e_right": [1.0, 2, 3, 4, 5],
            "roll": np.radians([0.0, 5, 10, 5, 0]),
            "agl": [100.0, 100, np.nan, 100, 100],
            "kind": ["leg"] * 5,
            "segment": ["leg 1->2 #0"] * 5,
        },
        index=pd.Index(t, name="t_s"),
    )
    new = logs.image_error(errors, 150.0, agl_offset_m=300.0)
    old = _warns(lambda: logs.image_error(errors, agl=150.0, agl_offset=300.0), "deprecated")
    pd.testing.assert_series_equal(new, old)  # type: ignore[arg-type]
    s_new = logs.segment_stats(errors, agl_m=(450.0, "log"))
    s_old = _warns(lambda: logs.segment_stats(errors, agls=(450.0, "log")), "`agls`")
    pd.testing.assert_frame_equal(s_new, s_old)  # type: ignore[arg-type]


def test_no_warning_from_the_new_names(flight) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        flight.stats(agl_m=450.0)
        wl.autopilots.aotc(phi_max_rad=0.6, slew_rate_rad_s=0.3)


def test_deprecated_chi_inf_alias() -> None:
    ac = wl.Aircraft.preset("aerosonde")
    plan = wl.plans.rectangle()
    a = wl.Simulator(ac, wl.autopilots.ratc(), plan, chi_inf_rad=math.radians(50.0)).run(20.0)
    sim = _warns(
        lambda: wl.Simulator(ac, wl.autopilots.ratc(), plan, chi_inf=math.radians(50.0)),
        "chi_inf",
    )
    b = sim.run(20.0)  # type: ignore[attr-defined]
    np.testing.assert_array_equal(a.state, b.state)
