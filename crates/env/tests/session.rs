//! Sessions and batches against srmr's own episodes.

use srmr_control::builtin;
use srmr_env::{Batch, EnvConfig, MaskKind, Outputs, RewardTiming, Session};
use srmr_lattice::{stream, Action, Cell, Controller, Episode, Observer, Turn};
use srmr_learn::{LearnConfig, Mode, ObservationKind, SupportKind};
use std::sync::Arc;

fn config(learn: LearnConfig, rewards: RewardTiming) -> Arc<EnvConfig> {
    Arc::new(EnvConfig::new(learn, MaskKind::Executable, rewards).unwrap())
}

/// Every turn of an episode, as `srmr play --trace` records it.
#[derive(Default)]
struct Trace(Vec<(usize, Action, Cell, Cell)>);

impl Observer for Trace {
    fn turn(&mut self, _t: usize, module: usize, action: Action, from: Cell, to: Cell) {
        self.0.push((module, action, from, to));
    }
}

#[test]
fn a_session_takes_the_turns_of_an_episode() {
    for (seed, world) in [(5, "flat"), (9, "step:height=1"), (2, "rough:height=2")] {
        let learn = LearnConfig {
            steps: 40,
            world: srmr_lattice::Terrain::from_spec(world).unwrap(),
            ..LearnConfig::default()
        };
        let config = config(learn, RewardTiming::Step);
        let mut robot = config.world.start.clone();
        let mut trace = Trace::default();
        let mut hand = builtin("hand").unwrap();
        let episode = Episode {
            steps: 40,
            ..Episode::default()
        };
        episode.run(&mut robot, &mut hand, &mut stream(seed, 0), &mut trace);
        let mut session = Session::new(config, seed);
        for &(module, action, from, to) in &trace.0 {
            assert_eq!(session.current(), Some(module));
            let turn = session.act(action).unwrap();
            assert_eq!((turn.from, turn.to), (from, to), "{world}");
        }
        assert!(session.is_over());
        assert_eq!(session.robot().cells(), robot.cells());
    }
}

/// A controller that takes the actions chosen at each step's start.
struct Planned<'a>(&'a [Action]);

impl Controller for Planned<'_> {
    fn choose<R: rand::Rng + ?Sized>(&mut self, turn: &Turn<'_>, _: &mut R) -> Action {
        self.0[turn.module]
    }
}

/// `write_row` (the batch's one reading of a module's cells, with its own
/// path for the Moore space) writes what `write_observation` and
/// `write_mask` write apart, in every space and under both masks.
#[test]
fn a_row_is_the_observation_and_the_mask() {
    use ObservationKind::*;
    let spaces = [
        (Moore, false, SupportKind::None, "flat"),
        (Moore, true, SupportKind::None, "rough:height=2"),
        (Extended, false, SupportKind::None, "flat"),
        (MooreBlocked, false, SupportKind::None, "step:height=1"),
        (Moore, false, SupportKind::OneHop, "flat"),
        (Extended, true, SupportKind::MultiHop, "flat"),
    ];
    for (observation, prescreen, support, world) in spaces {
        for mask in [MaskKind::Executable, MaskKind::Allowed] {
            let learn = LearnConfig {
                modules: 12,
                steps: 25,
                observation,
                prescreen,
                support,
                world: srmr_lattice::Terrain::from_spec(world).unwrap(),
                ..LearnConfig::default()
            };
            let config = Arc::new(EnvConfig::new(learn, mask, RewardTiming::Step).unwrap());
            let k = config.observation_bits();
            let mut session = Session::new(config, 4);
            let mut pick = stream(7, 0);
            let mut failed = vec![false; 12];
            let (mut obs, mut want_obs) = (vec![9; k], vec![9; k]);
            let (mut row_mask, mut want_mask) = ([9; 9], [9; 9]);
            while !session.is_over() {
                for m in 0..12 {
                    session.write_row(m, &mut obs, &mut row_mask);
                    session.write_observation(m, &mut want_obs);
                    session.write_mask(m, &mut want_mask);
                    assert_eq!(
                        (&obs, row_mask),
                        (&want_obs, want_mask),
                        "{world}, {mask:?}"
                    );
                }
                let actions: Vec<Action> = (0..12)
                    .map(|m| {
                        let legal: Vec<Action> = session.mask(m).iter().collect();
                        legal[rand::RngExt::random_range(&mut pick, 0..legal.len())]
                    })
                    .collect();
                session.step(&actions, &mut failed);
            }
        }
    }
}

