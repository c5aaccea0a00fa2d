//! The last guarantee of every planner that times a path: the motion is slowed uniformly in time,
//! by the least factor that makes every limit hold on its exact extremes
//! ([`crate::limits::extremes`], within 1e-6 of the true ones).
//!
//! A uniform stretch `t → k·t` leaves the joint angles and divides every other kinematic quantity
//! by `k^order` (velocity 1/k, acceleration 1/k², jerk 1/k³, the TCP norms alike), so one stretch
//! by `max used^(1/order)` meets them all. Torque `τ = c(s) + g` (`c` the gravity torque at rest,
//! `g` the inertial part) becomes `c + g/k²`: a broken torque extreme needs
//! `k² ≥ (τ − c)/(limit − c)`, and since the extreme can move along the path the fit is repeated
//! until every limit holds. A joint position limit or a torque limit broken at rest is a property
//! of the path: no timing fixes it.

use crate::error::{Error, Result};
use crate::limits::extremes::{extremes, Extremes, ExtremesRequest};
use crate::limits::{Limits, Margin, Quantity};
use crate::motion::Motion;
use crate::robot::dynamics::DeltaDynamics;
use crate::robot::kinematics::DeltaRobot;

/// A motion that can be run `k` times slower (`k ≥ 1`): the same path, every time scaled by `k`.
pub trait Stretch: Motion + Sized {
    /// The motion `k` times slower.
    fn stretched(&self, k: f64) -> Result<Self>;
}

/// A motion fitted to its limits.
#[derive(Debug, Clone)]
pub struct Fitted<M> {
    /// The motion, slowed as needed.
    pub motion: M,
    /// Its exact extremes (every quantity the limits limit, θ, θ̇, θ̈ always).
    pub extremes: Extremes,
    /// Every limit's margin on those extremes ([`Extremes::margins`] order).
    pub margins: Vec<Margin>,
    /// The stretch applied (1 when none was needed).
    pub stretch: f64,
}

impl<M> Fitted<M> {
    /// The most-used limit.
    pub fn binding(&self) -> Margin {
        self.margins.iter().copied().fold(self.margins[0], |a, b| if b.used > a.used || b.used.is_nan() { b } else { a })
    }
}

/// Rate of the exact extremes' sampling in the fit (Hz; the extremes are exact whatever the rate).
pub const FIT_RATE_HZ: f64 = 1000.0;

/// Fits `motion` to `limits` on `robot` (see the module docs).
///
/// Errors: a joint position limit broken by the path, a torque limit broken at rest (both named,
/// with where), a torque fit that does not converge, and the motion's own sampling errors.
pub fn fit<M: Stretch>(motion: M, robot: &DeltaRobot, limits: &Limits) -> Result<Fitted<M>> {
    let request = ExtremesRequest::for_limits(limits, FIT_RATE_HZ);
    let mut motion = motion;
    let mut total = 1.0;
    for _ in 0..8 {
        let ex = extremes(&motion, robot, &request)?;
        let margins = ex.margins(limits, &motion)?;
        let mut k: f64 = 1.0;
        for m in &margins {
            if !(m.used <= 1.0) {
                k = k.max(needed_stretch(m, &motion, robot, limits)?);
            }
        }
        if k <= 1.0 {
            return Ok(Fitted { motion, extremes: ex, margins, stretch: total });
        }
        let k = k * (1.0 + 1e-9);
        motion = motion.stretched(k)?;
        total *= k;
        if let Some(stretched) = ex.stretched(k) {
            // Every kinematic limit scales as a power of k: one stretch meets them all, and the
            // extremes of the stretched motion are those scaled (no torque here).
            let margins = stretched.margins(limits, &motion)?;
            return Ok(Fitted { motion, extremes: stretched, margins, stretch: total });
        }
    }
    Err(Error::InvalidTask(
        "the motion could not be fitted to the torque limits by a time stretch (the gravity torque is too close to a limit \
         somewhere on the path): use a lighter payload or a stronger motor"
            .into(),
    ))
}

/// The stretch one broken margin needs.
fn needed_stretch<M: Motion>(m: &Margin, motion: &M, robot: &DeltaRobot, limits: &Limits) -> Result<f64> {
    match m.quantity {
        Quantity::Position => Err(crate::planners::optimal::grid::position_broken(
            m.joint - 1,
            m.value,
            limits.range(Quantity::Position, m.joint - 1).unwrap_or(crate::limits::Range { lo: m.limit, hi: m.limit }),
            &format!("t = {:.6} s (segment {})", m.time, m.segment),
        )),
        Quantity::Torque => {
            let Some(d) = limits.dynamics.as_ref() else { return Err(Error::InvalidInput("torque limits need dynamics".into())) };
            let j = m.joint - 1;
            let p = motion.at_time(m.time)?.p;
            let rest = d.static_torques(robot, &p, &robot.inverse(&p)?)?[j];
            let range = limits.range(Quantity::Torque, j).unwrap_or(crate::limits::Range { lo: m.limit, hi: m.limit });
            let need = range.stretch_squared(m.value - rest, rest);
            if !(need.is_finite() && need > 0.0) || (m.upper && rest > m.limit) || (!m.upper && rest < m.limit) {
                return Err(torque_at_rest(j, rest, m.limit, m.upper, &format!("t = {:.6} s (segment {})", m.time, m.segment), d));
            }
            Ok(need.sqrt())
        }
        q => Ok(m.used.powf(1.0 / q.order() as f64)),
    }
}

/// The error for a torque limit that gravity alone reaches: no timing can help.
pub fn torque_at_rest(j: usize, rest: f64, limit: f64, upper: bool, place: &str, dynamics: &DeltaDynamics) -> Error {
    Error::InvalidTask(format!(
        "the joint torque limit of joint {} is broken even at rest: holding the robot against gravity at {place} needs \
         {rest:.4} N·m, {} the limit {limit} N·m; no timing can fix this: use a lighter payload (now {} kg), a stronger motor \
         or a higher gear ratio, or move the task",
        j + 1,
        if upper { "above" } else { "below" },
        dynamics.payload()
    ))
}
