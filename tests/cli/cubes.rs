//! `srmr inspect` on JSON cell lists: 3D robots (docs/cubes.md) and 2D
//! ones, and bad lists refused with exit 2.

use assert_cmd::Command;
use serde_json::{json, Value};

fn inspect(list: &str) -> std::process::Output {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.json");
    std::fs::write(&path, list).unwrap();
    Command::cargo_bin("srmr")
        .unwrap()
        .args(["inspect", path.to_str().unwrap(), "--json"])
        .output()
        .unwrap()
}

fn report(list: &str) -> Value {
    let o = inspect(list);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn a_pair_of_cubes_sees_each_other_and_rolls_over() {
    let r = report(r#"{"cells": [[0, 0, 0], [1, 0, 0]]}"#);
    assert_eq!(
        r["modules"][0],
        json!({"cell": [0, 0, 0], "seen": [[1, 0, 0]], "moves": [[1, 1, 0], [1, -1, 0], [1, 0, 1]]})
    );
    assert_eq!(
        r["modules"][1]["moves"],
        json!([[0, 1, 0], [0, -1, 0], [0, 0, 1]])
    );
}

#[test]
fn an_edge_neighbour_is_seen_through_a_face_neighbour_only() {
    // (1, 0, 1) touches the mover's edge; seen through (1, 0, 0) only.
    let r = report(r#"{"cells": [[0, 0, 0], [1, 0, 0], [1, 0, 1]]}"#);
    assert_eq!(r["modules"][0]["seen"], json!([[1, 0, 0], [1, 0, 1]]));
    let alone = report(
        r#"{"cells": [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 1, 1], [1, 0, 1], [2, 0, 1], [2, 0, 0]]}"#,
    );
    let seen = &alone["modules"][0]["seen"];
    assert!(
        !seen.as_array().unwrap().contains(&json!([1, 0, 1])),
        "{seen}"
    );
}

#[test]
fn a_2d_list_reports_in_the_plane() {
    let r = report(r#"{"cells": [[0, 0], [1, 0]]}"#);
    assert_eq!(
        r["modules"][0],
        json!({"cell": [0, 0], "seen": [[1, 0]], "moves": [[1, 1]]})
    );
}

#[test]
fn bad_lists_are_refused_with_a_reason() {
    for (list, says) in [
        (r#"{"cells": [[0, 0, 1]]}"#, "grounded"),
        (r#"{"cells": [[0, 0, 0], [2, 0, 0]]}"#, "face-connected"),
        (r#"{"cells": [[0, 0, 0], [1, 0]]}"#, "every cell"),
        (
            r#"{"cells": [[0, 0, 0]], "obstacles": [[0, 0, 0]]}"#,
            "obstacle",
        ),
        (r#"{"cells": [[0, 0, 0]], "colour": 1}"#, "unknown field"),
        (r#"{"cells": [[0, 0, 0]"#, "robot.json:1"),
    ] {
        let o = inspect(list);
        assert_eq!(o.status.code(), Some(2), "{list}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{list}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

fn srmr(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::cargo_bin("srmr")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

/// A 3D policy of 4 cubes after 50 episodes, as `d/c.json`.
fn small_policy(d: &std::path::Path) {
    let args = [
        "train",
        "--dimensions",
        "3",
        "--modules",
        "4",
        "--episodes",
        "50",
        "--quiet",
        "--out",
        "c.json",
    ];
    assert!(srmr(d, &args).status.success());
}

#[test]
fn train_and_eval_in_three_dimensions() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let train = |out: &str| {
        srmr(
            d,
            &[
                "train",
                "--dimensions",
                "3",
                "--modules",
                "8",
                "--episodes",
                "3000",
                "--quiet",
                "--out",
                out,
            ],
        )
    };
    let o = train("a.json");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("8 cubes (3D)"));
    assert!(train("b.json").status.success());
    let read = |f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(read("a.json"), read("b.json"), "same seed, same file");
    assert_eq!(read("a.curve.csv"), read("b.curve.csv"));
    let file: Value = serde_json::from_slice(&read("a.json")).unwrap();
    assert_eq!(file["config"]["dimensions"], 3);
    assert_eq!(
        file["policies"][0]["rows"][0][1].as_array().unwrap().len(),
        19
    );
    let e = srmr(d, &["eval", "--policy", "a.json", "--runs", "20", "--json"]);
    assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
    let report: Value = serde_json::from_slice(&e.stdout).unwrap();
    assert_eq!(report["modules"], 8);
    assert_eq!(report["rewards"].as_array().unwrap().len(), 20);
    // Refused: a 3D config with what 3D does not have yet, a 2D option on a 3D policy.
    let bad = srmr(
        d,
        &[
            "train",
            "--dimensions",
            "3",
            "--set",
            "observation=extended",
            "--quiet",
        ],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("dimensions"));
    let bad = srmr(d, &["eval", "--policy", "a.json", "--order", "fixed"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("2D"));
    let bad = srmr(d, &["train", "--dimensions", "4", "--quiet"]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("2 or 3"));
}

#[test]
fn a_3d_policy_plays_as_a_film_and_the_2d_commands_refuse_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    small_policy(d);
    for args in [
        &["rules", "c.json"][..],
        &["export", "c.json", "--c", "out"],
    ] {
        let o = srmr(d, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("a 3D policy"),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // `play` draws a 3D run as a cube film strip.
    let o = srmr(
        d,
        &[
            "play", "--policy", "c.json", "--svg", "f.svg", "--frames", "0,25,50",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(d.join("f.svg")).unwrap();
    assert_eq!(svg.matches("t = ").count(), 3);
    let o = srmr(d, &["play", "--policy", "c.json", "--show"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no --show"));
    // The trace: every turn starts where its module is, a turn per module
    // per step, and the same seed writes the same trace (with or without --svg).
    let o = srmr(
        d,
        &[
            "play", "--policy", "c.json", "--svg", "g.svg", "--frames", "50", "--trace", "t.jsonl",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(d.join("t.jsonl")).unwrap();
    let mut lines = text
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap());
    let mut cells = lines.next().unwrap()["cells"].as_array().unwrap().clone();
    let mut turns = 0;
    for turn in lines {
        let k = turn["module"].as_u64().unwrap() as usize;
        assert_eq!(turn["from"], cells[k]);
        cells[k] = turn["to"].clone();
        turns += 1;
    }
    assert_eq!(turns, 50 * cells.len());
    let again = srmr(d, &["play", "--policy", "c.json", "--trace", "u.jsonl"]);
    assert!(again.status.success());
    assert_eq!(text, std::fs::read_to_string(d.join("u.jsonl")).unwrap());
}

#[test]
fn a_3d_run_is_animated_and_bad_outputs_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    small_policy(d);
    let play = |extra: &[&str]| {
        let mut args = vec!["play", "--policy", "c.json", "--steps", "12"];
        args.extend_from_slice(extra);
        srmr(d, &args)
    };
    let o = play(&["--gif", "run.gif", "--svg", "run.svg"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // One GIF frame per step and the start, all one size.
    let file = std::fs::File::open(d.join("run.gif")).unwrap();
    let mut decoder = gif::DecodeOptions::new().read_info(file).unwrap();
    let mut count = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        count += 1;
    }
    assert_eq!(count, 13);
    // The strip keeps its six evenly spaced frames beside the animation.
    let svg = std::fs::read_to_string(d.join("run.svg")).unwrap();
    assert_eq!(svg.matches("t = ").count(), 6);
    // Same seed, same pictures.
    let first = std::fs::read(d.join("run.gif")).unwrap();
    assert!(play(&["--gif", "run.gif"]).status.success());
    assert_eq!(std::fs::read(d.join("run.gif")).unwrap(), first);
    for bad in [
        &["--gif", "no-such-dir/run.gif"][..],
        &["--gif", "x.gif", "--svg", "x.gif"],
        &["--gif", "y.gif", "--svg", "no-such-dir/y.svg"],
        &["--gif", "z.gif", "--frames", "13"],
    ] {
        let o = play(bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(!String::from_utf8_lossy(&o.stderr).is_empty(), "{bad:?}");
    }
    let mut left: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["c.curve.csv", "c.json", "run.gif", "run.svg"]);
}

#[test]
fn what_runs_2d_only_refuses_a_3d_config_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("a.toml"),
        "dimensions = 3\nmodules = 8\n[[change]]\nepisode = 5000\nfail = 1\n",
    )
    .unwrap();
    let o = srmr(d, &["adapt", "a.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("2D trials only"));
    std::fs::create_dir(d.join("cat")).unwrap();
    std::fs::write(
        d.join("cat/x.toml"),
        "id = \"x\"\ntitle = \"t\"\npaper = \"p\"\nview = \"films\"\n[[conditions]]\nname = \"a\"\ndimensions = 3\n",
    )
    .unwrap();
    let o = srmr(
        d,
        &[
            "reproduce",
            "--catalogue",
            "cat",
            "--scale",
            "tiny",
            "--out",
            "r",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    // The catalogue runs 3D conditions, with the table view only so far.
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("x.toml:7"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("table view"));
}

#[test]
fn the_catalogue_draws_3d_test_runs_stuck_and_good() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("cat")).unwrap();
    let paper = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/experiments/paper-results.toml"
    );
    std::fs::copy(paper, d.join("cat/paper-results.toml")).unwrap();
    std::fs::write(
        d.join("cat/c.toml"),
        "id = \"c\"\ntitle = \"t\"\npaper = \"p\"\n[base]\ndimensions = 3\n[[conditions]]\nname = \"GAPS\"\nmodules = 8\n[[conditions]]\nname = \"random\"\ncontroller = \"random\"\nmodules = 8\n",
    )
    .unwrap();
    let reproduce = || {
        srmr(
            d,
            &[
                "reproduce",
                "--catalogue",
                "cat",
                "--scale",
                "tiny",
                "--out",
                "r",
                "--quiet",
            ],
        )
    };
    let o = reproduce();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(d.join("r/report.md")).unwrap();
    // Every picture the report links is there, as SVG and PNG.
    let links: Vec<&str> = report
        .split("](")
        .skip(1)
        .map(|s| s.split(')').next().unwrap())
        .filter(|s| s.ends_with("-stuck.svg") || s.ends_with("-good.svg"))
        .collect();
    assert!(links.iter().any(|l| l.starts_with("c-gaps")), "{report}");
    assert!(links.iter().any(|l| l.starts_with("c-random")), "{report}");
    for l in &links {
        let svg = std::fs::read_to_string(d.join("r").join(l)).unwrap();
        assert_eq!(svg.matches("t = ").count(), 6, "{l}");
        assert!(d.join("r").join(l.replace(".svg", ".png")).is_file(), "{l}");
    }
    // The frames are kept with the trial, so a second report draws the same.
    let first = std::fs::read(d.join("r").join(links[0])).unwrap();
    let o = reproduce();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("0 trials run"));
    assert_eq!(std::fs::read(d.join("r").join(links[0])).unwrap(), first);
    // A 3D trial file without its films does not count: it is run again.
    let trial = std::fs::read_dir(d.join("r/trials"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .min()
        .unwrap();
    let mut record: Value = serde_json::from_slice(&std::fs::read(&trial).unwrap()).unwrap();
    assert!(record["films"].as_object().is_some_and(|f| !f.is_empty()));
    record.as_object_mut().unwrap().remove("films");
    std::fs::write(&trial, serde_json::to_vec(&record).unwrap()).unwrap();
    let o = reproduce();
    assert!(o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("1 trials run"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}
