//! The learning view: a trial on the viewer's world in a thread of its
//! own, its curve and its policies as they learn, read by the API.

use serde_json::{json, Value};
use srmr_lattice::World;
use srmr_learn::{train_watched, LearnConfig, Policy};
use std::sync::{Arc, Mutex, MutexGuard};

/// Most episodes a trial of the viewer may run.
pub const MAX_EPISODES: u64 = 1_000_000;
/// Points of the curve sent to the page at most (block means).
const CURVE_POINTS: usize = 200;
/// Policies are handed to the page this many times in a trial.
const SNAPSHOTS: u64 = 50;

#[derive(Default)]
struct Progress {
    episodes: u64,
    rewards: Vec<f64>,
    /// The latest policies and the episodes done when they were taken.
    snapshot: Option<(u64, Vec<Policy>)>,
    finished: bool,
}

/// A trial running (or run) beside the viewer.
pub struct Trial {
    config: LearnConfig,
    progress: Arc<Mutex<Progress>>,
}

fn lock(p: &Mutex<Progress>) -> MutexGuard<'_, Progress> {
    p.lock().unwrap_or_else(|e| e.into_inner())
}

impl Trial {
    /// Starts `config` (resolved) on `world` with `seed`.
    pub fn start(config: LearnConfig, world: World, seed: u64) -> Trial {
        let progress = Arc::new(Mutex::new(Progress {
            episodes: config.total_episodes(),
            ..Progress::default()
        }));
        let shared = Arc::clone(&progress);
        let every = (config.total_episodes() / SNAPSHOTS).max(1);
        let run = config.clone();
        std::thread::spawn(move || {
            let trained = train_watched(
                &run,
                &world,
                seed,
                |point| lock(&shared).rewards.push(point.reward),
                every,
                |done, policies| lock(&shared).snapshot = Some((done, policies.to_vec())),
            );
            let mut p = lock(&shared);
            p.snapshot = Some((p.rewards.len() as u64, trained.policies));
            p.finished = true;
        });
        Trial { config, progress }
    }

    pub fn running(&self) -> bool {
        !lock(&self.progress).finished
    }

    /// The latest policies, and the episodes done when they were taken.
    pub fn snapshot(&self) -> Option<(u64, Vec<Policy>)> {
        lock(&self.progress).snapshot.clone()
    }

    /// What the page shows: progress and the curve as block means.
    pub fn state(&self) -> Value {
        let p = lock(&self.progress);
        let block = p.rewards.len().div_ceil(CURVE_POINTS).max(1);
        let curve: Vec<[f64; 2]> = p
            .rewards
            .chunks(block)
            .enumerate()
            .map(|(k, c)| {
                [
                    ((k * block) + c.len()) as f64,
                    c.iter().sum::<f64>() / c.len() as f64,
                ]
            })
            .collect();
        json!({
            "running": !p.finished,
            "done": p.rewards.len(),
            "episodes": p.episodes,
            "curve": curve,
            "snapshot": p.snapshot.as_ref().map(|(e, _)| e),
            "learner": self.config.learner,
            "mode": self.config.mode,
        })
    }
}

/// What `GET /api/train` answers before any trial.
pub(crate) fn no_trial() -> Value {
    json!({ "running": false, "done": 0, "episodes": 0, "curve": [], "snapshot": null })
}
