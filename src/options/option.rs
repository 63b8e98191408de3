//! An option as the agents use it: (initiation set, policy, termination), built from a
//! subgoal by solving that subgoal's one-goal MDP (reward c on entering it, nothing
//! else; it knows the transitions only).
//!
//! Documented choices:
//! - Initiation set: every state that can reach the subgoal, except the subgoal itself
//!   and the task's destination (an option is never started where it would terminate
//!   at once).
//! - Policy: deterministic, the first optimal action in N, S, E, W order of the goal
//!   MDP (the same tie-break as the expert's). The full optimal-action sets are kept
//!   for the `tied` consistency rule and for drawing.
//! - Termination: β = 1 at the subgoal and at the destination, and (defensively) in any
//!   state outside the initiation set; β = 0 elsewhere.

use crate::error::Result;
use crate::mdp::{Action, Mdp, StateId};
use crate::plan::{ActionSet, GoalPlanner, PlanParams, LANES};

/// Marks a state outside an option's initiation set in [`OptionDef::policy`].
pub const NO_ACTION: u8 = u8::MAX;

/// One option over the task MDP.
#[derive(Clone, Debug, PartialEq)]
pub struct OptionDef {
    /// The state the option runs to, for a subgoal option (H, L, R and the subgoal
    /// methods of `discover`); None for an option defined otherwise (an eigenoption,
    /// whose termination set is where its intrinsic value runs out).
    pub subgoal: Option<StateId>,
    /// Per state: the action index (0..4) the option takes, or [`NO_ACTION`] where the
    /// option cannot be started (and terminates if it gets there).
    pub policy: Vec<u8>,
    /// Per state: the option's optimal actions (empty outside the initiation set).
    pub optimal: Vec<ActionSet>,
    /// An open-loop macro's actions in order (compression skills, `discover::bpe`):
    /// it takes the k-th at its k-th step whatever the state, and ends after the last
    /// or at the destination. Then `policy` only marks where the macro can start (its
    /// first action there) and is no Markov policy. Empty for every other option.
    pub sequence: Vec<Action>,
}

impl OptionDef {
    /// Whether the option can be started in `s`.
    #[inline]
    pub fn can_start(&self, s: StateId) -> bool {
        self.policy[s.idx()] != NO_ACTION
    }

    /// The action the option takes in `s`, if it can run there.
    #[inline]
    pub fn action(&self, s: StateId) -> Option<Action> {
        match self.policy[s.idx()] {
            NO_ACTION => None,
            a => Some(Action::ALL[a as usize]),
        }
    }

    /// β(s): 1 at the subgoal, at the destination and outside the initiation set.
    #[inline]
    pub fn terminates(&self, s: StateId) -> bool {
        self.policy[s.idx()] == NO_ACTION
    }

    /// The option from the optimal-action sets of its subgoal's MDP.
    pub fn from_sets(mdp: &Mdp, subgoal: StateId, sets: &[ActionSet]) -> OptionDef {
        let dest = mdp.destination();
        let mut optimal = sets.to_vec();
        optimal[dest.idx()] = ActionSet::default();
        optimal[subgoal.idx()] = ActionSet::default();
        let policy = optimal
            .iter()
            .map(|set| set.first().map_or(NO_ACTION, |a| a as u8))
            .collect();
        OptionDef {
            subgoal: Some(subgoal),
            policy,
            optimal,
            sequence: Vec::new(),
        }
    }

    /// The open-loop macro taking `actions` in order: it can start in every state of
    /// `mdp` but the destination, has no subgoal and no optimal actions. `actions` must
    /// not be empty.
    pub fn open_loop(mdp: &Mdp, actions: &[Action]) -> OptionDef {
        let n = mdp.n_states();
        let first = actions.first().map_or(NO_ACTION, |a| a.idx() as u8);
        let mut policy = vec![first; n];
        policy[mdp.destination().idx()] = NO_ACTION;
        OptionDef {
            subgoal: None,
            policy,
            optimal: vec![ActionSet::default(); n],
            sequence: actions.to_vec(),
        }
    }

    /// Whether the option is an open-loop macro ([`OptionDef::sequence`]).
    #[inline]
    pub fn is_macro(&self) -> bool {
        !self.sequence.is_empty()
    }
}

/// Where an option can be started: its initiation set I (Sutton, Precup & Singh 1999,
/// §2). The agents keep it apart from the policy's domain (the states where
/// [`OptionDef::policy`] has an action, where the option runs once started and where
/// intra-option updates reach it): I lies inside the domain, and by default is all of
/// it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Initiation {
    /// Wherever the option's policy has an action.
    #[default]
    Domain,
    /// These states only, ascending and distinct ([`Initiation::states`]); a point
    /// option's is one state.
    States(Vec<StateId>),
}

