//! The policy bank: memoised optimal-action sets of the candidate options (§3).
//!
//! The paper restricts option rewards to one peak, R_o(s) = c·δ(s, g), so an option's
//! policy depends only on its subgoal g (for fixed c and transitions) and can be
//! memoised: value iteration runs once per subgoal and the result is kept. The bank
//! stores, per solved goal, the optimal-action set of every state packed two per byte
//! (a 4-bit [`ActionSet`] each): S/2 bytes per goal, 7.4 MB for all goals of a 64×64
//! room, 130 MB at 128×128.
//!
//! A bank is valid for one (transitions, γ, c, goal-plan parameters): rewards and the
//! destination do not enter the goal MDPs, so moving the destination or repainting a
//! pond as free keeps the bank (a pond is a non-wall cell either way). [`PolicyBank::fits`]
//! tells whether a bank can be reused for an MDP; the page keeps one per world handle,
//! the JSON stages build one per request.
//!
//! Goals are solved lazily, [`LANES`] at a time, in ascending state order among the
//! goals asked for. The action sets do not depend on which goals share a batch (a lane
//! may run a few sweeps past its own convergence, far below the tie tolerance; the
//! tests check the sets equal those of [`build_options`](super::build_options)).
//!
//! Goal-solve tolerance: [`LearnParams`](super::LearnParams) defaults `goal_plan` to a
//! relative tolerance of 1e-8 instead of the planner's 1e-10. On every grid measured
//! (four rooms, open rooms and mazes up to 64×64) it gives the same action sets as a
//! 1e-14 solve, with fewer sweeps.

use super::option::OptionDef;
use crate::error::Result;
use crate::mdp::{Mdp, StateId};
use crate::plan::{ActionSet, GoalPlanner, PlanParams, LANES};

/// Memoised optimal-action sets of one-subgoal MDPs.
pub struct PolicyBank {
    next: Vec<[u32; 4]>,
    p_intended: f64,
    gamma: f64,
    c: f64,
    params: PlanParams,
    /// Per goal: packed sets (state s in byte s/2, low nibble for even s), if solved.
    rows: Vec<Option<Box<[u8]>>>,
    /// Total value-iteration sweeps spent (over batches).
    pub sweeps: u64,
    /// Goals solved so far.
    pub solved: usize,
}

impl PolicyBank {
    /// An empty bank for `mdp`'s transitions, reward `c` at the subgoal and `params`
    /// for the goal solves (both checked here).
    pub fn new(mdp: &Mdp, c: f64, params: PlanParams) -> Result<PolicyBank> {
        // GoalPlanner::new validates c and params.
        GoalPlanner::new(mdp, c, params)?;
        Ok(PolicyBank {
            next: mdp.next().to_vec(),
            p_intended: mdp.dynamics().p_intended,
            gamma: mdp.gamma(),
            c,
            params,
            rows: vec![None; mdp.n_states()],
            sweeps: 0,
            solved: 0,
        })
    }

    /// Whether this bank's goal MDPs are those of `mdp` with `c` and `params`.
    pub fn fits(&self, mdp: &Mdp, c: f64, params: &PlanParams) -> bool {
        self.next == mdp.next()
            && self.p_intended == mdp.dynamics().p_intended
            && self.gamma == mdp.gamma()
            && self.c == c
            && self.params == *params
    }

