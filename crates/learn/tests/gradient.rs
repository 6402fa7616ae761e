//! The GAPS and LLGAPS updates are R times the gradient of the log-probability
//! of the episode's actions (paper section 3.1 and 3.2, SPEC 7).
//!
//! The log-probability `ln Psi(theta) = sum_o sum_a C(o,a) ln pi(a|o; theta)`
//! is computed here from scratch (its own softmax, its own feature sums) and
//! differentiated numerically by central differences, so the check does not
//! lean on the code it checks.

use srmr_lattice::{Action, Episode, Rewards, Robot, Support, TurnOrder};
use srmr_learn::{
    add_trace, standard_masks, Counts, Gaps, ObservationSpace, Policy, Representation,
};

/// The score of every action after `o`, from `theta`, computed directly from
/// the definition of the representation (SPEC 7).
fn scores(policy: &Policy, theta: &[f64], o: usize) -> [f64; 9] {
    let mut s = [0.0; 9];
    match &policy.representation {
        Representation::Tabular => s.copy_from_slice(&theta[o * 9..o * 9 + 9]),
        Representation::LogLinear { masks } => {
            for (m, mask) in masks.iter().enumerate() {
                let o = o as u32;
                if o & mask.set == mask.set && o & mask.clear == 0 {
                    for (a, v) in s.iter_mut().enumerate() {
                        *v += theta[m * 9 + a];
                    }
                }
            }
        }
    }
    s
}

/// `ln pi(a | o)` for every allowed action (NaN for the others).
fn log_pi(policy: &Policy, theta: &[f64], o: usize) -> [f64; 9] {
    let s = scores(policy, theta, o);
    let allowed: Vec<usize> = policy.space.allowed(o).iter().map(|a| a.index()).collect();
    let z = allowed
        .iter()
        .map(|&a| (policy.beta * s[a]).exp())
        .sum::<f64>()
        .ln();
    let mut l = [f64::NAN; 9];
    for &a in &allowed {
        l[a] = policy.beta * s[a] - z;
    }
    l
}

/// `ln P(actions | observations; theta) = sum_o sum_a C(o,a) ln pi(a|o)`.
fn log_prob(policy: &Policy, theta: &[f64], counts: &Counts) -> f64 {
    let mut total = 0.0;
    for &o in counts.visited() {
        let l = log_pi(policy, theta, o);
        for a in Action::ALL {
            let c = counts.c(o, a);
            if c > 0 {
                total += c as f64 * l[a.index()];
            }
        }
    }
    total
}

/// Central-difference gradient of `log_prob` with respect to the parameters
/// of `params` (zero for the others).
fn numerical_gradient(policy: &Policy, counts: &Counts, params: &[usize]) -> Vec<f64> {
    let h = 1e-5;
    let mut theta = policy.theta.clone();
    let mut grad = vec![0.0; theta.len()];
    for &k in params {
        let t = theta[k];
        theta[k] = t + h;
        let up = log_prob(policy, &theta, counts);
        theta[k] = t - h;
        let down = log_prob(policy, &theta, counts);
        theta[k] = t;
        grad[k] = (up - down) / (2.0 * h);
    }
    grad
}

/// Runs one learning episode (without updating) from a policy with
/// non-trivial parameters, trying seeds until the reward is non-zero so that
/// `R * gradient` is not trivially zero.
fn episode(mut policy: Policy, robot: &Robot, beta: f64) -> (Gaps, Rewards) {
    let mut rng = srmr_lattice::stream(11, 0);
    // Parameters of order 1, so that the probabilities are far from uniform.
    policy.randomize(1.0, &mut rng);
    let episode = Episode {
        steps: 10,
        order: TurnOrder::Shuffled,
    };
    for seed in 0..100 {
        let mut gaps = Gaps::centralized(policy.clone());
        let mut r = robot.clone();
        let result = gaps.act(&mut r, &episode, beta, &mut srmr_lattice::stream(seed, 1));
        if result.robot != 0.0 {
            return (gaps, result);
        }
    }
    panic!("no episode with a non-zero reward");
}

/// The trace `add_trace(scale)` of the last episode of `gaps`.
fn trace(gaps: &Gaps, scale: f64) -> Vec<f64> {
    let policy = &gaps.policies()[0];
    let mut out = vec![0.0; policy.theta.len()];
    add_trace(
        policy,
        |o| gaps.episode_probabilities(0, o),
        gaps.counts(0),
        scale,
        &mut out,
    );
    out
}

