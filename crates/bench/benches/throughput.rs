//! Simulation throughput in module-steps per second (one module-step is one
//! module's turn: observe, choose, try the move), and the cost of a GAPS
//! learning episode against the simulation of its policies and against the
//! random controller's episode of the same size.
//! 15 modules, 50-step episodes; and the simulation of 1,000- and
//! 10,000-module blocks, 10-step episodes (the cost per module-step should
//! stay flat as robots grow); and the 15-module block among obstacles (rough
//! ground and a step), against the flat world.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use srmr_control::{builtin, RuleSet, Uniform};
use srmr_lattice::{block_cells, stream, Controller, Episode, Robot, SimRng, Terrain};
use srmr_learn::{initial_policy, Gaps, LearnConfig, PolicyController};
use std::hint::black_box;
use std::time::{Duration, Instant};

const MODULES: usize = 15;
const EPISODES: u64 = 20;

fn episodes<C: Controller>(controller: &mut C, start: &Robot, seed: &mut u64) -> f64 {
    let episode = Episode::default();
    let mut total = 0.0;
    for _ in 0..EPISODES {
        *seed += 1;
        let mut robot = start.clone();
        let mut rng = stream(*seed, 0);
        total += episode
            .run(&mut robot, controller, &mut rng, &mut ())
            .reward();
    }
    total
}

fn simulation(c: &mut Criterion) {
    let start = Robot::block(MODULES).unwrap();
    let module_steps = EPISODES * MODULES as u64 * Episode::default().steps as u64;
    let mut group = c.benchmark_group("simulation");
    group.throughput(Throughput::Elements(module_steps));
    let mut seed = 0;
    group.bench_function(BenchmarkId::new("random", MODULES), |b| {
        b.iter(|| episodes(&mut Uniform, &start, &mut seed))
    });
    let mut hand = builtin("hand").unwrap();
    group.bench_function(BenchmarkId::new("hand", MODULES), |b| {
        b.iter(|| episodes(&mut hand, &start, &mut seed))
    });
    group.finish();
}

/// A simulation episode of the random controller from `start`. Never
/// inlined, like [`learning_episode`], so that criterion's benchmarks and
/// [`alternating`] time the same machine code.
#[inline(never)]
fn simulation_episode(start: &Robot, episode: &Episode, seed: u64) -> f64 {
    let mut robot = start.clone();
    episode
        .run(&mut robot, &mut Uniform, &mut stream(seed, 0), &mut ())
        .reward()
}

/// A simulation episode of the hand-designed gait from `start`.
#[inline(never)]
fn hand_episode(start: &Robot, episode: &Episode, hand: &mut RuleSet, seed: u64) -> f64 {
    let mut robot = start.clone();
    episode
        .run(&mut robot, hand, &mut stream(seed, 0), &mut ())
        .reward()
}

/// Large robots: blocks of 1,000 and 10,000 modules.
fn large(c: &mut Criterion) {
    let mut group = c.benchmark_group("large");
    group.sample_size(20);
    let episode = Episode {
        steps: 10,
        ..Episode::default()
    };
    let mut hand = builtin("hand").unwrap();
    for modules in [1_000, 10_000] {
        let start = Robot::block(modules).unwrap();
        group.throughput(Throughput::Elements((modules * episode.steps) as u64));
        let mut seed = 0;
        group.bench_function(BenchmarkId::new("random", modules), |b| {
            b.iter(|| {
                seed += 1;
                simulation_episode(&start, &episode, seed)
            })
        });
        group.bench_function(BenchmarkId::new("hand", modules), |b| {
            b.iter(|| {
                seed += 1;
                hand_episode(&start, &episode, &mut hand, seed)
            })
        });
    }
    group.finish();
}

/// A GAPS learning episode from `start`: sample, count, update. With alpha
/// zero the policy stays as it started, exploring like the random one, and
/// the update still computes and applies its (zero) step and the changed
/// rows' probabilities.
#[inline(never)]
fn learning_episode(gaps: &mut Gaps, start: &Robot, episode: &Episode, rng: &mut SimRng) -> f64 {
    let mut robot = start.clone();
    gaps.learn(&mut robot, episode, 0.0, 1.0, rng).robot
}

/// A simulation episode of `policies` sampled as they stand (no learning):
/// what a learning episode costs but for the learning.
#[inline(never)]
fn policy_episode(
    start: &Robot,
    episode: &Episode,
    policies: &mut PolicyController,
    seed: u64,
) -> f64 {
    let mut robot = start.clone();
    episode
        .run(&mut robot, policies, &mut stream(seed, 0), &mut ())
        .reward()
}

/// A learner early in learning: centralized (`distributed` false) or one
/// policy per module, and the same policies as a plain controller.
fn early_learner(distributed: bool, rng: &mut SimRng) -> (Gaps, PolicyController) {
    let config = LearnConfig::default().resolve().unwrap();
    let n = if distributed { MODULES } else { 1 };
    let policies: Vec<_> = (0..n).map(|_| initial_policy(&config, rng)).collect();
    (
        Gaps::distributed(policies.clone()),
        PolicyController::new(policies, false),
    )
}

