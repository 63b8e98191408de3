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
//!
//! Choices the paper leaves open, made here:
//! - All updates of one step read Q as it was before the step (the intra-option targets
//!   and the SMDP target share one max over s′). Sequential updates would differ only
//!   when s′ = s, and only in the SMDP target.
//! - max over an empty set of options (a state where nothing can start, possible only in
//!   custom sets without primitives) is 0.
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

use crate::demos::sample_direction;
use crate::mdp::{Action, StateId};
use crate::options::NO_ACTION;
use crate::rng::Rng;

use super::params::AgentParams;
use super::tables::Tables;

/// How one episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Episode {
    /// Primitive steps taken (at most the cap).
    pub steps: u32,
    /// Whether the destination was reached (false: the cap cut the episode).
    pub reached: bool,
}

/// One greedy run of a learned agent, for animation.
#[derive(Clone, Debug, PartialEq)]
pub struct Rollout {
    /// Per primitive step: the state it was taken in and the option running (`None`:
    /// the random primitive taken where no option can start).
    pub steps: Vec<(StateId, Option<usize>)>,
    pub final_state: StateId,
    pub reached: bool,
}

/// A Q-learning agent over one compiled option set.
#[derive(Clone, Debug)]
pub struct Agent<'t> {
    t: &'t Tables,
    params: AgentParams,
    q: Vec<f64>,
    rng: Rng,
}

/// max over the options available in `s` (0 if none).
#[inline(always)]
fn max_q(t: &Tables, q: &[f64], s: usize) -> f64 {
    let avail = &t.avail[t.avail_off[s] as usize..t.avail_off[s + 1] as usize];
    let row = &q[s * t.n_opt..(s + 1) * t.n_opt];
    let mut best = f64::NEG_INFINITY;
    for &o in avail {
        best = best.max(row[o as usize]);
    }
    if avail.is_empty() {
        0.0
    } else {
        best
    }
}

/// The greedy option in `s`, ties broken uniformly with one draw when there are any.
#[inline(always)]
fn greedy_random_tie(avail: &[u16], row: &[f64], rng: &mut Rng) -> usize {
    let mut best = f64::NEG_INFINITY;
    let mut first = 0usize;
    let mut ties = 0u32;
    for &o in avail {
        let v = row[o as usize];
        if v > best {
            best = v;
            first = o as usize;
            ties = 1;
        } else if v == best {
            ties += 1;
        }
    }
    if ties == 1 {
        return first;
    }
    let mut k = rng.below(ties);
    for &o in avail {
        if row[o as usize] == best {
            if k == 0 {
                return o as usize;
            }
            k -= 1;
        }
    }
    unreachable!("the k-th tied option exists")
}

/// ε-greedy choice in `s`. Returns an option index, or `n_opt + a` for the random
/// primitive `a` taken where no option can start.
#[inline(always)]
fn choose(t: &Tables, q: &[f64], rng: &mut Rng, epsilon: f64, s: usize) -> usize {
    let avail = &t.avail[t.avail_off[s] as usize..t.avail_off[s + 1] as usize];
    if avail.is_empty() {
        return t.n_opt + rng.below(4) as usize;
    }
    if rng.unit() < epsilon {
        return avail[rng.below(avail.len() as u32) as usize] as usize;
    }
    greedy_random_tie(avail, &q[s * t.n_opt..(s + 1) * t.n_opt], rng)
}

