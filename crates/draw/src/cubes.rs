//! Robots of sliding cubes (`docs/cubes.md`) as isometric film strips (SVG
//! or PNG): one panel per frame, `t = <step>` above it, panels left to
//! right and wrapped into rows to fit [`Style::max_width_px`]. The view is
//! [`crate::iso`]'s (East to the lower right, `+y` to the upper right).
//! Every panel shows the same lattice box, so motion reads across panels:
//! the ground `z = 0` as a tiled floor one cell beyond every cube of every
//! frame, then the cubes back to front, only their visible faces, modules
//! coloured as in 2D (module `i` in `palette[i]`), obstacles grey.

use crate::iso::{self, Box3, Face, Side};
use crate::paint::Area;
use crate::placement::dimensions;
use crate::strip::{BITMAP_AREA_LIMIT, BITMAP_SIDE_LIMIT, SVG_SIDE_LIMIT};
use crate::{font, output, DrawError, Style};
use plotters::element::{PathElement, Polygon, Text};
use plotters::prelude::{DrawingBackend, IntoDrawingArea, SVGBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, RGBColor};
use std::path::Path;

/// One frame: the step, and the module cells `[x, y, z]` in module order.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeFrame {
    pub step: usize,
    pub cells: Vec<[i32; 3]>,
}

/// Cells beyond this would overflow the pixel arithmetic; no run gets there.
const MAX_COORD: u32 = 1 << 24;

/// The isometric strip as SVG text, among `obstacles` (cells `[x, y, z]`;
/// those within [`Style::obstacle_reach`] of the robot's box are shown).
pub fn cube_strip_svg(
    frames: &[CubeFrame],
    obstacles: &[[i32; 3]],
    style: &Style,
) -> Result<String, DrawError> {
    let strip = CubeStrip::plan(frames, obstacles, style, SVG_SIDE_LIMIT, i64::MAX)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, strip.size).into_drawing_area();
        strip.draw(&root, frames, style)?;
        root.present().map_err(DrawError::backend)?;
    }
    Ok(svg)
}

/// One frame as SVG text, in a panel whose box also holds the cells of
/// `within` (a viewer passes the run's start, so the floor stays put while
/// the robot moves on it).
pub fn cube_frame_svg(
    frame: &CubeFrame,
    within: &[CubeFrame],
    obstacles: &[[i32; 3]],
    style: &Style,
) -> Result<String, DrawError> {
    let planned: Vec<CubeFrame> = within.iter().chain([frame]).cloned().collect();
    let view = View::plan(&planned, obstacles, style)?;
    let (pw, ph) = view.panel();
    let pad = view.pad;
    let size = dimensions(pw + 2 * pad, ph + 2 * pad, SVG_SIDE_LIMIT, i64::MAX)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&style.background).map_err(DrawError::backend)?;
        view.draw(&root, (pad, pad), frame, style)?;
        root.present().map_err(DrawError::backend)?;
    }
    Ok(svg)
}

/// The same strip as a PNG file at `path` (written whole or not at all).
pub fn cube_strip_png(
    frames: &[CubeFrame],
    obstacles: &[[i32; 3]],
    style: &Style,
    path: &Path,
) -> Result<(), DrawError> {
    let strip = CubeStrip::plan(
        frames,
        obstacles,
        style,
        BITMAP_SIDE_LIMIT,
        BITMAP_AREA_LIMIT,
    )?;
    output::png(path, strip.size, |root| strip.draw(root, frames, style))
}

struct CubeStrip {
    view: View,
    columns: usize,
    size: (u32, u32),
}

