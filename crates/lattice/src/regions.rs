//! The regions of a robot's grid without a module: the outside and each
//! hole (8-connected, as holes among 4-connected modules are), labelled
//! and kept up to date by every move, so that whether a module holds a
//! robot with holes together is read from the labels around it instead of
//! searched for.
//!
//! Removing a module whose ring leaves its face neighbours apart changes
//! the Euler number `components - holes` by `-EULER[ring]`, and the holes
//! by how many distinct regions the freed cell joins; so the components
//! left follow from the labels of its ring alone ([`Regions::splits`]).
//! A move keeps the labels: the freed cell joins the regions around it
//! (the holes among them relabelled), and the filled cell may split its
//! region, by as many new holes as the Euler number says, found by
//! searches from the cells around it that stop once that many have run
//! out of cells.

use crate::grid::{EDGE, MODULE};
use crate::neighbourhood::EULER;

/// The label of the region that reaches the grid's edge.
const OUTSIDE: u32 = 0;
/// Not labelled yet, while labelling from scratch.
const UNSET: u32 = u32::MAX;
/// More labels than one move takes (one, then one a cell of a ring).
const SPARE: u32 = 16;

/// Labels per grid cell (stale under modules). Empty while the robot has
/// had no hole since its grid was built: every cell without a module is
/// then outside.
#[derive(Clone, Debug, Default)]
pub(crate) struct Regions {
    label: Vec<u32>,
    /// The next unused label.
    next: u32,
    /// Scratch: the cells to relabel next, and what each of a move's
    /// searches reached (made at the first: a robot holds few bytes).
    stack: Vec<usize>,
    queues: Vec<Vec<usize>>,
}

/// The eight cells around grid index `i` in ring order (N, NE, E, SE, S,
/// SW, W, NW), in a grid `w` cells wide.
#[inline]
fn around(w: usize, i: usize) -> [usize; 8] {
    [
        i + w,
        i + w + 1,
        i + 1,
        i - w + 1,
        i - w,
        i - w - 1,
        i - 1,
        i + w - 1,
    ]
}

impl Regions {
    /// The labels of a grid (`cells`, `w` wide) whose robot has `euler`
    /// as its Euler number: none needed without holes.
    pub(crate) fn of(cells: &[u8], w: usize, euler: i64) -> Regions {
        let mut regions = Regions::default();
        if euler != 1 {
            regions.label_all(cells, w);
        }
        regions
    }

    /// Labels every cell from scratch: the outside from the corner (the
    /// grid's edge holds no module), then each hole.
    fn label_all(&mut self, cells: &[u8], w: usize) {
        self.label.clear();
        self.label.resize(cells.len(), UNSET);
        self.next = OUTSIDE + 1;
        self.flood(cells, w, 0, OUTSIDE);
        for c in 0..cells.len() {
            if cells[c] & MODULE == 0 && self.label[c] == UNSET {
                let hole = self.next;
                self.next += 1;
                self.flood(cells, w, c, hole);
            }
        }
    }

