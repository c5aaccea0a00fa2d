//! Input conversion and the batch helpers.
//!
//! Points come in as one point (shape (3,)) or a batch (shape (N, 3)); numpy float64 arrays are read
//! in place (any strides), other sequences are converted. Scalars are real numbers: a bool, a
//! string or an array where one number is expected is refused with a `TypeError` that names the
//! argument and what it accepts. Batches loop in Rust with the GIL released, split over every core
//! by rayon, and write straight into numpy arrays whose size is checked before they are made.

use crate::py::error::{err, invalid, ResourceError};
use nalgebra::Vector3;
use numpy::ndarray::{Array, Array1, Array2, ArrayView, ArrayView2, ArrayViewMut2, Axis, Dimension, Ix1, Ix2};
use numpy::{PyArray2, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};

pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "an unknown type".into())
}

/// `repr(obj)` for a message, shortened: a huge int or a long list is not pasted whole (and an int
/// of more than 4300 digits has no repr at all).
pub(crate) fn short_repr(obj: &Bound<'_, PyAny>) -> String {
    const MAX: usize = 60;
    match obj.repr() {
        Ok(r) => {
            let r = r.to_string();
            if r.chars().count() <= MAX {
                r
            } else {
                let head: String = r.chars().take(MAX - 20).collect();
                format!("{head}… ({} characters)", r.chars().count())
            }
        }
        Err(_) => {
            let bits = obj.call_method0("bit_length").and_then(|b| b.extract::<u64>()).ok();
            match bits {
                Some(b) => format!("an int of about 10^{:.0}", b as f64 * std::f64::consts::LOG10_2),
                None => format!("a {}", type_name(obj)),
            }
        }
    }
}

/// Whether `obj` is a bool: Python's `bool` or numpy's `bool_`.
fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyBool>() || (is_numpy(obj) && matches!(type_name(obj).as_str(), "bool" | "bool_"))
}

/// Whether `obj`'s type comes from numpy.
fn is_numpy(obj: &Bound<'_, PyAny>) -> bool {
    obj.get_type().module().map(|m| m == "numpy").unwrap_or(false)
}

/// "`what` must be" (or "expected" when `what` is empty), the head of an argument's message.
fn must(what: &str) -> String {
    if what.is_empty() {
        "expected".to_string()
    } else {
        format!("{what} must be")
    }
}

/// The one rule for a real-number argument: a Python int or float (or a numpy scalar), never a
/// bool, a string or an array; `what` names it in the error (empty: "expected ...").
pub(crate) fn real(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    let name = what;
    let what = must(what);
    if is_bool(obj) {
        return Err(PyTypeError::new_err(format!("{what} a real number (int or float), got the bool {obj}")));
    }
    // An int too large for a float64 (10**400) is a bad value, not an OverflowError.
    let too_large = |_| {
        let label = if name.is_empty() { "the value".to_string() } else { name.to_string() };
        invalid(format!("{label} = {} is out of the range of a float64 (|x| < 1.8e308); give a finite number", short_repr(obj)))
    };
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return obj.extract::<f64>().map_err(too_large);
    }
    let is_numpy_scalar = is_numpy(obj) && obj.cast::<PyUntypedArray>().is_err();
    if is_numpy_scalar && obj.hasattr("__float__")? {
        return obj.extract::<f64>().map_err(too_large);
    }
    let hint = if obj.cast::<PyUntypedArray>().is_ok() || obj.hasattr("__len__").unwrap_or(false) && !obj.is_instance_of::<PyString>() {
        " (one number, not a sequence or array)"
    } else {
        ""
    };
    Err(PyTypeError::new_err(format!("{what} a real number (int or float){hint}, got {} {}", type_name(obj), obj.repr()?)))
}

/// An optional real argument named `what`: `default` when absent or None.
pub(crate) fn real_or(obj: Option<&Bound<'_, PyAny>>, what: &str, default: f64) -> PyResult<f64> {
    match obj {
        Some(o) if !o.is_none() => real(o, what),
        _ => Ok(default),
    }
}

