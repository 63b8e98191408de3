//! Sweeps (command line only): a grid of experiments, planned as slices of repetitions
//! that any scheduler can run (GNU parallel, a Slurm array, xargs, or this process),
//! merged into one checked result. See `docs/sweeps.md`.
//!
//! ```text
//! sweep request ─► plan (DIR/sweep.json, DIR/slices.jsonl: one experiment-slice per line)
//!   ─► run-slice i (any order, any machine) ─► DIR/partials/slice-<i>.json
//!   ─► merge ─► per point <stem>.json/.csv/.svg (as `experiment`), summary.md/.csv
//! ```
//!
//! A partial file is `{"sweep", "point", "slice", "partial"}`, `partial` being the
//! `experiment-slice` result verbatim. The merge reads one file at a time straight into
//! the sums (no `serde_json::Value` tree), and checks every file against the plan: a
//! foreign, duplicated, overlapping or truncated file, or a missing slice, is refused by
//! name. The merged numbers are those of `experiment` on the point's request, bit for
//! bit, whatever the slicing and the order the slices finished in.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_json::{json, Map, Value};

use super::experiment::{
    destination_of, fingerprint, take_experiment, Covered, ExperimentResult, Run,
};
use super::files::write_plots;
use super::finish;
use super::paper::merge_patch;
use super::table::Line;
use super::KeptBank;
use crate::error::{Error, Result};
use crate::experiment::{Partial, Results, SetSums};

/// The `format` of a plan's `sweep.json`.
pub const PLAN_FORMAT: &str = "options-playground sweep plan v1";
/// The plan's manifest, in the plan directory.
pub const MANIFEST: &str = "sweep.json";
/// The plan's slice requests, one per line, in the plan directory.
pub const SLICES: &str = "slices.jsonl";
/// Where `run-slice` writes partials by default, under the plan directory.
pub const PARTIALS: &str = "partials";

fn invalid(msg: impl Into<String>) -> Error {
    Error::InvalidRequest(msg.into())
}

fn io_err(what: &str, path: &Path, e: std::io::Error) -> Error {
    invalid(format!("cannot {what} {}: {e}", path.display()))
}

