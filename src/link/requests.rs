//! The core's requests a page state stands for (a port of `www/requests.js`): each
//! request holds every parameter whose path the core's schema describes for that stage,
//! at its value, and the world as an explicit ASCII `map` and `subgoals`, so a link
//! reproduces the same numbers whatever the presets become.

use serde_json::{json, Map, Value};

use super::table::{set_label, Table, SHOWN_SETS};
use super::{State, Val};
use crate::error::{Error, Result};

/// The requests of a state, by the stage that runs each: `plan`, `demos`,
/// `learn-options` and `experiment` (the Train card's), with why a stage has none.
#[derive(Clone, Debug)]
pub struct Requests {
    /// Stage name → request, in pipeline order.
    pub requests: Vec<(String, Value)>,
    /// Stage name → why the page would not send it (e.g. no option set can run).
    pub skipped: Vec<(String, String)>,
}

impl Requests {
    /// `{"requests": {stage: request}, "skipped": {stage: reason}}`.
    pub fn to_json(&self) -> Value {
        let r: Map<String, Value> = self.requests.iter().cloned().collect();
        let s: Map<String, Value> = self
            .skipped
            .iter()
            .map(|(k, v)| (k.clone(), Value::String(v.clone())))
            .collect();
        json!({"requests": r, "skipped": s})
    }

    /// The request for `stage`, if the page would send one.
    pub fn get(&self, stage: &str) -> Option<&Value> {
        self.requests
            .iter()
            .find(|(s, _)| s == stage)
            .map(|(_, r)| r)
    }
}

/// The result of `stage` for `request`, or None where the stage refuses it.
fn result_of(stage: &str, request: &Value) -> Option<Value> {
    crate::json::parse(&crate::api::run(stage, &request.to_string()).ok()?).ok()
}

/// Sets `value` at the dotted `path` of `obj`, making the objects on the way.
fn put(obj: &mut Map<String, Value>, path: &str, value: Value) {
    let mut keys: Vec<&str> = path.split('.').collect();
    let last = keys.pop().expect("split gives one key at least");
    let mut o = obj;
    for k in keys {
        let v = o
            .entry(k.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
        if !v.is_object() {
            *v = Value::Object(Map::new());
        }
        o = v.as_object_mut().expect("made an object");
    }
    o.insert(last.to_string(), value);
}

/// `buildRequest`: the request of `stage` for `s`, with `extra` keys first (they win
/// over parameters of the same top-level key) and the top-level keys in `drop` left out;
/// `only` picks the parameters sent (all, by default); a parameter with `when` is sent
/// only under those protocols.
fn build(
    table: &Table,
    stage: &str,
    s: &State,
    extra: Vec<(&str, Value)>,
    drop: &[&str],
    only: &dyn Fn(usize) -> bool,
) -> Result<Value> {
    let described = table
        .stages
        .get(stage)
        .ok_or_else(|| Error::InvalidRequest(format!("the core has no {stage} stage")))?;
    let mut req = Map::new();
    let extra_keys: Vec<&str> = extra.iter().map(|(k, _)| *k).collect();
    for (k, v) in extra {
        if !described.contains(k) {
            return Err(Error::InvalidRequest(format!(
                "the core's {stage} stage has no key {k}"
            )));
        }
        req.insert(k.to_string(), v);
    }
    for (i, p) in table.params.iter().enumerate() {
        if !only(i) || p.path.is_none() || !p.send {
            continue;
        }
        if !p.when.is_empty() && !p.when.iter().any(|w| w == text(table, s, "protocol")) {
            continue;
        }
        let path = p.path.as_deref().expect("checked");
        let at = std::iter::once(path)
            .chain(p.or.iter().map(String::as_str))
            .find(|x| described.contains(x));
        for path in at.into_iter().chain(p.also.iter().map(String::as_str)) {
            let top = path.split('.').next().unwrap_or(path);
            if described.contains(path) && !drop.contains(&top) && !extra_keys.contains(&top) {
                put(&mut req, path, s.params[i].to_json());
            }
        }
    }
    Ok(Value::Object(req))
}

/// `transferKeys`: the protocol's goals as request keys (held-out's `test_goals`: the
/// picked cells or k drawn; the switch's `switch_goal`: the first picked cell or one
/// drawn); none under same-task or while none is picked.
fn transfer_keys(table: &Table, s: &State) -> Vec<(&'static str, Value)> {
    let drawn = text(table, s, "goals_from") == "drawn";
    let k = match s.param(table, "test_draw") {
        Some(Val::Num(k)) => json!(*k as u64),
        _ => Value::Null,
    };
    match text(table, s, "protocol") {
        "held-out" if drawn => vec![("test_goals", json!({ "draw": k }))],
        "held-out" if !s.test_goals.is_empty() => vec![("test_goals", json!(s.test_goals))],
        "switch" if drawn => vec![("switch_goal", json!({"draw": 1}))],
        "switch" if !s.test_goals.is_empty() => vec![("switch_goal", json!(s.test_goals[0]))],
        _ => vec![],
    }
}

/// `withWaypoints`: the waypoint expert's cells into the request's `demos`, where it
/// has one (none where demonstrations are given); without waypoints, nothing.
fn with_waypoints(s: &State, mut req: Value) -> Value {
    if !s.waypoints.is_empty() {
        if let Some(d) = req.get_mut("demos").and_then(Value::as_object_mut) {
            d.insert("waypoints".into(), json!(s.waypoints));
        }
    }
    req
}

fn text<'a>(table: &Table, s: &'a State, name: &str) -> &'a str {
    match s.param(table, name) {
        Some(Val::Text(t)) => t,
        _ => "",
    }
}

