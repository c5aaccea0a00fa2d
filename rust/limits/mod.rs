//! The limits a motion must keep, and how much of them it uses: the one limit vocabulary of the
//! core, which every planner, check and binding takes.
//!
//! - [`Quantity`]: the joint quantities (angle, rate, acceleration, jerk, motor torque) and the TCP
//!   ones (speed, acceleration and jerk, each a norm).
//! - [`Range`]: one limit `lo < hi`, and [`Range::usage`], **the one usage rule**: the fraction of
//!   the limit on the value's side, measured from zero when the range holds zero (every rate,
//!   acceleration and jerk range does), else from the middle of the range; never negative.
//!   For a rate, acceleration or jerk that is the factor a uniform slow-down divides by (its
//!   power of the time scale), so `used ≤ 1` is within the limit and a stretch by
//!   `used^(1/order)` meets it.
//! - [`JointLimits`] (per joint), [`CartesianLimits`] (TCP norms) and [`Limits`], what a planner
//!   keeps: both, with the dynamic model that turns a motion into torques when torque is limited.
//! - [`Margin`]: how much of one limit a motion uses, when and where along its path.
//! - [`LIMIT_TOL`]: the one tolerance. Every planner returns motions whose exact extremes
//!   ([`extremes`]) use at most `1` of every limit; every check (the CLI, cycles, exports,
//!   batches) accepts `used ≤ 1 + LIMIT_TOL`, which covers the exact extremes' own 1e-6 accuracy.
//!
//! Joints are numbered 1-3 in everything a person reads (messages, [`Margin::joint`]): joint `i`
//! is the paper's arm `i`. Array indices (`[Range; 3]`, numpy columns) count from 0.

use crate::error::{Error, Result};
use crate::robot::dynamics::DeltaDynamics;

pub mod extremes;

/// Largest `used` a check accepts (`used ≤ 1 + LIMIT_TOL`): the planners guarantee `used ≤ 1` on
/// the exact extremes, which are themselves within 1e-6 relative of the true extremes.
pub const LIMIT_TOL: f64 = 1e-6;

/// Largest joint-angle limit accepted (rad): a full turn, 2π. A revolute Delta arm swings well
/// under half a turn, so a limit beyond it is almost always degrees given where radians are
/// expected.
pub const MAX_JOINT_ANGLE: f64 = std::f64::consts::TAU;

/// A limited quantity: five per joint, three of the TCP (norms of its velocity, acceleration and
/// jerk vectors).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quantity {
    /// Joint angle θ (rad).
    Position,
    /// Joint rate θ̇ (rad/s).
    Velocity,
    /// Joint acceleration θ̈ (rad/s²).
    Acceleration,
    /// Joint jerk θ⃛ (rad/s³).
    Jerk,
    /// Motor torque τ (N·m).
    Torque,
    /// TCP speed |ṗ| (m/s).
    TcpSpeed,
    /// TCP acceleration |p̈| (m/s²).
    TcpAcceleration,
    /// TCP jerk |p⃛| (m/s³).
    TcpJerk,
}

