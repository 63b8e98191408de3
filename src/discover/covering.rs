//! Covering options (Jinnai, Park, Abel & Konidaris 2019, "Discovering options for
//! exploration by minimizing cover time", ICML, Algorithm 1).
//!
//! Repeatedly: take the Fiedler vector f (the eigenvector of the second smallest
//! eigenvalue λ₂) of the current graph's Laplacian, add options between
//! v_min = argmin f and v_max = argmax f, add the edge {v_min, v_max} to the graph, and
//! recompute. Each edge raises the graph's algebraic connectivity the most a single
//! edge can to first order, which bounds the expected cover time. O(rounds · eigensolve).
//!
//! Two readings ([`CoveringVariant`]; a request's `covering` object, [`CoveringParams`],
//! names one with `variant`): the authors' code (jinnaiyuu/Optimal-Options-ICML-2019,
//! `FiedlerOptions`; [`CoveringVariant::AUTHORS`], the default) and the project's reading
//! of the paper ([`CoveringVariant::PROJECT`]). They differ in two fields
//! (docs/decisions.md):
//! - [`CoveringVariant::laplacian`]: the authors' is networkx's `fiedler_vector` and
//!   `algebraic_connectivity`, the combinatorial Laplacian D − A, its Fiedler vector read
//!   as it is. The project's is the normalized Laplacian of [`super::graph`], the same as
//!   eigenoptions', its Fiedler vector x read as the function f = D^{-1/2} x (the
//!   eigenvector of the random-walk Laplacian I − D⁻¹A, same eigenvalue), whose extremes
//!   are the graph's far ends; x itself is scaled by √degree, which on a corridor puts
//!   its maximum one cell in from the end. λ₂ is the chosen Laplacian's.
//! - [`CoveringVariant::k_counts`]: the authors' `k` counts options, each round counting
//!   two (`no += 2` while `no < k`): ⌈k/2⌉ rounds. The project's counts rounds.
//!
//! The other fields are the same in both readings by default:
//! - [`CoveringVariant::directions`]: each round's options. Both (the default): a subgoal
//!   option to each end, as the authors' subgoal options (`GetOption` with
//!   `option_type='subgoal'` makes one to each end of each pair) and the project's
//!   reading (the edge is undirected). Max-to-min: one, to argmin f, the direction of the
//!   authors' point options (`make_point_options` on the `(maxs, mins)` pairs).
//! - [`CoveringVariant::update`]: the edge {argmin f, argmax f} (Algorithm 1; the authors'
//!   default), or argmin f joined to every vertex (their `subgoal=True`, which their
//!   experiments do not call).
//! - [`CoveringVariant::solver`]: how the Fiedler pair is computed above
//!   [`super::eigen::DENSE_MAX`] vertices (below, the dense solve either way):
//!   shift-and-invert inverse iteration, the first graph's Laplacian factored once and
//!   warm-started from the round before's vector ([`super::eigen::inverse`]; the
//!   default), the Fiedler pair alone by Lanczos with the trivial vector deflated, warm
//!   started the same way ([`super::eigen::fiedler`]), or the two smallest pairs by
//!   Lanczos from a cold start. All three meet the same residual; λ₂ agrees to 1e-12,
//!   and the pairs do but where two cells' values lie within the solvers' accuracy.
//!
//! Decisions neither the paper nor the code settles (docs/decisions.md):
//! - Extremes: ties go to the lowest vertex (state id), as `numpy.argmax`; the Fiedler
//!   vector's sign is fixed as in [`super::eigen`], which decides which end is "min" but
//!   not the pair. The authors' sign is networkx's (a random start vector), so which end
//!   is "argmax" is a coin toss there; the pairs as unordered pairs and λ₂ are the
//!   comparable numbers (tests/data/authors/).
//! - A subgoal already chosen, or the destination, is not added again, but its edge
//!   still is.
//! - Point options (`covering.initiation`, [`Start`]): the paper's option starts only at
//!   its origin. Each option here is the subgoal option to its end (built like H's), and
//!   [`Covering::origins`] records its origin. By default ([`Start::Point`]) its
//!   initiation set is the origin alone, apart from where its policy acts
//!   ([`super::Picked::starts`]), so it starts there and runs on to its end as the
//!   paper's does; with [`Start::Widened`] it can start wherever the end can be
//!   reached, which offers it in more states than the paper does.

