//! 3D Boltzmann policies over the observations met (`docs/cubes.md` K10,
//! K12): tabular rows, or LLGAPS's weights over feature masks with the
//! rows caching their scores; the allowed actions of an observation
//! (pre-screening, the support bit); the y-mirror.

use super::masks::cube_masks;
use crate::config::{Init, LearnConfig, Learner, SupportKind};
use crate::features::Mask;
use crate::prefetch::{prefetch, prefetch_bytes};
use crate::softmax::exp;
use rand::{Rng, RngExt};
use rustc_hash::FxHashMap;
use srmr_cubes::{prescreened, Action, ActionSet, Turn};

pub(crate) const A: usize = Action::COUNT;
/// The support bit, after the 18 cell bits.
pub const SUPPORT_BIT: u32 = 1 << 18;
const CELLS: u32 = SUPPORT_BIT - 1;
const ALL: u32 = (1 << A) - 1;

/// What a 3D policy observes and which actions it allows: the 18 cell
/// bits, the support bit when communicated, pre-screening.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CubeSpace {
    pub prescreen: bool,
    pub support: SupportKind,
}

impl CubeSpace {
    pub fn of(config: &LearnConfig) -> CubeSpace {
        CubeSpace {
            prescreen: config.prescreen,
            support: config.support,
        }
    }

    /// The turn's module's observation: the 18 bits, and bit 18 its
    /// support bit.
    #[inline]
    pub fn observe(&self, turn: &Turn<'_>) -> u32 {
        let o = turn.observation();
        let unsupported = match self.support {
            SupportKind::None => return o,
            SupportKind::OneHop => turn.robot().unsupported(turn.module, false),
            SupportKind::MultiHop => turn.robot().unsupported(turn.module, true),
        };
        o | (unsupported as u32) << 18
    }

    /// The actions `o` allows: NOP alone when the support bit is set; the
    /// pre-screened set when pre-screening; else all 19.
    pub fn allowed(&self, o: u32) -> ActionSet {
        if o & SUPPORT_BIT != 0 {
            ActionSet::EMPTY.with(Action::NOP)
        } else if self.prescreen {
            prescreened(o & CELLS)
        } else {
            ActionSet(ALL)
        }
    }
}

/// One observation's parameters (tabular) or scores (LLGAPS: the sum of
/// the weights of the masks it matches), probabilities and counts. In
/// this order, from a cache line's start: a turn reads the first four
/// lines (up to `obs`), unless the row must be computed again.
#[derive(Clone, Debug, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct Row {
    /// Running sums of `p` over the first 18 actions: a uniform number's
    /// action is how many of them it is at or above.
    cum: [f64; A - 1],
    counts: [u32; A],
    allowed: u32,
    /// `p` and `cum` (and an LLGAPS row's scores) are up to date.
    fresh: bool,
    met: bool,
    pub(crate) obs: u32,
    pub(crate) theta: [f64; A],
    p: [f64; A],
}

/// The bytes of a row a turn reads when the row is up to date.
const TURN_BYTES: usize = std::mem::offset_of!(Row, theta);

/// Observations below this have their row found in a dense table: the
/// 18 cell bits and the support bit.
const DENSE: u32 = 1 << 19;

/// Where each observation's row is: a table over the 19-bit observations
/// (one load a turn, where a hash map's lookup waited on two cache misses
/// in the tens of thousands of rows a 3D policy meets), made zeroed at the
/// first row; any wider observation in a hash map.
#[derive(Clone, Default, PartialEq)]
pub(crate) struct RowIndex {
    /// One more than the row of each observation below [`DENSE`]; 0: none.
    dense: Vec<u32>,
    wide: FxHashMap<u32, usize>,
}

impl RowIndex {
    #[inline]
    fn get(&self, o: u32) -> Option<usize> {
        if o < DENSE {
            match self.dense.get(o as usize) {
                Some(&r) if r != 0 => Some(r as usize - 1),
                _ => None,
            }
        } else {
            self.wide.get(&o).copied()
        }
    }

