//! The learning stages: `segment`, `dbscan` and `learn-options` (§3; see
//! `docs/options.md` for the request and result of each).
//!
//! Every result is deterministic (no timings, no counters that depend on caching), so
//! the same request gives byte-identical output natively and in wasm.

use serde::Serialize;
use serde_json::{Map, Value};

use super::request::{default_json, key, opt, raw, request, with, Flat, Group, Request};
use super::world::{demos_json, parse_demos, DemoJson, DEMOS, PLAN};
use super::{cell, cells, to_value, World};
use crate::demos::{self, DemoParams, Demonstration};
#[cfg(feature = "discover")]
use crate::discover::planted::PlantedParams;
use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::dbscan::check_matrix;
use crate::options::{
    dbscan, learn_with, random_subgoals, KeptBank, LearnParams, Learned, Noise, PolicyBank,
    Segment, NO_ACTION,
};
use crate::plan::{PlanParams, Planner};
use crate::schema::{fill, Describe, Field, Int, Key, Num, Shape};

const STATE: Shape = Int::between(0, u32::MAX as u64).shape();
const ACTION: Shape = Int::between(0, 3).shape();
/// A list of demonstrations as requests give them.
pub(super) const DEMONSTRATIONS: Shape = Shape::List(&Shape::Object(DemonstrationKeys::NAME), None);

/// A demonstration as requests give it.
pub struct DemonstrationKeys;

/// The keys of a demonstration.
const DEMONSTRATION_KEYS: &[Key] = &[
    Key::required(
        "states",
        Shape::List(&STATE, None),
        "The state of every step, in order.",
    ),
    Key::required(
        "actions",
        Shape::List(&ACTION, None),
        "The action of every step: 0 N, 1 S, 2 E, 3 W.",
    ),
    Key::required(
        "final_state",
        STATE,
        "The state the last action led to (the destination when the demonstration reached it).",
    ),
    Key::new(
        "reached",
        Shape::Bool,
        "Ignored: results carry it, so a result's demonstrations can be sent back as they are.",
    ),
    Key::new(
        "cells",
        super::world::CELLS,
        "The path as [row, col], every state and then the final one, as results give it: checked against the states when given.",
    ),
];

impl Describe for DemonstrationKeys {
    const NAME: &'static str = "Demonstration";

    fn help() -> &'static str {
        "One demonstration: step i takes actions[i] in states[i], and the last action leads to final_state."
    }

    fn fields() -> Vec<Field> {
        fill(DEMONSTRATION_KEYS, &Value::Null)
    }
}

/// The parameters of learning (`segment`, `learn-options`, and every stage that
/// learns L).
pub(super) const OPTIONS: Key = Key::new(
    "options",
    Shape::Object(LearnParams::NAME),
    "The parameters of learning options from demonstrations (§3).",
);
const DEMONSTRATIONS_GIVEN: Key = Key::required(
    "demonstrations",
    DEMONSTRATIONS,
    "The demonstrations to segment.",
);
/// The range of one entry of a `dbscan` distance matrix (null is ∞).
const DISTANCE: Num = Num {
    min: 0.0,
    max: f64::INFINITY,
    min_open: false,
    max_open: true,
    allowed: "must be ≥ 0",
};
const ROW: Shape = Shape::List(&DISTANCE.shape(), None);
const DISTANCES: Key = Key::required(
    "distances",
    Shape::List(&ROW, None),
    "A square matrix of distances among the points, null for ∞.",
);
const DEMONSTRATIONS_OR_GENERATED: Key = Key::new(
    "demonstrations",
    DEMONSTRATIONS,
    "The demonstrations to learn from; without them, plan and demos generate them with the request seed.",
);

/// Parses the required `demonstrations` key.
fn required_demos(mdp: &Mdp, given: Value) -> Result<Vec<Demonstration>> {
    match given {
        Value::Null => Err(Error::InvalidDemonstration(
            "the request has no \"demonstrations\": give [{states, actions, final_state}, …]"
                .into(),
        )),
        v => parse_demos(mdp, v),
    }
}

