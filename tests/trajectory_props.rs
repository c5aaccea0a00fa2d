//! Property tests of the planned trajectory over random tasks inside the workspace.

use deltaph::geometry::curve::{gauss_legendre, ParamCurve, ParamCurveArclen, Vec2};
use deltaph::geometry::ph::PhQuintic;
use deltaph::limits::extremes::{extremes, peak_usage, ExtremesRequest};
use deltaph::{Case, Cursor, DeltaRobot, Error, JointLimits, Limits, Motion, PickPlace, Quantity, Range, Trajectory};
use nalgebra::Vector3;
use proptest::prelude::*;

const S2: f64 = std::f64::consts::SQRT_2;

/// The constant `36 − 6√2 + √(19 − 6√2)` of eq. (24), (44) and (47).
fn c36() -> f64 {
    36.0 - 6.0 * S2 + (19.0 - 6.0 * S2).sqrt()
}

/// T_all from the paper's closed forms: eq. (44) for Case 1, eq. (47) for Case 2 (p2 = p1 there;
/// eq. 44's last term carries p2).
fn closed_form_duration(t: &PickPlace, p1: f64, p2: f64) -> f64 {
    let (w, m1, j1, j2, a1, a3) = (t.horizontal_distance(), t.transition, t.j1(), t.j2(), t.vertical_accel, t.horizontal_accel);
    match t.case() {
        Case::One => {
            let lph = m1 / 17.0 * c36();
            let root = (4.0 * a3 / 3.0 * (w / 2.0 - m1) + 2.0 * a1 * (j1 + j2) / 3.0).sqrt();
            let shift = (j2 - j1) * a1 / (2.0 * a3);
            (3.0 * j1 / a1).sqrt()
                + (3.0 * j2 / a1).sqrt()
                + lph / (7.0 / 15.0 + 8.0 / 15.0 * p1) * (3.0 / (4.0 * j1 * a1)).sqrt()
                + 2.0 * (shift + w / 2.0 - m1) / ((4.0 * a1 * j1 / 3.0).sqrt() + root)
                + 2.0 * (w / 2.0 - m1 - shift) / ((4.0 * a1 * j2 / 3.0).sqrt() + root)
                + lph / (7.0 / 15.0 + 8.0 / 15.0 * p2) * (3.0 / (4.0 * j2 * a1)).sqrt()
        }
        Case::Two => {
            let vb = (4.0 * a1 * (j1 + m1 - w / 2.0) / 3.0).sqrt();
            let lph = w / 34.0 * c36(); // one curve; eq. (47) has both
            2.0 / vb * (j1 + j2 + 2.0 * m1 - w) + lph / ((7.0 / 15.0 + 8.0 / 15.0 * p1) * vb) + lph / ((7.0 / 15.0 + 8.0 / 15.0 * p2) * vb)
        }
    }
}

/// l_all from eq. (24) (Case 1) and eq. (25) (Case 2).
fn closed_form_length(t: &PickPlace) -> f64 {
    let (w, m1, j1, j2) = (t.horizontal_distance(), t.transition, t.j1(), t.j2());
    let c19 = 19.0 - 6.0 * S2 + (19.0 - 6.0 * S2).sqrt();
    match t.case() {
        Case::One => j1 + j2 + w + 2.0 / 17.0 * m1 * c19,
        Case::Two => j1 + j2 + 2.0 * m1 - w + w / 17.0 * c36(),
    }
}

