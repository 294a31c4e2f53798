//! The one way numbers come in from Python: joint vectors, free-length vectors, matrices and
//! poses, for every function of the package.
//!
//! A vector is a list, a tuple, any other iterable of numbers, or a one-dimensional numpy array
//! of any real dtype, strided or not (integer and lower-precision float dtypes are converted to
//! float64). Its length is checked against the arm (or the argument it must match) and an error
//! names the argument and the first joint that is missing or extra, as the calling module's
//! `armctl.Error` subclass. An entry that is not a number is a `TypeError` naming the argument
//! and the index. Finiteness is left to the core, which names the joint; only a vector read for
//! the controller's measurement may hold NaN (it faults the controller, by design).

use crate::errors::Domain;
use armctl::nalgebra::{
    Isometry3, Matrix3, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use armctl::MAX_DOF;
use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList, PyString, PyTuple};

/// A joint vector read from Python: up to [`MAX_DOF`] entries, inline.
#[derive(Debug, Clone, Copy)]
pub struct Vector {
    buf: [f64; MAX_DOF],
    len: usize,
}

impl Vector {
    /// The entries.
    pub fn as_slice(&self) -> &[f64] {
        &self.buf[..self.len]
    }
    /// The entries, padded with zeros to [`MAX_DOF`].
    pub fn as_array(&self) -> &[f64; MAX_DOF] {
        &self.buf
    }
    pub fn len(&self) -> usize {
        self.len
    }
}

impl std::ops::Deref for Vector {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        self.as_slice()
    }
}

/// What length a vector must have.
#[derive(Debug, Clone, Copy)]
pub enum Expect<'a> {
    /// Any length up to [`MAX_DOF`] (the first of several arguments that must agree).
    Any,
    /// One entry per joint of an arm of this many joints.
    Arm(usize),
    /// As many entries as the argument named, which has this many.
    Like(&'a str, usize),
    /// Exactly this many entries (a 3-vector, a quaternion).
    Exactly(usize),
}

/// A shape as Python writes it: `(2, 6)`, `(3,)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

fn not_numbers(name: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    PyTypeError::new_err(format!(
        "{name}: expected a sequence of numbers (a list, a tuple or a 1-D numpy array), got {}",
        type_name(obj)
    ))
}

fn number(name: &str, i: usize, item: &Bound<'_, PyAny>) -> PyResult<f64> {
    if item.is_instance_of::<PyString>() || item.is_instance_of::<PyBytes>() {
        return Err(PyTypeError::new_err(format!(
            "{name}[{i}]: expected a number, got {}",
            type_name(item)
        )));
    }
    item.extract::<f64>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}[{i}]: expected a number, got {}",
            type_name(item)
        ))
    })
}

/// The numpy array `obj` as float64 if it is one of a real dtype (a new array for other real
/// dtypes); `None` for an object array (read element by element); an error for the rest.
fn as_float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Option<Bound<'py, PyUntypedArray>>> {
    let Ok(a) = obj.cast::<PyUntypedArray>() else {
        return Ok(None);
    };
    match a.dtype().kind() {
        b'f' if a.dtype().is_equiv_to(&numpy::dtype::<f64>(obj.py())) => Ok(Some(a.clone())),
        b'f' | b'i' | b'u' => {
            let conv = obj.call_method1("astype", ("float64",))?;
            Ok(Some(
                conv.cast_into::<PyUntypedArray>().map_err(PyErr::from)?,
            ))
        }
        b'O' => Ok(None),
        k => Err(PyTypeError::new_err(format!(
            "{name}: expected an array of real numbers, got dtype kind {:?} ({})",
            k as char,
            a.dtype()
        ))),
    }
}

/// Reads a one-dimensional sequence of numbers, calling `check(len)` before any entry is
/// stored and `put(i, value)` for each.
fn read_1d(
    obj: &Bound<'_, PyAny>,
    name: &str,
    domain: Domain,
    check: &mut dyn FnMut(usize) -> PyResult<()>,
    put: &mut dyn FnMut(usize, f64),
) -> PyResult<usize> {
    let py = obj.py();
    if let Some(a) = as_float_array(obj, name)? {
        if a.ndim() != 1 {
            return Err(domain.err(
                py,
                None,
                format!(
                    "{name} must be one-dimensional (a vector), got an array of shape {}",
                    shape_text(a.shape())
                ),
            ));
        }
        let a = a.cast::<PyArray1<f64>>().map_err(PyErr::from)?;
        let ro = a
            .try_readonly()
            .map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?;
        let view = ro.as_array();
        check(view.len())?;
        for (i, v) in view.iter().enumerate() {
            put(i, *v);
        }
        return Ok(view.len());
    }
    if let Ok(l) = obj.cast::<PyList>() {
        let n = l.len();
        check(n)?;
        for i in 0..n {
            put(i, number(name, i, &l.get_item(i)?)?);
        }
        return Ok(n);
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        let n = t.len();
        check(n)?;
        for (i, item) in t.iter().enumerate() {
            put(i, number(name, i, &item)?);
        }
        return Ok(n);
    }
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(not_numbers(name, obj));
    }
    let Ok(it) = obj.try_iter() else {
        return Err(not_numbers(name, obj));
    };
    let mut v = Vec::new();
    for (i, item) in it.enumerate() {
        v.push(number(name, i, &item?)?);
    }
    check(v.len())?;
    for (i, x) in v.iter().enumerate() {
        put(i, *x);
    }
    Ok(v.len())
}

