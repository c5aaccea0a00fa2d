//! Bindings of conveyor tracking ([`crate::planners::intercept`]): `plan_intercept` (the earliest
//! interception of one part on a belt, then its place) and `plan_intercept_sequence` (parts in
//! order, the misses reported), with `InterceptResult` / `InterceptSequence` / `MissedPart`.

use crate::limits::extremes::{extremes, ExtremesRequest};
use crate::limits::Limits;
use crate::motion::cycle::Cycle;
use crate::motion::Motion;
use crate::planners::intercept::{
    plan_intercept as plan_one, plan_intercept_sequence as plan_seq, Intercept, InterceptRequest, MovePlanner, PickWindow,
};
use crate::planners::AnyMotion;
use crate::py::convert::{real, real_opt, real_or, string, triple, type_name};
use crate::py::error::{err, invalid};
use crate::py::limits::{limits_args, margin_list, PyMargin};
use crate::py::motion::PyTrajectory;
use crate::py::planners::optimal::{no_grid, optimal_options};
use crate::py::robot::kinematics::robot_arg;
use crate::py::task::cell::cell_arg;
use crate::py::task::conveyor::part_arg;
use crate::robot::kinematics::DeltaRobot;
use crate::task::cell::Cell;
use nalgebra::Vector3;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

/// The paper planner's accelerations stand in the door task but the time-optimal planner does not
/// read them: this placeholder (m/s²) fills them when the caller plans time-optimally and gives none.
const UNUSED_ACCEL: f64 = 10.0;

fn tuple3(v: &Vector3<f64>) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

/// The exact margins of `motion` against `limits` (the same extremes every plan reports), the
/// binding one first.
fn margins_of(motion: &Cycle<AnyMotion>, robot: &DeltaRobot, limits: &Limits) -> crate::Result<Vec<crate::limits::Margin>> {
    let ex = extremes(motion, robot, &ExtremesRequest::for_limits(limits, 1000.0))?;
    let mut ms = ex.margins(limits, motion)?;
    ms.sort_by(|a, b| b.used.total_cmp(&a.used));
    Ok(ms)
}

/// A planned interception: the tool reaches the part at `pick_time` (s, the cell's clock) at
/// `pick_point` (m) and follows it for the grip, carries it to the place (reached at `place_time`
/// at `place_point`) and follows the place for the release. `trajectory` is the whole job on its
/// own time base: its t = 0 is `start_time` (sample it at `t - start_time`), and it first waits at
/// the start when the part is not yet in the pick window. `margins` are its exact limit uses on the
/// world-frame motion (the belt's motion included), `binding` the largest.
#[pyclass(name = "InterceptResult", module = "deltaph", frozen)]
pub struct PyInterceptResult {
    job: Intercept,
    start_time: f64,
    margins: Vec<PyMargin>,
    wall_time: f64,
}

impl PyInterceptResult {
    fn new(job: Intercept, start_time: f64, margins: &[crate::limits::Margin], wall_time: f64) -> Self {
        let margins = margin_list(&job.motion, margins);
        PyInterceptResult { job, start_time, margins, wall_time }
    }
}

#[pymethods]
impl PyInterceptResult {
    /// When the tool reaches the part (s, the cell's clock).
    #[getter]
    fn pick_time(&self) -> f64 {
        self.job.pick_time
    }
    /// Where (m).
    #[getter]
    fn pick_point(&self) -> (f64, f64, f64) {
        tuple3(&self.job.pick_point)
    }
    /// When the tool reaches the place (s).
    #[getter]
    fn place_time(&self) -> f64 {
        self.job.place_time
    }
    /// Where (m).
    #[getter]
    fn place_point(&self) -> (f64, f64, f64) {
        tuple3(&self.job.place_point)
    }
    /// When the job starts (s): the trajectory's t = 0.
    #[getter]
    fn start_time(&self) -> f64 {
        self.start_time
    }
    /// When the robot leaves its start (s; later than `start_time` when it waits for the part).
    #[getter]
    fn depart_time(&self) -> f64 {
        self.job.depart_time
    }
    /// When the job ends, after the release (s).
    #[getter]
    fn end_time(&self) -> f64 {
        self.job.end_time
    }
    /// Where the tool is then (m).
    #[getter]
    fn end_point(&self) -> (f64, f64, f64) {
        tuple3(&self.job.end_point)
    }
    /// How it moves then (m/s: the place's velocity after a release on a belt).
    #[getter]
    fn end_velocity(&self) -> (f64, f64, f64) {
        tuple3(&self.job.end_velocity)
    }
    /// The job from `start_time` (its t = 0) to `end_time`.
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory { inner: AnyMotion::Cycle(self.job.motion.clone()) }
    }
    /// Every limit's use on the exact extremes of the job, the largest first.
    #[getter]
    fn margins(&self) -> Vec<PyMargin> {
        self.margins.clone()
    }
    /// The largest use.
    #[getter]
    fn binding(&self) -> PyMargin {
        self.margins[0].clone()
    }
    /// The planning wall time (s).
    #[getter]
    fn wall_time(&self) -> f64 {
        self.wall_time
    }
    fn __repr__(&self) -> String {
        let p = self.job.pick_point;
        format!(
            "InterceptResult(pick_time={:.4}, pick_point=({:.4}, {:.4}, {:.4}), place_time={:.4}, end_time={:.4})",
            self.job.pick_time, p.x, p.y, p.z, self.job.place_time, self.job.end_time
        )
    }
}

