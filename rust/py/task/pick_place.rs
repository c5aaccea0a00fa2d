//! `PickPlace`: the task.

use crate::py::convert::{fill, float_array, real, triple, write_row};
use crate::py::error::err;
use crate::task::door::{DoorCursor, DoorPath};
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The door path of a task as geometry (the one geometry every planner, the cell check and the
/// Section 4.3 comparison run along): its segments A-B, B-C, C-E (Case 1), E-F, F-G or A-B, B-C,
/// C-F, F-G (Case 2) and its points by arc length. Build it with `PickPlace.path()`.
///
/// Examples:
///     >>> task = deltaph.PickPlace(pick=(-0.14, 0, -0.78), place=(0.14, 0, -0.775), clearance_z=-0.75,
///     ...                          transition=0.02, vertical_accel=15.0, horizontal_accel=30.0)
///     >>> path = task.path()
///     >>> path.segments, round(path.length, 5)
///     (['A-B', 'B-C', 'C-E', 'E-F', 'F-G'], 0.3394)
#[pyclass(name = "DoorPath", module = "deltaph", frozen)]
pub struct PyDoorPath {
    inner: DoorPath,
}

#[pymethods]
impl PyDoorPath {
    /// Total arc length (m).
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }
    /// The segment names in order.
    #[getter]
    fn segments(&self) -> Vec<&'static str> {
        self.inner.names().to_vec()
    }
    /// The arc length at the start of each segment and, last, the total length (m).
    #[getter]
    fn joints(&self) -> Vec<f64> {
        self.inner.joints().to_vec()
    }
    /// Whether each segment is a PH corner (else a straight line).
    #[getter]
    fn curved(&self) -> Vec<bool> {
        (0..self.inner.segment_count()).map(|k| self.inner.is_curved(k)).collect()
    }
    /// The path of ref. [4]'s PH-corner method (the Section 4.3 comparison): no vertical strokes,
    /// the first corner leaving `pick` vertically with legs `h1`, a straight top, the second
    /// corner arriving at `place` vertically with legs `h2` (pick z + h1 = place z + h2).
    #[staticmethod]
    fn corners(pick: &Bound<'_, PyAny>, place: &Bound<'_, PyAny>, h1: &Bound<'_, PyAny>, h2: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (a, g) = (Vector3::from(triple(pick, "pick")?), Vector3::from(triple(place, "place")?));
        Ok(PyDoorPath { inner: DoorPath::corners(&a, &g, real(h1, "h1")?, real(h2, "h2")?).map_err(err)? })
    }
    /// `(p, dp/ds, d²p/ds²)` at arc lengths `s` (N,), each (N, 3): the points, the unit tangents and
    /// the curvature vectors (m, 1, 1/m).
    #[allow(clippy::type_complexity)]
    fn states<'py>(
        &self,
        py: Python<'py>,
        s: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, numpy::PyArray2<f64>>, Bound<'py, numpy::PyArray2<f64>>, Bound<'py, numpy::PyArray2<f64>>)> {
        let s = float_array(s, "s")?;
        let sv = s.view();
        let door = &self.inner;
        let [p, d1, d2] = fill::<3, _>(py, sv.len(), |start, outs| {
            let mut cur = DoorCursor::default();
            for i in 0..outs[0].nrows() {
                let q = door.eval_no_d3(sv[start + i], &mut cur);
                write_row(&mut outs[0], i, &q.p);
                write_row(&mut outs[1], i, &q.d1);
                write_row(&mut outs[2], i, &q.d2);
            }
            Ok(())
        })?;
        Ok((p, d1, d2))
    }
    /// The points (N, 3) at arc lengths `s` (N,), clamped to the path (m).
    fn points<'py>(&self, py: Python<'py>, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let s = float_array(s, "s")?;
        let sv = s.view();
        let door = &self.inner;
        let [p] = fill::<1, _>(py, sv.len(), |start, outs| {
            let mut cur = DoorCursor::default();
            for i in 0..outs[0].nrows() {
                write_row(&mut outs[0], i, &door.eval_no_d3(sv[start + i], &mut cur).p);
            }
            Ok(())
        })?;
        Ok(p)
    }
    fn __repr__(&self) -> String {
        format!("DoorPath(case={}, segments={:?}, length={:.6})", self.inner.case().number(), self.inner.names(), self.inner.length())
    }
}

