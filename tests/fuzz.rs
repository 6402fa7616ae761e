//! Fuzzing every reader and the command line (property-based, with
//! proptest): generated and mutated shape, rule, config, policy, trial,
//! manifest, catalogue and paper-results files, and generated argument
//! lists, run in process. Every input must be handled as promised: accepted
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

mod common;

use common::{case, leftovers, root, snapshot, srmr, Counting};
use proptest::prelude::*;
use proptest::test_runner::Config;
use srmr_lab::paper::PaperResults;
use srmr_lab::{plan, report, store, Experiment, Scale};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

#[global_allocator]
static ALLOC: Counting = Counting;

fn config() -> Config {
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

// ---------------------------------------------------------------- mutations

/// Numbers at and past every limit, and things that are almost numbers.
const NUMBERS: &[&str] = &[
    "0", "-1", "1", "2", "3", "4", "9", "15", "16", "255", "256", "-0", "0.5", "1.5", "-2.5",
    "1e6", "1e7", "1e300", "1e308", "1e309", "-1e309", "1e-320", "NaN", "inf", "-inf", "nan",
    "2147483647", "2147483648", "4294967295", "4294967296", "9007199254740993",
    "9223372036854775807", "9223372036854775808", "18446744073709551615",
    "18446744073709551616", "1000000", "1000001", "10000000", "10000001", "999999999999",
    "1099511627776", "1e400", "00", "01", "1_000", "0x10", "+1", "true", "\"1\"", "[]", "{}",
    "131072", "131073", "8192", "73728",
];

/// [`NUMBERS`] but those at or under a limit of work (steps, episodes,
/// modules, runs): inputs that run commands take these, so that every run
/// is short or refused (a valid run at a limit takes minutes, as it should).
const CHEAP_NUMBERS: &[&str] = &[
    "0", "-1", "1", "2", "3", "4", "9", "15", "16", "-0", "0.5", "1.5", "-2.5", "1e6", "1e7",
    "1e300", "1e308", "1e309", "-1e309", "1e-320", "NaN", "inf", "-inf", "nan",
    "4294967296", "9223372036854775807", "9223372036854775808", "18446744073709551615",
    "18446744073709551616", "10000001", "999999999999", "1099511627776", "1e400", "00", "01",
    "1_000", "0x10", "+1", "true", "\"1\"", "[]", "{}",
];

/// Pieces of every format srmr reads.
const TOKENS: &[&str] = &[
    "#", ".", "\n", "\r\n", " ", "\t", "[", "]", "{", "}", "\"", ",", ":", "=", "->", "//", "@",
    "?", "null", "true", "false", "é", "\u{feff}", "\0", "[[conditions]]", "[base]", "[quick]",
    "[[tests]]", "[alpha]", "[test]", "[[compare]]", "modules", "episodes", "steps", "trials",
    "runs", "policies", "theta", "config", "key", "\"Learn\"", "\"Controller\"", "-> NE",
    "-> NOP", "-> X", "# # #", "? @ ?", "\"kind\":\"log-linear\"", "\"masks\":[]",
    "mode = \"distributed\"", "learner = \"llgaps\"", "incremental = \"by-side\"",
    "observation = \"extended\"", "support = \"multi-hop\"", "prescreen = true",
    "partial_policy = true", "controller = \"hand\"", "view = \"rules\"", "curves = true",
    "keep_policies = true", "#####################", "\n\n\n",
];

#[derive(Clone, Debug)]
enum Edit {
    Delete { at: usize, len: usize },
    Insert { at: usize, token: usize },
    Number { nth: usize, number: usize },
    Repeat { at: usize, len: usize, times: usize },
    Truncate { at: usize },
    Byte { at: usize, value: u8 },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..24).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), any::<usize>()).prop_map(|(at, token)| Edit::Insert { at, token }),
        (any::<usize>(), any::<usize>()).prop_map(|(nth, number)| Edit::Number { nth, number }),
        (any::<usize>(), 1usize..64, 1usize..40)
            .prop_map(|(at, len, times)| Edit::Repeat { at, len, times }),
        any::<usize>().prop_map(|at| Edit::Truncate { at }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, value)| Edit::Byte { at, value }),
    ]
}