/// An optional real argument named `what`: None when absent or None.
pub(crate) fn real_opt(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<f64>> {
    match obj {
        Some(o) if !o.is_none() => real(o, what).map(Some),
        _ => Ok(None),
    }
}

/// An integer argument named `what` in `[lo, hi]`: a Python int or a numpy integer, never a bool, a
/// float or a string (`TypeError`); out of the range (10**400 included) is an `InvalidInputError`
/// that gives the range.
pub(crate) fn integer(obj: &Bound<'_, PyAny>, what: &str, lo: i64, hi: i64) -> PyResult<i64> {
    let is_int = obj.is_instance_of::<PyInt>() || (is_numpy(obj) && obj.cast::<PyUntypedArray>().is_err() && obj.hasattr("__index__")?);
    if is_bool(obj) || !is_int {
        return Err(PyTypeError::new_err(format!("{} an integer, got {} {}", must(what), type_name(obj), short_repr(obj))));
    }
    let v = obj.call_method0("__index__")?;
    match v.extract::<i64>() {
        Ok(x) if (lo..=hi).contains(&x) => Ok(x),
        _ => Err(invalid(format!("{} an integer in [{lo}, {hi}], got {}", must(what), short_repr(obj)))),
    }
}

/// A flag argument named `what`: `True` or `False` (Python's bool or numpy's), never a string, a
/// number or None (`TypeError`: `"no"` would be true).
pub(crate) fn flag(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<bool> {
    if is_bool(obj) {
        return obj.is_truthy();
    }
    Err(PyTypeError::new_err(format!("{} True or False (a bool), got {} {}", must(what), type_name(obj), short_repr(obj))))
}

/// An optional flag argument named `what`: `default` when absent.
pub(crate) fn flag_or(obj: Option<&Bound<'_, PyAny>>, what: &str, default: bool) -> PyResult<bool> {
    match obj {
        Some(o) => flag(o, what),
        None => Ok(default),
    }
}

/// A string argument named `what` (`TypeError` otherwise).
pub(crate) fn string(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<String> {
    match obj.cast::<PyString>() {
        Ok(s) => Ok(s.to_str()?.to_string()),
        Err(_) => Err(PyTypeError::new_err(format!("{} a string, got {} {}", must(what), type_name(obj), short_repr(obj)))),
    }
}

/// Three real numbers: a sequence of three (e.g. a point in metres) or a float64 array of shape (3,).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Triple(pub [f64; 3]);

/// The one rule for a triple: `what` names it.
/// An empty `what` gives a message for PyO3 to prefix with the argument's name.
/// A sequence of the wrong length is a bad value (`InvalidInputError` naming the expected length);
/// a string or a non-sequence is a wrong type (`TypeError`).
pub(crate) fn triple(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 3]> {
    let head = must(what);
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("{head} three real numbers, got a string")));
    }
    let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
        Ok(it) => it.take(4).collect::<PyResult<_>>()?,
        Err(_) => return Err(PyTypeError::new_err(format!("{head} three real numbers, got {} {}", type_name(obj), short_repr(obj)))),
    };
    if items.len() != 3 {
        let got = if items.len() > 3 { "more than 3".to_string() } else { items.len().to_string() };
        return Err(invalid(format!("{head} three real numbers, got {got}: {}", short_repr(obj))));
    }
    let mut out = [0.0; 3];
    for (i, x) in items.iter().enumerate() {
        let name = if what.is_empty() { format!("element {i}") } else { format!("{what}[{i}]") };
        out[i] = real(x, &name)?;
    }
    Ok(out)
}

impl<'a, 'py> FromPyObject<'a, 'py> for Triple {
    type Error = PyErr;
    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        triple(&obj, "").map(Triple)
    }
}

