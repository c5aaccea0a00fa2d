//! The time-optimal, jerk-limited planner along the door path (issue 10): a second planner on the
//! paper's geometry, next to [`Trajectory::plan`](crate::Trajectory::plan).
//!
//! 1. The [`DoorPath`] is discretised at N nodes (segment joints are nodes; denser on the PH
//!    corners and near both ends), and at each node the joint angles' path derivatives
//!    θ', θ'', θ''' are computed analytically ([`DeltaRobot::joint_path_derivatives`]).
//! 2. The limits become rows linear in `x = ṡ²` and `u = s̈` ([`constraints`]).
//! 3. TOPP-RA ([`reachability`]) gives the time-optimal bang-bang profile without jerk: its
//!    duration is the plan's `bound`, and it seeds the jerk stage.
//! 4. With a jerk limit, sequential LPs over `x` with the jerk rows linearised conservatively
//!    ([`jerk`], solved by the banded interior point of [`lp`]) give a profile with continuous
//!    acceleration, turned into a C² timing law ([`profile`]).
//! 5. The motion is verified on a dense resample (every piece, `verify_rate_hz`); where a limit is
//!    exceeded between nodes, that node's limits are tightened and the stage re-solved, and as the
//!    last resort the whole motion is stretched uniformly in time.
//! 6. Next to the plan, [`bound`] gives a time no motion along the path within the limits can beat,
//!    jerk included: how far from the optimum the plan can be.

pub mod bound;
pub mod constraints;
pub mod jerk;
pub mod lp;
pub mod profile;
pub mod reachability;

use crate::error::{Error, Result};
use crate::robot::kinematics::DeltaRobot;
use crate::task::door::{DoorCursor, DoorPath};
use crate::task::pick_place::PickPlace;
pub use constraints::{Bounds, ConstraintSet, JerkRow, LimitId, Node, OptimalLimits, Quantity, Row, RowSource, TorqueLimit};
pub use profile::{MotionState, OptimalMotion, PathTime, ProfileCursor, TimingLaw};

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalOptions {
    /// Grid nodes along the path (≥ 8).
    pub nodes: usize,
    /// Most SLP rounds of the jerk stage; each round that fails the dense verification may add
    /// one more, up to `max_refinements` in all.
    pub max_rounds: usize,
    /// Rate of the dense verification resample (Hz; every piece gets at least 4 samples).
    pub verify_rate_hz: f64,
    /// Most tighten-and-re-solve rounds after a failed verification (then a uniform stretch).
    pub max_refinements: usize,
    /// Relative tolerance of the interior-point LPs.
    pub lp_tolerance: f64,
}

impl Default for OptimalOptions {
    fn default() -> Self {
        OptimalOptions { nodes: 300, max_rounds: 8, verify_rate_hz: 10_000.0, max_refinements: 4, lp_tolerance: 1e-8 }
    }
}

/// The extreme use of one limit over the cycle: `used = value/limit` (≤ 1 within the limit), when
/// and where along the path it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitUsage {
    /// Which limit (quantity, joint).
    pub limit: LimitId,
    /// `value/limit`, ≤ 1 within the limit.
    pub used: f64,
    /// Time (s).
    pub time: f64,
    /// Arc length (m).
    pub s: f64,
    /// The door-path segment, e.g. `"B-C"`.
    pub segment: &'static str,
}

/// The result of [`plan_time_optimal`].
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalPlan {
    /// The motion: the door path and its timing law.
    pub motion: OptimalMotion,
    /// Cycle time (s).
    pub duration: f64,
    /// The time-optimal duration without the jerk limit (the TOPP-RA bound on the same grid).
    pub bound: f64,
    /// No motion along this path within these limits, jerk included, is shorter than this (to the
    /// bound grid's accuracy, ~2e-4 relative, [`bound::lower_bound`]): the TOPP time plus what the
    /// jerk limit costs at the two rest ends. `duration / lower_bound − 1` is at most how far this
    /// plan is from the optimum.
    pub lower_bound: f64,
    /// The most-used limit (the one that binds).
    pub binding: LimitUsage,
    /// The extreme use of every limit, measured on the dense resample.
    pub usage: Vec<LimitUsage>,
    /// SLP rounds of the jerk stage (0 without a jerk limit).
    pub iterations: usize,
    /// Interior-point iterations over all LPs.
    pub lp_iterations: usize,
    /// Tighten-and-re-solve rounds after the dense verification.
    pub refinements: usize,
    /// The uniform time stretch applied last (1 when none was needed).
    pub stretch: f64,
    /// True when the profile is jerk-limited (C² in time).
    pub jerk_limited: bool,
    /// The exact extremes ([`crate::limits::extremes`], at 1 kHz sampling) of the returned motion: θ, θ̇,
    /// θ̈, with θ⃛ when the limits have jerk and τ when they have torque. What the last fit
    /// checked the limits against, so callers can take the margins from it without a second pass.
    pub extremes: crate::limits::extremes::JointExtremes,
}

