//! What the targets start from, made once: files from the project, and
//! policies, a results directory and its trial files made by srmr.

use crate::common::{self, root, srmr};
use crate::mutate::text;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Everything the targets start from, made once: files from the project,
/// and policies, a results directory and its trial files made by srmr.
pub struct Seeds {
    pub dir: tempfile::TempDir,
    pub shapes: Vec<Vec<u8>>,
    pub rules: Vec<Vec<u8>>,
    pub configs: Vec<Vec<u8>>,
    pub policies: Vec<Vec<u8>>,
    /// `srmr adapt` configs.
    pub adapts: Vec<Vec<u8>>,
    /// JSON cell lists for `srmr inspect`, 3D and 2D.
    pub cell_lists: Vec<Vec<u8>>,
    pub experiments: Vec<Vec<u8>>,
    pub tunings: Vec<Vec<u8>>,
    pub paper: Vec<Vec<u8>>,
    /// A results directory of the mini catalogue, and its trial files.
    pub results: PathBuf,
    pub trials: Vec<Vec<u8>>,
    pub manifests: Vec<Vec<u8>>,
    /// The results directory's `plan.json`, a Slurm round's record
    /// (`slurm/jobs.json`) and a running shard's claim.
    pub plans: Vec<Vec<u8>>,
    pub jobs: Vec<Vec<u8>>,
    pub claims: Vec<Vec<u8>>,
    pub catalogue: PathBuf,
}

pub fn seeds() -> &'static Seeds {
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
        vec![
            "--mode",
            "distributed",
            "--set",
            "prescreen=true",
            "--set",
            "support=\"one-hop\"",
        ],
        vec!["--learner", "q-learning", "--set", "partial_policy=true"],
        vec![
            "--set",
            "incremental=\"by-module\"",
            "--set",
            "stage_episodes=2",
        ],
    ]
    .into_iter()
    .enumerate()
    {
        let out = p(&format!("policy{k}.json"));
        let mut args = vec![
            "train",
            "--quiet",
            "--modules",
            "3",
            "--episodes",
            "3",
            "--steps",
            "4",
            "--out",
            &out,
        ];
        args.extend(extra);
        let ran = srmr(&args);
        assert_eq!(ran.status, 0, "{}", ran.err);
        policies.push(std::fs::read(&out).unwrap());
    }
    let catalogue = common::catalogue_of(dir.path(), MINI);
    let results = dir.path().join("results");
    let ran = common::reproduce_tiny(&catalogue, &results);
    assert_eq!(ran.status, 0, "{}", ran.err);
    let mut experiments: Vec<Vec<u8>> = read_all(&root().join("experiments"), "toml")
        .into_iter()
        .filter(|t| !text(t).contains("[hand_vs_learned]") && !text(t).contains("[[tuned]]"))
        .collect();
    experiments.push(MINI.as_bytes().to_vec());
    let configs = vec![
        b"modules = 4\nepisodes = 5\nsteps = 5\n".to_vec(),
        b"learner = \"llgaps\"\nmodules = 6\nepisodes = 5\nobservation = \"extended\"\n[alpha]\nstart = 0.005\nend = 1e-5\nepisodes = 1500\n[test]\nsteps = 5\nruns = 2\n".to_vec(),
        b"mode = \"distributed\"\nprescreen = true\nsupport = \"multi-hop\"\nepisodes = 3\nmodules = 5\n[beta]\nstart = 1.0\nend = 3.0\nepisodes = 7000\n".to_vec(),
        b"incremental = \"by-side\"\nmodules = 9\nepisodes = 2\nstage_episodes = 1\npartial_policy = true\npartial_strength = 5.0\ninit = \"zeros\"\n".to_vec(),
    ];
    let adapts = vec![
        b"modules = 4\nepisodes = 8\nsteps = 5\n[adapt]\nsmooth = 2\n[[change]]\nepisode = 4\nfail = 1\n".to_vec(),
        b"mode = \"distributed\"\nmodules = 6\nepisodes = 9\nsteps = 4\n[adapt]\nsmooth = 3\n[[change]]\nepisode = 3\nadd = [[0, 2]]\n[[change]]\nepisode = 6\nremove = [6]\n".to_vec(),
        b"modules = 4\nepisodes = 6\nsteps = 4\n[adapt]\nregime = \"long-run\"\noffline = 3\nsmooth = 2\n[[change]]\nstep = 8\nterrain = \"step:height=1\"\n[[change]]\nstep = 16\ntask = \"goal:x=-3,y=0\"\n".to_vec(),
    ];
    let cell_lists = vec![
        br#"{"cells": [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 1, 0]], "obstacles": [[3, 0, 0]]}"#
            .to_vec(),
        br#"{"cells": [[0, 0], [1, 0], [1, 1]], "obstacles": [[3, 0]]}"#.to_vec(),
    ];
    Seeds {
        adapts,
        cell_lists,
        shapes: read_all(&root().join("tests/shapes"), "shape"),
        rules: vec![std::fs::read(root().join("crates/control/rules/hand.rules")).unwrap()],
        configs,
        policies,
        paper: vec![std::fs::read(root().join("experiments/paper-results.toml")).unwrap()],
        tunings: vec![std::fs::read(root().join("experiments/tuning.toml")).unwrap()],
        trials: read_all(&results.join("trials"), "json"),
        manifests: vec![std::fs::read(results.join("manifest.json")).unwrap()],
        plans: vec![std::fs::read(results.join("plan.json")).unwrap()],
        jobs: vec![br#"[{"round": 1, "array_job": "12", "report_job": "13", "shards": 2, "tasks": [0, 1], "submitted": 1765900000}]"#.to_vec()],
        claims: vec![br#"{"shard": 0, "shards": 2, "host": "node7", "pid": 4242, "pid_start": 99, "job": "12_0", "started": 1765900000}"#.to_vec()],
        experiments,
        results,
        catalogue,
        dir,
    }
}

pub fn copy_dir(from: &Path, to: &Path) {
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

pub fn trial_names(results: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(results.join("trials"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