impl<'t> Agent<'t> {
    /// A fresh agent (Q = 0) whose draws all come from `Rng::new(seed)`.
    pub fn new(tables: &'t Tables, params: AgentParams, seed: u64) -> Agent<'t> {
        Agent {
            t: tables,
            params,
            q: vec![0.0; tables.n_states * tables.n_opt],
            rng: Rng::new(seed),
        }
    }

    pub fn tables(&self) -> &Tables {
        self.t
    }

    /// Q as a flat S × O table, row-major by state.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Q(s, o).
    pub fn q_at(&self, s: StateId, o: usize) -> f64 {
        self.q[s.idx() * self.t.n_opt + o]
    }

    /// Overwrites Q(s, o) (tests and warm starts).
    pub fn set_q(&mut self, s: StateId, o: usize, v: f64) {
        self.q[s.idx() * self.t.n_opt + o] = v;
    }

    /// One episode from a uniformly random start (one draw), learning as it goes.
    pub fn episode(&mut self) -> Episode {
        let starts = &self.t.starts;
        let s = starts[self.rng.below(starts.len() as u32) as usize];
        self.run(s as usize)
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
        self.run(start.idx())
    }

    /// The learning loop: see the module documentation for the rules it implements.
    fn run(&mut self, start: usize) -> Episode {
        let t = self.t;
        let q = &mut self.q[..];
        let rng = &mut self.rng;
        let no = t.n_opt;
        let np = t.n_prim;
        let dest = t.dest as usize;
        let AgentParams {
            alpha,
            epsilon,
            cap,
            smdp,
            intra,
            interruption,
            ..
        } = self.params;
        let (gamma, p) = (t.gamma, t.p_intended);
        // A primitive's SMDP update duplicates its intra-option one.
        let smdp_prim = smdp && !intra;

        let mut s = start;
        let mut cur = choose(t, q, rng, epsilon, s);
        let mut s0 = s;
        let mut ret = 0.0;
        let mut gk = 1.0;
        let mut steps = 0u32;
        loop {
            let a = if cur < no {
                t.act[s * no + cur] as usize
            } else {
                cur - no
            };
            let dir = sample_direction(Action::ALL[a], rng.unit(), p);
            let s2 = t.next[s][dir] as usize;
            let r = t.reward[s2];
            steps += 1;
            let done = s2 == dest;
            let row2 = s2 * no;
            let vmax = if done { 0.0 } else { max_q(t, q, s2) };
            if intra {
                let k = 4 * s + a;
                let list = &t.intra[t.intra_off[k] as usize..t.intra_off[k + 1] as usize];
                for &o in list {
                    let o = o as usize;
                    let u = if done {
                        0.0
                    } else if o >= np && t.act[row2 + o] != NO_ACTION {
                        q[row2 + o]
                    } else {
                        vmax
                    };
                    let i = s * no + o;
                    q[i] += alpha * (r + gamma * u - q[i]);
                }
            }
            ret += gk * r;
            gk *= gamma;
            let mut term = done || cur < np || cur >= no || t.act[row2 + cur] == NO_ACTION;
            if !term && interruption {
                term = q[row2 + cur] < max_q(t, q, s2);
            }
            if term {
                if cur < no && (if cur < np { smdp_prim } else { smdp }) {
                    let i = s0 * no + cur;
                    q[i] += alpha * (ret + gk * vmax - q[i]);
                }
                if done {
                    return Episode {
                        steps,
                        reached: true,
                    };
                }
                if steps >= cap {
                    break;
                }
                cur = choose(t, q, rng, epsilon, s2);
                s0 = s2;
                ret = 0.0;
                gk = 1.0;
            } else if steps >= cap {
                break;
            }
            s = s2;
        }
        Episode {
            steps,
            reached: false,
        }
    }

    /// The greedy option in each state (first of the tied maxima in option order), `None`
    /// at the destination and where no option can start.
    pub fn greedy(&self) -> Vec<Option<usize>> {
        let t = self.t;
        (0..t.n_states)
            .map(|s| {
                let row = &self.q[s * t.n_opt..(s + 1) * t.n_opt];
                let mut best: Option<usize> = None;
                for &o in t.available(StateId(s as u32)) {
                    let o = o as usize;
                    if best.is_none_or(|b| row[o] > row[b]) {
                        best = Some(o);
                    }
                }
                best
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
        let no = t.n_opt;
        let p = t.p_intended;
        let mut steps = Vec::new();
        let mut s = start.idx();
        if s == t.dest as usize {
            return Rollout {
                steps,
                final_state: start,
                reached: true,
            };
        }
        let mut cur = choose(t, q, &mut rng, 0.0, s);
        while (steps.len() as u32) < max_steps {
            let a = if cur < no {
                t.act[s * no + cur] as usize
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
            let mut term = cur < t.n_prim || cur >= no || t.act[s2 * no + cur] == NO_ACTION;
            if !term && self.params.interruption {
                term = q[s2 * no + cur] < max_q(t, q, s2);
            }
            if term {
                cur = choose(t, q, &mut rng, 0.0, s2);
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
        assert_eq!(ep, Episode { steps: 3, reached: true });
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
            let mut agent = Agent::new(&t, AgentParams { smdp: false, ..params(0.5) }, 3);
            for o in 0..t.n_options() {
                for st in 0..mdp.n_states() {
                    agent.set_q(StateId(st as u32), o, 1.0 + o as f64);
                }
            }
            // Make primitive a the greedy choice at s; run a single step by capping.
            agent.set_q(s, a, 100.0);
            agent.params.cap = 1;
            let before: Vec<f64> = agent.q().to_vec();
            agent.episode_from(s);
            let moved: Vec<usize> = (0..t.n_options())
                .filter(|&o| agent.q_at(s, o) != before[s.idx() * t.n_options() + o])
                .collect();
            let expect: Vec<usize> = (0..t.n_options())
                .filter(|&o| t.action(s, o) == Some(a))
                .collect();
            assert_eq!(moved, expect, "action {a}");
            assert!(expect.len() >= 2 || a == 0 || a == 1, "{expect:?}");
            // No other state's row changed.
            for st in (0..mdp.n_states()).filter(|&st| st != s.idx()) {
                for o in 0..t.n_options() {
                    assert_eq!(agent.q_at(StateId(st as u32), o), before[st * t.n_options() + o]);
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
            let mut agent = Agent::new(&t, AgentParams { smdp, intra, cap: 1, ..params(0.5) }, 1);
            agent.set_q(StateId(1), Action::East.idx(), 8.0);
            agent.episode_from(StateId(1));
            assert_eq!(agent.q_at(StateId(1), Action::East.idx()), 4.0, "{smdp} {intra}");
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
        let mut agent = Agent::new(&t, AgentParams { cap: 500, ..params(0.1) }, 9);
        assert_eq!(agent.episode_from(StateId(3)), Episode { steps: 500, reached: false });
    }

    #[test]
    fn the_cap_cuts_an_episode() {
        let mdp = det("G....\n#####");
        let t = Tables::new(&mdp, true, &[]).unwrap();
        let mut agent = Agent::new(&t, AgentParams { cap: 2, ..params(0.1) }, 1);
        let ep = agent.episode_from(StateId(4));
        assert_eq!(ep, Episode { steps: 2, reached: false });
    }
}