/// FNV-1a, as the experiment fingerprint.
fn fnv(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One point of a plan.
#[derive(Clone, Debug)]
pub struct Point {
    pub name: String,
    /// The file stem of its results.
    pub stem: String,
    /// Its value name on each axis.
    pub values: Vec<String>,
    /// Its full `experiment` request.
    pub request: Map<String, Value>,
    pub fingerprint: String,
    pub repetitions: u32,
    /// Its slices: indices `slices.0..slices.1`.
    pub slices: (usize, usize),
}

/// One slice of a plan.
#[derive(Clone, Debug)]
pub struct Slice {
    pub point: usize,
    pub reps: (u32, u32),
}

/// A planned sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The sweep's id: a hash of its points (names, fingerprints, repetitions), not of
    /// its slicing, so partials of the same sweep cut differently still merge.
    pub id: String,
    pub slice_size: u32,
    pub axes: Vec<String>,
    pub points: Vec<Point>,
    pub slices: Vec<Slice>,
    /// The sweep request, as given.
    pub request: Value,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisValue {
    name: String,
    #[serde(default)]
    change: Value,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Axis {
    name: String,
    values: Vec<AxisValue>,
}

/// The most points one sweep may have.
pub const MAX_POINTS: usize = 100_000;

/// A file stem for a point name: letters, digits and `-_.+` kept, anything else `_`.
fn stem_of(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.+".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    match s.strip_prefix('.') {
        Some(rest) => format!("_{rest}"),
        None => s,
    }
}

/// Plans a sweep request: `{base | paper (+ setups), axes, slice}` (see
/// `docs/sweeps.md`). Every point's request is checked as an experiment here.
pub fn plan(request: &str) -> Result<Plan> {
    let mut req = super::parse_object(request)?;
    let original = Value::Object(req.clone());
    let base: Option<Map<String, Value>> = super::take_opt(&mut req, "base")?;
    let paper: Option<Map<String, Value>> = super::take_opt(&mut req, "paper")?;
    let setups: Option<Vec<String>> = super::take_opt(&mut req, "setups")?;
    let axes: Vec<Axis> = super::take(&mut req, "axes")?;
    let slice: Option<u32> = super::take_opt(&mut req, "slice")?;
    finish(req, "sweep")?;
    // The starting points: one (the base), or the paper's setups (an axis "setup").
    let mut names = Vec::new();
    let mut starts: Vec<(Vec<String>, Value)> = match (base, paper) {
        (Some(b), None) => {
            if setups.is_some() {
                return Err(invalid("\"setups\" picks paper setups: give \"paper\", not \"base\""));
            }
            vec![(Vec::new(), Value::Object(b))]
        }
        (None, Some(p)) => {
            names.push("setup".to_string());
            let out = super::run("paper-setups", &Value::Object(p).to_string())
                .map_err(|e| invalid(format!("paper: {}", e.message())))?;
            let v = crate::json::parse(&out).map_err(|e| invalid(e.to_string()))?;
            let mut list = Vec::new();
            for s in v["setups"].as_array().into_iter().flatten() {
                let id = s["id"].as_str().unwrap_or_default().to_string();
                if setups.as_ref().is_none_or(|w| w.contains(&id)) {
                    list.push((vec![id], s["request"].clone()));
                }
            }
            if let Some(w) = &setups {
                if let Some(bad) = w.iter().find(|x| !list.iter().any(|(n, _)| &n[0] == *x)) {
                    return Err(invalid(format!(
                        "setups: {bad:?} is not a paper setup (pond-0, pond-45, pond-47, wall-0, wall-45, wall-47)"
                    )));
                }
            }
            list
        }
        _ => {
            return Err(invalid(
                "a sweep request needs exactly one of \"base\" (an experiment request) and \"paper\" (a paper-setups request)",
            ))
        }
    };
    for (i, a) in axes.iter().enumerate() {
        if a.values.is_empty() {
            return Err(invalid(format!("axes[{i}] ({:?}) has no values", a.name)));
        }
        for (j, v) in a.values.iter().enumerate() {
            if v.name.is_empty() {
                return Err(invalid(format!("axes[{i}].values[{j}] has an empty name")));
            }
            if !(v.change.is_object() || v.change.is_null()) {
                return Err(invalid(format!(
                    "axes[{i}].values[{j}].change must be an object (a JSON merge patch) or null"
                )));
            }
        }
        names.push(a.name.clone());
        let count = starts.len().saturating_mul(a.values.len());
        if count > MAX_POINTS {
            return Err(invalid(format!(
                "the sweep has more than {MAX_POINTS} points"
            )));
        }
        let mut next = Vec::with_capacity(count);
        for (vals, req) in &starts {
            for v in &a.values {
                let mut r = req.clone();
                if v.change.is_object() {
                    merge_patch(&mut r, &v.change);
                }
                let mut vals = vals.clone();
                vals.push(v.name.clone());
                next.push((vals, r));
            }
        }
        starts = next;
    }
    let slice_size = slice.unwrap_or(0);
    let mut points = Vec::with_capacity(starts.len());
    let mut slices = Vec::new();
    let mut stems = std::collections::HashSet::new();
    for (vals, r) in starts {
        let name = if vals.is_empty() {
            "base".to_string()
        } else {
            vals.join(".")
        };
        let Value::Object(request) = r else {
            return Err(invalid(format!(
                "point {name}: its request is not an object"
            )));
        };
        let mut check = request.clone();
        let checked = take_experiment(&mut check).and_then(|p| {
            finish(check, "experiment")?;
            p.exp.validate(p.world.hand_subgoals.len())?;
            let _ = super::learner_from(&p.options)?;
            Ok(p)
        });
        let p = checked.map_err(|e| invalid(format!("point {name}: {}", e.message())))?;
        let stem = stem_of(&name);
        if !stems.insert(stem.clone()) {
            return Err(invalid(format!(
                "two points have the file name {stem:?}: give the axes' values distinct names"
            )));
        }
        let reps = p.exp.repetitions;
        let size = if slice_size == 0 { reps } else { slice_size };
        let first = slices.len();
        let mut a = 0;
        while a < reps {
            let b = reps.min(a.saturating_add(size));
            slices.push(Slice {
                point: points.len(),
                reps: (a, b),
            });
            a = b;
        }
        points.push(Point {
            name,
            stem,
            values: vals,
            fingerprint: fingerprint(&request),
            request,
            repetitions: reps,
            slices: (first, slices.len()),
        });
    }
    let mut text = String::from("sweep-v1");
    for p in &points {
        let _ = write!(
            text,
            " {} {} {}",
            json!(p.name),
            p.fingerprint,
            p.repetitions
        );
    }
    Ok(Plan {
        id: fnv(&text),
        slice_size,
        axes: names,
        points,
        slices,
        request: original,
    })
}

impl Plan {
    /// The manifest `sweep.json`.
    pub fn manifest(&self) -> Value {
        json!({
            "format": PLAN_FORMAT,
            "sweep": self.id,
            "slice": self.slice_size,
            "axes": self.axes,
            "slices": self.slices.len(),
            "points": self.points.iter().map(|p| json!({
                "name": p.name,
                "stem": p.stem,
                "values": p.values,
                "fingerprint": p.fingerprint,
                "repetitions": p.repetitions,
                "slices": [p.slices.0, p.slices.1],
                "request": p.request,
            })).collect::<Vec<_>>(),
            "request": self.request,
        })
    }

    /// Slice `i` as its line of `slices.jsonl`: `{sweep, slice, point, reps, request}`,
    /// `request` being the `experiment-slice` request.
    pub fn slice_line(&self, i: usize) -> Value {
        let s = &self.slices[i];
        let p = &self.points[s.point];
        let mut r = p.request.clone();
        r.insert("reps".into(), json!([s.reps.0, s.reps.1]));
        json!({
            "sweep": self.id,
            "slice": i,
            "point": p.name,
            "reps": [s.reps.0, s.reps.1],
            "request": r,
        })
    }

    /// Reads a plan directory's manifest.
    pub fn read(dir: &Path) -> Result<Plan> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(|e| io_err("read", &path, e))?;
        let bad = |why: String| invalid(format!("{} is not a sweep plan: {why}", path.display()));
        let v = crate::json::parse(&text).map_err(|e| bad(e.to_string()))?;
        if v["format"] != PLAN_FORMAT {
            return Err(bad(format!("its format is not {PLAN_FORMAT:?}")));
        }
        let mut points = Vec::new();
        let mut slices = Vec::new();
        for p in v["points"]
            .as_array()
            .ok_or_else(|| bad("no points".into()))?
        {
            let request = p["request"]
                .as_object()
                .cloned()
                .ok_or_else(|| bad("a point has no request".into()))?;
            let parsed = take_experiment(&mut request.clone()).map_err(|e| bad(e.message()))?;
            let reps = parsed.exp.repetitions;
            let first = slices.len();
            let s = p["slices"]
                .as_array()
                .ok_or_else(|| bad("no slices".into()))?;
            let (a, b) = (s[0].as_u64().unwrap_or(0), s[1].as_u64().unwrap_or(0));
            if a as usize != first || b < a {
                return Err(bad("its slices are not in order".into()));
            }
            let n = b - a;
            let size = match v["slice"].as_u64() {
                Some(0) | None => reps,
                Some(s) => s as u32,
            };
            for k in 0..n as u32 {
                let lo = k.saturating_mul(size);
                slices.push(Slice {
                    point: points.len(),
                    reps: (lo, reps.min(lo.saturating_add(size))),
                });
            }
            points.push(Point {
                name: p["name"].as_str().unwrap_or_default().to_string(),
                stem: p["stem"].as_str().unwrap_or_default().to_string(),
                values: p["values"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .map(|x| x.as_str().unwrap_or_default().to_string())
                    .collect(),
                fingerprint: fingerprint(&request),
                request,
                repetitions: reps,
                slices: (a as usize, b as usize),
            });
        }
        let plan = Plan {
            id: v["sweep"].as_str().unwrap_or_default().to_string(),
            slice_size: v["slice"].as_u64().unwrap_or(0) as u32,
            axes: v["axes"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|x| x.as_str().unwrap_or_default().to_string())
                .collect(),
            points,
            slices,
            request: v["request"].clone(),
        };
        if plan.slices.len() as u64 != v["slices"].as_u64().unwrap_or(u64::MAX) {
            return Err(bad("its slice count does not match its points".into()));
        }
        Ok(plan)
    }

    /// Writes the plan directory: `sweep.json`, `slices.jsonl` and an empty `partials/`.
    /// A directory holding another sweep's plan is refused.
    pub fn write(&self, dir: &Path) -> Result<Vec<String>> {
        let manifest = dir.join(MANIFEST);
        if manifest.exists() {
            match Plan::read(dir) {
                Ok(old) if old.id == self.id && old.slice_size == self.slice_size => {}
                Ok(old) if old.id == self.id => {
                    return Err(invalid(format!(
                        "{} holds this sweep cut in slices of {} repetitions, not {}: plan into a new directory",
                        dir.display(),
                        old.slice_size,
                        self.slice_size
                    )))
                }
                _ => {
                    return Err(invalid(format!(
                        "{} holds another sweep's plan: plan into a new directory",
                        dir.display()
                    )))
                }
            }
        }
        let partials = dir.join(PARTIALS);
        std::fs::create_dir_all(&partials).map_err(|e| io_err("create", &partials, e))?;
        let mut lines = String::new();
        for i in 0..self.slices.len() {
            lines.push_str(&self.slice_line(i).to_string());
            lines.push('\n');
        }
        let slices = dir.join(SLICES);
        write_atomic(&slices, lines.as_bytes())?;
        write_atomic(&manifest, format!("{}\n", self.manifest()).as_bytes())?;
        Ok(vec![
            manifest.display().to_string(),
            slices.display().to_string(),
        ])
    }
}

/// Writes `path` through a temporary file and a rename, so a reader never sees half.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| io_err("write", &tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io_err("write", path, e))
}

