//! `srmr adapt`: a learning trial through changes, with its three arms and
//! their measures (docs/adapt.md).

use crate::cli::AdaptArgs;
use crate::progress;
use anyhow::{anyhow, Result};
use serde::Deserialize;
use srmr_lab::files::{commit_all, Output};
use srmr_lattice::{ChangeSpec, KeyError};
use srmr_learn::{AdaptPlan, AdaptSettings};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// The tables `srmr adapt` reads besides the learning config's.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Own {
    #[serde(default)]
    adapt: AdaptSettings,
    #[serde(default)]
    change: Vec<ChangeSpec>,
}

/// `FILE:LINE: message` for an error about `change[j]` (the line of the
/// `j`-th `[[change]]`), or `FILE: message`.
fn placed(name: &str, text: &str, e: &KeyError) -> anyhow::Error {
    let j = e
        .key
        .strip_prefix("change[")
        .and_then(|k| k.split(']').next())
        .and_then(|j| j.parse::<usize>().ok());
    let line = j.and_then(|j| {
        text.lines()
            .enumerate()
            .filter(|(_, l)| l.trim().starts_with("[[change]]"))
            .nth(j)
            .map(|(i, _)| i + 1)
    });
    match line {
        Some(line) => anyhow!("{name}:{line}: {e}"),
        None => anyhow!("{name}: {e}"),
    }
}

pub fn run(args: &AdaptArgs, out: &mut dyn Write) -> Result<()> {
    let overrides = crate::config::sets(&args.set)?;
    let (config, text) =
        crate::config::load_with_sections(&args.config, &overrides, &["adapt", "change"])?;
    let name = args.config.display().to_string();
    let own: Own = toml::from_str(&text).map_err(|e| crate::config::located(&name, &text, &e))?;
    let threads = crate::reproduce::threads(args.threads)?;
    let world = config.world();
    let mut plan = AdaptPlan::new(config, own.adapt.clone(), &own.change, &world, args.seed)
        .map_err(|e| placed(&name, &text, &e))?;
    if let Some(file) = &own.adapt.policy {
        if own.adapt.offline > 0 {
            anyhow::bail!("{name}: `adapt.policy` and `adapt.offline` both give the keep arm its start: give one");
        }
        let base = args.config.parent().unwrap_or(Path::new("."));
        let policies = srmr_learn::PolicyFile::read(&base.join(file))?.policies;
        plan = plan
            .with_start(policies, world.start.len())
            .map_err(|e| anyhow!("{name}: {e}"))?;
    }
    let paths = ["adapt.json", "adapt.md", "curves.svg"].map(|f| args.out.join(f));
    if args.out.exists() && !args.out.is_dir() {
        anyhow::bail!("--out {}: not a folder", args.out.display());
    }
    if args.check {
        writeln!(out, "{}", toml::to_string(&plan.config)?)?;
        for p in &plan.changes {
            writeln!(out, "change {} at {}: {:?}", p.index, p.at, p.kind)?;
        }
        return Ok(());
    }
    std::fs::create_dir_all(&args.out).map_err(|e| anyhow!("--out {}: {e}", args.out.display()))?;
    let mut outputs: Vec<Output> = paths
        .iter()
        .map(|p| Output::create(p))
        .collect::<Result<_, _>>()?;
    let bar = progress::bar(
        plan.config.episodes,
        "{bar:40} {pos}/{len} episodes (keep learning), {elapsed} (eta {eta})",
        args.quiet,
    );
    let started = Instant::now();
    let mut on_episode = |e: u64, _: f64| {
        if e % 100 == 99 {
            bar.set_position(e + 1);
        }
    };
    let run = srmr_lab::adapt::run(
        &plan,
        &own.change,
        &world,
        args.seed,
        threads,
        &mut on_episode,
    )
    .map_err(|e| placed(&name, &text, &e))?;
    bar.finish_and_clear();
    let table = run.markdown();
    let mut contents = vec![
        serde_json::to_string_pretty(&run)?,
        table.clone(),
        run.svg()?,
    ];
    for (name, svg) in run.films()? {
        outputs.push(Output::create(&args.out.join(name))?);
        contents.push(svg);
    }
    for (output, text) in outputs.iter_mut().zip(&contents) {
        output.write(text.as_bytes())?;
    }
    commit_all(outputs)?;
    write!(out, "{table}")?;
    writeln!(
        out,
        "\n{:.1} s; wrote {} and {} film strips (film-E.svg) there",
        started.elapsed().as_secs_f64(),
        paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        contents.len() - 3
    )?;
    Ok(())
}
