//! The paper's extensions on sliding cubes (docs/cubes.md K12):
//! pre-screening, the support bit, LLGAPS over 3D masks, IGAPS stages,
//! policy files that keep them, and tasks in the horizontal plane.

use srmr_cubes::{prescreened, Action, Robot};
use srmr_lattice::Task;
use srmr_lattice::TaskSpec;
use srmr_learn::{
    check_cubes, cube_task, mirror_observation, test_cube_runs, test_cubes, train_cubes,
    CubePolicyFile, Incremental, LearnConfig, Learner, SupportKind, TestProtocol, SUPPORT_BIT,
};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn eight(learner: Learner, prescreen: bool) -> LearnConfig {
    LearnConfig {
        learner,
        prescreen,
        modules: 8,
        episodes: 5_000,
        dimensions: 3,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap()
}

fn score(config: &LearnConfig) -> f64 {
    let trained = train_cubes(config, 0);
    mean(&test_cubes(
        &trained.policies,
        &Robot::block(8).unwrap(),
        &Task::default(),
        50,
        50,
        1,
    ))
}

#[test]
fn prescreening_helps_gaps_and_llgaps_learns() {
    // Measured: plain 0.9, pre-screened 4.0, LLGAPS 1.3 (the random
    // controller: about 0).
    let plain = score(&eight(Learner::Gaps, false));
    let screened = score(&eight(Learner::Gaps, true));
    let llgaps = score(&eight(Learner::Llgaps, false));
    assert!(
        screened > 2.5 && screened > plain + 1.0,
        "pre-screened {screened}, plain {plain}"
    );
    assert!(llgaps > 0.8, "LLGAPS {llgaps}");
}

#[test]
fn prescreening_commutes_with_the_y_mirror() {
    for o in 0..1u32 << 18 {
        let mirrored: u32 = prescreened(o)
            .iter()
            .map(|a| 1 << a.mirrored().index())
            .sum();
        assert_eq!(
            prescreened(mirror_observation(o)).0,
            mirrored,
            "observation {o}"
        );
        assert!(prescreened(o).contains(Action::NOP));
    }
}

#[test]
fn a_policy_allows_only_what_its_observation_allows() {
    let config = LearnConfig {
        support: SupportKind::MultiHop,
        episodes: 300,
        ..eight(Learner::Gaps, true)
    }
    .resolve()
    .unwrap();
    let trained = train_cubes(&config, 3);
    let policy = &trained.policies[0];
    assert!(
        policy.rows().any(|(o, _)| o & SUPPORT_BIT != 0),
        "some module was unsupported"
    );
    for (o, _) in policy.rows() {
        let p = policy.probabilities(o);
        let allowed = if o & SUPPORT_BIT != 0 {
            1
        } else {
            prescreened(o).0
        };
        for (a, &pa) in p.iter().enumerate() {
            assert_eq!(
                pa > 0.0,
                allowed >> a & 1 != 0,
                "observation {o}, action {a}"
            );
        }
        assert!(allowed >> policy.greedy(o).index() & 1 != 0);
    }
}

#[test]
fn igaps_grows_blocks_then_learns_at_the_target() {
    let by_module = LearnConfig {
        incremental: Incremental::ByModule,
        stage_episodes: 40,
        episodes: 100,
        modules: 6,
        dimensions: 3,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap();
    assert_eq!(by_module.stage_sizes(), [2, 3, 4, 5]);
    assert_eq!(train_cubes(&by_module, 0).curve.len(), 4 * 40 + 100);
    let by_side = LearnConfig {
        incremental: Incremental::BySide,
        modules: 27,
        ..by_module.clone()
    }
    .resolve()
    .unwrap();
    assert_eq!(by_side.stage_sizes(), [8]);
    let err = LearnConfig {
        modules: 12,
        ..by_side
    }
    .resolve()
    .unwrap_err();
    assert!(err.to_string().contains("cube number"), "{err}");
}

#[test]
fn llgaps_and_prescreened_policies_survive_their_files() {
    for config in [eight(Learner::Llgaps, true), eight(Learner::Gaps, true)] {
        let config = LearnConfig {
            episodes: 200,
            support: SupportKind::OneHop,
            ..config
        }
        .resolve()
        .unwrap();
        let trained = train_cubes(&config, 1);
        let file = CubePolicyFile::new(config.clone(), 1, &trained.policies);
        let read: CubePolicyFile = serde_json::from_str(&file.to_json()).unwrap();
        read.check().unwrap();
        let back = read.policies();
        for (o, _) in trained.policies[0].rows() {
            assert_eq!(
                back[0].probabilities(o),
                trained.policies[0].probabilities(o)
            );
        }
        assert_eq!(
            test_cubes(&back, &Robot::block(8).unwrap(), &Task::default(), 50, 5, 2),
            test_cubes(
                &trained.policies,
                &Robot::block(8).unwrap(),
                &Task::default(),
                50,
                5,
                2
            )
        );
    }
}

#[test]
fn what_3d_does_not_have_is_refused_with_a_reason() {
    let q = LearnConfig {
        learner: Learner::QLearning,
        prescreen: true,
        dimensions: 3,
        ..LearnConfig::default()
    };
    assert!(check_cubes(&q).unwrap_err().contains("prescreen"));
    let partial = LearnConfig {
        partial_policy: true,
        dimensions: 3,
        ..LearnConfig::default()
    };
    assert!(check_cubes(&partial)
        .unwrap_err()
        .contains("partial_policy"));
}

#[test]
fn cubes_roll_where_the_task_says_and_reach_a_goal() {
    let with = |spec: &str| {
        LearnConfig {
            task: TaskSpec::from_spec(spec).unwrap(),
            ..eight(Learner::Gaps, true)
        }
        .resolve()
        .unwrap()
    };
    let block = Robot::block(8).unwrap();
    // West: measured 3.6 (and -3.6 judged East).
    let west = with("locomotion:direction=W");
    let trained = train_cubes(&west, 0);
    let task = cube_task(&west.task).unwrap();
    let reward = mean(&test_cubes(&trained.policies, &block, &task, 50, 50, 1));
    assert!(reward > 2.0, "West {reward}");
    let east = mean(&test_cubes(
        &trained.policies,
        &block,
        &Task::default(),
        50,
        50,
        1,
    ));
    assert!((east + reward).abs() < 1e-9, "East {east}");
    // A goal 6 cells North (lateral), any height.
    let goal = with("goal:x=0,y=6");
    let task = cube_task(&goal.task).unwrap();
    let runs = test_cube_runs(
        Some(&train_cubes(&goal, 0).policies),
        &block,
        &task,
        &TestProtocol::default(),
        4,
    );
    let reached =
        |runs: &[srmr_learn::TestRun]| runs.iter().filter(|r| r.success == Some(1.0)).count();
    let random = test_cube_runs(None, &block, &task, &TestProtocol::default(), 4);
    // Measured: 3 of 10 runs (the random controller: 0).
    assert!(
        reached(&runs) >= 3 && reached(&random) < reached(&runs),
        "reached in {} of 10, random {}",
        reached(&runs),
        reached(&random)
    );
    assert!(runs
        .iter()
        .all(|r| r.reached.is_some() == (r.success == Some(1.0))));
    let shape = LearnConfig {
        task: TaskSpec::Shape {
            cells: vec![[0, 0]; 8],
            relative: true,
            offset: [0, 0],
        },
        ..eight(Learner::Gaps, false)
    };
    assert!(check_cubes(&shape).unwrap_err().contains("target shape"));
}
