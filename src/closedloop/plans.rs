//! Flight plans for Python: the `Plan` class and the plan builders (figure eight, circle,
//! rectangle, waypoints, Dubins poses, legs).

use crate::errors::ParameterError;
use crate::errors::{BindError, BindResult};
use crate::pickling::Ctor;
use nalgebra::Vector2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use wingslevel::Error;
use wingslevel::guidance::plans::{self, Circle, Direction, FigureEight, Rectangle, WaypointMode};
use wingslevel::guidance::{PathManager, Plan};

fn direction(clockwise: bool) -> Direction {
    if clockwise {
        Direction::Clockwise
    } else {
        Direction::CounterClockwise
    }
}

/// A flight plan.
#[pyclass(name = "Plan", module = "wingslevel._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyPlan {
    pub inner: Plan,
    pub label: String,
    /// The plan function and arguments that built it, for pickling.
    pub ctor: Ctor,
}

#[pymethods]
impl PyPlan {
    /// What kind of plan this is.
    #[getter]
    fn label(&self) -> &str {
        &self.label
    }
    /// Altitude command, m.
    #[getter]
    fn altitude_m(&self) -> f64 {
        self.inner.altitude_m
    }
    /// Airspeed command, m/s.
    #[getter]
    fn airspeed_mps(&self) -> f64 {
        self.inner.airspeed_mps
    }
    /// Segments as a list of dicts (kind, and line origin/direction or orbit centre/radius/lambda).
    fn segments<'py>(&self, py: Python<'py>) -> BindResult<Vec<Bound<'py, PyDict>>> {
        let m = PathManager::new(&self.inner)?;
        let tags = match &self.inner.route {
            wingslevel::guidance::Route::Segments { commands, .. } => Some(commands),
            _ => None,
        };
        let mut out = Vec::new();
        for (i, s) in m.segments().iter().enumerate() {
            let d = PyDict::new(py);
            if let Some(c) = tags.and_then(|t| t.get(i)) {
                let _ = d.set_item("seq", c.seq);
                let _ = d.set_item("imaging", c.imaging);
                let _ = d.set_item("transition", c.transition);
                let _ = d.set_item("leg", c.leg);
                let _ = d.set_item("altitude_m", c.altitude_m);
                let _ = d.set_item("airspeed_mps", c.airspeed_mps);
            }
            let kind = match s.kind {
                wingslevel::guidance::SegmentKind::Line => "line",
                wingslevel::guidance::SegmentKind::Fillet => "fillet",
                wingslevel::guidance::SegmentKind::Orbit => "orbit",
            };
            let _ = d.set_item("kind", kind);
            match s.path {
                wingslevel::guidance::Path::Line { origin, dir } => {
                    let _ = d.set_item("origin", (origin.x, origin.y));
                    let _ = d.set_item("direction", (dir.x, dir.y));
                }
                wingslevel::guidance::Path::Orbit {
                    center,
                    radius,
                    lambda,
                } => {
                    let _ = d.set_item("center", (center.x, center.y));
                    let _ = d.set_item("radius", radius);
                    let _ = d.set_item("lambda", lambda);
                }
            }
            out.push(d);
        }
        Ok(out)
    }
    /// Start pose `(north, east, course)`.
    fn start(&self) -> BindResult<(f64, f64, f64)> {
        let p = self.inner.start()?;
        Ok((p.position.x, p.position.y, p.course))
    }
    /// Pickled as the plan function call that built it.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.ctor.reduce(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "Plan({}, altitude_m={}, airspeed_mps={})",
            self.label, self.inner.altitude_m, self.inner.airspeed_mps
        )
    }
}

