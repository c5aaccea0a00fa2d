//! Exact extremes of the joint quantities over a motion, and the limit usage computed from them.
//!
//! **The guarantee.** Every reported maximum and minimum is within 1e-6 relative (of the channel's
//! largest magnitude, or absolute 1e-9 for a channel that stays near zero) of the true extreme over
//! the whole motion, whatever the piece durations: a phase of a microsecond or a p1 of a thousand
//! does not hide its peak. The property tests in `tests/extremes_props.rs` check it against dense
//! sampling over random tasks, short phases and extreme p1 included.
//!
//! **How.** Each piece of the motion (a phase of the paper's laws, inside which every joint quantity
//! is smooth in time) is sampled on its own, with at least [`MIN_SAMPLES_PER_PIECE`] points, more at
//! high controller rates (one per tick, up to [`MAX_SAMPLES_PER_PIECE`]), both piece ends included
//! (where the jerk of the paper's laws jumps and a quantity can peak at a kink). Every sampled local
//! extreme of every channel that could still beat the channel's best value by more than 1e-7 of
//! the channel's largest magnitude (its sample plus eight times the parabolic bound of its
//! neighbours) is then refined by Brent's method between its neighbouring samples, inside its
//! piece; a local extreme sampled at a piece end that the channel still rises into (one probe 1e-5
//! of the bracket inside) is taken as it is, without the search. Nothing is stored per tick: the samples stream through a
//! three-sample window and only the sampled local extremes are kept, so the memory used does not
//! grow with the rate.

use crate::dynamics::DeltaDynamics;
use crate::error::Result;
use crate::kinematics::{DeltaRobot, JointState};
use crate::limits::{Extreme, JointLimits, Margin, Quantity};
use crate::motion::{Cursor, Motion};

/// Fewest samples in any piece.
pub const MIN_SAMPLES_PER_PIECE: usize = 64;
/// Most samples in any piece, whatever the rate: denser sampling adds nothing to the refined result.
pub const MAX_SAMPLES_PER_PIECE: usize = 4096;

/// Values of every quantity of every joint at one time: `[quantity index][joint index]`.
pub type Channels = [[f64; 3]; Quantity::COUNT];

/// The maxima and minima of the joint quantities over a motion, and when they occur.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointExtremes {
    /// `max[quantity index][joint index]`.
    max: [[Extreme; 3]; Quantity::COUNT],
    /// `min[quantity index][joint index]`.
    min: [[Extreme; 3]; Quantity::COUNT],
    /// Which quantities were computed.
    present: [bool; Quantity::COUNT],
}

impl JointExtremes {
    /// `(max, min)` per joint of `quantity`, if it was computed.
    pub fn get(&self, quantity: Quantity) -> Option<(&[Extreme; 3], &[Extreme; 3])> {
        let q = quantity.index();
        self.present[q].then(|| (&self.max[q], &self.min[q]))
    }
    /// The maximum of `quantity` of joint index `joint` (0-2); panics-free: `None` if not computed.
    pub fn max(&self, quantity: Quantity, joint: usize) -> Option<Extreme> {
        self.get(quantity).and_then(|(mx, _)| mx.get(joint).copied())
    }
    /// The minimum of `quantity` of joint index `joint` (0-2), if computed.
    pub fn min(&self, quantity: Quantity, joint: usize) -> Option<Extreme> {
        self.get(quantity).and_then(|(_, mn)| mn.get(joint).copied())
    }
    /// No quantity computed (a placeholder until the extremes are known).
    pub fn none() -> Self {
        let e = Extreme { value: f64::NAN, time: f64::NAN };
        JointExtremes { max: [[e; 3]; Quantity::COUNT], min: [[e; 3]; Quantity::COUNT], present: [false; Quantity::COUNT] }
    }
    /// The extremes of the same motion stretched uniformly in time, `t → k·t` (`k > 0`): θ stays,
    /// θ̇ scales by 1/k, θ̈ by 1/k², θ⃛ by 1/k³, the times by k. `None` when torque is present
    /// (its gravity part does not scale) or `k` is not a finite number > 0.
    pub fn stretched(&self, k: f64) -> Option<Self> {
        if self.present[Quantity::Torque.index()] || !(k.is_finite() && k > 0.0) {
            return None;
        }
        let mut out = *self;
        for (q, order) in [(Quantity::Velocity, 1), (Quantity::Acceleration, 2), (Quantity::Jerk, 3), (Quantity::Position, 0)] {
            let f = k.powi(-order);
            for e in out.max[q.index()].iter_mut().chain(out.min[q.index()].iter_mut()) {
                *e = Extreme { value: e.value * f, time: e.time * k };
            }
        }
        Some(out)
    }
}

