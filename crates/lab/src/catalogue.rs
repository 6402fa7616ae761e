//! The experiment catalogue: one TOML file per figure or table of the paper.
//!
//! ```toml
//! id = "fig10"
//! title = "GAPS vs GAPS with pre-screened legal actions"
//! paper = "Figure 10"
//! curves = true                 # draw learning curves, one figure per panel
//! keep_policies = false         # store learned policies (for rules and pictures)
//!
//! [base]                        # `srmr train` config keys shared by all conditions
//! episodes = 10000
//!
//! [quick]                       # what `--scale quick` cuts: episodes and trials
//! episodes = 2000
//! trials = 4
//!
//! [[conditions]]
//! name = "GAPS"                 # a line of the figure, a row of the table
//! panel = "15 modules"          # a figure (or table column) of its own
//! trials = 10
//! modules = 15                  # any other key overrides [base]
//! paper = ["table2.rows.gaps.0"] # paper numbers, one per test (optional)
//!
//! [[tests]]                     # test protocols run on every trial's policy
//! name = "T = 50"
//! steps = 50
//! runs = 10
//! ```
//!
//! A condition may instead name a `controller` (`hand`, `random`): it is
//! tested, not trained. One with an `arm` (`keep`, `freeze`, `scratch`),
//! `[adapt]` settings and `change` tables is an adaptation trial
//! (`docs/adapt.md`) reporting that arm, the freeze and scratch arms forked
//! at the first change; its comparisons take the measures as metrics
//! (`regain`, `last`, `drop`, ...). `[[sweep]]` tables sweep config keys over
//! conditions ([`crate::sensitivity`]); `tuning.toml` beside the experiments
//! gives every experiment a tuned copy of its conditions ([`crate::tuning`]).

use crate::sensitivity::{self, Sweep, SweepFile};
use crate::tuning::Tuning;
use serde::{Deserialize, Serialize};
use srmr_lattice::limits::{MAX_MODULES, MAX_STEPS};
use srmr_lattice::ChangeSpec;
use srmr_lattice::{InputError, TaskSpec, Terrain, TurnOrder, World};
use srmr_learn::{AdaptPlan, AdaptSettings, ArmKind, LearnConfig, MAX_RUNS};
use std::path::Path;
use toml::{Table, Value};

/// Trials of one condition (10,000): each is a file in the results directory.
pub const MAX_TRIALS: u64 = 10_000;

/// How large the sweep is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// The paper's episodes and trials.
    Paper,
    /// Each experiment's `[quick]` cut: minutes for the whole catalogue.
    Quick,
    /// A smoke test: a few episodes and 2 trials (for CI).
    Tiny,
}

impl std::str::FromStr for Scale {
    type Err = String;
    fn from_str(s: &str) -> Result<Scale, String> {
        match s {
            "paper" => Ok(Scale::Paper),
            "quick" => Ok(Scale::Quick),
            "tiny" => Ok(Scale::Tiny),
            _ => Err(format!(
                "unknown scale `{s}` (expected quick, paper or tiny)"
            )),
        }
    }
}

impl std::fmt::Display for Scale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Scale::Paper => "paper",
            Scale::Quick => "quick",
            Scale::Tiny => "tiny",
        })
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    id: String,
    title: String,
    paper: String,
    #[serde(default)]
    curves: bool,
    #[serde(default)]
    keep_policies: bool,
    #[serde(default)]
    notes: String,
    #[serde(default)]
    view: View,
    #[serde(default)]
    part: Part,
    #[serde(default)]
    base: Table,
    #[serde(default)]
    quick: QuickCut,
    conditions: Vec<Table>,
    #[serde(default)]
    tests: Vec<Test>,
    #[serde(default)]
    compare: Vec<Comparison>,
    #[serde(default)]
    sweep: Vec<SweepFile>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct QuickCut {
    pub episodes: Option<u64>,
    pub trials: Option<u64>,
}

/// Which part of the catalogue an experiment belongs to.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    /// A figure or table of the paper, judged against its numbers.
    #[default]
    Paper,
    /// srmr's own experiments beyond the paper (worlds and tasks): their
    /// own section of the report, judged against the hypotheses they state.
    Beyond,
}

