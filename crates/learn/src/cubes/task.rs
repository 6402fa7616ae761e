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
        // Any height will do: no cell of the region is checked for being free.
        TaskSpec::Goal { min, max } => TaskSpec::goal(*min, *max).map_err(|e| e.to_string()),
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
