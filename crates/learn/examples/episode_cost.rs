//! What learning costs against simulating, 15 modules, 50-step episodes; a
//! harness for profilers (`perf record`, `valgrind --tool=callgrind`). The
//! ratio of the two is measured by `cargo bench -p srmr-bench --bench throughput`.
//!
//! ```text
//! cargo run --release -p srmr-learn --example episode_cost -- MODE [N]
//!   sim     N simulation episodes alone (random controller)
//!   hand    N simulation episodes of the hand-designed gait
//!   learn   N GAPS learning episodes alone (the default; alpha 0, as the bench's)
//!   policy  N episodes of `learn`'s policy simulated as it stands
//!   dist-learn  N distributed GAPS learning episodes (alpha 0, as the bench's)
//!   dist-policy N episodes of their policies simulated as they stand
//!   train   N episodes of `srmr train`'s centralized GAPS, then distributed
//!   dist    N episodes of `srmr train`'s distributed GAPS alone
//!   rows    over N learning episodes, the observations met per episode and
//!           how many of them the episode before met too
//!   softmax 10^6 policy rows computed when met, and side by side
//! ```

use srmr_control::{builtin, Uniform};
use srmr_lattice::{stream, Controller, Episode, Robot};
use srmr_learn::{initial_policy, train, Gaps, LearnConfig, Mode, PolicyCache, PolicyController};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u64 = args.get(2).map_or(10_000, |s| s.parse().expect("N"));
    let start = Robot::block(15).unwrap();
    let episode = Episode::default();
    let config = |mode| {
        LearnConfig {
            mode,
            episodes: n,
            ..LearnConfig::default()
        }
        .resolve()
        .unwrap()
    };
    match args.get(1).map_or("learn", |s| s) {
        "sim" => println!(
            "total reward {}",
            simulate(&mut Uniform, &start, &episode, n)
        ),
        "hand" => {
            let mut hand = builtin("hand").unwrap();
            println!("total reward {}", simulate(&mut hand, &start, &episode, n));
        }
        which @ ("learn" | "policy" | "dist-learn" | "dist-policy") => {
            // The bench's early learner (one policy, or one per module;
            // beta 1), learning at alpha 0 or simulated as it stands.
            let mut rng = stream(1, 0);
            let (mode, k) = match which {
                "learn" | "policy" => (Mode::Centralized, 1),
                _ => (Mode::Distributed, 15),
            };
            let config = config(mode);
            let policies: Vec<_> = (0..k).map(|_| initial_policy(&config, &mut rng)).collect();
            let t = Instant::now();
            let total = if which.ends_with("learn") {
                let mut gaps = Gaps::distributed(policies);
                (0..n)
                    .map(|_| {
                        let mut robot = start.clone();
                        gaps.learn(&mut robot, &episode, 0.0, 1.0, &mut rng).robot
                    })
                    .sum()
            } else {
                simulate(
                    &mut PolicyController::new(policies, false),
                    &start,
                    &episode,
                    n,
                )
            };
            let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
            println!("total reward {total}, {us:.2} us an episode");
        }
        which @ ("train" | "dist") => {
            let modes = match which {
                "train" => &[Mode::Centralized, Mode::Distributed][..],
                _ => &[Mode::Distributed],
            };
            for &mode in modes {
                let t = Instant::now();
                train(
                    &config(mode),
                    &srmr_lattice::World::flat(start.clone()),
                    1,
                    |_| {},
                );
                let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
                println!("{mode:?}: {us:.1} us per learning episode");
            }
        }
        "rows" => {
            for mode in [Mode::Centralized, Mode::Distributed] {
                let config = config(mode);
                let k = if mode == Mode::Distributed { 15 } else { 1 };
                let mut rng = stream(1, 0);
                let policies = (0..k).map(|_| initial_policy(&config, &mut rng)).collect();
                let mut gaps = Gaps::distributed(policies);
                let (mut met, mut again) = (0, 0);
                let mut last: Vec<Vec<usize>> = vec![vec![]; k];
                for _ in 0..n {
                    gaps.learn(&mut start.clone(), &episode, 0.01, 1.0, &mut rng);
                    for (j, last) in last.iter_mut().enumerate() {
                        let now = gaps.counts(j).visited().to_vec();
                        met += now.len();
                        again += now.iter().filter(|o| last.contains(o)).count();
                        *last = now;
                    }
                }
                let per = |v: usize| v as f64 / n as f64;
                println!(
                    "{mode:?}: {:.1} observations met per episode, {:.1} met the episode before",
                    per(met),
                    per(again)
                );
            }
        }
        "softmax" => {
            let mut rng = stream(1, 0);
            let mut policy = initial_policy(&config(Mode::Centralized), &mut rng);
            policy.randomize(1.0, &mut rng);
            let mut cache = PolicyCache::default();
            let rows = 1_000_000;
            let t = Instant::now();
            for i in 0..rows {
                cache.invalidate();
                std::hint::black_box(cache.sample(&policy, (i * 97) % 256, &mut rng));
            }
            let ns = |t: Instant| t.elapsed().as_secs_f64() * 1e9 / rows as f64;
            println!("{:.1} ns per row computed when met", ns(t));
            let t = Instant::now();
            for _ in 0..rows / 256 {
                (0..256).for_each(|o| cache.forget(o));
                cache.prepare(&policy);
            }
            println!("{:.1} ns per row computed side by side", ns(t));
        }
        other => {
            eprintln!("unknown mode `{other}`: sim, hand, learn, policy, dist-learn, dist-policy, train, dist, rows or softmax");
            std::process::exit(2);
        }
    }
}

/// The total reward of `n` episodes of `controller` from `start`, episode
/// `seed`'s turns drawn from stream `seed`.
fn simulate<C: Controller>(controller: &mut C, start: &Robot, episode: &Episode, n: u64) -> f64 {
    (0..n)
        .map(|seed| {
            let mut robot = start.clone();
            episode
                .run(&mut robot, controller, &mut stream(seed, 0), &mut ())
                .reward()
        })
        .sum()
}
