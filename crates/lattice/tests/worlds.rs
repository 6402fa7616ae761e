//! The fast simulator among obstacles (`docs/worlds.md`) against the
//! reference model (tests/reference), on random worlds: columns, blocks,
//! ledges and floating cells around a random robot grounded among them, plus
//! obstacles dropped right next to its modules and under its overhangs.
//!
//! The rules checked: obstacles block targets and swept cells like the
//! ground, are no substrate, take no part in connectivity; a module is
//! grounded on the ground or an obstacle, and a move executes only if the
//! rest stays 4-connected and some module is grounded afterwards.

mod agree;
mod reference;

use agree::{draw, same_module};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestCaseError;
use rand::{Rng, RngExt, SeedableRng};
use reference::{add, cell, xy, Model, Xy, FACES, POSITION};
use srmr_lattice::{
    Action, Cell, Controller, Episode, InvalidRobot, Observer, Robot, SimRng, Support, Turn,
    TurnOrder,
};
use std::cmp::Reverse;
use std::collections::HashSet;

// ---- Random worlds. ----

/// A robot among obstacles, as given to `Robot::with_obstacles` (the
/// obstacle list may repeat cells and is not sorted).
#[derive(Clone, Debug)]
struct World {
    cells: Vec<Cell>,
    obstacles: Vec<Cell>,
}

impl World {
    fn robot(&self) -> Robot {
        Robot::with_obstacles(self.cells.clone(), self.obstacles.clone())
            .unwrap_or_else(|e| panic!("{e}\n{}", draw(&self.cells, &self.obstacles, 0)))
    }

    /// The reference model, built from the world itself, not from the robot.
    fn model(&self) -> Model {
        Model::with_obstacles(
            self.cells.iter().map(|&c| xy(c)).collect(),
            self.obstacles.iter().map(|&c| xy(c)).collect(),
        )
    }
}

/// A piece of terrain: `(kind, x, y, w, h)`.
type Feature = (u8, i32, i32, i32, i32);

/// Obstacle cells of the features: a column standing on the ground, a block
/// (floating or standing), a single cell, or a one-row ledge (an overhang).
fn terrain(features: &[Feature]) -> Vec<Xy> {
    let mut out = Vec::new();
    for &(kind, x, y, w, h) in features {
        match kind % 4 {
            0 => out.extend((0..h).map(|dy| (x, dy))),
            1 => out.extend((0..w).flat_map(|dx| (0..h).map(move |dy| (x + dx, y + dy)))),
            2 => out.push((x, y)),
            _ => out.extend((0..=w).map(|dx| (x + dx, y + 1))),
        }
    }
    out
}

/// Builds a world from random choices: the terrain; a start cell that is
/// grounded (on top of an obstacle when `high` and there is one); a
/// polyomino of up to `n` modules grown from it through free cells (`tall`:
/// among the highest third of the candidates); then obstacles on free cells
/// touching the robot (`near`: `true` picks a free cell directly below a
/// module, `false` any free cell of a module's Moore ring); the modules in
/// an order given by `keys`.
#[allow(clippy::too_many_arguments)]
fn build(
    n: usize,
    features: &[Feature],
    high: bool,
    start: u32,
    tall: bool,
    growth: &[u32],
    near: &[(bool, u32)],
    keys: &[u32],
) -> World {
    let mut obstacles = terrain(features);
    let mut solid: HashSet<Xy> = obstacles.iter().copied().collect();
    let grounded = |c: Xy, solid: &HashSet<Xy>| c.1 == 0 || solid.contains(&(c.0, c.1 - 1));
    let mut starts: Vec<Xy> = (-8..=12)
        .flat_map(|x| (0..=8).map(move |y| (x, y)))
        .filter(|c| !solid.contains(c) && grounded(*c, &solid))
        .collect();
    if high && starts.iter().any(|c| c.1 > 0) {
        starts.retain(|c| c.1 > 0);
    }
    let mut cells = vec![starts[start as usize % starts.len()]];
    let mut set: HashSet<Xy> = cells.iter().copied().collect();
    for &choice in &growth[..n - 1] {
        let mut frontier: Vec<Xy> = set
            .iter()
            .flat_map(|&p| FACES.map(|f| add(p, f)))
            .filter(|q| q.1 >= 0 && !set.contains(q) && !solid.contains(q))
            .collect();
        frontier.sort();
        frontier.dedup();
        if frontier.is_empty() {
            break; // walled in
        }
        if tall {
            frontier.sort_by_key(|q| Reverse(q.1));
            frontier.truncate(frontier.len().div_ceil(3));
        }
        let q = frontier[choice as usize % frontier.len()];
        set.insert(q);
        cells.push(q);
    }
    for &(below, choice) in near {
        let free = |q: &Xy| q.1 >= 0 && !set.contains(q) && !solid.contains(q);
        let mut spots: Vec<Xy> = if below {
            cells
                .iter()
                .map(|&(x, y)| (x, y - 1))
                .filter(free)
                .collect()
        } else {
            cells
                .iter()
                .flat_map(|&p| POSITION.map(|d| add(p, d)))
                .filter(free)
                .collect()
        };
        spots.sort();
        spots.dedup();
        if let Some(&q) = spots.get(choice as usize % spots.len().max(1)) {
            solid.insert(q);
            obstacles.push(q);
        }
    }
    let mut order: Vec<usize> = (0..cells.len()).collect();
    order.sort_by_key(|&i| (keys[i], i));
    World {
        cells: order.iter().map(|&i| cell(cells[i])).collect(),
        obstacles: obstacles.into_iter().map(cell).collect(),
    }
}

