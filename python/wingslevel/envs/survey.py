"""``wingslevel/ImageSurvey-v0``: fly a survey plan keeping the camera's image centre on track."""

from __future__ import annotations

import functools
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from wingslevel._core import Aircraft, AutopilotSpec, Plan
from wingslevel.envs._options import OBS_NAMES, build_core, draw_reset
from wingslevel.errors import ArgumentError

__all__ = ["ImageSurveyEnv"]


class ImageSurveyEnv(gym.Env[npt.NDArray[np.float32], npt.NDArray[np.float32]]):
    """A fixed-wing aircraft flying a plan, acting on its lateral surfaces (or all four).

    The whole agent step (action mapping, ``decimation`` closed-loop physics steps of
    ``dt``, observation, reward, termination) is one Rust call. The autopilot flies the
    channels the agent does not (elevator and throttle in ``"lateral"`` mode; the lateral
    surfaces too in ``"assisted"`` mode, the action being added on top).

    Parameters
    ----------
    aircraft : str or Aircraft
        Preset name (``Aircraft.presets()``) or parameter set. Default ``"aerosonde"``.
    autopilot : {"aotc", "ratc"} or AutopilotSpec
        Autopilot for the channels the agent does not fly (and the base of the assisted
        mode), gains synthesised at the plan airspeed. Default ``"aotc"``.
    plan : {"figure_eight", "circle", "rectangle"} or Plan
        Flight plan (the paper's three, with their defaults, or any ``wingslevel.Plan``).
    wind_mps : float
        Steady wind from the west (blowing east), m/s.
    gusts : {"none", "light", "moderate"}
        Dryden gusts (reseeded from ``np_random`` at every reset).
    dt : float
        Physics (RK4) step, s, in [1e-5, 1] (the model's range; the autopilots are
        designed and the defaults chosen at 0.01).
    decimation : int
        Physics steps per agent step (default 2: 50 Hz agent at ``dt`` = 0.01).
    action_mode : {"lateral", "all", "assisted"}
        ``"lateral"``: ``(aileron, rudder)`` in [-1, 1] times ``limits.delta_a_max`` and
        ``limits.delta_r_max``. ``"all"``: ``(elevator, aileron, rudder, throttle)`` in
        [-1, 1]; surfaces times their limits, throttle ``(a + 1) / 2``. ``"assisted"``:
        ``(aileron, rudder)`` times ``assist_scale`` times the limits, added to the
        autopilot's output and saturated at the limits. Actions are clipped to [-1, 1].
    assist_scale : float
        Share of the limits an assisted action can add, in (0, 1]. Default 0.25.
    agl_m : float
        Height above ground at which the image error is evaluated, m. Default 450.
    image_scale_m, w_image, w_effort, alive_bonus, failure_penalty : float
        Reward terms (see Notes). Defaults 50 m, 0.8, 0.2, 1.0, 10.0.
    tube_m : float
        Terminate when ``|lateral error|`` exceeds this, m. Default 100.
    phi_limit_rad : float
        Terminate when ``|phi|`` exceeds this, rad. Default 60 deg.
    alpha_limit_rad : float, optional
        Terminate when ``|alpha|`` exceeds this, rad. Default the aircraft's stall
        ``alpha0``.
    max_altitude_loss_m : float
        Terminate when the altitude falls this far below the command, m. Default 50.
    va_min, va_max : float, optional
        Terminate outside this airspeed range, m/s. Default 0.6 and 1.6 times the plan
        airspeed.
    max_episode_s : float
        Truncate after this much simulated time, s. Default 300.
    init_lateral_m, init_course_rad, init_bank_rad : float
        Largest initial lateral offset (m), course offset and bank (rad), drawn uniformly
        at each reset from ``np_random``. Defaults 10 m, 10 deg, 5 deg; all zero starts
        exactly as ``wingslevel.Simulator`` does (trimmed on the first segment).
    render_mode : None
        No rendering.

    Notes
    -----
    Observation (``float32``, every entry clipped to the finite bounds of the Box;
    :data:`OBS_NAMES`):

    ====  ==================  =====  ===============================================
    #     name                unit   bounds, meaning
    ====  ==================  =====  ===============================================
    0     phi                 rad    +-pi, bank
    1     theta               rad    +-pi/2, pitch
    2     sin_course_error    -      +-1, sin(chi_c - chi), chi_c the path follower's
                                     course command, chi the course over ground
    3     cos_course_error    -      +-1
    4     p                   rad/s  +-10, roll rate
    5     q                   rad/s  +-10, pitch rate
    6     r                   rad/s  +-10, yaw rate
    7     va                  m/s    0 .. 100, airspeed
    8     alpha               rad    +-pi, angle of attack
    9     beta                rad    +-pi/2, sideslip
    10    lateral_error       m      +-tube_m, right of track positive
    11    altitude_error      m      +-1000, h - h_c
    12    image_error         m      +-(tube_m + agl_m tan(phi_limit_rad)),
                                     e_lat - agl_m tan(phi), right positive
    13    aileron             -      +-1, applied delta_a / delta_a_max
    14    rudder              -      +-1, applied delta_r / delta_r_max
    15    path_curvature      1/m    +-0.1, lambda / R of an arc (right turn
                                     positive), 0 on a line
    16    kind_line           -      0 .. 1, active segment one-hot
    17    kind_fillet         -      0 .. 1
    18    kind_orbit          -      0 .. 1
    ====  ==================  =====  ===============================================

    Reward per agent step, with ``e_img`` the image error after the step and ``a`` the
    clipped action::

        r = alive_bonus - w_image * min((e_img / image_scale_m)**2, 1)
            - w_effort * mean(a**2)  [- failure_penalty on a failure termination]

    With the defaults ``r`` is in [0, 1] while flying, so surviving always pays.

    Termination: leaving the tube, ``|phi|`` or ``|alpha|`` beyond their limits, altitude
    loss, airspeed out of range, a non-finite state (``info["failure"]`` names it), or the
    plan flown to its end (``info["failure"] == ""``). Truncation: ``max_episode_s``.

    ``info`` (plain Python values, the same keys after reset and step): ``time`` (s),
    ``lateral_error`` and ``image_error`` (m, unclipped), ``segment`` (index),
    ``segment_kind`` (``"line"``, ``"fillet"`` or ``"orbit"``), ``failure`` (str) and
    ``gust_seed`` (int).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import wingslevel
    >>> env = gym.make("wingslevel/ImageSurvey-v0", plan="rectangle", wind_mps=3.0)
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape
    (19,)
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": [], "render_fps": 50}  # type: ignore[misc]

    #: Observation entry names.
    OBS_NAMES: ClassVar[tuple[str, ...]] = OBS_NAMES

    def __init__(
        self,
        aircraft: str | Aircraft = "aerosonde",
        autopilot: str | AutopilotSpec = "aotc",
        plan: str | Plan = "figure_eight",
        wind_mps: float = 0.0,
        gusts: str = "none",
        dt: float = 0.01,
        render_mode: str | None = None,
        **task: Any,
    ) -> None:
        if render_mode is not None:
            raise ArgumentError(f"`render_mode` must be None (no rendering), got {render_mode!r}")
        self.render_mode = render_mode
        self._init_kwargs: dict[str, Any] = {
            "aircraft": aircraft,
            "autopilot": autopilot,
            "plan": plan,
            "wind_mps": wind_mps,
            "gusts": gusts,
            "dt": dt,
            **task,
        }
        self._core = build_core(aircraft, autopilot, plan, wind_mps, gusts, dt, **task)
        self.observation_space = spaces.Box(
            self._core.obs_low, self._core.obs_high, dtype=np.float32
        )
        n = self._core.action_dim
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
        self.agent_dt: float = self._core.agent_dt
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.agent_dt)}  # type: ignore[misc]

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by construction arguments: the copy is a new environment that needs
        ``reset`` (episode state and ``np_random`` are not carried)."""
        return (functools.partial(type(self), **self._init_kwargs), ())

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        """Start an episode: gust seed and initial perturbation drawn from ``np_random``.

        Parameters
        ----------
        seed : int, optional
            Reseeds ``np_random``.
        options : dict, optional
            Unused.

        Returns
        -------
        tuple
            ``(observation, info)``.
        """
        super().reset(seed=seed)
        gust_seed, noise = draw_reset(self.np_random)
        obs, info = self._core.reset(gust_seed, noise)
        return obs, info

    def step(
        self, action: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """One agent step (one Rust call).

        Parameters
        ----------
        action : array_like
            ``action_space`` values (clipped to [-1, 1]; NaN raises ``ValueError``).

        Returns
        -------
        tuple
            ``(observation, reward, terminated, truncated, info)``.
        """
        return self._core.step(action)

    @property
    def state(self) -> npt.NDArray[np.float64]:
        """Current 13-value aircraft state ``(p_n, p_e, p_d, u, v, w, e0..e3, p, q, r)``."""
        return self._core.state

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return self._core.time
