//! An independent, deliberately plain model of SPEC.md sections 3–5, to test
//! the fast simulator against. It shares nothing with `src` but the public
//! types used to compare results (`Action`, `ActionSet`, `Cell`, `Robot`):
//! cells live in a `HashSet`, every rule is a direct transcription of its
//! SPEC sentence, and connectivity is a full breadth-first search each time.
//! No tables, no grid, no shortcuts; slow and obvious on purpose.
//!
//! Worlds with obstacles (`docs/worlds.md`) extend SPEC as follows, and the
//! model transcribes these sentences just as plainly:
//!
//! - Obstacles are static cells at `y >= 0`. Like the ground they block: no
//!   move may end on one or sweep one. They are no substrate: a module does
//!   not slide along or pivot around an obstacle. They take no part in
//!   connectivity (the robot is 4-connected through modules only).
//! - A module is *grounded* when the cell directly below it is ground
//!   (`y = -1`) or an obstacle. A move executes only if the robot minus the
//!   mover stays 4-connected and some module is grounded afterwards. On a
//!   flat world, grounded is SPEC's "on `y = 0`".
//! - Observations read obstacles as empty, as they read the ground; the
//!   support protocols count a grounded module as supported (on flat ground,
//!   SPEC's "on `y = 0`").

// Each test file uses a different part of the model.
#![allow(dead_code)]

use srmr_lattice::{Action, ActionSet, Cell, Robot};
use std::collections::{HashSet, VecDeque};

pub type Xy = (i32, i32);

/// Offsets of positions 1..=8 of the paper's figure 3 (clockwise from North),
/// at index `k - 1`: N, NE, E, SE, S, SW, W, NW.
pub const POSITION: [Xy; 8] = [
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
    (-1, 0),
    (-1, 1),
];

/// The four face directions N, E, S, W.
pub const FACES: [Xy; 4] = [(0, 1), (1, 0), (0, -1), (-1, 0)];

pub fn add(a: Xy, b: Xy) -> Xy {
    (a.0 + b.0, a.1 + b.1)
}

fn is_face(d: Xy) -> bool {
    d.0 == 0 || d.1 == 0
}

fn perpendicular(a: Xy, b: Xy) -> bool {
    a.0 * b.0 + a.1 * b.1 == 0
}

/// The action moving into position `k` (1..=8), or NOP for 0.
pub fn action(k: usize) -> Action {
    Action::from_index(k).unwrap()
}

/// The position number (1..=8) of an action; 0 for NOP.
pub fn position_of(a: Action) -> usize {
    a as usize
}

pub fn cell(c: Xy) -> Cell {
    Cell::new(c.0, c.1)
}

pub fn xy(c: Cell) -> Xy {
    (c.x, c.y)
}

/// SPEC 3, slide and convex transition, for a module at `p` moving by `d`:
/// `occ(c)` says a module is at `c`, `blocked(c)` says `c` is occupied or ground.
/// Connectivity is not part of this rule.
pub fn move_rule_allows(
    p: Xy,
    d: Xy,
    occ: &dyn Fn(Xy) -> bool,
    blocked: &dyn Fn(Xy) -> bool,
) -> bool {
    let t = add(p, d);
    if blocked(t) {
        return false;
    }
    if is_face(d) {
        // "for some face direction e perpendicular to d, occ(p+e) and occ(p+e+d)"
        FACES
            .iter()
            .filter(|&&e| perpendicular(e, d))
            .any(|&e| occ(add(p, e)) && occ(add(add(p, e), d)))
    } else {
        // t = p + dd + ee with dd, ee perpendicular faces:
        // "(occ(p+e) && !blocked(p+d)) || (occ(p+d) && !blocked(p+e))"
        let dd = (d.0, 0);
        let ee = (0, d.1);
        (occ(add(p, ee)) && !blocked(add(p, dd))) || (occ(add(p, dd)) && !blocked(add(p, ee)))
    }
}

/// Whether `cells` form one 4-connected group (the empty set counts as connected).
pub fn connected(cells: &HashSet<Xy>) -> bool {
    let Some(&first) = cells.iter().next() else {
        return true;
    };
    let mut seen = HashSet::from([first]);
    let mut queue = VecDeque::from([first]);
    while let Some(c) = queue.pop_front() {
        for f in FACES {
            let n = add(c, f);
            if cells.contains(&n) && seen.insert(n) {
                queue.push_back(n);
            }
        }
    }
    seen.len() == cells.len()
}

/// SPEC 4, the Moore observation of a module at `p` given occupancy `occ`
/// (which must already read the ground as empty): bit `k-1` for position `k`,
/// a corner forced to 0 when both face cells bordering it are empty.
pub fn moore_of(p: Xy, occ: &dyn Fn(Xy) -> bool) -> u8 {
    let mut bits = 0u8;
    for (i, &d) in POSITION.iter().enumerate() {
        if !occ(add(p, d)) {
            continue;
        }
        if !is_face(d) && !occ(add(p, (d.0, 0))) && !occ(add(p, (0, d.1))) {
            continue; // nobody to ask about this corner
        }
        bits |= 1 << i;
    }
    bits
}

