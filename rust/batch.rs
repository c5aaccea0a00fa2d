//! Batch planning: many pick-and-place tasks planned on every core (rayon), one result per task.
//!
//! A study (a cycle-time map over a workspace, a sweep over robot dimensions) is millions of moves.
//! [`plan_batch`] plans them in one call with a [`BatchPlanner`] and returns a [`BatchResult`]: one
//! [`TaskResult`] per task with its duration, picks per minute, p1, feasibility, the most-used limit
//! and, when it is not feasible, a [`ReasonCode`] and a message. A failure is that task's result,
//! never the batch's: only a malformed batch (inputs of different lengths, bad bounds or rate, a
//! planner that needs a robot without one) is an error of the call.
//!
//! Planners:
//! - [`BatchPlanner::Paper`]: the paper's [`Trajectory::plan`] at a given p1 (p2 = p1). With no
//!   robot this is the plan alone (eq. 26-47: a few hundred ns per task); with a robot and
//!   `check_reachable`, every controller tick is checked for reachability and singularity; with
//!   limits, the exact joint extremes are evaluated too (both cost a pass over the cycle).
//! - [`BatchPlanner::OptimizeP1`]: the largest feasible p1, by the one bracket search
//!   ([`crate::planners::paper::optimize::optimize_p1`], as `optimize_p1(method="bracket")`).
//! - [`BatchPlanner::TimeOptimal`]: the time-optimal planner ([`crate::planners::optimal`]) per
//!   task under the limits (p1 is NaN unless it returned the slowed paper plan), the same call as
//!   one `plan_time_optimal`, so the same duration.

use crate::error::{Error, Result};
use crate::limits::extremes::{extremes, ExtremesRequest};
use crate::limits::{Limits, Margin};
use crate::motion::Motion;
use crate::planners::optimal::{plan_time_optimal, OptimalOptions, Planner};
use crate::planners::paper::optimize::{check_bounds, optimize_p1};
use crate::planners::paper::Trajectory;
use crate::robot::kinematics::DeltaRobot;
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;
use rayon::prelude::*;

/// A per-task parameter: one value for every task, or one per task.
#[derive(Debug, Clone, Copy)]
pub enum Broadcast<'a> {
    /// The same value for every task.
    Scalar(f64),
    /// One value per task (the length must be the task count).
    PerTask(&'a [f64]),
}

impl Broadcast<'_> {
    /// The value of task `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Broadcast::Scalar(x) => *x,
            Broadcast::PerTask(v) => v[i],
        }
    }
    fn check(&self, what: &str, n: usize) -> Result<()> {
        match self {
            Broadcast::PerTask(v) if v.len() != n => {
                Err(Error::InvalidInput(format!("{what} has {} values but there are {n} tasks: give one value or one per task", v.len())))
            }
            _ => Ok(()),
        }
    }
}

/// The tasks of a batch as arrays: task `i` goes from `picks[i]` to `places[i]` with the `i`-th
/// (or the one) value of each parameter (see [`PickPlace`] for their meaning).
#[derive(Debug, Clone, Copy)]
pub struct BatchTasks<'a> {
    /// Pick points A (m).
    pub picks: &'a [[f64; 3]],
    /// Place points G (m).
    pub places: &'a [[f64; 3]],
    /// Height of the clearance line (m).
    pub clearance_z: Broadcast<'a>,
    /// Corner legs of the PH transitions (m).
    pub transition: Broadcast<'a>,
    /// Peak acceleration of the vertical phases (m/s²).
    pub vertical_accel: Broadcast<'a>,
    /// Peak acceleration of the horizontal phases (m/s²).
    pub horizontal_accel: Broadcast<'a>,
}