    /// Asks the processor to bring `o`'s entry into the cache (a dense one).
    #[inline(always)]
    fn prefetch(&self, o: u32) {
        if let Some(entry) = self.dense.get(o as usize) {
            prefetch(entry);
        }
    }

    fn insert(&mut self, o: u32, row: usize) {
        if o < DENSE {
            if self.dense.is_empty() {
                self.dense = vec![0; DENSE as usize];
            }
            self.dense[o as usize] = u32::try_from(row + 1).expect("fewer rows than observations");
        } else {
            self.wide.insert(o, row);
        }
    }
}

impl std::fmt::Debug for RowIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let dense = self.dense.iter().filter(|&&r| r != 0).count();
        f.debug_struct("RowIndex")
            .field("rows", &(dense + self.wide.len()))
            .finish()
    }
}

/// LLGAPS's parameters: per mask, a weight per action.
#[derive(Clone, Debug, PartialEq)]
pub struct Features {
    pub masks: Vec<Mask>,
    pub weights: Vec<[f64; A]>,
}

impl Features {
    fn scores(&self, o: u32) -> [f64; A] {
        let mut s = [0.0; A];
        for (mask, w) in self.masks.iter().zip(&self.weights) {
            if mask.matches(o as usize) {
                for a in 0..A {
                    s[a] += w[a];
                }
            }
        }
        s
    }
}

/// A Boltzmann policy over 3D observations, stored sparsely: tabular, an
/// observation never met has all parameters zero (uniform probabilities
/// over its allowed actions).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CubePolicy {
    pub beta: f64,
    /// An observation and its y-mirror image share the row of the smaller,
    /// actions mirrored for the image.
    pub mirror: bool,
    pub space: CubeSpace,
    /// LLGAPS's weights; none for a tabular policy.
    pub features: Option<Features>,
    pub(crate) index: RowIndex,
    pub(crate) rows: Vec<Row>,
    /// Rows met this episode.
    pub(crate) visited: Vec<usize>,
}

impl CubePolicy {
    /// A tabular policy allowing every action.
    pub fn new(beta: f64) -> CubePolicy {
        CubePolicy {
            beta,
            ..CubePolicy::default()
        }
    }

    /// The initial policy of a 3D config: LLGAPS's weights drawn from
    /// `rng` (`init_scale` uniform), mask by mask; a tabular policy draws
    /// its rows' noise as they are first met.
    pub fn initial<R: Rng + ?Sized>(config: &LearnConfig, beta: f64, rng: &mut R) -> CubePolicy {
        let features = (config.learner == Learner::Llgaps).then(|| {
            let masks = cube_masks();
            let scale = init_noise(config);
            let weights = masks
                .iter()
                .map(|_| std::array::from_fn(|_| noise(scale, rng)))
                .collect();
            Features { masks, weights }
        });
        CubePolicy {
            beta,
            mirror: config.mirror,
            space: CubeSpace::of(config),
            features,
            ..CubePolicy::default()
        }
    }

    /// Observations with a row.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The row an observation reads and whether its actions are mirrored:
    /// a mirrored policy's image observations read their canonical row.
    #[inline]
    pub(crate) fn canonical(&self, o: u32) -> (u32, bool) {
        if self.mirror {
            let m = mirror_observation(o);
            if m < o {
                return (m, true);
            }
        }
        (o, false)
    }

    /// `theta(o, .)`, the scores `pi(. | o)` is the softmax of (zeros for a
    /// tabular observation never met; mirrored as the policy is).
    pub fn theta(&self, o: u32) -> [f64; A] {
        let (c, mirrored) = self.canonical(o);
        let t = match &self.features {
            Some(f) => f.scores(c),
            None => self.index.get(c).map_or([0.0; A], |i| self.rows[i].theta),
        };
        if mirrored {
            std::array::from_fn(|a| t[Action::from_index(a).expect("one of 19").mirrored().index()])
        } else {
            t
        }
    }

