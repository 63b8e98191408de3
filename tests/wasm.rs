//! The binding layer under Node (`cargo test --target wasm32-unknown-unknown --test wasm`):
//! the exports of `src/wasm.rs` on good and bad input. Bad input must come back as a
//! JS exception with a message, never a panic (a panic would abort the whole module).
#![cfg(target_arch = "wasm32")]

use options_playground::wasm::{has_panicked, run, stages, WorldHandle};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    js_sys::Reflect::get(&v, &"message".into())
        .unwrap()
        .as_string()
        .unwrap()
}

#[wasm_bindgen_test]
fn run_plans_the_four_rooms() {
    let out = run("plan", r#"{"preset":"four-rooms-pond"}"#).unwrap();
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["v"].as_array().unwrap().len(), 121);
    assert_eq!(v["converged"], true);
    // The destination (state 0 at (1,1)) has value 0; its neighbour (1,2) gets 1000·(2/3)/(1−0.97/9·…) > 0.
    assert_eq!(v["v"][0], 0.0);
    assert!(v["v"][1].as_f64().unwrap() > 600.0);
    assert!(stages().contains(&"demos".to_string()));
}

#[wasm_bindgen_test]
fn bad_requests_throw_messages_and_never_panic() {
    let cases: &[(&str, &str, &str)] = &[
        ("plan", "{", "malformed JSON"),
        ("plan", "[1]", "must be a JSON object"),
        ("plan", r#"{"preset":"nope"}"#, "unknown preset"),
        ("plan", r#"{"map":["G.","."]}"#, "row 1 has 1 cells"),
        ("plan", r#"{"map":["G?"]}"#, "unknown character"),
        ("plan", r#"{"map":["..",".."]}"#, "no destination"),
        (
            "plan",
            r#"{"map":["GG",".."]}"#,
            "more than one destination",
        ),
        (
            "plan",
            r#"{"preset":"open-room","size":[0,5]}"#,
            "grid size",
        ),
        (
            "plan",
            r#"{"preset":"open-room","size":[129,5]}"#,
            "grid size",
        ),
        (
            "plan",
            r#"{"preset":"open-room","dynamics":{"p_intended":1.5}}"#,
            "p_intended",
        ),
        (
            "plan",
            r#"{"preset":"open-room","dynamics":{"gamma":1}}"#,
            "gamma",
        ),
        (
            "plan",
            r#"{"preset":"open-room","dynamics":{"gamma":1e999}}"#,
            "malformed JSON",
        ),
        ("demos", r#"{"preset":"open-room","seed":1.5}"#, "seed"),
        ("demos", r#"{"preset":"open-room","seed":-1}"#, "seed"),
        ("demos", r#"{"preset":"open-room","seed":"7"}"#, "seed"),
        (
            "demos",
            r#"{"preset":"open-room","demos":{"count":0}}"#,
            "demos.count",
        ),
        (
            "demos",
            r#"{"preset":"open-room","colour":1}"#,
            "unknown key",
        ),
        ("nope", r#"{"preset":"open-room"}"#, "unknown stage"),
    ];
    for (stage, req, expect) in cases {
        let err = run(stage, req).expect_err(req);
        let msg = message(err);
        assert!(
            msg.contains(expect),
            "{req}: {msg:?} should mention {expect:?}"
        );
    }
    assert!(!has_panicked());
}

#[wasm_bindgen_test]
fn world_handle_edits_and_replans() {
    let mut w = WorldHandle::from_preset("four-rooms-wall", 0, 0, 0.0).unwrap();
    assert_eq!((w.width(), w.height()), (13, 13));
    assert_eq!(w.state_count().unwrap(), 104);
    assert_eq!(w.destination(), vec![1, 1]);
    let v = w.values().unwrap().to_vec();
    assert!(v[0].is_nan(), "walls are NaN");
    assert_eq!(v[13 + 1], 0.0, "destination");
    // Walling the hallway (3,6) cuts the north-east room off: its values become 0.
    assert!(w.set_cell(3, 6, 1).unwrap());
    assert!(!w.set_cell(3, 6, 1).unwrap(), "no change the second time");
    assert_eq!(w.state_count().unwrap(), 103);
    let v = w.values().unwrap().to_vec();
    assert!(v[13 + 1] == 0.0 && v[13 + 2] > 0.0);
    // Bad edits throw and leave the world as it was.
    assert!(message(w.set_cell(13, 0, 1).unwrap_err()).contains("outside"));
    assert!(message(w.set_cell(-1, 0, 1).unwrap_err()).contains("outside"));
    assert!(message(w.set_cell(2, 2, 7).unwrap_err()).contains("cell"));
    assert!(w.set_destination(0, 0).is_err(), "destination on a wall");
    assert!(w.resize(0, 10).is_err() && w.resize(10_000, 10_000).is_err());
    assert!(w.set_dynamics(f64::NAN, 0.97, 0.0, -10.0, 1000.0).is_err());
    assert!(w.import_ascii("G.\n.").is_err());
    assert!(
        WorldHandle::from_preset("maze", 0, 0, 0.5).is_err(),
        "fractional seed"
    );
    assert_eq!(w.state_count().unwrap(), 103);
    // ASCII round trip.
    let text = w.export_ascii();
    let w2 = WorldHandle::from_ascii(&text).unwrap();
    assert_eq!(w2.export_ascii(), text);
    // Bulk edits: all or nothing.
    let mut codes = w.cells().to_vec();
    codes[3 * 13 + 6] = 0;
    w.set_cells(&codes).unwrap();
    assert_eq!(w.state_count().unwrap(), 104);
    assert!(w.set_cells(&codes[1..]).is_err());
    codes[13 + 1] = 1; // a wall on the destination
    assert!(w.set_cells(&codes).is_err());
    codes[13 + 1] = 0;
    codes[5] = 9;
    assert!(w.set_cells(&codes).is_err());
    assert_eq!(w.state_count().unwrap(), 104);
    let info = w.plan_info().unwrap();
    assert!(!info.is_instance_of::<js_sys::Map>(), "a plain object");
    assert_eq!(
        js_sys::Reflect::get(&info, &"n_states".into())
            .unwrap()
            .as_f64(),
        Some(104.0)
    );
    w.set_cell(3, 6, 1).unwrap();
    // Policy: the greedy action of (1,2) next to the destination is West (3).
    assert_eq!(w.policy().unwrap().to_vec()[13 + 2], 3);
    assert!(!has_panicked());
}

#[wasm_bindgen_test]
fn goal_groups_split_and_import_give_the_same_learn_options() {
    use options_playground::wasm::{solve_goal_groups, KeptBankHandle, LearnRequestHandle};
    let req = r#"{"preset":"four-rooms-pond","seed":2,"options":{"tie_break":"lowest"}}"#;
    let direct = run("learn-options", req).unwrap();
    let mut bank = KeptBankHandle::new();
    assert_eq!(bank.run("learn-options", req).unwrap(), direct);
    // Another c, so the kept bank (from the request above) does not fit and every
    // group is needed again. Values scale with c and the tie rule is relative, so the
    // result must be the same as with c = 50.
    let other = r#"{"preset":"four-rooms-pond","seed":2,"options":{"tie_break":"lowest","c":40}}"#;
    let parsed = LearnRequestHandle::new(other).unwrap();
    let groups = parsed.groups(&mut bank).unwrap();
    let lanes = options_playground::plan::LANES;
    assert_eq!(
        groups.len(),
        121usize.div_ceil(lanes),
        "every group of 121 goals"
    );
    let (a, b) = groups.split_at(groups.len() / 2);
    // One part as another worker solves it (from the text), one here.
    let rows_a = parsed.solve_groups(a).unwrap();
    let rows_b = solve_goal_groups(other, b).unwrap();
    parsed.import_groups(&mut bank, b, &rows_b).unwrap();
    parsed.import_groups(&mut bank, a, &rows_a).unwrap();
    assert!(parsed.groups(&mut bank).unwrap().is_empty());
    let split = parsed.run(&mut bank).unwrap();
    assert_eq!(
        split, direct,
        "rows solved in two parts, imported in reverse order"
    );
    // And back on the first request: the same bytes as before.
    assert_eq!(bank.run("learn-options", req).unwrap(), direct);
    bank.clear();
    assert_eq!(bank.run("learn-options", other).unwrap(), direct);
    // Bad input: a message, no panic.
    assert!(message(solve_goal_groups(other, &[99]).unwrap_err()).contains("does not exist"));
    assert!(message(
        parsed
            .import_groups(&mut bank, &[0], &[1, 2, 3])
            .unwrap_err()
    )
    .contains("expected"));
    assert!(message(LearnRequestHandle::new("{").err().unwrap()).contains("malformed JSON"));
    assert!(!has_panicked());
}

/// Issue 19, item 8, in wasm: every double written with 17 significant digits (or
/// shortest) reads back as itself, through the request reader and through a stage.
#[wasm_bindgen_test]
fn seventeen_digit_doubles_read_back_exactly_in_wasm() {
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    let mut checked = 0;
    while checked < 5000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let d = f64::from_bits(x);
        if !d.is_finite() {
            continue;
        }
        for text in [format!("{d:e}"), format!("{d:.16e}")] {
            let v = options_playground::json::parse(&text).unwrap();
            assert_eq!(v.as_f64().map(f64::to_bits), Some(d.to_bits()), "{text}");
        }
        checked += 1;
    }
    let out = run(
        "mdp",
        r#"{"preset": "open-room", "size": [3, 3], "dynamics": {"gamma": 0.9999999999999999}}"#,
    )
    .unwrap();
    let v = options_playground::json::parse(&out).unwrap();
    assert_eq!(
        v["dynamics"]["gamma"].as_f64(),
        Some(1.0f64.next_down()),
        "γ one ulp below 1 stays below 1"
    );
}
