//! Rule pictures, like the paper's Table 1: each rule a 3×3 neighbourhood
//! (North up) with the acting module dark in the middle, its neighbours as
//! light squares, a red arrow toward the cell its move goes to, and a
//! caption underneath; the rules in rows of several columns under a
//! one-line legend of the marks in use. NOP is a red ring; a move that the
//! slide and convex rules never allow from the pattern (into a neighbour,
//! or with nothing to slide along or pivot on) is a red line stopped by a
//! bar, since the module tries it but stays put.

use crate::placement::dimensions;
use crate::strip::BITMAP_AREA_LIMIT;
use crate::{font, output, DrawError, Style};
use plotters::coord::Shift;
use plotters::element::{Circle, PathElement, Polygon, Rectangle, Text};
use plotters::prelude::{DrawingArea, DrawingBackend, IntoDrawingArea, SVGBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, RGBColor};
use srmr_lattice::{geometric_moves, Action};
use std::path::Path;

/// One rule to draw. Whether its move can ever happen is worked out from
/// `occupied` (with `srmr_lattice::geometric_moves`).
#[derive(Clone, Debug, PartialEq)]
pub struct RulePicture {
    /// Which neighbours hold a module, positions N, NE, E, SE, S, SW, W, NW.
    pub occupied: [bool; 8],
    /// The action the rule calls for.
    pub action: Action,
    /// Text under the pattern, e.g. `NE  p = 0.93, 12%`; `\n` breaks lines.
    pub caption: String,
}

/// The acting module's fill: near-black, as the paper's filled disc.
const ACTOR: RGBColor = RGBColor(0x2b, 0x2b, 0x2b);
/// Neighbour modules: a light blue that the red arrow stands out on.
const NEIGHBOUR: RGBColor = RGBColor(0xae, 0xc7, 0xe8);
/// The move arrow and the NOP ring.
const ARROW: RGBColor = RGBColor(0xd6, 0x27, 0x28);
/// The 3×3 lattice lines: darker than [`Style::grid`], since the empty
/// cells of a rule matter as much as the full ones.
const LINES: RGBColor = RGBColor(0xb4, 0xb4, 0xb4);

const SVG_SIDE_LIMIT: i64 = 1 << 28;
const BITMAP_SIDE_LIMIT: i64 = 1 << 15;

/// Cell `(column, row)` of a pattern, row 0 on top, for positions 1..=8.
const POSITION_CELL: [(i32, i32); 8] = [
    (1, 0),
    (2, 0),
    (2, 1),
    (2, 2),
    (1, 2),
    (0, 2),
    (0, 1),
    (0, 0),
];

/// The rules as SVG text. Pattern cells are [`Style::cell_px`] wide (at
/// least 12 px), captions and legend are 80 % of [`Style::font_px`]; rules
/// are laid out in `min(n, max(4, ⌈√n⌉))` columns (fewer when the picture
/// would be wider than [`Style::max_width_px`]), each row as tall as its
/// longest caption. Background, text and module borders take the style's
/// colours, as do [`Style::gap_px`] and [`Style::border_px`]; the marks
/// have fixed colours. An empty list draws the legend and "no rules".
pub fn rules_svg(rules: &[RulePicture], style: &Style) -> Result<String, DrawError> {
    let sheet = Sheet::plan(rules, style, SVG_SIDE_LIMIT, i64::MAX)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, sheet.size).into_drawing_area();
        sheet.draw(&root, rules, style)?;
        root.present().map_err(DrawError::backend)?;
    }
    Ok(svg)
}

/// The same picture as [`rules_svg`], as a PNG file at `path` (written
/// whole or not at all) with the bundled DejaVu Sans.
pub fn rules_png(rules: &[RulePicture], style: &Style, path: &Path) -> Result<(), DrawError> {
    let sheet = Sheet::plan(rules, style, BITMAP_SIDE_LIMIT, BITMAP_AREA_LIMIT)?;
    output::png(path, sheet.size, |root| sheet.draw(root, rules, style))
}

