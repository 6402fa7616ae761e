//! The cube model against a plain reference written from `docs/cubes.md`
//! K1–K3, on random robots among random obstacles: the same executable
//! moves; valid robots after every move; every move undone by its inverse;
//! the y-mirror; and the 2D model inside it (K8); the observation (K4), the
//! support bit and pre-screening (K12).

use proptest::prelude::*;
use srmr_cubes::{prescreened, Action, ActionSet, Cell, Robot, FACES, OFFSETS};
use std::collections::{HashSet, VecDeque};

/// The reference: sets of cells and the rules as the text states them.
struct Reference {
    modules: HashSet<Cell>,
    obstacles: HashSet<Cell>,
}

impl Reference {
    fn occ(&self, c: Cell) -> bool {
        self.modules.contains(&c)
    }
    fn solid(&self, c: Cell) -> bool {
        c.z < 0 || self.obstacles.contains(&c)
    }
    fn free(&self, c: Cell) -> bool {
        !self.occ(c) && !self.solid(c)
    }

    fn connected(cells: &HashSet<Cell>) -> bool {
        let Some(&first) = cells.iter().next() else {
            return true;
        };
        let mut seen = HashSet::from([first]);
        let mut queue = VecDeque::from([first]);
        while let Some(c) = queue.pop_front() {
            for d in FACES {
                let n = c.offset(d);
                if cells.contains(&n) && seen.insert(n) {
                    queue.push_back(n);
                }
            }
        }
        seen.len() == cells.len()
    }

    fn executes(&self, p: Cell, a: Action) -> bool {
        if a == Action::NOP {
            return false;
        }
        let o = a.offset();
        let t = p.offset(o);
        let geometric = if a.is_face() {
            self.free(t)
                && FACES.iter().any(|&e| {
                    e[0] * o[0] + e[1] * o[1] + e[2] * o[2] == 0
                        && self.occ(p.offset(e))
                        && self.occ(p.offset(e).offset(o))
                })
        } else {
            let (d, e) = srmr_cubes::EDGES[a.index() - 7];
            let (d, e) = (FACES[d], FACES[e]);
            self.free(t)
                && (self.occ(p.offset(e)) && self.free(p.offset(d))
                    || self.occ(p.offset(d)) && self.free(p.offset(e)))
        };
        if !geometric {
            return false;
        }
        let mut rest = self.modules.clone();
        rest.remove(&p);
        if !Reference::connected(&rest) {
            return false;
        }
        rest.insert(t);
        rest.iter().any(|&c| self.solid(c.offset([0, 0, -1])))
    }
}

impl Reference {
    /// The offsets a module at `p` sees (K4).
    fn seen(&self, p: Cell) -> HashSet<[i32; 3]> {
        OFFSETS[1..]
            .iter()
            .copied()
            .filter(|&o| {
                let faces: Vec<[i32; 3]> = FACES
                    .iter()
                    .copied()
                    .filter(|f| (0..3).all(|i| f[i] == 0 || f[i] == o[i]))
                    .collect();
                self.occ(p.offset(o))
                    && (faces.len() == 1 || faces.iter().any(|&f| self.occ(p.offset(f))))
            })
            .collect()
    }

    /// The support bit (K12): a module below, not grounded with no module
    /// below it (one hop), or its column of modules reaching nothing solid.
    fn unsupported(&self, p: Cell, multi_hop: bool) -> bool {
        let below = p.offset([0, 0, -1]);
        if !self.occ(below) {
            return false;
        }
        let under = below.offset([0, 0, -1]);
        if !multi_hop {
            return !self.solid(under) && !self.occ(under);
        }
        let mut c = below;
        loop {
            let next = c.offset([0, 0, -1]);
            if self.solid(next) {
                return false;
            }
            if !self.occ(next) {
                return true;
            }
            c = next;
        }
    }
}