fn arb_feature() -> impl Strategy<Value = Feature> {
    (0u8..4, -7i32..=9, 0i32..=5, 1i32..=3, 1i32..=4)
}

/// A random valid world with 1..=max modules and up to `features` pieces
/// of terrain (0 gives flat ground, perhaps with obstacles next to the robot
/// when `near` is on).
fn arb_world(max: usize, features: usize, near: bool) -> impl Strategy<Value = World> {
    (
        1..=max,
        vec(arb_feature(), 0..=features),
        any::<bool>(),
        any::<u32>(),
        any::<bool>(),
        vec(any::<u32>(), max),
        vec((any::<bool>(), any::<u32>()), 0..=if near { 6 } else { 0 }),
        vec(any::<u32>(), max),
    )
        .prop_map(|(n, f, high, start, tall, growth, near, keys)| {
            build(n, &f, high, start, tall, &growth, &near, &keys)
        })
}

// ---- Comparisons. ----

/// The robot is valid, on no obstacle, and every module's executable moves,
/// one at a time and all at once, are the reference's.
fn valid_and_same_moves(robot: &Robot, model: &Model) -> Result<(), TestCaseError> {
    let why = || draw(robot.cells(), robot.obstacles(), 0);
    prop_assert_eq!(robot.cells(), &model.as_cells()[..], "\n{}", why());
    prop_assert!(robot.is_valid(), "simulator says invalid\n{}", why());
    prop_assert!(model.is_valid(), "reference says invalid\n{}", why());
    for &c in robot.cells() {
        prop_assert!(
            !model.obstacle(xy(c)),
            "module on obstacle {}\n{}",
            c,
            why()
        );
        prop_assert!(!robot.is_obstacle(c) && !robot.is_blocked(c));
    }
    prop_assert!(model.grounded_count() >= 1);
    let want: Vec<_> = (0..model.cells().len())
        .map(|i| model.executable(i))
        .collect();
    let each: Vec<_> = (0..robot.len()).map(|i| robot.executable(i)).collect();
    prop_assert_eq!(&each, &want, "executable\n{}", why());
    prop_assert_eq!(robot.executable_all(), want, "executable_all\n{}", why());
    Ok(())
}

