//! `JointLimits`, `CartesianLimits` and `Margin`: the Python face of [`crate::limits`], where the
//! usage rule lives, and [`limits_args`], the one conversion of a call's limit arguments.

use crate::limits::{CartesianLimits, JointLimits, Limits, Margin, Quantity, Range};
use crate::py::convert::real;
use crate::py::error::{err, invalid};
use crate::py::robot::dynamics::dynamics_arg;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyTuple};

/// Joint limits. Each of position (rad), velocity (rad/s), acceleration (rad/s²), and the optional
/// jerk (rad/s³) and torque (N·m) is a symmetric number `x` (meaning `(-x, x)`), a `(lo, hi)` pair, or
/// a sequence of three of either (per joint). Stored as three `(lo, hi)` pairs per quantity.
///
/// Args:
///     position: joint angle limit (rad).
///     velocity: joint rate limit (rad/s).
///     acceleration: joint acceleration limit (rad/s²).
///     jerk: joint jerk limit (rad/s³), optional.
///     torque: motor torque limit at the arm (N·m), optional; needs a `DeltaDynamics` where it is used.
///
/// Raises:
///     InvalidInputError: a non-finite or non-positive symmetric limit, lo ≥ hi, a wrong count.
///     TypeError: a string or bool where a number goes.
///
/// Examples:
///     >>> lim = deltaph.JointLimits(position=0.6, velocity=4.0, acceleration=70.0)
///     >>> lim.velocity[0]
///     (-4.0, 4.0)
///     >>> deltaph.JointLimits(position=(-0.5, 1.4), velocity=[4.0, 4.0, 5.0], acceleration=70.0).quantities
///     ['position', 'velocity', 'acceleration']
#[pyclass(name = "JointLimits", module = "deltaph", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyJointLimits {
    pub inner: JointLimits,
}

fn is_number(x: &Bound<'_, PyAny>) -> bool {
    (x.is_instance_of::<PyFloat>() || x.is_instance_of::<PyInt>()) && !x.is_instance_of::<PyBool>()
}

/// A `JointLimits` argument named `what`.
pub(crate) fn limits_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<JointLimits> {
    match obj.cast::<PyJointLimits>() {
        Ok(l) => Ok(l.get().inner),
        Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what} must be a deltaph.JointLimits, e.g. JointLimits(position=0.6, velocity=4.0, acceleration=70.0); got {}",
            obj.repr()?
        ))),
    }
}

/// A `CartesianLimits` argument named `what` (None: no TCP limit).
pub(crate) fn tcp_arg(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<CartesianLimits> {
    match obj {
        None => Ok(CartesianLimits::default()),
        Some(o) if o.is_none() => Ok(CartesianLimits::default()),
        Some(o) => match o.cast::<PyCartesianLimits>() {
            Ok(l) => Ok(l.get().inner),
            Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "{what} must be a deltaph.CartesianLimits or None, e.g. CartesianLimits(speed=0.5); got {}",
                o.repr()?
            ))),
        },
    }
}

/// The limits of a call: `limits` (a `JointLimits`), `tcp` (a `CartesianLimits` or None) and
/// `dynamics` (a `DeltaDynamics` or None; required by a torque limit).
pub(crate) fn limits_args(
    limits: &Bound<'_, PyAny>,
    tcp: Option<&Bound<'_, PyAny>>,
    dynamics: Option<&Bound<'_, PyAny>>,
) -> PyResult<Limits> {
    Limits::new(limits_arg(limits, "limits")?, tcp_arg(tcp, "tcp")?, dynamics_arg(dynamics, "dynamics")?).map_err(err)
}

/// Limits on the TCP (the platform centre) for the time-optimal planner and every limit check:
/// `speed` (m/s), `acceleration` (m/s²; a suction cup's hold is an acceleration limit) and `jerk`
/// (m/s³), each a bound on the norm, or None for no limit.
///
/// Raises:
///     InvalidInputError: a value that is not a finite number > 0.
///     TypeError: a string or bool where a number goes.
///
/// Examples:
///     >>> deltaph.CartesianLimits(speed=3.0, acceleration=50.0).jerk is None
///     True
#[pyclass(name = "CartesianLimits", module = "deltaph", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyCartesianLimits {
    pub inner: CartesianLimits,
}

