//! The random draws of a turn, as `rand` makes them but cheaper: the same
//! numbers from the same stream (value-stability tests below pin them to
//! `rand`'s own), inlined, and a shuffle whose divisions by the slice's
//! positions are worked out once per length.
//!
//! - [`below`]: `rng.random_range(0..bound)` for a `u32` or `usize` bound.
//! - [`Shuffle`]: `slice.shuffle(rng)` of `0..len` for one length.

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

/// `(0..len).collect::<Vec<_>>().shuffle(rng)` for one length, into a
/// slice: `rand`'s forward Fisher-Yates, which takes the indices of several
/// positions from one random number below the product of their ranges,
/// then divides it by each range in turn. Here where the chunks start is
/// worked out once, and the divisions in turn are not a chain: what is
/// left of the number after position `i` is the number divided by the
/// product of the ranges up to `i` (floors of floors are floors), one
/// multiplication by that product's reciprocal (exact for 32-bit numbers:
/// Lemire, Kaser and Kurz, "Faster remainder by direct computation",
/// 2019). Every position's index is written into the slice first, then the
/// swaps are done inside out: position `i` holds its own index when its
/// swap comes, so the swap is two stores and the slice needs no filling.
#[derive(Clone, Debug, Default)]
pub struct Shuffle {
    len: usize,
    /// The chunks, in order; position 0 draws nothing and is in none.
    chunks: Vec<Chunk>,
    /// Per position `i`: `ceil(2^64 / P)`, where `P` is the product of the
    /// ranges of its chunk's positions up to `i` (`i + 1` is the range of `i`).
    reciprocals: Vec<u64>,
}

/// Positions `start..end` take their indices from one random number below
/// `below`, the product of their ranges; the last of them takes what is
/// left of it, unless the slice ends before the chunk would (`cut`).
#[derive(Clone, Copy, Debug)]
struct Chunk {
    below: u32,
    start: usize,
    end: usize,
    cut: bool,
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
        let mut chunks = Vec::new();
        let mut start = 1;
        while start < len {
            let (below, count) = chunk_bound(start as u32 + 1);
            let end = (start + count as usize).min(len);
            let cut = end < start + count as usize;
            chunks.push(Chunk {
                below,
                start,
                end,
                cut,
            });
            start = end;
        }
        let mut reciprocals = vec![0; len];
        for chunk in &chunks {
            let mut product = 1u64;
            for (i, r) in reciprocals[chunk.start..chunk.end].iter_mut().enumerate() {
                product *= (chunk.start + i + 1) as u64;
                *r = (u64::MAX / product).wrapping_add(1);
            }
        }
        Shuffle {
            len,
            chunks,
            reciprocals,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Fills `order` (of this shuffle's length) with `0..len` as
    /// `slice.shuffle(rng)` leaves it.
    #[inline]
    pub fn permutation<R: Rng + ?Sized>(&self, order: &mut [usize], rng: &mut R) {
        assert_eq!(order.len(), self.len, "a shuffle of another length");
        if let Some(first) = order.first_mut() {
            *first = 0;
        }
        // No chunks then, so not needed; but without it the 3D turn loop
        // the shuffle is inlined into ran 2% more instructions (callgrind).
        if self.len <= 1 {
            return;
        }
        // Every position's index first, where its swap will go, then the
        // swaps in one pass: their reads and writes have their addresses
        // from the start (done chunk by chunk, a swap waited on its
        // chunk's divisions, and the next chunk's on its swaps).
        for chunk in &self.chunks {
            let drawn = below(rng, chunk.below);
            let mut left = drawn;
            let divided = if chunk.cut { chunk.end } else { chunk.end - 1 };
            for (i, &reciprocal) in
                (chunk.start..divided).zip(&self.reciprocals[chunk.start..divided])
            {
                let quotient = ((u128::from(reciprocal) * u128::from(drawn)) >> 64) as u32;
                order[i] = (left - quotient * (i as u32 + 1)) as usize;
                left = quotient;
            }
            if !chunk.cut {
                order[divided] = left as usize;
            }
        }
        for i in 1..self.len {
            // Position `i`'s swap with its index `j <= i`.
            let j = order[i];
            order[i] = order[j];
            order[j] = i;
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
                // Whatever the slice held before.
                let mut x: Vec<usize> = vec![usize::MAX; len];
                for _ in 0..5 {
                    shuffle.permutation(&mut x, &mut a);
                    let mut y: Vec<usize> = (0..len).collect();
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
        let mut order = vec![0; 10];
        Shuffle::new(10).permutation(&mut order, &mut rng);
        assert_eq!(draws, [6, 1, 7, 8, 8, 8, 7, 7]);
        assert_eq!(order, [8, 3, 1, 0, 9, 7, 2, 5, 6, 4]);
    }
}
