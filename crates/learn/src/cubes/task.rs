//! Tasks on cubes (`docs/cubes.md` K13): the 2D tasks of `docs/worlds.md`
//! W6 read in the horizontal plane, a cube `(x, y, z)` counting as the
//! cell `(x, y)`: locomotion along a horizontal direction (`N` is `+y`),
//! or a goal region of columns `min..=max` at any height.

use srmr_cubes::Cell;
use srmr_lattice::{Rewards, Task, TaskSpec};

/// A cube's cell in the horizontal plane.
#[inline]
pub(crate) fn plane(c: Cell) -> srmr_lattice::Cell {
    srmr_lattice::Cell::new(c.x, c.y)
}

fn planar(cells: &[Cell]) -> Vec<srmr_lattice::Cell> {
    cells.iter().map(|&c| plane(c)).collect()
}

/// The 3D task of a task spec, checked: locomotion or a goal (a target
/// shape is 2D's).
pub fn cube_task(spec: &TaskSpec) -> Result<Task, String> {
    match spec {
        TaskSpec::Locomotion { .. } => spec.resolve(&[], &[]).map_err(|e| e.to_string()),
        TaskSpec::Goal { min, max } => {
            let max = max.unwrap_or(*min);
            let limit = srmr_lattice::MAX_COORDINATE;
            if min
                .iter()
                .chain(&max)
                .any(|v| v.unsigned_abs() > limit as u32)
            {
                return Err(format!(
                    "`task`: goal coordinates are at most {limit} from 0"
                ));
            }
            if max[0] < min[0] || max[1] < min[1] {
                return Err("`task.max`: must be North-East of `min` (or equal)".into());
            }
            let side = |k: usize| i64::from(max[k]) - i64::from(min[k]) + 1;
            if side(0) * side(1) > srmr_lattice::MAX_GOAL_CELLS {
                return Err(format!(
                    "`task.max`: the region has more than {} columns",
                    srmr_lattice::MAX_GOAL_CELLS
                ));
            }
            Ok(Task::Goal {
                min: srmr_lattice::Cell::new(min[0], min[1]),
                max: srmr_lattice::Cell::new(max[0], max[1]),
            })
        }
        TaskSpec::Shape { .. } => Err(
            "a target shape is a 2D task; 3D robots roll along a direction or reach a goal".into(),
        ),
    }
}

/// The rewards of a run from `start` to `end` (W6 in the plane).
pub fn cube_rewards(task: &Task, start: &[Cell], end: &[Cell]) -> Rewards {
    task.rewards(&planar(start), &planar(end))
}

/// How far along the task a robot on `cells` is (W6's progress).
pub(crate) fn progress(task: &Task, cells: &[Cell]) -> f64 {
    task.progress(&planar(cells))
}

/// A goal's success: a module in the region.
pub(crate) fn success(task: &Task, cells: &[Cell]) -> Option<f64> {
    task.success(&planar(cells))
}
