//! Simulation throughput in module-steps per second (one module-step is one
//! module's turn: observe, choose, try the move), and the cost of a GAPS
//! learning episode against a simulation episode of the same size.
//! 15 modules, 50-step episodes.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use srmr_control::{builtin, Uniform};
use srmr_lattice::{stream, Controller, Episode, Robot};
use srmr_learn::{initial_policy, Gaps, LearnConfig};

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

/// One episode each: the random controller (what a simulation episode
/// costs) against a GAPS learning episode (sample, count, update) of a
/// policy early in learning, when it still explores like the random one,
/// centralized and distributed (one policy per module, start cells permuted).
fn learning(c: &mut Criterion) {
    let start = Robot::block(MODULES).unwrap();
    let episode = Episode::default();
    let mut group = c.benchmark_group("episode");
    group.throughput(Throughput::Elements(MODULES as u64 * episode.steps as u64));
    let mut seed = 0;
    group.bench_function(BenchmarkId::new("simulation-random", MODULES), |b| {
        b.iter(|| {
            seed += 1;
            let mut robot = start.clone();
            episode
                .run(&mut robot, &mut Uniform, &mut stream(seed, 0), &mut ())
                .reward()
        })
    });
    let config = LearnConfig::default().resolve().unwrap();
    let mut rng = stream(1, 0);
    let mut gaps = Gaps::centralized(initial_policy(&config, &mut rng));
    group.bench_function(BenchmarkId::new("gaps-learning", MODULES), |b| {
        b.iter(|| {
            let mut robot = start.clone();
            gaps.learn(&mut robot, &episode, 0.0, 1.0, &mut rng)
                .reward()
        })
    });
    let policies = (0..MODULES)
        .map(|_| initial_policy(&config, &mut rng))
        .collect();
    let mut distributed = Gaps::distributed(policies);
    group.bench_function(
        BenchmarkId::new("gaps-distributed-learning", MODULES),
        |b| {
            b.iter(|| {
                let mut robot = start.clone();
                distributed
                    .learn(&mut robot, &episode, 0.0, 1.0, &mut rng)
                    .reward()
            })
        },
    );
    group.finish();
}

criterion_group!(benches, simulation, learning);
criterion_main!(benches);
