//! Changes during a trial (`docs/adapt.md`): modules that fail, leave or
//! join, obstacles that appear or go, a task that is replaced. A
//! [`ChangeSpec`] is a `[[change]]` table as written; [`Conditions`] is
//! what a change acts on (the robot, its task, the failed modules), and
//! [`Conditions::apply`] makes one change or says why it cannot.

use crate::action::Cell;
use crate::robot::Robot;
use crate::task::{Task, TaskSpec};
use crate::world::{KeyError, Terrain};
use rand::seq::SliceRandom;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Modules named by index, or a count drawn at random.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Pick {
    Count(usize),
    Modules(Vec<usize>),
}

/// New modules: at named cells, or a count placed on the lowest columns.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum NewModules {
    Count(usize),
    Cells(Vec<[i32; 2]>),
}

/// A `[[change]]` table: a time and one kind of change.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChangeSpec {
    /// The learning episode (episodic regime) from which the change holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episode: Option<u64>,
    /// The time step of a long run (a multiple of the window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fail: Option<Pick>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remove: Option<Vec<usize>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub add: Option<NewModules>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<Vec<[i32; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clear: Option<Vec<[i32; 2]>>,
    /// A `--world` spec (`"step:height=2"`) or a `[world]`-style table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<toml::Value>,
    /// A `--task` spec (`"goal:x=12,y=3"`) or a `[task]`-style table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<toml::Value>,
}

/// What a change does.
#[derive(Clone, Debug, PartialEq)]
pub enum ChangeKind {
    Fail(Pick),
    Remove(Vec<usize>),
    Add(NewModules),
    Obstacles(Vec<Cell>),
    Clear(Vec<Cell>),
    Terrain(Terrain),
    Task(TaskSpec),
}

impl ChangeKind {
    /// The key that names the kind in a `[[change]]` table.
    pub fn key(&self) -> &'static str {
        match self {
            ChangeKind::Fail(_) => "fail",
            ChangeKind::Remove(_) => "remove",
            ChangeKind::Add(_) => "add",
            ChangeKind::Obstacles(_) => "obstacles",
            ChangeKind::Clear(_) => "clear",
            ChangeKind::Terrain(_) => "terrain",
            ChangeKind::Task(_) => "task",
        }
    }
}

/// A change, read and checked on its own: when (an episode, or a step of a
/// long run) and what.
#[derive(Clone, Debug, PartialEq)]
pub struct Change {
    pub at: u64,
    pub kind: ChangeKind,
}

/// A terrain or task written as its command-line spec or as a table.
fn spec_or_table<T: serde::de::DeserializeOwned>(
    v: &toml::Value,
    from_spec: fn(&str) -> Result<T, String>,
) -> Result<T, String> {
    match v {
        toml::Value::String(s) => from_spec(s),
        other => other
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| e.message().trim().to_string()),
    }
}

fn cells(list: &[[i32; 2]]) -> Vec<Cell> {
    list.iter().map(|&[x, y]| Cell::new(x, y)).collect()
}