#[pymethods]
impl PyCartesianLimits {
    #[new]
    #[pyo3(signature = (*, speed=None, acceleration=None, jerk=None))]
    fn new(speed: Option<&Bound<'_, PyAny>>, acceleration: Option<&Bound<'_, PyAny>>, jerk: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let opt = crate::py::convert::real_opt;
        let inner = CartesianLimits::new(opt(speed, "speed")?, opt(acceleration, "acceleration")?, opt(jerk, "jerk")?).map_err(err)?;
        Ok(PyCartesianLimits { inner })
    }
    /// Bound on the TCP speed |ṗ| (m/s), or None.
    #[getter]
    fn speed(&self) -> Option<f64> {
        self.inner.speed
    }
    /// Bound on the TCP acceleration |p̈| (m/s²), or None.
    #[getter]
    fn acceleration(&self) -> Option<f64> {
        self.inner.acceleration
    }
    /// Bound on the TCP jerk |p⃛| (m/s³), or None.
    #[getter]
    fn jerk(&self) -> Option<f64> {
        self.inner.jerk
    }
    /// Pickle support (e.g. for Dask workers): a rebuilder and the three bounds.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Option<f64>, Option<f64>, Option<f64>))> {
        let l = slf.get().inner;
        Ok((slf.py().import("deltaph._core")?.getattr("_cartesian_limits")?, (l.speed, l.acceleration, l.jerk)))
    }
    fn __repr__(&self) -> String {
        let f = |x: Option<f64>| x.map_or("None".to_string(), |v| v.to_string());
        format!("CartesianLimits(speed={}, acceleration={}, jerk={})", f(self.inner.speed), f(self.inner.acceleration), f(self.inner.jerk))
    }
}

/// A string or a bool where a limit goes: a `TypeError` naming it.
fn wrong_type(x: &Bound<'_, PyAny>, what: &str) -> PyResult<()> {
    if x.is_instance_of::<PyBool>() || x.is_instance_of::<pyo3::types::PyString>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what} must be a number, a (lo, hi) pair or three of either, got {}",
            crate::py::convert::short_repr(x)
        )));
    }
    Ok(())
}

