//! Eigenoptions (Machado, Bellemare & Bowling 2017, "A Laplacian framework for option
//! discovery in reinforcement learning", ICML, §3–4).
//!
//! For each of the k smallest non-trivial eigenvectors e of the normalized Laplacian
//! of the transition graph ([`super::graph`], [`super::eigen`]), and for each of its
//! signs (±e, the paper's "both directions"), one option: the optimal policy of the
//! eigenpurpose r(s, s′) = e\[s′\] − e\[s\] with a terminate action of value 0. In the
//! project's reading of the paper ([`EigenoptionsVariant::PROJECT`], below the
//! default, Machado's code),
//!
//! Q(s, a) = Σ_{s′} T(s, a, s′) (e\[s′\] − e\[s\] + γ V(s′)),  V(s) = max(0, max_a Q(s, a)),
//!
//! by value iteration under the world's own transitions T and discount γ ([`climb`]),
//! V = 0 at the destination (the episode ends there). The option acts where some action has
//! positive value and terminates elsewhere; its initiation set is where it acts (the
//! paper's I: the states where it does not terminate at once). These are not subgoal
//! options ([`crate::options::OptionDef::subgoal`] is None). O(sweeps · S) after the
//! eigensolve.
//!
//! Decisions the paper leaves open in that reading (docs/decisions.md):
//! - Tabular: the eigenvector itself is the state's feature, so the eigenpurpose uses
//!   e directly; the Laplacian is the normalized one of the paper, on the symmetric
//!   adjacency without self-loops.
//! - "Positive value": Q > [`POSITIVE`] (absolute; e has unit norm), so that rounding at
//!   an eigenvector's maximum does not keep an option alive.
//! - Policy ties: the first action in N, S, E, W order within a relative 1e-9 of the
//!   best Q (the expert's tie rule); the optimal-action sets keep every such action.
//! - Value iteration: Jacobi sweeps until no V changes by more than 1e-12, at most
//!   [`MAX_SWEEPS`] (a γ too close to 1 is refused, not run forever).
//! - Option order: e₁ then −e₁, e₂, −e₂, … (ascending eigenvalue; signs fixed as
//!   [`super::eigen`] says, so "+" is the sign whose largest component is positive).
//!
//! Two readings ([`EigenoptionsVariant`]; a request's `eigenoptions` object,
//! [`EigenoptionsParams`], names one with `variant`): Machado's code ([`machado`],
//! mcmachado/options `discoverOptions`; the default) and the project's reading of the
//! paper above. They differ in two fields (docs/decisions.md):
//! - [`EigenoptionsVariant::cells`]: Machado's graph is over every cell, walls included,
//!   which rescales each vector by its wall part ([`machado::all_cells`]); the project's
//!   is the transition graph's states.
//! - [`EigenoptionsVariant::planner`]: Machado's option policy is his policy iteration
//!   on deterministic moves with γ = [`EigenoptionsVariant::gamma`] (0.9), ties within
//!   0.001 to terminate ([`machado::policy_iteration`]); the project's is the value
//!   iteration above, under the world's moves and γ.
//!
//! And in neither by default: [`EigenoptionsVariant::trivial`], whether the trivial
//! eigenvector (λ = 0) is the first of the k. Machado's code counts it; by default it is
//! left out in both readings (docs/decisions.md): on the normalized Laplacian it is
//! √degree, known in closed form, so its options only lead towards or away from walls,
//! and in a world with symmetries its entries are equal over every cell of one degree,
//! so the actions its options take between such cells are decided by rounding.
//! Jinnai et al.'s eigenoption baseline is another method, subgoals at eigenvectors'
//! extremes ([`super::extremes`]).

pub mod machado;

use super::eigen::{least_units, smallest_counted, Eigenpairs, SolveWork};
use super::graph::Graph;
use super::{check_k, MAX_K};
use crate::error::{Error, Result};
use crate::mdp::{Action, Mdp};
use crate::options::{OptionDef, NO_ACTION};
use crate::plan::ActionSet;
use crate::schema::{Num, Shape};

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "eigenoptions",
    set: "E",
    union: "A+E",
    noun: "eigenoptions",
    label: "eigenoptions (Machado et al. 2017)",
    help: "Eigenoptions (Machado et al. 2017): climb the k smallest non-trivial Laplacian eigenvectors, both signs.",
    set_help: "Eigenoptions (Machado et al. 2017): 2k options climbing Laplacian eigenvectors, the same in every repetition.",
    union_help: "The primitives and E.",
    build: super::Build::World(build),
    least_work: row_least_work,
};

