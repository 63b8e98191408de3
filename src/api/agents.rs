//! The agent and experiment stages: `train`, `experiment`, `experiment-slice`,
//! `experiment-merge`, `paper-setups` and (command line only) `paper`.
//!
//! Keys besides the world's (see `docs/agents.md` for the full reference):
//! - `set` (train) / `sets` (experiments): `"A"`, `"H"`, `"L"`, `"R"`, `"A+H"`, `"A+L"`,
//!   `"A+R"`, or `{"name", "primitives": bool, "subgoals": [[row, col], …]}`.
//! - `agent`: {alpha, epsilon, cap, episodes, smdp, intra, interruption}.
//! - `repetitions`, `window`, `demos` {count, cap}, `plan` {…}, `option_reward` (c),
//!   `random_subgoals` (|R|), `options` (the options stage's parameters, passed as is
//!   to [`learner_from`]), `threads` (0 = all cores; never changes results).
//! - `experiment-slice`: `reps: [start, end)`; `experiment-merge`: `partials: […]`.

use serde::Serialize;
use serde_json::{json, Map, Value};

use super::{finish, take, take_opt, to_value, World};
use crate::agents::{Agent, AgentParams, SetSpec};
use crate::demos::{DemoParams, Demonstration};
use crate::error::{Error, Result};
use crate::experiment::paper::{paper_setups, PaperSetup, Reading, Scale, PAPER_SEED, PAPER_SETS};
use crate::experiment::{agent_seed, Experiment, Partial, Results, Runner};
use crate::mdp::{Mdp, StateId};
use crate::plan::PlanParams;
use crate::rng::{derive_seed, Rng};

/// A learner of subgoals as the experiment runner takes it (see
/// [`crate::experiment::Learner`]).
pub type BoxedLearner =
    Box<dyn Fn(&Mdp, &[Demonstration], u64) -> Result<Vec<StateId>> + Sync + Send>;

/// The options stage's learner (`options::learn`, §3), configured by the request's
/// `"options"` value (absent or null: the defaults). Its parameters are checked here,
/// before any repetition runs. L is the chosen subgoals (top-k cluster
/// representatives).
pub fn learner_from(options: &Value) -> Result<BoxedLearner> {
    let params: crate::options::LearnParams = if options.is_null() {
        Default::default()
    } else {
        super::parse_at(options.clone(), "options")?
    };
    params.validate()?;
    Ok(Box::new(
        move |mdp: &Mdp, demos: &[Demonstration], seed: u64| {
            crate::options::learn(mdp, demos, &params, seed).map(|l| l.chosen)
        },
    ))
}

/// Parses one set: a built-in name or a custom `{name, primitives, subgoals}`. `place`
/// is where the set is in the request (`set`, `sets[2]`), for cell errors.
fn parse_set(v: Value, w: &World, place: &str) -> Result<SetSpec> {
    match v {
        Value::String(name) => SetSpec::named(&name),
        Value::Object(mut m) => {
            let name: String = take_opt(&mut m, "name")?.ok_or_else(|| {
                Error::InvalidRequest("a custom option set needs a \"name\"".into())
            })?;
            let primitives: bool = take(&mut m, "primitives")?;
            let cells: Vec<(i64, i64)> = take(&mut m, "subgoals")?;
            finish(m, "custom option set")?;
            let mut goals = Vec::with_capacity(cells.len());
            for (i, (r, c)) in cells.into_iter().enumerate() {
                let at = w.grid.checked_coord(r, c).map_err(|e| {
                    Error::InvalidRequest(format!("{place}.subgoals[{i}]: {e}"))
                })?;
                match w.mdp.state_at(at) {
                    Some(s) => goals.push(s),
                    None => {
                        return Err(Error::InvalidRequest(format!(
                            "subgoal {at} of option set {name:?} is on a wall"
                        )))
                    }
                }
            }
            SetSpec::custom(&name, primitives, goals, &w.mdp)
        }
        other => Err(Error::InvalidRequest(format!(
            "an option set is a name like \"A+L\" or an object {{\"name\", \"primitives\", \"subgoals\"}}, not {other}"
        ))),
    }
}