fn length_error(
    py: Python<'_>,
    domain: Domain,
    name: &str,
    got: usize,
    expect: Expect<'_>,
) -> Option<PyErr> {
    match expect {
        Expect::Arm(n) if got != n => Some(domain.err(
            py,
            Some(got.min(n)),
            format!("{name} has {got} entries, the arm has {n} joints"),
        )),
        Expect::Like(other, n) if got != n => Some(domain.err(
            py,
            Some(got.min(n)),
            format!("{name} has {got} joints, {other} has {n}"),
        )),
        Expect::Exactly(n) if got != n => {
            Some(domain.err(py, None, format!("{name} must have {n} entries, got {got}")))
        }
        _ if got > MAX_DOF => Some(if domain == Domain::Plan {
            crate::errors::plan(
                py,
                armctl::plan::PlanError::TooManyJoints {
                    joint: MAX_DOF,
                    got,
                    max: MAX_DOF,
                },
            )
        } else {
            domain.err(
                py,
                Some(MAX_DOF),
                format!("{name} has {got} entries; at most {MAX_DOF} joints are supported"),
            )
        }),
        _ => None,
    }
}

/// A joint vector (see the module doc), its length checked as `expect` says.
pub fn vector(
    obj: &Bound<'_, PyAny>,
    name: &str,
    expect: Expect<'_>,
    domain: Domain,
) -> PyResult<Vector> {
    let py = obj.py();
    let mut out = Vector {
        buf: [0.0; MAX_DOF],
        len: 0,
    };
    let buf = &mut out.buf;
    out.len = read_1d(
        obj,
        name,
        domain,
        &mut |n| length_error(py, domain, name, n, expect).map_or(Ok(()), Err),
        &mut |i, v| buf[i] = v,
    )?;
    Ok(out)
}

/// `vector` for an optional argument: `None` stays `None`.
pub fn optional_vector(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    expect: Expect<'_>,
    domain: Domain,
) -> PyResult<Option<Vector>> {
    match obj {
        Some(o) if !o.is_none() => vector(o, name, expect, domain).map(Some),
        _ => Ok(None),
    }
}

/// A fixed-size vector (a point, a quaternion).
pub fn fixed<const K: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    domain: Domain,
) -> PyResult<[f64; K]> {
    let v = vector(obj, name, Expect::Exactly(K), domain)?;
    let mut out = [0.0; K];
    out.copy_from_slice(&v.as_slice()[..K]);
    Ok(out)
}

/// A one-dimensional sequence of numbers of any length (times, for instance).
pub fn values(obj: &Bound<'_, PyAny>, name: &str, domain: Domain) -> PyResult<Vec<f64>> {
    let mut out = Vec::new();
    read_1d(obj, name, domain, &mut |_| Ok(()), &mut |_, v| out.push(v))?;
    Ok(out)
}

/// A matrix with `cols` columns and `rows` rows (any number when `None`), from nested sequences
/// or a 2-D numpy array of a real dtype (strided or not): its entries row by row, and the row
/// count.
pub fn matrix(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: Option<usize>,
    cols: usize,
    domain: Domain,
) -> PyResult<(Vec<f64>, usize)> {
    let py = obj.py();
    let want = match rows {
        Some(r) => format!("{r}×{cols}"),
        None => format!("n×{cols}"),
    };
    let arr = match as_float_array(obj, name)? {
        Some(a) => a,
        None => {
            if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
                return Err(PyTypeError::new_err(format!(
                    "{name}: expected a {want} matrix of numbers, got {}",
                    type_name(obj)
                )));
            }
            let np = py.import("numpy")?;
            let a = np.call_method1("asarray", (obj, "float64")).map_err(|e| {
                PyTypeError::new_err(format!("{name}: expected a {want} matrix of numbers ({e})"))
            })?;
            a.cast_into::<PyUntypedArray>().map_err(PyErr::from)?
        }
    };
    let shape = arr.shape().to_vec();
    let ok = shape.len() == 2 && shape[1] == cols && rows.is_none_or(|r| shape[0] == r);
    if !ok {
        return Err(domain.err(
            py,
            None,
            format!(
                "{name} must be a {want} matrix, got shape {}",
                shape_text(&shape)
            ),
        ));
    }
    let a = arr.cast::<PyArray2<f64>>().map_err(PyErr::from)?;
    let ro = a
        .try_readonly()
        .map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?;
    let view = ro.as_array();
    Ok((view.iter().copied().collect(), shape[0]))
}

