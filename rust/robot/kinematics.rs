//! Kinematics of the 3-DOF Delta robot (seed paper, Section 2, Figs. 1-2), in SI units.
//!
//! Notation follows the paper: base radius `R`, platform radius `r`, upper (active) arm `r_f`,
//! lower (parallelogram) arm `r_e`, arm directions `φ_i`, joint angles `θ_i` measured downward from
//! the base plane. The platform centre is `p`; the base plane is `z = 0` and the workspace lies below
//! it (`z < 0`). For arm `i` the loop-closure vector is
//! `q_i = p − e_i − r_f u_i(θ_i)`, with `|q_i| = r_e` (eq. 3), `e_i = (R − r)(cos φ_i, sin φ_i, 0)` and
//! `u_i = (cos φ_i cos θ_i, sin φ_i cos θ_i, −sin θ_i)` (eq. 2).

use crate::error::{finite, length, positive, Error, Result};
use nalgebra::{Matrix3, Vector3};

/// Tolerance of the singularity tests of [`DeltaRobot::jacobian`] and [`DeltaRobot::joint_motion`].
///
/// Both tests are dimensionless. A configuration is singular when, for some arm, the cosine between
/// the lower arm `w_i` and the upper arm's tangent `ψ_i = ∂u_i/∂θ_i` falls below it
/// (`|w_iᵀψ_i| < SINGULARITY_TOL`, a vanishing diagonal term of `J_q`, eq. 12: upper and lower arm
/// within about 0.06° of collinear, the workspace boundary), or when the three unit lower-arm
/// vectors span less than that volume (`|det J_x| < SINGULARITY_TOL`, eq. 12: lower arms within
/// about 0.06° of coplanar, a parallel singularity).
pub const SINGULARITY_TOL: f64 = 1e-3;

/// Joint position, velocity and acceleration of the three actuated arms (rad, rad/s, rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// Joint angles θ (rad).
    pub theta: Vector3<f64>,
    /// Joint rates θ̇ (rad/s).
    pub omega: Vector3<f64>,
    /// Joint accelerations θ̈ (rad/s²).
    pub alpha: Vector3<f64>,
}

/// A Delta robot's geometry with the per-arm constants precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeltaRobot {
    base_radius: f64,
    platform_radius: f64,
    upper_arm: f64,
    lower_arm: f64,
    arm_angles: [f64; 3],
    cos_phi: [f64; 3],
    sin_phi: [f64; 3],
    /// `R − r`, the radius of the `e_i` (eq. 1).
    offset: f64,
    /// `r_e² − r_f² − (R − r)²`, the constant part of W (eq. 6).
    w_const: f64,
}

/// Per-arm quantities of one pose: the joint angle and what the Jacobian needs of it.
#[derive(Debug, Clone, Copy)]
struct ArmPose {
    theta: f64,
    /// `u_i`, the upper arm's unit vector (eq. 2).
    u: Vector3<f64>,
    /// `ψ_i = ∂u_i/∂θ_i` (below eq. 10).
    psi: Vector3<f64>,
    /// `q_i = r_e w_i = p − e_i − r_f u_i` (eq. 13).
    q: Vector3<f64>,
}

impl DeltaRobot {
    /// The arm angles of eq. (2): `φ_i = 2π(i − 1)/3`.
    pub const PAPER_ARM_ANGLES: [f64; 3] = [0.0, 2.0 * std::f64::consts::PI / 3.0, 4.0 * std::f64::consts::PI / 3.0];

