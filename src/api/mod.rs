//! The JSON stages: one request document in, one result document out. The command line
//! ([`crate::cli`]) and the wasm module (`src/wasm.rs`) both call [`run`], so the same
//! request gives byte-identical output everywhere (floats are printed by `ryu`, the same
//! code on every platform).
//!
//! Every request may name its world with these keys (see `docs/api.md`):
//! `preset` (a preset name) or `map` (ASCII rows), `size` ([width, height], for the
//! open room and the maze), `destination` ([row, col], moves the destination),
//! `dynamics` ({p_intended, gamma, rewards: {free, pond, destination}}), `subgoals`
//! ([[row, col], …], the hand-made subgoals H; the four-rooms presets default to their
//! hallways) and `seed` (an integer in 0..=2^53−1, default 0). The remaining keys are
//! the stage's own; unknown keys are errors. Each stage's request is a typed struct
//! declared once with `request!` (`src/api/request.rs`), which gives its reader and its keys'
//! description; the `schema` stage returns every stage's (types, ranges, defaults,
//! help; [`schema`]), and a unit test checks that each stage reads exactly the keys
//! described. Each stage's result is a `Serialize` struct beside the stage. [`STAGES`]
//! is the one table of stages (name, help, keys, run); each stage's file owns its
//! request and its keys.

mod claims;
#[cfg(feature = "discover")]
mod discover;
pub(crate) mod experiment;
pub mod files;
mod options;
#[cfg(feature = "paper-setups")]
pub(crate) mod paper;
pub mod request;
pub mod schema;
mod table;
#[cfg(feature = "train-stage")]
mod train;
pub(crate) mod world;

pub use crate::options::KeptBank;
pub use experiment::learner_from;
pub use files::{Files, NoFiles};
pub use options::LearnRequest;
pub use request::Request;
pub use table::{intervals_note, summary_table, Cell, Line, LineIntervals, SummaryTable};
pub use world::World;

#[cfg(test)]
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};

use crate::de::{Fault, FromJson};
use crate::error::{Error, Result};

/// How far the long stages (`experiment`, `paper`) of this process have got, in
/// episodes, for a progress display (the command line shows it on a terminal). Runs in
/// several threads at once add up; it never changes results.
pub struct Progress {
    done: std::sync::atomic::AtomicU64,
    total: std::sync::atomic::AtomicU64,
}

impl Progress {
    /// Episodes finished and episodes announced so far.
    pub fn get(&self) -> (u64, u64) {
        use std::sync::atomic::Ordering::Relaxed;
        (self.done.load(Relaxed), self.total.load(Relaxed))
    }

    fn expect(&self, episodes: u64) {
        self.total
            .fetch_add(episodes, std::sync::atomic::Ordering::Relaxed);
    }
}

/// This process's [`Progress`].
pub static PROGRESS: Progress = Progress {
    done: std::sync::atomic::AtomicU64::new(0),
    total: std::sync::atomic::AtomicU64::new(0),
};

/// The largest request accepted, in bytes (a 128×128 map with many demonstrations fits
/// easily).
pub const MAX_REQUEST_BYTES: usize = 64 << 20;

/// One JSON stage: its name, one line of help, its request's keys (the `request!`
/// struct in the stage's file) and how it runs. [`STAGES`] is the one list of them:
/// the command line, wasm, the `schema` stage and `docs/api.md` all read it.
pub struct Stage {
    pub name: &'static str,
    pub help: &'static str,
    /// The request's keys with their defaults, in reading order (its `Request::fields`).
    pub fields: fn() -> Vec<crate::schema::Field>,
    run: Run,
}

/// A stage's result with its summary as a table.
type WithSummary = (Value, SummaryTable);

/// How a stage runs: a result, or a result and its summary as a table for a terminal;
/// a stage of the second kind may also write files to its request's `out_dir` (through
/// the caller's [`Files`], before its work names them and after it hands their bytes).
#[derive(Clone, Copy)]
enum Run {
    Plain(fn(Map<String, Value>, &mut KeptBank) -> Result<Value>),
    Summary(fn(Map<String, Value>, &mut KeptBank, &mut dyn Files) -> Result<WithSummary>),
}