/// A part `plan_intercept_sequence` did not pick: its `index` in the input and the `reason` (the
/// `MissedPartError` message: when and where it left the pick window).
#[pyclass(name = "MissedPart", module = "deltaph", frozen, get_all)]
#[derive(Clone)]
pub struct PyMissedPart {
    /// Index of the part in the input.
    index: usize,
    /// Why it was missed.
    reason: String,
}

#[pymethods]
impl PyMissedPart {
    fn __repr__(&self) -> String {
        format!("MissedPart(index={}, reason={:?})", self.index, self.reason)
    }
}

/// Parts picked in order: `picks` (one `InterceptResult` per picked part), `missed` (the parts
/// that left the pick window before the robot could get to them), `trajectory` (the whole run from
/// the first start, t = 0 at `start_time`; None when nothing was picked) and `picks_per_minute`
/// (picks over the time from `start_time` to the last release).
#[pyclass(name = "InterceptSequence", module = "deltaph", frozen)]
pub struct PyInterceptSequence {
    picks: Vec<Py<PyInterceptResult>>,
    missed: Vec<PyMissedPart>,
    motion: Option<Cycle<AnyMotion>>,
    picks_per_minute: f64,
    start_time: f64,
    margins: Vec<PyMargin>,
    wall_time: f64,
}

#[pymethods]
impl PyInterceptSequence {
    /// One result per picked part, in order.
    #[getter]
    fn picks(&self, py: Python<'_>) -> Vec<Py<PyInterceptResult>> {
        self.picks.iter().map(|p| p.clone_ref(py)).collect()
    }
    /// The parts missed.
    #[getter]
    fn missed(&self) -> Vec<PyMissedPart> {
        self.missed.clone()
    }
    /// The whole run (t = 0 at `start_time`), or None when nothing was picked.
    #[getter]
    fn trajectory(&self) -> Option<PyTrajectory> {
        self.motion.as_ref().map(|c| PyTrajectory { inner: AnyMotion::Cycle(c.clone()) })
    }
    /// Picks per minute from `start_time` to the last release (0 when nothing was picked).
    #[getter]
    fn picks_per_minute(&self) -> f64 {
        self.picks_per_minute
    }
    /// When the run starts (s).
    #[getter]
    fn start_time(&self) -> f64 {
        self.start_time
    }
    /// Every limit's use on the exact extremes of the whole run, the largest first (empty when
    /// nothing was picked).
    #[getter]
    fn margins(&self) -> Vec<PyMargin> {
        self.margins.clone()
    }
    /// The planning wall time (s).
    #[getter]
    fn wall_time(&self) -> f64 {
        self.wall_time
    }
    fn __repr__(&self) -> String {
        format!(
            "InterceptSequence(picks={}, missed={}, picks_per_minute={:.2})",
            self.picks.len(),
            self.missed.len(),
            self.picks_per_minute
        )
    }
}

/// The keyword arguments both functions share, read into a request (its part is a placeholder
/// until the caller sets it).
struct Args {
    request: InterceptRequest,
    robot: DeltaRobot,
    limits: Limits,
    cell: Option<Cell>,
}

