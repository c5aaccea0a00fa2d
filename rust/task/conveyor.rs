//! Moving parts: a conveyor belt and the parts on it.
//!
//! A [`Conveyor`] moves everything on it along a horizontal unit direction at a constant speed; a
//! [`Part`] is where a camera saw it, when, and on which belt (or on none: a part that stands
//! still, a fixed place point). Times are on the cell's clock (s), positions in the base frame of
//! the robot (m), like every point in deltaph.

use crate::error::{finite, Error, Result};
use nalgebra::Vector3;

/// Fastest belt accepted (m/s): packaging belts run well under 2 m/s; a value above this is
/// almost always mm/s given where m/s is expected.
pub const MAX_BELT_SPEED: f64 = 5.0;

/// A conveyor belt: a constant velocity `speed · direction` (m/s) of everything on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conveyor {
    direction: Vector3<f64>,
    speed: f64,
}

impl Conveyor {
    /// A belt moving along `direction` (normalised; it must be horizontal, z = 0) at `speed` m/s
    /// (≥ 0; 0 is a belt that stands still).
    pub fn new(direction: Vector3<f64>, speed: f64) -> Result<Self> {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            finite(&format!("direction {axis}"), direction[k])?;
        }
        finite("speed", speed)?;
        let norm = direction.norm();
        if !(norm > 0.0) {
            return Err(Error::InvalidInput("direction must not be the zero vector: give the belt's direction of travel".into()));
        }
        if direction.z.abs() > 1e-9 * norm {
            return Err(Error::InvalidInput(format!(
                "direction = ({}, {}, {}) is not horizontal: a belt moves in the plane z = const; give z = 0",
                direction.x, direction.y, direction.z
            )));
        }
        if !(speed >= 0.0) {
            return Err(Error::InvalidInput(format!("speed must be >= 0 m/s (reverse the direction instead), got {speed}")));
        }
        if speed > MAX_BELT_SPEED {
            return Err(Error::InvalidInput(format!(
                "speed = {speed} m/s is faster than any pick-and-place belt (<= {MAX_BELT_SPEED} m/s): speeds are in m/s; did you \
                 mean mm/s ({} m/s)?",
                speed / 1000.0
            )));
        }
        Ok(Conveyor { direction: Vector3::new(direction.x, direction.y, 0.0) / norm, speed })
    }
    /// A belt that stands still.
    pub fn stopped() -> Self {
        Conveyor { direction: Vector3::x(), speed: 0.0 }
    }
    /// The unit direction of travel.
    pub fn direction(&self) -> Vector3<f64> {
        self.direction
    }
    /// The speed (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// The velocity of everything on the belt (m/s).
    pub fn velocity(&self) -> Vector3<f64> {
        self.direction * self.speed
    }
}

/// A part (or a place, such as a tray slot) on a belt: where it was at `time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Part {
    /// Where it was seen (m).
    pub position: Vector3<f64>,
    /// When (s, on the cell's clock).
    pub time: f64,
    /// The belt it moves with ([`Conveyor::stopped`] for a point that stands still).
    pub conveyor: Conveyor,
}

impl Part {
    /// A checked part: a finite position and time.
    pub fn new(position: Vector3<f64>, time: f64, conveyor: Conveyor) -> Result<Self> {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            crate::error::length(&format!("position {axis}"), finite(&format!("position {axis}"), position[k])?)?;
        }
        finite("time", time)?;
        Ok(Part { position, time, conveyor })
    }
    /// A point that stands still.
    pub fn fixed(position: Vector3<f64>) -> Result<Self> {
        Part::new(position, 0.0, Conveyor::stopped())
    }
    /// Where it is at time `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> Vector3<f64> {
        self.position + self.conveyor.velocity() * (t - self.time)
    }
    /// Its velocity (m/s).
    pub fn velocity(&self) -> Vector3<f64> {
        self.conveyor.velocity()
    }
    /// True when it stands still.
    pub fn is_fixed(&self) -> bool {
        self.conveyor.speed == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_part_moves_with_its_belt() {
        let belt = Conveyor::new(Vector3::new(3.0, 4.0, 0.0), 0.5).unwrap();
        assert!((belt.direction() - Vector3::new(0.6, 0.8, 0.0)).norm() < 1e-15);
        let p = Part::new(Vector3::new(-0.3, 0.0, -0.8), 2.0, belt).unwrap();
        assert!((p.at(4.0) - Vector3::new(-0.3 + 0.6, 0.8, -0.8)).norm() < 1e-15);
        assert_eq!(p.at(2.0), p.position);
    }

    #[test]
    fn bad_belts_are_refused_with_the_fix() {
        assert!(Conveyor::new(Vector3::zeros(), 0.3).is_err());
        assert!(Conveyor::new(Vector3::new(1.0, 0.0, 0.1), 0.3).unwrap_err().message().contains("horizontal"));
        assert!(Conveyor::new(Vector3::x(), -0.1).is_err());
        assert!(Conveyor::new(Vector3::x(), 300.0).unwrap_err().message().contains("mm/s"));
        assert!(Conveyor::new(Vector3::x(), f64::NAN).is_err());
        assert!(Part::new(Vector3::new(f64::NAN, 0.0, 0.0), 0.0, Conveyor::stopped()).is_err());
        assert!(Part::new(Vector3::new(300.0, 0.0, -800.0), 0.0, Conveyor::stopped()).unwrap_err().message().contains("millimetres"));
    }
}
