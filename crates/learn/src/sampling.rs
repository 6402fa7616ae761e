//! Drawing actions: one uniform number against cumulative probabilities,
//! and the cache of a policy's probabilities that makes a turn cost O(1).

use crate::policy::Policy;
use crate::softmax::{Boltzmann, Rows, ROWS};
use rand::{Rng, RngExt};
use srmr_lattice::Action;

/// Draws an action from `p` with one uniform number.
pub fn sample<R: Rng + ?Sized>(p: &[f64; 9], rng: &mut R) -> Action {
    let mut total = 0.0;
    let running = p.map(|v| {
        total += v;
        total
    });
    Thresholds(thresholds(p, &running, 1.0)).sample(rng)
}

/// What a uniform number `u` is compared with to draw from weights `w`:
/// `scale` times their running sums `w[0] + ... + w[k]` for the actions `k`
/// before the last possible one (`w > 0`), and infinite from it on. Then
/// rounding that leaves the sum just under `u` picks the last possible
/// action, and an action of weight zero is never drawn.
#[inline(always)]
pub(crate) fn thresholds(w: &[f64; 9], running: &[f64; 9], scale: f64) -> [f64; 8] {
    let mut possible = 0u32;
    for (a, &w) in w.iter().enumerate() {
        possible |= ((w > 0.0) as u32) << a;
    }
    let last = 31 - (possible | 1).leading_zeros() as usize;
    let mut t = [0.0; 8];
    for k in 0..8 {
        t[k] = if k < last {
            running[k] * scale
        } else {
            f64::INFINITY
        };
    }
    t
}

/// [`thresholds`], in one cache line.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(64))]
struct Thresholds([f64; 8]);

impl Thresholds {
    /// The first action whose cumulative probability exceeds `u` is the
    /// number of thresholds at or below `u`, counted without branches
    /// (which the processor could not predict). The thresholds never
    /// decrease, so those at or below `u` come first: their count is where
    /// the first 0 of the comparisons is, one instruction, where a
    /// population count (not in the x86-64 baseline) would be five.
    #[inline]
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Action {
        let u: f64 = rng.random();
        let at_or_below = self.at_or_below(u);
        let below = (!at_or_below).trailing_zeros();
        debug_assert_eq!(below, at_or_below.count_ones(), "thresholds in order");
        // A match the compiler makes a copy of `below`, where indexing
        // `Action::ALL` would load from memory on the turn's critical path.
        match below {
            0 => Action::Nop,
            1 => Action::N,
            2 => Action::NE,
            3 => Action::E,
            4 => Action::SE,
            5 => Action::S,
            6 => Action::SW,
            7 => Action::W,
            _ => Action::NW,
        }
    }

