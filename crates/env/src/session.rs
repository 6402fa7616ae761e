//! One robot's episode, stepped from outside: a turn at a time (the AEC
//! view) or a time step at a time with every module's action chosen at its
//! start (the parallel view).

use crate::config::{EnvConfig, MaskKind, RewardTiming};
use srmr_lattice::draws::Shuffle;
use srmr_lattice::{stream, Action, ActionSet, Cell, Robot, SimRng, Turn};
use srmr_learn::Mode;
use std::sync::Arc;

/// Byte `b` of `SPREAD[v]` (little-endian) is bit `b` of `v`: eight bits
/// written as eight 0/1 bytes by one copy.
pub(crate) static SPREAD: [u64; 256] = {
    let mut table = [0u64; 256];
    let mut v = 0;
    while v < 256 {
        let mut b = 0;
        while b < 8 {
            table[v] |= ((v >> b & 1) as u64) << (8 * b);
            b += 1;
        }
        v += 1;
    }
    table
};

/// What one turn did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TurnOutcome {
    /// The module that took the turn.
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

/// A robot's episode under an [`EnvConfig`], driven by actions from
/// outside. Turn orders are drawn from `stream(seed, 0)` exactly as
/// `srmr play --seed seed` draws them, so a controller that uses no random
/// numbers (the hand-designed gait) sees the same turns in both.
#[derive(Clone, Debug)]
pub struct Session {
    config: Arc<EnvConfig>,
    robot: Robot,
    rng: SimRng,
    /// This step's turns, in order.
    order: Vec<usize>,
    shuffle: Shuffle,
    /// How many of this step's turns were taken.
    next: usize,
    t: usize,
    episode_start: Vec<Cell>,
    step_start: Vec<Cell>,
    /// Each module's reward paid at the last step's end (zero otherwise).
    rewards: Vec<f64>,
    /// Moves that failed this episode.
    failed: u64,
}

impl Session {
    /// A session at the start of an episode seeded with `seed`.
    pub fn new(config: Arc<EnvConfig>, seed: u64) -> Session {
        let n = config.modules();
        let mut session = Session {
            robot: config.world.start.clone(),
            rng: stream(seed, 0),
            order: vec![0; n],
            shuffle: Shuffle::new(n),
            next: 0,
            t: 0,
            episode_start: Vec::new(),
            step_start: Vec::new(),
            rewards: vec![0.0; n],
            failed: 0,
            config,
        };
        session.reset(None);
        session
    }

    /// Starts a new episode from the world's start. With a seed, turn
    /// orders start again from `stream(seed, 0)`; without, they go on from
    /// where the last episode left them.
    pub fn reset(&mut self, seed: Option<u64>) {
        if let Some(seed) = seed {
            self.rng = stream(seed, 0);
        }
        self.robot.clone_from(&self.config.world.start);
        self.t = 0;
        self.failed = 0;
        self.rewards.iter_mut().for_each(|r| *r = 0.0);
        self.episode_start.clone_from(&self.robot.cells().to_vec());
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

    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The time step, `0..=T` (`T` once the episode is over).
    pub fn t(&self) -> usize {
        self.t
    }

    /// The episode has run its `T` steps.
    pub fn is_over(&self) -> bool {
        self.t == self.config.steps
    }

    /// Whether no turn of this step was taken yet.
    pub fn at_step_start(&self) -> bool {
        self.next == 0
    }

    /// The module whose turn it is (None once the episode is over).
    pub fn current(&self) -> Option<usize> {
        (!self.is_over()).then(|| self.order[self.next])
    }

    /// This step's turns, in order.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Moves that failed this episode.
    pub fn failed_moves(&self) -> u64 {
        self.failed
    }

    /// Each module's reward paid at the end of the last step (all zero
    /// between steps, and before the last under [`RewardTiming::Episode`]).
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// The observation index of `module` now (the row of a tabular policy).
    pub fn observe(&self, module: usize) -> usize {
        self.config.space.observe(&self.turn(module))
    }

    #[inline(always)]
    fn turn(&self, module: usize) -> Turn<'_> {
        Turn::new(&self.robot, module, self.t.min(self.config.steps))
    }

