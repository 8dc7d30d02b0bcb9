//! The Python module `bagnold`: the seed paper's plane-shear cell built from a TOML profile,
//! stepped, its particle columns read as NumPy arrays that view the Rust columns in place.
//!
//! The arrays are read-only views whose base is the `ShearCell` object: valid while it
//! lives, and showing the current values after every step (the cell keeps its columns at
//! their addresses: `set_pinned_columns`). Errors are `ValueError` (bad input, with the
//! key, the value and what is allowed), `RuntimeError` (unstable) or `OSError` (a file).

#![deny(missing_docs)]

use numpy::ndarray::ArrayView1;
use numpy::{Element, PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A bagnold error as the Python exception of its class.
fn py_err(e: bagnold::Error) -> PyErr {
    match e.exit_code() {
        bagnold::exit::IO => PyOSError::new_err(e.to_string()),
        bagnold::exit::BAD_INPUT => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// The plane-shear cell of the seed paper (its §2): platforms, servo, flow.
#[pyclass(module = "bagnold")]
struct ShearCell {
    cell: bagnold::ShearCell,
}

/// A read-only NumPy view of `col`, owned by `owner`.
fn view<'py, T: Element>(
    owner: &Bound<'py, ShearCell>,
    col: &[T],
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let a = ArrayView1::from(col);
    // SAFETY: `col` is a column of the cell that `owner` holds; the cell keeps its columns
    // at their addresses (pinned, and this module never adds or removes particles), so the
    // memory stays valid and unmoved as long as `owner`, the array's base, lives.
    let arr = unsafe { PyArray1::borrow_from_array(&a, owner.clone().into_any()) };
    arr.readwrite().make_nonwriteable();
    Ok(arr)
}

type Cols3<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

fn view3<'py>(owner: &Bound<'py, ShearCell>, c: &bagnold::Vec3Cols) -> PyResult<Cols3<'py>> {
    Ok((
        view(owner, c.x())?,
        view(owner, c.y())?,
        view(owner, c.z())?,
    ))
}

#[pymethods]
impl ShearCell {
    /// The cell of the TOML profile at `path` (with optional `key.path=value` overrides).
    #[staticmethod]
    #[pyo3(signature = (path, overrides = Vec::new()))]
    fn from_profile(path: std::path::PathBuf, overrides: Vec<String>) -> PyResult<Self> {
        let mut cell = bagnold::ShearCell::from_profile_path(&path, &overrides).map_err(py_err)?;
        cell.set_pinned_columns(true);
        Ok(Self { cell })
    }

    /// The cell of a TOML profile's text.
    #[staticmethod]
    #[pyo3(signature = (text, overrides = Vec::new()))]
    fn from_profile_str(text: &str, overrides: Vec<String>) -> PyResult<Self> {
        let mut cell = bagnold::ShearCell::from_profile_str(text, &overrides).map_err(py_err)?;
        cell.set_pinned_columns(true);
        Ok(Self { cell })
    }

