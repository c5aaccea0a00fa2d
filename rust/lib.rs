//! deltaph: pick-and-place trajectories for 3-DOF Delta parallel robots.
//!
//! The method is Su, Liang, Zeng & Liu, "Pythagorean-Hodograph curves-based trajectory planning for
//! pick-and-place operation of Delta robot with prescribed pick and place heights" (Robotica, 2023):
//! a door-shaped path under a clearance line with quintic PH corner transitions, polynomial speed
//! laws per phase, and analytic Delta kinematics. SI units throughout (m, s, rad).
//!
//! The layers, bottom up (a module uses only those above it in this list):
//! - [`error`]: the one error type; every failure is a typed [`Error`] with the value and the fix.
//! - [`geometry`]: plane-curve traits ([`geometry::curve`]) and the quintic PH corner transition
//!   (eq. 14-20, [`geometry::ph`]).
//! - [`robot`]: the Delta mechanism: inverse (eq. 5-7) and forward kinematics, Jacobian (eq. 8-13)
//!   and joint rates ([`robot::kinematics`]); Codourey's lumped rigid-body model, torques, energy
//!   and the torque rows of the planners ([`robot::dynamics`]).
//! - [`task`]: what the robot is asked to do: the pick-and-place task ([`task::pick_place`]), its
//!   door path, the one door geometry every planner and check uses ([`task::door`]), the cell's
//!   partitions and the swept-part clearance ([`task::cell`]), belts and the parts on them
//!   ([`task::conveyor`]).
//! - [`limits`]: the one limit vocabulary ([`Quantity`], [`Range`] and its usage rule, joint, TCP
//!   and torque limits, [`Margin`], [`LIMIT_TOL`]) and the exact extremes of any motion
//!   ([`limits::extremes`]).
//! - [`motion`]: the [`Motion`] trait (a timing law along a path) and what is sampled from any
//!   motion: Cartesian and joint states, ticks, reachability; cycles of moves and dwells
//!   ([`motion::cycle`]); a motion carried by a moving frame ([`motion::frame`]).
//! - [`planners`]: the paper's phases, speed laws and p1 search ([`planners::paper`]), the
//!   time-optimal planner with its fallback ([`planners::optimal`]), the exact fit both end with
//!   ([`planners::fit`]), the interception of parts on belts ([`planners::intercept`]), and
//!   [`AnyMotion`], any of their motions.
//! - [`batch`]: many tasks planned on every core, one result per task (studies at scale).
//!
//! The Python bindings live in `py/` (mirroring these folders), behind the `python` feature.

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
