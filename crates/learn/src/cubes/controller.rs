//! 3D policies as a controller, sampled as `srmr play` and test runs
//! sample them.

use super::policy::CubePolicy;
use super::train::Actor;
use rand::Rng;
use srmr_cubes::{Action, Controller, Turn};

/// Runs 3D policies (one shared, or one per module) by sampling at their
/// beta, learning nothing.
#[derive(Clone, Debug)]
pub struct CubePolicyController {
    policies: Vec<CubePolicy>,
}

impl CubePolicyController {
    pub fn new(policies: Vec<CubePolicy>) -> CubePolicyController {
        CubePolicyController { policies }
    }

    pub fn policies(&self) -> &[CubePolicy] {
        &self.policies
    }

    /// Distributed policies: one per module, modules permuted over the start cells.
    pub fn is_distributed(&self) -> bool {
        self.policies.len() > 1
    }

    /// The policy module `module` acts by.
    pub fn policy_of(&self, module: usize) -> &CubePolicy {
        &self.policies[if self.is_distributed() { module } else { 0 }]
    }
}

impl Controller for CubePolicyController {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        Actor {
            policies: &mut self.policies,
            init: 0.0,
            learning: false,
            ahead: None,
        }
        .choose(turn, rng)
    }
}
