//! What a learning module observes, and which actions it may take there.

use serde::{Deserialize, Serialize};
use srmr_lattice::{ActionSet, Observation, Support, Turn};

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
    pub fn is_moore(&self) -> bool {
        !self.extended && !self.blocked && self.support.is_none()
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
