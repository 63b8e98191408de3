//! Changepoint segmentation (issue 33 §3): Bayesian online changepoint detection
//! (Adams & MacKay 2007, "Bayesian online changepoint detection") over each
//! demonstration, with a goal-directed likelihood: within a segment the expert heads
//! for one cell g, acting Boltzmann-rationally for g's goal MDP. The ends of the
//! segments are candidate subgoals, reduced to k as L's are (§3.2, the same Δ
//! distances, DBSCAN and top-k selection: `options::learn::reduce`), so that CP and
//! L differ only in how they segment the demonstrations.
//!
//! The model, per demonstration of steps x_t = (s_t, a_t), t = 0..T:
//! - Goal hypotheses: the cells the demonstration visits (its states, the final one
//!   included), with a uniform prior. Under the waypoint expert a segment's goal is
//!   the cell it ends on, which the demonstration visits; the bound keeps the cost at
//!   O(T² · G) with G ≤ T + 1 goals per demonstration.
//! - Step likelihood: p(a | s, g) ∝ exp(β · q_g(s, a)), q_g(s, a) = 0 where a is one of
//!   the optimal actions O_g(s) of g's goal MDP (the candidate options' goal MDP, c =
//!   50, solved by the policy bank's batched solver with L's goal-plan defaults) and
//!   −1 elsewhere. The goal MDP's own values scale with the distance to g (c · γ^d),
//!   so a Boltzmann policy on them at one β would be near-uniform far from g and
//!   near-deterministic beside it; the optimality indicator is their scale-free
//!   reading. With `ties: "first"` O_g(s) is the first optimal action alone (N, S, E,
//!   W order: the action the project's expert and the waypoint expert's legs take);
//!   with `ties: "share"` every tied optimal action counts. Where O_g(s) is empty
//!   (at g itself, whose goal MDP ends there) every action has 1/4.
//! - Segments: the goal is fixed within a segment and integrated out, so a segment's
//!   predictive of its next step is the mixture Σ_g w(g) p(a | s, g), w the posterior
//!   over goals given the segment's steps so far ([`log_predictives`]).
//! - A constant hazard H: before each step but the first a new segment starts with
//!   probability H (a prior of H^b (1 − H)^(T−1−b) on a segmentation with b
//!   changepoints).
//! - The run-length recursion of Adams & MacKay ([`run_length_posterior`]: the
//!   posterior of the current segment's length given the steps so far) and its
//!   max-product form ([`map_changepoints`]: the MAP segmentation, Viterbi over run
//!   lengths; the method runs it in scaled products, [`map_changepoints_scaled`], which
//!   spares a logarithm per (start, step) pair). The changepoints are the MAP segmentation's: it reads the whole
//!   demonstration, so a switch whose first steps the old goal also explains (tied
//!   actions) is placed where the evidence after it says, not where a filtering rule
//!   (P(r_t = 0 | x_0..t) > 0.5) first notices it; and it is one consistent set of
//!   boundaries, where a thresholded smoothed marginal can give adjacent ones.
//!
//! A changepoint before step t is a boundary at state index t (the segment before it
//! ends on state t, as `Demonstration::states()` counts). Candidate subgoals: the end
//! state of every segment, the last one's (the final state) included, as L's
//! candidates include the subgoal of every demonstration's last segment. The score of
//! a state is the number of segments ending there.
//!
//! Cost: the goal solves of the visited cells (as L's, whole canonical groups), the
//! likelihood table O(T · G) and the segment predictives O(T² · G / 2) per
//! demonstration at most ([`log_predictives`] keeps the goals that agree with a
//! segment as one class and drops the others 1e-30 behind its best, far less on the
//! waypoint expert's demonstrations; [`log_predictives_plain`] is the plain mixture
//! beside it), the recursions
//! O(T²), then L's reduction. All counted in the work estimate (at the plain
//! predictives' bound) before they run. exp and ln are diverse density's own
//! ([`super::diverse_density::exp_neg`], [`super::diverse_density::ln`]), so the
//! segmentation is the same bits natively and in wasm.

use super::diverse_density::{exp_neg, ln};
use super::Picked;
use crate::demos::Demonstration;
use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::learn::{self, reduce};
use crate::options::{LearnParams, PolicyBank};
use crate::plan::{ActionSet, LANES};
use crate::schema::{Num, Shape};
use serde::{Deserialize, Serialize};

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "changepoint",
    set: "CP",
    union: "A+CP",
    noun: "changepoint segmentation",
    label: "changepoint segmentation (Adams & MacKay 2007)",
    help: "Changepoint segmentation: Bayesian online changepoint detection with a goal-directed likelihood; segment ends reduced to subgoals as L's are.",
    set_help: "Options to the segment ends of the repetition's demonstrations under Bayesian changepoint detection, clustered and ranked as L's subgoals.",
    union_help: "The primitives and CP.",
    build: super::Build::Demos(build),
    least_work,
};

/// The range of `hazard`.
pub const HAZARD: Num = Num {
    min: 0.0,
    max: 1.0,
    min_open: true,
    max_open: true,
    allowed: "must be in (0, 1)",
};
/// The range of `beta`.
pub const BETA: Num = Num {
    min: 0.0,
    max: 50.0,
    min_open: true,
    max_open: false,
    allowed: "must be in (0, 50]",
};

/// Which of a goal's tied optimal actions the likelihood counts as optimal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Ties {
    /// The first optimal action in N, S, E, W order alone (the project's experts').
    #[default]
    First,
    /// Every tied optimal action.
    Share,
}

