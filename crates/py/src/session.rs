//! `_srmr.Session`: one robot's episode, a turn or a step at a time (the
//! core of `srmr.env` and `srmr.parallel_env`).

use crate::arrays::{actions_from, cells_array};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srmr_env::AnyConfig;
use srmr_lattice::Action;
use std::sync::Arc;

#[pyclass(module = "srmr._srmr")]
pub struct Session {
    inner: srmr_env::Session,
    /// Scratch for parallel steps.
    actions: Vec<Action>,
    camera: srmr_env::render::Camera,
}

impl Session {
    pub fn of(config: srmr_env::EnvConfig, seed: u64) -> Session {
        Session {
            inner: srmr_env::Session::new(Arc::new(config), seed),
            actions: Vec::new(),
            camera: Default::default(),
        }
    }

    fn module(&self, module: usize) -> PyResult<usize> {
        let n = self.inner.robot().len();
        if module < n {
            Ok(module)
        } else {
            Err(PyIndexError::new_err(format!(
                "module {module} is not in the robot (modules 0..{n})"
            )))
        }
    }
}

#[pymethods]
impl Session {
    /// A 2D session from environment keywords, seeded with `seed` (see
    /// `session()` for either model).
    #[new]
    fn new(config: &Bound<'_, PyDict>, seed: u64) -> PyResult<Session> {
        match crate::config::env_config(config)? {
            AnyConfig::Squares(config) => Ok(Session::of(config, seed)),
            AnyConfig::Cubes(_) => Err(PyValueError::new_err(
                "dimensions=3: a 3D environment is a CubeSession (use session())",
            )),
        }
    }

    /// Actions of the model: 9.
    #[getter]
    fn actions(&self) -> usize {
        9
    }

    #[getter]
    fn dimensions(&self) -> usize {
        2
    }

    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) {
        self.inner.reset(seed);
        self.camera.clear();
    }

    /// The module whose turn it is, or None once the episode is over.
    #[getter]
    fn current(&self) -> Option<usize> {
        self.inner.current()
    }

    #[getter]
    fn t(&self) -> usize {
        self.inner.t()
    }

    #[getter]
    fn over(&self) -> bool {
        self.inner.is_over()
    }

    #[getter]
    fn at_step_start(&self) -> bool {
        self.inner.at_step_start()
    }

    #[getter]
    fn modules(&self) -> usize {
        self.inner.robot().len()
    }

    #[getter]
    fn steps(&self) -> usize {
        self.inner.config().steps
    }

    #[getter]
    fn observation_bits(&self) -> usize {
        self.inner.config().observation_bits()
    }

    #[getter]
    fn failed_moves(&self) -> u64 {
        self.inner.failed_moves()
    }

    /// The observation of `module` as bits, lowest first (uint8 0/1).
    fn observe<'py>(&self, py: Python<'py>, module: usize) -> PyResult<Bound<'py, PyArray1<u8>>> {
        let module = self.module(module)?;
        let mut bits = vec![0u8; self.inner.config().observation_bits()];
        self.inner.write_observation(module, &mut bits);
        Ok(PyArray1::from_vec(py, bits))
    }

    /// The observation index of `module` (the row of a tabular policy).
    fn observe_index(&self, module: usize) -> PyResult<usize> {
        Ok(self.inner.observe(self.module(module)?))
    }

    /// The action mask of `module` (int8 0/1, nine actions).
    fn mask<'py>(&mut self, py: Python<'py>, module: usize) -> PyResult<Bound<'py, PyArray1<i8>>> {
        let module = self.module(module)?;
        let bits = self.inner.mask(module).bits();
        Ok(PyArray1::from_vec(
            py,
            (0..9).map(|a| (bits >> a & 1) as i8).collect(),
        ))
    }

    /// The current module takes `action` (0..9): returns (the module,
    /// whether the move failed, whether the step ended).
    fn act(&mut self, action: i64) -> PyResult<(usize, bool, bool)> {
        let a = usize::try_from(action)
            .ok()
            .and_then(Action::from_index)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "action {action} is not an action (0 = NOP, 1..8 = N, NE, E, SE, S, SW, W, NW)"
                ))
            })?;
        let turn = self
            .inner
            .act(a)
            .ok_or_else(|| PyRuntimeError::new_err("the episode is over; call reset()"))?;
        Ok((turn.module, turn.failed, turn.step_ended))
    }

    /// One time step with one action per module, chosen at its start;
    /// returns which modules' moves failed.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        if !self.inner.at_step_start() {
            return Err(PyRuntimeError::new_err(
                "a parallel step must start a time step (turns were taken in this one)",
            ));
        }
        if self.inner.is_over() {
            return Err(PyRuntimeError::new_err("the episode is over; call reset()"));
        }
        let n = self.inner.robot().len();
        actions_from(actions, n, &mut self.actions)?;
        let mut failed = vec![false; n];
        self.inner.step(&self.actions, &mut failed);
        Ok(PyArray1::from_vec(py, failed))
    }

    /// Each module's reward paid at the end of the last step.
    fn rewards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.rewards())
    }

    /// The task's reward of the episode so far: (the robot's, each module's).
    fn episode_reward<'py>(&self, py: Python<'py>) -> (f64, Bound<'py, PyArray1<f64>>) {
        let r = self.inner.episode_rewards();
        (r.robot, PyArray1::from_vec(py, r.modules))
    }

    /// The task's success measure now (None for locomotion).
    fn success(&self) -> Option<f64> {
        self.inner.success()
    }

    /// Module cells, `[x, y]` rows.
    fn cells<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i32>>> {
        cells_array(py, self.inner.robot().cells())
    }

    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i32>>> {
        cells_array(py, self.inner.robot().obstacles())
    }

    /// This step's turns, in order.
    fn order<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, self.inner.order().iter().map(|&m| m as u64).collect())
    }

    fn render_ansi(&self) -> String {
        srmr_env::render::ansi(&self.inner)
    }

    /// The robot now in RGB, in a window covering the episode's start and
    /// every position rendered since.
    fn render_rgb<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (h, w, bytes) = self
            .camera
            .rgb(&self.inner)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        PyArray1::from_vec(py, bytes).reshape([h, w, 3])
    }

    /// The environment's learning config (its world, task, observation and
    /// mode keys, with the rest at their defaults) as JSON.
    fn config_json(&self) -> String {
        serde_json::to_string(&self.inner.config().learn).expect("a config serializes")
    }
}

/// A session of either model from environment keywords (`dimensions`
/// chooses): a `Session` or a `CubeSession`, with the same methods.
#[pyfunction]
pub fn session(py: Python<'_>, config: &Bound<'_, PyDict>, seed: u64) -> PyResult<Py<PyAny>> {
    Ok(match crate::config::env_config(config)? {
        AnyConfig::Squares(c) => Py::new(py, Session::of(c, seed))?.into_any(),
        AnyConfig::Cubes(c) => {
            Py::new(py, crate::cube_session::CubeSession::of(c, seed))?.into_any()
        }
    })
}
