//! Tasks: what the robot is rewarded for (`docs/worlds.md`). A task gives
//! each module's reward and the robot's over a run, and a success measure.

use crate::action::Cell;
use crate::flag::Flag;
use crate::world::KeyError;
use serde::{Deserialize, Serialize};

/// A task as configs write it: `[task]`, or `--task` on the command line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TaskSpec {
    /// Roll along `direction`: `"E"` (the paper's), `"W"`, `"N"`, `"S"`, or
    /// `[dx, dy]`, taken as a unit vector.
    Locomotion {
        #[serde(default)]
        direction: Direction,
    },
    /// Reach the cells from `min` to `max` (`[x, y]`, both included;
    /// `max` defaults to `min`, a single cell).
    Goal {
        min: [i32; 2],
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max: Option<[i32; 2]>,
    },
    /// Form the target shape `cells` (`[x, y]`, as many as modules),
    /// shifted by `offset`; with `relative` (the default) its westmost
    /// column is first put on the start robot's.
    Shape {
        cells: Vec<[i32; 2]>,
        #[serde(default = "yes")]
        relative: bool,
        #[serde(default)]
        offset: [i32; 2],
    },
}

fn yes() -> bool {
    true
}

impl Default for TaskSpec {
    fn default() -> TaskSpec {
        TaskSpec::Locomotion {
            direction: Direction::default(),
        }
    }
}

/// A direction of travel: a compass name or a vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Direction {
    Named(String),
    Vector([f64; 2]),
}

impl Default for Direction {
    fn default() -> Direction {
        Direction::Named("E".into())
    }
}

/// A point given in a task, at most `MAX_COORDINATE` from 0.
fn near(key: &str, v: [i32; 2]) -> Result<(), KeyError> {
    if v.iter().all(|c| c.unsigned_abs() <= MAX_COORDINATE as u32) {
        Ok(())
    } else {
        Err(bad(
            key,
            format!(
                "[{}, {}]: coordinates are at most {MAX_COORDINATE} from 0",
                v[0], v[1]
            ),
        ))
    }
}

fn bad(key: &str, problem: impl Into<String>) -> KeyError {
    KeyError {
        key: format!("task.{key}"),
        problem: problem.into(),
    }
}

/// The farthest a goal or target cell (or offset) may be from 0, in either
/// coordinate: far beyond any robot's reach in a run, and no sum overflows.
pub const MAX_COORDINATE: i32 = 10_000_000;

/// Cells of a goal region at most: pictures outline every one.
pub const MAX_GOAL_CELLS: i64 = 1 << 16;

/// A task, resolved against a start robot and its obstacles.
#[derive(Clone, Debug, PartialEq)]
pub enum Task {
    /// Reward: displacement along the unit vector `(ux, uy)`. The paper's is `(1, 0)`.
    Locomotion { ux: f64, uy: f64 },
    /// Reward: decrease of the distance to the region `min..=max`.
    Goal { min: Cell, max: Cell },
    /// Reward: gain in target cells occupied. `target` sorted.
    Shape { target: Vec<Cell> },
}

impl Default for Task {
    fn default() -> Task {
        Task::Locomotion { ux: 1.0, uy: 0.0 }
    }
}

/// The rewards of a run: each module's, and the robot's.
#[derive(Clone, Debug, PartialEq)]
pub struct Rewards {
    /// `R_i`, module `i`'s own reward (distributed learning).
    pub modules: Vec<f64>,
    /// The robot's reward (centralized learning, the learning curve).
    pub robot: f64,
}

impl TaskSpec {
    /// A task from its command-line spec (`--task`, and the Python
    /// binding's `task=`), reading a target shape file when it names one
    /// (its `#` cells; it must read as a robot).
    pub fn from_spec(spec: &str) -> Result<TaskSpec, String> {
        TaskSpec::parse_flag(spec, &|file| {
            crate::Shape::read(std::path::Path::new(file))
                .map(|s| s.cells().to_vec())
                .map_err(|e| e.to_string())
        })
    }

