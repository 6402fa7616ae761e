//! `srmr play`: one run of a controller, shown, drawn or traced on request.

use crate::cli::PlayArgs;
use crate::limits::MAX_FRAME_CELLS;
use crate::progress::{self, Steps, LONG_RUN};
use crate::run::RunConfig;
use anyhow::{bail, Result};
use serde::Serialize;
use srmr_draw::{
    animation_gif, cube_animation_gif, cube_strip_svg, film_strip_svg, text_frames, CubeFrame,
    Frame, Scenery, Style,
};
use srmr_lab::files::{check_distinct, commit_all, Output};
use srmr_lattice::{stream, Action, Cell, Observer, Robot, TraceLine, TurnTaken};
use std::io::Write;
use std::path::{Path, PathBuf};

pub fn run(args: &PlayArgs, out: &mut dyn Write) -> Result<()> {
    if let Some(file) = args
        .controller
        .policy
        .as_deref()
        .and_then(crate::controller::cube_policy)
    {
        return play_cubes(args, &file?, out);
    }
    let chosen = crate::controller::Chosen::from_args(&args.controller)?;
    let RunConfig {
        world,
        episode,
        seed,
        permute,
    } = RunConfig::from_args(&args.run, &chosen)?;
    let mut robot = world.start.clone();
    let mut controller = chosen.controller;
    if let Some(frames) = &args.frames {
        if let Some(bad) = frames.iter().find(|&&f| f > episode.steps) {
            bail!(
                "--frames: step {bad} is after the last step ({})",
                episode.steps
            );
        }
    }
    // Frames are kept of every step for --show and --gif, and of the steps
    // it draws (six, or --frames) for --svg alone.
    let drawing = args.show || args.svg.is_some() || args.gif.is_some();
    let keep = (!args.show && args.gif.is_none()).then(|| {
        args.frames
            .clone()
            .unwrap_or_else(|| evenly_spaced(episode.steps, 6))
    });
    let kept = match (drawing, &keep) {
        (false, _) => 0,
        (true, None) => episode.steps + 1,
        (true, Some(steps)) => steps.len(),
    };
    if kept.saturating_mul(robot.len()) > MAX_FRAME_CELLS {
        bail!(
            "drawing {kept} steps of {} modules keeps {} module positions; srmr's limit is {MAX_FRAME_CELLS} (give fewer --steps, or --svg with --frames)",
            robot.len(),
            kept.saturating_mul(robot.len())
        );
    }
    let (_, mut outputs) = outputs(&[
        ("--trace", &args.trace),
        ("--svg", &args.svg),
        ("--gif", &args.gif),
    ])?;
    let mut rng = stream(seed, 0);
    if permute {
        robot.shuffle_modules(&mut rng);
    }
    let work = (episode.steps as u64).saturating_mul(robot.len() as u64);
    let bar = progress::bar(
        episode.steps as u64,
        "{bar:40} {pos}/{len} steps, {elapsed} (eta {eta})",
        work < LONG_RUN,
    );
    let start = robot.cells().to_vec();
    let result = if drawing || args.trace.is_some() {
        let mut watch = Watch {
            frames: drawing.then(Vec::new),
            keep,
            trace: args.trace.is_some().then(|| Trace::new(outputs.remove(0))),
        };
        let result = episode.run(
            &mut robot,
            &mut controller,
            &mut rng,
            &mut (&mut watch, Steps(&bar)),
        );
        bar.finish_and_clear();
        refuse_outgrown(&robot)?;
        let mut finished = Vec::new();
        if let Some(trace) = watch.trace.take() {
            finished.push(trace.finish()?);
        }
        let frames = watch.frames.unwrap_or_default();
        let pick = |default: Vec<usize>| -> Vec<&Frame> {
            let steps = args.frames.clone().unwrap_or(default);
            frames.iter().filter(|f| steps.contains(&f.step)).collect()
        };
        if args.show {
            write!(
                out,
                "{}",
                text_frames(&pick((0..=episode.steps).collect()), &world)
            )?;
        }
        let style = Style {
            scenery: Scenery::of(&world.start, &world.task),
            ..Style::default()
        };
        if args.svg.is_some() {
            let chosen: Vec<Frame> = pick(evenly_spaced(episode.steps, 6))
                .into_iter()
                .cloned()
                .collect();
            let mut svg = outputs.remove(0);
            svg.write(film_strip_svg(&chosen, &style)?.as_bytes())?;
            finished.push(svg);
        }
        if args.gif.is_some() {
            let gif = outputs.remove(0);
            animation_gif(&frames, &style, 150, gif.temp_path())?;
            finished.push(gif);
        }
        commit_all(finished)?;
        result
    } else {
        let result = episode.run(&mut robot, &mut controller, &mut rng, &mut Steps(&bar));
        bar.finish_and_clear();
        refuse_outgrown(&robot)?;
        result
    };
    let (reward, success) = if world.task.is_east() {
        (result.reward(), None)
    } else {
        let r = world.task.rewards(&start, robot.cells()).robot;
        (r, world.task.success(robot.cells()))
    };
    let success = success.map_or(String::new(), |s| format!("  success {s:.2}"));
    writeln!(
        out,
        "reward {reward:.3}{success}  ({} modules, {} steps, order {}, seed {})",
        robot.len(),
        episode.steps,
        episode.order,
        seed
    )?;
    Ok(())
}