impl Quantity {
    /// Every quantity, in index order.
    pub const ALL: [Quantity; 8] = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Acceleration,
        Quantity::Jerk,
        Quantity::Torque,
        Quantity::TcpSpeed,
        Quantity::TcpAcceleration,
        Quantity::TcpJerk,
    ];
    /// How many quantities there are.
    pub const COUNT: usize = 8;
    /// The joint quantities.
    pub const JOINT: [Quantity; 5] = [Quantity::Position, Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk, Quantity::Torque];
    /// The TCP quantities.
    pub const TCP: [Quantity; 3] = [Quantity::TcpSpeed, Quantity::TcpAcceleration, Quantity::TcpJerk];

    /// The position of this quantity in [`Quantity::ALL`] and in per-quantity arrays.
    pub fn index(self) -> usize {
        self as usize
    }
    /// True for the per-joint quantities, false for the TCP norms.
    pub fn is_joint(self) -> bool {
        self.index() < 5
    }
    /// Channels of the quantity: 3 (one per joint) or 1 (a TCP norm).
    pub fn channels(self) -> usize {
        if self.is_joint() {
            3
        } else {
            1
        }
    }
    /// The quantity's name as the API spells it ("position", …, "tcp_speed").
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Jerk => "jerk",
            Quantity::Torque => "torque",
            Quantity::TcpSpeed => "tcp_speed",
            Quantity::TcpAcceleration => "tcp_acceleration",
            Quantity::TcpJerk => "tcp_jerk",
        }
    }
    /// The quantity as a sentence names it ("joint velocity", "TCP speed").
    pub fn label(self) -> &'static str {
        match self {
            Quantity::Position => "joint position",
            Quantity::Velocity => "joint velocity",
            Quantity::Acceleration => "joint acceleration",
            Quantity::Jerk => "joint jerk",
            Quantity::Torque => "joint torque",
            Quantity::TcpSpeed => "TCP speed",
            Quantity::TcpAcceleration => "TCP acceleration",
            Quantity::TcpJerk => "TCP jerk",
        }
    }
    /// The SI unit of the quantity.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Position => "rad",
            Quantity::Velocity => "rad/s",
            Quantity::Acceleration => "rad/s²",
            Quantity::Jerk => "rad/s³",
            Quantity::Torque => "N·m",
            Quantity::TcpSpeed => "m/s",
            Quantity::TcpAcceleration => "m/s²",
            Quantity::TcpJerk => "m/s³",
        }
    }
    /// The power of the time scale: a uniform stretch `t → k·t` divides the quantity by
    /// `k^order` (torque: its part beyond the gravity torque at rest, which a stretch leaves).
    pub fn order(self) -> i32 {
        match self {
            Quantity::Position => 0,
            Quantity::Velocity | Quantity::TcpSpeed => 1,
            Quantity::Acceleration | Quantity::TcpAcceleration | Quantity::Torque => 2,
            Quantity::Jerk | Quantity::TcpJerk => 3,
        }
    }
    /// The quantity of a name as [`Quantity::name`] spells it.
    pub fn from_name(name: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.name() == name)
    }
}

/// A closed range `lo < hi` of one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The lower limit.
    pub lo: f64,
    /// The upper limit.
    pub hi: f64,
}

impl Range {
    /// A checked range: both finite with `lo < hi`; `what` names it in the error.
    pub fn new(what: &str, lo: f64, hi: f64) -> Result<Range> {
        if lo.is_finite() && hi.is_finite() && lo < hi {
            Ok(Range { lo, hi })
        } else {
            Err(Error::InvalidInput(format!("{what}: a limit needs finite lo < hi, got ({lo}, {hi})")))
        }
    }
    /// `(−x, x)` for a finite `x > 0`.
    pub fn symmetric(what: &str, x: f64) -> Result<Range> {
        if x.is_finite() && x > 0.0 {
            Ok(Range { lo: -x, hi: x })
        } else {
            Err(Error::InvalidInput(format!("{what}: a symmetric limit must be a finite number > 0, got {x}")))
        }
    }
    /// Where usage is measured from: zero when the range holds it, else the middle.
    pub fn reference(&self) -> f64 {
        if self.lo < 0.0 && self.hi > 0.0 {
            0.0
        } else {
            0.5 * (self.lo + self.hi)
        }
    }
    /// The limit of one side.
    pub fn side(&self, upper: bool) -> f64 {
        if upper {
            self.hi
        } else {
            self.lo
        }
    }
    /// **The usage rule**: how much of the limit on side `upper` the value uses,
    /// `max(0, (value − ref)/(limit − ref))` with `ref` the [`reference`](Self::reference). A value
    /// on the other side of the reference uses none of this side. NaN stays NaN (never within).
    pub fn usage(&self, value: f64, upper: bool) -> f64 {
        let r = self.reference();
        let u = (value - r) / (self.side(upper) - r);
        if u < 0.0 {
            0.0
        } else {
            u
        }
    }
    /// **The stretch rule of a quantity with a part at rest**: a motion run `k` times slower turns
    /// `rest + scaled` into `rest + scaled/k²` (the joint torque: gravity stays, the inertial part
    /// falls with the acceleration). The `k²` that brings it onto the limit on the side `scaled`
    /// points to is `scaled/(side − rest)`; it is not finite, or negative, when `rest` alone is on
    /// or beyond that side (no stretch helps).
    pub fn stretch_squared(&self, scaled: f64, rest: f64) -> f64 {
        scaled / (self.side(scaled >= 0.0) - rest)
    }
    /// The smaller magnitude of the two sides: a symmetric limit that this range contains (when it
    /// holds zero).
    pub fn inner_magnitude(&self) -> f64 {
        (-self.lo).min(self.hi)
    }
}

