//! The one seedable PRNG every random draw flows from.
//!
//! Xoshiro256++ (Blackman & Vigna 2019, from `rand_xoshiro`), seeded through SplitMix64.
//! It uses only 64-bit integer operations, so it is fast in wasm (no 128-bit multiply) and
//! gives the same stream on every platform. The helpers below turn its output into
//! indices and unit floats by hand, with fixed-width integers, so results never depend
//! on `usize` width or on the sampling algorithm of a `rand` release.
//!
//! Independent streams come from [`derive_seed`]: a stage's stream depends only on the
//! request seed and the stage's own labels (e.g. option set and repetition), never on how
//! work is split across threads or Web Workers.

use rand::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The largest seed a request may carry: 2^53 − 1, so a seed survives a round trip
/// through a JavaScript number (and a URL) exactly.
pub const MAX_SEED: u64 = (1 << 53) - 1;

/// SplitMix64's finaliser: a bijective mix of 64 bits.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A seed for an independent stream labelled by `labels`, derived from `seed`.
///
/// Different label lists give unrelated streams; the same list always gives the same one.
pub fn derive_seed(seed: u64, labels: &[u64]) -> u64 {
    let mut h = mix64(seed ^ 0x6a09_e667_f3bc_c908);
    for &l in labels {
        h = mix64(
            h.wrapping_add(0x9e37_79b9_7f4a_7c15) ^ mix64(l.wrapping_add(0x3c6e_f372_fe94_f82b)),
        );
    }
    h
}

/// Stream labels, one per stage that draws random numbers.
pub mod stream {
    pub const DEMOS: u64 = 1;
    pub const SEGMENT: u64 = 2;
    pub const SELECT: u64 = 3;
    pub const RANDOM_SUBGOALS: u64 = 4;
    pub const AGENT: u64 = 5;
    pub const REPETITION: u64 = 6;
    pub const MAZE: u64 = 7;
    /// The random walks whose failures are diverse density's negative bags.
    pub const DIVERSE_DENSITY: u64 = 8;
    /// The simulated decision walks that measure an option set (src/quality).
    pub const QUALITY: u64 = 9;
    /// The bootstrap resamples and random sign flips of an experiment's intervals and
    /// paired tests (src/experiment/intervals.rs).
    pub const INTERVALS: u64 = 10;
    /// The test destinations a held-out experiment draws (`test_goals: {"draw": k}`,
    /// src/experiment/transfer.rs).
    pub const TEST_GOALS: u64 = 11;
    /// DDO's initial model (src/discover/ddo.rs).
    pub const DDO: u64 = 12;
}

/// The project's PRNG.
#[derive(Clone, Debug)]
pub struct Rng(Xoshiro256PlusPlus);

impl Rng {
    /// A generator seeded with `seed` (expanded to 256 bits by SplitMix64).
    pub fn new(seed: u64) -> Self {
        Rng(Xoshiro256PlusPlus::seed_from_u64(seed))
    }

    /// A generator for the stream `labels` of `seed` (see [`derive_seed`]).
    pub fn stream(seed: u64, labels: &[u64]) -> Self {
        Rng::new(derive_seed(seed, labels))
    }

    /// 64 random bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// A uniform float in [0, 1) with 53 random bits.
    #[inline(always)]
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform integer in `0..n` (`n > 0`), unbiased (Lemire's multiply-and-reject).
    #[inline]
    pub fn below(&mut self, n: u32) -> u32 {
        debug_assert!(n > 0);
        let n64 = n as u64;
        loop {
            let m = (self.next_u64() >> 32) * n64;
            let low = m as u32;
            if low >= n || low >= (n.wrapping_neg() % n) {
                return (m >> 32) as u32;
            }
        }
    }

    /// A uniformly chosen element of a non-empty slice.
    pub fn choose<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len() as u32) as usize]
    }

    /// `k` distinct elements of `pool` drawn uniformly, in draw order (a partial
    /// Fisher–Yates shuffle: one draw per element taken); all of them if `k` ≥ the
    /// pool's size.
    pub fn sample<T>(&mut self, mut pool: Vec<T>, k: usize) -> Vec<T> {
        let k = k.min(pool.len());
        for i in 0..k {
            let j = i + self.below((pool.len() - i) as u32) as usize;
            pool.swap(i, j);
        }
        pool.truncate(k);
        pool
    }

    /// Shuffles a slice in place (Fisher–Yates).
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.below(i as u32 + 1) as usize;
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_gives_same_stream() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn stream_matches_the_published_xoshiro_reference() {
        // Reference vector from rand_xoshiro's own tests (state 1,2,3,4).
        let mut r = Xoshiro256PlusPlus::from_seed([
            1, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 4, 0, 0, 0, 0,
            0, 0, 0,
        ]);
        assert_eq!(r.next_u64(), 41943041);
        assert_eq!(r.next_u64(), 58720359);
    }

    #[test]
    fn below_is_uniform_over_a_small_range() {
        let mut r = Rng::new(1);
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            counts[r.below(3) as usize] += 1;
        }
        for c in counts {
            assert!((9_500..10_500).contains(&c), "{counts:?}");
        }
    }

    #[test]
    fn unit_is_in_the_half_open_interval() {
        let mut r = Rng::new(3);
        for _ in 0..10_000 {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
        }
    }

    #[test]
    fn derived_streams_differ_by_label() {
        assert_ne!(derive_seed(1, &[1, 2]), derive_seed(1, &[2, 1]));
        assert_ne!(derive_seed(1, &[1]), derive_seed(2, &[1]));
        assert_eq!(derive_seed(9, &[4, 5]), derive_seed(9, &[4, 5]));
    }

    #[test]
    fn shuffle_is_a_permutation() {
        let mut r = Rng::new(5);
        let mut v: Vec<u32> = (0..50).collect();
        r.shuffle(&mut v);
        let mut s = v.clone();
        s.sort();
        assert_eq!(s, (0..50).collect::<Vec<_>>());
        assert_ne!(v, s);
    }
}
