//! GAPS learns to move East (paper section 4.2): a small robot with the
//! paper's schedules ends far above the random controller and above where
//! its own learning curve started.
//!
//! Sized to run in about a second in a debug build: 6 modules (a 2×3 block),
//! 20-step episodes, 4,000 episodes. Checked by hand over 40 seeds in
//! release: the learned policy's test mean was 2.5–4.0 cells, against 0.2
//! for the random controller and about 0 over the first 100 episodes, so
//! the margin of 1.5 cells below holds for every seed tried, not only this one.

use srmr_control::Uniform;
use srmr_learn::{mean_sd, test_policies, test_runs, train, LearnConfig, TestProtocol};

#[test]
fn gaps_beats_random_and_its_own_start() {
    let config = LearnConfig {
        modules: 6,
        episodes: 4_000,
        steps: 20,
        test: TestProtocol {
            steps: 20,
            runs: 20,
            ..TestProtocol::default()
        },
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let world = config.world();

    let trained = train(&config, &world, 2008, |_| {});
    let (learned, _) = mean_sd(&test_policies(&trained.policies, &world, &config.test, 1));
    let (random, _) = mean_sd(&test_runs(
        &mut Uniform,
        &mut Uniform,
        &world,
        &config.test,
        1,
        false,
    ));
    let first: f64 = trained.curve[..100].iter().map(|p| p.reward).sum::<f64>() / 100.0;
    let last: f64 = trained.curve[trained.curve.len() - 100..]
        .iter()
        .map(|p| p.reward)
        .sum::<f64>()
        / 100.0;

    let margin = 1.5;
    assert!(
        learned > random + margin,
        "learned {learned:.2} vs random {random:.2}"
    );
    assert!(
        learned > first + margin,
        "learned {learned:.2} vs first 100 episodes {first:.2}"
    );
    // The curve itself rises: learning, not a lucky test.
    assert!(
        last > first + margin,
        "last 100 episodes {last:.2} vs first 100 {first:.2}"
    );
}
