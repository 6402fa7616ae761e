//! Fuzzing every reader and the command line (property-based, with
//! proptest): generated and mutated shape, rule, config, policy, trial,
//! manifest, plan, Slurm-round, claim, catalogue and paper-results files,
//! and generated argument lists, run in process. Every input must be handled as promised: accepted
//! or refused with `file:line: what` (status 2), never a panic, an
//! allocation past 1 GiB (the allocator refuses it, and the process
//! aborts), a run past 10 s, or a replaced or half-written output.
//!
//! `SRMR_FUZZ_CASES` sets the cases per target (default 10,000) and
//! `SRMR_FUZZ_SEED` the generator's seed (default 0, so that the suite
//! runs the same inputs every time). For a long run, in release mode and
//! with a new seed: `SRMR_FUZZ_CASES=125000 SRMR_FUZZ_SEED=7 cargo test
//! --release --test fuzz` (8 readers and the command line, about 1.1
//! million inputs).

mod command;
#[path = "../common/mod.rs"]
mod common;
mod mutate;
mod seeds;

use command::{command_line, config_table, materialize, override_flag};
use common::{case, leftovers, root, snapshot, srmr, Counting};
use mutate::{mutated, text, NUMBERS};
use proptest::prelude::*;
use proptest::test_runner::Config;
use seeds::{copy_dir, seeds, trial_names};
use srmr_lab::paper::PaperResults;
use srmr_lab::{plan, report, store, Experiment, Scale};

#[global_allocator]
static ALLOC: Counting = Counting;

fn config() -> Config {
    common::scratch_in_memory();
    let env = |name: &str, default: u64| {
        std::env::var(name)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    Config {
        cases: env("SRMR_FUZZ_CASES", 10_000) as u32,
        rng_seed: proptest::test_runner::RngSeed::Fixed(env("SRMR_FUZZ_SEED", 0)),
        failure_persistence: None,
        max_shrink_iters: 2_000,
        ..Config::default()
    }
}

/// The project's catalogue at paper scale, read once: every accepted
/// paper-results mutant is looked up with its references.
fn paper_catalogue() -> &'static [Experiment] {
    static CATALOGUE: std::sync::OnceLock<Vec<Experiment>> = std::sync::OnceLock::new();
    CATALOGUE.get_or_init(|| {
        srmr_lab::read_catalogue(&root().join("experiments"), Scale::Paper).unwrap()
    })
}

/// A refusal names the source and a line: `name:LINE: ...`.
fn names_the_line(message: &str, name: &str) -> bool {
    message
        .strip_prefix(name)
        .and_then(|r| r.strip_prefix(':'))
        .and_then(|r| r.split_once(':'))
        .is_some_and(|(line, _)| line.parse::<usize>().is_ok_and(|l| l >= 1))
}

