//! `srmr inspect CELLS.json`: a robot given as a JSON cell list, 2D
//! (`[x, y]`) or 3D (`[x, y, z]`, `docs/cubes.md`), and what each module
//! sees and may do: `{"modules": [{"cell", "seen", "moves"}]}`; 3D shape
//! files report the same way.

use anyhow::{anyhow, bail, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CellList {
    cells: Vec<Vec<i32>>,
    #[serde(default)]
    obstacles: Vec<Vec<i32>>,
}

#[derive(Serialize)]
struct Report {
    modules: Vec<ModuleReport>,
}

#[derive(Serialize)]
struct ModuleReport {
    cell: Vec<i32>,
    /// Offsets whose observation bit is set.
    seen: Vec<Vec<i32>>,
    /// The target cell of every move that would execute.
    moves: Vec<Vec<i32>>,
}

/// Whether `path` holds a JSON cell list rather than a shape file.
pub fn is_cell_list(path: &Path, text: &str) -> bool {
    path.extension().is_some_and(|e| e == "json") || text.trim_start().starts_with('{')
}

/// The report of a JSON cell list, as one line of JSON.
pub fn inspect(name: &str, text: &str) -> Result<String> {
    let list: CellList =
        serde_json::from_str(text).map_err(|e| anyhow!("{name}:{}: {e}", e.line()))?;
    let dims = list.cells.first().map_or(0, Vec::len);
    if let Some(c) = list
        .cells
        .iter()
        .chain(&list.obstacles)
        .find(|c| c.len() != dims || !(2..=3).contains(&c.len()))
    {
        bail!(
            "{name}: cell {c:?}: every cell is [x, y] (2D) or every one [x, y, z] (3D), as the first is {dims}-dimensional"
        );
    }
    let report = if dims == 3 {
        three(name, &list)?
    } else {
        two(name, &list)?
    };
    Ok(serde_json::to_string(&report)?)
}

fn three(name: &str, list: &CellList) -> Result<Report> {
    use srmr_cubes::{Cell, Robot};
    let cell = |c: &Vec<i32>| Cell::new(c[0], c[1], c[2]);
    let robot = Robot::with_obstacles(
        list.cells.iter().map(cell).collect(),
        list.obstacles.iter().map(cell).collect(),
    )
    .map_err(|e| anyhow!("{name}: {e}"))?;
    Ok(cube_report(&robot))
}

/// The report of a 3D shape file's robot, as one line of JSON.
pub fn inspect_cubes(robot: &srmr_cubes::Robot) -> Result<String> {
    Ok(serde_json::to_string(&cube_report(robot))?)
}

fn cube_report(robot: &srmr_cubes::Robot) -> Report {
    use srmr_cubes::Action;
    let modules = (0..robot.len())
        .map(|i| {
            let p = robot.cell(i);
            let o = robot.observe(i);
            ModuleReport {
                cell: vec![p.x, p.y, p.z],
                seen: (0..18)
                    .filter(|k| o >> k & 1 != 0)
                    .map(|k| Action::from_index(k + 1).expect("a move").offset().to_vec())
                    .collect(),
                moves: robot
                    .executable(i)
                    .iter()
                    .map(|a| {
                        let t = p.offset(a.offset());
                        vec![t.x, t.y, t.z]
                    })
                    .collect(),
            }
        })
        .collect();
    Report { modules }
}

fn two(name: &str, list: &CellList) -> Result<Report> {
    use srmr_lattice::{Action, Cell, Robot};
    let cell = |c: &Vec<i32>| Cell::new(c[0], c[1]);
    let robot = Robot::with_obstacles(
        list.cells.iter().map(cell).collect(),
        list.obstacles.iter().map(cell).collect(),
    )
    .map_err(|e| anyhow!("{name}: {e}"))?;
    let modules = (0..robot.len())
        .map(|i| {
            let p = robot.cell(i);
            let seen = robot.observe(i).bits();
            ModuleReport {
                cell: vec![p.x, p.y],
                seen: Action::MOVES
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| seen >> k & 1 != 0)
                    .map(|(_, a)| {
                        let (dx, dy) = a.offset();
                        vec![dx, dy]
                    })
                    .collect(),
                moves: robot
                    .executable(i)
                    .iter()
                    .filter(|&a| a != Action::Nop)
                    .map(|a| {
                        let t = p.offset(a.offset());
                        vec![t.x, t.y]
                    })
                    .collect(),
            }
        })
        .collect();
    Ok(Report { modules })
}