/// Pre-screening written from K12: the seen offsets are the only modules,
/// nothing is solid.
fn reference_prescreened(seen: &HashSet<[i32; 3]>) -> ActionSet {
    let add = |a: [i32; 3], b: [i32; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    let faces: Vec<[i32; 3]> = FACES.iter().copied().filter(|f| seen.contains(f)).collect();
    if let Some(&first) = faces.first() {
        let mut reached = HashSet::from([first]);
        let mut queue = VecDeque::from([first]);
        while let Some(c) = queue.pop_front() {
            for d in FACES {
                let n = add(c, d);
                if seen.contains(&n) && reached.insert(n) {
                    queue.push_back(n);
                }
            }
        }
        if faces.iter().any(|f| !reached.contains(f)) {
            return ActionSet::EMPTY.with(Action::NOP);
        }
    }
    let occ = |o: [i32; 3]| seen.contains(&o);
    Action::all().fold(ActionSet::EMPTY.with(Action::NOP), |set, a| {
        let o = a.offset();
        let ok = if a == Action::NOP {
            false
        } else if a.is_face() {
            !occ(o)
                && FACES.iter().any(|&e| {
                    e[0] * o[0] + e[1] * o[1] + e[2] * o[2] == 0 && occ(e) && occ(add(e, o))
                })
        } else {
            let (d, e) = srmr_cubes::EDGES[a.index() - 7];
            let (d, e) = (FACES[d], FACES[e]);
            !occ(o) && (occ(e) && !occ(d) || occ(d) && !occ(e))
        };
        if ok {
            set.with(a)
        } else {
            set
        }
    })
}

/// A robot grown from (0, 0, 0) by `steps` (module, face) choices, among
/// obstacles at the free cells `obstacles` names (within a small box).
fn robot(steps: &[(usize, usize)], obstacles: &[(i32, i32, i32)]) -> Robot {
    let mut cells = vec![Cell::new(0, 0, 0)];
    for &(m, f) in steps {
        let c = cells[m % cells.len()].offset(FACES[f % 6]);
        if c.z >= 0 && !cells.contains(&c) {
            cells.push(c);
        }
    }
    let obstacles: Vec<Cell> = obstacles
        .iter()
        .map(|&(x, y, z)| Cell::new(x, y, z))
        .filter(|c| !cells.contains(c))
        .collect();
    Robot::with_obstacles(cells, obstacles).expect("grown robots are valid")
}

fn reference(r: &Robot) -> Reference {
    Reference {
        modules: r.cells().iter().copied().collect(),
        obstacles: r.obstacles().iter().copied().collect(),
    }
}

/// `V - E + F - C` of the modules' cube complex, counted from the cells:
/// each face-adjacent pair, full unit square and full 2×2×2 block once,
/// from its lowest corner.
fn reference_euler(modules: &HashSet<Cell>) -> i32 {
    let has = |c: &Cell, o: [i32; 3]| modules.contains(&c.offset(o));
    let mut chi = 0;
    for c in modules {
        chi += 1;
        let axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
        chi -= axes.iter().filter(|&&a| has(c, a)).count() as i32;
        for (a, b) in [(0, 1), (0, 2), (1, 2)] {
            let (a, b) = (axes[a], axes[b]);
            let ab = [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
            chi += (has(c, a) && has(c, b) && has(c, ab)) as i32;
        }
        let block = (1..8).all(|k| has(c, [k & 1, k >> 1 & 1, k >> 2]));
        chi -= block as i32;
    }
    chi
}

/// Whether some cell without a module is enclosed by modules: not reached
/// from outside the modules' bounding box through such cells, moving to
/// any of the 26 around.
fn reference_has_cavity(modules: &HashSet<Cell>) -> bool {
    let lo = |f: fn(&Cell) -> i32| modules.iter().map(f).min().unwrap() - 1;
    let hi = |f: fn(&Cell) -> i32| modules.iter().map(f).max().unwrap() + 1;
    let (x0, y0, z0) = (lo(|c| c.x), lo(|c| c.y), lo(|c| c.z));
    let (x1, y1, z1) = (hi(|c| c.x), hi(|c| c.y), hi(|c| c.z));
    let inside =
        |c: &Cell| (x0..=x1).contains(&c.x) && (y0..=y1).contains(&c.y) && (z0..=z1).contains(&c.z);
    let start = Cell::new(x0, y0, z0);
    let mut seen = HashSet::from([start]);
    let mut queue = VecDeque::from([start]);
    while let Some(c) = queue.pop_front() {
        for &o in &OFFSETS[1..] {
            let n = c.offset(o);
            if inside(&n) && !modules.contains(&n) && seen.insert(n) {
                queue.push_back(n);
            }
        }
    }
    let cells = (x1 - x0 + 1) * (y1 - y0 + 1) * (z1 - z0 + 1);
    seen.len() + modules.len() < cells as usize
}

fn growth() -> impl Strategy<Value = Vec<(usize, usize)>> {
    prop::collection::vec((0..64usize, 0..6usize), 1..24)
}

fn scattered() -> impl Strategy<Value = Vec<(i32, i32, i32)>> {
    prop::collection::vec((-4..6i32, -4..5i32, 0..4i32), 0..10)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn moves_are_the_references_and_keep_the_robot_valid(
        steps in growth(),
        obstacles in scattered(),
        turns in prop::collection::vec((0..64usize, 0..19usize), 1..60),
    ) {
        let mut r = robot(&steps, &obstacles);
        for (m, a) in turns {
            let m = m % r.len();
            let reference = reference(&r);
            let p = r.cell(m);
            let want: Vec<Action> = Action::all().filter(|&a| reference.executes(p, a)).collect();
            let got: Vec<Action> = r.executable(m).iter().collect();
            prop_assert_eq!(&got, &want, "module {} at {}", m, p);
            let a = Action::from_index(a).unwrap();
            let moved = r.try_move(m, a);
            prop_assert_eq!(moved.is_some(), want.contains(&a));
            prop_assert!(r.is_valid());
            if let Some(t) = moved {
                prop_assert_eq!(t, p.offset(a.offset()));
                prop_assert!(r.executable(m).contains(a.inverse()), "{} undone by {}", a, a.inverse());
            }
        }
    }

    #[test]
    fn the_euler_number_and_the_cavity_flag_follow_the_moves(
        steps in prop::collection::vec((0..64usize, 0..6usize), 1..48),
        obstacles in scattered(),
        turns in prop::collection::vec((0..64usize, 0..19usize), 1..80),
    ) {
        let mut r = robot(&steps, &obstacles);
        for (m, a) in turns {
            r.try_move(m % r.len(), Action::from_index(a).unwrap());
            let modules: HashSet<Cell> = r.cells().iter().copied().collect();
            prop_assert_eq!(r.euler_number(), reference_euler(&modules));
            prop_assert!(r.may_have_cavity() || !reference_has_cavity(&modules));
        }
    }

    #[test]
    fn the_y_mirror_maps_moves_onto_moves(steps in growth(), obstacles in scattered()) {
        let r = robot(&steps, &obstacles);
        let m = Robot::with_obstacles(
            r.cells().iter().map(|c| c.mirrored()).collect(),
            r.obstacles().iter().map(|c| c.mirrored()).collect(),
        ).unwrap();
        for i in 0..r.len() {
            let mirrored: Vec<Action> = {
                let mut v: Vec<Action> = r.executable(i).iter().map(Action::mirrored).collect();
                v.sort();
                v
            };
            let got: Vec<Action> = m.executable(i).iter().collect();
            prop_assert_eq!(got, mirrored);
        }
    }

    #[test]
    fn a_plane_robot_moves_as_the_2d_model(
        steps in prop::collection::vec((0..64usize, 0..4usize), 1..20),
        turns in prop::collection::vec((0..64usize, 0..9usize), 1..40),
    ) {
        // Grow in the plane: 2D cells (x, y) are 3D (x, 0, y).
        let mut flat = vec![srmr_lattice::Cell::new(0, 0)];
        for &(m, f) in &steps {
            let (dx, dy) = [(1, 0), (-1, 0), (0, 1), (0, -1)][f];
            let c = flat[m % flat.len()].offset((dx, dy));
            if c.y >= 0 && !flat.contains(&c) {
                flat.push(c);
            }
        }
        let mut two = srmr_lattice::Robot::new(flat.clone()).unwrap();
        let mut three = Robot::new(flat.iter().map(|c| Cell::new(c.x, 0, c.y)).collect()).unwrap();
        let lift = |a: srmr_lattice::Action| {
            let (dx, dy) = a.offset();
            Action::of_offset([dx, 0, dy]).unwrap()
        };
        for (m, a) in turns {
            let m = m % two.len();
            let plane: Vec<Action> = {
                let mut v: Vec<Action> = two.executable(m).iter().map(lift).collect();
                v.sort();
                v
            };
            let in_plane: Vec<Action> =
                three.executable(m).iter().filter(|a| a.offset()[1] == 0).collect();
            prop_assert_eq!(in_plane, plane);
            let a = srmr_lattice::Action::ALL[a];
            let moved2 = two.try_move(m, a).map(|c| Cell::new(c.x, 0, c.y));
            let moved3 = three.try_move(m, lift(a));
            prop_assert_eq!(moved2, moved3);
        }
    }

    #[test]
    fn observations_support_and_prescreening_are_the_references(
        steps in growth(),
        obstacles in scattered(),
    ) {
        let r = robot(&steps, &obstacles);
        let reference = reference(&r);
        for m in 0..r.len() {
            let p = r.cell(m);
            let o = r.observe(m);
            let seen: HashSet<[i32; 3]> =
                (0..18).filter(|k| o >> k & 1 != 0).map(|k| OFFSETS[k + 1]).collect();
            prop_assert_eq!(&seen, &reference.seen(p), "module {} at {}", m, p);
            prop_assert_eq!(prescreened(o), reference_prescreened(&seen), "module {} at {}", m, p);
            for multi in [false, true] {
                prop_assert_eq!(r.unsupported(m, multi), reference.unsupported(p, multi));
            }
        }
    }

    #[test]
    fn plane_prescreening_is_the_2d_rules_below_three_face_neighbours(
        steps in prop::collection::vec((0..64usize, 0..4usize), 1..20),
    ) {
        let mut flat = vec![srmr_lattice::Cell::new(0, 0)];
        for &(m, f) in &steps {
            let (dx, dy) = [(1, 0), (-1, 0), (0, 1), (0, -1)][f];
            let c = flat[m % flat.len()].offset((dx, dy));
            if c.y >= 0 && !flat.contains(&c) {
                flat.push(c);
            }
        }
        let two = srmr_lattice::Robot::new(flat.clone()).unwrap();
        let three = Robot::new(flat.iter().map(|c| Cell::new(c.x, 0, c.y)).collect()).unwrap();
        for m in 0..two.len() {
            let o2 = two.observe(m);
            // SPEC §5 rule 1 (three or more face neighbours: NOP) is the
            // paper's, not the move rules': K12 derives the others only.
            if (o2.bits() & 0b0101_0101).count_ones() >= 3 {
                continue;
            }
            let lift = |a: srmr_lattice::Action| {
                let (dx, dy) = a.offset();
                Action::of_offset([dx, 0, dy]).unwrap_or(Action::NOP)
            };
            let mut want: Vec<Action> = o2.prescreened().iter().map(lift).collect();
            want.sort();
            let got: Vec<Action> = prescreened(three.observe(m)).iter().filter(|a| a.offset()[1] == 0).collect();
            prop_assert_eq!(got, want, "module {} at {:?}", m, two.cell(m));
        }
    }
}