/// The whole state: the obstacles, every cell's blocking, every module.
fn same_world(robot: &Robot, model: &Model) -> Result<(), TestCaseError> {
    valid_and_same_moves(robot, model)?;
    let obstacles: Vec<Cell> = model.obstacles().into_iter().map(cell).collect();
    prop_assert_eq!(robot.obstacles(), &obstacles[..]);
    let min_x = robot.cells().iter().map(|c| c.x).min().unwrap() - 3;
    let max_x = robot.cells().iter().map(|c| c.x).max().unwrap() + 3;
    let max_y = robot.cells().iter().map(|c| c.y).max().unwrap() + 3;
    for x in min_x..=max_x {
        for y in -3..=max_y {
            let c = (x, y);
            prop_assert_eq!(robot.is_obstacle(cell(c)), model.obstacle(c), "{:?}", c);
            prop_assert_eq!(robot.is_blocked(cell(c)), model.solid(c), "{:?}", c);
            prop_assert_eq!(robot.is_occupied(cell(c)), model.occ(c), "{:?}", c);
        }
    }
    for i in 0..robot.len() {
        same_module(robot, model, i)?;
    }
    Ok(())
}

/// Random tries in lockstep with the reference: half pick an executable
/// move of the module, so that moves happen. Before every try the module's
/// executable moves agree; after every executed move the whole robot is
/// valid and agrees (`valid_and_same_moves`); a failed try changes nothing.
fn drive(
    robot: &mut Robot,
    model: &mut Model,
    tries: &[(usize, bool, usize)],
) -> Result<usize, TestCaseError> {
    let mut moved_count = 0;
    for &(m, pick_executable, k) in tries {
        let i = m % robot.len();
        let exec = robot.executable(i);
        let before = robot.cells().to_vec();
        let obstacles = robot.obstacles().to_vec();
        let why = || draw(&before, &obstacles, i);
        prop_assert_eq!(exec, model.executable(i), "executable\n{}", why());
        let a = match exec.iter().nth(k % exec.len().max(1)) {
            Some(a) if pick_executable => a,
            _ => Action::ALL[k % 9],
        };
        let moved = robot.try_move(i, a);
        prop_assert_eq!(moved.is_some(), exec.contains(a), "{}\n{}", a, why());
        prop_assert_eq!(moved.map(xy), model.try_move(i, a), "{}\n{}", a, why());
        match moved {
            None => prop_assert_eq!(robot.cells(), &before[..]),
            Some(t) => {
                moved_count += 1;
                prop_assert_eq!(robot.cell(i), t);
                let others = (0..before.len()).filter(|&j| j != i);
                prop_assert!(others.clone().all(|j| robot.cell(j) == before[j]));
                valid_and_same_moves(robot, model)?;
                same_module(robot, model, i)?;
            }
        }
    }
    same_world(robot, model)?;
    Ok(moved_count)
}

fn arb_tries(max: usize) -> impl Strategy<Value = Vec<(usize, bool, usize)>> {
    vec((any::<usize>(), any::<bool>(), 0usize..72), 1..max)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn every_module_agrees_with_the_reference_among_obstacles(world in arb_world(20, 6, true)) {
        let robot = world.robot();
        same_world(&robot, &world.model())?;
    }

    /// Random action sequences among obstacles: after every executed move
    /// no module is on an obstacle, the robot is 4-connected and grounded,
    /// and every module's executable moves (one by one and all at once) are
    /// the reference's; every try executes exactly when the reference does.
    #[test]
    fn random_moves_among_obstacles_agree_with_the_reference(
        world in arb_world(16, 6, true),
        tries in arb_tries(60),
    ) {
        let mut robot = world.robot();
        let mut model = world.model();
        drive(&mut robot, &mut model, &tries)?;
    }

    /// A clone shares the obstacles but moves on its own.
    #[test]
    fn clones_move_independently_among_obstacles(
        world in arb_world(12, 6, true),
        tries in arb_tries(30),
    ) {
        let robot = world.robot();
        let mut a = robot.clone();
        let mut model = world.model();
        drive(&mut a, &mut model, &tries)?;
        same_world(&robot, &world.model())?;
    }

    /// Pre-screening sees no obstacles, so it may offer a move that an
    /// obstacle blocks, but it never hides an executable move (unless rules
    /// 1–3 confine the module to NOP), and what it offers fails only for
    /// what the module cannot see: a blocked target or swept cell, or the
    /// last grounded module leaving for a cell that is not grounded.
    #[test]
    fn prescreening_among_obstacles(world in arb_world(20, 6, true)) {
        let robot = world.robot();
        let model = world.model();
        let grounded = model.grounded_count();
        for i in 0..robot.len() {
            let why = || draw(robot.cells(), robot.obstacles(), i);
            let obs = robot.observe(i);
            let allowed = obs.prescreened();
            let exec = robot.executable(i);
            if reference::confined(obs.bits()) {
                continue;
            }
            prop_assert!(!model.is_cut(i), "unconfined cut module\n{}", why());
            for a in exec.iter() {
                prop_assert!(allowed.contains(a), "{} not pre-screened\n{}", a, why());
            }
            let p = model.cells()[i];
            for a in allowed.iter().filter(|&a| a != Action::Nop && !exec.contains(a)) {
                let k = a as usize;
                let t = add(p, POSITION[k - 1]);
                let last_leaves =
                    grounded == 1 && model.grounded_at(p) && !model.grounded_at(t);
                prop_assert!(
                    !model.move_rule(i, k) || last_leaves,
                    "{} fails for no unseen reason\n{}", a, why()
                );
                if !model.move_rule(i, k) {
                    // Only ground or obstacles can be in the way.
                    let (dx, dy) = POSITION[k - 1];
                    let swept = [(p.0 + dx, p.1), (p.0, p.1 + dy)];
                    prop_assert!(
                        model.solid(t) || swept.iter().any(|&c| model.solid(c)),
                        "{} fails with nothing solid in the way\n{}", a, why()
                    );
                }
            }
        }
    }
}