    /// Parses the command-line form: `east`/`locomotion[:direction=W]`,
    /// `goal:x=12,y=3[,x2=..,y2=..]`, or `shape:FILE[,absolute][,dx=..,dy=..]`
    /// (the shape file's `#` cells are the target).
    pub fn parse_flag(
        text: &str,
        read_shape: &dyn Fn(&str) -> Result<Vec<Cell>, String>,
    ) -> Result<TaskSpec, String> {
        let Flag { name, pairs, words } = Flag::parse(text);
        let int = |k: &str| -> Result<Option<i32>, String> {
            pairs
                .get(k)
                .map(|v| {
                    v.parse::<i32>()
                        .map_err(|_| format!("--task {name}: `{k}={v}` is not a whole number"))
                })
                .transpose()
        };
        let known = |allowed: &[&str], words_ok: usize| -> Result<(), String> {
            if let Some(k) = pairs.keys().find(|k| !allowed.contains(k)) {
                return Err(format!(
                    "--task {name}: unknown parameter `{k}` (expected {})",
                    allowed.join(", ")
                ));
            }
            if words.len() > words_ok {
                return Err(format!("--task {name}: unexpected `{}`", words[words_ok]));
            }
            Ok(())
        };
        match name {
            "east" | "locomotion" => {
                known(&["direction"], 0)?;
                let direction = match pairs.get("direction") {
                    None => Direction::default(),
                    Some(d) => Direction::Named(d.to_string()),
                };
                Ok(TaskSpec::Locomotion { direction })
            }
            "goal" => {
                known(&["x", "y", "x2", "y2"], 0)?;
                let (Some(x), Some(y)) = (int("x")?, int("y")?) else {
                    return Err("--task goal needs x= and y= (the goal cell)".into());
                };
                let max = match (int("x2")?, int("y2")?) {
                    (None, None) => None,
                    (x2, y2) => Some([x2.unwrap_or(x), y2.unwrap_or(y)]),
                };
                Ok(TaskSpec::Goal { min: [x, y], max })
            }
            "shape" => {
                known(&["dx", "dy"], 2)?;
                let Some(file) = words.first() else {
                    return Err("--task shape needs a shape file: `shape:FILE`".into());
                };
                let relative = match words.get(1).copied() {
                    None => true,
                    Some("absolute") => false,
                    Some(other) => {
                        return Err(format!(
                            "--task shape: unexpected `{other}` (expected `absolute`)"
                        ))
                    }
                };
                let cells = read_shape(file)?.iter().map(|c| [c.x, c.y]).collect();
                let offset = [int("dx")?.unwrap_or(0), int("dy")?.unwrap_or(0)];
                Ok(TaskSpec::Shape {
                    cells,
                    relative,
                    offset,
                })
            }
            other => Err(format!(
                "unknown task `{other}` (expected locomotion, goal or shape)"
            )),
        }
    }

    pub fn is_default(&self) -> bool {
        *self == TaskSpec::default()
    }

    /// The goal region `min..=max` (`max` defaults to `min`), checked on its
    /// own: coordinates in range, `max` North-East of `min`, not too many
    /// cells; whether any of them is free is for [`TaskSpec::resolve`].
    pub fn goal(min: [i32; 2], max: Option<[i32; 2]>) -> Result<Task, KeyError> {
        let max = max.unwrap_or(min);
        near("min", min)?;
        near("max", max)?;
        if max[0] < min[0] || max[1] < min[1] {
            return Err(bad("max", "must be North-East of `min` (or equal)"));
        }
        let side = |k: usize| i64::from(max[k]) - i64::from(min[k]) + 1;
        if side(0) * side(1) > MAX_GOAL_CELLS {
            return Err(bad(
                "max",
                format!("the region has more than {MAX_GOAL_CELLS} cells"),
            ));
        }
        Ok(Task::Goal {
            min: Cell::new(min[0], min[1]),
            max: Cell::new(max[0], max[1]),
        })
    }