/// Plans the fastest motion of `task` along its door path under `limits` on `robot`.
///
/// Errors: `InvalidInput` for malformed limits (naming the value); `InvalidTask` when the path
/// breaks a limit even at rest (a position limit), naming the limit, the joint (1-based) and the
/// place along the path; kinematic errors (`Unreachable`, `Singular`) with the place along the path.
pub fn plan_time_optimal(task: &PickPlace, robot: &DeltaRobot, limits: &OptimalLimits, options: &OptimalOptions) -> Result<OptimalPlan> {
    exact_fit(plan_verified_on_grid(task, robot, limits, options)?, robot, limits)
}

/// The last guarantee: the joint velocity, acceleration and jerk limits hold exactly on the exact
/// extremes ([`crate::limits::extremes`], within 1e-6 relative) of the returned motion, not only on the
/// dense verification grid: where a limit is still exceeded (by the verification's tolerance,
/// typically 1e-5 relative), the law is stretched uniformly in time by the smallest factor that
/// meets every one (velocity scales 1/k, acceleration 1/k², jerk 1/k³).
///
/// Torque `τ = c(s) + g` (`c` the gravity torque at rest, `g` the inertial part) is not a power of the time scale: a
/// stretch by `k` turns it into `c + g/k²`, so a broken torque extreme needs `k² ≥ g/(limit − c)`,
/// and since the extreme can move along the path the fit is repeated until every limit holds.
fn exact_fit(mut plan: OptimalPlan, robot: &DeltaRobot, limits: &OptimalLimits) -> Result<OptimalPlan> {
    use crate::limits::Quantity;
    let jerk = limits.jerk.is_some();
    let dynamics = limits.torque.map(|t| t.dynamics);
    for _ in 0..8 {
        let ex = crate::limits::extremes::joint_extremes_for(&plan.motion, robot, dynamics.as_ref(), jerk, 1000.0)?;
        let used = |q: Quantity, j: usize, lo: f64, hi: f64| -> f64 {
            let (mx, mn) = (ex.max(q, j).map(|e| e.value).unwrap_or(0.0), ex.min(q, j).map(|e| e.value).unwrap_or(0.0));
            (mx / hi).max(mn / lo).max(0.0)
        };
        let mut k: f64 = 1.0;
        for j in 0..3 {
            k = k.max(used(Quantity::Velocity, j, limits.velocity[j].lo, limits.velocity[j].hi));
            k = k.max(used(Quantity::Acceleration, j, limits.acceleration[j].lo, limits.acceleration[j].hi).sqrt());
            if let Some(jl) = limits.jerk {
                k = k.max(used(Quantity::Jerk, j, -jl[j], jl[j]).cbrt());
            }
        }
        if let Some(t) = limits.torque {
            let mut cur = crate::motion::Cursor::default();
            for j in 0..3 {
                let (Some(mx), Some(mn)) = (ex.max(Quantity::Torque, j), ex.min(Quantity::Torque, j)) else { continue };
                for (e, limit, upper) in [(mx, t.range[j].hi, true), (mn, t.range[j].lo, false)] {
                    if (upper && e.value > limit) || (!upper && e.value < limit) {
                        let st = crate::motion::Motion::at_time_with(&plan.motion, e.time, &mut cur)?;
                        let rest = t.dynamics.static_torques(robot, &st.p, &robot.inverse(&st.p)?)?[j];
                        let need = (e.value - rest) / (limit - rest);
                        if !(need.is_finite() && need > 0.0) {
                            return Err(torque_at_rest(j, rest, t.range[j], &format!("t = {:.6} s", e.time), &t.dynamics));
                        }
                        k = k.max(need.sqrt());
                    }
                }
            }
        }
        if k <= 1.0 {
            plan.extremes = ex;
            return Ok(plan);
        }
        let k = k * (1.0 + 1e-12);
        let law = plan.motion.law().stretched(k);
        plan.motion = OptimalMotion::new(*crate::motion::Motion::task(&plan.motion), *plan.motion.path(), law);
        plan.duration = plan.motion.duration();
        plan.stretch *= k;
        if !plan.jerk_limited {
            // Without a jerk limit this profile is the bound itself.
            plan.bound = plan.duration;
        }
        if let Some(stretched) = ex.stretched(k) {
            // Every kinematic limit scales as a power of k: one stretch meets them all, and the
            // extremes of the stretched motion are those scaled (no torque here).
            plan.extremes = stretched;
            return Ok(plan);
        }
    }
    Err(Error::InvalidTask(
        "the time-optimal profile could not be fitted to the torque limits by a time stretch (the gravity torque is too close \
         to a limit somewhere on the path): use a lighter payload or a stronger motor"
            .into(),
    ))
}

