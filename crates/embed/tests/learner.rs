//! The C learner against srmr's distributed GAPS: one C learner per
//! module, driven by the Rust simulator with the same random numbers, makes
//! the same updates over a thousand episodes.

mod common;

use common::{CLearner, GapsLibrary};
use rand::{Rng, RngExt};
use srmr_embed::export;
use srmr_lattice::{stream, Action, Controller, Episode, Turn, TurnOrder};
use srmr_learn::{
    initial_policy, Gaps, LearnConfig, Mode, ObservationKind, ObservationSpace, Policy, PolicyFile,
    SupportKind,
};
use std::rc::Rc;

/// The C learners as the simulator's controller: each module observes,
/// draws one uniform number (as srmr's sampler does) and asks its learner.
struct CModules<'a> {
    space: ObservationSpace,
    learners: &'a mut [CLearner],
}

impl Controller for CModules<'_> {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let o = self.space.observe(turn);
        let u: f64 = rng.random();
        Action::ALL[self.learners[turn.module].act(o, u)]
    }
}

/// Runs `episodes` episodes of `config` in Rust and in C side by side;
/// the largest parameter difference seen.
fn side_by_side(config: LearnConfig, episodes: u64, seed: u64) -> f64 {
    let config = LearnConfig {
        mode: Mode::Distributed,
        ..config
    }
    .resolve()
    .unwrap();
    let world = config.world();
    let mut rng = stream(seed, 0);
    let policies: Vec<Policy> = (0..config.modules)
        .map(|_| initial_policy(&config, &mut rng))
        .collect();
    let file = PolicyFile::new(config.clone(), seed, policies.clone());
    let exported = export(&file, 0, "learner.json").unwrap();
    let dir = common::folder();
    common::write(dir.path(), &exported);
    let lib = GapsLibrary::new(Rc::new(common::shared_library(
        dir.path(),
        &["srmr_gaps.c"],
    )));
    let mut learners: Vec<CLearner> = policies
        .iter()
        .map(|p| lib.learner(&p.theta, p.beta))
        .collect();
    let mut rust = Gaps::distributed(policies);
    let episode = Episode {
        steps: config.steps,
        order: config.order,
    };
    let (mut rng_rust, mut rng_c) = (stream(seed, 1), stream(seed, 1));
    let mut worst: f64 = 0.0;
    let mut moved = false;
    for e in 0..episodes {
        let (alpha, beta) = (config.alpha().at(e), config.beta().at(e));
        let rewards = rust.learn(
            &mut world.start.clone(),
            &episode,
            alpha,
            beta,
            &mut rng_rust,
        );
        learners.iter_mut().for_each(|l| l.begin_episode(beta));
        let mut robot = world.start.clone();
        robot.shuffle_modules(&mut rng_c);
        let mut modules = CModules {
            space: config.space(),
            learners: &mut learners,
        };
        let result = episode.run(&mut robot, &mut modules, &mut rng_c, &mut ());
        for (k, learner) in learners.iter_mut().enumerate() {
            let reward = result.displacement[k] as f64;
            assert_eq!(
                reward, rewards.modules[k],
                "module {k}'s reward, episode {e}"
            );
            moved |= reward != 0.0;
            learner.end_episode(reward, alpha);
        }
        for (k, (c, policy)) in learners.iter().zip(rust.policies()).enumerate() {
            for (i, (x, y)) in c.theta().iter().zip(&policy.theta).enumerate() {
                let diff = (x - y).abs();
                worst = worst.max(diff);
                assert!(
                    diff <= 1e-9,
                    "episode {e}, module {k}, theta[{}][{}]: C {x}, Rust {y}",
                    i / 9,
                    i % 9
                );
            }
        }
    }
    assert!(moved, "some module was rewarded: the update ran");
    worst
}

#[test]
fn the_papers_distributed_gaps_for_a_thousand_episodes() {
    // 15 modules, 50 steps, the distributed schedules (7,000-episode ramps).
    let worst = side_by_side(LearnConfig::default(), 1_000, 21);
    println!("largest |C - Rust| over 1,000 episodes: {worst:e}");
    // Within 1e-9 is the requirement; the same operations give the same bits.
    assert_eq!(worst, 0.0, "C and Rust agree to {worst:e}, not bit for bit");
}

#[test]
fn pre_screened_support_bit_and_random_turn_order() {
    let config = LearnConfig {
        modules: 8,
        steps: 30,
        order: TurnOrder::Random,
        prescreen: true,
        support: SupportKind::OneHop,
        ..LearnConfig::default()
    };
    side_by_side(config, 200, 22);
}

#[test]
fn extended_observation_and_multi_hop_support() {
    let config = LearnConfig {
        modules: 6,
        steps: 30,
        observation: ObservationKind::Extended,
        support: SupportKind::MultiHop,
        init_scale: 1.0,
        ..LearnConfig::default()
    };
    side_by_side(config, 100, 23);
}
