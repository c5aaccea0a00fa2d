//! The pick-and-place task and the door-shaped path A-B-C-D-E-F-G (seed paper Section 3.1,
//! Figs. 3-6).
//!
//! The path lies in the vertical plane through the pick point A and the place point G. In that plane
//! a point is `(ξ, z)`: ξ the horizontal distance from A towards G, z the height. [`PlaneFrame`]
//! maps it back to 3D.

use crate::error::{finite, length, positive, Error, Result};
use crate::geometry::curve::{Line, ParamCurve, ParamCurveArclen, Vec2};
use crate::geometry::ph::PhQuintic;
use nalgebra::Vector3;

/// Shortest vertical stroke `j1`, `j2` accepted (m): below it the paper's law crawls (`V_B → 0`) and
/// a cycle takes hours.
pub const MIN_STROKE: f64 = 1e-5;

/// Smallest horizontal pick-to-place distance accepted (m).
pub const MIN_HORIZONTAL_DISTANCE: f64 = 1e-6;

/// A pick-and-place task in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PickPlace {
    /// Pick point A (m).
    pub pick: Vector3<f64>,
    /// Place point G (m).
    pub place: Vector3<f64>,
    /// Height of the clearance line HL (m): the top of the obstacles between A and G.
    pub clearance_z: f64,
    /// Corner legs `m1 = k1 = m2 = k2` of the PH transitions (m).
    pub transition: f64,
    /// Peak acceleration of the vertical phases, `a1max = a6max` (m/s²).
    pub vertical_accel: f64,
    /// Peak acceleration of the horizontal phases, `a3max = a4max` (m/s²).
    pub horizontal_accel: f64,
}

/// Which of the paper's two path shapes a task has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// `w ≥ m1 + m2`: A-B-C-D-E-F-G with a straight top C-E (Fig. 3).
    One,
    /// `w < m1 + m2`: the corner legs shrink to `w/2` and the curves meet at the top (Fig. 6).
    Two,
}

impl Case {
    /// 1 or 2, as the paper numbers them.
    pub fn number(self) -> u8 {
        match self {
            Case::One => 1,
            Case::Two => 2,
        }
    }
}

impl PickPlace {
    /// Validates a task: everything finite, `transition` and both accelerations > 0, pick and place
    /// strictly below the clearance line, and pick and place at different horizontal positions.
    pub fn new(
        pick: Vector3<f64>,
        place: Vector3<f64>,
        clearance_z: f64,
        transition: f64,
        vertical_accel: f64,
        horizontal_accel: f64,
    ) -> Result<Self> {
        let task_err = |e: Error| Error::InvalidTask(e.message().to_string());
        for (name, p) in [("pick", &pick), ("place", &place)] {
            if !p.iter().all(|x| x.is_finite()) {
                return Err(Error::InvalidTask(format!("{name} must be finite, got ({}, {}, {})", p.x, p.y, p.z)));
            }
        }
        finite("clearance_z", clearance_z).map_err(task_err)?;
        positive("transition", transition).map_err(task_err)?;
        for (name, p) in [("pick", &pick), ("place", &place)] {
            for (axis, x) in ["x", "y", "z"].iter().zip(p.iter()) {
                // Name the coordinate only on failure: a batch validates millions of tasks.
                if !(x.abs() <= crate::error::MAX_LENGTH) {
                    length(&format!("{name} {axis}"), *x).map_err(task_err)?;
                }
            }
        }
        length("clearance_z", clearance_z).map_err(task_err)?;
        length("transition", transition).map_err(task_err)?;
        if !(clearance_z + transition < 0.0) {
            return Err(Error::InvalidTask(format!(
                "clearance_z = {clearance_z} m puts the top of the path (clearance_z + transition = {} m) at or above the robot's base \
                 plane z = 0: clearance_z is an absolute height in the base frame (the top of the partitions, below the base, \
                 e.g. -0.75), not a height above the pick point",
                clearance_z + transition
            )));
        }
        positive("vertical_accel", vertical_accel).map_err(task_err)?;
        positive("horizontal_accel", horizontal_accel).map_err(task_err)?;
        for (name, p) in [("pick", &pick), ("place", &place)] {
            if !(p.z < clearance_z) {
                return Err(Error::InvalidTask(format!(
                    "{name} z = {} m is at or above the clearance line clearance_z = {} m; the door path rises from the pick \
                     and descends to the place point, so both must lie strictly below clearance_z",
                    p.z, clearance_z
                )));
            }
        }
        for (name, stroke, point) in [("j1", clearance_z - pick.z, "pick"), ("j2", clearance_z - place.z, "place")] {
            if stroke < MIN_STROKE {
                return Err(Error::InvalidTask(format!(
                    "{name} = clearance_z − {point} z = {stroke:e} m is too short a vertical stroke (< {MIN_STROKE:e} m): the paper's \
                     speed law reaches only V = √(4·a·{name}/3) = {:.3e} m/s on it and then crawls along the corner, so the cycle \
                     would take {:.3e} s; lower the {point} point or raise clearance_z so that {name} >= {MIN_STROKE:e} m",
                    (4.0 * vertical_accel * stroke.max(0.0) / 3.0).sqrt(),
                    transition / (4.0 * vertical_accel * stroke.max(1e-300) / 3.0).sqrt()
                )));
            }
        }
        let w = (place.xy() - pick.xy()).norm();
        if !(w >= MIN_HORIZONTAL_DISTANCE) {
            return Err(Error::InvalidTask(format!(
                "pick ({}, {}) and place ({}, {}) are at the same horizontal position (w = {w:e} m < {MIN_HORIZONTAL_DISTANCE:e} m); \
                 a door path needs a horizontal move",
                pick.x, pick.y, place.x, place.y
            )));
        }
        Ok(PickPlace { pick, place, clearance_z, transition, vertical_accel, horizontal_accel })
    }

