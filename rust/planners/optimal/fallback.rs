//! The paper's plan slowed uniformly to the limits: what every time-optimal plan is held against.
//!
//! Any paper plan meets every limit once slowed enough (a time stretch scales every rate,
//! acceleration and jerk down, and the torque towards its gravity part), so for every task that is
//! feasible at rest this is a valid motion; the planner returns it when the time-optimal profile
//! is slower (or fails). A paper plan `k` times slower is the same plan with both task
//! accelerations divided by `k²` ([`Trajectory::stretched`]), so the fallback is itself a paper
//! plan ("paper, time-scaled").
//!
//! Which paper plan: the paper optimiser's p1 under every limit but jerk ([`optimize_p1`], the
//! least-violating p1 when none meets them), and the best p1 of a golden-section search over
//! [`DEFAULT_BOUNDS`], each slowed to every limit ([`fit`]). A proof skips the search when it
//! cannot win ([`floor`]): only the PH phases depend on p1, so the stretch `k(p1)` the plan needs is
//! at least `k_lines`, the stretch its straight-line phases alone need (from attained samples), and
//! at least `c·p1`, what the middle of each corner needs, where the speed is exactly `p1·V` and the
//! path acceleration zero (eq. 37/39), so the joint rate is `θ'·p1·V`, the joint acceleration
//! `θ''·(p1·V)²` and the TCP speed and acceleration alike. With `T_all(p1)` falling in p1 (eq. 44 /
//! 47), every slowed plan lasts at least `min_i T_all(p_{i+1})·max(k_lines, c·p_i)` over a grid
//! `p_i` of the bounds. A torque limit enters alike: under a stretch `k` the torque is
//! `c + (τ − c)/k²` (`c` the gravity torque, [`crate::planners::fit`]), so a sample needs
//! `k² ≥ (τ − c)/(limit − c)`, and the middle of a corner, where `τ − c = b·ṡ²` (the `ṡ²` row of
//! [`crate::robot::dynamics::TorqueRows`], `s̈ = 0`), `k ≥ p1·V·√(b/(limit − c))`.

use crate::error::Result;
use crate::limits::{Limits, Quantity, Range};
use crate::motion::{Cursor, Motion};
use crate::planners::any::AnyMotion;
use crate::planners::fit::{fit, Fitted};
use crate::planners::paper::optimize::{optimize_p1, DEFAULT_BOUNDS};
use crate::planners::paper::Trajectory;
use crate::robot::kinematics::DeltaRobot;
use crate::task::pick_place::PickPlace;

/// Samples per straight-line phase of the floor.
const FLOOR_SAMPLES: usize = 128;
/// Evaluations of the golden-section search over p1.
const GOLDEN_STEPS: usize = 12;

/// The slowed paper plan and the p1 it runs at.
#[derive(Debug, Clone)]
pub struct PaperFallback {
    /// The plan, fitted to every limit.
    pub fitted: Fitted<AnyMotion>,
    /// Its p1 (= p2).
    pub p1: f64,
}

/// Points of the p1 grid of the [`floor`].
const FLOOR_GRID: usize = 256;

