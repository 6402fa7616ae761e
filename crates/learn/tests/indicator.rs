//! LLGAPS over one indicator feature per observation (`indicator_masks`) is
//! tabular GAPS in disguise (paper section 3.2): with the same parameters it
//! has the same probabilities, so with the same random numbers it lives the
//! same episode, and its trace is GAPS's times beta (LLGAPS keeps beta in
//! Lambda; GAPS folds it into alpha, SPEC 7).

use srmr_lattice::{stream, Action, Episode, Robot, Support, TurnOrder};
use srmr_learn::{add_trace, indicator_masks, Gaps, ObservationSpace, Policy, Representation};

fn check(space: ObservationSpace, robot: &Robot, beta: f64, seed: u64) {
    let mut tabular = Policy::zeros(space, Representation::Tabular, beta);
    tabular.randomize(1.0, &mut stream(seed, 0));
    // LLGAPS theta for mask o is tabular theta row o.
    let loglinear = Policy {
        representation: Representation::LogLinear {
            masks: indicator_masks(space.size()),
        },
        ..tabular.clone()
    };
    assert_eq!(loglinear.theta.len(), space.size() * 9);

    // Every observation: the same probabilities, bit for bit.
    for o in 0..space.size() {
        assert_eq!(
            tabular.probabilities(o),
            loglinear.probabilities(o),
            "o = {o}"
        );
    }

    // The same episode from the same random numbers.
    let episode = Episode {
        steps: 15,
        order: TurnOrder::Shuffled,
    };
    let mut gaps = Gaps::centralized(tabular);
    let mut ll = Gaps::centralized(loglinear);
    let (mut r1, mut r2) = (robot.clone(), robot.clone());
    let res1 = gaps.act(&mut r1, &episode, beta, &mut stream(seed, 1));
    let res2 = ll.act(&mut r2, &episode, beta, &mut stream(seed, 1));
    assert_eq!(res1, res2);
    let (c1, c2) = (gaps.counts(0), ll.counts(0));
    assert_eq!(c1.visited(), c2.visited());
    assert!(c1.visited().len() > 1, "a non-trivial episode");
    for &o in c1.visited() {
        assert_eq!(c1.n(o), c2.n(o));
        for a in Action::ALL {
            assert_eq!(c1.c(o, a), c2.c(o, a));
        }
        assert_eq!(
            gaps.episode_probabilities(0, o),
            ll.episode_probabilities(0, o)
        );
    }

    // LLGAPS trace = beta * GAPS trace, parameter by parameter.
    let scale = 1.7;
    let mut t1 = vec![0.0; gaps.policies()[0].theta.len()];
    let mut t2 = vec![0.0; ll.policies()[0].theta.len()];
    add_trace(
        &gaps.policies()[0],
        |o| gaps.episode_probabilities(0, o),
        c1,
        scale,
        &mut t1,
    );
    add_trace(
        &ll.policies()[0],
        |o| ll.episode_probabilities(0, o),
        c2,
        scale,
        &mut t2,
    );
    assert!(t1.iter().any(|&v| v.abs() > 0.1), "a non-trivial trace");
    for k in 0..t1.len() {
        let want = beta * t1[k];
        assert!(
            (t2[k] - want).abs() <= 1e-12 * want.abs().max(1.0),
            "parameter {k}: {} vs {want}",
            t2[k]
        );
    }
}

#[test]
fn indicator_llgaps_is_gaps_times_beta() {
    let spaces = [
        ObservationSpace::MOORE,
        ObservationSpace {
            extended: false,
            blocked: false,
            support: Some(Support::MultiHop),
            prescreen: true,
        },
    ];
    for space in spaces {
        for (n, beta, seed) in [(4, 1.0, 1), (5, 2.5, 2), (6, 3.0, 3)] {
            check(space, &Robot::block(n).unwrap(), beta, seed);
        }
    }
}
