//! `srmr train`, `srmr eval --policy` and `srmr play --policy`, as a user runs them.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::Path;

fn srmr() -> Command {
    Command::cargo_bin("srmr").unwrap()
}

fn train(dir: &Path, name: &str, extra: &[&str]) -> std::process::Output {
    let out = dir.join(name);
    srmr()
        .current_dir(dir)
        .args([
            "train",
            "--quiet",
            "--modules",
            "6",
            "--episodes",
            "300",
            "--steps",
            "20",
        ])
        .args(["--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn same_seed_gives_byte_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["a.json", "b.json"] {
        assert!(train(dir.path(), name, &["--seed", "4"]).status.success());
    }
    let read = |f: &str| std::fs::read(dir.path().join(f)).unwrap();
    assert_eq!(read("a.json"), read("b.json"));
    assert_eq!(read("a.curve.csv"), read("b.curve.csv"));
    assert!(train(dir.path(), "c.json", &["--seed", "5"])
        .status
        .success());
    assert_ne!(read("a.json"), read("c.json"));
}

#[test]
fn policy_file_records_config_seed_and_version() {
    let dir = tempfile::tempdir().unwrap();
    assert!(train(
        dir.path(),
        "p.json",
        &["--seed", "2", "--set", "prescreen=true"]
    )
    .status
    .success());
    let v: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("p.json")).unwrap()).unwrap();
    assert_eq!(v["seed"], 2);
    assert_eq!(v["srmr_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["config"]["modules"], 6);
    assert_eq!(v["config"]["prescreen"], true);
    assert_eq!(v["config"]["alpha"]["start"], 0.01);
    assert_eq!(v["policies"][0]["theta"].as_array().unwrap().len(), 256 * 9);
    let curve = std::fs::read_to_string(dir.path().join("p.curve.csv")).unwrap();
    let mut lines = curve.lines();
    assert_eq!(lines.next(), Some("episode,reward,alpha,beta,modules"));
    assert_eq!(lines.count(), 300);
}

#[test]
fn broken_configs_are_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    for (text, line, key) in [
        ("modules = 6\nepisods = 10\n", 2, "episods"),
        ("modules = \"six\"\n", 1, "modules"),
        ("gamma = 2.0\n", 1, "gamma"),
        ("learner = \"adam\"\n", 1, "learner"),
        ("[test]\nrunz = 3\n", 2, "runz"),
        ("incremental = \"by-side\"\nmodules = 15\n", 2, "modules"),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, text).unwrap();
        srmr()
            .current_dir(dir.path())
            .args(["train", "--quiet", "--config", path.to_str().unwrap()])
            .assert()
            .code(2)
            .stderr(
                predicate::str::contains(format!("bad.toml:{line}:"))
                    .and(predicate::str::contains(key)),
            );
    }
    srmr()
        .args(["train", "--set", "episodes=0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`episodes`"));
    srmr()
        .args(["train", "--set", "nonsense"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("KEY=VALUE"));
    assert!(!dir.path().join("policy.json").exists());
}

#[test]
fn eval_and_play_a_trained_policy() {
    let dir = tempfile::tempdir().unwrap();
    assert!(train(dir.path(), "p.json", &[]).status.success());
    let p = dir.path().join("p.json");
    let out = srmr()
        .args([
            "eval",
            "--policy",
            p.to_str().unwrap(),
            "--runs",
            "5",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 5);
    assert_eq!(v["modules"], 6);
    assert!(v["stuck"].as_u64().unwrap() <= 5 && v["frozen"].as_u64().unwrap() <= 5);
    for run in v["runs"].as_array().unwrap() {
        assert!(run["reward"].is_f64() && run["stuck"].is_boolean() && run["frozen"].is_boolean());
    }
    srmr()
        .args(["play", "--policy", p.to_str().unwrap(), "--steps", "10"])
        .assert()
        .success()
        .stdout(predicate::str::contains("6 modules, 10 steps"));
}

#[test]
fn distributed_policies_need_one_module_each() {
    let dir = tempfile::tempdir().unwrap();
    assert!(train(dir.path(), "d.json", &["--mode", "distributed"])
        .status
        .success());
    let p = dir.path().join("d.json");
    srmr()
        .args(["eval", "--policy", p.to_str().unwrap(), "--runs", "2"])
        .assert()
        .success();
    srmr()
        .args(["eval", "--policy", p.to_str().unwrap(), "--modules", "7"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("6 distributed policies"));
}

#[test]
fn a_broken_policy_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.json");
    std::fs::write(&p, "{\"srmr_version\": 1}").unwrap();
    srmr()
        .args(["eval", "--policy", p.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("p.json:1: not a policy file"));
}

#[test]
fn rules_distills_a_policy_into_a_rule_file() {
    let dir = tempfile::tempdir().unwrap();
    assert!(train(dir.path(), "p.json", &[]).status.success());
    let p = dir.path().join("p.json");
    let svg = dir.path().join("rules.svg");
    let out = srmr()
        .args([
            "rules",
            p.to_str().unwrap(),
            "--top",
            "5",
            "--svg",
            svg.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    // The text is itself a rule file that `play --rules` accepts.
    let rules = dir.path().join("learned.rules");
    std::fs::write(&rules, &out.stdout).unwrap();
    srmr()
        .args(["play", "--rules", rules.to_str().unwrap(), "--modules", "6"])
        .assert()
        .success();
    let json: Value = serde_json::from_slice(
        &srmr()
            .args(["rules", p.to_str().unwrap(), "--top", "3", "--json"])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    assert_eq!(json["rules"].as_array().unwrap().len(), 3);
}