impl CubeStrip {
    fn plan(
        frames: &[CubeFrame],
        obstacles: &[[i32; 3]],
        style: &Style,
        side_limit: i64,
        area_limit: i64,
    ) -> Result<CubeStrip, DrawError> {
        let view = View::plan(frames, obstacles, style)?;
        let (pw, ph) = view.panel();
        let pad = view.pad;
        let room = (style.max_width_px as i64 - pad) / (pw + pad);
        let columns = room.clamp(1, frames.len() as i64) as usize;
        let rows = frames.len().div_ceil(columns) as i64;
        let w = pad + columns as i64 * (pw + pad);
        let h = pad + rows.saturating_mul(ph + pad);
        let size = dimensions(w, h, side_limit, area_limit)?;
        Ok(CubeStrip {
            view,
            columns,
            size,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        frames: &[CubeFrame],
        style: &Style,
    ) -> Result<(), DrawError> {
        root.fill(&style.background).map_err(DrawError::backend)?;
        let (pw, ph) = self.view.panel();
        let pad = self.view.pad;
        for (i, frame) in frames.iter().enumerate() {
            let (col, row) = ((i % self.columns) as i64, (i / self.columns) as i64);
            let at = (pad + col * (pw + pad), pad + row * (ph + pad));
            self.view.draw(root, at, frame, style)?;
        }
        Ok(())
    }
}

/// One panel's plan, shared by the strip and the animation: the lattice
/// box, the scale, and the obstacles shown.
pub(crate) struct View {
    bbox: Box3,
    /// Pixels per cell side.
    scale: i64,
    /// The box's screen rectangle, in cell sides.
    extent: (f64, f64, f64, f64),
    obstacles: Vec<[i32; 3]>,
    pub pad: i64,
    header: i64,
    label_w: i64,
}

impl View {
    /// Checks the frames and plans a panel showing every one of them.
    pub fn plan(
        frames: &[CubeFrame],
        obstacles: &[[i32; 3]],
        style: &Style,
    ) -> Result<View, DrawError> {
        style.check()?;
        font::ensure_registered()?;
        check(frames)?;
        let robot =
            Box3::around(frames.iter().flat_map(|f| &f.cells)).ok_or(DrawError::NoFrames)?;
        // Obstacles near the robot widen the box; the ground hides those below it.
        let reach = i64::from(style.obstacle_reach);
        let near = |c: &&[i32; 3]| {
            let c = c.map(i64::from);
            c[2] >= 0 && (0..3).all(|k| c[k] >= robot.lo[k] - reach && c[k] <= robot.hi[k] + reach)
        };
        let obstacles: Vec<[i32; 3]> = obstacles.iter().filter(near).copied().collect();
        let all = frames.iter().flat_map(|f| &f.cells).chain(&obstacles);
        let bbox = Box3::around(all).ok_or(DrawError::NoFrames)?;
        let extent = bbox.extent();
        let em = style.font_px as f64;
        let pad = (em * 0.5).round().max(6.0) as i64;
        let header = (em * 1.6).ceil() as i64;
        let mut label_w = 0;
        for f in frames {
            label_w = label_w.max(font::measure(&label(f.step), em)?.0);
        }
        // Shrunk, never grown, so one panel fits the width cap.
        let room = style.max_width_px as i64 - 2 * pad - 1;
        let fit = (room as f64 / extent.2.max(1.0)).floor() as i64;
        let scale = fit.min(style.cell_px as i64);
        if scale < 1 {
            return Err(DrawError::TooLarge(format!(
                "a box of {} × {} cells does not fit in max_width_px = {}",
                bbox.hi[0] - bbox.lo[0] + 1,
                bbox.hi[1] - bbox.lo[1] + 1,
                style.max_width_px
            )));
        }
        Ok(View {
            bbox,
            scale,
            extent,
            obstacles,
            pad,
            header,
            label_w,
        })
    }

    /// A panel's width and height in pixels, its label included.
    pub fn panel(&self) -> (i64, i64) {
        let (_, _, w, h) = self.extent;
        let s = self.scale as f64;
        let world_w = (w * s).ceil() as i64 + 1;
        let world_h = (h * s).ceil() as i64 + 1;
        (world_w.max(self.label_w), self.header + world_h)
    }

    /// Pixel of lattice corner `c` in the panel whose top-left is `at`.
    fn px(&self, at: (i64, i64), c: [i64; 3]) -> (i32, i32) {
        let (x, y) = iso::project(c);
        let s = self.scale as f64;
        let (l, t, _, _) = self.extent;
        (
            (at.0 as f64 + ((x - l) * s).round()) as i32,
            (at.1 as f64 + self.header as f64 + ((y - t) * s).round()) as i32,
        )
    }

    /// Draws `frame` with its label in the panel whose top-left is `at`.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        at: (i64, i64),
        frame: &CubeFrame,
        style: &Style,
    ) -> Result<(), DrawError> {
        let em = style.font_px as f64;
        let ink = font::text(em, style.text, Pos::new(HPos::Left, VPos::Center));
        let y = font::centred_y((at.1 + self.header / 2) as i32, em);
        root.draw(&Text::new(label(frame.step), (at.0 as i32, y), ink))
            .map_err(DrawError::backend)?;
        self.ground(root, at, style)?;
        let grey = style.obstacle;
        let cubes: Vec<([i32; 3], RGBColor)> = self
            .obstacles
            .iter()
            .map(|&c| (c, grey))
            .chain(
                frame
                    .cells
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| (c, style.module_colour(i))),
            )
            .collect();
        // Borders would swamp faces of a few pixels (as module borders in 2D).
        let border = (self.scale >= 6).then_some(style.border);
        for face in iso::faces(&cubes) {
            self.face(root, at, &face, border)?;
        }
        Ok(())
    }

