//! The animation: one GIF frame per [`Frame`], every frame the same window,
//! with `t = <step>` above the world.

use crate::delta::GifWriter;
use crate::frame::Window;
use crate::paint::{self, Area, Axis};
use crate::placement::{cell_size, dimensions, span, Placement};
use crate::scenery::Visible;
use crate::strip::{label, BITMAP_AREA_LIMIT};
use crate::{font, output, DrawError, Frame, Style};
use plotters::backend::RGBPixel;
use plotters::element::Text;
use plotters::prelude::{BitMapBackend, DrawingBackend, IntoDrawingArea};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// GIF sides are 16-bit.
const GIF_SIDE_LIMIT: i64 = u16::MAX as i64;

/// An animated GIF at `path` (written whole or not at all), showing each
/// frame for `frame_delay_ms` (rounded to 10 ms, at most 655 s) and looping.
/// Frames after the first store only what changed, to keep the file small.
pub fn animation_gif(
    frames: &[Frame],
    style: &Style,
    frame_delay_ms: u32,
    path: &Path,
) -> Result<(), DrawError> {
    let movie = Movie::plan(frames, style)?;
    // GIF delays are 16-bit hundredths of a second.
    let delay_cs = (frame_delay_ms.saturating_add(5) / 10).min(u16::MAX as u32) as u16;
    output::via_temp(path, "gif", |temp| {
        let mut gif = GifWriter::create(temp, movie.size, delay_cs)?;
        let (w, h) = movie.size;
        for frame in frames {
            let mut rgb = vec![0; w as usize * h as usize * 3];
            {
                let backend =
                    BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut rgb, movie.size)
                        .map_err(DrawError::backend)?;
                let root = backend.into_drawing_area();
                movie.draw(&root, frame, style)?;
                root.present().map_err(DrawError::backend)?;
            }
            gif.push(rgb)?;
        }
        gif.finish()
    })
}

/// One frame of an animation whose window covers `window` (frames of the
/// same run; the first gives the dashed start line), drawn as the GIF's
/// frames are (`t = <step>` above the world), as rows of RGB pixels:
/// `(width, height, bytes)`, `3 * width * height` bytes, top row first.
pub fn frame_rgb(
    window: &[Frame],
    frame: &Frame,
    style: &Style,
) -> Result<(u32, u32, Vec<u8>), DrawError> {
    let movie = Movie::plan(window, style)?;
    let (w, h) = movie.size;
    let mut rgb = vec![0; w as usize * h as usize * 3];
    {
        let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut rgb, movie.size)
            .map_err(DrawError::backend)?;
        let root = backend.into_drawing_area();
        movie.draw(&root, frame, style)?;
        root.present().map_err(DrawError::backend)?;
    }
    Ok((w, h, rgb))
}

struct Movie {
    pad: i32,
    world: Placement,
    axis: Option<Axis>,
    start_x: i32,
    scenery: Visible,
    size: (u32, u32),
}