/// The error for a torque limit that gravity alone reaches: no timing can help.
fn torque_at_rest(j: usize, rest: f64, range: Bounds, place: &str, dynamics: &crate::robot::dynamics::DeltaDynamics) -> Error {
    Error::InvalidTask(format!(
        "the joint torque limit of joint {} is broken even at rest: holding the robot against gravity at {place} needs \
         {rest:.4} N·m, outside [{}, {}] N·m; no timing can fix this: use a lighter payload (now {} kg), a stronger motor or a \
         higher gear ratio, or move the task",
        j + 1,
        range.lo,
        range.hi,
        dynamics.payload()
    ))
}

/// The plan verified (and tightened) on the dense resample of `options.verify_rate_hz`.
fn plan_verified_on_grid(task: &PickPlace, robot: &DeltaRobot, limits: &OptimalLimits, options: &OptimalOptions) -> Result<OptimalPlan> {
    check_limits(limits)?;
    if !(options.nodes >= 8 && options.nodes <= 100_000) {
        return Err(Error::InvalidInput(format!("nodes must be between 8 and 100000, got {}", options.nodes)));
    }
    if !(options.verify_rate_hz.is_finite() && options.verify_rate_hz > 0.0) {
        return Err(Error::InvalidInput(format!("verify_rate_hz must be a finite number > 0, got {}", options.verify_rate_hz)));
    }
    let door = DoorPath::new(task)?;
    let s = grid(&door, options.nodes);
    let nodes = nodes(&door, robot, &s, limits)?;
    let set = ConstraintSet::new(limits);
    let n = s.len() - 1;
    let mut lp_iterations = 0;

    // TOPP-RA, verified and tightened where the limits break between nodes.
    let no_jerk = OptimalLimits { jerk: None, tcp_jerk: None, ..*limits };
    let set_topp = ConstraintSet::new(&no_jerk);
    let mut tight = Tightening::new(n + 1);
    let mut refinements = 0;
    let (topp, topp_law, topp_check) = loop {
        let rows = node_rows(&set_topp, &nodes, &tight);
        let topp = reachability::reachability(&s, &rows).ok_or_else(|| infeasible_at(&door, &s, &rows, limits))?;
        let law = TimingLaw::bang_bang(&s, &topp.x)?;
        let check = verify(&OptimalMotion::new(*task, door, law.clone()), robot, &no_jerk, options.verify_rate_hz)?;
        if check.stretch_cost() <= STRETCH_ACCEPT || refinements >= options.max_refinements {
            break (topp, law, check);
        }
        tight.tighten(&check);
        refinements += 1;
    };
    let jerk_limited = limits.jerk.is_some() || limits.tcp_jerk.is_some();
    let lower_bound = bound::lower_bound(&door, robot, limits)?;
    let (bound_law, bound_check) = stretch_to_limits(topp_law, &topp_check);
    let bound = bound_law.duration();
    if !jerk_limited {
        let stretch = bound_check.stretch;
        return Ok(finish(task, door, bound_law, bound_check, [bound, lower_bound], 0, lp_iterations, refinements, stretch, false));
    }

    // The jerk stage, seeded by the TOPP-RA profile: one SLP round at a time, each followed by the
    // dense verification. A round whose profile breaks a limit between the nodes tightens those
    // nodes before the next round, so the re-solve after a tightening is also the next SLP round
    // (one LP fewer than converging first and re-solving after). The stage ends when a verified
    // round no longer shortens the cycle by 5e-4, or after `max_rounds + max_refinements` rounds.
    // A verified profile that needs at most a 0.1% uniform stretch is stretched rather than
    // re-solved (each re-solve is an LP of ~25 interior-point iterations; the stretch costs at
    // most 0.1% of the cycle).
    const JERK_ACCEPT: f64 = 1.001;
    let mut tight = Tightening::new(n + 1);
    let (mut rounds, mut jrefine) = (0, 0);
    let mut seed = start_seed(&s, &topp.x, &nodes, limits);
    let mut best: Option<(TimingLaw, Check)> = None;
    let mut prev = f64::INFINITY;
    let (law, check) = loop {
        let rows = node_rows(&set, &nodes, &tight);
        let (right, left) = jerk_rows(&set, &nodes, &tight);
        let problem = jerk::JerkProblem { s: &s, rows: &rows, right: &right, left: &left };
        let sol = jerk::jerk_limited(&problem, &seed, rounds == 0, 1, options.lp_tolerance);
        rounds += 1;
        lp_iterations += sol.lp_iterations;
        let last_round = rounds >= options.max_rounds + options.max_refinements;
        if !sol.feasible {
            // No usable LP point this round: keep the last verified profile (or, in the first
            // round, the start seed's profile, which the verification and stretch make safe).
            match best.take() {
                Some(b) => break b,
                None if last_round => {
                    let law = TimingLaw::hermite(&s, &sol.x, &sol.u)?;
                    let check = verify(&OptimalMotion::new(*task, door, law.clone()), robot, limits, options.verify_rate_hz)?;
                    break (law, check);
                }
                None => {
                    seed = sol.x;
                    continue;
                }
            }
        }
        let law = TimingLaw::hermite(&s, &sol.x, &sol.u)?;
        let check = verify(&OptimalMotion::new(*task, door, law.clone()), robot, limits, options.verify_rate_hz)?;
        let t = law.duration() * check.stretch_cost();
        let ok = check.stretch_cost() <= JERK_ACCEPT;
        let converged = !(law.duration() < prev * (1.0 - 5e-4));
        prev = prev.min(law.duration());
        seed = sol.x;
        // Keep the fastest profile after its stretch (a tightened round may be slower).
        let better = best.as_ref().is_none_or(|(bl, bc)| t < bl.duration() * bc.stretch_cost());
        if better {
            best = Some((law, check.clone()));
        }
        if (ok && converged) || last_round || (!ok && jrefine >= options.max_refinements) {
            break best.take().expect("a verified round was kept");
        }
        if !ok {
            let before = tight.f.clone();
            tight.tighten(&check);
            // Overshoot each new tightening by half (in log terms): the re-solve moves the
            // profile, and a node tightened just to its measured excess tends to fail again.
            for (f, b) in tight.f.iter_mut().zip(&before) {
                for q in 0..3 {
                    if f[q] < b[q] {
                        f[q] = b[q] * (f[q] / b[q]).powf(1.5);
                    }
                }
            }
            jrefine += 1;
        }
    };
    let (law, check) = stretch_to_limits(law, &check);
    let stretch = check.stretch;
    Ok(finish(task, door, law, check, [bound, lower_bound], rounds, lp_iterations, refinements + jrefine, stretch, true))
}

