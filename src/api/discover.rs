//! The `discover` stage (issue 20): one option-discovery method on one world, its
//! options as cells. See `docs/options.md` ("Other ways to find options") for the
//! request and result, and [`crate::discover`] for the methods.
//!
//! Deterministic (no timings), so native and wasm give the same bytes.

use serde::Serialize;
use serde_json::{Map, Value};

use super::options::DEMONSTRATIONS;
use super::request::{default_json, key, opt, raw, request, with, Flat, Group, Request};
use super::world::{demos_json, parse_demos, DemoJson, DEMOS, PLAN};
use super::{cell, cells, World};
use crate::demos::{self, DemoParams};
use crate::discover::planted::{self, PlantedParams};
use crate::discover::{subgoal_boundaries, Build, DiscoverParams, Method, Picked, METHODS};
use crate::error::{Error, Result};
use crate::experiment::spec::SetParams;
use crate::experiment::work::{WorkCounter, DISCOVER_LOWER};
use crate::mdp::{Mdp, StateId};
use crate::options::KeptBank;
use crate::options::OptionDef;
use crate::plan::{PlanParams, Planner};
use crate::schema::{Key, Shape};

/// The stage's own method beside the discovery methods ([`METHODS`]): the request's
/// subgoals, measured like a method's (name, label, help).
pub const OWN_SUBGOALS: (&str, &str, &str) = (
    "subgoals",
    "the request's own subgoals",
    "The request's own subgoals (H, or any cells such as a learned L), built like H's options: to measure a fixed set beside the methods.",
);

/// The stage's methods, as requests name them: (name, help), the discovery methods
/// in [`METHODS`]' order and then [`OWN_SUBGOALS`].
pub const METHOD_CHOICES: &[(&str, &str)] = &{
    let mut out = [(OWN_SUBGOALS.0, OWN_SUBGOALS.2); METHODS.len() + 1];
    let mut i = 0;
    while i < METHODS.len() {
        out[i] = (METHODS[i].name, METHODS[i].help);
        i += 1;
    }
    out
};

/// A `discover` result (see `docs/options.md`, "Other ways to find options"): the
/// method's subgoals and scores (or eigenvectors, or covering's origins), its options,
/// and their quality when asked.
#[derive(Default, Serialize)]
struct DiscoverResult {
    method: String,
    /// The variant the method ran (covering, eigenoptions, betweenness): its reading's
    /// name and every parameter.
    #[serde(skip_serializing_if = "Option::is_none")]
    variant: Option<Value>,
    /// A fitted model's account of its fit (DDO: iterations, converged, log-likelihood).
    #[serde(skip_serializing_if = "Option::is_none")]
    fit: Option<Value>,
    subgoals: Vec<[usize; 2]>,
    /// Per state: its row, its column and its score (null where not finite: ln DD = −∞).
    #[serde(skip_serializing_if = "Option::is_none")]
    scores: Option<Vec<(usize, usize, Option<f64>)>>,
    /// The demonstrations read (visits, diverse density).
    #[serde(skip_serializing_if = "Option::is_none")]
    demonstrations: Option<Vec<DemoJson>>,
    /// Covering, eigen-extremes: per subgoal, the cell the paper's point option starts
    /// from.
    #[serde(skip_serializing_if = "Option::is_none")]
    origins: Option<Vec<[usize; 2]>>,
    /// Covering: per round, the cells [argmax f, argmin f]; eigen-extremes: per
    /// eigenvector.
    #[serde(skip_serializing_if = "Option::is_none")]
    pairs: Option<Vec<[[usize; 2]; 2]>>,
    /// Covering: per round, the algebraic connectivity λ₂ before its edge was added.
    #[serde(skip_serializing_if = "Option::is_none")]
    lambda2: Option<Vec<f64>>,
    /// Eigenoptions: the eigenvalues used.
    #[serde(skip_serializing_if = "Option::is_none")]
    eigenvalues: Option<Vec<f64>>,
    /// Eigenoptions: per eigenvector, [row, col, value] where it is defined.
    #[serde(skip_serializing_if = "Option::is_none")]
    eigenvectors: Option<Vec<Vec<(usize, usize, f64)>>>,
    options: Vec<OptionJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    quality: Option<QualityOf>,
    /// For a demonstration method on the waypoint expert's demonstrations (with or
    /// without `quality`): how well its boundaries and subgoals match the planted ones.
    #[serde(skip_serializing_if = "Option::is_none")]
    planted: Option<super::options::PlantedJson>,
}

/// One option as `discover` gives it.
#[derive(Serialize)]
struct OptionJson {
    /// Null for an option that climbs a vector rather than heading for a cell.
    subgoal: Option<[usize; 2]>,
    /// The cells where it can start.
    initiation: Vec<[usize; 2]>,
    /// Per cell of the initiation set: row, column and action (0 N, 1 S, 2 E, 3 W).
    policy: Vec<(usize, usize, u8)>,
    /// The cells where it terminates.
    termination: Vec<[usize; 2]>,
    /// An open-loop macro's actions as letters (N, S, E, W), which it takes in turn
    /// whatever the cell; its `policy` is then its first action wherever it can start.
    #[serde(skip_serializing_if = "Option::is_none")]
    actions: Option<String>,
}

