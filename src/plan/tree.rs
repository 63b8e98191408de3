//! Exact goal solves on tree-shaped components: the states of a perfect maze.
//!
//! Where the states a goal can reach form a tree under the grid moves (every pair joined
//! by one path, as in a perfect maze), value iteration needs hundreds of sweeps (the
//! relative errors travel back along long corridors one cell per sweep), yet the answer
//! has a closed form. Take the policy π "move toward the goal": from s, the direction of
//! its parent on the tree rooted at the goal g. Under π, with W = γ·V off the goal and
//! W(g) = c (the reward on entering it), every state's value is linear in its parent's,
//! W(s) = A_s·W(parent(s)), because s's other open neighbours are its children (a
//! tree has no other edges) and its blocked moves stay put:
//!
//! ```text
//! W(s) = γ/(1 − γ q |B(s)|) · (p·W(parent) + q·Σ_children W(child))
//!      ⇒ A_s = k_s p / (1 − k_s q Σ_children A_child),  k_s = γ/(1 − γ q |B(s)|)
//! ```
//!
//! (the kernel's self-loop closed form with the open action toward the parent). One
//! pass leaves-first gives every A, one pass root-first every W: O(S) per goal instead
//! of O(S · sweeps). Then π is checked, state by state, to be strictly greedy for its
//! own values (the parent's W above every other direction's, blocked ones counting
//! W(s)); by the policy improvement theorem π is then optimal and its W is the optimal
//! one, computed directly rather than approached. The action sets come from that W
//! through the same tie rule as value iteration's ([`Kernel::action_set`]). If the check
//! fails anywhere (it cannot with p > 1/4, as each A_s < 1, but it is checked, not
//! assumed) the goal falls back to value iteration.
//!
//! The action sets equal value iteration's on every maze tested (tests below: random
//! perfect mazes, tree-shaped rooms, several p and γ), and the values equal a 1e-13
//! solve's to about 1e-12. Used by [`GoalPlanner`](super::GoalPlanner) for batches whose
//! goals all lie in tree components, when p > 1/4.

use super::kernel::{ActionSet, Kernel};
use crate::mdp::Mdp;

/// Per component label: whether that component of `mdp` is a tree under the grid moves
/// (edges = states − 1, counting each pair of neighbours once; moves are symmetric).
pub(super) fn tree_components(mdp: &Mdp, components: &[u32]) -> Vec<bool> {
    let count = components
        .iter()
        .map(|&c| c as usize + 1)
        .max()
        .unwrap_or(0);
    let (mut states, mut ends) = (vec![0u64; count], vec![0u64; count]);
    for (s, nx) in mdp.next().iter().enumerate() {
        let c = components[s] as usize;
        states[c] += 1;
        ends[c] += nx.iter().filter(|&&t| t as usize != s).count() as u64;
    }
    // Each edge has two ends.
    (0..count).map(|c| ends[c] == 2 * (states[c] - 1)).collect()
}

/// Scratch space for [`TreeSolver::solve`], reused across goals.
pub(super) struct TreeSolver {
    /// Breadth-first order from the goal over its component.
    order: Vec<u32>,
    parent: Vec<u32>,
    /// The direction from a state to its parent.
    parent_dir: Vec<u8>,
    /// `seen[s] == stamp` once s is in the current goal's order.
    seen: Vec<u32>,
    stamp: u32,
    /// A_s, then W(s).
    a: Vec<f64>,
    /// Σ over children of A_child.
    child_sum: Vec<f64>,
}

impl TreeSolver {
    pub(super) fn new(n: usize) -> TreeSolver {
        TreeSolver {
            order: Vec::with_capacity(n),
            parent: vec![0; n],
            parent_dir: vec![0; n],
            seen: vec![0; n],
            stamp: 0,
            a: vec![0.0; n],
            child_sum: vec![0.0; n],
        }
    }

    /// Solves the goal MDP of `goal` (reward `c` on entering it) on its component, which
    /// must be a tree ([`tree_components`]), and writes every state's optimal action set
    /// into `out` (length S; the empty set for the goal and outside its component).
    /// `kernel` is the unscaled kernel (p > 1/4). Returns false, with `out` unspecified,
    /// when "toward the goal" is not strictly greedy somewhere: solve by value iteration.
    pub(super) fn solve(
        &mut self,
        next: &[[u32; 4]],
        kernel: &Kernel,
        tie: f64,
        goal: usize,
        c: f64,
        out: &mut [ActionSet],
    ) -> bool {
        debug_assert!(kernel.d > 0.0 && out.len() == next.len());
        out.fill(ActionSet(0));
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.seen.fill(0);
            self.stamp = 1;
        }
        let stamp = self.stamp;
        let order = &mut self.order;
        order.clear();
        order.push(goal as u32);
        self.seen[goal] = stamp;
        self.child_sum[goal] = 0.0;
        let mut head = 0;
        while head < order.len() {
            let t = order[head] as usize;
            head += 1;
            for &u in &next[t] {
                let u = u as usize;
                if self.seen[u] != stamp {
                    self.seen[u] = stamp;
                    self.parent[u] = t as u32;
                    // The move back (moves are symmetric, so one exists).
                    let back = next[u].iter().position(|&x| x as usize == t);
                    debug_assert!(back.is_some(), "grid moves are symmetric");
                    self.parent_dir[u] = back.unwrap_or(0) as u8;
                    self.child_sum[u] = 0.0;
                    order.push(u as u32);
                }
            }
        }
        // Leaves first: A_s from the children's A (all later in the order).
        let (p, q, gamma) = (kernel.q + kernel.d, kernel.q, kernel.gamma);
        for &s in order[1..].iter().rev() {
            let s = s as usize;
            let k = gamma * kernel.inv_open[kernel.blocked[s].count_ones() as usize];
            let a = k * p / (1.0 - k * q * self.child_sum[s]);
            self.a[s] = a;
            self.child_sum[self.parent[s] as usize] += a;
        }
        // Root first: W(s) = A_s · W(parent), written over A.
        self.a[goal] = c;
        for &s in &order[1..] {
            let s = s as usize;
            self.a[s] *= self.a[self.parent[s] as usize];
        }
        let w = &self.a;
        for &s in &order[1..] {
            let s = s as usize;
            let nx = next[s];
            let ws = [
                w[nx[0] as usize],
                w[nx[1] as usize],
                w[nx[2] as usize],
                w[nx[3] as usize],
            ];
            if !strictly_toward(ws, self.parent_dir[s] as usize) {
                return false;
            }
            out[s] = kernel.action_set(ws, tie).0;
        }
        true
    }
}

