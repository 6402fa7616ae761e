//! The exported C against the Rust policy on every observation: the
//! tables of `srmr_policy.h` (greedy action, sampling thresholds that never
//! draw an impossible action) and the learner's own probabilities, bit for
//! bit, in every kind of observation space.

mod common;

use common::{GapsLibrary, PolicyTables as CTables, PROBE};
use rand::RngExt;
use srmr_embed::{export, PolicyTables, DRAWS};
use srmr_lattice::{forced_corners, stream};
use srmr_learn::{
    initial_policy, LearnConfig, Learner, Mode, ObservationKind, PolicyCache, PolicyFile,
    SupportKind,
};
use std::rc::Rc;

/// A policy file of `config` whose probabilities are far from uniform, some
/// of them exactly zero (an allowed action's e^x underflowing).
fn sharp_file(config: LearnConfig, seed: u64) -> PolicyFile {
    let config = config.resolve().unwrap();
    let mut rng = stream(seed, 0);
    let n = match config.mode {
        Mode::Distributed => config.modules,
        Mode::Centralized => 1,
    };
    let mut policies: Vec<_> = (0..n).map(|_| initial_policy(&config, &mut rng)).collect();
    for policy in &mut policies {
        for t in policy.theta.iter_mut() {
            *t = rng.random_range(-2.0..2.0);
        }
        // Every fifth row has an action e^-1200 times less likely than
        // the others: probability 0.
        for row in policy.theta.chunks_mut(9).step_by(5) {
            row[rng.random_range(0..9)] = -400.0;
        }
        policy.beta = 3.0;
    }
    PolicyFile::new(config, seed, policies)
}

/// Every check of one file's export of `module`.
fn agrees(file: &PolicyFile, module: usize) {
    let policy = &file.policies[module];
    let space = policy.space;
    let exported = export(file, module, "test.json").unwrap();
    let dir = common::folder();
    common::write(dir.path(), &exported);
    std::fs::write(dir.path().join("probe.c"), PROBE).unwrap();
    let learner = exported.no_learner.is_none();
    let sources: &[&str] = if learner {
        &["probe.c", "srmr_gaps.c"]
    } else {
        &["probe.c"]
    };
    let lib = Rc::new(common::shared_library(dir.path(), sources));
    let c = CTables::new(lib.clone());
    // SAFETY (every call below): plain functions of integers.
    assert_eq!(unsafe { (c.observations)() } as usize, space.size());
    let rust = PolicyTables::new(policy);
    for m in 0..256u32 {
        assert_eq!(unsafe { (c.moore)(m) }, forced_corners(m as u8) as u32);
    }
    let mut zeros = 0;
    for o in 0..space.size() {
        let p = policy.probabilities(o);
        let greedy = unsafe { (c.greedy)(o as u32) } as usize;
        assert_eq!(greedy, policy.greedy(o).index(), "greedy after {o}");
        let t = c.thresholds(o);
        assert_eq!(t, rust.thresholds[o], "thresholds after {o}");
        let implied = rust.probabilities(o);
        for a in 0..9 {
            if p[a] == 0.0 {
                zeros += 1;
                assert_eq!(implied[a], 0.0, "impossible action {a} after {o}");
            } else {
                let off = (implied[a] - p[a]).abs();
                assert!(off <= 1.0 / DRAWS + 1e-15, "{a} after {o}: {off}");
            }
        }
        // Draws at every edge of every interval, and the range's ends.
        let mut draws = vec![0, u32::MAX - 1, u32::MAX];
        draws.extend(t.iter().flat_map(|&t| [t.saturating_sub(1), t]));
        for r in draws {
            let a = unsafe { (c.sample)(o as u32, r) } as usize;
            assert!(
                p[a] > 0.0,
                "drew impossible action {a} after {o} with r = {r}"
            );
            assert_eq!(a, rust.sample(o, r));
        }
    }
    assert!(zeros > 0, "some probabilities are zero");
    if learner {
        learner_agrees(file, module, &GapsLibrary::new(lib));
    }
}