impl BatchTasks<'_> {
    /// The number of tasks.
    pub fn len(&self) -> usize {
        self.picks.len()
    }
    /// Whether there are no tasks.
    pub fn is_empty(&self) -> bool {
        self.picks.is_empty()
    }
    fn check(&self) -> Result<()> {
        let n = self.picks.len();
        if self.places.len() != n {
            return Err(Error::InvalidInput(format!("picks has {n} rows but places has {}: give one place per pick", self.places.len())));
        }
        self.clearance_z.check("clearance_z", n)?;
        self.transition.check("transition", n)?;
        self.vertical_accel.check("vertical_accel", n)?;
        self.horizontal_accel.check("horizontal_accel", n)
    }
    /// The validated task `i`.
    pub fn task(&self, i: usize) -> Result<PickPlace> {
        PickPlace::new(
            Vector3::from(self.picks[i]),
            Vector3::from(self.places[i]),
            self.clearance_z.get(i),
            self.transition.get(i),
            self.vertical_accel.get(i),
            self.horizontal_accel.get(i),
        )
    }
}

/// Which planner a batch runs.
#[derive(Debug, Clone, Copy)]
pub enum BatchPlanner<'a> {
    /// The paper's plan at the given p1 (p2 = p1).
    Paper {
        /// The mid-curve speed ratio, one or per task.
        p1: Broadcast<'a>,
    },
    /// The largest feasible p1 within `bounds` under the evaluation's limits (needs a robot and
    /// limits), as `optimize_p1(method="bracket")`.
    OptimizeP1 {
        /// The p1 search range `0 <= lo < hi <= MAX_RATIO`.
        bounds: (f64, f64),
    },
    /// The time-optimal planner under the evaluation's limits (needs a robot and limits), with
    /// these options (each task as one [`plan_time_optimal`] call with them: fewer `nodes` plan
    /// faster and a little slower motions, BENCHMARKS.md).
    TimeOptimal {
        /// The planner's options (checked before any task: a bad grid is the call's error, not
        /// every task's).
        options: OptimalOptions,
    },
}

/// What is evaluated on each planned motion, and on which robot.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation<'a> {
    /// The robot; without it only the plan is made (Paper).
    pub robot: Option<&'a DeltaRobot>,
    /// Check every controller tick for reachability and singularity (needs a robot).
    pub check_reachable: bool,
    /// Limits whose usage is evaluated (exact extremes; torque with their dynamics); required by
    /// OptimizeP1 and TimeOptimal.
    pub limits: Option<&'a Limits>,
    /// The controller rate (Hz) of the reachability ticks and the extremes' sampling.
    pub rate_hz: f64,
}

impl Default for Evaluation<'_> {
    fn default() -> Self {
        Evaluation { robot: None, check_reachable: false, limits: None, rate_hz: 1000.0 }
    }
}

/// Why a task is not feasible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReasonCode {
    /// Feasible: no reason.
    Ok,
    /// The task cannot be planned ([`Error::InvalidTask`]: below the clearance line, too short a
    /// top, …).
    InvalidTask,
    /// Malformed input ([`Error::InvalidInput`]: NaN, a bad p1, …).
    InvalidInput,
    /// A point of the motion is out of reach ([`Error::Unreachable`]).
    Unreachable,
    /// A point of the motion is too close to a singularity ([`Error::Singular`]).
    Singular,
    /// The carried part meets the cell ([`Error::Collision`]).
    Collision,
    /// A joint limit is exceeded (Paper), or no p1 within the bounds meets every limit (OptimizeP1).
    LimitExceeded,
}

