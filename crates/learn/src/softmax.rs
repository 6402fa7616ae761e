//! The Boltzmann distribution over allowed actions, with an `e^x` of pure
//! IEEE arithmetic: every platform gives the same bits (the C library's
//! `exp` differs between libraries), and with no branches the exponentials
//! of a policy row run side by side in vector registers.

use crate::sampling::thresholds;
use srmr_lattice::ActionSet;

/// Softmax of `beta * scores` over `allowed` (stable for large scores);
/// zero outside `allowed`.
pub fn boltzmann(scores: &[f64; 9], beta: f64, allowed: ActionSet) -> [f64; 9] {
    Boltzmann::new(scores, beta, allowed).p
}

/// A Boltzmann distribution, ready for sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Boltzmann {
    pub p: [f64; 9],
    /// What sampling compares a uniform number with (see [`thresholds`]):
    /// from the running sums of the exponentials, normalized like `p`.
    pub thresholds: [f64; 8],
}

impl Boltzmann {
    /// With the widest vectors the processor has. Every version does the
    /// same IEEE operations on each lane (Rust never fuses a multiply and
    /// an add), so all give the same bits.
    #[inline]
    pub fn new(scores: &[f64; 9], beta: f64, allowed: ActionSet) -> Boltzmann {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2.
            return unsafe { Boltzmann::new_avx2(scores, beta, allowed) };
        }
        Boltzmann::new_portable(scores, beta, allowed)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn new_avx2(scores: &[f64; 9], beta: f64, allowed: ActionSet) -> Boltzmann {
        Boltzmann::new_portable(scores, beta, allowed)
    }

    #[inline(always)]
    fn new_portable(scores: &[f64; 9], beta: f64, allowed: ActionSet) -> Boltzmann {
        // Plain loops: the vectorizer sees through them (and the closures
        // of `array::map` might not be inlined across target features).
        let bits = allowed.bits();
        // Disallowed lanes (and the padding) are -inf, so their e^x is zero.
        let mut x = [f64::NEG_INFINITY; LANES];
        for a in 0..9 {
            let allowed = bits >> a & 1 == 1;
            x[a] = if allowed {
                beta * scores[a]
            } else {
                f64::NEG_INFINITY
            };
        }
        let max = max(&x);
        let mut e = [0.0; LANES];
        for a in 0..LANES {
            e[a] = exp(x[a] - max);
        }
        // The total by a tree, so that the division need not wait for the
        // running sums.
        let total = ((e[0] + e[1]) + (e[2] + e[3])) + ((e[4] + e[5]) + (e[6] + e[7])) + e[8];
        let inverse = 1.0 / total;
        let mut running = [0.0; 9];
        let mut sum = 0.0;
        for a in 0..9 {
            sum += e[a];
            running[a] = sum;
        }
        let mut p = [0.0; 9];
        for a in 0..9 {
            p[a] = e[a] * inverse;
        }
        Boltzmann {
            p,
            thresholds: thresholds(e[..9].try_into().expect("9 actions"), &running, inverse),
        }
    }

    /// All the probability on one action.
    pub fn certain(a: usize) -> Boltzmann {
        let p = std::array::from_fn(|b| (b == a) as u8 as f64);
        Boltzmann {
            p,
            thresholds: thresholds(&p, &std::array::from_fn(|b| (b >= a) as u8 as f64), 1.0),
        }
    }
}

/// How many rows [`Rows::new`] computes side by side.
pub(crate) const ROWS: usize = 8;

/// Boltzmann distributions of [`ROWS`] policy rows at once, laid out by
/// action: lane `l` of every array is row `l`. Each lane does exactly the
/// operations of [`Boltzmann::new`], so gives its bits; but the maximum,
/// the sums and the thresholds run down the actions within a lane, with no
/// shuffling across lanes, and no lane is padding. For the rows an update
/// changed, computed before the episode that meets them again.
pub(crate) struct Rows {
    pub p: [[f64; ROWS]; 9],
    pub thresholds: [[f64; ROWS]; 8],
}

