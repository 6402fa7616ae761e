//! Planning and running the trials of a set of experiments.
//!
//! Trials are identified by what they run (the resolved config or the
//! controller) and their index, so experiments that share a condition share
//! its trials. A trial's seed comes from that identity, so results do not
//! depend on which experiments are run, in what order, or on how many threads.

use crate::catalogue::{AdaptSubject, Condition, Experiment, Subject, Test};
use crate::store::{
    fnv1a, read_trial, trial_path, write_atomic, StoreError, TrialProblem, TrialRecord, VERSION,
};
use rayon::prelude::*;
use srmr_control::{builtin, Uniform};
use srmr_learn::{test_policies, test_runs, train, Mode, PolicyFile, TestProtocol, TestRun};
use std::collections::btree_map::{BTreeMap, Entry};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Learning-curve values are stored as means of this many episodes.
pub const CURVE_BLOCK: usize = 10;

/// One trial to run, with every test any experiment asks of it.
#[derive(Clone, Debug)]
pub struct Job {
    pub key: String,
    pub trial: u64,
    pub subject: Subject,
    pub tests: Vec<Test>,
    pub keep_policy: bool,
}

impl Job {
    /// Trial `trial` of condition `c` as experiment `e` alone asks for it:
    /// its tests, and its policy if it keeps policies.
    pub fn of(e: &Experiment, c: &Condition, trial: u64) -> Job {
        Job {
            key: subject_key(&c.subject),
            trial,
            subject: c.subject.clone(),
            // An adaptation arm is measured by its curve, not tested.
            tests: match c.subject {
                Subject::Adapt(_) => Vec::new(),
                _ => e.tests.iter().map(|t| t.for_subject(&c.subject)).collect(),
            },
            keep_policy: e.keep_policies
                && !c.derived
                && !matches!(c.subject, Subject::Adapt(_))
                && c.subject.dimensions() == 2,
        }
    }

    /// Trial `trial` of a pilot condition: seeds of its own (its key starts
    /// `pilot-`), no tests (the pilot chooses by learning reward).
    pub fn pilot(c: &Condition, trial: u64) -> Job {
        Job {
            key: format!("pilot-{}", subject_key(&c.subject)),
            trial,
            subject: c.subject.clone(),
            tests: Vec::new(),
            keep_policy: false,
        }
    }

    /// The trial's seed, from its key and index. The arms of an adaptation
    /// trial share the keep arm's, so that trial `i` of every arm forks
    /// from one run.
    pub fn seed(&self) -> u64 {
        let key = match &self.subject {
            Subject::Adapt(a) if a.arm != srmr_learn::ArmKind::Keep => {
                let keep = Subject::Adapt(AdaptSubject {
                    arm: srmr_learn::ArmKind::Keep,
                    ..a.clone()
                });
                let own = subject_key(&keep);
                match self.key.strip_prefix("pilot-") {
                    Some(_) => format!("pilot-{own}"),
                    None => own,
                }
            }
            _ => self.key.clone(),
        };
        fnv1a(format!("{key}/{}", self.trial).as_bytes())
    }

    /// Module-steps of learning, a rough measure of the time the job takes
    /// (a distributed learner's step costs about half as much again).
    pub fn cost(&self) -> u64 {
        match &self.subject {
            Subject::Learn(c) => {
                let stages: u64 = c.stage_sizes().iter().map(|&n| n as u64).sum();
                let steps = stages
                    .saturating_mul(c.stage_episodes)
                    .saturating_add((c.modules as u64).saturating_mul(c.episodes))
                    .saturating_mul(c.steps as u64);
                match c.mode {
                    Mode::Distributed => steps.saturating_mul(3) / 2,
                    Mode::Centralized => steps,
                }
            }
            Subject::Adapt(a) => {
                let c = &a.config;
                let arms = if a.arm == srmr_learn::ArmKind::Keep {
                    1
                } else {
                    2
                };
                let steps = (c.modules as u64)
                    .saturating_mul(
                        a.adapt
                            .offline
                            .saturating_add(c.episodes.saturating_mul(arms)),
                    )
                    .saturating_mul(c.steps as u64);
                match c.mode {
                    Mode::Distributed => steps.saturating_mul(3) / 2,
                    Mode::Centralized => steps,
                }
            }
            Subject::Controller { .. } => 0,
        }
    }

