//! Hand-worked cases for every move rule (SPEC 3), the observations (SPEC 4)
//! and pre-screening (SPEC 5), through the public `Robot` API, and for
//! obstacles (`docs/worlds.md`). Every case is also checked against the
//! reference model, which keeps the model honest.

mod reference;

use reference::Model;
use srmr_lattice::{
    Action, ActionSet, Cell, InvalidRobot, Neighbourhood, Observation, Robot, Support, Turn,
};
use Action::*;

/// A robot drawn as text, top row first, the last line is `y = 0`, column 0
/// is `x = 0`: `o` is module 0 (the one under test), `#` the others, `X`
/// obstacles. Without obstacles, the robot is made by `Robot::new`.
fn robot(art: &str) -> Robot {
    let (cells, obstacles) = world(art);
    if obstacles.is_empty() {
        Robot::new(cells).expect("test robots are valid")
    } else {
        Robot::with_obstacles(cells, obstacles).expect("test worlds are valid")
    }
}

/// The module cells (the `o` first) and obstacle cells of a drawing.
fn world(art: &str) -> (Vec<Cell>, Vec<Cell>) {
    let rows: Vec<&str> = art.lines().filter(|l| !l.trim().is_empty()).collect();
    let mut mover = Vec::new();
    let mut others = Vec::new();
    let mut obstacles = Vec::new();
    for (r, line) in rows.iter().enumerate() {
        let y = (rows.len() - 1 - r) as i32;
        for (x, ch) in line.trim().chars().enumerate() {
            let c = Cell::new(x as i32, y);
            match ch {
                'o' => mover.push(c),
                '#' => others.push(c),
                'X' => obstacles.push(c),
                '.' => {}
                _ => panic!("bad character {ch:?} in {art}"),
            }
        }
    }
    assert_eq!(mover.len(), 1, "draw exactly one `o`");
    mover.extend(others);
    (mover, obstacles)
}

/// The module at `(x, y)`.
fn at(r: &Robot, x: i32, y: i32) -> usize {
    r.cells()
        .iter()
        .position(|&c| c == Cell::new(x, y))
        .unwrap()
}

/// Module 0's executable moves, checked against the reference model.
fn executable(r: &Robot) -> Vec<&'static str> {
    executable_of(r, 0)
}

/// A module's executable moves, checked against the reference model.
fn executable_of(r: &Robot, i: usize) -> Vec<&'static str> {
    let fast = r.executable(i);
    assert_eq!(fast, Model::of(r).executable(i), "reference disagrees");
    assert_eq!(fast, r.executable_all()[i], "executable_all disagrees");
    fast.names()
}

/// Module 0 tries `a` and ends at `to`.
fn moves_to(r: &mut Robot, a: Action, to: (i32, i32)) {
    assert_eq!(
        r.try_move(0, a),
        Some(Cell::new(to.0, to.1)),
        "{a} should execute"
    );
    assert_eq!(r.cell(0), Cell::new(to.0, to.1));
    assert!(r.is_valid());
}

/// Module 0 tries `a`, fails, and nothing changes.
fn refused(r: &mut Robot, a: Action) {
    let before = r.cells().to_vec();
    assert_eq!(r.try_move(0, a), None, "{a} should fail");
    assert_eq!(r.cells(), &before[..]);
}

fn obs(positions: &[Action]) -> Observation {
    Observation::from_bits(positions.iter().fold(0, |m, &a| m | 1 << (a as u8 - 1)))
}

fn set(actions: &[Action]) -> ActionSet {
    actions.iter().copied().collect()
}

// ---- Slides: along the face of p+e onto the face of p+e+d. ----

#[test]
fn slide_east_along_the_row_below() {
    let mut r = robot("o.\n##");
    assert_eq!(executable(&r), ["E", "SW"]);
    moves_to(&mut r, E, (1, 1));
}

#[test]
fn slide_west_along_the_row_below() {
    let mut r = robot(".o\n##");
    assert_eq!(executable(&r), ["SE", "W"]);
    moves_to(&mut r, W, (0, 1));
}

#[test]
fn slide_north_along_a_column() {
    let mut r = robot(".#\no#");
    assert_eq!(executable(&r), ["N"]);
    moves_to(&mut r, N, (0, 1));
}

