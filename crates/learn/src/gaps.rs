//! GAPS (Algorithm 1) and LLGAPS (Algorithm 2): gradient ascent in policy
//! space from per-episode counts.

use crate::policy::{Policy, Representation};
use crate::sampling::PolicyCache;
use crate::space::compiled::{ANY, MOORE, MULTI_HOP, ONE_HOP};
use crate::space::ObservationSpace;
use rand::Rng;
use srmr_lattice::{
    Action, Controller, Episode, EpisodeResult, Observer, Rewards, Robot, Task, Turn,
};

/// One learner's experience in an episode: `N(o)`, times `o` was observed,
/// and `C(o, a)`, times `a` was taken after `o`. A turn's
/// [`Counts::record`] adds to `C(o, a)` and `N(o)` and marks `o` met,
/// stores that nothing in the episode waits for; [`Counts::tally`] lists
/// the met observations when the episode ends.
#[derive(Clone, Debug, Default)]
pub struct Counts {
    /// Per observation: `C(o, a)` for the 9 actions, then `N(o)`.
    rows: Vec<[u32; 10]>,
    /// Bit `o % 64` of word `o / 64`: `o` met this episode since the last
    /// `tally`.
    met: Vec<u64>,
    /// The observations met, in increasing order (after `tally`).
    visited: Vec<usize>,
}

impl Counts {
    pub fn new(size: usize) -> Counts {
        Counts {
            rows: vec![[0; 10]; size],
            met: vec![0; size.div_ceil(64)],
            visited: Vec::new(),
        }
    }

    /// A hint that `o`'s counts will be read soon.
    #[inline(always)]
    pub(crate) fn prefetch(&self, o: usize) {
        if let Some(row) = self.rows.get(o) {
            crate::prefetch::prefetch(row);
        }
    }

    #[inline]
    pub fn record(&mut self, o: usize, a: Action) {
        // `N(o)` kept with the counts: the row is in cache now.
        let row = &mut self.rows[o];
        row[a.index()] += 1;
        row[9] += 1;
        self.met[o / 64] |= 1 << (o % 64);
    }

    /// Lists the observations met.
    pub fn tally(&mut self) {
        let again = !self.visited.is_empty();
        for (w, word) in self.met.iter_mut().enumerate() {
            // Taken, so that `clear` zeroes the rows listed without a scan
            // of the bits, whose loop's end the processor could not predict.
            let mut bits = std::mem::take(word);
            while bits != 0 {
                self.visited.push(w * 64 + bits.trailing_zeros() as usize);
                bits &= bits - 1;
            }
        }
        if again {
            // A second tally without a clear between.
            self.visited.sort_unstable();
            self.visited.dedup();
        }
    }

    pub fn clear(&mut self) {
        for &o in &self.visited {
            self.rows[o] = [0; 10];
        }
        self.visited.clear();
        // Met since the last tally.
        for (w, word) in self.met.iter_mut().enumerate() {
            while *word != 0 {
                self.rows[w * 64 + word.trailing_zeros() as usize] = [0; 10];
                *word &= *word - 1;
            }
        }
    }

    /// Observations met this episode, in increasing order (after `tally`).
    pub fn visited(&self) -> &[usize] {
        &self.visited
    }

    /// `N(o)`.
    pub fn n(&self, o: usize) -> u32 {
        self.rows[o][9]
    }

    /// `C(o, a)`.
    pub fn c(&self, o: usize, a: Action) -> u32 {
        self.rows[o][a.index()]
    }
}

/// Lists into `rows` the observations met whose rows the trace changes:
/// not those with one allowed action (a support bit set, or no
/// pre-screened move), which are certain: their counts are all on that
/// action, so their trace is zero (adding it could only turn a parameter of
/// -0 into +0, and none starts so), and their probabilities stay as they
/// are (two rows of three under pre-screening). Without a branch per
/// observation, which the processor could not predict.
fn uncertain(counts: &Counts, space: &ObservationSpace, rows: &mut Vec<usize>) {
    let visited = counts.visited();
    rows.clear();
    rows.resize(visited.len(), 0);
    let mut n = 0;
    for &o in visited {
        rows[n] = o;
        n += (space.allowed(o).len() > 1) as usize;
    }
    rows.truncate(n);
}

