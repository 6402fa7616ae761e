//! Statistics for reporting trials (`SPEC.md` section 10, the paper's
//! section 4.2): mean, sample standard deviation and standard error,
//! percentile-bootstrap confidence intervals, Welch's t-test, the
//! Mann-Whitney U test, and learning curves smoothed per trial with a
//! trailing moving window, averaged over trials, with standard errors.
//!
//! Everything is a pure function of `f64` slices; the bootstrap takes its
//! generator from the caller (pass `srmr_lattice::stream(seed, k)`), so the
//! same seed gives the same interval on every platform. The t and normal
//! distributions come from `statrs`.
//!
//! ```
//! use srmr_learn::{mean, smoothed_mean_curve, standard_error, welch_t_test};
//!
//! let a = [2.1, 3.4, 1.9, 5.6, 4.4];
//! let b = [1.2, 0.8, 2.5, 1.9, 0.4];
//! assert!((mean(&a) - 3.48).abs() < 1e-12);
//! assert!(standard_error(&a) > 0.0);
//! assert!(welch_t_test(&a, &b).p < 0.05);
//!
//! // Two trials of 40 episodes stored as means of blocks of 10 episodes:
//! // a 20-episode window, a point every 20 episodes.
//! let trials = vec![vec![1.0, 2.0, 3.0, 4.0], vec![3.0, 4.0, 5.0, 6.0]];
//! let curve = smoothed_mean_curve(&trials, 10, 20, 20);
//! assert_eq!(curve.len(), 2);
//! assert_eq!(curve[0].episode, 20);
//! assert!((curve[0].mean - 2.5).abs() < 1e-12); // (1.5 + 3.5) / 2
//! assert!((curve[1].se - 1.0).abs() < 1e-12); // sd(3.5, 5.5) / sqrt(2)
//! ```

use rand::{Rng, RngExt};
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

/// Arithmetic mean; NaN for an empty slice.
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Sample standard deviation (divisor `n - 1`); 0 for fewer than two
/// values.
pub fn sd(values: &[f64]) -> f64 {
    variance(values).sqrt()
}

/// Standard error of the mean, `sd / sqrt(n)`; 0 for fewer than two values.
pub fn standard_error(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    sd(values) / (values.len() as f64).sqrt()
}

/// Sample variance (divisor `n - 1`), two-pass; 0 for fewer than two values.
fn variance(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let m = mean(values);
    values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (values.len() - 1) as f64
}

/// Percentile bootstrap confidence interval `(low, high)` of the mean:
/// `resamples` resamples of `values.len()` values drawn with replacement
/// (indices from `rng.random_range(0..n)`, so the result is fixed by the
/// generator's state), and the `(1 - confidence) / 2` and
/// `(1 + confidence) / 2` quantiles of their means, interpolated linearly
/// between order statistics (numpy's default). An empty slice gives
/// `(NaN, NaN)` and draws nothing; a single value gives `(v, v)`.
///
/// # Panics
/// If `confidence` is not strictly between 0 and 1, or `resamples` is 0.
pub fn bootstrap_ci<R: Rng + ?Sized>(
    values: &[f64],
    confidence: f64,
    resamples: usize,
    rng: &mut R,
) -> (f64, f64) {
    assert!(
        confidence > 0.0 && confidence < 1.0,
        "confidence must be in (0, 1), got {confidence}"
    );
    assert!(resamples > 0, "bootstrap_ci needs at least one resample");
    let n = values.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let tail = (1.0 - confidence) / 2.0;
    (quantile(&means, tail), quantile(&means, 1.0 - tail))
}

/// Quantile `q` of sorted, non-empty `sorted`, linear between order
/// statistics (Hyndman and Fan type 7).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The result of [`welch_t_test`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TTest {
    /// `(mean(a) - mean(b)) / sqrt(var(a)/n_a + var(b)/n_b)`.
    pub t: f64,
    /// Welch-Satterthwaite degrees of freedom.
    pub df: f64,
    /// Two-sided p-value, `P(|T| >= |t|)` for `T` Student-t with `df`.
    pub p: f64,
}

