//! The fast simulator against the reference model (tests/reference), on random
//! valid robots and random actions, plus exhaustive checks of the public
//! per-neighbourhood functions over all their inputs.

mod agree;
mod reference;

use agree::same_module;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestCaseError;
use rand::{RngExt, SeedableRng};
use reference::{add, cell, xy, Model, Xy, FACES, POSITION};
use srmr_lattice::{
    forced_corners, geometric_moves, prescreen, Action, ActionSet, Cell, ExtendedObservation,
    Observation, Robot, SimRng,
};
use std::cmp::Reverse;
use std::collections::HashSet;

// ---- Random valid robots. ----

/// Grows a 4-connected polyomino of `n` cells from `(x0, 0)`: each new cell is
/// a free cell with `y >= 0` next to the cells so far, picked by `choices`.
/// `tall` picks only among the highest third of the candidates, which makes
/// towers, overhangs and hanging columns common.
fn grow(n: usize, x0: i32, tall: bool, choices: &[u32]) -> Vec<Cell> {
    let mut cells = vec![(x0, 0)];
    let mut set: HashSet<Xy> = cells.iter().copied().collect();
    for &choice in &choices[..n - 1] {
        let mut frontier: Vec<Xy> = set
            .iter()
            .flat_map(|&p| FACES.map(|f| add(p, f)))
            .filter(|q| q.1 >= 0 && !set.contains(q))
            .collect();
        frontier.sort();
        frontier.dedup();
        if tall {
            frontier.sort_by_key(|q| Reverse(q.1)); // stable: still deterministic
            frontier.truncate(frontier.len().div_ceil(3));
        }
        let q = frontier[choice as usize % frontier.len()];
        set.insert(q);
        cells.push(q);
    }
    cells.into_iter().map(cell).collect()
}

/// Cells of a random valid robot with 1..=max modules, in random module order.
fn arb_robot(max: usize) -> impl Strategy<Value = Vec<Cell>> {
    (1..=max, -3i32..=3, any::<bool>(), vec(any::<u32>(), max))
        .prop_map(|(n, x0, tall, choices)| grow(n, x0, tall, &choices))
        .prop_shuffle()
}

/// The robot as text (top row first, `o` marks `module`), for failure messages.
fn draw(cells: &[Cell], module: usize) -> String {
    agree::draw(cells, &[], module)
}

