//! Joint limits and how much of them a motion uses: the one home of the usage rule.
//!
//! A limit is a range `lo < hi` per joint and quantity. How much of it a value uses is measured from
//! the middle of the range: `used = (value − mid)/(limit − mid)` with `limit` the side the value lies
//! towards, so that `used ≤ 1` is within the limit and, for symmetric limits, `used = |value|/limit`.
//! Every layer (the extremes search, the optimisers, `margins`, the CLI) calls [`Range::usage`] and
//! [`JointLimits::margins`]; nothing else computes it.
//!
//! Joints are numbered 1-3 in everything a person reads (messages, [`Margin::joint`]): joint `i` is
//! the paper's arm `i`. Array indices (`[Range; 3]`, numpy columns) count from 0.

use crate::error::{Error, Result};

pub mod extremes;

/// A joint quantity that can be limited.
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
}

impl Quantity {
    /// Every quantity, in index order.
    pub const ALL: [Quantity; 5] = [Quantity::Position, Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk, Quantity::Torque];
    /// How many quantities there are.
    pub const COUNT: usize = 5;

    /// The position of this quantity in [`Quantity::ALL`] and in per-quantity arrays.
    pub fn index(self) -> usize {
        self as usize
    }
    /// The quantity's name as the API spells it ("position", …).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Jerk => "jerk",
            Quantity::Torque => "torque",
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
        }
    }
    /// The quantity of a name as [`Quantity::name`] spells it.
    pub fn from_name(name: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.name() == name)
    }
}

/// A closed range `lo < hi` of one joint quantity.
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
    /// The middle of the range.
    pub fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
    /// How much of the limit on side `upper` the value uses: `(value − mid)/(limit − mid)`.
    pub fn usage(&self, value: f64, upper: bool) -> f64 {
        let limit = if upper { self.hi } else { self.lo };
        (value - self.mid()) / (limit - self.mid())
    }
}

/// Joint limits: position, velocity and acceleration always; jerk and torque when given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// `ranges[quantity index][joint index]`, `None` for a quantity that is not limited.
    ranges: [Option<[Range; 3]>; Quantity::COUNT],
}

impl JointLimits {
    /// Limits on position, velocity and acceleration, one range per joint. Velocity and acceleration
    /// ranges must contain 0 strictly inside (a joint that cannot stop cannot be planned).
    pub fn new(position: [Range; 3], velocity: [Range; 3], acceleration: [Range; 3]) -> Result<JointLimits> {
        let mut out = JointLimits { ranges: [None; Quantity::COUNT] };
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
    /// Sets (or, with `None`, removes) the limit of `quantity`; position, velocity and acceleration
    /// cannot be removed.
    pub fn set(&mut self, quantity: Quantity, ranges: Option<[Range; 3]>) -> Result<()> {
        match ranges {
            None if quantity.index() < 3 => {
                return Err(Error::InvalidInput(format!("the {} limit is required", quantity.name())));
            }
            Some(rs) => {
                for (j, r) in rs.iter().enumerate() {
                    Range::new(&format!("{} limit of joint {}", quantity.name(), j + 1), r.lo, r.hi)?;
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
    /// The ranges of `quantity`, if it is limited.
    pub fn get(&self, quantity: Quantity) -> Option<&[Range; 3]> {
        self.ranges[quantity.index()].as_ref()
    }
    /// The limited quantities, in index order.
    pub fn quantities(&self) -> impl Iterator<Item = Quantity> + '_ {
        Quantity::ALL.into_iter().filter(|q| self.ranges[q.index()].is_some())
    }
}

/// How much of one limit a motion uses, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin {
    /// The limited quantity.
    pub quantity: Quantity,
    /// The joint number, 1-3 (the paper's arm i).
    pub joint: usize,
    /// True for the upper limit (the maximum), false for the lower one (the minimum).
    pub upper: bool,
    /// The extreme value of the quantity on that side.
    pub value: f64,
    /// The limit on that side.
    pub limit: f64,
    /// `(value − mid)/(limit − mid)`; ≤ 1 is within the limit.
    pub used: f64,
    /// When the extreme occurs (s from the start of the motion).
    pub time: f64,
}

impl Margin {
    /// Whether the value is within the limit (`used ≤ 1 + tol`).
    pub fn within(&self, tol: f64) -> bool {
        self.used <= 1.0 + tol
    }
}

/// The extreme of one channel (a quantity of one joint on one side) and when it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// The extreme value.
    pub value: f64,
    /// When it occurs (s).
    pub time: f64,
}

impl JointLimits {
    /// The margin of every limit against the extremes `ext` (a maximum and a minimum per quantity
    /// and joint), in order of quantity, joint, then upper before lower. A quantity that is limited
    /// but has no extremes in `ext` is an error (e.g. torque limits without dynamics).
    pub fn margins(&self, ext: &crate::limits::extremes::JointExtremes) -> Result<Vec<Margin>> {
        let mut out = Vec::with_capacity(6 * Quantity::COUNT);
        for q in self.quantities() {
            let (Some(ranges), Some((max, min))) = (self.get(q), ext.get(q)) else {
                return Err(Error::InvalidInput(format!(
                    "a {} limit is set but the motion's {} is not known (torque needs dynamics)",
                    q.name(),
                    q.name()
                )));
            };
            for j in 0..3 {
                for (upper, e) in [(true, max[j]), (false, min[j])] {
                    let r = ranges[j];
                    let limit = if upper { r.hi } else { r.lo };
                    out.push(Margin {
                        quantity: q,
                        joint: j + 1,
                        upper,
                        value: e.value,
                        limit,
                        used: r.usage(e.value, upper),
                        time: e.time,
                    });
                }
            }
        }
        Ok(out)
    }
    /// The most-used limit (the first of equals in [`margins`](Self::margins) order).
    pub fn peak(&self, ext: &crate::limits::extremes::JointExtremes) -> Result<Margin> {
        let all = self.margins(ext)?;
        let mut best = all[0];
        for m in &all[1..] {
            if m.used > best.used || m.used.is_nan() {
                best = *m;
            }
        }
        Ok(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usage_is_measured_from_the_middle_of_the_range() {
        let r = Range::new("x", -1.0, 3.0).unwrap();
        assert_eq!(r.usage(3.0, true), 1.0);
        assert_eq!(r.usage(-1.0, false), 1.0);
        assert_eq!(r.usage(1.0, true), 0.0);
        assert_eq!(r.usage(2.0, true), 0.5);
        let s = Range::symmetric("x", 2.0).unwrap();
        assert_eq!(s.usage(-1.0, false), 0.5);
        assert_eq!(s.usage(3.0, true), 1.5);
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
        l.set(Quantity::Torque, Some([Range { lo: 1.0, hi: 2.0 }; 3])).unwrap();
        assert_eq!(l.quantities().collect::<Vec<_>>().len(), 4);
    }
}