/// The paper's square figure-eight with corner fillets.
#[pyfunction]
#[pyo3(signature = (side_m = 500.0, fillet_radius_m = 120.0, center = (0.0, 0.0), altitude_m = 150.0, airspeed_mps = 25.0, repeat = false))]
#[pyo3(
    text_signature = "(side_m=500.0, fillet_radius_m=120.0, center=(0.0, 0.0), altitude_m=150.0, airspeed_mps=25.0, repeat=False)"
)]
pub fn plan_figure_eight(
    side_m: f64,
    fillet_radius_m: f64,
    center: (f64, f64),
    altitude_m: f64,
    airspeed_mps: f64,
    repeat: bool,
) -> BindResult<PyPlan> {
    let p = FigureEight {
        center: Vector2::new(center.0, center.1),
        side_m,
        fillet_radius_m,
        altitude_m,
        airspeed_mps,
        repeat,
    }
    .plan()?;
    Ok(PyPlan {
        inner: p,
        label: "figure_eight".into(),
        ctor: Ctor::new(
            "plan_figure_eight",
            move |py| crate::py_tuple!(py; side_m, fillet_radius_m, center, altitude_m, airspeed_mps, repeat),
        ),
    })
}

/// Minimum radius (m) of a coordinated level turn at `airspeed_mps` within the bank
/// limit `max_bank_rad` under gravity `g_mps2` (default: the presets' 9.81 m/s^2):
/// `va^2 / (g tan phi_max)`, the radius plans are checked against.
#[pyfunction]
#[pyo3(signature = (airspeed_mps, max_bank_rad, g_mps2 = wingslevel::params::G_DEFAULT))]
#[pyo3(text_signature = "(airspeed_mps, max_bank_rad, g_mps2=9.81)")]
pub fn min_turn_radius(airspeed_mps: f64, max_bank_rad: f64, g_mps2: f64) -> BindResult<f64> {
    Ok(wingslevel::feasibility::min_turn_radius_checked(
        airspeed_mps,
        max_bank_rad,
        g_mps2,
    )?)
}

/// A circular orbit.
#[pyfunction]
#[pyo3(signature = (radius_m = 300.0, center = (0.0, 0.0), clockwise = true, turns = Some(1.0), altitude_m = 150.0, airspeed_mps = 25.0))]
#[pyo3(
    text_signature = "(radius_m=300.0, center=(0.0, 0.0), clockwise=True, turns=1.0, altitude_m=150.0, airspeed_mps=25.0)"
)]
pub fn plan_circle(
    radius_m: f64,
    center: (f64, f64),
    clockwise: bool,
    turns: Option<f64>,
    altitude_m: f64,
    airspeed_mps: f64,
) -> BindResult<PyPlan> {
    let p = Circle {
        center: Vector2::new(center.0, center.1),
        radius_m,
        direction: direction(clockwise),
        turns,
        altitude_m,
        airspeed_mps,
    }
    .plan()?;
    Ok(PyPlan {
        inner: p,
        label: "circle".into(),
        ctor: Ctor::new(
            "plan_circle",
            move |py| crate::py_tuple!(py; radius_m, center, clockwise, turns, altitude_m, airspeed_mps),
        ),
    })
}

