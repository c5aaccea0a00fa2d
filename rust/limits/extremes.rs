//! Exact extremes of the joint quantities (θ, θ̇, θ̈, θ⃛, τ) and the TCP norms (|ṗ|, |p̈|, |p⃛|) over a
//! motion, and the margins of [`Limits`] computed from them: one entry point, [`extremes`], with an
//! [`ExtremesRequest`] saying which quantities, with which dynamics, refined or not.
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

use super::{Extreme, Limits, Margin, Quantity};
use crate::error::{Error, Result};
use crate::motion::{Cursor, Motion};
use crate::robot::dynamics::DeltaDynamics;
use crate::robot::kinematics::DeltaRobot;

pub use crate::motion::MIN_SAMPLES_PER_PIECE;
/// Most samples in any piece, whatever the rate: denser sampling adds nothing to the refined result.
pub const MAX_SAMPLES_PER_PIECE: usize = 4096;

/// Values of every channel at one time: `[quantity index][joint index]` (a TCP norm in column 0).
pub type Channels = [[f64; 3]; Quantity::COUNT];

/// Which extremes to compute: the one request every caller fills in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtremesRequest {
    /// The quantities wanted (`[quantity index]`); position, velocity and acceleration always come.
    pub quantities: [bool; Quantity::COUNT],
    /// The model for torque (required when torque is asked for).
    pub dynamics: Option<DeltaDynamics>,
    /// The controller rate: pieces longer than [`MIN_SAMPLES_PER_PIECE`] ticks are sampled at
    /// least once per tick (Hz).
    pub rate_hz: f64,
    /// Refine every sampled local extreme (the exact extremes); `false` gives the sampled ones
    /// only, each attained, so a maximum is a lower bound of the true one (a sixth of the cost).
    pub refine: bool,
}

impl ExtremesRequest {
    /// θ, θ̇, θ̈ at `rate_hz`, refined.
    pub fn kinematic(rate_hz: f64) -> Self {
        let mut quantities = [false; Quantity::COUNT];
        for q in [Quantity::Position, Quantity::Velocity, Quantity::Acceleration] {
            quantities[q.index()] = true;
        }
        ExtremesRequest { quantities, dynamics: None, rate_hz, refine: true }
    }
    /// Every quantity `limits` limits (θ, θ̇, θ̈ always), with its dynamics, at `rate_hz`, refined.
    pub fn for_limits(limits: &Limits, rate_hz: f64) -> Self {
        let mut r = ExtremesRequest::kinematic(rate_hz);
        for q in limits.quantities() {
            r.quantities[q.index()] = true;
        }
        r.dynamics = limits.dynamics;
        r
    }
    /// The same request with `quantity` added.
    pub fn with(mut self, quantity: Quantity) -> Self {
        self.quantities[quantity.index()] = true;
        self
    }
    /// The same request with torque computed by `dynamics`.
    pub fn with_dynamics(mut self, dynamics: DeltaDynamics) -> Self {
        self.dynamics = Some(dynamics);
        self.with(Quantity::Torque)
    }
    /// Whether `quantity` is asked for.
    pub fn has(&self, quantity: Quantity) -> bool {
        self.quantities[quantity.index()]
    }
}

/// The maxima and minima of the requested channels over a motion, and when they occur.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// `max[quantity index][channel]`.
    max: [[Extreme; 3]; Quantity::COUNT],
    /// `min[quantity index][channel]`.
    min: [[Extreme; 3]; Quantity::COUNT],
    /// Which quantities were computed.
    present: [bool; Quantity::COUNT],
}

impl Extremes {
    /// `(max, min)` per channel of `quantity` (3 joints, or the TCP norm in entry 0), if computed.
    pub fn get(&self, quantity: Quantity) -> Option<(&[Extreme; 3], &[Extreme; 3])> {
        let q = quantity.index();
        self.present[q].then(|| (&self.max[q], &self.min[q]))
    }
    /// The maximum of `quantity` on channel `k` (a joint index 0-2, or 0 for a TCP norm), if computed.
    pub fn max(&self, quantity: Quantity, k: usize) -> Option<Extreme> {
        self.get(quantity).and_then(|(mx, _)| (k < quantity.channels()).then(|| mx[k]))
    }
    /// The minimum of `quantity` on channel `k`, if computed.
    pub fn min(&self, quantity: Quantity, k: usize) -> Option<Extreme> {
        self.get(quantity).and_then(|(_, mn)| (k < quantity.channels()).then(|| mn[k]))
    }
    /// No quantity computed (a placeholder until the extremes are known).
    pub fn none() -> Self {
        let e = Extreme { value: f64::NAN, time: f64::NAN };
        Extremes { max: [[e; 3]; Quantity::COUNT], min: [[e; 3]; Quantity::COUNT], present: [false; Quantity::COUNT] }
    }
    /// Whether any quantity was computed.
    pub fn is_empty(&self) -> bool {
        !self.present.iter().any(|p| *p)
    }
    /// The extremes of the same motion stretched uniformly in time, `t → k·t` (`k > 0`): θ stays,
    /// each other quantity scales by `1/k^order`, the times by k. `None` when torque is present
    /// (its gravity part does not scale) or `k` is not a finite number > 0.
    pub fn stretched(&self, k: f64) -> Option<Self> {
        if self.present[Quantity::Torque.index()] || !(k.is_finite() && k > 0.0) {
            return None;
        }
        let mut out = *self;
        for q in Quantity::ALL {
            let f = k.powi(-q.order());
            for e in out.max[q.index()].iter_mut().chain(out.min[q.index()].iter_mut()) {
                *e = Extreme { value: e.value * f, time: e.time * k };
            }
        }
        Some(out)
    }

