//! `JointLimits` and `Margin`: the Python face of [`crate::limits`], where the usage rule lives.

use super::convert::real;
use super::error::{err, invalid};
use crate::limits::{JointLimits, Margin, Quantity, Range};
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

/// A string or a bool where a limit goes: a `TypeError` naming it.
fn wrong_type(x: &Bound<'_, PyAny>, what: &str) -> PyResult<()> {
    if x.is_instance_of::<PyBool>() || x.is_instance_of::<pyo3::types::PyString>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what} must be a number, a (lo, hi) pair or three of either, got {}",
            super::convert::short_repr(x)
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
        let args: Vec<Option<Bound<'py, PyTuple>>> = Quantity::ALL.iter().map(|q| pairs(py, l.get(*q))).collect::<PyResult<_>>()?;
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

/// How much of one limit a motion uses, and where: `used = (value − mid)/(limit − mid)` (for
/// symmetric limits `|value|/limit`); ≤ 1 is within the limit. `joint` counts from 1 (the paper's
/// arm i); `side` is "max" (the upper limit) or "min" (the lower one).
#[pyclass(name = "Margin", module = "deltaph", frozen, get_all, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMargin {
    /// "position", "velocity", "acceleration", "jerk" or "torque".
    pub quantity: &'static str,
    /// 1, 2 or 3.
    pub joint: usize,
    /// "max" or "min".
    pub side: &'static str,
    /// The extreme value on that side.
    pub value: f64,
    /// The limit on that side.
    pub limit: f64,
    /// The fraction of the limit used.
    pub used: f64,
    /// When the extreme occurs (s).
    pub time: f64,
    /// The phase (piece) that holds that time, e.g. "2 B-C".
    pub phase: String,
}

impl PyMargin {
    pub(crate) fn new(m: &Margin, phase: &str) -> PyMargin {
        PyMargin {
            quantity: m.quantity.name(),
            joint: m.joint,
            side: if m.upper { "max" } else { "min" },
            value: m.value,
            limit: m.limit,
            used: m.used,
            time: m.time,
            phase: phase.to_string(),
        }
    }
}

#[pymethods]
impl PyMargin {
    /// The unit of the quantity.
    #[getter]
    fn unit(&self) -> &'static str {
        Quantity::from_name(self.quantity).map(|q| q.unit()).unwrap_or("")
    }
    /// True when the value is within the limit (used ≤ 1 + 1e-9).
    #[getter]
    fn ok(&self) -> bool {
        self.used <= 1.0 + 1e-9
    }
    /// One sentence: which joint, what value, when, against which limit, how much used.
    fn describe(&self) -> String {
        let u = self.unit();
        let word = if self.side == "max" { "peak" } else { "minimum" };
        format!(
            "joint {} {} {word} {} {u} at t = {:.4} s (phase {}) against the limit {} {u} ({:.1}% used)",
            self.joint,
            self.quantity,
            sig(self.value, 4),
            self.time,
            self.phase,
            sig(self.limit, 6),
            100.0 * self.used
        )
    }
    /// The record as a dict of plain values (for JSON).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("quantity", self.quantity)?;
        d.set_item("joint", self.joint)?;
        d.set_item("side", self.side)?;
        d.set_item("value", self.value)?;
        d.set_item("limit", self.limit)?;
        d.set_item("used", self.used)?;
        d.set_item("time", self.time)?;
        d.set_item("phase", &self.phase)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Margin(quantity={:?}, joint={}, side={:?}, value={}, limit={}, used={}, time={}, phase={:?})",
            self.quantity, self.joint, self.side, self.value, self.limit, self.used, self.time, self.phase
        )
    }
}

/// `x` to `digits` significant digits, trailing zeros dropped (as Python's `%g`).
fn sig(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exp = x.abs().log10().floor() as i32;
    if exp < -4 || exp >= digits {
        return format!("{:.*e}", (digits - 1) as usize, x);
    }
    let s = format!("{:.*}", (digits - 1 - exp).max(0) as usize, x);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointLimits>()?;
    m.add_class::<PyMargin>()?;
    Ok(())
}