fn list(table: &Table, s: &State, name: &str) -> Vec<String> {
    match s.param(table, name) {
        Some(Val::List(l)) => l.clone(),
        _ => vec![],
    }
}

/// The hand-drawn demonstrations in the core's form ({states, actions, final_state}).
fn hand_demonstrations(table: &Table, s: &State) -> Vec<Value> {
    let mut state_of = vec![-1i64; s.cells.len()];
    let mut n = 0;
    for (i, &c) in s.cells.iter().enumerate() {
        if c != 1 {
            state_of[i] = n;
            n += 1;
        }
    }
    s.hand_demos
        .iter()
        .map(|d| {
            let (mut r, mut c) = (d.start[0] as i64, d.start[1] as i64);
            let mut states = Vec::new();
            for &a in &d.actions {
                states.push(state_of[(r * s.width as i64 + c) as usize]);
                r += table.moves[a as usize][0];
                c += table.moves[a as usize][1];
            }
            json!({"states": states, "actions": d.actions, "final_state": state_of[(r * s.width as i64 + c) as usize]})
        })
        .collect()
}

/// The requests the page sends for state `s`: `plan` (map and dynamics), `demos`,
/// `learn-options` (from the generated demonstrations, the hand-drawn ones or both, as
/// `demo_use` says) and `experiment` (the Train card's, with the ticked sets that can
/// run; the shown sets fixed to the subgoals `learn-options` chooses). Where the page
/// needs a result for a request (the generated demonstrations for `both`, the chosen
/// subgoals for a shown set) this runs the stage it takes them from; where that stage
/// refuses, the page has none either (no generated demonstrations, no shown subgoals).
pub fn requests(table: &Table, s: &State) -> Result<Requests> {
    let all = |_: usize| true;
    let world = || -> Vec<(&str, Value)> {
        vec![
            ("map", json!(s.ascii_rows())),
            ("subgoals", json!(s.subgoals)),
        ]
    };
    let mut out = Requests {
        requests: vec![],
        skipped: vec![],
    };
    let demos = with_waypoints(s, build(table, "demos", s, world(), &[], &all)?);
    let mut plan = Map::new();
    for k in ["map", "dynamics"] {
        if let Some(v) = demos.get(k) {
            plan.insert(k.into(), v.clone());
        }
    }
    out.requests.push(("plan".into(), Value::Object(plan)));
    out.requests.push(("demos".into(), demos.clone()));

    // demoKeys: the demonstrations the options card learns from.
    let hand = hand_demonstrations(table, s);
    let given = match text(table, s, "demo_use") {
        "hand" => Some(hand),
        "both" if !hand.is_empty() => {
            // As the page: demonstrations that could not be made are none.
            let result = result_of("demos", &demos).unwrap_or(Value::Null);
            let mut list: Vec<Value> = result
                .get("demonstrations")
                .and_then(Value::as_array)
                .map(|a| {
                    a.iter()
                        .map(|d| json!({"states": d["states"], "actions": d["actions"], "final_state": d["final_state"]}))
                        .collect()
                })
                .unwrap_or_default();
            list.extend(hand);
            Some(list)
        }
        _ => None,
    };
    let mut extra = world();
    let drop: &[&str] = if given.is_some() { &["demos"] } else { &[] };
    if let Some(g) = given {
        extra.push(("demonstrations", Value::Array(g)));
    }
    let learn = with_waypoints(s, build(table, "learn-options", s, extra, drop, &all)?);
    out.requests.push(("learn-options".into(), learn.clone()));

    // requestSets: the ticked sets that can run.
    let ticked = list(table, s, "sets");
    let shown_ticked = ticked
        .iter()
        .any(|x| SHOWN_SETS.iter().any(|(n, _)| n == x));
    // As the page: options that could not be learned show no subgoals (null).
    let shown: Option<Vec<[usize; 2]>> = if shown_ticked {
        result_of("learn-options", &learn).and_then(|r| {
            crate::de::FromJson::from_json(r.get("chosen").cloned().unwrap_or(json!([]))).ok()
        })
    } else {
        None
    };
    let mut why: Vec<(String, &str)> = Vec::new();
    if s.subgoals.is_empty() {
        for x in table.sets.iter().filter(|x| x.subgoals == "hand") {
            why.push((
                x.name.clone(),
                "H needs subgoals: mark some with the Subgoal H tool",
            ));
        }
    }
    match &shown {
        None => {
            for (x, _) in SHOWN_SETS {
                why.push((
                    x.into(),
                    "needs the options card to show learned subgoals first",
                ));
            }
        }
        Some(v) if v.is_empty() => {
            for (x, primitives) in SHOWN_SETS {
                if !primitives {
                    why.push((
                        x.into(),
                        "the options card chose no subgoals, so this set would be empty",
                    ));
                }
            }
        }
        _ => {}
    }
    let reason = |x: &str| why.iter().find(|(n, _)| n == x).map(|(_, r)| *r);
    let ok: Vec<&String> = ticked.iter().filter(|x| reason(x).is_none()).collect();
    if ok.is_empty() {
        let first = ticked.iter().find(|x| reason(x).is_some());
        let msg = match first {
            Some(x) => format!("{} cannot run: {}", set_label(x), reason(x).unwrap_or("")),
            None => "tick at least one option set".into(),
        };
        out.skipped.push(("experiment".into(), msg));
    } else {
        let sets: Vec<Value> = ok
            .iter()
            .map(|x| match SHOWN_SETS.iter().find(|(n, _)| n == x) {
                Some((name, primitives)) => json!({"name": name, "primitives": primitives, "subgoals": shown.clone().unwrap_or_default()}),
                None => Value::String((*x).clone()),
            })
            .collect();
        // `discover` (the methods' k and initiation) is sent only with a set a discovery
        // method makes (the page's `methodKeys`): without one the request is the first
        // module's, which has no methods.
        let method = ok.iter().any(|x| {
            table
                .sets
                .iter()
                .any(|t| &t.name == *x && t.subgoals == "method")
        });
        let drop: &[&str] = if method { &[] } else { &["discover"] };
        let mut extra = world();
        extra.push(("sets", Value::Array(sets)));
        extra.extend(transfer_keys(table, s));
        let mut req = with_waypoints(s, build(table, "experiment-slice", s, extra, drop, &all)?);
        // Live on: its runs are the experiment's (the page's live curves).
        if let (Some(Val::Bool(true)), Some(Val::Num(n))) =
            (s.param(table, "live"), s.param(table, "live_runs"))
        {
            req["repetitions"] = json!(*n as u64);
        }
        out.requests.push(("experiment".into(), req));
    }

    // paperChange: the paper view's merge patch, when it runs with this page's settings
    // or the methods' sets.
    let flag = |n: &str| matches!(s.param(table, n), Some(Val::Bool(true)));
    let mut change = if flag("paper_switches") {
        let drop: &[&str] = if flag("paper_methods") {
            &[]
        } else {
            &["discover"]
        };
        build(table, "experiment-slice", s, vec![], drop, &|i| {
            !table.params[i].paper_own
        })?
    } else {
        json!({})
    };
    if flag("paper_methods") {
        let setups: Value =
            crate::json::parse(&crate::api::run("paper-setups", "{}")?).map_err(|e| {
                Error::InvalidRequest(format!("the paper setups could not be read: {e}"))
            })?;
        let paper_sets: Vec<String> = setups
            .get("setups")
            .and_then(|a| a.get(0))
            .and_then(|x| x.get("request"))
            .and_then(|x| x.get("sets"))
            .and_then(|x| crate::de::FromJson::from_json(x.clone()).ok())
            .unwrap_or_default();
        let mut sets: Vec<String> = paper_sets
            .into_iter()
            .filter(|x| !table.method_sets.contains(x))
            .collect();
        sets.extend(table.method_sets.iter().cloned());
        change["sets"] = json!(sets);
    }
    if change.as_object().is_some_and(|m| !m.is_empty()) {
        out.requests
            .push(("paper".into(), json!({"change": change})));
    }
    Ok(out)
}

