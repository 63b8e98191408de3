//! Q-learning over options (§2.2 of the paper; Sutton, Precup & Singh 1999, §3 and §6).
//!
//! One agent learns Q(s, o) over one option set ([`Tables`]) by running episodes:
//!
//! - **Choice.** In state s the agent picks, ε-greedily, among the options that can
//!   start in s: with probability ε uniformly, otherwise greedily with ties broken
//!   uniformly at random. Draws: one unit float for the ε test, then one index for the
//!   random option or (only when the maximum is tied) for the tie.
//! - **Step.** The running option's action a in s is executed through the MDP's noise
//!   ([`sample_direction`], the demonstrations' sampler: one unit float per step),
//!   leading to s′ with reward r = R(s′) (rewards are on entering).
//! - **Intra-option updates** (switch `intra`). For every option o whose policy takes a
//!   in s — the primitive a included, exactly once —
//!   Q(s,o) ← Q(s,o) + α [r + γ U(s′,o) − Q(s,o)] with
//!   U(s′,o) = (1−β_o(s′)) Q(s′,o) + β_o(s′) max_o′ Q(s′,o′), and U = 0 at the
//!   destination. β is 0 or 1 for these options, so U is a select, not a blend.
//! - **SMDP update** (switch `smdp`). When the running option terminates in s′ after k
//!   steps from s₀ with discounted return r = Σᵢ γⁱ r_{t+i+1}:
//!   Q(s₀,o) ← Q(s₀,o) + α [r + γᵏ max_o′ Q(s′,o′) − Q(s₀,o)], the max being 0 at the
//!   destination. γᵏ is built by repeated multiplication (no `powf`). A primitive's
//!   SMDP update is the very update its intra-option update already made, so with
//!   `intra` on it is skipped: a primitive is updated once per step, not twice.
//! - **Interruption** (switch `interruption`, §2.2 last paragraph, Sutton et al. §5):
//!   a running option that would continue in s′ is terminated there when
//!   Q(s′,o) < max_o′ Q(s′,o′), the updates of the step included; it then gets its SMDP
//!   update as if it had terminated, and a new option is chosen.
//! - **Open-loop macros** (compression skills, `discover::bpe`; an option whose
//!   [`sequence`](crate::options::OptionDef::sequence) is not empty). A macro can
//!   start in every state but the destination, where Q(s, macro) is kept. Its k-th
//!   step takes the k-th action of its sequence through the MDP's noise, as every step
//!   (one unit float); a move into a wall leaves the agent in place and the macro goes
//!   on. It terminates after its last action or on reaching the destination; the
//!   episode cap cuts it without an SMDP update, as any option. It gets its SMDP
//!   update alone (γᵏ by repeated multiplication, as for every option): intra-option
//!   learning needs a Markov option (Sutton, Precup & Singh 1999, §6), and a macro's
//!   action is a function of its step count, not of the state. While it runs, the
//!   Markov options agreeing with each executed step (the primitive among them) get
//!   their intra-option updates as while any option runs. Interruption never ends a
//!   macro: it has no Markov continuation value Q(s′, macro) to compare with the
//!   maximum (docs/decisions.md).
//!
//! Choices the paper leaves open, made here:
//! - All updates of one step read Q as it was before the step (the intra-option targets
//!   and the SMDP target share one max over s′). Sequential updates would differ only
//!   when s′ = s, and only in the SMDP target.
//! - An option given an initiation set I smaller than its policy's domain
//!   ([`Tables::with_initiation`]) is chosen only in I, runs on outside it until β ends
//!   it, and its Q is kept on the whole domain: the intra-option update reaches it
//!   wherever its policy takes the executed move, inside I or not (Sutton et al. §6
//!   define π on every state and restrict the update to no I), and every max over
//!   options is over those that can start. Interruption needs an option that can start
//!   in s′. (docs/agents.md, "Initiation sets".)
//! - max over an empty set of options (a state where nothing can start, possible only in
//!   custom sets without primitives or with initiation sets) is 0.
//! - Where no option of the set can start, the agent takes one uniformly random
//!   primitive action (one draw), which is nobody's option: it updates nothing by
//!   itself, though intra-option updates still apply to options agreeing with it (none
//!   can, since none can run there). Then it chooses again.
//! - An episode starts in a uniformly random state that can reach the destination (not
//!   the destination), drawn from the agent's stream, and ends at the destination or
//!   after `cap` primitive steps. An option running when the cap hits is cut without an
//!   SMDP update (it did not terminate); its intra-option updates along the way stay.
//! - Q starts at 0 for every (s, o) and is kept in f64: the table is a few KB (L1-resident
//!   either way), f32 would save no time in this latency-bound loop, and f64 keeps the
//!   comparison with the exact option-level solution simple.
//!
//! Cost: per primitive step, one max over the options available in s′ plus one update
//! per agreeing option; per decision, one more scan of the available options.
//!
//! This file holds the agent and its public interface; the loops that run it are in
//! `fast/` (which variant runs for which set: `fast/mod.rs`), the row kernels in
//! `lanes/`, the compiled set in `tables.rs`. [`ReferenceAgent`](super::ReferenceAgent)
//! computes the same rules plainly; the tests hold the loops to it bit for bit.

