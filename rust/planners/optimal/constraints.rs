//! The constraint set of the time-optimal parameterisation: at every grid node, rows that are
//! linear in `x = ṡ²` and `u = s̈`, `lo ≤ a·u + b·x ≤ hi`, and the jerk rows
//! `|√x · (c_du·u' + c_u·u + c_x·x)| ≤ j` (with `u' = du/ds`, so that `s⃛ = √x·u'`).
//!
//! Where the rows come from:
//! - joint velocity `θ̇ = θ'ṡ`: `b = θ'²` as an upper bound on `x` (`x·θ'² ≤ v²`, the limit of the
//!   side `θ'` points to);
//! - joint acceleration `θ̈ = θ'u + θ''x`: `a = θ'`, `b = θ''`;
//! - TCP speed `|ṗ| = ṡ` (`|p'| = 1`): `x ≤ v²`;
//! - TCP acceleration `p̈ = p'u + p''x` (in the path's vertical plane, `p' ⟂ p''`): the circle
//!   `|p̈| ≤ A` replaced by its inscribed regular polygon (conservative);
//! - joint jerk `θ⃛ = √x(θ'u' + 3θ''u + θ'''x)` and TCP jerk `p⃛ = √x(p'u' + 3p''u + p'''x)` (the
//!   latter through the inscribed polygon of its plane): [`JerkRow`]s, handled by the jerk stage.
//!
//! - joint torque of the lumped dynamics (issue 11), `τ = A(s)u + B(s)x + C(s)` exactly
//!   ([`crate::robot::dynamics::DeltaDynamics::torque_rows`], `C` the gravity torque at rest):
//!   `lo − C ≤ A·u + B·x ≤ hi − C`.
//!
//! A new kind of row is one more [`RowSource`] implementation.

// Solver internals: every type is documented, its plain numeric fields (rows, coefficients) are not.
#![allow(missing_docs)]

use crate::robot::dynamics::{DeltaDynamics, TorqueRows};
use crate::robot::kinematics::JointDerivatives;
use crate::task::door::PathPoint;
use nalgebra::Vector3;

/// Which limit a row or a measured extreme belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    JointPosition,
    JointVelocity,
    JointAcceleration,
    JointJerk,
    /// Motor torque (N·m): an affine function of `(x, u)`, not a pure power of the time scale.
    JointTorque,
    TcpSpeed,
    TcpAcceleration,
    TcpJerk,
}

impl Quantity {
    /// Lower-case name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::JointPosition => "joint position",
            Quantity::JointVelocity => "joint velocity",
            Quantity::JointAcceleration => "joint acceleration",
            Quantity::JointJerk => "joint jerk",
            Quantity::JointTorque => "joint torque",
            Quantity::TcpSpeed => "TCP speed",
            Quantity::TcpAcceleration => "TCP acceleration",
            Quantity::TcpJerk => "TCP jerk",
        }
    }
    /// The power of the time scale: a uniform stretch `t → k·t` divides this quantity by `k^order`
    /// (for torque, its part beyond the gravity torque at rest, which is a function of `s` alone).
    pub fn order(self) -> i32 {
        match self {
            Quantity::JointPosition => 0,
            Quantity::JointVelocity | Quantity::TcpSpeed => 1,
            Quantity::JointAcceleration | Quantity::TcpAcceleration | Quantity::JointTorque => 2,
            Quantity::JointJerk | Quantity::TcpJerk => 3,
        }
    }
}

/// A limit: the quantity and, for joint limits, the 0-based joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LimitId {
    pub quantity: Quantity,
    /// 0-based joint index for joint limits, `None` for TCP limits.
    pub joint: Option<usize>,
}

impl std::fmt::Display for LimitId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.joint {
            Some(j) => write!(f, "{} of joint {}", self.quantity.name(), j + 1),
            None => f.write_str(self.quantity.name()),
        }
    }
}

/// A closed interval `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub lo: f64,
    pub hi: f64,
}

impl Bounds {
    /// `[−x, x]`.
    pub fn symmetric(x: f64) -> Self {
        Bounds { lo: -x, hi: x }
    }
}

