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

use crate::agents::MAX_OPTIONS;
use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::{build_options, OptionDef, NO_ACTION};
use crate::plan::{ActionSet, PlanParams};

/// The most subgoals a method may be asked for: an option set holds
/// [`MAX_OPTIONS`] options, four of them the primitives.
pub const MAX_K: usize = MAX_OPTIONS - 4;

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
        if subgoals.is_empty() {
            return Err(Error::InvalidRequest(format!(
                "{method} found no subgoal in this world (a subgoal cannot be the destination)"
            )));
        }
        let initiation = vec![None; subgoals.len()];
        Ok(Picked {
            subgoals,
            score,
            initiation,
        })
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
    c.sort_by(|a, b| score[b.idx()].total_cmp(&score[a.idx()]).then(a.cmp(b)));
    c.truncate(k);
    c
}
