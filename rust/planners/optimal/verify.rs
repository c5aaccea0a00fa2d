//! The dense verification of a profile between the grid nodes, and what it answers: tightened
//! node limits for a re-solve, and the uniform time stretch the profile would need (its cost; the
//! exact fit applies the stretch).

use super::constraints::{ConstraintSet, JerkRow, Node, Row};
use super::grid::check_position;
use super::profile::{MotionState, OptimalMotion};
use super::Failure;
use crate::limits::{Limits, Quantity, Range};
use crate::robot::dynamics::TorqueFrame;
use crate::robot::kinematics::{DeltaRobot, JointState};
use crate::task::door::DoorCursor;
use nalgebra::Vector3;

/// Most samples one verification takes: a profile slower than this at the verification rate has
/// degenerated (a limit holds the speed near zero), and sampling it would not end.
const MAX_VERIFY_SAMPLES: f64 = 2e7;

/// The dense verification of a motion.
#[derive(Debug, Clone)]
pub struct Check {
    /// Per piece, the worst use of the limits of order 1, 2, 3 (velocity, acceleration and torque,
    /// jerk), the torque's use counted beyond its gravity part (what a stretch divides by k²).
    pub piece: Vec<[f64; 3]>,
    /// Per order, the worst use over the cycle.
    pub order: [f64; 3],
}

impl Check {
    /// The uniform stretch factor that would bring every use to ≤ 1 (`max_o use_o^{1/o}`).
    pub fn stretch_cost(&self) -> f64 {
        self.order.iter().enumerate().fold(1.0f64, |k, (o, &r)| k.max(r.powf(1.0 / (o + 1) as f64)))
    }
}

/// Samples every piece of the motion at `rate_hz` (at least 4 intervals per piece, both piece
/// ends included) and measures the use of every limit.
///
/// The check steers the re-solves; the guarantee is the exact fit that follows
/// ([`crate::planners::fit`]). So the joint path derivatives between two
/// grid nodes (`nodes`, one per piece end: piece `k` runs from node `k` to node `k + 1`) are
/// interpolated ([`JointPath`], within ~h⁴ of the inverse kinematics on a stage of length h, and
/// tested against them halfway along each stage) rather than solved per sample, a tenth of the
/// cost; a stage where the test fails is solved per sample. A point out of reach or a position
/// limit broken between the nodes is then left to the fit's exact extremes (at least 8 samples
/// per piece and their refinement), which refuse it with the same kind of error. With a torque
/// limit the torque's position-only parts (`m·J_pᵀ` and the gravity torque) are interpolated
/// too ([`FramePath`], tested at the quarter points of each stage), and the platform
/// acceleration is taken from the path: `τ = I_b·θ̈ + m·J_pᵀ·p̈ + c`.
///
/// Failures: a point between the nodes out of reach, singular or outside the position limits
/// (properties of the path: [`Failure::Infeasible`]); a profile so slow that it cannot be sampled
/// ([`Failure::Numerical`]).
pub fn verify(
    motion: &OptimalMotion,
    robot: &DeltaRobot,
    limits: &Limits,
    nodes: &[Node],
    rate_hz: f64,
) -> std::result::Result<Check, Failure> {
    verify_with(motion, robot, limits, nodes, rate_hz, true)
}

