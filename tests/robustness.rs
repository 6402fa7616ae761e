//! Bad input is refused with `file:line: what` and status 2, never a panic,
//! an abort, a hang or a clobbered file; large robots load, play and
//! inspect. One test per crash the fuzzing of issue 10 found, run in process
//! under an allocator that keeps the process under 1 GiB, one test at a
//! time (`common::alone`) so that each measures its own memory.

mod common;

use common::{
    catalogue_of, leftovers, peak_during, reproduce_tiny, root, snapshot, srmr, Counting,
};
use std::path::Path;

#[global_allocator]
static ALLOC: Counting = Counting;

const MB: usize = 1 << 20;

fn path(p: &Path) -> String {
    p.display().to_string()
}

/// A trained policy file (`extra` are more train flags).
fn policy(dir: &Path, name: &str, extra: &[&str]) -> std::path::PathBuf {
    let out = dir.join(name);
    let mut args = vec![
        "train",
        "--quiet",
        "--modules",
        "4",
        "--episodes",
        "3",
        "--steps",
        "5",
    ];
    args.extend_from_slice(extra);
    let o = path(&out);
    args.extend(["--out", &o]);
    let ran = srmr(&args);
    assert_eq!(ran.status, 0, "{}", ran.err);
    out
}

/// Refused with status 2 and a message containing `what`.
fn refused(args: &[&str], what: &str) {
    let ran = srmr(args);
    assert_eq!(ran.status, 2, "{args:?}: {}{}", ran.out, ran.err);
    assert!(ran.err.contains(what), "{args:?}: {}", ran.err);
}

#[test]
fn huge_robots_from_flags_are_refused_or_fit() {
    let _alone = common::alone();
    // The grid was about 2n × n: 32,711 modules overflowed it.
    let (ran, peak) = peak_during(|| srmr(&["play", "--modules", "32711", "--steps", "2"]));
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(peak < 64 * MB, "{} MB", peak / MB);
    let (ran, peak) =
        peak_during(|| srmr(&["eval", "--modules", "30000", "--runs", "1", "--steps", "2"]));
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(peak < 64 * MB, "{} MB", peak / MB);
    refused(
        &["play", "--modules", "2305843009213693952"],
        "at most 1000000",
    );
    refused(&["eval", "--modules", "1000001"], "at most 1000000");
}

#[test]
fn absurd_counts_are_refused_before_allocating() {
    let _alone = common::alone();
    let dir = tempfile::tempdir().unwrap();
    let out = path(&dir.path().join("p.json"));
    let config = dir.path().join("big.toml");
    std::fs::write(&config, "steps = 5\nmodules = 1000000000\n").unwrap();
    let ran = srmr(&["train", "--config", &path(&config), "--out", &out]);
    assert_eq!(ran.status, 2);
    assert!(ran.err.contains("big.toml:2: `modules`"), "{}", ran.err);
    refused(&["reproduce", "--threads", "100000"], "--threads");
    refused(
        &["train", "--set", "init_scale=1e308", "--out", &out],
        "1e308",
    );
    refused(
        &[
            "train",
            "--set",
            "incremental=\"by-module\"",
            "--set",
            "stage_episodes=100000000000",
            "--out",
            &out,
        ],
        "stage_episodes",
    );
    refused(&["eval", "--runs", "100000000000"], "--runs");
    refused(&["play", "--steps", "1099511627776"], "--steps");
    // A dotted key nested 30,000 deep overflowed the stack.
    let deep = format!("{}b=1", "a.".repeat(30_000));
    refused(
        &["train", "--set", &deep, "--out", &out],
        "no such config key",
    );
    assert!(leftovers(dir.path()).is_empty());
}