impl Movie {
    fn plan(frames: &[Frame], style: &Style) -> Result<Movie, DrawError> {
        style.check()?;
        font::ensure_registered()?;
        let window = Window::of(frames, style)?;
        let em = style.font_px as f64;
        let pad = (em * 0.5).round().max(6.0) as i64;
        let header = (em * 1.6).ceil() as i64;
        let cell = cell_size(&window, style, 2 * pad)?;
        let axis = match style.axis {
            true => Some(Axis::plan(cell, window.x_min, window.x_max, style)?),
            false => None,
        };
        let axis_h = axis.as_ref().map_or(0, Axis::height);
        let w = 2 * pad + span(window.width(), cell);
        let h = pad + header + span(window.height(), cell) + axis_h + pad;
        let size = dimensions(w, h, GIF_SIDE_LIMIT, BITMAP_AREA_LIMIT)?;
        let world = Placement {
            window,
            cell,
            left: pad as i32,
            top: (pad + header) as i32,
        };
        let start_x = frames[0].cells.iter().map(|c| c.x).min().unwrap_or(0);
        Ok(Movie {
            pad: pad as i32,
            world,
            axis,
            start_x,
            scenery: Visible::of(&style.scenery, &window),
            size,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        frame: &Frame,
        style: &Style,
    ) -> Result<(), DrawError> {
        root.fill(&style.background).map_err(DrawError::backend)?;
        let p = &self.world;
        paint::world(root, p, frame, self.start_x, &self.scenery, style)?;
        let em = style.font_px as f64;
        let ink = font::text(em, style.text, Pos::new(HPos::Left, VPos::Center));
        // Centred in the header band between the top padding and the world.
        let at = (p.left, font::centred_y((self.pad + p.top) / 2, em));
        root.draw(&Text::new(label(frame), at, ink))
            .map_err(DrawError::backend)?;
        if let Some(axis) = &self.axis {
            axis.draw(root, p, style)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenery;
    use srmr_lattice::Cell;
    use std::fs::File;

    fn row(step: usize, x: i32, n: i32) -> Frame {
        Frame::new(step, (0..n).map(|i| Cell::new(x + i, 0)).collect())
    }

    /// Width, height, and each frame's delay (1/100 s) and RGBA pixels.
    fn decode(path: &Path) -> (u16, u16, Vec<(u16, Vec<u8>)>) {
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options.read_info(File::open(path).unwrap()).unwrap();
        let mut frames = Vec::new();
        while let Some(f) = decoder.read_next_frame().unwrap() {
            frames.push((f.delay, f.buffer.to_vec()));
        }
        (decoder.width(), decoder.height(), frames)
    }

    #[test]
    fn one_gif_frame_per_frame_with_a_label() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.gif");
        let frames = [row(0, 0, 3), row(1, 1, 3), row(2, 2, 3), row(7, 4, 3)];
        animation_gif(&frames, &Style::default(), 250, &path).unwrap();
        let (w, h, decoded) = decode(&path);
        assert_eq!(decoded.len(), 4);
        assert!(decoded.iter().all(|(delay, _)| *delay == 25));
        // Window x = -1..=7 at 20 px plus 8 px padding each side.
        assert_eq!(w, 9 * 20 + 1 + 16);
        // The label sits in the header band above the world: dark pixels there.
        let header_rows = 8 + 16;
        let dark = decoded[0].1[..(w as usize * header_rows * 4)]
            .chunks(4)
            .filter(|p| p[0] < 100)
            .count();
        assert!(dark > 30, "only {dark} dark pixels where `t = 0` should be");
        assert!(h > 0);
    }

    /// What a viewer shows after each frame: every image pasted at its
    /// offset over the last, transparent pixels left alone.
    fn composite(path: &Path) -> Vec<Vec<u8>> {
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options.read_info(File::open(path).unwrap()).unwrap();
        let width = decoder.width() as usize;
        let mut canvas = vec![0u8; width * decoder.height() as usize * 4];
        let mut shown = Vec::new();
        while let Some(f) = decoder.read_next_frame().unwrap() {
            for (i, px) in f.buffer.chunks_exact(4).enumerate() {
                let (x, y) = (
                    f.left as usize + i % f.width as usize,
                    f.top as usize + i / f.width as usize,
                );
                if px[3] != 0 {
                    canvas[(y * width + x) * 4..][..4].copy_from_slice(px);
                }
            }
            shown.push(
                canvas
                    .chunks_exact(4)
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .collect(),
            );
        }
        shown
    }

    /// Each frame's picture as RGB pixels, as `animation_gif` draws it.
    fn pictures(frames: &[Frame], style: &Style) -> Vec<Vec<u8>> {
        let movie = Movie::plan(frames, style).unwrap();
        let (w, h) = movie.size;
        let draw = |frame| {
            let mut rgb = vec![0; w as usize * h as usize * 3];
            {
                let backend =
                    BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut rgb, movie.size)
                        .unwrap();
                movie
                    .draw(&backend.into_drawing_area(), frame, style)
                    .unwrap();
            }
            rgb
        };
        frames.iter().map(draw).collect()
    }

    #[test]
    fn difference_frames_rebuild_every_picture_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.gif");
        let frames = [row(0, 0, 4), row(1, 1, 4), row(2, 1, 4), row(13, 3, 4)];
        let cells = |l: &[(i32, i32)]| l.iter().map(|&(x, y)| Cell::new(x, y)).collect();
        let among = Style {
            scenery: Scenery::new(cells(&[(8, 0), (8, 1), (-2, 0)]), cells(&[(2, 1), (3, 1)])),
            ..Style::default()
        };
        for style in [Style::default(), among] {
            animation_gif(&frames, &style, 100, &path).unwrap();
            for ((frame, shown), drawn) in frames
                .iter()
                .zip(composite(&path))
                .zip(pictures(&frames, &style))
            {
                assert!(drawn == shown, "frame t = {} differs", frame.step);
            }
        }
    }

    #[test]
    fn scenery_shows_in_every_frame_and_nothing_else_changes_without_it() {
        let walker: Vec<Frame> = [(0, 0), (4, 2), (9, 3)]
            .iter()
            .map(|&(t, x)| Frame::new(t, (0..5).map(|i| Cell::new(x + i % 3, i / 3)).collect()))
            .collect();
        // Drawn before obstacles and outlines existed.
        let plain = pictures(&walker, &Style::default()).concat();
        let fnv = plain.iter().fold(0xcbf29ce484222325_u64, |h, &b| {
            (h ^ b as u64).wrapping_mul(0x100000001b3)
        });
        assert_eq!(fnv, 0x59e31399b4c24da);
        let style = Style {
            scenery: Scenery::new(vec![Cell::new(7, 0)], vec![Cell::new(9, 0)]),
            ..Style::default()
        };
        for rgb in pictures(&walker, &style) {
            for c in [style.obstacle, style.obstacle_hatch, style.outline] {
                let px = [c.0, c.1, c.2];
                assert!(rgb.chunks(3).any(|p| p == px), "{c:?} in every frame");
            }
        }
    }

    #[test]
    fn wide_runs_shrink_to_the_width_cap() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("wide.gif");
        animation_gif(
            &[row(0, 0, 15), row(1, 200, 15)],
            &Style::default(),
            100,
            &path,
        )
        .unwrap();
        let (w, _, decoded) = decode(&path);
        assert!(w <= 1600 && w > 1000, "width {w}");
        assert_eq!(decoded.len(), 2);
    }

    #[test]
    fn errors_write_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("none.gif");
        assert!(matches!(
            animation_gif(&[], &Style::default(), 100, &path),
            Err(DrawError::NoFrames)
        ));
        let sunk = Frame::new(0, vec![Cell::new(0, -1)]);
        assert!(matches!(
            animation_gif(&[sunk], &Style::default(), 100, &path),
            Err(DrawError::InGround { .. })
        ));
        let missing = dir.path().join("no-such-dir").join("x.gif");
        assert!(animation_gif(&[row(0, 0, 2)], &Style::default(), 100, &missing).is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn huge_delays_are_capped_not_overflowed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("slow.gif");
        animation_gif(&[row(0, 0, 2)], &Style::default(), u32::MAX, &path).unwrap();
        assert_eq!(decode(&path).2[0].0, u16::MAX);
    }
}