/// The joint position, velocity and acceleration channels of a joint state.
#[inline]
pub fn kinematic_channels(s: &JointState) -> Channels {
    let mut c = [[0.0; 3]; Quantity::COUNT];
    c[Quantity::Position.index()] = s.theta.into();
    c[Quantity::Velocity.index()] = s.omega.into();
    c[Quantity::Acceleration.index()] = s.alpha.into();
    c
}

/// The exact extremes of θ, θ̇, θ̈ of `motion` on `robot` (see the module docs for the guarantee).
/// `rate_hz` is the controller rate: pieces longer than [`MIN_SAMPLES_PER_PIECE`] ticks are sampled
/// at least once per tick.
pub fn joint_extremes<M: Motion + ?Sized>(motion: &M, robot: &DeltaRobot, rate_hz: f64) -> Result<JointExtremes> {
    joint_extremes_for(motion, robot, None, false, rate_hz)
}

/// The exact extremes of θ, θ̇, θ̈ and, with `dynamics`, the motor torques of `motion` on `robot`.
pub fn joint_extremes_with<M: Motion + ?Sized>(
    motion: &M,
    robot: &DeltaRobot,
    dynamics: Option<&DeltaDynamics>,
    rate_hz: f64,
) -> Result<JointExtremes> {
    joint_extremes_for(motion, robot, dynamics, false, rate_hz)
}

/// The exact extremes of θ, θ̇, θ̈, with `jerk` the joint jerk θ⃛ and with `dynamics` the motor
/// torques. The jerk is the kinematics' closed form (`DeltaRobot::joint_jerk`) where the motion
/// knows its Cartesian jerk ([`Motion::jerk_at`]), else a fourth-order central difference of θ̈
/// inside the piece (one-sided at its ends, relative step 1e-4 of the piece).
pub fn joint_extremes_for<M: Motion + ?Sized>(
    motion: &M,
    robot: &DeltaRobot,
    dynamics: Option<&DeltaDynamics>,
    jerk: bool,
    rate_hz: f64,
) -> Result<JointExtremes> {
    let present = [true, true, true, jerk, dynamics.is_some()];
    extremes_of(motion, rate_hz, present, |t, cur| channels(motion, robot, dynamics, jerk, t, cur))
}

/// Every channel of `motion` at `t`.
fn channels<M: Motion + ?Sized>(
    motion: &M,
    robot: &DeltaRobot,
    dynamics: Option<&DeltaDynamics>,
    jerk: bool,
    t: f64,
    cur: &mut Cursor,
) -> Result<Channels> {
    let c = motion.at_time_with(t, cur)?;
    let s = robot.joint_motion(&c.p, &c.v, &c.a).map_err(|e| motion.at_context(e, t))?;
    let mut ch = kinematic_channels(&s);
    if let Some(d) = dynamics {
        ch[Quantity::Torque.index()] = d.torques_with_joints(robot, &c.p, &c.a, &s).map_err(|e| motion.at_context(e, t))?.into();
    }
    if jerk {
        ch[Quantity::Jerk.index()] = match motion.jerk_at(t, &mut Cursor::default())? {
            Some(j) => robot.joint_jerk(&c.p, &c.v, &c.a, &j).map_err(|e| motion.at_context(e, t))?.d3.into(),
            None => numeric_jerk(motion, robot, t)?,
        };
    }
    Ok(ch)
}

/// θ⃛ at `t` by differentiating θ̈ inside the piece that holds `t`: a five-point central difference,
/// or a one-sided four-point one within two steps of the piece's ends.
fn numeric_jerk<M: Motion + ?Sized>(motion: &M, robot: &DeltaRobot, t: f64) -> Result<[f64; 3]> {
    let i = motion.piece_index(t);
    let (a, b) = (motion.piece_start(i), motion.piece_end(i));
    let h = 1e-4 * (b - a).max(f64::MIN_POSITIVE);
    let alpha = |x: f64| -> Result<nalgebra::Vector3<f64>> { Ok(motion.joint_at(robot, x, &mut Cursor::default())?.alpha) };
    let d = if t - 2.0 * h >= a && t + 2.0 * h <= b {
        (alpha(t - 2.0 * h)? - alpha(t - h)? * 8.0 + alpha(t + h)? * 8.0 - alpha(t + 2.0 * h)?) / (12.0 * h)
    } else if t + 3.0 * h <= b {
        (alpha(t)? * -11.0 + alpha(t + h)? * 18.0 - alpha(t + 2.0 * h)? * 9.0 + alpha(t + 3.0 * h)? * 2.0) / (6.0 * h)
    } else {
        let t = t.min(b);
        (alpha(t)? * 11.0 - alpha(t - h)? * 18.0 + alpha(t - 2.0 * h)? * 9.0 - alpha(t - 3.0 * h)? * 2.0) / (6.0 * h)
    };
    Ok(d.into())
}