/// A pick-and-place task along the door path A-B-C-D-E-F-G (SI units); all arguments are keyword-only.
///
/// The path rises vertically from `pick`, turns over a quintic PH corner, crosses above the clearance
/// line at `clearance_z + transition`, and descends to `place` (Su et al. 2023, Fig. 3). Case 1 when
/// the horizontal distance w ≥ 2·transition, Case 2 otherwise.
///
/// Args:
///     pick: A, the platform centre at the pick point (m), (x, y, z).
///     place: G, the platform centre at the place point (m).
///     clearance_z: the clearance line HL (m), the top of the partitions; above pick and place.
///     transition: the PH corner legs m1 = k1 = m2 = k2 (m); the path's top is at clearance_z + transition.
///     vertical_accel: a1max = a6max, the peak acceleration of the vertical strokes (m/s²).
///     horizontal_accel: a3max = a4max, the peak acceleration of the top (m/s²; unused in Case 2).
///
/// Raises:
///     InvalidTaskError: a non-positive transition or acceleration, a clearance line not above pick
///         and place, or a stroke shorter than the corner leg (the message names the field and the fix).
///     InvalidInputError: NaN/inf or a length over 10 m.
///     TypeError: a positional argument, or a non-number where a number goes.
///
/// Examples:
///     >>> task = deltaph.PickPlace(pick=(-0.140, 0.0, -0.780), place=(0.140, 0.0, -0.775),
///     ...                          clearance_z=-0.750, transition=0.020,
///     ...                          vertical_accel=15.0, horizontal_accel=30.0)
///     >>> task.case, round(task.horizontal_distance, 3), round(task.j1, 3)
///     (1, 0.28, 0.03)
#[pyclass(name = "PickPlace", module = "deltaph", frozen)]
#[derive(Clone)]
pub struct PyPickPlace {
    pub inner: PickPlace,
}

#[pymethods]
impl PyPickPlace {
    #[new]
    #[pyo3(signature = (*, pick, place, clearance_z, transition, vertical_accel, horizontal_accel))]
    fn new(
        pick: &Bound<'_, PyAny>,
        place: &Bound<'_, PyAny>,
        clearance_z: &Bound<'_, PyAny>,
        transition: &Bound<'_, PyAny>,
        vertical_accel: &Bound<'_, PyAny>,
        horizontal_accel: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let inner = PickPlace::new(
            Vector3::from(triple(pick, "pick")?),
            Vector3::from(triple(place, "place")?),
            real(clearance_z, "clearance_z")?,
            real(transition, "transition")?,
            real(vertical_accel, "vertical_accel")?,
            real(horizontal_accel, "horizontal_accel")?,
        )
        .map_err(err)?;
        Ok(PyPickPlace { inner })
    }
    /// A, the pick point (m).
    #[getter]
    fn pick(&self) -> (f64, f64, f64) {
        let p = self.inner.pick;
        (p.x, p.y, p.z)
    }
    /// G, the place point (m).
    #[getter]
    fn place(&self) -> (f64, f64, f64) {
        let p = self.inner.place;
        (p.x, p.y, p.z)
    }
    /// The clearance line HL (m).
    #[getter]
    fn clearance_z(&self) -> f64 {
        self.inner.clearance_z
    }
    /// The PH corner legs m1 = k1 = m2 = k2 (m).
    #[getter]
    fn transition(&self) -> f64 {
        self.inner.transition
    }
    /// a1max = a6max (m/s²), the vertical strokes' peak acceleration.
    #[getter]
    fn vertical_accel(&self) -> f64 {
        self.inner.vertical_accel
    }
    /// a3max = a4max (m/s²), the top's peak acceleration.
    #[getter]
    fn horizontal_accel(&self) -> f64 {
        self.inner.horizontal_accel
    }
    /// w, the horizontal distance from pick to place (m).
    #[getter]
    fn horizontal_distance(&self) -> f64 {
        self.inner.horizontal_distance()
    }
    /// j1 = clearance_z − pick z (m).
    #[getter]
    fn j1(&self) -> f64 {
        self.inner.j1()
    }
    /// j2 = clearance_z − place z (m).
    #[getter]
    fn j2(&self) -> f64 {
        self.inner.j2()
    }
    /// 1 when w ≥ 2·transition, else 2.
    #[getter]
    fn case(&self) -> u8 {
        self.inner.case().number()
    }
    /// The door path of the task: the geometry alone, no timing.
    fn path(&self) -> PyResult<PyDoorPath> {
        Ok(PyDoorPath { inner: DoorPath::new(&self.inner).map_err(err)? })
    }
    /// The task's fields as keyword arguments of the constructor.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("pick", self.pick())?;
        d.set_item("place", self.place())?;
        d.set_item("clearance_z", self.inner.clearance_z)?;
        d.set_item("transition", self.inner.transition)?;
        d.set_item("vertical_accel", self.inner.vertical_accel)?;
        d.set_item("horizontal_accel", self.inner.horizontal_accel)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let (a, g) = (self.inner.pick, self.inner.place);
        format!(
            "PickPlace(pick=({}, {}, {}), place=({}, {}, {}), clearance_z={}, transition={}, vertical_accel={}, horizontal_accel={})",
            a.x,
            a.y,
            a.z,
            g.x,
            g.y,
            g.z,
            self.inner.clearance_z,
            self.inner.transition,
            self.inner.vertical_accel,
            self.inner.horizontal_accel
        )
    }
}

/// A `PickPlace` argument named `what`.
pub(crate) fn task_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<PickPlace> {
    match obj.cast::<PyPickPlace>() {
        Ok(t) => Ok(t.get().inner),
        Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!("{what} must be a deltaph.PickPlace, got {}", obj.repr()?))),
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDoorPath>()?;
    m.add_class::<PyPickPlace>()
}
