//! The random controller on the 27-module block, for profilers:
//! `random_cost [EPISODES]`.

use srmr_cubes::{Episode, Robot, Uniform};
use srmr_lattice::stream;

fn main() {
    let episodes: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2000);
    let start = Robot::block(27).expect("a block");
    let mut total = 0.0;
    for seed in 0..episodes {
        let mut robot = start.clone();
        total += Episode::default()
            .run(&mut robot, &mut Uniform, &mut stream(seed, 0), &mut ())
            .reward();
    }
    println!("mean reward {:.3}", total / episodes as f64);
}
