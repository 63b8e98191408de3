//! Transfer protocols: where an experiment's agents are scored.
//!
//! - `same-task` (the paper's, the default): every set is trained and scored on the
//!   world's destination, the one the demonstrations go to.
//! - `held-out`: the options are built as in `same-task` (L, V and DD from each
//!   repetition's demonstrations to the world's destination, the *training*
//!   destination); every set is then trained and scored on each of a list of *test*
//!   destinations, its agent's rewards and termination those of the task MDP with the
//!   test destination (the world's grid with the destination moved there,
//!   [`crate::grid::Grid::set_destination`]). The options stay as built. The results
//!   are given per test destination and pooled over every (repetition, test
//!   destination) pair.
//!
//! The test destinations come as a list of cells or as `{"draw": k}`: k distinct cells
//! drawn uniformly from the open cells the training destination's region holds
//! (minus the training destination), from the stream (seed, [`stream::TEST_GOALS`]).
//! `{"room": R}` takes every such cell of room R instead, `{"room": R, "draw": k}` draws
//! k of them, and `"room": "other"` means every room but the training destination's
//! (Bacon et al.'s "a random cell of another room"). Rooms ([`rooms`]): the connected
//! parts of the free cells once the world's hallways (its hand subgoals, H) are taken
//! out; ponds, walls and hallways belong to no room, and a world without hallways is
//! one room. Rooms are numbered by their first cell in row-major order.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::grid::Coord;
use crate::mdp::Mdp;
#[cfg(feature = "transfer")]
use crate::{
    error::Result,
    grid::Grid,
    mdp::StateId,
    rng::{stream, Rng},
};

/// Most test destinations of a held-out experiment.
pub const MAX_TEST_GOALS: usize = 64;

/// Where an experiment's agents are trained and scored (see the module).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// On the world's destination (the paper's §4).
    #[default]
    SameTask,
    /// On each of `test_goals`, the options built for the world's destination.
    HeldOut,
    /// On the world's destination for `switch_episode` episodes, then on
    /// `switch_goal`, the agent keeping its Q and its options (Bacon et al. 2017).
    Switch,
}

crate::schema::plain_param!(Protocol);
crate::de::choices!(Protocol);

impl Protocol {
    /// The protocol's name in requests (its row of the protocols' list, in the enum's
    /// order).
    pub fn name(self) -> &'static str {
        PROTOCOLS_ALL[self as usize].0
    }
}

/// Whether this build runs the protocols `held-out` and `switch` (feature `transfer`).
/// Without it an experiment runs `same-task` only: [`crate::experiment::Experiment`]
/// reads its protocol and test destinations through `protocol()` and `goals()`, which
/// are then constant, so the other protocols' code is not in the build.
pub const TRANSFER: bool = cfg!(feature = "transfer");

/// The refusal of a build without feature `transfer` of `what` (a key, or
/// `protocol "held-out"`): it names it and says the build lacks it.
pub fn lacking(what: &str) -> Error {
    Error::InvalidRequest(format!(
        "{what}: this module lacks the transfer protocols held-out and switch and their keys (it runs protocol \"same-task\" only); they are in the build with feature `transfer` (the page's second module)"
    ))
}

/// The protocols as requests name them: `same-task` alone in a build without feature
/// `transfer` (whose schema then lists it alone).
#[cfg(not(feature = "transfer"))]
pub const PROTOCOLS: &[(&str, &str)] = PROTOCOLS_ALL.split_at(1).0;
/// The protocols as requests name them.
#[cfg(feature = "transfer")]
pub const PROTOCOLS: &[(&str, &str)] = PROTOCOLS_ALL;

const PROTOCOLS_ALL: &[(&str, &str)] = &[
    (
        "same-task",
        "Trained and scored on the world's destination, the one the demonstrations go to (the paper's §4).",
    ),
    (
        "held-out",
        "Options built from demonstrations to the world's destination; every set trained and scored on each of test_goals.",
    ),
    (
        "switch",
        "The destination moves to switch_goal after switch_episode episodes; the agent keeps its Q and options (Bacon et al. 2017).",
    ),
];

/// The range of `switch_episode`.
pub const SWITCH_EPISODE: crate::schema::Int = crate::schema::Int::between(0, 1_000_000_000);

crate::schema::params! {
    /// The transfer protocol of an experiment: a top-level key of the experiment
    /// requests.
    pub struct TransferParams {
        help: "Where the agents are trained and scored: on the demonstrations' destination or on held-out test destinations.",
        errors: "",
    }
    protocol: Protocol = Protocol::SameTask, crate::schema::Shape::Choice(PROTOCOLS),
        "The transfer protocol: same-task (the paper's), held-out (every set scored on each of test_goals) or switch.";
    switch_episode: u32 = 1000, SWITCH_EPISODE.shape(),
        "Protocol switch: the episodes on the world's destination before it moves to switch_goal (at most agent.episodes; Bacon et al.: 1000).";
}