    /// `pi(. | o)` at the policy's beta over the actions `o` allows.
    pub fn probabilities(&self, o: u32) -> [f64; A] {
        boltzmann(&self.theta(o), self.beta, self.space.allowed(o).0).0
    }

    /// The action a uniform number `u` in `[0, 1)` draws for `o`, as the
    /// learners and test runs draw it (in the canonical row of a mirrored
    /// policy, the action mirrored back).
    pub fn draw(&self, o: u32, u: f64) -> Action {
        let (c, mirrored) = self.canonical(o);
        let theta = match &self.features {
            Some(f) => f.scores(c),
            None => self.index.get(c).map_or([0.0; A], |i| self.rows[i].theta),
        };
        let (_, cum) = boltzmann(&theta, self.beta, self.space.allowed(c).0);
        let a =
            Action::from_index(cum.iter().map(|&t| (u >= t) as usize).sum()).expect("one of 19");
        if mirrored {
            a.mirrored()
        } else {
            a
        }
    }

    /// The most probable allowed action of `o` (the first of them).
    pub fn greedy(&self, o: u32) -> Action {
        let theta = self.theta(o);
        let allowed = self.space.allowed(o);
        let best = allowed
            .iter()
            .map(Action::index)
            .fold(None, |b: Option<usize>, a| match b {
                Some(b) if theta[b] >= theta[a] => Some(b),
                _ => Some(a),
            })
            .unwrap_or(0);
        Action::from_index(best).expect("one of 19")
    }

    /// The row of (canonical) `o`, made when first met: a tabular row with
    /// `init` noise from `rng`.
    pub(crate) fn row<R: Rng + ?Sized>(&mut self, o: u32, init: f64, rng: &mut R) -> usize {
        if let Some(i) = self.index.get(o) {
            return i;
        }
        let theta = if self.features.is_none() && init > 0.0 {
            std::array::from_fn(|_| rng.random_range(-init..=init))
        } else {
            [0.0; A]
        };
        self.rows.push(Row {
            obs: o,
            theta,
            p: [0.0; A],
            cum: [0.0; A - 1],
            fresh: false,
            counts: [0; A],
            met: false,
            allowed: self.space.allowed(o).0,
        });
        self.index.insert(o, self.rows.len() - 1);
        self.rows.len() - 1
    }

    /// Asks the processor to bring (canonical) `o`'s row into the cache, if
    /// it has one; changes nothing.
    #[inline(always)]
    pub(crate) fn prefetch_row(&self, o: u32) {
        if let Some(row) = self.index.get(o).and_then(|i| self.rows.get(i)) {
            prefetch_bytes(row, TURN_BYTES);
        }
    }

    /// Asks the processor to bring where (canonical) `o`'s row is into the
    /// cache; changes nothing.
    #[inline(always)]
    pub(crate) fn prefetch_index(&self, o: u32) {
        self.index.prefetch(o);
    }

    /// Draws (canonical) `o`'s action and, when `learning`, counts it.
    #[inline]
    pub(crate) fn act<R: Rng + ?Sized>(
        &mut self,
        o: u32,
        init: f64,
        learning: bool,
        rng: &mut R,
    ) -> Action {
        let i = self.row(o, init, rng);
        let beta = self.beta;
        let row = &mut self.rows[i];
        if !row.fresh {
            if let Some(f) = &self.features {
                row.theta = f.scores(o);
            }
            boltzmann_into(&row.theta, beta, row.allowed, &mut row.p, &mut row.cum);
            row.fresh = true;
        }
        let u: f64 = rng.random();
        let a = row.cum.iter().map(|&c| (u >= c) as usize).sum::<usize>();
        if learning {
            row.counts[a] += 1;
            if !row.met {
                row.met = true;
                self.visited.push(i);
            }
        }
        Action::from_index(a).expect("one of 19")
    }

    /// Probabilities to be computed again (a new beta).
    pub(crate) fn set_beta(&mut self, beta: f64) {
        if self.beta != beta {
            self.beta = beta;
            self.rows.iter_mut().for_each(|r| r.fresh = false);
        }
    }