    /// The task for a robot starting on `start` among `obstacles`, checked:
    /// a goal must have a free cell, a target shape one cell per module,
    /// none on an obstacle or below the ground.
    pub fn resolve(&self, start: &[Cell], obstacles: &[Cell]) -> Result<Task, KeyError> {
        let blocked = |c: &Cell| c.y < 0 || obstacles.binary_search(c).is_ok();
        match self {
            TaskSpec::Locomotion { direction } => {
                let (x, y) = match direction {
                    Direction::Named(n) => match n.as_str() {
                        "E" => (1.0, 0.0),
                        "W" => (-1.0, 0.0),
                        "N" => (0.0, 1.0),
                        "S" => (0.0, -1.0),
                        other => {
                            return Err(bad(
                                "direction",
                                format!(
                                    "unknown direction `{other}` (expected E, W, N, S or [dx, dy])"
                                ),
                            ))
                        }
                    },
                    Direction::Vector([x, y]) => (*x, *y),
                };
                let norm = (x * x + y * y).sqrt();
                if !(norm.is_finite() && norm > 0.0) {
                    return Err(bad(
                        "direction",
                        "must be a non-zero vector of finite numbers",
                    ));
                }
                Ok(Task::Locomotion {
                    ux: x / norm,
                    uy: y / norm,
                })
            }
            TaskSpec::Goal { min, max } => {
                let goal = TaskSpec::goal(*min, *max)?;
                let Task::Goal { min, max } = goal else {
                    unreachable!("a goal")
                };
                let free = (min.x..=max.x)
                    .flat_map(|x| (min.y..=max.y).map(move |y| Cell::new(x, y)))
                    .any(|c| !blocked(&c));
                if !free {
                    return Err(bad(
                        "min",
                        "the goal is inside an obstacle or the ground: no cell of it is free",
                    ));
                }
                Ok(goal)
            }
            TaskSpec::Shape {
                cells,
                relative,
                offset,
            } => {
                if cells.len() != start.len() {
                    return Err(bad(
                        "cells",
                        format!(
                            "the target shape has {} cells but the robot has {} modules",
                            cells.len(),
                            start.len()
                        ),
                    ));
                }
                for &c in cells.iter().chain([offset]) {
                    near("cells", c)?;
                }
                let shift = if *relative {
                    let west = |xs: &mut dyn Iterator<Item = i32>| xs.min().unwrap_or(0);
                    west(&mut start.iter().map(|c| c.x)) - west(&mut cells.iter().map(|c| c[0]))
                } else {
                    0
                };
                let mut target: Vec<Cell> = cells
                    .iter()
                    .map(|&[x, y]| Cell::new(x + shift + offset[0], y + offset[1]))
                    .collect();
                target.sort_unstable();
                if let Some(w) = target.windows(2).find(|w| w[0] == w[1]) {
                    return Err(bad("cells", format!("cell {} is listed twice", w[0])));
                }
                if let Some(c) = target.iter().find(|c| blocked(c)) {
                    return Err(bad(
                        "cells",
                        format!("target cell {c} is inside an obstacle or the ground"),
                    ));
                }
                Ok(Task::Shape { target })
            }
        }
    }
}

impl Task {
    /// Whether this is the paper's task, East locomotion.
    pub fn is_east(&self) -> bool {
        *self == Task::default()
    }

    /// A module's reward for a move from `from` to `to` (TD learners take
    /// it per turn; a module's `R_i` is it over the whole run).
    #[inline(always)]
    pub fn module_reward(&self, from: Cell, to: Cell) -> f64 {
        match self {
            Task::Locomotion { ux, uy } => {
                // `dx * 1 + dy * 0` is `dx` exactly: the paper's reward.
                (to.x - from.x) as f64 * ux + (to.y - from.y) as f64 * uy
            }
            Task::Goal { .. } => {
                self.distance(from.x as f64, from.y as f64)
                    - self.distance(to.x as f64, to.y as f64)
            }
            Task::Shape { target } => {
                let on = |c: Cell| target.binary_search(&c).is_ok() as i32 as f64;
                on(to) - on(from)
            }
        }
    }

