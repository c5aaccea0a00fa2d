//! Cycles: `cycle_of` joins planned moves and dwells into one `Trajectory` (a `crate::motion::cycle::Cycle`
//! behind `AnyMotion::Cycle`), `cycle_steps` lists its steps. `deltaph.plan_cycle` (Python) plans
//! the moves and calls these.

use crate::motion::cycle::{Cycle, DwellAt, Step};
use crate::motion::Motion;
use crate::planners::AnyMotion;
use crate::py::convert::{real, real_or};
use crate::py::error::{err, invalid};
use crate::py::motion::PyTrajectory;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

/// One step of a cycle on its time base.
#[pyclass(name = "CycleStep", module = "deltaph", frozen, get_all)]
pub struct PyCycleStep {
    /// "move" or "dwell".
    kind: &'static str,
    /// Its name, the one naming of tables, JSON, plots and messages: "move k" (the k-th pick →
    /// place move), "return k" (from its place to the next pick), "dwell at pick k", "dwell at
    /// place k"; a single move is "move 1".
    name: String,
    /// Its start time (s).
    start: f64,
    /// Its duration (s).
    duration: f64,
    /// For a dwell, "pick" or "place"; None for a move.
    at: Option<&'static str>,
    /// For a move, the move itself (a Trajectory starting at 0); None for a dwell.
    motion: Option<PyTrajectory>,
}

#[pymethods]
impl PyCycleStep {
    fn __repr__(&self) -> String {
        format!("CycleStep(kind={:?}, name={:?}, start={}, duration={}, at={:?})", self.kind, self.name, self.start, self.duration, self.at)
    }
}

/// The dwell after move `k` of `n` alternating pick→place and return moves: at the place point after
/// a pick→place move (even k), at the next pick point after a return move, except after a final
/// return (the cycle's lead dwell at the first pick comes next when it repeats).
fn dwell_after(k: usize, n: usize) -> Option<DwellAt> {
    if k % 2 == 0 {
        Some(DwellAt::Place)
    } else if k + 1 < n {
        Some(DwellAt::Pick)
    } else {
        None
    }
}

/// Joins `moves` (Trajectories alternating pick→place and return moves, starting with a pick→place
/// move; each must start where the previous one ends) into one cycle on one time base: a dwell of
/// `lead_dwell` s (default `dwell`) at the first pick point, then each move followed by a dwell of
/// `dwell` s at the point it ends on, except after a final return move.
#[pyfunction]
#[pyo3(signature = (moves, dwell, lead_dwell=None))]
fn cycle_of(moves: &Bound<'_, PyAny>, dwell: &Bound<'_, PyAny>, lead_dwell: Option<&Bound<'_, PyAny>>) -> PyResult<PyTrajectory> {
    let dwell = real(dwell, "dwell")?;
    let lead = real_or(lead_dwell, "lead_dwell", dwell)?;
    let mut list = Vec::new();
    if moves.is_instance_of::<pyo3::types::PyString>() {
        return Err(PyTypeError::new_err("moves must be a sequence of deltaph.Trajectory, got a string"));
    }
    for (k, m) in moves.try_iter().map_err(|_| PyTypeError::new_err("moves must be a sequence of deltaph.Trajectory"))?.enumerate() {
        let m = m?;
        let t = m.cast::<PyTrajectory>().map_err(|_| {
            PyTypeError::new_err(format!(
                "moves[{k}] must be a deltaph.Trajectory, got {}",
                m.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
        list.push(t.get().inner.clone());
    }
    let n = list.len();
    let mut it = list.into_iter();
    let first = it.next().ok_or_else(|| invalid("moves must hold at least one Trajectory"))?;
    let mut c = Cycle::new(first, lead).map_err(err)?;
    for (k, m) in it.enumerate() {
        if let Some(at) = dwell_after(k, n) {
            c.push_dwell(dwell, at).map_err(err)?;
        }
        // moves[1], moves[3], … are returns (place → next pick), the others pick → place.
        if k % 2 == 0 { c.push_return(m) } else { c.push_move(m) }.map_err(err)?;
    }
    if let Some(at) = dwell_after(n - 1, n) {
        c.push_dwell(dwell, at).map_err(err)?;
    }
    Ok(PyTrajectory { inner: AnyMotion::Cycle(c) })
}

/// The steps of a cycle (a Trajectory from `cycle_of` / `plan_cycle`), in time order; a single move
/// is one step.
#[pyfunction]
fn cycle_steps(trajectory: &Bound<'_, PyAny>) -> PyResult<Vec<PyCycleStep>> {
    let inner = crate::py::motion::trajectory_arg(trajectory, "trajectory")?;
    Ok(match &inner {
        AnyMotion::Cycle(c) => c
            .entries()
            .iter()
            .map(|e| match &e.step {
                Step::Move(m) => PyCycleStep {
                    kind: "move",
                    name: e.name.clone(),
                    start: e.start,
                    duration: e.duration,
                    at: None,
                    motion: Some(PyTrajectory { inner: m.clone() }),
                },
                Step::Dwell(d) => PyCycleStep {
                    kind: "dwell",
                    name: e.name.clone(),
                    start: e.start,
                    duration: e.duration,
                    at: Some(d.at.name()),
                    motion: None,
                },
            })
            .collect(),
        m => vec![PyCycleStep {
            kind: "move",
            name: String::from("move 1"),
            start: 0.0,
            duration: m.duration(),
            at: None,
            motion: Some(PyTrajectory { inner: m.clone() }),
        }],
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCycleStep>()?;
    m.add_function(wrap_pyfunction!(cycle_of, m)?)?;
    m.add_function(wrap_pyfunction!(cycle_steps, m)?)?;
    Ok(())
}
