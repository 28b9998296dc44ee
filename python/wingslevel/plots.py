"""Matplotlib plots of flights: each function takes an optional Axes and returns it.

Angles are plotted in degrees; lengths in metres. matplotlib is imported lazily.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from wingslevel import _core
from wingslevel.conventions import DEFAULT_CONVENTION, Convention, check_convention, label

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from wingslevel._core import Plan
    from wingslevel.sim import FlightResult

__all__ = [
    "compare_figure",
    "ground_track",
    "image_error",
    "lateral_error",
    "roll",
    "sideslip",
    "surfaces",
]


#: Legend place of the time-series axes. Matplotlib's "best" scans every point of every
#: line for the emptiest corner: on a compare figure (two flights of tens of thousands of
#: samples per axis) that was about half of the figures' drawing time.
SERIES_LEGEND_LOC: Final = "upper right"


def _flights(results: FlightResult | Sequence[FlightResult]) -> list[FlightResult]:
    # one flight (anything with a history) or a sequence of them; duck-typed so that this
    # module does not import wingslevel.sim (which imports it)
    if hasattr(results, "lateral_error"):
        return [results]  # type: ignore[list-item]
    return list(results)  # type: ignore[arg-type]


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - matplotlib is a dependency
        raise ImportError("plotting needs matplotlib: pip install matplotlib") from e
    _, new = plt.subplots()
    return new


def _label(r: FlightResult, label: str | None) -> str:
    return label if label is not None else r.autopilot


def _plan_xy(plan: Plan, n: int = 200) -> list[tuple[np.ndarray, np.ndarray]]:
    """Sampled (east, north) polylines of a plan's segments (lines clipped to their legs)."""
    segs = plan.segments()
    out = []
    for i, s in enumerate(segs):
        if s["kind"] == "line":
            o = np.array(s["origin"])
            d = np.array(s["direction"])
            # a line runs to where the next segment starts (its origin or arc entry)
            nxt = segs[(i + 1) % len(segs)]
            if nxt["kind"] == "line":
                end = np.array(nxt["origin"])
            else:
                c = np.array(nxt["center"])
                # foot of the centre on the line: the tangent point
                end = o + d * float(np.dot(c - o, d))
            length = max(float(np.dot(end - o, d)), 0.0)
            pts = o[None, :] + np.linspace(0.0, length, 2)[:, None] * d[None, :]
            out.append((pts[:, 1], pts[:, 0]))
        elif s["kind"] == "orbit":
            c = np.array(s["center"])
            a = np.linspace(0, 2 * np.pi, n)
            out.append((c[1] + s["radius"] * np.sin(a), c[0] + s["radius"] * np.cos(a)))
    return out