/// [`verify`], with the joint path derivatives (and the torque's position-only parts)
/// interpolated between the nodes only when `interpolate`; else solved at every sample.
fn verify_with(
    motion: &OptimalMotion,
    robot: &DeltaRobot,
    limits: &Limits,
    nodes: &[Node],
    rate_hz: f64,
    interpolate: bool,
) -> std::result::Result<Check, Failure> {
    let law = motion.law();
    let door = motion.path();
    if !(law.duration() * rate_hz < MAX_VERIFY_SAMPLES) {
        return Err(Failure::Numerical(format!(
            "the time-optimal profile degenerated (duration {} s): a limit holds the speed near zero somewhere on the path",
            law.duration()
        )));
    }
    let j = &limits.joint;
    let (vel, acc, jerk) = (j.get(Quantity::Velocity), j.get(Quantity::Acceleration), j.get(Quantity::Jerk));
    let torque = j.get(Quantity::Torque).zip(limits.dynamics);
    let position = j.get(Quantity::Position);
    let mut piece = vec![[0.0f64; 3]; law.pieces()];
    let mut order = [0.0f64; 3];
    let mut cur = DoorCursor::default();
    let tcp = limits.tcp.speed.is_some() || limits.tcp.acceleration.is_some() || limits.tcp.jerk.is_some();
    let ib = torque.map_or(0.0, |(_, d)| d.arm_lumped_inertia(robot));
    let interpolated = interpolate && nodes.len() == law.pieces() + 1;
    for k in 0..law.pieces() {
        let h = law.piece_duration(k);
        let t0 = law.breakpoints()[k];
        let m = ((h * rate_hz).ceil() as usize).max(4);
        let mut worst = [0.0f64; 3];
        // The stage's interpolants (None: solve every sample).
        let stage = if interpolated { JointPath::new(&nodes[k..k + 2]) } else { None };
        let frames = if stage.is_some() && torque.is_some() { FramePath::new(&nodes[k..k + 2]) } else { None };
        let stage = stage.filter(|_| torque.is_none() || frames.is_some());
        for i in 0..=m {
            let tau = h * i as f64 / m as f64;
            let st = law.on_piece(k, tau);
            if let Some(stage) = &stage {
                let (d1, d2, d3) = stage.at(st.s);
                let (v, a, jk) = (st.sd, st.sdd, st.sddd);
                let alpha = Vector3::from_fn(|q, _| d1[q] * a + d2[q] * v * v);
                let joint_jerk = jerk.map(|_| Vector3::from_fn(|q, _| d1[q] * jk + 3.0 * d2[q] * v * a + d3[q] * v * v * v));
                joint_use(&mut worst, [vel, acc, jerk], &(d1 * v), &alpha, joint_jerk.as_ref());
                if tcp || torque.is_some() {
                    let ms = motion.state(k, st, &mut cur);
                    if let (Some((range, _)), Some(frames)) = (torque, &frames) {
                        let f = frames.at(st.s);
                        torque_use(&mut worst, range, &(alpha * ib + f.platform * ms.a), &f.rest);
                    }
                    tcp_use(&mut worst, &ms, limits);
                }
                continue;
            }
            let ms = motion.state(k, st, &mut cur);
            let t = t0 + tau;
            let at = |e: crate::error::Error| Failure::Infeasible(e.context(format_args!("at t = {t:.6} s, s = {:.6} m", st.s)));
            // The joint jerk only where it is limited (it costs a third of the sample).
            let (joints, joint_jerk) = match jerk {
                Some(_) => {
                    let jd = robot.joint_jerk(&ms.p, &ms.v, &ms.a, &ms.j).map_err(at)?;
                    (JointState { theta: jd.theta, omega: jd.d1, alpha: jd.d2 }, Some(jd.d3))
                }
                None => (robot.joint_motion(&ms.p, &ms.v, &ms.a).map_err(at)?, None),
            };
            if let Some(pos) = position {
                check_position(pos, &joints.theta, st.s, door).map_err(Failure::Infeasible)?;
            }
            joint_use(&mut worst, [vel, acc, jerk], &joints.omega, &joints.alpha, joint_jerk.as_ref());
            if let Some((range, d)) = torque {
                let f = d.torque_frame(robot, &ms.p, &joints.theta).map_err(at)?;
                torque_use(&mut worst, range, &(joints.alpha * ib + f.platform * ms.a), &f.rest);
            }
            tcp_use(&mut worst, &ms, limits);
        }
        for o in 0..3 {
            piece[k][o] = worst[o];
            order[o] = order[o].max(worst[o]);
        }
    }
    Ok(Check { piece, order })
}

