//! Bindings of the paper's planner ([`crate::planners::paper`]): `plan`, the p1 grid evaluation
//! `peak_usage_grid` and the bracket search `optimize_p1_bracket` that `deltaph.optimize_p1` calls.

use crate::motion::Motion;
use crate::planners::paper::Trajectory;
use crate::planners::AnyMotion;
use crate::py::convert::{check_bytes, flag_or, float_array, real_or, try_collect};
use crate::py::error::err;
use crate::py::limits::{limits_args, margin_list, PyMargin};
use crate::py::motion::PyTrajectory;
use crate::py::robot::kinematics::robot_arg;
use crate::py::task::pick_place::task_arg;
use numpy::PyArray1;
use pyo3::prelude::*;

/// Plans `task` with mid-curve speed ratios p1, p2 (p2=None: p2 = p1). With a robot, also checks
/// every 1 ms tick for reachability and singularity.
///
/// The paper's plan: cubic speed laws on the vertical strokes, the quartic law
/// v(Φ) = V[1 + 16(p − 1)Φ²(1 − Φ)²] on each PH corner (speed V·p at mid-curve), T_all in closed form
/// (eq. 44 / 47).
///
/// Args:
///     task: the `PickPlace`.
///     p1: the first corner's mid-curve speed ratio, ≥ 0 (default 0.5, at most MAX_P1).
///     p2: the second corner's; None means p2 = p1.
///     robot: a `DeltaRobot` to check every 1 ms tick against, or None.
///
/// Returns:
///     The `Trajectory`.
///
/// Raises:
///     InvalidTaskError: p1 or p2 negative or over MAX_P1; in Case 1, V_B or V_F above V_max (eq. 43):
///         the message names the horizontal_accel that would do.
///     UnreachableError, SingularityError: with a robot, a tick outside the workspace or too close to
///         a singularity (the message gives the time and the phase).
///     TypeError: a task that is not a PickPlace.
///
/// Examples:
///     >>> task = deltaph.PickPlace(pick=(-0.025, 0, -0.78), place=(0.025, 0, -0.775), clearance_z=-0.75,
///     ...                          transition=0.03, vertical_accel=15.0, horizontal_accel=30.0)
///     >>> traj = deltaph.plan(task, p1=0.5)
///     >>> traj.case, round(traj.duration, 5)
///     (2, 0.30282)
#[pyfunction]
#[pyo3(signature = (task, p1=None, p2=None, robot=None))]
fn plan(
    py: Python<'_>,
    task: &Bound<'_, PyAny>,
    p1: Option<&Bound<'_, PyAny>>,
    p2: Option<&Bound<'_, PyAny>>,
    robot: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyTrajectory> {
    let task = task_arg(task, "task")?;
    let p1 = real_or(p1, "p1", 0.5)?;
    let p2 = real_or(p2, "p2", p1)?;
    let traj = Trajectory::plan(&task, p1, p2).map_err(err)?;
    if let Some(r) = robot.filter(|r| !r.is_none()) {
        let r = robot_arg(r, "robot")?;
        py.detach(|| traj.check_reachable(&r, 1000.0)).map_err(err)?;
    }
    Ok(PyTrajectory { inner: AnyMotion::Paper(traj) })
}

/// The most-used limit's fraction (see `Trajectory.peak_usage`) of `task` planned at each p1 of
/// `p1` (p2 = p1), as an array; planned and evaluated in Rust on every core, GIL released. The first
/// failing p1 (in order) raises. `refine=False` uses the sampled extremes only: a lower bound.
#[pyfunction]
#[pyo3(signature = (task, robot, p1, limits, rate_hz=None, dynamics=None, refine=None, tcp=None))]
#[pyo3(text_signature = "(task, robot, p1, limits, rate_hz=None, dynamics=None, refine=True, tcp=None)")]
#[allow(clippy::too_many_arguments)]
fn peak_usage_grid<'py>(
    py: Python<'py>,
    task: &Bound<'py, PyAny>,
    robot: &Bound<'py, PyAny>,
    p1: &Bound<'py, PyAny>,
    limits: &Bound<'py, PyAny>,
    rate_hz: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    refine: Option<&Bound<'_, PyAny>>,
    tcp: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
    let refine = flag_or(refine, "refine", true)?;
    let ps = float_array(p1, "p1")?;
    let ps = ps.view();
    let n = ps.len();
    // The p1 values, their results and the output, sized before they are made.
    let bytes = n as f64 * (16 + std::mem::size_of::<crate::Result<crate::limits::Margin>>()) as f64;
    check_bytes(bytes, || format!("peak_usage_grid: {n} values of p1"), "evaluate fewer p1 values per call")?;
    let ps = try_collect(n, ps.iter().copied(), || format!("{n} values of p1"), "evaluate fewer p1 values per call")?;
    let (t, r, l) = (task_arg(task, "task")?, robot_arg(robot, "robot")?, limits_args(limits, tcp, dynamics)?);
    let us = py.detach(|| crate::planners::paper::optimize::peak_usage_many(&t, &r, &ps, &l, rate_hz, refine));
    let used = us
        .into_iter()
        .zip(ps.iter())
        .map(|(u, p)| u.map(|m| m.used).map_err(|e| e.context(format_args!("p1 = {p}"))))
        .collect::<crate::Result<Vec<f64>>>()
        .map_err(err)?;
    Ok(PyArray1::from_vec(py, used))
}

