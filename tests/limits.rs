#![cfg(not(target_arch = "wasm32"))]
//! Issue 19: valid requests that once exhausted memory or ran for hours, each refused
//! by an estimate before the work starts (or capped where a parameter never changes
//! results). Every message names the estimate, the limit and the parameter to lower.
//! None of these tests allocates more than a few hundred MB or runs the work refused.

use options_playground::api::{self, Request};
use options_playground::experiment::{Experiment, Runner};
use serde_json::{json, Value};

fn world(v: Value) -> api::World {
    let Value::Object(mut m) = v else {
        unreachable!()
    };
    api::World::take(&mut m).unwrap()
}

fn refused(stage: &str, request: &Value) -> String {
    match api::run(stage, &request.to_string()) {
        Ok(out) => panic!("{stage} should be refused; gave {} bytes", out.len()),
        Err(e) => e.message(),
    }
}

/// One-step demonstrations on an open world, each ending on a different state: L is
/// every final state (the end-state shortcut explains each one), so |L| is their
/// number. (16 000 of them on 128×128 aborted at 7.9 GB natively, 4.3 GB in wasm: the
/// Δ matrix among L is |L|².) Here 4555 on 70×70, over the limit of 4096.
#[test]
fn too_many_candidates_are_refused_before_their_distance_matrix() {
    let side = 68u32; // interior of a 70×70 open room
    let mut demos = Vec::new();
    for r in 0..side {
        for c in 0..side - 1 {
            let s = r * side + c;
            if s == 0 {
                continue; // the destination, moved to the top-left cell
            }
            demos.push(json!({"states": [s], "actions": [2], "final_state": s + 1}));
        }
    }
    assert!(demos.len() > options_playground::options::learn::MAX_CANDIDATES);
    let req = json!({"preset": "open-room", "size": [70, 70], "destination": [1, 1],
        "demonstrations": demos});
    let e = refused("learn-options", &req);
    assert!(
        e.starts_with("learn-options: L has 4555 candidate subgoals"),
        "{e}"
    );
    assert!(e.contains("over the limit of 4096 candidates"), "{e}");
    assert!(e.contains("lower the number of demonstrations"), "{e}");
}

/// The documented 10^7-step limit cost ≈ 800 bytes a step (`segment` at it aborted
/// natively at 7.8 GB): the limit is now 10^6, for generated and given demonstrations.
#[test]
fn demonstration_steps_are_limited_to_what_fits() {
    let e = refused(
        "demos",
        &json!({"preset": "four-rooms-pond", "demos": {"count": 1000, "cap": 1001}}),
    );
    assert!(
        e.contains("count × cap = 1001000 demonstration steps")
            && e.contains("over the limit of 1000000 steps")
            && e.contains("lower demos.count or demos.cap"),
        "{e}"
    );
    // Given demonstrations: counted before their steps are read.
    let n = options_playground::demos::MAX_TOTAL_STEPS / 2 + 1;
    let one = json!({"states": vec![5; n], "actions": vec![0; n], "final_state": 5});
    let req = json!({"preset": "four-rooms-pond", "demonstrations": [one.clone(), one]});
    let e = refused("segment", &req);
    assert!(
        e.starts_with("demonstrations: 1000002 steps in all")
            && e.contains("over the limit of 1000000 steps"),
        "{e}"
    );
}

/// Exact cover with budget 10^5 took 121 s (≈ 1.1 ms a node): the 10^8 allowed was
/// ≈ 30 h. The budget is now at most 10^6.
#[test]
fn the_exact_cover_budget_is_bounded() {
    let req = json!({"preset": "four-rooms-pond",
        "options": {"set": "exact", "exact_budget": 100_000_000u64}});
    let e = refused("learn-options", &req);
    assert!(
        e.contains("options.exact_budget") || e.contains("exact_budget = 100000000"),
        "{e}"
    );
    assert!(e.contains("at most 1000000"), "{e}");
}

