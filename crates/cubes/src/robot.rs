//! A robot of sliding cubes among obstacles (`docs/cubes.md` K1, K3): module
//! cells, a dense grid around them, and the moves that keep it valid.

use crate::action::{Action, ActionSet, Cell, FACES};
use crate::neighbourhood::{bit, euler_share8, euler_star, others_linked_locally, Around, AROUND};
use std::collections::{HashSet, VecDeque};
use thiserror::Error;

/// Modules of a robot at most.
pub const MAX_MODULES: usize = 1_000_000;
/// Cells of the grid at most (256 MiB).
pub const MAX_GRID_CELLS: u64 = 1 << 28;
/// Free cells kept around the robot in the grid; it is rebuilt when a
/// module comes nearer an edge than `MARGIN - 1`.
const MARGIN: i32 = 3;
/// Grids of at most this many cells also hold the module at each cell,
/// and the robot keeps each module's block (64 MiB of module numbers at
/// most); a larger grid's blocks are read from it when asked for.
const KEPT_BLOCKS_GRID_CELLS: usize = 1 << 24;

const EMPTY: u8 = 0;
const MODULE: u8 = 1;
const SOLID: u8 = 2;
const SEEN: u8 = 4;
/// A face neighbour of the mover, during a search.
const FACE: u8 = 8;

/// Why cells are not a valid robot (K1).
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum InvalidRobot {
    #[error("the robot has no modules")]
    Empty,
    #[error("module at {0} is below the ground (z < 0)")]
    BelowGround(Cell),
    #[error("two modules at {0}")]
    Duplicate(Cell),
    #[error("module at {0} is on an obstacle")]
    OnObstacle(Cell),
    #[error("obstacle at {0} is below the ground (z < 0)")]
    ObstacleBelowGround(Cell),
    #[error("the robot is not face-connected: module at {0} is cut off from module at {1}")]
    Disconnected(Cell, Cell),
    #[error("no module is grounded (on z = 0 or on an obstacle)")]
    Ungrounded,
    #[error("{0} modules; srmr holds at most {MAX_MODULES}")]
    TooMany(usize),
    #[error("the robot's bounding box with its margins needs {0} cells; srmr's grid holds at most {MAX_GRID_CELLS}")]
    TooLarge(u64),
}

/// The grid: one byte a cell over the robot's bounding box and `MARGIN`
/// more on every side, from the ground layer `z = -1` up.
#[derive(Clone, Debug)]
struct Grid {
    x0: i32,
    y0: i32,
    w: i32,
    h: i32,
    l: i32,
    cells: Vec<u8>,
    /// Index offsets of the 27 cells around a cell, in bit order.
    around: [isize; 27],
}

impl Grid {
    fn covering(cells: &[Cell], obstacles: &[Cell]) -> Result<Grid, InvalidRobot> {
        let lo = |f: fn(&Cell) -> i32| cells.iter().map(f).min().unwrap_or(0);
        let hi = |f: fn(&Cell) -> i32| cells.iter().map(f).max().unwrap_or(0);
        let (x0, y0) = (lo(|c| c.x) - MARGIN, lo(|c| c.y) - MARGIN);
        let w = hi(|c| c.x) - x0 + 1 + MARGIN;
        let h = hi(|c| c.y) - y0 + 1 + MARGIN;
        let l = hi(|c| c.z) + 2 + MARGIN;
        let size = w as u64 * h as u64 * l as u64;
        if size > MAX_GRID_CELLS {
            return Err(InvalidRobot::TooLarge(size));
        }
        let mut around = [0isize; 27];
        for (b, slot) in around.iter_mut().enumerate() {
            let o = [
                (b % 3) as isize - 1,
                (b / 3 % 3) as isize - 1,
                (b / 9) as isize - 1,
            ];
            *slot = o[0] + o[1] * w as isize + o[2] * (w * h) as isize;
        }
        let mut grid = Grid {
            x0,
            y0,
            w,
            h,
            l,
            cells: vec![EMPTY; size as usize],
            around,
        };
        grid.cells[..(w * h) as usize].fill(SOLID);
        for &o in obstacles {
            if grid.contains(o) {
                let i = grid.index(o);
                grid.cells[i] = SOLID;
            }
        }
        for &c in cells {
            let i = grid.index(c);
            grid.cells[i] = MODULE;
        }
        Ok(grid)
    }

