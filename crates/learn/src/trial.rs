//! One learning trial: initial parameters, IGAPS stages, the episode loop
//! and the learning curve.

use crate::config::{Init, LearnConfig, Learner, Mode};
use crate::features::{extended_masks, standard_masks};
use crate::gaps::Gaps;
use crate::policy::{Policy, Representation};
use crate::td::{TdKind, TdLearner};
use rand::Rng;
use serde::{Deserialize, Serialize};
use srmr_lattice::{stream, Action, Episode, Robot, World};

/// One learning episode's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// 0-based, counting IGAPS stages.
    pub episode: u64,
    pub reward: f64,
    pub alpha: f64,
    pub beta: f64,
    /// Robot size of the episode (changes across IGAPS stages).
    pub modules: usize,
}

/// What a trial learned.
#[derive(Clone, Debug, PartialEq)]
pub struct Trained {
    /// One policy (centralized) or one per module (distributed), at the final beta.
    pub policies: Vec<Policy>,
    pub curve: Vec<CurvePoint>,
}

/// The policy a trial starts from: zeros or uniform noise, then the
/// partially known rules if asked for.
pub fn initial_policy<R: Rng + ?Sized>(config: &LearnConfig, rng: &mut R) -> Policy {
    let space = config.space();
    let representation = match config.learner {
        Learner::Llgaps => {
            let mut masks = standard_masks();
            if space.extended {
                masks.extend(extended_masks());
            }
            Representation::LogLinear { masks }
        }
        _ => Representation::Tabular,
    };
    let mut policy = Policy::zeros(space, representation, config.beta().at(0));
    if config.init == Init::Uniform {
        policy.randomize(config.init_scale, rng);
    }
    if config.partial_policy {
        set_partial_policy(&mut policy, config.partial_strength);
    }
    policy
}

/// Section 4.2.7: prefer N when every observed neighbour is in the East
/// column (NE, E, SE), and S when every one is in the West column (NW, W,
/// SW). Only the Moore part of the observation counts.
pub fn set_partial_policy(policy: &mut Policy, strength: f64) {
    const EAST: usize = 2 | 4 | 8;
    const WEST: usize = 32 | 64 | 128;
    for o in 0..policy.space.size() {
        let seen = o & 0xff;
        if seen == 0 {
            continue;
        }
        if seen & !EAST == 0 {
            policy.theta[o * 9 + Action::N.index()] = strength;
        } else if seen & !WEST == 0 {
            policy.theta[o * 9 + Action::S.index()] = strength;
        }
    }
}

/// Runs a learning trial in `world` (its start is the target robot; see
/// [`LearnConfig::world`]) with `seed`. `on_episode` sees every episode as
/// it ends (for progress bars).
pub fn train(
    config: &LearnConfig,
    world: &World,
    seed: u64,
    on_episode: impl FnMut(&CurvePoint),
) -> Trained {
    train_watched(config, world, seed, on_episode, 0, |_, _| {})
}

/// [`train`], and every `every` episodes (0: never) `watch` sees how many
/// episodes are done and the policies as they are then (a TD learner's as
/// its Q-table), for viewers that show a trial as it learns. The trial is
/// the same as `train`'s.
pub fn train_watched(
    config: &LearnConfig,
    world: &World,
    seed: u64,
    mut on_episode: impl FnMut(&CurvePoint),
    every: u64,
    mut watch: impl FnMut(u64, &[Policy]),
) -> Trained {
    let mut done = 0u64;
    let mut due = move || {
        done += 1;
        (every > 0 && done.is_multiple_of(every)).then_some(done)
    };
    let mut rng = stream(seed, 0);
    let (alpha, beta) = (config.alpha(), config.beta());
    let episode = Episode {
        steps: config.steps,
        order: config.order,
    };
    // IGAPS stages, then the target: each stage's robot is built when the
    // stage begins (a thousand-module trial has a thousand stages).
    let stages: Vec<(Option<usize>, u64)> = config
        .stage_sizes()
        .into_iter()
        .map(|n| (Some(n), config.stage_episodes))
        .chain([(None, config.episodes)])
        .collect();
    let start = &world.start;
    let robot_of = |size: Option<usize>| match size {
        Some(n) => {
            world
                .with_start(Robot::block(n).expect("a stage is smaller than the checked target"))
                .expect("stages checked with the config")
                .start
        }
        None => start.clone(),
    };
    let mut curve = Vec::with_capacity(config.total_episodes() as usize);
    let mut e = 0u64;
    let mut step = |robot: &Robot, run: &mut dyn FnMut(&mut Robot, f64, f64) -> f64| {
        let (a, b) = (alpha.at(e), beta.at(e));
        let mut r = robot.clone();
        let point = CurvePoint {
            episode: e,
            reward: run(&mut r, a, b),
            alpha: a,
            beta: b,
            modules: robot.len(),
        };
        on_episode(&point);
        curve.push(point);
        e += 1;
    };
    let policies = match config.learner {
        Learner::Gaps | Learner::Llgaps => {
            let n = if config.mode == Mode::Distributed {
                start.len()
            } else {
                1
            };
            let policies = (0..n).map(|_| initial_policy(config, &mut rng)).collect();
            let mut gaps = Gaps::distributed(policies).with_task(world.task.clone());
            for &(size, episodes) in &stages {
                let robot = robot_of(size);
                for _ in 0..episodes {
                    step(&robot, &mut |r, a, b| {
                        gaps.learn(r, &episode, a, b, &mut rng).robot
                    });
                    if let Some(done) = due() {
                        watch(done, gaps.policies());
                    }
                }
            }
            gaps.into_policies()
        }
        Learner::QLearning | Learner::Sarsa => {
            let kind = if config.learner == Learner::Sarsa {
                TdKind::Sarsa
            } else {
                TdKind::QLearning
            };
            let init = initial_policy(config, &mut rng);
            let mut td = TdLearner::new(kind, init.space, init.theta, config.gamma)
                .with_task(world.task.clone());
            for &(size, episodes) in &stages {
                let robot = robot_of(size);
                for _ in 0..episodes {
                    step(&robot, &mut |r, a, b| {
                        td.learn(r, &episode, a, b, &mut rng).robot
                    });
                    if let Some(done) = due() {
                        let q = Policy {
                            space: td.space,
                            representation: Representation::Tabular,
                            theta: td.q.clone(),
                            beta: 0.0,
                        };
                        watch(done, std::slice::from_ref(&q));
                    }
                }
            }
            vec![Policy {
                space: td.space,
                representation: Representation::Tabular,
                theta: td.q,
                beta: 0.0,
            }]
        }
    };
    let final_beta = beta.at(config.total_episodes());
    let policies = policies
        .into_iter()
        .map(|p| Policy {
            beta: final_beta,
            ..p
        })
        .collect();
    Trained { policies, curve }
}
