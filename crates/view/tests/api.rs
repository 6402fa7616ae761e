//! Every endpoint of the viewer's API, valid and invalid: a refused request
//! answers with a clear error and leaves the session as it was.

use serde_json::Value;
use srmr_control::Uniform;
use srmr_lattice::{stream, Cell, Episode, Robot, TurnOrder, World};
use srmr_learn::AnyController;
use srmr_view::{App, Loaded};

mod common;
use common::{ok, refused};

fn app(modules: usize, controller: &str) -> App {
    let world = World::flat(Robot::block(modules).unwrap());
    App::new(
        world,
        Episode::default(),
        7,
        Loaded::builtin(controller).unwrap(),
    )
    .unwrap()
}

fn cells(state: &Value) -> Vec<Cell> {
    state["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| Cell::new(c[0].as_i64().unwrap() as i32, c[1].as_i64().unwrap() as i32))
        .collect()
}

#[test]
fn stepping_is_srmr_play_turn_for_turn() {
    for (controller, any) in [
        (
            "hand",
            AnyController::Rules(srmr_control::builtin("hand").unwrap()),
        ),
        ("random", AnyController::Random(Uniform)),
    ] {
        for seed in [0, 7, 42] {
            let mut view = app(15, controller);
            ok(
                &mut view,
                "POST",
                "/api/reset",
                &format!(r#"{{"seed": {seed}}}"#),
            );
            // A few single turns, then whole steps to the end.
            for _ in 0..20 {
                ok(&mut view, "POST", "/api/step", r#"{"turns": 1}"#);
            }
            let state = ok(&mut view, "POST", "/api/step", r#"{"steps": 60}"#);
            assert_eq!(
                (state["t"].as_u64(), state["over"].as_bool()),
                (Some(50), Some(true))
            );
            let mut robot = Robot::block(15).unwrap();
            let mut c = any.clone();
            let ran = Episode::default().run(&mut robot, &mut c, &mut stream(seed, 0), &mut ());
            assert_eq!(cells(&state), robot.cells(), "{controller} seed {seed}");
            assert!((state["reward"].as_f64().unwrap() - ran.reward()).abs() < 1e-12);
            let trace = String::from_utf8(view.handle("GET", "/api/trace", b"").body).unwrap();
            assert_eq!(trace.lines().count(), 1 + 50 * 15);
        }
    }
}

#[test]
fn state_and_step() {
    let mut view = app(6, "hand");
    let s = ok(&mut view, "GET", "/api/state", "");
    assert_eq!(
        (s["t"].as_u64(), s["turn"].as_u64(), s["modules"].as_u64()),
        (Some(0), Some(0), Some(6))
    );
    assert!(s["svg"].as_str().unwrap().starts_with("<svg"));
    assert!(s["grid"]["cell"].as_i64().unwrap() > 0);
    let s = ok(&mut view, "POST", "/api/step", "");
    assert_eq!((s["t"].as_u64(), s["turn"].as_u64()), (Some(0), Some(1)));
    let s = ok(&mut view, "POST", "/api/step", r#"{"steps": 1}"#);
    assert_eq!((s["t"].as_u64(), s["turn"].as_u64()), (Some(1), Some(0)));
    refused(
        &mut view,
        "POST",
        "/api/step",
        r#"{"turns": -1}"#,
        400,
        "request body",
    );
    refused(
        &mut view,
        "POST",
        "/api/step",
        r#"{"turns": 1, "steps": 1}"#,
        400,
        "not both",
    );
    refused(
        &mut view,
        "POST",
        "/api/step",
        r#"{"turns": 99999999}"#,
        400,
        "at most",
    );
    refused(
        &mut view,
        "POST",
        "/api/step",
        r#"{"jump": 1}"#,
        400,
        "unknown field",
    );
    refused(
        &mut view,
        "POST",
        "/api/step",
        "not json",
        400,
        "request body",
    );
    refused(&mut view, "GET", "/api/step", "", 405, "not allowed");
    refused(
        &mut view,
        "GET",
        "/api/nothing",
        "",
        404,
        "no such endpoint",
    );
    refused(
        &mut view,
        "GET",
        "/api/../../etc/passwd",
        "",
        404,
        "no such endpoint",
    );
}

#[test]
fn reset_with_seed_order_and_steps() {
    let mut view = app(6, "random");
    ok(&mut view, "POST", "/api/step", r#"{"steps": 5}"#);
    let s = ok(
        &mut view,
        "POST",
        "/api/reset",
        r#"{"seed": 3, "order": "fixed", "steps": 20}"#,
    );
    assert_eq!(
        (s["t"].as_u64(), s["seed"].as_u64(), s["steps"].as_u64()),
        (Some(0), Some(3), Some(20))
    );
    assert_eq!(s["order"], "fixed");
    assert_eq!(s["turns_taken"], 0);
    let s = ok(&mut view, "POST", "/api/reset", "{}");
    assert_eq!(
        (s["seed"].as_u64(), s["order"].as_str()),
        (Some(3), Some("fixed"))
    );
    refused(
        &mut view,
        "POST",
        "/api/reset",
        r#"{"steps": 0}"#,
        400,
        "steps must be from 1",
    );
    refused(
        &mut view,
        "POST",
        "/api/reset",
        r#"{"order": "sideways"}"#,
        400,
        "request body",
    );
    refused(
        &mut view,
        "POST",
        "/api/reset",
        r#"{"seed": -4}"#,
        400,
        "request body",
    );
    let _ = TurnOrder::ALL;
}

#[test]
fn edits_keep_a_valid_robot() {
    let mut view = app(4, "hand");
    // The 2x2 block at x 0..2, y 0..2: add a module East of it, then remove it.
    let s = ok(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 2, "y": 0, "what": "module"}"#,
    );
    assert_eq!(s["modules"], 5);
    let shape = String::from_utf8(view.handle("GET", "/api/shape", b"").body).unwrap();
    assert_eq!(shape.matches('#').count(), 5, "{shape}");
    let s = ok(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 2, "y": 0, "what": "module"}"#,
    );
    assert_eq!(s["modules"], 4);
    let s = ok(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 4, "y": 0, "what": "obstacle"}"#,
    );
    assert_eq!(s["obstacles"].as_array().unwrap().len(), 1);
    let shape = String::from_utf8(view.handle("GET", "/api/shape", b"").body).unwrap();
    assert!(shape.contains('X'), "{shape}");
    // Edits restart the episode.
    ok(&mut view, "POST", "/api/step", r#"{"steps": 2}"#);
    let s = ok(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 4, "y": 0, "what": "obstacle"}"#,
    );
    assert_eq!(
        (s["t"].as_u64(), s["obstacles"].as_array().unwrap().len()),
        (Some(0), 0)
    );
    refused(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 9, "y": 3, "what": "module"}"#,
        400,
        "not a valid robot",
    );
    refused(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 0, "y": -1, "what": "module"}"#,
        400,
        "in the ground",
    );
    refused(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 0, "y": 0, "what": "obstacle"}"#,
        400,
        "holds a module",
    );
    refused(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 0, "y": 0, "what": "lava"}"#,
        400,
        "request body",
    );
    refused(
        &mut view,
        "POST",
        "/api/edit",
        r#"{"x": 0}"#,
        400,
        "request body",
    );
    let mut one = app(1, "hand");
    refused(
        &mut one,
        "POST",
        "/api/edit",
        r#"{"x": 0, "y": 0, "what": "module"}"#,
        400,
        "at least one module",
    );
}