    /// `w = |AG|` in the horizontal plane.
    pub fn horizontal_distance(&self) -> f64 {
        (self.place.xy() - self.pick.xy()).norm()
    }
    /// `j1 = clearance_z − z_A`.
    pub fn j1(&self) -> f64 {
        self.clearance_z - self.pick.z
    }
    /// `j2 = clearance_z − z_G`.
    pub fn j2(&self) -> f64 {
        self.clearance_z - self.place.z
    }
    /// Case 1 when `w ≥ m1 + m2`, else Case 2.
    pub fn case(&self) -> Case {
        if self.horizontal_distance() >= 2.0 * self.transition {
            Case::One
        } else {
            Case::Two
        }
    }
    /// The vertical plane through A and G.
    pub fn frame(&self) -> PlaneFrame {
        let d = self.place.xy() - self.pick.xy();
        PlaneFrame { origin: self.pick.xy(), dir: d / d.norm() }
    }
}

/// The vertical plane of the path: `(ξ, z) ↦ (origin + ξ·dir, z)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFrame {
    /// The pick point's horizontal position (ξ = 0).
    pub origin: nalgebra::Vector2<f64>,
    /// Unit horizontal direction from pick to place.
    pub dir: nalgebra::Vector2<f64>,
}

impl PlaneFrame {
    /// The 3-D point of plane point `q`.
    #[inline]
    pub fn point(&self, q: Vec2) -> Vector3<f64> {
        Vector3::new(self.origin.x + q.x * self.dir.x, self.origin.y + q.x * self.dir.y, q.y)
    }
    /// The 3-D vector of plane vector `q`.
    #[inline]
    pub fn vector(&self, q: Vec2) -> Vector3<f64> {
        Vector3::new(q.x * self.dir.x, q.x * self.dir.y, q.y)
    }
}

/// One geometric piece of the path. Held inline (no box) so that a trajectory owns no heap data.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Segment {
    /// A straight line (the vertical strokes, the top).
    Line(Line),
    /// A quintic PH corner transition.
    Ph(PhQuintic),
}

impl Segment {
    /// Arc length (m).
    pub fn length(&self) -> f64 {
        match self {
            Segment::Line(l) => l.arclen(),
            Segment::Ph(c) => c.arclen(),
        }
    }
    /// Start point.
    pub fn start(&self) -> Vec2 {
        self.point(0.0)
    }
    /// End point.
    pub fn end(&self) -> Vec2 {
        self.point(1.0)
    }
    /// The point at curve parameter `t`.
    pub fn point(&self, t: f64) -> Vec2 {
        match self {
            Segment::Line(l) => l.eval(t),
            Segment::Ph(c) => c.eval(t),
        }
    }
    /// Position, velocity, acceleration in the plane at arc length `s` with path speed `v` and
    /// tangential acceleration `a`; also the curve parameter (seeded by `guess` on PH curves).
    #[inline]
    pub fn state(&self, s: f64, v: f64, a: f64, guess: f64) -> (Vec2, Vec2, Vec2, f64) {
        match self {
            Segment::Line(l) => {
                let len = l.arclen();
                let dir = if len > 0.0 { (l.p1 - l.p0) / len } else { Vec2::zeros() };
                (l.p0 + s * dir, v * dir, a * dir, if len > 0.0 { s / len } else { 0.0 })
            }
            Segment::Ph(c) => c.state_at_arclen(s, v, a, guess),
        }
    }
}