    /// Advance `n` steps.
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let cell = &mut self.cell;
        py.detach(|| cell.run(n)).map_err(py_err)
    }

    /// Advance until the nominal shear strain has grown by `strain`.
    fn run_strain(&mut self, py: Python<'_>, strain: f64) -> PyResult<()> {
        let cell = &mut self.cell;
        py.detach(|| cell.run_strain(strain)).map_err(py_err)
    }

    /// Set the normal stress σn (Pa) the servo holds.
    fn set_sigma_n(&mut self, pa: f64) -> PyResult<()> {
        self.cell.set_sigma_n(pa).map_err(py_err)
    }

    /// Set the shear velocity V (m/s) of the bottom platform.
    fn set_shear_velocity(&mut self, m_per_s: f64) -> PyResult<()> {
        self.cell.set_shear_velocity(m_per_s).map_err(py_err)
    }

    /// The cell's state and the measurement sphere's sample now, as a dict.
    fn summary<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let snap = self.cell.snapshot().map_err(py_err)?;
        let value =
            serde_json::to_value(snap).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let d = PyDict::new(py);
        for (k, v) in value.as_object().into_iter().flatten() {
            if let Some(i) = v.as_u64() {
                d.set_item(k, i)?;
            } else {
                d.set_item(k, v.as_f64().unwrap_or(f64::NAN))?;
            }
        }
        Ok(d)
    }

    /// The kernels the steps run: `"scalar"` (the reference) or a SIMD path
    /// (`"avx512"`, `"avx2"`, `"baseline"`; see `simd_paths()`). Every choice gives the
    /// same bits; setting a path this CPU cannot run raises `ValueError`.
    #[getter]
    fn simd(&self) -> &'static str {
        if self.cell.sim().config().simd {
            self.cell.sim().simd_path().name()
        } else {
            "scalar"
        }
    }

    #[setter]
    fn set_simd(&mut self, name: &str) -> PyResult<()> {
        if name == "scalar" {
            self.cell.set_simd(false);
            return Ok(());
        }
        let path = bagnold::SimdPath::parse(name).map_err(|_| {
            PyValueError::new_err(format!(
                "simd: {name:?} is not a kernel; allowed: scalar, avx512, avx2, baseline"
            ))
        })?;
        self.cell.set_simd_path(path).map_err(py_err)?;
        self.cell.set_simd(true);
        Ok(())
    }

    /// Passes over at least `items` particles or pairs run in parallel on rayon's pool
    /// (bitwise the same results on any thread count; 1 forces every pass parallel).
    fn set_parallel_min(&mut self, items: usize) {
        self.cell.set_parallel_min(items);
    }

    /// Number of particles, platforms included.
    fn __len__(&self) -> usize {
        self.cell.sim().particles().len()
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.cell.sim().steps()
    }

    /// Nominal shear strain since the start.
    #[getter]
    fn strain(&self) -> f64 {
        self.cell.strain()
    }

    /// Positions (m): three read-only views `(x, y, z)`, one per column.
    #[getter]
    fn positions<'py>(slf: &Bound<'py, Self>) -> PyResult<Cols3<'py>> {
        view3(slf, slf.borrow().cell.sim().particles().positions())
    }

    /// Velocities (m/s): `(vx, vy, vz)` views.
    #[getter]
    fn velocities<'py>(slf: &Bound<'py, Self>) -> PyResult<Cols3<'py>> {
        view3(slf, slf.borrow().cell.sim().particles().velocities())
    }

    /// Angular velocities (rad/s): `(wx, wy, wz)` views.
    #[getter]
    fn angular_velocities<'py>(slf: &Bound<'py, Self>) -> PyResult<Cols3<'py>> {
        view3(
            slf,
            slf.borrow().cell.sim().particles().angular_velocities(),
        )
    }

    /// Forces of the last force pass (N): `(fx, fy, fz)` views.
    #[getter]
    fn forces<'py>(slf: &Bound<'py, Self>) -> PyResult<Cols3<'py>> {
        view3(slf, slf.borrow().cell.sim().particles().forces())
    }

    /// Radii (m), a view.
    #[getter]
    fn radii<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        view(slf, slf.borrow().cell.sim().particles().radii())
    }

    /// Kinds (0 free, 1 kinematic), a uint8 view.
    #[getter]
    fn kinds<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u8>>> {
        view(slf, slf.borrow().cell.sim().particles().kinds_u8())
    }

    /// Groups (0 flow, 1 bottom platform, 2 lid), a uint16 view.
    #[getter]
    fn groups<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u16>>> {
        view(slf, slf.borrow().cell.sim().particles().groups())
    }

    /// Stable particle ids, a uint32 view.
    #[getter]
    fn ids<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        view(slf, slf.borrow().cell.sim().particles().ids())
    }
}

/// The SIMD paths this CPU runs, narrowest first (`ShearCell.simd` takes these or
/// `"scalar"`).
#[pyfunction]
fn simd_paths() -> Vec<&'static str> {
    bagnold::SimdPath::ALL
        .into_iter()
        .filter(|p| p.available())
        .map(bagnold::SimdPath::name)
        .collect()
}

/// The bagnold DEM engine's shear cell.
#[pymodule]
#[pyo3(name = "bagnold")]
fn bagnold_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ShearCell>()?;
    m.add_function(wrap_pyfunction!(simd_paths, m)?)?;
    Ok(())
}
