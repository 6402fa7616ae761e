//! Robots as text: one line per row, top row first, the last non-blank line
//! is `y = 0`; `#` is a module, `X` an obstacle (`docs/worlds.md`), `.` or a
//! space is empty; column 0 is `x = 0`.
//!
//! ```
//! use srmr_lattice::Shape;
//! let shape = Shape::parse("#..\n###\n", "inline").unwrap();
//! assert_eq!(shape.cells().len(), 4);
//! assert_eq!(Shape::render(shape.cells()), "#..\n###\n");
//! ```

use crate::action::Cell;
use crate::input::InputError;
use crate::limits::{MAX_MODULES, MAX_OBSTACLES, MAX_SHAPE_BYTES};
use crate::robot::{InvalidRobot, Robot};
use std::path::Path;

/// The layer `K` of a 3D shape file's header line `z = K`
/// (`docs/cubes.md` K11), if the line is one.
pub fn layer_header(line: &str) -> Option<&str> {
    let rest = line.trim().strip_prefix('z')?.trim_start();
    Some(rest.strip_prefix('=')?.trim())
}

/// A robot read from text. Modules are numbered row by row from the bottom,
/// West to East (the start block's order).
#[derive(Clone, Debug)]
pub struct Shape {
    robot: Robot,
}

/// A shape file that is not a valid robot.
pub type ShapeError = InputError;

impl Shape {
    /// Reads and checks a shape file (at most [`MAX_SHAPE_BYTES`]).
    pub fn read(path: &Path) -> Result<Shape, ShapeError> {
        let text = InputError::read(path, MAX_SHAPE_BYTES)?;
        Shape::parse(&text, &path.display().to_string())
    }