type Area<DB> = DrawingArea<DB, Shift>;

/// Where everything goes, worked out before anything is drawn.
struct Sheet {
    cell: i32,
    em: f64,
    pad: i32,
    tile_w: i32,
    /// Pixel y of the top of each row of rules.
    row_tops: Vec<i32>,
    col_gap: i32,
    line_h: i32,
    columns: usize,
    legend: Vec<Key>,
    legend_h: i32,
    size: (u32, u32),
}

/// The kinds of mark a legend can show, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Key {
    Actor,
    Neighbour,
    Move,
    Fails,
    Nop,
}

impl Key {
    fn label(self) -> &'static str {
        match self {
            Key::Actor => "acting module",
            Key::Neighbour => "neighbour",
            Key::Move => "its move",
            Key::Fails => "a move that always fails",
            Key::Nop => "NOP",
        }
    }
}

/// How a rule's action is marked.
fn key_of(rule: &RulePicture) -> Key {
    let occ = rule
        .occupied
        .iter()
        .enumerate()
        .fold(0u8, |bits, (k, &o)| bits | (o as u8) << k);
    match rule.action {
        Action::Nop => Key::Nop,
        a if geometric_moves(occ, occ).contains(a) => Key::Move,
        _ => Key::Fails,
    }
}

/// SVG viewers collapse runs of spaces; keep them as the caption has them.
fn keep_spaces(line: &str) -> String {
    line.replace("  ", " \u{a0}")
}

impl Sheet {
    fn plan(
        rules: &[RulePicture],
        style: &Style,
        side_limit: i64,
        area_limit: i64,
    ) -> Result<Sheet, DrawError> {
        style.check()?;
        font::ensure_registered()?;
        let cell = (style.cell_px as i64).clamp(12, 400) as i32;
        let em = (style.font_px as f64 * 0.8).round().max(6.0);
        let pad = (em * 0.8).round() as i32;
        let line_h = (em * 1.3).round() as i32;
        let grid = 3 * cell + 1;
        let mut caption_w = 0;
        for rule in rules {
            for line in rule.caption.lines() {
                caption_w = caption_w.max(font::measure(&keep_spaces(line), em)?.0);
            }
        }
        let tile_w = (grid as i64).max(caption_w) as i32;
        // A row is as tall as its longest caption needs.
        let tile_h = |lines: usize| {
            grid as i64 + (em * 0.5).round() as i64 + lines.max(1) as i64 * line_h as i64
        };
        let col_gap = (em * 2.0).round() as i32;
        let row_gap = (em * 1.2).round() as i32;
        let mut legend = vec![Key::Actor, Key::Neighbour];
        for key in [Key::Move, Key::Fails, Key::Nop] {
            if rules.iter().any(|r| key_of(r) == key) {
                legend.push(key);
            }
        }
        let legend_w = Sheet::legend_width(&legend, em)?;
        let legend_h = line_h + row_gap;
        let width = |cols: i64| 2 * pad as i64 + cols * (tile_w + col_gap) as i64 - col_gap as i64;
        let n = rules.len().max(1);
        let mut columns = n.min(4.max((n as f64).sqrt().ceil() as usize));
        while columns > 1 && width(columns as i64) > style.max_width_px as i64 {
            columns -= 1;
        }
        let w = width(columns as i64).max(legend_w + 2 * pad as i64);
        let mut row_tops = Vec::new();
        let mut y = (pad + legend_h) as i64;
        for row in rules.chunks(columns) {
            row_tops.push(y as i32);
            let lines = row
                .iter()
                .map(|r| r.caption.lines().count())
                .max()
                .unwrap_or(1);
            y += tile_h(lines) + row_gap as i64;
        }
        let h = if rules.is_empty() {
            y + line_h as i64
        } else {
            y - row_gap as i64
        } + pad as i64;
        let size = dimensions(w, h, side_limit, area_limit)?;
        Ok(Sheet {
            cell,
            em,
            pad,
            tile_w,
            row_tops,
            col_gap,
            line_h,
            columns,
            legend,
            legend_h,
            size,
        })
    }

