//! Python bindings (`deltaph._core`): the only code that knows about Python. They mirror the
//! core's folders, with three files of their own, as polars splits its bindings:
//! - [`error`]: the exception classes and the mapping of core errors onto them;
//! - [`convert`]: float, point, integer, flag and time inputs (numpy read in place, other sequences
//!   converted, booleans and wrong types refused by name), memory checks, and the helpers that fill
//!   numpy outputs with the GIL released;
//! - [`batch`]: `plan_batch` and `BatchResult`, many tasks at once;
//! - [`robot`] (`DeltaRobot`, `DeltaDynamics`), [`task`] (`PickPlace`, `DoorPath`, `Cell`),
//!   [`limits`] (`JointLimits`, `CartesianLimits`, `Margin`), [`motion`] (`Trajectory`,
//!   `JointStream`, cycles), [`planners`] (`plan`, the p1 search, `plan_time_optimal`): one folder
//!   or file per core module, one file per Python class or family.

mod batch;
mod convert;
mod error;
mod limits;
mod motion;
mod planners;
mod robot;
mod task;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    error::register(m)?;
    robot::register(m)?;
    task::register(m)?;
    limits::register(m)?;
    motion::register(m)?;
    planners::register(m)?;
    batch::register(m)?;
    m.add("SINGULARITY_TOL", crate::robot::kinematics::SINGULARITY_TOL)?;
    m.add("MAX_P1", crate::planners::paper::MAX_RATIO)?;
    m.add("MIN_NODES", crate::planners::optimal::MIN_NODES)?;
    m.add("MAX_NODES", crate::planners::optimal::MAX_NODES)?;
    m.add("P1_GRID", crate::planners::paper::optimize::P1_GRID)?;
    m.add("DEFAULT_P1_BOUNDS", crate::planners::paper::optimize::DEFAULT_BOUNDS)?;
    m.add("MAX_RATE_HZ", crate::motion::MAX_RATE_HZ)?;
    m.add("MAX_TICKS", crate::motion::MAX_TICKS as u64)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