    /// The margin of every limit of `limits` against these extremes, in order of quantity, channel,
    /// then upper before lower (a TCP norm: its upper side only), with where along `motion` each
    /// extreme occurs. A quantity that is limited but was not computed is an error.
    pub fn margins<M: Motion + ?Sized>(&self, limits: &Limits, motion: &M) -> Result<Vec<Margin>> {
        let mut out = Vec::with_capacity(6 * Quantity::COUNT);
        for q in limits.quantities() {
            let Some((max, min)) = self.get(q) else {
                return Err(Error::InvalidInput(format!(
                    "a {} limit is set but the motion's {} was not computed{}",
                    q.name(),
                    q.name(),
                    if q == Quantity::Torque { " (torque needs dynamics)" } else { "" }
                )));
            };
            for k in 0..q.channels() {
                let Some(r) = limits.range(q, k) else { continue };
                let sides: &[(bool, Extreme)] = if q.is_joint() { &[(true, max[k]), (false, min[k])] } else { &[(true, max[k])] };
                for &(upper, e) in sides {
                    out.push(Margin {
                        quantity: q,
                        joint: if q.is_joint() { k + 1 } else { 0 },
                        upper,
                        value: e.value,
                        limit: r.side(upper),
                        used: r.usage(e.value, upper),
                        reference: r.reference(),
                        time: e.time,
                        s: motion.arc_length_at(e.time),
                        segment: motion.segment_at(e.time),
                    });
                }
            }
        }
        Ok(out)
    }

    /// The most-used limit (the first of equals in [`margins`](Self::margins) order; a NaN use wins).
    pub fn peak<M: Motion + ?Sized>(&self, limits: &Limits, motion: &M) -> Result<Margin> {
        let all = self.margins(limits, motion)?;
        let mut best = all[0];
        for m in &all[1..] {
            if m.used > best.used || m.used.is_nan() {
                best = *m;
            }
        }
        Ok(best)
    }
}

/// The exact extremes (or, with `refine = false`, the sampled ones) of the channels `request` asks
/// for over `motion` on `robot`: the one entry point (see the module docs for the guarantee).
pub fn extremes<M: Motion + ?Sized>(motion: &M, robot: &DeltaRobot, request: &ExtremesRequest) -> Result<Extremes> {
    if request.has(Quantity::Torque) && request.dynamics.is_none() {
        return Err(Error::InvalidInput("torque extremes need dynamics=DeltaDynamics(...)".into()));
    }
    let mut present = request.quantities;
    for q in [Quantity::Position, Quantity::Velocity, Quantity::Acceleration] {
        present[q.index()] = true;
    }
    if request.dynamics.is_some() {
        present[Quantity::Torque.index()] = true;
    }
    let eval = |t: f64, cur: &mut Cursor| channels(motion, robot, request.dynamics.as_ref(), &present, t, cur);
    search(motion, request.rate_hz, present, eval, request.refine)
}

/// The most-used limit of `motion` on `robot` under `limits` (exact extremes at `rate_hz`).
pub fn peak_usage<M: Motion + ?Sized>(motion: &M, robot: &DeltaRobot, limits: &Limits, rate_hz: f64) -> Result<Margin> {
    extremes(motion, robot, &ExtremesRequest::for_limits(limits, rate_hz))?.peak(limits, motion)
}

/// Every margin of `limits` on `motion` (exact extremes at `rate_hz`), in the order of
/// [`Extremes::margins`].
pub fn margins<M: Motion + ?Sized>(motion: &M, robot: &DeltaRobot, limits: &Limits, rate_hz: f64) -> Result<Vec<Margin>> {
    extremes(motion, robot, &ExtremesRequest::for_limits(limits, rate_hz))?.margins(limits, motion)
}

