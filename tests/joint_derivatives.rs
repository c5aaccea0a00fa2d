//! Finite-difference checks of the joint derivatives along a path and of the joint jerk
//! (`DeltaRobot::joint_path_derivatives`, `DeltaRobot::joint_jerk`) against `joint_motion`.

use deltaph::task::door::{DoorCursor, DoorPath};
use deltaph::{DeltaRobot, PickPlace};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A smooth platform motion p(t) (a small Lissajous about a point in the workspace) and its
/// first three time derivatives, in closed form.
fn motion(c: Vector3<f64>, amp: Vector3<f64>, w: Vector3<f64>, t: f64) -> [Vector3<f64>; 4] {
    let mut out = [Vector3::zeros(); 4];
    for k in 0..3 {
        let (s, co) = (w[k] * t + k as f64).sin_cos();
        out[0][k] = c[k] + amp[k] * s;
        out[1][k] = amp[k] * w[k] * co;
        out[2][k] = -amp[k] * w[k] * w[k] * s;
        out[3][k] = -amp[k] * w[k].powi(3) * co;
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// θ, θ̇, θ̈ of `joint_jerk` equal `joint_motion`; θ⃛ equals the central difference of θ̈.
    #[test]
    fn joint_jerk_matches_fd_of_joint_motion(
        cx in -0.15f64..0.15, cy in -0.15f64..0.15, cz in -0.85f64..-0.65,
        ax in 0.0f64..0.05, ay in 0.0f64..0.05, az in 0.0f64..0.05,
        wx in 1.0f64..20.0, wy in 1.0f64..20.0, wz in 1.0f64..20.0, t in 0.0f64..1.0,
    ) {
        let r = DeltaRobot::paper();
        let (c, amp, w) = (Vector3::new(cx, cy, cz), Vector3::new(ax, ay, az), Vector3::new(wx, wy, wz));
        let [p, v, a, j] = motion(c, amp, w, t);
        let d = r.joint_jerk(&p, &v, &a, &j).unwrap();
        let js = r.joint_motion(&p, &v, &a).unwrap();
        prop_assert!((d.theta - js.theta).norm() < 1e-14 && (d.d1 - js.omega).norm() < 1e-12 && (d.d2 - js.alpha).norm() < 1e-10);
        let h = 1e-5;
        let [pp, vp, ap, _] = motion(c, amp, w, t + h);
        let [pm, vm, am, _] = motion(c, amp, w, t - h);
        let fd = (r.joint_motion(&pp, &vp, &ap).unwrap().alpha - r.joint_motion(&pm, &vm, &am).unwrap().alpha) / (2.0 * h);
        prop_assert!((fd - d.d3).norm() < 1e-5 * (1.0 + fd.norm()), "{fd:?} vs {:?}", d.d3);
    }
}

/// Along the door path with s as the "time": θ' = θ̇ at unit speed, θ'' and θ''' from central
/// differences of θ' and θ'' (through `joint_motion` with ṡ = 1, s̈ = 0, so θ̈ = θ'').
#[test]
fn path_derivatives_match_fd_along_the_door_path() {
    let r = DeltaRobot::paper();
    let task = PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap();
    let door = DoorPath::new(&task).unwrap();
    let mut cur = DoorCursor::default();
    let h = 1e-6;
    let joints = door.joints().to_vec();
    for k in 1..400 {
        let s = door.length() * k as f64 / 400.0;
        if joints.iter().any(|&j| (s - j).abs() < 3.0 * h) {
            continue;
        }
        let at = |x: f64, c: &mut DoorCursor| {
            let q = door.eval(x, c);
            (r.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3).unwrap(), r.joint_motion(&q.p, &q.d1, &q.d2).unwrap())
        };
        let (d, js) = at(s, &mut cur);
        assert!((d.d1 - js.omega).norm() < 1e-12 && (d.d2 - js.alpha).norm() < 1e-9);
        let (dp, _) = at(s + h, &mut cur);
        let (dm, _) = at(s - h, &mut cur);
        let fd1 = (dp.theta - dm.theta) / (2.0 * h);
        let fd2 = (dp.d1 - dm.d1) / (2.0 * h);
        let fd3 = (dp.d2 - dm.d2) / (2.0 * h);
        assert!((fd1 - d.d1).norm() < 1e-6 * (1.0 + fd1.norm()), "θ' at {s}");
        assert!((fd2 - d.d2).norm() < 1e-5 * (1.0 + fd2.norm()), "θ'' at {s}");
        assert!((fd3 - d.d3).norm() < 1e-4 * (1.0 + fd3.norm()), "θ''' at {s}: {fd3:?} vs {:?}", d.d3);
    }
}
