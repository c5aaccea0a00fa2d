//! The time-optimal planner as a guarantee, over random robots, mountings, tasks (corners of 0.1 to
//! 20 mm), joint limits with and without jerk (asymmetric ranges included), TCP limits and torque:
//!
//! - a task feasible at rest (every point of the path reachable, inside the position limits, the
//!   gravity torque inside the torque limits, all checked here on 20 000 points of the path) is
//!   never refused, and one that is not is refused;
//! - every limit holds on the plan's exact extremes (`Margin::ok`, 1 + 1e-6) and on a 100 kHz
//!   resample whose joint quantities are finite differences of the inverse kinematics of the
//!   sampled positions, and whose TCP quantities are finite differences of the positions (≤ 1.005:
//!   the differences smear a jerk that jumps);
//! - the duration is at least the lower bound, and at most the paper's plan slowed uniformly to the
//!   same limits (the paper optimiser's p1 without jerk, each stretch computed here from the exact
//!   extremes);
//! - the floor under which the planner skips the slowed paper plan's search is at most that plan;
//! - the batch returns the same duration as one call.
//!
//! About 45 % of the generated cases are valid tasks in the robot's reach; CI runs 400 (about 180
//! planned), `PROPTEST_CASES=10000` the campaign of BENCHMARKS.md.

use deltaph::batch::{plan_batch, BatchPlanner, BatchTasks, Broadcast, Evaluation};
use deltaph::limits::extremes::{extremes, ExtremesRequest};
use deltaph::planners::optimal::fallback::floor;
use deltaph::planners::optimal::{plan_time_optimal, OptimalOptions};
use deltaph::planners::paper::optimize::{optimize_p1, DEFAULT_BOUNDS};
use deltaph::task::door::{DoorCursor, DoorPath};
use deltaph::{CartesianLimits, DeltaDynamics, DeltaRobot, Error, JointLimits, Limits, Motion, PickPlace, Quantity, Range, Trajectory};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A random case: robot, task, limits.
#[derive(Debug, Clone)]
struct Case {
    robot: DeltaRobot,
    task: PickPlace,
    limits: Limits,
}

fn range(mag: f64, asym: Option<f64>) -> Range {
    match asym {
        Some(f) if f > 1.0 => Range { lo: -mag * f, hi: mag },
        Some(f) => Range { lo: -mag, hi: mag / f },
        None => Range { lo: -mag, hi: mag },
    }
}

prop_compose! {
    fn case()(
        base in 0.1f64..0.25, plat in 0.03f64..0.08, upper in 0.2f64..0.45, lower in 0.6f64..1.1, mount in 0.0f64..std::f64::consts::TAU,
        (u, v) in (0.0f64..1.0, 0.0f64..1.0), (dir, dist) in (0.0f64..std::f64::consts::TAU, 0.005f64..0.4),
        (depth, dz) in (0.55f64..0.9, -0.05f64..0.05), rise in 0.001f64..0.06, log_m in -4.0f64..(-1.7),
        (va, ha) in (5.0f64..30.0, 10.0f64..60.0),
        (pos, vel, acc) in (0.8f64..2.0, 2.0f64..10.0, 30.0f64..300.0),
        asym in prop::option::of(0.5f64..2.0), jerk in prop::option::weighted(0.7, 500.0f64..20000.0),
        tcp in (prop::option::weighted(0.2, 0.2f64..3.0), prop::option::weighted(0.2, 3.0f64..60.0), prop::option::weighted(0.2, 300.0f64..20000.0)),
        torque in prop::option::weighted(0.2, (0.005f64..0.05, 0.1f64..0.6, 0.1f64..0.2, 0.01f64..0.1, 0.05f64..0.3, 0.1f64..0.5, 0.0f64..1.0, 2.0f64..40.0)),
    ) -> Option<Case> {
        let third = std::f64::consts::TAU / 3.0;
        let robot = DeltaRobot::new(base, plat, upper, lower, [mount, mount + third, mount + 2.0 * third]).ok()?;
        // A pick under the base, within the reach of the lower arm.
        let z = -(upper * 0.5 + lower * depth);
        let r = 0.35 * lower * u.sqrt();
        let a = Vector3::new(r * (v * std::f64::consts::TAU).cos(), r * (v * std::f64::consts::TAU).sin(), z);
        let g = Vector3::new(a.x + dist * dir.cos(), a.y + dist * dir.sin(), z + dz);
        robot.inverse(&a).ok()?;
        robot.inverse(&g).ok()?;
        let task = PickPlace::new(a, g, a.z.max(g.z) + rise, 10f64.powf(log_m), va, ha).ok()?;
        let mut j = JointLimits::new([Range::symmetric("p", pos).ok()?; 3], [range(vel, asym); 3], [range(acc, asym.map(|f| 1.0 / f)); 3]).ok()?;
        if let Some(jk) = jerk {
            j.set(Quantity::Jerk, Some([range(jk, asym); 3])).ok()?;
        }
        let dynamics = match torque {
            Some((ai, am, ac, em, fm, pm, pay, tau)) => {
                j.set(Quantity::Torque, Some([Range::symmetric("t", tau).ok()?; 3])).ok()?;
                Some(DeltaDynamics::new(ai, am, ac, em, fm, pm, pay, deltaph::robot::dynamics::CODOUREY_SPLIT, 9.81).ok()?)
            }
            None => None,
        };
        let limits = Limits::new(j, CartesianLimits::new(tcp.0, tcp.1, tcp.2).ok()?, dynamics).ok()?;
        Some(Case { robot, task, limits })
    }
}

