//! `srmr view`: the robot in the browser, served by srmr-view.

use crate::cli::ViewArgs;
use crate::controller::Chosen;
use crate::run::RunConfig;
use anyhow::{bail, Result};
use srmr_view::{Api, App, CubeApp, CubeLoaded, Loaded};
use std::io::Write;
use std::net::SocketAddr;
use std::path::Path;

pub fn run(args: &ViewArgs, out: &mut dyn Write) -> Result<()> {
    if let Some(path) = &args.controller.policy {
        if let Some(file) = crate::controller::cube_policy(path) {
            return view_cubes(args, path, &file?, out);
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
    serve(&mut app, args, out)
}

/// A 3D policy's robot (`srmr play --policy CUBES.json`'s), in isometric view.
fn view_cubes(
    args: &ViewArgs,
    path: &Path,
    file: &srmr_learn::CubePolicyFile,
    out: &mut dyn Write,
) -> Result<()> {
    let r = &args.run;
    let (robot, task) = crate::cubes::start(r, file)?;
    let steps = r.steps.unwrap_or(file.config.test.steps);
    if !(1..=srmr_lattice::limits::MAX_STEPS).contains(&steps) {
        bail!(
            "--steps must be from 1 to {}",
            srmr_lattice::limits::MAX_STEPS
        );
    }
    let loaded = CubeLoaded::policy(file, &path.display().to_string());
    let mut app = CubeApp::new(robot, task, steps, r.seed, loaded).map_err(anyhow::Error::msg)?;
    serve(&mut app, args, out)
}

/// Serves `app` where the arguments say, printing its address.
fn serve(app: &mut dyn Api, args: &ViewArgs, out: &mut dyn Write) -> Result<()> {
    if !args.host.is_loopback() {
        writeln!(
            out,
            "warning: listening on {}: anyone who can reach this machine can drive the viewer",
            args.host
        )?;
    }
    let addr = SocketAddr::new(args.host, args.port);
    let mut ready = Ok(());
    srmr_view::serve(app, addr, |bound| {
        ready = writeln!(out, "srmr view: http://{bound}/ (Ctrl-C stops it)")
            .and_then(|()| out.flush());
    })?;
    Ok(ready?)
}
