//! Integration tests of the learning stages (§3): the JSON stages end to end, their
//! bad-input errors, determinism, and the paper's four-rooms-wall finding (§4.2).

use options_playground::api;
use options_playground::demos::{generate, DemoParams};
use options_playground::grid::Preset;
use options_playground::mdp::{Dynamics, Mdp, StateId};
use options_playground::options::{learn, LearnParams};
use options_playground::plan::{PlanParams, Planner};
use serde_json::{json, Value};

fn run(stage: &str, req: &str) -> Value {
    serde_json::from_str(&api::run(stage, req).unwrap()).unwrap()
}

fn err(stage: &str, req: &str) -> String {
    api::run(stage, req).unwrap_err().to_string()
}

#[test]
fn four_rooms_wall_learns_just_the_destination_for_almost_every_seed() {
    // Paper §4.2: with walls, the expert's policy is the destination option's policy.
    let mdp = Mdp::new(
        &Preset::FourRoomsWall.grid(None, 0).unwrap(),
        Dynamics::default(),
    )
    .unwrap();
    let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
    let seeds = 50;
    let mut only_destination = 0;
    for seed in 0..seeds {
        let demos = generate(&mdp, &plan, &DemoParams::default(), seed)
            .unwrap()
            .demos;
        let l = learn(&mdp, &demos, &LearnParams::default(), seed).unwrap();
        if l.chosen == vec![mdp.destination()] {
            only_destination += 1;
        }
    }
    println!("four-rooms-wall: only the destination in {only_destination}/{seeds} seeds");
    assert!(
        only_destination * 10 >= seeds * 9,
        "{only_destination}/{seeds}"
    );
}

#[test]
fn a_kept_bank_does_not_change_the_stages_output() {
    // The same requests cold (`run`: a bank of its own) and through one kept bank after
    // other requests, which leave a bank behind: pond strokes and a moved destination
    // keep the transitions (the bank fits), a wall does not.
    let reqs = [
        r#"{"preset": "four-rooms-pond", "seed": 3, "options": {"tie_break": "lowest"}}"#,
        r#"{"preset": "four-rooms-pond", "seed": 4, "destination": [9, 3], "options": {"tie_break": "lowest"}}"#,
        r#"{"preset": "four-rooms-pond", "seed": 5, "options": {"set": "exact"}}"#,
        r#"{"preset": "four-rooms-wall", "seed": 6, "options": {"tie_break": "random"}}"#,
        r#"{"preset": "four-rooms-pond", "seed": 7, "options": {"consistency": "strict"}}"#,
    ];
    let cold: Vec<String> = reqs
        .iter()
        .map(|r| api::run("learn-options", r).unwrap())
        .collect();
    let mut kept = api::KeptBank::new();
    for _ in 0..2 {
        for (r, c) in reqs.iter().zip(&cold) {
            assert_eq!(
                &api::run_kept(&mut kept, "learn-options", r).unwrap(),
                c,
                "{r}"
            );
            assert!(!kept.is_empty());
        }
    }
    // A bad request in between leaves the kept bank usable.
    assert!(api::run_kept(
        &mut kept,
        "learn-options",
        r#"{"preset": "four-rooms-pond", "options": {"c": -1}}"#
    )
    .is_err());
    assert_eq!(
        api::run_kept(&mut kept, "learn-options", reqs[0]).unwrap(),
        cold[0]
    );
    // The other stages that learn give the same bytes through a kept bank too.
    let train =
        r#"{"preset": "four-rooms-pond", "seed": 3, "set": "A+L", "agent": {"episodes": 20}}"#;
    let slice = r#"{"preset": "four-rooms-pond", "seed": 3, "sets": ["L"], "repetitions": 3, "reps": [0, 3], "agent": {"episodes": 20}}"#;
    for (stage, r) in [
        ("train", train),
        ("experiment-slice", slice),
        ("segment", reqs[0]),
    ] {
        let r = if stage == "segment" {
            // segment takes given demonstrations: those learn-options drew.
            let out: serde_json::Value = serde_json::from_str(&cold[0]).unwrap();
            serde_json::json!({"preset": "four-rooms-pond", "seed": 3,
                "options": {"tie_break": "lowest"},
                "demonstrations": out["demonstrations"]})
            .to_string()
        } else {
            r.to_string()
        };
        let fresh = api::run(stage, &r).unwrap();
        assert_eq!(
            api::run_kept(&mut kept, stage, &r).unwrap(),
            fresh,
            "{stage}"
        );
        assert_eq!(
            api::run_kept(&mut kept, stage, &r).unwrap(),
            fresh,
            "{stage}"
        );
    }
}