/// The values of [`Ties`], with their help.
pub const TIES: &[(&str, &str)] = &[
    (
        "first",
        "Only the goal's first optimal action in N, S, E, W order counts as optimal, as the project's expert and the waypoint expert take it.",
    ),
    (
        "share",
        "Every tied optimal action of the goal counts as optimal, each with the same probability.",
    ),
];

crate::schema::plain_param!(Ties);
crate::de::choices!(Ties);

crate::schema::params! {
    /// The changepoint model's parameters.
    pub struct ChangepointParams {
        help: "Changepoint segmentation (Adams & MacKay 2007) with a goal-directed likelihood: the hazard, the expert's rationality and its ties.",
        errors: "changepoint.",
    }
    /// The constant hazard H: the prior probability of a changepoint before a step.
    hazard: f64 = 0.05, HAZARD.shape(),
        "Constant hazard: the prior probability that a new segment (a new goal) starts before any step but the first.";
    /// The rationality β of the Boltzmann expert.
    beta: f64 = 4.0, BETA.shape(),
        "Rationality of the Boltzmann expert: an optimal action of the segment's goal is exp(beta) times as likely as another.";
    /// Which tied optimal actions count.
    ties: Ties = Ties::First, Shape::Choice(TIES),
        "Which of the goal's tied optimal actions the likelihood counts as optimal.";
}

/// Work units per likelihood-table entry (one bank lookup and a division).
pub const TABLE_OPS_PER_UNIT: u64 = 1;
/// Segment-predictive updates (one goal of one (start, step) pair) per work unit.
pub const PREDICTIVE_OPS_PER_UNIT: u64 = 4;
/// Work units per candidate and state of the reduction's Δ shortest paths.
pub const REDUCE_UNITS_PER_CANDIDATE_STATE: u64 = 4;

/// The work of the goal solves of `goals` goals (whole canonical groups) on
/// `n_states` states, as the learner's are counted.
pub fn goal_work(goals: usize, n_states: usize) -> u64 {
    (goals as u64)
        .saturating_mul(n_states as u64)
        .saturating_mul(crate::experiment::spec::LEARNER_UNITS_PER_GOAL_STATE)
}

/// The work of one demonstration's likelihood table and recursions, `steps` steps and
/// `goals` goal hypotheses (its segment predictives are counted as they run,
/// [`log_predictives_counted`]).
pub fn segment_work(steps: usize, goals: usize) -> u64 {
    let (t, g) = (steps as u64, goals as u64);
    let pairs = t.saturating_mul(t + 1) / 2;
    t.saturating_mul(g) / TABLE_OPS_PER_UNIT + 2 * pairs
}

/// The work of `ops` goal updates of the segment predictives.
pub fn predictive_work(ops: u64) -> u64 {
    ops.div_ceil(PREDICTIVE_OPS_PER_UNIT)
}

/// The row's least work: one canonical group of goal solves (a demonstration visits
/// at least one cell).
fn least_work(mdp: &Mdp, _: &super::Graph, _: &super::DiscoverParams) -> u64 {
    let n = mdp.n_states();
    goal_work(LANES.min(n), n)
}

/// The row's build: the changepoint subgoals of one repetition's demonstrations.
fn build(
    mdp: &Mdp,
    demos: &[Demonstration],
    p: &super::DiscoverParams,
    seed: u64,
    charge: &mut super::Charge,
) -> Result<Picked> {
    let found = segment_all(mdp, demos, &p.changepoint, charge)?;
    subgoals(mdp, demos, &found, p.k as usize, seed, charge)
}

/// The learner's parameters the goal solves and the reduction use: L's defaults, with
/// `k` subgoals.
fn learn_params(k: usize) -> LearnParams {
    LearnParams {
        k,
        ..LearnParams::default()
    }
}

/// Per demonstration, its changepoints (state indices, ascending), under `params`.
/// Solves the goal MDPs of every visited cell first (charged).
pub fn segment_all(
    mdp: &Mdp,
    demos: &[Demonstration],
    params: &ChangepointParams,
    charge: &mut super::Charge,
) -> Result<Vec<Vec<usize>>> {
    params.validate()?;
    let n = mdp.n_states();
    let mut goals: Vec<StateId> = demos.iter().flat_map(|d| d.states()).collect();
    crate::sort::sort(&mut goals);
    goals.dedup();
    if goals.is_empty() {
        return Ok(vec![Vec::new(); demos.len()]);
    }
    let learn = learn_params(1);
    let mut bank = PolicyBank::new(mdp, learn.c, learn.goal_plan)?;
    let solved = (bank.missing_groups(&goals).len() * LANES).min(n);
    charge(goal_work(solved, n))?;
    bank.ensure(mdp, &goals)?;
    let mut out = Vec::with_capacity(demos.len());
    for d in demos {
        let goals = visited(d);
        charge(segment_work(d.len(), goals.len()))?;
        let table = likelihoods(&bank, d, &goals, params);
        let pred = predictives_counted(&table, goals.len(), charge)?;
        out.push(map_changepoints_scaled(&pred, params.hazard));
    }
    Ok(out)
}

/// The cells `d` visits, ascending, each once: its goal hypotheses.
pub fn visited(d: &Demonstration) -> Vec<StateId> {
    let mut g: Vec<StateId> = d.states().collect();
    crate::sort::sort(&mut g);
    g.dedup();
    g
}

