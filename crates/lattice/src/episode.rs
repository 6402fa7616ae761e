//! Episodes: `T` time steps in which every module takes a turn (SPEC section 6).

use crate::action::{Action, ActionSet, Cell};
use crate::draws::{below, Shuffle};
use crate::neighbourhood::Neighbourhood;
use crate::observe::{ExtendedObservation, Observation, Support};
use crate::robot::Robot;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The order of turns inside a time step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TurnOrder {
    /// A fresh random permutation of the modules each step (the default).
    #[default]
    Shuffled,
    /// Module index order.
    Fixed,
    /// `n` draws with replacement each step: a module may go several times
    /// before another goes once (the paper's random-order test, section 5).
    Random,
}

impl TurnOrder {
    pub const ALL: [TurnOrder; 3] = [TurnOrder::Shuffled, TurnOrder::Fixed, TurnOrder::Random];

    pub fn name(self) -> &'static str {
        match self {
            TurnOrder::Shuffled => "shuffled",
            TurnOrder::Fixed => "fixed",
            TurnOrder::Random => "random",
        }
    }

    /// Fills `order` with the modules that take turns this step, in turn
    /// order, `shuffle` being of `order`'s length (kept across steps): a
    /// shuffled order is `rand`'s `order.shuffle(rng)`, a random one
    /// `rand`'s `random_range(0..n)` per turn (`crate::draws`).
    #[inline]
    pub fn fill_with<R: Rng + ?Sized>(self, shuffle: &Shuffle, order: &mut [usize], rng: &mut R) {
        let n = order.len() as u32;
        match self {
            TurnOrder::Fixed => order.iter_mut().enumerate().for_each(|(i, m)| *m = i),
            TurnOrder::Shuffled => shuffle.permutation(order, rng),
            TurnOrder::Random => order.iter_mut().for_each(|m| *m = below(rng, n) as usize),
        }
    }
}

impl fmt::Display for TurnOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TurnOrder {
    type Err = String;
    fn from_str(s: &str) -> Result<TurnOrder, String> {
        TurnOrder::ALL
            .into_iter()
            .find(|o| o.name() == s)
            .ok_or_else(|| format!("unknown turn order `{s}` (expected shuffled, fixed or random)"))
    }
}

/// A module's turn: what it can observe before it chooses.
pub struct Turn<'a> {
    /// The time step, `0..T`.
    pub t: usize,
    /// The module taking the turn.
    pub module: usize,
    robot: &'a Robot,
    ring: u8,
}

impl<'a> Turn<'a> {
    /// A turn of `module` on `robot` at step `t`.
    #[inline]
    pub fn new(robot: &'a Robot, module: usize, t: usize) -> Turn<'a> {
        let (_, ring) = robot.ring_of(module);
        Turn {
            t,
            module,
            robot,
            ring,
        }
    }

    pub fn cell(&self) -> Cell {
        self.robot.cell(self.module)
    }

    /// The 8-bit Moore observation.
    #[inline]
    pub fn observation(&self) -> Observation {
        Observation::from_neighbourhood(Neighbourhood(self.ring))
    }

    /// Which of the eight cells around the module are ground or obstacles,
    /// in the bit order of the Moore observation (`moore-blocked`).
    #[inline]
    pub fn blocked(&self) -> u8 {
        self.robot.blocked_around(self.module).0
    }

    /// The 12-bit extended observation.
    pub fn extended(&self) -> ExtendedObservation {
        self.robot.observe_extended(self.module)
    }

    /// The support bit under `protocol`.
    #[inline(always)]
    pub fn support_bit(&self, protocol: Support) -> bool {
        self.robot.support_bit(self.module, protocol)
    }

    /// [`Robot::executable`] of the module now, from the ring the turn read.
    #[inline]
    pub fn executable(&self) -> ActionSet {
        self.robot.executable_with_ring(self.module, self.ring)
    }

    /// The whole robot, for controllers that are allowed to see more than
    /// the module does (oracles, tests).
    pub fn robot(&self) -> &Robot {
        self.robot
    }
}

/// Maps what a module observes at its turn to an action.
pub trait Controller {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action;
}

impl<C: Controller + ?Sized> Controller for &mut C {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        (**self).choose(turn, rng)
    }
}

