//! Worlds and tasks from the command line (`--world`, `--task`, `file =`
//! in configs), and `srmr world`, which writes a world as a shape file.

use crate::cli::WorldCommandArgs;
use anyhow::{anyhow, bail, Result};
use srmr_cubes::CubeShape;
use srmr_lab::files::Output;
use srmr_lattice::{Cell, Shape, TaskSpec, Terrain};
use std::io::Write;
use std::path::Path;

/// `--world SPEC`: a generator (`step:height=2`) or a shape file.
pub fn terrain(spec: &str) -> Result<Terrain> {
    Terrain::from_spec(spec).map_err(|e| anyhow!("--world {spec}: {e}"))
}

/// The 3D shape file `--world` (or `--shape`) names, if it names one
/// (`docs/cubes.md` K11: its first line is a layer header).
pub fn cube_shape(spec: &str) -> Result<Option<CubeShape>> {
    Ok(CubeShape::read_if_cube(Path::new(spec))?)
}

/// `--task SPEC`.
pub fn task(spec: &str) -> Result<TaskSpec> {
    TaskSpec::from_spec(spec).map_err(|e| anyhow!("{e}"))
}

/// The `#` cells of a shape file (its obstacles, if any, are ignored): a
/// target shape. Read as any shape file, so it must be a valid robot.
fn shape_cells(path: &Path) -> Result<Vec<Cell>> {
    Ok(Shape::read(path)?.cells().to_vec())
}

/// In a config table, `[world] file = "x.shape"` becomes the file's cells
/// (and `modules` its module count, unless given), and `[task] kind =
/// "shape", file = "y.shape"` the target's; paths are relative to the config
/// file's directory.
pub fn inline_files(table: &mut toml::Table, base: &Path) -> Result<()> {
    let mut modules = None;
    if let Some(toml::Value::Table(world)) = table.get_mut("world") {
        if let Some(file) = world.remove("file") {
            let file = file
                .as_str()
                .ok_or_else(|| anyhow!("`world.file` must be a file name"))?;
            if !world.is_empty() {
                bail!("`world.file` takes no other keys (the shape file is the whole world)");
            }
            let path = base.join(file);
            if let Some(shape) = cube_shape(&path.display().to_string())? {
                // A 3D world: the `cubes` table, in a 3D config.
                let world = srmr_learn::CubeWorld::of_shape(&shape);
                modules = Some(world.start.len() as i64);
                table.remove("world");
                table.insert(
                    "cubes".into(),
                    toml::Value::Table(toml::Table::try_from(world)?),
                );
                table.entry("dimensions").or_insert(toml::Value::Integer(3));
            } else {
                let robot = Shape::read(&path)?.into_robot();
                *world = toml::Table::try_from(Terrain::of_shape(&robot))?;
                modules = Some(robot.len() as i64);
            }
        }
    }
    if let Some(n) = modules {
        table.entry("modules").or_insert(toml::Value::Integer(n));
    }
    if let Some(toml::Value::Table(task)) = table.get_mut("task") {
        if let Some(file) = task.remove("file") {
            let file = file
                .as_str()
                .ok_or_else(|| anyhow!("`task.file` must be a file name"))?;
            let cells = shape_cells(&base.join(file))?;
            let cells: Vec<toml::Value> = cells
                .iter()
                .map(|c| toml::Value::Array(vec![c.x.into(), c.y.into()]))
                .collect();
            task.insert("cells".into(), toml::Value::Array(cells));
        }
    }
    Ok(())
}

/// `srmr world`: the start block among a terrain, as a shape file.
pub fn run(args: &WorldCommandArgs, out: &mut dyn Write) -> Result<()> {
    let terrain = terrain(&args.terrain)?;
    if args.modules == 0 || args.modules > srmr_learn::MAX_WORLD_MODULES {
        bail!(
            "--modules must be from 1 to {}, not {}",
            srmr_learn::MAX_WORLD_MODULES,
            args.modules
        );
    }
    let output = args.out.as_deref().map(Output::create).transpose()?;
    let (text, modules, obstacles) = if args.dimensions == 3 {
        let config = srmr_learn::LearnConfig {
            dimensions: 3,
            modules: args.modules,
            world: terrain,
            ..srmr_learn::LearnConfig::default()
        };
        srmr_learn::check_cubes(&config).map_err(|e| anyhow!("--world {}: {e}", args.terrain))?;
        let robot = config.cube_start();
        let text = CubeShape::render(robot.cells(), robot.obstacles());
        (text, robot.len(), robot.obstacles().len())
    } else {
        let robot = terrain
            .place(srmr_lattice::block_cells(args.modules))
            .map_err(|e| anyhow!("--world {}: {e}", args.terrain))?;
        let text = Shape::render_world(robot.cells(), robot.obstacles());
        (text, robot.len(), robot.obstacles().len())
    };
    match output {
        Some(mut file) => {
            file.write(text.as_bytes())?;
            file.commit()?;
            writeln!(
                out,
                "wrote {} ({} modules, {} obstacle cells)",
                file_name(args.out.as_deref()),
                modules,
                obstacles
            )?;
        }
        None => write!(out, "{text}")?,
    }
    Ok(())
}

fn file_name(path: Option<&Path>) -> String {
    path.map(|p| p.display().to_string()).unwrap_or_default()
}
