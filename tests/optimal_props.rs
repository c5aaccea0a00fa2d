//! Property tests of the time-optimal planner over random tasks and limits. Every check here is
//! independent of the planner's own verification: the motion is resampled at fixed times, the joint
//! quantities come from `DeltaRobot::joint_jerk`, the path from the paper's `Trajectory`, and the
//! no-jerk duration is compared with a brute-force forward/backward integration of ṡ(s).

use deltaph::limits::extremes::{extremes, ExtremesRequest};
use deltaph::planners::optimal::bound::lower_bound;
use deltaph::planners::optimal::{plan_time_optimal, plan_time_optimal_from, OptimalOptions, Planner};
use deltaph::{AnyMotion, CartesianLimits, Cursor, DeltaRobot, Error, Limits, Motion, PickPlace, Quantity, Range, Trajectory};
use nalgebra::Vector3;
use proptest::prelude::*;

mod common;
use common::{brute_force_topp, dense_usage, limits, with_range};

/// Tasks in the paper robot's workspace (both cases), any horizontal direction.
fn task() -> impl Strategy<Value = PickPlace> {
    ((-0.12f64..0.12, -0.12f64..0.12), (-0.12f64..0.12, -0.12f64..0.12), -0.83f64..-0.77, -0.83f64..-0.77, 0.01f64..0.04, 0.005f64..0.03)
        .prop_filter_map("valid task", |((ax, ay), (gx, gy), az, gz, rise, m)| {
            let zc = az.max(gz) + rise;
            PickPlace::new(Vector3::new(ax, ay, az), Vector3::new(gx, gy, gz), zc, m, 15.0, 30.0).ok()
        })
        .prop_filter("a horizontal move of at least 1 cm", |t| t.horizontal_distance() > 0.01)
}

/// Tasks for the jerk-limited properties: every task of [`task`], corners from 5 mm. (The SLP's
/// collapses to near-stops on 5 mm corners came from LP rows that could not bind, with slacks of
/// 1e30, and from rejecting converged LP points a few 1e-6 outside single rows: both fixed.)
fn jerk_task() -> impl Strategy<Value = PickPlace> {
    task()
}

fn options(nodes: usize) -> OptimalOptions {
    OptimalOptions { nodes, lower_bound: true, ..Default::default() }
}

/// The piece starts of a motion: where its jerk may jump.
fn breakpoints<M: Motion>(m: &M) -> Vec<f64> {
    (0..m.piece_count()).map(|i| m.piece_start(i)).chain(std::iter::once(m.duration())).collect()
}

/// `[velocity, acceleration, jerk]` of a dense usage.
fn vaj(w: &[f64; Quantity::COUNT]) -> [f64; 3] {
    [w[Quantity::Velocity.index()], w[Quantity::Acceleration.index()], w[Quantity::Jerk.index()]]
}

