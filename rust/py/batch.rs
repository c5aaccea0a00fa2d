//! `plan_batch` and `BatchResult`: many tasks planned in Rust on every core with the GIL released
//! ([`crate::batch`]), the results handed out as numpy arrays (no Python object per task).

use super::convert::{float_array, points, real, real_or, Points};
use super::error::{err, invalid};
use super::limits::limits_args;
use super::robot::robot_arg;
use crate::batch::{plan_batch as core_plan_batch, BatchPlanner, BatchTasks, Broadcast, Evaluation, ReasonCode};
use crate::limits::Quantity;
use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyString;

/// A per-task parameter as given: one number or one per task.
enum Param {
    Scalar(f64),
    PerTask(Vec<f64>),
}

impl Param {
    fn arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Param> {
        if obj.cast::<PyUntypedArray>().map(|a| a.ndim() == 0).unwrap_or(false) {
            return Ok(Param::Scalar(obj.extract::<f64>()?));
        }
        if obj.cast::<PyUntypedArray>().is_ok() || (obj.hasattr("__len__")? && !obj.is_instance_of::<PyString>()) {
            return Ok(Param::PerTask(float_array(obj, what)?.view().to_vec()));
        }
        Ok(Param::Scalar(real(obj, what)?))
    }
    fn broadcast(&self) -> Broadcast<'_> {
        match self {
            Param::Scalar(x) => Broadcast::Scalar(*x),
            Param::PerTask(v) => Broadcast::PerTask(v),
        }
    }
}

/// (N, 3) points named `what` as rows.
fn rows(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f64; 3]>> {
    match points(obj, what)? {
        Points::One(p) => Ok(vec![[p.x, p.y, p.z]]),
        Points::Many(a) => Ok(a.view().rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect()),
    }
}

/// The results of `plan_batch`, one entry per task, as numpy arrays: `duration` (s; NaN when not
/// feasible), `picks_per_minute` (60 / (2·duration); NaN when not feasible), `p1`, `feasible`
/// (bool), `used` (the binding limit's used fraction, NaN when no limits were evaluated),
/// `quantity` (int8 index into `quantity_names`, −1 for none), `joint` (int8, 1-3, 0 for none),
/// `reason_code` (int8 index into `reason_names`, 0 = "ok") and `reason` (the messages, "" when
/// feasible).
#[pyclass(name = "BatchResult", module = "deltaph", frozen)]
pub struct PyBatchResult {
    duration: Py<PyArray1<f64>>,
    picks_per_minute: Py<PyArray1<f64>>,
    p1: Py<PyArray1<f64>>,
    feasible: Py<PyArray1<bool>>,
    used: Py<PyArray1<f64>>,
    quantity: Py<PyArray1<i8>>,
    joint: Py<PyArray1<i8>>,
    reason_code: Py<PyArray1<i8>>,
    messages: Vec<String>,
}

#[pymethods]
impl PyBatchResult {
    /// Move duration T_all (s), NaN when not feasible.
    #[getter]
    fn duration(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.duration.clone_ref(py)
    }
    /// Picks per minute of a there-and-back cycle, no dwell; NaN when not feasible.
    #[getter]
    fn picks_per_minute(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.picks_per_minute.clone_ref(py)
    }
    /// The p1 planned (paper: the given one; optimize: the optimum, NaN when infeasible).
    #[getter]
    fn p1(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.p1.clone_ref(py)
    }
    /// Whether each task was planned (reachable and within the limits, as asked).
    #[getter]
    fn feasible(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.feasible.clone_ref(py)
    }
    /// The binding (most-used) limit's used fraction; NaN when no limits were evaluated.
    #[getter]
    fn used(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.used.clone_ref(py)
    }
    /// The binding limit's quantity: an index into `quantity_names`, −1 for none.
    #[getter]
    fn quantity(&self, py: Python<'_>) -> Py<PyArray1<i8>> {
        self.quantity.clone_ref(py)
    }
    /// The binding limit's joint, 1-3 (0 for none).
    #[getter]
    fn joint(&self, py: Python<'_>) -> Py<PyArray1<i8>> {
        self.joint.clone_ref(py)
    }
    /// Why each task is not feasible: an index into `reason_names` (0 = "ok").
    #[getter]
    fn reason_code(&self, py: Python<'_>) -> Py<PyArray1<i8>> {
        self.reason_code.clone_ref(py)
    }
    /// The reason messages, "" for a feasible task.
    #[getter]
    fn reason(&self) -> Vec<String> {
        self.messages.clone()
    }
    /// The names of the quantity codes ("position", "velocity", …).
    #[getter]
    fn quantity_names(&self) -> Vec<&'static str> {
        Quantity::ALL.iter().map(|q| q.name()).collect()
    }
    /// The names of the reason codes ("ok", "invalid_task", "unreachable", …).
    #[getter]
    fn reason_names(&self) -> Vec<&'static str> {
        ReasonCode::ALL.iter().map(|r| r.name()).collect()
    }
    fn __len__(&self) -> usize {
        self.messages.len()
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        let ok = self.feasible.bind(py).readonly().as_array().iter().filter(|f| **f).count();
        format!("BatchResult(tasks={}, feasible={ok})", self.messages.len())
    }
}

