//! `srmr export`: a trained policy to C files that compile strictly and
//! run; bad input refused with exit status 2, naming the file, and
//! nothing written. (The agreement of the C with Rust, observation by
//! observation and update by update, is tested in `crates/embed/tests`.)

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::Path;

fn srmr() -> Command {
    Command::cargo_bin("srmr").unwrap()
}

/// A policy file trained in `dir` with `extra` arguments.
fn train(dir: &Path, name: &str, extra: &[&str]) -> String {
    let out = dir.join(name).display().to_string();
    srmr()
        .args(["train", "--quiet", "--episodes", "20", "--steps", "10"])
        .args(["--modules", "4", "--out", &out])
        .args(extra)
        .assert()
        .success();
    out
}

/// Compiles `sources` in `dir` with the strict flags into `example` and
/// runs it; its output.
fn build_and_run(dir: &Path, sources: &[&str]) -> String {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let compiled = std::process::Command::new(&cc)
        .current_dir(dir)
        .args([
            "-std=c99",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .args(["-ffp-contract=off", "-o", "example"])
        .args(sources)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "this test compiles the exported C, but there is no C compiler `{cc}` on the \
                 PATH ({e}): install one (Debian: build-essential) or set CC"
            )
        });
    assert!(
        compiled.status.success(),
        "{}",
        String::from_utf8_lossy(&compiled.stderr)
    );
    let ran = std::process::Command::new(dir.join("example"))
        .output()
        .unwrap();
    assert!(ran.status.success());
    String::from_utf8(ran.stdout).unwrap()
}

#[test]
fn exports_a_modules_learner_that_compiles_and_runs() {
    let dir = tempfile::tempdir().unwrap();
    let policy = train(dir.path(), "p.json", &["--mode", "distributed"]);
    let c = dir.path().join("c");
    let c_arg = c.display().to_string();
    srmr()
        .args(["export", &policy, "--c", &c_arg, "--module", "3"])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("module 3's policy of")
                .and(predicate::str::contains("srmr_gaps.c"))
                .and(predicate::str::contains("policy tables 8,448 B"))
                .and(predicate::str::contains("RAM: learner 23,048 B")),
        );
    let mut names: Vec<String> = std::fs::read_dir(&c)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["example.c", "srmr_gaps.c", "srmr_gaps.h", "srmr_policy.h"]
    );
    let header = std::fs::read_to_string(c.join("srmr_gaps.h")).unwrap();
    assert!(header.contains("(module 3)"));
    let out = build_and_run(&c, &["example.c", "srmr_gaps.c"]);
    assert!(
        out.contains("greedy action") && out.contains("episode"),
        "{out}"
    );

    // Another module's policy gives other parameters; the same one, the same files.
    let other = dir.path().join("c0");
    let other_arg = other.display().to_string();
    srmr()
        .args(["export", &policy, "--c", &other_arg])
        .assert()
        .success();
    let theta = |d: &Path| {
        let text = std::fs::read_to_string(d.join("srmr_gaps.c")).unwrap();
        text[text.find("srmr_theta0").unwrap()..].to_string()
    };
    assert_ne!(theta(&c), theta(&other));
    srmr()
        .args(["export", &policy, "--c", &other_arg, "--module", "3"])
        .assert()
        .success();
    assert_eq!(theta(&c), theta(&other));
}

#[test]
fn log_linear_policies_get_their_tables_and_no_learner() {
    let dir = tempfile::tempdir().unwrap();
    let policy = train(dir.path(), "ll.json", &["--learner", "llgaps"]);
    let c = dir.path().join("c");
    srmr()
        .args(["export", &policy, "--c", c.to_str().unwrap()])
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "no learner: the policy is log-linear",
        ));
    assert!(c.join("srmr_policy.h").exists() && !c.join("srmr_gaps.c").exists());
    let out = build_and_run(&c, &["example.c"]);
    assert!(
        out.contains("greedy action") && !out.contains("episode"),
        "{out}"
    );
}

#[test]
fn bad_input_exits_2_naming_the_file_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("c");
    let c_arg = c.display().to_string();
    let not_policy = dir.path().join("notes.json");
    std::fs::write(&not_policy, "{\"hello\": 1}\n").unwrap();
    let not_policy = not_policy.display().to_string();
    srmr()
        .args(["export", &not_policy, "--c", &c_arg])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{not_policy}:1: not a policy file"
        )));
    srmr()
        .args(["export", "no/such/policy.json", "--c", &c_arg])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "no/such/policy.json:1: cannot read",
        ));

    let distributed = train(dir.path(), "d.json", &["--mode", "distributed"]);
    srmr()
        .args(["export", &distributed, "--c", &c_arg, "--module", "4"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{distributed}: module 4: the file has one policy per module, modules 0 to 3"
        )));
    let centralized = train(dir.path(), "one.json", &[]);
    srmr()
        .args(["export", &centralized, "--c", &c_arg, "--module", "1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{centralized}: module 1: a centralized policy file has one policy"
        )));
    assert!(!c.exists(), "nothing written for bad input");

    let file = dir.path().join("taken");
    std::fs::write(&file, "mine").unwrap();
    let file_arg = file.display().to_string();
    srmr()
        .args(["export", &centralized, "--c", &file_arg])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{file_arg}: exists and is not a folder"
        )));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}
