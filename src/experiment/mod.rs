//! Experiments (§4 of the paper): option sets compared over many repetitions, each with
//! fresh demonstrations and freshly learned options; the paper's six setups; CSV and SVG
//! output.
//!
//! ```text
//! Experiment ─► Runner::run(reps, threads) ─► Partial (integer sums) ─┬─► Results
//!                       (slices, Web Workers) ─► Partial::merge ───────┘
//! ```

pub mod claims;
pub mod intervals;
pub mod paper;
pub mod plot;
pub mod run;
pub mod spec;
pub mod stats;
pub mod transfer;
pub mod work;

pub use run::{
    agent_seed, rep_seed, Control, RepSubgoals, Runner, Tally, WorkCounter, REPORT_STEPS,
};
pub use spec::{Experiment, Learner, MAX_REPETITIONS, MAX_WINDOW, MAX_WORK, SUMMARY_EPISODES};
pub use stats::{
    check_slice, digest_of, runs_at, slice_digest, top_subgoals, Comparison, Interval,
    IntervalMethod, Partial, PerRun, Results, RunTally, SetIntervals, SetResult, SetSums,
    SliceProblem, SliceResult, Stopped, Summary,
};
