//! Page links: the whole experiment of the page (grid, destination, subgoals H,
//! hand-drawn demonstrations, every parameter, the seed) as a URL fragment, read and
//! written exactly as the page's `www/codec.js` does, and the core's requests that a
//! link stands for.
//!
//! - [`Table`] (`table.rs`): the page's table of parameters, `www/schema.js`'s
//!   declarations merged with the core's `schema` stage.
//! - [`decode`] / [`encode`] (`codec.rs`): fragment ↔ [`State`], with the page's
//!   messages for bad links, word for word (`js.rs` writes numbers and quotes text as
//!   JavaScript does).
//! - [`requests`] (`requests.rs`): the `plan`, `demos`, `learn-options` and
//!   `experiment` requests the page sends for a state.
//!
//! Used by the command line (`options-playground link decode URL`, `link encode
//! request.json`), the wasm module (`decodeLink`, `encodeLink`) and the Python package.
//! `tests/node/link.mjs` runs the page's codec, this one natively and this one in wasm
//! over a corpus of links and checks that they agree.
//!
//! ```
//! use options_playground::link::{decode, encode, Table};
//!
//! let table = Table::core().unwrap();
//! let s = decode(&table, "#v1&g=3.2.AQ8&d=0.0&s=7").unwrap().unwrap();
//! assert_eq!((s.width, s.height, s.destination), (3, 2, [0, 0]));
//! assert_eq!(encode(&table, &s).unwrap(), "v1&g=3.2.AQ8&d=0.0&s=7");
//! let bad = decode(&table, "#v1&g=3.2.AQ8&d=5.0").unwrap_err();
//! assert_eq!(bad.0, "destination (5,0) is outside the 3×2 grid");
//! ```

/// The `link` command of the command line.
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
mod codec;
pub mod js;
mod requests;
mod table;

pub use codec::{decode, encode, from_base64url, pack_cells, to_base64url, unpack_cells};
pub use requests::{requests, state_from_request, Requests};
pub use table::{
    allowed_text, check, set_label, Kind, Limits, Param, SetInfo, Table, SHOWN_SETS, VERSION,
    WORLD_FIELDS,
};

use serde_json::{Map, Value};

/// A link that cannot be opened: the page's message for it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LinkError(pub String);

impl std::fmt::Display for LinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LinkError {}

/// A parameter's value, as the page holds it (a JavaScript value of the parameter's type).
#[derive(Clone, Debug, PartialEq)]
pub enum Val {
    /// A number (ints and floats alike, as in JavaScript).
    Num(f64),
    Bool(bool),
    Text(String),
    List(Vec<String>),
    /// No value (a declaration without a default).
    Undefined,
}

impl Val {
    /// `sameValue` of codec.js: `===`, element-wise for lists.
    pub fn same(&self, other: &Val) -> bool {
        match (self, other) {
            (Val::Num(a), Val::Num(b)) => a == b,
            (Val::Bool(a), Val::Bool(b)) => a == b,
            (Val::Text(a), Val::Text(b)) => a == b,
            (Val::List(a), Val::List(b)) => a == b,
            (Val::Undefined, Val::Undefined) => true,
            _ => false,
        }
    }

    /// `JSON.stringify` of the value, as a message quotes it.
    pub fn json_text(&self) -> String {
        match self {
            Val::Num(x) => js::json_number(*x),
            Val::Bool(b) => b.to_string(),
            Val::Text(t) => js::Units::of(t).quoted(),
            Val::List(l) => format!(
                "[{}]",
                l.iter()
                    .map(|t| js::Units::of(t).quoted())
                    .collect::<Vec<_>>()
                    .join(",")
            ),
            Val::Undefined => "undefined".into(),
        }
    }

    /// As JSON (what `JSON.stringify` makes of it: whole numbers as integers, −0 as 0).
    pub fn to_json(&self) -> Value {
        match self {
            Val::Num(x) => number_json(*x),
            Val::Bool(b) => Value::Bool(*b),
            Val::Text(t) => Value::String(t.clone()),
            Val::List(l) => l.clone().into(),
            Val::Undefined => Value::Null,
        }
    }

    /// From JSON, as a value of `kind` (none for a value of another type).
    pub fn from_json(kind: Kind, v: &Value) -> Option<Val> {
        match (kind, v) {
            (Kind::Int | Kind::Float, Value::Number(n)) => n.as_f64().map(Val::Num),
            (Kind::Bool, Value::Bool(b)) => Some(Val::Bool(*b)),
            (Kind::Enum, Value::String(s)) => Some(Val::Text(s.clone())),
            (Kind::Multi, Value::Array(a)) => a
                .iter()
                .map(|x| x.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>()
                .map(Val::List),
            _ => None,
        }
    }
}

/// A number as `JSON.stringify` writes it: a safe whole number as an integer (−0 as 0),
/// any other finite one as a float, the others as null.
pub fn number_json(x: f64) -> Value {
    if x.is_finite() && x.fract() == 0.0 && x.abs() <= 9007199254740991.0 {
        Value::from(x as i64)
    } else {
        serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
    }
}

/// A demonstration drawn by hand: its start `[row, col]` and its moves (0..3: N, S, E, W).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HandDemo {
    pub start: [usize; 2],
    pub actions: Vec<u8>,
}