/// One quantity's spec → three ranges.
fn ranges(q: Quantity, spec: &Bound<'_, PyAny>) -> PyResult<[Range; 3]> {
    let name = q.name();
    wrong_type(spec, name)?;
    let one = |x: &Bound<'_, PyAny>, what: &str| -> PyResult<Range> {
        wrong_type(x, what)?;
        if is_number(x) {
            return Range::symmetric(what, real(x, what)?).map_err(err);
        }
        let items: Vec<Bound<'_, PyAny>> = x
            .try_iter()
            .map_err(|_| {
                invalid(format!(
                    "{what}: expected a number or a (lo, hi) pair, got {}",
                    x.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })?
            .collect::<PyResult<_>>()?;
        if items.len() != 2 {
            return Err(invalid(format!("{what}: expected a number or a (lo, hi) pair, got {} values", items.len())));
        }
        Range::new(what, real(&items[0], &format!("{what} lo"))?, real(&items[1], &format!("{what} hi"))?).map_err(err)
    };
    if is_number(spec) {
        return Ok([one(spec, name)?; 3]);
    }
    let items: Vec<Bound<'_, PyAny>> = spec
        .try_iter()
        .map_err(|_| {
            invalid(format!(
                "{name}: expected a number, a (lo, hi) pair or three of either, got {}",
                spec.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?
        .collect::<PyResult<_>>()?;
    match items.len() {
        2 if items.iter().all(is_number) => Ok([one(spec, name)?; 3]),
        3 => Ok([one(&items[0], &format!("{name}[0]"))?, one(&items[1], &format!("{name}[1]"))?, one(&items[2], &format!("{name}[2]"))?]),
        n => Err(invalid(format!("{name}: expected a number, a (lo, hi) pair or three of either, got a sequence of {n}"))),
    }
}

fn pairs<'py>(py: Python<'py>, r: Option<&[Range; 3]>) -> PyResult<Option<Bound<'py, PyTuple>>> {
    r.map(|r| PyTuple::new(py, r.iter().map(|x| (x.lo, x.hi)))).transpose()
}

#[pymethods]
impl PyJointLimits {
    #[new]
    #[pyo3(signature = (position, velocity, acceleration, jerk=None, torque=None))]
    fn new(
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        acceleration: &Bound<'_, PyAny>,
        jerk: Option<&Bound<'_, PyAny>>,
        torque: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut inner = JointLimits::new(
            ranges(Quantity::Position, position)?,
            ranges(Quantity::Velocity, velocity)?,
            ranges(Quantity::Acceleration, acceleration)?,
        )
        .map_err(err)?;
        for (q, spec) in [(Quantity::Jerk, jerk), (Quantity::Torque, torque)] {
            if let Some(s) = spec.filter(|s| !s.is_none()) {
                inner.set(q, Some(ranges(q, s)?)).map_err(err)?;
            }
        }
        Ok(PyJointLimits { inner })
    }
    /// A copy with some limits changed, as `dataclasses.replace`: each keyword (`position`,
    /// `velocity`, `acceleration`, `jerk`, `torque`) takes what the constructor takes; `jerk=None`
    /// or `torque=None` removes that limit. E.g. `limits.replace(jerk=8000.0)` to try a jerk limit,
    /// `limits.replace(torque=(-20.0, 35.0))` for a motor.
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, pyo3::types::PyDict>>) -> PyResult<Self> {
        let mut inner = self.inner;
        if let Some(kw) = changes {
            for (key, value) in kw.iter() {
                let name: String = key.extract()?;
                let q = Quantity::from_name(&name).ok_or_else(|| {
                    pyo3::exceptions::PyTypeError::new_err(format!(
                        "JointLimits.replace() got an unexpected keyword argument '{name}'; the limits are position, velocity, acceleration, jerk, torque"
                    ))
                })?;
                let r = if value.is_none() { None } else { Some(ranges(q, &value)?) };
                inner.set(q, r).map_err(err)?;
            }
        }
        Ok(PyJointLimits { inner })
    }
    /// Joint angle limits: three (lo, hi) pairs (rad).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        pairs(py, self.inner.get(Quantity::Position))
    }
    /// Joint rate limits: three (lo, hi) pairs (rad/s).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        pairs(py, self.inner.get(Quantity::Velocity))
    }
    /// Joint acceleration limits: three (lo, hi) pairs (rad/s²).
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        pairs(py, self.inner.get(Quantity::Acceleration))
    }
    /// Joint jerk limits: three (lo, hi) pairs (rad/s³), or None.
    #[getter]
    fn jerk<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        pairs(py, self.inner.get(Quantity::Jerk))
    }
    /// Motor torque limits: three (lo, hi) pairs (N·m), or None.
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        pairs(py, self.inner.get(Quantity::Torque))
    }
    /// (lo, hi): two arrays of shape (Q, 3) indexed [quantity, joint] over the limited quantities
    /// in the order of `quantities`.
    #[allow(clippy::type_complexity)]
    fn bounds<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, numpy::PyArray2<f64>>, Bound<'py, numpy::PyArray2<f64>>)> {
        let side = |f: &dyn Fn(&Range) -> f64| -> Vec<Vec<f64>> {
            self.inner.quantities().filter_map(|q| self.inner.get(q)).map(|r| r.iter().map(f).collect()).collect()
        };
        Ok((numpy::PyArray2::from_vec2(py, &side(&|r| r.lo))?, numpy::PyArray2::from_vec2(py, &side(&|r| r.hi))?))
    }
    /// The names of the limited quantities, in order.
    #[getter]
    fn quantities(&self) -> Vec<&'static str> {
        self.inner.quantities().map(|q| q.name()).collect()
    }
    /// Pickle support (e.g. for Dask workers): the constructor and its arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, pyo3::types::PyType>, Bound<'py, PyTuple>)> {
        let (py, l) = (slf.py(), &slf.get().inner);
        let args: Vec<Option<Bound<'py, PyTuple>>> = Quantity::JOINT.iter().map(|q| pairs(py, l.get(*q))).collect::<PyResult<_>>()?;
        Ok((slf.get_type(), PyTuple::new(py, args)?))
    }
    fn __repr__(&self) -> String {
        let mut parts = Vec::new();
        for q in self.inner.quantities() {
            let r = self.inner.get(q).copied().unwrap_or([Range { lo: 0.0, hi: 0.0 }; 3]);
            let s: Vec<String> = r.iter().map(|x| format!("({}, {})", x.lo, x.hi)).collect();
            parts.push(format!("{}=({})", q.name(), s.join(", ")));
        }
        format!("JointLimits({})", parts.join(", "))
    }
}

/// How much of one limit a motion uses, and where. `used` is the fraction of the limit on the
/// value's side, measured from zero (from the middle of a range that does not hold zero), never
/// negative; ≤ 1 is within the limit, and a motion slowed uniformly by `used^(1/order)` meets it.
/// `joint` counts from 1 (the paper's arm i) and is None for a TCP limit; `side` is "max" (the
/// upper limit) or "min" (the lower one).
#[pyclass(name = "Margin", module = "deltaph", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMargin {
    inner: Margin,
    phase: String,
}

impl PyMargin {
    pub(crate) fn new(m: &Margin, phase: &str) -> PyMargin {
        PyMargin { inner: *m, phase: phase.to_string() }
    }
    /// The fraction used (for sorting).
    pub(crate) fn used_value(&self) -> f64 {
        self.inner.used
    }
}