impl ReasonCode {
    /// Every code, in index order.
    pub const ALL: [ReasonCode; 7] = [
        ReasonCode::Ok,
        ReasonCode::InvalidTask,
        ReasonCode::InvalidInput,
        ReasonCode::Unreachable,
        ReasonCode::Singular,
        ReasonCode::Collision,
        ReasonCode::LimitExceeded,
    ];
    /// The code's position in [`ReasonCode::ALL`] (the integer code the bindings hand out).
    pub fn index(self) -> usize {
        self as usize
    }
    /// The code's name ("ok", "invalid_task", …).
    pub fn name(self) -> &'static str {
        match self {
            ReasonCode::Ok => "ok",
            ReasonCode::InvalidTask => "invalid_task",
            ReasonCode::InvalidInput => "invalid_input",
            ReasonCode::Unreachable => "unreachable",
            ReasonCode::Singular => "singular",
            ReasonCode::Collision => "collision",
            ReasonCode::LimitExceeded => "limit_exceeded",
        }
    }
    /// The code of a core error.
    pub fn of(e: &Error) -> ReasonCode {
        match e {
            Error::InvalidTask(_) => ReasonCode::InvalidTask,
            Error::InvalidInput(_) => ReasonCode::InvalidInput,
            Error::Unreachable(_) => ReasonCode::Unreachable,
            Error::Singular(_) => ReasonCode::Singular,
            Error::Collision(_) => ReasonCode::Collision,
            Error::Missed(_) => ReasonCode::Unreachable,
            // A per-task allocation too large for memory: the task's input asked for it.
            Error::Resource(_) => ReasonCode::InvalidInput,
        }
    }
}

/// The result of one task.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskResult {
    /// Move duration T_all (s); NaN when not feasible.
    pub duration: f64,
    /// Picks per minute of a there-and-back cycle with no dwell, `60 / (2·duration)`; NaN when not
    /// feasible.
    pub picks_per_minute: f64,
    /// The p1 planned (Paper: the given one; OptimizeP1: the optimum, NaN when infeasible;
    /// TimeOptimal: NaN, or the slowed paper plan's p1 when that was faster).
    pub p1: f64,
    /// Whether the task was planned (and, as asked, is reachable and within the limits).
    pub feasible: bool,
    /// The most-used limit at `p1` (OptimizeP1 infeasible: at the lower bound), when limits were
    /// evaluated.
    pub binding: Option<Margin>,
    /// Why it is not feasible ([`ReasonCode::Ok`] when it is).
    pub reason: ReasonCode,
    /// The message of the reason (empty when feasible).
    pub message: String,
}

impl TaskResult {
    fn ok(duration: f64, p1: f64, binding: Option<Margin>) -> TaskResult {
        TaskResult {
            duration,
            picks_per_minute: picks_per_minute(duration),
            p1,
            feasible: true,
            binding,
            reason: ReasonCode::Ok,
            message: String::new(),
        }
    }
    fn failed(p1: f64, binding: Option<Margin>, reason: ReasonCode, message: String) -> TaskResult {
        TaskResult { duration: f64::NAN, picks_per_minute: f64::NAN, p1, feasible: false, binding, reason, message }
    }
    fn error(p1: f64, e: Error) -> TaskResult {
        TaskResult::failed(p1, None, ReasonCode::of(&e), e.message().to_string())
    }
    /// The binding limit's used fraction (NaN when no limits were evaluated).
    pub fn used(&self) -> f64 {
        self.binding.map(|m| m.used).unwrap_or(f64::NAN)
    }
}

/// One result per task, in task order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchResult {
    /// The tasks' results.
    pub tasks: Vec<TaskResult>,
}

impl BatchResult {
    /// The number of tasks.
    pub fn len(&self) -> usize {
        self.tasks.len()
    }
    /// Whether there are no tasks.
    pub fn is_empty(&self) -> bool {
        self.tasks.is_empty()
    }
    /// How many tasks are feasible.
    pub fn feasible_count(&self) -> usize {
        self.tasks.iter().filter(|t| t.feasible).count()
    }
}

/// Picks per minute of a there-and-back cycle of two moves of `duration` s, no dwell:
/// `60 / (2·duration)` (as `deltaph.study.picks_per_minute`).
pub fn picks_per_minute(duration: f64) -> f64 {
    60.0 / (2.0 * duration)
}

