//! Worlds and tasks from the command line, end to end: `srmr world`,
//! `--world`/`--task` on play, eval and train, `[world]`/`[task]` in
//! configs, obstacles in shape files and in `inspect --json`, and bad
//! worlds refused with status 2 and a message naming the problem, no
//! output touched. Run in process, under the allocator that keeps the
//! process under 1 GiB (`tests/common`).

mod common;

use common::{leftovers, peak_during, root, snapshot, srmr, Counting, Ran};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[global_allocator]
static ALLOC: Counting = Counting;

fn path(p: &Path) -> String {
    p.display().to_string()
}

/// Ran with status 0; its output.
fn ok<S: AsRef<str> + std::fmt::Debug>(args: &[S]) -> Ran {
    let ran = srmr(args);
    assert_eq!(ran.status, 0, "{args:?}: {}", ran.err);
    ran
}

/// Refused with status 2 and a message containing each of `what`.
fn refused<S: AsRef<str> + std::fmt::Debug>(args: &[S], what: &[&str]) {
    let ran = srmr(args);
    assert_eq!(ran.status, 2, "{args:?}: {}{}", ran.out, ran.err);
    for w in what {
        assert!(ran.err.contains(w), "{args:?}: no `{w}` in: {}", ran.err);
    }
    assert!(!ran.err.contains("panicked"), "{args:?}: {}", ran.err);
}

/// What `train --check ARGS --out OUT` prints: the resolved config.
fn check(args: &[&str], out: &str) -> String {
    let mut all = vec!["train", "--check"];
    all.extend_from_slice(args);
    all.extend(["--out", out]);
    ok(&all).out
}

fn json_of(ran: &Ran) -> Value {
    serde_json::from_str(&ran.out).expect("valid JSON")
}

/// `text` written to `dir/name`; its path.
fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `[x, y]` pairs of a JSON array.
fn pairs(v: &Value) -> Vec<(i64, i64)> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|c| (c[0].as_i64().unwrap(), c[1].as_i64().unwrap()))
        .collect()
}

/// The start block of 6 modules, in its module order.
const BLOCK6: [(i64, i64); 6] = [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)];

/// A step `height` high and 50 wide starting at `x = 4` (the block of 6
/// is at `x = 0..=2`; one free column between), sorted.
fn step_cells(height: i64) -> Vec<(i64, i64)> {
    (4..54)
        .flat_map(|x| (0..height).map(move |y| (x, y)))
        .collect()
}

/// Every state of a traced run: the start cells and the cells after each turn.
fn trace_states(trace: &Path) -> Vec<Vec<(i64, i64)>> {
    let text = std::fs::read_to_string(trace).unwrap();
    let mut lines = text
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap());
    let mut cells = pairs(&lines.next().unwrap()["cells"]);
    let mut states = vec![cells.clone()];
    for turn in lines {
        let m = turn["module"].as_u64().unwrap() as usize;
        cells[m] = (
            turn["to"][0].as_i64().unwrap(),
            turn["to"][1].as_i64().unwrap(),
        );
        states.push(cells.clone());
    }
    states
}

/// The printed value after `word` (`reward 1.5  success 0.33 ...`).
fn printed(out: &str, word: &str) -> f64 {
    let mut words = out.split_whitespace();
    words
        .find(|w| *w == word)
        .unwrap_or_else(|| panic!("no {word}: {out}"));
    words.next().unwrap().parse().unwrap()
}

