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
//! - [`BatchPlanner::OptimizeP1`]: the largest feasible p1 (T_all falls as p1 grows, eq. 44/47),
//!   the same algorithm as `deltaph.optimize._bracket`: the upper bound if it is feasible, else a
//!   walk down a [`P1_GRID`]-point grid to the first feasible point and Brent's root of usage − 1
//!   between it and the grid point above it ([`brentq`], a port of scipy's, to 1e-6 in p1). The
//!   walk skips the exact evaluation of a grid point when one controller tick already breaks a
//!   limit (the exact maximum is at least every sample, so the decision is the same): the grid
//!   points far above the optimum cost a partial tick scan instead of the exact extremes.
//! - [`BatchPlanner::TimeOptimal`]: the time-optimal planner ([`crate::optimal`]) per task under
//!   the limits (p1 is NaN), its usage from the exact extremes of the returned motion.

use crate::dynamics::DeltaDynamics;
use crate::error::{Error, Result};
use crate::extremes::peak_usage_with;
use crate::kinematics::DeltaRobot;
use crate::limits::{JointLimits, Margin, Quantity};
use crate::motion::{Cursor, Motion};
use crate::path::PickPlace;
use crate::trajectory::{check_ratio, Trajectory};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Points of the p1 grid of the bracket search: the same as `deltaph.optimize.P1_GRID`.
pub const P1_GRID: usize = 65;
/// Absolute tolerance in p1 of the bracket's root find (as `brentq(..., xtol=1e-6)` in Python).
pub const P1_XTOL: f64 = 1e-6;
/// Relative tolerance of the root find (as `rtol=1e-12` in Python).
const P1_RTOL: f64 = 1e-12;
/// Most Brent iterations (scipy's default).
const BRENT_MAXITER: usize = 100;
/// Tolerance on `used` of a planned motion checked against limits (as `Margin.ok`).
pub const USED_TOL: f64 = 1e-9;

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
    /// The time-optimal planner under the evaluation's limits (needs a robot and limits).
    TimeOptimal {},
}

/// What is evaluated on each planned motion, and on which robot.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation<'a> {
    /// The robot; without it only the plan is made (Paper).
    pub robot: Option<&'a DeltaRobot>,
    /// Check every controller tick for reachability and singularity (needs a robot).
    pub check_reachable: bool,
    /// Joint limits whose usage is evaluated (exact extremes); required by OptimizeP1.
    pub limits: Option<&'a JointLimits>,
    /// The dynamics for torque extremes (and torque limits).
    pub dynamics: Option<&'a DeltaDynamics>,
    /// The controller rate (Hz) of the reachability ticks and the extremes' sampling.
    pub rate_hz: f64,
}

impl Default for Evaluation<'_> {
    fn default() -> Self {
        Evaluation { robot: None, check_reachable: false, limits: None, dynamics: None, rate_hz: 1000.0 }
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
    /// The p1 planned (Paper: the given one; OptimizeP1: the optimum, NaN when infeasible).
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

/// A sentence on a limit's usage for a reason message.
fn describe(m: &Margin) -> String {
    format!(
        "joint {} {} {} {:.6} {} at t = {:.4} s against the limit {} ({:.1}% used)",
        m.joint,
        m.quantity.name(),
        if m.upper { "peak" } else { "minimum" },
        m.value,
        m.quantity.unit(),
        m.time,
        m.limit,
        100.0 * m.used
    )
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
    if let Some(l) = eval.limits {
        if l.get(Quantity::Torque).is_some() && eval.dynamics.is_none() {
            return Err(Error::InvalidInput(
                "limits.torque is set: pass dynamics=DeltaDynamics(...) so that the torques can be computed".into(),
            ));
        }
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
        BatchPlanner::TimeOptimal {} => {
            let (Some(robot), Some(limits)) = (eval.robot, eval.limits) else {
                return Err(Error::InvalidInput("TimeOptimal needs a robot and limits: pass both".into()));
            };
            let ol = crate::optimal::OptimalLimits::from_joint_limits(limits, eval.dynamics)?;
            (0..n).into_par_iter().map(|i| time_optimal_task(tasks, i, robot, limits, &ol)).collect_into_vec(&mut tasks_out)
        }
    }
    Ok(BatchResult { tasks: tasks_out })
}

fn check_bounds((lo, hi): (f64, f64)) -> Result<()> {
    if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi) {
        return Err(Error::InvalidInput(format!(
            "bounds must satisfy 0 <= lo < hi (p1 < 0 makes the PH speed negative), got ({lo}, {hi})"
        )));
    }
    check_ratio("the upper p1 bound", hi)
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
        let m = peak_usage_with(&traj, robot, eval.dynamics, limits, eval.rate_hz, true)?;
        if m.within(USED_TOL) {
            Ok(TaskResult::ok(traj.duration(), p1, Some(m)))
        } else {
            Ok(TaskResult::failed(p1, Some(m), ReasonCode::LimitExceeded, format!("at p1 = {p1}: {}", describe(&m))))
        }
    };
    run().unwrap_or_else(|e| TaskResult::error(p1, e))
}

