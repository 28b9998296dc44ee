"""A sweep's grid expanded into flight configurations: plain data, one per flight.

A configuration is what a worker needs to rebuild one flight (the profile's table as a
dict, the scheme, the seed and the duration), so executors ship configurations, not
objects, and its hash (:func:`config_id`) keys results on disk for ``resume``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wingslevel._core import __version__
from wingslevel.compare import flight_duration
from wingslevel.errors import ParameterError
from wingslevel.profiles import Profile, load_set

__all__ = ["SEED_KEY", "FlightConfig", "config_id", "expand", "grid_points"]

#: The grid key of one flight's seed (shown in the ``seed`` column).
SEED_KEY = "run.seed"


@dataclass(frozen=True)
class FlightConfig:
    """One flight of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (rows are sorted by it).
    id : str
        :func:`config_id` of the flight.
    profile : dict
        The profile's given keys with the grid point applied (``Profile.to_dict()``).
    scheme : str
        ``"aotc"``, ``"ratc"`` or ``"blended"``.
    seed : int
        Gust seed.
    duration_s : float
        Flight time, s (:func:`wingslevel.compare.flight_duration`).
    point : dict
        The swept values of the grid point (dotted keys, ``run.seed`` excluded).
    """

    index: int
    id: str
    profile: dict[str, Any]
    scheme: str
    seed: int
    duration_s: float
    point: dict[str, Any]

    def task(self) -> dict[str, Any]:
        """What a worker needs to fly it (plain data; pickles anywhere).

        Returns
        -------
        dict
        """
        return {
            "id": self.id,
            "profile": self.profile,
            "scheme": self.scheme,
            "seed": self.seed,
            "duration_s": self.duration_s,
        }


def config_id(profile: Mapping[str, Any], scheme: str, seed: int, duration_s: float) -> str:
    """Stable hash of one flight's configuration (and the library version).

    Parameters
    ----------
    profile : mapping
        The profile's given keys.
    scheme : str
    seed : int
    duration_s : float

    Returns
    -------
    str
        20 hex digits of a SHA-256 over canonical JSON.
    """
    blob = json.dumps(
        {
            "profile": profile,
            "scheme": scheme,
            "seed": int(seed),
            "duration_s": repr(float(duration_s)),
            "version": __version__,
        },
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def grid_points(
    grid: Mapping[str, Sequence[Any]] | Sequence[Mapping[str, Any]],
) -> list[dict[str, Any]]:
    """The grid points: the product of a mapping's lists, or an explicit list.

    Parameters
    ----------
    grid : mapping of str to list, or list of mapping

    Returns
    -------
    list of dict

    Raises
    ------
    ParameterError
        A value that is not a non-empty list, or a point that is not a mapping.
    """
    if isinstance(grid, Mapping):
        keys = list(grid)
        for k in keys:
            v = grid[k]
            if not isinstance(k, str):
                raise ParameterError(f"`grid` keys must be dotted profile keys, got {k!r}")
            if isinstance(v, str | bytes) or not isinstance(v, Sequence) or not len(v):
                raise ParameterError(f"`grid[{k!r}]` must be a non-empty list of values, got {v!r}")
        return [dict(zip(keys, vals, strict=True)) for vals in itertools.product(*grid.values())]
    if isinstance(grid, str | bytes) or not isinstance(grid, Sequence):
        raise ParameterError(
            f"`grid` must map dotted keys to lists or be a list of dicts, got {type(grid).__name__}"
        )
    pts = []
    for i, g in enumerate(grid):
        if not isinstance(g, Mapping):
            raise ParameterError(f"`grid[{i}]` must be a dict of dotted keys, got {g!r}")
        pts.append(dict(g))
    if not pts:
        raise ParameterError("`grid` is an empty list: give at least one configuration")
    return pts


def _profiles(profile: str | Path | Profile | Sequence[Profile | str | Path]) -> list[Profile]:
    if isinstance(profile, str | Path | Profile):
        return load_set(profile)
    out: list[Profile] = []
    for p in profile:
        out += load_set(p)
    if not out:
        raise ParameterError("`profile` is an empty list")
    return out


def expand(
    grid: Mapping[str, Sequence[Any]] | Sequence[Mapping[str, Any]],
    profile: str | Path | Profile | Sequence[Profile | str | Path] = "paper",
) -> tuple[list[FlightConfig], list[str]]:
    """Every flight of a sweep, in a fixed order: profile, grid point, seed.

    Parameters
    ----------
    grid : mapping of str to list, or list of mapping
        Dotted profile keys (``"wind.speed_mps"``, ``"autopilot.scheme"``,
        ``"autopilot.ratc.heading_wn"``, ``"run.seed"``...).
    profile : str, Path, Profile or list of them
        A shipped name, a set (``"paper"``: three flights), a TOML path.

    Returns
    -------
    flights : list of FlightConfig
    swept : list of str
        The swept keys in first-seen order (``run.seed`` excluded: see ``seed``).

    Raises
    ------
    ParameterError
        Bad grid, an unknown key or a value out of range (named by the profile schema),
        or two identical flights.
    """
    points = grid_points(grid)
    swept: list[str] = []
    for pt in points:
        swept += [k for k in pt if k not in swept and k != SEED_KEY]
    flights: list[FlightConfig] = []
    seen: dict[str, int] = {}
    for base in _profiles(profile):
        for pt in points:
            try:
                p = base.replace(**pt)
            except ParameterError as e:
                raise ParameterError(f"grid point {pt}: {e}") from e
            scheme = p["autopilot"]["scheme"]
            if scheme not in ("aotc", "ratc", "blended"):
                raise ParameterError(
                    f"grid point {pt} of {base.name!r}: `autopilot.scheme` must be 'aotc', "
                    f"'ratc' or 'blended' to be swept, got {scheme!r}"
                )
            seeds = [pt[SEED_KEY]] if SEED_KEY in pt else list(p["run"]["seeds"])
            for s in seeds:
                q = p.replace(**{SEED_KEY: int(s)})
                d = q.to_dict()
                dur = flight_duration(q)
                cid = config_id(d, scheme, int(s), dur)
                if cid in seen:
                    raise ParameterError(
                        f"grid point {pt} of {base.name!r}, seed {s}: the same flight as "
                        f"flight #{seen[cid]} of the sweep (duplicate configuration)"
                    )
                seen[cid] = len(flights)
                flights.append(
                    FlightConfig(
                        len(flights),
                        cid,
                        d,
                        scheme,
                        int(s),
                        dur,
                        {k: v for k, v in pt.items() if k != SEED_KEY},
                    )
                )
    return flights, swept
