//! Learning through changes (`docs/adapt.md`): a trial whose robot, world
//! or task changes at given episodes (or, in a long run with no resets, at
//! given steps), and the arms that measure adaptation: keep learning,
//! freeze the policy, learn from scratch.
//!
//! [`AdaptPlan::new`] reads and checks the changes before anything runs
//! (random picks drawn, new modules' policies made); [`run_keep`] runs the
//! learner that keeps learning and hands back a [`Fork`] at each change,
//! from which [`Fork::run`] runs the freeze and scratch arms; [`measure`]
//! turns the curves into the measures of A6.

use crate::config::{Incremental, LearnConfig, Learner, Mode};
use crate::gaps::Gaps;
use crate::policy::Policy;
use crate::trial::initial_policy;
use serde::{Deserialize, Serialize};
use srmr_lattice::{
    roster, stream, Cell, ChangeKind, ChangeSpec, Conditions, Episode, KeyError, Observer, Robot,
    SimRng, Unmade, World,
};

/// Episodes from the start of a trial, or windows of a long run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// Episodes from the start robot, as in the paper (the default).
    #[default]
    Episodic,
    /// One run of `episodes` windows of `steps` steps, never reset.
    LongRun,
}

/// The `[adapt]` table.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdaptSettings {
    /// Default: episodic.
    pub regime: Regime,
    /// Episodes (or windows) a level averages over, `S` of A6. Default: 100.
    pub smooth: u64,
    /// A policy file learned offline that the keep arm starts from
    /// (relative to the config file). Default: none, a fresh policy.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub policy: Option<std::path::PathBuf>,
    /// Episodes of episodic learning (the paper's trial, from the start
    /// robot) before the keep arm's first episode or window: a policy
    /// learned offline, as [`AdaptSettings::policy`] gives one from a file.
    /// Its schedules go on from there. Default: 0.
    pub offline: u64,
    /// The keep arm starts its schedules (`alpha`, `beta`) again at every
    /// change, as the scratch arm does, keeping its parameters. Default:
    /// false (the schedules run on through the changes).
    pub reheat: bool,
}

impl Default for AdaptSettings {
    fn default() -> AdaptSettings {
        AdaptSettings {
            regime: Regime::Episodic,
            smooth: 100,
            policy: None,
            offline: 0,
            reheat: false,
        }
    }
}

/// A change as every arm makes it: random picks drawn, and the policies of
/// added modules (distributed) made.
#[derive(Clone, Debug, PartialEq)]
pub struct Planned {
    /// Index in the config's list.
    pub index: usize,
    /// The episode (or window) asked for.
    pub at: u64,
    pub kind: ChangeKind,
    pub policies: Vec<Policy>,
}

/// A checked adaptation trial.
#[derive(Clone, Debug)]
pub struct AdaptPlan {
    pub config: LearnConfig,
    pub settings: AdaptSettings,
    /// In time order (the list's order among equal times).
    pub changes: Vec<Planned>,
    /// The policies the keep arm starts from (`adapt.policy`); none: fresh
    /// ones, drawn as [`crate::train`] draws them.
    pub start: Option<Vec<Policy>>,
}

fn kind(p: &Policy) -> &'static str {
    match p.representation {
        crate::policy::Representation::Tabular => "tabular",
        crate::policy::Representation::LogLinear { .. } => "log-linear",
    }
}

fn bad(key: &str, problem: impl Into<String>) -> KeyError {
    KeyError {
        key: key.into(),
        problem: problem.into(),
    }
}