    fn contains(&self, c: Cell) -> bool {
        (0..self.w).contains(&(c.x - self.x0))
            && (0..self.h).contains(&(c.y - self.y0))
            && (-1..self.l - 1).contains(&c.z)
    }

    /// The grid index of each of `cells`.
    fn indices(&self, cells: &[Cell]) -> Vec<usize> {
        cells.iter().map(|&c| self.index(c)).collect()
    }

    #[inline]
    fn index(&self, c: Cell) -> usize {
        debug_assert!(self.contains(c), "{c} outside the grid");
        (((c.z + 1) * self.h + (c.y - self.y0)) * self.w + (c.x - self.x0)) as usize
    }

    /// Whether some cell without a module (empty, obstacle) cannot reach
    /// the grid's edge through such cells, moving to any of the 26 around:
    /// a cavity. The margin's cells all reach it.
    fn has_cavity(&self) -> bool {
        let (w, h, l) = (self.w as usize, self.h as usize, self.l as usize);
        let mut seen = vec![false; self.cells.len()];
        // The first cell is in the ground layer, which reaches every edge.
        let mut stack = vec![0usize];
        seen[0] = true;
        let mut reached = 1;
        while let Some(k) = stack.pop() {
            let (x, y, z) = (k % w, k / w % h, k / (w * h));
            for dz in -1..=1isize {
                for dy in -1..=1isize {
                    for dx in -1..=1isize {
                        let (nx, ny, nz) = (x as isize + dx, y as isize + dy, z as isize + dz);
                        if nx < 0
                            || ny < 0
                            || nz < 0
                            || nx >= w as isize
                            || ny >= h as isize
                            || nz >= l as isize
                        {
                            continue;
                        }
                        let n = (nz as usize * h + ny as usize) * w + nx as usize;
                        if !seen[n] && self.cells[n] & MODULE == 0 {
                            seen[n] = true;
                            reached += 1;
                            stack.push(n);
                        }
                    }
                }
            }
        }
        reached < self.cells.iter().filter(|&&c| c & MODULE == 0).count()
    }

    #[inline]
    fn has_margin(&self, c: Cell) -> bool {
        let m = MARGIN - 1;
        c.x - self.x0 >= m
            && self.x0 + self.w - 1 - c.x >= m
            && c.y - self.y0 >= m
            && self.y0 + self.h - 1 - c.y >= m
            && self.l - 2 - c.z >= m
    }

    /// The 26 cells around index `i`, read as nine rows of three cells.
    /// `SOLID` false: a flat world, where the only solid cells are the
    /// ground below `z = 0`, so they come from `z` instead of the grid.
    /// Always inlined: a move reads two blocks.
    #[inline(always)]
    fn around<const SOLID: bool>(&self, i: usize, z: i32) -> Around {
        // One slice over the block, its centre at `m`: one bounds check for
        // the nine rows (the widths as u32, so that the offsets provably
        // stay inside it).
        let (sy, sz) = (self.w as u32 as usize, (self.w * self.h) as u32 as usize);
        let m = sz + sy + 1;
        // One more cell at the end, so that each row reads as a word.
        let block = &self.cells[i - m..][..2 * m + 2];
        let (mut occ, mut solid) = (0u32, 0u32);
        let mut b = 0;
        for j in [m - sz, m, m + sz] {
            for k in [j - sy, j, j + sy] {
                let bytes: [u8; 4] = block[k - 1..k + 3].try_into().expect("four cells");
                let r = u32::from_le_bytes(bytes);
                occ |= gather3(r) << b;
                if SOLID {
                    solid |= gather3(r >> 1) << b;
                }
                b += 3;
            }
        }
        if !SOLID && z == 0 {
            solid = BELOW;
        }
        Around {
            occ: occ & !(1 << 13),
            solid,
        }
    }
}

/// Bit 0 of the first three bytes of `r`, packed into three bits: one
/// multiplication moves bit 0 to bit 14, bit 8 to 15 and bit 16 to 16
/// (no other partial products land there), where shifting and masking
/// each took twice the instructions.
#[inline(always)]
fn gather3(r: u32) -> u32 {
    ((r & 0x01_0101).wrapping_mul(0x4081) >> 14) & 7
}

/// The nine cells below a module (`dz = -1`).
const BELOW: u32 = 0x1ff;

