//! Gauss–Seidel value iteration on the grid MDP.
//!
//! With this noise model the backup has a closed shape. Let W(t) = R(t) + γ·V(t) for a
//! non-terminal t and W(t) = R(t) for a terminal one (rewards are on entering). If the
//! move in direction b leads to n_b, then
//!
//! ```text
//! Q(s, a) = Σ_b P(b | a) · W(n_b) = q · Σ_b W(n_b) + (p − q) · W(n_a)
//! ```
//!
//! with p the intended probability and q = (1 − p)/3. So one backup is four loads and a
//! maximum, and the optimal actions at s are the directions of the best neighbour W
//! (for p > 1/4; the worst for p < 1/4; all of them at p = 1/4). States are swept in
//! breadth-first order from the goal, updating in place (Gauss–Seidel), so each sweep
//! carries the value wave across the whole grid and few sweeps are needed.
//!
//! Stopping rule: after the first sweep in which every state's value changed by at
//! most `tolerance · |V(s)|` (a relative test, because values decay geometrically with
//! the distance to the reward and the far states' action choices matter just as much),
//! or after `max_sweeps`. ([`GoalPlanner`], which solves the options' goal MDPs in
//! bulk, tests the same rule on W = γ·V, only on full sweeps, and only on every
//! [`TEST_EVERY`]-th of them: it may run a few sweeps past the first one that passes,
//! never fewer.)
//!
//! Ties: an action is optimal at s when Q(s,a) ≥ max Q(s,·) − tie_tolerance · |max Q(s,·)|.
//! The deterministic policy takes the first optimal action in N, S, E, W order.
//!
//! Cost per sweep: O(S) with a small constant (four neighbours per state).

use super::tree::{tree_components, TreeSolver};
use crate::error::{check_f64, Result};
use crate::mdp::{Action, Mdp, StateId};
use crate::schema::{fields_of, Describe, Field, Int, Key, Num, Shape};
use serde::{Deserialize, Serialize};

/// Convergence and tie parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanParams {
    /// Relative change per sweep below which value iteration stops. In (0, 0.1].
    pub tolerance: f64,
    /// Relative gap within which actions count as tied. In [0, 0.1].
    pub tie_tolerance: f64,
    /// Sweep limit, 1 to 1 000 000.
    pub max_sweeps: u32,
    /// Goal solves only ([`GoalPlanner`]; the task plan is one solve and always plain):
    /// an over-relaxed first phase with ω from the world ([`GoalPlanner`]'s
    /// `relaxation`), then plain sweeps to the plain rule. `false`: plain sweeps only.
    /// The same action sets by test; the switch is there to check that on any world.
    pub over_relax: bool,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            tolerance: 1e-10,
            tie_tolerance: 1e-7,
            max_sweeps: 100_000,
            over_relax: true,
        }
    }
}

/// The range of `tolerance`.
pub const TOLERANCE: Num = Num {
    min: 0.0,
    max: 0.1,
    min_open: true,
    max_open: false,
    allowed: "must be in (0, 0.1]",
};
/// The range of `tie_tolerance`.
pub const TIE_TOLERANCE: Num = Num {
    min: 0.0,
    max: 0.1,
    min_open: false,
    max_open: false,
    allowed: "must be in [0, 0.1]",
};
/// The range of `max_sweeps`.
pub const MAX_SWEEPS: Int = Int::worded(1, 1_000_000, "must be in 1..=1000000");

impl PlanParams {
    pub fn validate(&self) -> Result<()> {
        TOLERANCE.check("tolerance", self.tolerance)?;
        TIE_TOLERANCE.check("tie_tolerance", self.tie_tolerance)?;
        MAX_SWEEPS.check("max_sweeps", self.max_sweeps)?;
        Ok(())
    }
}

/// The keys of [`PlanParams`].
pub const PLAN_KEYS: &[Key] = &[
    Key::new(
        "tolerance",
        TOLERANCE.shape(),
        "Value iteration stops after a sweep in which no state's value changed by more than this, relative to the value.",
    ),
    Key::new(
        "tie_tolerance",
        TIE_TOLERANCE.shape(),
        "Actions whose Q is within this share of the best Q count as tied optimal actions.",
    ),
    Key::new(
        "max_sweeps",
        MAX_SWEEPS.shape(),
        "Most sweeps value iteration runs before it stops unconverged.",
    ),
    Key::new(
        "over_relax",
        Shape::Bool,
        "Over-relaxed first sweeps in the options' goal solves (goal_plan only; the task plan always sweeps plainly); the same action sets either way.",
    ),
];

impl Describe for PlanParams {
    const NAME: &'static str = "PlanParams";

    fn help() -> &'static str {
        "Value iteration: when it stops and which actions count as tied optimal ones (for the expert of §3 and the options' policies)."
    }

    fn fields() -> Vec<Field> {
        fields_of::<Self>(PLAN_KEYS)
    }
}

/// A set of actions as a 4-bit mask (bit a for action a).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ActionSet(pub u8);

