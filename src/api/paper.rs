//! The paper's stages: `paper-setups` (the six requests of §4.2, each changed by an
//! optional merge patch) and, on the command line, `paper` (all six run, with their
//! files, the summary and the claims judged on the run).

use serde_json::{json, Map, Value};

use super::experiment::{learner_from, take_experiment, OVERWRITE, THREADS_KEY};
use super::files::Files;
use super::finish;
use super::request::{key, opt, raw, request, with, Request};
use super::table::SummaryTable;
use crate::error::{Error, Result};
use crate::experiment::paper::{paper_setups, PaperSetup, Reading, Scale, PAPER_SEED, PAPER_SETS};
use crate::experiment::Runner;
use crate::options::KeptBank;
use crate::schema::{Key, Shape};

/// The scales of the paper's runs.
pub const SCALES: &[(&str, &str)] = &[
    (
        "quick",
        "20 repetitions × 300 episodes per setup, for a first look.",
    ),
    (
        "full",
        "200 repetitions × 3000 episodes per setup, as in §4.2.",
    ),
];

/// The readings of the paper's cell labels.
pub const READINGS: &[(&str, &str)] = &[
    (
        "index",
        "Labels are row-major indices over 13 columns: [47] is (3,8).",
    ),
    (
        "literal",
        "Label [47] is (3,5), left of the hallway, as the figure can also be read.",
    ),
];

const SCALE: Key = Key::new(
    "scale",
    Shape::Choice(SCALES),
    "How many repetitions and episodes the six setups of §4.2 run.",
);
const READING: Key = Key::new(
    "reading",
    Shape::Choice(READINGS),
    "How the paper's cell labels are read, which places one of the destinations.",
);
const CHANGE: Key = Key::new(
    "change",
    Shape::Any,
    "A JSON merge patch (RFC 7396) applied to each setup's request, for sensitivity runs.",
);
const PAPER_OUT_DIR: Key = Key::required(
    "out_dir",
    Shape::Text,
    "The folder to write each setup's CSV and SVG and summary.md to.",
);

/// The first scale, which a request that names none runs.
fn first_scale() -> Value {
    Value::from(SCALES[0].0)
}

/// The first reading, which a request that names none takes.
fn first_reading() -> Value {
    Value::from(READINGS[0].0)
}

request! {
    /// A `paper-setups` request.
    pub(super) struct SetupsRequest {
        scale: Option<String> = opt(&SCALE).or(first_scale),
        reading: Option<String> = opt(&READING).or(first_reading),
        change: Value = with(&CHANGE, raw),
    }
}

request! {
    /// A `paper` request (the stage runs on the command line only).
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    pub(super) struct PaperRequest {
        scale: Option<String> = opt(&SCALE).or(first_scale),
        reading: Option<String> = opt(&READING).or(first_reading),
        out_dir: Option<String> = opt(&PAPER_OUT_DIR),
        overwrite: bool = key(&OVERWRITE),
        threads: u32 = key(&THREADS_KEY),
        change: Value = with(&CHANGE, raw),
    }
}

