//! `srmr rules`: a learned policy distilled into the rules that matter.

use crate::cli::RulesArgs;
use crate::progress;
use anyhow::{bail, Result};
use srmr_draw::{rules_svg, Style};
use srmr_lab::files::Output;
use srmr_learn::{distill_with, PolicyFile, TestProtocol, MAX_RUNS};
use std::io::Write;

pub fn run(args: &RulesArgs, out: &mut dyn Write) -> Result<()> {
    if args.top == 0 || !(1..=MAX_RUNS).contains(&args.runs) {
        bail!("--top must be at least 1, and --runs from 1 to {MAX_RUNS} (srmr's limit)");
    }
    let file = PolicyFile::read(&args.policy)?;
    let svg = args.svg.as_deref().map(Output::create).transpose()?;
    let world = file.config.world();
    let protocol = TestProtocol {
        runs: args.runs,
        ..file.config.test
    };
    let bar = progress::test_runs(protocol.runs, protocol.steps, world.start.len());
    let distilled = distill_with(&file, &world, &protocol, args.seed, args.top, &mut || {
        bar.inc(1)
    });
    bar.finish_and_clear();
    if let Some(mut svg) = svg {
        let pictures = srmr_lab::report::rule_pictures(&distilled);
        svg.write(rules_svg(&pictures, &Style::default())?.as_bytes())?;
        svg.commit()?;
    }
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&distilled)?)?;
    } else {
        write!(out, "{}", distilled.to_text())?;
    }
    Ok(())
}