impl Stage {
    /// Whether the stage also gives its summary as a table ([`run_with_summary`]).
    pub fn gives_summary(&self) -> bool {
        matches!(self.run, Run::Summary(_))
    }
}

/// Every stage, in pipeline order. A stage of the command line only is behind the
/// `all-stages` feature (the page's module leaves it out), `discover` and `train` behind
/// their own.
pub const STAGES: &[Stage] = &[
    #[cfg(feature = "all-stages")]
    Stage {
        name: "mdp",
        help: "The task MDP of a world: states, transitions and rewards (§4.1).",
        fields: world::MdpRequest::fields,
        run: Run::Plain(world::mdp_stage),
    },
    #[cfg(feature = "all-stages")]
    Stage {
        name: "plan",
        help: "Value iteration on the task MDP: values, Q and the optimal actions.",
        fields: world::PlanRequest::fields,
        run: Run::Plain(world::plan_stage),
    },
    Stage {
        name: "demos",
        help: "Expert demonstrations: the optimal policy rolled out from random starts (§3).",
        fields: world::DemosRequest::fields,
        run: Run::Plain(world::demos_stage),
    },
    #[cfg(feature = "all-stages")]
    Stage {
        name: "segment",
        help: "Segments demonstrations into options and gives the subgoals L (§3.1).",
        fields: options::SegmentRequest::fields,
        run: Run::Plain(options::segment_stage),
    },
    #[cfg(feature = "all-stages")]
    Stage {
        name: "dbscan",
        help: "DBSCAN on a distance matrix, as the reduction of §3.2 runs it.",
        fields: options::DbscanRequest::fields,
        run: Run::Plain(options::dbscan_stage),
    },
    Stage {
        name: "learn-options",
        help: "The whole of §3: demonstrations to learned subgoals, with the H and R baselines.",
        fields: options::LearnKeys::fields,
        run: Run::Plain(options::learn_stage),
    },
    #[cfg(feature = "discover")]
    Stage {
        name: "discover",
        help: "Options found another way (issue 20): visit frequency, diverse density, betweenness, eigenoptions or covering options.",
        fields: discover::DiscoverRequest::fields,
        run: Run::Plain(discover::discover_stage),
    },
    #[cfg(feature = "train-stage")]
    Stage {
        name: "train",
        help: "One agent on one option set: repetition 0 of the same experiment (§2.2).",
        fields: train::TrainRequest::fields,
        run: Run::Plain(train::train_stage),
    },
    #[cfg(feature = "all-stages")]
    Stage {
        name: "experiment",
        help: "Agents of several option sets over many repetitions: the curves of §4.2.",
        fields: experiment::ExperimentRequest::fields,
        run: Run::Summary(experiment::experiment_stage),
    },
    Stage {
        name: "experiment-slice",
        help: "Some repetitions of an experiment, as exact integer sums to merge.",
        fields: experiment::SliceRequest::fields,
        run: Run::Plain(experiment::slice_stage),
    },
    Stage {
        name: "experiment-merge",
        help: "Merges experiment-slice results into what experiment gives.",
        fields: experiment::MergeRequest::fields,
        run: Run::Plain(experiment::merge_stage),
    },
    #[cfg(feature = "paper-setups")]
    Stage {
        name: "paper-setups",
        help: "The requests of the six experiments of §4.2.",
        fields: paper::SetupsRequest::fields,
        run: Run::Plain(paper::paper_setups_stage),
    },
    #[cfg(feature = "paper-verdicts")]
    Stage {
        name: "paper-verdicts",
        help: "The paper's claims about its six experiments, judged on a run of them.",
        fields: claims::VerdictsRequest::fields,
        run: Run::Plain(claims::verdicts_stage),
    },
    Stage {
        name: "summary",
        help: "The summary table of an experiment's result, one typed line per option set.",
        fields: table::SummaryRequest::fields,
        run: Run::Plain(table::summary_stage),
    },
    #[cfg(feature = "all-stages")]
    Stage {
        name: "paper",
        help: "Runs the six experiments of §4.2 and writes their files (command line only).",
        fields: paper::PaperRequest::fields,
        run: Run::Summary(paper::paper_stage),
    },
    Stage {
        name: "schema",
        help: "This description of every stage's request.",
        fields: schema::SchemaRequest::fields,
        run: Run::Plain(schema::schema_stage),
    },
];

