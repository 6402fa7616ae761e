//! Frames as text, as `srmr play --show` prints them.

use crate::Frame;
use srmr_lattice::{Cell, World};

/// How far beyond the robot `--show` draws obstacles and goal cells, in
/// columns and rows (as the pictures draw obstacles).
const SCENERY_REACH: i32 = 4;

/// The frames as text, all over the same window, with the ground below:
/// `#` a module, `X` an obstacle, `+` a goal or target cell not yet reached.
/// The window spans the modules, and with scenery [`SCENERY_REACH`] more
/// columns either side and rows above (farther cells are not drawn).
pub fn text_frames(frames: &[&Frame], world: &World) -> String {
    let all = frames.iter().flat_map(|f| f.cells.iter());
    let (min_x, max_x) = all.clone().fold((i32::MAX, i32::MIN), |(lo, hi), c| {
        (lo.min(c.x), hi.max(c.x))
    });
    let top = all.map(|c| c.y).max().unwrap_or(0);
    let outline: std::collections::HashSet<Cell> = world.task.outline().into_iter().collect();
    let reach = if world.start.obstacles().is_empty() && outline.is_empty() {
        0
    } else {
        SCENERY_REACH
    };
    let (min_x, max_x) = (min_x - reach, max_x + reach);
    let max_y = world
        .start
        .obstacles()
        .iter()
        .chain(&outline)
        .filter(|c| (min_x..=max_x).contains(&c.x) && c.y <= top + reach)
        .map(|c| c.y)
        .fold(top, i32::max);
    let mut out = String::new();
    for f in frames {
        let modules: std::collections::HashSet<&Cell> = f.cells.iter().collect();
        out += &format!("t = {}\n", f.step);
        for y in (0..=max_y).rev() {
            let row: String = (min_x..=max_x)
                .map(|x| {
                    let c = Cell::new(x, y);
                    if modules.contains(&c) {
                        '#'
                    } else if world.start.is_obstacle(c) {
                        'X'
                    } else if outline.contains(&c) {
                        '+'
                    } else {
                        '.'
                    }
                })
                .collect();
            out += &row;
            out.push('\n');
        }
        out += &"=".repeat((max_x - min_x + 1) as usize);
        out += "\n\n";
    }
    out
}