/// `|a - b| <= 1e-6` relative to the size of `b` (absolute near zero).
fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len());
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-6 * w.abs().max(1.0),
            "{what}: parameter {k}: trace {g}, expected {w}"
        );
    }
}

/// The probabilities the episode used are those of the policy at its beta.
fn assert_cached_probabilities_are_the_policy(gaps: &Gaps) {
    let policy = &gaps.policies()[0];
    for &o in gaps.counts(0).visited() {
        let l = log_pi(policy, &policy.theta, o);
        let p = gaps.episode_probabilities(0, o);
        for a in 0..9 {
            let want = if l[a].is_nan() { 0.0 } else { l[a].exp() };
            assert!(
                (p[a] - want).abs() < 1e-12,
                "o {o} a {a}: {} vs {want}",
                p[a]
            );
        }
    }
}

/// `Gaps::update(alpha)` adds `alpha * R * trace` to theta, with the
/// centralized reward `R` of the episode's result.
fn assert_update(mut gaps: Gaps, result: &Rewards, exact: bool) {
    let alpha = 0.037;
    let reward = result.robot;
    let before = gaps.policies()[0].theta.clone();
    let unit = trace(&gaps, 1.0);
    // A zero reward changes nothing.
    gaps.update(
        &Rewards {
            modules: vec![0.0; result.modules.len()],
            robot: 0.0,
        },
        alpha,
    );
    assert_eq!(gaps.policies()[0].theta, before);
    gaps.update(result, alpha);
    let after = &gaps.policies()[0].theta;
    for k in 0..before.len() {
        if exact {
            // Tabular: one addition per parameter, so exactly the same float.
            assert_eq!(
                after[k],
                before[k] + (alpha * reward) * unit[k],
                "parameter {k}"
            );
        } else {
            // Log-linear: sums over observations, rounded in another order.
            let want = before[k] + alpha * reward * unit[k];
            assert!(
                (after[k] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "parameter {k}"
            );
        }
    }
    assert_ne!(&before, after, "the update did something");
}

const SPACES: [ObservationSpace; 3] = [
    ObservationSpace::MOORE,
    ObservationSpace {
        extended: false,
        blocked: false,
        support: Some(Support::OneHop),
        prescreen: true,
    },
    ObservationSpace {
        extended: true,
        blocked: false,
        support: None,
        prescreen: false,
    },
];

#[test]
fn tabular_trace_is_gradient_over_beta() {
    for space in SPACES {
        for n in [3, 4] {
            for beta in [1.0, 2.5] {
                let policy = Policy::zeros(space, Representation::Tabular, beta);
                let (gaps, result) = episode(policy, &Robot::block(n).unwrap(), beta);
                assert_eq!(gaps.policies()[0].beta, beta);
                assert_cached_probabilities_are_the_policy(&gaps);
                let reward = result.robot;
                // A table row only enters ln P through its own observation:
                // differentiate the visited rows, the rest has gradient 0.
                let rows: Vec<usize> = gaps
                    .counts(0)
                    .visited()
                    .iter()
                    .flat_map(|&o| o * 9..o * 9 + 9)
                    .collect();
                let grad = numerical_gradient(&gaps.policies()[0], gaps.counts(0), &rows);
                // The paper folds beta into alpha: trace = gradient / beta.
                let want: Vec<f64> = grad.iter().map(|g| reward * g / beta).collect();
                assert_close(
                    &format!("{space:?} n={n} beta={beta}"),
                    &trace(&gaps, reward),
                    &want,
                );
                assert_update(gaps, &result, true);
            }
        }
    }
}

#[test]
fn loglinear_trace_is_gradient() {
    for n in [3, 4] {
        for beta in [1.0, 2.5] {
            let policy = Policy::zeros(
                ObservationSpace::MOORE,
                Representation::LogLinear {
                    masks: standard_masks(),
                },
                beta,
            );
            let (gaps, result) = episode(policy, &Robot::block(n).unwrap(), beta);
            assert_cached_probabilities_are_the_policy(&gaps);
            let reward = result.robot;
            let all: Vec<usize> = (0..gaps.policies()[0].theta.len()).collect();
            let grad = numerical_gradient(&gaps.policies()[0], gaps.counts(0), &all);
            // Beta is inside Lambda: trace = gradient.
            let want: Vec<f64> = grad.iter().map(|g| reward * g).collect();
            assert!(
                want.iter().any(|&g| g.abs() > 1e-3),
                "a non-trivial gradient"
            );
            assert_close(&format!("n={n} beta={beta}"), &trace(&gaps, reward), &want);
            assert_update(gaps, &result, false);
        }
    }
}