/// One segment of a demonstration: steps `start..end`, run by the option to `subgoal`
/// (its cell; null for a primitive one-step fallback).
#[derive(Serialize)]
struct SegmentJson {
    start: usize,
    end: usize,
    subgoal: Option<[usize; 2]>,
}

#[derive(Serialize)]
struct SegmentResult {
    segments: Vec<Vec<SegmentJson>>,
    primitive_steps: usize,
    candidates: Vec<[usize; 2]>,
    greedy_size: usize,
    exact_size: Option<usize>,
    proven_optimal: bool,
}

impl SegmentResult {
    fn of(mdp: &Mdp, l: &Learned) -> Self {
        let segment = |g: &Segment| SegmentJson {
            start: g.start,
            end: g.end,
            subgoal: g.subgoal.map(|s| cell(mdp, s)),
        };
        SegmentResult {
            segments: l
                .segments
                .iter()
                .map(|d| d.iter().map(segment).collect())
                .collect(),
            primitive_steps: l.primitive_steps,
            candidates: cells(mdp, &l.candidates),
            greedy_size: l.greedy_size,
            exact_size: l.exact_size,
            proven_optimal: l.proven_optimal,
        }
    }
}

/// Runs `f` on the learned result and the policy bank, which is the one `kept` holds
/// when it fits (see [`KeptBank::with`]): results never depend on it, only the work
/// does.
fn learn_request<T>(
    kept: &mut KeptBank,
    w: &World,
    demos: &[Demonstration],
    params: &LearnParams,
    f: impl FnOnce(Learned, &mut PolicyBank) -> Result<T>,
) -> Result<T> {
    params.validate()?;
    kept.with(&w.mdp, params.c, params.goal_plan, |bank| {
        let l = learn_with(bank, &w.mdp, demos, params, w.seed)?;
        f(l, bank)
    })
}

request! {
    /// A `segment` request.
    pub(super) struct SegmentRequest {
        world: Box<World> = Group,
        options: LearnParams = key(&OPTIONS),
        demonstrations: Value = with(&DEMONSTRATIONS_GIVEN, raw),
    }
}

/// The `segment` stage: demonstrations in, segments and L out.
pub(super) fn segment_stage(req: Map<String, Value>, kept: &mut KeptBank) -> Result<Value> {
    let SegmentRequest {
        world: w,
        options: params,
        demonstrations,
    } = SegmentRequest::read(req, "segment")?;
    // The limits first (exact_budget), before the demonstrations are parsed.
    params.validate()?;
    let demos = required_demos(&w.mdp, demonstrations)?;
    learn_request(kept, &w, &demos, &params, |l, _| {
        to_value(&SegmentResult::of(&w.mdp, &l))
    })
}

request! {
    /// A `dbscan` request: the matrix and DBSCAN's parameters of `options`, as
    /// top-level keys (the other parameters keep their defaults).
    pub(super) struct DbscanRequest {
        distances: Option<Vec<Vec<Option<f64>>>> = opt(&DISTANCES),
        params: LearnParams = Flat::only(&["eps", "min_points", "noise"]),
    }
}

/// The `dbscan` stage: a square distance matrix (null = ∞) in, labels out.
pub(super) fn dbscan_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let r = DbscanRequest::read(req, "dbscan")?;
    let LearnParams {
        eps,
        min_points,
        noise,
        ..
    } = r.params;
    let Some(raw) = r.distances else {
        return Err(Error::InvalidRequest(
            "the request has no \"distances\": give a square matrix [[…], …] (null for ∞)".into(),
        ));
    };
    r.params.validate()?;
    let d: Vec<Vec<f64>> = raw
        .into_iter()
        .map(|row| {
            row.into_iter()
                .map(|x| x.unwrap_or(f64::INFINITY))
                .collect()
        })
        .collect();
    check_matrix(&d)?;
    let keys: Vec<u32> = (0..d.len() as u32).collect();
    let c = dbscan(&d, &keys, eps, min_points)?;
    let mut ranked = c.clusters.clone();
    if noise == Noise::Singletons {
        ranked.extend((0..d.len()).filter(|&i| c.labels[i] < 0).map(|i| vec![i]));
        crate::sort::sort_by(&mut ranked, |a, b| {
            b.len().cmp(&a.len()).then(a[0].cmp(&b[0]))
        });
    }
    to_value(&DbscanResult {
        labels: &c.labels,
        clusters: &c.clusters,
        core: &c.core,
        ranked,
    })
}