/// Every present channel of `motion` at `t`.
fn channels<M: Motion + ?Sized>(
    motion: &M,
    robot: &DeltaRobot,
    dynamics: Option<&DeltaDynamics>,
    present: &[bool; Quantity::COUNT],
    t: f64,
    cur: &mut Cursor,
) -> Result<Channels> {
    let c = motion.at_time_with(t, cur)?;
    let s = robot.joint_motion(&c.p, &c.v, &c.a).map_err(|e| motion.at_context_on(robot, e, t))?;
    let mut ch = [[0.0; 3]; Quantity::COUNT];
    ch[Quantity::Position.index()] = s.theta.into();
    ch[Quantity::Velocity.index()] = s.omega.into();
    ch[Quantity::Acceleration.index()] = s.alpha.into();
    if let Some(d) = dynamics {
        ch[Quantity::Torque.index()] = d.torques_with_joints(robot, &c.p, &c.a, &s).map_err(|e| motion.at_context(e, t))?.into();
    }
    ch[Quantity::TcpSpeed.index()][0] = c.v.norm();
    ch[Quantity::TcpAcceleration.index()][0] = c.a.norm();
    let (joint_jerk, tcp_jerk) = (present[Quantity::Jerk.index()], present[Quantity::TcpJerk.index()]);
    if joint_jerk || tcp_jerk {
        let cj = match motion.jerk_at(t, &mut Cursor::default())? {
            Some(j) => j,
            None => numeric_jerk(motion, t)?,
        };
        ch[Quantity::TcpJerk.index()][0] = cj.norm();
        if joint_jerk {
            ch[Quantity::Jerk.index()] = robot.joint_jerk(&c.p, &c.v, &c.a, &cj).map_err(|e| motion.at_context(e, t))?.d3.into();
        }
    }
    Ok(ch)
}

/// The Cartesian jerk at `t` by differentiating the acceleration inside the piece that holds `t`:
/// a five-point central difference, or a one-sided four-point one within two steps of the piece's
/// ends (relative step 1e-4 of the piece).
fn numeric_jerk<M: Motion + ?Sized>(motion: &M, t: f64) -> Result<nalgebra::Vector3<f64>> {
    let i = motion.piece_index(t);
    let (a, b) = (motion.piece_start(i), motion.piece_end(i));
    let h = 1e-4 * (b - a).max(f64::MIN_POSITIVE);
    let acc = |x: f64| -> Result<nalgebra::Vector3<f64>> { Ok(motion.at_time_with(x, &mut Cursor::default())?.a) };
    Ok(if t - 2.0 * h >= a && t + 2.0 * h <= b {
        (acc(t - 2.0 * h)? - acc(t - h)? * 8.0 + acc(t + h)? * 8.0 - acc(t + 2.0 * h)?) / (12.0 * h)
    } else if t + 3.0 * h <= b {
        (acc(t)? * -11.0 + acc(t + h)? * 18.0 - acc(t + 2.0 * h)? * 9.0 + acc(t + 3.0 * h)? * 2.0) / (6.0 * h)
    } else {
        let t = t.min(b);
        (acc(t)? * 11.0 - acc(t - h)? * 18.0 + acc(t - 2.0 * h)? * 9.0 - acc(t - 3.0 * h)? * 2.0) / (6.0 * h)
    })
}

/// The extremes of the `present` channels of any evaluation `eval` over `motion`'s pieces (the
/// search behind [`extremes`], for callers with channels of their own, e.g. a clearance check's
/// acceleration bound). With `refine`, exact (see the module docs); else the sampled extremes.
pub fn extremes_of<M, F>(motion: &M, rate_hz: f64, present: [bool; Quantity::COUNT], eval: F, refine: bool) -> Result<Extremes>
where
    M: Motion + ?Sized,
    F: Fn(f64, &mut Cursor) -> Result<Channels>,
{
    search(motion, rate_hz, present, eval, refine)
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

fn search<M, F>(motion: &M, rate_hz: f64, present: [bool; Quantity::COUNT], eval: F, refine: bool) -> Result<Extremes>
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
                    for j in 0..Quantity::ALL[q].channels() {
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
    let mut slack = [[0.0f64; 3]; Quantity::COUNT];
    for (q, row) in slack.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = 1e-7 * best[0][q][j].value.abs().max(best[1][q][j].value.abs()) + 1e-10;
        }
    }
    // The bests only rise while refining: a candidate that cannot beat its channel's sampled best
    // now never will, and is dropped before the sort (most of them: the sort dominated the search).
    candidates.retain(|c| !(c.value + c.gain < best[c.side][c.q][c.j].value + slack[c.q][c.j]));
    candidates.sort_by(|x, y| (y.value + y.gain).total_cmp(&(x.value + x.gain)));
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
    let mut out = Extremes { max: [[none; 3]; Quantity::COUNT], min: [[none; 3]; Quantity::COUNT], present };
    for q in (0..Quantity::COUNT).filter(|&q| present[q]) {
        for j in 0..Quantity::ALL[q].channels() {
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