#[test]
fn a_fill_split_across_workers_gives_the_same_output() {
    // Every goal needed (lowest tie-break: no end-state shortcut).
    let req = r#"{"preset": "four-rooms-pond", "seed": 9, "options": {"tie_break": "lowest"}}"#;
    let cold = api::run("learn-options", req).unwrap();
    let mut kept = api::KeptBank::new();
    let groups = api::learn_options_groups(&mut kept, req).unwrap();
    let lanes = options_playground::plan::LANES;
    assert_eq!(
        groups,
        (0..121u32.div_ceil(lanes as u32)).collect::<Vec<_>>()
    );
    let (a, b) = groups.split_at(groups.len() / 2);
    // As another worker would: no bank read or kept.
    let rows_b = api::solve_goal_groups(req, b).unwrap();
    let rows_a = api::solve_goal_groups(req, a).unwrap();
    assert_eq!(rows_a.len(), a.len() * lanes * 61);
    api::import_goal_groups(&mut kept, req, b, &rows_b).unwrap();
    api::import_goal_groups(&mut kept, req, a, &rows_a).unwrap();
    assert!(api::learn_options_groups(&mut kept, req)
        .unwrap()
        .is_empty());
    assert_eq!(
        api::run_kept(&mut kept, "learn-options", req).unwrap(),
        cold
    );
    // The same with the request parsed once, as the page's worker does.
    let parsed = api::LearnRequest::parse(req).unwrap();
    let mut once = api::KeptBank::new();
    assert_eq!(parsed.groups(&mut once).unwrap(), groups);
    let rows = parsed.solve_groups(b).unwrap();
    assert_eq!(rows, rows_b);
    parsed.import_groups(&mut once, b, &rows).unwrap();
    parsed.import_groups(&mut once, a, &rows_a).unwrap();
    assert!(parsed.groups(&mut once).unwrap().is_empty());
    assert_eq!(parsed.result(&mut once).unwrap(), cold);
    assert_eq!(parsed.result(&mut api::KeptBank::new()).unwrap(), cold);
    // Where the end-state shortcut explains every demonstration nothing is left.
    let wall = r#"{"preset": "four-rooms-wall", "seed": 9}"#;
    assert!(api::learn_options_groups(&mut api::KeptBank::new(), wall)
        .unwrap()
        .is_empty());
    // Bad input.
    let e = |r: Result<Vec<u8>, options_playground::error::Error>| r.unwrap_err().to_string();
    assert!(e(api::solve_goal_groups(req, &[31])).contains("does not exist"));
    assert!(e(api::solve_goal_groups(req, &[2, 1])).contains("ascending"));
    assert!(e(api::solve_goal_groups(req, &[1, 1])).contains("ascending"));
    let bad = api::import_goal_groups(&mut kept, req, &[0], &rows_a[..10]).unwrap_err();
    assert!(bad.to_string().contains("expected"), "{bad}");
    let empty = r#"{"preset": "four-rooms-pond", "demonstrations": []}"#;
    assert!(api::learn_options_groups(&mut kept, empty)
        .unwrap_err()
        .to_string()
        .contains("empty"));
    let e = api::LearnRequest::parse(empty)
        .and_then(|r| r.groups(&mut kept))
        .unwrap_err()
        .to_string();
    assert!(e.contains("empty"), "{e}");
}

