//! The world of a request (grid, dynamics, hand-made subgoals) and the first stages:
//! `mdp`, `plan`, `demos`.

use serde::Serialize;
use serde_json::{Map, Value};

use super::request::{default_json, key, opt, request, with, Group, Request};
use super::{take, take_seed, to_value};
use crate::demos::{self, DemoParams, Demonstration};
use crate::error::{Error, Result};
use crate::grid::MAX_SIDE;
use crate::grid::{Cell, Coord, Grid, Preset};
use crate::mdp::{Dynamics, Mdp, StateId};
use crate::options::KeptBank;
use crate::plan::{Plan, PlanParams, Planner};
use crate::schema::{Describe, Field, Int, Key, Shape};

/// The world a request describes.
#[derive(Clone, Debug)]
pub struct World {
    pub grid: Grid,
    pub mdp: Mdp,
    pub preset: Option<Preset>,
    /// The hand-made subgoals H (states), in the order given.
    pub hand_subgoals: Vec<StateId>,
    pub seed: u64,
}

/// The range of `seed`.
pub const SEED: Int = Int::worded(
    0,
    crate::rng::MAX_SEED,
    "must be an integer between 0 and 2^53 − 1 = 9007199254740991",
);

const SIDE: Shape = Int::between(crate::grid::MIN_SIDE as i64, MAX_SIDE as u64).shape();
/// A list of cells `[[row, col], …]`.
pub(super) const CELLS: Shape = Shape::List(&Shape::Cell, None);

// The keys that name the world, which every stage but `dbscan`, `paper-setups`,
// `paper`, `summary`, `paper-verdicts` and `schema` reads ([`World`]).
const PRESET: Key = Key::new(
    "preset",
    Shape::Choice(crate::grid::PRESET_CHOICES),
    "The world, by name; give either preset or map.",
);
const MAP: Key = Key::new(
    "map",
    Shape::List(&Shape::Text, Some(MAX_SIDE)),
    "The world as ASCII rows instead of a preset: # wall, ~ pond, . free, G destination.",
);
const SIZE: Key = Key::new(
    "size",
    Shape::List(&SIDE, Some(2)),
    "[width, height] of the open room or the maze, instead of the preset's own size.",
);
const MAZE_SEED: Key = Key::new(
    "maze_seed",
    Int::between(0, u64::MAX).shape(),
    "Seed of the maze's carving, separate from seed so that reseeding an experiment keeps the maze.",
);
const DESTINATION: Key = Key::new(
    "destination",
    Shape::Cell,
    "Moves the destination to this cell: a pond there becomes free, a wall is refused.",
);
const DYNAMICS: Key = Key::new(
    "dynamics",
    Shape::Object(Dynamics::NAME),
    "The moves' noise, the discount and the rewards of the task MDP (§4.1).",
);
const SUBGOALS: Key = Key::new(
    "subgoals",
    CELLS,
    "The hand-made subgoals H (§4.2); the four-rooms presets default to their four hallways, other worlds to none.",
);
const SEED_KEY: Key = Key::new(
    "seed",
    SEED.shape(),
    "Seed of every random draw of the request; each stage draws from its own stream of it.",
);
/// The task plan's parameters (the world stages, and every stage that draws
/// demonstrations).
pub(super) const PLAN: Key = Key::new(
    "plan",
    Shape::Object(PlanParams::NAME),
    "Value iteration of the task MDP, whose optimal policy is the expert (§3).",
);
/// The demonstrations' parameters.
pub(super) const DEMOS: Key = Key::new(
    "demos",
    Shape::Object(DemoParams::NAME),
    "The expert demonstrations drawn from the plan with the request seed (§3).",
);

/// The seed of a request that gives none, as the schema shows it.
fn default_seed() -> Value {
    Value::from(super::DEFAULT_SEED)
}

request! {
    /// The keys that name the world, as the request gives them.
    pub struct WorldKeys {
        preset: Option<String> = opt(&PRESET),
        map: Option<Vec<String>> = opt(&MAP),
        size: Option<(u32, u32)> = opt(&SIZE),
        maze_seed: u64 = with(&MAZE_SEED, take_maze_seed).or(default_json::<u64>),
        destination: Option<(i64, i64)> = opt(&DESTINATION),
        dynamics: Dynamics = key(&DYNAMICS),
        subgoals: Option<Vec<(i64, i64)>> = opt(&SUBGOALS),
        seed: u64 = with(&SEED_KEY, take_seed).or(default_seed),
    }
}