/// Joint limits: position, velocity and acceleration always; jerk and torque when given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// `ranges[quantity index][joint index]` for the five joint quantities, `None` for a quantity
    /// that is not limited.
    ranges: [Option<[Range; 3]>; 5],
}

impl JointLimits {
    /// Limits on position, velocity and acceleration, one range per joint. Velocity and acceleration
    /// ranges must contain 0 strictly inside (a joint that cannot stop cannot be planned).
    pub fn new(position: [Range; 3], velocity: [Range; 3], acceleration: [Range; 3]) -> Result<JointLimits> {
        let mut out = JointLimits { ranges: [None; 5] };
        out.set(Quantity::Position, Some(position))?;
        out.set(Quantity::Velocity, Some(velocity))?;
        out.set(Quantity::Acceleration, Some(acceleration))?;
        Ok(out)
    }
    /// Symmetric limits, the same for every joint.
    pub fn symmetric(position: f64, velocity: f64, acceleration: f64) -> Result<JointLimits> {
        let all = |q: Quantity, x: f64| -> Result<[Range; 3]> { Ok([Range::symmetric(q.name(), x)?; 3]) };
        JointLimits::new(all(Quantity::Position, position)?, all(Quantity::Velocity, velocity)?, all(Quantity::Acceleration, acceleration)?)
    }
    /// The same limits with a symmetric jerk limit `j` on every joint.
    pub fn with_jerk(mut self, j: f64) -> Result<JointLimits> {
        self.set(Quantity::Jerk, Some([Range::symmetric("jerk", j)?; 3]))?;
        Ok(self)
    }
    /// Sets (or, with `None`, removes) the limit of the joint quantity `quantity`; position,
    /// velocity and acceleration cannot be removed.
    pub fn set(&mut self, quantity: Quantity, ranges: Option<[Range; 3]>) -> Result<()> {
        if !quantity.is_joint() {
            return Err(Error::InvalidInput(format!("{} is not a joint quantity: it goes in CartesianLimits", quantity.name())));
        }
        match ranges {
            None if quantity.index() < 3 => {
                return Err(Error::InvalidInput(format!("the {} limit is required", quantity.name())));
            }
            Some(rs) => {
                for (j, r) in rs.iter().enumerate() {
                    Range::new(&format!("{} limit of joint {}", quantity.name(), j + 1), r.lo, r.hi)?;
                    if quantity == Quantity::Position && !(r.lo.abs() <= MAX_JOINT_ANGLE && r.hi.abs() <= MAX_JOINT_ANGLE) {
                        return Err(Error::InvalidInput(format!(
                            "position limit of joint {}: ({}, {}) rad reaches beyond ±2π rad (a full turn of the arm): joint \
                             angles are in radians; this looks like degrees — did you mean ({}, {}) rad?",
                            j + 1,
                            r.lo,
                            r.hi,
                            sig(r.lo.to_radians(), 4),
                            sig(r.hi.to_radians(), 4)
                        )));
                    }
                    if quantity != Quantity::Position && quantity != Quantity::Torque && !(r.lo < 0.0 && r.hi > 0.0) {
                        return Err(Error::InvalidInput(format!(
                            "{} limit of joint {}: need lo < 0 < hi (the joint must be able to stop), got ({}, {})",
                            quantity.name(),
                            j + 1,
                            r.lo,
                            r.hi
                        )));
                    }
                }
            }
            None => {}
        }
        self.ranges[quantity.index()] = ranges;
        Ok(())
    }
    /// The ranges of the joint quantity `quantity`, if it is limited (`None` for TCP quantities).
    pub fn get(&self, quantity: Quantity) -> Option<&[Range; 3]> {
        self.ranges.get(quantity.index()).and_then(|r| r.as_ref())
    }
    /// The limited quantities, in index order.
    pub fn quantities(&self) -> impl Iterator<Item = Quantity> + '_ {
        Quantity::JOINT.into_iter().filter(|q| self.ranges[q.index()].is_some())
    }
    /// The same limits without jerk.
    pub fn without_jerk(mut self) -> JointLimits {
        self.ranges[Quantity::Jerk.index()] = None;
        self
    }
}

