#![cfg(not(target_arch = "wasm32"))]
//! Issue 29 §1: the held-out transfer protocol. Checked against independent truths:
//! held-out on the training destination itself is the same-task run, bit for bit; a
//! set without options (A) on a held-out destination is the same-task run of the world
//! whose destination is there; the pooled results are the per-destination ones
//! averaged; slices merge to the whole; bad input is refused naming the key.

use options_playground::api::{self, learner_from, Request};
use options_playground::experiment::transfer::{test_goals, Protocol, TestGoalsSpec};
use options_playground::experiment::{Control, Experiment, Results, Runner};
use serde_json::{json, Value};

fn world(v: Value) -> api::World {
    let Value::Object(mut m) = v else {
        unreachable!()
    };
    api::World::take(&mut m).unwrap()
}

fn run(stage: &str, req: &Value) -> String {
    api::run(stage, &req.to_string()).unwrap_or_else(|e| panic!("{stage}: {}", e.message()))
}

fn refused(stage: &str, req: &Value) -> String {
    match api::run(stage, &req.to_string()) {
        Ok(out) => panic!("{stage} should be refused; gave {} bytes", out.len()),
        Err(e) => e.message(),
    }
}

/// A small experiment with a fixed set (H), sets rebuilt in every repetition (L, R,
/// A+L) and one without options (A).
fn base() -> Value {
    json!({
        "preset": "four-rooms-wall",
        "sets": ["A", "H", "L", "A+L", "R", "A+H"],
        "repetitions": 5,
        "agent": {"episodes": 25, "cap": 2000},
        "seed": 11,
    })
}

fn exp_of(w: &api::World, sets: &[&str], reps: u32, episodes: u32) -> Experiment {
    let mut exp = Experiment {
        sets: sets
            .iter()
            .map(|n| options_playground::agents::SetSpec::named(n).unwrap())
            .collect(),
        repetitions: reps,
        seed: w.seed,
        ..Experiment::default()
    };
    exp.agent.episodes = episodes;
    exp.agent.cap = 2000;
    exp
}

fn results(w: &api::World, exp: &Experiment) -> Results {
    let learner = learner_from(&Value::Null).unwrap();
    let runner = Runner::new(&w.mdp, &w.hand_subgoals, exp, Some(&*learner)).unwrap();
    let p = runner
        .run(0..exp.repetitions, 2, &Control::default())
        .unwrap();
    Results::from_partial(exp, &p, w.mdp.coords()).unwrap()
}

#[test]
fn held_out_on_the_training_destination_is_the_same_task_run_bit_for_bit() {
    let w = world(json!({"preset": "four-rooms-pond", "destination": [3, 8], "seed": 5}));
    let sets = ["A", "H", "L", "A+L", "R", "A+H"];
    let same = exp_of(&w, &sets, 5, 25);
    let mut held = same.clone();
    held.transfer.protocol = Protocol::HeldOut;
    let d = w.mdp.coord(w.mdp.destination());
    let spec = TestGoalsSpec::Cells(vec![(d.row as i64, d.col as i64)]);
    held.test_goals = test_goals(&w.grid, &w.mdp, &spec, w.seed, true).unwrap();
    let (a, b) = (results(&w, &same), results(&w, &held));
    assert_eq!(text(&a.sets), text(&b.sets), "pooled sets");
    assert_eq!(text(&a.comparisons), text(&b.comparisons));
    assert_eq!(b.goals.len(), 1);
    assert_eq!(
        text(&a.sets),
        text(&b.goals[0].sets),
        "the one destination's sets"
    );
    assert_eq!(b.goals[0].destination, [3, 8]);
    assert_eq!(b.runs, Some(5));
    // The request refuses the training destination as a test destination.
    let req = json!({"preset": "four-rooms-pond", "destination": [3, 8],
        "protocol": "held-out", "test_goals": [[3, 8]]});
    let m = refused("experiment", &req);
    assert!(
        m.contains("test_goals[0]") && m.contains("training destination"),
        "{m}"
    );
}

/// JSON text of a serializable value.
fn text<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap()
}