/// The limits of the time-optimal planner (SI units: rad, rad/s, rad/s², rad/s³, m/s, m/s², m/s³).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalLimits {
    /// Per-joint velocity range; `lo < 0 < hi` (the motion starts and ends at rest).
    pub velocity: [Bounds; 3],
    /// Per-joint acceleration range; `lo < 0 < hi`.
    pub acceleration: [Bounds; 3],
    /// Per-joint symmetric jerk limit (> 0); `None` gives the bang-bang time-optimal profile.
    pub jerk: Option<[f64; 3]>,
    /// Per-joint position range; checked along the path (a path outside it is infeasible).
    pub position: Option<[Bounds; 3]>,
    /// Bound on the TCP speed `|ṗ|`.
    pub tcp_speed: Option<f64>,
    /// Bound on the TCP acceleration `|p̈|`.
    pub tcp_acceleration: Option<f64>,
    /// Bound on the TCP jerk `|p⃛|` (needs a joint jerk limit too: it is a jerk-stage row).
    pub tcp_jerk: Option<f64>,
    /// Per-joint motor torque ranges (N·m) under a dynamic model.
    pub torque: Option<TorqueLimit>,
}

/// Motor torque limits and the model that computes the torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueLimit {
    /// Per-joint torque range (N·m), `lo < hi` (gravity makes it asymmetric in use; the range may be too).
    pub range: [Bounds; 3],
    /// The lumped rigid-body model (payload included).
    pub dynamics: DeltaDynamics,
}

impl OptimalLimits {
    /// The planner's limits from the public [`crate::limits::JointLimits`]: velocity,
    /// acceleration and jerk ranges by their smaller side (the planner's rows are symmetric about
    /// zero, so this is conservative), the position and torque ranges as they are.
    ///
    /// Errors: `InvalidInput` when `l` has a torque limit and `dynamics` is `None` (the torques
    /// cannot be computed without the model).
    pub fn from_joint_limits(l: &crate::limits::JointLimits, dynamics: Option<&DeltaDynamics>) -> crate::error::Result<Self> {
        use crate::limits::Quantity;
        let sym = |q: Quantity| l.get(q).map(|r| r.map(|x| Bounds::symmetric((-x.lo).min(x.hi))));
        let torque = match (l.get(Quantity::Torque), dynamics) {
            (None, _) => None,
            (Some(r), Some(d)) => Some(TorqueLimit { range: r.map(|x| Bounds { lo: x.lo, hi: x.hi }), dynamics: *d }),
            (Some(_), None) => {
                return Err(crate::error::Error::InvalidInput(
                    "limits.torque is set: pass dynamics=DeltaDynamics(...) so that the torques can be computed".into(),
                ))
            }
        };
        Ok(OptimalLimits {
            velocity: sym(Quantity::Velocity).unwrap_or([Bounds::symmetric(f64::INFINITY); 3]),
            acceleration: sym(Quantity::Acceleration).unwrap_or([Bounds::symmetric(f64::INFINITY); 3]),
            jerk: sym(Quantity::Jerk).map(|b| b.map(|x| x.hi)),
            position: l.get(Quantity::Position).map(|r| r.map(|x| Bounds { lo: x.lo, hi: x.hi })),
            tcp_speed: None,
            tcp_acceleration: None,
            tcp_jerk: None,
            torque,
        })
    }

    /// The same symmetric velocity, acceleration and (optional) jerk limit on every joint, no
    /// position or TCP limits.
    pub fn symmetric(velocity: f64, acceleration: f64, jerk: Option<f64>) -> Self {
        OptimalLimits {
            velocity: [Bounds::symmetric(velocity); 3],
            acceleration: [Bounds::symmetric(acceleration); 3],
            jerk: jerk.map(|j| [j; 3]),
            position: None,
            tcp_speed: None,
            tcp_acceleration: None,
            tcp_jerk: None,
            torque: None,
        }
    }
}

/// What the rows need of one grid node: the arc length, the path point with its derivatives, and
/// the joint angles with their path derivatives (θ', θ'', θ'''; `d3_left` is θ''' on the segment
/// that ends at the node, which differs from `joint.d3` at a line/PH joint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    pub s: f64,
    pub point: PathPoint,
    pub joint: JointDerivatives,
    /// `p'''` from the left (at segment joints; equal to `point.d3` elsewhere).
    pub d3_left: Vector3<f64>,
    /// θ''' from the left.
    pub joint_d3_left: Vector3<f64>,
    /// The torque rows `τ = a·u + b·x + c` at the node, when the limits include torque.
    pub torque: Option<TorqueRows>,
}

