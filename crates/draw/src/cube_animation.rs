//! Sliding cubes animated: one GIF frame per [`CubeFrame`], every frame the
//! same isometric panel (the strip's, [`crate::cubes`]) with `t = <step>`
//! above it; and one such frame as RGB pixels, for environments.

use crate::cubes::View;
use crate::delta::GifWriter;
use crate::placement::dimensions;
use crate::strip::BITMAP_AREA_LIMIT;
use crate::{output, CubeFrame, DrawError, Style};
use plotters::backend::RGBPixel;
use plotters::prelude::{BitMapBackend, IntoDrawingArea};
use std::path::Path;

/// GIF sides are 16-bit.
const GIF_SIDE_LIMIT: i64 = u16::MAX as i64;

/// An animated GIF at `path` (written whole or not at all) of `frames`
/// among `obstacles`, showing each for `frame_delay_ms` (rounded to 10 ms,
/// at most 655 s) and looping; the panel covers every frame's cubes.
pub fn cube_animation_gif(
    frames: &[CubeFrame],
    obstacles: &[[i32; 3]],
    style: &Style,
    frame_delay_ms: u32,
    path: &Path,
) -> Result<(), DrawError> {
    let movie = Movie::plan(frames, obstacles, style)?;
    // GIF delays are 16-bit hundredths of a second.
    let delay_cs = (frame_delay_ms.saturating_add(5) / 10).min(u16::MAX as u32) as u16;
    output::via_temp(path, "gif", |temp| {
        let mut gif = GifWriter::create(temp, movie.size, delay_cs)?;
        for frame in frames {
            gif.push(movie.rgb(frame, style)?)?;
        }
        gif.finish()
    })
}

/// One frame of an animation whose panel covers `window` (frames of the
/// same run) and `frame`, drawn as [`cube_animation_gif`] draws its frames,
/// as rows of RGB pixels: `(width, height, bytes)`, `3 * width * height`
/// bytes, top row first. Frames inside one window all get one size.
pub fn cube_frame_rgb(
    window: &[CubeFrame],
    frame: &CubeFrame,
    obstacles: &[[i32; 3]],
    style: &Style,
) -> Result<(u32, u32, Vec<u8>), DrawError> {
    let mut all = window.to_vec();
    all.push(frame.clone());
    let movie = Movie::plan(&all, obstacles, style)?;
    let rgb = movie.rgb(frame, style)?;
    Ok((movie.size.0, movie.size.1, rgb))
}

struct Movie {
    view: View,
    size: (u32, u32),
}

impl Movie {
    fn plan(
        frames: &[CubeFrame],
        obstacles: &[[i32; 3]],
        style: &Style,
    ) -> Result<Movie, DrawError> {
        let view = View::plan(frames, obstacles, style)?;
        let (w, h) = view.panel();
        let size = dimensions(
            w + 2 * view.pad,
            h + 2 * view.pad,
            GIF_SIDE_LIMIT,
            BITMAP_AREA_LIMIT,
        )?;
        Ok(Movie { view, size })
    }

    fn rgb(&self, frame: &CubeFrame, style: &Style) -> Result<Vec<u8>, DrawError> {
        let (w, h) = self.size;
        let mut rgb = vec![0; w as usize * h as usize * 3];
        {
            let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut rgb, self.size)
                .map_err(DrawError::backend)?;
            let root = backend.into_drawing_area();
            root.fill(&style.background).map_err(DrawError::backend)?;
            let pad = self.view.pad;
            self.view.draw(&root, (pad, pad), frame, style)?;
            root.present().map_err(DrawError::backend)?;
        }
        Ok(rgb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs::File;

    fn pair(step: usize, x: i32) -> CubeFrame {
        CubeFrame {
            step,
            cells: vec![[x, 0, 0], [x + 1, 0, 0], [x, 0, 1]],
        }
    }

    #[test]
    fn one_gif_frame_per_frame_all_of_one_size() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cubes.gif");
        let frames = [pair(0, 0), pair(1, 1), pair(2, 1), pair(3, 4)];
        cube_animation_gif(&frames, &[], &Style::default(), 200, &path).unwrap();
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options.read_info(File::open(&path).unwrap()).unwrap();
        let mut delays = Vec::new();
        while let Some(f) = decoder.read_next_frame().unwrap() {
            delays.push(f.delay);
        }
        assert_eq!(delays, [20; 4]);
        let (w, h, first) = cube_frame_rgb(&frames, &frames[0], &[], &Style::default()).unwrap();
        assert_eq!((w as u16, h as u16), (decoder.width(), decoder.height()));
        assert_eq!(first.len(), 3 * w as usize * h as usize);
        let (w2, h2, last) = cube_frame_rgb(&frames, &frames[3], &[], &Style::default()).unwrap();
        assert_eq!((w, h), (w2, h2));
        assert_ne!(first, last);
        // Module 0's front face is in the picture in its own colour.
        let c = Style::default().palette[0];
        assert!(first.chunks(3).any(|p| p == [c.0, c.1, c.2]));
    }

    #[test]
    fn errors_write_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("none.gif");
        let style = Style::default();
        assert!(cube_animation_gif(&[], &[], &style, 100, &path).is_err());
        let sunk = CubeFrame {
            step: 0,
            cells: vec![[0, 0, -2]],
        };
        assert!(cube_animation_gif(&[sunk.clone()], &[], &style, 100, &path).is_err());
        assert!(cube_frame_rgb(&[], &sunk, &[], &style).is_err());
        let missing = dir.path().join("no-such-dir").join("x.gif");
        assert!(cube_animation_gif(&[pair(0, 0)], &[], &style, 100, &missing).is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