/// The whole state: same cells, and every module agrees.
fn same_robot(robot: &Robot, model: &Model) -> Result<(), TestCaseError> {
    prop_assert_eq!(robot.cells(), &model.as_cells()[..]);
    prop_assert!(robot.is_valid() && model.is_valid());
    for i in 0..robot.len() {
        same_module(robot, model, i)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn every_module_agrees_with_the_reference(cells in arb_robot(25)) {
        let robot = Robot::new(cells).unwrap();
        same_robot(&robot, &Model::of(&robot))?;
    }

    /// The O(n) pass over all modules (cut modules found once) gives each
    /// module's executable moves, as the search per module does.
    #[test]
    fn executable_all_is_executable_for_each_module(cells in arb_robot(40)) {
        let robot = Robot::new(cells).unwrap();
        let each: Vec<_> = (0..robot.len()).map(|i| robot.executable(i)).collect();
        prop_assert_eq!(robot.executable_all(), each, "\n{}", draw(robot.cells(), 0));
    }

    /// `try_move` executes exactly the executable moves, keeps the robot
    /// valid, and a failed action changes nothing.
    #[test]
    fn try_move_executes_exactly_the_executable_moves(
        cells in arb_robot(25),
        tries in vec((any::<usize>(), any::<bool>(), 0usize..9), 1..40),
    ) {
        let mut robot = Robot::new(cells).unwrap();
        let mut model = Model::of(&robot);
        for (m, pick_executable, k) in tries {
            let i = m % robot.len();
            let exec = robot.executable(i);
            // Half the tries pick an executable move, so that moves happen.
            let a = match exec.iter().nth(k % exec.len().max(1)) {
                Some(a) if pick_executable => a,
                _ => Action::ALL[k],
            };
            let before = robot.cells().to_vec();
            let moved = robot.try_move(i, a);
            prop_assert_eq!(moved.is_some(), exec.contains(a), "{}\n{}", a, draw(&before, i));
            prop_assert_eq!(moved.map(xy), model.try_move(i, a), "{}\n{}", a, draw(&before, i));
            match moved {
                None => prop_assert_eq!(robot.cells(), &before[..]),
                Some(t) => {
                    prop_assert!(robot.is_valid());
                    prop_assert_eq!(robot.cell(i), t);
                    let others = (0..before.len()).filter(|&j| j != i);
                    prop_assert!(others.clone().all(|j| robot.cell(j) == before[j]));
                }
            }
        }
        same_robot(&robot, &model)?;
    }

    /// Pre-screening never hides an executable move (unless rules 1–3 confine
    /// the module to NOP), and a pre-screened move fails only because of the
    /// ground the module cannot see: its target is ground, or it is the last
    /// module on `y = 0` leaving it. (Rules 1–3 keep cut modules still.)
    #[test]
    fn prescreening_keeps_executable_moves(cells in arb_robot(25)) {
        let robot = Robot::new(cells).unwrap();
        let model = Model::of(&robot);
        let on_ground = model.cells().iter().filter(|c| c.1 == 0).count();
        for i in 0..robot.len() {
            let obs = robot.observe(i);
            let allowed = obs.prescreened();
            let exec = robot.executable(i);
            prop_assert!(allowed.contains(Action::Nop));
            if reference::confined(obs.bits()) {
                prop_assert_eq!(allowed, ActionSet::NOP);
                continue;
            }
            for a in exec.iter() {
                let why = || draw(robot.cells(), i);
                prop_assert!(allowed.contains(a), "{} not pre-screened\n{}", a, why());
            }
            let p = model.cells()[i];
            for a in allowed.iter().filter(|&a| a != Action::Nop && !exec.contains(a)) {
                let t = add(p, POSITION[a as usize - 1]);
                let last_leaves = p.1 == 0 && t.1 > 0 && on_ground == 1;
                prop_assert!(t.1 < 0 || last_leaves, "{} fails\n{}", a, draw(robot.cells(), i));
            }
        }
    }
}

// ---- Long walks in lockstep, far enough to rebuild the grid. ----

/// Drives a robot with random tries in lockstep with the reference: `bias`
/// of the time (out of 256) a module with a move towards `dir` (+1 East, -1
/// West) takes one, otherwise a random module tries a random action. Checks
/// the moved module every try and the whole state every 25 tries; returns how
/// far the westmost or eastmost module got from its start, in `dir`.
fn walk(
    cells: Vec<Cell>,
    dir: i32,
    tries: &[(usize, u8, usize)],
    bias: u8,
) -> Result<i32, TestCaseError> {
    let mut robot = Robot::new(cells).unwrap();
    let mut model = Model::of(&robot);
    let front = |r: &Robot| r.cells().iter().map(|c| c.x * dir).max().unwrap();
    let start = front(&robot);
    let mut furthest = 0;
    for (step, &(m, kind, k)) in tries.iter().enumerate() {
        let (i, a) = agree::pick(&robot, m, k, kind < bias, dir);
        let before = robot.cells().to_vec();
        prop_assert_eq!(
            robot.executable(i),
            model.executable(i),
            "step {}\n{}",
            step,
            draw(&before, i)
        );
        let moved = robot.try_move(i, a);
        prop_assert_eq!(
            moved.map(xy),
            model.try_move(i, a),
            "step {} {}\n{}",
            step,
            a,
            draw(&before, i)
        );
        prop_assert_eq!(robot.cells(), &model.as_cells()[..]);
        same_module(&robot, &model, i)?;
        if step % 25 == 0 {
            same_robot(&robot, &model)?;
        }
        furthest = furthest.max(front(&robot) - start);
    }
    same_robot(&robot, &model)?;
    Ok(furthest)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn long_random_walks_agree_with_the_reference(
        cells in arb_robot(10),
        east in any::<bool>(),
        tries in vec((any::<usize>(), any::<u8>(), any::<usize>()), 200..500),
    ) {
        walk(cells, if east { 1 } else { -1 }, &tries, 216)?;
    }
}

/// Fixed walks of small blocks, East and West, that surely travel > 40 cells
/// (past the simulator's grid margin, so its grid is rebuilt several times).
/// Blocks of 6 or more tend to end in a configuration where no module has an
/// onward move (the paper's stuck local optima), so these stay small.
#[test]
fn walks_travel_far_east_and_west() {
    let mut rng = SimRng::seed_from_u64(2008);
    for n in [2, 3, 4] {
        for dir in [1, -1] {
            let tries: Vec<(usize, u8, usize)> = (0..500)
                .map(|_| {
                    (
                        rng.random_range(0..n),
                        rng.random(),
                        rng.random_range(0..64),
                    )
                })
                .collect();
            let cells = Robot::block(n).unwrap().cells().to_vec();
            let furthest = walk(cells, dir, &tries, 230).unwrap();
            assert!(
                furthest > 40,
                "{n} modules towards {dir} got only {furthest} cells"
            );
        }
    }
}

// ---- Exhaustive: every neighbourhood, every observation. ----

/// Occupancy of the ring positions in `mask` around the origin.
fn ring_occ(mask: u8) -> impl Fn(Xy) -> bool {
    move |c| {
        POSITION
            .iter()
            .position(|&d| d == c)
            .is_some_and(|j| mask & (1 << j) != 0)
    }
}

#[test]
fn geometric_moves_of_every_neighbourhood() {
    for mask in 0..=255u8 {
        let occ = ring_occ(mask);
        for on_ground in [false, true] {
            // For a module on y = 0 the three cells below are ground.
            let blocked = |c: Xy| occ(c) || (on_ground && c.1 < 0);
            let want: ActionSet = (1..=8)
                .filter(|&k| reference::move_rule_allows((0, 0), POSITION[k - 1], &occ, &blocked))
                .map(reference::action)
                .collect();
            // SE, S and SW (bits 3, 4, 5) are ground there, never modules.
            let ground = if on_ground { 0b0011_1000 } else { 0 };
            if mask & ground != 0 {
                continue;
            }
            assert_eq!(
                geometric_moves(mask, mask | ground),
                want,
                "mask {mask:#010b}"
            );
        }
    }
}

#[test]
fn observation_and_prescreening_of_every_neighbourhood() {
    for mask in 0..=255u8 {
        let obs = reference::forced(mask);
        assert_eq!(Observation::from_bits(mask).bits(), obs, "{mask:#010b}");
        assert_eq!(forced_corners(mask), obs, "{mask:#010b}");
        let want = reference::prescreen(obs);
        assert_eq!(
            Observation::from_bits(mask).prescreened(),
            want,
            "{mask:#010b}"
        );
        assert_eq!(prescreen(obs), want, "{mask:#010b}");
    }
    // 256 bit patterns, but only the forced ones are observations.
    let distinct: HashSet<u8> = (0..=255).map(reference::forced).collect();
    assert!(distinct.len() < 256);
}

#[test]
fn extended_observation_of_every_pattern() {
    for bits in 0..4096u16 {
        assert_eq!(
            ExtendedObservation::from_bits(bits).bits(),
            reference::forced_extended(bits),
            "{bits:#014b}"
        );
    }
}

/// The generator should reach the interesting cases, or the properties
/// above prove little: cut modules, a last module on the ground with a move,
/// support protocols that disagree, confined modules with moves.
#[test]
fn generator_reaches_the_corner_cases() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = arb_robot(25);
    let mut seen = [0usize; 5];
    for _ in 0..400 {
        let cells = strategy.new_tree(&mut runner).unwrap().current();
        let m = Model::new(cells.iter().map(|&c| xy(c)).collect());
        let on_ground = m.cells().iter().filter(|c| c.1 == 0).count();
        for i in 0..m.cells().len() {
            let rule = (1..=8).any(|k| m.move_rule(i, k));
            seen[0] += (rule && m.is_cut(i)) as usize;
            seen[1] += (rule && !m.is_cut(i) && on_ground == 1 && m.cells()[i].1 == 0) as usize;
            seen[2] += (m.support_one_hop(i) != m.support_multi_hop(i)) as usize;
            seen[3] += (reference::confined(m.observe(i)) && !m.executable(i).is_empty()) as usize;
            seen[4] += (m.ring(i) != m.observe(i)) as usize;
        }
    }
    assert!(seen.iter().all(|&s| s >= 10), "{seen:?}");
}