/// An L experiment on 128×128 costs ≈ 7 s a repetition in its learner alone, which the
/// step limit did not count: 10 000 repetitions were ≈ 19 h.
#[test]
fn an_experiment_counts_its_learner_s_work() {
    let req = json!({"preset": "open-room", "size": [128, 128], "sets": ["L"],
        "repetitions": 10000, "agent": {"episodes": 1, "cap": 1}});
    for stage in ["experiment", "experiment-slice"] {
        let mut r = req.clone();
        if stage == "experiment-slice" {
            r["reps"] = json!([0, 1]);
        }
        let e = refused(stage, &r);
        assert!(
            e.starts_with("experiment: an estimated work of 7.56e12"),
            "{e}"
        );
        assert!(e.contains("the learner's goal solves"), "{e}");
        assert!(e.contains("over the limit of 1e11"), "{e}");
        assert!(e.contains("lower repetitions"), "{e}");
    }
    // Without L the same experiment is within the limit (the step count alone).
    let world = world(json!({"preset": "open-room", "size": [128, 128]}));
    let exp = Experiment {
        sets: vec![options_playground::agents::SetSpec::named("A").unwrap()],
        repetitions: 10000,
        ..Experiment::default()
    };
    let mut small = exp.clone();
    small.agent.episodes = 1;
    small.agent.cap = 1;
    assert!(small.check_work(world.mdp.n_states()).is_ok());
}

/// `threads: 1024` aborted after 8 s (1 024 × 38 MB of per-thread sums): threads are
/// capped to the cores and to what 2 GB of per-thread memory holds.
#[test]
fn threads_are_capped_to_the_cores_and_their_memory() {
    let world = world(json!({"preset": "four-rooms-wall"}));
    let mut exp = Experiment {
        sets: ["A", "H", "A+H", "R", "A+R"]
            .iter()
            .map(|n| options_playground::agents::SetSpec::named(n).unwrap())
            .collect(),
        repetitions: 1024,
        ..Experiment::default()
    };
    exp.agent.episodes = 100_000;
    exp.agent.cap = 1;
    let runner = Runner::new(&world.mdp, &world.hand_subgoals, &exp, None).unwrap();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let used = runner.threads_for(1024, 1024);
    assert!(used <= cores, "{used} threads on {cores} cores");
    assert!(
        used as u64 * runner.thread_bytes()
            <= options_playground::experiment::run::MAX_THREADS_BYTES
    );
    assert_eq!(runner.thread_bytes(), 24 * 5 * 100_000);
    assert!(runner.threads_for(0, 1024) <= cores);
    assert_eq!(runner.threads_for(1024, 1), 1);
}

/// An open 128² world at p 0.26, γ 0.999, tie-break lowest (no end-state shortcut: every
/// goal is solved) did not finish in 400 s. The goal solves' estimate (goals × states ×
/// a bound on the sweeps) refuses it once the goals to solve are known, before any is
/// solved. The demonstrations here are few: their number does not change the goals.
#[test]
fn slow_goal_solves_are_refused_before_they_start() {
    let req = json!({"preset": "open-room", "size": [128, 128],
        "dynamics": {"p_intended": 0.26, "gamma": 0.999},
        "demos": {"count": 2, "cap": 50},
        "options": {"tie_break": "lowest"}});
    let e = refused("learn-options", &req);
    assert!(
        e.starts_with("learn-options: an estimated 4.64e12 state updates (15876 goal MDPs"),
        "{e}"
    );
    assert!(e.contains("over the limit of 1.5e12"), "{e}");
    assert!(e.contains("lower dynamics.gamma"), "{e}");
    let groups = api::learn_options_groups(&mut api::KeptBank::new(), &req.to_string())
        .unwrap_err()
        .message();
    assert_eq!(groups, e);
    // γ = 0.99 is within it (the sweeps bound: 1 833).
    let plan = options_playground::plan::PlanParams {
        tolerance: 1e-8,
        ..Default::default()
    };
    assert_eq!(
        options_playground::options::learn::sweeps_bound(0.99, &plan),
        1833
    );
    assert_eq!(
        options_playground::options::learn::sweeps_bound(0.0, &plan),
        1
    );
}
