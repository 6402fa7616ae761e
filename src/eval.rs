//! `srmr eval`: a policy or controller tested over many runs.

use crate::cli::EvalArgs;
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
    /// The task's success measure, mean over the runs (goal: the fraction
    /// of runs that reached it; shape: the mean fraction of the target
    /// formed); absent for locomotion.
    #[serde(skip_serializing_if = "Option::is_none")]
    success: Option<f64>,
    /// For a goal: the mean first step at which it was reached, over the
    /// runs that reached it.
    #[serde(skip_serializing_if = "Option::is_none")]
    reached_step: Option<f64>,
    modules: usize,
    obstacles: usize,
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
    if let Some(file) = args
        .controller
        .policy
        .as_deref()
        .and_then(crate::controller::cube_policy)
    {
        return eval_cubes(args, &file?, out);
    }
    let chosen = crate::controller::Chosen::from_args(&args.controller)?;
    let config = RunConfig::from_args(&args.run, &chosen)?;
    let mut sampled = chosen.controller;
    let mut greedy = sampled.greedy();
    let protocol = TestProtocol {
        steps: config.episode.steps,
        runs: args.runs,
        order: config.episode.order,
    };
    let bar = progress::test_runs(protocol.runs, protocol.steps, config.world.start.len());
    let runs: Vec<TestRun> = (0..protocol.runs)
        .map(|k| {
            let run = test_run(
                &mut sampled,
                &mut greedy,
                &config.world,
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
    let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let report = EvalReport {
        mean_reward,
        sd_reward,
        stuck: runs.iter().filter(|r| r.stuck).count(),
        frozen: runs.iter().filter(|r| r.frozen).count(),
        success: mean(runs.iter().filter_map(|r| r.success).collect()),
        reached_step: mean(
            runs.iter()
                .filter_map(|r| r.reached.map(|s| s as f64))
                .collect(),
        ),
        modules: config.world.start.len(),
        obstacles: config.world.start.obstacles().len(),
        steps: protocol.steps,
        order: protocol.order.to_string(),
        seed: config.seed,
        runs,
    };
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
    } else {
        let success = match (report.success, report.reached_step) {
            (Some(s), Some(t)) => format!("; success {s:.2} (reached at step {t:.1} on average)"),
            (Some(s), None) => format!("; success {s:.2}"),
            _ => String::new(),
        };
        writeln!(
            out,
            "reward {:.3} ± {:.3} (sd) over {} runs; stuck {}, frozen {}{success}  ({} modules, {} steps, order {}, seed {})",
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

#[derive(Serialize)]
struct CubeEval {
    mean_reward: f64,
    sd_reward: f64,
    modules: usize,
    steps: usize,
    seed: u64,
    rewards: Vec<f64>,
}

/// `srmr eval --policy CUBES.json`: test runs of a 3D policy on its start
/// robot, a block (`--modules`) or a 3D shape file (`--world`); `--steps`,
/// `--seed`, `--runs`.
fn eval_cubes(
    args: &EvalArgs,
    file: &srmr_learn::CubePolicyFile,
    out: &mut dyn Write,
) -> Result<()> {
    let r = &args.run;
    let (start, task) = crate::cubes::start(r, file)?;
    let modules = start.len();
    let steps = r.steps.unwrap_or(file.config.test.steps);
    if steps > srmr_lattice::limits::MAX_STEPS {
        bail!(
            "--steps must be at most {}",
            srmr_lattice::limits::MAX_STEPS
        );
    }
    let rewards = srmr_learn::test_cubes(&file.policies(), &start, &task, steps, args.runs, r.seed);
    let (mean, sd) = (srmr_learn::mean(&rewards), srmr_learn::sd(&rewards));
    if args.json {
        let report = CubeEval {
            mean_reward: mean,
            sd_reward: sd,
            modules,
            steps,
            seed: r.seed,
            rewards,
        };
        serde_json::to_writer(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "reward {mean:.3} ± {sd:.3} (sd) over {} runs  ({modules} cubes, {steps} steps, seed {})",
            args.runs, r.seed
        )?;
    }
    Ok(())
}