/// What the report shows besides curves and tables.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum View {
    /// Curves (with `curves = true`) and the table of test results.
    #[default]
    Table,
    /// The rules distilled from the best policy (table 1).
    Rules,
    /// The hand-designed gait against the best learned policy (section 4.2.2, figure 8).
    HandVsLearned,
    /// Final configurations of stuck test runs (figure 11).
    StuckPictures,
    /// A film strip of one test run per condition and test world (the
    /// best trial's policy), obstacles and goals drawn.
    Films,
}

/// A test protocol applied to every trial of the experiment.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct Test {
    pub name: String,
    #[serde(default = "default_steps")]
    pub steps: usize,
    #[serde(default = "default_runs")]
    pub runs: u64,
    #[serde(default)]
    pub order: TurnOrder,
    /// Test as the learning config says (its `test` table) instead.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub config: bool,
    /// Test in this terrain instead of the subject's own (the task stays
    /// the subject's): generalization to other worlds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<Terrain>,
}

fn default_steps() -> usize {
    50
}

fn default_runs() -> u64 {
    10
}

impl Test {
    /// The protocol for one subject: `steps = 0` means its learning episode length.
    pub fn for_subject(&self, subject: &Subject) -> Test {
        if let (true, Subject::Learn(c)) = (self.config, subject) {
            return Test {
                steps: c.test.steps,
                runs: c.test.runs,
                order: c.test.order,
                ..self.clone()
            };
        }
        let steps = match (self.steps, subject) {
            (0, Subject::Learn(c)) | (0, Subject::Adapt(AdaptSubject { config: c, .. })) => c.steps,
            (0, Subject::Controller { .. }) => 50,
            (s, _) => s,
        };
        Test {
            steps,
            ..self.clone()
        }
    }

    /// Identifies the protocol inside a trial file.
    pub fn key(&self) -> String {
        let world = self.world.as_ref().map_or(String::new(), |w| {
            format!(",world={}", serde_json::to_string(w).unwrap_or_default())
        });
        format!(
            "steps={},runs={},order={}{world}",
            self.steps, self.runs, self.order
        )
    }

    /// The world a subject is tested in under this protocol.
    pub fn world_for(&self, subject: &Subject) -> World {
        match &self.world {
            None => subject.world(),
            Some(terrain) => subject
                .world_in(terrain)
                .expect("checked with the catalogue"),
        }
    }
}

/// A claim of the paper about two conditions, checked with a test.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// Condition names, `name` or `name @ panel`.
    pub a: String,
    pub b: String,
    /// `greater` (a > b, significant), `different`, or `same` (no significant difference).
    pub claim: Claim,
    /// What is compared per trial: `reward` (mean test reward of the first
    /// test), `learning` (mean reward of the last 1,000 learning episodes)
    /// or `early` (mean reward of the first quarter of the episodes: speed).
    #[serde(default = "default_metric")]
    pub metric: String,
    /// The test whose reward is compared (metric `reward`); default the first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test: Option<String>,
    /// Where the paper says so.
    pub source: String,
}

fn default_metric() -> String {
    "reward".into()
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Claim {
    Greater,
    Different,
    Same,
}

fn two() -> u8 {
    2
}

fn is_two(d: &u8) -> bool {
    *d == 2
}

impl Subject {
    /// 3 for a condition on sliding cubes (`docs/cubes.md`), else 2.
    pub fn dimensions(&self) -> u8 {
        match self {
            Subject::Learn(c) => c.dimensions,
            Subject::Adapt(a) => a.config.dimensions,
            Subject::Controller { dimensions, .. } => *dimensions,
        }
    }
}

/// An adaptation trial (`docs/adapt.md`) and the arm a condition reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptSubject {
    pub config: LearnConfig,
    pub adapt: AdaptSettings,
    pub change: Vec<ChangeSpec>,
    /// Freeze and scratch fork at the first change.
    pub arm: ArmKind,
}

/// The measures an adaptation condition's comparisons may take as metrics
/// (`docs/adapt.md` A6; `regained` is 1 when the arm regained, else 0, and
/// a `regain` never made counts as the span's length).
pub const ADAPT_METRICS: [&str; 7] = [
    "regain", "regained", "last", "before", "after", "drop", "fresh",
];

