//! The dense verification of a profile between the grid nodes, and what it answers: tightened
//! node limits for a re-solve, or a uniform time stretch.

use super::constraints::{ConstraintSet, JerkRow, Node, Row};
use super::grid::check_position;
use super::profile::{OptimalMotion, TimingLaw};
use super::Failure;
use crate::limits::{Limits, Quantity};
use crate::robot::kinematics::{DeltaRobot, JointState};
use crate::task::door::DoorCursor;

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
/// Failures: a point between the nodes out of reach, singular or outside the position limits
/// (properties of the path: [`Failure::Infeasible`]); a profile so slow that it cannot be sampled
/// ([`Failure::Numerical`]).
pub fn verify(motion: &OptimalMotion, robot: &DeltaRobot, limits: &Limits, rate_hz: f64) -> std::result::Result<Check, Failure> {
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
    for k in 0..law.pieces() {
        let h = law.piece_duration(k);
        let t0 = law.breakpoints()[k];
        let m = ((h * rate_hz).ceil() as usize).max(4);
        let mut worst = [0.0f64; 3];
        for i in 0..=m {
            let tau = h * i as f64 / m as f64;
            let st = law.on_piece(k, tau);
            let ms = motion.state(k, st, &mut cur);
            let t = t0 + tau;
            let at = |e: crate::error::Error| Failure::Infeasible(e.context(format_args!("at t = {t:.6} s, s = {:.6} m", st.s)));
            let jd = robot.joint_jerk(&ms.p, &ms.v, &ms.a, &ms.j).map_err(at)?;
            if let Some(pos) = position {
                check_position(pos, &jd.theta, st.s, door).map_err(Failure::Infeasible)?;
            }
            for q in 0..3 {
                if let Some(r) = vel {
                    worst[0] = worst[0].max(r[q].usage(jd.d1[q], jd.d1[q] >= 0.0));
                }
                if let Some(r) = acc {
                    worst[1] = worst[1].max(r[q].usage(jd.d2[q], jd.d2[q] >= 0.0));
                }
                if let Some(r) = jerk {
                    worst[2] = worst[2].max(r[q].usage(jd.d3[q], jd.d3[q] >= 0.0));
                }
            }
            if let Some((range, d)) = torque {
                let joints = JointState { theta: jd.theta, omega: jd.d1, alpha: jd.d2 };
                let tau = d.torques_with_joints(robot, &ms.p, &ms.a, &joints).map_err(at)?;
                let rest = d.static_torques(robot, &ms.p, &jd.theta).map_err(at)?;
                for q in 0..3 {
                    // The part a stretch by k divides by k²: (τ − c)/(limit − c) on τ's side of c.
                    let side = if tau[q] >= rest[q] { range[q].hi } else { range[q].lo };
                    worst[1] = worst[1].max((tau[q] - rest[q]) / (side - rest[q]));
                }
            }
            for (o, v, lim) in
                [(0, ms.v.norm(), limits.tcp.speed), (1, ms.a.norm(), limits.tcp.acceleration), (2, ms.j.norm(), limits.tcp.jerk)]
            {
                if let Some(l) = lim {
                    worst[o] = worst[o].max(v / l);
                }
            }
        }
        for o in 0..3 {
            piece[k][o] = worst[o];
            order[o] = order[o].max(worst[o]);
        }
    }
    Ok(Check { piece, order })
}

/// The uniform time stretch `t → k·t` that brings every measured use to ≤ 1 (velocity scales by
/// 1/k, acceleration and torque beyond its gravity part by 1/k², jerk by 1/k³), with the check of
/// the stretched law.
pub fn stretch_to_limits(law: TimingLaw, check: &Check) -> (TimingLaw, Check, f64) {
    let k = check.stretch_cost();
    if k <= 1.0 {
        return (law, check.clone(), 1.0);
    }
    let mut out = check.clone();
    for o in 0..3 {
        out.order[o] /= k.powi(o as i32 + 1);
        for p in out.piece.iter_mut() {
            p[o] /= k.powi(o as i32 + 1);
        }
    }
    (law.stretched(k), out, k)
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

/// The jerk rows of every node on the stage after it (`right`) and before it (`left`), scaled by
/// the node's jerk tightening.
pub fn jerk_rows(set: &ConstraintSet, nodes: &[Node], tight: &Tightening) -> (Vec<Vec<JerkRow>>, Vec<Vec<JerkRow>>) {
    let (mut right, mut left) = (Vec::with_capacity(nodes.len()), Vec::with_capacity(nodes.len()));
    let mut buf = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        for (side, out) in [(false, &mut right), (true, &mut left)] {
            set.jerk_rows(node, side, &mut buf);
            for r in buf.iter_mut() {
                r.lo *= tight.f[i][2];
                r.hi *= tight.f[i][2];
            }
            out.push(buf.clone());
        }
    }
    (right, left)
}
