//! `_srmr.Policy` (a policy file: its policies and the config and seed that
//! learned them) and `_srmr.train`.

use crate::arrays::{modules_from, observations_from};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srmr_learn::{test_policies, train as learn, PolicyFile, Representation};
use std::io::Write;

#[pyclass(module = "srmr._srmr")]
#[derive(Clone)]
pub struct Policy {
    file: PolicyFile,
}

impl Policy {
    /// Which policy acts for each observation row: the one shared policy,
    /// or (distributed) `modules[r]`'s, by default row `r mod M`, the layout
    /// of a robot's modules (and of `VecEnv` rows).
    fn owners(&self, rows: usize, modules: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<usize>> {
        let m = self.file.policies.len();
        match modules {
            Some(obj) if m > 1 => {
                if let Ok(k) = obj.extract::<usize>() {
                    if k >= m {
                        return Err(PyValueError::new_err(format!(
                            "module {k} is not a module of the policy (0..{m})"
                        )));
                    }
                    return Ok(vec![k; rows]);
                }
                modules_from(obj, rows, m)
            }
            None if m > 1 && rows % m != 0 => Err(PyValueError::new_err(format!(
                "this policy is distributed over {m} modules: give modules= (which module each of the {rows} observations is), or rows in module order"
            ))),
            _ if m > 1 => Ok((0..rows).map(|r| r % m).collect()),
            _ => Ok(vec![0; rows]),
        }
    }

    fn bits(&self) -> usize {
        self.file.policies[0].space.size().trailing_zeros() as usize
    }
}

#[pymethods]
impl Policy {
    /// Reads a policy file written by `srmr train` (or `Policy.save`).
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Policy> {
        PolicyFile::read(&path)
            .map(|file| Policy { file })
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Parses policy-file JSON.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Policy> {
        PolicyFile::parse(text, "<json>")
            .map(|file| Policy { file })
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// A tabular policy from parameters learned elsewhere: `theta`
    /// `[observations, 9]` (one shared policy) or `[modules, observations,
    /// 9]` (distributed: `mode = "distributed"` in `config`), at inverse
    /// temperature `beta`, for the `srmr train` config keys in `config` (its
    /// observation space, world and task).
    #[staticmethod]
    #[pyo3(signature = (theta, beta, config, seed=0))]
    fn from_theta(
        theta: PyReadonlyArrayDyn<'_, f64>,
        beta: f64,
        config: &Bound<'_, PyDict>,
        seed: u64,
    ) -> PyResult<Policy> {
        let config = crate::config::learn_config(config, None)?;
        let space = config.space();
        let shape = theta.shape().to_vec();
        let distributed = config.mode == srmr_learn::Mode::Distributed;
        let want: Vec<usize> = if distributed {
            vec![config.modules, space.size(), 9]
        } else {
            vec![space.size(), 9]
        };
        if shape != want {
            return Err(PyValueError::new_err(format!(
                "theta: expected shape {want:?} for this config ({} observations{}), got {shape:?}",
                space.size(),
                if distributed {
                    ", one table per module"
                } else {
                    ""
                }
            )));
        }
        let flat: Vec<f64> = theta.as_array().iter().copied().collect();
        let rows = space.size() * 9;
        let policies = flat
            .chunks(rows)
            .map(|t| srmr_learn::Policy {
                space,
                representation: Representation::Tabular,
                theta: t.to_vec(),
                beta,
            })
            .collect();
        let file = PolicyFile::new(config, seed, policies);
        file.check().map_err(PyValueError::new_err)?;
        Ok(Policy { file })
    }

    fn to_json(&self) -> String {
        self.file.to_json()
    }

    /// Writes the policy file (whole or not at all), as `srmr train --out` does.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        let os = |e: std::io::Error| PyOSError::new_err(format!("{}: {e}", path.display()));
        let mut temp = tempfile::NamedTempFile::new_in(&dir).map_err(os)?;
        temp.write_all(self.file.to_json().as_bytes()).map_err(os)?;
        temp.persist(&path).map_err(|e| os(e.error))?;
        Ok(())
    }

    /// Bits of an observation the policy reads.
    #[getter]
    fn observation_bits(&self) -> usize {
        self.bits()
    }

    /// One policy per module (distributed) or one shared.
    #[getter]
    fn distributed(&self) -> bool {
        self.file.policies.len() > 1
    }

    /// Policies in the file: 1, or one per module.
    #[getter]
    fn count(&self) -> usize {
        self.file.policies.len()
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.file.seed
    }

    #[getter]
    fn tabular(&self) -> bool {
        matches!(
            self.file.policies[0].representation,
            Representation::Tabular
        )
    }

    /// The config that learned it, as JSON.
    fn config_json(&self) -> String {
        serde_json::to_string(&self.file.config).expect("a config serializes")
    }

    /// The parameters of policy `k`, `[rows, 9]`.
    #[pyo3(signature = (k=0))]
    fn theta<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = self.file.policies.get(k).ok_or_else(|| {
            PyValueError::new_err(format!(
                "policy {k} is not in the file (0..{})",
                self.file.policies.len()
            ))
        })?;
        PyArray1::from_slice(py, &p.theta).reshape([p.theta.len() / 9, 9])
    }

