//! `srmr`: simulate, control and learn self-reconfigurable modular robots.

use std::process::ExitCode;

fn main() -> ExitCode {
    // Ctrl-C (and SIGTERM, as Slurm sends at a time limit): finished files
    // stay, unfinished ones are removed, and none is moved into place after.
    let _ = ctrlc::set_handler(|| {
        let _held = srmr_lab::files::abandon_all();
        srmr_lab::shards::release_all();
        eprintln!("\nsrmr: interrupted; finished files are kept, unfinished ones removed");
        std::process::exit(130);
    });
    let status = srmr::run(
        std::env::args_os(),
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    ExitCode::from(status)
}
