//! The exact-extremes guarantee (rust/limits/extremes.rs): every reported maximum and minimum, of
//! the joint angles, rates, accelerations and jerks and of the TCP speed, acceleration and jerk, is
//! attained (the value at the reported time equals it) and no dense sample exceeds it by more than
//! 1e-6 relative, over random tasks with short phases and extreme p1 included.

use deltaph::limits::extremes::{extremes, ExtremesRequest};
use deltaph::{Cursor, DeltaRobot, Motion, PickPlace, Quantity, Trajectory};
use nalgebra::Vector3;
use proptest::prelude::*;

const QS: [Quantity; 7] = [
    Quantity::Position,
    Quantity::Velocity,
    Quantity::Acceleration,
    Quantity::Jerk,
    Quantity::TcpSpeed,
    Quantity::TcpAcceleration,
    Quantity::TcpJerk,
];

/// Every channel of `QS` at `t`, `[quantity in QS][channel]`, computed here from the Cartesian
/// state and the closed-form Cartesian jerk.
fn channels(tr: &Trajectory, robot: &DeltaRobot, t: f64) -> [[f64; 3]; 7] {
    let c = tr.at_time(t).unwrap();
    let j = tr.jerk_at(t, &mut Cursor::default()).unwrap().unwrap();
    let d = robot.joint_jerk(&c.p, &c.v, &c.a, &j).unwrap();
    [d.theta.into(), d.d1.into(), d.d2.into(), d.d3.into(), [c.v.norm(), 0.0, 0.0], [c.a.norm(), 0.0, 0.0], [j.norm(), 0.0, 0.0]]
}

/// Checks the guarantee on `tr`, sampling every phase at `dense` points.
fn check(tr: &Trajectory, robot: &DeltaRobot, dense: usize) -> Result<(), TestCaseError> {
    let request = QS.iter().fold(ExtremesRequest::kinematic(1000.0), |r, q| r.with(*q));
    let ex = extremes(tr, robot, &request).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut scale = [0.0f64; 7];
    for (qi, q) in QS.into_iter().enumerate() {
        for j in 0..q.channels() {
            let (mx, mn) = (ex.max(q, j).unwrap(), ex.min(q, j).unwrap());
            scale[qi] = scale[qi].max(mx.value.abs()).max(mn.value.abs());
            // Attained: the reported value is the function's value at the reported time.
            for e in [mx, mn] {
                let v = channels(tr, robot, e.time)[qi][j];
                prop_assert!((v - e.value).abs() <= 1e-9 * (1.0 + v.abs()), "{q:?} j{j}: {} reported, {v} at t = {}", e.value, e.time);
            }
        }
    }
    for i in 0..tr.piece_count() {
        let (a, b) = (tr.piece_start(i), tr.piece_end(i));
        for k in 0..=dense {
            let t = a + (b - a) * k as f64 / dense as f64;
            // Inside the piece (its end is the next piece's start, where the jerk jumps).
            let t = if k == dense { b - 1e-12 * (b - a) } else { t };
            let values = channels(tr, robot, t);
            for (qi, (q, v)) in QS.into_iter().zip(values).enumerate() {
                let tol = 1e-6 * scale[qi] + 1e-9;
                for j in 0..q.channels() {
                    let (mx, mn) = (ex.max(q, j).unwrap().value, ex.min(q, j).unwrap().value);
                    prop_assert!(v[j] <= mx + tol && v[j] >= mn - tol, "{q:?} j{j} at t = {t} (phase {i}): {} outside [{mn}, {mx}]", v[j]);
                }
            }
        }
    }
    Ok(())
}

/// Tasks in the paper robot's workspace, transitions from 0.1 mm, p1 from 0 to 1000.
fn task() -> impl Strategy<Value = (PickPlace, f64)> {
    (
        (-0.15f64..0.15, -0.15f64..0.15, -0.85f64..-0.72),
        (-0.15f64..0.15, -0.15f64..0.15, -0.85f64..-0.72),
        0.003f64..0.05,
        -4.0f64..-1.3,
        1.0f64..40.0,
        1.0f64..60.0,
        prop_oneof![0.0f64..2.0, -1.0f64..3.0],
    )
        .prop_filter_map("a valid, reachable task", |(a, g, lift, log_m, a1, a3, p)| {
            let (a, g) = (Vector3::new(a.0, a.1, a.2), Vector3::new(g.0, g.1, g.2));
            let p1 = if (0.0..=2.0).contains(&p) { p } else { 10f64.powf(p) };
            let t = PickPlace::new(a, g, a.z.max(g.z) + lift, 10f64.powf(log_m), a1, a3).ok()?;
            let tr = Trajectory::plan(&t, p1, p1).ok()?;
            tr.check_reachable(&DeltaRobot::paper(), 200.0).ok()?;
            Some((t, p1))
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    #[test]
    fn extremes_are_exact((task, p1) in task()) {
        let tr = Trajectory::plan(&task, p1, p1).unwrap();
        check(&tr, &DeltaRobot::paper(), 200)?;
    }
}

/// The cases that a search sampling only the controller ticks under-reported (54.6 for 14,409 rad/s² and
/// 55.8 for 3.0e8), checked with a far denser sampling.
#[test]
fn short_phases_and_extreme_p1_do_not_hide_their_peak() {
    let robot = DeltaRobot::paper();
    let readme = |m: f64| PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, m, 15.0, 30.0).unwrap();
    let short = Trajectory::plan(&readme(1e-4), 0.5, 0.5).unwrap();
    let fast = Trajectory::plan(&readme(0.02), 1000.0, 1000.0).unwrap();
    for (tr, at_least) in [(&short, 14_000.0), (&fast, 2.9e8)] {
        check(tr, &robot, 20_000).unwrap();
        let ex = extremes(tr, &robot, &ExtremesRequest::kinematic(1000.0)).unwrap();
        let peak = (0..3)
            .map(|j| ex.max(Quantity::Acceleration, j).unwrap().value.abs().max(ex.min(Quantity::Acceleration, j).unwrap().value.abs()));
        assert!(peak.fold(0.0, f64::max) > at_least);
    }
}