impl Initiation {
    /// The set of `states` (in any order, repeats dropped).
    pub fn states(mut states: Vec<StateId>) -> Initiation {
        // The crate's one sort (src/sort.rs: equal ids are indistinguishable, so the same
        // order as an unstable sort), not another compiled copy of the standard library's.
        crate::sort::sort(&mut states);
        states.dedup();
        Initiation::States(states)
    }

    /// Whether `s` is in the set, given that it is in the policy's domain.
    pub fn contains(&self, s: StateId) -> bool {
        match self {
            Initiation::Domain => true,
            Initiation::States(v) => v.binary_search(&s).is_ok(),
        }
    }

    /// Checks that every state of the set is a state of `mdp` in the domain of
    /// `option`'s policy (an option started where its policy has no action could not
    /// run), naming the first that is not.
    pub fn check(&self, mdp: &Mdp, option: &OptionDef) -> Result<()> {
        let Initiation::States(v) = self else {
            return Ok(());
        };
        for &s in v {
            mdp.check_state(s.0 as i64)?;
            if option.policy[s.idx()] == NO_ACTION {
                return Err(crate::error::Error::InvalidRequest(format!(
                    "the initiation set holds {}, where the option's policy has no action \
                     (an initiation set lies inside the policy's domain)",
                    mdp.coord(s)
                )));
            }
        }
        Ok(())
    }

    /// Whether the set is the whole domain of `option`'s policy, the destination aside
    /// (where nothing starts).
    pub fn is_domain(&self, mdp: &Mdp, option: &OptionDef) -> bool {
        let Initiation::States(v) = self else {
            return true;
        };
        let dest = mdp.destination();
        let domain = (0..option.policy.len() as u32)
            .map(StateId)
            .filter(|&s| s != dest && option.policy[s.idx()] != NO_ACTION);
        domain.eq(v.iter().copied().filter(|&s| s != dest))
    }
}

/// Builds one option per subgoal (solving the goal MDPs [`LANES`] at a time).
pub fn build_options(
    mdp: &Mdp,
    subgoals: &[StateId],
    c: f64,
    params: PlanParams,
) -> Result<Vec<OptionDef>> {
    for &g in subgoals {
        mdp.check_state(g.0 as i64)?;
    }
    let n = mdp.n_states();
    let mut planner = GoalPlanner::new(mdp, c, params)?;
    let mut out = Vec::with_capacity(subgoals.len());
    let mut sets = vec![ActionSet::default(); LANES * n];
    for batch in subgoals.chunks(LANES) {
        let sets = &mut sets[..batch.len() * n];
        planner.solve_batch(batch, sets);
        for (i, &g) in batch.iter().enumerate() {
            out.push(OptionDef::from_sets(mdp, g, &sets[i * n..(i + 1) * n]));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::FOUR_ROOMS_HALLWAYS;
    use crate::grid::{Grid, Preset};
    use crate::mdp::Dynamics;

    #[test]
    fn corridor_option_walks_to_its_subgoal_and_stops_there() {
        // One row: G . . . .; subgoal at col 3. Left of it the option goes E, right W.
        let grid = Grid::from_ascii(crate::grid::fixtures::CORRIDOR).unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let o = &build_options(&mdp, &[StateId(3)], 50.0, PlanParams::default()).unwrap()[0];
        assert_eq!(
            o.policy,
            vec![
                NO_ACTION,
                Action::East as u8,
                Action::East as u8,
                NO_ACTION,
                Action::West as u8
            ]
        );
        assert!(o.terminates(StateId(0)) && o.terminates(StateId(3)));
        assert!(o.can_start(StateId(1)) && !o.can_start(StateId(3)));
    }

    #[test]
    fn hallway_options_cover_every_state_of_the_four_rooms() {
        let grid = Preset::FourRoomsWall.grid(None, 0).unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let goals: Vec<_> = FOUR_ROOMS_HALLWAYS
            .iter()
            .map(|&c| mdp.state_at(c).unwrap())
            .collect();
        let opts = build_options(&mdp, &goals, 50.0, PlanParams::default()).unwrap();
        assert_eq!(opts.len(), 4);
        for o in &opts {
            let starts = (0..mdp.n_states())
                .filter(|&s| o.can_start(StateId(s as u32)))
                .count();
            assert_eq!(
                starts,
                mdp.n_states() - 2,
                "all but subgoal and destination"
            );
            // Following the policy deterministically (intended moves only) reaches the goal.
            let mut s = StateId(60);
            for _ in 0..100 {
                match o.action(s) {
                    Some(a) => s = mdp.step(s, a),
                    None => break,
                }
            }
            assert!(Some(s) == o.subgoal || s == mdp.destination());
        }
    }
}
