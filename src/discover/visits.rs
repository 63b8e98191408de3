//! Subgoals at the states the demonstrations visit most (Stolle & Precup 2002,
//! "Learning options in reinforcement learning", SARA, §3): the closest baseline to
//! learning options from demonstrations, since it reads the same trajectories as L.
//!
//! Computes, for every state, how often the demonstrations visit it, and takes the k
//! most visited as subgoals. O(total steps + S log S).
//!
//! Decisions the paper leaves open (docs/decisions.md):
//! - A visit is a step: a state counts once per time a trajectory acts in it, repeats
//!   included (the paper counts visits, not trajectories). The final state of each
//!   trajectory is not counted (the paper excludes the goal; a capped demonstration's
//!   last state is left out the same way, as it was never acted in).
//! - The destination is never a subgoal; ties in the count go to the lowest state id.
//! - Initiation set ([`Initiation::Precede`], the paper's rule made exact): the states
//!   that precede the subgoal's first visit in at least as many trajectories as the
//!   average over all states that precede it in any. "At least" rather than "more
//!   than": with every preceding state in one trajectory each, "more than" would leave
//!   none. The harness takes an option's initiation set to be where its policy is
//!   defined, so outside it the option terminates (β = 1), as in Sutton, Precup &
//!   Singh 1999; a noisy step out of I ends the option early. [`Initiation::Reach`]
//!   keeps the subgoal options' own rule (every state that can reach the subgoal).

use super::{top_k, Picked};
use crate::demos::Demonstration;
use crate::error::Result;
use crate::mdp::{Mdp, StateId};

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "visits",
    set: "V",
    union: "A+V",
    noun: "visit frequency",
    label: "visit frequency (Stolle & Precup 2002)",
    help: "Visit frequency (Stolle & Precup 2002): the states the demonstrations visit most.",
    set_help:
        "Options to the states the repetition's demonstrations visit most (Stolle & Precup 2002).",
    union_help: "The primitives and V.",
    build: super::Build::Demos(build),
    least_work,
};

/// The row's build: the subgoals of one repetition's demonstrations.
fn build(
    mdp: &Mdp,
    demos: &[Demonstration],
    p: &super::DiscoverParams,
    _seed: u64,
    charge: &mut super::Charge,
) -> Result<Picked> {
    let mut picked = subgoals_counted(mdp, demos, p.k as usize, p.initiation, charge)?;
    if p.precede == Precede::Start {
        // The precede sets as initiation sets: where the options start, not where
        // their policies act.
        let cut = std::mem::replace(&mut picked.initiation, vec![None; picked.subgoals.len()]);
        picked.starts = (cut.into_iter())
            .map(|c| {
                c.map(|inside| {
                    (0..inside.len() as u32)
                        .map(StateId)
                        .filter(|s| inside[s.idx()])
                        .collect()
                })
            })
            .collect();
    }
    Ok(picked)
}

/// The row's least work: the count and the ranking of the states, whatever the
/// demonstrations ([`work`] of none).
fn least_work(mdp: &Mdp, _: &super::Graph, p: &super::DiscoverParams) -> u64 {
    work(mdp.n_states(), 0, p.k as usize, Initiation::Reach)
}

/// How the subgoal options' initiation sets are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Initiation {
    /// The states that precede the subgoal in at least the average number of
    /// trajectories (Stolle & Precup 2002).
    #[default]
    Precede,
    /// Every state that can reach the subgoal (the options of H, L and R).
    Reach,
}

/// How the precede sets are used (`discover.precede`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precede {
    /// The option's policy is cut to the set: β = 1 outside it (Stolle & Precup 2002).
    #[default]
    Cut,
    /// The set is the option's initiation set alone; the option runs on wherever its
    /// policy acts ([`Picked::starts`]).
    Start,
}

/// Visits per state over the demonstrations' steps (final states excluded).
pub fn visit_counts(mdp: &Mdp, demos: &[Demonstration]) -> Vec<f64> {
    let mut count = vec![0.0; mdp.n_states()];
    for d in demos {
        for &(s, _) in &d.steps {
            count[s.idx()] += 1.0;
        }
    }
    count
}

/// The initiation set of subgoal `g` by the rule of [`Initiation::Precede`]: per state,
/// whether it is in.
pub fn precede_set(mdp: &Mdp, demos: &[Demonstration], g: StateId) -> Vec<bool> {
    let n = mdp.n_states();
    let mut times = vec![0u32; n];
    let mut seen = vec![usize::MAX; n];
    for (i, d) in demos.iter().enumerate() {
        let Some(first) = d.steps.iter().position(|&(s, _)| s == g) else {
            continue;
        };
        for &(s, _) in &d.steps[..first] {
            if seen[s.idx()] != i {
                seen[s.idx()] = i;
                times[s.idx()] += 1;
            }
        }
    }
    let (sum, states) = times
        .iter()
        .filter(|&&t| t > 0)
        .fold((0u64, 0u64), |(a, b), &t| (a + t as u64, b + 1));
    // t ≥ sum / states, in integers.
    (0..n)
        .map(|s| times[s] > 0 && (times[s] as u64) * states >= sum && s != mdp.destination().idx())
        .collect()
}

