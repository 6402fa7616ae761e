//! `--slurm` for `reproduce` and `sweep`: the trials as a Slurm job array
//! over shards and a report job after it (docs/slurm.md). Each submission
//! is a round, recorded in `DIR/slurm/jobs.json` with its scripts and the
//! tasks' output under `DIR/slurm/round-R/`. A round submits only the shards
//! that have missing trials and are not queued or running already, so the
//! same command after a failure runs only what is missing.

use crate::cli::SlurmArgs;
use crate::limits::MAX_THREADS;
use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use srmr_lab::files::write_atomic;
use srmr_lab::shards::{self, Claim, PlanFile};
use srmr_lattice::limits::MAX_TEXT_BYTES;
use srmr_lattice::InputError;
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Slurm's default `MaxArraySize` is 1001: indices 0 to 1000.
pub const MAX_ARRAY: usize = 1000;
/// Shards when `--array` is not given: one a trial, up to this many.
pub const DEFAULT_ARRAY: usize = 100;

/// `--slurm`'s options, checked.
#[derive(Clone, Debug)]
pub struct Options {
    pub array: Option<usize>,
    pub cpus_per_task: usize,
    /// `#SBATCH` lines of both scripts besides srmr's own.
    pub lines: Vec<String>,
    pub dry_run: bool,
}

impl Options {
    pub fn check(args: &SlurmArgs) -> Result<Options> {
        if !args.dry_run {
            for program in ["sbatch", "squeue"] {
                if !on_path(program) {
                    bail!(
                        "--slurm: `{program}` is not on the PATH; submitting needs Slurm's client \
                         commands (`--dry-run` prints the scripts without them)"
                    );
                }
            }
        }
        if let Some(n) = args.array {
            if !(1..=MAX_ARRAY).contains(&n) {
                bail!("--array must be from 1 to {MAX_ARRAY} (tasks in the job array), not {n}");
            }
        }
        if !(1..=MAX_THREADS).contains(&args.cpus_per_task) {
            bail!(
                "--cpus-per-task must be from 1 to {MAX_THREADS}, not {}",
                args.cpus_per_task
            );
        }
        let mut lines = Vec::new();
        if let Some(p) = &args.partition {
            if p.is_empty() || !p.chars().all(|c| c.is_ascii_graphic()) {
                bail!("--partition {p:?}: expected a partition name (no spaces)");
            }
            lines.push(format!("--partition={p}"));
        }
        if let Some(t) = &args.time {
            let clock = !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_digit() || c == ':' || c == '-');
            if !clock && !matches!(t.as_str(), "infinite" | "UNLIMITED") {
                bail!(
                    "--time {t:?}: expected a Slurm time limit such as 30, 2:00:00 or 1-12:00:00"
                );
            }
            lines.push(format!("--time={t}"));
        }
        for l in &args.sbatch {
            if !l.starts_with('-') || l.contains(['\n', '\r', '\0']) {
                bail!("--sbatch {l:?}: expected one sbatch option on one line, e.g. --sbatch=--mem=4G");
            }
            lines.push(l.clone());
        }
        Ok(Options {
            array: args.array,
            cpus_per_task: args.cpus_per_task,
            lines,
            dry_run: args.dry_run,
        })
    }
}

/// One submission: a job array and the report job after it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round {
    pub round: usize,
    pub array_job: String,
    /// `None` if its submission failed.
    pub report_job: Option<String>,
    pub shards: usize,
    /// The shards submitted: the array's task ids.
    pub tasks: Vec<usize>,
    /// Seconds since the Unix epoch.
    pub submitted: u64,
}

fn jobs_path(dir: &Path) -> PathBuf {
    dir.join("slurm").join("jobs.json")
}

/// The rounds submitted into `dir` so far.
pub fn rounds(dir: &Path) -> Result<Vec<Round>> {
    let path = jobs_path(dir);
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let text = InputError::read(&path, MAX_TEXT_BYTES)?;
    serde_json::from_str(&text).map_err(|e| {
        InputError::new(
            path.display().to_string(),
            e.line(),
            format!("not srmr's record of Slurm jobs: {e}"),
        )
        .into()
    })
}

/// Whether `program` is an executable file on the PATH.
pub fn on_path(program: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|paths| {
        std::env::split_paths(&paths).any(|d| {
            let p = d.join(program);
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                p.metadata()
                    .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
            }
            #[cfg(not(unix))]
            p.is_file()
        })
    })
}

/// A job's entries still in the queue, one per array task: (task id or
/// `N/A`, state), e.g. `("1", "R")`. A job Slurm no longer knows has none.
pub fn squeue(job: &str) -> Result<Vec<(String, String)>> {
    let out = Command::new("squeue")
        .args(["-h", "-r", "-j", job, "-o", "%K %t"])
        .output()
        .context("cannot run squeue")?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        if stderr.contains("Invalid job id") {
            return Ok(Vec::new());
        }
        bail!("squeue -j {job} failed: {}", stderr.trim());
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let (task, state) = l.trim().split_once(' ')?;
            Some((task.to_string(), state.trim().to_string()))
        })
        .collect())
}

