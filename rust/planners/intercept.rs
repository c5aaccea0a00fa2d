//! Picking from a moving belt: conveyor tracking along the door path.
//!
//! A job is: from where the robot is (at `start`, at `start_time`, at rest or moving with the
//! belt it last placed on), a door move to the part on its belt, a grip window in which the tool
//! follows the part, a door move to the place (a fixed point, or a tray slot on a second belt),
//! and a release window in which the tool follows the place. Each door move is planned in a frame
//! that moves with the belt near the move's start and with the place's belt near its end
//! ([`crate::motion::frame`]), so the vertical legs are vertical relative to the part: nothing
//! slides sideways at contact, and the first and last [`TRACK_STROKE`] of each move are vertical
//! in the frame of the belt there.
//!
//! **A door move with moving ends.** The door path is planned (by the time-optimal planner, or the
//! paper's) from the start point to the target in the frame, `G* = G(T) − drift(T)`, where `G(T)`
//! is where the target is when the move ends and `drift` what the frame travels meanwhile; both
//! depend on the move's duration `T`, so the plan is repeated (`G*` from the last plan's timing)
//! until `T` settles, and the frame's position correction ([`FrameBlend::delta`]) lands the last
//! sub-micrometre exactly on the target. The superposed motion's joint rates are no function of
//! `(s, ṡ)` alone, so the door path is planned under limits tightened by the frame's share, the
//! superposed motion is checked on its exact extremes against the real limits, and the tightening
//! is repeated until they hold. The first plan of the fixed point goes where a move without jerk
//! limits would end (~30 % short) and only measures the duration and the frame's share: it runs on
//! a coarse grid (`ESTIMATE_NODES`). A plan that lands but breaks a limit by the frame's share
//! by a little is slowed uniformly (at most `MAX_STRETCH`) instead of planned again, and every
//! plan after the first starts from the last one
//! ([`plan_time_optimal_from`](super::optimal::plan_time_optimal_from)).
//!
//! **The earliest interception.** The pick time `t_p` is the earliest at which the robot, leaving
//! its start no earlier than `start_time` nor before the part is seen (its `time`; it waits there
//! when it would be early), reaches the part with the part inside the pick window, and the part
//! stays in the window through the grip.
//! The move's duration changes little with `t_p` (the part moves at belt speed, the robot much
//! faster), so `t_p − T(t_p) − start_time` is increasing and its root is found by the secant
//! method. A part that leaves the window first is [`Error::Missed`], with when and where.
//!
//! With belts that stand still, every frame is still and the moves are exactly
//! [`plan_time_optimal`](super::optimal::plan_time_optimal)'s.

use crate::error::{Error, Result};
use crate::limits::extremes::{extremes, ExtremesRequest};
use crate::limits::{Limits, Quantity, Range};
use crate::motion::cycle::{Cycle, DwellAt, Role};
use crate::motion::frame::{FrameBlend, Superposed};
use crate::motion::Motion;
use crate::planners::any::AnyMotion;
use crate::planners::fit::{fit, Stretch};
use crate::planners::optimal::{plan_time_optimal_from, OptimalOptions};
use crate::planners::paper::Trajectory;
use crate::robot::kinematics::DeltaRobot;
use crate::task::cell::Cell;
use crate::task::conveyor::Part;
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;

