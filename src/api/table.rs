//! The summary of experiments, written once from their typed results: one [`Line`] per
//! option set, shown as the plain-text table of a terminal ([`SummaryTable::text`]; the
//! command line prints it to stderr after `experiment` and `paper`, stdout keeping the
//! JSON) and as the markdown rows of `paper`'s and the sweeps' `summary.md`
//! ([`Line::markdown_cells`]). A saved result is read back into the same types
//! ([`summary_table`]).
//!
//! The `summary` stage gives the same lines for a result the caller holds: the page
//! draws its table from them (`showResults` in www/playground.js).

use serde::Serialize;
use serde_json::{json, Map, Value};

use super::request::{raw, request, with, Request};
use crate::error::{Error, Result};
use crate::numtext::Fixed;
use crate::options::KeptBank;
use crate::schema::{Key, Shape};

const RESULTS: Key = Key::required(
    "results",
    Shape::Any,
    "What experiment or experiment-merge gave (its repetitions, destination and each set's name and summary are read).",
);

use crate::experiment::{runs_at, top_subgoals, Interval, Results, Summary};

/// One metric of a set as tables show it: mean, interval and the marks of its paired
/// tests.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cell {
    pub mean: f64,
    pub lower: f64,
    pub upper: f64,
    /// `↓` the set with the lowest mean, `*` differs significantly from A, `†` from
    /// the best (Holm-corrected paired tests).
    pub marks: String,
}

impl Cell {
    fn of(i: &Interval) -> Cell {
        let mut marks = String::new();
        if i.best {
            marks.push('↓');
        }
        if i.vs_a == Some(true) {
            marks.push('*');
        }
        if i.vs_best == Some(true) {
            marks.push('†');
        }
        Cell {
            mean: i.mean,
            lower: i.lower,
            upper: i.upper,
            marks,
        }
    }

    /// `22.3 [21.8, 22.9] *`.
    fn text(&self) -> String {
        let m = if self.marks.is_empty() {
            String::new()
        } else {
            format!(" {}", self.marks)
        };
        let f = |x| Fixed(x, 1);
        format!("{} [{}, {}]{m}", f(self.mean), f(self.lower), f(self.upper))
    }
}

/// A set's metrics with intervals (results of versions before intervals have none).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LineIntervals {
    pub first: Cell,
    pub last: Cell,
    pub all: Cell,
    /// Episodes to near-optimal.
    pub reach: Cell,
    /// The runs that got near-optimal.
    pub reached: u64,
}

impl LineIntervals {
    fn of(s: &crate::experiment::SetIntervals) -> LineIntervals {
        LineIntervals {
            first: Cell::of(&s.first),
            last: Cell::of(&s.last),
            all: Cell::of(&s.all),
            reach: Cell::of(&s.reach),
            reached: s.reached,
        }
    }

    /// The reach cell, with the runs that got there when some did not.
    fn reach_text(&self, repetitions: u64) -> String {
        let mut t = self.reach.text();
        if self.reached < repetitions {
            t.push_str(&format!(" ({}/{repetitions})", self.reached));
        }
        t
    }
}

/// `x` × 100 without trailing zeros: 0.95 → "95", 0.995 → "99.5".
fn percent(x: f64) -> String {
    let t = Fixed(100.0 * x, 2).to_string();
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The footnote under a table with intervals, at `level`, the near-optimal target
/// `within` (a fraction).
pub fn intervals_note(level: f64, within: f64) -> String {
    format!(
        "[lower, upper]: {l} % percentile-bootstrap interval over the runs. Paired sign-flip tests over the runs, Holm-corrected per column: * differs from A, † differs from the column's best (↓, the fewest), at p < {a}. reach: episodes until a run's trailing mean is within {w} % of the optimal expected steps (episodes + 1 for a run that never is; (k/n): the runs that got there).",
        l = percent(level),
        a = Fixed(1.0 - level, 4)
            .to_string()
            .trim_end_matches('0')
            .trim_end_matches('.'),
        w = percent(within),
    )
}

/// One option set's summary, as every table shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Line {
    pub set: String,
    pub first: f64,
    pub last: f64,
    pub all: f64,
    pub capped_fraction: f64,
    pub mean_subgoals: f64,
    /// `[row, col, repetitions]`, most frequent first (see [`Summary::subgoal_runs`]).
    pub subgoal_runs: Vec<[u64; 3]>,
    /// The repetitions whose set holds the destination, when the destination is known.
    pub destination_runs: Option<u64>,
    /// The metrics with their intervals and test marks.
    pub intervals: Option<LineIntervals>,
}

