//! `_srmr.CubeSession`: one 3D robot's episode, with `Session`'s methods
//! (the core of `srmr.env` and `srmr.parallel_env` with `dimensions=3`);
//! and `cube_episode`, srmr-cubes' own episode loop, to check them against.

use crate::arrays::{cube_actions_from, cube_cells_array, CUBE_ACTIONS};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srmr_cubes::{Action, Controller, Episode, Observer, Turn};
use srmr_env::{AnyConfig, CubeConfig};
use std::sync::Arc;

#[pyclass(module = "srmr._srmr")]
pub struct CubeSession {
    inner: srmr_env::CubeSession,
    /// Scratch for parallel steps.
    actions: Vec<Action>,
    camera: srmr_env::render::CubeCamera,
}

impl CubeSession {
    pub fn of(config: CubeConfig, seed: u64) -> CubeSession {
        CubeSession {
            inner: srmr_env::CubeSession::new(Arc::new(config), seed),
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

fn cube_config(config: &Bound<'_, PyDict>) -> PyResult<CubeConfig> {
    match crate::config::env_config(config)? {
        AnyConfig::Cubes(c) => Ok(c),
        AnyConfig::Squares(_) => Err(PyValueError::new_err(
            "a CubeSession is 3D: give dimensions=3",
        )),
    }
}

fn action(action: i64) -> PyResult<Action> {
    usize::try_from(action)
        .ok()
        .and_then(Action::from_index)
        .ok_or_else(|| {
            PyValueError::new_err(format!("action {action} is not an action ({CUBE_ACTIONS})"))
        })
}

#[pymethods]
impl CubeSession {
    /// A 3D session from environment keywords (`dimensions=3`), seeded.
    #[new]
    fn new(config: &Bound<'_, PyDict>, seed: u64) -> PyResult<CubeSession> {
        Ok(CubeSession::of(cube_config(config)?, seed))
    }

    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) {
        self.inner.reset(seed);
        self.camera.clear();
    }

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

    /// Actions of the model: 19.
    #[getter]
    fn actions(&self) -> usize {
        Action::COUNT
    }

    #[getter]
    fn dimensions(&self) -> usize {
        3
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

    /// The observation of `module` as a number (bit `k` for bit `k`).
    fn observe_index(&self, module: usize) -> PyResult<u32> {
        Ok(self.inner.observe(self.module(module)?))
    }

    /// The action mask of `module` (int8 0/1, 19 actions).
    fn mask<'py>(&mut self, py: Python<'py>, module: usize) -> PyResult<Bound<'py, PyArray1<i8>>> {
        let module = self.module(module)?;
        let bits = self.inner.mask(module).0;
        Ok(PyArray1::from_vec(
            py,
            (0..Action::COUNT).map(|a| (bits >> a & 1) as i8).collect(),
        ))
    }

    /// The current module takes `action` (0..19): returns (the module,
    /// whether the move failed, whether the step ended).
    fn act(&mut self, action_index: i64) -> PyResult<(usize, bool, bool)> {
        let a = action(action_index)?;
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
        cube_actions_from(actions, n, &mut self.actions)?;
        let mut failed = vec![false; n];
        self.inner.step(&self.actions, &mut failed);
        Ok(PyArray1::from_vec(py, failed))
    }

    fn rewards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.rewards())
    }

    /// The episode's reward so far: (the mean East displacement, each module's).
    fn episode_reward<'py>(&self, py: Python<'py>) -> (f64, Bound<'py, PyArray1<f64>>) {
        let (robot, modules) = self.inner.episode_rewards();
        (robot, PyArray1::from_vec(py, modules))
    }

    /// None: rolling East has no success measure.
    fn success(&self) -> Option<f64> {
        None
    }

    /// Module cells, `[x, y, z]` rows.
    fn cells<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i32>>> {
        cube_cells_array(py, self.inner.robot().cells())
    }

    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i32>>> {
        cube_cells_array(py, self.inner.robot().obstacles())
    }

    fn order<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, self.inner.order().iter().map(|&m| m as u64).collect())
    }

    fn render_ansi(&self) -> String {
        srmr_env::render::cube_ansi(&self.inner)
    }

    /// The robot now in RGB (isometric), in a window covering the start
    /// block and every position rendered since.
    fn render_rgb<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (h, w, bytes) = self
            .camera
            .rgb(&self.inner)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        PyArray1::from_vec(py, bytes).reshape([h, w, 3])
    }

    /// The environment's learning config (`dimensions = 3`) as JSON.
    fn config_json(&self) -> String {
        serde_json::to_string(&self.inner.config().learn).expect("a config serializes")
    }
}

/// Plays recorded actions, one a turn in order (NOP once they run out).
struct Replay<'a>(std::slice::Iter<'a, Action>);

impl Controller for Replay<'_> {
    fn choose<R: rand::Rng + ?Sized>(&mut self, _: &Turn<'_>, _: &mut R) -> Action {
        self.0.next().copied().unwrap_or(Action::NOP)
    }
}

/// Which module took each turn.
struct Modules(Vec<u64>);

impl Observer for Modules {
    fn turn(
        &mut self,
        _t: usize,
        module: usize,
        _a: Action,
        _from: srmr_cubes::Cell,
        _to: srmr_cubes::Cell,
    ) {
        self.0.push(module as u64);
    }
}

/// What `cube_episode` returns: the cells, the failed moves, the turns' modules.
type Replayed<'py> = (Bound<'py, PyArray2<i32>>, u64, Bound<'py, PyArray1<u64>>);

/// srmr-cubes' own episode loop (`srmr_cubes::Episode::run`, the one the
/// learners use) on the config's start block, its turn orders from
/// `stream(seed, 0)`, the turns taking `actions` in order: returns (the
/// cells at the end, the failed moves, the module of every turn). The
/// environments are checked against it.
#[pyfunction]
pub fn cube_episode<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyDict>,
    seed: u64,
    actions: &Bound<'py, PyAny>,
) -> PyResult<Replayed<'py>> {
    let config = cube_config(config)?;
    let n = actions.len()?;
    let mut recorded = Vec::new();
    cube_actions_from(actions, n, &mut recorded)?;
    let mut robot = config.start.clone();
    let episode = Episode {
        steps: config.steps,
        order: config.order,
    };
    let mut modules = Modules(Vec::new());
    let result = episode.run(
        &mut robot,
        &mut Replay(recorded.iter()),
        &mut srmr_lattice::stream(seed, 0),
        &mut modules,
    );
    Ok((
        cube_cells_array(py, robot.cells())?,
        result.failed,
        PyArray1::from_vec(py, modules.0),
    ))
}