impl AdaptPlan {
    /// Reads `specs` against `world` (the config's) and checks them: in
    /// the episodic regime every change is made on the start robot in turn,
    /// so that one the robot cannot take is refused now; a long run checks
    /// what does not depend on where the robot will be (module indices,
    /// counts). Random picks come from `stream(seed, 7)`.
    pub fn new(
        config: LearnConfig,
        settings: AdaptSettings,
        specs: &[ChangeSpec],
        world: &World,
        seed: u64,
    ) -> Result<AdaptPlan, KeyError> {
        if !matches!(config.learner, Learner::Gaps | Learner::Llgaps) {
            return Err(bad(
                "learner",
                "adaptation runs GAPS and LLGAPS learners (gaps, llgaps)",
            ));
        }
        if config.dimensions != 2 {
            return Err(bad("dimensions", "adaptation runs 2D trials only so far"));
        }
        if config.incremental != Incremental::None {
            return Err(bad(
                "incremental",
                "adaptation runs at one robot size: IGAPS stages are not supported",
            ));
        }
        let s = settings.smooth;
        if s == 0 {
            return Err(bad("adapt.smooth", "must be at least 1"));
        }
        if settings.offline > crate::config::MAX_EPISODES {
            return Err(bad(
                "adapt.offline",
                format!("must be at most {}", crate::config::MAX_EPISODES),
            ));
        }
        let window = (settings.regime == Regime::LongRun).then_some(config.steps as u64);
        let mut read: Vec<(usize, srmr_lattice::Change)> = specs
            .iter()
            .enumerate()
            .map(|(j, spec)| spec.read(j, window).map(|c| (j, c)))
            .collect::<Result<_, _>>()?;
        read.sort_by_key(|(_, c)| c.at);
        let mut rng = stream(seed, 7);
        let mut conditions = Conditions::new(world.start.clone(), world.task.clone());
        let mut failed = conditions.failed.clone();
        let mut changes = Vec::with_capacity(read.len());
        let mut last = 0;
        for (j, change) in read {
            let unit = if window.is_some() {
                "window"
            } else {
                "episode"
            };
            let key = format!("change[{j}]");
            if change.at < last + s || change.at + s > config.episodes {
                return Err(bad(
                    &key,
                    format!(
                        "at {unit} {}: a change needs {s} {unit}s (`adapt.smooth`) before it, after the one before it, and after it, within the trial's {}",
                        change.at, config.episodes
                    ),
                ));
            }
            last = change.at;
            let unmade = |u: Unmade| bad(&key, u.message().to_string());
            let kind = srmr_lattice::draw(&failed, &change.kind, &mut rng).map_err(unmade)?;
            let before = failed.len();
            roster(&mut failed, &kind).map_err(unmade)?;
            if window.is_none() {
                conditions.apply(&kind).map_err(unmade)?;
            }
            let added = failed.len().saturating_sub(before);
            let policies = if config.mode == Mode::Distributed {
                (0..added)
                    .map(|_| initial_policy(&config, &mut rng))
                    .collect()
            } else {
                Vec::new()
            };
            changes.push(Planned {
                index: j,
                at: change.at,
                kind,
                policies,
            });
        }
        Ok(AdaptPlan {
            config,
            settings,
            changes,
            start: None,
        })
    }

    /// The keep arm starts from `policies` (learned offline): as many as
    /// the config learns (one, or one per module), over its observation
    /// space and representation.
    pub fn with_start(
        mut self,
        policies: Vec<Policy>,
        modules: usize,
    ) -> Result<AdaptPlan, KeyError> {
        let want = if self.config.mode == Mode::Distributed {
            modules
        } else {
            1
        };
        if policies.len() != want {
            return Err(bad(
                "adapt.policy",
                format!(
                    "holds {} policies; a {:?} learner of {modules} modules needs {want}",
                    policies.len(),
                    self.config.mode
                ),
            ));
        }
        let fresh = initial_policy(&self.config, &mut stream(0, 0));
        if let Some(p) = policies
            .iter()
            .find(|p| p.space != fresh.space || p.representation != fresh.representation)
        {
            return Err(bad(
                "adapt.policy",
                format!(
                    "is over {} observations ({}); the config learns over {} ({})",
                    p.space.size(),
                    kind(p),
                    fresh.space.size(),
                    kind(&fresh)
                ),
            ));
        }
        self.start = Some(policies);
        Ok(self)
    }

    fn episode(&self) -> Episode {
        Episode {
            steps: self.config.steps,
            order: self.config.order,
        }
    }

