//! GAPS in the sliding-cube model (`docs/cubes.md`): tabular Boltzmann
//! policies over the 18-bit observation whose parameters are kept only for
//! the observations met (2^18 × 19 would be 5 M per policy), centralized
//! (one policy, the robot's reward) or distributed (one per module, its own
//! reward, modules permuted over the start cells before every episode), with
//! the schedules and initial noise of the 2D learner.

use crate::config::{Init, LearnConfig, Learner, Mode, MAX_MAGNITUDE};
use crate::softmax::exp;
use rand::{Rng, RngExt};
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};
use srmr_cubes::{Action, Controller, Episode, Robot, Turn};
use srmr_lattice::InputError;
use std::path::Path;

const A: usize = Action::COUNT;

/// One observation's parameters, probabilities and counts.
#[derive(Clone, Debug, PartialEq)]
struct Row {
    obs: u32,
    theta: [f64; A],
    p: [f64; A],
    /// Running sums of `p` over the first 18 actions: a uniform number's
    /// action is how many of them it is at or above.
    cum: [f64; A - 1],
    /// `p` and `cum` are those of `theta` at the policy's beta.
    fresh: bool,
    counts: [u32; A],
    met: bool,
}

/// A tabular Boltzmann policy over the 18-bit observation, stored sparsely:
/// an observation never met has all parameters zero (uniform probabilities).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CubePolicy {
    pub beta: f64,
    /// An observation and its y-mirror image share the row of the smaller,
    /// actions mirrored for the image.
    pub mirror: bool,
    index: FxHashMap<u32, usize>,
    rows: Vec<Row>,
    /// Rows met this episode.
    visited: Vec<usize>,
}

impl CubePolicy {
    pub fn new(beta: f64) -> CubePolicy {
        CubePolicy {
            beta,
            ..CubePolicy::default()
        }
    }

    /// Observations with parameters of their own.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// `theta(o, .)` (zeros for an observation never met; a mirrored
    /// policy's image observations read their canonical row, mirrored).
    pub fn theta(&self, o: u32) -> [f64; A] {
        let row = |o: u32| self.index.get(&o).map_or([0.0; A], |&i| self.rows[i].theta);
        let m = mirror_observation(o);
        if self.mirror && m < o {
            let t = row(m);
            return std::array::from_fn(|a| {
                t[Action::from_index(a).expect("one of 19").mirrored().index()]
            });
        }
        row(o)
    }

    /// `pi(. | o)` at the policy's beta.
    pub fn probabilities(&self, o: u32) -> [f64; A] {
        boltzmann(&self.theta(o), self.beta).0
    }

    /// The row of `o`, made (with `init` noise from `rng`) when first met.
    fn row<R: Rng + ?Sized>(&mut self, o: u32, init: f64, rng: &mut R) -> usize {
        if let Some(&i) = self.index.get(&o) {
            return i;
        }
        let theta = if init > 0.0 {
            std::array::from_fn(|_| rng.random_range(-init..=init))
        } else {
            [0.0; A]
        };
        self.rows.push(Row {
            obs: o,
            theta,
            p: [0.0; A],
            cum: [0.0; A - 1],
            fresh: false,
            counts: [0; A],
            met: false,
        });
        self.index.insert(o, self.rows.len() - 1);
        self.rows.len() - 1
    }

    /// Draws `o`'s action and, when `learning`, counts it.
    #[inline]
    fn act<R: Rng + ?Sized>(&mut self, o: u32, init: f64, learning: bool, rng: &mut R) -> Action {
        let i = self.row(o, init, rng);
        let beta = self.beta;
        let row = &mut self.rows[i];
        if !row.fresh {
            (row.p, row.cum) = boltzmann(&row.theta, beta);
            row.fresh = true;
        }
        let u: f64 = rng.random();
        let a = row.cum.iter().map(|&c| (u >= c) as usize).sum::<usize>();
        if learning {
            row.counts[a] += 1;
            if !row.met {
                row.met = true;
                self.visited.push(i);
            }
        }
        Action::from_index(a).expect("one of 19")
    }