/// Watches an episode as it runs. Every method does nothing by default, and
/// `()` watches nothing, so an unwatched run pays nothing.
pub trait Observer {
    /// Before the first step.
    fn start(&mut self, _robot: &Robot) {}
    /// After each turn; `to == from` when the action failed or was NOP.
    fn turn(&mut self, _t: usize, _module: usize, _action: Action, _from: Cell, _to: Cell) {}
    /// After every module of step `t` has had its turn.
    fn step_end(&mut self, _t: usize, _robot: &Robot) {}
}

impl Observer for () {}

/// Two observers watching one episode, the first told first.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn start(&mut self, robot: &Robot) {
        self.0.start(robot);
        self.1.start(robot);
    }
    fn turn(&mut self, t: usize, module: usize, action: Action, from: Cell, to: Cell) {
        self.0.turn(t, module, action, from, to);
        self.1.turn(t, module, action, from, to);
    }
    fn step_end(&mut self, t: usize, robot: &Robot) {
        self.0.step_end(t, robot);
        self.1.step_end(t, robot);
    }
}

/// What an episode did: each module's East displacement `R_i = x_i(T) - x_i(0)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    pub displacement: Vec<i32>,
}

impl EpisodeResult {
    /// The centralized reward: the mean displacement (the centre of mass).
    pub fn reward(&self) -> f64 {
        self.displacement.iter().map(|&d| d as f64).sum::<f64>() / self.displacement.len() as f64
    }

    /// The rewards of the paper's task, East locomotion: each module's
    /// displacement, and their mean.
    pub fn east_rewards(&self) -> crate::Rewards {
        crate::Rewards {
            modules: self.displacement.iter().map(|&d| d as f64).collect(),
            robot: self.reward(),
        }
    }
}

/// An episode: `steps` time steps with turns in `order`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Episode {
    /// Time steps `T`. Default: 50, the paper's.
    pub steps: usize,
    /// Turn order inside a step. Default: shuffled.
    pub order: TurnOrder,
}

impl Default for Episode {
    fn default() -> Episode {
        Episode {
            steps: 50,
            order: TurnOrder::Shuffled,
        }
    }
}

impl Episode {
    /// Runs the episode on `robot` (changed in place).
    pub fn run<C, R, O>(
        &self,
        robot: &mut Robot,
        controller: &mut C,
        rng: &mut R,
        observer: &mut O,
    ) -> EpisodeResult
    where
        C: Controller + ?Sized,
        R: Rng + ?Sized,
        O: Observer + ?Sized,
    {
        let start: Vec<i32> = robot.cells().iter().map(|c| c.x).collect();
        let mut order = vec![0; robot.len()];
        let shuffle = Shuffle::new(order.len());
        observer.start(robot);
        for t in 0..self.steps {
            self.order.fill_with(&shuffle, &mut order, rng);
            for &module in &order {
                let (i, ring) = robot.ring_of(module);
                let turn = Turn {
                    t,
                    module,
                    robot,
                    ring,
                };
                let action = controller.choose(&turn, rng);
                let from = robot.cell(module);
                let to = robot.try_move_from(module, action, i, ring).unwrap_or(from);
                observer.turn(t, module, action, from, to);
            }
            observer.step_end(t, robot);
        }
        let displacement = robot
            .cells()
            .iter()
            .zip(&start)
            .map(|(c, x0)| c.x - x0)
            .collect();
        EpisodeResult { displacement }
    }
}

/// One turn as [`Stepper::turn`] took it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TurnTaken {
    pub t: usize,
    pub module: usize,
    pub action: Action,
    pub from: Cell,
    /// `from` when the action was NOP or failed.
    pub to: Cell,
}

/// A turn as a line of a trace (`srmr play --trace`, `srmr view`'s
/// download), its cells as `[x, y]`, its keys in this order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct TraceLine {
    pub t: usize,
    pub module: usize,
    pub action: Action,
    pub from: [i32; 2],
    pub to: [i32; 2],
}

impl From<TurnTaken> for TraceLine {
    fn from(turn: TurnTaken) -> TraceLine {
        TraceLine {
            t: turn.t,
            module: turn.module,
            action: turn.action,
            from: [turn.from.x, turn.from.y],
            to: [turn.to.x, turn.to.y],
        }
    }
}

/// An episode taken a turn at a time, with the turns, actions and random
/// numbers of [`Episode::run`] (for viewers that pause between turns; runs
/// use `Episode::run`). A step's turn order is drawn when the step before
/// ends, where `run` draws it too, so the next module is always known.
#[derive(Clone, Debug)]
pub struct Stepper {
    episode: Episode,
    order: Vec<usize>,
    shuffle: Shuffle,
    /// Turns of step `t` taken.
    next: usize,
    t: usize,
    start_x: Vec<i32>,
}

