//! Rigid-body dynamics of the Delta robot: Codourey's lumped model.
//!
//! The model (A. Codourey's simplification of the Delta robot's dynamics, *Dynamic modeling of
//! parallel robots for computed-torque control implementation*, IJRR 17(12), 1998):
//!
//! - each upper arm `i` is a rigid body turning about its fixed motor axis; `arm_inertia` is its
//!   inertia about that axis *including* the motor rotor and gearbox reflected to the arm side, and
//!   its mass `arm_mass` sits at distance `arm_com` from the axis **on the arm's line** (towards the
//!   elbow), which is all gravity sees of it;
//! - `elbow_mass` (the elbow joints and the parallelogram's elbow bar) is a point at the elbow;
//! - each leg's forearm (`forearm_mass`, both rods of the parallelogram) is split: the fraction
//!   `forearm_split` (Codourey: 2/3) is lumped at the elbow, the rest at the platform, and the
//!   forearms' own rotational inertia is neglected;
//! - the platform, the payload and the forearms' platform shares form one point mass
//!   `m = platform_mass + payload + 3·(1 − split)·forearm_mass` at the TCP `p`, translating only
//!   (the parallelograms keep it from rotating);
//! - no friction, rigid links, gravity `g` along the base frame's −z.
//!
//! With `I_b = arm_inertia + (elbow_mass + split·forearm_mass)·r_f²` (the same for the three arms)
//! and the arms' and elbows' potential energy
//! `U_arms = −g·(arm_mass·arm_com + (elbow_mass + split·forearm_mass)·r_f)·Σ sin θ_i`
//! (θ measured downward from the base plane, so the elbow is at height `−r_f sin θ_i`), the
//! torques at the motor axes are
//!
//! `τ = I_b·θ̈ + ∂U_arms/∂θ + J_pᵀ·m·(p̈ − g)`,  `J_p = ∂p/∂θ = J⁻¹` (J of eq. 11-13, θ̇ = J ṗ),
//!
//! which is Lagrange's equation of the lumped system in the joint coordinates: `τ·θ̇` is exactly the
//! rate of change of [`Energy`] (the power balance the tests check).
//!
//! Along a path `p(s)` with arc-length derivatives `p'`, `p''` the torque is affine in `(s̈, ṡ²)`:
//! `τ = a·s̈ + b·ṡ² + c` ([`DeltaDynamics::torque_rows`]), one more kind of constraint row for a
//! time-optimal planner.
//!
//! Everything here is allocation-free per sample (fixed-size `nalgebra` types on the stack).

use crate::error::{finite, Error, Result};
use crate::robot::kinematics::{DeltaRobot, JointState};
use nalgebra::{Matrix3, Vector3};

/// Codourey's default share of a forearm lumped at the elbow.
pub const CODOUREY_SPLIT: f64 = 2.0 / 3.0;

/// Standard gravity (m/s²) used when none is given.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The mass parameters of a Delta robot for the lumped model (SI units: kg, kg·m², m, m/s²).
///
/// Build with [`DeltaDynamics::new`], which validates every field; see the module docs for what
/// each parameter means and the model's assumptions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeltaDynamics {
    arm_inertia: f64,
    arm_mass: f64,
    arm_com: f64,
    elbow_mass: f64,
    forearm_mass: f64,
    platform_mass: f64,
    payload: f64,
    forearm_split: f64,
    gravity: f64,
}

/// Kinetic and potential energy of the lumped model (J). Potential energy is zero with every arm
/// horizontal and the platform in the base plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Kinetic energy (J).
    pub kinetic: f64,
    /// Potential energy (J).
    pub potential: f64,
}

impl Energy {
    /// `kinetic + potential`.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// The torque at one path node as an affine function of the path acceleration `s̈` and the squared
/// path speed `ṡ²`: `τ = a·s̈ + b·ṡ² + c` (N·m per joint), exact for the lumped model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueRows {
    /// Coefficient of `s̈`: `I_b·θ' + m·J_pᵀ p'`.
    pub a: Vector3<f64>,
    /// Coefficient of `ṡ²`: `I_b·θ'' + m·J_pᵀ p''`.
    pub b: Vector3<f64>,
    /// The static (gravity) part: `∂U_arms/∂θ − m·J_pᵀ g`.
    pub c: Vector3<f64>,
}