    /// A robot from its four lengths (m) and three arm angles (rad).
    ///
    /// Lengths must be finite, `R`, `r_f`, `r_e` > 0 and `r` ≥ 0; the arm angles must be finite and
    /// pairwise distinct modulo 2π (by more than 1e-6 rad).
    pub fn new(base_radius: f64, platform_radius: f64, upper_arm: f64, lower_arm: f64, arm_angles: [f64; 3]) -> Result<Self> {
        positive("base_radius", base_radius)?;
        finite("platform_radius", platform_radius)?;
        if platform_radius < 0.0 {
            return Err(Error::InvalidInput(format!("platform_radius must be >= 0, got {platform_radius}")));
        }
        positive("upper_arm", upper_arm)?;
        positive("lower_arm", lower_arm)?;
        for (name, x) in
            [("base_radius", base_radius), ("platform_radius", platform_radius), ("upper_arm", upper_arm), ("lower_arm", lower_arm)]
        {
            length(name, x)?;
        }
        for (i, a) in arm_angles.iter().enumerate() {
            finite(&format!("arm_angles[{i}]"), *a)?;
            if a.abs() > std::f64::consts::TAU {
                return Err(Error::InvalidInput(format!(
                    "arm_angles[{i}] = {a} rad is more than a full turn: angles are in radians; did you mean degrees ({} rad)?",
                    a.to_radians()
                )));
            }
        }
        for i in 0..3 {
            for j in (i + 1)..3 {
                let d = (arm_angles[i] - arm_angles[j]).rem_euclid(std::f64::consts::TAU);
                if d.min(std::f64::consts::TAU - d) < 1e-6 {
                    return Err(Error::InvalidInput(format!(
                        "arm_angles[{i}] = {} and arm_angles[{j}] = {} coincide (mod 2π); give three distinct arm directions",
                        arm_angles[i], arm_angles[j]
                    )));
                }
            }
        }
        Ok(DeltaRobot {
            base_radius,
            platform_radius,
            upper_arm,
            lower_arm,
            arm_angles,
            cos_phi: arm_angles.map(f64::cos),
            sin_phi: arm_angles.map(f64::sin),
            offset: base_radius - platform_radius,
            w_const: lower_arm * lower_arm - upper_arm * upper_arm - (base_radius - platform_radius).powi(2),
        })
    }

    /// The experimental robot of the paper's Section 4.2: R = 0.150, r = 0.051, r_f = 0.325,
    /// r_e = 0.800 m, arm angles of eq. (2).
    pub fn paper() -> Self {
        // The constants are valid, so this cannot fail.
        match Self::new(0.150, 0.051, 0.325, 0.800, Self::PAPER_ARM_ANGLES) {
            Ok(r) => r,
            Err(_) => unreachable!("the paper's robot is valid"),
        }
    }

    /// Base radius R (m).
    pub fn base_radius(&self) -> f64 {
        self.base_radius
    }
    /// Platform radius r (m).
    pub fn platform_radius(&self) -> f64 {
        self.platform_radius
    }
    /// Upper (active) arm length r_f (m).
    pub fn upper_arm(&self) -> f64 {
        self.upper_arm
    }
    /// Lower (parallelogram) arm length r_e (m).
    pub fn lower_arm(&self) -> f64 {
        self.lower_arm
    }
    /// Arm directions φ_i (rad).
    pub fn arm_angles(&self) -> [f64; 3] {
        self.arm_angles
    }