impl Stepper {
    /// The episode's start on `robot`: draws step 0's turn order.
    pub fn new<R: Rng + ?Sized>(episode: Episode, robot: &Robot, rng: &mut R) -> Stepper {
        let mut order = vec![0; robot.len()];
        let shuffle = Shuffle::new(order.len());
        if episode.steps > 0 {
            episode.order.fill_with(&shuffle, &mut order, rng);
        }
        Stepper {
            episode,
            order,
            shuffle,
            next: 0,
            t: 0,
            start_x: robot.cells().iter().map(|c| c.x).collect(),
        }
    }

    pub fn episode(&self) -> Episode {
        self.episode
    }

    /// The time step, `0..=T` (`T` once the episode is over).
    pub fn t(&self) -> usize {
        self.t
    }

    /// Turns of the current step taken so far.
    pub fn turns_taken(&self) -> usize {
        self.next
    }

    pub fn is_over(&self) -> bool {
        self.t == self.episode.steps
    }

    /// The current step's turn order.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// The module whose turn is next.
    pub fn current(&self) -> Option<usize> {
        (!self.is_over()).then(|| self.order[self.next])
    }

    /// Takes the next turn on `robot` (the robot this stepper started on);
    /// `None` once the episode is over.
    pub fn turn<C, R>(
        &mut self,
        robot: &mut Robot,
        controller: &mut C,
        rng: &mut R,
    ) -> Option<TurnTaken>
    where
        C: Controller + ?Sized,
        R: Rng + ?Sized,
    {
        let module = self.current()?;
        // The body of `Episode::run`'s loop, written out again so that the
        // hot path stays as measured.
        let (i, ring) = robot.ring_of(module);
        let turn = Turn {
            t: self.t,
            module,
            robot,
            ring,
        };
        let action = controller.choose(&turn, rng);
        let from = robot.cell(module);
        let to = robot.try_move_from(module, action, i, ring).unwrap_or(from);
        let taken = TurnTaken {
            t: self.t,
            module,
            action,
            from,
            to,
        };
        self.next += 1;
        if self.next == self.order.len() {
            self.next = 0;
            self.t += 1;
            if !self.is_over() {
                self.episode
                    .order
                    .fill_with(&self.shuffle, &mut self.order, rng);
            }
        }
        Some(taken)
    }

    /// Each module's East displacement so far.
    pub fn result(&self, robot: &Robot) -> EpisodeResult {
        EpisodeResult {
            displacement: robot
                .cells()
                .iter()
                .zip(&self.start_x)
                .map(|(c, x0)| c.x - x0)
                .collect(),
        }
    }
}

#[cfg(test)]
mod stepper_tests {
    use super::*;
    use crate::stream;
    use rand::RngExt;

    struct Random;
    impl Controller for Random {
        fn choose<R: Rng + ?Sized>(&mut self, _: &Turn<'_>, rng: &mut R) -> Action {
            Action::ALL[rng.random_range(0..9)]
        }
    }

    #[derive(Default)]
    struct Turns(Vec<TurnTaken>);
    impl Observer for Turns {
        fn turn(&mut self, t: usize, module: usize, action: Action, from: Cell, to: Cell) {
            self.0.push(TurnTaken {
                t,
                module,
                action,
                from,
                to,
            });
        }
    }

    #[test]
    fn a_turn_at_a_time_is_the_episode_run() {
        for (seed, order) in (0..12).zip(TurnOrder::ALL.iter().cycle()) {
            let episode = Episode {
                steps: 30,
                order: *order,
            };
            let start = Robot::block(9).unwrap();
            let (mut a, mut b) = (start.clone(), start.clone());
            let mut watched = Turns::default();
            let ran = episode.run(&mut a, &mut Random, &mut stream(seed, 0), &mut watched);
            let mut rng = stream(seed, 0);
            let mut stepper = Stepper::new(episode, &b, &mut rng);
            let mut taken = Vec::new();
            while let Some(turn) = stepper.turn(&mut b, &mut Random, &mut rng) {
                taken.push(turn);
            }
            assert_eq!(taken, watched.0, "seed {seed} {order:?}");
            assert_eq!(a.cells(), b.cells());
            assert_eq!(stepper.result(&b), ran);
            assert!(stepper.is_over() && stepper.current().is_none());
        }
    }
}