/// What a condition runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Subject {
    /// A learning trial with this config.
    Learn(LearnConfig),
    /// An adaptation trial's arm.
    Adapt(AdaptSubject),
    /// A shipped controller on `modules` modules, in a world and task
    /// (left out of files when the paper's).
    Controller {
        name: String,
        modules: usize,
        #[serde(default, skip_serializing_if = "Terrain::is_flat")]
        world: Terrain,
        #[serde(default, skip_serializing_if = "TaskSpec::is_default")]
        task: TaskSpec,
        /// 3: sliding cubes (`docs/cubes.md`; the random controller only).
        #[serde(default = "two", skip_serializing_if = "is_two")]
        dimensions: u8,
    },
}

impl Subject {
    /// The world the subject runs in: its start robot among the obstacles,
    /// and the task. Checked when the catalogue was read.
    pub fn world(&self) -> World {
        match self {
            Subject::Learn(config) => config.world(),
            Subject::Adapt(a) => a.config.world(),
            Subject::Controller { world, .. } => {
                self.world_in(world).expect("checked with the catalogue")
            }
        }
    }

    /// The subject's start block and task among `terrain`.
    pub fn world_in(&self, terrain: &Terrain) -> Result<World, srmr_lattice::KeyError> {
        let (modules, task) = match self {
            Subject::Learn(c) | Subject::Adapt(AdaptSubject { config: c, .. }) => {
                (c.modules, &c.task)
            }
            Subject::Controller { modules, task, .. } => (*modules, task),
        };
        World::new(terrain, task, srmr_lattice::block_cells(modules))
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Condition {
    pub name: String,
    pub panel: String,
    pub trials: u64,
    pub subject: Subject,
    /// Paper references (`section.rows.key.index`), one per test.
    pub paper: Vec<String>,
    /// A sweep point or a pilot: never keeps policies.
    #[serde(skip)]
    pub derived: bool,
}

/// A checked experiment at a scale.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Experiment {
    pub id: String,
    pub title: String,
    pub paper: String,
    pub notes: String,
    pub curves: bool,
    pub keep_policies: bool,
    pub view: View,
    pub part: Part,
    pub conditions: Vec<Condition>,
    pub tests: Vec<Test>,
    pub compare: Vec<Comparison>,
    /// Sensitivity sweeps (`[[sweep]]`).
    pub sweeps: Vec<Sweep>,
    /// The conditions under the tuned settings (`tuning.toml`), one per
    /// condition; the same condition where no tuning applies.
    pub tuned: Vec<Condition>,
    /// Names of the tunings that change a condition here.
    pub tunings: Vec<String>,
    /// The experiment file as written, for the report.
    pub source: String,
}

impl Experiment {
    /// Reads and checks an experiment file at `scale`.
    pub fn read(path: &Path, scale: Scale) -> Result<Experiment, InputError> {
        let text = InputError::read(path, srmr_lattice::limits::MAX_TEXT_BYTES)?;
        Experiment::parse(&text, &path.display().to_string(), scale)
    }