fn option_json(mdp: &Mdp, o: &OptionDef) -> OptionJson {
    let n = mdp.n_states() as u32;
    let starts: Vec<StateId> = (0..n).map(StateId).filter(|&s| o.can_start(s)).collect();
    OptionJson {
        subgoal: o.subgoal.map(|g| cell(mdp, g)),
        initiation: starts.iter().map(|&s| cell(mdp, s)).collect(),
        policy: starts
            .iter()
            .map(|&s| {
                let [r, c] = cell(mdp, s);
                (r, c, o.policy[s.idx()])
            })
            .collect(),
        termination: (0..n)
            .map(StateId)
            .filter(|&s| o.terminates(s))
            .map(|s| cell(mdp, s))
            .collect(),
        actions: o
            .is_macro()
            .then(|| crate::discover::bpe::letters(&o.sequence)),
    }
}

fn scores_json(mdp: &Mdp, score: &[f64]) -> Vec<(usize, usize, Option<f64>)> {
    (0..mdp.n_states() as u32)
        .map(|s| {
            let [r, c] = cell(mdp, StateId(s));
            let x = score[s as usize];
            (r, c, x.is_finite().then_some(x))
        })
        .collect()
}

/// The demonstrations of a request: given, or generated from `plan` and `demos` with
/// the request seed (as `learn-options` does), with the waypoint expert's planted
/// structure when there is one.
fn demonstrations(
    w: &World,
    given: Option<Value>,
    plan: &PlanParams,
    demo_params: Option<DemoParams>,
) -> Result<demos::DemoSet> {
    match given {
        Some(v) if !v.is_null() => {
            if demo_params.is_some() {
                return Err(Error::InvalidRequest(
                    "\"demos\" generates demonstrations; it cannot be combined with given \"demonstrations\"".into(),
                ));
            }
            Ok(demos::DemoSet {
                demos: parse_demos(&w.mdp, v)?,
                unreachable: Vec::new(),
                planted: Vec::new(),
                switches: Vec::new(),
            })
        }
        _ => {
            let dp = demo_params.unwrap_or_default();
            dp.validate()?;
            let expert = Planner::solve(&w.mdp, plan)?;
            demos::generate(&w.mdp, &expert, &dp, w.seed)
        }
    }
}

/// The `discover` stage's method.
const METHOD_KEY: Key = Key::required(
    "method",
    Shape::Choice(METHOD_CHOICES),
    "The option-discovery method.",
);
const DISCOVER_DEMONSTRATIONS: Key = Key::new(
    "demonstrations",
    DEMONSTRATIONS,
    "Visits and diverse-density: the demonstrations to read; without them, plan and demos generate them with the request seed.",
);
const QUALITY: Key = Key::new(
    "quality",
    Shape::Bool,
    "Also measure the options without learning (src/quality): expected decisions between states and cover time, with and without the primitives.",
);

request! {
    /// A `discover` request: the method's parameters ([`DiscoverParams`]) and the
    /// options' reward are top-level keys.
    pub(super) struct DiscoverRequest {
        world: Box<World> = Group,
        method: Option<String> = opt(&METHOD_KEY),
        params: DiscoverParams = Flat::ALL,
        demonstrations: Value = with(&DISCOVER_DEMONSTRATIONS, raw),
        plan: PlanParams = key(&PLAN),
        demos: Option<DemoParams> = opt(&DEMOS).or(default_json::<DemoParams>),
        set: SetParams = Flat::only(&["option_reward"]),
        quality: bool = key(&QUALITY),
        planted: PlantedParams = Flat::ALL,
    }
}

