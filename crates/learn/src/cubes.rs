//! Learning in the sliding-cube model (`docs/cubes.md` K10, K12):
//! Boltzmann policies over the 18-bit observation (and the support bit)
//! whose parameters are kept only for the observations met (2^18 × 19
//! would be 5 M per policy), tabular or LLGAPS over 3D masks, pre-screened
//! or not, the y-mirror; GAPS centralized (one policy, the robot's reward)
//! or distributed (one per module, its own reward, modules permuted over
//! the start cells before every episode), IGAPS stages, Q-learning and
//! Sarsa; test runs as the 2D ones.

mod controller;
mod file;
mod masks;
mod policy;
mod task;
mod td;
mod train;
mod world;

pub use controller::CubePolicyController;
pub use file::{CubePolicyFile, CubePolicyRecord};
pub use masks::cube_masks;
pub use policy::{mirror_observation, CubePolicy, CubeSpace, Features, SUPPORT_BIT};
pub use task::{cube_rewards, cube_task};
pub use train::{train_cubes, CubeTrained};
pub(crate) use world::start_robot;
pub use world::{CubeWorld, EXTRUSION_MARGIN};

use crate::config::{LearnConfig, Learner, Mode};
use rand::Rng;
use srmr_cubes::{Action, Controller, Episode, Robot, Turn};
use srmr_lattice::Task;

/// Why a config cannot run in 3D (yet).
pub fn check_cubes(config: &LearnConfig) -> Result<(), String> {
    let d = LearnConfig::default();
    let td = matches!(config.learner, Learner::QLearning | Learner::Sarsa);
    if td && config.mode == Mode::Distributed {
        return Err(
            "3D Q-learning and Sarsa learn one shared table (mode = \"centralized\")".into(),
        );
    }
    if td && (config.prescreen || config.support != d.support) {
        return Err("3D Q-learning and Sarsa observe the 18 cells and allow every action: prescreen and support are for gaps and llgaps".into());
    }
    if config.observation != d.observation || config.partial_policy {
        return Err("3D policies observe the 18 cells of docs/cubes.md K4 (and the support bit): no observation kind or partial_policy".into());
    }
    cube_task(&config.task)?;
    if !config.world.is_flat() && config.incremental != d.incremental {
        return Err(
            "IGAPS grows start blocks on flat ground in 3D (leave out incremental or world)".into(),
        );
    }
    if let Some(world) = &config.cubes {
        if world.start.len() != config.modules {
            return Err(format!(
                "the 3D world's start robot has {} modules, not {}",
                world.start.len(),
                config.modules
            ));
        }
        if config.incremental != d.incremental {
            return Err("IGAPS grows start blocks: a 3D world's start robot has its own size (leave out incremental)".into());
        }
    }
    start_robot(config)?;
    Ok(())
}

/// One run's outcome: the simulator's, and the robot's reward under the
/// task (K13; for the paper's, [`srmr_cubes::EpisodeResult::reward`]).
#[derive(Clone, Debug, PartialEq)]
pub struct CubeRun {
    pub result: srmr_cubes::EpisodeResult,
    pub reward: f64,
}

/// One run of learned policies (sampled at their beta, nothing learned) on
/// `robot` under `task`, watched by `observer`; distributed policies are
/// first permuted over the robot's cells.
pub fn run_cubes<R: Rng + ?Sized, O: srmr_cubes::Observer>(
    policies: &[CubePolicy],
    robot: &mut Robot,
    task: &Task,
    episode: &Episode,
    rng: &mut R,
    observer: &mut O,
) -> CubeRun {
    if policies.len() > 1 {
        robot.shuffle_modules(rng);
    }
    let start = robot.cells().to_vec();
    let result = run_sampled(Some(policies), robot, episode, rng, observer);
    let reward = if task.is_east() {
        result.reward()
    } else {
        task::cube_rewards(task, &start, robot.cells()).robot
    };
    CubeRun { result, reward }
}

/// Runs `policies` as they are (sampled at their beta, nothing learned),
/// or, with none, the random controller.
fn run_sampled<R: Rng + ?Sized, O: srmr_cubes::Observer>(
    policies: Option<&[CubePolicy]>,
    robot: &mut Robot,
    episode: &Episode,
    rng: &mut R,
    observer: &mut O,
) -> srmr_cubes::EpisodeResult {
    match policies {
        Some(p) => episode.run(
            robot,
            &mut CubePolicyController::new(p.to_vec()),
            rng,
            observer,
        ),
        None => episode.run(robot, &mut srmr_cubes::Uniform, rng, observer),
    }
}

