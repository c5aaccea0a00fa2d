//! The time-optimal planner under motor torque limits: over random tasks and limits, the
//! torque limits hold on a dense resample computed by the model's own `torques` (not the planner's
//! rows), tightening the torque limit or adding payload never shortens the cycle, and without jerk
//! the duration agrees with a brute-force TOPP whose torque comes from `DeltaDynamics::torques`.

use deltaph::planners::optimal::{plan_time_optimal, OptimalOptions, OptimalPlan};
use deltaph::robot::dynamics::DeltaDynamics;
use deltaph::{Cursor, DeltaRobot, Error, Limits, Motion, PickPlace, Quantity, Range};
use nalgebra::Vector3;
use proptest::prelude::*;

mod common;
use common::{brute_force_topp, limits, paper_dynamics as paper_dyn};

/// Tasks in the paper robot's workspace, any horizontal direction.
fn task() -> impl Strategy<Value = PickPlace> {
    ((-0.12f64..0.12, -0.12f64..0.12), (-0.12f64..0.12, -0.12f64..0.12), -0.83f64..-0.77, -0.83f64..-0.77, 0.01f64..0.04, 0.01f64..0.03)
        .prop_filter_map("valid task", |((ax, ay), (gx, gy), az, gz, rise, m)| {
            let zc = az.max(gz) + rise;
            PickPlace::new(Vector3::new(ax, ay, az), Vector3::new(gx, gy, gz), zc, m, 15.0, 30.0).ok()
        })
        .prop_filter("a horizontal move of at least 1 cm", |t| t.horizontal_distance() > 0.01)
}

fn options() -> OptimalOptions {
    OptimalOptions { nodes: 120, ..Default::default() }
}

/// The worst torque use of `plan` (|τ|/limit, symmetric limit `tau`) and the largest gravity
/// torque along it, on a 10 kHz resample plus every breakpoint and its neighbours, with the torque
/// of `DeltaDynamics::torques` at the sampled TCP state.
fn dense_torque(plan: &OptimalPlan, robot: &DeltaRobot, dynamics: &DeltaDynamics) -> (f64, f64) {
    let m = &plan.motion;
    let rate = 10_000.0;
    let mut times: Vec<f64> = (0..=((m.duration() * rate) as usize)).map(|k| k as f64 / rate).collect();
    for i in 0..m.piece_count() {
        let b = m.piece_start(i);
        times.extend_from_slice(&[b - 1e-9, b, b + 1e-9]);
    }
    let mut cur = Cursor::default();
    let (mut peak, mut rest) = (0.0f64, 0.0f64);
    for &t in &times {
        let st = m.at_time_with(t.clamp(0.0, m.duration()), &mut cur).unwrap();
        let tau = dynamics.torques(robot, &st.p, &st.v, &st.a).unwrap();
        let g = dynamics.torques(robot, &st.p, &Vector3::zeros(), &Vector3::zeros()).unwrap();
        peak = peak.max(tau.amax());
        rest = rest.max(g.amax());
    }
    (peak, rest)
}