#[test]
fn a_set_without_options_on_a_held_out_destination_is_the_same_task_run_there() {
    // A has no options: held out on g it learns the task whose destination is g, with
    // the same agent stream, so it is the same-task run of the world moved to g.
    let mut req = base();
    req["sets"] = json!(["A", "L"]);
    req["protocol"] = json!("held-out");
    req["test_goals"] = json!([[11, 11], [1, 11]]);
    let held: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    for (j, g) in [[11, 11], [1, 11]].iter().enumerate() {
        let mut moved = base();
        moved["sets"] = json!(["A"]);
        moved["destination"] = json!(g);
        let same: Value = serde_json::from_str(&run("experiment", &moved)).unwrap();
        let mine = &held["goals"][j];
        assert_eq!(mine["destination"], json!(g));
        assert_eq!(mine["sets"][0]["mean"], same["sets"][0]["mean"], "{g:?}");
        assert_eq!(
            mine["sets"][0]["summary"]["intervals"]["reach"],
            same["sets"][0]["summary"]["intervals"]["reach"],
            "{g:?}"
        );
    }
    // Pooled: every (repetition, destination) pair, so the mean is the destinations'.
    let n = held["sets"][0]["mean"].as_array().unwrap().len();
    for s in 0..2 {
        for e in 0..n {
            let a = held["goals"][0]["sets"][s]["mean"][e].as_f64().unwrap();
            let b = held["goals"][1]["sets"][s]["mean"][e].as_f64().unwrap();
            let p = held["sets"][s]["mean"][e].as_f64().unwrap();
            assert!(
                (p - (a + b) / 2.0).abs() <= 1e-9 * p.max(1.0),
                "set {s} episode {e}"
            );
        }
    }
    assert_eq!(held["runs"], json!(10));
    // The summary table counts runs (its `(k/n)`).
    let table: Value =
        serde_json::from_str(&run("summary", &json!({"results": held.clone()}))).unwrap();
    assert_eq!(table["repetitions"], json!(10));
    assert_eq!(held["protocol"], json!("held-out"));
    // Same-task results say nothing of protocols (byte for byte as before).
    let same = run("experiment", &base());
    assert!(!same.contains("\"protocol\"") && !same.contains("\"goals\""));
}

#[test]
fn held_out_slices_split_any_way_merge_to_the_whole_experiment() {
    let mut req = base();
    req["protocol"] = json!("held-out");
    req["test_goals"] = json!({"draw": 3});
    let whole = run("experiment", &req);
    let v: Value = serde_json::from_str(&whole).unwrap();
    assert_eq!(v["goals"].as_array().unwrap().len(), 3);
    for split in [
        vec![(0, 5)],
        vec![(0, 1), (1, 3), (3, 5)],
        vec![(3, 5), (0, 2), (2, 3)],
    ] {
        let partials: Vec<Value> = split
            .iter()
            .map(|&(a, b)| {
                let mut r = req.clone();
                r["reps"] = json!([a, b]);
                serde_json::from_str(&run("experiment-slice", &r)).unwrap()
            })
            .collect();
        let mut m = req.clone();
        m["partials"] = Value::Array(partials.clone());
        assert_eq!(run("experiment-merge", &m), whole, "{split:?}");
        // A slice of another draw (another seed) is foreign; an edited one is caught.
        if split.len() == 3 {
            let mut other = req.clone();
            other["seed"] = json!(12);
            other["partials"] = Value::Array(partials.clone());
            assert!(api::run("experiment-merge", &other.to_string()).is_err());
            let mut bad = partials.clone();
            bad[0]["goals"][0]["sets"][0]["steps"][0] = json!(1);
            m["partials"] = Value::Array(bad);
            assert!(api::run("experiment-merge", &m.to_string()).is_err());
        }
    }
}

#[test]
fn the_draw_is_seeded_and_gives_distinct_open_cells_besides_the_destination() {
    let w = world(json!({"preset": "four-rooms-wall"}));
    let a = test_goals(&w.grid, &w.mdp, &TestGoalsSpec::Draw(8), 3, false).unwrap();
    let b = test_goals(&w.grid, &w.mdp, &TestGoalsSpec::Draw(8), 3, false).unwrap();
    let c = test_goals(&w.grid, &w.mdp, &TestGoalsSpec::Draw(8), 4, false).unwrap();
    let cells = |g: &[options_playground::experiment::transfer::TestGoal]| {
        g.iter().map(|g| g.cell).collect::<Vec<_>>()
    };
    assert_eq!(cells(&a), cells(&b));
    assert_ne!(cells(&a), cells(&c));
    let mut seen = cells(&a);
    seen.sort_by_key(|c| (c.row, c.col));
    seen.dedup();
    assert_eq!(seen.len(), 8);
    for g in &a {
        let s = w.mdp.state_at(g.cell).expect("open");
        assert_ne!(s, w.mdp.destination());
        assert_eq!(g.mdp.coord(g.mdp.destination()), g.cell);
    }
}