// ---- Episodes among obstacles. ----

/// Picks a random action, half the time an executable one, and records what
/// the module saw: `(module, cell, observation, blocked, action)`.
#[derive(Default)]
struct Picker {
    seen: Vec<(usize, Cell, u8, u8, Action)>,
}

impl Controller for Picker {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let exec: Vec<Action> = turn.robot().executable(turn.module).iter().collect();
        let action = if !exec.is_empty() && rng.random() {
            exec[rng.random_range(0..exec.len())]
        } else {
            Action::ALL[rng.random_range(0..9)]
        };
        self.seen.push((
            turn.module,
            turn.cell(),
            turn.observation().bits(),
            turn.blocked(),
            action,
        ));
        action
    }
}

/// The turns an episode reports: `(module, action, from, to)`.
#[derive(Default)]
struct Turns(Vec<(usize, Action, Cell, Cell)>);

impl Observer for Turns {
    fn turn(&mut self, _t: usize, module: usize, action: Action, from: Cell, to: Cell) {
        self.0.push((module, action, from, to));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// `Episode::run` among obstacles, replayed turn by turn in the
    /// reference: each module saw its true observation and blocked cells,
    /// and each action executed exactly when the reference executes it.
    #[test]
    fn episodes_among_obstacles_replay_in_the_reference(
        world in arb_world(12, 6, true),
        order in 0usize..3,
        seed in any::<u64>(),
    ) {
        let mut robot = world.robot();
        let (mut picker, mut turns) = (Picker::default(), Turns::default());
        let mut rng = SimRng::seed_from_u64(seed);
        let episode = Episode { steps: 8, order: TurnOrder::ALL[order] };
        let result = episode.run(&mut robot, &mut picker, &mut rng, &mut turns);
        prop_assert_eq!(picker.seen.len(), turns.0.len());
        let mut model = world.model();
        for (&(module, here, observation, blocked, action), &(m, a, from, to)) in
            picker.seen.iter().zip(&turns.0)
        {
            let before = model.as_cells();
            let why = || draw(&before, &world.obstacles, module);
            prop_assert_eq!((module, action, here), (m, a, from));
            prop_assert_eq!(xy(here), model.cells()[module]);
            prop_assert_eq!(observation, model.observe(module), "\n{}", why());
            prop_assert_eq!(blocked, model.solid_ring(module), "\n{}", why());
            let want = model.try_move(module, action).map(cell);
            prop_assert_eq!((to != from).then_some(to), want, "{}\n{}", action, why());
        }
        same_world(&robot, &model)?;
        let moved: Vec<i32> = robot.cells().iter().zip(&world.cells).map(|(c, s)| c.x - s.x).collect();
        prop_assert_eq!(result.displacement, moved);
    }
}

// ---- No obstacles, or none within reach: flat ground. ----

/// Everything observable about the two robots is the same.
fn same_robots(a: &Robot, b: &Robot) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.cells(), b.cells());
    prop_assert_eq!(a.is_valid(), b.is_valid());
    prop_assert_eq!(a.executable_all(), b.executable_all());
    for i in 0..a.len() {
        prop_assert_eq!(a.executable(i), b.executable(i));
        prop_assert_eq!(a.neighbourhood(i), b.neighbourhood(i));
        prop_assert_eq!(a.blocked_around(i), b.blocked_around(i));
        prop_assert_eq!(a.is_grounded(i), b.is_grounded(i));
        prop_assert_eq!(a.observe(i), b.observe(i));
        prop_assert_eq!(a.observe_extended(i), b.observe_extended(i));
        for s in [Support::OneHop, Support::MultiHop] {
            prop_assert_eq!(a.support_bit(i, s), b.support_bit(i, s));
        }
    }
    Ok(())
}