/// The experiment keys of a request (everything but the world and the stage's own).
pub(super) struct Parsed {
    pub(super) world: World,
    pub(super) exp: Experiment,
    pub(super) options: Value,
    threads: usize,
}

/// A hash of the request minus the keys that do not change results (`reps`,
/// `threads`, `partials`), so that partial results of different requests are not
/// merged by mistake. serde_json maps are sorted, so the text is canonical. The
/// request is normalised first: a key (or a key of an object like `agent`) written
/// with its default value, or null, is left out as if absent, so writing a default or
/// leaving it out gives the same fingerprint (and a request that writes none hashes as
/// it always did).
pub(super) fn fingerprint(req: &Map<String, Value>) -> String {
    let mut m = req.clone();
    for k in ["reps", "threads", "partials"] {
        m.remove(k);
    }
    let m = match strip_defaults(&Value::Object(m), &super::schema::stage_defaults()) {
        Some(v) => v,
        None => Value::Object(Map::new()),
    };
    let text = format!("agents-v1 {m}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// `v` without what equals `default` (`None` when all of it does): null is absent; an
/// object loses the keys equal to the default's (recursively); numbers compare by
/// value (`20` and `20.0`).
fn strip_defaults(v: &Value, default: &Value) -> Option<Value> {
    match (v, default) {
        (Value::Null, _) => None,
        (Value::Object(m), Value::Object(d)) => {
            let kept: Map<String, Value> = m
                .iter()
                .filter_map(|(k, x)| match d.get(k) {
                    Some(dx) => strip_defaults(x, dx).map(|y| (k.clone(), y)),
                    None if x.is_null() => None,
                    None => Some((k.clone(), x.clone())),
                })
                .collect();
            (!kept.is_empty()).then_some(Value::Object(kept))
        }
        (Value::Number(a), Value::Number(b)) if a == b || a.as_f64() == b.as_f64() => None,
        _ if v == default => None,
        _ => Some(v.clone()),
    }
}

pub(super) fn take_experiment(req: &mut Map<String, Value>) -> Result<Parsed> {
    let world = World::take(req)?;
    let sets: Option<Vec<Value>> = take_opt(req, "sets")?;
    let sets = match sets {
        Some(v) => v
            .into_iter()
            .enumerate()
            .map(|(i, s)| parse_set(s, &world, &format!("sets[{i}]")))
            .collect::<Result<Vec<_>>>()?,
        None => PAPER_SETS
            .iter()
            .map(|n| SetSpec::named(n))
            .collect::<Result<_>>()?,
    };
    let d = Experiment::default();
    let exp = Experiment {
        sets,
        agent: take(req, "agent")?,
        repetitions: take_opt(req, "repetitions")?.unwrap_or(d.repetitions),
        window: take_opt(req, "window")?.unwrap_or(d.window),
        demos: take::<DemoParams>(req, "demos")?,
        plan: take::<PlanParams>(req, "plan")?,
        option_reward: take_opt(req, "option_reward")?.unwrap_or(d.option_reward),
        random_subgoals: take_opt(req, "random_subgoals")?.unwrap_or(d.random_subgoals),
        discover: take_discover(req)?,
        seed: world.seed,
    };
    let options = super::remove(req, "options").unwrap_or(Value::Null);
    let threads = super::schema::THREADS.check("threads", take::<u32>(req, "threads")?)? as usize;
    Ok(Parsed {
        world,
        exp,
        options,
        threads,
    })
}

/// The `discover` key of an experiment or train request (builds with every stage;
/// elsewhere the key is unknown, as the sets that read it are).
fn take_discover(req: &mut Map<String, Value>) -> Result<crate::discover::DiscoverParams> {
    if cfg!(feature = "all-stages") {
        take(req, "discover")
    } else {
        Ok(Default::default())
    }
}

/// Runs repetitions `reps` of a parsed request.
fn run_parsed(p: &Parsed, reps: Option<(u32, u32)>) -> Result<Partial> {
    let learner = learner_from(&p.options)?;
    let runner = Runner::new(
        &p.world.mdp,
        &p.world.hand_subgoals,
        &p.exp,
        Some(&*learner),
    )?;
    let (a, b) = reps.unwrap_or((0, p.exp.repetitions));
    runner.run(a..b, p.threads, &super::progress_control())
}

/// The episodes `p` runs over all its repetitions, for progress.
fn episodes_of(p: &Parsed) -> u64 {
    p.exp.repetitions as u64 * p.exp.sets.len() as u64 * p.exp.agent.episodes as u64
}

/// The `experiment` stage.
///
/// On the command line, `out_dir` (with an optional file stem `name`, default
/// `experiment`) also writes `<name>.csv` and `<name>.svg` there, as the `paper` stage
/// does for its six, and the result gains `files`.
pub(super) fn experiment_stage(mut req: Map<String, Value>) -> Result<Value> {
    let out_dir: Option<String> = take_opt(&mut req, "out_dir")?;
    let name: Option<String> = take_opt(&mut req, "name")?;
    let p = take_experiment(&mut req)?;
    finish(req, "experiment")?;
    let stem = match (&out_dir, name) {
        (None, Some(_)) => {
            return Err(Error::InvalidRequest(
                "\"name\" names the files written to \"out_dir\": give out_dir too".into(),
            ))
        }
        (_, Some(n)) => file_stem(n)?,
        (_, None) => "experiment".to_string(),
    };
    let dir = out_dir.as_deref().map(output_dir).transpose()?;
    super::PROGRESS.expect(episodes_of(&p));
    let partial = run_parsed(&p, None)?;
    let results = Results::from_partial(&p.exp, &partial, p.world.mdp.coords())?;
    let mut v = results_value(&p, &results)?;
    if let Some(dir) = dir {
        let files = write_plots(&dir, &stem, &results, &stem)?;
        if let Value::Object(m) = &mut v {
            m.insert("files".into(), json!(files));
        }
    }
    Ok(v)
}

/// A file stem from a request: 1 to 64 letters, digits, `-`, `_` or `.`, not starting
/// with `.` (so it cannot leave the folder or hide).
fn file_stem(n: String) -> Result<String> {
    let ok = (1..=64).contains(&n.len())
        && !n.starts_with('.')
        && n.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    if ok {
        Ok(n)
    } else {
        Err(Error::InvalidRequest(format!(
            "name {n:?} is not a file name: use 1 to 64 letters, digits, '-', '_' or '.', not starting with '.'"
        )))
    }
}

/// The folder a request names for its files, created (before any long run starts, so a
/// bad path fails at once).
#[cfg(not(target_arch = "wasm32"))]
fn output_dir(dir: &str) -> Result<std::path::PathBuf> {
    let path = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&path)
        .map_err(|e| Error::InvalidRequest(format!("cannot create {}: {e}", path.display())))?;
    Ok(path)
}

#[cfg(target_arch = "wasm32")]
fn output_dir(_dir: &str) -> Result<std::path::PathBuf> {
    Err(Error::InvalidRequest(
        "\"out_dir\" writes files: run this from the command line (in the browser, leave out_dir out)".into(),
    ))
}

/// Writes `<stem>.csv` and `<stem>.svg` (titled `title`) under `dir`; returns their paths.
#[cfg(not(target_arch = "wasm32"))]
pub(super) fn write_plots(
    dir: &std::path::Path,
    stem: &str,
    results: &Results,
    title: &str,
) -> Result<Vec<String>> {
    use crate::experiment::plot;
    let io = |path: &std::path::Path, e: std::io::Error| {
        Error::InvalidRequest(format!("cannot write {}: {e}", path.display()))
    };
    let csv_path = dir.join(format!("{stem}.csv"));
    std::fs::write(&csv_path, plot::csv(results)).map_err(|e| io(&csv_path, e))?;
    let svg_path = dir.join(format!("{stem}.svg"));
    std::fs::write(&svg_path, plot::svg(results, title)).map_err(|e| io(&svg_path, e))?;
    Ok(vec![
        csv_path.display().to_string(),
        svg_path.display().to_string(),
    ])
}

/// In wasm there is no folder to write to ([`output_dir`] refuses first), and the plot
/// code stays out of the module.
#[cfg(target_arch = "wasm32")]
fn write_plots(
    _dir: &std::path::Path,
    _stem: &str,
    _results: &Results,
    _title: &str,
) -> Result<Vec<String>> {
    output_dir("").map(|_| Vec::new())
}

/// The `experiment-slice` stage: integer sums over `reps: [start, end)`.
pub(super) fn slice_stage(mut req: Map<String, Value>) -> Result<Value> {
    let fp = fingerprint(&req);
    let reps: (u32, u32) = take_opt(&mut req, "reps")?.ok_or_else(|| {
        Error::InvalidRequest("an experiment-slice request needs \"reps\": [start, end)".into())
    })?;
    let p = take_experiment(&mut req)?;
    finish(req, "experiment-slice")?;
    let partial = run_parsed(&p, Some(reps))?;
    let mut v = to_value(&partial)?;
    if let Value::Object(m) = &mut v {
        m.insert("fingerprint".into(), Value::String(fp));
    }
    Ok(v)
}

/// The `experiment-merge` stage: the request plus `partials` → what `experiment` gives.
pub(super) fn merge_stage(mut req: Map<String, Value>) -> Result<Value> {
    let fp = fingerprint(&req);
    let partials: Vec<Value> = take_opt(&mut req, "partials")?.ok_or_else(|| {
        Error::InvalidRequest("an experiment-merge request needs \"partials\": […]".into())
    })?;
    let p = take_experiment(&mut req)?;
    finish(req, "experiment-merge")?;
    p.exp.validate(p.world.hand_subgoals.len())?;
    let mut total = Partial::zero(&p.exp);
    for (i, v) in partials.into_iter().enumerate() {
        let Value::Object(mut m) = v else {
            return Err(Error::InvalidRequest(format!(
                "partials[{i}] is not an object"
            )));
        };
        match m.remove("fingerprint") {
            Some(Value::String(f)) if f == fp => {}
            _ => {
                return Err(Error::InvalidRequest(format!(
                    "partials[{i}] was computed for another request (its fingerprint differs)"
                )))
            }
        }
        let part: Partial = super::parse_at(Value::Object(m), &format!("partials[{i}]"))?;
        part.check(&p.exp)?;
        total.merge(&part)?;
    }
    results_value(
        &p,
        &Results::from_partial(&p.exp, &total, p.world.mdp.coords())?,
    )
}

/// An experiment's results as the stages return them, with the destination's cell
/// `[row, col]` (so the result says where its runs went, as `paper`'s do, and the
/// summary table can count the runs whose L holds it).
pub(super) fn results_value(p: &Parsed, results: &Results) -> Result<Value> {
    let mut v = to_value(results)?;
    if let Value::Object(m) = &mut v {
        m.insert("destination".into(), json!(destination_of(p)));
    }
    Ok(v)
}

pub(super) fn destination_of(p: &Parsed) -> [u64; 2] {
    let d = p.world.mdp.coord(p.world.mdp.destination());
    [d.row as u64, d.col as u64]
}

/// The `train` stage: one agent, one set, the streams of repetition 0 of the same
/// experiment (so its `steps` equal that repetition's).
pub(super) fn train_stage(mut req: Map<String, Value>) -> Result<Value> {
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
        discover: take_discover(&mut req)?,
        seed: world.seed,
    };
    let options = super::remove(&mut req, "options").unwrap_or(Value::Null);
    finish(req, "train")?;
    let learner = learner_from(&options)?;
    let mdp = &world.mdp;
    let runner = Runner::new(mdp, &world.hand_subgoals, &exp, Some(&*learner))?;
    let goals = runner.rep_subgoals(0)?;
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
    let q: Vec<Vec<Option<f64>>> = (0..mdp.n_states())
        .map(|s| {
            (0..n_opt)
                .map(|o| {
                    let v = agent.q_at(StateId(s as u32), o);
                    v.is_finite().then_some(v)
                })
                .collect()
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
        state: u32,
        option: Option<usize>,
    }
    let cell = |s: StateId| {
        let c = mdp.coord(s);
        [c.row, c.col]
    };
    Ok(json!({
        "set": set.name,
        "option_names": tables.option_names(mdp),
        "subgoals": tables.subgoals().iter().map(|&g| cell(g)).collect::<Vec<_>>(),
        "steps": steps,
        "capped": capped,
        "q": q,
        "greedy": agent.greedy(),
        "rollout": roll.steps.iter().map(|&(s, o)| Step { state: s.0, option: o }).collect::<Vec<_>>(),
        "rollout_end": {"state": roll.final_state.0, "reached": roll.reached},
    }))
}

fn parse_scale(req: &mut Map<String, Value>) -> Result<(Scale, Reading)> {
    let scale: Option<String> = take_opt(req, "scale")?;
    let scale = match scale.as_deref() {
        None | Some("quick") => Scale::Quick,
        Some("full") => Scale::Full,
        Some(s) => {
            return Err(Error::InvalidRequest(format!(
                "scale {s:?}: use \"quick\" (20 × 300) or \"full\" (200 × 3000)"
            )))
        }
    };
    let reading: Option<String> = take_opt(req, "reading")?;
    let reading = match reading.as_deref() {
        None | Some("index") => Reading::Index,
        Some("literal") => Reading::Literal,
        Some(s) => {
            return Err(Error::InvalidRequest(format!(
                "reading {s:?}: use \"index\" ([47] = (3,8)) or \"literal\" ([47] = (3,5))"
            )))
        }
    };
    Ok((scale, reading))
}

/// The `change` of a `paper` or `paper-setups` request: a JSON merge patch (RFC 7396)
/// applied to each of the six requests, e.g. `{"options": {"consistency": "strict"},
/// "sets": ["L", "A+L"]}` (objects merge key by key, other values replace, `null`
/// removes). Each changed request is checked here, before anything runs.
fn take_change(req: &mut Map<String, Value>, reading: Reading, scale: Scale) -> Result<Value> {
    let change = super::remove(req, "change").unwrap_or(Value::Null);
    match &change {
        Value::Null => return Ok(change),
        Value::Object(_) => {}
        _ => {
            return Err(Error::InvalidRequest(
                "change must be an object merged into each setup's request, e.g. {\"agent\": {\"interruption\": true}}".into(),
            ))
        }
    }
    for s in paper_setups(reading) {
        let mut r = setup_request(&s, scale, &change);
        // Everything an experiment checks before it runs.
        let checked = take_experiment(&mut r).and_then(|p| {
            finish(r, "experiment")?;
            let learner = learner_from(&p.options)?;
            Runner::new(
                &p.world.mdp,
                &p.world.hand_subgoals,
                &p.exp,
                Some(&*learner),
            )
            .map(|_| ())
        });
        checked.map_err(|e| Error::InvalidRequest(format!("change: {e}")))?;
    }
    Ok(change)
}

/// RFC 7396: `patch` merged into `target` (an object patch merges key by key into an
/// object, `null` removing the key; any other patch replaces the target).
pub(super) fn merge_patch(target: &mut Value, patch: &Value) {
    let Value::Object(p) = patch else {
        *target = patch.clone();
        return;
    };
    if !target.is_object() {
        *target = Value::Object(Map::new());
    }
    if let Value::Object(t) = target {
        for (k, v) in p {
            if v.is_null() {
                t.remove(k);
            } else {
                merge_patch(t.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
    }
}

/// The experiment request of one paper setup, with `change` (a merge patch, or null).
fn setup_request(s: &PaperSetup, scale: Scale, change: &Value) -> Map<String, Value> {
    let mut v = json!({
        "preset": s.preset,
        "destination": [s.destination.row, s.destination.col],
        "sets": PAPER_SETS,
        "repetitions": scale.repetitions(),
        "agent": {"episodes": scale.episodes()},
        "window": 20,
        "seed": PAPER_SEED,
    });
    if change.is_object() {
        merge_patch(&mut v, change);
    }
    match v {
        Value::Object(m) => m,
        _ => unreachable!("json! object"),
    }
}

fn setup_title(s: &PaperSetup) -> String {
    let flavour = if s.preset.ends_with("pond") {
        "pond"
    } else {
        "wall"
    };
    format!(
        "Fig. {}: {flavour}, destination {} = {}",
        s.figure, s.label, s.destination
    )
}

/// The `paper-setups` stage: the six requests of §4.2.
pub(super) fn paper_setups_stage(mut req: Map<String, Value>) -> Result<Value> {
    let (scale, reading) = parse_scale(&mut req)?;
    let change = take_change(&mut req, reading, scale)?;
    finish(req, "paper-setups")?;
    let list: Vec<Value> = paper_setups(reading)
        .iter()
        .map(|s| {
            json!({
                "id": s.id,
                "figure": s.figure,
                "label": s.label,
                "title": setup_title(s),
                "request": Value::Object(setup_request(s, scale, &change)),
            })
        })
        .collect();
    Ok(json!({ "setups": list }))
}

/// The `paper` stage (command line): all six experiments, CSV and SVG per experiment
/// and a summary table under `out_dir`; the summaries as the JSON result.
#[cfg(not(target_arch = "wasm32"))]
pub(super) fn paper_stage(mut req: Map<String, Value>) -> Result<Value> {
    use std::fmt::Write;
    let (scale, reading) = parse_scale(&mut req)?;
    let out_dir: String = take_opt(&mut req, "out_dir")?.ok_or_else(|| {
        Error::InvalidRequest("a paper request needs \"out_dir\", the folder to write to".into())
    })?;
    let threads = take::<u32>(&mut req, "threads")? as usize;
    let change = take_change(&mut req, reading, scale)?;
    finish(req, "paper")?;
    let dir = output_dir(&out_dir)?;
    let mut table = String::new();
    if !change.is_null() {
        let _ = writeln!(table, "Each setup's request changed by `{change}`.\n");
    }
    table.push_str(
        "| experiment | set | first 20 | last 20 | all | capped | mean subgoals | destination a subgoal | most frequent subgoals (runs) |\n|---|---|---:|---:|---:|---:|---:|---:|---|\n",
    );
    let mut out = Vec::new();
    let mut parsed = Vec::new();
    for s in paper_setups(reading) {
        let mut r = setup_request(&s, scale, &change);
        r.insert("threads".into(), json!(threads));
        parsed.push((s, take_experiment(&mut r)?));
    }
    super::PROGRESS.expect(parsed.iter().map(|(_, p)| episodes_of(p)).sum());
    let mut outcomes = Vec::new();
    for (s, p) in parsed {
        let results = Results::from_partial(&p.exp, &run_parsed(&p, None)?, p.world.mdp.coords())?;
        let title = setup_title(&s);
        let files = write_plots(&dir, &s.id, &results, &title)?;
        let dest = destination_of(&p);
        outcomes.push(crate::experiment::claims::outcome(&s.id, &results, dest));
        for set in &results.sets {
            let m = &set.summary;
            let in_set = crate::experiment::runs_at(&m.subgoal_runs, dest);
            let _ = writeln!(
                table,
                "| {} | {} | {:.1} | {:.1} | {:.1} | {:.4} | {:.2} | {}/{} | {} |",
                s.id,
                set.name,
                m.first,
                m.last,
                m.all,
                m.capped_fraction,
                m.mean_subgoals,
                in_set,
                results.repetitions,
                crate::experiment::top_subgoals(&m.subgoal_runs, 5)
            );
        }
        out.push(json!({
            "id": s.id,
            "title": title,
            "destination": dest,
            "repetitions": results.repetitions,
            "files": files,
            "sets": results.sets.iter().map(|x| json!({"name": x.name, "summary": x.summary})).collect::<Vec<_>>(),
        }));
    }
    // The paper's claims, judged on this run by the rules of experiment::claims.
    let judged = crate::experiment::claims::judge(&outcomes);
    table.push_str("\n## The paper's claims on this run\n\n");
    table.push_str(&crate::experiment::claims::verdicts_markdown(&judged));
    let md = dir.join("summary.md");
    std::fs::write(&md, &table)
        .map_err(|e| Error::InvalidRequest(format!("cannot write {}: {e}", md.display())))?;
    Ok(json!({
        "scale": if scale == Scale::Full { "full" } else { "quick" },
        "out_dir": out_dir,
        "summary_file": md.display().to_string(),
        "change": change,
        "experiments": out,
        "claims": judged.iter().map(|j| json!({
            "number": j.number,
            "verdict": j.verdict.map_or("not run", |v| v.as_str()),
            "because": j.because,
        })).collect::<Vec<_>>(),
    }))
}

#[cfg(target_arch = "wasm32")]
pub(super) fn paper_stage(_req: Map<String, Value>) -> Result<Value> {
    Err(Error::InvalidRequest(
        "the paper stage writes files: run it from the command line; in the browser run paper-setups and then experiment-slice".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 7396 Appendix A, every example: (target, patch, result).
    #[test]
    fn merge_patch_follows_rfc_7396() {
        let cases = [
            (r#"{"a":"b"}"#, r#"{"a":"c"}"#, r#"{"a":"c"}"#),
            (r#"{"a":"b"}"#, r#"{"b":"c"}"#, r#"{"a":"b","b":"c"}"#),
            (r#"{"a":"b"}"#, r#"{"a":null}"#, r#"{}"#),
            (r#"{"a":"b","b":"c"}"#, r#"{"a":null}"#, r#"{"b":"c"}"#),
            (r#"{"a":["b"]}"#, r#"{"a":"c"}"#, r#"{"a":"c"}"#),
            (r#"{"a":"c"}"#, r#"{"a":["b"]}"#, r#"{"a":["b"]}"#),
            (
                r#"{"a":{"b":"c"}}"#,
                r#"{"a":{"b":"d","c":null}}"#,
                r#"{"a":{"b":"d"}}"#,
            ),
            (r#"{"a":[{"b":"c"}]}"#, r#"{"a":[1]}"#, r#"{"a":[1]}"#),
            (r#"["a","b"]"#, r#"["c","d"]"#, r#"["c","d"]"#),
            (r#"{"a":"b"}"#, r#"["c"]"#, r#"["c"]"#),
            (r#"{"a":"foo"}"#, r#"null"#, r#"null"#),
            (r#"{"a":"foo"}"#, r#""bar""#, r#""bar""#),
            (r#"{"e":null}"#, r#"{"a":1}"#, r#"{"e":null,"a":1}"#),
            (r#"[1,2]"#, r#"{"a":"b","c":null}"#, r#"{"a":"b"}"#),
            (
                r#"{}"#,
                r#"{"a":{"bb":{"ccc":null}}}"#,
                r#"{"a":{"bb":{}}}"#,
            ),
        ];
        for (target, patch, want) in cases {
            let mut t: Value = serde_json::from_str(target).unwrap();
            let p: Value = serde_json::from_str(patch).unwrap();
            merge_patch(&mut t, &p);
            let want: Value = serde_json::from_str(want).unwrap();
            assert_eq!(t, want, "{target} + {patch}");
        }
    }
}