    /// Legend swatches are one em square, with half an em before the text
    /// and two ems between entries.
    fn legend_width(keys: &[Key], em: f64) -> Result<i64, DrawError> {
        let mut w = 0;
        for (i, key) in keys.iter().enumerate() {
            if i > 0 {
                w += (2.0 * em) as i64;
            }
            w += (1.5 * em) as i64 + font::measure(key.label(), em)?.0;
        }
        Ok(w)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        rules: &[RulePicture],
        style: &Style,
    ) -> Result<(), DrawError> {
        root.fill(&style.background).map_err(DrawError::backend)?;
        self.legend(root, style)?;
        let top = self.pad + self.legend_h;
        if rules.is_empty() {
            let note = font::text(self.em, style.text, Pos::new(HPos::Left, VPos::Top));
            return root
                .draw(&Text::new("no rules", (self.pad, top), note))
                .map_err(DrawError::backend);
        }
        let grid = 3 * self.cell + 1;
        let caption = font::text(self.em, style.text, Pos::new(HPos::Center, VPos::Top));
        for (i, rule) in rules.iter().enumerate() {
            let (col, row) = ((i % self.columns) as i32, (i / self.columns) as i32);
            let x = self.pad + col * (self.tile_w + self.col_gap);
            let y = self.row_tops[row as usize];
            let left = x + (self.tile_w - grid) / 2;
            self.pattern(root, rule, (left, y), style)?;
            let mid = x + self.tile_w / 2;
            let mut line_y = y + grid + (self.em * 0.5).round() as i32;
            for line in rule.caption.lines() {
                root.draw(&Text::new(
                    keep_spaces(line),
                    (mid, line_y),
                    caption.clone(),
                ))
                .map_err(DrawError::backend)?;
                line_y += self.line_h;
            }
        }
        Ok(())
    }

    /// One rule's 3×3 pattern with its top-left corner at `origin`.
    fn pattern<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        rule: &RulePicture,
        (left, top): (i32, i32),
        style: &Style,
    ) -> Result<(), DrawError> {
        let c = self.cell;
        for k in 0..4 {
            let (x, y) = (left + k * c, top + k * c);
            for line in [[(x, top), (x, top + 3 * c)], [(left, y), (left + 3 * c, y)]] {
                root.draw(&PathElement::new(line, LINES))
                    .map_err(DrawError::backend)?;
            }
        }
        let square = |col: i32, row: i32| (left + col * c, top + row * c);
        for (k, &full) in rule.occupied.iter().enumerate() {
            if full {
                let (col, row) = POSITION_CELL[k];
                module(root, square(col, row), c, NEIGHBOUR, style)?;
            }
        }
        module(root, square(1, 1), c, ACTOR, style)?;
        let centre = (left + c + c / 2, top + c + c / 2);
        mark(root, centre, c, rule.action, key_of(rule))
    }

    /// The legend row: a swatch and a word for each kind of mark.
    fn legend<DB: DrawingBackend>(&self, root: &Area<DB>, style: &Style) -> Result<(), DrawError> {
        let side = self.em.round() as i32;
        let label = font::text(self.em, style.text, Pos::new(HPos::Left, VPos::Center));
        let mid = self.pad + side / 2;
        let mut x = self.pad;
        let width = (side / 5).max(2);
        for &key in &self.legend {
            let swatch = (x, mid - side / 2);
            match key {
                Key::Actor => module(root, swatch, side, ACTOR, style)?,
                Key::Neighbour => module(root, swatch, side, NEIGHBOUR, style)?,
                Key::Move => arrow(root, (x, mid), (x + side, mid), width)?,
                Key::Fails => stopped(root, (x, mid), (x + side, mid), side / 2, width)?,
                Key::Nop => ring(root, (x + side / 2, mid), side)?,
            }
            x += side + (self.em * 0.5) as i32;
            let name = key.label();
            root.draw(&Text::new(
                name,
                (x, font::centred_y(mid, self.em)),
                label.clone(),
            ))
            .map_err(DrawError::backend)?;
            x += font::measure(name, self.em)?.0 as i32 + (2.0 * self.em) as i32;
        }
        Ok(())
    }
}