/// The row's build: the options of the world's eigenvectors, with the variant the
/// request's `eigenoptions` names.
fn build(mdp: &Mdp, p: &super::DiscoverParams, charge: &mut super::Charge) -> Result<super::Found> {
    let variant = p.eigenoptions.variant();
    let eo = eigenoptions_with_counted(mdp, p.k as usize, &variant, charge)?;
    Ok(super::Found {
        options: eo.options,
        eigenvalues: Some(eo.values),
        eigenvectors: Some(eo.vectors),
        variant: Some(variant.described()),
        ..super::Found::default()
    })
}

/// An action's value must exceed this for the option to act.
pub const POSITIVE: f64 = 1e-10;

/// The most value-iteration sweeps per option.
pub const MAX_SWEEPS: usize = 100_000;

/// The eigenoptions of a world.
#[derive(Clone, Debug, PartialEq)]
pub struct Eigenoptions {
    /// The k eigenvalues, ascending.
    pub values: Vec<f64>,
    /// Per eigenvalue, the eigenvector per state (None for a state outside the graph).
    pub vectors: Vec<Vec<Option<f64>>>,
    /// 2k options: +e₁, −e₁, +e₂, −e₂, …
    pub options: Vec<OptionDef>,
}

/// Which cells the eigenvectors are over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Cells {
    /// The transition graph's states (the project's).
    Free,
    /// Every cell, walls included (Machado's code): the same eigenvalues, each vector
    /// scaled by its wall part ([`machado::all_cells`]).
    All,
}

/// How each option's policy is planned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Planner {
    /// Value iteration under the world's moves and γ; acts where Q > [`POSITIVE`] (the
    /// project's; [`climb`]).
    World,
    /// Machado's policy iteration on deterministic moves with
    /// [`EigenoptionsVariant::gamma`], ties within 0.001 to terminate
    /// ([`machado::policy_iteration`]).
    Machado,
}

/// The two readings, as a request's `eigenoptions.variant` names them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reading {
    /// Machado's code: every cell, his planner.
    #[default]
    Machado,
    /// The project's reading: the transition graph, the world's planner.
    Project,
}

crate::schema::plain_param!(Reading, Option<Cells>, Option<Planner>);
crate::de::choices!(Reading, Cells, Planner);

/// `variant`'s values.
pub const READINGS: &[(&str, &str)] = &[
    (
        "machado",
        "Machado's discoverOptions (mcmachado/options): the graph over every cell, walls included, and his policy iteration.",
    ),
    (
        "project",
        "The project's reading of the paper: the transition graph, and value iteration under the world's moves and gamma.",
    ),
];

/// `cells`' values.
pub const CELLS: &[(&str, &str)] = &[
    ("free", "The transition graph's states (the project's)."),
    (
        "all",
        "Every cell, walls included: the same eigenvalues, each vector with wall entries and of unit norm over all cells (Machado's).",
    ),
];

/// `planner`'s values.
pub const PLANNERS: &[(&str, &str)] = &[
    (
        "world",
        "Value iteration under the world's moves and gamma; the option acts where some action's value exceeds 1e-10 (the project's).",
    ),
    (
        "machado",
        "Machado's policy iteration: deterministic moves, eigenoptions.gamma, evaluation to 0.001, ties within 0.001 to terminate.",
    ),
];

/// The range of Machado's planner's γ.
pub const GAMMA: Num = Num {
    min: 0.0,
    max: 1.0,
    min_open: false,
    max_open: true,
    allowed: "must be in [0, 1)",
};

