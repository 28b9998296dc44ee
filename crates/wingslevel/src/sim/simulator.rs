//! The closed-loop simulator of one aircraft: construction, reset, the layers it flies
//! with (sensors, servos, autopilot, wind, plan) and its runs.

use super::group::{InputOverride, fly_group};
use super::history::History;
use super::record::StepRecord;
use super::run_loop::{RunEnd, RunLoop};
use super::start::start_state_in_wind;
use super::step::StepCache;
use crate::actuators::{ActuatorConfig, Actuators};
use crate::autopilot::{Autopilot, AutopilotSpec, Gains};
use crate::dynamics::Dynamics;
use crate::error::Result;
use crate::guidance::{Follower, FollowerCache, PathManager, Plan};
use crate::sensing::Sensing;
use crate::sensors::{SensorConfig, SensorSuite};
use crate::state::{self, Inputs, State};
use crate::stop::{NEVER, StopFlag};
use crate::wind::WindModel;
use nalgebra::Vector3;
use std::sync::Arc;

/// A closed-loop simulation of one aircraft.
#[derive(Debug, Clone)]
pub struct Simulator {
    /// The aircraft model, shared by clones (and by the simulators given one `Arc`): it never
    /// changes after [`Dynamics::new`], and a batch of simulators sharing one model keeps
    /// one copy (~0.9 kB) in the cache instead of one each.
    pub(super) dynamics: Arc<Dynamics>,
    pub(super) autopilot: Autopilot,
    pub(super) manager: PathManager,
    pub(super) follower: Follower,
    pub(super) wind: WindModel,
    pub(super) seed: u64,
    pub(super) x: State,
    pub(super) t: f64,
    pub(super) last: Option<StepRecord>,
    /// Derived quantities of `x` (see [`StepCache`]); `None` after a reset.
    pub(super) cache: Option<StepCache>,
    /// The path follower's quantities kept between steps.
    pub(super) guide: FollowerCache,
    /// Servo dynamics between the autopilot and the RK4 (`None` = ideal surfaces).
    pub(super) actuators: Option<Actuators>,
    /// Sensor settings (`None` = the autopilot reads the true state).
    pub(super) sensor_config: Option<SensorConfig>,
    /// Sensors and estimator, rebuilt at every reset (`Some` iff `sensor_config` is).
    pub(super) sensing: Option<Box<Sensing>>,
}

impl Simulator {
    /// A simulator starting on the plan's first segment at trim (straight and level at the
    /// plan's airspeed, heading along the path). `dynamics` is a model or a shared one
    /// (`Arc<Dynamics>`: simulators of one aircraft then hold one model).
    pub fn new(
        dynamics: impl Into<Arc<Dynamics>>,
        autopilot: Autopilot,
        manager: PathManager,
        follower: Follower,
        wind: WindModel,
        seed: u64,
    ) -> Result<Self> {
        follower.validate()?;
        let dynamics = dynamics.into();
        let x0 = start_state_in_wind(&dynamics, &manager, &wind.steady_ned)?;
        let mut s = Simulator {
            dynamics,
            autopilot,
            manager,
            follower,
            wind,
            seed,
            x: x0,
            t: 0.0,
            last: None,
            cache: None,
            guide: FollowerCache::default(),
            actuators: None,
            sensor_config: None,
            sensing: None,
        };
        s.reset(seed, None)?;
        Ok(s)
    }

    /// A simulator of `dynamics` flying `plan` with the autopilot of `spec` designed for it
    /// at the plan's airspeed ([`Autopilot::design_spec`]), once the plan's turns are
    /// known to be flyable within the autopilot's bank limit
    /// ([`crate::feasibility::check_turns`]: an error naming the radius otherwise); then as
    /// [`Simulator::new`].
    pub fn designed(
        dynamics: impl Into<Arc<Dynamics>>,
        spec: &AutopilotSpec,
        plan: &Plan,
        follower: Follower,
        wind: WindModel,
        seed: u64,
    ) -> Result<Self> {
        let dynamics = dynamics.into();
        let autopilot = Autopilot::design_spec(&dynamics, plan.airspeed_mps, spec)?;
        let manager = PathManager::new(plan)?;
        crate::feasibility::check_turns(
            &manager,
            plan.airspeed_mps,
            spec.config.phi_max,
            dynamics.params().air.g,
        )?;
        Simulator::new(dynamics, autopilot, manager, follower, wind, seed)
    }

