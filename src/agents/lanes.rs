//! Row kernels of the learning loop: the maximum of a Q row, its tied maxima, and the
//! branch-free intra-option update of a whole row. Rows have a stride W that is a
//! multiple of 4 (see [`super::tables`]).
//!
//! Two implementations with the same results bit for bit: scalar code, which LLVM turns
//! into `maxsd`/`maxpd` and blends natively; and wasm SIMD (`simd128`, when the build
//! enables it), because V8 compiles a scalar wasm f64 `select` to a branch, and the
//! selects here (which option is largest, which agrees with the action) are as good as
//! random. Every lane operation is the IEEE operation of the scalar code (add, sub,
//! mul; `pmax` is the comparison `a < b ? b : a`; `bitselect` a select), so the two
//! agree exactly.
//!
//! Q holds no NaN (finite updates of finite values; the −∞ entries are never updated),
//! so a comparison is a max, and a maximum is one of the row's values. Which of two
//! equal values it is can differ only in the sign of a zero, which no use of the
//! maximum can see: it is compared (ties, interruption) or added to a target whose
//! update q + α (t − q) gives the same bits for t = ±0.

pub(super) use imp::{intra_row, row_max, tie_mask};

#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
mod imp {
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
    /// # Safety
    /// Rows `rs..rs+w` and `r2..r2+w` lie in `q`, `act_row` and `stay_row` (the act
    /// row of s and the stay row of s′) have `w` entries, `w` is a multiple of 4.
    /// `r2` may equal `rs`: each lane reads its own old value before writing it.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn intra_row(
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
    ) {
        for o in 0..w {
            let stay = *stay_row.get_unchecked(o) != 0;
            let u = if stay { *q.get_unchecked(r2 + o) } else { v2 };
            let agrees = *act_row.get_unchecked(o) == a as u64;
            let qi = q.get_unchecked_mut(rs + o);
            let new = *qi + alpha * (r + gamma * u - *qi);
            *qi = if agrees { new } else { *qi };
        }
    }
}

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod imp {
    use core::arch::wasm32::*;

    #[inline(always)]
    unsafe fn ld(p: *const f64, j: usize) -> v128 {
        v128_load(p.add(2 * j) as *const v128)
    }

    /// The maximum of one Q row: two running lane-wise maxima, then across. −∞ when
    /// nothing in the row is available.
    #[inline(always)]
    pub fn row_max(row: &[f64]) -> f64 {
        debug_assert!(row.len() % 4 == 0 && !row.is_empty());
        let p = row.as_ptr();
        // SAFETY: `row` has a multiple of 4 (≥ 4) entries: vectors 0..len/2 are in it.
        unsafe {
            let (mut a, mut b) = (ld(p, 0), ld(p, 1));
            for j in (2..row.len() / 2).step_by(2) {
                a = f64x2_pmax(a, ld(p, j));
                b = f64x2_pmax(b, ld(p, j + 1));
            }
            let m = f64x2_pmax(a, b);
            f64x2_extract_lane::<0>(f64x2_pmax(m, i64x2_shuffle::<1, 0>(m, m)))
        }
    }

    /// The options of a row whose value equals `m`, as a bit mask.
    #[inline(always)]
    pub fn tie_mask(row: &[f64], m: f64) -> u64 {
        debug_assert!(row.len() % 2 == 0);
        let p = row.as_ptr();
        let ms = f64x2_splat(m);
        let mut mask = 0u64;
        for j in 0..row.len() / 2 {
            // SAFETY: vector j is entries 2j, 2j+1 < len.
            let e = f64x2_eq(unsafe { ld(p, j) }, ms);
            mask |= (i64x2_bitmask(e) as u64) << (2 * j);
        }
        mask
    }

    /// The intra-option updates of the step (s, a, s′) as one pass over the row of s:
    /// see the scalar version.
    ///
    /// # Safety
    /// As for the scalar version.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn intra_row(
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
    ) {
        let qp = q.as_mut_ptr();
        let (ap, sp) = (act_row.as_ptr(), stay_row.as_ptr());
        let (v2, r, alpha, gamma) = (
            f64x2_splat(v2),
            f64x2_splat(r),
            f64x2_splat(alpha),
            f64x2_splat(gamma),
        );
        let a = i64x2_splat(a as i64);
        for j in 0..w / 2 {
            let qs = qp.add(rs + 2 * j) as *mut v128;
            let old = v128_load(qs);
            let u = v128_bitselect(
                ld(qp.add(r2), j),
                v2,
                v128_load(sp.add(2 * j) as *const v128),
            );
            let new = f64x2_add(
                old,
                f64x2_mul(alpha, f64x2_sub(f64x2_add(r, f64x2_mul(gamma, u)), old)),
            );
            let agrees = i64x2_eq(v128_load(ap.add(2 * j) as *const v128), a);
            v128_store(qs, v128_bitselect(new, old, agrees));
        }
    }
}
