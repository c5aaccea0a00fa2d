//! `plan_batch` and `BatchResult`: many tasks planned in Rust on every core with the GIL released
//! ([`crate::batch`]), the results handed out as numpy arrays (no Python object per task).

use crate::batch::{plan_batch as core_plan_batch, BatchPlanner, BatchTasks, Broadcast, Evaluation, ReasonCode, TaskResult};
use crate::limits::Quantity;
use crate::py::convert::{
    check_bytes, flag_or, float_array, integer, points, real, real_or, string, try_collect, try_vec, type_name, Floats, Points,
};
use crate::py::error::{err, invalid};
use crate::py::limits::limits_args;
use crate::py::planners::optimal::{no_grid, optimal_options};
use crate::py::robot::kinematics::robot_arg;
use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};

/// What to do about a batch too large for memory.
const SPLIT: &str = "plan fewer tasks per call: split picks and places into chunks";

/// A per-task parameter as given: one number or one per task.
enum Param<'py> {
    Scalar(f64),
    PerTask(Floats<'py, numpy::ndarray::Ix1>),
    Copied(Vec<f64>),
}

impl<'py> Param<'py> {
    fn arg(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Param<'py>> {
        if obj.cast::<PyUntypedArray>().map(|a| a.ndim() == 0).unwrap_or(false) {
            // A 0-d array: its one value, by the rule for a number (a bool array is refused).
            return Ok(Param::Scalar(real(&obj.call_method0("item")?, what)?));
        }
        if obj.cast::<PyUntypedArray>().is_ok() || (obj.hasattr("__len__")? && !obj.is_instance_of::<PyString>()) {
            let f = float_array(obj, what)?;
            // A contiguous float64 array is read in place; anything else is copied, fallibly.
            if f.view().as_slice().is_some() {
                return Ok(Param::PerTask(f));
            }
            let v = f.view();
            return Ok(Param::Copied(try_collect(v.len(), v.iter().copied(), || format!("a copy of {what}"), SPLIT)?));
        }
        Ok(Param::Scalar(real(obj, what)?))
    }
    fn broadcast(&self) -> Broadcast<'_> {
        match self {
            Param::Scalar(x) => Broadcast::Scalar(*x),
            Param::PerTask(f) => Broadcast::PerTask(f.view().to_slice().unwrap_or(&[])),
            Param::Copied(v) => Broadcast::PerTask(v),
        }
    }
}

/// (N, 3) points as rows: a C-contiguous float64 array read in place, anything else copied into a
/// fallibly allocated `Vec` (by [`Rows::load`], once the whole call has been sized).
enum Rows<'py> {
    Given(Points<'py>),
    InPlace(Floats<'py, numpy::ndarray::Ix2>),
    Copied(Vec<[f64; 3]>),
}

impl<'py> Rows<'py> {
    /// The points named `what`, not yet copied.
    fn arg(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Rows<'py>> {
        Ok(Rows::Given(points(obj, what)?))
    }
    fn len(&self) -> usize {
        match self {
            Rows::Given(Points::One(_)) => 1,
            Rows::Given(Points::Many(f)) | Rows::InPlace(f) => f.view().nrows(),
            Rows::Copied(v) => v.len(),
        }
    }
    /// Bytes a copy will take (0 when the array is read in place).
    fn copy_bytes(&self) -> usize {
        match self {
            Rows::Given(Points::Many(f)) if f.view().to_slice().is_none() => 24 * f.view().nrows(),
            _ => 0,
        }
    }
    /// The rows ready to be read: in place, or copied (fallibly).
    fn load(self, what: &str) -> PyResult<Rows<'py>> {
        match self {
            Rows::Given(Points::One(p)) => Ok(Rows::Copied(vec![[p.x, p.y, p.z]])),
            Rows::Given(Points::Many(a)) if a.view().to_slice().is_some() => Ok(Rows::InPlace(a)),
            Rows::Given(Points::Many(a)) => {
                let v = a.view();
                let n = v.nrows();
                Ok(Rows::Copied(try_collect(n, v.rows().into_iter().map(|r| [r[0], r[1], r[2]]), || format!("a copy of {what}"), SPLIT)?))
            }
            loaded => Ok(loaded),
        }
    }
    fn slice(&self) -> &[[f64; 3]] {
        match self {
            Rows::InPlace(f) => {
                let flat = f.view().to_slice().unwrap_or(&[]);
                // SAFETY: `flat` is the C-contiguous data of an (N, 3) float64 array, 3N values;
                // `[f64; 3]` has the size of three f64 and the alignment of one, so the same memory
                // is N triples. The slice borrows `f`, which keeps the array alive and borrowed.
                unsafe { std::slice::from_raw_parts(flat.as_ptr().cast::<[f64; 3]>(), flat.len() / 3) }
            }
            Rows::Copied(v) => v,
            Rows::Given(_) => &[],
        }
    }
}

/// `bounds` as a (lo, hi) pair of real numbers.
fn bounds_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<(f64, f64)> {
    let Some(b) = obj.filter(|b| !b.is_none()) else { return Ok((0.05, 2.0)) };
    if b.is_instance_of::<PyString>() || b.try_iter().is_err() {
        return Err(PyTypeError::new_err(format!("bounds must be a (lo, hi) pair of numbers, got {}", type_name(b))));
    }
    let items: Vec<Bound<'_, PyAny>> = b.try_iter()?.take(3).collect::<PyResult<_>>()?;
    if items.len() != 2 {
        return Err(invalid(format!(
            "bounds must be a (lo, hi) pair of numbers, got {} values",
            if items.len() > 2 { "more than 2".to_string() } else { items.len().to_string() }
        )));
    }
    Ok((real(&items[0], "bounds[0]")?, real(&items[1], "bounds[1]")?))
}

