//! Tabular Deep Discovery of Options, one level (Fox, Krishnan, Stoica & Goldberg 2017,
//! "Multi-Level Discovery of Deep Options"; issue 33 §1): K options, each a tabular
//! policy π_h(a|s) and termination ψ_h(s), and a meta-policy η(h|s), fitted to the
//! demonstrations by expectation–maximisation over the latent (active option,
//! terminates) at every step.
//!
//! The generative model of one demonstration s_0, a_0, …, s_T (the paper's §3): the
//! first option h_0 ~ η(·|s_0); at step t the active option acts, a_t ~ π_{h_t}(·|s_t);
//! on arrival at s_{t+1} it terminates with probability ψ_{h_t}(s_{t+1}) (b_{t+1} = 1),
//! and then h_{t+1} ~ η(·|s_{t+1}), else h_{t+1} = h_t. The dynamics do not depend on
//! the parameters and drop out. The E-step is a scaled forward–backward pass ([`Model`]
//! `::pass`): because a switch draws the new option from η independently of the old one,
//! each step costs O(K), not O(K²). The M-step is closed form (tabular counts).
//! Viterbi's most probable option sequence gives the boundaries ([`Picked::boundaries`]).
//! O(restarts · iterations · K · (steps + visited states)).
//!
//! Decisions (docs/decisions.md), beside the authors' code (royf/ddo:
//! `segmentcentroid/models/TabularModel.py`, `inference/forwardbackward.py`):
//! - EM with a closed-form M-step, as the paper's tabular case allows, where the
//!   authors' code takes gradient steps (Adam on TensorFlow tables, or the tabular
//!   model's `descent`).
//! - The meta-policy η(h|s) is learned per state as the paper defines it; the authors'
//!   forward–backward uses a fixed K × K option-to-option matrix (`prior`).
//! - Termination is evaluated on arrival at s_{t+1} (the paper's ψ_{h_t}(s_{t+1}); the
//!   authors' latest code reads ψ at s_t). No termination is scored at the final state
//!   (the authors' boundary condition forces one there): every option ends at the
//!   destination in the harness anyway.
//! - Smoothing is a Dirichlet pseudo-count `smoothing` added to every count of π, ψ
//!   (both outcomes) and η: EM then maximises the log-likelihood plus the log-prior
//!   (MAP-EM), which never decreases; the authors floor probabilities at 10⁻⁶. With
//!   smoothing 0 a row without counts takes the uniform value (any value maximises).
//! - Initialisation from the stream (seed, DDO), `init` ([`Init`]): by default each
//!   option's policy is one action distribution (four uniform draws in (0, 1),
//!   normalised) used in every state, ψ = ½ and η uniform. The authors' code draws every
//!   table entry on its own per state (|N(0, 1)| or {smoothing, 1}; `per-state` here,
//!   uniform draws): each state's option labels then start unrelated to its neighbours',
//!   and EM, which links states only through the option a demonstration carries along,
//!   stops in local optima well below the planted model on a two-option generator
//!   (`tests/ddo.rs`). `restarts` EM runs from as many initial models (start r > 0 from
//!   the stream (seed, DDO, r)); the one of highest objective is kept (ties: the
//!   earlier). The authors run once.
//! - Convergence: the objective's gain over one iteration is at most `tolerance` times
//!   its magnitude; otherwise the fit says `converged: false` after `iterations`.
//! - The options the agents run ([`options_of`]): option h acts where the posterior puts
//!   it in at least `share` of the demonstrations' visits to a state, taking
//!   argmax_a π_h(a|s) (ties: N, S, E, W order), and terminates everywhere else (and at
//!   the destination). Thresholding ψ_h(s) < ½ instead would leave the states where an
//!   option only starts (no arrival to learn ψ from) to no option at all.
//! - Boundaries: the state indices t ≥ 1 where the most probable sequence of active
//!   options (Viterbi, the terminations summed out) changes option. A termination that
//!   draws the same option again is not a boundary: a memoryless option restarted acts
//!   as it would have gone on, and where η(h|s) ≈ 1 the likelihood does not depend on
//!   ψ_h(s) at all, so such terminations are left wherever the start put ψ. Score per
//!   state: the expected number of switches there (an option handing over to another)
//!   under the final posterior.

use serde::Serialize;

use super::diverse_density::ln;
use super::Picked;
use crate::demos::Demonstration;
use crate::error::{try_vec, Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::{OptionDef, NO_ACTION};
use crate::plan::ActionSet;
use crate::rng::{stream, Rng};
use crate::schema::{Int, Num, Shape};

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "ddo",
    set: "DDO",
    union: "A+DDO",
    noun: "DDO",
    label: "tabular deep discovery of options (Fox et al. 2017)",
    help: "Deep Discovery of Options, tabular: K options (policy, termination) and a meta-policy fitted to the demonstrations by EM over the active option at every step.",
    set_help: "The K options DDO fits to the repetition's demonstrations, each acting where the posterior puts it.",
    union_help: "The primitives and DDO.",
    build: super::Build::Demos(build),
    least_work,
};

/// The actions (N, S, E, W).
const A: usize = 4;

/// The range of `ddo.k`.
pub const K: Int = Int::between(1, super::MAX_K as u64);
/// The range of `ddo.iterations`.
pub const ITERATIONS: Int = Int::between(1, 10_000);
/// The range of `ddo.restarts`.
pub const RESTARTS: Int = Int::between(1, 100);
/// The range of `ddo.tolerance`.
pub const TOLERANCE: Num = Num {
    min: 0.0,
    max: 1.0,
    min_open: false,
    max_open: true,
    allowed: "must be in [0, 1)",
};
/// The range of `ddo.smoothing`.
pub const SMOOTHING: Num = Num {
    min: 0.0,
    max: 10.0,
    min_open: false,
    max_open: false,
    allowed: "must be in [0, 10]",
};
/// The range of `ddo.share`.
pub const SHARE: Num = Num {
    min: 0.0,
    max: 1.0,
    min_open: true,
    max_open: false,
    allowed: "must be in (0, 1]",
};

/// How EM's initial model is drawn (`ddo.init`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// Each option's policy one action distribution, drawn once and the same in every
    /// state; ψ = ½ and η uniform.
    #[default]
    Tied,
    /// Every table entry drawn on its own, per state and option (the authors' code):
    /// four policy weights then the termination, each uniform in (0, 1); η uniform.
    PerState,
}

crate::schema::plain_param!(Init);
crate::de::choices!(Init);

