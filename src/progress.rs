//! Progress bars on standard error (drawn only when it is a terminal).

use indicatif::{ProgressBar, ProgressStyle};
use srmr_lattice::{Observer, Robot};

/// A bar of `len` items, or a hidden one when `quiet`.
pub fn bar(len: u64, template: &str, quiet: bool) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(len)
    };
    bar.set_style(ProgressStyle::with_template(template).expect("valid template"));
    bar
}

/// Module-steps from which a command shows its progress (about a second).
pub const LONG_RUN: u64 = 20_000_000;

/// A bar of `runs` test runs of `steps` steps of `modules` modules (each a
/// sampled run and a greedy one), shown when they are long.
pub fn test_runs(runs: u64, steps: usize, modules: usize) -> ProgressBar {
    let work = runs
        .saturating_mul(2 * steps as u64)
        .saturating_mul(modules as u64);
    bar(
        runs,
        "{bar:40} {pos}/{len} test runs, {elapsed} (eta {eta})",
        work < LONG_RUN,
    )
}

/// Moves a bar on at the end of every step.
pub struct Steps<'a>(pub &'a ProgressBar);

impl Observer for Steps<'_> {
    fn step_end(&mut self, _t: usize, _robot: &Robot) {
        self.0.inc(1);
    }
}
