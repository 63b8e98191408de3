//! The row kernels in plain scalar code: the fallback for targets without 128-bit
//! lanes, and the reference the lane kernels (`v2.rs`, `avx512.rs`) are
//! tested against. Also the kernels of rows of 8 on bit masks (`intra_row8_masks`,
//! `update_lane8`): the reference of `avx512.rs`'s, and what builds without AVX-512
//! compile in their place, where the loops never call them
//! ([`ROWS8`](super::ROWS8) is false).
//!
//! Assumes rows of a multiple of 4 entries, Q without NaN (see [`super`]).

/// The maximum of one Q row: four running maxima, then a tree. Branch-free; −∞ when
/// nothing in the row is available.
#[inline(always)]
pub fn row_max(row: &[f64]) -> f64 {
    #[inline(always)]
    fn mx(a: f64, b: f64) -> f64 {
        if a > b {
            a
        } else {
            b
        }
    }
    let mut acc = [row[0], row[1], row[2], row[3]];
    for c in row[4..].chunks_exact(4) {
        for j in 0..4 {
            acc[j] = mx(acc[j], c[j]);
        }
    }
    mx(mx(acc[0], acc[1]), mx(acc[2], acc[3]))
}

/// The options of a row whose value equals `m`, as a bit mask.
#[inline(always)]
pub fn tie_mask(row: &[f64], m: f64) -> u64 {
    let mut mask = 0u64;
    for (o, &v) in row.iter().enumerate() {
        mask |= ((v == m) as u64) << o;
    }
    mask
}

/// The intra-option updates of the step (s, a, s′) as one pass over the row of s:
/// Q(s,o) ← Q(s,o) + α [r + γ U(s′,o) − Q(s,o)] where option o takes a in s, the old
/// value kept elsewhere; U(s′,o) = Q(s′,o) where o stays in s′, else `v2`.
///
/// `PRIM`: options 0..4 are the primitives (option a takes a everywhere and never
/// continues), so those lanes are done without reading `act_row` or `stay_row`.
///
/// # Safety
/// Rows `rs..rs+w` and `r2..r2+w` lie in `q`, `act_row` and `stay_row` (the act
/// row of s and the stay row of s′) have `w` entries, `w` is a multiple of 4.
/// `r2` may equal `rs`: each lane reads its own old value before writing it.
/// Returns the new row's maximum ([`row_max`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub unsafe fn intra_row<const PRIM: bool>(
    q: &mut [f64],
    rs: usize,
    r2: usize,
    w: usize,
    act_row: &[u64],
    stay_row: &[u64],
    a: usize,
    v2: f64,
    r: f64,
    alpha: f64,
    gamma: f64,
) -> f64 {
    if PRIM {
        debug_assert!(act_row[..4]
            .iter()
            .enumerate()
            .all(|(o, &x)| x == super::wide_action(o as u8)));
        debug_assert!(stay_row[..4].iter().all(|&x| x == 0));
    }
    for o in 0..w {
        let stay = *stay_row.get_unchecked(o) != 0;
        let u = if stay { *q.get_unchecked(r2 + o) } else { v2 };
        let agrees = *act_row.get_unchecked(o) == super::wide_action(a as u8);
        let qi = q.get_unchecked_mut(rs + o);
        let new = *qi + alpha * (r + gamma * u - *qi);
        *qi = if agrees { new } else { *qi };
    }
    row_max(q.get_unchecked(rs..rs + w))
}

/// The update of the set A alone (a row of the four primitives): Q(s,a) moves
/// toward `target` = r + γ max Q(s′,·), the other three lanes stay; returns the
/// row's new maximum and tied maxima, as [`row_max`] and [`tie_mask`] would.
///
/// # Safety
/// `rs..rs+4` lies in `q`, `a` < 4.
#[inline(always)]
pub unsafe fn prim_update(
    q: &mut [f64],
    rs: usize,
    a: usize,
    target: f64,
    alpha: f64,
) -> (f64, u64) {
    let qi = q.get_unchecked_mut(rs + a);
    *qi += alpha * (target - *qi);
    let row = q.get_unchecked(rs..rs + 4);
    let m = row_max(row);
    (m, tie_mask(row, m))
}

/// The intra-option pass over a row of 8 on bit masks (see [`intra_row`]): bit o of
/// `agrees` where option o takes the step's move in s, of `stays` where o continues
/// in s′ (`Tables::agree8`, `Tables::stay8`). Returns the new row's maximum and tied
/// maxima, as [`row_max`] and [`tie_mask`] would.
///
/// # Safety
/// Rows `rs..rs+8` and `r2..r2+8` lie in `q`. `r2` may equal `rs`: each lane reads
/// its own old value before writing it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub unsafe fn intra_row8_masks(
    q: &mut [f64],
    rs: usize,
    r2: usize,
    agrees: u8,
    stays: u8,
    v2: f64,
    r: f64,
    alpha: f64,
    gamma: f64,
) -> (f64, u64) {
    debug_assert!(rs + 8 <= q.len() && r2 + 8 <= q.len());
    for o in 0..8 {
        let u = if stays >> o & 1 != 0 {
            *q.get_unchecked(r2 + o)
        } else {
            v2
        };
        let qi = q.get_unchecked_mut(rs + o);
        let new = *qi + alpha * (r + gamma * u - *qi);
        *qi = if agrees >> o & 1 != 0 { new } else { *qi };
    }
    let row = q.get_unchecked(rs..rs + 8);
    let m = row_max(row);
    (m, tie_mask(row, m))
}

/// The SMDP update Q(s,o) ← Q(s,o) + α (target − Q(s,o)) in the row of 8 at `rs`;
/// returns the row's new maximum and tied maxima, as [`row_max`] and [`tie_mask`]
/// would.
///
/// # Safety
/// `rs..rs+8` lies in `q`, `o` < 8.
#[inline(always)]
pub unsafe fn update_lane8(
    q: &mut [f64],
    rs: usize,
    o: usize,
    target: f64,
    alpha: f64,
) -> (f64, u64) {
    debug_assert!(rs + 8 <= q.len() && o < 8);
    let qi = q.get_unchecked_mut(rs + o);
    *qi += alpha * (target - *qi);
    let row = q.get_unchecked(rs..rs + 8);
    let m = row_max(row);
    (m, tie_mask(row, m))
}
