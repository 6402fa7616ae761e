//! Learning curves the way the paper draws them (its figures 6, 7, 10...):
//! one line per series, standard-error bars at a few episodes, labelled
//! axes with ticks, a legend inside the plot and a title on top.
//!
//! Series differ in colour ([`Style::palette`]), in dash pattern (solid,
//! dashed, dotted, dash-dot) and in the marker drawn at each error bar
//! (circle, square, triangle, diamond, inverted triangle), so they stay
//! apart in greyscale print. Where error bars of different series at the
//! same x would overlap, they are spread [`DODGE_PX`] apart so that none
//! hides another (the only place where x is off, by a few pixels). The legend goes in the corner of the plot (lower
//! right first) that covers the fewest drawn points, on a
//! semi-transparent white box.
//!
//! Non-finite values are left out (a NaN point breaks its line, as in
//! matplotlib); the axes cover every finite point and error-bar end, the x
//! axis rounded out to whole ticks (and a few pixels more, so markers at
//! the ends are whole), the y axis with a 4 % margin.

use crate::paint::Area;
use crate::placement::dimensions;
use crate::strip::BITMAP_AREA_LIMIT;
use crate::{font, output, DrawError, Style};
use plotters::element::{Circle, PathElement, Polygon, Rectangle, Text};
use plotters::prelude::{DrawingBackend, IntoDrawingArea, SVGBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, FontTransform, RGBColor};
use std::path::Path;

/// A learning-curve figure: what [`learning_curves_svg`] draws.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CurveFigure {
    /// Above the plot; empty for none.
    pub title: String,
    /// Under the x axis, e.g. `episode`; empty for none.
    pub x_label: String,
    /// Left of the y axis, turned upright, e.g. `reward (mean displacement, cells)`.
    pub y_label: String,
    /// Drawn in order: the first series is the first colour, solid, circles.
    pub series: Vec<Series>,
    /// Vertical dashed lines at `x`, labelled at the top (a change during
    /// a trial, say).
    pub marks: Vec<(f64, String)>,
}

/// One learning curve.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Its legend entry.
    pub name: String,
    /// `(x, mean)` joined by a line, in the given order.
    pub points: Vec<(f64, f64)>,
    /// `(x, mean, standard error)`: a bar from `mean - se` to `mean + se`
    /// with a marker at `mean`; usually every 1,000 episodes.
    pub error_bars: Vec<(f64, f64, f64)>,
}

/// Picture size in pixels, both outputs.
pub const CURVE_SIZE: (u32, u32) = (720, 440);
/// Horizontal pixels between the error bars of series at the same x that
/// would otherwise overlap.
pub const DODGE_PX: f64 = 8.0;

/// Curve line width; error bars are 1 px.
const LINE_PX: u32 = 2;
/// Half the width of an error bar's caps.
const CAP_PX: f64 = 4.0;
/// Marker half-size.
const MARKER_PX: f64 = 4.0;
/// On/off lengths in pixels, series `i` taking `DASHES[i % 4]` (empty: solid).
const DASHES: [&[f64]; 4] = [&[], &[9.0, 5.0], &[2.0, 4.0], &[10.0, 4.0, 2.0, 4.0]];
/// The plot frame, axis ticks and tick labels.
const AXIS: RGBColor = RGBColor(0x44, 0x44, 0x44);
/// The legend box border.
const LEGEND_BORDER: RGBColor = RGBColor(0xaa, 0xaa, 0xaa);
/// Gridlines: a little darker than the robot pictures' lattice lines.
const GRID: RGBColor = RGBColor(0xe4, 0xe4, 0xe4);

/// The figure as SVG text ([`CURVE_SIZE`] pixels). Text sizes follow
/// [`Style::font_px`] (title at it, axis labels at 87.5 %, tick labels and
/// legend at 80 %); colours come from [`Style::palette`], [`Style::text`]
/// and [`Style::background`]; the other style knobs are for robots.
pub fn learning_curves_svg(fig: &CurveFigure, style: &Style) -> Result<String, DrawError> {
    let plan = Plan::new(fig, style)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, plan.size).into_drawing_area();
        plan.draw(&root, fig, style)?;
        root.present().map_err(DrawError::backend)?;
    }
    Ok(svg)
}

/// The same picture as [`learning_curves_svg`], as a PNG file at `path`
/// (written whole or not at all) with the bundled DejaVu Sans.
pub fn learning_curves_png(fig: &CurveFigure, style: &Style, path: &Path) -> Result<(), DrawError> {
    let plan = Plan::new(fig, style)?;
    dimensions(
        plan.size.0 as i64,
        plan.size.1 as i64,
        i64::MAX,
        BITMAP_AREA_LIMIT,
    )?;
    output::png(path, plan.size, |root| plan.draw(root, fig, style))
}

