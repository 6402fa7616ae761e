//! The eight cells around a module as a bit mask, and the move rules of SPEC
//! section 3 evaluated on it.
//!
//! Bit `k-1` stands for position `k` of the paper's figure 3 (1 = N, 2 = NE, …,
//! 8 = NW). Every slide and convex-transition rule looks only at these eight
//! cells, so the rules are tabulated once, at compile time, over all 256 masks.

use crate::action::{Action, ActionSet};

/// Occupancy of the eight cells around a module (bit `k-1` for position `k`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Neighbourhood(pub u8);

/// The bit of position `k` (1..=8).
pub(crate) const fn bit(k: u8) -> u8 {
    1 << (k - 1)
}

/// Positions S, SE and SW: the ground, for a module on `y = 0`.
pub(crate) const GROUND_BELOW: u8 = bit(4) | bit(5) | bit(6);

const FACES: u8 = bit(1) | bit(3) | bit(5) | bit(7);

const fn is(mask: u8, k: u8) -> bool {
    mask & bit(k) != 0
}

/// The corner position between two perpendicular faces.
const fn corner_between(f: u8, g: u8) -> u8 {
    let (lo, hi) = if f < g { (f, g) } else { (g, f) };
    match (lo, hi) {
        (1, 3) => 2,
        (3, 5) => 4,
        (5, 7) => 6,
        _ => 8, // (1, 7)
    }
}

/// The moves the slide and convex rules allow, given the occupied positions
/// `occ` and the blocked positions `blocked` (occupied or ground; `occ ⊆ blocked`).
/// Connectivity is not considered here.
pub const fn geometric_moves(occ: u8, blocked: u8) -> ActionSet {
    let mut set = 0u16;
    let mut k = 1u8;
    while k <= 8 {
        if !is(blocked, k) {
            let legal = if k % 2 == 1 {
                // Slide along the face of p+e onto the face of p+e+d.
                let (e1, e2) = if k == 1 || k == 5 { (3, 7) } else { (1, 5) };
                (is(occ, e1) && is(occ, corner_between(k, e1)))
                    || (is(occ, e2) && is(occ, corner_between(k, e2)))
            } else {
                // Convex transition: one face cell pivots, the other is swept.
                let f = k - 1;
                let g = if k == 8 { 1 } else { k + 1 };
                (is(occ, g) && !is(blocked, f)) || (is(occ, f) && !is(blocked, g))
            };
            if legal {
                set |= 1 << k;
            }
        }
        k += 1;
    }
    ActionSet::from_bits(set)
}

/// Whether all occupied face cells are linked to each other through the
/// occupied ring around the module, so that removing the module cannot
/// disconnect them. `false` means "cannot tell locally", not "cut".
const fn ring_links_faces(occ: u8) -> bool {
    if (occ & FACES).count_ones() <= 1 || occ == 0xff {
        return true;
    }
    // Start just after an empty position and count the occupied runs that
    // contain a face cell.
    let mut start = 0;
    while occ & (1 << start) != 0 {
        start += 1;
    }
    let mut runs_with_face = 0;
    let mut in_run = false;
    let mut run_has_face = false;
    let mut i = 1;
    while i <= 8 {
        let pos = (start + i) % 8;
        if occ & (1 << pos) != 0 {
            in_run = true;
            if pos % 2 == 0 {
                run_has_face = true;
            }
        } else if in_run {
            if run_has_face {
                runs_with_face += 1;
            }
            in_run = false;
            run_has_face = false;
        }
        i += 1;
    }
    runs_with_face <= 1
}

/// The Moore observation of a neighbourhood: a corner reads as empty when
/// both face cells that border it are empty (SPEC section 4).
pub const fn forced_corners(occ: u8) -> u8 {
    let mut obs = occ;
    let mut c = 2u8;
    while c <= 8 {
        let f = c - 1;
        let g = if c == 8 { 1 } else { c + 1 };
        if occ & (bit(f) | bit(g)) == 0 {
            obs &= !bit(c);
        }
        c += 2;
    }
    obs
}

