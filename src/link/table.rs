//! The page's table of parameters (a port of `www/schema.js`): every parameter a link
//! carries, declared once here as the page declares it (`PARAMS`: link key, name, the
//! request path it is sent at, type, label and the page's own choices), merged with the
//! core's `schema` stage for its range, default and choices, exactly as `pageSchema`
//! merges them. The cross test (`tests/node/link.mjs`) checks that this table equals the
//! page's, field for field, so the two declarations cannot drift apart.

use serde_json::{Map, Value};
use std::collections::BTreeMap;

use super::js;
use super::Val;

/// The link format this codec reads and writes.
pub const VERSION: u32 = 1;

/// A parameter's type, as `www/schema.js` names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Int,
    Float,
    Enum,
    Bool,
    Multi,
}

impl Kind {
    /// Every kind, in the order `www/schema.js` lists them.
    pub const ALL: [Kind; 5] = [Kind::Int, Kind::Float, Kind::Enum, Kind::Bool, Kind::Multi];

    /// The kind `www/schema.js` names `name`.
    pub fn named(name: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Kind::Int => "int",
            Kind::Float => "float",
            Kind::Enum => "enum",
            Kind::Bool => "bool",
            Kind::Multi => "multi",
        }
    }
}

/// One declaration of `PARAMS` in `www/schema.js` (only what the codec and the request
/// builder read; groups, slider steps and help stay the page's).
struct Decl {
    key: &'static str,
    name: &'static str,
    path: Option<&'static str>,
    or: &'static [&'static str],
    also: &'static [&'static str],
    send: bool,
    paper_own: bool,
    kind: Kind,
    label: &'static str,
    def: Option<DeclDefault>,
    page_default: bool,
    page_max: Option<f64>,
    /// The range of a parameter of the page alone (no core path to read it from).
    range: Option<(f64, f64)>,
    options: &'static [&'static str],
    /// The protocols whose requests carry the key (empty: every one).
    when: &'static [&'static str],
}

