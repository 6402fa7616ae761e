//! The film strip: every frame in its own row, one above the other, all
//! rows showing the same window so progress East lines up.

use crate::frame::Window;
use crate::paint::{self, Area, Axis};
use crate::placement::{cell_size, dimensions, span, Placement};
use crate::scenery::Visible;
use crate::{font, output, DrawError, Frame, Style};
use plotters::element::Text;
use plotters::prelude::{DrawingBackend, IntoDrawingArea, SVGBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use srmr_lattice::Cell;
use std::path::Path;

/// SVG is vector; only keep coordinates far from i32 overflow.
pub(crate) const SVG_SIDE_LIMIT: i64 = 1 << 28;
/// Bitmaps: at most 64 Mpixel (about 200 MB of RGB) and 32768 px a side.
pub(crate) const BITMAP_AREA_LIMIT: i64 = 1 << 26;
pub(crate) const BITMAP_SIDE_LIMIT: i64 = 1 << 15;

/// The film strip as SVG text. See [`Style`] for what is drawn.
pub fn film_strip_svg(frames: &[Frame], style: &Style) -> Result<String, DrawError> {
    let strip = Strip::plan(frames, style, SVG_SIDE_LIMIT, i64::MAX)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, strip.size).into_drawing_area();
        strip.draw(&root, frames, style)?;
        root.present().map_err(DrawError::backend)?;
    }
    Ok(svg)
}

/// The film strip as a PNG file at `path` (written whole or not at all),
/// the same picture as [`film_strip_svg`] with DejaVu Sans for the text.
pub fn film_strip_png(frames: &[Frame], style: &Style, path: &Path) -> Result<(), DrawError> {
    let strip = Strip::plan(frames, style, BITMAP_SIDE_LIMIT, BITMAP_AREA_LIMIT)?;
    output::png(path, strip.size, |root| strip.draw(root, frames, style))
}

/// Where the lattice lies in a [`frame_svg`] picture: cell `(x, y)` covers
/// the pixels `left + (x - x_min) * cell ..` across and `top + (y_max - y)
/// * cell ..` down, `cell` pixels each way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellGrid {
    pub x_min: i32,
    pub y_max: i32,
    pub cell: i32,
    pub left: i32,
    pub top: i32,
}

impl CellGrid {
    /// The cell under pixel `(px, py)` (it may lie outside the picture's window).
    pub fn cell_at(&self, px: f64, py: f64) -> Cell {
        let cell = f64::from(self.cell);
        let x = ((px - f64::from(self.left)) / cell).floor();
        let y = ((py - f64::from(self.top)) / cell).floor();
        let clamp = |v: f64| v.clamp(-1e9, 1e9) as i32;
        Cell::new(
            self.x_min.saturating_add(clamp(x)),
            self.y_max.saturating_sub(clamp(y)),
        )
    }
}

/// One frame as a one-row film strip (SVG), and where its cells lie, for
/// pictures a reader clicks on (`srmr view`).
pub fn frame_svg(frame: &Frame, style: &Style) -> Result<(String, CellGrid), DrawError> {
    let frames = std::slice::from_ref(frame);
    let strip = Strip::plan(frames, style, SVG_SIDE_LIMIT, i64::MAX)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, strip.size).into_drawing_area();
        strip.draw(&root, frames, style)?;
        root.present().map_err(DrawError::backend)?;
    }
    let grid = CellGrid {
        x_min: strip.window.x_min,
        y_max: strip.window.y_max,
        cell: strip.cell,
        left: strip.pad + strip.label_w,
        top: strip.pad,
    };
    Ok((svg, grid))
}

/// Sizes of everything, worked out before anything is drawn.
struct Strip {
    window: Window,
    cell: i32,
    pad: i32,
    /// Width of the `t = <step>` column left of the rows, its gap included.
    label_w: i32,
    row_h: i32,
    row_gap: i32,
    axis: Option<Axis>,
    start_x: i32,
    scenery: Visible,
    size: (u32, u32),
}

