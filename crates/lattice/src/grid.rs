//! A dense occupancy grid around the robot, with ground rows below `y = 0`.
//!
//! The grid covers the robot's bounding box, a free margin of [`MARGIN`]
//! cells on every side (so that neighbourhood reads, up to two cells away,
//! never need bounds checks) and room to move beyond it. When a module
//! comes closer than the margin to an edge, the grid is rebuilt around the
//! robot. Memory is the bounding box plus the room: O(modules + extent) for
//! every compact robot, and at most [`MAX_GRID_CELLS`] bytes.

use crate::action::Cell;
use crate::limits::MAX_GRID_CELLS;

pub(crate) const EMPTY: u8 = 0;
pub(crate) const MODULE: u8 = 1;
/// Ground (`y < 0`) or an obstacle: blocks moves, is no substrate.
pub(crate) const GROUND: u8 = 2;
/// A cell on the grid's edge (never a module: the margin is free), where a
/// search among cells without a module knows it has reached the outside.
pub(crate) const EDGE: u8 = 4;

/// Rows of ground stored below `y = 0`.
const GROUND_ROWS: i32 = 3;
/// Free cells kept between any module and the grid's East, West and North edges.
const MARGIN: i32 = 3;
/// Room to move beyond the margin, in cells, for robots of more than this
/// many modules (smaller robots of `n` modules get `16 + n` columns on each
/// side and every row they could reach, so they rarely need a rebuild). A
/// robot whose grid would be too large with this room gets less.
const ROOM: i32 = 256;

#[derive(Clone, Debug)]
pub(crate) struct Grid {
    x0: i32,
    pub(crate) width: i32,
    height: i32,
    pub(crate) cells: Vec<u8>,
}

/// A robot's bounding box needs more than [`MAX_GRID_CELLS`] cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TooLarge {
    pub cells: u64,
}

impl Grid {
    /// A grid holding `modules` (at least one) and the `obstacles` inside
    /// it, with room to move East, West and North; an error, before
    /// anything is allocated, when even the margins alone would pass
    /// [`MAX_GRID_CELLS`].
    pub(crate) fn covering(modules: &[Cell], obstacles: &[Cell]) -> Result<Grid, TooLarge> {
        let n = modules.len().min(i32::MAX as usize) as i32;
        let min_x = modules.iter().map(|c| c.x).min().unwrap_or(0);
        let max_x = modules.iter().map(|c| c.x).max().unwrap_or(0);
        let max_y = modules.iter().map(|c| c.y).max().unwrap_or(0);
        // (pad beyond the bounding box on each side, width, height) with
        // `room` to move, or the margins alone. A valid robot of `n` modules
        // never rises above `y = n - 1` over the highest obstacle.
        let lift = obstacles.iter().map(|c| c.y + 1).max().unwrap_or(0);
        let size = |room: Option<i32>| {
            let (pad, top) = match room {
                Some(room) => (
                    MARGIN + 16 + n.min(room),
                    i64::from(max_y).max(
                        (i64::from(n - 1) + i64::from(lift))
                            .min(i64::from(max_y) + i64::from(room)),
                    ),
                ),
                None => (MARGIN, i64::from(max_y)),
            };
            let width = i64::from(max_x) - i64::from(min_x) + 1 + 2 * i64::from(pad);
            let height = i64::from(GROUND_ROWS) + top + 1 + i64::from(MARGIN);
            (pad, width, height)
        };
        let (pad, width, height) = [Some(ROOM), Some(64), Some(16), None]
            .into_iter()
            .map(size)
            .find(|&(_, w, h)| w * h <= MAX_GRID_CELLS as i64)
            .ok_or_else(|| {
                let (_, w, h) = size(None);
                TooLarge {
                    cells: (w * h) as u64,
                }
            })?;
        let (x0, width, height) = (min_x - pad, width as i32, height as i32);
        let mut cells = vec![EMPTY; width as usize * height as usize];
        cells[..(width * GROUND_ROWS) as usize].fill(GROUND);
        let mut grid = Grid {
            x0,
            width,
            height,
            cells,
        };
        for &c in obstacles {
            if grid.contains(c) {
                let i = grid.index(c);
                grid.cells[i] = GROUND;
            }
        }
        let (w, n) = (width as usize, grid.cells.len());
        for i in (0..w)
            .chain(n - w..n)
            .chain((w..n - w).step_by(w))
            .chain((2 * w - 1..n - w).step_by(w))
        {
            grid.cells[i] |= EDGE;
        }
        for &c in modules {
            let i = grid.index(c);
            grid.cells[i] = MODULE;
        }
        Ok(grid)
    }

    #[inline]
    pub(crate) fn index(&self, c: Cell) -> usize {
        debug_assert!(self.contains(c), "{c} outside the grid");
        // No overflow: the grid has at most 2^28 cells.
        ((c.y + GROUND_ROWS) * self.width + (c.x - self.x0)) as usize
    }

    /// The grid index of each of `cells`.
    pub(crate) fn indices(&self, cells: &[Cell]) -> Vec<usize> {
        cells.iter().map(|&c| self.index(c)).collect()
    }