#[allow(clippy::too_many_arguments)]
fn finish(
    task: &PickPlace,
    door: DoorPath,
    law: TimingLaw,
    check: Check,
    [bound, lower_bound]: [f64; 2],
    iterations: usize,
    lp_iterations: usize,
    refinements: usize,
    stretch: f64,
    jerk_limited: bool,
) -> OptimalPlan {
    let duration = law.duration();
    let binding = check.usage.iter().copied().fold(check.usage[0], |a, b| if b.used > a.used { b } else { a });
    OptimalPlan {
        motion: OptimalMotion::new(*task, door, law),
        duration,
        bound,
        lower_bound,
        binding,
        usage: check.usage,
        iterations,
        lp_iterations,
        refinements,
        stretch,
        jerk_limited,
        extremes: crate::limits::extremes::JointExtremes::none(),
    }
}

fn check_limits(l: &OptimalLimits) -> Result<()> {
    for j in 0..3 {
        for (name, b) in [("velocity", l.velocity[j]), ("acceleration", l.acceleration[j])] {
            if !(b.lo.is_finite() && b.hi.is_finite() && b.lo < 0.0 && b.hi > 0.0) {
                return Err(Error::InvalidInput(format!(
                    "joint {} {name} limits must be finite with lo < 0 < hi (the motion starts and ends at rest), got ({}, {})",
                    j + 1,
                    b.lo,
                    b.hi
                )));
            }
        }
        if let Some(jk) = l.jerk {
            if !(jk[j].is_finite() && jk[j] > 0.0) {
                return Err(Error::InvalidInput(format!("joint {} jerk limit must be a finite number > 0, got {}", j + 1, jk[j])));
            }
        }
        if let Some(p) = l.position {
            if !(p[j].lo.is_finite() && p[j].hi.is_finite() && p[j].lo < p[j].hi) {
                return Err(Error::InvalidInput(format!(
                    "joint {} position limits must be finite with lo < hi, got ({}, {})",
                    j + 1,
                    p[j].lo,
                    p[j].hi
                )));
            }
        }
    }
    if let Some(t) = l.torque {
        for (j, b) in t.range.iter().enumerate() {
            if !(b.lo.is_finite() && b.hi.is_finite() && b.lo < b.hi) {
                return Err(Error::InvalidInput(format!(
                    "joint {} torque limits must be finite with lo < hi, got ({}, {})",
                    j + 1,
                    b.lo,
                    b.hi
                )));
            }
        }
    }
    for (name, v) in [("tcp_speed", l.tcp_speed), ("tcp_acceleration", l.tcp_acceleration), ("tcp_jerk", l.tcp_jerk)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidInput(format!("{name} must be a finite number > 0, got {v}")));
            }
        }
    }
    Ok(())
}

