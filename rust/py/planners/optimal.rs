//! Bindings of the time-optimal planner ([`crate::planners::optimal`]): `plan_time_optimal(...)`
//! returns a `TimeOptimalResult` whose `trajectory` is a `deltaph.Trajectory` (the same interface
//! as the paper's plans: sampling, streaming, exact extremes, export).

use crate::limits::Limits;
use crate::planners::optimal::{lower_bound, plan_time_optimal as plan, OptimalOptions, OptimalPlan, Planner};
use crate::py::convert::integer;
use crate::py::error::{err, invalid};
use crate::py::limits::{limits_args, PyMargin};
use crate::py::robot::kinematics::robot_arg;
use crate::py::task::pick_place::task_arg;
use crate::py::{limits::margin_list, motion::PyTrajectory};
use crate::robot::kinematics::DeltaRobot;
use crate::task::pick_place::PickPlace;
use pyo3::prelude::*;
use std::sync::OnceLock;

/// The result of `plan_time_optimal`.
///
/// `trajectory` is a `deltaph.Trajectory` with the interface of the paper's plans (kind
/// "time-optimal", or "paper" when the paper's plan slowed to the limits was faster: `planner`
/// says which); `bound` is the time-optimal duration without the jerk limit (the TOPP profile for
/// the path and limits, so `duration - bound` is what the jerk limit costs); `lower_bound` is a
/// time no motion along this path within these limits, jerk included, can beat, so
/// `duration / lower_bound - 1` is at most how far this plan is from the optimum (the bound leaves
/// out the jerk's cost in the corners: a few percent at low jerk limits even for an optimal
/// plan); `binding` and `margins` (most used first) come from the exact extremes of the returned
/// motion; `iterations` are the jerk stage's SLP rounds; `stretch` the uniform time stretch applied
/// last (1 when none was needed); `wall_time` the planning time (s).
#[pyclass(name = "TimeOptimalResult", module = "deltaph", frozen)]
pub struct PyTimeOptimalResult {
    plan: OptimalPlan,
    margins: Vec<PyMargin>,
    wall_time: f64,
    /// What the lower bound is computed from, on first use.
    inputs: (PickPlace, DeltaRobot, Limits),
    lower: OnceLock<f64>,
}

#[pymethods]
impl PyTimeOptimalResult {
    /// Cycle time (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.plan.duration
    }
    /// The motion, a `deltaph.Trajectory`.
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory { inner: self.plan.motion.clone() }
    }
    /// The time-optimal duration without the jerk limit (s; NaN when the profile could not be made).
    #[getter]
    fn bound(&self) -> f64 {
        self.plan.bound
    }
    /// No motion along this path within these limits, jerk included, is shorter (s): computed on
    /// first use (~1 ms), not while planning.
    #[getter]
    fn lower_bound(&self, py: Python<'_>) -> PyResult<f64> {
        if let Some(v) = self.lower.get() {
            return Ok(*v);
        }
        let (t, r, l) = &self.inputs;
        let v = py.detach(|| lower_bound(t, r, l)).map_err(err)?;
        Ok(*self.lower.get_or_init(|| v))
    }
    /// The most-used limit.
    #[getter]
    fn binding(&self) -> PyMargin {
        self.margins[0].clone()
    }
    /// Every limit's margin on the exact extremes of the motion, most used first.
    #[getter]
    fn margins(&self) -> Vec<PyMargin> {
        self.margins.clone()
    }
    /// SLP rounds of the jerk stage (0 without a jerk limit).
    #[getter]
    fn iterations(&self) -> usize {
        self.plan.iterations
    }
    /// Interior-point iterations over all LPs.
    #[getter]
    fn lp_iterations(&self) -> usize {
        self.plan.lp_iterations
    }
    /// Tighten-and-re-solve rounds after the dense verification.
    #[getter]
    fn refinements(&self) -> usize {
        self.plan.refinements
    }
    /// The final uniform time stretch (1 when none was needed).
    #[getter]
    fn stretch(&self) -> f64 {
        self.plan.stretch
    }
    /// True when jerk (joint or TCP) is limited.
    #[getter]
    fn jerk_limited(&self) -> bool {
        self.plan.jerk_limited
    }
    /// Planning time (s).
    #[getter]
    fn wall_time(&self) -> f64 {
        self.wall_time
    }
    /// "time-optimal", or "paper, time-scaled to the limits" when the paper's plan slowed
    /// uniformly to the limits was faster (the result is never slower than it).
    #[getter]
    fn planner(&self) -> &'static str {
        self.plan.planner.name()
    }
    /// The slowed paper plan's p1 when `planner` is that, else None.
    #[getter]
    fn p1(&self) -> Option<f64> {
        match self.plan.planner {
            Planner::PaperSlowed { p1 } => Some(p1),
            Planner::TimeOptimal => None,
        }
    }
    fn __repr__(&self) -> String {
        format!(
            "TimeOptimalResult(duration={:.6}, bound={:.6}, planner={:?}, binding={})",
            self.plan.duration,
            self.plan.bound,
            self.plan.planner.name(),
            self.plan.binding.describe()
        )
    }
}

