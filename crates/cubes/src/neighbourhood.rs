//! The 26 cells around a module as bits of a word, and the move rules of
//! `docs/cubes.md` K3 read from them: bit `(dz + 1) * 9 + (dy + 1) * 3 +
//! (dx + 1)` for the offset `(dx, dy, dz)`; bit 13, the module itself, is
//! never set.

use crate::action::{Action, ActionSet, EDGES, FACES};

/// The bit of an offset in `{-1, 0, 1}^3`.
pub const fn bit(o: [i32; 3]) -> u32 {
    ((o[2] + 1) * 9 + (o[1] + 1) * 3 + (o[0] + 1)) as u32
}

const fn add(a: [i32; 3], b: [i32; 3]) -> [i32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

const fn perpendicular(a: [i32; 3], b: [i32; 3]) -> bool {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] == 0
}

/// Per face direction `d`: its bit, and for the four faces `e` at right
/// angles, the bits of `e` and `e + d` (the slide's two supports).
const SLIDES: [(u32, [(u32, u32); 4]); 6] = {
    let mut table = [(0, [(0, 0); 4]); 6];
    let mut k = 0;
    while k < 6 {
        let d = FACES[k];
        let mut n = 0;
        let mut e = 0;
        while e < 6 {
            if perpendicular(d, FACES[e]) {
                table[k].1[n] = (bit(FACES[e]), bit(add(FACES[e], d)));
                n += 1;
            }
            e += 1;
        }
        table[k].0 = bit(d);
        k += 1;
    }
    table
};

/// Per edge diagonal `d + e`: the bits of the target, of `d` and of `e`.
const CONVEX: [(u32, u32, u32); 12] = {
    let mut table = [(0, 0, 0); 12];
    let mut j = 0;
    while j < 12 {
        let (d, e) = EDGES[j];
        table[j] = (bit(add(FACES[d], FACES[e])), bit(FACES[d]), bit(FACES[e]));
        j += 1;
    }
    table
};

/// Per action, the slide or convex rule as masks: the cells that must be
/// free, and four clauses of which one must hold (its first mask's cells
/// modules, its second's free). The clauses a rule does not need ask for
/// every cell, and so does NOP's every one: they never hold.
const RULES: [(u32, [(u32, u32); 4]); 19] = {
    const NEVER: (u32, u32) = (u32::MAX, 0);
    let mut table = [(0, [NEVER; 4]); 19];
    let mut k = 0;
    while k < 6 {
        let (d, supports) = SLIDES[k];
        table[1 + k].0 = 1 << d;
        let mut i = 0;
        while i < 4 {
            let (e, ed) = supports[i];
            table[1 + k].1[i] = (1 << e | 1 << ed, 0);
            i += 1;
        }
        k += 1;
    }
    let mut j = 0;
    while j < 12 {
        let (t, d, e) = CONVEX[j];
        table[7 + j] = (1 << t, [(1 << e, 1 << d), (1 << d, 1 << e), NEVER, NEVER]);
        j += 1;
    }
    table
};

/// The observation's six face bits.
const FACE_BITS: u32 = 63;

/// Per layer `dz` of the block (`dz + 1`) and its nine cells' bits: the
/// observation's bits of the faces and edges in it, whether or not an edge
/// is seen through a face.
const SEEN_BY_LAYER: [[u32; 512]; 3] = {
    let mut table = [[0; 512]; 3];
    let mut z = 0;
    while z < 3 {
        let mut v = 0;
        while v < 512 {
            let occ = (v as u32) << (9 * z);
            let mut o = 0;
            let mut k = 0;
            while k < 6 {
                o |= (occ >> SLIDES[k].0 & 1) << k;
                k += 1;
            }
            let mut j = 0;
            while j < 12 {
                o |= (occ >> CONVEX[j].0 & 1) << (6 + j);
                j += 1;
            }
            table[z][v] = o;
            v += 1;
        }
        z += 1;
    }
    table
};

/// Per set of face bits: the edge bits of the observation seen through
/// one of them.
const THROUGH_A_FACE: [u32; 64] = {
    let mut table = [0; 64];
    let mut f = 0;
    while f < 64 {
        let mut j = 0;
        while j < 12 {
            let (d, e) = EDGES[j];
            if (f >> d | f >> e) & 1 != 0 {
                table[f] |= 1 << (6 + j);
            }
            j += 1;
        }
        f += 1;
    }
    table
};

/// The six face cells' bits.
pub const FACE_MASK: u32 = {
    let mut m = 0;
    let mut k = 0;
    while k < 6 {
        m |= 1 << bit(FACES[k]);
        k += 1;
    }
    m
};

