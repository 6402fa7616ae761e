//! A 3D episode taken a turn at a time (`srmr view`), with the turns,
//! actions and random numbers of [`Episode::run`], and its turns as the
//! lines of a trace (`srmr play --trace`).

use crate::action::{Action, Cell};
use crate::episode::{Controller, Episode, Turn};
use crate::robot::Robot;
use rand::Rng;
use serde::Serialize;
use srmr_lattice::draws::Shuffle;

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

/// A turn as a line of a trace, its cells as `[x, y, z]`, its keys in
/// this order (the 2D trace's, `srmr_lattice::TraceLine`, with `z`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct TraceLine {
    pub t: usize,
    pub module: usize,
    pub action: &'static str,
    pub from: [i32; 3],
    pub to: [i32; 3],
}

impl From<TurnTaken> for TraceLine {
    fn from(turn: TurnTaken) -> TraceLine {
        let xyz = |c: Cell| [c.x, c.y, c.z];
        TraceLine {
            t: turn.t,
            module: turn.module,
            action: turn.action.name(),
            from: xyz(turn.from),
            to: xyz(turn.to),
        }
    }
}

/// [`Episode::run`] a turn at a time. A step's turn order is drawn when
/// the step before ends, where `run` draws it too, so the next module is
/// always known.
#[derive(Clone, Debug)]
pub struct Stepper {
    episode: Episode,
    order: Vec<usize>,
    shuffle: Shuffle,
    /// Turns of step `t` taken.
    next: usize,
    t: usize,
    failed: u64,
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
            failed: 0,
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

    /// The module whose turn is next.
    pub fn current(&self) -> Option<usize> {
        (!self.is_over()).then(|| self.order[self.next])
    }

    /// Moves other than NOP that did not execute, so far.
    pub fn failed(&self) -> u64 {
        self.failed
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
        let around = robot.around(module);
        let turn = Turn::new(self.t, module, around, robot);
        let action = controller.choose(&turn, rng);
        let from = robot.cell(module);
        let to = robot.try_move_from(module, action, around).unwrap_or(from);
        self.failed += (action != Action::NOP && to == from) as u64;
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::{Observer, Uniform};
    use srmr_lattice::{stream, TurnOrder};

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
                steps: 20,
                order: *order,
            };
            let start = Robot::block(12).unwrap();
            let (mut a, mut b) = (start.clone(), start.clone());
            let mut watched = Turns::default();
            let ran = episode.run(&mut a, &mut Uniform, &mut stream(seed, 0), &mut watched);
            let mut rng = stream(seed, 0);
            let mut stepper = Stepper::new(episode, &b, &mut rng);
            let mut taken = Vec::new();
            while let Some(turn) = stepper.turn(&mut b, &mut Uniform, &mut rng) {
                taken.push(turn);
            }
            assert_eq!(taken, watched.0, "seed {seed} {order:?}");
            assert_eq!(a.cells(), b.cells());
            assert_eq!(stepper.failed(), ran.failed);
            assert!(stepper.is_over() && stepper.current().is_none());
        }
    }

    #[test]
    fn a_trace_line_names_its_action_and_cells() {
        let line = TraceLine::from(TurnTaken {
            t: 3,
            module: 1,
            action: Action::from_index(1).unwrap(),
            from: Cell { x: 0, y: 1, z: 2 },
            to: Cell { x: 1, y: 1, z: 2 },
        });
        let json = serde_json::to_string(&line).unwrap();
        assert!(
            json.starts_with(r#"{"t":3,"module":1,"action":""#),
            "{json}"
        );
        assert!(
            json.ends_with(r#"","from":[0,1,2],"to":[1,1,2]}"#),
            "{json}"
        );
    }
}