/// The subgoals of segmentations `found` of `demos`: each segment's end state a
/// candidate, reduced as L's candidates (`k` of them, seeded as L's selection).
pub fn subgoals(
    mdp: &Mdp,
    demos: &[Demonstration],
    found: &[Vec<usize>],
    k: usize,
    seed: u64,
    charge: &mut super::Charge,
) -> Result<Picked> {
    let n = mdp.n_states();
    let mut score = vec![0.0; n];
    for (d, cuts) in demos.iter().zip(found) {
        if d.is_empty() {
            continue;
        }
        for &t in cuts.iter().chain(std::iter::once(&d.len())) {
            score[d.state(t).idx()] += 1.0;
        }
    }
    let candidates: Vec<StateId> = (0..n as u32)
        .map(StateId)
        .filter(|s| score[s.idx()] > 0.0)
        .collect();
    check_candidates(candidates.len())?;
    charge(
        (candidates.len() as u64)
            .saturating_mul(n as u64)
            .saturating_mul(REDUCE_UNITS_PER_CANDIDATE_STATE),
    )?;
    let chosen = if candidates.is_empty() {
        Vec::new()
    } else {
        reduce(mdp, &candidates, &learn_params(k), seed)?.chosen
    };
    let mut p = Picked::of(chosen, score);
    p.boundaries = Some(found.to_vec());
    Ok(p)
}

/// The likelihood p(a_t | s_t, g) of every step of `d` under every goal of `goals`,
/// row-major (step t's row is `[t * goals.len()..][..goals.len()]`). The bank holds
/// every goal's solve.
pub fn likelihoods(
    bank: &PolicyBank,
    d: &Demonstration,
    goals: &[StateId],
    params: &ChangepointParams,
) -> Vec<f64> {
    let e = 1.0 / exp_neg(params.beta);
    let mut out = Vec::with_capacity(d.len() * goals.len());
    for &(s, a) in &d.steps {
        for &g in goals {
            let set = bank.set(g, s).unwrap_or_default();
            out.push(step_likelihood(set, a, e, params.ties));
        }
    }
    out
}

/// p(a | s, g) of the Boltzmann expert whose goal's optimal actions at s are `set`,
/// `e` = exp(β): e / (|O| e + 4 − |O|) for an optimal action, 1 / (…) for another;
/// 1/4 each when `set` is empty.
pub fn step_likelihood(set: ActionSet, a: crate::mdp::Action, e: f64, ties: Ties) -> f64 {
    let set = match ties {
        Ties::Share => set,
        Ties::First => set
            .first()
            .map_or(ActionSet(0), |f| ActionSet(1 << f.idx())),
    };
    let o = set.len() as f64;
    let z = o * e + (4.0 - o);
    if set.contains(a) {
        e / z
    } else {
        1.0 / z
    }
}

/// The segments' log predictives: `lp[i][j - i]` = ln p(x_j | x_i..x_{j−1}), the
/// log-probability of step j in a segment that started at step i (i ≤ j < T), the goal
/// integrated out under a uniform prior: Σ_g w_i,j(g) p(x_j | g), w the posterior over
/// goals given steps i..j−1. `table` is T rows of `n_goals` step likelihoods.
///
/// The plain version, every goal at every pair: O(T² · G). [`log_predictives`] is the
/// one the method runs.
pub fn log_predictives_plain(table: &[f64], n_goals: usize) -> Vec<Vec<f64>> {
    let t_len = table.len().checked_div(n_goals).unwrap_or(0);
    let mut w = vec![0.0; n_goals];
    (0..t_len)
        .map(|i| {
            w.fill(1.0 / n_goals as f64);
            (i..t_len)
                .map(|j| {
                    let row = &table[j * n_goals..(j + 1) * n_goals];
                    let pred: f64 = w.iter().zip(row).map(|(w, p)| w * p).sum();
                    for (w, p) in w.iter_mut().zip(row) {
                        *w = *w * p / pred;
                    }
                    ln(pred)
                })
                .collect()
        })
        .collect()
}

/// A goal whose posterior weight in a segment falls below this fraction of the largest
/// is dropped from it ([`log_predictives`]).
pub const PRUNE: f64 = 1e-30;

/// [`log_predictives_plain`], fast. Two things make it so:
/// - Goals whose steps have all had their row's largest likelihood since the segment
///   began have one weight (the same product): they are one class, kept as a count and
///   a weight, and a goal leaves it at the first step it does not have that value
///   (listed per step, sorted by where its run of largest values began, so a segment
///   finds its leavers as a prefix). Under the waypoint expert with `ties: "first"` the
///   class is every goal still ahead on the path, which is most of them.
/// - A goal out of the class whose weight falls below [`PRUNE`] times the largest
///   leaves the segment for good (with β = 4, ≈ 18 steps it does not explain). While
///   it stays negligible the predictives differ from the plain ones by ≈ G · 1e-30
///   relative; a segment in which it would have recovered its weight (its first goal
///   abandoned, then its own steps) is one the MAP segmentation splits, at ≈ 69 nats
///   less than the split, so the MAP segmentation is the plain version's (tested on
///   whole demonstrations).
///
/// O(T · G log G + T² + T · G · d) for d the steps a goal lasts out of the class.
pub fn log_predictives(table: &[f64], n_goals: usize) -> Vec<Vec<f64>> {
    let p = predictives_counted(table, n_goals, &mut super::uncounted).unwrap_or_default();
    p.iter()
        .map(|r| r.iter().map(|&x| ln(x)).collect())
        .collect()
}

