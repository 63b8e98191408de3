#![cfg(not(target_arch = "wasm32"))]
//! The `schema` stage (issue 18 §1): its document, its agreement with the parameter
//! types (names, defaults, ranges), and the key tables of the docs generated from it.
//! `UPDATE_SCHEMA_DOCS=1 cargo test --test schema` rewrites the tables.
//!
//! (That every stage reads exactly the keys its schema describes is a unit test,
//! `api::schema::tests::every_stage_reads_exactly_the_described_keys`: it needs the
//! crate's record of the keys read.)

use options_playground::agents::AgentParams;
use options_playground::api::run;
use options_playground::demos::DemoParams;
use options_playground::mdp::Dynamics;
use options_playground::options::LearnParams;
use options_playground::plan::PlanParams;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{json, Map, Value};

fn schema() -> Value {
    serde_json::from_str(&run("schema", "{}").unwrap()).unwrap()
}

fn fields<'a>(doc: &'a Value, section: &str, name: &str) -> &'a Vec<Value> {
    doc[section][name]["fields"]
        .as_array()
        .unwrap_or_else(|| panic!("{section}.{name} has no fields"))
}

/// Whether `v` has shape `s` (objects by their type's fields, recursively).
fn conforms(doc: &Value, s: &Value, v: &Value) -> bool {
    let num = |x: &Value| x.as_f64();
    match s["kind"].as_str().unwrap() {
        "bool" => v.is_boolean(),
        "int" => v.as_u64().is_some_and(|x| {
            x as i128 >= s["min"].as_i64().unwrap() as i128 && x <= s["max"].as_u64().unwrap()
        }),
        "number" => num(v).is_some_and(|x| {
            let lo = match num(&s["min"]) {
                None => true,
                Some(m) if s["min_open"] == json!(true) => x > m,
                Some(m) => x >= m,
            };
            let hi = match num(&s["max"]) {
                None => true,
                Some(m) if s["max_open"] == json!(true) => x < m,
                Some(m) => x <= m,
            };
            lo && hi
        }),
        "text" => v.is_string(),
        "choice" => s["values"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["value"] == *v),
        "cell" => v
            .as_array()
            .is_some_and(|a| a.len() == 2 && a.iter().all(|x| x.is_i64())),
        "list" => v.as_array().is_some_and(|a| {
            s["max_len"].as_u64().is_none_or(|m| a.len() as u64 <= m)
                && a.iter().all(|x| conforms(doc, &s["of"], x))
        }),
        "object" => v.as_object().is_some_and(|m| {
            let fs = fields(doc, "types", s["type"].as_str().unwrap());
            m.keys().all(|k| fs.iter().any(|f| f["name"] == json!(k)))
                && fs.iter().all(|f| match m.get(f["name"].as_str().unwrap()) {
                    None => f["required"] == json!(false),
                    Some(x) => conforms(doc, &f["shape"], x),
                })
        }),
        "one_of" => s["shapes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|t| conforms(doc, t, v)),
        "any" => true,
        k => panic!("unknown kind {k}"),
    }
}

#[test]
fn the_schema_describes_every_stage_and_type_consistently() {
    let doc = schema();
    assert_eq!(doc["version"], json!(1));
    let stages: Vec<&str> = options_playground::api::stage_names();
    assert_eq!(doc["stage_order"], json!(stages));
    assert_eq!(doc["stages"].as_object().unwrap().len(), stages.len());
    let mut all = Vec::new();
    for (name, t) in doc["types"].as_object().unwrap() {
        assert!(!t["help"].as_str().unwrap().is_empty(), "{name}");
        all.extend(
            t["fields"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| (name.clone(), f)),
        );
    }
    for s in &stages {
        assert!(
            !doc["stages"][s]["help"].as_str().unwrap().is_empty(),
            "{s}"
        );
        all.extend(fields(&doc, "stages", s).iter().map(|f| (s.to_string(), f)));
    }
    for (owner, f) in all {
        let name = f["name"].as_str().unwrap();
        let help = f["help"].as_str().unwrap();
        // One plain sentence, shown as a tooltip; no pipes (the docs' tables).
        assert!(
            help.ends_with('.') && !help.contains('|') && help.len() < 200,
            "{owner}.{name}: {help:?}"
        );
        let mut keys: Vec<&String> = f.as_object().unwrap().keys().collect();
        keys.sort();
        assert_eq!(
            keys,
            ["default", "help", "name", "required", "shape"],
            "{owner}.{name}"
        );
        // A default fits its shape; a required key has none.
        if f["required"] == json!(true) {
            assert!(f["default"].is_null(), "{owner}.{name}");
        } else if !f["default"].is_null() {
            assert!(
                conforms(&doc, &f["shape"], &f["default"]),
                "{owner}.{name}: default {} does not fit {}",
                f["default"],
                f["shape"]
            );
        }
    }
    // Names are unique within each list.
    for section in ["types", "stages"] {
        for (n, t) in doc[section].as_object().unwrap() {
            let mut names: Vec<&str> = t["fields"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f["name"].as_str().unwrap())
                .collect();
            let len = names.len();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), len, "{section}.{n}");
        }
    }
}