/// Limits on the TCP (the platform centre): norms of its velocity, acceleration and jerk vectors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CartesianLimits {
    /// Bound on `|ṗ|` (m/s).
    pub speed: Option<f64>,
    /// Bound on `|p̈|` (m/s²): a suction cup's hold is an acceleration limit.
    pub acceleration: Option<f64>,
    /// Bound on `|p⃛|` (m/s³).
    pub jerk: Option<f64>,
}

impl CartesianLimits {
    /// Checked TCP limits: each a finite number > 0 or `None`.
    pub fn new(speed: Option<f64>, acceleration: Option<f64>, jerk: Option<f64>) -> Result<Self> {
        for (name, v) in [("speed", speed), ("acceleration", acceleration), ("jerk", jerk)] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::InvalidInput(format!("CartesianLimits.{name} must be a finite number > 0 or None, got {v}")));
                }
            }
        }
        Ok(CartesianLimits { speed, acceleration, jerk })
    }
    /// The bound of a TCP quantity, if set.
    pub fn get(&self, quantity: Quantity) -> Option<f64> {
        match quantity {
            Quantity::TcpSpeed => self.speed,
            Quantity::TcpAcceleration => self.acceleration,
            Quantity::TcpJerk => self.jerk,
            _ => None,
        }
    }
    /// True when no TCP limit is set.
    pub fn is_empty(&self) -> bool {
        self.speed.is_none() && self.acceleration.is_none() && self.jerk.is_none()
    }
    /// The limited quantities, in index order.
    pub fn quantities(&self) -> impl Iterator<Item = Quantity> + '_ {
        Quantity::TCP.into_iter().filter(|q| self.get(*q).is_some())
    }
}

/// Everything a planned motion must keep: joint limits, TCP limits, and the dynamic model the
/// torques are computed with (required exactly when the joint limits limit torque).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Per-joint limits.
    pub joint: JointLimits,
    /// TCP limits.
    pub tcp: CartesianLimits,
    /// The lumped rigid-body model (payload included), for torque limits.
    pub dynamics: Option<DeltaDynamics>,
}