/// Distance from `p` to the paper's door path (its `Trajectory` with p1 = p2 = 1), by Newton on
/// (q(t) − p)·q̇(t) = 0 from the nearest of 4000 samples.
fn distance_to_paper_path(traj: &Trajectory, p: &Vector3<f64>) -> f64 {
    let n = 4000;
    let t_all = traj.duration();
    let mut best = (f64::INFINITY, 0.0);
    let mut cur = Cursor::default();
    for k in 0..=n {
        let t = t_all * k as f64 / n as f64;
        let q = traj.at_time_with(t, &mut cur).unwrap().p;
        let dd = (q - p).norm();
        if dd < best.0 {
            best = (dd, t);
        }
    }
    let mut t = best.1;
    for _ in 0..30 {
        let c = traj.at_time(t).unwrap();
        let f = (c.p - p).dot(&c.v);
        let fd = c.v.norm_squared() + (c.p - p).dot(&c.a);
        if fd.is_nan() || fd <= 0.0 {
            break;
        }
        t = (t - f / fd).clamp(0.0, t_all);
    }
    (traj.at_time(t).unwrap().p - p).norm().min(best.0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Without jerk: the limits hold on a dense resample, the motion rests at both ends, and
    /// position and velocity are continuous at every breakpoint (node, segment joint).
    #[test]
    fn bang_bang_meets_limits(task in task(), v in 2.0f64..5.0, a in 30.0f64..120.0, asym in 0.7f64..1.0) {
        let robot = DeltaRobot::paper();
        let lim = with_range(limits(v, a, None), Quantity::Velocity, [Range { lo: -v, hi: v }, Range { lo: -v * asym, hi: v }, Range { lo: -v, hi: v }]);
        let lim = with_range(lim, Quantity::Acceleration, [Range { lo: -a, hi: a }, Range { lo: -a, hi: a }, Range { lo: -a, hi: a * asym }]);
        let plan = plan_time_optimal(&task, &robot, &lim, &options(100)).unwrap();
        let w = vaj(&dense_usage(&plan.motion, &robot, &lim, 10_000.0));
        prop_assert!(w[0] <= 1.005 && w[1] <= 1.005, "{w:?}");
        prop_assert!(plan.margins.iter().all(|m| m.ok()), "exact extremes {:?}", plan.binding);
        prop_assert!(plan.planner != Planner::TimeOptimal || (plan.duration - plan.bound).abs() <= 1e-9 * plan.duration);
        let m = &plan.motion;
        let (s0, s1) = (m.at_time(0.0).unwrap(), m.at_time(m.duration()).unwrap());
        prop_assert!((s0.p - task.pick).norm() < 1e-12 && (s1.p - task.place).norm() < 1e-9);
        prop_assert!(s0.v.norm() < 1e-12 && s1.v.norm() < 1e-9);
        for b in breakpoints(m) {
            let (l, r) = (m.at_time(b - 1e-10).unwrap(), m.at_time(b + 1e-10).unwrap());
            prop_assert!((l.p - r.p).norm() < 1e-9 && (l.v - r.v).norm() < 1e-6);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Without jerk, the duration agrees with the brute-force TOPP. The brute force (constant
    /// acceleration per stage on a uniform grid) is first order in its stage length, so its time
    /// comes down by about half from 400 to 800 stages of what is left: the plan is no slower than
    /// its 800 stages, and within 0.5 % of the extrapolation `2·T(800) − T(400)`.
    #[test]
    fn bang_bang_matches_brute_force(task in task(), v in 2.0f64..5.0, a in 30.0f64..120.0, asym in 0.7f64..1.0) {
        let robot = DeltaRobot::paper();
        let lim = with_range(limits(v, a, None), Quantity::Velocity, [Range { lo: -v, hi: v }, Range { lo: -v * asym, hi: v }, Range { lo: -v, hi: v }]);
        let lim = with_range(lim, Quantity::Acceleration, [Range { lo: -a, hi: a }, Range { lo: -a, hi: a }, Range { lo: -a, hi: a * asym }]);
        let plan = plan_time_optimal(&task, &robot, &lim, &options(300)).unwrap();
        let (coarse, fine) = (brute_force_topp(&task, &robot, &lim, 400), brute_force_topp(&task, &robot, &lim, 800));
        let converged = 2.0 * fine - coarse;
        prop_assert!(plan.duration <= fine * 1.001, "{} vs brute force {fine} at 800 stages", plan.duration);
        prop_assert!((plan.duration / converged - 1.0).abs() < 0.005, "{} vs brute force extrapolated {converged}", plan.duration);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// With jerk: limits on a dense finite-difference resample (within 0.5 %) and on the exact
    /// extremes (1 + 1e-6), duration ≥ bound
    /// and ≥ the lower bound (a verified motion under the limits can never beat it),
    /// rest with zero acceleration at both ends, p, v, a continuous at every breakpoint, every
    /// sample on the door path.
    #[test]
    fn jerk_limited_meets_limits(task in jerk_task(), v in 2.5f64..5.0, a in 40.0f64..100.0, jk in 2000.0f64..12000.0) {
        let robot = DeltaRobot::paper();
        let lim = limits(v, a, Some(jk));
        let plan = plan_time_optimal(&task, &robot, &lim, &options(300)).unwrap();
        prop_assert!(plan.jerk_limited);
        let w = vaj(&dense_usage(&plan.motion, &robot, &lim, 10_000.0));
        prop_assert!(w[0] <= 1.005 && w[1] <= 1.005 && w[2] <= 1.005, "{w:?}");
        prop_assert!(plan.margins.iter().all(|m| m.ok()), "exact extremes {:?}", plan.binding);
        prop_assert!(plan.duration >= plan.bound * (1.0 - 1e-9), "{} < bound {}", plan.duration, plan.bound);
        prop_assert!(plan.duration >= plan.lower_bound, "{} < lower bound {}", plan.duration, plan.lower_bound);
        let m = &plan.motion;
        let (s0, s1) = (m.at_time(0.0).unwrap(), m.at_time(m.duration()).unwrap());
        prop_assert!(s0.v.norm() < 1e-12 && s1.v.norm() < 1e-9 && s0.a.norm() < 1e-9 && s1.a.norm() < 1e-6);
        let (e0, e1) = (m.at_time(1e-7).unwrap(), m.at_time(m.duration() - 1e-7).unwrap());
        prop_assert!(e0.a.norm() < 1e-3 && e1.a.norm() < 1e-3, "acceleration jumps at an end: {} {}", e0.a.norm(), e1.a.norm());
        for b in breakpoints(m) {
            let (l, r) = (m.at_time(b - 1e-9).unwrap(), m.at_time(b + 1e-9).unwrap());
            prop_assert!((l.p - r.p).norm() < 1e-8 && (l.v - r.v).norm() < 1e-6 && (l.a - r.a).norm() < 1e-4, "at {b}: {:?} {:?}", l.a, r.a);
        }
        // The paper's plan of the same task traces the same path (when its speed laws admit the task).
        if let Ok(paper) = Trajectory::plan(&task, 1.0, 1.0) {
            for k in 0..25 {
                let p = m.at_time(m.duration() * k as f64 / 24.0).unwrap().p;
                let dist = distance_to_paper_path(&paper, &p);
                prop_assert!(dist < 1e-9, "sample {k} is {dist:e} m off the door path");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// A warm start changes where the jerk stage's rounds begin, not what the plan guarantees:
    /// started from the plan of a move whose end is up to 15 mm away (on 100 nodes, as the belt
    /// moves' first plans), or from that plan up to 1.3 times slower, the plan keeps every limit
    /// on a dense resample and its exact extremes and comes within 0.5 % of the cold plan's
    /// duration (a flat optimum: the rounds may end on another point of it). A start three times
    /// too slow is not used, nor is any start without a jerk limit: the plan is the cold one, bit
    /// for bit.
    #[test]
    fn a_warm_start_keeps_every_guarantee(task in jerk_task(), shift in (-0.015f64..0.015, -0.015f64..0.015), v in 2.5f64..8.0,
                                          a in 60.0f64..300.0, jk in 2000.0f64..12000.0, slow in 1.0f64..1.3) {
        let robot = DeltaRobot::paper();
        let lim = limits(v, a, Some(jk));
        let near = PickPlace::new(task.pick, task.place + Vector3::new(shift.0, shift.1, 0.0), task.clearance_z, task.transition, 15.0, 30.0);
        prop_assume!(near.is_ok());
        let Ok(first) = plan_time_optimal(&near.unwrap(), &robot, &lim, &options(100)) else { return Ok(()) };
        let AnyMotion::Optimal(warm) = &first.motion else { return Ok(()) };
        let cold = plan_time_optimal(&task, &robot, &lim, &options(300)).unwrap();
        let plan = plan_time_optimal_from(&task, &robot, &lim, &options(300), Some(&warm.stretched(slow))).unwrap();
        let w = vaj(&dense_usage(&plan.motion, &robot, &lim, 10_000.0));
        prop_assert!(w[0] <= 1.005 && w[1] <= 1.005 && w[2] <= 1.005, "{w:?}");
        prop_assert!(plan.margins.iter().all(|m| m.ok()), "exact extremes {:?}", plan.binding);
        prop_assert!((plan.duration / cold.duration - 1.0).abs() < 5e-3, "warm {} s, cold {} s", plan.duration, cold.duration);
        let far = plan_time_optimal_from(&task, &robot, &lim, &options(300), Some(&warm.stretched(3.0))).unwrap();
        prop_assert_eq!(far.duration.to_bits(), cold.duration.to_bits());
        let free = limits(v, a, None);
        let (c, f) = (plan_time_optimal(&task, &robot, &free, &options(300)).unwrap(), plan_time_optimal_from(&task, &robot, &free, &options(300), Some(warm)).unwrap());
        prop_assert_eq!(c.duration.to_bits(), f.duration.to_bits());
    }
}

/// With the jerk limit set to the peak joint jerk of the paper's optimal plan (the largest p1 = p2
/// whose joint velocity and acceleration stay within the limits), the time-optimal plan under the
/// same limits is never slower than the paper's.
#[test]
fn never_slower_than_the_papers_optimum() {
    let robot = DeltaRobot::paper();
    let (v, a) = (4.0, 70.0);
    let limits = limits(v, a, None);
    let tasks = [([-0.14, 0.0, -0.78], [0.14, 0.0, -0.775], -0.75, 0.02), ([0.05, -0.08, -0.80], [-0.06, 0.07, -0.79], -0.76, 0.015)];
    for (pa, pg, zc, m) in tasks {
        // Slower vertical/horizontal accelerations keep the paper's plan within the limits.
        let task = PickPlace::new(Vector3::from(pa), Vector3::from(pg), zc, m, 8.0, 15.0).unwrap();
        let used = |p1: f64| {
            deltaph::limits::extremes::peak_usage(&Trajectory::plan(&task, p1, p1).unwrap(), &robot, &limits, 1000.0).unwrap().used
        };
        if used(0.05) > 1.0 {
            continue; // infeasible for the paper at any p1 in range
        }
        let (mut l, mut h) = (0.05, 3.0);
        if used(h) <= 1.0 {
            l = h;
        } else {
            for _ in 0..14 {
                let c = 0.5 * (l + h);
                if used(c) <= 1.0 {
                    l = c;
                } else {
                    h = c;
                }
            }
        }
        let paper = Trajectory::plan(&task, l, l).unwrap();
        // Peak joint jerk of the paper's plan: central differences of θ̈ at 20 kHz.
        let dt = 5e-5;
        let mut peak: f64 = 0.0;
        let mut cur = Cursor::default();
        let n = (paper.duration() / dt) as usize;
        let mut prev = paper.joint_at(&robot, 0.0, &mut cur).unwrap().alpha;
        for k in 1..=n {
            let al = paper.joint_at(&robot, k as f64 * dt, &mut cur).unwrap().alpha;
            peak = peak.max(((al - prev) / dt).amax());
            prev = al;
        }
        let lim = common::limits(v, a, Some(peak));
        let plan = plan_time_optimal(&task, &robot, &lim, &options(120)).unwrap();
        assert!(plan.duration <= paper.duration(), "{} > paper {} (p1 = {l}, jerk {peak})", plan.duration, paper.duration());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    /// The lower bound holds for another planner's motions: the paper's plan of a random task at a
    /// random p1 = p2 (on the same door path, from rest with zero acceleration), under limits set to
    /// its own exact extremes (velocity and acceleration per joint and side, jerk per joint), is
    /// never shorter than the bound. And the bound is more than the TOPP time: the jerk limit's
    /// cost at the rest ends is in it.
    #[test]
    fn the_lower_bound_holds_for_the_papers_plans(task in task(), p1 in 0.2f64..1.5) {
        let robot = DeltaRobot::paper();
        let Ok(paper) = Trajectory::plan(&task, p1, p1) else { return Ok(()) };
        let ex = extremes(&paper, &robot, &ExtremesRequest::kinematic(1000.0).with(Quantity::Jerk)).unwrap();
        // Limits set to the plan's own exact extremes, each side as it is (asymmetric ranges).
        let range = |q: Quantity| {
            [0, 1, 2].map(|j| Range { lo: ex.min(q, j).unwrap().value.min(-1e-9) * (1.0 + 1e-6), hi: ex.max(q, j).unwrap().value.max(1e-9) * (1.0 + 1e-6) })
        };
        let mut lim = with_range(limits(1.0, 1.0, Some(1.0)), Quantity::Velocity, range(Quantity::Velocity));
        lim = with_range(lim, Quantity::Acceleration, range(Quantity::Acceleration));
        lim = with_range(lim, Quantity::Jerk, range(Quantity::Jerk));
        let door = deltaph::task::door::DoorPath::new(&task).unwrap();
        let lb = lower_bound(&door, &robot, &lim).unwrap();
        let topp = lower_bound(&door, &robot, &lim.without_jerk()).unwrap();
        prop_assert!(lb <= paper.duration(), "bound {lb} above the paper's plan {} (p1 = {p1})", paper.duration());
        prop_assert!(lb > topp * (1.0 + 1e-4), "bound {lb} not above the TOPP time {topp}");
    }
}

/// A position limit the path itself breaks is an `InvalidTask` naming the limit, the joint and the
/// place (here the pick point itself, which the message names); malformed limits are `InvalidInput`.
#[test]
fn infeasible_and_malformed_limits_are_errors() {
    let robot = DeltaRobot::paper();
    let task = PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap();
    let lim = with_range(limits(4.0, 70.0, None), Quantity::Position, [Range { lo: -0.1, hi: 0.1 }; 3]);
    match plan_time_optimal(&task, &robot, &lim, &options(60)) {
        Err(Error::InvalidTask(m)) => assert!(m.contains("position limit") && m.contains("joint") && m.contains("the pick point"), "{m}"),
        other => panic!("expected InvalidTask, got {other:?}"),
    }
    assert!(matches!(plan_time_optimal(&task, &robot, &limits(4.0, 70.0, None), &options(3)), Err(Error::InvalidInput(_))));
    // A malformed range never reaches the planner: JointLimits refuses it.
    let mut j = deltaph::JointLimits::symmetric(1.0, 4.0, 70.0).unwrap();
    assert!(j.set(Quantity::Velocity, Some([Range { lo: 0.5, hi: 4.0 }; 3])).is_err());
    assert!(j.set(Quantity::Jerk, Some([Range { lo: -1.0, hi: -0.5 }; 3])).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// A tighter limit never shortens the cycle (within 0.2%: the SLP's local optimum, the
    /// tightening between nodes and the ≤ 0.1% acceptance stretch all move the result slightly).
    #[test]
    fn tighter_limit_never_shortens_the_cycle(task in jerk_task(), v in 2.5f64..5.0, a in 40.0f64..100.0, jk in 2000.0f64..12000.0, which in 0usize..3) {
        let robot = DeltaRobot::paper();
        let lim = limits(v, a, Some(jk));
        let plan = plan_time_optimal(&task, &robot, &lim, &options(300)).unwrap();
        let tighter = match which {
            0 => limits(0.9 * v, a, Some(jk)),
            1 => limits(v, 0.9 * a, Some(jk)),
            _ => limits(v, a, Some(0.9 * jk)),
        };
        let slower = plan_time_optimal(&task, &robot, &tighter, &options(300)).unwrap();
        prop_assert!(slower.duration >= plan.duration * (1.0 - 2e-3), "tighter limit {which}: {} < {}", slower.duration, plan.duration);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Asymmetric velocity and acceleration ranges plan faster than the symmetric ranges they
    /// contain (the smaller side on both sides), and each side holds on a dense resample and on
    /// the exact extremes.
    #[test]
    fn asymmetric_limits_beat_the_symmetric_ones_they_contain(task in task(), v in 2.0f64..4.0, a in 40.0f64..90.0, wide in 1.5f64..3.0, side in 0usize..2, jerk in prop::option::of(3000.0f64..12000.0)) {
        let robot = DeltaRobot::paper();
        let sym = limits(v, a, jerk);
        let r = |x: f64| if side == 0 { Range { lo: -x * wide, hi: x } } else { Range { lo: -x, hi: x * wide } };
        let asym = with_range(with_range(sym, Quantity::Velocity, [r(v); 3]), Quantity::Acceleration, [r(a); 3]);
        let fast = plan_time_optimal(&task, &robot, &asym, &options(300)).unwrap();
        let slow = plan_time_optimal(&task, &robot, &sym, &options(300)).unwrap();
        prop_assert!(fast.duration < slow.duration * (1.0 + 2e-3), "asymmetric {} vs symmetric {}", fast.duration, slow.duration);
        let w = dense_usage(&fast.motion, &robot, &asym, 20_000.0);
        prop_assert!(vaj(&w).iter().all(|u| *u <= 1.005), "{w:?}");
        prop_assert!(fast.margins.iter().all(|m| m.ok()));
    }
}

/// The reproducer of the refusals: the paper's robot, 20 cm at 1 cm rise with corners of 0.1 to
/// 1 mm and a jerk limit. Every one plans, keeps its limits and lasts at least the lower bound.
#[test]
fn tiny_corners_with_a_jerk_limit_plan() {
    let robot = DeltaRobot::paper();
    let lim = with_range(limits(3.0, 70.0, Some(8000.0)), Quantity::Position, [Range { lo: -1.5, hi: 1.5 }; 3]);
    for m in [1e-3, 5e-4, 3e-4, 2e-4, 1e-4] {
        let task = PickPlace::new(Vector3::new(-0.1, 0.0, -0.8), Vector3::new(0.1, 0.0, -0.8), -0.79, m, 15.0, 30.0).unwrap();
        let plan = plan_time_optimal(&task, &robot, &lim, &options(300)).unwrap();
        assert!(plan.margins.iter().all(|x| x.ok()), "corner {m}: {:?}", plan.binding);
        let w = vaj(&dense_usage(&plan.motion, &robot, &lim, 100_000.0));
        assert!(w.iter().all(|u| *u <= 1.005), "corner {m}: {w:?}");
        assert!(
            plan.duration >= plan.lower_bound && plan.duration < 2.0 * plan.lower_bound,
            "corner {m}: {} vs bound {}",
            plan.duration,
            plan.lower_bound
        );
    }
}

/// TCP limits hold on the exact extremes (the fit covers them) and on a dense resample, and a TCP
/// speed limit slows the motion.
#[test]
fn tcp_limits_hold_on_the_exact_extremes() {
    let robot = DeltaRobot::paper();
    let task = PickPlace::new(Vector3::new(-0.025, 0.0, -0.78), Vector3::new(0.025, 0.0, -0.775), -0.75, 0.03, 15.0, 30.0).unwrap();
    let free = plan_time_optimal(&task, &robot, &limits(4.0, 70.0, Some(8000.0)), &OptimalOptions::default()).unwrap();
    for (speed, acc, jerk) in
        [(Some(0.3), None, None), (None, Some(8.0), None), (None, None, Some(400.0)), (Some(0.5), Some(10.0), Some(800.0))]
    {
        let tcp = CartesianLimits::new(speed, acc, jerk).unwrap();
        let lim = Limits::new(limits(4.0, 70.0, Some(8000.0)).joint, tcp, None).unwrap();
        let plan = plan_time_optimal(&task, &robot, &lim, &OptimalOptions::default()).unwrap();
        assert!(plan.duration > free.duration, "{tcp:?} did not slow the motion");
        for m in plan.margins.iter().filter(|m| !m.quantity.is_joint()) {
            assert!(m.ok(), "{m:?}");
        }
        assert!(plan.margins.iter().any(|m| !m.quantity.is_joint() && m.used > 0.99), "no TCP limit binds: {:?}", plan.binding);
        let w = dense_usage(&plan.motion, &robot, &lim, 100_000.0);
        for q in Quantity::TCP {
            assert!(w[q.index()] <= 1.0 + 1e-6, "{q:?}: {}", w[q.index()]);
        }
    }
}