/// One row `lo ≤ a·u + b·x ≤ hi` at a node (`x = ṡ²`, `u = s̈`); either side may be infinite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub a: f64,
    pub b: f64,
    pub lo: f64,
    pub hi: f64,
    pub limit: LimitId,
}

/// One jerk row `|√x·(c_du·u' + c_u·u + c_x·x)| ≤ limit` at a node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkRow {
    pub c_du: f64,
    pub c_u: f64,
    pub c_x: f64,
    pub limit: f64,
    pub id: LimitId,
}

/// A source of rows at a node. The constraint set is a list of sources; adding a kind of limit
/// is adding a source.
pub trait RowSource: Send + Sync {
    /// Appends this source's `(x, u)` rows at `node` to `out`.
    fn rows(&self, node: &Node, out: &mut Vec<Row>);
    /// Appends this source's jerk rows at `node` (left or right of a segment joint) to `out`.
    fn jerk_rows(&self, _node: &Node, _left: bool, _out: &mut Vec<JerkRow>) {}
}

/// Joint velocity: `x·θ'² ≤ v²` with `v` the limit on the side of `θ'`.
pub struct JointVelocity(pub [Bounds; 3]);
/// Joint acceleration: `lo ≤ θ'u + θ''x ≤ hi`.
pub struct JointAcceleration(pub [Bounds; 3]);
/// Joint jerk: `|√x(θ'u' + 3θ''u + θ'''x)| ≤ j`.
pub struct JointJerk(pub [f64; 3]);
/// Joint torque: `lo − c ≤ a·u + b·x ≤ hi − c` from the node's [`TorqueRows`].
pub struct JointTorque(pub [Bounds; 3]);
/// TCP speed: `x ≤ v²`.
pub struct TcpSpeed(pub f64);
/// TCP acceleration, the inscribed polygon of `|p'u + p''x| ≤ A` with `sides` sides.
pub struct TcpAcceleration {
    pub limit: f64,
    pub sides: usize,
}
/// TCP jerk, the inscribed polygon of `|√x(p'u' + 3p''u + p'''x)| ≤ J` with `sides` sides.
pub struct TcpJerk {
    pub limit: f64,
    pub sides: usize,
}

impl RowSource for JointVelocity {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        for j in 0..3 {
            let d = node.joint.d1[j];
            let v = if d >= 0.0 { self.0[j].hi } else { -self.0[j].lo };
            let limit = LimitId { quantity: Quantity::JointVelocity, joint: Some(j) };
            out.push(Row { a: 0.0, b: d * d, lo: f64::NEG_INFINITY, hi: v * v, limit });
        }
    }
}

impl RowSource for JointAcceleration {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        for j in 0..3 {
            let limit = LimitId { quantity: Quantity::JointAcceleration, joint: Some(j) };
            out.push(Row { a: node.joint.d1[j], b: node.joint.d2[j], lo: self.0[j].lo, hi: self.0[j].hi, limit });
        }
    }
}

impl RowSource for JointJerk {
    fn rows(&self, _node: &Node, _out: &mut Vec<Row>) {}
    fn jerk_rows(&self, node: &Node, left: bool, out: &mut Vec<JerkRow>) {
        let d3 = if left { node.joint_d3_left } else { node.joint.d3 };
        for j in 0..3 {
            let id = LimitId { quantity: Quantity::JointJerk, joint: Some(j) };
            out.push(JerkRow { c_du: node.joint.d1[j], c_u: 3.0 * node.joint.d2[j], c_x: d3[j], limit: self.0[j], id });
        }
    }
}

impl RowSource for JointTorque {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        let Some(t) = node.torque else { return };
        for j in 0..3 {
            let limit = LimitId { quantity: Quantity::JointTorque, joint: Some(j) };
            out.push(Row { a: t.a[j], b: t.b[j], lo: self.0[j].lo - t.c[j], hi: self.0[j].hi - t.c[j], limit });
        }
    }
}

