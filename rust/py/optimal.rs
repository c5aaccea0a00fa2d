//! Bindings of the time-optimal planner ([`crate::optimal`]): `_plan_time_optimal(...)` returns an
//! `OptimalPlan` whose `trajectory` is a `deltaph.Trajectory` (the same interface as the paper's
//! plans: sampling, streaming, exact extremes, export). `deltaph.plan_time_optimal` (Python) wraps
//! it with `JointLimits` and `CartesianLimits`.

use super::convert::{fill, float_array, integer, real_opt, robot_arg, try_collect, try_vec, write_row};
use super::dynamics::dynamics_arg;
use super::error::err;
use super::limits::limits_arg;
use super::limits::PyMargin;
use super::task::task_arg;
use super::trajectory::{margin_list, AnyMotion, PyTrajectory};
use crate::optimal::{plan_time_optimal, LimitUsage, OptimalLimits, OptimalOptions, OptimalPlan, ProfileCursor};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Samples of an `OptimalPlan` at given times: path state (s, ṡ, s̈, s⃛), shape (N,), and TCP state
/// (p, v, a, j), shape (N, 3).
#[pyclass(name = "OptimalSamples", module = "deltaph", frozen, get_all)]
pub struct PyOptimalSamples {
    /// Sample times (s).
    t: Py<PyArray1<f64>>,
    /// Arc length s (m).
    s: Py<PyArray1<f64>>,
    /// Path speed ṡ (m/s).
    sd: Py<PyArray1<f64>>,
    /// Path acceleration s̈ (m/s²).
    sdd: Py<PyArray1<f64>>,
    /// Path jerk s⃛ (m/s³).
    sddd: Py<PyArray1<f64>>,
    /// TCP position (m).
    p: Py<PyArray2<f64>>,
    /// TCP velocity (m/s).
    v: Py<PyArray2<f64>>,
    /// TCP acceleration (m/s²).
    a: Py<PyArray2<f64>>,
    /// TCP jerk (m/s³).
    j: Py<PyArray2<f64>>,
}

/// Joint samples of an `OptimalPlan`: θ, θ̇, θ̈, θ⃛ (rad, rad/s, rad/s², rad/s³), each shape (N, 3).
#[pyclass(name = "OptimalJointSamples", module = "deltaph", frozen, get_all)]
pub struct PyOptimalJointSamples {
    /// Sample times (s).
    t: Py<PyArray1<f64>>,
    /// Joint angles (rad).
    theta: Py<PyArray2<f64>>,
    /// Joint rates (rad/s).
    omega: Py<PyArray2<f64>>,
    /// Joint accelerations (rad/s²).
    alpha: Py<PyArray2<f64>>,
    /// Joint jerks (rad/s³).
    jerk: Py<PyArray2<f64>>,
}

/// A time-optimal plan along the door path (see `deltaph._core._plan_time_optimal`).
#[pyclass(name = "OptimalPlan", module = "deltaph", frozen)]
pub struct PyOptimalPlan {
    plan: OptimalPlan,
    robot: crate::DeltaRobot,
    wall_time: f64,
}

fn usage_dict<'py>(py: Python<'py>, u: &LimitUsage) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("limit", u.limit.to_string())?;
    d.set_item("quantity", u.limit.quantity.name())?;
    d.set_item("joint", u.limit.joint.map(|j| j + 1))?;
    d.set_item("used", u.used)?;
    d.set_item("time", u.time)?;
    d.set_item("s", u.s)?;
    d.set_item("segment", u.segment)?;
    Ok(d)
}

