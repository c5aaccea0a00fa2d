//! Python bindings (`deltaph._core`): the only code that knows about Python, split by concern as
//! polars splits its bindings:
//! - [`error`]: the exception classes and the mapping of core errors onto them;
//! - [`convert`]: float, point and time inputs (numpy read in place, other sequences converted,
//!   booleans and wrong types refused by name) and the batch helpers that fill numpy outputs with
//!   the GIL released;
//! - [`batch`]: `plan_batch` and `BatchResult`, many tasks at once;
//! - [`optimal`]: the time-optimal planner's plan and its `Trajectory`;
//! - [`robot`], [`task`], [`limits`], [`trajectory`], [`stream`], [`cell`], [`dynamics`], [`cycle`]: one file per Python
//!   class or family.

mod batch;
mod cell;
mod convert;
mod cycle;
mod dynamics;
mod error;
mod limits;
mod optimal;
mod robot;
mod stream;
mod task;
mod trajectory;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    error::register(m)?;
    robot::register(m)?;
    task::register(m)?;
    limits::register(m)?;
    trajectory::register(m)?;
    stream::register(m)?;
    cell::register(m)?;
    dynamics::register(m)?;
    cycle::register(m)?;
    batch::register(m)?;
    optimal::register(m)?;
    m.add("SINGULARITY_TOL", crate::robot::kinematics::SINGULARITY_TOL)?;
    m.add("MAX_P1", crate::planners::paper::MAX_RATIO)?;
    m.add("P1_GRID", crate::planners::paper::optimize::P1_GRID)?;
    m.add("DEFAULT_P1_BOUNDS", crate::planners::paper::optimize::DEFAULT_BOUNDS)?;
    m.add("MAX_RATE_HZ", crate::motion::MAX_RATE_HZ)?;
    m.add("MAX_TICKS", crate::motion::MAX_TICKS as u64)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