#[allow(clippy::too_many_arguments)]
fn read_args(
    robot: &Bound<'_, PyAny>,
    first_part: crate::task::conveyor::Part,
    place: &Bound<'_, PyAny>,
    limits: &Bound<'_, PyAny>,
    clearance_z: &Bound<'_, PyAny>,
    transition: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
    start_time: Option<&Bound<'_, PyAny>>,
    start_velocity: Option<&Bound<'_, PyAny>>,
    grip: Option<&Bound<'_, PyAny>>,
    release: Option<&Bound<'_, PyAny>>,
    method: Option<&Bound<'_, PyAny>>,
    p1: Option<&Bound<'_, PyAny>>,
    vertical_accel: Option<&Bound<'_, PyAny>>,
    horizontal_accel: Option<&Bound<'_, PyAny>>,
    window: Option<&Bound<'_, PyAny>>,
    cell: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    tcp: Option<&Bound<'_, PyAny>>,
    nodes: Option<&Bound<'_, PyAny>>,
) -> PyResult<Args> {
    let robot = robot_arg(robot, "robot")?;
    let place = part_arg(place, "place", true)?;
    let limits = limits_args(limits, tcp, dynamics)?;
    let start_time = real_or(start_time, "start_time", 0.0)?;
    let start = match start.filter(|s| !s.is_none()) {
        Some(s) => Vector3::from(triple(s, "start")?),
        None => place.at(start_time),
    };
    let method = method.filter(|m| !m.is_none()).map(|m| string(m, "method")).transpose()?.unwrap_or_else(|| "time-optimal".into());
    let (va, ha) = (real_opt(vertical_accel, "vertical_accel")?, real_opt(horizontal_accel, "horizontal_accel")?);
    let planner = match method.as_str() {
        "time-optimal" => {
            let o = optimal_options(nodes)?;
            if p1.is_some_and(|p| !p.is_none()) {
                return Err(invalid("p1 is the paper planner's: give method=\"paper\" with p1, or leave p1 out"));
            }
            MovePlanner::TimeOptimal(o)
        }
        "paper" => {
            if va.is_none() || ha.is_none() {
                return Err(invalid(
                    "method=\"paper\" times each move with the paper's phase laws: give vertical_accel and horizontal_accel (m/s²)",
                ));
            }
            no_grid(nodes, "paper")?;
            MovePlanner::Paper { p1: real_or(p1, "p1", 0.5)? }
        }
        other => {
            return Err(invalid(format!(
                "method = {other:?} is not a planner of plan_intercept: use \"time-optimal\" (the default) or \"paper\""
            )))
        }
    };
    let window = match window.filter(|w| !w.is_none()) {
        Some(w) => {
            let (from, to): (Bound<'_, PyAny>, Bound<'_, PyAny>) = w.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "window must be a pair (from, to) of belt travel in m from where the part was seen, got {}",
                    type_name(w)
                ))
            })?;
            Some(PickWindow { from: real(&from, "window[0]")?, to: real(&to, "window[1]")? })
        }
        None => None,
    };
    let request = InterceptRequest {
        part: first_part,
        place,
        start,
        start_time,
        start_velocity: match start_velocity.filter(|v| !v.is_none()) {
            Some(v) => Vector3::from(triple(v, "start_velocity")?),
            None => Vector3::zeros(),
        },
        clearance_z: real(clearance_z, "clearance_z")?,
        transition: real(transition, "transition")?,
        grip: real_or(grip, "grip", 0.05)?,
        release: real_or(release, "release", 0.0)?,
        vertical_accel: va.unwrap_or(UNUSED_ACCEL),
        horizontal_accel: ha.unwrap_or(UNUSED_ACCEL),
        window,
        planner,
    };
    let cell = cell.filter(|c| !c.is_none()).map(|c| cell_arg(c, "cell")).transpose()?;
    Ok(Args { request, robot, limits, cell })
}