/// Welch's unequal-variances t-test of equal means, two-sided (scipy's
/// `ttest_ind(a, b, equal_var=False)`). Fewer than two values in either
/// sample give NaN everywhere. When both samples are constant the
/// degrees of freedom are NaN, and `t` is NaN (equal means, `p` NaN) or
/// ±infinity (`p` = 0).
pub fn welch_t_test(a: &[f64], b: &[f64]) -> TTest {
    if a.len() < 2 || b.len() < 2 {
        return TTest {
            t: f64::NAN,
            df: f64::NAN,
            p: f64::NAN,
        };
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (qa, qb) = (variance(a) / na, variance(b) / nb);
    let t = (mean(a) - mean(b)) / (qa + qb).sqrt();
    let df = (qa + qb).powi(2) / (qa * qa / (na - 1.0) + qb * qb / (nb - 1.0));
    let p = if t.is_nan() {
        f64::NAN
    } else if t.is_infinite() {
        0.0
    } else {
        match StudentsT::new(0.0, 1.0, df) {
            // The survival function keeps precision far in the tail.
            Ok(dist) => (2.0 * dist.sf(t.abs())).min(1.0),
            Err(_) => f64::NAN,
        }
    };
    TTest { t, df, p }
}

/// The Mann-Whitney U test (Wilcoxon rank-sum), two-sided: returns
/// `(u, p)` with `u` the statistic of `a` (its rank sum less
/// `n_a (n_a + 1) / 2`, ties given mid-ranks) and `p` from the normal
/// approximation with tie correction and continuity correction, as
/// scipy's `mannwhitneyu(a, b, method="asymptotic")`. The approximation
/// is rough for samples under about 8 each (scipy would switch to the
/// exact distribution there). Either sample empty gives `(NaN, NaN)`; all
/// values tied gives `p` = 1.
pub fn mann_whitney_u(a: &[f64], b: &[f64]) -> (f64, f64) {
    if a.is_empty() || b.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let n = na + nb;
    // (value, from a?) sorted by value; mid-ranks over runs of ties.
    let mut all: Vec<(f64, bool)> = a
        .iter()
        .map(|&v| (v, true))
        .chain(b.iter().map(|&v| (v, false)))
        .collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut rank_sum_a = 0.0;
    let mut tie_term = 0.0; // sum of t^3 - t over runs of t ties
    let mut i = 0;
    while i < all.len() {
        let mut j = i + 1;
        while j < all.len() && all[j].0 == all[i].0 {
            j += 1;
        }
        // Ranks i+1 ..= j share their mean.
        let mid_rank = (i + 1 + j) as f64 / 2.0;
        let in_a = all[i..j].iter().filter(|x| x.1).count() as f64;
        rank_sum_a += in_a * mid_rank;
        let t = (j - i) as f64;
        tie_term += t * t * t - t;
        i = j;
    }
    let u = rank_sum_a - na * (na + 1.0) / 2.0;
    let mu = na * nb / 2.0;
    let sigma = (na * nb / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)))).sqrt();
    if sigma == 0.0 || sigma.is_nan() {
        return (u, 1.0);
    }
    let u_big = u.max(na * nb - u);
    let z = (u_big - mu - 0.5) / sigma;
    let normal = Normal::new(0.0, 1.0).expect("the standard normal is valid");
    (u, (2.0 * normal.sf(z)).clamp(0.0, 1.0))
}

/// Trailing moving average: point `i` is the mean of
/// `values[i + 1 - window ..= i]`, the first `window - 1` points the mean
/// of what there is so far (`values[..= i]`). Same length as `values`.
///
/// # Panics
/// If `window` is 0.
pub fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
    assert!(window > 0, "moving_average needs a window of at least 1");
    let mut sum = 0.0;
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            sum += v;
            if i >= window {
                sum -= values[i - window];
            }
            sum / (i + 1).min(window) as f64
        })
        .collect()
}

/// Means of consecutive blocks of `block` values, the way trials store
/// their learning curves compactly (block `j` holds episodes
/// `j * block .. (j + 1) * block`); a last, shorter block is averaged over
/// what it has.
///
/// # Panics
/// If `block` is 0.
pub fn block_means(values: &[f64], block: usize) -> Vec<f64> {
    assert!(block > 0, "block_means needs blocks of at least 1 value");
    values.chunks(block).map(mean).collect()
}

