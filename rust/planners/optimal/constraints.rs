//! The constraint set of the time-optimal parameterisation: at every grid node, rows that are
//! linear in `x = ṡ²` and `u = s̈`, `lo ≤ a·u + b·x ≤ hi`, and the jerk rows
//! `lo ≤ √x · (c_du·u' + c_u·u + c_x·x) ≤ hi` (with `u' = du/ds`, so that `s⃛ = √x·u'`), all built
//! from the one limit vocabulary ([`crate::limits::Limits`]), asymmetric ranges as they are.
//!
//! Where the rows come from:
//! - joint velocity `θ̇ = θ'ṡ`: `b = θ'²` as an upper bound on `x` (`x·θ'² ≤ v²`, `v` the limit of
//!   the side `θ'` points to, since `ṡ ≥ 0`);
//! - joint acceleration `θ̈ = θ'u + θ''x`: `a = θ'`, `b = θ''`, the range as it is;
//! - joint torque of the lumped dynamics, `τ = A(s)u + B(s)x + C(s)` exactly
//!   ([`crate::robot::dynamics::DeltaDynamics::torque_rows`], `C` the gravity torque at rest):
//!   `lo − C ≤ A·u + B·x ≤ hi − C`;
//! - TCP speed `|ṗ| = ṡ` (`|p'| = 1`): `x ≤ v²`;
//! - TCP acceleration `p̈ = p'u + p''x` (in the path's vertical plane): the circle `|p̈| ≤ A` by a
//!   regular polygon of its plane, inscribed ([`Fit::Inside`], conservative: what the planner
//!   keeps) or circumscribed ([`Fit::Outside`], a relaxation: what a lower bound needs); on a
//!   straight segment (`p'' = p''' = 0`) the TCP acceleration and jerk lie along the unit tangent,
//!   so one exact row `|u| ≤ A` (`|√x·u'| ≤ J`) replaces the polygon;
//! - joint jerk `θ⃛ = √x(θ'u' + 3θ''u + θ'''x)` and TCP jerk `p⃛ = √x(p'u' + 3p''u + p'''x)` (the
//!   latter through the polygon of its plane): [`JerkRow`]s, handled by the jerk stage.
//!
//! A new kind of row is one more [`RowSource`] implementation.

// Solver internals: every type is documented, its plain numeric fields (rows, coefficients) are not.
#![allow(missing_docs)]

use crate::limits::{Limits, Quantity, Range};
use crate::robot::dynamics::{TorqueFrame, TorqueRows};
use crate::robot::kinematics::JointDerivatives;
use crate::task::door::PathPoint;
use nalgebra::Vector3;

/// Which limit a row or a measured extreme belongs to: the quantity and, for joint limits, the
/// 0-based joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LimitId {
    pub quantity: Quantity,
    /// 0-based joint index for joint limits, `None` for TCP limits.
    pub joint: Option<usize>,
}

impl std::fmt::Display for LimitId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.joint {
            Some(j) => write!(f, "{} of joint {}", self.quantity.label(), j + 1),
            None => f.write_str(self.quantity.label()),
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
    /// θ', θ'', θ''' halfway along the stage after the node (None at the last node): the dense
    /// check's test of its interpolant on that stage.
    pub joint_mid: Option<JointDerivatives>,
    /// The torque's position-only parts at the node, when the limits include torque.
    pub frame: Option<TorqueFrame>,
    /// The same at a quarter, a half and three quarters of the stage after the node (None at the
    /// last node): the points of the dense check's interpolant of them and its test.
    pub stage_frames: Option<[TorqueFrame; 3]>,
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

/// One jerk row `lo ≤ √x·(c_du·u' + c_u·u + c_x·x) ≤ hi` at a node (`lo < 0 < hi`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkRow {
    pub c_du: f64,
    pub c_u: f64,
    pub c_x: f64,
    pub lo: f64,
    pub hi: f64,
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

/// How a norm bound (a circle in the path's plane) becomes rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fit {
    /// The inscribed polygon: every point it allows is within the circle (the planner's rows).
    Inside,
    /// The circumscribed polygon: every point of the circle is allowed (a relaxation, for bounds).
    Outside,
}

/// Joint velocity: `x·θ'² ≤ v²` with `v` the limit on the side of `θ'`.
pub struct JointVelocity(pub [Range; 3]);
/// Joint acceleration: `lo ≤ θ'u + θ''x ≤ hi`.
pub struct JointAcceleration(pub [Range; 3]);
/// Joint jerk: `lo ≤ √x(θ'u' + 3θ''u + θ'''x) ≤ hi`.
pub struct JointJerk(pub [Range; 3]);
/// Joint torque: `lo − c ≤ a·u + b·x ≤ hi − c` from the node's [`TorqueRows`].
pub struct JointTorque(pub [Range; 3]);
/// TCP speed: `x ≤ v²`.
pub struct TcpSpeed(pub f64);
/// TCP acceleration, the polygon of `|p'u + p''x| ≤ A` with `sides` sides.
pub struct TcpAcceleration {
    pub limit: f64,
    pub sides: usize,
    pub fit: Fit,
}
/// TCP jerk, the polygon of `|√x(p'u' + 3p''u + p'''x)| ≤ J` with `sides` sides.
pub struct TcpJerk {
    pub limit: f64,
    pub sides: usize,
    pub fit: Fit,
}

