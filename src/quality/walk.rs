//! The decision walk, simulated: pick a choice uniformly among those that can start,
//! run it to its end under the world's noisy moves (see the module doc of
//! [`quality`](super)).

use crate::mdp::sample_direction;
use crate::mdp::{Action, Mdp, StateId};
use crate::options::OptionDef;
use crate::rng::{stream, Rng};

use super::{measured_states, Estimate};

/// A choice of the walk: a primitive action, or an option (index into the set's
/// options).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Choice {
    Primitive(Action),
    Option(usize),
}

/// The walk over one option set.
pub struct Walk<'a> {
    mdp: &'a Mdp,
    options: &'a [OptionDef],
    /// Per state: the choices that can start there (empty: a random primitive step).
    choices: Vec<Vec<Choice>>,
    states: Vec<StateId>,
}

impl<'a> Walk<'a> {
    pub fn new(mdp: &'a Mdp, primitives: bool, options: &'a [OptionDef]) -> Walk<'a> {
        Walk {
            mdp,
            options,
            choices: choices(mdp, primitives, options),
            states: measured_states(mdp),
        }
    }

    /// The states measured: those that can reach the destination.
    pub fn states(&self) -> &[StateId] {
        &self.states
    }

    /// The number of the MDP's states (measured or not).
    pub fn n_states(&self) -> usize {
        self.mdp.n_states()
    }

    /// One decision from `s`: the state it ends in; `entered` sees every state the
    /// moves enter on the way (the end state included).
    pub fn decide(&self, s: StateId, rng: &mut Rng, mut entered: impl FnMut(StateId)) -> StateId {
        let p = self.mdp.dynamics().p_intended;
        let mut step = |at: StateId, a: Action, rng: &mut Rng| {
            let d = sample_direction(a, rng.unit(), p);
            let next = self.mdp.step(at, Action::ALL[d]);
            entered(next);
            next
        };
        let here = &self.choices[s.idx()];
        if here.is_empty() {
            let a = Action::ALL[rng.below(4) as usize];
            return step(s, a, rng);
        }
        match here[rng.below(here.len() as u32) as usize] {
            Choice::Primitive(a) => step(s, a, rng),
            Choice::Option(o) if self.options[o].is_macro() => {
                // An open-loop macro: its actions in turn, whatever the state, until
                // they are done or it reaches the destination.
                let mut at = s;
                for &a in &self.options[o].sequence {
                    at = step(at, a, rng);
                    if at == self.mdp.destination() {
                        break;
                    }
                }
                at
            }
            Choice::Option(o) => {
                let opt = &self.options[o];
                let mut at = s;
                loop {
                    let a = opt.action(at).expect("a running option has an action");
                    at = step(at, a, rng);
                    if opt.terminates(at) {
                        return at;
                    }
                }
            }
        }
    }

    /// Decisions from `s` until a decision ends in `g`: `Ok(n)`; or `Err(n)` when the
    /// walk was cut after `n` decisions, at the cap or once `budget` moves have been
    /// spent (it counts them down).
    pub fn decisions_between(
        &self,
        s: StateId,
        g: StateId,
        cap: u32,
        budget: &mut Budget,
        rng: &mut Rng,
    ) -> std::result::Result<u32, u32> {
        let mut at = s;
        for n in 0..cap {
            if budget.spent() {
                return Err(n);
            }
            at = self.decide(at, rng, |_| budget.take());
            if at == g {
                return Ok(n + 1);
            }
        }
        Err(cap)
    }

    /// The mean expected decisions over ordered pairs, estimated from `walks` pairs
    /// drawn uniformly (s ≠ g), each walked once, within `budget` moves in all
    /// ([`Budget`]).
    pub fn pair_estimate(&self, walks: u32, cap: u32, budget: u64, seed: u64) -> Estimate {
        self.pair_estimate_spent(walks, cap, budget, seed).0
    }

    /// [`Walk::pair_estimate`] and the moves it spent (at most `budget`).
    pub fn pair_estimate_spent(
        &self,
        walks: u32,
        cap: u32,
        budget: u64,
        seed: u64,
    ) -> (Estimate, u64) {
        let mut rng = self.rng(seed, 1);
        let n = self.states.len() as u32;
        let mut samples = Vec::with_capacity(walks as usize);
        let mut capped = 0;
        let mut left = Budget(budget);
        for _ in 0..walks {
            if left.spent() {
                break;
            }
            let s = self.states[rng.below(n) as usize];
            let mut g = s;
            while g == s {
                g = self.states[rng.below(n) as usize];
            }
            let d = self.decisions_between(s, g, cap, &mut left, &mut rng);
            if d.is_err() && left.spent() && !samples.is_empty() {
                break; // cut by the budget, not by the cap: not a sample
            }
            capped += u32::from(d.is_err());
            samples.push(d.unwrap_or_else(|n| n) as f64);
        }
        (estimate(&samples, capped), budget - left.0)
    }

    pub(crate) fn rng(&self, seed: u64, label: u64) -> Rng {
        Rng::stream(seed, &[stream::QUALITY, label])
    }
}

/// Per state: the choices that can start there. Primitives everywhere but the
/// destination (as for the agents), options where their policy has an action.
/// The moves an estimate may still spend. Its walks stop once it is spent, so a set
/// whose walks never end (options without the primitives that never stop at some
/// states) or whose options run long is measured in bounded time. A walk cut by the
/// budget is not a sample, unless it is the first (then it counts as cut, with the
/// decisions it took: a lower bound, as every capped walk is).
pub struct Budget(pub u64);

impl Budget {
    pub fn spent(&self) -> bool {
        self.0 == 0
    }
    pub fn take(&mut self) {
        self.0 = self.0.saturating_sub(1);
    }
}

pub(crate) fn choices(mdp: &Mdp, primitives: bool, options: &[OptionDef]) -> Vec<Vec<Choice>> {
    (0..mdp.n_states() as u32)
        .map(StateId)
        .map(|s| {
            let mut c = Vec::new();
            if s != mdp.destination() {
                if primitives {
                    c.extend(Action::ALL.map(Choice::Primitive));
                }
                for (i, o) in options.iter().enumerate() {
                    if o.can_start(s) {
                        c.push(Choice::Option(i));
                    }
                }
            }
            c
        })
        .collect()
}

/// Mean and standard error of `samples`.
pub(crate) fn estimate(samples: &[f64], capped: u32) -> Estimate {
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Estimate {
        value: mean,
        exact: false,
        samples: samples.len() as u32,
        stderr: (var / n).sqrt(),
        capped,
    }
}