/// The values of [`Init`], with their help.
pub const INIT: &[(&str, &str)] = &[
    (
        "tied",
        "Each option starts as one action distribution, drawn at random and the same in every state, terminating with probability ½.",
    ),
    (
        "per-state",
        "Every policy and termination entry starts as its own uniform draw, per state and option (the authors' code).",
    ),
];

crate::schema::params! {
    /// DDO's parameters, as a request's `ddo` gives them.
    pub struct DdoParams {
        help: "Deep Discovery of Options (Fox et al. 2017), tabular: the options, the EM's iterations, tolerance and smoothing, and where each option acts.",
        errors: "ddo.",
    }
    /// The number of options K.
    k: u32 = 4, K.shape(),
        "Options K, at most the demonstrations' steps in all.";
    /// EM iterations at most.
    iterations: u32 = 100, ITERATIONS.shape(),
        "EM iterations at most; the result says whether the fit converged before.";
    /// The relative gain of the objective below which EM stops.
    tolerance: f64 = 1e-6, TOLERANCE.shape(),
        "EM stops when one iteration gains at most this fraction of the objective (log-likelihood plus log-prior).";
    /// The Dirichlet pseudo-count of every count.
    smoothing: f64 = 0.01, SMOOTHING.shape(),
        "Pseudo-count added to every count of the policies, terminations and meta-policy (a Dirichlet prior; 0: maximum likelihood).";
    /// How the initial models are drawn.
    init: Init = Init::Tied, Shape::Choice(INIT),
        "How EM's initial model is drawn: one action distribution per option, the same in every state (tied), or every entry on its own (per-state).";
    /// EM runs from different initial models.
    restarts: u32 = 1, RESTARTS.shape(),
        "EM runs from different initial models drawn from the seed; the one of highest objective is kept.";
    /// Where an option acts.
    share: f64 = 0.5, SHARE.shape(),
        "An option acts in a state where the posterior puts it in at least this share of the demonstrations' visits.";
}

/// Work units of one EM iteration per option and step (forward, backward and the
/// posteriors' counts; Viterbi once at the end): a fit on four rooms with 50
/// demonstrations runs at about 8–11 ns per unit, near a learning step's (`cargo run
/// --release --example bench_work` has its row).
pub const UNITS_PER_OPTION_STEP: u64 = 2;
/// Work units of one EM iteration per option and visited state (the M-step and the
/// log-prior), counted as above.
pub const UNITS_PER_OPTION_STATE: u64 = 14;

/// The row's build: the options of one repetition's demonstrations.
fn build(
    mdp: &Mdp,
    demos: &[Demonstration],
    p: &super::DiscoverParams,
    seed: u64,
    charge: &mut super::Charge,
) -> Result<Picked> {
    let f = fit_counted(mdp, demos, &p.ddo, seed, charge)?;
    let mut picked = Picked::of(Vec::new(), f.score(mdp));
    picked.options = options_of(mdp, &f, p.ddo.share);
    picked.boundaries = Some(f.boundaries.clone());
    picked.fit = Some(serde_json::to_value(f.report()).unwrap_or(serde_json::Value::Null));
    Ok(picked)
}

/// The row's least work: the pass over the states, whatever the demonstrations.
fn least_work(mdp: &Mdp, _: &super::Graph, _: &super::DiscoverParams) -> u64 {
    mdp.n_states() as u64
}

/// The work, in work units, of one EM iteration with `k` options on `steps` steps and
/// `visited` states.
pub fn iteration_work(k: usize, steps: usize, visited: usize) -> u64 {
    let k = k as u64;
    k * (UNITS_PER_OPTION_STEP * steps as u64 + UNITS_PER_OPTION_STATE * visited as u64)
}

/// The demonstrations as the fit reads them: per step, its state's compact index (the
/// states the demonstrations act in, in order of first visit) and its action.
struct Data {
    s: Vec<u32>,
    a: Vec<u8>,
    /// Per demonstration, its first step in `s` and `a` (and the end, last).
    starts: Vec<usize>,
    /// Compact index → state.
    states: Vec<StateId>,
}

impl Data {
    fn of(mdp: &Mdp, demos: &[Demonstration]) -> Result<Data> {
        let steps: usize = demos.iter().map(|d| d.steps.len()).sum();
        let mut index = vec![u32::MAX; mdp.n_states()];
        let mut s = try_vec(steps, "DDO's steps")?;
        let mut a = try_vec(steps, "DDO's steps")?;
        let mut starts = Vec::with_capacity(demos.len() + 1);
        let mut states = Vec::new();
        for d in demos {
            starts.push(s.len());
            for &(st, act) in &d.steps {
                if index[st.idx()] == u32::MAX {
                    index[st.idx()] = states.len() as u32;
                    states.push(st);
                }
                s.push(index[st.idx()]);
                a.push(act.idx() as u8);
            }
        }
        starts.push(s.len());
        Ok(Data {
            s,
            a,
            starts,
            states,
        })
    }

    fn demo(&self, i: usize) -> (&[u32], &[u8]) {
        let (b, e) = (self.starts[i], self.starts[i + 1]);
        (&self.s[b..e], &self.a[b..e])
    }

    fn n_demos(&self) -> usize {
        self.starts.len() - 1
    }
}

/// The parameters of K options over the visited states (compact indices), laid out so
/// that one step reads K consecutive values of each table.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// K.
    pub k: usize,
    /// The states, in compact order.
    pub states: Vec<StateId>,
    /// π_h(a|s) at `[(s · 4 + a) · k + h]`.
    pub pi: Vec<f64>,
    /// ψ_h(s), the probability that option h terminates on arriving at s, at `[s · k + h]`.
    pub psi: Vec<f64>,
    /// η(h|s) at `[s · k + h]`.
    pub eta: Vec<f64>,
}

/// Σ ln x over `xs` (each x in (0, 1]), with one [`ln`] per run of factors whose
/// product stays above 10⁻²⁰⁰ rather than one per factor (the platform-independent `ln`
/// costs some twenty multiplications). Every partial product is exact to rounding, so
/// the sum equals the plain one to about 1e-15 relative.
fn sum_ln(xs: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut prod) = (0.0, 1.0);
    for x in xs {
        if x < 1e-100 {
            sum += ln(x);
            continue;
        }
        prod *= x;
        if prod < 1e-200 {
            sum += ln(prod);
            prod = 1.0;
        }
    }
    sum + ln(prod)
}

/// `n` zeros, allocated fallibly (a model of many options over many states is refused,
/// not aborted).
fn zeros(n: usize) -> Result<Vec<f64>> {
    let mut v = try_vec(n, "DDO's tables")?;
    v.resize(n, 0.0);
    Ok(v)
}

