//! Cells and the 19 actions of the sliding-cube model (`docs/cubes.md` K1, K2).

use serde::{Deserialize, Serialize};
use std::fmt;

/// A lattice cell: `x` East, `y` lateral (North `+y`), `z` up; the ground is `z < 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    pub x: i32,
    pub y: i32,
    pub z: i32,
}

impl Cell {
    pub const fn new(x: i32, y: i32, z: i32) -> Cell {
        Cell { x, y, z }
    }

    #[inline]
    pub fn offset(self, [dx, dy, dz]: [i32; 3]) -> Cell {
        Cell::new(self.x + dx, self.y + dy, self.z + dz)
    }

    /// The y-mirror image (`docs/cubes.md` K7).
    pub fn mirrored(self) -> Cell {
        Cell::new(self.x, -self.y, self.z)
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {}, {})", self.x, self.y, self.z)
    }
}

/// The six face directions in action order: E, W, N, S, U, D.
pub const FACES: [[i32; 3]; 6] = [
    [1, 0, 0],
    [-1, 0, 0],
    [0, 1, 0],
    [0, -1, 0],
    [0, 0, 1],
    [0, 0, -1],
];

/// The twelve edge diagonals in action order, each as its two faces (`d`
/// first): EN, ES, WN, WS, EU, ED, WU, WD, NU, ND, SU, SD.
pub const EDGES: [(usize, usize); 12] = [
    (0, 2),
    (0, 3),
    (1, 2),
    (1, 3),
    (0, 4),
    (0, 5),
    (1, 4),
    (1, 5),
    (2, 4),
    (2, 5),
    (3, 4),
    (3, 5),
];

/// Each action's offset, in action order.
pub const OFFSETS: [[i32; 3]; 19] = {
    let mut table = [[0; 3]; 19];
    let mut k = 0;
    while k < 6 {
        table[1 + k] = FACES[k];
        k += 1;
    }
    let mut j = 0;
    while j < 12 {
        let (d, e) = (FACES[EDGES[j].0], FACES[EDGES[j].1]);
        table[7 + j] = [d[0] + e[0], d[1] + e[1], d[2] + e[2]];
        j += 1;
    }
    table
};

/// Each action's y-mirror image, by index: the action whose offset has
/// `-y` (the observation's bits mirror by it too).
pub const MIRRORED: [u8; 19] = {
    let mut table = [0u8; 19];
    let mut a = 0;
    while a < 19 {
        let o = OFFSETS[a];
        let mut b = 0;
        while b < 19 {
            let m = OFFSETS[b];
            if m[0] == o[0] && m[1] == -o[1] && m[2] == o[2] {
                table[a] = b as u8;
            }
            b += 1;
        }
        a += 1;
    }
    table
};

/// One of the 19 actions: NOP, a face direction, or an edge diagonal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Action(u8);

const NAMES: [&str; 19] = [
    "NOP", "E", "W", "N", "S", "U", "D", "EN", "ES", "WN", "WS", "EU", "ED", "WU", "WD", "NU",
    "ND", "SU", "SD",
];

impl Action {
    pub const COUNT: usize = 19;
    pub const NOP: Action = Action(0);

    /// Every action, in order.
    pub fn all() -> impl Iterator<Item = Action> {
        (0..Self::COUNT as u8).map(Action)
    }

    /// Action `k` (0 = NOP), if `k < 19`.
    pub fn from_index(k: usize) -> Option<Action> {
        (k < Self::COUNT).then_some(Action(k as u8))
    }

    pub fn index(self) -> usize {
        self.0 as usize
    }

    pub fn name(self) -> &'static str {
        NAMES[self.index()]
    }

    pub fn is_face(self) -> bool {
        (1..=6).contains(&self.0)
    }

    pub fn is_edge(self) -> bool {
        self.0 >= 7
    }

    /// The face direction `k` (0..6) as an action.
    pub fn face(k: usize) -> Action {
        Action(1 + k as u8)
    }

    /// The edge diagonal `k` (0..12) as an action.
    pub fn edge(k: usize) -> Action {
        Action(7 + k as u8)
    }

    /// Where the action moves a module.
    #[inline]
    pub fn offset(self) -> [i32; 3] {
        OFFSETS[self.index()]
    }

    /// The action whose offset is `-offset` (NOP for NOP).
    pub fn inverse(self) -> Action {
        let [x, y, z] = self.offset();
        Action::of_offset([-x, -y, -z]).expect("every move has an inverse")
    }

    /// The y-mirror image: N and S swap.
    #[inline]
    pub fn mirrored(self) -> Action {
        Action(MIRRORED[self.index()])
    }

    /// The action with this offset, if any (corner diagonals have none).
    pub fn of_offset(offset: [i32; 3]) -> Option<Action> {
        Action::all().find(|a| a.offset() == offset)
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of actions, bit `k` for action `k`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ActionSet(pub u32);

impl ActionSet {
    pub const EMPTY: ActionSet = ActionSet(0);

    pub fn contains(self, a: Action) -> bool {
        self.0 >> a.index() & 1 != 0
    }

    pub fn with(self, a: Action) -> ActionSet {
        ActionSet(self.0 | 1 << a.index())
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    pub fn iter(self) -> impl Iterator<Item = Action> {
        Action::all().filter(move |&a| self.contains(a))
    }

    pub fn names(self) -> Vec<&'static str> {
        self.iter().map(Action::name).collect()
    }
}

impl FromIterator<Action> for ActionSet {
    fn from_iter<I: IntoIterator<Item = Action>>(iter: I) -> ActionSet {
        iter.into_iter().fold(ActionSet::EMPTY, ActionSet::with)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_are_the_faces_then_the_edges_and_have_inverses() {
        assert_eq!(Action::all().count(), 19);
        assert_eq!(Action::face(0).offset(), [1, 0, 0]);
        assert_eq!(Action::edge(4).name(), "EU");
        assert_eq!(Action::edge(4).offset(), [1, 0, 1]);
        for a in Action::all() {
            assert_eq!(a.inverse().inverse(), a);
            assert_eq!(a.mirrored().mirrored(), a);
            let [x, y, z] = a.offset();
            assert_eq!(a.mirrored().offset(), [x, -y, z]);
            let nonzero = [x, y, z].iter().filter(|&&v| v != 0).count();
            assert_eq!(
                nonzero,
                usize::from(a.is_face()) + 2 * usize::from(a.is_edge())
            );
        }
        assert_eq!(Action::of_offset([1, 1, 1]), None, "corners are not moves");
        assert_eq!(Action::face(2).mirrored(), Action::face(3));
    }
}
