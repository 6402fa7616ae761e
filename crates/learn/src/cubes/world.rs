//! A 3D world in a config (`docs/cubes.md` K11): the start robot's cells
//! among obstacle cells, as a 3D shape file gives them, and 2D terrains
//! extruded across `y`.

use crate::config::LearnConfig;
use serde::{Deserialize, Serialize};
use srmr_cubes::{Cell, CubeShape, Robot};
use srmr_lattice::Terrain;

/// Cells a 2D terrain reaches beyond the start robot on either side in `y`.
pub const EXTRUSION_MARGIN: i32 = 10;

/// `[cubes] start = [[x, y, z], ...], obstacles = [...]`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubeWorld {
    /// The start robot's cells, module by module.
    pub start: Vec<[i32; 3]>,
    /// Obstacle cells. Default: none (flat ground).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<[i32; 3]>,
}

fn cells(list: &[[i32; 3]]) -> Vec<Cell> {
    list.iter().map(|&[x, y, z]| Cell::new(x, y, z)).collect()
}

impl CubeWorld {
    /// The world of a 3D shape file.
    pub fn of_shape(shape: &CubeShape) -> CubeWorld {
        let list = |c: &[Cell]| c.iter().map(|c| [c.x, c.y, c.z]).collect();
        CubeWorld {
            start: list(shape.robot().cells()),
            obstacles: list(shape.robot().obstacles()),
        }
    }

    /// The start robot among the obstacles, checked (`docs/cubes.md` K1).
    pub fn robot(&self) -> Result<Robot, String> {
        Robot::with_obstacles(cells(&self.start), cells(&self.obstacles))
            .map_err(|e| format!("the 3D world's start robot: {e}"))
    }
}

/// The start robot of a 3D config: `cubes` or the start block, among the
/// `world` terrain's obstacles extruded across `y` (K11).
pub(crate) fn start_robot(config: &LearnConfig) -> Result<Robot, String> {
    let robot = match &config.cubes {
        Some(world) => world.robot()?,
        None => Robot::block(config.modules).map_err(|e| e.to_string())?,
    };
    if config.world.is_flat() {
        return Ok(robot);
    }
    if matches!(config.world, Terrain::Cells { .. }) {
        return Err("a 2D world of cells has no 3D reading: give a 3D shape file".into());
    }
    let (cells, mut obstacles) = (robot.cells().to_vec(), robot.obstacles().to_vec());
    let east = cells.iter().map(|c| c.x).max().unwrap_or(0);
    let (lo, hi) = (
        cells.iter().map(|c| c.y).min().unwrap_or(0) - EXTRUSION_MARGIN,
        cells.iter().map(|c| c.y).max().unwrap_or(0) + EXTRUSION_MARGIN,
    );
    let profile = config.world.obstacles(east).map_err(|e| e.to_string())?;
    if profile.len().saturating_mul((hi - lo + 1) as usize) > srmr_lattice::limits::MAX_OBSTACLES {
        return Err(
            "the terrain extruded across the robot passes srmr's limit of obstacle cells".into(),
        );
    }
    for c in profile {
        obstacles.extend((lo..=hi).map(|y| Cell::new(c.x, y, c.y)));
    }
    Robot::with_obstacles(cells, obstacles).map_err(|e| format!("the 3D world: {e}"))
}
