//! The timing law `s(t)` of a time-optimal plan and the motion it gives along the door path.
//!
//! The law is piecewise polynomial in time, one piece per grid stage: constant `s̈` (quadratic
//! `s`) for the bang-bang TOPP-RA profile, quintic pieces through `(s, ṡ, s̈)` at both ends for
//! the TOPP-RA law of [`super::topp`], and for the jerk-limited profile the septic Hermite
//! interpolant of `(s, ṡ, s̈, s⃛)` at both stage ends, which makes `s(t)` C² in time with the
//! jerk the profile's own at every node (it may jump there). The stage durations are the
//! profile's exact `∫ ds/√x(s)`, so the Hermite data are consistent and the septic follows it.
//!
//! Sampling is O(1) per tick with a [`ProfileCursor`] and allocates nothing.

use crate::error::{Error, Result};
use crate::motion::{CartesianState, Cursor, Motion};
use crate::task::door::{DoorCursor, DoorPath};
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;

/// A piecewise polynomial timing law `s(t)` on `[0, T]`, starting and ending at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingLaw {
    /// Piece start times; `times[P]` is the duration.
    times: Vec<f64>,
    /// `s(τ) = Σ c_k τ^k` on piece `k`, `τ` from the piece start.
    coeffs: Vec<[f64; 8]>,
}

/// Path position, speed, acceleration and jerk (m, m/s, m/s², m/s³).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathTime {
    /// Arc length s (m).
    pub s: f64,
    /// Path speed ṡ (m/s).
    pub sd: f64,
    /// Path acceleration s̈ (m/s²).
    pub sdd: f64,
    /// Path jerk s⃛ (m/s³).
    pub sddd: f64,
}

#[inline]
fn poly(c: &[f64; 8], t: f64) -> PathTime {
    let s = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * (c[5] + t * (c[6] + t * c[7]))))));
    let sd = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * (5.0 * c[5] + t * (6.0 * c[6] + t * 7.0 * c[7])))));
    let sdd = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * (20.0 * c[5] + t * (30.0 * c[6] + t * 42.0 * c[7]))));
    let sddd = 6.0 * c[3] + t * (24.0 * c[4] + t * (60.0 * c[5] + t * (120.0 * c[6] + t * 210.0 * c[7])));
    PathTime { s, sd, sdd, sddd }
}

/// The quintic with `s, ṡ, s̈` = `a` at τ = 0 and `b` at τ = h (the jerks are not matched).
fn quintic(a: PathTime, b: PathTime, h: f64) -> [f64; 8] {
    let d = b.s - a.s - a.sd * h - 0.5 * a.sdd * h * h;
    let e = b.sd - a.sd - a.sdd * h;
    let f = b.sdd - a.sdd;
    let (h2, h3) = (h * h, h * h * h);
    [
        a.s,
        a.sd,
        0.5 * a.sdd,
        (10.0 * d - 4.0 * e * h + 0.5 * f * h2) / h3,
        (-15.0 * d + 7.0 * e * h - f * h2) / (h3 * h),
        (6.0 * d - 3.0 * e * h + 0.5 * f * h2) / (h3 * h2),
        0.0,
        0.0,
    ]
}

/// The septic with `s, ṡ, s̈, s⃛` = `a` at τ = 0 and `b` at τ = h.
fn septic(a: PathTime, b: PathTime, h: f64) -> [f64; 8] {
    // What the cubic of `a` leaves at τ = h, in powers of h: d0 = Δs, d1 = h·Δṡ, d2 = h²·Δs̈,
    // d3 = h³·Δs⃛; the τ⁴…τ⁷ coefficients (times h^k) solve the 4×4 system of the end conditions.
    let (h2, h3) = (h * h, h * h * h);
    let d0 = b.s - a.s - a.sd * h - 0.5 * a.sdd * h2 - a.sddd * h3 / 6.0;
    let d1 = (b.sd - a.sd - a.sdd * h - 0.5 * a.sddd * h2) * h;
    let d2 = (b.sdd - a.sdd - a.sddd * h) * h2;
    let d3 = (b.sddd - a.sddd) * h3;
    let h4 = h2 * h2;
    [
        a.s,
        a.sd,
        0.5 * a.sdd,
        a.sddd / 6.0,
        (35.0 * d0 - 15.0 * d1 + 2.5 * d2 - d3 / 6.0) / h4,
        (-84.0 * d0 + 39.0 * d1 - 7.0 * d2 + 0.5 * d3) / (h4 * h),
        (70.0 * d0 - 34.0 * d1 + 6.5 * d2 - 0.5 * d3) / (h4 * h2),
        (-20.0 * d0 + 10.0 * d1 - 2.0 * d2 + d3 / 6.0) / (h4 * h3),
    ]
}

