//! One Gauss–Seidel sweep of a goal batch over a range of positions of its order, in
//! scalar code: every lane of every state backed up with the kernel's closed form
//! (over-relaxed in the first phase: W′ = (1 − ω)·W + ω·backup), the stopping rule
//! tested when asked. It is the reference for the SIMD sweep (`sweep_simd.rs`), which
//! does the same operations in the same order two lanes at a time: the test
//! `the_scalar_sweep_is_bit_identical_to_the_simd_sweep` runs a planner with either
//! and compares every value's bits and every action set (the test knob `scalar_sweeps`
//! picks this sweep). Compiled for targets without SIMD, which run it, and for the
//! tests; other builds run the SIMD sweep only.
//!
//! Assumes a batch set up by [`GoalPlanner::prepare`]: successors as byte offsets
//! (position · `W_BYTES`) into `w`, a blocked direction pointing at the zero entry at
//! position m (the order's length), and W ≥ 0 unless over-relaxation ran away.

use super::order::W_BYTES;
use super::schedule::{RELAX_TIGHTER, TRAIL_SETTLED};
use super::{GoalPlanner, LANES};
use crate::plan::kernel::{fmax, Kernel};

impl GoalPlanner<'_> {
    /// [`GoalPlanner::sweep_range`] in scalar code.
    #[inline(always)]
    pub(super) fn sweep_range_scalar<const TEST: bool, const EDGE: bool, const RELAX: bool>(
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
        let (qo, dom) = (q * omega, d * omega);
        let m = self.order.len();
        let mut converged = true;
        let (cnext, cblocked, goal_lane) =
            (&self.cnext[..m], &self.cblocked[..m], &self.goal_lane[..m]);
        for s in start..end {
            let (nx, mask, goal) = (cnext[s], cblocked[s], goal_lane[s]);
            if goal == 0 && d >= 0.0 {
                // The common case. A blocked direction reads the zero entry at position
                // m: it adds +0.0 to the running sum (the same sum as skipping it) and 0
                // to the maximum of the open directions' W, which are ≥ 0 (the same
                // maximum as Kernel::backup_masked's −∞).
                let at = |k: usize| self.w[(nx[k] / W_BYTES) as usize];
                let (w0, w1, w2, w3) = (at(0), at(1), at(2), at(3));
                let old = self.w[s];
                let mut new = [0.0; LANES];
                if mask == 0 {
                    let (qj, dj) = if RELAX { (qo, dom) } else { (q, d) };
                    for l in 0..LANES {
                        let (a0, a1, a2, a3) = (w0[l], w1[l], w2[l], w3[l]);
                        let na =
                            qj * ((a0 + a1) + (a2 + a3)) + dj * vmax(vmax(a0, a1), vmax(a2, a3));
                        new[l] = if RELAX { old[l] * keep + na } else { na };
                    }
                } else {
                    let nb = mask.count_ones() as usize;
                    let (io, ib) = (kern.inv_open[nb], kern.inv_blocked[nb]);
                    for l in 0..LANES {
                        let (a0, a1, a2, a3) = (w0[l], w1[l], w2[l], w3[l]);
                        let sum = (((0.0 + a0) + a1) + a2) + a3;
                        let best = vmax(vmax(vmax(a0, a1), a2), a3);
                        let base = q * sum;
                        let blocked = base * ib;
                        let na = if nb < 4 {
                            vmax((base + d * best) * io, blocked)
                        } else {
                            blocked
                        };
                        new[l] = if RELAX {
                            old[l] * keep + na * omega
                        } else {
                            na
                        };
                    }
                }
                // With TEST, the moved lanes (the stopping rule on W: |W′ − W| >
                // tol·|W′|) as bits 0..LANES and, while looking for the edge, the
                // unsettled ones above them.
                let mut moved = 0u32;
                if TEST {
                    for l in 0..LANES {
                        let (diff, lim) = ((new[l] - old[l]).abs(), tol * new[l].abs());
                        moved |= ((diff > lim) as u32) << l;
                        if EDGE {
                            moved |= ((diff > lim * TRAIL_SETTLED) as u32) << (l + LANES);
                        }
                    }
                    converged &= moved & ((1 << LANES) - 1) == 0;
                }
                self.w[s] = new;
                if EDGE && moved >> LANES != 0 {
                    return (converged, s);
                }
                continue;
            }
            let (ok, stop) = update_plain::<TEST, EDGE>(&mut self.w, kern, tol, s, nx, mask, goal);
            converged &= ok;
            if stop {
                return (converged, s);
            }
        }
        (converged, m)
    }
}

/// One state's plain update, lane by lane, for the states that both sweeps leave to
/// scalar code: those holding a goal of the batch (that lane's W stays c and is not
/// tested; its other lanes are updated plainly, in the over-relaxed phase too) and,
/// when p < 1/4, every state. Returns (whether no tested lane moved by more than
/// `tol`, whether with `EDGE` a lane has not settled).
#[inline(always)]
pub(super) fn update_plain<const TEST: bool, const EDGE: bool>(
    w: &mut [[f64; LANES]],
    kern: &Kernel,
    tol: f64,
    s: usize,
    nx: [u32; 4],
    mask: u8,
    goal: u8,
) -> (bool, bool) {
    let (q, d) = (kern.q, kern.d);
    let at = |k: usize| w[(nx[k] / W_BYTES) as usize];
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
    let w = &mut w[s];
    // Lanes whose W moved by more than the tolerance, as a mask (a vector compare, no
    // branch per lane). A lane's own goal is terminal: its W stays c and is not tested
    // (testing it would never pass).
    let (mut moved, mut unsettled_here) = (0u8, 0u8);
    for l in 0..LANES {
        let (diff, lim) = ((new[l] - w[l]).abs(), tol * new[l].abs());
        moved |= ((diff > lim) as u8) << l;
        unsettled_here |= ((diff > lim * TRAIL_SETTLED) as u8) << l;
    }
    let ok = !TEST || moved & !goal == 0;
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
    (ok, unsettled_here)
}

/// The max of the SIMD sweep's `V2::max`, in scalar code: on x86-64 `maxpd`'s
/// `a > b ? a : b`, in wasm `f64x2.pmax`'s `a < b ? b : a` (they differ only on NaN and
/// signed zeros, which a runaway over-relaxation can produce before its guard resets the
/// batch), so the two sweeps agree bit for bit in those cases too.
#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn vmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// See the x86-64 [`vmax`].
#[cfg(target_arch = "wasm32")]
#[inline(always)]
fn vmax(a: f64, b: f64) -> f64 {
    if a < b {
        b
    } else {
        a
    }
}