/// The grid: every segment joint is a node; nodes are spread by a density that is 4× higher on
/// the PH corners and up to 15× higher near both ends of the path (5× over the last 5% of the
/// length, where the speed is low, and 10× more over the last 1%, where the jerk-limited start
/// from rest ramps the acceleration up: a coarse first stage forces its constant-jerk arc
/// `s ∝ t³` over too long a distance, which cost Case 1 0.6% of its cycle at 8000 rad/s³).
pub fn grid(door: &DoorPath, nodes: usize) -> Vec<f64> {
    let len = door.length();
    let joints = door.joints();
    let nseg = door.segment_count();
    let density = |s: f64, curved: bool| {
        let d = s.min(len - s).max(0.0) / (0.05 * len);
        (if curved { 4.0 } else { 1.0 }) + 4.0 * (-d).exp() + 10.0 * (-5.0 * d).exp()
    };
    // Mass of each segment by a fine trapezoid rule.
    const FINE: usize = 256;
    let mut cum: Vec<Vec<f64>> = Vec::with_capacity(nseg);
    let mut mass = Vec::with_capacity(nseg);
    for k in 0..nseg {
        let (a, b) = (joints[k], joints[k + 1]);
        let curved = door.is_curved(k);
        let mut c = vec![0.0; FINE + 1];
        for i in 0..FINE {
            let (x0, x1) = (a + (b - a) * i as f64 / FINE as f64, a + (b - a) * (i + 1) as f64 / FINE as f64);
            c[i + 1] = c[i] + 0.5 * (density(x0, curved) + density(x1, curved)) * (x1 - x0);
        }
        mass.push(c[FINE]);
        cum.push(c);
    }
    let total: f64 = mass.iter().sum();
    let intervals = nodes.saturating_sub(1).max(nseg * 2);
    let mut s = vec![0.0];
    for k in 0..nseg {
        let (a, b) = (joints[k], joints[k + 1]);
        let m = ((intervals as f64 * mass[k] / total).round() as usize).max(2);
        let c = &cum[k];
        for i in 1..m {
            let target = c[FINE] * i as f64 / m as f64;
            let j = c.partition_point(|&v| v < target).clamp(1, FINE);
            let f = (target - c[j - 1]) / (c[j] - c[j - 1]);
            s.push(a + (b - a) * (j as f64 - 1.0 + f) / FINE as f64);
        }
        s.push(b);
    }
    s
}

fn nodes(door: &DoorPath, robot: &DeltaRobot, s: &[f64], limits: &OptimalLimits) -> Result<Vec<Node>> {
    let mut cur = DoorCursor::default();
    let joints = door.joints();
    let eps = 1e-12 * door.length();
    let mut out = Vec::with_capacity(s.len());
    for &si in s {
        let place = |e: Error| e.context(format_args!("at s = {si:.6} m (segment {})", door.name_at(si)));
        let q = door.eval(si, &mut cur);
        let jd = robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3).map_err(place)?;
        let (mut d3l, mut jd3l) = (q.d3, jd.d3);
        if joints[1..joints.len() - 1].iter().any(|&j| (j - si).abs() <= eps) {
            let mut c = DoorCursor::default();
            let ql = door.eval(si - 1e-12 * door.length(), &mut c);
            d3l = ql.d3;
            jd3l = robot.joint_path_derivatives(&ql.p, &ql.d1, &ql.d2, &ql.d3).map_err(place)?.d3;
        }
        if let Some(pos) = limits.position {
            check_position(&pos, &jd.theta, si, door)?;
        }
        let torque = match limits.torque {
            Some(t) => Some(t.dynamics.torque_rows(robot, &q.p, &q.d1, &q.d2).map_err(place)?),
            None => None,
        };
        out.push(Node { s: si, point: q, joint: jd, d3_left: d3l, joint_d3_left: jd3l, torque });
    }
    Ok(out)
}

