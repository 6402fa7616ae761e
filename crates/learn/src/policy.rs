//! Boltzmann policies over observations: tabular and log-linear.

use crate::features::Mask;
use crate::softmax::Boltzmann;
use crate::space::ObservationSpace;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use srmr_lattice::Action;

/// How parameters map to action scores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Representation {
    /// One parameter per (observation, action): `theta[o * 9 + a]` (GAPS).
    Tabular,
    /// One parameter per (mask, action): the score of `a` after `o` is the
    /// sum of `theta[m * 9 + a]` over the masks `m` that `o` matches (LLGAPS).
    LogLinear { masks: Vec<Mask> },
}

/// Parameters of one policy at most (1,179,648): what the largest tabular
/// space, `moore-blocked` with the support bit, needs (131,072 × 9).
/// Policy files with more are refused while they are read, before they
/// take memory.
pub const MAX_PARAMETERS: usize = (1 << 17) * 9;

/// `pi(a | o) ∝ exp(beta * score(o, a))` over the actions allowed after `o`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Policy {
    pub space: ObservationSpace,
    pub representation: Representation,
    #[serde(deserialize_with = "bounded_parameters")]
    pub theta: Vec<f64>,
    /// Inverse temperature.
    pub beta: f64,
}

impl Policy {
    /// A policy with all parameters zero.
    pub fn zeros(space: ObservationSpace, representation: Representation, beta: f64) -> Policy {
        let rows = match &representation {
            Representation::Tabular => space.size(),
            Representation::LogLinear { masks } => masks.len(),
        };
        Policy {
            space,
            representation,
            theta: vec![0.0; rows * 9],
            beta,
        }
    }

    /// Parameters drawn uniformly from `[-scale, scale]`.
    pub fn randomize<R: Rng + ?Sized>(&mut self, scale: f64, rng: &mut R) {
        for t in &mut self.theta {
            *t = rng.random_range(-scale..=scale);
        }
    }

    /// The score of every action after observation `o` (before beta).
    #[inline]
    pub fn scores(&self, o: usize) -> [f64; 9] {
        match &self.representation {
            Representation::Tabular => self.theta[o * 9..o * 9 + 9].try_into().expect("9 actions"),
            Representation::LogLinear { masks } => {
                let mut s = [0.0; 9];
                for (m, mask) in masks.iter().enumerate() {
                    if mask.matches(o) {
                        for (a, v) in s.iter_mut().enumerate() {
                            *v += self.theta[m * 9 + a];
                        }
                    }
                }
                s
            }
        }
    }

    /// `pi(. | o)`; zero outside the allowed actions.
    pub fn probabilities(&self, o: usize) -> [f64; 9] {
        self.boltzmann(o).p
    }

    /// `pi(. | o)`, ready for sampling.
    #[inline]
    pub(crate) fn boltzmann(&self, o: usize) -> Boltzmann {
        let allowed = self.space.allowed(o);
        if allowed.len() == 1 {
            // Often NOP alone (pre-screening, support bit): the softmax of one
            // action is exactly 1, so skip the scores and the exponential.
            return Boltzmann::certain(allowed.bits().trailing_zeros() as usize);
        }
        match &self.representation {
            Representation::Tabular => {
                let row = self.theta[o * 9..o * 9 + 9].try_into().expect("9 actions");
                Boltzmann::new(row, self.beta, allowed)
            }
            Representation::LogLinear { .. } => Boltzmann::new(&self.scores(o), self.beta, allowed),
        }
    }

    /// The action drawn after `o` with the uniform number `u` in `[0, 1)`,
    /// as srmr's learners and test runs draw it: the number of cumulative
    /// thresholds at or below `u` (for callers that bring their own `u`,
    /// such as the Python binding).
    pub fn draw(&self, o: usize, u: f64) -> Action {
        let below = self
            .boltzmann(o)
            .thresholds
            .iter()
            .filter(|&&t| u >= t)
            .count();
        Action::ALL[below]
    }

    /// The most probable allowed action (ties to the lowest index).
    pub fn greedy(&self, o: usize) -> Action {
        let p = self.probabilities(o);
        let best = (0..9).fold(0, |b, a| if p[a] > p[b] { a } else { b });
        Action::ALL[best]
    }
}

fn bounded_parameters<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    srmr_lattice::limits::bounded_list(d, MAX_PARAMETERS, "parameters in a policy")
}

/// Which of `policies` policies acts for `module`: the one shared policy
/// (centralized) or the module's own (distributed).
#[inline]
pub fn policy_for(policies: usize, module: usize) -> usize {
    if policies == 1 {
        0
    } else {
        module
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::standard_masks;

    #[test]
    fn loglinear_scores_sum_active_masks() {
        let mut policy = Policy::zeros(
            ObservationSpace::MOORE,
            Representation::LogLinear {
                masks: standard_masks(),
            },
            1.0,
        );
        policy.theta[2] = 0.5; // mask 0 (NW corner full), action NE
        let o = 1 | 64 | 128; // N, W, NW
        assert_eq!(policy.scores(o)[2], 0.5);
        assert_eq!(policy.scores(0)[2], 0.0);
    }
}
