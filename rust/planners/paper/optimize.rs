//! The paper's optimiser (Section 3.3): the mid-curve speed ratio p1 (p2 = p1) that gives the
//! shortest cycle under the limits, by bracketing; the one home of the bracket search, which
//! `optimize_p1(method="bracket")`, the batch and the time-optimal planner's fallback all call.
//!
//! T_all falls strictly as p1 grows (`∂T/∂p1 = −(8/15)·l_PH / ((7 + 8p1)/15)² / V < 0`, eq. 44 /
//! 47), so the optimum is the largest feasible p1. The limits are not monotone in p1 (the joint
//! accelerations fall and then rise with it), so the feasible p1 form a window that need not
//! touch either bound, and may be narrower than any grid:
//! 1. the upper bound, if it is feasible;
//! 2. else a walk down a [`P1_GRID`]-point grid to the first feasible point (a grid point whose
//!    sampled usage already exceeds a limit is skipped without the exact evaluation: the exact
//!    maximum is at least every sample), and Brent's root of `usage − 1` between it and the grid
//!    point above ([`brentq`], a port of scipy's, to [`P1_XTOL`]);
//! 3. when no grid point is feasible, the window may still be narrower than the grid spacing: the
//!    usage is minimised by Brent's method between the neighbours of the grid point of least
//!    sampled usage, and a minimum within the limits is a feasible p1 to climb from by the root.
//!    Each channel's peak is quasi-convex in p1 in practice (it falls and then rises), and so is
//!    their maximum: the feasible p1 form one window around the usage's minimum, which this finds
//!    however narrow it is.

use crate::error::{Error, Result};
use crate::limits::extremes::{extremes, ExtremesRequest};
use crate::limits::{Limits, Margin, Quantity};
use crate::motion::{Cursor, Motion};
use crate::planners::paper::{check_ratio, Trajectory};
use crate::robot::kinematics::DeltaRobot;
use crate::task::pick_place::PickPlace;

/// Points of the p1 grid of the bracket search.
pub const P1_GRID: usize = 65;
/// Absolute tolerance in p1 of the root find and of the window search.
pub const P1_XTOL: f64 = 1e-6;
/// Relative tolerance of the root find.
const P1_RTOL: f64 = 1e-12;
/// Most Brent iterations (scipy's default).
const BRENT_MAXITER: usize = 100;
/// The default p1 search range of every optimiser: the paper's optima lie near 0.5.
pub const DEFAULT_BOUNDS: (f64, f64) = (0.05, 2.0);

/// Why the optimum sits where it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitedBy {
    /// p1 is at the upper bound with every limit met.
    Bound,
    /// A limit binds at p1.
    Limit,
}

/// The result of the bracket search.
#[derive(Debug, Clone, PartialEq)]
pub struct P1Search {
    /// The largest feasible p1, or `None` when no p1 in the bounds meets every limit.
    pub p1: Option<f64>,
    /// The most-used limit at `p1`; when infeasible, at the least-violating p1 found (`least_p1`).
    pub binding: Margin,
    /// The least-violating p1 found (= `p1` when feasible).
    pub least_p1: f64,
    /// Cycle evaluations (passes over the whole cycle: sampled or exact).
    pub evaluations: usize,
    /// Bound or limit (meaningful when feasible).
    pub limited_by: LimitedBy,
}

/// Checks a p1 search range: `0 <= lo < hi <= MAX_RATIO`.
pub fn check_bounds((lo, hi): (f64, f64)) -> Result<()> {
    if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi) {
        return Err(Error::InvalidInput(format!(
            "bounds must satisfy 0 <= lo < hi (p1 < 0 makes the PH speed negative), got ({lo}, {hi})"
        )));
    }
    check_ratio("the upper p1 bound", hi)
}

/// The `k`-th of `n` points from `lo` to `hi` as `numpy.linspace` computes them.
pub fn linspace(lo: f64, hi: f64, n: usize, k: usize) -> f64 {
    if k + 1 == n {
        hi
    } else {
        k as f64 * ((hi - lo) / (n - 1) as f64) + lo
    }
}

