//! A motion: a timing law laid along a path, sampled in Cartesian and joint space.
//!
//! [`Motion`] is the one interface every planned motion has (the paper's [`Trajectory`], the
//! time-optimal profile, a cycle of moves): its duration and pieces, and the Cartesian state at a
//! time. Everything computed from a motion (joint states at a tick, the tick count, reachability,
//! singularity margins, exact extremes in [`crate::limits::extremes`]) is written once, here and there, for
//! any `Motion`.
//!
//! [`Trajectory`]: crate::planners::paper::Trajectory

use crate::error::{Error, Result};
use crate::robot::kinematics::{DeltaRobot, JointState};
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;

pub mod cycle;
pub mod frame;
pub mod queue;

/// Cartesian platform state (m, m/s, m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianState {
    /// Position.
    pub p: Vector3<f64>,
    /// Velocity.
    pub v: Vector3<f64>,
    /// Acceleration.
    pub a: Vector3<f64>,
}

impl CartesianState {
    /// At rest at `p`.
    pub fn rest(p: Vector3<f64>) -> Self {
        CartesianState { p, v: Vector3::zeros(), a: Vector3::zeros() }
    }
    /// This state carried on at its velocity for `dt` s (unchanged at rest, whatever `dt`).
    pub fn carried(&self, dt: f64) -> Self {
        let p = if self.v == Vector3::zeros() { self.p } else { self.p + self.v * dt };
        CartesianState { p, v: self.v, a: Vector3::zeros() }
    }
}

/// Where the last sample was: lets the next one skip the piece search and warm-start the PH
/// inversion. A fresh (default) cursor is always valid.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Cursor {
    /// The piece of the timing law that held the last sample.
    pub(crate) piece: usize,
    /// The curve parameter of the last sample on its segment.
    pub(crate) gamma: f64,
    /// The path segment of the last sample, for motions whose pieces do not follow the segments.
    pub(crate) segment: usize,
}

/// Highest controller rate accepted anywhere (Hz): no servo loop runs faster than 1 MHz, and a
/// rate above it is almost always a unit mistake (a period given where a rate is expected).
pub const MAX_RATE_HZ: f64 = 1e6;

/// Fewest samples the exact extremes search ([`crate::limits::extremes`]) takes in any piece.
pub const MIN_SAMPLES_PER_PIECE: usize = 64;

/// Shortest stream period accepted (s), the period of [`MAX_RATE_HZ`].
pub const MIN_DT: f64 = 1.0 / MAX_RATE_HZ;

/// Longest stream period accepted (s): 0.5 s, a 2 Hz loop. No servo loop ticks that slowly, and a
/// period of 0.5 or more is almost always milliseconds given where seconds are expected (`dt=1`
/// meant for 1 ms), which would give a stream of a tick or two.
pub const MAX_DT: f64 = 0.5;

/// Most samples one pass over a motion may take (a reachability or singularity pass, a joint
/// trajectory, a clearance check): 1e7 samples is 10 s of motion at the 1 MHz maximum rate, 2.8 h
/// at 1 kHz, and about 2-3 s of computing for the slowest per-sample pass, so that no single call
/// runs for longer than a few seconds. Refused above it (see [`tick_count`]).
pub const MAX_TICKS: f64 = 1e7;

/// Most ticks a stream may have ([`tick_count_dt`]): a stream computes one tick per call, so its
/// length bounds no call's work; 1e9 ticks is 11.6 days at 1 kHz.
pub const MAX_STREAM_TICKS: f64 = 1e9;