#[derive(Clone, Copy)]
enum DeclDefault {
    Num(f64),
    Bool(bool),
    Text(&'static str),
}

const MAX_SEED: f64 = 9007199254740991.0;

const fn d(key: &'static str, name: &'static str, kind: Kind, label: &'static str) -> Decl {
    Decl {
        key,
        name,
        path: None,
        or: &[],
        also: &[],
        send: true,
        paper_own: false,
        kind,
        label,
        def: None,
        page_default: false,
        page_max: None,
        range: None,
        options: &[],
        when: &[],
    }
}

impl Decl {
    const fn at(mut self, path: &'static str) -> Decl {
        self.path = Some(path);
        self
    }
    const fn max(mut self, m: f64) -> Decl {
        self.page_max = Some(m);
        self
    }
    const fn range(mut self, min: f64, max: f64) -> Decl {
        self.range = Some((min, max));
        self
    }
    const fn def(mut self, v: DeclDefault) -> Decl {
        self.def = Some(v);
        self
    }
    const fn own(mut self) -> Decl {
        self.paper_own = true;
        self
    }
}

use DeclDefault as D;
use Kind::*;

/// `PARAMS` of `www/schema.js`, in its order (the order a link writes its fields in).
/// A static table: data in the module, not code that builds it.
static DECLS: &[Decl] = &[
    d("p", "p_intended", Float, "P(intended move)").at("dynamics.p_intended"),
    d("ga", "gamma", Float, "Discount γ").at("dynamics.gamma"),
    d("rf", "r_free", Float, "Reward: free cell").at("dynamics.rewards.free"),
    d("rp", "r_pond", Float, "Reward: pond").at("dynamics.rewards.pond"),
    d("rd", "r_dest", Float, "Reward: destination").at("dynamics.rewards.destination"),
    d("pr", "preset", Enum, "Preset").def(D::Text("four-rooms-pond")),
    Decl {
        send: false,
        ..d("ms", "maze_seed", Int, "Maze seed")
            .at("maze_seed")
            .max(MAX_SEED)
    },
    d("s", "seed", Int, "Seed").at("seed").own().max(MAX_SEED),
    d("dn", "demo_count", Int, "Demonstrations")
        .at("demos.count")
        .max(100.0),
    d("dc", "demo_cap", Int, "Steps cap")
        .at("demos.cap")
        .max(10000.0),
    d("dt", "demo_ties", Enum, "Expert ties").at("demos.ties"),
    Decl {
        options: &["generated", "hand", "both"],
        ..d("du", "demo_use", Enum, "Options learn from").def(D::Text("generated"))
    },
    Decl {
        also: &["option_reward"],
        ..d("oc", "c", Float, "Option reward c").at("options.c")
    },
    d("ok", "consistency", Enum, "Consistency").at("options.consistency"),
    d("ot", "tie_break", Enum, "Tie-break").at("options.tie_break"),
    d("os", "set", Enum, "Cover").at("options.set"),
    d("ob", "exact_budget", Int, "Exact search budget")
        .at("options.exact_budget")
        .max(1_000_000.0),
    d("oe", "eps", Float, "DBSCAN eps").at("options.eps"),
    d("om", "min_points", Int, "DBSCAN min_points")
        .at("options.min_points")
        .max(1000.0),
    d("on", "noise", Enum, "Noise points").at("options.noise"),
    Decl {
        also: &["random_subgoals"],
        ..d("oK", "k", Int, "Top-k clusters")
            .at("options.k")
            .max(64.0)
    },
    d("ts", "sets", Multi, "Option sets").at("sets").own(),
    Decl {
        page_default: true,
        ..d("tr", "repetitions", Int, "Runs")
            .at("repetitions")
            .own()
            .def(D::Num(8.0))
    },
    Decl {
        page_default: true,
        ..d("te", "episodes", Int, "Episodes")
            .at("agent.episodes")
            .own()
            .def(D::Num(200.0))
    },
    d("ta", "alpha", Float, "Learning rate α").at("agent.alpha"),
    d("tx", "epsilon", Float, "Exploration ε").at("agent.epsilon"),
    d("tc", "cap", Int, "Steps cap / episode").at("agent.cap"),
    d("tm", "smdp", Bool, "SMDP update at option end").at("agent.smdp"),
    d("ti", "intra", Bool, "Intra-option learning").at("agent.intra"),
    d("tI", "interruption", Bool, "Interruption").at("agent.interruption"),
    d("tw", "window", Int, "Smoothing window")
        .at("window")
        .own()
        .max(500.0),
    Decl {
        when: &["held-out", "switch"],
        ..d("pt", "protocol", Enum, "Protocol").at("protocol").own()
    },
    Decl {
        options: &["picked", "drawn"],
        ..d("gf", "goals_from", Enum, "New goals").def(D::Text("picked"))
    },
    d("gk", "test_draw", Int, "Test goals drawn")
        .def(D::Num(8.0))
        .range(1.0, 64.0),
    Decl {
        page_default: true,
        when: &["switch"],
        ..d("se", "switch_episode", Int, "Switch at episode")
            .at("switch_episode")
            .own()
            .def(D::Num(100.0))
    },
    d("il", "level", Float, "CI level").at("level").own(),
    d("lv", "live", Bool, "Live").def(D::Bool(false)),
    d("lr", "live_runs", Int, "Live runs")
        .def(D::Num(32.0))
        .range(2.0, 64.0),
    Decl {
        or: &["k"],
        ..d("mk", "method_k", Int, "Methods' k").at("discover.k")
    },
    Decl {
        or: &["initiation"],
        ..d("mi", "method_initiation", Enum, "V's initiation set").at("discover.initiation")
    },
    d("mv", "method_view", Enum, "Method on the grid").def(D::Text("none")),
    d(
        "ps",
        "paper_switches",
        Bool,
        "Run them with this page's dynamics, demonstration, option and agent settings",
    )
    .def(D::Bool(false)),
    d("pm", "paper_methods", Bool, "Add the other methods' sets").def(D::Bool(false)),
    d("vh", "show_values", Bool, "Value heatmap").def(D::Bool(true)),
    d("va", "show_arrows", Bool, "Policy arrows").def(D::Bool(true)),
    d("vl", "log_scale", Bool, "Log scale").def(D::Bool(true)),
];

/// Field names the codec uses for the world; no parameter may take them.
pub const WORLD_FIELDS: [&str; 6] = ["g", "d", "h", "hd", "tg", "wp"];

/// The page's own option sets (`SHOWN_SETS`): L and A∪L fixed to the subgoals the
/// options card shows; name and whether the primitives come too.
pub const SHOWN_SETS: [(&str, bool); 2] = [("L shown", false), ("A+L shown", true)];

/// One parameter of the merged table.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub key: String,
    pub name: String,
    /// The request path it is sent at (none: the page's own, or the world's).
    pub path: Option<String>,
    pub or: Vec<String>,
    pub also: Vec<String>,
    /// False for a key that builds the world (the page sends the world as a map).
    pub send: bool,
    /// What the paper view keeps as its own with this page's settings.
    pub paper_own: bool,
    /// The protocols whose requests carry the key (empty: every one).
    pub when: Vec<String>,
    pub kind: Kind,
    pub label: String,
    pub def: Val,
    pub min: f64,
    pub max: f64,
    pub min_open: bool,
    pub max_open: bool,
    pub options: Vec<String>,
}

