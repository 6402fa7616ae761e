//! `srmr`'s command line as a library: [`run`] parses the arguments into
//! validated configs and runs the command, writing what it prints to the
//! writer it is given, so that tests (and the fuzzing harness) run srmr in
//! process exactly as the binary does.
//!
//! ```
//! let mut out = Vec::new();
//! let status = srmr::run(["srmr", "play", "--modules", "6", "--steps", "5"], &mut out, &mut Vec::new());
//! assert_eq!(status, 0);
//! assert!(String::from_utf8(out).unwrap().starts_with("reward"));
//! ```

mod adapt;
mod cells;
mod cli;
mod config;
mod controller;
mod cubes;
mod eval;
mod export;
mod inspect;
mod limits;
mod play;
mod progress;
mod reproduce;
mod rules;
mod run;
mod slurm;
mod status;
mod sweep;
mod train;
mod view;
mod world;

pub use cli::Cli;
pub use limits::{MAX_FRAME_CELLS, MAX_THREADS};

use clap::Parser;
use std::ffi::OsString;
use std::io::Write;

/// Runs srmr with `args` (the program name first). What the command prints
/// goes to `out`, errors to `err`. Returns the exit status: 0 on success, 2
/// for bad input or an output that cannot be written (with `file:line:
/// what is wrong` on `err`), and clap's status for `--help` and usage errors.
pub fn run<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = if e.use_stderr() {
                write!(err, "{}", e.render())
            } else {
                write!(out, "{}", e.render())
            };
            return e.exit_code().clamp(0, 255) as u8;
        }
    };
    let result = match &cli.command {
        cli::Command::Inspect(args) => inspect::run(args, out),
        cli::Command::Play(args) => play::run(args, out),
        cli::Command::Train(args) => train::run(args, out),
        cli::Command::Eval(args) => eval::run(args, out),
        cli::Command::Rules(args) => rules::run(args, out),
        cli::Command::Reproduce(args) => reproduce::run(args, out),
        cli::Command::Report(args) => reproduce::report(args, out),
        cli::Command::Status(args) => status::run(args, out),
        cli::Command::Sweep(args) => sweep::run(args, out),
        cli::Command::World(args) => world::run(args, out),
        cli::Command::Export(args) => export::run(args, out),
        cli::Command::Adapt(args) => adapt::run(args, out),
        cli::Command::View(args) => view::run(args, out),
    };
    match result.and_then(|()| out.flush().map_err(anyhow::Error::from)) {
        Ok(()) => 0,
        // Whoever read the output stopped (`srmr ... | head`): not an error.
        Err(e) if broken_pipe(&e) => 0,
        Err(e) => {
            let _ = writeln!(err, "srmr: error: {e:#}");
            // Every failure here comes from what the user asked for: bad
            // input, or an output that cannot be written.
            2
        }
    }
}

fn broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