/// A module filling the cell whose top-left lattice corner is `(x, y)`,
/// inset like the film strip's modules, with a dark border.
fn module<DB: DrawingBackend>(
    root: &Area<DB>,
    (x, y): (i32, i32),
    c: i32,
    fill: RGBColor,
    style: &Style,
) -> Result<(), DrawError> {
    let gap = (style.gap_px as i32).min(c / 4);
    let border = (style.border_px as i32).min(c / 4);
    let (x0, y0) = (x + 1 + gap / 2, y + 1 + gap / 2);
    let (x1, y1) = (x + c - gap / 2, y + c - gap / 2);
    if border > 0 {
        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], style.border.filled()))
            .map_err(DrawError::backend)?;
    }
    let inner = [(x0 + border, y0 + border), (x1 - border, y1 - border)];
    root.draw(&Rectangle::new(inner, fill.filled()))
        .map_err(DrawError::backend)
}

/// The action's mark on the acting module at `centre`: an arrow whose tip
/// lies 0.8 cell along the move (inside the target cell); for a move that
/// always fails, a line stopped by a bar just past the module's edge; a
/// ring for NOP.
fn mark<DB: DrawingBackend>(
    root: &Area<DB>,
    centre: (i32, i32),
    c: i32,
    action: Action,
    key: Key,
) -> Result<(), DrawError> {
    let (dx, dy) = action.offset();
    let along = |reach: f64| {
        (
            centre.0 + (dx as f64 * reach * c as f64).round() as i32,
            centre.1 - (dy as f64 * reach * c as f64).round() as i32,
        )
    };
    let width = (c / 8).max(2);
    match key {
        Key::Fails => stopped(root, centre, along(0.62), (0.28 * c as f64) as i32, width),
        Key::Nop => ring(root, centre, c),
        _ => arrow(root, centre, along(0.8), width),
    }
}

/// A line from `from` to `end`, with a bar of `half` pixels either side of
/// `end` across it: "tries, but cannot go".
fn stopped<DB: DrawingBackend>(
    root: &Area<DB>,
    from: (i32, i32),
    end: (i32, i32),
    half: i32,
    width: i32,
) -> Result<(), DrawError> {
    let (vx, vy) = ((end.0 - from.0) as f64, (end.1 - from.1) as f64);
    let length = (vx * vx + vy * vy).sqrt().max(1.0);
    let (nx, ny) = (-vy / length * half as f64, vx / length * half as f64);
    let at = |s: f64| {
        (
            end.0 + (s * nx).round() as i32,
            end.1 + (s * ny).round() as i32,
        )
    };
    let pen = ARROW.stroke_width(width as u32);
    root.draw(&PathElement::new([from, end], pen))
        .map_err(DrawError::backend)?;
    root.draw(&PathElement::new([at(-1.0), at(1.0)], pen))
        .map_err(DrawError::backend)
}

