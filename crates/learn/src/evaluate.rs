//! Test runs of a learned policy or any controller (SPEC section 9).

use crate::config::TestProtocol;
use crate::policy::{policy_for, Policy};
use crate::sampling::PolicyCache;
use rand::Rng;
use serde::{Deserialize, Serialize};
use srmr_lattice::{stream, Action, Cell, Controller, Episode, Observer, Robot, Turn};

/// One test run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestRun {
    pub reward: f64,
    /// The centre of mass advanced less than 0.5 cells over the last
    /// `max(10, T/5)` steps (a locally optimal configuration, figure 11).
    pub stuck: bool,
    /// Under the greedy policy the robot reached a configuration where no
    /// module's chosen move executes.
    pub frozen: bool,
}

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

/// Centre of mass after every step.
struct Progress(Vec<f64>);

impl Observer for Progress {
    fn start(&mut self, robot: &Robot) {
        self.0.push(robot.centroid_x());
    }
    fn step_end(&mut self, _t: usize, robot: &Robot) {
        self.0.push(robot.centroid_x());
    }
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
    let window = (steps / 5).max(10).min(steps);
    centroids[steps] - centroids[steps - window] < 0.5
}

/// `protocol.runs` test runs: run `k` samples with the stream `(seed, 2k)`
/// and checks for freezing greedily with `(seed, 2k + 1)`. With `permute`,
/// modules are shuffled over the start cells first (distributed policies).
pub fn test_runs<S: Controller, G: Controller>(
    sampled: &mut S,
    greedy: &mut G,
    start: &Robot,
    protocol: &TestProtocol,
    seed: u64,
    permute: bool,
) -> Vec<TestRun> {
    (0..protocol.runs)
        .map(|k| test_run(sampled, greedy, start, protocol, seed, permute, k))
        .collect()
}

/// Test run `k` of [`test_runs`] alone.
pub fn test_run<S: Controller, G: Controller>(
    sampled: &mut S,
    greedy: &mut G,
    start: &Robot,
    protocol: &TestProtocol,
    seed: u64,
    permute: bool,
    k: u64,
) -> TestRun {
    let episode = Episode {
        steps: protocol.steps,
        order: protocol.order,
    };
    let mut rng = stream(seed, 2 * k);
    let mut robot = start.clone();
    if permute {
        robot.shuffle_modules(&mut rng);
    }
    let mut progress = Progress(Vec::with_capacity(protocol.steps + 1));
    let reward = episode
        .run(&mut robot, sampled, &mut rng, &mut progress)
        .reward();
    let mut rng = stream(seed, 2 * k + 1);
    let mut robot = start.clone();
    if permute {
        robot.shuffle_modules(&mut rng);
    }
    let mut stall = Stall::default();
    episode.run(&mut robot, greedy, &mut rng, &mut stall);
    TestRun {
        reward,
        stuck: is_stuck(&progress.0),
        frozen: stall.frozen,
    }
}

/// Test runs of learned policies.
pub fn test_policies(
    policies: &[Policy],
    start: &Robot,
    protocol: &TestProtocol,
    seed: u64,
) -> Vec<TestRun> {
    let mut sampled = PolicyController::new(policies.to_vec(), false);
    let mut greedy = sampled.greedy();
    test_runs(
        &mut sampled,
        &mut greedy,
        start,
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
}