/// The described fields of a type are its serde fields, in declaration order, with
/// its `Default`'s values.
fn same_fields<T: Serialize + Default>(doc: &Value, name: &str) {
    let Value::Object(d) = serde_json::to_value(T::default()).unwrap() else {
        panic!("{name} serialises to an object")
    };
    let fs = fields(doc, "types", name);
    // (An optional field left out of the serialised default, such as covering's
    // `laplacian`, is described with the default null.)
    let mut described: Vec<&str> = fs
        .iter()
        .filter(|f| !f["default"].is_null() || d.contains_key(f["name"].as_str().unwrap()))
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    described.sort();
    let serde: Vec<&str> = d.keys().map(|k| k.as_str()).collect();
    assert_eq!(described, serde, "{name}: described vs serde fields");
    for f in fs {
        assert_eq!(
            f["default"],
            d.get(f["name"].as_str().unwrap())
                .cloned()
                .unwrap_or(Value::Null),
            "{name}.{}",
            f["name"]
        );
        assert_eq!(
            f["required"],
            json!(false),
            "{name}: every field has a default"
        );
    }
}

#[test]
fn each_type_is_described_by_its_own_fields_and_defaults() {
    let doc = schema();
    same_fields::<AgentParams>(&doc, "AgentParams");
    same_fields::<DemoParams>(&doc, "DemoParams");
    same_fields::<LearnParams>(&doc, "LearnParams");
    same_fields::<PlanParams>(&doc, "PlanParams");
    same_fields::<Dynamics>(&doc, "Dynamics");
    same_fields::<options_playground::mdp::Rewards>(&doc, "Rewards");
    use options_playground::discover::{betweenness, covering, eigenoptions, DiscoverParams};
    same_fields::<DiscoverParams>(&doc, "DiscoverParams");
    same_fields::<betweenness::BetweennessParams>(&doc, "BetweennessParams");
    same_fields::<eigenoptions::EigenoptionsParams>(&doc, "EigenoptionsParams");
    same_fields::<covering::CoveringParams>(&doc, "CoveringParams");
    // goal_plan's default is LearnParams's own, not PlanParams's.
    let goal_plan = fields(&doc, "types", "LearnParams")
        .iter()
        .find(|f| f["name"] == "goal_plan")
        .unwrap();
    assert_eq!(goal_plan["default"]["tolerance"], json!(1e-8));
}

/// Values at and just past each end of every numeric field's range: the type's
/// `validate` accepts exactly those the schema's range holds.
fn ranges_agree<T: DeserializeOwned + Serialize + Default>(
    doc: &Value,
    name: &str,
    validate: impl Fn(&T) -> Result<(), options_playground::Error>,
) {
    let base = serde_json::to_value(T::default()).unwrap();
    let mut probed = 0;
    for f in fields(doc, "types", name) {
        let key = f["name"].as_str().unwrap();
        let s = &f["shape"];
        let probes: Vec<Value> = match s["kind"].as_str().unwrap() {
            "int" => {
                let (lo, hi) = (s["min"].as_i64().unwrap(), s["max"].as_u64().unwrap());
                let mut p = vec![json!(lo), json!(hi), json!(lo - 1)];
                if let Some(h) = hi.checked_add(1) {
                    p.push(json!(h));
                }
                p
            }
            "number" => {
                let mut p = vec![json!(1e300), json!(-1e300)];
                for end in ["min", "max"] {
                    if let Some(x) = s[end].as_f64() {
                        p.extend([x, x.next_up(), x.next_down()].map(|v| json!(v)));
                    }
                }
                p
            }
            _ => continue,
        };
        for v in probes {
            let mut m = base.clone();
            m[key] = v.clone();
            let accepted = serde_json::from_value::<T>(m.clone())
                .ok()
                .is_some_and(|t| validate(&t).is_ok());
            assert_eq!(
                accepted,
                conforms(doc, s, &v),
                "{name}.{key} = {v}: validate and schema disagree"
            );
            probed += 1;
        }
    }
    assert!(probed > 0, "{name}");
}

