//! Bindings of [`crate::motion`]: the `Trajectory` class every planner returns (its struct and
//! argument helper here, so that the streams and cycles built from it do not depend on its
//! methods), its methods in [`trajectory`], `JointStream` in [`stream`], cycles in [`cycle`].

pub(crate) mod cycle;
pub(crate) mod stream;
pub(crate) mod trajectory;

use crate::planners::paper::Trajectory;
use crate::planners::AnyMotion;
use pyo3::prelude::*;

/// A planned motion from pick to place; build it with `deltaph.plan`.
///
/// Cartesian samples are the platform centre's position (m), velocity (m/s) and acceleration
/// (m/s²); joint methods take the `DeltaRobot` that moves it. Before t = 0 the motion rests at the
/// pick point, after `duration` at the place point. Today every Trajectory is the paper's plan; the
/// time-optimal planner will return the same class (see "Planners" in the docs).
///
/// Raises:
///     InvalidInputError: NaN times, a non-positive rate; UnreachableError / SingularityError from the
///         joint methods when a tick leaves the workspace; ResourceError for an output too large.
///
/// Examples:
///     >>> robot = deltaph.DeltaRobot.paper()
///     >>> task = deltaph.PickPlace(pick=(-0.14, 0, -0.78), place=(0.14, 0, -0.775), clearance_z=-0.75,
///     ...                          transition=0.02, vertical_accel=15.0, horizontal_accel=30.0)
///     >>> traj = deltaph.plan(task, p1=0.5, robot=robot)
///     >>> round(traj.duration, 4), [ph.name for ph in traj.phases][:3]
///     (0.4389, ['1 A-B', '2 B-C', '3 C-D'])
///     >>> p, v, a = traj.at_time(0.2)
///     >>> js = traj.joint_trajectory(robot, 1000.0)
///     >>> len(js), js.theta.shape
///     (440, (440, 3))
#[pyclass(name = "Trajectory", module = "deltaph", frozen)]
#[derive(Clone)]
pub struct PyTrajectory {
    pub(crate) inner: AnyMotion,
}

impl PyTrajectory {
    /// The paper's plan behind this motion; for a cycle, its first move's (so `case`, `p1`, `p2`,
    /// `speeds` and `top_split` of a cycle describe its first move).
    fn paper(&self) -> Option<&Trajectory> {
        first_paper(&self.inner)
    }
}

/// A `Trajectory` argument named `what`: its motion.
pub(crate) fn trajectory_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<AnyMotion> {
    match obj.cast::<PyTrajectory>() {
        Ok(t) => Ok(t.get().inner.clone()),
        Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what} must be a deltaph.Trajectory, got {} {}",
            crate::py::convert::type_name(obj),
            crate::py::convert::short_repr(obj)
        ))),
    }
}

/// The first paper plan inside `m` (None for a time-optimal motion).
pub(crate) fn first_paper(m: &AnyMotion) -> Option<&Trajectory> {
    match m {
        AnyMotion::Paper(t) => Some(t),
        AnyMotion::Cycle(c) => first_paper(c.first()),
        AnyMotion::Carried(c) => first_paper(&c.inner),
        AnyMotion::Optimal(_) => None,
    }
}

/// Registers the classes and functions of the motion bindings.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrajectory>()?;
    trajectory::register(m)?;
    stream::register(m)?;
    cycle::register(m)
}