/// Plans the earliest interception of `part` (on its belt) by `robot`, then its place, within
/// `limits` (joint; `tcp` and torque with `dynamics` too), on the door path of `clearance_z` and
/// `transition` seen in the belt's frame.
///
/// The robot is at `start` (default: the place point at `start_time`) at `start_time` (s), at
/// rest or moving at `start_velocity` (m/s; the velocity a release on a moving place ends with,
/// for a job that follows it). The tool reaches the part at the earliest time the whole job is feasible with the part
/// inside the pick window (`window`: (from, to) m of belt travel from where the part was seen;
/// default the stretch of belt the robot reaches with a 20 mm margin), follows it for `grip` s
/// (within 0.1 mm and 1 mm/s), carries it to `place` (a point, or a `Part` on a second belt) and
/// follows the place for `release` s. The last 5 mm of each descent and the first 5 mm of each lift
/// are vertical in the frame of the belt there. `method`: "time-optimal" (default; `nodes` as
/// `plan_time_optimal`) or "paper" (the paper's phase laws at `p1`, default 0.5, with
/// `vertical_accel` and `horizontal_accel`). Every limit holds on the exact extremes of the
/// world-frame motion; `cell`'s partitions are cleared by the moving path.
///
/// Raises:
///     MissedPartError: the part leaves the pick window before the robot can pick it (when, where).
///     CollisionError: the moving path meets a partition of `cell`.
///     InvalidTaskError / UnreachableError / InfeasibleError: a door move no timing can make.
///     InvalidInputError / TypeError: a bad argument, named.
///
/// Examples:
///     >>> robot = deltaph.DeltaRobot.paper()
///     >>> belt = deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=0.3)
///     >>> part = deltaph.Part(position=(-0.2, 0.02, -0.8), time=0.0, conveyor=belt)
///     >>> lim = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0)
///     >>> job = deltaph.plan_intercept(robot, part, place=(0.15, -0.03, -0.78), limits=lim,
///     ...                              clearance_z=-0.75, transition=0.02)
///     >>> job.pick_time > 0 and job.binding.used <= 1 + 1e-6
///     True
#[pyfunction]
#[pyo3(signature = (robot, part, *, place, limits, clearance_z, transition, start=None, start_time=None, start_velocity=None, grip=None, release=None, method=None, p1=None, vertical_accel=None, horizontal_accel=None, window=None, cell=None, dynamics=None, tcp=None, nodes=None))]
#[pyo3(
    text_signature = "(robot, part, *, place, limits, clearance_z, transition, start=None, start_time=0.0, start_velocity=None, grip=0.05, release=0.0, method=\"time-optimal\", p1=None, vertical_accel=None, horizontal_accel=None, window=None, cell=None, dynamics=None, tcp=None, nodes=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_intercept(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    part: &Bound<'_, PyAny>,
    place: &Bound<'_, PyAny>,
    limits: &Bound<'_, PyAny>,
    clearance_z: &Bound<'_, PyAny>,
    transition: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
    start_time: Option<&Bound<'_, PyAny>>,
    start_velocity: Option<&Bound<'_, PyAny>>,
    grip: Option<&Bound<'_, PyAny>>,
    release: Option<&Bound<'_, PyAny>>,
    method: Option<&Bound<'_, PyAny>>,
    p1: Option<&Bound<'_, PyAny>>,
    vertical_accel: Option<&Bound<'_, PyAny>>,
    horizontal_accel: Option<&Bound<'_, PyAny>>,
    window: Option<&Bound<'_, PyAny>>,
    cell: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    tcp: Option<&Bound<'_, PyAny>>,
    nodes: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyInterceptResult> {
    let part = part_arg(part, "part", false)?;
    let a = read_args(
        robot,
        part,
        place,
        limits,
        clearance_z,
        transition,
        start,
        start_time,
        start_velocity,
        grip,
        release,
        method,
        p1,
        vertical_accel,
        horizontal_accel,
        window,
        cell,
        dynamics,
        tcp,
        nodes,
    )?;
    let (job, margins, wall) = py
        .detach(|| {
            let t0 = std::time::Instant::now();
            let job = plan_one(&a.request, &a.robot, &a.limits, a.cell.as_ref())?;
            let margins = margins_of(&job.motion, &a.robot, &a.limits)?;
            Ok::<_, crate::Error>((job, margins, t0.elapsed().as_secs_f64()))
        })
        .map_err(err)?;
    Ok(PyInterceptResult::new(job, a.request.start_time, &margins, wall))
}