/// A `dbscan` result: per point its cluster (−1 noise) and whether it is a core point;
/// the clusters and the groups the selection ranks, as point indices.
#[derive(Serialize)]
struct DbscanResult<'a> {
    labels: &'a [i32],
    clusters: &'a [Vec<usize>],
    core: &'a [bool],
    ranked: Vec<Vec<usize>>,
}

/// A `learn-options` result (see `docs/options.md`): the segmentation's, then the
/// reduction's, the chosen subgoals L and the baselines H and R, each with its options.
#[derive(Serialize)]
struct LearnResult<'a> {
    #[serde(flatten)]
    segmentation: SegmentResult,
    demonstrations: Vec<DemoJson>,
    /// Δ among the candidates (null: unreachable).
    distances: &'a [Vec<f64>],
    /// Per candidate: its DBSCAN cluster, −1 for noise.
    labels: &'a [i32],
    /// Per candidate: whether it is a core point.
    core: &'a [bool],
    /// The clusters, largest first, as candidate indices.
    clusters: Vec<Vec<usize>>,
    /// The groups the selection ranks, as candidate indices.
    ranked: Vec<Vec<usize>>,
    chosen: Vec<[usize; 2]>,
    hand: Vec<[usize; 2]>,
    random: Vec<[usize; 2]>,
    options: OptionsOf,
    /// On the waypoint expert's demonstrations: how well L's segment boundaries and
    /// subgoals match the planted ones (`discover::planted`). A bench measure: in the
    /// builds with the discovery methods (not the page's first module).
    #[cfg(feature = "discover")]
    #[serde(skip_serializing_if = "Option::is_none")]
    planted: Option<PlantedJson>,
}

/// The planted structure's waypoints and a method's match to it
/// ([`crate::discover::planted::report`]).
#[cfg(feature = "discover")]
#[derive(Serialize)]
pub(super) struct PlantedJson {
    pub waypoints: Vec<[usize; 2]>,
    #[serde(flatten)]
    pub report: crate::discover::planted::Report,
}

/// The options of L, H and R.
#[derive(Serialize)]
struct OptionsOf {
    #[serde(rename = "L")]
    learned: Vec<OptionJson>,
    #[serde(rename = "H")]
    hand: Vec<OptionJson>,
    #[serde(rename = "R")]
    random: Vec<OptionJson>,
}

/// One option as results give it.
#[derive(Serialize)]
struct OptionJson {
    subgoal: [usize; 2],
    /// Per row, per column of the grid: the option's action (0 N, 1 S, 2 E, 3 W), 255
    /// on a wall or outside its initiation set.
    policy: Vec<Vec<u8>>,
}

fn options_json(w: &World, bank: &mut PolicyBank, goals: &[StateId]) -> Result<Vec<OptionJson>> {
    let mdp = &w.mdp;
    let (rows, cols) = (w.grid.height(), w.grid.width());
    goals
        .iter()
        .map(|&g| {
            let o = bank.option(mdp, g)?;
            let mut policy = vec![vec![NO_ACTION; cols]; rows];
            for (s, &a) in o.policy.iter().enumerate() {
                let [r, c] = cell(mdp, StateId(s as u32));
                policy[r][c] = a;
            }
            Ok(OptionJson {
                subgoal: cell(mdp, g),
                policy,
            })
        })
        .collect()
}

request! {
    /// A `learn-options` request's keys, as given.
    pub(super) struct LearnKeys {
        world: Box<World> = Group,
        demonstrations: Value = with(&DEMONSTRATIONS_OR_GENERATED, raw),
        plan: Option<PlanParams> = opt(&PLAN).or(default_json::<PlanParams>),
        demos: Option<DemoParams> = opt(&DEMOS).or(default_json::<DemoParams>),
        options: LearnParams = key(&OPTIONS),
        #[cfg(feature = "discover")]
        planted: PlantedParams = Flat::ALL,
    }
}

