//! A lower bound on the cycle time of every motion along the path that keeps the joint limits,
//! jerk included: what a plan, this planner's or any other, can be held against to see how far
//! from the best possible it is.
//!
//! Two facts hold for every such motion (rest with zero acceleration at both ends):
//! 1. Its path speed never exceeds the TOPP profile's at the same arc length: the time-optimal
//!    profile without jerk is the pointwise largest speed that the velocity, acceleration (and
//!    TCP, torque) limits allow (Pham & Pham, T-RO 2018). So it takes at least the TOPP profile's
//!    time between any two arc lengths.
//! 2. Every joint starts from rest with zero acceleration, so by the time the motion reaches `s`
//!    it has been moving at least [`reach_time`]`(|θ(s) − θ(0)|)`, the fastest a lone joint can move
//!    that far under its velocity, acceleration and jerk limits; the same holds backwards in time
//!    at the end.
//!
//! Hence `T ≥ reach(s_a) + T_TOPP(s_a → s_b) + reach_end(s_b)` for all `s_a ≤ s_b`, and the bound is
//! the largest of these over the grid nodes. Without a jerk limit it is the TOPP time itself.
//!
//! Everything is a relaxation of the limits the motion must keep: the ranges as they are
//! (asymmetric ones included), the TCP norm bounds by circumscribed polygons ([`Fit::Outside`]:
//! every acceleration the circle allows is allowed), and the TOPP profile is TOPP-RA's with each
//! stage's limits at its own node only ([`reachability_collocated`], which relaxes the limits
//! between the nodes). That discretisation errs by O(1/N) either way, so the TOPP time is taken on
//! a grid of [`BOUND_NODES`] uniform stages plus [`CORNER_NODES`] in every corner (a 0.1 mm corner
//! is otherwise a couple of stages, where the error estimate fails: a verified plan 0.18 % under
//! the bound on a 0.46 mm corner) and on the grid with every stage halved, and the finer one's
//! value is lowered by their difference (its first-order error estimate, Richardson): on the paper's cells and the
//! 25/305/25 mm move that lands 1e-4 to 5e-4 below the converged (80 000-node) TOPP time, and the
//! property tests hold it against every verified plan of both planners over random tasks.
//! (The planner's own grid keeps the limits at both ends of every stage: 0.4 % slower on Case 1,
//! so no bound.)
//!
//! The bound ignores what the jerk limit costs in the middle of the path (where the path
//! acceleration changes sign, or a corner changes the joints' accelerations), so a plan can stay
//! above it by a few percent even when it is optimal.

use super::constraints::{ConstraintSet, Fit, Node};
use super::reachability::reachability_collocated;
use super::verify::{node_rows, Tightening};
use crate::error::Result;
use crate::limits::{Limits, Quantity, Range};
use crate::robot::kinematics::DeltaRobot;
use crate::task::door::DoorPath;

/// Nodes of the coarser uniform grid the bound's TOPP profile is computed on.
pub const BOUND_NODES: usize = 1000;

/// The shortest time for one joint to move by `d ≥ 0` from rest with zero acceleration, the end
/// state free, under `|θ̇| ≤ v`, `|θ̈| ≤ a`, `|θ⃛| ≤ j` (any of them may be infinite, `j` > 0).
///
/// The fastest such move is the greedy one: full jerk until the acceleration reaches its peak
/// `min(a, √(v·j))`, that peak held, full negative jerk onto the velocity limit, then cruise. Its
/// velocity is the largest reachable at every instant, so its position is too; the time is that
/// profile's position inverted (closed form in each phase, Newton's method in the ramp onto `v`).
pub fn reach_time(d: f64, v: f64, a: f64, j: f64) -> f64 {
    if !(d > 0.0) {
        return 0.0;
    }
    let ap = a.min((v * j).sqrt());
    let t1 = ap / j;
    // Phase 1: jerk j from rest, x = j t³/6.
    let x1 = j * t1.powi(3) / 6.0;
    if d <= x1 || !t1.is_finite() {
        return (6.0 * d / j).cbrt();
    }
    // Phase 2: acceleration ap held until the ramp down would land on v.
    let v1 = ap * t1 / 2.0;
    let t2 = ((v - ap * t1) / ap).max(0.0);
    let x2 = x1 + v1 * t2 + ap * t2 * t2 / 2.0;
    if d <= x2 || !t2.is_finite() {
        return t1 + (-v1 + (v1 * v1 + 2.0 * ap * (d - x1)).sqrt()) / ap;
    }
    // Phase 3: jerk −j onto v. The position is increasing and convex in τ there (velocity > 0,
    // acceleration ≥ 0), so Newton's method from the right end converges monotonically.
    let v2 = v1 + ap * t2;
    let x3_of = |tau: f64| x2 + v2 * tau + ap * tau * tau / 2.0 - j * tau.powi(3) / 6.0;
    let x3 = x3_of(t1);
    if d <= x3 {
        let mut tau = t1;
        for _ in 0..50 {
            let step = (x3_of(tau) - d) / (v2 + ap * tau - j * tau * tau / 2.0);
            tau = (tau - step).max(0.0);
            if !(step.abs() > 1e-15 * t1) {
                break;
            }
        }
        return t1 + t2 + tau;
    }
    // Phase 4: cruise at v.
    2.0 * t1 + t2 + (d - x3) / v
}

