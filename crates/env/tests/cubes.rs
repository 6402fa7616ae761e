//! The 3D session and batch against srmr-cubes' own episodes and robots.

use srmr_cubes::{Action, ActionSet, Cell, Controller, Episode, Observer, Robot, Turn};
use srmr_env::{AnyConfig, Batch, CubeConfig, CubeSession, MaskKind, Outputs};
use srmr_lattice::stream;
use std::sync::Arc;

fn config(text: &str) -> Arc<CubeConfig> {
    let mut table: toml::Table = text.parse().unwrap();
    table.insert("dimensions".into(), toml::Value::Integer(3));
    match AnyConfig::from_table(table).unwrap() {
        AnyConfig::Cubes(c) => Arc::new(c),
        AnyConfig::Squares(_) => panic!("a 3D config"),
    }
}

/// A controller that draws no random numbers: the `k`-th executable move
/// (cycling with the time step), else NOP.
fn choose(robot: &Robot, module: usize, t: usize) -> Action {
    let moves: Vec<Action> = robot.executable(module).iter().collect();
    if moves.is_empty() || t % 3 == 2 {
        Action::NOP
    } else {
        moves[(module + t) % moves.len()]
    }
}

struct Chooser;

impl Controller for Chooser {
    fn choose<R: rand::Rng + ?Sized>(&mut self, turn: &Turn<'_>, _: &mut R) -> Action {
        choose(turn.robot(), turn.module, turn.t)
    }
}

#[derive(Default)]
struct Record(Vec<(usize, Action, Cell, Cell)>);

impl Observer for Record {
    fn turn(&mut self, _t: usize, module: usize, action: Action, from: Cell, to: Cell) {
        self.0.push((module, action, from, to));
    }
}

#[test]
fn a_session_takes_the_turns_of_a_cube_episode() {
    for order in ["shuffled", "random", "fixed"] {
        let c = config(&format!("modules = 12\nsteps = 20\norder = \"{order}\""));
        let mut robot = c.start.clone();
        let episode = Episode {
            steps: 20,
            order: c.order,
        };
        let mut want = Record::default();
        let result = episode.run(&mut robot, &mut Chooser, &mut stream(9, 0), &mut want);
        let mut s = CubeSession::new(c.clone(), 9);
        let mut got = Vec::new();
        while let Some(m) = s.current() {
            let a = choose(s.robot(), m, s.t());
            let turn = s.act(a).unwrap();
            got.push((turn.module, turn.action, turn.from, turn.to));
        }
        assert_eq!(got, want.0, "{order}");
        assert_eq!(s.robot().cells(), robot.cells());
        assert_eq!(s.failed_moves(), result.failed);
        let (mean, modules) = s.episode_rewards();
        assert_eq!(
            modules,
            result
                .displacement
                .iter()
                .map(|&d| d as f64)
                .collect::<Vec<_>>()
        );
        assert!((mean - result.reward()).abs() < 1e-12);
    }
}

#[test]
fn masks_are_the_executable_moves_or_all_nineteen() {
    let c = config("modules = 18\nsteps = 15");
    let mut s = CubeSession::new(c, 3);
    let mut bytes = [0u8; 19];
    while let Some(m) = s.current() {
        for i in 0..s.robot().len() {
            let want = s.robot().executable(i).with(Action::NOP);
            assert_eq!(s.mask(i), want);
            s.write_mask(i, &mut bytes);
            for a in Action::all() {
                assert_eq!(bytes[a.index()] == 1, want.contains(a));
            }
        }
        let a = choose(s.robot(), m, s.t());
        s.act(a);
    }
    let mut all = CubeSession::new(config("action_mask = \"allowed\"\ncorners = true"), 0);
    assert_eq!(all.mask(0).len(), 19);
    let mut obs = [9u8; 26];
    all.write_observation(0, &mut obs);
    let o = all.observe(0);
    assert!(obs
        .iter()
        .enumerate()
        .all(|(b, &v)| v as u32 == (o >> b & 1)));
    assert_eq!(all.config().mask, MaskKind::Allowed);
}