/// Plans every task (picks[i] → places[i], each parameter one number or one per task) with
/// `method` ("paper" at `p1`, "optimize": the largest feasible p1 within `bounds` as
/// `optimize_p1(method="bracket")`, "time-optimal": the time-optimal planner under `limits`) in Rust on every core (or
/// `threads`), GIL released. A task's failure is its result, never the call's.
#[pyfunction]
#[pyo3(signature = (robot, picks, places, clearance_z, transition, vertical_accel, horizontal_accel, *, method="paper", p1=None, limits=None, dynamics=None, bounds=(0.05, 2.0), rate_hz=None, check_reachable=true, threads=None, tcp=None))]
#[allow(clippy::too_many_arguments)]
fn plan_batch(
    py: Python<'_>,
    robot: Option<&Bound<'_, PyAny>>,
    picks: &Bound<'_, PyAny>,
    places: &Bound<'_, PyAny>,
    clearance_z: &Bound<'_, PyAny>,
    transition: &Bound<'_, PyAny>,
    vertical_accel: &Bound<'_, PyAny>,
    horizontal_accel: &Bound<'_, PyAny>,
    method: &str,
    p1: Option<&Bound<'_, PyAny>>,
    limits: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    bounds: (f64, f64),
    rate_hz: Option<&Bound<'_, PyAny>>,
    check_reachable: bool,
    threads: Option<usize>,
    tcp: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyBatchResult> {
    let robot = robot.filter(|r| !r.is_none()).map(|r| robot_arg(r, "robot")).transpose()?;
    let limits = limits.filter(|l| !l.is_none()).map(|l| limits_args(l, tcp, dynamics)).transpose()?;
    let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
    let (picks, places) = (rows(picks, "picks")?, rows(places, "places")?);
    let cz = Param::arg(clearance_z, "clearance_z")?;
    let tr = Param::arg(transition, "transition")?;
    let va = Param::arg(vertical_accel, "vertical_accel")?;
    let ha = Param::arg(horizontal_accel, "horizontal_accel")?;
    let p1 = match p1.filter(|p| !p.is_none()) {
        Some(p) => Param::arg(p, "p1")?,
        None => Param::Scalar(0.5),
    };
    let planner = match method {
        "paper" => BatchPlanner::Paper { p1: p1.broadcast() },
        "optimize" => BatchPlanner::OptimizeP1 { bounds },
        "time-optimal" => BatchPlanner::TimeOptimal {},
        other => return Err(invalid(format!("method must be \"paper\", \"optimize\" or \"time-optimal\", got {other:?}"))),
    };
    let tasks = BatchTasks {
        picks: &picks,
        places: &places,
        clearance_z: cz.broadcast(),
        transition: tr.broadcast(),
        vertical_accel: va.broadcast(),
        horizontal_accel: ha.broadcast(),
    };
    let eval = Evaluation { robot: robot.as_ref(), check_reachable: check_reachable && robot.is_some(), limits: limits.as_ref(), rate_hz };
    let run = || core_plan_batch(&tasks, &planner, &eval);
    let res = match threads {
        None => py.detach(run),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t.max(1))
                .build()
                .map_err(|e| invalid(format!("threads = {t}: cannot start the thread pool: {e}")))?;
            py.detach(|| pool.install(run))
        }
    }
    .map_err(err)?;
    let n = res.len();
    let (mut duration, mut ppm, mut p1s, mut feasible, mut used) =
        (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut quantity, mut joint, mut code, mut messages) =
        (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for t in res.tasks {
        duration.push(t.duration);
        ppm.push(t.picks_per_minute);
        p1s.push(t.p1);
        feasible.push(t.feasible);
        used.push(t.used());
        quantity.push(t.binding.map(|m| m.quantity.index() as i8).unwrap_or(-1));
        joint.push(t.binding.map(|m| if m.quantity.is_joint() { m.joint as i8 } else { 0 }).unwrap_or(0));
        code.push(t.reason.index() as i8);
        messages.push(t.message);
    }
    Ok(PyBatchResult {
        duration: PyArray1::from_vec(py, duration).unbind(),
        picks_per_minute: PyArray1::from_vec(py, ppm).unbind(),
        p1: PyArray1::from_vec(py, p1s).unbind(),
        feasible: PyArray1::from_vec(py, feasible).unbind(),
        used: PyArray1::from_vec(py, used).unbind(),
        quantity: PyArray1::from_vec(py, quantity).unbind(),
        joint: PyArray1::from_vec(py, joint).unbind(),
        reason_code: PyArray1::from_vec(py, code).unbind(),
        messages,
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBatchResult>()?;
    m.add_function(wrap_pyfunction!(plan_batch, m)?)?;
    Ok(())
}
