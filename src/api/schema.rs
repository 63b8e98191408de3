//! The `schema` stage: every stage's request keys and every parameter type, described
//! from the types themselves ([`crate::schema`]), with the stages from their registry
//! ([`super::STAGES`]) and the option sets and methods from theirs
//! ([`crate::agents::SETS`], [`crate::discover::METHODS`]). See `docs/api.md`.

use serde_json::{json, Map, Value};

use super::request::{request, Request};
use crate::agents::AgentParams;
use crate::demos::DemoParams;
use crate::error::Result;
use crate::grid::MAX_SIDE;
use crate::mdp::{Dynamics, Rewards};
use crate::options::KeptBank;
use crate::options::LearnParams;
use crate::plan::PlanParams;
use crate::schema::{described, obj, type_json};

/// The version of the schema document; raised when its form changes.
pub const VERSION: u32 = 1;

request! {
    /// A `schema` request: no keys.
    pub(super) struct SchemaRequest {}
}

/// The keys of `stage`'s request with their defaults, in the order the docs list
/// them; `None` for an unknown stage.
pub fn stage_fields(stage: &str) -> Option<Vec<crate::schema::Field>> {
    super::stage(stage).ok().map(|s| (s.fields)())
}

/// The `schema` stage.
pub(crate) fn schema_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    SchemaRequest::read(req, "schema")?;
    let mut types = Map::new();
    for (name, t) in [
        type_json::<AgentParams>(),
        type_json::<DemoParams>(),
        type_json::<LearnParams>(),
        type_json::<PlanParams>(),
        type_json::<Dynamics>(),
        type_json::<Rewards>(),
        type_json::<super::options::DemonstrationKeys>(),
        type_json::<super::experiment::OptionSetKeys>(),
        #[cfg(feature = "transfer")]
        type_json::<super::experiment::DrawKeys>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::diverse_density::DdParams>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::DiscoverParams>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::betweenness::BetweennessParams>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::eigenoptions::EigenoptionsParams>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::covering::CoveringParams>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::ddo::DdoParams>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::changepoint::ChangepointParams>(),
        #[cfg(feature = "discover")]
        type_json::<crate::discover::bpe::BpeParams>(),
    ] {
        types.insert(name.to_string(), t);
    }
    let mut stages = Map::new();
    for s in super::STAGES {
        stages.insert(s.name.to_string(), described(s.help, (s.fields)()));
    }
    // The actions, in the order requests number them, with their moves.
    let actions: Vec<Value> = crate::mdp::Action::ALL
        .iter()
        .map(|a| {
            let (dr, dc) = a.delta();
            json!({"name": a.letter().to_string(), "move": [dr, dc]})
        })
        .collect();
    Ok(obj(vec![
        ("version", Value::from(VERSION)),
        ("actions", Value::Array(actions)),
        ("presets", presets_json()),
        #[cfg(feature = "paper-setups")]
        ("paper_setups", super::paper::setups_json()),
        (
            "grid",
            json!({"min_side": crate::grid::MIN_SIDE, "max_side": MAX_SIDE}),
        ),
        ("sets", sets_json()),
        ("methods", methods_json()),
        ("stage_order", json!(super::stage_names())),
        ("types", Value::Object(types)),
        ("stages", Value::Object(stages)),
    ]))
}

/// The built-in worlds, in the order the page lists them: `{name, help}`.
fn presets_json() -> Value {
    Value::Array(
        crate::grid::PRESETS
            .iter()
            .map(|p| json!({"name": p.name, "help": p.help}))
            .collect(),
    )
}

/// The built-in option sets ([`crate::agents::SETS`]), in the order requests list
/// them: `{name, help, primitives, subgoals}` with `subgoals` one of none, hand,
/// learned, random, method, and `method` (the `discover` stage's name of it) for the
/// last.
fn sets_json() -> Value {
    use crate::agents::{Source, SETS};
    Value::Array(
        SETS.iter()
            .map(|set| {
                let (kind, method) = match set.source {
                    Source::None => ("none", None),
                    Source::Hand => ("hand", None),
                    Source::Learned => ("learned", None),
                    Source::Random => ("random", None),
                    Source::Method(m) => ("method", Some(m.row().name)),
                };
                let mut o = json!({
                    "name": set.name,
                    "help": set.help,
                    "primitives": set.primitives,
                    "subgoals": kind,
                });
                if let Some(m) = method {
                    o["method"] = json!(m);
                }
                o
            })
            .collect(),
    )
}