/// The use of the joint velocity, acceleration and jerk limits (`ranges`, each when limited) at
/// one sample, folded into `worst` by order (the jerk when given).
fn joint_use(
    worst: &mut [f64; 3],
    ranges: [Option<&[Range; 3]>; 3],
    omega: &Vector3<f64>,
    alpha: &Vector3<f64>,
    jerk: Option<&Vector3<f64>>,
) {
    for (o, value) in [(0, Some(omega)), (1, Some(alpha)), (2, jerk)] {
        if let (Some(r), Some(x)) = (ranges[o], value) {
            for q in 0..3 {
                worst[o] = worst[o].max(r[q].usage(x[q], x[q] >= 0.0));
            }
        }
    }
}

/// The use of the torque limits `range` at one sample whose torque is `rest + inertial`, folded
/// into the acceleration order of `worst`: the part a stretch by `k` divides by `k²`
/// ([`Range::stretch_squared`]).
fn torque_use(worst: &mut [f64; 3], range: &[Range; 3], inertial: &Vector3<f64>, rest: &Vector3<f64>) {
    for q in 0..3 {
        worst[1] = worst[1].max(range[q].stretch_squared(inertial[q], rest[q]));
    }
}

/// The use of the TCP limits at one sample, folded into `worst` by order.
fn tcp_use(worst: &mut [f64; 3], ms: &MotionState, limits: &Limits) {
    for (o, v, lim) in [(0, ms.v.norm(), limits.tcp.speed), (1, ms.a.norm(), limits.tcp.acceleration), (2, ms.j.norm(), limits.tcp.jerk)] {
        if let Some(l) = lim {
            worst[o] = worst[o].max(v / l);
        }
    }
}

/// How far the interpolant may be from the kinematics halfway along a stage (θ', θ'', θ''', of the
/// largest magnitude of each on the stage) for the check to use it there.
const MID_TOL: [f64; 3] = [1e-6, 1e-5, 1e-4];

/// The joint path derivatives θ', θ'', θ''' over one grid stage, interpolated from its two nodes:
/// the quintic Hermite interpolant of θ' through `(θ', θ'', θ''')` at both ends (θ''' from the
/// stage's side at a segment joint, where it jumps), and its first two derivatives, within
/// O(h⁶), O(h⁵), O(h⁴) of the kinematics on a stage of length h.
pub struct JointPath {
    a: f64,
    h: f64,
    /// θ'(a + σ) = Σ c[k]·σ^k.
    c: [Vector3<f64>; 6],
}

impl JointPath {
    /// The stage between `nodes[0]` and `nodes[1]`; None for fewer than two nodes, a stage of zero
    /// length, a first node without its midpoint data, or an interpolant off the kinematics by
    /// more than [`MID_TOL`] at the midpoint.
    pub fn new(nodes: &[Node]) -> Option<Self> {
        let [n0, n1] = nodes else { return None };
        let h = n1.s - n0.s;
        if !(h > 0.0) {
            return None;
        }
        let (f0, g0, k0) = (n0.joint.d1, n0.joint.d2, n0.joint.d3);
        let (f1, g1, k1) = (n1.joint.d1, n1.joint.d2, n1.joint_d3_left);
        let d = f1 - f0 - g0 * h - k0 * (0.5 * h * h);
        let e = g1 - g0 - k0 * h;
        let f = k1 - k0;
        let (h2, h3) = (h * h, h * h * h);
        let c = [
            f0,
            g0,
            k0 * 0.5,
            (d * 10.0 - e * (4.0 * h) + f * (0.5 * h2)) / h3,
            (d * -15.0 + e * (7.0 * h) - f * h2) / (h3 * h),
            (d * 6.0 - e * (3.0 * h) + f * (0.5 * h2)) / (h3 * h2),
        ];
        let path = JointPath { a: n0.s, h, c };
        // The interpolant against the kinematics halfway along the stage: where the path turns
        // too sharply for it (θ''' changing sign within a stage of a tight corner puts θ'' 0.04 %
        // off there), the stage is solved per sample.
        let mid = n0.joint_mid.as_ref()?;
        let (m1, m2, m3) = path.at(n0.s + 0.5 * h);
        for (got, want, ends, tol) in
            [(m1, mid.d1, [f0, f1], MID_TOL[0]), (m2, mid.d2, [g0, g1], MID_TOL[1]), (m3, mid.d3, [k0, k1], MID_TOL[2])]
        {
            let scale = want.amax().max(ends[0].amax()).max(ends[1].amax());
            if !((got - want).amax() <= tol * scale) {
                return None;
            }
        }
        Some(path)
    }