/// A uniform draw in (0, 1), never 0 or 1.
fn open_unit(rng: &mut Rng) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

impl Model {
    /// The initial model of `k` options over `states` drawn as `init` says, from the
    /// stream (seed, DDO).
    pub fn initial(k: usize, states: Vec<StateId>, seed: u64, init: Init) -> Result<Model> {
        Model::initial_from(k, states, seed, 0, init)
    }

    /// The initial model of start `start` (`ddo.restarts`): start 0 from the stream
    /// (seed, DDO), start r > 0 from (seed, DDO, r). [`Init::Tied`]: per option its four
    /// policy weights, each uniform in (0, 1), normalised and used in every state; ψ = ½.
    /// [`Init::PerState`]: per state and option the four policy weights then the
    /// termination, each uniform in (0, 1). η is uniform in both.
    pub fn initial_from(
        k: usize,
        states: Vec<StateId>,
        seed: u64,
        start: u32,
        init: Init,
    ) -> Result<Model> {
        let n = states.len();
        let mut rng = match start {
            0 => Rng::stream(seed, &[stream::DDO]),
            r => Rng::stream(seed, &[stream::DDO, r as u64]),
        };
        let mut pi = zeros(n * A * k)?;
        let mut psi = zeros(n * k)?;
        let mut eta = zeros(n * k)?;
        eta.fill(1.0 / k as f64);
        let weights = |rng: &mut Rng| {
            let w: [f64; A] = std::array::from_fn(|_| open_unit(rng));
            let sum: f64 = w.iter().sum();
            w.map(|x| x / sum)
        };
        match init {
            Init::Tied => {
                psi.fill(0.5);
                for h in 0..k {
                    let w = weights(&mut rng);
                    for s in 0..n {
                        for a in 0..A {
                            pi[(s * A + a) * k + h] = w[a];
                        }
                    }
                }
            }
            Init::PerState => {
                for s in 0..n {
                    for h in 0..k {
                        let w = weights(&mut rng);
                        for a in 0..A {
                            pi[(s * A + a) * k + h] = w[a];
                        }
                        psi[s * k + h] = open_unit(&mut rng);
                    }
                }
            }
        }
        Ok(Model {
            k,
            states,
            pi,
            psi,
            eta,
        })
    }

    /// The scaled forward–backward pass over one demonstration (compact states `s`,
    /// actions `a`, at least one step), into `sc`; its log-likelihood, or an error when
    /// the model gives it probability 0.
    ///
    /// α̂_t(h) ∝ P(a_0..a_t, h_t = h), normalised by c_t = P(a_t | a_0..a_{t−1}):
    /// α_0(h) = η(h|s_0) π_h(a_0|s_0),
    /// α_t(h) = π_h(a_t|s_t) [(1 − ψ_h(s_t)) α̂_{t−1}(h) + η(h|s_t) x_t],
    /// x_t = Σ_h' α̂_{t−1}(h') ψ_h'(s_t). β̂_{T−1} = 1,
    /// β̂_{t−1}(h) = [(1 − ψ_h(s_t)) π_h(a_t|s_t) β̂_t(h) + ψ_h(s_t) y_t] / c_t,
    /// y_t = Σ_h' η(h'|s_t) π_h'(a_t|s_t) β̂_t(h').
    fn pass(&self, s: &[u32], a: &[u8], sc: &mut Scratch) -> Result<f64> {
        let (k, t_len) = (self.k, s.len());
        sc.ready(t_len, k)?;
        for t in 0..t_len {
            let st = s[t] as usize;
            let pi = &self.pi[(st * A + a[t] as usize) * k..][..k];
            let psi = &self.psi[st * k..][..k];
            let eta = &self.eta[st * k..][..k];
            let (done, rest) = sc.alpha.split_at_mut(t * k);
            let cur = &mut rest[..k];
            let mut c = 0.0;
            if t == 0 {
                for h in 0..k {
                    cur[h] = eta[h] * pi[h];
                    c += cur[h];
                }
                sc.x[0] = 0.0;
            } else {
                let prev = &done[(t - 1) * k..];
                let mut x = 0.0;
                for h in 0..k {
                    x += prev[h] * psi[h];
                }
                for h in 0..k {
                    cur[h] = pi[h] * ((1.0 - psi[h]) * prev[h] + eta[h] * x);
                    c += cur[h];
                }
                sc.x[t] = x;
            }
            if !(c > 0.0 && c.is_finite()) {
                return Err(Error::InvalidRequest(format!(
                    "DDO's model gives step {t} of a demonstration probability 0 (an action the policies rule out): raise ddo.smoothing above 0"
                )));
            }
            let inv = 1.0 / c;
            for v in cur.iter_mut() {
                *v *= inv;
            }
            sc.c[t] = c;
        }
        // c_t ≤ 1 here (a probability of a step); the log of their product.
        let ll = sum_ln(sc.c[..t_len].iter().copied());
        let last = (t_len - 1) * k;
        sc.beta[last..last + k].fill(1.0);
        for t in (1..t_len).rev() {
            let st = s[t] as usize;
            let pi = &self.pi[(st * A + a[t] as usize) * k..][..k];
            let psi = &self.psi[st * k..][..k];
            let eta = &self.eta[st * k..][..k];
            let (before, after) = sc.beta.split_at_mut(t * k);
            let next = &after[..k];
            let mut y = 0.0;
            for h in 0..k {
                y += eta[h] * pi[h] * next[h];
            }
            sc.y[t] = y;
            let inv = 1.0 / sc.c[t];
            let out = &mut before[(t - 1) * k..];
            for h in 0..k {
                out[h] = ((1.0 - psi[h]) * pi[h] * next[h] + psi[h] * y) * inv;
            }
        }
        Ok(ll)
    }

    /// The posterior marginals of one demonstration after [`Model::pass`]: for each
    /// step t and option h, `f(t, h, m)` with m the [`Marginal`] there.
    fn marginals(
        &self,
        s: &[u32],
        a: &[u8],
        sc: &Scratch,
        mut f: impl FnMut(usize, usize, Marginal),
    ) {
        let k = self.k;
        for t in 0..s.len() {
            let st = s[t] as usize;
            let pi = &self.pi[(st * A + a[t] as usize) * k..][..k];
            let psi = &self.psi[st * k..][..k];
            let eta = &self.eta[st * k..][..k];
            let al = &sc.alpha[t * k..][..k];
            let be = &sc.beta[t * k..][..k];
            if t == 0 {
                for h in 0..k {
                    let g = al[h] * be[h];
                    f(
                        0,
                        h,
                        Marginal {
                            active: g,
                            ends: 0.0,
                            goes_on: 0.0,
                            starts: g,
                        },
                    );
                }
                continue;
            }
            let prev = &sc.alpha[(t - 1) * k..][..k];
            let inv = 1.0 / sc.c[t];
            let (x, y) = (sc.x[t] * inv, sc.y[t] * inv);
            for h in 0..k {
                f(
                    t,
                    h,
                    Marginal {
                        active: al[h] * be[h],
                        ends: prev[h] * psi[h] * y,
                        goes_on: prev[h] * (1.0 - psi[h]) * pi[h] * be[h] * inv,
                        starts: x * eta[h] * pi[h] * be[h],
                    },
                );
            }
        }
    }

