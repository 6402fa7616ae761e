//! Limits of the command line's own (the model's, the learners' and the
//! catalogue's are in their crates): each flag is checked against them
//! before any work.

/// Threads of `srmr reproduce` (256): more than the cores gains nothing,
/// and each thread reserves a stack.
pub const MAX_THREADS: usize = 256;

/// Module positions kept for pictures: the frames drawn (`--show`, `--svg`,
/// `--gif`) times the modules, at most 2^25 (256 MiB).
pub const MAX_FRAME_CELLS: usize = 1 << 25;