/// An axis: its data range, where it lands in pixels, and its ticks.
#[derive(Clone, Debug, PartialEq)]
struct Scale {
    lo: f64,
    hi: f64,
    /// Pixel of `lo` and of `hi` (for y, `from` is the bottom).
    from: f64,
    to: f64,
    ticks: Vec<f64>,
    decimals: usize,
}

impl Scale {
    fn px(&self, v: f64) -> f64 {
        self.from + (v - self.lo) / (self.hi - self.lo) * (self.to - self.from)
    }

    fn label(&self, v: f64) -> String {
        let s = format!("{:.*}", self.decimals, v);
        // No "-0" or "-0.0" next to zero.
        match s
            .trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            true => s.trim_start_matches('-').to_string(),
            false => s,
        }
    }
}

/// A "nice" tick step (1, 2, 2.5 or 5 × 10^k) nearest (in ratio) to
/// `target` intervals over `span`, and the decimals its labels need.
fn nice_step(span: f64, target: f64) -> (f64, usize) {
    let raw = span / target;
    let k = raw.log10().floor() as i32;
    // m × 10^k, dividing for negative k so 0.2 is 2 / 10, not 2 × 0.1.
    let scaled = |m: f64| match k >= 0 {
        true => m * 10f64.powi(k),
        false => m / 10f64.powi(-k),
    };
    let (m, extra) = [(1.0, 0), (2.0, 0), (2.5, 1), (5.0, 0), (10.0, 0)]
        .into_iter()
        .min_by(|a, b| {
            let off = |m: f64| (scaled(m) / raw).ln().abs();
            off(a.0).total_cmp(&off(b.0))
        })
        .expect("five candidates");
    let step = scaled(m);
    let decimals = ((-step.log10().floor()).max(0.0) as usize + extra).min(12);
    // 2.5 × 10^k with k ≥ 1 is a whole number: no decimals.
    let decimals = if step.fract() == 0.0 { 0 } else { decimals };
    (step, decimals)
}

/// Multiples of `step` in `lo ..= hi` (with a little slack for rounding).
fn ticks_in(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// The range of finite values, or `None`.
fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens an empty range so it can be drawn.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, hi + d)
    }
}

fn check_span(lo: f64, hi: f64, axis: &str) -> Result<(), DrawError> {
    if (hi - lo).is_finite() {
        Ok(())
    } else {
        Err(DrawError::TooLarge(format!(
            "{axis} values from {lo} to {hi} span more than an f64 holds"
        )))
    }
}

/// Where everything goes, worked out before drawing.
struct Plan {
    size: (u32, u32),
    x: Scale,
    y: Scale,
    em_title: f64,
    em_axis: f64,
    em_small: f64,
    /// Plot area edges in pixels.
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
}

const PAD: f64 = 10.0;
/// Pixels between the x range's ends and the plot frame.
const X_INSET: f64 = 8.0;
const TICK_PX: f64 = 5.0;

