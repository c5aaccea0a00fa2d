//! Shared by the integration tests of the time-optimal planner: limits in one line, a dense
//! resample of any motion with the usage of every limit, and an independent brute-force TOPP.

#![allow(dead_code)]

use deltaph::task::door::{DoorCursor, DoorPath};
use deltaph::{Cursor, DeltaDynamics, DeltaRobot, JointLimits, Limits, Motion, PickPlace, Quantity, Range};
use nalgebra::Vector3;

/// Joint limits: velocity `v`, acceleration `a` (symmetric), optional jerk, position ±2π rad (no
/// position limit in effect).
pub fn limits(v: f64, a: f64, jerk: Option<f64>) -> Limits {
    let mut j = JointLimits::symmetric(std::f64::consts::TAU, v, a).unwrap();
    if let Some(jk) = jerk {
        j = j.with_jerk(jk).unwrap();
    }
    Limits::joint(j).unwrap()
}

/// `limits` with the ranges of `quantity` replaced.
pub fn with_range(mut l: Limits, quantity: Quantity, ranges: [Range; 3]) -> Limits {
    l.joint.set(quantity, Some(ranges)).unwrap();
    l
}

/// The worst use of every limit of `limits` on a resample of `motion` at `rate` Hz plus every
/// piece start and its neighbours (±1e-9 s), each quantity computed from the Cartesian state and
/// the closed-form Cartesian jerk of the motion (`Motion::jerk_at`) by `DeltaRobot::joint_jerk`,
/// the torque by `DeltaDynamics::torques`: `[quantity index] → worst used`.
pub fn dense_usage<M: Motion>(motion: &M, robot: &DeltaRobot, limits: &Limits, rate: f64) -> [f64; Quantity::COUNT] {
    let mut times: Vec<f64> = (0..=((motion.duration() * rate) as usize)).map(|k| k as f64 / rate).collect();
    for i in 0..motion.piece_count() {
        let b = motion.piece_start(i);
        times.extend_from_slice(&[b - 1e-9, b, b + 1e-9]);
    }
    let mut worst = [0.0f64; Quantity::COUNT];
    let mut cur = Cursor::default();
    for &t in &times {
        let t = t.clamp(0.0, motion.duration());
        let st = motion.at_time_with(t, &mut cur).unwrap();
        let j = motion.jerk_at(t, &mut Cursor::default()).unwrap().unwrap();
        let jd = robot.joint_jerk(&st.p, &st.v, &st.a, &j).unwrap();
        let mut take = |q: Quantity, v: [f64; 3]| {
            for (k, x) in v.iter().enumerate().take(q.channels()) {
                if let Some(r) = limits.range(q, k) {
                    worst[q.index()] = worst[q.index()].max(r.usage(*x, true)).max(r.usage(*x, false));
                }
            }
        };
        take(Quantity::Position, jd.theta.into());
        take(Quantity::Velocity, jd.d1.into());
        take(Quantity::Acceleration, jd.d2.into());
        take(Quantity::Jerk, jd.d3.into());
        take(Quantity::TcpSpeed, [st.v.norm(), 0.0, 0.0]);
        take(Quantity::TcpAcceleration, [st.a.norm(), 0.0, 0.0]);
        take(Quantity::TcpJerk, [j.norm(), 0.0, 0.0]);
        if let Some(d) = limits.dynamics {
            take(Quantity::Torque, d.torques(robot, &st.p, &st.v, &st.a).unwrap().into());
        }
    }
    worst
}

/// A plausible lumped model of the paper's robot (kg, kg·m², m).
pub fn paper_dynamics(payload: f64) -> DeltaDynamics {
    DeltaDynamics::new(0.045, 0.6, 0.13, 0.08, 0.25, 0.4, payload, deltaph::robot::dynamics::CODOUREY_SPLIT, 9.81).unwrap()
}

/// An independent TOPP without jerk, by brute force: on a fine uniform grid, with the path
/// acceleration `u` constant over each stage and the limits checked at both of its ends, the
/// largest controllable `ṡ²` of every node is found by bisection (backward from rest at the end),
/// then the profile greedily forward from rest (bisection on `u`). No closed-form LP, no
/// verification, no tightening: it shares only the kinematics, the path and the dynamic model with
/// the planner. With a torque limit the torque at a node is `DeltaDynamics::torques(p, p'ṡ,
/// p'u + p''ṡ²)`, exactly affine in (ṡ², u), so it is taken from three evaluations of that function
/// (not from the planner's torque rows).
pub fn brute_force_topp(task: &PickPlace, robot: &DeltaRobot, lim: &Limits, m: usize) -> f64 {
    let door = DoorPath::new(task).unwrap();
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
            let (c, tb, ta) = match lim.dynamics.filter(|_| lim.has(Quantity::Torque)) {
                Some(d) => {
                    let tq = |x: f64, u: f64| d.torques(robot, &q.p, &(q.d1 * x.sqrt()), &(q.d1 * u + q.d2 * x)).unwrap();
                    let c = tq(0.0, 0.0);
                    (c, tq(1.0, 0.0) - c, tq(0.0, 1.0) - c)
                }
                None => (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
            };
            N { d1: jd.d1, d2: jd.d2, c, tb, ta }
        })
        .collect();
    let margin = |k: usize, x: f64, u: f64| {
        let n = &nodes[k];
        let mut worst = f64::INFINITY;
        for j in 0..3 {
            let vel = n.d1[j] * x.max(0.0).sqrt();
            let acc = n.d1[j] * u + n.d2[j] * x;
            let (v, a) = (lim.range(Quantity::Velocity, j).unwrap(), lim.range(Quantity::Acceleration, j).unwrap());
            worst = worst.min((v.hi - vel) / v.hi).min((vel - v.lo) / -v.lo).min((a.hi - acc) / a.hi).min((acc - a.lo) / -a.lo);
            if let Some(t) = lim.range(Quantity::Torque, j) {
                let tau = n.c[j] + n.tb[j] * x + n.ta[j] * u;
                worst = worst.min((t.hi - tau) / t.hi).min((tau - t.lo) / -t.lo);
            }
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
