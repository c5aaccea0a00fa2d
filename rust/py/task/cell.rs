//! Python bindings of the cell (`deltaph.Box`, `deltaph.Cell`, clearance reports,
//! `deltaph.CollisionError`). See `crate::task::cell` for the geometry.

use crate::py::convert::{float_array, points, real, real_or, short_repr, triple, try_collect, type_name, Points};
use crate::py::error::{err, invalid};
use crate::py::task::pick_place::PyPickPlace;
use crate::task::cell::{Aabb, Cell, ClearanceLine, ClearanceReport, PartitionClearance};
use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

fn rows(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Vector3<f64>>> {
    match points(obj, what)? {
        Points::One(p) => Ok(vec![p]),
        Points::Many(r) => {
            let v = r.view();
            Ok((0..v.nrows()).map(|k| Vector3::new(v[[k, 0]], v[[k, 1]], v[[k, 2]])).collect())
        }
    }
}

fn tuple3(v: &Vector3<f64>) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

/// A `Box` argument named `what`.
fn box_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Aabb> {
    match obj.cast::<PyBox>() {
        Ok(b) => Ok(b.get().inner),
        Err(_) => {
            Err(PyTypeError::new_err(format!("{what} must be a deltaph.Box(min=..., max=...), got {} {}", type_name(obj), short_repr(obj))))
        }
    }
}

/// A point argument named `what`, finite.
fn point(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let p = Vector3::from(triple(obj, what)?);
    if !p.iter().all(|x| x.is_finite()) {
        return Err(invalid(format!("{what} must be three finite numbers (m), got {p:?}")));
    }
    Ok(p)
}

/// An axis-aligned box [min, max] in metres (a partition, or the carried part in the tool frame).
///
/// Args:
///     min: the lower corner (m), keyword-only.
///     max: the upper corner (m), keyword-only; max ≥ min on every axis (a zero extent is allowed).
///
/// Raises:
///     InvalidInputError: a non-finite corner, or min > max on an axis (the message names the axis).
///
/// Examples:
///     >>> wall = deltaph.Box(min=(-0.1391, -0.1, -0.78), max=(-0.1381, 0.1, -0.74))
///     >>> [round(x, 4) for x in wall.size]
///     [0.001, 0.2, 0.04]
#[pyclass(name = "Box", module = "deltaph", frozen)]
#[derive(Clone)]
pub struct PyBox {
    pub inner: Aabb,
}

#[pymethods]
impl PyBox {
    #[new]
    #[pyo3(signature = (*, min, max))]
    fn new(min: &Bound<'_, PyAny>, max: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (min, max) = (triple(min, "min")?, triple(max, "max")?);
        Ok(PyBox { inner: Aabb::new(Vector3::from(min), Vector3::from(max)).map_err(err)? })
    }
    /// Lower corner (m).
    #[getter]
    fn min(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.min())
    }
    /// Upper corner (m).
    #[getter]
    fn max(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.max())
    }
    /// Edge lengths max − min (m).
    #[getter]
    fn size(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.size())
    }
    /// The signed distance to `other` (m): the gap, or minus the penetration depth.
    fn signed_distance(&self, other: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.inner.signed_distance(&box_arg(other, "other")?))
    }
    /// The box moved by `d` (m).
    fn translated(&self, d: &Bound<'_, PyAny>) -> PyResult<PyBox> {
        let d = Vector3::from(triple(d, "d")?);
        if !d.iter().all(|x| x.is_finite()) {
            return Err(invalid(format!("d must be finite, got {d:?}")));
        }
        Ok(PyBox { inner: self.inner.translated(&d) })
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<PyRef<'_, PyBox>>().is_ok_and(|o| o.inner == self.inner)
    }
    fn __repr__(&self) -> String {
        let (a, b) = (self.inner.min(), self.inner.max());
        format!("Box(min=({}, {}, {}), max=({}, {}, {}))", a.x, a.y, a.z, b.x, b.y, b.z)
    }
}