    /// Whether `record` is this job's trial, whole: the same key, index,
    /// seed, subject and version, a result for every test with its number
    /// of runs, the learning curve of every episode, and the policy when it
    /// is to be kept (a valid policy file of this very trial).
    pub fn check(&self, record: &TrialRecord) -> Result<(), String> {
        let differs = |what: &str| Err(format!("its {what} is not this trial's"));
        if record.srmr_version != VERSION {
            return Err(format!(
                "made by srmr {}, this is {VERSION}",
                record.srmr_version
            ));
        }
        if record.key != self.key {
            return differs("key");
        }
        if record.trial != self.trial {
            return differs("trial index");
        }
        if record.seed != self.seed() {
            return differs("seed");
        }
        if record.subject != self.subject {
            return differs("subject (config or controller)");
        }
        for t in &self.tests {
            match record.tests.get(&t.key()) {
                None => return Err(format!("no results for the test `{}`", t.key())),
                Some(runs) if runs.len() as u64 != t.runs => {
                    return Err(format!(
                        "{} runs for the test `{}`, not {}",
                        runs.len(),
                        t.key(),
                        t.runs
                    ))
                }
                Some(_) => {}
            }
        }
        let blocks = match &self.subject {
            Subject::Learn(c) => c.total_episodes().div_ceil(CURVE_BLOCK as u64) as usize,
            Subject::Adapt(a) => a.config.episodes.div_ceil(CURVE_BLOCK as u64) as usize,
            Subject::Controller { .. } => 0,
        };
        if matches!(self.subject, Subject::Adapt(_)) && record.measures.is_empty() {
            return Err("no measures of its arm".into());
        }
        if record.curve_block != CURVE_BLOCK || record.curve.len() != blocks {
            return Err(format!(
                "a learning curve of {} blocks of {} episodes, not {blocks} of {CURVE_BLOCK}",
                record.curve.len(),
                record.curve_block
            ));
        }
        match (&record.policy, &self.subject) {
            (None, Subject::Learn(_)) if self.keep_policy => {
                Err("no policy, and one is kept".into())
            }
            (None, _) => Ok(()),
            (Some(_), Subject::Controller { .. } | Subject::Adapt(_)) => {
                Err("a policy for a controller or an adaptation arm".into())
            }
            (Some(p), Subject::Learn(config)) => {
                if p.config != *config || p.seed != record.seed {
                    return differs("policy's config or seed");
                }
                p.check().map_err(|e| format!("policy: {e}"))
            }
        }
    }
}

/// The identity of what a condition runs.
pub fn subject_key(subject: &Subject) -> String {
    format!(
        "{:016x}",
        fnv1a(
            serde_json::to_string(subject)
                .expect("serializes")
                .as_bytes()
        )
    )
}

/// Every distinct trial of `experiments` (with `sweeps`, their sweep
/// points too), in a fixed order, with the tests and policy every
/// experiment that shares it asks for.
pub fn plan(experiments: &[Experiment], sweeps: bool) -> Vec<Job> {
    let mut jobs: BTreeMap<(String, u64), Job> = BTreeMap::new();
    for e in experiments {
        for c in e.runs(sweeps) {
            for trial in 0..c.trials {
                let own = Job::of(e, c, trial);
                match jobs.entry((own.key.clone(), trial)) {
                    Entry::Vacant(slot) => {
                        slot.insert(own);
                    }
                    Entry::Occupied(mut slot) => {
                        let job = slot.get_mut();
                        for t in own.tests {
                            if !job.tests.iter().any(|o| o.key() == t.key()) {
                                job.tests.push(t);
                            }
                        }
                        job.keep_policy |= own.keep_policy;
                    }
                }
            }
        }
    }
    jobs.into_values().collect()
}

/// Every trial of the tunings' pilots.
pub fn pilot_jobs(tunings: &[crate::Tuning]) -> Vec<Job> {
    let mut jobs: BTreeMap<(String, u64), Job> = BTreeMap::new();
    for c in tunings.iter().flat_map(|t| &t.pilot) {
        for trial in 0..c.trials {
            let job = Job::pilot(c, trial);
            jobs.insert((job.key.clone(), trial), job);
        }
    }
    jobs.into_values().collect()
}