/// Adds `scale` times the GAPS trace of an episode to `out` (shaped like
/// the policy's `theta`). Tabular: `C(o,a) - pi(o,a) N(o)` (the paper folds
/// beta into alpha). Log-linear: `Lambda_{m,b} = beta * sum_o mask_m(o)
/// (C(o,b) - N(o) pi(b|o))`. `probs(o)` is `pi(. | o)` as the episode used it.
/// Rows with one allowed action are skipped: their trace is zero.
pub fn add_trace<'p>(
    policy: &Policy,
    probs: impl Fn(usize) -> &'p [f64; 9],
    counts: &Counts,
    scale: f64,
    out: &mut [f64],
) {
    let mut rows = Vec::new();
    uncertain(counts, &policy.space, &mut rows);
    add_trace_of(policy, probs, counts, &rows, scale, out);
}

/// [`add_trace`] over the `rows` that [`uncertain`] listed.
fn add_trace_of<'p>(
    policy: &Policy,
    probs: impl Fn(usize) -> &'p [f64; 9],
    counts: &Counts,
    rows: &[usize],
    scale: f64,
    out: &mut [f64],
) {
    // `C(o, .) - pi(. | o) N(o)`; the representation is matched once, so
    // that a tabular row is one slice whose nine additions vectorize.
    let d = |o: usize| {
        let (p, row) = (probs(o), &counts.rows[o]);
        let n = row[9] as f64;
        std::array::from_fn::<f64, 9, _>(|a| row[a] as f64 - p[a] * n)
    };
    match &policy.representation {
        Representation::Tabular => {
            for &o in rows {
                let d = d(o);
                let out: &mut [f64; 9] = (&mut out[o * 9..o * 9 + 9]).try_into().expect("9");
                for a in 0..9 {
                    out[a] += scale * d[a];
                }
            }
        }
        Representation::LogLinear { masks } => {
            for &o in rows {
                let d = d(o);
                for (m, mask) in masks.iter().enumerate() {
                    if mask.matches(o) {
                        for a in 0..9 {
                            out[m * 9 + a] += scale * policy.beta * d[a];
                        }
                    }
                }
            }
        }
    }
}

/// GAPS learners: one shared policy (centralized: pooled counts, mean
/// reward) or one per module (distributed: own counts, own reward).
#[derive(Clone, Debug)]
pub struct Gaps {
    policies: Vec<Policy>,
    caches: Vec<PolicyCache>,
    counts: Vec<Counts>,
    task: Task,
    /// Per module: failed, always NOP (`docs/adapt.md` A2); empty when none has.
    failed: Vec<bool>,
    /// The update's rows of one learner (kept for its allocation).
    rows: Vec<usize>,
}

impl Gaps {
    /// Centralized GAPS from a starting policy.
    pub fn centralized(policy: Policy) -> Gaps {
        Gaps::distributed(vec![policy])
    }

    /// Distributed GAPS: module `i` learns `policies[i]`. With one policy,
    /// this is centralized.
    pub fn distributed(policies: Vec<Policy>) -> Gaps {
        let size = policies[0].space.size();
        let n = policies.len();
        Gaps {
            policies,
            caches: vec![PolicyCache::default(); n],
            counts: vec![Counts::new(size); n],
            task: Task::default(),
            failed: Vec::new(),
            rows: Vec::new(),
        }
    }

    /// The same learner rewarded for `task` (default: the paper's, East
    /// locomotion).
    pub fn with_task(self, task: Task) -> Gaps {
        Gaps { task, ..self }
    }

    /// Rewards from now on for `task`.
    pub fn set_task(&mut self, task: Task) {
        self.task = task;
    }