    /// Restart: plan, autopilot and wind reset, gusts reseeded, state at the plan start
    /// (or `state` if given).
    pub fn reset(&mut self, seed: u64, state: Option<State>) -> Result<()> {
        self.seed = seed;
        self.manager.reset();
        self.autopilot.reset();
        self.wind.reset(seed);
        self.x = match state {
            Some(x) => {
                state::validate_state(&x)?;
                x
            }
            None => start_state_in_wind(&self.dynamics, &self.manager, &self.wind.steady_ned)?,
        };
        self.t = 0.0;
        self.last = None;
        self.cache = None;
        self.guide.clear();
        if let Some(a) = &mut self.actuators {
            a.reset();
        }
        self.start_sensing()?;
        Ok(())
    }

    /// (Re)build the sensors and the estimator at the current state and seed.
    fn start_sensing(&mut self) -> Result<()> {
        self.sensing = match self.sensor_config {
            Some(c) => {
                let va0 = crate::sensing::airspeed(&self.x, &self.wind.steady_ned);
                Some(Box::new(Sensing::new(
                    c,
                    &self.dynamics,
                    &self.x,
                    va0,
                    self.seed,
                )?))
            }
            None => None,
        };
        Ok(())
    }

    /// Fly on sensors and an estimator ([`SensorSuite::Real`]) or on the true state
    /// ([`SensorSuite::Ideal`]: no sensor layer, so those flights are bit-identical to
    /// flights without one). The estimator starts at the current state, with the noise of
    /// the current seed (and again at every reset).
    pub fn set_sensors(&mut self, suite: SensorSuite) -> Result<()> {
        self.sensor_config = match suite {
            SensorSuite::Ideal => None,
            SensorSuite::Real(c) => {
                c.validate()?;
                Some(c)
            }
        };
        self.cache = None;
        self.guide.clear();
        self.start_sensing()
    }

    /// The sensor settings in use (`None` = the true state).
    pub fn sensors(&self) -> Option<&SensorConfig> {
        self.sensor_config.as_ref()
    }

    /// The sensors and the estimator, when flying on them.
    pub fn sensing(&self) -> Option<&Sensing> {
        self.sensing.as_deref()
    }

    /// Put servo dynamics between the autopilot (or the override) and the RK4; an ideal
    /// configuration (or `None`) removes the layer, so those flights are bit-identical to
    /// flights without it. Takes effect from the next step; the servos start at the next
    /// command.
    pub fn set_actuators(&mut self, config: Option<ActuatorConfig>) -> Result<()> {
        self.actuators = match config {
            Some(c) if !c.is_ideal() => Some(Actuators::new(c, self.dynamics.dt())?),
            Some(c) => {
                c.validate()?;
                None
            }
            None => None,
        };
        Ok(())
    }

    /// The servo configuration in use (`None` = ideal surfaces).
    pub fn actuators(&self) -> Option<&ActuatorConfig> {
        self.actuators.as_ref().map(Actuators::config)
    }

    /// Current state.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// The gust seed of the last reset (the construction seed until reset with another).
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The path manager.
    pub fn manager(&self) -> &PathManager {
        &self.manager
    }

    /// The autopilot.
    pub fn autopilot(&self) -> &Autopilot {
        &self.autopilot
    }

    /// The dynamics.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The most recent step's record.
    pub fn last(&self) -> Option<&StepRecord> {
        self.last.as_ref()
    }

    /// The steady part of the wind, NED m/s.
    pub fn steady_wind(&self) -> &Vector3<f64> {
        &self.wind.steady_ned
    }