/// One episode each: the random controller, and the policies of a learner
/// early in learning simulated as they stand (what a simulation episode
/// costs) against a GAPS learning episode of them, centralized and
/// distributed (one policy per module, start cells permuted).
fn learning(c: &mut Criterion) {
    let start = Robot::block(MODULES).unwrap();
    let episode = Episode::default();
    let mut group = c.benchmark_group("episode");
    group.throughput(Throughput::Elements(MODULES as u64 * episode.steps as u64));
    let mut seed = 0;
    group.bench_function(BenchmarkId::new("simulation-random", MODULES), |b| {
        b.iter(|| {
            seed += 1;
            simulation_episode(&start, &episode, seed)
        })
    });
    let mut rng = stream(1, 0);
    for (name, distributed) in [("gaps", false), ("gaps-distributed", true)] {
        let (mut gaps, mut policies) = early_learner(distributed, &mut rng);
        group.bench_function(
            BenchmarkId::new(format!("{name}-simulation"), MODULES),
            |b| {
                b.iter(|| {
                    seed += 1;
                    policy_episode(&start, &episode, &mut policies, seed)
                })
            },
        );
        group.bench_function(BenchmarkId::new(format!("{name}-learning"), MODULES), |b| {
            b.iter(|| learning_episode(&mut gaps, &start, &episode, &mut rng))
        });
    }
    group.finish();
    alternating(&start, &episode);
}

/// Criterion times the episodes one benchmark after the other, so a host
/// whose speed drifts moves their ratios. This times them alternately,
/// episode by episode, so that drift slows all alike, and prints the
/// ratios of a learning episode to the simulation of its policies and to
/// the random controller's: the median of five blocks of 2,000 rounds,
/// and their range.
fn alternating(start: &Robot, episode: &Episode) {
    let mut rng = stream(1, 0);
    for (name, distributed) in [("gaps", false), ("gaps-distributed", true)] {
        let (mut gaps, mut policies) = early_learner(distributed, &mut rng);
        let (mut over_policy, mut over_random): (Vec<f64>, Vec<f64>) = (0..5u64)
            .map(|block| {
                let mut time = [Duration::ZERO; 3];
                for seed in block * 2_000..(block + 1) * 2_000 {
                    let t = Instant::now();
                    black_box(simulation_episode(start, episode, seed));
                    time[0] += t.elapsed();
                    let t = Instant::now();
                    black_box(policy_episode(start, episode, &mut policies, seed));
                    time[1] += t.elapsed();
                    let t = Instant::now();
                    black_box(learning_episode(&mut gaps, start, episode, &mut rng));
                    time[2] += t.elapsed();
                }
                let [random, policy, learn] = time.map(|t| t.as_secs_f64());
                (learn / policy, learn / random)
            })
            .unzip();
        over_policy.sort_by(f64::total_cmp);
        over_random.sort_by(f64::total_cmp);
        println!(
            "episode/{name}-learning, alternating episode by episode (median of 5 blocks; range): \
             {:.2}x episode/{name}-simulation ({:.2}-{:.2}), \
             {:.2}x episode/simulation-random ({:.2}-{:.2})",
            over_policy[2],
            over_policy[0],
            over_policy[4],
            over_random[2],
            over_random[0],
            over_random[4]
        );
    }
}

