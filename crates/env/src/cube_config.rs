//! The environment of the 3D sliding-cube model (`docs/cubes.md`), and the
//! `dimensions` key that chooses between the two models.

use crate::config::{take_env_keys, EnvConfig, MaskKind, RewardTiming, ENV_KEYS, LEARN_KEYS};
use srmr_cubes::Robot;
use srmr_lattice::{KeyError, Task, TurnOrder};
use srmr_learn::{LearnConfig, Mode, SupportKind};

/// Keys of a 3D environment beyond the 2D ones.
pub const CUBE_KEYS: [&str; 3] = ["dimensions", "corners", "cubes"];

/// The keys a 3D environment refuses (its observation is K4's).
const SQUARE_ONLY: [&str; 1] = ["observation"];

fn bad(key: &str, problem: impl Into<String>) -> KeyError {
    KeyError {
        key: key.to_string(),
        problem: problem.into(),
    }
}

/// A checked 3D environment: a start robot among obstacles, and a task.
#[derive(Clone, Debug)]
pub struct CubeConfig {
    /// The start block of `modules` cubes (K5) among the terrain extruded
    /// across `y`, or the `cubes` world (K11).
    pub start: Robot,
    /// The task, read in the horizontal plane (K13). Default: East.
    pub task: Task,
    /// Time steps of an episode, `T`. Default: 50.
    pub steps: usize,
    /// Default: shuffled.
    pub order: TurnOrder,
    /// Centralized: every module gets the robot's reward (East: the mean
    /// displacement); distributed: its own. Default: centralized.
    pub mode: Mode,
    /// Executable: NOP and the moves that would execute; allowed: all 19
    /// (3D has no pre-screening). Default: executable.
    pub mask: MaskKind,
    pub rewards: RewardTiming,
    /// 26-bit observations: the 18 of K4 and the 8 corners. Default: false.
    pub corners: bool,
    /// The support bit (after the cell bits) and pre-screening, as in 3D
    /// learning (K12): what the `allowed` mask allows. Default: neither.
    pub space: srmr_learn::CubeSpace,
    /// The learning config read (`dimensions = 3`), for policies.
    pub learn: Box<LearnConfig>,
}

impl CubeConfig {
    /// Reads the keys of [`LEARN_KEYS`], [`ENV_KEYS`] and [`CUBE_KEYS`];
    /// `world` (a 2D terrain, extruded), `cubes` (a 3D shape file's world),
    /// `task`, `prescreen` and `support` as in a 3D learning config;
    /// `observation` is 2D's.
    pub fn from_table(mut table: toml::Table) -> Result<CubeConfig, KeyError> {
        table.remove("dimensions");
        let (mask, rewards) = take_env_keys(&mut table)?;
        let corners = match table.remove("corners") {
            Some(toml::Value::Boolean(b)) => b,
            Some(v) => return Err(bad("corners", format!("expected true or false, not {v}"))),
            None => false,
        };
        let mut learn = LearnConfig {
            dimensions: 3,
            ..LearnConfig::default()
        };
        // The robot's size first: a `cubes` world gives it, unless `modules` does.
        let size = table.remove("modules").or_else(|| {
            let start = table.get("cubes")?.get("start")?.as_array()?;
            Some(toml::Value::Integer(start.len() as i64))
        });
        if let Some(n) = size {
            learn = learn.with("modules", &n)?;
        }
        for (key, value) in table {
            if SQUARE_ONLY.contains(&key.as_str()) {
                return Err(bad(
                    &key,
                    "a 3D module observes the 18 cells of its faces and edges (docs/cubes.md K4; corners = true for 26; support for the support bit)",
                ));
            }
            if !LEARN_KEYS.contains(&key.as_str()) && key != "cubes" {
                return Err(bad(
                    &key,
                    format!(
                        "unknown key (expected one of {}, {}, {})",
                        LEARN_KEYS.join(", "),
                        ENV_KEYS.join(", "),
                        CUBE_KEYS.join(", ")
                    ),
                ));
            }
            learn = learn.with(&key, &value)?;
        }
        let learn = learn.resolve()?;
        Ok(CubeConfig {
            start: learn.cube_start(),
            task: srmr_learn::cube_task(&learn.task).map_err(|e| bad("task", e))?,
            steps: learn.steps,
            order: learn.order,
            mode: learn.mode,
            mask,
            rewards,
            corners,
            space: srmr_learn::CubeSpace::of(&learn),
            learn: Box::new(learn),
        })
    }

