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
//! - [`extremes`]: Jinnai et al.'s eigenoption baseline, options to the extremes of
//!   eigenvectors of D − A.
//! - [`bpe`]: byte-pair encoding of the demonstrations' actions into open-loop macros
//!   (Yunis et al. 2023; issue 33). Not subgoal options, and not Markov: the agents run
//!   each macro's fixed sequence of actions.
//! - [`planted`]: boundary precision, recall and F1 and subgoal recovery against the
//!   waypoint expert's planted structure (issue 33), the measures alone.
//! - [`cloning`]: behavioural cloning as one option, the demonstrations' most frequent
//!   action per state (issue 33). Not a subgoal option.
//! - [`ddo`]: tabular Deep Discovery of Options, K options and a meta-policy fitted to
//!   the demonstrations by EM (Fox et al. 2017; issue 33). Not subgoal options.
//! - [`changepoint`]: Bayesian changepoint segmentation of the demonstrations with a
//!   goal-directed likelihood (Adams & MacKay 2007; issue 33), its segment ends reduced
//!   to subgoals as L's are.
//!
//! All but eigenoptions give subgoals, whose options are built like H's, L's and R's
//! ([`crate::options::build_options`]); [`graph`] and [`eigen`] are shared. The graph
//! methods run as their authors' code defines them unless a documented reason says
//! otherwise, and their parameters ([`DiscoverParams`]'s `covering`, `eigenoptions`,
//! `betweenness`) also give the project's first reading of each paper (issue 34).
//!
//! [`METHODS`] is the one list of them: a row ([`MethodRow`]) per method, declared in
//! the method's own file (`ROW`) with its name, its sets' names and help, its label
//! and how it is built. The option sets (`agents::SETS`), the experiments, the
//! `discover` stage and the `schema` stage all read it, so a new method is one file
//! and one entry here (`docs/extending.md`).

pub mod betweenness;
pub mod bpe;
pub mod changepoint;
pub mod cloning;
pub mod covering;
pub mod ddo;
pub mod diverse_density;
pub mod eigen;
pub mod eigenoptions;
pub mod extremes;
pub mod graph;
pub mod planted;
pub mod visits;

pub use graph::Graph;

/// Worlds and demonstrations the methods' unit tests share.
#[cfg(test)]
pub(crate) mod fixtures {
    use crate::demos::Demonstration;
    use crate::grid::Grid;
    use crate::mdp::{Action, Dynamics, Mdp, StateId};

    /// A corridor: states 0..5 left to right, the destination at 5.
    pub fn corridor() -> Mdp {
        Mdp::new(
            &Grid::from_ascii(".....G\n######").unwrap(),
            Dynamics::default(),
        )
        .unwrap()
    }

    /// A demonstration of `steps` (state, action) ending in `last`.
    pub fn demo(steps: &[(u32, Action)], last: u32) -> Demonstration {
        Demonstration {
            steps: steps.iter().map(|&(s, a)| (StateId(s), a)).collect(),
            final_state: StateId(last),
        }
    }
}

use crate::demos::Demonstration;

use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::{build_options, OptionDef, NO_ACTION};
use crate::plan::{ActionSet, PlanParams};

/// The most subgoals a method may be asked for: an option set holds 64 options
/// (`agents::MAX_OPTIONS`, downstream, so tested equal rather than imported), four of
/// them the primitives.
pub const MAX_K: usize = 60;

/// The default number of subgoals (eigenvectors for E, options for C and EX).
pub const K_DEFAULT: u32 = 4;

/// The discovery methods, in the order the sets, the schema and the page list them.
#[cfg(feature = "discover")]
pub const METHODS: &[MethodRow] = &[
    visits::ROW,
    diverse_density::ROW,
    betweenness::ROW,
    eigenoptions::ROW,
    covering::ROW,
    extremes::ROW,
    cloning::ROW,
    ddo::ROW,
    changepoint::ROW,
    bpe::ROW,
];
/// Without the `discover` feature (the page's first module) there are no methods: the
/// table's build functions would otherwise keep every method's code in the module.
#[cfg(not(feature = "discover"))]
pub const METHODS: &[MethodRow] = &[];

