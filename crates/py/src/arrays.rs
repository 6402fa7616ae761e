//! NumPy arrays in and out: actions and observations read with their
//! shape and dtype checked, cells written.

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use srmr_lattice::{Action, Cell};

/// Integers from a 1-D array of any integer dtype, or a sequence of ints.
fn integers(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<i64>> {
    macro_rules! try_dtype {
        ($($t:ty),*) => {$(
            if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, $t>>() {
                return Ok(a.as_array().iter().map(|&v| v as i64).collect());
            }
        )*};
    }
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.ndim() != 1 {
            return Err(PyValueError::new_err(format!(
                "{what}: expected a 1-D array, got shape {:?}",
                a.shape()
            )));
        }
        try_dtype!(i64, i32, i16, i8, u64, u32, u16, u8);
        return Err(PyTypeError::new_err(format!(
            "{what}: expected an integer array, got dtype {}",
            a.dtype()
        )));
    }
    obj.extract::<Vec<i64>>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what}: expected an integer array or a list of ints"
        ))
    })
}

/// `n` actions (0..9) into `out`.
pub fn actions_from(obj: &Bound<'_, PyAny>, n: usize, out: &mut Vec<Action>) -> PyResult<()> {
    read_actions(obj, n, out, Action::from_index, SQUARE_ACTIONS)
}

/// `n` 3D actions (0..19) into `out`.
pub fn cube_actions_from(
    obj: &Bound<'_, PyAny>,
    n: usize,
    out: &mut Vec<srmr_cubes::Action>,
) -> PyResult<()> {
    read_actions(obj, n, out, srmr_cubes::Action::from_index, CUBE_ACTIONS)
}

/// What the actions of each model are, for errors.
pub const SQUARE_ACTIONS: &str = "0 = NOP, 1..8 = N, NE, E, SE, S, SW, W, NW";
pub const CUBE_ACTIONS: &str =
    "0 = NOP, 1..18 = E, W, N, S, U, D, EN, ES, WN, WS, EU, ED, WU, WD, NU, ND, SU, SD";

fn read_actions<A>(
    obj: &Bound<'_, PyAny>,
    n: usize,
    out: &mut Vec<A>,
    from_index: fn(usize) -> Option<A>,
    names: &str,
) -> PyResult<()> {
    let length = |len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "actions: expected {n}, got {len}"
            )))
        }
    };
    let action = |i: usize, v: i64| {
        usize::try_from(v).ok().and_then(from_index).ok_or_else(|| {
            PyValueError::new_err(format!("actions[{i}] = {v} is not an action ({names})"))
        })
    };
    out.clear();
    // The sampler's bytes read in place, where a copy to `i64` first cost
    // 5% of a `VecEnv` step's instructions.
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, u8>>() {
        if let Ok(bytes) = a.as_slice() {
            length(bytes.len())?;
            for (i, &v) in bytes.iter().enumerate() {
                out.push(action(i, i64::from(v))?);
            }
            return Ok(());
        }
    }
    let values = integers(obj, "actions")?;
    length(values.len())?;
    for (i, &v) in values.iter().enumerate() {
        out.push(action(i, v)?);
    }
    Ok(())
}

/// Module indices (for distributed policies), each below `modules`.
pub fn modules_from(obj: &Bound<'_, PyAny>, n: usize, modules: usize) -> PyResult<Vec<usize>> {
    let values = integers(obj, "modules")?;
    if values.len() != n {
        return Err(PyValueError::new_err(format!(
            "modules: expected {n} (one per observation), got {}",
            values.len()
        )));
    }
    values
        .iter()
        .map(|&v| {
            usize::try_from(v)
                .ok()
                .filter(|&m| m < modules)
                .ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "modules: {v} is not a module of the policy (0..{modules})"
                    ))
                })
        })
        .collect()
}

/// Observation indices from bits: a 1-D array of `bits` (one observation)
/// or a 2-D array `[N, bits]`, of 0s and 1s, any integer or bool dtype.
pub fn observations_from(obj: &Bound<'_, PyAny>, bits: usize) -> PyResult<Vec<usize>> {
    let array = obj.py().import("numpy")?.call_method1("asarray", (obj,))?;
    let a = array.cast::<PyUntypedArray>()?;
    let kind: String = a.dtype().getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "b") {
        return Err(PyTypeError::new_err(format!(
            "observations: expected 0/1 integers, got dtype {}",
            a.dtype()
        )));
    }
    let shape = a.shape().to_vec();
    let rows = match shape.as_slice() {
        [k] if *k == bits => 1,
        [n, k] if *k == bits => *n,
        _ => {
            return Err(PyValueError::new_err(format!(
                "observations: this policy observes {bits} bits, so expected shape ({bits},) or (N, {bits}), got {shape:?}"
            )))
        }
    };
    let flat = array
        .call_method1("reshape", (rows * bits,))?
        .call_method1("astype", ("int64",))?;
    let flat: PyReadonlyArray1<'_, i64> = flat.extract()?;
    let flat = flat.as_array();
    let mut out = Vec::with_capacity(rows);
    for r in 0..rows {
        let mut o = 0usize;
        for b in 0..bits {
            match flat[r * bits + b] {
                0 => {}
                1 => o |= 1 << b,
                v => {
                    return Err(PyValueError::new_err(format!(
                        "observations: bit {b} of row {r} is {v}, not 0 or 1"
                    )))
                }
            }
        }
        out.push(o);
    }
    Ok(out)
}

/// Cells as an `[n, 2]` int32 array of `[x, y]` rows.
pub fn cells_array<'py>(py: Python<'py>, cells: &[Cell]) -> PyResult<Bound<'py, PyArray2<i32>>> {
    let flat: Vec<i32> = cells.iter().flat_map(|c| [c.x, c.y]).collect();
    PyArray1::from_vec(py, flat).reshape([cells.len(), 2])
}

/// 3D cells as an `[n, 3]` int32 array of `[x, y, z]` rows.
pub fn cube_cells_array<'py>(
    py: Python<'py>,
    cells: &[srmr_cubes::Cell],
) -> PyResult<Bound<'py, PyArray2<i32>>> {
    let flat: Vec<i32> = cells.iter().flat_map(|c| [c.x, c.y, c.z]).collect();
    PyArray1::from_vec(py, flat).reshape([cells.len(), 3])
}
