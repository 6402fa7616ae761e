//! Python keywords and dicts read into srmr's configs, with errors that
//! say which key is wrong.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use srmr_env::{AnyConfig, CUBE_KEYS, ENV_KEYS, LEARN_KEYS};
use srmr_lattice::{KeyError, TaskSpec, Terrain};
use srmr_learn::{complete_schedules, LearnConfig};

/// A Python value as TOML: bool, int, float, str, and dicts and lists of them.
fn to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| PyValueError::new_err(format!("{key}: {v} is too large")));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return dict_to_table(key, d).map(toml::Value::Table);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v
            .try_iter()?
            .enumerate()
            .map(|(i, item)| to_toml(&format!("{key}[{i}]"), &item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // NumPy scalars and the like: whatever reads as a number.
    if let Ok(i) = v.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: cannot use a value of type {}",
        v.get_type().name()?
    )))
}

fn dict_to_table(prefix: &str, d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (k, v) in d.iter() {
        let k: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("{prefix}: keys must be strings")))?;
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        if v.is_none() {
            continue;
        }
        table.insert(k, to_toml(&key, &v)?);
    }
    Ok(table)
}

/// A config error as Python's `ValueError`.
pub fn value_error(e: KeyError) -> PyErr {
    PyValueError::new_err(format!("{}: {}", e.key, e.problem))
}

/// The table of a config dict: `max_cycles` is `steps` (PettingZoo's
/// name); `world` and `task` given as strings are command-line specs
/// (`"step:height=2"`, a shape file, `"goal:x=12,y=3"`). A world read from
/// a shape file sets `modules` to its robot's, unless given.
fn config_table(d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut table = dict_to_table("", d)?;
    if let Some(cycles) = table.remove("max_cycles") {
        if table.contains_key("steps") {
            return Err(PyTypeError::new_err(
                "give max_cycles or steps (the same thing), not both",
            ));
        }
        table.insert("steps".into(), cycles);
    }
    if let Some(toml::Value::String(spec)) = table.get("world").cloned() {
        if let Some(shape) = cube_shape(&spec)? {
            // A 3D shape file (docs/cubes.md K11): a 3D world.
            let world = srmr_learn::CubeWorld::of_shape(&shape);
            table
                .entry("modules")
                .or_insert(toml::Value::Integer(world.start.len() as i64));
            table.entry("dimensions").or_insert(toml::Value::Integer(3));
            table.remove("world");
            let value = toml::Table::try_from(&world)
                .map_err(|e| PyValueError::new_err(format!("world {spec:?}: {e}")))?;
            table.insert("cubes".into(), toml::Value::Table(value));
            return table_with_task(table);
        }
        let terrain = Terrain::from_spec(&spec)
            .map_err(|e| PyValueError::new_err(format!("world {spec:?}: {e}")))?;
        if let Some(start) = terrain.start() {
            table
                .entry("modules")
                .or_insert(toml::Value::Integer(start.len() as i64));
        }
        let value = toml::Table::try_from(&terrain)
            .map_err(|e| PyValueError::new_err(format!("world {spec:?}: {e}")))?;
        table.insert("world".into(), toml::Value::Table(value));
    }
    table_with_task(table)
}

/// `task` given as a string is a command-line spec.
fn table_with_task(mut table: toml::Table) -> PyResult<toml::Table> {
    if let Some(toml::Value::String(spec)) = table.get("task").cloned() {
        let task = TaskSpec::from_spec(&spec)
            .map_err(|e| PyValueError::new_err(format!("task {spec:?}: {e}")))?;
        let value = toml::Table::try_from(&task)
            .map_err(|e| PyValueError::new_err(format!("task {spec:?}: {e}")))?;
        table.insert("task".into(), toml::Value::Table(value));
    }
    Ok(table)
}

/// The 3D shape file a `world` string names, if it names one.
fn cube_shape(spec: &str) -> PyResult<Option<srmr_cubes::CubeShape>> {
    srmr_cubes::CubeShape::read_if_cube(std::path::Path::new(spec))
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// An environment's config from its keywords: 2D, or 3D with `dimensions=3`.
pub fn env_config(d: &Bound<'_, PyDict>) -> PyResult<AnyConfig> {
    let table = config_table(d)?;
    let known =
        |k: &str| LEARN_KEYS.contains(&k) || ENV_KEYS.contains(&k) || CUBE_KEYS.contains(&k);
    if let Some(key) = table.keys().find(|k| !known(k)) {
        return Err(PyTypeError::new_err(format!(
            "unexpected keyword argument '{key}' (an environment takes {}, {}, {}, max_cycles, render_mode)",
            LEARN_KEYS.join(", "),
            ENV_KEYS.join(", "),
            CUBE_KEYS.join(", ")
        )));
    }
    AnyConfig::from_table(table).map_err(value_error)
}

/// A learning config from a dict of `srmr train` config keys, over the
/// TOML text of a config file (`file` names it in errors) when given.
pub fn learn_config(d: &Bound<'_, PyDict>, file: Option<(&str, &str)>) -> PyResult<LearnConfig> {
    let mut config = match file {
        Some((name, text)) => {
            let located = |m: &str| PyValueError::new_err(format!("{name}: {}", m.trim()));
            let mut table = text
                .parse::<toml::Table>()
                .map_err(|e| located(e.message()))?;
            complete_schedules(&mut table);
            let config: LearnConfig = toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| located(e.message()))?;
            config
                .resolve()
                .map_err(|e| located(&format!("`{}`: {}", e.key, e.problem)))?
        }
        None => LearnConfig::default(),
    };
    let mut table = config_table(d)?;
    // `dimensions` and `mirror` first, and set directly: a config leaves
    // them out at their defaults, so `with` would not know them.
    let dimensions = table.remove("dimensions");
    let mirror = table.remove("mirror");
    if dimensions.is_some() || mirror.is_some() {
        match dimensions {
            None => {}
            Some(toml::Value::Integer(d @ (2 | 3))) => config.dimensions = d as u8,
            Some(v) => {
                return Err(PyValueError::new_err(format!(
                    "dimensions: must be 2 or 3, not {v}"
                )))
            }
        }
        match mirror {
            None => {}
            Some(toml::Value::Boolean(b)) => config.mirror = b,
            Some(v) => {
                return Err(PyValueError::new_err(format!(
                    "mirror: expected true or false, not {v}"
                )))
            }
        }
        config = config.resolve().map_err(value_error)?;
    }
    // Key by key, so that an error names its key.
    for (key, value) in table {
        config = config.with(&key, &value).map_err(value_error)?;
    }
    Ok(config)
}
