//! Any controller srmr runs a robot with: random, a rule set (the
//! hand-designed gait among them), or a learned policy.

use crate::PolicyController;
use rand::Rng;
use srmr_control::{RuleSet, Uniform};
use srmr_lattice::{Action, Controller, Turn};

/// Every controller a command can name. One lives per run, so the size
/// difference between variants costs nothing.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum AnyController {
    Random(Uniform),
    Rules(RuleSet),
    Policy(PolicyController),
}

impl AnyController {
    /// The controller that always picks its most probable action (rules and
    /// the random controller have no such choice: they stay themselves).
    pub fn greedy(&self) -> AnyController {
        match self {
            AnyController::Policy(p) => AnyController::Policy(p.greedy()),
            other => other.clone(),
        }
    }

    /// Distributed policies need one module per policy, permuted over the start cells.
    pub fn policies_per_module(&self) -> Option<usize> {
        match self {
            AnyController::Policy(p) if p.is_distributed() => Some(p.policies().len()),
            _ => None,
        }
    }
}

impl Controller for AnyController {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        match self {
            AnyController::Random(c) => c.choose(turn, rng),
            AnyController::Rules(c) => c.choose(turn, rng),
            AnyController::Policy(c) => c.choose(turn, rng),
        }
    }
}
