//! Command-line arguments, parsed by clap and then checked into configs.

use clap::{Args, Parser, Subcommand};
use srmr_lattice::TurnOrder;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "srmr",
    version,
    about = "Simulate, control and learn self-reconfigurable modular robots (sliding-square model)",
    after_help = LIMITS
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The limits every input is checked against before any work (the README
/// says why each is what it is).
const LIMITS: &str =
    "Limits (larger inputs are refused with exit status 2; why: docs/robustness.md):
  modules a robot    1,000,000, in a grid of at most 2^28 cells (bounding box and margins)
  steps a run        10,000,000   (the centre of mass of every step is kept)
  episodes a trial   10,000,000   (IGAPS stages included; the curve is kept)
  test runs          1,000,000    trials a condition  10,000    threads  256
  pictures           2^25 module positions kept (frames x modules)
  files              shapes 16 MiB; rules, TOML, manifests 1 MiB; policies, trials 96 MiB
  values             1,179,648 parameters a policy; init_scale, partial_strength,
                     alpha and beta at most 1e6 in size";

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Show every module's observation, executable moves and pre-screened actions.
    Inspect(InspectArgs),
    /// Run a controller on a robot and print the reward; optionally show, draw or trace the run.
    Play(PlayArgs),
    /// Learn a policy (one trial): writes the policy (JSON) and the learning curve (CSV).
    Train(TrainArgs),
    /// Test a policy or controller over many runs: reward, stuck and frozen runs.
    Eval(EvalArgs),
    /// Distill a learned policy into the rules that matter (like the paper's table 1).
    Rules(RulesArgs),
    /// Run the paper's experiments (all, or the IDs given) and write the report.
    Reproduce(ReproduceArgs),
    /// Build the report from the trials in a results directory.
    Report(ReportArgs),
    /// Trials done, shards running and trials missing in a results directory
    /// filled by any number of jobs (local shards or Slurm tasks).
    Status(StatusArgs),
    /// Sensitivity sweep: train with config keys set to each value of a grid,
    /// several trials per point, and write a table and plot per key.
    Sweep(SweepArgs),
    /// Build a world (a terrain around the start block) and print or write it as a shape file.
    World(WorldCommandArgs),
    /// Write a learned policy, and one module's GAPS learner, as C99 for the robot's microcontroller.
    Export(ExportArgs),
    /// Learn through changes (modules that fail, leave or join; terrain and
    /// task that change): keep learning, freeze, or start over (docs/adapt.md).
    Adapt(AdaptArgs),
    /// Watch, edit and probe a robot in the browser: starts a local web server (docs/view.md).
    View(ViewArgs),
}

/// The world and the task (docs/worlds.md).
#[derive(Args, Debug, Clone, Default)]
pub struct WorldArgs {
    /// Terrain: `flat`, `step:height=H[,at=X,length=L]`, `stairs:rise=R,run=W,count=N`,
    /// `wall:height=H[,thickness=T]`, `tunnel:height=H[,length=L]`,
    /// `rough:height=H[,length=L,seed=S]` (each with `at=X`), or a shape file with `X` obstacles.
    #[arg(long, value_name = "SPEC")]
    pub world: Option<String>,
    /// Task: `locomotion[:direction=E|W|N|S]`, `goal:x=X,y=Y[,x2=X2,y2=Y2]`,
    /// or `shape:FILE[,absolute][,dx=DX,dy=DY]` (form the file's `#` cells).
    #[arg(long, value_name = "SPEC")]
    pub task: Option<String>,
}

#[derive(Args, Debug)]
pub struct WorldCommandArgs {
    /// The terrain, as for `--world` (e.g. `step:height=2`).
    pub terrain: String,
    /// Modules of the start block.
    #[arg(long, value_name = "N", default_value_t = 15)]
    pub modules: usize,
    /// 3: the start block of cubes among the terrain extruded across y, as
    /// a 3D shape file (docs/cubes.md K11).
    #[arg(long, value_name = "2|3", default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub dimensions: u8,
    /// Write the shape file here instead of printing it.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct InspectArgs {
    /// Shape file: one line per row, top row first, `#` a module, `X` an
    /// obstacle, `.` or space empty. Or a JSON cell list, `{"cells": [[x,
    /// y, z], ...], "obstacles": [...]}` (3D, docs/cubes.md) or of `[x, y]`
    /// (2D), reported as JSON: each module's cell, the offsets it sees and
    /// the target of every move that would execute.
    pub shape: PathBuf,
    /// Print JSON instead of the picture and table.
    #[arg(long)]
    pub json: bool,
}

