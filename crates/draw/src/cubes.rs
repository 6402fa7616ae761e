//! Robots of sliding cubes (`docs/cubes.md`) as SVG film strips: frames
//! stacked, each a cabinet view (East to the right, up up, depth `+y` to the upper
//! right), cubes drawn back to front so that faces hidden by nearer cubes
//! are painted over; modules coloured as in 2D, obstacles grey.

use crate::Style;
use plotters::style::RGBColor;
use std::fmt::Write as _;

/// One frame: the step, and the module cells `[x, y, z]` in module order.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeFrame {
    pub step: usize,
    pub cells: Vec<[i32; 3]>,
}

/// Depth's share of a cell side, on screen.
const DEPTH: f64 = 0.5;
/// Gap between frames, in cell sides.
const GAP: f64 = 1.5;

fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

fn shade(c: RGBColor, f: f64) -> RGBColor {
    let s = |v: u8| (v as f64 * f).round().clamp(0.0, 255.0) as u8;
    let up = |v: u8| {
        (v as f64 + (255.0 - v as f64) * (f - 1.0))
            .round()
            .clamp(0.0, 255.0) as u8
    };
    if f >= 1.0 {
        RGBColor(up(c.0), up(c.1), up(c.2))
    } else {
        RGBColor(s(c.0), s(c.1), s(c.2))
    }
}

/// The frames stacked as SVG, among `obstacles`, each labelled `t = step`.
pub fn cube_strip_svg(frames: &[CubeFrame], obstacles: &[[i32; 3]], style: &Style) -> String {
    let s = style.cell_px.max(4) as f64;
    let all = || frames.iter().flat_map(|f| f.cells.iter()).chain(obstacles);
    let lo = |k: usize| all().map(|c| c[k]).min().unwrap_or(0);
    let hi = |k: usize| all().map(|c| c[k]).max().unwrap_or(0);
    let (x0, x1, y0, y1, z1) = (lo(0), hi(0), lo(1), hi(1), hi(2).max(0));
    // One frame's extent on screen, in cell sides.
    let depth = (y1 - y0 + 1) as f64 * DEPTH;
    let fw = (x1 - x0 + 1) as f64 + depth;
    let fh = (z1 + 1) as f64 + depth;
    // Frames stacked, each a row with its `t = step` label on the left, as
    // the 2D film strips are.
    let label = style.font_px as f64 * 4.0;
    let row = (fh + GAP) * s;
    let (w, h) = (label + (fw + GAP) * s, frames.len() as f64 * row + GAP * s);
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}"><rect width="100%" height="100%" fill="{}"/>"#,
        hex(style.background)
    );
    for (k, frame) in frames.iter().enumerate() {
        let ox = label;
        let base = GAP * s + k as f64 * row + fh * s;
        // Screen point of lattice corner (x, y, z).
        let at = |x: f64, y: f64, z: f64| {
            (
                ox + (x - x0 as f64 + (y - y0 as f64) * DEPTH) * s,
                base - (z + (y - y0 as f64) * DEPTH) * s,
            )
        };
        let _ = write!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-family="DejaVu Sans, sans-serif" font-size="{}" fill="{}">t = {}</text>"#,
            style.font_px as f64 * 0.5,
            base - fh * s / 2.0 + style.font_px as f64 * 0.35,
            style.font_px,
            hex(style.text),
            frame.step
        );
        // The ground: the floor's outline under the frame.
        let floor = [
            at(x0 as f64, y0 as f64, 0.0),
            at(x1 as f64 + 1.0, y0 as f64, 0.0),
            at(x1 as f64 + 1.0, y1 as f64 + 1.0, 0.0),
            at(x0 as f64, y1 as f64 + 1.0, 0.0),
        ];
        polygon(&mut svg, &floor, style.ground, style.ground);
        let mut cubes: Vec<([i32; 3], RGBColor)> = obstacles
            .iter()
            .map(|&c| (c, RGBColor(0x9a, 0x9a, 0x9a)))
            .chain(
                frame
                    .cells
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| (c, style.palette[i % style.palette.len()])),
            )
            .collect();
        // Back to front: far (large y) first, then low, then West.
        cubes.sort_by_key(|(c, _)| (-c[1], c[2], c[0]));
        for ([x, y, z], colour) in cubes {
            let (x, y, z) = (x as f64, y as f64, z as f64);
            let front = [
                at(x, y, z),
                at(x + 1.0, y, z),
                at(x + 1.0, y, z + 1.0),
                at(x, y, z + 1.0),
            ];
            let top = [
                at(x, y, z + 1.0),
                at(x + 1.0, y, z + 1.0),
                at(x + 1.0, y + 1.0, z + 1.0),
                at(x, y + 1.0, z + 1.0),
            ];
            let right = [
                at(x + 1.0, y, z),
                at(x + 1.0, y + 1.0, z),
                at(x + 1.0, y + 1.0, z + 1.0),
                at(x + 1.0, y, z + 1.0),
            ];
            polygon(&mut svg, &right, shade(colour, 0.7), style.border);
            polygon(&mut svg, &top, shade(colour, 1.35), style.border);
            polygon(&mut svg, &front, colour, style.border);
        }
    }
    svg.push_str("</svg>\n");
    svg
}

fn polygon(svg: &mut String, points: &[(f64, f64)], fill: RGBColor, stroke: RGBColor) {
    let pts: Vec<String> = points
        .iter()
        .map(|(x, y)| format!("{x:.1},{y:.1}"))
        .collect();
    let _ = write!(
        svg,
        r#"<polygon points="{}" fill="{}" stroke="{}" stroke-width="1"/>"#,
        pts.join(" "),
        hex(fill),
        hex(stroke)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_cube_is_three_faces_drawn_back_to_front() {
        let frames = [CubeFrame {
            step: 0,
            cells: vec![[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
        }];
        let svg = cube_strip_svg(&frames, &[[3, 0, 0]], &Style::default());
        assert_eq!(
            svg.matches("<polygon").count(),
            1 + 5 * 3,
            "floor and 5 cubes"
        );
        assert!(svg.contains("t = 0"));
        // The cube behind (y = 1) is painted before the one in front.
        let first = Style::default().palette[2];
        let behind = svg.find(&hex(first)).unwrap();
        let front = svg.find(&hex(Style::default().palette[0])).unwrap();
        assert!(behind < front);
    }
}
