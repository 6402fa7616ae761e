//! A film strip of 27 sliding cubes under the random controller:
//! `cargo run -p srmr-draw --example cubes -- OUT.svg [SEED]`.

use srmr_cubes::{Cell, Episode, Observer, Robot, Uniform};
use srmr_draw::{cube_strip_svg, CubeFrame, Style};
use srmr_lattice::stream;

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
        if (t + 1) % 10 == 0 {
            self.push(t + 1, robot);
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "cubes.svg".into());
    let seed = args.next().map_or(Ok(0), |s| s.parse())?;
    let mut robot = Robot::block(27)?;
    let mut frames = Frames(Vec::new());
    let r = Episode::default().run(&mut robot, &mut Uniform, &mut stream(seed, 0), &mut frames);
    std::fs::write(&out, cube_strip_svg(&frames.0, &[], &Style::default()))?;
    println!("reward {:.2}; wrote {out}", r.reward());
    Ok(())
}