impl Limits {
    /// Checked limits: a torque limit needs `dynamics`.
    pub fn new(joint: JointLimits, tcp: CartesianLimits, dynamics: Option<DeltaDynamics>) -> Result<Self> {
        if joint.get(Quantity::Torque).is_some() && dynamics.is_none() {
            return Err(Error::InvalidInput(
                "limits.torque is set: pass dynamics=DeltaDynamics(...) so that the torques can be computed".into(),
            ));
        }
        Ok(Limits { joint, tcp, dynamics })
    }
    /// Joint limits only.
    pub fn joint(joint: JointLimits) -> Result<Self> {
        Limits::new(joint, CartesianLimits::default(), None)
    }
    /// The limited quantities (joint, then TCP), in index order.
    pub fn quantities(&self) -> impl Iterator<Item = Quantity> + '_ {
        self.joint.quantities().chain(self.tcp.quantities())
    }
    /// Whether `quantity` is limited.
    pub fn has(&self, quantity: Quantity) -> bool {
        if quantity.is_joint() {
            self.joint.get(quantity).is_some()
        } else {
            self.tcp.get(quantity).is_some()
        }
    }
    /// The range of channel `k` (a joint index, or 0 for a TCP quantity), if limited. A TCP norm
    /// bound `b` is the range `(−b, b)`: the norm is never negative, so only its upper side binds.
    pub fn range(&self, quantity: Quantity, k: usize) -> Option<Range> {
        if quantity.is_joint() {
            self.joint.get(quantity).and_then(|r| r.get(k).copied())
        } else {
            self.tcp.get(quantity).map(|b| Range { lo: -b, hi: b })
        }
    }
    /// True when jerk (joint or TCP) is limited: the planner needs its jerk stage.
    pub fn limits_jerk(&self) -> bool {
        self.has(Quantity::Jerk) || self.has(Quantity::TcpJerk)
    }
    /// The same limits without any jerk limit.
    pub fn without_jerk(&self) -> Limits {
        Limits { joint: self.joint.without_jerk(), tcp: CartesianLimits { jerk: None, ..self.tcp }, ..*self }
    }
}

/// How much of one limit a motion uses, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin {
    /// The limited quantity.
    pub quantity: Quantity,
    /// The joint number, 1-3 (the paper's arm i); 0 for a TCP quantity.
    pub joint: usize,
    /// True for the upper limit (the maximum), false for the lower one (the minimum).
    pub upper: bool,
    /// The extreme value of the quantity on that side.
    pub value: f64,
    /// The limit on that side.
    pub limit: f64,
    /// [`Range::usage`]: ≤ 1 is within the limit.
    pub used: f64,
    /// Where `used` is measured from ([`Range::reference`]): 0, or the middle of a range without 0.
    pub reference: f64,
    /// When the extreme occurs (s from the start of the motion).
    pub time: f64,
    /// Where along the path (arc length of the move that holds `time`, m; NaN where the motion does
    /// not say).
    pub s: f64,
    /// The path segment that holds `time`, e.g. `"B-C"` (a dwell: `"dwell"`).
    pub segment: &'static str,
}

impl Margin {
    /// Whether the value is within the limit, as every check asks: `used ≤ 1 + LIMIT_TOL`.
    pub fn ok(&self) -> bool {
        self.used <= 1.0 + LIMIT_TOL
    }
    /// "joint 2" or "TCP".
    pub fn channel(&self) -> String {
        if self.quantity.is_joint() {
            format!("joint {}", self.joint)
        } else {
            "TCP".to_string()
        }
    }
    /// One sentence: which limit, what value, when and where, against which limit, how much used.
    pub fn describe(&self) -> String {
        let u = self.quantity.unit();
        let (what, word) = if self.quantity.is_joint() {
            (format!("joint {} {}", self.joint, self.quantity.name()), if self.upper { "peak" } else { "minimum" })
        } else {
            (self.quantity.label().to_string(), "peak")
        };
        let at = if self.s.is_finite() { format!(", s = {:.4} m on {}", self.s, self.segment) } else { String::new() };
        format!(
            "{what} {word} {} {u} at t = {:.4} s{at} against the limit {} {u} ({:.1}% used: {})",
            sig(self.value, 4),
            self.time,
            sig(self.limit, 6),
            100.0 * self.used,
            self.measured_from()
        )
    }
}

impl Margin {
    /// What [`used`](Margin::used) is a fraction of, in words: the way from the range's
    /// [`reference`](Range::reference) (0, or the middle of a range without 0) to this side's
    /// limit. A TCP norm is measured from 0.
    pub fn measured_from(&self) -> String {
        let u = self.quantity.unit();
        let reference = self.reference;
        if reference == 0.0 {
            format!("the fraction of the way from 0 {u} to the limit")
        } else {
            format!("the fraction of the way from the middle of the range, {} {u}, to the limit", sig(reference, 6))
        }
    }
}

