//! Worlds beyond flat ground (`docs/worlds.md`): static obstacle cells from
//! named terrain generators or listed cells, around a start robot.

use crate::action::Cell;
use crate::flag::Flag;
use crate::limits::MAX_OBSTACLES;
use crate::robot::{InvalidRobot, Robot};
use crate::task::{Task, TaskSpec};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::fmt;

/// The largest height, rise, run, length or count a generator takes, and
/// the farthest `at` from `x = 0`.
pub const MAX_EXTENT: i32 = 100_000;

/// The terrain of a world: `[world]` in a config, `--world` on the command
/// line. Every generator's obstacles stand on the ground row `y = 0` (the
/// tunnel's ceiling on its two end pillars), starting at column `at`;
/// without `at`, two columns East of the start robot's East edge (one free
/// column between them).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "terrain", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Terrain {
    /// The paper's world: ground only, below `y = 0`.
    #[default]
    Flat,
    /// A block `height` cells high and `length` wide (default 50).
    Step {
        height: i32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<i32>,
        #[serde(default = "plateau")]
        length: i32,
    },
    /// `count` steps, each `rise` higher and `run` wide, then a top
    /// `length` wide (default 50).
    Stairs {
        rise: i32,
        run: i32,
        count: i32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<i32>,
        #[serde(default = "plateau")]
        length: i32,
    },
    /// A wall `height` high and `thickness` wide (default 1).
    Wall {
        height: i32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<i32>,
        #[serde(default = "one")]
        thickness: i32,
    },
    /// A ceiling row at `y = height` over `length` columns (default 10),
    /// held by a pillar at each end beyond them: the passage under it is
    /// `height` rows high.
    Tunnel {
        height: i32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<i32>,
        #[serde(default = "ten")]
        length: i32,
    },
    /// `length` columns (default 50) of heights drawn uniformly from
    /// `0..=height` by the generator seeded with `seed` (default 0).
    Rough {
        height: i32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<i32>,
        #[serde(default = "plateau")]
        length: i32,
        #[serde(default)]
        seed: u64,
    },
    /// Obstacle cells listed as `[x, y]` (a shape file's `X` cells), and
    /// optionally the start robot's cells (its `#` cells) instead of the
    /// start block.
    Cells {
        cells: Vec<[i32; 2]>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        start: Option<Vec<[i32; 2]>>,
    },
}

fn plateau() -> i32 {
    50
}
fn one() -> i32 {
    1
}
fn ten() -> i32 {
    10
}

/// A value that cannot be used: which key, and why. Terrains and tasks
/// name theirs as configs write them (`world.height`, `task.min`; `world`
/// for the world as a whole); `srmr-learn`'s `ConfigError` is this type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyError {
    /// The key, dotted.
    pub key: String,
    pub problem: String,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.key, self.problem)
    }
}

impl std::error::Error for KeyError {}

fn bad(key: &str, problem: impl Into<String>) -> KeyError {
    KeyError {
        key: format!("world.{key}"),
        problem: problem.into(),
    }
}

