//! The time-optimal planner under motor torque limits (issue 11): over random tasks and limits, the
//! torque limits hold on a dense resample computed by the model's own `torques` (not the planner's
//! rows), tightening the torque limit or adding payload never shortens the cycle, and without jerk
//! the duration agrees with a brute-force TOPP whose torque comes from `DeltaDynamics::torques`.

use deltaph::door::{DoorCursor, DoorPath};
use deltaph::dynamics::{DeltaDynamics, CODOUREY_SPLIT};
use deltaph::optimal::{plan_time_optimal, Bounds, OptimalLimits, OptimalOptions, OptimalPlan, ProfileCursor, TorqueLimit};
use deltaph::{DeltaRobot, Error, PickPlace};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A plausible lumped model of the paper's robot (kg, kg·m², m).
fn paper_dyn(payload: f64) -> DeltaDynamics {
    DeltaDynamics::new(0.045, 0.6, 0.13, 0.08, 0.25, 0.4, payload, CODOUREY_SPLIT, 9.81).unwrap()
}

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
    for &b in m.breakpoints() {
        times.extend_from_slice(&[b - 1e-9, b, b + 1e-9]);
    }
    let mut cur = ProfileCursor::default();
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

fn with_torque(lim: OptimalLimits, tau: f64, dynamics: DeltaDynamics) -> OptimalLimits {
    OptimalLimits { torque: Some(TorqueLimit { range: [Bounds::symmetric(tau); 3], dynamics }), ..lim }
}