/// One optimisation: plans per p1, evaluates the usage (exact extremes), caches by p1.
struct Problem<'a> {
    task: &'a PickPlace,
    robot: &'a DeltaRobot,
    limits: &'a Limits,
    rate_hz: f64,
    cache: Vec<(f64, Margin)>,
    evaluations: usize,
}

impl Problem<'_> {
    fn usage(&mut self, p: f64) -> Result<Margin> {
        if let Some(&(_, m)) = self.cache.iter().find(|(q, _)| *q == p) {
            return Ok(m);
        }
        self.evaluations += 1;
        let traj = Trajectory::plan(self.task, p, p)?;
        let m = extremes(&traj, self.robot, &ExtremesRequest::for_limits(self.limits, self.rate_hz))?.peak(self.limits, &traj)?;
        self.cache.push((p, m));
        Ok(m)
    }
    fn used(&mut self, p: f64) -> Result<f64> {
        Ok(self.usage(p)?.used)
    }
    /// A lower bound of the usage at `p` from the controller ticks alone (no refinement; with
    /// `early`, it stops at the first tick beyond a limit); `None` when a tick cannot be evaluated
    /// (the exact evaluation reports the error).
    fn sampled(&mut self, p: f64, early: bool) -> Option<f64> {
        self.evaluations += 1;
        let traj = Trajectory::plan(self.task, p, p).ok()?;
        sampled_usage(&traj, self.robot, self.limits, self.rate_hz, early)
    }
}

/// The largest `used` over the controller ticks of `traj` (each tick's usage by the rule of
/// [`crate::limits::Range::usage`], so a value above 1 proves the exact usage above 1), with
/// `early` stopping once above 1. `None` when a tick cannot be evaluated. Jerk and TCP jerk are
/// not sampled (the lower bound simply leaves them out).
fn sampled_usage(traj: &Trajectory, robot: &DeltaRobot, limits: &Limits, rate_hz: f64, early: bool) -> Option<f64> {
    let n = traj.tick_count(rate_hz).ok()?;
    let mut cur = Cursor::default();
    let mut worst = 0.0f64;
    for k in 0..n {
        let c = traj.at_time_with(k as f64 / rate_hz, &mut cur).ok()?;
        let s = robot.joint_motion(&c.p, &c.v, &c.a).ok()?;
        let mut take = |q: Quantity, v: [f64; 3]| {
            for (j, x) in v.iter().enumerate().take(q.channels()) {
                if let Some(r) = limits.range(q, j) {
                    worst = worst.max(r.usage(*x, true)).max(r.usage(*x, false));
                }
            }
        };
        take(Quantity::Position, s.theta.into());
        take(Quantity::Velocity, s.omega.into());
        take(Quantity::Acceleration, s.alpha.into());
        take(Quantity::TcpSpeed, [c.v.norm(), 0.0, 0.0]);
        take(Quantity::TcpAcceleration, [c.a.norm(), 0.0, 0.0]);
        if let (Some(d), true) = (limits.dynamics, limits.has(Quantity::Torque)) {
            take(Quantity::Torque, d.torques_with_joints(robot, &c.p, &c.a, &s).ok()?.into());
        }
        if early && worst > 1.0 {
            break;
        }
    }
    Some(worst)
}

