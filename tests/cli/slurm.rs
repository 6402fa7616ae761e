//! A real single-node Slurm (issue 16): `tests/slurm/cluster.sh up` starts
//! munged, slurmctld and slurmd in a temporary directory (installing the
//! Debian packages if missing, which needs root); on it a plain 2-task job
//! array, then `srmr reproduce --slurm` of the tiny catalogue (the same
//! trial files and report as a local run), then `srmr sweep --slurm` with
//! one task cancelled mid-run and the command resubmitted (the same
//! results, no trial run twice to completion). `cluster.sh down` stops what
//! `up` started, also when the test fails. Set `SRMR_SKIP_SLURM=1` to skip
//! it. See docs/slurm.md.

use crate::trials;

use std::collections::BTreeMap;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/slurm/cluster.sh");

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The running test cluster; dropping it runs `cluster.sh down`.
struct Cluster {
    conf: PathBuf,
    dir: tempfile::TempDir,
}

impl Cluster {
    fn up() -> Cluster {
        let dir = tempfile::Builder::new()
            .prefix("srmr-slurm-")
            .tempdir()
            .expect("cannot make a temporary directory");
        let out = Command::new("bash")
            .arg(SCRIPT)
            .arg("up")
            .arg(dir.path())
            .output()
            .unwrap_or_else(|e| panic!("cannot run {SCRIPT}: {e}"));
        let log = text(&out);
        // Stop whatever did start, even though `up` failed.
        let cluster = Cluster {
            conf: dir.path().join("slurm.conf"),
            dir,
        };
        assert!(
            out.status.success(),
            "{SCRIPT} up failed (it needs root to install slurmctld slurmd \
             slurm-client munge if they are missing; SRMR_SKIP_SLURM=1 skips this test):\n{log}"
        );
        let conf = String::from_utf8_lossy(&out.stdout)
            .lines()
            .find_map(|l| l.strip_prefix("export SLURM_CONF=").map(PathBuf::from))
            .unwrap_or_else(|| panic!("{SCRIPT} up printed no `export SLURM_CONF=` line:\n{log}"));
        assert_eq!(conf, cluster.conf, "unexpected SLURM_CONF");
        cluster
    }

    fn dir(&self) -> &Path {
        self.dir.path()
    }

