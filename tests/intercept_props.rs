//! Conveyor tracking over random belts (0 to 0.6 m/s, any horizontal direction), parts, fixed
//! places and places on a second belt, with and without a jerk limit:
//!
//! - the grip window: over `[pick_time, pick_time + grip]` the tool is within 0.1 mm and 1 mm/s of
//!   the part (and over the release window, of a moving place);
//! - the door path in the belt's frame: over the last 5 mm of each descent and the first 5 mm of
//!   each lift, the tool moves only vertically relative to the part (or place) under it;
//! - the part is inside its pick window at the pick and through the grip;
//! - every limit holds on a 20 kHz resample (closed-form jerk through the inverse kinematics) and
//!   the motion is continuous in position, velocity and acceleration at every joint of its steps;
//! - with the belt stopped the job is exactly two `plan_time_optimal` moves.

mod common;

use deltaph::planners::intercept::{default_window, plan_intercept, InterceptRequest, MovePlanner, TRACK_STROKE};
use deltaph::planners::optimal::{plan_time_optimal, OptimalOptions};
use deltaph::task::conveyor::{Conveyor, Part};
use deltaph::{Cursor, DeltaRobot, Error, Motion, PickPlace, Quantity};
use nalgebra::Vector3;
use proptest::prelude::*;

const CLEARANCE_Z: f64 = -0.75;
const TRANSITION: f64 = 0.02;

fn request(part: Part, place: Part, start: Vector3<f64>, grip: f64, release: f64) -> InterceptRequest {
    InterceptRequest {
        part,
        place,
        start,
        start_time: 0.0,
        start_velocity: Vector3::zeros(),
        clearance_z: CLEARANCE_Z,
        transition: TRANSITION,
        grip,
        release,
        vertical_accel: 15.0,
        horizontal_accel: 30.0,
        window: None,
        planner: MovePlanner::TimeOptimal(OptimalOptions::default()),
    }
}

/// The tool's world position and velocity at cell time `t` (the job's t = 0 is `start_time` 0).
fn tool(m: &impl Motion, t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let s = m.at_time_with(t, &mut Cursor::default()).unwrap();
    (s.p, s.v)
}

/// Checks that over `[t0, t1]` the tool follows `target` within 0.1 mm and 1 mm/s.
fn follows(m: &impl Motion, target: &Part, t0: f64, t1: f64, what: &str) -> Result<(), TestCaseError> {
    for k in 0..=200 {
        let t = t0 + (t1 - t0) * k as f64 / 200.0;
        let (p, v) = tool(m, t);
        let dp = (p - target.at(t)).norm();
        let dv = (v - target.velocity()).norm();
        prop_assert!(dp <= 1e-4 && dv <= 1e-3, "{what} at t = {t}: {dp:e} m, {dv:e} m/s from the target");
    }
    Ok(())
}

/// Checks that while the tool is within `TRACK_STROKE` above `target`'s height (before `t_at`
/// going down, after `t_at + hold` going up) it moves vertically relative to `target`.
fn vertical_strokes(m: &impl Motion, target: &Part, t_at: f64, hold: f64, what: &str) -> Result<(), TestCaseError> {
    let z0 = target.position.z;
    let anchor_in = target.at(t_at);
    let anchor_out = target.at(t_at + hold);
    for (dir, t_edge, anchor) in [(-1.0, t_at, anchor_in), (1.0, t_at + hold, anchor_out)] {
        // Walk away from the contact at 0.1 ms until the tool is TRACK_STROKE above it.
        for k in 1..20_000 {
            let t = t_edge + dir * k as f64 * 1e-4;
            if t < 0.0 || t > m.duration() {
                break;
            }
            let (p, _) = tool(m, t);
            if p.z - z0 > TRACK_STROKE * (1.0 - 1e-6) {
                break;
            }
            let rel = p - target.at(t);
            let side = (rel.xy() - (anchor - target.at(t_edge)).xy()).norm();
            prop_assert!(side <= 1e-7, "{what}: {side:e} m sideways relative to the part at t = {t}, {:e} m above it", p.z - z0);
        }
    }
    Ok(())
}

