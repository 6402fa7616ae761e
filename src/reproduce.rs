//! `srmr reproduce` and `srmr report`: the paper's experiments, resumable
//! and shardable, and the report built from the trials on disk.

use crate::cli::{ReportArgs, ReproduceArgs};
use crate::limits::MAX_THREADS;
use crate::progress;
use crate::slurm;
use anyhow::{anyhow, bail, Context, Result};
use srmr_lab::paper::PaperResults;
use srmr_lab::shards::{self, Claim, PlanFile};
use srmr_lab::{
    pilot_jobs, plan, read_catalogue, report, run as run_jobs, store, tuning, Experiment, Job,
    ReportSummary, Scale, Tuning,
};
use srmr_lattice::limits::MAX_TEXT_BYTES;
use srmr_lattice::InputError;
use std::io::Write;
use std::path::{Path, PathBuf};

fn paper_results(catalogue: &Path) -> Result<PaperResults> {
    let path = catalogue.join("paper-results.toml");
    let text = InputError::read(&path, MAX_TEXT_BYTES)?;
    PaperResults::parse(&text).map_err(|e| anyhow!("{}: {e}", path.display()))
}

fn select(all: Vec<Experiment>, ids: &[String]) -> Result<Vec<Experiment>> {
    if ids.is_empty() {
        return Ok(all);
    }
    for id in ids {
        if !all.iter().any(|e| &e.id == id) {
            let known: Vec<&str> = all.iter().map(|e| e.id.as_str()).collect();
            bail!(
                "unknown experiment `{id}` (the catalogue has {})",
                known.join(", ")
            );
        }
    }
    Ok(all.into_iter().filter(|e| ids.contains(&e.id)).collect())
}

pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || anyhow!("--shard {s}: expected I/N with 0 <= I < N");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// `--threads` checked, or the number of cores.
pub fn threads(n: Option<usize>) -> Result<usize> {
    match n {
        Some(n) if !(1..=MAX_THREADS).contains(&n) => {
            bail!("--threads must be from 1 to {MAX_THREADS}, not {n}")
        }
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

pub fn run(args: &ReproduceArgs, out: &mut dyn Write) -> Result<()> {
    let scale: Scale = args
        .scale
        .parse()
        .map_err(|e: String| anyhow!("--scale: {e}"))?;
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let threads = threads(args.threads)?;
    let experiments = select(read_catalogue(&args.catalogue, scale)?, &args.ids)?;
    let tunings = tuning::read(&args.catalogue.join("tuning.toml"), scale)?;
    let paper = paper_results(&args.catalogue)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(scale.to_string()));
    let slurm = args.slurm.options(&dir)?;
    if dir.join("sweep.toml").is_file() {
        bail!(
            "{}: a results directory of `srmr sweep`, not of `srmr reproduce`; use another --out",
            dir.display()
        );
    }
    let mut jobs = plan(&experiments, args.sweeps);
    if args.pilot {
        jobs.extend(pilot_jobs(&tunings));
    }
    let batch = Batch {
        command: "reproduce",
        dir: &dir,
        scale,
        experiments: &experiments,
        jobs,
        shard,
        threads,
        quiet: args.quiet,
        report: !args.no_report,
    };
    let Some(options) = slurm else {
        return batch.run(out, &paper, &tunings);
    };
    let catalogue = path_text(&absolute(&args.catalogue)?)?;
    let mut task = vec!["reproduce".to_string()];
    task.extend(args.ids.iter().cloned());
    task.extend([
        "--scale".into(),
        scale.to_string(),
        "--catalogue".into(),
        catalogue.clone(),
    ]);
    task.extend(
        [(args.pilot, "--pilot"), (args.sweeps, "--sweeps")]
            .into_iter()
            .filter(|(on, _)| *on)
            .map(|(_, f)| f.to_string()),
    );
    batch.submit(&options, task, vec!["--catalogue".into(), catalogue], out)
}

/// A path made absolute (not resolving links), for scripts run elsewhere.
pub fn absolute(path: &Path) -> Result<PathBuf> {
    std::path::absolute(path)
        .with_context(|| format!("{}: cannot make it absolute", path.display()))
}

/// A path as text, for a script.
pub fn path_text(path: &Path) -> Result<String> {
    path.to_str().map(str::to_string).ok_or_else(|| {
        anyhow!(
            "{}: not valid UTF-8, cannot go into a script",
            path.display()
        )
    })
}

/// This srmr's executable, for the tasks to run.
pub fn program() -> Result<String> {
    path_text(&std::env::current_exe().context("cannot find srmr's own executable")?)
}

/// Trials to run into a results directory, and the report to write after.
pub struct Batch<'a> {
    /// The command planning them (`reproduce` or `sweep`), for the plan file.
    pub command: &'static str,
    pub dir: &'a Path,
    pub scale: Scale,
    pub experiments: &'a [Experiment],
    pub jobs: Vec<Job>,
    pub shard: Option<(usize, usize)>,
    pub threads: usize,
    pub quiet: bool,
    /// Write the report after (not when a report job will).
    pub report: bool,
}