/// Which controller to run.
#[derive(Args, Debug, Clone)]
pub struct ControllerArgs {
    /// A shipped controller: `hand` (the hand-designed gait) or `random`.
    #[arg(long, value_name = "NAME", conflicts_with_all = ["rules", "policy"], default_value = "hand")]
    pub controller: String,
    /// A rule file (see `crates/control/rules/hand.rules` for the format).
    #[arg(long, value_name = "FILE", conflicts_with = "policy")]
    pub rules: Option<PathBuf>,
    /// A policy file written by `srmr train` (sampled at its final beta).
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
}

/// Which robot, and how an episode runs.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Start from the block of N modules (SPEC section 6), at most 1,000,000 [default: 15, or the policy's].
    #[arg(long, value_name = "N", conflicts_with = "shape")]
    pub modules: Option<usize>,
    /// Start from the robot in a shape file.
    #[arg(long, value_name = "FILE")]
    pub shape: Option<PathBuf>,
    /// Time steps T, at most 10,000,000 [default: 50, or the policy's test length].
    #[arg(long, value_name = "T")]
    pub steps: Option<usize>,
    /// Seed of the random generator.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Turn order inside a step: shuffled, fixed or random [default: shuffled, or the policy's test order].
    #[arg(long)]
    pub order: Option<TurnOrder>,
    #[command(flatten)]
    pub world: WorldArgs,
}

#[derive(Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub controller: ControllerArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// Port to listen on (0: any free port).
    #[arg(long, value_name = "P", default_value_t = 8765)]
    pub port: u16,
    /// Address to listen on. Anything but loopback lets others on the
    /// network drive the viewer: srmr warns.
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    pub host: std::net::IpAddr,
}