    /// Parses shape text; `file` names the source in errors. At most
    /// [`MAX_MODULES`] modules: one more is refused before it is stored.
    pub fn parse(text: &str, file: &str) -> Result<Shape, ShapeError> {
        let error = |line: usize, problem: String| InputError::new(file, line, problem);
        let lines = || text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l));
        let Some(bottom) = lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, _)| i)
            .last()
        else {
            return Err(error(1, "no modules: the file has no `#`".into()));
        };
        // A 3D file (docs/cubes.md K11) has layer headers `z = K`, the first first.
        if let Some((i, _)) = lines().enumerate().find(|(_, l)| layer_header(l).is_some()) {
            let first = lines().position(|l| !l.trim().is_empty()) == Some(i);
            return Err(error(
                i + 1,
                if first {
                    "a layer header `z = ...`: this is a 3D shape file (docs/cubes.md K11), and a 2D robot is needed here (a 3D robot runs with a 3D policy, or `srmr train --world` makes a 3D trial)".into()
                } else {
                    "a layer header `z = ...` after rows of cells: a 3D shape file (docs/cubes.md K11) starts with its first layer's header".into()
                },
            ));
        }
        // Cells with the line each came from, bottom row first, West to East.
        let mut found: Vec<(Cell, usize)> = Vec::new();
        let mut obstacles: Vec<Cell> = Vec::new();
        for (row, line) in lines().enumerate().take(bottom + 1) {
            let y = (bottom - row) as i32;
            for (x, ch) in line.chars().enumerate() {
                match ch {
                    '#' if found.len() == MAX_MODULES => {
                        return Err(error(
                            row + 1,
                            format!("more than {MAX_MODULES} modules, the most srmr holds"),
                        ))
                    }
                    '#' => found.push((Cell::new(x as i32, y), row + 1)),
                    'X' if obstacles.len() == MAX_OBSTACLES => {
                        return Err(error(
                            row + 1,
                            format!("more than {MAX_OBSTACLES} obstacle cells, the most srmr holds"),
                        ))
                    }
                    'X' => obstacles.push(Cell::new(x as i32, y)),
                    '.' | ' ' => {}
                    other => {
                        return Err(error(
                            row + 1,
                            format!(
                                "unexpected character {other:?} in column {} (use `#` for a module, `X` for an obstacle, `.` or space for empty)",
                                x + 1
                            ),
                        ))
                    }
                }
            }
        }
        found.sort_by_key(|&(c, _)| (c.y, c.x));
        let cells: Vec<Cell> = found.iter().map(|&(c, _)| c).collect();
        let line_of = |c: Cell| {
            found
                .iter()
                .find(|&&(f, _)| f == c)
                .map_or(1, |&(_, line)| line)
        };
        match Robot::with_obstacles(cells, obstacles) {
            Ok(robot) => Ok(Shape { robot }),
            Err(InvalidRobot::Empty) => Err(error(1, "no modules: the file has no `#`".into())),
            Err(InvalidRobot::Floating) => Err(error(
                bottom + 1,
                "no module on the bottom row (the last non-blank line is y = 0)".into(),
            )),
            Err(InvalidRobot::Ungrounded) => Err(error(
                bottom + 1,
                "no module is grounded: none is on the bottom row (the last non-blank line is y = 0) or directly on an obstacle `X`".into(),
            )),
            Err(InvalidRobot::Disconnected(cut, from)) => Err(error(
                line_of(cut),
                format!(
                    "the robot is not 4-connected: the module in column {} is cut off from the module in column {} of line {}",
                    cut.x + 1,
                    from.x + 1,
                    line_of(from)
                ),
            )),
            // Parsing yields distinct cells with y >= 0, and at most MAX_MODULES.
            Err(e) => Err(error(1, e.to_string())),
        }
    }

    pub fn cells(&self) -> &[Cell] {
        self.robot.cells()
    }

    pub fn into_robot(self) -> Robot {
        self.robot
    }

    /// The obstacle cells (`X`), sorted.
    pub fn obstacles(&self) -> &[Cell] {
        self.robot.obstacles()
    }

    /// Draws modules and obstacles in the shape format, with absolute
    /// columns (column 0 is `x = 0`) unless some cell lies West of `x = 0`
    /// (then the westmost cell's column is column 0), up to the top row.
    pub fn render_world(cells: &[Cell], obstacles: &[Cell]) -> String {
        let all = || cells.iter().chain(obstacles);
        let Some(min_x) = all().map(|c| c.x).min() else {
            return String::new();
        };
        let min_x = min_x.min(0);
        let max_x = all().map(|c| c.x).max().unwrap_or(min_x);
        let max_y = all().map(|c| c.y).max().unwrap_or(0).max(0);
        let width = (max_x - min_x + 1) as usize;
        let mut rows = vec![vec!['.'; width]; max_y as usize + 1];
        for (list, ch) in [(obstacles, 'X'), (cells, '#')] {
            for c in list {
                rows[(max_y - c.y) as usize][(c.x - min_x) as usize] = ch;
            }
        }
        rows.into_iter()
            .map(|r| r.into_iter().collect::<String>() + "\n")
            .collect()
    }

    /// Draws cells in the shape format, from the westmost module's column
    /// (shifted so that it is column 0) up to the top module's row.
    pub fn render(cells: &[Cell]) -> String {
        let Some(min_x) = cells.iter().map(|c| c.x).min() else {
            return String::new();
        };
        let max_x = cells.iter().map(|c| c.x).max().unwrap_or(min_x);
        let max_y = cells.iter().map(|c| c.y).max().unwrap_or(0);
        let width = (max_x - min_x + 1) as usize;
        let mut rows = vec![vec!['.'; width]; max_y as usize + 1];
        for c in cells {
            rows[(max_y - c.y) as usize][(c.x - min_x) as usize] = '#';
        }
        rows.into_iter()
            .map(|r| r.into_iter().collect::<String>() + "\n")
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> ShapeError {
        Shape::parse(text, "t.shape").unwrap_err()
    }

    #[test]
    fn reads_rows_top_first_bottom_is_ground() {
        let s = Shape::parse("  #\n.##\n###\n\n\n", "t").unwrap();
        assert_eq!(s.cells()[0], Cell::new(0, 0));
        assert!(s.cells().contains(&Cell::new(2, 2)));
        assert_eq!(s.cells().len(), 6);
    }

    #[test]
    fn refuses_bad_files_naming_the_line() {
        let e = err("##\n#x\n");
        assert_eq!((e.line, e.file.as_str()), (2, "t.shape"));
        assert!(e.problem.contains("'x'"), "{e}");
        assert_eq!(err("").line, 1);
        assert!(err("...\n\n").problem.contains("no modules"));
        let e = err("#.#\n###\n...\n");
        assert_eq!(e.line, 3);
        assert!(e.problem.contains("bottom row"));
        let e = err("#..\n..#\n");
        assert!(e.problem.contains("not 4-connected"), "{e}");
        assert_eq!(e.to_string(), format!("t.shape:{}: {}", e.line, e.problem));
    }

    #[test]
    fn obstacles_are_x_and_a_start_must_be_grounded() {
        let s = Shape::parse("..XX\n##XX\n", "t").unwrap();
        assert_eq!(s.cells(), [Cell::new(0, 0), Cell::new(1, 0)]);
        assert_eq!(s.obstacles().len(), 4);
        assert_eq!(
            Shape::render_world(s.cells(), s.obstacles()),
            "..XX\n##XX\n"
        );
        // On top of an obstacle is grounded, above a gap is not.
        assert!(Shape::parse("#.\nX.\n", "t").is_ok());
        let e = err("#.\n..\nX.\n");
        assert_eq!(e.line, 3);
        assert!(e.problem.contains("grounded"), "{e}");
    }

    #[test]
    fn crlf_and_spaces() {
        let s = Shape::parse("# \r\n##\r\n", "t").unwrap();
        assert_eq!(s.cells().len(), 3);
    }
}
