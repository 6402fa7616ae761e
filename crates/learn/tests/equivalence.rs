//! Section 3.1 (Peshkin's theorem): given the same experience and the same
//! reward, centralized GAPS (pooled counts) and distributed GAPS (each module
//! its own counts) make the same update: the centralized change of theta is
//! the sum of the per-module changes.

use rand::Rng;
use srmr_lattice::{stream, Action, Controller, Episode, Rewards, Robot, Turn, TurnOrder};
use srmr_learn::{
    add_trace, standard_masks, Counts, Gaps, ObservationSpace, Policy, PolicyCache, Representation,
};

/// Samples from a fixed policy exactly as a learner would (one uniform per
/// turn), and records each module's own counts and the pooled counts.
struct Recorder<'a> {
    policy: &'a Policy,
    cache: PolicyCache,
    own: Vec<Counts>,
    pooled: Counts,
}

impl Controller for Recorder<'_> {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let o = self.policy.space.observe(turn);
        let a = self.cache.sample(self.policy, o, rng);
        self.own[turn.module].record(o, a);
        self.pooled.record(o, a);
        a
    }
}

impl Recorder<'_> {
    fn tally(&mut self) {
        self.own.iter_mut().for_each(Counts::tally);
        self.pooled.tally();
    }
}

fn policies(beta: f64) -> Vec<Policy> {
    let space = ObservationSpace::MOORE;
    let mut tabular = Policy::zeros(space, Representation::Tabular, beta);
    let mut loglinear = Policy::zeros(
        space,
        Representation::LogLinear {
            masks: standard_masks(),
        },
        beta,
    );
    tabular.randomize(0.5, &mut stream(1, 0));
    loglinear.randomize(0.5, &mut stream(2, 0));
    vec![tabular, loglinear]
}

fn trace(policy: &Policy, counts: &Counts, scale: f64) -> Vec<f64> {
    let probs: Vec<[f64; 9]> = (0..policy.space.size())
        .map(|o| policy.probabilities(o))
        .collect();
    let mut out = vec![0.0; policy.theta.len()];
    add_trace(policy, |o| &probs[o], counts, scale, &mut out);
    out
}

fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-9 * w.abs().max(1.0),
            "{what}: parameter {k}: {g} vs {w}"
        );
    }
}

const EPISODE: Episode = Episode {
    steps: 20,
    order: TurnOrder::Shuffled,
};

#[test]
fn pooled_trace_is_the_sum_of_module_traces() {
    for policy in policies(2.0) {
        for (n, seed) in [(4, 1), (6, 2), (9, 3)] {
            let start = Robot::block(n).unwrap();
            let mut recorder = Recorder {
                policy: &policy,
                cache: PolicyCache::default(),
                own: vec![Counts::new(256); n],
                pooled: Counts::new(256),
            };
            let result = EPISODE.run(
                &mut start.clone(),
                &mut recorder,
                &mut stream(seed, 1),
                &mut (),
            );
            recorder.tally();
            let r = result.reward();
            let pooled = trace(&policy, &recorder.pooled, r);
            let mut sum = vec![0.0; policy.theta.len()];
            for counts in &recorder.own {
                assert!(!counts.visited().is_empty(), "every module acted");
                for (s, t) in sum.iter_mut().zip(trace(&policy, counts, r)) {
                    *s += t;
                }
            }
            assert!(
                r != 0.0 && pooled.iter().any(|v| v.abs() > 1e-3),
                "a non-trivial trace"
            );
            assert_close(&format!("n={n}"), &pooled, &sum);

            // Centralized GAPS lives the recorder's episode (same random
            // numbers, same probabilities) and updates by alpha * R * pooled.
            let alpha = 0.05;
            let mut gaps = Gaps::centralized(policy.clone());
            let lived = gaps.act(
                &mut start.clone(),
                &EPISODE,
                policy.beta,
                &mut stream(seed, 1),
            );
            assert_eq!(lived, result.east_rewards());
            assert_eq!(gaps.counts(0).visited(), recorder.pooled.visited());
            gaps.update(&result.east_rewards(), alpha);
            let change: Vec<f64> = gaps.policies()[0]
                .theta
                .iter()
                .zip(&policy.theta)
                .map(|(a, b)| a - b)
                .collect();
            let want: Vec<f64> = sum.iter().map(|s| alpha * s).collect();
            assert_close(&format!("update n={n}"), &change, &want);
        }
    }
}