/// A set as the page lists it: the core's, with the shown sets after those that do not
/// come from a discovery method.
#[derive(Clone, Debug, PartialEq)]
pub struct SetInfo {
    pub name: String,
    pub primitives: bool,
    /// `none`, `hand`, `learned`, `random`, `method` (the core's) or `shown`.
    pub subgoals: String,
}

/// Sizes the codec checks before it allocates (`PAGE_LIMITS`, and the core's grid sides).
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    pub max_fragment: usize,
    pub max_subgoals: usize,
    /// Test goals a link may pick (the core's `MAX_TEST_GOALS`).
    pub max_test_goals: usize,
    /// Waypoints a link may give the expert (the core's `demos.waypoints` limit).
    pub max_waypoints: usize,
    pub max_hand_demos: usize,
    pub max_hand_steps: usize,
    pub max_seed: f64,
    pub min_side: usize,
    pub max_side: usize,
}

/// The page's table: what `pageSchema(schema)` returns, for the codec and the requests.
#[derive(Clone, Debug)]
pub struct Table {
    pub params: Vec<Param>,
    pub limits: Limits,
    /// (Δrow, Δcol) of N, S, E, W.
    pub moves: Vec<[i64; 2]>,
    pub sets: Vec<SetInfo>,
    /// The sets A∪(method), in the page's order.
    pub method_sets: Vec<String>,
    /// Stage → the dotted paths its request may have.
    pub stages: BTreeMap<String, Paths>,
}

/// The dotted paths a stage's request may have, in order.
#[derive(Clone, Debug, Default)]
pub struct Paths(Vec<String>);

impl Paths {
    /// Whether the stage describes `path`.
    pub fn contains(&self, path: &str) -> bool {
        self.0.iter().any(|p| p == path)
    }
}

/// `A+L` → `A∪L`, as the page writes a set's name.
pub fn set_label(name: &str) -> String {
    name.replace('+', "∪")
}

fn fields(v: &Value) -> &[Value] {
    v.get("fields")
        .and_then(Value::as_array)
        .map_or(&[], |a| a.as_slice())
}

/// `describedPaths`: every field of a stage and, inside each field whose shape is (or
/// may be) an object, that type's fields.
fn described(schema: &Value, fs: &[Value], prefix: &str, out: &mut BTreeMap<String, Value>) {
    for f in fs {
        let Some(name) = f.get("name").and_then(Value::as_str) else {
            continue;
        };
        let path = format!("{prefix}{name}");
        out.insert(path.clone(), f.clone());
        let shape = f.get("shape");
        let kind = shape.and_then(|s| s.get("kind")).and_then(Value::as_str);
        let obj = match kind {
            Some("object") => shape,
            Some("one_of") => shape
                .and_then(|s| s.get("shapes"))
                .and_then(Value::as_array)
                .and_then(|a| {
                    a.iter()
                        .find(|x| x.get("kind").and_then(Value::as_str) == Some("object"))
                }),
            _ => None,
        };
        if let Some(ty) = obj.and_then(|o| o.get("type")).and_then(Value::as_str) {
            let inner = schema
                .get("types")
                .and_then(|t| t.get(ty))
                .map(fields)
                .unwrap_or(&[]);
            described(schema, inner, &format!("{path}."), out);
        }
    }
}