/// A straight arrow from `from` to the point of its head at `tip`.
fn arrow<DB: DrawingBackend>(
    root: &Area<DB>,
    from: (i32, i32),
    tip: (i32, i32),
    width: i32,
) -> Result<(), DrawError> {
    let (fx, fy) = (from.0 as f64, from.1 as f64);
    let (tx, ty) = (tip.0 as f64, tip.1 as f64);
    let length = ((tx - fx).powi(2) + (ty - fy).powi(2)).sqrt().max(1.0);
    let (ux, uy) = ((tx - fx) / length, (ty - fy) / length);
    // The head: 3.5 shaft widths long, 2.6 wide, at least 8 px long.
    let head = (3.5 * width as f64).max(8.0).min(0.6 * length);
    let half = 0.65 * head;
    let base = (tx - ux * head, ty - uy * head);
    let point = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    // The shaft stops inside the head so its square end never shows.
    let shaft_end = point(base.0 + ux * head * 0.3, base.1 + uy * head * 0.3);
    root.draw(&PathElement::new(
        [from, shaft_end],
        ARROW.stroke_width(width as u32),
    ))
    .map_err(DrawError::backend)?;
    let head = [
        tip,
        point(base.0 - uy * half, base.1 + ux * half),
        point(base.0 + uy * half, base.1 - ux * half),
    ];
    root.draw(&Polygon::new(head, ARROW.filled()))
        .map_err(DrawError::backend)
}

