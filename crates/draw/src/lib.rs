//! Pictures of srmr robots for papers and slides, drawn with plotters.
//!
//! A [`Frame`] is the robot at one time step (module `i` at `cells[i]`);
//! [`Recorder`] collects frames while an [`srmr_lattice::Episode`] runs.
//!
//! - [`film_strip_svg`] / [`film_strip_png`]: the frames stacked
//!   vertically, one row each, labelled `t = <step>` on the left, like the
//!   paper's figures 5b and 8. [`frame_svg`]: one frame, with the
//!   [`CellGrid`] that finds the cell under a pixel (for `srmr view`).
//! - [`animation_gif`]: one GIF frame per [`Frame`], labelled the same way
//!   above the world; frames after the first store only the pixels that
//!   changed, so long runs stay small.
//! - [`cube_strip_svg`] / [`cube_strip_png`], [`cube_animation_gif`],
//!   [`cube_frame_rgb`], [`cube_frame_svg`]: robots of sliding cubes (`docs/cubes.md`), each
//!   [`CubeFrame`] an isometric panel (East to the lower right, `+y` to the
//!   upper right), cubes back to front with only their visible faces.
//! - [`learning_curves_svg`] / [`learning_curves_png`]: a [`CurveFigure`]
//!   of learning curves ([`Series`]) with standard-error bars, as in the
//!   paper's figures 6, 7 and 10.
//!
//! Every frame shows the same world window: the union bounding box of all
//! frames' cells plus a one-cell margin West, East and North, over one row
//! of ground (`y = -1`), so motion East reads across frames. Cell `(x, y)`
//! is a unit square, `y` grows upward. Modules are coloured by index (the
//! same module has the same colour in every frame); a dashed line marks the
//! robot's West edge in the first frame, and numbered ticks under the
//! picture give `x` at cell centres. [`Style`] holds the knobs.
//!
//! The world around the robot is a [`Scenery`] in [`Style::scenery`]
//! (empty by default, which draws exactly the flat-ground pictures):
//! obstacle cells are drawn as hatched squares with a dark border, and the
//! cells of a goal region or target shape ([`srmr_lattice::Task::outline`])
//! as a tint with a crimson line around the region, under the modules.
//! Scenery cells widen the window only when they are near the robot:
//! obstacles within [`Style::obstacle_reach`] (default 4) cells West, East
//! or North of the robot's bounding box over all frames, outline cells
//! within [`Style::outline_reach`] (default 64); the margin is added after.
//! So a 100,000-column terrain shows only its part around the robot, and
//! any scenery cell inside the window is drawn, near or not.
//!
//! Text in bitmaps uses the bundled DejaVu Sans (registered with plotters
//! as `sans-serif`, see `assets/DejaVuSans-LICENSE.txt`); SVGs ask the
//! viewer for its `sans-serif`. Bad input is a [`DrawError`], never a
//! panic, and a failed call writes no file.
//!
//! ```
//! use srmr_draw::{film_strip_svg, Frame, Scenery, Style};
//! use srmr_lattice::Cell;
//!
//! let block = |dx: i32| (0..4).map(|i| Cell::new(i % 2 + dx, i / 2)).collect();
//! let frames = [Frame::new(0, block(0)), Frame::new(10, block(3))];
//! let svg = film_strip_svg(&frames, &Style::default())?;
//! assert!(svg.starts_with("<svg") && svg.contains("t = 10"));
//! assert!(film_strip_svg(&[], &Style::default()).is_err());
//!
//! // A step ahead of the robot and a goal beyond it (usually
//! // `Scenery::of(&robot, &task)`).
//! let world = Style {
//!     scenery: Scenery::new(vec![Cell::new(6, 0)], vec![Cell::new(8, 0), Cell::new(8, 1)]),
//!     ..Style::default()
//! };
//! assert_ne!(film_strip_svg(&frames, &world)?, svg);
//! # Ok::<(), srmr_draw::DrawError>(())
//! ```

mod animation;
mod cube_animation;
mod cubes;
mod curves;
mod delta;
mod error;
mod font;
mod frame;
mod iso;
mod output;
mod paint;
mod placement;
mod rules;
mod scenery;
mod strip;
mod style;
mod text;

pub use animation::{animation_gif, frame_rgb};
pub use cube_animation::{cube_animation_gif, cube_frame_rgb};
pub use cubes::{cube_frame_svg, cube_strip_png, cube_strip_svg, CubeFrame};
pub use curves::{
    learning_curves_png, learning_curves_svg, CurveFigure, Series, CURVE_SIZE, DODGE_PX,
};
pub use error::DrawError;
pub use frame::{Frame, Recorder};
pub use plotters::style::RGBColor;
pub use rules::{rules_png, rules_svg, RulePicture};
pub use scenery::Scenery;
pub use strip::{film_strip_png, film_strip_svg, frame_svg, CellGrid};
pub use style::{palette20, Style};
pub use text::text_frames;