/// The default partial file of slice `i`.
pub fn partial_name(i: usize) -> String {
    format!("slice-{i:05}.json")
}

/// Line `i` of a `slices.jsonl` file (counted from 0).
pub fn read_line(path: &Path, i: usize) -> Result<Value> {
    use std::io::BufRead;
    let f = std::fs::File::open(path).map_err(|e| io_err("read", path, e))?;
    let mut n = 0;
    for line in std::io::BufReader::new(f).lines() {
        let line = line.map_err(|e| io_err("read", path, e))?;
        if n == i {
            return crate::json::parse(&line)
                .map_err(|e| invalid(format!("{} line {}: {e}", path.display(), i + 1)));
        }
        n += 1;
    }
    Err(invalid(format!(
        "slice {i} is not in {} ({n} slices: 0..={})",
        path.display(),
        n.saturating_sub(1)
    )))
}

/// Runs one plan line (`{sweep, slice, point, reps, request}`) and writes its partial
/// file to `out` (through a temporary file, so a half-written one is never seen). On a
/// refusal, writes the message to `<out without .json>.failed` instead. `threads`
/// overrides the request's (it never changes results). `kept` is the caller's policy
/// bank, reused across the slices it runs (see [`super::run_kept`]).
pub fn run_line(line: &Value, out: &Path, threads: Option<u32>, kept: &mut KeptBank) -> Result<()> {
    let failed = out.with_extension("failed");
    let result = run_line_inner(line, out, threads, kept);
    match &result {
        Ok(()) => {
            let _ = std::fs::remove_file(&failed);
        }
        Err(e) => {
            let _ = std::fs::write(&failed, format!("{}\n", e.message()));
        }
    }
    result
}

