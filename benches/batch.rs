//! Batch planning throughput (criterion): the paper's plan alone, with reachability, and the
//! bracket optimiser on 1 and 2 threads. `cargo bench --bench batch`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use deltaph::batch::{plan_batch, BatchPlanner, BatchTasks, Broadcast, Evaluation};
use deltaph::{DeltaRobot, JointLimits};
use std::hint::black_box;

/// `n` moves between two 10 cm squares of the paper robot's workspace (deterministic).
fn moves(n: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let side = (n as f64).sqrt().ceil() as usize;
    let at = |k: usize, x0: f64, z: f64| [x0 + 0.1 * (k % side) as f64 / side as f64, -0.05 + 0.1 * (k / side) as f64 / side as f64, z];
    ((0..n).map(|k| at(k, -0.2, -0.80)).collect(), (0..n).map(|k| at(n - 1 - k, 0.1, -0.78)).collect())
}

fn tasks<'a>(picks: &'a [[f64; 3]], places: &'a [[f64; 3]]) -> BatchTasks<'a> {
    BatchTasks {
        picks,
        places,
        clearance_z: Broadcast::Scalar(-0.75),
        transition: Broadcast::Scalar(0.02),
        vertical_accel: Broadcast::Scalar(15.0),
        horizontal_accel: Broadcast::Scalar(30.0),
    }
}

fn bench(c: &mut Criterion) {
    let robot = DeltaRobot::paper();
    let limits = JointLimits::symmetric(1.2, 4.0, 70.0).unwrap();
    let paper = BatchPlanner::Paper { p1: Broadcast::Scalar(0.5) };
    let mut g = c.benchmark_group("batch");
    g.sample_size(10);

    let (a, b) = moves(200_000);
    g.throughput(Throughput::Elements(a.len() as u64));
    g.bench_function("paper_plan_only_200k", |bch| bch.iter(|| black_box(plan_batch(&tasks(&a, &b), &paper, &Evaluation::default()))));

    let (a, b) = moves(512);
    let reach = Evaluation { robot: Some(&robot), check_reachable: true, ..Evaluation::default() };
    g.throughput(Throughput::Elements(a.len() as u64));
    g.bench_function("paper_reachable_1khz_512", |bch| bch.iter(|| black_box(plan_batch(&tasks(&a, &b), &paper, &reach))));

    let (a, b) = moves(16);
    let opt = BatchPlanner::OptimizeP1 { bounds: deltaph::planners::paper::optimize::DEFAULT_BOUNDS };
    let limits = deltaph::Limits::joint(limits).unwrap();
    let eval = Evaluation { robot: Some(&robot), limits: Some(&limits), ..Evaluation::default() };
    g.throughput(Throughput::Elements(a.len() as u64));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(format!("optimize_16_threads_{threads}"), |bch| {
            bch.iter(|| pool.install(|| black_box(plan_batch(&tasks(&a, &b), &opt, &eval))))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