    /// `pi(a | o)` for observation bits `obs` (`[k]` or `[N, k]`): `[N, 9]`.
    #[pyo3(signature = (obs, modules=None))]
    fn probabilities<'py>(
        &self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
        modules: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = observations_from(obs, self.bits())?;
        let owners = self.owners(rows.len(), modules)?;
        let flat: Vec<f64> = rows
            .iter()
            .zip(&owners)
            .flat_map(|(&o, &k)| self.file.policies[k].probabilities(o))
            .collect();
        PyArray1::from_vec(py, flat).reshape([rows.len(), 9])
    }

    /// Actions drawn with the uniform numbers `u` (one per observation), as
    /// srmr's learners draw them.
    #[pyo3(signature = (obs, u, modules=None))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
        u: PyReadonlyArray1<'py, f64>,
        modules: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let rows = observations_from(obs, self.bits())?;
        let owners = self.owners(rows.len(), modules)?;
        let u = u.as_slice()?;
        if u.len() != rows.len() {
            return Err(PyValueError::new_err(format!(
                "u: expected {} uniform numbers, got {}",
                rows.len(),
                u.len()
            )));
        }
        if let Some(bad) = u.iter().find(|v| !(0.0..1.0).contains(*v)) {
            return Err(PyValueError::new_err(format!("u: {bad} is not in [0, 1)")));
        }
        let actions = rows
            .iter()
            .zip(&owners)
            .zip(u)
            .map(|((&o, &k), &u)| self.file.policies[k].draw(o, u).index() as i64)
            .collect();
        Ok(PyArray1::from_vec(py, actions))
    }

    /// The most probable action for each observation.
    #[pyo3(signature = (obs, modules=None))]
    fn greedy<'py>(
        &self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
        modules: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let rows = observations_from(obs, self.bits())?;
        let owners = self.owners(rows.len(), modules)?;
        let actions = rows
            .iter()
            .zip(&owners)
            .map(|(&o, &k)| self.file.policies[k].greedy(o).index() as i64)
            .collect();
        Ok(PyArray1::from_vec(py, actions))
    }

    /// Whether the environment keywords give the observation space this
    /// policy reads (else a `ValueError` saying how they differ).
    fn check_space(&self, config: &Bound<'_, PyDict>) -> PyResult<()> {
        let env = crate::config::env_config(config)?;
        let mine = self.file.policies[0].space;
        if env.space != mine {
            return Err(PyValueError::new_err(format!(
                "the policy observes {:?} but the environment gives {:?}",
                mine, env.space
            )));
        }
        if self.file.policies.len() > 1 && self.file.policies.len() != env.modules() {
            return Err(PyValueError::new_err(format!(
                "the policy is distributed over {} modules but the environment's robot has {}",
                self.file.policies.len(),
                env.modules()
            )));
        }
        Ok(())
    }

    /// Test runs of the policy in its own world (`srmr eval`'s): a dict of
    /// arrays `reward`, `stuck`, `frozen` (and `success` for goals and
    /// shapes).
    #[pyo3(signature = (runs=None, seed=0))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        runs: Option<u64>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut protocol = self.file.config.test;
        if let Some(runs) = runs {
            if runs == 0 || runs > srmr_learn::MAX_RUNS {
                return Err(PyValueError::new_err(format!(
                    "runs must be from 1 to {}",
                    srmr_learn::MAX_RUNS
                )));
            }
            protocol.runs = runs;
        }
        let world = self.file.config.world();
        let policies = self.file.policies.clone();
        let results = py.detach(|| test_policies(&policies, &world, &protocol, seed));
        let d = PyDict::new(py);
        d.set_item(
            "reward",
            PyArray1::from_vec(py, results.iter().map(|r| r.reward).collect()),
        )?;
        d.set_item(
            "stuck",
            PyArray1::from_vec(py, results.iter().map(|r| r.stuck).collect()),
        )?;
        d.set_item(
            "frozen",
            PyArray1::from_vec(py, results.iter().map(|r| r.frozen).collect()),
        )?;
        if results.iter().any(|r| r.success.is_some()) {
            let s = results
                .iter()
                .map(|r| r.success.unwrap_or(f64::NAN))
                .collect();
            d.set_item("success", PyArray1::from_vec(py, s))?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let c = &self.file.config;
        format!(
            "Policy({:?} {:?}, {} modules, {} policies, {} observation bits, seed {})",
            c.learner,
            c.mode,
            c.modules,
            self.file.policies.len(),
            self.bits(),
            self.file.seed
        )
    }
}