/// Plans every task of `tasks` with `planner`, evaluating `eval`, on every core (rayon's current
/// pool: run it inside a `ThreadPool::install` to choose the thread count).
///
/// Errors only for a malformed batch; each task's failure is its [`TaskResult`].
pub fn plan_batch(tasks: &BatchTasks<'_>, planner: &BatchPlanner<'_>, eval: &Evaluation<'_>) -> Result<BatchResult> {
    tasks.check()?;
    let n = tasks.len();
    if !(eval.rate_hz.is_finite() && eval.rate_hz > 0.0 && eval.rate_hz <= 1e6) {
        return Err(Error::InvalidInput(format!("rate_hz must be in (0, 1e6] Hz (a controller rate), got {}", eval.rate_hz)));
    }
    if eval.check_reachable && eval.robot.is_none() {
        return Err(Error::InvalidInput("check_reachable needs a robot: pass robot, or check_reachable=false".into()));
    }
    if eval.limits.is_some() && eval.robot.is_none() {
        return Err(Error::InvalidInput("limits need a robot to evaluate the joint extremes on: pass robot".into()));
    }
    // The results are sized first: a batch too large for memory is refused, not an abort.
    let mut tasks_out: Vec<TaskResult> =
        crate::error::try_vec(n, || format!("the results of {n} tasks"), "plan fewer tasks per call (split picks and places into chunks)")?;
    match *planner {
        BatchPlanner::Paper { p1 } => {
            p1.check("p1", n)?;
            // The plan alone is ~0.3 µs: chunk it so that rayon's per-item overhead stays small.
            (0..n).into_par_iter().with_min_len(256).map(|i| paper_task(tasks, i, p1.get(i), eval)).collect_into_vec(&mut tasks_out)
        }
        BatchPlanner::OptimizeP1 { bounds } => {
            check_bounds(bounds)?;
            let (Some(robot), Some(limits)) = (eval.robot, eval.limits) else {
                return Err(Error::InvalidInput("OptimizeP1 needs a robot and limits: pass both".into()));
            };
            (0..n).into_par_iter().map(|i| optimize_task(tasks, i, bounds, robot, limits, eval)).collect_into_vec(&mut tasks_out)
        }
        BatchPlanner::TimeOptimal { options } => {
            options.check()?;
            let (Some(robot), Some(limits)) = (eval.robot, eval.limits) else {
                return Err(Error::InvalidInput("TimeOptimal needs a robot and limits: pass both".into()));
            };
            (0..n).into_par_iter().map(|i| time_optimal_task(tasks, i, robot, limits, &options)).collect_into_vec(&mut tasks_out)
        }
    }
    Ok(BatchResult { tasks: tasks_out })
}

/// One task of the paper's planner at `p1`.
fn paper_task(tasks: &BatchTasks<'_>, i: usize, p1: f64, eval: &Evaluation<'_>) -> TaskResult {
    let run = || -> Result<TaskResult> {
        let task = tasks.task(i)?;
        let traj = Trajectory::plan(&task, p1, p1)?;
        let Some(robot) = eval.robot else { return Ok(TaskResult::ok(traj.duration(), p1, None)) };
        if eval.check_reachable {
            traj.check_reachable(robot, eval.rate_hz)?;
        }
        let Some(limits) = eval.limits else { return Ok(TaskResult::ok(traj.duration(), p1, None)) };
        let m = extremes(&traj, robot, &ExtremesRequest::for_limits(limits, eval.rate_hz))?.peak(limits, &traj)?;
        if m.ok() {
            Ok(TaskResult::ok(traj.duration(), p1, Some(m)))
        } else {
            Ok(TaskResult::failed(p1, Some(m), ReasonCode::LimitExceeded, format!("at p1 = {p1}: {}", m.describe())))
        }
    };
    run().unwrap_or_else(|e| TaskResult::error(p1, e))
}

/// One task of the time-optimal planner: the same call as one `plan_time_optimal`.
fn time_optimal_task(tasks: &BatchTasks<'_>, i: usize, robot: &DeltaRobot, limits: &Limits, options: &OptimalOptions) -> TaskResult {
    let run = || -> Result<TaskResult> {
        let task = tasks.task(i)?;
        let plan = plan_time_optimal(&task, robot, limits, options)?;
        let p1 = match plan.planner {
            Planner::PaperSlowed { p1 } => p1,
            Planner::TimeOptimal => f64::NAN,
        };
        let m = plan.binding;
        if m.ok() {
            Ok(TaskResult::ok(plan.duration, p1, Some(m)))
        } else {
            Ok(TaskResult::failed(p1, Some(m), ReasonCode::LimitExceeded, m.describe()))
        }
    };
    run().unwrap_or_else(|e| TaskResult::error(f64::NAN, e))
}