    /// Solves every goal of `goals` not solved yet. `mdp` must be the bank's MDP
    /// (see [`PolicyBank::fits`]); goals must be states of it.
    pub fn ensure(&mut self, mdp: &Mdp, goals: &[StateId]) -> Result<()> {
        debug_assert!(self.fits(mdp, self.c, &self.params));
        for &g in goals {
            mdp.check_state(g.0 as i64)?;
        }
        let mut todo: Vec<StateId> = goals
            .iter()
            .copied()
            .filter(|g| self.rows[g.idx()].is_none())
            .collect();
        todo.sort_unstable();
        todo.dedup();
        if todo.is_empty() {
            return Ok(());
        }
        let n = mdp.n_states();
        let mut planner = GoalPlanner::new(mdp, self.c, self.params)?;
        let mut sets = vec![ActionSet::default(); LANES * n];
        for batch in todo.chunks(LANES) {
            let sets = &mut sets[..batch.len() * n];
            planner.solve_batch(batch, sets);
            for (i, &g) in batch.iter().enumerate() {
                let src = &sets[i * n..(i + 1) * n];
                let mut packed = vec![0u8; n.div_ceil(2)].into_boxed_slice();
                for (s, set) in src.iter().enumerate() {
                    packed[s / 2] |= set.0 << ((s & 1) * 4);
                }
                self.rows[g.idx()] = Some(packed);
            }
        }
        self.sweeps += planner.total_sweeps;
        self.solved += todo.len();
        Ok(())
    }

    /// Whether goal `g` has been solved.
    pub fn has(&self, g: StateId) -> bool {
        self.rows.get(g.idx()).is_some_and(|r| r.is_some())
    }

    /// The optimal actions at `s` for goal `g` (empty at g and where g is unreachable),
    /// or `None` when `g` has not been solved.
    #[inline]
    pub fn set(&self, g: StateId, s: StateId) -> Option<ActionSet> {
        let row = self.rows[g.idx()].as_ref()?;
        Some(ActionSet((row[s.idx() / 2] >> ((s.idx() & 1) * 4)) & 0xf))
    }

    /// Every state's optimal actions for goal `g`, if solved.
    pub fn sets(&self, g: StateId) -> Option<Vec<ActionSet>> {
        let row = self.rows[g.idx()].as_ref()?;
        Some(
            (0..self.next.len())
                .map(|s| ActionSet((row[s / 2] >> ((s & 1) * 4)) & 0xf))
                .collect(),
        )
    }

    /// The option of subgoal `g` (solving it first if needed).
    pub fn option(&mut self, mdp: &Mdp, g: StateId) -> Result<OptionDef> {
        self.ensure(mdp, &[g])?;
        let sets = self.sets(g).expect("solved just above");
        Ok(OptionDef::from_sets(mdp, g, &sets))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Preset;
    use crate::mdp::Dynamics;
    use crate::options::build_options;

    #[test]
    fn bank_sets_equal_those_of_build_options_whatever_the_batching() {
        let m = Mdp::new(
            &Preset::FourRoomsPond.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let params = PlanParams {
            tolerance: 1e-8,
            ..Default::default()
        };
        let all: Vec<StateId> = (0..m.n_states() as u32).map(StateId).collect();
        let reference = build_options(
            &m,
            &all,
            50.0,
            PlanParams {
                tolerance: 1e-14,
                ..Default::default()
            },
        )
        .unwrap();
        let mut bank = PolicyBank::new(&m, 50.0, params).unwrap();
        // An odd batching: every third goal first, then the rest.
        let thirds: Vec<StateId> = all.iter().copied().step_by(3).collect();
        bank.ensure(&m, &thirds).unwrap();
        bank.ensure(&m, &all).unwrap();
        assert_eq!(bank.solved, m.n_states());
        for o in &reference {
            let mine = bank.option(&m, o.subgoal).unwrap();
            assert_eq!(&mine, o, "goal {:?}", o.subgoal);
        }
    }

    #[test]
    fn a_bank_fits_only_its_own_transitions_and_parameters() {
        let g = Preset::FourRoomsWall.grid(None, 0).unwrap();
        let m = Mdp::new(&g, Dynamics::default()).unwrap();
        let p = PlanParams::default();
        let bank = PolicyBank::new(&m, 50.0, p).unwrap();
        assert!(bank.fits(&m, 50.0, &p));
        assert!(!bank.fits(&m, 10.0, &p));
        let m2 = Mdp::new(
            &g,
            Dynamics {
                p_intended: 0.9,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(!bank.fits(&m2, 50.0, &p));
        let m3 = Mdp::new(
            &Preset::FourRoomsPond.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        assert!(!bank.fits(&m3, 50.0, &p));
        assert!(PolicyBank::new(&m, 0.0, p).is_err());
    }
}