/// Cells with `dx = -1`, `dx = +1`, and likewise along y and z.
const fn layer(axis: usize, value: i32) -> u32 {
    let mut m = 0;
    let mut b: i32 = 0;
    while b < 27 {
        let o = [b % 3 - 1, b / 3 % 3 - 1, b / 9 - 1];
        if o[axis] == value {
            m |= 1 << b;
        }
        b += 1;
    }
    m
}
const X_LO: u32 = layer(0, -1);
const X_HI: u32 = layer(0, 1);
const Y_LO: u32 = layer(1, -1);
const Y_HI: u32 = layer(1, 1);
const Z_LO: u32 = layer(2, -1);
const Z_HI: u32 = layer(2, 1);

/// The cells of the 3×3×3 block face-adjacent to those of `m`.
#[inline]
fn grow(m: u32) -> u32 {
    ((m & !X_HI) << 1)
        | ((m & !X_LO) >> 1)
        | ((m & !Y_HI) << 3)
        | ((m & !Y_LO) >> 3)
        | ((m & !Z_HI) << 9)
        | ((m & !Z_LO) >> 9)
}

/// The 26 cells around the centre.
pub(crate) const AROUND: u32 = ((1 << 27) - 1) & !(1 << 13);

/// The cells of the 3×3×3 block that touch those of `m` (face, edge or
/// corner) or are in `m`.
#[inline]
fn grow26(m: u32) -> u32 {
    let x = m | ((m & !X_HI) << 1) | ((m & !X_LO) >> 1);
    let y = x | ((x & !Y_HI) << 3) | ((x & !Y_LO) >> 3);
    y | ((y & !Z_HI) << 9) | ((y & !Z_LO) >> 9)
}

/// The unit squares at the centre (its two perpendicular face neighbours
/// and the cell diagonal between them): 12, three bits each.
const SQUARES: [u32; 12] = {
    let mut table = [0u32; 12];
    let mut n = 0;
    let mut a = 0;
    while a < 6 {
        let mut b = a + 1;
        while b < 6 {
            if perpendicular(FACES[a], FACES[b]) {
                table[n] =
                    1 << bit(FACES[a]) | 1 << bit(FACES[b]) | 1 << bit(add(FACES[a], FACES[b]));
                n += 1;
            }
            b += 1;
        }
        a += 1;
    }
    table
};

/// The 2×2×2 blocks at the centre, one an octant: seven bits each.
const BLOCKS: [u32; 8] = {
    let mut table = [0u32; 8];
    let mut k = 0;
    while k < 8 {
        let s = [
            (k & 1) as i32 * 2 - 1,
            (k >> 1 & 1) as i32 * 2 - 1,
            (k >> 2) as i32 * 2 - 1,
        ];
        let mut c: i32 = 1;
        while c < 8 {
            let o = [(c & 1) * s[0], (c >> 1 & 1) * s[1], (c >> 2) * s[2]];
            table[k] |= 1 << bit(o);
            c += 1;
        }
        k += 1;
    }
    table
};

/// The cells of the robot's cube complex at the centre, given the
/// modules `occ` around it: its edges to face neighbours, the full unit
/// squares and the full 2×2×2 blocks it is a corner of.
#[inline]
fn star(occ: u32) -> (i32, i32, i32) {
    let full = |m: &u32| (occ & m == *m) as i32;
    (
        (occ & FACE_MASK).count_ones() as i32,
        SQUARES.iter().map(full).sum(),
        BLOCKS.iter().map(full).sum(),
    )
}

/// How the Euler number `V - E + F - C` of the robot's cube complex
/// (`docs/cubes.md`, "Connectivity without a search") changes when a
/// module is added at the centre: one vertex, and the edges, squares and
/// blocks it completes.
#[inline]
pub fn euler_star(occ: u32) -> i32 {
    let (edges, squares, blocks) = star(occ);
    1 - edges + squares - blocks
}

/// The centre's share of the Euler number, times eight: an edge is shared
/// by 2 modules, a square by 4, a block by 8.
#[inline]
pub fn euler_share8(occ: u32) -> i32 {
    let (edges, squares, blocks) = star(occ);
    8 - 4 * edges + 2 * squares - blocks
}

/// Whether the cells around the centre that hold no module (empty,
/// obstacle or ground) touch each other through such cells of the 3×3×3
/// block, the centre aside. Then a module entering the centre cannot
/// enclose a cavity.
#[inline]
pub fn others_linked_locally(occ: u32) -> bool {
    let others = !occ & AROUND;
    if others == 0 {
        return true;
    }
    fill(others & others.wrapping_neg(), others, grow26) == others
}