#[test]
fn world_writes_the_step_and_it_reads_and_plays_back_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let expected = format!("###.{}\n", "X".repeat(50)).repeat(2);
    let ran = ok(&["world", "step:height=2", "--modules", "6"]);
    assert_eq!(ran.out, expected);
    let shape = dir.path().join("step.shape");
    let ran = ok(&[
        "world",
        "step:height=2",
        "--modules",
        "6",
        "--out",
        &path(&shape),
    ]);
    assert!(
        ran.out.contains("(6 modules, 100 obstacle cells)"),
        "{}",
        ran.out
    );
    assert_eq!(std::fs::read_to_string(&shape).unwrap(), expected);
    assert!(leftovers(dir.path()).is_empty());

    // inspect reads back the same modules and obstacles.
    let v = json_of(&ok(&["inspect", &path(&shape), "--json"]));
    let modules: Vec<(i64, i64)> = v["modules"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["cell"][0].as_i64().unwrap(),
                m["cell"][1].as_i64().unwrap(),
            )
        })
        .collect();
    assert_eq!(modules, BLOCK6);
    assert_eq!(pairs(&v["obstacles"]), step_cells(2));

    // The file as the start shape, or as the world, plays as the generator does.
    let run = |world: &[&str], trace: &str| {
        let trace = dir.path().join(trace);
        let mut args = vec![
            "play",
            "--controller",
            "random",
            "--seed",
            "7",
            "--steps",
            "30",
        ];
        args.extend_from_slice(world);
        let t = path(&trace);
        args.extend(["--trace", &t]);
        let out = ok(&args).out;
        (out, std::fs::read_to_string(&trace).unwrap())
    };
    let s = path(&shape);
    let generated = run(&["--world", "step:height=2", "--modules", "6"], "g.jsonl");
    assert!(generated.0.starts_with("reward "), "{}", generated.0);
    assert_eq!(run(&["--shape", &s], "s.jsonl"), generated);
    assert_eq!(run(&["--world", &s], "w.jsonl"), generated);
    // And eval sees the obstacles, the same from the file as from the generator.
    let eval = |world: &[&str]| {
        let mut args = vec!["eval", "--runs", "3", "--steps", "10", "--json"];
        args.extend_from_slice(world);
        json_of(&ok(&args))
    };
    let from_file = eval(&["--shape", &s]);
    assert_eq!(from_file["obstacles"], 100);
    assert_eq!(from_file["modules"], 6);
    assert_eq!(
        eval(&["--world", "step:height=2", "--modules", "6"]),
        from_file
    );
}

#[test]
fn inspect_json_adds_obstacles_only_when_there_are_some() {
    let flat = root().join("tests/shapes/t.shape");
    let v = json_of(&ok(&["inspect", &path(&flat), "--json"]));
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(
        keys,
        ["modules"],
        "the contract of flat shapes is unchanged"
    );

    let dir = tempfile::tempdir().unwrap();
    // Read top row first; listed sorted by x, then y.
    let walled = file(dir.path(), "walled.shape", "..X.\n#.XX\n##XX\n");
    let v = json_of(&ok(&["inspect", &path(&walled), "--json"]));
    let mut keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    keys.sort();
    assert_eq!(keys, ["modules", "obstacles"]);
    assert_eq!(
        v["obstacles"],
        json!([[2, 0], [2, 1], [2, 2], [3, 0], [3, 1]])
    );
    let cells: Vec<&Value> = v["modules"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| &m["cell"])
        .collect();
    assert_eq!(cells, [&json!([0, 0]), &json!([1, 0]), &json!([0, 1])]);
    // The picture draws them.
    let plain = ok(&["inspect", &path(&walled)]).out;
    assert!(plain.contains("3 modules"), "{plain}");
    assert!(plain.contains("   2  . . X ."), "{plain}");
    assert!(plain.contains("   0  0 1 X X"), "{plain}");
}

#[test]
fn a_policy_learned_on_a_step_carries_its_world() {
    let dir = tempfile::tempdir().unwrap();
    let policy = dir.path().join("step.json");
    ok(&[
        "train",
        "--quiet",
        "--world",
        "step:height=1",
        "--modules",
        "6",
        "--episodes",
        "200",
        "--steps",
        "20",
        "--out",
        &path(&policy),
    ]);
    let p = path(&policy);
    let v = json_of(&ok(&["eval", "--policy", &p, "--runs", "3", "--json"]));
    assert_eq!(v["obstacles"], 50);
    assert_eq!(v["modules"], 6);

    // `--show` draws the step, at its place: the window spans the modules
    // over the whole run, four columns either side.
    let mut seen = 0;
    for seed in 0..5 {
        let trace = dir.path().join(format!("t{seed}.jsonl"));
        let seed = seed.to_string();
        let out = ok(&[
            "play",
            "--policy",
            &p,
            "--show",
            "--seed",
            &seed,
            "--trace",
            &path(&trace),
        ])
        .out;
        let states = trace_states(&trace);
        let all = states.iter().flatten();
        let min_x = all.clone().map(|c| c.0).min().unwrap() - 4;
        let max_x = all.clone().map(|c| c.0).max().unwrap() + 4;
        let max_y = all.map(|c| c.1).max().unwrap();
        let start = &states[0];
        let mut frame = String::from("t = 0\n");
        for y in (0..=max_y).rev() {
            for x in min_x..=max_x {
                frame.push(if start.contains(&(x, y)) {
                    '#'
                } else if y == 0 && (4..54).contains(&x) {
                    'X'
                } else {
                    '.'
                });
            }
            frame.push('\n');
        }
        frame += &"=".repeat((max_x - min_x + 1) as usize);
        assert!(
            out.starts_with(&frame),
            "seed {seed}: expected\n{frame}\ngot\n{out}"
        );
        seen += out.contains('X') as usize;
    }
    assert!(seen > 0, "no run came near enough the step to show it");
}

