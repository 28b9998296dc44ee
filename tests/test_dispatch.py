"""The instruction-set level of the core (`wl.isa`, `wl.isa_levels`, `wl.set_isa`): every
level this processor has gives the same bits, alone, in batches and in the vector env
(issue 11: results bit-identical across dispatch levels), and bad levels are refused."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from collections.abc import Iterator

import numpy as np
import pytest
import wingslevel as wl
from wingslevel.envs import ImageSurveyVectorEnv

ALL = ["sse2", "avx2", "avx512"]


@pytest.fixture(autouse=True)
def released() -> Iterator[None]:
    """Every test here leaves the level as it found it (the process default)."""
    yield
    wl.set_isa(None)


def digest(*arrays: object) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a, dtype=float)).tobytes())
    return h.hexdigest()


def flights_digest(aircraft: wl.Aircraft) -> tuple[str, str, str]:
    """Bits of a single sensor flight, of a gusty batch of five (a group of four in lanes,
    one alone) and of 40 vector-env steps with random actions."""

    def sim(seed: int, sensors: str = "ideal") -> wl.Simulator:
        wind = wl.Wind((0.0, 3.0, 0.0), "light", seed=seed)
        plan = wl.plans.figure_eight()
        return wl.Simulator(aircraft, wl.autopilots.ratc(), plan, wind, seed=seed, sensors=sensors)

    f = sim(1, "vn200").run(40.0, record_every=5)
    single = digest(f.state, f.inputs, f.est_euler)
    batch = wl.run_batch([sim(s) for s in range(5)], 40.0, record_every=5)
    grouped = digest(*[r.state for r in batch], *[r.inputs for r in batch])
    env = ImageSurveyVectorEnv(6, gusts="light")
    obs, _ = env.reset(seed=4)
    rng = np.random.default_rng(0)
    parts: list[object] = [obs]
    for _ in range(40):
        o, r, *_ = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
        parts += [o, r]
    return single, grouped, digest(*parts)


def test_the_active_level_is_one_this_processor_has() -> None:
    levels = wl.isa_levels()
    assert levels[0] == "sse2"
    assert levels == [x for x in ALL if x in levels]  # lowest first, known names
    assert wl.isa() in levels
    assert wl.isa() != "avx512"  # never chosen by itself (measured slower than AVX2)


def test_every_level_gives_the_same_bits(aerosonde: wl.Aircraft) -> None:
    results = {}
    for level in wl.isa_levels():
        wl.set_isa(level)
        assert wl.isa() == level
        results[level] = flights_digest(aerosonde)
    first = next(iter(results.values()))
    for level, got in results.items():
        assert got == first, f"{level} differs from {wl.isa_levels()[0]}"


def test_set_isa_accepts_any_case_and_releases_with_none() -> None:
    default = wl.isa()
    wl.set_isa("SSE2")
    assert wl.isa() == "sse2"
    wl.set_isa(None)
    assert wl.isa() == default


def test_unknown_and_missing_levels_and_wrong_types_are_refused() -> None:
    with pytest.raises(wl.ParameterError, match=r"`isa`.*neon.*one of \"sse2\", \"avx2\""):
        wl.set_isa("neon")
    for level in ALL:
        if level not in wl.isa_levels():
            with pytest.raises(wl.ParameterError, match="a level this processor has"):
                wl.set_isa(level)
    with pytest.raises(wl.WingslevelTypeError, match="`isa` must be a level name"):
        wl.set_isa(2)  # type: ignore[arg-type]
    assert wl.isa() in wl.isa_levels()  # nothing was changed by the refusals


@pytest.mark.parametrize(
    ("env", "want", "warned"),
    [
        ("sse2", "sse2", False),
        (" AVX2 ", None, False),
        ("bogus", None, True),
        ("auto", None, False),
    ],
)
def test_the_environment_variable_sets_the_default(
    env: str, want: str | None, warned: bool
) -> None:
    code = "import wingslevel as wl; print(wl.isa())"
    run = subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, "WINGSLEVEL_ISA": env},
        capture_output=True,
        text=True,
        check=True,
    )
    got = run.stdout.strip()
    if want is None:  # the preferred level (or AVX2 where asked and present), never AVX-512
        assert got in wl.isa_levels() and got != "avx512"
    else:
        assert got == want
    assert (
        "WINGSLEVEL_ISA='bogus' is not one of sse2, avx2, avx512 or auto" in run.stderr
    ) == warned