/// Where numbers start and end in `text`.
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if text[i].is_ascii_digit() {
            let start = if i > 0 && text[i - 1] == b'-' { i - 1 } else { i };
            let mut end = i;
            while end < text.len() && (text[end].is_ascii_alphanumeric() || b".+-_".contains(&text[end])) {
                end += 1;
            }
            spans.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    spans
}

fn mutate(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    mutate_with(seed, edits, NUMBERS)
}

fn mutate_with(seed: &[u8], edits: &[Edit], numbers: &[&str]) -> Vec<u8> {
    let mut t = seed.to_vec();
    for e in edits {
        let at = |p: usize, t: &Vec<u8>| p % (t.len() + 1);
        match *e {
            Edit::Delete { at: p, len } => {
                let a = at(p, &t);
                let b = (a + len).min(t.len());
                t.drain(a..b);
            }
            Edit::Insert { at: p, token } => {
                let a = at(p, &t);
                let tok = TOKENS[token % TOKENS.len()].as_bytes();
                t.splice(a..a, tok.iter().copied());
            }
            Edit::Number { nth, number } => {
                let spans = number_spans(&t);
                if !spans.is_empty() {
                    let (a, b) = spans[nth % spans.len()];
                    t.splice(a..b, numbers[number % numbers.len()].bytes());
                }
            }
            Edit::Repeat { at: p, len, times } => {
                let a = at(p, &t);
                let b = (a + len).min(t.len());
                let piece = t[a..b].to_vec();
                for _ in 0..times {
                    t.splice(b..b, piece.iter().copied());
                }
            }
            Edit::Truncate { at: p } => {
                let a = at(p, &t);
                t.truncate(a);
            }
            Edit::Byte { at: p, value } => {
                if !t.is_empty() {
                    let a = p % t.len();
                    t[a] = value;
                }
            }
        }
    }
    t
}

/// A seed from `seeds` with up to five edits.
fn mutated(seeds: &'static [Vec<u8>]) -> impl Strategy<Value = Vec<u8>> {
    (0..seeds.len(), prop::collection::vec(edit(), 0..6))
        .prop_map(move |(k, edits)| mutate(&seeds[k], &edits))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A refusal names the source and a line: `name:LINE: ...`.
fn names_the_line(message: &str, name: &str) -> bool {
    message
        .strip_prefix(name)
        .and_then(|r| r.strip_prefix(':'))
        .and_then(|r| r.split_once(':'))
        .is_some_and(|(line, _)| line.parse::<usize>().is_ok_and(|l| l >= 1))
}

// -------------------------------------------------------------------- seeds

/// Everything the targets start from, made once: files from the project,
/// and policies, a results directory and its trial files made by srmr.
struct Seeds {
    dir: tempfile::TempDir,
    shapes: Vec<Vec<u8>>,
    rules: Vec<Vec<u8>>,
    configs: Vec<Vec<u8>>,
    policies: Vec<Vec<u8>>,
    experiments: Vec<Vec<u8>>,
    paper: Vec<Vec<u8>>,
    /// A results directory of the mini catalogue, and its trial files.
    results: PathBuf,
    trials: Vec<Vec<u8>>,
    manifests: Vec<Vec<u8>>,
    catalogue: PathBuf,
}

fn seeds() -> &'static Seeds {
    static SEEDS: OnceLock<Seeds> = OnceLock::new();
    SEEDS.get_or_init(make_seeds)
}

fn read_all(dir: &Path, ext: &str) -> Vec<Vec<u8>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    files.sort();
    files.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

const MINI: &str = "id = \"mini\"\ntitle = \"t\"\npaper = \"p\"\nkeep_policies = true\nview = \"rules\"\n\n[base]\nmodules = 4\nepisodes = 20\nsteps = 5\n\n[quick]\nepisodes = 10\ntrials = 2\n\n[[conditions]]\nname = \"GAPS\"\ntrials = 2\n\n[[conditions]]\nname = \"hand\"\ncontroller = \"hand\"\n\n[[tests]]\nname = \"T = 5\"\nsteps = 5\nruns = 2\n";