impl Rows {
    /// `scores[a][l]` is the score of action `a` in row `l`, and bit `a` of
    /// `allowed[l]` says whether `a` is allowed there.
    #[inline]
    pub fn new(scores: &[[f64; ROWS]; 9], beta: f64, allowed: &[u16; ROWS]) -> Rows {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the processor has AVX-512F.
                return unsafe { Rows::new_avx512(scores, beta, allowed) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the processor has AVX2.
                return unsafe { Rows::new_avx2(scores, beta, allowed) };
            }
        }
        Rows::new_portable(scores, beta, allowed)
    }

    /// One vector of eight lanes per action.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn new_avx512(scores: &[[f64; ROWS]; 9], beta: f64, allowed: &[u16; ROWS]) -> Rows {
        Rows::new_portable(scores, beta, allowed)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn new_avx2(scores: &[[f64; ROWS]; 9], beta: f64, allowed: &[u16; ROWS]) -> Rows {
        Rows::new_portable(scores, beta, allowed)
    }

    #[inline(always)]
    fn new_portable(scores: &[[f64; ROWS]; 9], beta: f64, allowed: &[u16; ROWS]) -> Rows {
        let mut x = [[0.0; ROWS]; 9];
        for a in 0..9 {
            for l in 0..ROWS {
                let ok = allowed[l] >> a & 1 == 1;
                x[a][l] = if ok {
                    beta * scores[a][l]
                } else {
                    f64::NEG_INFINITY
                };
            }
        }
        // The same largest value as the tree of `max` (only the sign of a
        // zero could differ, and it does not reach e^(x - max)).
        let mut max = x[0];
        for xa in &x[1..] {
            for l in 0..ROWS {
                max[l] = if xa[l] > max[l] { xa[l] } else { max[l] };
            }
        }
        let mut e = [[0.0; ROWS]; 9];
        for a in 0..9 {
            for l in 0..ROWS {
                e[a][l] = exp(x[a][l] - max[l]);
            }
        }
        let mut inverse = [0.0; ROWS];
        for l in 0..ROWS {
            let total = ((e[0][l] + e[1][l]) + (e[2][l] + e[3][l]))
                + ((e[4][l] + e[5][l]) + (e[6][l] + e[7][l]))
                + e[8][l];
            inverse[l] = 1.0 / total;
        }
        let mut p = [[0.0; ROWS]; 9];
        for a in 0..9 {
            for l in 0..ROWS {
                p[a][l] = e[a][l] * inverse[l];
            }
        }
        // Threshold `k` is finite while a later action is possible: `k <
        // last` in the terms of [`thresholds`].
        let mut running = [[0.0; ROWS]; 8];
        let mut sum = [0.0; ROWS];
        for (a, running) in running.iter_mut().enumerate() {
            for l in 0..ROWS {
                sum[l] += e[a][l];
            }
            *running = sum;
        }
        let mut thresholds = [[0.0; ROWS]; 8];
        let mut later = [false; ROWS];
        for k in (0..8).rev() {
            for l in 0..ROWS {
                later[l] |= e[k + 1][l] > 0.0;
                let t = running[k][l] * inverse[l];
                thresholds[k][l] = if later[l] { t } else { f64::INFINITY };
            }
        }
        Rows { p, thresholds }
    }
}

/// The largest lane, by a tree of comparisons (no NaNs here).
#[inline(always)]
fn max(x: &[f64; LANES]) -> f64 {
    let m = |a: f64, b: f64| if a > b { a } else { b };
    let pairs: [f64; LANES / 2] = std::array::from_fn(|i| m(x[2 * i], x[2 * i + 1]));
    let quads: [f64; LANES / 4] = std::array::from_fn(|i| m(pairs[2 * i], pairs[2 * i + 1]));
    m(m(quads[0], quads[1]), quads[2])
}

/// Nine actions padded to three vectors of four lanes, so that the compiler
/// fills vector registers and leaves no scalar tail (nor masked stores,
/// which the loads after them would wait for).
const LANES: usize = 12;

