//! `srmr train`: one learning trial, written as a policy file and a curve.

use crate::cli::TrainArgs;
use crate::progress;
use anyhow::{anyhow, Result};
use srmr_lab::files::{check_distinct, commit_all, Output};
use srmr_learn::{train, CurvePoint, PolicyFile};
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

pub fn run(args: &TrainArgs, out: &mut dyn Write) -> Result<()> {
    let mut overrides = crate::config::sets(&args.set)?;
    let flags = [
        ("learner", args.learner.as_ref().map(|v| format!("{v:?}"))),
        ("mode", args.mode.as_ref().map(|v| format!("{v:?}"))),
        ("modules", args.modules.map(|v| v.to_string())),
        ("episodes", args.episodes.map(|v| v.to_string())),
        ("steps", args.steps.map(|v| v.to_string())),
        ("dimensions", args.dimensions.map(|v| v.to_string())),
    ];
    overrides.extend(
        flags
            .into_iter()
            .filter_map(|(k, v)| Some((k.to_string(), v?))),
    );
    let mut config = crate::config::load(args.config.as_deref(), &overrides)?;
    let cubes = match &args.world.world {
        Some(spec) => crate::world::cube_shape(spec)?,
        None => None,
    };
    if let Some(shape) = &cubes {
        // A 3D shape file makes the trial 3D.
        if args.dimensions == Some(2) {
            anyhow::bail!(
                "--dimensions 2: {} is a 3D world",
                args.world.world.as_deref().unwrap_or_default()
            );
        }
        config.cubes = Some(srmr_learn::CubeWorld::of_shape(shape));
        config.dimensions = 3;
        if args.modules.is_none() {
            config.modules = shape.robot().len();
        }
    } else if let Some(spec) = &args.world.world {
        config.world = crate::world::terrain(spec)?;
    }
    if let Some(spec) = &args.world.task {
        config.task = crate::world::task(spec)?;
    }
    if args.world.world.is_some() || args.world.task.is_some() {
        if let Some(start) = config.world.start() {
            if args.modules.is_none() {
                config.modules = start.len();
            }
        }
        config = config.resolve().map_err(|e| anyhow!("{e}"))?;
    }
    let curve_path = args
        .curve
        .clone()
        .unwrap_or_else(|| curve_path_for(&args.out));
    check_distinct(&[("--out", &args.out), ("--curve", &curve_path)])?;
    let (mut policy_out, mut curve_out) =
        (Output::create(&args.out)?, Output::create(&curve_path)?);
    if args.check {
        write!(out, "{}", toml::to_string(&config)?)?;
        return Ok(());
    }
    if config.dimensions == 3 {
        return train_cubes(args, &config, policy_out, curve_out, &curve_path, out);
    }
    let world = config.world();

    let bar = progress::bar(
        config.total_episodes(),
        "{bar:40} {pos}/{len} episodes, {elapsed} (eta {eta})  {msg}",
        args.quiet,
    );
    let started = Instant::now();
    let mut window = std::collections::VecDeque::with_capacity(100);
    let trained = train(&config, &world, args.seed, |p: &CurvePoint| {
        if window.len() == 100 {
            window.pop_front();
        }
        window.push_back(p.reward);
        if p.episode % 100 == 99 {
            bar.set_position(p.episode + 1);
            bar.set_message(format!(
                "mean reward (last 100) {:.2}",
                window.iter().sum::<f64>() / window.len() as f64
            ));
        }
    });
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();

    let file = PolicyFile::new(config.clone(), args.seed, trained.policies);
    policy_out.write(file.to_json().as_bytes())?;
    curve_out.write(curve_csv(&trained.curve).as_bytes())?;
    commit_all(vec![policy_out, curve_out])?;
    let rewards: Vec<f64> = trained.curve.iter().map(|p| p.reward).collect();
    summary(out, args, &config, "modules", secs, &rewards, &curve_path)
}

/// What a trial did, and the files it wrote.
fn summary(
    out: &mut dyn Write,
    args: &TrainArgs,
    config: &srmr_learn::LearnConfig,
    what: &str,
    secs: f64,
    rewards: &[f64],
    curve_path: &std::path::Path,
) -> Result<()> {
    let last: Vec<f64> = rewards.iter().rev().take(100).copied().collect();
    writeln!(
        out,
        "trained {} on {} {what}, {} episodes in {:.1} s (seed {}); mean reward of the last {} episodes {:.2}",
        serde_json::to_value(config.learner)?.as_str().unwrap_or("?"),
        config.modules,
        config.total_episodes(),
        secs,
        args.seed,
        last.len(),
        last.iter().sum::<f64>() / last.len().max(1) as f64
    )?;
    writeln!(
        out,
        "wrote {} and {}",
        args.out.display(),
        curve_path.display()
    )?;
    Ok(())
}

/// A 3D trial (`dimensions = 3`, docs/cubes.md): the cube policy file and
/// the curve.
fn train_cubes(
    args: &TrainArgs,
    config: &srmr_learn::LearnConfig,
    mut policy_out: Output,
    mut curve_out: Output,
    curve_path: &std::path::Path,
    out: &mut dyn Write,
) -> Result<()> {
    let started = Instant::now();
    let trained = srmr_learn::train_cubes(config, args.seed);
    let secs = started.elapsed().as_secs_f64();
    let file = srmr_learn::CubePolicyFile::new(config.clone(), args.seed, &trained.policies);
    policy_out.write(file.to_json().as_bytes())?;
    let (alpha, beta) = (config.alpha(), config.beta());
    let points: Vec<CurvePoint> = trained
        .curve
        .iter()
        .enumerate()
        .map(|(e, &reward)| CurvePoint {
            episode: e as u64,
            reward,
            alpha: alpha.at(e as u64),
            beta: beta.at(e as u64),
            modules: config.modules,
        })
        .collect();
    curve_out.write(curve_csv(&points).as_bytes())?;
    commit_all(vec![policy_out, curve_out])?;
    summary(
        out,
        args,
        config,
        "cubes (3D)",
        secs,
        &trained.curve,
        curve_path,
    )
}

fn curve_path_for(out: &std::path::Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map_or("policy".into(), |s| s.to_string_lossy().into_owned());
    out.with_file_name(format!("{stem}.curve.csv"))
}

fn curve_csv(curve: &[CurvePoint]) -> String {
    let mut out = String::from("episode,reward,alpha,beta,modules\n");
    for p in curve {
        let _ = writeln!(
            out,
            "{},{},{},{},{}",
            p.episode, p.reward, p.alpha, p.beta, p.modules
        );
    }
    out
}