impl Terrain {
    /// The generator names, for messages.
    pub const NAMES: [&'static str; 7] =
        ["flat", "step", "stairs", "wall", "tunnel", "rough", "cells"];

    pub fn is_flat(&self) -> bool {
        *self == Terrain::Flat
    }

    /// The start robot's cells when the terrain names them.
    pub fn start(&self) -> Option<Vec<Cell>> {
        match self {
            Terrain::Cells {
                start: Some(cells), ..
            } => Some(cells.iter().map(|&[x, y]| Cell::new(x, y)).collect()),
            _ => None,
        }
    }

    /// The obstacle cells around a start robot whose East edge is `east`,
    /// every parameter checked first.
    pub fn obstacles(&self, east: i32) -> Result<Vec<Cell>, KeyError> {
        let size = |key: &str, v: i32, min: i32| {
            if (min..=MAX_EXTENT).contains(&v) {
                Ok(v)
            } else {
                Err(bad(
                    key,
                    format!("must be from {min} to {MAX_EXTENT}, not {v}"),
                ))
            }
        };
        let at = |at: &Option<i32>| match *at {
            Some(x) if x.abs() > MAX_EXTENT => Err(bad(
                "at",
                format!("must be from -{MAX_EXTENT} to {MAX_EXTENT}, not {x}"),
            )),
            Some(x) => Ok(x),
            None => Ok(east.saturating_add(2)),
        };
        // Columns `x0..x0+width` filled from y = 0 up to `height(x)`.
        let columns = |x0: i32,
                       width: i32,
                       height: &dyn Fn(i32) -> i32|
         -> Result<Vec<Cell>, KeyError> {
            let total: i64 = (0..width).map(|i| i64::from(height(i))).sum();
            if total > MAX_OBSTACLES as i64 {
                return Err(KeyError {
                    key: "world".into(),
                    problem: format!("{total} obstacle cells; srmr holds at most {MAX_OBSTACLES}"),
                });
            }
            Ok((0..width)
                .flat_map(|i| (0..height(i)).map(move |y| Cell::new(x0 + i, y)))
                .collect())
        };
        match self {
            Terrain::Flat => Ok(Vec::new()),
            Terrain::Step {
                height,
                at: x,
                length,
            } => {
                let (h, l) = (size("height", *height, 1)?, size("length", *length, 1)?);
                columns(at(x)?, l, &|_| h)
            }
            Terrain::Stairs {
                rise,
                run,
                count,
                at: x,
                length,
            } => {
                let (r, w) = (size("rise", *rise, 1)?, size("run", *run, 1)?);
                let (n, l) = (size("count", *count, 1)?, size("length", *length, 1)?);
                if i64::from(r) * i64::from(n) > i64::from(MAX_EXTENT) {
                    return Err(bad(
                        "count",
                        format!("rise × count must be at most {MAX_EXTENT}"),
                    ));
                }
                let width = (i64::from(w) * i64::from(n - 1) + i64::from(l))
                    .min(i64::from(MAX_EXTENT) * 2) as i32;
                columns(at(x)?, width, &|i| r * (i / w + 1).min(n))
            }
            Terrain::Wall {
                height,
                at: x,
                thickness,
            } => {
                let (h, t) = (
                    size("height", *height, 1)?,
                    size("thickness", *thickness, 1)?,
                );
                columns(at(x)?, t, &|_| h)
            }
            Terrain::Tunnel {
                height,
                at: x,
                length,
            } => {
                let (h, l) = (size("height", *height, 1)?, size("length", *length, 1)?);
                let x0 = at(x)?;
                // Pillars at x0 and x0 + l + 1, the ceiling on top of them.
                let mut cells = columns(x0, 1, &|_| h + 1)?;
                cells.extend((1..=l).map(|i| Cell::new(x0 + i, h)));
                cells.extend((0..=h).map(|y| Cell::new(x0 + l + 1, y)));
                Ok(cells)
            }
            Terrain::Rough {
                height,
                at: x,
                length,
                seed,
            } => {
                let (h, l) = (size("height", *height, 1)?, size("length", *length, 1)?);
                let mut rng = crate::SimRng::seed_from_u64(*seed);
                let heights: Vec<i32> = (0..l).map(|_| rng.random_range(0..=h)).collect();
                columns(at(x)?, l, &|i| heights[i as usize])
            }
            Terrain::Cells { cells, .. } => {
                if cells.len() > MAX_OBSTACLES {
                    return Err(bad(
                        "cells",
                        format!("{} cells; srmr holds at most {MAX_OBSTACLES}", cells.len()),
                    ));
                }
                match cells.iter().find(|c| c[1] < 0) {
                    Some(c) => Err(bad(
                        "cells",
                        format!("obstacle [{}, {}] is below the ground (y < 0)", c[0], c[1]),
                    )),
                    None => Ok(cells.iter().map(|&[x, y]| Cell::new(x, y)).collect()),
                }
            }
        }
    }

    /// The start robot among this terrain: the terrain's own start cells,
    /// or `block` (the start block of SPEC section 6), checked.
    pub fn place(&self, block: Vec<Cell>) -> Result<Robot, KeyError> {
        let cells = self.start().unwrap_or(block);
        let east = cells.iter().map(|c| c.x).max().unwrap_or(0);
        let obstacles = self.obstacles(east)?;
        Robot::with_obstacles(cells, obstacles).map_err(|e| {
            let problem = match e {
                InvalidRobot::OnObstacle(c) => {
                    format!("the start robot overlaps the terrain: module at {c} is on an obstacle (move the terrain with `at`)")
                }
                other => format!("the start robot: {other}"),
            };
            KeyError {
                key: "world".into(),
                problem,
            }
        })
    }

    /// The terrain of a shape file: its `X` cells, and its `#` cells as the start.
    pub fn of_shape(robot: &Robot) -> Terrain {
        let pair = |c: &Cell| [c.x, c.y];
        Terrain::Cells {
            cells: robot.obstacles().iter().map(pair).collect(),
            start: Some(robot.cells().iter().map(pair).collect()),
        }
    }

    /// A terrain from its command-line spec (`--world`, and the Python
    /// binding's `world=`): a generator (`step:height=2`) or a shape file
    /// whose `X` cells are the obstacles and `#` cells the start robot.
    pub fn from_spec(spec: &str) -> Result<Terrain, String> {
        let name = spec.split(':').next().unwrap_or_default().trim();
        if spec.contains(':') || Terrain::NAMES.contains(&name) {
            return Terrain::parse_flag(spec);
        }
        let path = std::path::Path::new(spec);
        if !path.exists() && !spec.ends_with(".shape") {
            return Err(format!(
                "unknown terrain `{spec}` (expected one of {}, or a shape file)",
                Terrain::NAMES.join(", ")
            ));
        }
        let shape = crate::Shape::read(path).map_err(|e| e.to_string())?;
        Ok(Terrain::of_shape(&shape.into_robot()))
    }

    /// Parses the command-line form `NAME[:KEY=VALUE,...]`, e.g.
    /// `step:height=2,at=8` (the keys and values of the `[world]` table).
    pub fn parse_flag(text: &str) -> Result<Terrain, String> {
        let flag = Flag::parse(text);
        let name = flag.name;
        if let Some(word) = flag.words.first() {
            return Err(format!("`{word}`: expected KEY=VALUE"));
        }
        let mut table = toml::Table::new();
        table.insert("terrain".into(), toml::Value::String(name.into()));
        for (key, value) in flag.pairs {
            let value = value
                .parse::<i64>()
                .map_err(|_| format!("`{key}={value}`: expected a whole number"))?;
            table.insert(key.into(), toml::Value::Integer(value));
        }
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| {
                let m = e.message().trim().to_string();
                if m.contains("unknown variant") {
                    format!(
                        "unknown terrain `{name}` (expected one of {})",
                        Terrain::NAMES.join(", ")
                    )
                } else {
                    m
                }
            })
    }
}