/// A rectangle with corner fillets.
#[pyfunction]
#[pyo3(signature = (length_m = 800.0, width_m = 400.0, heading_rad = 0.0, clockwise = true, fillet_radius_m = 120.0, center = (0.0, 0.0), altitude_m = 150.0, airspeed_mps = 25.0, repeat = false))]
#[pyo3(
    text_signature = "(length_m=800.0, width_m=400.0, heading_rad=0.0, clockwise=True, fillet_radius_m=120.0, center=(0.0, 0.0), altitude_m=150.0, airspeed_mps=25.0, repeat=False)"
)]
#[allow(clippy::too_many_arguments)]
pub fn plan_rectangle(
    length_m: f64,
    width_m: f64,
    heading_rad: f64,
    clockwise: bool,
    fillet_radius_m: f64,
    center: (f64, f64),
    altitude_m: f64,
    airspeed_mps: f64,
    repeat: bool,
) -> PyResult<PyPlan> {
    for (name, v) in [("length_m", length_m), ("width_m", width_m)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ParameterError::new_err(format!(
                "invalid argument `{name}` = {v}: a side length > 0 m"
            )));
        }
    }
    let half = 0.5 * length_m.hypot(width_m);
    // Corners must be finite and distinct from the centre in double precision.
    let resolved = |c: f64| {
        let far = c.abs() + half;
        far.is_finite() && far - c.abs() > 0.5 * half
    };
    if !(resolved(center.0) && resolved(center.1)) {
        return Err(ParameterError::new_err(format!(
            "invalid argument `center` = ({:e}, {:e}): a centre at which the corners are \
             finite and distinct in double precision",
            center.0, center.1
        )));
    }
    // The core builds the rectangle from waypoints: its errors are told with the
    // rectangle's keywords.
    let rename = |e: Error| -> PyErr {
        match e {
            Error::Argument {
                name,
                value,
                expected,
            } if name == "radius_m" => ParameterError::new_err(format!(
                "invalid argument `fillet_radius_m` = {value}: {expected}"
            )),
            Error::Argument { name, .. } if name == "points" => {
                let (side, v) = if length_m <= width_m {
                    ("length_m", length_m)
                } else {
                    ("width_m", width_m)
                };
                ParameterError::new_err(format!(
                    "invalid argument `{side}` = {v}: a side at least 1e-6 m long (the \
                     rectangle's corners coincide)"
                ))
            }
            other => BindError(other).into(),
        }
    };
    let p = Rectangle {
        center: Vector2::new(center.0, center.1),
        length_m,
        width_m,
        heading_rad,
        direction: direction(clockwise),
        fillet_radius_m,
        altitude_m,
        airspeed_mps,
        repeat,
    }
    .plan()
    .map_err(rename)?;
    Ok(PyPlan {
        inner: p,
        label: "rectangle".into(),
        ctor: Ctor::new("plan_rectangle", move |py| {
            crate::py_tuple!(py; length_m, width_m, heading_rad, clockwise, fillet_radius_m,
                center, altitude_m, airspeed_mps, repeat)
        }),
    })
}

/// Waypoints `(north, east)` flown as lines (bisector switching) or with fillets.
#[pyfunction]
#[pyo3(signature = (points, fillet_radius_m = None, altitude_m = 150.0, airspeed_mps = 25.0, repeat = false))]
pub fn plan_waypoints(
    points: Vec<(f64, f64)>,
    fillet_radius_m: Option<f64>,
    altitude_m: f64,
    airspeed_mps: f64,
    repeat: bool,
) -> BindResult<PyPlan> {
    let pts: Vec<Vector2<f64>> = points.iter().map(|p| Vector2::new(p.0, p.1)).collect();
    let mode = match fillet_radius_m {
        Some(r) => WaypointMode::Fillets { radius_m: r },
        None => WaypointMode::Lines,
    };
    let p = plans::waypoints(&pts, mode, altitude_m, airspeed_mps)?.repeating(repeat);
    p.validate()?;
    Ok(PyPlan {
        inner: p,
        label: "waypoints".into(),
        ctor: Ctor::new(
            "plan_waypoints",
            move |py| crate::py_tuple!(py; points, fillet_radius_m, altitude_m, airspeed_mps, repeat),
        ),
    })
}

/// Dubins path through `(north, east, course)` configurations with turn radius `radius_m`.
#[pyfunction]
#[pyo3(signature = (poses, radius_m = 120.0, altitude_m = 150.0, airspeed_mps = 25.0))]
pub fn plan_dubins(
    poses: Vec<(f64, f64, f64)>,
    radius_m: f64,
    altitude_m: f64,
    airspeed_mps: f64,
) -> BindResult<PyPlan> {
    Ok(PyPlan {
        inner: plans::dubins(&poses, radius_m, altitude_m, airspeed_mps)?,
        label: "dubins".into(),
        ctor: Ctor::new(
            "plan_dubins",
            move |py| crate::py_tuple!(py; poses, radius_m, altitude_m, airspeed_mps),
        ),
    })
}

