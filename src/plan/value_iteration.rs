//! The task planner: Gauss–Seidel value iteration on the task MDP (rewards on
//! entering, the destination terminal), giving V, Q, the optimal action sets and the
//! deterministic expert policy of §3.
//!
//! States are swept in breadth-first order from the destination, updating in place
//! (Gauss–Seidel), so each sweep carries the value wave across the whole grid and few
//! sweeps are needed; each update is the kernel's local fixed point with self-loops
//! solved in closed form ([`Kernel`]).
//!
//! Stopping rule: after the first sweep in which every state's value changed by at
//! most `tolerance · |V(s)|` (a relative test, because values decay geometrically with
//! the distance to the reward and the far states' action choices matter just as much),
//! or after `max_sweeps`. ([`GoalPlanner`](super::GoalPlanner), which solves the
//! options' goal MDPs in bulk, tests the same rule on W = γ·V, only on full sweeps,
//! and only on every few of them: it may run a few sweeps past the first one that
//! passes, never fewer.)
//!
//! Cost per sweep: O(S) with a small constant (four neighbours per state).

use super::kernel::{ActionSet, Kernel};
use super::params::PlanParams;
use crate::error::Result;
use crate::mdp::{Action, Mdp, StateId};

/// The solution of the task MDP.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub v: Vec<f64>,
    pub q: Vec<[f64; 4]>,
    /// First optimal action in N, S, E, W order (the terminal state gets North).
    pub policy: Vec<Action>,
    /// The optimal actions of each state (all four at the terminal state).
    pub optimal: Vec<ActionSet>,
    pub sweeps: u32,
    /// Bellman residual of the returned V: max_s |(BV)(s) − V(s)|.
    pub residual: f64,
    /// The same relative to |V(s)|: max_s |(BV)(s) − V(s)| / |V(s)|.
    pub relative_residual: f64,
    pub converged: bool,
}

/// Runs Gauss–Seidel sweeps over `order`, keeping `w` (W per state) in step with
/// `v`. `reward[s]` is the reward on entering s; terminal states are not in `order`
/// and keep their W. Returns (sweeps, converged).
fn sweep(
    kernel: &Kernel,
    next: &[[u32; 4]],
    order: &[u32],
    reward: &[f64],
    v: &mut [f64],
    w: &mut [f64],
    params: &PlanParams,
) -> (u32, bool) {
    let mut sweeps = 0;
    loop {
        sweeps += 1;
        let mut converged = true;
        for &s in order {
            let s = s as usize;
            let n = next[s];
            let new = kernel.backup(
                s,
                [
                    w[n[0] as usize],
                    w[n[1] as usize],
                    w[n[2] as usize],
                    w[n[3] as usize],
                ],
                reward[s],
            );
            converged &= (new - v[s]).abs() <= params.tolerance * new.abs();
            v[s] = new;
            w[s] = reward[s] + kernel.gamma * new;
        }
        if converged || sweeps >= params.max_sweeps {
            return (sweeps, converged);
        }
    }
}

/// The Bellman residual of `v` over `order` (plain backup, self-loops included),
/// absolute and relative, without changing anything.
fn residual(kernel: &Kernel, next: &[[u32; 4]], order: &[u32], v: &[f64], w: &[f64]) -> (f64, f64) {
    let (mut abs, mut rel) = (0.0f64, 0.0f64);
    for &s in order {
        let s = s as usize;
        let n = next[s];
        let q = kernel.q_values([
            w[n[0] as usize],
            w[n[1] as usize],
            w[n[2] as usize],
            w[n[3] as usize],
        ]);
        let new = q[0].max(q[1]).max(q[2].max(q[3]));
        let delta = (new - v[s]).abs();
        abs = abs.max(delta);
        if delta > 0.0 {
            rel = rel.max(delta / new.abs().max(f64::MIN_POSITIVE));
        }
    }
    (abs, rel)
}