/// The largest feasible p1 of one task, by the one bracket search.
fn optimize_task(
    tasks: &BatchTasks<'_>,
    i: usize,
    bounds: (f64, f64),
    robot: &DeltaRobot,
    limits: &Limits,
    eval: &Evaluation<'_>,
) -> TaskResult {
    let run = || -> Result<TaskResult> {
        let task = tasks.task(i)?;
        let r = optimize_p1(&task, robot, limits, bounds, eval.rate_hz)?;
        match r.p1 {
            Some(p) => Ok(TaskResult::ok(Trajectory::plan(&task, p, p)?.duration(), p, Some(r.binding))),
            None => {
                let message = format!(
                    "no p1 in [{}, {}] meets every limit: at the least-violating p1 = {:.4}, {}",
                    bounds.0,
                    bounds.1,
                    r.least_p1,
                    r.binding.describe()
                );
                Ok(TaskResult::failed(f64::NAN, Some(r.binding), ReasonCode::LimitExceeded, message))
            }
        }
    };
    run().unwrap_or_else(|e| TaskResult::error(f64::NAN, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_malformed_batch_is_an_error_a_bad_task_is_a_result() {
        let picks = [[-0.14, 0.0, -0.78], [0.0, 0.0, -0.70]];
        let places = [[0.14, 0.0, -0.775], [0.1, 0.0, -0.78]];
        let t = BatchTasks {
            picks: &picks,
            places: &places,
            clearance_z: Broadcast::Scalar(-0.75),
            transition: Broadcast::Scalar(0.02),
            vertical_accel: Broadcast::Scalar(15.0),
            horizontal_accel: Broadcast::Scalar(30.0),
        };
        let r = plan_batch(&t, &BatchPlanner::Paper { p1: Broadcast::Scalar(0.5) }, &Evaluation::default()).unwrap();
        assert!(r.tasks[0].feasible && r.tasks[0].reason == ReasonCode::Ok && r.tasks[0].message.is_empty());
        assert!(!r.tasks[1].feasible && r.tasks[1].reason == ReasonCode::InvalidTask && r.tasks[1].duration.is_nan());
        let short = BatchTasks { places: &places[..1], ..t };
        assert!(plan_batch(&short, &BatchPlanner::Paper { p1: Broadcast::Scalar(0.5) }, &Evaluation::default()).is_err());
        let p1 = [0.5];
        assert!(plan_batch(&t, &BatchPlanner::Paper { p1: Broadcast::PerTask(&p1) }, &Evaluation::default()).is_err());
        assert!(plan_batch(&t, &BatchPlanner::OptimizeP1 { bounds: (0.05, 2.0) }, &Evaluation::default()).is_err());
        assert!(plan_batch(&t, &BatchPlanner::TimeOptimal { options: OptimalOptions::default() }, &Evaluation::default()).is_err());
        // The planner's options are checked once, for the whole batch, by their own rule.
        let robot = DeltaRobot::paper();
        let limits = Limits::joint(crate::limits::JointLimits::symmetric(1.2, 4.0, 70.0).unwrap()).unwrap();
        let eval = Evaluation { robot: Some(&robot), limits: Some(&limits), ..Evaluation::default() };
        let coarse = BatchPlanner::TimeOptimal { options: OptimalOptions { nodes: 3, ..OptimalOptions::default() } };
        match plan_batch(&t, &coarse, &eval) {
            Err(Error::InvalidInput(m)) => assert!(m.contains("nodes must be between 8 and 100000, got 3"), "{m}"),
            other => panic!("nodes = 3 must be refused, got {other:?}"),
        }
    }
}
