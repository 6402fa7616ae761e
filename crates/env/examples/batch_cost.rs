//! A batch stepped with random legal actions, for profilers:
//! `batch_cost [ENVS] [CALLS]` (one thread).

use srmr_env::{Batch, EnvConfig, Outputs};
use srmr_lattice::Action;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a number"))
        .collect();
    let (envs, calls) = (
        args.first().copied().unwrap_or(256),
        args.get(1).copied().unwrap_or(200),
    );
    let config = EnvConfig::default();
    let (m, k) = (config.modules(), config.observation_bits());
    let rows = envs * m;
    let mut batch = Batch::new(config, envs, 1, 1).expect("a thread");
    let (mut obs, mut mask, mut fin) = (vec![0; rows * k], vec![0; rows * 9], vec![0; rows * k]);
    let (mut reward, mut term, mut trunc, mut failed) = (
        vec![0.0; rows],
        vec![false; rows],
        vec![false; rows],
        vec![false; rows],
    );
    batch.reset(Some(1), &mut obs, &mut mask);
    let mut sampled = vec![0u8; rows];
    let start = std::time::Instant::now();
    for _ in 0..calls {
        batch.sample_actions(&mask, &mut sampled);
        let actions: Vec<Action> = sampled.iter().map(|&a| Action::ALL[a as usize]).collect();
        batch.step(
            &actions,
            Outputs {
                obs: &mut obs,
                mask: &mut mask,
                reward: &mut reward,
                terminated: &mut term,
                truncated: &mut trunc,
                failed: &mut failed,
                final_obs: &mut fin,
            },
        );
    }
    let s = start.elapsed().as_secs_f64();
    println!("{:.1} M module-steps/s", (rows * calls) as f64 / s / 1e6);
}