#[test]
fn bad_transfer_input_is_refused_naming_the_key() {
    let held = |goals: Value| {
        let mut r = base();
        r["protocol"] = json!("held-out");
        r["test_goals"] = goals;
        r
    };
    let cases: Vec<(Value, &[&str])> = vec![
        (held(json!([[11, 11], [0, 0]])), &["test_goals[1]", "wall"]),
        (held(json!([[13, 2]])), &["test_goals[0]", "outside"]),
        (held(json!([[-1, 2]])), &["test_goals[0]", "outside"]),
        (
            held(json!([[1, 1]])),
            &["test_goals[0]", "training destination"],
        ),
        (held(json!([[2, 2], [2, 2]])), &["test_goals[1]", "twice"]),
        (held(json!([])), &["test_goals", "1 to 64"]),
        (held(json!({"draw": 0})), &["test_goals.draw"]),
        (
            held(json!({"draw": 1000})),
            &["test_goals.draw", "must be 1 to 64"],
        ),
        (held(json!({"room": 2})), &["test_goals"]),
        (held(json!("corner")), &["test_goals"]),
        (held(Value::Null), &["held-out", "test_goals"]),
        (
            {
                let mut r = base();
                r["test_goals"] = json!([[2, 2]]);
                r
            },
            &["test_goals", "held-out"],
        ),
        (
            {
                let mut r = base();
                r["protocol"] = json!("transfer");
                r
            },
            &["protocol", "same-task", "held-out"],
        ),
    ];
    for (req, words) in &cases {
        let m = refused("experiment", req);
        for w in *words {
            assert!(m.contains(w), "{req}: {m:?} lacks {w:?}");
        }
    }
    // Unreachable: the right column is walled off from the destination (0,0).
    let mut r = json!({"map": ["G#.", "##."], "protocol": "held-out", "test_goals": [[0, 2]]});
    let m = refused("experiment", &r);
    assert!(
        m.contains("test_goals[0]") && m.contains("cannot be reached"),
        "{m}"
    );
    r["test_goals"] = json!({"draw": 1});
    let m = refused("experiment", &r);
    assert!(
        m.contains("test_goals.draw") && m.contains("must be 1 to 0"),
        "{m}"
    );
    // The slice and merge stages read the same keys.
    let mut s = held(json!([[0, 0]]));
    s["reps"] = json!([0, 1]);
    assert!(refused("experiment-slice", &s).contains("test_goals[0]"));
}

#[test]
fn the_work_estimate_counts_every_test_goal() {
    let w = world(json!({"preset": "four-rooms-wall"}));
    let same = exp_of(&w, &["A", "H"], 7, 30);
    let mut held = same.clone();
    held.transfer.protocol = Protocol::HeldOut;
    held.test_goals = test_goals(&w.grid, &w.mdp, &TestGoalsSpec::Draw(5), 0, false).unwrap();
    let (one, _) = same.least_work(&w.mdp).unwrap();
    let (five, parts) = held.least_work(&w.mdp).unwrap();
    assert_eq!(one, 7 * 2 * 30);
    assert_eq!(five, 5 * one);
    assert!(parts[0].contains("test goals"), "{parts:?}");
    // Refused up front: 10⁴ repetitions × 64 goals × 2 sets × 10⁵ episodes > 10¹¹,
    // where the same-task request (2·10⁹) is within the limit.
    let mut req = json!({"preset": "four-rooms-wall", "sets": ["A", "H"],
        "repetitions": 10000, "agent": {"episodes": 100000, "cap": 1}});
    req["protocol"] = json!("held-out");
    req["test_goals"] = json!({"draw": 64});
    let m = refused("experiment", &req);
    assert!(
        m.contains("repetitions × test goals × sets × agent.episodes") && m.contains("1.28e11"),
        "{m}"
    );
    let mut same = exp_of(&w, &["A", "H"], 10000, 100000);
    same.agent.cap = 1;
    assert!(same.check_work(&w.mdp).is_ok());
}

#[test]
fn a_switch_at_the_last_episode_is_the_same_task_run() {
    let same: Value = serde_json::from_str(&run("experiment", &base())).unwrap();
    let mut req = base();
    req["protocol"] = json!("switch");
    req["switch_episode"] = json!(25);
    req["switch_goal"] = json!([11, 11]);
    let mut sw: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    assert_eq!(sw["comparisons"], same["comparisons"]);
    for s in sw["sets"].as_array_mut().unwrap() {
        let m = s["summary"].as_object_mut().unwrap();
        // Before the switch is every episode; nothing comes after it.
        assert_eq!(m.remove("before_switch").unwrap(), m["all"]);
        assert!(!m.contains_key("after_switch"));
    }
    assert_eq!(sw["sets"], same["sets"]);
}

