//! A results directory filled by many jobs at once (local `--shard I/N`
//! runs, or the tasks of a Slurm job array): what each job was asked to run,
//! which shards are running, and what is still missing.
//!
//! - [`PlanFile`] (`DIR/plan.json`): every trial file the directory is meant
//!   to hold, in plan order, so that shard `I/N` is the trials at positions
//!   `k` with `k % N == I` ([`shard`]).
//! - [`Claim`] (`DIR/running/shard-I-of-N.json`): written by a run when it
//!   starts and removed when it ends (also on Ctrl-C or SIGTERM); a claim
//!   left by a run that was killed outright is told apart by [`Claim::alive`].
//! - [`status`]: trials done and missing, per shard, with the live claims.

use crate::files::write_atomic;
use crate::store::{fnv1a, trial_path, StoreError};
use crate::sweep::Job;
use serde::{Deserialize, Serialize};
use srmr_lattice::limits::MAX_JSON_BYTES;
use srmr_lattice::InputError;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The trials at positions `k % n == i` of `jobs`: shard `i` of `n`.
pub fn shard<T>(jobs: Vec<T>, i: usize, n: usize) -> Vec<T> {
    jobs.into_iter()
        .enumerate()
        .filter(|(k, _)| k % n == i)
        .map(|(_, j)| j)
        .collect()
}

/// What a directory is meant to hold: written by every run into it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// The command that planned them (`reproduce` or `sweep`).
    pub command: String,
    /// Trial files relative to the directory, in plan order.
    pub trials: Vec<String>,
}

impl PlanFile {
    pub fn of(command: &str, jobs: &[Job]) -> PlanFile {
        PlanFile {
            command: command.to_string(),
            trials: jobs
                .iter()
                .map(|j| {
                    trial_path(Path::new(""), &j.key, j.trial)
                        .to_string_lossy()
                        .into_owned()
                })
                .collect(),
        }
    }

    pub fn path(dir: &Path) -> PathBuf {
        dir.join("plan.json")
    }

    /// Digest of the trials planned, in order: two runs with the same
    /// digest share their shards.
    pub fn digest(&self) -> String {
        format!("{:016x}", fnv1a(self.trials.join("\n").as_bytes()))
    }

    /// Writes it, unless the same plan is there already (every task of an
    /// array writes the same one).
    pub fn write(&self, dir: &Path) -> Result<(), StoreError> {
        if Self::read(dir).ok().flatten().as_ref() == Some(self) {
            return Ok(());
        }
        let json = serde_json::to_string_pretty(self).expect("serializes") + "\n";
        write_atomic(&Self::path(dir), json.as_bytes())
    }

    /// The directory's plan, if one was written.
    pub fn read(dir: &Path) -> Result<Option<PlanFile>, InputError> {
        let path = Self::path(dir);
        if !path.is_file() {
            return Ok(None);
        }
        let text = InputError::read(&path, MAX_JSON_BYTES)?;
        serde_json::from_str(&text).map(Some).map_err(|e| {
            InputError::new(
                path.display().to_string(),
                e.line(),
                format!("not an srmr plan: {e}"),
            )
        })
    }
}

/// A run's mark on the shard it is running.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub shard: usize,
    pub shards: usize,
    /// `hostname` of the machine running it.
    pub host: String,
    pub pid: u32,
    /// The process's start time (`/proc/PID/stat`, field 22), so that a
    /// reused pid is not taken for the run; 0 where unknown.
    pub pid_start: u64,
    /// The Slurm job (`ARRAY_TASK`, or the job id), if run by Slurm.
    pub job: Option<String>,
    /// Seconds since the Unix epoch.
    pub started: u64,
}

/// Claims held by this process, removed by [`release_all`] on a signal.
static HELD: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

/// Removes every claim this process holds (for a Ctrl-C or SIGTERM handler,
/// just before the process exits).
pub fn release_all() {
    let mut held = HELD.lock().unwrap_or_else(|p| p.into_inner());
    for path in std::mem::take(&mut *held) {
        if ours(&path) {
            let _ = std::fs::remove_file(path);
        }
    }
}

/// A claim on disk, removed when dropped (if it is still this process's).
pub struct Held(PathBuf);