/// The cells of `within` that `seed` reaches through cells of `within`,
/// a step being `grow` (inlined with it: a move asks twice).
#[inline(always)]
fn fill(seed: u32, within: u32, grow: impl Fn(u32) -> u32) -> u32 {
    let mut reach = seed;
    loop {
        let next = reach | (grow(reach) & within);
        if next == reach {
            return reach;
        }
        reach = next;
    }
}

/// The modules (`occ`) and solid cells (`solid`) around a module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Around {
    pub occ: u32,
    pub solid: u32,
}

impl Around {
    #[inline]
    fn m(self, b: u32) -> bool {
        self.occ >> b & 1 != 0
    }

    #[inline]
    fn free(self, b: u32) -> bool {
        (self.occ | self.solid) >> b & 1 == 0
    }

    /// The moves the slide and convex rules allow (K3), connectivity and
    /// grounding aside.
    #[inline]
    pub fn geometric(self) -> ActionSet {
        let mut set = 0u32;
        for (k, &(d, supports)) in SLIDES.iter().enumerate() {
            if self.free(d) && supports.iter().any(|&(e, ed)| self.m(e) && self.m(ed)) {
                set |= 1 << Action::face(k).index();
            }
        }
        for (j, &(t, d, e)) in CONVEX.iter().enumerate() {
            if self.free(t) && (self.m(e) && self.free(d) || self.m(d) && self.free(e)) {
                set |= 1 << Action::edge(j).index();
            }
        }
        ActionSet(set)
    }

    /// Whether the slide or convex rule allows `action` (NOP: no): the one
    /// rule [`Around::geometric`] would test for it.
    #[inline]
    pub fn allows(self, action: Action) -> bool {
        // By masks, without branches: which rule a turn's action needs is
        // no pattern the processor could predict.
        let (cells, clauses) = RULES[action.index()];
        let free = !(self.occ | self.solid);
        let mut any = false;
        for (modules, empty) in clauses {
            any |= (self.occ & modules == modules) & (free & empty == empty);
        }
        (free & cells == cells) & any
    }

    /// Whether the module's face neighbours are linked to each other
    /// through modules of the 3×3×3 block (then the robot without the
    /// module stays connected); false means a search must settle it.
    #[inline]
    pub fn links_faces_locally(self) -> bool {
        let faces = self.occ & FACE_MASK;
        if faces.count_ones() <= 1 {
            return true;
        }
        fill(faces & faces.wrapping_neg(), self.occ, grow) & faces == faces
    }

    /// The 18-bit observation (K4): faces, then edges seen through a face.
    #[inline]
    pub fn observation(self) -> u32 {
        // Four loads from small tables, where testing the rule cell by cell
        // took a sixth of a 3D learning turn.
        let occ = self.occ as usize;
        let cells = SEEN_BY_LAYER[0][occ & 511]
            | SEEN_BY_LAYER[1][occ >> 9 & 511]
            | SEEN_BY_LAYER[2][occ >> 18 & 511];
        cells & (FACE_BITS | THROUGH_A_FACE[(cells & FACE_BITS) as usize])
    }

    /// [`Around::observation`] by the rule, cell by cell (the tables' test).
    #[cfg(test)]
    fn observation_by_rule(self) -> u32 {
        let mut o = 0;
        for (k, &(d, _)) in SLIDES.iter().enumerate() {
            o |= (self.m(d) as u32) << k;
        }
        for (j, &(t, d, e)) in CONVEX.iter().enumerate() {
            o |= ((self.m(t) && (self.m(d) || self.m(e))) as u32) << (6 + j);
        }
        o
    }

    /// The 26-bit observation: the 18 bits and the 8 corners (K4), a
    /// corner set when it holds a module next to an edge cell seen.
    pub fn observation_with_corners(self) -> u32 {
        let o = self.observation();
        let mut seen_edges = 0u32;
        for (j, &(t, _, _)) in CONVEX.iter().enumerate() {
            if o >> (6 + j) & 1 != 0 {
                seen_edges |= 1 << t;
            }
        }
        let mut bits = o;
        let mut k = 18;
        for z in [-1, 1] {
            for y in [-1, 1] {
                for x in [-1, 1] {
                    let c = bit([x, y, z]);
                    if self.m(c) && grow(1 << c) & seen_edges != 0 {
                        bits |= 1 << k;
                    }
                    k += 1;
                }
            }
        }
        bits
    }
}

/// The cells of a (18- or 26-bit) observation as modules around a module,
/// nothing solid: the neighbourhood as the module knows it.
pub fn seen(observation: u32) -> Around {
    let mut occ = 0;
    for k in 0..18 {
        // Without a branch a bit, which the processor could not predict.
        occ |= (observation >> k & 1) << bit(crate::action::OFFSETS[k + 1]);
    }
    Around { occ, solid: 0 }
}

