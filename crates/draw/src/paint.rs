//! Drawing one frame's world (lattice, scenery, ground, modules) and the x
//! axis. Painter's order: grid, start mark, obstacles, ground, outline,
//! modules, numbers.

use crate::font;
use crate::placement::Placement;
use crate::scenery::{Run, Visible};
use crate::style::ink_on;
use crate::{DrawError, Frame, Style};
use plotters::coord::Shift;
use plotters::element::{DashedPathElement, PathElement, Rectangle, Text};
use plotters::prelude::{DrawingArea, DrawingBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::Color;
use srmr_lattice::Cell;

pub(crate) type Area<DB> = DrawingArea<DB, Shift>;

/// Draws `frame` in `p` among the `scenery`; `start_x` is the lattice line
/// of the start mark.
pub(crate) fn world<DB: DrawingBackend>(
    area: &Area<DB>,
    p: &Placement,
    frame: &Frame,
    start_x: i32,
    scenery: &Visible,
    style: &Style,
) -> Result<(), DrawError> {
    grid(area, p, style)?;
    if let Some(colour) = style.start_mark {
        let x = p.x(start_x);
        let dash = (p.cell / 3).max(2);
        let line = DashedPathElement::new(
            [(x, p.top), (x, p.y(0))],
            dash,
            dash / 2 + 1,
            colour.stroke_width(1),
        );
        area.draw(&line).map_err(DrawError::backend)?;
    }
    obstacles(area, p, &scenery.obstacles, style)?;
    ground(area, p, style)?;
    outline(area, p, scenery, style)?;
    modules(area, p, frame, style)
}

/// Light lattice lines above the ground, as two zig-zag polylines (one for
/// each direction) so an SVG holds two elements instead of one per line.
fn grid<DB: DrawingBackend>(
    area: &Area<DB>,
    p: &Placement,
    style: &Style,
) -> Result<(), DrawError> {
    let w = p.window;
    let (left, right, top, floor) = (p.left, p.right(), p.top, p.y(0));
    let mut vertical = Vec::new();
    for (i, x) in (w.x_min..=w.x_max + 1).enumerate() {
        let (a, b) = if i % 2 == 0 {
            (top, floor)
        } else {
            (floor, top)
        };
        vertical.extend([(p.x(x), a), (p.x(x), b)]);
    }
    let mut horizontal = Vec::new();
    for (i, y) in (0..=w.y_max + 1).enumerate() {
        let (a, b) = if i % 2 == 0 {
            (left, right)
        } else {
            (right, left)
        };
        horizontal.extend([(a, p.y(y)), (b, p.y(y))]);
    }
    for line in [vertical, horizontal] {
        area.draw(&PathElement::new(line, style.grid))
            .map_err(DrawError::backend)?;
    }
    Ok(())
}

/// The ground row `y = -1`: a grey band, diagonal hatching, a dark top line.
fn ground<DB: DrawingBackend>(
    area: &Area<DB>,
    p: &Placement,
    style: &Style,
) -> Result<(), DrawError> {
    let (left, right, top, bottom) = (p.left, p.right(), p.y(0), p.bottom());
    let band = Rectangle::new(
        [(left, top), (right + 1, bottom + 1)],
        style.ground.filled(),
    );
    area.draw(&band).map_err(DrawError::backend)?;
    let spacing = hatch_spacing(p);
    let first = left - (bottom - top) + spacing;
    let hatch = hatching((left, right, top, bottom), first, spacing);
    area.draw(&PathElement::new(hatch, style.ground_hatch))
        .map_err(DrawError::backend)?;
    // Two pixels straddling y = 0, so the ground's surface is unmistakable.
    let surface = Rectangle::new(
        [(left, top - 1), (right + 1, top + 1)],
        style.ground_line.filled(),
    );
    area.draw(&surface).map_err(DrawError::backend)
}

/// Pixels between hatching lines, in the ground and in obstacles.
fn hatch_spacing(p: &Placement) -> i32 {
    (p.cell * 3 / 10).max(4)
}

/// Every obstacle cell as a light square with `/` hatching (in phase with
/// the ground's, so the lines run on across neighbouring cells) inside a
/// dark line along the lattice lines. The hatching's joins run along the
/// cell's edges, under that line.
fn obstacles<DB: DrawingBackend>(
    area: &Area<DB>,
    p: &Placement,
    cells: &[Cell],
    style: &Style,
) -> Result<(), DrawError> {
    let spacing = hatch_spacing(p);
    // The ground's diagonals are the pixels with x + y ≡ phase (mod spacing).
    let phase = p.left + p.bottom() - p.cell + spacing;
    for c in cells {
        let (left, right, top, bottom) = (p.x(c.x), p.x(c.x + 1), p.y(c.y + 1), p.y(c.y));
        let fill = Rectangle::new(
            [(left, top), (right + 1, bottom + 1)],
            style.obstacle.filled(),
        );
        area.draw(&fill).map_err(DrawError::backend)?;
        if p.cell >= 6 {
            // The first diagonal past the box's bottom-left corner, in phase.
            let after = left - (bottom - top) + 1;
            let first = after + (phase - after - bottom).rem_euclid(spacing);
            let hatch = hatching((left, right, top, bottom), first, spacing);
            area.draw(&PathElement::new(hatch, style.obstacle_hatch))
                .map_err(DrawError::backend)?;
        }
        let border = Rectangle::new([(left, top), (right, bottom)], style.obstacle_border);
        area.draw(&border).map_err(DrawError::backend)?;
    }
    Ok(())
}

/// The outlined cells: a tint inside each cell's lattice lines, then a line
/// (2 px, 1 px in cells under 6 px) straddling the region's boundary, which
/// modules in the cells leave visible in their gaps.
fn outline<DB: DrawingBackend>(
    area: &Area<DB>,
    p: &Placement,
    scenery: &Visible,
    style: &Style,
) -> Result<(), DrawError> {
    if let (Some(tint), true) = (style.outline_fill, p.cell >= 3) {
        for c in &scenery.outline {
            let inner = [(p.x(c.x) + 1, p.y(c.y + 1) + 1), (p.x(c.x + 1), p.y(c.y))];
            area.draw(&Rectangle::new(inner, tint.filled()))
                .map_err(DrawError::backend)?;
        }
    }
    // Pixels the line reaches before and after the lattice line.
    let (before, after) = if p.cell >= 6 { (1, 1) } else { (0, 1) };
    let colour = style.outline.filled();
    let line = |corners| area.draw(&Rectangle::new(corners, colour));
    for &Run { at, from, to } in &scenery.horizontal {
        let y = p.y(at);
        line([
            (p.x(from) - before, y - before),
            (p.x(to) + after, y + after),
        ])
        .map_err(DrawError::backend)?;
    }
    for &Run { at, from, to } in &scenery.vertical {
        let x = p.x(at);
        line([
            (x - before, p.y(to) - before),
            (x + after, p.y(from) + after),
        ])
        .map_err(DrawError::backend)?;
    }
    Ok(())
}

/// One polyline of "/" hatching inside the box, its first diagonal meeting
/// the bottom edge's line at `x = first` (past `left - height`), the next
/// ones every `spacing` pixels East. Successive diagonals are run up, down,
/// up... and joined along the box's edges, so the joins vanish into the
/// box's outline.
fn hatching(
    (left, right, top, bottom): (i32, i32, i32, i32),
    first: i32,
    spacing: i32,
) -> Vec<(i32, i32)> {
    let h = bottom - top;
    let mut points = Vec::new();
    let mut a = first; // x where the diagonal meets the bottom edge
    let mut up = true;
    while a < right {
        // The diagonal is (a + t, bottom - t) for t in 0..=h, clipped to [left, right].
        let (t0, t1) = ((left - a).max(0), (right - a).min(h));
        let low = (a + t0, bottom - t0);
        let high = (a + t1, bottom - t1);
        let (first, last) = if up { (low, high) } else { (high, low) };
        if let Some(&prev) = points.last() {
            // Turn the corner when the join runs from one edge onto the next.
            let (px, py): (i32, i32) = prev;
            if up && py != bottom && first.1 == bottom && px == left {
                points.push((left, bottom));
            } else if !up && py == top && first.0 == right && first.1 != top {
                points.push((right, top));
            }
        }
        points.extend([first, last]);
        up = !up;
        a += spacing;
    }
    points
}

/// Every module as a bordered square, inset by half the gap on each side.
fn modules<DB: DrawingBackend>(
    area: &Area<DB>,
    p: &Placement,
    frame: &Frame,
    style: &Style,
) -> Result<(), DrawError> {
    let c = p.cell;
    let gap = if c >= 8 {
        (style.gap_px as i32).min(c / 4)
    } else {
        0
    };
    let border = if c >= 6 {
        (style.border_px as i32).min(c / 4)
    } else {
        0
    };
    for (i, &cell) in frame.cells.iter().enumerate() {
        // Inside the lattice lines (+1), then half the gap on each side.
        let (x0, y0) = (p.x(cell.x) + 1 + gap / 2, p.y(cell.y + 1) + 1 + gap / 2);
        let (x1, y1) = (p.x(cell.x + 1) - gap / 2, p.y(cell.y) - gap / 2);
        let fill = style.module_colour(i);
        if border > 0 {
            let outline = Rectangle::new([(x0, y0), (x1, y1)], style.border.filled());
            area.draw(&outline).map_err(DrawError::backend)?;
        }
        let inner = [(x0 + border, y0 + border), (x1 - border, y1 - border)];
        area.draw(&Rectangle::new(inner, fill.filled()))
            .map_err(DrawError::backend)?;
        let em = number_px(c, i);
        if style.number_modules && em >= MIN_NUMBER_PX {
            let centre = ((x0 + x1) / 2, font::centred_y((y0 + y1) / 2, em));
            let ink = font::text(em, ink_on(fill), Pos::new(HPos::Center, VPos::Center));
            area.draw(&Text::new(i.to_string(), centre, ink))
                .map_err(DrawError::backend)?;
        }
    }
    Ok(())
}

/// Smaller digits are noise, not labels.
const MIN_NUMBER_PX: f64 = 6.0;

/// Em size of module `i`'s number: 0.45 cell, smaller when its digits
/// (about 0.64 em wide each in DejaVu Sans) would fill over 2/3 of the cell.
fn number_px(cell: i32, i: usize) -> f64 {
    let digits = i.checked_ilog10().unwrap_or(0) as f64 + 1.0;
    (cell as f64 * 0.45)
        .min(cell as f64 * 0.67 / (0.64 * digits))
        .round()
}

/// Axis numbers under a window: which x get a tick, and how tall the band is.
pub(crate) struct Axis {
    pub stride: i32,
    pub em_px: f64,
}

impl Axis {
    /// The smallest stride of 1, 2, 5, 10, 20, 50... whose labels do not touch.
    pub fn plan(p_cell: i32, x_min: i32, x_max: i32, style: &Style) -> Result<Axis, DrawError> {
        let em_px = (style.font_px as f64 * 0.8).round().max(1.0);
        let widest = font::measure(&x_min.to_string(), em_px)?
            .0
            .max(font::measure(&x_max.to_string(), em_px)?.0);
        let need = widest + em_px as i64;
        let (mut stride, mut k) = (1_i64, 0_u32);
        while stride * (p_cell as i64) < need {
            k += 1;
            stride = [1, 2, 5][k as usize % 3] * 10_i64.pow(k / 3);
        }
        Ok(Axis {
            stride: stride as i32,
            em_px,
        })
    }

    /// Height of the band under the window: tick, gap, digits, gap.
    pub fn height(&self) -> i64 {
        4 + 2 + (self.em_px * 1.2).ceil() as i64 + 2
    }

    /// Ticks at the centres of cells whose `x` is a multiple of the stride.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        p: &Placement,
        style: &Style,
    ) -> Result<(), DrawError> {
        let y = p.bottom();
        let (x_min, stride) = (p.window.x_min as i64, self.stride as i64);
        let first = x_min.div_euclid(stride) * stride;
        let label = font::text(self.em_px, style.text, Pos::new(HPos::Center, VPos::Top));
        for x in (first..=p.window.x_max as i64).step_by(stride as usize) {
            if x < x_min {
                continue;
            }
            let x = x as i32;
            let cx = p.x(x) + p.cell / 2;
            let tick = PathElement::new([(cx, y), (cx, y + 4)], style.ground_line);
            area.draw(&tick).map_err(DrawError::backend)?;
            area.draw(&Text::new(x.to_string(), (cx, y + 6), label.clone()))
                .map_err(DrawError::backend)?;
        }
        Ok(())
    }
}