/// A timed motion along a path from the task's pick point to its place point.
///
/// Before 0 the platform rests at the pick point, after [`duration`](Motion::duration) at the place
/// point. The motion is made of pieces (the paper's phases, the nodes of a time-optimal profile)
/// inside which every state is smooth in time; at piece starts derivatives may jump (the jerk of the
/// paper's laws does), so the exact extremes search samples each piece on its own.
pub trait Motion {
    /// The task the motion performs.
    fn task(&self) -> &PickPlace;
    /// Total duration (s).
    fn duration(&self) -> f64;
    /// Length of the path (m).
    fn path_length(&self) -> f64;
    /// Number of pieces (≥ 1).
    fn piece_count(&self) -> usize;
    /// Start time of piece `i < piece_count()`; piece `i` ends where piece `i + 1` starts, the last
    /// at `duration()`.
    fn piece_start(&self, i: usize) -> f64;
    /// A name for piece `i` in messages (the paper's phase name, e.g. "2 B-C").
    fn piece_name(&self, i: usize) -> &str;
    /// Cartesian state at a time `0 < t < duration()`, resuming from `cursor` and updating it: what
    /// a motion implements; [`at_time_with`](Motion::at_time_with) handles NaN and the rest before
    /// and after.
    fn state_within(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState>;

    /// The Cartesian jerk at a time `0 < t < duration()` (m/s³) when the motion knows it in closed
    /// form; `None` (the default) lets the extremes search differentiate the accelerations.
    fn jerk_within(&self, _t: f64, _cursor: &mut Cursor) -> Result<Option<Vector3<f64>>> {
        Ok(None)
    }

    /// Where the motion rests before 0 (m): the task's pick point unless the motion says otherwise.
    fn start_point(&self) -> Vector3<f64> {
        self.task().pick
    }

    /// Where the motion rests after its end (m): the task's place point unless the motion says
    /// otherwise.
    fn end_point(&self) -> Vector3<f64> {
        self.task().place
    }

    /// The state at 0: at rest on [`start_point`](Motion::start_point) unless the motion starts
    /// moving (on a belt).
    fn start_state(&self) -> CartesianState {
        CartesianState::rest(self.start_point())
    }

    /// The state at the end: at rest on [`end_point`](Motion::end_point) unless the motion ends
    /// moving (on a belt).
    fn end_state(&self) -> CartesianState {
        CartesianState::rest(self.end_point())
    }

    /// Cartesian state at time `t`, resuming from `cursor` and updating it: before 0 the
    /// [`start_state`](Motion::start_state) and from the end on the
    /// [`end_state`](Motion::end_state), carried on at their velocity (at rest for a motion that
    /// starts and ends at rest). NaN is an error.
    #[inline]
    fn at_time_with(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        if t.is_nan() {
            return Err(Error::InvalidInput("time must not be NaN".to_string()));
        }
        if !(t > 0.0) {
            return Ok(self.start_state().carried(t));
        }
        let d = self.duration();
        if t >= d {
            return Ok(self.end_state().carried(t - d));
        }
        self.state_within(t, cursor)
    }

    /// The Cartesian jerk at `t` (m/s³): zero at rest outside the motion, [`jerk_within`]
    /// (Motion::jerk_within) inside. NaN is an error.
    fn jerk_at(&self, t: f64, cursor: &mut Cursor) -> Result<Option<Vector3<f64>>> {
        if t.is_nan() {
            return Err(Error::InvalidInput("time must not be NaN".to_string()));
        }
        if !(t > 0.0 && t < self.duration()) {
            return Ok(Some(Vector3::zeros()));
        }
        self.jerk_within(t, cursor)
    }

    /// Arc length (m) along the path of the move that holds time `t` (NaN when the motion does not
    /// know it): where a [`Margin`](crate::limits::Margin) happens.
    fn arc_length_at(&self, _t: f64) -> f64 {
        f64::NAN
    }

    /// The path segment that holds time `t`, e.g. `"B-C"` (empty when the motion does not know it).
    fn segment_at(&self, _t: f64) -> &'static str {
        ""
    }

    /// Fewest samples the exact extremes search takes in each piece (see [`crate::limits::extremes`]).
    fn min_samples_per_piece(&self) -> usize {
        MIN_SAMPLES_PER_PIECE
    }

    /// Cartesian state at time `t` (see [`at_time_with`](Motion::at_time_with)).
    fn at_time(&self, t: f64) -> Result<CartesianState> {
        self.at_time_with(t, &mut Cursor::default())
    }

    /// End time of piece `i`.
    fn piece_end(&self, i: usize) -> f64 {
        if i + 1 < self.piece_count() {
            self.piece_start(i + 1)
        } else {
            self.duration()
        }
    }

    /// Index of the piece that holds time `t` (clamped to the motion).
    fn piece_index(&self, t: f64) -> usize {
        let n = self.piece_count();
        (0..n).rev().find(|&i| self.piece_start(i) <= t).unwrap_or(0)
    }

    /// Number of controller ticks at `rate_hz`: `⌈T·rate⌉ + 1`, from t = 0 to the first tick at or
    /// after the end (where the platform is at rest on the place point). At most [`MAX_TICKS`];
    /// `rate_hz` in (0, [`MAX_RATE_HZ`]].
    fn tick_count(&self, rate_hz: f64) -> Result<usize> {
        tick_count(self.duration(), rate_hz)
    }

