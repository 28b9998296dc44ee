"""Closed-loop simulation from Python: :class:`Simulator` and :class:`FlightResult`.

The whole loop (path manager, follower, slewing, autopilot, wind, RK4, errors) runs in
Rust; Python sets a run up and reads whole arrays back.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from wingslevel import _core, plots
from wingslevel._core import Actuators, Aircraft, AutopilotSpec, Plan, Sensors, Wind
from wingslevel.conventions import (
    DEFAULT_CONVENTION,
    ESTIMATE_COLUMNS,
    HISTORY_COLUMNS,
    INPUT_NAMES,
    KIND_NAMES,
    STATE_NAMES,
    Convention,
    check_convention,
    renamed,
)
from wingslevel.errors import ArgumentError, ConcurrentUseError, WingslevelTypeError

if TYPE_CHECKING:
    import os

    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["KIND_NAMES", "FlightResult", "Simulator", "run_batch"]

Source = Literal["truth", "estimate"]

#: Sensor presets accepted by :class:`Simulator` (``"ideal"``: the autopilot reads the
#: true state, bit for bit the flight without a sensor layer).
SENSOR_PRESETS = ("ideal", "vn200", "hobby")


@dataclass
class FlightResult:
    """Time histories of one closed-loop flight (SI units, angles in rad).

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time, s.
    state : ndarray, shape (n, 13)
        Columns :data:`wingslevel.conventions.STATE_NAMES`.
    inputs : ndarray, shape (n, 4)
        Columns :data:`wingslevel.conventions.INPUT_NAMES`.
    euler : ndarray, shape (n, 3)
        ``(phi, theta, psi)``.
    va, alpha, beta, chi : ndarray, shape (n,)
        Airspeed, angle of attack, sideslip, course over ground.
    commands : ndarray, shape (n, 6)
        ``(chi_c, phi_c, psi_c, theta_c, h_c, va_c)``.
    segment, kind : ndarray, shape (n,)
        Active segment index and kind code (:data:`KIND_NAMES`).
    lateral_error : ndarray, shape (n,)
        Lateral error from the active segment, positive right of the track, m.
    wind_ned : ndarray, shape (n, 3)
        Wind applied, m/s.
    end : str
        ``"plan_finished"`` or ``"duration"``.
    autopilot, plan, aircraft : str
        Names of what flew.
    est_euler, est_position : ndarray, shape (n, 3)
        Estimated Euler angles and NED position (the truth when flown on ideal sensors).
    est_chi, est_va, est_beta, est_lateral_error : ndarray, shape (n,)
        Estimated course, measured airspeed, the estimator's sideslip and the lateral
        error of the estimated position.
    beta_est : ndarray, shape (n,)
        The paper's sideslip estimate: GPS course minus IMU heading, wrapped, rad.
    events : list of dict
        The survey scheme's switches (:func:`wingslevel.autopilots.survey`): ``t_s``,
        ``kind`` (``engage``, ``re_engage``, ``release``, ``hand_back``, ``abort``),
        ``segment`` and ``reason``; empty for the other schemes.
    """

    t: npt.NDArray[np.float64]
    state: npt.NDArray[np.float64]
    inputs: npt.NDArray[np.float64]
    euler: npt.NDArray[np.float64]
    va: npt.NDArray[np.float64]
    alpha: npt.NDArray[np.float64]
    beta: npt.NDArray[np.float64]
    chi: npt.NDArray[np.float64]
    commands: npt.NDArray[np.float64]
    segment: npt.NDArray[np.uint32]
    kind: npt.NDArray[np.uint8]
    lateral_error: npt.NDArray[np.float64]
    wind_ned: npt.NDArray[np.float64]
    end: str
    autopilot: str = ""
    plan: str = ""
    aircraft: str = ""
    command_names: list[str] = field(default_factory=list)
    segments: list[dict[str, Any]] = field(default_factory=list)
    est_euler: npt.NDArray[np.float64] | None = None
    est_chi: npt.NDArray[np.float64] | None = None
    est_position: npt.NDArray[np.float64] | None = None
    est_va: npt.NDArray[np.float64] | None = None
    est_beta: npt.NDArray[np.float64] | None = None
    beta_est: npt.NDArray[np.float64] | None = None
    est_lateral_error: npt.NDArray[np.float64] | None = None
    #: The survey scheme's switches (``t_s``, ``kind``: engage / re_engage / release /
    #: hand_back / abort, ``segment``, ``reason``); empty for the other schemes.
    events: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.est_euler is None:
            for name in ESTIMATE_COLUMNS:
                setattr(self, name, _truth_as_estimate(name, functools.partial(getattr, self)))
            if self.beta_est is None:
                # Only for a result built by hand: the simulator's results carry the
                # column, computed in Rust (``wrap_pi(chi - psi)``, as with sensors).
                self.beta_est = np.angle(np.exp(1j * (self.chi - self.euler[:, 2])))

    def __repr__(self) -> str:
        """A one-line summary (not the arrays)."""
        span = f"{self.t[0]:.2f}..{self.t[-1]:.2f} s" if len(self.t) else "empty"
        return (
            f"FlightResult(autopilot={self.autopilot!r}, plan={self.plan!r}, "
            f"aircraft={self.aircraft!r}, t={span}, samples={len(self.t)}, end={self.end!r})"
        )

    @classmethod
    def _from_core(
        cls,
        d: dict[str, Any],
        autopilot: str,
        plan: str,
        aircraft: str,
        segments: list[dict[str, Any]] | None = None,
    ) -> FlightResult:
        # Filled in directly (the fields are those of __init__ and __post_init__): a
        # stepping loop builds one result per call.
        f = {k: d[k] for k in _CORE_FIELDS}
        if "est_euler" in d:
            f.update({k: d[k] for k in ESTIMATE_COLUMNS})
        else:
            f.update({k: _truth_as_estimate(k, f.__getitem__) for k in ESTIMATE_COLUMNS})
        f["autopilot"] = autopilot
        f["plan"] = plan
        f["aircraft"] = aircraft
        f["segments"] = list(segments or [])
        f["events"] = list(d.get("events", ()))
        r = object.__new__(cls)
        r.__dict__ = f
        return r

    @property
    def phi(self) -> npt.NDArray[np.float64]:
        """Bank angle, rad."""
        return self.euler[:, 0]

    @property
    def altitude(self) -> npt.NDArray[np.float64]:
        """Altitude above the origin, m."""
        return -self.state[:, 2]

    def image_error(
        self, agl_m: float, convention: Convention = DEFAULT_CONVENTION
    ) -> npt.NDArray[np.float64]:
        """Image-centre error at ``agl_m`` metres above flat ground (eq:FOVerror1), m.

        Computed in Rust (``wingslevel._core.image_error``), as every image error of the
        package.

        Parameters
        ----------
        agl_m : float
            Height above ground, m (the paper re-evaluates 150 m data at 450 m).
        convention : {"right", "paper"}
            ``"right"`` (default, :mod:`wingslevel.conventions`): positive right of track,
            ``e_right - h tan(phi)``. ``"paper"``: the paper's ``Error_lateral + h tan(phi)``
            with lateral error positive left, i.e. the negative.

        Returns
        -------
        ndarray
        """
        check_convention(convention)
        return _core.image_error(self.lateral_error, self.phi, float(agl_m), convention)

    def track_course(self) -> npt.NDArray[np.float64]:
        """Course of the desired track at each sample, rad: the line direction, or the
        orbit tangent at the aircraft's bearing from the centre.

        Returns
        -------
        ndarray
        """
        if not self.segments:
            raise ArgumentError(
                "this result carries no plan segments (build it with Simulator.run)"
            )
        out = np.empty(len(self.t))
        n, e = self.state[:, 0], self.state[:, 1]
        for k, seg in enumerate(self.segments):
            m = self.segment == k
            if not m.any():
                continue
            if seg["kind"] == "line":
                dn, de = seg["direction"]
                out[m] = np.arctan2(de, dn)
            else:
                cn, ce = seg["center"]
                bearing = np.arctan2(e[m] - ce, n[m] - cn)
                out[m] = bearing + seg["lambda"] * np.pi / 2
        return out

    def footprint(
        self, agl_m: float, pitch_tilt_rad: float = 0.0, roll_tilt_rad: float = 0.0
    ) -> npt.NDArray[np.float64]:
        """Geometric image-centre offset from the desired track, shape (n, 2).

        The camera boresight (body z, tilted by the mounting angles, same signs as pitch and
        roll) is carried through the full attitude to flat ground ``agl_m`` below, and
        resolved along and across the desired track; the cross-track part includes the
        aircraft's own lateral error and is positive to the right. With pitch and heading
        error zero it equals :meth:`image_error` (``e_right - h tan(phi)``).

        Parameters
        ----------
        agl_m : float
            Height above ground, m.
        pitch_tilt_rad, roll_tilt_rad : float
            Camera mounting angles, rad.

        Returns
        -------
        ndarray
            Columns (along, cross), m.
        """
        return _core.footprint(
            self.state,
            self.track_course(),
            self.lateral_error,
            agl_m,
            pitch_tilt_rad,
            roll_tilt_rad,
        )

    @renamed(agl="agl_m")
    def plot(self, agl_m: Sequence[float] = (150.0, 450.0)) -> Figure:
        """Track, roll, lateral and image errors, sideslip and surfaces on one figure
        (:func:`wingslevel.plots.compare_figure` with this flight alone).

        Parameters
        ----------
        agl_m : sequence of float
            Heights for the image-error panels, m (``agl`` is its deprecated alias).

        Returns
        -------
        matplotlib.figure.Figure
        """
        return plots.compare_figure([self], agl_m=agl_m)

    def to_pandas(self) -> pd.DataFrame:
        """The time histories as a DataFrame indexed by time (angles in rad).

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        cols: dict[str, Any] = {n: self.state[:, i] for i, n in enumerate(STATE_NAMES)}
        for i, n in enumerate(["phi", "theta", "psi"]):
            cols[n] = self.euler[:, i]
        cols.update(va=self.va, alpha=self.alpha, beta=self.beta, chi=self.chi)
        for i, n in enumerate(INPUT_NAMES):
            cols[n] = self.inputs[:, i]
        for i, n in enumerate(self.command_names):
            cols[n] = self.commands[:, i]
        cols["segment"] = self.segment
        cols["kind"] = pd.Categorical.from_codes(self.kind.astype(int), list(KIND_NAMES))
        cols["lateral_error"] = self.lateral_error
        for i, n in enumerate(["wind_n", "wind_e", "wind_d"]):
            cols[n] = self.wind_ned[:, i]
        return pd.DataFrame(cols, index=pd.Index(self.t, name="t"))

    def to_tlog(self, path: str | os.PathLike[str], **kwargs: Any) -> None:
        """Write the flight as a MAVLink 2 ``.tlog`` that ground stations and
        :func:`wingslevel.logs.load` read (as ArduPlane in AUTO: HEARTBEAT, ATTITUDE,
        GLOBAL_POSITION_INT, VFR_HUD, SERVO_OUTPUT_RAW; autopilot surface signs).

        Parameters
        ----------
        path : path-like
            Output file.
        **kwargs
            ``home``, ``throws_deg``, ``rate_hz``, ... of
            :func:`wingslevel.logs.tlog_writer.write_flight_tlog` (which states the
            message quantisation).
        """
        from wingslevel.logs.tlog_writer import write_flight_tlog

        write_flight_tlog(path, self, **kwargs)

    @renamed(agl="agl_m")
    def stats(
        self,
        agl_m: float | Iterable[float] = (150.0, 450.0),
        convention: Convention = DEFAULT_CONVENTION,
        start_s: float = 0.0,
        source: Source = "truth",
    ) -> pd.DataFrame:
        """Statistics in the layout of the paper's flight tables (computed in Rust).

        One row per segment kind flown plus ``"whole"``; the columns of the one flight-table
        schema (:mod:`wingslevel.conventions`): ``n``, for each height the image-error mean,
        standard deviation (population, 1 sigma) and RMS, then lateral error, roll and
        sideslip. Lengths in m, angles in degrees. Every row names its ``convention``, and
        so does ``DataFrame.attrs["convention"]``.

        Parameters
        ----------
        agl_m : float or iterable of float
            Heights above ground for the image error, m (``agl`` is its deprecated alias).
        convention : {"right", "paper"}
            Sign convention of lateral and image errors (see :meth:`image_error`); only the
            means differ. The default is the API's ``"right"``; before 0.6 it was
            ``"paper"``.
        start_s : float
            Ignore samples before this time (the capture of the path).
        source : {"truth", "estimate"}
            ``"estimate"`` computes the statistics as the paper did from onboard data: the
            estimated roll, the lateral error of the estimated position and the sideslip as
            GPS course minus IMU heading (:attr:`beta_est`).

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        check_convention(convention)
        if source not in ("truth", "estimate"):
            raise ArgumentError(f"`source` must be 'truth' or 'estimate', got {source!r}")
        agls = [float(agl_m)] if np.isscalar(agl_m) else [float(a) for a in agl_m]  # type: ignore[arg-type, union-attr]
        keep = self.t >= start_s
        if not keep.any():
            raise ArgumentError(
                f"`start_s` = {start_s} leaves no samples (flight ends at {self.t[-1]})"
            )
        if source == "truth":
            lat_r, phi, beta_r = self.lateral_error, self.phi, self.beta
        else:
            assert self.est_lateral_error is not None and self.est_euler is not None
            assert self.beta_est is not None
            lat_r, phi, beta_r = self.est_lateral_error, self.est_euler[:, 0], self.beta_est
        groups: list[tuple[str, npt.NDArray[np.bool_]]] = [
            (KIND_NAMES[int(k)], keep & (self.kind == k)) for k in np.unique(self.kind[keep])
        ]
        groups.append(("whole", keep))
        table = _core.flight_table(
            lat_r, phi, beta_r, agls, [np.flatnonzero(m) for _, m in groups], convention
        )
        rows = [
            {"segment": name, "controller": self.autopilot, "convention": convention, **row}
            for (name, _), row in zip(groups, table, strict=True)
        ]
        df = pd.DataFrame(rows)
        df.attrs["convention"] = convention
        return df


class Simulator:
    """A closed-loop flight of one aircraft.

    Parameters
    ----------
    aircraft : Aircraft
        Parameter set.
    autopilot : AutopilotSpec
        From :mod:`wingslevel.autopilots`; gains are synthesised at the plan's airspeed.
    plan : Plan
        From :mod:`wingslevel.plans`.
    wind : Wind, optional
        Steady wind and gusts (calm if omitted).
    dt : float
        Integration step, s.
    chi_inf_rad, k_path, k_orbit : float, optional
        Path-follower approach angle (rad, default 60 deg) and gains (defaults 0.02 1/m,
        2.0). ``chi_inf`` is the deprecated alias of ``chi_inf_rad``.
    seed : int, optional
        Gust and sensor-noise seed (defaults to the wind's).
    sensors : {"ideal", "vn200", "hobby"} or Sensors
        Sensor preset or suite: with ``"vn200"``, ``"hobby"`` or a :class:`Sensors` the
        guidance and the autopilot fly on the estimate of a GPS/INS filter (the true state
        is recorded beside it); ``"ideal"`` flies on the true state.
    actuators : Actuators, optional
        Servo dynamics of the surfaces (lag, rate limit, delay, limit); ideal if omitted.

    Examples
    --------
    >>> import wingslevel as wl
    >>> sim = wl.Simulator(wl.Aircraft.preset("aerosonde"), wl.autopilots.ratc(),
    ...                    wl.plans.rectangle())
    >>> result = sim.run(600.0)
    >>> result.end
    'plan_finished'
    """

    @renamed(chi_inf="chi_inf_rad")
    def __init__(
        self,
        aircraft: Aircraft,
        autopilot: AutopilotSpec,
        plan: Plan,
        wind: Wind | None = None,
        dt: float = 0.01,
        *,
        chi_inf_rad: float | None = None,
        k_path: float | None = None,
        k_orbit: float | None = None,
        seed: int | None = None,
        sensors: str | Sensors = "ideal",
        actuators: Actuators | None = None,
    ) -> None:
        if not isinstance(sensors, Sensors) and sensors not in SENSOR_PRESETS:
            raise ArgumentError(
                f"`sensors` must be one of {SENSOR_PRESETS} or a wingslevel Sensors, got {sensors!r}"
            )
        if actuators is not None and not isinstance(actuators, Actuators):
            raise WingslevelTypeError(
                f"`actuators` must be a wingslevel Actuators, got {type(actuators).__name__}"
            )
        for name, obj, typ in (
            ("aircraft", aircraft, Aircraft),
            ("autopilot", autopilot, AutopilotSpec),
            ("plan", plan, Plan),
        ):
            if not isinstance(obj, typ):
                raise WingslevelTypeError(
                    f"`{name}` must be a wingslevel {typ.__name__}, got {type(obj).__name__}"
                )
        if wind is not None and not isinstance(wind, Wind):
            raise WingslevelTypeError(
                f"`wind` must be a wingslevel Wind, got {type(wind).__name__}"
            )
        self._segments = plan.segments()
        self._sensors = sensors if isinstance(sensors, str) else "custom"
        self._core = _core.Simulator(
            aircraft,
            autopilot,
            plan,
            wind,
            dt,
            chi_inf_rad,
            k_path,
            k_orbit,
            seed,
            sensors,
            actuators,
        )
        self._init = (
            (aircraft, autopilot, plan, wind, dt),
            {
                "chi_inf_rad": chi_inf_rad,
                "k_path": k_path,
                "k_orbit": k_orbit,
                "seed": seed,
                "sensors": sensors,
                "actuators": actuators,
            },
        )
        self._reset_seed: int | None = None
        self._custom_start = False
        # The set_* methods called since construction (then the construction arguments no
        # longer describe the simulator, and it does not pickle).
        self._changed_by: list[str] = []

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by construction arguments (and the seed of the last reset).

        A simulator pickles at the start of a flight only (time 0, from the plan's start):
        the state of its gust filters and autopilot integrators mid-flight is not
        carried, so pickling then raises ``TypeError`` instead of silently restarting.
        """
        if self._changed_by:
            names = ", ".join(f"{n}()" for n in dict.fromkeys(self._changed_by))
            raise TypeError(
                f"a Simulator changed by {names} after construction does not pickle: its "
                "construction arguments no longer describe it; build a Simulator with the "
                "new settings and pickle that"
            )
        if self.time != 0.0 or self._custom_start:
            raise TypeError(
                "a Simulator pickles only at the start of a flight from the plan's start "
                f"(time 0, no custom state; this one is at t = {self.time} s): call reset() "
                "first, or pickle its construction arguments"
            )
        return (_rebuild_simulator, (self._init, self._reset_seed))

    @classmethod
    def from_profile(
        cls, profile: Any, scheme: str | None = None, plan: Plan | None = None
    ) -> Simulator:
        """A flight of a profile (see :mod:`wingslevel.profiles`).

        Parameters
        ----------
        profile : Profile, str or path
            A profile, a shipped name (``"paper/flight2"``) or a TOML file.
        scheme : {"aotc", "ratc", "blended"}, optional
            Scheme flown (default the profile's ``autopilot.scheme``).
        plan : Plan, optional
            Fly this plan instead of the profile's.

        Returns
        -------
        Simulator
        """
        # the one import that stays late: profiles.build imports this module for
        # build_simulator (see tests/test_import_graph.py)
        from wingslevel.profiles.build import build_simulator

        return build_simulator(profile, scheme, plan)

    def __repr__(self) -> str:
        """A one-line summary: what flies, and the simulation time."""
        c = self._core
        return (
            f"Simulator(aircraft={c.aircraft_name!r}, autopilot={c.autopilot_name!r}, "
            f"plan={c.plan_label!r}, time={c.time:.2f} s)"
        )

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return self._core.time

    @property
    def state(self) -> npt.NDArray[np.float64]:
        """Current 13-value state."""
        return self._core.state

    def gains(self) -> dict[str, float]:
        """Gains in use.

        Returns
        -------
        dict
        """
        return dict(self._core.gains())

    def reset(self, seed: int | None = None, state: Sequence[float] | None = None) -> None:
        """Restart at the plan start (or at ``state``), gusts reseeded.

        Parameters
        ----------
        seed : int, optional
            Gust seed.
        state : sequence of float, optional
            13-value start state.
        """
        self._core.reset(seed, None if state is None else [float(v) for v in state])
        self._reset_seed = seed
        self._custom_start = state is not None

    def run(
        self, duration: float = 3600.0, until_plan_end: bool = True, record_every: int = 1
    ) -> FlightResult:
        """Fly for ``duration`` s, or until the plan ends.

        Parameters
        ----------
        duration : float
            Longest flight time, s.
        until_plan_end : bool
            Stop when the plan has been flown to its end.
        record_every : int
            Record every n-th step.

        Returns
        -------
        FlightResult
        """
        try:
            t0 = self._core.time
        except RuntimeError as exc:  # "Already mutably borrowed": a run in another thread
            raise ConcurrentUseError(_IN_USE) from exc
        d = self._core.run(duration, until_plan_end, record_every)
        c = self._core
        r = FlightResult._from_core(
            d, c.autopilot_name, c.plan_label, c.aircraft_name, self._segments
        )
        r.events = _events_since(c, t0)
        return r

    # -- stepping API: advance a flight piece by piece, changing what flies in between --

    @property
    def dt(self) -> float:
        """Integration step, s."""
        return self._core.dt

    @property
    def finished(self) -> bool:
        """Whether the plan has been flown to its end."""
        return self._core.finished

    @property
    def active_segment(self) -> int:
        """Index of the plan segment being flown."""
        return self._core.active_segment

    def step(
        self,
        n: int = 1,
        *,
        until_plan_end: bool = False,
        record_every: int = 1,
        hold_inputs: Sequence[float] | None = None,
    ) -> FlightResult:
        """Advance the flight by ``n`` steps of :attr:`dt` from the current state.

        ``step(n)`` called ``k`` times gives, bit for bit, the samples of
        ``run(k * n * dt, until_plan_end=False)``. Between calls the wind, gains, autopilot
        and plan can be changed (:meth:`set_wind`, :meth:`set_gains`,
        :meth:`set_autopilot`, :meth:`set_plan`); the change acts from the next step.

        Parameters
        ----------
        n : int
            Steps to make (>= 0).
        until_plan_end : bool
            Stop early when the plan has been flown to its end.
        record_every : int
            Record every n-th step (>= 1).
        hold_inputs : sequence of 4 float, optional
            ``(delta_e, delta_a, delta_r, delta_t)`` (rad, rad, rad, 0..1) applied instead
            of the autopilot's commands (the autopilot still runs, so its integrators
            follow the flight): e.g. trim surfaces for a MANUAL mode.

        Returns
        -------
        FlightResult
            The samples after each recorded step (``n // record_every`` rows, one more at
            an early plan end).
        """
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ArgumentError(f"`n` must be an integer number of steps >= 0, got {n!r}")
        if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
            raise ArgumentError(f"`record_every` must be an integer >= 1, got {record_every!r}")
        hold: tuple[float, float, float, float] | None = None
        if hold_inputs is not None:
            vals = [float(v) for v in hold_inputs]
            if len(vals) != 4:
                raise ArgumentError(
                    "`hold_inputs` must be 4 values (delta_e, delta_a, delta_r, delta_t), "
                    f"got {len(vals)}"
                )
            hold = (vals[0], vals[1], vals[2], vals[3])
        d = self._core.run_steps(n, until_plan_end, record_every, hold)
        c = self._core
        return FlightResult._from_core(
            d, c.autopilot_name, c.plan_label, c.aircraft_name, self._segments
        )

    def set_wind(self, wind: Wind) -> None:
        """Fly in ``wind`` from the next step on (state, controller states, plan kept; the
        gust filters start from ``wind``'s own state, i.e. its seed).

        Parameters
        ----------
        wind : Wind
        """
        if not isinstance(wind, Wind):
            raise WingslevelTypeError(
                f"`wind` must be a wingslevel Wind, got {type(wind).__name__}"
            )
        self._core.set_wind(wind)
        self._changed_by.append("set_wind")

    def set_gains(self, gains: dict[str, float]) -> None:
        """Change some gains in flight; the others, and every integrator and filter state,
        are kept (an integral term becomes ``ki_new * integral``).

        Parameters
        ----------
        gains : dict
            Gain name (as in :meth:`gains`) -> value; all finite, ``yaw_damper_pole >= 0``.

        Raises
        ------
        ValueError
            Unknown name or bad value (nothing is changed).
        """
        if not isinstance(gains, dict):
            raise WingslevelTypeError(
                f"`gains` must be a dict name -> value, got {type(gains).__name__}"
            )
        self._core.set_gains({str(k): float(v) for k, v in gains.items()})
        self._changed_by.append("set_gains")

    def set_autopilot(
        self, autopilot: AutopilotSpec, *, va: float | None = None, carry_states: bool = True
    ) -> None:
        """Switch to another autopilot (e.g. AOTC <-> RATC) in flight.

        Its gains are synthesised for this aircraft at ``va``. With ``carry_states`` the
        integrators, yaw-damper washout, longitudinal integrators and course slew continue
        from the autopilot replaced (bumpless where the loops are shared; a loop the new
        scheme does not use ignores its state); otherwise they start at zero. The aircraft
        state, time, plan and wind are kept.

        Parameters
        ----------
        autopilot : AutopilotSpec
        va : float, optional
            Design airspeed, m/s (default: the plan's current airspeed command).
        carry_states : bool
            Continue the controller states.
        """
        if not isinstance(autopilot, AutopilotSpec):
            raise WingslevelTypeError(
                f"`autopilot` must be a wingslevel AutopilotSpec, got {type(autopilot).__name__}"
            )
        self._core.set_autopilot(autopilot, va, carry_states)
        self._changed_by.append("set_autopilot")

    def set_plan(self, plan: Plan) -> None:
        """Fly ``plan`` from the current state and time, from its first segment (the
        follower captures it from wherever the aircraft is); controller states and wind
        are kept.

        Parameters
        ----------
        plan : Plan
        """
        if not isinstance(plan, Plan):
            raise WingslevelTypeError(
                f"`plan` must be a wingslevel Plan, got {type(plan).__name__}"
            )
        self._core.set_plan(plan)
        self._segments = plan.segments()
        self._changed_by.append("set_plan")


def _rebuild_simulator(
    init: tuple[tuple[Any, ...], dict[str, Any]], reset_seed: int | None
) -> Simulator:
    """Unpickle a :class:`Simulator` (see ``Simulator.__reduce__``)."""
    sim = Simulator(*init[0], **init[1])
    if reset_seed is not None:
        sim.reset(seed=reset_seed)
    return sim


def run_batch(
    simulators: Iterable[Simulator],
    duration: float = 3600.0,
    until_plan_end: bool = True,
    record_every: int = 1,
    progress: bool = False,
) -> list[FlightResult]:
    """Fly several simulators in parallel (Rust threads, interpreter released).

    Results are bit-identical to running each simulator on its own.

    Parameters
    ----------
    simulators : iterable of Simulator
        Distinct simulator objects (a list, tuple, generator ...).
    duration, until_plan_end, record_every
        As in :meth:`Simulator.run`.
    progress : bool
        Show a tqdm progress bar (the batch then runs in parallel chunks).

    Returns
    -------
    list of FlightResult
    """
    if isinstance(simulators, Simulator):
        raise WingslevelTypeError(
            "`simulators` must be a sequence of wingslevel Simulators, got one"
        )
    # any iterable (a generator is read once, here)
    simulators = list(simulators)
    for i, s in enumerate(simulators):
        if not isinstance(s, Simulator):
            raise WingslevelTypeError(
                f"`simulators`[{i}] must be a wingslevel Simulator, got {type(s).__name__}"
            )
    cores = [s._core for s in simulators]
    if len({id(c) for c in cores}) != len(cores):
        raise ArgumentError("`simulators` must not contain the same simulator twice")
    fly = _core.run_batch_stacked
    if not progress:
        return _flights(simulators, fly(cores, duration, until_plan_end, record_every))
    from tqdm.auto import tqdm

    out: list[FlightResult] = []
    chunk = 8
    with tqdm(total=len(cores), desc="flights", unit="flight") as bar:
        for i in range(0, len(cores), chunk):
            part = cores[i : i + chunk]
            out.extend(
                _flights(
                    simulators[i : i + chunk], fly(part, duration, until_plan_end, record_every)
                )
            )
            bar.update(len(part))
    return out


def _events_since(core: Any, t0: float) -> list[dict[str, Any]]:
    """The survey scheme's events of ``core`` at or after time ``t0`` (s)."""
    return [dict(e) for e in core.events() if e["t_s"] >= t0]


def _flights(
    simulators: Sequence[Simulator], out: dict[str, Any] | list[dict[str, Any]]
) -> list[FlightResult]:
    """The results of ``_core.run_batch_stacked`` for ``simulators``.

    Per-flight dicts (long histories, or a batch that mixes flights with and without
    sensors) become :class:`FlightResult` objects at once; stacked columns become results that cut their
    arrays from the shared columns when first read (:class:`_StackedFlightResult`).
    """
    if isinstance(out, list):
        results = []
        for d, s in zip(out, simulators, strict=True):
            c = s._core
            results.append(
                FlightResult._from_core(
                    d, c.autopilot_name, c.plan_label, c.aircraft_name, s._segments
                )
            )
        return results
    stack = _Stack(out, [s._segments for s in simulators])
    new = object.__new__
    results = []
    for i in range(len(stack.ends)):
        r = new(_StackedFlightResult)
        r.__dict__ = {"_stack": stack, "_i": i}
        results.append(r)
    return results


#: The fields of a result that come as they are from a history dict of ``_core``.
_CORE_FIELDS = (*HISTORY_COLUMNS, "end", "command_names", "beta_est")


def _truth_as_estimate(name: str, true: Callable[[str], Any]) -> Any:
    """Estimated column ``name`` (:data:`~wingslevel.conventions.ESTIMATE_COLUMNS`) of a
    flight without sensors, where the estimate is the truth; ``true(field)`` reads a true
    field of the flight (``euler``, ``state``, ...)."""
    if name == "est_position":
        return true("state")[:, :3]
    return true(name.removeprefix("est_"))


class _Stack:
    """The stacked columns of one ``_core.run_batch_stacked`` call, shared by its flights.

    Flight ``i`` owns rows ``offsets[i]:offsets[i + 1]`` of each column; its arrays are
    views of them (no copies), so they keep the whole column alive.
    """

    __slots__ = (
        "aircraft",
        "autopilots",
        "columns",
        "command_names",
        "ends",
        "event_offsets",
        "events",
        "has_est",
        "offsets",
        "per",
        "plans",
        "segments",
    )

    def __init__(self, out: dict[str, Any], segments: list[list[dict[str, Any]]]) -> None:
        self.columns = {
            k: out[k] for k in (*HISTORY_COLUMNS, "beta_est", *ESTIMATE_COLUMNS) if k in out
        }
        self.has_est = "est_euler" in out
        self.offsets: list[int] = out["offsets"]
        self.per: int | None = out["per_flight"]
        self.ends: list[str] = out["ends"]
        self.command_names: list[str] = out["command_names"]
        self.autopilots: list[str] = out["autopilot_names"]
        self.plans: list[str] = out["plan_labels"]
        self.aircraft: list[str] = out["aircraft_names"]
        # all flights' events in one list, flight i's at event_offsets[i]:event_offsets[i + 1]
        self.events: list[dict[str, Any]] = out["events"]
        self.event_offsets: list[int] = out["event_offsets"]
        self.segments = segments

    def rows(self, name: str, i: int) -> Any:
        """Flight ``i``'s rows of column ``name`` (a view)."""
        if self.per is not None:
            a = i * self.per
            return self.columns[name][a : a + self.per]
        return self.columns[name][self.offsets[i] : self.offsets[i + 1]]


class _Lazy:
    """A field of a :class:`_StackedFlightResult`, computed on first read and then kept
    in the instance (a non-data descriptor: the kept value shadows it)."""

    __slots__ = ("get", "name")

    def __init__(self, name: str, get: Callable[[_Stack, int, FlightResult], Any]) -> None:
        self.name = name
        self.get = get

    def __get__(self, obj: Any, objtype: type | None = None) -> Any:
        if obj is None:
            return self
        value = self.get(obj.__dict__["_stack"], obj.__dict__["_i"], obj)
        obj.__dict__[self.name] = value
        return value


class _StackedFlightResult(FlightResult):
    """A :class:`FlightResult` of :func:`run_batch` whose arrays are cut from the batch's
    stacked columns when first read (a batch of thousands of short flights then builds no
    per-flight arrays that nobody reads). It behaves as a :class:`FlightResult`, and
    pickles and copies as one with every field filled in.
    """

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle (and copy) as a plain :class:`FlightResult` holding only this flight."""
        return (_plain_flight_result, ({f: getattr(self, f) for f in _FIELDS},))


def _rows(name: str) -> Callable[[_Stack, int, FlightResult], Any]:
    return lambda st, i, _r: st.rows(name, i)


def _estimated(name: str) -> Callable[[_Stack, int, FlightResult], Any]:
    """An estimated column: the stacked one with sensors, else the truth."""
    return lambda st, i, r: (
        st.rows(name, i) if st.has_est else _truth_as_estimate(name, functools.partial(getattr, r))
    )


#: How each field of a :class:`_StackedFlightResult` is found: a view of the stacked
#: column, the batch's per-flight lists, and for ideal sensors the estimate is the truth
#: (as :meth:`FlightResult.__post_init__` sets it).
_STACKED_FIELDS: dict[str, Callable[[_Stack, int, FlightResult], Any]] = {
    **{k: _rows(k) for k in (*HISTORY_COLUMNS, "beta_est")},
    "end": lambda st, i, _r: st.ends[i],
    "autopilot": lambda st, i, _r: st.autopilots[i],
    "plan": lambda st, i, _r: st.plans[i],
    "aircraft": lambda st, i, _r: st.aircraft[i],
    "command_names": lambda st, _i, _r: list(st.command_names),
    "segments": lambda st, i, _r: list(st.segments[i]),
    "events": lambda st, i, _r: st.events[st.event_offsets[i] : st.event_offsets[i + 1]],
    **{k: _estimated(k) for k in ESTIMATE_COLUMNS},
}
for _name, _get in _STACKED_FIELDS.items():
    setattr(_StackedFlightResult, _name, _Lazy(_name, _get))


def _plain_flight_result(fields: dict[str, Any]) -> FlightResult:
    """Unpickle a :class:`_StackedFlightResult` as a :class:`FlightResult`."""
    r = object.__new__(FlightResult)
    r.__dict__.update(fields)
    return r


_FIELDS = tuple(f.name for f in dataclasses.fields(FlightResult))
assert set(_FIELDS) == set(_STACKED_FIELDS), "every field of a stacked result is found"
assert set(_FIELDS) == {*_CORE_FIELDS, *ESTIMATE_COLUMNS, "autopilot", "plan", "aircraft"} | {
    "segments",
    "events",
}, "FlightResult._from_core fills every field"


#: What a second thread meets when it uses a Simulator that is flying (the binding's runs
#: say the same).
_IN_USE = (
    "this Simulator is in use by another thread (a Simulator flies one run at a time and is "
    "not shared between threads: build one per thread, or fly many with wingslevel.run_batch)"
)