/// The largest p1 in `bounds` at which `task`'s paper plan meets `limits` on `robot` (limits
/// checked on the exact extremes at `rate_hz`); see the module docs.
///
/// Errors: malformed bounds or rate; a task error of the paper's plan (e.g. an unplannable
/// task); a kinematic error (unreachable, singular) at the evaluated p1.
pub fn optimize_p1(task: &PickPlace, robot: &DeltaRobot, limits: &Limits, bounds: (f64, f64), rate_hz: f64) -> Result<P1Search> {
    check_bounds(bounds)?;
    if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= 1e6) {
        return Err(Error::InvalidInput(format!("rate_hz must be in (0, 1e6] Hz (a controller rate), got {rate_hz}")));
    }
    let (lo, hi) = bounds;
    let mut prob = Problem { task, robot, limits, rate_hz, cache: Vec::with_capacity(32), evaluations: 0 };
    let feasible = |m: &Margin| m.used <= 1.0;
    let top = prob.usage(hi)?;
    if feasible(&top) {
        return Ok(P1Search { p1: Some(hi), binding: top, least_p1: hi, evaluations: prob.evaluations, limited_by: LimitedBy::Bound });
    }
    let grid: Vec<f64> = (0..P1_GRID).map(|k| linspace(lo, hi, P1_GRID, k)).collect();
    // 2. Walk down to the highest feasible grid point (sampled lower bounds rule most points out).
    let mut bracket: Option<(f64, f64)> = None;
    for k in (0..P1_GRID - 1).rev() {
        if prob.sampled(grid[k], true).unwrap_or(0.0) > 1.0 {
            continue;
        }
        if feasible(&prob.usage(grid[k])?) {
            bracket = Some((grid[k], grid[k + 1]));
            break;
        }
    }
    // 3. No feasible grid point: a window narrower than the grid, around the least usage.
    if bracket.is_none() {
        let full: Vec<f64> = grid.iter().map(|&p| prob.sampled(p, false).unwrap_or(f64::INFINITY)).collect();
        let i = (0..P1_GRID).min_by(|&a, &b| full[a].total_cmp(&full[b])).unwrap_or(0);
        let (a, b) = (grid[i.saturating_sub(1)], grid[(i + 1).min(P1_GRID - 1)]);
        let (pmin, umin) = brent_min(|p| prob.used(p), a, b)?;
        if umin <= 1.0 {
            // The top of the window lies between the minimum and the (infeasible) grid point above.
            bracket = Some((pmin, if pmin < b { b } else { hi }));
        }
    }
    let Some((p, above)) = bracket else {
        // Infeasible: report the least-violating p1 seen.
        let (least_p1, m) = prob.cache.iter().copied().min_by(|a, b| a.1.used.total_cmp(&b.1.used)).unwrap_or((hi, top));
        return Ok(P1Search { p1: None, binding: m, least_p1, evaluations: prob.evaluations, limited_by: LimitedBy::Limit });
    };
    // usage − 1 changes sign on [p, above].
    let mut root = brentq(|x| Ok(prob.used(x)? - 1.0), p, above, P1_XTOL, P1_RTOL)?;
    // brentq returns a point within xtol of the sign change; keep the feasible side.
    while prob.used(root)? > 1.0 && root > p {
        root = p.max(root - P1_XTOL);
    }
    let m = prob.usage(root)?;
    Ok(P1Search { p1: Some(root), binding: m, least_p1: root, evaluations: prob.evaluations, limited_by: LimitedBy::Limit })
}

/// The minimum of `f` on `[a, b]` by Brent's method (golden section with parabolic steps), to
/// [`P1_XTOL`]; stops early once `f ≤ 1` is found (any feasible point of the window will do:
/// the root find then climbs to its top).
fn brent_min<F: FnMut(f64) -> Result<f64>>(mut f: F, a: f64, b: f64) -> Result<(f64, f64)> {
    const C: f64 = 0.381_966_011_250_105_1;
    let (mut lo, mut hi) = (a, b);
    let mut x = lo + C * (hi - lo);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        if fx <= 1.0 {
            break;
        }
        let tol = P1_XTOL * 0.5;
        let m = 0.5 * (lo + hi);
        if (x - m).abs() <= 2.0 * tol - 0.5 * (hi - lo) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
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
        let fu = f(u)?;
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
    Ok((x, fx))
}