/// The fastest motion along the task's door path under the joint velocity, acceleration and
/// (optional) jerk, position and torque limits of `limits` and the TCP limits of `tcp`. Without
/// jerk the profile is TOPP-RA's, solved on a grid finer than `nodes` (continuous velocity, the
/// acceleration jumping only where the profile switches); with a jerk limit it has continuous
/// acceleration and starts and ends at rest with zero acceleration. Asymmetric ranges are used as they are.
///
/// Every limit (joint and TCP) holds on the exact extremes of the result (within 1e-6), and it is
/// never slower than the paper's plan slowed uniformly to the same limits (returned instead when
/// it is faster). Only what no timing can fix is refused.
///
/// Args:
///     task: the `PickPlace` (its `vertical_accel` and `horizontal_accel` are the paper planner's
///         parameters: the time-optimal profile does not use them).
///     robot: the `DeltaRobot`.
///     limits: the `JointLimits`; torque limits need `dynamics`.
///     tcp: a `CartesianLimits`, or None.
///     dynamics: a `DeltaDynamics` (payload included), required by `limits.torque`.
///     nodes: grid nodes along the path (8 to 100 000; None: 300). Without jerk, TOPP-RA runs on a
///         grid of about 2400 nodes between them (at most 8 per stage). Fewer nodes plan faster and
///         a little slower motions (with a jerk limit, 100: about 2.4 times as fast, 0.7 % longer
///         on average).
///
/// Returns:
///     A `TimeOptimalResult`.
///
/// Raises:
///     InvalidTaskError: a limit the path breaks even at rest (a position limit, or a torque limit
///         that gravity alone reaches), naming the joint and the place along the path.
///     UnreachableError, SingularityError: a point of the path out of reach or singular.
///     InvalidInputError: malformed options, or `limits.torque` without `dynamics`.
///     TypeError: an argument of the wrong type (e.g. `tcp` as a dict).
///
/// Examples:
///     >>> cfg = deltaph.paper.cell("case2")
///     >>> opt = deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits)
///     >>> opt.duration < deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits).duration
///     True
#[pyfunction]
#[pyo3(signature = (task, robot, limits, tcp=None, dynamics=None, nodes=None))]
#[pyo3(text_signature = "(task, robot, limits, tcp=None, dynamics=None, nodes=None)")]
pub(crate) fn plan_time_optimal(
    py: Python<'_>,
    task: &Bound<'_, PyAny>,
    robot: &Bound<'_, PyAny>,
    limits: &Bound<'_, PyAny>,
    tcp: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    nodes: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyTimeOptimalResult> {
    let (t, r) = (task_arg(task, "task")?, robot_arg(robot, "robot")?);
    let limits = limits_args(limits, tcp, dynamics)?;
    let options = optimal_options(nodes)?;
    let (plan, wall) = py.detach(|| {
        let start = std::time::Instant::now();
        let plan = plan(&t, &r, &limits, &options);
        (plan, start.elapsed().as_secs_f64())
    });
    let plan = plan.map_err(err)?;
    let mut margins = margin_list(&plan.motion, &plan.margins);
    margins.sort_by(|a, b| b.used_value().total_cmp(&a.used_value()));
    Ok(PyTimeOptimalResult { plan, margins, wall_time: wall, inputs: (t, r, limits), lower: OnceLock::new() })
}

/// The time-optimal planner's options from a binding's `nodes` argument (None: the default grid),
/// for every binding that takes it (`plan_time_optimal`, `plan_intercept`, `plan_batch`).
pub(crate) fn optimal_options(nodes: Option<&Bound<'_, PyAny>>) -> PyResult<OptimalOptions> {
    let mut o = OptimalOptions::default();
    if let Some(n) = nodes.filter(|n| !n.is_none()) {
        o.nodes = integer(n, "nodes", crate::planners::optimal::MIN_NODES as i64, crate::planners::optimal::MAX_NODES as i64)? as usize;
    }
    Ok(o)
}

/// An `InvalidInputError` when `nodes` is given to a binding whose `method` is not the
/// time-optimal planner (the paper planner has no grid).
pub(crate) fn no_grid(nodes: Option<&Bound<'_, PyAny>>, method: &str) -> PyResult<()> {
    if nodes.is_some_and(|n| !n.is_none()) {
        return Err(invalid(format!(
            "nodes is the time-optimal planner's grid: give method=\"time-optimal\" with nodes, or leave nodes out (method={method:?})"
        )));
    }
    Ok(())
}

/// Registers the classes and the function on the extension module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTimeOptimalResult>()?;
    m.add_function(wrap_pyfunction!(plan_time_optimal, m)?)?;
    Ok(())
}
