//! A motion seen from a moving frame: `p(t) = q(t) + c(t)`, where `q` is a motion planned in a
//! frame that moves with a belt near its start and with another (or none) near its end, and `c`
//! the frame's displacement. This is how a door move picks from or places onto a conveyor: the
//! door path is planned in the frame, and the frame carries it along.
//!
//! The frame ([`FrameBlend`]) moves at the start velocity `v_a` until `t_a`, at the end velocity
//! `v_g` from `t_b` on, and blends between them with the quintic smooth step `β(τ) = 10τ³ − 15τ⁴ +
//! 6τ⁵` of its velocity (so its acceleration and jerk are continuous and zero at both ends of the
//! blend: the superposed motion is as smooth as `q`). A correction `δ·γ(τ)` of its position over
//! the same blend, `γ(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷` (velocity, acceleration and jerk zero at
//! both ends), lands the end exactly where it must be (the place's position at the end time, which
//! the planner of `q` could only estimate).

use crate::error::Result;
use crate::motion::{CartesianState, Cursor, Motion};
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;

/// The displacement of a moving frame over `[0, duration]` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameBlend {
    /// Velocity before the blend (m/s).
    pub v_a: Vector3<f64>,
    /// Velocity after the blend (m/s).
    pub v_g: Vector3<f64>,
    /// Start of the blend (s).
    pub t_a: f64,
    /// End of the blend (s), `≥ t_a`.
    pub t_b: f64,
    /// The position correction added over the blend (m).
    pub delta: Vector3<f64>,
}

/// The septic smooth step `γ` and its first three derivatives at `τ ∈ [0, 1]`.
#[inline]
fn septic(tau: f64) -> [f64; 4] {
    let t = tau.clamp(0.0, 1.0);
    let (t2, t3) = (t * t, t * t * t);
    [
        t2 * t2 * (35.0 - 84.0 * t + 70.0 * t2 - 20.0 * t3),
        t3 * (140.0 - 420.0 * t + 420.0 * t2 - 140.0 * t3),
        t2 * (420.0 - 1680.0 * t + 2100.0 * t2 - 840.0 * t3),
        t * (840.0 - 5040.0 * t + 8400.0 * t2 - 4200.0 * t3),
    ]
}

/// The quintic smooth step `β` and its first three derivatives at `τ ∈ [0, 1]`, and its integral
/// from 0.
#[inline]
fn step(tau: f64) -> [f64; 5] {
    let t = tau.clamp(0.0, 1.0);
    let (t2, t3) = (t * t, t * t * t);
    [
        t3 * (10.0 - 15.0 * t + 6.0 * t2),
        30.0 * t2 * (1.0 - t) * (1.0 - t),
        60.0 * t * (1.0 - t) * (1.0 - 2.0 * t),
        60.0 - 360.0 * t + 360.0 * t2,
        t3 * t * (2.5 - 3.0 * t + t2),
    ]
}

impl FrameBlend {
    /// A frame that stands still.
    pub fn none() -> Self {
        FrameBlend { v_a: Vector3::zeros(), v_g: Vector3::zeros(), t_a: 0.0, t_b: 0.0, delta: Vector3::zeros() }
    }
    /// True when the frame never moves.
    pub fn is_still(&self) -> bool {
        self.v_a == Vector3::zeros() && self.v_g == Vector3::zeros() && self.delta == Vector3::zeros()
    }
    /// The frame's displacement from time 0 to `t`, without the correction: `∫₀ᵗ ċ`.
    pub fn drift(&self, t: f64) -> Vector3<f64> {
        let h = self.t_b - self.t_a;
        if t <= self.t_a {
            return self.v_a * t;
        }
        if !(h > 0.0) {
            return self.v_a * self.t_a + self.v_g * (t - self.t_a);
        }
        let dv = self.v_g - self.v_a;
        if t >= self.t_b {
            return self.v_a * t + dv * (0.5 * h + (t - self.t_b));
        }
        self.v_a * t + dv * (h * step((t - self.t_a) / h)[4])
    }
    /// Displacement, velocity, acceleration and jerk of the frame at `t` (m, m/s, m/s², m/s³).
    /// Without a blend (`t_b = t_a`) the velocity steps at `t_a`: only for `v_a = v_g`, `δ = 0`.
    #[inline]
    pub fn at(&self, t: f64) -> [Vector3<f64>; 4] {
        let h = self.t_b - self.t_a;
        let z = Vector3::zeros();
        if t <= self.t_a {
            return [self.v_a * t, self.v_a, z, z];
        }
        if t >= self.t_b || !(h > 0.0) {
            return [self.drift(t) + self.delta, self.v_g, z, z];
        }
        let tau = (t - self.t_a) / h;
        let (b, g) = (step(tau), septic(tau));
        let dv = self.v_g - self.v_a;
        [
            self.drift(t) + self.delta * g[0],
            self.v_a + dv * b[0] + self.delta * (g[1] / h),
            dv * (b[1] / h) + self.delta * (g[2] / (h * h)),
            dv * (b[2] / (h * h)) + self.delta * (g[3] / (h * h * h)),
        ]
    }
}