/// Whether the claim file at `path` is this process's.
fn ours(path: &Path) -> bool {
    InputError::read(path, MAX_JSON_BYTES)
        .ok()
        .and_then(|t| serde_json::from_str::<Claim>(&t).ok())
        .is_some_and(|c| c.pid == std::process::id() && c.host == hostname())
}

impl Drop for Held {
    fn drop(&mut self) {
        let mut held = HELD.lock().unwrap_or_else(|p| p.into_inner());
        held.remove(&self.0);
        if ours(&self.0) {
            let _ = std::fs::remove_file(&self.0);
        }
    }
}

/// Seconds since the Unix epoch.
pub fn now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// This machine's name.
pub fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// Field 22 of `/proc/PID/stat` (after the command in parentheses).
fn process_start(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

impl Claim {
    fn path(dir: &Path, shard: usize, shards: usize) -> PathBuf {
        dir.join("running")
            .join(format!("shard-{shard}-of-{shards}.json"))
    }

    /// Marks shard `shard` of `shards` as run by this process until the
    /// returned guard is dropped; refused while a process on this machine
    /// runs it. (A claim from another machine is taken over: srmr's Slurm
    /// submissions send a shard only when its earlier task left the queue.)
    pub fn take(dir: &Path, shard: usize, shards: usize) -> Result<Held, StoreError> {
        let path = Self::path(dir, shard, shards);
        let old = InputError::read(&path, MAX_JSON_BYTES)
            .ok()
            .and_then(|t| serde_json::from_str::<Claim>(&t).ok());
        if let Some(old) = old.filter(|c| c.alive() == Some(true)) {
            return Err(StoreError::Refused(
                dir.to_path_buf(),
                format!(
                    "shard {shard} of {shards} is being run here by pid {} (see {}); wait for it",
                    old.pid,
                    path.display()
                ),
            ));
        }
        let pid = std::process::id();
        let job = match (
            std::env::var("SLURM_ARRAY_JOB_ID"),
            std::env::var("SLURM_ARRAY_TASK_ID"),
            std::env::var("SLURM_JOB_ID"),
        ) {
            (Ok(a), Ok(t), _) => Some(format!("{a}_{t}")),
            (_, _, Ok(j)) => Some(j),
            _ => None,
        };
        let claim = Claim {
            shard,
            shards,
            host: hostname(),
            pid,
            pid_start: process_start(pid).unwrap_or(0),
            job,
            started: now(),
        };
        let json = serde_json::to_string_pretty(&claim).expect("serializes") + "\n";
        let mut held = HELD.lock().unwrap_or_else(|p| p.into_inner());
        write_atomic(&path, json.as_bytes())?;
        held.insert(path.clone());
        Ok(Held(path))
    }

    /// Every claim in `dir`; unreadable ones (damaged) are left out.
    pub fn read_all(dir: &Path) -> Vec<Claim> {
        let Ok(entries) = std::fs::read_dir(dir.join("running")) else {
            return Vec::new();
        };
        let mut claims: Vec<Claim> = entries
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with("shard-"))
            .filter_map(|e| InputError::read(&e.path(), MAX_JSON_BYTES).ok())
            .filter_map(|text| serde_json::from_str(&text).ok())
            .collect();
        claims.sort_by_key(|c: &Claim| (c.shards, c.shard));
        claims
    }

    /// Whether the run is still going: `Some(false)` when it ran on this
    /// machine and its process is gone, `None` when that cannot be told
    /// here (another machine: ask the scheduler).
    pub fn alive(&self) -> Option<bool> {
        if self.host != hostname() {
            return None;
        }
        Some(match process_start(self.pid) {
            Some(start) => self.pid_start == 0 || start == self.pid_start,
            None => false,
        })
    }
}

/// One shard of a directory's plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShardStatus {
    pub shard: usize,
    pub done: usize,
    pub missing: usize,
    /// The live claim on it, if any.
    pub running: Option<Claim>,
}

/// What a directory holds against its plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Status {
    pub command: String,
    pub trials: usize,
    pub done: usize,
    /// Missing trial files, in plan order.
    pub missing: Vec<String>,
    /// The shard count `status` was asked about (1: the whole plan).
    pub shards: usize,
    pub per_shard: Vec<ShardStatus>,
    /// Claims whose run is gone (killed, or its machine lost).
    pub stale: Vec<Claim>,
}