#[pymethods]
impl PyMargin {
    /// "position", "velocity", "acceleration", "jerk", "torque", "tcp_speed", "tcp_acceleration"
    /// or "tcp_jerk".
    #[getter]
    fn quantity(&self) -> &'static str {
        self.inner.quantity.name()
    }
    /// The joint, 1, 2 or 3; None for a TCP limit.
    #[getter]
    fn joint(&self) -> Option<usize> {
        self.inner.quantity.is_joint().then_some(self.inner.joint)
    }
    /// "max" (the upper limit) or "min" (the lower one).
    #[getter]
    fn side(&self) -> &'static str {
        if self.inner.upper {
            "max"
        } else {
            "min"
        }
    }
    /// The extreme value on that side.
    #[getter]
    fn value(&self) -> f64 {
        self.inner.value
    }
    /// The limit on that side.
    #[getter]
    fn limit(&self) -> f64 {
        self.inner.limit
    }
    /// The fraction of the limit used.
    #[getter]
    fn used(&self) -> f64 {
        self.inner.used
    }
    /// When the extreme occurs (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }
    /// The phase (piece) that holds that time, e.g. "2 B-C".
    #[getter]
    fn phase(&self) -> &str {
        &self.phase
    }
    /// Arc length along the move's path where it occurs (m; NaN where the motion does not say).
    #[getter]
    fn s(&self) -> f64 {
        self.inner.s
    }
    /// The path segment that holds it, e.g. "B-C".
    #[getter]
    fn segment(&self) -> &'static str {
        self.inner.segment
    }
    /// The unit of the quantity.
    #[getter]
    fn unit(&self) -> &'static str {
        self.inner.quantity.unit()
    }
    /// True when the value is within the limit, as every check of deltaph asks (used ≤ 1 + 1e-6,
    /// the accuracy of the exact extremes).
    #[getter]
    fn ok(&self) -> bool {
        self.inner.ok()
    }
    /// One sentence: which limit, what value, when and where, against which limit, how much used.
    fn describe(&self) -> String {
        let base = self.inner.describe();
        // The phase name is the binding's (the core knows segments, not the motion's piece names);
        // it says more than the segment where it differs (a paper phase, a move of a cycle).
        match base.split_once(" against") {
            Some((head, tail)) if !self.phase.is_empty() && self.phase != self.inner.segment => {
                format!("{head} (phase {}) against{tail}", self.phase)
            }
            _ => base,
        }
    }
    /// The record as a dict of plain values (for JSON).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("quantity", self.quantity())?;
        d.set_item("joint", self.joint())?;
        d.set_item("side", self.side())?;
        d.set_item("value", self.inner.value)?;
        d.set_item("limit", self.inner.limit)?;
        d.set_item("used", self.inner.used)?;
        d.set_item("time", self.inner.time)?;
        d.set_item("phase", &self.phase)?;
        d.set_item("s", self.inner.s.is_finite().then_some(self.inner.s))?;
        d.set_item("segment", self.inner.segment)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Margin(quantity={:?}, joint={}, side={:?}, value={}, limit={}, used={}, time={}, phase={:?}, segment={:?})",
            self.quantity(),
            self.joint().map_or("None".to_string(), |j| j.to_string()),
            self.side(),
            self.inner.value,
            self.inner.limit,
            self.inner.used,
            self.inner.time,
            self.phase,
            self.inner.segment
        )
    }
}

/// Rebuilds a `CartesianLimits` (pickle).
#[pyfunction]
#[pyo3(signature = (speed, acceleration, jerk))]
fn _cartesian_limits(speed: Option<f64>, acceleration: Option<f64>, jerk: Option<f64>) -> PyResult<PyCartesianLimits> {
    Ok(PyCartesianLimits { inner: CartesianLimits::new(speed, acceleration, jerk).map_err(err)? })
}

/// Margin records of every limit, in the core's order (quantity, joint, max before min).
pub(crate) fn margin_list<M: crate::motion::Motion + ?Sized>(motion: &M, ms: &[crate::limits::Margin]) -> Vec<PyMargin> {
    ms.iter().map(|m| PyMargin::new(m, motion.piece_name(motion.piece_index(m.time)))).collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointLimits>()?;
    m.add_class::<PyCartesianLimits>()?;
    m.add_class::<PyMargin>()?;
    m.add_function(wrap_pyfunction!(_cartesian_limits, m)?)?;
    m.add("LIMIT_TOL", crate::limits::LIMIT_TOL)?;
    Ok(())
}
