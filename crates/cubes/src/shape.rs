//! Robots of cubes as text (`docs/cubes.md` K11): layers, each headed by a
//! line `z = K`; in a layer one line per row, top row first, its last
//! non-blank line `y = 0`; `#` a module, `X` an obstacle, `.` or a space
//! empty; column 0 is `x = 0`.
//!
//! ```
//! use srmr_cubes::CubeShape;
//! let shape = CubeShape::parse("z = 1\n#\nz = 0\n##\n##\n", "inline").unwrap();
//! assert_eq!(shape.robot().len(), 5);
//! assert_eq!(CubeShape::render(shape.robot().cells(), &[]), "z = 1\n..\n#.\nz = 0\n##\n##\n");
//! ```

use crate::action::Cell;
use crate::robot::{InvalidRobot, Robot, MAX_MODULES};
use srmr_lattice::limits::{MAX_OBSTACLES, MAX_SHAPE_BYTES};
use srmr_lattice::{layer_header, InputError};
use std::collections::HashMap;
use std::path::Path;

/// Layers above the ground at most.
pub const MAX_LAYERS: i32 = 100_000;

/// A robot of cubes read from text. Modules are numbered as in the start
/// block: bottom layer first, in a layer row by row from `y = 0`, West to
/// East.
#[derive(Clone, Debug)]
pub struct CubeShape {
    robot: Robot,
}

impl CubeShape {
    /// Whether text is a 3D shape: its first non-blank line is a layer
    /// header (a 2D shape's first line is a row of cells).
    pub fn is_cube_text(text: &str) -> bool {
        text.lines()
            .find(|l| !l.trim().is_empty())
            .is_some_and(|l| layer_header(l).is_some())
    }

    /// Reads and checks a 3D shape file (at most `MAX_SHAPE_BYTES`).
    pub fn read(path: &Path) -> Result<CubeShape, InputError> {
        let text = InputError::read(path, MAX_SHAPE_BYTES)?;
        CubeShape::parse(&text, &path.display().to_string())
    }

    /// The 3D shape file at `path`, if `path` names a file that is one (a
    /// 2D shape file, or no file, is none).
    pub fn read_if_cube(path: &Path) -> Result<Option<CubeShape>, InputError> {
        if !path.is_file() {
            return Ok(None);
        }
        let text = InputError::read(path, MAX_SHAPE_BYTES)?;
        if !CubeShape::is_cube_text(&text) {
            return Ok(None);
        }
        CubeShape::parse(&text, &path.display().to_string()).map(Some)
    }

    /// Parses 3D shape text; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<CubeShape, InputError> {
        let error = |line: usize, problem: String| InputError::new(file, line, problem);
        let lines: Vec<&str> = text
            .lines()
            .map(|l| l.strip_suffix('\r').unwrap_or(l))
            .collect();
        // Each layer: its z, its header's line index, and its rows' indices.
        let mut layers: Vec<(i32, usize, Vec<usize>)> = Vec::new();
        let mut first_of: HashMap<i32, usize> = HashMap::new();
        for (i, line) in lines.iter().enumerate() {
            if let Some(value) = layer_header(line) {
                let z: i32 = value.parse().ok().filter(|z| (0..MAX_LAYERS).contains(z)).ok_or_else(|| {
                    error(i + 1, format!("layer header `{}`: the layer is a whole number from 0 (the bottom layer, on the ground) to {}", line.trim(), MAX_LAYERS - 1))
                })?;
                if let Some(first) = first_of.insert(z, i + 1) {
                    return Err(error(
                        i + 1,
                        format!("layer z = {z} is given twice (first on line {first})"),
                    ));
                }
                layers.push((z, i, Vec::new()));
            } else if let Some(layer) = layers.last_mut() {
                layer.2.push(i);
            } else if !line.trim().is_empty() {
                return Err(error(i + 1, "a 3D shape file starts with a layer header `z = 0` (or the layer of its first block)".into()));
            }
        }
        if layers.is_empty() {
            return Err(error(
                1,
                "no layers: a 3D shape file has blocks headed `z = K`".into(),
            ));
        }
        let mut found: Vec<(Cell, usize)> = Vec::new();
        let mut obstacles: Vec<Cell> = Vec::new();
        for (z, _, rows) in &layers {
            let Some(bottom) = rows.iter().rposition(|&i| !lines[i].trim().is_empty()) else {
                continue;
            };
            for (r, &i) in rows.iter().enumerate().take(bottom + 1) {
                let y = (bottom - r) as i32;
                for (x, ch) in lines[i].chars().enumerate() {
                    let cell = Cell::new(x as i32, y, *z);
                    match ch {
                        '#' if found.len() == MAX_MODULES => {
                            return Err(error(i + 1, format!("more than {MAX_MODULES} modules, the most srmr holds")))
                        }
                        '#' => found.push((cell, i + 1)),
                        'X' if obstacles.len() == MAX_OBSTACLES => {
                            return Err(error(i + 1, format!("more than {MAX_OBSTACLES} obstacle cells, the most srmr holds")))
                        }
                        'X' => obstacles.push(cell),
                        '.' | ' ' => {}
                        other => {
                            return Err(error(i + 1, format!("unexpected character {other:?} in column {} (use `#` for a module, `X` for an obstacle, `.` or space for empty)", x + 1)))
                        }
                    }
                }
            }
        }
        found.sort_by_key(|&(c, _)| (c.z, c.y, c.x));
        let cells: Vec<Cell> = found.iter().map(|&(c, _)| c).collect();
        let line_of = |c: Cell| found.iter().find(|&&(f, _)| f == c).map_or(1, |&(_, l)| l);
        let ground_line = first_of.get(&0).copied().unwrap_or(1);
        match Robot::with_obstacles(cells, obstacles) {
            Ok(robot) => Ok(CubeShape { robot }),
            Err(InvalidRobot::Empty) => Err(error(1, "no modules: the file has no `#`".into())),
            Err(InvalidRobot::Ungrounded) => Err(error(
                ground_line,
                "no module is grounded: none is in layer z = 0 or directly on an obstacle `X` (the robot floats)".into(),
            )),
            Err(InvalidRobot::Disconnected(cut, from)) => Err(error(
                line_of(cut),
                format!(
                    "the robot is not face-connected: the module at (x, y, z) = ({}, {}, {}) is cut off from the module at ({}, {}, {}) on line {}",
                    cut.x, cut.y, cut.z, from.x, from.y, from.z, line_of(from)
                ),
            )),
            Err(e) => Err(error(1, e.to_string())),
        }
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub fn into_robot(self) -> Robot {
        self.robot
    }

