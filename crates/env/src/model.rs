//! What a [`crate::Batch`] steps: one robot's episode, of the square
//! model ([`crate::Session`]) or the cube model ([`crate::CubeSession`]).
//! The batch is generic over it, so each model's loop is compiled for
//! that model alone (the 2D one is the code it was).

use std::sync::Arc;

/// A robot's episode driven from outside, as a batch needs it.
pub trait Model: Send + Sized {
    type Config: Send + Sync;
    type Action: Copy + Send + Sync;
    /// Actions of the model: the width of a mask row.
    const ACTIONS: usize;

    /// A session at the start of an episode seeded with `seed`.
    fn start(config: Arc<Self::Config>, seed: u64) -> Self;
    /// Modules of the config's robot.
    fn modules_of(config: &Self::Config) -> usize;
    /// Bits of the config's observation.
    fn bits_of(config: &Self::Config) -> usize;

    fn reset(&mut self, seed: Option<u64>);
    /// One time step, one action per module ([`crate::Session::step`]).
    fn step(&mut self, actions: &[Self::Action], failed: &mut [bool]) -> bool;
    /// The current module's turn: `(module, failed, step_ended)`, None
    /// once the episode is over.
    fn act(&mut self, action: Self::Action) -> Option<(usize, bool, bool)>;
    fn rewards(&self) -> &[f64];
    fn is_over(&self) -> bool;
    fn at_step_start(&self) -> bool;
    fn current(&self) -> Option<usize>;
    fn write_observation(&self, module: usize, out: &mut [u8]);
    fn write_mask(&mut self, module: usize, out: &mut [u8]);
    /// Both of a module's rows, its observation and its mask.
    fn write_row(&mut self, module: usize, obs: &mut [u8], mask: &mut [u8]) {
        self.write_observation(module, obs);
        self.write_mask(module, mask);
    }
}
