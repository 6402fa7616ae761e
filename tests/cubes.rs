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
