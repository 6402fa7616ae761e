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

/// Module-steps from which a single run shows its progress step by step.
pub const LONG_RUN: u64 = 20_000_000;

/// Moves a bar on at the end of every step.
pub struct Steps<'a>(pub &'a ProgressBar);

impl Observer for Steps<'_> {
    fn step_end(&mut self, _t: usize, _robot: &Robot) {
        self.0.inc(1);
    }
}
