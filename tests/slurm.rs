//! A real single-node Slurm (issue 16): `tests/slurm/cluster.sh up` starts
//! munged, slurmctld and slurmd in a temporary directory (installing the
//! Debian packages if missing, which needs root), a 2-task job array runs on
//! it, and `cluster.sh down` stops what `up` started, also when the test
//! fails. Set `SRMR_SKIP_SLURM=1` to skip it. See docs/slurm.md.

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
fn job_array_on_a_real_slurm() {
    if std::env::var("SRMR_SKIP_SLURM").as_deref() == Ok("1") {
        println!("SRMR_SKIP_SLURM=1: skipping the Slurm cluster test");
        return;
    }
    let start = Instant::now();
    let cluster = Cluster::up();
    let up = start.elapsed();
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
    println!(
        "slurm: up in {:.1} s, 2-task array job {job} done in {:.1} s total",
        up.as_secs_f64(),
        start.elapsed().as_secs_f64()
    );
}