/// One point of a [`smoothed_mean_curve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothedPoint {
    /// Episodes completed: the point covers the `window` episodes up to and
    /// including episode number `episode`, counted from 1 (so the last point
    /// of a 10,000-episode trial is at 10,000).
    pub episode: u64,
    /// Mean over trials of each trial's smoothed reward.
    pub mean: f64,
    /// Standard error over trials of the smoothed reward ([`standard_error`];
    /// 0 with a single trial).
    pub se: f64,
}

/// The paper's learning curve (section 4.2): each trial smoothed with a
/// trailing moving window of `window` episodes, then the mean and standard
/// error over trials every `every` episodes.
///
/// `trials[k][j]` is trial `k`'s mean reward over episodes
/// `j * block .. (j + 1) * block` (0-based), as made by [`block_means`];
/// pass `block = 1` for per-episode rewards. `window` and `every` count
/// episodes and must be multiples of `block`: the smoothed value at the end
/// of a block is then exactly the moving average of the per-episode
/// rewards (provided every block is full), and early points average what
/// there is, as [`moving_average`] does. Points are at episodes `every`,
/// `2 * every`, ... up to the trials' length in episodes; use
/// `every = block` for the full-resolution line and, for instance,
/// `every = 1000` for the error bars.
///
/// No trials give no points.
///
/// # Panics
/// If `block` is 0, `window` or `every` is 0 or not a multiple of `block`,
/// or the trials differ in length.
pub fn smoothed_mean_curve(
    trials: &[Vec<f64>],
    block: usize,
    window: usize,
    every: usize,
) -> Vec<SmoothedPoint> {
    assert!(block > 0, "block must be at least 1 episode");
    assert!(
        window > 0 && window.is_multiple_of(block),
        "window ({window}) must be a positive multiple of block ({block})"
    );
    assert!(
        every > 0 && every.is_multiple_of(block),
        "every ({every}) must be a positive multiple of block ({block})"
    );
    let Some(first) = trials.first() else {
        return Vec::new();
    };
    let len = first.len();
    assert!(
        trials.iter().all(|t| t.len() == len),
        "trials must have equal lengths"
    );
    let smoothed: Vec<Vec<f64>> = trials
        .iter()
        .map(|t| moving_average(t, window / block))
        .collect();
    let step = every / block;
    (step - 1..len)
        .step_by(step)
        .map(|j| {
            let at: Vec<f64> = smoothed.iter().map(|s| s[j]).collect();
            SmoothedPoint {
                episode: ((j + 1) * block) as u64,
                mean: mean(&at),
                se: standard_error(&at),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values from numpy 2.4 / scipy 1.17.
    const A: [f64; 8] = [2.1, 3.4, 1.9, 5.6, 4.4, 3.3, 2.8, 4.9];
    const B: [f64; 11] = [1.2, 0.8, 2.5, 1.9, 3.1, 0.4, 1.7, 2.2, 1.1, 2.9, 0.6];

    fn close(x: f64, y: f64, tol: f64) {
        assert!(
            (x - y).abs() <= tol * y.abs().max(1.0),
            "{x} is not {y} (tol {tol})"
        );
    }

    #[test]
    fn mean_sd_and_standard_error_match_numpy() {
        close(mean(&A), 3.55, 1e-14);
        close(sd(&A), 1.32125481483107, 1e-13); // np.std(ddof=1)
        close(standard_error(&A), 0.4671341196212129, 1e-13); // scipy.stats.sem
        assert!(mean(&[]).is_nan());
        assert_eq!(sd(&[4.0]), 0.0);
        assert_eq!(standard_error(&[4.0]), 0.0);
        assert_eq!(standard_error(&[]), 0.0);
        assert_eq!(sd(&[2.5, 2.5, 2.5]), 0.0);
    }

    #[test]
    fn welch_matches_scipy() {
        let r = welch_t_test(&A, &B);
        close(r.t, 3.4459802604490197, 1e-12);
        close(r.df, 11.87058974413206, 1e-12);
        close(r.p, 0.004913772335852106, 1e-9);
        // Far in the tail with few degrees of freedom.
        let r = welch_t_test(&[10.0, 10.5, 9.8], &[1.0, 1.2, 0.9, 1.1]);
        close(r.t, 41.52424783057171, 1e-12);
        close(r.df, 2.388385199705955, 1e-12);
        close(r.p, 0.0001796420794697545, 1e-8);
        // Symmetric in sign, p in [0, 1].
        let s = welch_t_test(&B, &A);
        close(s.t, -3.4459802604490197, 1e-12);
        close(s.p, 0.004913772335852106, 1e-9);
        let same = welch_t_test(&A, &A);
        assert_eq!(same.t, 0.0);
        close(same.p, 1.0, 1e-12);
    }

    #[test]
    fn welch_degenerate_cases() {
        let r = welch_t_test(&[1.0], &A);
        assert!(r.t.is_nan() && r.df.is_nan() && r.p.is_nan());
        let r = welch_t_test(&[1.0, 1.0], &[2.0, 2.0]);
        assert_eq!(r.t, f64::NEG_INFINITY);
        assert_eq!(r.p, 0.0);
        let r = welch_t_test(&[1.0, 1.0], &[1.0, 1.0]);
        assert!(r.t.is_nan() && r.p.is_nan());
    }

    #[test]
    fn mann_whitney_matches_scipy_asymptotic() {
        // scipy.stats.mannwhitneyu(x, y, method="asymptotic")
        let (u, p) = mann_whitney_u(&A, &B);
        close(u, 77.5, 1e-14);
        close(p, 0.006409122316743898, 1e-9);
        // With many ties.
        let c = [1.0, 2.0, 2.0, 3.0, 3.0, 3.0, 4.0, 7.0];
        let d = [2.0, 3.0, 3.0, 5.0, 6.0, 6.0, 8.0, 9.0, 9.0];
        let (u, p) = mann_whitney_u(&c, &d);
        close(u, 16.0, 1e-14);
        close(p, 0.05651855511195005, 1e-9);
        // u(a, b) + u(b, a) = n_a n_b, same p.
        let (v, q) = mann_whitney_u(&d, &c);
        close(v, 8.0 * 9.0 - 16.0, 1e-14);
        close(q, 0.05651855511195005, 1e-9);
        let (u, p) = mann_whitney_u(&[1.0, 2.0], &[3.0, 4.0, 5.0]);
        close(u, 0.0, 1e-14);
        close(p, 0.14891467317876572, 1e-9);
        assert_eq!(mann_whitney_u(&[1.0, 1.0], &[1.0, 1.0]), (2.0, 1.0));
        assert!(mann_whitney_u(&[], &A).0.is_nan());
    }

    #[test]
    fn moving_average_is_trailing_and_starts_on_what_there_is() {
        let x = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
        let expected = [
            3.0,
            2.0,
            2.6666666666666665,
            2.0,
            3.3333333333333335,
            5.0,
            5.333333333333333,
            5.666666666666667,
        ];
        let got = moving_average(&x, 3);
        assert_eq!(got.len(), x.len());
        for (g, e) in got.iter().zip(expected) {
            close(*g, e, 1e-14);
        }
        assert_eq!(moving_average(&x, 1), x);
        assert!(moving_average(&[], 5).is_empty());
        // A window longer than the data is the running mean.
        close(moving_average(&x, 100)[7], mean(&x), 1e-14);
    }

    #[test]
    fn block_means_average_chunks() {
        assert_eq!(block_means(&[1.0, 3.0, 5.0, 7.0, 9.0], 2), [2.0, 6.0, 9.0]);
        assert!(block_means(&[], 10).is_empty());
    }

    /// A reproducible noisy learning curve of `n` episodes.
    fn noisy_trial(seed: u64, n: usize) -> Vec<f64> {
        let mut rng = srmr_lattice::stream(seed, 0);
        (0..n)
            .map(|e| (e as f64 / 100.0).sqrt() + rng.random_range(-1.0..1.0))
            .collect()
    }

    #[test]
    fn block_curve_equals_the_per_episode_curve_at_block_ends() {
        let episodes: Vec<Vec<f64>> = (0..5).map(|k| noisy_trial(k, 2000)).collect();
        let blocks: Vec<Vec<f64>> = episodes.iter().map(|t| block_means(t, 10)).collect();
        let fine = smoothed_mean_curve(&episodes, 1, 100, 10);
        let coarse = smoothed_mean_curve(&blocks, 10, 100, 10);
        assert_eq!(fine.len(), 200);
        assert_eq!(coarse.len(), 200);
        for (f, c) in fine.iter().zip(&coarse) {
            assert_eq!(f.episode, c.episode);
            close(c.mean, f.mean, 1e-12);
            close(c.se, f.se, 1e-10);
        }
        assert_eq!(coarse[0].episode, 10);
        assert_eq!(coarse.last().unwrap().episode, 2000);
        let bars = smoothed_mean_curve(&blocks, 10, 100, 1000);
        assert_eq!(
            bars.iter().map(|p| p.episode).collect::<Vec<_>>(),
            [1000, 2000]
        );
        assert_eq!(bars[1], coarse[199]);
    }

    #[test]
    fn curve_points_are_mean_and_se_of_smoothed_trials() {
        // Per-episode rewards, window 2, every 2.
        let trials = vec![vec![0.0, 2.0, 4.0, 6.0], vec![2.0, 2.0, 2.0, 2.0]];
        let curve = smoothed_mean_curve(&trials, 1, 2, 2);
        // Smoothed: [0, 1, 3, 5] and [2, 2, 2, 2]; points at indices 1, 3.
        assert_eq!(curve.len(), 2);
        assert_eq!(curve[0].episode, 2);
        close(curve[0].mean, 1.5, 1e-14);
        close(curve[0].se, standard_error(&[1.0, 2.0]), 1e-14);
        assert_eq!(curve[1].episode, 4);
        close(curve[1].mean, 3.5, 1e-14);
        close(curve[1].se, 1.5, 1e-14); // sd(5, 2) = 2.1213 / sqrt(2)
        let one = smoothed_mean_curve(&trials[..1], 1, 2, 1);
        assert!(one.iter().all(|p| p.se == 0.0));
        assert!(smoothed_mean_curve(&[], 10, 100, 1000).is_empty());
    }

    #[test]
    #[should_panic(expected = "multiple of block")]
    fn window_must_be_whole_blocks() {
        smoothed_mean_curve(&[vec![1.0; 10]], 10, 95, 100);
    }

    #[test]
    #[should_panic(expected = "equal lengths")]
    fn trials_must_have_equal_lengths() {
        smoothed_mean_curve(&[vec![1.0; 10], vec![1.0; 9]], 1, 2, 2);
    }

    #[test]
    fn bootstrap_is_reproducible_and_sensible() {
        let values = noisy_trial(3, 400);
        let ci = |seed| bootstrap_ci(&values, 0.95, 2000, &mut srmr_lattice::stream(seed, 1));
        let (lo, hi) = ci(11);
        assert_eq!(ci(11), (lo, hi), "same stream, same interval");
        assert_ne!(ci(12), (lo, hi));
        let m = mean(&values);
        assert!(lo < m && m < hi);
        // For 400 values it is close to the normal-theory interval.
        let half = 1.959964 * standard_error(&values);
        close(hi - lo, 2.0 * half, 0.1);
        close((lo + hi) / 2.0, m, 0.01);
        // Narrower at lower confidence.
        let (lo90, hi90) = bootstrap_ci(&values, 0.9, 2000, &mut srmr_lattice::stream(11, 1));
        assert!(hi90 - lo90 < hi - lo);
        let mut rng = srmr_lattice::stream(0, 0);
        assert_eq!(bootstrap_ci(&[2.5], 0.95, 50, &mut rng), (2.5, 2.5));
        let (a, b) = bootstrap_ci(&[], 0.95, 50, &mut rng);
        assert!(a.is_nan() && b.is_nan());
    }

    #[test]
    fn quantile_interpolates_like_numpy() {
        let s = [1.0, 2.0, 4.0, 8.0];
        close(quantile(&s, 0.0), 1.0, 1e-15);
        close(quantile(&s, 1.0), 8.0, 1e-15);
        close(quantile(&s, 0.5), 3.0, 1e-15); // np.percentile(s, 50)
        close(quantile(&s, 0.025), 1.075, 1e-14);
        close(quantile(&s, 0.975), 7.7, 1e-14);
    }
}
