//! Test runs of a learned policy or any controller (SPEC section 9).

use crate::config::TestProtocol;
use crate::policy::{policy_for, Policy};
use crate::sampling::PolicyCache;
use rand::Rng;
use serde::{Deserialize, Serialize};
use srmr_lattice::{
    stream, Action, Cell, Controller, Episode, EpisodeResult, Observer, Robot, Task, Turn, World,
};

/// One test run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestRun {
    /// The robot's reward under the task over the `T` steps.
    pub reward: f64,
    /// The centre of mass advanced less than 0.5 cells over the last
    /// `max(10, T/5)` steps (a locally optimal configuration, figure 11);
    /// in other tasks, the task's progress ([`Task::progress`]) did.
    pub stuck: bool,
    /// Under the greedy policy the robot reached a configuration where no
    /// module's chosen move executes.
    pub frozen: bool,
    /// The shape criterion (`docs/stuck.md`): the same run, continued to
    /// `4T` steps, ends in a configuration (the set of occupied cells) it
    /// was already in at step `3T` or earlier: over at least `T` steps it
    /// went nowhere and came back.
    pub recurrent: bool,
    /// How far the centre of mass advanced over the last `w` of the `T`
    /// steps, for each window `w` of [`advance_windows`]: `stuck` is
    /// `advances[1] < 0.5`, and other progress criteria can be read off.
    pub advances: [f64; 4],
    /// The task's success measure ([`Task::success`]): for a goal, 1 when
    /// a module reached it at some step up to `T`; for a shape, the
    /// fraction of the target occupied at step `T`. None for locomotion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success: Option<f64>,
    /// For a goal: the first step (0 = the start) at which a module was in it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reached: Option<usize>,
}

/// The windows of [`TestRun::advances`] for a run of `steps` steps:
/// `max(5, T/10)`, `max(10, T/5)` (SPEC section 9's), `max(25, T/2)` and
/// `T`, each at most `T`.
pub fn advance_windows(steps: usize) -> [usize; 4] {
    [(5, 10), (10, 5), (25, 2), (1, 1)].map(|(least, part)| (steps / part).max(least).min(steps))
}

/// How much longer than `T` the shape criterion's run is.
pub const RECURRENCE_FACTOR: usize = 4;

/// Runs policies (one shared, or one per module) by sampling, or greedily.
#[derive(Clone, Debug)]
pub struct PolicyController {
    policies: Vec<Policy>,
    caches: Vec<PolicyCache>,
    greedy: bool,
}

impl PolicyController {
    pub fn new(policies: Vec<Policy>, greedy: bool) -> PolicyController {
        let caches = vec![PolicyCache::default(); policies.len()];
        PolicyController {
            policies,
            caches,
            greedy,
        }
    }

    /// The same policies, choosing the most probable action.
    pub fn greedy(&self) -> PolicyController {
        PolicyController::new(self.policies.clone(), true)
    }

    pub fn policies(&self) -> &[Policy] {
        &self.policies
    }

    /// Distributed policies: one per module, modules permuted over the start cells.
    pub fn is_distributed(&self) -> bool {
        self.policies.len() > 1
    }
}

impl Controller for PolicyController {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let k = policy_for(self.policies.len(), turn.module);
        let policy = &self.policies[k];
        let o = policy.space.observe(turn);
        if self.greedy {
            policy.greedy(o)
        } else {
            self.caches[k].sample(policy, o, rng)
        }
    }
}

/// What a test run watches: the task's progress over its first `steps`
/// steps (the centre of mass's `x`, for the paper's task), each module's
/// cell at the start and at step `steps` (the reward), when a goal was
/// first reached, and the configuration's hash after every step of the
/// whole run.
struct Watch<'a> {
    task: &'a Task,
    steps: usize,
    start: Vec<Cell>,
    end: Vec<Cell>,
    progress: Vec<f64>,
    shapes: Vec<u64>,
    reached: Option<usize>,
}