    /// `theta += alpha * reward * (C(o, .) - pi(. | o) N(o))` over the
    /// observations met this episode; their counts start again.
    fn update(&mut self, alpha: f64, reward: f64) {
        for &i in &self.visited {
            let row = &mut self.rows[i];
            let n: u32 = row.counts.iter().sum();
            if reward != 0.0 {
                for a in 0..A {
                    row.theta[a] += alpha * reward * (row.counts[a] as f64 - row.p[a] * n as f64);
                }
                row.fresh = false;
            }
            row.counts = [0; A];
            row.met = false;
        }
        self.visited.clear();
    }

    /// The action a uniform number `u` in `[0, 1)` draws for `o`, as the
    /// learners and test runs draw it (a mirrored policy's image
    /// observations draw in their canonical row, the action mirrored back).
    pub fn draw(&self, o: u32, u: f64) -> Action {
        let m = mirror_observation(o);
        if self.mirror && m < o {
            return self.draw_row(m, u).mirrored();
        }
        self.draw_row(o, u)
    }

    fn draw_row(&self, o: u32, u: f64) -> Action {
        let theta = self.index.get(&o).map_or([0.0; A], |&i| self.rows[i].theta);
        let (_, cum) = boltzmann(&theta, self.beta);
        Action::from_index(cum.iter().map(|&c| (u >= c) as usize).sum()).expect("one of 19")
    }

    /// The most probable action of `o` (the first of the most probable).
    pub fn greedy(&self, o: u32) -> Action {
        let theta = self.theta(o);
        let best = (0..A).fold(0, |b, a| if theta[a] > theta[b] { a } else { b });
        Action::from_index(best).expect("one of 19")
    }

    /// The observations with parameters, and the parameters, in the order met.
    pub fn rows(&self) -> impl Iterator<Item = (u32, &[f64; A])> {
        self.rows.iter().map(|r| (r.obs, &r.theta))
    }
}

/// Probabilities and the running sums a uniform number is compared with.
fn boltzmann(theta: &[f64; A], beta: f64) -> ([f64; A], [f64; A - 1]) {
    let max = theta.iter().fold(f64::NEG_INFINITY, |m, &t| m.max(t));
    let e: [f64; A] = std::array::from_fn(|a| exp(beta * (theta[a] - max)));
    let total: f64 = e.iter().sum();
    let p = e.map(|v| v / total);
    let mut running = 0.0;
    let mut cum = [0.0; A - 1];
    for (a, c) in cum.iter_mut().enumerate() {
        running += e[a];
        *c = running / total;
    }
    (p, cum)
}

/// Bit `k` of an observation goes to bit `MIRROR_BITS[k]` in its y-mirror
/// image (N and S swap, and the edges with them).
const MIRROR_BITS: [u32; 18] = {
    let mut table = [0u32; 18];
    let mut k = 0;
    while k < 18 {
        let o = srmr_cubes::OFFSETS[k + 1];
        let mut j = 1;
        while j < 19 {
            let t = srmr_cubes::OFFSETS[j];
            if t[0] == o[0] && t[1] == -o[1] && t[2] == o[2] {
                table[k] = (j - 1) as u32;
            }
            j += 1;
        }
        k += 1;
    }
    table
};

/// The y-mirror image of an 18-bit observation.
pub fn mirror_observation(o: u32) -> u32 {
    (0..18).fold(0, |m, k| m | (o >> k & 1) << MIRROR_BITS[k])
}

/// The controller of an episode: module `i` acts by policy `i` (or the one
/// policy), counting when learning; a mirrored policy acts by the smaller of
/// the observation and its image, the action mirrored back for the image.
struct Actor<'a> {
    policies: &'a mut [CubePolicy],
    init: f64,
    learning: bool,
}

impl Controller for Actor<'_> {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let k = if self.policies.len() == 1 {
            0
        } else {
            turn.module
        };
        let o = turn.observation();
        if self.policies[k].mirror {
            let m = mirror_observation(o);
            if m < o {
                return self.policies[k]
                    .act(m, self.init, self.learning, rng)
                    .mirrored();
            }
        }
        self.policies[k].act(o, self.init, self.learning, rng)
    }
}