#[test]
fn slide_south_along_a_column() {
    let mut r = robot("o#\n.#");
    assert_eq!(executable(&r), ["NE", "S"]);
    moves_to(&mut r, S, (0, 0));
}

// ---- Convex transitions: pivot on one face cell, sweep the other. ----

#[test]
fn convex_north_east_around_an_east_neighbour() {
    let mut r = robot("o#");
    assert_eq!(executable(&r), ["NE"]);
    moves_to(&mut r, NE, (1, 1));
}

#[test]
fn convex_north_west_around_a_west_neighbour() {
    let mut r = robot("#o");
    assert_eq!(executable(&r), ["NW"]);
    moves_to(&mut r, NW, (0, 1));
}

#[test]
fn convex_south_east_and_south_west_off_a_top() {
    let mut r = robot("o\n#");
    assert_eq!(executable(&r), ["SE", "SW"]);
    moves_to(&mut r, SE, (1, 0));
    let mut r = robot("o\n#");
    moves_to(&mut r, SW, (-1, 0));
}

#[test]
fn convex_around_a_north_pivot() {
    // The other branch of the rule: pivot N, sweep E.
    let mut r = robot("##\n#o");
    assert_eq!(executable(&r), ["NE"]);
    moves_to(&mut r, NE, (2, 1));
}

// ---- Refused moves. ----

#[test]
fn never_into_the_ground() {
    let mut r = robot("o#");
    for a in [SE, S, SW] {
        refused(&mut r, a);
    }
}

#[test]
fn the_ground_is_no_substrate() {
    // Sliding East along the ground row needs a module at S and SE.
    let mut r = robot("#o");
    refused(&mut r, E);
}

#[test]
fn never_into_an_occupied_cell() {
    // Slide E would be fine but for the module already there.
    let mut r = robot("o#\n##");
    assert_eq!(executable(&r), ["NE", "SW"]);
    refused(&mut r, E);
    // Convex NE onto an occupied corner.
    let mut r = robot(".#\no#");
    refused(&mut r, NE);
}

#[test]
fn convex_refused_when_the_swept_cell_is_occupied() {
    // NE is free and the mover is no cut, but both N and E are modules: there
    // is no free face cell to sweep through.
    let mut r = robot("##.\n#o#\n###");
    let m = Model::of(&r);
    assert!(!m.is_cut(0) && !m.occ((2, 2)));
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, NE);
}

#[test]
fn slide_refused_without_the_pivot_pair() {
    // S is there but SE is not: no slide E or W, only the convex moves.
    let mut r = robot("o\n#");
    refused(&mut r, E);
    refused(&mut r, W);
    // E is there but NE is not: no slide N.
    let mut r = robot("o#");
    refused(&mut r, N);
}

#[test]
fn cut_module_may_not_move() {
    // NE and NW pass the convex rule, but the two ends would fall apart.
    let mut r = robot("#o#");
    let m = Model::of(&r);
    assert!(m.move_rule(0, NE as usize) && m.move_rule(0, NW as usize) && m.is_cut(0));
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, NE);
    refused(&mut r, NW);
}

#[test]
fn connectivity_is_global_not_local() {
    // Locally W and E are linked only through the mover; globally the loop
    // around the hole links them, so the slide N into the hole is fine.
    let mut r = robot("###\n#.#\n#o#");
    assert_eq!(executable(&r), ["N"]);
    moves_to(&mut r, N, (1, 1));
    // Open the loop at the top and the same slide cuts the robot in two.
    let mut r = robot("#.#\n#.#\n#o#");
    assert!(Model::of(&r).move_rule(0, N as usize));
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, N);
}

#[test]
fn last_module_on_the_ground_stays_there() {
    // Bottom of a column of two: NE and NW pass the convex rule, the mover is
    // no cut, but afterwards nothing would stand on y = 0.
    let mut r = robot("#\no");
    let m = Model::of(&r);
    assert!(m.move_rule(0, NE as usize) && !m.is_cut(0));
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, NE);
    refused(&mut r, NW);
    // Under an overhang it may still slide E along the ground row...
    let mut r = robot("##\no.");
    assert_eq!(executable(&r), ["E"]);
    refused(&mut r, NW);
    moves_to(&mut r, E, (1, 0));
    // ...and with another module on the ground, NW is fine.
    let mut r = robot("##\no#");
    assert_eq!(executable(&r), ["NW"]);
    moves_to(&mut r, NW, (-1, 1));
}