fn with_torque(lim: Limits, tau: f64, dynamics: DeltaDynamics) -> Limits {
    let mut joint = lim.joint;
    joint.set(Quantity::Torque, Some([Range::symmetric("torque", tau).unwrap(); 3])).unwrap();
    Limits::new(joint, lim.tcp, Some(dynamics)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// A torque limit between the gravity torque and the unconstrained plan's peak binds: the
    /// result keeps it on the dense resample (within the exact extremes' 1e-6), is no faster than
    /// without it, and is no faster with a tighter limit or a heavier payload.
    #[test]
    fn torque_limits_hold_and_never_shorten(task in task(), v in 2.5f64..5.0, a in 40.0f64..120.0, frac in 0.55f64..0.9, jerk in prop::option::of(4000.0f64..20000.0)) {
        let robot = DeltaRobot::paper();
        let dynamics = paper_dyn(0.5);
        let base = limits(v, a, jerk);
        let free = plan_time_optimal(&task, &robot, &base, &options()).unwrap();
        let (peak, rest) = dense_torque(&free, &robot, &dynamics);
        let tau = rest + frac * (peak - rest);
        prop_assume!(tau > 1.05 * rest);
        let lim = with_torque(base, tau, dynamics);
        let plan = plan_time_optimal(&task, &robot, &lim, &options()).unwrap();
        let (used, _) = dense_torque(&plan, &robot, &dynamics);
        prop_assert!(used <= tau * (1.0 + 1e-6), "peak torque {used} N·m over the limit {tau} N·m");
        // Not shorter to within the plans' own accuracy, 0.2 %: the jerk stage is a sequential LP
        // (a local method, as in `optimal_props.rs`), and without jerk TOPP-RA is exact on its
        // grid but the timing law's nodes are placed from the profile, so the two plans' laws
        // are not on the same grid. On 120 nodes a free plan is up to ~0.1 % above its converged
        // duration: one task came out 0.03 % shorter with the torque limit than without (its
        // regression case), both above the 4800-node free plan.
        prop_assert!(plan.duration >= free.duration * (1.0 - 2e-3), "{} < {}", plan.duration, free.duration);
        prop_assert!(plan.duration >= plan.bound * (1.0 - 1e-12));
        // Tighter torque limit, heavier payload: never shorter (to the planner's tolerances).
        let tight_tau = rest + 0.9 * (tau - rest);
        let tighter = plan_time_optimal(&task, &robot, &with_torque(base, tight_tau, dynamics), &options()).unwrap();
        let heavy = paper_dyn(0.6);
        let heavier = plan_time_optimal(&task, &robot, &with_torque(base, tau, heavy), &options());
        // A heavier payload can make gravity alone break the limit: then the error says so.
        let heavier = match heavier {
            Ok(p) => p,
            Err(Error::InvalidTask(m)) if m.contains("at rest") => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        };
        prop_assert!(tighter.duration >= plan.duration * (1.0 - 2e-3), "tighter: {} < {}", tighter.duration, plan.duration);
        prop_assert!(heavier.duration >= plan.duration * (1.0 - 2e-3), "heavier: {} < {}", heavier.duration, plan.duration);
        prop_assert!(dense_torque(&tighter, &robot, &dynamics).0 <= tight_tau * (1.0 + 1e-6));
        prop_assert!(dense_torque(&heavier, &robot, &heavy).0 <= tau * (1.0 + 1e-6));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Without jerk the torque-limited duration agrees with the brute-force TOPP within 0.3% (the
    /// target was 1%; rows that drop the gravity term miss by 0.5-5% here). The brute force is
    /// first order in its stage length (constant acceleration per stage) once its stages are fine
    /// enough, so the reference is its extrapolation `2·T(1200) − T(600)`, and the plan is no slower
    /// than its 1200 stages. (From 300 stages it is not yet first order: on one task 300, 600,
    /// 1200, 2400 stages give 0.35160, 0.34925, 0.34849, 0.34813 s against the plan's 0.34796 s, and
    /// `2·T(600) − T(300)` falls 0.3 % below the optimum.)
    #[test]
    fn torque_limited_matches_brute_force(task in task(), frac in 0.3f64..0.85, payload in 0.5f64..4.0) {
        let robot = DeltaRobot::paper();
        let dynamics = paper_dyn(payload);
        let base = limits(4.0, 80.0, None);
        let free = plan_time_optimal(&task, &robot, &base, &options()).unwrap();
        let (peak, rest) = dense_torque(&free, &robot, &dynamics);
        let tau = rest + frac * (peak - rest);
        prop_assume!(tau > 1.05 * rest);
        let lim = with_torque(base, tau, dynamics);
        let plan = plan_time_optimal(&task, &robot, &lim, &OptimalOptions { nodes: 300, ..Default::default() }).unwrap();
        let (coarse, fine) = (brute_force_topp(&task, &robot, &lim, 600), brute_force_topp(&task, &robot, &lim, 1200));
        let reference = 2.0 * fine - coarse;
        prop_assert!(plan.duration <= fine * 1.001, "planner {} s, brute force {fine} s at 1200 stages", plan.duration);
        prop_assert!((plan.duration / reference - 1.0).abs() < 3e-3, "planner {} s, brute force extrapolated {} s", plan.duration, reference);
    }
}

/// A torque limit that gravity alone breaks is an `InvalidTask` naming the torque, the joint and
/// the fix, before any timing is tried.
#[test]
fn torque_broken_at_rest_is_named() {
    let robot = DeltaRobot::paper();
    let task = PickPlace::new(Vector3::new(-0.1, 0.0, -0.8), Vector3::new(0.1, 0.0, -0.8), -0.78, 0.01, 15.0, 30.0).unwrap();
    let dynamics = paper_dyn(0.5);
    let rest = dynamics.torques(&robot, &task.pick, &Vector3::zeros(), &Vector3::zeros()).unwrap().amax();
    let lim = with_torque(limits(4.0, 80.0, None), 0.5 * rest, dynamics);
    match plan_time_optimal(&task, &robot, &lim, &options()) {
        Err(Error::InvalidTask(m)) => {
            assert!(m.contains("joint torque limit of joint") && m.contains("at rest") && m.contains("lighter payload"), "{m}");
        }
        other => panic!("expected InvalidTask, got {other:?}"),
    }
}

/// `static_torques` is the torque at rest of `torques`.
#[test]
fn static_torques_are_the_torques_at_rest() {
    let robot = DeltaRobot::paper();
    let dynamics = paper_dyn(1.0);
    for p in [Vector3::new(0.0, 0.0, -0.8), Vector3::new(0.1, -0.05, -0.75), Vector3::new(-0.08, 0.1, -0.85)] {
        let theta = robot.inverse(&p).unwrap();
        let a = dynamics.static_torques(&robot, &p, &theta).unwrap();
        let b = dynamics.torques(&robot, &p, &Vector3::zeros(), &Vector3::zeros()).unwrap();
        assert!((a - b).norm() <= 1e-12 * b.norm().max(1.0), "{a} vs {b}");
    }
}

/// `OptimalPlan::extremes` are the exact extremes of the returned motion, recomputed here, with
/// and without jerk and torque (after the final stretch too).
#[test]
fn plan_extremes_are_those_of_the_motion() {
    use deltaph::limits::extremes::{extremes, ExtremesRequest};
    let robot = DeltaRobot::paper();
    let dynamics = paper_dyn(1.0);
    let task = PickPlace::new(Vector3::new(-0.1, 0.04, -0.8), Vector3::new(0.11, -0.02, -0.78), -0.75, 0.02, 15.0, 30.0).unwrap();
    for jerk in [None, Some(8000.0)] {
        for tau in [None, Some(25.0)] {
            let base = limits(4.0, 70.0, jerk);
            let lim = match tau {
                Some(t) => with_torque(base, t, dynamics),
                None => base,
            };
            let plan = plan_time_optimal(&task, &robot, &lim, &options()).unwrap();
            let ex = extremes(&plan.motion, &robot, &ExtremesRequest::for_limits(&lim, 1000.0)).unwrap();
            for q in Quantity::ALL {
                assert_eq!(ex.get(q).is_some(), plan.extremes.get(q).is_some(), "{q:?} ({jerk:?}, {tau:?})");
                for j in 0..q.channels() {
                    for (a, b) in [(ex.max(q, j), plan.extremes.max(q, j)), (ex.min(q, j), plan.extremes.min(q, j))] {
                        if let (Some(a), Some(b)) = (a, b) {
                            let scale = a.value.abs().max(1e-9);
                            assert!(
                                (a.value - b.value).abs() <= 1e-7 * scale,
                                "{q:?} j{j}: {} vs {} ({jerk:?}, {tau:?})",
                                a.value,
                                b.value
                            );
                        }
                    }
                }
            }
        }
    }
}