use super::eigen::inverse::{self, FiedlerSolver};
use super::eigen::{
    fiedler_counted, least_units, least_units_locked, smallest_of_counted, SolveWork, DENSE_MAX,
};
use super::graph::{Graph, LaplacianKind};
use super::{check_k, Picked, MAX_K};
use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::schema::Shape;

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "covering",
    set: "C",
    union: "A+C",
    noun: "covering options",
    label: "covering options (Jinnai et al. 2019)",
    help: "Covering options (Jinnai et al. 2019): options between the Fiedler vector's extremes, the edge between them added each round.",
    set_help:
        "Covering options (Jinnai et al. 2019) as subgoal options, the same in every repetition.",
    union_help: "The primitives and C.",
    build: super::Build::World(build),
    least_work: row_least_work,
};

/// The row's build: the covering options of the world, as subgoals, with the variant
/// the request's `covering` names.
fn build(mdp: &Mdp, p: &super::DiscoverParams, charge: &mut super::Charge) -> Result<super::Found> {
    let variant = p.covering.variant();
    let mut cov = covering_with_counted(mdp, p.k as usize, &variant, charge)?;
    let mut described = variant.described();
    if p.covering.initiation == Start::Point {
        cov.picked.starts = cov.origins.iter().map(|&o| Some(vec![o])).collect();
    }
    if let Some(m) = described.as_object_mut() {
        let name = match p.covering.initiation {
            Start::Point => "point",
            Start::Widened => "widened",
        };
        m.insert("initiation".into(), name.into());
    }
    Ok(super::Found {
        origins: Some(cov.origins),
        lambda2: Some(cov.lambda2),
        pairs: Some(cov.rounds.iter().map(|r| (r.argmax, r.argmin)).collect()),
        variant: Some(described),
        ..super::Found::picked(cov.picked)
    })
}

/// What `k` counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KCounts {
    /// Rounds (the project's: up to 2k options).
    Rounds,
    /// Options, two per round: ⌈k/2⌉ rounds (the authors' code).
    Options,
}

/// Which options a round adds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Directions {
    /// Both: to argmax f and to argmin f (the authors' subgoal options; the project's).
    Both,
    /// One, to argmin f (from argmax f: the authors' point options).
    MaxToMin,
}

/// How a round changes the graph before the next one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GraphUpdate {
    /// The edge {argmin f, argmax f} (Algorithm 1; the authors' default).
    Edge,
    /// argmin f joined to every vertex (the authors' `subgoal=True`).
    Star,
}

/// How the Fiedler pair is computed above [`super::eigen::DENSE_MAX`] vertices (below,
/// the dense solve either way).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// The two smallest pairs by Lanczos from the fixed start vector, every round.
    Cold,
    /// The Fiedler pair alone by Lanczos, the trivial vector deflated, each round
    /// started from the round before's Fiedler vector ([`super::eigen::fiedler`]).
    Warm,
    /// The Fiedler pair alone by shift-and-invert block inverse iteration, the first
    /// graph's Laplacian factored once and each round's edges added by the Woodbury
    /// identity, each round started from the round before's Fiedler vector
    /// ([`super::eigen::inverse`]). With [`GraphUpdate::Star`], which changes every
    /// row, the warm Lanczos of [`Solver::Warm`].
    Inverse,
}

/// Where a covering option can start (`covering.initiation`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// Every state that can reach its end, as a subgoal option.
    Widened,
    /// Its origin alone, the paper's point option (the default): an initiation set
    /// apart from where its policy acts ([`super::Picked::starts`]), so it runs on to
    /// its end from there.
    #[default]
    Point,
}

/// `initiation`'s values.
pub const STARTS: &[(&str, &str)] = &[
    (
        "widened",
        "Each option starts wherever its end can be reached, as a subgoal option.",
    ),
    (
        "point",
        "Each option starts at its origin alone, the paper's point option, and runs on to its end from there.",
    ),
];