pub const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// `ln 2` split so that `k * LN2_HI` is exact for `|k| < 2^11` (fdlibm's split).
pub const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
pub const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// Adding `1.5 * 2^52` rounds to an integer and leaves it in the low bits.
pub const SHIFT: f64 = 6_755_399_441_055_744.0;
/// Below this, `e^x` is under `3.4e-308` and is taken as zero.
pub const MIN: f64 = -708.0;
/// `1 / n!`, `n = 0..=13`: the Taylor series of `e^r` for `|r| <= ln(2) / 2`
/// to 13th order, whose remainder is far under one ulp.
pub const INV_FACTORIAL: [f64; 14] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `e^x` within two ulps for `-708 <= x <= 709`; zero below.
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    let underflow = x < MIN;
    let x = if underflow { MIN } else { x };
    // x = k ln 2 + r with k = round(x / ln 2), so e^x = 2^k e^r.
    let shifted = x * LOG2_E + SHIFT;
    let k = shifted - SHIFT;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // The series by Estrin's scheme: pairs, then powers r^2, r^4, r^8, so
    // that the additions do not wait on each other.
    let c = &INV_FACTORIAL;
    let (r2, pair) = (r * r, |i: usize| c[i] + c[i + 1] * r);
    let r4 = r2 * r2;
    let low = (pair(0) + pair(2) * r2) + (pair(4) + pair(6) * r2) * r4;
    let high = (pair(8) + pair(10) * r2) + pair(12) * r4;
    let er = low + high * (r4 * r4);
    // 2^k from k's bits in `shifted`: -1022 <= k <= 1023, a normal exponent.
    let k_bits = shifted.to_bits().wrapping_sub(SHIFT.to_bits());
    let e = er * f64::from_bits(k_bits.wrapping_add(1023) << 52);
    if underflow {
        0.0
    } else {
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use srmr_lattice::Action;

    #[test]
    fn exp_is_within_two_ulps() {
        let mut worst: f64 = 0.0;
        for i in 0..=200_000 {
            let x = -700.0 + 1400.0 * i as f64 / 200_000.0;
            let exact = x.exp();
            let ulp = f64::from_bits(exact.to_bits() + 1) - exact;
            worst = worst.max((exp(x) - exact).abs() / ulp);
        }
        assert!(worst <= 2.0, "{worst} ulps");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-708.5), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    }

    #[test]
    fn every_vector_width_gives_the_same_bits() {
        let mut rng = srmr_lattice::stream(3, 0);
        for i in 0..10_000u16 {
            let scores: [f64; 9] =
                std::array::from_fn(|_| rand::RngExt::random_range(&mut rng, -300.0..300.0));
            let allowed = ActionSet::from_bits(1 | i.wrapping_mul(7919) & 0x1ff);
            let want = Boltzmann::new_portable(&scores, 1.5, allowed);
            // Close to the textbook softmax, computed with the C library's exp.
            let x = |a: usize| match allowed.bits() >> a & 1 {
                1 => 1.5 * scores[a],
                _ => f64::NEG_INFINITY,
            };
            let max = (0..9).map(x).fold(f64::NEG_INFINITY, f64::max);
            let total: f64 = (0..9).map(|a| (x(a) - max).exp()).sum();
            for a in 0..9 {
                let exact = (x(a) - max).exp() / total;
                assert!((want.p[a] - exact).abs() <= 1e-14 * exact + 1e-300, "{a}");
            }
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: checked just above.
                assert_eq!(unsafe { Boltzmann::new_avx2(&scores, 1.5, allowed) }, want);
            }
        }
    }

    #[test]
    fn rows_side_by_side_give_each_row_its_bits() {
        let mut rng = srmr_lattice::stream(4, 0);
        for i in 0..2_000u16 {
            let mut scores = [[0.0; ROWS]; 9];
            let mut allowed = [0u16; ROWS];
            for l in 0..ROWS {
                for row in scores.iter_mut() {
                    // Some rows wide enough that e^x underflows to zero.
                    let wide = if l % 3 == 0 { 600.0 } else { 3.0 };
                    row[l] = rand::RngExt::random_range(&mut rng, -wide..wide);
                }
                // Every mask, one allowed action alone among them.
                allowed[l] = 1 | i.wrapping_mul(31).wrapping_add(l as u16 * 7919) & 0x1ff;
                if l == 5 {
                    allowed[l] = 1 << (i % 9);
                }
            }
            let rows = Rows::new_portable(&scores, 1.5, &allowed);
            for l in 0..ROWS {
                let row = std::array::from_fn(|a| scores[a][l]);
                let set = ActionSet::from_bits(allowed[l]);
                let want = if set.len() == 1 {
                    Boltzmann::certain(allowed[l].trailing_zeros() as usize)
                } else {
                    Boltzmann::new_portable(&row, 1.5, set)
                };
                let got = Boltzmann {
                    p: std::array::from_fn(|a| rows.p[a][l]),
                    thresholds: std::array::from_fn(|k| rows.thresholds[k][l]),
                };
                assert_eq!(got, want, "row {l} of batch {i}");
            }
            #[cfg(target_arch = "x86_64")]
            {
                let same = |other: Rows| (other.p, other.thresholds) == (rows.p, rows.thresholds);
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: checked just above.
                    assert!(same(unsafe { Rows::new_avx2(&scores, 1.5, &allowed) }));
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: checked just above.
                    assert!(same(unsafe { Rows::new_avx512(&scores, 1.5, &allowed) }));
                }
            }
        }
    }

    #[test]
    fn boltzmann_respects_the_mask_and_beta() {
        let mut s = [0.0; 9];
        s[3] = 1.0;
        let allowed: ActionSet = [Action::Nop, Action::E].into_iter().collect();
        let p = boltzmann(&s, 2.0, allowed);
        assert_eq!(p.iter().filter(|&&v| v > 0.0).count(), 2);
        let expected = 2f64.exp() / (1.0 + 2f64.exp());
        assert!((p[3] - expected).abs() < 1e-12);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn boltzmann_survives_huge_scores() {
        let s = [1e6, -1e6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3e5];
        let p = boltzmann(&s, 3.0, ActionSet::ALL);
        assert_eq!(p, std::array::from_fn(|a| (a == 0) as u8 as f64));
    }
}