    /// The keep arm's episodes kept as films: for each change, the last
    /// before it, the first after it and the last of its span (the next
    /// change's or the trial's end), at the planned times.
    pub fn filmed(&self) -> Vec<u64> {
        let mut at: Vec<u64> = Vec::new();
        for (j, p) in self.changes.iter().enumerate() {
            let until = self
                .changes
                .get(j + 1)
                .map_or(self.config.episodes, |n| n.at);
            at.extend([p.at - 1, p.at, until - 1]);
        }
        at.sort_unstable();
        at.dedup();
        at
    }
}

/// One arm's learner and what it acts on, between episodes.
#[derive(Clone, Debug)]
struct Arm {
    gaps: Gaps,
    rng: SimRng,
    conditions: Conditions,
    /// The next change to make.
    next: usize,
    /// Schedules are read at `e + shift` (scratch starts them afresh; a
    /// keep arm that learned offline goes on from there).
    shift: i64,
    /// No updates, at this beta.
    frozen: Option<f64>,
    /// The beta of the last episode.
    beta: f64,
}

/// An arm's rewards from episode `from` on, and when it made each change.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ArmCurve {
    pub from: u64,
    pub rewards: Vec<f64>,
    /// Per change of the plan (by position): the episode it was made at.
    pub made: Vec<Option<u64>>,
    /// The keep arm's episodes around each change ([`AdaptPlan::filmed`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub films: Vec<Film>,
}

/// One learning episode (or window) as a film strip: the robot every
/// `every` steps, among the obstacles and the task's outline of then.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Film {
    pub episode: u64,
    pub every: usize,
    /// `(step, cells)`, from step 0.
    pub frames: Vec<(usize, Vec<Cell>)>,
    pub obstacles: Vec<Cell>,
    pub outline: Vec<Cell>,
    /// The failed modules (indices).
    pub failed: Vec<usize>,
    pub reward: f64,
}

impl Observer for Film {
    fn start(&mut self, robot: &Robot) {
        self.frames.push((0, robot.cells().to_vec()));
    }
    fn step_end(&mut self, t: usize, robot: &Robot) {
        if (t + 1).is_multiple_of(self.every) {
            self.frames.push((t + 1, robot.cells().to_vec()));
        }
    }
}

/// Where the freeze and scratch arms of change `j` start: the keep arm
/// just after it made the change.
#[derive(Clone, Debug)]
pub struct Fork {
    pub change: usize,
    pub at: u64,
    arm: Arm,
}

/// Which arm a fork runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ArmKind {
    Keep,
    Freeze,
    Scratch,
}

impl Arm {
    /// Makes the changes due at episode `e`; in a long run one the robot
    /// does not allow yet waits (and the later ones behind it).
    fn make_changes(
        &mut self,
        plan: &AdaptPlan,
        e: u64,
        made: &mut [Option<u64>],
    ) -> Result<bool, KeyError> {
        let mut any = false;
        while let Some(p) = plan.changes.get(self.next).filter(|p| p.at <= e) {
            match self.conditions.apply(&p.kind) {
                Ok(effect) => {
                    self.gaps.remove_learners(&effect.removed);
                    self.gaps.add_learners(p.policies.clone());
                    self.gaps.set_failed(&self.conditions.failed);
                    self.gaps.set_task(self.conditions.task.clone());
                    made[self.next] = Some(e);
                    self.next += 1;
                    any = true;
                    if plan.settings.reheat && self.frozen.is_none() {
                        self.shift = -(e as i64);
                    }
                }
                Err(Unmade::Waits(_)) if plan.settings.regime == Regime::LongRun => break,
                Err(u) => {
                    return Err(bad(
                        &format!("change[{}]", p.index),
                        format!("at {e}: {}", u.message()),
                    ))
                }
            }
        }
        Ok(any)
    }