/// A world: the start robot among its obstacles, and the task.
#[derive(Clone, Debug)]
pub struct World {
    pub start: Robot,
    pub task: Task,
}

impl World {
    /// The paper's world: flat ground, East locomotion.
    pub fn flat(start: Robot) -> World {
        World {
            start,
            task: Task::default(),
        }
    }

    /// `terrain` around `block` (or the terrain's own start), with `task`
    /// resolved against it; each error names its key.
    pub fn new(terrain: &Terrain, task: &TaskSpec, block: Vec<Cell>) -> Result<World, KeyError> {
        let start = terrain.place(block)?;
        let task = task.resolve(start.cells(), start.obstacles())?;
        Ok(World { start, task })
    }

    /// The same terrain and task with `start` (checked among the obstacles).
    pub fn with_start(&self, start: Robot) -> Result<World, KeyError> {
        let start = start
            .among(self.start.obstacles().to_vec())
            .map_err(|e| KeyError {
                key: "world".into(),
                problem: format!("the start robot: {e}"),
            })?;
        Ok(World {
            start,
            task: self.task.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(t: &Terrain) -> Vec<(i32, i32)> {
        let mut v: Vec<_> = t.obstacles(4).unwrap().iter().map(|c| (c.x, c.y)).collect();
        v.sort();
        v
    }

    #[test]
    fn generators_build_what_they_say() {
        let step = Terrain::parse_flag("step:height=2,length=2").unwrap();
        assert_eq!(cells(&step), [(6, 0), (6, 1), (7, 0), (7, 1)]);
        let stairs = Terrain::parse_flag("stairs:rise=1,run=1,count=2,length=1,at=0").unwrap();
        assert_eq!(cells(&stairs), [(0, 0), (1, 0), (1, 1)]);
        let wall = Terrain::parse_flag("wall:height=3,at=9").unwrap();
        assert_eq!(cells(&wall), [(9, 0), (9, 1), (9, 2)]);
        let tunnel = Terrain::parse_flag("tunnel:height=1,length=1,at=0").unwrap();
        assert_eq!(cells(&tunnel), [(0, 0), (0, 1), (1, 1), (2, 0), (2, 1)]);
        let rough = Terrain::parse_flag("rough:height=3,length=20,seed=5").unwrap();
        let again = Terrain::parse_flag("rough:height=3,length=20,seed=5").unwrap();
        assert_eq!(cells(&rough), cells(&again));
        assert!(cells(&rough)
            .iter()
            .all(|&(x, y)| (6..26).contains(&x) && y < 3));
    }

    #[test]
    fn bad_generators_name_the_parameter() {
        let e = |s: &str| {
            Terrain::parse_flag(s).and_then(|t| t.obstacles(0).map_err(|e| e.to_string()))
        };
        assert!(e("hill").unwrap_err().contains("unknown terrain `hill`"));
        assert!(e("step:height=0").unwrap_err().contains("world.height"));
        assert!(e("step").unwrap_err().contains("height"));
        assert!(e("step:height=1,width=3").unwrap_err().contains("width"));
        assert!(e("step:height=x").unwrap_err().contains("whole number"));
        assert!(e("rough:height=100000,length=100000")
            .unwrap_err()
            .contains("obstacle cells"));
    }

    #[test]
    fn a_start_on_the_terrain_is_refused() {
        let block = crate::robot::block_cells(4);
        assert!(Terrain::Flat.place(block.clone()).is_ok());
        let wall = Terrain::parse_flag("wall:height=2,at=1").unwrap();
        let e = wall.place(block.clone()).unwrap_err();
        assert!(e.problem.contains("overlaps"), "{e}");
        let step = Terrain::parse_flag("step:height=1").unwrap();
        assert_eq!(step.place(block).unwrap().obstacles()[0], Cell::new(3, 0));
    }
}
