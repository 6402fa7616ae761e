//! Writing files so that a failure leaves nothing behind.

use crate::DrawError;
use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A picture of `size` pixels drawn by `draw` into memory, written as a
/// PNG file at `path` through [`via_temp`]: the `png` crate's encoder with
/// the settings (fast deflate, a filter chosen per row) and so the bytes
/// that plotters' encoder, the `image` crate, gave.
pub(crate) fn png<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), DrawError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), DrawError>,
{
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(DrawError::backend)?;
    }
    via_temp(path, "png", |temp| {
        let file = BufWriter::new(std::fs::File::create(temp)?);
        let mut encoder = png::Encoder::new(file, size.0, size.1);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = encoder.write_header().map_err(DrawError::backend)?;
        writer.write_image_data(&rgb).map_err(DrawError::backend)?;
        writer.finish().map_err(DrawError::backend)
    })
}

/// Runs `write` on a temporary sibling of `path` whose name ends in `.ext`,
/// then renames it to `path`.
/// On any error the temporary file is removed and `path` is untouched.
pub(crate) fn via_temp<F>(path: &Path, ext: &str, write: F) -> Result<(), DrawError>
where
    F: FnOnce(&Path) -> Result<(), DrawError>,
{
    let temp = temp_sibling(path, ext)?;
    let result = write(&temp).and_then(|()| std::fs::rename(&temp, path).map_err(DrawError::from));
    if result.is_err() {
        let _ = std::fs::remove_file(&temp); // may never have been created
    }
    result
}

fn temp_sibling(path: &Path, ext: &str) -> Result<PathBuf, DrawError> {
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{} is not a file path", path.display()),
        )
    })?;
    let temp = format!(
        ".{}.{}.part.{ext}",
        name.to_string_lossy(),
        std::process::id()
    );
    Ok(path.with_file_name(temp))
}
