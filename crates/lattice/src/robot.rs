//! The robot: module positions, the move rules and connectivity (SPEC
//! sections 1 and 3).

use crate::action::{Action, ActionSet, Cell};
use crate::grid::{Grid, EMPTY, GROUND, MODULE};
use crate::limits::{MAX_GRID_CELLS, MAX_MODULES};
use crate::neighbourhood::{moves_among, Neighbourhood, EULER, MOVES, RING_LINKS_FACES};
use crate::observe::{ExtendedObservation, Observation, Support};
use crate::regions::Regions;
use std::collections::{HashSet, VecDeque};
use std::sync::Arc;
use thiserror::Error;

/// Why a set of cells is not a valid robot, or not one srmr can hold.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum InvalidRobot {
    #[error("the robot has no modules")]
    Empty,
    #[error("module at {0} is below the ground (y < 0)")]
    BelowGround(Cell),
    #[error("two modules at {0}")]
    Duplicate(Cell),
    #[error("the robot is not 4-connected: module at {0} is cut off from module at {1}")]
    Disconnected(Cell, Cell),
    #[error("no module stands on the ground row y = 0")]
    Floating,
    #[error("no module is grounded (on the ground row y = 0 or on an obstacle)")]
    Ungrounded,
    #[error("module at {0} is on an obstacle")]
    OnObstacle(Cell),
    #[error("obstacle at {0} is below the ground (y < 0)")]
    ObstacleBelowGround(Cell),
    #[error("{0} modules; srmr holds at most {MAX_MODULES}")]
    TooMany(usize),
    #[error("the robot's bounding box with its margins needs {0} cells; srmr's grid holds at most {MAX_GRID_CELLS}")]
    TooLarge(u64),
}

/// A valid robot: modules on distinct cells, 4-connected, at least one
/// grounded (on `y = 0`, or on an obstacle in a world with obstacles:
/// `docs/worlds.md`), none on an obstacle.
///
/// Module `i` keeps its index for life; [`Robot::try_move`] is the only way
/// to change the robot, and it keeps it valid.
///
/// ```
/// use srmr_lattice::{Action, Cell, Robot};
/// // Figure 4d: modules at S, SW, E and SE of the module at (1, 1).
/// let mut robot = Robot::new(vec![
///     Cell::new(1, 1), Cell::new(1, 0), Cell::new(0, 0), Cell::new(2, 1), Cell::new(2, 0),
/// ]).unwrap();
/// assert_eq!(robot.executable(0).names(), ["NE", "W"]);
/// assert_eq!(robot.try_move(0, Action::NE), Some(Cell::new(2, 2)));
/// ```
#[derive(Clone, Debug)]
pub struct Robot {
    cells: Vec<Cell>,
    grid: Grid,
    /// Each module's grid index, kept with `cells` and the grid: a turn
    /// reads it where working it out from the cell took a multiplication
    /// and four loads.
    at: Vec<usize>,
    /// Modules whose cell below is ground or an obstacle.
    grounded: usize,
    /// Static blocking cells at `y >= 0`, sorted; shared by clones.
    obstacles: Arc<[Cell]>,
    /// Whether there are obstacles: the flat world takes the paper's
    /// tables, with the ground only below `y = 0`.
    solid: bool,
    outgrown: bool,
    /// The Euler number of the modules (see [`EULER`]), kept up to date by
    /// every move: 1 when the robot has no hole.
    euler: i64,
    /// The outside and the holes, labelled once the robot has a hole.
    regions: Regions,
}

impl Robot {
    /// A robot from module cells (module `i` at `cells[i]`), checked for validity.
    /// At most [`MAX_MODULES`] modules, in a bounding box whose grid fits
    /// [`MAX_GRID_CELLS`].
    pub fn new(cells: Vec<Cell>) -> Result<Robot, InvalidRobot> {
        Robot::with_obstacles(cells, Vec::new())
    }

