//! deltaph: pick-and-place trajectories for 3-DOF Delta parallel robots.
//!
//! The method is Su, Liang, Zeng & Liu, "Pythagorean-Hodograph curves-based trajectory planning for
//! pick-and-place operation of Delta robot with prescribed pick and place heights" (Robotica, 2023):
//! a door-shaped path under a clearance line with quintic PH corner transitions, polynomial speed
//! laws per phase, and analytic Delta kinematics. SI units throughout (m, s, rad).
//!
//! Modules, one concept each:
//! - [`kinematics`]: inverse (eq. 5-7) and forward kinematics, Jacobian (eq. 8-13), joint
//!   accelerations.
//! - [`curve`]: small curve traits (evaluate, derivatives, curvature, arc length and its inverse).
//! - [`ph`]: the quintic PH corner transition (eq. 14-20).
//! - [`speed_law`]: the cubic and quartic speed laws (eq. 26-39).
//! - [`path`]: the task and the door path in its vertical plane (Section 3.1).
//! - [`motion`]: the [`Motion`] trait (a timing law along a path) and what is sampled from any
//!   motion: Cartesian and joint states, ticks, reachability.
//! - [`trajectory`]: the paper's phases and cycle time (Sections 3.2-3.3), a [`Motion`].
//! - [`limits`]: joint limits, [`Quantity`], and the one rule for how much of a limit is used.
//! - [`extremes`]: exact extremes of the joint quantities over any motion.
//! - [`cell`]: partitions, the carried part and tool, the clearance line and swept-part clearance.
//! - [`dynamics`]: Codourey's lumped rigid-body model: joint torques, energy, torque rows.
//! - [`cycle`]: the production cycle: moves and dwells on one time base, a [`Motion`].
//! - [`batch`]: many tasks planned on every core, one result per task (studies at scale).
//!
//! The Python bindings live in `py/`, behind the `python` feature.

pub mod batch;
pub mod error;
pub mod geometry;
pub mod limits;
pub mod motion;
pub mod planners;
pub mod robot;
pub mod task;

#[cfg(feature = "python")]
mod py;

pub use error::{Error, Result};
pub use limits::extremes::{Extremes, ExtremesRequest};
pub use limits::{CartesianLimits, Extreme, JointLimits, Limits, Margin, Quantity, Range, LIMIT_TOL};
pub use motion::cycle::{Cycle, Dwell, DwellAt, Step};
pub use motion::{CartesianState, Cursor, Motion};
pub use planners::any::AnyMotion;
pub use planners::paper::{Speeds, Trajectory};
pub use robot::dynamics::{DeltaDynamics, Energy, TorqueRows};
pub use robot::kinematics::{DeltaRobot, JointState, SINGULARITY_TOL};
pub use task::pick_place::{Case, PickPlace};