/// One discovery method, as [`METHODS`] lists it.
#[derive(Clone, Copy, Debug)]
pub struct MethodRow {
    /// The `discover` stage's name of the method (`"visits"`).
    pub name: &'static str,
    /// The name of its option set (`"V"`) and of that set with the primitives (`"A+V"`).
    pub set: &'static str,
    pub union: &'static str,
    /// What the method is called in errors (`"visit frequency"`).
    pub noun: &'static str,
    /// The page's label of it: the method and its paper.
    pub label: &'static str,
    /// One line on the method (the `discover` stage's choices of `method`).
    pub help: &'static str,
    /// One line on its set, and on the set with the primitives.
    pub set_help: &'static str,
    pub union_help: &'static str,
    /// How the method finds its options.
    pub build: Build,
    /// The least work, in work units (`experiment::spec::MAX_WORK`), that one build
    /// does on the world `mdp` of transition graph `g`, whatever its demonstrations and
    /// random draws: what a run is certain to spend on it, so that a run certainly over
    /// the work limit is refused before it starts (the rest is counted as it runs,
    /// through the build's [`Charge`]).
    pub least_work: fn(&Mdp, &Graph, &DiscoverParams) -> u64,
}

/// A work counter's charge: a build calls it with each part's work, in work units,
/// before doing that part (or after a bounded one), and stops with its error, which
/// says the run's work limit is passed.
pub type Charge<'a> = dyn FnMut(u64) -> Result<()> + 'a;

/// A charge that counts nothing, for the callers without a work counter.
pub fn uncounted(_: u64) -> Result<()> {
    Ok(())
}

/// How a method finds its options, which says whether they are rebuilt in every
/// repetition. Each build reports its work to the [`Charge`] it is given as it goes.
#[derive(Clone, Copy)]
pub enum Build {
    /// From one repetition's demonstrations (and the repetition's seed): its set is
    /// rebuilt in every repetition. The pick may be empty.
    Demos(fn(&Mdp, &[Demonstration], &DiscoverParams, u64, &mut Charge) -> Result<Picked>),
    /// From the world alone: the same options in every repetition.
    World(fn(&Mdp, &DiscoverParams, &mut Charge) -> Result<Found>),
}

impl std::fmt::Debug for Build {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Build::Demos(_) => "Demos",
            Build::World(_) => "World",
        })
    }
}

impl MethodRow {
    /// Whether the method reads each repetition's demonstrations (so its options are
    /// rebuilt in each repetition).
    pub fn per_repetition(&self) -> bool {
        matches!(self.build, Build::Demos(_))
    }
}

/// A discovery method, by its place in [`METHODS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Method(usize);

impl Method {
    /// Every method, in [`METHODS`]' order.
    pub fn all() -> impl Iterator<Item = Method> {
        (0..METHODS.len()).map(Method)
    }

    /// The method the `discover` stage calls `name`.
    pub fn named(name: &str) -> Option<Method> {
        // (Through `black_box`: a loop over the table, not one unrolled per row.)
        let rows: &[MethodRow] = std::hint::black_box(METHODS);
        rows.iter().position(|r| r.name == name).map(Method)
    }

    /// The method at place `i` of [`METHODS`] (for constant tables; `i` must be in
    /// range).
    pub const fn at(i: usize) -> Method {
        Method(i)
    }

    /// Its row.
    pub fn row(self) -> &'static MethodRow {
        &METHODS[self.0]
    }

    /// Its place in [`METHODS`].
    pub fn index(self) -> usize {
        self.0
    }

    /// See [`MethodRow::per_repetition`].
    pub fn per_repetition(self) -> bool {
        self.row().per_repetition()
    }
}

/// What a method built from the world alone found: subgoals (with scores and
/// initiation sets), or options that are not subgoal options, and what the `discover`
/// stage shows besides.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Found {
    /// The subgoals; `None` when the method's options are not subgoal options.
    pub picked: Option<Picked>,
    /// The options, when they are not subgoal options (eigenoptions).
    pub options: Vec<OptionDef>,
    /// Covering, eigenoption extremes: per subgoal, the state the paper's point option
    /// starts from.
    pub origins: Option<Vec<StateId>>,
    /// Covering: per round, its pair (argmax f, argmin f); eigenoption extremes: per
    /// eigenvector.
    pub pairs: Option<Vec<(StateId, StateId)>>,
    /// Covering: per round, the algebraic connectivity λ₂ before its edge was added.
    pub lambda2: Option<Vec<f64>>,
    /// Eigenoptions: the eigenvalues used.
    pub eigenvalues: Option<Vec<f64>>,
    /// Eigenoptions: per eigenvalue, the eigenvector per state (None outside the graph).
    pub eigenvectors: Option<Vec<Vec<Option<f64>>>>,
    /// The variant the method ran: its parameters as the `discover` result names them
    /// ([`named`]).
    pub variant: Option<serde_json::Value>,
}