impl<'a> Watch<'a> {
    fn new(task: &'a Task, steps: usize) -> Watch<'a> {
        Watch {
            task,
            steps,
            start: Vec::new(),
            end: Vec::new(),
            progress: Vec::with_capacity(steps + 1),
            shapes: Vec::with_capacity(RECURRENCE_FACTOR * steps + 1),
            reached: None,
        }
    }

    /// After step `step` (0: the start).
    fn record(&mut self, step: usize, robot: &Robot) {
        if step <= self.steps {
            self.progress.push(self.task.progress(robot.cells()));
            if self.reached.is_none()
                && matches!(self.task, Task::Goal { .. })
                && self.task.success(robot.cells()) == Some(1.0)
            {
                self.reached = Some(step);
            }
        }
        if step == self.steps {
            self.end = robot.cells().to_vec();
        }
        self.shapes.push(shape_hash(robot));
    }

    /// The reward of the first `steps` steps; for the paper's task, as
    /// [`EpisodeResult::reward`] of a run that long.
    fn reward(&self) -> f64 {
        if self.task.is_east() {
            let displacement = self
                .end
                .iter()
                .zip(&self.start)
                .map(|(a, b)| a.x - b.x)
                .collect();
            return EpisodeResult { displacement }.reward();
        }
        self.task.rewards(&self.start, &self.end).robot
    }

    fn success(&self) -> Option<f64> {
        match self.task {
            Task::Goal { .. } => Some(self.reached.is_some() as i32 as f64),
            _ => self.task.success(&self.end),
        }
    }
}

impl Observer for Watch<'_> {
    fn start(&mut self, robot: &Robot) {
        self.start = robot.cells().to_vec();
        self.record(0, robot);
    }
    fn step_end(&mut self, t: usize, robot: &Robot) {
        self.record(t + 1, robot);
    }
}