    /// One episode (or window) `e`, learning unless frozen, watched by
    /// `observer`.
    fn episode<O: Observer>(&mut self, plan: &AdaptPlan, e: u64, observer: &mut O) -> f64 {
        let c = &plan.config;
        let s = (e as i64 + self.shift) as u64;
        let beta = self.frozen.unwrap_or_else(|| c.beta().at(s));
        self.beta = beta;
        let episodic = plan.settings.regime == Regime::Episodic;
        // Episodes start from the start robot; a long run goes on in place.
        let mut start = episodic.then(|| self.conditions.robot.clone());
        let robot = match &mut start {
            Some(r) => r,
            None => &mut self.conditions.robot,
        };
        let rewards = self.gaps.act_watched(
            robot,
            &plan.episode(),
            beta,
            &mut self.rng,
            episodic,
            observer,
        );
        if self.frozen.is_none() {
            self.gaps.update(&rewards, c.alpha().at(s));
        }
        rewards.robot
    }

    /// Runs episodes `from..end`; with `forks`, hands back the arm just
    /// after each change it makes.
    fn run(
        mut self,
        plan: &AdaptPlan,
        from: u64,
        mut forks: Option<&mut Vec<Fork>>,
        on_episode: &mut dyn FnMut(u64, f64),
    ) -> Result<ArmCurve, KeyError> {
        let end = plan.config.episodes;
        let mut curve = ArmCurve {
            from,
            rewards: Vec::with_capacity((end - from) as usize),
            made: vec![None; plan.changes.len()],
            films: Vec::new(),
        };
        let filmed = plan.filmed();
        for e in from..end {
            let before = self.next;
            if self.make_changes(plan, e, &mut curve.made)? {
                if let Some(forks) = forks.as_deref_mut() {
                    for change in before..self.next {
                        forks.push(Fork {
                            change,
                            at: e,
                            arm: self.clone(),
                        });
                    }
                }
            }
            let r = if forks.is_some() && filmed.contains(&e) {
                let failed = (0..self.conditions.failed.len())
                    .filter(|&i| self.conditions.failed[i])
                    .collect();
                let mut film = Film {
                    episode: e,
                    every: (plan.config.steps / 5).max(1),
                    frames: Vec::new(),
                    obstacles: self.conditions.robot.obstacles().to_vec(),
                    outline: self.conditions.task.outline(),
                    failed,
                    reward: 0.0,
                };
                let r = self.episode(plan, e, &mut film);
                film.reward = r;
                curve.films.push(film);
                r
            } else {
                self.episode(plan, e, &mut ())
            };
            on_episode(e, r);
            curve.rewards.push(r);
        }
        Ok(curve)
    }
}

/// The keep arm: one learner through every change, as [`crate::train`]
/// would run it (bit-identical without changes), and the forks at each
/// change for the other arms. `on_episode(e, reward)` sees every episode.
pub fn run_keep(
    plan: &AdaptPlan,
    world: &World,
    seed: u64,
    on_episode: &mut dyn FnMut(u64, f64),
) -> Result<(ArmCurve, Vec<Fork>), KeyError> {
    let config = &plan.config;
    let mut rng = stream(seed, 0);
    let n = if config.mode == Mode::Distributed {
        world.start.len()
    } else {
        1
    };
    let policies = match &plan.start {
        Some(start) => start.clone(),
        None => (0..n).map(|_| initial_policy(config, &mut rng)).collect(),
    };
    let mut gaps = Gaps::distributed(policies).with_task(world.task.clone());
    let offline = plan.settings.offline;
    let (alpha, beta) = (config.alpha(), config.beta());
    for e in 0..offline {
        gaps.learn(
            &mut world.start.clone(),
            &plan.episode(),
            alpha.at(e),
            beta.at(e),
            &mut rng,
        );
    }
    let arm = Arm {
        gaps,
        rng,
        conditions: Conditions::new(world.start.clone(), world.task.clone()),
        next: 0,
        shift: offline as i64,
        frozen: None,
        beta: beta.at(offline),
    };
    let mut forks = Vec::new();
    let curve = arm.run(plan, 0, Some(&mut forks), on_episode)?;
    Ok((curve, forks))
}