/// [`log_predictives`] as probabilities (not their logarithms, which the MAP
/// segmentation does without: [`map_changepoints_scaled`]), charging `charge` with the
/// work of each segment start's predictives (at most T · G goal updates each) once they
/// are computed, and stopping with its error.
///
/// [`predictives_one_by_one`] step for step, with the same floating-point operations
/// in the same order (so the same bits, tested), faster:
/// - the leavers of each step are listed in one O(G) pass (the goals kept in order of
///   where their run of largest values began: a step's leavers are the goals without
///   its largest value in that order, and they move to the end, their run beginning
///   after it), not sorted;
/// - while the class has members its weight is the largest, so the pruning bar is
///   known before a step and the update lists the goals under it as it goes (no
///   largest and smallest to track, no pass to find them);
/// - four segment starts go through each step together, their goal updates
///   interleaved, so that one segment's chain of additions (its sum in its goals'
///   order, as the reference adds them) does not wait on itself;
/// - a segment's goals and their weights are two arrays, each step's leavers one slice.
pub fn predictives_counted(
    table: &[f64],
    n_goals: usize,
    charge: &mut super::Charge,
) -> Result<Vec<Vec<f64>>> {
    let t_len = table.len().checked_div(n_goals).unwrap_or(0);
    let row = |j: usize| &table[j * n_goals..(j + 1) * n_goals];
    let leave = Leavers::of(table, n_goals);
    charge(predictive_work((t_len * n_goals) as u64))?;
    let mut lp = Vec::with_capacity(t_len);
    let mut segs: [Segment; AT_ONCE] = Default::default();
    // The starts AT_ONCE at a time, i0.., each step of theirs in one pass: their goal
    // updates interleaved (each segment's own sum still in its goals' order), so that
    // one sum's chain of additions waits less for the one before.
    for i0 in (0..t_len).step_by(AT_ONCE) {
        let n = AT_ONCE.min(t_len - i0);
        let mut ops = [0u64; AT_ONCE];
        let mut out: [Vec<f64>; AT_ONCE] = Default::default();
        for (s, seg) in segs.iter_mut().enumerate().take(n) {
            seg.start(n_goals);
            out[s] = Vec::with_capacity(t_len - i0 - s);
        }
        for j in i0..t_len {
            let leaving: [&[u32]; AT_ONCE] = std::array::from_fn(|s| leave.from(j, i0 + s));
            // The starts begun by step j.
            let begun = n.min(j + 1 - i0);
            for s in 0..begun {
                ops[s] += (segs[s].goals.len() + 1 + leaving[s].len()) as u64;
            }
            let (r, top) = (row(j), leave.top[j]);
            for s in 0..begun {
                segs[s].prepare(leaving[s].len(), top);
            }
            if begun == AT_ONCE {
                let sums = Segment::update_all(&mut segs, r);
                for (s, seg) in segs.iter_mut().enumerate() {
                    out[s].push(seg.finish(r, leaving[s], top, sums[s].0, sums[s].1));
                }
            } else {
                // The block's first steps (its later starts not begun) and a short last
                // block: one at a time.
                for s in 0..begun {
                    let seg = &mut segs[s];
                    let (sum, most) = if seg.exact {
                        seg.update::<false>(r)
                    } else {
                        seg.update::<true>(r)
                    };
                    out[s].push(seg.finish(r, leaving[s], top, sum, most));
                }
            }
        }
        for s in 0..n {
            charge(predictive_work(ops[s]))?;
        }
        lp.extend(out.into_iter().take(n));
    }
    Ok(lp)
}

/// How many segment starts [`predictives_counted`] steps through at once.
const AT_ONCE: usize = 4;

/// Per step of a likelihood table: its largest likelihood, and the goals without it
/// (the class's leavers) in order of the step their run of largest values began,
/// then of goal.
struct Leavers {
    /// Step j's largest likelihood.
    top: Vec<f64>,
    /// Step j's leavers are `goal[at[j]..at[j + 1]]`, their runs' first steps `began[..]`.
    at: Vec<usize>,
    goal: Vec<u32>,
    began: Vec<u32>,
}

impl Leavers {
    fn of(table: &[f64], n_goals: usize) -> Leavers {
        let t_len = table.len().checked_div(n_goals).unwrap_or(0);
        let mut l = Leavers {
            top: Vec::with_capacity(t_len),
            at: Vec::with_capacity(t_len + 1),
            goal: Vec::new(),
            began: Vec::new(),
        };
        l.at.push(0);
        // The goals by (the step their run began, goal); each run began at step 0.
        let mut order: Vec<u32> = (0..n_goals as u32).collect();
        let mut began = vec![0u32; n_goals];
        let (mut stay, mut go) = (Vec::with_capacity(n_goals), Vec::with_capacity(n_goals));
        for j in 0..t_len {
            let r = &table[j * n_goals..(j + 1) * n_goals];
            // (A comparison: the likelihoods are numbers, and wasm's `f64::max` is a call.)
            let mut v = f64::NEG_INFINITY;
            for &p in r {
                if p > v {
                    v = p;
                }
            }
            stay.clear();
            for &g in &order {
                if r[g as usize] != v {
                    l.goal.push(g);
                    l.began.push(began[g as usize]);
                    began[g as usize] = j as u32 + 1;
                } else {
                    stay.push(g);
                }
            }
            // The leavers' runs begin after step j, after every other's: at the end, by
            // goal.
            go.clear();
            go.extend((0..n_goals as u32).filter(|&g| r[g as usize] != v));
            std::mem::swap(&mut order, &mut stay);
            order.extend_from_slice(&go);
            l.top.push(v);
            l.at.push(l.goal.len());
        }
        l
    }