    /// Which modules have failed (`docs/adapt.md` A2): they take NOP at
    /// every turn, draw nothing and count nothing.
    pub fn set_failed(&mut self, failed: &[bool]) {
        self.failed = if failed.iter().any(|&f| f) {
            failed.to_vec()
        } else {
            Vec::new()
        };
    }

    /// Distributed: the learners of removed modules go (`removed`
    /// ascending, as before the removal). Centralized: nothing changes.
    pub fn remove_learners(&mut self, removed: &[usize]) {
        if self.is_centralized() {
            return;
        }
        for &i in removed.iter().rev() {
            self.policies.remove(i);
            self.caches.remove(i);
            self.counts.remove(i);
        }
    }

    /// Distributed: learners for added modules, with these policies.
    /// Centralized: nothing changes.
    pub fn add_learners(&mut self, policies: Vec<Policy>) {
        if self.is_centralized() {
            return;
        }
        let size = self.policies[0].space.size();
        for policy in policies {
            self.policies.push(policy);
            self.caches.push(PolicyCache::default());
            self.counts.push(Counts::new(size));
        }
    }

    pub fn is_centralized(&self) -> bool {
        self.policies.len() == 1
    }

    /// The policies as learned so far (one, or one per module).
    pub fn policies(&self) -> &[Policy] {
        &self.policies
    }

    pub fn into_policies(self) -> Vec<Policy> {
        self.policies
    }