impl RowSource for JointVelocity {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        for j in 0..3 {
            let d = node.joint.d1[j];
            let v = if d >= 0.0 { self.0[j].hi } else { -self.0[j].lo };
            let limit = LimitId { quantity: Quantity::Velocity, joint: Some(j) };
            out.push(Row { a: 0.0, b: d * d, lo: f64::NEG_INFINITY, hi: v * v, limit });
        }
    }
}

impl RowSource for JointAcceleration {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        for j in 0..3 {
            let limit = LimitId { quantity: Quantity::Acceleration, joint: Some(j) };
            out.push(Row { a: node.joint.d1[j], b: node.joint.d2[j], lo: self.0[j].lo, hi: self.0[j].hi, limit });
        }
    }
}

impl RowSource for JointJerk {
    fn rows(&self, _node: &Node, _out: &mut Vec<Row>) {}
    fn jerk_rows(&self, node: &Node, left: bool, out: &mut Vec<JerkRow>) {
        let d3 = if left { node.joint_d3_left } else { node.joint.d3 };
        for j in 0..3 {
            let id = LimitId { quantity: Quantity::Jerk, joint: Some(j) };
            let r = self.0[j];
            out.push(JerkRow { c_du: node.joint.d1[j], c_u: 3.0 * node.joint.d2[j], c_x: d3[j], lo: r.lo, hi: r.hi, id });
        }
    }
}

impl RowSource for JointTorque {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        let Some(t) = node.torque else { return };
        for j in 0..3 {
            let limit = LimitId { quantity: Quantity::Torque, joint: Some(j) };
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

/// The apothem of the polygon for a circle of radius `r`.
fn apothem(r: f64, sides: usize, fit: Fit) -> f64 {
    match fit {
        Fit::Inside => r * (std::f64::consts::PI / sides as f64).cos(),
        Fit::Outside => r,
    }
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

/// True where the path is straight at the node (on the given side for the third derivative): the
/// curvature vector and its derivative vanish, so every TCP quantity lies along the tangent.
fn straight(d2: &Vector3<f64>, d3: &Vector3<f64>) -> bool {
    d2.norm() <= 1e-9 && *d3 == Vector3::zeros()
}

impl RowSource for TcpAcceleration {
    fn rows(&self, node: &Node, out: &mut Vec<Row>) {
        let limit = LimitId { quantity: Quantity::TcpAcceleration, joint: None };
        if straight(&node.point.d2, &node.point.d3) && straight(&node.point.d2, &node.d3_left) {
            // p̈ = p'·u with |p'| = 1: exact.
            out.push(Row { a: 1.0, b: 0.0, lo: -self.limit, hi: self.limit, limit });
            return;
        }
        let sides = self.sides.max(4);
        let inner = apothem(self.limit, sides, self.fit);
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
        // The polygon is symmetric, so the two sides of a jerk row cover opposite directions: half of them.
        let inner = apothem(self.limit, sides, self.fit);
        let h = plane_dir(node);
        let d3 = if left { node.d3_left } else { node.point.d3 };
        if straight(&node.point.d2, &d3) {
            // p⃛ = p'·√x·u' with |p'| = 1: exact.
            out.push(JerkRow { c_du: 1.0, c_u: 0.0, c_x: 0.0, lo: -self.limit, hi: self.limit, id });
            return;
        }
        for k in 0..sides / 2 {
            let n = polygon(sides, k, &h);
            out.push(JerkRow { c_du: n.dot(&node.point.d1), c_u: 3.0 * n.dot(&node.point.d2), c_x: n.dot(&d3), lo: -inner, hi: inner, id });
        }
    }
}

/// The constraint set: a list of row sources.
pub struct ConstraintSet {
    pub sources: Vec<Box<dyn RowSource>>,
}

/// Sides of the TCP polygons: the inscribed one is within 0.22% of the circle.
pub const TCP_POLYGON_SIDES: usize = 48;

impl ConstraintSet {
    /// The sources for `limits`, TCP norms fitted by `fit`, jerk rows only when `jerk`.
    pub fn new(limits: &Limits, fit: Fit, jerk: bool) -> Self {
        let sides = TCP_POLYGON_SIDES;
        let mut sources: Vec<Box<dyn RowSource>> = Vec::new();
        let j = &limits.joint;
        if let Some(v) = j.get(Quantity::Velocity) {
            sources.push(Box::new(JointVelocity(*v)));
        }
        if let Some(a) = j.get(Quantity::Acceleration) {
            sources.push(Box::new(JointAcceleration(*a)));
        }
        if let (Some(t), Some(_)) = (j.get(Quantity::Torque), limits.dynamics) {
            sources.push(Box::new(JointTorque(*t)));
        }
        if let Some(v) = limits.tcp.speed {
            sources.push(Box::new(TcpSpeed(v)));
        }
        if let Some(a) = limits.tcp.acceleration {
            sources.push(Box::new(TcpAcceleration { limit: a, sides, fit }));
        }
        if jerk {
            if let Some(r) = j.get(Quantity::Jerk) {
                sources.push(Box::new(JointJerk(*r)));
            }
            if let Some(l) = limits.tcp.jerk {
                sources.push(Box::new(TcpJerk { limit: l, sides, fit }));
            }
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
