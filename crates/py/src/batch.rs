//! `_srmr.Batch`: `E` robots stepped together with the GIL released, into
//! arrays allocated once and returned by every call (the core of
//! `srmr.VecEnv`).

use crate::arrays::{actions_from, cube_actions_from};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srmr_env::{AnyConfig, CubeSession, Outputs};
use srmr_lattice::Action;

/// The robots of either model.
enum Robots {
    Squares(srmr_env::Batch),
    Cubes(srmr_env::Batch<CubeSession>),
}

/// `$body` with `$b` the batch of either model.
macro_rules! each {
    ($robots:expr, $b:ident => $body:expr) => {
        match $robots {
            Robots::Squares($b) => $body,
            Robots::Cubes($b) => $body,
        }
    };
}

impl Robots {
    fn len(&self) -> usize {
        each!(self, b => b.len())
    }

    fn modules(&self) -> usize {
        match self {
            Robots::Squares(b) => b.config().modules(),
            Robots::Cubes(b) => b.config().modules(),
        }
    }

    fn bits(&self) -> usize {
        match self {
            Robots::Squares(b) => b.config().observation_bits(),
            Robots::Cubes(b) => b.config().observation_bits(),
        }
    }

    fn steps(&self) -> usize {
        match self {
            Robots::Squares(b) => b.config().steps,
            Robots::Cubes(b) => b.config().steps,
        }
    }

    fn actions(&self) -> usize {
        match self {
            Robots::Squares(_) => 9,
            Robots::Cubes(_) => srmr_cubes::Action::COUNT,
        }
    }
}

/// Module rows of a batch at most (2^24): its arrays take about 50 bytes a
/// row, so under 1 GiB.
const MAX_ROWS: usize = 1 << 24;

#[pyclass(module = "srmr._srmr")]
pub struct Batch {
    inner: Robots,
    /// Turn mode: one module of each robot per call.
    turns: bool,
    obs: Py<PyArray2<u8>>,
    mask: Py<PyArray2<u8>>,
    reward: Py<PyArray1<f32>>,
    terminated: Py<PyArray1<bool>>,
    truncated: Py<PyArray1<bool>>,
    failed: Py<PyArray1<bool>>,
    final_obs: Py<PyArray2<u8>>,
    agent: Py<PyArray1<u32>>,
    sampled: Py<PyArray1<u8>>,
    actions: Vec<Action>,
    cube_actions: Vec<srmr_cubes::Action>,
}

/// The arrays a call returns: obs, mask, reward, terminated, truncated,
/// failed, final_obs, agent.
type Returned<'py> = (
    Bound<'py, PyArray2<u8>>,
    Bound<'py, PyArray2<u8>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray2<u8>>,
    Bound<'py, PyArray1<u32>>,
);

impl Batch {
    /// Rows of the per-agent arrays: `E * M`, or `E` in turn mode.
    fn rows(&self) -> usize {
        let e = self.inner.len();
        if self.turns {
            e
        } else {
            e * self.inner.modules()
        }
    }

    fn returned<'py>(&self, py: Python<'py>) -> Returned<'py> {
        (
            self.obs.bind(py).clone(),
            self.mask.bind(py).clone(),
            self.reward.bind(py).clone(),
            self.terminated.bind(py).clone(),
            self.truncated.bind(py).clone(),
            self.failed.bind(py).clone(),
            self.final_obs.bind(py).clone(),
            self.agent.bind(py).clone(),
        )
    }
}