/// One test destination: its cell and the task MDP with the destination there.
#[derive(Clone, Debug)]
pub struct TestGoal {
    pub cell: Coord,
    /// The world's MDP with its destination at `cell`.
    pub mdp: Arc<Mdp>,
}

impl PartialEq for TestGoal {
    fn eq(&self, o: &TestGoal) -> bool {
        // (The MDP follows from the cell and the world.)
        self.cell == o.cell
    }
}

#[cfg(feature = "transfer")]
/// The test destinations as a request gives them.
#[derive(Clone, Debug, PartialEq)]
pub enum TestGoalsSpec {
    /// These cells, in order.
    Cells(Vec<(i64, i64)>),
    /// k cells drawn with the seed.
    Draw(u64),
    /// The cells of a room ([`rooms`]): every one (`None`), or k drawn with the seed.
    Room(Room, Option<u64>),
}

#[cfg(feature = "transfer")]
/// A room of `{"room": …}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Room {
    /// Room R, by its place in [`rooms`].
    At(u64),
    /// Every room but the training destination's.
    Other,
}

#[cfg(feature = "transfer")]
/// The rooms of the world `grid` (MDP `mdp`, hallways `hallways`, the world's hand
/// subgoals): the connected parts of its free cells (not pond, not a hallway), each in
/// state order, the rooms in the order of their first state.
pub fn rooms(grid: &Grid, mdp: &Mdp, hallways: &[StateId]) -> Vec<Vec<StateId>> {
    let n = mdp.n_states();
    let free = |s: usize| {
        !hallways.contains(&StateId(s as u32))
            && grid.cell(mdp.coord(StateId(s as u32))).ok() == Some(crate::grid::Cell::Free)
    };
    let next = mdp.next();
    let mut room = vec![usize::MAX; n];
    let mut out: Vec<Vec<StateId>> = Vec::new();
    for start in 0..n {
        if room[start] != usize::MAX || !free(start) {
            continue;
        }
        let id = out.len();
        room[start] = id;
        let mut cells = vec![start];
        let mut i = 0;
        while i < cells.len() {
            for &t in &next[cells[i]] {
                let t = t as usize;
                if room[t] == usize::MAX && free(t) {
                    room[t] = id;
                    cells.push(t);
                }
            }
            i += 1;
        }
        cells.sort_unstable();
        out.push(cells.into_iter().map(|s| StateId(s as u32)).collect());
    }
    out
}

#[cfg(feature = "transfer")]
impl TestGoalsSpec {
    /// Reads `test_goals`: a list of `[row, col]` or `{"draw": k}`.
    pub fn from_json(v: &serde_json::Value) -> Result<TestGoalsSpec> {
        use serde_json::Value;
        let bad = || {
            Error::InvalidRequest(format!(
                "test_goals must be a list of cells [[row, col], …], {{\"draw\": k}}, {{\"room\": R}} or {{\"room\": R, \"draw\": k}}, not {v}"
            ))
        };
        match v {
            Value::Array(a) => a
                .iter()
                .map(|c| match c.as_array().map(|x| x.as_slice()) {
                    Some([r, c]) => match (r.as_i64(), c.as_i64()) {
                        (Some(r), Some(c)) => Ok((r, c)),
                        _ => Err(bad()),
                    },
                    _ => Err(bad()),
                })
                .collect::<Result<_>>()
                .map(TestGoalsSpec::Cells),
            Value::Object(m) => {
                let draw = match m.get("draw") {
                    None => None,
                    Some(d) => Some(d.as_u64().ok_or_else(bad)?),
                };
                let room = match m.get("room") {
                    None => None,
                    Some(Value::String(o)) if o == "other" => Some(Room::Other),
                    Some(r) => Some(Room::At(r.as_u64().ok_or_else(|| {
                        Error::InvalidRequest(format!(
                            "room must be a room's number (0, 1, …) or \"other\", not {r}"
                        ))
                    })?)),
                };
                if m.keys().any(|k| k != "draw" && k != "room") {
                    return Err(bad());
                }
                match (room, draw) {
                    (Some(r), d) => Ok(TestGoalsSpec::Room(r, d)),
                    (None, Some(k)) => Ok(TestGoalsSpec::Draw(k)),
                    (None, None) => Err(bad()),
                }
            }
            _ => Err(bad()),
        }
    }
}

