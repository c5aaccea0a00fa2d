//! `DeltaRobot`: kinematics, one point or a batch.

use crate::py::convert::{batch, points, real, triple, vec3, Points};
use crate::py::error::{err, invalid};
use crate::robot::kinematics::DeltaRobot;
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

pub(crate) fn arr3<'py>(py: Python<'py>, v: &Vector3<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, &vec3(v))
}

/// The two dimensionless singularity measures at a point, in [0, 1]; the Jacobian is refused when
/// either is below SINGULARITY_TOL.
#[pyclass(name = "SingularityMeasures", module = "deltaph", frozen, get_all)]
pub struct SingularityMeasures {
    /// min_i |w_i·ψ_i|: upper and lower arm alignment (0 when an arm is stretched or folded).
    arm: f64,
    /// |det J_x|: the lower arms' spread (0 when they are coplanar).
    volume: f64,
}

#[pymethods]
impl SingularityMeasures {
    fn __repr__(&self) -> String {
        format!("SingularityMeasures(arm={}, volume={})", self.arm, self.volume)
    }
}

/// A 3-DOF Delta robot (SI units): base radius R, platform radius r, upper arm r_f, lower arm r_e and
/// the three arm directions φ_i (default eq. 2: 0, 2π/3, 4π/3).
///
/// The base frame has z up and the workspace below the base (z < 0); joint angle θ_i is measured
/// downward from the base plane (positive turns arm i down); arm i points along φ_i. Kinematics
/// take one point, shape (3,), or a batch, shape (N, 3).
///
/// Args:
///     base_radius: R, base centre to a motor axis (m).
///     platform_radius: r, platform centre to an elbow-rod attachment (m).
///     upper_arm: r_f, the driven arm's length (m).
///     lower_arm: r_e, the parallelogram rods' length (m).
///     arm_angles: φ_1..3 (rad), three distinct angles; default (0, 2π/3, 4π/3), arm 1 along +x.
///         How the robot is mounted relative to the task frame.
///
/// Raises:
///     InvalidInputError: a non-positive or non-finite length, a length over 10 m ("did you mean
///         millimetres?"), coincident arm angles or an angle over 2π.
///     TypeError: a string, a bool or an array where a number goes.
///
/// Examples:
///     >>> robot = deltaph.DeltaRobot(base_radius=0.150, platform_radius=0.051, upper_arm=0.325, lower_arm=0.800)
///     >>> theta = robot.inverse((0.0, 0.0, -0.78))
///     >>> [round(float(x), 4) for x in theta]
///     [0.291, 0.291, 0.291]
///     >>> [round(float(x), 9) for x in robot.forward(theta)]
///     [0.0, 0.0, -0.78]
#[pyclass(name = "DeltaRobot", module = "deltaph", frozen)]
#[derive(Clone)]
pub struct PyDeltaRobot {
    pub inner: DeltaRobot,
}

#[pymethods]
impl PyDeltaRobot {
    #[new]
    #[pyo3(signature = (base_radius, platform_radius, upper_arm, lower_arm, arm_angles=None))]
    fn new(
        base_radius: &Bound<'_, PyAny>,
        platform_radius: &Bound<'_, PyAny>,
        upper_arm: &Bound<'_, PyAny>,
        lower_arm: &Bound<'_, PyAny>,
        arm_angles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let angles = match arm_angles {
            Some(a) if !a.is_none() => triple(a, "arm_angles")?,
            _ => DeltaRobot::PAPER_ARM_ANGLES,
        };
        let (r, pr) = (real(base_radius, "base_radius")?, real(platform_radius, "platform_radius")?);
        let (u, l) = (real(upper_arm, "upper_arm")?, real(lower_arm, "lower_arm")?);
        Ok(PyDeltaRobot { inner: DeltaRobot::new(r, pr, u, l, angles).map_err(err)? })
    }

    /// The paper's experimental robot (Section 4.2): R = 0.150, r = 0.051, r_f = 0.325, r_e = 0.800 m.
    #[staticmethod]
    fn paper() -> Self {
        PyDeltaRobot { inner: DeltaRobot::paper() }
    }

    /// R, base centre to a motor axis (m).
    #[getter]
    fn base_radius(&self) -> f64 {
        self.inner.base_radius()
    }
    /// r, platform centre to an elbow-rod attachment (m).
    #[getter]
    fn platform_radius(&self) -> f64 {
        self.inner.platform_radius()
    }
    /// r_f, the driven (upper) arm's length (m).
    #[getter]
    fn upper_arm(&self) -> f64 {
        self.inner.upper_arm()
    }
    /// r_e, the parallelogram (lower) arm's length (m).
    #[getter]
    fn lower_arm(&self) -> f64 {
        self.inner.lower_arm()
    }
    /// φ_1..3 (rad), the arm directions in the base frame (eq. 2).
    #[getter]
    fn arm_angles(&self) -> (f64, f64, f64) {
        let a = self.inner.arm_angles();
        (a[0], a[1], a[2])
    }

