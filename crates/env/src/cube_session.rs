//! One 3D robot's episode (`docs/cubes.md`), stepped from outside with the
//! semantics of the 2D [`crate::Session`]: turns in the seeded order, or
//! time steps with every action chosen at the step's start.

use crate::config::{MaskKind, RewardTiming};
use crate::cube_config::CubeConfig;
use crate::session::SPREAD;
use srmr_cubes::{Action, ActionSet, Cell, Robot};
use srmr_lattice::draws::Shuffle;
use srmr_lattice::{stream, SimRng, Task};
use srmr_learn::{Mode, SupportKind};
use std::sync::Arc;

/// What one turn did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CubeTurn {
    pub module: usize,
    pub action: Action,
    pub from: Cell,
    /// `from` when the action was NOP or failed.
    pub to: Cell,
    /// A move (not NOP) that did not execute.
    pub failed: bool,
    /// The turn was the last of its time step: rewards were paid.
    pub step_ended: bool,
}

/// A 3D robot's episode under a [`CubeConfig`]. Turn orders come from
/// `stream(seed, 0)` alone, as in 2D and as [`srmr_cubes::Episode::run`]
/// draws them for a controller that draws no numbers.
#[derive(Clone, Debug)]
pub struct CubeSession {
    config: Arc<CubeConfig>,
    robot: Robot,
    rng: SimRng,
    order: Vec<usize>,
    shuffle: Shuffle,
    next: usize,
    t: usize,
    /// Each module's cell at the episode's start, and at the step's.
    episode_start: Vec<Cell>,
    step_start: Vec<Cell>,
    rewards: Vec<f64>,
    failed: u64,
}

impl CubeSession {
    pub fn new(config: Arc<CubeConfig>, seed: u64) -> CubeSession {
        let n = config.modules();
        let mut session = CubeSession {
            robot: config.start.clone(),
            rng: stream(seed, 0),
            order: vec![0; n],
            shuffle: Shuffle::new(n),
            next: 0,
            t: 0,
            episode_start: Vec::with_capacity(n),
            step_start: Vec::with_capacity(n),
            rewards: vec![0.0; n],
            failed: 0,
            config,
        };
        session.reset(None);
        session
    }

    /// A new episode from the start block; with a seed, turn orders start
    /// again from `stream(seed, 0)`.
    pub fn reset(&mut self, seed: Option<u64>) {
        if let Some(seed) = seed {
            self.rng = stream(seed, 0);
        }
        self.robot.clone_from(&self.config.start);
        self.t = 0;
        self.failed = 0;
        self.rewards.fill(0.0);
        self.episode_start.clear();
        self.episode_start.extend_from_slice(self.robot.cells());
        self.begin_step();
    }

    fn begin_step(&mut self) {
        self.next = 0;
        self.step_start.clear();
        self.step_start.extend_from_slice(self.robot.cells());
        self.config
            .order
            .fill_with(&self.shuffle, &mut self.order, &mut self.rng);
    }

