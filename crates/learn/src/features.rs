//! Feature masks for log-linear policies (section 4.2.3).
//!
//! A feature is a mask over the observation times an action:
//! `phi_{m,b}(a, o) = mask_m(o) * [a = b]`.

use serde::{Deserialize, Serialize};

/// A predicate on an observation index: every `set` bit set, every `clear`
/// bit clear.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mask {
    pub name: String,
    pub set: u32,
    pub clear: u32,
}

impl Mask {
    #[inline]
    pub fn matches(&self, index: usize) -> bool {
        let o = index as u32;
        o & self.set == self.set && o & self.clear == 0
    }
}

// Bits of the Moore observation (position k is bit k-1).
const N: u32 = 1;
const NE: u32 = 2;
const E: u32 = 4;
const SE: u32 = 8;
const S: u32 = 16;
const SW: u32 = 32;
const W: u32 = 64;
const NW: u32 = 128;

/// The 16 masks of the paper: the four 3-cell corners and the four 3-cell
/// sides of the neighbourhood, each all full and all empty (144 features).
pub fn standard_masks() -> Vec<Mask> {
    let groups = [
        ("NW corner", W | NW | N),
        ("NE corner", N | NE | E),
        ("SE corner", E | SE | S),
        ("SW corner", S | SW | W),
        ("top side", NW | N | NE),
        ("east side", NE | E | SE),
        ("bottom side", SE | S | SW),
        ("west side", SW | W | NW),
    ];
    full_and_empty(groups.iter().map(|&(name, bits)| (name.to_string(), bits)))
}

/// Each named group of cells as two masks: all full, then all empty.
pub(crate) fn full_and_empty(groups: impl IntoIterator<Item = (String, u32)>) -> Vec<Mask> {
    groups
        .into_iter()
        .flat_map(|(name, bits)| {
            [
                Mask {
                    name: format!("{name} full"),
                    set: bits,
                    clear: 0,
                },
                Mask {
                    name: format!("{name} empty"),
                    set: 0,
                    clear: bits,
                },
            ]
        })
        .collect()
}

/// The 8 masks the extended observation adds: each far cell (2N, 2E, 2S,
/// 2W) present, and absent (72 more features).
pub fn extended_masks() -> Vec<Mask> {
    ["2N", "2E", "2S", "2W"]
        .iter()
        .enumerate()
        .flat_map(|(k, name)| {
            let bit = 1 << (8 + k);
            [
                Mask {
                    name: format!("{name} present"),
                    set: bit,
                    clear: 0,
                },
                Mask {
                    name: format!("{name} absent"),
                    set: 0,
                    clear: bit,
                },
            ]
        })
        .collect()
}

/// One mask per observation index of a space with `size` observations: a
/// log-linear policy over these is a lookup table.
pub fn indicator_masks(size: usize) -> Vec<Mask> {
    let all = (size - 1) as u32;
    (0..size as u32)
        .map(|o| Mask {
            name: format!("o = {o}"),
            set: o,
            clear: all & !o,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_feature_counts() {
        assert_eq!(standard_masks().len() * 9, 144);
        assert_eq!(extended_masks().len() * 9, 72);
    }

    #[test]
    fn figure_7a_upper_left_corner() {
        let m = &standard_masks()[0];
        assert!(m.matches((N | NW | W) as usize));
        assert!(m.matches((N | NW | W | E) as usize));
        assert!(!m.matches((N | W) as usize));
    }

    #[test]
    fn indicators_match_exactly_one_observation() {
        let masks = indicator_masks(256);
        for o in 0..256 {
            assert_eq!(masks.iter().filter(|m| m.matches(o)).count(), 1);
        }
    }
}