/// A motion `q` carried by a moving frame `c` (see the module docs): `p = q + c`, `ṗ = q̇ + ċ`, …
#[derive(Debug, Clone, PartialEq)]
pub struct Superposed<M> {
    /// The motion in the frame.
    pub inner: M,
    /// The frame.
    pub frame: FrameBlend,
}

impl<M: Motion> Superposed<M> {
    /// `inner` carried by `frame`.
    pub fn new(inner: M, frame: FrameBlend) -> Self {
        Superposed { inner, frame }
    }
    /// The velocity at the start (m/s): the frame's, the inner motion starting at rest.
    pub fn start_velocity(&self) -> Vector3<f64> {
        self.frame.at(0.0)[1]
    }
    /// The velocity at the end (m/s).
    pub fn end_velocity(&self) -> Vector3<f64> {
        self.frame.at(self.inner.duration())[1]
    }
}

impl<M: Motion> Motion for Superposed<M> {
    fn task(&self) -> &PickPlace {
        self.inner.task()
    }
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    fn path_length(&self) -> f64 {
        self.inner.path_length()
    }
    fn piece_count(&self) -> usize {
        self.inner.piece_count()
    }
    fn piece_start(&self, i: usize) -> f64 {
        self.inner.piece_start(i)
    }
    fn piece_name(&self, i: usize) -> &str {
        self.inner.piece_name(i)
    }
    fn start_point(&self) -> Vector3<f64> {
        self.inner.start_point()
    }
    fn end_point(&self) -> Vector3<f64> {
        self.inner.end_point() + self.frame.at(self.inner.duration())[0]
    }
    fn start_state(&self) -> CartesianState {
        CartesianState { p: self.inner.start_point(), v: self.start_velocity(), a: Vector3::zeros() }
    }
    fn end_state(&self) -> CartesianState {
        CartesianState { p: self.end_point(), v: self.end_velocity(), a: Vector3::zeros() }
    }
    #[inline]
    fn state_within(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        let q = self.inner.state_within(t, cursor)?;
        let [c, v, a, _] = self.frame.at(t);
        Ok(CartesianState { p: q.p + c, v: q.v + v, a: q.a + a })
    }
    fn jerk_within(&self, t: f64, cursor: &mut Cursor) -> Result<Option<Vector3<f64>>> {
        let j = self.frame.at(t)[3];
        Ok(self.inner.jerk_within(t, cursor)?.map(|q| q + j))
    }
    fn arc_length_at(&self, t: f64) -> f64 {
        self.inner.arc_length_at(t)
    }
    fn segment_at(&self, t: f64) -> &'static str {
        self.inner.segment_at(t)
    }
    fn min_samples_per_piece(&self) -> usize {
        self.inner.min_samples_per_piece()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frame's velocity, acceleration and jerk are the derivatives of its displacement (central
    /// differences), all four are continuous through both ends of the blend, and the correction
    /// lands whole.
    #[test]
    fn the_frame_is_smooth_and_its_derivatives_agree() {
        let f = FrameBlend {
            v_a: Vector3::new(0.3, 0.0, 0.0),
            v_g: Vector3::new(0.0, -0.2, 0.0),
            t_a: 0.05,
            t_b: 0.25,
            delta: Vector3::new(1e-3, 2e-3, -1e-3),
        };
        let h = 1e-5;
        for k in 0..=300 {
            let t = 0.3 * k as f64 / 300.0 + 1e-7;
            if (t - f.t_a).abs() < 3.0 * h || (t - f.t_b).abs() < 3.0 * h {
                continue; // the difference would straddle the snap's step (checked for continuity below)
            }
            let [c0, v0, a0, j0] = f.at(t);
            let [cp, vp, ap, _] = f.at(t + h);
            let [cm, vm, am, _] = f.at(t - h);
            assert!(((cp - cm) / (2.0 * h) - v0).norm() < 1e-6, "v at {t}");
            assert!(((vp - vm) / (2.0 * h) - a0).norm() < 1e-5, "a at {t}");
            assert!(((ap - am) / (2.0 * h) - j0).norm() < 1e-3 * (1.0 + j0.norm()), "j at {t}");
            let _ = c0;
        }
        for t in [f.t_a, f.t_b] {
            let (l, r) = (f.at(t - 1e-9), f.at(t + 1e-9));
            for q in 0..4 {
                assert!((l[q] - r[q]).norm() < 1e-5 * (1.0 + l[q].norm()), "derivative {q} jumps at {t}");
            }
        }
        let end = f.at(1.0)[0];
        let expect = f.v_a * f.t_a + (f.v_a + f.v_g) * 0.5 * (f.t_b - f.t_a) + f.v_g * (1.0 - f.t_b) + f.delta;
        assert!((end - expect).norm() < 1e-12);
    }
}