    /// Joint state at time `t` on `robot`; errors carry the time, the piece and the point
    /// ([`at_context_on`](Motion::at_context_on)).
    #[inline]
    fn joint_at(&self, robot: &DeltaRobot, t: f64, cursor: &mut Cursor) -> Result<JointState> {
        let c = self.at_time_with(t, cursor)?;
        robot.joint_motion(&c.p, &c.v, &c.a).map_err(|e| self.at_context_on(robot, e, t))
    }

    /// `e` with the time and piece put before its message.
    fn at_context(&self, e: Error, t: f64) -> Error {
        let name = self.piece_name(self.piece_index(t));
        e.context(format_args!("at t = {t:.6} s (phase {name})"))
    }

    /// The points the motion is planned between, named for messages: its pick and place points
    /// (a cycle: every move's).
    fn waypoints(&self) -> Vec<(String, Vector3<f64>)> {
        vec![("pick point".to_string(), self.start_point()), ("place point".to_string(), self.end_point())]
    }

    /// `e`, an error of the joint state at `t` on `robot`, with the time and piece put before its
    /// message ([`at_context`](Motion::at_context)); but a point out of reach (or singular, on
    /// its way out of the workspace) when one of the motion's own [`waypoints`](Motion::waypoints)
    /// is out of reach is reported as that point (where the path first leaves the workspace says
    /// less than the place point outside it).
    #[cold]
    fn at_context_on(&self, robot: &DeltaRobot, e: Error, t: f64) -> Error {
        if let Error::Unreachable(_) | Error::Singular(_) = e {
            for (name, p) in self.waypoints() {
                if let Err(Error::Unreachable(why)) = robot.reach(&name, &p) {
                    return Error::Unreachable(format!("{why} (the path leaves the workspace on its way there, first at t = {t:.6} s)"));
                }
            }
        }
        self.at_context(e, t)
    }

    /// Checks that every controller tick at `rate_hz` is reachable and non-singular on `robot`.
    fn check_reachable(&self, robot: &DeltaRobot, rate_hz: f64) -> Result<()> {
        let n = self.tick_count(rate_hz)?;
        let mut cur = Cursor::default();
        for k in 0..n {
            self.joint_at(robot, k as f64 / rate_hz, &mut cur)?;
        }
        Ok(())
    }

    /// The smallest singularity measures ([`DeltaRobot::singularity_measures`]) over the ticks at
    /// `rate_hz`.
    fn singularity_margin(&self, robot: &DeltaRobot, rate_hz: f64) -> Result<SingularityMargin> {
        let n = self.tick_count(rate_hz)?;
        let mut cur = Cursor::default();
        let mut out = SingularityMargin { arm: f64::INFINITY, arm_time: 0.0, volume: f64::INFINITY, volume_time: 0.0 };
        for k in 0..n {
            let t = k as f64 / rate_hz;
            let p = self.at_time_with(t, &mut cur)?.p;
            let (arm, vol) = robot.singularity_measures(&p).map_err(|e| self.at_context_on(robot, e, t))?;
            if arm < out.arm {
                out.arm = arm;
                out.arm_time = t;
            }
            if vol < out.volume {
                out.volume = vol;
                out.volume_time = t;
            }
        }
        Ok(out)
    }
}

/// The smallest singularity measures over a motion and when they occur.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityMargin {
    /// Smallest `min_i |w_i·ψ_i|` (upper and lower arm alignment), in [0, 1].
    pub arm: f64,
    /// When it occurs (s).
    pub arm_time: f64,
    /// Smallest `|det J_x|` (lower arms coplanar), in [0, 1].
    pub volume: f64,
    /// When it occurs (s).
    pub volume_time: f64,
}

/// `Ok(rate_hz)` when it is a controller rate, a finite number in (0, [`MAX_RATE_HZ`]] Hz, else
/// `InvalidInput` naming it. Every rate argument goes through here (via [`tick_count`] or directly).
pub fn check_rate(rate_hz: f64) -> Result<f64> {
    if rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= MAX_RATE_HZ {
        Ok(rate_hz)
    } else {
        Err(Error::InvalidInput(format!(
            "rate_hz must be a controller rate, a finite number in (0, {MAX_RATE_HZ:e}] Hz, got {rate_hz}{}",
            if rate_hz > MAX_RATE_HZ && rate_hz.is_finite() { ": lower it (a period in s goes to dt, not rate_hz)" } else { "" }
        )))
    }
}