#[test]
fn goal_tasks_report_success() {
    let eval = |goal: &str| {
        json_of(&ok(&[
            "eval",
            "--controller",
            "hand",
            "--world",
            "step:height=2",
            "--task",
            goal,
            "--runs",
            "4",
            "--json",
        ]))
    };
    let v = eval("goal:x=12,y=2");
    let success = v["success"].as_f64().expect("success");
    assert!((0.0..=1.0).contains(&success), "{success}");
    let runs = v["runs"].as_array().unwrap();
    let each: Vec<f64> = runs
        .iter()
        .map(|r| r["success"].as_f64().unwrap())
        .collect();
    assert!(each.iter().all(|&s| s == 0.0 || s == 1.0), "{each:?}");
    assert!((each.iter().sum::<f64>() / each.len() as f64 - success).abs() < 1e-9);
    assert_eq!(v["reached_step"].is_f64(), success > 0.0, "{v}");
    assert_eq!(v["obstacles"], 100);
    let far = eval("goal:x=1000,y=2");
    assert_eq!(far["success"], 0.0);
    assert!(far.get("reached_step").is_none(), "{far}");
    // The plain forms say it too, and --show marks the goal cell.
    let plain = ok(&[
        "eval",
        "--world",
        "step:height=2",
        "--task",
        "goal:x=1000,y=2",
        "--runs",
        "2",
        "--steps",
        "5",
    ]);
    assert!(plain.out.contains("success 0.00"), "{}", plain.out);
    let play = ok(&[
        "play",
        "--world",
        "step:height=2",
        "--task",
        "goal:x=5,y=0",
        "--steps",
        "1",
        "--show",
        "--frames",
        "0",
    ])
    .out;
    let bottom = play.lines().nth(3).unwrap();
    assert!(bottom.ends_with("....#####+XXX"), "{play}");
    assert!(play.contains("  success "), "{play}");
}

#[test]
fn shape_tasks_report_the_fraction_formed() {
    let dir = tempfile::tempdir().unwrap();
    let line = path(&file(dir.path(), "line6.shape", "######\n"));
    let task = format!("shape:{line}");
    let v = json_of(&ok(&[
        "eval",
        "--controller",
        "random",
        "--modules",
        "6",
        "--task",
        &task,
        "--runs",
        "3",
        "--steps",
        "10",
        "--json",
    ]));
    let success = v["success"].as_f64().expect("success");
    assert!((0.0..=1.0).contains(&success), "{success}");
    for r in v["runs"].as_array().unwrap() {
        let s = r["success"].as_f64().unwrap();
        // A fraction of six target cells.
        assert!((s * 6.0 - (s * 6.0).round()).abs() < 1e-9, "{s}");
    }
    // play's success and reward, from the trace: the target is the line
    // x = 0..=5 on the ground (its westmost column on the robot's).
    let trace = dir.path().join("t.jsonl");
    let out = ok(&[
        "play",
        "--controller",
        "random",
        "--modules",
        "6",
        "--task",
        &task,
        "--steps",
        "10",
        "--seed",
        "4",
        "--trace",
        &path(&trace),
    ])
    .out;
    let states = trace_states(&trace);
    let on = |cells: &[(i64, i64)]| {
        cells
            .iter()
            .filter(|&&(x, y)| y == 0 && (0..6).contains(&x))
            .count() as f64
    };
    let end = states.last().unwrap();
    assert!(
        (printed(&out, "success") - on(end) / 6.0).abs() < 0.006,
        "{out}"
    );
    assert!((printed(&out, "reward") - (on(end) - on(&states[0]))).abs() < 0.0006);

    let five = path(&file(dir.path(), "line5.shape", "#####\n"));
    refused(
        &[
            "eval",
            "--controller",
            "random",
            "--modules",
            "6",
            "--task",
            &format!("shape:{five}"),
        ],
        &["task.cells", "5 cells but the robot has 6 modules"],
    );
}

