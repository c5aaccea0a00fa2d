//! Python bindings of the lumped dynamics (`rust/dynamics.rs`): `DeltaDynamics`, `Energy`,
//! `TorqueRows`. Points come in as (3,) or (N, 3) like the kinematics; batches run in Rust with the
//! GIL released.

use crate::py::convert::{batch, points, real, real_or, Points};
use crate::py::error::{err, invalid};
use crate::py::robot::kinematics::robot_arg;
use crate::robot::dynamics::{DeltaDynamics, CODOUREY_SPLIT, STANDARD_GRAVITY};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

/// Codourey's lumped rigid-body model of a Delta robot (SI units: kg, kg·m², m, m/s²).
///
/// arm_inertia: each upper arm's inertia about its motor axis, rotor and gearbox reflected to the
/// arm side included; arm_mass at arm_com from the axis (on the arm's line); elbow_mass at each
/// elbow; forearm_mass: one leg's forearm (both rods), the share forearm_split lumped at the elbow
/// and the rest at the platform; platform_mass and payload at the TCP; gravity along −z.
/// τ = I_b·θ̈ + ∂U_arms/∂θ + J_pᵀ·m·(p̈ − g) with I_b = arm_inertia + (elbow_mass +
/// split·forearm_mass)·r_f² and m = platform_mass + payload + 3·(1 − split)·forearm_mass.
///
/// Args:
///     arm_inertia: upper-arm inertia about the motor axis, rotor and gearbox included (kg·m²).
///     arm_mass: upper-arm mass (kg).
///     arm_com: the upper arm's centre of mass from the axis, on the arm (m).
///     elbow_mass: point mass at each elbow (kg).
///     forearm_mass: one leg's forearm, both rods (kg).
///     platform_mass: the platform (kg).
///     payload: the carried part (kg, default 0).
///     forearm_split: share of a forearm lumped at the elbow (default 2/3).
///     gravity: g (m/s², default 9.81), along −z.
///
/// Raises:
///     InvalidInputError: a negative or non-finite mass, inertia or length, a split outside [0, 1].
///
/// Examples:
///     >>> dyn = deltaph.DeltaDynamics(arm_inertia=0.02, arm_mass=0.3, arm_com=0.15, elbow_mass=0.05,
///     ...                             forearm_mass=0.1, platform_mass=0.2, payload=0.1)
///     >>> round(dyn.moving_mass, 4)
///     0.4
///     >>> tau = dyn.torques(deltaph.DeltaRobot.paper(), (0.0, 0.0, -0.78), (0, 0, 0), (0, 0, 0))
///     >>> tau.shape
///     (3,)
#[pyclass(name = "DeltaDynamics", module = "deltaph", frozen)]
#[derive(Clone)]
pub struct PyDeltaDynamics {
    pub inner: DeltaDynamics,
}

/// Kinetic and potential energy (J) of the lumped model: floats for one point, (N,) arrays for a
/// batch. Potential energy is zero with the arms horizontal and the platform in the base plane.
#[pyclass(name = "Energy", module = "deltaph", frozen, get_all)]
pub struct PyEnergy {
    /// Kinetic energy (J).
    kinetic: Py<PyAny>,
    /// Potential energy (J).
    potential: Py<PyAny>,
}

#[pymethods]
impl PyEnergy {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!("Energy(kinetic={}, potential={})", self.kinetic.bind(py), self.potential.bind(py))
    }
}

/// Torque rows at path nodes: τ = a·s̈ + b·ṡ² + c (N·m), each (3,) or (N, 3).
#[pyclass(name = "TorqueRows", module = "deltaph", frozen, get_all)]
pub struct PyTorqueRows {
    /// The coefficient of s̈ (N·m per m/s²).
    a: Py<PyAny>,
    /// The coefficient of ṡ² (N·m per m²/s²).
    b: Py<PyAny>,
    /// The constant (gravity) part (N·m).
    c: Py<PyAny>,
}

#[pymethods]
impl PyTorqueRows {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!("TorqueRows(a={}, b={}, c={})", self.a.bind(py), self.b.bind(py), self.c.bind(py))
    }
}

fn arr3<'py>(py: Python<'py>, v: &Vector3<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

const MIXED: &str = "the point arguments must all be single points (3,) or all batches (N, 3)";

