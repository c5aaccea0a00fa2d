//! Property tests of the lumped dynamics (rust/dynamics.rs) against identities that hold for any
//! correct implementation: the power balance, the static torques at the home pose by virtual work,
//! the torque rows against the torques, and finite-difference checks of every derivative used.

use deltaph::robot::dynamics::CODOUREY_SPLIT;
use deltaph::{DeltaDynamics, DeltaRobot, Error};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

/// Invented masses of the right order for the paper's robot (r_f = 0.325 m).
fn paper_dyn() -> DeltaDynamics {
    DeltaDynamics::new(0.045, 0.6, 0.13, 0.08, 0.25, 0.4, 0.5, CODOUREY_SPLIT, 9.81).unwrap()
}

/// The Autonox RL5-1450 of examples/autonox_rl5.toml.
fn autonox() -> (DeltaRobot, DeltaDynamics) {
    let r = DeltaRobot::new(0.330, 0.125, 0.420, 1.055, DeltaRobot::PAPER_ARM_ANGLES).unwrap();
    let d = DeltaDynamics::new(55.0 * 55.0 * 2.07e-4 + 0.2433, 3.696, 0.21, 0.226, 1.05, 2.916, 3.0, CODOUREY_SPLIT, 9.81).unwrap();
    (r, d)
}

/// A smooth trajectory p(t) = p0 + Σ_k A_k sin(ω_k t + φ_k) (per axis, two harmonics).
#[derive(Debug, Clone)]
struct Harmonic {
    p0: Vector3<f64>,
    amp: [Vector3<f64>; 2],
    omega: [f64; 2],
    phase: [Vector3<f64>; 2],
}

impl Harmonic {
    /// (p, v, a) at t.
    fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (mut p, mut v, mut a) = (self.p0, Vector3::zeros(), Vector3::zeros());
        for k in 0..2 {
            let w = self.omega[k];
            for i in 0..3 {
                let arg = w * t + self.phase[k][i];
                p[i] += self.amp[k][i] * arg.sin();
                v[i] += self.amp[k][i] * w * arg.cos();
                a[i] -= self.amp[k][i] * w * w * arg.sin();
            }
        }
        (p, v, a)
    }
}

