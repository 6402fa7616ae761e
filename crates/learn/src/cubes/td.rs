//! Q-learning and Sarsa on cubes (section 4.2.1 of the paper, in 3D): one
//! shared table over observations met, Boltzmann exploration, a transition
//! per module from one of its turns to its next, rewarded with its East
//! displacement; the last transitions of an episode are terminal.

use super::policy::{boltzmann, CubePolicy, CubeSpace, A};
use super::task::{cube_task, plane};
use super::train::CubeTrained;
use crate::config::{LearnConfig, Learner};
use rand::{Rng, RngExt};
use rustc_hash::FxHashMap;
use srmr_cubes::{Action, Cell, Controller, Episode, Turn};
use srmr_lattice::Task;

struct CubeTd {
    sarsa: bool,
    q: FxHashMap<u32, [f64; A]>,
    gamma: f64,
    alpha: f64,
    beta: f64,
    /// Per module: its last turn's observation, action and cell.
    pending: Vec<Option<(u32, Action, Cell)>>,
    task: Task,
}

impl CubeTd {
    fn row(&self, o: u32) -> [f64; A] {
        self.q.get(&o).copied().unwrap_or([0.0; A])
    }

    /// A module's reward for a move: its East displacement (the paper's),
    /// or the task's (K13).
    fn reward(&self, from: Cell, to: Cell) -> f64 {
        if self.task.is_east() {
            (to.x - from.x) as f64
        } else {
            self.task.module_reward(plane(from), plane(to))
        }
    }

    fn add(&mut self, o: u32, a: Action, target: f64) {
        let alpha = self.alpha;
        let q = &mut self.q.entry(o).or_insert([0.0; A])[a.index()];
        *q += alpha * (target - *q);
    }
}

impl Controller for CubeTd {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let o = turn.observation();
        let x = turn.robot().cell(turn.module);
        let row = self.row(o);
        let (_, cum) = boltzmann(&row, self.beta, (1 << A) - 1);
        let u: f64 = rng.random();
        let next =
            Action::from_index(cum.iter().map(|&c| (u >= c) as usize).sum()).expect("one of 19");
        if let Some((po, pa, px)) = self.pending[turn.module] {
            let future = if self.sarsa {
                row[next.index()]
            } else {
                row.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v))
            };
            let r = self.reward(px, x);
            self.add(po, pa, r + self.gamma * future);
        }
        self.pending[turn.module] = Some((o, next, x));
        next
    }
}

pub(crate) fn train_td(config: &LearnConfig, seed: u64) -> CubeTrained {
    let mut rng = srmr_lattice::stream(seed, 0);
    let (alpha, beta) = (config.alpha(), config.beta());
    let mut td = CubeTd {
        sarsa: config.learner == Learner::Sarsa,
        q: FxHashMap::default(),
        gamma: config.gamma,
        alpha: 0.0,
        beta: 1.0,
        pending: Vec::new(),
        task: cube_task(&config.task).expect("a checked task"),
    };
    let start = config.cube_start();
    let episode = Episode {
        steps: config.steps,
        order: config.order,
    };
    let mut curve = Vec::with_capacity(config.episodes as usize);
    for e in 0..config.episodes {
        (td.alpha, td.beta) = (alpha.at(e), beta.at(e));
        td.pending = vec![None; config.modules];
        let mut robot = start.clone();
        let start_cells = if td.task.is_east() {
            Vec::new()
        } else {
            robot.cells().to_vec()
        };
        let result = episode.run(&mut robot, &mut td, &mut rng, &mut ());
        for (m, pending) in std::mem::take(&mut td.pending).into_iter().enumerate() {
            if let Some((o, a, from)) = pending {
                let r = td.reward(from, robot.cell(m));
                td.add(o, a, r);
            }
        }
        curve.push(if td.task.is_east() {
            result.reward()
        } else {
            super::task::cube_rewards(&td.task, &start_cells, robot.cells()).robot
        });
    }
    // Tested as the 2D baselines are: Boltzmann over Q at the final beta.
    let mut policy = CubePolicy {
        space: CubeSpace::of(config),
        ..CubePolicy::new(beta.at(config.episodes))
    };
    let mut rows: Vec<(u32, [f64; A])> = td.q.into_iter().collect();
    rows.sort_unstable_by_key(|r| r.0);
    for (o, q) in rows {
        policy.set_row(o, &q);
    }
    CubeTrained {
        policies: vec![policy],
        curve,
    }
}