impl RowSource for TcpSpeed {
    fn rows(&self, _node: &Node, out: &mut Vec<Row>) {
        let limit = LimitId { quantity: Quantity::TcpSpeed, joint: None };
        out.push(Row { a: 0.0, b: 1.0, lo: f64::NEG_INFINITY, hi: self.0 * self.0, limit });
    }
}

/// The in-plane unit directions of a regular polygon with `sides` sides: the plane is spanned by
/// the horizontal path direction `h` and the vertical.
fn polygon(sides: usize, k: usize, h: &Vector3<f64>) -> Vector3<f64> {
    let phi = std::f64::consts::TAU * (k as f64 + 0.5) / sides as f64;
    phi.cos() * h + phi.sin() * Vector3::z()
}

/// The horizontal unit direction of the path's plane, from a tangent or curvature vector.
fn plane_dir(node: &Node) -> Vector3<f64> {
    let t = node.point.d1;
    let hz = nalgebra::Vector2::new(t.x, t.y);
    let n = node.point.d2;
    let hz = if hz.norm() > 1e-9 { hz } else { nalgebra::Vector2::new(n.x, n.y) };
    if hz.norm() > 0.0 {
        let hz = hz.normalize();
        Vector3::new(hz.x, hz.y, 0.0)
    } else {
        Vector3::x()
    }
}

impl RowSource for TcpAcceleration {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        let limit = LimitId { quantity: Quantity::TcpAcceleration, joint: None };
        let sides = self.sides.max(4);
        let inner = self.limit * (std::f64::consts::PI / sides as f64).cos();
        let h = plane_dir(node);
        for k in 0..sides {
            let n = polygon(sides, k, &h);
            out.push(Row { a: n.dot(&node.point.d1), b: n.dot(&node.point.d2), lo: f64::NEG_INFINITY, hi: inner, limit });
        }
    }
}

impl RowSource for TcpJerk {
    fn rows(&self, _node: &Node, _out: &mut Vec<Row>) {}
    fn jerk_rows(&self, node: &Node, left: bool, out: &mut Vec<JerkRow>) {
        let id = LimitId { quantity: Quantity::TcpJerk, joint: None };
        let sides = self.sides.max(4);
        // The polygon is symmetric, so the |…| of a jerk row covers the opposite side: half of them.
        let inner = self.limit * (std::f64::consts::PI / sides as f64).cos();
        let h = plane_dir(node);
        let d3 = if left { node.d3_left } else { node.point.d3 };
        for k in 0..sides / 2 {
            let n = polygon(sides, k, &h);
            out.push(JerkRow { c_du: n.dot(&node.point.d1), c_u: 3.0 * n.dot(&node.point.d2), c_x: n.dot(&d3), limit: inner, id });
        }
    }
}

/// The constraint set: a list of row sources.
pub struct ConstraintSet {
    pub sources: Vec<Box<dyn RowSource>>,
}

impl ConstraintSet {
    /// The sources for `limits` (TCP polygons with 48 sides: within 0.22% of the circle).
    pub fn new(limits: &OptimalLimits) -> Self {
        let mut sources: Vec<Box<dyn RowSource>> =
            vec![Box::new(JointVelocity(limits.velocity)), Box::new(JointAcceleration(limits.acceleration))];
        if let Some(t) = limits.torque {
            sources.push(Box::new(JointTorque(t.range)));
        }
        if let Some(v) = limits.tcp_speed {
            sources.push(Box::new(TcpSpeed(v)));
        }
        if let Some(a) = limits.tcp_acceleration {
            sources.push(Box::new(TcpAcceleration { limit: a, sides: 48 }));
        }
        if let Some(j) = limits.jerk {
            sources.push(Box::new(JointJerk(j)));
        }
        if let Some(j) = limits.tcp_jerk {
            sources.push(Box::new(TcpJerk { limit: j, sides: 48 }));
        }
        ConstraintSet { sources }
    }

    /// All `(x, u)` rows at `node`.
    pub fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        out.clear();
        for src in &self.sources {
            src.rows(node, out);
        }
    }

    /// All jerk rows at `node` (from the left of a segment joint when `left`).
    pub fn jerk_rows(&self, node: &Node, left: bool, out: &mut Vec<JerkRow>) {
        out.clear();
        for src in &self.sources {
            src.jerk_rows(node, left, out);
        }
    }
}
