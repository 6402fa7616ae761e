//! 3D learning trials (`docs/cubes.md` K10, K12): GAPS and LLGAPS,
//! centralized or distributed, IGAPS stages; Q-learning and Sarsa are in
//! `td`.

use super::policy::{init_noise, CubePolicy};
use super::task::{cube_rewards, cube_task};
use super::td::train_td;
use crate::config::{LearnConfig, Learner, Mode};
use crate::policy::policy_for;
use rand::Rng;
use srmr_cubes::{Action, Controller, Episode, Robot, Turn};

/// The controller of an episode: module `i` acts by policy `i` (or the one
/// policy), counting when learning; a mirrored policy acts by the smaller of
/// the observation and its image, the action mirrored back for the image.
pub(crate) struct Actor<'a> {
    pub(crate) policies: &'a mut [CubePolicy],
    pub(crate) init: f64,
    pub(crate) learning: bool,
    /// The module whose index entry was fetched, and its observation then.
    pub(crate) ahead: Option<(usize, u32)>,
}

impl Controller for Actor<'_> {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let policy = &mut self.policies[policy_for(self.policies.len(), turn.module)];
        let (o, mirrored) = policy.canonical(policy.space.observe(turn));
        let a = policy.act(o, self.init, self.learning, rng);
        if mirrored {
            a.mirrored()
        } else {
            a
        }
    }

    /// Starts fetching the rows the next modules will most likely read,
    /// of their observations now (a turn before may change them), without
    /// the support bit. The rows are too many for the caches (tens of
    /// thousands of 0.5 kB), so a turn would otherwise wait on memory
    /// twice: for the row's place in the index, then for the row. So the
    /// index is fetched two turns ahead and the row one turn ahead.
    #[inline(always)]
    fn next_turns(&mut self, robot: &Robot, next: &[usize]) {
        let policies = &*self.policies;
        let observed = |module: usize| {
            let k = policy_for(policies.len(), module);
            (
                k,
                policies[k].canonical(robot.around(module).observation()).0,
            )
        };
        if let Some(&first) = next.first() {
            let (k, o) = match self.ahead {
                Some((module, o)) if module == first => (policy_for(policies.len(), first), o),
                _ => observed(first),
            };
            policies[k].prefetch_row(o);
        }
        self.ahead = next.get(1).map(|&second| {
            let (k, o) = observed(second);
            policies[k].prefetch_index(o);
            (second, o)
        });
    }
}

/// What a 3D trial learned: its policies and the reward of every episode
/// (IGAPS stages included).
#[derive(Clone, Debug, PartialEq)]
pub struct CubeTrained {
    pub policies: Vec<CubePolicy>,
    pub curve: Vec<f64>,
}

/// A 3D learning trial (`config` checked by `check_cubes`) on the config's
/// start robot (`LearnConfig::cube_start`), from `stream(seed, 0)`.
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
    let mut policies: Vec<CubePolicy> = (0..n)
        .map(|_| CubePolicy::initial(config, beta.at(0), &mut rng))
        .collect();
    let init = init_noise(config);
    let task = cube_task(&config.task).expect("a checked task");
    let east = task.is_east();
    let episode = Episode {
        steps: config.steps,
        order: config.order,
    };
    // IGAPS: start blocks of the stage sizes, then the target.
    let stages = config
        .stage_sizes()
        .into_iter()
        .map(|size| {
            (
                Robot::block(size).expect("a stage below the checked target"),
                config.stage_episodes,
            )
        })
        .chain([(config.cube_start(), config.episodes)]);
    let mut curve = Vec::with_capacity(config.total_episodes() as usize);
    let mut e = 0;
    for (start, episodes) in stages {
        for _ in 0..episodes {
            policies.iter_mut().for_each(|p| p.set_beta(beta.at(e)));
            let mut robot = start.clone();
            if n > 1 {
                robot.shuffle_modules(&mut rng);
            }
            let from = if east {
                Vec::new()
            } else {
                robot.cells().to_vec()
            };
            let result = {
                let mut actor = Actor {
                    policies: &mut policies,
                    init,
                    learning: true,
                    ahead: None,
                };
                episode.run(&mut robot, &mut actor, &mut rng, &mut ())
            };
            // The paper's reward exactly, or the task's (K13).
            let task_rewards = (!east).then(|| cube_rewards(&task, &from, robot.cells()));
            let reward = task_rewards
                .as_ref()
                .map_or_else(|| result.reward(), |r| r.robot);
            let (a, next_beta) = (alpha.at(e), beta.at(e + 1));
            if n == 1 {
                policies[0].update(a, reward, next_beta);
            } else {
                for (k, p) in policies.iter_mut().enumerate() {
                    let own = match &task_rewards {
                        Some(r) => r.modules[k],
                        None => result.displacement[k] as f64,
                    };
                    p.update(a, own, next_beta);
                }
            }
            curve.push(reward);
            e += 1;
        }
    }
    let final_beta = beta.at(config.total_episodes());
    policies.iter_mut().for_each(|p| p.set_beta(final_beta));
    CubeTrained { policies, curve }
}