impl ActionSet {
    #[inline(always)]
    pub fn contains(self, a: Action) -> bool {
        self.0 & (1 << a.idx()) != 0
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The first action of the set in N, S, E, W order: the deterministic tie-break.
    pub fn first(self) -> Option<Action> {
        (self.0 != 0).then(|| Action::ALL[self.0.trailing_zeros() as usize])
    }

    pub fn len(self) -> u32 {
        self.0.count_ones()
    }

    pub fn iter(self) -> impl Iterator<Item = Action> {
        Action::ALL.into_iter().filter(move |&a| self.contains(a))
    }
}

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

/// The sweep machinery shared by the task solve and the goal solves.
///
/// Self-loops are solved in closed form. If the moves in the directions B(s) are blocked
/// (they leave s where it is), then for action a
///
/// ```text
/// Q(s, a) = q·Σ_{b∉B} W(n_b) + (p − q)·W(n_a)·[a∉B] + P_self(a)·(R(s) + γ V(s)),
/// P_self(a) = q·|B| + (p − q)·[a∈B],
/// ```
///
/// which is affine in V(s) with slope γ·P_self(a) < 1, so the local fixed point of
/// V(s) = max_a Q(s, a) is max_a of the per-action fixed points
/// x_a = (Q(s, a) without the V(s) term) / (1 − γ P_self(a)). Updating V(s) to that
/// value, rather than plugging in the old V(s), removes the self-loop weight from the
/// error recursion: about three times fewer sweeps in corridors and along walls. The
/// fixed point, and so the answer, is the same as plain value iteration's.
pub(super) struct Kernel {
    /// q = (1 − p)/3, the coefficient of every direction's W.
    pub(super) q: f64,
    /// p − q, the intended direction's extra weight.
    pub(super) d: f64,
    pub(super) gamma: f64,
    /// Per state: bit b set when direction b is blocked.
    pub(super) blocked: Vec<u8>,
    /// 1 / (1 − γ q |B|), indexed by |B|: the divisor for an open action.
    pub(super) inv_open: [f64; 5],
    /// 1 / (1 − γ (q |B| + p − q)), indexed by |B|: the divisor for a blocked action.
    inv_blocked: [f64; 5],
}

impl Kernel {
    pub(super) fn new(mdp: &Mdp) -> Self {
        let p = mdp.dynamics().p_intended;
        let q = mdp.dynamics().p_other();
        let d = p - q;
        let gamma = mdp.gamma();
        let blocked = mdp
            .next()
            .iter()
            .enumerate()
            .map(|(s, n)| (0..4).fold(0u8, |m, b| m | (((n[b] as usize == s) as u8) << b)))
            .collect();
        let mut inv_open = [0.0; 5];
        let mut inv_blocked = [0.0; 5];
        for k in 0..5 {
            inv_open[k] = 1.0 / (1.0 - gamma * q * k as f64);
            inv_blocked[k] = 1.0 / (1.0 - gamma * (q * k as f64 + d));
        }
        Kernel {
            q,
            d,
            gamma,
            blocked,
            inv_open,
            inv_blocked,
        }
    }

    /// This kernel with q and p − q multiplied by γ, so that with no reward a backup
    /// gives γ·V, i.e. W. It has no `blocked` table (callers pass masks).
    fn scaled_by_gamma(&self) -> Kernel {
        Kernel {
            q: self.gamma * self.q,
            d: self.gamma * self.d,
            gamma: self.gamma,
            blocked: Vec::new(),
            inv_open: self.inv_open,
            inv_blocked: self.inv_blocked,
        }
    }

    /// The new V(s): the local fixed point given the neighbours' W values `w` (entries
    /// of blocked directions are ignored) and the reward `r` for re-entering s.
    #[inline(always)]
    fn backup(&self, s: usize, w: [f64; 4], r: f64) -> f64 {
        self.backup_masked(self.blocked[s], w, r)
    }

    /// [`Kernel::backup`] for a state whose blocked directions are `mask`.
    #[inline(always)]
    fn backup_masked(&self, mask: u8, w: [f64; 4], r: f64) -> f64 {
        if mask == 0 {
            // No self-loop: the plain backup.
            let sum = (w[0] + w[1]) + (w[2] + w[3]);
            let pick = if self.d >= 0.0 {
                fmax(fmax(w[0], w[1]), fmax(w[2], w[3]))
            } else {
                w[0].min(w[1]).min(w[2].min(w[3]))
            };
            return self.q * sum + self.d * pick;
        }
        let nb = mask.count_ones() as usize;
        let mut open_sum = 0.0;
        let mut best_open = f64::NEG_INFINITY;
        let mut worst_open = f64::INFINITY;
        for (b, &wb) in w.iter().enumerate() {
            if mask & (1 << b) == 0 {
                open_sum += wb;
                best_open = fmax(best_open, wb);
                worst_open = fmin(worst_open, wb);
            }
        }
        let base = self.q * open_sum;
        let self_open = self.q * nb as f64;
        let mut best = f64::NEG_INFINITY;
        if nb < 4 {
            let pick = if self.d >= 0.0 { best_open } else { worst_open };
            best = (base + self.d * pick + self_open * r) * self.inv_open[nb];
        }
        let blocked = (base + (self_open + self.d) * r) * self.inv_blocked[nb];
        fmax(best, blocked)
    }

    /// Q(s, ·) from the neighbours' W values, where a blocked direction's W is W(s).
    #[inline(always)]
    fn q_values(&self, w: [f64; 4]) -> [f64; 4] {
        let sum = (w[0] + w[1]) + (w[2] + w[3]);
        let base = self.q * sum;
        [
            base + self.d * w[0],
            base + self.d * w[1],
            base + self.d * w[2],
            base + self.d * w[3],
        ]
    }

    /// Runs Gauss–Seidel sweeps over `order`, keeping `w` (W per state) in step with
    /// `v`. `reward[s]` is the reward on entering s; terminal states are not in `order`
    /// and keep their W. Returns (sweeps, converged).
    fn sweep(
        &self,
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
                let new = self.backup(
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
                w[s] = reward[s] + self.gamma * new;
            }
            if converged || sweeps >= params.max_sweeps {
                return (sweeps, converged);
            }
        }
    }