#[test]
fn a_module_s_observation_moves_and_choice() {
    let mut view = app(4, "hand");
    // Module 3 is the block's top right: W and S neighbours, SW diagonal.
    let m = ok(&mut view, "GET", "/api/module?index=3", "");
    assert_eq!(m["cell"], serde_json::json!([1, 1]));
    assert_eq!(m["observation"], 64 + 16 + 32);
    // Convex transitions over its neighbours (SPEC §3); nothing solid around it.
    assert_eq!(m["executable"], serde_json::json!(["SE", "NW"]));
    assert_eq!(m["solid"], 0);
    assert_eq!(m["chooses"]["action"], m["chooses"]["rule"]["action"]);
    let bottom = ok(&mut view, "GET", "/api/module?index=0", "");
    assert_eq!(bottom["solid"], 8 + 16 + 32, "the ground below: SE, S, SW");
    let by_cell = ok(&mut view, "GET", "/api/module?x=1&y=1", "");
    assert_eq!(by_cell, m);
    ok(
        &mut view,
        "POST",
        "/api/controller",
        r#"{"kind": "random"}"#,
    );
    let m = ok(&mut view, "GET", "/api/module?index=0", "");
    assert_eq!(m["chooses"]["probabilities"].as_array().unwrap().len(), 9);
    refused(
        &mut view,
        "GET",
        "/api/module?index=4",
        "",
        400,
        "no module 4",
    );
    refused(
        &mut view,
        "GET",
        "/api/module?x=5&y=5",
        "",
        400,
        "no module at (5, 5)",
    );
    refused(
        &mut view,
        "GET",
        "/api/module?index=x",
        "",
        400,
        "not a number",
    );
    refused(&mut view, "GET", "/api/module", "", 400, "give index=K");
}

