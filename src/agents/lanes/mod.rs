//! Row kernels of the learning loop: the maximum of a Q row, its tied maxima, and the
//! branch-free intra-option update of a whole row. Rows have a stride W that is a
//! multiple of 4 (see [`super::tables`]).
//!
//! - `v2.rs`: the kernels written once over a pair of f64 lanes
//!   ([`V2`](crate::simd::V2)), implemented with wasm SIMD (`simd128`, which the wasm
//!   build enables) and with SSE2 (every x86-64);
//! - `scalar.rs`: the same in plain scalar code, the fallback for other targets and the
//!   reference the others are tested against (`tests.rs`);
//! - `avx512.rs`: where the build has AVX-512 (a build for such a CPU: see
//!   `.cargo/config.toml`), rows of 8 as one 512-bit vector, and the set A's update in
//!   a 256-bit one.
//!
//! Rows of 8 have two kernels of their own, on the bit masks of `Tables::agree8` and
//! `Tables::stay8`, which return the new row's tied maxima beside its maximum:
//! [`intra_row8_masks`] and [`update_lane8`]. They are `avx512.rs`'s where the build
//! has AVX-512 and `scalar.rs`'s elsewhere; the loops call them where [`ROWS8`] holds,
//! so the scalar ones only run in the tests.
//!
//! Lanes matter most in wasm: V8 compiles a scalar wasm f64 `select` to a branch, and
//! the selects here (which option is largest, which agrees with the action) are as good
//! as random. Every lane operation is the IEEE
//! operation of the scalar code (add, sub, mul; the max a comparison; a bit select), so
//! all implementations agree exactly.
//!
//! Q holds no NaN (finite updates of finite values; the −∞ entries are never updated),
//! so a comparison is a max, and a maximum is one of the row's values. Which of two
//! equal values it is can differ only in the sign of a zero, which no use of the
//! maximum can see: it is compared (ties, interruption) or added to a target whose
//! update q + α (t − q) gives the same bits for t = ±0.

pub(super) use imp::{intra_row, prim_update, row_max, tie_mask};
pub(super) use rows8::{intra_row8_masks, update_lane8};

/// Whether the loops use [`intra_row8_masks`] and [`update_lane8`] on rows of 8: where
/// the build has AVX-512, whose versions give a row's tied maxima in the register
/// beside its maximum. Elsewhere rows of 8 take the general kernels ([`intra_row`],
/// [`row_max`]), and the loops never call these two.
pub(super) const ROWS8: bool = cfg!(all(target_arch = "x86_64", target_feature = "avx512f"));

#[cfg(not(any(
    all(target_arch = "wasm32", target_feature = "simd128"),
    all(target_arch = "x86_64", target_feature = "sse2")
)))]
use scalar as imp;
#[cfg(any(
    all(target_arch = "wasm32", target_feature = "simd128"),
    all(target_arch = "x86_64", target_feature = "sse2")
))]
use v2 as imp;

#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
use avx512 as rows8;
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
use scalar as rows8;

/// An action widened for a 64-bit lane compare: replicated into both 32-bit halves, so
/// SSE2's 32-bit equality gives whole-lane masks. `act_wide` holds these.
pub(crate) fn wide_action(a: u8) -> u64 {
    a as u64 * 0x1_0000_0001
}

#[cfg_attr(
    any(
        all(target_arch = "wasm32", target_feature = "simd128"),
        all(target_arch = "x86_64", target_feature = "sse2")
    ),
    allow(dead_code)
)]
mod scalar;

#[cfg(any(
    all(target_arch = "wasm32", target_feature = "simd128"),
    all(target_arch = "x86_64", target_feature = "sse2")
))]
mod v2;

#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
mod avx512;

#[cfg(test)]
mod tests;