    /// The GAPS update over the observations met this episode, whose
    /// counts then start again. Tabular: `theta(o, a) += alpha R (C(o, a) -
    /// pi(a | o) N(o))`; LLGAPS: `w(m, a) += alpha R beta sum_o mask_m(o)
    /// (C(o, a) - pi(a | o) N(o))`, and every row's scores change.
    ///
    /// When the next episode keeps this beta (`next_beta`), a tabular row
    /// that changed is computed again here, in cache, rather than when next
    /// met, which would wait on memory for its parameters: the same
    /// numbers. A row with one allowed action is certain and stays as it is
    /// (its trace is zero).
    pub(crate) fn update(&mut self, alpha: f64, reward: f64, next_beta: f64) {
        let beta = self.beta;
        let recompute = next_beta == beta;
        let mut changed = false;
        for (k, &i) in self.visited.iter().enumerate() {
            if let Some(&ahead) = self.visited.get(k + 4) {
                prefetch(&self.rows[ahead]);
            }
            let row = &mut self.rows[i];
            let n = row.counts.iter().sum::<u32>() as f64;
            if reward != 0.0 {
                let d: [f64; A] = std::array::from_fn(|a| row.counts[a] as f64 - row.p[a] * n);
                match &mut self.features {
                    None => {
                        for (t, d) in row.theta.iter_mut().zip(d) {
                            *t += alpha * reward * d;
                        }
                        if !recompute {
                            row.fresh = false;
                        } else if row.allowed.count_ones() > 1 {
                            boltzmann_into(&row.theta, beta, row.allowed, &mut row.p, &mut row.cum);
                        }
                    }
                    Some(f) => {
                        for (mask, w) in f.masks.iter().zip(&mut f.weights) {
                            if mask.matches(row.obs as usize) {
                                for (w, d) in w.iter_mut().zip(d) {
                                    *w += alpha * reward * beta * d;
                                }
                            }
                        }
                        changed = true;
                    }
                }
            }
            row.counts = [0; A];
            row.met = false;
        }
        self.visited.clear();
        if changed {
            self.rows.iter_mut().for_each(|r| r.fresh = false);
        }
    }

    /// The tabular rows `(observation, parameters)` in the order met.
    pub fn rows(&self) -> impl Iterator<Item = (u32, &[f64; A])> {
        self.rows.iter().map(|r| (r.obs, &r.theta))
    }

    /// A tabular row's parameters, as read from a file.
    pub(crate) fn set_row(&mut self, o: u32, theta: &[f64]) {
        let i = self.row(o, 0.0, &mut srmr_lattice::stream(0, 0));
        self.rows[i].theta.copy_from_slice(theta);
    }
}

/// The initial parameters' noise: uniform in `[-init_scale, init_scale]`,
/// or none.
pub(crate) fn init_noise(config: &LearnConfig) -> f64 {
    if config.init == Init::Uniform {
        config.init_scale
    } else {
        0.0
    }
}

fn noise<R: Rng + ?Sized>(scale: f64, rng: &mut R) -> f64 {
    if scale > 0.0 {
        rng.random_range(-scale..=scale)
    } else {
        0.0
    }
}

/// Probabilities over the `allowed` actions (a bit per action; zero for
/// the others) and the running sums a uniform number is compared with.
/// Every action allowed, this is the plain softmax. With the widest
/// vectors the processor has: each version does the same IEEE operations
/// in the same order on each action (Rust never fuses a multiply and an
/// add), so all give the same bits.
#[inline]
pub(crate) fn boltzmann(theta: &[f64; A], beta: f64, allowed: u32) -> ([f64; A], [f64; A - 1]) {
    let (mut p, mut cum) = ([0.0; A], [0.0; A - 1]);
    boltzmann_into(theta, beta, allowed, &mut p, &mut cum);
    (p, cum)
}