    /// The path follower's course command (rad) for the manager's current command at the
    /// current true position, flying course `chi`, and the right-positive lateral error
    /// there (m): [`Follower::course_command`] and [`lateral_error`] bit for bit, with the
    /// line's frame and the orbit's distance from the follower's cache (what an observer of
    /// the flight, such as an environment, reads between steps).
    ///
    /// [`lateral_error`]: crate::guidance::lateral_error
    pub fn follower_now(&mut self, chi: f64) -> (f64, f64) {
        let cmd = self.manager.command();
        let pos = Vector3::new(self.x[state::PN], self.x[state::PE], self.x[state::PD]);
        // The orbit distance is kept for the command only when the next step's command
        // also reads the true position (as `Simulator::end_step` keeps it).
        let e_lat = self.guide.lateral_error(&cmd, &pos, self.sensing.is_none());
        let chi_c = self.guide.course_command(&self.follower, &cmd, &pos, chi);
        (chi_c, e_lat)
    }
    /// Replace the autopilot in flight; with `carry_states` it continues the controller
    /// states (integrators, washout, slew) of the one it replaces (see
    /// [`Autopilot::carry_states_from`]), else they start at zero. State, time, plan and
    /// wind are kept.
    pub fn set_autopilot(&mut self, mut autopilot: Autopilot, carry_states: bool) {
        if carry_states {
            autopilot.carry_states_from(&self.autopilot);
        }
        self.autopilot = autopilot;
    }

    /// Replace the autopilot's gains in flight (controller states kept, see
    /// [`Autopilot::set_gains`]).
    pub fn set_gains(&mut self, gains: Gains) -> Result<()> {
        self.autopilot.set_gains(gains)
    }

    /// Replace the wind from the next step on (the gust filters start from the state of
    /// `wind` as given). State, time, plan and autopilot are kept.
    pub fn set_wind(&mut self, wind: WindModel) {
        self.wind = wind;
    }

    /// Fly a new plan from the current state from the next step on: `manager` as given
    /// (normally fresh, on its first segment), the guidance caches cleared; state, time,
    /// autopilot states and wind are kept.
    pub fn set_plan(&mut self, manager: PathManager) {
        self.manager = manager;
        self.guide.clear();
    }

    /// Make `steps` closed-loop steps (fewer if `stop_at_plan_end` and the plan ends),
    /// recording every `record_every`-th step (>= 1), from the current state: the same
    /// steps, bit for bit, as [`Simulator::run`] over `steps * dt`. With `hold_inputs` the
    /// surface and throttle commands are held at those values instead of the autopilot's
    /// (which still runs, so its states follow the flight; an actuator model, if set,
    /// still acts on them).
    pub fn run_steps(
        &mut self,
        steps: usize,
        stop_at_plan_end: bool,
        record_every: usize,
        hold_inputs: Option<Inputs>,
    ) -> Result<(History, RunEnd)> {
        let r = RunLoop::with_steps(self, steps, stop_at_plan_end, record_every, &NEVER)?;
        let hold = hold_inputs.map(|u| move |_: &Inputs| u);
        let hold: InputOverride = hold.as_ref().map(|f| f as &dyn Fn(&Inputs) -> Inputs);
        let overrides = [hold];
        let overrides: &[InputOverride] = if hold.is_some() { &overrides } else { &[] };
        fly_group(&mut [self], vec![Ok(r)], overrides)
            .pop()
            .expect("one run")
    }

    /// One step with the autopilot's inputs.
    #[inline]
    pub fn step(&mut self) -> Result<StepRecord> {
        self.step_with(None)
    }

    /// Run for `duration` seconds or until the plan ends (if `stop_at_plan_end`), recording
    /// the state after every `record_every`-th step (>= 1), and after the last step when the
    /// plan ends between two of them (the start is not recorded: it is the state before the
    /// run).
    pub fn run(
        &mut self,
        duration: f64,
        stop_at_plan_end: bool,
        record_every: usize,
    ) -> Result<(History, RunEnd)> {
        self.run_stoppable(duration, stop_at_plan_end, record_every, &NEVER)
    }

    /// [`Simulator::run`] that ends with [`Error::Interrupted`](crate::error::Error::Interrupted) soon after `stop` is set
    /// (it is looked at every [`CHECK_EVERY`](crate::stop::CHECK_EVERY) steps).
    pub fn run_stoppable(
        &mut self,
        duration: f64,
        stop_at_plan_end: bool,
        record_every: usize,
        stop: &StopFlag,
    ) -> Result<(History, RunEnd)> {
        let r = RunLoop::new(self, duration, stop_at_plan_end, record_every, stop)?;
        fly_group(&mut [self], vec![Ok(r)], &[])
            .pop()
            .expect("one run")
    }
}