#[pymethods]
impl PyOptimalPlan {
    /// Cycle time (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.plan.duration
    }
    /// The TOPP-RA duration without the jerk limit (s).
    #[getter]
    fn bound(&self) -> f64 {
        self.plan.bound
    }
    /// No motion along this path within these limits, jerk included, is shorter (s).
    #[getter]
    fn lower_bound(&self) -> f64 {
        self.plan.lower_bound
    }
    /// Path length (m).
    #[getter]
    fn path_length(&self) -> f64 {
        self.plan.motion.path_length()
    }
    /// SLP rounds of the jerk stage.
    #[getter]
    fn iterations(&self) -> usize {
        self.plan.iterations
    }
    /// Interior-point iterations over all LPs.
    #[getter]
    fn lp_iterations(&self) -> usize {
        self.plan.lp_iterations
    }
    /// Tighten-and-re-solve rounds after the dense verification.
    #[getter]
    fn refinements(&self) -> usize {
        self.plan.refinements
    }
    /// The final uniform time stretch (1 when none was needed).
    #[getter]
    fn stretch(&self) -> f64 {
        self.plan.stretch
    }
    /// True when the profile is jerk-limited.
    #[getter]
    fn jerk_limited(&self) -> bool {
        self.plan.jerk_limited
    }
    /// Planning time in Rust (s).
    #[getter]
    fn wall_time(&self) -> f64 {
        self.wall_time
    }
    /// The most-used limit: a dict with limit, quantity, joint (1-based or None), used, time, s,
    /// segment.
    #[getter]
    fn binding<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        usage_dict(py, &self.plan.binding)
    }
    /// The extreme use of every limit (dicts as for `binding`).
    #[getter]
    fn usage<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.plan.usage.iter().map(|u| usage_dict(py, u)).collect()
    }
    /// The motion as a `deltaph.Trajectory` (at_time, sample, joint_trajectory, stream,
    /// joint_extremes, margins, export and plots take it).
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory { inner: AnyMotion::Optimal(self.plan.motion.clone()) }
    }
    /// Piece start times and the end (s): where the jerk may jump.
    #[getter]
    fn breakpoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.plan.motion.breakpoints())
    }

    /// Every margin of `limits` (a `JointLimits`, the one planned with) on the plan's exact
    /// extremes, those its final fit checked: the same list as `deltaph.margins(plan.trajectory,
    /// robot, limits, 1000.0, dynamics)` without computing the extremes again. A quantity that
    /// `limits` limits but the plan was not planned with (jerk, torque) raises `InvalidInputError`.
    fn margins(&self, limits: &Bound<'_, PyAny>) -> PyResult<Vec<PyMargin>> {
        let l = limits_arg(limits, "limits")?;
        let ms = l.margins(&self.plan.extremes).map_err(err)?;
        Ok(margin_list(&self.plan.motion, &ms))
    }

    /// Path and TCP state at each of `times`.
    fn sample(&self, py: Python<'_>, times: &Bound<'_, PyAny>) -> PyResult<PyOptimalSamples> {
        let ts = float_array(times, "times")?;
        let tv = ts.view();
        let n = tv.len();
        let m = &self.plan.motion;
        let mut path = try_vec::<[f64; 4]>(n, || format!("the path samples at {n} times"), "sample fewer times")?;
        path.resize(n, [0.0; 4]);
        let path_ref = std::sync::Mutex::new(&mut path);
        let [p, v, a, j] = fill::<4, _>(py, n, |start, outs| {
            let mut cur = ProfileCursor::default();
            let mut local = Vec::with_capacity(outs[0].nrows());
            for i in 0..outs[0].nrows() {
                let st = m.at_time_with(tv[start + i], &mut cur)?;
                write_row(&mut outs[0], i, &st.p);
                write_row(&mut outs[1], i, &st.v);
                write_row(&mut outs[2], i, &st.a);
                write_row(&mut outs[3], i, &st.j);
                local.push([st.path.s, st.path.sd, st.path.sdd, st.path.sddd]);
            }
            if let Ok(mut g) = path_ref.lock() {
                g[start..start + local.len()].copy_from_slice(&local);
            }
            Ok(())
        })?;
        let what = || format!("{n} samples");
        let col = |k: usize| -> PyResult<Py<PyArray1<f64>>> {
            Ok(PyArray1::from_vec(py, try_collect(n, path.iter().map(|r| r[k]), what, "sample fewer times")?).unbind())
        };
        Ok(PyOptimalSamples {
            t: PyArray1::from_vec(py, try_collect(n, tv.iter().copied(), what, "sample fewer times")?).unbind(),
            s: col(0)?,
            sd: col(1)?,
            sdd: col(2)?,
            sddd: col(3)?,
            p: p.unbind(),
            v: v.unbind(),
            a: a.unbind(),
            j: j.unbind(),
        })
    }

    /// Joint state (θ, θ̇, θ̈, θ⃛) at each of `times` on the plan's robot.
    fn joint_sample(&self, py: Python<'_>, times: &Bound<'_, PyAny>) -> PyResult<PyOptimalJointSamples> {
        let ts = float_array(times, "times")?;
        let tv = ts.view();
        let (m, r) = (&self.plan.motion, self.robot);
        let [theta, omega, alpha, jerk] = fill::<4, _>(py, tv.len(), |start, outs| {
            let mut cur = ProfileCursor::default();
            for i in 0..outs[0].nrows() {
                let t = tv[start + i];
                let st = m.at_time_with(t, &mut cur)?;
                let d = r.joint_jerk(&st.p, &st.v, &st.a, &st.j).map_err(|e| e.context(format_args!("at t = {t:.6} s")))?;
                write_row(&mut outs[0], i, &d.theta);
                write_row(&mut outs[1], i, &d.d1);
                write_row(&mut outs[2], i, &d.d2);
                write_row(&mut outs[3], i, &d.d3);
            }
            Ok(())
        })?;
        let n = tv.len();
        Ok(PyOptimalJointSamples {
            t: PyArray1::from_vec(py, try_collect(n, tv.iter().copied(), || format!("{n} samples"), "sample fewer times")?).unbind(),
            theta: theta.unbind(),
            omega: omega.unbind(),
            alpha: alpha.unbind(),
            jerk: jerk.unbind(),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "OptimalPlan(duration={:.6}, bound={:.6}, lower_bound={:.6}, jerk_limited={}, binding='{}' {:.4})",
            self.plan.duration,
            self.plan.bound,
            self.plan.lower_bound,
            self.plan.jerk_limited,
            self.plan.binding.limit,
            self.plan.binding.used
        )
    }
}