/// The result of the paper optimiser's bracket search (`optimize_p1(method="bracket")`).
#[pyclass(name = "P1Search", module = "deltaph", frozen, get_all)]
pub struct PyP1Search {
    /// The largest feasible p1, or None when no p1 in the bounds meets every limit.
    p1: Option<f64>,
    /// The most-used limit at p1 (when infeasible, at `least_p1`).
    binding: PyMargin,
    /// The least-violating p1 found (= p1 when feasible).
    least_p1: f64,
    /// Cycle evaluations (sampled or exact passes over the whole cycle).
    evaluations: usize,
    /// "bound" (p1 at the upper bound, every limit met) or "joint limit".
    limited_by: &'static str,
}

/// The largest p1 (p2 = p1) within `bounds` at which the paper's plan of `task` meets `limits`
/// (and `tcp`, torque with `dynamics`) on the exact extremes at `rate_hz`: the one bracket search
/// of deltaph (a grid walk, Brent's root, and a minimisation at every local minimum of the usage,
/// so that a feasible window narrower than the grid is found).
#[pyfunction]
#[pyo3(signature = (task, robot, limits, bounds=(0.05, 2.0), rate_hz=None, dynamics=None, tcp=None))]
#[allow(clippy::too_many_arguments)]
fn optimize_p1_bracket(
    py: Python<'_>,
    task: &Bound<'_, PyAny>,
    robot: &Bound<'_, PyAny>,
    limits: &Bound<'_, PyAny>,
    bounds: (f64, f64),
    rate_hz: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    tcp: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyP1Search> {
    let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
    let (t, r, l) = (task_arg(task, "task")?, robot_arg(robot, "robot")?, limits_args(limits, tcp, dynamics)?);
    let res = py.detach(|| crate::planners::paper::optimize::optimize_p1(&t, &r, &l, bounds, rate_hz)).map_err(err)?;
    let at = Trajectory::plan(&t, res.least_p1, res.least_p1).map_err(err)?;
    Ok(PyP1Search {
        p1: res.p1,
        binding: margin_list(&at, &[res.binding]).remove(0),
        least_p1: res.least_p1,
        evaluations: res.evaluations,
        limited_by: match res.limited_by {
            crate::planners::paper::optimize::LimitedBy::Bound => "bound",
            crate::planners::paper::optimize::LimitedBy::Limit => "joint limit",
        },
    })
}

/// Registers the paper planner's functions and classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyP1Search>()?;
    m.add_function(wrap_pyfunction!(optimize_p1_bracket, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(peak_usage_grid, m)?)
}
