//! Bindings of [`crate::task::conveyor`]: `Conveyor` (a belt) and `Part` (a part, or a place such
//! as a tray slot, on a belt or standing still).

use crate::py::convert::{real_or, triple, type_name};
use crate::py::error::err;
use crate::task::conveyor::{Conveyor, Part};
use nalgebra::Vector3;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

fn tuple3(v: &Vector3<f64>) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

/// A conveyor belt: everything on it moves at `speed` (m/s, ≥ 0, at most 5) along the horizontal
/// unit `direction` (normalised here; z must be 0). A speed above 5 m/s is refused as a likely
/// mm/s slip.
///
/// Raises:
///     InvalidInputError: a zero or non-horizontal direction, a negative, non-finite or too fast speed.
///
/// Examples:
///     >>> belt = deltaph.Conveyor(direction=(2.0, 0.0, 0.0), speed=0.3)
///     >>> belt.direction, belt.velocity
///     ((1.0, 0.0, 0.0), (0.3, 0.0, 0.0))
#[pyclass(name = "Conveyor", module = "deltaph", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyConveyor {
    pub(crate) inner: Conveyor,
}

#[pymethods]
impl PyConveyor {
    #[new]
    #[pyo3(signature = (direction, speed))]
    fn new(direction: &Bound<'_, PyAny>, speed: &Bound<'_, PyAny>) -> PyResult<Self> {
        let d = Vector3::from(triple(direction, "direction")?);
        let speed = crate::py::convert::real(speed, "speed")?;
        Ok(PyConveyor { inner: Conveyor::new(d, speed).map_err(err)? })
    }
    /// The unit direction of travel.
    #[getter]
    fn direction(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.direction())
    }
    /// The speed (m/s).
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed()
    }
    /// The velocity of everything on the belt (m/s).
    #[getter]
    fn velocity(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.velocity())
    }
    /// Pickle support (e.g. for Dask workers): the constructor and its arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, pyo3::types::PyType>, ((f64, f64, f64), f64)) {
        let c = slf.get().inner;
        (slf.get_type(), (tuple3(&c.direction()), c.speed()))
    }
    fn __repr__(&self) -> String {
        let d = self.inner.direction();
        format!("Conveyor(direction=({}, {}, {}), speed={})", d.x, d.y, d.z, self.inner.speed())
    }
}

/// A part (or a place, such as a tray slot) seen at `position` (m, the robot's base frame) at
/// `time` (s, the cell's clock), moving with `conveyor` (None: it stands still).
///
/// Raises:
///     InvalidInputError: a non-finite position or time, a coordinate that looks like millimetres.
///
/// Examples:
///     >>> belt = deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=0.3)
///     >>> part = deltaph.Part(position=(-0.3, 0.02, -0.8), time=1.0, conveyor=belt)
///     >>> [round(x, 6) for x in part.at(2.0)]
///     [0.0, 0.02, -0.8]
#[pyclass(name = "Part", module = "deltaph", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyPart {
    pub(crate) inner: Part,
}

#[pymethods]
impl PyPart {
    #[new]
    #[pyo3(signature = (position, time=None, conveyor=None))]
    #[pyo3(text_signature = "(position, time=0.0, conveyor=None)")]
    fn new(position: &Bound<'_, PyAny>, time: Option<&Bound<'_, PyAny>>, conveyor: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let p = Vector3::from(triple(position, "position")?);
        let t = real_or(time, "time", 0.0)?;
        let belt = match conveyor.filter(|c| !c.is_none()) {
            Some(c) => conveyor_arg(c, "conveyor")?,
            None => Conveyor::stopped(),
        };
        Ok(PyPart { inner: Part::new(p, t, belt).map_err(err)? })
    }
    /// Where it was seen (m).
    #[getter]
    fn position(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.position)
    }
    /// When (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }
    /// Its belt (None when it stands still).
    #[getter]
    fn conveyor(&self) -> Option<PyConveyor> {
        (!self.inner.is_fixed()).then_some(PyConveyor { inner: self.inner.conveyor })
    }
    /// Its velocity (m/s).
    #[getter]
    fn velocity(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.velocity())
    }
    /// Where it is at time `t` (s, the cell's clock).
    fn at(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
        let t = crate::py::convert::real(t, "t")?;
        Ok(tuple3(&self.inner.at(t)))
    }
    /// Pickle support: the constructor and its arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, pyo3::types::PyType>, ((f64, f64, f64), f64, Option<PyConveyor>)) {
        let p = slf.get();
        (slf.get_type(), (tuple3(&p.inner.position), p.inner.time, p.conveyor()))
    }
    fn __repr__(&self) -> String {
        let p = self.inner.position;
        let belt = if self.inner.is_fixed() {
            "None".to_string()
        } else {
            let d = self.inner.conveyor.direction();
            format!("Conveyor(direction=({}, {}, {}), speed={})", d.x, d.y, d.z, self.inner.conveyor.speed())
        };
        format!("Part(position=({}, {}, {}), time={}, conveyor={belt})", p.x, p.y, p.z, self.inner.time)
    }
}

/// A `Conveyor` argument named `what`.
pub(crate) fn conveyor_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Conveyor> {
    match obj.cast::<PyConveyor>() {
        Ok(c) => Ok(c.get().inner),
        Err(_) => Err(PyTypeError::new_err(format!("{what} must be a deltaph.Conveyor, got {}", type_name(obj)))),
    }
}

/// A `Part` argument named `what`, or (when `points` is true) a point (x, y, z) that stands still.
pub(crate) fn part_arg(obj: &Bound<'_, PyAny>, what: &str, points: bool) -> PyResult<Part> {
    if let Ok(p) = obj.cast::<PyPart>() {
        return Ok(p.get().inner);
    }
    if points && !obj.is_none() {
        // A point: its own messages name the argument (three numbers, finite, in metres).
        return Part::fixed(Vector3::from(triple(obj, what)?)).map_err(|e| err(e.context(format_args!("{what}"))));
    }
    Err(PyTypeError::new_err(format!("{what} must be a deltaph.Part, got {}", type_name(obj))))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyConveyor>()?;
    m.add_class::<PyPart>()
}