fn make_seeds() -> Seeds {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).display().to_string();
    let mut policies = Vec::new();
    for (k, extra) in [
        vec![],
        vec!["--learner", "llgaps", "--set", "observation=\"extended\""],
        vec!["--mode", "distributed", "--set", "prescreen=true", "--set", "support=\"one-hop\""],
        vec!["--learner", "q-learning", "--set", "partial_policy=true"],
        vec!["--set", "incremental=\"by-module\"", "--set", "stage_episodes=2"],
    ]
    .into_iter()
    .enumerate()
    {
        let out = p(&format!("policy{k}.json"));
        let mut args = vec!["train", "--quiet", "--modules", "3", "--episodes", "3", "--steps", "4", "--out", &out];
        args.extend(extra);
        let ran = srmr(&args);
        assert_eq!(ran.status, 0, "{}", ran.err);
        policies.push(std::fs::read(&out).unwrap());
    }
    let catalogue = dir.path().join("catalogue");
    std::fs::create_dir(&catalogue).unwrap();
    std::fs::copy(
        root().join("experiments/paper-results.toml"),
        catalogue.join("paper-results.toml"),
    )
    .unwrap();
    std::fs::write(catalogue.join("mini.toml"), MINI).unwrap();
    let results = dir.path().join("results");
    let ran = srmr(&[
        "reproduce", "--quiet", "--scale", "tiny", "--catalogue", &catalogue.display().to_string(),
        "--out", &results.display().to_string(),
    ]);
    assert_eq!(ran.status, 0, "{}", ran.err);
    let mut experiments: Vec<Vec<u8>> = read_all(&root().join("experiments"), "toml")
        .into_iter()
        .filter(|t| !text(t).contains("[hand_vs_learned]"))
        .collect();
    experiments.push(MINI.as_bytes().to_vec());
    let configs = vec![
        b"modules = 4\nepisodes = 5\nsteps = 5\n".to_vec(),
        b"learner = \"llgaps\"\nmodules = 6\nepisodes = 5\nobservation = \"extended\"\n[alpha]\nstart = 0.005\nend = 1e-5\nepisodes = 1500\n[test]\nsteps = 5\nruns = 2\n".to_vec(),
        b"mode = \"distributed\"\nprescreen = true\nsupport = \"multi-hop\"\nepisodes = 3\nmodules = 5\n[beta]\nstart = 1.0\nend = 3.0\nepisodes = 7000\n".to_vec(),
        b"incremental = \"by-side\"\nmodules = 9\nepisodes = 2\nstage_episodes = 1\npartial_policy = true\npartial_strength = 5.0\ninit = \"zeros\"\n".to_vec(),
    ];
    Seeds {
        shapes: read_all(&root().join("tests/shapes"), "shape"),
        rules: vec![std::fs::read(root().join("crates/control/rules/hand.rules")).unwrap()],
        configs,
        policies,
        paper: vec![std::fs::read(root().join("experiments/paper-results.toml")).unwrap()],
        trials: read_all(&results.join("trials"), "json"),
        manifests: vec![std::fs::read(results.join("manifest.json")).unwrap()],
        experiments,
        results,
        catalogue,
        dir,
    }
}

// ------------------------------------------------------------------ readers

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
                        srmr_learn::test_policies(&file.policies, &start, &protocol, 1);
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
                    let jobs = plan(std::slice::from_ref(&e));
                    let _ = jobs.iter().map(|j| j.cost()).max();
                    let _ = store::digest(&e);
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
                for e in srmr_lab::read_catalogue(&root().join("experiments"), Scale::Paper).unwrap() {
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
                    let jobs = plan(&experiments);
                    let valid = jobs.iter().all(|j| srmr_lab::sweep::load(&results, j).is_ok());
                    // The report is written from what is accepted, and names
                    // what it skipped (drawn for every accepted mutant, and
                    // now and then for a refused one: drawing is slow).
                    if valid || always_report {
                        let summary = report::write(&results, &experiments, &paper).unwrap();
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

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let p = entry.unwrap().path();
        let target = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &target);
        } else {
            std::fs::copy(&p, &target).unwrap();
        }
    }
}