    fn contains(&self, c: Cell) -> bool {
        c.x >= self.x0
            && c.x - self.x0 < self.width
            && c.y >= -GROUND_ROWS
            && c.y < self.height - GROUND_ROWS
    }

    /// Whether `c` is a module, for any cell (outside the grid is empty,
    /// below `y = 0` is ground).
    pub(crate) fn occupied(&self, c: Cell) -> bool {
        self.contains(c) && self.cells[self.index(c)] & MODULE != 0
    }

    /// Whether `c` is ground or an obstacle, for a cell within two of a module.
    #[inline]
    pub(crate) fn solid_at(&self, i: usize) -> bool {
        self.cells[i] & GROUND != 0
    }

    /// Whether a module at `c` still has the full margin around it.
    #[inline]
    pub(crate) fn has_margin(&self, c: Cell) -> bool {
        c.x - self.x0 >= MARGIN
            && self.x0 + self.width - 1 - c.x >= MARGIN
            && self.height - GROUND_ROWS - 1 - c.y >= MARGIN
    }

    /// The occupancy of the eight cells around index `i`, bit `k-1` for
    /// position `k` (ground reads as empty).
    #[inline]
    pub(crate) fn ring(&self, i: usize) -> u8 {
        self.gather::<MODULE>(i)
    }

    /// The ground and obstacle cells among the eight around index `i`, in
    /// the bit order of [`Grid::ring`].
    #[inline]
    pub(crate) fn solid_ring(&self, i: usize) -> u8 {
        self.gather::<GROUND>(i)
    }

    /// Flag `FLAG` of the eight cells around index `i`, in the bit order of
    /// [`Grid::ring`]: the three rows read as three words (one bounds check),
    /// each row's three flags gathered into three bits by a multiplication,
    /// and the nine bits put in ring order by a table, where moving each
    /// cell's flag to its place took half as many instructions again, and
    /// reading the cells one at a time twice as many (callgrind).
    #[inline(always)]
    fn gather<const FLAG: u8>(&self, i: usize) -> u8 {
        let w = self.width as u32 as usize;
        let rows = &self.cells[i - w - 1..][..2 * w + 4];
        // A row's west, centre and east flags as bits 0, 1, 2: the flags of
        // bytes 0, 1, 2 moved to bits 16, 17, 18 (no two partial products
        // meet there).
        let row = |j: usize| {
            let bytes: [u8; 4] = rows[j..j + 4].try_into().expect("four cells");
            let flags = u32::from_le_bytes(bytes) >> FLAG.trailing_zeros() & 0x01_0101;
            (flags.wrapping_mul(0x1_0204) >> 16) as usize & 7
        };
        RING_OF_ROWS[row(0) | row(w) << 3 | row(2 * w) << 6]
    }
}

/// `RING_OF_ROWS[s | h << 3 | n << 6]`: the ring of the block whose South,
/// middle and North rows are `s`, `h` and `n` (west cell lowest, the
/// middle's centre ignored), ring bit `k - 1` for position `k`.
static RING_OF_ROWS: [u8; 512] = {
    // Row-major bit of each ring position N, NE, E, SE, S, SW, W, NW.
    const AT: [usize; 8] = [7, 8, 5, 2, 1, 0, 3, 6];
    let mut table = [0; 512];
    let mut rows = 0;
    while rows < 512 {
        let mut k = 0;
        while k < 8 {
            table[rows] |= ((rows >> AT[k] & 1) as u8) << k;
            k += 1;
        }
        rows += 1;
    }
    table
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::action::Action;

    /// Every pattern of the nine cells, each one of the cell kinds, read
    /// as rings against one cell at a time.
    #[test]
    fn rings_are_read_as_one_cell_at_a_time() {
        let kinds = [EMPTY, MODULE, GROUND, EDGE, GROUND | EDGE];
        let w = 5;
        let at = 2 * w + 2;
        let mut grid = Grid {
            x0: 0,
            width: w as i32,
            height: 5,
            cells: vec![EMPTY; w * 5],
        };
        for pattern in 0..5usize.pow(9) {
            let mut rest = pattern;
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    grid.cells[(at as i64 + dx + dy * w as i64) as usize] = kinds[rest % 5];
                    rest /= 5;
                }
            }
            let by_cell = |flag: u8| {
                // Ring bit `k` is the cell of move `k + 1` (N, NE, ..., NW).
                Action::ALL[1..]
                    .iter()
                    .enumerate()
                    .fold(0u8, |ring, (k, a)| {
                        let (dx, dy) = a.offset();
                        let c = grid.cells
                            [(at as i64 + i64::from(dx) + i64::from(dy) * w as i64) as usize];
                        ring | u8::from(c & flag != 0) << k
                    })
            };
            assert_eq!(grid.ring(at), by_cell(MODULE), "pattern {pattern}");
            assert_eq!(grid.solid_ring(at), by_cell(GROUND), "pattern {pattern}");
        }
    }
}
