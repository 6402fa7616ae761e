//! Pre-screened actions (SPEC 5, paper section 3.3) and the support bit
//! (SPEC 4, section 4.2.6) restrict the policy: actions outside
//! `space.allowed(o)` have probability exactly 0, are never taken, and their
//! parameters never move from their initial values however long we learn.

use srmr_lattice::{stream, Action, Cell, Episode, Robot, Support, TurnOrder};
use srmr_learn::{
    standard_masks, Gaps, ObservationSpace, Policy, Representation, TdKind, TdLearner,
};

/// Robots to learn on: blocks, and shapes with overhangs so that the
/// support bit gets set from the first step.
fn robots() -> Vec<Robot> {
    let cells =
        |v: &[(i32, i32)]| Robot::new(v.iter().map(|&(x, y)| Cell::new(x, y)).collect()).unwrap();
    vec![
        Robot::block(4).unwrap(),
        Robot::block(6).unwrap(),
        // A T on a stem: (0,1) and (2,1) hang over empty ground.
        cells(&[(1, 0), (0, 1), (1, 1), (2, 1), (2, 2)]),
        // A hook: a column that overhangs East by two cells.
        cells(&[(0, 0), (0, 1), (0, 2), (1, 2), (2, 2), (2, 3), (2, 1)]),
    ]
}

const SPACES: [ObservationSpace; 5] = [
    ObservationSpace {
        extended: false,
        blocked: false,
        support: None,
        prescreen: true,
    },
    ObservationSpace {
        extended: true,
        blocked: false,
        support: None,
        prescreen: true,
    },
    ObservationSpace {
        extended: false,
        blocked: false,
        support: Some(Support::OneHop),
        prescreen: false,
    },
    ObservationSpace {
        extended: false,
        blocked: false,
        support: Some(Support::MultiHop),
        prescreen: false,
    },
    ObservationSpace {
        extended: false,
        blocked: false,
        support: Some(Support::MultiHop),
        prescreen: true,
    },
];

/// Which entries of a tabular theta must stay fixed: every action outside
/// the allowed set, and every action of a support-bit observation (only NOP
/// is allowed there, and with probability 1 its trace `C - N` is 0).
fn frozen(space: &ObservationSpace, o: usize, a: Action) -> bool {
    space.support_bit(o) || !space.allowed(o).contains(a)
}

#[test]
fn allowed_sets_are_what_the_spec_says() {
    // The support bit allows NOP only; without it, pre-screening is the
    // lattice's rule on the Moore part; no restriction otherwise.
    let s = SPACES[4];
    for o in 0..s.size() {
        let moore = srmr_lattice::Observation::from_bits(o as u8).prescreened();
        let want = if o >> 8 == 1 {
            srmr_lattice::ActionSet::NOP
        } else {
            moore
        };
        assert_eq!(s.allowed(o), want, "o = {o}");
        assert_eq!(s.support_bit(o), o >> 8 == 1);
    }
    assert_eq!(
        ObservationSpace::MOORE.allowed(255),
        srmr_lattice::ActionSet::ALL
    );
    // Figure 4 (d): S, SW, E, SE neighbours allow exactly {NOP, NE, W}.
    let d = 16 | 32 | 4 | 8;
    let want: srmr_lattice::ActionSet = [Action::Nop, Action::NE, Action::W].into_iter().collect();
    assert_eq!(SPACES[0].allowed(d), want);
}

