//! The look of the pictures: sizes, colours and what to show.

use crate::{DrawError, Scenery};
use plotters::style::RGBColor;

/// Style knobs. Every field is public; change a few with
/// `Style { number_modules: true, ..Style::default() }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Side of a lattice cell in pixels. Default 20. Shrunk, never grown,
    /// when the picture would be wider than [`Style::max_width_px`].
    pub cell_px: u32,
    /// Empty pixels between neighbouring modules, so each square reads as a
    /// separate module. Default 2. Dropped when cells are under 8 px.
    pub gap_px: u32,
    /// Width of the dark border around each module. Default 1. Dropped when
    /// cells are under 6 px.
    pub border_px: u32,
    /// Module border colour. Default near-black `#333333`.
    pub border: RGBColor,
    /// Module `i` is filled with `palette[i % palette.len()]`, the same in
    /// every frame so a reader can follow a module. Default: [`palette20`].
    pub palette: Vec<RGBColor>,
    /// Write each module's index in its square. Default false. Skipped when
    /// the digits would be under 6 px (cells under about 14 px).
    pub number_modules: bool,
    /// Em size of the `t = <step>` labels in pixels (the SVG `font-size`).
    /// Default 16. Axis numbers use 80 % of it.
    pub font_px: u32,
    /// Show numbered ticks for `x` (cell centres) under the picture. Default true.
    pub axis: bool,
    /// Dashed vertical line at the first frame's West edge of the robot,
    /// so progress East can be read off every frame. Default `Some(#6f8fb0)`.
    pub start_mark: Option<RGBColor>,
    /// Page colour. Default white.
    pub background: RGBColor,
    /// Lattice lines above the ground. Default light grey `#e3e3e3`.
    pub grid: RGBColor,
    /// Ground band (`y < 0`) fill. Default `#d4d4d4`.
    pub ground: RGBColor,
    /// Ground hatching. Default `#8a8a8a`.
    pub ground_hatch: RGBColor,
    /// The 2-px line on top of the ground (`y = 0`). Default `#303030`.
    pub ground_line: RGBColor,
    /// Text colour. Default black.
    pub text: RGBColor,
    /// Cap on the picture width in pixels; cells shrink to respect it.
    /// Default 1600.
    pub max_width_px: u32,
    /// Obstacles and outlined cells to draw with the robot in film strips
    /// and animations (rule and curve pictures ignore it). Default empty:
    /// flat ground, and pictures exactly as without scenery.
    pub scenery: Scenery,
    /// Obstacle cells at most this many cells West, East or North of the
    /// robot's bounding box (over all frames) widen the window to show
    /// them; farther ones are left out, so a long terrain does not make a
    /// long picture. Default 4.
    pub obstacle_reach: u32,
    /// The same for outline cells. Default 64: a goal or target shape is
    /// shown whole unless it is far from everything the robot does.
    pub outline_reach: u32,
    /// Obstacle fill. Default `#c4c4c4`.
    pub obstacle: RGBColor,
    /// Obstacle hatching, `/` lines continuing the ground's. Default `#707070`.
    pub obstacle_hatch: RGBColor,
    /// The line around each obstacle cell. Default `#404040`.
    pub obstacle_border: RGBColor,
    /// The 2-px line around the outlined region. Default crimson `#c2185b`.
    pub outline: RGBColor,
    /// Tint of the outlined cells (inside the lattice lines), or none.
    /// Default `Some(#f8e1ea)`.
    pub outline_fill: Option<RGBColor>,
}

impl Default for Style {
    fn default() -> Style {
        Style {
            cell_px: 20,
            gap_px: 2,
            border_px: 1,
            border: RGBColor(0x33, 0x33, 0x33),
            palette: palette20(),
            number_modules: false,
            font_px: 16,
            axis: true,
            start_mark: Some(RGBColor(0x6f, 0x8f, 0xb0)),
            background: RGBColor(255, 255, 255),
            grid: RGBColor(0xe3, 0xe3, 0xe3),
            ground: RGBColor(0xd4, 0xd4, 0xd4),
            ground_hatch: RGBColor(0x8a, 0x8a, 0x8a),
            ground_line: RGBColor(0x30, 0x30, 0x30),
            text: RGBColor(0, 0, 0),
            max_width_px: 1600,
            scenery: Scenery::default(),
            obstacle_reach: 4,
            outline_reach: 64,
            obstacle: RGBColor(0xc4, 0xc4, 0xc4),
            obstacle_hatch: RGBColor(0x70, 0x70, 0x70),
            obstacle_border: RGBColor(0x40, 0x40, 0x40),
            outline: RGBColor(0xc2, 0x18, 0x5b),
            outline_fill: Some(RGBColor(0xf8, 0xe1, 0xea)),
        }
    }
}

impl Style {
    /// Rejects values that would make an empty or broken picture.
    pub(crate) fn check(&self) -> Result<(), DrawError> {
        if self.cell_px == 0 {
            return Err(DrawError::InvalidStyle("cell_px must be at least 1"));
        }
        if self.palette.is_empty() {
            return Err(DrawError::InvalidStyle(
                "palette must have at least one colour",
            ));
        }
        if self.font_px == 0 || self.font_px > 200 {
            return Err(DrawError::InvalidStyle("font_px must be in 1..=200"));
        }
        if self.max_width_px == 0 {
            return Err(DrawError::InvalidStyle("max_width_px must be at least 1"));
        }
        Ok(())
    }

    /// Fill colour of module `i`.
    pub(crate) fn module_colour(&self, i: usize) -> RGBColor {
        self.palette[i % self.palette.len()]
    }
}

/// Twenty distinct colours: the D3 / matplotlib "category 10" set, then ten
/// lighter or darker ones of other hues, so a 15-module robot repeats none.
pub fn palette20() -> Vec<RGBColor> {
    [
        0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22,
        0x17becf, 0x393b79, 0x98df8a, 0xff9896, 0xc5b0d5, 0x8c6d31, 0x9edae5, 0xe7ba52, 0x637939,
        0x7b4173, 0xf7b6d2,
    ]
    .into_iter()
    .map(|c: u32| RGBColor((c >> 16) as u8, (c >> 8) as u8, c as u8))
    .collect()
}

/// Black or white, whichever reads better on `fill` (for module numbers).
pub(crate) fn ink_on(fill: RGBColor) -> RGBColor {
    let RGBColor(r, g, b) = fill;
    // Rec. 709 luma; 140 splits the palette above sensibly.
    let luma = 0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64;
    if luma > 140.0 {
        RGBColor(0, 0, 0)
    } else {
        RGBColor(255, 255, 255)
    }
}
