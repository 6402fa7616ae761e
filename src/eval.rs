//! `srmr eval`: a policy or controller tested over many runs.

use crate::cli::EvalArgs;
use crate::controller::AnyController;
use crate::progress;
use crate::run::RunConfig;
use anyhow::{bail, Result};
use serde::Serialize;
use srmr_learn::{mean_sd, test_run, TestProtocol, TestRun, MAX_RUNS};
use std::io::Write;

#[derive(Serialize)]
struct EvalReport {
    mean_reward: f64,
    sd_reward: f64,
    stuck: usize,
    frozen: usize,
    modules: usize,
    steps: usize,
    order: String,
    seed: u64,
    runs: Vec<TestRun>,
}

pub fn run(args: &EvalArgs, out: &mut dyn Write) -> Result<()> {
    if !(1..=MAX_RUNS).contains(&args.runs) {
        bail!(
            "--runs must be from 1 to {MAX_RUNS} (srmr's limit), not {}",
            args.runs
        );
    }
    let chosen = AnyController::from_args(&args.controller)?;
    let config = RunConfig::from_args(&args.run, &chosen)?;
    let mut sampled = chosen.controller;
    let mut greedy = sampled.greedy();
    let protocol = TestProtocol {
        steps: config.episode.steps,
        runs: args.runs,
        order: config.episode.order,
    };
    let bar = progress::test_runs(protocol.runs, protocol.steps, config.robot.len());
    let runs: Vec<TestRun> = (0..protocol.runs)
        .map(|k| {
            let run = test_run(
                &mut sampled,
                &mut greedy,
                &config.robot,
                &protocol,
                config.seed,
                config.permute,
                k,
            );
            bar.inc(1);
            run
        })
        .collect();
    bar.finish_and_clear();
    let (mean_reward, sd_reward) = mean_sd(&runs);
    let report = EvalReport {
        mean_reward,
        sd_reward,
        stuck: runs.iter().filter(|r| r.stuck).count(),
        frozen: runs.iter().filter(|r| r.frozen).count(),
        modules: config.robot.len(),
        steps: protocol.steps,
        order: protocol.order.to_string(),
        seed: config.seed,
        runs,
    };
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
    } else {
        writeln!(
            out,
            "reward {:.3} ± {:.3} (sd) over {} runs; stuck {}, frozen {}  ({} modules, {} steps, order {}, seed {})",
            report.mean_reward,
            report.sd_reward,
            args.runs,
            report.stuck,
            report.frozen,
            report.modules,
            report.steps,
            report.order,
            report.seed
        )?;
    }
    Ok(())
}