/// `x` to `digits` significant digits, trailing zeros dropped (as Python's `%g`).
pub fn sig(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exp = x.abs().log10().floor() as i32;
    if exp < -4 || exp >= digits {
        return format!("{:.*e}", (digits - 1) as usize, x);
    }
    let s = format!("{:.*}", (digits - 1 - exp).max(0) as usize, x);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The extreme of one channel (a quantity of one joint, or a TCP norm, on one side) and when it
/// occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// The extreme value.
    pub value: f64,
    /// When it occurs (s).
    pub time: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usage_is_measured_from_zero_when_the_range_holds_it() {
        let r = Range::new("x", -1.0, 3.0).unwrap();
        assert_eq!(r.usage(3.0, true), 1.0);
        assert_eq!(r.usage(-1.0, false), 1.0);
        assert_eq!(r.usage(1.5, true), 0.5);
        assert_eq!(r.usage(-0.25, false), 0.25);
        // The other side of zero uses none of this side; never negative.
        assert_eq!(r.usage(-0.5, true), 0.0);
        assert_eq!(r.usage(2.0, false), 0.0);
        let s = Range::symmetric("x", 2.0).unwrap();
        assert_eq!(s.usage(-1.0, false), 0.5);
        assert_eq!(s.usage(3.0, true), 1.5);
        assert!(s.usage(f64::NAN, true).is_nan());
    }

    /// Slowed by `k = √stretch_squared`, `rest + scaled/k²` lands on the limit `scaled` points to,
    /// on either side and for an asymmetric range; with `rest` on or beyond that side no stretch
    /// helps, and the rule says so (not finite or negative).
    #[test]
    fn the_stretch_squared_brings_a_quantity_with_a_rest_part_onto_its_limit() {
        let r = Range::new("torque", -3.0, 5.0).unwrap();
        for (scaled, rest, limit) in [(8.0, 1.0, 5.0), (-9.0, 1.5, -3.0), (2.0, -2.0, 5.0), (-0.5, -2.0, -3.0)] {
            let k2 = r.stretch_squared(scaled, rest);
            assert!(k2 > 0.0);
            assert!((rest + scaled / k2 - limit).abs() < 1e-12, "{scaled} {rest}: {}", rest + scaled / k2);
        }
        assert!(!r.stretch_squared(1.0, 5.0).is_finite(), "gravity on the limit");
        assert!(r.stretch_squared(1.0, 6.0) < 0.0, "gravity beyond the limit");
    }

    #[test]
    fn a_range_without_zero_is_measured_from_its_middle() {
        let r = Range::new("x", 1.0, 3.0).unwrap();
        assert_eq!(r.reference(), 2.0);
        assert_eq!(r.usage(3.0, true), 1.0);
        assert_eq!(r.usage(1.5, false), 0.5);
        assert_eq!(r.usage(1.5, true), 0.0);
    }

    #[test]
    fn a_stretch_by_the_root_of_the_usage_meets_the_limit() {
        // The rule is the factor a uniform slow-down divides by: value/k^order.
        let r = Range::new("a", -200.0, 70.0).unwrap();
        for v in [-300.0, -150.0, 90.0, 140.0] {
            let upper = v > 0.0;
            let k = r.usage(v, upper).sqrt();
            assert!((r.usage(v / (k * k), upper) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_limits_name_the_quantity_and_joint() {
        assert!(Range::new("x", 1.0, 1.0).is_err());
        assert!(Range::symmetric("x", f64::NAN).is_err());
        let ok = [Range { lo: -1.0, hi: 1.0 }; 3];
        let bad = [Range { lo: -1.0, hi: 1.0 }, Range { lo: 0.5, hi: 1.0 }, Range { lo: -1.0, hi: 1.0 }];
        let e = JointLimits::new(ok, bad, ok).unwrap_err();
        assert!(e.message().contains("velocity limit of joint 2"), "{e}");
        let mut l = JointLimits::new(ok, ok, ok).unwrap();
        assert!(l.set(Quantity::Velocity, None).is_err());
        assert!(l.set(Quantity::TcpSpeed, Some(ok)).is_err());
        l.set(Quantity::Torque, Some([Range { lo: 1.0, hi: 2.0 }; 3])).unwrap();
        assert_eq!(l.quantities().count(), 4);
        assert!(Limits::joint(l).is_err(), "torque without dynamics");
        assert!(CartesianLimits::new(Some(0.0), None, None).is_err());
        assert!(CartesianLimits::new(None, Some(f64::INFINITY), None).is_err());
    }

    #[test]
    fn a_position_limit_in_degrees_is_refused_with_the_radians() {
        let ok = [Range { lo: -1.0, hi: 1.0 }; 3];
        let deg = [Range { lo: -1.0, hi: 1.0 }, Range { lo: -30.0, hi: 85.0 }, Range { lo: -1.0, hi: 1.0 }];
        let e = JointLimits::new(deg, ok, ok).unwrap_err();
        assert!(matches!(e, Error::InvalidInput(_)), "{e}");
        let m = e.message();
        assert!(m.contains("joint 2") && m.contains("looks like degrees") && m.contains("(-0.5236, 1.484) rad"), "{m}");
        assert!(JointLimits::symmetric(400.0, 4.0, 70.0).unwrap_err().message().contains("looks like degrees"));
        assert!(JointLimits::symmetric(MAX_JOINT_ANGLE, 4.0, 70.0).is_ok());
        // Velocity and the rest are not angles: a large rate limit is fine.
        assert!(JointLimits::symmetric(1.0, 400.0, 7000.0).is_ok());
    }

    #[test]
    fn a_margin_says_what_its_fraction_is_of() {
        let m = |reference: f64, value: f64, limit: f64, used: f64| Margin {
            quantity: Quantity::Position,
            joint: 1,
            upper: limit > reference,
            value,
            limit,
            used,
            reference,
            time: 0.0,
            s: f64::NAN,
            segment: "",
        };
        let r = Range::new("p", -0.5, 1.5).unwrap();
        let lo = m(r.reference(), -0.192, -0.5, r.usage(-0.192, false));
        assert!((lo.used - 0.384).abs() < 1e-12);
        assert!(lo.describe().ends_with("(38.4% used: the fraction of the way from 0 rad to the limit)"), "{}", lo.describe());
        let hi = m(r.reference(), -0.1, 1.5, r.usage(-0.1, true));
        assert!(hi.describe().contains("(0.0% used"), "{}", hi.describe());
        let r = Range::new("p", 0.1, 1.5).unwrap();
        let mid = m(r.reference(), 1.15, 1.5, r.usage(1.15, true));
        assert!(
            mid.describe().contains("(50.0% used: the fraction of the way from the middle of the range, 0.8 rad, to the limit)"),
            "{}",
            mid.describe()
        );
    }

    #[test]
    fn limits_list_joint_then_tcp_quantities() {
        let j = JointLimits::symmetric(1.0, 2.0, 3.0).unwrap().with_jerk(100.0).unwrap();
        let l = Limits::new(j, CartesianLimits::new(Some(1.0), None, Some(5.0)).unwrap(), None).unwrap();
        let qs: Vec<_> = l.quantities().collect();
        assert_eq!(
            qs,
            vec![Quantity::Position, Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk, Quantity::TcpSpeed, Quantity::TcpJerk]
        );
        assert!(l.limits_jerk() && !l.without_jerk().limits_jerk());
        assert_eq!(l.range(Quantity::TcpSpeed, 0), Some(Range { lo: -1.0, hi: 1.0 }));
    }
}