impl ChangeSpec {
    /// This table read as change `j` of the list: in a long run with
    /// windows of `window` steps (`Some`), or episodic (`None`). Errors name
    /// `change[j].KEY`.
    pub fn read(&self, j: usize, window: Option<u64>) -> Result<Change, KeyError> {
        let bad = |key: &str, problem: String| KeyError {
            key: format!("change[{j}]{}{key}", if key.is_empty() { "" } else { "." }),
            problem,
        };
        let at = match (self.episode, self.step, window) {
            (Some(k), None, None) => k,
            (None, Some(t), Some(w)) if t % w == 0 => t / w,
            (None, Some(t), Some(w)) => {
                return Err(bad(
                    "step",
                    format!("{t} is not a multiple of the window ({w} steps): changes happen between windows"),
                ))
            }
            (_, _, None) => return Err(bad("episode", "the episodic regime times a change by `episode = K` (alone)".into())),
            (_, _, Some(_)) => return Err(bad("step", "a long run times a change by `step = T` (alone)".into())),
        };
        let mut kinds = Vec::new();
        if let Some(p) = &self.fail {
            kinds.push(ChangeKind::Fail(p.clone()));
        }
        if let Some(m) = &self.remove {
            kinds.push(ChangeKind::Remove(m.clone()));
        }
        if let Some(a) = &self.add {
            if window.is_some() && matches!(a, NewModules::Cells(_)) {
                return Err(bad("add", "a long run adds a count of modules (`add = N`): cells are known only in the episodic regime".into()));
            }
            kinds.push(ChangeKind::Add(a.clone()));
        }
        if let Some(c) = &self.obstacles {
            kinds.push(ChangeKind::Obstacles(cells(c)));
        }
        if let Some(c) = &self.clear {
            kinds.push(ChangeKind::Clear(cells(c)));
        }
        if let Some(v) = &self.terrain {
            let terrain = spec_or_table(v, Terrain::from_spec).map_err(|e| bad("terrain", e))?;
            match terrain {
                Terrain::Flat => {
                    return Err(bad(
                        "terrain",
                        "`flat` adds no obstacle (use `clear` to take some away)".into(),
                    ))
                }
                Terrain::Cells { start: Some(_), .. } => {
                    return Err(bad(
                        "terrain",
                        "a change cannot set the start robot (a shape file's `#` cells)".into(),
                    ))
                }
                t => kinds.push(ChangeKind::Terrain(t)),
            }
        }
        if let Some(v) = &self.task {
            let task = spec_or_table(v, TaskSpec::from_spec).map_err(|e| bad("task", e))?;
            kinds.push(ChangeKind::Task(task));
        }
        match kinds.len() {
            1 => Ok(Change {
                at,
                kind: kinds.pop().expect("one"),
            }),
            0 => Err(bad("", "names no change (expected one of fail, remove, add, obstacles, clear, terrain, task)".into())),
            _ => Err(bad(
                "",
                format!(
                    "names {} changes ({}): one a table",
                    kinds.len(),
                    kinds.iter().map(ChangeKind::key).collect::<Vec<_>>().join(", ")
                ),
            )),
        }
    }
}

/// What a change acts on.
#[derive(Clone, Debug)]
pub struct Conditions {
    /// The start robot (episodic) or the robot as it is (long run), among
    /// the obstacles.
    pub robot: Robot,
    pub task: Task,
    /// Per module: it has failed (always NOP).
    pub failed: Vec<bool>,
}

/// What a change did to the modules, for the learners.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Effect {
    /// Modules removed, by their index before the change, ascending.
    pub removed: Vec<usize>,
    /// Modules added (they take the last indices).
    pub added: usize,
}

/// Why a change was not made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Unmade {
    /// It can never be made (a module that does not exist, a cell that is
    /// not an obstacle).
    Refused(String),
    /// The robot as it is does not allow it (a removal that would cut the
    /// robot, an obstacle on a module): in a long run it may later.
    Waits(String),
}

impl Unmade {
    pub fn message(&self) -> &str {
        match self {
            Unmade::Refused(m) | Unmade::Waits(m) => m,
        }
    }
}

/// Replaces a random pick (`fail = N`) with the modules it draws from
/// `rng` among those not `failed`, so that every arm fails the same ones.
pub fn draw<R: Rng + ?Sized>(
    failed: &[bool],
    kind: &ChangeKind,
    rng: &mut R,
) -> Result<ChangeKind, Unmade> {
    match kind {
        ChangeKind::Fail(Pick::Count(n)) => {
            let mut working: Vec<usize> = (0..failed.len()).filter(|&i| !failed[i]).collect();
            if *n == 0 || *n > working.len() {
                return Err(Unmade::Refused(format!(
                    "cannot fail {n} modules: {} have not failed",
                    working.len()
                )));
            }
            working.shuffle(rng);
            working.truncate(*n);
            working.sort_unstable();
            Ok(ChangeKind::Fail(Pick::Modules(working)))
        }
        other => Ok(other.clone()),
    }
}