#[test]
fn policy_files_are_checked_and_named() {
    let _alone = common::alone();
    let dir = tempfile::tempdir().unwrap();
    let file = policy(dir.path(), "p.json", &[]);
    let text = std::fs::read_to_string(&file).unwrap();
    let edit = |name: &str, f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        f(&mut v);
        let p = dir.path().join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        path(&p)
    };
    // `test.steps = 2^40` reached `Vec::with_capacity`.
    let steps = edit("steps.json", &|v| {
        v["config"]["test"]["steps"] = 1099511627776u64.into()
    });
    refused(
        &["eval", "--policy", &steps],
        "steps.json:1: config: `test.steps`",
    );
    // `test.steps = 0` was blamed on a --steps flag that was not given.
    let zero = edit("zero.json", &|v| v["config"]["test"]["steps"] = 0.into());
    refused(
        &["eval", "--policy", &zero],
        "zero.json:1: config: `test.steps`",
    );
    let short = edit("short.json", &|v| {
        v["policies"][0]["theta"]
            .as_array_mut()
            .unwrap()
            .truncate(5)
    });
    refused(
        &["eval", "--policy", &short],
        "short.json:1: policy 0 has 5 parameters",
    );
    let none = edit("none.json", &|v| v["policies"] = serde_json::json!([]));
    refused(&["rules", &none], "none.json:1: 0 policies");
    // More parameters than any policy has are refused while reading.
    // Written as text: a JSON value tree this long would take 40 MB here.
    let marker = edit("long.json", &|v| {
        v["policies"][0]["theta"] = vec![0.5].into()
    });
    let zeros = format!("[{}0]", "0,".repeat(1_179_649));
    let long = std::fs::read_to_string(&marker)
        .unwrap()
        .replace("[0.5]", &zeros);
    std::fs::write(&marker, long).unwrap();
    refused(
        &["eval", "--policy", &marker],
        "long.json:1: not a policy file: more than 1179648",
    );
}

#[test]
fn rules_refuses_a_distributed_policy_with_too_few_policies() {
    let _alone = common::alone();
    let dir = tempfile::tempdir().unwrap();
    let file = policy(dir.path(), "d.json", &["--mode", "distributed"]);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    v["policies"].as_array_mut().unwrap().truncate(2);
    std::fs::write(&file, v.to_string()).unwrap();
    refused(
        &["rules", &path(&file)],
        "d.json:1: 2 policies, but a distributed config of 4 modules has 4",
    );
    // eval and play name the file when the robot does not fit the policies.
    let ok = policy(dir.path(), "e.json", &["--mode", "distributed"]);
    refused(
        &[
            "eval",
            "--policy",
            &path(&ok),
            "--modules",
            "6",
            "--runs",
            "1",
        ],
        "e.json: the policy file holds 4 distributed policies",
    );
}

/// A results directory of a one-experiment catalogue that keeps policies.
fn results() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let catalogue = catalogue_of(
        dir.path(),
        "id = \"mini\"\ntitle = \"t\"\npaper = \"p\"\nkeep_policies = true\n\n[base]\nmodules = 4\nepisodes = 20\nsteps = 5\n\n[[conditions]]\nname = \"GAPS\"\ntrials = 2\n\n[[tests]]\nname = \"T = 5\"\nsteps = 5\nruns = 2\n",
    );
    let ran = reproduce_tiny(&catalogue, &dir.path().join("out"));
    assert_eq!(ran.status, 0, "{}", ran.err);
    (dir, catalogue)
}

#[test]
fn trial_files_that_are_not_their_trial_are_skipped_and_named() {
    let _alone = common::alone();
    let (dir, catalogue) = results();
    let out = dir.path().join("out");
    let trials: Vec<_> = std::fs::read_dir(out.join("trials"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(trials.len(), 2);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&trials[0]).unwrap()).unwrap();
    // Each of these panicked `srmr report`.
    type Edit<'a> = (&'a str, &'a dyn Fn(&mut serde_json::Value));
    let edits: [Edit; 4] = [
        ("modules = 0", &|v| {
            v["policy"]["config"]["modules"] = 0.into()
        }),
        ("short theta", &|v| {
            v["policy"]["policies"][0]["theta"]
                .as_array_mut()
                .unwrap()
                .truncate(3)
        }),
        ("no policies", &|v| {
            v["policy"]["policies"] = serde_json::json!([])
        }),
        ("subject modules = 0", &|v| {
            v["subject"]["Learn"]["modules"] = 0.into()
        }),
    ];
    let original = v.clone();
    for (what, edit) in edits {
        v = original.clone();
        edit(&mut v);
        std::fs::write(&trials[0], v.to_string()).unwrap();
        let ran = srmr(&["report", &path(&out), "--catalogue", &path(&catalogue)]);
        assert_eq!(ran.status, 0, "{what}: {}", ran.err);
        assert!(
            ran.out.contains("1 trial files were skipped"),
            "{what}: {}",
            ran.out
        );
        let name = trials[0]
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        assert!(ran.out.contains(&name), "{what}: {}", ran.out);
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        assert!(report.contains("1 trial files were skipped"), "{what}");
    }
    // `reproduce` runs the invalid trial again, and says so.
    let ran = reproduce_tiny(&catalogue, &out);
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(ran.out.contains("ran again"), "{}", ran.out);
    assert!(!ran.out.contains("skipped"), "{}", ran.out);
    // Not even JSON.
    std::fs::write(&trials[1], "{\"srmr_version\": ").unwrap();
    let ran = srmr(&["report", &path(&out), "--catalogue", &path(&catalogue)]);
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(ran.out.contains("not a trial file"), "{}", ran.out);
}

