//! Film strips of sliding cubes: `cargo run --release -p srmr-draw --example
//! cubes -- OUT.svg [random|learned] [SEED]`: 27 cubes under the random
//! controller, or 8 cubes under GAPS after 50,000 episodes. An OUT ending
//! in `.png` writes the strip as PNG, in `.gif` the animation.

use srmr_cubes::{Cell, Episode, Observer, Robot, Uniform};
use srmr_draw::{cube_animation_gif, cube_strip_png, cube_strip_svg, CubeFrame, Style};
use srmr_lattice::stream;
use srmr_learn::{run_cubes, train_cubes, LearnConfig};

/// Every 10th step's cells.
struct Frames(Vec<CubeFrame>);

impl Frames {
    fn push(&mut self, step: usize, robot: &Robot) {
        let cells = robot
            .cells()
            .iter()
            .map(|c: &Cell| [c.x, c.y, c.z])
            .collect();
        self.0.push(CubeFrame { step, cells });
    }
}

impl Observer for Frames {
    fn start(&mut self, robot: &Robot) {
        self.push(0, robot);
    }
    fn step_end(&mut self, t: usize, robot: &Robot) {
        if (t + 1).is_multiple_of(10) {
            self.push(t + 1, robot);
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "cubes.svg".into());
    let learned = args.next().is_some_and(|a| a == "learned");
    let seed = args.next().map_or(Ok(0), |s| s.parse())?;
    let mut frames = Frames(Vec::new());
    let (episode, mut rng) = (Episode::default(), stream(seed, 0));
    let reward = if learned {
        let config = LearnConfig {
            modules: 8,
            episodes: 50_000,
            ..LearnConfig::default()
        }
        .resolve()?;
        let trained = train_cubes(&config, seed);
        let mut robot = Robot::block(8)?;
        run_cubes(
            &trained.policies,
            &mut robot,
            &srmr_lattice::Task::default(),
            &episode,
            &mut rng,
            &mut frames,
        )
        .reward
    } else {
        let mut robot = Robot::block(27)?;
        episode
            .run(&mut robot, &mut Uniform, &mut rng, &mut frames)
            .reward()
    };
    let style = Style::default();
    match std::path::Path::new(&out)
        .extension()
        .and_then(|e| e.to_str())
    {
        Some("png") => cube_strip_png(&frames.0, &[], &style, out.as_ref())?,
        Some("gif") => cube_animation_gif(&frames.0, &[], &style, 300, out.as_ref())?,
        _ => std::fs::write(&out, cube_strip_svg(&frames.0, &[], &style)?)?,
    }
    println!("reward {reward:.2}; wrote {out}");
    Ok(())
}