/// A lower bound on the duration of the paper plan at any p1 in [`DEFAULT_BOUNDS`] slowed to
/// `limits` (see the module docs); `None` when the paper plan cannot be made for the task.
pub fn floor(task: &PickPlace, robot: &DeltaRobot, limits: &Limits) -> Option<f64> {
    let (lo, hi) = DEFAULT_BOUNDS;
    let top = Trajectory::plan(task, hi, hi).ok()?;
    let door = top.door();
    let mut k_lines = 1.0f64;
    let mut c = 0.0f64;
    let mut cur = Cursor::default();
    let mut t_lines = top.duration();
    // Each corner's (length, V at its ends): its duration is l/((7 + 8p1)/15·V) (eq. 37/39).
    let mut corners: Vec<(f64, f64)> = Vec::new();
    let stretch_of =
        |q: Quantity, ch: usize, v: f64| -> f64 { limits.range(q, ch).map_or(0.0, |r| r.usage(v, v >= 0.0).powf(1.0 / q.order() as f64)) };
    let torque = match (limits.joint.get(Quantity::Torque), limits.dynamics) {
        (Some(r), Some(d)) => Some((r, d)),
        _ => None,
    };
    for ph in top.phases() {
        if door.is_curved(ph.segment) {
            t_lines -= ph.duration();
            let v_end = ph.start_speed();
            corners.push((ph.length, v_end));
            // The middle of the corner at unit speed ṡ = 1 and s̈ = 0: the stretch a speed p1·V
            // needs is p1·V times these (the rates scale with ṡ, the accelerations with ṡ²).
            let q = door.eval_on(ph.segment, ph.local_s + 0.5 * ph.length, &mut Default::default());
            let d = robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3).ok()?;
            let mut unit = 0.0f64;
            for j in 0..3 {
                unit = unit.max(stretch_of(Quantity::Velocity, j, d.d1[j])).max(stretch_of(Quantity::Acceleration, j, d.d2[j]));
            }
            unit = unit.max(stretch_of(Quantity::TcpSpeed, 0, 1.0)).max(stretch_of(Quantity::TcpAcceleration, 0, q.d2.norm()));
            if let Some((range, dynamics)) = torque {
                let rows = dynamics.torque_rows(robot, &q.p, &q.d1, &q.d2).ok()?;
                for j in 0..3 {
                    unit = unit.max(torque_stretch(rows.b[j], rows.c[j], range[j])?.sqrt());
                }
            }
            c = c.max(v_end * unit);
            continue;
        }
        for i in 0..FLOOR_SAMPLES {
            // Inside the phase: its end is the next (p1-dependent) phase's start.
            let t = ph.start_time + ph.duration() * i as f64 / FLOOR_SAMPLES as f64;
            let st = top.at_time_with(t, &mut cur).ok()?;
            let j = top.jerk_at(t, &mut cur).ok()?.unwrap_or_default();
            let d = robot.joint_jerk(&st.p, &st.v, &st.a, &j).ok()?;
            let mut take = |q: Quantity, values: [f64; 3]| {
                for (ch, v) in values.iter().enumerate().take(q.channels()) {
                    k_lines = k_lines.max(stretch_of(q, ch, *v));
                }
            };
            take(Quantity::Velocity, d.d1.into());
            take(Quantity::Acceleration, d.d2.into());
            take(Quantity::Jerk, d.d3.into());
            take(Quantity::TcpSpeed, [st.v.norm(), 0.0, 0.0]);
            take(Quantity::TcpAcceleration, [st.a.norm(), 0.0, 0.0]);
            take(Quantity::TcpJerk, [j.norm(), 0.0, 0.0]);
            if let Some((range, dynamics)) = torque {
                let tau = dynamics.torques(robot, &st.p, &st.v, &st.a).ok()?;
                let rest = dynamics.static_torques(robot, &st.p, &d.theta).ok()?;
                for j in 0..3 {
                    k_lines = k_lines.max(torque_stretch(tau[j] - rest[j], rest[j], range[j])?.sqrt());
                }
            }
        }
    }
    let t_all = |p1: f64| t_lines.max(0.0) + corners.iter().map(|&(l, v)| l / ((7.0 + 8.0 * p1) / 15.0 * v)).sum::<f64>();
    let grid = |i: usize| lo + (hi - lo) * i as f64 / FLOOR_GRID as f64;
    Some((0..FLOOR_GRID).map(|i| t_all(grid(i + 1)) * k_lines.max(c * grid(i))).fold(f64::INFINITY, f64::min))
}

/// The least `k²` that brings a torque `rest + inertial` inside `range` ([`Range::stretch_squared`]);
/// `None` when gravity alone breaks the limit (no stretch helps: the floor is then unknown, and
/// the fallback reports the error).
fn torque_stretch(inertial: f64, rest: f64, range: Range) -> Option<f64> {
    let k2 = range.stretch_squared(inertial, rest);
    (k2.is_finite() && k2 >= 0.0).then_some(k2)
}