/// A valid robot (K1). Module `i` keeps its index; [`Robot::try_move`] is
/// the only way to change it, and keeps it valid.
#[derive(Clone, Debug)]
pub struct Robot {
    cells: Vec<Cell>,
    obstacles: Vec<Cell>,
    grid: Grid,
    /// Each module's grid index, kept with `cells` and the grid (working it
    /// out from the cell takes two multiplications and six loads).
    at: Vec<usize>,
    /// Each module's block, kept by every move: a move changes two cells,
    /// so it changes the blocks of the modules around them by a bit each,
    /// where reading a block from the grid takes nine rows. Empty in a grid
    /// larger than [`KEPT_BLOCKS_GRID_CELLS`].
    blocks: Vec<Around>,
    /// The module at each grid cell that holds one (anything elsewhere),
    /// by which a move finds the blocks it changes; empty with `blocks`.
    ids: Vec<u32>,
    /// Modules standing on something solid.
    grounded: usize,
    /// A connectivity search's queue, one slot per module.
    queue: Vec<usize>,
    /// The Euler number of the robot's cube complex, kept by every move.
    euler: i32,
    /// No cavity (a bounded region of cells without modules) was there at
    /// the start, and no move since can have enclosed one: then with
    /// `euler == 1` the robot has no tunnel, and the 3×3×3 block decides
    /// connectivity.
    cavity_free: bool,
    /// The cells a cavity check has reached.
    region: Vec<usize>,
}

fn validate(cells: &[Cell], obstacles: &[Cell]) -> Result<(), InvalidRobot> {
    if cells.is_empty() {
        return Err(InvalidRobot::Empty);
    }
    if cells.len() > MAX_MODULES {
        return Err(InvalidRobot::TooMany(cells.len()));
    }
    let solid: HashSet<Cell> = obstacles.iter().copied().collect();
    let mut seen = HashSet::with_capacity(cells.len());
    for &c in cells {
        if c.z < 0 {
            return Err(InvalidRobot::BelowGround(c));
        }
        if solid.contains(&c) {
            return Err(InvalidRobot::OnObstacle(c));
        }
        if !seen.insert(c) {
            return Err(InvalidRobot::Duplicate(c));
        }
    }
    let mut reached = HashSet::from([cells[0]]);
    let mut queue = VecDeque::from([cells[0]]);
    while let Some(c) = queue.pop_front() {
        for d in FACES {
            let n = c.offset(d);
            if seen.contains(&n) && reached.insert(n) {
                queue.push_back(n);
            }
        }
    }
    if let Some(&c) = cells.iter().find(|c| !reached.contains(c)) {
        return Err(InvalidRobot::Disconnected(c, cells[0]));
    }
    if !cells
        .iter()
        .any(|c| c.z == 0 || solid.contains(&c.offset([0, 0, -1])))
    {
        return Err(InvalidRobot::Ungrounded);
    }
    Ok(())
}

impl Robot {
    /// A robot on flat ground, checked.
    pub fn new(cells: Vec<Cell>) -> Result<Robot, InvalidRobot> {
        Robot::with_obstacles(cells, Vec::new())
    }

    /// A robot among obstacle cells, checked.
    pub fn with_obstacles(
        cells: Vec<Cell>,
        mut obstacles: Vec<Cell>,
    ) -> Result<Robot, InvalidRobot> {
        obstacles.sort_unstable();
        obstacles.dedup();
        if let Some(&c) = obstacles.iter().find(|c| c.z < 0) {
            return Err(InvalidRobot::ObstacleBelowGround(c));
        }
        validate(&cells, &obstacles)?;
        let grid = Grid::covering(&cells, &obstacles)?;
        let queue = vec![0; cells.len()];
        let mut robot = Robot {
            at: grid.indices(&cells),
            blocks: Vec::new(),
            ids: Vec::new(),
            cells,
            obstacles,
            grid,
            grounded: 0,
            queue,
            euler: 0,
            cavity_free: false,
            region: Vec::new(),
        };
        robot.keep_blocks();
        robot.grounded = (0..robot.len()).filter(|&m| robot.is_grounded(m)).count();
        robot.euler = robot.euler_from_scratch();
        robot.cavity_free = !robot.grid.has_cavity();
        Ok(robot)
    }

    /// The start block of `n` modules (K5).
    pub fn block(n: usize) -> Result<Robot, InvalidRobot> {
        if n > MAX_MODULES {
            return Err(InvalidRobot::TooMany(n));
        }
        Robot::new(block_cells(n))
    }

    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    pub fn cell(&self, module: usize) -> Cell {
        self.cells[module]
    }

