//! GAPS on sliding cubes (docs/cubes.md): it learns to roll East where the
//! random controller does not, and the same seed learns the same.

use srmr_cubes::{Episode, Robot, Uniform};
use srmr_lattice::{stream, Task};
use srmr_learn::{check_cubes, test_cubes, train_cubes, LearnConfig, Mode};

fn block8() -> Robot {
    Robot::block(8).unwrap()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn gaps_learns_to_roll_eight_cubes_east() {
    let config = LearnConfig {
        modules: 8,
        episodes: 10_000,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let trained = train_cubes(&config, 0);
    let learned = mean(&test_cubes(
        &trained.policies,
        &block8(),
        &Task::default(),
        50,
        50,
        1,
    ));
    let random = mean(
        &(0..50)
            .map(|k| {
                let mut r = Robot::block(8).unwrap();
                Episode::default()
                    .run(&mut r, &mut Uniform, &mut stream(1, k), &mut ())
                    .reward()
            })
            .collect::<Vec<_>>(),
    );
    assert!(random.abs() < 0.3, "random {random}");
    assert!(learned > 1.0, "learned {learned}, random {random}");
    // Rows only for the observations met: a few thousand of 2^18.
    assert!(trained.policies[0].len() < 20_000);
}

#[test]
fn the_same_seed_learns_the_same_and_distributed_has_a_policy_per_module() {
    let config = LearnConfig {
        modules: 8,
        episodes: 300,
        mode: Mode::Distributed,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let (a, b) = (train_cubes(&config, 5), train_cubes(&config, 5));
    assert_eq!(a, b);
    assert_eq!(a.policies.len(), 8);
    assert_ne!(train_cubes(&config, 6).curve, a.curve);
    let bad = LearnConfig {
        observation: srmr_learn::ObservationKind::Extended,
        ..config
    };
    assert!(check_cubes(&bad).unwrap_err().contains("observation"));
}

#[test]
fn the_y_mirror_shares_rows_and_learns_faster_here() {
    use srmr_learn::mirror_observation;
    for o in [0u32, 1, 4, 8, 1 << 6, (1 << 18) - 1, 0x2_a5a5] {
        assert_eq!(mirror_observation(mirror_observation(o)), o);
    }
    // N (bit 2) and S (bit 3) swap; E (bit 0) stays.
    assert_eq!(mirror_observation(1 << 2), 1 << 3);
    assert_eq!(mirror_observation(1), 1);
    let config = |mirror| {
        LearnConfig {
            modules: 8,
            episodes: 10_000,
            dimensions: 3,
            mirror,
            ..LearnConfig::default()
        }
        .resolve()
        .unwrap()
    };
    let (plain, mirrored) = (
        train_cubes(&config(false), 0),
        train_cubes(&config(true), 0),
    );
    let score = |t: &srmr_learn::CubeTrained| {
        mean(&test_cubes(
            &t.policies,
            &block8(),
            &Task::default(),
            50,
            50,
            1,
        ))
    };
    assert!(
        score(&mirrored) > score(&plain),
        "{} vs {}",
        score(&mirrored),
        score(&plain)
    );
    assert!(
        mirrored.policies[0].len() < plain.policies[0].len(),
        "half the rows, about"
    );
    // An image observation reads its canonical row, actions mirrored.
    let p = &mirrored.policies[0];
    let (o, theta) = p.rows().next().map(|(o, t)| (o, *t)).unwrap();
    let m = mirror_observation(o);
    if m != o {
        let image = p.theta(m);
        for a in srmr_cubes::Action::all() {
            assert_eq!(image[a.mirrored().index()], theta[a.index()]);
        }
    }
    assert!(
        LearnConfig {
            mirror: true,
            ..LearnConfig::default()
        }
        .resolve()
        .is_err(),
        "3D only"
    );
}

#[test]
fn q_learning_and_sarsa_learn_one_shared_table() {
    for learner in [srmr_learn::Learner::QLearning, srmr_learn::Learner::Sarsa] {
        let config = LearnConfig {
            learner,
            modules: 8,
            episodes: 300,
            dimensions: 3,
            ..LearnConfig::default()
        }
        .resolve()
        .unwrap();
        let (a, b) = (train_cubes(&config, 2), train_cubes(&config, 2));
        assert_eq!(a, b, "{learner:?}");
        assert_eq!(a.policies.len(), 1);
        assert!(!a.policies[0].is_empty());
        let distributed = LearnConfig {
            mode: Mode::Distributed,
            ..config
        };
        assert!(distributed.resolve().is_err());
    }
}

#[test]
fn cube_test_runs_measure_reward_stuck_and_frozen_as_in_2d() {
    use srmr_learn::{test_cube_runs, TestProtocol};
    let protocol = TestProtocol {
        steps: 50,
        runs: 12,
        ..TestProtocol::default()
    };
    let random = test_cube_runs(None, &block8(), &Task::default(), &protocol, 3);
    assert_eq!(random.len(), 12);
    assert_eq!(
        random,
        test_cube_runs(None, &block8(), &Task::default(), &protocol, 3),
        "same seed, same runs"
    );
    // The random controller wanders: rarely far, and never frozen greedily
    // (it is not greedy: some module moves in every step).
    assert!(random
        .iter()
        .all(|r| r.reward.abs() < 5.0 && r.success.is_none()));
    let config = LearnConfig {
        modules: 8,
        episodes: 10_000,
        dimensions: 3,
        mirror: true,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let learned = test_cube_runs(
        Some(&train_cubes(&config, 0).policies),
        &block8(),
        &Task::default(),
        &protocol,
        3,
    );
    let reward =
        |runs: &[srmr_learn::TestRun]| mean(&runs.iter().map(|r| r.reward).collect::<Vec<_>>());
    assert!(
        reward(&learned) > reward(&random) + 1.0,
        "{} vs {}",
        reward(&learned),
        reward(&random)
    );
    // The reward is the advance of the centre of mass over the T steps,
    // the widest window.
    assert!(learned
        .iter()
        .all(|r| (r.advances[3] - r.reward).abs() < 1e-9));
}