#[test]
fn gaps_never_takes_or_updates_screened_actions() {
    for (si, space) in SPACES.into_iter().enumerate() {
        let mut seen_support = 0;
        for (ri, robot) in robots().into_iter().enumerate() {
            let seed = (si * 10 + ri) as u64;
            let mut rng = stream(seed, 0);
            let mut policy = Policy::zeros(space, Representation::Tabular, 1.0);
            policy.randomize(0.5, &mut rng);
            let initial = policy.theta.clone();
            let mut gaps = Gaps::centralized(policy);
            // A large learning rate so that allowed parameters move a lot.
            let episode = Episode {
                steps: 12,
                order: TurnOrder::Shuffled,
            };
            for e in 0..40 {
                let beta = 1.0 + e as f64 / 20.0;
                gaps.learn(&mut robot.clone(), &episode, 0.2, beta, &mut rng);
                let counts = gaps.counts(0);
                for &o in counts.visited() {
                    let p = gaps.episode_probabilities(0, o);
                    for a in Action::ALL {
                        if !space.allowed(o).contains(a) {
                            assert_eq!(p[a.index()], 0.0, "{space:?}: o {o} {a:?} had probability");
                            assert_eq!(counts.c(o, a), 0, "{space:?}: o {o} {a:?} was taken");
                        }
                    }
                    if space.support_bit(o) {
                        seen_support += 1;
                        assert_eq!(
                            counts.c(o, Action::Nop),
                            counts.n(o),
                            "support bit: NOP only"
                        );
                    }
                }
            }
            let policy = &gaps.policies()[0];
            let mut moved = 0;
            for o in 0..space.size() {
                let p = policy.probabilities(o);
                for a in Action::ALL {
                    let k = o * 9 + a.index();
                    if !space.allowed(o).contains(a) {
                        assert_eq!(p[a.index()], 0.0);
                    }
                    if frozen(&space, o, a) {
                        assert_eq!(
                            policy.theta[k], initial[k],
                            "{space:?}: o {o} {a:?} was updated"
                        );
                    } else if policy.theta[k] != initial[k] {
                        moved += 1;
                    }
                }
            }
            assert!(
                moved > 20,
                "{space:?}, robot {ri}: learning moved only {moved} parameters"
            );
        }
        if space.support.is_some() {
            assert!(
                seen_support > 20,
                "{space:?}: support bit met {seen_support} times"
            );
        }
    }
}

#[test]
fn llgaps_screened_actions_have_no_probability() {
    // Log-linear parameters are shared across observations, so they do move;
    // what must hold is that screened actions keep probability 0 and are
    // never taken.
    let space = SPACES[4];
    let policy = Policy::zeros(
        space,
        Representation::LogLinear {
            masks: standard_masks(),
        },
        1.0,
    );
    let mut gaps = Gaps::centralized(policy);
    let mut rng = stream(5, 0);
    let episode = Episode {
        steps: 12,
        order: TurnOrder::Shuffled,
    };
    for robot in robots() {
        for _ in 0..30 {
            gaps.learn(&mut robot.clone(), &episode, 0.2, 2.0, &mut rng);
            let counts = gaps.counts(0);
            for &o in counts.visited() {
                for a in Action::ALL {
                    if !space.allowed(o).contains(a) {
                        assert_eq!(counts.c(o, a), 0);
                    }
                }
            }
        }
    }
    for o in 0..space.size() {
        let p = gaps.policies()[0].probabilities(o);
        for a in Action::ALL {
            assert_eq!(
                p[a.index()] == 0.0,
                !space.allowed(o).contains(a),
                "o {o} {a:?}"
            );
        }
    }
}

#[test]
fn td_never_updates_screened_actions() {
    // Q-learning and Sarsa only update the (o, a) a module took, and a
    // module only takes allowed actions.
    for kind in [TdKind::QLearning, TdKind::Sarsa] {
        for space in SPACES {
            let mut rng = stream(9, 0);
            let q: Vec<f64> = (0..space.size() * 9)
                .map(|k| (k % 7) as f64 * 0.01)
                .collect();
            let mut td = TdLearner::new(kind, space, q.clone(), 0.9);
            let episode = Episode {
                steps: 12,
                order: TurnOrder::Shuffled,
            };
            for robot in robots() {
                for _ in 0..20 {
                    td.learn(&mut robot.clone(), &episode, 0.3, 1.5, &mut rng);
                }
            }
            let mut moved = 0;
            for o in 0..space.size() {
                for a in Action::ALL {
                    let k = o * 9 + a.index();
                    if !space.allowed(o).contains(a) {
                        assert_eq!(td.q[k], q[k], "{kind:?} {space:?}: o {o} {a:?} was updated");
                    } else if td.q[k] != q[k] {
                        moved += 1;
                    }
                }
            }
            assert!(
                moved > 20,
                "{kind:?} {space:?}: only {moved} Q values moved"
            );
        }
    }
}