/// One task of the time-optimal planner (p1 is NaN: the paper's parameter does not apply).
fn time_optimal_task(
    tasks: &BatchTasks<'_>,
    i: usize,
    robot: &DeltaRobot,
    limits: &JointLimits,
    ol: &crate::optimal::OptimalLimits,
) -> TaskResult {
    let run = || -> Result<TaskResult> {
        let task = tasks.task(i)?;
        let plan = crate::optimal::plan_time_optimal(&task, robot, ol, &crate::optimal::OptimalOptions::default())?;
        // The planner's final exact extremes (at 1 kHz sampling, whatever `eval.rate_hz`: the
        // extremes are exact either way).
        let m = limits.peak(&plan.extremes)?;
        if m.within(USED_TOL) {
            Ok(TaskResult::ok(plan.duration, f64::NAN, Some(m)))
        } else {
            Ok(TaskResult::failed(f64::NAN, Some(m), ReasonCode::LimitExceeded, describe(&m)))
        }
    };
    run().unwrap_or_else(|e| TaskResult::error(f64::NAN, e))
}

/// The most-used limit of `task` planned at `p1` (p2 = p1).
fn usage(task: &PickPlace, p1: f64, robot: &DeltaRobot, limits: &JointLimits, eval: &Evaluation<'_>) -> Result<Margin> {
    peak_usage_with(&Trajectory::plan(task, p1, p1)?, robot, eval.dynamics, limits, eval.rate_hz, true)
}

/// The `k`-th of `n` points from `lo` to `hi` as `numpy.linspace` computes them.
fn linspace(lo: f64, hi: f64, n: usize, k: usize) -> f64 {
    if k + 1 == n {
        hi
    } else {
        k as f64 * ((hi - lo) / (n - 1) as f64) + lo
    }
}

/// The largest feasible p1 of one task (see the module docs), as `deltaph.optimize._bracket`.
fn optimize_task(
    tasks: &BatchTasks<'_>,
    i: usize,
    (lo, hi): (f64, f64),
    robot: &DeltaRobot,
    limits: &JointLimits,
    eval: &Evaluation<'_>,
) -> TaskResult {
    let run = || -> Result<TaskResult> {
        let task = tasks.task(i)?;
        // Each p1 evaluated once (as `_Problem.worst` caches by p1 in Python).
        let cache = std::cell::RefCell::new(Vec::<(f64, Margin)>::with_capacity(16));
        let worst = |p: f64| -> Result<Margin> {
            if let Some(&(_, m)) = cache.borrow().iter().find(|(q, _)| *q == p) {
                return Ok(m);
            }
            let m = usage(&task, p, robot, limits, eval)?;
            cache.borrow_mut().push((p, m));
            Ok(m)
        };
        let done = |p: f64| -> Result<TaskResult> {
            let m = worst(p)?;
            Ok(TaskResult::ok(Trajectory::plan(&task, p, p)?.duration(), p, Some(m)))
        };
        if worst(hi)?.used <= 1.0 {
            return done(hi);
        }
        for k in (0..P1_GRID - 1).rev() {
            let (p, above) = (linspace(lo, hi, P1_GRID, k), linspace(lo, hi, P1_GRID, k + 1));
            // A sample beyond a limit proves the exact usage > 1 (the exact maximum is at least every
            // sample): the same decision as the exact evaluation at a fraction of its cost.
            if surely_exceeds(&Trajectory::plan(&task, p, p)?, robot, limits, eval) {
                continue;
            }
            if worst(p)?.used > 1.0 {
                continue;
            }
            // usage − 1 changes sign on [p, above]: `above` is hi or a grid point proved infeasible.
            let mut root = brentq(|x| Ok(worst(x)?.used - 1.0), p, above, P1_XTOL, P1_RTOL)?;
            // brentq returns a point within xtol of the sign change; keep the feasible side.
            while worst(root)?.used > 1.0 && root > p {
                root = p.max(root - P1_XTOL);
            }
            return done(root);
        }
        let m = worst(lo)?;
        let message = format!("no p1 in [{lo}, {hi}] meets every joint limit: at p1 = {lo}, {}", describe(&m));
        Ok(TaskResult::failed(f64::NAN, Some(m), ReasonCode::LimitExceeded, message))
    };
    run().unwrap_or_else(|e| TaskResult::error(f64::NAN, e))
}