    /// The switch posteriors of one demonstration after [`Model::pass`]: for each step
    /// t ≥ 1 and option h, `f(t, h, p)` with p = P(h_{t−1} = h, h_t ≠ h), the option
    /// handing over to another (ending and η drawing a different one).
    fn switches(&self, s: &[u32], a: &[u8], sc: &Scratch, mut f: impl FnMut(usize, usize, f64)) {
        let k = self.k;
        for t in 1..s.len() {
            let st = s[t] as usize;
            let pi = &self.pi[(st * A + a[t] as usize) * k..][..k];
            let psi = &self.psi[st * k..][..k];
            let eta = &self.eta[st * k..][..k];
            let prev = &sc.alpha[(t - 1) * k..][..k];
            let be = &sc.beta[t * k..][..k];
            let inv = 1.0 / sc.c[t];
            for h in 0..k {
                // y_t less the term of h itself: the draws of another option.
                let other = (sc.y[t] - eta[h] * pi[h] * be[h]).max(0.0);
                f(t, h, prev[h] * psi[h] * other * inv);
            }
        }
    }

    /// The Viterbi boundaries of one demonstration: the steps t ≥ 1 at which the most
    /// probable sequence of active options h_0..h_{T−1} (the terminations summed out)
    /// changes option. Summed out, the option goes from h at t − 1 to h' at t with
    /// probability ψ_h(s_t) η(h'|s_t) + [h = h'] (1 − ψ_h(s_t)): a termination that
    /// draws the same option again is a way of going on, which a memoryless policy
    /// cannot tell from going on. Ties: staying, then the lowest option. Scaled by each
    /// step's maximum (only ×, ÷ and comparisons: platform-independent).
    fn viterbi(&self, s: &[u32], a: &[u8], sc: &mut Scratch) -> Vec<usize> {
        let (k, t_len) = (self.k, s.len());
        const ON: u8 = u8::MAX;
        let mut delta = vec![0.0; k];
        let mut next = vec![0.0; k];
        // Per step and option: the option before a switch into it, or ON.
        sc.back.clear();
        sc.back.resize(t_len * k, ON);
        for t in 0..t_len {
            let st = s[t] as usize;
            let pi = &self.pi[(st * A + a[t] as usize) * k..][..k];
            let psi = &self.psi[st * k..][..k];
            let eta = &self.eta[st * k..][..k];
            if t == 0 {
                for h in 0..k {
                    next[h] = eta[h] * pi[h];
                }
            } else {
                // The best and second-best options to end here (a switch into h comes
                // from the best other than h).
                let (mut b1, mut i1, mut b2, mut i2) = (-1.0, 0, -1.0, 0);
                for h in 0..k {
                    let e = delta[h] * psi[h];
                    if e > b1 {
                        (b2, i2) = (b1, i1);
                        (b1, i1) = (e, h);
                    } else if e > b2 {
                        (b2, i2) = (e, h);
                    }
                }
                for h in 0..k {
                    let stay = delta[h] * ((1.0 - psi[h]) + psi[h] * eta[h]);
                    let (best, from) = if i1 != h { (b1, i1) } else { (b2, i2) };
                    let sw = best * eta[h];
                    next[h] = pi[h]
                        * if stay >= sw {
                            stay
                        } else {
                            sc.back[t * k + h] = from as u8;
                            sw
                        };
                }
            }
            let top = next.iter().cloned().fold(0.0, f64::max);
            let inv = if top > 0.0 { 1.0 / top } else { 1.0 };
            for h in 0..k {
                delta[h] = next[h] * inv;
            }
        }
        let mut h = (0..k).fold(0, |b, h| if delta[h] > delta[b] { h } else { b });
        let mut out = Vec::new();
        for t in (1..t_len).rev() {
            let from = sc.back[t * k + h];
            if from != ON {
                out.push(t);
                h = from as usize;
            }
        }
        out.reverse();
        out
    }

    /// The log-prior of the smoothing's Dirichlet pseudo-counts (up to a constant):
    /// `smoothing` · Σ ln of every probability; 0 without smoothing.
    fn log_prior(&self, smoothing: f64) -> f64 {
        if smoothing == 0.0 {
            return 0.0;
        }
        let psi = self.psi.iter().flat_map(|&p| [p, 1.0 - p]);
        let all = self
            .pi
            .iter()
            .copied()
            .chain(psi)
            .chain(self.eta.iter().copied());
        smoothing * sum_ln(all)
    }

    /// The M-step: each table the normalised counts plus `smoothing`.
    fn maximise(&mut self, n: &Counts, smoothing: f64) {
        let k = self.k;
        for s in 0..self.states.len() {
            for h in 0..k {
                let at = |a: usize| (s * A + a) * k + h;
                let total: f64 = (0..A).map(|a| n.pi[at(a)] + smoothing).sum();
                for a in 0..A {
                    self.pi[at(a)] = if total > 0.0 {
                        (n.pi[at(a)] + smoothing) / total
                    } else {
                        1.0 / A as f64
                    };
                }
                let (e, g) = (
                    n.ends[s * k + h] + smoothing,
                    n.goes_on[s * k + h] + smoothing,
                );
                self.psi[s * k + h] = if e + g > 0.0 { e / (e + g) } else { 0.5 };
            }
            let row = &n.starts[s * k..][..k];
            let total: f64 = row.iter().map(|c| c + smoothing).sum();
            for h in 0..k {
                self.eta[s * k + h] = if total > 0.0 {
                    (row[h] + smoothing) / total
                } else {
                    1.0 / k as f64
                };
            }
        }
    }
}

/// The posterior of one step and option: P(h_t = h), P(h_{t−1} = h, b_t = 1),
/// P(h_{t−1} = h, b_t = 0) and P(b_t = 1, h_t = h) (at t = 0: the first draw, so
/// `starts` = `active` and the others 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marginal {
    pub active: f64,
    pub ends: f64,
    pub goes_on: f64,
    pub starts: f64,
}