    /// Step j's leavers in a segment that began at step i: those whose run of largest
    /// values began at i or before (a prefix).
    fn from(&self, j: usize, i: usize) -> &[u32] {
        let (a, b) = (self.at[j], self.at[j + 1]);
        let n = self.began[a..b].partition_point(|&s| s as usize <= i);
        &self.goal[a..a + n]
    }
}

/// The weight of a segment's class: `members` goals of weight `each`, none once it is
/// empty. (`each` goes on growing by the rescales after that and may overflow; an empty
/// class times ∞ would make the segment's total, and every predictive after it, NaN.)
#[inline]
fn class_weight(members: usize, each: f64) -> f64 {
    if members == 0 {
        0.0
    } else {
        members as f64 * each
    }
}

/// One segment's goal weights in [`predictives_counted`]: the class (`members` goals of
/// weight `each`), the goals out of it and their weights, and the total.
///
/// The class's weight is the largest while it has members: a goal out of it left with
/// a likelihood below the step's largest, and every step since multiplied its weight
/// by at most the largest, the class's (rounding is monotone, so in floating point
/// too). So while the class stays non-empty, the pruning bar (`PRUNE` times the
/// largest weight) is known before a step's goals are updated, and the update lists
/// the goals under it as it goes: no largest or smallest to track, no second pass to
/// find them. Once the class is empty the largest is tracked, and the update lists the
/// goals under `PRUNE` times the total before the step (no weight exceeds it), which
/// holds every goal under the bar.
#[derive(Default)]
struct Segment {
    members: usize,
    each: f64,
    total: f64,
    goals: Vec<u32>,
    weights: Vec<f64>,
    /// The step's bar, whether it is the pruning bar itself (the class non-empty), and
    /// the indices of the weights under it, ascending.
    bar: f64,
    exact: bool,
    low: Vec<u32>,
}

impl Segment {
    /// A segment beginning: every goal in the class, of weight 1.
    fn start(&mut self, n_goals: usize) {
        self.members = n_goals;
        self.each = 1.0;
        self.total = n_goals as f64;
        self.goals.clear();
        self.weights.clear();
    }

    /// Before a step with `leaving` class leavers whose largest likelihood is `top`:
    /// its bar.
    #[inline]
    fn prepare(&mut self, leaving: usize, top: f64) {
        self.exact = self.members > leaving;
        self.bar = if self.exact {
            self.each * top * PRUNE
        } else {
            self.total * PRUNE
        };
        self.low.clear();
    }

    /// The goal weights out of the class multiplied by the likelihoods `r` of a step:
    /// their sum in their order, and their largest if `MOST` (0 otherwise).
    #[inline]
    fn update<const MOST: bool>(&mut self, r: &[f64]) -> (f64, f64) {
        let (mut sum, mut most) = (0.0, 0.0f64);
        for (k, (&g, w)) in self.goals.iter().zip(self.weights.iter_mut()).enumerate() {
            let x = *w * r[g as usize];
            *w = x;
            sum += x;
            if MOST && x > most {
                most = x;
            }
            if x < self.bar {
                self.low.push(k as u32);
            }
        }
        (sum, most)
    }

    /// [`Segment::update`] of `AT_ONCE` segments, their goals' updates interleaved, the
    /// largest tracked unless every bar is exact.
    #[inline]
    fn update_all(segs: &mut [Segment; AT_ONCE], r: &[f64]) -> [(f64, f64); AT_ONCE] {
        if segs.iter().all(|s| s.exact) {
            Self::update_all_as::<false>(segs, r)
        } else {
            Self::update_all_as::<true>(segs, r)
        }
    }

    #[inline]
    fn update_all_as<const MOST: bool>(
        segs: &mut [Segment; AT_ONCE],
        r: &[f64],
    ) -> [(f64, f64); AT_ONCE] {
        let mut a = [(0.0, 0.0f64); AT_ONCE];
        let n = segs.iter().map(|s| s.goals.len()).min().unwrap_or(0);
        {
            let mut parts = segs
                .each_mut()
                .map(|s| (&s.goals[..n], &mut s.weights[..n], s.bar, &mut s.low));
            for k in 0..n {
                for (s, (goals, weights, bar, low)) in parts.iter_mut().enumerate() {
                    let x = weights[k] * r[goals[k] as usize];
                    weights[k] = x;
                    a[s].0 += x;
                    if MOST && x > a[s].1 {
                        a[s].1 = x;
                    }
                    if x < *bar {
                        low.push(k as u32);
                    }
                }
            }
        }
        for (s, seg) in segs.iter_mut().enumerate() {
            let seg_goals = &seg.goals[n..];
            for (k, (&g, w)) in seg_goals
                .iter()
                .zip(seg.weights[n..].iter_mut())
                .enumerate()
            {
                let x = *w * r[g as usize];
                *w = x;
                a[s].0 += x;
                if MOST && x > a[s].1 {
                    a[s].1 = x;
                }
                if x < seg.bar {
                    seg.low.push((n + k) as u32);
                }
            }
        }
        a
    }

