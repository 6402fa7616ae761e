//! The learning configuration: every field optional in TOML, defaults from
//! the paper, checked before anything runs.

use crate::schedule::Schedule;
use crate::space::ObservationSpace;
use serde::{Deserialize, Serialize};
use srmr_lattice::limits::{MAX_MODULES, MAX_STEPS};
use srmr_lattice::{Support, TaskSpec, Terrain, TurnOrder, World};

/// Episodes of one trial, IGAPS stages included (10 million): the learning
/// curve keeps 40 bytes an episode (400 MB at this length), and at 15
/// modules the trial already takes about ten minutes.
pub const MAX_EPISODES: u64 = 10_000_000;

/// Test runs of one protocol (a million): each is kept (16 bytes) for the
/// report and its statistics.
pub const MAX_RUNS: u64 = 1_000_000;

/// The largest magnitude of a schedule value, `init_scale` and
/// `partial_strength`: beyond it every softmax is one-hot anyway, and sums
/// of parameters could overflow.
pub const MAX_MAGNITUDE: f64 = 1e6;

/// Modules of a robot in a world or task beyond the paper's (100,000): the
/// world is built and checked each time a config is resolved.
pub const MAX_WORLD_MODULES: usize = 100_000;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Learner {
    /// Tabular GAPS (Algorithm 1).
    #[default]
    Gaps,
    /// Log-linear GAPS over the paper's features (Algorithm 2).
    Llgaps,
    QLearning,
    Sarsa,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Shared parameters, pooled counts, mean reward (section 4.2).
    #[default]
    Centralized,
    /// A policy per module, own counts, own reward; start cells permuted
    /// before every episode (section 4.3).
    Distributed,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObservationKind {
    /// The 8-bit Moore neighbourhood.
    #[default]
    Moore,
    /// The 12-bit extended neighbourhood of figure 9a.
    Extended,
    /// The Moore neighbourhood and 8 bits more, one per Moore cell that is
    /// ground or an obstacle (16 bits; `docs/worlds.md`).
    MooreBlocked,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupportKind {
    #[default]
    None,
    OneHop,
    MultiHop,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// Uniform in `[-init_scale, init_scale]`.
    #[default]
    Uniform,
    Zeros,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Incremental {
    #[default]
    None,
    /// IGAPS: 2 modules, then 3, ... up to `modules` (section 3.4.1).
    ByModule,
    /// IGAPS by square side: 2×2, 3×3, ... up to `modules` = k×k (table 4).
    BySide,
}

/// How a learned policy is tested (SPEC section 9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TestProtocol {
    /// Steps of a test run. Default: 50.
    pub steps: usize,
    /// Test runs per policy. Default: 10.
    pub runs: u64,
    /// Turn order of test runs. Default: shuffled.
    pub order: TurnOrder,
}

impl Default for TestProtocol {
    fn default() -> TestProtocol {
        TestProtocol {
            steps: 50,
            runs: 10,
            order: TurnOrder::Shuffled,
        }
    }
}

/// One learning trial's configuration. Every default is the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnConfig {
    /// Default: `gaps`.
    pub learner: Learner,
    /// Modules of the start block. Default: 15.
    pub modules: usize,
    /// Learning episodes (at the target size, for IGAPS). Default: 10,000.
    pub episodes: u64,
    /// Steps per learning episode `T`. Default: 50.
    pub steps: usize,
    /// Turn order while learning. Default: shuffled.
    pub order: TurnOrder,
    /// Default: centralized.
    pub mode: Mode,
    /// Default: moore.
    pub observation: ObservationKind,
    /// Pre-screened legal actions (section 3.3). Default: false.
    pub prescreen: bool,
    /// Support bit and its protocol (section 4.2.6). Default: none.
    pub support: SupportKind,
    /// Initial parameters. Default: uniform.
    pub init: Init,
    /// Half-width of the uniform initial parameters. Default: 0.01.
    pub init_scale: f64,
    /// Start from the partially known policy of section 4.2.7. Default: false.
    pub partial_policy: bool,
    /// The parameter the partial policy sets. Default: 5.
    pub partial_strength: f64,
    /// IGAPS. Default: none.
    pub incremental: Incremental,
    /// Episodes at each smaller size before the target, for IGAPS. The
    /// schedules run over the whole trial, stages included. Default: 1,000.
    pub stage_episodes: u64,
    /// Discount of Q-learning and Sarsa. Default: 0.9.
    pub gamma: f64,
    /// Learning rate. Default: 0.01 → 0.001 over 1,500 episodes; over 7,000
    /// when distributed; LLGAPS with the extended observation 0.005 → 1e-5
    /// over 1,500.
    pub alpha: Option<Schedule>,
    /// Inverse temperature. Default: 1 → 3 over 1,500 episodes (7,000 when
    /// distributed).
    pub beta: Option<Schedule>,
    /// How the learned policy is tested.
    pub test: TestProtocol,
    /// The terrain (`docs/worlds.md`). Default: flat, the paper's.
    #[serde(skip_serializing_if = "Terrain::is_flat")]
    pub world: Terrain,
    /// What the robot is rewarded for. Default: locomotion East, the paper's.
    #[serde(skip_serializing_if = "TaskSpec::is_default")]
    pub task: TaskSpec,
    /// The lattice: 2, the paper's sliding squares, or 3, sliding cubes
    /// (`docs/cubes.md`; tabular GAPS on flat ground so far). Default: 2
    /// (left out of files, which stay as they were).
    #[serde(skip_serializing_if = "is_two")]
    pub dimensions: u8,
    /// 3D: an observation and its y-mirror image share their parameters,
    /// actions mirrored (`docs/cubes.md` K10). Default: false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub mirror: bool,
    /// 3D: the start robot among obstacles (`docs/cubes.md` K11). Default:
    /// none, the start block of `modules` on flat ground.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cubes: Option<crate::cubes::CubeWorld>,
}

fn is_two(d: &u8) -> bool {
    *d == 2
}

impl Default for LearnConfig {
    fn default() -> LearnConfig {
        LearnConfig {
            learner: Learner::Gaps,
            modules: 15,
            episodes: 10_000,
            steps: 50,
            order: TurnOrder::Shuffled,
            mode: Mode::Centralized,
            observation: ObservationKind::Moore,
            prescreen: false,
            support: SupportKind::None,
            init: Init::Uniform,
            init_scale: 0.01,
            partial_policy: false,
            partial_strength: 5.0,
            incremental: Incremental::None,
            stage_episodes: 1_000,
            gamma: 0.9,
            alpha: None,
            beta: None,
            test: TestProtocol::default(),
            world: Terrain::Flat,
            task: TaskSpec::default(),
            dimensions: 2,
            mirror: false,
            cubes: None,
        }
    }
}

/// Completes `alpha` and `beta` tables given in part (`--set
/// alpha.start=0.003`) with the other fields of the schedule the config
/// would have by default, so that a partial override keeps the default end
/// and ramp. A table that does not read as a config is left as it is (its
/// error is reported when it is read).
pub fn complete_schedules(table: &mut toml::Table) {
    let mut rest = table.clone();
    rest.remove("alpha");
    rest.remove("beta");
    let Ok(config) = toml::Value::Table(rest).try_into::<LearnConfig>() else {
        return;
    };
    let (alpha, beta) = config.default_schedules();
    for (key, default) in [("alpha", alpha), ("beta", beta)] {
        if let Some(toml::Value::Table(t)) = table.get_mut(key) {
            t.entry("start")
                .or_insert(toml::Value::Float(default.start));
            t.entry("end").or_insert(toml::Value::Float(default.end));
            t.entry("episodes")
                .or_insert(toml::Value::Integer(default.episodes as i64));
        }
    }
}

/// A config value that cannot be used: which key, and why (the world's
/// and the task's errors are of the same kind).
pub type ConfigError = srmr_lattice::KeyError;

/// A number as people write it: `1e308`, not 309 digits.
pub(crate) fn short(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn bad(key: &str, problem: impl Into<String>) -> ConfigError {
    ConfigError {
        key: key.into(),
        problem: problem.into(),
    }
}

impl LearnConfig {
    /// The schedules the paper uses for this learner and mode.
    pub fn default_schedules(&self) -> (Schedule, Schedule) {
        let ramp = if self.mode == Mode::Distributed {
            7_000
        } else {
            1_500
        };
        let alpha =
            if self.learner == Learner::Llgaps && self.observation == ObservationKind::Extended {
                Schedule::new(0.005, 1e-5, 1_500)
            } else {
                Schedule::paper_alpha(ramp)
            };
        (alpha, Schedule::paper_beta(ramp))
    }

    /// This config with `key` (dotted, as `test.steps`) set to `value` and
    /// checked again. A table given for a table key (a schedule) changes
    /// only the fields it names.
    pub fn with(&self, key: &str, value: &toml::Value) -> Result<LearnConfig, ConfigError> {
        let mut table = toml::Table::try_from(self).map_err(|e| bad(key, e.to_string()))?;
        let mut path = key.split('.').peekable();
        let mut at = &mut table;
        loop {
            let part = path.next().unwrap_or_default();
            // Tables left out when they hold their defaults.
            let known = at.contains_key(part)
                || [
                    "alpha",
                    "beta",
                    "world",
                    "task",
                    "cubes",
                    "dimensions",
                    "mirror",
                ]
                .contains(&part);
            if part.is_empty() || !known {
                return Err(bad(key, "no such config key"));
            }
            if path.peek().is_none() {
                match (at.get_mut(part), value) {
                    (Some(toml::Value::Table(old)), toml::Value::Table(new)) => {
                        old.extend(new.clone())
                    }
                    _ => {
                        at.insert(part.to_string(), value.clone());
                    }
                }
                break;
            }
            at = match at.get_mut(part) {
                Some(toml::Value::Table(t)) => t,
                _ => return Err(bad(key, "no such config key")),
            };
        }
        complete_schedules(&mut table);
        let config: LearnConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| bad(key, e.message().trim().to_string()))?;
        config.resolve()
    }

    /// Fills in the default schedules and checks every value.
    pub fn resolve(mut self) -> Result<LearnConfig, ConfigError> {
        let (alpha, beta) = self.default_schedules();
        self.alpha.get_or_insert(alpha);
        self.beta.get_or_insert(beta);
        self.check()?;
        Ok(self)
    }

    fn check(&self) -> Result<(), ConfigError> {
        let count = |key: &str, v: u64, max: u64| {
            if v == 0 {
                Err(bad(key, "must be at least 1"))
            } else if v > max {
                Err(bad(
                    key,
                    format!("must be at most {max} (srmr's limit), not {v}"),
                ))
            } else {
                Ok(())
            }
        };
        count("modules", self.modules as u64, MAX_MODULES as u64)?;
        count("episodes", self.episodes, MAX_EPISODES)?;
        count("steps", self.steps as u64, MAX_STEPS as u64)?;
        count("test.steps", self.test.steps as u64, MAX_STEPS as u64)?;
        count("test.runs", self.test.runs, MAX_RUNS)?;
        match self.dimensions {
            2 if self.mirror => {
                return Err(bad(
                    "mirror",
                    "the y-mirror is a 3D option (dimensions = 3)",
                ))
            }
            2 if self.cubes.is_some() => {
                return Err(bad("cubes", "a world of cubes is for dimensions = 3"))
            }
            2 => {}
            3 => crate::cubes::check_cubes(self).map_err(|e| bad("dimensions", e))?,
            d => return Err(bad("dimensions", format!("must be 2 or 3, not {d}"))),
        }
        let magnitude = |key: &str, v: f64, min: f64| {
            if v.is_finite() && v >= min && v.abs() <= MAX_MAGNITUDE {
                Ok(())
            } else {
                let range = if min == 0.0 { "0" } else { "-1e6" };
                Err(bad(
                    key,
                    format!("must be a number from {range} to 1e6, not {}", short(v)),
                ))
            }
        };
        magnitude("init_scale", self.init_scale, 0.0)?;
        magnitude("partial_strength", self.partial_strength, -MAX_MAGNITUDE)?;
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(bad("gamma", "must be in [0, 1]"));
        }
        let td = matches!(self.learner, Learner::QLearning | Learner::Sarsa);
        for (key, s) in [("alpha", self.alpha), ("beta", self.beta)] {
            let s = s.expect("resolved");
            magnitude(&format!("{key}.start"), s.start, 0.0)?;
            magnitude(&format!("{key}.end"), s.end, 0.0)?;
        }
        if td {
            let a = self.alpha.expect("resolved");
            if a.start > 1.0 || a.end > 1.0 {
                return Err(bad(
                    "alpha",
                    "Q-learning and Sarsa need a learning rate in [0, 1] (larger ones diverge)",
                ));
            }
        }
        if self.incremental != Incremental::None {
            count("stage_episodes", self.stage_episodes, MAX_EPISODES)?;
            let stages = self.stage_count() as u64;
            let total = stages
                .checked_mul(self.stage_episodes)
                .and_then(|t| t.checked_add(self.episodes))
                .filter(|&t| t <= MAX_EPISODES);
            if total.is_none() {
                return Err(bad(
                    "stage_episodes",
                    format!("{stages} IGAPS stages of {} episodes and {} at the target size pass srmr's limit of {MAX_EPISODES} episodes a trial", self.stage_episodes, self.episodes),
                ));
            }
        }
        if td && self.mode == Mode::Distributed {
            return Err(bad(
                "mode",
                "distributed learning is for gaps and llgaps; Q-learning and Sarsa share one table",
            ));
        }
        if self.partial_policy && self.learner == Learner::Llgaps {
            return Err(bad("partial_policy", "the partially known policy is defined for tabular policies (gaps, q-learning, sarsa)"));
        }
        if self.incremental != Incremental::None {
            if td {
                return Err(bad("incremental", "IGAPS is for gaps and llgaps"));
            }
            if self.mode == Mode::Distributed {
                return Err(bad(
                    "incremental",
                    "IGAPS grows one shared policy; use mode = \"centralized\"",
                ));
            }
        }
        self.check_world()?;
        match self.incremental {
            Incremental::ByModule if self.modules < 2 => {
                Err(bad("modules", "IGAPS by module needs at least 2 modules"))
            }
            Incremental::BySide if self.side().is_none() && self.dimensions == 3 => Err(bad(
                "modules",
                format!(
                    "3D IGAPS by side needs a cube number of modules >= 8 (k × k × k), not {}",
                    self.modules
                ),
            )),
            Incremental::BySide if self.side().is_none() => Err(bad(
                "modules",
                format!(
                    "IGAPS by square side needs a square number of modules >= 4, not {}",
                    self.modules
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The start block of `modules` among the terrain (or the terrain's own
    /// start robot), and the task. Checked by [`LearnConfig::resolve`].
    pub fn world(&self) -> World {
        self.build_world().expect("a resolved config")
    }

    fn build_world(&self) -> Result<World, ConfigError> {
        World::new(
            &self.world,
            &self.task,
            srmr_lattice::block_cells(self.modules),
        )
    }

    /// Whether the paper's world: flat ground, East locomotion.
    pub fn is_flat(&self) -> bool {
        self.world.is_flat() && self.task.is_default()
    }

    fn check_world(&self) -> Result<(), ConfigError> {
        if self.observation == ObservationKind::MooreBlocked && self.mode == Mode::Distributed {
            return Err(bad("observation", "moore-blocked policies are centralized: a table of 589,824 parameters per module would pass the policy file's size limit"));
        }
        if self.observation == ObservationKind::MooreBlocked && self.learner == Learner::Llgaps {
            return Err(bad("observation", "LLGAPS's features are masks over the Moore bits: moore-blocked is for tabular learners (gaps, q-learning, sarsa)"));
        }
        if self.is_flat() {
            return Ok(()); // the start block, checked with `modules`
        }
        if let Some(start) = self.world.start().filter(|s| s.len() != self.modules) {
            return Err(bad(
                "modules",
                format!(
                    "the world's start robot has {} modules, not {}",
                    start.len(),
                    self.modules
                ),
            ));
        }
        if self.modules > MAX_WORLD_MODULES {
            return Err(bad(
                "modules",
                format!(
                    "worlds and tasks beyond the paper's take at most {MAX_WORLD_MODULES} modules"
                ),
            ));
        }
        let world = self.build_world()?;
        for n in self.stage_sizes() {
            if matches!(self.task, TaskSpec::Shape { .. }) {
                return Err(bad("incremental", "a target shape has one cell per module of the target robot; IGAPS stages have fewer"));
            }
            let stage = srmr_lattice::Robot::block(n).map_err(|e| bad("modules", e.to_string()))?;
            world.with_start(stage).map_err(|e| {
                bad(
                    "incremental",
                    format!("the IGAPS stage of {n} modules: {}", e.problem),
                )
            })?;
        }
        Ok(())
    }

    /// The side `k` when `modules = k * k` (in 3D `k * k * k`), `k >= 2`.
    pub fn side(&self) -> Option<usize> {
        if self.dimensions == 3 {
            let k = (2..).find(|k: &usize| k.pow(3) >= self.modules)?;
            return (k.pow(3) == self.modules).then_some(k);
        }
        let k = self.modules.isqrt();
        (k >= 2 && k * k == self.modules).then_some(k)
    }

    /// 3D: the start robot (`cubes`, or the start block of `modules`)
    /// among the terrain extruded across `y` (`docs/cubes.md` K11).
    /// Checked by [`LearnConfig::resolve`].
    pub fn cube_start(&self) -> srmr_cubes::Robot {
        crate::cubes::start_robot(self).expect("a resolved config")
    }

    pub fn alpha(&self) -> Schedule {
        self.alpha.unwrap_or_else(|| self.default_schedules().0)
    }

    pub fn beta(&self) -> Schedule {
        self.beta.unwrap_or_else(|| self.default_schedules().1)
    }

    /// The observation space of the policy.
    pub fn space(&self) -> ObservationSpace {
        ObservationSpace {
            extended: self.observation == ObservationKind::Extended,
            blocked: self.observation == ObservationKind::MooreBlocked,
            support: match self.support {
                SupportKind::None => None,
                SupportKind::OneHop => Some(Support::OneHop),
                SupportKind::MultiHop => Some(Support::MultiHop),
            },
            prescreen: self.prescreen,
        }
    }

    /// Episodes of the whole trial, IGAPS stages included.
    pub fn total_episodes(&self) -> u64 {
        self.stage_count() as u64 * self.stage_episodes + self.episodes
    }

    /// How many IGAPS stages come before the target size.
    fn stage_count(&self) -> usize {
        match self.incremental {
            Incremental::None => 0,
            Incremental::ByModule => self.modules.saturating_sub(2),
            Incremental::BySide => self.side().map_or(0, |k| k - 2),
        }
    }

    /// Robot sizes of the IGAPS stages before the target size.
    pub fn stage_sizes(&self) -> Vec<usize> {
        match self.incremental {
            Incremental::None => Vec::new(),
            Incremental::ByModule => (2..self.modules).collect(),
            Incremental::BySide => (2..self.side().unwrap_or(2))
                .map(|s| s.pow(self.dimensions as u32))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_sets_one_key_and_keeps_the_rest() {
        let base = LearnConfig::default().resolve().unwrap();
        let c = base
            .with("alpha.start", &toml::Value::Float(0.003))
            .unwrap();
        assert_eq!(c.alpha, Some(Schedule::new(0.003, 0.001, 1_500)));
        let c = base.with("test.steps", &toml::Value::Integer(100)).unwrap();
        assert_eq!((c.test.steps, c.test.runs), (100, 10));
        let c = base.with("prescreen", &toml::Value::Boolean(true)).unwrap();
        assert!(c.prescreen && c.modules == 15);
        for (key, value) in [
            ("alpha.begin", toml::Value::Float(1.0)),
            ("nope", toml::Value::Integer(1)),
            ("modules.x", toml::Value::Integer(1)),
            ("modules", toml::Value::String("many".into())),
            ("modules", toml::Value::Integer(0)),
        ] {
            let e = base.with(key, &value).unwrap_err();
            assert!(!e.problem.is_empty(), "{key}: {e}");
        }
    }

    #[test]
    fn paper_defaults() {
        let c = LearnConfig::default().resolve().unwrap();
        assert_eq!(c.alpha(), Schedule::new(0.01, 0.001, 1500));
        assert_eq!(c.beta(), Schedule::new(1.0, 3.0, 1500));
        let d = LearnConfig {
            mode: Mode::Distributed,
            ..LearnConfig::default()
        }
        .resolve()
        .unwrap();
        assert_eq!(d.alpha().episodes, 7000);
        let ll = LearnConfig {
            learner: Learner::Llgaps,
            observation: ObservationKind::Extended,
            ..LearnConfig::default()
        };
        assert_eq!(
            ll.resolve().unwrap().alpha(),
            Schedule::new(0.005, 1e-5, 1500)
        );
    }

    #[test]
    fn refuses_impossible_values_by_key() {
        let key = |c: LearnConfig| c.resolve().unwrap_err().key;
        assert_eq!(
            key(LearnConfig {
                modules: 0,
                ..Default::default()
            }),
            "modules"
        );
        assert_eq!(
            key(LearnConfig {
                gamma: 1.5,
                ..Default::default()
            }),
            "gamma"
        );
        assert_eq!(
            key(LearnConfig {
                incremental: Incremental::BySide,
                modules: 15,
                ..Default::default()
            }),
            "modules"
        );
        assert_eq!(
            key(LearnConfig {
                learner: Learner::Sarsa,
                mode: Mode::Distributed,
                ..Default::default()
            }),
            "mode"
        );
    }

    #[test]
    fn igaps_stages() {
        let c = LearnConfig {
            incremental: Incremental::BySide,
            modules: 25,
            ..Default::default()
        };
        assert_eq!(c.stage_sizes(), [4, 9, 16]);
        let c = LearnConfig {
            incremental: Incremental::ByModule,
            modules: 5,
            ..Default::default()
        };
        assert_eq!(c.stage_sizes(), [2, 3, 4]);
        assert_eq!(c.total_episodes(), 3 * 1000 + 10_000);
    }
}