fn run_line_inner(
    line: &Value,
    out: &Path,
    threads: Option<u32>,
    kept: &mut KeptBank,
) -> Result<()> {
    let (Some(sweep), Some(slice), Some(point), Some(request)) = (
        line["sweep"].as_str(),
        line["slice"].as_u64(),
        line["point"].as_str(),
        line["request"].as_object(),
    ) else {
        return Err(invalid(
            "a plan line is {\"sweep\", \"slice\", \"point\", \"reps\", \"request\"}",
        ));
    };
    let mut request = request.clone();
    if let Some(t) = threads {
        request.insert("threads".into(), json!(t));
    }
    let partial = super::run_kept(
        kept,
        "experiment-slice",
        &Value::Object(request).to_string(),
    )?;
    let text = format!(
        "{{\"sweep\":{},\"point\":{},\"slice\":{slice},\"partial\":{partial}}}\n",
        json!(sweep),
        json!(point)
    );
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io_err("create", dir, e))?;
    }
    write_atomic(out, text.as_bytes())
}

/// A partial file as read (streamed into typed sums, no `Value` tree).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PartialFile {
    sweep: String,
    point: String,
    slice: u64,
    partial: SliceResult,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SliceResult {
    fingerprint: String,
    reps: Vec<[u32; 2]>,
    sets: Vec<SetSums>,
}