/// `⌈duration·rate⌉ + 1` ticks of one pass over a motion, refusing a rate that [`check_rate`]
/// refuses or a pass of more than [`MAX_TICKS`] samples.
pub fn tick_count(duration: f64, rate_hz: f64) -> Result<usize> {
    check_rate(rate_hz)?;
    count(duration * rate_hz, || format!("rate_hz = {rate_hz}"), duration, MAX_TICKS, "one pass over a motion")
}

/// `⌈duration/dt⌉ + 1` ticks of a stream with period `dt` (s), refusing a period that is not a
/// finite number from [`MIN_DT`] up to (not including) [`MAX_DT`], or more than
/// [`MAX_STREAM_TICKS`] ticks. A period of [`MAX_DT`] or more is refused with the millisecond hint.
pub fn tick_count_dt(duration: f64, dt: f64) -> Result<usize> {
    if !(dt.is_finite() && dt >= MIN_DT) {
        return Err(Error::InvalidInput(format!(
            "dt must be a finite number >= {MIN_DT:e} s (a controller period, at most {MAX_RATE_HZ:e} Hz), got {dt}"
        )));
    }
    if !(dt < MAX_DT) {
        return Err(Error::InvalidInput(format!(
            "dt = {dt} s is not a servo period (a stream ticks faster than every {MAX_DT} s, {} Hz): dt is in seconds; did \
             you mean milliseconds (dt = {} s)?",
            1.0 / MAX_DT,
            dt / 1000.0
        )));
    }
    count(duration / dt, || format!("dt = {dt} s"), duration, MAX_STREAM_TICKS, "a stream")
}

/// `⌈intervals⌉ + 1`, at least 2 for a motion of positive duration (an interval count that
/// underflows to 0 still needs its end tick), refused above `cap` (what `of` names).
fn count(intervals: f64, what: impl Fn() -> String, duration: f64, cap: f64, of: &str) -> Result<usize> {
    // The 1e-12 keeps an exact multiple (T = k/rate up to round-off) from gaining a tick.
    let mut n = (intervals * (1.0 - 1e-12)).ceil();
    if duration > 0.0 && !(n >= 1.0) && !intervals.is_nan() {
        n = 1.0;
    }
    if !(n < cap) {
        return Err(Error::InvalidInput(format!(
            "{} gives {n:e} samples for a {duration} s motion; {of} takes at most {cap:e} samples: lower the rate, or split the motion",
            what()
        )));
    }
    Ok(n as usize + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_periods_and_sample_counts_are_capped() {
        assert_eq!(tick_count(0.5, 1000.0).unwrap(), 501);
        assert_eq!(tick_count(0.5, MAX_RATE_HZ).unwrap(), 500_001);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1.0001e6, 1e9] {
            let e = tick_count(0.5, bad).unwrap_err();
            assert!(matches!(e, Error::InvalidInput(_)) && e.message().contains("rate_hz"), "{e}");
        }
        // 20 s at 1 MHz is 2e7 samples: over the cap, which the message states.
        let e = tick_count(20.0, 1e6).unwrap_err();
        assert!(e.message().contains("1e7") && e.message().contains("split the motion"), "{e}");
        assert!(tick_count(9.0, 1e6).is_ok());
        assert_eq!(tick_count_dt(0.5, 0.001).unwrap(), 501);
        assert!(tick_count_dt(0.5, 1e-6).is_ok());
        for bad in [0.0, 1e-9, 0.999e-6, f64::NAN] {
            let e = tick_count_dt(0.5, bad).unwrap_err();
            assert!(e.message().contains("dt must be"), "{e}");
        }
        // A stream is not one pass: a long one is fine up to MAX_STREAM_TICKS.
        assert!(tick_count_dt(3600.0, 0.001).is_ok());
        assert!(tick_count_dt(1e7, 0.001).unwrap_err().message().contains("a stream takes at most 1e9"));
        // A period in milliseconds given as seconds is refused with the hint.
        assert!(tick_count_dt(0.5, 0.25).is_ok());
        for ms in [0.5, 1.0, 4.0, 1e300] {
            let e = tick_count_dt(0.5, ms).unwrap_err();
            assert!(matches!(e, Error::InvalidInput(_)) && e.message().contains("did you mean milliseconds"), "{e}");
        }
        assert!(tick_count_dt(0.5, 1.0).unwrap_err().message().contains("dt = 0.001 s"));
    }
}
