//! What to draw: frames, a recorder that collects them from an episode, and
//! the world window they share.

use crate::{DrawError, Style};
use srmr_lattice::{Cell, Observer, Robot};

/// One picture of the robot: the step number and every module's cell
/// (module `i` at `cells[i]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    pub step: usize,
    pub cells: Vec<Cell>,
}

impl Frame {
    pub fn new(step: usize, cells: Vec<Cell>) -> Frame {
        Frame { step, cells }
    }

    /// The robot as it stands after `step` time steps.
    pub fn of_robot(step: usize, robot: &Robot) -> Frame {
        Frame::new(step, robot.cells().to_vec())
    }
}

/// An [`Observer`] that keeps a [`Frame`] of the start (step 0) and of the
/// end of every `every`-th step (step `t + 1` after the step with index `t`).
#[derive(Clone, Debug)]
pub struct Recorder {
    every: usize,
    pub frames: Vec<Frame>,
}

impl Recorder {
    /// Records every `every`-th step; `every = 0` is taken as 1.
    pub fn every(every: usize) -> Recorder {
        Recorder {
            every: every.max(1),
            frames: Vec::new(),
        }
    }
}

impl Observer for Recorder {
    fn start(&mut self, robot: &Robot) {
        self.frames.push(Frame::of_robot(0, robot));
    }

    fn step_end(&mut self, t: usize, robot: &Robot) {
        if (t + 1).is_multiple_of(self.every) {
            self.frames.push(Frame::of_robot(t + 1, robot));
        }
    }
}

/// Largest |coordinate| drawn: 2^30, far from the i32 limits.
const MAX_COORD: u32 = 1 << 30;

/// The part of the world every frame shows, in cells, inclusive: the union
/// bounding box of all frames and of the scenery near it (see
/// [`Style::obstacle_reach`]), plus one cell on the West, East and North
/// sides, and exactly one ground row (`y = -1`) at the bottom.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Window {
    pub x_min: i32,
    pub x_max: i32,
    pub y_max: i32,
}

impl Window {
    /// Checks the frames and finds their shared window, with the style's scenery.
    pub fn of(frames: &[Frame], style: &Style) -> Result<Window, DrawError> {
        if frames.is_empty() {
            return Err(DrawError::NoFrames);
        }
        let (mut x_min, mut x_max, mut y_max) = (i32::MAX, i32::MIN, i32::MIN);
        for (index, frame) in frames.iter().enumerate() {
            if frame.cells.is_empty() {
                return Err(DrawError::EmptyFrame {
                    index,
                    step: frame.step,
                });
            }
            for (module, &cell) in frame.cells.iter().enumerate() {
                if cell.y < 0 {
                    let step = frame.step;
                    return Err(DrawError::InGround {
                        index,
                        step,
                        module,
                        cell,
                    });
                }
                x_min = x_min.min(cell.x);
                x_max = x_max.max(cell.x);
                y_max = y_max.max(cell.y);
            }
        }
        // Scenery near the robot's box widens it; the box itself sets "near".
        let (rx_min, rx_max, ry_max) = (x_min as i64, x_max as i64, y_max as i64);
        let scenery = &style.scenery;
        for (cells, reach) in [
            (&scenery.obstacles, style.obstacle_reach),
            (&scenery.outline, style.outline_reach),
        ] {
            let reach = i64::from(reach);
            let columns = rx_min - reach..=rx_max + reach;
            let near = |c: &&Cell| {
                c.y >= 0 && columns.contains(&(c.x as i64)) && c.y as i64 <= ry_max + reach
            };
            for c in cells.iter().filter(near) {
                x_min = x_min.min(c.x);
                x_max = x_max.max(c.x);
                y_max = y_max.max(c.y);
            }
        }
        // Far-out cells would overflow the pixel arithmetic; no real run gets there.
        if [x_min, x_max, y_max]
            .iter()
            .any(|v| v.unsigned_abs() > MAX_COORD)
        {
            return Err(DrawError::TooLarge(format!("cells beyond ±{MAX_COORD}")));
        }
        Ok(Window {
            x_min: x_min - 1,
            x_max: x_max + 1,
            y_max: y_max + 1,
        })
    }

    /// Width in cells.
    pub fn width(&self) -> i64 {
        self.x_max as i64 - self.x_min as i64 + 1
    }

