//! Q-learning over options written for reading, not speed: the oracle the fast learning
//! loop ([`Agent`](super::Agent)) is tested against, bit for bit.
//!
//! It computes what the paper's §2.2 describes and its §4 runs (Q-learning over an
//! option set: SMDP updates at option end, intra-option updates, optional interruption;
//! Sutton, Precup & Singh 1999, §3, §5, §6), with every choice the paper leaves open made
//! as the module documentation of [`qlearning`](super::qlearning) and `docs/agents.md`
//! ("Choices the paper leaves open") state them. It reads the MDP and the options'
//! policies directly, not the compiled [`Tables`](super::Tables), so a mistake in any of
//! the tables' encodings shows up as a difference. Q is one `Vec<f64>` indexed
//! `[state · O + option]`, maxima are recomputed wherever they are needed, and nothing
//! is cached, vectorised or unsafe.
//!
//! The rules, as this file implements them (O options: the primitives N, S, E, W first
//! when the set has them, then one per subgoal):
//!
//! - An option *runs* in s if s is not the destination and its policy has an action in
//!   s (a primitive: everywhere but the destination): Q(s, o) is kept there. It can
//!   *start* in s if it runs there and s is in its initiation set I (all of the
//!   policy's domain unless the option was given one of its own). A subgoal option
//!   continues on arriving in s′ (β = 0) if it runs in s′, inside I or not; a primitive
//!   never continues (β = 1).
//! - An *open-loop macro* (an option with a [`sequence`](OptionDef::sequence) of
//!   actions, compression skills) runs and can start in every state its policy marks
//!   (every state but the destination); it has no action of its own in a state: at its
//!   k-th step (k = 0, 1, …) it takes the k-th action of its sequence. It continues on
//!   arriving in s′ while it has actions left and s′ is not the destination. A move
//!   into a wall leaves the agent in place and the macro goes on.
//! - max over the options that can start in s; 0 where none can (and at the
//!   destination).
//! - **Choice** in s: where no option can start, one uniformly random primitive action
//!   (draw: `below(4)`), which is nobody's option. Otherwise one unit float u; if u < ε,
//!   a uniformly random option among those that can start (draw: `below(count)`, in
//!   option order); else the greedy one, and where several share the maximum, the k-th
//!   of them in option order for k = `below(ties)` (a draw only when tied).
//! - **Step** with action a (the running option's action in s): one unit float u, the
//!   direction [`sample_direction`]`(a, u, p)`, s′ = the MDP's successor that way,
//!   r = R(s′) (rewards on entering). The targets read Q as it was before the step:
//!   v = max Q(s′, ·) (0 at the destination) and Q(s′, o); then, in this order:
//!   - if `intra`: for every option o whose policy takes a in s (the primitive a among
//!     them; never a macro, which has no policy), whether s is in o's initiation set
//!     or not,
//!     Q(s,o) ← Q(s,o) + α (r + γ U − Q(s,o)), U = Q(s′,o) if o continues in s′
//!     else v;
//!   - the running option's return: R ← R + γᵏ r, γᵏ ← γᵏ · γ (from R = 0, γ⁰ = 1 at its
//!     start s₀);
//!   - the running option terminates in s′ where it does not continue there (β = 1), a
//!     random primitive always, and with `interruption` also where some option can
//!     start in s′ and Q(s′,o) < max Q(s′,·), on Q after the step's updates (never a
//!     macro: it has no Markov continuation value to compare);
//!   - at termination, if `smdp` (and, for a primitive, only if `intra` is off: its
//!     intra-option update is the same update),
//!     Q(s₀,o) ← Q(s₀,o) + α (R + γᵏ v − Q(s₀,o)), from Q(s₀,o) as this step's
//!     intra-option updates left it.
//! - An episode starts in a uniformly random start state ([`start_states`]; draw:
//!   `below(count)`), and ends at the destination or after `cap` primitive steps. The
//!   destination is checked first, then the cap; an option cut by the cap without
//!   terminating gets no SMDP update. The first choice is made at the start, then after
//!   every termination.
//!
//! Every draw comes from one [`Rng`] in the order above, which is the order of the fast
//! loop, so the same seed gives the same episodes and the same Q, bit for bit.

use crate::error::Result;
use crate::mdp::{sample_direction, start_states};
use crate::mdp::{Action, Mdp, StateId};
use crate::options::{Initiation, OptionDef};
use crate::rng::Rng;

use super::agent::Episode;
use super::params::AgentParams;
use super::qlearning::Rollout;

/// What the agent runs in a state: an option of the set, or the random primitive taken
/// where no option can start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Running {
    Option(usize),
    Random(Action),
}