/// A method's variant as the `discover` result names it: `name` (the reading, if it has
/// one: `"authors"`, `"project"`, `"mixed"`) in place of the shorthand `variant`, beside
/// every other field of `fields` (a method's request parameters, fully given).
pub fn named<T: serde::Serialize>(name: &str, fields: &T) -> serde_json::Value {
    let mut v = serde_json::to_value(fields).unwrap_or(serde_json::Value::Null);
    if let Some(m) = v.as_object_mut() {
        m.remove("variant");
        if !name.is_empty() {
            m.insert("name".into(), name.into());
        }
    }
    v
}

impl Found {
    /// A method's subgoals alone.
    pub fn picked(p: Picked) -> Found {
        Found {
            picked: Some(p),
            ..Found::default()
        }
    }
}

/// The range of `k`.
pub const K: crate::schema::Int = crate::schema::Int::worded(1, MAX_K as u64, "must be in 1..=60");

crate::schema::params! {
    /// The parameters of the discovery methods in an experiment's sets V, DD, B, E, C
    /// and EX.
    pub struct DiscoverParams {
        help: "The option-discovery methods (issue 20): how many subgoals or options, and each method's own parameters.",
        errors: "",
    }
    /// Subgoals for V, DD and B (at most this many); eigenvectors for E (2k options);
    /// options for C (two per round, ⌈k/2⌉ rounds; or rounds, as `covering.k_counts`
    /// says) and EX (two per eigenvector, k/2 eigenvectors).
    k: u32 = K_DEFAULT, K.shape(),
        "Subgoals at most (visits, diverse density, betweenness), eigenvectors (eigenoptions: 2 options each, at most 30) or options (covering, eigen-extremes: 2 per round or vector).";
    /// V's initiation sets.
    initiation: visits::Initiation = visits::Initiation::Precede,
        crate::schema::Shape::Choice(INITIATIONS),
        "Visit frequency only: the initiation set of each subgoal's option.";
    /// How V's precede sets are used.
    precede: visits::Precede = visits::Precede::Cut,
        crate::schema::Shape::Choice(PRECEDES),
        "Visit frequency with initiation precede only: whether the option's policy is cut to the precede set or the set is where the option starts.";
    /// DD's negative bags and noisy-or.
    dd: diverse_density::DdParams = diverse_density::DdParams::default(),
        crate::schema::Shape::Object(<diverse_density::DdParams as crate::schema::Describe>::NAME),
        "Diverse density only: the negative bags and the noisy-or.";
    /// B's pairs and neighbourhood.
    betweenness: betweenness::BetweennessParams = betweenness::BetweennessParams::default(),
        crate::schema::Shape::Object(<betweenness::BetweennessParams as crate::schema::Describe>::NAME),
        "Betweenness only: the pairs counted and the neighbourhood a subgoal is a maximum of.";
    /// E's variant.
    eigenoptions: eigenoptions::EigenoptionsParams = eigenoptions::EigenoptionsParams::default(),
        crate::schema::Shape::Object(<eigenoptions::EigenoptionsParams as crate::schema::Describe>::NAME),
        "Eigenoptions only: Machado's code or the project's reading, and whether the trivial eigenvector counts.";
    /// C's variant.
    covering: covering::CoveringParams = covering::CoveringParams::default(),
        crate::schema::Shape::Object(<covering::CoveringParams as crate::schema::Describe>::NAME),
        "Covering options only: the authors' code or the project's reading, and the solver.";
    /// DDO's options and EM.
    ddo: ddo::DdoParams = ddo::DdoParams::default(),
        crate::schema::Shape::Object(<ddo::DdoParams as crate::schema::Describe>::NAME),
        "DDO only: the options K, the EM's iterations, tolerance and smoothing, and where each option acts.";
    /// CP's model.
    changepoint: changepoint::ChangepointParams = changepoint::ChangepointParams::default(),
        crate::schema::Shape::Object(<changepoint::ChangepointParams as crate::schema::Describe>::NAME),
        "Changepoint segmentation only: the hazard, the expert's rationality and how its ties count.";
    /// BPE's merges and macros.
    bpe: bpe::BpeParams = bpe::BpeParams::default(),
        crate::schema::Shape::Object(<bpe::BpeParams as crate::schema::Describe>::NAME),
        "Byte-pair encoding only: the merges made and the macros kept.";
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

crate::schema::plain_param!(visits::Initiation, visits::Precede);
crate::de::choices!(visits::Initiation, visits::Precede);

/// `precede`'s values.
pub const PRECEDES: &[(&str, &str)] = &[
    (
        "cut",
        "The option's policy is cut to the precede set: it starts only there and terminates on leaving it (Stolle & Precup 2002).",
    ),
    (
        "start",
        "The precede set is the option's initiation set alone: it starts only there and runs on to its subgoal wherever its policy acts (Sutton, Precup & Singh 1999).",
    ),
];

/// Checks a requested number of subgoals or options.
pub fn check_k(k: usize) -> Result<()> {
    K.check_usize("k", k).map(drop)
}

/// The subgoals a method picked, the score it ranked states by, and the initiation
/// set it gives each subgoal's option (None: the subgoal options' own rule).
#[derive(Clone, Debug, PartialEq)]
pub struct Picked {
    pub subgoals: Vec<StateId>,
    /// Per state (0 or −∞ for states the method does not score).
    pub score: Vec<f64>,
    /// Per subgoal: whether each state is in its option's initiation set, which its
    /// policy is cut to (it cannot start, and terminates, outside it).
    pub initiation: Vec<Option<Vec<bool>>>,
    /// Per subgoal: the states its option can start from, an initiation set apart from
    /// where its policy acts (`options::Initiation`: the option runs on outside it);
    /// None: wherever its policy acts. Covering's point options
    /// (`covering.initiation: "point"`), V's precede sets with `precede: "start"`.
    pub starts: Vec<Option<Vec<StateId>>>,
    /// Options that are not subgoal options (behavioural cloning's), after the
    /// subgoals' options in the set; each may start wherever its policy acts.
    pub options: Vec<OptionDef>,
    /// Per demonstration read, the step indices at which the method ends one piece of
    /// it and starts the next (a segmentation's boundaries), for the boundary F1
    /// against planted switch points (`planted::boundaries`). None: the method does
    /// not segment, and its boundaries are the steps at which a demonstration stands
    /// on one of its subgoals ([`subgoal_boundaries`]).
    pub boundaries: Option<Vec<Vec<usize>>>,
    /// What a method that fits a model says of its fit, for the `discover` result's
    /// `fit` (DDO: its EM's iterations, whether it converged, its log-likelihood).
    pub fit: Option<serde_json::Value>,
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
        let starts = vec![None; subgoals.len()];
        Picked {
            subgoals,
            score,
            initiation,
            starts,
            options: Vec::new(),
            boundaries: None,
            fit: None,
        }
    }

    /// The pick, refused when it is empty (no subgoal and no other option).
    pub fn require(self, method: &str) -> Result<Picked> {
        if self.subgoals.is_empty() && self.options.is_empty() {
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
        opts.extend(self.options.iter().cloned());
        Ok(opts)
    }
}

impl Picked {
    /// The initiation sets of `options` (the pick's subgoals' options, in order):
    /// per subgoal, its `starts` within the domain of its option's policy (a start
    /// where the policy does not act, such as the destination, is dropped), else the
    /// whole domain; empty when no subgoal has starts.
    pub fn initiation_sets(&self, options: &[OptionDef]) -> Vec<crate::options::Initiation> {
        use crate::options::Initiation;
        if self.starts.iter().all(Option::is_none) {
            return Vec::new();
        }
        (options.iter().zip(&self.starts))
            .map(|(o, starts)| match starts {
                None => Initiation::Domain,
                Some(v) => Initiation::states(
                    v.iter()
                        .copied()
                        .filter(|s| o.policy[s.idx()] != NO_ACTION)
                        .collect(),
                ),
            })
            .collect()
    }
}

/// The boundaries of a method that does not segment: per demonstration, the steps at
/// which it stands on one of `subgoals` (where a subgoal option would end), its first
/// step excepted.
pub fn subgoal_boundaries(demos: &[Demonstration], subgoals: &[StateId]) -> Vec<Vec<usize>> {
    demos
        .iter()
        .map(|d| {
            (d.states().enumerate())
                .skip(1)
                .filter(|(_, s)| subgoals.contains(s))
                .map(|(i, _)| i)
                .collect()
        })
        .collect()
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