    pub fn obstacles(&self) -> &[Cell] {
        &self.obstacles
    }

    /// Whether `c` is ground or an obstacle.
    pub fn is_solid(&self, c: Cell) -> bool {
        c.z < 0 || self.obstacles.binary_search(&c).is_ok()
    }

    pub fn is_grounded(&self, module: usize) -> bool {
        self.is_solid(self.cells[module].offset([0, 0, -1]))
    }

    /// Whether a module is at `c`.
    pub fn holds_module(&self, c: Cell) -> bool {
        self.grid.contains(c) && self.grid.cells[self.grid.index(c)] & MODULE != 0
    }

    /// The support bit (`docs/cubes.md` K12, `SPEC.md` section 4 with
    /// South = down): the module has a module below it, and that one is
    /// not grounded and has no module below it (`multi_hop` false), or the
    /// unbroken column of modules below it reaches nothing solid (true).
    pub fn unsupported(&self, module: usize, multi_hop: bool) -> bool {
        let down = |c: Cell| c.offset([0, 0, -1]);
        let mut c = down(self.cells[module]);
        if !self.holds_module(c) {
            return false;
        }
        if multi_hop {
            while self.holds_module(down(c)) {
                c = down(c);
            }
        } else if self.holds_module(down(c)) {
            return false;
        }
        !self.is_solid(down(c))
    }

    /// The mean `x` of the modules.
    pub fn centroid_x(&self) -> f64 {
        self.cells.iter().map(|c| c.x as f64).sum::<f64>() / self.len() as f64
    }

    /// What module `module` has around it.
    #[inline]
    pub fn around(&self, module: usize) -> Around {
        match self.blocks.get(module) {
            Some(&kept) => {
                debug_assert_eq!(kept, self.read_around(module), "module {module}'s block");
                kept
            }
            None => self.read_around(module),
        }
    }

    /// [`Robot::around`] read from the grid.
    #[inline]
    fn read_around(&self, module: usize) -> Around {
        let (c, i) = (self.cells[module], self.at[module]);
        debug_assert_eq!(i, self.grid.index(c), "module {module}'s index");
        if self.obstacles.is_empty() {
            self.grid.around::<false>(i, c.z)
        } else {
            self.grid.around::<true>(i, c.z)
        }
    }

    /// Each module's block and the module at each cell, from the grid (in
    /// a grid small enough; else none kept).
    fn keep_blocks(&mut self) {
        self.blocks.clear();
        self.ids.clear();
        if self.grid.cells.len() <= KEPT_BLOCKS_GRID_CELLS {
            self.ids.resize(self.grid.cells.len(), u32::MAX);
            for (m, &i) in self.at.iter().enumerate() {
                self.ids[i] = m as u32;
            }
            self.blocks = (0..self.len()).map(|m| self.read_around(m)).collect();
        }
    }

    /// The kept blocks after module `module` moved from grid index `i` to
    /// `ti`, whose block is now `entered`: each module around the old cell
    /// loses it, each around the new one gains it (bit `26 - b` of a module
    /// at bit `b` is the mover's side), and the mover's block is the new
    /// one.
    #[inline]
    fn moved_blocks(&mut self, module: usize, i: usize, ti: usize, entered: Around) {
        let left = self.blocks[module].occ;
        let offsets = &self.grid.around;
        let mut around = |mut bits: u32, from: usize, set: bool| {
            while bits != 0 {
                let b = bits.trailing_zeros();
                bits &= bits - 1;
                let k = self.ids[(from as isize + offsets[b as usize]) as usize] as usize;
                let side = 1 << (26 - b);
                let occ = &mut self.blocks[k].occ;
                *occ = if set { *occ | side } else { *occ & !side };
            }
        };
        around(left, i, false);
        around(entered.occ, ti, true);
        self.ids[ti] = module as u32;
        self.blocks[module] = entered;
    }

    /// The module's 18-bit observation (K4).
    pub fn observe(&self, module: usize) -> u32 {
        self.around(module).observation()
    }

