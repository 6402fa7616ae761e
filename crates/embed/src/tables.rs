//! The policy as lookup tables: the greedy action and integer sampling
//! thresholds of every observation.

use srmr_learn::Policy;

/// The values a 32-bit random number `r` takes when the tables sample:
/// `0 ..= 2^32 - 2`. One value fewer than 32 bits give, so that a threshold
/// of `u32::MAX` is out of reach and the actions after the last possible
/// one are never drawn.
pub const DRAWS: f64 = u32::MAX as f64;

/// Per observation, [`Policy::greedy`] and the thresholds that sample
/// [`Policy::probabilities`] with one 32-bit number.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PolicyTables {
    /// Action index (0..9) per observation.
    pub greedy: Vec<u8>,
    /// Per observation, see [`thresholds`].
    pub thresholds: Vec<[u32; 8]>,
}

impl PolicyTables {
    /// The tables of every observation of `policy`'s space.
    pub fn new(policy: &Policy) -> PolicyTables {
        let size = policy.space.size();
        PolicyTables {
            greedy: (0..size).map(|o| policy.greedy(o).index() as u8).collect(),
            thresholds: (0..size)
                .map(|o| thresholds(&policy.probabilities(o)))
                .collect(),
        }
    }

    /// The action drawn after `o` with random number `r` (`r = u32::MAX` is
    /// taken as `u32::MAX - 1`), as `srmr_policy_sample` does.
    pub fn sample(&self, o: usize, r: u32) -> usize {
        let r = r.min(u32::MAX - 1);
        self.thresholds[o].iter().filter(|&&t| t <= r).count()
    }

    /// The probabilities the thresholds of `o` sample with.
    pub fn probabilities(&self, o: usize) -> [f64; 9] {
        let t = &self.thresholds[o];
        let bound = |k: usize| match k {
            0 => 0.0,
            9 => DRAWS,
            _ => t[k - 1] as f64,
        };
        std::array::from_fn(|a| (bound(a + 1) - bound(a)) / DRAWS)
    }
}

/// The integer thresholds of `p`: threshold `k` is the running sum
/// `p[0] + ... + p[k]` times `2^32 - 1`, rounded to nearest, for the `k`
/// before the last action of positive probability, and `u32::MAX` from it
/// on. The action drawn with `r` in `0 ..= 2^32 - 2` is the number of
/// thresholds `<= r`; action `a` then has probability `(T[a] - T[a-1]) /
/// (2^32 - 1)`, within `2^-32` of `p[a]`, and exactly 0 when `p[a]` is
/// (a zero adds nothing to the running sum). An action of positive
/// probability under `2^-33` may round to zero.
pub fn thresholds(p: &[f64; 9]) -> [u32; 8] {
    let last = (0..9).rev().find(|&a| p[a] > 0.0).unwrap_or(0);
    let mut sum = 0.0;
    std::array::from_fn(|k| {
        sum += p[k];
        if k < last {
            // `as` saturates: a sum a little over 1 stays at the top.
            (sum * DRAWS).round() as u32
        } else {
            u32::MAX
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_probabilities_get_empty_intervals() {
        let mut p = [0.0; 9];
        p[2] = 0.25;
        p[5] = 0.75;
        let t = thresholds(&p);
        assert_eq!(t[..2], [0, 0]);
        assert_eq!(t[2], t[4]);
        assert!(t[5..].iter().all(|&t| t == u32::MAX));
        let tables = PolicyTables {
            greedy: vec![5],
            thresholds: vec![t],
        };
        let q = tables.probabilities(0);
        for a in 0..9 {
            assert!((q[a] - p[a]).abs() <= 1.0 / DRAWS, "{a}");
        }
        assert_eq!(tables.sample(0, 0), 2);
        assert_eq!(tables.sample(0, t[2] - 1), 2);
        assert_eq!(tables.sample(0, t[2]), 5);
        assert_eq!(tables.sample(0, u32::MAX), 5);
    }

    #[test]
    fn one_certain_action() {
        let mut p = [0.0; 9];
        p[8] = 1.0;
        assert_eq!(thresholds(&p), [0; 8]);
        p = [0.0; 9];
        p[0] = 1.0;
        assert_eq!(thresholds(&p), [u32::MAX; 8]);
    }
}