    pub fn parse(text: &str, file: &str, scale: Scale) -> Result<Experiment, InputError> {
        let at = |key: &str, problem: String| InputError::new(file, line_of(text, key), problem);
        let raw: ExperimentFile = toml::from_str(text).map_err(|e| {
            let line = e.span().map_or(1, |s| {
                text[..s.start.min(text.len())].matches('\n').count() + 1
            });
            InputError::new(file, line, e.message().trim().to_string())
        })?;
        if raw.conditions.is_empty() {
            return Err(at(
                "id",
                "an experiment needs at least one [[conditions]]".into(),
            ));
        }
        let mut tests = raw.tests.clone();
        for t in &tests {
            if t.steps > MAX_STEPS || !(1..=MAX_RUNS).contains(&t.runs) {
                return Err(at(
                    "[[tests]]",
                    format!(
                        "test `{}`: `steps` must be at most {MAX_STEPS} (0: the learning episode length) and `runs` from 1 to {MAX_RUNS}",
                        t.name
                    ),
                ));
            }
        }
        if tests.is_empty() {
            tests.push(Test {
                name: "T = 50".into(),
                steps: 50,
                runs: 10,
                order: TurnOrder::Shuffled,
                config: false,
                world: None,
            });
        }
        let mut conditions = Vec::new();
        for table in &raw.conditions {
            let mut table = table.clone();
            let take_str =
                |t: &mut Table, k: &str| t.remove(k).and_then(|v| v.as_str().map(String::from));
            let name = take_str(&mut table, "name")
                .ok_or_else(|| at("[[conditions]]", "every condition needs a `name`".into()))?;
            let panel = take_str(&mut table, "panel").unwrap_or_default();
            let paper: Vec<String> = match table.remove("paper") {
                Some(Value::Array(a)) => a
                    .iter()
                    .filter_map(|v| v.as_str().map(String::from))
                    .collect(),
                Some(_) => {
                    return Err(at(
                        "paper",
                        format!("condition `{name}`: `paper` is a list of references"),
                    ))
                }
                None => Vec::new(),
            };
            let mut trials = match table.remove("trials") {
                Some(Value::Integer(n)) if (1..=MAX_TRIALS as i64).contains(&n) => n as u64,
                Some(_) => {
                    return Err(at(
                        "trials",
                        format!("condition `{name}`: `trials` must be a whole number from 1 to {MAX_TRIALS}"),
                    ))
                }
                None => 10,
            };
            let subject = if let Some(controller) = take_str(&mut table, "controller") {
                let modules = match table
                    .remove("modules")
                    .or_else(|| raw.base.get("modules").cloned())
                {
                    Some(Value::Integer(n)) if (1..=MAX_MODULES as i64).contains(&n) => n as usize,
                    None => 15,
                    Some(_) => {
                        return Err(at(
                            "modules",
                            format!("condition `{name}`: `modules` must be a whole number from 1 to {MAX_MODULES}"),
                        ))
                    }
                };
                let mut part = |key: &str| table.remove(key).or_else(|| raw.base.get(key).cloned());
                let (world, task) = (part("world"), part("task"));
                let dimensions = match part("dimensions") {
                    None => 2,
                    Some(Value::Integer(d @ (2 | 3))) => d as u8,
                    Some(_) => {
                        return Err(at(
                            "dimensions",
                            format!("condition `{name}`: `dimensions` is 2 or 3"),
                        ))
                    }
                };
                if dimensions == 3 && (controller != "random" || world.is_some() || task.is_some())
                {
                    return Err(at(
                        "controller",
                        format!("condition `{name}`: in 3D the random controller runs, on flat ground rolling East, so far"),
                    ));
                }
                let world: Terrain = match world {
                    None => Terrain::Flat,
                    Some(v) => v.try_into().map_err(|e: toml::de::Error| {
                        at(
                            "world",
                            format!("condition `{name}`: `world`: {}", e.message().trim()),
                        )
                    })?,
                };
                let task: TaskSpec = match task {
                    None => TaskSpec::default(),
                    Some(v) => v.try_into().map_err(|e: toml::de::Error| {
                        at(
                            "task",
                            format!("condition `{name}`: `task`: {}", e.message().trim()),
                        )
                    })?,
                };
                World::new(&world, &task, srmr_lattice::block_cells(modules))
                    .map_err(|e| at(&e.key, format!("condition `{name}`: {e}")))?;
                if !table.is_empty() {
                    let keys: Vec<&String> = table.keys().collect();
                    return Err(at("controller", format!("condition `{name}`: a controller condition takes no learning keys ({keys:?})")));
                }
                if controller != "random" && srmr_control::builtin(&controller).is_none() {
                    return Err(at(
                        "controller",
                        format!("condition `{name}`: unknown controller `{controller}`"),
                    ));
                }
                trials = 1;
                Subject::Controller {
                    name: controller,
                    modules,
                    world,
                    task,
                    dimensions,
                }
            } else {
                let mut merged = raw.base.clone();
                merged.extend(table);
                let adapt = ["arm", "adapt", "change"].map(|k| merged.remove(k));
                srmr_learn::complete_schedules(&mut merged);
                let mut config: LearnConfig =
                    Value::Table(merged)
                        .try_into()
                        .map_err(|e: toml::de::Error| {
                            at(&name, format!("condition `{name}`: {}", e.message().trim()))
                        })?;
                let unscaled = config.clone();
                apply_scale(&mut config, &mut trials, raw.quick, scale);
                let config = config
                    .resolve()
                    .map_err(|e| at(&e.key, format!("condition `{name}`: {e}")))?;
                match adapt {
                    [None, None, None] => Subject::Learn(config),
                    [arm, settings, change] => Subject::Adapt(
                        adapt_subject(config, &unscaled, arm, settings, change)
                            .map_err(|(key, e)| at(&key, format!("condition `{name}`: {e}")))?,
                    ),
                }
            };
            if !paper.is_empty() && paper.len() != tests.len() {
                return Err(at(
                    "paper",
                    format!(
                        "condition `{name}`: one paper reference per test ({} tests)",
                        tests.len()
                    ),
                ));
            }
            if conditions
                .iter()
                .any(|c: &Condition| c.name == name && c.panel == panel)
            {
                return Err(at(
                    &name,
                    format!("two conditions named `{name}` in panel `{panel}`"),
                ));
            }
            conditions.push(Condition {
                name,
                panel,
                trials,
                subject,
                paper,
                derived: false,
            });
        }
        if scale != Scale::Paper {
            for t in &mut tests {
                t.runs = t.runs.min(if scale == Scale::Tiny { 2 } else { 10 });
            }
        }
        let conditions_copy = conditions.clone();
        let mut sweeps = Vec::new();
        for (k, sweep) in raw.sweep.iter().enumerate() {
            sweeps.push(
                sensitivity::check(sweep, &conditions, scale).map_err(|problem| {
                    InputError::new(
                        file,
                        nth_line(text, "[[sweep]]", k),
                        format!("[[sweep]] {}: {problem}", k + 1),
                    )
                })?,
            );
        }
        let mut experiment = Experiment {
            id: raw.id,
            title: raw.title,
            paper: raw.paper,
            notes: raw.notes,
            curves: raw.curves,
            keep_policies: raw.keep_policies,
            view: raw.view,
            part: raw.part,
            conditions,
            tests,
            compare: raw.compare,
            sweeps: Vec::new(),
            tuned: conditions_copy,
            tunings: Vec::new(),
            source: text.to_string(),
        };
        experiment.sweeps = sweeps;
        if let Some(c) = experiment
            .conditions
            .iter()
            .find(|c| c.subject.dimensions() == 3)
        {
            let world_test = experiment.tests.iter().any(|t| t.world.is_some());
            if experiment.keep_policies || experiment.view != View::Table || world_test {
                return Err(at(
                    "dimensions",
                    format!("condition `{}`: 3D experiments keep no policies, have the table view and test in the world they learned in, so far", c.name),
                ));
            }
        }
        for t in &experiment.tests {
            for c in &experiment.conditions {
                let Some(terrain) = &t.world else { continue };
                c.subject.world_in(terrain).map_err(|e| {
                    at(
                        "[[tests]]",
                        format!("test `{}`, condition `{}`: {e}", t.name, c.name),
                    )
                })?;
            }
        }
        for c in &experiment.compare {
            let adapting = [&c.a, &c.b].iter().all(|side| {
                experiment
                    .condition(side)
                    .is_some_and(|c| matches!(c.subject, Subject::Adapt(_)))
            });
            let metric = c.metric.as_str();
            if adapting && !ADAPT_METRICS.contains(&metric) && metric != "learning" {
                return Err(at(
                    "metric",
                    format!(
                        "`metric` of adaptation conditions is learning or one of {}, not `{metric}`",
                        ADAPT_METRICS.join(", ")
                    ),
                ));
            }
            if !adapting && !["reward", "learning", "early"].contains(&metric) {
                return Err(at(
                    "metric",
                    format!("`metric` is reward, learning or early, not `{}`", c.metric),
                ));
            }
            if let Some(name) = c
                .test
                .as_ref()
                .filter(|n| !experiment.tests.iter().any(|t| t.name == **n))
            {
                return Err(at(
                    "compare",
                    format!("`compare` names the test `{name}`, which is not a [[tests]] name"),
                ));
            }
            for side in [&c.a, &c.b] {
                if experiment.condition(side).is_none() {
                    return Err(at(
                        "compare",
                        format!("`compare` names `{side}`, which is not a condition"),
                    ));
                }
            }
        }
        Ok(experiment)
    }