impl TimingLaw {
    /// The bang-bang law from `x_i = ṡ²` at the nodes `s_i`: constant `s̈ = (x_{i+1} − x_i)/(2Δ_i)`
    /// over stage `i`.
    pub fn bang_bang(s: &[f64], x: &[f64]) -> Result<Self> {
        let n = s.len() - 1;
        let mut times = Vec::with_capacity(n + 1);
        let mut coeffs = Vec::with_capacity(n);
        let mut t = 0.0;
        for i in 0..n {
            let (v0, v1) = (x[i].max(0.0).sqrt(), x[i + 1].max(0.0).sqrt());
            let h = 2.0 * (s[i + 1] - s[i]) / (v0 + v1);
            check_stage(i, h)?;
            times.push(t);
            // Exact end speed: the acceleration over the stage is (v1 − v0)/h.
            coeffs.push([s[i], v0, 0.5 * (v1 - v0) / h, 0.0, 0.0, 0.0, 0.0, 0.0]);
            t += h;
        }
        times.push(t);
        Ok(TimingLaw { times, coeffs })
    }

    /// The C² law of the jerk stage's profile ([`super::jerk`]): over each interior stage `x = ṡ²`
    /// the cubic Hermite interpolant of `x_i, x_{i+1}` with the slopes `x' = 2u` ([`stage_x`]),
    /// over the first and the last constant-jerk arcs `s ∝ t³`. Each piece is the septic Hermite
    /// interpolant of `(s, ṡ, s̈, s⃛)` at its ends (`s⃛ = u'·ṡ`, `u' = x''/2` of the stage at each
    /// end); the stage durations are the exact `∫ ds/√x(s)` of the profile (8-point
    /// Gauss-Legendre on the interior stages, `3Δ/ṡ` on the end arcs), so that the septic follows
    /// it.
    pub fn hermite(s: &[f64], x: &[f64], u: &[f64]) -> Result<Self> {
        let n = s.len() - 1;
        let mut times = Vec::with_capacity(n + 1);
        let mut coeffs = Vec::with_capacity(n);
        let mut t = 0.0;
        for i in 0..n {
            let d = s[i + 1] - s[i];
            let (v0, v1) = (x[i].max(0.0).sqrt(), x[i + 1].max(0.0).sqrt());
            let mut a = PathTime { s: s[i], sd: v0, sdd: u[i], sddd: 0.0 };
            let mut b = PathTime { s: s[i + 1], sd: v1, sdd: u[i + 1], sddd: 0.0 };
            if i == 0 || i + 1 == n {
                // The end arc s ∝ t³ from rest, or (L − s) ∝ (T − t)³ to rest: the constant jerk
                // 2x^{3/2}/(9d²) > 0 on both (s̈ rises to or from zero).
                let v = if i == 0 { v1 } else { v0 };
                let j = 2.0 * v * v * v / (9.0 * d * d);
                (a.sddd, b.sddd) = (j, j);
            } else {
                // u' = x''/2 of the cubic Hermite x at both ends.
                let chord = 3.0 * (x[i + 1] - x[i]) / (d * d);
                a.sddd = (chord - (4.0 * u[i] + 2.0 * u[i + 1]) / d) * v0;
                b.sddd = ((2.0 * u[i] + 4.0 * u[i + 1]) / d - chord) * v1;
            }
            let h = profile_stage_time(s, x, u, i);
            check_stage(i, h)?;
            times.push(t);
            coeffs.push(septic(a, b, h));
            t += h;
        }
        times.push(t);
        Ok(TimingLaw { times, coeffs })
    }