/// The two readings, as a request's `covering.variant` names them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reading {
    /// The authors' code ([`CoveringVariant::AUTHORS`]).
    #[default]
    Authors,
    /// The project's reading of the paper ([`CoveringVariant::PROJECT`]).
    Project,
}

crate::schema::plain_param!(
    Reading,
    Option<LaplacianKind>,
    Option<KCounts>,
    Directions,
    GraphUpdate,
    Solver,
    Start
);
crate::de::choices!(
    Reading,
    LaplacianKind,
    KCounts,
    Directions,
    GraphUpdate,
    Solver,
    Start
);

/// `variant`'s values.
pub const READINGS: &[(&str, &str)] = &[
    (
        "authors",
        "The authors' FiedlerOptions (jinnaiyuu/Optimal-Options-ICML-2019): the combinatorial Laplacian D - A, k counting options (two per round).",
    ),
    (
        "project",
        "The project's reading of the paper: the normalized Laplacian, its Fiedler vector read as D^(-1/2)x, k counting rounds.",
    ),
];

/// `laplacian`'s values.
pub const LAPLACIANS: &[(&str, &str)] = &[
    (
        "normalized",
        "I - D^(-1/2) A D^(-1/2), its Fiedler vector x read as D^(-1/2)x (the project's).",
    ),
    (
        "combinatorial",
        "D - A, its Fiedler vector read as it is (networkx's, the authors').",
    ),
];

/// `k_counts`' values.
pub const K_COUNTS: &[(&str, &str)] = &[
    ("rounds", "k rounds, up to 2k options (the project's)."),
    (
        "options",
        "k options, two per round: ceil(k/2) rounds (the authors' no += 2).",
    ),
];

/// `directions`' values.
pub const DIRECTIONS: &[(&str, &str)] = &[
    (
        "both",
        "A subgoal option to each end of the round's pair (the authors' subgoal options; the project's).",
    ),
    (
        "max-to-min",
        "One option, to argmin f, the authors' point option from argmax f (widened to start wherever it can reach argmin f).",
    ),
];

/// `update`'s values.
pub const UPDATES: &[(&str, &str)] = &[
    (
        "edge",
        "The edge between the round's two ends (Algorithm 1, the authors' default).",
    ),
    (
        "star",
        "argmin f joined to every vertex (the authors' subgoal=True).",
    ),
];

/// `solver`'s values.
pub const SOLVERS: &[(&str, &str)] = &[
    (
        "cold",
        "Lanczos for the two smallest pairs from a fixed start, every round.",
    ),
    (
        "warm",
        "Lanczos for the Fiedler pair, the trivial vector deflated, from the round before's vector.",
    ),
    (
        "inverse",
        "Shift-and-invert inverse iteration, the first Laplacian factored once, later edges by Woodbury, from the round before's vector.",
    ),
];

crate::schema::params! {
    /// Covering options' variant, as a request's `covering` gives it (issue 34): a
    /// reading, and each field that may depart from it.
    pub struct CoveringParams {
        help: "Covering options (Jinnai et al. 2019): the authors' code or the project's reading, and the solver.",
        errors: "covering.",
    }
    /// The reading the fields left out follow.
    variant: Reading = Reading::Authors, Shape::Choice(READINGS),
        "Covering options only: the reading that laplacian and k_counts follow where the request leaves them out.";
    /// The Laplacian; `None`: the reading's.
    #[serde(skip_serializing_if = "Option::is_none")]
    laplacian: Option<LaplacianKind> = None, Shape::Choice(LAPLACIANS),
        "The Laplacian whose Fiedler vector is read (left out: the variant's, authors combinatorial, project normalized).";
    /// What `k` counts; `None`: the reading's.
    #[serde(skip_serializing_if = "Option::is_none")]
    k_counts: Option<KCounts> = None, Shape::Choice(K_COUNTS),
        "What k counts (left out: the variant's, authors options, project rounds).";
    /// Each round's options.
    directions: Directions = Directions::Both, Shape::Choice(DIRECTIONS),
        "Each round's options: one to each end, or one to argmin f as the authors' point options.";
    /// How each round changes the graph.
    update: GraphUpdate = GraphUpdate::Edge, Shape::Choice(UPDATES),
        "How each round changes the graph before the next one.";
    /// The eigensolver above 256 states.
    solver: Solver = Solver::Inverse, Shape::Choice(SOLVERS),
        "How the Fiedler pair is found above 256 states (below, a dense solve); all meet the residual 1e-8.";
    /// Where each option can start.
    initiation: Start = Start::Point, Shape::Choice(STARTS),
        "Where each option starts: at its origin alone (the paper's point options), or wherever its end can be reached.";
}

