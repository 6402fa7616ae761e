//! What a module-step costs, for `docs/performance.md` and profilers
//! (`perf record`, `valgrind --tool=callgrind`):
//!
//! ```text
//! cargo run --release --example module_step -- KIND MODULES [MODULE_STEPS]
//!   KIND  random | hand | gaps | gaps-distributed | cubes-random
//! ```
//!
//! Episodes of the block of MODULES modules, 50 steps each (10 from 1,000
//! modules on), until MODULE_STEPS module-steps (default 20,000,000) are
//! done; prints nanoseconds per module-step. The learners learn as after
//! the paper's schedules' ramp: beta 3, alpha 0.001.

use srmr_control::{builtin, Uniform};
use srmr_lattice::{stream, Episode, Robot};
use srmr_learn::{initial_policy, Gaps, LearnConfig, Mode};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = || -> ! {
        eprintln!("usage: module_step random|hand|gaps|gaps-distributed|cubes-random MODULES [MODULE_STEPS]");
        std::process::exit(2)
    };
    let kind = args.get(1).map_or_else(|| usage(), String::as_str);
    let modules: usize = args
        .get(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or_else(|| usage());
    let work: u64 = args
        .get(3)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20_000_000);
    let steps = if modules >= 1_000 { 10 } else { 50 };
    let episode = Episode {
        steps,
        ..Episode::default()
    };
    let episodes = (work / (modules * steps) as u64).max(1);
    let start = Robot::block(modules).expect("a block");
    let config = |mode| {
        LearnConfig {
            modules,
            mode,
            ..LearnConfig::default()
        }
        .resolve()
        .expect("a config")
    };
    let mut rng = stream(1, 0);
    let timer = Instant::now();
    let mut total = 0.0;
    match kind {
        "random" | "hand" => {
            let mut hand = builtin("hand").expect("shipped");
            for seed in 0..episodes {
                let mut robot = start.clone();
                let mut rng = stream(seed, 0);
                total += match kind {
                    "random" => episode.run(&mut robot, &mut Uniform, &mut rng, &mut ()),
                    _ => episode.run(&mut robot, &mut hand, &mut rng, &mut ()),
                }
                .reward();
            }
        }
        "gaps" | "gaps-distributed" => {
            let mode = match kind {
                "gaps" => Mode::Centralized,
                _ => Mode::Distributed,
            };
            let n = if mode == Mode::Distributed {
                modules
            } else {
                1
            };
            let c = config(mode);
            let policies = (0..n).map(|_| initial_policy(&c, &mut rng)).collect();
            let mut gaps = Gaps::distributed(policies);
            for _ in 0..episodes {
                let mut robot = start.clone();
                total += gaps.learn(&mut robot, &episode, 0.001, 3.0, &mut rng).robot;
            }
        }
        "cubes-random" => {
            let start = srmr_cubes::Robot::block(modules).expect("a block");
            let episode = srmr_cubes::Episode {
                steps,
                ..srmr_cubes::Episode::default()
            };
            for seed in 0..episodes {
                let mut robot = start.clone();
                total += episode
                    .run(
                        &mut robot,
                        &mut srmr_cubes::Uniform,
                        &mut stream(seed, 0),
                        &mut (),
                    )
                    .reward();
            }
        }
        _ => usage(),
    }
    let ns = timer.elapsed().as_secs_f64() * 1e9 / (episodes * (modules * steps) as u64) as f64;
    println!(
        "{kind} {modules}: {ns:.2} ns per module-step ({:.1} M/s; {episodes} episodes of {steps} steps, mean reward {:.3})",
        1e3 / ns,
        total / episodes as f64
    );
}