#[test]
fn parallel_steps_run_the_step_s_turns_in_order() {
    let learn = LearnConfig {
        modules: 10,
        steps: 30,
        ..LearnConfig::default()
    };
    let config = config(learn, RewardTiming::Step);
    let mut session = Session::new(config.clone(), 3);
    let mut reference = config.world.start.clone();
    let mut rng = stream(3, 0);
    let mut pick = stream(99, 0);
    let mut failed = vec![false; 10];
    let mut failures = 0;
    while !session.is_over() {
        let actions: Vec<Action> = (0..10)
            .map(|m| {
                let legal: Vec<Action> = session.mask(m).iter().collect();
                legal[rand::RngExt::random_range(&mut pick, 0..legal.len())]
            })
            .collect();
        // The reference: one step of srmr's episode with those actions.
        let one = Episode {
            steps: 1,
            order: config.order,
        };
        let before = reference.cells().to_vec();
        one.run(&mut reference, &mut Planned(&actions), &mut rng, &mut ());
        session.step(&actions, &mut failed);
        assert_eq!(session.robot().cells(), reference.cells());
        assert!(session.robot().is_valid());
        for m in 0..10 {
            let moved = before[m] != reference.cells()[m];
            assert_eq!(failed[m], actions[m] != Action::Nop && !moved);
            failures += failed[m] as usize;
        }
    }
    assert!(failures > 0, "some moves lose their room to earlier turns");
}

#[test]
fn step_rewards_add_up_to_the_episode_s() {
    for (mode, task) in [
        (Mode::Centralized, "east"),
        (Mode::Distributed, "east"),
        (Mode::Centralized, "goal:x=9,y=2"),
        (Mode::Distributed, "goal:x=9,y=2"),
    ] {
        let learn = LearnConfig {
            mode,
            task: srmr_lattice::TaskSpec::from_spec(task).unwrap(),
            ..LearnConfig::default()
        };
        let mut sums = [0.0; 15];
        let mut step = Session::new(config(learn.clone(), RewardTiming::Step), 4);
        let mut end = Session::new(config(learn, RewardTiming::Episode), 4);
        let mut hand = builtin("hand").unwrap();
        let mut rng = stream(0, 0);
        while let Some(m) = step.current() {
            let turn = Turn::new(step.robot(), m, step.t());
            let a = hand.choose(&turn, &mut rng);
            if step.act(a).unwrap().step_ended {
                sums.iter_mut()
                    .zip(step.rewards())
                    .for_each(|(s, r)| *s += r);
            }
            let last = end.act(a).unwrap();
            if !end.is_over() {
                assert!(end.rewards().iter().all(|&r| r == 0.0) || !last.step_ended);
            }
        }
        let want = end.episode_rewards();
        for (k, s) in sums.iter().enumerate() {
            let w = match mode {
                Mode::Centralized => want.robot,
                Mode::Distributed => want.modules[k],
            };
            assert!((s - w).abs() < 1e-9, "{task} {mode:?}: {s} vs {w}");
            assert!((end.rewards()[k] - w).abs() < 1e-12);
        }
    }
}

fn run_batch(threads: usize) -> Vec<Vec<u8>> {
    let learn = LearnConfig {
        modules: 6,
        steps: 12,
        ..LearnConfig::default()
    };
    let config = EnvConfig::new(learn, MaskKind::Executable, RewardTiming::Step).unwrap();
    let (envs, m, k) = (40, 6, 8);
    let rows = envs * m;
    let mut batch = Batch::new(config, envs, 7, threads).unwrap();
    let (mut obs, mut mask, mut fin) = (vec![0; rows * k], vec![0; rows * 9], vec![0; rows * k]);
    let mut reward = vec![0.0; rows];
    let (mut term, mut trunc, mut failed) =
        (vec![false; rows], vec![false; rows], vec![false; rows]);
    batch.reset(Some(7), &mut obs, &mut mask);
    let mut seen = Vec::new();
    let mut sampled = vec![0; rows];
    for _ in 0..30 {
        batch.sample_actions(&mask, &mut sampled);
        let actions: Vec<Action> = sampled.iter().map(|&a| Action::ALL[a as usize]).collect();
        let out = Outputs {
            obs: &mut obs,
            mask: &mut mask,
            reward: &mut reward,
            terminated: &mut term,
            truncated: &mut trunc,
            failed: &mut failed,
            final_obs: &mut fin,
        };
        batch.step(&actions, out);
        seen.push(obs.clone());
        seen.push(reward.iter().flat_map(|r| r.to_le_bytes()).collect());
        seen.push(trunc.iter().map(|&t| t as u8).collect());
    }
    seen
}

#[test]
fn batches_do_not_depend_on_threads() {
    assert_eq!(run_batch(1), run_batch(3));
}