/// A run in which moves failed for want of room is not the model's.
fn refuse_outgrown(robot: &Robot) -> Result<()> {
    if robot.outgrown() {
        bail!(
            "the robot spread past srmr's grid limit ({} cells): moves failed for want of room, so the run is not the model's",
            srmr_lattice::limits::MAX_GRID_CELLS
        );
    }
    Ok(())
}

/// `srmr play --policy CUBES.json [--svg FILE] [--gif FILE]`: one run of a
/// 3D policy from its start robot (`crate::cubes::start`), drawn among its
/// obstacles as an isometric film strip (six frames, or --frames) and
/// animated (every step).
fn play_cubes(
    args: &PlayArgs,
    file: &srmr_learn::CubePolicyFile,
    out: &mut dyn Write,
) -> Result<()> {
    let r = &args.run;
    let (mut robot, task) = crate::cubes::start(r, file)?;
    if args.show {
        bail!("3D runs are drawn with --svg and --gif (no --show)");
    }
    let steps = r.steps.unwrap_or(file.config.test.steps);
    if steps > srmr_lattice::limits::MAX_STEPS {
        bail!(
            "--steps must be at most {}",
            srmr_lattice::limits::MAX_STEPS
        );
    }
    let strip = args
        .frames
        .clone()
        .unwrap_or_else(|| evenly_spaced(steps, 6));
    if let Some(bad) = strip.iter().find(|&&f| f > steps) {
        bail!("--frames: step {bad} is after the last step ({steps})");
    }
    // The GIF shows every step; the strip alone needs only its own.
    let keep = args.gif.is_none().then(|| strip.clone());
    let kept = keep.as_ref().map_or(steps + 1, Vec::len);
    let modules = robot.len();
    if kept.saturating_mul(modules) > MAX_FRAME_CELLS {
        bail!(
            "drawing {kept} steps of {modules} cubes keeps {} cube positions; srmr's limit is {MAX_FRAME_CELLS} (give fewer --steps, or --svg with --frames)",
            kept.saturating_mul(modules)
        );
    }
    let (named, mut outputs) = outputs(&[
        ("--trace", &args.trace),
        ("--svg", &args.svg),
        ("--gif", &args.gif),
    ])?;
    let mut frames = CubeFrames {
        keep,
        frames: Vec::new(),
        trace: args.trace.is_some().then(|| Trace::new(outputs.remove(0))),
    };
    let episode = srmr_cubes::Episode {
        steps,
        ..srmr_cubes::Episode::default()
    };
    let obstacles: Vec<[i32; 3]> = robot.obstacles().iter().map(|c| [c.x, c.y, c.z]).collect();
    let run = srmr_learn::run_cubes(
        &file.policies(),
        &mut robot,
        &task,
        &episode,
        &mut stream(r.seed, 0),
        &mut frames,
    );
    writeln!(
        out,
        "reward {:.3} ({} cubes, {steps} steps, seed {}; {} failed moves)",
        run.reward,
        robot.len(),
        r.seed,
        run.result.failed
    )?;
    let style = Style::default();
    let mut finished = Vec::new();
    if let Some(trace) = frames.trace.take() {
        finished.push(trace.finish()?);
    }
    if args.svg.is_some() {
        let chosen: Vec<CubeFrame> = frames
            .frames
            .iter()
            .filter(|f| strip.contains(&f.step))
            .cloned()
            .collect();
        let mut svg = outputs.remove(0);
        svg.write(cube_strip_svg(&chosen, &obstacles, &style)?.as_bytes())?;
        finished.push(svg);
    }
    if args.gif.is_some() {
        let gif = outputs.remove(0);
        cube_animation_gif(&frames.frames, &obstacles, &style, 150, gif.temp_path())?;
        finished.push(gif);
    }
    commit_all(finished)?;
    for (_, path) in &named {
        writeln!(out, "wrote {}", path.display())?;
    }
    Ok(())
}

/// Keeps a 3D run's frames (of the `keep` steps, or of every step) and
/// writes its trace.
struct CubeFrames {
    keep: Option<Vec<usize>>,
    frames: Vec<CubeFrame>,
    trace: Option<Trace>,
}