impl Plan {
    fn new(fig: &CurveFigure, style: &Style) -> Result<Plan, DrawError> {
        style.check()?;
        font::ensure_registered()?;
        let em = style.font_px as f64;
        let (em_title, em_axis, em_small) = (em, (em * 0.875).round(), (em * 0.8).round());
        let (w, h) = (CURVE_SIZE.0 as f64, CURVE_SIZE.1 as f64);

        let xs = fig.series.iter().flat_map(|s| {
            let p = s.points.iter().filter(|p| p.1.is_finite()).map(|p| p.0);
            let b = s.error_bars.iter().filter(|b| b.1.is_finite()).map(|b| b.0);
            p.chain(b)
        });
        let marks = fig.marks.iter().map(|m| m.0).filter(|x| x.is_finite());
        let (x_lo, x_hi) = finite_range(xs.chain(marks)).unwrap_or((0.0, 1.0));
        let ys = fig.series.iter().flat_map(|s| {
            let p = s.points.iter().filter(|p| p.0.is_finite()).map(|p| p.1);
            let b = s
                .error_bars
                .iter()
                .filter(|b| b.0.is_finite() && b.1.is_finite());
            let se = |b: &(f64, f64, f64)| if b.2.is_finite() { b.2.abs() } else { 0.0 };
            let b = b.flat_map(move |b| [b.1 - se(b), b.1 + se(b)]);
            p.chain(b)
        });
        let (y_lo, y_hi) = finite_range(ys).unwrap_or((0.0, 1.0));
        check_span(x_lo, x_hi, "x")?;
        check_span(y_lo, y_hi, "y")?;

        // x: rounded out to whole ticks (0 ..= 10000 for episodes 10 ..= 10000).
        let (x_lo, x_hi) = widen(x_lo, x_hi);
        let (x_step, x_dec) = nice_step(x_hi - x_lo, 5.0);
        let x_lo = (x_lo / x_step + 1e-9).floor() * x_step;
        let x_hi = (x_hi / x_step - 1e-9).ceil() * x_step;
        // y: a 4 % margin, ticks inside.
        let (y_lo, y_hi) = widen(y_lo, y_hi);
        let margin = (y_hi - y_lo) * 0.04;
        let (y_lo, y_hi) = (y_lo - margin, y_hi + margin);
        let (y_step, y_dec) = nice_step(y_hi - y_lo, 5.0);
        let mut y = Scale {
            lo: y_lo,
            hi: y_hi,
            from: 0.0,
            to: 0.0,
            ticks: ticks_in(y_lo, y_hi, y_step),
            decimals: y_dec,
        };
        let mut x = Scale {
            lo: x_lo,
            hi: x_hi,
            from: 0.0,
            to: 0.0,
            ticks: ticks_in(x_lo, x_hi, x_step),
            decimals: x_dec,
        };

        let line_h = |em: f64| (em * 1.25).ceil();
        let title_h = match fig.title.is_empty() {
            true => 0.0,
            false => line_h(em_title) + 6.0,
        };
        let y_label_w = match fig.y_label.is_empty() {
            true => 0.0,
            false => line_h(em_axis) + 4.0,
        };
        let x_label_h = match fig.x_label.is_empty() {
            true => 0.0,
            false => line_h(em_axis) + 2.0,
        };
        let mut tick_w: f64 = 0.0;
        for &t in &y.ticks {
            tick_w = tick_w.max(font::measure(&y.label(t), em_small)?.0 as f64);
        }
        let last_x = x.ticks.last().map_or(0.0, |&t| {
            font::measure(&x.label(t), em_small).map_or(0.0, |m| m.0 as f64)
        });
        let left = PAD + y_label_w + tick_w + TICK_PX + 4.0;
        // The last x tick label is centred on the right edge: leave it room.
        let right = w - PAD - (last_x / 2.0 - X_INSET).max(4.0);
        let top = PAD + title_h + 4.0;
        let bottom = h - PAD - x_label_h - line_h(em_small) - TICK_PX - 2.0;
        if right - left < 40.0 || bottom - top < 40.0 {
            return Err(DrawError::InvalidStyle(
                "font_px leaves no room for the plot",
            ));
        }
        // Data stop short of the frame, so end markers are whole.
        x.from = left + X_INSET;
        x.to = right - X_INSET;
        y.from = bottom;
        y.to = top;
        Ok(Plan {
            size: CURVE_SIZE,
            x,
            y,
            em_title,
            em_axis,
            em_small,
            left,
            right,
            top,
            bottom,
        })
    }

    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (self.x.px(x), self.y.px(y))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        fig: &CurveFigure,
        style: &Style,
    ) -> Result<(), DrawError> {
        let err = DrawError::backend;
        root.fill(&style.background).map_err(err)?;
        self.grid_and_axes(root, fig, style)?;
        let label = font::text(self.em_small, style.text, Pos::new(HPos::Left, VPos::Top));
        for (x, name) in fig.marks.iter().filter(|m| m.0.is_finite()) {
            let px = self.x.px(*x);
            let line = [(px, self.top), (px, self.bottom)];
            for dash in dashes(&line, &[4.0, 4.0]) {
                let path: Vec<(i32, i32)> = dash.iter().map(|&p| round(p)).collect();
                root.draw(&PathElement::new(path, AXIS.stroke_width(1)))
                    .map_err(err)?;
            }
            root.draw(&Text::new(
                name.clone(),
                round((px + 3.0, self.top + 2.0)),
                label.clone(),
            ))
            .map_err(err)?;
        }

        let mut drawn: Vec<(f64, f64)> = Vec::new();
        for (i, s) in fig.series.iter().enumerate() {
            let colour = colour(style, i);
            for run in self.runs(&s.points) {
                densify(&run, &mut drawn);
                for dash in dashes(&run, DASHES[i % DASHES.len()]) {
                    let path: Vec<(i32, i32)> = dash.iter().map(|&p| round(p)).collect();
                    root.draw(&PathElement::new(path, colour.stroke_width(LINE_PX)))
                        .map_err(err)?;
                }
            }
        }
        // Bars and markers on top of every line.
        let bars = self.bars(fig);
        for (bar, dodge) in bars.iter().zip(dodges(&bars)) {
            let colour = colour(style, bar.series);
            let px = bar.px + dodge;
            if bar.hi < bar.lo {
                let (hi, lo) = (bar.hi, bar.lo);
                let path = [
                    (px - CAP_PX, hi),
                    (px + CAP_PX, hi),
                    (px, hi),
                    (px, lo),
                    (px - CAP_PX, lo),
                    (px + CAP_PX, lo),
                ];
                drawn.extend([(px, hi), (px, (hi + lo) / 2.0), (px, lo)]);
                let path: Vec<(i32, i32)> = path.iter().map(|&p| round(p)).collect();
                root.draw(&PathElement::new(path, colour.stroke_width(1)))
                    .map_err(err)?;
            }
            marker(root, bar.series, (px, bar.pm), colour, style.background)?;
            drawn.push((px, bar.pm));
        }
        self.legend(root, fig, style, &drawn)
    }

    /// Every drawable error bar in pixels, series by series.
    fn bars(&self, fig: &CurveFigure) -> Vec<Bar> {
        let mut bars = Vec::new();
        for (i, s) in fig.series.iter().enumerate() {
            for &(x, m, se) in &s.error_bars {
                if !(x.is_finite() && m.is_finite()) {
                    continue;
                }
                let se = if se.is_finite() { se.abs() } else { 0.0 };
                let (px, pm) = self.px(x, m);
                bars.push(Bar {
                    series: i,
                    x,
                    px,
                    pm,
                    hi: self.y.px(m + se),
                    lo: self.y.px(m - se),
                });
            }
        }
        bars
    }

    /// Lines of finite points in pixels, split where a point is not finite.
    fn runs(&self, points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
        let mut runs = vec![Vec::new()];
        for &(x, y) in points {
            if x.is_finite() && y.is_finite() {
                runs.last_mut().expect("never empty").push(self.px(x, y));
            } else if !runs.last().expect("never empty").is_empty() {
                runs.push(Vec::new());
            }
        }
        runs.retain(|r| !r.is_empty());
        runs
    }

    fn grid_and_axes<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        fig: &CurveFigure,
        style: &Style,
    ) -> Result<(), DrawError> {
        let err = DrawError::backend;
        let (l, r, t, b) = (self.left, self.right, self.top, self.bottom);
        // Gridlines as two zig-zag polylines, as the robot pictures do.
        let mut vertical = Vec::new();
        for (i, &v) in self.x.ticks.iter().enumerate() {
            let x = self.x.px(v);
            let (a, c) = if i % 2 == 0 { (b, t) } else { (t, b) };
            vertical.extend([round((x, a)), round((x, c))]);
        }
        let mut horizontal = Vec::new();
        for (i, &v) in self.y.ticks.iter().enumerate() {
            let y = self.y.px(v);
            let (a, c) = if i % 2 == 0 { (l, r) } else { (r, l) };
            horizontal.extend([round((a, y)), round((c, y))]);
        }
        for grid in [vertical, horizontal] {
            root.draw(&PathElement::new(grid, GRID.stroke_width(1)))
                .map_err(err)?;
        }
        let frame = [
            round((l, t)),
            round((r, t)),
            round((r, b)),
            round((l, b)),
            round((l, t)),
        ];
        root.draw(&PathElement::new(frame, AXIS.stroke_width(1)))
            .map_err(err)?;

        let small_top = font::text(self.em_small, style.text, Pos::new(HPos::Center, VPos::Top));
        for &v in &self.x.ticks {
            let x = self.x.px(v);
            let tick = [round((x, b)), round((x, b + TICK_PX))];
            root.draw(&PathElement::new(tick, AXIS.stroke_width(1)))
                .map_err(err)?;
            let at = round((x, b + TICK_PX + 2.0));
            root.draw(&Text::new(self.x.label(v), at, small_top.clone()))
                .map_err(err)?;
        }
        let small_right = font::text(
            self.em_small,
            style.text,
            Pos::new(HPos::Right, VPos::Center),
        );
        for &v in &self.y.ticks {
            let y = self.y.px(v);
            let tick = [round((l - TICK_PX, y)), round((l, y))];
            root.draw(&PathElement::new(tick, AXIS.stroke_width(1)))
                .map_err(err)?;
            let at = (
                round((l - TICK_PX - 3.0, y)).0,
                font::centred_y(y.round() as i32, self.em_small),
            );
            root.draw(&Text::new(self.y.label(v), at, small_right.clone()))
                .map_err(err)?;
        }
        let mid_x = (l + r) / 2.0;
        if !fig.x_label.is_empty() {
            let style = font::text(
                self.em_axis,
                style.text,
                Pos::new(HPos::Center, VPos::Bottom),
            );
            let at = round((mid_x, self.size.1 as f64 - PAD));
            root.draw(&Text::new(fig.x_label.clone(), at, style))
                .map_err(err)?;
        }
        if !fig.y_label.is_empty() {
            let style = font::text(self.em_axis, style.text, Pos::new(HPos::Center, VPos::Top))
                .transform(FontTransform::Rotate270);
            let at = round((PAD, (t + b) / 2.0));
            root.draw(&Text::new(fig.y_label.clone(), at, style))
                .map_err(err)?;
        }
        if !fig.title.is_empty() {
            let style = font::text(self.em_title, style.text, Pos::new(HPos::Center, VPos::Top));
            root.draw(&Text::new(fig.title.clone(), round((mid_x, PAD)), style))
                .map_err(err)?;
        }
        Ok(())
    }

    /// The legend box in the corner that hides the fewest of `drawn`.
    fn legend<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        fig: &CurveFigure,
        style: &Style,
        drawn: &[(f64, f64)],
    ) -> Result<(), DrawError> {
        if fig.series.is_empty() {
            return Ok(());
        }
        let err = DrawError::backend;
        let em = self.em_small;
        let sample_w = 30.0;
        let row_h = (em * 1.35).ceil();
        let inner = 7.0;
        let mut text_w: f64 = 0.0;
        for s in &fig.series {
            text_w = text_w.max(font::measure(&s.name, em)?.0 as f64);
        }
        let w = inner + sample_w + 7.0 + text_w + inner;
        let h = inner + row_h * fig.series.len() as f64 + inner - 4.0;
        let (x0, y0) = self.legend_corner(w, h, drawn);
        let bg = style.background.mix(0.85);
        root.draw(&Rectangle::new(
            [round((x0, y0)), round((x0 + w, y0 + h))],
            bg.filled(),
        ))
        .map_err(err)?;
        root.draw(&Rectangle::new(
            [round((x0, y0)), round((x0 + w, y0 + h))],
            LEGEND_BORDER.stroke_width(1),
        ))
        .map_err(err)?;
        let label = font::text(em, style.text, Pos::new(HPos::Left, VPos::Center));
        for (i, s) in fig.series.iter().enumerate() {
            let colour = colour(style, i);
            let cy = y0 + inner - 2.0 + row_h * (i as f64 + 0.5);
            let line = [(x0 + inner, cy), (x0 + inner + sample_w, cy)];
            for dash in dashes(&line, DASHES[i % DASHES.len()]) {
                let path: Vec<(i32, i32)> = dash.iter().map(|&p| round(p)).collect();
                root.draw(&PathElement::new(path, colour.stroke_width(LINE_PX)))
                    .map_err(err)?;
            }
            if !s.error_bars.is_empty() {
                marker(
                    root,
                    i,
                    (x0 + inner + sample_w / 2.0, cy),
                    colour,
                    style.background,
                )?;
            }
            let at = (
                round((x0 + inner + sample_w + 7.0, cy)).0,
                font::centred_y(cy.round() as i32, em),
            );
            root.draw(&Text::new(s.name.clone(), at, label.clone()))
                .map_err(err)?;
        }
        Ok(())
    }

    /// Top-left corner of a `w × h` legend: lower right, upper left, upper
    /// right, lower left, whichever covers fewest `drawn` points (the first
    /// on a tie).
    fn legend_corner(&self, w: f64, h: f64, drawn: &[(f64, f64)]) -> (f64, f64) {
        let m = 8.0;
        let (l, r, t, b) = (
            self.left + m,
            self.right - m - w,
            self.top + m,
            self.bottom - m - h,
        );
        let candidates = [(r, b), (l, t), (r, t), (l, b)];
        let covered = |&(x0, y0): &(f64, f64)| {
            let slack = 3.0;
            drawn
                .iter()
                .filter(|p| {
                    p.0 >= x0 - slack
                        && p.0 <= x0 + w + slack
                        && p.1 >= y0 - slack
                        && p.1 <= y0 + h + slack
                })
                .count()
        };
        let mut best = candidates[0];
        let mut best_n = covered(&best);
        for c in &candidates[1..] {
            let n = covered(c);
            if n < best_n {
                best = *c;
                best_n = n;
            }
        }
        best
    }
}