#[cfg(feature = "transfer")]
/// The cells a held-out test destination may be: open (not a wall), in the training
/// destination's region (reachable from it, so both ends of a transfer are in one
/// world), not the training destination; in state order.
pub fn candidates(mdp: &Mdp) -> Vec<StateId> {
    let d = mdp.reach_distances(mdp.destination());
    (0..mdp.n_states())
        .filter(|&s| d[s] != u32::MAX && s != mdp.destination().idx())
        .map(|s| StateId(s as u32))
        .collect()
}

#[cfg(feature = "transfer")]
/// The test destinations of `spec` on the world `grid` (whose MDP is `mdp`), each with
/// its task MDP. `allow_training`: whether the training destination may be one (the
/// library's, for the test that held-out on it is same-task; requests refuse it).
/// Errors name `test_goals[i]` (`key` = "test_goals") or `key` (a single cell).
pub fn test_goals(
    grid: &Grid,
    mdp: &Mdp,
    hallways: &[StateId],
    spec: &TestGoalsSpec,
    seed: u64,
    allow_training: bool,
) -> Result<Vec<TestGoal>> {
    goals_at(
        "test_goals",
        grid,
        mdp,
        hallways,
        spec,
        seed,
        allow_training,
    )
}

#[cfg(feature = "transfer")]
/// The switch goal of protocol `switch`: a cell, or `{"draw": 1}` (one cell drawn as
/// [`test_goals`] draws them), or `{"room": R, "draw": 1}` (one cell of room R, or of
/// another room with `"other"`). Errors name `switch_goal`.
pub fn switch_goal(
    grid: &Grid,
    mdp: &Mdp,
    hallways: &[StateId],
    v: &serde_json::Value,
    seed: u64,
) -> Result<TestGoal> {
    let spec = match v.as_array().map(|a| a.as_slice()) {
        Some([r, c]) if r.is_i64() && c.is_i64() => {
            TestGoalsSpec::Cells(vec![(r.as_i64().unwrap_or(0), c.as_i64().unwrap_or(0))])
        }
        _ => match TestGoalsSpec::from_json(v) {
            Ok(TestGoalsSpec::Draw(1)) => TestGoalsSpec::Draw(1),
            Ok(TestGoalsSpec::Room(r, Some(1))) => TestGoalsSpec::Room(r, Some(1)),
            _ => {
                return Err(Error::InvalidRequest(format!(
                    "switch_goal must be a cell [row, col], {{\"draw\": 1}} or {{\"room\": R, \"draw\": 1}} (R a room's number or \"other\"), not {v}"
                )))
            }
        },
    };
    let mut g = goals_at("switch_goal", grid, mdp, hallways, &spec, seed, false)?;
    Ok(g.remove(0))
}

