//! Closed-loop pieces for Python: plans, wind, autopilot specifications and the simulator.
//!
//! Files: [`plans`], [`wind`], [`autopilot_specs`], [`simulator`], [`batch`].

pub mod autopilot_specs;
pub mod batch;
pub mod plans;
pub mod simulator;
pub mod wind;

pub use autopilot_specs::{PyAutopilotSpec, autopilot_spec, survey_spec};
pub use batch::{run_batch, run_batch_stacked};
pub use plans::{
    _plan_from_legs, PyPlan, min_turn_radius, plan_circle, plan_dubins, plan_figure_eight,
    plan_legs, plan_rectangle, plan_waypoints,
};
pub use simulator::PySimulator;
pub use wind::PyWind;
