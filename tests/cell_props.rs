//! Property tests of the cell's swept-box distances against brute-force fine subdivision, and of
//! the clearance line against the door path it produces.

use deltaph::error::Error;
use deltaph::planners::paper::Trajectory;
use deltaph::task::cell::{segment_signed_distance, Aabb, Cell};
use deltaph::Motion;
use nalgebra::Vector3;
use proptest::prelude::*;

fn boxed(c: [f64; 3], half: [f64; 3]) -> Aabb {
    let c = Vector3::from(c);
    let h = Vector3::from(half);
    Aabb::new(c - h, c + h).unwrap()
}

/// The minimum signed distance over `n + 1` evenly spaced positions of the moving box.
fn brute(moving: &Aabb, p0: &Vector3<f64>, p1: &Vector3<f64>, fixed: &Aabb, n: usize) -> f64 {
    (0..=n)
        .map(|k| {
            let p = p0 + (p1 - p0) * (k as f64 / n as f64);
            moving.translated(&p).signed_distance(fixed)
        })
        .fold(f64::INFINITY, f64::min)
}

fn coord() -> impl Strategy<Value = f64> {
    -2.0..2.0f64
}
fn half() -> impl Strategy<Value = f64> {
    0.0..1.0f64
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The closed-form minimum is never above any sampled value and, the signed distance being
    /// 1-Lipschitz, at most half a subdivision step below the sampled minimum.
    #[test]
    fn swept_distance_matches_fine_subdivision(
        c in prop::array::uniform3(coord()), h in prop::array::uniform3(half()),
        ph in prop::array::uniform3(half()),
        p0 in prop::array::uniform3(-4.0..4.0f64), p1 in prop::array::uniform3(-4.0..4.0f64),
    ) {
        let fixed = boxed(c, h);
        let part = boxed([0.0; 3], ph);
        let (p0, p1) = (Vector3::from(p0), Vector3::from(p1));
        let (d, s) = segment_signed_distance(&part, &p0, &p1, &fixed);
        let n = 1500;
        let b = brute(&part, &p0, &p1, &fixed, n);
        let step = (p1 - p0).norm() / n as f64;
        prop_assert!(d <= b + 1e-12, "exact {d} above sampled {b}");
        prop_assert!(d >= b - 0.5 * step - 1e-12, "exact {d} far below sampled {b} (step {step})");
        prop_assert!((0.0..=1.0).contains(&s));
        // The reported point does reach the reported distance.
        let at = part.translated(&(p0 + (p1 - p0) * s)).signed_distance(&fixed);
        prop_assert!((at - d).abs() < 1e-9, "value at s {at} vs {d}");
    }

    /// The report over a polyline is the minimum of the segment minima, and its lower bound is below
    /// the fine-sampled distance of the true (curved) path.
    #[test]
    fn report_bounds_a_curved_path(
        c in prop::array::uniform3(-0.5..0.5f64), h in prop::array::uniform3(0.01..0.3f64),
        ph in prop::array::uniform3(0.0..0.1f64), radius in 0.2..1.0f64, samples in 3usize..40,
    ) {
        // A circle of the given radius in the xz plane, traversed once in 1 s.
        let w = std::f64::consts::TAU;
        let path = |t: f64| Vector3::new(radius * (w * t).cos(), 0.05, radius * (w * t).sin());
        let accel = |t: f64| -w * w * Vector3::new(radius * (w * t).cos(), 0.0, radius * (w * t).sin());
        let fixed = boxed(c, h);
        let cell = Cell::new(vec![fixed], Some(boxed([0.0; 3], ph)), Vector3::zeros(), 0.0).unwrap();
        let ts: Vec<f64> = (0..samples).map(|k| k as f64 / (samples - 1) as f64).collect();
        let ps: Vec<_> = ts.iter().map(|&t| path(t)).collect();
        let acc: Vec<_> = ts.iter().map(|&t| accel(t)).collect();
        let r = cell.clearance_with_accel(&ps, &acc, &ts).unwrap();
        let pc = r.partitions[0];
        // Polyline minimum = min over segments.
        let seg = ps.windows(2).map(|q| segment_signed_distance(cell.part(), &q[0], &q[1], &fixed).0).fold(f64::INFINITY, f64::min);
        prop_assert!((pc.distance - seg).abs() < 1e-12);
        // |a| is constant on a circle, so h²/8·|a| is a true bound: the lower bound holds.
        let truth = (0..=4000)
            .map(|k| cell.part_at(&path(k as f64 / 4000.0)).signed_distance(&fixed))
            .fold(f64::INFINITY, f64::min);
        prop_assert!(pc.lower_bound <= truth + 1e-9, "lower bound {} above the true minimum {truth}", pc.lower_bound);
        // And the finite-difference estimate is close to the exact bound (within the sagitta law).
        let fd = cell.clearance(&ps, &ts).unwrap();
        prop_assert!(fd.chord_error <= r.chord_error + 1e-12);
    }

}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// A task derived from a cell with one wall between pick and place: either the derivation
    /// refuses it naming the partition (a stroke beside the wall), or its door path clears the wall
    /// by the margin (up to the chord error at 1 kHz).
    #[test]
    fn derived_door_path_clears(
        wx in -0.18..0.12f64, thick in 0.0..0.03f64, top in -0.76..-0.60f64,
        half_part in 0.0..0.02f64, depth in 0.0..0.04f64, tool in -0.03..0.0f64, margin in 0.0..0.01f64,
        transition in 0.005..0.03f64,
    ) {
        let wall = Aabb::new(Vector3::new(wx, -0.2, -0.9), Vector3::new(wx + thick, 0.2, top)).unwrap();
        let part = Aabb::new(Vector3::new(-half_part, -half_part, -depth), Vector3::new(half_part, half_part, 0.0)).unwrap();
        let cell = Cell::new(vec![wall], Some(part), Vector3::new(0.0, 0.0, tool), margin).unwrap();
        let (pick, place) = (Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.78));
        match cell.task(&pick, &place, transition, 15.0, 30.0) {
            Err(Error::Collision(m)) => prop_assert!(m.contains("partition 0")),
            Err(e) => prop_assert!(false, "unexpected {e:?}"),
            Ok(task) => {
                let traj = Trajectory::plan(&task, 0.5, 0.5).unwrap();
                let n = (traj.duration() * 1000.0).ceil() as usize + 1;
                let ts: Vec<f64> = (0..n).map(|k| (k as f64 / 1000.0).min(traj.duration())).collect();
                let st: Vec<_> = ts.iter().map(|&t| traj.at_time(t).unwrap()).collect();
                let ps: Vec<_> = st.iter().map(|s| s.p).collect();
                let acc: Vec<_> = st.iter().map(|s| s.a).collect();
                let r = cell.clearance_with_accel(&ps, &acc, &ts).unwrap();
                prop_assert!(r.partitions[0].distance >= margin - 1e-9, "{:?} for {task:?}", r);
            }
        }
    }
}