#[test]
fn bad_worlds_and_tasks_exit_2_and_touch_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let five = path(&file(d, "line5.shape", "#####\n"));
    let floating = path(&file(d, "floating.shape", "#.\n..\nX.\n"));
    let outputs = ["world.shape", "policy.json", "policy.curve.csv", "film.svg"];
    for name in outputs {
        file(d, name, "earlier\n");
    }
    let out = |name: &str| path(&d.join(name));
    let before = snapshot(d);
    let grounded = format!("{floating}:3: no module is grounded");
    let terrains: [(&str, Vec<&str>); 8] = [
        ("hill", vec!["unknown terrain `hill`"]),
        ("hill:height=2", vec!["unknown terrain `hill`"]),
        ("step:height=0", vec!["world.height", "not 0"]),
        ("step:height=200000", vec!["world.height", "not 200000"]),
        ("step:height=1,width=2", vec!["`width`"]),
        ("step:height=x", vec!["height=x", "whole number"]),
        ("step", vec!["`height`"]),
        ("wall:height=2,at=1", vec!["overlaps", "(1, 0)"]),
    ];
    let cmds = |tail: &[&str]| -> Vec<Vec<String>> {
        let heads: [&[&str]; 3] = [
            &[
                "train",
                "--quiet",
                "--modules",
                "6",
                "--episodes",
                "2",
                "--steps",
                "3",
                "--out",
                &out("policy.json"),
            ],
            &[
                "play",
                "--modules",
                "6",
                "--steps",
                "3",
                "--svg",
                &out("film.svg"),
            ],
            &["eval", "--modules", "6", "--steps", "3", "--runs", "2"],
        ];
        heads
            .iter()
            .map(|h| h.iter().chain(tail).map(|s| s.to_string()).collect())
            .collect()
    };
    for (spec, what) in &terrains {
        let w = out("world.shape");
        refused(&["world", spec, "--modules", "6", "--out", &w], what);
        for args in cmds(&["--world", spec]) {
            refused(&args, what);
        }
    }
    let task_five = format!("shape:{five}");
    let tasks: [(Vec<&str>, Vec<&str>); 4] = [
        (
            vec!["--world", "wall:height=3,at=6", "--task", "goal:x=6,y=0"],
            vec!["task.min", "inside an obstacle"],
        ),
        (
            vec!["--task", &task_five],
            vec!["task.cells", "5 cells but the robot has 6 modules"],
        ),
        (vec!["--task", "goal:x=12"], vec!["needs x= and y="]),
        (vec!["--task", "dance"], vec!["unknown task `dance`"]),
    ];
    for (tail, what) in &tasks {
        for args in cmds(tail) {
            refused(&args, what);
        }
    }
    // A shape file whose robot stands on nothing, as the world or the start.
    refused(
        &[
            "world",
            &floating,
            "--modules",
            "1",
            "--out",
            &out("world.shape"),
        ],
        &[&grounded],
    );
    refused(&["inspect", &floating], &[&grounded]);
    for flag in ["--world", "--shape"] {
        refused(
            &["play", flag, &floating, "--svg", &out("film.svg")],
            &[&grounded],
        );
        refused(&["eval", flag, &floating], &[&grounded]);
    }
    refused(
        &["train", "--world", &floating, "--out", &out("policy.json")],
        &[&grounded],
    );
    // The start robot among the obstacles of a shape file and a generator.
    let step = path(&file(d, "step.shape", "###.XX\n###.XX\n"));
    refused(
        &[
            "play",
            "--shape",
            &step,
            "--world",
            "wall:height=2,at=1",
            "--svg",
            &out("film.svg"),
        ],
        &["overlaps"],
    );
    refused(
        &["play", "--world", &step, "--modules", "5"],
        &["--modules 5", "6 modules"],
    );
    let mut after = snapshot(d);
    after.retain(|(p, _)| p.file_name().unwrap() != "step.shape");
    assert_eq!(after, before, "an output was touched");
    assert!(leftovers(d).is_empty(), "{:?}", leftovers(d));
}

