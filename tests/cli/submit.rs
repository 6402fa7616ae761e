//! `--slurm` without a cluster (its dry run and bad input) and `srmr
//! status` of a directory filled by local shards. The submissions
//! themselves run on a real Slurm in tests/cli/slurm.rs.

use assert_cmd::Command;
use std::path::Path;

const CONFIG: &str = "modules = 6\nepisodes = 300\nsteps = 20\n[test]\nruns = 3\nsteps = 20\n";

fn srmr() -> Command {
    let mut cmd = Command::cargo_bin("srmr").unwrap();
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

fn sweep(config: &Path, out: &Path, grid: &str) -> Command {
    let mut cmd = srmr();
    cmd.args([
        "sweep",
        config.to_str().unwrap(),
        "--grid",
        grid,
        "--trials",
        "2",
        "--quiet",
    ])
    .arg("--out")
    .arg(out);
    cmd
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn dry_run_prints_both_scripts_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r");
    let got = srmr()
        .args([
            "reproduce",
            "fig6",
            "--scale",
            "tiny",
            "--slurm",
            "--dry-run",
        ])
        .args(["--array", "3", "--partition", "short", "--time", "0:10:00"])
        .args(["--cpus-per-task", "2", "--sbatch=--mem=2G"])
        .arg("--out")
        .arg(&out)
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(got.status.success(), "{}", stderr(&got));
    let text = String::from_utf8(got.stdout).unwrap();
    let exe = std::fs::canonicalize(env!("CARGO_BIN_EXE_srmr")).unwrap();
    let dir = out.display().to_string();
    for line in [
        "#SBATCH --array=0-2".to_string(),
        "#SBATCH --cpus-per-task=2".into(),
        "#SBATCH --partition=short".into(),
        "#SBATCH --time=0:10:00".into(),
        "#SBATCH --mem=2G".into(),
        format!("#SBATCH --output={dir}/slurm/round-1/task-%A_%a.out"),
        format!(
            "exec {} reproduce fig6 --scale tiny --catalogue {}/experiments --out {dir} \
             --quiet --no-report --shard \"$SLURM_ARRAY_TASK_ID/3\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"",
            exe.display(),
            env!("CARGO_MANIFEST_DIR")
        ),
        format!(
            "exec {} report {dir} --catalogue {}/experiments",
            exe.display(),
            env!("CARGO_MANIFEST_DIR")
        ),
        format!("# then:      sbatch --parsable --dependency=afterany:ARRAY_JOB_ID {dir}/slurm/round-1/report.sh"),
    ] {
        assert!(text.lines().any(|l| l == line), "no line {line:?} in:\n{text}");
    }
    assert!(!out.exists(), "a dry run wrote {}", out.display());
}

#[test]
fn bad_submissions_are_refused_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("c.toml");
    std::fs::write(&config, CONFIG).unwrap();
    let out = tmp.path().join("w");
    // No sbatch on the PATH: refused before anything is written.
    let got = sweep(&config, &out, "alpha.start=0.01,0.02")
        .arg("--slurm")
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(got.status.code(), Some(2));
    assert!(
        stderr(&got).contains("`sbatch` is not on the PATH"),
        "{}",
        stderr(&got)
    );
    assert!(!out.exists());
    // An array of no tasks, and other malformed options.
    for (flag, value, says) in [
        ("--array", "0", "--array must be from 1 to 1000"),
        ("--cpus-per-task", "0", "--cpus-per-task must be from 1"),
        (
            "--time",
            "soon",
            "--time \"soon\": expected a Slurm time limit",
        ),
        ("--sbatch", "mem=4G", "expected one sbatch option"),
        (
            "--sbatch",
            "--array=0-9",
            "srmr's scripts set --array themselves",
        ),
        ("--sbatch", "-c4", "srmr's scripts set -c4 themselves"),
    ] {
        let got = sweep(&config, &out, "alpha.start=0.01,0.02")
            .args(["--slurm", "--dry-run", flag, value])
            .output()
            .unwrap();
        assert_eq!(got.status.code(), Some(2), "{flag} {value}");
        assert!(
            stderr(&got).contains(says),
            "{flag} {value}: {}",
            stderr(&got)
        );
    }
    // A directory of another sweep.
    sweep(&config, &out, "alpha.start=0.01,0.02")
        .assert()
        .success();
    let before = std::fs::read(out.join("sweep.toml")).unwrap();
    let got = sweep(&config, &out, "alpha.start=0.03")
        .args(["--slurm", "--dry-run"])
        .output()
        .unwrap();
    assert_eq!(got.status.code(), Some(2));
    assert!(
        stderr(&got).contains("made by another sweep"),
        "{}",
        stderr(&got)
    );
    assert_eq!(std::fs::read(out.join("sweep.toml")).unwrap(), before);
    // A sweep's directory given to reproduce.
    let got = srmr()
        .args([
            "reproduce",
            "fig6",
            "--scale",
            "tiny",
            "--slurm",
            "--dry-run",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(got.status.code(), Some(2));
    assert!(
        stderr(&got).contains("a results directory of `srmr sweep`"),
        "{}",
        stderr(&got)
    );
    // --slurm with options of a local run.
    let got = sweep(&config, &out, "alpha.start=0.01,0.02")
        .args(["--slurm", "--shard", "0/2"])
        .output()
        .unwrap();
    assert_eq!(got.status.code(), Some(2));
}

#[test]
fn status_counts_trials_per_shard() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("c.toml");
    std::fs::write(&config, CONFIG).unwrap();
    let out = tmp.path().join("w");
    // 2 values x 2 trials; shard 0 of 2 runs the plan's trials 0 and 2.
    sweep(&config, &out, "alpha.start=0.01,0.02")
        .args(["--shard", "0/2", "--no-report"])
        .assert()
        .success();
    assert!(!out.join("report.md").exists());
    let got = srmr()
        .arg("status")
        .arg(&out)
        .args(["--shards", "2"])
        .output()
        .unwrap();
    assert!(got.status.success(), "{}", stderr(&got));
    let text = String::from_utf8(got.stdout).unwrap();
    assert!(
        text.contains("srmr sweep, 4 trials: 2 done, 2 missing"),
        "{text}"
    );
    assert!(
        text.contains("  shard 0: 2 done, 0 missing\n  shard 1: 0 done, 2 missing\n"),
        "{text}"
    );
    let json = srmr()
        .arg("status")
        .arg(&out)
        .args(["--shards", "2", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["done"], 2);
    assert_eq!(v["missing"].as_array().unwrap().len(), 2);
    assert!(v["per_shard"][0]["running"].is_null());
    // The other shard fills it; nothing is left claimed.
    sweep(&config, &out, "alpha.start=0.01,0.02")
        .args(["--shard", "1/2"])
        .assert()
        .success();
    let text = String::from_utf8(srmr().arg("status").arg(&out).output().unwrap().stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(text.ends_with("4 trials: 4 done, 0 missing\n"), "{text}");
    let claims = std::fs::read_dir(out.join("running")).unwrap().count();
    assert_eq!(claims, 0, "a claim was left behind");
    // Not a results directory.
    let got = srmr().arg("status").arg(tmp.path()).output().unwrap();
    assert_eq!(got.status.code(), Some(2));
    assert!(
        stderr(&got).contains("not a results directory"),
        "{}",
        stderr(&got)
    );
}