/// The lower bound of the module docs for `door` on `robot` under `limits` (the jerk limit ignored
/// when there is none; the position limits play no part).
pub fn lower_bound(door: &DoorPath, robot: &DeltaRobot, limits: &Limits) -> Result<f64> {
    let coarse_s = bound_grid(door);
    // The finer grid halves every stage of the coarser one (the same shape, so that the
    // difference of the two estimates the first-order error).
    let mut fine_s = Vec::with_capacity(2 * coarse_s.len());
    for w in coarse_s.windows(2) {
        fine_s.extend_from_slice(&[w[0], 0.5 * (w[0] + w[1])]);
    }
    fine_s.push(door.length());
    let coarse = on_grid(door, robot, limits, &coarse_s)?;
    let (fine_topp, fine) = on_grid(door, robot, limits, &fine_s)?;
    let error = (coarse.0 - fine_topp).abs();
    Ok(fine - error)
}

/// Nodes given to each curved segment (a corner) of the bound's coarser grid, on top of the
/// uniform ones: a corner of 0.1 mm is a few uniform stages long, too few for the first-order
/// error estimate to hold there.
pub const CORNER_NODES: usize = 64;

/// The bound's coarser grid: [`BOUND_NODES`] uniform stages plus [`CORNER_NODES`] in every corner.
fn bound_grid(door: &DoorPath) -> Vec<f64> {
    let len = door.length();
    let mut s: Vec<f64> = (0..=BOUND_NODES).map(|k| len * k as f64 / BOUND_NODES as f64).collect();
    let joints = door.joints();
    for seg in 0..door.segment_count() {
        if door.is_curved(seg) {
            let (a, b) = (joints[seg], joints[seg + 1]);
            s.extend((1..CORNER_NODES).map(|k| a + (b - a) * k as f64 / CORNER_NODES as f64));
        }
    }
    s.sort_by(f64::total_cmp);
    s.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * len.max(1.0));
    s
}

/// `(TOPP time, bound)` on the grid `s` (from 0 to the path's length).
fn on_grid(door: &DoorPath, robot: &DeltaRobot, limits: &Limits, s: &[f64]) -> Result<(f64, f64)> {
    let mut free = *limits;
    let _ = free.joint.set(Quantity::Position, None);
    let nodes = super::grid::nodes(door, robot, s, &free)?;
    let rows = node_rows(&ConstraintSet::new(&limits.without_jerk(), Fit::Outside, false), &nodes, &Tightening::new(s.len()));
    // No feasible speed here means a limit broken at rest at one of these nodes (that the
    // planner's own grid may have stepped over): the same error as the planner's.
    let topp = reachability_collocated(s, &rows).ok_or_else(|| match super::infeasible_at(door, s, &rows, limits) {
        super::Failure::Infeasible(e) => e,
        super::Failure::Numerical(m) => crate::error::Error::InvalidTask(m),
    })?;
    Ok(lower_bound_of(s, &topp.x, &nodes, limits))
}