    /// A condition by `name` or `name @ panel`.
    pub fn condition(&self, label: &str) -> Option<&Condition> {
        find(&self.conditions, label)
    }

    /// Every condition to run: the experiment's, the tuned ones that
    /// differ, and (with `sweeps`) every sweep point.
    pub fn runs(&self, sweeps: bool) -> Vec<&Condition> {
        let mut all: Vec<&Condition> = self.conditions.iter().collect();
        all.extend(
            self.tuned
                .iter()
                .zip(&self.conditions)
                .filter(|(t, c)| t != c)
                .map(|(t, _)| t),
        );
        if sweeps {
            all.extend(self.sweeps.iter().flat_map(|s| s.conditions()));
        }
        all
    }

    /// Applies the tunings that match a condition (in file order).
    pub fn tune(&mut self, tunings: &[Tuning]) {
        for (c, t) in self.conditions.iter().zip(self.tuned.iter_mut()) {
            let Subject::Learn(config) = &c.subject else {
                continue;
            };
            let mut tuned = config.clone();
            for tuning in tunings.iter().filter(|x| x.applies(config)) {
                tuned = tuning.apply(&tuned);
                if !self.tunings.contains(&tuning.name) {
                    self.tunings.push(tuning.name.clone());
                }
            }
            t.subject = Subject::Learn(tuned);
        }
    }