/// SPEC 4, the 12-bit extended observation: Moore bits, then 2N, 2E, 2S, 2W at
/// bits 8..11, each reported by the face neighbour in that direction.
pub fn extended_of(p: Xy, occ: &dyn Fn(Xy) -> bool) -> u16 {
    let mut bits = moore_of(p, occ) as u16;
    for (k, f) in FACES.iter().enumerate() {
        let near = add(p, *f);
        let far = add(near, *f);
        if occ(near) && occ(far) {
            bits |= 1 << (8 + k);
        }
    }
    bits
}

/// Occupancy read from observation-style bits around the origin: bits 0..7
/// for positions 1..=8, bits 8..11 for 2N, 2E, 2S, 2W.
fn occ_from_bits(bits: u16) -> impl Fn(Xy) -> bool {
    move |c: Xy| {
        if let Some(i) = POSITION.iter().position(|&d| d == c) {
            return bits & (1 << i) != 0;
        }
        FACES
            .iter()
            .position(|&f| (2 * f.0, 2 * f.1) == c)
            .is_some_and(|k| bits & (1 << (8 + k)) != 0)
    }
}

/// What a module whose true surroundings are `bits` observes (8 bits).
pub fn forced(bits: u8) -> u8 {
    moore_of((0, 0), &occ_from_bits(bits as u16))
}

/// What a module whose true surroundings are `bits` observes (12 bits).
pub fn forced_extended(bits: u16) -> u16 {
    extended_of((0, 0), &occ_from_bits(bits))
}

/// Face neighbours present in an observation, as face offsets.
fn observed_faces(obs: u8) -> Vec<Xy> {
    let occ = occ_from_bits(obs as u16);
    FACES.iter().copied().filter(|&f| occ(f)).collect()
}

/// SPEC 5, rules 1–3: the observation confines the module to {NOP}.
pub fn confined(obs: u8) -> bool {
    let occ = occ_from_bits(obs as u16);
    let faces = observed_faces(obs);
    match faces.len() {
        // Rule 1: three or more face neighbours.
        3.. => true,
        2 => {
            let (f, g) = (faces[0], faces[1]);
            if !perpendicular(f, g) {
                true // Rule 2: opposite faces.
            } else {
                // Rule 3: adjacent faces and the corner between them is empty.
                !occ(add(f, g))
            }
        }
        _ => false,
    }
}

/// SPEC 5: the pre-screened legal actions of an observation.
pub fn prescreen(obs: u8) -> ActionSet {
    if confined(obs) {
        return ActionSet::NOP;
    }
    // Rule 4: the observed modules are the only modules; the ground is unseen.
    let occ = occ_from_bits(obs as u16);
    let mut set = ActionSet::NOP;
    for (i, &d) in POSITION.iter().enumerate() {
        if move_rule_allows((0, 0), d, &occ, &occ) {
            set = set.with(action(i + 1));
        }
    }
    // Rule 5: minus any move into an observed module.
    for (i, &d) in POSITION.iter().enumerate() {
        if occ(d) {
            set = set.without(action(i + 1));
        }
    }
    set
}

/// The robot as a list of module cells (module `i` at `cells[i]`) plus the
/// same cells as a set, and the world's obstacle cells (none on flat ground).
#[derive(Clone, Debug)]
pub struct Model {
    cells: Vec<Xy>,
    occupied: HashSet<Xy>,
    obstacles: HashSet<Xy>,
}

impl Model {
    /// A robot on flat ground.
    pub fn new(cells: Vec<Xy>) -> Model {
        Model::with_obstacles(cells, Vec::new())
    }

    /// A robot among obstacle cells (duplicates allowed).
    pub fn with_obstacles(cells: Vec<Xy>, obstacles: Vec<Xy>) -> Model {
        let occupied: HashSet<Xy> = cells.iter().copied().collect();
        assert_eq!(occupied.len(), cells.len(), "two modules on one cell");
        Model {
            cells,
            occupied,
            obstacles: obstacles.into_iter().collect(),
        }
    }

    /// The simulator's robot and the obstacles it was given, as a model.
    pub fn of(robot: &Robot) -> Model {
        Model::with_obstacles(
            robot.cells().iter().map(|&c| xy(c)).collect(),
            robot.obstacles().iter().map(|&c| xy(c)).collect(),
        )
    }

    pub fn cells(&self) -> &[Xy] {
        &self.cells
    }

    /// The cells as the simulator's type, for comparison.
    pub fn as_cells(&self) -> Vec<Cell> {
        self.cells.iter().map(|&c| cell(c)).collect()
    }

    pub fn occ(&self, c: Xy) -> bool {
        self.occupied.contains(&c)
    }

    pub fn obstacle(&self, c: Xy) -> bool {
        self.obstacles.contains(&c)
    }

    /// The obstacle cells, sorted, without duplicates.
    pub fn obstacles(&self) -> Vec<Xy> {
        let mut v: Vec<Xy> = self.obstacles.iter().copied().collect();
        v.sort();
        v
    }