/// Request keys that change no result, which a link need not carry.
const IGNORED: [&str; 3] = ["threads", "out_dir", "name"];

/// The leaf paths of `v` under `prefix` (`agent.alpha`, `dynamics.rewards.free`, …).
fn leaves(v: &Map<String, Value>, prefix: &str, out: &mut Vec<String>) {
    for (k, x) in v {
        let path = format!("{prefix}{k}");
        match x {
            Value::Object(m) => leaves(m, &format!("{path}."), out),
            _ => out.push(path),
        }
    }
}

fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |o, k| o.get(k))
}

/// The page state a core request stands for (the inverse of [`requests`]): its world
/// (preset or map, size, maze_seed, destination, subgoals) as the grid, and each key the
/// page has a parameter for at that parameter; every other parameter at its default.
/// Refuses a key that a link cannot carry (naming it), and one the parameter's range
/// refuses (with the page's message).
pub fn state_from_request(table: &Table, request: &Value) -> Result<State> {
    let bad = |m: String| Error::InvalidRequest(m);
    let obj = request.as_object().ok_or_else(|| {
        bad("the request must be a JSON object, like {\"preset\": \"four-rooms-pond\"}".into())
    })?;
    let mut world = Map::new();
    for k in [
        "preset",
        "map",
        "size",
        "maze_seed",
        "destination",
        "subgoals",
        "dynamics",
    ] {
        if let Some(v) = obj.get(k) {
            world.insert(k.into(), v.clone());
        }
    }
    let w = <crate::api::World as crate::api::Request>::take(&mut world)?;
    let grid = &w.grid;
    let cells = grid
        .cells()
        .iter()
        .map(|c| match c {
            crate::grid::Cell::Wall => 1,
            crate::grid::Cell::Pond => 2,
            _ => 0,
        })
        .collect();
    let d = grid.destination();
    let subgoals = w
        .hand_subgoals
        .iter()
        .map(|&s| {
            let c = w.mdp.coord(s);
            [c.row, c.col]
        })
        .collect();
    let mut s = State {
        width: grid.width(),
        height: grid.height(),
        cells,
        destination: [d.row, d.col],
        subgoals,
        hand_demos: vec![],
        test_goals: vec![],
        waypoints: vec![],
        params: table.defaults(),
    };
    let mut used: Vec<String> = [
        "preset",
        "map",
        "size",
        "maze_seed",
        "destination",
        "subgoals",
    ]
    .iter()
    .map(|x| x.to_string())
    .collect();
    if let Some(i) = table.index("preset") {
        let named = obj
            .get("preset")
            .and_then(Value::as_str)
            .filter(|_| !obj.contains_key("map"));
        s.params[i] = Val::Text(named.unwrap_or("custom").into());
    }
    for (i, p) in table.params.iter().enumerate() {
        let Some(path) = p.path.as_deref() else {
            continue;
        };
        let mut found: Option<(&str, &Value)> = None;
        for x in std::iter::once(path)
            .chain(p.or.iter().map(String::as_str))
            .chain(p.also.iter().map(String::as_str))
        {
            if let Some(v) = at(request, x).filter(|v| !v.is_null()) {
                if let Some((y, w)) = found {
                    if w != v {
                        return Err(bad(format!(
                            "{y} and {x} differ, but the page's {} sets both",
                            p.label
                        )));
                    }
                }
                found = Some((x, v));
                used.push(x.to_string());
            }
        }
        let Some((x, v)) = found else { continue };
        let val = Val::from_json(p.kind, v).ok_or_else(|| {
            bad(format!(
                "{x}: {v} cannot be carried by a link (the page's {} is of type {})",
                p.label,
                p.kind.name()
            ))
        })?;
        s.params[i] = super::table::check(p, &val).map_err(|m| bad(format!("{x}: {m}")))?;
    }
    // The protocol's goals (the inverse of `transfer_keys`): picked cells become the
    // state's test goals, a draw the page's "drawn" with its count.
    for key in ["test_goals", "switch_goal"] {
        let Some(v) = obj.get(key).filter(|v| !v.is_null()) else {
            continue;
        };
        let set = |s: &mut State, name: &str, val: Val| {
            if let Some(i) = table.index(name) {
                s.params[i] = val;
            }
        };
        if let Some(k) = v.get("draw") {
            let k = k
                .as_u64()
                .filter(|&k| (1..=64).contains(&k) && (key == "test_goals" || k == 1))
                .ok_or_else(|| {
                    bad(format!(
                        "{key}.draw: {k} cannot be carried by a link (the page draws 1 to 64 test goals and 1 switch goal)"
                    ))
                })?;
            set(&mut s, "goals_from", Val::Text("drawn".into()));
            if key == "test_goals" {
                set(&mut s, "test_draw", Val::Num(k as f64));
            }
        } else {
            let cells: Vec<[usize; 2]> = if key == "switch_goal" {
                crate::de::FromJson::from_json(v.clone()).map(|c| vec![c])
            } else {
                crate::de::FromJson::from_json(v.clone())
            }
            .map_err(|_| {
                bad(format!(
                    "{key}: {v} is not a cell [row, col] or a list of them"
                ))
            })?;
            s.test_goals = cells;
        }
        used.push(key.to_string());
    }
    // The waypoint expert's cells (the inverse of `with_waypoints`).
    if let Some(v) = at(request, "demos.waypoints").filter(|v| !v.is_null()) {
        s.waypoints = crate::de::FromJson::from_json(v.clone()).map_err(|_| {
            bad(format!(
                "demos.waypoints: {v} is not a list of cells [row, col]"
            ))
        })?;
        used.push("demos.waypoints".into());
    }
    let mut all = Vec::new();
    leaves(obj, "", &mut all);
    for leaf in all {
        let covered = used
            .iter()
            .any(|u| leaf == *u || leaf.starts_with(&format!("{u}.")));
        if !covered && !IGNORED.contains(&leaf.as_str()) {
            return Err(bad(format!(
                "{leaf}: the page has no parameter for this key, so a link cannot carry it"
            )));
        }
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::super::{decode, encode, Table};
    use super::*;

    /// Four rooms (tests/data's map, the page's default world), destination (1, 1).
    const G: &str = "g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1";

    #[test]
    fn waypoints_ride_in_the_link_in_their_order() {
        let table = Table::core().unwrap();
        let s = decode(&table, &format!("v1&{G}&wp=10.6_6.2"))
            .unwrap()
            .unwrap();
        assert_eq!(s.waypoints, vec![[10, 6], [6, 2]]);
        assert!(encode(&table, &s).unwrap().ends_with("&wp=10.6_6.2"));
        let old = decode(&table, &format!("v1&{G}")).unwrap().unwrap();
        assert!(old.waypoints.is_empty());
        assert!(!encode(&table, &old).unwrap().contains("wp="));
        let refused = |wp: &str| decode(&table, &format!("v1&{G}&wp={wp}")).unwrap_err().0;
        assert_eq!(refused("0.0"), "waypoint (0,0) is on a wall");
        assert_eq!(refused("3.3_3.3"), "waypoint (3,3) is listed twice");
        assert_eq!(
            refused(&vec!["1.1"; 17].join("_")),
            "the link has 17 waypoints; the limit is 16"
        );
    }

    #[test]
    fn waypoints_go_into_every_request_that_generates_demonstrations() {
        let table = Table::core().unwrap();
        let s = decode(&table, &format!("v1&{G}&wp=10.6_6.2&ts=A,L"))
            .unwrap()
            .unwrap();
        let r = requests(&table, &s).unwrap();
        let wp = json!([[10, 6], [6, 2]]);
        for stage in ["demos", "learn-options", "experiment"] {
            assert_eq!(r.get(stage).unwrap()["demos"]["waypoints"], wp, "{stage}");
        }
        assert!(r.get("plan").unwrap().get("demos").is_none());
        // Hand-drawn demonstrations given: learn-options generates none, so no waypoints.
        let hand = decode(&table, &format!("v1&{G}&wp=10.6&hd=9.2.4.Wg&du=hand"))
            .unwrap()
            .unwrap();
        let r = requests(&table, &hand).unwrap();
        assert!(r.get("learn-options").unwrap().get("demos").is_none());
        assert_eq!(
            r.get("demos").unwrap()["demos"]["waypoints"],
            json!([[10, 6]])
        );
        // And back: a request's waypoints are the state's.
        let back = state_from_request(&table, r.get("demos").unwrap()).unwrap();
        assert_eq!(back.waypoints, vec![[10, 6]]);
    }
}