#[cfg(feature = "transfer")]
/// The cells of `{"room": room}` (every one) or `{"room": room, "draw": k}` (k drawn
/// with the seed, as `{"draw": k}` draws), among [`candidates`]. Errors name
/// `key.room` and `key.draw`.
fn room_cells(
    key: &'static str,
    grid: &Grid,
    mdp: &Mdp,
    hallways: &[StateId],
    room: Room,
    k: Option<u64>,
    seed: u64,
) -> Result<Vec<Coord>> {
    let (room_key, draw_key) = if key == "test_goals" {
        ("test_goals.room", "test_goals.draw")
    } else {
        ("switch_goal.room", "switch_goal.draw")
    };
    let all = rooms(grid, mdp, hallways);
    let dest = mdp.destination();
    let listing = || {
        (all.iter().enumerate())
            .map(|(i, c)| format!("{i} from {}", mdp.coord(c[0])))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let cells: Vec<StateId> = match room {
        Room::At(r) => match all.get(r as usize) {
            Some(c) => c.clone(),
            None => {
                return Err(Error::param(
                    room_key,
                    r,
                    format!(
                        "must be a room of the world: 0 to {} ({}) or \"other\"",
                        all.len().saturating_sub(1),
                        listing()
                    ),
                ))
            }
        },
        Room::Other => (all.iter())
            .filter(|c| !c.contains(&dest))
            .flatten()
            .copied()
            .collect(),
    };
    let reach = mdp.reach_distances(dest);
    let mut pool: Vec<StateId> = (cells.into_iter())
        .filter(|&s| s != dest && reach[s.idx()] != u32::MAX)
        .collect();
    pool.sort_unstable();
    if pool.is_empty() {
        return Err(Error::InvalidRequest(format!(
            "{room_key}: {} holds no open cell besides the training destination that it can reach (the world's rooms: {})",
            match room {
                Room::At(r) => format!("room {r}"),
                Room::Other => "no other room".to_string(),
            },
            listing()
        )));
    }
    let chosen = match k {
        None if pool.len() > MAX_TEST_GOALS => {
            return Err(Error::InvalidRequest(format!(
                "{room_key}: the room holds {} cells, more than the {MAX_TEST_GOALS} test destinations allowed; draw some of them with {{\"room\": …, \"draw\": k}}",
                pool.len()
            )))
        }
        None => pool.into_iter().map(|s| mdp.coord(s)).collect(),
        Some(k) => draw(mdp, pool, k, draw_key, "the room's open cells that can be test destinations", seed)?,
    };
    Ok(chosen)
}

#[cfg(feature = "transfer")]
/// `k` distinct cells of `pool` drawn with the seed (stream TEST_GOALS), refused under
/// `key` unless 1 ≤ k ≤ min(|pool|, [`MAX_TEST_GOALS`]) (`pool` says what it holds).
fn draw(
    mdp: &Mdp,
    pool: Vec<StateId>,
    k: u64,
    key: &'static str,
    pool_is: &str,
    seed: u64,
) -> Result<Vec<Coord>> {
    let most = pool.len().min(MAX_TEST_GOALS);
    if k == 0 || k > most as u64 {
        return Err(Error::param(
            key,
            k,
            format!("must be 1 to {most} ({pool_is}, at most {MAX_TEST_GOALS})"),
        ));
    }
    let mut rng = Rng::stream(seed, &[stream::TEST_GOALS]);
    Ok(rng
        .sample(pool, k as usize)
        .into_iter()
        .map(|s| mdp.coord(s))
        .collect())
}

#[cfg(feature = "transfer")]
fn goals_at(
    key: &'static str,
    grid: &Grid,
    mdp: &Mdp,
    hallways: &[StateId],
    spec: &TestGoalsSpec,
    seed: u64,
    allow_training: bool,
) -> Result<Vec<TestGoal>> {
    let place = |i: usize| {
        if key == "test_goals" {
            format!("{key}[{i}]")
        } else {
            key.to_string()
        }
    };
    let cells: Vec<Coord> = match spec {
        TestGoalsSpec::Cells(list) => {
            if list.is_empty() || list.len() > MAX_TEST_GOALS {
                return Err(Error::param(
                    "test_goals",
                    format!("{} cells", list.len()),
                    format!("must hold 1 to {MAX_TEST_GOALS} cells"),
                ));
            }
            let dist = mdp.reach_distances(mdp.destination());
            let mut out: Vec<Coord> = Vec::with_capacity(list.len());
            for (i, &(r, c)) in list.iter().enumerate() {
                let at = grid
                    .checked_coord(r, c)
                    .map_err(|e| Error::InvalidRequest(format!("{}: {e}", place(i))))?;
                let Some(s) = mdp.state_at(at) else {
                    return Err(Error::InvalidRequest(format!(
                        "{}: cell {at} is a wall; a test destination must be an open cell",
                        place(i)
                    )));
                };
                if s == mdp.destination() && !allow_training {
                    return Err(Error::InvalidRequest(format!(
                        "{}: cell {at} is the training destination (the request's destination); a test destination must differ from it",
                        place(i)
                    )));
                }
                if dist[s.idx()] == u32::MAX {
                    return Err(Error::InvalidRequest(format!(
                        "{}: cell {at} cannot be reached from the training destination {}; a test destination must be in its region",
                        place(i),
                        mdp.coord(mdp.destination())
                    )));
                }
                if out.contains(&at) {
                    return Err(Error::InvalidRequest(format!(
                        "{}: cell {at} is given twice",
                        place(i)
                    )));
                }
                out.push(at);
            }
            out
        }
        TestGoalsSpec::Draw(k) => {
            let pool = candidates(mdp);
            draw(
                mdp,
                pool,
                *k,
                "test_goals.draw",
                "the open cells of the training destination's region besides it",
                seed,
            )?
        }
        TestGoalsSpec::Room(room, k) => room_cells(key, grid, mdp, hallways, *room, *k, seed)?,
    };
    cells
        .into_iter()
        .map(|cell| {
            let mut g = grid.clone();
            g.set_destination(cell)?;
            Ok(TestGoal {
                cell,
                mdp: Arc::new(Mdp::new(&g, *mdp.dynamics())?),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::Protocol;

    #[test]
    fn a_protocol_s_name_is_the_one_requests_give_it() {
        for p in [Protocol::SameTask, Protocol::HeldOut, Protocol::Switch] {
            assert_eq!(serde_json::to_value(p).unwrap(), p.name(), "{p:?}");
        }
    }
}