/// Runs one job.
pub fn run_job(job: &Job) -> TrialRecord {
    let started = Instant::now();
    let seed = job.seed();
    let mut tests = BTreeMap::new();
    let protocol = |t: &Test| TestProtocol {
        steps: t.steps,
        runs: t.runs,
        order: t.order,
    };
    let test_seed = |t: &Test| fnv1a(format!("{seed}/{}", t.key()).as_bytes());
    let mut measures = BTreeMap::new();
    let (curve, policy) = match &job.subject {
        Subject::Adapt(a) => {
            let (rewards, m) = run_arm(a, seed);
            measures = m;
            (blocks(&rewards), None)
        }
        Subject::Learn(config) if config.dimensions == 3 => {
            let trained = srmr_learn::train_cubes(config, seed);
            for t in &job.tests {
                let runs = srmr_learn::test_cube_runs(
                    Some(&trained.policies),
                    &config.cube_start(),
                    &srmr_learn::cube_task(&config.task).expect("a checked task"),
                    &protocol(t),
                    test_seed(t),
                );
                tests.insert(t.key(), runs);
            }
            (blocks(&trained.curve), None)
        }
        Subject::Controller {
            dimensions: 3,
            modules,
            ..
        } => {
            for t in &job.tests {
                let runs = srmr_learn::test_cube_runs(
                    None,
                    &srmr_cubes::Robot::block(*modules).expect("a checked size"),
                    &srmr_lattice::Task::default(),
                    &protocol(t),
                    test_seed(t),
                );
                tests.insert(t.key(), runs);
            }
            (Vec::new(), None)
        }
        Subject::Learn(config) => {
            let world = config.world();
            let trained = train(config, &world, seed, |_| {});
            for t in &job.tests {
                tests.insert(
                    t.key(),
                    test_policies(
                        &trained.policies,
                        &t.world_for(&job.subject),
                        &protocol(t),
                        test_seed(t),
                    ),
                );
            }
            let rewards: Vec<f64> = trained.curve.iter().map(|p| p.reward).collect();
            let curve = blocks(&rewards);
            let policy = job
                .keep_policy
                .then(|| PolicyFile::new(config.clone(), seed, trained.policies));
            (curve, policy)
        }
        Subject::Controller { name, .. } => {
            for t in &job.tests {
                let world = t.world_for(&job.subject);
                let runs: Vec<TestRun> = match builtin(name) {
                    Some(mut rules) => {
                        let mut greedy = rules.clone();
                        test_runs(
                            &mut rules,
                            &mut greedy,
                            &world,
                            &protocol(t),
                            test_seed(t),
                            false,
                        )
                    }
                    None => test_runs(
                        &mut Uniform,
                        &mut Uniform,
                        &world,
                        &protocol(t),
                        test_seed(t),
                        false,
                    ),
                };
                tests.insert(t.key(), runs);
            }
            (Vec::new(), None)
        }
    };
    TrialRecord {
        srmr_version: VERSION.into(),
        key: job.key.clone(),
        trial: job.trial,
        seed,
        subject: job.subject.clone(),
        curve_block: CURVE_BLOCK,
        curve,
        tests,
        policy,
        measures,
        wall_seconds: started.elapsed().as_secs_f64(),
    }
}

/// Means of `CURVE_BLOCK` episodes, rounded.
fn blocks(rewards: &[f64]) -> Vec<f64> {
    rewards
        .chunks(CURVE_BLOCK)
        .map(|c| round(c.iter().sum::<f64>() / c.len() as f64))
        .collect()
}