/// Random rows of `#`, `.`, spaces and now and then anything else.
fn shape_grid() -> impl Strategy<Value = Vec<u8>> {
    let cell = prop_oneof![
        6 => Just(b'#'),
        4 => Just(b'.'),
        1 => Just(b' '),
        1 => any::<u8>(),
    ];
    prop::collection::vec(prop::collection::vec(cell, 0..14), 0..10).prop_map(|rows| {
        let mut t = Vec::new();
        for r in rows {
            t.extend(r);
            t.push(b'\n');
        }
        t
    })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn shape_files(bytes in prop_oneof![shape_grid(), mutated(&seeds().shapes)]) {
        let input = text(&bytes);
        case(&format!("shape {input:?}"), || {
            match srmr_lattice::Shape::parse(&input, "fuzz.shape") {
                Ok(shape) => {
                    let robot = shape.into_robot();
                    prop_assert!(robot.is_valid());
                    let all = robot.executable_all();
                    for (i, a) in all.iter().enumerate() {
                        prop_assert_eq!(*a, robot.executable(i));
                    }
                }
                Err(e) => prop_assert!(names_the_line(&e.to_string(), "fuzz.shape"), "{}", e),
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    #[test]
    fn rule_files(bytes in mutated(&seeds().rules)) {
        let input = text(&bytes);
        case(&format!("rules {input:?}"), || {
            match srmr_control::RuleSet::parse(&input, "fuzz.rules") {
                Ok(rules) => {
                    // What it writes back reads back the same.
                    let again = srmr_control::RuleSet::parse(&rules.to_text(), "again").unwrap();
                    prop_assert_eq!(again.rules().len(), rules.rules().len());
                }
                Err(e) => prop_assert!(names_the_line(&e.to_string(), "fuzz.rules"), "{}", e),
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    #[test]
    fn policy_files(bytes in mutated(&seeds().policies)) {
        let input = text(&bytes);
        case(&format!("policy {input:?}"), || {
            match srmr_learn::PolicyFile::parse(&input, "fuzz.json") {
                Ok(file) => {
                    // It runs: a short test on the robot it was made for.
                    let start = srmr_lattice::Robot::block(file.config.modules.min(64)).unwrap();
                    if file.policies.len() == 1 || file.policies.len() == start.len() {
                        let protocol = srmr_learn::TestProtocol { steps: 3, runs: 1, ..file.config.test };
                        let world = srmr_lattice::World::flat(start);
                        srmr_learn::test_policies(&file.policies, &world, &protocol, 1);
                    }
                }
                Err(e) => prop_assert!(names_the_line(&e.to_string(), "fuzz.json"), "{}", e),
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    #[test]
    fn experiment_files(bytes in mutated(&seeds().experiments), scale in 0..3usize) {
        let input = text(&bytes);
        let scale = [Scale::Tiny, Scale::Quick, Scale::Paper][scale];
        case(&format!("experiment at {scale} {input:?}"), || {
            match Experiment::parse(&input, "fuzz.toml", scale) {
                Ok(e) => {
                    let jobs = plan(std::slice::from_ref(&e), true);
                    let _ = jobs.iter().map(|j| j.cost()).max();
                    let _ = store::digest(&e);
                }
                Err(e) => prop_assert!(names_the_line(&e.to_string(), "fuzz.toml"), "{}", e),
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    #[test]
    fn tuning_files(bytes in mutated(&seeds().tunings), scale in 0..3usize) {
        let input = text(&bytes);
        let scale = [Scale::Tiny, Scale::Quick, Scale::Paper][scale];
        case(&format!("tuning at {scale} {input:?}"), || {
            match srmr_lab::tuning::parse(&input, "fuzz.toml", scale) {
                Ok(tunings) => {
                    let _ = srmr_lab::pilot_jobs(&tunings).iter().map(|j| j.seed()).max();
                }
                Err(e) => prop_assert!(names_the_line(&e.to_string(), "fuzz.toml"), "{}", e),
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    #[test]
    fn paper_results(bytes in mutated(&seeds().paper)) {
        let input = text(&bytes);
        case(&format!("paper results {input:?}"), || {
            if let Ok(paper) = PaperResults::parse(&input) {
                for e in paper_catalogue() {
                    for c in &e.conditions {
                        for r in &c.paper {
                            let _ = paper.get(r);
                        }
                    }
                }
                for r in ["hand_vs_learned.best_gaps", "table2.rows.gaps.0", "a.b.c", "", ".", "table2.rows.gaps.99999999999999999999"] {
                    let _ = paper.get(r);
                }
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    #[test]
    fn trial_and_manifest_files(
        trial in mutated(&seeds().trials),
        which in 0..2usize,
        manifest in prop_oneof![9 => Just(None), 1 => mutated(&seeds().manifests).prop_map(Some)],
        always_report in prop::bool::weighted(0.02),
    ) {
        let s = seeds();
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("r");
        copy_dir(&s.results, &results);
        let names = trial_names(&results);
        let target = results.join("trials").join(&names[which % names.len()]);
        std::fs::write(&target, &trial).unwrap();
        if let Some(m) = &manifest {
            std::fs::write(results.join("manifest.json"), m).unwrap();
        }
        let label = format!("trial {:?} manifest {:?}", text(&trial), manifest.as_deref().map(text));
        case(&label, || {
            let experiments = srmr_lab::read_catalogue(&s.catalogue, Scale::Tiny).unwrap();
            let paper = PaperResults::parse(&text(&s.paper[0])).unwrap();
            match store::open(&results, Scale::Tiny, &experiments) {
                Ok(_) => {
                    let jobs = plan(&experiments, true);
                    let valid = jobs.iter().all(|j| srmr_lab::sweep::load(&results, j).is_ok());
                    // The report is written from what is accepted, and names
                    // what it skipped (drawn for every accepted mutant, and
                    // now and then for a refused one: drawing is slow).
                    if valid || always_report {
                        let summary = report::write(&results, &experiments, &paper, &[]).unwrap();
                        prop_assert_eq!(valid, summary.skipped.is_empty() && summary.missing == 0);
                    }
                }
                Err(e) => {
                    let e = e.to_string();
                    prop_assert!(e.starts_with(&results.display().to_string()), "{}", e);
                }
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    #[test]
    fn config_files(
        bytes in prop_oneof![config_table(), mutated(&seeds().configs)],
        sets in prop::collection::vec(override_flag(NUMBERS), 0..3),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("fuzz.toml");
        std::fs::write(&file, &bytes).unwrap();
        let out = dir.path().join("p.json").display().to_string();
        let mut args = vec!["train".to_string(), "--check".into(), "--config".into(), file.display().to_string(), "--out".into(), out];
        for s in &sets {
            args.push("--set".into());
            args.push(s.clone());
        }
        case(&format!("{args:?} {:?}", text(&bytes)), || {
            let ran = srmr(&args);
            match ran.status {
                0 => {
                    let config: srmr_learn::LearnConfig = toml::from_str(&ran.out).unwrap();
                    prop_assert_eq!(config.clone().resolve().unwrap(), config);
                }
                2 => prop_assert!(ran.err.starts_with("srmr: error: "), "{}", ran.err),
                other => prop_assert!(false, "status {other}: {}", ran.err),
            }
            Ok::<(), TestCaseError>(())
        })?;
        prop_assert!(snapshot(dir.path()).len() == 1, "train --check wrote a file");
    }

    #[test]
    fn command_lines(argv in command_line()) {
        let s = seeds();
        let dir = tempfile::tempdir().unwrap();
        let argv = materialize(&argv, dir.path(), s);
        let before = snapshot(dir.path());
        let ran = case(&format!("{argv:?}"), || srmr(&argv));
        prop_assert!([0, 2].contains(&ran.status), "status {}: {argv:?}\n{}", ran.status, ran.err);
        if ran.status == 2 {
            // srmr's own refusals, or clap's (a usage error, or the help
            // when no command is given).
            prop_assert!(
                ran.err.starts_with("srmr: error: ")
                    || ran.err.starts_with("error: ")
                    || ran.err.contains("Usage: srmr"),
                "{argv:?}\n{}", ran.err
            );
            prop_assert!(snapshot(dir.path()) == before, "a failed run changed files: {argv:?}\n{}", ran.err);
        }
        prop_assert!(leftovers(dir.path()).is_empty(), "{argv:?}: {:?}", leftovers(dir.path()));
    }
}

proptest! {
    // A fifth of the cases: three small JSON readers, each case a directory copy.
    #![proptest_config(Config { cases: config().cases / 5, ..config() })]

    #[test]
    fn status_files(
        plan in mutated(&seeds().plans),
        jobs in prop_oneof![3 => Just(None), 1 => mutated(&seeds().jobs).prop_map(Some)],
        claim in prop_oneof![3 => Just(None), 1 => mutated(&seeds().claims).prop_map(Some)],
    ) {
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("r");
        copy_dir(&seeds().results, &results);
        std::fs::write(results.join("plan.json"), &plan).unwrap();
        for (file, bytes) in [("slurm/jobs.json", &jobs), ("running/shard-0-of-2.json", &claim)] {
            if let Some(bytes) = bytes {
                let path = results.join(file);
                std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                std::fs::write(path, bytes).unwrap();
            }
        }
        let label = format!("plan {:?} jobs {:?} claim {:?}", text(&plan), jobs.as_deref().map(text), claim.as_deref().map(text));
        let before = snapshot(&results);
        let dir_arg = results.display().to_string();
        let ran = case(&label, || srmr(&["status", dir_arg.as_str(), "--json"]));
        prop_assert!([0, 2].contains(&ran.status), "status {}: {label}\n{}", ran.status, ran.err);
        if ran.status == 2 {
            let message = ran.err.strip_prefix("srmr: error: ").unwrap_or(&ran.err);
            prop_assert!(
                ["plan.json", "slurm/jobs.json"].iter().any(|f| names_the_line(message, &results.join(f).display().to_string())),
                "{label}\n{}", ran.err
            );
        }
        prop_assert!(snapshot(&results) == before, "status changed files: {label}");
    }
}

#[test]
fn the_seeds_are_valid_inputs() {
    let s = seeds();
    for p in &s.policies {
        srmr_learn::PolicyFile::parse(&text(p), "seed").unwrap();
    }
    for e in &s.experiments {
        Experiment::parse(&text(e), "seed", Scale::Tiny).unwrap();
    }
    assert!(!s.trials.is_empty() && s.dir.path().exists());
    let experiments = srmr_lab::read_catalogue(&s.catalogue, Scale::Tiny).unwrap();
    for job in plan(&experiments, false) {
        srmr_lab::sweep::load(&s.results, &job).unwrap();
    }
    for (k, shape) in s.shapes.iter().enumerate() {
        let _ = srmr_lattice::Shape::parse(&text(shape), &k.to_string());
    }
}