/// An array's tasks still in the queue: (task id, state).
pub fn queued(array_job: &str) -> Result<Vec<(usize, String)>> {
    Ok(squeue(array_job)?
        .into_iter()
        .filter_map(|(t, state)| Some((t.parse().ok()?, state)))
        .collect())
}

/// Shards of `shards` being run or waiting to run, each with what holds it,
/// from the recorded rounds still queued and the live claims.
pub fn busy(dir: &Path, rounds: &[Round], shards: usize) -> Result<Vec<(usize, String)>> {
    let mut busy = Vec::new();
    let mut seen = BTreeSet::new();
    for r in rounds {
        for (task, state) in queued(&r.array_job)? {
            if r.shards != shards {
                bail!(
                    "{}: job {}_{task} ({state}) runs shards of {}, not {shards}; \
                     give --array {} or wait for it (or scancel {})",
                    dir.display(),
                    r.array_job,
                    r.shards,
                    r.shards,
                    r.array_job
                );
            }
            if seen.insert(task) {
                busy.push((task, format!("job {}_{task} ({state})", r.array_job)));
            }
        }
    }
    let ours: BTreeSet<&str> = rounds.iter().map(|r| r.array_job.as_str()).collect();
    for c in Claim::read_all(dir) {
        // A task of a recorded array out of the queue is gone, wherever it ran.
        let gone_from_queue = c
            .job
            .as_deref()
            .and_then(|j| j.split_once('_'))
            .is_some_and(|(a, _)| ours.contains(a));
        if c.alive() == Some(false) || (c.alive().is_none() && gone_from_queue) {
            continue;
        }
        if c.shards != shards {
            bail!(
                "{}: shard {} of {} is being run (pid {} on {}); give --array {} or wait for it",
                dir.display(),
                c.shard,
                c.shards,
                c.pid,
                c.host,
                c.shards
            );
        }
        if seen.insert(c.shard) {
            busy.push((c.shard, format!("pid {} on {}", c.pid, c.host)));
        }
    }
    busy.sort();
    Ok(busy)
}

/// What to submit: the task's command (without `--shard` and `--threads`)
/// and the report's, both with absolute paths.
pub struct Submission<'a> {
    pub dir: &'a Path,
    pub name: &'a str,
    pub task: Vec<String>,
    pub report: Vec<String>,
    pub plan: &'a PlanFile,
}

/// `word` for one, `words` for more.
pub fn plural(n: usize, word: &str) -> String {
    match n {
        1 => word.to_string(),
        _ => format!("{word}s"),
    }
}

fn quote(words: &[String]) -> Result<String> {
    shlex::try_join(words.iter().map(String::as_str))
        .map_err(|e| anyhow!("cannot quote {words:?}: {e}"))
}

fn ranges(tasks: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < tasks.len() {
        let start = tasks[k];
        while k + 1 < tasks.len() && tasks[k + 1] == tasks[k] + 1 {
            k += 1;
        }
        parts.push(match tasks[k] {
            end if end == start => start.to_string(),
            end => format!("{start}-{end}"),
        });
        k += 1;
    }
    parts.join(",")
}

fn header(name: &str, output: &Path, options: &Options, cwd: &Path) -> String {
    let mut s = format!(
        "#SBATCH --job-name={name}\n#SBATCH --output={}\n",
        output.display()
    );
    s += &format!("#SBATCH --chdir={}\n", cwd.display());
    for l in &options.lines {
        s += &format!("#SBATCH {l}\n");
    }
    s
}

/// The job array's script: task `I` runs shard `I` of `shards`.
pub fn array_script(
    s: &Submission,
    options: &Options,
    round: usize,
    shards: usize,
    tasks: &[usize],
) -> Result<String> {
    let folder = s.dir.join("slurm").join(format!("round-{round}"));
    let cwd = std::env::current_dir().context("no current directory")?;
    Ok(format!(
        "#!/bin/sh\n\
         # srmr, round {round}: shards {} of {shards} of {}.\n\
         # The shard count is written here, not read from $SLURM_ARRAY_TASK_COUNT:\n\
         # a later round's array holds only the shards with trials still missing.\n\
         {}#SBATCH --array={}\n#SBATCH --cpus-per-task={}\n\
         exec {} --shard \"$SLURM_ARRAY_TASK_ID/{shards}\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"\n",
        ranges(tasks),
        s.dir.display(),
        header(s.name, &folder.join("task-%A_%a.out"), options, &cwd),
        ranges(tasks),
        options.cpus_per_task,
        quote(&s.task)?,
    ))
}

/// The report job's script, run after the array whatever became of it.
pub fn report_script(s: &Submission, options: &Options, round: usize) -> Result<String> {
    let folder = s.dir.join("slurm").join(format!("round-{round}"));
    let cwd = std::env::current_dir().context("no current directory")?;
    Ok(format!(
        "#!/bin/sh\n# srmr, round {round}: the report of {} from the trials there.\n{}#SBATCH --cpus-per-task=1\nexec {}\n",
        s.dir.display(),
        header(&format!("{}-report", s.name), &folder.join("report-%j.out"), options, &cwd),
        quote(&s.report)?,
    ))
}