/// `threads`: None (rayon's pool, one thread per core) or an int >= 1, clamped to the cores.
fn threads_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(t) = obj.filter(|t| !t.is_none()) else { return Ok(None) };
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    // Any int >= 1 is accepted (10**400 too): above the core count it is clamped to it.
    if t.is_instance_of::<pyo3::types::PyInt>() && !t.is_instance_of::<pyo3::types::PyBool>() && t.gt(i64::MAX)? {
        return Ok(Some(cores));
    }
    let n = integer(t, "threads", 1, i64::MAX)?;
    Ok(Some((n as usize).min(cores)))
}

/// Bytes plan_batch holds per task besides its inputs: the core's result, the five output arrays
/// (4 float64 and 4 one-byte values), the message and an allowance for its text.
const BYTES_PER_TASK: usize = std::mem::size_of::<TaskResult>() + 4 * 8 + 4 + std::mem::size_of::<String>() + 64;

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
    fn reason<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        // Straight into a Python list (no Rust copy of every message first).
        PyList::new(py, self.messages.iter().map(|m| m.as_str()))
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
/// `threads` of them: an int >= 1, clamped to the machine's cores), GIL released. A task's failure is
/// its result, never the call's. A batch whose results cannot fit in memory is refused
/// (`ResourceError`) before any task is planned: split it into chunks. `nodes` (time-optimal only;
/// None: 300) is that planner's grid, as in `plan_time_optimal`.
#[pyfunction]
#[pyo3(signature = (robot, picks, places, clearance_z, transition, vertical_accel, horizontal_accel, *, method=None, p1=None, limits=None, dynamics=None, bounds=None, rate_hz=None, check_reachable=None, threads=None, tcp=None, nodes=None))]
#[pyo3(
    text_signature = "(robot, picks, places, clearance_z, transition, vertical_accel, horizontal_accel, *, method=\"paper\", p1=None, limits=None, dynamics=None, bounds=..., rate_hz=None, check_reachable=True, threads=None, tcp=None, nodes=None)"
)]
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
    method: Option<&Bound<'_, PyAny>>,
    p1: Option<&Bound<'_, PyAny>>,
    limits: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    bounds: Option<&Bound<'_, PyAny>>,
    rate_hz: Option<&Bound<'_, PyAny>>,
    check_reachable: Option<&Bound<'_, PyAny>>,
    threads: Option<&Bound<'_, PyAny>>,
    tcp: Option<&Bound<'_, PyAny>>,
    nodes: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyBatchResult> {
    let robot = robot.filter(|r| !r.is_none()).map(|r| robot_arg(r, "robot")).transpose()?;
    let limits = limits.filter(|l| !l.is_none()).map(|l| limits_args(l, tcp, dynamics)).transpose()?;
    let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
    let method = method.filter(|m| !m.is_none()).map(|m| string(m, "method")).transpose()?.unwrap_or_else(|| "paper".into());
    let bounds = bounds_arg(bounds)?;
    let check_reachable = flag_or(check_reachable.filter(|c| !c.is_none()), "check_reachable", true)?;
    let threads = threads_arg(threads)?;
    let (picks, places) = (Rows::arg(picks, "picks")?, Rows::arg(places, "places")?);
    // Everything the call holds per task, sized before any of it (a copy of the points included)
    // is made.
    let n = picks.len();
    let held = n as f64 * BYTES_PER_TASK as f64 + (picks.copy_bytes() + places.copy_bytes()) as f64;
    check_bytes(held, || format!("plan_batch: {n} tasks"), SPLIT)?;
    let (picks, places) = (picks.load("picks")?, places.load("places")?);
    let cz = Param::arg(clearance_z, "clearance_z")?;
    let tr = Param::arg(transition, "transition")?;
    let va = Param::arg(vertical_accel, "vertical_accel")?;
    let ha = Param::arg(horizontal_accel, "horizontal_accel")?;
    let p1 = match p1.filter(|p| !p.is_none()) {
        Some(p) => Param::arg(p, "p1")?,
        None => Param::Scalar(0.5),
    };
    if method != "time-optimal" {
        no_grid(nodes, &method)?;
    }
    let planner = match method.as_str() {
        "paper" => BatchPlanner::Paper { p1: p1.broadcast() },
        "optimize" => BatchPlanner::OptimizeP1 { bounds },
        "time-optimal" => BatchPlanner::TimeOptimal { options: optimal_options(nodes)? },
        other => return Err(invalid(format!("method must be \"paper\", \"optimize\" or \"time-optimal\", got {other:?}"))),
    };
    let (picks, places) = (picks.slice(), places.slice());
    let tasks = BatchTasks {
        picks,
        places,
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
    // The outputs are allocated fallibly: a failure is a ResourceError, not an abort.
    let what = || format!("the output arrays of {n} tasks");
    let (mut duration, mut ppm, mut p1s, mut feasible, mut used) =
        (try_vec(n, what, SPLIT)?, try_vec(n, what, SPLIT)?, try_vec(n, what, SPLIT)?, try_vec(n, what, SPLIT)?, try_vec(n, what, SPLIT)?);
    let (mut quantity, mut joint, mut code, mut messages) =
        (try_vec(n, what, SPLIT)?, try_vec(n, what, SPLIT)?, try_vec(n, what, SPLIT)?, try_vec(n, what, SPLIT)?);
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
