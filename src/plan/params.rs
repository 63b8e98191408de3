//! The parameters of value iteration ([`PlanParams`]): when a solve stops, which
//! actions count as tied, and whether the goal solves over-relax; their ranges and the
//! schema keys that describe them. Used by the task planner
//! ([`Planner`](super::Planner)), the goal planner ([`GoalPlanner`](super::GoalPlanner))
//! and the tree solves.

use crate::error::Result;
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
    /// Goal solves only ([`GoalPlanner`](super::GoalPlanner); the task plan is one solve
    /// and always plain): an over-relaxed first phase with ω from the world (the goal
    /// planner's `relaxation`), then plain sweeps to the plain rule. `false`: plain sweeps only.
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
