//! The time-optimal, jerk-limited planner along the door path: a second planner on the paper's
//! geometry, next to [`Trajectory::plan`](crate::planners::paper::Trajectory::plan), and a
//! guarantee: a motion for every task that is feasible at rest, every limit held on its exact
//! extremes, never slower than the paper's plan slowed to the same limits.
//!
//! 1. The [`DoorPath`] is discretised at N nodes ([`grid`]: segment joints are nodes; denser on the
//!    PH corners, at least 16 intervals on each, and near both ends), and at each node the joint
//!    angles' path derivatives θ', θ'', θ''' are computed analytically
//!    ([`DeltaRobot::joint_path_derivatives`]).
//! 2. The limits become rows linear in `x = ṡ²` and `u = s̈` ([`constraints`]), asymmetric ranges
//!    as they are.
//! 3. TOPP-RA ([`reachability`]) gives the time-optimal profile without jerk: its duration is the
//!    plan's `bound`. Without a jerk limit it is the plan, solved on a grid up to 8 times finer
//!    and made a law on the nodes ([`topp`]); with one, it seeds the jerk stage as solved on the
//!    nodes themselves.
//! 4. With a jerk limit, sequential LPs over `x` and `s̈` (from the TOPP-RA profile, or from a
//!    warm start: [`plan_time_optimal_from`]) with the jerk rows linearised
//!    conservatively at the nodes and halfway between them ([`jerk`], solved by the banded
//!    interior point of [`lp`]) give a profile with continuous, piecewise quadratic acceleration,
//!    turned into a C² timing law of septic pieces that keeps the profile's jerk at every node
//!    ([`profile`]). A round whose LP does not converge or whose profile degenerates is dropped;
//!    the best verified round is kept.
//! 5. Each profile is verified on a dense resample ([`verify`]); where a limit is exceeded between
//!    nodes, that node's limits are tightened and the stage re-solved. The resample also measures
//!    the uniform stretch a profile would need, by which the rounds are compared.
//! 6. The exact fit ([`crate::planners::fit`]) stretches the result uniformly in time until every
//!    limit, joint and TCP, holds on its exact extremes (the last resort for what the re-solves
//!    left, by exactly what the extremes need).
//! 7. The paper's plan slowed to the same limits ([`fallback`]) is returned instead when it is
//!    faster (or when the profile could not be made); a proof skips computing it when it cannot
//!    win.
//! 8. Next to the plan, [`bound`] gives a time no motion along the path within the limits can
//!    beat, jerk included: how far from the optimum the plan can be.
//!
//! Only what no timing can fix is refused: a point of the path out of reach or singular, a joint
//! position limit the path breaks, a torque limit that gravity alone breaks.

pub mod bound;
pub mod constraints;
pub mod fallback;
pub mod grid;
pub mod jerk;
pub mod lp;
pub mod profile;
pub mod reachability;
pub mod topp;
pub mod verify;
pub mod workspace;

use crate::error::{Error, Result};
use crate::limits::extremes::Extremes;
use crate::limits::{Limits, Margin, Quantity};
use crate::motion::Motion;
use crate::planners::any::AnyMotion;
use crate::planners::fit::{fit, torque_at_rest, Fitted};
use crate::robot::kinematics::DeltaRobot;
use crate::task::door::DoorPath;
use crate::task::pick_place::PickPlace;
use constraints::{ConstraintSet, Fit, Node, Row};
pub use profile::{MotionState, OptimalMotion, PathTime, ProfileCursor, TimingLaw};
use verify::{jerk_rows, mid_rows, node_rows, verify, Tightening};

/// Fewest grid nodes the planner takes.
pub const MIN_NODES: usize = 8;
/// Most grid nodes the planner takes.
pub const MAX_NODES: usize = 100_000;

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalOptions {
    /// Grid nodes along the path (8 to 100 000).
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
    /// Compute [`OptimalPlan::lower_bound`] with the plan (NaN otherwise: [`lower_bound`] computes
    /// it on demand, ~1 ms).
    pub lower_bound: bool,
}

impl Default for OptimalOptions {
    fn default() -> Self {
        OptimalOptions { nodes: 300, max_rounds: 8, verify_rate_hz: 10_000.0, max_refinements: 4, lp_tolerance: 1e-8, lower_bound: false }
    }
}

