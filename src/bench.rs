//! Benchmark kernels shared by the native suite (`examples/bench.rs`) and the wasm one
//! (`scripts/bench.mjs`, through `wasm::bench`): the same work on the same inputs, so
//! the two sets of figures compare like with like. Each kernel builds its inputs once,
//! runs the measured work `reps` times and returns a checksum (so nothing is optimised
//! away). Timing is the caller's: the core has no clock.

use crate::error::{Error, Result};
use crate::grid::{maze, open_room, Grid, Preset};
use crate::mdp::{Dynamics, Mdp, StateId};
use crate::options::KeptBank;
use crate::plan::{ActionSet, GoalPlanner, PlanParams, Planner, LANES};

/// The grids the benchmarks run on: `four-rooms-pond`, `four-rooms-wall`, and N×N
/// `open-N`, `maze-N`, `rooms-N` (four rooms by walls) and `pondrooms-N` (four rooms
/// by ponds).
pub fn grid(name: &str) -> Result<Grid> {
    if let Ok(p) = Preset::from_name(name) {
        return p.grid(None, 0);
    }
    let bad = || {
        Error::InvalidRequest(format!(
            "unknown benchmark grid {name:?}: use a preset, open-N, maze-N, rooms-N or pondrooms-N"
        ))
    };
    let (kind, n) = name.split_once('-').ok_or_else(bad)?;
    let n: usize = n.parse().map_err(|_| bad())?;
    match kind {
        "open" => open_room(n, n),
        "maze" => maze(n, n, 1),
        // Four rooms joined by one door in each arm of a cross: of walls (rooms in the
        // goal MDPs too), or of ponds, which the option MDPs do not know about: the
        // expert walks round them, so no single option explains a demonstration and
        // every goal is solved.
        "rooms" => Preset::cross_rooms(n, false),
        "pondrooms" => Preset::cross_rooms(n, true),
        _ => Err(bad()),
    }
}

/// One value-iteration solve of the task MDP, `reps` times. Returns the sweeps of one.
pub fn plan(name: &str, reps: u32) -> Result<f64> {
    let mdp = Mdp::new(&grid(name)?, Dynamics::default())?;
    let mut sweeps = 0;
    for _ in 0..reps {
        sweeps = Planner::solve(&mdp, &PlanParams::default())?.sweeps;
    }
    Ok(sweeps as f64)
}

/// One goal solve per state (every candidate option's MDP), `reps` times, at the
/// given tolerance. Returns the number of optimal actions found (a checksum).
pub fn goal_solves(name: &str, tolerance: f64, reps: u32) -> Result<f64> {
    let mdp = Mdp::new(&grid(name)?, Dynamics::default())?;
    let n = mdp.n_states();
    let params = PlanParams {
        tolerance,
        ..PlanParams::default()
    };
    let mut sets = vec![ActionSet::default(); LANES * n];
    let mut total = 0u64;
    for _ in 0..reps {
        let mut planner = GoalPlanner::new(&mdp, 50.0, params)?;
        let goals: Vec<StateId> = (0..n as u32).map(StateId).collect();
        total = 0;
        for batch in goals.chunks(LANES) {
            let out = &mut sets[..batch.len() * n];
            planner.solve_batch(batch, out);
            total += out.iter().map(|s| s.len() as u64).sum::<u64>();
        }
    }
    Ok(total as f64)
}

/// The number of states of a benchmark grid.
pub fn states(name: &str) -> Result<usize> {
    Ok(Mdp::new(&grid(name)?, Dynamics::default())?.n_states())
}

/// Runs a kernel by name (`plan`, `goals`, …) with a policy bank of its own (so
/// `learn-all-warm` is warm only after its first repetition; see [`kernel_kept`]).
pub fn kernel(name: &str, grid: &str, reps: u32) -> Result<f64> {
    kernel_kept(name, grid, reps, &mut KeptBank::new())
}