/// Feasible at rest, checked on 20 000 points of the path: reachable, inside the position limits,
/// the gravity torque inside the torque limits (then a slow enough motion exists).
fn feasible_at_rest(c: &Case) -> bool {
    let door = DoorPath::new(&c.task).unwrap();
    let mut cur = DoorCursor::default();
    let n = 20_000;
    (0..=n).all(|k| {
        let p = door.eval(door.length() * k as f64 / n as f64, &mut cur).p;
        let Ok(theta) = c.robot.inverse(&p) else { return false };
        if c.robot.jacobian(&p).is_err() {
            return false;
        }
        let pos = c.limits.joint.get(Quantity::Position).unwrap();
        if (0..3).any(|j| theta[j] < pos[j].lo || theta[j] > pos[j].hi) {
            return false;
        }
        match (c.limits.joint.get(Quantity::Torque), c.limits.dynamics) {
            (Some(t), Some(d)) => {
                let tau = d.static_torques(&c.robot, &p, &theta).unwrap();
                (0..3).all(|j| tau[j] > t[j].lo && tau[j] < t[j].hi)
            }
            _ => true,
        }
    })
}

/// The worst use of every limit on a 100 kHz resample: θ from the inverse kinematics of the sampled
/// positions, θ̇, θ̈, θ⃛ and the TCP speed, acceleration and jerk by central finite differences
/// (θ̈ and the jerk from the second difference's first difference), the torque from
/// `DeltaDynamics::torques` at the sampled state.
fn resampled_usage<M: Motion>(m: &M, c: &Case) -> f64 {
    let dt = 1e-5;
    let n = (m.duration() / dt).ceil() as usize;
    let pos = |k: i64| m.at_time(k as f64 * dt).unwrap().p;
    let theta = |p: &Vector3<f64>| c.robot.inverse(p).unwrap();
    let mut worst = 0.0f64;
    let use_of = |q: Quantity, k: usize, v: f64| c.limits.range(q, k).map_or(0.0, |r| r.usage(v, v >= 0.0));
    // A window of five positions, k − 2 … k + 2.
    let mut w: Vec<Vector3<f64>> = (-2..=2).map(pos).collect();
    let mut th: Vec<Vector3<f64>> = w.iter().map(theta).collect();
    for k in 0..=n as i64 {
        if k > 0 {
            w.remove(0);
            th.remove(0);
            let p = pos(k + 2);
            th.push(theta(&p));
            w.push(p);
        }
        for j in 0..3 {
            let (a, b, c0, d, e) = (th[0][j], th[1][j], th[2][j], th[3][j], th[4][j]);
            worst = worst.max(use_of(Quantity::Position, j, c0));
            worst = worst.max(use_of(Quantity::Velocity, j, (d - b) / (2.0 * dt)));
            worst = worst.max(use_of(Quantity::Acceleration, j, (d - 2.0 * c0 + b) / (dt * dt)));
            worst = worst.max(use_of(Quantity::Jerk, j, (e - 2.0 * d + 2.0 * b - a) / (2.0 * dt * dt * dt)));
        }
        let v = (w[3] - w[1]) / (2.0 * dt);
        let acc = (w[3] - w[2] * 2.0 + w[1]) / (dt * dt);
        let jk = (w[4] - w[3] * 2.0 + w[1] * 2.0 - w[0]) / (2.0 * dt * dt * dt);
        worst = worst.max(use_of(Quantity::TcpSpeed, 0, v.norm())).max(use_of(Quantity::TcpAcceleration, 0, acc.norm()));
        worst = worst.max(use_of(Quantity::TcpJerk, 0, jk.norm()));
        if let (Some(d), true) = (c.limits.dynamics, c.limits.has(Quantity::Torque)) {
            let tau = d.torques(&c.robot, &w[2], &v, &acc).unwrap();
            for j in 0..3 {
                worst = worst.max(use_of(Quantity::Torque, j, tau[j]));
            }
        }
    }
    worst
}

