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
            Err(Error::Collision(m)) => prop_assert!(m.contains("partition 1")),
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

/// The true clearance of the carried part along a door path: the geometry alone decides it (the
/// timing only says when), so it is the minimum of the signed distance over the path's points, at
/// 40 000 arc-length samples per segment, refined by golden section around the least one.
fn true_clearance(cell: &Cell, door: &deltaph::task::door::DoorPath, fixed: &Aabb) -> f64 {
    let mut cur = deltaph::task::door::DoorCursor::default();
    let mut f = |s: f64| cell.part_at(&door.eval(s, &mut cur).p).signed_distance(fixed);
    let mut best = f64::INFINITY;
    let joints = door.joints().to_vec();
    for w in joints.windows(2) {
        let n = 40_000;
        let h = (w[1] - w[0]) / n as f64;
        let (mut kbest, mut vbest) = (0, f64::INFINITY);
        for k in 0..=n {
            let v = f(w[0] + h * k as f64);
            if v < vbest {
                (kbest, vbest) = (k, v);
            }
        }
        let (mut a, mut b) = (w[0] + h * (kbest.max(1) - 1) as f64, (w[0] + h * (kbest + 1) as f64).min(w[1]));
        for _ in 0..60 {
            let (c, d) = (a + 0.382 * (b - a), a + 0.618 * (b - a));
            if f(c) < f(d) {
                b = d;
            } else {
                a = c;
            }
        }
        best = best.min(vbest).min(f(0.5 * (a + b)));
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The clearance of a motion is a bound that holds between the samples: over random tasks with
    /// corners from 0.1 mm, p1 up to 3 and controller rates from 100 Hz, a box placed at a corner
    /// (just clear of the path, or just into it), the reported lower bound never exceeds the true
    /// clearance of the geometry, and `check_motion` calls a path clear only when it is.
    #[test]
    fn motion_clearance_bounds_the_true_clearance(
        w in 0.01..0.3f64, rise in 0.002..0.05f64, log_m in -4.0..-1.7f64, p1 in 0.05..3.0f64,
        at in 0.05..0.95f64, which in 0usize..2, off in -0.3..0.3f64, size in 0.0002..0.01f64,
        rate in prop_oneof![Just(100.0), Just(250.0), Just(1000.0)], ph in 0.0..0.002f64,
    ) {
        let m = 10f64.powf(log_m);
        let Ok(task) = deltaph::PickPlace::new(Vector3::new(-0.5 * w, 0.0, -0.8), Vector3::new(0.5 * w, 0.0, -0.8), -0.8 + rise, m, 15.0, 30.0)
        else { return Ok(()) };
        let Ok(traj) = Trajectory::plan(&task, p1, p1) else { return Ok(()) };
        let door = *traj.door();
        // A point on a corner and its outward normal (away from the corner's centre of curvature).
        let corners: Vec<usize> = (0..door.segment_count()).filter(|&k| door.is_curved(k)).collect();
        let seg = corners[which.min(corners.len() - 1)];
        let s = door.joints()[seg] + at * (door.joints()[seg + 1] - door.joints()[seg]);
        let q = door.eval(s, &mut Default::default());
        let normal = if q.d2.norm() > 0.0 { -q.d2.normalize() } else { Vector3::z() };
        let corner_size = (door.joints()[seg + 1] - door.joints()[seg]).max(1e-6);
        let centre = q.p + normal * (off * corner_size + size);
        let fixed = boxed([centre.x, centre.y, centre.z], [size, 0.05, size]);
        let part = boxed([0.0; 3], [ph, ph, ph]);
        let cell = Cell::new(vec![fixed], Some(part), Vector3::zeros(), 0.0).unwrap();
        let r = cell.clearance_of(&traj, rate).unwrap();
        prop_assert!(r.guaranteed);
        let truth = true_clearance(&cell, &door, &fixed);
        let lb = r.partitions[0].lower_bound;
        prop_assert!(lb <= truth + 1e-12, "lower bound {lb:e} above the true clearance {truth:e} (chord error {:e})", r.chord_error);
        if cell.check_motion(&traj, rate).is_ok() {
            prop_assert!(truth >= -1e-12, "called clear, but the path goes {truth:e} m into the box");
        }
    }
}

/// The reproducer of the fooled check: the paper's plan at p1 = 2 with 0.3 mm corners and a block
/// at the first corner's outer vertex, which the corner's bulge enters by about 0.1 mm between two
/// 1 kHz samples: the check says so.
#[test]
fn a_block_at_a_tight_corner_is_found() {
    let m = 3e-4;
    let task = deltaph::PickPlace::new(Vector3::new(-0.1, 0.0, -0.8), Vector3::new(0.1, 0.0, -0.8), -0.79, m, 15.0, 30.0).unwrap();
    let traj = Trajectory::plan(&task, 2.0, 2.0).unwrap();
    let door = *traj.door();
    // The corner's outer vertex: where its two legs meet, B + m·up; the curve bulges towards it.
    let b = door.eval(door.joints()[1], &mut Default::default()).p;
    let vertex = b + Vector3::new(0.0, 0.0, m);
    let mid = door.eval(0.5 * (door.joints()[1] + door.joints()[2]), &mut Default::default()).p;
    let inward = (mid - vertex).normalize();
    // A block over the vertex whose corner sits 0.1 mm inside the curve's bulge.
    let depth_point = mid + inward * 1e-4;
    let fixed =
        Aabb::new(Vector3::new(depth_point.x - 0.01, -0.01, depth_point.z), Vector3::new(depth_point.x, 0.01, depth_point.z + 0.01))
            .unwrap();
    let cell = Cell::new(vec![fixed], None, Vector3::zeros(), 0.0).unwrap();
    let truth = true_clearance(&cell, &door, &fixed);
    assert!(truth < 0.0, "the test box must be entered: {truth}");
    assert!(matches!(cell.check_motion(&traj, 1000.0), Err(Error::Collision(_))));
    assert!(cell.clearance_of(&traj, 1000.0).unwrap().partitions[0].lower_bound <= truth);
}
