//! Q-learning and Sarsa baselines (section 4.2.1): one shared table over
//! observations, a transition per module from one of its turns to its next.

use crate::sampling::sample;
use crate::softmax::boltzmann;
use crate::space::ObservationSpace;
use rand::Rng;
use serde::{Deserialize, Serialize};
use srmr_lattice::{Action, Cell, Controller, Episode, Rewards, Robot, Task, Turn};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TdKind {
    /// Off-policy: bootstraps on `max_a' Q(o', a')`.
    QLearning,
    /// On-policy: bootstraps on `Q(o', a')` for the action `a'` taken next.
    Sarsa,
}

/// A module's last turn, waiting for its next observation.
#[derive(Clone, Copy, Debug)]
struct Pending {
    o: usize,
    a: Action,
    at: Cell,
}

/// A temporal-difference learner with Boltzmann exploration. The reward of a
/// transition is the module's own reward under the task over its action
/// (the paper's: its East displacement). At the end of an episode the last
/// transitions are terminal (no bootstrap).
#[derive(Clone, Debug)]
pub struct TdLearner {
    pub kind: TdKind,
    pub space: ObservationSpace,
    /// `Q[o * 9 + a]`.
    pub q: Vec<f64>,
    pub gamma: f64,
    alpha: f64,
    beta: f64,
    pending: Vec<Option<Pending>>,
    task: Task,
}

impl TdLearner {
    pub fn new(kind: TdKind, space: ObservationSpace, q: Vec<f64>, gamma: f64) -> TdLearner {
        TdLearner {
            kind,
            space,
            q,
            gamma,
            alpha: 0.0,
            beta: 1.0,
            pending: Vec::new(),
            task: Task::default(),
        }
    }

    /// The same learner rewarded for `task` (default: East locomotion).
    pub fn with_task(self, task: Task) -> TdLearner {
        TdLearner { task, ..self }
    }

    /// Runs one learning episode with rate `alpha` and inverse temperature `beta`.
    pub fn learn<R: Rng + ?Sized>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        alpha: f64,
        beta: f64,
        rng: &mut R,
    ) -> Rewards {
        self.alpha = alpha;
        self.beta = beta;
        self.pending = vec![None; robot.len()];
        let start = (!self.task.is_east()).then(|| robot.cells().to_vec());
        let result = episode.run(robot, self, rng, &mut ());
        for (m, pending) in std::mem::take(&mut self.pending).into_iter().enumerate() {
            if let Some(p) = pending {
                let r = self.task.module_reward(p.at, robot.cell(m));
                let q = &mut self.q[p.o * 9 + p.a.index()];
                *q += alpha * (r - *q);
            }
        }
        match start {
            None => result.east_rewards(),
            Some(start) => self.task.rewards(&start, robot.cells()),
        }
    }

    fn row(&self, o: usize) -> &[f64; 9] {
        self.q[o * 9..o * 9 + 9].try_into().expect("9 actions")
    }
}

impl Controller for TdLearner {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let o = self.space.observe(turn);
        let allowed = self.space.allowed(o);
        let at = turn.cell();
        let explore = |q: &[f64; 9], rng: &mut R| sample(&boltzmann(q, self.beta, allowed), rng);
        let next = match self.kind {
            TdKind::QLearning => {
                if let Some(p) = self.pending[turn.module] {
                    let best = allowed
                        .iter()
                        .map(|a| self.row(o)[a.index()])
                        .fold(f64::NEG_INFINITY, f64::max);
                    let target = self.task.module_reward(p.at, at) + self.gamma * best;
                    let q = &mut self.q[p.o * 9 + p.a.index()];
                    *q += self.alpha * (target - *q);
                }
                explore(self.row(o), rng)
            }
            TdKind::Sarsa => {
                let next = explore(self.row(o), rng);
                if let Some(p) = self.pending[turn.module] {
                    let target =
                        self.task.module_reward(p.at, at) + self.gamma * self.row(o)[next.index()];
                    let q = &mut self.q[p.o * 9 + p.a.index()];
                    *q += self.alpha * (target - *q);
                }
                next
            }
        };
        self.pending[turn.module] = Some(Pending { o, a: next, at });
        next
    }
}