/// The clearance line of a move and what sets it (see `Cell.clearance_line`).
#[pyclass(name = "ClearanceLine", module = "deltaph", frozen, get_all)]
pub struct PyClearanceLine {
    /// HL for the platform centre (m), what `PickPlace.clearance_z` takes.
    clearance_z: f64,
    /// Index of the partition whose top sets it, or None (then max(pick z, place z) + max(margin, 1 mm)).
    set_by: Option<usize>,
    /// Indices of every partition the part's swept footprint crosses.
    crossed: Vec<usize>,
    /// The carried part's lowest point relative to the platform centre, tool_offset z + part min z (m).
    part_bottom: f64,
    /// The cell's margin (m).
    margin: f64,
}

impl From<ClearanceLine> for PyClearanceLine {
    fn from(l: ClearanceLine) -> Self {
        PyClearanceLine { clearance_z: l.clearance_z, set_by: l.set_by, crossed: l.crossed, part_bottom: l.part_bottom, margin: l.margin }
    }
}

#[pymethods]
impl PyClearanceLine {
    fn __repr__(&self) -> String {
        format!(
            "ClearanceLine(clearance_z={}, set_by={}, crossed={:?}, part_bottom={}, margin={})",
            self.clearance_z,
            self.set_by.map_or("None".to_string(), |k| k.to_string()),
            self.crossed,
            self.part_bottom,
            self.margin
        )
    }
}

/// The closest approach of the carried part to one partition.
#[pyclass(name = "PartitionClearance", module = "deltaph", frozen, get_all)]
#[derive(Clone)]
pub struct PyPartitionClearance {
    /// Index of the partition in the cell.
    partition: usize,
    /// Minimum signed distance along the sampled path, exact between samples for the chords (m;
    /// negative = penetration depth).
    distance: f64,
    /// Lower bound for the true path: chord distance minus the chord error, minimised (m).
    lower_bound: f64,
    /// When the minimum is reached (s).
    time: f64,
    /// The platform position there (m).
    point: (f64, f64, f64),
}

impl From<&PartitionClearance> for PyPartitionClearance {
    fn from(c: &PartitionClearance) -> Self {
        PyPartitionClearance {
            partition: c.partition,
            distance: c.distance,
            lower_bound: c.lower_bound,
            time: c.time,
            point: tuple3(&c.position),
        }
    }
}

#[pymethods]
impl PyPartitionClearance {
    fn __repr__(&self) -> String {
        format!(
            "PartitionClearance(partition={}, distance={}, lower_bound={}, time={}, point=({}, {}, {}))",
            self.partition, self.distance, self.lower_bound, self.time, self.point.0, self.point.1, self.point.2
        )
    }
}

/// Clearance of the carried part to every partition over a motion (see `Cell.clearance`).
#[pyclass(name = "ClearanceReport", module = "deltaph", frozen)]
pub struct PyClearanceReport {
    inner: ClearanceReport,
}

#[pymethods]
impl PyClearanceReport {
    /// One entry per partition, in the cell's order.
    #[getter]
    fn partitions(&self) -> Vec<PyPartitionClearance> {
        self.inner.partitions.iter().map(PyPartitionClearance::from).collect()
    }
    /// The smallest distance over all partitions (m; inf without partitions).
    #[getter]
    fn min_distance(&self) -> f64 {
        self.inner.min_distance()
    }
    /// The partition with the smallest distance, or None.
    #[getter]
    fn closest(&self) -> Option<PyPartitionClearance> {
        self.inner.closest().map(PyPartitionClearance::from)
    }
    /// The worst partition whose lower bound is below the margin, or None.
    #[getter]
    fn violation(&self) -> Option<PyPartitionClearance> {
        self.inner.violation().map(PyPartitionClearance::from)
    }
    /// True when every partition is cleared by the margin, chord error included.
    #[getter]
    fn is_clear(&self) -> bool {
        self.inner.is_clear()
    }
    /// The largest chord error of any sample interval (m): h²/8 · max |a| at its ends.
    #[getter]
    fn chord_error(&self) -> f64 {
        self.inner.chord_error
    }
    /// True when `lower_bound` is a bound for the true motion between the samples (a
    /// `deltaph.Trajectory`), False when the chord error is estimated from sampled accelerations.
    #[getter]
    fn guaranteed(&self) -> bool {
        self.inner.guaranteed
    }
    /// The margin asked for (m).
    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }
    fn __repr__(&self) -> String {
        format!(
            "ClearanceReport(min_distance={}, is_clear={}, chord_error={:.3e}, partitions={})",
            self.inner.min_distance(),
            if self.inner.is_clear() { "True" } else { "False" },
            self.inner.chord_error,
            self.inner.partitions.len()
        )
    }
}