    /// A robot among static obstacle cells (`docs/worlds.md`), checked for
    /// validity: no obstacle below the ground, no module on an obstacle,
    /// some module grounded.
    pub fn with_obstacles(
        cells: Vec<Cell>,
        mut obstacles: Vec<Cell>,
    ) -> Result<Robot, InvalidRobot> {
        if cells.len() > MAX_MODULES {
            return Err(InvalidRobot::TooMany(cells.len()));
        }
        obstacles.sort_unstable();
        obstacles.dedup();
        if let Some(&c) = obstacles.iter().find(|c| c.y < 0) {
            return Err(InvalidRobot::ObstacleBelowGround(c));
        }
        validate(&cells, &obstacles)?;
        let grid =
            Grid::covering(&cells, &obstacles).map_err(|e| InvalidRobot::TooLarge(e.cells))?;
        let grounded = cells.iter().filter(|&&c| grounded(c, &obstacles)).count();
        let euler = euler_number(&cells);
        Ok(Robot {
            regions: Regions::of(&grid.cells, grid.width as usize, euler),
            at: grid.indices(&cells),
            cells,
            grid,
            grounded,
            solid: !obstacles.is_empty(),
            obstacles: obstacles.into(),
            outgrown: false,
            euler,
        })
    }

    /// The obstacle cells, sorted (empty on flat ground).
    pub fn obstacles(&self) -> &[Cell] {
        &self.obstacles
    }

    /// Whether `c` is an obstacle.
    pub fn is_obstacle(&self, c: Cell) -> bool {
        self.obstacles.binary_search(&c).is_ok()
    }

    /// Whether `c` blocks moves: the ground (`y < 0`) or an obstacle.
    pub fn is_blocked(&self, c: Cell) -> bool {
        c.y < 0 || self.is_obstacle(c)
    }

    /// Whether the module stands on the ground or on an obstacle.
    pub fn is_grounded(&self, module: usize) -> bool {
        self.grounded_at(self.at[module])
    }

    /// The same robot on the same cells with other obstacles, checked again.
    pub fn among(&self, obstacles: Vec<Cell>) -> Result<Robot, InvalidRobot> {
        Robot::with_obstacles(self.cells.clone(), obstacles)
    }

    /// The start block of SPEC section 6: `h = floor(sqrt(n))` rows and
    /// `w = ceil(n / h)` columns, filled row by row from `(0, 0)` eastward,
    /// bottom row first.
    pub fn block(n: usize) -> Result<Robot, InvalidRobot> {
        if n > MAX_MODULES {
            return Err(InvalidRobot::TooMany(n));
        }
        Robot::new(block_cells(n))
    }

    /// Whether a move failed because the robot would have needed a grid
    /// beyond [`MAX_GRID_CELLS`]: the run then left the model's unbounded
    /// lattice, and its results should not be trusted.
    pub fn outgrown(&self) -> bool {
        self.outgrown
    }

    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Module cells; module `i` is at `cells()[i]`.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    pub fn cell(&self, module: usize) -> Cell {
        self.cells[module]
    }

    pub fn is_occupied(&self, c: Cell) -> bool {
        self.grid.occupied(c)
    }

    /// Mean `x` of the modules (the centre of mass).
    pub fn centroid_x(&self) -> f64 {
        self.cells.iter().map(|c| c.x as f64).sum::<f64>() / self.len() as f64
    }

    /// Mean `y` of the modules.
    pub fn centroid_y(&self) -> f64 {
        self.cells.iter().map(|c| c.y as f64).sum::<f64>() / self.len() as f64
    }

    /// True occupancy of the eight cells around a module.
    pub fn neighbourhood(&self, module: usize) -> Neighbourhood {
        Neighbourhood(self.grid.ring(self.at[module]))
    }

    /// Which of the eight cells around a module are ground or obstacles
    /// (the `moore-blocked` observation's extra bits, `docs/worlds.md`).
    pub fn blocked_around(&self, module: usize) -> Neighbourhood {
        Neighbourhood(self.grid.solid_ring(self.at[module]))
    }

    /// The module's 8-bit Moore observation (SPEC section 4).
    pub fn observe(&self, module: usize) -> Observation {
        Observation::from_neighbourhood(self.neighbourhood(module))
    }

    /// The module's 12-bit extended observation (the paper's figure 9a).
    pub fn observe_extended(&self, module: usize) -> ExtendedObservation {
        let p = self.cells[module];
        let mut bits = self.observe(module).bits() as u16;
        for (k, face) in [Action::N, Action::E, Action::S, Action::W]
            .into_iter()
            .enumerate()
        {
            let (dx, dy) = face.offset();
            let near = p.offset((dx, dy));
            let far = p.offset((2 * dx, 2 * dy));
            if self.grid.occupied(near) && self.grid.occupied(far) {
                bits |= 1 << (8 + k);
            }
        }
        ExtendedObservation::from_bits(bits)
    }

