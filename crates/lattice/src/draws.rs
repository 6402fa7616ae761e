//! The random draws of a turn, as `rand` makes them but cheaper: the same
//! numbers from the same stream (value-stability tests below pin them to
//! `rand`'s own), inlined, and a shuffle whose divisions by the slice's
//! positions are worked out once per length.
//!
//! - [`below`]: `rng.random_range(0..bound)` for a `u32` or `usize` bound.
//! - [`Shuffle`]: `slice.shuffle(rng)` for slices of one length.

use rand::Rng;

/// `rng.random_range(0..bound)` (`bound >= 1`): the top half of a random
/// `u32` times `bound`, and a second draw when the low half says the first
/// may be biased (`rand`'s Canon method, without the `unbiased` feature).
#[inline]
pub fn below<R: Rng + ?Sized>(rng: &mut R, bound: u32) -> u32 {
    debug_assert!(bound > 0);
    let wide = u64::from(rng.next_u32()) * u64::from(bound);
    let (mut result, lo) = ((wide >> 32) as u32, wide as u32);
    if lo > bound.wrapping_neg() {
        let hi = ((u64::from(rng.next_u32()) * u64::from(bound)) >> 32) as u32;
        result += lo.checked_add(hi).is_none() as u32;
    }
    result
}

/// `slice.shuffle(rng)` for slices of one length: `rand`'s forward
/// Fisher-Yates, which takes the indices of several positions from one
/// random number below the product of their ranges, then divides it by
/// each range in turn. Here where the chunks start is worked out once, and
/// each division is a multiplication by a reciprocal (exact for 32-bit
/// numbers: Lemire, Kaser and Kurz, "Faster remainder by direct
/// computation", 2019).
#[derive(Clone, Debug, Default)]
pub struct Shuffle {
    positions: Vec<Position>,
}

/// What position `i` of the shuffle does.
#[derive(Clone, Copy, Debug)]
struct Position {
    /// A new chunk: a random number below this (0: none).
    chunk_below: u32,
    /// The chunk's last position: its index is what is left of the chunk.
    last: bool,
    /// `i + 1`, the range of position `i`'s index, and `ceil(2^64 / (i + 1))`.
    range: u32,
    reciprocal: u64,
}

impl Shuffle {
    /// The shuffle of slices of `len` elements (fewer than `u32::MAX`).
    pub fn new(len: usize) -> Shuffle {
        assert!(
            len < u32::MAX as usize,
            "rand shuffles longer slices otherwise"
        );
        // `rand`'s `IncreasingUniform` from 0: one index per position, a
        // chunk's worth of indices from each draw.
        let mut left: u8 = 1;
        let positions = (0..len as u32)
            .map(|i| {
                let range = i + 1;
                let (chunk_below, next) = match left.checked_sub(1) {
                    Some(next) => (0, next),
                    None => {
                        let (bound, count) = chunk_bound(range);
                        (bound, count - 1)
                    }
                };
                left = next;
                Position {
                    chunk_below,
                    last: next == 0,
                    range,
                    reciprocal: (u64::MAX / u64::from(range)).wrapping_add(1),
                }
            })
            .collect();
        Shuffle { positions }
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Shuffles `slice` (of this shuffle's length) as `slice.shuffle(rng)` does.
    #[inline]
    pub fn shuffle<T, R: Rng + ?Sized>(&self, slice: &mut [T], rng: &mut R) {
        assert_eq!(
            slice.len(),
            self.positions.len(),
            "a shuffle of another length"
        );
        if slice.len() <= 1 {
            return;
        }
        let mut chunk = 0u32;
        for (i, p) in self.positions.iter().enumerate() {
            if p.chunk_below != 0 {
                chunk = below(rng, p.chunk_below);
            }
            let index = if p.last {
                chunk
            } else {
                let quotient = ((u128::from(p.reciprocal) * u128::from(chunk)) >> 64) as u32;
                let index = chunk - quotient * p.range;
                chunk = quotient;
                index
            };
            slice.swap(i, index as usize);
        }
    }
}

/// `(m (m + 1) ... (m + count - 1), count)`, the longest such product that
/// fits a `u32` (`rand`'s `calculate_bound_u32`).
fn chunk_bound(m: u32) -> (u32, u8) {
    let (mut product, mut next) = (m, m + 1);
    while let Some(p) = product.checked_mul(next) {
        product = p;
        next += 1;
    }
    (product, (next - m) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stream;
    use rand::seq::SliceRandom;
    use rand::RngExt;

    #[test]
    fn below_is_random_range() {
        let bounds = (1..=300u32).chain([9, 19, 1 << 20, 479_001_600, u32::MAX - 1, u32::MAX]);
        for (k, bound) in bounds.enumerate() {
            let (mut a, mut b) = (stream(k as u64, 0), stream(k as u64, 0));
            for _ in 0..2_000 {
                assert_eq!(
                    below(&mut a, bound),
                    b.random_range(0..bound),
                    "bound {bound}"
                );
                assert_eq!(
                    below(&mut a, bound) as usize,
                    b.random_range(0..bound as usize)
                );
            }
            assert_eq!(
                a.next_u64(),
                b.next_u64(),
                "bound {bound}: same numbers drawn"
            );
        }
    }

    #[test]
    fn shuffle_is_rands() {
        for len in (0..=64).chain([100, 255, 256, 1_000, 10_000]) {
            let shuffle = Shuffle::new(len);
            for seed in 0..20 {
                let (mut a, mut b) = (stream(seed, len as u64), stream(seed, len as u64));
                let (mut x, mut y): (Vec<usize>, Vec<usize>) =
                    ((0..len).collect(), (0..len).collect());
                for _ in 0..5 {
                    shuffle.shuffle(&mut x, &mut a);
                    y.shuffle(&mut b);
                    assert_eq!(x, y, "len {len} seed {seed}");
                }
                assert_eq!(a.next_u64(), b.next_u64(), "len {len}: same numbers drawn");
            }
        }
    }

    /// Fixed-seed outputs, so that a change of `rand` that moved them shows here.
    #[test]
    fn values_are_stable() {
        let mut rng = stream(42, 0);
        let draws: Vec<u32> = (0..8).map(|_| below(&mut rng, 9)).collect();
        let mut order: Vec<usize> = (0..10).collect();
        Shuffle::new(10).shuffle(&mut order, &mut rng);
        assert_eq!(draws, [6, 1, 7, 8, 8, 8, 7, 7]);
        assert_eq!(order, [8, 3, 1, 0, 9, 7, 2, 5, 6, 4]);
    }
}
