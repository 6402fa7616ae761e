//! The `srmr._srmr` extension module: srmr's simulator, learners and
//! policies for Python. The Python package `srmr` (`python/srmr`) wraps it
//! in PettingZoo and Gymnasium conventions.
//!
//! - `Session`: one robot's episode, a turn or a time step at a time;
//!   `CubeSession` the same in 3D; `session()` either, by `dimensions`.
//! - `Batch`: many robots stepped together with the GIL released.
//! - `Policy`: a policy file, its probabilities and draws.
//! - `train`: a learning trial.

use pyo3::prelude::*;

mod arrays;
mod batch;
mod config;
mod cube_session;
mod policy;
mod session;

#[pymodule]
fn _srmr(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<session::Session>()?;
    m.add_class::<cube_session::CubeSession>()?;
    m.add_function(wrap_pyfunction!(session::session, m)?)?;
    m.add_function(wrap_pyfunction!(cube_session::cube_episode, m)?)?;
    m.add_class::<batch::Batch>()?;
    m.add_class::<policy::Policy>()?;
    m.add_function(wrap_pyfunction!(policy::train, m)?)?;
    m.add(
        "ACTIONS",
        srmr_lattice::Action::ALL.map(|a| a.name()).to_vec(),
    )?;
    m.add(
        "CUBE_ACTIONS",
        srmr_cubes::Action::all()
            .map(|a| a.name())
            .collect::<Vec<_>>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
