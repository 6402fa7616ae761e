//! Quick look: `cargo run --release -p srmr-learn --example quick -- [learner] [modules] [episodes] [seeds]`.
use srmr_learn::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let learner: Learner =
        serde_json::from_str(&format!("\"{}\"", a.get(1).map_or("gaps", |s| s))).unwrap();
    let modules = a.get(2).map_or(15, |s| s.parse().unwrap());
    let episodes = a.get(3).map_or(10_000, |s| s.parse().unwrap());
    let seeds: u64 = a.get(4).map_or(3, |s| s.parse().unwrap());
    let config = LearnConfig {
        learner,
        modules,
        episodes,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let world = config.world();
    for seed in 0..seeds {
        let t = std::time::Instant::now();
        let trained = train(&config, &world, seed, |_| {});
        let secs = t.elapsed().as_secs_f64();
        let last: f64 = trained
            .curve
            .iter()
            .rev()
            .take(100)
            .map(|p| p.reward)
            .sum::<f64>()
            / 100.0;
        let runs = test_policies(&trained.policies, &world, &config.test, 1000 + seed);
        let (m, sd) = mean_sd(&runs);
        let stuck = runs.iter().filter(|r| r.stuck).count();
        println!(
            "seed {seed}: {secs:.2}s  last-100 {last:.2}  test {m:.2} ± {sd:.2}  stuck {stuck}/10"
        );
    }
}