/// What a 3D trial learned: its policies and the reward of every episode.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeTrained {
    pub policies: Vec<CubePolicy>,
    pub curve: Vec<f64>,
}

/// Why a config cannot run in 3D yet.
pub fn check_cubes(config: &LearnConfig) -> Result<(), String> {
    let d = LearnConfig::default();
    if matches!(config.learner, Learner::QLearning | Learner::Sarsa)
        && config.mode == Mode::Distributed
    {
        return Err(
            "3D Q-learning and Sarsa learn one shared table (mode = \"centralized\")".into(),
        );
    }
    if config.learner == Learner::Llgaps
        || config.observation != d.observation
        || config.prescreen
        || config.support != d.support
        || config.incremental != d.incremental
        || config.partial_policy
        || !config.world.is_flat()
        || !config.task.is_default()
    {
        return Err("3D learning is tabular GAPS (centralized or distributed), Q-learning and Sarsa rolling East on flat ground, so far: no llgaps, observation, prescreen, support, incremental, partial_policy, world or task".into());
    }
    Ok(())
}

/// Q-learning or Sarsa on cubes (section 4.2.1 of the paper, in 3D): one
/// shared table over observations met, Boltzmann exploration, a
/// transition per module from one of its turns to its next, rewarded with
/// its East displacement; the last transitions of an episode are terminal.
struct CubeTd {
    sarsa: bool,
    q: FxHashMap<u32, [f64; A]>,
    gamma: f64,
    alpha: f64,
    beta: f64,
    /// Per module: its last turn's observation, action and `x`.
    pending: Vec<Option<(u32, Action, i32)>>,
}

impl CubeTd {
    fn row(&self, o: u32) -> [f64; A] {
        self.q.get(&o).copied().unwrap_or([0.0; A])
    }

    fn add(&mut self, o: u32, a: Action, target: f64) {
        let alpha = self.alpha;
        let q = &mut self.q.entry(o).or_insert([0.0; A])[a.index()];
        *q += alpha * (target - *q);
    }
}

impl Controller for CubeTd {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let o = turn.observation();
        let x = turn.robot().cell(turn.module).x;
        let row = self.row(o);
        let (_, cum) = boltzmann(&row, self.beta);
        let u: f64 = rng.random();
        let next =
            Action::from_index(cum.iter().map(|&c| (u >= c) as usize).sum()).expect("one of 19");
        if let Some((po, pa, px)) = self.pending[turn.module] {
            let future = if self.sarsa {
                row[next.index()]
            } else {
                row.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v))
            };
            self.add(po, pa, (x - px) as f64 + self.gamma * future);
        }
        self.pending[turn.module] = Some((o, next, x));
        next
    }
}

/// A 3D learning trial (`config` checked by [`check_cubes`]) on the start
/// block of `config.modules` cubes, from `stream(seed, 0)`.
pub fn train_cubes(config: &LearnConfig, seed: u64) -> CubeTrained {
    if matches!(config.learner, Learner::QLearning | Learner::Sarsa) {
        return train_td(config, seed);
    }
    let mut rng = srmr_lattice::stream(seed, 0);
    let (alpha, beta) = (config.alpha(), config.beta());
    let n = if config.mode == Mode::Distributed {
        config.modules
    } else {
        1
    };
    let mut policies = vec![
        CubePolicy {
            mirror: config.mirror,
            ..CubePolicy::new(beta.at(0))
        };
        n
    ];
    let init = if config.init == Init::Uniform {
        config.init_scale
    } else {
        0.0
    };
    let start = Robot::block(config.modules).expect("a checked size");
    let episode = Episode {
        steps: config.steps,
        order: config.order,
    };
    let mut curve = Vec::with_capacity(config.episodes as usize);
    for e in 0..config.episodes {
        let b = beta.at(e);
        for p in &mut policies {
            if p.beta != b {
                p.beta = b;
                p.rows.iter_mut().for_each(|r| r.fresh = false);
            }
        }
        let mut robot = start.clone();
        if n > 1 {
            robot.shuffle_modules(&mut rng);
        }
        let result = {
            let mut actor = Actor {
                policies: &mut policies,
                init,
                learning: true,
            };
            episode.run(&mut robot, &mut actor, &mut rng, &mut ())
        };
        let a = alpha.at(e);
        if n == 1 {
            policies[0].update(a, result.reward());
        } else {
            for (p, &d) in policies.iter_mut().zip(&result.displacement) {
                p.update(a, d as f64);
            }
        }
        curve.push(result.reward());
    }
    let final_beta = beta.at(config.episodes);
    for p in &mut policies {
        p.beta = final_beta;
        p.rows.iter_mut().for_each(|r| r.fresh = false);
    }
    CubeTrained { policies, curve }
}

