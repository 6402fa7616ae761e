//! Episodes of the cube model (`docs/cubes.md` K6): `T` steps, every
//! module a turn each step, in the order of srmr's 2D model.

use crate::action::{Action, Cell};
use crate::neighbourhood::Around;
use crate::robot::Robot;
use rand::Rng;
use srmr_lattice::draws::{below, Shuffle};
use srmr_lattice::TurnOrder;

/// A module's turn: what it observes before it chooses.
pub struct Turn<'a> {
    pub t: usize,
    pub module: usize,
    pub around: Around,
    robot: &'a Robot,
}

impl<'a> Turn<'a> {
    /// Module `module`'s turn at step `t`, `around` read from `robot`.
    pub fn new(t: usize, module: usize, around: Around, robot: &'a Robot) -> Turn<'a> {
        Turn {
            t,
            module,
            around,
            robot,
        }
    }

    /// The 18-bit observation (K4).
    #[inline]
    pub fn observation(&self) -> u32 {
        self.around.observation()
    }

    /// The whole robot, for controllers allowed to see more (oracles, tests).
    pub fn robot(&self) -> &'a Robot {
        self.robot
    }
}

/// Maps a turn to an action.
pub trait Controller {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action;

    /// Called before each turn with the modules whose turns come after it
    /// in the step, in order: a controller may start to fetch what it will
    /// read then (a large policy's rows), so that the memory's latency
    /// passes during this turn. It must not change what any turn chooses.
    /// Nothing by default.
    #[inline(always)]
    fn next_turns(&mut self, _robot: &Robot, _next: &[usize]) {}
}

/// Watches an episode; `()` watches nothing.
pub trait Observer {
    fn start(&mut self, _robot: &Robot) {}
    /// After each turn; `to == from` when the action failed or was NOP.
    fn turn(&mut self, _t: usize, _module: usize, _action: Action, _from: Cell, _to: Cell) {}
    fn step_end(&mut self, _t: usize, _robot: &Robot) {}
}

impl Observer for () {}

/// The random controller: one of the 19 actions, uniformly.
#[derive(Clone, Copy, Debug, Default)]
pub struct Uniform;

impl Controller for Uniform {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, _: &Turn<'_>, rng: &mut R) -> Action {
        // `rng.random_range(0..19)`'s number, inlined.
        Action::from_index(below(rng, Action::COUNT as u32) as usize).expect("in range")
    }
}

/// `steps` time steps with turns in `order`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Episode {
    /// Default: 50.
    pub steps: usize,
    /// Default: shuffled.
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

/// What an episode did: each module's East displacement.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeResult {
    pub displacement: Vec<i32>,
    /// Actions other than NOP that did not execute.
    pub failed: u64,
}

impl EpisodeResult {
    /// The mean displacement.
    pub fn reward(&self) -> f64 {
        self.displacement.iter().map(|&d| d as f64).sum::<f64>() / self.displacement.len() as f64
    }
}

impl Episode {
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
        let mut failed = 0;
        observer.start(robot);
        for t in 0..self.steps {
            self.order.fill_with(&shuffle, &mut order, rng);
            for (j, &module) in order.iter().enumerate() {
                controller.next_turns(robot, &order[j + 1..]);
                let around = robot.around(module);
                let turn = Turn {
                    t,
                    module,
                    around,
                    robot,
                };
                let action = controller.choose(&turn, rng);
                let from = robot.cell(module);
                let to = robot.try_move_from(module, action, around).unwrap_or(from);
                failed += (action != Action::NOP && to == from) as u64;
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
        EpisodeResult {
            displacement,
            failed,
        }
    }
}