crate::schema::params! {
    /// Eigenoptions' variant, as a request's `eigenoptions` gives it (issue 34): a
    /// reading, and each field that may depart from it.
    pub struct EigenoptionsParams {
        help: "Eigenoptions (Machado et al. 2017): Machado's code or the project's reading, and whether the trivial eigenvector counts.",
        errors: "eigenoptions.",
    }
    /// The reading the fields left out follow.
    variant: Reading = Reading::Machado, Shape::Choice(READINGS),
        "Eigenoptions only: the reading that cells and planner follow where the request leaves them out.";
    /// The cells; `None`: the reading's.
    #[serde(skip_serializing_if = "Option::is_none")]
    cells: Option<Cells> = None, Shape::Choice(CELLS),
        "The cells the eigenvectors are over (left out: the variant's, machado all, project free).";
    /// The planner; `None`: the reading's.
    #[serde(skip_serializing_if = "Option::is_none")]
    planner: Option<Planner> = None, Shape::Choice(PLANNERS),
        "How each option's policy is planned (left out: the variant's, machado machado, project world).";
    /// Whether the trivial eigenvector is the first of the k.
    trivial: bool = false, Shape::Bool,
        "Whether the trivial eigenvector (eigenvalue 0) is the first of the k, as in Machado's code.";
    /// Machado's planner's γ.
    gamma: f64 = machado::GAMMA, GAMMA.shape(),
        "Discount of Machado's planner (his 0.9); the world's planner uses dynamics.gamma.";
}

impl EigenoptionsParams {
    /// The variant these parameters name: the reading, with the fields given.
    pub fn variant(&self) -> EigenoptionsVariant {
        let base = match self.variant {
            Reading::Machado => EigenoptionsVariant::MACHADO,
            Reading::Project => EigenoptionsVariant::PROJECT,
        };
        EigenoptionsVariant {
            cells: self.cells.unwrap_or(base.cells),
            planner: self.planner.unwrap_or(base.planner),
            trivial: self.trivial,
            gamma: self.gamma,
        }
    }
}

/// An eigenoptions variant: Machado's code ([`EigenoptionsVariant::MACHADO`]), the
/// project's ([`EigenoptionsVariant::PROJECT`]), or a mix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EigenoptionsVariant {
    pub cells: Cells,
    /// Whether the trivial eigenvector (λ = 0) is the first of the k.
    pub trivial: bool,
    pub planner: Planner,
    /// Machado's planner's γ (the world's planner uses the world's).
    pub gamma: f64,
}

impl EigenoptionsVariant {
    /// The project's reading: the results of [`eigenoptions`].
    pub const PROJECT: EigenoptionsVariant = EigenoptionsVariant {
        cells: Cells::Free,
        trivial: false,
        planner: Planner::World,
        gamma: machado::GAMMA,
    };

    /// Machado's `discoverOptions` with `--both` (each eigenvector and its negation),
    /// the trivial eigenvector first as in his code.
    pub const MACHADO: EigenoptionsVariant = EigenoptionsVariant {
        cells: Cells::All,
        trivial: true,
        planner: Planner::Machado,
        gamma: machado::GAMMA,
    };

    /// The reading the variant is: `"machado"` or `"project"` when its cells and its
    /// planner are that reading's, else `"mixed"`.
    pub fn name(&self) -> &'static str {
        match (self.cells, self.planner) {
            (Cells::All, Planner::Machado) => "machado",
            (Cells::Free, Planner::World) => "project",
            _ => "mixed",
        }
    }

    /// The variant as the `discover` result names it: its [`name`](Self::name) and
    /// every field (γ only for Machado's planner, which reads it), written as the
    /// request's [`EigenoptionsParams`] would give them.
    pub fn described(&self) -> serde_json::Value {
        let fields = EigenoptionsParams {
            variant: Reading::Machado,
            cells: Some(self.cells),
            planner: Some(self.planner),
            trivial: self.trivial,
            gamma: self.gamma,
        };
        let mut v = super::named(self.name(), &fields);
        if self.planner == Planner::World {
            if let Some(m) = v.as_object_mut() {
                m.remove("gamma");
            }
        }
        v
    }
}

impl Default for EigenoptionsVariant {
    fn default() -> Self {
        EigenoptionsParams::default().variant()
    }
}

/// The row's least work: [`least_work_with`] of the variant the request's
/// `eigenoptions` names.
fn row_least_work(mdp: &Mdp, g: &Graph, p: &super::DiscoverParams) -> u64 {
    least_work_with(mdp, g, p.k as usize, &p.eigenoptions.variant())
}