/// The learner, started from the exported parameters, has the policy's
/// probabilities bit for bit and samples as srmr's learner does.
fn learner_agrees(file: &PolicyFile, module: usize, lib: &GapsLibrary) {
    let policy = &file.policies[module];
    let mut c = lib.exported_learner(policy.theta.len());
    assert_eq!(c.theta(), &policy.theta[..], "srmr_theta0");
    let mut cache = PolicyCache::default();
    let (mut rng_rust, mut rng_c) = (stream(9, module as u64), stream(9, module as u64));
    for o in 0..policy.space.size() {
        assert_eq!(
            lib.allowed(o),
            policy.space.allowed(o).bits(),
            "allowed after {o}"
        );
        let (p, q) = (policy.probabilities(o), c.probabilities(o));
        assert_eq!(p.map(f64::to_bits), q.map(f64::to_bits), "pi(. | {o})");
        assert_eq!(c.greedy(o), policy.greedy(o).index());
        for _ in 0..4 {
            let rust = cache.sample(policy, o, &mut rng_rust).index();
            assert_eq!(c.act(o, rng_c.random::<f64>()), rust, "sampled after {o}");
        }
        for u in [0.0, 1.0 - f64::EPSILON / 2.0] {
            assert!(p[c.act(o, u)] > 0.0, "u = {u} after {o}");
        }
    }
    for (name, schedule) in [
        ("srmr_alpha_schedule", file.config.alpha()),
        ("srmr_beta_schedule", file.config.beta()),
    ] {
        for e in [0, 1, 777, 6_999, 7_000, 1 << 40] {
            assert_eq!(lib.schedule_at(name, e), schedule.at(e), "{name} at {e}");
        }
    }
}

fn config(observation: ObservationKind, prescreen: bool, support: SupportKind) -> LearnConfig {
    LearnConfig {
        observation,
        prescreen,
        support,
        ..LearnConfig::default()
    }
}

#[test]
fn moore_plain_and_prescreened() {
    agrees(
        &sharp_file(config(ObservationKind::Moore, false, SupportKind::None), 1),
        0,
    );
    agrees(
        &sharp_file(config(ObservationKind::Moore, true, SupportKind::None), 2),
        0,
    );
}

#[test]
fn support_bit() {
    let one_hop = config(ObservationKind::Moore, false, SupportKind::OneHop);
    agrees(&sharp_file(one_hop, 3), 0);
    let multi_hop = LearnConfig {
        mode: Mode::Distributed,
        modules: 4,
        ..config(ObservationKind::Moore, true, SupportKind::MultiHop)
    };
    agrees(&sharp_file(multi_hop, 4), 2);
}

#[test]
fn extended() {
    agrees(
        &sharp_file(
            config(ObservationKind::Extended, false, SupportKind::None),
            5,
        ),
        0,
    );
    let all = config(ObservationKind::Extended, true, SupportKind::OneHop);
    agrees(&sharp_file(all, 6), 0);
}

#[test]
fn moore_blocked() {
    let blocked = config(ObservationKind::MooreBlocked, false, SupportKind::OneHop);
    agrees(&sharp_file(blocked, 7), 0);
}

#[test]
fn log_linear_policies_export_their_tables_only() {
    for (observation, prescreen) in [
        (ObservationKind::Moore, false),
        (ObservationKind::Extended, true),
    ] {
        let llgaps = LearnConfig {
            learner: Learner::Llgaps,
            ..config(observation, prescreen, SupportKind::None)
        };
        let file = sharp_file(llgaps, 8);
        let exported = export(&file, 0, "llgaps.json").unwrap();
        assert!(exported.no_learner.unwrap().contains("log-linear"));
        assert_eq!(exported.files.len(), 2);
        assert!(exported.footprint.learner.is_none());
        agrees(&file, 0);
    }
}