/// The plain Q-learning agent over one option set. Same inputs as
/// [`Tables::new`](super::Tables::new) and [`Agent::new`](super::Agent::new) together,
/// same outputs as the [`Agent`](super::Agent).
#[derive(Clone, Debug)]
pub struct ReferenceAgent<'m> {
    mdp: &'m Mdp,
    primitives: bool,
    options: Vec<OptionDef>,
    /// Per option of `options`, where it can start.
    initiation: Vec<Initiation>,
    params: AgentParams,
    starts: Vec<StateId>,
    /// Q(s, o) at `q[s · n_options + o]`; meaningful where o runs in s.
    q: Vec<f64>,
    rng: Rng,
}

impl<'m> ReferenceAgent<'m> {
    /// A fresh agent (Q = 0) over {the primitives if `primitives`} ∪ `options` whose
    /// draws all come from `Rng::new(seed)`.
    pub fn new(
        mdp: &'m Mdp,
        primitives: bool,
        options: &[OptionDef],
        params: AgentParams,
        seed: u64,
    ) -> Result<ReferenceAgent<'m>> {
        Self::with_initiation(mdp, primitives, options, &[], params, seed)
    }

    /// As [`ReferenceAgent::new`], option i starting only in `initiation[i]` (as
    /// [`Tables::with_initiation`](super::Tables::with_initiation); empty: every option
    /// in its policy's domain).
    pub fn with_initiation(
        mdp: &'m Mdp,
        primitives: bool,
        options: &[OptionDef],
        initiation: &[Initiation],
        params: AgentParams,
        seed: u64,
    ) -> Result<ReferenceAgent<'m>> {
        if !initiation.is_empty() && initiation.len() != options.len() {
            return Err(crate::error::Error::InvalidRequest(format!(
                "{} initiation sets for {} options: give one per option or none",
                initiation.len(),
                options.len()
            )));
        }
        for (o, i) in options.iter().zip(initiation) {
            i.check(mdp, o)?;
            if o.is_macro() && !i.is_domain(mdp, o) {
                return Err(crate::error::Error::InvalidRequest(
                    "an open-loop macro takes no initiation set of its own".into(),
                ));
            }
        }
        let (starts, _) = start_states(mdp)?;
        let n_options = if primitives { 4 } else { 0 } + options.len();
        let initiation = if initiation.is_empty() {
            vec![Initiation::Domain; options.len()]
        } else {
            initiation.to_vec()
        };
        Ok(ReferenceAgent {
            mdp,
            primitives,
            options: options.to_vec(),
            initiation,
            params,
            starts,
            q: vec![0.0; mdp.n_states() * n_options],
            rng: Rng::new(seed),
        })
    }

    /// Number of options, primitives included.
    pub fn n_options(&self) -> usize {
        self.n_primitives() + self.options.len()
    }

    fn n_primitives(&self) -> usize {
        if self.primitives {
            4
        } else {
            0
        }
    }

    fn is_primitive(&self, o: usize) -> bool {
        o < self.n_primitives()
    }

    /// The action option `o` takes in `s`, if its policy has one there (a macro has
    /// none: its action depends on its step, [`ReferenceAgent::macro_action`]).
    fn action(&self, s: StateId, o: usize) -> Option<Action> {
        if self.is_primitive(o) {
            return Some(Action::ALL[o]);
        }
        let opt = &self.options[o - self.n_primitives()];
        let a = opt.policy[s.idx()];
        if (a as usize) < 4 && !opt.is_macro() {
            Some(Action::ALL[a as usize])
        } else {
            None
        }
    }

    /// Whether option `o` is an open-loop macro.
    fn is_macro(&self, o: usize) -> bool {
        !self.is_primitive(o) && self.options[o - self.n_primitives()].is_macro()
    }

    /// The macro `o`'s actions.
    fn sequence(&self, o: usize) -> &[Action] {
        &self.options[o - self.n_primitives()].sequence
    }

    /// Whether option `o` runs in `s`: Q(s, o) is kept there (a macro: where its policy
    /// marks it can start).
    fn runs(&self, s: StateId, o: usize) -> bool {
        s != self.mdp.destination()
            && (self.action(s, o).is_some()
                || (self.is_macro(o) && self.options[o - self.n_primitives()].policy[s.idx()] < 4))
    }

    /// The action of `running` in `s`, `k` steps after it started.
    fn running_action(&self, running: Running, s: StateId, k: usize) -> Action {
        match running {
            Running::Option(o) if self.is_macro(o) => self.sequence(o)[k],
            Running::Option(o) => self.action(s, o).expect("a running option has a move"),
            Running::Random(a) => a,
        }
    }

    /// Whether `running`, after its `k`-th step (k ≥ 1), arriving in `s`, terminates
    /// there: a macro when its actions are done or at the destination; a Markov option
    /// where it does not continue or, with `interruption`, where it is interrupted; a
    /// random primitive always.
    fn terminates(&self, running: Running, s: StateId, k: usize, interruption: bool) -> bool {
        match running {
            Running::Random(_) => true,
            Running::Option(o) if self.is_macro(o) => {
                k >= self.sequence(o).len() || s == self.mdp.destination()
            }
            Running::Option(o) => !self.continues(o, s) || (interruption && self.interrupts(o, s)),
        }
    }

    fn can_start(&self, s: StateId, o: usize) -> bool {
        self.runs(s, o)
            && (self.is_primitive(o) || self.initiation[o - self.n_primitives()].contains(s))
    }

    /// Whether option `o`, arriving in `s`, keeps running (β_o(s) = 0).
    fn continues(&self, o: usize, s: StateId) -> bool {
        !self.is_primitive(o) && !self.is_macro(o) && self.runs(s, o)
    }

    /// The options that can start in `s`, in option order.
    fn available(&self, s: StateId) -> Vec<usize> {
        (0..self.n_options())
            .filter(|&o| self.can_start(s, o))
            .collect()
    }

    fn get(&self, s: StateId, o: usize) -> f64 {
        self.q[s.idx() * self.n_options() + o]
    }

    fn set(&mut self, s: StateId, o: usize, v: f64) {
        let n = self.n_options();
        self.q[s.idx() * n + o] = v;
    }

    /// max over the options that can start in `s` of Q(s, ·); 0 where none can.
    fn max_q(&self, s: StateId) -> f64 {
        self.max_available(s).unwrap_or(0.0)
    }

    /// max over the options that can start in `s` of Q(s, ·); None where none can.
    fn max_available(&self, s: StateId) -> Option<f64> {
        let mut best: Option<f64> = None;
        for o in self.available(s) {
            let v = self.get(s, o);
            if best.is_none_or(|b| v > b) {
                best = Some(v);
            }
        }
        best
    }

    /// Whether interruption ends option `o` on arriving in `s`, where it would
    /// continue: some option can start in `s` and Q(s, o) is below their maximum.
    fn interrupts(&self, o: usize, s: StateId) -> bool {
        self.max_available(s).is_some_and(|m| self.get(s, o) < m)
    }

    /// Q(s, o); −∞ where `o` cannot start in `s` (and at the destination), as
    /// [`Agent::q_at`](super::Agent::q_at).
    pub fn q_at(&self, s: StateId, o: usize) -> f64 {
        if self.can_start(s, o) {
            self.get(s, o)
        } else {
            f64::NEG_INFINITY
        }
    }

    /// Q(s, o) where `o` runs in `s`, inside its initiation set or not; −∞ elsewhere,
    /// as [`Agent::q_kept`](super::Agent::q_kept).
    pub fn q_kept(&self, s: StateId, o: usize) -> f64 {
        if self.runs(s, o) {
            self.get(s, o)
        } else {
            f64::NEG_INFINITY
        }
    }

    /// Overwrites Q(s, o) where `o` runs in `s`, as
    /// [`Agent::set_q`](super::Agent::set_q).
    pub fn set_q(&mut self, s: StateId, o: usize, v: f64) {
        if self.runs(s, o) {
            self.set(s, o, v);
        }
    }

    /// The greedy option in each state: the first of the tied maxima in option order,
    /// `None` at the destination and where no option can start.
    pub fn greedy(&self) -> Vec<Option<usize>> {
        (0..self.mdp.n_states() as u32)
            .map(|s| {
                let s = StateId(s);
                let m = self.max_q(s);
                self.available(s).into_iter().find(|&o| self.get(s, o) == m)
            })
            .collect()
    }

    /// The ε-greedy choice in `s`, drawing from `rng`.
    fn choose(&self, s: StateId, epsilon: f64, rng: &mut Rng) -> Running {
        let avail = self.available(s);
        if avail.is_empty() {
            return Running::Random(Action::ALL[rng.below(4) as usize]);
        }
        if rng.unit() < epsilon {
            return Running::Option(avail[rng.below(avail.len() as u32) as usize]);
        }
        let m = self.max_q(s);
        let tied: Vec<usize> = avail.into_iter().filter(|&o| self.get(s, o) == m).collect();
        if tied.len() == 1 {
            Running::Option(tied[0])
        } else {
            Running::Option(tied[rng.below(tied.len() as u32) as usize])
        }
    }

    /// One noisy move intended as `a` from `s` (one draw).
    fn move_from(&self, s: StateId, a: Action, rng: &mut Rng) -> StateId {
        let d = sample_direction(a, rng.unit(), self.mdp.dynamics().p_intended);
        StateId(self.mdp.next()[s.idx()][d])
    }

    /// A uniformly random start (one draw).
    fn draw_start(&mut self) -> StateId {
        self.starts[self.rng.below(self.starts.len() as u32) as usize]
    }

    /// One episode from a uniformly random start, learning as it goes.
    pub fn episode(&mut self) -> Episode {
        let s = self.draw_start();
        self.learn_from(s)
    }

    /// `n` episodes, `each(e, episode)` called after episode e; returning false stops
    /// the run. Returns the number of episodes run (as [`Agent::episodes`](super::Agent::episodes)).
    pub fn episodes(&mut self, n: u32, mut each: impl FnMut(u32, Episode) -> bool) -> u32 {
        for e in 0..n {
            let ep = self.episode();
            if !each(e, ep) {
                return e + 1;
            }
        }
        n
    }

    /// One episode from `start`; at the destination, an episode of 0 steps.
    pub fn episode_from(&mut self, start: StateId) -> Episode {
        if start == self.mdp.destination() {
            return Episode {
                steps: 0,
                reached: true,
            };
        }
        self.learn_from(start)
    }

    /// The learning episode: the rules of the module documentation, in their order.
    fn learn_from(&mut self, start: StateId) -> Episode {
        let AgentParams {
            alpha,
            epsilon,
            cap,
            smdp,
            intra,
            interruption,
            ..
        } = self.params;
        let gamma = self.mdp.gamma();
        let dest = self.mdp.destination();
        let mut rng = self.rng.clone();

        let mut s = start;
        let mut running = self.choose(s, epsilon, &mut rng);
        let mut s0 = s; // where the running option started
        let mut ret = 0.0; // its discounted return so far
        let mut gk = 1.0; // γ to the number of its steps so far
        let mut k = 0; // the number of its steps so far
        let mut steps = 0;
        let episode = loop {
            let a = self.running_action(running, s, k);
            let s2 = self.move_from(s, a, &mut rng);
            let r = self.mdp.enter_rewards()[s2.idx()];
            steps += 1;

            // The targets read Q from before the step.
            let v = if s2 == dest { 0.0 } else { self.max_q(s2) };
            let q_s2_before: Vec<f64> = (0..self.n_options()).map(|o| self.get(s2, o)).collect();

            if intra {
                for o in 0..self.n_options() {
                    if self.action(s, o) == Some(a) {
                        let u = if self.continues(o, s2) {
                            q_s2_before[o]
                        } else {
                            v
                        };
                        let old = self.get(s, o);
                        self.set(s, o, old + alpha * (r + gamma * u - old));
                    }
                }
            }

            ret += gk * r;
            gk *= gamma;
            k += 1;

            if self.terminates(running, s2, k, interruption) {
                if let Running::Option(o) = running {
                    let same_as_intra = self.is_primitive(o) && intra;
                    if smdp && !same_as_intra {
                        let old = self.get(s0, o);
                        self.set(s0, o, old + alpha * (ret + gk * v - old));
                    }
                }
                if s2 == dest {
                    break Episode {
                        steps,
                        reached: true,
                    };
                }
                if steps >= cap {
                    break Episode {
                        steps,
                        reached: false,
                    };
                }
                running = self.choose(s2, epsilon, &mut rng);
                s0 = s2;
                ret = 0.0;
                gk = 1.0;
                k = 0;
            } else if steps >= cap {
                break Episode {
                    steps,
                    reached: false,
                };
            }
            s = s2;
        };
        self.rng = rng;
        episode
    }

    /// The greedy policy over options (random ties, no exploration, no learning;
    /// interruption as configured) from `start`, at most `max_steps` steps, with draws
    /// from `Rng::new(seed)`, as [`Agent::rollout`](super::Agent::rollout). A choice
    /// draws the ε test's unit float with ε = 0, as the learning choice does.
    pub fn rollout(&self, start: StateId, max_steps: u32, seed: u64) -> Rollout {
        let mut rng = Rng::new(seed);
        let dest = self.mdp.destination();
        let mut steps = Vec::new();
        let mut s = start;
        if s == dest {
            return Rollout {
                steps,
                final_state: s,
                reached: true,
            };
        }
        let mut running = self.choose(s, 0.0, &mut rng);
        let mut k = 0;
        while (steps.len() as u32) < max_steps {
            let a = self.running_action(running, s, k);
            let o = match running {
                Running::Option(o) => Some(o),
                Running::Random(_) => None,
            };
            steps.push((s, o));
            let s2 = self.move_from(s, a, &mut rng);
            if s2 == dest {
                return Rollout {
                    steps,
                    final_state: s2,
                    reached: true,
                };
            }
            k += 1;
            if self.terminates(running, s2, k, self.params.interruption) {
                running = self.choose(s2, 0.0, &mut rng);
                k = 0;
            }
            s = s2;
        }
        Rollout {
            steps,
            final_state: s,
            reached: false,
        }
    }
}

#[cfg(test)]
mod tests;