/// Drives several robots with the same tries and checks that they stay the
/// same as the first, and that the first agrees with the reference.
fn lockstep(
    robots: &mut [Robot],
    model: &mut Model,
    tries: &[(usize, bool, usize)],
) -> Result<(), TestCaseError> {
    for &(m, pick_executable, k) in tries {
        let i = m % robots[0].len();
        let exec = robots[0].executable(i);
        let a = match exec.iter().nth(k % exec.len().max(1)) {
            Some(a) if pick_executable => a,
            _ => Action::ALL[k % 9],
        };
        let first = robots[0].try_move(i, a);
        prop_assert_eq!(first.map(xy), model.try_move(i, a));
        for r in robots[1..].iter_mut() {
            prop_assert_eq!(r.try_move(i, a), first, "{} {}", i, a);
        }
        for r in &robots[1..] {
            same_robots(&robots[0], r)?;
        }
    }
    same_world(&robots[0], model)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// `with_obstacles` with no obstacles is `Robot::new`, and so is
    /// `among(vec![])` of a robot among obstacles when it stands on `y = 0`:
    /// the same moves, observations and grounding, try after try.
    #[test]
    fn no_obstacles_is_robot_new(
        flat in arb_world(16, 0, false),
        world in arb_world(16, 6, true),
        tries in arb_tries(40),
    ) {
        let new = Robot::new(flat.cells.clone()).unwrap();
        let empty = Robot::with_obstacles(flat.cells.clone(), Vec::new()).unwrap();
        prop_assert!(empty.obstacles().is_empty());
        for i in 0..new.len() {
            prop_assert_eq!(new.is_grounded(i), new.cell(i).y == 0);
            prop_assert_eq!(new.blocked_around(i).0 & 0b1100_0111, 0, "only SE, S, SW can be ground");
        }
        let among = world.robot().among(Vec::new());
        let on_ground = world.cells.iter().any(|c| c.y == 0);
        match among {
            Err(e) => prop_assert!(!on_ground && e == InvalidRobot::Floating, "{}", e),
            Ok(among) => {
                prop_assert!(on_ground);
                let mut robots = [Robot::new(world.cells.clone()).unwrap(), among];
                lockstep(&mut robots, &mut Model::new(world.model().cells().to_vec()), &tries)?;
            }
        }
        let mut model = Model::of(&new);
        lockstep(&mut [new, empty], &mut model, &tries)?;
    }

    /// Obstacles out of reach change nothing: the simulator's path for worlds
    /// with obstacles agrees with its flat-ground tables.
    #[test]
    fn obstacles_out_of_reach_change_nothing(
        flat in arb_world(16, 0, false),
        far in vec((-5i32..=5, 0i32..=8), 1..4),
        tries in arb_tries(40),
    ) {
        let obstacles: Vec<Cell> = far.iter().map(|&(x, y)| Cell::new(10_000 + x, y)).collect();
        let mut robots = [
            Robot::new(flat.cells.clone()).unwrap(),
            Robot::with_obstacles(flat.cells.clone(), obstacles.clone()).unwrap(),
        ];
        let mut model = Model::of(&robots[0]);
        lockstep(&mut robots, &mut model, &tries)?;
        let flat_again = robots[1].among(Vec::new()).unwrap();
        prop_assert_eq!(flat_again.cells(), robots[0].cells());
    }

    /// `with_obstacles` accepts exactly the worlds the reference calls valid,
    /// and names a culprit otherwise.
    #[test]
    fn with_obstacles_accepts_exactly_the_valid_worlds(
        world in arb_world(10, 0, false),
        lift in 0i32..=2,
        extra in vec((-3i32..=8, -1i32..=6), 0..8),
        on_modules in vec(any::<u32>(), 0..2),
    ) {
        let cells: Vec<Cell> = world.cells.iter().map(|c| Cell::new(c.x, c.y + lift)).collect();
        let mut obstacles: Vec<Cell> = extra.iter().map(|&(x, y)| Cell::new(x, y)).collect();
        obstacles.extend(on_modules.iter().map(|&k| cells[k as usize % cells.len()]));
        let model = Model::with_obstacles(
            cells.iter().map(|&c| xy(c)).collect(),
            obstacles.iter().map(|&c| xy(c)).collect(),
        );
        let got = Robot::with_obstacles(cells.clone(), obstacles.clone());
        let why = || draw(&cells, &obstacles, 0);
        prop_assert_eq!(got.is_ok(), model.is_valid(), "{:?}\n{}", got.as_ref().err(), why());
        match got {
            Ok(robot) => same_world(&robot, &model)?,
            Err(InvalidRobot::ObstacleBelowGround(c)) => {
                prop_assert!(c.y < 0 && obstacles.contains(&c), "{}", c);
            }
            Err(InvalidRobot::OnObstacle(c)) => {
                prop_assert!(obstacles.iter().all(|o| o.y >= 0));
                prop_assert!(cells.contains(&c) && obstacles.contains(&c), "{}", c);
            }
            Err(InvalidRobot::Ungrounded) => {
                prop_assert!(!obstacles.is_empty());
                prop_assert!(obstacles.iter().all(|o| o.y >= 0));
                prop_assert!(cells.iter().all(|c| !obstacles.contains(c)));
                prop_assert_eq!(model.grounded_count(), 0);
            }
            Err(InvalidRobot::Floating) => {
                prop_assert!(obstacles.is_empty() && cells.iter().all(|c| c.y > 0));
            }
            Err(e) => prop_assert!(false, "unexpected {}\n{}", e, why()),
        }
    }
}

