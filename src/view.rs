//! `srmr view`: the robot in the browser, served by srmr-view.

use crate::cli::ViewArgs;
use crate::controller::Chosen;
use crate::run::RunConfig;
use anyhow::{bail, Result};
use srmr_view::{App, Loaded};
use std::io::Write;
use std::net::SocketAddr;

pub fn run(args: &ViewArgs, out: &mut dyn Write) -> Result<()> {
    if let Some(path) = &args.controller.policy {
        if crate::controller::cube_policy(path).is_some() {
            bail!(
                "{}: a 3D policy; srmr view shows 2D robots only (for now)",
                path.display()
            );
        }
    }
    let chosen = Chosen::from_args(&args.controller)?;
    let RunConfig {
        world,
        episode,
        seed,
        ..
    } = RunConfig::from_args(&args.run, &chosen)?;
    let name = match (&args.controller.policy, &args.controller.rules) {
        (Some(p), _) | (None, Some(p)) => p.display().to_string(),
        (None, None) => args.controller.controller.clone(),
    };
    let loaded = Loaded {
        name,
        controller: chosen.controller,
    };
    let mut app = App::new(world, episode, seed, loaded).map_err(anyhow::Error::msg)?;
    if !args.host.is_loopback() {
        writeln!(
            out,
            "warning: listening on {}: anyone who can reach this machine can drive the viewer",
            args.host
        )?;
    }
    let addr = SocketAddr::new(args.host, args.port);
    let mut ready = Ok(());
    srmr_view::serve(&mut app, addr, |bound| {
        ready = writeln!(out, "srmr view: http://{bound}/ (Ctrl-C stops it)")
            .and_then(|()| out.flush());
    })?;
    Ok(ready?)
}