def ground_track(
    results: FlightResult | Sequence[FlightResult],
    plan: Plan | None = None,
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
) -> Axes:
    """Ground tracks (east right, north up) with the planned lines and orbits.

    Parameters
    ----------
    results : FlightResult or sequence of FlightResult
        Flights to draw.
    plan : Plan, optional
        The plan, drawn dashed.
    ax : Axes, optional
        Where to draw.
    labels : sequence of str, optional
        Legend labels (default: autopilot names).

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    rs = _flights(results)
    if plan is not None:
        for k, (x, y) in enumerate(_plan_xy(plan)):
            ax.plot(x, y, "k--", lw=0.8, label="plan" if k == 0 else None)
    for i, r in enumerate(rs):
        ax.plot(r.state[:, 1], r.state[:, 0], lw=1.2, label=labels[i] if labels else r.autopilot)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")
    return ax


def _series(
    ax: Axes | None,
    rs: FlightResult | Sequence[FlightResult],
    f: Any,
    ylabel: str,
    labels: Sequence[str] | None,
) -> Axes:
    ax = _axes(ax)
    items = _flights(rs)
    for i, r in enumerate(items):
        ax.plot(r.t, f(r), lw=1.0, label=labels[i] if labels else r.autopilot)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(loc=SERIES_LEGEND_LOC, fontsize="small")
    return ax


def roll(
    results: FlightResult | Sequence[FlightResult],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
) -> Axes:
    """Bank angle against time, degrees.

    Parameters
    ----------
    results : FlightResult or sequence of FlightResult
        Flights.
    ax : Axes, optional
        Where to draw.
    labels : sequence of str, optional
        Legend labels.

    Returns
    -------
    Axes
    """
    return _series(ax, results, lambda r: np.degrees(r.phi), "roll [deg]", labels)


def sideslip(
    results: FlightResult | Sequence[FlightResult],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
) -> Axes:
    """Sideslip against time, degrees.

    Parameters
    ----------
    results : FlightResult or sequence of FlightResult
        Flights.
    ax : Axes, optional
        Where to draw.
    labels : sequence of str, optional
        Legend labels.

    Returns
    -------
    Axes
    """
    return _series(ax, results, lambda r: np.degrees(r.beta), "sideslip [deg]", labels)


def lateral_error(
    results: FlightResult | Sequence[FlightResult],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
    convention: Convention = DEFAULT_CONVENTION,
) -> Axes:
    """Lateral error against time, m.

    Parameters
    ----------
    results : FlightResult or sequence of FlightResult
        Flights.
    ax : Axes, optional
        Where to draw.
    labels : sequence of str, optional
        Legend labels.
    convention : {"right", "paper"}
        ``"right"``: positive right of track (the library's); ``"paper"``: positive left
        (the paper's, eq:FOVerror1).

    Returns
    -------
    Axes
    """
    sign = -1.0 if check_convention(convention) == "paper" else 1.0
    name = label(convention)
    return _series(
        ax, results, lambda r: sign * r.lateral_error, f"lateral error [m]\n({name})", labels
    )


def image_error(
    results: FlightResult | Sequence[FlightResult],
    agl_m: float = 450.0,
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
    convention: Convention = DEFAULT_CONVENTION,
) -> Axes:
    """Image-centre error (eq:FOVerror1) at ``agl_m`` against time, m.

    Parameters
    ----------
    results : FlightResult or sequence of FlightResult
        Flights.
    agl_m : float
        Height above ground, m.
    ax : Axes, optional
        Where to draw.
    labels : sequence of str, optional
        Legend labels.
    convention : {"right", "paper"}
        Sign convention (default the API's ``"right"``, :mod:`wingslevel.conventions`),
        named on the axis.

    Returns
    -------
    Axes
    """
    return _series(
        ax,
        results,
        lambda r: _image_error_where_defined(r, agl_m, convention),
        f"image error @ {agl_m:g} m AGL [m]\n({label(convention)})",
        labels,
    )


def _image_error_where_defined(r: FlightResult, agl_m: float, convention: Convention) -> Any:
    """:meth:`FlightResult.image_error`, NaN (a gap in the line) where the bank reaches
    90 deg: the camera then looks above the horizon and the image centre is undefined (a
    flight that lost control)."""
    phi = r.phi
    ok = np.isfinite(phi) & (np.abs(phi) < np.pi / 2)
    if ok.all():
        return r.image_error(agl_m, convention)
    check_convention(convention)
    out = np.full(len(phi), np.nan)
    if ok.any():
        out[ok] = _core.image_error(r.lateral_error[ok], phi[ok], float(agl_m), convention)
    return out


def surfaces(
    results: FlightResult | Sequence[FlightResult],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
) -> Axes:
    """Aileron (solid) and rudder (dashed) deflections against time, degrees.

    Parameters
    ----------
    results : FlightResult or sequence of FlightResult
        Flights.
    ax : Axes, optional
        Where to draw.
    labels : sequence of str, optional
        Legend labels.

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    items = _flights(results)
    for i, r in enumerate(items):
        name = labels[i] if labels else r.autopilot
        (line,) = ax.plot(r.t, np.degrees(r.inputs[:, 1]), lw=1.0, label=f"{name} aileron")
        ax.plot(
            r.t,
            np.degrees(r.inputs[:, 2]),
            "--",
            lw=1.0,
            color=line.get_color(),
            label=f"{name} rudder",
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel("deflection [deg]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc=SERIES_LEGEND_LOC, fontsize="small")
    return ax


def compare_figure(
    results: Sequence[FlightResult],
    plan: Plan | None = None,
    agl_m: Sequence[float] = (150.0, 450.0),
    convention: Convention = DEFAULT_CONVENTION,
) -> Figure:
    """AOTC and RATC (or any set of flights) overlaid: track, roll, lateral and image
    errors, sideslip and surfaces on one figure.

    Parameters
    ----------
    results : sequence of FlightResult
        Flights to overlay.
    plan : Plan, optional
        Drawn on the ground track.
    agl_m : sequence of float
        Heights for the image-error panels.
    convention : {"right", "paper"}
        Sign convention of the lateral and image errors (default the API's ``"right"``;
        named on their axes).

    Returns
    -------
    Figure
    """
    import matplotlib.pyplot as plt

    n = 3 + len(agl_m)
    fig = plt.figure(figsize=(12, 2.6 * n))
    gs = fig.add_gridspec(n, 2)
    ground_track(results, plan, fig.add_subplot(gs[0:2, 0]))
    roll(results, fig.add_subplot(gs[0, 1]))
    lateral_error(results, fig.add_subplot(gs[1, 1]), convention=convention)
    sideslip(results, fig.add_subplot(gs[2, 1]))
    surfaces(results, fig.add_subplot(gs[2, 0]))
    for k, a in enumerate(agl_m):
        image_error(results, a, fig.add_subplot(gs[3 + k, :]), convention=convention)
    fig.tight_layout()
    return fig
