//! What the exported C takes on the robot, from the sizes of its tables.
//! The tests check these figures against `size` of the compiled objects.

use crate::c::grouped;
use std::fmt;

/// Bytes of flash and RAM, the code aside (1.2 to 1.8 KB at `-Os` on
/// x86-64 and Cortex-M: `docs/embedded.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Footprint {
    pub observations: usize,
    /// `srmr_policy.h`: `srmr_greedy` (1 byte) and `srmr_thresholds` (32
    /// bytes) per observation.
    pub policy_flash: usize,
    /// The learner, when it is exported.
    pub learner: Option<LearnerFootprint>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LearnerFootprint {
    /// `srmr_theta0`: 9 doubles per observation.
    pub theta0: usize,
    /// `srmr_prescreened` (256 `uint16_t`) when pre-screening, else 0.
    pub prescreen: usize,
    /// Bytes of one count `C(o, a)`: 2 (`uint16_t`) or 4.
    pub count_bytes: usize,
}

impl Footprint {
    pub fn new(observations: usize, learner: Option<LearnerFootprint>) -> Footprint {
        Footprint {
            observations,
            policy_flash: observations * (1 + 8 * 4),
            learner,
        }
    }
}

impl LearnerFootprint {
    pub fn new(observations: usize, prescreen: bool, count_bytes: usize) -> LearnerFootprint {
        LearnerFootprint {
            theta0: observations * 9 * 8,
            prescreen: if prescreen { 256 * 2 } else { 0 },
            count_bytes,
        }
    }

    /// `theta[o][a]` in RAM, as many bytes as `srmr_theta0`.
    pub fn theta(&self) -> usize {
        self.theta0
    }

    /// `count[o][a]` in RAM.
    pub fn counts(&self) -> usize {
        self.theta0 / 8 * self.count_bytes
    }

    /// `sizeof(srmr_gaps)`: theta, the counts and beta (no padding: the
    /// counts of 256 or more observations fill whole 8-byte words).
    pub fn ram(&self) -> usize {
        self.theta() + self.counts() + 8
    }

    /// The learner's tables in flash, its code aside: `srmr_theta0`, the
    /// pre-screening table, the 14 series coefficients of e^x and the two
    /// schedules.
    pub fn flash(&self) -> usize {
        self.theta0 + self.prescreen + 14 * 8 + 2 * 24
    }
}

impl fmt::Display for Footprint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.observations;
        write!(
            f,
            "flash: policy tables {} B ({} observations x 33 B)",
            grouped(self.policy_flash),
            grouped(n)
        )?;
        if let Some(l) = &self.learner {
            write!(
                f,
                "; learner {} B (initial theta {} B{}) and its code, 1.2 to 1.8 KB at -Os\n\
                 RAM: learner {} B (struct srmr_gaps: theta {} B, counts C(o,a) {} B as {}, beta 8 B)",
                grouped(l.flash()),
                grouped(l.theta0),
                if l.prescreen > 0 {
                    ", pre-screening 512 B"
                } else {
                    ""
                },
                grouped(l.ram()),
                grouped(l.theta()),
                grouped(l.counts()),
                if l.count_bytes == 2 {
                    "uint16_t"
                } else {
                    "uint32_t"
                },
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moore_figures() {
        let f = Footprint::new(256, Some(LearnerFootprint::new(256, false, 2)));
        assert_eq!(f.policy_flash, 8_448);
        let l = f.learner.unwrap();
        assert_eq!((l.theta(), l.counts(), l.ram()), (18_432, 4_608, 23_048));
        assert!(f.to_string().contains("RAM: learner 23,048 B"));
    }
}
