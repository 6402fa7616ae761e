//! What a learning module observes, and which actions it may take there.

use serde::{Deserialize, Serialize};
use srmr_lattice::{ActionSet, Observation, Support, Turn};

/// The spaces a learning turn is compiled for: the Moore observation alone
/// or with the support bit of either protocol above its 8 bits, and any
/// other (read at every turn).
pub(crate) mod compiled {
    pub const ANY: u8 = 0;
    pub const MOORE: u8 = 1;
    pub const ONE_HOP: u8 = 2;
    pub const MULTI_HOP: u8 = 3;
}

/// The observation a policy conditions on: Moore (8 bits) or extended
/// (12 bits), optionally with the support bit above them, and whether
/// actions are pre-screened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationSpace {
    /// The 12-bit extended observation (figure 9a) instead of the 8-bit Moore one.
    pub extended: bool,
    /// The `moore-blocked` observation: bits 8..16 say which Moore cells
    /// are ground or obstacles (`docs/worlds.md`). Left out of files when false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub blocked: bool,
    /// The communicated support bit (section 4.2.6); a module whose bit is
    /// set may only take NOP.
    pub support: Option<Support>,
    /// Only pre-screened legal actions (section 3.3) get probability.
    pub prescreen: bool,
}

impl ObservationSpace {
    /// The paper's basic space: Moore observation, all nine actions.
    pub const MOORE: ObservationSpace = ObservationSpace {
        extended: false,
        blocked: false,
        support: None,
        prescreen: false,
    };

    /// Whether a module observes just its Moore neighbourhood (pre-screened
    /// or not).
    #[inline]
    pub fn is_moore(&self) -> bool {
        self.compiled() == compiled::MOORE
    }

    fn base_bits(&self) -> u32 {
        if self.extended {
            12
        } else if self.blocked {
            16
        } else {
            8
        }
    }

    /// Which of the [`compiled`] spaces this is.
    #[inline]
    pub(crate) fn compiled(&self) -> u8 {
        match (self.extended, self.blocked, self.support) {
            (false, false, None) => compiled::MOORE,
            (false, false, Some(Support::OneHop)) => compiled::ONE_HOP,
            (false, false, Some(Support::MultiHop)) => compiled::MULTI_HOP,
            _ => compiled::ANY,
        }
    }

    /// [`ObservationSpace::observe`] in a space of the [`compiled`] kind
    /// `KIND` (`ANY`: this space's fields say): the kind's fields are
    /// constants there, so that a turn compiled for one kind tests none of
    /// them.
    #[inline(always)]
    pub(crate) fn observe_as<const KIND: u8>(&self, turn: &Turn<'_>) -> usize {
        let moore = |support| ObservationSpace {
            extended: false,
            blocked: false,
            support,
            prescreen: self.prescreen,
        };
        let space = match KIND {
            compiled::MOORE => moore(None),
            compiled::ONE_HOP => moore(Some(Support::OneHop)),
            compiled::MULTI_HOP => moore(Some(Support::MultiHop)),
            _ => *self,
        };
        space.observe(turn)
    }

    /// Number of distinct observations.
    pub fn size(&self) -> usize {
        1 << (self.base_bits() + self.support.is_some() as u32)
    }

    /// The observation index of a module at its turn (always inlined: out
    /// of line, each call reloads the tables' addresses).
    #[inline(always)]
    pub fn observe(&self, turn: &Turn<'_>) -> usize {
        let base = if self.extended {
            turn.extended().index()
        } else if self.blocked {
            turn.observation().index() | (turn.blocked() as usize) << 8
        } else {
            turn.observation().index()
        };
        match self.support {
            Some(protocol) => base | (turn.support_bit(protocol) as usize) << self.base_bits(),
            None => base,
        }
    }

    /// The Moore part of an observation index.
    pub fn moore(&self, index: usize) -> Observation {
        Observation::from_bits(index as u8)
    }

    /// Whether the support bit is set in an observation index.
    pub fn support_bit(&self, index: usize) -> bool {
        self.support.is_some() && index >> self.base_bits() & 1 == 1
    }

    /// Blocked bits (ground or obstacle, in Moore order) of a `moore-blocked` index.
    pub fn blocked_bits(&self, index: usize) -> u8 {
        if self.blocked {
            (index >> 8) as u8
        } else {
            0
        }
    }

    /// Far bits (2N, 2E, 2S, 2W) of an extended observation index.
    pub fn far_bits(&self, index: usize) -> u8 {
        if self.extended {
            (index >> 8 & 0xf) as u8
        } else {
            0
        }
    }

    /// The actions a module may take after observing `index`.
    pub fn allowed(&self, index: usize) -> ActionSet {
        if self.support_bit(index) {
            ActionSet::NOP
        } else if self.prescreen {
            self.moore(index).prescreened()
        } else {
            ActionSet::ALL
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, RngExt};
    use srmr_lattice::{stream, Action, Controller, Episode, Robot};

    /// Checks at every turn that the observation a turn compiled for the
    /// space reads is the one [`ObservationSpace::observe`] reads, and
    /// moves at random.
    struct Check(Vec<ObservationSpace>);

    impl Controller for Check {
        fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
            for space in &self.0 {
                let o = space.observe(turn);
                let compiled = match space.compiled() {
                    compiled::MOORE => space.observe_as::<{ compiled::MOORE }>(turn),
                    compiled::ONE_HOP => space.observe_as::<{ compiled::ONE_HOP }>(turn),
                    compiled::MULTI_HOP => space.observe_as::<{ compiled::MULTI_HOP }>(turn),
                    _ => space.observe_as::<{ compiled::ANY }>(turn),
                };
                assert_eq!(compiled, o, "{space:?}");
                // Any space also reads it through the fields.
                assert_eq!(space.observe_as::<{ compiled::ANY }>(turn), o, "{space:?}");
            }
            Action::ALL[rng.random_range(0..9)]
        }
    }

    #[test]
    fn a_compiled_turn_observes_what_the_space_does() {
        let mut spaces = Vec::new();
        for support in [None, Some(Support::OneHop), Some(Support::MultiHop)] {
            for (extended, blocked) in [(false, false), (true, false), (false, true)] {
                for prescreen in [false, true] {
                    spaces.push(ObservationSpace {
                        extended,
                        blocked,
                        support,
                        prescreen,
                    });
                }
            }
        }
        let kinds: Vec<u8> = spaces.iter().map(ObservationSpace::compiled).collect();
        for kind in [
            compiled::MOORE,
            compiled::ONE_HOP,
            compiled::MULTI_HOP,
            compiled::ANY,
        ] {
            assert!(kinds.contains(&kind), "no space of kind {kind}");
        }
        let mut check = Check(spaces);
        for (n, seed) in [(6, 1), (15, 2), (20, 3)] {
            let mut robot = Robot::block(n).unwrap();
            Episode::default().run(&mut robot, &mut check, &mut stream(seed, 0), &mut ());
        }
    }
}