/// One error bar in pixels: `hi` is the top end (`mean + se`), `lo` the
/// bottom; equal when there is no standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bar {
    series: usize,
    /// The data x, to find bars of other series at the same episode.
    x: f64,
    px: f64,
    pm: f64,
    hi: f64,
    lo: f64,
}

impl Bar {
    /// Pixel rows the bar and its marker take.
    fn extent(&self) -> (f64, f64) {
        let r = MARKER_PX + 1.5;
        (self.hi.min(self.pm - r), self.lo.max(self.pm + r))
    }
}

/// Horizontal pixel offsets for `bars`: bars of different series at the
/// same x whose extents overlap (directly or through others) are spread
/// [`DODGE_PX`] apart, in series order, centred on the true x; the rest
/// stay put.
fn dodges(bars: &[Bar]) -> Vec<f64> {
    let mut offsets = vec![0.0; bars.len()];
    let mut order: Vec<usize> = (0..bars.len()).collect();
    // By x, then top to bottom.
    order.sort_by(|&a, &b| {
        let (a, b) = (&bars[a], &bars[b]);
        a.x.total_cmp(&b.x)
            .then(a.extent().0.total_cmp(&b.extent().0))
    });
    let mut start = 0;
    while start < order.len() {
        // A cluster: same x, each extent reaching into the ones above it.
        let mut end = start + 1;
        let mut bottom = bars[order[start]].extent().1;
        while end < order.len() {
            let b = &bars[order[end]];
            if b.x != bars[order[start]].x || b.extent().0 > bottom {
                break;
            }
            bottom = bottom.max(b.extent().1);
            end += 1;
        }
        let mut cluster = order[start..end].to_vec();
        cluster.sort_by_key(|&i| bars[i].series);
        let mid = (cluster.len() as f64 - 1.0) / 2.0;
        for (j, &i) in cluster.iter().enumerate() {
            offsets[i] = (j as f64 - mid) * DODGE_PX;
        }
        start = end;
    }
    offsets
}

