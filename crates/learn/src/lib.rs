//! Policies and learners for the srmr lattice (`SPEC.md` sections 7 and 9).
//!
//! - [`Policy`]: Boltzmann over allowed actions, [`Representation::Tabular`]
//!   (GAPS) or [`Representation::LogLinear`] over feature masks (LLGAPS);
//!   [`ObservationSpace`] picks Moore or extended observations, the support
//!   bit and pre-screening.
//! - [`Gaps`]: centralized or distributed GAPS/LLGAPS updates from
//!   per-episode [`Counts`]; [`TdLearner`]: the Q-learning and Sarsa baselines.
//! - [`LearnConfig`]: a trial's configuration with the paper's defaults;
//!   [`train`] runs a trial (IGAPS stages, partial policy, schedules) and
//!   returns the policies and the learning curve; [`PolicyFile`] stores them.
//! - [`AdaptPlan`], [`run_keep`], [`Fork`] and [`measure`]: learning while
//!   modules fail, leave or join and the world or task changes
//!   (`docs/adapt.md`), with the keep, freeze and scratch arms.
//! - [`test_policies`] / [`test_runs`]: test runs with reward, stuck and frozen.
//! - Statistics for reports (`SPEC.md` section 10): [`mean`], [`sd`],
//!   [`standard_error`], [`bootstrap_ci`], [`welch_t_test`],
//!   [`mann_whitney_u`], and learning curves with [`moving_average`],
//!   [`block_means`] and [`smoothed_mean_curve`].
//!
//! ```
//! use srmr_learn::{test_policies, train, LearnConfig};
//!
//! let config = LearnConfig { modules: 4, episodes: 200, steps: 20, ..LearnConfig::default() }
//!     .resolve()
//!     .unwrap();
//! let world = config.world(); // the start block on flat ground, East locomotion
//! let trained = train(&config, &world, 7, |_| {});
//! assert_eq!(trained.curve.len(), 200);
//! let runs = test_policies(&trained.policies, &world, &config.test, 1);
//! assert_eq!(runs.len(), 10);
//! ```

mod adapt;
mod any_controller;
mod config;
mod cube_films;
mod cubes;
mod distill;
mod evaluate;
mod features;
mod file;
mod gaps;
mod policy;
mod prefetch;
mod sampling;
mod schedule;
mod softmax;
mod space;
mod stats;
mod td;
mod trial;

pub use adapt::{
    level, measure, run_keep, AdaptPlan, AdaptSettings, ArmCurve, ArmKind, ArmMeasure,
    ChangeMeasure, Film, Fork, Planned, Regime,
};
pub use any_controller::AnyController;
pub use config::{complete_schedules, MAX_EPISODES, MAX_MAGNITUDE, MAX_RUNS, MAX_WORLD_MODULES};
pub use config::{
    ConfigError, Incremental, Init, LearnConfig, Learner, Mode, ObservationKind, SupportKind,
    TestProtocol,
};
pub use cube_films::{cube_films, CubeFilm, CubeFilmFrame};
pub use cubes::{
    check_cubes, cube_masks, cube_rewards, cube_task, mirror_observation, run_cubes,
    test_cube_runs, test_cubes, train_cubes, CubePolicy, CubePolicyController, CubePolicyFile,
    CubePolicyRecord, CubeRun, CubeSpace, CubeTrained, CubeWorld, Features, EXTRUSION_MARGIN,
    SUPPORT_BIT,
};
pub use distill::{distill, distill_with, Distilled, DistilledRule};
pub use evaluate::{
    advance_windows, is_recurrent, is_stuck, mean_sd, test_policies, test_run, test_runs,
    PolicyController, TestRun,
};
/// The constants of srmr's `e^x` (`softmax.rs`), for ports that must give
/// its bits (the C export).
pub mod exp {
    pub use crate::softmax::{INV_FACTORIAL, LN2_HI, LN2_LO, LOG2_E, MIN, SHIFT};
}
pub use features::{extended_masks, indicator_masks, standard_masks, Mask};
pub use file::PolicyFile;
pub use gaps::{add_trace, Counts, Gaps};
pub use policy::MAX_PARAMETERS;
pub use policy::{policy_for, Policy, Representation};
pub use sampling::{sample, PolicyCache};
pub use schedule::Schedule;
pub use softmax::boltzmann;
pub use space::ObservationSpace;
pub use stats::{
    block_means, bootstrap_ci, mann_whitney_u, mean, moving_average, sd, smoothed_mean_curve,
    standard_error, welch_t_test, SmoothedPoint, TTest,
};
pub use td::{TdKind, TdLearner};
pub use trial::{initial_policy, set_partial_policy, train, train_watched, CurvePoint, Trained};