/// The worlds with obstacles of the `obstacles` group: rough ground of
/// heights 0 to 2 from one free column East of the start block, and a step
/// 2 high at the same place.
fn obstacle_worlds() -> [(&'static str, Robot); 2] {
    let place = |terrain: Terrain| terrain.place(block_cells(MODULES)).unwrap();
    [
        (
            "rough",
            place(Terrain::Rough {
                height: 2,
                at: Some(6),
                length: 50,
                seed: 1,
            }),
        ),
        (
            "step",
            place(Terrain::Step {
                height: 2,
                at: None,
                length: 50,
            }),
        ),
    ]
}

/// The 15-module block among obstacles, in the units of the `simulation`
/// group (20 episodes a sample).
fn obstacles(c: &mut Criterion) {
    let worlds = obstacle_worlds();
    let module_steps = EPISODES * MODULES as u64 * Episode::default().steps as u64;
    let mut group = c.benchmark_group("obstacles");
    group.throughput(Throughput::Elements(module_steps));
    let mut seed = 0;
    let mut hand = builtin("hand").unwrap();
    for (name, start) in &worlds {
        group.bench_function(BenchmarkId::new(format!("random-{name}"), MODULES), |b| {
            b.iter(|| episodes(&mut Uniform, start, &mut seed))
        });
        group.bench_function(BenchmarkId::new(format!("hand-{name}"), MODULES), |b| {
            b.iter(|| episodes(&mut hand, start, &mut seed))
        });
    }
    group.finish();
    alternating_worlds(&worlds);
}

/// The cost of a world with obstacles against the flat world, each
/// controller, timed alternately episode by episode (same seed, same
/// machine code) so that drift slows both alike: the median of five blocks
/// of 2,000 pairs, and their range.
fn alternating_worlds(worlds: &[(&str, Robot)]) {
    let flat = Robot::block(MODULES).unwrap();
    let episode = Episode::default();
    let mut hand = builtin("hand").unwrap();
    for (name, start) in worlds {
        for controller in ["random", "hand"] {
            let mut run = |start: &Robot, seed: u64| {
                let t = Instant::now();
                black_box(match controller {
                    "random" => simulation_episode(start, &episode, seed),
                    _ => hand_episode(start, &episode, &mut hand, seed),
                });
                t.elapsed()
            };
            let mut ratios: Vec<f64> = (0..5u64)
                .map(|block| {
                    let (mut on_flat, mut among) = (Duration::ZERO, Duration::ZERO);
                    for seed in block * 2_000..(block + 1) * 2_000 {
                        on_flat += run(&flat, seed);
                        among += run(start, seed);
                    }
                    among.as_secs_f64() / on_flat.as_secs_f64()
                })
                .collect();
            ratios.sort_by(f64::total_cmp);
            println!(
                "{controller} among obstacles ({name}) over the flat world, alternating \
                 episode by episode: {:.2}x (median of 5 blocks; {:.2}-{:.2})",
                ratios[2], ratios[0], ratios[4]
            );
        }
    }
}

/// A long run (`docs/adapt.md` A5): windows of 50 steps on one robot that
/// is never reset, learning after each (centralized and distributed), against
/// the random controller simulating the same robot for the same steps; then
/// the ratio, timed alternately window by window.
fn long_run(c: &mut Criterion) {
    let episode = Episode::default();
    let config = LearnConfig::default().resolve().unwrap();
    let mut group = c.benchmark_group("long-run");
    group.throughput(Throughput::Elements(MODULES as u64 * episode.steps as u64));
    let mut rng = stream(2, 0);
    let mut sim_robot = Robot::block(MODULES).unwrap();
    group.bench_function(BenchmarkId::new("simulation-random", MODULES), |b| {
        b.iter(|| simulate_window(&mut sim_robot, &episode, &mut rng))
    });
    let mut gaps = Gaps::centralized(initial_policy(&config, &mut rng));
    let mut robot = Robot::block(MODULES).unwrap();
    group.bench_function(BenchmarkId::new("gaps-window", MODULES), |b| {
        b.iter(|| learning_window(&mut gaps, &mut robot, &episode, &mut rng))
    });
    let policies = (0..MODULES)
        .map(|_| initial_policy(&config, &mut rng))
        .collect();
    let mut distributed = Gaps::distributed(policies);
    let mut robot = Robot::block(MODULES).unwrap();
    group.bench_function(BenchmarkId::new("gaps-distributed-window", MODULES), |b| {
        b.iter(|| learning_window(&mut distributed, &mut robot, &episode, &mut rng))
    });
    group.finish();
    for (name, mut gaps) in [
        (
            "gaps-window",
            Gaps::centralized(initial_policy(&config, &mut rng)),
        ),
        (
            "gaps-distributed-window",
            Gaps::distributed(
                (0..MODULES)
                    .map(|_| initial_policy(&config, &mut rng))
                    .collect(),
            ),
        ),
    ] {
        let (mut sim_robot, mut robot) = (
            Robot::block(MODULES).unwrap(),
            Robot::block(MODULES).unwrap(),
        );
        let mut ratios: Vec<f64> = (0..5)
            .map(|_| {
                let (mut sim, mut learn) = (Duration::ZERO, Duration::ZERO);
                for _ in 0..2_000 {
                    let t = Instant::now();
                    black_box(simulate_window(&mut sim_robot, &episode, &mut rng));
                    sim += t.elapsed();
                    let t = Instant::now();
                    black_box(learning_window(&mut gaps, &mut robot, &episode, &mut rng));
                    learn += t.elapsed();
                }
                learn.as_secs_f64() / sim.as_secs_f64()
            })
            .collect();
        ratios.sort_by(f64::total_cmp);
        println!(
            "long-run/{name} over long-run/simulation-random, alternating \
             window by window: {:.2}x (median of 5 blocks; {:.2}-{:.2})",
            ratios[2], ratios[0], ratios[4]
        );
    }
}

#[inline(never)]
fn simulate_window(robot: &mut Robot, episode: &Episode, rng: &mut SimRng) -> f64 {
    episode.run(robot, &mut Uniform, rng, &mut ()).reward()
}

/// A long run's window: learn in place at the paper's early rates.
#[inline(never)]
fn learning_window(gaps: &mut Gaps, robot: &mut Robot, episode: &Episode, rng: &mut SimRng) -> f64 {
    gaps.learn_in_place(robot, episode, 0.01, 1.0, rng).robot
}

criterion_group!(benches, simulation, learning, large, obstacles, long_run);
criterion_main!(benches);