/// The forward–backward pass's tables, kept across demonstrations.
#[derive(Default)]
struct Scratch {
    alpha: Vec<f64>,
    beta: Vec<f64>,
    c: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    back: Vec<u8>,
}

impl Scratch {
    /// Room for `t` steps of `k` options (allocated fallibly: one long demonstration of
    /// many options is refused, not aborted).
    fn ready(&mut self, t: usize, k: usize) -> Result<()> {
        for v in [&mut self.alpha, &mut self.beta] {
            if v.len() < t * k {
                v.try_reserve_exact(t * k - v.len())
                    .map_err(|_| Error::out_of_memory("DDO's forward-backward", t * k * 8))?;
                v.resize(t * k, 0.0);
            }
        }
        for v in [&mut self.c, &mut self.x, &mut self.y] {
            if v.len() < t {
                v.resize(t, 0.0);
            }
        }
        Ok(())
    }
}

/// The expected counts of an E-step, laid out as [`Model`]'s tables.
struct Counts {
    pi: Vec<f64>,
    ends: Vec<f64>,
    goes_on: Vec<f64>,
    starts: Vec<f64>,
    /// Per state and option: the expected visits the option is active in.
    active: Vec<f64>,
}

impl Counts {
    fn zero(n: usize, k: usize) -> Result<Counts> {
        Ok(Counts {
            pi: zeros(n * A * k)?,
            ends: zeros(n * k)?,
            goes_on: zeros(n * k)?,
            starts: zeros(n * k)?,
            active: zeros(n * k)?,
        })
    }

    fn clear(&mut self) {
        for v in [
            &mut self.pi,
            &mut self.ends,
            &mut self.goes_on,
            &mut self.starts,
            &mut self.active,
        ] {
            v.fill(0.0);
        }
    }
}

/// The E-step over every demonstration: the counts into `n`, the log-likelihood.
fn expect(m: &Model, d: &Data, sc: &mut Scratch, n: &mut Counts) -> Result<f64> {
    n.clear();
    let k = m.k;
    let mut ll = 0.0;
    for i in 0..d.n_demos() {
        let (s, a) = d.demo(i);
        if s.is_empty() {
            continue;
        }
        ll += m.pass(s, a, sc)?;
        m.marginals(s, a, sc, |t, h, g| {
            let st = s[t] as usize;
            n.pi[(st * A + a[t] as usize) * k + h] += g.active;
            n.active[st * k + h] += g.active;
            n.starts[st * k + h] += g.starts;
            if t > 0 {
                n.ends[st * k + h] += g.ends;
                n.goes_on[st * k + h] += g.goes_on;
            }
        });
    }
    Ok(ll)
}

/// A fitted model, with what the options, the boundaries and the report read.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    pub model: Model,
    /// Per compact state and option: the expected visits the option is active in.
    pub active: Vec<f64>,
    /// Per compact state: the expected switches there (an option handing over to another).
    pub switches: Vec<f64>,
    /// Per demonstration, its Viterbi boundaries.
    pub boundaries: Vec<Vec<usize>>,
    /// The EM iterations done (M-steps), and whether the objective converged.
    pub iterations: u32,
    pub converged: bool,
    /// The final model's log-likelihood and objective (plus the log-prior), after each
    /// M-step (the first is the initial model's).
    pub log_likelihood: f64,
    pub objective: f64,
    pub objectives: Vec<f64>,
    pub log_likelihoods: Vec<f64>,
}

/// What the `discover` result says of a fit (`fit`).
#[derive(Serialize)]
pub struct Report {
    pub k: usize,
    pub iterations: u32,
    pub converged: bool,
    pub log_likelihood: f64,
    pub objective: f64,
}

impl Fit {
    /// The report.
    pub fn report(&self) -> Report {
        Report {
            k: self.model.k,
            iterations: self.iterations,
            converged: self.converged,
            log_likelihood: self.log_likelihood,
            objective: self.objective,
        }
    }

    /// Per state of `mdp`: the expected switches there (0 where no step acts).
    pub fn score(&self, mdp: &Mdp) -> Vec<f64> {
        let mut out = vec![0.0; mdp.n_states()];
        for (i, s) in self.model.states.iter().enumerate() {
            out[s.idx()] = self.switches[i];
        }
        out
    }
}

/// Checks `p` and that the demonstrations allow `p.k` options.
pub fn check(p: &DdoParams, demos: &[Demonstration]) -> Result<()> {
    p.validate()?;
    let steps: usize = demos.iter().map(|d| d.steps.len()).sum();
    if p.k as usize > steps {
        return Err(Error::param(
            "ddo.k",
            p.k,
            format!(
                "must be at most the demonstrations' {steps} steps in all: each option needs a step to learn from"
            ),
        ));
    }
    Ok(())
}

/// One EM run from one initial model.
struct Run {
    model: Model,
    counts: Counts,
    iterations: u32,
    converged: bool,
    ll: f64,
    obj: f64,
    objectives: Vec<f64>,
    lls: Vec<f64>,
}

/// EM from `m` until the objective's gain is within the tolerance or the iterations run
/// out, each E-step's work `per` charged before it.
fn em(
    mut m: Model,
    d: &Data,
    p: &DdoParams,
    per: u64,
    sc: &mut Scratch,
    charge: &mut super::Charge,
) -> Result<Run> {
    let mut counts = Counts::zero(d.states.len(), m.k)?;
    charge(per)?;
    let mut ll = expect(&m, d, sc, &mut counts)?;
    let mut obj = ll + m.log_prior(p.smoothing);
    let (mut objectives, mut lls) = (vec![obj], vec![ll]);
    let (mut iterations, mut converged) = (0, false);
    while iterations < p.iterations {
        charge(per)?;
        m.maximise(&counts, p.smoothing);
        iterations += 1;
        let new_ll = expect(&m, d, sc, &mut counts)?;
        let new_obj = new_ll + m.log_prior(p.smoothing);
        objectives.push(new_obj);
        lls.push(new_ll);
        let gain = new_obj - obj;
        (ll, obj) = (new_ll, new_obj);
        if gain <= p.tolerance * obj.abs() {
            converged = true;
            break;
        }
    }
    Ok(Run {
        model: m,
        counts,
        iterations,
        converged,
        ll,
        obj,
        objectives,
        lls,
    })
}

/// [`fit_counted`] without a work counter.
pub fn fit(mdp: &Mdp, demos: &[Demonstration], p: &DdoParams, seed: u64) -> Result<Fit> {
    fit_counted(mdp, demos, p, seed, &mut super::uncounted)
}