fn train_td(config: &LearnConfig, seed: u64) -> CubeTrained {
    let mut rng = srmr_lattice::stream(seed, 0);
    let (alpha, beta) = (config.alpha(), config.beta());
    let mut td = CubeTd {
        sarsa: config.learner == Learner::Sarsa,
        q: FxHashMap::default(),
        gamma: config.gamma,
        alpha: 0.0,
        beta: 1.0,
        pending: Vec::new(),
    };
    let start = Robot::block(config.modules).expect("a checked size");
    let episode = Episode {
        steps: config.steps,
        order: config.order,
    };
    let mut curve = Vec::with_capacity(config.episodes as usize);
    for e in 0..config.episodes {
        (td.alpha, td.beta) = (alpha.at(e), beta.at(e));
        td.pending = vec![None; config.modules];
        let mut robot = start.clone();
        let result = episode.run(&mut robot, &mut td, &mut rng, &mut ());
        for (m, pending) in std::mem::take(&mut td.pending).into_iter().enumerate() {
            if let Some((o, a, x)) = pending {
                td.add(o, a, (robot.cell(m).x - x) as f64);
            }
        }
        curve.push(result.reward());
    }
    // Tested as the 2D baselines are: Boltzmann over Q at the final beta.
    let mut policy = CubePolicy::new(beta.at(config.episodes));
    let mut rows: Vec<(u32, [f64; A])> = td.q.into_iter().collect();
    rows.sort_unstable_by_key(|r| r.0);
    for (o, q) in rows {
        let i = policy.row(o, 0.0, &mut srmr_lattice::stream(0, 0));
        policy.rows[i].theta = q;
    }
    CubeTrained {
        policies: vec![policy],
        curve,
    }
}

/// One run of learned policies (sampled at their beta, nothing learned) on
/// `robot`, watched by `observer`; distributed policies are first permuted
/// over the robot's cells.
pub fn run_cubes<R: Rng + ?Sized, O: srmr_cubes::Observer>(
    policies: &[CubePolicy],
    robot: &mut Robot,
    episode: &Episode,
    rng: &mut R,
    observer: &mut O,
) -> srmr_cubes::EpisodeResult {
    let mut policies = policies.to_vec();
    if policies.len() > 1 {
        robot.shuffle_modules(rng);
    }
    let mut actor = Actor {
        policies: &mut policies,
        init: 0.0,
        learning: false,
    };
    episode.run(robot, &mut actor, rng, observer)
}

/// Test runs: the reward of each of `runs` runs of `steps` steps from the
/// start block of `modules`, run `k` from `stream(seed, k)`.
pub fn test_cubes(
    policies: &[CubePolicy],
    modules: usize,
    steps: usize,
    runs: u64,
    seed: u64,
) -> Vec<f64> {
    let start = Robot::block(modules).expect("a checked size");
    let episode = Episode {
        steps,
        ..Episode::default()
    };
    (0..runs)
        .map(|k| {
            let mut robot = start.clone();
            run_cubes(
                policies,
                &mut robot,
                &episode,
                &mut srmr_lattice::stream(seed, k),
                &mut (),
            )
            .reward()
        })
        .collect()
}

/// A learned 3D policy as a file: the rows met, the full config (with
/// `dimensions = 3`), the seed and the srmr version.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubePolicyFile {
    pub srmr_version: String,
    pub seed: u64,
    pub config: LearnConfig,
    /// One policy (centralized) or one per module (distributed).
    pub policies: Vec<CubePolicyRecord>,
}