#[test]
fn learn_options_is_deterministic_and_complete() {
    let req = r#"{"preset": "four-rooms-pond", "seed": 17, "options": {"set": "exact"}}"#;
    let a = api::run("learn-options", req).unwrap();
    assert_eq!(a, api::run("learn-options", req).unwrap());
    let v: Value = serde_json::from_str(&a).unwrap();
    let l = v["candidates"].as_array().unwrap().len();
    assert_eq!(v["distances"].as_array().unwrap().len(), l);
    assert_eq!(v["labels"].as_array().unwrap().len(), l);
    assert_eq!(v["exact_size"].as_u64().unwrap() as usize, l);
    assert!(v["greedy_size"].as_u64().unwrap() as usize >= l);
    assert_eq!(v["demonstrations"].as_array().unwrap().len(), 4);
    // Results name states by their cells: each option's policy is a grid (13 rows of 13
    // on the 13×13 four rooms), 255 on the outer walls, an action on every cell that
    // can reach the subgoal (here all 121 inside) but the subgoal itself and the
    // destination (1, 1), where an episode ends.
    for set in ["L", "H", "R"] {
        for o in v["options"][set].as_array().unwrap() {
            let rows = o["policy"].as_array().unwrap();
            assert_eq!(rows.len(), 13);
            let acts: Vec<u64> = rows
                .iter()
                .flat_map(|r| r.as_array().unwrap().iter().map(|a| a.as_u64().unwrap()))
                .collect();
            assert_eq!(acts.len(), 169);
            for (i, &a) in acts.iter().enumerate() {
                let (r, c) = (i / 13, i % 13);
                let wall = r == 0 || c == 0 || r == 12 || c == 12;
                let [gr, gc] = [
                    o["subgoal"][0].as_u64().unwrap(),
                    o["subgoal"][1].as_u64().unwrap(),
                ];
                let at_goal = (r as u64, c as u64) == (gr, gc) || (r, c) == (1, 1);
                assert!(
                    if wall { a == 255 } else { at_goal || a < 4 },
                    "{set} ({r},{c}): {a}"
                );
            }
        }
    }
    for d in v["demonstrations"].as_array().unwrap() {
        let n = d["actions"].as_array().unwrap().len();
        assert_eq!(d["cells"].as_array().unwrap().len(), n + 1);
    }
    assert_eq!(v["options"]["H"].as_array().unwrap().len(), 4);
    assert_eq!(v["hand"], json!([[3, 6], [6, 2], [7, 9], [10, 6]]));
    assert_eq!(v["options"]["R"].as_array().unwrap().len(), 4);
    // Given demonstrations give the same result as generating them.
    let demos = v["demonstrations"].to_string();
    let req2 = format!(
        r#"{{"preset": "four-rooms-pond", "seed": 17, "options": {{"set": "exact"}}, "demonstrations": {demos}}}"#
    );
    assert_eq!(run("learn-options", &req2), v);
    // And `segment` on them agrees with learn-options.
    let seg = run(
        "segment",
        &format!(
            r#"{{"preset": "four-rooms-pond", "seed": 17, "options": {{"set": "exact"}}, "demonstrations": {demos}}}"#
        ),
    );
    for key in [
        "segments",
        "candidates",
        "greedy_size",
        "exact_size",
        "proven_optimal",
    ] {
        assert_eq!(seg[key], v[key], "{key}");
    }
}

/// learn-options' clusters and ranked groups index its candidates, as its labels do,
/// and agree with what the dbscan stage gives for the same distances.
#[test]
fn learn_options_clusters_index_the_candidates() {
    let v = run(
        "learn-options",
        r#"{"preset": "four-rooms-pond", "seed": 1, "demos": {"count": 50}, "options": {"min_points": 2}}"#,
    );
    let n = v["candidates"].as_array().unwrap().len();
    let clusters = v["clusters"].as_array().unwrap();
    assert!(!clusters.is_empty(), "the case has clusters");
    for (c, members) in clusters.iter().enumerate() {
        for m in members.as_array().unwrap() {
            let i = m.as_u64().unwrap() as usize;
            assert!(i < n, "{i} indexes the {n} candidates");
            assert_eq!(v["labels"][i], serde_json::json!(c), "candidate {i}");
        }
    }
    let d = run(
        "dbscan",
        &serde_json::json!({"distances": v["distances"], "min_points": 2}).to_string(),
    );
    assert_eq!(d["labels"], v["labels"]);
    let mut by_size = d["clusters"].as_array().unwrap().clone();
    by_size.sort_by_key(|c| std::cmp::Reverse(c.as_array().unwrap().len()));
    let sizes = |l: &[Value]| {
        l.iter()
            .map(|c| c.as_array().unwrap().len())
            .collect::<Vec<_>>()
    };
    assert_eq!(sizes(&by_size), sizes(clusters));
    assert_eq!(
        v["ranked"].as_array().unwrap().len(),
        d["ranked"].as_array().unwrap().len()
    );
}

#[test]
fn dbscan_stage_reads_null_as_infinity() {
    let v = run(
        "dbscan",
        r#"{"distances": [[0, 1.5, null], [1.5, 0, null], [null, null, 0]], "eps": 3, "min_points": 2}"#,
    );
    assert_eq!(v["labels"], serde_json::json!([0, 0, -1]));
    assert_eq!(v["core"], serde_json::json!([true, true, false]));
    assert_eq!(v["clusters"], serde_json::json!([[0, 1]]));
    assert_eq!(v["ranked"], serde_json::json!([[0, 1], [2]]));
    let v = run(
        "dbscan",
        r#"{"distances": [[0, 1.5, null], [1.5, 0, null], [null, null, 0]], "noise": "drop"}"#,
    );
    assert_eq!(v["ranked"], serde_json::json!([[0, 1]]));
}