#[test]
fn centralized_update_is_the_sum_of_distributed_updates() {
    for policy in policies(1.5) {
        for (n, seed) in [(4, 4), (6, 5), (8, 6)] {
            let start = Robot::block(n).unwrap();
            // Distributed GAPS shuffles the modules with the episode's rng
            // before the episode; do the same shuffle first for the
            // centralized learner, and both live the same episode.
            let mut distributed = Gaps::distributed(vec![policy.clone(); n]);
            let mut robot_d = start.clone();
            let res_d = distributed.act(&mut robot_d, &EPISODE, policy.beta, &mut stream(seed, 1));
            let mut centralized = Gaps::centralized(policy.clone());
            let mut robot_c = start.clone();
            let mut rng = stream(seed, 1);
            robot_c.shuffle_modules(&mut rng);
            let res_c = centralized.act(&mut robot_c, &EPISODE, policy.beta, &mut rng);
            assert_eq!(res_d, res_c);
            assert_eq!(robot_d.cells(), robot_c.cells());

            // The pooled counts are the sum of the modules' counts.
            for o in 0..256 {
                for a in Action::ALL {
                    let sum: u32 = (0..n).map(|k| distributed.counts(k).c(o, a)).sum();
                    assert_eq!(sum, centralized.counts(0).c(o, a), "o {o} {a:?}");
                }
            }

            // Every module gets the same reward: the total displacement D
            // (an integer, so it fits in a per-module displacement; the
            // centralized reward of [D; n] is their mean, D).
            let total: f64 = res_c.modules.iter().sum();
            assert_ne!(total, 0.0, "pick a seed with a non-zero reward");
            let same = Rewards {
                modules: vec![total; n],
                robot: total,
            };
            let alpha = 0.02;
            centralized.update(&same, alpha);
            distributed.update(&same, alpha);
            let change_c: Vec<f64> = centralized.policies()[0]
                .theta
                .iter()
                .zip(&policy.theta)
                .map(|(a, b)| a - b)
                .collect();
            let mut change_d = vec![0.0; policy.theta.len()];
            for p in distributed.policies() {
                for (c, (a, b)) in change_d.iter_mut().zip(p.theta.iter().zip(&policy.theta)) {
                    *c += a - b;
                }
            }
            assert!(
                change_c.iter().any(|v| v.abs() > 1e-4),
                "a non-trivial update"
            );
            assert_close(&format!("n={n}"), &change_d, &change_c);

            // With their own rewards (section 4.3) module k moves by
            // alpha * R_k * (its own trace): no longer the centralized update.
            let mut own = Gaps::distributed(vec![policy.clone(); n]);
            own.act(
                &mut start.clone(),
                &EPISODE,
                policy.beta,
                &mut stream(seed, 1),
            );
            own.update(&res_d, alpha);
            let mut change_own = vec![0.0; policy.theta.len()];
            for (k, p) in own.policies().iter().enumerate() {
                let r_k = res_d.modules[k];
                let want: Vec<f64> = trace(&policy, own.counts(k), alpha * r_k);
                let change: Vec<f64> = p
                    .theta
                    .iter()
                    .zip(&policy.theta)
                    .map(|(a, b)| a - b)
                    .collect();
                assert_close(&format!("module {k} of {n}"), &change, &want);
                for (c, d) in change_own.iter_mut().zip(change) {
                    *c += d;
                }
            }
            assert!(change_own
                .iter()
                .zip(&change_c)
                .any(|(a, b)| (a - b).abs() > 1e-6));
        }
    }
}
