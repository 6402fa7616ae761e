//! The viewer of a robot of sliding cubes: every endpoint, valid and
//! invalid, a refusal leaving the session as it was; stepping equal to
//! `srmr play`'s run of a 3D policy (`srmr_learn::run_cubes`).

use serde_json::Value;
use srmr_cubes::{Episode, Robot, Uniform};
use srmr_lattice::{stream, Task, TurnOrder};
use srmr_learn::{run_cubes, train_cubes, CubePolicyFile, LearnConfig, Mode};
use srmr_view::{CubeApp, CubeLoaded};

mod common;
use common::{json, ok};

fn policy_file(mode: Mode) -> CubePolicyFile {
    let config = LearnConfig {
        dimensions: 3,
        modules: 8,
        episodes: 60,
        mode,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let trained = train_cubes(&config, 3);
    CubePolicyFile::new(config, 3, &trained.policies)
}

fn app(loaded: CubeLoaded, seed: u64) -> CubeApp {
    CubeApp::new(Robot::block(8).unwrap(), Task::default(), 50, seed, loaded).unwrap()
}

/// Refused as a bad request (400), nothing changed.
fn refused(app: &mut CubeApp, method: &str, path: &str, body: &str, says: &str) {
    common::refused(app, method, path, body, 400, says);
}

fn cells(state: &Value) -> Vec<[i32; 3]> {
    serde_json::from_value(state["cells"].clone()).unwrap()
}

#[test]
fn stepping_is_srmr_play_of_a_3d_policy() {
    for mode in [Mode::Centralized, Mode::Distributed] {
        let file = policy_file(mode);
        for seed in [0, 5, 11] {
            let mut viewer = app(CubeLoaded::policy(&file, "p.json"), seed);
            // A turn, a step and the rest of the episode.
            ok(&mut viewer, "POST", "/api/step", r#"{"turns": 1}"#);
            ok(&mut viewer, "POST", "/api/step", r#"{"steps": 1}"#);
            let end = ok(&mut viewer, "POST", "/api/step", r#"{"steps": 100}"#);
            assert_eq!(end["over"], true);
            assert_eq!(end["t"], 50);
            let mut robot = Robot::block(8).unwrap();
            let episode = Episode {
                steps: 50,
                ..Episode::default()
            };
            let run = run_cubes(
                &file.policies(),
                &mut robot,
                &Task::default(),
                &episode,
                &mut stream(seed, 0),
                &mut (),
            );
            let want: Vec<[i32; 3]> = robot.cells().iter().map(|c| [c.x, c.y, c.z]).collect();
            assert_eq!(cells(&end), want, "{mode:?} seed {seed}");
            assert_eq!(end["reward"].as_f64().unwrap(), run.reward);
            assert_eq!(end["failed"], run.result.failed);
            let trace = String::from_utf8(viewer.handle("GET", "/api/trace", b"").body).unwrap();
            assert_eq!(trace.lines().count(), 1 + 50 * 8);
        }
    }
}

#[test]
fn the_random_controller_is_the_episode_run() {
    let mut viewer = app(CubeLoaded::random(), 4);
    let end = ok(&mut viewer, "POST", "/api/step", r#"{"steps": 50}"#);
    let mut robot = Robot::block(8).unwrap();
    let result = Episode::default().run(&mut robot, &mut Uniform, &mut stream(4, 0), &mut ());
    let want: Vec<[i32; 3]> = robot.cells().iter().map(|c| [c.x, c.y, c.z]).collect();
    assert_eq!(cells(&end), want);
    assert_eq!(end["reward"].as_f64().unwrap(), result.reward());
}

#[test]
fn state_picture_module_trace_and_shape() {
    let file = policy_file(Mode::Centralized);
    let mut viewer = app(CubeLoaded::policy(&file, "p.json"), 1);
    let s = ok(&mut viewer, "GET", "/api/state", "");
    assert_eq!(s["dimensions"], 3);
    assert_eq!(s["order"], "shuffled");
    assert!(s["svg"].as_str().unwrap().starts_with("<svg"));
    assert!(s["grid"].is_null());
    let m = ok(&mut viewer, "GET", "/api/module?index=7", "");
    let around: Vec<String> = serde_json::from_value(m["around"].clone()).unwrap();
    assert_eq!(around.len(), 27);
    assert_eq!(around[13], "self");
    // Module 7 sits at the top back East corner of the 2×2×2 block: it sees
    // its three face neighbours and the three edge cells between them; the
    // one corner module it does not observe.
    assert_eq!(around.iter().filter(|k| *k == "seen").count(), 6);
    assert_eq!(
        around.iter().filter(|k| *k == "seen").count() as u32,
        m["observation"].as_u64().unwrap().count_ones()
    );
    assert_eq!(around.iter().filter(|k| *k == "module").count(), 1);
    let p: Vec<f64> = serde_json::from_value(m["chooses"]["probabilities"].clone()).unwrap();
    assert_eq!(p.len(), 19);
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    assert_eq!(m["actions"].as_array().unwrap().len(), 19);
    let cell = &m["cell"];
    let by_cell = ok(
        &mut viewer,
        "GET",
        &format!("/api/module?x={}&y={}&z={}", cell[0], cell[1], cell[2]),
        "",
    );
    assert_eq!(by_cell, m);
    // The floor: a bottom module's cells below are solid ground.
    let bottom = ok(&mut viewer, "GET", "/api/module?index=0", "");
    assert!(bottom["around"].as_array().unwrap()[..9]
        .iter()
        .all(|k| k == "solid"));
    let shape = String::from_utf8(viewer.handle("GET", "/api/shape", b"").body).unwrap();
    let reread = srmr_cubes::CubeShape::parse(&shape, "downloaded").unwrap();
    assert_eq!(reread.robot().cells(), Robot::block(8).unwrap().cells());
    ok(&mut viewer, "POST", "/api/step", r#"{"turns": 3}"#);
    let trace = String::from_utf8(viewer.handle("GET", "/api/trace", b"").body).unwrap();
    let lines: Vec<Value> = trace
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[0]["cells"].as_array().unwrap().len(), 8);
    assert_eq!(lines[1]["from"].as_array().unwrap().len(), 3);
    // Reset with a seed starts again; the same seed, the same run.
    let again = ok(&mut viewer, "POST", "/api/reset", r#"{"seed": 1}"#);
    assert_eq!(again["t"], 0);
    assert_eq!(again["turns_taken"], 0);
}

#[test]
fn refusals_say_why_and_change_nothing() {
    let file = policy_file(Mode::Distributed);
    let mut viewer = app(CubeLoaded::policy(&file, "d.json"), 2);
    ok(&mut viewer, "POST", "/api/step", r#"{"turns": 5}"#);
    refused(
        &mut viewer,
        "POST",
        "/api/edit",
        r#"{"x": 0, "y": 0, "what": "module"}"#,
        "shape file",
    );
    refused(&mut viewer, "POST", "/api/train", "{}", "2D robots");
    refused(
        &mut viewer,
        "POST",
        "/api/reset",
        r#"{"order": "fixed"}"#,
        "shuffled",
    );
    refused(
        &mut viewer,
        "POST",
        "/api/reset",
        r#"{"steps": 0}"#,
        "steps must be",
    );
    refused(
        &mut viewer,
        "POST",
        "/api/step",
        r#"{"turns": 1, "steps": 1}"#,
        "not both",
    );
    refused(
        &mut viewer,
        "POST",
        "/api/step",
        r#"{"turn": 1}"#,
        "unknown field",
    );
    refused(&mut viewer, "GET", "/api/module?index=8", "", "no module 8");
    refused(&mut viewer, "GET", "/api/module?x=0&y=0", "", "x=X&y=Y&z=Z");
    refused(
        &mut viewer,
        "GET",
        "/api/module?x=9&y=9&z=9",
        "",
        "no module at",
    );
    refused(
        &mut viewer,
        "POST",
        "/api/controller",
        r#"{"kind": "hand"}"#,
        "rule sets",
    );
    refused(
        &mut viewer,
        "POST",
        "/api/controller",
        r#"{"kind": "learned"}"#,
        "2D robots",
    );
    refused(
        &mut viewer,
        "POST",
        "/api/controller",
        r#"{"kind": "policy"}"#,
        "`text`",
    );
    refused(
        &mut viewer,
        "POST",
        "/api/controller",
        r#"{"kind": "policy", "text": "{}", "name": "x.json"}"#,
        "x.json",
    );
    // A distributed policy of 8 modules on a robot of 12.
    let mut twelve = CubeApp::new(
        Robot::block(12).unwrap(),
        Task::default(),
        50,
        0,
        CubeLoaded::random(),
    )
    .unwrap();
    let text = file.to_json();
    let body = serde_json::json!({ "kind": "policy", "text": text }).to_string();
    refused(
        &mut twelve,
        "POST",
        "/api/controller",
        &body,
        "one per module",
    );
    assert!(CubeApp::new(
        Robot::block(12).unwrap(),
        Task::default(),
        50,
        0,
        CubeLoaded::policy(&file, "d.json")
    )
    .is_err());
    // Switching to random and back to the upload works.
    let s = ok(
        &mut viewer,
        "POST",
        "/api/controller",
        r#"{"kind": "random"}"#,
    );
    assert_eq!(s["controller"], "random");
    let s = ok(&mut viewer, "POST", "/api/controller", &body);
    assert_eq!(s["controller"], "upload");
    assert_eq!(viewer.handle("DELETE", "/api/state", b"").status, 405);
    assert_eq!(viewer.handle("GET", "/api/nothing", b"").status, 404);
    assert_eq!(
        json(&viewer.handle("GET", "/api/train", b""))["running"],
        false
    );
}

#[test]
fn turn_orders_other_than_shuffled_are_refused_at_reset_only() {
    let mut viewer = app(CubeLoaded::random(), 0);
    let s = ok(
        &mut viewer,
        "POST",
        "/api/reset",
        r#"{"order": "shuffled", "steps": 7}"#,
    );
    assert_eq!(s["steps"], 7);
    assert_eq!(TurnOrder::Shuffled.name(), s["order"]);
}