/// Trials done (their file is there: files are written whole or not at
/// all) and missing, per shard of `shards`; `live` tells the claims of runs
/// still going from those left by runs that are gone.
pub fn status(dir: &Path, plan: &PlanFile, shards: usize, live: impl Fn(&Claim) -> bool) -> Status {
    let shards = shards.max(1);
    let mut per_shard: Vec<ShardStatus> = (0..shards)
        .map(|shard| ShardStatus {
            shard,
            done: 0,
            missing: 0,
            running: None,
        })
        .collect();
    let mut missing = Vec::new();
    for (k, t) in plan.trials.iter().enumerate() {
        let p = &mut per_shard[k % shards];
        match dir.join(t).is_file() {
            true => p.done += 1,
            false => {
                p.missing += 1;
                missing.push(t.clone());
            }
        }
    }
    let (live, stale): (Vec<Claim>, Vec<Claim>) =
        Claim::read_all(dir).into_iter().partition(|c| live(c));
    for c in live
        .into_iter()
        .filter(|c| c.shards == shards && c.shard < shards)
    {
        let shard = c.shard;
        per_shard[shard].running = Some(c);
    }
    Status {
        command: plan.command.clone(),
        trials: plan.trials.len(),
        done: plan.trials.len() - missing.len(),
        missing,
        shards,
        per_shard,
        stale,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_plan() {
        let all: Vec<usize> = (0..10).collect();
        let mut seen: Vec<usize> = (0..3).flat_map(|i| shard(all.clone(), i, 3)).collect();
        seen.sort();
        assert_eq!(seen, all);
        assert_eq!(shard(all, 1, 3), vec![1, 4, 7]);
    }

    #[test]
    fn a_claim_lives_while_held_and_status_counts_files() {
        let dir = tempfile::tempdir().unwrap();
        let plan = PlanFile {
            command: "reproduce".into(),
            trials: (0..5).map(|k| format!("trials/k-{k:03}.json")).collect(),
        };
        plan.write(dir.path()).unwrap();
        assert_eq!(PlanFile::read(dir.path()).unwrap(), Some(plan.clone()));
        std::fs::create_dir_all(dir.path().join("trials")).unwrap();
        for k in [0, 2, 3] {
            std::fs::write(dir.path().join(&plan.trials[k]), "{}").unwrap();
        }
        let held = Claim::take(dir.path(), 1, 2).unwrap();
        // This process runs it: a second take is refused.
        assert!(Claim::take(dir.path(), 1, 2).is_err());
        let live = |c: &Claim| c.alive() != Some(false);
        let s = status(dir.path(), &plan, 2, live);
        assert_eq!((s.trials, s.done), (5, 3));
        assert_eq!(s.missing, vec!["trials/k-001.json", "trials/k-004.json"]);
        assert_eq!((s.per_shard[0].done, s.per_shard[0].missing), (2, 1));
        assert_eq!((s.per_shard[1].done, s.per_shard[1].missing), (1, 1));
        assert!(s.per_shard[0].running.is_none());
        let claim = s.per_shard[1].running.as_ref().expect("claimed");
        assert_eq!(claim.pid, std::process::id());
        assert_eq!(claim.alive(), Some(true));
        drop(held);
        assert!(status(dir.path(), &plan, 2, live).per_shard[1]
            .running
            .is_none());
    }

    #[test]
    fn a_claim_of_a_gone_process_is_stale() {
        let dir = tempfile::tempdir().unwrap();
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        let claim = Claim {
            shard: 0,
            shards: 1,
            host: hostname(),
            pid,
            pid_start: 1,
            job: Some("7_0".into()),
            started: 0,
        };
        let path = Claim::path(dir.path(), 0, 1);
        write_atomic(&path, serde_json::to_string(&claim).unwrap().as_bytes()).unwrap();
        let plan = PlanFile {
            command: "sweep".into(),
            trials: vec!["trials/a-000.json".into()],
        };
        let s = status(dir.path(), &plan, 1, |c| c.alive() != Some(false));
        assert_eq!(s.stale, vec![claim]);
        assert!(s.per_shard[0].running.is_none());
        let far = Claim {
            host: "another-machine".into(),
            ..s.stale[0].clone()
        };
        assert_eq!(far.alive(), None);
    }
}
