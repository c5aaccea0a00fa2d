//! The paper's cells for the planner benches (`optimal.rs`, `planner_ab.rs`), in one place.

use deltaph::limits::{Quantity, Range};
use deltaph::robot::dynamics::{DeltaDynamics, CODOUREY_SPLIT};
use deltaph::{DeltaRobot, JointLimits, Limits, PickPlace};
use nalgebra::Vector3;

/// The paper's Case 1 cell with arm 1 along +y (examples/case1.toml, eq. 49).
pub fn case1() -> (PickPlace, DeltaRobot) {
    let h = std::f64::consts::FRAC_PI_2;
    let angles = [h, h + 2.0 * std::f64::consts::PI / 3.0, h + 4.0 * std::f64::consts::PI / 3.0];
    let robot = DeltaRobot::new(0.150, 0.051, 0.325, 0.800, angles).unwrap();
    let task = PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap();
    (task, robot)
}

/// The paper's Case 2 cell (examples/case2.toml, eq. 50: velocity 3, acceleration 70; eq. 2's
/// mounting, arm 1 along +x).
pub fn case2() -> (PickPlace, DeltaRobot) {
    let t = 2.0 * std::f64::consts::PI / 3.0;
    let robot = DeltaRobot::new(0.150, 0.051, 0.325, 0.800, [0.0, t, 2.0 * t]).unwrap();
    let task = PickPlace::new(Vector3::new(-0.025, 0.0, -0.78), Vector3::new(0.025, 0.0, -0.775), -0.75, 0.03, 15.0, 30.0).unwrap();
    (task, robot)
}

/// Symmetric joint limits without a position limit that binds (10 rad), as the paper's cases.
pub fn lim(v: f64, a: f64, jerk: Option<f64>) -> Limits {
    let mut j = JointLimits::symmetric(std::f64::consts::TAU, v, a).unwrap();
    if let Some(x) = jerk {
        j = j.with_jerk(x).unwrap();
    }
    Limits::joint(j).unwrap()
}

/// `limits` with a symmetric torque limit `tau` (N·m) on a light arm (0.02 kg·m² inertia, 0.3 kg
/// platform, 0.1 kg payload: gravity takes about 1.7 N·m on the paper's cases).
#[allow(dead_code)]
pub fn torque(limits: Limits, tau: f64) -> Limits {
    let d = DeltaDynamics::new(0.02, 0.4, 0.12, 0.05, 0.2, 0.3, 0.1, CODOUREY_SPLIT, 9.81).unwrap();
    let mut j = limits.joint;
    j.set(Quantity::Torque, Some([Range::symmetric("torque", tau).unwrap(); 3])).unwrap();
    Limits::new(j, limits.tcp, Some(d)).unwrap()
}
