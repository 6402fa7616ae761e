//! 3D shape files (docs/cubes.md K11) on the command line: inspected as JSON
//! cell lists are, trained on (`--world`, `world.file`), tested and played
//! in; floating or disconnected robots, and 2D and 3D mixed, refused with
//! exit 2 and the file's line; 3D configs swept.

use assert_cmd::Command;
use serde_json::Value;
use std::path::Path;

fn srmr(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::cargo_bin("srmr")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn refused(o: &std::process::Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "{needle:?} not in {err}");
}

/// 3×2×2 on a plate of obstacles one cell high at x = 3.
const WORLD: &str = "z = 1\n###.\n###.\nz = 0\n###X\n###X\n";

#[test]
fn a_3d_shape_file_inspects_as_its_cell_list() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("w.shape"), WORLD).unwrap();
    let cells: Vec<[i32; 3]> = (0..2)
        .flat_map(|z| (0..2).flat_map(move |y| (0..3).map(move |x| [x, y, z])))
        .collect();
    let list = serde_json::json!({"cells": cells, "obstacles": [[3, 0, 0], [3, 1, 0]]});
    std::fs::write(d.join("w.json"), list.to_string()).unwrap();
    let a = srmr(d, &["inspect", "w.shape"]);
    let b = srmr(d, &["inspect", "w.json"]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
    let report: Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(report["modules"].as_array().unwrap().len(), 12);
}

#[test]
fn bad_3d_files_are_refused_with_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, text, needle) in [
        (
            "float.shape",
            "z = 1\n##\n",
            "float.shape:1: no module is grounded",
        ),
        (
            "apart.shape",
            "z = 0\n#\nz = 2\n#\n",
            "apart.shape:4: the robot is not face-connected",
        ),
        (
            "twice.shape",
            "z = 0\n#\nz = 0\n#\n",
            "twice.shape:3: layer z = 0 is given twice",
        ),
        (
            "lost.shape",
            "#\nz = 0\n#\n",
            "lost.shape:2: a layer header `z = ...` after rows of cells",
        ),
    ] {
        std::fs::write(d.join(name), text).unwrap();
        refused(&srmr(d, &["inspect", name]), needle);
        refused(&srmr(d, &["train", "--world", name, "--quiet"]), name);
    }
}

#[test]
fn a_3d_world_trains_tests_and_plays_and_mixing_models_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("w.shape"), WORLD).unwrap();
    std::fs::write(d.join("flat.shape"), "##\n##\n").unwrap();
    let t = srmr(
        d,
        &[
            "train",
            "--world",
            "w.shape",
            "--episodes",
            "200",
            "--out",
            "p.json",
            "--quiet",
        ],
    );
    assert!(t.status.success(), "{}", String::from_utf8_lossy(&t.stderr));
    let policy: Value = serde_json::from_slice(&std::fs::read(d.join("p.json")).unwrap()).unwrap();
    assert_eq!(policy["config"]["dimensions"], 3);
    assert_eq!(policy["config"]["modules"], 12);
    assert_eq!(
        policy["config"]["cubes"]["obstacles"],
        serde_json::json!([[3, 0, 0], [3, 1, 0]])
    );
    // The same trial from a config naming the file.
    std::fs::write(
        d.join("c.toml"),
        "episodes = 200\n[world]\nfile = \"w.shape\"\n",
    )
    .unwrap();
    let c = srmr(
        d,
        &["train", "--config", "c.toml", "--out", "q.json", "--quiet"],
    );
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let again: Value = serde_json::from_slice(&std::fs::read(d.join("q.json")).unwrap()).unwrap();
    assert_eq!(again["policies"], policy["policies"]);
    // Tested in its world by default, or in another 3D world.
    let e = srmr(d, &["eval", "--policy", "p.json", "--runs", "3", "--json"]);
    assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
    let e: Value = serde_json::from_slice(&e.stdout).unwrap();
    assert_eq!(e["modules"], 12);
    let p = srmr(
        d,
        &[
            "play", "--policy", "p.json", "--world", "w.shape", "--svg", "p.svg",
        ],
    );
    assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    // The world's obstacles are drawn with the cubes (grey, `Style::obstacle`).
    let svg = std::fs::read_to_string(d.join("p.svg")).unwrap();
    assert!(svg.contains("fill=\"#C4C4C4\""), "no obstacle in the strip");
    // A 3D policy in a 2D world, a 2D policy or controller in a 3D world.
    refused(
        &srmr(d, &["eval", "--policy", "p.json", "--world", "flat.shape"]),
        "give a 3D shape file",
    );
    // A 2D terrain generator is extruded across y.
    let step = srmr(
        d,
        &[
            "eval",
            "--policy",
            "p.json",
            "--world",
            "step:height=1",
            "--runs",
            "2",
        ],
    );
    assert!(
        step.status.success(),
        "{}",
        String::from_utf8_lossy(&step.stderr)
    );
    let two = srmr(
        d,
        &[
            "train",
            "--modules",
            "4",
            "--episodes",
            "20",
            "--out",
            "two.json",
            "--quiet",
        ],
    );
    assert!(two.status.success());
    refused(
        &srmr(d, &["eval", "--policy", "two.json", "--world", "w.shape"]),
        "w.shape:1: a layer header `z = ...`: this is a 3D shape file",
    );
    refused(
        &srmr(d, &["play", "--shape", "w.shape"]),
        "this is a 3D shape file",
    );
    // A 2D config with a 3D world, and a 3D world with a different size.
    refused(
        &srmr(
            d,
            &[
                "train",
                "--world",
                "w.shape",
                "--dimensions",
                "2",
                "--quiet",
            ],
        ),
        "dimensions",
    );
    refused(
        &srmr(
            d,
            &["train", "--world", "w.shape", "--modules", "8", "--quiet"],
        ),
        "12 modules, not 8",
    );
}

#[test]
fn a_3d_config_sweeps() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("s.toml"),
        "dimensions = 3\nmodules = 8\nepisodes = 100\nprescreen = true\n",
    )
    .unwrap();
    let args = [
        "sweep",
        "s.toml",
        "--grid",
        "alpha.start=0.003,0.01",
        "--trials",
        "2",
        "--out",
        "sw",
        "--quiet",
    ];
    let o = srmr(d, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(d.join("sw/report.md")).unwrap();
    assert!(
        report.contains("### Sensitivity to `alpha.start`"),
        "{report}"
    );
    assert_eq!(std::fs::read_dir(d.join("sw/trials")).unwrap().count(), 4);
    // Resumed: nothing runs again.
    let again = srmr(d, &args);
    assert!(String::from_utf8_lossy(&again.stdout).contains("0 trials run, 4 already there"));
}

#[test]
fn srmr_world_writes_an_extruded_3d_world_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let w = srmr(
        d,
        &[
            "world",
            "step:height=1,length=3",
            "--modules",
            "8",
            "--dimensions",
            "3",
            "--out",
            "s.shape",
        ],
    );
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    // 3 columns of the step, 22 rows across y (2 of the block and 10 on either side).
    assert!(String::from_utf8_lossy(&w.stdout).contains("(8 modules, 66 obstacle cells)"));
    let i = srmr(d, &["inspect", "s.shape"]);
    assert!(i.status.success(), "{}", String::from_utf8_lossy(&i.stderr));
    let report: Value = serde_json::from_slice(&i.stdout).unwrap();
    assert_eq!(report["modules"].as_array().unwrap().len(), 8);
    refused(&srmr(d, &["world", "cells", "--dimensions", "3"]), "world");
}