    /// Runs one learning episode at `beta` and updates with rate `alpha`.
    /// Distributed learners first permute the modules over the start cells.
    pub fn learn<R: Rng + ?Sized>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        alpha: f64,
        beta: f64,
        rng: &mut R,
    ) -> Rewards {
        let rewards = self.act(robot, episode, beta, rng);
        self.update(&rewards, alpha);
        rewards
    }

    /// [`Gaps::learn`] without permuting the modules first: the robot goes
    /// on from where it is (a long run's window, `docs/adapt.md` A5).
    pub fn learn_in_place<R: Rng + ?Sized>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        alpha: f64,
        beta: f64,
        rng: &mut R,
    ) -> Rewards {
        let rewards = self.act_in_place(robot, episode, beta, rng);
        self.update(&rewards, alpha);
        rewards
    }

    /// [`Gaps::act`] without permuting the modules first.
    pub fn act_in_place<R: Rng + ?Sized>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        beta: f64,
        rng: &mut R,
    ) -> Rewards {
        self.act_with(robot, episode, beta, rng, false, &mut ())
    }

    /// [`Gaps::act`] (with `permute`) or [`Gaps::act_in_place`], watched
    /// by `observer` (film strips of a learning episode).
    pub fn act_watched<R: Rng + ?Sized, O: Observer>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        beta: f64,
        rng: &mut R,
        permute: bool,
        observer: &mut O,
    ) -> Rewards {
        self.act_with(robot, episode, beta, rng, permute, observer)
    }

    /// Runs an episode at `beta`, counting experience, without updating;
    /// returns the task's rewards.
    pub fn act<R: Rng + ?Sized>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        beta: f64,
        rng: &mut R,
    ) -> Rewards {
        self.act_with(robot, episode, beta, rng, true, &mut ())
    }

    fn act_with<R: Rng + ?Sized, O: Observer>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        beta: f64,
        rng: &mut R,
        permute: bool,
        observer: &mut O,
    ) -> Rewards {
        assert!(
            self.is_centralized() || self.policies.len() == robot.len(),
            "one policy per module"
        );
        for ((policy, cache), counts) in self
            .policies
            .iter_mut()
            .zip(&mut self.caches)
            .zip(&mut self.counts)
        {
            if policy.beta != beta {
                policy.beta = beta;
                cache.invalidate();
            }
            counts.clear();
        }
        PolicyCache::prepare_all(&mut self.caches, &self.policies);
        if permute && !self.is_centralized() {
            robot.shuffle_modules(rng);
        }
        let space = self.policies[0].space;
        let start = (!self.task.is_east()).then(|| robot.cells().to_vec());
        let result = match (self.is_centralized(), space.compiled()) {
            (true, MOORE) => self.run::<true, MOORE, R, O>(robot, episode, rng, observer),
            (true, ONE_HOP) => self.run::<true, ONE_HOP, R, O>(robot, episode, rng, observer),
            (true, MULTI_HOP) => self.run::<true, MULTI_HOP, R, O>(robot, episode, rng, observer),
            (true, _) => self.run::<true, ANY, R, O>(robot, episode, rng, observer),
            (false, MOORE) => self.run::<false, MOORE, R, O>(robot, episode, rng, observer),
            (false, ONE_HOP) => self.run::<false, ONE_HOP, R, O>(robot, episode, rng, observer),
            (false, MULTI_HOP) => self.run::<false, MULTI_HOP, R, O>(robot, episode, rng, observer),
            (false, _) => self.run::<false, ANY, R, O>(robot, episode, rng, observer),
        };
        self.counts.iter_mut().for_each(Counts::tally);
        match start {
            None => result.east_rewards(),
            Some(start) => self.task.rewards(&start, robot.cells()),
        }
    }

    /// The episode with an actor compiled for one kind of learner.
    fn run<const SHARED: bool, const SPACE: u8, R: Rng + ?Sized, O: Observer>(
        &mut self,
        robot: &mut Robot,
        episode: &Episode,
        rng: &mut R,
        observer: &mut O,
    ) -> EpisodeResult {
        let mut actor = Actor::<SHARED, SPACE> {
            space: self.policies[0].space,
            policies: &self.policies,
            caches: &mut self.caches,
            counts: &mut self.counts,
        };
        if self.failed.is_empty() {
            episode.run(robot, &mut actor, rng, observer)
        } else {
            let mut inert = Inert {
                failed: &self.failed,
                actor,
            };
            episode.run(robot, &mut inert, rng, observer)
        }
    }

    /// The update after an episode: `theta += alpha * R * trace`.
    pub fn update(&mut self, rewards: &Rewards, alpha: f64) {
        let centralized = self.is_centralized();
        for (k, policy) in self.policies.iter_mut().enumerate() {
            let reward = if centralized {
                rewards.robot
            } else {
                rewards.modules[k]
            };
            if reward == 0.0 {
                continue;
            }
            let mut theta = std::mem::take(&mut policy.theta);
            let (cache, counts) = (&mut self.caches[k], &self.counts[k]);
            uncertain(counts, &policy.space, &mut self.rows);
            add_trace_of(
                policy,
                |o| cache.cached(o),
                counts,
                &self.rows,
                alpha * reward,
                &mut theta,
            );
            policy.theta = theta;
            if let Representation::LogLinear { .. } = policy.representation {
                // A feature's parameters reach every observation it matches.
                cache.invalidate();
            }
            self.rows.iter().for_each(|&o| cache.forget(o));
        }
    }

    /// The counts of learner `k` in the last episode.
    pub fn counts(&self, k: usize) -> &Counts {
        &self.counts[k]
    }

    /// `pi(. | o)` of learner `k` as the last episode used it, for an
    /// observation `o` the episode met.
    pub fn episode_probabilities(&self, k: usize, o: usize) -> &[f64; 9] {
        self.caches[k].cached(o)
    }
}

/// The controller during a learning episode: samples and counts.
/// Compiled for one kind of learner, so that a turn does only what it
/// needs: `SHARED`, one policy for all modules (centralized); `SPACE`, the
/// observation space's [`compiled`](crate::space::compiled) kind.
struct Actor<'a, const SHARED: bool, const SPACE: u8> {
    /// Every policy's (they share it), read once rather than every turn.
    space: ObservationSpace,
    policies: &'a [Policy],
    caches: &'a mut [PolicyCache],
    counts: &'a mut [Counts],
}

impl<const SHARED: bool, const SPACE: u8> Controller for Actor<'_, SHARED, SPACE> {
    // Always: the episode loop's call would otherwise save and restore
    // registers on every turn.
    #[inline(always)]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let k = if SHARED { 0 } else { turn.module };
        let o = self.space.observe_as::<SPACE>(turn);
        self.counts[k].prefetch(o);
        let a = self.caches[k].sample(&self.policies[k], o, rng);
        self.counts[k].record(o, a);
        a
    }
}

