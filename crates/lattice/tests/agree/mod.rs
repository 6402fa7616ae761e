//! Shared by the property tests: the simulator and the reference model
//! agree on everything about a module, and failures draw the world.

use crate::reference::{self, Model};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use srmr_lattice::{Action, Cell, Robot, Support, Turn};

/// The world as text (top row first, `o` marks `module`, `X` obstacles),
/// for failure messages.
pub fn draw(cells: &[Cell], obstacles: &[Cell], module: usize) -> String {
    let min_x = cells.iter().map(|c| c.x).min().unwrap() - 2;
    let max_x = cells.iter().map(|c| c.x).max().unwrap() + 2;
    let max_y = cells.iter().map(|c| c.y).max().unwrap() + 2;
    let mut out = format!(
        "x from {min_x}, module {module} at {} (cells {cells:?}, obstacles {obstacles:?}):\n",
        cells[module]
    );
    for y in (0..=max_y).rev() {
        for x in min_x..=max_x {
            let c = Cell::new(x, y);
            out.push(match cells.iter().position(|&m| m == c) {
                Some(i) if i == module => 'o',
                Some(_) => '#',
                None if obstacles.contains(&c) => 'X',
                None => '.',
            });
        }
        out.push('\n');
    }
    out
}

/// Everything the rules say about module `i`, simulator against reference.
pub fn same_module(robot: &Robot, model: &Model, i: usize) -> Result<(), TestCaseError> {
    let why = || draw(robot.cells(), robot.obstacles(), i);
    prop_assert_eq!(robot.neighbourhood(i).0, model.ring(i), "ring\n{}", why());
    prop_assert_eq!(
        robot.blocked_around(i).0,
        model.solid_ring(i),
        "blocked_around\n{}",
        why()
    );
    prop_assert_eq!(
        Turn::new(robot, i, 0).blocked(),
        model.solid_ring(i),
        "Turn::blocked\n{}",
        why()
    );
    prop_assert_eq!(
        robot.is_grounded(i),
        model.grounded_at(model.cells()[i]),
        "grounded\n{}",
        why()
    );
    prop_assert_eq!(
        robot.executable(i),
        model.executable(i),
        "executable\n{}",
        why()
    );
    prop_assert_eq!(
        robot.observe(i).bits(),
        model.observe(i),
        "observe\n{}",
        why()
    );
    prop_assert_eq!(
        robot.observe_extended(i).bits(),
        model.observe_extended(i),
        "extended\n{}",
        why()
    );
    prop_assert_eq!(
        robot.support_bit(i, Support::OneHop),
        model.support_one_hop(i),
        "one-hop\n{}",
        why()
    );
    prop_assert_eq!(
        robot.support_bit(i, Support::MultiHop),
        model.support_multi_hop(i),
        "multi-hop\n{}",
        why()
    );
    prop_assert_eq!(
        robot.observe(i).prescreened(),
        reference::prescreen(model.observe(i)),
        "prescreened\n{}",
        why()
    );
    Ok(())
}

/// The try of a walk: module `m % n` and action `k % 9`; when `onward`,
/// instead the first module from `m` on with an executable move along
/// `dir` (East 1, West -1), and the `k`-th of those moves.
pub fn pick(robot: &Robot, m: usize, k: usize, onward: bool, dir: i32) -> (usize, Action) {
    let n = robot.len();
    let along = |j: usize| {
        let s: Vec<Action> = robot
            .executable(j)
            .iter()
            .filter(|a| a.offset().0 == dir)
            .collect();
        (!s.is_empty()).then(|| (j, s[k % s.len()]))
    };
    onward
        .then(|| (0..n).map(|d| (m + d) % n).find_map(along))
        .flatten()
        .unwrap_or((m % n, Action::ALL[k % 9]))
}