impl Fork {
    /// The freeze arm (the keep learner, no more updates, at the beta of
    /// its last episode before the change) or the scratch arm (a new
    /// learner on the same conditions, its generator `stream(seed, 100 +
    /// change)`) from here to the trial's end.
    pub fn run(&self, plan: &AdaptPlan, kind: ArmKind, seed: u64) -> Result<ArmCurve, KeyError> {
        let mut arm = self.arm.clone();
        match kind {
            // The keep learner on from here, as run_keep ran it.
            ArmKind::Keep => {}
            ArmKind::Freeze => {
                arm.frozen = Some(arm.beta);
            }
            ArmKind::Scratch => {
                let config = &plan.config;
                let mut rng = stream(seed, 100 + self.change as u64);
                let n = if config.mode == Mode::Distributed {
                    arm.conditions.robot.len()
                } else {
                    1
                };
                let policies = (0..n).map(|_| initial_policy(config, &mut rng)).collect();
                let mut gaps = Gaps::distributed(policies).with_task(arm.conditions.task.clone());
                gaps.set_failed(&arm.conditions.failed);
                arm.gaps = gaps;
                arm.rng = rng;
                arm.shift = -(self.at as i64);
            }
        }
        let mut curve = arm.run(plan, self.at, None, &mut |_, _| {})?;
        // The changes up to this one were made before the fork.
        for (j, m) in curve.made.iter_mut().enumerate().take(self.change + 1) {
            *m = (j == self.change).then_some(self.at);
        }
        Ok(curve)
    }
}

/// One arm's measures for one change.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArmMeasure {
    /// Episodes from the change to the first `S` episodes whose mean
    /// reward reaches 90% of fresh (0: at once; none: never in the span).
    pub regain: Option<u64>,
    /// The level at the end of the change's span.
    pub last: f64,
}

/// The measures of A6 for one change.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChangeMeasure {
    /// Index in the config's `[[change]]` list.
    pub change: usize,
    pub kind: String,
    /// The episode asked for, and the one the keep arm made it at.
    pub asked: u64,
    pub made: u64,
    /// The end of the span (exclusive): the next change, or the trial's end.
    pub until: u64,
    pub before: f64,
    pub after: f64,
    pub drop: f64,
    pub fresh: f64,
    pub keep: ArmMeasure,
    pub freeze: ArmMeasure,
    pub scratch: ArmMeasure,
}

/// The mean reward of episodes `e + 1 - s ..= e` (those the curve has).
pub fn level(curve: &ArmCurve, e: u64, s: u64) -> f64 {
    let hi = (e + 1).saturating_sub(curve.from) as usize;
    let lo = (e + 1).saturating_sub(s).saturating_sub(curve.from) as usize;
    let part = &curve.rewards[lo.min(hi)..hi.min(curve.rewards.len())];
    part.iter().sum::<f64>() / part.len().max(1) as f64
}

/// The measures of change `j` from the three arms' curves.
pub fn measure(
    plan: &AdaptPlan,
    j: usize,
    keep: &ArmCurve,
    freeze: &ArmCurve,
    scratch: &ArmCurve,
) -> ChangeMeasure {
    let s = plan.settings.smooth;
    let p = &plan.changes[j];
    let made = keep.made[j].unwrap_or(p.at);
    let until = keep
        .made
        .get(j + 1)
        .copied()
        .flatten()
        .unwrap_or(plan.config.episodes);
    let before = level(keep, made - 1, s);
    let after = level(keep, (made + s - 1).min(until - 1), s.min(until - made));
    let fresh = level(scratch, until - 1, s);
    // 90% of fresh, for rewards of either sign.
    let goal = fresh - 0.1 * fresh.abs();
    let arm = |c: &ArmCurve| ArmMeasure {
        regain: (made + s - 1..until)
            .find(|&e| level(c, e, s) >= goal)
            .map(|e| e + 1 - s - made),
        last: level(c, until - 1, s),
    };
    ChangeMeasure {
        change: p.index,
        kind: p.kind.key().to_string(),
        asked: p.at,
        made,
        until,
        before,
        after,
        drop: before - after,
        fresh,
        keep: arm(keep),
        freeze: arm(freeze),
        scratch: arm(scratch),
    }
}