impl CoveringParams {
    /// The variant these parameters name: the reading, with the fields given.
    pub fn variant(&self) -> CoveringVariant {
        let base = match self.variant {
            Reading::Authors => CoveringVariant::AUTHORS,
            Reading::Project => CoveringVariant::PROJECT,
        };
        CoveringVariant {
            laplacian: self.laplacian.unwrap_or(base.laplacian),
            k_counts: self.k_counts.unwrap_or(base.k_counts),
            directions: self.directions,
            update: self.update,
            solver: self.solver,
        }
    }
}

/// A covering-options variant: the authors' code ([`CoveringVariant::AUTHORS`], the
/// default), the project's reading ([`CoveringVariant::PROJECT`]), or any mix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoveringVariant {
    pub laplacian: LaplacianKind,
    pub k_counts: KCounts,
    pub directions: Directions,
    pub update: GraphUpdate,
    pub solver: Solver,
}

impl CoveringVariant {
    /// The project's reading of the paper (module doc), with the cold Lanczos solver:
    /// the results of [`covering`].
    pub const PROJECT: CoveringVariant = CoveringVariant {
        laplacian: LaplacianKind::Normalized,
        k_counts: KCounts::Rounds,
        directions: Directions::Both,
        update: GraphUpdate::Edge,
        solver: Solver::Cold,
    };

    /// The authors' `FiedlerOptions(A, k)`, each pair's two ends as subgoal options (the
    /// authors' subgoal form), with the inverse solver: the default.
    pub const AUTHORS: CoveringVariant = CoveringVariant {
        laplacian: LaplacianKind::Combinatorial,
        k_counts: KCounts::Options,
        directions: Directions::Both,
        update: GraphUpdate::Edge,
        solver: Solver::Inverse,
    };

    /// The reading the variant is: `"authors"` or `"project"` when its Laplacian and its
    /// count are that reading's, else `"mixed"`.
    pub fn name(&self) -> &'static str {
        match (self.laplacian, self.k_counts) {
            (LaplacianKind::Combinatorial, KCounts::Options) => "authors",
            (LaplacianKind::Normalized, KCounts::Rounds) => "project",
            _ => "mixed",
        }
    }

    /// The variant as the `discover` result names it: its [`name`](Self::name) and
    /// every field (written as the request's [`CoveringParams`] would give them, whose
    /// serialiser the schema has already).
    pub fn described(&self) -> serde_json::Value {
        let fields = CoveringParams {
            variant: Reading::Authors,
            laplacian: Some(self.laplacian),
            k_counts: Some(self.k_counts),
            directions: self.directions,
            update: self.update,
            solver: self.solver,
            initiation: Start::Widened,
        };
        // (Where the options start is not the variant's reading: `build` adds it.)
        let mut v = super::named(self.name(), &fields);
        if let Some(m) = v.as_object_mut() {
            m.remove("initiation");
        }
        v
    }
}

impl Default for CoveringVariant {
    fn default() -> Self {
        CoveringParams::default().variant()
    }
}

/// One round: the extremes of the Fiedler vector f and λ₂ of the graph before the
/// round's update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Round {
    pub argmax: StateId,
    pub argmin: StateId,
    pub lambda2: f64,
}