/// Pre-screened legal actions of an observation (SPEC section 5, rules 1–5).
pub const fn prescreen(obs: u8) -> ActionSet {
    let faces = obs & FACES;
    let n = faces.count_ones();
    if n >= 3 {
        return ActionSet::NOP; // rule 1
    }
    if n == 2 {
        if faces == bit(1) | bit(5) || faces == bit(3) | bit(7) {
            return ActionSet::NOP; // rule 2
        }
        // Rule 3: adjacent faces whose shared corner is empty.
        let mut f = 1u8;
        while f <= 7 {
            let g = if f == 7 { 1 } else { f + 2 };
            if faces == bit(f) | bit(g) && obs & bit(corner_between(f, g)) == 0 {
                return ActionSet::NOP;
            }
            f += 2;
        }
    }
    // Rule 4 with the observed modules as the only ones (the ground is unseen);
    // rule 5 holds already, since an occupied target is blocked.
    let moves = geometric_moves(obs, obs);
    ActionSet::from_bits(moves.bits() | ActionSet::NOP.bits())
}

const fn tabulate_moves(ground: bool) -> [ActionSet; 256] {
    let mut t = [ActionSet::EMPTY; 256];
    let mut m = 0;
    while m < 256 {
        let occ = m as u8;
        let blocked = if ground { occ | GROUND_BELOW } else { occ };
        t[m] = geometric_moves(occ, blocked);
        m += 1;
    }
    t
}

/// Moves allowed by the slide and convex rules among modules `occ` and
/// ground or obstacle cells `solid` (disjoint from `occ`), for worlds with
/// obstacles: a table over both masks, built on first use (128 KiB).
#[inline]
pub(crate) fn moves_among(occ: u8, solid: u8) -> ActionSet {
    static TABLE: std::sync::LazyLock<Box<[ActionSet]>> = std::sync::LazyLock::new(|| {
        (0..1usize << 16)
            .map(|m| {
                let (occ, solid) = ((m >> 8) as u8, m as u8);
                geometric_moves(occ, occ | solid)
            })
            .collect()
    });
    TABLE[(occ as usize) << 8 | solid as usize]
}

/// `MOVES[on_ground_row][occ]`: moves allowed by the slide and convex rules.
pub(crate) static MOVES: [[ActionSet; 256]; 2] = [tabulate_moves(false), tabulate_moves(true)];

pub(crate) static RING_LINKS_FACES: [bool; 256] = {
    let mut t = [false; 256];
    let mut m = 0;
    while m < 256 {
        t[m] = ring_links_faces(m as u8);
        m += 1;
    }
    t
};

/// `EULER[ring]`: how much a module added among the modules of `ring`
/// changes the robot's Euler number `V - E + F` (modules, face-adjacent
/// pairs, full 2×2 squares): `1 - faces + squares`. For 4-connected modules
/// that number is components minus holes (bounded 8-connected regions of
/// cells without a module), so a robot, always one component, has no hole
/// exactly when it is 1.
pub(crate) static EULER: [i8; 256] = {
    let mut t = [0i8; 256];
    let mut m: usize = 0;
    while m < 256 {
        // Bits: 0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW.
        let faces = (m & 0b0101_0101).count_ones() as i8;
        let mut squares = 0;
        let mut k = 0;
        while k < 4 {
            // The square of face 2k, corner 2k + 1 and face 2k + 2 (mod 8).
            squares += ((m | m << 8) >> (2 * k) & 0b111 == 0b111) as i8;
            k += 1;
        }
        t[m] = 1 - faces + squares;
        m += 1;
    }
    t
};

pub(crate) static OBSERVE: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut m = 0;
    while m < 256 {
        t[m] = forced_corners(m as u8);
        m += 1;
    }
    t
};

pub(crate) static PRESCREEN: [ActionSet; 256] = {
    let mut t = [ActionSet::EMPTY; 256];
    let mut m = 0;
    while m < 256 {
        t[m] = prescreen(m as u8);
        m += 1;
    }
    t
};

impl Neighbourhood {
    /// The mask with the given positions occupied.
    pub fn of(positions: &[Action]) -> Neighbourhood {
        Neighbourhood(positions.iter().fold(0, |m, a| m | bit(a.index() as u8)))
    }

    pub fn is_occupied(self, position: Action) -> bool {
        position != Action::Nop && self.0 & bit(position.index() as u8) != 0
    }