/// A hash of the set of occupied cells, whichever module is where: a sum
/// of mixed cell coordinates (splitmix64's finalizer), so order does not matter.
fn shape_hash(robot: &Robot) -> u64 {
    robot.cells().iter().fold(0u64, |h, c| {
        let mut z =
            ((c.x as u32 as u64) << 32 | c.y as u32 as u64).wrapping_add(0x9e3779b97f4a7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        h.wrapping_add(z ^ (z >> 31))
    })
}

/// Whether the last configuration of `shapes` (steps `0..=L`) was already
/// there at step `L - T` or earlier, where `L = RECURRENCE_FACTOR * T`.
pub fn is_recurrent(shapes: &[u64], steps: usize) -> bool {
    let Some((last, before)) = shapes.split_last() else {
        return false;
    };
    let horizon = before.len().saturating_sub(steps.saturating_sub(1));
    before[..horizon].contains(last)
}

/// Whether some step passed with no move executed.
#[derive(Default)]
struct Stall {
    moved: bool,
    frozen: bool,
}

impl Observer for Stall {
    fn turn(&mut self, _t: usize, _m: usize, _a: Action, from: Cell, to: Cell) {
        self.moved |= from != to;
    }
    fn step_end(&mut self, _t: usize, _robot: &Robot) {
        self.frozen |= !self.moved;
        self.moved = false;
    }
}

/// Whether the centre of mass advanced less than 0.5 cells over the last
/// `max(10, T/5)` steps (all of them, for shorter runs).
pub fn is_stuck(centroids: &[f64]) -> bool {
    let steps = centroids.len() - 1;
    let window = advance_windows(steps)[1];
    centroids[steps] - centroids[steps - window] < 0.5
}

/// `protocol.runs` test runs in `world`: run `k` samples with the stream
/// `(seed, 2k)` and checks for freezing greedily with `(seed, 2k + 1)`.
/// With `permute`, modules are shuffled over the start cells first
/// (distributed policies).
pub fn test_runs<S: Controller, G: Controller>(
    sampled: &mut S,
    greedy: &mut G,
    world: &World,
    protocol: &TestProtocol,
    seed: u64,
    permute: bool,
) -> Vec<TestRun> {
    (0..protocol.runs)
        .map(|k| test_run(sampled, greedy, world, protocol, seed, permute, k))
        .collect()
}

/// Test run `k` of [`test_runs`] alone.
pub fn test_run<S: Controller, G: Controller>(
    sampled: &mut S,
    greedy: &mut G,
    world: &World,
    protocol: &TestProtocol,
    seed: u64,
    permute: bool,
    k: u64,
) -> TestRun {
    // One run of `RECURRENCE_FACTOR * T` steps: its first `T` steps are the
    // test run (reward, progress); all of it decides the shape criterion.
    let episode = Episode {
        steps: protocol.steps,
        order: protocol.order,
    };
    let mut rng = stream(seed, 2 * k);
    let mut robot = world.start.clone();
    if permute {
        robot.shuffle_modules(&mut rng);
    }
    let mut watch = Watch::new(&world.task, protocol.steps);
    Episode {
        steps: RECURRENCE_FACTOR * protocol.steps,
        ..episode
    }
    .run(&mut robot, sampled, &mut rng, &mut watch);
    let c = &watch.progress;
    let advances = advance_windows(protocol.steps).map(|w| c[c.len() - 1] - c[c.len() - 1 - w]);
    let mut rng = stream(seed, 2 * k + 1);
    let mut robot = world.start.clone();
    if permute {
        robot.shuffle_modules(&mut rng);
    }
    let mut stall = Stall::default();
    episode.run(&mut robot, greedy, &mut rng, &mut stall);
    TestRun {
        reward: watch.reward(),
        stuck: is_stuck(&watch.progress),
        frozen: stall.frozen,
        recurrent: is_recurrent(&watch.shapes, protocol.steps),
        advances,
        success: watch.success(),
        reached: watch.reached,
    }
}

/// Test runs of learned policies.
pub fn test_policies(
    policies: &[Policy],
    world: &World,
    protocol: &TestProtocol,
    seed: u64,
) -> Vec<TestRun> {
    let mut sampled = PolicyController::new(policies.to_vec(), false);
    let mut greedy = sampled.greedy();
    test_runs(
        &mut sampled,
        &mut greedy,
        world,
        protocol,
        seed,
        policies.len() > 1,
    )
}

/// Mean and sample standard deviation of rewards.
pub fn mean_sd(runs: &[TestRun]) -> (f64, f64) {
    let rewards: Vec<f64> = runs.iter().map(|r| r.reward).collect();
    (crate::stats::mean(&rewards), crate::stats::sd(&rewards))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stuck_uses_the_last_fifth_or_ten_steps() {
        let mut c: Vec<f64> = (0..=50).map(|t| t as f64 * 0.2).collect();
        assert!(!is_stuck(&c));
        for v in c.iter_mut().skip(41) {
            *v = 8.0;
        }
        assert!(is_stuck(&c));
        assert!(is_stuck(&[0.0, 0.0, 0.1]));
    }

    #[test]
    fn recurrent_means_back_where_it_was_at_least_t_steps_ago() {
        // T = 2, L = 8: the last shape must be among steps 0..=6.
        let moving: Vec<u64> = (0..=8).collect();
        assert!(!is_recurrent(&moving, 2));
        let mut back = moving.clone();
        back[8] = 6;
        assert!(is_recurrent(&back, 2));
        back[8] = 7; // one step ago: not T steps
        assert!(!is_recurrent(&back, 2));
        assert!(is_recurrent(&[5; 9], 2));
    }

    #[test]
    fn shape_hash_ignores_which_module_is_where() {
        let a = Robot::block(6).unwrap();
        let mut b = a.clone();
        b.shuffle_modules(&mut stream(3, 0));
        assert_eq!(shape_hash(&a), shape_hash(&b));
        assert_ne!(shape_hash(&a), shape_hash(&Robot::block(7).unwrap()));
    }
}