    /// Distinct panels in order of appearance.
    pub fn panels(&self) -> Vec<String> {
        let mut panels: Vec<String> = Vec::new();
        for c in &self.conditions {
            if !panels.contains(&c.panel) {
                panels.push(c.panel.clone());
            }
        }
        panels
    }
}

/// An adaptation condition's subject from its `arm`, `adapt` and `change`
/// values, checked by planning it; change times, `smooth` and `offline`
/// scaled as `apply_scale` scaled the episodes (and a long run's windows).
fn adapt_subject(
    config: LearnConfig,
    unscaled: &LearnConfig,
    arm: Option<Value>,
    settings: Option<Value>,
    change: Option<Value>,
) -> Result<AdaptSubject, (String, String)> {
    let bad = |key: &str, e: String| (key.to_string(), e);
    let arm: ArmKind = arm
        .ok_or_else(|| {
            bad(
                "arm",
                "an adaptation condition names its `arm` (keep, freeze or scratch)".into(),
            )
        })?
        .try_into()
        .map_err(|e: toml::de::Error| bad("arm", format!("`arm`: {}", e.message().trim())))?;
    let mut adapt: AdaptSettings = match settings {
        Some(v) => v.try_into().map_err(|e: toml::de::Error| {
            bad("adapt", format!("`adapt`: {}", e.message().trim()))
        })?,
        None => AdaptSettings::default(),
    };
    let mut change: Vec<ChangeSpec> = match change {
        Some(v) => v.try_into().map_err(|e: toml::de::Error| {
            bad("change", format!("`change`: {}", e.message().trim()))
        })?,
        None => Vec::new(),
    };
    if change.is_empty() {
        return Err(bad(
            "change",
            "an adaptation condition needs at least one `change`".into(),
        ));
    }
    if adapt.policy.is_some() {
        return Err(bad(
            "adapt",
            "the catalogue learns offline (`adapt.offline`) rather than reading a policy file"
                .into(),
        ));
    }
    let ratio = config.episodes as f64 / unscaled.episodes.max(1) as f64;
    if ratio != 1.0 || config.steps != unscaled.steps {
        let scaled = |v: u64| ((v as f64 * ratio).round() as u64).max(1);
        adapt.smooth = scaled(adapt.smooth);
        adapt.offline = (adapt.offline as f64 * ratio).round() as u64;
        for c in &mut change {
            c.episode = c.episode.map(scaled);
            c.step = c
                .step
                .map(|t| scaled(t / unscaled.steps as u64) * config.steps as u64);
        }
    }
    AdaptPlan::new(config.clone(), adapt.clone(), &change, &config.world(), 0)
        .map_err(|e| bad(&e.key, e.to_string()))?;
    Ok(AdaptSubject {
        config,
        adapt,
        change,
        arm,
    })
}

pub(crate) fn apply_scale(
    config: &mut LearnConfig,
    trials: &mut u64,
    quick: QuickCut,
    scale: Scale,
) {
    match scale {
        Scale::Paper => {}
        Scale::Quick => {
            if let Some(e) = quick.episodes {
                let ratio = e as f64 / config.episodes.max(1) as f64;
                config.episodes = e.min(config.episodes);
                config.stage_episodes = ((config.stage_episodes as f64 * ratio).ceil() as u64)
                    .clamp(1, config.stage_episodes);
            }
            if let Some(t) = quick.trials {
                *trials = t.min(*trials);
            }
        }
        Scale::Tiny => {
            config.episodes = config.episodes.min(30);
            config.stage_episodes = config.stage_episodes.min(5);
            config.steps = config.steps.min(20);
            *trials = (*trials).min(2);
        }
    }
}

/// A condition of `conditions` by `name` or `name @ panel`.
pub fn find<'a>(conditions: &'a [Condition], label: &str) -> Option<&'a Condition> {
    let (name, panel) = match label.split_once('@') {
        Some((n, p)) => (n.trim(), Some(p.trim())),
        None => (label.trim(), None),
    };
    conditions
        .iter()
        .find(|c| c.name == name && panel.is_none_or(|p| c.panel == p))
}