    /// `e_i` of eq. (1).
    fn e(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.offset * self.cos_phi[i], self.offset * self.sin_phi[i], 0.0)
    }

    /// Half-angle tangent `tan(θ_i/2)` of arm `i`'s inverse kinematics, eq. (5)-(7), in the
    /// elbow-out assembly mode of Fig. 2; `p2 = |p|²`.
    ///
    /// With `U cos θ + V sin θ = W` (eq. 6) the half-angle substitution gives eq. (7); of its two
    /// roots the elbow-out one (the elbow farther out, larger `cos θ`) is
    /// `tan(θ/2) = (U − W)/(√(U² + V² − W²) − V)`, written this way (the conjugate of eq. 7's
    /// `−V − √…` form) so that nothing cancels: for `z < 0`, `V < 0` and the denominator is
    /// positive.
    #[inline(always)]
    fn half_tan(&self, i: usize, p: &Vector3<f64>, p2: f64) -> Result<f64> {
        let (c, s) = (self.cos_phi[i], self.sin_phi[i]);
        let (rf, d) = (self.upper_arm, self.offset);
        let rho = p.x * c + p.y * s;
        let u_ = 2.0 * rf * (d - rho);
        let v_ = 2.0 * rf * p.z;
        let w_ = self.w_const - p2 + 2.0 * d * rho;
        let disc = u_ * u_ + v_ * v_ - w_ * w_;
        if !(disc >= 0.0) {
            return Err(self.unreachable_arm(i, p, disc));
        }
        Ok((u_ - w_) / (disc.sqrt() - v_))
    }

    #[cold]
    fn unreachable_arm(&self, i: usize, p: &Vector3<f64>, disc: f64) -> Error {
        Error::Unreachable(format!(
            "point ({}, {}, {}) m is outside the workspace: arm {} (φ = {:.6} rad) cannot reach it (U² + V² − W² = {:.3e} < 0, eq. 7)",
            p.x,
            p.y,
            p.z,
            i + 1,
            self.arm_angles[i],
            disc
        ))
    }

    /// Arm `i`'s pose: the joint angle and, from the same half-angle tangent with no further
    /// trigonometry, `u_i`, `ψ_i` and `q_i`.
    #[inline]
    fn arm(&self, i: usize, p: &Vector3<f64>, p2: f64) -> Result<ArmPose> {
        let (c, s) = (self.cos_phi[i], self.sin_phi[i]);
        let t = self.half_tan(i, p, p2)?;
        let t2 = t * t;
        let inv = 1.0 / (1.0 + t2);
        let (cos_t, sin_t) = ((1.0 - t2) * inv, 2.0 * t * inv);
        let u = Vector3::new(c * cos_t, s * cos_t, -sin_t);
        let psi = Vector3::new(-c * sin_t, -s * sin_t, -cos_t);
        let q = p - self.e(i) - self.upper_arm * u;
        Ok(ArmPose { theta: 2.0 * t.atan(), u, psi, q })
    }

    /// `InvalidInput` for a non-finite point, `Unreachable` for one at or above the base plane.
    #[inline]
    fn check_below_base(p: &Vector3<f64>) -> Result<()> {
        check_point("p", p)?;
        if !(p.z < 0.0) {
            return Err(Error::Unreachable(format!(
                "point ({}, {}, {}) m is outside the workspace: the platform must be below the base plane (z < 0)",
                p.x, p.y, p.z
            )));
        }
        Ok(())
    }

    /// The three arms' poses at platform position `p` (which must be finite and below the base).
    #[inline]
    fn arms(&self, p: &Vector3<f64>) -> Result<[ArmPose; 3]> {
        Self::check_below_base(p)?;
        let p2 = p.norm_squared();
        Ok([self.arm(0, p, p2)?, self.arm(1, p, p2)?, self.arm(2, p, p2)?])
    }

    /// Joint angles θ (rad) for platform position `p` (m): eq. (5)-(7), elbows out.
    pub fn inverse(&self, p: &Vector3<f64>) -> Result<Vector3<f64>> {
        Self::check_below_base(p)?;
        let p2 = p.norm_squared();
        let t = [self.half_tan(0, p, p2)?, self.half_tan(1, p, p2)?, self.half_tan(2, p, p2)?];
        Ok(Vector3::new(2.0 * t[0].atan(), 2.0 * t[1].atan(), 2.0 * t[2].atan()))
    }

    /// [`inverse`](Self::inverse) of a point a task names, e.g. "place point": when it is out of
    /// reach the error says which point it is (a pick or place point out of reach is the task's
    /// fault, not its path's) and what cannot reach it.
    pub fn reach(&self, name: &str, p: &Vector3<f64>) -> Result<Vector3<f64>> {
        self.inverse(p).map_err(|e| match e {
            Error::Unreachable(why) => {
                Error::Unreachable(format!("the {name} is out of reach of the robot: {why}; move the {name} into the workspace"))
            }
            other => other,
        })
    }

    /// Platform position (m) for joint angles θ (rad): the intersection of the three spheres of
    /// radius `r_e` about the elbows `e_i + r_f u_i`, taking the lower of the two mirror solutions
    /// (the platform below the elbows, the working assembly mode). It inverts
    /// [`inverse`](Self::inverse) to round-off (1e-12 m / 1e-12 rad) while every arm is elbow-out:
    /// on the paper's robot for θ_i in [−1.3, π/2), measured both ways (`tests/test_docs.py`); with
    /// an arm raised past about −1.37 rad (elbow in) the elbow-out inverse is another θ.
    pub fn forward(&self, theta: &Vector3<f64>) -> Result<Vector3<f64>> {
        check_point("theta", theta)?;
        let rf = self.upper_arm;
        let elbow = |i: usize| {
            let (ct, st) = (theta[i].cos(), theta[i].sin());
            Vector3::new((self.offset + rf * ct) * self.cos_phi[i], (self.offset + rf * ct) * self.sin_phi[i], -rf * st)
        };
        let (c1, c2, c3) = (elbow(0), elbow(1), elbow(2));
        // Trilateration in the frame ex along c1→c2, ey in the plane of the three centres.
        let d12 = c2 - c1;
        let d = d12.norm();
        let scale = self.lower_arm.max(self.base_radius);
        if d < 1e-9 * scale {
            return Err(Error::Singular(format!(
                "joint angles ({}, {}, {}) rad put elbows 1 and 2 at the same point; the platform position is undetermined",
                theta[0], theta[1], theta[2]
            )));
        }
        let ex = d12 / d;
        let d13 = c3 - c1;
        let i = ex.dot(&d13);
        let ey_raw = d13 - i * ex;
        let j = ey_raw.norm();
        if j < 1e-9 * scale {
            return Err(Error::Singular(format!(
                "joint angles ({}, {}, {}) rad put the three elbows on one line; the platform position is undetermined",
                theta[0], theta[1], theta[2]
            )));
        }
        let ey = ey_raw / j;
        let mut ez = ex.cross(&ey);
        if ez.z > 0.0 {
            ez = -ez; // the lower of the two mirror solutions
        }
        // Equal radii: x = d/2, y = (i² + j² − 2 i x) / (2 j).
        let x = 0.5 * d;
        let y = (i * i + j * j - 2.0 * i * x) / (2.0 * j);
        let z2 = self.lower_arm * self.lower_arm - x * x - y * y;
        if !(z2 >= 0.0) {
            return Err(Error::Unreachable(format!(
                "joint angles ({}, {}, {}) rad are not assemblable: the lower arms (r_e = {} m) cannot meet at one platform position",
                theta[0], theta[1], theta[2], self.lower_arm
            )));
        }
        Ok(c1 + x * ex + y * ey + z2.sqrt() * ez)
    }

    /// `q_iᵀψ_i` per arm and `det J_x` (unit rows `w_i`): the raw quantities of both singularity tests.
    #[inline]
    fn measures(&self, a: &[ArmPose; 3]) -> ([f64; 3], f64) {
        let re = self.lower_arm;
        let qpsi = [a[0].q.dot(&a[0].psi), a[1].q.dot(&a[1].psi), a[2].q.dot(&a[2].psi)];
        let det = Matrix3::from_rows(&[a[0].q.transpose(), a[1].q.transpose(), a[2].q.transpose()]).determinant() / (re * re * re);
        (qpsi, det)
    }

    /// The two dimensionless singularity measures at `p` (see [`SINGULARITY_TOL`]):
    /// `(min_i |w_iᵀψ_i|, |det J_x|)`, both in [0, 1]; the Jacobian is refused below the tolerance.
    pub fn singularity_measures(&self, p: &Vector3<f64>) -> Result<(f64, f64)> {
        let (qpsi, det) = self.measures(&self.arms(p)?);
        let arm = qpsi.iter().map(|x| (x / self.lower_arm).abs()).fold(f64::INFINITY, f64::min);
        Ok((arm, det.abs()))
    }

    /// Checks both singularity tests (see [`SINGULARITY_TOL`]) and returns the `J_q` diagonal
    /// `r_f q_iᵀψ_i` (so that `θ̇_i = q_iᵀṗ / (r_f q_iᵀψ_i)`, eq. 10 with `w_i = q_i / r_e`).
    #[inline]
    fn jq_diagonal(&self, p: &Vector3<f64>, a: &[ArmPose; 3]) -> Result<[f64; 3]> {
        let re = self.lower_arm;
        let (qpsi, det) = self.measures(a);
        for i in 0..3 {
            if !(qpsi[i].abs() >= SINGULARITY_TOL * re) {
                let c = (qpsi[i] / re).abs();
                return Err(Error::Singular(format!(
                    "point ({}, {}, {}) m is singular: arm {} has its upper and lower arm collinear (|w·ψ| = {c:.3e} < {SINGULARITY_TOL:e}, J_q of eq. 12)",
                    p.x,
                    p.y,
                    p.z,
                    i + 1
                )));
            }
        }
        if !(det.abs() >= SINGULARITY_TOL) {
            return Err(Error::Singular(format!(
                "point ({}, {}, {}) m is singular: the lower arms are nearly coplanar (|det J_x| = {:.3e} < {SINGULARITY_TOL:e}, eq. 12)",
                p.x,
                p.y,
                p.z,
                det.abs()
            )));
        }
        Ok(qpsi.map(|x| self.upper_arm * x))
    }

    /// The velocity Jacobian `J = J_q⁻¹ J_x` with `θ̇ = J ṗ` (eq. 11-13).
    pub fn jacobian(&self, p: &Vector3<f64>) -> Result<Matrix3<f64>> {
        let a = self.arms(p)?;
        let diag = self.jq_diagonal(p, &a)?;
        Ok(Matrix3::from_rows(&[(a[0].q / diag[0]).transpose(), (a[1].q / diag[1]).transpose(), (a[2].q / diag[2]).transpose()]))
    }

    /// Joint position, velocity and acceleration for a platform state (p, ṗ, p̈).
    ///
    /// Velocity from eq. (10)-(11). Acceleration by differentiating the loop closure `q_iᵀq_i = r_e²`
    /// (eq. 3) twice: with `q̇_i = ṗ − r_f ψ_i θ̇_i` and `∂ψ_i/∂θ_i = −u_i`,
    /// `θ̈_i = (q_iᵀp̈ + r_f θ̇_i² q_iᵀu_i + |q̇_i|²) / (r_f q_iᵀψ_i)`.
    pub fn joint_motion(&self, p: &Vector3<f64>, v: &Vector3<f64>, acc: &Vector3<f64>) -> Result<JointState> {
        let a = self.arms(p)?;
        check_point("v", v)?;
        check_point("a", acc)?;
        let diag = self.jq_diagonal(p, &a)?;
        let rf = self.upper_arm;
        let mut out = JointState { theta: Vector3::zeros(), omega: Vector3::zeros(), alpha: Vector3::zeros() };
        for i in 0..3 {
            let arm = &a[i];
            let inv = 1.0 / diag[i];
            let omega = arm.q.dot(v) * inv;
            let qdot = v - rf * omega * arm.psi;
            let alpha = (arm.q.dot(acc) + rf * omega * omega * arm.q.dot(&arm.u) + qdot.norm_squared()) * inv;
            out.theta[i] = arm.theta;
            out.omega[i] = omega;
            out.alpha[i] = alpha;
        }
        Ok(out)
    }

    /// `q_i = p − e_i − r_f u_i(θ_i)` for given joint angles: the loop-closure vector of eq. (3),
    /// whose norm is `r_e` at every valid solution (exposed for tests and diagnostics).
    pub fn loop_closure(&self, p: &Vector3<f64>, theta: &Vector3<f64>) -> Vector3<f64> {
        let mut out = Vector3::zeros();
        for i in 0..3 {
            let (ct, st) = (theta[i].cos(), theta[i].sin());
            let u = Vector3::new(self.cos_phi[i] * ct, self.sin_phi[i] * ct, -st);
            out[i] = (p - self.e(i) - self.upper_arm * u).norm();
        }
        out
    }

    /// Joint angles and their first three derivatives along a path: θ(s), θ'(s), θ''(s), θ'''(s)
    /// from the platform point `p` and its path derivatives `d1 = dp/ds`, `d2`, `d3` (for a
    /// time-optimal parameterisation, where θ̇ = θ'ṡ, θ̈ = θ''ṡ² + θ's̈ and
    /// θ⃛ = θ'''ṡ³ + 3θ''ṡs̈ + θ's⃛).
    ///
    /// The same closed form as [`joint_jerk`](Self::joint_jerk) with time replaced by `s`: the
    /// per-arm loop closure `F_i = |q_i|² − r_e² = 0` (eq. 3) differentiated three times.
    pub fn joint_path_derivatives(
        &self,
        p: &Vector3<f64>,
        d1: &Vector3<f64>,
        d2: &Vector3<f64>,
        d3: &Vector3<f64>,
    ) -> Result<JointDerivatives> {
        self.joint_derivatives(p, d1, d2, d3, ["d1", "d2", "d3"])
    }

    /// Joint position, velocity, acceleration and jerk for a platform state (p, ṗ, p̈, p⃛).
    ///
    /// With `q_i = p − e_i − r_f u_i(θ_i)`, `∂u_i/∂θ_i = ψ_i` and `∂ψ_i/∂θ_i = −u_i`, the loop
    /// closure `q_iᵀq_i = r_e²` (eq. 3) differentiated once, twice and three times gives
    /// `q_iᵀq̇_i = 0`, `|q̇_i|² + q_iᵀq̈_i = 0` and `3q̇_iᵀq̈_i + q_iᵀq⃛_i = 0`, with
    /// `q̇ = ṗ − r_f ψ θ̇`, `q̈ = p̈ + r_f u θ̇² − r_f ψ θ̈`, `q⃛ = p⃛ + r_f ψ θ̇³ + 3 r_f u θ̇θ̈ − r_f ψ θ⃛`, so
    /// `θ⃛_i = (q_iᵀp⃛ + r_f θ̇_i³ q_iᵀψ_i + 3 r_f θ̇_iθ̈_i q_iᵀu_i + 3 q̇_iᵀq̈_i) / (r_f q_iᵀψ_i)`.
    /// Position, velocity and acceleration are those of [`joint_motion`](Self::joint_motion).
    pub fn joint_jerk(&self, p: &Vector3<f64>, v: &Vector3<f64>, a: &Vector3<f64>, j: &Vector3<f64>) -> Result<JointDerivatives> {
        self.joint_derivatives(p, v, a, j, ["v", "a", "j"])
    }

    #[inline]
    fn joint_derivatives(
        &self,
        p: &Vector3<f64>,
        d1: &Vector3<f64>,
        d2: &Vector3<f64>,
        d3: &Vector3<f64>,
        names: [&str; 3],
    ) -> Result<JointDerivatives> {
        let arms = self.arms(p)?;
        check_point(names[0], d1)?;
        check_point(names[1], d2)?;
        check_point(names[2], d3)?;
        let diag = self.jq_diagonal(p, &arms)?;
        let rf = self.upper_arm;
        let mut out = JointDerivatives { theta: Vector3::zeros(), d1: Vector3::zeros(), d2: Vector3::zeros(), d3: Vector3::zeros() };
        for i in 0..3 {
            let arm = &arms[i];
            let inv = 1.0 / diag[i];
            let (qu, qpsi) = (arm.q.dot(&arm.u), diag[i] / rf);
            let w1 = arm.q.dot(d1) * inv;
            let q1 = d1 - rf * w1 * arm.psi;
            let w2 = (arm.q.dot(d2) + rf * w1 * w1 * qu + q1.norm_squared()) * inv;
            let q2 = d2 + rf * w1 * w1 * arm.u - rf * w2 * arm.psi;
            let w3 = (arm.q.dot(d3) + rf * w1 * w1 * w1 * qpsi + 3.0 * rf * w1 * w2 * qu + 3.0 * q1.dot(&q2)) * inv;
            out.theta[i] = arm.theta;
            out.d1[i] = w1;
            out.d2[i] = w2;
            out.d3[i] = w3;
        }
        Ok(out)
    }
}