    /// The law of quintic pieces through the path states `ends[k]` (start) and `ends[k + 1]`
    /// (end) of each piece, with piece durations `h`; `left[k]` is the acceleration at the end of
    /// piece `k - 1` where it differs from the start of piece `k` (a switch of a bang-bang arc).
    pub fn quintics(ends: &[PathTime], left: &[f64], h: &[f64]) -> Result<Self> {
        let n = h.len();
        let mut times = Vec::with_capacity(n + 1);
        let mut coeffs = Vec::with_capacity(n);
        let mut t = 0.0;
        for i in 0..n {
            check_stage(i, h[i])?;
            times.push(t);
            coeffs.push(quintic(ends[i], PathTime { sdd: left[i + 1], ..ends[i + 1] }, h[i]));
            t += h[i];
        }
        times.push(t);
        Ok(TimingLaw { times, coeffs })
    }

    /// The same law run `k` times slower: `s_k(t) = s(t/k)` (velocity /k, acceleration /k²,
    /// jerk /k³).
    pub fn stretched(&self, k: f64) -> Self {
        let times = self.times.iter().map(|t| t * k).collect();
        let coeffs = self
            .coeffs
            .iter()
            .map(|c| {
                let mut out = *c;
                let mut f = 1.0;
                for v in out.iter_mut().skip(1) {
                    f /= k;
                    *v *= f;
                }
                out
            })
            .collect();
        TimingLaw { times, coeffs }
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
    /// Number of pieces.
    pub fn pieces(&self) -> usize {
        self.coeffs.len()
    }
    /// Piece start times and, last, the duration: where the jerk may jump.
    pub fn breakpoints(&self) -> &[f64] {
        &self.times
    }
    /// The state at local time `tau` of piece `k` (for sampling each piece separately).
    pub fn on_piece(&self, k: usize, tau: f64) -> PathTime {
        poly(&self.coeffs[k], tau)
    }
    /// Duration of piece `k`.
    pub fn piece_duration(&self, k: usize) -> f64 {
        self.times[k + 1] - self.times[k]
    }

    /// The state at time `t` (clamped to `[0, T]`; at rest outside), resuming from `piece`.
    #[inline]
    pub fn at(&self, t: f64, piece: &mut usize) -> PathTime {
        let n = self.coeffs.len();
        if !(t > 0.0) {
            *piece = 0;
            return PathTime { s: self.coeffs[0][0], ..Default::default() };
        }
        if t >= self.duration() {
            *piece = n - 1;
            let end = poly(&self.coeffs[n - 1], self.piece_duration(n - 1));
            return PathTime { s: end.s, ..Default::default() };
        }
        let mut k = (*piece).min(n - 1);
        if self.times[k] > t {
            // Backwards in time: binary search.
            k = self.times[..n].partition_point(|&x| x <= t).saturating_sub(1);
        }
        while k + 1 < n && self.times[k + 1] <= t {
            k += 1;
            if k + 8 < n && self.times[k + 8] <= t {
                k = self.times[..n].partition_point(|&x| x <= t).saturating_sub(1);
                break;
            }
        }
        *piece = k;
        poly(&self.coeffs[k], t - self.times[k])
    }
}

/// `x` at `σ` into a stage of length `d` of the jerk stage's profile: the cubic Hermite
/// interpolant of `x` from `x[0]` to `x[1]` with the slopes `x' = 2u[0]`, `2u[1]` (so `u = x'/2`
/// is quadratic; with `x[1] − x[0] = d(u[0] + u[1])` it is linear and `x` quadratic).
#[inline]
pub fn stage_x(d: f64, x: [f64; 2], u: [f64; 2], sigma: f64) -> f64 {
    let t = sigma / d;
    let (t2, t3) = (t * t, t * t * t);
    x[0] * (2.0 * t3 - 3.0 * t2 + 1.0) + x[1] * (3.0 * t2 - 2.0 * t3) + 2.0 * d * (u[0] * (t3 - 2.0 * t2 + t) + u[1] * (t3 - t2))
}

/// The duration of stage `i` of the jerk stage's profile (`x`, `u` at the nodes `s`, as
/// [`TimingLaw::hermite`] reads them): `3Δ/ṡ` on the two end arcs (`s ∝ t³`), the exact
/// `∫ ds/√x` of [`stage_x`] on the others; infinite where `x` is not positive.
pub fn profile_stage_time(s: &[f64], x: &[f64], u: &[f64], i: usize) -> f64 {
    let n = s.len() - 1;
    let d = s[i + 1] - s[i];
    if i == 0 || i + 1 == n {
        3.0 * d / x[if i == 0 { 1 } else { n - 1 }].max(0.0).sqrt()
    } else {
        stage_time(d, [x[i], x[i + 1]], [u[i], u[i + 1]]).unwrap_or(f64::INFINITY)
    }
}

/// `∫₀^d dσ/√x(σ)` for the stage profile of [`stage_x`], by 8-point Gauss-Legendre; `None` if
/// `x` is not positive at a Gauss point.
pub fn stage_time(d: f64, x: [f64; 2], u: [f64; 2]) -> Option<f64> {
    const X: [f64; 4] = [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
    const W: [f64; 4] = [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];
    let mut acc = 0.0;
    for (g, w) in X.iter().zip(W.iter()) {
        for g in [*g, -*g] {
            let v = stage_x(d, x, u, 0.5 * d * (1.0 + g));
            if !(v > 0.0) {
                return None;
            }
            acc += w / v.sqrt();
        }
    }
    Some(0.5 * d * acc)
}

fn check_stage(i: usize, h: f64) -> Result<()> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidTask(format!(
            "the time-optimal profile stops on the path at stage {i} (stage duration {h} s): a limit holds the speed at zero there"
        )))
    }
}