/// The page's state, as codec.js holds it: the grid's cells row-major (0 free, 1 wall,
/// 2 pond), the destination and subgoals H as `[row, col]`, the hand-drawn
/// demonstrations, and every parameter of the table, in its order.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub width: usize,
    pub height: usize,
    pub cells: Vec<u8>,
    pub destination: [usize; 2],
    pub subgoals: Vec<[usize; 2]>,
    pub hand_demos: Vec<HandDemo>,
    /// The test goals picked on the grid (the transfer protocols' `tg`), `[row, col]`.
    pub test_goals: Vec<[usize; 2]>,
    /// The waypoint expert's cells, in order (the Waypoint tool's `wp`), `[row, col]`.
    pub waypoints: Vec<[usize; 2]>,
    pub params: Vec<Val>,
}

const CELL_CHARS: [char; 3] = ['.', '#', '~'];

impl State {
    /// The grid as ASCII rows (`#` wall, `~` pond, `.` free, `G` destination), as the
    /// page's requests carry it.
    pub fn ascii_rows(&self) -> Vec<String> {
        (0..self.height)
            .map(|r| {
                (0..self.width)
                    .map(|c| {
                        if [r, c] == self.destination {
                            'G'
                        } else {
                            CELL_CHARS[self.cells[r * self.width + c] as usize % 3]
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// A state for an ASCII map (`#` wall, `~` pond, `.` free, `G` the destination),
    /// `subgoals` H, no test goals or waypoints, and every parameter at its default.
    pub fn from_ascii(table: &Table, map: &str, subgoals: Vec<[usize; 2]>) -> crate::Result<State> {
        let grid = crate::grid::Grid::from_ascii(map)?;
        let (width, height) = (grid.width(), grid.height());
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
        let mut s = State {
            width,
            height,
            cells,
            destination: [d.row, d.col],
            subgoals,
            hand_demos: vec![],
            test_goals: vec![],
            waypoints: vec![],
            params: table.defaults(),
        };
        if let Some(i) = table.index("preset") {
            s.params[i] = Val::Text("custom".into());
        }
        Ok(s)
    }

    /// The value of the parameter named `name`.
    pub fn param<'a>(&'a self, table: &Table, name: &str) -> Option<&'a Val> {
        table.index(name).and_then(|i| self.params.get(i))
    }

    /// The state as JSON: `width`, `height`, `cells` (row-major codes), `map` (ASCII
    /// rows), `destination`, `subgoals`, `hand_demos` ({start, actions}), `test_goals`,
    /// `waypoints` and `params` (by name).
    pub fn to_json(&self, table: &Table) -> Value {
        let mut params = Map::new();
        for (p, v) in table.params.iter().zip(&self.params) {
            params.insert(p.name.clone(), v.to_json());
        }
        serde_json::json!({
            "width": self.width,
            "height": self.height,
            "cells": self.cells,
            "map": self.ascii_rows(),
            "destination": self.destination,
            "subgoals": self.subgoals,
            "hand_demos": self.hand_demos.iter().map(|d| serde_json::json!({"start": d.start, "actions": d.actions})).collect::<Vec<_>>(),
            "test_goals": self.test_goals,
            "waypoints": self.waypoints,
            "params": params,
        })
    }

    /// A state from its JSON form ([`State::to_json`]; `map` alone may stand for
    /// `cells`, `width`, `height` and `destination`; absent parameters take their
    /// defaults). Refusals name the key.
    pub fn from_json(table: &Table, v: &Value) -> Result<State, LinkError> {
        let e = |m: String| LinkError(m);
        let obj = v
            .as_object()
            .ok_or_else(|| e("a state must be a JSON object".into()))?;
        for k in obj.keys() {
            if ![
                "width",
                "height",
                "cells",
                "map",
                "destination",
                "subgoals",
                "hand_demos",
                "test_goals",
                "waypoints",
                "params",
            ]
            .contains(&k.as_str())
            {
                return Err(e(format!("unknown key {k:?} in the state; the keys are width, height, cells, map, destination, subgoals, hand_demos, test_goals, waypoints, params")));
            }
        }
        let pair = |x: &Value, what: &str| -> Result<[usize; 2], LinkError> {
            match x.as_array().map(|a| a.as_slice()) {
                Some([a, b]) => match (a.as_u64(), b.as_u64()) {
                    (Some(a), Some(b)) => Ok([a as usize, b as usize]),
                    _ => Err(e(format!(
                        "{what}: expected [row, col] of whole numbers ≥ 0, got {x}"
                    ))),
                },
                _ => Err(e(format!("{what}: expected [row, col], got {x}"))),
            }
        };
        let mut s = if let Some(map) = obj.get("map").filter(|_| !obj.contains_key("cells")) {
            let rows = map
                .as_array()
                .and_then(|a| {
                    a.iter()
                        .map(|r| r.as_str().map(str::to_string))
                        .collect::<Option<Vec<_>>>()
                })
                .ok_or_else(|| e("map: expected a list of ASCII rows".into()))?;
            State::from_ascii(table, &rows.join("\n"), vec![])
                .map_err(|x| e(format!("map: {}", x.message())))?
        } else {
            let dim = |k: &str| {
                obj.get(k)
                    .and_then(Value::as_u64)
                    .map(|x| x as usize)
                    .ok_or_else(|| e(format!("{k}: expected a whole number ≥ 0")))
            };
            let (width, height) = (dim("width")?, dim("height")?);
            let cells = obj
                .get("cells")
                .and_then(Value::as_array)
                .and_then(|a| {
                    a.iter()
                        .map(|c| c.as_u64().filter(|&c| c <= 2).map(|c| c as u8))
                        .collect::<Option<Vec<_>>>()
                })
                .ok_or_else(|| {
                    e("cells: expected a list of codes 0 (free), 1 (wall), 2 (pond)".into())
                })?;
            let destination = pair(
                obj.get("destination").unwrap_or(&Value::Null),
                "destination",
            )?;
            State {
                width,
                height,
                cells,
                destination,
                subgoals: vec![],
                hand_demos: vec![],
                test_goals: vec![],
                waypoints: vec![],
                params: table.defaults(),
            }
        };
        if let Some(d) = obj.get("destination") {
            s.destination = pair(d, "destination")?;
        }
        if let Some(list) = obj.get("subgoals") {
            let a = list
                .as_array()
                .ok_or_else(|| e("subgoals: expected a list of [row, col]".into()))?;
            s.subgoals = a
                .iter()
                .enumerate()
                .map(|(i, x)| pair(x, &format!("subgoals[{i}]")))
                .collect::<Result<_, _>>()?;
        }
        for (key, list) in [
            ("test_goals", &mut s.test_goals),
            ("waypoints", &mut s.waypoints),
        ] {
            if let Some(v) = obj.get(key) {
                let a = v
                    .as_array()
                    .ok_or_else(|| e(format!("{key}: expected a list of [row, col]")))?;
                *list = a
                    .iter()
                    .enumerate()
                    .map(|(i, x)| pair(x, &format!("{key}[{i}]")))
                    .collect::<Result<_, _>>()?;
            }
        }
        if let Some(list) = obj.get("hand_demos") {
            let a = list
                .as_array()
                .ok_or_else(|| e("hand_demos: expected a list of {start, actions}".into()))?;
            for (i, d) in a.iter().enumerate() {
                let start = pair(
                    d.get("start").unwrap_or(&Value::Null),
                    &format!("hand_demos[{i}].start"),
                )?;
                let actions = d
                    .get("actions")
                    .and_then(Value::as_array)
                    .and_then(|a| {
                        a.iter()
                            .map(|x| x.as_u64().filter(|&x| x < 4).map(|x| x as u8))
                            .collect::<Option<Vec<_>>>()
                    })
                    .ok_or_else(|| {
                        e(format!(
                            "hand_demos[{i}].actions: expected a list of moves 0..3 (N, S, E, W)"
                        ))
                    })?;
                s.hand_demos.push(HandDemo { start, actions });
            }
        }
        if let Some(ps) = obj.get("params") {
            let ps = ps
                .as_object()
                .ok_or_else(|| e("params: expected an object of parameters by name".into()))?;
            for (name, v) in ps {
                let i = table.index(name).ok_or_else(|| {
                    let names: Vec<&str> = table.params.iter().map(|p| p.name.as_str()).collect();
                    e(format!(
                        "params: unknown parameter {name:?}; the parameters are {}",
                        names.join(", ")
                    ))
                })?;
                let p = &table.params[i];
                let val = Val::from_json(p.kind, v).ok_or_else(|| {
                    e(format!(
                        "params.{name}: {v} is not a value of type {}",
                        p.kind.name()
                    ))
                })?;
                s.params[i] = check(p, &val).map_err(|m| e(format!("params.{name}: {m}")))?;
            }
        }
        // What a link would refuse, refused here too: a state that encodes must decode.
        let text = encode(table, &s)?;
        decode(table, &text)?.ok_or_else(|| e("the state is empty".into()))
    }
}

/// The fragment of a link as the page reads it (`location.hash`): from its first `#`
/// on, or the whole text when it has none (a bare fragment).
pub fn fragment_of(url: &str) -> &str {
    url.find('#').map_or(url, |i| &url[i..])
}