#[test]
fn nop_does_nothing() {
    let mut r = robot("o.\n##");
    refused(&mut r, Nop);
    assert!(!r.executable(0).contains(Nop));
}

#[test]
fn every_failed_action_leaves_the_robot_unchanged() {
    for art in [
        "o.\n##",
        "#o#",
        "#\no",
        "##.\n#o#\n###",
        "#.#\n#.#\n#o#",
        ".#\n.o#\n.#",
    ] {
        let r = robot(art);
        for i in 0..r.len() {
            for a in Action::ALL {
                if r.executable(i).contains(a) {
                    continue;
                }
                let mut tried = r.clone();
                assert_eq!(tried.try_move(i, a), None, "{art}: module {i} {a}");
                assert_eq!(tried.cells(), r.cells(), "{art}: module {i} {a}");
                for j in 0..r.len() {
                    assert_eq!(tried.observe(j), r.observe(j));
                    assert_eq!(tried.executable(j), r.executable(j));
                }
            }
        }
    }
}

// ---- The paper's figure 4. ----

#[test]
fn figure_4abc_prescreen_to_nop() {
    // (a) three face neighbours, (b) two opposite ones, (c) two adjacent ones
    // with nothing in the corner between them.
    for art in [".#.\n.o#\n.#.", "#\no\n#", "#.\no#"] {
        let r = robot(art);
        assert_eq!(r.observe(0).prescreened(), ActionSet::NOP, "{art}");
        assert!(reference::confined(Model::of(&r).observe(0)), "{art}");
    }
    assert_eq!(obs(&[N, E, S]).prescreened(), ActionSet::NOP);
    assert_eq!(obs(&[E, W]).prescreened(), ActionSet::NOP);
    assert_eq!(obs(&[S, W]).prescreened(), ActionSet::NOP);
    // Filling the corner frees (c): pivot on S to SE or on W to NW.
    assert_eq!(obs(&[S, W, SW]).prescreened(), set(&[Nop, SE, NW]));
}

#[test]
fn figure_4d() {
    // Modules at S, SW, E and SE of the mover.
    let r = robot(".o#\n###");
    assert_eq!(r.observe(0), obs(&[S, SW, E, SE]));
    assert_eq!(executable(&r), ["NE", "W"]);
    assert_eq!(r.observe(0).prescreened().names(), ["NOP", "NE", "W"]);
}

#[test]
fn prescreened_move_can_fail_at_the_ground() {
    // The module cannot see the ground: SE looks fine from here.
    let r = robot("##\no#");
    assert_eq!(r.observe(0).prescreened(), set(&[Nop, SE, NW]));
    assert_eq!(executable(&r), ["NW"]);
}

// ---- Observations. ----

#[test]
fn corner_without_a_face_neighbour_reads_empty() {
    // The mover at (2, 1) has a true module at NW (1, 2), but N and W are empty.
    let r = robot("##..\n#.o.\n###.");
    let m = Model::of(&r);
    assert_eq!(r.neighbourhood(0).0, m.ring(0));
    let truth = [S, SW, NW];
    assert!(truth.iter().all(|&a| r.neighbourhood(0).is_occupied(a)));
    assert_eq!(r.observe(0), obs(&[S, SW]));
    assert_eq!(r.observe(0).bits(), m.observe(0));
    // A corner next to an occupied face is reported.
    assert!(r.observe(0).neighbourhood().is_occupied(SW));
}

#[test]
fn ground_reads_as_empty() {
    let r = robot("o#");
    assert_eq!(r.observe(0), obs(&[E]));
    assert_eq!(r.observe_extended(0).bits(), 1 << 2);
    // Two steps South of a module on y = 1 is ground: bit 2S stays clear.
    let r = robot("o\n#");
    assert_eq!(r.observe_extended(0).bits(), 1 << 4);
}

