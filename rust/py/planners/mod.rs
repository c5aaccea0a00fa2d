//! Bindings of [`crate::planners`]: the paper's planner ([`paper`]) and the time-optimal one
//! ([`optimal`]), conveyor tracking ([`intercept`]).

pub(crate) mod intercept;
pub(crate) mod optimal;
pub(crate) mod paper;

use pyo3::prelude::*;

/// Registers every planner's functions and classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    paper::register(m)?;
    optimal::register(m)?;
    intercept::register(m)
}