/// Where the last sample of an [`OptimalMotion`] was.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ProfileCursor {
    piece: usize,
    door: DoorCursor,
}

/// A sample of an [`OptimalMotion`]: the TCP state (m, m/s, m/s², m/s³) and the path state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionState {
    /// TCP position (m).
    pub p: Vector3<f64>,
    /// TCP velocity (m/s).
    pub v: Vector3<f64>,
    /// TCP acceleration (m/s²).
    pub a: Vector3<f64>,
    /// TCP jerk (m/s³).
    pub j: Vector3<f64>,
    /// The path state s, ṡ, s̈, s⃛.
    pub path: PathTime,
}

/// A timing law along a door path: the time-optimal motion.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalMotion {
    task: PickPlace,
    path: DoorPath,
    law: TimingLaw,
    /// The door segment of each piece: every piece lies on one segment (the segment joints are
    /// grid nodes), and is evaluated on it, so that p''' jumps exactly at a piece boundary.
    segments: Vec<u8>,
}

impl OptimalMotion {
    /// The motion along `path` with timing `law`.
    pub fn new(task: PickPlace, path: DoorPath, law: TimingLaw) -> Self {
        let segments = (0..law.pieces())
            .map(|k| {
                let (a, b) = (law.on_piece(k, 0.0).s, law.on_piece(k, law.piece_duration(k)).s);
                path.segment_at(0.5 * (a + b)) as u8
            })
            .collect();
        OptimalMotion { task, path, law, segments }
    }
    /// Cycle time `T` (s).
    pub fn duration(&self) -> f64 {
        self.law.duration()
    }
    /// Path length `L` (m).
    pub fn path_length(&self) -> f64 {
        self.path.length()
    }
    /// The geometry.
    pub fn path(&self) -> &DoorPath {
        &self.path
    }
    /// The timing law.
    pub fn law(&self) -> &TimingLaw {
        &self.law
    }
    /// The same motion `k` times slower.
    pub fn stretched(&self, k: f64) -> Self {
        OptimalMotion { task: self.task, path: self.path, law: self.law.stretched(k), segments: self.segments.clone() }
    }
    /// The times where the timing law changes piece (piece starts and the end): the jerk may
    /// jump there; the exact-extremes search samples every piece separately.
    pub fn breakpoints(&self) -> &[f64] {
        self.law.breakpoints()
    }

    /// The state at time `t`: at rest on the pick point before 0 and on the place point after `T`.
    /// NaN is an error. No allocation.
    #[inline]
    pub fn at_time_with(&self, t: f64, cursor: &mut ProfileCursor) -> Result<MotionState> {
        if t.is_nan() {
            return Err(Error::InvalidInput("time must not be NaN".to_string()));
        }
        let st = self.law.at(t, &mut cursor.piece);
        Ok(self.state(cursor.piece, st, &mut cursor.door))
    }