impl TorqueRows {
    /// The torque at path acceleration `sdd` and path speed `sd`: `a·s̈ + b·ṡ² + c`.
    pub fn torque(&self, sdd: f64, sd: f64) -> Vector3<f64> {
        self.a * sdd + self.b * (sd * sd) + self.c
    }
}

/// The position-only parts of the torque at one point ([`DeltaDynamics::torque_frame`]):
/// `τ = I_b·θ̈ + platform·p̈ + rest`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueFrame {
    /// `m·J_pᵀ`: the torque per unit of platform acceleration (N·m per m/s²).
    pub platform: Matrix3<f64>,
    /// The gravity torque at rest, `∂U_arms/∂θ − m·J_pᵀ·g` (N·m), which a time stretch leaves.
    pub rest: Vector3<f64>,
}

/// `Ok(x)` when `x` is finite and ≥ 0, else `InvalidInput` naming `what`.
fn non_negative(what: &str, x: f64) -> Result<f64> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidInput(format!("{what} must be a finite number >= 0, got {x}")))
    }
}

impl DeltaDynamics {
    /// The model from its parameters (see the module docs): `arm_inertia` (kg·m², about the motor
    /// axis, rotor and gearbox reflected included), `arm_mass` (kg) at `arm_com` (m from the axis),
    /// `elbow_mass`, `forearm_mass` (one leg, both rods), `platform_mass`, `payload` (kg),
    /// `forearm_split` (share of a forearm lumped at the elbow, Codourey 2/3) and `gravity` (m/s²,
    /// along −z).
    ///
    /// Every value must be finite; masses, inertia, `arm_com` and `gravity` ≥ 0;
    /// 0 ≤ `forearm_split` ≤ 1; and the moving mass must be > 0 (else the platform has no dynamics
    /// and the model is degenerate). The error names the parameter.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        arm_inertia: f64,
        arm_mass: f64,
        arm_com: f64,
        elbow_mass: f64,
        forearm_mass: f64,
        platform_mass: f64,
        payload: f64,
        forearm_split: f64,
        gravity: f64,
    ) -> Result<Self> {
        non_negative("arm_inertia", arm_inertia)?;
        non_negative("arm_mass", arm_mass)?;
        non_negative("arm_com", arm_com)?;
        non_negative("elbow_mass", elbow_mass)?;
        non_negative("forearm_mass", forearm_mass)?;
        non_negative("platform_mass", platform_mass)?;
        non_negative("payload", payload)?;
        finite("forearm_split", forearm_split)?;
        if !(0.0..=1.0).contains(&forearm_split) {
            return Err(Error::InvalidInput(format!(
                "forearm_split must be between 0 and 1 (the share of a forearm lumped at the elbow; Codourey uses 2/3), got {forearm_split}"
            )));
        }
        non_negative("gravity", gravity)?;
        let d = DeltaDynamics { arm_inertia, arm_mass, arm_com, elbow_mass, forearm_mass, platform_mass, payload, forearm_split, gravity };
        if !(d.moving_mass() > 0.0) {
            return Err(Error::InvalidInput(format!(
                "the moving mass platform_mass + payload + 3·(1 − forearm_split)·forearm_mass must be > 0, got {}; give the platform a mass",
                d.moving_mass()
            )));
        }
        Ok(d)
    }

    /// The same robot carrying `payload` kg (≥ 0) instead.
    pub fn with_payload(&self, payload: f64) -> Result<Self> {
        non_negative("payload", payload)?;
        Ok(DeltaDynamics { payload, ..*self })
    }

    /// Inertia of one upper arm about its motor axis, rotor and gearbox reflected (kg·m²).
    pub fn arm_inertia(&self) -> f64 {
        self.arm_inertia
    }
    /// Mass of one upper arm (kg).
    pub fn arm_mass(&self) -> f64 {
        self.arm_mass
    }
    /// Distance of the upper arm's centre of mass from its axis (m).
    pub fn arm_com(&self) -> f64 {
        self.arm_com
    }
    /// Point mass at each elbow (kg).
    pub fn elbow_mass(&self) -> f64 {
        self.elbow_mass
    }
    /// Mass of one leg's forearm, both rods of the parallelogram (kg).
    pub fn forearm_mass(&self) -> f64 {
        self.forearm_mass
    }
    /// Mass of the moving platform (kg).
    pub fn platform_mass(&self) -> f64 {
        self.platform_mass
    }
    /// Mass of the carried part (kg).
    pub fn payload(&self) -> f64 {
        self.payload
    }
    /// Fraction of the forearm mass lumped at the elbow (the rest at the platform).
    pub fn forearm_split(&self) -> f64 {
        self.forearm_split
    }
    /// Gravitational acceleration along −z (m/s²).
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// The point mass lumped at each elbow: `elbow_mass + split·forearm_mass` (kg).
    pub fn elbow_lumped_mass(&self) -> f64 {
        self.elbow_mass + self.forearm_split * self.forearm_mass
    }

    /// The moving mass at the TCP: `platform_mass + payload + 3·(1 − split)·forearm_mass` (kg).
    pub fn moving_mass(&self) -> f64 {
        self.platform_mass + self.payload + 3.0 * (1.0 - self.forearm_split) * self.forearm_mass
    }

    /// `I_b = arm_inertia + (elbow_mass + split·forearm_mass)·r_f²` (kg·m²), each arm's inertia
    /// about its motor axis in the lumped model.
    pub fn arm_lumped_inertia(&self, robot: &DeltaRobot) -> f64 {
        self.arm_inertia + self.elbow_lumped_mass() * robot.upper_arm() * robot.upper_arm()
    }

    /// The first moment `arm_mass·arm_com + (elbow_mass + split·forearm_mass)·r_f` (kg·m) whose
    /// weight the arm's motor carries: `∂U_arms/∂θ_i = −g·moment·cos θ_i`.
    fn arm_moment(&self, robot: &DeltaRobot) -> f64 {
        self.arm_mass * self.arm_com + self.elbow_lumped_mass() * robot.upper_arm()
    }

    /// `∂U_arms/∂θ` at joint angles θ.
    #[inline]
    fn arm_gravity(&self, robot: &DeltaRobot, theta: &Vector3<f64>) -> Vector3<f64> {
        let k = -self.gravity * self.arm_moment(robot);
        theta.map(|t| k * t.cos())
    }

    /// `J_pᵀ = (J⁻¹)ᵀ` at p, from the robot's Jacobian (which refuses singular points).
    #[inline]
    fn jp_transpose(robot: &DeltaRobot, p: &Vector3<f64>) -> Result<Matrix3<f64>> {
        let j = robot.jacobian(p)?;
        match j.try_inverse() {
            Some(inv) => Ok(inv.transpose()),
            None => Err(Error::Singular(format!(
                "point ({}, {}, {}) m is singular: the Jacobian J cannot be inverted, so the platform force has no joint-torque equivalent",
                p.x, p.y, p.z
            ))),
        }
    }

    /// The gravity vector `(0, 0, −g)` of the base frame.
    #[inline]
    fn g_vec(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, -self.gravity)
    }

    /// Motor torques (N·m, one per arm, positive in the direction of increasing θ, i.e. turning the
    /// arm downward) for platform position `p`, velocity `v` and acceleration `a`:
    /// `τ = I_b·θ̈ + ∂U_arms/∂θ + J_pᵀ·m·(a − g)`. Allocation-free.
    pub fn torques(&self, robot: &DeltaRobot, p: &Vector3<f64>, v: &Vector3<f64>, a: &Vector3<f64>) -> Result<Vector3<f64>> {
        let js = robot.joint_motion(p, v, a)?;
        self.torques_with_joints(robot, p, a, &js)
    }

    /// [`torques`](Self::torques) when the caller already has the joint state
    /// `joints = robot.joint_motion(p, v, a)` (a trajectory sampler does): skips recomputing it.
    /// Only `joints.theta` and `joints.alpha` are used. Allocation-free.
    pub fn torques_with_joints(&self, robot: &DeltaRobot, p: &Vector3<f64>, a: &Vector3<f64>, joints: &JointState) -> Result<Vector3<f64>> {
        let jpt = Self::jp_transpose(robot, p)?;
        let ib = self.arm_lumped_inertia(robot);
        Ok(joints.alpha * ib + self.arm_gravity(robot, &joints.theta) + jpt * ((a - self.g_vec()) * self.moving_mass()))
    }

    /// The torques that hold the robot at rest at `p` (joint angles `theta = robot.inverse(p)`):
    /// the gravity part `∂U_arms/∂θ − J_pᵀ·m·g` of [`torques`](Self::torques), which a uniform time
    /// stretch of a motion leaves unchanged (the rest scales with the acceleration). Allocation-free.
    pub fn static_torques(&self, robot: &DeltaRobot, p: &Vector3<f64>, theta: &Vector3<f64>) -> Result<Vector3<f64>> {
        Ok(self.torque_frame(robot, p, theta)?.rest)
    }

    /// The parts of the torque that depend on the platform position `p` alone (joint angles
    /// `theta = robot.inverse(p)`): `τ = I_b·θ̈ + platform·p̈ + rest` equals
    /// [`torques`](Self::torques). They change slowly along a path, so a dense check can
    /// interpolate them between a few exact points. Allocation-free.
    pub fn torque_frame(&self, robot: &DeltaRobot, p: &Vector3<f64>, theta: &Vector3<f64>) -> Result<TorqueFrame> {
        let jpt = Self::jp_transpose(robot, p)?;
        let m = self.moving_mass();
        Ok(TorqueFrame { platform: jpt * m, rest: self.arm_gravity(robot, theta) - jpt * (self.g_vec() * m) })
    }

    /// Kinetic and potential energy of the lumped model at platform position `p` and velocity `v`:
    /// `T = ½·I_b·|θ̇|² + ½·m·|v|²`, `U = U_arms(θ) + m·g·p_z`.
    pub fn energy(&self, robot: &DeltaRobot, p: &Vector3<f64>, v: &Vector3<f64>) -> Result<Energy> {
        let js = robot.joint_motion(p, v, &Vector3::zeros())?;
        let ib = self.arm_lumped_inertia(robot);
        let m = self.moving_mass();
        let kinetic = 0.5 * ib * js.omega.norm_squared() + 0.5 * m * v.norm_squared();
        let u_arms = -self.gravity * self.arm_moment(robot) * js.theta.iter().map(|t| t.sin()).sum::<f64>();
        Ok(Energy { kinetic, potential: u_arms + m * self.gravity * p.z })
    }

    /// The torque rows at a path node (position `p`, arc-length derivatives `dp = p'(s)`,
    /// `ddp = p''(s)`): `τ = a·s̈ + b·ṡ² + c` exactly, because ṗ = p'ṡ, p̈ = p''ṡ² + p's̈,
    /// θ̇ = θ'ṡ and θ̈ = θ's̈ + θ''ṡ² with θ' = J p' and θ'' = `joint_motion(p, p', p'')`.θ̈.
    /// Allocation-free.
    pub fn torque_rows(&self, robot: &DeltaRobot, p: &Vector3<f64>, dp: &Vector3<f64>, ddp: &Vector3<f64>) -> Result<TorqueRows> {
        let js = robot.joint_motion(p, dp, ddp)?;
        let jpt = Self::jp_transpose(robot, p)?;
        let (ib, m) = (self.arm_lumped_inertia(robot), self.moving_mass());
        Ok(TorqueRows {
            a: js.omega * ib + jpt * (dp * m),
            b: js.alpha * ib + jpt * (ddp * m),
            c: self.arm_gravity(robot, &js.theta) - jpt * (self.g_vec() * m),
        })
    }

    /// [`torques`](Self::torques) over rows of flat (N, 3) row-major slices `p`, `v`, `a` into
    /// `out` (same length). An error names the row. No allocation.
    pub fn torques_into(&self, robot: &DeltaRobot, p: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) -> Result<()> {
        let n = p.len();
        if n % 3 != 0 || v.len() != n || a.len() != n || out.len() != n {
            return Err(Error::InvalidInput(format!(
                "p, v, a and out must be (N, 3) row-major slices of one length, a multiple of 3; got lengths {}, {}, {}, {}",
                p.len(),
                v.len(),
                a.len(),
                out.len()
            )));
        }
        let row = |s: &[f64], k: usize| Vector3::new(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
        for k in 0..n / 3 {
            let tau = self.torques(robot, &row(p, k), &row(v, k), &row(a, k)).map_err(|e| e.context(format_args!("row {k}")))?;
            out[3 * k..3 * k + 3].copy_from_slice(tau.as_slice());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dyn_() -> DeltaDynamics {
        DeltaDynamics::new(0.02, 0.4, 0.12, 0.05, 0.2, 0.3, 0.1, CODOUREY_SPLIT, 9.81).unwrap()
    }

    #[test]
    fn lumped_quantities_match_the_formulas_written_out() {
        let d = dyn_();
        let r = DeltaRobot::paper();
        assert!((d.moving_mass() - (0.3 + 0.1 + 3.0 * (1.0 / 3.0) * 0.2)).abs() < 1e-15);
        assert!((d.arm_lumped_inertia(&r) - (0.02 + (0.05 + 2.0 / 3.0 * 0.2) * 0.325 * 0.325)).abs() < 1e-15);
        assert_eq!(d.with_payload(2.0).unwrap().payload(), 2.0);
        assert!(d.with_payload(-1.0).is_err());
    }

    #[test]
    fn bad_parameters_name_themselves() {
        let ok = [0.02, 0.4, 0.12, 0.05, 0.2, 0.3, 0.1, 0.5, 9.81];
        let names =
            ["arm_inertia", "arm_mass", "arm_com", "elbow_mass", "forearm_mass", "platform_mass", "payload", "forearm_split", "gravity"];
        for (k, name) in names.iter().enumerate() {
            for bad in [f64::NAN, f64::INFINITY, -1.0, 1.5] {
                if bad == 1.5 && *name != "forearm_split" {
                    continue;
                }
                let mut x = ok;
                x[k] = bad;
                match DeltaDynamics::new(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]) {
                    Err(Error::InvalidInput(m)) => assert!(m.starts_with(name), "{m}"),
                    other => panic!("{name} = {bad}: {other:?}"),
                }
            }
        }
        match DeltaDynamics::new(0.02, 0.4, 0.12, 0.05, 0.2, 0.0, 0.0, 1.0, 9.81) {
            Err(Error::InvalidInput(m)) => assert!(m.contains("moving mass"), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_points_are_errors_not_panics() {
        let (d, r) = (dyn_(), DeltaRobot::paper());
        let z = Vector3::zeros();
        assert!(matches!(d.torques(&r, &Vector3::new(0.0, 0.0, -2.0), &z, &z), Err(Error::Unreachable(_))));
        assert!(matches!(d.torques(&r, &Vector3::new(0.0, 0.0, -0.8), &Vector3::new(f64::NAN, 0.0, 0.0), &z), Err(Error::InvalidInput(_))));
        let mut out = [0.0; 6];
        let p = [0.0, 0.0, -0.8, 0.0, 0.0, -3.0];
        match d.torques_into(&r, &p, &[0.0; 6], &[0.0; 6], &mut out) {
            Err(Error::Unreachable(m)) => assert!(m.starts_with("row 1"), "{m}"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(d.torques_into(&r, &p[..5], &[0.0; 5], &[0.0; 5], &mut out[..5]), Err(Error::InvalidInput(_))));
    }

    #[test]
    fn batch_and_joint_state_variants_equal_torques() {
        let (d, r) = (dyn_(), DeltaRobot::paper());
        let p = [0.05, -0.02, -0.8, -0.1, 0.07, -0.7];
        let v = [0.3, -1.0, 0.2, 1.5, 0.1, -0.4];
        let a = [10.0, -3.0, 20.0, -7.0, 4.0, 1.0];
        let mut out = [0.0; 6];
        d.torques_into(&r, &p, &v, &a, &mut out).unwrap();
        for k in 0..2 {
            let row = |s: &[f64]| Vector3::new(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
            let tau = d.torques(&r, &row(&p), &row(&v), &row(&a)).unwrap();
            assert_eq!(tau.as_slice(), &out[3 * k..3 * k + 3]);
            let js = r.joint_motion(&row(&p), &row(&v), &row(&a)).unwrap();
            assert_eq!(d.torques_with_joints(&r, &row(&p), &row(&a), &js).unwrap(), tau);
        }
    }
}
