//! srmr's model as an environment for agents outside srmr (the Python
//! package's core, in plain Rust so that `cargo test` checks it).
//!
//! - [`EnvConfig`]: the world, `T` steps, turn order, observation space,
//!   reward mode ([`srmr_learn::Mode`]), [`MaskKind`] and [`RewardTiming`],
//!   read from the keys of a `srmr train` config ([`EnvConfig::from_table`]).
//! - [`Session`]: one robot's episode driven from outside, a turn at a time
//!   ([`Session::act`], the AEC view: each move changes what later modules
//!   see) or a time step at a time ([`Session::step`], the parallel view:
//!   every module chooses from the step's first observations). Turn orders
//!   come from `stream(seed, 0)` as in `srmr play --seed`.
//! - [`Batch`]: many sessions stepped across threads into the caller's
//!   arrays, with same-step autoreset (the Python `VecEnv`).
//! - [`render`]: the robot as text, or RGB pixels through a [`render::Camera`]
//!   that keeps an episode's pictures in one growing window.
//! - 3D (`docs/cubes.md`): [`AnyConfig`] reads the `dimensions` key; a
//!   [`CubeConfig`] runs [`CubeSession`]s (the same turns, steps, masks
//!   and rewards over the 19 actions and 18-bit observations) and
//!   `Batch<CubeSession>` ([`Batch::cubes`]); [`Model`] is what a batch steps.
//!
//! ```
//! use srmr_env::{EnvConfig, Session};
//! use srmr_lattice::Action;
//! use std::sync::Arc;
//!
//! let config = Arc::new(EnvConfig::default()); // the paper's 15 modules, T = 50
//! let mut session = Session::new(config, 7);
//! let mut turns = 0;
//! while let Some(module) = session.current() {
//!     // Slide East when the mask says it executes, else wait.
//!     let east = session.mask(module).contains(Action::E);
//!     session.act(if east { Action::E } else { Action::Nop });
//!     turns += 1;
//! }
//! assert_eq!(turns, 15 * 50);
//! assert!(session.robot().is_valid());
//! ```

mod batch;
mod config;
mod cube_config;
mod cube_session;
mod model;
pub mod render;
mod session;

pub use batch::{Batch, Outputs};
pub use config::{EnvConfig, MaskKind, RewardTiming, ENV_KEYS, LEARN_KEYS};
pub use cube_config::{AnyConfig, CubeConfig, CUBE_KEYS};
pub use cube_session::{CubeSession, CubeTurn};
pub use model::Model;
pub use session::{Session, TurnOutcome};