/// The result of covering: the subgoals (option ends) with their origins.
#[derive(Clone, Debug, PartialEq)]
pub struct Covering {
    /// The options as subgoals, in the order added (round by round, v_max first).
    pub picked: Picked,
    /// Per subgoal, the state the paper's point option starts from.
    pub origins: Vec<StateId>,
    /// Per round, the algebraic connectivity λ₂ before its edge was added.
    pub lambda2: Vec<f64>,
    /// Per round, the pair and λ₂.
    pub rounds: Vec<Round>,
}

/// The row's least work: [`least_work`] of the variant the request's `covering` names.
fn row_least_work(_: &Mdp, g: &Graph, p: &super::DiscoverParams) -> u64 {
    least_work(g, p.k as usize, &p.covering.variant())
}

/// `rounds` rounds of covering options on `mdp`'s transition graph (the project's
/// reading).
pub fn covering(mdp: &Mdp, rounds: usize) -> Result<Covering> {
    covering_with(mdp, rounds, &CoveringVariant::PROJECT)
}

/// [`covering`], reporting its work in work units to `charge` as it goes (each part of
/// each round's eigensolve, before it is done); an error from `charge` stops it.
pub fn covering_counted(mdp: &Mdp, rounds: usize, charge: &mut super::Charge) -> Result<Covering> {
    covering_with_counted(mdp, rounds, &CoveringVariant::PROJECT, charge)
}

/// Covering options of `variant`, `k` rounds or options as its [`KCounts`] says.
pub fn covering_with(mdp: &Mdp, k: usize, variant: &CoveringVariant) -> Result<Covering> {
    covering_with_counted(mdp, k, variant, &mut super::uncounted)
}

/// The rounds `k` asks of `variant` (for [`least_work`]; refusals are
/// [`covering_with`]'s).
fn rounds_of(k: usize, variant: &CoveringVariant) -> usize {
    match variant.k_counts {
        KCounts::Rounds => k,
        KCounts::Options => k.div_ceil(2),
    }
}

/// The least work, in work units (`experiment::spec::MAX_WORK`), of covering options
/// of `variant` with `k` on the transition graph `g`, whatever the graph's spectrum:
/// each round's eigensolve at its fewest steps (the dense solve, Lanczos up to its
/// first convergence check: [`least_units`]; the inverse iteration's factorisation
/// and one step a round: [`inverse::least_work`]). What a round really costs depends
/// on how fast the solver converges (a maze's Fiedler vector is slow to find), so the
/// rest is counted as it runs ([`covering_with_counted`]).
pub fn least_work(g: &Graph, k: usize, variant: &CoveringVariant) -> u64 {
    let rounds = rounds_of(k, variant) as u64;
    let (n, edges) = (g.len(), g.n_edges());
    if n < 2 {
        return 0;
    }
    let per_round = match variant.solver {
        _ if n <= DENSE_MAX => least_units(n, edges, 2),
        Solver::Cold => least_units(n, edges, 2),
        Solver::Inverse if variant.update == GraphUpdate::Edge => {
            return inverse::least_work(g, rounds as usize).units(n, edges);
        }
        Solver::Warm | Solver::Inverse => least_units_locked(n, edges, 1, 1),
    };
    rounds * per_round
}

