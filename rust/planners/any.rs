//! Any planned motion behind one [`Motion`] implementation: the paper's plan, the time-optimal
//! profile, or a cycle of either (so a Rust user can mix planners in a [`Cycle`]).

use super::fit::Stretch;
use super::optimal::profile::OptimalMotion;
use super::paper::Trajectory;
use crate::error::{Error, Result};
use crate::motion::cycle::Cycle;
use crate::motion::frame::Superposed;
use crate::motion::{CartesianState, Cursor, Motion};
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;

/// Every kind of planned motion.
// The paper's plan is a flat 2.4 kB (no heap data, cheap to copy into a worker); a cycle is a few
// words pointing at its steps. Boxing the plan would put a pointer chase on every sample.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum AnyMotion {
    /// The paper's phases (eq. 26-41).
    Paper(Trajectory),
    /// A production cycle of moves and dwells, each move any of these.
    Cycle(Cycle<AnyMotion>),
    /// The time-optimal motion along the door path.
    Optimal(OptimalMotion),
    /// A move carried by a moving frame (picking from or placing onto a conveyor).
    Carried(Box<Superposed<AnyMotion>>),
}

impl AnyMotion {
    /// The kind as the API names it: "paper", "time-optimal", "cycle" or "carried".
    pub fn kind(&self) -> &'static str {
        match self {
            AnyMotion::Paper(_) => "paper",
            AnyMotion::Optimal(_) => "time-optimal",
            AnyMotion::Cycle(_) => "cycle",
            AnyMotion::Carried(_) => "carried",
        }
    }
}

impl From<Trajectory> for AnyMotion {
    fn from(t: Trajectory) -> Self {
        AnyMotion::Paper(t)
    }
}

impl From<OptimalMotion> for AnyMotion {
    fn from(m: OptimalMotion) -> Self {
        AnyMotion::Optimal(m)
    }
}

/// Dispatches a [`Motion`] method to the variant.
macro_rules! each {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            AnyMotion::Paper($m) => $e,
            AnyMotion::Cycle($m) => $e,
            AnyMotion::Optimal($m) => $e,
            AnyMotion::Carried($m) => $e,
        }
    };
}

impl Motion for AnyMotion {
    fn task(&self) -> &PickPlace {
        each!(self, m => m.task())
    }
    fn duration(&self) -> f64 {
        each!(self, m => m.duration())
    }
    fn path_length(&self) -> f64 {
        each!(self, m => m.path_length())
    }
    fn piece_count(&self) -> usize {
        each!(self, m => m.piece_count())
    }
    fn piece_start(&self, i: usize) -> f64 {
        each!(self, m => m.piece_start(i))
    }
    fn piece_name(&self, i: usize) -> &str {
        each!(self, m => m.piece_name(i))
    }
    #[inline]
    fn state_within(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        each!(self, m => m.state_within(t, cursor))
    }
    fn jerk_within(&self, t: f64, cursor: &mut Cursor) -> Result<Option<Vector3<f64>>> {
        each!(self, m => m.jerk_within(t, cursor))
    }
    fn start_point(&self) -> Vector3<f64> {
        each!(self, m => m.start_point())
    }
    fn end_point(&self) -> Vector3<f64> {
        each!(self, m => m.end_point())
    }
    fn start_state(&self) -> CartesianState {
        each!(self, m => m.start_state())
    }
    fn end_state(&self) -> CartesianState {
        each!(self, m => m.end_state())
    }
    fn min_samples_per_piece(&self) -> usize {
        each!(self, m => m.min_samples_per_piece())
    }
    fn waypoints(&self) -> Vec<(String, Vector3<f64>)> {
        each!(self, m => m.waypoints())
    }
    fn arc_length_at(&self, t: f64) -> f64 {
        each!(self, m => m.arc_length_at(t))
    }
    fn segment_at(&self, t: f64) -> &'static str {
        each!(self, m => m.segment_at(t))
    }
}

impl Stretch for AnyMotion {
    /// The paper's plan `k` times slower is the same plan with both task accelerations divided by
    /// `k²` (its speeds scale with their square roots, its phase times with their inverse); the
    /// time-optimal profile stretches its timing law. A cycle is not stretched (its dwells would).
    fn stretched(&self, k: f64) -> Result<Self> {
        match self {
            AnyMotion::Paper(t) => Ok(AnyMotion::Paper(t.stretched(k)?)),
            AnyMotion::Optimal(o) => Ok(AnyMotion::Optimal(o.stretched(k))),
            AnyMotion::Cycle(_) => Err(Error::InvalidInput("a cycle is fitted move by move, not stretched as a whole".into())),
            AnyMotion::Carried(_) => {
                Err(Error::InvalidInput("a move on a belt cannot be slowed uniformly: the belt keeps its speed".into()))
            }
        }
    }
}