    /// Bit `k` set when threshold `k` is at or below `u`.
    #[inline(always)]
    fn at_or_below(&self, u: f64) -> u32 {
        #[cfg(target_arch = "x86_64")]
        {
            // SSE2 is in the x86-64 baseline: two thresholds a comparison,
            // and their sign bits gathered, where the compiler would
            // compare one at a time.
            use std::arch::x86_64::{_mm_cmple_pd, _mm_loadu_pd, _mm_movemask_pd, _mm_set1_pd};
            // SAFETY: SSE2 is always there on x86-64, and each load reads
            // two of the eight thresholds.
            unsafe {
                let u = _mm_set1_pd(u);
                let t = self.0.as_ptr();
                let pair =
                    |k: usize| _mm_movemask_pd(_mm_cmple_pd(_mm_loadu_pd(t.add(k)), u)) as u32;
                pair(0) | pair(2) << 2 | pair(4) << 4 | pair(6) << 6
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.at_or_below_portable(u)
    }

    /// [`Thresholds::at_or_below`] one comparison at a time.
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    #[inline(always)]
    fn at_or_below_portable(&self, u: f64) -> u32 {
        let mut bits = 0;
        for (k, &t) in self.0.iter().enumerate() {
            bits |= ((u >= t) as u32) << k;
        }
        bits
    }
}

/// A policy's probabilities per observation, computed when first needed
/// and kept until the parameters they come from change: sampling then
/// costs O(1) per turn. Kept as separate arrays so that a turn reads one
/// small stamp and one cache line of thresholds; the probabilities are
/// read by the update.
///
/// Rows whose parameters changed are [`forget`](PolicyCache::forget)ten and
/// computed again together, [`ROWS`] at a time, by
/// [`prepare`](PolicyCache::prepare) before the next episode: a learner meets
/// most of them again, and a turn that computes its row must wait for it.
#[derive(Clone, Debug, Default)]
pub struct PolicyCache {
    /// Per observation: the generation its entries were computed in (0:
    /// not computed, or forgotten).
    stamps: Vec<u32>,
    thresholds: Vec<Thresholds>,
    probabilities: Vec<[f64; 9]>,
    generation: u32,
    /// Rows forgotten since the last `prepare`.
    pending: Vec<usize>,
}

impl PolicyCache {
    /// Forgets every observation (the whole policy, or its beta, changed).
    /// Rows forgotten before are still computed by the next `prepare`.
    pub fn invalidate(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamps.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
    }

    /// Forgets observation `o` (its parameters changed), to be computed
    /// again by the next [`prepare`](PolicyCache::prepare). Until then,
    /// [`cached`](PolicyCache::cached) still gives the old probabilities.
    #[inline]
    pub fn forget(&mut self, o: usize) {
        if let Some(s) = self.stamps.get_mut(o) {
            if *s != 0 {
                *s = 0;
                self.pending.push(o);
            }
        }
    }

    /// Computes every forgotten row again, side by side.
    pub fn prepare(&mut self, policy: &Policy) {
        PolicyCache::prepare_all(std::slice::from_mut(self), std::slice::from_ref(policy));
    }

    /// [`prepare`](PolicyCache::prepare) for learner `k`'s cache
    /// `caches[k]` and policy `policies[k]`, every learner's rows side by
    /// side: a distributed learner's modules forget a few rows each, fewer
    /// than [`ROWS`], and together they fill the lanes.
    pub fn prepare_all(caches: &mut [PolicyCache], policies: &[Policy]) {
        assert_eq!(caches.len(), policies.len(), "a policy per cache");
        let mut chunk = Chunk::default();
        for (k, policy) in policies.iter().enumerate() {
            if chunk.len > 0 && chunk.beta != policy.beta {
                chunk.compute(caches);
            }
            chunk.beta = policy.beta;
            let pending = std::mem::take(&mut caches[k].pending);
            for &o in &pending {
                chunk.push(k, o, policy);
                if chunk.len == ROWS {
                    chunk.compute(caches);
                }
            }
            // Keep the allocation for the next episode's rows.
            caches[k].pending = pending;
            caches[k].pending.clear();
        }
        if chunk.len > 0 {
            chunk.compute(caches);
        }
    }

    /// Draws an action after observation `o` from `policy`.
    #[inline(always)]
    pub fn sample<R: Rng + ?Sized>(&mut self, policy: &Policy, o: usize, rng: &mut R) -> Action {
        if self.stamps.get(o) != Some(&self.generation) {
            self.compute(policy, o);
        }
        self.thresholds[o].sample(rng)
    }

    /// Computes the probabilities after `o`; out of line, so that the
    /// turn loop stays small.
    #[inline(never)]
    fn compute(&mut self, policy: &Policy, o: usize) {
        if self.stamps.len() <= o {
            let size = policy.space.size();
            self.stamps.resize(size, 0);
            self.thresholds.resize(size, Thresholds([0.0; 8]));
            self.probabilities.resize(size, [0.0; 9]);
            self.generation = self.generation.max(1);
        }
        self.store(o, policy.boltzmann(o));
    }

    /// Keeps `b` as observation `o`'s row, current until forgotten.
    #[inline]
    fn store(&mut self, o: usize, b: Boltzmann) {
        self.stamps[o] = self.generation;
        self.probabilities[o] = b.p;
        self.thresholds[o] = Thresholds(b.thresholds);
    }

    /// The probabilities last computed after `o`: for every observation
    /// met in the last episode, those the episode sampled from.
    #[inline]
    pub fn cached(&self, o: usize) -> &[f64; 9] {
        &self.probabilities[o]
    }
}

/// Up to [`ROWS`] forgotten rows, of any learners at one beta, gathered
/// for [`Rows::new`].
struct Chunk {
    /// Lane `l`'s learner and observation.
    rows: [(usize, usize); ROWS],
    len: usize,
    scores: [[f64; ROWS]; 9],
    allowed: [u16; ROWS],
    beta: f64,
}

impl Default for Chunk {
    fn default() -> Chunk {
        Chunk {
            rows: [(0, 0); ROWS],
            len: 0,
            scores: [[0.0; ROWS]; 9],
            // Spare lanes compute a harmless row: NOP alone.
            allowed: [1; ROWS],
            beta: 0.0,
        }
    }
}

impl Chunk {
    #[inline]
    fn push(&mut self, k: usize, o: usize, policy: &Policy) {
        let l = self.len;
        self.rows[l] = (k, o);
        for (a, s) in policy.scores(o).into_iter().enumerate() {
            self.scores[a][l] = s;
        }
        self.allowed[l] = policy.space.allowed(o).bits();
        self.len += 1;
    }

    /// Computes the rows gathered into their caches, and empties the chunk.
    fn compute(&mut self, caches: &mut [PolicyCache]) {
        let rows = Rows::new(&self.scores, self.beta, &self.allowed);
        for (l, &(k, o)) in self.rows[..self.len].iter().enumerate() {
            caches[k].store(
                o,
                Boltzmann {
                    p: std::array::from_fn(|a| rows.p[a][l]),
                    thresholds: std::array::from_fn(|t| rows.thresholds[t][l]),
                },
            );
        }
        // The scores left in the lanes are finite, and harmless beside NOP alone.
        self.len = 0;
        self.allowed = [1; ROWS];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of several learners computed side by side, a chunk ending where
    /// the beta changes, are the rows each computes alone.
    #[test]
    fn rows_prepared_together_are_each_learners_own() {
        use crate::policy::Representation;
        use crate::space::ObservationSpace;
        let space = ObservationSpace {
            prescreen: true,
            ..ObservationSpace::MOORE
        };
        let mut rng = srmr_lattice::stream(4, 0);
        let policies: Vec<Policy> = [1.0, 1.0, 2.5, 2.5, 1.0]
            .into_iter()
            .map(|beta| {
                let mut p = Policy::zeros(space, Representation::Tabular, beta);
                p.randomize(3.0, &mut rng);
                p
            })
            .collect();
        let mut caches = vec![PolicyCache::default(); policies.len()];
        // Every row computed once, then a few forgotten (3, 7, 0, 12 and 5
        // of them: chunks across learners and part-filled ones).
        for (cache, policy) in caches.iter_mut().zip(&policies) {
            (0..space.size()).for_each(|o| cache.compute(policy, o));
        }
        let forgotten = [3usize, 7, 0, 12, 5];
        for (k, (cache, &n)) in caches.iter_mut().zip(&forgotten).enumerate() {
            (0..n).for_each(|i| cache.forget((37 * i + 11 * k) % space.size()));
        }
        PolicyCache::prepare_all(&mut caches, &policies);
        for (k, (cache, policy)) in caches.iter().zip(&policies).enumerate() {
            assert!(cache.pending.is_empty());
            for o in 0..space.size() {
                let b = policy.boltzmann(o);
                assert_eq!(cache.stamps[o], cache.generation, "learner {k}, row {o}");
                assert_eq!(cache.probabilities[o], b.p, "learner {k}, row {o}");
                assert_eq!(cache.thresholds[o].0, b.thresholds, "learner {k}, row {o}");
            }
        }
    }

    #[test]
    fn sampling_follows_probabilities() {
        let mut p = [0.0; 9];
        p[1] = 0.25;
        p[5] = 0.75;
        let mut rng = srmr_lattice::stream(1, 0);
        let n = 20_000;
        let fives = (0..n).filter(|_| sample(&p, &mut rng) == Action::S).count();
        assert!((fives as f64 / n as f64 - 0.75).abs() < 0.02);
    }

    #[test]
    fn the_vector_comparisons_are_the_plain_ones() {
        let mut rng = srmr_lattice::stream(3, 0);
        for _ in 0..10_000 {
            let mut w: [f64; 9] = std::array::from_fn(|_| rng.random::<f64>());
            // Some actions impossible, so that infinities end the row.
            w.iter_mut()
                .filter(|_| rng.random::<f64>() < 0.3)
                .for_each(|v| *v = 0.0);
            let mut total = 0.0;
            let running = w.map(|v| {
                total += v;
                total
            });
            let row = Thresholds(thresholds(&w, &running, 1.0 / total.max(1e-300)));
            for u in [0.0, rng.random(), rng.random(), 1.0 - f64::EPSILON / 2.0] {
                assert_eq!(
                    row.at_or_below(u),
                    row.at_or_below_portable(u),
                    "{row:?} {u}"
                );
            }
        }
    }

    #[test]
    fn impossible_actions_are_never_drawn() {
        // The sum of the two probabilities rounds to just under 1.
        let mut p = [0.0; 9];
        p[2] = 0.1;
        p[4] = 0.9 - 1e-16;
        let running = [0.0, 0.0, 0.1, 0.1, 1.0 - 1e-16, 1.0, 1.0, 1.0, 1.0];
        let t = thresholds(&p, &running, 1.0);
        assert_eq!(t[..5], [0.0, 0.0, 0.1, 0.1, f64::INFINITY]);
        let mut one = [0.0; 9];
        one[7] = 1.0;
        let mut rng = srmr_lattice::stream(2, 0);
        assert!((0..1000).all(|_| sample(&one, &mut rng) == Action::ALL[7]));
        assert!((0..1000).all(|_| {
            let a = sample(&p, &mut rng);
            a == Action::ALL[2] || a == Action::ALL[4]
        }));
    }
}
