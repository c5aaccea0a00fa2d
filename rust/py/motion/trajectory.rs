//! `Trajectory` (any planned motion), its phases, joint-space samples and exact extremes; `plan`
//! and the batch planner `peak_usage_grid`.

use crate::limits::extremes::{extremes, Extremes, ExtremesRequest};
use crate::limits::Quantity;
use crate::motion::{Cursor, Motion};
use crate::planners::paper::Trajectory;
use crate::planners::AnyMotion;
use crate::py::convert::{check_size, fill, fill_views, flag_or, float_array, real, real_or, try_collect, write_row};
use crate::py::error::{err, invalid};
use crate::py::limits::{limits_args, margin_list, PyMargin};
use crate::py::motion::stream::PyJointStream;
use crate::py::motion::PyTrajectory;
use crate::py::robot::dynamics::dynamics_arg;
use crate::py::robot::kinematics::{arr3, robot_arg};
use crate::py::task::pick_place::PyPickPlace;
use crate::robot::kinematics::JointState;
use numpy::ndarray::ArrayViewMut2;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// One phase of a planned trajectory.
#[pyclass(name = "Phase", module = "deltaph", frozen, get_all)]
#[derive(Clone)]
pub struct PyPhase {
    /// The paper's phase number and end points, e.g. "2 B-C".
    name: String,
    /// "line" or "ph".
    kind: String,
    /// When the phase starts (s).
    start_time: f64,
    /// How long it lasts (s).
    duration: f64,
    /// Arc length of the phase (m).
    length: f64,
    /// Path speed at its start (m/s).
    start_speed: f64,
    /// Path speed at its end (m/s).
    end_speed: f64,
    /// Where it starts (m).
    start_point: (f64, f64, f64),
    /// Where it ends (m).
    end_point: (f64, f64, f64),
}

#[pymethods]
impl PyPhase {
    fn __repr__(&self) -> String {
        format!(
            "Phase(name={:?}, kind={:?}, start_time={}, duration={}, length={}, start_speed={}, end_speed={})",
            self.name, self.kind, self.start_time, self.duration, self.length, self.start_speed, self.end_speed
        )
    }
}

fn phase_summary(traj: &Trajectory, i: usize) -> PyPhase {
    let p = &traj.phases()[i];
    let door = traj.door();
    let (a, b) = (door.point_at(p.start_s), door.point_at(p.start_s + p.length));
    PyPhase {
        name: p.name.to_string(),
        kind: if door.is_curved(p.segment) { "ph".into() } else { "line".into() },
        start_time: p.start_time,
        duration: p.duration(),
        length: p.length(),
        start_speed: p.start_speed(),
        end_speed: p.end_speed(),
        start_point: (a.x, a.y, a.z),
        end_point: (b.x, b.y, b.z),
    }
}

/// The path speeds of the paper's plan (m/s).
#[pyclass(name = "Speeds", module = "deltaph", frozen, get_all)]
pub struct PySpeeds {
    /// V_B, at the end of the pick stroke.
    v_b: f64,
    /// V_F, at the start of the place stroke.
    v_f: f64,
    /// V_max, the peak on the top (= V_B in Case 2).
    v_max: f64,
}

#[pymethods]
impl PySpeeds {
    fn __repr__(&self) -> String {
        format!("Speeds(v_b={}, v_f={}, v_max={})", self.v_b, self.v_f, self.v_max)
    }
}

/// Joint-space samples at a fixed rate: t (N,), theta, omega, alpha (N, 3), and when asked jerk
/// and torque (N, 3).
#[pyclass(name = "JointTrajectory", module = "deltaph", frozen, get_all)]
pub struct PyJointTrajectory {
    /// Sample times (s).
    t: Py<PyArray1<f64>>,
    /// Joint angles (rad).
    theta: Py<PyArray2<f64>>,
    /// Joint rates (rad/s).
    omega: Py<PyArray2<f64>>,
    /// Joint accelerations (rad/s²).
    alpha: Py<PyArray2<f64>>,
    /// Joint jerks (rad/s³) when sampled with `jerk=True`, else None.
    jerk: Option<Py<PyArray2<f64>>>,
    /// Motor torques (N·m) when sampled with dynamics, else None.
    torque: Option<Py<PyArray2<f64>>>,
    /// The sampling rate (Hz).
    rate_hz: f64,
}