    /// The moves that would execute for the module now (never NOP).
    pub fn executable(&self, module: usize) -> ActionSet {
        let p = self.cells[module];
        let around = self.around(module);
        let geometric = around.geometric();
        if geometric.is_empty() {
            return geometric;
        }
        if !around.links_faces_locally()
            && (self.tunnel_free() || !self.rest_connected_slow(module))
        {
            return ActionSet::EMPTY;
        }
        geometric
            .iter()
            .filter(|&a| self.keeps_ground(p, p.offset(a.offset())))
            .collect()
    }

    /// [`Robot::executable`] by the grid search a move makes (marks
    /// cleared after, so nothing changes): what an environment's masks use,
    /// each module every step.
    pub fn executable_mut(&mut self, module: usize) -> ActionSet {
        let p = self.cells[module];
        let around = self.around(module);
        let geometric = around.geometric();
        if geometric.is_empty() {
            return geometric;
        }
        let i = self.at[module];
        if !self.rest_linked(i, around) {
            return ActionSet::EMPTY;
        }
        geometric
            .iter()
            .filter(|&a| self.keeps_ground(p, p.offset(a.offset())))
            .collect()
    }

    fn keeps_ground(&self, p: Cell, t: Cell) -> bool {
        let g = |c: Cell| self.is_solid(c.offset([0, 0, -1])) as usize;
        self.grounded + g(t) - g(p) > 0
    }

    /// Whether the robot without `module` is face-connected, by a search
    /// that changes nothing.
    fn rest_connected_slow(&self, module: usize) -> bool {
        let p = self.cells[module];
        let rest: HashSet<Cell> = self.cells.iter().copied().filter(|&c| c != p).collect();
        let Some(&first) = rest.iter().next() else {
            return true;
        };
        let mut reached = HashSet::from([first]);
        let mut queue = VecDeque::from([first]);
        while let Some(c) = queue.pop_front() {
            for d in FACES {
                let n = c.offset(d);
                if rest.contains(&n) && reached.insert(n) {
                    queue.push_back(n);
                }
            }
        }
        reached.len() == rest.len()
    }

    /// Tries `action` for `module`: executes it and returns the new cell,
    /// or returns `None` for NOP and for a failed action (nothing changes).
    pub fn try_move(&mut self, module: usize, action: Action) -> Option<Cell> {
        let around = self.around(module);
        self.try_move_from(module, action, around)
    }

    /// [`Robot::try_move`] with what is around the module already read
    /// (the turn's observation did).
    #[inline]
    pub fn try_move_from(&mut self, module: usize, action: Action, around: Around) -> Option<Cell> {
        if !around.allows(action) {
            return None;
        }
        let (p, i) = (self.cells[module], self.at[module]);
        let t = p.offset(action.offset());
        let ti = (i as isize + self.grid.around[bit(action.offset()) as usize]) as usize;
        let below = self.grid.around[bit([0, 0, -1]) as usize];
        let g = |k: usize| (self.grid.cells[(k as isize + below) as usize] == SOLID) as usize;
        let grounded = self.grounded + g(ti) - g(i);
        if grounded == 0 {
            return None;
        }
        if !self.rest_linked(i, around) {
            return None;
        }
        self.grid.cells[i] = EMPTY;
        self.grid.cells[ti] = MODULE;
        self.cells[module] = t;
        self.at[module] = ti;
        self.grounded = grounded;
        // The module leaves its cell (its star goes), then enters the
        // target, seeing its old cell empty.
        let entered = self.read_around(module);
        if !self.blocks.is_empty() {
            self.moved_blocks(module, i, ti, entered);
        }
        let entered = entered.occ;
        self.euler += euler_star(entered) - euler_star(around.occ);
        if self.cavity_free && !others_linked_locally(entered) {
            self.cavity_free = !self.encloses_a_cavity(ti, entered);
        }
        debug_assert_eq!(self.euler, self.euler_from_scratch());
        if !self.grid.has_margin(t) {
            self.regrow();
        }
        Some(t)
    }

    #[cold]
    #[inline(never)]
    fn regrow(&mut self) {
        // The robot was valid in a grid as large less one cell of margin;
        // past MAX_GRID_CELLS the old grid stays (its margin still holds a
        // move's reads for the module that is nearest its edge).
        if let Ok(grid) = Grid::covering(&self.cells, &self.obstacles) {
            self.at = grid.indices(&self.cells);
            self.grid = grid;
            self.keep_blocks();
        }
    }