#[pymethods]
impl Batch {
    #[new]
    #[pyo3(signature = (config, num_envs, seed, threads=0, turns=false))]
    fn new(
        py: Python<'_>,
        config: &Bound<'_, PyDict>,
        num_envs: usize,
        seed: u64,
        threads: usize,
        turns: bool,
    ) -> PyResult<Batch> {
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let config = crate::config::env_config(config)?;
        let (m, k, a) = match &config {
            AnyConfig::Squares(c) => (c.modules(), c.observation_bits(), 9),
            AnyConfig::Cubes(c) => (c.modules(), c.observation_bits(), 19),
        };
        let cells = num_envs
            .checked_mul(m)
            .filter(|&c| c <= MAX_ROWS)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "{num_envs} robots of {m} modules pass srmr's limit of {MAX_ROWS} module rows a batch (about 50 bytes each)"
                ))
            })?;
        let threads_error = |e: &dyn std::fmt::Display| {
            PyRuntimeError::new_err(format!("cannot start threads: {e}"))
        };
        let inner = match config {
            AnyConfig::Squares(c) => Robots::Squares(
                srmr_env::Batch::new(c, num_envs, seed, threads).map_err(|e| threads_error(&e))?,
            ),
            AnyConfig::Cubes(c) => Robots::Cubes(
                srmr_env::Batch::cubes(c, num_envs, seed, threads)
                    .map_err(|e| threads_error(&e))?,
            ),
        };
        let rows = if turns { num_envs } else { cells };
        let mut batch = Batch {
            inner,
            turns,
            obs: PyArray2::zeros(py, [rows, k], false).unbind(),
            mask: PyArray2::zeros(py, [rows, a], false).unbind(),
            reward: PyArray1::zeros(py, cells, false).unbind(),
            terminated: PyArray1::from_vec(py, vec![false; rows]).unbind(),
            truncated: PyArray1::from_vec(py, vec![false; rows]).unbind(),
            failed: PyArray1::from_vec(py, vec![false; rows]).unbind(),
            final_obs: PyArray2::zeros(py, [rows, k], false).unbind(),
            agent: PyArray1::zeros(py, num_envs, false).unbind(),
            sampled: PyArray1::zeros(py, rows, false).unbind(),
            actions: Vec::new(),
            cube_actions: Vec::new(),
        };
        batch.reset(py, None)?;
        Ok(batch)
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    #[getter]
    fn modules(&self) -> usize {
        self.inner.modules()
    }

    #[getter]
    fn observation_bits(&self) -> usize {
        self.inner.bits()
    }

    /// Actions of the model: 9, or 19 in 3D.
    #[getter]
    fn actions(&self) -> usize {
        self.inner.actions()
    }

    #[getter]
    fn steps(&self) -> usize {
        self.inner.steps()
    }

    #[getter]
    fn turns(&self) -> bool {
        self.turns
    }

    /// Resets every robot; returns the arrays (obs and mask hold the first
    /// observations).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Returned<'py>> {
        let (obs, mask, agent) = (
            self.obs.bind(py).clone(),
            self.mask.bind(py).clone(),
            self.agent.bind(py).clone(),
        );
        let mut obs = obs.readwrite();
        let mut mask = mask.readwrite();
        let mut agent = agent.readwrite();
        let (o, k) = (obs.as_slice_mut()?, mask.as_slice_mut()?);
        let agent = agent.as_slice_mut()?;
        let turns = self.turns;
        let (m, kb, na) = (
            self.inner.modules(),
            self.inner.bits(),
            self.inner.actions(),
        );
        let inner = &mut self.inner;
        py.detach(|| {
            each!(inner, inner => {
                if turns {
                    let mut all_obs = vec![0; inner.len() * m * kb];
                    let mut all_mask = vec![0; inner.len() * m * na];
                    inner.reset(seed, &mut all_obs, &mut all_mask);
                    inner.write_turns(agent, o, k);
                } else {
                    inner.reset(seed, o, k);
                }
            })
        });
        for a in [&self.terminated, &self.truncated, &self.failed] {
            a.bind(py).readwrite().as_slice_mut()?.fill(false);
        }
        self.reward.bind(py).readwrite().as_slice_mut()?.fill(0.0);
        Ok(self.returned(py))
    }

    /// Steps every robot with `actions` (`E * M` in step mode, `E` in turn
    /// mode, any integer dtype); returns the arrays, overwritten in place.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<Returned<'py>> {
        let rows = self.rows();
        match self.inner {
            Robots::Squares(_) => actions_from(actions, rows, &mut self.actions)?,
            Robots::Cubes(_) => cube_actions_from(actions, rows, &mut self.cube_actions)?,
        }
        let arrays = self.returned(py);
        let (mut obs, mut mask, mut reward) = (
            arrays.0.readwrite(),
            arrays.1.readwrite(),
            arrays.2.readwrite(),
        );
        let (mut terminated, mut truncated, mut failed) = (
            arrays.3.readwrite(),
            arrays.4.readwrite(),
            arrays.5.readwrite(),
        );
        let (mut final_obs, mut agent) = (arrays.6.readwrite(), arrays.7.readwrite());
        let out = Outputs {
            obs: obs.as_slice_mut()?,
            mask: mask.as_slice_mut()?,
            reward: reward.as_slice_mut()?,
            terminated: terminated.as_slice_mut()?,
            truncated: truncated.as_slice_mut()?,
            failed: failed.as_slice_mut()?,
            final_obs: final_obs.as_slice_mut()?,
        };
        let agent = agent.as_slice_mut()?;
        let turns = self.turns;
        let (inner, squares, cubes) = (&mut self.inner, &self.actions, &self.cube_actions);
        py.detach(|| match inner {
            Robots::Squares(b) if turns => b.turn(squares, agent, out),
            Robots::Squares(b) => b.step(squares, out),
            Robots::Cubes(b) if turns => b.turn(cubes, agent, out),
            Robots::Cubes(b) => b.step(cubes, out),
        });
        drop((obs, mask, reward, terminated, truncated, failed, final_obs));
        Ok(arrays)
    }

    /// A uniformly random legal action for every row of the current mask,
    /// from each robot's own seeded sampler (apart from its turn orders).
    fn sample_actions<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u8>>> {
        let sampled = self.sampled.bind(py).clone();
        {
            let mask = self.mask.bind(py).readonly();
            let mut out = sampled.readwrite();
            let (mask, out) = (mask.as_slice()?, out.as_slice_mut()?);
            let inner = &mut self.inner;
            py.detach(|| each!(inner, b => b.sample_actions(mask, out)));
        }
        Ok(sampled)
    }

    /// Module cells of robot `e`, `[x, y]` rows (`[x, y, z]` in 3D).
    fn cells<'py>(&self, py: Python<'py>, e: usize) -> PyResult<Bound<'py, PyArray2<i32>>> {
        let missing = || {
            PyValueError::new_err(format!(
                "robot {e} is not in the batch (0..{})",
                self.inner.len()
            ))
        };
        match &self.inner {
            Robots::Squares(b) => {
                let s = b.sessions().get(e).ok_or_else(missing)?;
                crate::arrays::cells_array(py, s.robot().cells())
            }
            Robots::Cubes(b) => {
                let s = b.sessions().get(e).ok_or_else(missing)?;
                crate::arrays::cube_cells_array(py, s.robot().cells())
            }
        }
    }
}
