//! srmr's command line end to end: each module tests one command or
//! capability through the built binary (or `srmr::run` in process). One
//! test binary instead of one a file: the suite links once.
//! (`tests/robustness.rs`, `tests/worlds.rs` and `tests/fuzz` stay apart:
//! they cap the process's memory with an allocator of their own.)

#[path = "../common/trials.rs"]
mod trials;

mod adapt;
mod browser;
mod cli;
mod cubes;
mod cubes_worlds;
mod export;
mod golden;
mod python;
mod reproduce;
mod slurm;
mod submit;
mod sweep;
mod train;
mod view;

/// Held by the Python package's test (its build loads both cores) and the
/// browser test, so that the browser's timings are not taken beside a build.
pub static HEAVY: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// [`HEAVY`], also after a test that held it failed.
pub fn heavy() -> std::sync::MutexGuard<'static, ()> {
    HEAVY.lock().unwrap_or_else(|p| p.into_inner())
}
