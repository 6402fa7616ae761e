//! `_srmr.Policy` (a policy file, 2D or 3D: its policies and the config
//! and seed that learned them) and `_srmr.train`.

use crate::arrays::{modules_from, observations_from};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srmr_learn::{
    test_cube_runs, test_policies, train as learn, train_cubes, CubePolicy, CubePolicyFile,
    PolicyFile, Representation, SupportKind, TestRun,
};
use std::io::Write;

#[pyclass(module = "srmr._srmr")]
#[derive(Clone)]
pub struct Policy {
    file: Kind,
}

/// A 2D policy file, or a 3D one with its policies ready to act.
#[derive(Clone)]
enum Kind {
    Squares(PolicyFile),
    Cubes(CubePolicyFile, Vec<CubePolicy>),
}

/// A message for what 3D policies do not do yet.
fn not_3d(what: &str) -> PyErr {
    PyValueError::new_err(format!("{what}: 2D policies only, so far (this one is 3D)"))
}

impl Policy {
    fn squares(file: PolicyFile) -> Policy {
        Policy {
            file: Kind::Squares(file),
        }
    }

    fn cubes(file: CubePolicyFile) -> Policy {
        let policies = file.policies();
        Policy {
            file: Kind::Cubes(file, policies),
        }
    }

    /// Reads policy-file JSON of either model (a 3D file's config says
    /// `dimensions = 3`).
    fn parse(text: &str, name: &str) -> PyResult<Policy> {
        let is_3d = serde_json::from_str::<serde_json::Value>(text)
            .is_ok_and(|v| v["config"]["dimensions"] == 3);
        if !is_3d {
            return PolicyFile::parse(text, name)
                .map(Policy::squares)
                .map_err(|e| PyValueError::new_err(e.to_string()));
        }
        let file: CubePolicyFile = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("{name}: not a 3D policy file: {e}")))?;
        file.check()
            .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        Ok(Policy::cubes(file))
    }

    /// Policies in the file.
    fn count(&self) -> usize {
        match &self.file {
            Kind::Squares(f) => f.policies.len(),
            Kind::Cubes(_, p) => p.len(),
        }
    }

    fn config(&self) -> &srmr_learn::LearnConfig {
        match &self.file {
            Kind::Squares(f) => &f.config,
            Kind::Cubes(f, _) => &f.config,
        }
    }

    fn text(&self) -> String {
        match &self.file {
            Kind::Squares(f) => f.to_json(),
            Kind::Cubes(f, _) => f.to_json(),
        }
    }

    /// Actions of the model: 9, or 19 in 3D.
    fn actions(&self) -> usize {
        match &self.file {
            Kind::Squares(_) => 9,
            Kind::Cubes(..) => srmr_cubes::Action::COUNT,
        }
    }

    /// `f(policy k, observation)` for every row, as action indices or
    /// probabilities.
    fn per_row<T>(
        &self,
        rows: &[usize],
        owners: &[usize],
        squares: impl Fn(&srmr_learn::Policy, usize) -> T,
        cubes: impl Fn(&CubePolicy, u32) -> T,
    ) -> Vec<T> {
        rows.iter()
            .zip(owners)
            .map(|(&o, &k)| match &self.file {
                Kind::Squares(f) => squares(&f.policies[k], o),
                Kind::Cubes(_, p) => cubes(&p[k], o as u32),
            })
            .collect()
    }

    /// Which policy acts for each observation row: the one shared policy,
    /// or (distributed) `modules[r]`'s, by default row `r mod M`, the layout
    /// of a robot's modules (and of `VecEnv` rows).
    fn owners(&self, rows: usize, modules: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<usize>> {
        let m = self.count();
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
        match &self.file {
            Kind::Squares(f) => f.policies[0].space.size().trailing_zeros() as usize,
            // The 18 cells, and the support bit when the policy reads it.
            Kind::Cubes(_, p) => 18 + usize::from(p[0].space.support != SupportKind::None),
        }
    }
}