    /// Number of occupied face cells (N, E, S, W).
    pub fn face_count(self) -> u32 {
        (self.0 & FACES).count_ones()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Action::*;

    fn moves(occupied: &[Action], on_ground: bool) -> Vec<&'static str> {
        MOVES[on_ground as usize][Neighbourhood::of(occupied).0 as usize].names()
    }

    /// `Robot::try_move_from` leaves NOP to these tables, so that a turn
    /// tests once whether anything moves.
    #[test]
    fn no_move_table_holds_nop() {
        assert!(MOVES.iter().flatten().all(|m| !m.contains(Nop)));
        assert!((0..=255u8).all(|occ| (0..=255u8)
            .filter(|&solid| occ & solid == 0)
            .all(|solid| !moves_among(occ, solid).contains(Nop))));
    }

    #[test]
    fn figure_4d() {
        assert_eq!(moves(&[S, SW, E, SE], false), ["NE", "W"]);
        assert_eq!(
            prescreen(Neighbourhood::of(&[S, SW, E, SE]).0).names(),
            ["NOP", "NE", "W"]
        );
    }

    #[test]
    fn slide_needs_both_pivot_cells() {
        // On top of a row: slide East needs S and SE.
        assert_eq!(moves(&[S, SE], false), ["E", "SW"]);
        assert_eq!(moves(&[S], false), ["SE", "SW"]);
    }

    #[test]
    fn slide_into_occupied_is_refused() {
        // Neighbours E and NE: slide N along them, but E itself is occupied.
        assert_eq!(moves(&[E, NE], false), ["N", "SE"]);
        assert_eq!(moves(&[E, NE, N], false), ["SE", "NW"]);
    }

    #[test]
    fn convex_needs_free_swept_cell() {
        // Only a North neighbour: convex to NE (sweeping E) and NW (sweeping W).
        assert_eq!(moves(&[N], false), ["NE", "NW"]);
        // An E neighbour blocks the sweep to NE but is itself a pivot for SE/NE.
        assert!(moves(&[N, E], false).contains(&"NW"));
    }

    #[test]
    fn ground_blocks_targets_and_sweeps() {
        // On the ground with only an E neighbour: SE would sweep/enter ground.
        assert_eq!(moves(&[E], false), ["NE", "SE"]);
        assert_eq!(moves(&[E], true), ["NE"]);
        // The ground is no substrate: nothing to slide along with no module.
        assert_eq!(moves(&[], true), Vec::<&str>::new());
    }

    #[test]
    fn corner_bits_forced_empty_without_face_neighbour() {
        let occ = Neighbourhood::of(&[NE, SE, S]).0;
        assert_eq!(forced_corners(occ), Neighbourhood::of(&[SE, S]).0);
        assert_eq!(forced_corners(0xff), 0xff);
        assert_eq!(forced_corners(Neighbourhood::of(&[NE, SE, SW, NW]).0), 0);
    }

    #[test]
    fn prescreen_rules_1_to_3() {
        let p = |occ: &[Action]| prescreen(Neighbourhood::of(occ).0).names();
        // Figure 4a–c and the three rules.
        assert_eq!(p(&[N, E, S]), ["NOP"]);
        assert_eq!(p(&[N, S]), ["NOP"]);
        assert_eq!(p(&[E, W, NE]), ["NOP"]);
        assert_eq!(p(&[N, E]), ["NOP"]);
        assert_ne!(p(&[N, E, NE]), ["NOP"]);
        assert_eq!(p(&[]), ["NOP"]);
    }

    #[test]
    fn ring_link_detects_possible_cuts() {
        assert!(RING_LINKS_FACES[Neighbourhood::of(&[S, SW, E, SE]).0 as usize]);
        assert!(!RING_LINKS_FACES[Neighbourhood::of(&[N, S]).0 as usize]);
        assert!(!RING_LINKS_FACES[Neighbourhood::of(&[N, E]).0 as usize]);
        assert!(RING_LINKS_FACES[Neighbourhood::of(&[N, NE, E]).0 as usize]);
        assert!(RING_LINKS_FACES[Neighbourhood::of(&[N]).0 as usize]);
        assert!(RING_LINKS_FACES[0xff]);
        assert!(!RING_LINKS_FACES[(!bit(2) & !bit(6)) as usize]);
    }
}
