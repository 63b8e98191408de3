//! Planning by value iteration, for the task MDP (to make the expert) and for the
//! one-subgoal MDPs of the candidate options (§3: one solve per state); goals whose
//! component is a tree (a perfect maze) are solved exactly in O(S) instead (`tree`).

mod evaluate;
mod tree;
mod value_iteration;

pub use evaluate::{policy_value_exact, MAX_EXACT_STATES};
pub use value_iteration::{ActionSet, GoalPlanner, Plan, PlanParams, Planner, LANES};