impl Batch<'_> {
    /// Opens the directory (refusing one made by another definition) and
    /// writes the plan, or with `dry_run` only checks that it could.
    fn open(&self, dry_run: bool) -> Result<PlanFile> {
        let plan = PlanFile::of(self.command, &self.jobs);
        if dry_run {
            store::check(self.dir, self.scale, self.experiments)?;
            return Ok(plan);
        }
        std::fs::create_dir_all(self.dir).with_context(|| {
            format!(
                "{}: cannot create the results directory",
                self.dir.display()
            )
        })?;
        store::open(self.dir, self.scale, self.experiments)?;
        plan.write(self.dir)?;
        Ok(plan)
    }

    /// Submits the trials to Slurm (`--slurm`) instead of running them:
    /// tasks run `srmr COMMAND...` (`task`, the command and its own
    /// arguments) on their shard into this directory, then `srmr report
    /// DIR REPORT...`.
    pub fn submit(
        self,
        options: &slurm::Options,
        task: Vec<String>,
        report: Vec<String>,
        out: &mut dyn Write,
    ) -> Result<()> {
        let plan = self.open(options.dry_run)?;
        let dir = absolute(self.dir)?;
        let (program, dir_text) = (program()?, path_text(&dir)?);
        let mut task: Vec<String> = std::iter::once(program.clone()).chain(task).collect();
        task.extend(["--out", &dir_text, "--quiet", "--no-report"].map(String::from));
        let mut report_command = vec![program, "report".into(), dir_text];
        report_command.extend(report);
        let name = format!("srmr-{}", self.command);
        let submission = slurm::Submission {
            dir: &dir,
            name: &name,
            task,
            report: report_command,
            plan: &plan,
        };
        slurm::submit(submission, options, out)
    }

    /// Opens the directory, runs this shard's trials not yet there (marking
    /// the shard as running meanwhile), and writes the report.
    pub fn run(self, out: &mut dyn Write, paper: &PaperResults, tunings: &[Tuning]) -> Result<()> {
        self.open(false)?;
        let dir = self.dir;
        let (i, n) = self.shard.unwrap_or((0, 1));
        let _claim = Claim::take(dir, i, n)?;
        let jobs = shards::shard(self.jobs, i, n);
        let bar = progress::bar(
            jobs.len() as u64,
            "{bar:40} {pos}/{len} trials of {msg}, {elapsed} (eta {eta})",
            self.quiet,
        );
        bar.set_message(format!("{} experiments", self.experiments.len()));
        let started = std::time::Instant::now();
        let summary = run_jobs(dir, &jobs, self.threads, &|_| bar.inc(1))?;
        bar.finish_and_clear();
        for s in &summary.replaced {
            writeln!(out, "ran again: {}: {}", s.path.display(), s.reason)?;
        }
        let written = match self.report {
            true => Some(report::write(dir, self.experiments, paper, tunings)?),
            false => None,
        };
        writeln!(
            out,
            "{} trials run, {} already there ({} experiments, scale {}) in {:.1} s on {} threads; {}",
            summary.ran,
            jobs.len() - summary.ran,
            self.experiments.len(),
            self.scale,
            started.elapsed().as_secs_f64(),
            self.threads,
            match written {
                Some(_) => format!("report: {}", dir.join("report.md").display()),
                None => format!("no report (`srmr report {}` builds it)", dir.display()),
            }
        )?;
        match written {
            Some(w) => say_missing(out, &w),
            None => Ok(()),
        }
    }
}

/// What the report could not use.
fn say_missing(out: &mut dyn Write, summary: &ReportSummary) -> Result<()> {
    for p in &summary.pilots_differ {
        writeln!(
            out,
            "{p} (a pilot at another scale, or tuning.toml to update: see the report)"
        )?;
    }
    if !summary.skipped.is_empty() {
        writeln!(
            out,
            "{} trial files were skipped as invalid (listed in the report):",
            summary.skipped.len()
        )?;
        for s in &summary.skipped {
            writeln!(out, "  {}: {}", s.path.display(), s.reason)?;
        }
    }
    if summary.missing > 0 {
        writeln!(
            out,
            "{} trials are missing from the report (other shards, or skipped)",
            summary.missing
        )?;
    }
    Ok(())
}

pub fn report(args: &ReportArgs, out: &mut dyn Write) -> Result<()> {
    let path = args.dir.join("manifest.json");
    if !path.is_file() {
        bail!(
            "{}:1: not a results directory (no manifest)",
            path.display()
        );
    }
    let manifest = store::read_manifest(&path)?;
    let scale: Scale = manifest
        .scale
        .parse()
        .map_err(|e: String| anyhow!("{}: {e}", path.display()))?;
    // A directory made by `srmr sweep` carries its own one-experiment catalogue.
    if let Some(experiment) = crate::sweep::read(&args.dir)? {
        store::open(&args.dir, scale, std::slice::from_ref(&experiment))?;
        let written = report::write(&args.dir, &[experiment], &PaperResults::none(), &[])?;
        writeln!(out, "report: {}", args.dir.join("report.md").display())?;
        return say_missing(out, &written);
    }
    let ids: Vec<String> = manifest.experiments.keys().cloned().collect();
    let all = read_catalogue(&args.catalogue, scale)?;
    let experiments: Vec<Experiment> = all.into_iter().filter(|e| ids.contains(&e.id)).collect();
    let tunings = tuning::read(&args.catalogue.join("tuning.toml"), scale)?;
    store::open(&args.dir, scale, &experiments)?;
    let written = report::write(
        &args.dir,
        &experiments,
        &paper_results(&args.catalogue)?,
        &tunings,
    )?;
    writeln!(out, "report: {}", args.dir.join("report.md").display())?;
    say_missing(out, &written)
}