/// Removes `maze_seed`: an integer ≥ 0 (default 0); `-0` is 0, as for `seed`.
fn take_maze_seed(req: &mut Map<String, Value>, key: &str) -> Result<u64> {
    // JSON's `-0` (serde_json reads it as the float −0.0, like `-0.0`).
    if let Some(Value::Number(n)) = req.get_mut(key) {
        if n.as_u64().is_none() && n.as_f64() == Some(0.0) {
            *n = 0u64.into();
        }
    }
    take(req, key)
}

impl Request for World {
    fn add_fields(out: &mut Vec<Field>) {
        WorldKeys::add_fields(out)
    }

    /// Reads and removes the world keys ([`WorldKeys`]) and builds the world.
    fn take(req: &mut Map<String, Value>) -> Result<World> {
        World::build(WorldKeys::take(req)?)
    }
}

impl World {
    /// The world the keys describe: the grid, its MDP and the hand-made subgoals.
    pub fn build(keys: WorldKeys) -> Result<World> {
        let WorldKeys {
            preset: preset_name,
            map,
            size,
            maze_seed,
            destination,
            dynamics,
            subgoals,
            seed,
        } = keys;
        let size = size.map(|(w, h)| (w as usize, h as usize));
        let (mut grid, preset) = match (preset_name, map) {
            (Some(_), Some(_)) => {
                return Err(Error::InvalidRequest(
                    "give either \"preset\" or \"map\", not both".into(),
                ));
            }
            (None, Some(rows)) => {
                if size.is_some() {
                    return Err(Error::InvalidRequest(
                        "\"size\" applies to presets; a map has its own size".into(),
                    ));
                }
                (Grid::from_rows(&rows)?, None)
            }
            (Some(name), None) => {
                let p = Preset::from_name(&name)?;
                if let Some((w, h)) = size {
                    Grid::new(w, h)?; // checks the range before anything is allocated
                }
                (p.grid(size, maze_seed)?, Some(p))
            }
            (None, None) => {
                return Err(Error::InvalidRequest(
                    "the request names no world: give \"preset\" (e.g. \"four-rooms-pond\") or \"map\" (ASCII rows)".into(),
                ));
            }
        };
        if let Some((r, c)) = destination {
            let at = grid.checked_coord(r, c)?;
            if grid.cell(at)? == Cell::Pond {
                grid.set_cell(at, Cell::Free)?;
            }
            grid.set_destination(at)?;
        }
        let mdp = Mdp::new(&grid, dynamics)?;
        let coords: Vec<Coord> = match subgoals {
            Some(list) => list
                .into_iter()
                .enumerate()
                .map(|(i, (r, c))| {
                    grid.checked_coord(r, c)
                        .map_err(|e| Error::InvalidRequest(format!("subgoals[{i}]: {e}")))
                })
                .collect::<Result<_>>()?,
            None => preset.map(|p| p.hand_subgoals(size)).unwrap_or_default(),
        };
        let mut hand_subgoals = Vec::with_capacity(coords.len());
        for c in coords {
            match mdp.state_at(c) {
                Some(s) if !hand_subgoals.contains(&s) => hand_subgoals.push(s),
                Some(_) => {
                    return Err(Error::InvalidRequest(format!(
                        "subgoal {c} is listed twice"
                    )))
                }
                None => return Err(Error::InvalidRequest(format!("subgoal {c} is on a wall"))),
            }
        }
        Ok(World {
            grid,
            mdp,
            preset,
            hand_subgoals,
            seed,
        })
    }
}

request! {
    /// An `mdp` request: the world only.
    pub(super) struct MdpRequest {
        world: Box<World> = Group,
    }
}