    /// The observation of `module` as bits, lowest first, into `out` (one
    /// byte, 0 or 1, per bit of the observation space).
    pub fn write_observation(&self, module: usize, out: &mut [u8]) {
        write_bits(self.observe(module), out);
    }

    /// The actions `module`'s mask marks legal now; NOP always.
    pub fn mask(&mut self, module: usize) -> ActionSet {
        let turn = self.turn(module);
        self.mask_of(&turn, || self.config.space.observe(&turn))
    }

    /// The mask of a turn; `o` gives its observation index, asked for only
    /// by the `allowed` masks.
    #[inline(always)]
    fn mask_of(&self, turn: &Turn<'_>, o: impl FnOnce() -> usize) -> ActionSet {
        match self.config.mask {
            MaskKind::Executable => turn.executable().with(Action::Nop),
            MaskKind::Allowed => self.config.space.allowed(o()),
        }
    }

    /// Writes `mask(module)` as nine bytes, 0 or 1, in action order.
    pub fn write_mask(&mut self, module: usize, out: &mut [u8]) {
        write_mask_bits(self.mask(module), out);
    }

    /// [`Session::write_observation`] and [`Session::write_mask`] from one
    /// reading of the module's cells.
    #[inline(always)]
    pub fn write_row(&self, module: usize, obs: &mut [u8], mask: &mut [u8]) {
        if self.config.space.is_moore() {
            // The default space on a path of its own: inlined into the
            // batch's loop, the general one's branches and stack made a row
            // half as dear again (callgrind).
            let turn = self.turn(module);
            let o = turn.observation().index();
            obs[..8].copy_from_slice(&SPREAD[o].to_le_bytes());
            write_mask_bits(self.mask_of(&turn, || o), mask);
        } else {
            self.write_any_row(module, obs, mask)
        }
    }

    /// [`Session::write_row`] of any observation space, out of line: the
    /// Moore space's rows, the default, are written without its branches.
    #[inline(never)]
    fn write_any_row(&self, module: usize, obs: &mut [u8], mask: &mut [u8]) {
        let turn = self.turn(module);
        let o = self.config.space.observe(&turn);
        write_bits(o, obs);
        write_mask_bits(self.mask_of(&turn, || o), mask);
    }

    /// The current module takes `action`. A move that does not execute is a
    /// failed action (counted), never an error. None once the episode is over.
    pub fn act(&mut self, action: Action) -> Option<TurnOutcome> {
        let module = self.current()?;
        let from = self.robot.cell(module);
        let to = self.robot.try_move(module, action).unwrap_or(from);
        let failed = action != Action::Nop && to == from;
        self.failed += failed as u64;
        self.next += 1;
        let step_ended = self.next == self.order.len();
        if step_ended {
            self.end_step();
        } else if self.next == 1 {
            self.rewards.iter_mut().for_each(|r| *r = 0.0);
        }
        Some(TurnOutcome {
            module,
            action,
            from,
            to,
            failed,
            step_ended,
        })
    }

    /// One time step with `actions[i]` chosen by module `i` from what it
    /// observed at the step's start: the turns then run in this step's
    /// order, and a move no longer possible when its turn comes fails. Under
    /// the `random` order a module may have several turns (each tries its
    /// action) or none. Sets `failed[i]` when some turn of module `i` failed.
    /// Call only at a step's start ([`Session::at_step_start`]); returns
    /// false (and does nothing) when the episode is over.
    pub fn step(&mut self, actions: &[Action], failed: &mut [bool]) -> bool {
        assert!(self.at_step_start(), "a parallel step starts a time step");
        assert_eq!(actions.len(), self.robot.len(), "one action per module");
        if self.is_over() {
            return false;
        }
        failed.iter_mut().for_each(|f| *f = false);
        for k in 0..self.order.len() {
            let module = self.order[k];
            let action = actions[module];
            let moved = self.robot.try_move(module, action).is_some();
            let fail = action != Action::Nop && !moved;
            failed[module] |= fail;
            self.failed += fail as u64;
        }
        self.next = self.order.len();
        self.end_step();
        true
    }

