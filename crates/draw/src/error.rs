//! Everything that can go wrong while drawing.

use srmr_lattice::Cell;

/// Why a picture could not be made. Nothing is written to disk when one of
/// these is returned.
#[derive(thiserror::Error, Debug)]
pub enum DrawError {
    /// The frame list is empty: there is nothing to draw.
    #[error("no frames to draw")]
    NoFrames,
    /// A frame has no modules, so it has no place in the picture.
    #[error("frame {index} (step {step}) has no modules")]
    EmptyFrame { index: usize, step: usize },
    /// A module stands in the ground (`y < 0`), which no valid robot does.
    #[error("frame {index} (step {step}): module {module} at {cell} is inside the ground")]
    InGround {
        index: usize,
        step: usize,
        module: usize,
        cell: Cell,
    },
    /// A cube stands in the ground (`z < 0`), which no valid robot of
    /// sliding cubes does.
    #[error("frame {index} (step {step}): cube {module} at {cell:?} is inside the ground")]
    CubeInGround {
        index: usize,
        step: usize,
        module: usize,
        cell: [i32; 3],
    },
    /// A style knob has a value that cannot be drawn (zero cell size, empty palette...).
    #[error("invalid style: {0}")]
    InvalidStyle(&'static str),
    /// The picture would not fit the pixel limits even with 1-pixel cells.
    #[error("picture too large: {0}")]
    TooLarge(String),
    /// The bundled font could not be registered with plotters.
    #[error("the bundled DejaVu Sans font could not be loaded")]
    Font,
    /// plotters failed while drawing or encoding.
    #[error("drawing failed: {0}")]
    Backend(String),
    /// Writing or renaming the output file failed.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
}

impl DrawError {
    /// Wraps a plotters error, whose type depends on the backend.
    pub(crate) fn backend(e: impl std::fmt::Display) -> DrawError {
        DrawError::Backend(e.to_string())
    }
}