#[derive(Args, Debug)]
pub struct PlayArgs {
    #[command(flatten)]
    pub controller: ControllerArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// Print the robot as text after every step (or the --frames steps).
    #[arg(long)]
    pub show: bool,
    /// Write an SVG film strip of the --frames steps.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Write an animated GIF of every step (steps × modules at most 2^25).
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    /// Steps to draw, e.g. `0,10,20` (default: every step for --show, six
    /// evenly spaced steps for --svg).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub frames: Option<Vec<usize>>,
    /// Write every turn as JSON Lines.
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct TrainArgs {
    /// A TOML config; every key optional (defaults are the paper's). See `experiments/`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override a config key, e.g. `--set prescreen=true --set test.steps=100`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Learner: gaps, llgaps, q-learning or sarsa.
    #[arg(long)]
    pub learner: Option<String>,
    /// Modules of the start block.
    #[arg(long, value_name = "N")]
    pub modules: Option<usize>,
    /// Learning episodes, at most 10,000,000.
    #[arg(long, value_name = "E")]
    pub episodes: Option<u64>,
    /// Steps per episode.
    #[arg(long, value_name = "T")]
    pub steps: Option<usize>,
    /// centralized or distributed.
    #[arg(long)]
    pub mode: Option<String>,
    /// 2 (sliding squares, the paper's) or 3 (sliding cubes, docs/cubes.md).
    #[arg(long, value_name = "D")]
    pub dimensions: Option<u8>,
    #[command(flatten)]
    pub world: WorldArgs,
    /// Seed of the trial.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Where to write the policy.
    #[arg(long, value_name = "FILE", default_value = "policy.json")]
    pub out: PathBuf,
    /// Where to write the learning curve [default: OUT with `.curve.csv`].
    #[arg(long, value_name = "FILE")]
    pub curve: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Check the config and the output paths, print the resolved config
    /// (every default filled in) as TOML, and learn nothing.
    #[arg(long)]
    pub check: bool,
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub controller: ControllerArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// Number of test runs K, at most 1,000,000.
    #[arg(long, value_name = "K", default_value_t = 100)]
    pub runs: u64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct RulesArgs {
    /// A policy file written by `srmr train`.
    pub policy: PathBuf,
    /// How many rules: the observations met most often in test runs.
    #[arg(long, default_value_t = 8)]
    pub top: usize,
    /// Test runs to count observations in.
    #[arg(long, default_value_t = 20)]
    pub runs: u64,
    /// Seed of the test runs.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the rules as an SVG figure.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A policy file written by `srmr train`.
    pub policy: PathBuf,
    /// The folder to write the C files in (made if missing); files of the same names are replaced.
    #[arg(long = "c", value_name = "DIR")]
    pub dir: PathBuf,
    /// Whose policy: a module's, of a distributed file (a centralized file has one, module 0).
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub module: usize,
}

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Experiment IDs (e.g. fig6 table2); none means the whole catalogue.
    pub ids: Vec<String>,
    /// `quick` (minutes), `paper` (the paper's sizes) or `tiny` (a smoke test).
    #[arg(long, default_value = "quick")]
    pub scale: String,
    /// Results directory [default: results/SCALE].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Trials run in parallel, at most 256 [default: the number of cores].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Run only every N-th trial starting at I (0 <= I < N), e.g. `--shard 0/4`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// The experiment catalogue.
    #[arg(long, value_name = "DIR", default_value = "experiments")]
    pub catalogue: PathBuf,
    /// Also run the pilots that choose the tuned step sizes (`tuning.toml`).
    #[arg(long)]
    pub pilot: bool,
    /// Also run every experiment's sensitivity sweeps (`[[sweep]]`).
    #[arg(long)]
    pub sweeps: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run the trials only; `srmr report DIR` builds the report later (as
    /// the report job of `--slurm` does).
    #[arg(long)]
    pub no_report: bool,
    #[command(flatten)]
    pub slurm: SlurmArgs,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// A TOML config (as for `srmr train`); every key optional.
    pub config: Option<PathBuf>,
    /// A config key and its values, e.g. `--grid alpha.start=0.003,0.01,0.03`
    /// (TOML values; several `--grid`s sweep their product, the first on the x axis).
    #[arg(long = "grid", value_name = "KEY=V1,V2,...", required = true)]
    pub grid: Vec<String>,
    /// Trials per grid point, at most 10,000.
    #[arg(long, value_name = "K", default_value_t = 3)]
    pub trials: u64,
    /// Results directory (resumable, like `reproduce`'s).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Trials run in parallel, at most 256 [default: the number of cores].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Run only every N-th trial starting at I (0 <= I < N), e.g. `--shard 0/4`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run the trials only; `srmr report DIR` builds the report later (as
    /// the report job of `--slurm` does).
    #[arg(long)]
    pub no_report: bool,
    #[command(flatten)]
    pub slurm: SlurmArgs,
}

#[derive(Args, Debug)]
pub struct AdaptArgs {
    /// A TOML config: a learning config (as for `srmr train`) with an
    /// `[adapt]` table and `[[change]]` tables (docs/adapt.md).
    pub config: PathBuf,
    /// Override a learning config key, e.g. `--set episodes=4000`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Seed of the keep and freeze arms (scratch arms mix in the change).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Output directory: adapt.json, adapt.md, curves.svg.
    #[arg(long, value_name = "DIR", default_value = "adapt")]
    pub out: PathBuf,
    /// Arms run in parallel, at most 256 [default: the number of cores].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Check the config and its changes, print the plan, and learn nothing.
    #[arg(long)]
    pub check: bool,
}

/// Submitting to Slurm (docs/slurm.md).
#[derive(Args, Debug)]
pub struct SlurmArgs {
    /// Submit the trials to Slurm as a job array over shards, and a report
    /// job after it; run again after a failure to submit only what is missing.
    #[arg(long, conflicts_with_all = ["threads", "shard", "no_report"], help_heading = "Slurm")]
    pub slurm: bool,
    /// Tasks in the job array (the shard count), at most 1,000
    /// [default: one a trial, at most 100].
    #[arg(long, value_name = "N", requires = "slurm", help_heading = "Slurm")]
    pub array: Option<usize>,
    /// Partition of both jobs (sbatch --partition).
    #[arg(long, value_name = "NAME", requires = "slurm", help_heading = "Slurm")]
    pub partition: Option<String>,
    /// Time limit of each task and of the report job (sbatch --time), e.g. 2:00:00.
    #[arg(long, value_name = "TIME", requires = "slurm", help_heading = "Slurm")]
    pub time: Option<String>,
    /// CPUs of each task: it runs that many trials at once.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 1,
        requires = "slurm",
        help_heading = "Slurm"
    )]
    pub cpus_per_task: usize,
    /// An extra `#SBATCH` line for both scripts, e.g. `--sbatch=--mem=4G` (repeatable).
    #[arg(
        long = "sbatch",
        value_name = "OPTION",
        requires = "slurm",
        allow_hyphen_values = true,
        help_heading = "Slurm"
    )]
    pub sbatch: Vec<String>,
    /// Print the scripts and the sbatch commands; submit and write nothing.
    #[arg(long, requires = "slurm", help_heading = "Slurm")]
    pub dry_run: bool,
}

#[derive(Args, Debug)]
pub struct StatusArgs {
    /// A results directory (of `srmr reproduce` or `srmr sweep`).
    pub dir: PathBuf,
    /// Count per shard of N [default: the last Slurm round's, or the running shards'].
    #[arg(long, value_name = "N")]
    pub shards: Option<usize>,
    /// Print the status as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A results directory made by `srmr reproduce`.
    pub dir: PathBuf,
    /// The experiment catalogue.
    #[arg(long, value_name = "DIR", default_value = "experiments")]
    pub catalogue: PathBuf,
}
