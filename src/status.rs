//! `srmr status DIR`: trials done, shards running and trials missing in a
//! results directory filled by any number of jobs (local `--shard` runs or
//! the tasks of `--slurm` rounds).

use crate::cli::StatusArgs;
use crate::slurm::{self, Round};
use anyhow::{bail, Result};
use serde::Serialize;
use srmr_lab::shards::{self, Claim, PlanFile, Status};
use std::io::Write;

/// Shown of the missing trials, in text.
const SHOWN: usize = 10;

/// A recorded round with its tasks still in the queue.
#[derive(Serialize)]
struct Queued {
    #[serde(flatten)]
    round: Round,
    /// Task id and Slurm state (`PD`, `R`, `CG`, ...); `None` where squeue
    /// could not be asked.
    queued: Option<Vec<(usize, String)>>,
    /// The report job's state while it is queued.
    report_queued: Option<String>,
}

#[derive(Serialize)]
struct Report {
    dir: String,
    #[serde(flatten)]
    status: Status,
    slurm: Vec<Queued>,
}

fn age(claim: &Claim) -> String {
    let s = shards::now().saturating_sub(claim.started);
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

fn who(claim: &Claim) -> String {
    let job = claim
        .job
        .as_ref()
        .map_or(String::new(), |j| format!("job {j}, "));
    format!(
        "{job}pid {} on {}, for {}",
        claim.pid,
        claim.host,
        age(claim)
    )
}

pub fn run(args: &StatusArgs, out: &mut dyn Write) -> Result<()> {
    let dir = &args.dir;
    if !dir.join("manifest.json").is_file() {
        bail!(
            "{}:1: not a results directory (no manifest)",
            dir.join("manifest.json").display()
        );
    }
    let Some(plan) = PlanFile::read(dir)? else {
        bail!(
            "{}: no plan.json: made by an srmr that did not record its plan; run the \
             same `srmr reproduce` or `srmr sweep` again (it skips the trials there) to write one",
            dir.display()
        );
    };
    let rounds = slurm::rounds(dir)?;
    // Without an answer from the queue, the claims alone tell.
    let queue = match slurm::on_path("squeue") && !rounds.is_empty() {
        true => slurm::queue(&rounds).ok(),
        false => None,
    };
    let live = |c: &Claim| match &queue {
        Some(q) => slurm::claim_live(c, &rounds, q),
        None => c.alive() != Some(false),
    };
    let shards = match args.shards {
        Some(n) if !(1..=slurm::MAX_ARRAY).contains(&n) => {
            bail!("--shards must be from 1 to {}, not {n}", slurm::MAX_ARRAY)
        }
        Some(n) => n,
        None => rounds.last().map(|r| r.shards).unwrap_or_else(|| {
            Claim::read_all(dir)
                .iter()
                .filter(|c| live(c) && c.shards <= slurm::MAX_ARRAY)
                .map(|c| c.shards)
                .max()
                .unwrap_or(1)
        }),
    };
    let status = shards::status(dir, &plan, shards, live);
    let queued: Vec<Queued> = rounds
        .iter()
        .enumerate()
        .map(|(k, round)| Queued {
            queued: queue.as_ref().map(|q| q[k].clone()),
            report_queued: round
                .report_job
                .as_deref()
                .filter(|_| queue.is_some())
                .and_then(|j| slurm::squeue(j).ok()?.into_iter().next())
                .map(|(_, state)| state),
            round: round.clone(),
        })
        .collect();
    let report = Report {
        dir: dir.display().to_string(),
        status,
        slurm: queued,
    };
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(());
    }
    let s = &report.status;
    writeln!(
        out,
        "{}: srmr {}, {} trials: {} done, {} missing",
        report.dir,
        s.command,
        s.trials,
        s.done,
        s.missing.len()
    )?;
    let last = report
        .slurm
        .iter()
        .rev()
        .find(|q| q.round.shards == s.shards);
    if s.shards > 1 || last.is_some() {
        writeln!(out, "shards of {}:", s.shards)?;
        for p in &s.per_shard {
            let mut line = format!(
                "  shard {}: {} done, {} missing",
                p.shard, p.done, p.missing
            );
            let state = last.and_then(|q| {
                q.queued
                    .as_ref()?
                    .iter()
                    .find(|(t, _)| *t == p.shard)
                    .map(|(_, st)| format!("job {}_{} {st}", q.round.array_job, p.shard))
            });
            match (&p.running, state) {
                (Some(c), _) => line += &format!("; running: {}", who(c)),
                (None, Some(st)) => line += &format!("; queued: {st}"),
                (None, None) => {}
            }
            writeln!(out, "{line}")?;
        }
    }
    for q in &report.slurm {
        let r = &q.round;
        let queue = match &q.queued {
            None => "queue unknown (squeue not found or failed)".to_string(),
            Some(v) if v.is_empty() => "none queued".to_string(),
            Some(v) => format!("{} queued", slurm::plural(v.len(), "task")),
        };
        let report = match (&r.report_job, &q.report_queued) {
            (None, _) => "not submitted".to_string(),
            (Some(j), Some(state)) => format!("{j} ({state})"),
            (Some(j), None) => format!("{j} (not queued)"),
        };
        writeln!(
            out,
            "slurm round {}: job array {} ({} of {} shards), {queue}; report job {report}",
            r.round,
            r.array_job,
            slurm::plural(r.tasks.len(), "task"),
            r.shards,
        )?;
    }
    for c in &s.stale {
        writeln!(
            out,
            "ended without finishing: shard {} of {} ({}); its missing trials run when it is run again",
            c.shard,
            c.shards,
            who(c)
        )?;
    }
    if !s.missing.is_empty() {
        let shown: Vec<&str> = s.missing.iter().take(SHOWN).map(String::as_str).collect();
        let more = s.missing.len().saturating_sub(SHOWN);
        writeln!(
            out,
            "missing: {}{}",
            shown.join(" "),
            if more > 0 {
                format!(" and {more} more (--json lists all)")
            } else {
                String::new()
            }
        )?;
    }
    Ok(())
}