/// The least work, in work units, of [`eigenoptions_with`] of `variant` with `k` on
/// `mdp`, whose transition graph is `g`: the eigensolve at its fewest steps (over the
/// graph, or over Machado's free cells) and, per option, one sweep of [`climb`] or one
/// evaluation sweep and improvement pass of Machado's policy iteration. The rest is
/// counted as it runs.
pub fn least_work_with(mdp: &Mdp, g: &Graph, k: usize, variant: &EigenoptionsVariant) -> u64 {
    let skip = usize::from(!variant.trivial);
    let cells = machado::Cells::of_mdp(mdp);
    let solve = match variant.cells {
        Cells::Free => least_units(g.len(), g.n_edges(), k + skip),
        Cells::All => match machado::free_graph(&cells) {
            Ok((_, _, free)) => least_units(free.len(), free.n_edges(), k + skip),
            Err(_) => 0,
        },
    };
    let per_option = match variant.planner {
        Planner::World => sweep_units(transitions(mdp)),
        Planner::Machado => machado::least_solve_units(&cells),
    };
    solve + 2 * k as u64 * per_option
}

/// Work units per transition of one value-iteration sweep of [`climb`] (`cargo run
/// --release --example bench_work`).
pub const UNITS_PER_TRANSITION: f64 = 0.15;

/// The least work, in work units (`experiment::spec::MAX_WORK`), of the project's
/// eigenoptions of `k` eigenvectors on a graph of `n` states and `edges` edges, in a
/// world of `transitions` (state, action, successor) triples: the eigensolve at its
/// fewest steps and one sweep of each of the 2k climbs (a variant's:
/// [`least_work_with`]).
pub fn least_work(n: usize, edges: usize, transitions: usize, k: usize) -> u64 {
    least_units(n, edges, k + 1) + 2 * k as u64 * sweep_units(transitions)
}

/// One sweep of [`climb`] over `transitions` triples, in work units.
fn sweep_units(transitions: usize) -> u64 {
    (transitions as f64 * UNITS_PER_TRANSITION).ceil() as u64
}

/// The (state, action, successor) triples of `mdp`: what one sweep reads.
pub fn transitions(mdp: &Mdp) -> usize {
    (0..mdp.n_states() as u32)
        .flat_map(|s| Action::ALL.map(|a| mdp.transitions(crate::mdp::StateId(s), a).count()))
        .sum()
}

/// The eigenoptions of the `k` smallest non-trivial eigenvectors (2k options).
pub fn eigenoptions(mdp: &Mdp, k: usize) -> Result<Eigenoptions> {
    eigenoptions_with(mdp, k, &EigenoptionsVariant::PROJECT)
}

/// [`eigenoptions`], reporting its work in work units to `charge` as it goes (the
/// eigensolve's parts, each climb's sweeps); an error from `charge` stops it.
pub fn eigenoptions_counted(
    mdp: &Mdp,
    k: usize,
    charge: &mut super::Charge,
) -> Result<Eigenoptions> {
    eigenoptions_with_counted(mdp, k, &EigenoptionsVariant::PROJECT, charge)
}

/// The eigenoptions of `variant`: k eigenvectors (from the trivial one or the first
/// non-trivial one), 2k options.
pub fn eigenoptions_with(
    mdp: &Mdp,
    k: usize,
    variant: &EigenoptionsVariant,
) -> Result<Eigenoptions> {
    eigenoptions_with_counted(mdp, k, variant, &mut super::uncounted)
}