#[test]
fn validation_accepts_exactly_the_described_ranges() {
    let doc = schema();
    ranges_agree::<AgentParams>(&doc, "AgentParams", |t| t.validate());
    ranges_agree::<DemoParams>(&doc, "DemoParams", |t| t.validate());
    ranges_agree::<LearnParams>(&doc, "LearnParams", |t| t.validate());
    ranges_agree::<PlanParams>(&doc, "PlanParams", |t| t.validate());
    ranges_agree::<Dynamics>(&doc, "Dynamics", |t| t.validate());
    ranges_agree::<options_playground::mdp::Rewards>(&doc, "Rewards", |r| {
        Dynamics {
            rewards: *r,
            ..Default::default()
        }
        .validate()
    });
    use options_playground::discover::{betweenness, eigenoptions, DiscoverParams};
    ranges_agree::<DiscoverParams>(&doc, "DiscoverParams", |t| t.validate());
    ranges_agree::<betweenness::BetweennessParams>(&doc, "BetweennessParams", |t| t.validate());
    ranges_agree::<eigenoptions::EigenoptionsParams>(&doc, "EigenoptionsParams", |t| t.validate());
    // The dbscan stage's own check (in the clustering code) agrees with LearnParams's.
    use options_playground::options::dbscan::check_params;
    use options_playground::options::params::{EPS, MIN_POINTS};
    for eps in [0.0, -0.0, 5e-324, 1.0, 1e308, f64::INFINITY, f64::NAN, -1.0] {
        let a = check_params(eps, 2).map_err(|e| e.message());
        let b = EPS.check("eps", eps).map(|_| ()).map_err(|e| e.message());
        assert_eq!(a, b, "eps = {eps}");
    }
    for m in [0usize, 1, 2, u32::MAX as usize] {
        let a = check_params(3.0, m).map_err(|e| e.message());
        let b = MIN_POINTS
            .check_usize("min_points", m)
            .map(|_| ())
            .map_err(|e| e.message());
        assert_eq!(a, b, "min_points = {m}");
    }
}