/// An independent TOPP without jerk, by brute force (as in `optimal_props.rs`, with torque): on a
/// fine uniform grid with `u` constant per stage and the limits checked at both stage ends, the
/// largest controllable `ṡ²` by bisection backward from rest, then greedily forward. The torque at a
/// node is `DeltaDynamics::torques(p, p'ṡ, p'u + p''ṡ²)`, exactly affine in (ṡ², u), so it is
/// taken from three evaluations of that function.
fn brute_force_topp(task: &PickPlace, robot: &DeltaRobot, lim: &OptimalLimits, m: usize) -> f64 {
    let door = DoorPath::new(task).unwrap();
    let tl = lim.torque.unwrap();
    let h = door.length() / m as f64;
    let mut cur = DoorCursor::default();
    struct N {
        d1: Vector3<f64>,
        d2: Vector3<f64>,
        c: Vector3<f64>,
        tb: Vector3<f64>,
        ta: Vector3<f64>,
    }
    let nodes: Vec<N> = (0..=m)
        .map(|k| {
            let q = door.eval(k as f64 * h, &mut cur);
            let jd = robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3).unwrap();
            let tq = |x: f64, u: f64| tl.dynamics.torques(robot, &q.p, &(q.d1 * x.sqrt()), &(q.d1 * u + q.d2 * x)).unwrap();
            let c = tq(0.0, 0.0);
            N { d1: jd.d1, d2: jd.d2, c, tb: tq(1.0, 0.0) - c, ta: tq(0.0, 1.0) - c }
        })
        .collect();
    let margin = |k: usize, x: f64, u: f64| {
        let n = &nodes[k];
        let mut worst = f64::INFINITY;
        for j in 0..3 {
            let vel = n.d1[j] * x.max(0.0).sqrt();
            let acc = n.d1[j] * u + n.d2[j] * x;
            let tau = n.c[j] + n.tb[j] * x + n.ta[j] * u;
            let (v, a, t) = (lim.velocity[j], lim.acceleration[j], tl.range[j]);
            worst = worst
                .min((v.hi - vel) / v.hi)
                .min((vel - v.lo) / -v.lo)
                .min((a.hi - acc) / a.hi)
                .min((acc - a.lo) / -a.lo)
                .min((t.hi - tau) / t.hi)
                .min((tau - t.lo) / -t.lo);
        }
        worst
    };
    let stage = |k: usize, x: f64, top: f64| -> (f64, f64) {
        let f = |u: f64| {
            let next = x + 2.0 * h * u;
            margin(k, x, u).min(margin(k + 1, next, u)).min(next / (1.0 + top)).min((top - next) / (1.0 + top))
        };
        let (mut a, mut b) = (-x / (2.0 * h), (top - x) / (2.0 * h));
        for _ in 0..80 {
            let (c1, c2) = (a + (b - a) / 3.0, b - (b - a) / 3.0);
            if f(c1) < f(c2) {
                a = c1;
            } else {
                b = c2;
            }
        }
        let u = 0.5 * (a + b);
        (f(u), u)
    };
    let largest_u = |k: usize, x: f64, top: f64, u0: f64| {
        let ok = |u: f64| {
            let next = x + 2.0 * h * u;
            margin(k, x, u) >= -1e-12 && margin(k + 1, next, u) >= -1e-12 && next >= 0.0 && next <= top
        };
        let (mut good, mut bad) = (u0, (top - x) / (2.0 * h) + 1e-9);
        if ok(bad) {
            return bad;
        }
        for _ in 0..80 {
            let c = 0.5 * (good + bad);
            if ok(c) {
                good = c;
            } else {
                bad = c;
            }
        }
        good
    };
    let mut kmax = vec![0.0; m + 1];
    for k in (0..m).rev() {
        let (mut good, mut bad) = (0.0, 1e3);
        for _ in 0..60 {
            let c = 0.5 * (good + bad);
            if stage(k, c, kmax[k + 1]).0 >= -1e-12 {
                good = c;
            } else {
                bad = c;
            }
        }
        kmax[k] = good;
    }
    let mut x = vec![0.0; m + 1];
    for k in 0..m {
        let (_, u0) = stage(k, x[k], kmax[k + 1]);
        let u = largest_u(k, x[k], kmax[k + 1], u0);
        x[k + 1] = (x[k] + 2.0 * h * u).clamp(0.0, kmax[k + 1]);
    }
    (0..m).map(|k| 2.0 * h / (x[k].sqrt() + x[k + 1].sqrt())).sum()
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
        let base = OptimalLimits::symmetric(v, a, jerk);
        let free = plan_time_optimal(&task, &robot, &base, &options()).unwrap();
        let (peak, rest) = dense_torque(&free, &robot, &dynamics);
        let tau = rest + frac * (peak - rest);
        prop_assume!(tau > 1.05 * rest);
        let lim = with_torque(base, tau, dynamics);
        let plan = plan_time_optimal(&task, &robot, &lim, &options()).unwrap();
        let (used, _) = dense_torque(&plan, &robot, &dynamics);
        prop_assert!(used <= tau * (1.0 + 1e-6), "peak torque {used} N·m over the limit {tau} N·m");
        prop_assert!(plan.duration >= free.duration * (1.0 - 1e-9), "{} < {}", plan.duration, free.duration);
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
        if jerk.is_none() {
            prop_assert!(tighter.duration >= plan.duration * (1.0 - 2e-3), "tighter: {} < {}", tighter.duration, plan.duration);
            prop_assert!(heavier.duration >= plan.duration * (1.0 - 2e-3), "heavier: {} < {}", heavier.duration, plan.duration);
        }
        prop_assert!(dense_torque(&tighter, &robot, &dynamics).0 <= tight_tau * (1.0 + 1e-6));
        prop_assert!(dense_torque(&heavier, &robot, &heavy).0 <= tau * (1.0 + 1e-6));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Without jerk the torque-limited duration agrees with the brute-force TOPP within 0.3% (the
    /// issue asks 1%; rows that drop the gravity term miss by 0.5-5% here).
    #[test]
    fn torque_limited_matches_brute_force(task in task(), frac in 0.3f64..0.85, payload in 0.5f64..4.0) {
        let robot = DeltaRobot::paper();
        let dynamics = paper_dyn(payload);
        let base = OptimalLimits::symmetric(4.0, 80.0, None);
        let free = plan_time_optimal(&task, &robot, &base, &options()).unwrap();
        let (peak, rest) = dense_torque(&free, &robot, &dynamics);
        let tau = rest + frac * (peak - rest);
        prop_assume!(tau > 1.05 * rest);
        let lim = with_torque(base, tau, dynamics);
        let plan = plan_time_optimal(&task, &robot, &lim, &OptimalOptions { nodes: 300, ..Default::default() }).unwrap();
        let reference = brute_force_topp(&task, &robot, &lim, 600);
        prop_assert!((plan.duration / reference - 1.0).abs() < 3e-3, "planner {} s, brute force {} s", plan.duration, reference);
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
    let lim = with_torque(OptimalLimits::symmetric(4.0, 80.0, None), 0.5 * rest, dynamics);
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
    use deltaph::extremes::joint_extremes_for;
    use deltaph::limits::Quantity;
    let robot = DeltaRobot::paper();
    let dynamics = paper_dyn(1.0);
    let task = PickPlace::new(Vector3::new(-0.1, 0.04, -0.8), Vector3::new(0.11, -0.02, -0.78), -0.75, 0.02, 15.0, 30.0).unwrap();
    for jerk in [None, Some(8000.0)] {
        for tau in [None, Some(25.0)] {
            let base = OptimalLimits::symmetric(4.0, 70.0, jerk);
            let lim = match tau {
                Some(t) => with_torque(base, t, dynamics),
                None => base,
            };
            let plan = plan_time_optimal(&task, &robot, &lim, &options()).unwrap();
            let d = tau.map(|_| dynamics);
            let ex = joint_extremes_for(&plan.motion, &robot, d.as_ref(), jerk.is_some(), 1000.0).unwrap();
            for q in Quantity::ALL {
                assert_eq!(ex.get(q).is_some(), plan.extremes.get(q).is_some(), "{q:?} ({jerk:?}, {tau:?})");
                for j in 0..3 {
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