/// Picks `parts` (a list of `Part`) in order with `plan_intercept`, each job starting where and when
/// the last one ended (the first at `start` at `start_time`), and reports the parts that leave the
/// pick window before the robot can get to them as `missed` instead of raising. Every other
/// argument as `plan_intercept`.
///
/// Raises:
///     DeltaphError: the errors of `plan_intercept` but MissedPartError (a miss is reported in
///         `missed`), with the part's index.
#[pyfunction]
#[pyo3(signature = (robot, parts, *, place, limits, clearance_z, transition, start=None, start_time=None, start_velocity=None, grip=None, release=None, method=None, p1=None, vertical_accel=None, horizontal_accel=None, window=None, cell=None, dynamics=None, tcp=None, nodes=None))]
#[pyo3(
    text_signature = "(robot, parts, *, place, limits, clearance_z, transition, start=None, start_time=0.0, start_velocity=None, grip=0.05, release=0.0, method=\"time-optimal\", p1=None, vertical_accel=None, horizontal_accel=None, window=None, cell=None, dynamics=None, tcp=None, nodes=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_intercept_sequence(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    parts: &Bound<'_, PyAny>,
    place: &Bound<'_, PyAny>,
    limits: &Bound<'_, PyAny>,
    clearance_z: &Bound<'_, PyAny>,
    transition: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
    start_time: Option<&Bound<'_, PyAny>>,
    start_velocity: Option<&Bound<'_, PyAny>>,
    grip: Option<&Bound<'_, PyAny>>,
    release: Option<&Bound<'_, PyAny>>,
    method: Option<&Bound<'_, PyAny>>,
    p1: Option<&Bound<'_, PyAny>>,
    vertical_accel: Option<&Bound<'_, PyAny>>,
    horizontal_accel: Option<&Bound<'_, PyAny>>,
    window: Option<&Bound<'_, PyAny>>,
    cell: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    tcp: Option<&Bound<'_, PyAny>>,
    nodes: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyInterceptSequence> {
    let it = parts
        .try_iter()
        .ok()
        .filter(|_| !parts.is_instance_of::<pyo3::types::PyString>())
        .ok_or_else(|| PyTypeError::new_err(format!("parts must be a list of deltaph.Part, got {}", type_name(parts))))?;
    let mut list = Vec::new();
    for (i, p) in it.enumerate() {
        if i >= MAX_PARTS {
            return Err(invalid(format!("parts: more than {MAX_PARTS} parts in one sequence; plan them in chunks")));
        }
        list.push(part_arg(&p?, &format!("parts[{i}]"), false)?);
    }
    let Some(&first) = list.first() else {
        return Err(invalid("parts is empty: give at least one deltaph.Part"));
    };
    let a = read_args(
        robot,
        first,
        place,
        limits,
        clearance_z,
        transition,
        start,
        start_time,
        start_velocity,
        grip,
        release,
        method,
        p1,
        vertical_accel,
        horizontal_accel,
        window,
        cell,
        dynamics,
        tcp,
        nodes,
    )?;
    let (seq, margins, wall) = py
        .detach(|| {
            let t0 = std::time::Instant::now();
            let seq = plan_seq(&list, &a.request, &a.robot, &a.limits, a.cell.as_ref())?;
            let margins = match &seq.motion {
                Some(m) => margins_of(m, &a.robot, &a.limits)?,
                None => Vec::new(),
            };
            Ok::<_, crate::Error>((seq, margins, t0.elapsed().as_secs_f64()))
        })
        .map_err(err)?;
    let start_time = a.request.start_time;
    let mut picks = Vec::with_capacity(seq.picks.len());
    for job in seq.picks.iter() {
        // Each job's own margins (exact, on its own motion).
        let ms = py.detach(|| margins_of(&job.motion, &a.robot, &a.limits)).map_err(err)?;
        picks.push(Py::new(py, PyInterceptResult::new(job.clone(), job_start(job), &ms, 0.0))?);
    }
    let margins = match &seq.motion {
        Some(m) => margin_list(m, &margins),
        None => Vec::new(),
    };
    Ok(PyInterceptSequence {
        picks,
        missed: seq.missed.iter().map(|(i, e)| PyMissedPart { index: *i, reason: e.message().to_string() }).collect(),
        picks_per_minute: seq.picks_per_minute(start_time),
        motion: seq.motion,
        start_time,
        margins,
        wall_time: wall,
    })
}

/// Most parts in one sequence call.
const MAX_PARTS: usize = 100_000;

/// When a job of a sequence starts (its motion's t = 0): its end less its duration.
fn job_start(job: &Intercept) -> f64 {
    job.end_time - job.motion.duration()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyInterceptResult>()?;
    m.add_class::<PyInterceptSequence>()?;
    m.add_class::<PyMissedPart>()?;
    m.add_function(wrap_pyfunction!(plan_intercept, m)?)?;
    m.add_function(wrap_pyfunction!(plan_intercept_sequence, m)?)?;
    Ok(())
}