/// `name`, or `name @ panel`.
pub fn label(c: &Condition) -> String {
    if c.panel.is_empty() {
        c.name.clone()
    } else {
        format!("{} @ {}", c.name, c.panel)
    }
}

/// The line of the `k`-th (0-based) occurrence of `key` (1 when there is none).
fn nth_line(text: &str, key: &str, k: usize) -> usize {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with(key))
        .nth(k)
        .map_or(1, |(i, _)| i + 1)
}

/// The line where `key` first appears in `text` (1 when it does not).
fn line_of(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| l.contains(key))
        .map_or(1, |i| i + 1)
}

/// Files in a catalogue directory that are not experiments.
const NOT_EXPERIMENTS: [&str; 2] = ["paper-results.toml", "tuning.toml"];

/// Every `*.toml` experiment in `dir` (not `paper-results.toml` or
/// `tuning.toml`), sorted by file name, with `tuning.toml`'s tunings applied.
pub fn read_catalogue(dir: &Path, scale: Scale) -> Result<Vec<Experiment>, InputError> {
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| {
            InputError::new(
                dir.display().to_string(),
                1,
                format!("cannot read the catalogue: {e}"),
            )
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "toml")
                && p.file_name()
                    .is_some_and(|n| !NOT_EXPERIMENTS.iter().any(|x| n == *x))
        })
        .collect();
    paths.sort();
    let tunings = crate::tuning::read(&dir.join("tuning.toml"), scale)?;
    let mut experiments: Vec<Experiment> = paths
        .iter()
        .map(|p| Experiment::read(p, scale))
        .collect::<Result<_, _>>()?;
    for e in &mut experiments {
        e.tune(&tunings);
    }
    for (i, e) in experiments.iter().enumerate() {
        if experiments[..i].iter().any(|o| o.id == e.id) {
            return Err(InputError::new(
                paths[i].display().to_string(),
                1,
                format!("experiment id `{}` is used twice", e.id),
            ));
        }
    }
    Ok(experiments)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINI: &str = r#"
id = "mini"
title = "t"
paper = "p"

[base]
modules = 6
episodes = 100

[quick]
episodes = 10
trials = 2

[[conditions]]
name = "GAPS"
trials = 3

[[conditions]]
name = "pre-screened"
prescreen = true
"#;

    fn learn(c: &Condition) -> &LearnConfig {
        match &c.subject {
            Subject::Learn(config) => config,
            _ => panic!("a learning condition"),
        }
    }

    const ADAPT: &str = r#"