use crate::mdp::sample_direction;
use crate::mdp::{Action, StateId};
use crate::options::NO_ACTION;
use crate::rng::Rng;

use super::agent::{Agent, AlignedRows, Episode};
use super::fast::choose;
use super::fast::encodings::unit_cut;
use super::lanes::{row_max, tie_mask, Kernels};
use super::params::AgentParams;
use super::tables::Tables;

/// One greedy run of a learned agent, for animation.
#[derive(Clone, Debug, PartialEq)]
pub struct Rollout {
    /// Per primitive step: the state it was taken in and the option running (`None`:
    /// the random primitive taken where no option can start).
    pub steps: Vec<(StateId, Option<usize>)>,
    pub final_state: StateId,
    pub reached: bool,
}

impl<'t> Agent<'t> {
    /// A fresh agent (Q = 0) whose draws all come from `Rng::new(seed)`.
    pub fn new(tables: &'t Tables, params: AgentParams, seed: u64) -> Agent<'t> {
        let rows = || tables.q_init.chunks_exact(tables.stride);
        let kernels = Kernels::chosen();
        Agent {
            t: tables,
            params,
            eps_cut: unit_cut(params.epsilon),
            q: AlignedRows::from(&tables.q_init[..]),
            best: rows()
                .enumerate()
                .map(|(s, r)| tables.row_max(s, r))
                .collect(),
            ties: if Self::keeps_ties(tables, &params, kernels) {
                rows().map(|r| tie_mask(r, row_max(r))).collect()
            } else {
                Vec::new()
            },
            rng: Rng::new(seed),
            kernels,
        }
    }

    pub fn tables(&self) -> &Tables {
        self.t
    }

    /// Q(s, o); −∞ where `o` cannot start in `s` (and at the destination).
    pub fn q_at(&self, s: StateId, o: usize) -> f64 {
        if self.t.init && self.t.avail_bits[s.idx()] >> o & 1 == 0 {
            return f64::NEG_INFINITY;
        }
        self.q[s.idx() * self.t.stride + o]
    }

    /// Q(s, o) wherever `o` runs in `s` (its policy has an action there and `s` is not
    /// the destination), inside its initiation set or not: intra-option updates keep it
    /// there too. −∞ elsewhere. The same as [`Agent::q_at`] where every initiation set
    /// is its policy's domain.
    pub fn q_kept(&self, s: StateId, o: usize) -> f64 {
        self.q[s.idx() * self.t.stride + o]
    }

    /// Overwrites Q(s, o) where `o` runs in `s` (tests and warm starts); elsewhere
    /// Q stays −∞ and this does nothing.
    pub fn set_q(&mut self, s: StateId, o: usize, v: f64) {
        let i = s.idx() * self.t.stride + o;
        if self.t.q_init[i] == 0.0 {
            self.q[i] = v;
            let w = self.t.stride;
            let row = &self.q[s.idx() * w..(s.idx() + 1) * w];
            let m = self.t.row_max(s.idx(), row);
            self.best[s.idx()] = m;
            if !self.ties.is_empty() {
                self.ties[s.idx()] = tie_mask(row, m);
            }
        }
    }

    /// This agent moved to the task of `t` (the goal switch of Bacon et al. 2017): the
    /// same options over another MDP, e.g. with the destination moved. It keeps its Q
    /// wherever both tables keep one (the option runs in the state under both; a slot
    /// new to `t`, such as the old destination's row, starts at 0, and −∞ stays −∞) and
    /// its stream, which goes on where it was, so the run continues draw for draw: on
    /// tables equal to its own the moved agent runs exactly as the agent would have.
    pub fn moved_to<'u>(self, t: &'u Tables) -> Agent<'u> {
        let mut moved = Agent::new(t, self.params, 0);
        let n_opt = t.n_opt.min(self.t.n_opt);
        for s in 0..t.n_states.min(self.t.n_states) {
            let s = StateId(s as u32);
            for o in 0..n_opt {
                let q = self.q_kept(s, o);
                if q.is_finite() {
                    moved.set_q(s, o, q);
                }
            }
        }
        moved.rng = self.rng;
        moved
    }

    /// One episode from a uniformly random start (one draw), learning as it goes.
    pub fn episode(&mut self) -> Episode {
        let s = self.draw_start();
        self.run(s, &mut |_| false)
    }

    /// `n` episodes, each from a uniformly random start: the same as calling
    /// [`Agent::episode`] `n` times, with `each(e, episode)` called after episode e,
    /// which stops the run early by returning false (cancellation). Returns the number
    /// of episodes run. The loop runs from one episode into the next without leaving
    /// its registers, which saves the call, the loads of its tables and a
    /// mispredicted return per episode (A∪L's episodes average 23 steps once learned).
    pub fn episodes(&mut self, n: u32, mut each: impl FnMut(u32, Episode) -> bool) -> u32 {
        if n == 0 {
            return 0;
        }
        let s = self.draw_start();
        let mut e = 0;
        self.run(s, &mut |ep| {
            let go = each(e, ep);
            e += 1;
            go && e < n
        });
        e
    }

    /// A uniformly random start (one draw).
    fn draw_start(&mut self) -> usize {
        let starts = &self.t.starts;
        starts[self.rng.below(starts.len() as u32) as usize] as usize
    }

    /// One episode from `start`, learning as it goes. Starting at the destination is an
    /// episode of 0 steps.
    pub fn episode_from(&mut self, start: StateId) -> Episode {
        if start.0 == self.t.dest {
            return Episode {
                steps: 0,
                reached: true,
            };
        }
        self.run(start.idx(), &mut |_| false)
    }

    /// The greedy option in each state (first of the tied maxima in option order), `None`
    /// at the destination and where no option can start.
    pub fn greedy(&self) -> Vec<Option<usize>> {
        let w = self.t.stride;
        (0..self.t.n_states)
            .map(|s| {
                let m = self.best[s];
                (m != f64::NEG_INFINITY).then(|| {
                    let ties = tie_mask(&self.q[s * w..(s + 1) * w], m) & self.t.avail_mask(s);
                    ties.trailing_zeros() as usize
                })
            })
            .collect()
    }

    /// Runs the greedy policy over options (random ties, no exploration, no learning;
    /// interruption as configured) from `start` for at most `max_steps` steps, with
    /// draws from `Rng::new(seed)`.
    pub fn rollout(&self, start: StateId, max_steps: u32, seed: u64) -> Rollout {
        let t = self.t;
        let q = &self.q[..];
        let mut rng = Rng::new(seed);
        let (no, w, p) = (t.n_opt, t.stride, t.p_intended);
        let mut steps = Vec::new();
        let mut s = start.idx();
        if s == t.dest as usize {
            return Rollout {
                steps,
                final_state: start,
                reached: true,
            };
        }
        let pick = |s: usize, rng: &mut Rng| {
            choose(
                t,
                t.n_prim,
                &q[s * w..(s + 1) * w],
                self.best[s],
                None,
                t.avail_mask(s),
                rng,
                0,
                s,
            )
        };
        let mut cur = pick(s, &mut rng);
        // Steps of the running option so far, for an open-loop macro's next action.
        let mut k = 0;
        while (steps.len() as u32) < max_steps {
            let seq = if cur < no { t.macro_actions(cur) } else { &[] };
            let a = if !seq.is_empty() {
                seq[k] as usize
            } else if cur < no {
                t.act[s * w + cur] as usize
            } else {
                cur - no
            };
            steps.push((StateId(s as u32), (cur < no).then_some(cur)));
            let s2 = t.next[s][sample_direction(Action::ALL[a], rng.unit(), p)] as usize;
            if s2 == t.dest as usize {
                return Rollout {
                    steps,
                    final_state: StateId(s2 as u32),
                    reached: true,
                };
            }
            k += 1;
            let mut term = if seq.is_empty() {
                cur < t.n_prim || cur >= no || t.act[s2 * w + cur] == NO_ACTION
            } else {
                k >= seq.len()
            };
            if !term && self.params.interruption && seq.is_empty() {
                term = q[s2 * w + cur] < self.best[s2];
            }
            if term {
                cur = pick(s2, &mut rng);
                k = 0;
            }
            s = s2;
        }
        Rollout {
            steps,
            final_state: StateId(s as u32),
            reached: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::{Dynamics, Mdp};
    use crate::options::build_options;
    use crate::plan::PlanParams;

    fn det(map: &str) -> Mdp {
        let grid = Grid::from_ascii(map).unwrap();
        Mdp::new(
            &grid,
            Dynamics {
                p_intended: 1.0,
                ..Default::default()
            },
        )
        .unwrap()
    }

    fn params(alpha: f64) -> AgentParams {
        AgentParams {
            alpha,
            epsilon: 0.0,
            ..Default::default()
        }
    }

    #[test]
    fn smdp_update_discounts_a_three_step_option_by_hand() {
        // G ~ . . .   states 0..5; the option to G from state 3 walks W three times:
        // rewards 0 (into 2), −10 (into the pond 1), +1000 (into G).
        let mdp = det("G~...\n#####");
        let opts = build_options(&mdp, &[StateId(0)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                intra: false,
                ..params(1.0)
            },
            1,
        );
        let ep = agent.episode_from(StateId(3));
        assert_eq!(
            ep,
            Episode {
                steps: 3,
                reached: true
            }
        );
        let g = 0.97f64;
        let expect = 0.0 + g * -10.0 + g * g * 1000.0;
        assert_eq!(agent.q_at(StateId(3), 0), expect);
        // Only the start state's value moved: SMDP updates happen at termination only.
        assert_eq!(agent.q_at(StateId(2), 0), 0.0);
        assert_eq!(agent.q_at(StateId(1), 0), 0.0);
    }

    #[test]
    fn smdp_update_bootstraps_with_gamma_to_the_k_at_a_subgoal() {
        // Options to the pond 1 and to G. From 4 the option to 1 takes 3 steps (0, 0, −10)
        // and then bootstraps on max Q(1, ·) = Q(1, →G), set beforehand to 500.
        let mdp = det("G~...\n#####");
        let opts =
            build_options(&mdp, &[StateId(1), StateId(0)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                intra: false,
                alpha: 0.5,
                ..params(1.0)
            },
            1,
        );
        agent.set_q(StateId(1), 1, 500.0);
        agent.set_q(StateId(4), 0, 1e6); // make →(0,1) the greedy choice in 4
        agent.episode_from(StateId(4));
        let g = 0.97f64;
        let target = g * g * -10.0 + g * g * g * 500.0;
        assert_eq!(agent.q_at(StateId(4), 0), 1e6 + 0.5 * (target - 1e6));
    }

    #[test]
    fn intra_option_updates_touch_exactly_the_agreeing_options() {
        // A 2×4 room; options to three subgoals plus primitives. Take one step from a
        // state and check which Q(s, ·) entries moved.
        let mdp = det("G...\n....");
        let goals = [StateId(3), StateId(7), StateId(4)];
        let opts = build_options(&mdp, &goals, 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, true, &opts).unwrap();
        let s = StateId(5); // (1,1)
        for a in 0..4 {
            let mut agent = Agent::new(
                &t,
                AgentParams {
                    smdp: false,
                    ..params(0.5)
                },
                3,
            );
            for o in 0..t.n_options() {
                for st in 0..mdp.n_states() {
                    agent.set_q(StateId(st as u32), o, 1.0 + o as f64);
                }
            }
            // Make primitive a the greedy choice at s; run a single step by capping.
            agent.set_q(s, a, 100.0);
            agent.params.cap = 1;
            let before = agent.clone();
            agent.episode_from(s);
            let moved: Vec<usize> = (0..t.n_options())
                .filter(|&o| agent.q_at(s, o) != before.q_at(s, o))
                .collect();
            let expect: Vec<usize> = (0..t.n_options())
                .filter(|&o| t.action(s, o) == Some(a))
                .collect();
            assert_eq!(moved, expect, "action {a}");
            assert!(expect.len() >= 2 || a == 0 || a == 1, "{expect:?}");
            // No other state's row changed.
            for st in (0..mdp.n_states()).filter(|&st| st != s.idx()) {
                for o in 0..t.n_options() {
                    let st = StateId(st as u32);
                    assert_eq!(agent.q_at(st, o).to_bits(), before.q_at(st, o).to_bits());
                }
            }
        }
    }

    #[test]
    fn a_primitive_is_updated_once_per_step() {
        // One step E from (0,1) in "G..": target r + γ max Q(s′) = 0 + γ·0, from Q = 8.
        let mdp = det("G..\n###");
        let t = Tables::new(&mdp, true, &[]).unwrap();
        for (smdp, intra) in [(true, true), (false, true), (true, false)] {
            let mut agent = Agent::new(
                &t,
                AgentParams {
                    smdp,
                    intra,
                    cap: 1,
                    ..params(0.5)
                },
                1,
            );
            agent.set_q(StateId(1), Action::East.idx(), 8.0);
            agent.episode_from(StateId(1));
            assert_eq!(
                agent.q_at(StateId(1), Action::East.idx()),
                4.0,
                "{smdp} {intra}"
            );
        }
    }

    #[test]
    fn where_no_option_can_start_a_random_primitive_is_taken() {
        // The only option's subgoal is state 1, next to G; in state 1 nothing can start,
        // so the agent moves at random there and reaches G with probability 1/4 per try.
        let mdp = det("G...\n####");
        let opts = build_options(&mdp, &[StateId(1)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        assert!(t.available(StateId(1)).is_empty());
        let mut agent = Agent::new(&t, params(0.1), 9);
        for _ in 0..20 {
            assert!(agent.episode().reached);
        }
        // With the subgoal at 2 the option pulls the agent back from 1 every time: G is
        // never reached and the cap ends every episode (no hang).
        let opts = build_options(&mdp, &[StateId(2)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                cap: 500,
                ..params(0.1)
            },
            9,
        );
        assert_eq!(
            agent.episode_from(StateId(3)),
            Episode {
                steps: 500,
                reached: false
            }
        );
    }

    /// FNV-1a over 64-bit words.
    fn fnv(h: &mut u64, x: u64) {
        for b in x.to_le_bytes() {
            *h = (*h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }

    /// Hash of every episode's length and end, the final Q table's bits, the greedy
    /// policy and a few rollouts, over option sets of every row width the loop
    /// specialises (4, 8, the generic path) and every switch combination.
    fn golden_hash() -> u64 {
        use crate::grid::{Preset, FOUR_ROOMS_HALLWAYS};
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut strides = Vec::new();
        for p_intended in [Dynamics::default().p_intended, 1.0] {
            let mdp = Mdp::new(
                &Preset::FourRoomsPond.grid(None, 0).unwrap(),
                Dynamics {
                    p_intended,
                    ..Default::default()
                },
            )
            .unwrap();
            let hall: Vec<StateId> = FOUR_ROOMS_HALLWAYS
                .iter()
                .map(|&c| mdp.state_at(c).unwrap())
                .collect();
            let l = [hall[0], hall[1], mdp.destination()];
            let wide: Vec<StateId> = (0..mdp.n_states() as u32)
                .step_by(7)
                .take(13)
                .map(StateId)
                .collect();
            let pp = PlanParams::default();
            let sets: Vec<(bool, Vec<StateId>, u32)> = vec![
                (true, vec![], 3000),
                (true, hall.clone(), 3000),
                (false, hall.clone(), 300),
                (true, l.to_vec(), 3000),
                (true, wide, 1000),
            ];
            for (prim, goals, episodes) in sets {
                let opts = build_options(&mdp, &goals, 50.0, pp).unwrap();
                let t = Tables::new(&mdp, prim, &opts).unwrap();
                strides.push(t.stride);
                for (smdp, intra, interruption, alpha, epsilon) in [
                    (true, true, false, 0.1, 0.1),
                    (true, false, false, 0.1, 0.1),
                    (false, true, false, 0.1, 0.1),
                    (true, true, true, 0.1, 0.1),
                    (true, false, true, 0.5, 0.3),
                    (false, true, true, 1.0, 0.0),
                ] {
                    let params = AgentParams {
                        alpha,
                        epsilon,
                        smdp,
                        intra,
                        interruption,
                        cap: 2000,
                        episodes,
                    };
                    let mut agent = Agent::new(&t, params, 1234);
                    for _ in 0..episodes {
                        let ep = agent.episode();
                        fnv(&mut h, ep.steps as u64 | (ep.reached as u64) << 32);
                    }
                    for &v in agent.q.iter() {
                        fnv(&mut h, v.to_bits());
                    }
                    for g in agent.greedy() {
                        fnv(&mut h, g.map_or(u64::MAX, |o| o as u64));
                    }
                    for seed in 0..3 {
                        let r = agent.rollout(StateId(t.starts[seed as usize * 5]), 300, seed);
                        fnv(&mut h, r.final_state.0 as u64 | (r.reached as u64) << 32);
                        for (s, o) in r.steps {
                            fnv(&mut h, s.0 as u64 | (o.map_or(99, |o| o as u64) << 32));
                        }
                    }
                }
            }
        }
        assert!(
            [4, 8, 20].iter().all(|w| strides.contains(w)),
            "{strides:?}"
        );
        h
    }

    // Also under Node (the wasm build's SIMD kernels): `cargo test --release --target
    // wasm32-unknown-unknown --lib bit_identical`.
    #[cfg_attr(not(target_arch = "wasm32"), test)]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn results_are_bit_identical_to_the_golden_hash() {
        // A regression check: the hash of the loop as it stood before its performance
        // work (commit b78c4c7), which every change since reproduces bit for bit,
        // natively and in wasm. The proof that each loop variant computes the rules is
        // `reference/tests.rs`, against `ReferenceAgent`; the tests above and in
        // tests/agents.rs check the rules against hand computations and the exact
        // option-level optimum.
        assert_eq!(golden_hash(), 5638044557291864572);
    }

    #[test]
    fn a_run_of_episodes_is_that_many_single_episodes() {
        use crate::grid::{Preset, FOUR_ROOMS_HALLWAYS};
        let mdp = Mdp::new(
            &Preset::FourRoomsPond.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let hall: Vec<StateId> = FOUR_ROOMS_HALLWAYS
            .iter()
            .map(|&c| mdp.state_at(c).unwrap())
            .collect();
        let wide: Vec<StateId> = (0..mdp.n_states() as u32).step_by(9).map(StateId).collect();
        let pp = PlanParams::default();
        // Every loop `run` dispatches to: A, H alone (succ), rows of 8 fixed and not
        // (interruption), rows of 12 and more.
        for (prim, goals, interruption) in [
            (true, vec![], false),
            (false, hall.clone(), false),
            (true, hall.clone(), false),
            (true, hall.clone(), true),
            (true, wide, false),
        ] {
            let opts = build_options(&mdp, &goals, 50.0, pp).unwrap();
            let t = Tables::new(&mdp, prim, &opts).unwrap();
            let params = AgentParams {
                interruption,
                cap: 3000,
                ..AgentParams::default()
            };
            let q_bits = |a: &Agent| a.q.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            let mut one = Agent::new(&t, params, 77);
            let singles: Vec<Episode> = (0..200).map(|_| one.episode()).collect();
            let mut run = Agent::new(&t, params, 77);
            let mut seen = Vec::new();
            let n = run.episodes(200, |e, ep| {
                assert_eq!(e as usize, seen.len());
                seen.push(ep);
                true
            });
            assert_eq!((n, &seen), (200, &singles), "stride {}", t.stride);
            assert_eq!(q_bits(&run), q_bits(&one));
            // The generator continues where the singles left it.
            assert_eq!(run.episode(), one.episode());
            // Stopped early by `each`: exactly the episodes run so far.
            let mut stopped = Agent::new(&t, params, 77);
            let n = stopped.episodes(200, |e, _| e < 36);
            let mut again = Agent::new(&t, params, 77);
            (0..37).for_each(|_| _ = again.episode());
            assert_eq!(n, 37);
            assert_eq!(q_bits(&stopped), q_bits(&again));
            assert_eq!(stopped.episodes(0, |_, _| true), 0);
            assert_eq!(stopped.episode(), again.episode());
            // Moved to tables equal to its own (a switch to the same destination), an
            // agent runs on exactly as it would have: its Q and its stream go with it.
            let (mut stay, mut go) = (Agent::new(&t, params, 5), Agent::new(&t, params, 5));
            stay.episodes(40, |_, _| true);
            go.episodes(40, |_, _| true);
            let same = t.clone();
            let mut go = go.moved_to(&same);
            let (a, b): (Vec<Episode>, Vec<Episode>) =
                (0..60).map(|_| (stay.episode(), go.episode())).unzip();
            assert_eq!(a, b, "stride {}", t.stride);
            assert_eq!(q_bits(&stay), q_bits(&go));
        }
    }

    #[test]
    fn the_cap_cuts_an_episode() {
        let mdp = det(crate::grid::fixtures::CORRIDOR);
        let t = Tables::new(&mdp, true, &[]).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                cap: 2,
                ..params(0.1)
            },
            1,
        );
        let ep = agent.episode_from(StateId(4));
        assert_eq!(
            ep,
            Episode {
                steps: 2,
                reached: false
            }
        );
    }
}