/// [`covering_with`], reporting its work in work units to `charge` as it goes (each
/// part of each round's eigensolve, before it is done); an error from `charge` stops
/// it.
pub fn covering_with_counted(
    mdp: &Mdp,
    k: usize,
    variant: &CoveringVariant,
    charge: &mut super::Charge,
) -> Result<Covering> {
    let rounds = match variant.k_counts {
        KCounts::Rounds => {
            check_k(2 * k).map_err(|_| {
                Error::param(
                    "k",
                    k,
                    format!("must be in 1..={} (up to two options per round)", MAX_K / 2),
                )
            })?;
            k
        }
        KCounts::Options => {
            check_k(k)?;
            k.div_ceil(2)
        }
    };
    let mut g = Graph::of_mdp(mdp)?;
    if g.len() < 2 {
        return Err(Error::InvalidRequest(
            "covering options need a world of at least two connected states".into(),
        ));
    }
    let dest = mdp.destination();
    let (mut subgoals, mut origins) = (Vec::new(), Vec::new());
    let mut out_rounds = Vec::with_capacity(rounds);
    let mut warm: Option<Vec<f64>> = None;
    // Each solve's work in units of the graph as it is then (a round adds edges).
    let mut inverse = match variant.solver {
        // The star changes every vertex's row: no low-rank update (warm Lanczos then).
        Solver::Inverse if g.len() > DENSE_MAX && variant.update == GraphUpdate::Edge => {
            let (n, edges) = (g.len(), g.n_edges());
            let count = &mut |w: SolveWork| charge(w.units(n, edges));
            Some(FiedlerSolver::new_counted(&g, variant.laplacian, count)?)
        }
        _ => None,
    };
    for _ in 0..rounds {
        let (n, edges) = (g.len(), g.n_edges());
        let count = &mut |w: SolveWork| charge(w.units(n, edges));
        let (lambda2, x) = match (variant.solver, &mut inverse) {
            (Solver::Inverse, Some(solver)) => solver.solve_counted(&g, warm.as_deref(), count)?,
            (Solver::Cold, _) => {
                let mut pairs = smallest_of_counted(&g, 2, variant.laplacian, count)?;
                (pairs.values[1], pairs.vectors.swap_remove(1))
            }
            (Solver::Warm | Solver::Inverse, _) => {
                fiedler_counted(&g, variant.laplacian, warm.as_deref(), count)?
            }
        };
        let f: Vec<f64> = match variant.laplacian {
            LaplacianKind::Normalized => {
                let degrees = g.undirected();
                x.iter()
                    .zip(&degrees)
                    .map(|(x, d)| x / (d.len().max(1) as f64).sqrt())
                    .collect()
            }
            LaplacianKind::Combinatorial => x.clone(),
        };
        warm = Some(x);
        let (mut lo, mut hi) = (0, 0);
        for i in 1..f.len() {
            if f[i] < f[lo] {
                lo = i;
            }
            if f[i] > f[hi] {
                hi = i;
            }
        }
        let (a, b) = (g.state(lo), g.state(hi));
        out_rounds.push(Round {
            argmax: b,
            argmin: a,
            lambda2,
        });
        let adds: &[(StateId, StateId)] = match variant.directions {
            Directions::Both => &[(a, b), (b, a)],
            Directions::MaxToMin => &[(b, a)],
        };
        for &(origin, end) in adds {
            if end != dest && !subgoals.contains(&end) {
                subgoals.push(end);
                origins.push(origin);
            }
        }
        match variant.update {
            GraphUpdate::Edge => g.add_edge(lo, hi),
            GraphUpdate::Star => {
                for v in 0..g.len() {
                    g.add_edge(v, lo);
                }
            }
        }
    }
    let score = vec![0.0; mdp.n_states()];
    Ok(Covering {
        picked: Picked::new(subgoals, score, "covering options")?,
        origins,
        lambda2: out_rounds.iter().map(|r| r.lambda2).collect(),
        rounds: out_rounds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Coord, Grid};
    use crate::mdp::Dynamics;

    /// A corridor: the Fiedler vector is monotone, so the first round joins its two
    /// ends, and the edge raises λ₂ (the graph becomes a cycle).
    #[test]
    fn first_round_joins_the_ends_of_a_corridor_and_raises_connectivity() {
        let grid = Grid::from_ascii("G.......\n########").unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let c = covering(&mdp, 2).unwrap();
        let ends = [
            mdp.state_at(Coord::new(0, 0)).unwrap(),
            mdp.state_at(Coord::new(0, 7)).unwrap(),
        ];
        // The destination (0,0) is no subgoal; the end (0,7) is, from (0,0).
        assert_eq!(c.picked.subgoals[0], ends[1]);
        assert_eq!(c.origins[0], ends[0]);
        assert!(c.lambda2[1] > c.lambda2[0] + 1e-6, "{:?}", c.lambda2);
        assert!(covering(&mdp, 0).is_err() && covering(&mdp, 31).is_err());
    }
}
