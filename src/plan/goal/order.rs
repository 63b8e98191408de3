//! The batch's sweep order and arrays: the multi-source breadth-first order from the
//! batch's goals, its layers, and the arrays indexed by position in it (W per lane, the
//! successors as byte offsets into W, the blocked masks, the goals' lanes), set to the
//! start of a solve.
//!
//! Assumes symmetric moves: the states reachable from some goal are exactly those that
//! can reach one, and their successors are in the order too.

use super::{GoalPlanner, LANES};
use crate::mdp::StateId;

/// Bytes of one state's entry in [`GoalPlanner`]'s `w`.
pub(super) const W_BYTES: u32 = (LANES * std::mem::size_of::<f64>()) as u32;
// Every byte offset into `w` fits the u32 successor table.
const _: () = assert!(
    (crate::grid::MAX_SIDE * crate::grid::MAX_SIDE) as u64 * W_BYTES as u64 <= u32::MAX as u64
);

impl GoalPlanner<'_> {
    /// Sets up the batch's arrays for `goals`: their multi-source breadth-first order,
    /// the successors as offsets by position, and the values at the start of a solve.
    pub(super) fn prepare(&mut self, goals: &[StateId]) {
        let mdp = self.mdp;
        // Multi-source breadth-first order from the goals.
        self.dist.fill(u32::MAX);
        self.order.clear();
        for &g in goals {
            if self.dist[g.idx()] == u32::MAX {
                self.dist[g.idx()] = 0;
                self.order.push(g.0);
            }
        }
        let mut head = 0;
        while head < self.order.len() {
            let t = self.order[head] as usize;
            head += 1;
            for &u in &mdp.next()[t] {
                if self.dist[u as usize] == u32::MAX {
                    self.dist[u as usize] = self.dist[t] + 1;
                    self.order.push(u);
                }
            }
        }
        // States unreachable from every goal are not swept; their neighbours are not
        // in the order either (moves are symmetric). Renumber the order's states by
        // position: dist becomes the position map.
        let m = self.order.len();
        self.layer_end.clear();
        for (i, &t) in self.order.iter().enumerate() {
            let d = self.dist[t as usize] as usize;
            while self.layer_end.len() < d {
                self.layer_end.push(i as u32);
            }
            self.dist[t as usize] = i as u32;
        }
        self.layer_end.push(m as u32);
        let pos = &self.dist;
        // Byte offsets fit u32 for every grid (checked at compile time with W_BYTES). A
        // blocked direction points at the entry after the order's, which stays 0: the
        // sweeps add it to a state's open sum and take it into the best open W (≥ 0)
        // without a select.
        for (i, &t) in self.order.iter().enumerate() {
            let (nx, blocked) = (mdp.next()[t as usize], self.kernel.blocked[t as usize]);
            let at = |b: usize| {
                let p = if blocked & (1 << b) != 0 {
                    m as u32
                } else {
                    pos[nx[b] as usize]
                };
                p * W_BYTES
            };
            self.cnext[i] = [at(0), at(1), at(2), at(3)];
            self.cblocked[i] = blocked;
            self.goal_lane[i] = 0;
        }
        self.w[..=m].fill([0.0; LANES]);
        for (l, &g) in goals.iter().enumerate() {
            let i = pos[g.idx()] as usize;
            self.goal_lane[i] |= 1 << l;
            self.w[i][l] = self.c;
        }
    }
}