#[pymethods]
impl PyJointTrajectory {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        format!("JointTrajectory(samples={}, rate_hz={})", self.t.bind(py).len(), self.rate_hz)
    }
}

/// The exact extremes of the joint quantities over a motion (within 1e-6 relative of the true
/// extremes, whatever the phase durations). Arrays are indexed [quantity, joint] with quantity 0 =
/// position (rad), 1 = velocity (rad/s), 2 = acceleration (rad/s²), joint 0-2.
#[pyclass(name = "JointExtremes", module = "deltaph", frozen, get_all)]
pub struct PyJointExtremes {
    /// Maxima, (3, 3).
    max: Py<PyArray2<f64>>,
    /// Minima, (3, 3).
    min: Py<PyArray2<f64>>,
    /// When each maximum occurs (s), (3, 3).
    t_max: Py<PyArray2<f64>>,
    /// When each minimum occurs (s), (3, 3).
    t_min: Py<PyArray2<f64>>,
    /// The quantities of the rows, in order.
    quantities: Vec<&'static str>,
}

impl PyJointExtremes {
    fn new(py: Python<'_>, ex: &Extremes) -> PyResult<Self> {
        let qs: Vec<Quantity> = Quantity::JOINT.into_iter().filter(|q| ex.get(*q).is_some()).collect();
        let grid = |f: &dyn Fn(Quantity, usize) -> f64| -> PyResult<Py<PyArray2<f64>>> {
            let rows: Vec<Vec<f64>> = qs.iter().map(|&q| (0..3).map(|j| f(q, j)).collect()).collect();
            Ok(PyArray2::from_vec2(py, &rows)?.unbind())
        };
        let nan = crate::limits::Extreme { value: f64::NAN, time: f64::NAN };
        Ok(PyJointExtremes {
            max: grid(&|q, j| ex.max(q, j).unwrap_or(nan).value)?,
            min: grid(&|q, j| ex.min(q, j).unwrap_or(nan).value)?,
            t_max: grid(&|q, j| ex.max(q, j).unwrap_or(nan).time)?,
            t_min: grid(&|q, j| ex.min(q, j).unwrap_or(nan).time)?,
            quantities: qs.iter().map(|q| q.name()).collect(),
        })
    }
}

#[pymethods]
impl PyJointExtremes {
    fn __repr__(&self) -> String {
        format!("JointExtremes(quantities={:?})", self.quantities)
    }
}

/// The smallest singularity measures over a motion's ticks and when they occur.
#[pyclass(name = "SingularityMargin", module = "deltaph", frozen, get_all)]
pub struct PySingularityMargin {
    /// Smallest min_i |w_i·ψ_i| (upper/lower arm alignment), in [0, 1].
    arm: f64,
    /// When it occurs (s).
    arm_time: f64,
    /// Smallest |det J_x| (lower arms' spread), in [0, 1].
    volume: f64,
    /// When it occurs (s).
    volume_time: f64,
}

#[pymethods]
impl PySingularityMargin {
    fn __repr__(&self) -> String {
        format!("SingularityMargin(arm={}, arm_time={}, volume={}, volume_time={})", self.arm, self.arm_time, self.volume, self.volume_time)
    }
}

