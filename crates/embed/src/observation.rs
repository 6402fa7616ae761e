//! What the C files say about the observation space: its bit order and
//! the constants that name it.

use srmr_lattice::Support;
use srmr_learn::ObservationSpace;

/// Bits below the support bit (8 Moore, 12 extended, 16 `moore-blocked`).
pub fn base_bits(space: &ObservationSpace) -> u32 {
    space.size().trailing_zeros() - space.support.is_some() as u32
}

/// `moore, pre-screened, support bit (one-hop)`.
pub fn name(space: &ObservationSpace) -> String {
    let mut name = String::from(if space.extended {
        "extended"
    } else if space.blocked {
        "moore-blocked"
    } else {
        "moore"
    });
    if space.prescreen {
        name += ", pre-screened";
    }
    match space.support {
        Some(Support::OneHop) => name += ", support bit (one-hop)",
        Some(Support::MultiHop) => name += ", support bit (multi-hop)",
        None => {}
    }
    name
}

/// The bit order of an observation index, as lines of a C comment.
pub fn bit_order(space: &ObservationSpace) -> String {
    let mut lines = vec![
        " *   bits 0-7: the Moore neighbourhood, bit k-1 set when a module is at",
        " *     position k, clockwise from North: 0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW,",
        " *     6 W, 7 NW. A corner bit is 0 when both face cells beside it are",
        " *     empty (the module asks its face neighbours about corners:",
        " *     srmr_moore() clears it); the ground and obstacles read as empty.",
    ];
    if space.extended {
        lines.extend([
            " *   bits 8-11: the cells two steps away, 8 2N, 9 2E, 10 2S, 11 2W,",
            " *     each as the face neighbour in that direction reports it (0",
            " *     without one).",
        ]);
    }
    if space.blocked {
        lines.extend([
            " *   bits 8-15 (moore-blocked): which of the 8 Moore cells are ground",
            " *     or obstacles, in the order of bits 0-7 (docs/worlds.md).",
        ]);
    }
    let support = space.support.map(|protocol| {
        let rule = match protocol {
            Support::OneHop => {
                "that neither stands on the ground (y = 0, or an obstacle)\n *     nor has a module below it (one-hop)"
            }
            Support::MultiHop => {
                "and the unbroken column of modules below it\n *     does not reach the ground or an obstacle (multi-hop)"
            }
        };
        format!(
            " *   bit {}: the support bit, set when the module has a South neighbour\n *     {rule}. Then it may only take NOP.",
            base_bits(space)
        )
    });
    let mut text = lines.join("\n");
    if let Some(support) = support {
        text = format!("{text}\n{support}");
    }
    if space.prescreen {
        text += "\n *   Pre-screened (SPEC section 5): actions outside the set the Moore\n *     bits allow have probability 0.";
    }
    text
}

/// `#define`s naming the space in `srmr_policy.h`.
pub fn defines(space: &ObservationSpace) -> String {
    let support = if space.support.is_some() {
        base_bits(space) as i64
    } else {
        -1
    };
    [
        format!(
            "#define SRMR_OBSERVATION_BITS {}",
            space.size().trailing_zeros()
        ),
        format!("#define SRMR_EXTENDED {}", space.extended as u8),
        format!("#define SRMR_MOORE_BLOCKED {}", space.blocked as u8),
        "/* Bit of the support bit, or -1 without one. */".to_string(),
        format!("#define SRMR_SUPPORT_BIT {support}"),
        format!("#define SRMR_PRESCREEN {}", space.prescreen as u8),
    ]
    .join("\n")
        + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_bits_of_every_space() {
        let mut space = ObservationSpace::MOORE;
        assert_eq!(base_bits(&space), 8);
        space.support = Some(Support::OneHop);
        assert_eq!(base_bits(&space), 8);
        space.extended = true;
        assert_eq!(base_bits(&space), 12);
        space.extended = false;
        space.blocked = true;
        assert_eq!(base_bits(&space), 16);
        assert!(bit_order(&space).contains("bit 16: the support bit"));
    }
}