/// The `discover` stage.
pub(super) fn discover_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let r = DiscoverRequest::read(req, "discover")?;
    let w = r.world;
    let method = r.method;
    let params: DiscoverParams = r.params;
    let (given, plan, demo_params) = (Some(r.demonstrations), r.plan, r.demos);
    let c = r.set.option_reward;
    let quality = r.quality;
    let names = || {
        METHOD_CHOICES
            .iter()
            .map(|m| m.0)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let Some(method) = method else {
        return Err(Error::InvalidRequest(format!(
            "the request has no \"method\": use one of {}",
            names()
        )));
    };
    plan.validate()?;
    r.set.validate()?;
    params.dd.validate()?;
    params.betweenness.validate()?;
    params.eigenoptions.validate()?;
    params.covering.validate()?;
    r.planted.validate()?;
    let mdp = &w.mdp;
    let mut out = DiscoverResult::default();
    // Every method's work is counted, each part charged before it is done (and the
    // quality's measures); what a method is certain to do is refused before it starts.
    let work = WorkCounter::with_advice(
        "discover",
        "the method's passes over the demonstrations, walks and bags, searches, eigensolves and climbs, and the quality's walks",
        DISCOVER_LOWER,
    );
    let charge = &mut |units| work.charge(units);
    // The subgoal methods' pick: its subgoals and scores into the result, its options.
    let picked = |out: &mut DiscoverResult, p: Picked| -> Result<Vec<OptionDef>> {
        out.subgoals = cells(mdp, &p.subgoals);
        out.scores = Some(scores_json(mdp, &p.score));
        p.options(mdp, c, plan)
    };
    let opts = match Method::named(&method).map(|m| m.row()) {
        Some(row) => match row.build {
            Build::Demos(build) => {
                let set = demonstrations(&w, given, &plan, demo_params)?;
                let demos = &set.demos;
                out.demonstrations = Some(demos_json(mdp, demos));
                let p = build(mdp, demos, &params, w.seed, charge)?;
                if row.name == crate::discover::bpe::ROW.name {
                    // The request's demonstrations must allow every merge asked for.
                    crate::discover::bpe::check_merges(p.fit.as_ref(), params.bpe.merges)?;
                }
                let mut p = p.require(row.noun)?;
                out.fit = p.fit.take();
                if !set.planted.is_empty() {
                    let found = (p.boundaries.clone())
                        .unwrap_or_else(|| subgoal_boundaries(demos, &p.subgoals));
                    let lens: Vec<usize> = demos.iter().map(|d| d.steps.len()).collect();
                    out.planted = Some(super::options::PlantedJson {
                        waypoints: cells(mdp, &set.planted),
                        report: planted::report(
                            mdp,
                            &lens,
                            &found,
                            &set.switches,
                            &p.subgoals,
                            &set.planted,
                            &r.planted,
                        ),
                    });
                }
                picked(&mut out, p)?
            }
            Build::World(build) => {
                let g = crate::discover::Graph::of_mdp(mdp)?;
                work.refuse_least(row.noun, (row.least_work)(mdp, &g, &params))?;
                drop(g);
                let found = build(mdp, &params, charge)?;
                out.variant = found.variant;
                out.origins = found.origins.map(|o| cells(mdp, &o));
                out.pairs = found.pairs.map(|p| {
                    p.iter()
                        .map(|&(a, b)| [cell(mdp, a), cell(mdp, b)])
                        .collect()
                });
                out.lambda2 = found.lambda2;
                out.eigenvalues = found.eigenvalues;
                out.eigenvectors = found.eigenvectors.map(|vectors| {
                    vectors
                        .iter()
                        .map(|v| {
                            (0..mdp.n_states() as u32)
                                .filter_map(|s| {
                                    let [r, c] = cell(mdp, StateId(s));
                                    v[s as usize].map(|x| (r, c, x))
                                })
                                .collect()
                        })
                        .collect()
                });
                match found.picked {
                    Some(p) => picked(&mut out, p)?,
                    None => found.options,
                }
            }
        },
        None if method == OWN_SUBGOALS.0 => {
            if w.hand_subgoals.is_empty() {
                return Err(Error::InvalidRequest(
                    "method \"subgoals\" measures the request's \"subgoals\" ([row, col] cells), and this request has none".into(),
                ));
            }
            let given = Picked::of(w.hand_subgoals.clone(), vec![0.0; mdp.n_states()]);
            picked(&mut out, given)?
        }
        None => {
            return Err(Error::InvalidRequest(format!(
                "unknown discovery method {method:?}: use one of {}",
                names()
            )))
        }
    };
    out.method = method;
    out.options = opts.iter().map(|o| option_json(mdp, o)).collect();
    if quality {
        out.quality = Some(quality_of(mdp, &opts, w.seed, charge)?);
    }
    super::to_value(&out)
}

/// The options' quality without learning ([`crate::quality`]): with the primitives
/// (the set A+…) and without them, each measure's work charged to `charge`.
fn quality_of(
    mdp: &Mdp,
    opts: &[OptionDef],
    seed: u64,
    charge: &mut crate::discover::Charge,
) -> Result<QualityOf> {
    use crate::quality::assess_counted;
    let params = crate::quality::QualityParams::default();
    Ok(QualityOf {
        with_primitives: assess_counted(mdp, true, opts, &params, seed, charge)?,
        alone: assess_counted(mdp, false, opts, &params, seed, charge)?,
        primitives_only: assess_counted(mdp, true, &[], &params, seed, charge)?,
    })
}

/// The quality of a method's options: with the primitives, alone, and of the
/// primitives alone (the baseline).
#[derive(Serialize)]
struct QualityOf {
    with_primitives: crate::quality::Quality,
    alone: crate::quality::Quality,
    primitives_only: crate::quality::Quality,
}