fn check_position(pos: &[Bounds; 3], theta: &nalgebra::Vector3<f64>, s: f64, door: &DoorPath) -> Result<()> {
    for j in 0..3 {
        if !(theta[j] >= pos[j].lo && theta[j] <= pos[j].hi) {
            return Err(Error::InvalidTask(format!(
                "joint position limit of joint {} is broken by the path itself: θ = {:.6} rad outside [{}, {}] at s = {s:.6} m \
                 (segment {}); no timing can fix this: move the task or widen the position limit",
                j + 1,
                theta[j],
                pos[j].lo,
                pos[j].hi,
                door.name_at(s)
            )));
        }
    }
    Ok(())
}

/// The error for a TOPP-RA pass that found no feasible profile (rest broke a row).
fn infeasible_at(door: &DoorPath, s: &[f64], rows: &[Vec<Row>], limits: &OptimalLimits) -> Error {
    for (i, rs) in rows.iter().enumerate() {
        for r in rs {
            if !(r.lo <= 0.0 && r.hi >= 0.0) {
                if let (Quantity::JointTorque, Some(j), Some(t)) = (r.limit.quantity, r.limit.joint, limits.torque) {
                    // The row is lo − c ≤ a·u + b·x ≤ hi − c, so the gravity torque is c = lo − row.lo.
                    let at = format!("s = {:.6} m (segment {})", s[i], door.name_at(s[i]));
                    return torque_at_rest(j, t.range[j].lo - r.lo, t.range[j], &at, &t.dynamics);
                }
                return Error::InvalidTask(format!(
                    "the {} is broken even at rest at s = {:.6} m (segment {})",
                    r.limit,
                    s[i],
                    door.name_at(s[i])
                ));
            }
        }
    }
    Error::InvalidTask("no feasible time parameterisation was found (numerical failure of the reachability pass)".to_string())
}

/// Per-node factors (≤ 1) on the limits of each order (velocity, acceleration, jerk).
struct Tightening {
    f: Vec<[f64; 3]>,
}

impl Tightening {
    fn new(n: usize) -> Self {
        Tightening { f: vec![[1.0; 3]; n] }
    }
    /// Scales the limits at both nodes of every piece that broke a limit of order 1-3.
    fn tighten(&mut self, check: &Check) {
        let mut need = vec![[1.0f64; 3]; self.f.len()];
        for (k, r) in check.piece.iter().enumerate() {
            for q in 0..3 {
                if r[q] > 1.0 + 1e-5 {
                    let f = (1.0 - 2e-4) / r[q];
                    for node in [k, k + 1] {
                        need[node][q] = need[node][q].min(f);
                    }
                }
            }
        }
        for (f, n) in self.f.iter_mut().zip(&need) {
            for q in 0..3 {
                f[q] *= n[q];
            }
        }
    }
}

fn node_rows(set: &ConstraintSet, nodes: &[Node], tight: &Tightening) -> Vec<Vec<Row>> {
    let mut out = Vec::with_capacity(nodes.len());
    let mut buf = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        set.rows(node, &mut buf);
        let f = tight.f[i];
        out.push(
            buf.iter()
                .map(|r| {
                    let k = match r.limit.quantity.order() {
                        1 => f[0] * f[0], // velocity rows bound x = ṡ²
                        2 => f[1],
                        _ => f[2],
                    };
                    Row { lo: r.lo * k, hi: r.hi * k, ..*r }
                })
                .collect(),
        );
    }
    out
}