    /// The Bellman residual of `v` over `order` (plain backup, self-loops included),
    /// absolute and relative, without changing anything.
    fn residual(&self, next: &[[u32; 4]], order: &[u32], v: &[f64], w: &[f64]) -> (f64, f64) {
        let (mut abs, mut rel) = (0.0f64, 0.0f64);
        for &s in order {
            let s = s as usize;
            let n = next[s];
            let q = self.q_values([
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

    pub(super) fn action_set(&self, w: [f64; 4], tie: f64) -> (ActionSet, [f64; 4]) {
        let q = self.q_values(w);
        let best = q[0].max(q[1]).max(q[2].max(q[3]));
        let cut = best - tie * best.abs();
        let mut mask = 0u8;
        for (a, &qa) in q.iter().enumerate() {
            if qa >= cut {
                mask |= 1 << a;
            }
        }
        (ActionSet(mask), q)
    }
}

/// max for the sweeps, where no value is NaN. In wasm `f64::max` must treat NaN
/// specially (wasm's `f64.max` propagates NaN), which costs a compare-and-select
/// sequence per call; a plain compare and select is 3–4× faster there. Natively
/// `f64::max` is a single `maxsd` and the select is slower, so it stays. Same result
/// on non-NaN input (values here are never −0.0 against +0.0: they are sums of
/// non-negative products, or ordinary rewards).
#[cfg(target_arch = "wasm32")]
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a >= b {
        a
    } else {
        b
    }
}

/// min counterpart of [`fmax`].
#[cfg(target_arch = "wasm32")]
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a <= b {
        a
    } else {
        b
    }
}

#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    a.max(b)
}

#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    a.min(b)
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
        let (sweeps, converged) = kernel.sweep(mdp.next(), &order, reward, &mut v, &mut w, params);
        let (residual, relative_residual) = kernel.residual(mdp.next(), &order, &v, &w);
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

/// Goals solved together in one sweep loop by [`GoalPlanner::solve_batch`]. 8 since the
/// trailing edge and the tree solves: every goal of the open 64² room 1.22 → 1.04 s in
/// wasm and 0.98 → 0.89 s natively (the successor offsets, masks and branches of a state
/// shared by twice the goals), mazes with loops 6 % slower natively (1.38 → 1.47 s for
/// the 64² maze by value iteration), perfect mazes unaffected (solved on their tree).
/// It fixes the canonical goal groups of the bank, so native and wasm must agree on it.
pub const LANES: usize = 8;

/// Bytes of one state's entry in [`GoalPlanner`]'s `w`.
const W_BYTES: u32 = (LANES * std::mem::size_of::<f64>()) as u32;
// Every byte offset into `w` fits the u32 successor table.
const _: () = assert!(
    (crate::grid::MAX_SIDE * crate::grid::MAX_SIDE) as u64 * W_BYTES as u64 <= u32::MAX as u64
);

/// Solves one-subgoal MDPs (reward `c` on entering the goal, the goal terminal, no other
/// reward) for many goals on the same MDP. The goal MDP knows the transitions only:
/// ponds and the task's destination are ordinary states in it.
///
/// Goals are solved [`LANES`] at a time: the values of the batch's goals are interleaved
/// per state (`[f64; LANES]`), swept in one breadth-first order from all of the batch's
/// goals at once, until every lane passes the stopping rule. The lanes are independent
/// computations that share loads and hide each other's latency (Gauss–Seidel updates
/// form a dependency chain), and the arithmetic vectorises. A lane may run a few sweeps
/// beyond its own convergence: results depend on the batching, which is fixed (goals in
/// state order, [`LANES`] per batch) so they are the same everywhere.
///
/// A batch whose goals all lie in tree-shaped components (perfect mazes; p > 1/4) is
/// solved exactly instead, goal by goal in O(S), with the same action sets
/// ([`super::tree`]).
pub struct GoalPlanner<'a> {
    mdp: &'a Mdp,
    kernel: Kernel,
    /// The sweeps' kernel: [`Kernel`] with q and p − q multiplied by γ, so a backup
    /// yields W = γ·V directly (one multiply fewer per state and lane; the goal MDPs
    /// have no reward off the goal, so nothing else scales).
    sweep_kernel: Kernel,
    params: PlanParams,
    c: f64,
    components: Vec<u32>,
    /// The batch's arrays are indexed by position in the sweep order, not by state, so
    /// a sweep streams through them and a state's neighbours (one layer nearer or
    /// farther) sit close by in memory: `w` (γ·V per lane; V itself is not stored), the
    /// successors `cnext` as byte offsets into `w` (position · [`W_BYTES`], so a sweep
    /// adds them to the base pointer with no scaling), the blocked-direction masks
    /// `cblocked` and `goal_lane` (bit l set at lane l's goal).
    w: Vec<[f64; LANES]>,
    cnext: Vec<[u32; 4]>,
    cblocked: Vec<u8>,
    goal_lane: Vec<u8>,
    order: Vec<u32>,
    /// `layer_end[d]`: the first position in `order` farther than d moves from the goals.
    layer_end: Vec<u32>,
    /// Breadth-first distance during the search, then each state's position in `order`.
    dist: Vec<u32>,
    /// Per component label: whether it is a tree and p > 1/4, so its goals are solved
    /// exactly ([`super::tree`]).
    tree_component: Vec<bool>,
    tree: TreeSolver,
    /// Whether batches whose goals all lie in tree components are solved exactly
    /// (default; off only to compare with value iteration in tests).
    pub(crate) use_trees: bool,
    /// Total sweeps over all batches solved so far.
    pub total_sweeps: u64,
    /// Batches that hit `max_sweeps` before converging.
    pub unconverged: u32,
    /// Goals solved exactly on a tree component, without sweeps.
    pub tree_goals: u64,
    /// State positions swept over all batches (the sweeps' work).
    pub positions_swept: u64,
    /// [`TRAIL_MARGIN`]; `usize::MAX` keeps every sweep from the goals (tests).
    pub(crate) trail_margin: usize,
    /// The over-relaxation factor of the first phase of every batch's sweeps (1: plain
    /// sweeps only, always with `over_relax: false`); NaN until the first batch that
    /// needs value iteration computes it ([`GoalPlanner::relaxation`]). Tests set it.
    pub(crate) omega: f64,
    /// Batches whose over-relaxed phase ran away (values out of range) and were solved
    /// again from zero with plain sweeps.
    pub relax_restarts: u32,
    /// Batches whose over-relaxed phase ran out of its sweep budget (then plain sweeps
    /// from the values it reached, or from zero if they were out of range).
    pub relax_timeouts: u32,
}

impl<'a> GoalPlanner<'a> {
    pub fn new(mdp: &'a Mdp, c: f64, params: PlanParams) -> Result<Self> {
        params.validate()?;
        check_f64(
            "c",
            c,
            c > 0.0 && c <= crate::mdp::MAX_REWARD,
            "must be in (0, 1e9]",
        )?;
        let n = mdp.n_states();
        let kernel = Kernel::new(mdp);
        let components = mdp.components();
        let tree_component = if kernel.d > 0.0 {
            tree_components(mdp, &components)
        } else {
            Vec::new()
        };
        Ok(GoalPlanner {
            mdp,
            sweep_kernel: kernel.scaled_by_gamma(),
            kernel,
            params,
            c,
            components,
            tree_component,
            tree: TreeSolver::new(n),
            use_trees: true,
            tree_goals: 0,
            positions_swept: 0,
            trail_margin: TRAIL_MARGIN,
            omega: if params.over_relax { f64::NAN } else { 1.0 },
            relax_restarts: 0,
            relax_timeouts: 0,
            w: vec![[0.0; LANES]; n + 1],
            cnext: vec![[0; 4]; n],
            cblocked: vec![0; n],
            goal_lane: vec![0; n],
            order: Vec::with_capacity(n),
            layer_end: Vec::new(),
            dist: vec![u32::MAX; n],
            total_sweeps: 0,
            unconverged: 0,
        })
    }

