//! `srmr sweep`: a sensitivity sweep of one config, written as a
//! one-experiment catalogue (`DIR/sweep.toml`, a `[[sweep]]` over the
//! config as its only condition) and run through `reproduce`'s trial store.

use crate::cli::SweepArgs;
use crate::config;
use crate::reproduce::{absolute, parse_shard, path_text, threads, Batch};
use anyhow::{anyhow, bail, Result};
use srmr_lab::catalogue::MAX_TRIALS;
use srmr_lab::paper::PaperResults;
use srmr_lab::{plan, Experiment, Scale};
use srmr_lattice::limits::MAX_TEXT_BYTES;
use srmr_lattice::InputError;
use std::io::Write;
use std::path::Path;
use toml::{Table, Value};

/// The one-experiment catalogue of a sweep directory, if it is one.
pub fn read(dir: &Path) -> Result<Option<Experiment>> {
    let path = dir.join("sweep.toml");
    if !path.is_file() {
        return Ok(None);
    }
    let text = InputError::read(&path, MAX_TEXT_BYTES)?;
    Ok(Some(Experiment::parse(
        &text,
        &path.display().to_string(),
        Scale::Paper,
    )?))
}

/// `KEY=V1,V2,...`: the values as a TOML array, or else as bare words.
fn axis(grid: &str) -> Result<(String, Vec<Value>)> {
    let (key, list) = grid
        .split_once('=')
        .ok_or_else(|| anyhow!("--grid {grid}: expected KEY=V1,V2,..."))?;
    let key = key.trim();
    if key.is_empty() {
        bail!("--grid {grid}: no key before `=`");
    }
    let values = match toml::from_str::<Table>(&format!("v = [{list}]"))
        .ok()
        .and_then(|mut t| t.remove("v"))
    {
        Some(Value::Array(a)) => a,
        _ => list
            .split(',')
            .map(|w| Value::String(w.trim().to_string()))
            .collect(),
    };
    if values.is_empty() || list.trim().is_empty() {
        bail!("--grid {key}: no values (expected {key}=V1,V2,...)");
    }
    Ok((key.to_string(), values))
}

pub fn run(args: &SweepArgs, out: &mut dyn Write) -> Result<()> {
    let base = config::load(args.config.as_deref(), &[])?;
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let threads = threads(args.threads)?;
    let slurm = args.slurm.options(&args.out)?;
    let dry_run = slurm.as_ref().is_some_and(|o| o.dry_run);
    if !(1..=MAX_TRIALS).contains(&args.trials) {
        bail!(
            "--trials must be from 1 to {MAX_TRIALS}, not {}",
            args.trials
        );
    }
    let mut grid = Vec::new();
    for g in &args.grid {
        let (key, values) = axis(g)?;
        for v in &values {
            base.with(&key, v).map_err(|e| {
                anyhow!(
                    "--grid {key}: value {}: {}",
                    srmr_lab::sensitivity::value_text(v),
                    e.problem
                )
            })?;
        }
        let mut a = Table::new();
        a.insert("key".into(), Value::String(key));
        a.insert("values".into(), Value::Array(values));
        grid.push(Value::Table(a));
    }
    let mut condition = Table::new();
    condition.insert("name".into(), Value::String("config".into()));
    condition.insert("trials".into(), Value::Integer(args.trials as i64));
    let mut test = Table::new();
    test.insert("name".into(), Value::String("as configured".into()));
    test.insert("config".into(), Value::Boolean(true));
    let mut sweep = Table::new();
    sweep.insert("grid".into(), Value::Array(grid));
    sweep.insert("trials".into(), Value::Integer(args.trials as i64));
    let source = args
        .config
        .as_ref()
        .map_or("the default config".to_string(), |p| {
            p.display().to_string()
        });
    let mut doc = Table::new();
    doc.insert("id".into(), Value::String("sweep".into()));
    doc.insert("title".into(), Value::String(format!("sweep of {source}")));
    doc.insert(
        "paper".into(),
        Value::String(format!("srmr sweep {}", args.grid.join(" "))),
    );
    doc.insert("curves".into(), Value::Boolean(true));
    doc.insert("base".into(), Value::Table(Table::try_from(&base)?));
    doc.insert(
        "conditions".into(),
        Value::Array(vec![Value::Table(condition)]),
    );
    doc.insert("tests".into(), Value::Array(vec![Value::Table(test)]));
    doc.insert("sweep".into(), Value::Array(vec![Value::Table(sweep)]));
    let text = toml::to_string(&doc)?;
    let path = args.out.join("sweep.toml");
    let experiment = Experiment::parse(&text, &path.display().to_string(), Scale::Paper)?;
    let experiments = [experiment];
    let jobs = plan(&experiments, true);
    if !dry_run {
        std::fs::create_dir_all(&args.out).map_err(|e| {
            anyhow!(
                "{}: cannot create the results directory: {e}",
                args.out.display()
            )
        })?;
    }
    // A directory of another sweep (or of `reproduce`) is refused before anything is written.
    if path.is_file() {
        let old = InputError::read(&path, MAX_TEXT_BYTES)?;
        if old != text {
            bail!(
                "{}: made by another sweep (another config or grid) with another definition; use another --out",
                path.display()
            );
        }
    } else if args.out.join("manifest.json").is_file() {
        bail!(
            "{}: a results directory of `srmr reproduce`, not of this sweep; use another --out",
            args.out.display()
        );
    }
    if !dry_run {
        srmr_lab::store::open(&args.out, Scale::Paper, &experiments)?;
        srmr_lab::files::write_atomic(&path, text.as_bytes())?;
    }
    let batch = Batch {
        command: "sweep",
        dir: &args.out,
        scale: Scale::Paper,
        experiments: &experiments,
        jobs,
        shard,
        threads,
        quiet: args.quiet,
        report: !args.no_report,
    };
    let Some(options) = slurm else {
        return batch.run(out, &PaperResults::none(), &[]);
    };
    let mut task = vec!["sweep".to_string()];
    if let Some(config) = &args.config {
        task.push(path_text(&absolute(config)?)?);
    }
    for g in &args.grid {
        task.extend(["--grid".into(), g.clone()]);
    }
    task.extend(["--trials".into(), args.trials.to_string()]);
    batch.submit(&options, task, Vec::new(), out)
}
