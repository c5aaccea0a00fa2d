//! Per-point kinematics on the paper's robot (criterion). `cargo bench --bench kinematics`.

use criterion::{criterion_group, criterion_main, Criterion};
use deltaph::DeltaRobot;
use nalgebra::Vector3;
use std::hint::black_box;

fn points() -> Vec<Vector3<f64>> {
    // A fixed spread of workspace points, cycled so that branch prediction sees real variety.
    let r = DeltaRobot::paper();
    (0..1024)
        .map(|k| {
            let a = k as f64 * 0.618_033_988_749_895;
            r.forward(&Vector3::new(0.2 + 0.5 * (a.fract()), 0.2 + 0.5 * ((a * 1.3).fract()), 0.2 + 0.5 * ((a * 1.7).fract()))).unwrap()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let r = DeltaRobot::paper();
    let pts = points();
    let (v, a) = (Vector3::new(0.8, -0.3, 0.4), Vector3::new(10.0, 5.0, -20.0));
    let mut g = c.benchmark_group("kinematics");
    let mut k = 0usize;
    g.bench_function("inverse", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(r.inverse(black_box(&pts[k])))
        })
    });
    let thetas: Vec<_> = pts.iter().map(|p| r.inverse(p).unwrap()).collect();
    g.bench_function("forward", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(r.forward(black_box(&thetas[k])))
        })
    });
    g.bench_function("jacobian", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(r.jacobian(black_box(&pts[k])))
        })
    });
    g.bench_function("joint_motion", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(r.joint_motion(black_box(&pts[k]), black_box(&v), black_box(&a)))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