id = "a"
title = "t"
paper = "p"
[base]
episodes = 10000
adapt = { smooth = 200 }
change = [{ episode = 5000, fail = 3 }]
[[conditions]]
name = "keep"
arm = "keep"
[[conditions]]
name = "scratch"
arm = "scratch"
[[conditions]]
name = "long"
arm = "freeze"
episodes = 4000
adapt = { regime = "long-run", smooth = 200 }
change = [{ step = 100000, fail = 3 }]
[[compare]]
a = "scratch"
b = "keep"
metric = "regain"
claim = "greater"
source = "hypothesis"
"#;

    #[test]
    fn adaptation_arms_scale_their_changes_and_share_a_seed() {
        let arm = |e: &Experiment, i: usize| match &e.conditions[i].subject {
            Subject::Adapt(a) => a.clone(),
            _ => panic!("an adaptation condition"),
        };
        let tiny = Experiment::parse(ADAPT, "a.toml", Scale::Tiny).unwrap();
        let a = arm(&tiny, 0);
        assert_eq!(
            (a.config.episodes, a.change[0].episode, a.adapt.smooth),
            (30, Some(15), 1)
        );
        let long = arm(&tiny, 2);
        assert_eq!(
            long.change[0].step,
            Some(20 * 15),
            "window 15 of 30, of 20 steps"
        );
        let paper = Experiment::parse(ADAPT, "a.toml", Scale::Paper).unwrap();
        assert_eq!(arm(&paper, 1).change[0].episode, Some(5000));
        let jobs: Vec<crate::Job> = (0..2)
            .map(|i| crate::Job::of(&paper, &paper.conditions[i], 4))
            .collect();
        assert_ne!(jobs[0].key, jobs[1].key);
        assert_eq!(
            jobs[0].seed(),
            jobs[1].seed(),
            "the arms of trial 4 fork from one run"
        );
        assert!(jobs[0].tests.is_empty());
        let bad = |from: &str, to: &str| {
            Experiment::parse(&ADAPT.replace(from, to), "a.toml", Scale::Paper)
                .unwrap_err()
                .to_string()
        };
        assert!(bad("arm = \"scratch\"", "arm = \"maybe\"").contains("`arm`"));
        assert!(bad("metric = \"regain\"", "metric = \"reward\"").contains("regain"));
        assert!(bad(
            "fail = 3 }]\n[[conditions]]\nname = \"keep\"",
            "fail = 16 }]\n[[conditions]]\nname = \"keep\""
        )
        .contains("cannot fail 16"));
    }

    #[test]
    fn conditions_override_the_base_and_scales_cut() {
        let e = Experiment::parse(MINI, "mini.toml", Scale::Paper).unwrap();
        assert_eq!(e.conditions[0].trials, 3);
        assert_eq!(e.conditions[1].trials, 10);
        assert!(learn(&e.conditions[1]).prescreen && !learn(&e.conditions[0]).prescreen);
        assert_eq!(learn(&e.conditions[0]).modules, 6);
        let q = Experiment::parse(MINI, "mini.toml", Scale::Quick).unwrap();
        assert_eq!(
            (learn(&q.conditions[0]).episodes, q.conditions[0].trials),
            (10, 2)
        );
        assert_eq!(e.tests[0].key(), "steps=50,runs=10,order=shuffled");
    }

    #[test]
    fn sweeps_derive_one_condition_per_point_and_refuse_bad_grids() {
        let text = format!("{MINI}\n[[sweep]]\nkey = \"alpha.start\"\nvalues = [0.003, 0.01]\nconditions = [\"GAPS\"]\ntrials = 4\n");
        let e = Experiment::parse(&text, "mini.toml", Scale::Paper).unwrap();
        let points: Vec<&Condition> = e.sweeps[0].conditions().collect();
        assert_eq!(points.len(), 2);
        assert_eq!(learn(points[0]).alpha.unwrap().start, 0.003);
        assert_eq!(learn(points[1]), learn(&e.conditions[0]));
        assert!(points.iter().all(|p| p.trials == 4 && p.derived));
        assert_eq!(e.runs(false).len(), 2);
        assert_eq!(e.runs(true).len(), 4);
        let quick = Experiment::parse(&text, "mini.toml", Scale::Quick).unwrap();
        assert!(quick.sweeps[0].conditions().all(|p| p.trials == 2));
        for (bad, says) in [
            ("alpha.start", "nope"),
            ("alpha.begin", "alpha.begin"),
            ("modules", "at least one value"),
        ] {
            let values = if bad == "modules" { "[]" } else { "[1.0]" };
            let conditions = if says == "nope" { "[\"nope\"]" } else { "[]" };
            let text = format!("{MINI}\n[[sweep]]\nkey = \"{bad}\"\nvalues = {values}\nconditions = {conditions}\n");
            let err = Experiment::parse(&text, "mini.toml", Scale::Paper).unwrap_err();
            assert!(err.problem.contains(says), "{err}");
            assert_eq!(err.line, 22, "{err}");
        }
    }

    #[test]
    fn bad_experiments_name_the_file_line_and_key() {
        let bad = MINI.replace("episodes = 100", "episodez = 100");
        let err = Experiment::parse(&bad, "mini.toml", Scale::Paper).unwrap_err();
        assert!(err.problem.contains("episodez"), "{err}");
        assert_eq!(err.file, "mini.toml");
        let bad = MINI.replace("prescreen = true", "prescreen = true\ngamma = 7.0");
        let err = Experiment::parse(&bad, "mini.toml", Scale::Paper).unwrap_err();
        assert!(err.problem.contains("gamma"), "{err}");
        assert_eq!(err.line, 21);
        let bad = format!(
            "{MINI}\n[[compare]]\na = \"GAPS\"\nb = \"nope\"\nclaim = \"same\"\nsource = \"s\"\n"
        );
        assert!(Experiment::parse(&bad, "mini.toml", Scale::Paper)
            .unwrap_err()
            .problem
            .contains("nope"));
    }
}