/// Runs a learning trial (`srmr train`'s) with the GIL released; calls
/// `progress(episodes_done, total)` every `every` episodes. Returns the
/// policy and the learning curve as a dict of arrays.
#[pyfunction]
#[pyo3(signature = (config, seed=0, progress=None, every=100, file=None))]
pub fn train<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyDict>,
    seed: u64,
    progress: Option<Py<PyAny>>,
    every: u64,
    file: Option<(String, String)>,
) -> PyResult<(Policy, Bound<'py, PyDict>)> {
    let file = file.as_ref().map(|(n, t)| (n.as_str(), t.as_str()));
    let config = crate::config::learn_config(config, file)?;
    let world = config.world();
    let total = config.total_episodes();
    let every = every.max(1);
    let mut failure: Option<PyErr> = None;
    let trained = py.detach(|| {
        learn(&config, &world, seed, |point| {
            let done = point.episode + 1;
            if let Some(f) = &progress {
                if failure.is_none() && (done % every == 0 || done == total) {
                    Python::attach(|py| {
                        if let Err(e) = f.call1(py, (done, total)) {
                            failure = Some(e);
                        }
                    });
                }
            }
        })
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let curve = PyDict::new(py);
    let c = &trained.curve;
    curve.set_item(
        "episode",
        PyArray1::from_vec(py, c.iter().map(|p| p.episode).collect()),
    )?;
    curve.set_item(
        "reward",
        PyArray1::from_vec(py, c.iter().map(|p| p.reward).collect()),
    )?;
    curve.set_item(
        "alpha",
        PyArray1::from_vec(py, c.iter().map(|p| p.alpha).collect()),
    )?;
    curve.set_item(
        "beta",
        PyArray1::from_vec(py, c.iter().map(|p| p.beta).collect()),
    )?;
    curve.set_item(
        "modules",
        PyArray1::from_vec(py, c.iter().map(|p| p.modules as u64).collect()),
    )?;
    let file = PolicyFile::new(config, seed, trained.policies);
    Ok((Policy { file }, curve))
}