#[test]
fn extended_bits_2n_2e_2s_2w() {
    // A plus sign of arms two long around the mover at (2, 2).
    let r = robot("..#..\n..#..\n##o##\n..#..\n..#..");
    assert_eq!(r.observe_extended(0).bits(), 0b1111_0101_0101);
    // Only 2E: bit 9.
    let r = robot("o##");
    assert_eq!(r.observe_extended(0).bits(), 1 << 9 | 1 << 2);
    // Order of the far bits: N, E, S, W at 8, 9, 10, 11.
    let r = robot("#\n#\no##");
    assert_eq!(r.observe_extended(0).bits(), 1 << 8 | 1 << 9 | 1 | 1 << 2);
    let r = robot("##o\n#..\n#..");
    assert_eq!(r.observe_extended(0).bits(), 1 << 11 | 1 << 6);
    let r = robot("o#\n##\n#.");
    assert_eq!(
        r.observe_extended(0).bits(),
        1 << 10 | 1 << 4 | 1 << 3 | 1 << 2
    );
}

#[test]
fn far_cell_without_a_face_neighbour_reads_empty() {
    // A module at 2N, but nothing at N to report it.
    let r = robot("##\n.#\no#");
    assert!(r.is_occupied(Cell::new(0, 2)));
    assert_eq!(r.observe_extended(0).bits(), 1 << 2 | 1 << 1);
    assert_eq!(
        r.observe_extended(0).bits(),
        Model::of(&r).observe_extended(0)
    );
}

#[test]
fn support_bits_one_hop_and_multi_hop() {
    // Column x = 0 hangs from column x = 1: (0,1)-(0,3), with (0,0) empty.
    let r = robot("o#\n##\n##\n.#");
    let m = Model::of(&r);
    let at = |x, y| at(&r, x, y);
    let bits = |i| {
        (
            r.support_bit(i, Support::OneHop),
            r.support_bit(i, Support::MultiHop),
        )
    };
    // The top one: its South neighbour stands on a module, but the column
    // never reaches the ground. Here the protocols differ.
    assert_eq!(bits(at(0, 3)), (false, true));
    // The middle one: its South neighbour hangs in the air.
    assert_eq!(bits(at(0, 2)), (true, true));
    // The bottom of the hanging column has no South neighbour.
    assert_eq!(bits(at(0, 1)), (false, false));
    // A column standing on the ground is supported all the way.
    for y in 0..4 {
        assert_eq!(bits(at(1, y)), (false, false));
    }
    for i in 0..r.len() {
        assert_eq!(bits(i), (m.support_one_hop(i), m.support_multi_hop(i)));
    }
}

#[test]
fn reference_directions_match_the_action_table() {
    // SPEC 2: the reference's own position table is the SPEC's.
    for (k, d) in reference::POSITION.iter().enumerate() {
        assert_eq!(Action::MOVES[k].offset(), *d);
        assert_eq!(Action::MOVES[k].index(), k + 1);
    }
}

// ---- Obstacles (docs/worlds.md): they block like the ground, are no
// substrate, take no part in connectivity, and a module on one is grounded. ----

#[test]
fn no_slide_along_an_obstacle_face() {
    // With a module at SE the mover slides East; with an obstacle there it
    // only pivots on its South neighbour to the West.
    assert_eq!(executable(&robot("o.\n##")), ["E", "SW"]);
    let mut r = robot("o.\n#X");
    assert_eq!(executable(&r), ["SW"]);
    refused(&mut r, E);
    // Up a wall of obstacles: no slide North along it, only the pivot on
    // the West neighbour.
    let mut r = robot("..X\n#oX");
    assert_eq!(executable(&r), ["NW"]);
    refused(&mut r, N);
    moves_to(&mut r, NW, (0, 1));
}

#[test]
fn no_pivot_around_an_obstacle() {
    // Alone next to an obstacle, or alone on top of one, a module has
    // nothing to pivot around.
    assert_eq!(executable(&robot("o#")), ["NE"]);
    let mut r = robot("oX");
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, NE);
    assert_eq!(executable(&robot("o\n#")), ["SE", "SW"]);
    let mut r = robot("o\nX");
    assert!(r.is_grounded(0));
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, SE);
    refused(&mut r, SW);
}