#[pymethods]
impl Policy {
    /// Reads a policy file written by `srmr train` (or `Policy.save`),
    /// 2D or 3D (`srmr train --dimensions 3`).
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Policy> {
        let text = srmr_lattice::InputError::read(&path, srmr_lattice::limits::MAX_JSON_BYTES)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Policy::parse(&text, &path.display().to_string())
    }

    /// Parses policy-file JSON.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Policy> {
        Policy::parse(text, "<json>")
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
        if config.dimensions == 3 {
            return Err(not_3d("from_theta"));
        }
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
        Ok(Policy::squares(file))
    }

    fn to_json(&self) -> String {
        self.text()
    }

    /// Writes the policy file (whole or not at all), as `srmr train --out` does.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        let os = |e: std::io::Error| PyOSError::new_err(format!("{}: {e}", path.display()));
        let mut temp = tempfile::NamedTempFile::new_in(&dir).map_err(os)?;
        temp.write_all(self.text().as_bytes()).map_err(os)?;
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
        self.count() > 1
    }

    /// Policies in the file: 1, or one per module.
    #[getter(count)]
    fn policy_count(&self) -> usize {
        self.count()
    }

    /// 2 or 3.
    #[getter]
    fn dimensions(&self) -> u8 {
        self.config().dimensions
    }

    /// Actions of the model: 9, or 19 in 3D.
    #[getter(actions)]
    fn action_count(&self) -> usize {
        self.actions()
    }

    #[getter]
    fn seed(&self) -> u64 {
        match &self.file {
            Kind::Squares(f) => f.seed,
            Kind::Cubes(f, _) => f.seed,
        }
    }

    #[getter]
    fn tabular(&self) -> bool {
        match &self.file {
            Kind::Squares(f) => matches!(f.policies[0].representation, Representation::Tabular),
            Kind::Cubes(_, p) => p[0].features.is_none(),
        }
    }

    /// The config that learned it, as JSON.
    fn config_json(&self) -> String {
        serde_json::to_string(self.config()).expect("a config serializes")
    }

    /// The parameters of policy `k`, `[rows, 9]`.
    #[pyo3(signature = (k=0))]
    fn theta<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let Kind::Squares(file) = &self.file else {
            return Err(not_3d(
                "theta (a 3D policy keeps rows only for the observations met)",
            ));
        };
        let p = file.policies.get(k).ok_or_else(|| {
            PyValueError::new_err(format!(
                "policy {k} is not in the file (0..{})",
                file.policies.len()
            ))
        })?;
        PyArray1::from_slice(py, &p.theta).reshape([p.theta.len() / 9, 9])
    }

    /// `pi(a | o)` for observation bits `obs` (`[k]` or `[N, k]`): `[N, 9]`
    /// (`[N, 19]` in 3D).
    #[pyo3(signature = (obs, modules=None))]
    fn probabilities<'py>(
        &self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
        modules: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = observations_from(obs, self.bits())?;
        let owners = self.owners(rows.len(), modules)?;
        let flat: Vec<f64> = self
            .per_row(
                &rows,
                &owners,
                |p, o| p.probabilities(o).to_vec(),
                |p, o| p.probabilities(o).to_vec(),
            )
            .concat();
        PyArray1::from_vec(py, flat).reshape([rows.len(), self.actions()])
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
            .map(|((&o, &k), &u)| match &self.file {
                Kind::Squares(f) => f.policies[k].draw(o, u).index() as i64,
                Kind::Cubes(_, p) => p[k].draw(o as u32, u).index() as i64,
            })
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
        let actions = self.per_row(
            &rows,
            &owners,
            |p, o| p.greedy(o).index() as i64,
            |p, o| p.greedy(o).index() as i64,
        );
        Ok(PyArray1::from_vec(py, actions))
    }

    /// Whether the environment keywords give the observation space this
    /// policy reads (else a `ValueError` saying how they differ).
    fn check_space(&self, config: &Bound<'_, PyDict>) -> PyResult<()> {
        let modules = match (&self.file, crate::config::env_config(config)?) {
            (Kind::Squares(file), srmr_env::AnyConfig::Squares(env)) => {
                let mine = file.policies[0].space;
                if env.space != mine {
                    return Err(PyValueError::new_err(format!(
                        "the policy observes {:?} but the environment gives {:?}",
                        mine, env.space
                    )));
                }
                env.modules()
            }
            (Kind::Cubes(_, p), srmr_env::AnyConfig::Cubes(env)) => {
                if p[0].space != env.space {
                    return Err(PyValueError::new_err(format!(
                        "the policy observes {:?} but the environment gives {:?}",
                        p[0].space, env.space
                    )));
                }
                if env.corners {
                    return Err(PyValueError::new_err(
                        "the policy observes 18 bits but the environment gives 26 (corners=True)",
                    ));
                }
                env.modules()
            }
            (Kind::Squares(_), _) => {
                return Err(PyValueError::new_err(
                    "the policy is 2D but the environment is 3D (dimensions=3)",
                ))
            }
            (Kind::Cubes(..), _) => {
                return Err(PyValueError::new_err(
                    "the policy is 3D but the environment is 2D: give dimensions=3",
                ))
            }
        };
        if self.count() > 1 && self.count() != modules {
            return Err(PyValueError::new_err(format!(
                "the policy is distributed over {} modules but the environment's robot has {modules}",
                self.count(),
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
        let mut protocol = self.config().test;
        if let Some(runs) = runs {
            if runs == 0 || runs > srmr_learn::MAX_RUNS {
                return Err(PyValueError::new_err(format!(
                    "runs must be from 1 to {}",
                    srmr_learn::MAX_RUNS
                )));
            }
            protocol.runs = runs;
        }
        let results: Vec<TestRun> = match &self.file {
            Kind::Squares(file) => {
                let world = file.config.world();
                let policies = file.policies.clone();
                py.detach(|| test_policies(&policies, &world, &protocol, seed))
            }
            Kind::Cubes(file, policies) => {
                let start = file.config.cube_start();
                let task =
                    srmr_learn::cube_task(&file.config.task).map_err(PyValueError::new_err)?;
                py.detach(|| test_cube_runs(Some(policies), &start, &task, &protocol, seed))
            }
        };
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
        let c = self.config();
        format!(
            "Policy({:?} {:?}, {}D, {} modules, {} policies, {} observation bits, seed {})",
            c.learner,
            c.mode,
            c.dimensions,
            c.modules,
            self.count(),
            self.bits(),
            self.seed()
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
    if config.dimensions == 3 {
        return train_3d(py, config, seed, progress);
    }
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
    Ok((Policy::squares(file), curve))
}

/// A 3D trial (`srmr_learn::train_cubes`, as `srmr train --dimensions 3`);
/// `progress` is called once, at the end (the 3D learner reports none).
fn train_3d<'py>(
    py: Python<'py>,
    config: srmr_learn::LearnConfig,
    seed: u64,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Policy, Bound<'py, PyDict>)> {
    let trained = py.detach(|| train_cubes(&config, seed));
    let total = config.total_episodes();
    if let Some(f) = progress {
        f.call1(py, (total, total))?;
    }
    let (alpha, beta) = (config.alpha(), config.beta());
    let episodes = 0..trained.curve.len() as u64;
    let curve = PyDict::new(py);
    curve.set_item(
        "episode",
        PyArray1::from_vec(py, episodes.clone().collect()),
    )?;
    curve.set_item("reward", PyArray1::from_slice(py, &trained.curve))?;
    curve.set_item(
        "alpha",
        PyArray1::from_vec(py, episodes.clone().map(|e| alpha.at(e)).collect()),
    )?;
    curve.set_item(
        "beta",
        PyArray1::from_vec(py, episodes.clone().map(|e| beta.at(e)).collect()),
    )?;
    curve.set_item(
        "modules",
        PyArray1::from_vec(py, episodes.map(|_| config.modules as u64).collect()),
    )?;
    let file = CubePolicyFile::new(config, seed, &trained.policies);
    Ok((Policy::cubes(file), curve))
}