    /// Pays the step's rewards and begins the next step.
    fn end_step(&mut self) {
        self.t += 1;
        let last = self.is_over();
        let start = match self.config.rewards {
            RewardTiming::Step => Some(&self.step_start),
            RewardTiming::Episode => last.then_some(&self.episode_start),
        };
        match start {
            Some(start) => {
                let task = &self.config.world.task;
                let now = self.robot.cells();
                match self.config.mode {
                    Mode::Centralized => {
                        let r = task.robot_reward(start, now);
                        self.rewards.iter_mut().for_each(|v| *v = r);
                    }
                    Mode::Distributed => {
                        for ((v, &a), &b) in self.rewards.iter_mut().zip(start).zip(now) {
                            *v = task.module_reward(a, b);
                        }
                    }
                }
            }
            None => self.rewards.iter_mut().for_each(|r| *r = 0.0),
        }
        if !last {
            self.begin_step();
        }
    }

    /// The task's reward of the episode so far (from its start to now):
    /// the robot's, and each module's.
    pub fn episode_rewards(&self) -> srmr_lattice::Rewards {
        self.config
            .world
            .task
            .rewards(&self.episode_start, self.robot.cells())
    }

    /// The task's success measure now ([`srmr_lattice::Task::success`]).
    pub fn success(&self) -> Option<f64> {
        self.config.world.task.success(self.robot.cells())
    }
}

/// An observation's bits, lowest first, a byte (0 or 1) each, into `out`.
fn write_bits(o: usize, out: &mut [u8]) {
    for (c, chunk) in out.chunks_mut(8).enumerate() {
        let bytes = SPREAD[o >> (8 * c) & 0xff].to_le_bytes();
        // A whole chunk as one store, where a copy of any length called
        // `memcpy`.
        match <&mut [u8; 8]>::try_from(&mut *chunk) {
            Ok(whole) => *whole = bytes,
            Err(_) => chunk.copy_from_slice(&bytes[..chunk.len()]),
        }
    }
}

/// A mask as nine bytes, 0 or 1, in action order.
fn write_mask_bits(mask: ActionSet, out: &mut [u8]) {
    let bits = mask.bits() as usize;
    out[..8].copy_from_slice(&SPREAD[bits & 0xff].to_le_bytes());
    out[8] = (bits >> 8) as u8;
}

impl crate::model::Model for Session {
    type Config = EnvConfig;
    type Action = Action;
    const ACTIONS: usize = 9;

    fn start(config: Arc<EnvConfig>, seed: u64) -> Session {
        Session::new(config, seed)
    }
    fn modules_of(config: &EnvConfig) -> usize {
        config.modules()
    }
    fn bits_of(config: &EnvConfig) -> usize {
        config.observation_bits()
    }
    fn reset(&mut self, seed: Option<u64>) {
        Session::reset(self, seed)
    }
    #[inline]
    fn step(&mut self, actions: &[Action], failed: &mut [bool]) -> bool {
        Session::step(self, actions, failed)
    }
    #[inline]
    fn act(&mut self, action: Action) -> Option<(usize, bool, bool)> {
        Session::act(self, action).map(|t| (t.module, t.failed, t.step_ended))
    }
    fn rewards(&self) -> &[f64] {
        Session::rewards(self)
    }
    fn is_over(&self) -> bool {
        Session::is_over(self)
    }
    fn at_step_start(&self) -> bool {
        Session::at_step_start(self)
    }
    fn current(&self) -> Option<usize> {
        Session::current(self)
    }
    #[inline]
    fn write_observation(&self, module: usize, out: &mut [u8]) {
        Session::write_observation(self, module, out)
    }
    #[inline]
    fn write_mask(&mut self, module: usize, out: &mut [u8]) {
        Session::write_mask(self, module, out)
    }
    #[inline(always)]
    fn write_row(&mut self, module: usize, obs: &mut [u8], mask: &mut [u8]) {
        Session::write_row(self, module, obs, mask)
    }
}