#[test]
fn step_rewards_are_east_displacement_and_add_up() {
    for mode in ["centralized", "distributed"] {
        let c = config(&format!("modules = 8\nsteps = 30\nmode = \"{mode}\""));
        let mut s = CubeSession::new(c, 5);
        let mut total = [0.0; 8];
        while let Some(m) = s.current() {
            let a = choose(s.robot(), m, s.t());
            if s.act(a).unwrap().step_ended {
                total.iter_mut().zip(s.rewards()).for_each(|(t, r)| *t += r);
            }
        }
        let (mean, modules) = s.episode_rewards();
        let want = if mode == "distributed" {
            modules
        } else {
            vec![mean; 8]
        };
        assert!(
            total.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-9),
            "{mode}"
        );
        assert!(mean != 0.0, "the chooser moves the block");
    }
    // Episode rewards: paid once, at the end.
    let mut s = CubeSession::new(config("modules = 8\nsteps = 10\nrewards = \"episode\""), 5);
    while let Some(m) = s.current() {
        let a = choose(s.robot(), m, s.t());
        let turn = s.act(a).unwrap();
        if turn.step_ended && !s.is_over() {
            assert!(s.rewards().iter().all(|&r| r == 0.0));
        }
    }
    assert_eq!(s.rewards()[0], s.episode_rewards().0);
}

#[test]
fn parallel_moves_fail_when_an_earlier_turn_took_their_support() {
    // Two cubes side by side: each may roll over the other (EU, WU); in
    // the fixed order module 0 goes first, and module 1 then has nothing
    // grounded to stand by.
    let mut s = CubeSession::new(config("modules = 2\norder = \"fixed\""), 0);
    let (eu, wu) = (
        Action::of_offset([1, 0, 1]).unwrap(),
        Action::of_offset([-1, 0, 1]).unwrap(),
    );
    assert!(s.mask(0).contains(eu) && s.mask(1).contains(wu));
    let mut failed = [false; 2];
    assert!(s.step(&[eu, wu], &mut failed));
    assert_eq!(failed, [false, true]);
    assert_eq!(s.robot().cell(0), Cell::new(1, 0, 1));
    assert_eq!(s.failed_moves(), 1);
    assert!(s.at_step_start() && s.t() == 1);
}

fn run_batch(threads: usize, turns: bool) -> Vec<Vec<u8>> {
    let (e, c) = (5, config("modules = 8\nsteps = 7"));
    let (m, k) = (c.modules(), c.observation_bits());
    let rows = if turns { e } else { e * m };
    let mut batch = Batch::cubes((*c).clone(), e, 11, threads).unwrap();
    let (mut obs, mut mask) = (vec![0u8; e * m * k], vec![0u8; e * m * 19]);
    batch.reset(Some(11), &mut obs, &mut mask);
    let mut agent = vec![0u32; e];
    if turns {
        batch.write_turns(&mut agent, &mut obs[..rows * k], &mut mask[..rows * 19]);
    }
    let mut sessions: Vec<CubeSession> = (0..e)
        .map(|i| CubeSession::new(c.clone(), 11 + i as u64))
        .collect();
    let mut trace = Vec::new();
    let (mut reward, mut terminated, mut truncated) =
        (vec![0f32; e * m], vec![false; rows], vec![false; rows]);
    let (mut failed, mut final_obs) = (vec![false; rows], vec![0u8; rows * k]);
    let mut picked = vec![0u8; rows];
    for call in 0..(if turns { 60 } else { 16 }) {
        batch.sample_actions(&mask[..rows * 19], &mut picked);
        let actions: Vec<Action> = picked
            .iter()
            .map(|&a| Action::from_index(a as usize).unwrap())
            .collect();
        // The single sessions take the same actions.
        for (i, s) in sessions.iter_mut().enumerate() {
            if turns {
                s.act(actions[i]);
            } else {
                let mut f = vec![false; m];
                s.step(&actions[i * m..(i + 1) * m], &mut f);
            }
            if s.is_over() {
                s.reset(None);
            }
        }
        let out = Outputs {
            obs: &mut obs[..rows * k],
            mask: &mut mask[..rows * 19],
            reward: &mut reward,
            terminated: &mut terminated,
            truncated: &mut truncated,
            failed: &mut failed,
            final_obs: &mut final_obs,
        };
        if turns {
            batch.turn(&actions, &mut agent, out);
        } else {
            batch.step(&actions, out);
        }
        for (i, s) in sessions.iter().enumerate() {
            assert_eq!(
                batch.sessions()[i].robot().cells(),
                s.robot().cells(),
                "call {call}"
            );
            let mut row = vec![0u8; k];
            let module = if turns { s.current().unwrap() } else { 0 };
            s.write_observation(module, &mut row);
            let at = if turns { i } else { i * m };
            assert_eq!(row[..], obs[at * k..(at + 1) * k]);
        }
        if !turns && call == 6 {
            assert!(
                truncated.iter().all(|&t| t),
                "T = 7 steps: every robot reset"
            );
        }
        trace.push(obs[..rows * k].to_vec());
        trace.push(mask[..rows * 19].to_vec());
        trace.push(reward.iter().flat_map(|r| r.to_le_bytes()).collect());
    }
    trace
}