impl CubeFrames {
    fn take(&mut self, step: usize, robot: &srmr_cubes::Robot) {
        if self.keep.as_ref().is_none_or(|k| k.contains(&step)) {
            let cells = robot.cells().iter().map(|c| [c.x, c.y, c.z]).collect();
            self.frames.push(CubeFrame { step, cells });
        }
    }
}

impl srmr_cubes::Observer for CubeFrames {
    fn start(&mut self, robot: &srmr_cubes::Robot) {
        self.take(0, robot);
        if let Some(trace) = &mut self.trace {
            let cells: Vec<[i32; 3]> = robot.cells().iter().map(|c| [c.x, c.y, c.z]).collect();
            trace.line(&serde_json::json!({ "cells": cells }));
        }
    }
    fn turn(
        &mut self,
        t: usize,
        module: usize,
        action: srmr_cubes::Action,
        from: srmr_cubes::Cell,
        to: srmr_cubes::Cell,
    ) {
        if let Some(trace) = &mut self.trace {
            trace.line(&srmr_cubes::TraceLine::from(srmr_cubes::TurnTaken {
                t,
                module,
                action,
                from,
                to,
            }));
        }
    }
    fn step_end(&mut self, t: usize, robot: &srmr_cubes::Robot) {
        self.take(t + 1, robot);
    }
}

/// `count` steps from 0 to `steps`, evenly spaced.
/// Output paths with the flags that named them.
type Named<'a> = Vec<(&'a str, &'a Path)>;

/// The outputs the flags name, in flag order: checked distinct, and each
/// checked (its temporary file made) before the run, to be moved into
/// place only when all are written.
fn outputs<'a>(flags: &[(&'a str, &'a Option<PathBuf>)]) -> Result<(Named<'a>, Vec<Output>)> {
    let named: Vec<(&str, &Path)> = flags
        .iter()
        .filter_map(|&(flag, p)| Some((flag, p.as_deref()?)))
        .collect();
    check_distinct(&named)?;
    let created = named
        .iter()
        .map(|(_, p)| Output::create(p))
        .collect::<Result<Vec<Output>, _>>()?;
    Ok((named, created))
}

fn evenly_spaced(steps: usize, count: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..count)
        .map(|k| (k * steps + (count - 1) / 2) / (count - 1))
        .collect();
    v.dedup();
    v
}

/// Collects frames and writes the trace while the episode runs.
struct Watch {
    frames: Option<Vec<Frame>>,
    /// The only steps whose frames are kept (all when `None`).
    keep: Option<Vec<usize>>,
    trace: Option<Trace>,
}

impl Watch {
    fn keep(&mut self, step: usize, robot: &Robot) {
        if let Some(frames) = &mut self.frames {
            if self.keep.as_ref().is_none_or(|k| k.contains(&step)) {
                frames.push(Frame {
                    step,
                    cells: robot.cells().to_vec(),
                });
            }
        }
    }
}

impl Observer for &mut Watch {
    fn start(&mut self, robot: &Robot) {
        self.keep(0, robot);
        if let Some(trace) = &mut self.trace {
            let cells: Vec<[i32; 2]> = robot.cells().iter().map(|c| [c.x, c.y]).collect();
            trace.line(&serde_json::json!({ "cells": cells }));
        }
    }

    fn turn(&mut self, t: usize, module: usize, action: Action, from: Cell, to: Cell) {
        if let Some(trace) = &mut self.trace {
            trace.line(&TraceLine::from(TurnTaken {
                t,
                module,
                action,
                from,
                to,
            }));
        }
    }

    fn step_end(&mut self, t: usize, robot: &Robot) {
        self.keep(t + 1, robot);
    }
}

/// JSON Lines written to a temporary file, moved into place at the end;
/// the first write error is kept and reported then.
struct Trace {
    file: Output,
    error: Option<std::io::Error>,
}

impl Trace {
    fn new(file: Output) -> Trace {
        Trace { file, error: None }
    }

    fn line<T: Serialize>(&mut self, value: &T) {
        if self.error.is_none() {
            let w = self.file.writer();
            if let Err(e) = serde_json::to_writer(&mut *w, value)
                .map_err(std::io::Error::from)
                .and_then(|_| w.write_all(b"\n"))
            {
                self.error = Some(e);
            }
        }
    }

    /// The written trace, to be committed with the other outputs.
    fn finish(self) -> Result<Output> {
        match self.error {
            Some(e) => Err(anyhow::Error::from(e).context(format!(
                "{}: cannot write the trace",
                self.file.path().display()
            ))),
            None => Ok(self.file),
        }
    }
}