/// The robot cell: partitions, the carried part (a Box in the tool frame, or None for the TCP
/// alone), the TCP offset from the platform centre, and the margin every check asks for (m).
/// Positions everywhere are the platform centre's; the platform does not rotate.
///
/// Args:
///     partitions: the obstacles between pick and place, a list of `Box` (base frame, m).
///     part: the carried part in the tool frame (m), keyword-only; None for the TCP alone.
///     tool_offset: the TCP relative to the platform centre (m), keyword-only.
///     margin: the clearance every check asks for (m), keyword-only, ≥ 0.
///
/// Raises:
///     InvalidInputError: a non-finite offset or a negative margin.
///     CollisionError: from `check`, when the part comes closer to a partition than the margin.
///
/// Examples:
///     >>> wall = deltaph.Box(min=(-0.01, -0.1, -0.78), max=(0.01, 0.1, -0.74))
///     >>> cell = deltaph.Cell([wall], margin=0.002)
///     >>> task = cell.task((-0.14, 0.0, -0.78), (0.14, 0.0, -0.78), transition=0.02,
///     ...                  vertical_accel=15.0, horizontal_accel=30.0)
///     >>> round(task.clearance_z, 3)
///     -0.738
///     >>> cell.check(deltaph.plan(task)).is_clear
///     True
#[pyclass(name = "Cell", module = "deltaph", frozen)]
pub struct PyCell {
    inner: Cell,
    part: Option<Aabb>,
}

impl PyCell {
    /// Samples `motion` (anything with `duration` and `sample(times) -> (p, v, a)`) at `rate_hz`,
    /// from 0 to its duration (included), and reports the clearance.
    fn report(&self, py: Python<'_>, motion: &Bound<'_, PyAny>, rate_hz: Option<&Bound<'_, PyAny>>) -> PyResult<ClearanceReport> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        crate::motion::check_rate(rate_hz).map_err(err)?;
        if let Ok(traj) = motion.cast::<crate::py::motion::PyTrajectory>() {
            // A deltaph motion: the bound that holds between the samples.
            let (cell, m) = (&self.inner, &traj.get().inner);
            return py.detach(|| cell.clearance_of(m, rate_hz)).map_err(err);
        }
        let duration: f64 = motion
            .getattr("duration")
            .and_then(|d| d.extract())
            .map_err(|_| invalid("the motion must have a float attribute `duration` (s)"))?;
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(invalid(format!("the motion's duration must be finite and >= 0, got {duration}")));
        }
        // The one cap on a pass over a motion (crate::motion::MAX_TICKS), stated in its message.
        crate::motion::tick_count(duration, rate_hz).map_err(err)?;
        let ticks = (duration * rate_hz).floor() as usize;
        let mut ts: Vec<f64> =
            try_collect(ticks + 2, (0..=ticks).map(|k| k as f64 / rate_hz), || format!("{} sample times", ticks + 1), "lower rate_hz")?;
        if ts.last().is_some_and(|&t| t < duration) {
            ts.push(duration);
        }
        let sampled = motion.call_method1("sample", (PyArray1::from_slice(py, &ts),))?;
        let (p, _v, a): (Bound<'_, PyAny>, Bound<'_, PyAny>, Bound<'_, PyAny>) =
            sampled.extract().map_err(|_| invalid("the motion's sample(times) must return a tuple (p, v, a) of (N, 3) arrays"))?;
        let np = py.import("numpy")?;
        let ps = rows(&np.call_method1("ascontiguousarray", (p, "float64"))?, "sampled positions")?;
        let acc = rows(&np.call_method1("ascontiguousarray", (a, "float64"))?, "sampled accelerations")?;
        if ps.len() != ts.len() {
            return Err(invalid(format!("sample(times) returned {} positions for {} times", ps.len(), ts.len())));
        }
        let cell = &self.inner;
        py.detach(|| cell.clearance_with_accel(&ps, &acc, &ts)).map_err(err)
    }
}