    /// Joint angles θ (rad) for platform position(s) p (m), eq. (5)-(7), elbows out.
    ///
    /// Args:
    ///     p: platform centre (m), shape (3,) or (N, 3), base frame (z < 0 below the base).
    ///
    /// Returns:
    ///     θ (rad), shape (3,) or (N, 3); `forward` of it gives p back to 1e-12 m when every θ_i is in
    ///     [−1.3, π/2) (the paper's robot, measured).
    ///
    /// Raises:
    ///     UnreachableError: p outside the workspace (the message names the arm).
    ///     InvalidInputError: NaN/inf, a wrong shape, or p at or above the base plane.
    fn inverse<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner;
        match points(p, "p")? {
            Points::One(p) => Ok(arr3(py, &r.inverse(&p).map_err(err)?).into_any()),
            Points::Many(rows) => {
                let [out] = batch::<1, _>(py, &[rows.view()], |a| Ok([r.inverse(&a[0])?]))?;
                Ok(out.into_any())
            }
        }
    }

    /// Platform position(s) p (m) for joint angles θ (rad): the three-sphere intersection below the elbows.
    ///
    /// Args:
    ///     theta: θ_1..3 (rad), shape (3,) or (N, 3), measured downward from the base plane.
    ///
    /// Returns:
    ///     p (m), shape (3,) or (N, 3). On the paper's robot `inverse` and `forward` invert each other
    ///     to 1e-12 for θ_i in [−1.3, π/2) (measured); with an arm raised further (elbow in) the
    ///     elbow-out inverse of p is another θ.
    ///
    /// Raises:
    ///     UnreachableError: the spheres do not meet (no platform position for θ).
    ///     InvalidInputError: NaN/inf or a wrong shape.
    fn forward<'py>(&self, py: Python<'py>, theta: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner;
        match points(theta, "theta")? {
            Points::One(t) => Ok(arr3(py, &r.forward(&t).map_err(err)?).into_any()),
            Points::Many(rows) => {
                let [out] = batch::<1, _>(py, &[rows.view()], |a| Ok([r.forward(&a[0])?]))?;
                Ok(out.into_any())
            }
        }
    }

    /// The Jacobian J with θ̇ = J ṗ (eq. 11-13): shape (3, 3), or (N, 3, 3) for a batch.
    fn jacobian<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner;
        let to_rows = |j: nalgebra::Matrix3<f64>| [j.row(0).transpose(), j.row(1).transpose(), j.row(2).transpose()];
        match points(p, "p")? {
            Points::One(p) => {
                let j = r.jacobian(&p).map_err(err)?;
                let rows: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|k| j[(i, k)]).collect()).collect();
                Ok(PyArray2::from_vec2(py, &rows)?.into_any())
            }
            Points::Many(rows) => {
                let outs = batch::<3, _>(py, &[rows.view()], |a| Ok(to_rows(r.jacobian(&a[0])?)))?;
                // Stack row i of each J: out[n, i, :] = outs[i][n, :].
                let stacked = py.import("numpy")?.call_method1("stack", (outs.to_vec(), 1))?;
                Ok(stacked)
            }
        }
    }

    /// (θ, θ̇, θ̈) for platform position p, velocity v and acceleration a; each (3,) or (N, 3).
    fn joint_motion<'py>(
        &self,
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let r = self.inner;
        match (points(p, "p")?, points(v, "v")?, points(a, "a")?) {
            (Points::One(p), Points::One(v), Points::One(a)) => {
                let s = r.joint_motion(&p, &v, &a).map_err(err)?;
                Ok((arr3(py, &s.theta).into_any(), arr3(py, &s.omega).into_any(), arr3(py, &s.alpha).into_any()))
            }
            (Points::Many(p), Points::Many(v), Points::Many(a)) => {
                let [t, o, al] = batch::<3, _>(py, &[p.view(), v.view(), a.view()], |x| {
                    let s = r.joint_motion(&x[0], &x[1], &x[2])?;
                    Ok([s.theta, s.omega, s.alpha])
                })?;
                Ok((t.into_any(), o.into_any(), al.into_any()))
            }
            _ => Err(invalid("p, v and a must all be single points (3,) or all batches (N, 3)".to_string())),
        }
    }

    /// (min_i |w_i·ψ_i|, |det J_x|) at one point p: the two singularity measures, in [0, 1].
    fn singularity_measures(&self, p: &Bound<'_, PyAny>) -> PyResult<SingularityMeasures> {
        let (arm, volume) = self.inner.singularity_measures(&Vector3::from(triple(p, "p")?)).map_err(err)?;
        Ok(SingularityMeasures { arm, volume })
    }

    /// Pickle support (e.g. for Dask workers): the constructor and its arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, pyo3::types::PyType>, (f64, f64, f64, f64, (f64, f64, f64))) {
        let r = slf.get().inner;
        let a = r.arm_angles();
        (slf.get_type(), (r.base_radius(), r.platform_radius(), r.upper_arm(), r.lower_arm(), (a[0], a[1], a[2])))
    }

    fn __repr__(&self) -> String {
        let a = self.inner.arm_angles();
        format!(
            "DeltaRobot(base_radius={}, platform_radius={}, upper_arm={}, lower_arm={}, arm_angles=({}, {}, {}))",
            self.inner.base_radius(),
            self.inner.platform_radius(),
            self.inner.upper_arm(),
            self.inner.lower_arm(),
            a[0],
            a[1],
            a[2]
        )
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDeltaRobot>()?;
    m.add_class::<SingularityMeasures>()?;
    Ok(())
}

/// A `DeltaRobot` argument named `what`.
pub(crate) fn robot_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<crate::robot::kinematics::DeltaRobot> {
    match obj.cast::<PyDeltaRobot>() {
        Ok(r) => Ok(r.get().inner),
        Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what} must be a deltaph.DeltaRobot, got {} {}",
            crate::py::convert::type_name(obj),
            obj.repr()?
        ))),
    }
}