#[test]
fn convex_refused_when_it_would_sweep_an_obstacle() {
    // Pivot on E to NE sweeps N, where the obstacle is.
    let mut r = robot("X.\no#");
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, NE);
    // Pivot on S to SE sweeps E, where the obstacle is; SW sweeps a free W.
    let mut r = robot("oX\n#.");
    assert_eq!(executable(&r), ["SW"]);
    refused(&mut r, SE);
    moves_to(&mut r, SW, (-1, 0));
}

#[test]
fn never_onto_an_obstacle() {
    // Slide E along the row below onto an obstacle, or pivot onto one.
    let mut r = robot("oX\n##");
    refused(&mut r, E);
    let mut r = robot(".X\no#");
    refused(&mut r, NE);
    assert_eq!(executable(&r), Vec::<&str>::new());
}

#[test]
fn last_module_on_an_obstacle_cannot_step_off_into_the_air() {
    // The mover stands on an obstacle; its neighbour hangs over empty air.
    // NE passes the convex rule and cuts nothing, but afterwards nothing
    // would be grounded.
    let mut r = robot("o#\nX.");
    let m = Model::of(&r);
    assert!(r.is_grounded(0) && !r.is_grounded(1));
    assert!(m.move_rule(0, NE as usize) && !m.is_cut(0));
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, NE);
    // The hanging neighbour may move: the mover keeps the robot grounded.
    assert_eq!(executable_of(&r, 1), ["NW"]);
    // With the neighbour grounded too, NE is fine.
    let mut r = robot("o#\nXX");
    assert!(r.is_grounded(1));
    assert_eq!(executable(&r), ["NE"]);
    moves_to(&mut r, NE, (1, 2));
    // The last grounded module may go from one obstacle top to another,
    // but not up into the air.
    let mut r = robot("##\no.\nXX");
    assert_eq!(executable(&r), ["E"]);
    refused(&mut r, NW);
    moves_to(&mut r, E, (1, 1));
    assert!(r.is_grounded(0));
}

#[test]
fn standing_on_an_obstacle_lets_others_leave_the_ground() {
    // On flat ground the mover is the last module on y = 0: it may slide
    // West along the ground row but not climb NE.
    let mut r = robot("##\n.o");
    assert_eq!(executable(&r), ["W"]);
    refused(&mut r, NE);
    // With the module above the obstacle grounded, it may climb.
    let mut r = robot("##\nXo");
    assert!(r.is_grounded(at(&r, 0, 1)));
    assert_eq!(executable(&r), ["NE"]);
    moves_to(&mut r, NE, (2, 1));
    assert!(r.cells().iter().all(|c| c.y > 0));
    assert_eq!((0..3).filter(|&i| r.is_grounded(i)).count(), 1);
}

#[test]
fn obstacles_do_not_hold_the_robot_together() {
    // Two halves joined only through an obstacle are two robots.
    let (cells, obstacles) = world("oX#");
    assert!(matches!(
        Robot::with_obstacles(cells, obstacles),
        Err(InvalidRobot::Disconnected(..))
    ));
    // The top middle module links the halves; NE and NW pass the convex
    // rule but would leave them linked only through the obstacle.
    let mut r = robot("#o#\n#X#");
    let m = Model::of(&r);
    assert!(m.move_rule(0, NE as usize) && m.move_rule(0, NW as usize) && m.is_cut(0));
    assert_eq!(executable(&r), Vec::<&str>::new());
    refused(&mut r, NE);
    refused(&mut r, NW);
}