/// The start of a test run: `start`, its modules permuted over the cells
/// for distributed policies.
fn test_start<R: Rng + ?Sized>(
    policies: Option<&[CubePolicy]>,
    start: &Robot,
    rng: &mut R,
) -> Robot {
    let mut robot = start.clone();
    if policies.is_some_and(|p| p.len() > 1) {
        robot.shuffle_modules(rng);
    }
    robot
}

/// Test runs: the reward of each of `runs` runs of `steps` steps from
/// `start` under `task`, run `k` from `stream(seed, k)`.
pub fn test_cubes(
    policies: &[CubePolicy],
    start: &Robot,
    task: &Task,
    steps: usize,
    runs: u64,
    seed: u64,
) -> Vec<f64> {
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
                task,
                &episode,
                &mut srmr_lattice::stream(seed, k),
                &mut (),
            )
            .reward
        })
        .collect()
}

/// Runs 3D policies greedily: each module the most probable action of its
/// policy (mirrored as the policy is).
struct Greedy<'a>(&'a [CubePolicy]);

impl Controller for Greedy<'_> {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, _rng: &mut R) -> Action {
        let k = if self.0.len() == 1 { 0 } else { turn.module };
        let policy = &self.0[k];
        policy.greedy(policy.space.observe(turn))
    }
}

/// Watches a test run: the task's progress (East: the centre of mass's
/// `x`), when a goal was first reached, and the shape after every step.
struct Watch<'a> {
    task: &'a Task,
    steps: usize,
    progress: Vec<f64>,
    shapes: Vec<u64>,
    reached: Option<usize>,
}

impl srmr_cubes::Observer for Watch<'_> {
    fn start(&mut self, robot: &Robot) {
        self.record(robot);
    }
    fn step_end(&mut self, _t: usize, robot: &Robot) {
        self.record(robot);
    }
}

impl Watch<'_> {
    fn record(&mut self, robot: &Robot) {
        let step = self.progress.len();
        if step <= self.steps {
            self.progress.push(task::progress(self.task, robot.cells()));
            if self.reached.is_none()
                && matches!(self.task, Task::Goal { .. })
                && task::success(self.task, robot.cells()) == Some(1.0)
            {
                self.reached = Some(step);
            }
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
    start: &Robot,
    task: &Task,
    protocol: &crate::TestProtocol,
    seed: u64,
) -> Vec<crate::TestRun> {
    use crate::evaluate::{advance_windows, is_recurrent, is_stuck, RECURRENCE_FACTOR};
    let steps = protocol.steps;
    (0..protocol.runs)
        .map(|k| {
            let mut rng = srmr_lattice::stream(seed, 2 * k);
            let mut robot = test_start(policies, start, &mut rng);
            let mut watch = Watch {
                task,
                steps,
                progress: Vec::with_capacity(steps + 1),
                shapes: Vec::with_capacity(RECURRENCE_FACTOR * steps + 1),
                reached: None,
            };
            let long = Episode {
                steps: RECURRENCE_FACTOR * steps,
                order: protocol.order,
            };
            run_sampled(policies, &mut robot, &long, &mut rng, &mut watch);
            let c = &watch.progress;
            let advances = advance_windows(steps).map(|w| c[c.len() - 1] - c[c.len() - 1 - w]);
            let mut rng = srmr_lattice::stream(seed, 2 * k + 1);
            let mut robot = test_start(policies, start, &mut rng);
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
                success: matches!(task, Task::Goal { .. })
                    .then_some(watch.reached.is_some() as i32 as f64),
                reached: watch.reached,
            }
        })
        .collect()
}

/// Test run `k` of [`test_cube_runs`] again, its first `T` steps (those
/// its reward and stuck criterion read) watched by `observer`: the same
/// start, stream and actor, so the same moves.
pub(crate) fn replay_cube_test_run<O: srmr_cubes::Observer>(
    policies: Option<&[CubePolicy]>,
    start: &Robot,
    protocol: &crate::TestProtocol,
    seed: u64,
    k: u64,
    observer: &mut O,
) {
    let mut rng = srmr_lattice::stream(seed, 2 * k);
    let mut robot = test_start(policies, start, &mut rng);
    let episode = Episode {
        steps: protocol.steps,
        order: protocol.order,
    };
    run_sampled(policies, &mut robot, &episode, &mut rng, observer);
}