    /// Height in cells, the ground row included.
    pub fn height(&self) -> i64 {
        self.y_max as i64 + 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(step: usize, cells: &[(i32, i32)]) -> Frame {
        Frame::new(step, cells.iter().map(|&(x, y)| Cell::new(x, y)).collect())
    }

    #[test]
    fn window_is_the_union_plus_a_margin() {
        let w = Window::of(
            &[frame(0, &[(0, 0), (1, 0)]), frame(5, &[(4, 0), (4, 2)])],
            &Style::default(),
        )
        .unwrap();
        assert_eq!(
            w,
            Window {
                x_min: -1,
                x_max: 5,
                y_max: 3
            }
        );
        assert_eq!((w.width(), w.height()), (7, 5));
    }

    fn with_scenery(obstacles: &[(i32, i32)], outline: &[(i32, i32)]) -> Style {
        let cells = |l: &[(i32, i32)]| l.iter().map(|&(x, y)| Cell::new(x, y)).collect();
        Style {
            scenery: crate::Scenery::new(cells(obstacles), cells(outline)),
            ..Style::default()
        }
    }

    #[test]
    fn the_window_grows_to_take_in_scenery_near_the_robot() {
        let robot = [frame(0, &[(0, 0), (1, 0), (0, 1), (1, 1)])];
        let plain = Window::of(&robot, &Style::default()).unwrap();
        assert_eq!((plain.x_min, plain.x_max, plain.y_max), (-1, 2, 2));
        // An obstacle just East of the robot, a tall one West, one under the ground.
        let near = with_scenery(&[(3, 0), (-2, 0), (-2, 4), (2, -1)], &[]);
        let w = Window::of(&robot, &near).unwrap();
        assert_eq!((w.x_min, w.x_max, w.y_max), (-3, 4, 5));
        // Obstacles beyond the reach (4 cells) are left out, as are outline
        // cells beyond theirs (64); outline cells within it are taken in.
        let far = with_scenery(&[(6, 0), (0, 6)], &[(60, 0), (66, 0), (0, 70)]);
        let w = Window::of(&robot, &far).unwrap();
        assert_eq!((w.x_min, w.x_max, w.y_max), (-1, 61, 2));
        let reach0 = Style {
            obstacle_reach: 0,
            outline_reach: 0,
            ..with_scenery(&[(2, 0), (1, 2)], &[(-1, 0)])
        };
        assert_eq!(Window::of(&robot, &reach0).unwrap(), plain);
    }

    #[test]
    fn a_long_terrain_makes_no_long_picture() {
        let terrain: Vec<(i32, i32)> = (-50_000..50_000_i32)
            .map(|x| (x, x.rem_euclid(3)))
            .collect();
        let robot = [frame(0, &[(0, 0)]), frame(9, &[(3, 3)])];
        let w = Window::of(&robot, &with_scenery(&terrain, &[])).unwrap();
        assert_eq!((w.x_min, w.x_max, w.y_max), (-5, 8, 4));
        // Asking for the far world is an error, not an overflow.
        let all = Style {
            obstacle_reach: u32::MAX,
            ..with_scenery(&[(i32::MAX, 0)], &[])
        };
        assert!(matches!(
            Window::of(&robot, &all),
            Err(DrawError::TooLarge(_))
        ));
    }

    #[test]
    fn bad_frames_are_errors() {
        let plain = Style::default();
        assert!(matches!(Window::of(&[], &plain), Err(DrawError::NoFrames)));
        let empty = Window::of(&[frame(0, &[(0, 0)]), frame(3, &[])], &plain);
        assert!(matches!(
            empty,
            Err(DrawError::EmptyFrame { index: 1, step: 3 })
        ));
        let sunk = Window::of(&[frame(0, &[(0, 0), (0, -1)])], &plain);
        assert!(matches!(sunk, Err(DrawError::InGround { module: 1, .. })));
        for far in [(i32::MAX, 0), (i32::MIN, 0), (0, i32::MAX)] {
            let huge = Window::of(&[frame(0, &[far])], &plain);
            assert!(matches!(huge, Err(DrawError::TooLarge(_))), "{far:?}");
        }
    }

    #[test]
    fn recorder_keeps_the_start_and_every_kth_step() {
        let robot = Robot::block(4).unwrap();
        let mut rec = Recorder::every(2);
        rec.start(&robot);
        for t in 0..5 {
            rec.step_end(t, &robot);
        }
        let steps: Vec<usize> = rec.frames.iter().map(|f| f.step).collect();
        assert_eq!(steps, [0, 2, 4]);
    }
}