    /// As [`at_time_with`](Self::at_time_with) with a fresh cursor.
    pub fn at_time(&self, t: f64) -> Result<MotionState> {
        self.at_time_with(t, &mut ProfileCursor::default())
    }

    /// The path point at arc length `s` of piece `piece`, on the piece's segment.
    #[inline(always)]
    fn eval<const D3: bool>(&self, piece: usize, s: f64, door: &mut DoorCursor) -> crate::task::door::PathPoint {
        let seg = self.segments.get(piece).map_or_else(|| self.path.segment_at(s), |&g| g as usize);
        let local = s - self.path.joints()[seg];
        if D3 {
            self.path.eval_on(seg, local, door)
        } else {
            self.path.eval_on_no_d3(seg, local, door)
        }
    }

    /// The TCP state for a path state on piece `piece`: `v = p'ṡ`, `a = p''ṡ² + p's̈`, `j = p'''ṡ³ + 3p''ṡs̈ + p's⃛`.
    #[inline]
    pub fn state(&self, piece: usize, st: PathTime, door: &mut DoorCursor) -> MotionState {
        let q = self.eval::<true>(piece, st.s, door);
        let (v, a) = (st.sd, st.sdd);
        MotionState {
            p: q.p,
            v: q.d1 * v,
            a: q.d2 * (v * v) + q.d1 * a,
            j: q.d3 * (v * v * v) + q.d2 * (3.0 * v * a) + q.d1 * st.sddd,
            path: st,
        }
    }
}

/// One door-path segment of an [`OptimalMotion`] and when the motion runs along it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSpan {
    /// The segment's name, e.g. `"B-C"`.
    pub name: &'static str,
    /// True for a PH corner.
    pub curved: bool,
    /// When the motion enters it (s).
    pub start_time: f64,
    /// When it leaves it (s).
    pub end_time: f64,
    /// Its arc length (m).
    pub length: f64,
    /// Path speed on entry (m/s).
    pub start_speed: f64,
    /// Path speed on exit (m/s).
    pub end_speed: f64,
}