    /// The over-relaxation factor in use (NaN before the first batch solved by value
    /// iteration; 1: plain sweeps).
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// Whether `s` can reach `t` (and back: grid moves are symmetric).
    pub fn connected(&self, s: StateId, t: StateId) -> bool {
        self.components[s.idx()] == self.components[t.idx()]
    }

    /// Solves for up to [`LANES`] goals and writes, for goal i, each state's optimal
    /// action set into `out[i * S .. (i + 1) * S]`. States that cannot reach the goal,
    /// and the goal itself, get the empty set: they are outside the option's initiation
    /// set.
    pub fn solve_batch(&mut self, goals: &[StateId], out: &mut [ActionSet]) {
        let mdp = self.mdp;
        let n = mdp.n_states();
        let k = goals.len();
        assert!(
            (1..=LANES).contains(&k) && out.len() == k * n,
            "solve_batch: 1..=LANES goals and k·S outputs"
        );
        // Goals all on tree components: solved exactly, one by one (a batch whose
        // check fails anywhere is solved by value iteration instead, as a whole).
        let on_tree = |g: &StateId| {
            self.tree_component
                .get(self.components[g.idx()] as usize)
                .copied()
                .unwrap_or(false)
        };
        if self.use_trees && goals.iter().all(on_tree) {
            let (next, kernel, tie, c) =
                (mdp.next(), &self.kernel, self.params.tie_tolerance, self.c);
            let tree = &mut self.tree;
            let exact = goals.iter().enumerate().all(|(l, g)| {
                tree.solve(next, kernel, tie, g.idx(), c, &mut out[l * n..(l + 1) * n])
            });
            if exact {
                self.tree_goals += k as u64;
                return;
            }
        }
        if self.omega.is_nan() {
            self.omega = self.relaxation();
        }
        self.prepare(goals);
        let (sweeps, converged) = self.sweep_lanes();
        self.total_sweeps += sweeps as u64;
        if !converged {
            self.unconverged += 1;
        }
        let pos = &self.dist;
        for (l, &g) in goals.iter().enumerate() {
            let dst = &mut out[l * n..(l + 1) * n];
            dst.fill(ActionSet(0));
            let comp = self.components[g.idx()];
            for (s, out_s) in dst.iter_mut().enumerate() {
                if s == g.idx() || self.components[s] != comp {
                    continue;
                }
                // s is reachable from g, so it and its neighbours are in the order.
                let nx = mdp.next()[s];
                let ws = [
                    self.w[pos[nx[0] as usize] as usize][l],
                    self.w[pos[nx[1] as usize] as usize][l],
                    self.w[pos[nx[2] as usize] as usize][l],
                    self.w[pos[nx[3] as usize] as usize][l],
                ];
                *out_s = self.kernel.action_set(ws, self.params.tie_tolerance).0;
            }
        }
    }

