//! Property tests of the batch planner: every task's batch result equals the one-task API's, for
//! random mixes of feasible, limit-breaking, invalid and unreachable tasks.

use deltaph::batch::{plan_batch, BatchPlanner, BatchTasks, Broadcast, Evaluation, ReasonCode, TaskResult};
use deltaph::limits::extremes::peak_usage;
use deltaph::planners::optimal::{plan_time_optimal, OptimalOptions};
use deltaph::planners::paper::optimize::P1_XTOL;
use deltaph::{DeltaRobot, Error, JointLimits, Limits, Motion, PickPlace, Trajectory};
use nalgebra::Vector3;
use proptest::prelude::*;

/// Points in and beyond the paper robot's workspace (|x|, |y| up to 0.6 m is out of reach), some
/// above the clearance line (invalid tasks).
fn point() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        4 => (-0.2f64..0.2, -0.2f64..0.2, -0.85f64..-0.76).prop_map(|(x, y, z)| [x, y, z]),
        1 => (-0.7f64..0.7, -0.7f64..0.7, -1.2f64..-0.7).prop_map(|(x, y, z)| [x, y, z]),
    ]
}

/// The one-task result of the paper's plan with reachability and limits, from the core's own
/// single-task calls.
fn single_paper(task: Result<PickPlace, Error>, p1: f64, robot: &DeltaRobot, limits: &Limits) -> (bool, ReasonCode, f64) {
    let run = || -> Result<(bool, ReasonCode, f64), Error> {
        let t = task?;
        let traj = Trajectory::plan(&t, p1, p1)?;
        traj.check_reachable(robot, 1000.0)?;
        let m = peak_usage(&traj, robot, limits, 1000.0)?;
        Ok(if m.ok() { (true, ReasonCode::Ok, traj.duration()) } else { (false, ReasonCode::LimitExceeded, f64::NAN) })
    };
    run().unwrap_or_else(|e| (false, ReasonCode::of(&e), f64::NAN))
}

fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