/// The stage called `name`, or the error [`run`] gives for any other (which a caller
/// can ask before it reads the request).
pub fn stage(name: &str) -> Result<&'static Stage> {
    // (Through `black_box`: a loop over the table, not one unrolled per row.)
    let stages: &'static [Stage] = std::hint::black_box(STAGES);
    stages
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| Error::UnknownStage {
            name: name.to_string(),
            known: stage_names().join(", "),
        })
}

/// The names of [`STAGES`], in order.
pub fn stage_names() -> Vec<&'static str> {
    STAGES.iter().map(|s| s.name).collect()
}

/// Whether `stage` is one of [`STAGES`]: the error [`run`] gives for any other.
pub fn check_stage(name: &str) -> Result<()> {
    stage(name).map(drop)
}

/// The goal groups a `learn-options` request would still solve with `kept`'s bank,
/// ascending: empty when its demonstrations need no more than what is kept or than the
/// end-state shortcut. With [`solve_goal_groups`] and [`import_goal_groups`] a caller
/// splits that work across threads or Web Workers; the result of `learn-options`
/// afterwards (run with the same `kept`) is the same bytes. A caller that takes every
/// step parses the request once with [`LearnRequest`] instead.
pub fn learn_options_groups(kept: &mut KeptBank, request: &str) -> Result<Vec<u32>> {
    LearnRequest::parse(request)?.groups(kept)
}

/// Solves `groups` (ascending, distinct) of a `learn-options` request's goal MDPs and
/// returns their rows packed: S/2 bytes per goal, goals in order. Reads only the world
/// and the options (a helper of the split needs no demonstrations).
pub fn solve_goal_groups(request: &str, groups: &[u32]) -> Result<Vec<u8>> {
    options::solve_groups_of(parse_object(request)?, groups)
}

/// Imports rows from [`solve_goal_groups`] (the same request and groups) into `kept`'s
/// bank.
pub fn import_goal_groups(
    kept: &mut KeptBank,
    request: &str,
    groups: &[u32],
    rows: &[u8],
) -> Result<()> {
    options::import_groups_of(parse_object(request)?, kept, groups, rows)
}

impl LearnRequest {
    /// Parses a `learn-options` request once (size-checked, every key read, the
    /// demonstrations generated if none are given).
    pub fn parse(request: &str) -> Result<LearnRequest> {
        LearnRequest::take(parse_object(request)?)
    }
}

/// A request as a JSON object, size-checked.
pub(crate) fn parse_object(request: &str) -> Result<Map<String, Value>> {
    if request.len() > MAX_REQUEST_BYTES {
        return Err(Error::InvalidRequest(format!(
            "request is {} bytes; the limit is {MAX_REQUEST_BYTES}",
            request.len()
        )));
    }
    let value = crate::json::parse(request).map_err(|e| {
        Error::InvalidRequest(match e {
            crate::json::ParseError::Syntax(m) => format!("malformed JSON request: {m}"),
            crate::json::ParseError::DuplicateKey(m) => m,
        })
    })?;
    let Value::Object(map) = value else {
        return Err(Error::InvalidRequest(
            "the request must be a JSON object, like {\"preset\": \"four-rooms-pond\"}".into(),
        ));
    };
    Ok(map)
}

/// A report of episodes finished (see [`run_reporting`]).
pub type Report = Box<dyn Fn(u64)>;

thread_local! {
    /// The report [`run_reporting`] installed for the call running on this thread.
    static REPORT: std::cell::RefCell<Option<Report>> = const { std::cell::RefCell::new(None) };
}