#[test]
fn a_failing_run_replaces_no_output() {
    let _alone = common::alone();
    let dir = tempfile::tempdir().unwrap();
    let (out, curve, trace, svg) = (
        dir.path().join("out.json"),
        dir.path().join("c.csv"),
        dir.path().join("t.jsonl"),
        dir.path().join("f.svg"),
    );
    for p in [&out, &curve, &trace, &svg] {
        std::fs::write(p, "earlier").unwrap();
    }
    let before = snapshot(dir.path());
    // A curve path that is a folder: out.json was replaced, then the run failed.
    refused(
        &[
            "train",
            "--episodes",
            "2",
            "--out",
            &path(&out),
            "--curve",
            &path(dir.path()),
        ],
        "is a folder",
    );
    refused(
        &[
            "train",
            "--episodes",
            "2",
            "--out",
            &path(&out),
            "--curve",
            &path(&out),
        ],
        "name the same file",
    );
    // A GIF path that is a folder: the trace and SVG were replaced first.
    refused(
        &[
            "play",
            "--steps",
            "3",
            "--trace",
            &path(&trace),
            "--svg",
            &path(&svg),
            "--gif",
            &path(dir.path()),
        ],
        "is a folder",
    );
    refused(
        &[
            "play",
            "--trace",
            &path(&trace),
            "--shape",
            &path(&root().join("tests/shapes/floating.shape")),
        ],
        "floating.shape",
    );
    assert_eq!(snapshot(dir.path()), before);
    // And when all is well, every output is written.
    let ran = srmr(&[
        "train",
        "--quiet",
        "--episodes",
        "2",
        "--modules",
        "3",
        "--out",
        &path(&out),
        "--curve",
        &path(&curve),
    ]);
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert_ne!(std::fs::read(&out).unwrap(), b"earlier");
    assert_ne!(std::fs::read(&curve).unwrap(), b"earlier");
    assert!(leftovers(dir.path()).is_empty());
}

/// `n` modules in one column.
fn tower(dir: &Path, n: usize) -> String {
    let p = dir.join(format!("tower{n}.shape"));
    std::fs::write(&p, "#\n".repeat(n)).unwrap();
    path(&p)
}

#[test]
fn robots_of_100000_modules_load_play_and_inspect() {
    let _alone = common::alone();
    let dir = tempfile::tempdir().unwrap();
    // A 4,000-module tower took 24 s to inspect (a whole-grid vector per module).
    let started = std::time::Instant::now();
    let ran = srmr(&["inspect", &tower(dir.path(), 4_000), "--json"]);
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(started.elapsed().as_secs() < 5, "{:?}", started.elapsed());
    let tall = tower(dir.path(), 100_000);
    let (ran, peak) = peak_during(|| srmr(&["inspect", &tall, "--json"]));
    assert_eq!(ran.status, 0, "{}", ran.err);
    let v: serde_json::Value = serde_json::from_str(&ran.out).unwrap();
    assert_eq!(v["modules"].as_array().unwrap().len(), 100_000);
    assert!(peak < 400 * MB, "inspect held {} MB", peak / MB);
    let (ran, peak) = peak_during(|| srmr(&["play", "--shape", &tall, "--steps", "3"]));
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(peak < 200 * MB, "play held {} MB", peak / MB);
    let block = dir.path().join("block.shape");
    std::fs::write(&block, format!("{}\n", "#".repeat(400)).repeat(250)).unwrap();
    let ran = srmr(&["inspect", &path(&block)]);
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(ran.out.contains("100000 modules"));
    let (ran, peak) = peak_during(|| srmr(&["play", "--modules", "100000", "--steps", "3"]));
    assert_eq!(ran.status, 0, "{}", ran.err);
    assert!(peak < 64 * MB, "play held {} MB", peak / MB);
}

#[test]
fn oversized_files_are_refused_before_they_are_read() {
    let _alone = common::alone();
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(2 << 20).unwrap();
    let out = path(&dir.path().join("p.json"));
    refused(
        &["train", "--config", &path(&big), "--out", &out],
        "big.toml:1: the file is larger than 1 MiB",
    );
    let rules = dir.path().join("big.rules");
    std::fs::copy(&big, &rules).unwrap();
    refused(&["play", "--rules", &path(&rules)], "big.rules:1:");
    refused(&["play", "--shape", &path(dir.path())], "is a directory");
    let bad = dir.path().join("bad.shape");
    std::fs::write(&bad, b"##\n\xff#\n").unwrap();
    refused(&["play", "--shape", &path(&bad)], "bad.shape:2: not UTF-8");
}
