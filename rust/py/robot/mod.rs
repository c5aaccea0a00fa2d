//! Bindings of [`crate::robot`]: `DeltaRobot` ([`kinematics`]) and `DeltaDynamics`
//! ([`dynamics`]).

pub(crate) mod dynamics;
pub(crate) mod kinematics;

use pyo3::prelude::*;

/// Registers the robot classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    kinematics::register(m)?;
    dynamics::register(m)
}