    /// Whether the robot is known to have no tunnel (`docs/cubes.md`,
    /// "Connectivity without a search"): its Euler number is `1 - tunnels
    /// + cavities`, and it has no cavity.
    #[inline]
    fn tunnel_free(&self) -> bool {
        self.cavity_free && self.euler == 1
    }

    /// Whether the rest of the robot stays face-connected without the
    /// module at grid index `i`: its 3×3×3 block links its face
    /// neighbours, or (in a robot that may have a tunnel) a search does.
    #[inline]
    fn rest_linked(&mut self, i: usize, around: Around) -> bool {
        if around.links_faces_locally() {
            return true;
        }
        if self.tunnel_free() {
            debug_assert!(
                !self.links_faces(i, around),
                "a cut the search does not find"
            );
            return false;
        }
        self.links_faces(i, around)
    }

    /// Whether a region of cells without modules next to the module that
    /// has just entered grid index `ti` is now enclosed: a flood fill from
    /// each of its neighbours without a module (26 around), each stopping
    /// at the first cell that is open (in the ground layer, or with no
    /// module above it in its column). A fill that runs out of cells has
    /// found a cavity.
    #[inline(never)]
    fn encloses_a_cavity(&mut self, ti: usize, entered: u32) -> bool {
        let layer = (self.grid.w * self.grid.h) as usize;
        let offsets = self.grid.around;
        let cells = &mut self.grid.cells;
        let open = |cells: &[u8], k: usize| {
            k < layer
                || (k + layer..cells.len())
                    .step_by(layer)
                    .all(|j| cells[j] & MODULE == 0)
        };
        let region = &mut self.region;
        region.clear();
        let mut enclosed = false;
        let mut others = !entered & AROUND;
        'starts: while others != 0 {
            let b = others.trailing_zeros() as usize;
            others &= others - 1;
            let s = (ti as isize + offsets[b]) as usize;
            if cells[s] & SEEN != 0 {
                // Reached by an earlier fill, which was open.
                continue;
            }
            cells[s] |= SEEN;
            region.push(s);
            let mut next = region.len() - 1;
            while next < region.len() {
                let k = region[next];
                next += 1;
                if open(cells, k) {
                    continue 'starts;
                }
                // Not open: a module above it, so its neighbours are inside
                // the grid.
                for &o in &offsets {
                    let n = (k as isize + o) as usize;
                    let v = cells[n];
                    if v & (MODULE | SEEN) == 0 {
                        cells[n] = v | SEEN;
                        region.push(n);
                    }
                }
            }
            enclosed = true;
            break;
        }
        for &k in region.iter() {
            cells[k] &= !SEEN;
        }
        enclosed
    }

    /// The Euler number `V - E + F - C` of the robot's cube complex:
    /// modules, face-adjacent pairs, full 2×2 squares, full 2×2×2 blocks.
    fn euler_from_scratch(&self) -> i32 {
        let eighths: i32 = (0..self.len())
            .map(|m| euler_share8(self.around(m).occ))
            .sum();
        debug_assert_eq!(eighths % 8, 0);
        eighths / 8
    }

    /// The Euler number of the robot's cube complex (`docs/cubes.md`,
    /// "Connectivity without a search"), as kept by the moves.
    pub fn euler_number(&self) -> i32 {
        self.euler
    }

    /// Whether the robot may have a cavity: false when it had none at the
    /// start and no move since can have enclosed one.
    pub fn may_have_cavity(&self) -> bool {
        !self.cavity_free
    }

    /// Whether the face neighbours of the module at grid index `i` are
    /// linked without it: a breadth-first search over modules from one of
    /// them, stopping when all are reached, marks cleared after.
    #[inline(never)]
    fn links_faces(&mut self, i: usize, around: Around) -> bool {
        let offsets: [isize; 6] = FACES.map(|d| self.grid.around[bit(d) as usize]);
        let cells = &mut self.grid.cells;
        // The face neighbours are marked as the targets; the first is the start.
        let mut start = None;
        let mut missing = 0usize;
        // Up first: what stands on the mover is most often the smaller
        // side, which a failing search then exhausts soonest.
        for f in [4, 0, 1, 2, 3, 5] {
            let (d, o) = (&FACES[f], offsets[f]);
            if around.occ >> bit(*d) & 1 != 0 {
                let k = (i as isize + o) as usize;
                match start {
                    None => start = Some(k),
                    Some(_) => {
                        cells[k] |= FACE;
                        missing += 1;
                    }
                }
            }
        }
        let start = start.expect("two face neighbours at least");
        // The queue of modules reached: every module at most once (a
        // clone's queue starts empty).
        let queue = &mut self.queue;
        if queue.len() < self.cells.len() {
            queue.resize(self.cells.len(), 0);
        }
        cells[i] |= SEEN;
        cells[start] |= SEEN;
        queue[0] = start;
        let (mut next, mut len) = (0, 1);
        'search: while next < len {
            let j = queue[next];
            next += 1;
            for &o in &offsets {
                let k = (j as isize + o) as usize;
                let v = cells[k];
                if v & (MODULE | SEEN) == MODULE {
                    cells[k] = v | SEEN;
                    queue[len] = k;
                    len += 1;
                    if v & FACE != 0 {
                        missing -= 1;
                        if missing == 0 {
                            break 'search;
                        }
                    }
                }
            }
        }
        cells[i] &= !SEEN;
        for &k in &queue[..len] {
            cells[k] &= !SEEN;
        }
        for &o in &offsets {
            let k = (i as isize + o) as usize;
            cells[k] &= !FACE;
        }
        missing == 0
    }

    /// Permutes the modules over their cells (distributed learners).
    pub fn shuffle_modules<R: rand::Rng + ?Sized>(&mut self, rng: &mut R) {
        use rand::seq::SliceRandom;
        self.cells.shuffle(rng);
        self.at = self.grid.indices(&self.cells);
        self.keep_blocks();
    }

    /// Checks validity from scratch (tests and assertions).
    pub fn is_valid(&self) -> bool {
        validate(&self.cells, &self.obstacles).is_ok()
    }
}

