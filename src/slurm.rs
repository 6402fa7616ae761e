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

/// sbatch options that srmr's scripts set themselves, refused in `--sbatch`.
const OWN: &[&str] = &[
    "--array",
    "-a",
    "--cpus-per-task",
    "-c",
    "--output",
    "-o",
    "--error",
    "-e",
    "--chdir",
    "-D",
    "--job-name",
    "-J",
    "--dependency",
    "-d",
    "--clusters",
    "-M",
    "--parsable",
    "--wrap",
];

/// `--slurm`'s options, checked.
#[derive(Clone, Debug)]
pub struct Options {
    pub array: Option<usize>,
    pub cpus_per_task: usize,
    /// `#SBATCH` lines of both scripts besides srmr's own.
    pub lines: Vec<String>,
    pub dry_run: bool,
}

impl SlurmArgs {
    /// The options checked, if `--slurm` was given: before anything is
    /// written into `dir`, the results directory.
    pub fn options(&self, dir: &Path) -> Result<Option<Options>> {
        self.slurm.then(|| Options::check(self, dir)).transpose()
    }
}

impl Options {
    fn check(args: &SlurmArgs, dir: &Path) -> Result<Options> {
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
        let dir = std::path::absolute(dir)?;
        if dir
            .to_string_lossy()
            .contains(|c: char| c.is_whitespace() || c == '%')
        {
            bail!(
                "{}: --slurm needs a results directory without spaces or `%` (sbatch reads it in #SBATCH lines)",
                dir.display()
            );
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
            let endless = ["infinite", "unlimited"].contains(&t.to_ascii_lowercase().as_str());
            if !clock && !endless {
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
            let name = l.split(['=', ' ']).next().unwrap_or("");
            let short = name.len() > 2 && !name.starts_with("--");
            if OWN.contains(&name) || (short && OWN.contains(&&name[..2])) {
                bail!("--sbatch {l:?}: srmr's scripts set {name} themselves (see docs/slurm.md)");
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
    /// Digest of the plan it was submitted with ([`PlanFile::digest`]).
    pub plan: String,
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
    let bad = |line, what: String| InputError::new(path.display().to_string(), line, what);
    let rounds: Vec<Round> = serde_json::from_str(&text)
        .map_err(|e| bad(e.line(), format!("not srmr's record of Slurm jobs: {e}")))?;
    if let Some(r) = rounds.iter().find(|r| !(1..=MAX_ARRAY).contains(&r.shards)) {
        return Err(bad(
            1,
            format!(
                "round {}: {} shards (at most {MAX_ARRAY})",
                r.round, r.shards
            ),
        )
        .into());
    }
    Ok(rounds)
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
    let mut cmd = Command::new("squeue");
    // The user's squeue defaults would change what is listed.
    for var in [
        "SQUEUE_STATES",
        "SQUEUE_USERS",
        "SQUEUE_FORMAT",
        "SQUEUE_FORMAT2",
        "SQUEUE_ARRAY",
        "SLURM_CLUSTERS",
    ] {
        cmd.env_remove(var);
    }
    let out = cmd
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
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            l.trim()
                .split_once(' ')
                .map(|(task, state)| (task.to_string(), state.trim().to_string()))
                .ok_or_else(|| anyhow!("squeue -j {job}: cannot read {l:?}"))
        })
        .collect()
}

/// Every recorded round's array tasks still in the queue: (task, state).
pub fn queue(rounds: &[Round]) -> Result<Vec<Vec<(usize, String)>>> {
    rounds
        .iter()
        .map(|r| {
            squeue(&r.array_job)?
                .into_iter()
                .map(|(t, state)| {
                    let task = t.parse().map_err(|_| {
                        anyhow!("squeue -j {}: task {t:?} is not a number", r.array_job)
                    })?;
                    Ok((task, state))
                })
                .collect()
        })
        .collect()
}

/// Whether a claim's run is still going: its process, on this machine;
/// elsewhere its task in the queue, for a task of a recorded array; else
/// taken as going (nothing can tell).
pub fn claim_live(claim: &Claim, rounds: &[Round], queue: &[Vec<(usize, String)>]) -> bool {
    if let Some(alive) = claim.alive() {
        return alive;
    }
    let Some((array, task)) = claim.job.as_deref().and_then(|j| j.split_once('_')) else {
        return true;
    };
    match rounds.iter().position(|r| r.array_job == array) {
        Some(k) => queue[k].iter().any(|(t, _)| t.to_string() == task),
        None => true,
    }
}

/// Shards of `shards` being run or waiting to run, each with what holds it,
/// from the recorded rounds still queued and the live claims. A queued
/// round or a live claim of another shard count or plan is refused: its
/// shards hold other trials.
fn busy(
    s: &Submission,
    rounds: &[Round],
    queue: &[Vec<(usize, String)>],
    shards: usize,
) -> Result<Vec<(usize, String)>> {
    let dir = s.dir.display();
    let mut busy = Vec::new();
    let mut seen = BTreeSet::new();
    for (r, queued) in rounds.iter().zip(queue) {
        let Some((task, state)) = queued.first() else {
            continue;
        };
        if r.shards != shards {
            bail!(
                "{dir}: job {}_{task} ({state}) runs shards of {}, not {shards}; give --array {} \
                 or wait for it (or scancel {})",
                r.array_job,
                r.shards,
                r.shards,
                r.array_job
            );
        }
        if r.plan != s.plan.digest() {
            bail!(
                "{dir}: job {}_{task} ({state}) was submitted with other trials (another selection \
                 of experiments, --sweeps or --pilot); wait for it or scancel {}",
                r.array_job, r.array_job
            );
        }
        for (task, state) in queued {
            if seen.insert(*task) {
                busy.push((*task, format!("job {}_{task} ({state})", r.array_job)));
            }
        }
    }
    for c in Claim::read_all(s.dir) {
        if !claim_live(&c, rounds, queue) {
            continue;
        }
        if c.shards != shards {
            bail!(
                "{dir}: shard {} of {} is being run (pid {} on {}); give --array {} or wait for it",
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
    /// Absolute.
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

/// A round's two scripts.
struct Scripts {
    folder: PathBuf,
    array: String,
    report: String,
}

impl Scripts {
    fn new(
        s: &Submission,
        options: &Options,
        round: usize,
        shards: usize,
        tasks: &[usize],
    ) -> Result<Scripts> {
        let folder = s.dir.join("slurm").join(format!("round-{round}"));
        // Tasks run in the results directory: every path in their commands
        // is absolute, and the directory is on every node.
        let header = |name: &str, output: &str| {
            let mut h = format!(
                "#SBATCH --job-name={name}\n#SBATCH --output={}\n#SBATCH --chdir={}\n",
                folder.join(output).display(),
                s.dir.display()
            );
            for l in &options.lines {
                h += &format!("#SBATCH {l}\n");
            }
            h
        };
        let array = format!(
            "#!/bin/sh\n\
             # srmr, round {round}: shards {} of {shards} of {}.\n\
             # The shard count is written here, not read from $SLURM_ARRAY_TASK_COUNT:\n\
             # a later round's array holds only the shards with trials still missing.\n\
             {}#SBATCH --array={}\n#SBATCH --cpus-per-task={}\n\
             exec {} --shard \"$SLURM_ARRAY_TASK_ID/{shards}\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"\n",
            ranges(tasks),
            s.dir.display(),
            header(s.name, "task-%A_%a.out"),
            ranges(tasks),
            options.cpus_per_task,
            quote(&s.task)?,
        );
        let report = format!(
            "#!/bin/sh\n# srmr, round {round}: the report of {} from the trials there.\n{}#SBATCH --cpus-per-task=1\nexec {}\n",
            s.dir.display(),
            header(&format!("{}-report", s.name), "report-%j.out"),
            quote(&s.report)?,
        );
        Ok(Scripts {
            folder,
            array,
            report,
        })
    }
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
    // `ID` or `ID;CLUSTER`; --clusters is refused, so the cluster is the default one.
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

fn record(dir: &Path, rounds: &[Round]) -> Result<()> {
    let json = serde_json::to_string_pretty(rounds).expect("serializes") + "\n";
    Ok(write_atomic(&jobs_path(dir), json.as_bytes())?)
}

/// Submits the shards with missing trials that are not busy, or with
/// `--dry-run` prints what it would submit.
pub fn submit(s: Submission, options: &Options, out: &mut dyn Write) -> Result<()> {
    // One submission into a directory at a time, from asking the queue to
    // recording the round; the lock goes with the process, however it ends.
    let _lock = match options.dry_run {
        true => None,
        false => {
            let path = s.dir.join("slurm").join("lock");
            std::fs::create_dir_all(s.dir.join("slurm"))
                .with_context(|| format!("{}: cannot create", path.display()))?;
            let file = std::fs::File::create(&path)
                .with_context(|| format!("{}: cannot create", path.display()))?;
            file.lock()
                .with_context(|| format!("{}: cannot lock", path.display()))?;
            Some(file)
        }
    };
    let mut rounds = rounds(s.dir)?;
    let shards = options
        .array
        .or(rounds.last().map(|r| r.shards))
        .unwrap_or_else(|| s.plan.trials.len().clamp(1, DEFAULT_ARRAY));
    // A dry run asks the queue if it can, to show what would go.
    let queue = match options.dry_run && !on_path("squeue") {
        true => vec![Vec::new(); rounds.len()],
        false => queue(&rounds)?,
    };
    let busy = busy(&s, &rounds, &queue, shards)?;
    // The queue is asked first: a shard not busy then cannot become busy
    // before this round is recorded (the lock keeps other submissions out).
    let status = shards::status(s.dir, s.plan, shards, |_| false);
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
    let round = rounds.iter().map(|r| r.round).max().unwrap_or(0) + 1;
    let scripts = Scripts::new(&s, options, round, shards, &tasks)?;
    let (array_path, report_path) = (
        scripts.folder.join("array.sh"),
        scripts.folder.join("report.sh"),
    );
    // The report waits for every array of the directory still queued too.
    let mut after: Vec<String> = rounds
        .iter()
        .zip(&queue)
        .filter(|(_, q)| !q.is_empty())
        .map(|(r, _)| r.array_job.clone())
        .collect();
    if options.dry_run {
        after.push("ARRAY_JOB_ID".into());
        writeln!(out, "# dry run: nothing submitted, nothing written")?;
        writeln!(
            out,
            "# {} ({missing} {} in {}):\n{}",
            array_path.display(),
            plural(missing, "trial"),
            plural(tasks.len(), "task"),
            scripts.array
        )?;
        writeln!(out, "# {}:\n{}", report_path.display(), scripts.report)?;
        writeln!(
            out,
            "# would run: sbatch --parsable {}",
            array_path.display()
        )?;
        writeln!(
            out,
            "# then:      sbatch --parsable --dependency=afterany:{} {}",
            after.join(":"),
            report_path.display()
        )?;
        return Ok(());
    }
    std::fs::create_dir_all(&scripts.folder)
        .with_context(|| format!("{}: cannot create", scripts.folder.display()))?;
    write_atomic(&array_path, scripts.array.as_bytes())?;
    write_atomic(&report_path, scripts.report.as_bytes())?;
    let array_job = sbatch(&[], &array_path)?;
    rounds.push(Round {
        round,
        array_job: array_job.clone(),
        report_job: None,
        shards,
        tasks: tasks.clone(),
        plan: s.plan.digest(),
        submitted: shards::now(),
    });
    // Recorded before anything else can fail, so that a resubmission sees it.
    record(s.dir, &rounds)?;
    writeln!(
        out,
        "submitted job array {array_job}: {} {} of {shards} ({missing} {} missing), \
         {} a task; output in {}",
        plural(tasks.len(), "shard"),
        ranges(&tasks),
        plural(missing, "trial"),
        plural(
            options.cpus_per_task,
            &format!("{} CPU", options.cpus_per_task)
        ),
        scripts.folder.display()
    )?;
    after.push(array_job.clone());
    let report_job = sbatch(&[&format!("--dependency=afterany:{}", after.join(":"))], &report_path)
        .map_err(|e| {
            anyhow!(
                "{e}\n(the job array {array_job} is submitted; `srmr report {}` builds the report after it)",
                s.dir.display()
            )
        })?;
    if let Some(r) = rounds.last_mut() {
        r.report_job = Some(report_job.clone());
    }
    record(s.dir, &rounds)?;
    writeln!(
        out,
        "submitted report job {report_job} (after {}): {}",
        after.join(", "),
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