/// Runs a kernel by name: the entry point of the wasm suite. `kept` is the caller's
/// policy bank, which `learn-all-warm` reuses and keeps between calls (as the page's
/// worker keeps one); the other kernels do not touch it.
pub fn kernel_kept(name: &str, grid: &str, reps: u32, kept: &mut KeptBank) -> Result<f64> {
    match name {
        "plan" => plan(grid, reps),
        "goals" => goal_solves(grid, 1e-8, reps),
        "agent-A" | "agent-A+L" | "agent-A+H" | "agent-H" => agent_steps(&name[6..], reps),
        "learn" => learn_pipeline(grid, false, None, reps),
        "learn-all" => learn_pipeline(grid, true, None, reps),
        // The bank kept from the call before: what a pond stroke or a moved destination
        // costs once the world's goals are solved.
        "learn-all-warm" => learn_pipeline(grid, true, Some(kept), reps),
        _ => Err(Error::InvalidRequest(format!(
            "unknown benchmark kernel {name:?}"
        ))),
    }
}

/// Q-learning on `four-rooms-pond`: `agents` fresh agents of 3000 episodes each (the
/// work of an experiment's repetitions, long exploring episodes included) with the set
/// `A`, `A+H` (the hallways), `A+L` (a typical learned set: two hallways and the
/// destination, fixed so the figure does not depend on a learning run) or `H` (the
/// hallways alone, 300 episodes: most of them run to the cap). Returns the number of
/// primitive steps taken, for steps per second.
pub fn agent_steps(set: &str, agents: u32) -> Result<f64> {
    use crate::agents::{Agent, AgentParams, Tables};
    use crate::grid::FOUR_ROOMS_HALLWAYS;
    use crate::options::build_options;
    let mdp = Mdp::new(&grid("four-rooms-pond")?, Dynamics::default())?;
    let hall: Vec<StateId> = FOUR_ROOMS_HALLWAYS
        .iter()
        .filter_map(|&c| mdp.state_at(c))
        .collect();
    let subgoals = match set {
        "A" => vec![],
        "A+H" | "H" => hall,
        "A+L" => vec![hall[0], hall[1], mdp.destination()],
        _ => {
            return Err(Error::InvalidRequest(format!(
                "unknown benchmark set {set:?}"
            )))
        }
    };
    let options = build_options(&mdp, &subgoals, 50.0, PlanParams::default())?;
    let tables = Tables::new(&mdp, set != "H", &options)?;
    // H alone mostly runs into the cap at this destination: a tenth of the episodes.
    let episodes = if set == "H" { 300 } else { 3000 };
    let mut steps = 0u64;
    for k in 0..agents {
        let mut agent = Agent::new(&tables, AgentParams::default(), 42 + k as u64);
        agent.episodes(episodes, |_, ep| {
            steps += ep.steps as u64;
            true
        });
    }
    Ok(steps as f64)
}

/// The options pipeline of §3, cold (a fresh policy bank each time; with `kept`, the
/// caller's bank, kept from the call before): candidate
/// policies, segmentation of 4 expert demonstrations (drawn once, cap 4·S so they
/// reach the destination even in big mazes), Δ distances, DBSCAN, selection. With
/// `all_goals` the tie-break is `lowest`, which disables the end-state shortcut, so
/// every goal of the demonstrated component is solved (the worst case). On the `pondrooms` grids
/// ponds cost 50 so the expert walks round them. Returns |L|.
pub fn learn_pipeline(
    name: &str,
    all_goals: bool,
    kept: Option<&mut KeptBank>,
    reps: u32,
) -> Result<f64> {
    use crate::demos::{generate, DemoParams};
    use crate::options::{LearnParams, TieBreak};
    let mut dynamics = Dynamics::default();
    if name.starts_with("pondrooms") {
        dynamics.rewards.pond = -50.0;
    }
    let mdp = Mdp::new(&grid(name)?, dynamics)?;
    let plan = Planner::solve(&mdp, &PlanParams::default())?;
    let demos = generate(
        &mdp,
        &plan,
        &DemoParams {
            count: 4,
            cap: 4 * mdp.n_states(),
            ..DemoParams::default()
        },
        1,
    )?
    .demos;
    let mut params = LearnParams::default();
    if all_goals {
        params.tie_break = TieBreak::Lowest;
    }
    let mut size = 0;
    let warm = kept.is_some();
    let mut own = KeptBank::new();
    let kept = kept.unwrap_or(&mut own);
    for _ in 0..reps {
        if !warm {
            kept.clear();
        }
        size = kept.learn(&mdp, &demos, &params, 1)?.candidates.len();
    }
    Ok(size as f64)
}