impl Line {
    /// The line of set `name` with `summary`; `destination` is the experiment's.
    pub fn of(name: &str, summary: &Summary, destination: Option<[u64; 2]>) -> Line {
        Line {
            set: name.to_string(),
            first: summary.first,
            last: summary.last,
            all: summary.all,
            capped_fraction: summary.capped_fraction,
            mean_subgoals: summary.mean_subgoals,
            subgoal_runs: summary.subgoal_runs.clone(),
            destination_runs: destination.map(|d| runs_at(&summary.subgoal_runs, d)),
            intervals: Some(LineIntervals::of(&summary.intervals)),
        }
    }

    /// The cells of the first, last and all columns (with their intervals if known).
    fn mean_cells(&self) -> [String; 3] {
        match &self.intervals {
            Some(i) => [i.first.text(), i.last.text(), i.all.text()],
            None => [self.first, self.last, self.all].map(|x| Fixed(x, 1).to_string()),
        }
    }

    /// The markdown cells from `first` on, of `runs` repetitions: `first | last | all |
    /// reach | capped | mean subgoals | destination runs/runs | the five most frequent
    /// subgoals` (no leading or trailing `|`), the means with their intervals and marks.
    pub fn markdown_cells(&self, runs: u64) -> String {
        let [first, last, all] = self.mean_cells();
        let reach = self
            .intervals
            .as_ref()
            .map_or(String::new(), |i| i.reach_text(runs));
        format!(
            "{first} | {last} | {all} | {reach} | {} | {} | {}/{runs} | {}",
            Fixed(self.capped_fraction, 4),
            Fixed(self.mean_subgoals, 2),
            self.destination_runs.unwrap_or(0),
            top_subgoals(&self.subgoal_runs, 5)
        )
    }

    /// The cells of the terminal table after the set's name.
    fn text_cells(&self, repetitions: u64, with_reach: bool) -> Vec<String> {
        let mut row: Vec<String> = self.mean_cells().into();
        if with_reach {
            row.push(
                self.intervals
                    .as_ref()
                    .map_or(String::new(), |i| i.reach_text(repetitions)),
            );
        }
        row.push(format!("{} %", Fixed(100.0 * self.capped_fraction, 1)));
        row.push(Fixed(self.mean_subgoals, 2).to_string());
        if let Some(n) = self.destination_runs {
            row.push(format!("{n}/{repetitions}"));
        }
        row.push(top_subgoals(&self.subgoal_runs, 4));
        row
    }
}

/// The summary of one experiment (`experiment`) or several (`paper`, each row naming
/// its experiment).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SummaryTable {
    /// Whether rows name their experiment (the `paper` stage's table).
    by_experiment: bool,
    /// Whether the destination's runs are shown.
    with_destination: bool,
    /// The episodes `first` and `last` average (from the first set).
    window: Option<u32>,
    /// The intervals' level and near-optimal target (from the first result with them).
    intervals: Option<(f64, f64)>,
    rows: Vec<Row>,
}

/// One line of a [`SummaryTable`].
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Row {
    pub(super) experiment: Option<String>,
    pub(super) repetitions: u64,
    pub(super) line: Line,
}

impl SummaryTable {
    /// The table of one experiment's results, to the destination `destination`.
    pub(super) fn of_experiment(results: &Results, destination: [u64; 2]) -> SummaryTable {
        let mut t = SummaryTable {
            with_destination: true,
            ..Default::default()
        };
        t.push(None, results, Some(destination));
        t
    }