    /// Every module's reward and the robot's for a run from `start` to
    /// `end` (module `i` from `start[i]` to `end[i]`). Locomotion: the
    /// robot's is the mean of its modules' (the centre of mass); goal: the
    /// decrease of the centre of mass's distance to the goal; shape: the
    /// gain in target cells occupied (the sum of its modules').
    pub fn rewards(&self, start: &[Cell], end: &[Cell]) -> Rewards {
        Rewards {
            modules: start
                .iter()
                .zip(end)
                .map(|(&a, &b)| self.module_reward(a, b))
                .collect(),
            robot: self.robot_reward(start, end),
        }
    }

    /// The robot's reward of [`Task::rewards`] alone, with nothing
    /// allocated (an environment pays it every step).
    pub fn robot_reward(&self, start: &[Cell], end: &[Cell]) -> f64 {
        let modules = || {
            start
                .iter()
                .zip(end)
                .map(|(&a, &b)| self.module_reward(a, b))
        };
        match self {
            Task::Locomotion { .. } => modules().sum::<f64>() / start.len().min(end.len()) as f64,
            Task::Goal { .. } => {
                let centre = |cells: &[Cell]| {
                    let n = cells.len() as f64;
                    (
                        cells.iter().map(|c| c.x as f64).sum::<f64>() / n,
                        cells.iter().map(|c| c.y as f64).sum::<f64>() / n,
                    )
                };
                let ((x0, y0), (x1, y1)) = (centre(start), centre(end));
                self.distance(x0, y0) - self.distance(x1, y1)
            }
            Task::Shape { .. } => modules().sum(),
        }
    }

    /// How far along the task a robot on `cells` is, for progress criteria
    /// (a test run is stuck when this advanced less than 0.5 over its last
    /// steps): locomotion, the centre of mass along the direction (East:
    /// its `x`); goal, minus its distance to the goal; shape, the target
    /// cells occupied.
    pub fn progress(&self, cells: &[Cell]) -> f64 {
        let n = cells.len() as f64;
        let x = cells.iter().map(|c| c.x as f64).sum::<f64>() / n;
        let y = || cells.iter().map(|c| c.y as f64).sum::<f64>() / n;
        match self {
            _ if self.is_east() => x,
            Task::Locomotion { ux, uy } => x * ux + y() * uy,
            Task::Goal { .. } => -self.distance(x, y()),
            Task::Shape { target } => cells
                .iter()
                .filter(|c| target.binary_search(c).is_ok())
                .count() as f64,
        }
    }

