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

/// The largest lane, by a tree of comparisons (no NaNs here).
#[inline(always)]
fn max(x: &[f64; LANES]) -> f64 {
    let m = |a: f64, b: f64| if a > b { a } else { b };
    let pairs = [
        m(x[0], x[1]),
        m(x[2], x[3]),
        m(x[4], x[5]),
        m(x[6], x[7]),
        m(x[8], x[9]),
    ];
    m(m(m(pairs[0], pairs[1]), m(pairs[2], pairs[3])), pairs[4])
}

/// Nine actions padded to an even number of lanes, so that the compiler
/// fills vector registers and leaves no scalar tail.
const LANES: usize = 10;

const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// `ln 2` split so that `k * LN2_HI` is exact for `|k| < 2^11` (fdlibm's split).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// Adding `1.5 * 2^52` rounds to an integer and leaves it in the low bits.
const SHIFT: f64 = 6_755_399_441_055_744.0;
/// Below this, `e^x` is under `3.4e-308` and is taken as zero.
const MIN: f64 = -708.0;
/// `1 / n!`, `n = 0..=13`: the Taylor series of `e^r` for `|r| <= ln(2) / 2`
/// to 13th order, whose remainder is far under one ulp.
const INV_FACTORIAL: [f64; 14] = [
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
fn exp(x: f64) -> f64 {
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
