//! Learning curves from synthetic trials, drawn the paper's way: three
//! learners, 10 trials each of 10,000 episodes, rewards stored as means of
//! blocks of 10 episodes, each trial smoothed with a 100-episode window,
//! mean over trials as the line (a point every 50 episodes) and standard
//! error bars every 1,000 episodes.
//!
//! `cargo run -p srmr-draw --example curves -- [OUT_DIR]` (default `/tmp`)
//! writes `curves-rising.svg`, `curves-rising.png`, and a second figure
//! whose curves fall, `curves-falling.svg` / `.png`, to see the legend move.

use rand::RngExt;
use srmr_draw::{learning_curves_png, learning_curves_svg, CurveFigure, Series, Style};
use srmr_learn::{block_means, smoothed_mean_curve};
use std::path::PathBuf;

const EPISODES: usize = 10_000;
const TRIALS: u64 = 10;
const BLOCK: usize = 10;

/// One trial's per-episode rewards: `shape(episode fraction)` plus a
/// per-trial offset and per-episode noise (roughly normal, sd `noise`).
fn trial(seed: u64, k: u64, noise: f64, shape: impl Fn(f64) -> f64) -> Vec<f64> {
    let mut rng = srmr_lattice::stream(seed, k);
    let offset = 0.3 * (rng.random::<f64>() - 0.5);
    (0..EPISODES)
        .map(|e| {
            // Sum of 4 uniforms: close enough to normal for a picture.
            let n: f64 = (0..4).map(|_| rng.random::<f64>() - 0.5).sum::<f64>() * 3f64.sqrt();
            shape(e as f64 / EPISODES as f64) * (1.0 + offset) + noise * n
        })
        .collect()
}

/// The series of one learner: the line every block, the bars every 1,000.
fn series(name: &str, seed: u64, noise: f64, shape: impl Fn(f64) -> f64 + Copy) -> Series {
    let trials: Vec<Vec<f64>> = (0..TRIALS)
        .map(|k| block_means(&trial(seed, k, noise, shape), BLOCK))
        .collect();
    let line = smoothed_mean_curve(&trials, BLOCK, 100, 50);
    let bars = smoothed_mean_curve(&trials, BLOCK, 100, 1000);
    Series {
        name: name.into(),
        points: line.iter().map(|p| (p.episode as f64, p.mean)).collect(),
        error_bars: bars
            .iter()
            .map(|p| (p.episode as f64, p.mean, p.se))
            .collect(),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "/tmp".into()));
    let style = Style::default();
    let rising = CurveFigure {
        title: "15 modules, synthetic".into(),
        x_label: "episode".into(),
        y_label: "reward (mean displacement, cells)".into(),
        series: vec![
            series("GAPS, extended observation", 1, 1.5, |f| 5.0 * f.sqrt()),
            series("GAPS, Moore neighbourhood", 2, 1.5, |f| 3.6 * f.sqrt()),
            series("hand-designed policy", 3, 1.0, |_| 4.4),
            series("Sarsa", 4, 1.5, |f| 1.6 * f.powf(0.7)),
        ],
        marks: vec![(1_500.0, "ramp ends".into())],
    };
    let falling = CurveFigure {
        title: "20 modules, synthetic (falling)".into(),
        series: vec![
            series("learner A", 5, 1.5, |f| 5.0 - 3.0 * f.sqrt()),
            series("learner B", 6, 1.5, |f| 4.0 - 3.5 * f.sqrt()),
            series("learner C", 7, 1.5, |f| 3.0 - 0.5 * f),
        ],
        ..rising.clone()
    };
    for (name, fig) in [("curves-rising", &rising), ("curves-falling", &falling)] {
        std::fs::write(
            dir.join(format!("{name}.svg")),
            learning_curves_svg(fig, &style)?,
        )?;
        learning_curves_png(fig, &style, &dir.join(format!("{name}.png")))?;
    }
    println!(
        "wrote curves-rising.svg/.png and curves-falling.svg/.png in {}",
        dir.display()
    );
    Ok(())
}