/// `InvalidInput` unless all three components are finite.
#[inline]
pub(crate) fn check_point(what: &str, p: &Vector3<f64>) -> Result<()> {
    if p.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::InvalidInput(format!("{what} must be finite, got ({}, {}, {})", p.x, p.y, p.z)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_home_pose_is_about_029_rad() {
        let th = DeltaRobot::paper().inverse(&Vector3::new(0.0, 0.0, -0.78)).unwrap();
        for i in 0..3 {
            assert!((th[i] - 0.29).abs() < 0.01, "{th:?}");
        }
        // Solve U cos θ + V sin θ = W independently with atan2/acos (the other form of eq. 7).
        let (rf, re, d, z): (f64, f64, f64, f64) = (0.325, 0.8, 0.099, -0.78);
        let (u, v, w) = (2.0 * rf * d, 2.0 * rf * z, re * re - rf * rf - z * z - d * d);
        let expect = v.atan2(u) + (w / (u * u + v * v).sqrt()).acos();
        assert!((th[0] - expect).abs() < 1e-14, "{} vs {}", th[0], expect);
    }

    #[test]
    fn bad_robots_are_rejected() {
        assert!(matches!(DeltaRobot::new(0.0, 0.05, 0.3, 0.8, DeltaRobot::PAPER_ARM_ANGLES), Err(Error::InvalidInput(_))));
        assert!(matches!(DeltaRobot::new(0.15, -0.1, 0.3, 0.8, DeltaRobot::PAPER_ARM_ANGLES), Err(Error::InvalidInput(_))));
        assert!(matches!(DeltaRobot::new(0.15, 0.05, f64::NAN, 0.8, DeltaRobot::PAPER_ARM_ANGLES), Err(Error::InvalidInput(_))));
        assert!(matches!(DeltaRobot::new(0.15, 0.05, 0.3, 0.8, [0.0, std::f64::consts::TAU, 1.0]), Err(Error::InvalidInput(_))));
    }

    #[test]
    fn unreachable_and_singular_points_are_errors() {
        let r = DeltaRobot::paper();
        assert!(matches!(r.inverse(&Vector3::new(0.0, 0.0, -2.0)), Err(Error::Unreachable(_))));
        assert!(matches!(r.inverse(&Vector3::new(0.0, 0.0, 0.1)), Err(Error::Unreachable(_))));
        assert!(matches!(r.inverse(&Vector3::new(f64::NAN, 0.0, -0.7)), Err(Error::InvalidInput(_))));
        // On the workspace boundary below the base the arm and forearm of every arm are collinear.
        let z = -((0.325f64 + 0.8).powi(2) - 0.099f64.powi(2)).sqrt();
        let p = Vector3::new(0.0, 0.0, z * (1.0 - 1e-12));
        assert!(matches!(r.jacobian(&p), Err(Error::Singular(_))), "{:?}", r.jacobian(&p));
    }
}

/// Joint angles and their first three derivatives (rad and rad per unit of the independent
/// variable: time, giving θ̇, θ̈, θ⃛ from [`DeltaRobot::joint_jerk`], or arc length, giving θ', θ'',
/// θ''' from [`DeltaRobot::joint_path_derivatives`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointDerivatives {
    /// θ (rad).
    pub theta: Vector3<f64>,
    /// First derivative (θ̇ in rad/s, or θ' in rad/m).
    pub d1: Vector3<f64>,
    /// Second derivative (θ̈, or θ'').
    pub d2: Vector3<f64>,
    /// Third derivative (θ⃛, the joint jerk, or θ''').
    pub d3: Vector3<f64>,
}