/// Runs `stage` as [`run`] does; while it runs, `report(episodes)` is called with the
/// episodes its experiments have finished so far in this call, each time [`PROGRESS`]
/// advances on this thread: as each set's repetition ends, and within one after every
/// [`crate::experiment::REPORT_STEPS`] primitive steps. (Natively only the
/// single-threaded runs advance it on the calling thread.) wasm uses it to tell the
/// page, since nothing else runs there during the call.
/// `kept` is the caller's policy bank, as for [`run_kept`].
pub fn run_reporting(
    kept: &mut KeptBank,
    stage: &str,
    request: &str,
    report: Report,
) -> Result<String> {
    let start = PROGRESS.get().0;
    let report: Report = Box::new(move |done| report(done.saturating_sub(start)));
    REPORT.with(|r| *r.borrow_mut() = Some(report));
    let out = run_kept(kept, stage, request);
    REPORT.with(|r| *r.borrow_mut() = None);
    out
}

/// The control of the long stages' runs: they advance [`PROGRESS`] and notify this
/// thread's report.
fn progress_control() -> crate::experiment::Control<'static> {
    crate::experiment::Control {
        progress: Some(&PROGRESS.done),
        on_progress: Some(&notify),
        ..Default::default()
    }
}

/// Passes [`PROGRESS`]'s count to this thread's report, if one is installed.
fn notify() {
    REPORT.with(|r| {
        if let Some(f) = &*r.borrow() {
            f(PROGRESS.get().0)
        }
    });
}

/// Runs `stage` on a JSON request and returns the JSON result. Nothing outlives the
/// call: the stages that learn options start with an empty policy bank.
pub fn run(stage: &str, request: &str) -> Result<String> {
    run_kept(&mut KeptBank::new(), stage, request)
}

/// Runs `stage` as [`run`] does, with the caller's policy bank: `learn-options`,
/// `segment`, `train` and the experiments reuse what it holds when it fits (the same
/// transitions, c and goal plan) and keep what they solve in it. The result is the
/// same bytes as [`run`]'s; only the work differs.
pub fn run_kept(kept: &mut KeptBank, stage: &str, request: &str) -> Result<String> {
    run_with_summary(kept, stage, request).map(|(json, _)| json)
}

/// Runs `stage` as [`run_kept`] does; `experiment` and `paper` also give their summary
/// as a table for a person at a terminal ([`SummaryTable::text`]), made from the typed
/// results rather than read back from the JSON.
pub fn run_with_summary(
    kept: &mut KeptBank,
    stage: &str,
    request: &str,
) -> Result<(String, Option<SummaryTable>)> {
    run_with_files(kept, stage, request, &mut NoFiles)
}

/// Runs `stage` as [`run_with_summary`] does, the files that `experiment` and `paper`
/// write to `out_dir` going to `files` (see [`Files`]; the other runs refuse `out_dir`).
pub fn run_with_files(
    kept: &mut KeptBank,
    stage: &str,
    request: &str,
    files: &mut dyn Files,
) -> Result<(String, Option<SummaryTable>)> {
    let map = parse_object(request)?;
    let (out, summary) = match self::stage(stage)?.run {
        Run::Plain(run) => (run(map, kept)?, None),
        Run::Summary(run) => run(map, kept, files).map(|(v, t)| (v, Some(t)))?,
    };
    Ok((to_text(&out)?, summary))
}

/// A result as the stages write it.
fn to_text(v: &Value) -> Result<String> {
    serde_json::to_string(v)
        .map_err(|e| Error::InvalidRequest(format!("result could not be written: {e}")))
}

/// The seed of a request that gives none.
pub const DEFAULT_SEED: u64 = 0;

/// Removes `key` from the request. Every key a stage reads is removed through here
/// (in unit tests it is recorded, to check the schema against what the stages read).
pub(crate) fn remove(req: &mut Map<String, Value>, key: &str) -> Option<Value> {
    #[cfg(test)]
    READ_KEYS.with(|r| r.borrow_mut().push(key.to_string()));
    req.remove(key)
}