fn trial_names(results: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(results.join("trials"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

// ------------------------------------------------------------ configs, flags

const KEYS: &[&str] = &[
    "learner", "modules", "episodes", "steps", "order", "mode", "observation", "prescreen",
    "support", "init", "init_scale", "partial_policy", "partial_strength", "incremental",
    "stage_episodes", "gamma", "alpha", "beta", "test", "test.steps", "test.runs", "test.order",
    "alpha.start", "alpha.end", "alpha.episodes", "beta.start", "bogus", "test.bogus", "",
    "a.b.c",
];

const VALUES: &[&str] = &[
    "\"gaps\"", "\"llgaps\"", "\"q-learning\"", "\"sarsa\"", "\"bogus\"", "\"centralized\"",
    "\"distributed\"", "\"moore\"", "\"extended\"", "\"one-hop\"", "\"multi-hop\"", "\"none\"",
    "\"by-module\"", "\"by-side\"", "\"zeros\"", "\"uniform\"", "\"shuffled\"", "\"fixed\"",
    "\"random\"", "true", "false", "0", "1", "2", "3", "4", "9", "-1", "0.5", "1e6", "1e7",
    "1e308", "10000001", "18446744073709551615", "\"\"", "[]", "{}",
    "{ start = 0.01, end = 0.001, episodes = 10 }", "{ start = 1e9 }", "{ steps = 3, runs = 1 }",
    "{ steps = 0 }", "nan", "inf", "[[1]]",
];

fn config_table() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec((0..KEYS.len(), 0..VALUES.len()), 0..6).prop_map(|pairs| {
        let mut t = String::from("episodes = 3\nsteps = 4\nmodules = 4\n");
        for (k, v) in pairs {
            t += &format!("{} = {}\n", KEYS[k], VALUES[v]);
        }
        t.into_bytes()
    })
}

fn override_flag(numbers: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        (0..KEYS.len(), 0..VALUES.len()).prop_map(|(k, v)| format!("{}={}", KEYS[k], VALUES[v])),
        (0..KEYS.len(), 0..numbers.len()).prop_map(move |(k, v)| format!("{}={}", KEYS[k], numbers[v])),
        Just("novalue".to_string()),
        Just("=1".to_string()),
    ]
}

/// One argument of a generated command line: text, or a file made for the case.
#[derive(Clone, Debug)]
enum Arg {
    Text(String),
    /// An input file: which kind, and the edits to its seed.
    Input(Kind, usize, Vec<Edit>),
    /// An output path in the case's folder (already there, with content).
    Output(&'static str),
    /// The case's folder itself, or a path in a folder that does not exist.
    Folder,
    Missing,
    /// A results directory (a copy of the seeds'), and the mini catalogue.
    Results,
    Catalogue,
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Shape,
    Rules,
    Config,
    Policy,
}

/// Whole numbers that are small and valid, zero, past `limit`, and not
/// numbers (never the limit itself or below it: such runs are valid, and long).
fn count(small: u64, limit: u64) -> impl Strategy<Value = Arg> {
    let past = vec![
        (limit + 1).to_string(),
        (limit * 1000).to_string(),
        u64::MAX.to_string(),
        "18446744073709551616".into(),
    ];
    prop_oneof![
        8 => (1..=small).prop_map(|n| Arg::Text(n.to_string())),
        1 => Just(Arg::Text("0".into())),
        1 => prop::sample::select(past).prop_map(Arg::Text),
        1 => prop::sample::select(vec!["-1", "1e3", "", "abc", "0x10", "99999999999999999999999"])
            .prop_map(|s| Arg::Text(s.into())),
    ]
}

const MODULES: u64 = srmr_lattice::limits::MAX_MODULES as u64;
const STEPS: u64 = srmr_lattice::limits::MAX_STEPS as u64;

fn input(kind: Kind) -> impl Strategy<Value = Arg> {
    let seeds = match kind {
        Kind::Shape => seeds().shapes.len(),
        Kind::Rules => seeds().rules.len(),
        Kind::Config => seeds().configs.len(),
        Kind::Policy => seeds().policies.len(),
    };
    prop_oneof![
        8 => (0..seeds, prop::collection::vec(edit(), 0..3)).prop_map(move |(k, e)| Arg::Input(kind, k, e)),
        1 => Just(Arg::Missing),
        1 => Just(Arg::Folder),
    ]
}

fn output(name: &'static str) -> impl Strategy<Value = Arg> {
    prop_oneof![
        8 => Just(Arg::Output(name)),
        1 => Just(Arg::Folder),
        1 => Just(Arg::Missing),
        1 => Just(Arg::Output("same.out")),
    ]
}

fn flag(name: &'static str, value: impl Strategy<Value = Arg>) -> impl Strategy<Value = Vec<Arg>> {
    value.prop_map(move |v| vec![Arg::Text(name.into()), v])
}

fn text_arg(options: &'static [&'static str]) -> impl Strategy<Value = Arg> {
    prop::sample::select(options).prop_map(|s| Arg::Text(s.into()))
}

/// Some of `flags`, each at most once, in random order.
fn some_of(flags: Vec<BoxedStrategy<Vec<Arg>>>) -> impl Strategy<Value = Vec<Arg>> {
    let n = flags.len();
    (
        flags
            .into_iter()
            .map(|f| prop::option::weighted(0.4, f))
            .collect::<Vec<_>>(),
        prop::collection::vec(any::<u32>(), n).prop_map(|keys| {
            let mut order: Vec<usize> = (0..keys.len()).collect();
            order.sort_by_key(|&i| keys[i]);
            order
        }),
    )
        .prop_map(|(chosen, order)| {
            order
                .into_iter()
                .filter_map(|i| chosen[i].clone())
                .flatten()
                .collect()
        })
}

fn controller_flags() -> Vec<BoxedStrategy<Vec<Arg>>> {
    vec![
        flag("--controller", text_arg(&["hand", "random", "bogus", ""])).boxed(),
        flag("--rules", input(Kind::Rules)).boxed(),
        flag("--policy", input(Kind::Policy)).boxed(),
        flag("--modules", count(8, MODULES)).boxed(),
        flag("--shape", input(Kind::Shape)).boxed(),
        flag("--steps", count(6, STEPS)).boxed(),
        flag("--seed", prop_oneof![any::<u64>().prop_map(|s| Arg::Text(s.to_string())), Just(Arg::Text("-3".into()))]).boxed(),
        flag("--order", text_arg(&["shuffled", "fixed", "random", "bogus"])).boxed(),
    ]
}

fn command_line() -> impl Strategy<Value = Vec<Arg>> {
    let play = {
        let mut f = controller_flags();
        f.extend([
            Just(vec![Arg::Text("--show".into())]).boxed(),
            flag("--svg", output("f.svg")).boxed(),
            flag("--gif", output("a.gif")).boxed(),
            flag("--trace", output("t.jsonl")).boxed(),
            flag("--frames", text_arg(&["0,1,2", "0", "99", "1,,2", "-1", "0,3,6"])).boxed(),
        ]);
        some_of(f).prop_map(|a| [vec![Arg::Text("play".into())], a].concat())
    };
    let eval = {
        let mut f = controller_flags();
        f.extend([
            flag("--runs", count(3, srmr_learn::MAX_RUNS)).boxed(),
            Just(vec![Arg::Text("--json".into())]).boxed(),
        ]);
        some_of(f).prop_map(|a| [vec![Arg::Text("eval".into())], a].concat())
    };
    let train = some_of(vec![
        flag("--config", input(Kind::Config)).boxed(),
        flag("--set", override_flag(CHEAP_NUMBERS).prop_map(Arg::Text)).boxed(),
        flag("--set", override_flag(CHEAP_NUMBERS).prop_map(Arg::Text)).boxed(),
        flag("--learner", text_arg(&["gaps", "llgaps", "q-learning", "sarsa", "bogus"])).boxed(),
        flag("--mode", text_arg(&["centralized", "distributed", "bogus"])).boxed(),
        flag("--modules", count(6, MODULES)).boxed(),
        flag("--seed", any::<u64>().prop_map(|s| Arg::Text(s.to_string()))).boxed(),
        flag("--curve", output("c.csv")).boxed(),
        Just(vec![Arg::Text("--check".into())]).boxed(),
    ])
    .prop_flat_map(|a| {
        // Always a small learning run: --episodes and --steps given.
        (Just(a), count(4, srmr_learn::MAX_EPISODES), count(5, STEPS), output("out.json"))
    })
    .prop_map(|(a, e, t, o)| {
        [
            vec![Arg::Text("train".into()), Arg::Text("--quiet".into())],
            vec![Arg::Text("--episodes".into()), e, Arg::Text("--steps".into()), t],
            vec![Arg::Text("--out".into()), o],
            a,
        ]
        .concat()
    });
    let inspect = (input(Kind::Shape), prop::bool::ANY).prop_map(|(s, json)| {
        let mut a = vec![Arg::Text("inspect".into()), s];
        if json {
            a.push(Arg::Text("--json".into()));
        }
        a
    });
    let rules = (
        input(Kind::Policy),
        some_of(vec![
            flag("--top", count(9, u32::MAX as u64)).boxed(),
            flag("--runs", count(2, srmr_learn::MAX_RUNS)).boxed(),
            flag("--seed", any::<u64>().prop_map(|s| Arg::Text(s.to_string()))).boxed(),
            flag("--svg", output("r.svg")).boxed(),
            Just(vec![Arg::Text("--json".into())]).boxed(),
        ]),
    )
        .prop_map(|(p, a)| [vec![Arg::Text("rules".into()), p], a].concat());
    let reproduce = some_of(vec![
        flag("--scale", text_arg(&["tiny", "quick", "paper", "bogus"])).boxed(),
        flag("--threads", count(3, srmr::MAX_THREADS as u64)).boxed(),
        flag("--shard", text_arg(&["0/2", "1/2", "2/2", "0/0", "a/b", "1", "0/18446744073709551616"])).boxed(),
        Just(vec![Arg::Text("mini".into())]).boxed(),
        Just(vec![Arg::Text("fig99".into())]).boxed(),
    ])
    .prop_map(|a| {
        [
            vec![
                Arg::Text("reproduce".into()),
                Arg::Text("--quiet".into()),
                Arg::Text("--out".into()),
                Arg::Results,
                Arg::Text("--catalogue".into()),
                Arg::Catalogue,
            ],
            a,
        ]
        .concat()
    });
    let report = prop_oneof![
        Just(vec![Arg::Text("report".into()), Arg::Results, Arg::Text("--catalogue".into()), Arg::Catalogue]),
        Just(vec![Arg::Text("report".into()), Arg::Folder, Arg::Text("--catalogue".into()), Arg::Catalogue]),
        Just(vec![Arg::Text("report".into()), Arg::Missing]),
    ];
    let odd = prop_oneof![
        Just(vec![Arg::Text("--help".into())]),
        Just(vec![Arg::Text("--version".into())]),
        Just(vec![Arg::Text("bogus".into())]),
        Just(vec![]),
        Just(vec![Arg::Text("play".into()), Arg::Text("--bogus".into())]),
        Just(vec![Arg::Text("play".into()), Arg::Text("--help".into())]),
    ];
    prop_oneof![
        6 => play,
        4 => eval,
        6 => train,
        2 => inspect,
        3 => rules,
        1 => reproduce,
        1 => report,
        1 => odd,
    ]
}

/// The argument list of a case, its files made in `dir` (outputs already
/// there with some content, so that a failed run could clobber them).
fn materialize(args: &[Arg], dir: &Path, s: &Seeds) -> Vec<String> {
    for name in ["f.svg", "a.gif", "t.jsonl", "out.json", "c.csv", "r.svg", "same.out"] {
        std::fs::write(dir.join(name), "earlier\n").unwrap();
    }
    let mut made = 0;
    args.iter()
        .map(|a| match a {
            Arg::Text(t) => t.clone(),
            Arg::Output(name) => dir.join(name).display().to_string(),
            Arg::Folder => dir.display().to_string(),
            Arg::Missing => dir.join("no/such/file").display().to_string(),
            Arg::Results => {
                let r = dir.join("results");
                if !r.exists() {
                    copy_dir(&s.results, &r);
                }
                r.display().to_string()
            }
            Arg::Catalogue => s.catalogue.display().to_string(),
            Arg::Input(kind, k, edits) => {
                let (seeds, ext) = match kind {
                    Kind::Shape => (&s.shapes, "shape"),
                    Kind::Rules => (&s.rules, "rules"),
                    Kind::Config => (&s.configs, "toml"),
                    Kind::Policy => (&s.policies, "json"),
                };
                made += 1;
                let p = dir.join(format!("input{made}.{ext}"));
                std::fs::write(&p, mutate_with(&seeds[k % seeds.len()], edits, CHEAP_NUMBERS))
                    .unwrap();
                p.display().to_string()
            }
        })
        .collect()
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
    for (k, shape) in s.shapes.iter().enumerate() {
        let _ = srmr_lattice::Shape::parse(&text(shape), &k.to_string());
    }
}