/// Why a partial file cannot be used.
///
/// Read by serde_json straight into the typed structs (a partial holds integers only,
/// so its float reading does not matter; the request reader, src/json, builds trees).
fn read_partial(path: &Path) -> std::result::Result<PartialFile, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot be read: {e}"))?;
    serde_json::from_slice(&bytes).map_err(|e| {
        if e.is_eof() {
            format!(
                "is truncated (it ends inside its JSON at line {}, column {}): run its slice again",
                e.line(),
                e.column()
            )
        } else {
            format!("is not a partial result of a sweep: {e}")
        }
    })
}

/// The `.json` files of a directory, sorted by name.
fn json_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let rd = std::fs::read_dir(dir).map_err(|e| io_err("read", dir, e))?;
    for entry in rd {
        let path = entry.map_err(|e| io_err("read", dir, e))?.path();
        if path.extension().is_some_and(|x| x == "json") && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// One point's merge in progress.
struct Acc {
    parsed: Run,
    /// The sums so far; `None` once the point is complete and written.
    total: Option<Partial>,
    /// The ranges taken so far, with their files.
    taken: Vec<([u32; 2], PathBuf)>,
    /// Its rows of the summary (markdown, CSV), once written.
    rows: Option<(String, String)>,
}

/// What [`merge`] wrote.
#[derive(Debug)]
pub struct Merged {
    pub files: Vec<String>,
    /// Points whose repetitions are not all merged (only with `allow_partial`).
    pub incomplete: Vec<String>,
    pub summary_md: String,
}

/// Merges the partial files in `partials` into `out`: per point `<stem>.json` (what
/// `experiment` prints for the point's request), `<stem>.csv` and `<stem>.svg`, and
/// `summary.md` / `summary.csv` across the points. Refuses, naming the file, a foreign,
/// duplicated, overlapping or truncated partial, and names the missing slices — unless
/// `allow_partial`, which merges what there is, labelled partial.
///
/// One file is read at a time, and a point's sums are written out and dropped as soon
/// as its repetitions are complete (with the default file names, in plan order), so
/// memory stays about one point's. Everything is written to a staging folder next to
/// `out` and moved into `out` only when the whole merge has passed.
pub fn merge(plan: &Plan, partials: &Path, out: &Path, allow_partial: bool) -> Result<Merged> {
    std::fs::create_dir_all(out).map_err(|e| io_err("create", out, e))?;
    let staging = out.join(format!(".merging-{}", std::process::id()));
    std::fs::create_dir_all(&staging).map_err(|e| io_err("create", &staging, e))?;
    let result = merge_into(plan, partials, &staging, allow_partial).and_then(|m| {
        let mut files = Vec::with_capacity(m.files.len());
        for f in &m.files {
            let from = staging.join(f);
            let to = out.join(f);
            std::fs::rename(&from, &to).map_err(|e| io_err("write", &to, e))?;
            files.push(to.display().to_string());
        }
        Ok(Merged { files, ..m })
    });
    let _ = std::fs::remove_dir_all(&staging);
    result
}

/// [`merge`] into `dir`; the files are named by their file names only.
fn merge_into(plan: &Plan, partials: &Path, dir: &Path, allow_partial: bool) -> Result<Merged> {
    let mut accs: Vec<Acc> = Vec::with_capacity(plan.points.len());
    for p in &plan.points {
        let parsed = take_experiment(&mut p.request.clone())
            .map_err(|e| invalid(format!("point {}: {}", p.name, e.message())))?;
        let total = Some(Partial::zero(&parsed.exp));
        accs.push(Acc {
            parsed,
            total,
            taken: Vec::new(),
            rows: None,
        });
    }
    let by_name: BTreeMap<&str, usize> = plan
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| (p.name.as_str(), i))
        .collect();
    let refuse = |path: &Path, why: String| invalid(format!("{} {why}", path.display()));
    let mut files = Vec::new();
    for path in json_files(partials)? {
        let f = read_partial(&path).map_err(|why| refuse(&path, why))?;
        if f.sweep != plan.id {
            return Err(refuse(
                &path,
                format!(
                    "is foreign: it belongs to sweep {}, not to this plan's {}",
                    f.sweep, plan.id
                ),
            ));
        }
        let Some(&k) = by_name.get(f.point.as_str()) else {
            return Err(refuse(
                &path,
                format!("is foreign: this plan has no point {:?}", f.point),
            ));
        };
        let point = &plan.points[k];
        if f.partial.fingerprint != point.fingerprint {
            return Err(refuse(&path, format!(
                "is foreign: it was computed for another request than point {:?}'s (its fingerprint differs)",
                point.name
            )));
        }
        let acc = &mut accs[k];
        for r in &f.partial.reps {
            for (t, other) in &acc.taken {
                if t == r {
                    return Err(refuse(
                        &path,
                        format!(
                            "is a duplicate: {} already holds repetitions {}..{} of point {:?}",
                            other.display(),
                            r[0],
                            r[1],
                            point.name
                        ),
                    ));
                }
                if r[0] < t[1] && t[0] < r[1] {
                    return Err(refuse(
                        &path,
                        format!(
                            "overlaps {}: both hold repetitions {}..{} of point {:?}",
                            other.display(),
                            r[0].max(t[0]),
                            r[1].min(t[1]),
                            point.name
                        ),
                    ));
                }
            }
        }
        let part = Partial {
            reps: f.partial.reps,
            sets: f.partial.sets,
        };
        part.check(&acc.parsed.exp)
            .map_err(|e| refuse(&path, e.message()))?;
        for r in &part.reps {
            acc.taken.push((*r, path.clone()));
        }
        // (A complete point's ranges cover 0..repetitions: any further file overlaps.)
        let Some(total) = &mut acc.total else {
            continue;
        };
        total.merge(&part).map_err(|e| refuse(&path, e.message()))?;
        if total.reps == [[0, point.repetitions]] {
            let total = acc.total.take().expect("present");
            acc.rows = Some(write_point(point, &acc.parsed, &total, dir, &mut files)?);
        }
    }
    // Every slice whose repetitions are not all merged.
    let covered = |k: usize| -> Vec<[u32; 2]> {
        match &accs[k].total {
            Some(t) => t.reps.clone(),
            None => vec![[0, plan.points[k].repetitions]],
        }
    };
    let mut missing = Vec::new();
    for (i, s) in plan.slices.iter().enumerate() {
        let have: u32 = covered(s.point)
            .iter()
            .map(|r| r[1].min(s.reps.1).saturating_sub(r[0].max(s.reps.0)))
            .sum();
        if have < s.reps.1 - s.reps.0 {
            missing.push(i);
        }
    }
    if !missing.is_empty() && !allow_partial {
        let list: Vec<String> = missing
            .iter()
            .take(20)
            .map(|&i| {
                let s = &plan.slices[i];
                format!(
                    "{} (slice {i}: point {:?}, repetitions {}..{})",
                    partials.join(partial_name(i)).display(),
                    plan.points[s.point].name,
                    s.reps.0,
                    s.reps.1
                )
            })
            .collect();
        return Err(invalid(format!(
            "{} of {} slices are missing: {}{}; run them, or merge with --allow-partial for a result labelled partial",
            missing.len(),
            plan.slices.len(),
            list.join(", "),
            if missing.len() > 20 { ", …" } else { "" }
        )));
    }
    let mut incomplete = Vec::new();
    for (k, p) in plan.points.iter().enumerate() {
        if accs[k].rows.is_some() {
            continue;
        }
        incomplete.push(p.name.clone());
        let Some(total) = accs[k].total.take().filter(|t| !t.reps.is_empty()) else {
            continue;
        };
        accs[k].rows = Some(write_point(p, &accs[k].parsed, &total, dir, &mut files)?);
    }
    let axes = plan.axes.join(",");
    let mut csv = format!(
        "point,{axes}{}set,repetitions,first,last,all,capped_fraction,mean_subgoals,destination_subgoal_runs\n",
        if axes.is_empty() { "" } else { "," }
    );
    let mut md = format!("# Sweep {}\n\n", plan.id);
    if !incomplete.is_empty() {
        let _ = writeln!(
            md,
            "**PARTIAL RESULT**: {} of {} slices missing; incomplete points: {}.\n",
            missing.len(),
            plan.slices.len(),
            incomplete.join(", ")
        );
    }
    let head: String = plan.axes.iter().map(|a| format!("{a} | ")).collect();
    let rule: String = plan.axes.iter().map(|_| "---|").collect();
    let _ = writeln!(
        md,
        "| point | {head}set | runs | first 20 | last 20 | all | capped | mean subgoals | destination a subgoal | most frequent subgoals (runs) |\n|---|{rule}---|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    for (m, c) in accs.iter().filter_map(|a| a.rows.as_ref()) {
        md.push_str(m);
        csv.push_str(c);
    }
    for (name, text) in [("summary.md", &md), ("summary.csv", &csv)] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| io_err("write", &path, e))?;
        files.push(name.to_string());
    }
    Ok(Merged {
        files,
        incomplete,
        summary_md: md,
    })
}

