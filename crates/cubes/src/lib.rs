//! The 3D sliding-cube model of a self-reconfigurable modular robot,
//! exactly as `docs/cubes.md` defines it: the 2D model of `SPEC.md` with a
//! third axis.
//!
//! - [`Cell`], [`Action`] (19: NOP, 6 faces, 12 edge diagonals) and [`ActionSet`].
//! - [`Robot`]: module cells among obstacles, kept valid (face-connected,
//!   grounded) by [`Robot::try_move`]; [`Robot::executable`] the moves that
//!   would execute; [`block_cells`] the start block; [`CubeShape`] a robot
//!   among obstacles read from a 3D shape file.
//! - [`Around`]: the 26 cells around a module as a bit word, from which the
//!   move rules and the 18-bit observation are read.
//! - [`Episode`], [`Controller`], [`Uniform`]: running `T` steps, with the
//!   2D model's turn orders; [`Stepper`] the same episode a turn at a time.
//!
//! ```
//! use srmr_cubes::{Episode, Robot, Uniform};
//! use srmr_lattice::stream;
//!
//! let mut robot = Robot::block(27).unwrap(); // 3×3×3
//! let result = Episode::default().run(&mut robot, &mut Uniform, &mut stream(7, 0), &mut ());
//! assert!(robot.is_valid());
//! assert_eq!(result.displacement.len(), 27);
//! ```

mod action;
mod episode;
mod neighbourhood;
mod robot;
mod shape;
mod stepper;

pub use action::{Action, ActionSet, Cell, EDGES, FACES, MIRRORED, OFFSETS};
pub use episode::{Controller, Episode, EpisodeResult, Observer, Turn, Uniform};
pub use neighbourhood::{bit, prescreened, seen, Around, FACE_MASK};
pub use robot::{block_cells, InvalidRobot, Robot, MAX_GRID_CELLS, MAX_MODULES};
pub use shape::{CubeShape, MAX_LAYERS};
pub use stepper::{Stepper, TraceLine, TurnTaken};