    /// The module's support bit (SPEC section 4): set when it has a South
    /// neighbour that is not supported, by the one-hop or multi-hop protocol.
    #[inline(always)]
    pub fn support_bit(&self, module: usize, protocol: Support) -> bool {
        // By grid index: every cell read is at most two rows below a
        // module, inside the grid's ground rows.
        let w = self.grid.width as usize;
        let cells = &self.grid.cells;
        let occupied = |j: usize| cells[j] & MODULE != 0;
        let mut below = self.at[module] - w;
        // One hop: a South neighbour with neither ground, an obstacle nor a
        // module under it, without branches (the processor could not
        // predict them). Multi-hop: a South neighbour whose column of
        // modules ends above no ground or obstacle.
        match protocol {
            Support::OneHop => occupied(below) & (cells[below - w] & (MODULE | GROUND) == 0),
            Support::MultiHop => {
                // The column's first cells down from the neighbour read at
                // once (any under the grid's bottom row as ground), where a
                // walk down it branched at every cell, unpredictably. Only
                // a taller column of modules walks on.
                const READ: usize = 4;
                let column = &cells[..=below];
                // Cell `k` down in byte `k`: one flag's bits a byte apart.
                let bytes = u32::from_le_bytes(std::array::from_fn(|k| {
                    column[below.saturating_sub(k * w)]
                }));
                let flags = |flag: u8| bytes >> flag.trailing_zeros() & 0x0101_0101;
                // The modules the module stands on, and what is under them.
                let run = (!flags(MODULE) & 0x0101_0101).trailing_zeros() as usize / 8;
                if run < READ {
                    return (run > 0) & (flags(GROUND) >> (8 * run) & 1 == 0);
                }
                below -= READ * w;
                while occupied(below) {
                    below -= w;
                }
                cells[below] & GROUND == 0
            }
        }
    }

    /// The moves the simulator would execute for this module now (never NOP).
    pub fn executable(&self, module: usize) -> ActionSet {
        self.executable_with_ring(module, self.ring_of(module).1)
    }

    /// [`Robot::executable`] with the module's ring already read (a turn's).
    #[inline(always)]
    pub(crate) fn executable_with_ring(&self, module: usize, ring: u8) -> ActionSet {
        self.executable_given(module, ring, |i, ring| self.is_cut(i, ring))
    }

    /// [`Robot::executable`] for every module at once, in O(n): the cut
    /// modules (those whose removal would split the robot) come from one
    /// depth-first search (Tarjan's articulation points) instead of a
    /// search per module.
    pub fn executable_all(&self) -> Vec<ActionSet> {
        let cut = self.cut_modules();
        (0..self.len())
            .map(|module| self.executable_given(module, self.ring_of(module).1, |_, _| cut[module]))
            .collect()
    }

    /// The geometric moves that keep a module on the ground, unless the
    /// module is a cut module: `is_cut(grid index, ring)` is asked only
    /// when some move is possible and the ring cannot settle it.
    #[inline(always)]
    fn executable_given(
        &self,
        module: usize,
        ring: u8,
        is_cut: impl FnOnce(usize, u8) -> bool,
    ) -> ActionSet {
        let (p, i) = (self.cells[module], self.at[module]);
        let geometric = self.geometric(self.solid, p, i, ring);
        if geometric.is_empty() || !RING_LINKS_FACES[ring as usize] && is_cut(i, ring) {
            return ActionSet::EMPTY;
        }
        self.grounded_moves(p, i, geometric)
    }

    /// The moves the slide and convex rules allow the module at `p` (grid
    /// index `i`, ring `ring`), connectivity and grounding aside; `solid` is
    /// `self.solid`.
    #[inline(always)]
    fn geometric(&self, solid: bool, p: Cell, i: usize, ring: u8) -> ActionSet {
        if solid {
            moves_among(ring, self.grid.solid_ring(i))
        } else {
            MOVES[(p.y == 0) as usize][ring as usize]
        }
    }