impl OptimalOptions {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if !(MIN_NODES..=MAX_NODES).contains(&self.nodes) {
            return Err(Error::InvalidInput(format!("nodes must be between {MIN_NODES} and {MAX_NODES}, got {}", self.nodes)));
        }
        if !(self.verify_rate_hz.is_finite() && self.verify_rate_hz > 0.0 && self.verify_rate_hz <= 1e6) {
            return Err(Error::InvalidInput(format!("verify_rate_hz must be a number in (0, 1e6] Hz, got {}", self.verify_rate_hz)));
        }
        if !(self.lp_tolerance.is_finite() && self.lp_tolerance > 0.0 && self.lp_tolerance < 1e-2) {
            return Err(Error::InvalidInput(format!("lp_tolerance must be in (0, 0.01), got {}", self.lp_tolerance)));
        }
        if self.max_rounds == 0 || self.max_rounds > 100 || self.max_refinements > 100 {
            return Err(Error::InvalidInput(format!(
                "max_rounds must be in 1..=100 and max_refinements in 0..=100, got {} and {}",
                self.max_rounds, self.max_refinements
            )));
        }
        Ok(())
    }
}

/// Which motion the planner returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Planner {
    /// The time-optimal profile.
    TimeOptimal,
    /// The paper's plan at `p1`, slowed uniformly by `stretch` to the limits: it was faster.
    PaperSlowed {
        /// The plan's p1 (= p2).
        p1: f64,
    },
}

impl Planner {
    /// "time-optimal" or "paper, time-scaled to the limits".
    pub fn name(&self) -> &'static str {
        match self {
            Planner::TimeOptimal => "time-optimal",
            Planner::PaperSlowed { .. } => "paper, time-scaled to the limits",
        }
    }
}

/// The result of [`plan_time_optimal`].
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalPlan {
    /// The motion: the time-optimal profile along the door path, or the slowed paper plan.
    pub motion: AnyMotion,
    /// Which of the two.
    pub planner: Planner,
    /// Cycle time (s).
    pub duration: f64,
    /// The time-optimal duration without the jerk limit (the TOPP-RA profile, fitted to the
    /// limits: on the finer grid of [`topp`] without a jerk limit, on the planner's grid with one;
    /// NaN when the profile could not be made).
    pub bound: f64,
    /// No motion along this path within these limits, jerk included, is shorter than this
    /// ([`bound::lower_bound`]); NaN unless [`OptimalOptions::lower_bound`] asked for it.
    pub lower_bound: f64,
    /// The most-used limit (the one that binds).
    pub binding: Margin,
    /// Every limit's margin on the exact extremes of the returned motion.
    pub margins: Vec<Margin>,
    /// The exact extremes of the returned motion (every limited quantity; θ, θ̇, θ̈ always).
    pub extremes: Extremes,
    /// SLP rounds of the jerk stage (0 without a jerk limit).
    pub iterations: usize,
    /// Interior-point iterations over all LPs.
    pub lp_iterations: usize,
    /// Tighten-and-re-solve rounds after the dense verification.
    pub refinements: usize,
    /// The uniform time stretch the exact fit applied to the profile after the jerk stage (the
    /// fallback's own stretch when it was returned).
    pub stretch: f64,
    /// True when jerk (joint or TCP) is limited.
    pub jerk_limited: bool,
}

/// No motion of `task` along its door path within `limits` on `robot`, jerk included, is shorter
/// than this ([`bound::lower_bound`]).
pub fn lower_bound(task: &PickPlace, robot: &DeltaRobot, limits: &Limits) -> Result<f64> {
    bound::lower_bound(&DoorPath::new(task)?, robot, limits)
}

/// Why the profile stage gave no profile.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// A property of the path that no timing fixes (unreachable, singular, a position limit or a
    /// torque limit at rest broken).
    Infeasible(Error),
    /// The numerical stages failed; the fallback may still plan the task.
    Numerical(String),
}

/// The profile stage's result.
struct Profile {
    law: TimingLaw,
    bound: f64,
    iterations: usize,
    lp_iterations: usize,
    refinements: usize,
}