    /// An empty table of experiments by name (the `paper` stage's).
    #[cfg(not(target_arch = "wasm32"))]
    pub(super) fn by_experiment() -> SummaryTable {
        SummaryTable {
            by_experiment: true,
            with_destination: true,
            ..Default::default()
        }
    }

    /// Adds the lines of one experiment's results (named `experiment` in a table by
    /// experiment); returns them.
    pub(super) fn push(
        &mut self,
        experiment: Option<&str>,
        results: &Results,
        destination: Option<[u64; 2]>,
    ) -> &[Row] {
        let start = self.rows.len();
        self.intervals
            .get_or_insert((results.intervals.level, results.intervals.reach_within));
        for set in &results.sets {
            self.window.get_or_insert(set.summary.summary_episodes);
            self.rows.push(Row {
                experiment: experiment.map(str::to_string),
                // (Under held-out, every (repetition, test destination) run.)
                repetitions: results.runs.unwrap_or(results.repetitions as u64),
                line: Line::of(&set.name, &set.summary, destination),
            });
        }
        &self.rows[start..]
    }

    /// The table as aligned plain text: a header line, then one line per set.
    pub fn text(&self) -> String {
        let n = self.window.unwrap_or(20);
        let (first, last) = (format!("first {n}"), format!("last {n}"));
        let mut head: Vec<&str> = Vec::new();
        if self.by_experiment {
            head.push("experiment");
        }
        let reach = self
            .intervals
            .map(|(_, w)| format!("reach {} %", percent(w)));
        head.extend(["set", &first, &last, "all"]);
        head.extend(reach.as_deref());
        head.extend(["capped", "subgoals"]);
        if self.with_destination {
            head.push("dest.");
        }
        head.push("most frequent subgoals (runs)");
        let body: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| {
                let mut row: Vec<String> = r.experiment.iter().cloned().collect();
                row.push(r.line.set.clone());
                row.extend(r.line.text_cells(r.repetitions, self.intervals.is_some()));
                row
            })
            .collect();
        let cols = head.len();
        let width: Vec<usize> = (0..cols)
            .map(|c| {
                body.iter()
                    .map(|r| r.get(c).map_or(0, |x| x.chars().count()))
                    .chain([head[c].chars().count()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        // Names and the subgoal list read from the left, numbers line up on the right.
        let left = |c: usize| head[c] == "set" || head[c] == "experiment";
        let line = |cells: &[String]| {
            let parts: Vec<String> = cells
                .iter()
                .enumerate()
                .map(|(c, x)| {
                    if c + 1 == cols {
                        x.clone()
                    } else if left(c) {
                        format!("{x:<w$}", w = width[c])
                    } else {
                        format!("{x:>w$}", w = width[c])
                    }
                })
                .collect();
            parts.join("  ").trim_end().to_string()
        };
        let mut out = line(&head.iter().map(|h| h.to_string()).collect::<Vec<_>>());
        out.push('\n');
        for r in &body {
            out.push_str(&line(r));
            out.push('\n');
        }
        if let Some((level, within)) = self.intervals {
            out.push_str(&intervals_note(level, within));
            out.push('\n');
        }
        out
    }
}

/// A saved result, read back as far as the summary needs it (other keys are ignored).
struct Saved {
    id: Option<String>,
    /// The intervals' level and near-optimal target, when the result has intervals.
    method: Option<(f64, f64)>,
    repetitions: u64,
    destination: Option<[u64; 2]>,
    sets: Vec<SavedSet>,
}

struct SavedSet {
    name: String,
    summary: SavedSummary,
}

struct SavedSummary {
    first: f64,
    last: f64,
    all: f64,
    capped_fraction: f64,
    mean_subgoals: f64,
    subgoal_runs: Vec<[u64; 3]>,
    summary_episodes: Option<u32>,
    intervals: Option<LineIntervals>,
}

/// A saved [`crate::experiment::SetIntervals`] (`None` if absent or malformed).
fn read_intervals(v: Option<&Value>) -> Option<LineIntervals> {
    let v = v?;
    let cell = |k: &str| -> Option<Cell> {
        let c = v.get(k)?;
        let f = |k: &str| c.get(k)?.as_f64();
        let flag = |k: &str| c.get(k).and_then(Value::as_bool);
        Some(Cell::of(&Interval {
            mean: f("mean")?,
            lower: f("lower")?,
            upper: f("upper")?,
            best: flag("best")?,
            vs_a: flag("vs_a"),
            vs_best: flag("vs_best"),
        }))
    };
    Some(LineIntervals {
        first: cell("first")?,
        last: cell("last")?,
        all: cell("all")?,
        reach: cell("reach")?,
        reached: v.get("reached")?.as_u64()?,
    })
}

/// Reads what [`Saved`] holds from a result document (by hand rather than by a serde
/// derive, whose code is several times this reader's in the page's module); `None`
/// when the document lacks a key or holds another type.
fn read_saved(v: &Value) -> Option<Saved> {
    fn opt(x: Option<&Value>) -> Option<&Value> {
        x.filter(|x| !x.is_null())
    }
    let uints = |x: &Value, n: usize| -> Option<Vec<u64>> {
        let a = x.as_array().filter(|a| a.len() == n)?;
        a.iter().map(Value::as_u64).collect()
    };
    let id = match opt(v.get("id")) {
        None => None,
        Some(x) => Some(x.as_str()?.to_string()),
    };
    let destination = match opt(v.get("destination")) {
        None => None,
        Some(x) => uints(x, 2).map(|d| [d[0], d[1]]),
    };
    let mut sets = Vec::new();
    for s in v.get("sets")?.as_array()? {
        let m = s.get("summary")?;
        let f = |k: &str| m.get(k)?.as_f64();
        let subgoal_runs = m
            .get("subgoal_runs")?
            .as_array()?
            .iter()
            .map(|r| uints(r, 3).map(|r| [r[0], r[1], r[2]]))
            .collect::<Option<_>>()?;
        let summary_episodes = match opt(m.get("summary_episodes")) {
            None => None,
            Some(x) => Some(u32::try_from(x.as_u64()?).ok()?),
        };
        let intervals = read_intervals(m.get("intervals"));
        sets.push(SavedSet {
            name: s.get("name")?.as_str()?.to_string(),
            summary: SavedSummary {
                first: f("first")?,
                last: f("last")?,
                all: f("all")?,
                capped_fraction: f("capped_fraction")?,
                mean_subgoals: f("mean_subgoals")?,
                subgoal_runs,
                summary_episodes,
                intervals,
            },
        });
    }
    let method = v
        .get("intervals")
        .and_then(|m| Some((m.get("level")?.as_f64()?, m.get("reach_within")?.as_f64()?)));
    Some(Saved {
        id,
        method,
        // (Under held-out, `runs`: every (repetition, test destination) run.)
        repetitions: match v.get("runs").and_then(Value::as_u64) {
            Some(n) => n,
            None => v.get("repetitions")?.as_u64()?,
        },
        destination,
        sets,
    })
}

impl SummaryTable {
    fn push_saved(&mut self, saved: Saved) {
        let with =
            saved.method.is_some() && saved.sets.iter().all(|s| s.summary.intervals.is_some());
        if let (Some(m), true) = (saved.method, with) {
            self.intervals.get_or_insert(m);
        }
        for set in saved.sets {
            let m = set.summary;
            if let Some(n) = m.summary_episodes {
                self.window.get_or_insert(n);
            }
            self.rows.push(Row {
                experiment: saved.id.clone().filter(|_| self.by_experiment),
                repetitions: saved.repetitions,
                line: Line {
                    set: set.name,
                    first: m.first,
                    last: m.last,
                    all: m.all,
                    capped_fraction: m.capped_fraction,
                    mean_subgoals: m.mean_subgoals,
                    destination_runs: saved.destination.map(|d| runs_at(&m.subgoal_runs, d)),
                    subgoal_runs: m.subgoal_runs,
                    intervals: m.intervals.filter(|_| with),
                },
            });
        }
    }
}

request! {
    /// A `summary` request.
    pub(super) struct SummaryRequest {
        results: Value = with(&RESULTS, raw),
    }
}

/// The `summary` stage: `results` (what `experiment` or `experiment-merge` gave; only
/// its `repetitions`, `destination` and each set's `name` and `summary` are read) →
/// `{summary_episodes, repetitions, lines: [Line…]}` (the lines of the terminal's
/// table, [`SummaryTable::text`]).
pub(super) fn summary_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let results = SummaryRequest::read(req, "summary")?.results;
    if results.is_null() {
        return Err(Error::InvalidRequest(
            "a summary request needs \"results\": what experiment or experiment-merge gave".into(),
        ));
    }
    let saved = read_saved(&results).ok_or_else(|| {
        Error::InvalidRequest(
            "results: not what experiment or experiment-merge gives (it needs repetitions, and for each set its name and summary: first, last, all, capped_fraction, mean_subgoals, subgoal_runs)".into(),
        )
    })?;
    let mut t = SummaryTable {
        with_destination: saved.destination.is_some(),
        ..SummaryTable::default()
    };
    let repetitions = saved.repetitions;
    t.push_saved(saved);
    let lines: Vec<&Line> = t.rows.iter().map(|r| &r.line).collect();
    Ok(json!({
        "summary_episodes": t.window,
        "repetitions": repetitions,
        "lines": super::to_value(&lines)?,
    }))
}

/// The table of a saved result `json` of `stage` (`experiment` or `paper`), read back
/// into the typed lines; `None` for another stage or a document without the summaries.
pub fn summary_table(stage: &str, json: &str) -> Option<String> {
    let mut t = SummaryTable::default();
    match stage {
        "experiment" => {
            let saved = read_saved(&crate::json::parse(json).ok()?)?;
            t.with_destination = saved.destination.is_some();
            t.push_saved(saved);
        }
        "paper" => {
            let doc = crate::json::parse(json).ok()?;
            t.by_experiment = true;
            t.with_destination = true;
            for e in doc.get("experiments")?.as_array()? {
                let e = read_saved(e)?;
                e.id.as_ref()?;
                t.push_saved(e);
            }
        }
        _ => return None,
    }
    Some(t.text())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::KeptBank;

    #[test]
    fn the_summary_stage_gives_the_typed_lines_of_a_result() {
        // A hand-written result: the destination (1, 1) was a subgoal of A+L in 18 of
        // its 20 runs, A has no subgoals.
        let results = r#"{"repetitions": 20, "destination": [1, 1], "episodes": 99, "curves": [],
            "sets": [
              {"name": "A", "summary": {"summary_episodes": 20, "first": 676.77, "last": 147.83,
               "all": 462.19, "capped_fraction": 0.0038, "mean_subgoals": 0.0, "subgoal_runs": []}},
              {"name": "A+L", "summary": {"summary_episodes": 20, "first": 32.5, "last": 20.94,
               "all": 23.06, "capped_fraction": 0.0, "mean_subgoals": 2.75,
               "subgoal_runs": [[6, 2, 12], [1, 1, 18], [1, 4, 9]]}}]}"#;
        let out: Value = serde_json::from_str(
            &crate::api::run("summary", &format!(r#"{{"results": {results}}}"#)).unwrap(),
        )
        .unwrap();
        assert_eq!(out["summary_episodes"], 20);
        assert_eq!(out["repetitions"], 20);
        let lines = out["lines"].as_array().unwrap();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0]["set"], "A");
        assert_eq!(lines[0]["destination_runs"], 0);
        assert_eq!(lines[1]["destination_runs"], 18);
        assert_eq!(lines[1]["mean_subgoals"], 2.75);
        assert_eq!(lines[1]["subgoal_runs"][1], serde_json::json!([1, 1, 18]));
        // The command line's table of the same result has the same numbers.
        let text = summary_table("experiment", results).unwrap();
        assert!(text.contains("A+L") && text.contains("18/20"), "{text}");
        // Without a destination the runs are unknown, not 0.
        let none = crate::api::run(
            "summary",
            r#"{"results": {"repetitions": 1, "sets": [{"name": "L", "summary": {"first": 1,
                "last": 1, "all": 1, "capped_fraction": 0, "mean_subgoals": 1,
                "subgoal_runs": [[1, 1, 1]]}}]}}"#,
        )
        .unwrap();
        assert!(none.contains(r#""destination_runs":null"#), "{none}");
        let err = |req: &str| crate::api::run("summary", req).unwrap_err().to_string();
        assert!(err("{}").contains("needs \"results\""));
        assert!(err(r#"{"results": {"sets": []}}"#).contains("results: not what experiment"));
        let wrong = r#"{"results": {"repetitions": 1, "sets": [{"name": "A", "summary": {"first": "x"}}]}}"#;
        assert!(err(wrong).contains("it needs repetitions"));
        assert!(err(r#"{"results": {"repetitions": 1, "sets": []}, "x": 1}"#).contains("unknown"));
    }

    #[test]
    fn a_paper_result_reads_as_an_aligned_table() {
        let json = r#"{"experiments": [{"id": "pond-0", "destination": [1, 1], "repetitions": 20,
            "sets": [
              {"name": "A", "summary": {"summary_episodes": 20, "first": 676.77, "last": 147.83, "all": 462.19,
               "capped_fraction": 0.0038, "mean_subgoals": 0.0, "subgoal_runs": []}},
              {"name": "A+L", "summary": {"first": 32.5, "last": 20.94, "all": 23.06,
               "capped_fraction": 0.0, "mean_subgoals": 2.75,
               "subgoal_runs": [[1, 1, 18], [6, 2, 12], [1, 4, 9], [3, 6, 7], [2, 1, 1]]}}]}]}"#;
        let t = summary_table("paper", json).unwrap();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 3, "{t}");
        assert_eq!(
            lines[0],
            "experiment  set  first 20  last 20    all  capped  subgoals  dest.  most frequent subgoals (runs)"
        );
        assert_eq!(
            lines[1],
            "pond-0      A       676.8    147.8  462.2   0.4 %      0.00   0/20"
        );
        assert_eq!(
            lines[2],
            "pond-0      A+L      32.5     20.9   23.1   0.0 %      2.75  18/20  (1,1) 18, (6,2) 12, (1,4) 9, (3,6) 7"
        );
    }

    #[test]
    fn an_experiment_result_without_a_destination_has_no_destination_column() {
        let json = r#"{"episodes": 5, "repetitions": 2, "sets": [{"name": "A", "summary":
            {"summary_episodes": 5, "first": 10.0, "last": 5.0, "all": 7.25, "capped_fraction": 0.5,
             "mean_subgoals": 0.0, "subgoal_runs": []}}]}"#;
        let t = summary_table("experiment", json).unwrap();
        assert_eq!(
            t,
            "set  first 5  last 5  all  capped  subgoals  most frequent subgoals (runs)\n\
             A       10.0     5.0  7.2  50.0 %      0.00\n"
        );
    }

    /// The table made from the typed results is the one read back from their JSON.
    #[test]
    fn the_typed_table_is_the_one_read_back_from_the_result() {
        let req = r#"{"preset": "four-rooms-pond", "sets": ["A", "A+L", "A+R"], "repetitions": 2,
            "agent": {"episodes": 25}, "seed": 3}"#;
        let (json, table) =
            crate::api::run_with_summary(&mut KeptBank::new(), "experiment", req).unwrap();
        let text = table.unwrap().text();
        assert_eq!(summary_table("experiment", &json).unwrap(), text);
        // A header, three sets and the intervals' footnote.
        assert_eq!(text.lines().count(), 5, "{text}");
        assert!(
            text.contains("reach 10 %") && text.contains("] ↓"),
            "{text}"
        );
        assert!(
            text.ends_with(&format!("{}\n", intervals_note(0.95, 0.1))),
            "{text}"
        );
        let head: Vec<&str> = text.lines().next().unwrap().split_whitespace().collect();
        assert_eq!(head[..3], ["set", "first", "20"], "{text}");
    }

    #[test]
    fn other_stages_and_other_documents_give_none() {
        assert_eq!(summary_table("train", r#"{"sets": []}"#), None);
        assert_eq!(summary_table("paper", "not json"), None);
        assert_eq!(summary_table("experiment", r#"{"sets": 3}"#), None);
    }
}