/// A 3×3 matrix.
pub fn matrix3(obj: &Bound<'_, PyAny>, name: &str, domain: Domain) -> PyResult<Matrix3<f64>> {
    let (m, _) = matrix(obj, name, Some(3), 3, domain)?;
    Ok(Matrix3::from_row_slice(&m))
}

/// Mass properties' inertia about the centre of mass (kg·m²): six components
/// `(Ixx, Iyy, Izz, Ixy, Iyz, Ixz)` or a symmetric 3×3 matrix; as the six components.
pub fn inertia(obj: &Bound<'_, PyAny>, name: &str, domain: Domain) -> PyResult<[f64; 6]> {
    let py = obj.py();
    let six = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.ndim() == 1,
        Err(_) => obj.len().is_ok_and(|n| n != 3),
    };
    if six {
        return fixed::<6>(obj, name, domain);
    }
    let m = matrix3(obj, name, domain).map_err(|e| {
        if e.is_instance_of::<PyTypeError>(py) {
            e
        } else {
            domain.err(
                py,
                None,
                format!(
                    "{name} must be six components (Ixx, Iyy, Izz, Ixy, Iyz, Ixz) or a 3×3 matrix"
                ),
            )
        }
    })?;
    for (r, c) in [(0, 1), (1, 2), (0, 2)] {
        if m[(r, c)] != m[(c, r)] {
            return Err(domain.err(
                py,
                None,
                format!("{name}: the inertia matrix is not symmetric: [{r}][{c}] = {} but [{c}][{r}] = {}", m[(r, c)], m[(c, r)]),
            ));
        }
    }
    Ok([
        m[(0, 0)],
        m[(1, 1)],
        m[(2, 2)],
        m[(0, 1)],
        m[(1, 2)],
        m[(0, 2)],
    ])
}

/// A rigid transform: a 4×4 homogeneous matrix (translation in m; its rotation orthonormal with
/// determinant +1 to 1e-9, its last row `[0, 0, 0, 1]`) or a pair `(position (3,) m, quaternion
/// (w, x, y, z))` with a quaternion of unit norm to 1e-6.
pub fn pose(obj: &Bound<'_, PyAny>, name: &str, domain: Domain) -> PyResult<Isometry3<f64>> {
    let py = obj.py();
    let is_pair = (obj.is_instance_of::<PyTuple>() || obj.is_instance_of::<PyList>())
        && matches!(obj.len(), Ok(2));
    if is_pair {
        let p = fixed::<3>(&obj.get_item(0)?, &format!("{name} position"), domain)?;
        let q = fixed::<4>(&obj.get_item(1)?, &format!("{name} quaternion"), domain)?;
        if p.iter().chain(q.iter()).any(|v| !v.is_finite()) {
            return Err(domain.err(
                py,
                None,
                format!("{name}: position and quaternion must be finite"),
            ));
        }
        let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(domain.err(
                py,
                None,
                format!("{name}: the quaternion (w, x, y, z) has norm {norm}, not 1 (to 1e-6)"),
            ));
        }
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        return Ok(Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            rot,
        ));
    }
    let (m, _) = matrix(obj, name, Some(4), 4, domain)?;
    if m.iter().any(|v| !v.is_finite()) {
        return Err(domain.err(py, None, format!("{name} must be finite")));
    }
    let last = &m[12..16];
    if last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs() > 1e-12 {
        return Err(domain.err(
            py,
            None,
            format!("{name}: the last row of a homogeneous transform must be [0, 0, 0, 1]"),
        ));
    }
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    if (r.transpose() * r - Matrix3::identity()).abs().max() > 1e-9 || r.determinant() < 0.0 {
        return Err(domain.err(py, None, format!("{name}: the rotation part must be a rotation matrix (orthonormal, det +1, to 1e-9)")));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::from(Vector3::new(m[3], m[7], m[11])),
        rot,
    ))
}

/// A 4×4 homogeneous matrix as nested rows.
pub fn homogeneous(t: &Isometry3<f64>) -> [[f64; 4]; 4] {
    let h = t.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| h[(r, c)]))
}

/// A `rows × cols` float array from row-major entries.
pub fn array2<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, data).reshape([rows, cols])
}

/// Python's own `repr` of a value (a float as Python writes it, `1e-05` not `1e-5`; a string in
/// Python quotes), for the `__repr__` of the classes; `"?"` if it fails.
pub fn py_repr<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> String {
    use pyo3::BoundObject;
    v.into_pyobject(py)
        .ok()
        .and_then(|o| o.into_bound().into_any().repr().ok().map(|r| r.to_string()))
        .unwrap_or_else(|| "?".into())
}
