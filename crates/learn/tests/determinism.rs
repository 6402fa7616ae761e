//! A trial is a function of (config, start, seed): the same inputs give the
//! same policies and learning curve byte for byte, also when trials run
//! concurrently in threads (no hidden global state), and another seed gives
//! another result.

use srmr_learn::{train, Incremental, LearnConfig, Learner, Mode, PolicyFile, SupportKind};

fn configs() -> Vec<LearnConfig> {
    let base = LearnConfig {
        modules: 4,
        episodes: 120,
        steps: 15,
        ..LearnConfig::default()
    };
    [
        LearnConfig { ..base.clone() },
        LearnConfig {
            learner: Learner::Llgaps,
            prescreen: true,
            ..base.clone()
        },
        LearnConfig {
            mode: Mode::Distributed,
            support: SupportKind::MultiHop,
            ..base.clone()
        },
        LearnConfig {
            learner: Learner::Sarsa,
            ..base.clone()
        },
        LearnConfig {
            learner: Learner::QLearning,
            ..base.clone()
        },
        LearnConfig {
            incremental: Incremental::ByModule,
            stage_episodes: 30,
            partial_policy: true,
            ..base.clone()
        },
    ]
    .into_iter()
    .map(|c| c.resolve().unwrap())
    .collect()
}

/// Everything a trial produces, serialized: the policy file and the curve,
/// and the learned part alone (the file also records the seed, so it always
/// differs between seeds).
fn run(config: &LearnConfig, seed: u64) -> (String, String) {
    let world = config.world();
    let mut seen = 0;
    let trained = train(config, &world, seed, |_| seen += 1);
    assert_eq!(seen, trained.curve.len(), "on_episode sees every episode");
    let curve = serde_json::to_string(&trained.curve).unwrap();
    let learned = serde_json::to_string(&trained.policies).unwrap() + &curve;
    let file = PolicyFile::new(config.clone(), seed, trained.policies).to_json();
    (file + &curve, learned)
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    for config in configs() {
        let a = run(&config, 3);
        assert_eq!(a, run(&config, 3), "{:?}", config.learner);
        assert_ne!(a.1, run(&config, 4).1, "{:?}", config.learner);
    }
}

#[test]
fn threads_do_not_change_results() {
    let configs = configs();
    let jobs: Vec<(usize, u64)> = (0..configs.len())
        .flat_map(|c| [(c, 10), (c, 11)])
        .collect();
    let configs = &configs;
    let sequential: Vec<(String, String)> = jobs
        .iter()
        .map(|&(c, seed)| run(&configs[c], seed))
        .collect();
    // All jobs at once, each in its own thread, finishing in any order.
    let concurrent: Vec<(String, String)> = std::thread::scope(|s| {
        let handles: Vec<_> = jobs
            .iter()
            .map(|&(c, seed)| s.spawn(move || run(&configs[c], seed)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(sequential, concurrent);
}