#[test]
fn bad_input_gets_a_clear_error() {
    let pond = r#""preset": "four-rooms-pond""#;
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "segment",
            format!(r#"{{{pond}, "demonstrations": []}}"#),
            "empty",
        ),
        ("segment", format!(r#"{{{pond}}}"#), "no \"demonstrations\""),
        (
            "segment",
            format!(
                r#"{{{pond}, "demonstrations": [{{"states": [5], "actions": [2], "final_state": 90}}]}}"#
            ),
            "cannot lead",
        ),
        (
            "segment",
            format!(
                r#"{{{pond}, "demonstrations": [{{"states": [500], "actions": [2], "final_state": 6}}]}}"#
            ),
            "state 500 is out of range",
        ),
        (
            "segment",
            format!(
                r#"{{{pond}, "demonstrations": [{{"states": [5], "actions": [4], "final_state": 6}}]}}"#
            ),
            "action 4 is out of range",
        ),
        (
            "segment",
            format!(
                r#"{{{pond}, "demonstrations": [{{"states": [], "actions": [], "final_state": 6}}]}}"#
            ),
            "is empty",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"k": 0}}}}"#),
            "k = 0",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"k": 65}}}}"#),
            "between 1 and 64",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"eps": 0}}}}"#),
            "eps",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"eps": -2}}}}"#),
            "eps",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"min_points": 0}}}}"#),
            "min_points",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"consistency": "loose"}}}}"#),
            "unknown variant `loose`",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"tie_break": "first"}}}}"#),
            "unknown variant `first`",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"set": "all"}}}}"#),
            "unknown variant `all`",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"noise": "keep"}}}}"#),
            "unknown variant `keep`",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "options": {{"kk": 3}}}}"#),
            "unknown field `kk`",
        ),
        (
            "learn-options",
            format!(r#"{{{pond}, "colour": 3}}"#),
            "unknown key \"colour\"",
        ),
        ("dbscan", r#"{"distances": [[0, 1], [1]]}"#.into(), "square"),
        (
            "dbscan",
            r#"{"distances": [[0, 1], [1, 0], [1, 1]]}"#.into(),
            "square",
        ),
        (
            "dbscan",
            r#"{"distances": [[0, -1], [1, 0]]}"#.into(),
            "≥ 0",
        ),
        (
            "dbscan",
            r#"{"distances": [[0, 1], [1, 0]], "eps": 0}"#.into(),
            "eps",
        ),
        (
            "dbscan",
            r#"{"distances": [[0, 1], [1, 0]], "min_points": 0}"#.into(),
            "min_points",
        ),
        (
            "dbscan",
            r#"{"distances": [[0, "x"], [1, 0]]}"#.into(),
            "distances",
        ),
        ("dbscan", r#"{"eps": 1}"#.into(), "no \"distances\""),
        (
            "dbscan",
            r#"{"distances": [[0]], "noise": "x"}"#.into(),
            "unknown variant `x`",
        ),
    ];
    for (stage, req, want) in cases {
        let e = err(stage, &req);
        assert!(e.contains(want), "{stage} {req}: {e:?} lacks {want:?}");
    }
}

#[test]
fn nan_entries_are_refused_by_the_core() {
    // JSON cannot carry NaN; the core checks anyway.
    let d = vec![vec![0.0, f64::NAN], vec![1.0, 0.0]];
    assert!(options_playground::options::dbscan(&d, &[0, 1], 1.0, 2).is_err());
}

/// The goal solves' default tolerance (1e-8 relative) gives exactly the action sets of
/// a far tighter solve (1e-13) on rooms, mazes and a room cut by ponds, not only on the
/// four rooms: the segmentation sees the same ties. (Measured: 1e-7 is still exact on
/// these grids, 1e-6 is not, so the default has a tenfold margin.)
#[test]
fn default_goal_tolerance_gives_the_action_sets_of_a_tight_solve() {
    use options_playground::bench;
    use options_playground::plan::{ActionSet, GoalPlanner, LANES};
    let default_tol = options_playground::options::LearnParams::default()
        .goal_plan
        .tolerance;
    for name in ["open-20", "maze-21", "pondrooms-20"] {
        let m = Mdp::new(&bench::grid(name).unwrap(), Dynamics::default()).unwrap();
        let n = m.n_states();
        let solve = |tol: f64| {
            let mut gp = GoalPlanner::new(
                &m,
                50.0,
                PlanParams {
                    tolerance: tol,
                    ..PlanParams::default()
                },
            )
            .unwrap();
            let mut all = vec![ActionSet(0); n * n];
            let goals: Vec<StateId> = (0..n as u32).map(StateId).collect();
            for (i, c) in goals.chunks(LANES).enumerate() {
                gp.solve_batch(c, &mut all[i * LANES * n..(i * LANES + c.len()) * n]);
            }
            all
        };
        let (tight, default) = (solve(1e-13), solve(default_tol));
        let bad = tight.iter().zip(&default).filter(|(a, b)| a != b).count();
        assert_eq!(bad, 0, "{name}: {bad} of {} action sets differ", n * n);
    }
}