/// The stroke at each end of a door move that is vertical in the frame of the belt there (m): the
/// last of the descent onto a part and the first of the lift off it.
pub const TRACK_STROKE: f64 = 0.005;
/// Margin of the default pick window inside the reachable stretch of the belt (m).
pub const WINDOW_MARGIN: f64 = 0.02;
/// Most repetitions of a carried move's plan (duration fixed point and limit tightening).
const MAX_REPLANS: usize = 12;
/// Largest frame correction accepted (m). The correction is horizontal (belts are), lies inside
/// the blend (the tracked strokes keep the belt's frame) and its share of the limits is on the
/// checked extremes, so its size is a matter of how far the frame strays from the pure blend of the
/// belt velocities.
pub const MAX_CORRECTION: f64 = 5e-3;
/// The usage a tightening step aims at: a little inside the limit, so that the next plan holds.
const TIGHTEN_TARGET: f64 = 0.998;
/// Nodes of the time-optimal planner's grid for a carried move's first plan, which only measures
/// its duration and the frame's share of the limits (a plan on 100 nodes takes ~0.4 of one on 300
/// and comes out ~1 % longer: a few tenths of a millimetre of belt travel).
const ESTIMATE_NODES: usize = 100;
/// Largest uniform stretch of a carried move that lands but breaks a limit by the frame's share
/// (1 % of its duration: a jerk limit broken by 2 %), tried before a re-plan under tighter limits.
const MAX_STRETCH: f64 = 1e-2;

/// How each door move is timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MovePlanner {
    /// The time-optimal planner with these options.
    TimeOptimal(OptimalOptions),
    /// The paper's plan at this p1 (= p2), with the task's accelerations, slowed uniformly to
    /// the limits where it breaks one.
    Paper {
        /// The mid-curve speed ratio.
        p1: f64,
    },
}

/// Where a part may be picked: the stretch of belt travel (distance along the belt from where
/// the part was seen, m) inside which the robot reaches it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PickWindow {
    /// Start of the stretch (m along the belt from the part's seen position).
    pub from: f64,
    /// End of the stretch (m).
    pub to: f64,
}

/// What an interception is asked to do (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterceptRequest {
    /// The part to pick.
    pub part: Part,
    /// Where it goes: a fixed point or a place on a belt.
    pub place: Part,
    /// Where the robot is at `start_time` (m).
    pub start: Vector3<f64>,
    /// When (s, the cell's clock).
    pub start_time: f64,
    /// How it moves then (m/s: zero at rest; a sequence passes the velocity of the last release).
    pub start_velocity: Vector3<f64>,
    /// The clearance line of every door move (m).
    pub clearance_z: f64,
    /// The PH corner legs (m).
    pub transition: f64,
    /// How long the tool follows the part to grip it (s).
    pub grip: f64,
    /// How long it follows the place to release it (s).
    pub release: f64,
    /// The paper planner's accelerations (m/s²; the time-optimal planner does not use them).
    pub vertical_accel: f64,
    /// See `vertical_accel`.
    pub horizontal_accel: f64,
    /// The pick window; `None`: the reachable stretch of the belt with [`WINDOW_MARGIN`].
    pub window: Option<PickWindow>,
    /// How the door moves are timed.
    pub planner: MovePlanner,
}

/// A planned interception.
#[derive(Debug, Clone, PartialEq)]
pub struct Intercept {
    /// When the tool reaches the part (s, the cell's clock).
    pub pick_time: f64,
    /// Where (m).
    pub pick_point: Vector3<f64>,
    /// When the tool reaches the place (s).
    pub place_time: f64,
    /// Where (m).
    pub place_point: Vector3<f64>,
    /// When the robot leaves its start (s; later than `start_time` when it waits).
    pub depart_time: f64,
    /// When the job ends, after the release (s).
    pub end_time: f64,
    /// Where and how the tool moves then (m, m/s).
    pub end_point: Vector3<f64>,
    /// See `end_point`.
    pub end_velocity: Vector3<f64>,
    /// The motion from `start_time` (its t = 0) to `end_time`: a cycle of the wait, the two
    /// carried door moves and the grip and release windows.
    pub motion: Cycle<AnyMotion>,
}