/// The linearisation point of the first SLP round: the TOPP-RA profile, capped near both ends by
/// a constant-jerk start from rest, `x = (j/2)²(6d/j)^{4/3}` at distance `d` from the end with the
/// path jerk `j = min J / max |θ'|` (TOPP-RA's `x ∝ d` there is far above any jerk-limited speed,
/// and one round can raise a linearisation point only threefold).
fn start_seed(s: &[f64], topp: &[f64], nodes: &[Node], limits: &OptimalLimits) -> Vec<f64> {
    let jmin = limits.jerk.map(|j| j.iter().fold(f64::INFINITY, |a, &b| a.min(b))).unwrap_or(f64::INFINITY);
    let slope = nodes.iter().flat_map(|n| n.joint.d1.iter().map(|v| v.abs())).fold(0.0f64, f64::max);
    let js = if slope > 0.0 { jmin / slope } else { f64::INFINITY };
    let len = s[s.len() - 1];
    let cap = |d: f64| if js.is_finite() { (0.5 * js).powi(2) * (6.0 * d / js).powf(4.0 / 3.0) } else { f64::INFINITY };
    s.iter().zip(topp).map(|(&si, &x)| x.min(cap(si)).min(cap(len - si))).collect()
}

/// The jerk rows of every node on the stage after it (`right`) and before it (`left`).
fn jerk_rows(set: &ConstraintSet, nodes: &[Node], tight: &Tightening) -> (Vec<Vec<JerkRow>>, Vec<Vec<JerkRow>>) {
    let (mut right, mut left) = (Vec::with_capacity(nodes.len()), Vec::with_capacity(nodes.len()));
    let mut buf = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        for (side, out) in [(false, &mut right), (true, &mut left)] {
            set.jerk_rows(node, side, &mut buf);
            for r in buf.iter_mut() {
                r.limit *= tight.f[i][2];
            }
            out.push(buf.clone());
        }
    }
    (right, left)
}

/// The dense verification of a motion.
#[derive(Debug, Clone)]
struct Check {
    /// Extreme use of each limit.
    usage: Vec<LimitUsage>,
    /// For each entry of `usage`, the use of the same limit at rest at the same place (the gravity
    /// torque's; 0 for the kinematic limits): the part a time stretch leaves unchanged.
    rest: Vec<f64>,
    /// Per piece, the worst use of the limits of order 1, 2, 3 (velocity, acceleration, jerk).
    piece: Vec<[f64; 3]>,
    /// Per order, the worst use over the cycle.
    order: [f64; 3],
    /// The stretch applied by [`stretch_to_limits`].
    stretch: f64,
}

impl Check {
    /// The uniform stretch factor that would bring every use to ≤ 1 (`max_o use_o^{1/o}`).
    fn stretch_cost(&self) -> f64 {
        self.order.iter().enumerate().fold(1.0f64, |k, (o, &r)| k.max(r.powf(1.0 / (o + 1) as f64)))
    }
}

/// A verified TOPP-RA motion whose limits need at most this uniform stretch (0.1% of the cycle
/// time) is stretched rather than re-solved (the jerk stage accepts the same, `JERK_ACCEPT`).
const STRETCH_ACCEPT: f64 = 1.001;