/// The most-used limit of `motion` on `robot` (from the exact extremes).
pub fn peak_usage<M: Motion + ?Sized>(motion: &M, robot: &DeltaRobot, limits: &JointLimits, rate_hz: f64) -> Result<Margin> {
    peak_usage_with(motion, robot, None, limits, rate_hz, true)
}

/// The most-used limit, torque included when `dynamics` is given and jerk when `limits` has a jerk
/// limit. With `refine = false`, from the sampled extremes only: a lower bound of the true usage.
pub fn peak_usage_with<M: Motion + ?Sized>(
    motion: &M,
    robot: &DeltaRobot,
    dynamics: Option<&DeltaDynamics>,
    limits: &JointLimits,
    rate_hz: f64,
    refine: bool,
) -> Result<Margin> {
    let jerk = limits.get(Quantity::Jerk).is_some();
    let present = [true, true, true, jerk, dynamics.is_some()];
    let eval = |t: f64, cur: &mut Cursor| channels(motion, robot, dynamics, jerk, t, cur);
    let ex = if refine { extremes_of(motion, rate_hz, present, eval)? } else { sampled_extremes_of(motion, rate_hz, present, eval)? };
    limits.peak(&ex)
}

/// Every margin of `limits` (jerk and torque included as the limits and `dynamics` ask).
pub fn margins_with<M: Motion + ?Sized>(
    motion: &M,
    robot: &DeltaRobot,
    dynamics: Option<&DeltaDynamics>,
    limits: &JointLimits,
    rate_hz: f64,
) -> Result<Vec<Margin>> {
    let jerk = limits.get(Quantity::Jerk).is_some();
    limits.margins(&joint_extremes_for(motion, robot, dynamics, jerk, rate_hz)?)
}

/// A sampled local maximum of one channel, waiting to be refined.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    /// 0 for a maximum, 1 for a minimum (signed: `-value`).
    side: usize,
    q: usize,
    j: usize,
    /// The bracket between the neighbouring samples, inside one piece.
    lo: f64,
    hi: f64,
    /// The sample that holds the sampled value: `lo` or `hi` for a maximum at an end of the
    /// bracket, else the middle sample.
    at: f64,
    /// The sampled value (signed).
    value: f64,
    /// How far above `value` the channel can rise inside the bracket: eight times the parabolic
    /// bound `|Δ²|/8` of three equally spaced samples, plus round-off.
    gain: f64,
}

/// The extremes of the `present` channels of `eval` over `motion`.
///
/// Every piece is sampled on its own (see the module docs); each sampled local maximum of each
/// channel (and each side) becomes a [`Candidate`]; then, channel by channel, candidates are refined
/// by Brent's method in order of their upper bound `value + gain` for as long as that bound can still
/// beat the channel's best value. Memory grows with the number of sampled local maxima, never with
/// the rate.
pub fn extremes_of<M, F>(motion: &M, rate_hz: f64, present: [bool; Quantity::COUNT], eval: F) -> Result<JointExtremes>
where
    M: Motion + ?Sized,
    F: Fn(f64, &mut Cursor) -> Result<Channels>,
{
    search(motion, rate_hz, present, eval, true)
}

/// The sampled extremes only, without refinement: each is attained, so a maximum here is a lower
/// bound of the true maximum (and a minimum an upper bound of the true minimum). A usage above 1
/// here proves a limit broken at a sixth of the cost of the exact search.
pub fn sampled_extremes_of<M, F>(motion: &M, rate_hz: f64, present: [bool; Quantity::COUNT], eval: F) -> Result<JointExtremes>
where
    M: Motion + ?Sized,
    F: Fn(f64, &mut Cursor) -> Result<Channels>,
{
    search(motion, rate_hz, present, eval, false)
}