/// Plans the fastest motion of `task` along its door path under `limits` on `robot` (see the
/// module docs).
///
/// Errors: `InvalidInput` for malformed options; `InvalidTask` when the path breaks a limit even at
/// rest (a position limit, a torque limit that gravity reaches), naming the limit, the joint and
/// the place along the path; kinematic errors (`Unreachable`, `Singular`) with the place.
pub fn plan_time_optimal(task: &PickPlace, robot: &DeltaRobot, limits: &Limits, options: &OptimalOptions) -> Result<OptimalPlan> {
    plan_time_optimal_from(task, robot, limits, options, None)
}

/// [`plan_time_optimal`], with the jerk stage's rounds started from `warm`, a time-optimal
/// motion of a path like this one (a re-plan to a target a few millimetres away, or of the same
/// move on a coarser grid): its speed profile, mapped onto this path segment by segment, is the
/// first round's linearisation point, so the rounds start near their end instead of at the
/// TOPP-RA envelope. Every guarantee of [`plan_time_optimal`] holds whatever `warm` is; one whose
/// profile here is more than `WARM_SLOW` (1.5) times slower than the TOPP-RA profile is not used,
/// and `None`, or a problem without a jerk limit, is [`plan_time_optimal`].
pub fn plan_time_optimal_from(
    task: &PickPlace,
    robot: &DeltaRobot,
    limits: &Limits,
    options: &OptimalOptions,
    warm: Option<&OptimalMotion>,
) -> Result<OptimalPlan> {
    options.check()?;
    let jerk_limited = limits.limits_jerk();
    check_memory(options.nodes, jerk_limited)?;
    let door = DoorPath::new(task)?;
    let (profile, fitted) = match profile(task, &door, robot, limits, options, warm) {
        Ok(p) => {
            let motion = AnyMotion::Optimal(OptimalMotion::new(*task, door, p.law.clone()));
            let f = fit(motion, robot, limits)?;
            (Some(p), Some(f))
        }
        Err(Failure::Infeasible(e)) => return Err(e),
        Err(Failure::Numerical(_)) => (None, None),
    };
    let lower_bound = if options.lower_bound { bound::lower_bound(&door, robot, limits)? } else { f64::NAN };
    let fallback = match &fitted {
        Some(f) if fallback::floor(task, robot, limits).is_none_or(|fl| f.motion.duration() <= fl * (1.0 - 1e-9)) => None,
        _ => fallback::paper_fallback(task, robot, limits)?,
    };
    let (planner, chosen): (Planner, Fitted<AnyMotion>) = match (fitted, fallback) {
        (Some(f), Some(fb)) if fb.fitted.motion.duration() < f.motion.duration() => (Planner::PaperSlowed { p1: fb.p1 }, fb.fitted),
        (Some(f), _) => (Planner::TimeOptimal, f),
        (None, Some(fb)) => (Planner::PaperSlowed { p1: fb.p1 }, fb.fitted),
        (None, None) => {
            return Err(Error::InvalidTask(
                "no motion could be planned: the time-optimal profile failed numerically and the paper's plan cannot be made for \
                 this task (e.g. its straight top is too short for horizontal_accel, eq. 43); please report this task"
                    .into(),
            ))
        }
    };
    let p = profile.as_ref();
    let duration = crate::motion::Motion::duration(&chosen.motion);
    Ok(OptimalPlan {
        binding: chosen.binding(),
        planner,
        duration,
        // Without jerk the profile is the TOPP-RA one: its fitted duration is the bound.
        bound: if !jerk_limited && planner == Planner::TimeOptimal { duration } else { p.map_or(f64::NAN, |p| p.bound) },
        lower_bound,
        margins: chosen.margins,
        extremes: chosen.extremes,
        iterations: p.map_or(0, |p| p.iterations),
        lp_iterations: p.map_or(0, |p| p.lp_iterations),
        refinements: p.map_or(0, |p| p.refinements),
        stretch: chosen.stretch,
        jerk_limited,
        motion: chosen.motion,
    })
}