fn belt(angle: f64, speed: f64) -> Conveyor {
    Conveyor::new(Vector3::new(angle.cos(), angle.sin(), 0.0), speed).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn tracked_picks_follow_the_belt_and_keep_every_limit(
        speed in 0.0..0.6f64,
        angle in 0.0..std::f64::consts::TAU,
        upstream in 0.05..0.25f64,
        pick_xy in (-0.12..0.12f64, -0.12..0.12f64),
        pick_z in -0.82..-0.78f64,
        place_polar in (0.12..0.22f64, 0.0..std::f64::consts::TAU),
        place_z in -0.80..-0.77f64,
        moving_place in proptest::bool::weighted(0.3),
        out_speed in 0.05..0.3f64,
        jerk in proptest::option::weighted(0.6, 3000.0..10_000.0f64),
        grip in 0.0..0.1f64,
        release in 0.0..0.06f64,
    ) {
        let robot = DeltaRobot::paper();
        let limits = common::limits(8.0, 300.0, jerk);
        let b = belt(angle, speed);
        let seen = Vector3::new(pick_xy.0, pick_xy.1, pick_z) - b.direction() * upstream;
        let part = Part::new(seen, 0.0, b).unwrap();
        let place_xy = Vector3::new(place_polar.0 * place_polar.1.cos(), place_polar.0 * place_polar.1.sin(), place_z);
        let place = if moving_place {
            Part::new(place_xy, 0.0, belt(angle + 1.0, out_speed)).unwrap()
        } else {
            Part::fixed(place_xy).unwrap()
        };
        let req = request(part, place, place.at(0.0), grip, release);
        let job = match plan_intercept(&req, &robot, &limits, None) {
            Ok(j) => j,
            Err(Error::Missed(_)) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("refused: {e}"))),
        };
        let m = &job.motion;
        // The part inside its window at the pick and through the grip.
        let w = default_window(&part, &robot, CLEARANCE_Z + TRANSITION, &limits).unwrap();
        for t in [job.pick_time, job.pick_time + grip] {
            let travel = (part.at(t) - part.position).dot(&b.direction());
            prop_assert!(speed == 0.0 || (travel >= w.from - 1e-9 && travel <= w.to + 1e-9),
                "the part is {travel} m along the belt at t = {t}, outside the window ({}, {})", w.from, w.to);
        }
        prop_assert!((job.pick_point - part.at(job.pick_time)).norm() < 1e-12);
        follows(m, &part, job.pick_time, job.pick_time + grip, "grip")?;
        follows(m, &place, job.place_time, job.place_time + release, "release")?;
        vertical_strokes(m, &part, job.pick_time, grip, "at the pick")?;
        vertical_strokes(m, &place, job.place_time, release, "at the place")?;
        // Every limit on a dense resample.
        let used = common::dense_usage(m, &robot, &limits, 20_000.0);
        for q in [Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk, Quantity::Position] {
            prop_assert!(used[q.index()] <= 1.0 + 1e-6, "{} used {} on the 20 kHz resample", q.name(), used[q.index()]);
        }
        // Continuity at every piece boundary: position, velocity, acceleration.
        for i in 1..m.piece_count() {
            let t = m.piece_start(i);
            let a = m.at_time_with(t - 1e-10, &mut Cursor::default()).unwrap();
            let c = m.at_time_with(t + 1e-10, &mut Cursor::default()).unwrap();
            prop_assert!((a.p - c.p).norm() < 1e-8, "position jumps at t = {t}");
            prop_assert!((a.v - c.v).norm() < 1e-6, "velocity jumps {:e} at t = {t}", (a.v - c.v).norm());
            let tol = if jerk.is_some() { 1e-4 } else { f64::INFINITY };
            prop_assert!((a.a - c.a).norm() < tol, "acceleration jumps {:e} at t = {t}", (a.a - c.a).norm());
        }
        // The job's ends: the start at rest, the end where the result says.
        let (p0, v0) = tool(m, 0.0);
        prop_assert!((p0 - req.start).norm() < 1e-9 && v0.norm() < 1e-9);
        prop_assert!((tool(m, m.duration()).0 - job.end_point).norm() < 1e-9);
    }
}

/// With the belt stopped the job is the two time-optimal moves, start → part and part → place,
/// with the grip and release as dwells.
#[test]
fn a_stopped_belt_is_two_time_optimal_moves() {
    let robot = DeltaRobot::paper();
    let limits = common::limits(8.0, 300.0, Some(8000.0));
    let pick = Vector3::new(-0.1, 0.05, -0.8);
    let place = Vector3::new(0.12, -0.04, -0.78);
    let start = Vector3::new(0.05, 0.1, -0.79);
    let part = Part::new(pick, 0.0, Conveyor::new(Vector3::x(), 0.0).unwrap()).unwrap();
    let job = plan_intercept(&request(part, Part::fixed(place).unwrap(), start, 0.05, 0.02), &robot, &limits, None).unwrap();
    let opts = OptimalOptions::default();
    let a = plan_time_optimal(&PickPlace::new(start, pick, CLEARANCE_Z, TRANSITION, 15.0, 30.0).unwrap(), &robot, &limits, &opts).unwrap();
    let b = plan_time_optimal(&PickPlace::new(pick, place, CLEARANCE_Z, TRANSITION, 15.0, 30.0).unwrap(), &robot, &limits, &opts).unwrap();
    assert_eq!(job.pick_time, a.duration);
    assert_eq!(job.place_time, a.duration + 0.05 + b.duration);
    assert!((job.end_time - (a.duration + 0.05 + b.duration + 0.02)).abs() < 1e-12);
    for k in 0..=400 {
        let t = a.duration * k as f64 / 400.0;
        let (p, _) = tool(&job.motion, t);
        let q = a.motion.at_time_with(t, &mut Cursor::default()).unwrap().p;
        assert!((p - q).norm() < 1e-12, "approach differs at t = {t}");
        let t2 = job.pick_time + 0.05 + b.duration * k as f64 / 400.0;
        let (p, _) = tool(&job.motion, t2);
        let q = b.motion.at_time_with(t2 - job.pick_time - 0.05, &mut Cursor::default()).unwrap().p;
        assert!((p - q).norm() < 1e-12, "transfer differs at t = {t2}");
    }
}