    pub fn config(&self) -> &CubeConfig {
        &self.config
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub fn t(&self) -> usize {
        self.t
    }

    pub fn is_over(&self) -> bool {
        self.t == self.config.steps
    }

    pub fn at_step_start(&self) -> bool {
        self.next == 0
    }

    pub fn current(&self) -> Option<usize> {
        (!self.is_over()).then(|| self.order[self.next])
    }

    pub fn order(&self) -> &[usize] {
        &self.order
    }

    pub fn failed_moves(&self) -> u64 {
        self.failed
    }

    /// Each module's reward paid at the end of the last step.
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// The observation of `module`: 18 bits (26 with corners), then the
    /// support bit when the space has it (K12).
    pub fn observe(&self, module: usize) -> u32 {
        let around = self.robot.around(module);
        let cells = if self.config.corners {
            around.observation_with_corners()
        } else {
            around.observation()
        };
        cells | (self.unsupported(module) as u32) << self.config.cell_bits()
    }

    fn unsupported(&self, module: usize) -> bool {
        match self.config.space.support {
            SupportKind::None => false,
            SupportKind::OneHop => self.robot.unsupported(module, false),
            SupportKind::MultiHop => self.robot.unsupported(module, true),
        }
    }

    /// The observation as 0/1 bytes, lowest bit first.
    pub fn write_observation(&self, module: usize, out: &mut [u8]) {
        let o = self.observe(module) as usize;
        for (c, chunk) in out.chunks_mut(8).enumerate() {
            let bytes = SPREAD[o >> (8 * c) & 0xff].to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
    }

    /// The actions `module`'s mask marks legal now; NOP always. Allowed:
    /// what its policy may choose (all 19, the pre-screened set, NOP alone
    /// under a set support bit).
    pub fn mask(&mut self, module: usize) -> ActionSet {
        match self.config.mask {
            MaskKind::Executable => self.robot.executable_mut(module).with(Action::NOP),
            MaskKind::Allowed => {
                let cells = self.robot.around(module).observation();
                let o = cells | (self.unsupported(module) as u32) << 18;
                self.config.space.allowed(o)
            }
        }
    }

    /// Writes `mask(module)` as 19 bytes, 0 or 1, in action order.
    pub fn write_mask(&mut self, module: usize, out: &mut [u8]) {
        let bits = self.mask(module).0 as usize;
        for (c, chunk) in out[..Action::COUNT].chunks_mut(8).enumerate() {
            let bytes = SPREAD[bits >> (8 * c) & 0xff].to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
    }

    /// The current module takes `action`; a move that does not execute
    /// fails (counted). None once the episode is over.
    pub fn act(&mut self, action: Action) -> Option<CubeTurn> {
        let module = self.current()?;
        let from = self.robot.cell(module);
        let to = self.robot.try_move(module, action).unwrap_or(from);
        let failed = action != Action::NOP && to == from;
        self.failed += failed as u64;
        self.next += 1;
        let step_ended = self.next == self.order.len();
        if step_ended {
            self.end_step();
        } else if self.next == 1 {
            self.rewards.fill(0.0);
        }
        Some(CubeTurn {
            module,
            action,
            from,
            to,
            failed,
            step_ended,
        })
    }

    /// One time step, `actions[i]` chosen by module `i` at its start; the
    /// turns run in the step's order and a move no longer possible fails
    /// (`failed[i]`). Call at a step's start; false once over.
    pub fn step(&mut self, actions: &[Action], failed: &mut [bool]) -> bool {
        assert!(self.at_step_start(), "a parallel step starts a time step");
        assert_eq!(actions.len(), self.robot.len(), "one action per module");
        if self.is_over() {
            return false;
        }
        failed.fill(false);
        for k in 0..self.order.len() {
            let module = self.order[k];
            let action = actions[module];
            let moved = self.robot.try_move(module, action).is_some();
            let fail = action != Action::NOP && !moved;
            failed[module] |= fail;
            self.failed += fail as u64;
        }
        self.next = self.order.len();
        self.end_step();
        true
    }

    /// Pays the step's rewards (the task's; East: the displacement) and
    /// begins the next step.
    fn end_step(&mut self) {
        self.t += 1;
        let last = self.is_over();
        let from = match self.config.rewards {
            RewardTiming::Step => Some(&self.step_start),
            RewardTiming::Episode => last.then_some(&self.episode_start),
        };
        match from {
            Some(from) => {
                let (task, cells) = (&self.config.task, self.robot.cells());
                match self.config.mode {
                    Mode::Distributed if task.is_east() => {
                        for ((r, c), s) in self.rewards.iter_mut().zip(cells).zip(from) {
                            *r = (c.x - s.x) as f64;
                        }
                    }
                    Mode::Distributed => {
                        self.rewards.copy_from_slice(&rewards(task, from, cells).1)
                    }
                    Mode::Centralized => self.rewards.fill(robot_reward(task, from, cells)),
                }
            }
            None => self.rewards.fill(0.0),
        }
        if !last {
            self.begin_step();
        }
    }

    /// The episode's reward so far under the task: the robot's, and each
    /// module's.
    pub fn episode_rewards(&self) -> (f64, Vec<f64>) {
        rewards(&self.config.task, &self.episode_start, self.robot.cells())
    }
}

/// The robot's and each module's reward from `from` to `to`: for East the
/// displacement exactly as 3D learning pays it (the mean for the robot),
/// else the task's (docs/cubes.md K13).
fn rewards(task: &Task, from: &[Cell], to: &[Cell]) -> (f64, Vec<f64>) {
    if task.is_east() {
        let modules: Vec<f64> = to
            .iter()
            .zip(from)
            .map(|(c, s)| (c.x - s.x) as f64)
            .collect();
        return (modules.iter().sum::<f64>() / modules.len() as f64, modules);
    }
    let r = srmr_learn::cube_rewards(task, from, to);
    (r.robot, r.modules)
}

/// The robot's reward alone, with no allocation for East.
fn robot_reward(task: &Task, from: &[Cell], to: &[Cell]) -> f64 {
    if task.is_east() {
        let moved: f64 = to.iter().zip(from).map(|(c, s)| (c.x - s.x) as f64).sum();
        return moved / to.len() as f64;
    }
    rewards(task, from, to).0
}

impl crate::model::Model for CubeSession {
    type Config = CubeConfig;
    type Action = Action;
    const ACTIONS: usize = Action::COUNT;

    fn start(config: Arc<CubeConfig>, seed: u64) -> CubeSession {
        CubeSession::new(config, seed)
    }
    fn modules_of(config: &CubeConfig) -> usize {
        config.modules()
    }
    fn bits_of(config: &CubeConfig) -> usize {
        config.observation_bits()
    }
    fn reset(&mut self, seed: Option<u64>) {
        CubeSession::reset(self, seed)
    }
    fn step(&mut self, actions: &[Action], failed: &mut [bool]) -> bool {
        CubeSession::step(self, actions, failed)
    }
    fn act(&mut self, action: Action) -> Option<(usize, bool, bool)> {
        CubeSession::act(self, action).map(|t| (t.module, t.failed, t.step_ended))
    }
    fn rewards(&self) -> &[f64] {
        CubeSession::rewards(self)
    }
    fn is_over(&self) -> bool {
        CubeSession::is_over(self)
    }
    fn at_step_start(&self) -> bool {
        CubeSession::at_step_start(self)
    }
    fn current(&self) -> Option<usize> {
        CubeSession::current(self)
    }
    fn write_observation(&self, module: usize, out: &mut [u8]) {
        CubeSession::write_observation(self, module, out)
    }
    fn write_mask(&mut self, module: usize, out: &mut [u8]) {
        CubeSession::write_mask(self, module, out)
    }
}