fn sbatch(args: &[&str], script: &Path) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .context("cannot run sbatch")?;
    if !out.status.success() {
        bail!(
            "sbatch {}: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch {}: printed no job id: {}",
            script.display(),
            text.trim()
        );
    }
    Ok(id)
}

/// Submits the shards with missing trials that are not busy, or with
/// `--dry-run` prints what it would submit.
pub fn submit(s: Submission, options: &Options, out: &mut dyn Write) -> Result<()> {
    let cwd = std::env::current_dir().context("no current directory")?;
    for (what, path) in [
        ("results directory", s.dir),
        ("current directory", cwd.as_path()),
    ] {
        if path
            .to_string_lossy()
            .contains(|c: char| c.is_whitespace() || c == '%')
        {
            bail!(
                "{}: --slurm needs a {what} without spaces or `%` (sbatch reads them in #SBATCH lines)",
                path.display()
            );
        }
    }
    let past = rounds(s.dir)?;
    let shards = options
        .array
        .unwrap_or_else(|| s.plan.trials.len().clamp(1, DEFAULT_ARRAY));
    let busy = match options.dry_run {
        true => Vec::new(),
        false => busy(s.dir, &past, shards)?,
    };
    // Asked of the queue first: a shard not busy now cannot become busy
    // before this round is submitted, so no two tasks ever run one shard.
    let status = shards::status(s.dir, s.plan, shards);
    let tasks: Vec<usize> = status
        .per_shard
        .iter()
        .filter(|p| p.missing > 0 && !busy.iter().any(|(b, _)| *b == p.shard))
        .map(|p| p.shard)
        .collect();
    let missing: usize = status
        .per_shard
        .iter()
        .filter(|p| tasks.contains(&p.shard))
        .map(|p| p.missing)
        .sum();
    for (shard, what) in &busy {
        writeln!(
            out,
            "shard {shard} of {shards} is queued or running ({what}): not submitted again"
        )?;
    }
    if tasks.is_empty() {
        writeln!(
            out,
            "nothing to submit: {} of {} trials done{}; `srmr status {}` shows more",
            status.done,
            status.trials,
            if busy.is_empty() {
                ""
            } else {
                ", the rest in shards queued or running"
            },
            s.dir.display()
        )?;
        return Ok(());
    }
    let round = past.iter().map(|r| r.round).max().unwrap_or(0) + 1;
    let folder = s.dir.join("slurm").join(format!("round-{round}"));
    let array = array_script(&s, options, round, shards, &tasks)?;
    let report = report_script(&s, options, round)?;
    let (array_path, report_path) = (folder.join("array.sh"), folder.join("report.sh"));
    if options.dry_run {
        writeln!(out, "# dry run: nothing submitted, nothing written")?;
        writeln!(
            out,
            "# {} ({missing} trials in {} tasks):\n{array}",
            array_path.display(),
            tasks.len()
        )?;
        writeln!(out, "# {}:\n{report}", report_path.display())?;
        writeln!(
            out,
            "# would run: sbatch --parsable {}",
            array_path.display()
        )?;
        writeln!(
            out,
            "# then:      sbatch --parsable --dependency=afterany:ARRAY_JOB_ID {}",
            report_path.display()
        )?;
        return Ok(());
    }
    std::fs::create_dir_all(&folder)
        .with_context(|| format!("{}: cannot create", folder.display()))?;
    write_atomic(&array_path, array.as_bytes())?;
    write_atomic(&report_path, report.as_bytes())?;
    let array_job = sbatch(&[], &array_path)?;
    let mut record = Round {
        round,
        array_job: array_job.clone(),
        report_job: None,
        shards,
        tasks: tasks.clone(),
        submitted: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs()),
    };
    let report_job = sbatch(
        &[&format!("--dependency=afterany:{array_job}")],
        &report_path,
    );
    record.report_job = report_job.as_ref().ok().cloned();
    let mut all = past;
    all.push(record);
    write_atomic(
        &jobs_path(s.dir),
        (serde_json::to_string_pretty(&all).expect("serializes") + "\n").as_bytes(),
    )?;
    writeln!(
        out,
        "submitted job array {array_job}: {} {} of {shards} ({missing} {} missing), \
         {} CPU{} a task; output in {}",
        plural(tasks.len(), "shard"),
        ranges(&tasks),
        plural(missing, "trial"),
        options.cpus_per_task,
        if options.cpus_per_task == 1 { "" } else { "s" },
        folder.display()
    )?;
    let report_job = report_job.map_err(|e| {
        anyhow!("{e}\n(the job array {array_job} is submitted; `srmr report {}` builds the report after it)", s.dir.display())
    })?;
    writeln!(
        out,
        "submitted report job {report_job} (after {array_job}): {}",
        s.dir.join("report.md").display()
    )?;
    writeln!(out, "watch with: srmr status {}", s.dir.display())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_compact() {
        assert_eq!(ranges(&[0, 1, 2, 3]), "0-3");
        assert_eq!(ranges(&[1, 3]), "1,3");
        assert_eq!(ranges(&[0, 2, 3, 4, 9]), "0,2-4,9");
    }
}