/// Breadth-first order from `target` over the grid moves; unreachable states follow in
/// index order. `target` itself is excluded.
fn sweep_order(target: StateId, dist: &[u32], order: &mut Vec<u32>) {
    order.clear();
    // dist comes from a BFS: states sorted by distance with a counting sort, stable in
    // state index, so the order is fully determined.
    let n = dist.len();
    let max_d = dist
        .iter()
        .filter(|&&d| d != u32::MAX)
        .max()
        .copied()
        .unwrap_or(0) as usize;
    let mut counts = vec![0u32; max_d + 2];
    for &d in dist {
        let b = if d == u32::MAX { max_d + 1 } else { d as usize };
        counts[b] += 1;
    }
    let mut start = vec![0u32; max_d + 2];
    for b in 1..max_d + 2 {
        start[b] = start[b - 1] + counts[b - 1];
    }
    order.resize(n, 0);
    for (s, &d) in dist.iter().enumerate() {
        let b = if d == u32::MAX { max_d + 1 } else { d as usize };
        order[start[b] as usize] = s as u32;
        start[b] += 1;
    }
    order.retain(|&s| s != target.0);
}

/// Solves the task MDP (rewards on entering, destination terminal).
pub struct Planner;

impl Planner {
    pub fn solve(mdp: &Mdp, params: &PlanParams) -> Result<Plan> {
        params.validate()?;
        let n = mdp.n_states();
        let kernel = Kernel::new(mdp);
        let dest = mdp.destination();
        let reward = mdp.enter_rewards();
        let mut v = vec![0.0; n];
        let mut w: Vec<f64> = reward.to_vec();
        // W(t) = R(t) + γ V(t) with V = 0 to start; the terminal keeps W = R.
        let dist = mdp.reach_distances(dest);
        let mut order = Vec::with_capacity(n);
        sweep_order(dest, &dist, &mut order);
        let (sweeps, converged) =
            sweep(&kernel, mdp.next(), &order, reward, &mut v, &mut w, params);
        let (residual, relative_residual) = residual(&kernel, mdp.next(), &order, &v, &w);
        let mut q = vec![[0.0; 4]; n];
        let mut optimal = vec![ActionSet(0b1111); n];
        let mut policy = vec![Action::North; n];
        for s in 0..n {
            if s == dest.idx() {
                continue;
            }
            let nx = mdp.next()[s];
            let ws = [
                w[nx[0] as usize],
                w[nx[1] as usize],
                w[nx[2] as usize],
                w[nx[3] as usize],
            ];
            let (set, qs) = kernel.action_set(ws, params.tie_tolerance);
            q[s] = qs;
            optimal[s] = set;
            policy[s] = set.first().unwrap_or(Action::North);
        }
        Ok(Plan {
            v,
            q,
            policy,
            optimal,
            sweeps,
            residual,
            relative_residual,
            converged,
        })
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops mirror the formulas in these tests
mod tests {
    use super::*;
    use crate::grid::{Grid, Preset};
    use crate::mdp::Dynamics;
    use crate::plan::policy_value_exact;

    fn mdp_of(map: &str, d: Dynamics) -> Mdp {
        Mdp::new(&Grid::from_ascii(map).unwrap(), d).unwrap()
    }

    #[test]
    fn goal_state_has_zero_value() {
        let m = mdp_of("...\n.G.\n...\n", Dynamics::default());
        let plan = Planner::solve(&m, &PlanParams::default()).unwrap();
        assert_eq!(plan.v[m.destination().idx()], 0.0);
        assert!(plan.converged);
    }

    #[test]
    fn deterministic_corridor_matches_the_closed_form() {
        // p = 1: from k cells away the reward R arrives after k moves: V = γ^(k−1) R.
        let d = Dynamics {
            p_intended: 1.0,
            ..Default::default()
        };
        let m = mdp_of("G......\n#######\n", d);
        let plan = Planner::solve(&m, &PlanParams::default()).unwrap();
        for k in 1..7u32 {
            let expect = 0.97f64.powi(k as i32 - 1) * 1000.0;
            assert!((plan.v[k as usize] - expect).abs() < 1e-9 * expect, "k={k}");
            assert_eq!(plan.policy[k as usize], Action::West);
        }
    }

    #[test]
    fn stochastic_corridor_matches_the_closed_form() {
        // A 1-wide corridor G, 1, 2, ... n with walls above and below. Moving West from
        // state k: West w.p. p, East w.p. q, North/South blocked (stay) w.p. 2q, so
        // V_k = p·W_{k−1} + q·W_{k+1} + 2q·γV_k. The interior solution is
        // V_k = A ρ1^k + B ρ2^k with ρ the roots of qγρ² − (1 − 2qγ)ρ + pγ = 0;
        // here we solve the tridiagonal system directly and compare.
        let n = 8;
        let map = format!(
            "{}\nG{}\n{}\n",
            "#".repeat(n + 1),
            ".".repeat(n),
            "#".repeat(n + 1)
        );
        let m = mdp_of(&map, Dynamics::default());
        let plan = Planner::solve(&m, &PlanParams::default()).unwrap();
        let (p, q, g, r) = (2.0 / 3.0, 1.0 / 9.0, 0.97, 1000.0);
        // Unknowns V_1..V_n (state k is column k). Row k: (1 − 2qγ)V_k − pγV_{k−1} − qγV_{k+1}
        // = p·r·[k = 1]; at k = n the East move is blocked too: (1 − 3qγ)V_n − pγV_{n−1} = 0.
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        for k in 0..n {
            b[k] = if k == n - 1 {
                1.0 - 3.0 * q * g
            } else {
                1.0 - 2.0 * q * g
            };
            if k > 0 {
                a[k] = -p * g;
            }
            if k < n - 1 {
                c[k] = -q * g;
            }
        }
        rhs[0] = p * r;
        // Thomas algorithm.
        for k in 1..n {
            let f = a[k] / b[k - 1];
            b[k] -= f * c[k - 1];
            rhs[k] -= f * rhs[k - 1];
        }
        let mut x = vec![0.0; n];
        x[n - 1] = rhs[n - 1] / b[n - 1];
        for k in (0..n - 1).rev() {
            x[k] = (rhs[k] - c[k] * x[k + 1]) / b[k];
        }
        for k in 0..n {
            let s = k + 1;
            assert!(
                (plan.v[s] - x[k]).abs() < 1e-8 * x[k],
                "state {s}: {} vs {}",
                plan.v[s],
                x[k]
            );
        }
    }

    #[test]
    fn bellman_residual_is_below_tolerance_on_four_rooms() {
        for preset in [Preset::FourRoomsWall, Preset::FourRoomsPond] {
            let m = Mdp::new(&preset.grid(None, 0).unwrap(), Dynamics::default()).unwrap();
            let params = PlanParams::default();
            let plan = Planner::solve(&m, &params).unwrap();
            assert!(plan.converged);
            // Recompute the Bellman backup from the sparse model, independently.
            for s in 0..m.n_states() {
                let s = StateId(s as u32);
                if m.is_terminal(s) {
                    continue;
                }
                let best = Action::ALL
                    .iter()
                    .map(|&a| {
                        m.transitions(s, a)
                            .map(|(t, p)| {
                                let cont = if m.is_terminal(t) {
                                    0.0
                                } else {
                                    m.gamma() * plan.v[t.idx()]
                                };
                                p * (m.enter_rewards()[t.idx()] + cont)
                            })
                            .sum::<f64>()
                    })
                    .fold(f64::NEG_INFINITY, f64::max);
                let v = plan.v[s.idx()];
                assert!(
                    (best - v).abs() <= 1e-9 * v.abs().max(1.0),
                    "{preset:?} state {s:?}"
                );
            }
        }
    }

    #[test]
    fn greedy_policy_value_equals_v() {
        let m = Mdp::new(
            &Preset::FourRoomsPond.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let plan = Planner::solve(&m, &PlanParams::default()).unwrap();
        let exact = policy_value_exact(&m, &plan.policy).unwrap();
        for s in 0..m.n_states() {
            assert!(
                (exact[s] - plan.v[s]).abs() <= 1e-7 * exact[s].abs().max(1.0),
                "state {s}"
            );
        }
    }

    #[test]
    fn symmetric_room_has_exact_diagonal_ties() {
        // Goal in the centre of an open 7×7 room: on the diagonals both moves towards the
        // goal are equally good by symmetry, and nowhere else are there ties.
        let map = "#######\n#.....#\n#.....#\n#..G..#\n#.....#\n#.....#\n#######\n";
        let m = mdp_of(map, Dynamics::default());
        let plan = Planner::solve(&m, &PlanParams::default()).unwrap();
        for s in 0..m.n_states() {
            let c = m.coord(StateId(s as u32));
            let (dr, dc) = (c.row as i64 - 3, c.col as i64 - 3);
            if dr == 0 && dc == 0 {
                continue;
            }
            let set = plan.optimal[s];
            if dr.abs() == dc.abs() {
                assert_eq!(set.len(), 2, "diagonal {c}");
            } else {
                assert_eq!(set.len(), 1, "off-diagonal {c}: {set:?}");
            }
        }
    }
}
