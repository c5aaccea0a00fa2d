//! `JointStream`: joint setpoints tick by tick for a servo loop.

use crate::motion::cycle::DwellAt;
use crate::motion::queue::MotionQueue;
use crate::motion::Motion;
use crate::planners::AnyMotion;
use crate::py::convert::vec3;
use crate::py::error::{err, invalid};
use crate::robot::kinematics::{DeltaRobot, JointState};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Joint states every `dt` (s, at least 1e-6: 1 MHz) for a servo loop, at most 1e9 ticks. Iterating yields `(t, θ, θ̇, θ̈)` with each of θ, θ̇, θ̈ a
/// tuple of three floats (cheap: no numpy array per tick); `next_into(buf)` writes
/// [t, θ1, θ2, θ3, θ̇1, θ̇2, θ̇3, θ̈1, θ̈2, θ̈3] into a caller's float64 buffer of 10 and allocates
/// nothing. `extend` appends a move while the stream runs; the stream lets go of each move once it
/// has streamed past it, so that what it holds stays bounded however long the line runs.
#[pyclass(name = "JointStream", module = "deltaph")]
pub struct PyJointStream {
    queue: MotionQueue<AnyMotion>,
    robot: DeltaRobot,
    dt: f64,
    tick: usize,
    count: usize,
}

type Three = (f64, f64, f64);

fn three(v: &nalgebra::Vector3<f64>) -> Three {
    (v.x, v.y, v.z)
}

impl PyJointStream {
    pub(crate) fn new(motion: AnyMotion, robot: DeltaRobot, dt: f64) -> PyResult<Self> {
        let count = crate::motion::tick_count_dt(motion.duration(), dt).map_err(err)?;
        let moves = if let AnyMotion::Cycle(c) = &motion { c.move_count() } else { 1 };
        Ok(PyJointStream { queue: MotionQueue::new(motion, moves), robot, dt, tick: 0, count })
    }

    fn step(&mut self) -> Option<crate::Result<(f64, JointState)>> {
        if self.tick >= self.count {
            return None;
        }
        let t = self.tick as f64 * self.dt;
        self.tick += 1;
        Some(self.queue.joint_at(&self.robot, t).map(|s| (t, s)))
    }
}

#[pymethods]
impl PyJointStream {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }
    fn __next__(&mut self) -> PyResult<Option<(f64, Three, Three, Three)>> {
        match self.step() {
            None => Ok(None),
            Some(r) => {
                let (t, s) = r.map_err(err)?;
                Ok(Some((t, three(&s.theta), three(&s.omega), three(&s.alpha))))
            }
        }
    }
    /// Writes the next tick into `out` (float64, 10 elements) and returns True, or returns False
    /// when the stream is finished (leaving `out` untouched).
    fn next_into(&mut self, out: &Bound<'_, PyAny>) -> PyResult<bool> {
        let arr = out
            .cast::<PyArray1<f64>>()
            .map_err(|_| invalid("out must be a one-dimensional numpy float64 array of 10 elements, e.g. numpy.zeros(10)"))?;
        // SAFETY: `arr` is a live array (we hold a reference and the GIL); reading its flags is sound.
        let flags = unsafe { (*arr.as_array_ptr()).fields.flags };
        if flags & numpy::npyffi::NPY_ARRAY_WRITEABLE == 0 {
            return Err(invalid("out is read-only; pass a writeable float64 array"));
        }
        if flags & numpy::npyffi::NPY_ARRAY_ALIGNED == 0 {
            return Err(invalid("out is not aligned for float64 (a view at an odd byte offset?); pass numpy.zeros(10)"));
        }
        if !arr.is_contiguous() {
            return Err(invalid("out must be a contiguous float64 array (not a strided view)"));
        }
        if arr.len() < 10 {
            return Err(invalid(format!("out must hold at least 10 float64 values, got {}", arr.len())));
        }
        // SAFETY: the array is writeable, aligned, contiguous and holds at least 10 values; the GIL
        // is held for the whole call and the slice does not outlive it. This skips rust-numpy's
        // dynamic borrow registry (a shared table, costly on the per-tick path); no other Rust
        // borrow of a caller's buffer exists while this call runs.
        let buf = unsafe { arr.as_slice_mut() }.map_err(|_| invalid("out must be a contiguous float64 array"))?;
        match self.step() {
            None => Ok(false),
            Some(r) => {
                let (t, s) = r.map_err(err)?;
                buf[0] = t;
                buf[1..4].copy_from_slice(&vec3(&s.theta));
                buf[4..7].copy_from_slice(&vec3(&s.omega));
                buf[7..10].copy_from_slice(&vec3(&s.alpha));
                Ok(true)
            }
        }
    }
    /// Appends `move` (a Trajectory starting where this stream's motion ends), after a dwell of
    /// `dwell` s, while the stream runs: the ticks go on on the same time base (tick k at k·dt), so
    /// none is repeated or missed at the join, and the ticks are those of the cycle of the same
    /// moves and dwells. Costs the size of `move` however long the stream has run (nothing
    /// streamed before is copied). Refused (nothing changes) when a tick already sent lies beyond
    /// the current end plus `dwell` — it showed the platform at rest where the new motion is
    /// already moving: extend before the stream ends.
    #[pyo3(signature = (r#move, dwell=None))]
    fn extend(&mut self, r#move: &Bound<'_, PyAny>, dwell: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let r#move = crate::py::motion::trajectory_arg(r#move, "move")?;
        let dwell = crate::py::convert::real_or(dwell, "dwell", 0.0)?;
        let end = self.queue.duration();
        if self.tick > 0 {
            let sent = (self.tick - 1) as f64 * self.dt;
            if sent > end + dwell + 1e-12 * end.max(1.0) {
                return Err(invalid(format!(
                    "the stream already sent the tick at t = {sent} s, past the motion's end {end} s plus dwell = {dwell} s: extend \
                     the stream before it reaches the end of its motion, or give a dwell of at least {} s",
                    sent - end
                )));
            }
        }
        let at = if self.queue.move_count() % 2 == 1 { DwellAt::Place } else { DwellAt::Pick };
        let mut probe_end = self.queue.duration();
        if dwell > 0.0 {
            probe_end += dwell;
        }
        // The tick count of the longer stream (the sum the queue will make), checked before
        // anything changes.
        let count = crate::motion::tick_count_dt(probe_end + r#move.duration(), self.dt).map_err(err)?;
        self.queue.append(dwell, at, r#move).map_err(err)?;
        self.count = count;
        Ok(())
    }
    /// The motion's duration so far (s); grows with `extend`.
    #[getter]
    fn duration(&self) -> f64 {
        self.queue.duration()
    }
    /// Moves and dwells the stream holds now: the one being streamed and those appended after it
    /// (the ones streamed past are let go).
    #[getter]
    fn held(&self) -> usize {
        self.queue.held()
    }
    /// Back to the first tick. Refused (InvalidInputError) once the stream has let go of a move it
    /// streamed past (after `extend`): make a new stream from the motion then.
    fn reset(&mut self) -> PyResult<()> {
        self.queue.rewind().map_err(err)?;
        self.tick = 0;
        Ok(())
    }
    /// The period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }
    /// Index of the next tick.
    #[getter]
    fn tick(&self) -> usize {
        self.tick
    }
    /// Ticks left.
    #[getter]
    fn remaining(&self) -> usize {
        self.count - self.tick
    }
    fn __len__(&self) -> usize {
        self.count
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointStream>()
}