/// Float input of dimension `D`: a borrowed numpy array (read in place, any strides) or an owned
/// copy of another sequence.
pub(crate) enum Floats<'py, D: Dimension> {
    Numpy(PyReadonlyArray<'py, f64, D>),
    Owned(Array<f64, D>),
}

impl<D: Dimension> Floats<'_, D> {
    pub(crate) fn view(&self) -> ArrayView<'_, f64, D> {
        match self {
            Floats::Numpy(a) => a.as_array(),
            Floats::Owned(a) => a.view(),
        }
    }
}

/// One point or a batch, as given.
pub(crate) enum Points<'py> {
    One(Vector3<f64>),
    Many(Floats<'py, Ix2>),
}

fn dtype_check(arr: &Bound<'_, PyUntypedArray>, what: &str) -> PyResult<()> {
    let py = arr.py();
    if arr.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) {
        Ok(())
    } else {
        Err(invalid(format!(
            "{what} must have dtype float64, got {}; convert with numpy.asarray({what}, dtype=numpy.float64)",
            arr.dtype()
        )))
    }
}

/// One point (3,) or a batch (N, 3) named `what`.
pub(crate) fn points<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Points<'py>> {
    if let Ok(arr) = obj.cast::<PyUntypedArray>() {
        dtype_check(arr, what)?;
        let shape = arr.shape().to_vec();
        return match shape.as_slice() {
            [3] => {
                let a: PyReadonlyArray1<f64> = obj.extract()?;
                let v = a.as_array();
                Ok(Points::One(Vector3::new(v[0], v[1], v[2])))
            }
            [_, 3] => Ok(Points::Many(Floats::Numpy(obj.extract()?))),
            _ => Err(invalid(format!("{what} must have shape (3,) or (N, 3), got {shape:?}"))),
        };
    }
    if let Ok(p) = triple(obj, what) {
        return Ok(Points::One(Vector3::from(p)));
    }
    if let Ok(rows) = obj.extract::<Vec<Triple>>() {
        let mut a = Array2::zeros((rows.len(), 3));
        for (mut dst, src) in a.axis_iter_mut(Axis(0)).zip(rows.iter()) {
            dst.assign(&numpy::ndarray::arr1(&src.0));
        }
        return Ok(Points::Many(Floats::Owned(a)));
    }
    Err(invalid(format!(
        "{what} must be a float64 array of shape (3,) or (N, 3), or a sequence of three real numbers; got {}",
        type_name(obj)
    )))
}

/// A one-dimensional float sequence named `what` (times, p1 values).
pub(crate) fn float_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Floats<'py, Ix1>> {
    if let Ok(arr) = obj.cast::<PyUntypedArray>() {
        dtype_check(arr, what)?;
        if arr.ndim() != 1 {
            return Err(invalid(format!("{what} must be one-dimensional, got shape {:?}", arr.shape())));
        }
        return Ok(Floats::Numpy(obj.extract()?));
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| {
            invalid(format!("{what} must be a float64 array of shape (N,) or a sequence of real numbers, got {}", type_name(obj)))
        })?
        .collect::<PyResult<_>>()?;
    let v = items.iter().enumerate().map(|(i, x)| real(x, &format!("{what}[{i}]"))).collect::<PyResult<Vec<f64>>>()?;
    Ok(Floats::Owned(Array1::from(v)))
}

/// `[x, y, z]` of a vector.
pub(crate) fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Writes `v` into row `k` of `out`.
pub(crate) fn write_row(out: &mut ArrayViewMut2<'_, f64>, k: usize, v: &Vector3<f64>) {
    out[[k, 0]] = v.x;
    out[[k, 1]] = v.y;
    out[[k, 2]] = v.z;
}

/// Batches below this many rows per thread run on one thread (a parallel split costs ~30 µs).
const ROWS_PER_THREAD: usize = 20_000;

/// The first number of the line of `/proc/<file>` that starts with `key`.
fn proc_field(file: &str, key: &str) -> Option<f64> {
    let info = std::fs::read_to_string(file).ok()?;
    let line = info.lines().find(|l| l.starts_with(key))?;
    line[key.len()..].split_whitespace().next()?.parse().ok()
}