#[test]
fn controllers_load_from_uploads() {
    let mut view = app(15, "hand");
    let rules = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../control/rules/hand.rules"
    ))
    .unwrap();
    let body =
        serde_json::json!({ "kind": "rules", "text": rules, "name": "mine.rules" }).to_string();
    let s = ok(&mut view, "POST", "/api/controller", &body);
    assert_eq!(s["controller"], "mine.rules");
    // A policy file, as `srmr train` writes it.
    let config = srmr_learn::LearnConfig {
        episodes: 20,
        ..srmr_learn::LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let trained = srmr_learn::train(&config, &config.world(), 1, |_| {});
    let policy = srmr_learn::PolicyFile::new(config, 1, trained.policies).to_json();
    let body =
        serde_json::json!({ "kind": "policy", "text": policy, "name": "p.json" }).to_string();
    let s = ok(&mut view, "POST", "/api/controller", &body);
    assert_eq!(s["controller"], "p.json");
    let m = ok(&mut view, "GET", "/api/module?index=0", "");
    let p: f64 = m["chooses"]["probabilities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .sum();
    assert!((p - 1.0).abs() < 1e-9);
    refused(
        &mut view,
        "POST",
        "/api/controller",
        r#"{"kind": "rules", "text": "nonsense"}"#,
        400,
        "upload",
    );
    refused(
        &mut view,
        "POST",
        "/api/controller",
        r#"{"kind": "policy", "text": "{}"}"#,
        400,
        "upload",
    );
    refused(
        &mut view,
        "POST",
        "/api/controller",
        r#"{"kind": "policy"}"#,
        400,
        "give the file's text",
    );
    refused(
        &mut view,
        "POST",
        "/api/controller",
        r#"{"kind": "genius"}"#,
        400,
        "request body",
    );
}

#[test]
fn learning_on_the_current_robot() {
    let mut view = app(6, "hand");
    let idle = ok(&mut view, "GET", "/api/train", "");
    assert_eq!(idle["running"], false);
    refused(
        &mut view,
        "POST",
        "/api/controller",
        r#"{"kind": "learned"}"#,
        400,
        "nothing learned yet",
    );
    refused(
        &mut view,
        "POST",
        "/api/train",
        r#"{"episodes": 0}"#,
        400,
        "episodes must be from 1",
    );
    refused(
        &mut view,
        "POST",
        "/api/train",
        r#"{"learner": "magic"}"#,
        400,
        "request body",
    );
    let started = ok(
        &mut view,
        "POST",
        "/api/train",
        r#"{"episodes": 300, "seed": 2}"#,
    );
    assert_eq!(started["episodes"], 300);
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    let done = loop {
        let t = ok(&mut view, "GET", "/api/train", "");
        if t["running"] == false {
            break t;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "300 episodes took over a minute"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert_eq!(
        (done["done"].as_u64(), done["snapshot"].as_u64()),
        (Some(300), Some(300))
    );
    assert!(!done["curve"].as_array().unwrap().is_empty());
    let s = ok(
        &mut view,
        "POST",
        "/api/controller",
        r#"{"kind": "learned"}"#,
    );
    assert_eq!(s["controller"], "learned (greedy, 300 episodes)");
    ok(&mut view, "POST", "/api/step", r#"{"steps": 5}"#);
    // The trial is `srmr_learn::train`'s with the same config and seed.
    let config = srmr_learn::LearnConfig {
        episodes: 300,
        modules: 6,
        ..srmr_learn::LearnConfig::default()
    }
    .resolve()
    .unwrap();
    let world = World::flat(Robot::block(6).unwrap());
    let trained = srmr_learn::train(&config, &world, 2, |_| {});
    let curve = done["curve"].as_array().unwrap();
    let last = curve.last().unwrap()[1].as_f64().unwrap();
    let block = 300usize.div_ceil(200).max(1);
    let tail = &trained.curve[(curve.len() - 1) * block..];
    let mean = tail.iter().map(|p| p.reward).sum::<f64>() / tail.len() as f64;
    assert!((last - mean).abs() < 1e-12, "{last} against {mean}");
}
