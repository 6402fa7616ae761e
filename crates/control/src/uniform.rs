//! The random controller.

use rand::Rng;
use srmr_lattice::draws::below;
use srmr_lattice::{Action, Controller, Turn};

/// Picks one of the nine actions uniformly at random, whatever it observes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Uniform;

impl Controller for Uniform {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, _turn: &Turn<'_>, rng: &mut R) -> Action {
        // `rng.random_range(0..9)`'s number, inlined.
        Action::ALL[below(rng, 9) as usize]
    }
}