/// Samples every piece of the motion at `rate_hz` (at least 4 intervals per piece, both piece
/// ends included) and measures the use of every limit.
fn verify(motion: &OptimalMotion, robot: &DeltaRobot, limits: &OptimalLimits, rate_hz: f64) -> Result<Check> {
    let law = motion.law();
    let door = motion.path();
    let mut ids: Vec<LimitId> = Vec::new();
    for j in 0..3 {
        ids.push(LimitId { quantity: Quantity::JointVelocity, joint: Some(j) });
        ids.push(LimitId { quantity: Quantity::JointAcceleration, joint: Some(j) });
        if limits.jerk.is_some() {
            ids.push(LimitId { quantity: Quantity::JointJerk, joint: Some(j) });
        }
        if limits.torque.is_some() {
            ids.push(LimitId { quantity: Quantity::JointTorque, joint: Some(j) });
        }
    }
    for (q, on) in
        [(Quantity::TcpSpeed, limits.tcp_speed), (Quantity::TcpAcceleration, limits.tcp_acceleration), (Quantity::TcpJerk, limits.tcp_jerk)]
    {
        if on.is_some() {
            ids.push(LimitId { quantity: q, joint: None });
        }
    }
    let mut usage: Vec<LimitUsage> = ids.iter().map(|&limit| LimitUsage { limit, used: 0.0, time: 0.0, s: 0.0, segment: "" }).collect();
    let mut rest_use = vec![0.0; ids.len()];
    let mut piece = vec![[0.0f64; 3]; law.pieces()];
    let mut order = [0.0f64; 3];
    let mut cur = DoorCursor::default();
    let ratio = |v: f64, b: Bounds| if v >= 0.0 { v / b.hi } else { v / b.lo };
    // Per limit at a sample: its use, its use at rest, and the ratio a stretch by k divides by
    // k^order (the use itself for the kinematic limits; (τ − c)/(limit − c) for torque).
    let (mut vals, mut rests, mut scaled) = (vec![0.0; ids.len()], vec![0.0; ids.len()], vec![0.0; ids.len()]);
    if !(law.duration() * rate_hz < 2e7) {
        return Err(Error::InvalidTask(format!(
            "the time-optimal profile degenerated (duration {} s): a limit holds the speed near zero somewhere on the path",
            law.duration()
        )));
    }
    for k in 0..law.pieces() {
        let h = law.piece_duration(k);
        let t0 = law.breakpoints()[k];
        let m = ((h * rate_hz).ceil() as usize).max(4);
        for i in 0..=m {
            let tau = h * i as f64 / m as f64;
            let st = law.on_piece(k, tau);
            let ms = motion.state(st, &mut cur);
            let t = t0 + tau;
            let jd =
                robot.joint_jerk(&ms.p, &ms.v, &ms.a, &ms.j).map_err(|e| e.context(format_args!("at t = {t:.6} s, s = {:.6} m", st.s)))?;
            if let Some(pos) = limits.position {
                check_position(&pos, &jd.theta, st.s, door)?;
            }
            let torque = match limits.torque {
                Some(tl) => {
                    let joints = crate::robot::kinematics::JointState { theta: jd.theta, omega: jd.d1, alpha: jd.d2 };
                    let at = |e: Error| e.context(format_args!("at t = {t:.6} s, s = {:.6} m", st.s));
                    let tau = tl.dynamics.torques_with_joints(robot, &ms.p, &ms.a, &joints).map_err(at)?;
                    let rest = tl.dynamics.static_torques(robot, &ms.p, &jd.theta).map_err(at)?;
                    Some((tl.range, tau, rest))
                }
                None => None,
            };
            rests.fill(0.0);
            let mut n = 0;
            for j in 0..3 {
                vals[n] = ratio(jd.d1[j], limits.velocity[j]);
                vals[n + 1] = ratio(jd.d2[j], limits.acceleration[j]);
                n += 2;
                if let Some(jk) = limits.jerk {
                    vals[n] = jd.d3[j].abs() / jk[j];
                    n += 1;
                }
                if let Some((range, tau, rest)) = torque {
                    let r = crate::limits::Range { lo: range[j].lo, hi: range[j].hi };
                    let upper = tau[j] >= r.mid();
                    vals[n] = r.usage(tau[j], upper);
                    rests[n] = r.usage(rest[j], upper);
                    let side = if tau[j] >= rest[j] { r.hi } else { r.lo };
                    scaled[n] = (tau[j] - rest[j]) / (side - rest[j]);
                    n += 1;
                }
            }
            for (v, lim) in [(ms.v.norm(), limits.tcp_speed), (ms.a.norm(), limits.tcp_acceleration), (ms.j.norm(), limits.tcp_jerk)] {
                if let Some(l) = lim {
                    vals[n] = v / l;
                    n += 1;
                }
            }
            for (i, u) in usage.iter_mut().enumerate() {
                let (v, q) = (vals[i], u.limit.quantity);
                let r = if q == Quantity::JointTorque { scaled[i] } else { v };
                let o = (q.order() - 1) as usize;
                piece[k][o] = piece[k][o].max(r);
                order[o] = order[o].max(r);
                if v > u.used {
                    *u = LimitUsage { limit: u.limit, used: v, time: t, s: st.s, segment: door.name_at(st.s) };
                    rest_use[i] = rests[i];
                }
            }
        }
    }
    Ok(Check { usage, rest: rest_use, piece, order, stretch: 1.0 })
}

/// The last resort: a uniform time stretch `t → k·t` that brings every measured use to ≤ 1
/// (velocity scales by 1/k, acceleration by 1/k², jerk by 1/k³, torque beyond its gravity part
/// by 1/k²).
fn stretch_to_limits(law: TimingLaw, check: &Check) -> (TimingLaw, Check) {
    let mut k = 1.0f64;
    for (o, &r) in check.order.iter().enumerate() {
        if r > 1.0 {
            k = k.max(r.powf(1.0 / (o + 1) as f64));
        }
    }
    if k <= 1.0 {
        return (law, check.clone());
    }
    let mut out = check.clone();
    out.stretch = k;
    for (u, &rest) in out.usage.iter_mut().zip(&check.rest) {
        u.used = rest + (u.used - rest) / k.powi(u.limit.quantity.order());
        u.time *= k;
    }
    for o in 0..3 {
        out.order[o] /= k.powi(o as i32 + 1);
    }
    (law.stretched(k), out)
}
