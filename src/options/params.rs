//! The parameters of learning options from demonstrations ([`LearnParams`], §3): their
//! defaults, ranges and schema keys.

use serde::{Deserialize, Serialize};

use super::segment::{Consistency, TieBreak};
use crate::error::Result;
use crate::plan::PlanParams;
use crate::schema::{Describe, Int, Num, Shape, U32_MAX};

/// The largest k (number of learned subgoals).
pub const MAX_K: usize = 64;
/// The largest branch-and-bound node budget of the exact set mode: 10^6. A node costs
/// up to ≈ 1.1 ms on a 128×128 world with hand-drawn demonstrations (it scans every
/// candidate's coverage), so the budget bounds the search to ≈ 20 minutes there (the
/// 10^8 allowed before was ≈ 30 hours); the default, 200 000, to ≈ 4 minutes.
pub const MAX_EXACT_BUDGET: u64 = 1_000_000;
/// Which set of subgoals L is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SetMode {
    /// The union of the per-demonstration greedy segmentations (the paper).
    #[default]
    Greedy,
    /// A minimum set of subgoals rewriting every demonstration (branch and bound).
    Exact,
}

/// What DBSCAN's noise points become before the top-k selection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Noise {
    /// Each noise point is a cluster of size 1.
    #[default]
    Singletons,
    /// Noise points are never chosen.
    Drop,
}

/// The range of `c`.
pub const C: Num = Num {
    min: 0.0,
    max: crate::mdp::MAX_REWARD,
    min_open: true,
    max_open: false,
    allowed: "must be in (0, 1e9]",
};
/// The range of `exact_budget`.
pub const EXACT_BUDGET: Int = Int::worded(0, MAX_EXACT_BUDGET, "must be at most 1000000");
/// The range of `eps` (DBSCAN's own check, [`super::dbscan::check_params`], agrees).
pub const EPS: Num = Num {
    min: 0.0,
    max: f64::INFINITY,
    min_open: true,
    max_open: true,
    allowed: "must be a finite number > 0",
};
/// The range of `min_points`.
pub const MIN_POINTS: Int = Int::worded(1, U32_MAX, "must be at least 1");
/// The range of `k`.
pub const K: Int = Int::between(1, MAX_K as u64);

/// The values of [`Consistency`], with their help.
pub const CONSISTENCY: &[(&str, &str)] = &[
    (
        "tied",
        "A demonstrated action is consistent with an option where it is one of the option's tied optimal actions.",
    ),
    (
        "strict",
        "A demonstrated action is consistent with an option only where it is the option's own (first optimal) action.",
    ),
];
/// The values of [`TieBreak`], with their help.
pub const TIE_BREAK: &[(&str, &str)] = &[
    (
        "nearest",
        "The subgoal fewest moves from the segment's end state, then the lowest state id.",
    ),
    ("lowest", "The subgoal with the lowest state id."),
    (
        "random",
        "A subgoal uniformly at random, from the SEGMENT stream of the request seed.",
    ),
];
/// The values of [`SetMode`], with their help.
pub const SET_MODE: &[(&str, &str)] = &[
    (
        "greedy",
        "The union of the subgoals of every demonstration's greedy segmentation (the paper's procedure).",
    ),
    (
        "exact",
        "A minimum set of subgoals that still segments every demonstration, by branch and bound within exact_budget nodes.",
    ),
];
/// The values of [`Noise`], with their help.
pub const NOISE: &[(&str, &str)] = &[
    (
        "singletons",
        "Each noise point is a group of its own, so a lone subgoal can still be among the top k.",
    ),
    ("drop", "Noise points are never chosen."),
];

/// Checks k for the learned and the random subgoals.
pub fn check_k(k: usize) -> Result<()> {
    K.check_usize("k", k).map(|_| ())
}

crate::schema::params! {
    /// Every parameter of learning, with the documented defaults.
    pub struct LearnParams {
        help: "Learning options from demonstrations (§3): segmentation into subgoals, DBSCAN reduction and the choice of k subgoals.",
        errors: "",
    }
    /// Reward on reaching an option's subgoal (paper: 50). In (0, 1e9].
    c: f64 = 50.0, C.shape(),
        "Reward on entering the subgoal in the goal MDP each candidate option's policy solves (§3: 50).";
    consistency: Consistency = Consistency::Tied, Shape::Choice(CONSISTENCY),
        "When a demonstrated action counts as consistent with an option in the segmentation (§3.1; the paper does not say how ties count).";
    tie_break: TieBreak = TieBreak::Nearest, Shape::Choice(TIE_BREAK),
        "Which subgoal the segmentation takes among options that reach equally far along a demonstration (§3.1; the paper does not say).";
    set: SetMode = SetMode::Greedy, Shape::Choice(SET_MODE),
        "Which set of subgoals L the segmentation gives before reduction (§3.1).";
    /// Node budget of the exact set cover, 0..=1e6 (default 200 000).
    exact_budget: u64 = 200_000, EXACT_BUDGET.shape(),
        "Node budget of the branch and bound of set exact; the result says whether the set was proven minimal within it.";
    /// DBSCAN radius in Δ units (default 3: two moves with p = 2/3).
    eps: f64 = 3.0, EPS.shape(),
        "DBSCAN radius in Δ units, Δ being the shortest path over moves weighted 1/T(s, a, s′) (§3.2; 3 is two intended moves at p = 2/3).";
    /// DBSCAN core threshold, self included (default 2).
    #[serde(deserialize_with = "crate::de::u32_usize")]
    min_points: usize = 2, MIN_POINTS.shape(),
        "DBSCAN core threshold: the subgoals within eps a core point needs, itself included (§3.2).";
    noise: Noise = Noise::Singletons, Shape::Choice(NOISE),
        "What DBSCAN's noise points become before the k largest groups are chosen (§3.2; the paper does not say).";
    /// Number of learned subgoals, 1..=64 (default 4).
    #[serde(deserialize_with = "crate::de::u32_usize")]
    k: usize = 4, K.shape(),
        "Number of learned subgoals: one representative drawn from each of the k largest groups (§3.2).";
    /// Value iteration for the goal solves (default: relative tolerance 1e-8).
    goal_plan: PlanParams = PlanParams {
        tolerance: 1e-8,
        ..PlanParams::default()
    }, Shape::Object(PlanParams::NAME),
        "Value iteration of the candidate options' goal MDPs (§3), solved to a relative tolerance of 1e-8 by default.";
}

crate::schema::plain_param!(Consistency, TieBreak, SetMode, Noise);
crate::de::choices!(Consistency, TieBreak, SetMode, Noise);
