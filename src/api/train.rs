//! The `train` stage: one agent on one option set, with the streams of repetition 0 of
//! the same experiment (so its `steps` equal that repetition's), its Q table, greedy
//! options and one rollout.
//!
//! Keys besides the world's (see `docs/agents.md`): `set` (as one of an experiment's
//! `sets`), `agent`, `demos`, `plan`, `option_reward`, `random_subgoals`, `options`.

use serde::Serialize;
use serde_json::{json, Map, Value};

use super::experiment::{learner_from, parse_set};
use super::{finish, take, take_opt, World};
use crate::agents::{Agent, AgentParams};
use crate::error::{Error, Result};
use crate::experiment::{agent_seed, Experiment, Runner};
use crate::mdp::StateId;
use crate::options::KeptBank;
use crate::rng::{derive_seed, Rng};

/// The `train` stage: one agent, one set, the streams of repetition 0 of the same
/// experiment (so its `steps` equal that repetition's).
pub(super) fn train_stage(mut req: Map<String, Value>, bank: &mut KeptBank) -> Result<Value> {
    let world = World::take(&mut req)?;
    let set = parse_set(
        super::remove(&mut req, "set").ok_or_else(|| {
            Error::InvalidRequest("a train request needs \"set\", e.g. \"A+L\"".into())
        })?,
        &world,
        "set",
    )?;
    let agent_params: AgentParams = take(&mut req, "agent")?;
    let d = Experiment::default();
    let exp = Experiment {
        sets: vec![set.clone()],
        agent: agent_params,
        repetitions: 1,
        window: 1,
        demos: take(&mut req, "demos")?,
        plan: take(&mut req, "plan")?,
        option_reward: take_opt(&mut req, "option_reward")?.unwrap_or(d.option_reward),
        random_subgoals: take_opt(&mut req, "random_subgoals")?.unwrap_or(d.random_subgoals),
        discover: super::experiment::take_discover(&mut req)?,
        seed: world.seed,
    };
    let options = super::remove(&mut req, "options").unwrap_or(Value::Null);
    finish(req, "train")?;
    let learner = learner_from(&options)?;
    let mdp = &world.mdp;
    let runner = Runner::new(mdp, &world.hand_subgoals, &exp, Some(&*learner))?;
    let goals = runner.rep_subgoals(0, bank)?;
    let tables = runner.tables_of(0, &goals)?;
    let aseed = agent_seed(exp.seed, &set, 0);
    let mut agent = Agent::new(&tables, agent_params, aseed);
    let mut steps = Vec::with_capacity(agent_params.episodes as usize);
    let mut capped = 0u32;
    super::PROGRESS.expect(agent_params.episodes as u64);
    let ctl = super::progress_control();
    let mut tally = ctl.tally();
    agent.episodes(agent_params.episodes, |e, ep| {
        steps.push(ep.steps);
        capped += !ep.reached as u32;
        tally.episode(e, ep.steps);
        true
    });
    tally.finish(agent_params.episodes);
    let n_opt = tables.n_options();
    let cell = |s: StateId| super::cell(mdp, s);
    // Per state, in the order of the states (row-major over the non-wall cells): its
    // cell, then its values.
    let q: Vec<Value> = (0..mdp.n_states() as u32)
        .map(StateId)
        .map(|s| {
            let [r, c] = cell(s);
            let row: Vec<Option<f64>> = (0..n_opt)
                .map(|o| {
                    let v = agent.q_at(s, o);
                    v.is_finite().then_some(v)
                })
                .collect();
            json!([r, c, row])
        })
        .collect();
    let greedy: Vec<Value> = agent
        .greedy()
        .into_iter()
        .enumerate()
        .map(|(s, o)| {
            let [r, c] = cell(StateId(s as u32));
            json!([r, c, o])
        })
        .collect();
    let rseed = derive_seed(aseed, &[0x726f_6c6c]); // "roll"
    let starts = tables.starts();
    let start = starts[Rng::new(rseed).below(starts.len() as u32) as usize];
    let roll = agent.rollout(
        StateId(start),
        agent_params.cap.min(10_000),
        derive_seed(rseed, &[1]),
    );
    #[derive(Serialize)]
    struct Step {
        cell: [usize; 2],
        option: Option<usize>,
    }
    Ok(json!({
        "set": set.name,
        "option_names": tables.option_names(mdp),
        "subgoals": tables.subgoals().iter().map(|&g| cell(g)).collect::<Vec<_>>(),
        "steps": steps,
        "capped": capped,
        "q": q,
        "greedy": greedy,
        "rollout": roll.steps.iter().map(|&(s, o)| Step { cell: cell(s), option: o }).collect::<Vec<_>>(),
        "rollout_end": {"cell": cell(roll.final_state), "reached": roll.reached},
    }))
}