// ---- Long walks among obstacles, far enough to rebuild the grid. ----

/// A strip of floating obstacle cells from `x = -span` to `span` (sparing
/// the start robot's columns), one in four columns, at `low..=low + 4`:
/// they get in the way of modules rolling over the top.
fn strip(rng: &mut SimRng, span: i32, low: i32) -> Vec<Cell> {
    let mut out = Vec::new();
    for x in -span..=span {
        if !(-1..=4).contains(&x) && rng.random_range(0..4) == 0 {
            out.push(Cell::new(x, rng.random_range(low..=low + 4)));
        }
    }
    out
}

/// Drives a robot among obstacles with random tries in lockstep with the
/// reference, `bias` of the time (out of 256) taking a move towards `dir`
/// when some module has one. Checks the moved module every try and the
/// whole world every 25 tries; returns how far the front got in `dir`, and
/// in how many tries the obstacles made a difference (the move would have
/// executed on flat ground and did not, or the other way round).
fn walk(
    robot: Robot,
    dir: i32,
    tries: &[(usize, u8, usize)],
    bias: u8,
) -> Result<(i32, usize), TestCaseError> {
    let mut model = Model::of(&robot);
    let mut robot = robot;
    let front = |r: &Robot| r.cells().iter().map(|c| c.x * dir).max().unwrap();
    let start = front(&robot);
    let mut furthest = 0;
    let mut obstructed = 0;
    for (step, &(m, kind, k)) in tries.iter().enumerate() {
        let (i, a) = agree::pick(&robot, m, k, kind < bias, dir);
        let before = robot.cells().to_vec();
        let obstacles = robot.obstacles().to_vec();
        let why = || draw(&before, &obstacles, i);
        prop_assert_eq!(
            robot.executable(i),
            model.executable(i),
            "step {}\n{}",
            step,
            why()
        );
        if a != Action::Nop {
            let flat = Model::new(model.cells().to_vec());
            obstructed += (flat.legal(i, a as usize) != model.legal(i, a as usize)) as usize;
        }
        let moved = robot.try_move(i, a);
        prop_assert_eq!(
            moved.map(xy),
            model.try_move(i, a),
            "step {} {}\n{}",
            step,
            a,
            why()
        );
        prop_assert_eq!(robot.cells(), &model.as_cells()[..]);
        prop_assert!(!robot.outgrown());
        same_module(&robot, &model, i)?;
        if step % 25 == 0 {
            valid_and_same_moves(&robot, &model)?;
        }
        furthest = furthest.max(front(&robot) - start);
    }
    same_world(&robot, &model)?;
    Ok((furthest, obstructed))
}

