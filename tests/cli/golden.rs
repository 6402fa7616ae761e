//! Golden digests of fixed-seed runs: any change to the model, the turn
//! order, the controllers, the learners or the generator shows up here. If
//! a change is intended, explain it in the commit and update the digest.

use rand::Rng;
use srmr_control::{builtin, Uniform};
use srmr_lattice::{stream, Action, Cell, Controller, Episode, Observer, Robot, TurnOrder};
use srmr_learn::{train, LearnConfig, Learner, Mode, ObservationKind, SupportKind};

/// FNV-1a over every turn's (t, module, action, to).
struct Digest(u64);

impl Digest {
    fn eat(&mut self, v: i64) {
        for b in v.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100000001b3);
        }
    }
}

impl Observer for Digest {
    fn turn(&mut self, t: usize, module: usize, action: Action, _from: Cell, to: Cell) {
        for v in [
            t as i64,
            module as i64,
            action.index() as i64,
            to.x as i64,
            to.y as i64,
        ] {
            self.eat(v);
        }
    }
}

fn digest<C: Controller>(
    mut controller: C,
    modules: usize,
    order: TurnOrder,
    seed: u64,
) -> (u64, f64) {
    let mut robot = Robot::block(modules).unwrap();
    let mut d = Digest(0xcbf29ce484222325);
    let episode = Episode { steps: 200, order };
    let r = episode
        .run(&mut robot, &mut controller, &mut stream(seed, 0), &mut d)
        .reward();
    (d.0, r)
}

/// FNV-1a over the bits of a fixed-seed trial's parameters and curve.
fn learning_digest(config: LearnConfig, seed: u64) -> u64 {
    let config = config.resolve().unwrap();
    let trained = train(&config, &config.world(), seed, |_| {});
    let mut d = Digest(0xcbf29ce484222325);
    for policy in &trained.policies {
        policy.theta.iter().for_each(|t| d.eat(t.to_bits() as i64));
    }
    trained
        .curve
        .iter()
        .for_each(|p| d.eat(p.reward.to_bits() as i64));
    d.0
}

#[test]
fn fixed_seed_trials_match_their_golden_digests() {
    let base = LearnConfig {
        modules: 6,
        episodes: 150,
        ..LearnConfig::default()
    };
    let got = [
        learning_digest(
            LearnConfig {
                modules: 15,
                ..base.clone()
            },
            1,
        ),
        learning_digest(
            LearnConfig {
                mode: Mode::Distributed,
                prescreen: true,
                support: SupportKind::OneHop,
                ..base.clone()
            },
            2,
        ),
        learning_digest(
            LearnConfig {
                learner: Learner::Llgaps,
                observation: ObservationKind::Extended,
                ..base.clone()
            },
            3,
        ),
        learning_digest(
            LearnConfig {
                learner: Learner::Sarsa,
                ..base
            },
            4,
        ),
    ];
    assert_eq!(got, GOLDEN_TRIALS);
}

#[test]
fn generator_streams_are_value_stable() {
    let mut rng = stream(0, 0);
    let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
    assert_eq!(first, GOLDEN_STREAM);
    assert_ne!(stream(0, 1).next_u64(), stream(1, 0).next_u64());
}

#[test]
fn fixed_seed_runs_match_their_golden_digests() {
    let got = [
        digest(Uniform, 15, TurnOrder::Shuffled, 1),
        digest(Uniform, 20, TurnOrder::Random, 2),
        digest(builtin("hand").unwrap(), 15, TurnOrder::Shuffled, 3),
        digest(builtin("hand").unwrap(), 15, TurnOrder::Fixed, 4),
    ];
    let digests: Vec<u64> = got.iter().map(|g| g.0).collect();
    assert_eq!(digests, GOLDEN_DIGESTS, "rewards {got:?}");
}

const GOLDEN_STREAM: [u64; 3] = [
    18353448787882852715,
    5247628295075597669,
    4410003019446201239,
];
const GOLDEN_DIGESTS: [u64; 4] = [
    2100090003220297645,
    112772867384989549,
    5487418267040171234,
    11625221904115175590,
];
const GOLDEN_TRIALS: [u64; 4] = [
    11882625348486953072,
    7205341899467375403,
    6684023045752841550,
    17272113358603023508,
];
