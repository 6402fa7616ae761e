//! `srmr inspect`: what every module of a shape observes and may do.

use crate::cli::InspectArgs;
use anyhow::Result;
use serde::Serialize;
use srmr_lattice::{Action, Neighbourhood, Robot, Shape};
use std::fmt::Write as _;

#[derive(Serialize)]
struct Report {
    modules: Vec<ModuleReport>,
    /// Obstacle cells; left out on flat ground, as before worlds.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    obstacles: Vec<[i32; 2]>,
}

#[derive(Serialize)]
struct ModuleReport {
    cell: [i32; 2],
    observation: u8,
    executable: Vec<&'static str>,
    prescreened: Vec<&'static str>,
}

pub fn run(args: &InspectArgs, out: &mut dyn std::io::Write) -> Result<()> {
    // A JSON cell list (2D or 3D) has a report of its own, always JSON.
    let text = srmr_lattice::InputError::read(&args.shape, srmr_lattice::limits::MAX_TEXT_BYTES)?;
    if crate::cells::is_cell_list(&args.shape, &text) {
        let name = args.shape.display().to_string();
        writeln!(out, "{}", crate::cells::inspect(&name, &text)?)?;
        return Ok(());
    }
    if srmr_cubes::CubeShape::is_cube_text(&text) {
        let name = args.shape.display().to_string();
        let robot = srmr_cubes::CubeShape::parse(&text, &name)?.into_robot();
        writeln!(out, "{}", crate::cells::inspect_cubes(&robot)?)?;
        return Ok(());
    }
    let robot = Shape::read(&args.shape)?.into_robot();
    let executable = robot.executable_all();
    let report = Report {
        modules: (0..robot.len())
            .map(|i| {
                let c = robot.cell(i);
                let obs = robot.observe(i);
                ModuleReport {
                    cell: [c.x, c.y],
                    observation: obs.bits(),
                    executable: executable[i].names(),
                    prescreened: obs.prescreened().names(),
                }
            })
            .collect(),
        obstacles: robot.obstacles().iter().map(|c| [c.x, c.y]).collect(),
    };
    if args.json {
        serde_json::to_writer(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        write!(
            out,
            "{}",
            render(&args.shape.display().to_string(), &robot, &report)
        )?;
    }
    Ok(())
}

/// The largest picture drawn, in cells.
const PICTURE_CELLS: usize = 1 << 20;

/// A module's label in the picture: 0-9, then a-z, then A-Z, then `#`.
fn label(i: usize) -> char {
    const LABELS: &[u8] = b"0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";
    LABELS.get(i).map_or('#', |&b| b as char)
}

fn render(name: &str, robot: &Robot, report: &Report) -> String {
    let mut out = String::new();
    let cells = robot.cells();
    let all = || cells.iter().chain(robot.obstacles());
    let (min_x, max_x) = (
        all().map(|c| c.x).min().unwrap_or(0),
        all().map(|c| c.x).max().unwrap_or(0),
    );
    let max_y = all().map(|c| c.y).max().unwrap_or(0);
    let _ = writeln!(out, "{name}: {} modules\n", robot.len());
    let (width, height) = ((max_x - min_x + 1) as usize, (max_y + 1) as usize);
    if width.saturating_mul(height) <= PICTURE_CELLS {
        let mut rows = vec![vec!['.'; width]; height];
        for c in robot.obstacles() {
            rows[(max_y - c.y) as usize][(c.x - min_x) as usize] = 'X';
        }
        for (i, c) in cells.iter().enumerate() {
            rows[(max_y - c.y) as usize][(c.x - min_x) as usize] = label(i);
        }
        for (k, row) in rows.iter().enumerate() {
            let _ = write!(out, "{:>4} ", max_y as usize - k);
            for ch in row {
                let _ = write!(out, " {ch}");
            }
            out.push('\n');
        }
        let _ = writeln!(out, "     {}", "==".repeat(width));
    } else {
        let _ = writeln!(
            out,
            "(no picture: the robot spans {width} × {height} cells)"
        );
    }
    let _ = writeln!(
        out,
        "\nmodule  cell      observation           executable    pre-screened"
    );
    for (i, m) in report.modules.iter().enumerate() {
        let cell = format!("({}, {})", m.cell[0], m.cell[1]);
        let exec = if m.executable.is_empty() {
            "-".to_string()
        } else {
            m.executable.join(" ")
        };
        let seen = Neighbourhood(m.observation);
        let seen: Vec<&str> = Action::MOVES
            .iter()
            .filter(|&&a| seen.is_occupied(a))
            .map(|a| a.name())
            .collect();
        let obs = format!("{:>3} {}", m.observation, seen.join(" "));
        let _ = writeln!(
            out,
            "{:<7} {:<9} {:<21} {:<13} {}",
            label(i),
            cell,
            obs,
            exec,
            m.prescreened.join(" ")
        );
    }
    let _ = writeln!(
        out,
        "\nobservation: bit k-1 for position k (1 N, 2 NE, 4 E, 8 SE, 16 S, 32 SW, 64 W, 128 NW)"
    );
    out
}