    /// srmr (the test build) against this cluster, from the project's root.
    fn srmr(&self, args: &[&str]) -> String {
        let out = Command::new(env!("CARGO_BIN_EXE_srmr"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap_or_else(|e| panic!("cannot run srmr {args:?}: {e}"));
        assert!(
            out.status.success(),
            "srmr {args:?} failed:\n{}",
            text(&out)
        );
        String::from_utf8(out.stdout).unwrap()
    }

    /// Waits (at most `seconds`) until none of `jobs` is in the queue.
    fn wait_gone(&self, jobs: &[String], seconds: u64) {
        let list = jobs.join(",");
        let start = Instant::now();
        loop {
            let q = self.run(10, &["squeue", "-h", "-j", &list, "-o", "%i %t %r"]);
            assert!(q.status.success(), "squeue failed:\n{}", text(&q));
            if q.stdout.iter().all(u8::is_ascii_whitespace) {
                return;
            }
            assert!(
                start.elapsed() < Duration::from_secs(seconds),
                "jobs {list} still queued after {seconds} s:\n{}",
                text(&q)
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// A Slurm client command against this cluster, bounded by `timeout`.
    fn run(&self, seconds: u32, args: &[&str]) -> Output {
        Command::new("timeout")
            .arg(seconds.to_string())
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap_or_else(|e| panic!("cannot run {args:?}: {e}"))
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        match Command::new("bash")
            .arg(SCRIPT)
            .arg("down")
            .arg(self.dir.path())
            .output()
        {
            Ok(out) if out.status.success() => {}
            Ok(out) => eprintln!("{SCRIPT} down failed:\n{}", text(&out)),
            Err(e) => eprintln!("cannot run {SCRIPT} down: {e}"),
        }
    }
}

#[test]
fn srmr_on_a_real_slurm() {
    if std::env::var("SRMR_SKIP_SLURM").as_deref() == Ok("1") {
        println!("SRMR_SKIP_SLURM=1: skipping the Slurm cluster test");
        return;
    }
    let start = Instant::now();
    let cluster = Cluster::up();
    let up = start.elapsed();
    plain_job_array(&cluster);
    let plain = start.elapsed();
    tiny_catalogue_as_a_job_array(&cluster);
    let tiny = start.elapsed();
    cancelled_task_resubmitted(&cluster);
    println!(
        "slurm: up in {:.1} s, plain array by {:.1} s, tiny catalogue by {:.1} s, \
         cancel and resubmit by {:.1} s",
        up.as_secs_f64(),
        plain.as_secs_f64(),
        tiny.as_secs_f64(),
        start.elapsed().as_secs_f64()
    );
}

/// The job ids `--slurm` printed: the array's and the report job's.
fn submitted(stdout: &str) -> (String, String) {
    let id = |prefix: &str| {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
            .filter(|id| !id.is_empty())
            .unwrap_or_else(|| panic!("no `{prefix}ID` in:\n{stdout}"))
            .to_string()
    };
    (id("submitted job array "), id("submitted report job "))
}

/// A report without the line that sums the trials' wall times.
fn report_text(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("report.md"))
        .unwrap_or_else(|e| panic!("no report in {}: {e}", dir.display()));
    text.lines()
        .map(|l| match (l.find("time ("), l.find(" s of trials)")) {
            (Some(a), Some(b)) if a < b => format!("{}time (…{}", &l[..a], &l[b..]),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn tiny_catalogue_as_a_job_array(cluster: &Cluster) {
    let (local, sharded) = (
        cluster.dir().join("tiny-local"),
        cluster.dir().join("tiny-slurm"),
    );
    let (local, sharded) = (local.to_str().unwrap(), sharded.to_str().unwrap());
    let common = ["reproduce", "--scale", "tiny", "--quiet", "--out"];
    let out = cluster.srmr(&[&common[..], &[sharded, "--slurm", "--array", "4"]].concat());
    let (array, report) = submitted(&out);
    cluster.srmr(&[&common[..], &[local, "--threads", "2"]].concat());
    cluster.wait_gone(&[array.clone(), report], 90);
    let (a, b) = (
        trials::results(Path::new(local)),
        trials::results(Path::new(sharded)),
    );
    assert!(a.len() > 100, "only {} trial files", a.len());
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, record) in &a {
        assert!(
            b[name] == *record,
            "{name} differs between the local run and Slurm's"
        );
    }
    assert_eq!(
        report_text(Path::new(local)),
        report_text(Path::new(sharded))
    );
    for task in 0..4 {
        let log = Path::new(sharded).join(format!("slurm/round-1/task-{array}_{task}.out"));
        let log =
            std::fs::read_to_string(&log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
        assert!(
            log.contains(" trials run, 0 already there"),
            "task {task}: {log}"
        );
    }
    let status = cluster.srmr(&["status", sharded]);
    assert!(
        status.contains(&format!("{} trials: {} done, 0 missing", a.len(), a.len())),
        "{status}"
    );
}

/// Trials of about half a second each (test build), so that a task can be
/// cancelled between its first and its second.
const SLOW: &str = "modules = 6\nepisodes = 30000\nsteps = 20\n[test]\nruns = 3\nsteps = 20\n";

/// The plan's trial files of shard `i` of `n`.
fn shard_files(dir: &Path, i: usize, n: usize) -> Vec<PathBuf> {
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    let trials = plan["trials"].as_array().unwrap();
    trials
        .iter()
        .skip(i)
        .step_by(n)
        .map(|t| dir.join(t.as_str().unwrap()))
        .collect()
}

/// Each whole trial file's inode and modification time: a file written
/// again (a trial run twice to completion) changes both.
fn written(dir: &Path) -> BTreeMap<String, (u64, i64, i64)> {
    std::fs::read_dir(dir.join("trials"))
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| !e.file_name().to_string_lossy().starts_with(".tmp"))
        .map(|e| {
            let m = e.metadata().unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                (m.ino(), m.mtime(), m.mtime_nsec()),
            )
        })
        .collect()
}

fn cancelled_task_resubmitted(cluster: &Cluster) {
    let config = cluster.dir().join("slow.toml");
    std::fs::write(&config, SLOW).unwrap();
    let (local, dir) = (
        cluster.dir().join("sweep-local"),
        cluster.dir().join("sweep-slurm"),
    );
    let sweep = |out: &Path, more: &[&str]| {
        let base = [
            "sweep",
            config.to_str().unwrap(),
            "--grid",
            "alpha.start=0.01,0.02",
        ];
        let rest = ["--trials", "4", "--quiet", "--out", out.to_str().unwrap()];
        cluster.srmr(&[&base[..], &rest[..], more].concat())
    };
    let (array, report) = submitted(&sweep(&dir, &["--slurm", "--array", "4"]));
    // Shard 0 runs two trials: cancel it once the first is written.
    let mine = shard_files(&dir, 0, 4);
    assert_eq!(mine.len(), 2);
    let deadline = Instant::now() + Duration::from_secs(60);
    while !mine.iter().any(|f| f.exists()) {
        assert!(Instant::now() < deadline, "shard 0 wrote no trial in 60 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    let task = format!("{array}_0");
    let out = cluster.run(10, &["scancel", &task]);
    assert!(out.status.success(), "scancel failed:\n{}", text(&out));
    cluster.wait_gone(&[task], 30);
    let done: Vec<bool> = mine.iter().map(|f| f.exists()).collect();
    assert_eq!(
        done.iter().filter(|&&d| d).count(),
        1,
        "shard 0 finished before it was cancelled: make its trials longer"
    );
    let before = written(&dir);
    let status = cluster.srmr(&["status", dir.to_str().unwrap()]);
    assert!(
        status.contains("  shard 0: 1 done, 1 missing\n"),
        "{status}"
    );
    // The same command again: only shard 0 goes (the others are queued,
    // running or done), and only its missing trial runs.
    let again = sweep(&dir, &["--slurm", "--array", "4"]);
    assert!(
        again.contains(": shard 0 of 4 (1 trial missing)"),
        "{again}"
    );
    let (array2, report2) = submitted(&again);
    cluster.wait_gone(&[array, report, array2.clone(), report2], 90);
    let after = written(&dir);
    assert_eq!(after.len(), 8, "{after:?}");
    for (name, stamp) in &before {
        assert_eq!(after.get(name), Some(stamp), "{name} was written again");
    }
    // Every trial ran to completion once: the one the cancelled task
    // finished, and those the other tasks say they ran.
    let mut ran = 1;
    for round in [1, 2] {
        for log in std::fs::read_dir(dir.join(format!("slurm/round-{round}"))).unwrap() {
            let log = log.unwrap().path();
            if !log
                .file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("task-")
            {
                continue;
            }
            let text = std::fs::read_to_string(&log).unwrap();
            if let Some(n) = text.lines().find_map(|l| l.split_once(" trials run, ")) {
                ran += n.0.trim().parse::<usize>().unwrap();
            }
        }
    }
    assert_eq!(ran, 8, "trials run to completion in all");
    sweep(&local, &["--threads", "2"]);
    assert_eq!(trials::results(&local), trials::results(&dir));
    assert_eq!(report_text(&local), report_text(&dir));
    let status = cluster.srmr(&["status", dir.to_str().unwrap()]);
    assert!(status.contains("8 trials: 8 done, 0 missing"), "{status}");
    assert!(!status.contains("ended without finishing"), "{status}");
}

fn plain_job_array(cluster: &Cluster) {
    let pattern = cluster.dir().join("task-%A_%a.out");
    let out = cluster.run(
        30,
        &[
            "sbatch",
            "--parsable",
            "--array=0-1",
            "--cpus-per-task=1",
            "--output",
            pattern.to_str().unwrap(),
            "--wrap",
            "echo task $SLURM_ARRAY_TASK_ID of $SLURM_ARRAY_TASK_COUNT",
        ],
    );
    assert!(out.status.success(), "sbatch failed:\n{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let job = stdout.trim().split(';').next().unwrap_or("").to_string();
    assert!(
        !job.is_empty() && job.chars().all(|c| c.is_ascii_digit()),
        "sbatch --parsable printed no job id:\n{}",
        text(&out)
    );
    // Poll squeue (faster than `sbatch --wait`, which polls every few
    // seconds) until the array has left the queue, for at most 60 s.
    let submitted = Instant::now();
    loop {
        let q = cluster.run(10, &["squeue", "-h", "-j", &job, "-o", "%i %t %r"]);
        assert!(q.status.success(), "squeue failed:\n{}", text(&q));
        if q.stdout.iter().all(u8::is_ascii_whitespace) {
            break;
        }
        assert!(
            submitted.elapsed() < Duration::from_secs(60),
            "job {job} still queued after 60 s:\n{}",
            text(&q)
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    for task in 0..2 {
        let file = cluster.dir().join(format!("task-{job}_{task}.out"));
        let got = std::fs::read_to_string(&file)
            .unwrap_or_else(|e| panic!("no output {}: {e}", file.display()));
        assert_eq!(
            got.trim(),
            format!("task {task} of 2"),
            "{}",
            file.display()
        );
    }
}