#[cfg(test)]
thread_local! {
    /// The keys [`remove`] was asked for on this thread, in order.
    pub(crate) static READ_KEYS: std::cell::RefCell<Vec<String>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Removes `key` (the `seed`) from the request: an integer in 0..=2^53−1 (default 0);
/// `-0` is 0.
pub(crate) fn take_seed(req: &mut Map<String, Value>, key: &str) -> Result<u64> {
    match remove(req, key) {
        None | Some(Value::Null) => Ok(DEFAULT_SEED),
        Some(Value::Number(n)) => match n.as_u64() {
            Some(s) => world::SEED.check("seed", s),
            // JSON's `-0` (serde_json reads it as the float −0.0, like `-0.0`).
            None if n.as_f64().is_some_and(|x| x == 0.0 && x.is_sign_negative()) => Ok(0),
            None => Err(Error::param("seed", n, world::SEED.allowed_text())),
        },
        Some(v) => Err(Error::param("seed", v, world::SEED.allowed_text())),
    }
}

/// Removes `key` and parses it as `T` (absent or null gives `T::default()`).
pub(crate) fn take<T: FromJson + Default>(req: &mut Map<String, Value>, key: &str) -> Result<T> {
    match remove(req, key) {
        None | Some(Value::Null) => Ok(T::default()),
        Some(v) => parse_at(v, key),
    }
}

/// Parses the value of request key `key` as `T` ([`FromJson`]). A refusal names the
/// place inside the value (`agent.cap: invalid type: …`, `demonstrations[2].states[5]:
/// …`), not just the key, and says what serde would, in the words of [`plain`].
pub(crate) fn parse_at<T: FromJson>(v: Value, key: &str) -> Result<T> {
    T::from_json(v).map_err(|f| refusal(key, f))
}

/// A [`Fault`] of the value of request key `key` as the request's error.
#[cold]
#[inline(never)]
fn refusal(key: &str, f: Fault) -> Error {
    Error::InvalidRequest(format!("{key}{}: {}", f.place(), plain(f.message())))
}

/// [`parse_at`] by serde, the plain reference the tests compare it with
/// (`crate::de::tests`): `T`'s derived `Deserialize`, its error placed after the fact
/// by [`culprit`]. serde's errors on a `Value` carry no position, so the place is found
/// on the error path only: level by level, the part without which the rest passes.
/// Where no single part can be blamed (two wrong fields, a wrong length) the message
/// is reported where the search stopped.
#[cfg(test)]
pub(crate) fn parse_at_serde<T: DeserializeOwned>(v: Value, key: &str) -> Result<T> {
    let fails = |doc: &Value| T::deserialize(doc).err().map(|e| e.to_string());
    match T::deserialize(&v) {
        Ok(t) => Ok(t),
        Err(e) => {
            let (place, msg) =
                culprit(&v, &|x| x, &fails).unwrap_or((String::new(), e.to_string()));
            Err(Error::InvalidRequest(format!(
                "{key}{place}: {}",
                plain(&msg)
            )))
        }
    }
}

/// The place (`.field`, `[index]`, chained) and message of the innermost part of `v`
/// that is wrong, `v` being embedded in a document by `wrap`; `None` when no single part
/// can be blamed. A field is blamed when the object without it passes (or only misses
/// that field); an element of a list when it fails on its own, found by halving (a
/// part of a list fails exactly when it holds a failing element), so a long list costs
/// a few dozen trials. Documents stay small: a list keeps only the part being tried, an
/// object its own fields. Objects of more than [`CULPRIT_FIELDS`] fields are not
/// searched (each field's trial copies the object).
#[cfg(test)]
fn culprit(
    v: &Value,
    wrap: &dyn Fn(Value) -> Value,
    fails: &dyn Fn(&Value) -> Option<String>,
) -> Option<(String, String)> {
    match v {
        Value::Object(m) if m.len() <= CULPRIT_FIELDS => m.iter().find_map(|(k, x)| {
            let mut without = m.clone();
            without.remove(k);
            let rest = fails(&wrap(Value::Object(without)));
            if rest.is_some_and(|r| r != format!("missing field `{k}`")) {
                return None;
            }
            let inner = |y: Value| {
                let mut with = m.clone();
                with.insert(k.clone(), y);
                wrap(Value::Object(with))
            };
            // (A field missing elsewhere is not this field's fault.)
            let msg = fails(&inner(x.clone())).filter(|m| !m.starts_with("missing field"))?;
            // An unknown field is named by serde's message: the place is its object.
            if msg.starts_with("unknown field") {
                return Some((String::new(), msg));
            }
            let place = format!(".{k}");
            Some(match culprit(x, &inner, fails) {
                Some((p, m)) => (place + &p, m),
                None => (place, msg),
            })
        }),
        // Only where an array may be shorter (a list, not a pair).
        Value::Array(a) if fails(&wrap(Value::Array(Vec::new()))).is_none() => {
            let part = |r: std::ops::Range<usize>| fails(&wrap(Value::Array(a[r].to_vec())));
            part(0..a.len())?;
            // The first failing element: [lo, hi) always holds one.
            let (mut lo, mut hi) = (0, a.len());
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if part(lo..mid).is_some() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let inner = |y: Value| wrap(Value::Array(vec![y]));
            let msg = fails(&inner(a[lo].clone()))?;
            let place = format!("[{lo}]");
            Some(match culprit(&a[lo], &inner, fails) {
                Some((p, m)) => (place + &p, m),
                None => (place, msg),
            })
        }
        _ => None,
    }
}

/// The most fields of one object [`culprit`] searches.
#[cfg(test)]
const CULPRIT_FIELDS: usize = 64;

/// serde's "expected u32" and the like in the words of the request's readers.
fn plain(msg: &str) -> String {
    const WORDS: [(&str, &str); 7] = [
        ("expected u32", "expected an integer from 0 to 4294967295"),
        ("expected u64", "expected an integer ≥ 0"),
        ("expected usize", "expected an integer ≥ 0"),
        ("expected i64", "expected an integer"),
        ("expected f64", "expected a number"),
        ("expected a tuple of size 2", "expected a pair like [3, 6]"),
        (
            "expected string or map",
            "expected one of its names, as a string",
        ),
    ];
    WORDS.iter().find(|(k, _)| msg.ends_with(k)).map_or_else(
        || msg.to_string(),
        |(k, v)| format!("{}{v}", &msg[..msg.len() - k.len()]),
    )
}

/// Removes `key` and parses it as `T` if present.
pub(crate) fn take_opt<T: FromJson>(req: &mut Map<String, Value>, key: &str) -> Result<Option<T>> {
    match remove(req, key) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => parse_at(v, key).map(Some),
    }
}

