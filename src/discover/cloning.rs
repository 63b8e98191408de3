//! Behavioural cloning as one option (issue 33 §4): the baseline a reviewer asks for
//! beside any method that learns options from demonstrations. Its one option takes, in
//! each state the demonstrations act in, the action they take there most often.
//!
//! Computes, per state, how often the demonstrations take each action in it, and keeps
//! the most frequent. O(total steps + S).
//!
//! Decisions (docs/decisions.md):
//! - The vote counts steps: a state acted in twice by one demonstration votes twice
//!   (as visit frequency counts visits). A demonstration's final state casts no vote.
//! - Ties go to the lowest action index in N, S, E, W order (the expert's and the
//!   subgoal options' tie-break).
//! - Initiation set: the states some demonstration acts in, the destination excepted.
//!   The option terminates where it has no action (a state no demonstration acted in)
//!   and at the destination; it has no subgoal. A cloned policy may cycle (two states
//!   voting for each other): the agents' episode cap cuts it, as for any option.
//! - The option's optimal-action set (the `tied` consistency rule, drawing) is the
//!   voted action alone.

use super::Picked;
use crate::demos::Demonstration;
use crate::error::Result;
use crate::mdp::Mdp;
use crate::options::{OptionDef, NO_ACTION};
use crate::plan::ActionSet;

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "bc",
    set: "BC",
    union: "A+BC",
    noun: "behavioural cloning",
    label: "behavioural cloning as one option (Bain & Sammut 1995)",
    help: "Behavioural cloning: one option taking the demonstrations' most frequent action in each state they act in.",
    set_help: "One option cloned from the repetition's demonstrations: their most frequent action per state (ties: N, S, E, W order).",
    union_help: "The primitives and BC.",
    build: super::Build::Demos(build),
    least_work,
};

/// The row's build: the cloned option of one repetition's demonstrations.
fn build(
    mdp: &Mdp,
    demos: &[Demonstration],
    _: &super::DiscoverParams,
    _seed: u64,
    charge: &mut super::Charge,
) -> Result<Picked> {
    let steps = demos.iter().map(|d| d.steps.len()).sum();
    charge(work(mdp.n_states(), steps))?;
    let (option, votes) = clone_counted(mdp, demos);
    let mut p = Picked::of(Vec::new(), votes);
    p.options.extend(option);
    Ok(p)
}

/// The row's least work: the pass over the states, whatever the demonstrations.
fn least_work(mdp: &Mdp, _: &super::Graph, _: &super::DiscoverParams) -> u64 {
    work(mdp.n_states(), 0)
}

/// The work, in work units (`experiment::spec::MAX_WORK`, one per step read or state
/// voted), of [`clone`] on `n_states` states and `steps` steps in all.
pub fn work(n_states: usize, steps: usize) -> u64 {
    steps as u64 + n_states as u64
}

/// The cloned option (None when no demonstration acts anywhere but the destination).
pub fn clone(mdp: &Mdp, demos: &[Demonstration]) -> Option<OptionDef> {
    clone_counted(mdp, demos).0
}

/// The cloned option and, per state, the votes cast in it (its steps).
fn clone_counted(mdp: &Mdp, demos: &[Demonstration]) -> (Option<OptionDef>, Vec<f64>) {
    let n = mdp.n_states();
    let mut votes = vec![[0u32; 4]; n];
    for d in demos {
        for &(s, a) in &d.steps {
            votes[s.idx()][a.idx()] += 1;
        }
    }
    let dest = mdp.destination().idx();
    let mut policy = vec![NO_ACTION; n];
    let mut optimal = vec![ActionSet::default(); n];
    for (s, v) in votes.iter().enumerate() {
        if s == dest {
            continue;
        }
        // The first maximum: ties to the lowest index.
        let (best, &most) = v
            .iter()
            .enumerate()
            .fold((0, &0), |b, (a, c)| if *c > *b.1 { (a, c) } else { b });
        if most > 0 {
            policy[s] = best as u8;
            optimal[s] = ActionSet(1 << best);
        }
    }
    let total = votes.iter().map(|v| v.iter().sum::<u32>() as f64).collect();
    let any = policy.iter().any(|&a| a != NO_ACTION);
    let option = any.then_some(OptionDef {
        subgoal: None,
        policy,
        optimal,
        sequence: Vec::new(),
    });
    (option, total)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{corridor, demo};
    use super::*;
    use crate::mdp::{Action, StateId};

    /// By hand: state 1 votes E, E, W → E; state 2 votes W, E → tie, E (index 2)
    /// before W (3); state 3 votes N, S → tie, N (0); state 0 and 4 are never acted
    /// in → no action; the destination 5 has no action although a step acts there.
    #[test]
    fn majority_vote_with_ties_to_the_lowest_action_index() {
        use Action::*;
        let m = corridor();
        let demos = [
            demo(&[(1, East), (2, West), (1, East)], 2),
            demo(&[(1, West), (2, East), (3, North)], 3),
            demo(&[(3, South), (5, East)], 5),
        ];
        let o = clone(&m, &demos).unwrap();
        let n = NO_ACTION;
        assert_eq!(o.policy, vec![n, 2, 2, 0, n, n]);
        assert_eq!(o.subgoal, None);
        assert!(o.terminates(StateId(0)) && o.terminates(StateId(5)));
        assert!(o.can_start(StateId(1)) && !o.can_start(StateId(4)));
        assert_eq!(o.optimal[2], ActionSet(1 << 2));
        assert!(o.optimal[5].is_empty());
        let p = build(&m, &demos, &Default::default(), 0, &mut |_| Ok(())).unwrap();
        assert!(p.subgoals.is_empty());
        assert_eq!(p.options, vec![o]);
        assert_eq!(p.score, vec![0.0, 3.0, 2.0, 2.0, 0.0, 1.0]);
    }

    #[test]
    fn no_steps_clone_nothing_and_the_work_is_charged_first() {
        let m = corridor();
        assert!(clone(&m, &[]).is_none());
        assert!(clone(&m, &[demo(&[(5, Action::East)], 5)]).is_none());
        let p = build(&m, &[], &Default::default(), 0, &mut |_| Ok(())).unwrap();
        assert!(p.require("behavioural cloning").is_err());
        let demos = [demo(&[(1, Action::East), (2, Action::East)], 3)];
        let mut charged = Vec::new();
        build(&m, &demos, &Default::default(), 0, &mut |u| {
            charged.push(u);
            Ok(())
        })
        .unwrap();
        assert_eq!(charged, vec![work(6, 2)]);
        let refused = build(&m, &demos, &Default::default(), 0, &mut |_| {
            Err(crate::error::Error::InvalidRequest("over".into()))
        });
        assert!(refused.is_err());
    }
}