/// The start block of `n` modules (K5), module `i` at index `i`.
pub fn block_cells(n: usize) -> Vec<Cell> {
    if n == 0 {
        return Vec::new();
    }
    let c = (1..=n).take_while(|k| k * k * k <= n).last().unwrap_or(1);
    let b = (1..=n).take_while(|k| k * k * c <= n).last().unwrap_or(1);
    let a = n.div_ceil(b * c);
    (0..n)
        .map(|i| Cell::new((i % a) as i32, (i / a % b) as i32, (i / (a * b)) as i32))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dims(n: usize) -> (i32, i32, i32) {
        let cells = block_cells(n);
        let m = |f: fn(&Cell) -> i32| cells.iter().map(f).max().unwrap() + 1;
        (m(|c| c.x), m(|c| c.y), m(|c| c.z))
    }

    #[test]
    fn start_blocks_are_as_documented() {
        assert_eq!(dims(8), (2, 2, 2));
        assert_eq!(dims(12), (3, 2, 2));
        assert_eq!(dims(18), (3, 3, 2));
        assert_eq!(dims(27), (3, 3, 3));
        assert_eq!(dims(15), (4, 2, 2));
        assert_eq!(dims(1), (1, 1, 1));
        for n in 1..=64 {
            assert!(Robot::block(n).is_ok(), "{n}");
        }
    }

    #[test]
    fn invalid_robots_are_refused() {
        let c = |x, y, z| Cell::new(x, y, z);
        assert_eq!(Robot::new(vec![]).unwrap_err(), InvalidRobot::Empty);
        assert!(matches!(
            Robot::new(vec![c(0, 0, 1)]),
            Err(InvalidRobot::Ungrounded)
        ));
        assert!(matches!(
            Robot::new(vec![c(0, 0, 0), c(1, 1, 0)]),
            Err(InvalidRobot::Disconnected(..))
        ));
        assert!(matches!(
            Robot::new(vec![c(0, 0, -1)]),
            Err(InvalidRobot::BelowGround(_))
        ));
        let on = Robot::with_obstacles(vec![c(0, 0, 0)], vec![c(0, 0, 0)]);
        assert!(matches!(on, Err(InvalidRobot::OnObstacle(_))));
        assert!(
            Robot::with_obstacles(vec![c(0, 0, 1)], vec![c(0, 0, 0)]).is_ok(),
            "grounded on an obstacle"
        );
    }

    /// The 3×3×3 shell around (1, 1, 1), without the cells `missing`.
    fn shell(missing: &[Cell]) -> Vec<Cell> {
        let mut cells = Vec::new();
        for z in 0..3 {
            for y in 0..3 {
                for x in 0..3 {
                    let c = Cell::new(x, y, z);
                    if c != Cell::new(1, 1, 1) && !missing.contains(&c) {
                        cells.push(c);
                    }
                }
            }
        }
        cells
    }

    #[test]
    fn a_cavity_is_seen_at_the_start_and_when_a_move_encloses_one() {
        // A hollow cube: a sphere's Euler number, 1 - 0 tunnels + 1 cavity.
        let hollow = Robot::new(shell(&[])).unwrap();
        assert!(hollow.may_have_cavity());
        assert_eq!(hollow.euler_number(), 2);
        // The lid's centre missing, a module above it steps down into it
        // (sliding along the one beside it) and closes the cavity.
        let mut cells = shell(&[Cell::new(1, 1, 2)]);
        cells.extend([Cell::new(1, 1, 3), Cell::new(2, 1, 3)]);
        let mut r = Robot::new(cells).unwrap();
        assert!(!r.may_have_cavity());
        assert_eq!(r.euler_number(), 1);
        let m = r.len() - 2;
        assert_eq!(r.try_move(m, Action::face(5)), Some(Cell::new(1, 1, 2)));
        assert!(r.may_have_cavity());
        assert_eq!(r.euler_number(), 2);
    }

    #[test]
    fn executable_mut_is_executable_and_changes_nothing() {
        use crate::{Episode, Observer, Uniform};
        struct Check;
        impl Observer for Check {
            fn step_end(&mut self, _t: usize, robot: &Robot) {
                let mut r = robot.clone();
                for m in 0..r.len() {
                    assert_eq!(r.executable_mut(m), robot.executable(m));
                }
                assert_eq!(r.grid.cells, robot.grid.cells);
            }
        }
        for (n, seed) in [(8, 1), (18, 2), (27, 3)] {
            let mut robot = Robot::block(n).unwrap();
            let episode = Episode {
                steps: 30,
                ..Episode::default()
            };
            let mut rng = srmr_lattice::stream(seed, 0);
            episode.run(&mut robot, &mut Uniform, &mut rng, &mut Check);
        }
    }

    #[test]
    fn every_kept_block_is_the_grids_after_every_step() {
        use crate::{Episode, Observer, Uniform};
        struct Check(usize);
        impl Observer for Check {
            fn step_end(&mut self, _t: usize, robot: &Robot) {
                assert_eq!(robot.blocks.len(), robot.len());
                for m in 0..robot.len() {
                    assert_eq!(robot.blocks[m], robot.read_around(m), "module {m}");
                }
                self.0 += 1;
            }
        }
        let c = Cell::new;
        let worlds = [
            (block_cells(8), vec![]),
            (block_cells(27), vec![]),
            (block_cells(64), vec![]),
            (
                block_cells(18),
                vec![c(3, 0, 0), c(3, 1, 0), c(4, 1, 1), c(5, 0, 0)],
            ),
        ];
        for (seed, (cells, obstacles)) in worlds.into_iter().enumerate() {
            let mut robot = Robot::with_obstacles(cells, obstacles).unwrap();
            let start = robot.cells().to_vec();
            // Long enough to leave the first grid (a rebuilt one keeps them too).
            let episode = Episode {
                steps: 400,
                ..Episode::default()
            };
            let mut rng = srmr_lattice::stream(seed as u64, 0);
            robot.shuffle_modules(&mut rng);
            let mut check = Check(0);
            episode.run(&mut robot, &mut Uniform, &mut rng, &mut check);
            assert_eq!(check.0, 400);
            assert_ne!(robot.cells(), start, "the modules moved");
        }
    }

    #[test]
    fn a_pair_rolls_over_itself() {
        // Two modules side by side: the West one can go over the East one
        // (convex EU) but not slide (nothing to slide along).
        let mut r = Robot::new(vec![Cell::new(0, 0, 0), Cell::new(1, 0, 0)]).unwrap();
        let eu = Action::of_offset([1, 0, 1]).unwrap();
        assert!(r.executable(0).contains(eu));
        let names: Vec<&str> = r.executable(0).iter().map(|a| a.name()).collect();
        assert_eq!(names, ["EN", "ES", "EU"]);
        assert_eq!(r.try_move(0, eu), Some(Cell::new(1, 0, 1)));
        assert!(r.is_valid());
        assert_eq!(
            r.try_move(1, Action::face(0)),
            None,
            "nothing to slide along"
        );
    }
}