    /// Whether each module is a cut module: the rest of the robot would not
    /// be 4-connected without it. Iterative (no recursion, so a tower of a
    /// million modules is fine).
    pub fn cut_modules(&self) -> Vec<bool> {
        let n = self.len();
        let at: std::collections::HashMap<Cell, usize> = self
            .cells
            .iter()
            .enumerate()
            .map(|(i, &c)| (c, i))
            .collect();
        const FACES: [(i32, i32); 4] = [(0, 1), (1, 0), (0, -1), (-1, 0)];
        let (mut order, mut low) = (vec![0usize; n], vec![0usize; n]);
        let mut cut = vec![false; n];
        let mut time = 1;
        let mut root_children = 0;
        order[0] = time;
        low[0] = time;
        // (module, its parent in the search, the next face to look at)
        let mut stack = vec![(0usize, usize::MAX, 0usize)];
        while let Some(top) = stack.last_mut() {
            let (v, parent, face) = *top;
            if face < 4 {
                top.2 += 1;
                let Some(&u) = at.get(&self.cells[v].offset(FACES[face])) else {
                    continue;
                };
                if order[u] == 0 {
                    time += 1;
                    order[u] = time;
                    low[u] = time;
                    root_children += (v == 0) as usize;
                    stack.push((u, v, 0));
                } else if u != parent {
                    low[v] = low[v].min(order[u]);
                }
            } else {
                stack.pop();
                if parent != usize::MAX {
                    low[parent] = low[parent].min(low[v]);
                    if parent != 0 && low[v] >= order[parent] {
                        cut[parent] = true;
                    }
                }
            }
        }
        cut[0] = root_children >= 2;
        cut
    }

    /// Tries `action` for `module`: executes it and returns the new cell, or
    /// returns `None` for NOP and for a failed action (the robot is unchanged).
    #[inline(always)]
    pub fn try_move(&mut self, module: usize, action: Action) -> Option<Cell> {
        let i = self.at[module];
        let ring = self.grid.ring(i);
        self.try_move_from(module, action, i, ring)
    }

    /// [`Robot::try_move`] with the module's grid index and ring already read.
    #[inline]
    pub(crate) fn try_move_from(
        &mut self,
        module: usize,
        action: Action,
        i: usize,
        ring: u8,
    ) -> Option<Cell> {
        // NOP is in no move table (a test in `neighbourhood.rs`), so it
        // fails the first test of `move_in`: one test a turn where a test
        // of NOP first made two, each of which the processor could not
        // predict.
        // One test of `solid` per turn: each world's path is compiled with
        // its own tables and grounding test only.
        if self.solid {
            self.move_in::<true>(module, action, i, ring)
        } else {
            self.move_in::<false>(module, action, i, ring)
        }
    }

    /// [`Robot::try_move_from`] with `self.solid` known as `SOLID` (NOP
    /// fails its first test).
    #[inline(always)]
    fn move_in<const SOLID: bool>(
        &mut self,
        module: usize,
        action: Action,
        i: usize,
        ring: u8,
    ) -> Option<Cell> {
        let p = self.cells[module];
        if !self.geometric(SOLID, p, i, ring).contains(action)
            || !self.keeps_ground(SOLID, p, i, action)
        {
            return None;
        }
        if !RING_LINKS_FACES[ring as usize] && self.is_cut(i, ring) {
            return None;
        }
        let t = p.offset(action.offset());
        self.grid.cells[i] = EMPTY;
        let ti = self.grid.index(t);
        let filled = EULER[self.grid.ring(ti) as usize];
        let before = self.euler;
        self.euler += i64::from(filled) - i64::from(EULER[ring as usize]);
        let holes = before != 1 || self.euler != 1;
        let w = self.grid.width as usize;
        if holes {
            self.regions.vacate(&self.grid.cells, w, i);
        } else {
            self.regions.outside(i);
        }
        self.grid.cells[ti] = MODULE;
        if holes {
            // The robot stays connected, so `-filled` holes are new.
            self.regions
                .fill(&self.grid.cells, w, ti, -i64::from(filled));
        }
        self.cells[module] = t;
        self.at[module] = ti;
        self.grounded = self.grounded + self.on_ground(SOLID, t, ti) - self.on_ground(SOLID, p, i);
        if !self.grid.has_margin(t) && !self.regrow(module, p, i) {
            return None;
        }
        Some(t)
    }