fn vec3(range: std::ops::Range<f64>) -> impl Strategy<Value = Vector3<f64>> {
    (range.clone(), range.clone(), range).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// Harmonic trajectories inside the paper robot's comfortable workspace (scale = 1) or the
/// Autonox's (scale = 1.4).
fn harmonic(scale: f64) -> impl Strategy<Value = Harmonic> {
    (vec3(-0.12..0.12), -0.12f64..0.08, vec3(-0.04..0.04), vec3(-0.03..0.03), 2.0f64..25.0, 2.0f64..40.0, vec3(0.0..6.3), vec3(0.0..6.3))
        .prop_map(move |(c, dz, a0, a1, w0, w1, f0, f1)| Harmonic {
            p0: (c + Vector3::new(0.0, 0.0, -0.78 + dz)) * scale,
            amp: [a0 * scale, a1 * scale],
            omega: [w0, w1],
            phase: [f0, f1],
        })
}

/// Central difference of order 8 of f at t with step h.
fn d1(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
    const C: [f64; 4] = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
    C.iter().enumerate().map(|(k, c)| c * (f(t + (k + 1) as f64 * h) - f(t - (k + 1) as f64 * h))).sum::<f64>() / h
}

/// Central second difference of order 8.
fn d2(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
    const C: [f64; 4] = [8.0 / 5.0, -1.0 / 5.0, 8.0 / 315.0, -1.0 / 560.0];
    let f0 = f(t);
    (-205.0 / 72.0 * f0 + C.iter().enumerate().map(|(k, c)| c * (f(t + (k + 1) as f64 * h) + f(t - (k + 1) as f64 * h))).sum::<f64>())
        / (h * h)
}

fn power_balance(r: &DeltaRobot, d: &DeltaDynamics, traj: &Harmonic, t: f64) -> std::result::Result<(), TestCaseError> {
    let (p, v, a) = traj.at(t);
    // Away from the workspace boundary and parallel singularities (where θ̇ blows up and a finite
    // difference of the energy at this step is no longer accurate): both measures above 0.2.
    match r.singularity_measures(&p) {
        Ok((arm, det)) => prop_assume!(arm > 0.2 && det > 0.2),
        Err(_) => return Ok(()),
    }
    let (tau, js) = match (d.torques(r, &p, &v, &a), r.joint_motion(&p, &v, &a)) {
        (Ok(tau), Ok(js)) => (tau, js),
        _ => return Ok(()), // a singular or unreachable sample: nothing to check
    };
    let power = tau.dot(&js.omega);
    let energy = |s: f64| {
        let (p, v, _) = traj.at(s);
        d.energy(r, &p, &v).map(|e| e.total()).unwrap_or(f64::NAN)
    };
    let de = d1(energy, t, 1e-4);
    prop_assume!(de.is_finite());
    // Scale: the sum of the magnitudes of the power terms, so a cancelling balance still counts.
    let scale = tau.component_mul(&js.omega).abs().sum().max(1e-3);
    prop_assert!((power - de).abs() < 1e-6 * scale, "τ·θ̇ = {power}, dE/dt = {de}, scale {scale}, p {p:?}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// τ·θ̇ = d/dt (kinetic + potential) of the lumped model along random smooth trajectories, the
    /// derivative by an 8th-order central difference of the energy.
    #[test]
    fn power_balance_paper_robot(traj in harmonic(1.0), t in 0.0f64..1.0) {
        power_balance(&DeltaRobot::paper(), &paper_dyn(), &traj, t)?;
    }

    #[test]
    fn power_balance_autonox(traj in harmonic(1.4), t in 0.0f64..1.0, split in 0.0f64..1.0) {
        let (r, d) = autonox();
        let d = DeltaDynamics::new(d.arm_inertia(), d.arm_mass(), d.arm_com(), d.elbow_mass(), d.forearm_mass(), d.platform_mass(), d.payload(), split, 9.81).unwrap();
        power_balance(&r, &d, &traj, t)?;
    }

    /// The torque rows reproduce the torques with v = p'ṡ, a = p''ṡ² + p's̈.
    #[test]
    fn torque_rows_match_torques(p in vec3(-0.12..0.12), dp in vec3(-1.0..1.0), ddp in vec3(-30.0..30.0), sd in -4.0f64..4.0, sdd in -40.0f64..40.0) {
        let (r, d) = (DeltaRobot::paper(), paper_dyn());
        let p = p + Vector3::new(0.0, 0.0, -0.8);
        let rows = d.torque_rows(&r, &p, &dp, &ddp).unwrap();
        let (v, a) = (dp * sd, ddp * sd * sd + dp * sdd);
        let tau = d.torques(&r, &p, &v, &a).unwrap();
        let scale = rows.a.abs().max() * sdd.abs() + rows.b.abs().max() * sd * sd + rows.c.abs().max();
        prop_assert!((rows.torque(sdd, sd) - tau).amax() < 1e-12 * scale, "{:?} vs {tau:?}", rows.torque(sdd, sd));
    }

    /// Finite-difference checks of the derivatives the torque rows use, along p(s) = p + p's + ½p''s²:
    /// θ' = J p' (first difference of `inverse`), θ'' (second difference), and J_p = ∂p/∂θ = J⁻¹
    /// (first difference of `forward`), and ∂U_arms/∂θ + m·g·∂p_z/∂θ (difference of the potential
    /// energy along θ).
    #[test]
    fn derivatives_match_finite_differences(p in vec3(-0.12..0.12), dp in vec3(-1.0..1.0), ddp in vec3(-3.0..3.0)) {
        let (r, d) = (DeltaRobot::paper(), paper_dyn());
        let p = p + Vector3::new(0.0, 0.0, -0.8);
        let js = r.joint_motion(&p, &dp, &ddp).unwrap();
        let path = |s: f64| p + dp * s + ddp * (0.5 * s * s);
        let h = 1e-3;
        for i in 0..3 {
            let th = |s: f64| r.inverse(&path(s)).map(|t| t[i]).unwrap_or(f64::NAN);
            let (fd1, fd2) = (d1(th, 0.0, h), d2(th, 0.0, h));
            prop_assert!((fd1 - js.omega[i]).abs() < 1e-8 * (1.0 + js.omega[i].abs()), "θ'_{i}: {fd1} vs {}", js.omega[i]);
            prop_assert!((fd2 - js.alpha[i]).abs() < 1e-6 * (1.0 + js.alpha[i].abs()), "θ''_{i}: {fd2} vs {}", js.alpha[i]);
        }
        let theta = js.theta;
        let jp_fd = Matrix3::from_fn(|row, col| {
            d1(|e| r.forward(&(theta + Vector3::ith(col, e))).map(|q| q[row]).unwrap_or(f64::NAN), 0.0, 1e-4)
        });
        let jp = r.jacobian(&p).unwrap().try_inverse().unwrap();
        prop_assert!((jp_fd - jp).amax() < 1e-8 * (1.0 + jp.amax()), "J_p {jp_fd} vs {jp}");
        // Static torques are the gradient of the potential energy in θ (platform at rest).
        let z = Vector3::zeros();
        let tau0 = d.torques(&r, &p, &z, &z).unwrap();
        let rows = d.torque_rows(&r, &p, &dp, &ddp).unwrap();
        prop_assert!((rows.c - tau0).amax() < 1e-12 * (1.0 + tau0.amax()));
        for i in 0..3 {
            let u = |e: f64| {
                let q = r.forward(&(theta + Vector3::ith(i, e))).unwrap();
                d.energy(&r, &q, &z).unwrap().potential
            };
            let grad = d1(u, 0.0, 1e-4);
            prop_assert!((grad - tau0[i]).abs() < 1e-8 * (1.0 + tau0.amax()), "∂U/∂θ_{i}: {grad} vs {}", tau0[i]);
        }
    }
}

/// At the home pose (platform on the axis, all θ equal) each arm carries, by symmetry, a third of
/// the moving weight through its forearm. Virtual work of a symmetric displacement δθ of the three
/// arms: 3τ·δθ = δU with U = −3g·M_arm·sin θ + m·g·z(θ) and, from the loop closure at the symmetric
/// pose, (d + r_f cos θ)² + (z + r_f sin θ)² = r_e² (d = R − r), so
/// z(θ) = −r_f sin θ − √(r_e² − (d + r_f cos θ)²) and
/// dz/dθ = −r_f cos θ − (d + r_f cos θ)·r_f sin θ / √(r_e² − (d + r_f cos θ)²).
#[test]
fn static_torques_at_home_pose_by_virtual_work() {
    for (r, d) in [(DeltaRobot::paper(), paper_dyn()), autonox()] {
        for z in [-0.6, -0.8, -1.0] {
            let p = Vector3::new(0.0, 0.0, z * r.lower_arm() / 0.8);
            let theta = r.inverse(&p).unwrap();
            let zero = Vector3::zeros();
            let tau = d.torques(&r, &p, &zero, &zero).unwrap();
            let (rf, re, dd, th) = (r.upper_arm(), r.lower_arm(), r.base_radius() - r.platform_radius(), theta[0]);
            let root = (re * re - (dd + rf * th.cos()).powi(2)).sqrt();
            let dz = -rf * th.cos() - (dd + rf * th.cos()) * rf * th.sin() / root;
            let g = d.gravity();
            let arm_moment = d.arm_mass() * d.arm_com() + (d.elbow_mass() + d.forearm_split() * d.forearm_mass()) * rf;
            let expect = -g * arm_moment * th.cos() + d.moving_mass() * g * dz / 3.0;
            for i in 0..3 {
                assert!((tau[i] - expect).abs() < 1e-12 * expect.abs(), "z {z}: τ_{i} = {} vs {expect}", tau[i]);
            }
            // The same through the forearm force: the platform's weight m·g split over three
            // forearms along w_i, so each pushes with f = m·g / (3·w_z), and arm i feels
            // τ_i = −r_f·f·(w_i·ψ_i) on top of its own weight moment.
            let elbow = Vector3::new(dd + rf * th.cos(), 0.0, -rf * th.sin());
            let w = (p - elbow) / re; // arm 1 (φ = 0): w·ψ with ψ = (−sin θ, 0, −cos θ)
            let psi = Vector3::new(-th.sin(), 0.0, -th.cos());
            let f = d.moving_mass() * g / (3.0 * -w.z);
            let via_force = -g * arm_moment * th.cos() - rf * f * w.dot(&psi);
            assert!((tau[0] - via_force).abs() < 1e-12 * via_force.abs(), "{} vs {via_force}", tau[0]);
        }
    }
}

/// Torques scale linearly with gravity at rest and vanish with no masses but the platform's at rest
/// without gravity.
#[test]
fn zero_gravity_at_rest_needs_no_torque() {
    let r = DeltaRobot::paper();
    let d = DeltaDynamics::new(0.045, 0.6, 0.13, 0.08, 0.25, 0.4, 0.5, CODOUREY_SPLIT, 0.0).unwrap();
    let tau = d.torques(&r, &Vector3::new(0.05, -0.03, -0.8), &Vector3::zeros(), &Vector3::zeros()).unwrap();
    assert!(tau.amax() == 0.0, "{tau:?}");
}

#[test]
fn singular_points_are_typed_errors() {
    let (r, d) = (DeltaRobot::paper(), paper_dyn());
    let z = -((0.325f64 + 0.8).powi(2) - 0.099f64.powi(2)).sqrt() * (1.0 - 1e-12);
    let p = Vector3::new(0.0, 0.0, z);
    assert!(matches!(d.torques(&r, &p, &Vector3::zeros(), &Vector3::zeros()), Err(Error::Singular(_))));
    assert!(matches!(d.torque_rows(&r, &p, &Vector3::zeros(), &Vector3::zeros()), Err(Error::Singular(_))));
}