/// Every piece of `m` as a `Phase` on `m`'s time base, names as the motion's piece names; dwells
/// are phases of kind "dwell".
fn motion_phases(m: &AnyMotion, offset: f64, out: &mut Vec<PyPhase>) {
    match m {
        AnyMotion::Carried(c) => {
            // The inner move's phases, their points where the frame carries them.
            let first = out.len();
            motion_phases(&c.inner, offset, out);
            for p in &mut out[first..] {
                let (a, b) = (c.at_time(p.start_time - offset), c.at_time(p.start_time - offset + p.duration));
                if let (Ok(a), Ok(b)) = (a, b) {
                    p.start_point = (a.p.x, a.p.y, a.p.z);
                    p.end_point = (b.p.x, b.p.y, b.p.z);
                }
            }
        }
        AnyMotion::Optimal(o) => {
            for seg in o.segments() {
                let (a, b) = (o.at_time(seg.start_time).map(|c| c.p), o.at_time(seg.end_time).map(|c| c.p));
                let (a, b) = (a.unwrap_or_default(), b.unwrap_or_default());
                out.push(PyPhase {
                    name: seg.name.to_string(),
                    kind: if seg.curved { "ph".into() } else { "line".into() },
                    start_time: offset + seg.start_time,
                    duration: seg.end_time - seg.start_time,
                    length: seg.length,
                    start_speed: seg.start_speed,
                    end_speed: seg.end_speed,
                    start_point: (a.x, a.y, a.z),
                    end_point: (b.x, b.y, b.z),
                });
            }
        }
        AnyMotion::Paper(t) => {
            for i in 0..t.phases().len() {
                let mut p = phase_summary(t, i);
                p.start_time += offset;
                out.push(p);
            }
        }
        AnyMotion::Cycle(c) => {
            // Each move's own phases (a time-optimal move's phases are its segments, not its
            // pieces) named "<step>: <phase>", each dwell by its step: the cycle's naming.
            for e in c.entries() {
                match &e.step {
                    crate::motion::cycle::Step::Move(inner) => {
                        let first = out.len();
                        motion_phases(inner, offset + e.start, out);
                        for p in &mut out[first..] {
                            p.name = format!("{}: {}", e.name, p.name);
                        }
                    }
                    crate::motion::cycle::Step::Dwell(d) => out.push(PyPhase {
                        name: e.name.clone(),
                        kind: "dwell".into(),
                        start_time: offset + e.start,
                        duration: d.duration,
                        length: 0.0,
                        start_speed: 0.0,
                        end_speed: 0.0,
                        start_point: (d.point.x, d.point.y, d.point.z),
                        end_point: (d.point.x, d.point.y, d.point.z),
                    }),
                }
            }
        }
    }
}