/// The modules' part of a change, where the robot's cells play no part:
/// `failed` (one entry per module) as it is after the change, and the
/// modules removed (ascending). Checks the indices a change names.
pub fn roster(failed: &mut Vec<bool>, kind: &ChangeKind) -> Result<Vec<usize>, Unmade> {
    let n = failed.len();
    let indices = |list: &[usize], what: &str| -> Result<Vec<usize>, Unmade> {
        let mut v = list.to_vec();
        v.sort_unstable();
        if let Some(&i) = v.iter().find(|&&i| i >= n) {
            return Err(Unmade::Refused(format!(
                "no module {i} to {what}: the robot has {n} (0 to {})",
                n - 1
            )));
        }
        if let Some(w) = v.windows(2).find(|w| w[0] == w[1]) {
            return Err(Unmade::Refused(format!("module {} is listed twice", w[0])));
        }
        if v.is_empty() {
            return Err(Unmade::Refused(format!("names no module to {what}")));
        }
        Ok(v)
    };
    match kind {
        ChangeKind::Fail(Pick::Count(_)) => Err(Unmade::Refused(
            "a random pick is drawn before it is made".into(),
        )),
        ChangeKind::Fail(Pick::Modules(list)) => {
            let v = indices(list, "fail")?;
            if let Some(&i) = v.iter().find(|&&i| failed[i]) {
                return Err(Unmade::Refused(format!("module {i} has failed already")));
            }
            v.iter().for_each(|&i| failed[i] = true);
            Ok(Vec::new())
        }
        ChangeKind::Remove(list) => {
            let v = indices(list, "remove")?;
            if v.len() == n {
                return Err(Unmade::Refused("would remove every module".into()));
            }
            let mut i = 0;
            failed.retain(|_| {
                i += 1;
                v.binary_search(&(i - 1)).is_err()
            });
            Ok(v)
        }
        ChangeKind::Add(NewModules::Count(0)) => Err(Unmade::Refused("adds no module".into())),
        ChangeKind::Add(NewModules::Count(k)) => {
            failed.resize(n + k, false);
            Ok(Vec::new())
        }
        ChangeKind::Add(NewModules::Cells(list)) if list.is_empty() => {
            Err(Unmade::Refused("adds no module".into()))
        }
        ChangeKind::Add(NewModules::Cells(list)) => {
            failed.resize(n + list.len(), false);
            Ok(Vec::new())
        }
        _ => Ok(Vec::new()),
    }
}

impl Conditions {
    pub fn new(robot: Robot, task: Task) -> Conditions {
        let failed = vec![false; robot.len()];
        Conditions {
            robot,
            task,
            failed,
        }
    }

    /// Whether some module has failed.
    pub fn any_failed(&self) -> bool {
        self.failed.iter().any(|&f| f)
    }

    /// Makes `kind` (drawn first by [`draw`]: no random pick left), or
    /// says why not; a change not made changes nothing.
    pub fn apply(&mut self, kind: &ChangeKind) -> Result<Effect, Unmade> {
        let n = self.robot.len();
        let mut failed = self.failed.clone();
        let removed = roster(&mut failed, kind)?;
        let effect = match kind {
            ChangeKind::Fail(_) => Effect::default(),
            ChangeKind::Remove(_) => {
                let keep = |i: &usize| removed.binary_search(i).is_err();
                let rest: Vec<Cell> = (0..n).filter(keep).map(|i| self.robot.cell(i)).collect();
                self.robot =
                    Robot::with_obstacles(rest, self.robot.obstacles().to_vec()).map_err(|e| {
                        Unmade::Waits(format!("the rest would not be a valid robot: {e}"))
                    })?;
                Effect { removed, added: 0 }
            }
            ChangeKind::Add(new) => {
                let added = match new {
                    NewModules::Cells(list) => self.add_cells(&cells(list))?,
                    NewModules::Count(k) => self.add_count(*k)?,
                };
                Effect {
                    removed: Vec::new(),
                    added,
                }
            }
            ChangeKind::Obstacles(list) => self.add_obstacles(list)?,
            ChangeKind::Terrain(terrain) => {
                let east = self.robot.cells().iter().map(|c| c.x).max().unwrap_or(0);
                let list = terrain
                    .obstacles(east)
                    .map_err(|e| Unmade::Refused(e.to_string()))?;
                self.add_obstacles(&list)?
            }
            ChangeKind::Clear(list) => {
                if list.is_empty() {
                    return Err(Unmade::Refused("clears no obstacle".into()));
                }
                if let Some(c) = list.iter().find(|&&c| !self.robot.is_obstacle(c)) {
                    return Err(Unmade::Refused(format!("{c} is not an obstacle")));
                }
                let rest: Vec<Cell> = self
                    .robot
                    .obstacles()
                    .iter()
                    .copied()
                    .filter(|c| !list.contains(c))
                    .collect();
                self.robot = self
                    .robot
                    .among(rest)
                    .map_err(|e| Unmade::Waits(format!("the robot would not be valid: {e}")))?;
                Effect::default()
            }
            ChangeKind::Task(spec) => {
                self.task = spec
                    .resolve(self.robot.cells(), self.robot.obstacles())
                    .map_err(|e| Unmade::Refused(e.to_string()))?;
                Effect::default()
            }
        };
        self.failed = failed;
        Ok(effect)
    }