/// Whether some controller tick of `traj` already breaks one of `limits` (by the usage rule of
/// [`crate::limits::Range::usage`], so the exact extremes, which are at least every sample, break
/// it too). False when no tick does, when a tick cannot be evaluated (the exact evaluation then
/// reports the error) or when jerk is limited (the exact evaluation refuses it).
fn surely_exceeds(traj: &Trajectory, robot: &DeltaRobot, limits: &JointLimits, eval: &Evaluation<'_>) -> bool {
    if limits.get(Quantity::Jerk).is_some() {
        return false;
    }
    let Ok(n) = traj.tick_count(eval.rate_hz) else { return false };
    let over = |q: Quantity, v: &Vector3<f64>| {
        limits.get(q).is_some_and(|r| (0..3).any(|j| r[j].usage(v[j], true) > 1.0 || r[j].usage(v[j], false) > 1.0))
    };
    let mut cur = Cursor::default();
    for k in 0..n {
        let Ok(c) = traj.at_time_with(k as f64 / eval.rate_hz, &mut cur) else { return false };
        let Ok(s) = robot.joint_motion(&c.p, &c.v, &c.a) else { return false };
        if over(Quantity::Position, &s.theta) || over(Quantity::Velocity, &s.omega) || over(Quantity::Acceleration, &s.alpha) {
            return true;
        }
        if let Some(d) = eval.dynamics {
            let Ok(tau) = d.torques_with_joints(robot, &c.p, &c.a, &s) else { return false };
            if over(Quantity::Torque, &tau) {
                return true;
            }
        }
    }
    false
}

/// A root of `f` on `[xa, xb]` (where `f` changes sign) by Brent's method: a line-by-line port of
/// scipy's `brentq` (scipy/optimize/Zeros/brentq.c), so that the same evaluations give the same
/// root; stops when the bracket is below `(xtol + rtol·|x|)/2` or `f` is exactly 0.
pub fn brentq<F: FnMut(f64) -> Result<f64>>(mut f: F, xa: f64, xb: f64, xtol: f64, rtol: f64) -> Result<f64> {
    let (mut xpre, mut xcur) = (xa, xb);
    let (mut xblk, mut fblk, mut spre, mut scur) = (0.0, 0.0, 0.0, 0.0);
    let mut fpre = f(xpre)?;
    let mut fcur = f(xcur)?;
    if fpre == 0.0 {
        return Ok(xpre);
    }
    if fcur == 0.0 {
        return Ok(xcur);
    }
    if fpre.is_sign_negative() == fcur.is_sign_negative() {
        return Err(Error::InvalidInput(format!(
            "brentq: f({xa}) = {fpre} and f({xb}) = {fcur} have the same sign: the interval does not bracket a root"
        )));
    }
    for _ in 0..BRENT_MAXITER {
        if fpre != 0.0 && fcur != 0.0 && fpre.is_sign_negative() != fcur.is_sign_negative() {
            xblk = xpre;
            fblk = fpre;
            spre = xcur - xpre;
            scur = spre;
        }
        if fblk.abs() < fcur.abs() {
            xpre = xcur;
            xcur = xblk;
            xblk = xpre;
            fpre = fcur;
            fcur = fblk;
            fblk = fpre;
        }
        let delta = (xtol + rtol * xcur.abs()) / 2.0;
        let sbis = (xblk - xcur) / 2.0;
        if fcur == 0.0 || sbis.abs() < delta {
            return Ok(xcur);
        }
        if spre.abs() > delta && fcur.abs() < fpre.abs() {
            let stry = if xpre == xblk {
                // interpolate
                -fcur * (xcur - xpre) / (fcur - fpre)
            } else {
                // extrapolate
                let dpre = (fpre - fcur) / (xpre - xcur);
                let dblk = (fblk - fcur) / (xblk - xcur);
                -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            };
            if 2.0 * stry.abs() < spre.abs().min(3.0 * sbis.abs() - delta) {
                // good short step
                spre = scur;
                scur = stry;
            } else {
                spre = sbis;
                scur = sbis;
            }
        } else {
            spre = sbis;
            scur = sbis;
        }
        xpre = xcur;
        fpre = fcur;
        if scur.abs() > delta {
            xcur += scur;
        } else {
            xcur += if sbis > 0.0 { delta } else { -delta };
        }
        fcur = f(xcur)?;
    }
    Ok(xcur)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brentq_finds_a_root_to_the_tolerance() {
        let r = brentq(|x| Ok(x * x * x - 2.0), 0.0, 3.0, 1e-12, 1e-14).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-11, "{r}");
        assert!(brentq(|x| Ok(x * x + 1.0), 0.0, 1.0, 1e-6, 1e-12).is_err());
        assert_eq!(brentq(|x| Ok(x - 1.0), 1.0, 2.0, 1e-6, 1e-12).unwrap(), 1.0);
    }

    #[test]
    fn linspace_matches_numpy_end_points() {
        assert_eq!(linspace(0.05, 2.0, P1_GRID, 0), 0.05);
        assert_eq!(linspace(0.05, 2.0, P1_GRID, P1_GRID - 1), 2.0);
        assert!((linspace(0.0, 1.0, 5, 2) - 0.5).abs() < 1e-15);
    }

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
        assert!(plan_batch(&t, &BatchPlanner::TimeOptimal {}, &Evaluation::default()).is_err());
    }
}