/// Writes one point's `<stem>.json`, `.csv` and `.svg` into `dir` from its sums (all
/// its repetitions, or — labelled partial — some); returns its summary rows (markdown,
/// CSV) and adds the file names to `files`.
fn write_point(
    p: &Point,
    parsed: &Run,
    total: &Partial,
    dir: &Path,
    files: &mut Vec<String>,
) -> Result<(String, String)> {
    let n: u32 = total.reps.iter().map(|r| r[1] - r[0]).sum();
    let complete = n == p.repetitions;
    // Over the repetitions merged: an experiment of n repetitions, labelled partial.
    let results = if complete {
        Results::from_partial(&parsed.exp, total, parsed.world.mdp.coords())?
    } else {
        let mut e = parsed.exp.clone();
        e.repetitions = n;
        let t = Partial {
            reps: vec![[0, n]],
            sets: total.sets.clone(),
        };
        Results::from_partial(&e, &t, parsed.world.mdp.coords())?
    };
    let mut out = ExperimentResult::of(parsed, &results);
    if !complete {
        out.partial = Some(Covered {
            reps: total.reps.clone(),
            of: p.repetitions,
        });
    }
    let v = super::to_value(&out)?;
    let name = format!("{}.json", p.stem);
    let path = dir.join(&name);
    let text = serde_json::to_string(&v).map_err(|e| invalid(e.to_string()))?;
    std::fs::write(&path, format!("{text}\n")).map_err(|e| io_err("write", &path, e))?;
    files.push(name);
    write_plots(dir, &p.stem, &results, &p.stem)?;
    files.push(format!("{}.csv", p.stem));
    files.push(format!("{}.svg", p.stem));
    let dest = destination_of(parsed);
    let reps = if complete {
        n.to_string()
    } else {
        format!("{n} of {} (partial)", p.repetitions)
    };
    let vals: String = p.values.iter().map(|v| format!("{v} | ")).collect();
    let cvals: String = p
        .values
        .iter()
        .map(|v| format!("{},", csv_field(v)))
        .collect();
    let (mut md, mut csv) = (String::new(), String::new());
    for set in &results.sets {
        let m = &set.summary;
        let line = Line::of(&set.name, m, Some(dest));
        let in_set = line.destination_runs.unwrap_or(0);
        let _ = writeln!(
            md,
            "| {} | {vals}{} | {reps} | {} |",
            p.name,
            set.name,
            line.markdown_cells(n)
        );
        let _ = writeln!(
            csv,
            "{},{cvals}{},{n},{},{},{},{},{},{in_set}",
            csv_field(&p.name),
            csv_field(&set.name),
            m.first,
            m.last,
            m.all,
            m.capped_fraction,
            m.mean_subgoals
        );
    }
    Ok((md, csv))
}

