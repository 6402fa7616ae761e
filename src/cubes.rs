//! Where a 3D policy runs (`srmr eval` and `srmr play` with a 3D policy
//! file): its own start robot, the block of `--modules`, a 3D shape file
//! given by `--world` or `--shape`, or a 2D terrain generator extruded
//! across `y` (`--world step:height=1`); under the policy's task or
//! `--task` (`docs/cubes.md` K13); turns shuffled.

use crate::cli::RunArgs;
use anyhow::{bail, Result};
use srmr_cubes::Robot;
use srmr_lattice::Task;
use srmr_learn::{CubePolicyFile, Mode};

/// The start robot of a 3D policy's runs and their task (`--task`, or
/// the policy's), checked against the options.
pub fn start(r: &RunArgs, file: &CubePolicyFile) -> Result<(Robot, Task)> {
    if r.order.is_some() {
        bail!("a 3D policy runs with shuffled turns: --order is for 2D");
    }
    let task = match &r.world.task {
        Some(spec) => srmr_learn::cube_task(&crate::world::task(spec)?)
            .map_err(|e| anyhow::anyhow!("--task {spec}: {e}"))?,
        None => srmr_learn::cube_task(&file.config.task).expect("a checked policy file"),
    };
    let spec = match (&r.shape, &r.world.world) {
        (Some(_), Some(_)) => bail!("give a 3D world by --world or --shape, not both"),
        (Some(path), None) => Some(path.display().to_string()),
        (None, spec) => spec.clone(),
    };
    let robot = match (spec, r.modules) {
        (Some(_), Some(_)) => bail!("--modules: the 3D shape file gives the robot"),
        (Some(spec), None) => match crate::world::cube_shape(&spec)? {
            Some(shape) => shape.into_robot(),
            None => {
                // A terrain generator, extruded across y about the policy's start.
                let config = srmr_learn::LearnConfig {
                    world: crate::world::terrain(&spec)?,
                    ..file.config.clone()
                };
                match srmr_learn::check_cubes(&config) {
                    Ok(()) => config.cube_start(),
                    Err(e) => bail!("--world {spec}: {e}"),
                }
            }
        },
        (None, Some(n)) => match Robot::block(n) {
            Ok(robot) => robot,
            Err(e) => bail!("--modules {n}: {e}"),
        },
        (None, None) => file.config.cube_start(),
    };
    if file.config.mode == Mode::Distributed && robot.len() != file.config.modules {
        bail!(
            "a distributed 3D policy has one policy per module ({}); this robot has {}",
            file.config.modules,
            robot.len()
        );
    }
    Ok((robot, task))
}