    /// The floor `z = 0` under the box: a grey plane tiled by lines.
    fn ground<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        at: (i64, i64),
        style: &Style,
    ) -> Result<(), DrawError> {
        let ([x0, y0, _], [x1, y1, _]) = (self.bbox.lo, self.bbox.hi);
        let (x1, y1) = (x1 + 1, y1 + 1);
        let plane = [[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]].map(|c| self.px(at, c));
        root.draw(&Polygon::new(plane.to_vec(), style.ground.filled()))
            .map_err(DrawError::backend)?;
        // One zig-zag polyline per direction, so an SVG holds two elements.
        let mut along_y = Vec::new();
        for (i, x) in (x0..=x1).enumerate() {
            let (a, b) = if i % 2 == 0 { (y0, y1) } else { (y1, y0) };
            along_y.extend([self.px(at, [x, a, 0]), self.px(at, [x, b, 0])]);
        }
        let mut along_x = Vec::new();
        for (i, y) in (y0..=y1).enumerate() {
            let (a, b) = if i % 2 == 0 { (x0, x1) } else { (x1, x0) };
            along_x.extend([self.px(at, [a, y, 0]), self.px(at, [b, y, 0])]);
        }
        for line in [along_y, along_x] {
            root.draw(&PathElement::new(line, style.background))
                .map_err(DrawError::backend)?;
        }
        Ok(())
    }

    fn face<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        at: (i64, i64),
        face: &Face,
        border: Option<RGBColor>,
    ) -> Result<(), DrawError> {
        let points: Vec<(i32, i32)> = face.corners.iter().map(|&c| self.px(at, c)).collect();
        // Light from above and the front left: tops light, East faces dark.
        let fill = match face.side {
            Side::Top => shade(face.colour, 1.3),
            Side::East => shade(face.colour, 0.7),
            Side::Front => face.colour,
        };
        root.draw(&Polygon::new(points.clone(), fill.filled()))
            .map_err(DrawError::backend)?;
        if let Some(border) = border {
            let mut closed = points;
            closed.push(closed[0]);
            root.draw(&PathElement::new(closed, border))
                .map_err(DrawError::backend)?;
        }
        Ok(())
    }
}