fn tasks_of<'a>(picks: &'a [[f64; 3]], places: &'a [[f64; 3]], accel: &'a [f64]) -> BatchTasks<'a> {
    BatchTasks {
        picks,
        places,
        clearance_z: Broadcast::Scalar(-0.75),
        transition: Broadcast::Scalar(0.02),
        vertical_accel: Broadcast::PerTask(accel),
        horizontal_accel: Broadcast::Scalar(30.0),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn paper_batch_equals_one_task(moves in prop::collection::vec((point(), point(), 2.0f64..40.0, 0.0f64..2.0), 1..24)) {
        let robot = DeltaRobot::paper();
        let limits = Limits::joint(JointLimits::symmetric(1.2, 4.0, 70.0).unwrap()).unwrap();
        let picks: Vec<[f64; 3]> = moves.iter().map(|m| m.0).collect();
        let places: Vec<[f64; 3]> = moves.iter().map(|m| m.1).collect();
        let accel: Vec<f64> = moves.iter().map(|m| m.2).collect();
        let p1: Vec<f64> = moves.iter().map(|m| m.3).collect();
        let eval = Evaluation { robot: Some(&robot), check_reachable: true, limits: Some(&limits), rate_hz: 1000.0 };
        let tasks = tasks_of(&picks, &places, &accel);
        let res = plan_batch(&tasks, &BatchPlanner::Paper { p1: Broadcast::PerTask(&p1) }, &eval).unwrap();
        prop_assert_eq!(res.len(), moves.len());
        for (i, r) in res.tasks.iter().enumerate() {
            let task = PickPlace::new(Vector3::from(picks[i]), Vector3::from(places[i]), -0.75, 0.02, accel[i], 30.0);
            let (ok, code, duration) = single_paper(task, p1[i], &robot, &limits);
            prop_assert_eq!(r.feasible, ok, "task {}: {:?}", i, r);
            prop_assert_eq!(r.reason, code, "task {}: {:?}", i, r);
            prop_assert!(same(r.duration, duration), "task {}: {} vs {}", i, r.duration, duration);
            prop_assert_eq!(r.message.is_empty(), ok);
            if ok {
                prop_assert!((r.picks_per_minute - 30.0 / duration).abs() <= 1e-12 * r.picks_per_minute);
            }
        }
    }

    #[test]
    fn plan_only_batch_equals_trajectory_plan(moves in prop::collection::vec((point(), point(), 2.0f64..40.0), 1..64)) {
        let picks: Vec<[f64; 3]> = moves.iter().map(|m| m.0).collect();
        let places: Vec<[f64; 3]> = moves.iter().map(|m| m.1).collect();
        let accel: Vec<f64> = moves.iter().map(|m| m.2).collect();
        let res = plan_batch(&tasks_of(&picks, &places, &accel), &BatchPlanner::Paper { p1: Broadcast::Scalar(0.5) }, &Evaluation::default()).unwrap();
        for (i, r) in res.tasks.iter().enumerate() {
            let one = PickPlace::new(Vector3::from(picks[i]), Vector3::from(places[i]), -0.75, 0.02, accel[i], 30.0)
                .and_then(|t| Trajectory::plan(&t, 0.5, 0.5));
            match one {
                Ok(t) => prop_assert!(r.feasible && r.duration == t.duration(), "task {}: {:?}", i, r),
                Err(e) => prop_assert!(!r.feasible && r.reason == ReasonCode::of(&e) && r.message == e.message(), "task {}: {:?}", i, r),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// The optimiser's batch result equals one-task batches (order and chunking change nothing), and
    /// its p1 is the largest feasible one to the root tolerance: within the limits at p1, beyond
    /// them a few tolerances above (unless p1 is the upper bound).
    #[test]
    fn optimize_batch_is_per_task_and_optimal(moves in prop::collection::vec((point(), point(), 5.0f64..60.0), 1..5)) {
        let robot = DeltaRobot::paper();
        let limits = Limits::joint(JointLimits::symmetric(1.2, 4.0, 70.0).unwrap()).unwrap();
        let picks: Vec<[f64; 3]> = moves.iter().map(|m| m.0).collect();
        let places: Vec<[f64; 3]> = moves.iter().map(|m| m.1).collect();
        let accel: Vec<f64> = moves.iter().map(|m| m.2).collect();
        let eval = Evaluation { robot: Some(&robot), check_reachable: true, limits: Some(&limits), rate_hz: 1000.0 };
        let planner = BatchPlanner::OptimizeP1 { bounds: (0.05, 2.0) };
        let res = plan_batch(&tasks_of(&picks, &places, &accel), &planner, &eval).unwrap();
        for (i, r) in res.tasks.iter().enumerate() {
            let one: TaskResult = plan_batch(&tasks_of(&picks[i..=i], &places[i..=i], &accel[i..=i]), &planner, &eval).unwrap().tasks.remove(0);
            // Bit for bit (NaN included).
            prop_assert_eq!(format!("{:?}", r), format!("{:?}", one));
            if r.feasible {
                let task = PickPlace::new(Vector3::from(picks[i]), Vector3::from(places[i]), -0.75, 0.02, accel[i], 30.0).unwrap();
                let used = |p: f64| peak_usage(&Trajectory::plan(&task, p, p).unwrap(), &robot, &limits, 1000.0).unwrap().used;
                prop_assert!(used(r.p1) <= 1.0, "task {}: {:?}", i, r);
                prop_assert!(r.p1 == 2.0 || used((r.p1 + 20.0 * P1_XTOL).min(2.0)) > 1.0, "task {}: {:?}", i, r);
                prop_assert_eq!(r.duration, Trajectory::plan(&task, r.p1, r.p1).unwrap().duration());
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// The time-optimal batch equals one `plan_time_optimal` per task, with and without jerk:
    /// the same duration to the bit.
    #[test]
    fn time_optimal_batch_equals_one_task(
        moves in prop::collection::vec((point(), point(), 5.0f64..60.0), 1..4),
        jerk in prop::option::of(2000.0f64..12000.0),
        nodes in prop::sample::select(vec![40usize, 100, 300]),
    ) {
        let robot = DeltaRobot::paper();
        let mut j = JointLimits::symmetric(1.2, 4.0, 70.0).unwrap();
        if let Some(jk) = jerk {
            j = j.with_jerk(jk).unwrap();
        }
        let limits = Limits::joint(j).unwrap();
        let picks: Vec<[f64; 3]> = moves.iter().map(|m| m.0).collect();
        let places: Vec<[f64; 3]> = moves.iter().map(|m| m.1).collect();
        let accel: Vec<f64> = moves.iter().map(|m| m.2).collect();
        let eval = Evaluation { robot: Some(&robot), check_reachable: false, limits: Some(&limits), rate_hz: 1000.0 };
        let options = OptimalOptions { nodes, ..OptimalOptions::default() };
        let res = plan_batch(&tasks_of(&picks, &places, &accel), &BatchPlanner::TimeOptimal { options }, &eval).unwrap();
        for (i, r) in res.tasks.iter().enumerate() {
            let one = PickPlace::new(Vector3::from(picks[i]), Vector3::from(places[i]), -0.75, 0.02, accel[i], 30.0)
                .and_then(|t| plan_time_optimal(&t, &robot, &limits, &options));
            match one {
                Ok(p) => prop_assert!(r.feasible && r.duration == p.duration, "task {}: {:?} vs {}", i, r, p.duration),
                Err(e) => prop_assert!(!r.feasible && r.reason == ReasonCode::of(&e), "task {}: {:?} vs {}", i, r, e),
            }
        }
    }
}