/// Small robots walking East and West through a strip of obstacles: the
/// simulator rebuilds its grid as they go (past 20 cells or so), and must
/// carry the obstacles into every new grid. Strips starting one row above
/// the start block let the robots travel far; strips starting at its top
/// row get in their way more often.
#[test]
fn long_walks_among_obstacles_agree_with_the_reference() {
    let mut rng = SimRng::seed_from_u64(2026);
    let (mut far, mut obstructed) = (0, 0);
    for n in [2usize, 3, 4] {
        for dir in [1, -1] {
            for low in [1, 1, 0] {
                let obstacles = strip(&mut rng, 300, n.isqrt() as i32 + low);
                let tries: Vec<(usize, u8, usize)> = (0..800)
                    .map(|_| {
                        (
                            rng.random_range(0..n),
                            rng.random(),
                            rng.random_range(0..64),
                        )
                    })
                    .collect();
                let robot = Robot::block(n).unwrap().among(obstacles).unwrap();
                let (furthest, o) = walk(robot, dir, &tries, 230).unwrap();
                far += (furthest > 40) as usize;
                obstructed += o;
            }
        }
    }
    assert!(far >= 10, "only {far} of 18 walks got past 40 cells");
    assert!(
        obstructed >= 100,
        "obstacles mattered in only {obstructed} tries"
    );
}

// ---- The generator reaches the cases that matter. ----

/// Over many random worlds: robots with no module on `y = 0`; modules on an
/// obstacle with a move; moves blocked only by an obstacle (as target or
/// swept cell); moves that obstacles would allow if they were modules (no
/// substrate); a last grounded module whose only failing condition is the
/// grounding; cut modules with a geometric move; obstacles directly below
/// a module that is not at y = 0 (under an overhang).
#[test]
fn generator_reaches_the_corner_cases() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = arb_world(20, 6, true);
    let mut seen = [0usize; 7];
    for _ in 0..400 {
        let world = strategy.new_tree(&mut runner).unwrap().current();
        let m = world.model();
        let flat = Model::new(m.cells().to_vec());
        let mut substrate = m.cells().to_vec();
        substrate.extend(m.obstacles());
        let substrate = Model::new(substrate);
        seen[0] += m.cells().iter().all(|c| c.1 > 0) as usize;
        let grounded = m.grounded_count();
        for i in 0..m.cells().len() {
            let p = m.cells()[i];
            let on_obstacle = p.1 > 0 && m.grounded_at(p);
            seen[1] += (on_obstacle && !m.executable(i).is_empty()) as usize;
            for k in 1..=8 {
                let t = add(p, POSITION[k - 1]);
                let rule = m.move_rule(i, k);
                seen[2] += (flat.move_rule(i, k) && !rule) as usize;
                seen[3] += (substrate.move_rule(i, k) && !rule && !m.blocked(t)) as usize;
                seen[4] += (rule
                    && !m.is_cut(i)
                    && grounded == 1
                    && m.grounded_at(p)
                    && !m.grounded_at(t)) as usize;
                seen[5] += (rule && m.is_cut(i)) as usize;
            }
            seen[6] += (p.1 > 0 && m.obstacle((p.0, p.1 - 1))) as usize;
        }
    }
    assert!(seen.iter().all(|&s| s >= 50), "{seen:?}");
}
