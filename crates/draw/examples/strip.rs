//! Draws a few hand-made frames of a 15-module robot rolling East, as an
//! SVG film strip, a PNG film strip and a GIF, to look at the style; and
//! the same frames among obstacles, with a goal region outlined.
//!
//! `cargo run -p srmr-draw --example strip -- [OUT_DIR]` (default `/tmp`).

use srmr_draw::{animation_gif, film_strip_png, film_strip_svg, Frame, Scenery, Style};
use srmr_lattice::Cell;
use std::path::PathBuf;

/// The 3 × 5 start block (module i at column i % 5, row i / 5), with some
/// modules moved: `(module, x, y)`.
fn block_with(moves: &[(usize, i32, i32)]) -> Vec<Cell> {
    let mut cells: Vec<Cell> = (0..15).map(|i| Cell::new(i % 5, i / 5)).collect();
    for &(m, x, y) in moves {
        cells[m] = Cell::new(x, y);
    }
    cells
}

fn frames() -> Vec<Frame> {
    // The rear column climbs over the top and comes down the front, twice.
    let first = [(10, 5, 0), (5, 5, 1), (0, 5, 2)];
    let second = [(11, 6, 0), (6, 6, 1), (1, 6, 2)];
    let halfway = [(11, 6, 0), (6, 4, 3)];
    let frames = [
        (0, block_with(&[])),
        (4, block_with(&[(10, 3, 3), (5, 1, 3)])),
        (8, block_with(&first)),
        (12, block_with(&[first.as_slice(), &halfway].concat())),
        (16, block_with(&[first, second].concat())),
    ];
    frames
        .into_iter()
        .map(|(t, cells)| Frame::new(t, cells))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "/tmp".into()));
    let frames = frames();
    let style = Style::default();
    std::fs::write(dir.join("draw-strip.svg"), film_strip_svg(&frames, &style)?)?;
    film_strip_png(&frames, &style, &dir.join("draw-strip-bitmap.png"))?;
    let numbered = Style {
        number_modules: true,
        ..Style::default()
    };
    std::fs::write(
        dir.join("draw-strip-numbered.svg"),
        film_strip_svg(&frames, &numbered)?,
    )?;
    animation_gif(&frames, &numbered, 400, &dir.join("draw-anim.gif"))?;
    // A low step and a pillar ahead, a goal region beyond them; the far
    // rock is out of reach of the robot and left out of the picture.
    let cells = |list: &[(i32, i32)]| list.iter().map(|&(x, y)| Cell::new(x, y)).collect();
    let world = Style {
        scenery: Scenery::new(
            cells(&[(8, 0), (9, 0), (10, 0), (10, 1), (40, 0)]),
            cells(&[(12, 0), (13, 0), (12, 1), (13, 1), (14, 0)]),
        ),
        ..Style::default()
    };
    std::fs::write(dir.join("draw-world.svg"), film_strip_svg(&frames, &world)?)?;
    film_strip_png(&frames, &world, &dir.join("draw-world.png"))?;
    animation_gif(&frames, &world, 400, &dir.join("draw-world.gif"))?;
    println!(
        "wrote draw-strip.svg, draw-strip-bitmap.png, draw-strip-numbered.svg, draw-anim.gif, \
         draw-world.svg, draw-world.png, draw-world.gif in {}",
        dir.display()
    );
    Ok(())
}
