//! The 2D sliding-square model of a self-reconfigurable modular robot,
//! exactly as `SPEC.md` sections 1–6 define it.
//!
//! - [`Cell`], [`Action`] and [`ActionSet`]: the lattice and the nine actions.
//! - [`Robot`]: module positions; [`Robot::try_move`] executes a slide or a
//!   convex transition only when it keeps the robot valid.
//! - [`Observation`], [`ExtendedObservation`] and [`Support`]: what a module
//!   sees; [`Observation::prescreened`] gives the pre-screened legal actions.
//! - [`Controller`], [`Episode`], [`TurnOrder`], [`Observer`]: running `T`
//!   time steps and measuring the reward.
//! - [`Shape`]: robots (and obstacles) read from text files.
//! - [`Terrain`] and [`TaskSpec`]/[`Task`]: worlds beyond flat ground and
//!   what the robot is rewarded for (`docs/worlds.md`).
//! - [`ChangeSpec`], [`Change`] and [`Conditions`]: modules that fail,
//!   leave or join, obstacles and tasks that change during a trial
//!   (`docs/adapt.md`).
//! - [`limits`]: the sizes srmr accepts, checked before anything is built.
//! - [`draws`]: the random draws of a turn (an action, a turn order) as
//!   `rand` makes them, the same numbers, inlined and cheaper.
//!
//! Every random choice takes an explicit `rng`; [`SimRng`] is the portable
//! generator the project uses.
//!
//! ```
//! use rand::SeedableRng;
//! use srmr_lattice::{Action, Controller, Episode, Robot, SimRng, Turn};
//!
//! /// Slide East whenever the move rules allow it.
//! struct East;
//! impl Controller for East {
//!     fn choose<R: rand::Rng + ?Sized>(&mut self, _: &Turn<'_>, _: &mut R) -> Action {
//!         Action::E
//!     }
//! }
//!
//! let mut robot = Robot::block(15).unwrap();
//! let mut rng = SimRng::seed_from_u64(7);
//! let result = Episode::default().run(&mut robot, &mut East, &mut rng, &mut ());
//! assert!(robot.is_valid());
//! assert!(result.reward() >= 0.0);
//! ```

mod action;
mod change;
pub mod draws;
mod episode;
mod flag;
mod grid;
mod input;
pub mod limits;
mod neighbourhood;
mod observe;
mod regions;
mod robot;
mod shape;
mod task;
mod world;

pub use action::{Action, ActionSet, Cell};
pub use change::{
    draw, roster, Change, ChangeKind, ChangeSpec, Conditions, Effect, NewModules, Pick, Unmade,
};
pub use episode::{
    Controller, Episode, EpisodeResult, Observer, Stepper, TraceLine, Turn, TurnOrder, TurnTaken,
};
pub use input::InputError;
pub use neighbourhood::{forced_corners, geometric_moves, prescreen, Neighbourhood};
pub use observe::{ExtendedObservation, Observation, Support};
pub use robot::{block_cells, InvalidRobot, Robot};
pub use shape::{layer_header, Shape, ShapeError};
pub use task::{Direction, Rewards, Task, TaskSpec, MAX_COORDINATE, MAX_GOAL_CELLS};
pub use world::{KeyError, Terrain, World, MAX_EXTENT};

/// The portable, seedable generator behind every random choice in srmr.
pub type SimRng = rand_xoshiro::Xoshiro256PlusPlus;

/// The generator for run `k` of a series seeded with `seed`: independent
/// streams for every (seed, k), the same on every platform.
pub fn stream(seed: u64, k: u64) -> SimRng {
    use rand::SeedableRng;
    // splitmix64 finaliser, so that nearby (seed, k) give unrelated streams.
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^ (z >> 31)
    };
    SimRng::seed_from_u64(mix(
        seed.wrapping_add(mix(k.wrapping_add(0x9e3779b97f4a7c15)))
    ))
}
