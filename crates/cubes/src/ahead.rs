//! Blocks read ahead of their modules' turns.

use crate::action::Cell;
use crate::neighbourhood::Around;
use crate::robot::Robot;

/// The blocks ([`Around`]) of modules whose turns come later in the step,
/// read by a controller's [`Controller::next_turns`](crate::Controller::next_turns)
/// and kept until a move changes a cell in them: the turn then takes its
/// block from here instead of reading the grid again. A block is the 27
/// cells within one step of its module's cell in every axis, and a move
/// changes two cells, so it is kept exactly while it is what the grid
/// would give.
#[derive(Clone, Debug)]
pub struct Ahead {
    /// The modules whose blocks are kept ([`NONE`]: a free place).
    modules: [usize; 2],
    blocks: [Around; 2],
}

const NONE: usize = usize::MAX;

impl Default for Ahead {
    fn default() -> Ahead {
        Ahead {
            modules: [NONE; 2],
            blocks: [Around { occ: 0, solid: 0 }; 2],
        }
    }
}

impl Ahead {
    /// Module `module`'s block now: the kept one, or read from the grid and
    /// kept (in a free place; there is one when the turn's own block was
    /// taken first, as [`Episode::run`](crate::Episode::run) does).
    #[inline]
    pub fn around(&mut self, robot: &Robot, module: usize) -> Around {
        if let Some(s) = self.modules.iter().position(|&m| m == module) {
            return self.blocks[s];
        }
        let around = robot.around(module);
        let s = (self.modules[0] != NONE) as usize;
        (self.modules[s], self.blocks[s]) = (module, around);
        around
    }

    /// Module `module`'s block at its turn: the kept one, or from the grid;
    /// not kept after (the module may move).
    #[inline]
    pub(crate) fn take(&mut self, robot: &Robot, module: usize) -> Around {
        match self.modules.iter().position(|&m| m == module) {
            Some(s) => {
                self.modules[s] = NONE;
                self.blocks[s]
            }
            None => robot.around(module),
        }
    }

    /// A module of `robot` moved from `from` to `to`: the blocks around
    /// either cell are dropped.
    #[inline]
    pub(crate) fn moved(&mut self, robot: &Robot, from: Cell, to: Cell) {
        for m in &mut self.modules {
            if *m != NONE {
                let c = robot.cell(*m);
                if near(c, from) || near(c, to) {
                    *m = NONE;
                }
            }
        }
    }
}

/// `b` is in the block around `a`.
#[inline]
fn near(a: Cell, b: Cell) -> bool {
    (a.x - b.x).abs() <= 1 && (a.y - b.y).abs() <= 1 && (a.z - b.z).abs() <= 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::{Controller, Episode, Turn, Uniform};
    use crate::robot::block_cells;
    use crate::Action;
    use rand::Rng;
    use srmr_lattice::stream;

    /// Reads ahead as the learner does (the next two modules' blocks) and
    /// checks, at every turn, that the block it is given is the grid's.
    struct Checking {
        turns: usize,
    }

    impl Controller for Checking {
        const READS_AHEAD: bool = true;

        fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
            let grid = turn.robot().around(turn.module);
            assert_eq!(turn.around, grid, "module {}'s block", turn.module);
            self.turns += 1;
            Uniform.choose(turn, rng)
        }

        fn next_turns(&mut self, robot: &Robot, next: &[usize], ahead: &mut Ahead) {
            for &m in next.iter().take(2) {
                ahead.around(robot, m);
            }
        }
    }

    #[test]
    fn a_block_read_ahead_is_the_grids_at_its_turn() {
        let c = Cell::new;
        let worlds = [
            (block_cells(8), vec![]),
            (block_cells(27), vec![]),
            (block_cells(64), vec![]),
            (block_cells(18), vec![c(3, 0, 0), c(3, 1, 0), c(4, 1, 1)]),
        ];
        for (seed, (cells, obstacles)) in worlds.into_iter().enumerate() {
            let mut robot = Robot::with_obstacles(cells, obstacles).unwrap();
            let mut rng = stream(seed as u64, 0);
            let mut checking = Checking { turns: 0 };
            let ran = Episode::default().run(&mut robot, &mut checking, &mut rng, &mut ());
            assert!(
                ran.displacement.iter().any(|&d| d != 0),
                "some module moved"
            );
            assert_eq!(checking.turns, 50 * robot.len());
        }
    }
}
