//! The goal batch's sweep in explicit two-lane SIMD ([`V2`]: SSE2 on x86-64, SIMD128 in
//! wasm): the scalar sweep's operations (`sweep.rs`), in the same order on the same
//! operands, two lanes of the batch per instruction, so the same bits (test
//! `the_scalar_sweep_is_bit_identical_to_the_simd_sweep`, natively and under Node).
//! Only compiled where `V2` exists; states holding a goal of the batch, and every state
//! when p < 1/4, take the scalar update.
//!
//! Assumes what the scalar sweep does: W ≥ 0 when a sweep starts unless over-relaxation
//! ran away, successors as byte offsets of positions ≤ m into `w`, and a zero entry at
//! position m that blocked directions read.

use super::order::W_BYTES;
use super::schedule::{RELAX_TIGHTER, TRAIL_SETTLED};
use super::{GoalPlanner, LANES};
use crate::plan::kernel::fmax;
use crate::simd::V2;

impl GoalPlanner<'_> {
    /// [`GoalPlanner::sweep_range`] in two-lane SIMD: the states with no goal of the
    /// batch when p ≥ 1/4 (all but a few), two lanes per operation; the others by the
    /// scalar sweep's `update_plain`, written out here (as a call it changes LLVM's
    /// code for the whole loop, for more instructions per state).
    #[inline(always)]
    pub(super) fn sweep_range_simd<const TEST: bool, const EDGE: bool, const RELAX: bool>(
        &mut self,
        start: usize,
        end: usize,
    ) -> (bool, usize) {
        // γ q and γ (p − q): backups give W.
        let kern = &self.sweep_kernel;
        let (q, d) = (kern.q, kern.d);
        // The over-relaxed phase stops at a tighter tolerance than the plain rule, so the
        // plain sweep that verifies it starts from values at least as converged as plain
        // sweeps' own (see RELAX_TIGHTER).
        let tol = self.params.tolerance * if RELAX { RELAX_TIGHTER } else { 1.0 };
        // Over-relaxed: W′ = (1 − ω)·W + ω·backup (ω folded into q and p − q for open
        // states).
        let omega = if RELAX { self.omega } else { 1.0 };
        let keep = 1.0 - omega;
        let m = self.order.len();
        let mut converged = true;
        let (cnext, cblocked, goal_lane) =
            (&self.cnext[..m], &self.cblocked[..m], &self.goal_lane[..m]);
        for s in start..end {
            let (nx, mask, goal) = (cnext[s], cblocked[s], goal_lane[s]);
            if goal == 0 && d >= 0.0 {
                // The common case in explicit two-lane SIMD: the operations of the
                // scalar sweep, in its order (see `sweep`), so the same bits. A
                // blocked direction reads the zero entry at position m: it adds +0.0
                // to the running sum (the same sum as skipping it) and 0 to the
                // maximum of the open directions' W, which are ≥ 0 (the same maximum
                // as Kernel::backup_masked's −∞).
                debug_assert!(nx.iter().all(|&t| ((t / W_BYTES) as usize) <= m));
                // SAFETY: the offsets in cnext are of positions ≤ m < the arrays'
                // lengths (w has S + 1 entries); each entry is LANES contiguous f64,
                // read in pairs.
                unsafe {
                    let wp = self.w.as_mut_ptr() as *mut f64;
                    let wb = wp as *const u8;
                    let (qv, dv, tv) = (V2::splat(q), V2::splat(d), V2::splat(tol));
                    let (ov, kv) = (V2::splat(omega), V2::splat(keep));
                    let (qov, dov) = (V2::splat(q * omega), V2::splat(d * omega));
                    let fv = V2::splat(TRAIL_SETTLED);
                    let wsp = wp.add(s * LANES);
                    // The neighbours' W for lanes j, j + 1.
                    let pair = |j: usize| {
                        let ld = |t: u32| V2::load((wb.add(t as usize) as *const f64).add(j));
                        (ld(nx[0]), ld(nx[1]), ld(nx[2]), ld(nx[3]))
                    };
                    // Stores W (= γ·V: the kernel is scaled) for lanes j, j + 1; with
                    // TEST, the moved bits (the stopping rule on W: |W′ − W| > tol·|W′|)
                    // and, while looking for the edge, the unsettled bits above them.
                    // With RELAX, `nw` is ω·backup for open states (`relaxed`) or
                    // the backup itself: the old W's share is added here.
                    let store = |j: usize, nw: V2, relaxed: bool| {
                        let old = if TEST || RELAX {
                            V2::load(wsp.add(j))
                        } else {
                            V2::splat(0.0)
                        };
                        let nw = if RELAX {
                            let nw = if relaxed { nw } else { nw.mul(ov) };
                            old.mul(kv).add(nw)
                        } else {
                            nw
                        };
                        let moved = if TEST {
                            let wa = old;
                            let (diff, lim) = (nw.sub(wa).abs(), tv.mul(nw.abs()));
                            let stop = diff.gt_mask(lim) << j;
                            if EDGE {
                                stop | diff.gt_mask(lim.mul(fv)) << (j + LANES)
                            } else {
                                stop
                            }
                        } else {
                            0
                        };
                        nw.store(wsp.add(j));
                        moved
                    };
                    let mut moved = 0;
                    if mask == 0 {
                        for j in (0..LANES).step_by(2) {
                            let (a0, a1, a2, a3) = pair(j);
                            let (qj, dj) = if RELAX { (qov, dov) } else { (qv, dv) };
                            let na = qj
                                .mul(a0.add(a1).add(a2.add(a3)))
                                .add(dj.mul(a0.max(a1).max(a2.max(a3))));
                            moved |= store(j, na, true);
                        }
                    } else {
                        // A blocked direction reads the zero entry past the order's.
                        let zero = V2::splat(0.0);
                        let nb = mask.count_ones() as usize;
                        let (io, ib) = (
                            V2::splat(kern.inv_open[nb]),
                            V2::splat(kern.inv_blocked[nb]),
                        );
                        for j in (0..LANES).step_by(2) {
                            let (a0, a1, a2, a3) = pair(j);
                            let sum = zero.add(a0).add(a1).add(a2).add(a3);
                            let best = a0.max(a1).max(a2).max(a3);
                            let base = qv.mul(sum);
                            let blocked = base.mul(ib);
                            let na = if nb < 4 {
                                base.add(dv.mul(best)).mul(io).max(blocked)
                            } else {
                                blocked
                            };
                            moved |= store(j, na, false);
                        }
                    }
                    if TEST {
                        converged &= moved & ((1 << LANES) - 1) == 0;
                    }
                    if EDGE && moved >> LANES != 0 {
                        return (converged, s);
                    }
                }
                continue;
            }
            let at = |k: usize| self.w[(nx[k] / W_BYTES) as usize];
            let (w0, w1, w2, w3) = (at(0), at(1), at(2), at(3));
            let mut new = [0.0; LANES];
            if mask == 0 && d >= 0.0 {
                for l in 0..LANES {
                    let sum = (w0[l] + w1[l]) + (w2[l] + w3[l]);
                    let best = fmax(fmax(w0[l], w1[l]), fmax(w2[l], w3[l]));
                    new[l] = q * sum + d * best;
                }
            } else {
                for l in 0..LANES {
                    new[l] = kern.backup_masked(mask, [w0[l], w1[l], w2[l], w3[l]], 0.0);
                }
            }
            let w = &mut self.w[s];
            // Lanes whose W moved by more than the tolerance, as a mask (a vector
            // compare, no branch per lane). A lane's own goal is terminal: its W
            // stays c and is not tested (testing it would never pass).
            let (mut moved, mut unsettled_here) = (0u8, 0u8);
            for l in 0..LANES {
                let (diff, lim) = ((new[l] - w[l]).abs(), tol * new[l].abs());
                moved |= ((diff > lim) as u8) << l;
                unsettled_here |= ((diff > lim * TRAIL_SETTLED) as u8) << l;
            }
            if TEST {
                converged &= moved & !goal == 0;
            }
            let unsettled_here = EDGE && unsettled_here & !goal != 0;
            if goal == 0 {
                *w = new;
            } else {
                for l in 0..LANES {
                    if goal & (1 << l) == 0 {
                        w[l] = new[l];
                    }
                }
            }
            if unsettled_here {
                return (converged, s);
            }
        }
        (converged, m)
    }
}