#[pymethods]
impl PyDeltaDynamics {
    #[new]
    #[pyo3(signature = (arm_inertia, arm_mass, arm_com, elbow_mass, forearm_mass, platform_mass, payload=None, forearm_split=None, gravity=None))]
    #[pyo3(
        text_signature = "(arm_inertia, arm_mass, arm_com, elbow_mass, forearm_mass, platform_mass, payload=0.0, forearm_split=..., gravity=...)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm_inertia: &Bound<'_, PyAny>,
        arm_mass: &Bound<'_, PyAny>,
        arm_com: &Bound<'_, PyAny>,
        elbow_mass: &Bound<'_, PyAny>,
        forearm_mass: &Bound<'_, PyAny>,
        platform_mass: &Bound<'_, PyAny>,
        payload: Option<&Bound<'_, PyAny>>,
        forearm_split: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let inner = DeltaDynamics::new(
            real(arm_inertia, "arm_inertia")?,
            real(arm_mass, "arm_mass")?,
            real(arm_com, "arm_com")?,
            real(elbow_mass, "elbow_mass")?,
            real(forearm_mass, "forearm_mass")?,
            real(platform_mass, "platform_mass")?,
            real_or(payload, "payload", 0.0)?,
            real_or(forearm_split, "forearm_split", CODOUREY_SPLIT)?,
            real_or(gravity, "gravity", STANDARD_GRAVITY)?,
        )
        .map_err(err)?;
        Ok(PyDeltaDynamics { inner })
    }

    /// Upper-arm inertia about the motor axis, rotor and gearbox included (kg·m²).
    #[getter]
    fn arm_inertia(&self) -> f64 {
        self.inner.arm_inertia()
    }
    /// Upper-arm mass (kg).
    #[getter]
    fn arm_mass(&self) -> f64 {
        self.inner.arm_mass()
    }
    /// Distance of the upper arm's centre of mass from the motor axis, on the arm (m).
    #[getter]
    fn arm_com(&self) -> f64 {
        self.inner.arm_com()
    }
    /// Point mass at each elbow (kg).
    #[getter]
    fn elbow_mass(&self) -> f64 {
        self.inner.elbow_mass()
    }
    /// Mass of one leg's forearm, both rods (kg).
    #[getter]
    fn forearm_mass(&self) -> f64 {
        self.inner.forearm_mass()
    }
    /// Platform mass (kg).
    #[getter]
    fn platform_mass(&self) -> f64 {
        self.inner.platform_mass()
    }
    /// Carried payload at the TCP (kg).
    #[getter]
    fn payload(&self) -> f64 {
        self.inner.payload()
    }
    /// Share of a forearm lumped at the elbow (Codourey: 2/3).
    #[getter]
    fn forearm_split(&self) -> f64 {
        self.inner.forearm_split()
    }
    /// g (m/s²), along the base frame's −z.
    #[getter]
    fn gravity(&self) -> f64 {
        self.inner.gravity()
    }
    /// m = platform_mass + payload + 3·(1 − forearm_split)·forearm_mass (kg), the mass at the TCP.
    #[getter]
    fn moving_mass(&self) -> f64 {
        self.inner.moving_mass()
    }
    /// I_b = arm_inertia + (elbow_mass + forearm_split·forearm_mass)·upper_arm² (kg·m²) on `robot`.
    fn arm_lumped_inertia(&self, robot: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.inner.arm_lumped_inertia(&robot_arg(robot, "robot")?))
    }

    /// Pickle support (e.g. for Dask workers): the constructor and its arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, pyo3::types::PyType>, (f64, f64, f64, f64, f64, f64, f64, f64, f64)) {
        let d = &slf.get().inner;
        let args = (
            d.arm_inertia(),
            d.arm_mass(),
            d.arm_com(),
            d.elbow_mass(),
            d.forearm_mass(),
            d.platform_mass(),
            d.payload(),
            d.forearm_split(),
            d.gravity(),
        );
        (slf.get_type(), args)
    }

    /// The same robot carrying `payload` kg.
    fn with_payload(&self, payload: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(PyDeltaDynamics { inner: self.inner.with_payload(real(payload, "payload")?).map_err(err)? })
    }

    /// Motor torques (N·m) for platform position p, velocity v, acceleration a: each (3,) or (N, 3).
    ///
    /// Args:
    ///     robot: the `DeltaRobot` (its geometry: r_f, the Jacobian).
    ///     p: platform position (m). v: velocity (m/s). a: acceleration (m/s²); all (3,) or all (N, 3).
    ///
    /// Returns:
    ///     τ (N·m) about the motor axes, (3,) or (N, 3); positive turns an arm down.
    ///
    /// Raises:
    ///     UnreachableError: p outside the workspace.
    ///     SingularityError: p too close to a singularity.
    ///     InvalidInputError: NaN/inf, or single points mixed with batches.
    fn torques<'py>(
        &self,
        py: Python<'py>,
        robot: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (d, r) = (self.inner, robot_arg(robot, "robot")?);
        match (points(p, "p")?, points(v, "v")?, points(a, "a")?) {
            (Points::One(p), Points::One(v), Points::One(a)) => Ok(arr3(py, &d.torques(&r, &p, &v, &a).map_err(err)?).into_any()),
            (Points::Many(p), Points::Many(v), Points::Many(a)) => {
                let [out] = batch::<1, _>(py, &[p.view(), v.view(), a.view()], |x| Ok([d.torques(&r, &x[0], &x[1], &x[2])?]))?;
                Ok(out.into_any())
            }
            _ => Err(invalid(MIXED.to_string())),
        }
    }

    /// Kinetic and potential energy of the lumped model at position p and velocity v ((3,) or (N, 3)).
    ///
    /// Args:
    ///     robot: the `DeltaRobot`. p: platform position (m). v: platform velocity (m/s).
    ///
    /// Returns:
    ///     An `Energy` (J): `kinetic`, `potential` (floats, or (N,) arrays for a batch).
    ///
    /// Raises:
    ///     UnreachableError, SingularityError, InvalidInputError: as `torques`.
    fn energy<'py>(&self, py: Python<'py>, robot: &Bound<'py, PyAny>, p: &Bound<'py, PyAny>, v: &Bound<'py, PyAny>) -> PyResult<PyEnergy> {
        let (d, r) = (self.inner, robot_arg(robot, "robot")?);
        match (points(p, "p")?, points(v, "v")?) {
            (Points::One(p), Points::One(v)) => {
                let e = d.energy(&r, &p, &v).map_err(err)?;
                Ok(PyEnergy {
                    kinetic: e.kinetic.into_pyobject(py)?.into_any().unbind(),
                    potential: e.potential.into_pyobject(py)?.into_any().unbind(),
                })
            }
            (Points::Many(p), Points::Many(v)) => {
                let [out] = batch::<1, _>(py, &[p.view(), v.view()], |x| {
                    let e = d.energy(&r, &x[0], &x[1])?;
                    Ok([Vector3::new(e.kinetic, e.potential, 0.0)])
                })?;
                let view = out.readonly();
                let arr = view.as_array();
                let col = |k: usize| PyArray1::from_iter(py, arr.column(k).iter().copied()).into_any().unbind();
                Ok(PyEnergy { kinetic: col(0), potential: col(1) })
            }
            _ => Err(invalid(MIXED.to_string())),
        }
    }

    /// Torque rows at path nodes p with arc-length derivatives dp = p'(s), ddp = p''(s):
    /// τ = a·s̈ + b·ṡ² + c exactly. Each (3,) or (N, 3).
    ///
    /// Args:
    ///     robot: the `DeltaRobot`. p: path nodes (m). dp: p'(s) (unit tangents, dimensionless).
    ///     ddp: p''(s) (1/m).
    ///
    /// Returns:
    ///     `TorqueRows` with `a`, `b`, `c` (N·m per unit of s̈, of ṡ², and N·m).
    ///
    /// Raises:
    ///     UnreachableError, SingularityError, InvalidInputError: as `torques`.
    fn torque_rows<'py>(
        &self,
        py: Python<'py>,
        robot: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
        dp: &Bound<'py, PyAny>,
        ddp: &Bound<'py, PyAny>,
    ) -> PyResult<PyTorqueRows> {
        let (d, r) = (self.inner, robot_arg(robot, "robot")?);
        match (points(p, "p")?, points(dp, "dp")?, points(ddp, "ddp")?) {
            (Points::One(p), Points::One(dp), Points::One(ddp)) => {
                let t = d.torque_rows(&r, &p, &dp, &ddp).map_err(err)?;
                Ok(PyTorqueRows {
                    a: arr3(py, &t.a).into_any().unbind(),
                    b: arr3(py, &t.b).into_any().unbind(),
                    c: arr3(py, &t.c).into_any().unbind(),
                })
            }
            (Points::Many(p), Points::Many(dp), Points::Many(ddp)) => {
                let [a, b, c] = batch::<3, _>(py, &[p.view(), dp.view(), ddp.view()], |x| {
                    let t = d.torque_rows(&r, &x[0], &x[1], &x[2])?;
                    Ok([t.a, t.b, t.c])
                })?;
                Ok(PyTorqueRows { a: a.into_any().unbind(), b: b.into_any().unbind(), c: c.into_any().unbind() })
            }
            _ => Err(invalid(MIXED.to_string())),
        }
    }

    fn __repr__(&self) -> String {
        let d = &self.inner;
        format!(
            "DeltaDynamics(arm_inertia={}, arm_mass={}, arm_com={}, elbow_mass={}, forearm_mass={}, platform_mass={}, payload={}, forearm_split={}, gravity={})",
            d.arm_inertia(),
            d.arm_mass(),
            d.arm_com(),
            d.elbow_mass(),
            d.forearm_mass(),
            d.platform_mass(),
            d.payload(),
            d.forearm_split(),
            d.gravity()
        )
    }
}

/// Adds the dynamics classes to the extension module.
/// An optional `DeltaDynamics` argument named `what` (None: no dynamics).
pub(crate) fn dynamics_arg(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<DeltaDynamics>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) => match o.cast::<PyDeltaDynamics>() {
            Ok(d) => Ok(Some(d.get().inner)),
            Err(_) => {
                Err(pyo3::exceptions::PyTypeError::new_err(format!("{what} must be a deltaph.DeltaDynamics or None, got {}", o.repr()?)))
            }
        },
    }
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDeltaDynamics>()?;
    m.add_class::<PyEnergy>()?;
    m.add_class::<PyTorqueRows>()?;
    Ok(())
}
