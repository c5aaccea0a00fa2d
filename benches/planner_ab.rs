//! Planning figures of the time-optimal planner for comparing two builds (no criterion: one
//! process, plain output, so that `valgrind --tool=callgrind` can count each case's instructions
//! and two builds can be run interleaved on a noisy machine):
//!
//!     cargo bench --bench planner_ab -- 15            # per case: median and best of 15 plans
//!     cargo bench --bench planner_ab -- 1 "c1 8000"   # one case (for callgrind)
//!     cargo bench --bench planner_ab -- rand 300      # 300 random tasks: duration, ms, planner
//!     cargo bench --bench planner_ab -- rand 100 torque  # the same with a torque limit on each
//!
//! The cases are benches/optimal.rs's: the paper's Case 1 (velocity 4, acceleration 70) and Case 2
//! (velocity 3, acceleration 70) without jerk and at 8000 and 2000 rad/s³, and Case 1 with a torque
//! limit of 4 N·m on a light arm. `rand` draws tasks on
//! the Case 1 robot (picks and places within ±0.2 m, corners 3-33 mm, jerk 2000-12000 rad/s³ in
//! 70 % of them, a TCP speed limit in 20 %) from a fixed seed, so two builds plan the same tasks.
//! `NODES`, `ROUNDS`, `RATE` and `TOL` in the environment override the options; `RAND_ONLY=k`
//! plans random task k alone.

use deltaph::planners::optimal::{plan_time_optimal, OptimalOptions};
use deltaph::{DeltaRobot, Limits, PickPlace};
use nalgebra::Vector3;
use std::time::Instant;
mod cases;
use cases::{case1, case2, lim, torque};

/// The default options with `NODES`, `ROUNDS`, `TOL` and `RATE` from the environment.
fn options() -> OptimalOptions {
    let mut o = OptimalOptions::default();
    if let Ok(v) = std::env::var("NODES") {
        o.nodes = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("ROUNDS") {
        o.max_rounds = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("TOL") {
        o.lp_tolerance = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("RATE") {
        o.verify_rate_hz = v.parse().unwrap();
    }
    o
}

fn rand_mode(n: usize, with_torque: bool) {
    let mut seed = 987654321u64;
    let mut rnd = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (_, robot) = case1();
    let o = options();
    // `RAND_ONLY=k`: plan task k alone (the draws of the others are still made).
    let only: Option<usize> = std::env::var("RAND_ONLY").ok().and_then(|v| v.parse().ok());
    let mut total = 0.0;
    for i in 0..n {
        let pick = Vector3::new(-0.2 + 0.4 * rnd(), -0.2 + 0.4 * rnd(), -0.85 + 0.1 * rnd());
        let place = Vector3::new(-0.2 + 0.4 * rnd(), -0.2 + 0.4 * rnd(), -0.85 + 0.1 * rnd());
        let up = pick.z.max(place.z) + 0.02 + 0.05 * rnd();
        let corner = 0.003 + 0.03 * rnd();
        let v = 2.5 + 2.5 * rnd();
        let a = 40.0 + 60.0 * rnd();
        let jk = if rnd() < 0.3 { None } else { Some(2000.0 + 10000.0 * rnd()) };
        let tcp = rnd() < 0.2;
        let Ok(task) = PickPlace::new(pick, place, up, corner, 15.0, 30.0) else {
            println!("{i} badtask");
            continue;
        };
        let mut l = lim(v, a, jk);
        if tcp {
            l.tcp.speed = Some(1.5 + rnd());
        }
        if with_torque {
            // A light arm (gravity takes about 1.7 N·m): limits from 2.5 to 8 N·m.
            l = torque(l, 2.5 + 5.5 * rnd());
        }
        if only.is_some_and(|k| k != i) {
            continue;
        }
        let s = Instant::now();
        let r = plan_time_optimal(&task, &robot, &l, &o);
        let dt = s.elapsed().as_secs_f64();
        total += dt;
        match r {
            Ok(p) => println!(
                "{i} {:.9} {:.2} {:?} {} it={} lp={} ref={} st={:.5} jk={jk:?}",
                p.duration,
                dt * 1e3,
                p.planner,
                p.binding.used,
                p.iterations,
                p.lp_iterations,
                p.refinements,
                p.stretch
            ),
            Err(e) => println!("{i} ERR {}", e.message().chars().take(60).collect::<String>()),
        }
    }
    eprintln!("total {:.3} s", total);
}

fn main() {
    // `cargo bench` appends `--bench`: only the plain arguments count.
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    if args.first().map(String::as_str) == Some("rand") {
        let with_torque = args.get(2).map(String::as_str) == Some("torque");
        rand_mode(args.get(1).map(|s| s.parse().expect("rand N: a count")).unwrap_or(200), with_torque);
        return;
    }
    let reps: usize = args.first().map(|s| s.parse().expect("a repeat count")).unwrap_or(20);
    let only: Option<String> = args.get(1).cloned();
    let o = options();
    let (t1, r1) = case1();
    let (t2, r2) = case2();
    let cases: Vec<(&str, &PickPlace, &DeltaRobot, Limits)> = vec![
        ("c1 none", &t1, &r1, lim(4.0, 70.0, None)),
        ("c1 8000", &t1, &r1, lim(4.0, 70.0, Some(8000.0))),
        ("c1 2000", &t1, &r1, lim(4.0, 70.0, Some(2000.0))),
        ("c2 none", &t2, &r2, lim(3.0, 70.0, None)),
        ("c2 8000", &t2, &r2, lim(3.0, 70.0, Some(8000.0))),
        ("c2 2000", &t2, &r2, lim(3.0, 70.0, Some(2000.0))),
        ("c1 torque none", &t1, &r1, torque(lim(4.0, 70.0, None), 4.0)),
        ("c1 torque 8000", &t1, &r1, torque(lim(4.0, 70.0, Some(8000.0)), 4.0)),
    ];
    for (name, t, r, l) in &cases {
        if let Some(f) = &only {
            if !name.contains(f.as_str()) {
                continue;
            }
        }
        let mut times = vec![];
        let mut p = None;
        for _ in 0..reps {
            let s = Instant::now();
            p = Some(plan_time_optimal(t, r, l, &o).unwrap());
            times.push(s.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let p = p.unwrap();
        println!(
            "{name}: median {:.3} ms min {:.3}  T={:.6} it={} lp={} ref={} stretch={:.5} {:?}",
            times[reps / 2],
            times[0],
            p.duration,
            p.iterations,
            p.lp_iterations,
            p.refinements,
            p.stretch,
            p.planner
        );
    }
}
