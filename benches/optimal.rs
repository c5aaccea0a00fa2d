//! The time-optimal planner (criterion): planning without and with the jerk limit, and real-time
//! sampling of the result against the paper's `Trajectory` (`cargo bench --bench optimal`; the
//! baseline is `cargo bench --bench trajectory`).

use criterion::{criterion_group, criterion_main, Criterion};
use deltaph::planners::optimal::{lower_bound, plan_time_optimal, OptimalOptions, ProfileCursor};
use deltaph::{AnyMotion, Cursor, Motion, Trajectory};
use std::hint::black_box;

mod cases;
use cases::{case1, case2, lim};

fn bench(c: &mut Criterion) {
    let (task, robot) = case1();
    let options = OptimalOptions::default();
    let mut g = c.benchmark_group("optimal");
    g.sample_size(10);
    for (name, jerk) in [("plan_no_jerk", None), ("plan_jerk_8000", Some(8000.0)), ("plan_jerk_2000", Some(2000.0))] {
        let lim = lim(4.0, 70.0, jerk);
        g.bench_function(name, |b| b.iter(|| black_box(plan_time_optimal(black_box(&task), &robot, &lim, &options))));
    }
    // Case 2 with the jerk limit (the jerk stage's LPs dominate these).
    let (task2, robot2) = case2();
    for (name, jerk) in [("plan_case2_jerk_8000", 8000.0), ("plan_case2_jerk_2000", 2000.0)] {
        let lim = lim(3.0, 70.0, Some(jerk));
        g.bench_function(name, |b| b.iter(|| black_box(plan_time_optimal(black_box(&task2), &robot2, &lim, &options))));
    }
    // The lower bound alone (computed on demand, not part of the plans above).
    let l2 = lim(3.0, 70.0, Some(8000.0));
    g.bench_function("lower_bound_case2_jerk_8000", |b| b.iter(|| black_box(lower_bound(black_box(&task2), &robot2, &l2))));
    let plan = plan_time_optimal(&task, &robot, &lim(4.0, 70.0, Some(8000.0)), &options).unwrap();
    let AnyMotion::Optimal(motion) = plan.motion else { panic!("Case 1 plans time-optimally") };
    let dt = 1e-3;
    let ticks = (motion.duration() / dt) as usize + 1;
    let mut k = 0usize;
    let mut cur = ProfileCursor::default();
    g.sample_size(100);
    // What streams and exports call (the `Motion` interface: p, v, a), then the state with jerk.
    let mut mcur = Cursor::default();
    g.bench_function("at_time_servo_tick", |b| {
        b.iter(|| {
            k = (k + 1) % ticks;
            if k == 0 {
                mcur = Cursor::default();
            }
            black_box(Motion::at_time_with(&motion, black_box(k as f64 * dt), &mut mcur))
        })
    });
    g.bench_function("state_with_jerk_servo_tick", |b| {
        b.iter(|| {
            k = (k + 1) % ticks;
            if k == 0 {
                cur = ProfileCursor::default();
            }
            black_box(motion.at_time_with(black_box(k as f64 * dt), &mut cur))
        })
    });
    // The paper's trajectory on the same task, same loop, for the per-tick comparison.
    let traj = Trajectory::plan(&task, 0.5, 0.5).unwrap();
    let tticks = traj.tick_count(1.0 / dt).unwrap();
    let mut tcur = Cursor::default();
    g.bench_function("paper_at_time_servo_tick", |b| {
        b.iter(|| {
            k = (k + 1) % tticks;
            if k == 0 {
                tcur = Cursor::default();
            }
            black_box(traj.at_time_with(black_box(k as f64 * dt), &mut tcur))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
