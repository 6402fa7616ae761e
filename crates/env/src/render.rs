//! Pictures of a session's robot: text (`ansi`) and RGB pixels (`rgb_array`).

use crate::cube_session::CubeSession;
use crate::session::Session;
use srmr_draw::{
    cube_frame_rgb, frame_rgb, text_frames, CubeFrame, DrawError, Frame, Scenery, Style,
};
use srmr_lattice::Cell;

/// The robot now as `srmr play --show` prints a frame: `#` modules, `X`
/// obstacles, `+` goal or target cells, `=` the ground.
pub fn ansi(session: &Session) -> String {
    let frame = Frame::of_robot(session.t(), session.robot());
    text_frames(&[&frame], &session.config().world)
}

/// A 3D robot now as text: one block of rows per layer, the top layer
/// first, North rows first, `#` modules and `.` empty cells, over the
/// robot's bounding box, and the ground (`=`) under the bottom layer.
pub fn cube_ansi(session: &CubeSession) -> String {
    let cells = session.robot().cells();
    let lo = |f: fn(&srmr_cubes::Cell) -> i32| cells.iter().map(f).min().unwrap_or(0);
    let hi = |f: fn(&srmr_cubes::Cell) -> i32| cells.iter().map(f).max().unwrap_or(0);
    let (x0, x1, y0, y1) = (lo(|c| c.x), hi(|c| c.x), lo(|c| c.y), hi(|c| c.y));
    let occupied: std::collections::HashSet<_> = cells.iter().copied().collect();
    let mut out = format!("t = {}\n", session.t());
    for z in (0..=hi(|c| c.z)).rev() {
        out += &format!("z = {z}\n");
        for y in (y0..=y1).rev() {
            out.extend((x0..=x1).map(|x| {
                if occupied.contains(&srmr_cubes::Cell::new(x, y, z)) {
                    '#'
                } else {
                    '.'
                }
            }));
            out.push('\n');
        }
    }
    out += &"=".repeat((x1 - x0 + 1) as usize);
    out.push('\n');
    out
}

/// Follows an episode's pictures: every picture's window covers the start
/// and every position drawn since, as an animation's frames do, so that
/// pictures taken in turn show the robot moving (and grow as it goes).
#[derive(Clone, Debug, Default)]
pub struct Camera {
    start: Option<Frame>,
    /// Corners of the box around every drawn frame.
    seen: Option<(Cell, Cell)>,
}

impl Camera {
    /// Forgets the episode (after a reset).
    pub fn clear(&mut self) {
        *self = Camera::default();
    }

    /// The robot now as a frame of srmr's animations: `(height, width, RGB
    /// bytes)`, rows top first.
    pub fn rgb(&mut self, session: &Session) -> Result<(usize, usize, Vec<u8>), DrawError> {
        let world = &session.config().world;
        let style = Style {
            scenery: Scenery::of(&world.start, &world.task),
            ..Style::default()
        };
        let frame = Frame::of_robot(session.t(), session.robot());
        let start = self
            .start
            .get_or_insert_with(|| Frame::of_robot(0, &world.start))
            .clone();
        let (mut lo, mut hi) = self.seen.unwrap_or((frame.cells[0], frame.cells[0]));
        for c in &frame.cells {
            lo = Cell::new(lo.x.min(c.x), lo.y.min(c.y));
            hi = Cell::new(hi.x.max(c.x), hi.y.max(c.y));
        }
        self.seen = Some((lo, hi));
        let corners = Frame::new(frame.step, vec![lo, hi]);
        let (w, h, bytes) = frame_rgb(&[start, corners], &frame, &style)?;
        Ok((h as usize, w as usize, bytes))
    }
}

/// [`Camera`] in 3D: every picture's window covers the start block and
/// every position drawn since (isometric, as `srmr play --gif` draws cubes).
#[derive(Clone, Debug, Default)]
pub struct CubeCamera {
    /// Corners of the box around the start and every drawn frame.
    seen: Option<([i32; 3], [i32; 3])>,
}

impl CubeCamera {
    pub fn clear(&mut self) {
        *self = CubeCamera::default();
    }

    /// The robot now: `(height, width, RGB bytes)`, rows top first.
    pub fn rgb(&mut self, session: &CubeSession) -> Result<(usize, usize, Vec<u8>), DrawError> {
        let cells =
            |cs: &[srmr_cubes::Cell]| cs.iter().map(|c| [c.x, c.y, c.z]).collect::<Vec<_>>();
        let frame = CubeFrame {
            step: session.t(),
            cells: cells(session.robot().cells()),
        };
        let start = cells(session.config().start.cells());
        let (mut lo, mut hi) = self.seen.unwrap_or((start[0], start[0]));
        for c in start.iter().chain(&frame.cells) {
            for k in 0..3 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        self.seen = Some((lo, hi));
        let window = CubeFrame {
            step: frame.step,
            cells: vec![lo, hi],
        };
        let (w, h, bytes) = cube_frame_rgb(&[window], &frame, &[], &Style::default())?;
        Ok((h as usize, w as usize, bytes))
    }
}
