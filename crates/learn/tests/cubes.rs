//! GAPS on sliding cubes (docs/cubes.md): it learns to roll East where the
//! random controller does not, and the same seed learns the same.

use srmr_cubes::{Episode, Robot, Uniform};
use srmr_lattice::stream;
use srmr_learn::{check_cubes, test_cubes, train_cubes, LearnConfig, Mode};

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
    let learned = mean(&test_cubes(&trained.policies, 8, 50, 50, 1));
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
        prescreen: true,
        ..config
    };
    assert!(check_cubes(&bad).unwrap_err().contains("prescreen"));
}