    /// Ground or obstacle: blocks moves, is no substrate.
    pub fn solid(&self, c: Xy) -> bool {
        c.1 < 0 || self.obstacle(c)
    }

    pub fn blocked(&self, c: Xy) -> bool {
        self.occ(c) || self.solid(c)
    }

    /// A module at `c` is grounded: the cell directly below is ground or an
    /// obstacle.
    pub fn grounded_at(&self, c: Xy) -> bool {
        self.solid((c.0, c.1 - 1))
    }

    /// How many modules are grounded.
    pub fn grounded_count(&self) -> usize {
        self.cells.iter().filter(|&&c| self.grounded_at(c)).count()
    }

    /// SPEC 1 with obstacles: distinct cells with `y >= 0`, none on an
    /// obstacle, 4-connected through modules, at least one grounded (on flat
    /// ground: on `y = 0`).
    pub fn is_valid(&self) -> bool {
        !self.cells.is_empty()
            && self.occupied.len() == self.cells.len()
            && self.cells.iter().all(|c| c.1 >= 0)
            && self.cells.iter().all(|&c| !self.obstacle(c))
            && self.obstacles.iter().all(|c| c.1 >= 0)
            && connected(&self.occupied)
            && self.grounded_count() >= 1
    }

    /// Whether module `i` is a cut module: the robot without it is disconnected.
    pub fn is_cut(&self, i: usize) -> bool {
        let mut rest = self.occupied.clone();
        rest.remove(&self.cells[i]);
        !connected(&rest)
    }

    /// The slide/convex rule alone for module `i` and action position `k`.
    pub fn move_rule(&self, i: usize, k: usize) -> bool {
        k != 0
            && move_rule_allows(self.cells[i], POSITION[k - 1], &|c| self.occ(c), &|c| {
                self.blocked(c)
            })
    }

    /// SPEC 3 in full: move rule, the rest stays connected, and afterwards
    /// some module is grounded (on flat ground: on `y = 0`).
    pub fn legal(&self, i: usize, k: usize) -> bool {
        if !self.move_rule(i, k) {
            return false;
        }
        let p = self.cells[i];
        let mut rest = self.occupied.clone();
        rest.remove(&p);
        if !connected(&rest) {
            return false;
        }
        let mut after = rest;
        after.insert(add(p, POSITION[k - 1]));
        after.iter().any(|&c| self.grounded_at(c))
    }

    /// The moves that would execute for module `i` (never NOP).
    pub fn executable(&self, i: usize) -> ActionSet {
        (1..=8).filter(|&k| self.legal(i, k)).map(action).collect()
    }

    /// Executes the action if legal and returns the new cell; `None` for NOP
    /// and for a failed action.
    pub fn try_move(&mut self, i: usize, a: Action) -> Option<Xy> {
        let k = position_of(a);
        if k == 0 || !self.legal(i, k) {
            return None;
        }
        let p = self.cells[i];
        let t = add(p, POSITION[k - 1]);
        self.occupied.remove(&p);
        self.occupied.insert(t);
        self.cells[i] = t;
        // SPEC 3 claims the rules keep the robot valid; check the claim.
        assert!(
            self.is_valid(),
            "a legal move broke the robot: {:?}",
            self.cells
        );
        Some(t)
    }

    /// True occupancy of the eight cells around module `i` (bit `k-1`).
    pub fn ring(&self, i: usize) -> u8 {
        let p = self.cells[i];
        (0..8)
            .filter(|&j| self.occ(add(p, POSITION[j])))
            .fold(0, |m, j| m | 1 << j)
    }

    /// Which of the eight cells around module `i` are ground or obstacles
    /// (bit `k-1`).
    pub fn solid_ring(&self, i: usize) -> u8 {
        let p = self.cells[i];
        (0..8)
            .filter(|&j| self.solid(add(p, POSITION[j])))
            .fold(0, |m, j| m | 1 << j)
    }

    pub fn observe(&self, i: usize) -> u8 {
        moore_of(self.cells[i], &|c| self.occ(c))
    }

    pub fn observe_extended(&self, i: usize) -> u16 {
        extended_of(self.cells[i], &|c| self.occ(c))
    }

    /// One-hop: a South neighbour that is not grounded (on flat ground: not
    /// on `y = 0`) and has no module below.
    pub fn support_one_hop(&self, i: usize) -> bool {
        let (x, y) = self.cells[i];
        let south = (x, y - 1);
        self.occ(south) && !self.grounded_at(south) && !self.occ((x, y - 2))
    }

    /// Multi-hop: a South neighbour, and the unbroken column of modules below
    /// the module does not end on the ground or an obstacle (on flat ground:
    /// does not reach `y = 0`).
    pub fn support_multi_hop(&self, i: usize) -> bool {
        let (x, y) = self.cells[i];
        if !self.occ((x, y - 1)) {
            return false;
        }
        let mut bottom = y - 1;
        while self.occ((x, bottom - 1)) {
            bottom -= 1;
        }
        !self.grounded_at((x, bottom))
    }
}