/// An actor among failed modules: theirs take NOP, drawing and counting
/// nothing. A separate type, so that a learner without failures pays nothing.
struct Inert<'a, C> {
    failed: &'a [bool],
    actor: C,
}

impl<C: Controller> Controller for Inert<'_, C> {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        if self.failed[turn.module] {
            Action::Nop
        } else {
            self.actor.choose(turn, rng)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{LearnConfig, Learner, Mode, ObservationKind, SupportKind};
    use crate::trial::initial_policy;
    use srmr_lattice::stream;

    /// Counts are right and cleared whatever the order of records, tallies
    /// and clears.
    #[test]
    fn counts_tally_and_clear_in_any_order() {
        let mut counts = Counts::new(256);
        counts.record(70, Action::N);
        counts.record(3, Action::E);
        counts.tally();
        assert_eq!(counts.visited(), [3, 70]);
        // Met again, and a new one, then tallied again.
        counts.record(70, Action::N);
        counts.record(200, Action::S);
        counts.tally();
        assert_eq!(counts.visited(), [3, 70, 200]);
        assert_eq!((counts.n(70), counts.c(70, Action::N)), (2, 2));
        // Recorded after the tally, then cleared.
        counts.record(9, Action::W);
        counts.clear();
        counts.tally();
        assert!(counts.visited().is_empty());
        assert!((0..256).all(|o| Action::ALL.iter().all(|&a| counts.c(o, a) == 0)));
    }

    /// Keeping probabilities across episodes, and computing changed rows
    /// side by side, must not change learning: against a learner that
    /// computes every row when its episode first meets it.
    #[test]
    fn kept_probabilities_learn_what_fresh_ones_would() {
        // Pre-screened with the support bit: most rows have one allowed
        // action, and the kept learner does not recompute them.
        for (learner, mode, observation, prescreen, support) in [
            (
                Learner::Gaps,
                Mode::Centralized,
                ObservationKind::Moore,
                false,
                SupportKind::None,
            ),
            (
                Learner::Gaps,
                Mode::Distributed,
                ObservationKind::Moore,
                false,
                SupportKind::None,
            ),
            (
                Learner::Gaps,
                Mode::Distributed,
                ObservationKind::Moore,
                true,
                SupportKind::MultiHop,
            ),
            (
                Learner::Llgaps,
                Mode::Centralized,
                ObservationKind::Extended,
                false,
                SupportKind::None,
            ),
        ] {
            let config = LearnConfig {
                learner,
                mode,
                observation,
                prescreen,
                support,
                modules: 6,
                ..LearnConfig::default()
            }
            .resolve()
            .unwrap();
            let start = Robot::block(6).unwrap();
            let n = if mode == Mode::Distributed { 6 } else { 1 };
            let mut rng = stream(5, 0);
            let policies: Vec<Policy> = (0..n).map(|_| initial_policy(&config, &mut rng)).collect();
            let (mut kept, mut fresh) = (
                Gaps::distributed(policies.clone()),
                Gaps::distributed(policies),
            );
            let (mut rng_k, mut rng_f) = (stream(6, 0), stream(6, 0));
            let episode = Episode {
                steps: 30,
                ..Episode::default()
            };
            for e in 0..300 {
                // A beta that stays put for a while, then moves.
                let beta = 1.0 + (e / 100) as f64;
                fresh
                    .caches
                    .iter_mut()
                    .for_each(|c| *c = PolicyCache::default());
                let rk = kept.learn(&mut start.clone(), &episode, 0.05, beta, &mut rng_k);
                let rf = fresh.learn(&mut start.clone(), &episode, 0.05, beta, &mut rng_f);
                assert_eq!(rk, rf, "{learner:?} {mode:?}: episode {e}");
            }
            assert_eq!(kept.policies, fresh.policies, "{learner:?} {mode:?}");
        }
    }
}