    /// Sets up the batch's arrays for `goals`: their multi-source breadth-first order,
    /// the successors as offsets by position, and the values at the start of a solve.
    fn prepare(&mut self, goals: &[StateId]) {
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

    /// The over-relaxation factor ω of this planner's sweeps, from a reference solve:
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
    fn relaxation(&mut self) -> f64 {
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
        let median = *shares.select_nth_unstable_by(mid, f64::total_cmp).1;
        let omega = (RELAX_MARGIN / median).min(RELAX_MAX);
        if omega >= RELAX_MIN {
            omega
        } else {
            1.0
        }
    }

    /// Every goal's action sets (goal g's at `g·S..(g+1)·S`), solved in the canonical
    /// batches of [`LANES`] consecutive goals: the tests' reference fill.
    #[cfg(test)]
    pub(crate) fn solve_all(&mut self) -> Vec<ActionSet> {
        let n = self.mdp.n_states();
        let mut all = vec![ActionSet(0); n * n];
        let goals: Vec<StateId> = (0..n as u32).map(StateId).collect();
        for (batch, out) in goals.chunks(LANES).zip(all.chunks_mut(LANES * n)) {
            self.solve_batch(batch, out);
        }
        all
    }

    /// Gauss–Seidel sweeps over the batch, in two phases when the planner
    /// over-relaxes (ω > 1, see [`GoalPlanner::relaxation`]):
    ///
    /// 1. Over-relaxed sweeps (W′ = (1 − ω)·W + ω·backup; states holding one of the
    ///    batch's goals are updated plainly) behind a front [`RELAX_FRONT_SPEED`] layers
    ///    per sweep fast (they need fewer sweeps than a one-layer front takes to cross a
    ///    room), tested every [`TEST_EVERY`]-th sweep with the trailing edge, until one
    ///    passes the stopping rule at [`RELAX_TIGHTER`] times the tolerance; then the
    ///    values are checked to be finite and in [0, c].
    /// 2. Plain sweeps from there, behind a growing front: sweep k covers only the
    ///    states within [`FRONT_LEAD`] + [`FRONT_SPEED`]·k moves of the goals (farther
    ///    ones cannot have a useful value yet: the value wave needs sweeps to travel
    ///    out; after phase 1 the front starts at the last layer). The stopping rule is
    ///    tested only on full sweeps, and a solve stops only on a full plain sweep that
    ///    passes it: the plain rule, whatever phase 1 did.
    ///
    /// If phase 1 runs past [`RELAX_BUDGET_PER_LAYER`]·depth + [`RELAX_BUDGET`] sweeps,
    /// phase 2 starts where it is (`relax_timeouts`); if it leaves values out of range,
    /// the batch starts again from zero with plain sweeps only (`relax_restarts`).
    /// Returns (sweeps, converged).
    fn sweep_lanes(&mut self) -> (u32, bool) {
        let m = self.order.len();
        // Corridors (a breadth-first depth well beyond a room's 2·√m) take the faster
        // front: their optimal actions are right early and the values settle along
        // long paths, so covering them sooner saves sweeps.
        let depth = self.layer_end.len();
        let speed = if depth * depth > FRONT_CORRIDOR_RATIO * FRONT_CORRIDOR_RATIO * m {
            FRONT_SPEED_CORRIDORS
        } else {
            FRONT_SPEED
        };
        let max_sweeps = self.params.max_sweeps;
        let budget = RELAX_BUDGET_PER_LAYER * depth as u32 + RELAX_BUDGET;
        let mut relaxing = self.omega > 1.0;
        let mut sweeps = 0;
        // Where the plain phase's front starts: after phase 1, at the last layer.
        let mut front_from = if relaxing { depth } else { 0 };
        let mut plain_sweeps = 0;
        // The trailing edge: positions before `start` have settled (the stopping rule
        // holds there) and are left out, until a full sweep verifies the whole batch.
        let mut start = 0;
        let mut verify = false;
        loop {
            sweeps += 1;
            let end = if relaxing {
                let front = FRONT_LEAD + RELAX_FRONT_SPEED * sweeps as usize;
                self.layer_end.get(front).map_or(m, |&e| e as usize)
            } else {
                plain_sweeps += 1;
                let front = front_from + FRONT_LEAD + speed * plain_sweeps;
                self.layer_end.get(front).map_or(m, |&e| e as usize)
            };
            // The stopping rule is tested on sweeps that reach the last layer, every
            // TEST_EVERY-th one, and it stops only on a full, tested sweep: the plain
            // rule. The other sweeps skip the test's arithmetic.
            let last = sweeps >= max_sweeps;
            if verify || last {
                start = 0;
            }
            let swept_from = start;
            if end == m && (verify || last || sweeps % TEST_EVERY == 0) {
                let (converged, unsettled) = if relaxing {
                    self.sweep::<true, true>(start, end)
                } else {
                    self.sweep::<true, false>(start, end)
                };
                if converged && relaxing {
                    // Phase 2 from here, starting with a full tested sweep.
                    relaxing = false;
                    verify = !self.restart_if_out_of_range();
                    if !verify {
                        front_from = 0;
                    }
                } else {
                    if converged && start == 0 {
                        return (sweeps, true);
                    }
                    // Settled so far: verify on a full sweep next; else move the edge
                    // up to the first state not yet settled.
                    verify = converged;
                    if !converged {
                        start = self.trailing_edge(unsettled);
                    }
                }
            } else if relaxing {
                self.sweep::<false, true>(start, end);
            } else {
                self.sweep::<false, false>(start, end);
            }
            self.positions_swept += (end - swept_from) as u64;
            if last {
                return (sweeps, false);
            }
            if relaxing && sweeps >= budget {
                // Slow: plain sweeps from here (from zero if the values ran away).
                relaxing = false;
                self.relax_timeouts += 1;
                if self.restart_if_out_of_range() {
                    front_from = 0;
                }
                (start, verify) = (0, false);
            }
        }
    }

    /// At the end of an over-relaxed phase: unless every lane's W is finite and in
    /// [0, c] (the range of the exact values; a phase that ran away leaves it), resets
    /// the batch's values to the start of a solve (W = c at each lane's goal, 0
    /// elsewhere) for plain sweeps. Returns whether it did.
    fn restart_if_out_of_range(&mut self) -> bool {
        let (c, m) = (self.c, self.order.len());
        if self.w[..m]
            .iter()
            .all(|w| w.iter().all(|&x| (0.0..=c).contains(&x)))
        {
            return false;
        }
        self.relax_restarts += 1;
        for (w, &goal) in self.w[..m].iter_mut().zip(&self.goal_lane[..m]) {
            for (l, x) in w.iter_mut().enumerate() {
                *x = if goal & (1 << l) != 0 { c } else { 0.0 };
            }
        }
        true
    }

    /// The first position of the layer [`TRAIL_MARGIN`] layers inside the one holding
    /// position `p` (0 near the goals).
    fn trailing_edge(&self, p: usize) -> usize {
        let layer = self.layer_end.partition_point(|&e| e as usize <= p);
        match layer.checked_sub(self.trail_margin) {
            Some(j) if j > 0 => self.layer_end[j - 1] as usize,
            _ => 0,
        }
    }

    /// One Gauss–Seidel sweep over the positions `start..end` of the order. With `TEST`,
    /// returns whether no lane moved by more than the tolerance (the stopping rule), and
    /// the first position where one moved by more than [`TRAIL_SETTLED`] times it (the
    /// order's length if none did); without, skips that test.
    fn sweep<const TEST: bool, const RELAX: bool>(
        &mut self,
        start: usize,
        end: usize,
    ) -> (bool, usize) {
        let m = self.order.len();
        if !TEST {
            self.sweep_range::<false, false, RELAX>(start, end);
            return (false, m);
        }
        // The edge's extra test only up to the first state not yet settled (in a room
        // a few layers from `start`), the plain test after it.
        let (settled_part, unsettled) = self.sweep_range::<true, true, RELAX>(start, end);
        if unsettled == m {
            return (settled_part, m);
        }
        let (rest, _) = self.sweep_range::<true, false, RELAX>(unsettled + 1, end);
        (settled_part && rest, unsettled)
    }

    /// [`GoalPlanner::sweep`] over `start..end`; with `EDGE` it stops after the first
    /// state not yet settled and returns its position (else the order's length).
    #[inline(always)]
    fn sweep_range<const TEST: bool, const EDGE: bool, const RELAX: bool>(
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
            #[cfg(any(
                all(target_arch = "wasm32", target_feature = "simd128"),
                all(target_arch = "x86_64", target_feature = "sse2")
            ))]
            if goal == 0 && d >= 0.0 {
                // The common case in explicit two-lane SIMD: the same operations in
                // the same order as the scalar code below (Kernel::backup_masked,
                // r = 0), so the same bits. A blocked direction reads the zero entry
                // at position m: it adds +0.0 to the running sum (the same sum as
                // skipping it) and 0 to the maximum of the open directions' W, which
                // are ≥ 0 (the same maximum as the scalar code's −∞).
                use crate::simd::V2;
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

/// [`GoalPlanner`] tests its stopping rule on every TEST_EVERY-th full sweep, and the
/// sweeps in between skip the test's arithmetic (a subtraction, two absolute values, a
/// multiply, a compare and a bit mask per pair of lanes: in wasm a third of a sweep's
/// time). It may stop up to TEST_EVERY − 1 sweeps after the first sweep that passes the
/// rule, so the values are at least as converged; ≈ 2 % more sweeps, and the action sets
/// of every goal equal those of a 1e-13 solve on four rooms, open rooms and mazes up to
/// 64² (as before). Every goal of an open 64² room: 2.3 → 1.56 s in wasm.
pub const TEST_EVERY: u32 = 4;

/// See [`GoalPlanner::relaxation`]: ω = RELAX_MARGIN / median ℓ.
pub const RELAX_MARGIN: f64 = 0.95;
/// The over-relaxed phase's stopping tolerance, as a fraction of the plain rule's.
pub const RELAX_TIGHTER: f64 = 0.25;
/// The front's speed in the over-relaxed phase (layers per sweep).
pub const RELAX_FRONT_SPEED: usize = 2;
/// The largest ω used.
pub const RELAX_MAX: f64 = 1.5;
/// Below this ω, plain sweeps only.
pub const RELAX_MIN: f64 = 1.02;
/// Worlds whose largest component is smaller are solved with plain sweeps only.
pub const RELAX_MIN_STATES: usize = 400;
/// The over-relaxed phase of a batch gives up after RELAX_BUDGET_PER_LAYER·depth +
/// RELAX_BUDGET sweeps (depth: the batch's breadth-first layers).
pub const RELAX_BUDGET_PER_LAYER: u32 = 2;
/// See [`RELAX_BUDGET_PER_LAYER`].
pub const RELAX_BUDGET: u32 = 40;

/// Layers kept behind the innermost one not yet settled when the trailing edge advances
/// (see `GoalPlanner::sweep_lanes`).
pub const TRAIL_MARGIN: usize = 2;

/// A state has settled, for the trailing edge, when its last tested change was at most
/// this fraction of the stopping tolerance. At 0.1 the open 64² room got 14 action sets
/// other than a 1e-13 solve's; 0.03 and 0.01 none on any grid tested, and 0.01 costs
/// 1.4 % more state updates than 0.03 there: the tenfold margin is kept.
pub const TRAIL_SETTLED: f64 = 0.01;

/// The front of [`GoalPlanner`]'s sweeps: sweep k covers the states within
/// FRONT_LEAD + FRONT_SPEED·k moves of the batch's goals (FRONT_SPEED_CORRIDORS·k in
/// corridor-like batches).
pub const FRONT_LEAD: usize = 5;
/// See [`FRONT_LEAD`]. 1 since the trailing edge: with it a layer's work is the
/// sweeps between the front's arrival and its settling, and a front of 1 layer per
/// sweep (2 before) takes 7–9 % fewer state updates in open 32² and 64² rooms, the
/// same action sets (½ or ⅔ a layer per sweep: more).
pub const FRONT_SPEED: usize = 1;
/// The front's speed for a batch whose breadth-first depth exceeds
/// FRONT_CORRIDOR_RATIO·√(states swept) (mazes and corridors; an open room's depth is
/// about 2·√m). Measured: every goal of the 64² maze in 12 % fewer instructions
/// (cachegrind), rooms unchanged (speed 3 everywhere cost open rooms 7 % more state
/// updates).
pub const FRONT_SPEED_CORRIDORS: usize = 3;
/// See [`FRONT_SPEED_CORRIDORS`].
pub const FRONT_CORRIDOR_RATIO: usize = 3;

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops mirror the formulas in these tests
mod tests {
    use super::*;
    use crate::grid::{maze, open_room, Grid, Preset};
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

    #[test]
    fn goal_planner_agrees_with_the_task_planner_on_the_same_mdp() {
        // A goal MDP with reward c at g equals a task MDP with destination g, reward c
        // there and 0 elsewhere.
        let grid = Preset::FourRoomsPond.grid(None, 0).unwrap();
        let m = Mdp::new(&grid, Dynamics::default()).unwrap();
        let mut gp = GoalPlanner::new(&m, 50.0, PlanParams::default()).unwrap();
        let n = m.n_states();
        let goals = [StateId(0), StateId(17), StateId(60), StateId(120)];
        let mut all = vec![ActionSet(0); 4 * n];
        gp.solve_batch(&goals, &mut all);
        // It converged (a lane's goal once kept the test from ever passing: 100 000 sweeps).
        assert_eq!(gp.unconverged, 0);
        assert!(gp.total_sweeps < 200, "{} sweeps", gp.total_sweeps);
        for (i, &StateId(g)) in goals.iter().enumerate() {
            let out = &all[i * n..(i + 1) * n];
            let mut grid2 = grid.clone();
            grid2.set_destination(m.coord(StateId(g))).unwrap();
            let d2 = Dynamics {
                rewards: crate::mdp::Rewards {
                    free: 0.0,
                    pond: 0.0,
                    destination: 50.0,
                },
                ..Default::default()
            };
            let m2 = Mdp::new(&grid2, d2).unwrap();
            let plan = Planner::solve(&m2, &PlanParams::default()).unwrap();
            for s in 0..m.n_states() {
                if s as u32 == g {
                    assert!(out[s].is_empty());
                } else {
                    assert_eq!(out[s], plan.optimal[s], "goal {g} state {s}");
                }
            }
        }
    }

    #[test]
    fn goal_action_sets_equal_those_of_a_much_tighter_solve() {
        // The options' goal solves stop at 1e-8 (relative change, tested every
        // TEST_EVERY-th full sweep, behind the growing front); their action sets must be
        // those of a 1e-13 solve, which is exact up to rounding, for every goal. (Value
        // iteration throughout: the maze's goals would otherwise be solved exactly on
        // its tree, see plan::tree.)
        let worlds = [
            ("four-rooms-pond", Preset::FourRoomsPond.grid(None, 0)),
            ("open-32", open_room(32, 32)),
            ("maze-32", maze(32, 32, 1)),
            ("open-64", open_room(64, 64)),
        ];
        for (name, grid) in worlds {
            let m = Mdp::new(&grid.unwrap(), Dynamics::default()).unwrap();
            let solve = |tolerance: f64| {
                let params = PlanParams {
                    tolerance,
                    ..PlanParams::default()
                };
                let mut gp = GoalPlanner::new(&m, 50.0, params).unwrap();
                gp.use_trees = false;
                // The reference: plain sweeps (the over-relaxed phase is under test).
                if tolerance < 1e-12 {
                    gp.omega = 1.0;
                }
                let all = gp.solve_all();
                assert_eq!(gp.unconverged, 0, "{name} at {tolerance}");
                assert_eq!(gp.relax_restarts, 0, "{name} at {tolerance}");
                all
            };
            let (loose, tight) = (solve(1e-8), solve(1e-13));
            let differ = loose.iter().zip(&tight).filter(|(a, b)| a != b).count();
            assert_eq!(
                differ, 0,
                "{name}: {differ} (goal, state) action sets differ"
            );
        }
    }

    #[test]
    fn goal_solves_converge_long_before_the_sweep_limit() {
        let m = Mdp::new(
            &Preset::FourRoomsPond.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let mut gp = GoalPlanner::new(&m, 50.0, PlanParams::default()).unwrap();
        let mut out = vec![ActionSet(0); 4 * m.n_states()];
        gp.solve_batch(
            &[StateId(3), StateId(40), StateId(77), StateId(110)],
            &mut out,
        );
        assert_eq!(gp.unconverged, 0);
        assert!(gp.total_sweeps < 1000, "{} sweeps", gp.total_sweeps);
    }

    #[test]
    fn unreachable_states_are_outside_the_goal_option() {
        let m = mdp_of("G#.\n.#.\n", Dynamics::default());
        let mut gp = GoalPlanner::new(&m, 50.0, PlanParams::default()).unwrap();
        let mut out = vec![ActionSet(0); m.n_states()];
        gp.solve_batch(&[m.destination()], &mut out);
        let empty = out.iter().filter(|s| s.is_empty()).count();
        assert_eq!(empty, 3); // the goal and the two walled-off cells
    }

    #[test]
    fn the_trailing_edge_saves_work_and_changes_no_action_set() {
        // Leaving settled layers out until a full sweep verifies them: fewer state
        // updates, the same action sets as sweeping from the goals every time.
        let m = Mdp::new(&open_room(32, 32).unwrap(), Dynamics::default()).unwrap();
        let run = |margin: usize| {
            let params = PlanParams {
                tolerance: 1e-8,
                ..PlanParams::default()
            };
            let mut gp = GoalPlanner::new(&m, 50.0, params).unwrap();
            gp.trail_margin = margin;
            let all = gp.solve_all();
            assert_eq!(gp.unconverged, 0);
            (all, gp.positions_swept)
        };
        let (with, work) = run(TRAIL_MARGIN);
        let (without, full_work) = run(usize::MAX);
        assert!(with == without, "action sets differ");
        assert!(work < full_work, "{work} vs {full_work}");
    }

    /// Solves every fifth batch of goals with `a`, `b` and `tight` (all on the same MDP)
    /// and returns the largest relative errors of `a`'s and `b`'s values against
    /// `tight`'s.
    fn largest_errors<'m>(
        a: &mut GoalPlanner<'m>,
        b: &mut GoalPlanner<'m>,
        tight: &mut GoalPlanner<'m>,
    ) -> (f64, f64) {
        let n = tight.mdp.n_states();
        let mut out = vec![ActionSet(0); LANES * n];
        let (mut e_a, mut e_b) = (0.0f64, 0.0f64);
        for start in (0..n).step_by(LANES * 5) {
            let goals: Vec<StateId> = (start..(start + LANES).min(n))
                .map(|g| StateId(g as u32))
                .collect();
            let k = goals.len();
            for gp in [&mut *a, &mut *b, &mut *tight] {
                gp.solve_batch(&goals, &mut out[..k * n]);
            }
            for i in 0..tight.order.len() {
                for l in 0..k {
                    let wt = tight.w[i][l];
                    if wt > 0.0 {
                        e_a = e_a.max((a.w[i][l] - wt).abs() / wt);
                        e_b = e_b.max((b.w[i][l] - wt).abs() / wt);
                    }
                }
            }
        }
        (e_a, e_b)
    }

    #[test]
    fn the_trailing_edge_leaves_the_error_of_the_plain_rule() {
        // Skipping settled layers must not let their error grow: against a 1e-14 solve,
        // the values' largest relative error with the edge is no larger than without
        // it (up to a factor for rounding), and below the tie tolerance by far.
        let m = Mdp::new(&open_room(32, 32).unwrap(), Dynamics::default()).unwrap();
        let planner = |tolerance: f64, margin: usize| {
            let params = PlanParams {
                tolerance,
                ..PlanParams::default()
            };
            let mut gp = GoalPlanner::new(&m, 50.0, params).unwrap();
            gp.trail_margin = margin;
            gp
        };
        let mut edge = planner(1e-8, TRAIL_MARGIN);
        let mut plain = planner(1e-8, usize::MAX);
        let mut tight = planner(1e-14, usize::MAX);
        for gp in [&mut edge, &mut plain, &mut tight] {
            gp.omega = 1.0;
        }
        let (e_edge, e_plain) = largest_errors(&mut edge, &mut plain, &mut tight);
        assert!(
            e_edge <= 1.5 * e_plain && e_edge < 5e-8,
            "{e_edge:e} vs {e_plain:e}"
        );
        assert!(edge.positions_swept < plain.positions_swept);
    }

    /// Every goal's action sets at the bank's tolerance (over-relaxed as the planner
    /// chooses, or with `omega` forced) and at 1e-13 with plain sweeps, and the planner.
    fn relaxed_and_tight(
        m: &Mdp,
        omega: Option<f64>,
    ) -> (Vec<ActionSet>, Vec<ActionSet>, GoalPlanner<'_>) {
        let mut gp = GoalPlanner::new(m, 50.0, PlanParams::default()).unwrap();
        if let Some(w) = omega {
            gp.omega = w;
        }
        let relaxed = gp.solve_all();
        let mut tight = GoalPlanner::new(
            m,
            50.0,
            PlanParams {
                tolerance: 1e-13,
                ..PlanParams::default()
            },
        )
        .unwrap();
        tight.omega = 1.0;
        (relaxed, tight.solve_all(), gp)
    }

    #[test]
    fn over_relaxed_solves_give_the_action_sets_of_a_tight_plain_solve() {
        // The over-relaxation factor comes from the world (GoalPlanner::relaxation);
        // over dynamics that move it from 1.09 (p = 0.8) to 1.4 (p = 0.5), and a grid of
        // rooms, the action sets are those of a 1e-13 plain solve, no batch gives up on
        // over-relaxation, and the sweeps do less work than plain ones.
        let rooms = Preset::cross_rooms(32, false).unwrap();
        let open = open_room(24, 24).unwrap();
        for (grid, p, gamma) in [
            (&rooms, 2.0 / 3.0, 0.97),
            (&open, 0.5, 0.99),
            (&open, 0.8, 0.99),
            (&open, 0.75, 0.9),
        ] {
            let d = Dynamics {
                p_intended: p,
                gamma,
                ..Dynamics::default()
            };
            let m = Mdp::new(grid, d).unwrap();
            let (relaxed, tight, gp) = relaxed_and_tight(&m, None);
            let differ = relaxed.iter().zip(&tight).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "p {p}, γ {gamma}: ω {}", gp.omega);
            assert!(gp.omega > 1.0, "p {p}, γ {gamma}: ω {}", gp.omega);
            assert_eq!(
                (gp.relax_restarts, gp.unconverged),
                (0, 0),
                "p {p}, γ {gamma}"
            );
            let mut plain = GoalPlanner::new(&m, 50.0, PlanParams::default()).unwrap();
            plain.omega = 1.0;
            plain.solve_all();
            assert!(
                gp.positions_swept < plain.positions_swept,
                "p {p}, γ {gamma}: {} against {}",
                gp.positions_swept,
                plain.positions_swept
            );
        }
    }

    #[test]
    fn a_runaway_over_relaxation_falls_back_to_plain_sweeps() {
        // ω = 1.9 runs away in this room (ω = 40: to non-finite values at once); each
        // batch then starts again with plain sweeps and gives the tight solve's sets.
        let m = Mdp::new(&open_room(24, 24).unwrap(), Dynamics::default()).unwrap();
        for omega in [1.9, 40.0] {
            let (relaxed, tight, gp) = relaxed_and_tight(&m, Some(omega));
            assert!(gp.relax_restarts > 0, "ω {omega}");
            assert_eq!(gp.unconverged, 0);
            let differ = relaxed.iter().zip(&tight).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "ω {omega}");
        }
    }

    #[test]
    fn deterministic_moves_and_small_worlds_are_not_over_relaxed() {
        // With p = 1 a state's whole backup is the best neighbour's W, one layer nearer
        // the goals, so every share ℓ is exactly 1 and ω = RELAX_MARGIN < 1: plain.
        let open = open_room(24, 24).unwrap();
        let d = Dynamics {
            p_intended: 1.0,
            ..Dynamics::default()
        };
        let m = Mdp::new(&open, d).unwrap();
        let mut gp = GoalPlanner::new(&m, 50.0, PlanParams::default()).unwrap();
        gp.solve_batch(&[StateId(0)], &mut vec![ActionSet(0); m.n_states()]);
        assert_eq!(gp.omega(), 1.0);
        // Fewer than RELAX_MIN_STATES states: no reference solve, plain sweeps.
        let m = Mdp::new(&open_room(16, 16).unwrap(), Dynamics::default()).unwrap();
        assert!(m.n_states() < RELAX_MIN_STATES);
        let mut gp = GoalPlanner::new(&m, 50.0, PlanParams::default()).unwrap();
        gp.solve_batch(&[StateId(0)], &mut vec![ActionSet(0); m.n_states()]);
        assert_eq!(gp.omega(), 1.0);
    }

    #[test]
    fn over_relaxation_leaves_the_error_of_the_plain_rule() {
        // Against a 1e-14 plain solve, the over-relaxed values' largest relative error
        // is no larger than plain sweeps' at the same tolerance (up to a factor).
        let m = Mdp::new(&open_room(32, 32).unwrap(), Dynamics::default()).unwrap();
        let planner = |tolerance: f64, omega: Option<f64>| {
            let params = PlanParams {
                tolerance,
                ..PlanParams::default()
            };
            let mut gp = GoalPlanner::new(&m, 50.0, params).unwrap();
            if let Some(w) = omega {
                gp.omega = w;
            }
            gp
        };
        let (mut relaxed, mut plain, mut tight) = (
            planner(1e-8, None),
            planner(1e-8, Some(1.0)),
            planner(1e-14, Some(1.0)),
        );
        let (e_relaxed, e_plain) = largest_errors(&mut relaxed, &mut plain, &mut tight);
        assert!(relaxed.omega > 1.0);
        assert!(
            e_relaxed <= 1.5 * e_plain && e_relaxed < 5e-8,
            "{e_relaxed:e} vs {e_plain:e}"
        );
    }

    #[test]
    fn over_relax_false_gives_plain_sweeps_and_the_same_action_sets() {
        let m = Mdp::new(
            &Preset::cross_rooms(24, false).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let solve = |over_relax: bool| {
            let params = PlanParams {
                over_relax,
                ..PlanParams::default()
            };
            let mut gp = GoalPlanner::new(&m, 50.0, params).unwrap();
            let all = gp.solve_all();
            (all, gp.omega(), gp.positions_swept)
        };
        let ((relaxed, omega, work), (plain, plain_omega, plain_work)) =
            (solve(true), solve(false));
        assert!(omega > 1.0 && plain_omega == 1.0, "{omega} {plain_omega}");
        assert!(work < plain_work, "{work} {plain_work}");
        assert!(relaxed == plain);
    }

    #[test]
    fn over_relaxed_solves_match_a_tight_plain_solve_on_irregular_worlds() {
        // Random walls (a fifth and 30 % of the cells) and a maze with loops cut into
        // it: ω comes out between 1.02 and 1.2 on these, and the sets must still be a
        // 1e-13 plain solve's, with no guard needed.
        use crate::grid::{Cell, Coord};
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut draw = move |pct: u64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x % 100 < pct
        };
        let mut worlds = Vec::new();
        for pct in [20, 30] {
            let mut g = open_room(30, 30).unwrap();
            for r in 1..29 {
                for c in 1..29 {
                    if draw(pct) && (r, c) != (1, 1) {
                        g.set_cell(Coord::new(r, c), Cell::Wall).unwrap();
                    }
                }
            }
            worlds.push(g);
        }
        let mut g = maze(33, 33, 3).unwrap();
        for r in 1..32 {
            for c in 1..32 {
                if draw(12) {
                    g.set_cell(Coord::new(r, c), Cell::Free).unwrap();
                }
            }
        }
        worlds.push(g);
        for (i, grid) in worlds.iter().enumerate() {
            let m = Mdp::new(grid, Dynamics::default()).unwrap();
            let (relaxed, tight, gp) = relaxed_and_tight(&m, None);
            let differ = relaxed.iter().zip(&tight).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "world {i}: ω {}", gp.omega);
            assert!(gp.omega > 1.0, "world {i}: ω {}", gp.omega);
            assert_eq!(
                (gp.relax_restarts, gp.relax_timeouts, gp.unconverged),
                (0, 0, 0)
            );
        }
    }
}