fn search<M, F>(motion: &M, rate_hz: f64, present: [bool; Quantity::COUNT], eval: F, refine: bool) -> Result<JointExtremes>
where
    M: Motion + ?Sized,
    F: Fn(f64, &mut Cursor) -> Result<Channels>,
{
    // Only the rate is checked: each piece takes at most MAX_SAMPLES_PER_PIECE samples, whatever
    // the motion's length.
    crate::motion::check_rate(rate_hz)?;
    let none = Extreme { value: f64::NAN, time: 0.0 };
    let mut best = [[[Extreme { value: f64::NEG_INFINITY, time: 0.0 }; 3]; Quantity::COUNT]; 2];
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut cur = Cursor::default();
    for piece in 0..motion.piece_count() {
        let (a, b) = (motion.piece_start(piece), motion.piece_end(piece));
        if !(b > a) {
            continue;
        }
        // The last instant of the piece: its end seen from inside (a quantity that jumps at the next
        // piece's start is taken with its value in this one).
        let b_in = if piece + 1 < motion.piece_count() { before(b).max(a) } else { b };
        let n =
            (((b - a) * rate_hz).ceil() as usize).clamp(motion.min_samples_per_piece().min(MAX_SAMPLES_PER_PIECE), MAX_SAMPLES_PER_PIECE);
        let time = |k: usize| if k == n { b_in } else { a + (b_in - a) * (k as f64 / n as f64) };
        // Sliding window of the last three samples: (time, values).
        let mut win: [(f64, Channels); 3] = [(0.0, [[0.0; 3]; Quantity::COUNT]); 3];
        for k in 0..=n {
            let t = time(k);
            let v = eval(t, &mut cur)?;
            win.rotate_left(1);
            win[2] = (t, v);
            for (side, sign) in [(0usize, 1.0f64), (1, -1.0)] {
                for q in (0..Quantity::COUNT).filter(|&q| present[q]) {
                    for j in 0..3 {
                        let s = |w: &(f64, Channels)| sign * w.1[q][j];
                        let slot = &mut best[side][q][j];
                        if s(&win[2]) > slot.value {
                            *slot = Extreme { value: s(&win[2]), time: t };
                        }
                        if k < 2 || !refine {
                            continue;
                        }
                        let (l, m, r) = (s(&win[0]), s(&win[1]), s(&win[2]));
                        let gain = (l - 2.0 * m + r).abs() + 1e-12 * (1.0 + m.abs());
                        let mut push =
                            |lo: f64, hi: f64, at: f64, value: f64| candidates.push(Candidate { side, q, j, lo, hi, at, value, gain });
                        // A sampled local maximum at the window's middle, at the piece start, at its end.
                        if m > l && m >= r {
                            push(win[0].0, win[2].0, win[1].0, m);
                        }
                        if k == 2 && l >= m {
                            push(win[0].0, win[1].0, win[0].0, l);
                        }
                        if k == n && r > m {
                            push(win[1].0, win[2].0, win[2].0, r);
                        }
                    }
                }
            }
        }
    }
    // Refine, most promising first, while a candidate can still beat its channel's best by more
    // than a tenth of the guarantee's tolerance (so an unrefined candidate costs at most that).
    candidates.sort_by(|x, y| (y.value + y.gain).total_cmp(&(x.value + x.gain)));
    let mut slack = [[0.0f64; 3]; Quantity::COUNT];
    for (q, row) in slack.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = 1e-7 * best[0][q][j].value.abs().max(best[1][q][j].value.abs()) + 1e-10;
        }
    }
    for c in &candidates {
        let skip = slack[c.q][c.j];
        let slot = &mut best[c.side][c.q][c.j];
        if c.value + c.gain < slot.value + skip || !(c.hi > c.lo) {
            continue;
        }
        let sign = if c.side == 0 { 1.0 } else { -1.0 };
        // One cursor per candidate: Brent's points all lie in one piece, so it resumes there.
        let mut cur = Cursor::default();
        let f = |t: f64| -> Result<f64> { Ok(sign * eval(t, &mut cur)?[c.q][c.j]) };
        let (t, v) = refine_candidate(f, c)?;
        if v > slot.value {
            *slot = Extreme { value: v, time: t };
        }
    }
    let mut out = JointExtremes { max: [[none; 3]; Quantity::COUNT], min: [[none; 3]; Quantity::COUNT], present };
    for q in (0..Quantity::COUNT).filter(|&q| present[q]) {
        for j in 0..3 {
            out.max[q][j] = best[0][q][j];
            out.min[q][j] = Extreme { value: -best[1][q][j].value, time: best[1][q][j].time };
        }
    }
    Ok(out)
}

/// The largest float below `x > 0`.
fn before(x: f64) -> f64 {
    if x > 0.0 {
        f64::from_bits(x.to_bits() - 1)
    } else {
        x
    }
}

