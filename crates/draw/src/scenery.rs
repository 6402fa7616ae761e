//! What a picture shows besides the robot and the ground: obstacles, and
//! the cells a task outlines; and which of them fall in a picture's window.

use crate::frame::Window;
use srmr_lattice::{Cell, Robot, Task};
use std::collections::HashSet;

/// The static world around the robot, the same in every frame. Held in
/// [`Style::scenery`](crate::Style::scenery); empty by default, which draws
/// flat ground only.
///
/// Cells may come in any order and repeat; cells in the ground (`y < 0`)
/// are ignored. Only cells near the robot widen the picture (see
/// [`Style::obstacle_reach`](crate::Style::obstacle_reach) and
/// [`Style::outline_reach`](crate::Style::outline_reach)); any cell inside
/// the resulting window is drawn.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Scenery {
    /// Static obstacle cells (`srmr_lattice::Robot::obstacles`), drawn as
    /// hatched, bordered squares.
    pub obstacles: Vec<Cell>,
    /// Cells to outline under the modules: a goal region or a target shape
    /// (`srmr_lattice::Task::outline`). Drawn as a tint of each cell and a
    /// line around the region's boundary.
    pub outline: Vec<Cell>,
}

impl Scenery {
    pub fn new(obstacles: Vec<Cell>, outline: Vec<Cell>) -> Scenery {
        Scenery { obstacles, outline }
    }

    /// The robot's obstacles and the task's outline.
    pub fn of(robot: &Robot, task: &Task) -> Scenery {
        Scenery::new(robot.obstacles().to_vec(), task.outline())
    }

    /// The robot's obstacles, with nothing outlined.
    pub fn of_robot(robot: &Robot) -> Scenery {
        Scenery::new(robot.obstacles().to_vec(), Vec::new())
    }

    /// Whether there is nothing to draw besides the flat ground.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty() && self.outline.is_empty()
    }
}

/// A run of region boundary along one lattice line, in lattice units:
/// `at` is the line, `from..to` the lattice lines where the run starts and ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Run {
    pub at: i32,
    pub from: i32,
    pub to: i32,
}

/// The scenery cells inside one window, worked out once per picture.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Visible {
    /// Obstacle cells in the window, sorted, without repeats.
    pub obstacles: Vec<Cell>,
    /// Outline cells in the window, sorted, without repeats.
    pub outline: Vec<Cell>,
    /// The outline region's boundary inside the window: runs along
    /// horizontal lattice lines (`at` is a `y`) and vertical ones (`at` is an `x`).
    /// Edges where the region goes on past the window are left out.
    pub horizontal: Vec<Run>,
    pub vertical: Vec<Run>,
}

impl Visible {
    pub fn of(scenery: &Scenery, w: &Window) -> Visible {
        let obstacles = inside(&scenery.obstacles, w, 0);
        // One cell beyond the window too, to tell where the region goes on.
        let around: HashSet<Cell> = inside(&scenery.outline, w, 1).into_iter().collect();
        let outline = inside(&scenery.outline, w, 0);
        let (horizontal, vertical) = boundary(&outline, &around);
        Visible {
            obstacles,
            outline,
            horizontal,
            vertical,
        }
    }
}

/// The cells (not in the ground) within `margin` cells of the window, sorted and deduplicated.
fn inside(cells: &[Cell], w: &Window, margin: i64) -> Vec<Cell> {
    let (x0, x1) = (w.x_min as i64 - margin, w.x_max as i64 + margin);
    let y1 = w.y_max as i64 + margin;
    let mut kept: Vec<Cell> = cells
        .iter()
        .copied()
        .filter(|c| c.y >= 0 && (x0..=x1).contains(&(c.x as i64)) && c.y as i64 <= y1)
        .collect();
    kept.sort_unstable();
    kept.dedup();
    kept
}

/// The edges of `cells` whose other side is not in `region`, merged into
/// runs along each lattice line.
fn boundary(cells: &[Cell], region: &HashSet<Cell>) -> (Vec<Run>, Vec<Run>) {
    let open = |x: i32, y: i32| !region.contains(&Cell::new(x, y));
    // (line, position along it) of every unit edge.
    let (mut horizontal, mut vertical) = (Vec::new(), Vec::new());
    for &Cell { x, y } in cells {
        if open(x, y - 1) {
            horizontal.push((y, x));
        }
        if open(x, y + 1) {
            horizontal.push((y + 1, x));
        }
        if open(x - 1, y) {
            vertical.push((x, y));
        }
        if open(x + 1, y) {
            vertical.push((x + 1, y));
        }
    }
    (runs(horizontal), runs(vertical))
}

/// Unit edges `(line, i)` (edge from `i` to `i + 1` on `line`) joined into runs.
fn runs(mut edges: Vec<(i32, i32)>) -> Vec<Run> {
    edges.sort_unstable();
    let mut out: Vec<Run> = Vec::new();
    for (at, i) in edges {
        match out.last_mut() {
            Some(run) if run.at == at && run.to == i => run.to = i + 1,
            _ => out.push(Run {
                at,
                from: i,
                to: i + 1,
            }),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(list: &[(i32, i32)]) -> Vec<Cell> {
        list.iter().map(|&(x, y)| Cell::new(x, y)).collect()
    }

    fn run(at: i32, from: i32, to: i32) -> Run {
        Run { at, from, to }
    }

    #[test]
    fn boundary_runs_follow_the_region() {
        // An L: (0,0), (1,0), (0,1).
        let l = cells(&[(0, 0), (1, 0), (0, 1)]);
        let region = l.iter().copied().collect();
        let (h, v) = boundary(&l, &region);
        assert_eq!(h, [run(0, 0, 2), run(1, 1, 2), run(2, 0, 1)]);
        assert_eq!(v, [run(0, 0, 2), run(1, 1, 2), run(2, 0, 1)]);
    }

    #[test]
    fn only_cells_in_the_window_are_visible() {
        let w = Window {
            x_min: 0,
            x_max: 3,
            y_max: 2,
        };
        let scenery = Scenery::new(
            cells(&[(5, 0), (2, 0), (2, 0), (1, -1), (0, 3), (3, 2)]),
            cells(&[(3, 0), (4, 0)]),
        );
        let v = Visible::of(&scenery, &w);
        assert_eq!(v.obstacles, cells(&[(2, 0), (3, 2)]));
        assert_eq!(v.outline, cells(&[(3, 0)]));
        // The region goes on East past the window: no edge there.
        assert_eq!(v.vertical, [run(3, 0, 1)]);
        assert_eq!(v.horizontal, [run(0, 3, 4), run(1, 3, 4)]);
    }

    #[test]
    fn scenery_of_a_robot_and_task() {
        let robot = Robot::with_obstacles(cells(&[(0, 0)]), cells(&[(2, 0)])).unwrap();
        assert_eq!(Scenery::of_robot(&robot).obstacles, cells(&[(2, 0)]));
        assert!(Scenery::default().is_empty() && !Scenery::of_robot(&robot).is_empty());
        let goal = Task::Goal {
            min: Cell::new(4, 0),
            max: Cell::new(5, 1),
        };
        let s = Scenery::of(&robot, &goal);
        assert_eq!(s.obstacles, cells(&[(2, 0)]));
        assert_eq!(s.outline, cells(&[(4, 0), (4, 1), (5, 0), (5, 1)]));
    }
}
