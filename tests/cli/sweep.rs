//! `srmr sweep` and the tuning pilots: a tiny grid end to end, killed and
//! resumed, independent of threads; bad grids refused; pilot seeds apart.

use assert_cmd::Command;
use srmr_lab::{pilot_jobs, plan, read_catalogue, tuning, Scale};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use crate::trials;
use trials::{results, wait_for_trials};

const CONFIG: &str = "modules = 6\nepisodes = 300\nsteps = 20\n[test]\nruns = 3\nsteps = 20\n";

fn config(dir: &Path) -> PathBuf {
    let path = dir.join("config.toml");
    std::fs::write(&path, CONFIG).unwrap();
    path
}

/// Trials long enough (about a tenth of a second each) to be killed among.
fn slow_config(dir: &Path) -> PathBuf {
    let path = dir.join("slow.toml");
    std::fs::write(&path, CONFIG.replace("episodes = 300", "episodes = 20000")).unwrap();
    path
}

fn args(config: &Path, out: &Path, threads: &str) -> Vec<String> {
    [
        "sweep",
        config.to_str().unwrap(),
        "--grid",
        "alpha.start=0.003,0.01,0.03",
        "--grid",
        "prescreen=false,true",
        "--trials",
        "2",
        "--quiet",
        "--threads",
        threads,
        "--out",
        out.to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec()
}

fn sweep(config: &Path, out: &Path, threads: &str) -> std::process::Output {
    Command::cargo_bin("srmr")
        .unwrap()
        .args(args(config, out, threads))
        .output()
        .unwrap()
}

#[test]
fn a_sweep_runs_end_to_end_and_threads_do_not_matter() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path());
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    let out = sweep(&config, &one, "1");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(sweep(&config, &two, "2").status.success());
    let got = results(&one);
    // 3 × 2 points of 2 trials; the config itself is the point (0.01, false).
    assert_eq!(got.len(), 12, "{:?}", got.keys());
    assert_eq!(got, results(&two));
    let report = std::fs::read_to_string(one.join("report.md")).unwrap();
    assert!(
        report.contains("### Sensitivity to `alpha.start`"),
        "{report}"
    );
    assert!(report.contains("prescreen=true"), "{report}");
    assert!(one.join("sweep-sweep-1.svg").exists());
    // Each point's trials learned with its values.
    let alphas: BTreeSet<String> = got
        .values()
        .map(|v| v["subject"]["Learn"]["alpha"]["start"].to_string())
        .collect();
    assert_eq!(alphas.len(), 3, "{alphas:?}");
    // Run again: nothing to do; `srmr report` rebuilds the same report.
    let again = sweep(&config, &one, "2");
    assert!(String::from_utf8_lossy(&again.stdout).starts_with("0 trials run"));
    std::fs::remove_file(one.join("report.md")).unwrap();
    Command::cargo_bin("srmr")
        .unwrap()
        .args(["report", one.to_str().unwrap()])
        .assert()
        .success();
    assert_eq!(
        std::fs::read_to_string(one.join("report.md")).unwrap(),
        report
    );
}

#[test]
fn a_killed_sweep_resumes_to_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    let config = slow_config(dir.path());
    let (full, resumed) = (dir.path().join("full"), dir.path().join("resumed"));
    assert!(sweep(&config, &full, "2").status.success());
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("srmr"))
        .args(args(&config, &resumed, "1"))
        .spawn()
        .unwrap();
    wait_for_trials(&resumed, 3);
    child.kill().unwrap(); // SIGKILL, as `kill -9`
    child.wait().unwrap();
    let at_kill = wait_for_trials(&resumed, 0);
    assert!((3..12).contains(&at_kill), "{at_kill} trials when killed");
    assert!(sweep(&config, &resumed, "2").status.success());
    assert_eq!(results(&full), results(&resumed));
}

#[test]
fn a_bad_grid_is_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path());
    let out = dir.path().join("out");
    for (grid, key) in [
        ("alpah.start=0.1,0.2", "alpah.start"),
        ("modules=six,seven", "modules"),
        ("modules=", "modules"),
        ("prescreen=1,2", "prescreen"),
        ("test.stepz=1", "test.stepz"),
        ("=1,2", "no key"),
    ] {
        let ran = Command::cargo_bin("srmr")
            .unwrap()
            .args(["sweep", config.to_str().unwrap(), "--grid", grid, "--quiet"])
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&ran.stderr);
        assert_eq!(ran.status.code(), Some(2), "{grid}: {err}");
        assert!(err.contains(key), "{grid}: {err}");
        assert!(!out.join("trials").exists(), "{grid}: ran trials");
    }
    // Another grid in a sweep's directory is refused, and leaves it as it was.
    assert!(sweep(&config, &out, "2").status.success());
    let before = results(&out);
    let ran = Command::cargo_bin("srmr")
        .unwrap()
        .args(["sweep", config.to_str().unwrap(), "--grid", "beta.end=2,4"])
        .args(["--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(ran.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&ran.stderr).contains("another definition"));
    assert_eq!(results(&out), before);
}

#[test]
fn pilot_seeds_are_never_reported_seeds() {
    let catalogue = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    for scale in [Scale::Paper, Scale::Quick, Scale::Tiny] {
        let experiments = read_catalogue(&catalogue, scale).unwrap();
        let tunings = tuning::read(&catalogue.join("tuning.toml"), scale).unwrap();
        assert!(!tunings.is_empty());
        let reported: BTreeSet<u64> = plan(&experiments, true).iter().map(|j| j.seed()).collect();
        let pilots = pilot_jobs(&tunings);
        assert!(pilots.len() >= 30, "{scale}: {} pilot trials", pilots.len());
        for p in &pilots {
            assert!(p.key.starts_with("pilot-"));
            assert!(
                !reported.contains(&p.seed()),
                "{scale}: pilot {} seed {}",
                p.key,
                p.seed()
            );
        }
        // Some pilot point is a reported condition: same config, other seeds.
        let configs: BTreeSet<String> = plan(&experiments, true)
            .iter()
            .map(|j| j.key.clone())
            .collect();
        assert!(pilots
            .iter()
            .any(|p| configs.contains(p.key.trim_start_matches("pilot-"))));
        // The tuned conditions are planned, and differ from the paper's.
        let tuned: Vec<_> = experiments
            .iter()
            .filter(|e| !e.tunings.is_empty())
            .collect();
        assert!(tuned.iter().any(|e| e.id == "fig6") && tuned.iter().any(|e| e.id == "fig7"));
        for e in tuned {
            assert!(
                e.tuned.iter().zip(&e.conditions).any(|(t, c)| t != c),
                "{}",
                e.id
            );
        }
    }
}