/// Tasks with pick and place in the paper robot's workspace, in any horizontal direction.
fn task() -> impl Strategy<Value = (PickPlace, f64, f64)> {
    (
        (-0.2f64..0.2, -0.2f64..0.2, -0.85f64..-0.7),
        (-0.2f64..0.2, -0.2f64..0.2, -0.85f64..-0.7),
        0.002f64..0.05,
        0.003f64..0.04,
        2.0f64..30.0,
        2.0f64..60.0,
        0.0f64..2.0,
        0.0f64..2.0,
    )
        .prop_filter_map("a valid task", |(a, g, lift, m, a1, a3, p1, p2)| {
            let (a, g) = (Vector3::new(a.0, a.1, a.2), Vector3::new(g.0, g.1, g.2));
            let t = PickPlace::new(a, g, a.z.max(g.z) + lift, m, a1, a3).ok()?;
            Some((t, p1, p2))
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Duration equals eq. (44)/(47) and path length eq. (24)/(25); otherwise the only refusal is
    /// a Case 1 top too short for the speed change, and it names the fix.
    #[test]
    fn duration_and_length_match_the_closed_forms((task, p1, p2) in task()) {
        match Trajectory::plan(&task, p1, p2) {
            Ok(tr) => {
                let t = closed_form_duration(&task, p1, p2);
                prop_assert!((tr.duration() - t).abs() < 1e-12 * t, "{} vs {t}", tr.duration());
                let l = closed_form_length(&task);
                prop_assert!((tr.path_length() - l).abs() < 1e-12 * l, "{} vs {l}", tr.path_length());
                prop_assert_eq!(tr.case(), if task.horizontal_distance() >= 2.0 * task.transition { Case::One } else { Case::Two });
            }
            Err(Error::InvalidTask(msg)) => {
                prop_assert!(task.case() == Case::One && msg.contains("raise horizontal_accel"), "{msg}");
            }
            Err(e) => prop_assert!(false, "{e:?}"),
        }
    }

    /// Position, velocity and acceleration are continuous at every phase boundary and at the
    /// start and end; the path starts and ends at rest on the pick and place points.
    #[test]
    fn continuous_at_every_boundary((task, p1, p2) in task()) {
        let Ok(tr) = Trajectory::plan(&task, p1, p2) else { return Ok(()) };
        let mut bounds: Vec<f64> = tr.phases().iter().map(|p| p.start_time).collect();
        bounds.push(tr.duration());
        for tb in bounds {
            // One-sided limits, extrapolated in the offset so that a large (finite) jerk does not
            // read as a jump: jump(ε) ≈ D + Jε + Cε² gives D ≈ (8·jump(ε) − 6·jump(2ε) + jump(4ε))/3.
            // The quadratic term matters: a phase can last 0.1 µs (a short straight between two
            // transitions), where the acceleration's curvature in time is ~1e16 m/s⁴.
            let jump = |e: f64| {
                let (l, r) = (tr.at_time(tb - e).unwrap(), tr.at_time(tb + e).unwrap());
                (r.p - l.p, r.v - l.v, r.a - l.a, l.a.amax())
            };
            let (j1, j2, j4) = (jump(1e-11), jump(2e-11), jump(4e-11));
            let x = |a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>| (8.0 * a - 6.0 * b + c) / 3.0;
            let (dp, dv, da) = (x(j1.0, j2.0, j4.0), x(j1.1, j2.1, j4.1), x(j1.2, j2.2, j4.2));
            prop_assert!(dp.amax() < 1e-12, "p jumps at {tb}: {dp:?}");
            prop_assert!(dv.amax() < 1e-8, "v jumps at {tb}: {dv:?}");
            // The times tb ± ε are rounded to 1e-16 s: 1e-5 of ε, so a steep side's jump(ε) ≈ Jε
            // carries 1e-5 of itself as noise.
            prop_assert!(da.amax() < 1e-6 * (1.0 + j1.3) + 1e-4 * j4.2.amax(), "a jumps at {tb}: {da:?}");
        }
        let end = tr.at_time(tr.duration()).unwrap();
        prop_assert_eq!(end.p, task.place);
        prop_assert_eq!(end.v, Vector3::zeros());
        let near_end = tr.at_time(tr.duration() * (1.0 - 1e-12)).unwrap();
        prop_assert!((near_end.p - task.place).amax() < 1e-9 && near_end.v.amax() < 1e-6);
        let start = tr.at_time(tr.duration() * 1e-12).unwrap();
        prop_assert!((start.p - task.pick).amax() < 1e-9 && start.v.amax() < 1e-6);
    }

    /// Speed never negative; between the vertical strokes the path never dips below HL; the whole
    /// path stays between the vertical lines through A and G; velocity and acceleration are the
    /// time derivatives of position and velocity.
    #[test]
    fn geometry_and_derivatives((task, p1, p2) in task()) {
        let Ok(tr) = Trajectory::plan(&task, p1, p2) else { return Ok(()) };
        let f = *tr.frame();
        let w = task.horizontal_distance();
        let phases = tr.phases();
        let (t_up, t_down) = (phases[1].start_time, phases[phases.len() - 1].start_time);
        let mut cur = Cursor::default();
        let n = 1500;
        for k in 0..=n {
            let t = tr.duration() * k as f64 / n as f64;
            let s = tr.at_time_with(t, &mut cur).unwrap();
            let xi = (s.p.xy() - f.origin).dot(&f.dir);
            let off_plane = (s.p.xy() - f.origin - xi * f.dir).norm();
            prop_assert!(off_plane < 1e-12 && xi >= -1e-12 && xi <= w + 1e-12, "xi = {xi} at {t}");
            if t >= t_up && t <= t_down {
                prop_assert!(s.p.z >= task.clearance_z - 1e-12, "z = {} below HL at {t}", s.p.z);
            }
            // Speed along the direction of travel is never negative.
            let i = tr.piece_index(t);
            let st = phases[i].law.at(t - phases[i].start_time);
            prop_assert!(st.v >= -1e-12, "speed {} at {t}", st.v);
            // Away from the boundaries, derivatives by central differences (Richardson).
            let h = 2e-6;
            let inside = phases.iter().all(|p| (t - p.start_time).abs() > 4.0 * h) && t > 4.0 * h && t < tr.duration() - 4.0 * h;
            if inside && k % 5 == 0 {
                let d = |h: f64| {
                    let (a, b) = (tr.at_time(t + h).unwrap(), tr.at_time(t - h).unwrap());
                    ((a.p - b.p) / (2.0 * h), (a.v - b.v) / (2.0 * h))
                };
                let ((v1, a1), (v2, a2)) = (d(h), d(h / 2.0));
                let (v, a) = ((4.0 * v2 - v1) / 3.0, (4.0 * a2 - a1) / 3.0);
                prop_assert!((v - s.v).amax() < 1e-7 * (1.0 + s.v.amax()), "v {:?} vs fd {v:?} at {t}", s.v);
                prop_assert!((a - s.a).amax() < 1e-5 * (1.0 + s.a.amax()), "a {:?} vs fd {a:?} at {t}", s.a);
            }
        }
    }

    /// PH curves with any legs: exact arc length equals quadrature of |P'|, γ(l(γ)) = γ, and the
    /// curve ends on the far leg's end with the far leg's direction.
    #[test]
    fn ph_arclength_and_inverse(m in 0.001f64..0.1, k in 0.001f64..0.1, g in 0.0f64..1.0, ang in 0.0f64..6.3) {
        let (d0, n0) = (Vec2::new(ang.cos(), ang.sin()), Vec2::new(-ang.sin(), ang.cos()));
        let c = PhQuintic::new(Vec2::new(0.1, -0.7), d0, n0, m, k).unwrap();
        let quad = gauss_legendre(|x| c.deriv(x).norm(), 0.0, g, 64);
        prop_assert!((c.arclen_to(g) - quad).abs() < 1e-14, "{} vs {quad}", c.arclen_to(g));
        let back = c.inv_arclen(c.arclen_to(g), 0.5);
        prop_assert!((back - g).abs() < 1e-12);
        let end = c.eval(1.0);
        prop_assert!((end - (Vec2::new(0.1, -0.7) + m * d0 + k * n0)).norm() < 1e-14);
        prop_assert!((c.unit_tangent(1.0) - n0).norm() < 1e-12);
        prop_assert!((c.arclen() - PhQuintic::closed_form_length(m, k)).abs() < 1e-14);
    }
}

#[test]
fn paper_case1_breaks_the_velocity_limit_on_joint_1() {
    // Section 4.1 Case 1 on the Section 4.2 robot with eq. (2)'s mounting: whatever p1, joint 1
    // reaches about 4.13 rad/s in the horizontal phases (limit of eq. 49: 4 rad/s).
    let task = PickPlace::new(Vector3::new(-0.14, 0.0, -0.78), Vector3::new(0.14, 0.0, -0.775), -0.75, 0.02, 15.0, 30.0).unwrap();
    let robot = DeltaRobot::paper();
    for p1 in [0.05, 0.5, 1.0, 2.0] {
        let tr = Trajectory::plan(&task, p1, p1).unwrap();
        let ph = tr.phases();
        assert!(ph[2].name == "3 C-D" && ph[3].name == "4 D-E");
        let (t0, t1) = (ph[2].start_time, ph[4].start_time);
        let mut cur = Cursor::default();
        let peak = (0..=20_000)
            .map(|k| tr.joint_at(&robot, t0 + (t1 - t0) * k as f64 / 20_000.0, &mut cur).unwrap().omega[0])
            .fold(f64::INFINITY, f64::min);
        assert!(peak < -4.0 && (peak + 4.13).abs() < 0.01, "p1 = {p1}: {peak}");
    }
}

#[test]
fn refined_extremes_are_not_below_dense_sampling() {
    let task = PickPlace::new(Vector3::new(-0.025, 0.0, -0.78), Vector3::new(0.025, 0.0, -0.775), -0.75, 0.03, 15.0, 30.0).unwrap();
    let robot = DeltaRobot::paper();
    let tr = Trajectory::plan(&task, 0.7, 0.7).unwrap();
    let ex = extremes(&tr, &robot, &ExtremesRequest::kinematic(1000.0)).unwrap();
    let dense = 200_000;
    let mut cur = Cursor::default();
    for k in 0..=dense {
        let t = tr.duration() * k as f64 / dense as f64;
        let s = tr.joint_at(&robot, t, &mut cur).unwrap();
        for (q, v) in [(Quantity::Position, s.theta), (Quantity::Velocity, s.omega), (Quantity::Acceleration, s.alpha)] {
            for j in 0..3 {
                let (mx, mn) = (ex.max(q, j).unwrap().value, ex.min(q, j).unwrap().value);
                assert!(v[j] <= mx + 1e-9 && v[j] >= mn - 1e-9, "{q:?} j{j} t{t}: {} not in [{mn}, {mx}]", v[j]);
            }
        }
    }
}

#[test]
fn invalid_tasks_name_the_reason() {
    let p = |x: f64, z: f64| Vector3::new(x, 0.0, z);
    let msg = |r: deltaph::Result<PickPlace>| match r {
        Err(Error::InvalidTask(m)) => m,
        other => panic!("expected InvalidTask, got {other:?}"),
    };
    assert!(msg(PickPlace::new(p(0.0, -0.7), p(0.1, -0.8), -0.75, 0.02, 15.0, 30.0)).contains("pick z = -0.7"));
    assert!(msg(PickPlace::new(p(0.0, -0.8), p(0.0, -0.8), -0.75, 0.02, 15.0, 30.0)).contains("same horizontal position"));
    assert!(msg(PickPlace::new(p(0.0, -0.8), p(0.1, -0.8), -0.75, 0.0, 15.0, 30.0)).contains("transition"));
    assert!(msg(PickPlace::new(p(0.0, -0.8), p(0.1, -0.8), -0.75, 0.02, -1.0, 30.0)).contains("vertical_accel"));
    assert!(msg(PickPlace::new(p(f64::NAN, -0.8), p(0.1, -0.8), -0.75, 0.02, 1.0, 30.0)).contains("pick"));
    let t = PickPlace::new(p(0.0, -0.8), p(0.1, -0.76), -0.75, 0.02, 15.0, 1.0).unwrap();
    match Trajectory::plan(&t, 0.5, 0.5) {
        Err(Error::InvalidTask(m)) => assert!(m.contains("raise horizontal_accel to at least"), "{m}"),
        other => panic!("{other:?}"),
    }
    let ok = PickPlace::new(p(0.0, -0.8), p(0.1, -0.8), -0.75, 0.02, 15.0, 30.0).unwrap();
    match Trajectory::plan(&ok, -0.1, 0.5) {
        Err(Error::InvalidTask(m)) => assert!(m.contains("p1 = -0.1") && m.contains(">= 0"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(Trajectory::plan(&ok, 0.5, f64::NAN).is_err());
    let tr = Trajectory::plan(&ok, 0.5, 0.5).unwrap();
    assert!(matches!(tr.at_time(f64::NAN), Err(Error::InvalidInput(_))));
    assert_eq!(tr.at_time(-1.0).unwrap().p, ok.pick);
    assert_eq!(tr.at_time(1e9).unwrap().p, ok.place);
}

#[test]
fn unreachable_paths_name_the_time_and_point() {
    // Both ends reachable, the top of the path not: the time, the phase and the point.
    let t = PickPlace::new(Vector3::new(0.4, 0.0, -0.95), Vector3::new(-0.4, 0.0, -0.95), -0.4, 0.02, 15.0, 30.0).unwrap();
    let tr = Trajectory::plan(&t, 0.5, 0.5).unwrap();
    match tr.check_reachable(&DeltaRobot::paper(), 1000.0) {
        Err(Error::Unreachable(m)) => assert!(m.starts_with("at t = ") && m.contains("phase") && m.contains("point ("), "{m}"),
        other => panic!("{other:?}"),
    }
    // A place point out of reach: the place point, not the first path point beyond the workspace.
    let t = PickPlace::new(Vector3::new(0.0, 0.0, -0.8), Vector3::new(0.9, 0.0, -0.8), -0.75, 0.02, 15.0, 30.0).unwrap();
    let tr = Trajectory::plan(&t, 0.5, 0.5).unwrap();
    match tr.check_reachable(&DeltaRobot::paper(), 1000.0) {
        Err(Error::Unreachable(m)) => {
            assert!(
                m.starts_with("the place point is out of reach") && m.contains("point (0.9, 0, -0.8) m") && m.contains("at t = "),
                "{m}"
            )
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn peak_usage_equals_the_usage_of_the_full_extremes() {
    let robot = DeltaRobot::paper();
    let task = PickPlace::new(Vector3::new(-0.025, 0.01, -0.78), Vector3::new(0.025, -0.02, -0.775), -0.75, 0.03, 15.0, 30.0).unwrap();
    let lo = [[-0.4; 3], [-3.0; 3], [-70.0; 3]];
    let hi = [[0.45; 3], [3.2; 3], [65.0; 3]];
    let range = |q: usize| [0, 1, 2].map(|j| Range { lo: lo[q][j], hi: hi[q][j] });
    let limits = Limits::joint(JointLimits::new(range(0), range(1), range(2)).unwrap()).unwrap();
    for k in 0..40 {
        let p1 = 0.05 * k as f64;
        let tr = Trajectory::plan(&task, p1, p1).unwrap();
        let ex = extremes(&tr, &robot, &ExtremesRequest::kinematic(1000.0)).unwrap();
        // The usage rule written out independently: the fraction of the side's limit from zero
        // (every range here holds zero), never negative, worst of all.
        let mut worst = f64::NEG_INFINITY;
        for (q, quantity) in [Quantity::Position, Quantity::Velocity, Quantity::Acceleration].into_iter().enumerate() {
            for j in 0..3 {
                worst = worst.max((ex.max(quantity, j).unwrap().value / hi[q][j]).max(0.0));
                worst = worst.max((ex.min(quantity, j).unwrap().value / lo[q][j]).max(0.0));
            }
        }
        let peak = peak_usage(&tr, &robot, &limits, 1000.0).unwrap();
        assert!((peak.used - worst).abs() < 1e-12, "p1 = {p1}: {peak:?} vs {worst}");
        let margins = ex.margins(&limits, &tr).unwrap();
        assert_eq!(margins.len(), 18);
        assert!(margins.iter().all(|m| m.used <= peak.used));
    }
}