/// Whether direction `toward`'s W is above every other direction's (a blocked direction's
/// entry being W(s)): then, with p > 1/4, it is the one action of largest Q.
fn strictly_toward(ws: [f64; 4], toward: usize) -> bool {
    let wp = ws[toward];
    (0..4).all(|b| b == toward || ws[b] < wp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{maze, Grid};
    use crate::mdp::{Dynamics, Mdp};
    use crate::plan::{GoalPlanner, PlanParams};

    /// Every goal's action sets, by value iteration (`tree` off) or as the planner picks.
    fn all_sets(mdp: &Mdp, params: PlanParams, tree: bool) -> (Vec<ActionSet>, u64) {
        let mut gp = GoalPlanner::new(mdp, 50.0, params).unwrap();
        gp.use_trees = tree;
        let out = gp.solve_all();
        assert_eq!(gp.unconverged, 0);
        (out, gp.tree_goals)
    }

    #[test]
    fn strictly_toward_needs_every_other_direction_below() {
        assert!(strictly_toward([1.0, 0.5, 0.9, 0.2], 0));
        assert!(!strictly_toward([1.0, 0.5, 1.0, 0.2], 0)); // a tie is not strict
        assert!(!strictly_toward([1.0, 0.5, 0.9, 0.2], 2));
    }

    #[test]
    fn perfect_mazes_are_trees_and_rooms_are_not() {
        let m = Mdp::new(&maze(21, 15, 3).unwrap(), Dynamics::default()).unwrap();
        let comps = m.components();
        assert!(tree_components(&m, &comps).iter().all(|&t| t));
        let room = Grid::from_ascii("#####\n#...#\n#...#\n#..G#\n#####").unwrap();
        let m = Mdp::new(&room, Dynamics::default()).unwrap();
        assert_eq!(tree_components(&m, &m.components()), vec![false]);
        // A corridor with a side branch, and a separate cell, are trees; a ring is not.
        let g = Grid::from_ascii("#######\n#.....#\n###.###\n#G#####\n#######").unwrap();
        let m = Mdp::new(&g, Dynamics::default()).unwrap();
        assert_eq!(tree_components(&m, &m.components()), vec![true, true]);
        let ring = Grid::from_ascii("#####\n#...#\n#.#.#\n#..G#\n#####").unwrap();
        let m = Mdp::new(&ring, Dynamics::default()).unwrap();
        assert_eq!(tree_components(&m, &m.components()), vec![false]);
    }

    #[test]
    fn tree_solves_give_value_iterations_action_sets() {
        let grids = [
            maze(15, 15, 1).unwrap(),
            maze(21, 17, 2).unwrap(),
            maze(31, 31, 7).unwrap(),
            Grid::from_ascii("#########\n#.......#\n###.#.###\n#G#.#.#.#\n#...#...#\n#########")
                .unwrap(),
        ];
        for grid in &grids {
            for p in [2.0 / 3.0, 0.9, 1.0, 0.3] {
                for gamma in [0.97, 0.9] {
                    let d = Dynamics {
                        p_intended: p,
                        gamma,
                        ..Dynamics::default()
                    };
                    let mdp = Mdp::new(grid, d).unwrap();
                    let params = PlanParams {
                        tolerance: 1e-12,
                        ..PlanParams::default()
                    };
                    let (vi, none) = all_sets(&mdp, params, false);
                    let (tree, solved) = all_sets(&mdp, params, true);
                    assert_eq!(none, 0);
                    assert_eq!(solved as usize, mdp.n_states(), "p {p}: every goal by tree");
                    assert!(vi == tree, "p {p} γ {gamma}: action sets differ");
                }
            }
        }
    }

    #[test]
    fn tree_values_equal_a_tight_value_iteration() {
        // The task planner on a maze whose destination is the goal: reward 1000 on
        // entering it, nothing else (no ponds), is the goal MDP with c = 1000.
        let grid = maze(21, 21, 5).unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let plan = crate::plan::Planner::solve(
            &mdp,
            &PlanParams {
                tolerance: 1e-14,
                ..PlanParams::default()
            },
        )
        .unwrap();
        let kernel = Kernel::new(&mdp);
        let mut t = TreeSolver::new(mdp.n_states());
        let g = mdp.destination().idx();
        let c = mdp.enter_rewards()[g];
        let mut out = vec![ActionSet(0); mdp.n_states()];
        assert!(t.solve(mdp.next(), &kernel, 1e-7, g, c, &mut out));
        for s in 0..mdp.n_states() {
            if s == g {
                continue;
            }
            let w = t.a[s];
            let want = mdp.gamma() * plan.v[s];
            assert!((w - want).abs() <= 1e-11 * want, "{s}: {w} vs {want}");
            assert_eq!(out[s], plan.optimal[s], "{s}");
        }
    }
}