/// Every frame has cubes, none in the ground, none beyond [`MAX_COORD`].
fn check(frames: &[CubeFrame]) -> Result<(), DrawError> {
    if frames.is_empty() {
        return Err(DrawError::NoFrames);
    }
    for (index, frame) in frames.iter().enumerate() {
        let step = frame.step;
        if frame.cells.is_empty() {
            return Err(DrawError::EmptyFrame { index, step });
        }
        for (module, &cell) in frame.cells.iter().enumerate() {
            if cell[2] < 0 {
                return Err(DrawError::CubeInGround {
                    index,
                    step,
                    module,
                    cell,
                });
            }
            if cell.iter().any(|v| v.unsigned_abs() > MAX_COORD) {
                return Err(DrawError::TooLarge(format!("cells beyond ±{MAX_COORD}")));
            }
        }
    }
    Ok(())
}

pub(crate) fn label(step: usize) -> String {
    format!("t = {step}")
}

/// `c` darkened (`f < 1`) or lightened towards white (`f > 1`).
fn shade(c: RGBColor, f: f64) -> RGBColor {
    let mix = |v: u8| {
        let v = v as f64;
        let out = if f >= 1.0 {
            v + (255.0 - v) * (f - 1.0)
        } else {
            v * f
        };
        out.round().clamp(0.0, 255.0) as u8
    };
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::palette20;

    fn block(step: usize, dx: i32) -> CubeFrame {
        let cells = (0..8)
            .map(|i| [dx + (i & 1), i >> 1 & 1, i >> 2 & 1])
            .collect();
        CubeFrame { step, cells }
    }

    /// Every `<polygon .../>` filled with `colour` (plotters writes `#RRGGBB`).
    fn filled(svg: &str, colour: RGBColor) -> usize {
        let fill = format!("fill=\"#{:02X}{:02X}{:02X}\"", colour.0, colour.1, colour.2);
        svg.split('<')
            .filter(|t| t.starts_with("polygon") && t.contains(&fill))
            .count()
    }

    #[test]
    fn a_block_of_eight_draws_its_twelve_visible_faces() {
        let style = Style::default();
        let svg = cube_strip_svg(&[block(0, 0)], &[], &style).unwrap();
        // The floor, then 4 tops, 4 East faces and 4 fronts, each bordered.
        assert_eq!(svg.matches("<polygon").count(), 1 + 12);
        assert_eq!(svg.matches("<polyline").count(), 2 + 12);
        assert_eq!(filled(&svg, style.ground), 1);
        // Module 7 (top, back, East) shows its top and its East face only.
        let c = palette20()[7];
        assert_eq!(filled(&svg, shade(c, 1.3)), 1);
        assert_eq!(filled(&svg, shade(c, 0.7)), 1);
        assert_eq!(filled(&svg, c), 0);
        // Module 0 (bottom, front, West) shows its front only.
        let c = palette20()[0];
        assert_eq!(filled(&svg, c), 1);
        assert_eq!(filled(&svg, shade(c, 1.3)), 0);
        assert!(svg.contains("t = 0"));
    }

    #[test]
    fn one_frame_keeps_the_box_of_the_frames_within() {
        let style = Style::default();
        let (start, now) = (block(0, 0), block(3, 6));
        let alone = cube_frame_svg(&now, &[], &[], &style).unwrap();
        let within = cube_frame_svg(&now, std::slice::from_ref(&start), &[], &style).unwrap();
        // The same cubes, on a floor that reaches back to the start.
        assert_eq!(alone.matches("<polygon").count(), 1 + 12);
        assert_eq!(within.matches("<polygon").count(), 1 + 12);
        assert!(within.contains("t = 3") && !within.contains("t = 0"));
        let width = |svg: &str| -> u32 {
            let w = svg.split("width=\"").nth(1).unwrap();
            w[..w.find('"').unwrap()].parse().unwrap()
        };
        assert!(
            width(&within) > width(&alone),
            "{} vs {}",
            width(&within),
            width(&alone)
        );
        assert_eq!(within, cube_frame_svg(&now, &[start], &[], &style).unwrap());
    }

    #[test]
    fn the_block_is_drawn_as_it_was() {
        // A snapshot: any change to the picture shows here (update it when meant).
        let svg = cube_strip_svg(&[block(0, 0), block(4, 1)], &[[4, 1, 0]], &Style::default());
        let fnv = svg.unwrap().bytes().fold(0xcbf29ce484222325_u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100000001b3)
        });
        assert_eq!(fnv, 7808109166437051145);
    }

    #[test]
    fn frames_share_one_box_and_the_output_is_stable() {
        let frames = [block(0, 0), block(10, 3), block(20, 6)];
        let svg = cube_strip_svg(&frames, &[[14, 0, 0]], &Style::default()).unwrap();
        assert_eq!(
            svg,
            cube_strip_svg(&frames, &[[14, 0, 0]], &Style::default()).unwrap()
        );
        for t in ["t = 0", "t = 10", "t = 20"] {
            assert!(svg.contains(t), "{t}");
        }
        // Three floors of one size: the same polygon moved right.
        let floors: Vec<&str> = svg
            .split('<')
            .filter(|t| t.starts_with("polygon") && t.contains("#D4D4D4"))
            .collect();
        assert_eq!(floors.len(), 3);
        let xs = |t: &str| -> Vec<i32> {
            let pts = t
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            pts.split_whitespace()
                .map(|p| p.split(',').next().unwrap().parse().unwrap())
                .collect()
        };
        let (a, b) = (xs(floors[0]), xs(floors[1]));
        let shift = b[0] - a[0];
        assert!(shift > 0);
        assert!(a.iter().zip(&b).all(|(p, q)| q - p == shift));
        // The obstacle (past the reach East of the last frame) is too far to show.
        assert_eq!(filled(&svg, Style::default().obstacle), 0);
        let near = cube_strip_svg(&frames, &[[9, 0, 0]], &Style::default()).unwrap();
        assert_eq!(
            filled(&near, Style::default().obstacle),
            3,
            "a front per frame"
        );
    }

    #[test]
    fn panels_wrap_into_rows_at_the_width_cap() {
        let frames: Vec<CubeFrame> = (0..12).map(|k| block(k, 0)).collect();
        let svg = cube_strip_svg(&frames, &[], &Style::default()).unwrap();
        let width: i64 = svg
            .split("width=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(width <= 1600, "{width}");
        assert_eq!(svg.matches("t = ").count(), 12);
    }

    #[test]
    fn png_is_written_whole_and_bad_input_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cubes.png");
        cube_strip_png(&[block(0, 0), block(5, 1)], &[], &Style::default(), &path).unwrap();
        assert_eq!(&std::fs::read(&path).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
        let sunk = CubeFrame {
            step: 3,
            cells: vec![[0, 0, -1]],
        };
        let bad = dir.path().join("bad.png");
        for frames in [
            &[][..],
            &[sunk][..],
            &[CubeFrame {
                step: 0,
                cells: vec![],
            }][..],
        ] {
            assert!(cube_strip_svg(frames, &[], &Style::default()).is_err());
            assert!(cube_strip_png(frames, &[], &Style::default(), &bad).is_err());
        }
        let far = CubeFrame {
            step: 0,
            cells: vec![[0, 0, 0], [i32::MAX, i32::MIN, 0]],
        };
        assert!(matches!(
            cube_strip_svg(&[far], &[], &Style::default()),
            Err(DrawError::TooLarge(_))
        ));
        let wide = CubeFrame {
            step: 0,
            cells: vec![[0, 0, 0], [100_000, 0, 0]],
        };
        assert!(matches!(
            cube_strip_svg(&[wide], &[], &Style::default()),
            Err(DrawError::TooLarge(_))
        ));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