/// Bytes of memory this process can still get, if the system says: the memory available
/// (`MemAvailable`), and under an address-space limit (`ulimit -v`, `RLIMIT_AS`) what is left of it.
pub(crate) fn available_bytes() -> Option<f64> {
    let mem = proc_field("/proc/meminfo", "MemAvailable:").map(|kb| kb * 1024.0);
    let headroom = proc_field("/proc/self/limits", "Max address space")
        .zip(proc_field("/proc/self/status", "VmSize:"))
        .map(|(limit, used_kb)| (limit - used_kb * 1024.0).max(0.0));
    match (mem, headroom) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Requests up to this many bytes (64 MiB) are not checked against the memory available.
const CHECK_ABOVE_BYTES: f64 = 64.0 * 1024.0 * 1024.0;

/// Refuses a request of `bytes` bytes (described by `what`, e.g. "plan_batch: 50000000 tasks")
/// that cannot fit in the memory available, before anything is allocated; `fix` says what to do.
pub(crate) fn check_bytes(bytes: f64, what: impl FnOnce() -> String, fix: &str) -> PyResult<()> {
    // Reading /proc costs ~60 µs, more than sampling a whole move: a request this small is not
    // checked (where it is made fallibly, a failure is still a ResourceError).
    if bytes <= CHECK_ABOVE_BYTES {
        return Ok(());
    }
    let limit = available_bytes().unwrap_or(f64::INFINITY).min(isize::MAX as f64);
    if bytes > 0.8 * limit {
        return Err(ResourceError::new_err(format!(
            "{} need {:.3} GB, more than the {:.3} GB of memory available; {fix}",
            what(),
            bytes / 1e9,
            limit / 1e9
        )));
    }
    Ok(())
}

/// Refuses an output of `rows` × `cols` float64 values (named by `what`, e.g. the rate that asked
/// for it) that cannot fit in the memory available, before anything is allocated.
pub(crate) fn check_size(rows: usize, cols: usize, what: impl FnOnce() -> String) -> PyResult<()> {
    let bytes = rows as f64 * cols as f64 * 8.0;
    check_bytes(bytes, || format!("{}: {rows} rows × {cols} float64 values", what()), "lower the rate or sample fewer times")
}

/// An empty `Vec` with room for `n` items, or a `ResourceError` naming the size, `what` it is for
/// and `fix` (see [`crate::error::try_vec`]).
pub(crate) fn try_vec<T>(n: usize, what: impl FnOnce() -> String, fix: &str) -> PyResult<Vec<T>> {
    crate::error::try_vec(n, what, fix).map_err(err)
}

/// `iter` (of exactly `n` items) collected into a `Vec` allocated fallibly (see [`try_vec`]).
pub(crate) fn try_collect<T>(n: usize, iter: impl IntoIterator<Item = T>, what: impl FnOnce() -> String, fix: &str) -> PyResult<Vec<T>> {
    let mut v = try_vec(n, what, fix)?;
    v.extend(iter);
    Ok(v)
}

/// A `MemoryError` from numpy as a `ResourceError` naming `what` was being made.
pub(crate) fn memory_error(py: Python<'_>, e: PyErr, what: impl FnOnce() -> String) -> PyErr {
    if e.is_instance_of::<pyo3::exceptions::PyMemoryError>(py) {
        ResourceError::new_err(format!("{}: numpy could not allocate it ({e}); ask for fewer samples", what()))
    } else {
        e
    }
}

/// A fresh, uninitialised float64 array of shape (n, 3) from numpy (which raises `MemoryError`,
/// turned into a `ResourceError`, rather than aborting when the allocation fails).
pub(crate) fn empty_rows<'py>(py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("empty", ((n, 3), np.getattr("float64")?))
        .map_err(|e| memory_error(py, e, || format!("an output array of {n} × 3 float64 values")))?;
    Ok(arr.cast_into::<PyArray2<f64>>()?)
}