#[test]
fn blocked_around_reads_ground_and_obstacles_observations_do_not() {
    let r = robot("X..\nXo#\n.#X");
    let m = Model::of(&r);
    // The mover at (1, 1): obstacles at SE, W and NW.
    assert_eq!(r.blocked_around(0), Neighbourhood::of(&[SE, W, NW]));
    assert_eq!(Turn::new(&r, 0, 0).blocked(), r.blocked_around(0).0);
    // The module at (1, 0): the ground below, the obstacles at E and NW.
    let bottom = at(&r, 1, 0);
    assert_eq!(
        r.blocked_around(bottom),
        Neighbourhood::of(&[E, SE, S, SW, NW])
    );
    for i in 0..r.len() {
        assert_eq!(r.blocked_around(i).0, m.solid_ring(i));
        assert_eq!(r.observe(i).bits(), m.observe(i));
    }
    // Obstacles read as empty, as the ground does.
    assert_eq!(r.observe(0), obs(&[E, S]));
    assert_eq!(r.neighbourhood(0), Neighbourhood::of(&[E, S]));
    // Grounded: on the ground row, or on an obstacle; not on a module.
    assert!(!r.is_grounded(0));
    assert!(r.is_grounded(bottom));
    assert!(r.is_grounded(at(&r, 2, 1)));
    assert!(r.is_obstacle(Cell::new(2, 0)) && !r.is_obstacle(Cell::new(1, 0)));
    assert!(r.is_blocked(Cell::new(0, 1)) && r.is_blocked(Cell::new(5, -1)));
    assert!(!r.is_blocked(Cell::new(1, 1)) && !r.is_blocked(Cell::new(1, 2)));
    assert_eq!(
        r.obstacles(),
        [Cell::new(0, 1), Cell::new(0, 2), Cell::new(2, 0)]
    );
}

#[test]
fn support_bits_count_an_obstacle_as_ground() {
    // A column of three standing on an obstacle, and the same column with
    // the obstacle replaced by air held up from the side.
    let r = robot("o\n#\n#\nX");
    for y in 1..4 {
        let i = at(&r, 0, y);
        assert!(!r.support_bit(i, Support::OneHop));
        assert!(!r.support_bit(i, Support::MultiHop));
    }
    let r = robot("o.\n#.\n##\n.#");
    let m = Model::of(&r);
    assert_eq!(
        (
            r.support_bit(0, Support::OneHop),
            r.support_bit(0, Support::MultiHop)
        ),
        (false, true)
    );
    for i in 0..r.len() {
        assert_eq!(r.support_bit(i, Support::OneHop), m.support_one_hop(i));
        assert_eq!(r.support_bit(i, Support::MultiHop), m.support_multi_hop(i));
    }
}

#[test]
fn support_bits_of_tall_columns() {
    // Columns of up to seven, on the ground, hanging from a tower, and on
    // an obstacle: more modules than the simulator reads at once.
    for art in [
        "#o\n##\n##\n##\n##\n##\n##",
        "o#\n##\n##\n##\n##\n##\n.#",
        "o#\n##\n##\n.#\n##\n##\n##",
        "o\n#\n#\n#\n#\n#\nX",
        "#o.\n##.\n##.\n.#.\n##.\n##.\n.##",
    ] {
        let r = robot(art);
        let m = Model::of(&r);
        for i in 0..r.len() {
            assert_eq!(
                r.support_bit(i, Support::OneHop),
                m.support_one_hop(i),
                "{art}"
            );
            assert_eq!(
                r.support_bit(i, Support::MultiHop),
                m.support_multi_hop(i),
                "{art}"
            );
        }
    }
}

#[test]
fn invalid_worlds_are_refused() {
    let (cells, _) = world("o#");
    assert_eq!(
        Robot::with_obstacles(cells.clone(), vec![Cell::new(1, 0)]).err(),
        Some(InvalidRobot::OnObstacle(Cell::new(1, 0)))
    );
    assert_eq!(
        Robot::with_obstacles(cells.clone(), vec![Cell::new(5, -1)]).err(),
        Some(InvalidRobot::ObstacleBelowGround(Cell::new(5, -1)))
    );
    // Lifted one row, beside an obstacle but on none: not grounded.
    let lifted: Vec<Cell> = cells.iter().map(|c| Cell::new(c.x, c.y + 1)).collect();
    assert_eq!(
        Robot::with_obstacles(lifted.clone(), vec![Cell::new(2, 1)]).err(),
        Some(InvalidRobot::Ungrounded)
    );
    assert_eq!(
        Robot::new(lifted.clone()).err(),
        Some(InvalidRobot::Floating)
    );
    // On an obstacle it stands; without it, `among` refuses it again.
    let r = Robot::with_obstacles(lifted, vec![Cell::new(1, 0)]).unwrap();
    assert!(r.is_valid() && r.is_grounded(1) && !r.is_grounded(0));
    assert_eq!(r.among(Vec::new()).err(), Some(InvalidRobot::Floating));
}
