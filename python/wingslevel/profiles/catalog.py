"""The shipped profiles (``wingslevel/profiles/data``) and loading one by name or path."""

from __future__ import annotations

import importlib.resources
import tomllib
from pathlib import Path

from wingslevel.errors import ParameterError
from wingslevel.profiles.profile import Profile

__all__ = ["SETS", "data_dir", "load", "load_set", "names"]

#: Names that stand for a set of profiles.
SETS: dict[str, tuple[str, ...]] = {
    "paper": ("paper/flight1", "paper/flight2", "paper/flight3"),
    "designed": ("designed/flight1", "designed/flight2", "designed/flight3"),
}


def data_dir() -> Path:
    """Folder of the shipped profiles.

    Returns
    -------
    pathlib.Path
    """
    return Path(str(importlib.resources.files("wingslevel.profiles").joinpath("data")))


def names() -> list[str]:
    """Names of the shipped profiles (``paper/flight1``, ...), sorted.

    Returns
    -------
    list of str
    """
    root = data_dir()
    return sorted(p.relative_to(root).with_suffix("").as_posix() for p in root.rglob("*.toml"))


def load(name_or_path: str | Path | Profile) -> Profile:
    """Load and validate one profile.

    Parameters
    ----------
    name_or_path : str, Path or Profile
        A shipped name (see :func:`names`) or a path to a TOML file.

    Returns
    -------
    Profile

    Raises
    ------
    ParameterError
        Unknown name, unreadable file, TOML syntax error, unknown key or a value out of
        range (the message names the key).
    """
    if isinstance(name_or_path, Profile):
        return name_or_path
    if isinstance(name_or_path, str) and name_or_path in SETS:
        raise ParameterError(
            f"`{name_or_path}` names a set of profiles {list(SETS[name_or_path])}: "
            "use wingslevel.profiles.load_set"
        )
    if isinstance(name_or_path, str) and name_or_path in names():
        path = data_dir() / f"{name_or_path}.toml"
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise ParameterError(
                f"profile {str(name_or_path)!r} is neither a shipped name {names()} "
                f"nor a set {list(SETS)} nor an existing file"
            )
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ParameterError(f"profile file {str(path)!r}: {e}") from e
    data.setdefault("name", path.stem if not isinstance(name_or_path, str) else name_or_path)
    return Profile.from_dict(data)


def load_set(name_or_path: str | Path | Profile) -> list[Profile]:
    """Load a set (``"paper"``, ``"designed"``) or a single profile as a one-item list.

    Parameters
    ----------
    name_or_path : str, Path or Profile

    Returns
    -------
    list of Profile
    """
    if isinstance(name_or_path, str) and name_or_path in SETS:
        return [load(n) for n in SETS[name_or_path]]
    return [load(name_or_path)]