/// Allocates `K` output arrays of shape (n, 3) and fills them with the GIL released:
/// `fill(start, chunk)` writes rows `start..start + chunk[0].nrows()`. Large batches are split into
/// contiguous chunks filled in parallel; the first error (in row order) wins.
pub(crate) fn fill<'py, const K: usize, F>(py: Python<'py>, n: usize, fill: F) -> PyResult<[Bound<'py, PyArray2<f64>>; K]>
where
    F: Fn(usize, &mut [ArrayViewMut2<'_, f64>]) -> crate::Result<()> + Sync,
{
    check_size(n, 3 * K, || format!("{n} samples"))?;
    let outs: Vec<Bound<'py, PyArray2<f64>>> = (0..K).map(|_| empty_rows(py, n)).collect::<PyResult<_>>()?;
    let mut guards: Vec<_> = outs.iter().map(|o| o.readwrite()).collect();
    let mut views: Vec<ArrayViewMut2<f64>> = guards.iter_mut().map(|g| g.as_array_mut()).collect();
    py.detach(|| fill_views(&mut views, ROWS_PER_THREAD, &fill)).map_err(err)?;
    drop(views);
    drop(guards);
    Ok(outs.try_into().unwrap_or_else(|_| unreachable!("K arrays were made")))
}

/// Fills `views` (all with the same row count) by `fill`, in parallel chunks of at least
/// `min_rows` rows.
pub(crate) fn fill_views<F>(views: &mut [ArrayViewMut2<'_, f64>], min_rows: usize, fill: &F) -> crate::Result<()>
where
    F: Fn(usize, &mut [ArrayViewMut2<'_, f64>]) -> crate::Result<()> + Sync,
{
    use rayon::prelude::*;
    let n = views.first().map(|v| v.nrows()).unwrap_or(0);
    let threads = rayon::current_num_threads().min(n / min_rows.max(1)).max(1);
    if threads == 1 {
        return fill(0, views);
    }
    let chunk = n.div_ceil(threads);
    let mut parts: Vec<Vec<ArrayViewMut2<f64>>> = (0..threads).map(|_| Vec::with_capacity(views.len())).collect();
    for v in views.iter_mut() {
        for (part, c) in parts.iter_mut().zip(v.axis_chunks_iter_mut(Axis(0), chunk)) {
            part.push(c);
        }
    }
    let results: Vec<crate::Result<()>> = parts.into_par_iter().enumerate().map(|(i, mut part)| fill(i * chunk, &mut part)).collect();
    results.into_iter().collect()
}

/// Runs the stateless `f` on every row of `rows` (all the same length), writing `K` rows per input.
pub(crate) fn batch<'py, const K: usize, F>(py: Python<'py>, rows: &[ArrayView2<'_, f64>], f: F) -> PyResult<[Bound<'py, PyArray2<f64>>; K]>
where
    F: Fn(&[Vector3<f64>]) -> crate::Result<[Vector3<f64>; K]> + Sync,
{
    let n = rows[0].nrows();
    for (i, r) in rows.iter().enumerate().skip(1) {
        if r.nrows() != n {
            return Err(invalid(format!("all inputs must have the same number of rows: {} vs {} (argument {})", n, r.nrows(), i + 1)));
        }
    }
    fill::<K, _>(py, n, |start, outs| {
        let mut args = [Vector3::zeros(); 3];
        for i in 0..outs[0].nrows() {
            let k = start + i;
            for (a, r) in args.iter_mut().zip(rows.iter()) {
                *a = Vector3::new(r[[k, 0]], r[[k, 1]], r[[k, 2]]);
            }
            let res = f(&args[..rows.len()]).map_err(|e| e.context(format_args!("row {k}")))?;
            for (view, v) in outs.iter_mut().zip(res.iter()) {
                write_row(view, i, v);
            }
        }
        Ok(())
    })
}