fn colour(style: &Style, i: usize) -> RGBColor {
    style.palette[i % style.palette.len()]
}

fn round((x, y): (f64, f64)) -> (i32, i32) {
    let c = |v: f64| v.round().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
    (c(x), c(y))
}

/// `run` with extra points so that no two are more than 2 px apart, into
/// `out` (what the legend should not cover).
fn densify(run: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    out.extend(run.first());
    for pair in run.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let d = (b.0 - a.0).hypot(b.1 - a.1);
        let steps = (d / 2.0).ceil().min(10_000.0) as usize;
        for s in 1..=steps {
            let f = s as f64 / steps as f64;
            out.push((a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f));
        }
    }
}

/// Cuts the polyline `run` into the "on" pieces of the repeating
/// `pattern` of on/off lengths in pixels; an empty pattern is solid.
fn dashes(run: &[(f64, f64)], pattern: &[f64]) -> Vec<Vec<(f64, f64)>> {
    if pattern.is_empty() || run.len() < 2 {
        return vec![run.to_vec()];
    }
    let mut out = Vec::new();
    let (mut k, mut left) = (0, pattern[0]); // pattern index, length left in it
    let mut piece = vec![run[0]];
    for pair in run.windows(2) {
        let (mut a, b) = (pair[0], pair[1]);
        let mut d = (b.0 - a.0).hypot(b.1 - a.1);
        while d >= left {
            let f = left / d;
            a = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
            d -= left;
            if k % 2 == 0 {
                piece.push(a);
                out.push(std::mem::take(&mut piece));
            } else {
                piece = vec![a];
            }
            k = (k + 1) % pattern.len();
            left = pattern[k];
        }
        left -= d;
        if k % 2 == 0 {
            piece.push(b);
        }
    }
    if k % 2 == 0 && piece.len() > 1 {
        out.push(piece);
    }
    out
}