/// The scale and the reading a request names.
fn parse_scale(scale: Option<&str>, reading: Option<&str>) -> Result<(Scale, Reading)> {
    let scale = match scale {
        None | Some("quick") => Scale::Quick,
        Some("full") => Scale::Full,
        Some(s) => {
            return Err(Error::InvalidRequest(format!(
                "scale {s:?}: use \"quick\" (20 × 300) or \"full\" (200 × 3000)"
            )))
        }
    };
    let reading = match reading {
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
fn check_change(change: Value, reading: Reading, scale: Scale) -> Result<Value> {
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
pub(crate) fn merge_patch(target: &mut Value, patch: &Value) {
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

/// The six setups of §4.2 as the `schema` stage lists them (`paper_setups`: the page's
/// preset menu reads them before the module with this stage is loaded): each setup's id,
/// figure, label and title, and its request's preset, destination and sets, with the
/// labels read as indices (the stage's default).
pub(super) fn setups_json() -> Value {
    Value::Array(
        paper_setups(Reading::Index)
            .iter()
            .map(|s| {
                let r = setup_request(s, Scale::Quick, &Value::Null);
                json!({
                    "id": s.id,
                    "figure": s.figure,
                    "label": s.label,
                    "title": setup_title(s),
                    "preset": r["preset"],
                    "destination": r["destination"],
                    "sets": r["sets"],
                })
            })
            .collect(),
    )
}

/// The `paper-setups` stage: the six requests of §4.2.
pub(super) fn paper_setups_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let r = SetupsRequest::read(req, "paper-setups")?;
    let (scale, reading) = parse_scale(r.scale.as_deref(), r.reading.as_deref())?;
    let change = check_change(r.change, reading, scale)?;
    let setups = paper_setups(reading)
        .iter()
        .map(|s| SetupJson {
            id: s.id.clone(),
            figure: s.figure,
            label: s.label,
            title: setup_title(s),
            request: setup_request(s, scale, &change),
        })
        .collect();
    super::to_value(&SetupsResult { setups })
}

/// A `paper-setups` result: the six requests of §4.2.
#[derive(serde::Serialize)]
struct SetupsResult {
    setups: Vec<SetupJson>,
}

/// One setup of §4.2 and its `experiment` request.
#[derive(serde::Serialize)]
struct SetupJson {
    /// pond-0 … wall-47.
    id: String,
    figure: u32,
    /// The paper's label of the destination ([0], [45], [47]).
    label: &'static str,
    title: String,
    /// The request, with the scale's repetitions and episodes and the change applied.
    request: Map<String, Value>,
}

/// The `paper` stage (command line): all six experiments, CSV and SVG per experiment
/// and a summary table under `out_dir`; the summaries as the JSON result, and as a
/// table for a terminal.
#[cfg(not(target_arch = "wasm32"))]
pub(super) fn paper_stage(
    req: Map<String, Value>,
    bank: &mut KeptBank,
    files: &mut dyn Files,
) -> Result<(Value, SummaryTable)> {
    use super::experiment::{destination_of, episodes_of, run_parsed};
    use super::files::{plot_files, plot_names};
    use crate::experiment::spec::max_work;
    use crate::experiment::Results;
    use crate::experiment::WorkCounter;
    use std::fmt::Write;
    let r = PaperRequest::read(req, "paper")?;
    let (scale, reading) = parse_scale(r.scale.as_deref(), r.reading.as_deref())?;
    let out_dir: String = r.out_dir.ok_or_else(|| {
        Error::InvalidRequest("a paper request needs \"out_dir\", the folder to write to".into())
    })?;
    let threads = r.threads as usize;
    let change = check_change(r.change, reading, scale)?;
    let mut names: Vec<String> = paper_setups(reading)
        .iter()
        .flat_map(|s| plot_names(&s.id))
        .collect();
    names.push("per-run.json".into());
    names.push("summary.md".into());
    let paths = files.prepare(&out_dir, &names, r.overwrite)?;
    // Each set's per-repetition metrics (what the claims' paired tests read), one line a
    // set: {"pond-0": {"A": {"first": [...], "last": [...], "all": [...]}, ...}, ...}.
    let mut per_run = String::from("{");
    let mut table = String::new();
    if !change.is_null() {
        let _ = writeln!(table, "Each setup's request changed by `{change}`.\n");
    }
    table.push_str(
        "| experiment | set | first 20 | last 20 | all | reach | capped | mean subgoals | destination a subgoal | most frequent subgoals (runs) |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    let mut out = Vec::new();
    let mut parsed = Vec::new();
    for s in paper_setups(reading) {
        let mut r = setup_request(&s, scale, &change);
        r.insert("threads".into(), json!(threads));
        parsed.push((s, take_experiment(&mut r)?));
    }
    // What the six are certain to do together, refused before any of it.
    let mut least = 0u64;
    for (_, p) in &parsed {
        least = least.saturating_add(p.exp.least_work(&p.world.mdp)?.0);
    }
    if least > max_work() {
        return Err(Error::too_large(
            "paper",
            format!("the six setups: at least {least:.2e} work units"),
            crate::experiment::spec::max_work_text(),
            "the scale, or the change's repetitions and agent.episodes",
        ));
    }
    super::PROGRESS.expect(parsed.iter().map(|(_, p)| episodes_of(p)).sum());
    let mut outcomes = Vec::new();
    let mut summary = SummaryTable::by_experiment();
    let mut note: Option<String> = None;
    // One work limit for the whole run: each setup gets what the ones before it left.
    let mut used = 0u64;
    for (k, (s, p)) in parsed.into_iter().enumerate() {
        let left = max_work().saturating_sub(used);
        let (partial, spent) = run_parsed(&p, None, bank, WorkCounter::with_limit("paper", left))?;
        used = used.saturating_add(spent);
        let results = Results::from_partial(&p.exp, &partial, p.world.mdp.coords())?;
        note.get_or_insert_with(|| {
            super::table::intervals_note(results.intervals.level, results.intervals.reach_within)
        });
        let title = setup_title(&s);
        for (name, bytes) in plot_files(&results, &s.id, &title) {
            files.put(&name, bytes);
        }
        let dest = destination_of(&p);
        outcomes.push(crate::experiment::claims::outcome(&s.id, &results, dest));
        let _ = write!(
            per_run,
            "{}\n{}: {{",
            if k > 0 { "," } else { "" },
            Value::from(s.id.as_str())
        );
        for (j, x) in results.sets.iter().enumerate() {
            let line = serde_json::json!({"first": x.per_run.first, "last": x.per_run.last, "all": x.per_run.all});
            let _ = write!(
                per_run,
                "{}\n  {}: {line}",
                if j > 0 { "," } else { "" },
                Value::from(x.name.as_str())
            );
        }
        per_run.push_str("\n}");
        for row in summary.push(Some(&s.id), &results, Some(dest)) {
            let _ = writeln!(
                table,
                "| {} | {} | {} |",
                s.id,
                row.line.set,
                row.line.markdown_cells(results.repetitions as u64)
            );
        }
        out.push(ExperimentOf {
            sets: results
                .sets
                .iter()
                .map(|x| SetOf {
                    name: x.name.clone(),
                    summary: x.summary.clone(),
                })
                .collect(),
            id: s.id,
            title,
            destination: dest,
            repetitions: results.repetitions,
            files: paths[2 * k..2 * k + 2].to_vec(),
            intervals: results.intervals.clone(),
            comparisons: results.comparisons.clone(),
        });
    }
    if let Some(m) = &note {
        let _ = writeln!(table, "\n{m}");
    }
    // The paper's claims, judged on this run by the rules of experiment::claims.
    let judged = crate::experiment::claims::judge(&outcomes);
    table.push_str("\n## The paper's claims on this run\n\n");
    table.push_str(&crate::experiment::claims::verdicts_markdown(&judged));
    per_run.push_str("\n}\n");
    files.put("per-run.json", per_run.into_bytes());
    files.put("summary.md", table.into_bytes());
    let v = super::to_value(&PaperResult {
        scale: if scale == Scale::Full {
            "full"
        } else {
            "quick"
        },
        out_dir,
        summary_file: paths[paths.len() - 1].clone(),
        change,
        experiments: out,
        claims: judged
            .into_iter()
            .map(|j| Verdict {
                number: j.number,
                verdict: j.verdict.map_or("not run", |v| v.as_str()),
                because: j.because,
            })
            .collect(),
    })?;
    Ok((v, summary))
}

/// A `paper` result: the six experiments' summaries, where their files are, and the
/// paper's claims judged on the run.
#[cfg(not(target_arch = "wasm32"))]
#[derive(serde::Serialize)]
struct PaperResult {
    scale: &'static str,
    out_dir: String,
    summary_file: String,
    change: Value,
    experiments: Vec<ExperimentOf>,
    claims: Vec<Verdict>,
}

/// One of the six experiments of a `paper` run.
#[cfg(not(target_arch = "wasm32"))]
#[derive(serde::Serialize)]
struct ExperimentOf {
    id: String,
    title: String,
    destination: [u64; 2],
    repetitions: u32,
    files: Vec<String>,
    sets: Vec<SetOf>,
    /// How the summaries' intervals and tests were computed, and every comparison.
    intervals: crate::experiment::IntervalMethod,
    comparisons: Vec<crate::experiment::Comparison>,
}

/// One set's summary in a `paper` result.
#[cfg(not(target_arch = "wasm32"))]
#[derive(serde::Serialize)]
struct SetOf {
    name: String,
    summary: crate::experiment::Summary,
}

/// A claim's verdict in a `paper` result.
#[cfg(not(target_arch = "wasm32"))]
#[derive(serde::Serialize)]
struct Verdict {
    number: u8,
    verdict: &'static str,
    because: String,
}

#[cfg(target_arch = "wasm32")]
pub(super) fn paper_stage(
    _req: Map<String, Value>,
    _bank: &mut KeptBank,
    _files: &mut dyn Files,
) -> Result<(Value, SummaryTable)> {
    Err(Error::InvalidRequest(
        "the paper stage writes files: run it from the command line; in the browser run paper-setups and then experiment-slice".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The schema's six setups (the page's preset menu) are the `paper-setups` stage's,
    /// field for field, at both scales.
    #[test]
    fn the_schema_lists_the_paper_setups_the_stage_gives() {
        let schema: Value =
            serde_json::from_str(&crate::api::run("schema", "{}").unwrap()).unwrap();
        let listed = schema["paper_setups"].as_array().unwrap();
        for scale in ["quick", "full"] {
            let req = json!({ "scale": scale }).to_string();
            let out: Value =
                serde_json::from_str(&crate::api::run("paper-setups", &req).unwrap()).unwrap();
            let setups = out["setups"].as_array().unwrap();
            assert_eq!(listed.len(), 6);
            assert_eq!(setups.len(), listed.len());
            for (l, s) in listed.iter().zip(setups) {
                for k in ["id", "figure", "label", "title"] {
                    assert_eq!(l[k], s[k], "{k} of {}", s["id"]);
                }
                for k in ["preset", "destination", "sets"] {
                    assert_eq!(l[k], s["request"][k], "{k} of {}", s["id"]);
                }
            }
        }
    }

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
