//! The robot: the Delta mechanism's kinematics and its rigid-body dynamics.

pub mod dynamics;
pub mod kinematics;
