//! The over-relaxation factor ω of a goal planner's sweeps, measured once per world on
//! a reference batch solved with plain sweeps (see [`GoalPlanner::relaxation`]).
//!
//! Assumes the sweeps' values are those of a goal MDP (W in [0, c], W = γ·V), and p ≥ 1/4
//! (for p < 1/4 the planner sweeps plainly).

use super::order::W_BYTES;
use super::{GoalPlanner, LANES};
use crate::mdp::StateId;

impl GoalPlanner<'_> {
    /// the [`LANES`] lowest-numbered states of the largest component solved by value
    /// iteration (not a tree's; lowest label on a tie) as goals, with plain sweeps. Over-relaxation diverges when ω times
    /// the share of a backup that comes from states earlier in the sweep order (in the
    /// values' own terms: the optimal chain's one-step weight γ·T(s, a*, s′)·V(s′)/V(s)
    /// summed over the earlier s′, call it ℓ(s)) exceeds about 1 along long chains of
    /// states, and its best ω is a little below that edge. So ω = [`RELAX_MARGIN`] /
    /// median ℓ over the reference's states and lanes, in [1, [`RELAX_MAX`]], or 1 when
    /// it would be below [`RELAX_MIN`] (near-deterministic moves: ℓ ≈ 1, and plain
    /// sweeps are fast there anyway) or that component has fewer than
    /// [`RELAX_MIN_STATES`] states. It depends only on the MDP and the parameters, so
    /// every thread and worker that solves goals of the same world uses the same ω.
    pub(super) fn relaxation(&mut self) -> f64 {
        let n = self.mdp.n_states();
        // Components whose goals are solved on their tree take no sweeps: left out.
        let mut size = vec![0u32; n];
        for &c in &self.components {
            let tree = self.use_trees && self.tree_component.get(c as usize) == Some(&true);
            if !tree {
                size[c as usize] += 1;
            }
        }
        // max_by_key keeps the last maximum: scan labels from the highest down.
        let label = (0..n).rev().max_by_key(|&c| size[c]).unwrap_or(0);
        if (size.get(label).copied().unwrap_or(0) as usize) < RELAX_MIN_STATES
            || self.kernel.d < 0.0
        {
            return 1.0;
        }
        let goals: Vec<StateId> = (0..n as u32)
            .filter(|&s| self.components[s as usize] as usize == label)
            .take(LANES)
            .map(StateId)
            .collect();
        self.omega = 1.0;
        self.prepare(&goals);
        let (sweeps, _) = self.sweep_lanes();
        self.total_sweeps += sweeps as u64;
        let (kern, m) = (&self.sweep_kernel, self.order.len());
        let mut shares = Vec::with_capacity(m * LANES);
        for i in 0..m {
            let (nx, mask) = (self.cnext[i], self.cblocked[i]);
            let nb = mask.count_ones() as usize;
            if nb == 4 {
                continue;
            }
            for l in 0..LANES {
                let wi = self.w[i][l];
                if self.goal_lane[i] & (1 << l) != 0 || wi <= 0.0 {
                    continue;
                }
                let (mut earlier, mut best, mut best_earlier) = (0.0, f64::NEG_INFINITY, false);
                for k in 0..4 {
                    if mask & (1 << k) == 0 {
                        let t = (nx[k] / W_BYTES) as usize;
                        let wt = self.w[t][l];
                        if t < i {
                            earlier += kern.q * wt;
                        }
                        if wt > best {
                            (best, best_earlier) = (wt, t < i);
                        }
                    }
                }
                if best_earlier {
                    earlier += kern.d * best;
                }
                shares.push(earlier * kern.inv_open[nb] / wi);
            }
        }
        if shares.is_empty() {
            return 1.0;
        }
        let mid = shares.len() / 2;
        let median = crate::sort::nth_f64(&mut shares, mid);
        let omega = (RELAX_MARGIN / median).min(RELAX_MAX);
        if omega >= RELAX_MIN {
            omega
        } else {
            1.0
        }
    }
}

/// ω = RELAX_MARGIN / median ℓ (see [`GoalPlanner::relaxation`]): over-relaxation runs
/// away once ω·ℓ exceeds about 1 along long chains, and its best ω lies just below that
/// edge; the 5 % margin keeps the guards from firing on the worlds tested.
pub(super) const RELAX_MARGIN: f64 = 0.95;
/// The largest ω used, whatever ℓ the reference solve gives.
pub(super) const RELAX_MAX: f64 = 1.5;
/// Below this ω, plain sweeps only: near-deterministic moves give ℓ ≈ 1, where
/// over-relaxation gains little and plain sweeps are fast anyway.
pub(super) const RELAX_MIN: f64 = 1.02;
/// Worlds whose largest component (off trees) is smaller are solved with plain sweeps
/// only: their solves are short, and a reference solve would cost more than it saves.
pub(super) const RELAX_MIN_STATES: usize = 400;