/// An adaptation trial's arm: its rewards of every episode (keep's up to
/// the first change, for the freeze and scratch arms) and its measures at
/// the first change (`crate::catalogue::ADAPT_METRICS`).
fn run_arm(a: &AdaptSubject, seed: u64) -> (Vec<f64>, BTreeMap<String, f64>) {
    use srmr_learn::{measure, run_keep, AdaptPlan, ArmKind};
    let world = a.config.world();
    let plan = AdaptPlan::new(a.config.clone(), a.adapt.clone(), &a.change, &world, seed)
        .expect("checked with the catalogue");
    // A long run may stop at a change it cannot make: no measures then.
    let Ok((keep, forks)) = run_keep(&plan, &world, seed, &mut |_, _| {}) else {
        return (Vec::new(), BTreeMap::new());
    };
    let Some(fork) = forks.iter().find(|f| f.change == 0) else {
        // The first change was never made (a long run's wait).
        return (keep.rewards, BTreeMap::new());
    };
    let freeze = fork.run(&plan, ArmKind::Freeze, seed);
    let scratch = fork.run(&plan, ArmKind::Scratch, seed);
    let (Ok(freeze), Ok(scratch)) = (freeze, scratch) else {
        return (keep.rewards, BTreeMap::new());
    };
    let m = measure(&plan, 0, &keep, &freeze, &scratch);
    let (arm, curve) = match a.arm {
        ArmKind::Keep => (m.keep, &keep),
        ArmKind::Freeze => (m.freeze, &freeze),
        ArmKind::Scratch => (m.scratch, &scratch),
    };
    let mut rewards = keep.rewards[..curve.from as usize].to_vec();
    rewards.extend_from_slice(&curve.rewards[..]);
    let mut measures = BTreeMap::new();
    let span = (m.until - m.made) as f64;
    for (k, v) in [
        ("regain", arm.regain.map_or(span, |r| r as f64)),
        ("regained", arm.regain.map_or(0.0, |_| 1.0)),
        ("last", arm.last),
        ("before", m.before),
        ("after", m.after),
        ("drop", m.drop),
        ("fresh", m.fresh),
    ] {
        measures.insert(k.to_string(), round(v));
    }
    (rewards, measures)
}

/// Rounds curve values so that files stay small (rewards are multiples of
/// 1/n for n modules; block means need no more than 4 decimals).
fn round(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// A job's trial from its file, if the file is there and is that trial,
/// whole (see [`Job::check`]).
pub fn load(dir: &Path, job: &Job) -> Result<TrialRecord, TrialProblem> {
    let record = read_trial(&trial_path(dir, &job.key, job.trial))?;
    job.check(&record).map_err(TrialProblem::Invalid)?;
    Ok(record)
}

/// A trial file that was there but did not count, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    pub path: std::path::PathBuf,
    pub reason: String,
}

/// What [`run`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunSummary {
    /// Trials run now.
    pub ran: usize,
    /// Trial files that were there but invalid, run again (and replaced).
    pub replaced: Vec<Skipped>,
}

/// Runs the jobs not yet done on `threads` threads, writing each trial's
/// file as soon as it ends; `on_done` is called after each (from any thread).
/// A trial file that is there but invalid is run again and replaced.
pub fn run(
    dir: &Path,
    jobs: &[Job],
    threads: usize,
    on_done: &(dyn Fn(&Job) + Sync),
) -> Result<RunSummary, StoreError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| {
            StoreError::Io(
                dir.to_path_buf(),
                std::io::Error::other(format!("cannot start {threads} threads: {e}")),
            )
        })?;
    // Longest first, each thread taking the next job as it comes free: the
    // run does not end with one thread on a long trial and the other idle.
    // (Which thread runs a job does not change its result.)
    let mut queue: Vec<&Job> = jobs.iter().collect();
    queue.sort_by_key(|job| std::cmp::Reverse(job.cost()));
    let next = AtomicUsize::new(0);
    let summary = std::sync::Mutex::new(RunSummary::default());
    pool.install(|| {
        (0..threads.max(1)).into_par_iter().try_for_each(|_| {
            while let Some(&job) = queue.get(next.fetch_add(1, Ordering::Relaxed)) {
                if let Err(problem) = load(dir, job) {
                    let path = trial_path(dir, &job.key, job.trial);
                    let record = run_job(job);
                    let json = serde_json::to_string(&record).expect("serializes") + "\n";
                    write_atomic(&path, json.as_bytes())?;
                    let mut summary = summary.lock().unwrap_or_else(|p| p.into_inner());
                    summary.ran += 1;
                    if let TrialProblem::Invalid(reason) = problem {
                        summary.replaced.push(Skipped { path, reason });
                    }
                }
                on_done(job);
            }
            Ok::<(), StoreError>(())
        })
    })?;
    let mut summary = summary.into_inner().unwrap_or_else(|p| p.into_inner());
    summary.replaced.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(summary)
}
