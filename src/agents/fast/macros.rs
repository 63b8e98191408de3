//! The learning loop for option sets that hold open-loop macros (compression skills,
//! `discover::bpe`): the rules of [`qlearning`](super::super::qlearning), one variant
//! ([`Loop::Macros`](super::Loop::Macros)) for every such set, whatever its width and
//! switches.
//!
//! A macro's action depends on how many steps it has run, not on the state: the loop
//! keeps that count beside the running option and reads the k-th action from
//! `Tables::seq`. Everything else is the general loop's list-of-agreeing-options path
//! (`general.rs` with `full` off): a macro is in no intra-option list and never
//! `stay`s (`Tables::new`), so a Markov option's updates while a macro runs are those
//! of any other step, and the macro gets its SMDP update alone. A macro is never
//! interrupted.
//!
//! Compiled once, on the portable kernels (no `#[target_feature]` entry), as a function
//! of its own: these sets are new and few, and the loops of every other set stay as
//! they were. Plain indexing, bounds-checked: the cost of a step here is a few
//! compares more than the general loop's.

use super::encodings::direction;
use super::{bits, choose};
use crate::agents::agent::{Agent, Episode};
use crate::agents::lanes::row_max;
use crate::agents::params::AgentParams;

impl Agent<'_> {
    /// The learning loop of a set with macros (`Tables::has_macros`, never with
    /// initiation sets of their own), as `Agent::run`'s other loops: an episode from
    /// `start`, then the next while `each` returns true; returns the last.
    #[inline(never)]
    pub(super) fn run_macros(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        let t = self.t;
        debug_assert!(t.has_macros() && !t.init && self.ties.is_empty());
        let q = &mut self.q[..];
        let best = &mut self.best[..];
        let mut rng = self.rng.clone();
        let (no, np, w) = (t.n_opt, t.n_prim, t.stride);
        let dest = t.dest as usize;
        let eps_cut = self.eps_cut;
        let AgentParams {
            alpha,
            cap,
            smdp,
            intra,
            interruption,
            ..
        } = self.params;
        let gamma = t.gamma;
        let smdp_prim = smdp && !intra;
        // The options' action sequences: empty for every option but the macros.
        let seq = |o: usize| t.macro_actions(o);

        let mut s = start;
        let last = loop {
            let choose_at = |s: usize, q: &[f64], best: &[f64], rng: &mut _| {
                choose(
                    t,
                    np,
                    &q[s * w..(s + 1) * w],
                    best[s],
                    None,
                    !0,
                    rng,
                    eps_cut,
                    s,
                )
            };
            let mut cur = choose_at(s, q, best, &mut rng);
            let mut s0 = s;
            let mut ret = 0.0;
            let mut gk = 1.0;
            let mut k = 0usize;
            let mut steps = 0u32;
            let episode = loop {
                let macro_len = if cur < no { seq(cur).len() } else { 0 };
                let a = if cur < np {
                    cur
                } else if macro_len > 0 {
                    seq(cur)[k] as usize
                } else if cur < no {
                    t.act[s * w + cur] as usize
                } else {
                    cur - no
                };
                let x = bits(&mut rng);
                let s2 = t.next[s][direction(&t.dir_cut, a, x)] as usize;
                let r = t.reward[s2];
                steps += 1;
                let done = s2 == dest;
                let m2 = best[s2];
                let v2 = if done || (np == 0 && m2 == f64::NEG_INFINITY) {
                    0.0
                } else {
                    m2
                };
                let row2 = s2 * w;
                if intra {
                    for &o in t.agreeing(crate::mdp::StateId(s as u32), a) {
                        let o = o as usize;
                        let u = if t.stay[row2 + o] != 0 {
                            q[row2 + o]
                        } else {
                            v2
                        };
                        let qi = &mut q[s * w + o];
                        *qi += alpha * (r + gamma * u - *qi);
                    }
                    best[s] = row_max(&q[s * w..(s + 1) * w]);
                }
                ret += gk * r;
                gk *= gamma;
                k += 1;
                let mut term = done
                    || if macro_len > 0 {
                        k >= macro_len
                    } else {
                        cur >= no || t.stay[row2 + cur] == 0
                    };
                if interruption && !term && macro_len == 0 {
                    term = q[row2 + cur] < best[s2];
                }
                if term {
                    if cur < no && (if cur < np { smdp_prim } else { smdp }) {
                        let qi = &mut q[s0 * w + cur];
                        *qi += alpha * (ret + gk * v2 - *qi);
                        best[s0] = row_max(&q[s0 * w..(s0 + 1) * w]);
                    }
                    if done {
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
                    cur = choose_at(s2, q, best, &mut rng);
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
            if !each(episode) {
                break episode;
            }
            s = t.starts[rng.below(t.starts.len() as u32) as usize] as usize;
        };
        self.rng = rng;
        last
    }
}
