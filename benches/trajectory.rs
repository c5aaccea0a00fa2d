//! Planning and real-time sampling (criterion). `cargo bench --bench trajectory`.

use criterion::{criterion_group, criterion_main, Criterion};
use deltaph::{Cursor, DeltaRobot, Motion, PickPlace, Trajectory};
use nalgebra::Vector3;
use std::hint::black_box;

/// The paper's Case 1 task (Section 4.1).
pub fn case1() -> PickPlace {
    PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap()
}

fn bench(c: &mut Criterion) {
    let task = case1();
    let robot = DeltaRobot::paper();
    let traj = Trajectory::plan(&task, 0.5, 0.5).unwrap();
    let dt = 1e-3;
    let ticks = traj.tick_count(1.0 / dt).unwrap();
    let mut g = c.benchmark_group("trajectory");
    g.bench_function("plan", |b| b.iter(|| black_box(Trajectory::plan(black_box(&task), black_box(0.5), black_box(0.5)))));
    // Stateless sampling: a phase search and a cold PH inversion every call.
    let mut k = 0usize;
    g.bench_function("at_time_stateless", |b| {
        b.iter(|| {
            k = (k + 7) % ticks;
            black_box(traj.at_time(black_box(k as f64 * dt)))
        })
    });
    // A servo loop: consecutive ticks with the cursor carried over.
    let mut cur = Cursor::default();
    g.bench_function("at_time_servo_tick", |b| {
        b.iter(|| {
            k = (k + 1) % ticks;
            if k == 0 {
                cur = Cursor::default();
            }
            black_box(traj.at_time_with(black_box(k as f64 * dt), &mut cur))
        })
    });
    g.bench_function("joint_sample_servo_tick", |b| {
        b.iter(|| {
            k = (k + 1) % ticks;
            if k == 0 {
                cur = Cursor::default();
            }
            black_box(traj.joint_at(&robot, black_box(k as f64 * dt), &mut cur))
        })
    });
    g.bench_function("joint_extremes_1khz", |b| {
        b.iter(|| black_box(deltaph::limits::extremes::extremes(&traj, &robot, &deltaph::ExtremesRequest::kinematic(1000.0))))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