#[test]
fn a_module_on_nothing_but_an_obstacle_stands() {
    let dir = tempfile::tempdir().unwrap();
    let perched = path(&file(dir.path(), "perched.shape", "#.\nX.\n"));
    let v = json_of(&ok(&["inspect", &perched, "--json"]));
    assert_eq!(v["modules"][0]["cell"], json!([0, 1]));
    assert_eq!(v["obstacles"], json!([[0, 0]]));
    let out = ok(&["play", "--shape", &perched, "--steps", "3"]).out;
    assert!(out.contains("(1 modules, 3 steps"), "{out}");
    let v = json_of(&ok(&[
        "eval", "--world", &perched, "--runs", "2", "--steps", "3", "--json",
    ]));
    assert_eq!(
        (v["modules"].clone(), v["obstacles"].clone()),
        (json!(1), json!(1))
    );
}

#[test]
fn bad_world_and_task_tables_in_configs_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    file(d, "floating.shape", "#.\n..\nX.\n");
    let policy = file(d, "policy.json", "earlier\n");
    let head = "modules = 6\nepisodes = 2\nsteps = 3\n\n";
    let cases: [(&str, String, Vec<&str>); 5] = [
        (
            "no-height.toml",
            format!("{head}[world]\nterrain = \"step\"\n"),
            vec!["no-height.toml:5:", "`height`"],
        ),
        (
            "goal-in-wall.toml",
            format!("{head}[world]\nterrain = \"wall\"\nheight = 3\nat = 6\n\n[task]\nkind = \"goal\"\nmin = [6, 0]\n"),
            vec!["goal-in-wall.toml:12:", "task.min", "inside an obstacle"],
        ),
        (
            "hill.toml",
            format!("{head}[world]\nterrain = \"hill\"\nheight = 2\n"),
            vec!["hill.toml:6:", "hill"],
        ),
        (
            "five.toml",
            format!("{head}[task]\nkind = \"shape\"\ncells = [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]\n"),
            vec!["five.toml:7:", "5 cells but the robot has 6 modules"],
        ),
        (
            "floating.toml",
            "modules = 1\n[world]\nfile = \"floating.shape\"\n".to_string(),
            vec!["floating.toml", "floating.shape:3:", "grounded"],
        ),
    ];
    for (name, text, what) in &cases {
        let config = path(&file(d, name, text));
        let o = path(&policy);
        refused(
            &["train", "--quiet", "--config", &config, "--out", &o],
            what,
        );
        refused(
            &["train", "--check", "--config", &config, "--out", &o],
            what,
        );
    }
    assert_eq!(std::fs::read_to_string(&policy).unwrap(), "earlier\n");
    assert!(!d.join("policy.curve.csv").exists());
    assert!(leftovers(d).is_empty(), "{:?}", leftovers(d));
}

#[test]
fn configs_take_worlds_and_tasks_from_files_beside_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sub = d.join("sub");
    std::fs::create_dir(&sub).unwrap();
    file(&sub, "step.shape", "###.XX\n###.XX\n");
    file(&sub, "target.shape", "######\n");
    // The target's (4, 0) and (5, 0) are in the step.
    let config = file(
        &sub,
        "c.toml",
        "episodes = 2\nsteps = 3\nmodules = 6\n[world]\nfile = \"step.shape\"\n[task]\nkind = \"shape\"\nfile = \"target.shape\"\n",
    );
    let out = path(&d.join("p.json"));
    refused(
        &[
            "train",
            "--quiet",
            "--config",
            &path(&config),
            "--out",
            &out,
        ],
        &["task.cells", "target cell (4, 0) is inside an obstacle"],
    );
    file(&sub, "step.shape", "###...XX\n###...XX\n");
    let printed = check(&["--config", &path(&config)], &out);
    assert!(
        printed.contains("[world]\nterrain = \"cells\"\n"),
        "{printed}"
    );
    assert!(printed.contains("cells = [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0]]"));
    let file_config = file(
        &sub,
        "blocked.toml",
        "observation = \"moore-blocked\"\nmodules = 6\nepisodes = 2\nsteps = 3\n[world]\nfile = \"step.shape\"\n[task]\nkind = \"shape\"\nfile = \"target.shape\"\n",
    );
    ok(&[
        "train",
        "--quiet",
        "--config",
        &path(&file_config),
        "--out",
        &out,
    ]);
    let v = json_of(&ok(&["eval", "--policy", &out, "--runs", "2", "--json"]));
    assert_eq!(v["obstacles"], 4);
    assert!(v["success"].is_f64(), "{v}");
}