/// `(TOPP time, bound)` from a TOPP profile `x = ṡ²` at the grid nodes `s` (rest at both ends) and
/// the joint angles at those nodes.
fn lower_bound_of(s: &[f64], x: &[f64], nodes: &[Node], limits: &Limits) -> (f64, f64) {
    let n = s.len() - 1;
    // TOPP time to each node: constant path acceleration over each stage.
    let mut t = vec![0.0; n + 1];
    for k in 0..n {
        let sum = x[k].max(0.0).sqrt() + x[k + 1].max(0.0).sqrt();
        t[k + 1] = t[k] + if sum > 0.0 { 2.0 * (s[k + 1] - s[k]) / sum } else { f64::INFINITY };
    }
    let total = t[n];
    let Some(jerk) = limits.joint.get(Quantity::Jerk) else { return (total, total) };
    let inf = Range { lo: f64::NEG_INFINITY, hi: f64::INFINITY };
    let vel = limits.joint.get(Quantity::Velocity).copied().unwrap_or([inf; 3]);
    let acc = limits.joint.get(Quantity::Acceleration).copied().unwrap_or([inf; 3]);
    let reach = |k: usize, from: usize, reversed: bool| -> f64 {
        (0..3)
            .map(|q| {
                let d = nodes[k].joint.theta[q] - nodes[from].joint.theta[q];
                let (v, a, j) = (vel[q], acc[q], jerk[q]);
                // Backwards in time the velocity changes sign and the acceleration does not.
                let (vmax, amax) = match (d > 0.0, reversed) {
                    (true, false) => (v.hi, a.hi),
                    (false, false) => (-v.lo, -a.lo),
                    (true, true) => (-v.lo, a.hi),
                    (false, true) => (v.hi, -a.lo),
                };
                // The greedy move ramps its acceleration up with the jerk of one side and down with
                // the other's: the larger magnitude for both keeps this a bound.
                reach_time(d.abs(), vmax, amax, j.hi.max(-j.lo))
            })
            .fold(0.0, f64::max)
    };
    // max over a ≤ b of (reach(a) − t_a) + (reach_end(b) − (T − t_b)): a running maximum of the
    // first term, both are 0 at the ends.
    let (mut best_start, mut best) = (0.0f64, 0.0f64);
    for k in 0..=n {
        best_start = best_start.max(reach(k, 0, false) - t[k]);
        best = best.max(best_start + reach(k, n, true) - (total - t[k]));
    }
    (total, total + best)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The greedy profile's position at `t`, integrated numerically (midpoint rule on the jerk).
    fn greedy_position(t: f64, v: f64, a: f64, j: f64) -> f64 {
        let steps = 200_000;
        let dt = t / steps as f64;
        let (mut x, mut vel, mut acc) = (0.0, 0.0, 0.0);
        for _ in 0..steps {
            // Full jerk while the ramp down onto v still fits, then full negative jerk, clamped.
            let jerk = if vel + acc * acc / (2.0 * j) < v {
                if acc < a {
                    j
                } else {
                    0.0
                }
            } else if acc > 0.0 {
                -j
            } else {
                0.0
            };
            let acc1 = (acc + jerk * dt).clamp(0.0, a);
            let vel1 = (vel + 0.5 * (acc + acc1) * dt).min(v);
            x += 0.5 * (vel + vel1) * dt;
            (acc, vel) = (acc1, vel1);
        }
        x
    }

    #[test]
    fn reach_time_inverts_the_greedy_profile_in_every_phase() {
        for (v, a, j) in [(4.0, 70.0, 2000.0), (3.0, 70.0, 8000.0), (0.5, 70.0, 2000.0)] {
            for t in [0.005, 0.02, 0.04, 0.08, 0.2] {
                let d = greedy_position(t, v, a, j);
                let back = reach_time(d, v, a, j);
                assert!((back - t).abs() < 2e-5 * t.max(0.01), "v {v} a {a} j {j}: t {t}, d {d}, back {back}");
            }
        }
    }

    #[test]
    fn reach_time_closed_forms_and_limits() {
        // Pure jerk phase: d = j t³/6.
        assert!((reach_time(2000.0 * 0.01f64.powi(3) / 6.0, 4.0, 70.0, 2000.0) - 0.01).abs() < 1e-12);
        // No velocity or acceleration limit: the jerk phase never ends.
        assert!((reach_time(1.0, f64::INFINITY, f64::INFINITY, 6.0) - 1.0).abs() < 1e-12);
        // No velocity limit: jerk then constant acceleration, x = a³/(6j²) + v1 τ + a τ²/2.
        let (a, j): (f64, f64) = (10.0, 100.0);
        let (t1, tau) = (a / j, 0.3);
        let d = a.powi(3) / (6.0 * j * j) + a * t1 / 2.0 * tau + a * tau * tau / 2.0;
        assert!((reach_time(d, f64::INFINITY, a, j) - (t1 + tau)).abs() < 1e-12);
        assert_eq!(reach_time(0.0, 1.0, 1.0, 1.0), 0.0);
        // Longer moves take longer; far away the cruise dominates (d / v).
        let mut last = 0.0;
        for k in 1..200 {
            let t = reach_time(k as f64 * 0.01, 4.0, 70.0, 2000.0);
            assert!(t > last);
            last = t;
        }
        assert!((reach_time(100.0, 4.0, 70.0, 2000.0) - 25.0).abs() < 0.1);
    }
}
