//! Bindings of [`crate::task`]: `PickPlace` and `DoorPath` ([`pick_place`]), `Cell`, `Box` and
//! the clearance reports ([`cell`]), `Conveyor` and `Part` ([`conveyor`]).

pub(crate) mod cell;
pub(crate) mod conveyor;
pub(crate) mod pick_place;

use pyo3::prelude::*;

/// Registers the task classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    pick_place::register(m)?;
    cell::register(m)?;
    conveyor::register(m)
}