/// The maximum of `f` (the candidate's channel, signed) in the candidate's bracket. A candidate
/// sampled at an end of its bracket whose value still rises into that end (`f` a step of 1e-5 of the
/// bracket inside is no larger) has its maximum there: a smooth channel with an interior peak
/// would fall into the end. Otherwise (and for every candidate sampled inside its bracket) Brent's method.
fn refine_candidate<F: FnMut(f64) -> Result<f64>>(mut f: F, c: &Candidate) -> Result<(f64, f64)> {
    let step = 1e-5 * (c.hi - c.lo);
    if c.at == c.lo || c.at == c.hi {
        let inside = if c.at == c.lo { c.lo + step } else { c.hi - step };
        if f(inside)? <= c.value {
            return Ok((c.at, c.value));
        }
    }
    brent_max(f, c.lo, c.hi)
}

/// Maximum of `f` on `[a, b]` by Brent's method (golden section with parabolic steps; Brent,
/// *Algorithms for Minimization without Derivatives*, 1973, ch. 5), to 1e-5 of the interval: near a
/// smooth interior maximum the value is flat to second order, so it is then within ~1e-10 of the
/// channel's variation over the interval (far below the 1e-6 guarantee); the end points are
/// compared too, so an end maximum is exact.
fn brent_max<F: FnMut(f64) -> Result<f64>>(mut f: F, a: f64, b: f64) -> Result<(f64, f64)> {
    const C: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
    let tol = 1e-5 * (b - a);
    let (mut lo, mut hi) = (a, b);
    let mut x = lo + C * (hi - lo);
    let (mut w, mut v) = (x, x);
    // Minimise g = −f.
    let mut fx = -f(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if (x - m).abs() <= 2.0 * tol - 0.5 * (hi - lo) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            // Parabola through x, w, v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (lo - x) && p < q * (hi - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - lo < 2.0 * tol || hi - u < 2.0 * tol {
                    d = if x < m { tol } else { -tol };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { hi - x } else { lo - x };
            d = C * e;
        }
        let u = if d.abs() >= tol { x + d } else { x + tol.copysign(d) };
        let fu = -f(u)?;
        if fu <= fx {
            if u < x {
                hi = x;
            } else {
                lo = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    let mut best = (x, -fx);
    for t in [a, b] {
        let val = f(t)?;
        if val > best.1 {
            best = (t, val);
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_an_interior_and_an_end_maximum() {
        let f = |t: f64| -> Result<f64> { Ok(-(t - 0.3) * (t - 0.3)) };
        let (t, v) = brent_max(&f, 0.0, 1.0).unwrap();
        assert!((t - 0.3).abs() < 1e-8 && v.abs() < 1e-15, "{t} {v}");
        let g = |t: f64| -> Result<f64> { Ok(t) };
        assert_eq!(brent_max(&g, 0.0, 1.0).unwrap(), (1.0, 1.0));
        // A non-parabolic peak: sin on [1, 2] peaks at π/2.
        let h = |t: f64| -> Result<f64> { Ok(t.sin()) };
        let (t, v) = brent_max(&h, 1.0, 2.0).unwrap();
        // To 1e-5 of the interval in time, so to second order in value.
        assert!((t - std::f64::consts::FRAC_PI_2).abs() < 2e-5 && (v - 1.0).abs() < 1e-9, "{t} {v}");
    }

    fn candidate(lo: f64, hi: f64, at: f64, value: f64) -> Candidate {
        Candidate { side: 0, q: 0, j: 0, lo, hi, at, value, gain: 0.0 }
    }

    #[test]
    fn an_end_candidate_that_rises_into_its_end_costs_one_evaluation() {
        let mut calls = 0;
        let f = |t: f64| -> Result<f64> {
            calls += 1;
            Ok(t * t)
        };
        assert_eq!(refine_candidate(f, &candidate(0.5, 1.0, 1.0, 1.0)).unwrap(), (1.0, 1.0));
        assert_eq!(calls, 1);
    }

    #[test]
    fn an_end_candidate_with_a_peak_inside_is_refined() {
        // Sampled at 1.0 (value 0.91), but the channel peaks at 0.9 with 1.0 and falls into the end.
        let f = |t: f64| -> Result<f64> { Ok(1.0 - 9.0 * (t - 0.9) * (t - 0.9)) };
        let (t, v) = refine_candidate(f, &candidate(0.5, 1.0, 1.0, 0.91)).unwrap();
        assert!((t - 0.9).abs() < 1e-5 && (v - 1.0).abs() < 1e-9, "{t} {v}");
        // The same at the start of a bracket.
        let (t, v) = refine_candidate(f, &candidate(0.8, 1.3, 0.8, 0.91)).unwrap();
        assert!((t - 0.9).abs() < 1e-5 && (v - 1.0).abs() < 1e-9, "{t} {v}");
    }
}