    /// Rebuilds the grid around the robot after `module` moved from `p`
    /// (grid index `i`) to the edge of the margin; when the grid would be
    /// too large, undoes the move instead, marks the robot outgrown and
    /// returns false.
    #[cold]
    #[inline(never)]
    fn regrow(&mut self, module: usize, p: Cell, i: usize) -> bool {
        match Grid::covering(&self.cells, &self.obstacles) {
            Ok(grid) => {
                self.at = grid.indices(&self.cells);
                self.regions = Regions::of(&grid.cells, grid.width as usize, self.euler);
                self.grid = grid;
                true
            }
            Err(_) => {
                let t = self.cells[module];
                let ti = self.grid.index(t);
                self.grid.cells[ti] = EMPTY;
                self.euler += i64::from(EULER[self.grid.ring(i) as usize])
                    - i64::from(EULER[self.grid.ring(ti) as usize]);
                self.grid.cells[i] = MODULE;
                self.cells[module] = p;
                self.at[module] = i;
                self.grounded = self.grounded + self.on_ground(self.solid, p, i)
                    - self.on_ground(self.solid, t, ti);
                self.regions = Regions::of(&self.grid.cells, self.grid.width as usize, self.euler);
                self.outgrown = true;
                false
            }
        }
    }

    /// Whether the module at grid index `i`, whose `ring` leaves face
    /// neighbours apart, holds the robot together. Linked around the
    /// module, they would close a loop of modules through it with an empty
    /// ring cell inside: a hole. So a robot without holes needs no search,
    /// and one with holes reads the answer from the regions around the
    /// module ([`Regions::splits`]).
    #[inline]
    fn is_cut(&self, i: usize, ring: u8) -> bool {
        let w = self.grid.width as usize;
        let cut = self.euler == 1 || self.regions.splits(i, w, ring);
        debug_assert_eq!(
            cut,
            !links_faces(&self.grid.cells, w, i, ring),
            "the regions settle connectivity"
        );
        cut
    }

    /// Grid index and ring of a module, for the episode loop.
    #[inline]
    pub(crate) fn ring_of(&self, module: usize) -> (usize, u8) {
        let i = self.at[module];
        debug_assert_eq!(
            i,
            self.grid.index(self.cells[module]),
            "module {module}'s index"
        );
        (i, self.grid.ring(i))
    }

    /// Whether the module at grid index `i` stands on the ground or an
    /// obstacle.
    #[inline]
    fn grounded_at(&self, i: usize) -> bool {
        self.grid.solid_at(i - self.grid.width as usize)
    }

    /// Whether a module at `c` (grid index `i`) is grounded, as 0 or 1; on
    /// flat ground without reading the grid; `solid` is `self.solid`.
    #[inline]
    fn on_ground(&self, solid: bool, c: Cell, i: usize) -> usize {
        if solid {
            self.grounded_at(i) as usize
        } else {
            (c.y == 0) as usize
        }
    }

    /// The moves of `set` that [keep the robot grounded](Robot::keeps_ground),
    /// by module at `p` (grid index `i`): on flat ground one mask, the
    /// upward moves of the last module on the ground.
    #[inline(always)]
    fn grounded_moves(&self, p: Cell, i: usize, set: ActionSet) -> ActionSet {
        const UPWARD: ActionSet = ActionSet::from_bits(
            1 << Action::NW as u16 | 1 << Action::N as u16 | 1 << Action::NE as u16,
        );
        if !self.solid {
            return match p.y == 0 && self.grounded == 1 {
                true => ActionSet::from_bits(set.bits() & !UPWARD.bits()),
                false => set,
            };
        }
        set.iter()
            .filter(|&a| self.keeps_ground(true, p, i, a))
            .collect()
    }

    /// The last grounded module may not leave the ground or obstacle it
    /// stands on for a cell that is not grounded; `solid` is `self.solid`.
    #[inline]
    fn keeps_ground(&self, solid: bool, p: Cell, i: usize, action: Action) -> bool {
        if !solid {
            // Flat ground: grounded is `y = 0`, and a move from it stays
            // there unless it goes up.
            return !(p.y == 0 && action.offset().1 > 0 && self.grounded == 1);
        }
        if self.grounded > 1 || !self.grounded_at(i) {
            return true;
        }
        let t = p.offset(action.offset());
        self.grounded_at(self.grid.index(t))
    }

    /// Randomly permutes the modules over the cells they occupy (the robot's
    /// shape is unchanged; module `i` may now be somewhere else). Distributed
    /// learners do this before every episode (SPEC section 7).
    pub fn shuffle_modules<R: rand::Rng + ?Sized>(&mut self, rng: &mut R) {
        use rand::seq::SliceRandom;
        self.cells.shuffle(rng);
        self.at = self.grid.indices(&self.cells);
    }