impl OptimalMotion {
    /// The door-path segments with the times the motion enters and leaves them (s(t) is
    /// non-decreasing, so each crossing time is found by bisection to 1e-12 of the duration).
    pub fn segments(&self) -> Vec<SegmentSpan> {
        let joints = self.path.joints();
        let time_at = |s_target: f64| -> f64 {
            let (mut lo, mut hi) = (0.0, self.duration());
            for _ in 0..64 {
                let mid = 0.5 * (lo + hi);
                if self.law.at(mid, &mut 0).s < s_target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        };
        let mut out = Vec::with_capacity(joints.len().saturating_sub(1));
        for k in 0..joints.len() - 1 {
            let (t0, t1) = (
                if k == 0 { 0.0 } else { time_at(joints[k]) },
                if k + 2 == joints.len() { self.duration() } else { time_at(joints[k + 1]) },
            );
            out.push(SegmentSpan {
                name: self.path.names()[k],
                curved: self.path.is_curved(k),
                start_time: t0,
                end_time: t1,
                length: joints[k + 1] - joints[k],
                start_speed: self.law.at(t0, &mut 0).sd,
                end_speed: self.law.at(t1, &mut 0).sd,
            });
        }
        out
    }
}

/// The time-optimal motion is a [`Motion`]: its pieces are the timing law's (one per grid stage),
/// each a polynomial in time, so every joint quantity is smooth inside a piece.
impl Motion for OptimalMotion {
    fn task(&self) -> &PickPlace {
        &self.task
    }
    fn duration(&self) -> f64 {
        self.law.duration()
    }
    fn path_length(&self) -> f64 {
        self.path.length()
    }
    fn piece_count(&self) -> usize {
        self.law.pieces().max(1)
    }
    fn piece_start(&self, i: usize) -> f64 {
        self.law.breakpoints()[i.min(self.law.pieces().saturating_sub(1))]
    }
    fn piece_name(&self, i: usize) -> &str {
        let k = i.min(self.law.pieces().saturating_sub(1));
        self.path.name_at(self.law.on_piece(k, 0.0).s)
    }
    fn min_samples_per_piece(&self) -> usize {
        // A stage of a few hundred is a low-degree polynomial in time: a handful of samples each.
        8
    }
    /// The sampling path of streams and exports: position, velocity and acceleration only (no
    /// third path derivative, no jerk).
    #[inline]
    fn state_within(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        let st = self.law.at(t, &mut cursor.piece);
        let mut door = DoorCursor::new(cursor.segment, cursor.gamma);
        let q = self.eval::<false>(cursor.piece, st.s, &mut door);
        (cursor.segment, cursor.gamma) = door.parts();
        Ok(CartesianState { p: q.p, v: q.d1 * st.sd, a: q.d2 * (st.sd * st.sd) + q.d1 * st.sdd })
    }
    fn jerk_within(&self, t: f64, cursor: &mut Cursor) -> Result<Option<Vector3<f64>>> {
        let mut pc = ProfileCursor { piece: cursor.piece, door: DoorCursor::new(cursor.segment, cursor.gamma) };
        let s = OptimalMotion::at_time_with(self, t, &mut pc)?;
        Ok(Some(s.j))
    }
    fn arc_length_at(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        self.law.at(t, &mut 0).s
    }
    fn segment_at(&self, t: f64) -> &'static str {
        self.path.name_at(self.arc_length_at(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planners::optimal::{plan_time_optimal, OptimalOptions};
    use crate::planners::AnyMotion;
    use crate::{DeltaRobot, JointLimits, Limits};

    /// A small deterministic generator for the tests' random data.
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The septic meets `s, ṡ, s̈, s⃛` at both ends (random data over six orders of magnitude of
    /// the piece duration), and the quintic `s, ṡ, s̈`.
    #[test]
    fn the_hermite_pieces_meet_their_end_conditions() {
        let mut seed = 7;
        for _ in 0..200 {
            // The ends of a random polynomial motion of degree 6 over a piece of 10 µs to 0.1 s.
            let h = 10f64.powf(-5.0 + 4.0 * lcg(&mut seed));
            let mut r = || 2.0 * lcg(&mut seed) - 1.0;
            let c = [r(), 1.0 + r().abs(), 5.0 * r(), 200.0 * r(), 1e4 * r(), 1e5 * r(), 1e6 * r(), 0.0];
            let (a, b) = (poly(&c, 0.0), poly(&c, h));
            for (c, jerk) in [(septic(a, b, h), true), (quintic(a, b, h), false)] {
                for (at, want) in [(poly(&c, 0.0), a), (poly(&c, h), b)] {
                    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * (1.0 + y.abs());
                    assert!(close(at.s, want.s) && close(at.sd, want.sd) && close(at.sdd, want.sdd), "{at:?} vs {want:?} (h = {h})");
                    assert!(!jerk || close(at.sddd, want.sddd), "{at:?} vs {want:?} (h = {h})");
                }
            }
        }
    }

    /// The stage profile is the cubic Hermite interpolant of `x` with the slopes `2u`: its ends
    /// and end slopes (central differences), and its time (8-point Gauss-Legendre) within 2e-7
    /// of a 20 000-step midpoint sum where x varies by less than 4x over the stage.
    #[test]
    fn the_stage_profile_has_its_ends_and_slopes_and_its_time() {
        let mut seed = 11;
        for _ in 0..100 {
            let d = 1e-4 + 3e-3 * lcg(&mut seed);
            let x = [0.5 + 4.0 * lcg(&mut seed), 0.5 + 4.0 * lcg(&mut seed)];
            let u = [40.0 * lcg(&mut seed) - 20.0, 40.0 * lcg(&mut seed) - 20.0];
            let f = |sig: f64| stage_x(d, x, u, sig);
            assert!((f(0.0) - x[0]).abs() < 1e-12 && (f(d) - x[1]).abs() < 1e-12);
            // Central differences with one Richardson step: exact for a cubic but for rounding.
            let diff = |at: f64, e: f64| (f(at + e) - f(at - e)) / (2.0 * e);
            for (at, want) in [(0.0, u[0]), (d, u[1])] {
                let slope = (4.0 * diff(at, 0.005 * d) - diff(at, 0.01 * d)) / 3.0;
                assert!((slope / 2.0 - want).abs() < 1e-6 * (1.0 + want.abs()), "u {} vs {want}", slope / 2.0);
            }
            // Where x varies by less than 4x over the stage (as in a plan away from rest).
            if (0..=100).all(|k| f(d * k as f64 / 100.0) > 0.25 * x[0].max(x[1])) {
                let m = 20_000;
                let sum: f64 = (0..m).map(|k| d / m as f64 / f(d * (k as f64 + 0.5) / m as f64).sqrt()).sum();
                let t = stage_time(d, x, u).unwrap();
                assert!((t / sum - 1.0).abs() < 2e-7, "{t} vs {sum}");
            }
        }
    }

    /// The law of a jerk-limited plan follows the jerk stage's profile between the nodes: at
    /// 50 points of every interior piece, `ṡ²` is the cubic Hermite `x` of the piece's end states
    /// at the law's own `s` (the septic in time and the cubic in arc length are two descriptions
    /// of one motion), and `s⃛` at both ends is `u'·ṡ` of that cubic.
    #[test]
    fn the_jerk_law_follows_its_profile() {
        let task = PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap();
        let lim = Limits::joint(JointLimits::symmetric(1.5, 4.0, 70.0).unwrap().with_jerk(2000.0).unwrap()).unwrap();
        let AnyMotion::Optimal(m) = plan_time_optimal(&task, &DeltaRobot::paper(), &lim, &OptimalOptions::default()).unwrap().motion else {
            panic!("the time-optimal profile is faster than the slowed paper plan here")
        };
        let law = m.law();
        let n = law.pieces();
        let mut worst = 0.0f64;
        for k in 1..n - 1 {
            let h = law.piece_duration(k);
            let (a, b) = (law.on_piece(k, 0.0), law.on_piece(k, h));
            let d = b.s - a.s;
            let (x, u) = ([a.sd * a.sd, b.sd * b.sd], [a.sdd, b.sdd]);
            for j in 1..50 {
                let st = law.on_piece(k, h * j as f64 / 50.0);
                let want = stage_x(d, x, u, st.s - a.s);
                worst = worst.max((st.sd * st.sd / want - 1.0).abs());
            }
            // u' = x''/2 of the cubic at both ends.
            let chord = 3.0 * (x[1] - x[0]) / (d * d);
            let (du0, du1) = (chord - (4.0 * u[0] + 2.0 * u[1]) / d, (2.0 * u[0] + 4.0 * u[1]) / d - chord);
            assert!((a.sddd - du0 * a.sd).abs() <= 1e-6 * (1.0 + a.sddd.abs()), "piece {k}: {} vs {}", a.sddd, du0 * a.sd);
            assert!((b.sddd - du1 * b.sd).abs() <= 1e-6 * (1.0 + b.sddd.abs()), "piece {k}: {} vs {}", b.sddd, du1 * b.sd);
        }
        assert!(worst < 1e-5, "ṡ² off the profile by {worst:e}");
    }

    /// The `Motion` sampling path (p, v, a without the third derivative) is the full state's p, v,
    /// a, forwards with a resumed cursor and backwards.
    #[test]
    fn motion_sampling_equals_the_full_state() {
        let task = PickPlace::new(Vector3::new(-0.12, 0.03, -0.78), Vector3::new(0.1, -0.02, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap();
        let lim = Limits::joint(JointLimits::symmetric(1.5, 4.0, 70.0).unwrap().with_jerk(8000.0).unwrap()).unwrap();
        let AnyMotion::Optimal(m) =
            plan_time_optimal(&task, &DeltaRobot::paper(), &lim, &OptimalOptions { nodes: 120, ..Default::default() }).unwrap().motion
        else {
            panic!("the time-optimal profile is faster than the slowed paper plan here")
        };
        let n = 2000;
        let times: Vec<f64> = (0..=n)
            .map(|k| m.duration() * k as f64 / n as f64)
            .chain((0..=n).rev().map(|k| m.duration() * k as f64 / n as f64 * 0.999))
            .collect();
        let mut cur = Cursor::default();
        for &t in &times {
            let a = Motion::at_time_with(&m, t, &mut cur).unwrap();
            let b = m.at_time(t).unwrap();
            for (x, y) in [(a.p, b.p), (a.v, b.v), (a.a, b.a)] {
                assert!((x - y).norm() <= 1e-12 * (1.0 + y.norm()), "t = {t}: {x} vs {y}");
            }
        }
        assert!(Motion::at_time_with(&m, f64::NAN, &mut cur).is_err());
    }
}