/// Plans the fastest motion of `task` along its door path on `robot` under `limits` (a
/// `JointLimits`: velocity and acceleration, optional jerk, position and torque; torque needs
/// `dynamics`) and the optional TCP limits `tcp_speed`, `tcp_acceleration`, `tcp_jerk`, on a grid
/// of `nodes` nodes. Without jerk the profile is the bang-bang TOPP-RA one.
#[pyfunction]
#[pyo3(signature = (task, robot, limits, tcp_speed=None, tcp_acceleration=None, tcp_jerk=None, dynamics=None, nodes=None))]
#[pyo3(text_signature = "(task, robot, limits, tcp_speed=None, tcp_acceleration=None, tcp_jerk=None, dynamics=None, nodes=300)")]
#[allow(clippy::too_many_arguments)]
fn _plan_time_optimal(
    py: Python<'_>,
    task: &Bound<'_, PyAny>,
    robot: &Bound<'_, PyAny>,
    limits: &Bound<'_, PyAny>,
    tcp_speed: Option<&Bound<'_, PyAny>>,
    tcp_acceleration: Option<&Bound<'_, PyAny>>,
    tcp_jerk: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
    nodes: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyOptimalPlan> {
    let (t, r) = (task_arg(task, "task")?, robot_arg(robot, "robot")?);
    let dynamics = dynamics_arg(dynamics, "dynamics")?;
    let nodes = match nodes.filter(|n| !n.is_none()) {
        Some(n) => integer(n, "nodes", MIN_NODES, MAX_NODES)? as usize,
        None => OptimalOptions::default().nodes,
    };
    let limits = OptimalLimits {
        tcp_speed: real_opt(tcp_speed, "tcp_speed")?,
        tcp_acceleration: real_opt(tcp_acceleration, "tcp_acceleration")?,
        tcp_jerk: real_opt(tcp_jerk, "tcp_jerk")?,
        ..OptimalLimits::from_joint_limits(&limits_arg(limits, "limits")?, dynamics.as_ref()).map_err(err)?
    };
    let options = OptimalOptions { nodes, ..Default::default() };
    let (plan, wall) = py.detach(|| {
        let start = std::time::Instant::now();
        let plan = plan_time_optimal(&t, &r, &limits, &options);
        (plan, start.elapsed().as_secs_f64())
    });
    Ok(PyOptimalPlan { plan: plan.map_err(err)?, robot: r, wall_time: wall })
}

/// The node counts the planner takes (as `crate::optimal` checks them).
const MIN_NODES: i64 = 8;
const MAX_NODES: i64 = 100_000;

/// Registers the classes and the function on the extension module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOptimalPlan>()?;
    m.add_class::<PyOptimalSamples>()?;
    m.add_class::<PyOptimalJointSamples>()?;
    m.add_function(wrap_pyfunction!(_plan_time_optimal, m)?)?;
    Ok(())
}