/// The `mdp` stage: states, transitions and rewards.
pub(super) fn mdp_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let MdpRequest { world: w } = MdpRequest::read(req, "mdp")?;
    #[derive(Serialize)]
    struct State {
        id: u32,
        row: usize,
        col: usize,
        cell: Cell,
        /// Reward on entering this state.
        reward: f64,
        terminal: bool,
        /// Per action N, S, E, W: [successor, probability] pairs.
        transitions: [Vec<(u32, f64)>; 4],
    }
    let mdp = &w.mdp;
    let states: Vec<State> = (0..mdp.n_states())
        .map(|i| {
            let s = StateId(i as u32);
            let c = mdp.coord(s);
            State {
                id: s.0,
                row: c.row,
                col: c.col,
                cell: w.grid.cell(c).unwrap_or(Cell::Free),
                reward: mdp.enter_rewards()[i],
                terminal: mdp.is_terminal(s),
                transitions: crate::mdp::Action::ALL
                    .map(|a| mdp.transitions(s, a).map(|(t, p)| (t.0, p)).collect()),
            }
        })
        .collect();
    let cell = |s: StateId| super::cell(mdp, s);
    to_value(&MdpResult {
        width: mdp.width(),
        height: mdp.height(),
        n_states: mdp.n_states(),
        destination: cell(mdp.destination()),
        destination_state: mdp.destination().0,
        actions: ["N", "S", "E", "W"],
        dynamics: mdp.dynamics(),
        hand_subgoals: w.hand_subgoals.iter().map(|&g| cell(g)).collect(),
        states,
    })
}

/// An `mdp` result. Cells name states, as in every result; this stage is also the
/// table of the state ids (the numbering its transitions and other stages' per-state
/// lists use).
#[derive(Serialize)]
struct MdpResult<'a, S: Serialize> {
    width: usize,
    height: usize,
    n_states: usize,
    destination: [usize; 2],
    destination_state: u32,
    actions: [&'static str; 4],
    dynamics: &'a Dynamics,
    hand_subgoals: Vec<[usize; 2]>,
    /// Per state, in the order of their ids.
    states: Vec<S>,
}

/// A plan as results give it: per-state lists in the order of the states, whose cells
/// `cells` gives.
#[derive(Serialize)]
pub(crate) struct PlanJson<'a> {
    cells: Vec<[usize; 2]>,
    v: &'a [f64],
    /// Q(s, a) for a = N, S, E, W.
    q: &'a [[f64; 4]],
    /// The expert's action (0 N, 1 S, 2 E, 3 W).
    policy: Vec<usize>,
    /// Every optimal action of each state (the ties).
    optimal: Vec<Vec<usize>>,
    sweeps: u32,
    residual: f64,
    relative_residual: f64,
    converged: bool,
}

/// The plan of a world, as results give it.
pub(crate) fn plan_json<'a>(mdp: &Mdp, plan: &'a Plan) -> PlanJson<'a> {
    PlanJson {
        cells: mdp.coords().iter().map(|c| [c.row, c.col]).collect(),
        v: &plan.v,
        q: &plan.q,
        policy: plan.policy.iter().map(|a| a.idx()).collect(),
        optimal: plan
            .optimal
            .iter()
            .map(|s| s.iter().map(|a| a.idx()).collect())
            .collect(),
        sweeps: plan.sweeps,
        residual: plan.residual,
        relative_residual: plan.relative_residual,
        converged: plan.converged,
    }
}

request! {
    /// A `plan` request.
    pub(super) struct PlanRequest {
        world: Box<World> = Group,
        plan: PlanParams = key(&PLAN),
    }
}

/// The `plan` stage: value iteration on the task MDP.
pub(super) fn plan_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let PlanRequest {
        world: w,
        plan: params,
    } = PlanRequest::read(req, "plan")?;
    let plan = Planner::solve(&w.mdp, &params)?;
    to_value(&plan_json(&w.mdp, &plan))
}

/// A demonstration as results give it: `cells` the path as [row, col] (every state
/// visited, then the final one), the state ids beside it for requests that take the
/// demonstrations back.
#[derive(Serialize)]
pub(crate) struct DemoJson {
    cells: Vec<[usize; 2]>,
    states: Vec<u32>,
    actions: Vec<usize>,
    final_state: u32,
    reached: bool,
}

/// Demonstrations as results give them.
pub(crate) fn demos_json(mdp: &Mdp, demos: &[Demonstration]) -> Vec<DemoJson> {
    let cell = |s: StateId| super::cell(mdp, s);
    demos
        .iter()
        .map(|d| {
            let mut cells: Vec<[usize; 2]> = d.steps.iter().map(|s| cell(s.0)).collect();
            cells.push(cell(d.final_state));
            DemoJson {
                cells,
                states: d.steps.iter().map(|s| s.0 .0).collect(),
                actions: d.steps.iter().map(|s| s.1.idx()).collect(),
                final_state: d.final_state.0,
                reached: d.reached(mdp),
            }
        })
        .collect()
}