    /// Labels the unlabelled cells without a module 8-connected to `start`
    /// (in the grid's bounds) as `label`.
    fn flood(&mut self, cells: &[u8], w: usize, start: usize, label: u32) {
        let h = cells.len() / w;
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        self.label[start] = label;
        stack.push(start);
        while let Some(c) = stack.pop() {
            let (x, y) = (c % w, c / w);
            for dy in -1..=1isize {
                for dx in -1..=1isize {
                    let (nx, ny) = (x as isize + dx, y as isize + dy);
                    if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                        continue;
                    }
                    let n = ny as usize * w + nx as usize;
                    if cells[n] & MODULE == 0 && self.label[n] == UNSET {
                        self.label[n] = label;
                        stack.push(n);
                    }
                }
            }
        }
        self.stack = stack;
    }

    /// Whether removing the module at grid index `i` (with `ring`, which
    /// leaves its face neighbours apart) would split the robot, which has
    /// a hole. The freed cell joins the distinct regions around it: the
    /// holes among them stop being holes if the outside is one of them,
    /// all but one otherwise, and with none around it the cell is a new
    /// hole. Then `components = 1 - EULER[ring] + change in holes`.
    pub(crate) fn splits(&self, i: usize, w: usize, ring: u8) -> bool {
        debug_assert!(!self.label.is_empty(), "a robot with holes has labels");
        let mut seen = [OUTSIDE; 8];
        let (mut holes, mut outside, mut any) = (0usize, false, false);
        for (k, c) in around(w, i).into_iter().enumerate() {
            if ring >> k & 1 != 0 {
                continue;
            }
            any = true;
            let l = self.label[c];
            if l == OUTSIDE {
                outside = true;
            } else if !seen[..holes].contains(&l) {
                seen[holes] = l;
                holes += 1;
            }
        }
        let change = match (any, outside) {
            (false, _) => 1,
            (true, true) => -(holes as i64),
            (true, false) => 1 - holes as i64,
        };
        change - i64::from(EULER[ring as usize]) >= 1
    }

    /// The first half of a move in a robot that has or will have a hole:
    /// the module at `i` has left (`cells[i]` is empty; its target is
    /// still empty too), and `i` joins the regions around it.
    pub(crate) fn vacate(&mut self, cells: &[u8], w: usize, i: usize) {
        if self.label.is_empty() {
            // No hole so far: every cell is outside.
            self.label.resize(cells.len(), OUTSIDE);
            self.next = OUTSIDE + 1;
        } else if self.next > u32::MAX - SPARE {
            // Labels running out: all again from scratch, which counts anew.
            self.label_all(cells, w);
        }
        let mut target = None;
        let mut mixed = false;
        for c in around(w, i) {
            if cells[c] & MODULE == 0 {
                let l = self.label[c];
                match target {
                    None => target = Some(l),
                    Some(t) if t != l => {
                        mixed = true;
                        if l == OUTSIDE {
                            target = Some(OUTSIDE);
                        }
                    }
                    Some(_) => {}
                }
            }
        }
        let Some(target) = target else {
            // Walled in: a hole of one cell.
            self.label[i] = self.take(1);
            return;
        };
        self.label[i] = target;
        if mixed {
            // The other regions (holes: the outside, if there, is the
            // target) join it; none reaches the grid's edge.
            let mut stack = std::mem::take(&mut self.stack);
            stack.clear();
            stack.push(i);
            while let Some(c) = stack.pop() {
                for n in around(w, c) {
                    if cells[n] & MODULE == 0 && self.label[n] != target {
                        self.label[n] = target;
                        stack.push(n);
                    }
                }
            }
            self.stack = stack;
        }
    }

    /// A move's freed cell in a robot without holes before and after it:
    /// outside, if there are labels.
    #[inline]
    pub(crate) fn outside(&mut self, i: usize) {
        if let Some(l) = self.label.get_mut(i) {
            *l = OUTSIDE;
        }
    }

    /// The second half of a move: the module is now at `t` (`cells[t]`),
    /// which split its region by `new_holes` new holes (`-EULER` of its
    /// ring, the robot being connected). One search from each cell around
    /// `t` without a module, taking turns a cell at a time; searches that
    /// meet join, and one that reaches the grid's edge is the outside,
    /// never run out. Each group that runs out of cells is a new hole,
    /// until `new_holes` have; the rest keeps the region's label.
    pub(crate) fn fill(&mut self, cells: &[u8], w: usize, t: usize, new_holes: i64) {
        if new_holes <= 0 {
            // The region goes on without `t` (a move's freed cell is next
            // to it, so `t` was never a region alone).
            debug_assert_eq!(new_holes, 0, "a move never fills a hole of one cell");
            return;
        }
        let region = self.label[t];
        let base = self.take(8);
        let mut queues = std::mem::take(&mut self.queues);
        queues.resize_with(8, Vec::new);
        let mut k = 0;
        for c in around(w, t) {
            if cells[c] & MODULE == 0 {
                self.label[c] = base + k as u32;
                queues[k].clear();
                queues[k].push(c);
                k += 1;
            }
        }
        let mut group: [usize; 8] = std::array::from_fn(|s| s);
        let mut head = [0usize; 8];
        // Per group: reached the grid's edge (the outside), or ran out.
        let (mut open, mut closed) = ([false; 8], [false; 8]);
        let mut found = 0;
        'search: loop {
            let mut moved = false;
            for s in 0..k {
                if closed[group[s]] || open[group[s]] {
                    continue;
                }
                if let Some(&c) = queues[s].get(head[s]) {
                    head[s] += 1;
                    moved = true;
                    if cells[c] & EDGE != 0 {
                        open[group[s]] = true;
                        continue;
                    }
                    for m in around(w, c) {
                        if cells[m] & MODULE != 0 {
                            continue;
                        }
                        let l = self.label[m];
                        if l == region {
                            self.label[m] = base + s as u32;
                            queues[s].push(m);
                        } else if (base..base + k as u32).contains(&l) {
                            let (from, to) = (group[(l - base) as usize], group[s]);
                            if from != to {
                                group
                                    .iter_mut()
                                    .filter(|g| **g == from)
                                    .for_each(|g| *g = to);
                                open[to] |= open[from];
                            }
                        }
                    }
                }
                let g = group[s];
                let done = |r: usize| head[r] == queues[r].len();
                if !open[g] && (0..k).all(|r| group[r] != g || done(r)) {
                    // A new hole: its cells take one label.
                    closed[g] = true;
                    for r in (0..k).filter(|&r| group[r] == g) {
                        for &c in &queues[r] {
                            self.label[c] = base + g as u32;
                        }
                    }
                    found += 1;
                    if found == new_holes {
                        break 'search;
                    }
                }
            }
            if !moved {
                debug_assert!(false, "{found} of {new_holes} new holes found");
                break;
            }
        }
        // What was reached of the region that goes on takes its label again.
        for s in (0..k).filter(|&s| !closed[group[s]]) {
            for &c in &queues[s] {
                self.label[c] = region;
            }
        }
        self.queues = queues;
    }

    /// `count` unused labels, the first returned (there are always enough:
    /// see [`Regions::vacate`]).
    fn take(&mut self, count: u32) -> u32 {
        let first = self.next;
        self.next += count;
        first
    }

    /// Whether the labels part the cells without a module as labelling
    /// from scratch does, the outside labelled as such (tests).
    #[cfg(test)]
    pub(crate) fn agree_with_scratch(&self, cells: &[u8], w: usize) -> bool {
        use std::collections::HashMap;
        let mut scratch = Regions::default();
        scratch.label_all(cells, w);
        let ours = |c: usize| self.label.get(c).copied().unwrap_or(OUTSIDE);
        let (mut to, mut from) = (HashMap::new(), HashMap::new());
        (0..cells.len())
            .filter(|&c| cells[c] & MODULE == 0)
            .map(|c| (ours(c), scratch.label[c]))
            .filter(|&pair| pair != (OUTSIDE, OUTSIDE))
            .all(|(a, b)| {
                a != OUTSIDE
                    && b != OUTSIDE
                    && *to.entry(a).or_insert(b) == b
                    && *from.entry(b).or_insert(a) == a
            })
    }
}