#[test]
fn the_schema_stage_refuses_keys_and_is_served_by_the_command_line() {
    let err = run("schema", r#"{"stage": "plan"}"#).unwrap_err();
    assert_eq!(err.message(), "unknown key \"stage\" in the schema request");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_options-playground"))
        .args(["schema", "-"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .and_then(|mut c| {
            use std::io::Write;
            c.stdin.take().unwrap().write_all(b"{}")?;
            c.wait_with_output()
        })
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap().trim_end(),
        run("schema", "{}").unwrap()
    );
}

// ---- the issue-19 fixes that came with it ----

#[test]
fn seventeen_digit_doubles_parse_exactly() {
    // Below 1 by one ulp: accepted as γ < 1 (without float_roundtrip it read as 1).
    let out = run(
        "mdp",
        r#"{"preset": "open-room", "size": [3, 3], "dynamics": {"gamma": 0.9999999999999999}}"#,
    )
    .unwrap();
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["dynamics"]["gamma"].as_f64(), Some(1.0f64.next_down()));
    // Every double written by the stages reads back as itself.
    for x in [
        0.1f64,
        2.0 / 3.0,
        1e-300,
        0.30000000000000004,
        123456.78901234567,
    ] {
        let back: f64 = serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap();
        assert_eq!(back.to_bits(), x.to_bits(), "{x}");
    }
}

#[test]
fn seed_minus_zero_is_zero() {
    let with = |seed: &str| {
        run(
            "demos",
            &format!(r#"{{"preset": "four-rooms-pond", "seed": {seed}}}"#),
        )
    };
    assert_eq!(with("-0").unwrap(), with("0").unwrap());
    // Other floats are still refused, 0.0 included (an integer is asked for).
    for bad in ["0.0", "0.5", "-1", "1e300"] {
        let e = with(bad).unwrap_err().message();
        assert!(
            e.starts_with("parameter seed = ") && e.contains("must be an integer between 0"),
            "{bad}: {e}"
        );
    }
}

#[test]
fn cells_out_of_the_grid_are_named_by_their_place() {
    let world = r#""preset": "open-room", "size": [5, 5]"#;
    let cases = [
        (
            "mdp",
            format!(r#"{{{world}, "subgoals": [[1, 1], [2, 2], [9, 9]]}}"#),
            "subgoals[2]: cell (9,9) is outside the 5×5 grid",
        ),
        (
            "train",
            format!(r#"{{{world}, "set": {{"name": "x", "subgoals": [[-1, 0]]}}}}"#),
            "set.subgoals[0]: cell (-1,0) is outside the 5×5 grid",
        ),
        (
            "experiment",
            format!(r#"{{{world}, "sets": ["A", {{"name": "x", "subgoals": [[1, 1], [1, 5]]}}]}}"#),
            "sets[1].subgoals[1]: cell (1,5) is outside the 5×5 grid",
        ),
    ];
    for (stage, req, want) in cases {
        assert_eq!(run(stage, &req).unwrap_err().message(), want, "{req}");
    }
}

// ---- the docs' key tables ----

fn fmt_num(x: f64) -> String {
    let e = x.abs().log10().round() as i32;
    if x != 0.0 && x.abs() >= 1e6 && 10f64.powi(e) == x.abs() {
        format!("{}1e{e}", if x < 0.0 { "−" } else { "" })
    } else if x.fract() == 0.0 && x.abs() < 1e15 {
        format!("{}", x as i64).replace('-', "−")
    } else if x < 0.0 {
        format!("−{:?}", -x)
    } else {
        format!("{x:?}")
    }
}

fn type_of(s: &Value) -> String {
    match s["kind"].as_str().unwrap() {
        "bool" => "boolean".into(),
        "int" => "integer".into(),
        "number" => "number".into(),
        "text" | "choice" => "string".into(),
        "cell" => "[row, col]".into(),
        "list" => format!("[{}]", type_of(&s["of"])),
        "object" => format!("`{}`", s["type"].as_str().unwrap()),
        "one_of" => s["shapes"]
            .as_array()
            .unwrap()
            .iter()
            .map(type_of)
            .collect::<Vec<_>>()
            .join(" or "),
        _ => "any".into(),
    }
}

fn allowed(s: &Value) -> String {
    match s["kind"].as_str().unwrap() {
        "int" => {
            let (lo, hi) = (s["min"].as_i64().unwrap(), s["max"].as_u64().unwrap());
            if hi == u64::MAX || hi == u32::MAX as u64 {
                format!("≥ {lo}")
            } else {
                format!("{lo}..={hi}")
            }
        }
        "number" => {
            let end = |v: &Value, inf: &str| v.as_f64().map_or(inf.to_string(), fmt_num);
            format!(
                "{}{}, {}{}",
                if s["min_open"] == json!(true) {
                    "("
                } else {
                    "["
                },
                end(&s["min"], "−∞"),
                end(&s["max"], "∞"),
                if s["max_open"] == json!(true) {
                    ")"
                } else {
                    "]"
                },
            )
        }
        "choice" => s["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| format!("`{}`", c["value"]))
            .collect::<Vec<_>>()
            .join(", "),
        "list" => {
            let of = allowed(&s["of"]);
            let n = s["max_len"].as_u64();
            match (of.is_empty(), n) {
                (true, None) => String::new(),
                (true, Some(n)) => format!("at most {n}"),
                (false, None) if of.starts_with("each ") => of,
                (false, None) => format!("each {of}"),
                (false, Some(2)) => format!("{of} each"),
                (false, Some(n)) => format!("at most {n}, each {of}"),
            }
        }
        "one_of" => s["shapes"]
            .as_array()
            .unwrap()
            .iter()
            .map(allowed)
            .filter(|a| !a.is_empty())
            .collect::<Vec<_>>()
            .join("; "),
        _ => String::new(),
    }
}

/// The defaults of the type `name`, as an object.
fn type_defaults(doc: &Value, name: &str) -> Value {
    Value::Object(
        fields(doc, "types", name)
            .iter()
            .map(|f| {
                (
                    f["name"].as_str().unwrap().to_string(),
                    f["default"].clone(),
                )
            })
            .collect::<Map<_, _>>(),
    )
}

/// An object without its null fields (an optional field left out of a serialised
/// default is null in its type's description).
fn without_nulls(v: &Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.iter()
                .filter(|(_, x)| !x.is_null())
                .map(|(k, x)| (k.clone(), x.clone()))
                .collect(),
        ),
        _ => v.clone(),
    }
}

fn default_of(doc: &Value, f: &Value) -> String {
    let d = &f["default"];
    if f["required"] == json!(true) {
        "required".into()
    } else if d.is_null() {
        "—".into()
    } else if f["shape"]["kind"] == "object"
        && without_nulls(d)
            == without_nulls(&type_defaults(doc, f["shape"]["type"].as_str().unwrap()))
    {
        "its defaults".into()
    } else if let Some(x) = d.as_f64().filter(|_| d.is_number()) {
        fmt_num(x)
    } else {
        format!("`{d}`")
    }
}

fn meaning(f: &Value) -> String {
    let mut m = f["help"].as_str().unwrap().to_string();
    let choice = |s: &Value| s["kind"] == "choice";
    let s = &f["shape"];
    let values = if choice(s) {
        s["values"].as_array()
    } else if s["kind"] == "one_of" {
        s["shapes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| choice(t))
            .and_then(|t| t["values"].as_array())
    } else {
        None
    };
    for c in values.into_iter().flatten() {
        m.push_str(&format!(
            " `{}`: {}",
            c["value"].as_str().unwrap(),
            c["help"].as_str().unwrap()
        ));
    }
    m
}

/// The markdown table of `what`: a type name, `stage:NAME` (all its keys) or
/// `stage:NAME:own` (its keys besides the world's).
fn table(doc: &Value, what: &str) -> String {
    let parts: Vec<&str> = what.split(':').collect();
    let list: Vec<&Value> = match parts.as_slice() {
        [t] => fields(doc, "types", t).iter().collect(),
        ["stage", s] => fields(doc, "stages", s).iter().collect(),
        ["stage", s, "own"] => {
            let world = fields(doc, "stages", "mdp");
            fields(doc, "stages", s)
                .iter()
                .filter(|f| !world.contains(f))
                .collect()
        }
        _ => panic!("unknown table {what:?}"),
    };
    let mut out =
        String::from("| key | type | default | allowed | meaning |\n|---|---|---|---|---|\n");
    for f in list {
        let cells = [
            format!("`{}`", f["name"].as_str().unwrap()),
            type_of(&f["shape"]),
            default_of(doc, f),
            allowed(&f["shape"]),
            meaning(f),
        ];
        let row: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
        out.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    out
}

/// The generated tables each doc must hold.
const DOCS: &[(&str, &[&str])] = &[
    (
        "docs/api.md",
        &[
            "stage:mdp",
            "Dynamics",
            "Rewards",
            "PlanParams",
            "DemoParams",
            "Demonstration",
        ],
    ),
    (
        "docs/options.md",
        &[
            "LearnParams",
            "stage:dbscan",
            "stage:discover:own",
            "DiscoverParams",
            "DdParams",
            "BetweennessParams",
            "EigenoptionsParams",
            "CoveringParams",
            "ChangepointParams",
        ],
    ),
    (
        "docs/agents.md",
        &["stage:experiment:own", "AgentParams", "OptionSet"],
    ),
];

#[test]
fn the_docs_key_tables_are_generated_from_the_schema() {
    let doc = schema();
    let update = std::env::var("UPDATE_SCHEMA_DOCS").is_ok_and(|v| v == "1");
    let root = env!("CARGO_MANIFEST_DIR");
    for (file, want) in DOCS {
        let path = format!("{root}/{file}");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut out = String::new();
        let mut rest = text.as_str();
        let mut found = Vec::new();
        while let Some(i) = rest.find("<!-- schema:") {
            let open_end = i + rest[i..].find("-->").expect("marker closes") + 3;
            let what = rest[i + 12..open_end - 3].trim().to_string();
            let close = open_end
                + rest[open_end..]
                    .find("<!-- /schema -->")
                    .unwrap_or_else(|| panic!("{file}: {what} has no <!-- /schema -->"));
            let body = &rest[open_end..close];
            let fresh = format!("\n{}", table(&doc, &what));
            if !update {
                assert_eq!(
                    body, fresh,
                    "{file}: the {what} table differs from the schema; run UPDATE_SCHEMA_DOCS=1 cargo test --test schema"
                );
            }
            out.push_str(&rest[..open_end]);
            out.push_str(&fresh);
            rest = &rest[close..];
            found.push(what);
        }
        out.push_str(rest);
        assert_eq!(
            found,
            want.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            "{file}: its generated tables"
        );
        if update && out != text {
            std::fs::write(&path, out).unwrap();
        }
    }
}