/// The EM fit of `p.k` options to `demos`, initialised from `seed`, each iteration's
/// work charged to `charge` before it is done.
pub fn fit_counted(
    mdp: &Mdp,
    demos: &[Demonstration],
    p: &DdoParams,
    seed: u64,
    charge: &mut super::Charge,
) -> Result<Fit> {
    check(p, demos)?;
    let steps: usize = demos.iter().map(|d| d.steps.len()).sum();
    charge(mdp.n_states() as u64 + steps as u64)?;
    let d = Data::of(mdp, demos)?;
    let (k, n) = (p.k as usize, d.states.len());
    let per = iteration_work(k, steps, n);
    let mut sc = Scratch::default();
    // Each start's EM; the highest objective wins (ties: the earlier start).
    let mut best: Option<Run> = None;
    for start in 0..p.restarts {
        let m = Model::initial_from(k, d.states.clone(), seed, start, p.init)?;
        let run = em(m, &d, p, per, &mut sc, charge)?;
        if best.as_ref().is_none_or(|b| run.obj > b.obj) {
            best = Some(run);
        }
    }
    finish(best.expect("at least one start"), &d, &mut sc, charge)
}

/// EM from the given initial model `m` (one start: `p.restarts`, `p.init` and `p.k` are
/// not read), over the states the demonstrations act in, in order of first visit (those
/// of a fit's model); the fit's `objectives[0]` is `m`'s objective.
pub fn fit_from(mdp: &Mdp, demos: &[Demonstration], p: &DdoParams, m: Model) -> Result<Fit> {
    check(
        &DdoParams {
            k: m.k as u32,
            ..*p
        },
        demos,
    )?;
    let d = Data::of(mdp, demos)?;
    let (k, n) = (m.k, d.states.len());
    if m.states != d.states
        || m.pi.len() != n * A * k
        || m.psi.len() != n * k
        || m.eta.len() != n * k
    {
        return Err(Error::InvalidRequest(
            "DDO's initial model must cover the demonstrations' states, in order of first visit"
                .into(),
        ));
    }
    let mut sc = Scratch::default();
    let run = em(m, &d, p, 0, &mut sc, &mut super::uncounted)?;
    finish(run, &d, &mut sc, &mut super::uncounted)
}

/// The fit of EM's run: the Viterbi boundaries and the expected switches per state.
fn finish(run: Run, d: &Data, sc: &mut Scratch, charge: &mut super::Charge) -> Result<Fit> {
    let Run {
        model: m,
        counts,
        iterations,
        converged,
        ll,
        obj,
        objectives,
        lls,
    } = run;
    // Viterbi, and one more forward–backward pass for the switches.
    charge(2 * m.k as u64 * UNITS_PER_OPTION_STEP * d.s.len() as u64)?;
    let mut boundaries = Vec::with_capacity(d.n_demos());
    let mut switches = vec![0.0; d.states.len()];
    for i in 0..d.n_demos() {
        let (s, a) = d.demo(i);
        boundaries.push(m.viterbi(s, a, sc));
        if !s.is_empty() {
            m.pass(s, a, sc)?;
            m.switches(s, a, sc, |t, _, p| switches[s[t] as usize] += p);
        }
    }
    Ok(Fit {
        model: m,
        active: counts.active,
        switches,
        boundaries,
        iterations,
        converged,
        log_likelihood: ll,
        objective: obj,
        objectives,
        log_likelihoods: lls,
    })
}