/// A CSV field, quoted when it must be.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// How far a plan is: per slice done, failed or missing.
#[derive(Debug, Default)]
pub struct Status {
    pub done: Vec<usize>,
    /// Slice and why.
    pub failed: Vec<(usize, String)>,
    pub missing: Vec<usize>,
}

/// The status of every slice of `plan` from the files in `partials`: done (a readable
/// partial file of this sweep and slice, any name), failed (a `slice-<i>.failed` note, or a
/// `slice-<i>.json` that is truncated or not this slice's) or missing.
pub fn status(plan: &Plan, partials: &Path) -> Result<Status> {
    let n = plan.slices.len();
    let mut done = vec![false; n];
    let mut bad: BTreeMap<usize, String> = BTreeMap::new();
    if partials.is_dir() {
        for path in json_files(partials)? {
            match read_partial(&path) {
                // This sweep's partial of exactly this slice.
                Ok(f)
                    if f.sweep == plan.id
                        && plan.slices.get(f.slice as usize).is_some_and(|s| {
                            plan.points[s.point].name == f.point
                                && f.partial.reps == [[s.reps.0, s.reps.1]]
                        }) =>
                {
                    done[f.slice as usize] = true;
                }
                Ok(_) => {}
                Err(why) => {
                    if let Some(i) = slice_of_name(&path) {
                        bad.insert(i, format!("{} {why}", path.display()));
                    }
                }
            }
        }
        let rd = std::fs::read_dir(partials).map_err(|e| io_err("read", partials, e))?;
        for entry in rd.flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|x| x == "failed") {
                if let Some(i) = slice_of_name(&path) {
                    let why = std::fs::read_to_string(&path).unwrap_or_default();
                    bad.entry(i).or_insert_with(|| why.trim().to_string());
                }
            }
        }
    }
    let mut s = Status::default();
    for (i, d) in done.into_iter().enumerate() {
        if d {
            s.done.push(i);
        } else if let Some(why) = bad.remove(&i) {
            s.failed.push((i, why));
        } else {
            s.missing.push(i);
        }
    }
    Ok(s)
}