#[test]
fn batches_are_single_sessions_whatever_the_threads() {
    for turns in [false, true] {
        assert_eq!(run_batch(1, turns), run_batch(3, turns), "turns {turns}");
    }
}

#[test]
fn the_camera_s_window_covers_the_start_and_grows() {
    let mut s = CubeSession::new(config("modules = 8\nsteps = 12"), 1);
    let mut camera = srmr_env::render::CubeCamera::default();
    let (h0, w0, first) = camera.rgb(&s).unwrap();
    assert_eq!(first.len(), h0 * w0 * 3);
    let (mut h, mut w) = (h0, w0);
    while let Some(m) = s.current() {
        let a = choose(s.robot(), m, s.t());
        if s.act(a).unwrap().step_ended {
            let (h1, w1, _) = camera.rgb(&s).unwrap();
            assert!(h1 >= h && w1 >= w, "the window only grows");
            (h, w) = (h1, w1);
        }
    }
    assert!(h * w > h0 * w0, "the robot left the start block's box");
    camera.clear();
    s.reset(Some(1));
    assert_eq!(camera.rgb(&s).unwrap().2, first);
}

#[test]
fn worlds_and_tasks_are_the_learning_config_s() {
    // The same turns rolling West pay minus what they pay rolling East.
    let run = |c: Arc<CubeConfig>| {
        let mut s = CubeSession::new(c, 4);
        while let Some(m) = s.current() {
            let a = choose(s.robot(), m, s.t());
            s.act(a).unwrap();
        }
        s.episode_rewards()
    };
    let east = run(config("modules = 8\nsteps = 12\nmode = \"distributed\""));
    let west = run(config(
        "modules = 8\nsteps = 12\nmode = \"distributed\"\ntask = { kind = \"locomotion\", direction = \"W\" }",
    ));
    assert!(east.0 != 0.0);
    assert_eq!(west.0, -east.0);
    assert_eq!(west.1, east.1.iter().map(|r| -r).collect::<Vec<_>>());
    // A 2D terrain is extruded across y; a `cubes` world is its cells.
    let step = config("modules = 8\nworld = { terrain = \"step\", height = 1 }");
    assert!(!step.start.obstacles().is_empty());
    assert!(step.start.obstacles().iter().all(|c| c.z == 0));
    let own =
        config("modules = 2\n[cubes]\nstart = [[0, 0, 0], [0, 0, 1]]\nobstacles = [[1, 0, 0]]");
    assert_eq!(own.start.cells(), &[Cell::new(0, 0, 0), Cell::new(0, 0, 1)]);
    let mut table: toml::Table = "dimensions = 3\ntask = { kind = \"shape\", cells = [[0, 0]] }"
        .parse()
        .unwrap();
    table.insert("modules".into(), toml::Value::Integer(1));
    let err = AnyConfig::from_table(table).unwrap_err();
    assert!(err.problem.contains("target shape"), "{err}");
}

#[test]
fn allowed_masks_are_the_policy_s_pre_screened_sets_and_the_support_bit_holds_still() {
    let c = config("modules = 12\nsteps = 30\nprescreen = true\nsupport = \"one-hop\"\naction_mask = \"allowed\"");
    assert_eq!(c.observation_bits(), 19);
    let mut s = CubeSession::new(c, 5);
    let mut unsupported = 0;
    while let Some(m) = s.current() {
        let o = s.observe(m);
        let mask = s.mask(m);
        if o >> 18 & 1 != 0 {
            unsupported += 1;
            assert_eq!(mask, ActionSet::EMPTY.with(Action::NOP));
        } else {
            assert_eq!(mask, srmr_cubes::prescreened(o));
        }
        let a = choose(s.robot(), m, s.t());
        s.act(a).unwrap();
    }
    assert!(unsupported > 0, "some module stood on an unsupported one");
}