fn check_request(r: &InterceptRequest) -> Result<()> {
    crate::error::finite("start_time", r.start_time)?;
    for (name, v) in [("grip", r.grip), ("release", r.release)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::InvalidInput(format!("{name} must be a finite number of seconds >= 0, got {v}")));
        }
    }
    if !r.start.iter().chain(r.start_velocity.iter()).all(|x| x.is_finite()) {
        return Err(Error::InvalidInput("start and its velocity must be finite".into()));
    }
    if let Some(w) = r.window {
        if !(w.from.is_finite() && w.to.is_finite() && w.from < w.to) {
            return Err(Error::InvalidInput(format!(
                "the pick window needs finite from < to (m along the belt), got ({}, {})",
                w.from, w.to
            )));
        }
    }
    Ok(())
}

/// The default pick window of `part` on `robot`: the stretch of its belt, around where it passes
/// closest to the robot, on which the part, the point above it at the top of the door path and their neighbours within
/// [`WINDOW_MARGIN`] (along and across the belt) are all reachable, clear of singularities and
/// inside the joint position limits of `limits`.
pub fn default_window(part: &Part, robot: &DeltaRobot, top_z: f64, limits: &Limits) -> Option<PickWindow> {
    let dir = part.conveyor.direction();
    let across = Vector3::new(-dir.y, dir.x, 0.0);
    let positions = limits.joint.get(Quantity::Position);
    let inside = |q: &Vector3<f64>| match (robot.inverse(q), positions) {
        (Ok(theta), Some(r)) => (0..3).all(|k| theta[k] >= r[k].lo && theta[k] <= r[k].hi),
        (Ok(_), None) => true,
        (Err(_), _) => false,
    };
    let ok = |d: f64| {
        let p = part.position + dir * d;
        [p, Vector3::new(p.x, p.y, top_z)].iter().all(|q| {
            [Vector3::zeros(), dir * WINDOW_MARGIN, -dir * WINDOW_MARGIN, across * WINDOW_MARGIN, -across * WINDOW_MARGIN]
                .iter()
                .all(|o| inside(&(q + o)) && robot.jacobian(&(q + o)).is_ok())
        })
    };
    // Scan 4 m of belt at 2 mm around where the belt passes closest to the robot's axis (the part
    // may be seen metres upstream of a station down the line), nearest that point first.
    let near = -(part.position.x * dir.x + part.position.y * dir.y);
    let step = 0.002;
    let n = 1000;
    let start = (0..=n).flat_map(|k| [near + k as f64 * step, near - k as f64 * step]).find(|&d| ok(d))?;
    let (mut lo, mut hi) = (start, start);
    while lo - step > near - 2.0 && ok(lo - step) {
        lo -= step;
    }
    while hi + step < near + 2.0 && ok(hi + step) {
        hi += step;
    }
    Some(PickWindow { from: lo, to: hi })
}

