//! GAPS on sliding cubes against the random controller:
//! `cubes_gaps [MODULES] [EPISODES] [centralized|distributed|q-learning|sarsa] [SEED] [mirror]`.

use srmr_cubes::{Episode, Robot, Uniform};
use srmr_lattice::stream;
use srmr_learn::{test_cubes, train_cubes, LearnConfig, Learner, Mode};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |k: usize, d: u64| args.get(k).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (modules, episodes, seed) = (arg(0, 8) as usize, arg(1, 10_000), arg(3, 0));
    let (mode, learner) = match args.get(2).map(String::as_str) {
        Some("distributed") => (Mode::Distributed, Learner::Gaps),
        Some("q-learning") => (Mode::Centralized, Learner::QLearning),
        Some("sarsa") => (Mode::Centralized, Learner::Sarsa),
        _ => (Mode::Centralized, Learner::Gaps),
    };
    let mirror = args.iter().any(|a| a == "mirror");
    let config = LearnConfig {
        modules,
        episodes,
        mode,
        learner,
        dimensions: 3,
        mirror,
        ..LearnConfig::default()
    }
    .resolve()
    .expect("valid");
    let started = std::time::Instant::now();
    let trained = train_cubes(&config, seed);
    let secs = started.elapsed().as_secs_f64();
    let last: f64 = trained.curve.iter().rev().take(500).sum::<f64>() / 500f64.min(episodes as f64);
    let tests = test_cubes(
        &trained.policies,
        &Robot::block(modules).unwrap(),
        &srmr_lattice::Task::default(),
        50,
        100,
        1,
    );
    let random: Vec<f64> = (0..100)
        .map(|k| {
            let mut r = Robot::block(modules).unwrap();
            Episode::default()
                .run(&mut r, &mut Uniform, &mut stream(1, k), &mut ())
                .reward()
        })
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{modules} cubes, {learner:?} {mode:?}{}, {episodes} episodes in {secs:.1} s: learning reward (last 500) {last:.2}; test {:.2}; random {:.2}; observations {}",
        if mirror { ", mirrored" } else { "" },
        mean(&tests),
        mean(&random),
        trained.policies.iter().map(|p| p.len()).sum::<usize>()
    );
}