/// [`eigenoptions_with`], reporting its work in work units to `charge` as it goes (the
/// eigensolve's parts, each option's sweeps or policy-iteration passes).
pub fn eigenoptions_with_counted(
    mdp: &Mdp,
    k: usize,
    variant: &EigenoptionsVariant,
    charge: &mut super::Charge,
) -> Result<Eigenoptions> {
    let project_like = EigenoptionsVariant {
        gamma: EigenoptionsVariant::PROJECT.gamma,
        ..*variant
    };
    if project_like == EigenoptionsVariant::PROJECT {
        return project(mdp, k, charge);
    }
    check_k(2 * k).map_err(|_| {
        Error::param(
            "k",
            k,
            format!("must be in 1..={} (two options per eigenvector)", MAX_K / 2),
        )
    })?;
    if variant.planner == Planner::Machado {
        GAMMA.check("eigenoptions.gamma", variant.gamma)?;
    }
    let g = Graph::of_mdp(mdp)?;
    let skip = usize::from(!variant.trivial);
    let cells = machado::Cells::of_mdp(mdp);
    let n = match variant.cells {
        Cells::All => mdp.n_states(),
        Cells::Free => g.len(),
    };
    if k + skip > n {
        return Err(Error::param(
            "k",
            k,
            format!(
                "this world's graph has {n} states, so at most {} {}eigenvectors",
                n - skip,
                if skip == 1 { "non-trivial " } else { "" }
            ),
        ));
    }
    // Per vector: per cell (for Machado's planner) and per state.
    let (values, per_cell): (Vec<f64>, Vec<Vec<f64>>) = match variant.cells {
        Cells::All => machado::all_cells_counted(&cells, k + skip, charge)?,
        Cells::Free => {
            let (n, edges) = (g.len(), g.n_edges());
            let count = &mut |w: SolveWork| charge(w.units(n, edges));
            let Eigenpairs { values, vectors } = smallest_counted(&g, k + skip, count)?;
            let per_cell = vectors
                .iter()
                .map(|x| {
                    let mut e = vec![0.0; cells.wall.len()];
                    for (i, st) in cells.state.iter().enumerate() {
                        if let Some(v) = st.and_then(|s| g.vertex(s)) {
                            e[i] = x[v];
                        }
                    }
                    e
                })
                .collect();
            (values, per_cell)
        }
    };
    let mut out = Eigenoptions {
        values: values[skip..].to_vec(),
        vectors: Vec::with_capacity(k),
        options: Vec::with_capacity(2 * k),
    };
    for e in &per_cell[skip..] {
        // Defined on every free cell over all cells, on the graph's states otherwise.
        let mut per_state = vec![None; mdp.n_states()];
        for (i, st) in cells.state.iter().enumerate() {
            if let Some(s) = st {
                if variant.cells == Cells::All || g.vertex(*s).is_some() {
                    per_state[s.idx()] = Some(e[i]);
                }
            }
        }
        for sign in [1.0, -1.0] {
            out.options.push(match variant.planner {
                Planner::World => {
                    let es: Vec<f64> = per_state
                        .iter()
                        .map(|x| x.map_or(0.0, |x| sign * x))
                        .collect();
                    climb_counted(mdp, &g, &es, charge)?
                }
                Planner::Machado => {
                    let signed: Vec<f64> = e.iter().map(|x| sign * x).collect();
                    let pi = machado::solve_counted(&cells, &signed, variant.gamma, charge)?.0;
                    machado::option_of(mdp, &cells, &pi)
                }
            });
        }
        out.vectors.push(per_state);
    }
    Ok(out)
}

/// The project's eigenoptions, as ever.
fn project(mdp: &Mdp, k: usize, charge: &mut super::Charge) -> Result<Eigenoptions> {
    check_k(2 * k).map_err(|_| {
        Error::param(
            "k",
            k,
            format!("must be in 1..={} (two options per eigenvector)", MAX_K / 2),
        )
    })?;
    let g = Graph::of_mdp(mdp)?;
    if k + 1 > g.len() {
        return Err(Error::param(
            "k",
            k,
            format!(
                "this world's graph has {} states, so at most {} non-trivial eigenvectors",
                g.len(),
                g.len() - 1
            ),
        ));
    }
    let (n, edges) = (g.len(), g.n_edges());
    let count = &mut |w: SolveWork| charge(w.units(n, edges));
    let Eigenpairs { values, vectors } = smallest_counted(&g, k + 1, count)?;
    let mut out = Eigenoptions {
        values: values[1..].to_vec(),
        vectors: Vec::with_capacity(k),
        options: Vec::with_capacity(2 * k),
    };
    for v in &vectors[1..] {
        let mut per_state = vec![None; mdp.n_states()];
        for (i, &x) in v.iter().enumerate() {
            per_state[g.state(i).idx()] = Some(x);
        }
        for sign in [1.0, -1.0] {
            let e: Vec<f64> = per_state
                .iter()
                .map(|x| x.map_or(0.0, |x| sign * x))
                .collect();
            out.options.push(climb_counted(mdp, &g, &e, charge)?);
        }
        out.vectors.push(per_state);
    }
    Ok(out)
}

/// The option that climbs `e` (per state; only the graph's states are used).
pub fn climb(mdp: &Mdp, g: &Graph, e: &[f64]) -> Result<OptionDef> {
    climb_counted(mdp, g, e, &mut super::uncounted)
}