/// The options the agents run: option h acts in each state where the posterior puts it
/// in at least `share` of the visits, by argmax_a π_h(a|s) (ties: N, S, E, W order),
/// and terminates elsewhere and at the destination. Options acting nowhere are left
/// out.
pub fn options_of(mdp: &Mdp, f: &Fit, share: f64) -> Vec<OptionDef> {
    let (m, k) = (&f.model, f.model.k);
    let dest = mdp.destination();
    let mut out = Vec::new();
    for h in 0..k {
        let mut policy = vec![NO_ACTION; mdp.n_states()];
        let mut optimal = vec![ActionSet::default(); mdp.n_states()];
        let mut any = false;
        for (i, &st) in m.states.iter().enumerate() {
            let visits: f64 = f.active[i * k..][..k].iter().sum();
            if st == dest || f.active[i * k + h] < share * visits || visits <= 0.0 {
                continue;
            }
            let best = (0..A).fold(0, |b, a| {
                if m.pi[(i * A + a) * k + h] > m.pi[(i * A + b) * k + h] {
                    a
                } else {
                    b
                }
            });
            policy[st.idx()] = best as u8;
            optimal[st.idx()] = ActionSet(1 << best);
            any = true;
        }
        if any {
            out.push(OptionDef {
                subgoal: None,
                policy,
                optimal,
                sequence: Vec::new(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::{Action, Dynamics};

    /// A model of `k` options over `n` states with every table drawn at random (η too).
    fn random_model(k: usize, n: usize, rng: &mut Rng) -> Model {
        let mut m = Model::initial(
            k,
            (0..n as u32).map(StateId).collect(),
            rng.next_u64(),
            Init::PerState,
        )
        .unwrap();
        for s in 0..n {
            let w: Vec<f64> = (0..k).map(|_| open_unit(rng)).collect();
            let sum: f64 = w.iter().sum();
            for h in 0..k {
                m.eta[s * k + h] = w[h] / sum;
            }
        }
        m
    }

    /// Every latent sequence (h_0..h_{T−1}, b_1..b_{T−1}) of one demonstration with its
    /// joint probability, straight from the generative model.
    fn every_latent(m: &Model, s: &[u32], a: &[u8]) -> Vec<(Vec<usize>, Vec<bool>, f64)> {
        let (k, t_len) = (m.k, s.len());
        let pi = |h: usize, t: usize| m.pi[(s[t] as usize * A + a[t] as usize) * k + h];
        let psi = |h: usize, t: usize| m.psi[s[t] as usize * k + h];
        let eta = |h: usize, t: usize| m.eta[s[t] as usize * k + h];
        let mut out = Vec::new();
        for code in 0..k.pow(t_len as u32) {
            let hs: Vec<usize> = (0..t_len).map(|t| code / k.pow(t as u32) % k).collect();
            for bits in 0..1u32 << (t_len - 1) {
                let bs: Vec<bool> = (0..t_len)
                    .map(|t| t > 0 && bits >> (t - 1) & 1 == 1)
                    .collect();
                let mut p = eta(hs[0], 0) * pi(hs[0], 0);
                for t in 1..t_len {
                    p *= if bs[t] {
                        psi(hs[t - 1], t) * eta(hs[t], t)
                    } else if hs[t] == hs[t - 1] {
                        1.0 - psi(hs[t - 1], t)
                    } else {
                        0.0
                    };
                    p *= pi(hs[t], t);
                }
                out.push((hs.clone(), bs, p));
            }
        }
        out
    }

    /// The chunked sum of logarithms equals the plain one, tiny factors included.
    #[test]
    fn sum_ln_is_the_sum_of_the_logarithms() {
        let mut rng = Rng::stream(33, &[5]);
        for len in [0, 1, 7, 500, 5000] {
            let xs: Vec<f64> = (0..len)
                .map(|i| match i % 7 {
                    0 => 1e-120 * open_unit(&mut rng),
                    1 => 1.0,
                    _ => open_unit(&mut rng),
                })
                .collect();
            let plain: f64 = xs.iter().map(|&x| ln(x)).sum();
            let fast = sum_ln(xs.iter().copied());
            assert!(
                (fast - plain).abs() <= 1e-13 * (1.0 + plain.abs()),
                "{len}: {fast} {plain}"
            );
        }
    }

    fn close(a: f64, b: f64, what: &str) {
        assert!(
            (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
            "{what}: {a} vs {b}"
        );
    }

    /// On demonstrations of 3–6 steps over 3 states with K = 2 and random tables: the
    /// log-likelihood and every marginal of every step equal those of enumerating every
    /// latent (option, terminates) sequence, and the Viterbi boundaries are the option
    /// changes of the most probable option sequence (its terminations summed out).
    #[test]
    fn forward_backward_and_viterbi_equal_brute_force_enumeration() {
        let mut rng = Rng::stream(33, &[1]);
        let mut sc = Scratch::default();
        for case in 0..60 {
            let k = 2;
            let m = random_model(k, 3, &mut rng);
            let t_len = 3 + (case % 4);
            let s: Vec<u32> = (0..t_len).map(|_| rng.below(3)).collect();
            let a: Vec<u8> = (0..t_len).map(|_| rng.below(4) as u8).collect();
            let all = every_latent(&m, &s, &a);
            let total: f64 = all.iter().map(|x| x.2).sum();
            let ll = m.pass(&s, &a, &mut sc).unwrap();
            close(ll, total.ln(), "log-likelihood");
            let mut want = vec![[0.0; 5]; t_len * k];
            for (hs, bs, p) in &all {
                let p = p / total;
                for t in 0..t_len {
                    want[t * k + hs[t]][0] += p;
                    if t == 0 {
                        want[hs[0]][3] += p;
                    } else if bs[t] {
                        want[t * k + hs[t - 1]][1] += p;
                        want[t * k + hs[t]][3] += p;
                        if hs[t] != hs[t - 1] {
                            want[t * k + hs[t - 1]][4] += p;
                        }
                    } else {
                        want[t * k + hs[t - 1]][2] += p;
                    }
                }
            }
            let mut seen = 0;
            m.marginals(&s, &a, &sc, |t, h, g| {
                let w = want[t * k + h];
                let what = format!("case {case} step {t} option {h}");
                close(g.active, w[0], &what);
                close(g.ends, w[1], &what);
                close(g.goes_on, w[2], &what);
                close(g.starts, w[3], &what);
                seen += 1;
            });
            assert_eq!(seen, t_len * k);
            m.switches(&s, &a, &sc, |t, h, p| {
                close(
                    p,
                    want[t * k + h][4],
                    &format!("case {case} step {t} option {h}"),
                );
                seen += 1;
            });
            assert_eq!(seen, (2 * t_len - 1) * k);
            // The most probable option sequence, its terminations summed out.
            let mut by_options: Vec<(Vec<usize>, f64)> = Vec::new();
            for (hs, _, p) in &all {
                match by_options.iter_mut().find(|x| &x.0 == hs) {
                    Some(x) => x.1 += p,
                    None => by_options.push((hs.clone(), *p)),
                }
            }
            let best = by_options
                .iter()
                .fold(&by_options[0], |b, x| if x.1 > b.1 { x } else { b });
            let want_b: Vec<usize> = (1..t_len).filter(|&t| best.0[t] != best.0[t - 1]).collect();
            assert_eq!(m.viterbi(&s, &a, &mut sc), want_b, "case {case}");
        }
    }

    fn room() -> Mdp {
        Mdp::new(
            &Grid::from_ascii("....\n....\n....\n...G").unwrap(),
            Dynamics::default(),
        )
        .unwrap()
    }

    /// Random walks of random actions on a 4 × 4 room (the actions need not move).
    fn random_demos(mdp: &Mdp, rng: &mut Rng, count: usize) -> Vec<Demonstration> {
        (0..count)
            .map(|_| {
                let len = 2 + rng.below(8) as usize;
                let steps: Vec<(StateId, Action)> = (0..len)
                    .map(|_| {
                        let s = StateId(rng.below(mdp.n_states() as u32 - 1));
                        (s, Action::ALL[rng.below(4) as usize])
                    })
                    .collect();
                Demonstration {
                    steps,
                    final_state: mdp.destination(),
                }
            })
            .collect()
    }

    /// EM never lowers its objective: the log-likelihood without smoothing, the
    /// log-likelihood plus the log-prior with it; on several seeds and K.
    #[test]
    fn em_never_lowers_its_objective() {
        let mdp = room();
        let mut rng = Rng::stream(33, &[2]);
        for seed in 0..12u64 {
            let demos = random_demos(&mdp, &mut rng, 6);
            for (k, smoothing) in [(2, 0.0), (3, 0.01), (4, 0.5), (2, 1.0)] {
                let p = DdoParams {
                    k,
                    smoothing,
                    iterations: 60,
                    tolerance: 0.0,
                    ..DdoParams::default()
                };
                let f = fit(&mdp, &demos, &p, seed).unwrap();
                let series = if smoothing == 0.0 {
                    &f.log_likelihoods
                } else {
                    &f.objectives
                };
                assert!(series.len() >= 2);
                for w in series.windows(2) {
                    assert!(
                        w[1] >= w[0] - 1e-9 * w[0].abs(),
                        "seed {seed} k {k} smoothing {smoothing}: {} after {}",
                        w[1],
                        w[0]
                    );
                }
                assert!(f.objectives.last() > f.objectives.first(), "seed {seed}");
            }
        }
    }

    /// The counts of one E-step sum as probabilities do: each step's options share one
    /// visit, terminations and continuations share each arrival, new options equal
    /// terminations plus the first draws.
    #[test]
    fn the_counts_add_up_to_the_steps() {
        let mdp = room();
        let mut rng = Rng::stream(33, &[3]);
        let demos = random_demos(&mdp, &mut rng, 5);
        let d = Data::of(&mdp, &demos).unwrap();
        let m = random_model(3, d.states.len(), &mut rng);
        let mut n = Counts::zero(d.states.len(), 3).unwrap();
        expect(&m, &d, &mut Scratch::default(), &mut n).unwrap();
        let steps = d.s.len() as f64;
        let sum = |v: &[f64]| v.iter().sum::<f64>();
        close(sum(&n.active), steps, "visits");
        close(sum(&n.pi), steps, "actions");
        close(
            sum(&n.ends) + sum(&n.goes_on),
            steps - demos.len() as f64,
            "arrivals",
        );
        close(sum(&n.starts), sum(&n.ends) + demos.len() as f64, "draws");
    }

    /// By hand: with one option DDO is cloning with smoothing: π is the counts'
    /// smoothed frequencies, and the option acts everywhere the steps do but at
    /// the destination, by the majority action.
    #[test]
    fn one_option_is_smoothed_cloning() {
        let mdp = room();
        use Action::*;
        let demo = |steps: &[(u32, Action)]| Demonstration {
            steps: steps.iter().map(|&(s, a)| (StateId(s), a)).collect(),
            final_state: StateId(15),
        };
        let demos = [
            demo(&[(0, East), (1, East), (2, South)]),
            demo(&[(0, South), (1, East), (15, North)]),
        ];
        let p = DdoParams {
            k: 1,
            smoothing: 0.5,
            ..DdoParams::default()
        };
        let f = fit(&mdp, &demos, &p, 1).unwrap();
        // State 0: E once, S once → (1.5, 1.5) of 4; π(N|0) = 0.5 / 4.
        let pi0: Vec<f64> = (0..4).map(|a| f.model.pi[a]).collect();
        assert_eq!(pi0, vec![0.125, 0.375, 0.375, 0.125]);
        // (ψ does not change the likelihood with one option: only the prior moves it,
        // slowly, towards ½.)
        let o = options_of(&mdp, &f, p.share);
        assert_eq!(o.len(), 1);
        let n = NO_ACTION;
        // State 0's tie E/S goes to S (index 1); 1 → E; 2 → S; the destination acts not.
        assert_eq!(&o[0].policy[..4], &[1, 2, 1, n]);
        assert_eq!(o[0].policy[15], n);
        // One option never hands over to another: no boundaries, even where ψ > ½ (the
        // per-state initial ψ is a uniform draw and only the prior moves it).
        let per_state = DdoParams {
            init: Init::PerState,
            ..p
        };
        let f = fit(&mdp, &demos, &per_state, 1).unwrap();
        assert!(f.model.psi.iter().any(|&x| x > 0.5), "{:?}", f.model.psi);
        assert!(
            f.boundaries.iter().all(|b| b.is_empty()),
            "{:?}",
            f.boundaries
        );
        assert!(f.switches.iter().all(|&x| x == 0.0), "{:?}", f.switches);
    }

    #[test]
    fn k_beyond_the_steps_and_ranges_are_refused_by_key() {
        let mdp = room();
        let demos = [Demonstration {
            steps: vec![(StateId(0), Action::East), (StateId(1), Action::East)],
            final_state: StateId(2),
        }];
        let err = |p: DdoParams| fit(&mdp, &demos, &p, 0).unwrap_err().message();
        let e = err(DdoParams {
            k: 3,
            ..Default::default()
        });
        assert_eq!(e, "parameter ddo.k = 3 is out of range: must be at most the demonstrations' 2 steps in all: each option needs a step to learn from");
        let e = err(DdoParams {
            k: 0,
            ..Default::default()
        });
        assert!(
            e.contains("ddo.k = 0") && e.contains("between 1 and 60"),
            "{e}"
        );
        let e = err(DdoParams {
            k: 2,
            iterations: 0,
            ..Default::default()
        });
        assert!(e.contains("ddo.iterations = 0"), "{e}");
        let e = err(DdoParams {
            k: 2,
            smoothing: -1.0,
            ..Default::default()
        });
        assert!(e.contains("ddo.smoothing = -1"), "{e}");
        let e = err(DdoParams {
            k: 2,
            share: 0.0,
            ..Default::default()
        });
        assert!(e.contains("ddo.share = 0"), "{e}");
        let e = err(DdoParams {
            k: 2,
            tolerance: 1.0,
            ..Default::default()
        });
        assert!(e.contains("ddo.tolerance = 1"), "{e}");
        assert!(fit(&mdp, &[], &DdoParams::default(), 0).is_err());
    }

    /// With several starts the fit is the start of highest objective, and start 0 is
    /// the one-start fit.
    #[test]
    fn restarts_keep_the_start_of_highest_objective() {
        let mdp = room();
        let mut rng = Rng::stream(33, &[6]);
        let demos = random_demos(&mdp, &mut rng, 6);
        let p = DdoParams {
            k: 3,
            restarts: 4,
            ..DdoParams::default()
        };
        let d = Data::of(&mdp, &demos).unwrap();
        let per = iteration_work(3, d.s.len(), d.states.len());
        let objs: Vec<f64> = (0..4)
            .map(|r| {
                let m = Model::initial_from(3, d.states.clone(), 8, r, p.init).unwrap();
                let run = em(
                    m,
                    &d,
                    &p,
                    per,
                    &mut Scratch::default(),
                    &mut crate::discover::uncounted,
                );
                run.unwrap().obj
            })
            .collect();
        let best = objs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(fit(&mdp, &demos, &p, 8).unwrap().objective, best);
        let one = DdoParams { restarts: 1, ..p };
        assert_eq!(fit(&mdp, &demos, &one, 8).unwrap().objective, objs[0]);
        assert!(objs.windows(2).any(|w| w[0] != w[1]), "{objs:?}");
    }

    /// One iteration and a zero tolerance cannot converge on random data: the fit says
    /// so.
    #[test]
    fn a_fit_cut_short_says_it_did_not_converge() {
        let mdp = room();
        let mut rng = Rng::stream(33, &[4]);
        let demos = random_demos(&mdp, &mut rng, 6);
        let p = DdoParams {
            k: 3,
            iterations: 1,
            tolerance: 0.0,
            ..DdoParams::default()
        };
        let f = fit(&mdp, &demos, &p, 9).unwrap();
        assert_eq!((f.iterations, f.converged), (1, false));
        let r = serde_json::to_value(f.report()).unwrap();
        assert_eq!(r["converged"], false);
        assert_eq!(r["iterations"], 1);
    }
}
