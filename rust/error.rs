//! The one error type of the core. Every fallible call returns it; nothing in the core panics on
//! bad input. The Python binding maps each variant to its exception class.

use std::fmt;

/// What went wrong, with a message that names the offending value and, where there is one, the fix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Error {
    /// A point (or joint-angle triple) the mechanism cannot reach.
    Unreachable(String),
    /// A configuration too close to a singularity for the Jacobian to be trusted.
    Singular(String),
    /// Malformed input: NaN/inf, wrong shape, non-positive lengths, coincident arm angles.
    InvalidInput(String),
    /// A pick-and-place task the method cannot plan (see `PickPlace::new` and `Trajectory::plan`).
    InvalidTask(String),
    /// The carried part meets (or comes within the margin of) a partition of the cell (see `cell`).
    Collision(String),
    /// A part on a belt leaves the pick window before the robot can get to it.
    Missed(String),
    /// A request too large to hold in memory (an output of millions of rows, a batch of millions
    /// of tasks), refused before it is allocated.
    Resource(String),
}

impl Error {
    /// The message without the variant name.
    pub fn message(&self) -> &str {
        match self {
            Error::Unreachable(m)
            | Error::Singular(m)
            | Error::InvalidInput(m)
            | Error::InvalidTask(m)
            | Error::Collision(m)
            | Error::Missed(m)
            | Error::Resource(m) => m,
        }
    }

    /// The same error with `prefix` put before its message (used to name a batch row or a time).
    pub fn context(self, prefix: impl fmt::Display) -> Error {
        let wrap = |m: String| format!("{prefix}: {m}");
        match self {
            Error::Unreachable(m) => Error::Unreachable(wrap(m)),
            Error::Singular(m) => Error::Singular(wrap(m)),
            Error::InvalidInput(m) => Error::InvalidInput(wrap(m)),
            Error::InvalidTask(m) => Error::InvalidTask(wrap(m)),
            Error::Collision(m) => Error::Collision(wrap(m)),
            Error::Missed(m) => Error::Missed(wrap(m)),
            Error::Resource(m) => Error::Resource(wrap(m)),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.message())
    }
}

impl std::error::Error for Error {}

/// The core's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Largest length accepted anywhere (m): no Delta robot or cell is 10 m across, and a value above
/// it is almost always millimetres given where metres are expected.
pub const MAX_LENGTH: f64 = 10.0;

/// `Ok(x)` when `|x| ≤ MAX_LENGTH`, else `InvalidInput` naming `what` with the millimetre hint.
pub(crate) fn length(what: &str, x: f64) -> Result<f64> {
    if x.abs() <= MAX_LENGTH {
        Ok(x)
    } else {
        Err(Error::InvalidInput(format!(
            "{what} = {x} m is not a length in a Delta robot cell (|x| <= {MAX_LENGTH} m): lengths are in metres; \
             did you mean millimetres ({} m)?",
            x / 1000.0
        )))
    }
}

/// `Ok(x)` when `x` is finite, else `InvalidInput` naming `what`.
pub(crate) fn finite(what: &str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::InvalidInput(format!("{what} must be a finite number, got {x}")))
    }
}

/// `Ok(x)` when `x` is finite and > 0, else `InvalidInput` naming `what`.
pub(crate) fn positive(what: &str, x: f64) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidInput(format!("{what} must be a finite number > 0, got {x}")))
    }
}

/// An empty `Vec` with room for exactly `n` items, or [`Error::Resource`] when the allocation
/// fails (instead of the abort of `Vec::with_capacity`): the message gives the size, what it is
/// for (`what`, e.g. "the results of 50000000 tasks") and `fix`.
pub fn try_vec<T>(n: usize, what: impl FnOnce() -> String, fix: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    match v.try_reserve_exact(n) {
        Ok(()) => Ok(v),
        Err(_) => Err(Error::Resource(format!(
            "{} need {:.3} GB of memory, which cannot be allocated; {fix}",
            what(),
            n as f64 * std::mem::size_of::<T>() as f64 / 1e9
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_allocation_is_a_resource_error() {
        let v: Vec<[f64; 4]> = try_vec(10, || "ten rows".into(), "fewer").unwrap();
        assert!(v.capacity() >= 10 && v.is_empty());
        match try_vec::<[f64; 4]>(usize::MAX / 64, || "the results of many tasks".into(), "plan fewer tasks per call") {
            Err(Error::Resource(m)) => {
                assert!(m.contains("the results of many tasks need") && m.contains("GB") && m.contains("fewer"), "{m}")
            }
            other => panic!("expected a Resource error, got {other:?}"),
        }
    }
}