    /// `(θ', θ'', θ''')` at arc length `s` of the stage.
    #[inline]
    pub fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let t = (s - self.a).clamp(0.0, self.h);
        let c = &self.c;
        let d1 = c[0] + (c[1] + (c[2] + (c[3] + (c[4] + c[5] * t) * t) * t) * t) * t;
        let d2 = c[1] + (c[2] * 2.0 + (c[3] * 3.0 + (c[4] * 4.0 + c[5] * (5.0 * t)) * t) * t) * t;
        let d3 = c[2] * 2.0 + (c[3] * 6.0 + (c[4] * 12.0 + c[5] * (20.0 * t)) * t) * t;
        (d1, d2, d3)
    }
}

/// How far the quadratic interpolant of the torque's position-only parts may be from them at the
/// quarter points of a stage (of the largest magnitude of each over the stage's five points).
const FRAME_TOL: f64 = 1e-6;

/// The torque's position-only parts `m·J_pᵀ` and the gravity torque
/// ([`crate::robot::dynamics::TorqueFrame`]) over one grid stage: the quadratic through its ends
/// and its middle. They depend on the platform position alone, which moves little over a stage
/// (the path's curvature enters the torque through `p̈`, which the check takes from the path).
pub struct FramePath {
    a: f64,
    h: f64,
    /// Frame at `a + σ·h`: `c[0] + c[1]·σ + c[2]·σ²`.
    c: [TorqueFrame; 3],
}

impl FramePath {
    /// The stage between `nodes[0]` and `nodes[1]`; None without their frames or when the
    /// interpolant misses the exact frames at the stage's quarter points by more than
    /// [`FRAME_TOL`].
    pub fn new(nodes: &[Node]) -> Option<Self> {
        let [n0, n1] = nodes else { return None };
        let (f0, f1, [q1, fm, q3]) = (n0.frame?, n1.frame?, n0.stage_frames?);
        let h = n1.s - n0.s;
        if !(h > 0.0) {
            return None;
        }
        let mix = |w: [f64; 3]| TorqueFrame {
            platform: f0.platform * w[0] + fm.platform * w[1] + f1.platform * w[2],
            rest: f0.rest * w[0] + fm.rest * w[1] + f1.rest * w[2],
        };
        let path = FramePath { a: n0.s, h, c: [f0, mix([-3.0, 4.0, -1.0]), mix([2.0, -4.0, 2.0])] };
        let all = [f0, q1, fm, q3, f1];
        let (pscale, rscale) = all.iter().fold((0.0f64, 0.0f64), |(p, r), f| (p.max(f.platform.amax()), r.max(f.rest.amax())));
        for (sigma, want) in [(0.25, q1), (0.75, q3)] {
            let got = path.at(n0.s + sigma * h);
            if !((got.platform - want.platform).amax() <= FRAME_TOL * pscale && (got.rest - want.rest).amax() <= FRAME_TOL * rscale) {
                return None;
            }
        }
        Some(path)
    }

    /// The frame at arc length `s` of the stage.
    #[inline]
    pub fn at(&self, s: f64) -> TorqueFrame {
        let u = ((s - self.a) / self.h).clamp(0.0, 1.0);
        let c = &self.c;
        TorqueFrame { platform: c[0].platform + (c[1].platform + c[2].platform * u) * u, rest: c[0].rest + (c[1].rest + c[2].rest * u) * u }
    }
}

/// Per-node factors (≤ 1) on the limits of each order (velocity, acceleration, jerk).
pub struct Tightening {
    /// `f[node][order − 1]`.
    pub f: Vec<[f64; 3]>,
}

