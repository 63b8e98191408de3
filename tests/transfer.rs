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
    held.test_goals = test_goals(&w.grid, &w.mdp, &w.hand_subgoals, &spec, w.seed, true).unwrap();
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

/// A goal switch at episode 10 to the training destination itself is no switch: the
/// agent keeps its Q and its stream across it (decisions row 95), so every set's curve
/// is the same-task run's bit for bit — the fixed sets (A, H, A+H) and those rebuilt in
/// every repetition (L, R, A+L) alike.
#[test]
fn a_switch_to_the_training_destination_is_the_same_task_run_bit_for_bit() {
    let w = world(json!({"preset": "four-rooms-pond", "destination": [3, 8], "seed": 5}));
    let sets = ["A", "H", "L", "A+L", "R", "A+H"];
    let same = exp_of(&w, &sets, 5, 25);
    let mut sw = same.clone();
    sw.transfer.protocol = Protocol::Switch;
    sw.transfer.switch_episode = 10;
    let d = w.mdp.coord(w.mdp.destination());
    let spec = TestGoalsSpec::Cells(vec![(d.row as i64, d.col as i64)]);
    sw.test_goals = test_goals(&w.grid, &w.mdp, &w.hand_subgoals, &spec, w.seed, true).unwrap();
    let (a, b) = (results(&w, &same), results(&w, &sw));
    for (x, y) in a.sets.iter().zip(&b.sets) {
        assert_eq!(x.mean, y.mean, "{}", x.name);
        assert_eq!(text(&x.per_run), text(&y.per_run), "{}", x.name);
    }
    assert_eq!(text(&a.comparisons), text(&b.comparisons));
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
    let a = test_goals(
        &w.grid,
        &w.mdp,
        &w.hand_subgoals,
        &TestGoalsSpec::Draw(8),
        3,
        false,
    )
    .unwrap();
    let b = test_goals(
        &w.grid,
        &w.mdp,
        &w.hand_subgoals,
        &TestGoalsSpec::Draw(8),
        3,
        false,
    )
    .unwrap();
    let c = test_goals(
        &w.grid,
        &w.mdp,
        &w.hand_subgoals,
        &TestGoalsSpec::Draw(8),
        4,
        false,
    )
    .unwrap();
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
        (held(json!({"room": 9})), &["test_goals.room", "0 to 3"]),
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
    held.test_goals = test_goals(
        &w.grid,
        &w.mdp,
        &w.hand_subgoals,
        &TestGoalsSpec::Draw(5),
        0,
        false,
    )
    .unwrap();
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

/// The rooms of the four-rooms wall world, counted by hand from
/// tests/data/four-rooms.txt: with the hallways (3,6), (6,2), (7,9) and (10,6) taken
/// out, the north-west room is rows 1–5 × columns 1–5, the north-east rows 1–6 × 7–11,
/// the south-west rows 7–11 × 1–5 and the south-east rows 8–11 × 7–11, numbered by
/// their first cell in reading order.
#[test]
fn rooms_are_the_parts_between_the_hallways() {
    use options_playground::experiment::transfer::rooms;
    let w = world(json!({"preset": "four-rooms-wall"}));
    let r = rooms(&w.grid, &w.mdp, &w.hand_subgoals);
    let boxes = [
        ((1, 5), (1, 5)),
        ((1, 6), (7, 11)),
        ((7, 11), (1, 5)),
        ((8, 11), (7, 11)),
    ];
    assert_eq!(r.len(), 4);
    for (room, ((r0, r1), (c0, c1))) in r.iter().zip(boxes) {
        let mut want: Vec<(usize, usize)> = (r0..=r1)
            .flat_map(|a| (c0..=c1).map(move |b| (a, b)))
            .collect();
        want.sort();
        let mut got: Vec<(usize, usize)> = room
            .iter()
            .map(|&s| {
                let c = w.mdp.coord(s);
                (c.row, c.col)
            })
            .collect();
        got.sort();
        assert_eq!(got, want);
    }
    // A world without hallways is one room; the pond world's ponds are in none.
    let open = world(json!({"preset": "open-room"}));
    assert_eq!(rooms(&open.grid, &open.mdp, &open.hand_subgoals).len(), 1);
    let pond = world(json!({"preset": "four-rooms-pond"}));
    let pr = rooms(&pond.grid, &pond.mdp, &pond.hand_subgoals);
    assert_eq!(
        pr.iter().map(Vec::len).collect::<Vec<_>>(),
        vec![25, 30, 25, 20]
    );
}

#[test]
fn a_room_gives_its_cells_as_test_destinations() {
    let mut req = base();
    req["protocol"] = json!("held-out");
    req["repetitions"] = json!(1);
    req["agent"] = json!({"episodes": 2, "cap": 200});
    req["sets"] = json!(["A"]);
    // The south-east room: all 20 cells, in reading order.
    req["test_goals"] = json!({"room": 3});
    let r: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    let got: Vec<Value> = r["goals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["destination"].clone())
        .collect();
    let want: Vec<Value> = (8..=11)
        .flat_map(|a| (7..=11).map(move |b| json!([a, b])))
        .collect();
    assert_eq!(got, want);
    // Drawn from a room: k of its cells; "other" never the destination's room.
    req["test_goals"] = json!({"room": 1, "draw": 3});
    let r: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    for g in r["goals"].as_array().unwrap() {
        let (a, b) = (
            g["destination"][0].as_u64().unwrap(),
            g["destination"][1].as_u64().unwrap(),
        );
        assert!((1..=6).contains(&a) && (7..=11).contains(&b), "{g}");
    }
    let mut sw = base();
    sw["protocol"] = json!("switch");
    sw["switch_episode"] = json!(1);
    sw["repetitions"] = json!(1);
    sw["agent"] = json!({"episodes": 2, "cap": 200});
    sw["sets"] = json!(["A"]);
    for seed in 0..20 {
        sw["seed"] = json!(seed);
        sw["switch_goal"] = json!({"room": "other", "draw": 1});
        let r: Value = serde_json::from_str(&run("experiment", &sw)).unwrap();
        let g = &r["switch_goal"];
        let (a, b) = (g[0].as_u64().unwrap(), g[1].as_u64().unwrap());
        // The destination (1,1) is in the north-west room, rows 1–5 × columns 1–5.
        assert!(!(a <= 5 && b <= 5), "seed {seed}: {g}");
    }
}

#[test]
fn bad_rooms_are_refused_naming_the_key() {
    let mut req = base();
    req["protocol"] = json!("held-out");
    let cases: Vec<(Value, &[&str])> = vec![
        (
            json!({"room": 4}),
            &["test_goals.room", "0 to 3", "3 from (8,7)"],
        ),
        (json!({"room": -1}), &["room must be a room's number"]),
        (
            json!({"room": 1, "draw": 0}),
            &["test_goals.draw", "1 to 30"],
        ),
        (
            json!({"room": 1, "draw": 31}),
            &["test_goals.draw", "1 to 30"],
        ),
        (json!({"room": 1, "color": 2}), &["test_goals must be"]),
    ];
    for (v, words) in cases {
        req["test_goals"] = v.clone();
        let e = refused("experiment", &req);
        for w in words {
            assert!(e.contains(w), "{v}: {e}");
        }
    }
    // A room larger than the limit must be drawn from.
    let mut big = json!({"preset": "open-room", "size": [12, 12], "sets": ["A"], "protocol": "held-out",
        "test_goals": {"room": 0}, "repetitions": 1, "agent": {"episodes": 1}});
    let e = refused("experiment", &big);
    assert!(
        e.contains("test_goals.room") && e.contains("draw some of them"),
        "{e}"
    );
    big["test_goals"] = json!({"room": 0, "draw": 2});
    run("experiment", &big);
    let mut sw = base();
    sw["protocol"] = json!("switch");
    sw["switch_goal"] = json!({"room": 2});
    let e = refused("experiment", &sw);
    assert!(e.contains("switch_goal must be"), "{e}");
}

/// Row 92: the runs of one repetition share its demonstrations and options, so the
/// pooled held-out intervals resample repetitions (each with all its test destinations'
/// runs) rather than runs. Recomputed here from the whole run's partial: per
/// repetition, the sum of its destinations' steps, bootstrapped as the intervals
/// module does for a column of one run per repetition.
#[test]
fn pooled_held_out_intervals_resample_whole_repetitions() {
    use options_playground::experiment::intervals::bootstrap_sums;
    let mut req = base();
    req["protocol"] = json!("held-out");
    req["test_goals"] = json!({"draw": 3});
    req["repetitions"] = json!(6);
    let whole: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    let mut s = req.clone();
    s["reps"] = json!([0, 6]);
    let partial: Value = serde_json::from_str(&run("experiment-slice", &s)).unwrap();
    let episodes = 25.0;
    for (set, res) in partial["sets"]
        .as_array()
        .unwrap()
        .iter()
        .zip(whole["sets"].as_array().unwrap())
    {
        let runs = set["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 18);
        let all: Vec<u64> = runs.iter().map(|r| r[3].as_u64().unwrap()).collect();
        let per_rep: Vec<u64> = all.chunks(3).map(|c| c.iter().sum()).collect();
        let [[lo, hi]] = bootstrap_sums(&[&per_rep], 0.95, 11)[..] else {
            unreachable!()
        };
        let iv = &res["summary"]["intervals"]["all"];
        let d = 18.0 * episodes;
        assert_eq!(
            iv["mean"].as_f64().unwrap(),
            all.iter().sum::<u64>() as f64 / d
        );
        assert_eq!(
            (iv["lower"].as_f64().unwrap(), iv["upper"].as_f64().unwrap()),
            (lo as f64 / d, hi as f64 / d),
            "{}",
            res["name"]
        );
    }
    // With one test destination the pooled results are that destination's.
    req["test_goals"] = json!([[11, 11]]);
    let one: Value = serde_json::from_str(&run("experiment", &req)).unwrap();
    assert_eq!(one["sets"], one["goals"][0]["sets"]);
}