/// The profile stage: TOPP-RA, then the jerk stage, each verified on the dense resample (steps
/// 1-5 of the module docs).
fn profile(
    task: &PickPlace,
    door: &DoorPath,
    robot: &DeltaRobot,
    limits: &Limits,
    options: &OptimalOptions,
    warm: Option<&OptimalMotion>,
) -> std::result::Result<Profile, Failure> {
    let s = grid::grid(door, options.nodes);
    let nodes = grid::nodes(door, robot, &s, limits).map_err(Failure::Infeasible)?;
    let n = s.len() - 1;
    let mut lp_iterations = 0;
    let motion = |law: &TimingLaw| OptimalMotion::new(*task, *door, law.clone());

    // TOPP-RA, verified and tightened where the limits break between nodes: on the finer grid
    // when it is the plan; on the planner's grid when it seeds the jerk stage (a seed from the
    // finer grid moves the jerk stage's result by −4 to +0.6 % per task, −0.01 % on average, for
    // ~1.3 ms more: BENCHMARKS.md).
    let no_jerk = limits.without_jerk();
    let split = if limits.limits_jerk() { 1 } else { topp::split(n) };
    let grid = grid::Grid { door, robot, limits: &no_jerk, s: &s, nodes: &nodes };
    let topp = topp::topp(task, &grid, split, options.verify_rate_hz, options.max_refinements)?;
    let refinements = topp.refinements;
    // The stretch the check measures sets the bound; the law itself goes unstretched to the exact
    // fit, which stretches it by what the exact extremes need (the check samples, so its estimate
    // can be slightly off either way).
    let bound = topp.law.duration() * topp.check.stretch_cost();
    if !limits.limits_jerk() {
        return Ok(Profile { law: topp.law, bound, iterations: 0, lp_iterations, refinements });
    }

    // The jerk stage, seeded by the TOPP-RA profile: one SLP round at a time, each followed by the
    // dense verification. A round whose profile breaks a limit between the nodes tightens those
    // nodes before the next round, so the re-solve after a tightening is also the next SLP round
    // (one LP fewer than converging first and re-solving after). The stage ends when a verified
    // round no longer shortens the cycle by 5e-4 or, after the first, moved the profile by less
    // than `CONVERGED_MOVE`, or after `max_rounds + max_refinements` rounds.
    // A verified profile that needs at most the uniform stretch `JERK_ACCEPT` is stretched rather
    // than re-solved. A round without a usable LP point, or whose profile degenerates, ends the
    // stage with the best round so far.
    let set = ConstraintSet::new(limits, Fit::Inside, true);
    let mut tight = Tightening::new(n + 1);
    let (mut rounds, mut jrefine) = (0, 0);
    let mids = grid::midpoints(door, robot, &s, limits).map_err(Failure::Infeasible)?;
    // The linearisation point of the first round and the previous round's s̈: the TOPP-RA
    // envelope, or a warm start's profile (then the first round is a round like the others).
    // A warm start slower than `WARM_SLOW` times the TOPP-RA profile is no start near the
    // optimum (a round raises ṡ² by at most a quarter): the rounds start from the envelope.
    let warm = warm.and_then(|m| warm_seed(m, door, &s)).filter(|(x, u)| jerk::duration(&s, x, u) <= WARM_SLOW * topp.law.duration());
    let from_seed = warm.is_none();
    let (mut seed, mut seed_u) = warm.unwrap_or_else(|| (start_seed(&s, &topp.x, &nodes, limits), vec![0.0; n + 1]));
    // The best round so far and its duration after its stretch.
    let mut best: Option<(TimingLaw, f64)> = None;
    // The duration (after its stretch) of the best round that needed at most JERK_ACCEPT.
    let mut best_ok = f64::INFINITY;
    // Whether the LPs hold x ≥ 0 at the stages' quarter points ([`jerk::JerkProblem::positive`]):
    // only after a first round whose profile stopped between the nodes (no other plan changes).
    let mut positive = false;
    loop {
        let rows = node_rows(&set, &nodes, &tight);
        let (right, left) = jerk_rows(&set, &nodes, &tight);
        let (mid_rows, mid_jerk) = mid_rows(&set, &mids, &tight);
        let problem =
            jerk::JerkProblem { s: &s, rows: &rows, right: &right, left: &left, mid_rows: &mid_rows, mid_jerk: &mid_jerk, positive };
        let sol = jerk::jerk_limited(&problem, &seed, &seed_u, rounds == 0 && from_seed, 1, options.lp_tolerance);
        // How far the round moved the profile from where its rows were linearised.
        let moved = seed[1..n].iter().zip(&sol.x[1..n]).map(|(a, b)| (a - b).abs() / a.abs().max(f64::MIN_POSITIVE)).fold(0.0f64, f64::max);
        rounds += 1;
        lp_iterations += sol.lp_iterations;
        let last_round = rounds >= options.max_rounds + options.max_refinements;
        if !sol.feasible {
            if best.is_some() || last_round {
                break;
            }
            (seed, seed_u) = (sol.x, sol.u);
            continue;
        }
        // The best round so far after its stretch: a round more than `DEGENERATE` times slower
        // can never replace it, and verifying it would cost that many times more samples (a
        // near-stop round of 500 s is 5·10⁶ samples at 10 kHz): it is a degenerate round.
        let best_t = best.as_ref().map_or(f64::INFINITY, |&(_, t)| t);
        let round = TimingLaw::hermite(&s, &sol.x, &sol.u).map_err(|e| Failure::Numerical(e.message().to_string())).and_then(|law| {
            if law.duration() > DEGENERATE * best_t {
                return Err(Failure::Numerical(format!("a round {:.3e} s long against {best_t:.3e} s so far", law.duration())));
            }
            let check = verify(&motion(&law), robot, limits, &nodes, options.verify_rate_hz)?;
            Ok((law, check))
        });
        let (law, check) = match round {
            Ok(r) => r,
            Err(Failure::Infeasible(e)) => return Err(Failure::Infeasible(e)),
            // A first round whose profile stops between the nodes (seen where a speed limit far
            // below what the other limits allow leaves s̈ free: BENCHMARKS.md, "A velocity-only
            // override"): the same round again with x ≥ 0 at the quarter points.
            Err(Failure::Numerical(_)) if best.is_none() && !positive && !last_round => {
                positive = true;
                continue;
            }
            // A degenerate round: keep what the earlier rounds gave.
            Err(Failure::Numerical(_)) => break,
        };
        let cost = check.stretch_cost();
        let t = law.duration() * cost;
        (seed, seed_u) = (sol.x, sol.u);
        let ok = cost <= JERK_ACCEPT;
        let improved = t < best_ok * (1.0 - 5e-4);
        // Keep the fastest profile after its stretch (a tightened round may be slower).
        if best.is_none() || t < best_t {
            best = Some((law, t));
        }
        if ok {
            best_ok = best_ok.min(t);
            // Converged: no gain, or (after a first round from the TOPP-RA envelope) a round
            // that moved no node's ṡ² by `CONVERGED_MOVE`.
            if !improved || ((rounds > 1 || !from_seed) && moved < CONVERGED_MOVE) {
                break;
            }
        } else if !(t < best_ok) || jrefine >= options.max_refinements {
            // The rounds got worse than a verified profile, even stretched (or the tightenings are
            // used up): keep the best. A round that breaks a limit between the nodes but beats
            // the verified profile after its stretch is tightened and re-solved: the rounds are
            // still gaining (a round's trust region holds each node within a quarter of ṡ²).
            break;
        } else {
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
        if last_round {
            break;
        }
    }
    let Some((law, _)) = best else {
        return Err(Failure::Numerical("the jerk stage found no feasible profile".into()));
    };
    Ok(Profile { law, bound, iterations: rounds, lp_iterations, refinements: refinements + jrefine })
}

/// Memory a plan takes per grid node at its peak (bytes): the jerk stage's LP rows and their
/// interior-point state (~33 rows a node, ~15 KB a node measured at 5 000 and 20 000 nodes), and
/// without jerk the TOPP-RA passes on the finer grid (~3 KB), each with a third more for margin.
const BYTES_PER_NODE: [usize; 2] = [4_000, 20_000];

/// [`Error::Resource`] when a plan on `nodes` nodes would need more memory than can be allocated,
/// before any of it is: a plan's allocations are not fallible one by one, and an allocation that
/// fails aborts the process. The probe (the whole estimate at once, released at once) fails where
/// the address space is capped (`ulimit -v`, a 32-bit target); under an overcommitting kernel it
/// succeeds and the plan's real peak, a fraction of it, decides.
fn check_memory(nodes: usize, jerk_limited: bool) -> Result<()> {
    let bytes = nodes.saturating_mul(BYTES_PER_NODE[usize::from(jerk_limited)]);
    crate::error::try_vec::<u8>(
        bytes,
        || format!("the rows and passes of a time-optimal plan on {nodes} nodes{}", if jerk_limited { " with a jerk limit" } else { "" }),
        "plan on fewer nodes (the default 300 needs a few megabytes)",
    )
    .map(drop)
}

/// A verified jerk-stage round (after the first) whose LP moved no node's `ṡ²` by more than this
/// share from where its rows were linearised ends the stage. Over the 213 jerk-limited tasks of
/// `planner_ab -- rand 300` (where it was chosen), the round after such a one never gained more
/// than 0.033 %, and over the next 281 (`rand 700`) 0.076 % at most, 0.001 % on average, while a
/// sixth of the LP iterations are saved (BENCHMARKS.md). The stage's own stop asks 0.05 % of a
/// round.
const CONVERGED_MOVE: f64 = 0.05;

/// A jerk-stage round this many times slower than the best round so far is degenerate (module
/// docs, step 4): it is dropped unverified.
const DEGENERATE: f64 = 2.0;

/// A verified TOPP-RA motion whose limits need at most this uniform stretch (0.05% of the cycle
/// time) is stretched rather than re-solved (a re-solve on the finer grid of [`topp`] costs a
/// reachability pass over ~2400 stages and a check, ~0.7 ms; the jerk stage's are LPs:
/// `JERK_ACCEPT`).
const STRETCH_ACCEPT: f64 = 1.0005;

/// A verified jerk-stage round whose limits need at most this uniform stretch (0.1 % of the cycle
/// time) is stretched rather than re-solved: a re-solve is an LP of ~20 interior-point iterations,
/// and its tightening can cost more than it saves. Accepting 0.03 % instead made all of 213
/// random tasks shorter than (or as short as) the stage with a constant `u'` per stage made them,
/// where 0.1 % leaves 5 up to 0.04 % longer; but two of a campaign's 103 tasks came out 0.65 % and
/// 1.2 % longer than at 0.1 % (tightenings that compound; measured before a failing round that
/// beats the verified one went on), for 5 % more planning time (BENCHMARKS.md).
const JERK_ACCEPT: f64 = 1.001;

/// The failure for a TOPP-RA pass that found no feasible profile: a row broken at rest (a torque
/// limit that gravity reaches: no timing fixes it), else numerical.
fn infeasible_at<R: AsRef<[Row]>>(door: &DoorPath, s: &[f64], rows: &[R], limits: &Limits) -> Failure {
    for (i, rs) in rows.iter().enumerate() {
        for r in rs.as_ref() {
            if !(r.lo <= 0.0 && r.hi >= 0.0) {
                let at = format!("s = {:.6} m (segment {})", s[i], door.name_at(s[i]));
                if let (Quantity::Torque, Some(j), Some(d), Some(range)) =
                    (r.limit.quantity, r.limit.joint, limits.dynamics.as_ref(), limits.joint.get(Quantity::Torque))
                {
                    // The row is lo − c ≤ a·u + b·x ≤ hi − c, so the gravity torque is c = lo − row.lo.
                    let rest = range[j].lo - r.lo;
                    let upper = rest > range[j].hi;
                    return Failure::Infeasible(torque_at_rest(j, rest, range[j].side(upper), upper, &at, d));
                }
                return Failure::Infeasible(Error::InvalidTask(format!("the {} is broken even at rest at {at}", r.limit)));
            }
        }
    }
    Failure::Numerical("no feasible time parameterisation was found (numerical failure of the reachability pass)".to_string())
}

/// A warm start whose profile takes longer than this many times the TOPP-RA profile's duration
/// is not used ([`plan_time_optimal_from`]): from a profile 1.5 times too slow the rounds need
/// four trust-region steps to reach the optimum, from 3 times ten (more than their budget).
const WARM_SLOW: f64 = 1.5;

/// A warm start's `(ṡ², s̈)` at the nodes `s` of `door`: its law's states at its piece starts (its
/// nodes), interpolated linearly, each segment of `door` mapped onto the same segment of the warm
/// start's path by its share of the segment (a move to a target a little further has a longer
/// top, the same legs and corners: the slow-downs stay on the corners). `None` for a path of other
/// segments, or a law with a state that is not finite.
fn warm_seed(m: &OptimalMotion, door: &DoorPath, s: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let (law, own) = (m.law(), m.path());
    let pieces = law.pieces();
    if pieces < 3 || own.names() != door.names() {
        return None;
    }
    let at: Vec<PathTime> =
        (0..=pieces).map(|k| if k < pieces { law.on_piece(k, 0.0) } else { law.on_piece(k - 1, law.piece_duration(k - 1)) }).collect();
    if !at.iter().all(|p| p.s.is_finite() && p.sd.is_finite() && p.sdd.is_finite()) {
        return None;
    }
    let (from, to) = (door.joints(), own.joints());
    let (mut x, mut u) = (Vec::with_capacity(s.len()), Vec::with_capacity(s.len()));
    let mut k = 0;
    for &si in s {
        let seg = door.segment_at(si);
        let share = if from[seg + 1] > from[seg] { (si - from[seg]) / (from[seg + 1] - from[seg]) } else { 0.0 };
        let so = to[seg] + share.clamp(0.0, 1.0) * (to[seg + 1] - to[seg]);
        while k + 2 < at.len() && at[k + 1].s < so {
            k += 1;
        }
        let (a, b) = (&at[k], &at[k + 1]);
        let w = if b.s > a.s { ((so - a.s) / (b.s - a.s)).clamp(0.0, 1.0) } else { 0.0 };
        x.push((a.sd * a.sd + w * (b.sd * b.sd - a.sd * a.sd)).max(0.0));
        u.push(a.sdd + w * (b.sdd - a.sdd));
    }
    let last = s.len() - 1;
    (x[0], x[last], u[0], u[last]) = (0.0, 0.0, 0.0, 0.0);
    Some((x, u))
}

/// The linearisation point of the first SLP round: the TOPP-RA profile, capped near both ends by
/// a constant-jerk start from rest, `x = (j/2)²(6d/j)^{4/3}` at distance `d` from the end with the
/// path jerk `j = min J / max |θ'|` (TOPP-RA's `x ∝ d` there is far above any jerk-limited speed,
/// and one round can raise a linearisation point only threefold).
fn start_seed(s: &[f64], topp: &[f64], nodes: &[Node], limits: &Limits) -> Vec<f64> {
    let jmin = limits.joint.get(Quantity::Jerk).map_or(f64::INFINITY, |r| r.iter().fold(f64::INFINITY, |a, b| a.min(b.inner_magnitude())));
    let slope = nodes.iter().flat_map(|n| n.joint.d1.iter().map(|v| v.abs())).fold(0.0f64, f64::max);
    let js = match limits.tcp.jerk {
        Some(tj) => (if slope > 0.0 { jmin / slope } else { f64::INFINITY }).min(tj),
        None if slope > 0.0 => jmin / slope,
        None => f64::INFINITY,
    };
    let len = s[s.len() - 1];
    let cap = |d: f64| if js.is_finite() { (0.5 * js).powi(2) * (6.0 * d / js).powf(4.0 / 3.0) } else { f64::INFINITY };
    s.iter().zip(topp).map(|(&si, &x)| x.min(cap(si)).min(cap(len - si))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid whose plan cannot be allocated is a Resource error naming the grid and the fix, not
    /// an abort (the address-space-capped case runs in tests/test_hostile_input.py); the default
    /// grid passes the check.
    #[test]
    fn a_grid_too_large_for_memory_is_a_resource_error() {
        match check_memory(usize::MAX / 4, true) {
            Err(Error::Resource(m)) => assert!(m.contains("nodes with a jerk limit") && m.contains("fewer nodes"), "{m}"),
            other => panic!("expected a Resource error, got {other:?}"),
        }
        check_memory(OptimalOptions::default().nodes, true).unwrap();
        check_memory(MAX_NODES, false).unwrap();
    }
}