/// The pre-screened actions of an 18-bit observation (`docs/cubes.md`
/// K12), derived from the move rules as `SPEC.md` section 5 is: {NOP} when
/// the observed face neighbours are not linked through observed modules
/// (the module may be their only link); otherwise NOP and every move the
/// slide and convex rules allow when the observed modules are the only
/// ones (so none into an observed module).
pub fn prescreened(observation: u32) -> ActionSet {
    let around = seen(observation);
    if !around.links_faces_locally() {
        return ActionSet::EMPTY.with(Action::NOP);
    }
    around.geometric().with(Action::NOP)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rule_allows_what_the_geometric_moves_hold() {
        let mut rng = srmr_lattice::stream(8, 0);
        for _ in 0..20_000 {
            use rand::RngExt;
            let occ = rng.random::<u32>() & AROUND;
            let around = Around {
                occ,
                solid: rng.random::<u32>() & AROUND & !occ,
            };
            let geometric = around.geometric();
            for k in 0..Action::COUNT {
                let a = Action::from_index(k).expect("an action");
                assert_eq!(around.allows(a), geometric.contains(a), "{around:?} {a:?}");
            }
        }
    }

    #[test]
    fn the_tables_observe_as_the_rule_does() {
        use rand::RngExt;
        let mut rng = srmr_lattice::stream(9, 0);
        let seen: Vec<u32> = SLIDES
            .iter()
            .map(|s| s.0)
            .chain(CONVEX.iter().map(|c| c.0))
            .collect();
        // Every pattern of the 18 cells seen, the corners at random.
        for pattern in 0..1u32 << 18 {
            let corners = rng.random::<u32>() & AROUND & !seen.iter().fold(0, |m, &b| m | 1 << b);
            let occ = seen
                .iter()
                .enumerate()
                .fold(corners, |m, (k, &b)| m | (pattern >> k & 1) << b);
            let around = Around { occ, solid: 0 };
            assert_eq!(
                around.observation(),
                around.observation_by_rule(),
                "{around:?}"
            );
        }
    }

    #[test]
    fn euler_tables_count_squares_and_blocks() {
        assert_eq!(SQUARES.iter().map(|m| m.count_ones()).sum::<u32>(), 36);
        assert_eq!(BLOCKS.iter().fold(0, |a, m| a | m), AROUND);
        // A module alone; in the middle of a full 3×3×3 block (of its
        // 8 shares, each 1 / 8 of an inner vertex's); a module with one
        // face neighbour (a vertex and an edge: 1 - 1).
        assert_eq!(euler_star(0), 1);
        assert_eq!(euler_star(AROUND), 1 - 6 + 12 - 8);
        assert_eq!(euler_share8(AROUND), 8 - 24 + 24 - 8);
        assert_eq!(euler_star(1 << bit([1, 0, 0])), 0);
        // Two layers of empty cells split by a full middle layer.
        let middle = (0..27)
            .filter(|b| b / 9 == 1 && *b != 13)
            .fold(0, |m, b| m | 1 << b);
        assert!(!others_linked_locally(middle));
        assert!(others_linked_locally(middle & !(1 << bit([1, 0, 0]))));
        assert!(others_linked_locally(0));
    }

    #[test]
    fn tables_follow_the_offsets() {
        assert_eq!(bit([0, 0, 0]), 13);
        assert_eq!(FACE_MASK.count_ones(), 6);
        assert_eq!(FACE_MASK & 1 << 13, 0);
        assert_eq!(SLIDES[0].0, bit([1, 0, 0]));
        assert!(SLIDES[0].1.contains(&(bit([0, 0, -1]), bit([1, 0, -1]))));
        assert_eq!(grow(1 << 13), FACE_MASK);
    }

    #[test]
    fn a_module_on_a_floor_of_modules_slides_along_it() {
        // Modules below in a 3x3 floor: every horizontal slide, and
        // diagonal moves down onto nothing are blocked by the floor.
        let mut occ = 0;
        for x in -1..=1 {
            for y in -1..=1 {
                occ |= 1 << bit([x, y, -1]);
            }
        }
        let a = Around { occ, solid: 0 };
        let g = a.geometric();
        for k in 0..4 {
            assert!(g.contains(Action::face(k)), "{}", Action::face(k));
        }
        assert!(!g.contains(Action::face(4)) && !g.contains(Action::face(5)));
        assert!(a.links_faces_locally());
        // The face below (D), and the four edges below seen through it.
        let below = (1 << 5) | [5, 7, 9, 11].iter().map(|j| 1 << (6 + j)).sum::<u32>();
        assert_eq!(a.observation(), below);
    }
}