impl Strip {
    fn plan(
        frames: &[Frame],
        style: &Style,
        side_limit: i64,
        area_limit: i64,
    ) -> Result<Strip, DrawError> {
        style.check()?;
        font::ensure_registered()?;
        let window = Window::of(frames, style)?;
        let em = style.font_px as f64;
        let mut label_w = 0;
        for f in frames {
            label_w = label_w.max(font::measure(&label(f), em)?.0);
        }
        let label_w = label_w + (em * 0.6).round() as i64;
        let pad = (em * 0.5).round().max(6.0) as i64;
        let cell = cell_size(&window, style, 2 * pad + label_w)?;
        let axis = match style.axis {
            true => Some(Axis::plan(cell, window.x_min, window.x_max, style)?),
            false => None,
        };
        let row_h = span(window.height(), cell);
        // Rows need air between them, but not so much that they drift apart.
        let row_gap = (cell as i64 / 2).max(em as i64 / 2).max(4);
        let n = frames.len() as i64;
        let axis_h = axis.as_ref().map_or(0, Axis::height);
        let w = pad + label_w + span(window.width(), cell) + pad;
        let h = (pad + n.saturating_mul(row_h + row_gap) - row_gap + axis_h + pad).max(1);
        let size = dimensions(w, h, side_limit, area_limit)?;
        let start_x = frames[0].cells.iter().map(|c| c.x).min().unwrap_or(0);
        let [pad, label_w, row_h, row_gap] = [pad, label_w, row_h, row_gap].map(|v| v as i32);
        Ok(Strip {
            window,
            cell,
            pad,
            label_w,
            row_h,
            row_gap,
            axis,
            start_x,
            scenery: Visible::of(&style.scenery, &window),
            size,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        frames: &[Frame],
        style: &Style,
    ) -> Result<(), DrawError> {
        root.fill(&style.background).map_err(DrawError::backend)?;
        let em = style.font_px as f64;
        let label_x = self.pad + self.label_w - (em * 0.6).round() as i32;
        let right = font::text(em, style.text, Pos::new(HPos::Right, VPos::Center));
        let mut last = None;
        for (i, frame) in frames.iter().enumerate() {
            let top = self.pad + i as i32 * (self.row_h + self.row_gap);
            let p = Placement {
                window: self.window,
                cell: self.cell,
                left: self.pad + self.label_w,
                top,
            };
            paint::world(root, &p, frame, self.start_x, &self.scenery, style)?;
            // Centred on the part above the ground, where the robot is.
            let mid = font::centred_y((p.top + p.y(0)) / 2, em);
            root.draw(&Text::new(label(frame), (label_x, mid), right.clone()))
                .map_err(DrawError::backend)?;
            last = Some(p);
        }
        if let (Some(axis), Some(p)) = (&self.axis, last) {
            axis.draw(root, &p, style)?;
            let x_label = font::text(axis.em_px, style.text, Pos::new(HPos::Right, VPos::Top));
            root.draw(&Text::new("x", (label_x, p.bottom() + 6), x_label))
                .map_err(DrawError::backend)?;
        }
        Ok(())
    }
}

/// The label of a frame, in both outputs.
pub(crate) fn label(frame: &Frame) -> String {
    format!("t = {}", frame.step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{palette20, RGBColor, Scenery};
    use srmr_lattice::Cell;

    /// A 2 × 2 block (modules 0..4) with its West edge at `x`.
    fn square(step: usize, x: i32) -> Frame {
        Frame::new(step, (0..4).map(|i| Cell::new(x + i % 2, i / 2)).collect())
    }

    /// Every `<rect .../>` whose fill is `colour` (plotters writes `#RRGGBB`).
    fn rects_filled(svg: &str, colour: plotters::style::RGBColor) -> Vec<&str> {
        let fill = format!("fill=\"#{:02X}{:02X}{:02X}\"", colour.0, colour.1, colour.2);
        svg.split('<')
            .filter(|t| t.starts_with("rect") && t.contains(&fill))
            .collect()
    }

    /// The contents of every `<text>` element.
    fn texts(svg: &str) -> Vec<&str> {
        let bodies = svg.split("<text").skip(1);
        bodies
            .map(|t| t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim())
            .collect()
    }

    fn attr(tag: &str, name: &str) -> i32 {
        let start = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        tag[start..].split('"').next().unwrap().parse().unwrap()
    }

    #[test]
    fn a_frame_s_grid_finds_its_cells() {
        let frame = square(3, 5);
        let (svg, grid) = frame_svg(&frame, &Style::default()).unwrap();
        assert!(svg.contains("t = 3"));
        let c = f64::from(grid.cell);
        for cell in &frame.cells {
            // The centre of each module's square.
            let px = f64::from(grid.left) + f64::from(cell.x - grid.x_min) * c + c / 2.0;
            let py = f64::from(grid.top) + f64::from(grid.y_max - cell.y) * c + c / 2.0;
            assert_eq!(grid.cell_at(px, py), *cell);
        }
        // The module fills are where the grid says.
        let fill = rects_filled(&svg, palette20()[0])[0];
        let (x, y) = (attr(fill, "x"), attr(fill, "y"));
        assert_eq!(
            grid.cell_at(f64::from(x) + 1.0, f64::from(y) + 1.0),
            frame.cells[0]
        );
    }

    #[test]
    fn one_square_per_module_per_frame_and_a_grid_per_frame() {
        let frames = [square(0, 0), square(5, 2), square(9, 4)];
        let style = Style::default();
        let svg = film_strip_svg(&frames, &style).unwrap();
        for colour in &palette20()[..4] {
            assert_eq!(
                rects_filled(&svg, *colour).len(),
                3,
                "module colour {colour:?}"
            );
        }
        // Background, then per frame: ground band, ground line, 4 × (border + fill).
        assert_eq!(svg.matches("<rect").count(), 1 + 3 * (2 + 2 * 4));
        let grid = format!(
            "stroke=\"#{:02X}{:02X}{:02X}\"",
            style.grid.0, style.grid.1, style.grid.2
        );
        assert_eq!(svg.matches(&grid).count(), 3 * 2);
        let texts = texts(&svg);
        for t in ["t = 0", "t = 5", "t = 9"] {
            assert!(texts.contains(&t), "label {t} in {texts:?}");
        }
    }

    #[test]
    fn rows_share_one_window_and_show_motion_east() {
        let frames = [square(0, 0), square(1, 3)];
        let svg = film_strip_svg(&frames, &Style::default()).unwrap();
        let bands = rects_filled(&svg, Style::default().ground);
        assert_eq!(bands.len(), 2);
        assert_eq!(attr(bands[0], "x"), attr(bands[1], "x"));
        assert_eq!(attr(bands[0], "width"), attr(bands[1], "width"));
        // The window is x = -1..=5: 7 cells of 20 px, plus the last lattice line.
        assert_eq!(attr(bands[0], "width"), 7 * 20 + 1);
        let module0 = rects_filled(&svg, palette20()[0]);
        assert_eq!(attr(module0[1], "x") - attr(module0[0], "x"), 3 * 20);
        assert!(
            attr(module0[1], "y") > attr(module0[0], "y"),
            "rows go downward"
        );
    }

    #[test]
    fn numbers_and_axis_are_optional() {
        let frames = [square(0, 0)];
        let plain = Style {
            axis: false,
            ..Style::default()
        };
        assert_eq!(texts(&film_strip_svg(&frames, &plain).unwrap()), ["t = 0"]);
        let numbered = Style {
            number_modules: true,
            ..plain
        };
        let svg = film_strip_svg(&frames, &numbered).unwrap();
        assert_eq!(texts(&svg), ["0", "1", "2", "3", "t = 0"]);
        // x = -1..=2 with 20 px cells: "-1" is too wide for stride 1, so ticks at 0 and 2.
        let svg = film_strip_svg(&frames, &Style::default()).unwrap();
        assert_eq!(texts(&svg), ["t = 0", "0", "2", "x"]);
    }

    #[test]
    fn long_runs_shrink_cells_to_the_width_cap() {
        let frames = [square(0, 0), square(50, 400)];
        let svg = film_strip_svg(&frames, &Style::default()).unwrap();
        let width = attr(
            svg.split('<').find(|t| t.starts_with("svg")).unwrap(),
            "width",
        );
        assert!(width <= 1600 && width > 1200, "width {width}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let style = Style::default();
        assert!(matches!(
            film_strip_svg(&[], &style),
            Err(DrawError::NoFrames)
        ));
        let no_colours = Style {
            palette: vec![],
            ..Style::default()
        };
        assert!(matches!(
            film_strip_svg(&[square(0, 0)], &no_colours),
            Err(DrawError::InvalidStyle(_))
        ));
        let far = [square(0, -1_000_000), square(1, 1_000_000)];
        assert!(matches!(
            film_strip_svg(&far, &style),
            Err(DrawError::TooLarge(_))
        ));
    }

    #[test]
    fn far_but_legal_coordinates_draw() {
        let far = [square(0, -(1 << 30) + 1), square(1, -(1 << 30) + 3)];
        let svg = film_strip_svg(&far, &Style::default()).unwrap();
        assert_eq!(texts(&svg), ["t = 0", "t = 1", "-1073741820", "x"]);
    }

    /// Three frames of a 5-module robot moving East.
    fn walker() -> Vec<Frame> {
        [(0, 0), (4, 2), (9, 3)]
            .iter()
            .map(|&(t, x)| Frame::new(t, (0..5).map(|i| Cell::new(x + i % 3, i / 3)).collect()))
            .collect()
    }

    fn cells(list: &[(i32, i32)]) -> Vec<Cell> {
        list.iter().map(|&(x, y)| Cell::new(x, y)).collect()
    }

    /// FNV-1a, to pin a bitmap without storing it.
    fn fnv(bytes: &[u8]) -> u64 {
        bytes.iter().fold(0xcbf29ce484222325, |h, &b| {
            (h ^ b as u64).wrapping_mul(0x100000001b3)
        })
    }

    /// The PNG's picture as RGB pixels.
    fn bitmap(frames: &[Frame], style: &Style) -> Vec<u8> {
        let strip = Strip::plan(frames, style, BITMAP_SIDE_LIMIT, BITMAP_AREA_LIMIT).unwrap();
        let (w, h) = strip.size;
        let mut rgb = vec![0; w as usize * h as usize * 3];
        {
            let backend = plotters::prelude::BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(
                &mut rgb, strip.size,
            )
            .unwrap();
            let root = backend.into_drawing_area();
            strip.draw(&root, frames, style).unwrap();
            root.present().unwrap();
        }
        rgb
    }

    #[test]
    fn without_scenery_pictures_are_as_before_it() {
        // Drawn before obstacles and outlines existed.
        let numbered = Style {
            number_modules: true,
            ..Style::default()
        };
        let svg = film_strip_svg(&walker(), &numbered).unwrap();
        assert!(svg == include_str!("../testdata/plain-strip.svg"));
        assert_eq!(fnv(&bitmap(&walker(), &numbered)), 0xf6c0d4aafacc6524);
        // Scenery out of reach, and other scenery colours, change nothing.
        let far = Style {
            scenery: Scenery::new(cells(&[(30, 0), (2, -1)]), cells(&[(200, 0)])),
            obstacle: RGBColor(1, 2, 3),
            outline: RGBColor(4, 5, 6),
            ..numbered.clone()
        };
        assert!(film_strip_svg(&walker(), &far).unwrap() == svg);
        assert_eq!(fnv(&bitmap(&walker(), &far)), 0xf6c0d4aafacc6524);
    }

    #[test]
    fn obstacles_are_hatched_and_outlines_drawn_under_the_modules() {
        let style = Style {
            scenery: Scenery::new(
                cells(&[(7, 0), (8, 0), (8, 1)]),
                cells(&[(10, 0), (11, 0), (10, 1)]),
            ),
            ..Style::default()
        };
        let svg = film_strip_svg(&walker(), &style).unwrap();
        let rows = walker().len();
        // Per frame and obstacle cell: a fill, hatching and a border line.
        assert_eq!(rects_filled(&svg, style.obstacle).len(), 3 * rows);
        let stroke = |c: RGBColor| format!("stroke=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2);
        let hatch = svg
            .split('<')
            .filter(|t| t.starts_with("polyline") && t.contains(&stroke(style.obstacle_hatch)));
        assert_eq!(hatch.count(), 3 * rows);
        let borders = svg
            .split('<')
            .filter(|t| t.starts_with("rect") && t.contains(&stroke(style.obstacle_border)));
        assert_eq!(borders.count(), 3 * rows);
        // The L-shaped outline: a tint per cell and six boundary runs.
        let tint = style.outline_fill.unwrap();
        assert_eq!(rects_filled(&svg, tint).len(), 3 * rows);
        assert_eq!(rects_filled(&svg, style.outline).len(), 6 * rows);
        // Under the modules: the first row's outline is drawn before its modules.
        let first_module = svg.find(rects_filled(&svg, palette20()[0])[0]).unwrap();
        assert!(svg.find(rects_filled(&svg, style.outline)[0]).unwrap() < first_module);
        // The window reaches East to the outline, x = -1..=12.
        let band = rects_filled(&svg, style.ground)[0];
        assert_eq!(attr(band, "width"), 14 * 20 + 1);
        // The outline's bottom run lies on y = 0, straddling the ground line.
        let bottom = rects_filled(&svg, style.outline)
            .into_iter()
            .find(|r| attr(r, "width") == 2 * 20 + 2)
            .unwrap();
        assert_eq!(attr(bottom, "y") + 1, attr(band, "y"));
        // Without a tint, only the line.
        let bare = Style {
            outline_fill: None,
            ..style.clone()
        };
        let svg = film_strip_svg(&walker(), &bare).unwrap();
        assert!(rects_filled(&svg, tint).is_empty());
        assert_eq!(rects_filled(&svg, style.outline).len(), 6 * rows);
        // The PNG shows the scenery's colours too.
        let rgb = bitmap(&walker(), &style);
        for c in [style.obstacle, style.obstacle_hatch, style.outline, tint] {
            let px = [c.0, c.1, c.2];
            assert!(rgb.chunks(3).any(|p| p == px), "{c:?} in the bitmap");
        }
    }

    #[test]
    fn png_is_written_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("strip.png");
        film_strip_png(&[square(0, 0), square(3, 1)], &Style::default(), &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let bad = dir.path().join("bad.png");
        assert!(film_strip_png(&[], &Style::default(), &bad).is_err());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["strip.png"]);
    }
}