    fn add_obstacles(&mut self, list: &[Cell]) -> Result<Effect, Unmade> {
        if list.is_empty() {
            return Err(Unmade::Refused("adds no obstacle".into()));
        }
        if let Some(c) = list.iter().find(|c| c.y < 0) {
            return Err(Unmade::Refused(format!(
                "obstacle at {c} is below the ground (y < 0)"
            )));
        }
        if let Some(c) = list.iter().find(|&&c| self.robot.is_occupied(c)) {
            return Err(Unmade::Waits(format!(
                "obstacle at {c} would be on a module"
            )));
        }
        let mut all = self.robot.obstacles().to_vec();
        all.extend_from_slice(list);
        self.robot = self
            .robot
            .among(all)
            .map_err(|e| Unmade::Refused(format!("the robot would not be valid: {e}")))?;
        Ok(Effect::default())
    }

    fn add_cells(&mut self, list: &[Cell]) -> Result<usize, Unmade> {
        let mut all = self.robot.cells().to_vec();
        for &c in list {
            if all.contains(&c) || self.robot.is_blocked(c) {
                return Err(Unmade::Refused(format!("cell {c} is not free")));
            }
            let touches = [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|&d| all.contains(&c.offset(d)));
            if !touches {
                return Err(Unmade::Refused(format!(
                    "cell {c} touches neither the robot nor a cell listed before it"
                )));
            }
            all.push(c);
        }
        self.rebuild(all, list.len())
    }

    fn add_count(&mut self, k: usize) -> Result<usize, Unmade> {
        let mut all = self.robot.cells().to_vec();
        for _ in 0..k {
            let mut tops: Vec<Cell> = Vec::new();
            for &c in &all {
                match tops.iter_mut().find(|t| t.x == c.x) {
                    Some(t) if t.y < c.y => *t = c,
                    Some(_) => {}
                    None => tops.push(c),
                }
            }
            tops.sort_unstable_by_key(|t| (t.y, t.x));
            let spot = tops
                .iter()
                .map(|t| t.offset((0, 1)))
                .find(|&c| !self.robot.is_blocked(c))
                .ok_or_else(|| {
                    Unmade::Waits("no column has a free cell above its top module".into())
                })?;
            all.push(spot);
        }
        self.rebuild(all, k)
    }