/// The paper's plan at the paper optimiser's p1 (without jerk; the least-violating p1 when none
/// meets the limits) slowed uniformly until every limit holds on its exact extremes: each round
/// stretches by the largest `used^(1/order)`, torque by `√((τ − c)/(limit − c))` with `c` the
/// gravity torque at the extreme, until nothing breaks.
fn slowed_paper(c: &Case) -> Option<f64> {
    let search = optimize_p1(&c.task, &c.robot, &c.limits.without_jerk(), DEFAULT_BOUNDS, 1000.0).ok()?;
    let p1 = search.p1.unwrap_or(search.least_p1);
    let mut traj = Trajectory::plan(&c.task, p1, p1).ok()?;
    for _ in 0..20 {
        let ex = extremes(&traj, &c.robot, &ExtremesRequest::for_limits(&c.limits, 1000.0)).ok()?;
        let mut k: f64 = 1.0;
        for m in ex.margins(&c.limits, &traj).ok()? {
            if m.used <= 1.0 {
                continue;
            }
            k = k.max(match m.quantity {
                Quantity::Torque => {
                    let d = c.limits.dynamics?;
                    let p = traj.at_time(m.time).ok()?.p;
                    let rest = d.static_torques(&c.robot, &p, &c.robot.inverse(&p).ok()?).ok()?[m.joint - 1];
                    ((m.value - rest) / (m.limit - rest)).sqrt()
                }
                q => m.used.powf(1.0 / q.order() as f64),
            });
        }
        if k <= 1.0 {
            return Some(traj.duration());
        }
        traj = traj.stretched(k * (1.0 + 1e-9)).ok()?;
    }
    None
}

/// The batch's duration of the case (one task).
fn batch_duration(c: &Case) -> f64 {
    let (pick, place) = ([c.task.pick.x, c.task.pick.y, c.task.pick.z], [c.task.place.x, c.task.place.y, c.task.place.z]);
    let tasks = BatchTasks {
        picks: &[pick],
        places: &[place],
        clearance_z: Broadcast::Scalar(c.task.clearance_z),
        transition: Broadcast::Scalar(c.task.transition),
        vertical_accel: Broadcast::Scalar(c.task.vertical_accel),
        horizontal_accel: Broadcast::Scalar(c.task.horizontal_accel),
    };
    let eval = Evaluation { robot: Some(&c.robot), check_reachable: false, limits: Some(&c.limits), rate_hz: 1000.0 };
    plan_batch(&tasks, &BatchPlanner::TimeOptimal { options: OptimalOptions::default() }, &eval).unwrap().tasks[0].duration
}

/// 400 cases in CI; `PROPTEST_CASES` overrides it (an explicit `cases:` would ignore the variable).
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn the_time_optimal_planner_is_a_guarantee(c in case()) {
        let Some(c) = c else { return Ok(()) };
        let at_rest = feasible_at_rest(&c);
        let plan = plan_time_optimal(&c.task, &c.robot, &c.limits, &OptimalOptions { lower_bound: true, ..Default::default() });
        let plan = match plan {
            Ok(p) => p,
            Err(Error::InvalidTask(_) | Error::Unreachable(_) | Error::Singular(_)) if !at_rest => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("a task feasible at rest was refused: {e} ({c:?})"))),
        };
        prop_assert!(at_rest, "planned a task the rest check refuses ({c:?})");
        for m in &plan.margins {
            prop_assert!(m.ok(), "exact extremes: {} ({c:?})", m.describe());
        }
        let dense = resampled_usage(&plan.motion, &c);
        prop_assert!(dense <= 1.005, "100 kHz resample uses {dense} of a limit ({c:?})");
        prop_assert!(plan.duration >= plan.lower_bound, "duration {} below the lower bound {} ({c:?})", plan.duration, plan.lower_bound);
        if let Some(paper) = slowed_paper(&c) {
            prop_assert!(plan.duration <= paper * (1.0 + 1e-6), "{} slower than the slowed paper plan {paper} ({c:?})", plan.duration);
            prop_assert!(paper >= plan.lower_bound, "the slowed paper plan {paper} beats the lower bound {} ({c:?})", plan.lower_bound);
            // The floor that lets the planner skip the fallback's search bounds it (torque included).
            if let Some(fl) = floor(&c.task, &c.robot, &c.limits) {
                prop_assert!(fl <= paper * (1.0 + 1e-9), "the fallback's floor {fl} above the slowed paper plan {paper} ({c:?})");
            }
        }
        prop_assert_eq!(batch_duration(&c), plan.duration, "the batch differs from one call");
    }
}
