//! Other ways to find options, beside learning them from demonstrations (issue 20):
//! one file per method, each saying what it computes, from which paper, and how it
//! settles what the paper leaves open (also rows of `docs/decisions.md`).
//!
//! - [`visits`]: the most visited states of the demonstrations (Stolle & Precup 2002).
//! - [`diverse_density`]: peaks of diverse density, demonstrations as positive bags,
//!   failed random walks as negative ones (McGovern & Barto 2001).
//! - [`betweenness`]: local maxima of betweenness centrality (Şimşek & Barto 2009).
//! - [`eigenoptions`]: options that climb an eigenvector of the normalized Laplacian
//!   (Machado, Bellemare & Bowling 2017). Not subgoal options.
//! - [`covering`]: covering options between the Fiedler vector's extremes (Jinnai,
//!   Park, Abel & Konidaris 2019).
//!
//! The first three (and covering) give subgoals, whose options are built like H's, L's
//! and R's ([`crate::options::build_options`]); [`graph`] and [`eigen`] are shared.

pub mod betweenness;
pub mod covering;
pub mod diverse_density;
pub mod eigen;
pub mod eigenoptions;
pub mod graph;
pub mod visits;

pub use graph::Graph;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::{build_options, OptionDef, NO_ACTION};
use crate::plan::{ActionSet, PlanParams};

/// The most subgoals a method may be asked for: an option set holds 64 options
/// (`agents::MAX_OPTIONS`, downstream, so tested equal rather than imported), four of
/// them the primitives.
pub const MAX_K: usize = 60;

/// The default number of subgoals (eigenvectors for E, rounds for C).
pub const K_DEFAULT: u32 = 4;

/// The parameters of the discovery methods in an experiment's sets V, DD, B, E and C.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DiscoverParams {
    /// Subgoals for V, DD and B (at most this many); eigenvectors for E (2k options);
    /// rounds for C (up to 2k options).
    pub k: u32,
    /// V's initiation sets.
    pub initiation: visits::Initiation,
    /// DD's negative bags and noisy-or.
    pub dd: diverse_density::DdParams,
}

impl Default for DiscoverParams {
    fn default() -> Self {
        DiscoverParams {
            k: K_DEFAULT,
            initiation: visits::Initiation::default(),
            dd: diverse_density::DdParams::default(),
        }
    }
}

impl DiscoverParams {
    /// Checks the ranges (k for the subgoal methods; E and C check their own bound).
    pub fn validate(&self) -> Result<()> {
        check_k(self.k as usize)?;
        self.dd.validate()
    }
}

/// The initiation rules, as requests name them.
pub const INITIATIONS: &[(&str, &str)] = &[
    (
        "precede",
        "The states that precede the subgoal in at least the average number of demonstrations (Stolle & Precup 2002); the option terminates outside them.",
    ),
    (
        "reach",
        "Every state that can reach the subgoal, as for H, L and R.",
    ),
];

/// The keys of [`DiscoverParams`].
pub const DISCOVER_KEYS: &[crate::schema::Key] = &[
    crate::schema::Key::new(
        "k",
        crate::schema::Int::between(1, MAX_K as u64).shape(),
        "Subgoals (visits, diverse density, betweenness: at most k), eigenvectors (eigenoptions: 2k options) or rounds (covering: up to 2k options; both at most 30).",
    ),
    crate::schema::Key::new(
        "initiation",
        crate::schema::Shape::Choice(INITIATIONS),
        "Visit frequency only: the initiation set of each subgoal's option.",
    ),
    crate::schema::Key::new(
        "dd",
        crate::schema::Shape::Object(<diverse_density::DdParams as crate::schema::Describe>::NAME),
        "Diverse density only: the negative bags and the noisy-or.",
    ),
];

impl crate::schema::Describe for DiscoverParams {
    const NAME: &'static str = "DiscoverParams";

    fn help() -> &'static str {
        "The option-discovery methods (issue 20): how many subgoals or options, and each method's own parameters."
    }

    fn fields() -> Vec<crate::schema::Field> {
        crate::schema::fields_of::<Self>(DISCOVER_KEYS)
    }
}

/// Checks a requested number of subgoals or options.
pub fn check_k(k: usize) -> Result<()> {
    if k == 0 || k > MAX_K {
        return Err(Error::param("k", k, format!("must be in 1..={MAX_K}")));
    }
    Ok(())
}

/// The subgoals a method picked, the score it ranked states by, and the initiation
/// set it gives each subgoal's option (None: the subgoal options' own rule).
#[derive(Clone, Debug, PartialEq)]
pub struct Picked {
    pub subgoals: Vec<StateId>,
    /// Per state (0 or −∞ for states the method does not score).
    pub score: Vec<f64>,
    /// Per subgoal: whether each state is in its option's initiation set.
    pub initiation: Vec<Option<Vec<bool>>>,
}

impl Picked {
    /// A pick without initiation restrictions; refused when `subgoals` is empty.
    pub fn new(subgoals: Vec<StateId>, score: Vec<f64>, method: &str) -> Result<Picked> {
        Picked::of(subgoals, score).require(method)
    }

    /// A pick without initiation restrictions, possibly empty (a method reading one
    /// repetition's demonstrations may find nothing in them: its set is then empty in
    /// that repetition, as L can be).
    pub fn of(subgoals: Vec<StateId>, score: Vec<f64>) -> Picked {
        let initiation = vec![None; subgoals.len()];
        Picked {
            subgoals,
            score,
            initiation,
        }
    }

    /// The pick, refused when it is empty.
    pub fn require(self, method: &str) -> Result<Picked> {
        if self.subgoals.is_empty() {
            return Err(Error::InvalidRequest(format!(
                "{method} found no subgoal in this world (a subgoal cannot be the destination)"
            )));
        }
        Ok(self)
    }

    /// The subgoals' options: each built like H's ([`build_options`]), then, where an
    /// initiation set is given, defined only there (β = 1 outside it).
    pub fn options(&self, mdp: &Mdp, c: f64, plan: PlanParams) -> Result<Vec<OptionDef>> {
        let mut opts = build_options(mdp, &self.subgoals, c, plan)?;
        for (o, init) in opts.iter_mut().zip(&self.initiation) {
            if let Some(init) = init {
                restrict(o, init);
            }
        }
        Ok(opts)
    }
}

/// Makes `o` undefined (it cannot start, and terminates) outside `init`.
pub fn restrict(o: &mut OptionDef, init: &[bool]) {
    for (s, &inside) in init.iter().enumerate() {
        if !inside {
            o.policy[s] = NO_ACTION;
            o.optimal[s] = ActionSet::default();
        }
    }
}

/// The `k` of `candidates` with the highest `score` (ties: lowest state id).
pub fn top_k(
    candidates: impl IntoIterator<Item = StateId>,
    score: &[f64],
    k: usize,
) -> Vec<StateId> {
    let mut c: Vec<StateId> = candidates.into_iter().collect();
    crate::sort::sort_by(&mut c, |a, b| {
        score[b.idx()].total_cmp(&score[a.idx()]).then(a.cmp(b))
    });
    c.truncate(k);
    c
}