/// The `k` most visited states (never the destination) and, with
/// [`Initiation::Precede`], their initiation sets.
pub fn subgoals(
    mdp: &Mdp,
    demos: &[Demonstration],
    k: usize,
    initiation: Initiation,
) -> Result<Picked> {
    subgoals_counted(mdp, demos, k, initiation, &mut |_| Ok(()))
}

/// The work, in work units (`experiment::spec::MAX_WORK`, one unit per step read or
/// state ranked), of [`subgoals`] on `n_states` states and demonstrations of `steps`
/// steps in all: the count, the ranking, and with [`Initiation::Precede`] one pass over
/// the steps and the states per subgoal.
pub fn work(n_states: usize, steps: usize, k: usize, initiation: Initiation) -> u64 {
    let (s, n) = (steps as u64, n_states as u64);
    let per_subgoal = if initiation == Initiation::Precede {
        s + n
    } else {
        0
    };
    s + 2 * n + k as u64 * per_subgoal
}

/// [`subgoals`], charging its whole [`work`] to `charge` before doing it.
pub fn subgoals_counted(
    mdp: &Mdp,
    demos: &[Demonstration],
    k: usize,
    initiation: Initiation,
    charge: &mut dyn FnMut(u64) -> Result<()>,
) -> Result<Picked> {
    super::check_k(k)?;
    let steps = demos.iter().map(|d| d.steps.len()).sum();
    charge(work(mdp.n_states(), steps, k, initiation))?;
    let score = visit_counts(mdp, demos);
    let dest = mdp.destination();
    let visited = (0..mdp.n_states() as u32)
        .map(StateId)
        .filter(|&s| score[s.idx()] > 0.0 && s != dest);
    let goals = top_k(visited, &score, k);
    let mut picked = Picked::of(goals, score);
    if initiation == Initiation::Precede {
        picked.initiation = picked
            .subgoals
            .iter()
            .map(|&g| Some(precede_set(mdp, demos, g)))
            .collect();
    }
    Ok(picked)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::corridor;
    use super::*;
    use crate::mdp::Action;

    fn walk(states: &[u32], last: u32) -> Demonstration {
        Demonstration {
            steps: states.iter().map(|&s| (StateId(s), Action::East)).collect(),
            final_state: StateId(last),
        }
    }

    /// By hand: 0 1 2 3 4 | 2 3 4 | 3 4 3 4 (a blocked-looking repeat) → counts
    /// [1, 1, 2, 4, 4, 0]; the top 2 are 3 and 4 (equal: lowest id first), then 2.
    #[test]
    fn counts_steps_not_final_states_and_breaks_ties_by_lowest_id() {
        let m = corridor();
        let demos = [
            walk(&[0, 1, 2, 3, 4], 5),
            walk(&[2, 3, 4], 5),
            walk(&[3, 4, 3, 4], 5),
        ];
        assert_eq!(visit_counts(&m, &demos), vec![1.0, 1.0, 2.0, 4.0, 4.0, 0.0]);
        let p = subgoals(&m, &demos, 3, Initiation::Reach).unwrap();
        assert_eq!(p.subgoals, vec![StateId(3), StateId(4), StateId(2)]);
        assert!(p.initiation.iter().all(Option::is_none));
    }

    /// By hand, subgoal 3: trajectory 1 has 0 1 2 before it, trajectory 2 has 2,
    /// trajectory 3 nothing → times [1, 1, 2, 0, 0, 0], average 4/3, so I = {2}.
    #[test]
    fn initiation_set_is_the_states_preceding_in_at_least_the_average_trajectories() {
        let m = corridor();
        let demos = [
            walk(&[0, 1, 2, 3, 4], 5),
            walk(&[2, 3, 4], 5),
            walk(&[3, 4, 3, 4], 5),
        ];
        let i = precede_set(&m, &demos, StateId(3));
        assert_eq!(i, vec![false, false, true, false, false, false]);
        // All equal (one trajectory): every preceding state is in.
        let one = precede_set(&m, &demos[..1], StateId(3));
        assert_eq!(one, vec![true, true, true, false, false, false]);
    }

    #[test]
    fn no_visited_state_is_an_empty_pick_and_k_is_bounded() {
        let m = corridor();
        // Nothing visited: an empty pick (the experiment's set is empty in that run;
        // the discover stage refuses it, tests/discover.rs).
        let none = subgoals(&m, &[], 2, Initiation::Reach).unwrap();
        assert!(none.subgoals.is_empty());
        assert!(none.require("visit frequency").is_err());
        assert!(subgoals(&m, &[walk(&[4], 5)], 0, Initiation::Reach).is_err());
        assert!(subgoals(&m, &[walk(&[4], 5)], 61, Initiation::Reach).is_err());
    }
}
