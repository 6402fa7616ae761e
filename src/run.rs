//! Setting up runs from the shared command-line options.

use crate::cli::RunArgs;
use crate::controller::Chosen;
use anyhow::{anyhow, bail, Result};
use srmr_lattice::limits::MAX_STEPS;
use srmr_lattice::{Episode, Robot, Shape};

/// The validated robot and episode of `--modules/--shape`, `--steps`,
/// `--order`, with defaults from the policy file when there is one.
#[derive(Clone, Debug)]
pub struct RunConfig {
    pub robot: Robot,
    pub episode: Episode,
    pub seed: u64,
    /// Modules are permuted over the start cells (distributed policies).
    pub permute: bool,
}

impl RunConfig {
    pub fn from_args(args: &RunArgs, chosen: &Chosen) -> Result<RunConfig> {
        let learned = chosen.file.as_ref().map(|(_, f)| &f.config);
        let steps = match args.steps {
            Some(0) => bail!("--steps must be at least 1"),
            Some(t) if t > MAX_STEPS => {
                bail!("--steps {t}: at most {MAX_STEPS} (srmr's limit of steps a run)")
            }
            Some(t) => t,
            // A policy file's test length, checked when it was read.
            None => learned.map_or(50, |c| c.test.steps),
        };
        let robot = match (&args.shape, args.modules) {
            (Some(path), _) => Shape::read(path)?.into_robot(),
            (None, Some(n)) => Robot::block(n).map_err(|e| anyhow!("--modules {n}: {e}"))?,
            // A policy file's robot, checked when it was read.
            (None, None) => Robot::block(learned.map_or(15, |c| c.modules))?,
        };
        let order = args
            .order
            .or(learned.map(|c| c.test.order))
            .unwrap_or_default();
        let per_module = chosen.controller.policies_per_module();
        if let (Some(n), Some((path, _))) = (per_module, &chosen.file) {
            if n != robot.len() {
                bail!(
                    "{}: the policy file holds {n} distributed policies, one per module, but the robot has {} modules",
                    path.display(),
                    robot.len()
                );
            }
        }
        Ok(RunConfig {
            robot,
            episode: Episode { steps, order },
            seed: args.seed,
            permute: per_module.is_some(),
        })
    }
}
