//! A sweep's plan: the sweep request crossed into points (each an `experiment`
//! request, checked) and cut into slices of repetitions; the plan directory's manifest
//! `sweep.json` and its `slices.jsonl`, written and read back.

use std::fmt::Write as _;
use std::path::Path;

use serde::Deserialize;
use serde_json::{json, Map, Value};

use super::{
    fnv, invalid, MANIFEST, MAX_MANIFEST_BYTES, MAX_SLICES, MAX_SLICES_BYTES, PARTIALS,
    PLAN_FORMAT, SLICES,
};
use crate::api::experiment::{fingerprint, take_experiment};
use crate::api::paper::merge_patch;
use crate::api::{self, finish};
use crate::cli::files::{check_target, writable_dir, write_file, write_with, Replace};
use crate::error::Result;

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

crate::de::json_struct!(AxisValue {
    name: required,
    change: default
});
crate::de::json_struct!(Axis {
    name: required,
    values: required
});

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
    let mut req = api::parse_object(request)?;
    let original = Value::Object(req.clone());
    let base: Option<Map<String, Value>> = api::take_opt(&mut req, "base")?;
    let paper: Option<Map<String, Value>> = api::take_opt(&mut req, "paper")?;
    let setups: Option<Vec<String>> = api::take_opt(&mut req, "setups")?;
    let axes: Vec<Axis> = api::take(&mut req, "axes")?;
    let slice: Option<u32> = api::take_opt(&mut req, "slice")?;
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
            let out = api::run("paper-setups", &Value::Object(p).to_string())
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
    // The points' requests, estimated before they are built: the longest start and the
    // longest change of each axis, times the points.
    let len = |v: &Value| v.to_string().len() as u64;
    let mut longest = starts.iter().map(|s| len(&s.1)).max().unwrap_or(0);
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
        longest += a.values.iter().map(|v| len(&v.change)).max().unwrap_or(0);
        let manifest = (count as u64).saturating_mul(longest + 256);
        if manifest > MAX_MANIFEST_BYTES {
            return Err(invalid(format!(
                "the sweep's {count} points' requests take up to ≈ {manifest} bytes, over the limit of {MAX_MANIFEST_BYTES} bytes for its manifest; give fewer points or shorter changes"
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
    let n_points = starts.len();
    let mut points = Vec::with_capacity(n_points);
    let mut slices = Vec::new();
    let mut lines_bytes: u64 = 0;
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
            p.exp.check_work(&p.world.mdp)?;
            let _ = api::learner_from(&p.options)?;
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
        // The slices, counted before they are made.
        let mine = reps.div_ceil(size) as usize;
        if slices.len() + mine > MAX_SLICES {
            return Err(invalid(format!(
                "the sweep has more than {MAX_SLICES} slices ({n_points} points; the first {} of them, of {reps} repetitions in slices of {size}, already have {}), over the limit of {MAX_SLICES} slices; raise \"slice\" or give fewer repetitions or points",
                points.len() + 1,
                slices.len() + mine
            )));
        }
        lines_bytes +=
            mine as u64 * (Value::Object(request.clone()).to_string().len() as u64 + 256);
        if lines_bytes > MAX_SLICES_BYTES {
            return Err(invalid(format!(
                "the sweep's slices.jsonl would be over the limit of {MAX_SLICES_BYTES} bytes (≈ {lines_bytes} bytes by its first {} points of {n_points}: each slice's line holds its point's request); raise \"slice\" or give fewer points",
                points.len() + 1
            )));
        }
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
        let bytes = crate::cli::read::file_bounded(&path, MAX_MANIFEST_BYTES, "a plan's manifest")?;
        let text = String::from_utf8(bytes).map_err(|_| {
            invalid(format!(
                "{} is not UTF-8: it is no sweep plan",
                path.display()
            ))
        })?;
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
    /// A directory holding another sweep's plan is refused; one holding this sweep's
    /// (cut the same way) is written again, its partials kept. Without a plan there,
    /// an existing `sweep.json` or `slices.jsonl` is replaced only with `force`.
    pub fn write(&self, dir: &Path, force: bool) -> Result<Vec<String>> {
        let manifest = dir.join(MANIFEST);
        let mut replace = Replace::force(force);
        if manifest.exists() {
            match Plan::read(dir) {
                Ok(old) if old.id == self.id && old.slice_size == self.slice_size => {
                    replace = Replace::Yes;
                }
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
        let slices = dir.join(SLICES);
        for f in [&slices, &manifest] {
            check_target(f, replace)?;
        }
        let partials = dir.join(PARTIALS);
        writable_dir(&partials)?;
        write_with(&slices, replace, |w| {
            for i in 0..self.slices.len() {
                writeln!(w, "{}", self.slice_line(i))?;
            }
            Ok(())
        })?;
        write_file(
            &manifest,
            format!("{}\n", self.manifest()).as_bytes(),
            replace,
        )?;
        Ok(vec![
            manifest.display().to_string(),
            slices.display().to_string(),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::super::slices::read_line;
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
        p.write(&dir, false).unwrap();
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