    /// The predictive of the step whose likelihoods are `r`, whose largest is `top`
    /// and whose class leavers are `leaving`, after [`Segment::prepare`] and
    /// [`Segment::update`] gave the weights' `sum` and `most`; the weights then pruned
    /// and rescaled as [`predictives_one_by_one`]'s.
    #[inline]
    fn finish(&mut self, r: &[f64], leaving: &[u32], top: f64, sum: f64, most: f64) -> f64 {
        let (mut sum, mut most) = (sum, most);
        for &g in leaving {
            let x = self.each * r[g as usize];
            if x < self.bar {
                self.low.push(self.weights.len() as u32);
            }
            self.goals.push(g);
            self.weights.push(x);
            sum += x;
            if x > most {
                most = x;
            }
        }
        self.members -= leaving.len();
        self.each *= top;
        let class = class_weight(self.members, self.each);
        let pred = (class + sum) / self.total;
        let bar = if self.exact {
            debug_assert!(self.weights.iter().all(|&w| w <= self.each));
            self.bar
        } else {
            let bar = most * PRUNE;
            let w = &self.weights;
            self.low.retain(|&k| w[k as usize] < bar);
            bar
        };
        debug_assert_eq!(
            self.low.len(),
            self.weights.iter().filter(|&&w| w < bar).count()
        );
        // Every weight under the bar removed as one pass of swap_remove from the first
        // would (the reference's order, so the same sum): the last weight moves into
        // the place of the one removed, and is removed in turn if it is under the bar.
        let (mut lo, mut hi) = (0, self.low.len());
        while lo < hi {
            let k = self.low[lo] as usize;
            let last = self.weights.len() - 1;
            sum -= self.weights[k];
            self.goals.swap_remove(k);
            self.weights.swap_remove(k);
            if k != last && self.low[hi - 1] as usize == last {
                hi -= 1;
            } else {
                lo += 1;
            }
        }
        self.total = class + sum;
        if self.total < RESCALE_BELOW {
            self.each *= RESCALE_BY;
            for w in self.weights.iter_mut() {
                *w *= RESCALE_BY;
            }
            self.total *= RESCALE_BY;
        }
        pred
    }
}

/// [`predictives_counted`] as first written: the leavers of each step sorted, every
/// goal out of the class a (goal, weight) pair, `f64::max` and `f64::min`. The
/// reference the fast version is tested against, bit for bit.
pub fn predictives_one_by_one(
    table: &[f64],
    n_goals: usize,
    charge: &mut super::Charge,
) -> Result<Vec<Vec<f64>>> {
    let t_len = table.len().checked_div(n_goals).unwrap_or(0);
    let row = |j: usize| &table[j * n_goals..(j + 1) * n_goals];
    // Per step: its largest likelihood, and the goals without it, each with the step
    // its run of largest values began, by that step.
    let mut top = Vec::with_capacity(t_len);
    let mut leave: Vec<Vec<(u32, u32)>> = Vec::with_capacity(t_len);
    let mut began = vec![0u32; n_goals];
    for j in 0..t_len {
        let r = row(j);
        let v = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut l = Vec::new();
        for (g, &p) in r.iter().enumerate() {
            if p != v {
                l.push((began[g], g as u32));
                began[g] = j as u32 + 1;
            }
        }
        crate::sort::sort(&mut l);
        top.push(v);
        leave.push(l);
    }
    charge(predictive_work((t_len * n_goals) as u64))?;
    let mut out_of: Vec<(u32, f64)> = Vec::new();
    let mut lp = Vec::with_capacity(t_len);
    for i in 0..t_len {
        let mut ops = 0u64;
        let segment = {
            // The class: `members` goals of weight `each`; the others, `out_of`.
            let (mut members, mut each) = (n_goals, 1.0);
            out_of.clear();
            let mut total = n_goals as f64;
            (i..t_len)
                .map(|j| {
                    let r = row(j);
                    ops += out_of.len() as u64 + 1;
                    let (mut sum, mut most, mut least) = (0.0, 0.0f64, f64::INFINITY);
                    for (g, w) in out_of.iter_mut() {
                        *w *= r[*g as usize];
                        sum += *w;
                        most = most.max(*w);
                        least = least.min(*w);
                    }
                    for &(_, g) in leave[j].iter().take_while(|l| l.0 as usize <= i) {
                        let w = each * r[g as usize];
                        ops += 1;
                        out_of.push((g, w));
                        members -= 1;
                        sum += w;
                        most = most.max(w);
                        least = least.min(w);
                    }
                    each *= top[j];
                    let class = class_weight(members, each);
                    let pred = (class + sum) / total;
                    if members > 0 {
                        most = most.max(each);
                    }
                    if least < most * PRUNE {
                        let mut k = 0;
                        while k < out_of.len() {
                            if out_of[k].1 < most * PRUNE {
                                sum -= out_of[k].1;
                                out_of.swap_remove(k);
                            } else {
                                k += 1;
                            }
                        }
                    }
                    total = class + sum;
                    if total < RESCALE_BELOW {
                        // Weights only shrink (a step multiplies by ≥ e^-50 / 4): rescale
                        // before they underflow, exactly (a power of two).
                        each *= RESCALE_BY;
                        for (_, w) in out_of.iter_mut() {
                            *w *= RESCALE_BY;
                        }
                        total *= RESCALE_BY;
                    }
                    pred
                })
                .collect::<Vec<f64>>()
        };
        charge(predictive_work(ops))?;
        lp.push(segment);
    }
    Ok(lp)
}

/// When a segment's total goal weight falls below this, [`log_predictives`] rescales
/// its weights by [`RESCALE_BY`].
const RESCALE_BELOW: f64 = 1e-200;
/// 2^600, exact.
const RESCALE_BY: f64 = 4.149515568880993e180;