/// A part that leaves the window before the robot can get there is a `Missed` that says when.
#[test]
fn a_part_that_leaves_the_window_is_missed_with_when() {
    let robot = DeltaRobot::paper();
    let limits = common::limits(8.0, 300.0, None);
    let b = belt(0.0, 0.5);
    // Seen far downstream already: it leaves the window almost at once.
    let w = default_window(&Part::new(Vector3::new(0.0, 0.0, -0.8), 0.0, b).unwrap(), &robot, CLEARANCE_Z + TRANSITION, &limits).unwrap();
    let part = Part::new(Vector3::new(w.to - 0.01, 0.0, -0.8), 0.0, b).unwrap();
    let place = Part::fixed(Vector3::new(-0.15, 0.0, -0.78)).unwrap();
    match plan_intercept(&request(part, place, place.position, 0.05, 0.0), &robot, &limits, None) {
        Err(Error::Missed(m)) => assert!(m.contains("leaves the pick window at t ="), "{m}"),
        other => panic!("expected Missed, got {other:?}"),
    }
}

/// A part seen far upstream (a station down a line, 2.4 m from the camera) still has its window
/// where the belt passes the robot, and is picked there.
#[test]
fn a_part_seen_far_upstream_is_picked_where_the_belt_passes_the_robot() {
    let robot = DeltaRobot::paper();
    let limits = common::limits(8.0, 300.0, None);
    let b = belt(0.0, 0.5);
    let part = Part::new(Vector3::new(-2.4, 0.02, -0.8), 0.0, b).unwrap();
    let w = default_window(&part, &robot, CLEARANCE_Z + TRANSITION, &limits).unwrap();
    assert!(w.from > 1.5 && w.from < 2.4 && w.to > 2.4 && w.to < 3.3, "window ({}, {})", w.from, w.to);
    let place = Part::fixed(Vector3::new(0.15, -0.12, -0.78)).unwrap();
    let job = plan_intercept(&request(part, place, place.position, 0.05, 0.0), &robot, &limits, None).unwrap();
    assert!(job.pick_point.x.abs() < 0.7 && job.pick_time > 1.5 / 0.5, "{:?} at {}", job.pick_point, job.pick_time);
}

/// A robot free before a part is seen does not leave for it until it is seen, even where the part
/// could have been met earlier (seen inside the robot's reach, its window reaching back upstream):
/// the job waits at its start until the part's time, and picks it downstream of where it was seen.
#[test]
fn a_robot_does_not_leave_for_a_part_before_it_is_seen() {
    let robot = DeltaRobot::paper();
    let limits = common::limits(8.0, 300.0, None);
    let b = belt(0.0, 0.2);
    let place = Part::fixed(Vector3::new(0.15, -0.12, -0.78)).unwrap();
    for seen in [0.0, 0.3, 1.0] {
        let part = Part::new(Vector3::new(0.05, 0.05, -0.8), seen, b).unwrap();
        let w = default_window(&part, &robot, CLEARANCE_Z + TRANSITION, &limits).unwrap();
        assert!(w.from < 0.0, "the window reaches back upstream: ({}, {})", w.from, w.to);
        let job = plan_intercept(&request(part, place, place.position, 0.05, 0.0), &robot, &limits, None).unwrap();
        assert!(job.depart_time >= seen - 1e-12, "departs at {} for a part seen at {seen}", job.depart_time);
        assert!(job.pick_point.x >= 0.05, "picked at {:?}, upstream of where it was seen", job.pick_point);
        let (p, _) = tool(&job.motion, job.depart_time); // the job's t = 0 is start_time 0
        assert!((p - place.position).norm() < 1e-9, "moved before departing: {p:?}");
    }
}