/// [`climb`], charging each sweep's work before it.
fn climb_counted(mdp: &Mdp, g: &Graph, e: &[f64], charge: &mut super::Charge) -> Result<OptionDef> {
    let per_sweep = sweep_units(transitions(mdp));
    let n = mdp.n_states();
    let dest = mdp.destination();
    let gamma = mdp.gamma();
    let inside: Vec<bool> = (0..n)
        .map(|s| g.vertex(crate::mdp::StateId(s as u32)).is_some())
        .collect();
    let q = |v: &[f64], s: usize, a: Action| -> f64 {
        mdp.transitions(crate::mdp::StateId(s as u32), a)
            .map(|(t, p)| p * (e[t.idx()] - e[s] + gamma * v[t.idx()]))
            .sum()
    };
    let mut v = vec![0.0; n];
    let mut next = vec![0.0; n];
    let mut sweeps = 0;
    loop {
        charge(per_sweep)?;
        let mut change: f64 = 0.0;
        for s in 0..n {
            if !inside[s] || s == dest.idx() {
                next[s] = 0.0;
                continue;
            }
            let best = Action::ALL
                .iter()
                .map(|&a| q(&v, s, a))
                .fold(0.0f64, f64::max);
            change = change.max((best - v[s]).abs());
            next[s] = best;
        }
        std::mem::swap(&mut v, &mut next);
        sweeps += 1;
        if change <= 1e-12 {
            break;
        }
        if sweeps >= MAX_SWEEPS {
            return Err(Error::InvalidRequest(format!(
                "an eigenoption's value iteration did not converge in {MAX_SWEEPS} sweeps: lower dynamics.gamma (now {gamma})"
            )));
        }
    }
    let mut policy = vec![NO_ACTION; n];
    let mut optimal = vec![ActionSet::default(); n];
    for s in 0..n {
        if !inside[s] || s == dest.idx() {
            continue;
        }
        let qs: Vec<f64> = Action::ALL.iter().map(|&a| q(&v, s, a)).collect();
        let best = qs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if best <= POSITIVE {
            continue;
        }
        let mut set = 0u8;
        for (a, &x) in qs.iter().enumerate() {
            if x >= best - 1e-9 * best.abs() {
                set |= 1 << a;
            }
        }
        optimal[s] = ActionSet(set);
        policy[s] = set.trailing_zeros() as u8;
    }
    Ok(OptionDef {
        subgoal: None,
        policy,
        optimal,
        sequence: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::{Dynamics, StateId};

    /// On a corridor with p = 1 and e increasing to the east, the option walks east
    /// everywhere and stops at the east end (where nothing climbs further).
    #[test]
    fn option_climbs_its_vector_and_stops_at_the_top() {
        let grid = Grid::from_ascii("G.....\n######").unwrap();
        let d = Dynamics {
            p_intended: 1.0,
            ..Dynamics::default()
        };
        let mdp = Mdp::new(&grid, d).unwrap();
        let g = Graph::of_mdp(&mdp).unwrap();
        let e: Vec<f64> = (0..6).map(|i| i as f64 * 0.1).collect();
        let o = climb(&mdp, &g, &e).unwrap();
        let east = Action::East as u8;
        assert_eq!(o.policy, vec![NO_ACTION, east, east, east, east, NO_ACTION]);
        let west = climb(&mdp, &g, &e.iter().map(|x| -x).collect::<Vec<_>>()).unwrap();
        // Westward it would enter G, where the episode (and the value) ends: from 1 the
        // step into G still gains e[1] − e[0] > 0, so it acts there too.
        assert_eq!(west.policy[1], Action::West as u8);
        assert_eq!(west.policy[5], Action::West as u8);
    }

    #[test]
    fn eigenoptions_come_in_sign_pairs_and_k_is_bounded() {
        let grid = Grid::from_ascii("G..\n...").unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let eo = eigenoptions(&mdp, 2).unwrap();
        assert_eq!((eo.values.len(), eo.options.len()), (2, 4));
        assert!(eo.values[0] > 1e-9);
        for o in &eo.options {
            assert!(o.subgoal.is_none());
            assert!((0..6).any(|s| o.can_start(StateId(s))));
            assert!(!o.can_start(mdp.destination()));
        }
        assert!(eigenoptions(&mdp, 6).is_err(), "6 states: at most 5");
        assert!(eigenoptions(&mdp, 0).is_err());
    }
}