/// The NOP mark: a ring of 0.45 cell across at `centre`.
fn ring<DB: DrawingBackend>(root: &Area<DB>, centre: (i32, i32), c: i32) -> Result<(), DrawError> {
    let width = (c / 10).max(2);
    let radius = ((0.225 * c as f64).round() as i32).max(3);
    root.draw(&Circle::new(
        centre,
        radius,
        ARROW.stroke_width(width as u32),
    ))
    .map_err(DrawError::backend)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule(neighbours: &[usize], action: Action, caption: &str) -> RulePicture {
        let mut occupied = [false; 8];
        for &k in neighbours {
            occupied[k - 1] = true;
        }
        RulePicture {
            occupied,
            action,
            caption: caption.into(),
        }
    }

    fn fill(colour: RGBColor) -> String {
        format!("fill=\"#{:02X}{:02X}{:02X}\"", colour.0, colour.1, colour.2)
    }

    fn rects_filled(svg: &str, colour: RGBColor) -> Vec<&str> {
        let fill = fill(colour);
        svg.split('<')
            .filter(|t| t.starts_with("rect") && t.contains(&fill))
            .collect()
    }

    fn texts(svg: &str) -> Vec<&str> {
        svg.split("<text")
            .skip(1)
            .map(|t| t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim())
            .collect()
    }

    fn attr(tag: &str, name: &str) -> i32 {
        let start = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        tag[start..].split('"').next().unwrap().parse().unwrap()
    }

    /// Rules from a learned gait: three moves, a NOP, two moves that fail.
    fn sample() -> Vec<RulePicture> {
        vec![
            rule(&[4, 5, 6], Action::E, "E  p = 1.00, 6%"),
            rule(&[3], Action::SE, "SE  p = 0.97, 2%"),
            rule(&[3, 7], Action::Nop, "NOP  p = 0.96, 7%"),
            rule(&[1, 2, 8, 7], Action::E, "E  p = 0.99\nmet 5%"),
            rule(&[1, 2, 3, 7, 8], Action::N, "N (fails)"),
            rule(&[8, 7, 3], Action::E, "E (fails)"),
        ]
    }

    /// Elements named `tag` drawn in the arrow colour.
    fn red(svg: &str, tag: &str) -> usize {
        let colour = format!("#{:02X}{:02X}{:02X}", ARROW.0, ARROW.1, ARROW.2);
        svg.split('<')
            .filter(|t| t.starts_with(tag) && t.contains(&colour))
            .count()
    }

    #[test]
    fn one_tile_per_rule_with_modules_marks_and_captions() {
        let rules = sample();
        let svg = rules_svg(&rules, &Style::default()).unwrap();
        // One actor per rule and one neighbour square per occupied cell,
        // plus one swatch of each in the legend.
        assert_eq!(rects_filled(&svg, ACTOR).len(), rules.len() + 1);
        let neighbours: usize = rules
            .iter()
            .map(|r| r.occupied.iter().filter(|&&o| o).count())
            .sum();
        assert_eq!(rects_filled(&svg, NEIGHBOUR).len(), neighbours + 1);
        // With the legend's: an arrow (shaft and head) per move, a ring per
        // NOP, a shaft and a bar per move that fails.
        assert_eq!(red(&svg, "polygon"), 3 + 1);
        assert_eq!(red(&svg, "circle"), 1 + 1);
        assert_eq!(red(&svg, "polyline"), (3 + 1) + 2 * (2 + 1));
        let texts = texts(&svg);
        for caption in [
            "E  p = 1.00, 6%",
            "NOP  p = 0.96, 7%",
            "E  p = 0.99",
            "met 5%",
            "E (fails)",
        ] {
            let kept = keep_spaces(caption);
            assert!(texts.contains(&kept.as_str()), "{caption} in {texts:?}");
        }
        for key in [Key::Actor, Key::Neighbour, Key::Move, Key::Fails, Key::Nop] {
            assert!(texts.contains(&key.label()), "{key:?} in the legend");
        }
        // The legend shows only the marks in use.
        let svg = rules_svg(&rules[..2], &Style::default()).unwrap();
        let legend = super::tests::texts(&svg);
        assert!(!legend.contains(&Key::Nop.label()) && !legend.contains(&Key::Fails.label()));
    }

    #[test]
    fn rules_fill_rows_of_columns() {
        let svg = rules_svg(&sample(), &Style::default()).unwrap();
        let actors = rects_filled(&svg, ACTOR);
        // Skip the legend swatch; six rules in four columns: 4 + 2.
        let xs: Vec<i32> = actors[1..].iter().map(|r| attr(r, "x")).collect();
        let ys: Vec<i32> = actors[1..].iter().map(|r| attr(r, "y")).collect();
        assert_eq!(xs[4], xs[0]);
        assert!(xs[0] < xs[1] && xs[1] < xs[2] && xs[2] < xs[3]);
        assert!(ys[..4].iter().all(|&y| y == ys[0]) && ys[4] > ys[0] && ys[5] == ys[4]);
        // A narrow page takes fewer columns.
        let narrow = Style {
            max_width_px: 400,
            ..Style::default()
        };
        let svg = rules_svg(&sample(), &narrow).unwrap();
        let actors = rects_filled(&svg, ACTOR);
        let columns = actors[1..]
            .iter()
            .filter(|r| attr(r, "y") == attr(actors[1], "y"))
            .count();
        assert!(columns < 4, "{columns} columns");
    }

    #[test]
    fn arrows_point_toward_the_move() {
        let moves = [
            (&[2, 3][..], Action::N, 0, -1),
            (&[3], Action::SE, 1, 1),
            (&[5, 6], Action::W, -1, 0),
        ];
        for (neighbours, action, dx, dy) in moves {
            let svg = rules_svg(&[rule(neighbours, action, "")], &Style::default()).unwrap();
            let actor = rects_filled(&svg, ACTOR)[1];
            let centre = (
                attr(actor, "x") + attr(actor, "width") / 2,
                attr(actor, "y") + attr(actor, "height") / 2,
            );
            let head = svg
                .split("<polygon")
                .nth(2)
                .expect("legend arrow, then the rule's");
            let points = head
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            let tip: Vec<i32> = points
                .split_whitespace()
                .next()
                .unwrap()
                .split(',')
                .map(|v| v.parse().unwrap())
                .collect();
            let (tx, ty) = (tip[0] - centre.0, tip[1] - centre.1);
            assert_eq!((tx.signum(), ty.signum()), (dx, dy), "{action}");
            assert!(tx.abs().max(ty.abs()) >= 14, "{action}: tip at {tx}, {ty}");
        }
    }

    #[test]
    fn no_rules_and_bad_styles() {
        let svg = rules_svg(&[], &Style::default()).unwrap();
        assert!(texts(&svg).contains(&"no rules"));
        let bad = Style {
            font_px: 0,
            ..Style::default()
        };
        assert!(matches!(
            rules_svg(&sample(), &bad),
            Err(DrawError::InvalidStyle(_))
        ));
    }

    #[test]
    fn png_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rules.png");
        rules_png(&sample(), &Style::default(), &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }
}
