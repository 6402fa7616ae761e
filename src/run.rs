//! Setting up runs from the shared command-line options.

use crate::cli::RunArgs;
use crate::controller::Chosen;
use anyhow::{anyhow, bail, Result};
use srmr_lattice::limits::MAX_STEPS;
use srmr_lattice::{Cell, Episode, Robot, Shape, Terrain, World};

/// The validated world (start robot, obstacles, task) and episode of
/// `--modules/--shape`, `--world`, `--task`, `--steps`, `--order`, with
/// defaults from the policy file when there is one.
#[derive(Clone, Debug)]
pub struct RunConfig {
    pub world: World,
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
        let terrain = match &args.world.world {
            Some(spec) => crate::world::terrain(spec)?,
            None => learned.map(|c| c.world.clone()).unwrap_or_default(),
        };
        let task = match &args.world.task {
            Some(spec) => crate::world::task(spec)?,
            None => learned.map(|c| c.task.clone()).unwrap_or_default(),
        };
        let shape = args.shape.as_deref().map(Shape::read).transpose()?;
        let pairs = |cells: &[Cell]| cells.iter().map(|c| [c.x, c.y]).collect::<Vec<_>>();
        let terrain = match (&shape, terrain) {
            (Some(s), Terrain::Flat) => Terrain::of_shape(&s.clone().into_robot()),
            // The terrain around the shape's robot, with the shape's own `X` cells.
            (Some(s), t) => {
                let east = s.cells().iter().map(|c| c.x).max().unwrap_or(0);
                let mut cells = t.obstacles(east).map_err(|e| anyhow!("{e}"))?;
                cells.extend_from_slice(s.obstacles());
                Terrain::Cells {
                    cells: pairs(&cells),
                    start: Some(pairs(s.cells())),
                }
            }
            (None, t) => t,
        };
        let block = match (terrain.start(), args.modules) {
            (Some(cells), Some(n)) if n != cells.len() => bail!(
                "--modules {n}: the world's start robot has {} modules",
                cells.len()
            ),
            (Some(cells), _) => cells,
            (None, Some(n)) => Robot::block(n)
                .map_err(|e| anyhow!("--modules {n}: {e}"))?
                .cells()
                .to_vec(),
            // A policy file's robot, checked when it was read.
            (None, None) => srmr_lattice::block_cells(learned.map_or(15, |c| c.modules)),
        };
        let world = World::new(&terrain, &task, block).map_err(|e| anyhow!("{e}"))?;
        let robot = &world.start;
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
            world,
            episode: Episode { steps, order },
            seed: args.seed,
            permute: per_module.is_some(),
        })
    }
}
