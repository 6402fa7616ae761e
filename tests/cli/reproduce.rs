//! `srmr reproduce` and `srmr report` on the real catalogue at the tiny
//! scale: end to end, killed and resumed, split into shards and merged.

use assert_cmd::Command;
use predicates::prelude::*;
use srmr_lab::{read_catalogue, Scale};
use std::path::{Path, PathBuf};

use crate::trials;
use trials::{results, wait_for_trials};

fn catalogue() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments")
}

fn srmr() -> Command {
    Command::cargo_bin("srmr").unwrap()
}

fn reproduce(out: &Path, extra: &[&str]) -> std::process::Output {
    srmr()
        .args([
            "reproduce",
            "--scale",
            "tiny",
            "--quiet",
            "--catalogue",
            catalogue().to_str().unwrap(),
        ])
        .args(["--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn the_catalogue_parses_at_every_scale() {
    for scale in [Scale::Paper, Scale::Quick, Scale::Tiny] {
        let experiments = read_catalogue(&catalogue(), scale).unwrap();
        let ids: Vec<&str> = experiments.iter().map(|e| e.id.as_str()).collect();
        for id in [
            "fig6", "fig7", "fig9", "fig10", "fig11", "fig12", "fig13", "fig14", "fig15", "fig16",
            "fig17", "fig18",
        ] {
            assert!(ids.contains(&id), "{id} missing at {scale}");
        }
        for id in [
            "table1",
            "table2",
            "table3",
            "table4",
            "table5",
            "hand-vs-learned",
            "random-order",
        ] {
            assert!(ids.contains(&id), "{id} missing at {scale}");
        }
    }
}

#[test]
fn tiny_catalogue_end_to_end_with_threads_not_mattering() {
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    let out = reproduce(one.path(), &["--threads", "1"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Every trial it wrote is the trial it should be.
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        !said.contains("skipped") && !said.contains("missing"),
        "{said}"
    );
    assert!(reproduce(two.path(), &["--threads", "2"]).status.success());
    assert_eq!(results(one.path()), results(two.path()));
    let report = std::fs::read_to_string(one.path().join("report.md")).unwrap();
    for id in [
        "fig6",
        "table2",
        "hand-vs-learned",
        "table1",
        "random-order",
        "fig11",
    ] {
        assert!(
            report.contains(&format!("## {id} ")),
            "{id} not in the report"
        );
    }
    assert!(one.path().join("fig6.svg").exists());
    // A second run finds everything done and changes nothing.
    assert!(reproduce(one.path(), &["--threads", "2"]).status.success());
    assert_eq!(results(one.path()), results(two.path()));
}

/// `srmr reproduce fig6 table2` at the tiny scale into `out`, in the background.
fn spawn_sweep(out: &Path, threads: &str) -> std::process::Child {
    std::process::Command::new(assert_cmd::cargo::cargo_bin("srmr"))
        .args(["reproduce", "fig6", "table2", "--scale", "tiny", "--quiet"])
        .args([
            "--threads",
            threads,
            "--catalogue",
            catalogue().to_str().unwrap(),
        ])
        .args(["--out", out.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_killed_sweep_resumes_to_the_same_results() {
    let full = tempfile::tempdir().unwrap();
    assert!(
        reproduce(full.path(), &["fig6", "table2", "--threads", "1"])
            .status
            .success()
    );
    let resumed = tempfile::tempdir().unwrap();
    let mut child = spawn_sweep(resumed.path(), "1");
    // Kill it once some, but not all, trials are written.
    wait_for_trials(resumed.path(), 3);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        reproduce(resumed.path(), &["fig6", "table2", "--threads", "2"])
            .status
            .success()
    );
    assert_eq!(results(full.path()), results(resumed.path()));
}

#[test]
fn shards_merged_give_the_same_report() {
    let whole = tempfile::tempdir().unwrap();
    assert!(reproduce(whole.path(), &["table3"]).status.success());
    let shared = tempfile::tempdir().unwrap();
    let first = reproduce(shared.path(), &["table3", "--shard", "0/2"]);
    assert!(String::from_utf8_lossy(&first.stdout).contains("missing"));
    assert!(reproduce(shared.path(), &["table3", "--shard", "1/2"])
        .status
        .success());
    srmr()
        .args([
            "report",
            shared.path().to_str().unwrap(),
            "--catalogue",
            catalogue().to_str().unwrap(),
        ])
        .assert()
        .success();
    assert_eq!(results(whole.path()), results(shared.path()));
    let strip = |p: &Path| {
        std::fs::read_to_string(p.join("report.md"))
            .unwrap()
            .lines()
            .filter(|l| !l.contains("s of trials"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(whole.path()), strip(shared.path()));
}

#[test]
fn a_directory_from_another_scale_or_definition_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    assert!(reproduce(dir.path(), &["table3"]).status.success());
    srmr()
        .args([
            "reproduce",
            "table3",
            "--scale",
            "quick",
            "--quiet",
            "--catalogue",
            catalogue().to_str().unwrap(),
        ])
        .args(["--out", dir.path().to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("scale tiny"));
    srmr()
        .args([
            "reproduce",
            "figure99",
            "--scale",
            "tiny",
            "--catalogue",
            catalogue().to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("unknown experiment"));
}

/// Sends SIGINT, as Ctrl-C does.
fn interrupt(child: &std::process::Child) {
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// Files a write cut short could leave behind.
fn temporary_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in walk(dir) {
        let name = entry.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with(".tmp") || name.contains(".part.") {
            found.push(entry);
        }
    }
    found
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn ctrl_c_stops_a_sweep_cleanly_and_it_resumes() {
    let full = tempfile::tempdir().unwrap();
    assert!(
        reproduce(full.path(), &["fig6", "table2", "--threads", "1"])
            .status
            .success()
    );
    let stopped = tempfile::tempdir().unwrap();
    let child = spawn_sweep(stopped.path(), "2");
    wait_for_trials(stopped.path(), 3);
    interrupt(&child);
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
    assert_eq!(temporary_files(stopped.path()), Vec::<PathBuf>::new());
    // Every file left is whole, and the sweep resumes to the same results.
    for p in walk(&stopped.path().join("trials")) {
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&p).unwrap()).unwrap();
    }
    assert!(reproduce(stopped.path(), &["fig6", "table2"])
        .status
        .success());
    assert_eq!(results(full.path()), results(stopped.path()));
}

#[test]
fn ctrl_c_stops_training_and_keeps_earlier_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("policy.json");
    std::fs::write(&out, "earlier\n").unwrap();
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("srmr"))
        .args([
            "train",
            "--quiet",
            "--episodes",
            "10000000",
            "--out",
            out.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Until the run has made its temporary outputs, and so has started work.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while temporary_files(dir.path()).len() < 2 && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    interrupt(&child);
    let ran = child.wait_with_output().unwrap();
    assert_eq!(ran.status.code(), Some(130));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "earlier\n");
    assert_eq!(walk(dir.path()), vec![out]);
}
