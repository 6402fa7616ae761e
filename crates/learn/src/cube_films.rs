//! Films of 3D test runs: the cells of a few steps of chosen test runs of
//! [`test_cube_runs`](crate::test_cube_runs), kept with a trial so that its
//! report can draw where a robot of cubes got stuck and how a good run
//! went, without keeping the policy (3D trials keep none).

use crate::cubes::replay_cube_test_run;
use crate::{CubePolicy, TestProtocol, TestRun};
use serde::{Deserialize, Serialize};
use srmr_cubes::{Observer, Robot};

/// One test run drawn: which run, what it measured, and six of its steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CubeFilm {
    /// The run's index among the test's runs.
    pub run: u64,
    pub stuck: bool,
    pub reward: f64,
    pub frames: Vec<CubeFilmFrame>,
}

/// The module cells `[x, y, z]` after `step` steps (0: the start).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CubeFilmFrame {
    pub step: usize,
    pub cells: Vec<[i32; 3]>,
}

/// Films of the first stuck run of `runs` (if one was stuck) and of the
/// best run that was not (if any), in that order: `runs` are the test
/// runs `test_cube_runs(policies, start, task, protocol, seed)` gave, replayed
/// for their `T` steps with every `T/5`-th step kept (the 2D films' six).
pub fn cube_films(
    policies: Option<&[CubePolicy]>,
    start: &Robot,
    protocol: &TestProtocol,
    seed: u64,
    runs: &[TestRun],
) -> Vec<CubeFilm> {
    let stuck = runs.iter().position(|r| r.stuck);
    // The first of equal rewards, so the choice is stable.
    let good = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.stuck)
        .fold(None, |best: Option<(usize, f64)>, (k, r)| match best {
            Some((_, b)) if b >= r.reward => best,
            _ => Some((k, r.reward)),
        })
        .map(|(k, _)| k);
    let every = (protocol.steps / 5).max(1);
    [stuck, good]
        .into_iter()
        .flatten()
        .map(|k| {
            let mut keep = Keep {
                every,
                last: protocol.steps,
                frames: Vec::new(),
            };
            replay_cube_test_run(policies, start, protocol, seed, k as u64, &mut keep);
            CubeFilm {
                run: k as u64,
                stuck: runs[k].stuck,
                reward: runs[k].reward,
                frames: keep.frames,
            }
        })
        .collect()
}

/// Keeps the start, every `every`-th step and the last.
struct Keep {
    every: usize,
    last: usize,
    frames: Vec<CubeFilmFrame>,
}

impl Keep {
    fn take(&mut self, step: usize, robot: &Robot) {
        if step.is_multiple_of(self.every) || step == self.last {
            let cells = robot.cells().iter().map(|c| [c.x, c.y, c.z]).collect();
            self.frames.push(CubeFilmFrame { step, cells });
        }
    }
}

impl Observer for Keep {
    fn start(&mut self, robot: &Robot) {
        self.take(0, robot);
    }
    fn step_end(&mut self, t: usize, robot: &Robot) {
        self.take(t + 1, robot);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_cube_runs;
    use srmr_lattice::TurnOrder;

    fn centroid(f: &CubeFilmFrame) -> f64 {
        f.cells.iter().map(|c| c[0] as f64).sum::<f64>() / f.cells.len() as f64
    }

    #[test]
    fn films_replay_the_test_runs_they_name() {
        let protocol = TestProtocol {
            steps: 20,
            runs: 12,
            order: TurnOrder::Shuffled,
        };
        // The random controller on 8 cubes gets stuck now and then.
        let start = Robot::block(8).unwrap();
        let runs = test_cube_runs(None, &start, &srmr_lattice::Task::default(), &protocol, 7);
        let films = cube_films(None, &start, &protocol, 7, &runs);
        assert!(!films.is_empty() && films.len() <= 2);
        for film in &films {
            let run = &runs[film.run as usize];
            assert_eq!((film.stuck, film.reward), (run.stuck, run.reward));
            let steps: Vec<usize> = film.frames.iter().map(|f| f.step).collect();
            assert_eq!(steps, [0, 4, 8, 12, 16, 20]);
            let (first, last) = (&film.frames[0], &film.frames[5]);
            assert!((centroid(last) - centroid(first) - run.reward).abs() < 1e-9);
        }
        assert_eq!(
            films.iter().filter(|f| f.stuck).count(),
            runs.iter().any(|r| r.stuck) as usize
        );
        assert_eq!(
            films,
            cube_films(None, &start, &protocol, 7, &runs),
            "deterministic"
        );
    }
}
