//! Throughput of the cube model: the random controller on the start blocks
//! of 8, 27 and 64 modules, 50-step episodes (`cargo bench -p srmr-bench --bench cubes`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use srmr_cubes::{Episode, Robot, Uniform};
use srmr_lattice::stream;
use std::hint::black_box;

fn random(c: &mut Criterion) {
    let episode = Episode::default();
    let mut group = c.benchmark_group("cubes");
    for n in [8, 27, 64] {
        let start = Robot::block(n).unwrap();
        group.throughput(Throughput::Elements((n * episode.steps) as u64));
        let mut seed = 0;
        group.bench_function(BenchmarkId::new("random", n), |b| {
            b.iter(|| {
                seed += 1;
                let mut robot = start.clone();
                black_box(
                    episode
                        .run(&mut robot, &mut Uniform, &mut stream(seed, 0), &mut ())
                        .reward(),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, random);
criterion_main!(benches);
