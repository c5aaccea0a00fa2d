//! Property tests of the production cycle over random sequences of picks: one time base, the
//! moves' own plans shifted, and continuity of position, velocity and acceleration at every join.

use deltaph::motion::cycle::{Cycle, DwellAt};
use deltaph::{Cursor, Motion, PickPlace, Trajectory};
use nalgebra::Vector3;
use proptest::prelude::*;

fn point() -> impl Strategy<Value = Vector3<f64>> {
    (-0.15..0.15f64, -0.15..0.15f64, -0.82..-0.78f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn door(a: Vector3<f64>, b: Vector3<f64>, m: f64, p1: f64) -> Option<Trajectory> {
    let task = PickPlace::new(a, b, -0.77, m, 15.0, 30.0).ok()?;
    Trajectory::plan(&task, p1, p1).ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn cycle_is_continuous_and_on_one_time_base(
        pts in prop::collection::vec(point(), 2..5),
        m in 0.005..0.03f64,
        p1 in 0.1..1.5f64,
        dwell in 0.0..0.1f64,
    ) {
        // pick → place → pick ... back to the first point (a returning cycle)
        let mut moves = Vec::new();
        for k in 0..pts.len() {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            // realistic moves (>= 30 mm apart): on a move of a few mm the paper's jerk is so large
            // that a 1e-8 s step says nothing about continuity
            prop_assume!((b - a).xy().norm() >= 0.03);
            let t = door(a, b, m, p1);
            // points too close horizontally, or an unplannable task: not this property
            prop_assume!(t.is_some());
            moves.extend(t);
        }
        let mut it = moves.iter().cloned();
        let mut c = Cycle::new(it.next().unwrap(), dwell).unwrap();
        for (k, mv) in it.enumerate() {
            let at = if k % 2 == 0 { DwellAt::Place } else { DwellAt::Pick };
            c.append(dwell, at, mv).unwrap();
        }
        let total: f64 = moves.iter().map(|t| t.duration()).sum::<f64>() + dwell * moves.len() as f64;
        prop_assert!((c.duration() - total).abs() <= 1e-12 * total);
        prop_assert!((c.end_point() - c.start_point()).norm() < 1e-12);
        // each move is its own plan, shifted
        for e in c.entries() {
            if let deltaph::motion::cycle::Step::Move(mv) = &e.step {
                for k in 0..=16 {
                    let t = e.duration * k as f64 / 16.0;
                    let (a, b) = (c.at_time(e.start + t).unwrap(), mv.at_time(t).unwrap());
                    prop_assert!((a.p - b.p).norm() < 1e-9);
                }
            }
        }
        // continuity across every piece start (moves' phases, dwells, joins)
        // A jump does not shrink with the step; a continuous quantity's difference does (linearly,
        // at whatever jerk the paper's law has in a short phase): compare two steps.
        let eps = 1e-8;
        for i in 1..c.piece_count() {
            let t = c.piece_start(i);
            let (l, r) = (c.at_time(t - eps).unwrap(), c.at_time(t + eps).unwrap());
            let (l2, r2) = (c.at_time(t - eps / 10.0).unwrap(), c.at_time(t + eps / 10.0).unwrap());
            prop_assert!((r.p - l.p - (l.v + r.v) * eps).norm() < 1e-11, "p at {}", c.piece_name(i));
            let (dv, dv2) = ((r.v - l.v).norm(), (r2.v - l2.v).norm());
            prop_assert!(dv2 <= 0.2 * dv + 1e-9, "v jumps at {}: {} vs {}", c.piece_name(i), l.v, r.v);
            let (da, da2) = ((r.a - l.a).norm(), (r2.a - l2.a).norm());
            prop_assert!(da2 <= 0.2 * da + 1e-6, "a jumps at {}: {} vs {}", c.piece_name(i), l.a, r.a);
        }
        // a cursor walk over the ticks equals fresh samples
        let mut cur = Cursor::default();
        let n = c.tick_count(500.0).unwrap();
        for k in 0..n {
            let t = k as f64 / 500.0;
            let (a, b) = (c.at_time_with(t, &mut cur).unwrap(), c.at_time(t).unwrap());
            prop_assert!((a.p - b.p).norm() < 1e-10);
        }
    }
}