    /// Checks validity from scratch (for tests and assertions).
    pub fn is_valid(&self) -> bool {
        validate(&self.cells, &self.obstacles).is_ok()
    }
}

/// The grid indices of the modules face-adjacent to grid index `i` (in a
/// grid `w` cells wide, `ring` its neighbourhood), and how many there are.
#[inline]
fn face_neighbours(w: usize, i: usize, ring: u8) -> ([usize; 4], usize) {
    let mut faces = [0usize; 4];
    let mut k = 0;
    for (b, j) in [(1u8, i + w), (4, i + 1), (16, i - w), (64, i - 1)] {
        if ring & b != 0 {
            faces[k] = j;
            k += 1;
        }
    }
    (faces, k)
}

/// Whether the occupied face cells around grid index `i` (in a grid `w`
/// cells wide) stay connected to each other without the module at `i`
/// (then the rest of the robot does too, since every path to the module
/// went through one of them): breadth first over modules from one face
/// neighbour, marks in a set, stopping as soon as every other one is
/// reached. What debug builds check the regions' answer against.
fn links_faces(cells: &[u8], w: usize, i: usize, ring: u8) -> bool {
    let (found, count) = face_neighbours(w, i, ring);
    let faces = &found[..count];
    if faces.len() <= 1 {
        return true;
    }
    let mut reached = HashSet::from([i, faces[0]]);
    let mut reach = |k: usize| cells[k] == MODULE && reached.insert(k);
    let mut queue = vec![faces[0]];
    let mut missing = faces.len() - 1;
    let mut next = 0;
    while let Some(&j) = queue.get(next) {
        next += 1;
        for k in [j + w, j + 1, j - w, j - 1] {
            if reach(k) {
                queue.push(k);
                if faces.contains(&k) {
                    missing -= 1;
                    if missing == 0 {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// `V - E + F` of a set of distinct cells (see [`EULER`]): cells, pairs of
/// face neighbours, and 2×2 squares of cells.
fn euler_number(cells: &[Cell]) -> i64 {
    let set: HashSet<Cell> = cells.iter().copied().collect();
    let has = |c: Cell, dx: i32, dy: i32| set.contains(&Cell::new(c.x + dx, c.y + dy));
    cells
        .iter()
        .map(|&c| {
            let edges = has(c, 1, 0) as i64 + has(c, 0, 1) as i64;
            let square = (has(c, 1, 0) && has(c, 0, 1) && has(c, 1, 1)) as i64;
            1 - edges + square
        })
        .sum()
}

/// The cells of the start block of `n` modules (SPEC section 6), module `i` at index `i`.
pub fn block_cells(n: usize) -> Vec<Cell> {
    if n == 0 {
        return Vec::new();
    }
    let h = n.isqrt();
    let w = n.div_ceil(h);
    (0..n)
        .map(|i| Cell::new((i % w) as i32, (i / w) as i32))
        .collect()
}

/// Whether a module at `c` stands on the ground or on one of `obstacles` (sorted).
fn grounded(c: Cell, obstacles: &[Cell]) -> bool {
    c.y == 0 || obstacles.binary_search(&c.offset((0, -1))).is_ok()
}

fn validate(cells: &[Cell], obstacles: &[Cell]) -> Result<(), InvalidRobot> {
    let first = *cells.first().ok_or(InvalidRobot::Empty)?;
    let mut set = HashSet::with_capacity(cells.len());
    for &c in cells {
        if c.y < 0 {
            return Err(InvalidRobot::BelowGround(c));
        }
        if obstacles.binary_search(&c).is_ok() {
            return Err(InvalidRobot::OnObstacle(c));
        }
        if !set.insert(c) {
            return Err(InvalidRobot::Duplicate(c));
        }
    }
    let mut seen = HashSet::from([first]);
    let mut queue = VecDeque::from([first]);
    while let Some(c) = queue.pop_front() {
        for d in [(0, 1), (1, 0), (0, -1), (-1, 0)] {
            let n = c.offset(d);
            if set.contains(&n) && seen.insert(n) {
                queue.push_back(n);
            }
        }
    }
    if let Some(&cut) = cells.iter().find(|c| !seen.contains(c)) {
        return Err(InvalidRobot::Disconnected(cut, first));
    }
    if !cells.iter().any(|&c| grounded(c, obstacles)) {
        return Err(if obstacles.is_empty() {
            InvalidRobot::Floating
        } else {
            InvalidRobot::Ungrounded
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` modules in a row on the ground.
    fn line(n: usize) -> Vec<Cell> {
        (0..n as i32).map(|x| Cell::new(x, 0)).collect()
    }

    #[test]
    fn a_robot_too_large_for_the_grid_is_refused() {
        // Unit tests run with a grid limit of 2^16 cells: a row of 9,000
        // fits (9,006 × 7 cells with the margins), one of 10,000 does not.
        assert!(Robot::new(line(9_000)).is_ok());
        assert!(matches!(
            Robot::new(line(10_000)),
            Err(InvalidRobot::TooLarge(_))
        ));
        assert!(matches!(
            Robot::block(MAX_MODULES + 1),
            Err(InvalidRobot::TooMany(_))
        ));
    }

    #[test]
    fn a_move_past_the_grid_limit_fails_and_says_so() {
        let mut robot = Robot::new(line(9_000)).unwrap();
        // The East end pivots up: one more row would take 9,006 × 8 cells.
        assert_eq!(robot.executable(8_999).names(), ["NW"]);
        assert_eq!(robot.try_move(8_999, Action::NW), None);
        assert!(robot.outgrown());
        assert!(robot.is_valid());
        assert_eq!(robot.cells(), &line(9_000)[..]);
        // The rest of the robot still moves where there is room.
        let mut small = Robot::new(line(3)).unwrap();
        assert!(small.try_move(2, Action::NW).is_some());
        assert!(!small.outgrown());
    }

    /// The eight cells around (1, 1), which is left empty: a hole.
    fn hole_ring() -> Vec<Cell> {
        [
            (0, 0),
            (1, 0),
            (2, 0),
            (2, 1),
            (2, 2),
            (1, 2),
            (0, 2),
            (0, 1),
        ]
        .map(|(x, y)| Cell::new(x, y))
        .to_vec()
    }

    /// The Euler number follows every move, with and without holes; a
    /// robot with a hole still makes the moves only a search allows.
    #[test]
    fn the_euler_number_follows_the_moves() {
        use rand::RngExt;
        let ring = hole_ring();
        let mut holes_seen = 0;
        // Obstacles: a wall to the West, a pillar to the East, a floating block.
        let obstacles: Vec<Cell> = [(-2, 0), (-2, 1), (-2, 2), (9, 0), (9, 1), (4, 7), (5, 7)]
            .map(|(x, y)| Cell::new(x, y))
            .to_vec();
        for (start, obstacles, seed) in [
            (ring, vec![], 1),
            (block_cells(15), vec![], 2),
            (block_cells(30), vec![], 3),
            (block_cells(100), vec![], 4),
            (block_cells(30), obstacles, 5),
        ] {
            let mut robot = Robot::with_obstacles(start, obstacles).unwrap();
            let mut rng = crate::stream(seed, 0);
            for step in 0..20_000 {
                let module = rng.random_range(0..robot.len());
                let action = Action::ALL[rng.random_range(0..9)];
                let allowed = robot.executable(module).contains(action);
                let euler = robot.euler;
                assert_eq!(robot.try_move(module, action).is_some(), allowed);
                assert_eq!(robot.euler, euler_number(robot.cells()));
                // The regions after every change of holes, and now and then.
                if robot.euler != euler || step % 256 == 0 {
                    let w = robot.grid.width as usize;
                    assert!(robot.regions.agree_with_scratch(&robot.grid.cells, w));
                }
                holes_seen += (robot.euler < 1) as u32;
            }
            assert!(robot.is_valid());
        }
        assert!(holes_seen > 1_000, "{holes_seen} turns with a hole");
        // The ring's top module, its face neighbours linked only around the hole.
        let mut ring = hole_ring();
        ring.extend([Cell::new(3, 0), Cell::new(3, 1)]);
        let mut ring = Robot::new(ring).unwrap();
        assert_eq!(ring.euler, 0);
        assert_eq!(ring.try_move(3, Action::E), None, "occupied");
        assert!(ring.executable(4).contains(Action::E));
        assert_eq!(ring.try_move(4, Action::E), Some(Cell::new(3, 2)));
    }

    #[test]
    fn cut_modules_of_a_ring_and_a_row() {
        let row = Robot::new(line(4)).unwrap();
        assert_eq!(row.cut_modules(), [false, true, true, false]);
        let ring = hole_ring();
        assert!(Robot::new(ring).unwrap().cut_modules().iter().all(|c| !c));
    }
}