    /// Modules and obstacles in the 3D shape format, top layer first, each
    /// layer over the same rows (from the highest `y` to `y = 0`, or the
    /// lowest if below) and columns (absolute unless some cell lies West of
    /// `x = 0`).
    pub fn render(cells: &[Cell], obstacles: &[Cell]) -> String {
        let all = || cells.iter().chain(obstacles);
        let Some(min_x) = all().map(|c| c.x).min() else {
            return String::new();
        };
        let min_x = min_x.min(0);
        let max_x = all().map(|c| c.x).max().unwrap_or(min_x);
        let min_y = all().map(|c| c.y).min().unwrap_or(0).min(0);
        let max_y = all().map(|c| c.y).max().unwrap_or(0).max(0);
        let max_z = all().map(|c| c.z).max().unwrap_or(0).max(0);
        let width = (max_x - min_x + 1) as usize;
        let rows = (max_y - min_y + 1) as usize;
        let mut layers = vec![vec![vec!['.'; width]; rows]; max_z as usize + 1];
        for (c, ch) in cells
            .iter()
            .map(|c| (c, '#'))
            .chain(obstacles.iter().map(|c| (c, 'X')))
        {
            layers[c.z as usize][(max_y - c.y) as usize][(c.x - min_x) as usize] = ch;
        }
        let mut text = String::new();
        for (z, layer) in layers.iter().enumerate().rev() {
            text += &format!("z = {z}\n");
            for row in layer {
                text.extend(row);
                text.push('\n');
            }
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(text: &str) -> String {
        CubeShape::parse(text, "t.shape").unwrap_err().to_string()
    }

    #[test]
    fn layers_read_bottom_up_and_round_trip() {
        let text = "z = 1\n.#\n..\nz = 0\n##\n##\n";
        let shape = CubeShape::parse(text, "t").unwrap();
        let cells = shape.robot().cells();
        assert_eq!(cells[0], Cell::new(0, 0, 0));
        assert_eq!(cells[4], Cell::new(1, 1, 1));
        assert_eq!(CubeShape::render(cells, &[]), text);
        let again = CubeShape::parse(&CubeShape::render(cells, &[]), "t").unwrap();
        assert_eq!(again.robot().cells(), cells);
        // Layers may come in any order, with blank lines between them.
        let shuffled = CubeShape::parse("z=0\n##\n##\n\nz=1\n.#\n..\n\n", "t").unwrap();
        assert_eq!(shuffled.robot().cells(), cells);
    }

    #[test]
    fn the_start_block_is_written_as_its_layers() {
        let block = Robot::block(12).unwrap();
        let text = CubeShape::render(block.cells(), &[]);
        assert_eq!(text, "z = 1\n###\n###\nz = 0\n###\n###\n");
        assert_eq!(
            CubeShape::parse(&text, "t").unwrap().robot().cells(),
            block.cells()
        );
    }

    #[test]
    fn obstacles_hold_a_module_up() {
        let shape = CubeShape::parse("z = 1\n#\nz = 0\nX\n", "t").unwrap();
        assert_eq!(shape.robot().obstacles(), &[Cell::new(0, 0, 0)]);
        assert!(shape.robot().is_grounded(0));
    }

    #[test]
    fn bad_files_name_the_line() {
        assert!(problem("##\n").starts_with("t.shape:1:"));
        assert!(
            problem("z = 1\n#\n").contains("floats"),
            "{}",
            problem("z = 1\n#\n")
        );
        assert!(problem("z = 0\n#\nz = 2\n#\n").starts_with("t.shape:4:"));
        assert!(problem("z = 0\n#\nz = 2\n#\n").contains("not face-connected"));
        assert!(problem("z = 0\n#\nz = 0\n#\n").contains("given twice (first on line 1)"));
        assert!(problem("z = -1\n#\n").contains("whole number from 0"));
        assert!(problem("z = 0\n#o\n").starts_with("t.shape:2:"));
        assert!(problem("z = 0\n..\n").contains("no modules"));
    }

    #[test]
    fn only_a_header_first_makes_a_3d_file() {
        assert!(CubeShape::is_cube_text("\n z = 0\n#\n"));
        assert!(!CubeShape::is_cube_text("##\n##\n"));
        assert!(!CubeShape::is_cube_text(""));
    }
}