/// One demonstration as a request gives it.
#[derive(Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    states: Vec<i64>,
    actions: Vec<i64>,
    final_state: i64,
    #[serde(default)]
    #[allow(dead_code)]
    reached: Option<bool>,
    /// The path's cells as results give them: when present, checked against the
    /// states (they say the same thing, so they must agree).
    #[serde(default)]
    cells: Option<Vec<(i64, i64)>>,
}

crate::de::json_struct!(Raw {
    states: required,
    actions: required,
    final_state: required,
    reached: default,
    cells: default,
});

/// Reads demonstrations given in a request (`[{states, actions, final_state}, …]`).
pub(crate) fn parse_demos(mdp: &Mdp, v: Value) -> Result<Vec<Demonstration>> {
    // The limit on steps, checked before the steps are read into vectors.
    if let Value::Array(list) = &v {
        let total: usize = list
            .iter()
            .map(|d| {
                d.get("states")
                    .and_then(Value::as_array)
                    .map_or(0, Vec::len)
            })
            .sum();
        check_total_steps(total)?;
    }
    let raw: Vec<Raw> = super::parse_at(v, "demonstrations").map_err(|e| match e {
        Error::InvalidRequest(m) => Error::InvalidDemonstration(m),
        e => e,
    })?;
    if raw.is_empty() {
        return Err(Error::InvalidDemonstration(
            "the demonstration list is empty: give at least one".into(),
        ));
    }
    let demos = raw
        .iter()
        .enumerate()
        .map(|(i, r)| Demonstration::from_raw(mdp, i, &r.states, &r.actions, r.final_state))
        .collect::<Result<Vec<_>>>()?;
    for (i, (r, d)) in raw.iter().zip(&demos).enumerate() {
        let Some(given) = &r.cells else { continue };
        let path: Vec<crate::mdp::StateId> =
            d.steps.iter().map(|s| s.0).chain([d.final_state]).collect();
        if given.len() != path.len() {
            return Err(Error::InvalidDemonstration(format!(
                "demonstrations[{i}].cells has {} cells; its states and final_state make {}",
                given.len(),
                path.len()
            )));
        }
        for (j, (&(gr, gc), &s)) in given.iter().zip(&path).enumerate() {
            let c = mdp.coord(s);
            if (gr, gc) != (c.row as i64, c.col as i64) {
                return Err(Error::InvalidDemonstration(format!(
                    "demonstrations[{i}].cells[{j}] is ({gr}, {gc}) but its state {} is at {c}",
                    s.0
                )));
            }
        }
    }
    Ok(demos)
}

/// Refuses demonstrations of more than [`demos::MAX_TOTAL_STEPS`] steps in all.
fn check_total_steps(total: usize) -> Result<()> {
    if total > demos::MAX_TOTAL_STEPS {
        return Err(Error::too_large(
            "demonstrations",
            format!(
                "{total} steps in all (≈ {} of results)",
                crate::error::bytes_text(total as u64 * demos::BYTES_PER_STEP)
            ),
            format!("{} steps", demos::MAX_TOTAL_STEPS),
            "the number or the length of the demonstrations",
        ));
    }
    Ok(())
}

request! {
    /// A `demos` request.
    pub(super) struct DemosRequest {
        world: Box<World> = Group,
        plan: PlanParams = key(&PLAN),
        demos: DemoParams = key(&DEMOS),
    }
}

/// A `demos` result.
#[derive(Serialize)]
struct DemosResult {
    demonstrations: Vec<DemoJson>,
    /// The cells from which the destination cannot be reached (no demonstration starts
    /// there).
    unreachable: Vec<[usize; 2]>,
    /// The waypoint expert's planted subgoals, in order (absent without waypoints).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    planted: Vec<[usize; 2]>,
    /// Per demonstration, the step index at which each planted subgoal was reached
    /// (absent without waypoints).
    #[serde(skip_serializing_if = "Option::is_none")]
    switches: Option<Vec<Vec<usize>>>,
}

/// The `demos` stage: expert demonstrations.
pub(super) fn demos_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let DemosRequest {
        world: w,
        plan: params,
        demos: dp,
    } = DemosRequest::read(req, "demos")?;
    dp.validate()?;
    let plan = Planner::solve(&w.mdp, &params)?;
    let set = demos::generate(&w.mdp, &plan, &dp, w.seed)?;
    to_value(&DemosResult {
        demonstrations: demos_json(&w.mdp, &set.demos),
        unreachable: super::cells(&w.mdp, &set.unreachable),
        planted: super::cells(&w.mdp, &set.planted),
        switches: (!set.planted.is_empty()).then_some(set.switches),
    })
}