#[pymethods]
impl PyCell {
    #[new]
    #[pyo3(signature = (partitions=None, *, part=None, tool_offset=None, margin=None))]
    #[pyo3(text_signature = "(partitions=None, *, part=None, tool_offset=..., margin=0.0)")]
    fn new(
        partitions: Option<&Bound<'_, PyAny>>,
        part: Option<&Bound<'_, PyAny>>,
        tool_offset: Option<&Bound<'_, PyAny>>,
        margin: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut boxes: Vec<Aabb> = Vec::new();
        if let Some(ps) = partitions.filter(|p| !p.is_none()) {
            let it = ps
                .try_iter()
                .ok()
                .filter(|_| !ps.is_instance_of::<pyo3::types::PyString>())
                .ok_or_else(|| PyTypeError::new_err(format!("partitions must be a list of deltaph.Box, got {}", type_name(ps))))?;
            for (i, b) in it.enumerate() {
                boxes.push(box_arg(&b?, &format!("partitions[{i}]"))?);
            }
        }
        let part = part.filter(|p| !p.is_none()).map(|p| box_arg(p, "part")).transpose()?;
        let tool = match tool_offset.filter(|t| !t.is_none()) {
            Some(t) => Vector3::from(triple(t, "tool_offset")?),
            None => Vector3::zeros(),
        };
        let margin = real_or(margin, "margin", 0.0)?;
        let inner = Cell::new(boxes, part, tool, margin).map_err(err)?;
        Ok(PyCell { inner, part })
    }
    /// The partitions, axis-aligned boxes in the base frame (m).
    #[getter]
    fn partitions(&self) -> Vec<PyBox> {
        self.inner.partitions().iter().map(|b| PyBox { inner: *b }).collect()
    }
    /// The carried part in the tool frame, or None.
    #[getter]
    fn part(&self) -> Option<PyBox> {
        self.part.map(|b| PyBox { inner: b })
    }
    /// TCP relative to the platform centre (m).
    #[getter]
    fn tool_offset(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.tool_offset())
    }
    /// The clearance asked for between the part and every partition (m).
    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin()
    }
    /// The carried part's box with the platform centre at `p` (m).
    fn part_at(&self, p: &Bound<'_, PyAny>) -> PyResult<PyBox> {
        Ok(PyBox { inner: self.inner.part_at(&point(p, "p")?) })
    }
    /// The clearance line a door move from `pick` to `place` needs: the highest top the part's
    /// swept footprint crosses, plus the part's depth below the platform and the margin. Raises
    /// CollisionError when a vertical stroke hits a partition beside the pick or place point (a
    /// surface the part rests on is not a partition: with a margin it would be reported).
    fn clearance_line(&self, pick: &Bound<'_, PyAny>, place: &Bound<'_, PyAny>) -> PyResult<PyClearanceLine> {
        let (pick, place) = (Vector3::from(triple(pick, "pick")?), Vector3::from(triple(place, "place")?));
        Ok(self.inner.clearance_line(&pick, &place).map_err(err)?.into())
    }
    /// The door-path task with the clearance_z this cell needs (see `clearance_line`).
    #[pyo3(signature = (pick, place, *, transition, vertical_accel, horizontal_accel))]
    fn task(
        &self,
        pick: &Bound<'_, PyAny>,
        place: &Bound<'_, PyAny>,
        transition: &Bound<'_, PyAny>,
        vertical_accel: &Bound<'_, PyAny>,
        horizontal_accel: &Bound<'_, PyAny>,
    ) -> PyResult<PyPickPlace> {
        let (pick, place) = (Vector3::from(triple(pick, "pick")?), Vector3::from(triple(place, "place")?));
        let (tr, va, ha) =
            (real(transition, "transition")?, real(vertical_accel, "vertical_accel")?, real(horizontal_accel, "horizontal_accel")?);
        let inner = self.inner.task(&pick, &place, tr, va, ha).map_err(err)?;
        Ok(PyPickPlace { inner })
    }
    /// Clearance of the carried part to every partition along `motion`, sampled at `rate_hz`, exact
    /// for the chords between samples. For a `deltaph.Trajectory` every piece is sampled on its own
    /// (at least 16 times) and the chord error is bounded by the exact peak acceleration of the
    /// piece, so `lower_bound` holds for the true motion between samples (`guaranteed`). Any other
    /// object with `duration` and `sample(times) -> (p, v, a)` is sampled at `rate_hz` from 0 to its
    /// duration and the chord error estimated from the sampled accelerations (`guaranteed` False).
    #[pyo3(signature = (motion, rate_hz=None))]
    #[pyo3(text_signature = "($self, motion, rate_hz=1000.0)")]
    fn clearance(&self, py: Python<'_>, motion: &Bound<'_, PyAny>, rate_hz: Option<&Bound<'_, PyAny>>) -> PyResult<PyClearanceReport> {
        Ok(PyClearanceReport { inner: self.report(py, motion, rate_hz)? })
    }
    /// Like `clearance` but raises CollisionError (naming the partition, the time and the depth)
    /// unless every partition is cleared by the margin; returns the report otherwise.
    #[pyo3(signature = (motion, rate_hz=None))]
    #[pyo3(text_signature = "($self, motion, rate_hz=1000.0)")]
    fn check(&self, py: Python<'_>, motion: &Bound<'_, PyAny>, rate_hz: Option<&Bound<'_, PyAny>>) -> PyResult<PyClearanceReport> {
        let r = self.report(py, motion, rate_hz)?;
        Ok(PyClearanceReport { inner: self.inner.verdict(r).map_err(err)? })
    }
    /// The clearance of given samples: `times` (N,), `positions` (N, 3) platform positions and,
    /// optionally, `accelerations` (N, 3) for the chord-error bound (else divided differences).
    #[pyo3(signature = (times, positions, accelerations=None))]
    fn clearance_of_samples(
        &self,
        py: Python<'_>,
        times: &Bound<'_, PyAny>,
        positions: &Bound<'_, PyAny>,
        accelerations: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClearanceReport> {
        let times = float_array(times, "times")?.view().to_vec();
        let ps = rows(positions, "positions")?;
        let cell = &self.inner;
        let r = match accelerations.filter(|a| !a.is_none()) {
            Some(a) => {
                let acc = rows(a, "accelerations")?;
                py.detach(|| cell.clearance_with_accel(&ps, &acc, &times))
            }
            None => py.detach(|| cell.clearance(&ps, &times)),
        };
        Ok(PyClearanceReport { inner: r.map_err(err)? })
    }
    fn __repr__(&self) -> String {
        let o = self.inner.tool_offset();
        format!(
            "Cell(partitions={}, part={}, tool_offset=({}, {}, {}), margin={})",
            self.inner.partitions().len(),
            self.part.map_or("None".to_string(), |b| PyBox { inner: b }.__repr__()),
            o.x,
            o.y,
            o.z,
            self.inner.margin()
        )
    }
}

/// A `Cell` argument named `what`: its partitions and tool.
pub(crate) fn cell_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Cell> {
    match obj.cast::<PyCell>() {
        Ok(c) => Ok(c.get().inner.clone()),
        Err(_) => Err(PyTypeError::new_err(format!("{what} must be a deltaph.Cell, got {}", type_name(obj)))),
    }
}

/// Adds the cell's classes to the module.
pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBox>()?;
    m.add_class::<PyCell>()?;
    m.add_class::<PyClearanceLine>()?;
    m.add_class::<PyPartitionClearance>()?;
    m.add_class::<PyClearanceReport>()?;
    Ok(())
}
