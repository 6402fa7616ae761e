//! Learning through changes (`docs/adapt.md`): without changes the keep arm
//! is `train`; failed modules never move; changes are made as planned and
//! refused before the run when the robot cannot take them.

use srmr_lattice::{stream, ChangeSpec, Episode, Robot};
use srmr_learn::{
    initial_policy, measure, run_keep, train, AdaptPlan, AdaptSettings, ArmKind, Gaps, LearnConfig,
    Mode, Regime,
};

fn config(mode: Mode, episodes: u64) -> LearnConfig {
    LearnConfig {
        mode,
        modules: 8,
        episodes,
        steps: 20,
        ..LearnConfig::default()
    }
    .resolve()
    .unwrap()
}

fn changes(text: &str) -> Vec<ChangeSpec> {
    #[derive(serde::Deserialize)]
    struct File {
        change: Vec<ChangeSpec>,
    }
    toml::from_str::<File>(text).unwrap().change
}

fn settings(regime: Regime, smooth: u64) -> AdaptSettings {
    AdaptSettings {
        regime,
        smooth,
        ..AdaptSettings::default()
    }
}

#[test]
fn without_changes_the_keep_arm_is_train() {
    for mode in [Mode::Centralized, Mode::Distributed] {
        let config = config(mode, 300);
        let world = config.world();
        let plan =
            AdaptPlan::new(config.clone(), AdaptSettings::default(), &[], &world, 9).unwrap();
        let (keep, forks) = run_keep(&plan, &world, 9, &mut |_, _| {}).unwrap();
        let trained = train(&config, &world, 9, |_| {});
        let rewards: Vec<f64> = trained.curve.iter().map(|p| p.reward).collect();
        assert_eq!(keep.rewards, rewards, "{mode:?}");
        assert!(forks.is_empty());
    }
}

#[test]
fn failed_modules_never_move() {
    for (mode, seed) in [(Mode::Centralized, 1), (Mode::Distributed, 2)] {
        let config = config(mode, 1);
        let n = if mode == Mode::Distributed { 8 } else { 1 };
        let mut rng = stream(seed, 0);
        let policies = (0..n).map(|_| initial_policy(&config, &mut rng)).collect();
        let mut gaps = Gaps::distributed(policies);
        let failed: Vec<bool> = (0..8).map(|i| i % 3 == 1).collect();
        gaps.set_failed(&failed);
        let mut robot = Robot::block(8).unwrap();
        let episode = Episode {
            steps: 20,
            ..Episode::default()
        };
        let mut others_moved = false;
        for _ in 0..50 {
            let before = robot.cells().to_vec();
            let r = gaps.learn_in_place(&mut robot, &episode, 0.05, 2.0, &mut rng);
            for (i, &f) in failed.iter().enumerate() {
                if f {
                    assert_eq!(robot.cell(i), before[i], "{mode:?}: module {i} moved");
                    if mode == Mode::Distributed {
                        assert_eq!(r.modules[i], 0.0);
                        assert!(
                            gaps.counts(i).visited().is_empty(),
                            "a failed module counts nothing"
                        );
                    }
                }
            }
            others_moved |= (0..8).any(|i| !failed[i] && robot.cell(i) != before[i]);
            assert!(robot.is_valid());
        }
        assert!(others_moved, "{mode:?}: the others do move");
    }
}

#[test]
fn arms_fork_at_each_change_and_measure_it() {
    let config = config(Mode::Distributed, 400);
    let world = config.world();
    let list = changes("[[change]]\nepisode = 150\nfail = 2\n[[change]]\nepisode = 250\nadd = 2\n");
    let plan = AdaptPlan::new(config, settings(Regime::Episodic, 50), &list, &world, 3).unwrap();
    let (keep, forks) = run_keep(&plan, &world, 3, &mut |_, _| {}).unwrap();
    assert_eq!(keep.rewards.len(), 400);
    assert_eq!(keep.made, [Some(150), Some(250)]);
    assert_eq!(forks.len(), 2);
    let freeze = forks[0].run(&plan, ArmKind::Freeze, 3).unwrap();
    let scratch = forks[0].run(&plan, ArmKind::Scratch, 3).unwrap();
    assert_eq!((freeze.from, freeze.rewards.len()), (150, 250));
    assert_eq!(scratch.made, [Some(150), Some(250)]);
    let m = measure(&plan, 0, &keep, &freeze, &scratch);
    assert_eq!((m.made, m.until), (150, 250));
    assert_eq!(m.drop, m.before - m.after);
    // Same seed, same curves.
    let (again, _) = run_keep(&plan, &world, 3, &mut |_, _| {}).unwrap();
    assert_eq!(again, keep);
    assert_eq!(forks[0].run(&plan, ArmKind::Scratch, 3).unwrap(), scratch);
}

#[test]
fn a_change_the_robot_cannot_take_is_refused_before_the_run() {
    let config = config(Mode::Centralized, 400);
    let world = config.world();
    let refuse = |text: &str, regime| {
        AdaptPlan::new(
            config.clone(),
            settings(regime, 50),
            &changes(text),
            &world,
            0,
        )
        .unwrap_err()
        .to_string()
    };
    // Block of 8: rows of 4 (modules 0..=3 at the bottom).
    let e = refuse(
        "[[change]]\nepisode = 100\nremove = [0, 1, 2, 3]\n",
        Regime::Episodic,
    );
    assert!(e.contains("change[0]") && e.contains("valid robot"), "{e}");
    let e = refuse("[[change]]\nepisode = 100\nfail = [8]\n", Regime::Episodic);
    assert!(e.contains("no module 8"), "{e}");
    let e = refuse(
        "[[change]]\nepisode = 100\nfail = [1]\n[[change]]\nepisode = 200\nfail = [1]\n",
        Regime::Episodic,
    );
    assert!(
        e.contains("change[1]") && e.contains("failed already"),
        "{e}"
    );
    let e = refuse("[[change]]\nepisode = 10\nfail = 1\n", Regime::Episodic);
    assert!(e.contains("adapt.smooth"), "{e}");
    let e = refuse(
        "[[change]]\nepisode = 100\nobstacles = [[1, 1]]\n",
        Regime::Episodic,
    );
    assert!(e.contains("on a module"), "{e}");
    // A long run checks indices, not geometry: the removal waits instead.
    let e = refuse("[[change]]\nstep = 2000\nremove = [9]\n", Regime::LongRun);
    assert!(e.contains("no module 9"), "{e}");
    AdaptPlan::new(
        config.clone(),
        settings(Regime::LongRun, 50),
        &changes("[[change]]\nstep = 2000\nremove = [0, 1, 2, 3]\n"),
        &world,
        0,
    )
    .unwrap();
}

#[test]
fn a_long_run_makes_a_waiting_change_when_it_can() {
    let config = config(Mode::Centralized, 300);
    let world = config.world();
    // Module 0 starts at the South-West corner: a cut module only
    // sometimes, as the robot rolls.
    let list =
        changes("[[change]]\nstep = 2000\nremove = [0]\n[[change]]\nstep = 4000\nfail = 1\n");
    let plan = AdaptPlan::new(config, settings(Regime::LongRun, 50), &list, &world, 4).unwrap();
    let (keep, forks) = run_keep(&plan, &world, 4, &mut |_, _| {}).unwrap();
    assert_eq!(keep.rewards.len(), 300);
    let made: Vec<u64> = keep.made.iter().map(|m| m.expect("made")).collect();
    assert!(made[0] >= 100 && made[1] >= made[0].max(200), "{made:?}");
    assert_eq!(forks.len(), 2);
}