/// [`boltzmann`] into `p` and `cum` (a row's own, where a returned pair
/// would be copied into them).
#[inline]
pub(crate) fn boltzmann_into(
    theta: &[f64; A],
    beta: f64,
    allowed: u32,
    p: &mut [f64; A],
    cum: &mut [f64; A - 1],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F.
            return unsafe { boltzmann_avx512(theta, beta, allowed, p, cum) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2.
            return unsafe { boltzmann_avx2(theta, beta, allowed, p, cum) };
        }
    }
    boltzmann_portable::<20>(theta, beta, allowed, p, cum)
}

/// The actions padded to three vectors of eight lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn boltzmann_avx512(
    theta: &[f64; A],
    beta: f64,
    allowed: u32,
    p: &mut [f64; A],
    cum: &mut [f64; A - 1],
) {
    boltzmann_portable::<24>(theta, beta, allowed, p, cum)
}

/// The actions padded to five vectors of four lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn boltzmann_avx2(
    theta: &[f64; A],
    beta: f64,
    allowed: u32,
    p: &mut [f64; A],
    cum: &mut [f64; A - 1],
) {
    boltzmann_portable::<20>(theta, beta, allowed, p, cum)
}

/// [`boltzmann_into`] with the actions padded to `LANES` (whole vectors),
/// the padding's exponentials computed and dropped.
#[inline(always)]
fn boltzmann_portable<const LANES: usize>(
    theta: &[f64; A],
    beta: f64,
    allowed: u32,
    p: &mut [f64; A],
    cum: &mut [f64; A - 1],
) {
    // Plain loops: the vectorizer sees through them (the closures of
    // `array::from_fn` might not be inlined across target features).
    // A select, not a branch: which actions are allowed is no pattern
    // the processor could predict.
    let mut allowed_theta = [f64::NEG_INFINITY; LANES];
    for (a, &t) in theta.iter().enumerate() {
        allowed_theta[a] = if allowed >> a & 1 != 0 {
            t
        } else {
            f64::NEG_INFINITY
        };
    }
    // The largest by four running maxima, then a tree: not a chain of 19
    // comparisons, each waiting on the last. The same value as in any
    // order (no NaNs; only the sign of a zero maximum could differ, and
    // e^(±0) is 1 either way).
    let larger = |a: f64, b: f64| if a > b { a } else { b };
    let mut four = [f64::NEG_INFINITY; 4];
    for chunk in allowed_theta.chunks_exact(4) {
        for j in 0..4 {
            four[j] = larger(chunk[j], four[j]);
        }
    }
    let max = larger(larger(four[0], four[1]), larger(four[2], four[3]));
    // Every exponential first (so that they vectorize), then the masked out.
    let mut x = [0.0; LANES];
    for a in 0..A {
        x[a] = beta * (theta[a] - max);
    }
    let mut e = [0.0; LANES];
    for a in 0..LANES {
        let v = exp(x[a]);
        e[a] = if a < A && allowed >> a & 1 != 0 {
            v
        } else {
            0.0
        };
    }
    let total: f64 = e[..A].iter().sum();
    for a in 0..A {
        p[a] = e[a] / total;
    }
    let mut running = [0.0; A - 1];
    let mut sum = 0.0;
    for a in 0..A - 1 {
        sum += e[a];
        running[a] = sum;
    }
    for a in 0..A - 1 {
        cum[a] = running[a] / total;
    }
}

/// Bit `k` of an observation goes to bit `MIRROR_BITS[k]` in its y-mirror
/// image (N and S swap, and the edges with them).
const MIRROR_BITS: [u32; 18] = {
    // Bit `k` is the cell at offset `k + 1`, the offset of action `k + 1`.
    let mut table = [0u32; 18];
    let mut k = 0;
    while k < 18 {
        table[k] = srmr_cubes::MIRRORED[k + 1] as u32 - 1;
        k += 1;
    }
    table
};