/// A `learn-options` request read up to the learning: the world, the demonstrations
/// (given, or generated with the request seed) and the parameters. Parsed once, it
/// answers every step of the split protocol ([`LearnRequest::groups`],
/// [`LearnRequest::solve_groups`], [`LearnRequest::import_groups`]) and the stage
/// itself ([`LearnRequest::result`]).
pub struct LearnRequest {
    w: World,
    demos: Vec<Demonstration>,
    params: LearnParams,
    /// The waypoint expert's planted waypoints and switches (empty without them), and
    /// how L's segments are matched to them.
    planted: Vec<StateId>,
    switches: Vec<Vec<usize>>,
    #[cfg(feature = "discover")]
    matching: PlantedParams,
}

impl LearnRequest {
    /// Reads a `learn-options` request (every key, as the stage does).
    pub(super) fn take(req: Map<String, Value>) -> Result<LearnRequest> {
        let keys = LearnKeys::read(req, "learn-options")?;
        #[cfg(feature = "discover")]
        let matching = keys.planted;
        let LearnKeys {
            world: w,
            demonstrations: given,
            plan: plan_params,
            demos: demo_params,
            options: params,
            ..
        } = keys;
        params.validate()?;
        #[cfg(feature = "discover")]
        matching.validate()?;
        let (demos, planted, switches) = match given {
            v if !v.is_null() => {
                if plan_params.is_some() || demo_params.is_some() {
                    return Err(Error::InvalidRequest(
                        "\"plan\" and \"demos\" generate demonstrations; they cannot be combined with given \"demonstrations\"".into(),
                    ));
                }
                (parse_demos(&w.mdp, v)?, Vec::new(), Vec::new())
            }
            _ => {
                let dp = demo_params.unwrap_or_default();
                dp.validate()?;
                let plan = Planner::solve(&w.mdp, &plan_params.unwrap_or_default())?;
                let set = demos::generate(&w.mdp, &plan, &dp, w.seed)?;
                (set.demos, set.planted, set.switches)
            }
        };
        Ok(LearnRequest {
            w: *w,
            demos,
            params,
            planted,
            switches,
            #[cfg(feature = "discover")]
            matching,
        })
    }

    /// The canonical goal groups the stage would still solve with `kept`'s bank
    /// ascending (see [`crate::options::groups_to_solve`]; the bank is used and kept).
    pub fn groups(&self, kept: &mut KeptBank) -> Result<Vec<u32>> {
        let (w, p) = (&self.w, &self.params);
        kept.with(&w.mdp, p.c, p.goal_plan, |bank| {
            crate::options::groups_to_solve(bank, &w.mdp, &self.demos, p)
        })
        .map(|g| g.into_iter().map(|g| g as u32).collect())
    }

    /// Solves `groups` (ascending, distinct) of the request's goal MDPs, packed
    /// ([`PolicyBank::solve_packed`]): S/2 bytes per goal, goals in order. No bank is
    /// read or kept.
    pub fn solve_groups(&self, groups: &[u32]) -> Result<Vec<u8>> {
        let p = &self.params;
        PolicyBank::solve_packed(&self.w.mdp, p.c, p.goal_plan, groups)
    }

    /// Imports rows from [`LearnRequest::solve_groups`] (of the same world and options,
    /// the same groups) into `kept`'s bank.
    pub fn import_groups(&self, kept: &mut KeptBank, groups: &[u32], rows: &[u8]) -> Result<()> {
        let (w, p) = (&self.w, &self.params);
        kept.with(&w.mdp, p.c, p.goal_plan, |bank| {
            bank.import_packed(&w.mdp, groups, rows)
        })
    }