/// One policy's beta and rows `(observation, 19 parameters)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubePolicyRecord {
    pub beta: f64,
    pub rows: Vec<(u32, Vec<f64>)>,
}

impl CubePolicyFile {
    pub fn new(config: LearnConfig, seed: u64, policies: &[CubePolicy]) -> CubePolicyFile {
        CubePolicyFile {
            srmr_version: env!("CARGO_PKG_VERSION").to_string(),
            seed,
            config,
            policies: policies
                .iter()
                .map(|p| CubePolicyRecord {
                    beta: p.beta,
                    rows: p.rows().map(|(o, t)| (o, t.to_vec())).collect(),
                })
                .collect(),
        }
    }

    /// Reads and checks a 3D policy file.
    pub fn read(path: &Path) -> Result<CubePolicyFile, InputError> {
        let text = InputError::read(path, srmr_lattice::limits::MAX_JSON_BYTES)?;
        let file = path.display().to_string();
        let parsed: CubePolicyFile = serde_json::from_str(&text)
            .map_err(|e| InputError::new(&file, e.line(), format!("not a 3D policy file: {e}")))?;
        parsed.check().map_err(|p| InputError::new(&file, 1, p))?;
        Ok(parsed)
    }

    /// A valid 3D config, one policy (centralized) or one per module, rows
    /// of 19 finite parameters over 18-bit observations, each once.
    pub fn check(&self) -> Result<(), String> {
        let resolved = self
            .config
            .clone()
            .resolve()
            .map_err(|e| format!("config: {e}"))?;
        if resolved != self.config || self.config.dimensions != 3 {
            return Err("config: not the resolved config of a 3D trial".into());
        }
        let expected = if self.config.mode == Mode::Distributed {
            self.config.modules
        } else {
            1
        };
        if self.policies.len() != expected {
            return Err(format!(
                "{} policies, the config has {expected}",
                self.policies.len()
            ));
        }
        for (k, p) in self.policies.iter().enumerate() {
            if !(p.beta.is_finite() && (0.0..=MAX_MAGNITUDE).contains(&p.beta)) {
                return Err(format!("policy {k}: beta must be from 0 to 1e6"));
            }
            let mut seen = std::collections::HashSet::new();
            for (o, theta) in &p.rows {
                if *o >= 1 << 18 || !seen.insert(*o) {
                    return Err(format!(
                        "policy {k}: observation {o} is not an 18-bit observation listed once"
                    ));
                }
                if theta.len() != A
                    || !theta
                        .iter()
                        .all(|t| t.is_finite() && t.abs() <= MAX_MAGNITUDE)
                {
                    return Err(format!(
                        "policy {k}, observation {o}: 19 finite parameters of at most 1e6"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The policies, ready to act.
    pub fn policies(&self) -> Vec<CubePolicy> {
        self.policies
            .iter()
            .map(|r| {
                let mut p = CubePolicy {
                    mirror: self.config.mirror,
                    ..CubePolicy::new(r.beta)
                };
                for (o, theta) in &r.rows {
                    let i = p.row(*o, 0.0, &mut srmr_lattice::stream(0, 0));
                    p.rows[i].theta.copy_from_slice(theta);
                }
                p
            })
            .collect()
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("policies serialize") + "\n"
    }
}

/// Runs 3D policies greedily: each module the most probable action of its
/// policy (mirrored as the policy is).
struct Greedy<'a>(&'a [CubePolicy]);

impl Controller for Greedy<'_> {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, _rng: &mut R) -> Action {
        let k = if self.0.len() == 1 { 0 } else { turn.module };
        self.0[k].greedy(turn.observation())
    }
}

/// Watches a test run: the centre of mass and the shape after every step.
struct Watch {
    steps: usize,
    centroids: Vec<f64>,
    shapes: Vec<u64>,
}

impl srmr_cubes::Observer for Watch {
    fn start(&mut self, robot: &Robot) {
        self.record(robot);
    }
    fn step_end(&mut self, _t: usize, robot: &Robot) {
        self.record(robot);
    }
}

impl Watch {
    fn record(&mut self, robot: &Robot) {
        if self.centroids.len() <= self.steps {
            self.centroids.push(robot.centroid_x());
        }
        // The set of occupied cells, whichever module is where.
        let shape = robot.cells().iter().fold(0u64, |h, c| {
            let v = (c.x as u32 as u64) << 40
                ^ (c.y as u32 as u64 & 0xfffff) << 20
                ^ (c.z as u32 as u64 & 0xfffff);
            let mut z = v.wrapping_add(0x9e3779b97f4a7c15);
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
            h.wrapping_add(z ^ (z >> 31))
        });
        self.shapes.push(shape);
    }
}

/// A step in which no module moved (a greedy run that froze).
#[derive(Default)]
struct Stall {
    moved: bool,
    frozen: bool,
}

impl srmr_cubes::Observer for Stall {
    fn turn(
        &mut self,
        _t: usize,
        _m: usize,
        _a: Action,
        from: srmr_cubes::Cell,
        to: srmr_cubes::Cell,
    ) {
        self.moved |= from != to;
    }
    fn step_end(&mut self, _t: usize, _robot: &Robot) {
        self.frozen |= !self.moved;
        self.moved = false;
    }
}

/// Test runs as the 2D ones ([`crate::test_run`]): run `k` samples from
/// `stream(seed, 2k)` for `4T` steps (the first `T` give the reward and
/// the stuck criterion, all of them the shape criterion) and runs greedily
/// from `stream(seed, 2k + 1)` to see whether it freezes; `policies` none
/// is the random controller. Modules are permuted over the start cells
/// for distributed policies.
pub fn test_cube_runs(
    policies: Option<&[CubePolicy]>,
    modules: usize,
    protocol: &crate::TestProtocol,
    seed: u64,
) -> Vec<crate::TestRun> {
    use crate::evaluate::{advance_windows, is_recurrent, is_stuck, RECURRENCE_FACTOR};
    let start = Robot::block(modules).expect("a checked size");
    let permute = policies.is_some_and(|p| p.len() > 1);
    let steps = protocol.steps;
    (0..protocol.runs)
        .map(|k| {
            let mut rng = srmr_lattice::stream(seed, 2 * k);
            let mut robot = start.clone();
            if permute {
                robot.shuffle_modules(&mut rng);
            }
            let mut watch = Watch {
                steps,
                centroids: Vec::with_capacity(steps + 1),
                shapes: Vec::with_capacity(RECURRENCE_FACTOR * steps + 1),
            };
            let long = Episode {
                steps: RECURRENCE_FACTOR * steps,
                order: protocol.order,
            };
            match policies {
                Some(p) => {
                    let mut p = p.to_vec();
                    let mut actor = Actor {
                        policies: &mut p,
                        init: 0.0,
                        learning: false,
                    };
                    long.run(&mut robot, &mut actor, &mut rng, &mut watch);
                }
                None => {
                    long.run(&mut robot, &mut srmr_cubes::Uniform, &mut rng, &mut watch);
                }
            }
            let c = &watch.centroids;
            let advances = advance_windows(steps).map(|w| c[c.len() - 1] - c[c.len() - 1 - w]);
            let mut rng = srmr_lattice::stream(seed, 2 * k + 1);
            let mut robot = start.clone();
            if permute {
                robot.shuffle_modules(&mut rng);
            }
            let mut stall = Stall::default();
            let episode = Episode {
                steps,
                order: protocol.order,
            };
            match policies {
                Some(p) => episode.run(&mut robot, &mut Greedy(p), &mut rng, &mut stall),
                None => episode.run(&mut robot, &mut srmr_cubes::Uniform, &mut rng, &mut stall),
            };
            crate::TestRun {
                reward: c[steps] - c[0],
                stuck: is_stuck(c),
                frozen: stall.frozen,
                recurrent: is_recurrent(&watch.shapes, steps),
                advances,
                success: None,
                reached: None,
            }
        })
        .collect()
}