/// A root of `f` on `[xa, xb]` (where `f` changes sign) by Brent's method: a line-by-line port of
/// scipy's `brentq` (scipy/optimize/Zeros/brentq.c), so that the same evaluations give the same
/// root; stops when the bracket is below `(xtol + rtol·|x|)/2` or `f` is exactly 0.
pub fn brentq<F: FnMut(f64) -> Result<f64>>(mut f: F, xa: f64, xb: f64, xtol: f64, rtol: f64) -> Result<f64> {
    let (mut xpre, mut xcur) = (xa, xb);
    let (mut xblk, mut fblk, mut spre, mut scur) = (0.0, 0.0, 0.0, 0.0);
    let mut fpre = f(xpre)?;
    let mut fcur = f(xcur)?;
    if fpre == 0.0 {
        return Ok(xpre);
    }
    if fcur == 0.0 {
        return Ok(xcur);
    }
    if fpre.is_sign_negative() == fcur.is_sign_negative() {
        return Err(Error::InvalidInput(format!(
            "brentq: f({xa}) = {fpre} and f({xb}) = {fcur} have the same sign: the interval does not bracket a root"
        )));
    }
    for _ in 0..BRENT_MAXITER {
        if fpre != 0.0 && fcur != 0.0 && fpre.is_sign_negative() != fcur.is_sign_negative() {
            xblk = xpre;
            fblk = fpre;
            spre = xcur - xpre;
            scur = spre;
        }
        if fblk.abs() < fcur.abs() {
            xpre = xcur;
            xcur = xblk;
            xblk = xpre;
            fpre = fcur;
            fcur = fblk;
            fblk = fpre;
        }
        let delta = (xtol + rtol * xcur.abs()) / 2.0;
        let sbis = (xblk - xcur) / 2.0;
        if fcur == 0.0 || sbis.abs() < delta {
            return Ok(xcur);
        }
        if spre.abs() > delta && fcur.abs() < fpre.abs() {
            let stry = if xpre == xblk {
                // interpolate
                -fcur * (xcur - xpre) / (fcur - fpre)
            } else {
                // extrapolate
                let dpre = (fpre - fcur) / (xpre - xcur);
                let dblk = (fblk - fcur) / (xblk - xcur);
                -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            };
            if 2.0 * stry.abs() < spre.abs().min(3.0 * sbis.abs() - delta) {
                // good short step
                spre = scur;
                scur = stry;
            } else {
                spre = sbis;
                scur = sbis;
            }
        } else {
            spre = sbis;
            scur = sbis;
        }
        xpre = xcur;
        fpre = fcur;
        if scur.abs() > delta {
            xcur += scur;
        } else {
            xcur += if sbis > 0.0 { delta } else { -delta };
        }
        fcur = f(xcur)?;
    }
    Ok(xcur)
}

/// The most-used limit of `task` planned at each of `p1s` (p2 = p1), exact or (with
/// `refine = false`) from the sampled extremes only, a lower bound: the grid evaluation of the
/// optimisers and sweeps, spread over every core. One p1's failure is its own entry.
pub fn peak_usage_many(
    task: &PickPlace,
    robot: &DeltaRobot,
    p1s: &[f64],
    limits: &Limits,
    rate_hz: f64,
    refine: bool,
) -> Vec<Result<Margin>> {
    use rayon::prelude::*;
    let request = ExtremesRequest { refine, ..ExtremesRequest::for_limits(limits, rate_hz) };
    p1s.par_iter()
        .map(|&p| {
            let traj = Trajectory::plan(task, p, p)?;
            extremes(&traj, robot, &request)?.peak(limits, &traj)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brentq_finds_a_root_to_the_tolerance() {
        let r = brentq(|x| Ok(x * x * x - 2.0), 0.0, 3.0, 1e-12, 1e-14).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-11, "{r}");
        assert!(brentq(|x| Ok(x * x + 1.0), 0.0, 1.0, 1e-6, 1e-12).is_err());
        assert_eq!(brentq(|x| Ok(x - 1.0), 1.0, 2.0, 1e-6, 1e-12).unwrap(), 1.0);
    }

    #[test]
    fn brent_min_finds_a_narrow_dip() {
        // A dip to 0.99 of width 0.01 between grid points 0.03 apart.
        let f = |p: f64| Ok(0.99 + 1000.0 * (p - 0.4917).powi(2));
        let (p, v) = brent_min(f, 0.47, 0.53).unwrap();
        assert!(v <= 1.0 && (p - 0.4917).abs() < 3.2e-3, "{p} {v}");
    }

    #[test]
    fn linspace_matches_numpy_end_points() {
        assert_eq!(linspace(0.05, 2.0, P1_GRID, 0), 0.05);
        assert_eq!(linspace(0.05, 2.0, P1_GRID, P1_GRID - 1), 2.0);
        assert!((linspace(0.0, 1.0, 5, 2) - 0.5).abs() < 1e-15);
    }
}