    /// The `learn-options` result: the whole of §3, plus the H and R baselines.
    pub(super) fn value(&self, kept: &mut KeptBank) -> Result<Value> {
        let (w, demos, params) = (&self.w, &self.demos, &self.params);
        let random = random_subgoals(&w.mdp, params.k, w.seed)?;
        let (l, learned_opts, hand_opts, random_opts) =
            learn_request(kept, w, demos, params, |l, bank| {
                let learned_opts = options_json(w, bank, &l.chosen)?;
                let hand_opts = options_json(w, bank, &w.hand_subgoals)?;
                let random_opts = options_json(w, bank, &random)?;
                Ok((l, learned_opts, hand_opts, random_opts))
            })?;
        // Candidate indices (as `labels` and `core` are per candidate): every member of
        // a cluster is a candidate, so each state's index is looked up in one table.
        let mut position = vec![usize::MAX; w.mdp.n_states()];
        for (i, c) in l.candidates.iter().enumerate() {
            position[c.idx()] = i;
        }
        let index =
            |g: &Vec<StateId>| -> Vec<usize> { g.iter().map(|s| position[s.idx()]).collect() };
        // On the waypoint expert's demonstrations: L's boundaries are where one segment
        // ends and the next starts.
        #[cfg(feature = "discover")]
        let planted = (!self.planted.is_empty()).then(|| {
            let found: Vec<Vec<usize>> = (l.segments.iter())
                .map(|d| d.iter().map(|g| g.end).collect())
                .collect();
            let lens: Vec<usize> = demos.iter().map(|d| d.steps.len()).collect();
            PlantedJson {
                waypoints: cells(&w.mdp, &self.planted),
                report: crate::discover::planted::report(
                    &w.mdp,
                    &lens,
                    &found,
                    &self.switches,
                    &l.chosen,
                    &self.planted,
                    &self.matching,
                ),
            }
        });
        to_value(&LearnResult {
            #[cfg(feature = "discover")]
            planted,
            segmentation: SegmentResult::of(&w.mdp, &l),
            demonstrations: demos_json(&w.mdp, demos),
            distances: &l.distances,
            labels: &l.labels,
            core: &l.core,
            clusters: l.clusters.iter().map(index).collect(),
            ranked: l.ranked.iter().map(index).collect(),
            chosen: cells(&w.mdp, &l.chosen),
            hand: cells(&w.mdp, &w.hand_subgoals),
            random: cells(&w.mdp, &random),
            options: OptionsOf {
                learned: learned_opts,
                hand: hand_opts,
                random: random_opts,
            },
        })
    }

    /// The `learn-options` result as [`super::run`] writes it.
    pub fn result(&self, kept: &mut KeptBank) -> Result<String> {
        super::to_text(&self.value(kept)?)
    }
}

/// The `learn-options` stage.
pub(super) fn learn_stage(req: Map<String, Value>, kept: &mut KeptBank) -> Result<Value> {
    LearnRequest::take(req)?.value(kept)
}

/// Solves `groups` of a `learn-options` request's goal MDPs, packed
/// ([`PolicyBank::solve_packed`]); no bank is read or kept, and only the world and the
/// options are read (no demonstrations are generated).
pub(super) fn solve_groups_of(req: Map<String, Value>, groups: &[u32]) -> Result<Vec<u8>> {
    let (w, params) = world_and_options(req)?;
    PolicyBank::solve_packed(&w.mdp, params.c, params.goal_plan, groups)
}

request! {
    /// The keys of a `learn-options` request that its goal MDPs depend on.
    struct GoalKeys {
        world: Box<World> = Group,
        options: LearnParams = key(&OPTIONS),
    }
}

/// The world and the checked `options` of a `learn-options` request: all the goal MDPs
/// depend on (no demonstrations are generated; the other keys are not read).
fn world_and_options(mut req: Map<String, Value>) -> Result<(World, LearnParams)> {
    let GoalKeys { world, options } = GoalKeys::take(&mut req)?;
    options.validate()?;
    Ok((*world, options))
}

/// Imports rows from [`solve_groups_of`] (same request kind, same groups) into `kept`'s
/// bank; only the world and the options are read.
pub(super) fn import_groups_of(
    req: Map<String, Value>,
    kept: &mut KeptBank,
    groups: &[u32],
    rows: &[u8],
) -> Result<()> {
    let (w, params) = world_and_options(req)?;
    kept.with(&w.mdp, params.c, params.goal_plan, |bank| {
        bank.import_packed(&w.mdp, groups, rows)
    })
}