/// Fails on any key left in the request: every stage names all the keys it reads.
pub(crate) fn finish(req: Map<String, Value>, stage: &str) -> Result<()> {
    if let Some(key) = req.keys().next() {
        return Err(Error::InvalidRequest(format!(
            "unknown key {key:?} in the {stage} request"
        )));
    }
    Ok(())
}

/// Serialises a result struct.
/// A state's cell, `[row, col]`: how results name states (docs/api.md).
fn cell(mdp: &crate::mdp::Mdp, s: crate::mdp::StateId) -> [usize; 2] {
    let c = mdp.coord(s);
    [c.row, c.col]
}

/// The cells of `states`, in order.
fn cells(mdp: &crate::mdp::Mdp, states: &[crate::mdp::StateId]) -> Vec<[usize; 2]> {
    states.iter().map(|&s| cell(mdp, s)).collect()
}

pub(crate) fn to_value<T: Serialize>(v: &T) -> Result<Value> {
    serde_json::to_value(v)
        .map_err(|e| Error::InvalidRequest(format!("result could not be written: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;
    use std::cell::Cell;

    /// The culprit search as `parse_at` runs it, counting its trials.
    fn search<T: DeserializeOwned>(v: &Value) -> (Option<(String, String)>, usize) {
        let trials = Cell::new(0);
        let fails = |doc: &Value| {
            trials.set(trials.get() + 1);
            T::deserialize(doc).err().map(|e| e.to_string())
        };
        (culprit(v, &|x| x, &fails), trials.get())
    }

    #[test]
    fn a_bad_element_of_a_long_list_is_found_in_logarithmically_many_trials() {
        #[derive(serde::Deserialize)]
        #[allow(dead_code)]
        struct Doc {
            a: Vec<u64>,
            b: Vec<Vec<u64>>,
        }
        let n = 100_000;
        for bad in [0, 1, n / 3, n - 1] {
            let mut a: Vec<Value> = (0..n).map(|i| json!(i)).collect();
            a[bad] = json!("x");
            let v = json!({"a": a, "b": [[1], [2, 3]]});
            let (found, trials) = search::<Doc>(&v);
            let (place, msg) = found.unwrap();
            assert_eq!(place, format!(".a[{bad}]"));
            assert!(msg.contains("invalid type: string \"x\""), "{msg}");
            // Halving: about log2(n) = 17 trials for the list, a few for the fields.
            assert!(trials <= 2 * 17 + 10, "{trials} trials");
        }
        // Nested lists: the inner place too.
        let v = json!({"a": [1, 2], "b": [[1], [2, 3, -4], [5]]});
        assert_eq!(search::<Doc>(&v).0.unwrap().0, ".b[1][2]");
    }

    /// Issue 19, item 9: serde_json's map kept the last of two equal keys silently.
    #[test]
    fn a_key_given_twice_is_refused_with_its_place() {
        for (req, want) in [
            (
                r#"{"preset": "four-rooms-wall", "seed": 1, "seed": 2}"#,
                r#"key "seed" is given twice in the request"#,
            ),
            (
                r#"{"preset": "four-rooms-wall", "plan": {"tolerance": 1e-9, "tolerance": 1e-3}}"#,
                r#"key "tolerance" is given twice in plan"#,
            ),
            (
                r#"{"preset": "four-rooms-wall", "demonstrations": [{"states": [1]}, {"a": 1, "b": {"c": 1, "c": 1}}]}"#,
                r#"key "c" is given twice in demonstrations[1].b"#,
            ),
        ] {
            let e = run("plan", req).unwrap_err().message();
            assert!(e.starts_with(want), "{req}: {e}");
        }
        // Everything else parses as serde_json parses it: numbers exactly, malformed
        // text with serde_json's message.
        let v = crate::json::parse(
            r#"{"a": [0.9999999999999999, -0, 18446744073709551615, -3, "x", null, true, {}]}"#,
        )
        .unwrap();
        let direct: Value = serde_json::from_str(
            r#"{"a": [0.9999999999999999, -0, 18446744073709551615, -3, "x", null, true, {}]}"#,
        )
        .unwrap();
        assert_eq!(v, direct);
        assert_eq!(v.to_string(), direct.to_string());
        let e = run("plan", r#"{"a": 1"#).unwrap_err().message();
        assert!(e.starts_with("malformed JSON request: EOF"), "{e}");
        let e = run("plan", r#"{"a": 1} x"#).unwrap_err().message();
        assert!(
            e.starts_with("malformed JSON request: trailing characters"),
            "{e}"
        );
        let deep = format!("{}{}", "[".repeat(200), "]".repeat(200));
        let e = run("plan", &deep).unwrap_err().message();
        assert!(e.contains("recursion limit"), "{e}");
    }

    #[test]
    fn an_object_of_very_many_fields_is_not_searched() {
        let m: Map<String, Value> = (0..CULPRIT_FIELDS + 1)
            .map(|i| (format!("k{i}"), json!(i)))
            .collect();
        let (found, trials) =
            search::<std::collections::BTreeMap<String, String>>(&Value::Object(m));
        assert!(found.is_none() && trials == 0, "{trials}");
    }
}