/// The best slowed paper plan (see the module docs); `None` when the paper's plan cannot be made
/// for the task (e.g. a top too short for its `horizontal_accel`, eq. 43).
///
/// Errors: what no timing can fix (a position limit the path breaks, a torque limit broken at
/// rest), and kinematic errors of the path.
pub fn paper_fallback(task: &PickPlace, robot: &DeltaRobot, limits: &Limits) -> Result<Option<PaperFallback>> {
    let Ok(_) = Trajectory::plan(task, DEFAULT_BOUNDS.1, DEFAULT_BOUNDS.1) else { return Ok(None) };
    let slowed = |p1: f64| -> Result<Option<Fitted<AnyMotion>>> {
        let Ok(traj) = Trajectory::plan(task, p1, p1) else { return Ok(None) };
        fit(AnyMotion::Paper(traj), robot, limits).map(Some)
    };
    let mut best: Option<PaperFallback> = None;
    let mut consider = |p1: f64, f: Option<Fitted<AnyMotion>>| {
        if let Some(f) = f {
            if best.as_ref().is_none_or(|b| f.motion.duration() < b.fitted.motion.duration()) {
                best = Some(PaperFallback { fitted: f, p1 });
            }
        }
    };
    // The paper optimiser's p1 without the jerk limits.
    let search = optimize_p1(task, robot, &limits.without_jerk(), DEFAULT_BOUNDS, FIT_RATE)?;
    let p_opt = search.p1.unwrap_or(search.least_p1);
    consider(p_opt, slowed(p_opt)?);
    // Golden-section search of the slowed duration over the bounds.
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = DEFAULT_BOUNDS;
    let duration = |f: &Option<Fitted<AnyMotion>>| f.as_ref().map_or(f64::INFINITY, |f| f.motion.duration());
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let mut fc = slowed(c)?;
    let mut fd = slowed(d)?;
    for _ in 0..GOLDEN_STEPS.saturating_sub(2) {
        if duration(&fc) <= duration(&fd) {
            b = d;
            let (pd, old) = (c, fd.take());
            consider(d, old);
            (d, fd) = (pd, fc.take());
            c = b - g * (b - a);
            fc = slowed(c)?;
        } else {
            a = c;
            let (pc, old) = (d, fc.take());
            consider(c, old);
            (c, fc) = (pc, fd.take());
            d = a + g * (b - a);
            fd = slowed(d)?;
        }
    }
    consider(c, fc);
    consider(d, fd);
    Ok(best)
}

/// The controller rate of the optimiser's limit checks (Hz).
const FIT_RATE: f64 = crate::planners::fit::FIT_RATE_HZ;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::JointLimits;
    use crate::robot::dynamics::{DeltaDynamics, CODOUREY_SPLIT};
    use nalgebra::Vector3;

    /// The paper's Case 1 cell under joint limits and, when `torque` is given, a symmetric torque
    /// limit on a light arm.
    fn cell(torque: Option<f64>) -> (PickPlace, DeltaRobot, Limits) {
        let h = std::f64::consts::FRAC_PI_2;
        let t = std::f64::consts::TAU / 3.0;
        let robot = DeltaRobot::new(0.150, 0.051, 0.325, 0.800, [h, h + t, h + 2.0 * t]).unwrap();
        let task = PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap();
        let mut j = JointLimits::symmetric(std::f64::consts::TAU, 4.0, 70.0).unwrap();
        let dynamics = torque.map(|tau| {
            j.set(Quantity::Torque, Some([Range { lo: -tau, hi: tau }; 3])).unwrap();
            DeltaDynamics::new(0.02, 0.4, 0.12, 0.05, 0.2, 0.3, 0.1, CODOUREY_SPLIT, 9.81).unwrap()
        });
        let limits = Limits::new(j, crate::limits::CartesianLimits::default(), dynamics).unwrap();
        (task, robot, limits)
    }

    /// The floor stays below every slowed paper plan, and a torque limit that binds raises it (so
    /// the time-optimal plans of torque-limited tasks skip the fallback's search): without the
    /// torque term the floor would stay at the kinematic one.
    #[test]
    fn the_floor_bounds_the_fallback_with_torque() {
        let (task, robot, free) = cell(None);
        let kinematic = floor(&task, &robot, &free).unwrap();
        for tau in [3.0, 4.0, 6.0] {
            let (_, _, limits) = cell(Some(tau));
            let fl = floor(&task, &robot, &limits).unwrap();
            let fb = paper_fallback(&task, &robot, &limits).unwrap().unwrap();
            let best = fb.fitted.motion.duration();
            // Every p1 of the bounds, slowed to the limits, lasts at least the floor.
            for p1 in [0.0, 0.25, 0.5, 0.75, 1.0].map(|f| DEFAULT_BOUNDS.0 + f * (DEFAULT_BOUNDS.1 - DEFAULT_BOUNDS.0)) {
                let slowed = fit(AnyMotion::Paper(Trajectory::plan(&task, p1, p1).unwrap()), &robot, &limits).unwrap();
                assert!(fl <= slowed.motion.duration() * (1.0 + 1e-9), "tau {tau}, p1 {p1}: floor {fl} above {}", slowed.motion.duration());
            }
            assert!(fl <= best * (1.0 + 1e-9), "tau {tau}: floor {fl} above the fallback {best}");
            assert!(fl > 1.05 * kinematic, "tau {tau}: the torque limit does not raise the floor ({fl} against {kinematic})");
            assert!(fl > 0.7 * best, "tau {tau}: floor {fl} far below the fallback {best}");
        }
        // Gravity alone breaking the limit leaves the floor unknown (the fallback reports it).
        let (_, _, weak) = cell(Some(1.0));
        assert!(floor(&task, &robot, &weak).is_none());
    }
}