    pub fn modules(&self) -> usize {
        self.start.len()
    }

    /// The cell bits: 18, or 26 with corners.
    pub fn cell_bits(&self) -> usize {
        if self.corners {
            26
        } else {
            18
        }
    }

    /// The cell bits, and one more with the support bit.
    pub fn observation_bits(&self) -> usize {
        self.cell_bits() + usize::from(self.space.support != SupportKind::None)
    }
}

impl Default for CubeConfig {
    /// 15 cubes (4×2×2, one missing), 50 steps, shuffled, centralized.
    fn default() -> CubeConfig {
        CubeConfig::from_table(toml::Table::new()).expect("the default 3D config")
    }
}

/// An environment of either model, chosen by the `dimensions` key.
#[derive(Clone, Debug)]
pub enum AnyConfig {
    /// `dimensions = 2` (the default): sliding squares.
    Squares(EnvConfig),
    /// `dimensions = 3`: sliding cubes.
    Cubes(CubeConfig),
}

impl AnyConfig {
    /// Reads a table as [`EnvConfig::from_table`] or, with `dimensions =
    /// 3`, [`CubeConfig::from_table`].
    pub fn from_table(mut table: toml::Table) -> Result<AnyConfig, KeyError> {
        match table.get("dimensions") {
            None => {}
            Some(toml::Value::Integer(2)) => {
                table.remove("dimensions");
            }
            Some(toml::Value::Integer(3)) => {
                return CubeConfig::from_table(table).map(AnyConfig::Cubes)
            }
            Some(v) => return Err(bad("dimensions", format!("must be 2 or 3, not {v}"))),
        }
        if table.contains_key("corners") {
            return Err(bad("corners", "a 3D key (dimensions = 3)"));
        }
        EnvConfig::from_table(table).map(AnyConfig::Squares)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<AnyConfig, KeyError> {
        AnyConfig::from_table(text.parse().unwrap())
    }

    #[test]
    fn dimensions_choose_the_model_and_bad_keys_are_named() {
        assert!(matches!(read(""), Ok(AnyConfig::Squares(_))));
        assert!(matches!(read("dimensions = 2"), Ok(AnyConfig::Squares(_))));
        let Ok(AnyConfig::Cubes(c)) = read("dimensions = 3\nmodules = 8\ncorners = true") else {
            panic!("a 3D config")
        };
        assert_eq!((c.modules(), c.observation_bits()), (8, 26));
        assert_eq!(c.learn.dimensions, 3);
        let key = |text: &str| read(text).unwrap_err().key;
        assert_eq!(key("dimensions = 4"), "dimensions");
        assert_eq!(key("dimensions = \"3\""), "dimensions");
        assert_eq!(
            key("dimensions = 3\nworld = { terrain = \"cells\", cells = [] }"),
            "dimensions"
        );
        assert_eq!(
            key("dimensions = 3\nobservation = \"extended\""),
            "observation"
        );
        assert_eq!(key("dimensions = 3\nmodules = 0"), "modules");
        assert_eq!(key("dimensions = 3\nbogus = 1"), "bogus");
        assert_eq!(key("corners = true"), "corners");
        let flat = read("dimensions = 3\nworld = { terrain = \"flat\" }");
        assert!(flat.is_ok(), "{flat:?}");
    }
}