/// When `part` is inside `window`: `[t_in, t_out]` (the whole clock for a part that stands still
/// inside it; `None` for one that never is).
fn window_times(part: &Part, window: &PickWindow) -> Option<(f64, f64)> {
    let v = part.conveyor.speed();
    if v == 0.0 {
        return (window.from <= 0.0 && window.to >= 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    Some((part.time + window.from / v, part.time + window.to / v))
}

/// The limits with every rate, acceleration and jerk limit (joint and TCP) scaled by
/// `f[order − 1]`, torque by `f[1]`: what the door path in a moving frame is planned under.
fn tightened(limits: &Limits, f: [f64; 3]) -> Limits {
    let mut out = *limits;
    for q in [Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk, Quantity::Torque] {
        if let Some(r) = limits.joint.get(q) {
            let k = f[(q.order() - 1) as usize];
            let scaled = if q == Quantity::Torque {
                // Around the middle: gravity takes its share, the rest is the motion's.
                r.map(|x| {
                    let mid = 0.5 * (x.lo + x.hi);
                    Range { lo: mid + (x.lo - mid) * k, hi: mid + (x.hi - mid) * k }
                })
            } else {
                r.map(|x| Range { lo: x.lo * k, hi: x.hi * k })
            };
            let _ = out.joint.set(q, Some(scaled));
        }
    }
    out.tcp.speed = limits.tcp.speed.map(|v| v * f[0]);
    out.tcp.acceleration = limits.tcp.acceleration.map(|v| v * f[1]);
    out.tcp.jerk = limits.tcp.jerk.map(|v| v * f[2]);
    out
}

/// One door move from `from` (moving at `v_from`) to a target moving at `v_to`, whose position
/// when the move ends, `duration` s after it starts, is `target(duration)`.
struct CarriedMove<'a> {
    from: Vector3<f64>,
    v_from: Vector3<f64>,
    target: &'a dyn Fn(f64) -> Vector3<f64>,
    v_to: Vector3<f64>,
}

/// The time at which `m`'s arc length reaches `s` (bisection: the arc length does not decrease).
fn time_at_arc(m: &AnyMotion, s: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, m.duration());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if m.arc_length_at(mid) < s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Plans the door move of `task` with `planner` under `limits`; a time-optimal move starts its
/// rounds from `warm` when that is one (a plan of a move like it: [`plan_time_optimal_from`]).
fn door_move(task: &PickPlace, robot: &DeltaRobot, limits: &Limits, planner: &MovePlanner, warm: Option<&AnyMotion>) -> Result<AnyMotion> {
    match planner {
        MovePlanner::TimeOptimal(o) => {
            let warm = match warm {
                Some(AnyMotion::Optimal(m)) => Some(m),
                _ => None,
            };
            Ok(plan_time_optimal_from(task, robot, limits, o, warm)?.motion)
        }
        // Slowed uniformly where it breaks a limit (the paper's plan knows none of them): the
        // tightening of a carried move then slows it further.
        MovePlanner::Paper { p1 } => Ok(fit(AnyMotion::Paper(Trajectory::plan(task, *p1, *p1)?), robot, limits)?.motion),
    }
}

/// The frame of a move whose inner motion is `inner`: the start and end velocities, the blend
/// between the tracked strokes, no correction yet.
fn frame_of(inner: &AnyMotion, task: &PickPlace, v_from: Vector3<f64>, v_to: Vector3<f64>) -> FrameBlend {
    let (a, b) = (TRACK_STROKE.min(task.j1()), TRACK_STROKE.min(task.j2()));
    let t_a = time_at_arc(inner, a);
    let t_b = time_at_arc(inner, inner.path_length() - b).max(t_a);
    FrameBlend { v_a: v_from, v_g: v_to, t_a, t_b, delta: Vector3::zeros() }
}

/// Plans one carried move (see the module docs); returns it with the world position it ends at.
fn plan_carried(mv: &CarriedMove<'_>, req: &InterceptRequest, robot: &DeltaRobot, limits: &Limits) -> Result<Superposed<AnyMotion>> {
    let still = mv.v_from == Vector3::zeros() && mv.v_to == Vector3::zeros();
    let task_to = |g: Vector3<f64>| {
        PickPlace::new(mv.from, g, req.clearance_z, req.transition, req.vertical_accel, req.horizontal_accel)
            .map_err(|e| e.context(format_args!("the door move from ({:.4}, {:.4}, {:.4})", mv.from.x, mv.from.y, mv.from.z)))
    };
    if still {
        let g = (mv.target)(0.0);
        let task = task_to(g)?;
        return Ok(Superposed::new(door_move(&task, robot, limits, &req.planner, None)?, FrameBlend::none()));
    }
    let mut f = [1.0f64; 3];
    // The first estimate: the move as if the frame stood still, to the target where it is then,
    // without jerk limits (a fraction of the cost; the duration only seeds the fixed point).
    let mut duration = door_move(&task_to((mv.target)(0.0))?, robot, &limits.without_jerk(), &req.planner, None)?.duration();
    let mut frame = FrameBlend { v_a: mv.v_from, v_g: mv.v_to, t_a: 0.0, t_b: duration, delta: Vector3::zeros() };
    // The first plan of the loop goes to a target that the estimate's duration sets ~30 % short
    // (a move without jerk is that much faster), so it only measures the duration and the frame's
    // share of the limits for the next: it runs on a coarse grid ([`ESTIMATE_NODES`]).
    let estimate = match req.planner {
        MovePlanner::TimeOptimal(o) if o.nodes > 2 * ESTIMATE_NODES => {
            MovePlanner::TimeOptimal(OptimalOptions { nodes: ESTIMATE_NODES, ..o })
        }
        p => p,
    };
    // The superposed motion of an inner plan to `g_star` (the correction landing its end on the
    // target) and its worst usage of each order's limits on its exact extremes.
    let carry = |inner: AnyMotion, task: &PickPlace, g_star: Vector3<f64>| -> Result<(Superposed<AnyMotion>, [f64; 3])> {
        let t = inner.duration();
        let mut fr = frame_of(&inner, task, mv.v_from, mv.v_to);
        // The correction lands the end on the target at the end time of this plan.
        fr.delta = (mv.target)(t) - (g_star + fr.drift(t));
        let carried = Superposed::new(inner, fr);
        // The real limits on the superposed motion's exact extremes.
        let ex = extremes(&carried, robot, &ExtremesRequest::for_limits(limits, 1000.0))?;
        let mut worst = [0.0f64; 3];
        for m in ex.margins(limits, &carried)? {
            if m.quantity != Quantity::Position {
                let o = (m.quantity.order() - 1) as usize;
                worst[o] = worst[o].max(m.used);
            } else if !m.ok() {
                return Err(crate::planners::optimal::grid::position_broken(
                    m.joint - 1,
                    m.value,
                    limits.range(Quantity::Position, m.joint - 1).unwrap_or(Range { lo: m.limit, hi: m.limit }),
                    &format!("t = {:.4} s of a move on the belt", m.time),
                ));
            }
        }
        Ok((carried, worst))
    };
    let within = |worst: &[f64; 3]| worst.iter().all(|u| *u <= 1.0 + crate::limits::LIMIT_TOL);
    // The last (tightening, usage) of each order, for the secant step.
    let mut seen: [Option<(f64, f64)>; 3] = [None; 3];
    // The last plan: the next one, to a target a few millimetres away, starts from it.
    let mut last: Option<AnyMotion> = None;
    for round in 0..MAX_REPLANS {
        let g_star = (mv.target)(duration) - frame.drift(duration);
        let task = task_to(g_star)?;
        let tight = tightened(limits, f);
        // The estimate's plan never ends the loop: the move is the planner's own. What no timing
        // can make fails alike on the fine grid; anything else is planned there.
        let estimated = if round == 0 && estimate != req.planner {
            match door_move(&task, robot, &tight, &estimate, None) {
                Ok(m) => Some(m),
                Err(e @ (Error::Unreachable(_) | Error::Singular(_) | Error::InvalidTask(_))) => return Err(e),
                Err(_) => None,
            }
        } else {
            None
        };
        let measuring = estimated.is_some();
        let inner = match estimated {
            Some(m) => m,
            None => door_move(&task, robot, &tight, &req.planner, last.as_ref())?,
        };
        let (carried, worst) = carry(inner, &task, g_star)?;
        let landed = carried.frame.delta.norm() <= MAX_CORRECTION && !measuring;
        if landed && within(&worst) {
            return Ok(carried);
        }
        if landed {
            // A plan that lands but breaks a limit by the frame's share by a little is slowed
            // uniformly rather than planned again under tighter limits: the excess over a limit of
            // order o needs a stretch of about (1 + excess)^(1/o), and a fifth more since the
            // frame's share does not shrink; its correction and extremes are taken again, twice
            // at most.
            let (mut k, mut w) = (1.0f64, worst);
            for _ in 0..2 {
                k *= (0..3).map(|o| (1.0 + 1.2 * (w[o] - 1.0).max(0.0)).powf(1.0 / (o + 1) as f64)).fold(1.0f64, f64::max);
                if k > 1.0 + MAX_STRETCH {
                    break;
                }
                let (stretched, ws) = carry(carried.inner.stretched(k)?, &task, g_star)?;
                if stretched.frame.delta.norm() <= MAX_CORRECTION && within(&ws) {
                    return Ok(stretched);
                }
                w = ws;
            }
        }
        (duration, frame) = (carried.inner.duration(), carried.frame);
        last = Some(carried.inner);
        // Tighten each order that breaks: the plan's own usage scales with its tightening, the
        // frame's share does not, so a secant on (tightening, usage) once there are two.
        for o in 0..3 {
            if worst[o] > 1.0 + crate::limits::LIMIT_TOL {
                let next = match seen[o] {
                    Some((f0, u0)) if f0 != f[o] && (worst[o] - u0) / (f[o] - f0) > 0.0 => {
                        f[o] + (TIGHTEN_TARGET - worst[o]) / ((worst[o] - u0) / (f[o] - f0))
                    }
                    _ => f[o] * TIGHTEN_TARGET / worst[o],
                };
                // The estimate's plan, on its coarse grid, uses its limits otherwise than the
                // planner's own plans: a secant through it would be off.
                if !measuring {
                    seen[o] = Some((f[o], worst[o]));
                }
                f[o] = next.clamp(0.25 * f[o], 0.9995 * f[o]);
            }
        }
    }
    Err(Error::InvalidTask(
        "the move on the belt could not be planned within the limits (the belt's own speed takes too much of a joint's \
         velocity or acceleration limit there): slow the belt, or pick where the robot reaches the belt more easily"
            .into(),
    ))
}

/// The pick and place moves of a job picked at `pick_time`, and when the robot must leave.
struct Planned {
    approach: Superposed<AnyMotion>,
    transfer: Superposed<AnyMotion>,
}

/// The approach move that leaves after a wait of `wait` s (on a moving start, following its belt
/// meanwhile) and ends on the part, wherever the part is when it ends.
fn approach(req: &InterceptRequest, robot: &DeltaRobot, limits: &Limits, wait: f64) -> Result<Superposed<AnyMotion>> {
    let part = req.part;
    let depart = req.start_time + wait;
    let target = move |duration: f64| part.at(depart + duration);
    let from = req.start + req.start_velocity * wait;
    let mv = CarriedMove { from, v_from: req.start_velocity, target: &target, v_to: part.velocity() };
    plan_carried(&mv, req, robot, limits)
}

fn transfer(req: &InterceptRequest, robot: &DeltaRobot, limits: &Limits, pick_time: f64) -> Result<Superposed<AnyMotion>> {
    let (part, place) = (req.part, req.place);
    let leave = pick_time + req.grip;
    let target = move |duration: f64| place.at(leave + duration);
    let mv = CarriedMove { from: part.at(leave), v_from: part.velocity(), target: &target, v_to: place.velocity() };
    plan_carried(&mv, req, robot, limits)
}

/// Plans the earliest interception of `req.part` on `robot` within `limits` (see the module docs).
///
/// Errors: [`Error::Missed`] when the part leaves the pick window before the robot can get to it
/// (with when and where), a collision with a partition of `cell`, and every error of the door
/// moves (what no timing can fix on their paths).
pub fn plan_intercept(req: &InterceptRequest, robot: &DeltaRobot, limits: &Limits, cell: Option<&Cell>) -> Result<Intercept> {
    check_request(req)?;
    let part = req.part;
    let top = req.clearance_z + req.transition;
    let window = match req.window.or_else(|| default_window(&part, robot, top, limits)) {
        Some(w) => w,
        None => {
            return Err(Error::Missed(format!(
                "the part seen at ({:.4}, {:.4}, {:.4}) m is never within the robot's reach along its belt",
                part.position.x, part.position.y, part.position.z
            )))
        }
    };
    let (t_in, t_out) = window_times(&part, &window).ok_or_else(|| {
        Error::Missed(format!(
            "the part seen at ({:.4}, {:.4}, {:.4}) m stands still outside the pick window",
            part.position.x, part.position.y, part.position.z
        ))
    })?;
    let missed = |tp: f64| {
        let p = part.at(t_out);
        Error::Missed(format!(
            "the part leaves the pick window at t = {t_out:.4} s at ({:.4}, {:.4}, {:.4}) m (belt travel {:.4} m from where it was \
             seen) before the robot can pick it and hold it for the grip: the earliest pick is at t = {tp:.4} s",
            p.x, p.y, p.z, window.to
        ))
    };
    // The earliest pick: leave at once, unless the robot would reach the part before it enters
    // the window; then wait so that it arrives as the part enters (a few re-plans: the wait moves
    // the part the move goes to, and so the move's duration a little).
    // Nor can the robot leave for the part before it is seen (a line or a sequence plans ahead of
    // its clock: the station may be free before the camera sees the part).
    let seen_wait = (part.time - req.start_time).max(0.0);
    let earliest = t_in.max(req.start_time + seen_wait);
    if earliest + req.grip > t_out {
        return Err(missed(earliest));
    }
    robot.inverse(&req.start).map_err(|e| e.context("the start"))?;
    // A part not yet in the window: wait about as long as it takes to enter less the move's
    // duration (estimated without jerk, to where it enters, so a little short: the loop below then
    // only lengthens the wait), so that the first move already goes to a point inside the window.
    let mut wait = seen_wait;
    if t_in > req.start_time && t_in.is_finite() {
        let entry = PickPlace::new(req.start, part.at(t_in), req.clearance_z, req.transition, req.vertical_accel, req.horizontal_accel)?;
        if let Ok(m) = door_move(&entry, robot, &limits.without_jerk(), &req.planner, None) {
            wait = (t_in - req.start_time - m.duration()).max(seen_wait);
        }
    }
    // A door move to a part on a belt that no timing can make (out of reach, a position limit the
    // path breaks near the window's edges, a stroke or a move too short) may be possible a little
    // later, with the part further along: wait longer, in steps of a twentieth of the time the
    // part spends in the window, until it leaves it (then it is missed, with the last reason).
    let step = if part.is_fixed() { f64::INFINITY } else { ((t_out - t_in) / 20.0).clamp(1e-3, 0.05) };
    let approach_at = |mut wait: f64| -> Result<(f64, Superposed<AnyMotion>)> {
        loop {
            match approach(req, robot, limits, wait) {
                Ok(m) => return Ok((wait, m)),
                Err(Error::Unreachable(m) | Error::Singular(m) | Error::InvalidTask(m)) if !part.is_fixed() => {
                    wait += step;
                    if req.start_time + wait + req.grip > t_out {
                        let p = part.at(t_out);
                        return Err(Error::Missed(format!(
                            "the part leaves the pick window at t = {t_out:.4} s at ({:.4}, {:.4}, {:.4}) m before the robot can \
                             get to it: no move reaches it inside the window ({m})",
                            p.x, p.y, p.z
                        )));
                    }
                }
                Err(e) => return Err(e),
            }
        }
    };
    // The same for the transfer: a pick at the window's edge whose move to the place no timing
    // can make is tried a step later.
    let (wait, approach_move, pick_time, transfer_move) = loop {
        let (mut w, mut approach_move) = approach_at(wait)?;
        for _ in 0..8 {
            let arrival = req.start_time + w + approach_move.duration();
            if arrival >= earliest - 1e-9 {
                break;
            }
            (w, approach_move) = approach_at(w + earliest - arrival)?;
        }
        let pick_time = req.start_time + w + approach_move.duration();
        if pick_time + req.grip > t_out {
            return Err(missed(pick_time));
        }
        match transfer(req, robot, limits, pick_time) {
            Ok(t) => break (w, approach_move, pick_time, t),
            Err(Error::Unreachable(m) | Error::Singular(m) | Error::InvalidTask(m)) if !part.is_fixed() => {
                wait = w + step;
                if req.start_time + wait + req.grip > t_out {
                    return Err(Error::Missed(format!(
                        "the part leaves the pick window at t = {t_out:.4} s before the robot can pick it and carry it to the \
                         place: no move from a pick inside the window reaches the place ({m})"
                    )));
                }
            }
            Err(e) => return Err(e),
        }
    };
    let planned = Planned { approach: approach_move, transfer: transfer_move };
    // The motion on the job's time base (0 = start_time): wait, approach, grip, transfer, release.
    let mut cycle = Cycle::starting_at(req.start, wait, req.start_velocity, AnyMotion::Carried(Box::new(planned.approach)), Role::Return)?;
    cycle.push_track(req.grip, DwellAt::Pick, part.velocity())?;
    let place_time = cycle.duration() + req.start_time + planned.transfer.duration();
    let end_velocity = planned.transfer.end_velocity();
    cycle.push_move(AnyMotion::Carried(Box::new(planned.transfer)))?;
    let place_point = cycle.end_point();
    cycle.push_track(req.release, DwellAt::Place, req.place.velocity())?;
    if let Some(c) = cell {
        c.check_motion(&cycle, 1000.0)?;
    }
    Ok(Intercept {
        pick_time,
        pick_point: part.at(pick_time),
        place_time,
        place_point,
        depart_time: req.start_time + wait,
        end_time: req.start_time + cycle.duration(),
        end_point: cycle.end_point(),
        end_velocity: if req.release > 0.0 { req.place.velocity() } else { end_velocity },
        motion: cycle,
    })
}

/// The result of [`plan_intercept_sequence`].
#[derive(Debug, Clone, PartialEq)]
pub struct InterceptSequence {
    /// One entry per part picked, in order.
    pub picks: Vec<Intercept>,
    /// The parts missed: their index in the input and why.
    pub missed: Vec<(usize, Error)>,
    /// The whole motion from the first start (t = 0) to the last release; `None` when nothing was
    /// picked.
    pub motion: Option<Cycle<AnyMotion>>,
}

impl InterceptSequence {
    /// Picks per minute over the sequence: picks / (last release − first start) · 60.
    pub fn picks_per_minute(&self, start_time: f64) -> f64 {
        match self.picks.last() {
            Some(last) => 60.0 * self.picks.len() as f64 / (last.end_time - start_time),
            None => 0.0,
        }
    }
}

/// Picks `parts` in order, each job starting where the last one ended (the first from `req`'s
/// start), skipping and reporting the parts that leave the pick window before the robot can get
/// to them. `req.part` is ignored (each part of `parts` in turn).
pub fn plan_intercept_sequence(
    parts: &[Part],
    req: &InterceptRequest,
    robot: &DeltaRobot,
    limits: &Limits,
    cell: Option<&Cell>,
) -> Result<InterceptSequence> {
    let mut out = InterceptSequence { picks: Vec::new(), missed: Vec::new(), motion: None };
    let mut cur = *req;
    for (i, part) in parts.iter().enumerate() {
        cur.part = *part;
        match plan_intercept(&cur, robot, limits, cell) {
            Ok(job) => {
                cur.start = job.end_point;
                cur.start_time = job.end_time;
                cur.start_velocity = job.end_velocity;
                let steps = job.motion.clone();
                match out.motion.as_mut() {
                    None => out.motion = Some(steps),
                    Some(c) => c.extend(&steps)?,
                }
                out.picks.push(job);
            }
            Err(e @ Error::Missed(_)) => out.missed.push((i, e)),
            Err(e) => return Err(e.context(format_args!("part {i}"))),
        }
    }
    Ok(out)
}