    /// Euclidean distance from a point to the goal region (0 inside it).
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        match self {
            Task::Goal { min, max } => {
                let gap = |v: f64, lo: i32, hi: i32| (lo as f64 - v).max(v - hi as f64).max(0.0);
                gap(x, min.x, max.x).hypot(gap(y, min.y, max.y))
            }
            _ => 0.0,
        }
    }

    /// The success measure of a robot on `cells`: for a goal, 1 when a
    /// module is in the region, else 0; for a shape, the fraction of target
    /// cells occupied; none for locomotion (its reward says it all).
    pub fn success(&self, cells: &[Cell]) -> Option<f64> {
        match self {
            Task::Locomotion { .. } => None,
            Task::Goal { min, max } => Some(
                cells
                    .iter()
                    .any(|c| (min.x..=max.x).contains(&c.x) && (min.y..=max.y).contains(&c.y))
                    as i32 as f64,
            ),
            Task::Shape { target } => {
                let on = cells
                    .iter()
                    .filter(|c| target.binary_search(c).is_ok())
                    .count();
                Some(on as f64 / target.len() as f64)
            }
        }
    }

    /// The cells a picture outlines: the goal region, or the target shape.
    pub fn outline(&self) -> Vec<Cell> {
        match self {
            Task::Locomotion { .. } => Vec::new(),
            Task::Goal { min, max } => (min.x..=max.x)
                .flat_map(|x| (min.y..=max.y).map(move |y| Cell::new(x, y)))
                .collect(),
            Task::Shape { target } => target.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(v: &[(i32, i32)]) -> Vec<Cell> {
        v.iter().map(|&(x, y)| Cell::new(x, y)).collect()
    }

    #[test]
    fn east_locomotion_is_the_mean_displacement() {
        let task = TaskSpec::default().resolve(&[], &[]).unwrap();
        assert!(task.is_east());
        let r = task.rewards(&cells(&[(0, 0), (1, 0)]), &cells(&[(3, 1), (1, 0)]));
        assert_eq!(r.modules, [3.0, 0.0]);
        assert_eq!(r.robot, 1.5);
        let west = TaskSpec::Locomotion {
            direction: Direction::Named("W".into()),
        };
        assert_eq!(
            west.resolve(&[], &[])
                .unwrap()
                .module_reward(Cell::new(2, 0), Cell::new(0, 0)),
            2.0
        );
    }

    #[test]
    fn goal_and_shape_rewards_and_success() {
        let goal = TaskSpec::Goal {
            min: [5, 0],
            max: None,
        }
        .resolve(&[], &[])
        .unwrap();
        assert_eq!(goal.module_reward(Cell::new(0, 0), Cell::new(2, 0)), 2.0);
        assert_eq!(goal.success(&cells(&[(5, 0)])), Some(1.0));
        assert_eq!(goal.success(&cells(&[(4, 0)])), Some(0.0));
        let start = cells(&[(3, 0), (4, 0)]);
        let shape = TaskSpec::Shape {
            cells: vec![[0, 0], [0, 1]],
            relative: true,
            offset: [0, 0],
        };
        let task = shape.resolve(&start, &[]).unwrap();
        assert_eq!(task.outline(), cells(&[(3, 0), (3, 1)]));
        let r = task.rewards(&start, &cells(&[(3, 0), (3, 1)]));
        assert_eq!((r.modules.clone(), r.robot), (vec![0.0, 1.0], 1.0));
        assert_eq!(task.success(&cells(&[(3, 0), (3, 1)])), Some(1.0));
    }

    #[test]
    fn bad_tasks_are_refused() {
        let obstacle = cells(&[(5, 0)]);
        let e = TaskSpec::Goal {
            min: [5, 0],
            max: None,
        }
        .resolve(&[], &obstacle)
        .unwrap_err();
        assert!(e.problem.contains("inside an obstacle"), "{e}");
        let e = TaskSpec::Shape {
            cells: vec![[0, 0]],
            relative: true,
            offset: [0, 0],
        }
        .resolve(&cells(&[(0, 0), (1, 0)]), &[])
        .unwrap_err();
        assert!(e.problem.contains("1 cells but the robot has 2"), "{e}");
        let e = TaskSpec::Locomotion {
            direction: Direction::Vector([0.0, 0.0]),
        }
        .resolve(&[], &[])
        .unwrap_err();
        assert_eq!(e.key, "task.direction");
        let no_files = |_: &str| -> Result<Vec<Cell>, String> { Err("no".into()) };
        assert!(TaskSpec::parse_flag("dance", &no_files)
            .unwrap_err()
            .contains("unknown task"));
        assert!(TaskSpec::parse_flag("goal:x=1", &no_files)
            .unwrap_err()
            .contains("needs x= and y="));
        assert_eq!(
            TaskSpec::parse_flag("goal:x=1,y=2", &no_files).unwrap(),
            TaskSpec::Goal {
                min: [1, 2],
                max: None
            }
        );
    }
}
