//! The exception classes of `deltaph` and the mapping of every core error onto one of them.

use crate::error::Error;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(deltaph, DeltaphError, PyValueError, "Base class of every deltaph error (a ValueError).");
create_exception!(deltaph, UnreachableError, DeltaphError, "A point or joint triple outside the robot's workspace.");
create_exception!(deltaph, SingularityError, DeltaphError, "A configuration too close to a kinematic singularity.");
create_exception!(deltaph, InvalidInputError, DeltaphError, "Malformed input: NaN/inf, wrong shape or dtype, bad lengths.");
create_exception!(deltaph, InvalidTaskError, InvalidInputError, "A pick-and-place task that cannot be planned.");
create_exception!(
    deltaph,
    ResourceError,
    DeltaphError,
    "A request too large to compute or hold in memory (e.g. a joint trajectory at a huge rate)."
);

create_exception!(
    deltaph,
    CollisionError,
    DeltaphError,
    "The carried part meets (or comes within the margin of) a partition; the message names the partition, the time and the depth."
);

create_exception!(
    deltaph,
    MissedPartError,
    DeltaphError,
    "A part on a belt leaves the pick window before the robot can get to it; the message says when and where."
);

/// The Python exception of a core error.
pub(crate) fn err(e: Error) -> PyErr {
    match e {
        Error::Unreachable(m) => UnreachableError::new_err(m),
        Error::Singular(m) => SingularityError::new_err(m),
        Error::InvalidInput(m) => InvalidInputError::new_err(m),
        Error::InvalidTask(m) => InvalidTaskError::new_err(m),
        Error::Collision(m) => CollisionError::new_err(m),
        Error::Missed(m) => MissedPartError::new_err(m),
        Error::Resource(m) => ResourceError::new_err(m),
    }
}

/// An `InvalidInputError` with `msg`.
pub(crate) fn invalid(msg: impl Into<String>) -> PyErr {
    InvalidInputError::new_err(msg.into())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DeltaphError", py.get_type::<DeltaphError>())?;
    m.add("UnreachableError", py.get_type::<UnreachableError>())?;
    m.add("SingularityError", py.get_type::<SingularityError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("InvalidTaskError", py.get_type::<InvalidTaskError>())?;
    m.add("ResourceError", py.get_type::<ResourceError>())?;
    m.add("CollisionError", py.get_type::<CollisionError>())?;
    m.add("MissedPartError", py.get_type::<MissedPartError>())?;
    Ok(())
}