    fn rebuild(&mut self, cells: Vec<Cell>, added: usize) -> Result<usize, Unmade> {
        self.robot = Robot::with_obstacles(cells, self.robot.obstacles().to_vec())
            .map_err(|e| Unmade::Refused(format!("the robot would not be valid: {e}")))?;
        Ok(added)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stream;

    fn read(toml_text: &str, window: Option<u64>) -> Result<Change, KeyError> {
        let spec: ChangeSpec = toml::from_str(toml_text).unwrap();
        spec.read(3, window)
    }

    fn block() -> Conditions {
        Conditions::new(Robot::block(15).unwrap(), Task::default())
    }

    #[test]
    fn tables_read_as_one_change_each() {
        let c = read("episode = 5\nfail = [1, 2]", None).unwrap();
        assert_eq!(
            (c.at, c.kind),
            (5, ChangeKind::Fail(Pick::Modules(vec![1, 2])))
        );
        assert_eq!(read("step = 100\nadd = 2", Some(50)).unwrap().at, 2);
        let e = |t: &str, w| read(t, w).unwrap_err().to_string();
        assert!(
            e("episode = 5", None).contains("change[3]"),
            "{}",
            e("episode = 5", None)
        );
        assert!(e("episode = 5\nfail = 1\nremove = [2]", None).contains("fail, remove"));
        assert!(e("step = 75\nfail = 1", Some(50)).contains("multiple of the window"));
        assert!(e("episode = 7\nfail = 1", Some(50)).contains("`step = T`"));
        assert!(e("step = 50\nadd = [[0, 3]]", Some(50)).contains("change[3].add"));
        assert!(e("episode = 1\nterrain = \"hill\"", None).contains("change[3].terrain"));
        assert!(e("episode = 1\ntask = \"goal:x=1\"", None).contains("change[3].task"));
    }

    #[test]
    fn failures_are_drawn_once_and_refused_twice() {
        let mut c = block();
        let pick = ChangeKind::Fail(Pick::Count(3));
        let kind = draw(&c.failed, &pick, &mut stream(1, 7)).unwrap();
        let again = draw(&c.failed, &pick, &mut stream(1, 7)).unwrap();
        assert_eq!(kind, again);
        c.apply(&kind).unwrap();
        assert_eq!(c.failed.iter().filter(|&&f| f).count(), 3);
        assert!(matches!(c.apply(&kind), Err(Unmade::Refused(m)) if m.contains("failed already")));
        assert!(
            matches!(c.apply(&ChangeKind::Fail(Pick::Modules(vec![15]))), Err(Unmade::Refused(m)) if m.contains("no module 15"))
        );
    }

    #[test]
    fn removal_keeps_a_valid_robot_and_shifts_the_failed() {
        let mut c = block();
        c.apply(&ChangeKind::Fail(Pick::Modules(vec![14]))).unwrap();
        // The top row goes: modules 10..=13; module 14 (failed) becomes 10.
        let effect = c.apply(&ChangeKind::Remove(vec![10, 11, 12, 13])).unwrap();
        assert_eq!(effect.removed, [10, 11, 12, 13]);
        assert_eq!(c.robot.len(), 11);
        assert!(c.failed[10] && c.failed.iter().filter(|&&f| f).count() == 1);
        // The bottom row cut off from the rest: refused as it stands.
        let cut = c.apply(&ChangeKind::Remove(vec![5, 6, 7, 8, 9]));
        assert!(matches!(cut, Err(Unmade::Waits(m)) if m.contains("not 4-connected")));
        assert_eq!(c.robot.len(), 11, "an unmade change changes nothing");
    }

    #[test]
    fn added_modules_fill_the_lowest_columns_westmost_first() {
        let mut c = block();
        let effect = c.apply(&ChangeKind::Add(NewModules::Count(6))).unwrap();
        assert_eq!(effect.added, 6);
        let new: Vec<Cell> = c.robot.cells()[15..].to_vec();
        let want: Vec<Cell> = [(0, 3), (1, 3), (2, 3), (3, 3), (4, 3), (0, 4)]
            .iter()
            .map(|&(x, y)| Cell::new(x, y))
            .collect();
        assert_eq!(new, want);
        assert_eq!(c.failed.len(), 21);
        let far = c.apply(&ChangeKind::Add(NewModules::Cells(vec![[9, 0]])));
        assert!(matches!(far, Err(Unmade::Refused(m)) if m.contains("touches neither")));
        let chain = c.apply(&ChangeKind::Add(NewModules::Cells(vec![[5, 0], [6, 0]])));
        assert_eq!(
            chain,
            Ok(Effect {
                removed: vec![],
                added: 2
            })
        );
    }

    #[test]
    fn obstacles_come_and_go_but_never_onto_a_module() {
        let mut c = block();
        let on = c.apply(&ChangeKind::Obstacles(vec![Cell::new(2, 1)]));
        assert!(matches!(on, Err(Unmade::Waits(m)) if m.contains("on a module")));
        let step = Terrain::parse_flag("step:height=2,length=2").unwrap();
        c.apply(&ChangeKind::Terrain(step)).unwrap();
        assert_eq!(c.robot.obstacles().len(), 4);
        assert_eq!(c.robot.obstacles()[0], Cell::new(6, 0));
        c.apply(&ChangeKind::Clear(vec![Cell::new(6, 0)])).unwrap();
        assert_eq!(c.robot.obstacles().len(), 3);
        assert!(matches!(
            c.apply(&ChangeKind::Clear(vec![Cell::new(6, 0)])),
            Err(Unmade::Refused(_))
        ));
    }

    #[test]
    fn a_new_task_is_resolved_against_the_robot() {
        let mut c = block();
        let west = TaskSpec::from_spec("locomotion:direction=W").unwrap();
        c.apply(&ChangeKind::Task(west)).unwrap();
        assert_eq!(c.task, Task::Locomotion { ux: -1.0, uy: 0.0 });
        let buried = TaskSpec::from_spec("goal:x=3,y=-2").unwrap();
        assert!(matches!(
            c.apply(&ChangeKind::Task(buried)),
            Err(Unmade::Refused(_))
        ));
    }
}