/// The `discover` stage's methods, in its order: `{name, label, help, set,
/// demonstrations}`, `set` the method's set without the primitives (null for
/// `subgoals`, which measures the request's own), `demonstrations` whether the method
/// reads demonstrations. From [`crate::discover::METHODS`].
fn methods_json() -> Value {
    #[cfg(feature = "discover")]
    {
        let (name, label, help) = super::discover::OWN_SUBGOALS;
        let mut methods: Vec<Value> = crate::discover::METHODS
            .iter()
            .map(|m| {
                json!({"name": m.name, "label": m.label, "help": m.help, "set": m.set, "demonstrations": m.per_repetition()})
            })
            .collect();
        methods.push(
            json!({"name": name, "label": label, "help": help, "set": null, "demonstrations": false}),
        );
        Value::Array(methods)
    }
    #[cfg(not(feature = "discover"))]
    Value::Array(Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::{run, stage_names, READ_KEYS};

    /// A request for `stage` with every described key at its default (or, where it
    /// has none, a value of the right kind), plus `over`, which makes the stage fail
    /// cheaply after it has read every key.
    fn request(stage: &str, over: Value) -> Value {
        let mut m = Map::new();
        for f in stage_fields(stage).unwrap() {
            let v = match (f.name, &f.default) {
                ("preset", _) => json!("four-rooms-wall"),
                ("set", _) => json!("A+L"),
                ("demonstrations", _) => json!([]),
                ("distances", _) => json!([[0.0]]),
                ("reps", _) => json!([0, 1]),
                ("partials", _) => json!([]),
                ("out_dir", _) if stage == "paper" => json!("unused"),
                (_, d) => d.clone(),
            };
            m.insert(f.name.to_string(), v);
        }
        if let Value::Object(o) = over {
            m.extend(o);
        }
        Value::Object(m)
    }

    /// Every stage reads exactly the keys the schema describes: each key it asks the
    /// request for is described, and each described key is asked for. (With every
    /// key at its default, the stage fails where `over` makes it fail: the defaults
    /// parse.)
    #[test]
    fn every_stage_reads_exactly_the_described_keys() {
        let cases: &[(&str, Value, Option<&str>)] = &[
            ("mdp", json!({}), None),
            ("plan", json!({}), None),
            ("demos", json!({}), None),
            (
                "segment",
                json!({}),
                Some("the demonstration list is empty"),
            ),
            ("dbscan", json!({}), None),
            (
                "learn-options",
                json!({"plan": null, "demos": null}),
                Some("the demonstration list is empty"),
            ),
            (
                "discover",
                json!({"method": "visits", "plan": null, "demos": null}),
                Some("the demonstration list is empty"),
            ),
            (
                "train",
                json!({"agent": {"episodes": 0}}),
                Some("agent.episodes = 0"),
            ),
            (
                "experiment",
                json!({"repetitions": 0}),
                Some("repetitions = 0"),
            ),
            (
                "experiment-slice",
                json!({"repetitions": 0}),
                Some("repetitions = 0"),
            ),
            (
                "experiment-merge",
                json!({"repetitions": 0}),
                Some("repetitions = 0"),
            ),
            (
                "paper-setups",
                json!({"change": 5}),
                Some("change must be an object"),
            ),
            ("paper-verdicts", json!({"outcomes": []}), None),
            (
                "summary",
                json!({"results": {"repetitions": 1, "sets": []}}),
                None,
            ),
            (
                "paper",
                json!({"change": 5}),
                Some("change must be an object"),
            ),
            ("schema", json!({}), None),
        ];
        assert_eq!(
            cases.iter().map(|c| c.0).collect::<Vec<_>>(),
            stage_names(),
            "a case per stage"
        );
        for (stage, over, fails) in cases {
            let req = request(stage, over.clone());
            READ_KEYS.with(|r| r.borrow_mut().clear());
            let out = run(stage, &req.to_string());
            match (fails, &out) {
                (None, Ok(_)) => {}
                (Some(want), Err(e)) if e.to_string().contains(want) => {}
                _ => panic!("{stage}: {:?} for {req}", out.map(|o| o.len())),
            }
            let mut read: Vec<String> = READ_KEYS.with(|r| r.borrow().clone());
            crate::sort::sort(&mut read);
            read.dedup();
            let mut described: Vec<String> = stage_fields(stage)
                .unwrap()
                .iter()
                .map(|f| f.name.to_string())
                .collect();
            crate::sort::sort(&mut described);
            assert_eq!(read, described, "{stage}: keys read vs described");
        }
    }

    /// The record above sees every key only if every stage removes its keys through
    /// `api::remove` (or `take`, `take_opt`, `take_seed`, which use it).
    #[test]
    fn stages_read_keys_only_through_the_recorded_remove() {
        for (file, text) in [
            ("train.rs", include_str!("train.rs")),
            ("experiment.rs", include_str!("experiment.rs")),
            ("paper.rs", include_str!("paper.rs")),
            ("files.rs", include_str!("files.rs")),
            ("options.rs", include_str!("options.rs")),
            ("world.rs", include_str!("world.rs")),
            ("discover.rs", include_str!("discover.rs")),
            ("claims.rs", include_str!("claims.rs")),
            ("table.rs", include_str!("table.rs")),
            ("request.rs", include_str!("request.rs")),
            ("mod.rs", include_str!("mod.rs")),
        ] {
            let direct = text.matches("req.remove(").count();
            let allowed = if file == "mod.rs" { 1 } else { 0 };
            assert_eq!(direct, allowed, "{file}: read keys with super::remove");
        }
    }

    #[test]
    fn the_choice_lists_are_the_accepted_names() {
        use super::super::paper::{READINGS, SCALES};
        fn names(c: &[(&'static str, &'static str)]) -> Vec<&'static str> {
            c.iter().map(|x| x.0).collect()
        }
        assert_eq!(
            names(crate::grid::PRESET_CHOICES),
            crate::grid::PRESET_NAMES.to_vec()
        );
        // Every preset has one row (the match lists every variant: a new one must be
        // added here, and then to PRESETS).
        use crate::grid::{Preset, PRESETS};
        for p in [
            Preset::FourRoomsWall,
            Preset::FourRoomsPond,
            Preset::OpenRoom,
            Preset::Maze,
        ] {
            match p {
                Preset::FourRoomsWall | Preset::FourRoomsPond | Preset::OpenRoom | Preset::Maze => {
                }
            }
            let rows: Vec<_> = PRESETS.iter().filter(|r| r.preset == p).collect();
            assert_eq!(rows.len(), 1, "{p:?}");
            assert_eq!(Preset::from_name(rows[0].name).unwrap(), p);
            assert!(p.grid(None, 0).is_ok(), "{p:?}");
        }
        assert_eq!(
            names(crate::agents::SET_CHOICES),
            crate::agents::SETS
                .iter()
                .map(|s| s.name)
                .collect::<Vec<_>>()
        );
        assert_eq!(
            names(crate::discover::INITIATIONS),
            ["precede", "reach"].to_vec()
        );
        assert_eq!(crate::discover::MAX_K, crate::agents::MAX_OPTIONS - 4);
        for (scale, _) in SCALES {
            let r = run("paper-setups", &json!({ "scale": scale }).to_string());
            assert!(r.is_ok(), "{scale}");
        }
        for (reading, _) in READINGS {
            let r = run("paper-setups", &json!({ "reading": reading }).to_string());
            assert!(r.is_ok(), "{reading}");
        }
        // The defaults are the first of each list, as the stage reads them.
        assert_eq!(
            run("paper-setups", "{}").unwrap(),
            run(
                "paper-setups",
                &json!({"scale": SCALES[0].0, "reading": READINGS[0].0}).to_string()
            )
            .unwrap()
        );
    }

    /// What the page reads instead of copies of its own: the presets, the grid's
    /// limits, the sets and the methods, each as the core defines them.
    #[test]
    fn the_schema_lists_presets_grid_sets_and_methods() {
        let doc: Value = serde_json::from_str(&run("schema", "{}").unwrap()).unwrap();
        let presets: Vec<&str> = doc["presets"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert_eq!(presets, crate::grid::PRESET_NAMES.to_vec());
        assert_eq!(doc["grid"], json!({"min_side": 2, "max_side": 128}));
        let sets = doc["sets"].as_array().unwrap();
        let want = crate::agents::SETS;
        assert_eq!(sets.len(), want.len());
        for (s, set) in sets.iter().zip(want) {
            assert_eq!(
                (s["name"].as_str(), s["help"].as_str()),
                (Some(set.name), Some(set.help))
            );
            let name = set.name;
            let spec = crate::agents::SetSpec::named(name).unwrap();
            assert_eq!(s["primitives"], json!(spec.primitives), "{name}");
            // A+X is X with the primitives: the same subgoals and method.
            if let Some(x) = name.strip_prefix("A+") {
                let alone = sets.iter().find(|t| t["name"] == json!(x)).unwrap();
                assert_eq!(s["subgoals"], alone["subgoals"], "{name}");
                assert_eq!(s.get("method"), alone.get("method"), "{name}");
            }
        }
        let by_name = |n: &str| sets.iter().find(|t| t["name"] == json!(n)).unwrap();
        assert_eq!(by_name("A")["subgoals"], "none");
        assert_eq!(by_name("H")["subgoals"], "hand");
        assert_eq!(by_name("L")["subgoals"], "learned");
        assert_eq!(by_name("R")["subgoals"], "random");
        #[cfg(feature = "discover")]
        {
            let methods = doc["methods"].as_array().unwrap();
            let names: Vec<&str> = methods
                .iter()
                .map(|m| m["name"].as_str().unwrap())
                .collect();
            let mut want: Vec<&str> = crate::discover::METHODS.iter().map(|m| m.name).collect();
            want.push("subgoals");
            assert_eq!(names, want);
            for (set, method, demos) in [
                ("V", "visits", true),
                ("DD", "diverse-density", true),
                ("B", "betweenness", false),
                ("E", "eigenoptions", false),
                ("C", "covering", false),
            ] {
                assert_eq!(by_name(set)["method"], json!(method));
                let m = methods.iter().find(|m| m["name"] == json!(method)).unwrap();
                assert_eq!(
                    (m["set"].as_str(), m["demonstrations"].as_bool()),
                    (Some(set), Some(demos))
                );
            }
            let own = methods.iter().find(|m| m["name"] == "subgoals").unwrap();
            assert!(own["set"].is_null());
            // Every set with a method names one the stage knows.
            for s in sets.iter().filter(|s| s["subgoals"] == "method") {
                assert!(names.contains(&s["method"].as_str().unwrap()), "{s}");
            }
        }
    }
}
