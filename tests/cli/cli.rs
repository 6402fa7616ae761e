//! The `srmr` command line, as a user runs it.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::Path;

fn srmr() -> Command {
    Command::cargo_bin("srmr").unwrap()
}

fn shape(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/shapes")
        .join(name)
        .display()
        .to_string()
}

fn json(out: &[u8]) -> Value {
    serde_json::from_slice(out).expect("valid JSON")
}

#[test]
fn inspect_json_figure_4d() {
    // Module at (1, 1) with S, SW, E and SE: executable {NE, W}.
    let out = srmr()
        .args(["inspect", &shape("figure4d.shape"), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v = json(&out.stdout);
    let modules = v["modules"].as_array().unwrap();
    assert_eq!(modules.len(), 5);
    let m = modules
        .iter()
        .find(|m| m["cell"] == serde_json::json!([1, 1]))
        .unwrap();
    assert_eq!(m["observation"], 60); // E, SE, S, SW
    assert_eq!(m["executable"], serde_json::json!(["NE", "W"]));
    assert_eq!(m["prescreened"], serde_json::json!(["NOP", "NE", "W"]));
    for m in modules {
        let pre = m["prescreened"].as_array().unwrap();
        assert_eq!(pre[0], "NOP");
        assert!(!m["executable"]
            .as_array()
            .unwrap()
            .contains(&Value::from("NOP")));
    }
}

#[test]
fn inspect_json_has_exactly_the_documented_keys() {
    let out = srmr()
        .args(["inspect", &shape("t.shape"), "--json"])
        .output()
        .unwrap();
    let v = json(&out.stdout);
    assert_eq!(v.as_object().unwrap().len(), 1);
    for m in v["modules"].as_array().unwrap() {
        let mut keys: Vec<&str> = m.as_object().unwrap().keys().map(String::as_str).collect();
        keys.sort();
        assert_eq!(keys, ["cell", "executable", "observation", "prescreened"]);
    }
}

#[test]
fn inspect_plain_draws_the_shape() {
    srmr()
        .args(["inspect", &shape("t.shape")])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("4 modules").and(predicate::str::contains("pre-screened")),
        );
}

#[test]
fn bad_shapes_are_refused_with_file_and_line() {
    for (file, line, what) in [
        ("bad-char.shape", 2, "unexpected character 'x'"),
        ("empty.shape", 1, "no modules"),
        ("disconnected.shape", 1, "not 4-connected"),
        ("floating.shape", 2, "no module on the bottom row"),
    ] {
        let path = shape(file);
        for cmd in [
            vec!["inspect", path.as_str()],
            vec!["play", "--shape", path.as_str()],
        ] {
            srmr().args(&cmd).assert().code(2).stderr(
                predicate::str::contains(format!("{path}:{line}: "))
                    .and(predicate::str::contains(what)),
            );
        }
    }
    srmr()
        .args(["inspect", "no/such/file.shape"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "no/such/file.shape:1: cannot read",
        ));
}

#[test]
fn play_prints_the_reward() {
    srmr()
        .args([
            "play",
            "--controller",
            "hand",
            "--modules",
            "15",
            "--steps",
            "20",
            "--seed",
            "3",
        ])
        .assert()
        .success()
        .stdout(predicate::str::starts_with("reward "));
}

#[test]
fn play_is_deterministic_and_seed_dependent() {
    let run = |seed: &str| {
        srmr()
            .args([
                "play",
                "--controller",
                "random",
                "--steps",
                "30",
                "--seed",
                seed,
            ])
            .output()
            .unwrap()
            .stdout
    };
    assert_eq!(run("5"), run("5"));
    let traces: Vec<_> = (0..4).map(|s| run(&s.to_string())).collect();
    assert!(traces.windows(2).any(|w| w[0] != w[1]));
}

#[test]
fn unknown_controller_and_bad_values_exit_2() {
    srmr()
        .args(["play", "--controller", "clever"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("unknown controller"));
    srmr()
        .args(["play", "--order", "sideways"])
        .assert()
        .code(2);
    srmr().args(["play", "--modules", "0"]).assert().code(2);
    srmr()
        .args(["play", "--frames", "0,99", "--steps", "10", "--show"])
        .assert()
        .code(2);
    srmr()
        .args(["play", "--svg", "no/such/dir/x.svg"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("does not exist"));
}

#[test]
fn bad_rule_files_are_refused_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.rules");
    std::fs::write(&path, "// up\n? . #\n. @ #  -> UP\n? ? ?\n").unwrap();
    srmr()
        .args(["play", "--rules", path.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{}:3: unknown action `UP`",
            path.display()
        )));
}

#[test]
fn trace_replays_to_the_final_reward() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("run.jsonl");
    let out = srmr()
        .args([
            "play",
            "--controller",
            "random",
            "--modules",
            "6",
            "--steps",
            "40",
            "--seed",
            "9",
        ])
        .args(["--order", "random", "--trace", trace.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap());
    let first = lines.next().unwrap();
    let mut cells: Vec<(i64, i64)> = first["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c[0].as_i64().unwrap(), c[1].as_i64().unwrap()))
        .collect();
    let start = cells.clone();
    let mut turns = 0;
    let mut last_t = 0;
    for turn in lines {
        let m = turn["module"].as_u64().unwrap() as usize;
        let from = (
            turn["from"][0].as_i64().unwrap(),
            turn["from"][1].as_i64().unwrap(),
        );
        let to = (
            turn["to"][0].as_i64().unwrap(),
            turn["to"][1].as_i64().unwrap(),
        );
        assert_eq!(cells[m], from, "turn {turns} starts where the module is");
        assert!(turn["t"].as_u64().unwrap() >= last_t);
        last_t = turn["t"].as_u64().unwrap();
        assert!(srmr_lattice::Action::from_name(turn["action"].as_str().unwrap()).is_some());
        if turn["action"] == "NOP" {
            assert_eq!(from, to);
        }
        cells[m] = to;
        turns += 1;
    }
    assert_eq!(turns, 6 * 40);
    let reward: f64 = cells
        .iter()
        .zip(&start)
        .map(|(c, s)| (c.0 - s.0) as f64)
        .sum::<f64>()
        / 6.0;
    let printed: f64 = String::from_utf8(out.stdout)
        .unwrap()
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((reward - printed).abs() < 1e-3, "{reward} vs {printed}");
}

#[test]
fn play_writes_svg_and_gif_and_show_prints_frames() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("strip.svg");
    let gif = dir.path().join("run.gif");
    srmr()
        .args(["play", "--steps", "12", "--show", "--frames", "0,6,12"])
        .args([
            "--svg",
            svg.to_str().unwrap(),
            "--gif",
            gif.to_str().unwrap(),
        ])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("t = 0\n")
                .and(predicate::str::contains("t = 12\n"))
                .and(predicate::str::contains("t = 6\n")),
        );
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(svg.contains("<svg") && svg.contains("t = 12"));
    assert_eq!(&std::fs::read(gif).unwrap()[..6], b"GIF89a");
}

#[test]
fn failed_run_leaves_earlier_results_intact() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("run.jsonl");
    std::fs::write(&trace, "earlier\n").unwrap();
    srmr()
        .args([
            "play",
            "--shape",
            &shape("floating.shape"),
            "--trace",
            trace.to_str().unwrap(),
        ])
        .assert()
        .code(2);
    assert_eq!(std::fs::read_to_string(&trace).unwrap(), "earlier\n");
}

#[test]
fn eval_json_reports_mean_and_sd() {
    let out = srmr()
        .args([
            "eval",
            "--controller",
            "hand",
            "--runs",
            "8",
            "--steps",
            "20",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v = json(&out.stdout);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 8);
    let mean = runs
        .iter()
        .map(|r| r["reward"].as_f64().unwrap())
        .sum::<f64>()
        / 8.0;
    assert!((mean - v["mean_reward"].as_f64().unwrap()).abs() < 1e-9);
    assert!(v["sd_reward"].as_f64().unwrap() >= 0.0);
}