fn leg_item<'py, T: FromPyObjectOwned<'py>>(
    d: &Bound<'py, PyDict>,
    i: usize,
    key: &str,
) -> PyResult<T> {
    d.get_item(key)?
        .ok_or_else(|| ParameterError::new_err(format!("legs[{i}]: missing key {key:?}")))?
        .extract::<T>()
        .map_err(|e| {
            let e: PyErr = e.into();
            ParameterError::new_err(format!("legs[{i}][{key:?}]: {e}"))
        })
}

/// A plan from legs (dicts: `kind` "line" with `start`, `end` `(north, east)`, or "orbit"
/// with `center`, `radius_m`, `clockwise`, `turns` (None for ever); all with
/// `altitude_m`, `airspeed_mps`, `seq`, `imaging`), joined by feasible transitions.
/// Returns `(plan, notes)`.
#[pyfunction]
#[pyo3(signature = (legs, fillet_radius_m = 120.0, min_turn_radius_m = 90.0))]
pub fn plan_legs(
    legs: Vec<Bound<'_, PyDict>>,
    fillet_radius_m: f64,
    min_turn_radius_m: f64,
) -> PyResult<(PyPlan, Vec<String>)> {
    use wingslevel::guidance::{Leg, LegGeometry, LegPlanOptions, legs_plan};
    let kept: Vec<Py<PyDict>> = legs.iter().map(|d| d.clone().unbind()).collect();
    let mut out = Vec::with_capacity(legs.len());
    for (i, d) in legs.iter().enumerate() {
        let kind: String = leg_item(d, i, "kind")?;
        let v2 = |p: (f64, f64)| Vector2::new(p.0, p.1);
        let geometry = match kind.as_str() {
            "line" => LegGeometry::Line {
                start: v2(leg_item(d, i, "start")?),
                end: v2(leg_item(d, i, "end")?),
            },
            "orbit" => LegGeometry::Orbit {
                center: v2(leg_item(d, i, "center")?),
                radius_m: leg_item(d, i, "radius_m")?,
                direction: direction(leg_item(d, i, "clockwise")?),
                turns: leg_item(d, i, "turns")?,
            },
            other => {
                return Err(ParameterError::new_err(format!(
                    "legs[{i}]['kind'] = {other:?}: expected \"line\" or \"orbit\""
                )));
            }
        };
        out.push(Leg {
            geometry,
            altitude_m: leg_item(d, i, "altitude_m")?,
            airspeed_mps: leg_item(d, i, "airspeed_mps")?,
            seq: leg_item(d, i, "seq")?,
            imaging: leg_item(d, i, "imaging")?,
        });
    }
    let lp = legs_plan(
        &out,
        &LegPlanOptions {
            fillet_radius_m,
            min_turn_radius_m,
        },
    )
    .map_err(BindError)?;
    Ok((
        PyPlan {
            inner: lp.plan,
            label: "legs".into(),
            ctor: Ctor::new("_plan_from_legs", move |py| {
                let legs = pyo3::types::PyList::new(py, kept.iter().map(|d| d.bind(py)))?;
                crate::py_tuple!(py; legs, fillet_radius_m, min_turn_radius_m)
            }),
        },
        lp.notes,
    ))
}

/// The plan of [`plan_legs`] without its notes: what an unpickled legs plan is rebuilt by.
#[pyfunction]
#[pyo3(signature = (legs, fillet_radius_m = 120.0, min_turn_radius_m = 90.0))]
pub fn _plan_from_legs(
    legs: Vec<Bound<'_, PyDict>>,
    fillet_radius_m: f64,
    min_turn_radius_m: f64,
) -> PyResult<PyPlan> {
    Ok(plan_legs(legs, fillet_radius_m, min_turn_radius_m)?.0)
}