#[test]
fn check_prints_the_world_only_when_there_is_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = path(&dir.path().join("p.json"));
    let step = check(&["--world", "step:height=2"], &out);
    assert!(
        step.contains("\n[world]\nterrain = \"step\"\nheight = 2\nlength = 50\n"),
        "{step}"
    );
    let goal = check(
        &["--world", "step:height=2", "--task", "goal:x=12,y=2"],
        &out,
    );
    assert!(
        goal.contains("\n[task]\nkind = \"goal\"\nmin = [12, 2]\n"),
        "{goal}"
    );
    let flat = check(&[], &out);
    assert!(
        !flat.contains("world") && !flat.contains("[task]"),
        "{flat}"
    );
    // What --check prints reads back to the same bytes.
    for printed in [&step, &goal, &flat] {
        let config = file(dir.path(), "printed.toml", printed);
        let again = check(&["--config", &path(&config)], &out);
        assert_eq!(&again, printed);
    }
    assert!(!dir.path().join("p.json").exists());
    // A policy of the paper's world keeps no world or task in its config.
    ok(&[
        "train",
        "--quiet",
        "--episodes",
        "2",
        "--steps",
        "3",
        "--modules",
        "4",
        "--out",
        &out,
    ]);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let config = v["config"].as_object().unwrap();
    assert!(!config.contains_key("world") && !config.contains_key("task"));
    assert!(leftovers(dir.path()).is_empty());
}

#[test]

fn coordinates_that_overflow_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let line = path(&file(dir.path(), "line6.shape", "######\n"));
    for task in [
        "goal:x=-2147483648,y=0,x2=2147483647".to_string(),
        "goal:x=0,y=-2147483648,y2=2147483647".to_string(),
        "goal:x=-2147483648,y=0".to_string(),
        format!("shape:{line},dx=2147483647"),
        format!("shape:{line},dy=-2147483648"),
    ] {
        let args = [
            "eval",
            "--modules",
            "6",
            "--runs",
            "1",
            "--steps",
            "2",
            "--task",
            &task,
        ];
        let ran = std::panic::catch_unwind(|| srmr(&args));
        let ran = ran.unwrap_or_else(|_| panic!("{task}: srmr panicked"));
        assert_eq!(ran.status, 2, "{task}: {}{}", ran.out, ran.err);
        assert!(ran.err.contains("task."), "{task}: {}", ran.err);
    }
}

#[test]
fn goal_regions_one_cell_wide_are_counted() {
    // (x2 - x) × (y2 - y) is 0 here: a region of 100,001 cells passed the
    // size check (and `play --show` of `y2=2000000000` asked for 16 GB).
    for goal in ["goal:x=0,y=0,y2=100000", "goal:x=0,y=0,x2=100000"] {
        refused(
            &[
                "eval",
                "--modules",
                "6",
                "--runs",
                "1",
                "--steps",
                "2",
                "--task",
                goal,
            ],
            &["task.max", "cells"],
        );
    }
}

#[test]

fn show_draws_far_and_tall_goals_quickly() {
    // Both within the limits of goals: 10,000,000 from 0, 65,536 cells.
    for goal in ["goal:x=1,y=10000000", "goal:x=0,y=0,y2=65535"] {
        let args = [
            "play",
            "--modules",
            "6",
            "--steps",
            "1",
            "--show",
            "--task",
            goal,
        ];
        let started = Instant::now();
        let (ran, peak) = peak_during(|| srmr(&args));
        let took = started.elapsed();
        assert!(ran.status == 0 || ran.status == 2, "{goal}: {}", ran.err);
        assert!(took < Duration::from_secs(5), "{goal}: took {took:?}");
        assert!(peak < 64 << 20, "{goal}: held {} MB", peak >> 20);
    }
}