#[pymethods]
impl PyTrajectory {
    /// T_all, the cycle time (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// 1 or 2 (Section 3.1).
    #[getter]
    fn case(&self) -> u8 {
        self.inner.task().case().number()
    }
    /// l_all, the path length (m).
    #[getter]
    fn path_length(&self) -> f64 {
        self.inner.path_length()
    }
    /// The mid-curve speed ratio of the first PH curve (None for a time-optimal trajectory).
    #[getter]
    fn p1(&self) -> Option<f64> {
        self.paper().map(|t| t.p1())
    }
    /// The mid-curve speed ratio of the second PH curve (None for a time-optimal trajectory).
    #[getter]
    fn p2(&self) -> Option<f64> {
        self.paper().map(|t| t.p2())
    }
    /// The task.
    #[getter]
    fn task(&self) -> PyPickPlace {
        PyPickPlace { inner: *self.inner.task() }
    }
    /// V_B, V_F and V_max (m/s).
    #[getter]
    fn speeds(&self) -> Option<PySpeeds> {
        self.paper().map(|t| {
            let s = t.speeds();
            PySpeeds { v_b: s.v_b, v_f: s.v_f, v_max: s.v_max }
        })
    }
    /// (w_k1, w_k2) in m: where the top speeds up to V_max and slows down (zero in Case 2).
    #[getter]
    fn top_split(&self) -> Option<(f64, f64)> {
        self.paper().map(|t| t.top_split())
    }
    /// The phases in order.
    #[getter]
    fn phases(&self) -> Vec<PyPhase> {
        let mut out = Vec::new();
        motion_phases(&self.inner, 0.0, &mut out);
        out
    }
    /// "paper" (one move of the paper's plan), "time-optimal" (`plan_time_optimal`) or "cycle"
    /// (moves and dwells, `plan_cycle`).
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    /// The piece start times and, last, the duration (s): where the jerk may jump. The paper's
    /// plan has one piece per phase, the time-optimal profile one per grid stage.
    #[getter]
    fn breakpoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m = &self.inner;
        PyArray1::from_vec(py, (0..m.piece_count()).map(|i| m.piece_start(i)).chain(std::iter::once(m.duration())).collect())
    }
    /// Index into `phases` of the phase that holds time t (s).
    fn phase_index(&self, t: &Bound<'_, PyAny>) -> PyResult<usize> {
        let t = real(t, "t")?;
        if t.is_nan() {
            return Err(invalid("t must not be NaN"));
        }
        // The phases, not the pieces: a time-optimal move has one phase per segment but one piece
        // per grid stage.
        Ok(self.phases().partition_point(|p| p.start_time <= t).saturating_sub(1))
    }
    /// Number of ticks at rate_hz: ceil(T·rate) + 1; InvalidInputError for a rate outside (0, 1e6] Hz
    /// or more than 1e7 ticks (the most samples one pass over a motion takes).
    fn tick_count(&self, rate_hz: &Bound<'_, PyAny>) -> PyResult<usize> {
        self.inner.tick_count(real(rate_hz, "rate_hz")?).map_err(err)
    }

    /// (p, v, a) at one time t (s), each shape (3,). For many times use `sample(times)`.
    ///
    /// Args:
    ///     t: the time (s); before 0 the pick point at rest, after `duration` the place point at rest.
    ///
    /// Returns:
    ///     (p, v, a): platform position (m), velocity (m/s) and acceleration (m/s²), each (3,).
    ///
    /// Raises:
    ///     InvalidInputError: t is NaN.
    #[allow(clippy::type_complexity)]
    fn at_time<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let s = self.inner.at_time(real(t, "t")?).map_err(err)?;
        Ok((arr3(py, &s.p), arr3(py, &s.v), arr3(py, &s.a)))
    }

    /// (P, V, A) at each of `times`, each shape (N, 3); one call into Rust, GIL released.
    ///
    /// Args:
    ///     times: (N,) times (s), any order.
    ///
    /// Returns:
    ///     (P, V, A): positions (m), velocities (m/s), accelerations (m/s²), each (N, 3).
    ///
    /// Raises:
    ///     InvalidInputError: a NaN time or a wrong shape. ResourceError: N too large for memory.
    #[allow(clippy::type_complexity)]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        times: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let times = float_array(times, "times")?;
        let ts = times.view();
        let motion = &self.inner;
        let [p, v, a] = fill::<3, _>(py, ts.len(), |start, outs| {
            let mut cursor = Cursor::default();
            for i in 0..outs[0].nrows() {
                let s = motion.at_time_with(ts[start + i], &mut cursor)?;
                write_row(&mut outs[0], i, &s.p);
                write_row(&mut outs[1], i, &s.v);
                write_row(&mut outs[2], i, &s.a);
            }
            Ok(())
        })?;
        Ok((p, v, a))
    }

    /// Joint-space samples at `rate_hz` from t = 0 to the first tick at or after the end; with
    /// `dynamics`, the motor torques too (`torque`), with `jerk=True` the joint jerks (`jerk`, in
    /// closed form).
    ///
    /// Args:
    ///     robot: the `DeltaRobot` that moves the platform.
    ///     rate_hz: the controller rate (Hz, default 1000), in (0, 1e6].
    ///     dynamics: a `DeltaDynamics` for torques, or None.
    ///     jerk: also sample the joint jerks.
    ///
    /// Returns:
    ///     A `JointTrajectory`: `t` (N,) s, `theta` (rad), `omega` (rad/s), `alpha` (rad/s²), (N, 3),
    ///     `jerk` (rad/s³) and `torque` (N·m) or None; N = ⌈T_all·rate⌉ + 1.
    ///
    /// Raises:
    ///     UnreachableError, SingularityError: a tick outside the workspace or too near a singularity.
    ///     ResourceError: N too large for memory. TypeError: robot is not a DeltaRobot.
    #[pyo3(signature = (robot, rate_hz=None, dynamics=None, jerk=false))]
    fn joint_trajectory(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        rate_hz: Option<&Bound<'_, PyAny>>,
        dynamics: Option<&Bound<'_, PyAny>>,
        jerk: bool,
    ) -> PyResult<PyJointTrajectory> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let dyn_ = dynamics_arg(dynamics, "dynamics")?;
        let n = self.inner.tick_count(rate_hz).map_err(err)?;
        check_size(n, 13 + 3 * (jerk as usize), || format!("rate_hz = {rate_hz}"))?;
        let (motion, r) = (&self.inner, robot_arg(robot, "robot")?);
        let sample = |start: usize, outs: &mut [ArrayViewMut2<'_, f64>]| -> crate::Result<()> {
            let mut cur = Cursor::default();
            for i in 0..outs[0].nrows() {
                let t = (start + i) as f64 / rate_hz;
                let c = motion.at_time_with(t, &mut cur)?;
                let s: JointState = r.joint_motion(&c.p, &c.v, &c.a).map_err(|e| motion.at_context_on(&r, e, t))?;
                write_row(&mut outs[0], i, &s.theta);
                write_row(&mut outs[1], i, &s.omega);
                write_row(&mut outs[2], i, &s.alpha);
                let mut k = 3;
                if jerk {
                    let cj = motion.jerk_at(t, &mut Cursor::default())?.unwrap_or_default();
                    let d = r.joint_jerk(&c.p, &c.v, &c.a, &cj).map_err(|e| motion.at_context(e, t))?;
                    write_row(&mut outs[k], i, &d.d3);
                    k += 1;
                }
                if let Some(d) = &dyn_ {
                    let tau = d.torques_with_joints(&r, &c.p, &c.a, &s).map_err(|e| motion.at_context(e, t))?;
                    write_row(&mut outs[k], i, &tau);
                }
            }
            Ok(())
        };
        let (theta, omega, alpha, jk, torque) = match (jerk, dyn_.is_some()) {
            (true, true) => {
                let [a, b, c, d, e] = fill::<5, _>(py, n, sample)?;
                (a, b, c, Some(d.unbind()), Some(e.unbind()))
            }
            (true, false) => {
                let [a, b, c, d] = fill::<4, _>(py, n, sample)?;
                (a, b, c, Some(d.unbind()), None)
            }
            (false, true) => {
                let [a, b, c, d] = fill::<4, _>(py, n, sample)?;
                (a, b, c, None, Some(d.unbind()))
            }
            (false, false) => {
                let [a, b, c] = fill::<3, _>(py, n, sample)?;
                (a, b, c, None, None)
            }
        };
        let t =
            PyArray1::from_vec(py, try_collect(n, (0..n).map(|k| k as f64 / rate_hz), || format!("{n} sample times"), "lower the rate")?);
        Ok(PyJointTrajectory {
            t: t.unbind(),
            theta: theta.unbind(),
            omega: omega.unbind(),
            alpha: alpha.unbind(),
            jerk: jk,
            torque,
            rate_hz,
        })
    }

    /// Writes the joint trajectory at `rate_hz` into `out`, a C-contiguous float64 array of shape
    /// (M, 10) with M ≥ tick_count(rate_hz), one row per tick laid out as `JointStream.next_into`'s
    /// buffer: [t, θ1, θ2, θ3, θ̇1, θ̇2, θ̇3, θ̈1, θ̈2, θ̈3]. Returns the number of rows written. For a
    /// controller that replans every cycle into memory it already owns (no allocation, no page
    /// zeroing).
    #[pyo3(signature = (robot, out, rate_hz=None))]
    fn joint_trajectory_into(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        out: &Bound<'_, PyAny>,
        rate_hz: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let n = self.inner.tick_count(rate_hz).map_err(err)?;
        let arr = out.cast::<PyArray2<f64>>().map_err(|_| invalid("out must be a float64 numpy array of shape (M, 10)"))?;
        let shape = arr.shape().to_vec();
        if shape[1] != 10 || shape[0] < n {
            return Err(invalid(format!(
                "out must have shape (M, 10) with M >= {n} (the tick count at rate_hz = {rate_hz}), got {shape:?}"
            )));
        }
        let mut guard = arr.try_readwrite().map_err(|_| invalid("out must be writeable and not borrowed elsewhere"))?;
        let mut view = guard.as_array_mut();
        let mut rows = view.slice_mut(numpy::ndarray::s![..n, ..]);
        let (motion, r) = (&self.inner, robot_arg(robot, "robot")?);
        let fill_rows = |start: usize, outs: &mut [ArrayViewMut2<'_, f64>]| -> crate::Result<()> {
            let mut cur = Cursor::default();
            let o = &mut outs[0];
            for i in 0..o.nrows() {
                let t = (start + i) as f64 / rate_hz;
                let s = motion.joint_at(&r, t, &mut cur)?;
                o[[i, 0]] = t;
                for j in 0..3 {
                    o[[i, 1 + j]] = s.theta[j];
                    o[[i, 4 + j]] = s.omega[j];
                    o[[i, 7 + j]] = s.alpha[j];
                }
            }
            Ok(())
        };
        let mut views = [rows.view_mut()];
        py.detach(|| fill_views(&mut views, 20_000, &fill_rows)).map_err(err)?;
        Ok(n)
    }

    /// A servo-loop stream of joint states every `dt` seconds on `robot`.
    ///
    /// Args:
    ///     robot: the `DeltaRobot` that moves the platform.
    ///     dt: the tick period (s, default 0.001).
    ///
    /// Returns:
    ///     A `JointStream`: `next_into(buf)` writes [t, θ1..3, θ̇1..3, θ̈1..3] into a float64 buffer of 10
    ///     without allocating; iterating yields `(t, θ, θ̇, θ̈)` tuples.
    ///
    /// Raises:
    ///     InvalidInputError: dt not a positive finite number.
    ///     UnreachableError: when a tick outside the workspace is reached.
    #[pyo3(signature = (robot, dt=None))]
    fn stream(&self, robot: &Bound<'_, PyAny>, dt: Option<&Bound<'_, PyAny>>) -> PyResult<PyJointStream> {
        let dt = real_or(dt, "dt", 0.001)?;
        PyJointStream::new(self.inner.clone(), robot_arg(robot, "robot")?, dt)
    }

    /// The exact extremes of θ, θ̇, θ̈ per joint (see `JointExtremes`); `rate_hz` is the controller
    /// rate (every phase is sampled at least 64 times, and once per tick).
    ///
    /// Args:
    ///     robot: the `DeltaRobot` that moves the platform.
    ///     rate_hz: the controller rate (Hz, default 1000), in (0, 1e6].
    ///     dynamics: a `DeltaDynamics` to add the torque extremes (N·m), or None.
    ///     jerk: True to add the joint jerk extremes (rad/s³).
    ///
    /// Raises:
    ///     UnreachableError, SingularityError: a sample outside the workspace or too near a singularity.
    ///     InvalidInputError: a rate outside (0, 1e6] Hz. TypeError: jerk not a bool.
    #[pyo3(signature = (robot, rate_hz=None, dynamics=None, jerk=None))]
    #[pyo3(text_signature = "($self, robot, rate_hz=None, dynamics=None, jerk=False)")]
    fn joint_extremes(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        rate_hz: Option<&Bound<'_, PyAny>>,
        dynamics: Option<&Bound<'_, PyAny>>,
        jerk: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyJointExtremes> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let jerk = flag_or(jerk, "jerk", false)?;
        let (motion, r, d) = (&self.inner, robot_arg(robot, "robot")?, dynamics_arg(dynamics, "dynamics")?);
        let mut request = ExtremesRequest::kinematic(rate_hz);
        if jerk {
            request = request.with(Quantity::Jerk);
        }
        if let Some(d) = d {
            request = request.with_dynamics(d);
        }
        let ex = py.detach(|| extremes(motion, &r, &request)).map_err(err)?;
        PyJointExtremes::new(py, &ex)
    }

    /// Every limit's margin against the exact extremes, in order of quantity, joint, max then min
    /// (TCP limits after the joint ones, their upper side); torque limits need `dynamics`.
    ///
    /// Args:
    ///     robot: the `DeltaRobot` that moves the platform.
    ///     limits: the `JointLimits`.
    ///     rate_hz: the controller rate (Hz, default 1000), in (0, 1e6].
    ///     dynamics: a `DeltaDynamics` for torques, required when `limits.torque` is set.
    ///     tcp: a `CartesianLimits` for the TCP, or None.
    ///
    /// Returns:
    ///     A list of `Margin`; `deltaph.margins` sorts them most used first.
    ///
    /// Raises:
    ///     InvalidInputError: torque limits without dynamics. UnreachableError: a sample outside the workspace.
    ///     TypeError: limits is not a JointLimits.
    #[pyo3(signature = (robot, limits, rate_hz=None, dynamics=None, tcp=None))]
    fn margins(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        limits: &Bound<'_, PyAny>,
        rate_hz: Option<&Bound<'_, PyAny>>,
        dynamics: Option<&Bound<'_, PyAny>>,
        tcp: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<PyMargin>> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let (motion, r, l) = (&self.inner, robot_arg(robot, "robot")?, limits_args(limits, tcp, dynamics)?);
        let ms = py.detach(|| crate::limits::extremes::margins(motion, &r, &l, rate_hz)).map_err(err)?;
        Ok(margin_list(motion, &ms))
    }

    /// The most-used limit over the motion (a `Margin`; `used` ≤ 1 within the limits).
    ///
    /// Args:
    ///     robot: the `DeltaRobot` that moves the platform.
    ///     limits: the `JointLimits` (not raw arrays).
    ///     rate_hz: the controller rate (Hz, default 1000), in (0, 1e6].
    ///     dynamics: a `DeltaDynamics` for torques, required when `limits.torque` is set.
    ///     tcp: a `CartesianLimits` for the TCP, or None.
    ///
    /// Raises:
    ///     InvalidInputError: torque limits without dynamics. TypeError: limits is not a JointLimits.
    #[pyo3(signature = (robot, limits, rate_hz=None, dynamics=None, tcp=None))]
    fn peak_usage(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        limits: &Bound<'_, PyAny>,
        rate_hz: Option<&Bound<'_, PyAny>>,
        dynamics: Option<&Bound<'_, PyAny>>,
        tcp: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyMargin> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let (motion, r, l) = (&self.inner, robot_arg(robot, "robot")?, limits_args(limits, tcp, dynamics)?);
        let m = py.detach(|| crate::limits::extremes::peak_usage(motion, &r, &l, rate_hz)).map_err(err)?;
        Ok(margin_list(motion, &[m]).remove(0))
    }

    /// The clearance of the carried part to every partition of `cell` along this motion, sampled at
    /// `rate_hz` (the same as `cell.clearance(trajectory, rate_hz)`): minimum distance per partition,
    /// where and when. Use `cell.check(trajectory)` to raise CollisionError on a collision.
    ///
    /// Examples:
    ///     >>> cell = deltaph.Cell([deltaph.Box(min=(-0.05, -0.1, -0.8), max=(-0.04, 0.1, -0.76))])
    ///     >>> traj = deltaph.plan(cell.task((-0.14, 0, -0.78), (0.14, 0, -0.775), transition=0.02, vertical_accel=15, horizontal_accel=30))
    ///     >>> traj.clearance(cell).min_distance > 0
    ///     True
    #[pyo3(signature = (cell, rate_hz=None))]
    #[pyo3(text_signature = "($self, cell, rate_hz=1000.0)")]
    fn clearance<'py>(
        slf: &Bound<'py, Self>,
        cell: &Bound<'py, PyAny>,
        rate_hz: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let cell = cell.cast::<crate::py::task::cell::PyCell>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "cell must be a deltaph.Cell, got {} {}",
                crate::py::convert::type_name(cell),
                crate::py::convert::short_repr(cell)
            ))
        })?;
        cell.call_method1("clearance", (slf, rate_hz))
    }

    /// Raises UnreachableError / SingularityError (with the time, phase and point) unless every
    /// tick at `rate_hz` is reachable and non-singular on `robot`. InvalidInputError for a rate
    /// outside (0, 1e6] Hz or more than 1e7 ticks (a pass over the motion takes at most 1e7 samples).
    #[pyo3(signature = (robot, rate_hz=None))]
    fn check_reachable(&self, py: Python<'_>, robot: &Bound<'_, PyAny>, rate_hz: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let (motion, r) = (&self.inner, robot_arg(robot, "robot")?);
        py.detach(|| motion.check_reachable(&r, rate_hz)).map_err(err)
    }

    /// The smallest singularity measures over the ticks at rate_hz (the Jacobian is refused below
    /// SINGULARITY_TOL). InvalidInputError for a rate outside (0, 1e6] Hz or more than 1e7 ticks.
    #[pyo3(signature = (robot, rate_hz=None))]
    fn singularity_margin(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        rate_hz: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySingularityMargin> {
        let rate_hz = real_or(rate_hz, "rate_hz", 1000.0)?;
        let (motion, r) = (&self.inner, robot_arg(robot, "robot")?);
        let m = py.detach(|| motion.singularity_margin(&r, rate_hz)).map_err(err)?;
        Ok(PySingularityMargin { arm: m.arm, arm_time: m.arm_time, volume: m.volume, volume_time: m.volume_time })
    }

    fn __repr__(&self) -> String {
        match &self.inner {
            AnyMotion::Paper(t) => format!(
                "Trajectory(case={}, duration={:.6}, path_length={:.6}, p1={}, p2={}, phases={})",
                t.case().number(),
                t.duration(),
                t.path_length(),
                t.p1(),
                t.p2(),
                t.phases().len()
            ),
            AnyMotion::Cycle(c) => format!(
                "Trajectory(kind=\"cycle\", moves={}, duration={:.6}, path_length={:.6}, phases={})",
                c.move_count(),
                c.duration(),
                c.path_length(),
                c.piece_count()
            ),
            AnyMotion::Carried(c) => format!(
                "Trajectory(kind=\"carried\", duration={:.6}, path_length={:.6}, pieces={})",
                c.duration(),
                c.path_length(),
                c.piece_count()
            ),
            AnyMotion::Optimal(o) => format!(
                "Trajectory(kind=\"time-optimal\", duration={:.6}, path_length={:.6}, pieces={})",
                o.duration(),
                o.path_length(),
                o.piece_count()
            ),
        }
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPhase>()?;
    m.add_class::<PySpeeds>()?;
    m.add_class::<PyJointTrajectory>()?;
    m.add_class::<PyJointExtremes>()?;
    m.add_class::<PySingularityMargin>()?;
    Ok(())
}