/// The slice index of a `slice-<i>.<ext>` file name.
fn slice_of_name(path: &Path) -> Option<usize> {
    path.file_stem()?
        .to_str()?
        .strip_prefix("slice-")?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_cross_in_order_and_changes_merge_into_the_base() {
        let p = plan(
            r#"{"base": {"preset": "open-room", "size": [5, 5], "sets": ["A"], "repetitions": 5, "agent": {"episodes": 3, "alpha": 0.2}},
                "axes": [{"name": "x", "values": [{"name": "a"}, {"name": "b c", "change": {"agent": {"epsilon": 0.3}}}]},
                         {"name": "y", "values": [{"name": "1", "change": {"agent": {"alpha": null}}}, {"name": "2", "change": {"repetitions": 2}}]}],
                "slice": 2}"#,
        )
        .unwrap();
        let names: Vec<&str> = p.points.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["a.1", "a.2", "b c.1", "b c.2"]);
        assert_eq!(p.points[2].stem, "b_c.1");
        assert_eq!(p.axes, ["x", "y"]);
        assert_eq!(p.points[2].values, ["b c", "1"]);
        assert_eq!(
            Value::Object(p.points[2].request.clone())["agent"],
            json!({"episodes": 3, "epsilon": 0.3})
        );
        // 5 repetitions in slices of 2: 3 slices; 2 repetitions: 1.
        let cut: Vec<(usize, (u32, u32))> = p.slices.iter().map(|s| (s.point, s.reps)).collect();
        assert_eq!(
            cut,
            [
                (0, (0, 2)),
                (0, (2, 4)),
                (0, (4, 5)),
                (1, (0, 2)),
                (2, (0, 2)),
                (2, (2, 4)),
                (2, (4, 5)),
                (3, (0, 2))
            ]
        );
        assert_eq!(p.points[1].slices, (3, 4));
        // The id depends on the points, not on the slicing.
        let whole = plan(&p.request.to_string().replace("\"slice\":2", "\"slice\":5")).unwrap();
        assert_eq!(whole.id, p.id);
        assert_eq!(whole.slices.len(), 4);
        // A plan read back from its manifest is the same plan.
        let dir = std::env::temp_dir().join(format!("op-sweep-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        p.write(&dir).unwrap();
        let back = Plan::read(&dir).unwrap();
        assert_eq!(back.id, p.id);
        assert_eq!(
            back.slices
                .iter()
                .map(|s| (s.point, s.reps))
                .collect::<Vec<_>>(),
            cut
        );
        for i in 0..p.slices.len() {
            assert_eq!(read_line(&dir.join(SLICES), i).unwrap(), p.slice_line(i));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn stems_stay_in_their_folder() {
        assert_eq!(stem_of("../x/y"), "_._x_y");
        assert_eq!(stem_of("p1+strict.pond-0"), "p1+strict.pond-0");
        let e = plan(r#"{"base": {"preset": "open-room", "sets": ["A"]}, "axes": [{"name": "x", "values": [{"name": "a b"}, {"name": "a_b"}]}]}"#)
            .unwrap_err();
        assert!(
            e.message()
                .contains("two points have the file name \"a_b\""),
            "{e}"
        );
    }
}