impl Tightening {
    /// No tightening on `n` nodes.
    pub fn new(n: usize) -> Self {
        Tightening { f: vec![[1.0; 3]; n] }
    }
    /// Scales the limits at both nodes of every piece that broke a limit of order 1-3.
    pub fn tighten(&mut self, check: &Check) {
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

/// Every node's `(x, u)` rows, scaled by its tightening.
pub fn node_rows(set: &ConstraintSet, nodes: &[Node], tight: &Tightening) -> Vec<Vec<Row>> {
    let mut out = Vec::with_capacity(nodes.len());
    let mut buf = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        set.rows(node, &mut buf);
        let f = tight.f[i];
        out.push(buf.iter().map(|r| scaled(r, f)).collect());
    }
    out
}

/// `row` with its limit scaled by the tightening `f` of its order (by `f²` for a velocity row,
/// which bounds `x = ṡ²`).
pub fn scaled(row: &Row, f: [f64; 3]) -> Row {
    let k = match row.limit.quantity.order() {
        1 => f[0] * f[0],
        2 => f[1],
        _ => f[2],
    };
    Row { lo: row.lo * k, hi: row.hi * k, ..*row }
}

/// The jerk rows of every node on the stage after it (`right`) and before it (`left`), scaled by
/// the node's jerk tightening.
pub fn jerk_rows(set: &ConstraintSet, nodes: &[Node], tight: &Tightening) -> (Vec<Vec<JerkRow>>, Vec<Vec<JerkRow>>) {
    (jerk_side(set, nodes, tight, false), jerk_side(set, nodes, tight, true))
}

/// One side of [`jerk_rows`]: every node's jerk rows on the stage before it (`left`) or after it.
fn jerk_side(set: &ConstraintSet, nodes: &[Node], tight: &Tightening, left: bool) -> Vec<Vec<JerkRow>> {
    let mut buf = Vec::new();
    nodes
        .iter()
        .enumerate()
        .map(|(i, node)| {
            set.jerk_rows(node, left, &mut buf);
            for r in buf.iter_mut() {
                r.lo *= tight.f[i][2];
                r.hi *= tight.f[i][2];
            }
            buf.clone()
        })
        .collect()
}

/// The `(x, u)` and jerk rows halfway along every stage (`mids` from [`super::grid::midpoints`]),
/// scaled by the tighter of the tightenings of the stage's two nodes ([`node_rows`] and the
/// stage-after side of [`jerk_rows`]: no segment joint lies halfway, so the sides agree).
pub fn mid_rows(set: &ConstraintSet, mids: &[Node], tight: &Tightening) -> (Vec<Vec<Row>>, Vec<Vec<JerkRow>>) {
    let f = tight.f.windows(2).map(|w| std::array::from_fn(|q| w[0][q].min(w[1][q]))).collect();
    let halfway = Tightening { f };
    (node_rows(set, mids, &halfway), jerk_side(set, mids, &halfway, false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::JointLimits;
    use crate::planners::any::AnyMotion;
    use crate::planners::optimal::{grid, plan_time_optimal, OptimalOptions};
    use crate::robot::dynamics::{DeltaDynamics, CODOUREY_SPLIT};
    use crate::task::door::DoorPath;
    use crate::task::pick_place::PickPlace;

    /// The interpolated check (the planner's) against the one that solves the kinematics (and the
    /// dynamics) at every sample, piece by piece, on time-optimal plans of several tasks (jerk,
    /// TCP and torque limits included): the interpolation steers the re-solves as the kinematics
    /// would.
    #[test]
    fn interpolated_check_matches_the_kinematics() {
        let h = std::f64::consts::FRAC_PI_2;
        let t3 = 2.0 * std::f64::consts::PI / 3.0;
        let robot = DeltaRobot::new(0.150, 0.051, 0.325, 0.800, [h, h + t3, h + 2.0 * t3]).unwrap();
        let mut worst = 0.0f64;
        for (k, (pick, place, up, corner)) in [
            ([-0.14, 0.0, -0.78], [0.14, 0.0, -0.775], -0.75, 0.02),
            ([-0.025, 0.0, -0.78], [0.025, 0.0, -0.775], -0.75, 0.03),
            ([-0.1, 0.12, -0.8], [0.15, -0.05, -0.82], -0.74, 0.01),
            ([0.05, -0.15, -0.85], [-0.12, 0.1, -0.79], -0.72, 0.04),
            // A 5 mm corner, where θ''' changes sign within a stage: its midpoint test sends
            // those stages to the kinematics.
            ([0.12, 0.08, -0.83], [-0.1, -0.12, -0.8], -0.76, 0.005),
            ([0.1, -0.05, -0.8], [-0.15, 0.02, -0.78], -0.75, 0.003),
        ]
        .into_iter()
        .enumerate()
        {
            let task = PickPlace::new(pick.into(), place.into(), up, corner, 15.0, 30.0).unwrap();
            let mut joint = JointLimits::symmetric(std::f64::consts::TAU, 4.0, 70.0).unwrap();
            if k % 2 == 0 {
                joint = joint.with_jerk(3000.0 + 2000.0 * k as f64).unwrap();
            }
            let mut limits = Limits::joint(joint).unwrap();
            if k == 3 {
                limits.tcp.speed = Some(2.0);
                limits.tcp.jerk = Some(2000.0);
            }
            if k == 1 || k == 4 {
                // A torque limit that binds (gravity takes about 1.7 N·m of it).
                let mut j = limits.joint;
                j.set(Quantity::Torque, Some([Range { lo: -4.0, hi: 4.0 }; 3])).unwrap();
                let d = DeltaDynamics::new(0.02, 0.4, 0.12, 0.05, 0.2, 0.3, 0.1, CODOUREY_SPLIT, 9.81).unwrap();
                limits = Limits::new(j, limits.tcp, Some(d)).unwrap();
            }
            let options = OptimalOptions::default();
            let plan = plan_time_optimal(&task, &robot, &limits, &options).unwrap();
            let AnyMotion::Optimal(motion) = plan.motion else { panic!("task {k} plans time-optimally") };
            let door = DoorPath::new(&task).unwrap();
            let s = grid::grid(&door, options.nodes);
            let nodes = grid::nodes(&door, &robot, &s, &limits).unwrap();
            // Without jerk the law's nodes are the grid's and the switches of the finer profile.
            let law = motion.law();
            let at: Vec<f64> = (0..law.pieces()).map(|k| law.on_piece(k, 0.0).s).chain([door.length()]).collect();
            let mut law_nodes = Vec::new();
            let g = grid::Grid { door: &door, robot: &robot, limits: &limits, s: &s, nodes: &nodes };
            grid::refined_nodes(&g, &at, &mut law_nodes).unwrap();
            let nodes = law_nodes;
            let fast = verify_with(&motion, &robot, &limits, &nodes, 10_000.0, true).unwrap();
            // Most stages are interpolated (the comparison is not of the kinematics with itself);
            // the tight corners' stages are not all.
            let torque = limits.dynamics.is_some();
            let interpolated = (0..nodes.len() - 1)
                .filter(|&i| JointPath::new(&nodes[i..i + 2]).is_some() && (!torque || FramePath::new(&nodes[i..i + 2]).is_some()))
                .count();
            let share = interpolated as f64 / (nodes.len() - 1) as f64;
            assert!(share > if corner < 0.01 { 0.8 } else { 0.9 }, "task {k}: {interpolated} of {} stages interpolated", nodes.len() - 1);
            let exact = verify_with(&motion, &robot, &limits, &nodes, 10_000.0, false).unwrap();
            assert_eq!(fast.piece.len(), exact.piece.len());
            for (p, (f, e)) in fast.piece.iter().zip(&exact.piece).enumerate() {
                for o in 0..3 {
                    let d = (f[o] - e[o]).abs() / e[o].max(0.1);
                    worst = worst.max(d);
                    assert!(d < 1e-4, "task {k} piece {p} order {o}: interpolated {} against {}", f[o], e[o]);
                }
            }
            // (θ''' is interpolated to O(h⁴): 3.2e-5 at worst on these tasks.) The check is not
            // vacuous: the fitted plan uses its limits to the full.
            assert!(exact.order.iter().any(|&u| u > 0.999), "task {k}: {:?}", exact.order);
        }
        assert!(worst > 0.0, "the two checks are different computations");
    }
}