/// Adams & MacKay's run-length posterior: `post[t][r]` = P(r_t = r | x_0..x_t) for
/// 0 ≤ r ≤ t, r_t the number of steps of the current segment before step t (r_t = 0:
/// a segment starts at t), under hazard `h`, from the log predictives `lp`
/// ([`log_predictives`]). In the log domain, normalised at every step.
pub fn run_length_posterior(lp: &[Vec<f64>], h: f64) -> Vec<Vec<f64>> {
    let (lh, l1h) = (ln(h), ln(1.0 - h));
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(lp.len());
    let mut prev: Vec<f64> = Vec::new();
    for t in 0..lp.len() {
        let cur: Vec<f64> = if t == 0 {
            vec![0.0]
        } else {
            // ln P(r_t = r, x_t | x_0..x_{t-1}); `prev` sums to one (in probability).
            (0..=t)
                .map(|r| {
                    if r == 0 {
                        lh + lp[t][0]
                    } else {
                        l1h + prev[r - 1] + lp[t - r][r]
                    }
                })
                .collect()
        };
        let m = cur.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let z = m + ln(cur.iter().map(|x| exp_neg(m - x)).sum::<f64>());
        prev = cur.iter().map(|x| x - z).collect();
        out.push(prev.iter().map(|x| exp_neg(-x.min(0.0))).collect());
    }
    out
}

/// The changepoints of the MAP segmentation (Viterbi over run lengths, the max-product
/// form of [`run_length_posterior`]'s recursion): the steps t ≥ 1 at which a segment
/// starts, ascending. Ties go to the shortest run length.
pub fn map_changepoints(lp: &[Vec<f64>], h: f64) -> Vec<usize> {
    let t_len = lp.len();
    if t_len == 0 {
        return Vec::new();
    }
    let (lh, l1h) = (ln(h), ln(1.0 - h));
    // back[t]: the run length at t − 1 of the best path with a changepoint at t.
    let mut back = vec![0usize; t_len];
    let mut delta = vec![lp[0][0]];
    for t in 1..t_len {
        let (best, arg) = argmax(&delta);
        back[t] = arg;
        let mut next = Vec::with_capacity(t + 1);
        next.push(lh + best + lp[t][0]);
        for r in 1..=t {
            next.push(l1h + delta[r - 1] + lp[t - r][r]);
        }
        delta = next;
    }
    backtrack(&back, argmax(&delta).1)
}

/// [`map_changepoints`] from the predictives themselves (not their logarithms): the
/// same recursion in products, each step's scores divided by their largest (which
/// leaves every comparison as it is and keeps the largest at 1). Ties go to the
/// shortest run length.
pub fn map_changepoints_scaled(pred: &[Vec<f64>], h: f64) -> Vec<usize> {
    let t_len = pred.len();
    if t_len == 0 {
        return Vec::new();
    }
    let mut back = vec![0usize; t_len];
    let (mut delta, mut next) = (Vec::with_capacity(t_len), Vec::with_capacity(t_len));
    delta.push(1.0);
    // The first maximum of `delta` and its index ([`argmax`]), found as it is scaled.
    let (mut best, mut arg) = (1.0, 0);
    for t in 1..t_len {
        back[t] = arg;
        next.clear();
        let first = h * best * pred[t][0];
        next.push(first);
        let mut most = f64::NEG_INFINITY;
        if first > most {
            most = first;
        }
        for r in 1..=t {
            let x = (1.0 - h) * delta[r - 1] * pred[t - r][r];
            next.push(x);
            if x > most {
                most = x;
            }
        }
        let inv = 1.0 / most;
        (best, arg) = (f64::NEG_INFINITY, 0);
        for (r, x) in next.iter_mut().enumerate() {
            *x *= inv;
            if *x > best {
                (best, arg) = (*x, r);
            }
        }
        std::mem::swap(&mut delta, &mut next);
    }
    backtrack(&back, arg)
}

/// The changepoints of the best path ending with run length `r` at the last step,
/// from the Viterbi backpointers `back`.
fn backtrack(back: &[usize], mut r: usize) -> Vec<usize> {
    let t_len = back.len();
    let mut cuts = Vec::new();
    let mut t = t_len - 1;
    loop {
        let start = t - r;
        if start == 0 {
            break;
        }
        cuts.push(start);
        r = back[start];
        t = start - 1;
    }
    cuts.reverse();
    cuts
}

/// The first maximum of `v` and its index.
fn argmax(v: &[f64]) -> (f64, usize) {
    let mut best = (f64::NEG_INFINITY, 0);
    for (i, &x) in v.iter().enumerate() {
        if x > best.0 {
            best = (x, i);
        }
    }
    best
}