fn num(v: Option<&Value>) -> Option<f64> {
    v.and_then(Value::as_f64)
}

impl Table {
    /// The table of the core this crate is (its own `schema` stage).
    pub fn core() -> crate::Result<Table> {
        // The stage's document itself, not its text read back: no second caller of
        // `api::run` (whose code the page's module would then hold twice).
        let schema = crate::api::schema::schema_stage(
            serde_json::Map::new(),
            &mut crate::api::KeptBank::new(),
        )?;
        Table::from_schema(&schema).map_err(crate::Error::InvalidRequest)
    }

    /// `pageSchema(schema)`: the declarations merged with a core's `schema` document.
    /// Fails as the page does when the core does not describe what the page needs.
    pub fn from_schema(schema: &Value) -> Result<Table, String> {
        let need = |ok: bool, what: &str| {
            if ok {
                Ok(())
            } else {
                Err(format!("the core's schema does not {what}"))
            }
        };
        let actions = schema
            .get("actions")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default();
        let moves: Vec<[i64; 2]> = actions
            .iter()
            .filter_map(|a| {
                let m = a.get("move")?.as_array()?;
                Some([m.first()?.as_i64()?, m.get(1)?.as_i64()?])
            })
            .collect();
        need(
            moves.len() == 4 && actions.len() == 4,
            "list the four actions' moves",
        )?;
        let grid = schema.get("grid");
        let min_side = grid.and_then(|g| g.get("min_side")).and_then(Value::as_u64);
        let max_side = grid.and_then(|g| g.get("max_side")).and_then(Value::as_u64);
        need(
            min_side.is_some() && max_side.is_some(),
            "give the grid's size limits",
        )?;
        let empty = Map::new();
        let st = schema
            .get("stages")
            .and_then(Value::as_object)
            .unwrap_or(&empty);
        let mut stages: BTreeMap<String, BTreeMap<String, Value>> = BTreeMap::new();
        for (name, s) in st {
            let mut out = BTreeMap::new();
            described(schema, fields(s), "", &mut out);
            stages.insert(name.clone(), out);
        }
        need(
            stages.contains_key("experiment-slice"),
            "describe the experiment-slice stage",
        )?;

        let core: Vec<(SetInfo, bool)> = schema
            .get("sets")
            .and_then(Value::as_array)
            .map(|a| a.as_slice())
            .unwrap_or(&[])
            .iter()
            .map(|s| {
                let sub = s
                    .get("subgoals")
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .to_string();
                let method = sub == "method";
                (
                    SetInfo {
                        name: s
                            .get("name")
                            .and_then(Value::as_str)
                            .unwrap_or("")
                            .to_string(),
                        primitives: s
                            .get("primitives")
                            .and_then(Value::as_bool)
                            .unwrap_or(false),
                        subgoals: sub,
                    },
                    method,
                )
            })
            .collect();
        let at = core.iter().position(|(_, m)| *m).unwrap_or(core.len());
        let mut sets: Vec<SetInfo> = core[..at].iter().map(|(s, _)| s.clone()).collect();
        sets.extend(SHOWN_SETS.iter().map(|(n, p)| SetInfo {
            name: n.to_string(),
            primitives: *p,
            subgoals: "shown".into(),
        }));
        sets.extend(core[at..].iter().map(|(s, _)| s.clone()));
        let methods = schema
            .get("methods")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default();
        let own = methods
            .iter()
            .any(|m| m.get("set").is_none_or(Value::is_null));
        let mut rows: Vec<String> = if own {
            vec!["H".into(), "L".into()]
        } else {
            vec![]
        };
        rows.extend(
            methods
                .iter()
                .filter_map(|m| m.get("set").and_then(Value::as_str).map(str::to_string)),
        );
        let method_sets: Vec<String> = sets
            .iter()
            .filter(|s| s.subgoals == "method" && s.primitives)
            .map(|s| s.name.clone())
            .collect();

        let names: Vec<String> = stages.keys().cloned().collect();
        let order_src: Vec<String> = schema
            .get("stage_order")
            .and_then(Value::as_array)
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or(names);
        let mut order = vec!["experiment-slice".to_string()];
        order.extend(
            order_src
                .into_iter()
                .filter(|x| x != "experiment-slice" && stages.contains_key(x)),
        );

        let presets: Vec<String> = schema
            .get("presets")
            .and_then(Value::as_array)
            .map(|a| {
                a.iter()
                    .filter_map(|p| p.get("name")?.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default();

        let mut missing = Vec::new();
        let mut params = Vec::new();
        for p in DECLS {
            let mut q = Param {
                key: p.key.into(),
                name: p.name.into(),
                path: p.path.map(str::to_string),
                or: p.or.iter().map(|s| s.to_string()).collect(),
                also: p.also.iter().map(|s| s.to_string()).collect(),
                send: p.send,
                paper_own: p.paper_own,
                when: p.when.iter().map(|s| s.to_string()).collect(),
                kind: p.kind,
                label: p.label.into(),
                def: match p.def {
                    Some(D::Num(x)) => Val::Num(x),
                    Some(D::Bool(b)) => Val::Bool(b),
                    Some(D::Text(t)) => Val::Text(t.into()),
                    None => Val::Undefined,
                },
                min: f64::NAN,
                max: f64::NAN,
                min_open: false,
                max_open: false,
                options: p.options.iter().map(|s| s.to_string()).collect(),
            };
            if let Some(path) = p.path {
                let keys: Vec<&str> = std::iter::once(path).chain(p.or.iter().copied()).collect();
                let f = order
                    .iter()
                    .find_map(|st| keys.iter().find_map(|k| stages[st].get(*k)));
                let Some(f) = f else {
                    missing.push(path.to_string());
                    continue;
                };
                merge(&mut q, p, f);
            }
            if let Some((min, max)) = p.range {
                (q.min, q.max) = (min, max);
            }
            match p.name {
                "preset" => {
                    q.options = presets
                        .iter()
                        .cloned()
                        .chain(["custom".to_string()])
                        .collect()
                }
                "sets" => q.options = sets.iter().map(|s| s.name.clone()).collect(),
                "method_view" => {
                    q.options = std::iter::once("none".to_string())
                        .chain(rows.iter().cloned())
                        .collect()
                }
                "paper_methods" => {
                    let list: Vec<String> = method_sets.iter().map(|s| set_label(s)).collect();
                    q.label = format!("{} ({})", p.label, list.join(", "));
                }
                _ => {}
            }
            if let (Kind::Multi, Val::List(def)) = (q.kind, &q.def) {
                q.def = Val::List(
                    q.options
                        .iter()
                        .filter(|x| def.contains(x))
                        .cloned()
                        .collect(),
                );
            }
            params.push(q);
        }
        need(
            missing.is_empty(),
            &format!("describe {}", missing.join(", ")),
        )?;
        for p in &params {
            if let Err(e) = check(p, &p.def) {
                return Err(format!(
                    "the page's default for {} is not among the core's: {e}",
                    p.name
                ));
            }
        }
        Ok(Table {
            params,
            limits: Limits {
                max_fragment: 32768,
                max_subgoals: 256,
                max_test_goals: 64,
                max_waypoints: crate::demos::MAX_WAYPOINTS,
                max_hand_demos: 32,
                max_hand_steps: 4096,
                max_seed: MAX_SEED,
                min_side: min_side.unwrap_or(0) as usize,
                max_side: max_side.unwrap_or(0) as usize,
            },
            moves,
            sets,
            method_sets,
            stages: stages
                .into_iter()
                .map(|(k, v)| (k, Paths(v.into_keys().collect())))
                .collect(),
        })
    }

    /// The parameter of link key `key`.
    pub fn by_key(&self, key: &str) -> Option<(usize, &Param)> {
        self.params.iter().enumerate().find(|(_, p)| p.key == key)
    }

    /// The index of the parameter named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }

    /// Every parameter at its default, in table order.
    pub fn defaults(&self) -> Vec<Val> {
        self.params.iter().map(|p| p.def.clone()).collect()
    }

    /// The table as JSON, for the cross test to compare with the page's.
    pub fn to_json(&self) -> Value {
        let params: Vec<Value> = self
            .params
            .iter()
            .map(|p| {
                let mut m = Map::new();
                m.insert("key".into(), p.key.clone().into());
                m.insert("name".into(), p.name.clone().into());
                m.insert("type".into(), p.kind.name().into());
                m.insert("label".into(), p.label.clone().into());
                m.insert("def".into(), p.def.to_json());
                if let Some(path) = &p.path {
                    m.insert("path".into(), path.clone().into());
                }
                if !p.or.is_empty() {
                    m.insert("or".into(), p.or.clone().into());
                }
                if !p.also.is_empty() {
                    m.insert("also".into(), p.also.clone().into());
                }
                if !p.send {
                    m.insert("send".into(), false.into());
                }
                if p.paper_own {
                    m.insert("paperOwn".into(), true.into());
                }
                if matches!(p.kind, Kind::Int | Kind::Float) && !p.min.is_nan() {
                    m.insert("min".into(), super::number_json(p.min));
                    m.insert("max".into(), super::number_json(p.max));
                }
                if p.kind == Kind::Float && !p.min.is_nan() {
                    m.insert("minOpen".into(), p.min_open.into());
                    m.insert("maxOpen".into(), p.max_open.into());
                }
                if matches!(p.kind, Kind::Enum | Kind::Multi) {
                    m.insert("options".into(), p.options.clone().into());
                }
                Value::Object(m)
            })
            .collect();
        let l = &self.limits;
        serde_json::json!({
            "params": params,
            "limits": {"maxFragment": l.max_fragment, "maxSubgoals": l.max_subgoals, "maxTestGoals": l.max_test_goals, "maxWaypoints": l.max_waypoints,
                "maxHandDemos": l.max_hand_demos, "maxHandSteps": l.max_hand_steps,
                "maxSeed": l.max_seed as u64, "minSide": l.min_side, "maxSide": l.max_side},
            "moves": self.moves,
            "methodSets": self.method_sets,
        })
    }
}

/// `merged(p, f)`: the range, choices and default of a declaration from its core field.
fn merge(q: &mut Param, p: &Decl, f: &Value) {
    let shape = f.get("shape");
    let kind_of = |s: &Value| s.get("kind").and_then(Value::as_str).map(str::to_string);
    let sh = match shape.and_then(kind_of).as_deref() {
        Some("one_of") => shape
            .and_then(|s| s.get("shapes"))
            .and_then(Value::as_array)
            .and_then(|a| {
                a.iter().find(|x| {
                    matches!(
                        kind_of(x).as_deref(),
                        Some("int" | "number" | "choice" | "bool")
                    )
                })
            }),
        _ => shape,
    };
    let kind = sh.and_then(kind_of);
    match (kind.as_deref(), p.kind) {
        (Some("int"), Kind::Int) => {
            let sh = sh.expect("a shape");
            q.min = num(sh.get("min").filter(|v| !v.is_null())).unwrap_or(0.0);
            let max = num(sh.get("max").filter(|v| !v.is_null())).unwrap_or(MAX_SEED);
            q.max = max.min(p.page_max.unwrap_or(f64::INFINITY));
        }
        (Some("number"), Kind::Float) => {
            let sh = sh.expect("a shape");
            let min = num(sh.get("min").filter(|v| !v.is_null()));
            let max = num(sh.get("max").filter(|v| !v.is_null()));
            let flag = |k: &str| sh.get(k).and_then(Value::as_bool).unwrap_or(false);
            q.min = min.unwrap_or(-f64::MAX);
            q.min_open = min.is_some() && flag("min_open");
            q.max = max.unwrap_or(f64::MAX);
            q.max_open = max.is_some() && flag("max_open");
        }
        (Some("choice"), Kind::Enum) => {
            q.options = sh
                .and_then(|s| s.get("values"))
                .and_then(Value::as_array)
                .map(|a| {
                    a.iter()
                        .filter_map(|x| x.get("value")?.as_str().map(str::to_string))
                        .collect()
                })
                .unwrap_or_default();
        }
        _ => {}
    }
    let def = f.get("default");
    match def {
        Some(Value::Number(n)) if !p.page_default => {
            q.def = Val::Num(n.as_f64().unwrap_or(f64::NAN))
        }
        Some(Value::Bool(b)) if !p.page_default => q.def = Val::Bool(*b),
        Some(Value::String(s)) if !p.page_default => q.def = Val::Text(s.clone()),
        _ => {}
    }
    if let (Kind::Multi, Some(Value::Array(a))) = (p.kind, def) {
        if a.iter().all(Value::is_string) {
            q.def = Val::List(
                a.iter()
                    .filter_map(|x| x.as_str().map(str::to_string))
                    .collect(),
            );
        }
    }
}

/// `allowedText(p)`: what a parameter allows, in the page's words.
pub fn allowed_text(p: &Param) -> String {
    let n = |x: f64| {
        if x.abs() >= 1e6 {
            js::to_exponential0(x).replace("e+", "e")
        } else {
            js::number(super::codec::number(&js::to_precision(x, 6)))
        }
    };
    match p.kind {
        Kind::Int => format!("a whole number from {} to {}", n(p.min), n(p.max)),
        Kind::Float => {
            let (a, b) = (n(p.min), n(p.max));
            if p.max == f64::MAX {
                return if p.min == -f64::MAX {
                    "a finite number".into()
                } else {
                    format!(
                        "a number {} {a}",
                        if p.min_open { "above" } else { "of at least" }
                    )
                };
            }
            match (p.min_open, p.max_open) {
                (true, true) => format!("a number between {a} and {b}, both excluded"),
                (true, false) => format!("a number above {a}, up to {b}"),
                (false, true) => format!("a number from {a} to just below {b}"),
                _ => format!("a number from {a} to {b}"),
            }
        }
        Kind::Enum => format!("one of {}", p.options.join(", ")),
        Kind::Bool => "on or off".into(),
        Kind::Multi => {
            let l: Vec<String> = p.options.iter().map(|s| set_label(s)).collect();
            format!("one or more of {}", l.join(", "))
        }
    }
}

/// `checkParam(p, v)`: the value normalised (a list in the table's order), or the page's
/// message for it.
pub fn check(p: &Param, v: &Val) -> Result<Val, String> {
    let whole = match v {
        Val::Num(x) if x.is_nan() => "nothing".to_string(),
        Val::List(l) if l.is_empty() => "none".into(),
        Val::List(l) => l.join(", "),
        other => other.json_text(),
    };
    let typed = if js::length(&whole) > 60 {
        format!("{}…", js::Units::of(&whole).head(57).text())
    } else {
        whole
    };
    let empty_list = matches!(v, Val::List(l) if l.is_empty());
    let bad = || {
        let tail = if p.kind == Kind::Multi && empty_list {
            String::new()
        } else {
            format!(" (it is {typed})")
        };
        format!("{} must be {}{tail}", p.label, allowed_text(p))
    };
    match (p.kind, v) {
        (Kind::Int, Val::Num(x)) => {
            let safe = x.is_finite() && x.fract() == 0.0 && x.abs() <= MAX_SEED;
            if !safe || *x < p.min || *x > p.max {
                return Err(bad());
            }
            Ok(v.clone())
        }
        (Kind::Float, Val::Num(x)) => {
            if !x.is_finite()
                || *x < p.min
                || *x > p.max
                || (p.min_open && *x == p.min)
                || (p.max_open && *x == p.max)
            {
                return Err(bad());
            }
            Ok(v.clone())
        }
        (Kind::Enum, Val::Text(t)) if p.options.contains(t) => Ok(v.clone()),
        (Kind::Bool, Val::Bool(_)) => Ok(v.clone()),
        // None ticked: the one thing to do, not the list of everything allowed.
        (Kind::Multi, Val::List(l)) if l.is_empty() => {
            Err(format!("{}: tick at least one", p.label))
        }
        (Kind::Multi, Val::List(l)) => {
            // (No set or sort: the page's module holds one sort, src/sort.rs.)
            let repeated = l.iter().enumerate().any(|(i, x)| l[..i].contains(x));
            if l.iter().any(|x| !p.options.contains(x)) || repeated {
                return Err(bad());
            }
            Ok(Val::List(
                p.options
                    .iter()
                    .filter(|x| l.contains(x))
                    .cloned()
                    .collect(),
            ))
        }
        _ => Err(bad()),
    }
}
