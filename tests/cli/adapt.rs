//! `srmr adapt` as a user runs it: outputs, determinism at any thread
//! count, a keep arm that is `srmr train` without changes, and changes the
//! robot cannot take refused before the run (exit 2, naming the event).

use assert_cmd::Command;
use serde_json::Value;
use std::path::Path;

fn srmr() -> Command {
    Command::cargo_bin("srmr").unwrap()
}

/// Writes `config` and runs `srmr adapt` on it into `out`.
fn adapt(dir: &Path, config: &str, out: &str, extra: &[&str]) -> std::process::Output {
    let file = dir.join(format!("{out}.toml"));
    std::fs::write(&file, config).unwrap();
    srmr()
        .current_dir(dir)
        .args(["adapt", "--quiet", file.to_str().unwrap(), "--out", out])
        .args(extra)
        .output()
        .unwrap()
}

const SMALL: &str =
    "modules = 8\nsteps = 20\nepisodes = 600\nmode = \"distributed\"\n[adapt]\nsmooth = 50\n";

fn json(dir: &Path, out: &str) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join(out).join("adapt.json")).unwrap()).unwrap()
}

#[test]
fn every_change_is_measured_the_same_at_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let config = format!(
        "{SMALL}[[change]]\nepisode = 200\nfail = 2\n[[change]]\nepisode = 300\nterrain = \"step:height=1\"\n[[change]]\nepisode = 400\nadd = 2\n[[change]]\nepisode = 500\nremove = [9]\n"
    );
    for (out, threads) in [("one", "1"), ("two", "2")] {
        let o = adapt(
            dir.path(),
            &config,
            out,
            &["--threads", threads, "--seed", "5"],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let table = String::from_utf8_lossy(&o.stdout);
        assert_eq!(table.matches("| 3 `remove`").count(), 1, "{table}");
    }
    let read = |out: &str, f: &str| std::fs::read(dir.path().join(out).join(f)).unwrap();
    // Films around each change: the last before, the first after, the
    // last of its span (the next change's start or the end).
    let films = [
        "film-199.svg",
        "film-200.svg",
        "film-299.svg",
        "film-300.svg",
        "film-599.svg",
    ];
    for f in ["adapt.json", "adapt.md", "curves.svg"]
        .iter()
        .chain(&films)
    {
        assert_eq!(read("one", f), read("two", f), "{f}");
    }
    assert!(String::from_utf8(read("one", "adapt.md"))
        .unwrap()
        .contains("![episode 200](film-200.svg)"));
    let run = json(dir.path(), "one");
    assert_eq!(run["seed"], 5);
    assert_eq!(run["change"].as_array().unwrap().len(), 4);
    assert_eq!(run["keep"]["rewards"].as_array().unwrap().len(), 600);
    let measures = run["measures"].as_array().unwrap();
    assert_eq!(measures[2]["kind"], "add");
    assert_eq!(measures[2]["until"], 500);
    assert_eq!(run["scratch"][3]["from"], 500);
}

#[test]
fn without_changes_the_keep_arm_learns_as_train_does() {
    let dir = tempfile::tempdir().unwrap();
    let o = adapt(dir.path(), SMALL, "none", &["--seed", "3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = srmr()
        .current_dir(dir.path())
        .args(["train", "--quiet", "--config", "none.toml", "--seed", "3"])
        .output()
        .unwrap();
    // `srmr train` refuses the [adapt] table: the same config without it.
    assert!(!t.status.success());
    std::fs::write(
        dir.path().join("plain.toml"),
        SMALL.split("[adapt]").next().unwrap(),
    )
    .unwrap();
    let t = srmr()
        .current_dir(dir.path())
        .args([
            "train",
            "--quiet",
            "--config",
            "plain.toml",
            "--seed",
            "3",
            "--out",
            "p.json",
        ])
        .output()
        .unwrap();
    assert!(t.status.success(), "{}", String::from_utf8_lossy(&t.stderr));
    let csv = std::fs::read_to_string(dir.path().join("p.curve.csv")).unwrap();
    let train: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    let keep: Vec<f64> = json(dir.path(), "none")["keep"]["rewards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(keep, train);
}

#[test]
fn a_change_the_robot_cannot_take_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("kept")).unwrap();
    std::fs::write(dir.path().join("kept/adapt.md"), "earlier").unwrap();
    for (change, line, says) in [
        ("episode = 200\nremove = [0, 1, 2, 3]", 7, "valid robot"),
        ("episode = 200\nfail = [8]", 7, "no module 8"),
        ("episode = 200\nobstacles = [[0, 0]]", 7, "on a module"),
        ("episode = 200\nfail = 1\nadd = 1", 7, "fail, add"),
        ("episode = 20\nfail = 1", 7, "adapt.smooth"),
        ("episode = 200\nterrain = \"hill\"", 7, "unknown terrain"),
        (
            "episode = 200\nexplode = true",
            9,
            "unknown field `explode`",
        ),
    ] {
        let o = adapt(
            dir.path(),
            &format!("{SMALL}[[change]]\n{change}\n"),
            "kept",
            &[],
        );
        assert_eq!(o.status.code(), Some(2), "{change}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(&format!("kept.toml:{line}")),
            "{change}: {err}"
        );
        assert!(err.contains(says), "{change}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let o = adapt(
        dir.path(),
        &format!("{SMALL}regime = \"sometimes\"\n"),
        "kept",
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("kept.toml:7"));
    let o = adapt(dir.path(), "learner = \"sarsa\"\n", "kept", &[]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("GAPS"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("kept/adapt.md")).unwrap(),
        "earlier",
        "earlier results stay"
    );
}

#[test]
fn a_long_run_learned_offline_fails_its_modules_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let config = "modules = 8\nsteps = 20\nepisodes = 200\n[adapt]\nregime = \"long-run\"\noffline = 300\nsmooth = 50\n[[change]]\nstep = 2000\nfail = 2\n";
    let o = adapt(dir.path(), config, "long", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = json(dir.path(), "long");
    assert_eq!(run["keep"]["made"][0], 100);
    assert_eq!(run["adapt"]["regime"], "long-run");
    let bad = adapt(dir.path(), &config.replace("2000", "2010"), "long2", &[]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("multiple of the window"));
}

#[test]
fn the_shipped_examples_are_valid_plans() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/adapt");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let o = srmr()
            .args(["adapt", "--check", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(String::from_utf8_lossy(&o.stdout).contains("change 0 at"));
        n += 1;
    }
    assert!(n >= 6);
}