/// Series `i`'s marker centred on `at`: circle, square, triangle, diamond,
/// inverted triangle, with a thin outline in `edge` so markers of
/// different series stay apart where they touch.
fn marker<DB: DrawingBackend>(
    root: &Area<DB>,
    i: usize,
    at: (f64, f64),
    colour: RGBColor,
    edge: RGBColor,
) -> Result<(), DrawError> {
    let err = DrawError::backend;
    let (x, y) = at;
    let r = MARKER_PX;
    let shape: Vec<(f64, f64)> = match i % 5 {
        0 => {
            let c = round(at);
            root.draw(&Circle::new(c, r as i32, colour.filled()))
                .map_err(err)?;
            return root
                .draw(&Circle::new(c, r as i32, edge.stroke_width(1)))
                .map_err(err);
        }
        1 => vec![
            (x - r, y - r),
            (x + r, y - r),
            (x + r, y + r),
            (x - r, y + r),
        ],
        2 => vec![(x, y - r - 1.0), (x + r + 0.5, y + r), (x - r - 0.5, y + r)],
        3 => vec![
            (x, y - r - 1.0),
            (x + r + 1.0, y),
            (x, y + r + 1.0),
            (x - r - 1.0, y),
        ],
        _ => vec![(x, y + r + 1.0), (x + r + 0.5, y - r), (x - r - 0.5, y - r)],
    };
    let pts: Vec<(i32, i32)> = shape.iter().map(|&p| round(p)).collect();
    root.draw(&Polygon::new(pts.clone(), colour.filled()))
        .map_err(err)?;
    let mut outline = pts.clone();
    outline.push(pts[0]);
    root.draw(&PathElement::new(outline, edge.stroke_width(1)))
        .map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::palette20;

    /// `n` rising curves over 10,000 episodes with bars every 1,000.
    fn figure(n: usize) -> CurveFigure {
        let series = (0..n)
            .map(|k| {
                let f = |x: f64| (1.0 + k as f64) * (x / 10_000.0).sqrt() * 3.0;
                Series {
                    name: format!("learner {k}"),
                    points: (1..=1000)
                        .map(|j| (j as f64 * 10.0, f(j as f64 * 10.0)))
                        .collect(),
                    error_bars: (1..=10)
                        .map(|j| (j as f64 * 1000.0, f(j as f64 * 1000.0), 0.2))
                        .collect(),
                }
            })
            .collect();
        CurveFigure {
            title: "Rising curves".into(),
            x_label: "episode".into(),
            y_label: "reward (mean displacement, cells)".into(),
            series,
            marks: Vec::new(),
        }
    }

    #[test]
    fn marks_are_labelled_dashed_lines_that_widen_the_x_range() {
        let mut fig = figure(1);
        fig.marks = vec![(12_000.0, "change".into())];
        let svg = learning_curves_svg(&fig, &Style::default()).unwrap();
        assert!(texts(&svg).contains(&"change"));
        assert!(texts(&svg).contains(&"12500"), "{:?}", texts(&svg));
    }

    fn texts(svg: &str) -> Vec<&str> {
        svg.split("<text")
            .skip(1)
            .map(|t| t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim())
            .collect()
    }

    fn stroke(c: RGBColor) -> String {
        format!("stroke=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2)
    }

    /// Polylines in colour `c` with the given stroke width and point count.
    fn polylines(svg: &str, c: RGBColor, width: u32, points: Option<usize>) -> usize {
        svg.split('<')
            .filter(|t| t.starts_with("polyline"))
            .filter(|t| t.contains(&stroke(c)) && t.contains(&format!("stroke-width=\"{width}\"")))
            .filter(|t| {
                points.is_none_or(|n| {
                    let start = t.find("points=\"").unwrap() + 8;
                    t[start..]
                        .split('"')
                        .next()
                        .unwrap()
                        .split_whitespace()
                        .count()
                        == n
                })
            })
            .count()
    }

    #[test]
    fn draws_titles_ticks_names_and_one_bar_per_error() {
        let fig = figure(3);
        let svg = learning_curves_svg(&fig, &Style::default()).unwrap();
        assert!(
            svg.starts_with("<svg")
                && svg.contains("width=\"720\"")
                && svg.contains("height=\"440\"")
        );
        let texts = texts(&svg);
        for t in [
            "Rising curves",
            "episode",
            "reward (mean displacement, cells)",
            "learner 0",
            "learner 1",
            "learner 2",
        ] {
            assert!(texts.contains(&t), "{t} in {texts:?}");
        }
        for t in ["0", "2000", "4000", "6000", "8000", "10000"] {
            assert!(texts.contains(&t), "x tick {t} in {texts:?}");
        }
        let palette = palette20();
        for c in &palette[..3] {
            // Each error bar is one 6-point polyline, 1 px wide.
            assert_eq!(polylines(&svg, *c, 1, Some(6)), 10, "bars of {c:?}");
        }
        // Series 0 is solid: one line; series 1 is dashed: many pieces.
        assert_eq!(
            polylines(&svg, palette[0], LINE_PX, None),
            2,
            "line and legend sample"
        );
        assert!(polylines(&svg, palette[1], LINE_PX, None) > 20);
        // Upright y label.
        assert!(svg.contains("rotate(270"));
    }

    #[test]
    fn y_ticks_are_nice_and_labelled_once() {
        let svg = learning_curves_svg(&figure(2), &Style::default()).unwrap();
        let texts = texts(&svg);
        // Data 0.03 ..= 6.2 with 4 % margins: ticks at whole numbers 0 ..= 6.
        for t in ["0", "1", "2", "3", "4", "5", "6"] {
            assert_eq!(
                texts.iter().filter(|&&s| s == t).count(),
                if t == "0" { 2 } else { 1 },
                "{t}"
            );
        }
    }

    #[test]
    fn legend_avoids_the_curves() {
        // Rising curves leave the lower right empty.
        let fig = figure(3);
        let plan = Plan::new(&fig, &Style::default()).unwrap();
        let mut drawn = Vec::new();
        for s in &fig.series {
            for run in plan.runs(&s.points) {
                densify(&run, &mut drawn);
            }
        }
        let (x0, y0) = plan.legend_corner(120.0, 60.0, &drawn);
        assert!(
            x0 > plan.x.px(5000.0) && y0 > plan.y.px(3.0),
            "lower right: {x0}, {y0}"
        );
        // Falling curves push it to the upper right.
        let falling: Vec<(f64, f64)> = drawn
            .iter()
            .map(|&(x, y)| (x, plan.top + plan.bottom - y))
            .collect();
        let (x0, y0) = plan.legend_corner(120.0, 60.0, &falling);
        assert!(
            x0 > plan.x.px(5000.0) && y0 < plan.y.px(3.0),
            "upper right: {x0}, {y0}"
        );
    }

    #[test]
    fn only_overlapping_bars_at_one_x_are_dodged() {
        let bar = |series, x, pm: f64, se: f64| Bar {
            series,
            x,
            px: x,
            pm,
            hi: pm - se,
            lo: pm + se,
        };
        let bars = [
            bar(0, 100.0, 50.0, 3.0),
            bar(1, 100.0, 200.0, 3.0), // far below: stays
            bar(2, 100.0, 55.0, 3.0),  // overlaps series 0
            bar(0, 200.0, 50.0, 3.0),  // other x: stays
            bar(1, 200.0, 80.0, 30.0), // reaches 50 but at another x than series 2
        ];
        let d = dodges(&bars);
        assert_eq!(
            d,
            [
                -DODGE_PX / 2.0,
                0.0,
                DODGE_PX / 2.0,
                -DODGE_PX / 2.0,
                DODGE_PX / 2.0
            ]
        );
        let chain = [
            bar(0, 1.0, 10.0, 6.0),
            bar(1, 1.0, 20.0, 6.0),
            bar(2, 1.0, 30.0, 6.0),
        ];
        assert_eq!(dodges(&chain), [-DODGE_PX, 0.0, DODGE_PX]);
    }

    #[test]
    fn nice_steps_and_labels() {
        assert_eq!(nice_step(10_000.0, 5.0), (2000.0, 0));
        assert_eq!(nice_step(6.4, 5.0), (1.0, 0));
        assert_eq!(nice_step(1.0, 5.0), (0.2, 1));
        assert_eq!(nice_step(0.12, 5.0), (0.025, 3));
        assert_eq!(nice_step(120.0, 5.0), (25.0, 0));
        assert_eq!(ticks_in(-0.1, 1.05, 0.5), [0.0, 0.5, 1.0]);
        let s = Scale {
            lo: -1.0,
            hi: 1.0,
            from: 0.0,
            to: 1.0,
            ticks: vec![],
            decimals: 1,
        };
        assert_eq!(s.label(-0.0), "0.0");
        assert_eq!(s.label(-0.5), "-0.5");
    }

    #[test]
    fn dashes_follow_the_pattern_across_corners() {
        let run = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)];
        let d = dashes(&run, &[4.0, 2.0]);
        // 20 px: on 0-4, off, on 6-10 (the corner), off, on 12-16, off, on 18-20.
        assert_eq!(d.len(), 4);
        assert_eq!(d[0], [(0.0, 0.0), (4.0, 0.0)]);
        assert_eq!(d[1], [(6.0, 0.0), (10.0, 0.0)]);
        assert_eq!(d[2], [(10.0, 2.0), (10.0, 6.0)]);
        assert_eq!(d[3], [(10.0, 8.0), (10.0, 10.0)]);
        assert_eq!(dashes(&run, &[]), vec![run.to_vec()]);
    }

    #[test]
    fn gaps_and_degenerate_data_draw() {
        let mut fig = figure(1);
        fig.series[0].points[500].1 = f64::NAN;
        fig.series[0].error_bars[3].2 = f64::INFINITY;
        let svg = learning_curves_svg(&fig, &Style::default()).unwrap();
        // Two pieces of line plus the legend sample; 9 bars (one has no se).
        assert_eq!(polylines(&svg, palette20()[0], LINE_PX, None), 3);
        assert_eq!(polylines(&svg, palette20()[0], 1, Some(6)), 9);
        let flat = CurveFigure {
            series: vec![Series {
                name: "flat".into(),
                points: vec![(5.0, 2.0)],
                error_bars: vec![],
            }],
            ..CurveFigure::default()
        };
        assert!(learning_curves_svg(&flat, &Style::default()).is_ok());
        assert!(learning_curves_svg(&CurveFigure::default(), &Style::default()).is_ok());
        let huge = CurveFigure {
            series: vec![Series {
                name: "huge".into(),
                points: vec![(0.0, -f64::MAX), (1.0, f64::MAX)],
                error_bars: vec![],
            }],
            ..CurveFigure::default()
        };
        assert!(matches!(
            learning_curves_svg(&huge, &Style::default()),
            Err(DrawError::TooLarge(_))
        ));
        let bad = Style {
            palette: vec![],
            ..Style::default()
        };
        assert!(matches!(
            learning_curves_svg(&fig, &bad),
            Err(DrawError::InvalidStyle(_))
        ));
    }

    #[test]
    fn png_is_written_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("curves.png");
        learning_curves_png(&figure(2), &Style::default(), &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let bad = Style {
            font_px: 0,
            ..Style::default()
        };
        assert!(learning_curves_png(&figure(2), &bad, &dir.path().join("bad.png")).is_err());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["curves.png"]);
    }
}