/// Refuses more candidate subgoals than L may have ([`learn::MAX_CANDIDATES`]), before
/// their distance matrix.
fn check_candidates(n: usize) -> Result<()> {
    if n <= learn::MAX_CANDIDATES {
        return Ok(());
    }
    Err(Error::too_large(
        "changepoint",
        format!("the segments end on {n} distinct cells, candidate subgoals whose distance matrix is too large"),
        format!("{} candidates", learn::MAX_CANDIDATES),
        "the number of demonstrations, or changepoint.hazard (a lower hazard gives fewer segments)",
    ))
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{corridor, demo};
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::{Action, Dynamics};

    /// By hand, on the corridor 0..5 (the only optimal action towards a goal is the
    /// move towards it; N and S bump the walls): β = ln 2, so e = 2. Goals 0 and 4,
    /// steps (2, E), (3, E), (4, W).
    /// - p(E | 2, goal 4) = 2 / (2 + 3) = 2/5; p(E | 2, goal 0) = 1/5; likewise at 3.
    /// - At 4 under goal 4 (its own goal: no optimal action) every action has 1/4;
    ///   p(W | 4, goal 0) = 2/5.
    /// - One segment from step 0: step 0's predictive (1/2)(2/5) + (1/2)(1/5) = 3/10;
    ///   the posterior is then (2/3, 1/3), so step 1's is (2/3)(2/5) + (1/3)(1/5) =
    ///   1/3, the posterior (4/5, 1/5), and step 2's (4/5)(1/4) + (1/5)(2/5) = 7/25.
    #[test]
    fn the_likelihood_and_the_predictives_by_hand() {
        let m = corridor();
        let mut bank = PolicyBank::new(&m, 50.0, LearnParams::default().goal_plan).unwrap();
        bank.ensure(&m, &[StateId(0), StateId(4)]).unwrap();
        let d = demo(
            &[(2, Action::East), (3, Action::East), (4, Action::West)],
            3,
        );
        let p = ChangepointParams {
            beta: 2f64.ln(),
            ..Default::default()
        };
        let t = likelihoods(&bank, &d, &[StateId(0), StateId(4)], &p);
        let want = [0.2, 0.4, 0.2, 0.4, 0.4, 0.25];
        for (a, b) in t.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{t:?}");
        }
        // One optimal action everywhere: sharing ties changes nothing.
        let share = ChangepointParams {
            ties: Ties::Share,
            ..p
        };
        assert_eq!(likelihoods(&bank, &d, &[StateId(0), StateId(4)], &share), t);
        let lp = log_predictives(&t, 2);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(lp[0][0].exp(), 0.3));
        assert!(close(lp[0][1].exp(), 1.0 / 3.0));
        assert!(close(lp[0][2].exp(), 7.0 / 25.0));
        // A segment from step 2 alone: (1/2)(1/4) + (1/2)(2/5) = 13/40.
        assert!(close(lp[2][0].exp(), 13.0 / 40.0));
    }

    /// A tied pair by hand: on an open 2×2 world, goal 0 (top left) from state 3
    /// (bottom right) has N and W optimal. With e = 2: shared, N and W 2/6 each, S
    /// and E 1/6; first, N 2/5 and the others 1/5.
    #[test]
    fn ties_share_or_go_to_the_first_action() {
        let m = Mdp::new(&Grid::from_ascii("..\n.G").unwrap(), Dynamics::default()).unwrap();
        let mut bank = PolicyBank::new(&m, 50.0, LearnParams::default().goal_plan).unwrap();
        bank.ensure(&m, &[StateId(0)]).unwrap();
        let set = bank.set(StateId(0), StateId(3)).unwrap();
        assert_eq!(
            set,
            ActionSet(1 << Action::North.idx() | 1 << Action::West.idx())
        );
        let p = |a, ties| step_likelihood(set, a, 2.0, ties);
        assert!((p(Action::North, Ties::Share) - 2.0 / 6.0).abs() < 1e-15);
        assert!((p(Action::West, Ties::Share) - 2.0 / 6.0).abs() < 1e-15);
        assert!((p(Action::East, Ties::Share) - 1.0 / 6.0).abs() < 1e-15);
        assert!((p(Action::North, Ties::First) - 0.4).abs() < 1e-15);
        assert!((p(Action::West, Ties::First) - 0.2).abs() < 1e-15);
        assert_eq!(
            step_likelihood(ActionSet(0), Action::West, 2.0, Ties::First),
            0.25
        );
    }

    /// The corridor walk east to 4 then back west to 1: one changepoint, where it
    /// turns (state index 2, on state 4); the ends 4 and 1 are the candidates.
    #[test]
    fn a_turn_is_a_changepoint_and_its_end_a_candidate() {
        use Action::*;
        let m = corridor();
        let d = demo(&[(2, East), (3, East), (4, West), (3, West), (2, West)], 1);
        let mut charged = 0;
        let found = segment_all(
            &m,
            std::slice::from_ref(&d),
            &Default::default(),
            &mut |u| {
                charged += u;
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(found, vec![vec![2]]);
        // The goal solves and the table, then at most every goal at every (start, step)
        // pair and the pass that lists the leavers.
        let least = goal_work(6, 6) + segment_work(5, 4);
        assert!(charged > least, "{charged}");
        assert!(
            charged <= least + predictive_work(20) + 15 * predictive_work(5),
            "{charged}"
        );
        let p = subgoals(&m, &[d], &found, 4, 0, &mut |_| Ok(())).unwrap();
        assert_eq!(p.boundaries, Some(vec![vec![2]]));
        assert_eq!(p.score, vec![0.0, 1.0, 0.0, 0.0, 1.0, 0.0]);
        let mut s = p.subgoals.clone();
        s.sort();
        assert_eq!(s, vec![StateId(1), StateId(4)]);
    }

    #[test]
    fn the_work_is_charged_before_and_a_refusal_stops_the_build() {
        let m = corridor();
        let d = demo(&[(2, Action::East), (3, Action::East)], 4);
        let refused = build(&m, &[d], &Default::default(), 0, &mut |_| {
            Err(Error::InvalidRequest("over".into()))
        });
        assert!(refused.is_err());
        let empty = build(&m, &[], &Default::default(), 0, &mut |_| Ok(())).unwrap();
        assert!(empty.subgoals.is_empty());
        assert_eq!(empty.boundaries, Some(vec![]));
    }
}