#[test]
fn after_a_switch_the_agent_learns_the_new_destination_from_its_old_q() {
    // A (no options) switched at episode 10 to g: its first 10 episodes are the
    // same-task run's; from the switch on it is scored on g (every episode ends
    // there: none is capped at the cap when it finds g), and its means before and
    // after are those of the curve's two parts.
    let mut req = base();
    req["sets"] = json!(["A", "A+L"]);
    req["protocol"] = json!("switch");
    req["switch_episode"] = json!(10);
    req["switch_goal"] = json!([11, 11]);
    let sw: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    let mut same_req = base();
    same_req["sets"] = json!(["A", "A+L"]);
    let same: Value = serde_json::from_str(&run("experiment", &same_req)).unwrap();
    for s in 0..2 {
        let (a, b) = (&sw["sets"][s]["mean"], &same["sets"][s]["mean"]);
        assert_eq!(a.as_array().unwrap()[..10], b.as_array().unwrap()[..10]);
        assert_ne!(a, b, "set {s}: the task changed at episode 10");
        let mean = |r: std::ops::Range<usize>| {
            let v: Vec<f64> = r.map(|e| a[e].as_f64().unwrap()).collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        let m = &sw["sets"][s]["summary"];
        assert!((m["before_switch"].as_f64().unwrap() - mean(0..10)).abs() < 1e-9);
        assert!((m["after_switch"].as_f64().unwrap() - mean(10..25)).abs() < 1e-9);
    }
    assert_eq!(sw["switch_goal"], json!([11, 11]));
    assert!(same.get("switch_goal").is_none());
    // The same request with the switch goal drawn: seeded, and the result names the
    // cell drawn.
    req["switch_goal"] = json!({"draw": 1});
    assert_eq!(run("experiment", &req), run("experiment", &req));
    let drawn: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    let g = &drawn["switch_goal"];
    assert!(
        g.as_array()
            .is_some_and(|c| c.len() == 2 && c.iter().all(Value::is_u64)),
        "{g}"
    );
}

#[test]
fn bad_switch_input_is_refused_naming_the_key() {
    let sw = |k: &str, v: Value| {
        let mut r = base();
        r["protocol"] = json!("switch");
        r["switch_goal"] = json!([11, 11]);
        r[k] = v;
        r
    };
    let cases: Vec<(Value, &[&str])> = vec![
        (
            sw("switch_episode", json!(26)),
            &["switch_episode", "at most agent.episodes = 25"],
        ),
        (sw("switch_goal", json!([0, 0])), &["switch_goal", "wall"]),
        (
            sw("switch_goal", json!([1, 1])),
            &["switch_goal", "training destination"],
        ),
        (
            sw("switch_goal", json!([5, 13])),
            &["switch_goal", "outside"],
        ),
        (
            sw("switch_goal", json!({"draw": 2})),
            &["switch_goal", "{\"draw\": 1}"],
        ),
        (
            sw("switch_goal", Value::Null),
            &["switch", "needs switch_goal"],
        ),
        (
            sw("test_goals", json!([[2, 2]])),
            &["test_goals", "held-out"],
        ),
        (
            {
                let mut r = base();
                r["switch_goal"] = json!([2, 2]);
                r
            },
            &["switch_goal", "protocol \"switch\" only"],
        ),
    ];
    for (req, words) in &cases {
        let m = refused("experiment", req);
        for w in *words {
            assert!(m.contains(w), "{req}: {m:?} lacks {w:?}");
        }
    }
    let r = json!({"map": ["G#.", "##."], "protocol": "switch", "switch_goal": [0, 2]});
    let m = refused("experiment", &r);
    assert!(
        m.contains("switch_goal") && m.contains("cannot be reached"),
        "{m}"
    );
}

#[test]
fn switch_slices_merge_to_the_whole_experiment() {
    let mut req = base();
    req["protocol"] = json!("switch");
    req["switch_episode"] = json!(12);
    req["switch_goal"] = json!({"draw": 1});
    let whole = run("experiment", &req);
    let partials: Vec<Value> = [(2, 5), (0, 2)]
        .iter()
        .map(|&(a, b)| {
            let mut r = req.clone();
            r["reps"] = json!([a, b]);
            serde_json::from_str(&run("experiment-slice", &r)).unwrap()
        })
        .collect();
    let mut m = req.clone();
    m["partials"] = Value::Array(partials);
    assert_eq!(run("experiment-merge", &m), whole);
}