/// Where each 6-bit chunk of the cell bits goes in the mirror image:
/// `MIRROR_CHUNKS[j][v]` is the image of bits `6j..6j + 6` holding `v`.
const MIRROR_CHUNKS: [[u32; 64]; 3] = {
    let mut table = [[0u32; 64]; 3];
    let mut j = 0;
    while j < 3 {
        let mut v = 0;
        while v < 64 {
            let mut k = 0;
            while k < 6 {
                if v >> k & 1 != 0 {
                    table[j][v] |= 1 << MIRROR_BITS[6 * j + k];
                }
                k += 1;
            }
            v += 1;
        }
        j += 1;
    }
    table
};

/// The y-mirror image of an observation: its 18 cell bits mirrored, the
/// support bit kept.
#[inline]
pub fn mirror_observation(o: u32) -> u32 {
    let chunk = |j: usize| MIRROR_CHUNKS[j][(o >> (6 * j) & 63) as usize];
    (o & !CELLS) | chunk(0) | chunk(1) | chunk(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_vector_width_gives_the_same_bits() {
        let mut rng = srmr_lattice::stream(7, 0);
        for i in 0..10_000u32 {
            // Some rows wide enough that e^x underflows to zero.
            let wide = if i % 3 == 0 { 600.0 } else { 3.0 };
            let theta: [f64; A] = std::array::from_fn(|_| rng.random_range(-wide..wide));
            let allowed = 1 | i.wrapping_mul(2_654_435_761) & ALL;
            let mut want = ([0.0; A], [0.0; A - 1]);
            boltzmann_portable::<20>(&theta, 1.5, allowed, &mut want.0, &mut want.1);
            assert_eq!(boltzmann(&theta, 1.5, allowed), want);
            #[cfg(target_arch = "x86_64")]
            {
                let mut got = ([0.0; A], [0.0; A - 1]);
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: checked just above.
                    unsafe { boltzmann_avx2(&theta, 1.5, allowed, &mut got.0, &mut got.1) };
                    assert_eq!(got, want);
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: checked just above.
                    unsafe { boltzmann_avx512(&theta, 1.5, allowed, &mut got.0, &mut got.1) };
                    assert_eq!(got, want);
                }
            }
            let p = want.0;
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!((0..A).all(|a| (allowed >> a & 1 != 0) || p[a] == 0.0));
        }
    }

    #[test]
    fn the_mirror_tables_move_each_bit() {
        for (k, &b) in MIRROR_BITS.iter().enumerate() {
            assert_eq!(mirror_observation(1 << k), 1 << b);
        }
        let o = 0b10_1100_0111_0101_1010 | SUPPORT_BIT;
        let bitwise = (0..18).fold(o & !CELLS, |m, k| m | (o >> k & 1) << MIRROR_BITS[k]);
        assert_eq!(mirror_observation(o), bitwise);
    }

    /// The update computes changed rows again when the beta stays, where
    /// they would otherwise be computed when next met: the same rows.
    #[test]
    fn rows_computed_in_the_update_are_those_computed_when_met() {
        for prescreen in [false, true] {
            let mut policy = CubePolicy {
                space: CubeSpace {
                    prescreen,
                    support: SupportKind::None,
                },
                ..CubePolicy::new(1.5)
            };
            let mut rng = srmr_lattice::stream(4, 0);
            for episode in 0..20 {
                for _ in 0..300 {
                    // Few observations, so that episodes meet rows again.
                    let o = rng.random_range(0..64u32) << (episode % 3);
                    policy.act(o, 0.01, true, &mut rng);
                }
                let (mut eager, mut lazy) = (policy.clone(), policy.clone());
                let reward = rng.random_range(-2.0..2.0);
                eager.update(0.1, reward, 1.5);
                lazy.update(0.1, reward, f64::NAN);
                for row in &mut lazy.rows {
                    if !row.fresh {
                        boltzmann_into(&row.theta, 1.5, row.allowed, &mut row.p, &mut row.cum);
                        row.fresh = true;
                    }
                }
                assert_eq!(eager.rows, lazy.rows, "episode {episode}");
                policy = eager;
            }
        }
    }
}
