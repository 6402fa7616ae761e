//! Experiments: the paper's catalogue, sweeps that survive interruption,
//! statistics and the report.
//!
//! - [`Experiment`]: one `experiments/*.toml` file (conditions, trials,
//!   tests, the paper's claims), checked at a [`Scale`].
//! - [`plan`] turns experiments into [`Job`]s (one per distinct trial);
//!   [`run`] runs them in parallel, writing each [`TrialRecord`] atomically
//!   as it ends, skipping those already there.
//! - [`store::open`] refuses a results directory made by another version,
//!   scale or experiment definition.
//! - [`report::write`] builds `report.md` and its figures from whatever
//!   trials are present, skipping (and naming) trial files that are not
//!   their trial.
//! - [`adapt::run`]: an adaptation trial's three arms (keep learning,
//!   freeze, from scratch) and their measures (`docs/adapt.md`).
//! - [`shards`]: a directory filled by many jobs at once: the plan each
//!   was given, claims on the shards being run, and [`shards::status`].
//! - [`files`]: outputs written atomically, all at once, and abandoned
//!   cleanly on Ctrl-C.

pub mod adapt;
pub mod catalogue;
mod diagnosis;
pub mod files;
mod films;
pub mod paper;
pub mod report;
pub mod sensitivity;
pub mod shards;
pub mod store;
pub mod sweep;
pub mod tuning;

pub use catalogue::{read_catalogue, Condition, Experiment, Part, Scale, Subject, Test, View};
pub use report::ReportSummary;
pub use store::TrialProblem;
pub use store::{Manifest, TrialRecord};
pub use sweep::{pilot_jobs, plan, run, Job, RunSummary, Skipped};
pub use tuning::Tuning;
