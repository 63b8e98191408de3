#![cfg(not(target_arch = "wasm32"))]
//! Issue 19: valid requests that once exhausted memory or ran for hours, each refused
//! by an estimate before the work starts (or capped where a parameter never changes
//! results). Issue 27 §2: the work that only a run can know, counted as it is done and
//! stopped at the limit (lowered here by the test-only environment variable, so the
//! same code runs on small worlds). Every message names the estimate or the count, the
//! limit and the parameter to lower. None of these tests allocates more than a few
//! hundred MB or runs the work refused.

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

/// Issue 27 §2, a false refusal: an open 128² world with sets `L` was refused at an
/// estimated 1.57·10¹¹ steps (every goal solved in every repetition), while its runs
/// take ≈ 50 ms each (the end-state shortcut solves one goal); and slicing could not
/// help, as `experiment-slice` checked the whole experiment. Now only what is certain
/// is refused up front: one repetition of a 10 000-repetition request runs.
#[test]
fn an_experiment_is_refused_up_front_only_when_it_is_certainly_over_the_limit() {
    let req = json!({"preset": "open-room", "size": [128, 128], "sets": ["L"],
        "repetitions": 10000, "agent": {"episodes": 1, "cap": 1}, "reps": [0, 1]});
    let out: Value =
        serde_json::from_str(&api::run("experiment-slice", &req.to_string()).unwrap()).unwrap();
    assert_eq!(out["reps"], json!([[0, 1]]));
    assert!(out.get("stopped").is_none());
    // The certain part: every episode takes at least the moves from the nearest start.
    let world = world(json!({"preset": "open-room", "size": [128, 128]}));
    let mut exp = Experiment {
        sets: vec![options_playground::agents::SetSpec::named("A").unwrap()],
        repetitions: 10000,
        ..Experiment::default()
    };
    exp.agent.episodes = 100_000;
    let (least, _) = exp.least_work(&world.mdp).unwrap();
    assert_eq!(least, 10000 * 100_000, "one step an episode");
    assert!(exp.check_work(&world.mdp).is_ok());
    // Betweenness is known exactly: on 64² it is certain to be over a limit of 10⁶.
    let (code, _, err) = limited(
        1_000_000,
        "experiment",
        &json!({"preset": "open-room", "size": [64, 64], "sets": ["B"], "repetitions": 1}),
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("experiment: at least")
            && err.contains("plus betweenness: ")
            && err.contains("over the limit of 1e6 work units"),
        "{err}"
    );
}

/// The command line with the work limit lowered (the test-only environment variable):
/// (exit status, stdout, stderr).
fn limited(units: u64, stage: &str, request: &Value) -> (i32, String, String) {
    use std::io::Write;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_options-playground"))
        .arg(stage)
        .env("OPTIONS_PLAYGROUND_TEST_MAX_WORK", units.to_string())
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(request.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// Issue 27 §2: `discover` covering options, k = 30, ran 958 s on a 128² maze, diverse
/// density with 1000 walks × 10 000 steps ≈ 45 min on 128²: nothing bounded them. Each
/// method's work is now counted (the eigensolves step by step), what is certain refused
/// before it is done.
#[test]
fn discover_counts_every_method_s_work_and_stops_at_the_limit() {
    let maze = json!({"preset": "maze", "size": [40, 40], "method": "covering", "k": 30});
    let (code, out, err) = limited(2_000_000, "discover", &maze);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("discover: the work counted as it ran")
            && err.contains("over the limit of 2e6 work units (lowered for a test)")
            && err.contains("lower k, the world's size"),
        "{err}"
    );
    // Within the limit, the same request runs (and gives what an unlimited run gives).
    let small = json!({"preset": "maze", "size": [12, 12], "method": "covering", "k": 3});
    let (code, out, err) = limited(2_000_000, "discover", &small);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        out.trim_end(),
        api::run("discover", &small.to_string()).unwrap()
    );
    // Diverse density: its bags' work is known once the walks are drawn, and refused
    // before they are scored; at the default limit too, on the issue's own request.
    let started = std::time::Instant::now();
    let dd = json!({"preset": "open-room", "size": [128, 128], "method": "diverse-density",
        "dd": {"walks": 1000, "walk_cap": 10000}});
    let e = api::run("discover", &dd.to_string()).unwrap_err().message();
    assert!(
        e.starts_with("discover: the work counted as it ran")
            && e.contains("over the limit of 1e11 work units (≈ 15 minutes on one core)"),
        "{e}"
    );
    assert!(started.elapsed().as_secs() < 60, "{:?}", started.elapsed());
    // A method certain to be over is refused before any of it: eigenoptions on 64².
    let eo = json!({"preset": "open-room", "size": [64, 64], "method": "eigenoptions", "k": 30});
    let (code, _, err) = limited(1000, "discover", &eo);
    assert_eq!(code, 2);
    assert!(
        err.contains("discover: the least work of eigenoptions, "),
        "{err}"
    );
}

/// Issue 27 §2: in experiments the estimate ignored the methods (sets `C` on a 128²
/// maze, 1 repetition × 1 episode × cap 1, ran 90 s at "estimated work: 1 step"; `DD`,
/// rebuilt in every repetition, ≈ 150 h at 200). Now the work counter stops the run;
/// an `experiment-slice` stopped so gives the repetitions it finished and which are
/// left, and the rest, run as another slice, merges to the whole experiment's result.
#[test]
fn an_experiment_stops_at_the_limit_and_its_slices_resume() {
    // The reading of C (k rounds, cold Lanczos each round): the authors' default,
    // 6 rounds by the inverse iteration, fits in the lowered limit.
    let c = json!({"preset": "maze", "size": [40, 40], "sets": ["C"], "repetitions": 1,
        "agent": {"episodes": 1, "cap": 1},
        "discover": {"k": 12, "covering": {"variant": "project", "solver": "cold"}}});
    let (code, _, err) = limited(3_000_000, "experiment", &c);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("experiment: the work counted as it ran")
            && err.contains("or run the experiment as slices"),
        "{err}"
    );
    // DD in every repetition: stopped after some, resumed, merged.
    let base = json!({"preset": "four-rooms-wall", "sets": ["A+DD"], "repetitions": 12,
        "seed": 3, "threads": 1, "agent": {"episodes": 30, "cap": 300},
        "discover": {"dd": {"walks": 40, "walk_cap": 200}}});
    let whole = api::run("experiment", &base.to_string()).unwrap();
    let mut slice = base.clone();
    slice["reps"] = json!([0, 12]);
    let (code, out, err) = limited(1_500_000, "experiment-slice", &slice);
    assert_eq!(code, 0, "{err}");
    let first: Value = serde_json::from_str(&out).unwrap();
    let stopped = &first["stopped"];
    let done = first["reps"][0][1].as_u64().unwrap();
    assert!(done > 0 && done < 12, "{first}");
    assert_eq!(first["reps"], json!([[0, done]]));
    assert_eq!(stopped["remaining"], json!([[done, 12]]));
    assert!(
        stopped["why"].as_str().unwrap().contains(&format!(
            "this run covers repetitions 0..{done} of 0..12: run {done}..12 to go on"
        )),
        "{stopped}"
    );
    slice["reps"] = json!([done, 12]);
    let rest: Value =
        serde_json::from_str(&api::run("experiment-slice", &slice.to_string()).unwrap()).unwrap();
    let mut merge = base.clone();
    merge["partials"] = json!([first, rest]);
    assert_eq!(
        api::run("experiment-merge", &merge.to_string()).unwrap(),
        whole
    );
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

/// A charge that sums what it is given and refuses once the sum passes `limit`.
struct Meter {
    used: u64,
    limit: u64,
    calls: u32,
}

impl Meter {
    fn new(limit: u64) -> Meter {
        Meter {
            used: 0,
            limit,
            calls: 0,
        }
    }

    fn charge(&mut self, units: u64) -> options_playground::Result<()> {
        self.used += units;
        self.calls += 1;
        if self.used > self.limit {
            Err(options_playground::Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// Runs `f` with a charge that never refuses, then again with one that refuses at half
/// of what the first counted: the counted work (positive), the two results and whether
/// the second stopped with the charge's error.
/// The work counter a build is given: called with each unit of work, refusing past its limit.
type Charge<'a> = &'a mut dyn FnMut(u64) -> options_playground::Result<()>;

fn counted<T: PartialEq + std::fmt::Debug>(
    f: &dyn Fn(Charge) -> options_playground::Result<T>,
    plain: T,
    what: &str,
) -> u64 {
    let mut m = Meter::new(u64::MAX);
    let got = f(&mut |u| m.charge(u)).unwrap();
    assert_eq!(got, plain, "{what}: counting changed the result");
    assert!(m.used > 0 && m.calls > 0, "{what}: nothing counted");
    let mut low = Meter::new(m.used / 2);
    let stopped = f(&mut |u| low.charge(u));
    assert_eq!(
        stopped.err(),
        Some(options_playground::Error::Cancelled),
        "{what}: not stopped by its charge"
    );
    assert!(
        low.used <= m.used,
        "{what}: stopped after more work than the whole"
    );
    m.used
}

/// Every discovery method's build counts its work through its charge, changes nothing
/// by it, stops when the charge refuses, and its row's least work is at most what it
/// counts: with the defaults (the authors' variants: covering's `FiedlerOptions` with
/// the inverse iteration, Machado's eigenoptions and policy iteration, betweenness
/// over neighbourhoods, the eigenoption extremes) and with each other reading a request
/// can name (the project's, each covering solver, Machado's with the trivial vector
/// or another γ); the same for the quality measure. On a small world (the dense
/// eigensolve) and on one above the dense limit (Lanczos, the inverse iteration).
#[test]
fn every_method_s_work_is_counted_and_its_least_work_holds() {
    use options_playground::discover::eigenoptions::{self, EigenoptionsVariant};
    use options_playground::discover::{
        betweenness, covering, extremes, Build, DiscoverParams, Graph, METHODS,
    };
    // The readings a request's `discover` can name, beside the defaults.
    let readings: Vec<Value> = vec![
        json!({}),
        json!({"covering": {"variant": "project", "solver": "cold"},
            "eigenoptions": {"variant": "project"},
            "betweenness": {"pairs": "ordered", "radius": 1}}),
        json!({"covering": {"solver": "warm", "directions": "max-to-min"},
            "eigenoptions": {"trivial": true, "gamma": 0.5}}),
        json!({"covering": {"variant": "project", "solver": "inverse"},
            "eigenoptions": {"cells": "free"}, "betweenness": {"radius": 3}}),
        json!({"covering": {"update": "star"}, "eigenoptions": {"planner": "world"}}),
    ];
    for v in [
        json!({"preset": "four-rooms-wall"}),
        json!({"preset": "open-room", "size": [20, 20]}),
        json!({"preset": "maze", "size": [25, 25], "maze_seed": 3}),
    ] {
        let w = world(v.clone());
        let mdp = &w.mdp;
        let g = Graph::of_mdp(mdp).unwrap();
        let plan = options_playground::plan::Planner::solve(mdp, &Default::default()).unwrap();
        let demos = options_playground::demos::generate(mdp, &plan, &Default::default(), 5)
            .unwrap()
            .demos;
        for reading in &readings {
            let mut p: DiscoverParams = serde_json::from_value(reading.clone()).unwrap();
            p.k = 3;
            for row in METHODS {
                let what = format!("{} {reading} on {v}", row.name);
                let least = (row.least_work)(mdp, &g, &p);
                let used = match row.build {
                    Build::Demos(build) => {
                        let plain = build(mdp, &demos, &p, 5, &mut |_| Ok(())).unwrap();
                        counted(&|c| build(mdp, &demos, &p, 5, c), plain, &what)
                    }
                    Build::World(build) => {
                        let plain = build(mdp, &p, &mut |_| Ok(())).unwrap();
                        counted(&|c| build(mdp, &p, c), plain, &what)
                    }
                };
                assert!(least <= used, "{what}: least work {least} > {used} counted");
            }
        }
        // The eigenoption extremes' row is among them.
        assert!(METHODS.iter().any(|r| r.name == "eigen-extremes"));
        // The variants as the algorithms' own parameters.
        for solver in [
            covering::Solver::Cold,
            covering::Solver::Warm,
            covering::Solver::Inverse,
        ] {
            for base in [
                covering::CoveringVariant::PROJECT,
                covering::CoveringVariant::AUTHORS,
            ] {
                let variant = covering::CoveringVariant { solver, ..base };
                let what = format!("covering {variant:?} on {v}");
                let plain = covering::covering_with(mdp, 4, &variant).unwrap();
                let used = counted(
                    &|c| covering::covering_with_counted(mdp, 4, &variant, c),
                    plain,
                    &what,
                );
                let least = covering::least_work(&g, 4, &variant);
                assert!(least <= used, "{what}: least work {least} > {used} counted");
            }
        }
        let machado = EigenoptionsVariant::MACHADO;
        let plain = eigenoptions::eigenoptions_with(mdp, 2, &machado).unwrap();
        counted(
            &|c| eigenoptions::eigenoptions_with_counted(mdp, 2, &machado, c),
            plain,
            &format!("Machado's eigenoptions on {v}"),
        );
        let plain = extremes::extremes(mdp, 4).unwrap();
        let used = counted(
            &|c| extremes::extremes_counted(mdp, 4, c),
            plain,
            &format!("extremes on {v}"),
        );
        assert!(extremes::least_work(&g, 4) <= used, "extremes on {v}");
        let wide = betweenness::BetweennessVariant::NEIGHBOURHOOD;
        let plain = betweenness::subgoals_with(mdp, 4, &wide).unwrap();
        let used = counted(
            &|c| betweenness::subgoals_with_counted(mdp, 4, &wide, c),
            plain,
            &format!("betweenness over neighbourhoods on {v}"),
        );
        assert!(used > betweenness::work(g.len(), g.n_edges()));
        // The quality of some options, with and without the primitives.
        let opts = covering::covering(mdp, 2)
            .unwrap()
            .picked
            .options(mdp, 50.0, Default::default())
            .unwrap();
        let params = options_playground::quality::QualityParams::default();
        for primitives in [true, false] {
            let plain =
                options_playground::quality::assess(mdp, primitives, &opts, &params, 1).unwrap();
            counted(
                &|c| {
                    options_playground::quality::assess_counted(
                        mdp, primitives, &opts, &params, 1, c,
                    )
                },
                plain,
                &format!("quality ({primitives}) on {v}"),
            );
        }
    }
}

/// Where a run stops near the limit did not depend on the threads alone: a thread's
/// kept policy bank spares its later repetitions the learner's goal solves, so with
/// two threads (two fresh banks) the same slice stopped at other repetitions, or was
/// refused whole, or ran to the end, from run to run (at 1.7·10⁵ here: all 8 on one
/// thread; on two, 1..8, none, or all). Each repetition is now counted as if it ran
/// alone, and the repetitions from the first that fit are the result: the same bytes
/// on one thread and on two, every time.
#[test]
fn where_a_run_stops_does_not_depend_on_the_threads() {
    let mut req = json!({"preset": "four-rooms-pond", "sets": ["A+L"], "repetitions": 8,
        "reps": [0, 8], "seed": 2, "agent": {"episodes": 20, "cap": 200},
        "options": {"tie_break": "lowest"}});
    for (limit, done) in [(170_000, 1), (1_000_000, 6)] {
        req["threads"] = json!(1);
        let (code, one, err) = limited(limit, "experiment-slice", &req);
        assert_eq!(code, 0, "{err}");
        let v: Value = serde_json::from_str(&one).unwrap();
        assert_eq!(v["reps"], json!([[0, done]]), "{limit}");
        assert_eq!(v["stopped"]["remaining"], json!([[done, 8]]), "{limit}");
        req["threads"] = json!(2);
        for _ in 0..3 {
            let (code, two, err) = limited(limit, "experiment-slice", &req);
            assert_eq!((code, &two), (0, &one), "{limit}: {err}");
        }
    }
}

/// `train`'s refusals said "experiment", and its agent's steps were not counted (2000
/// episodes on four rooms ran at a limit of 5·10⁴); `paper`'s six setups each had the
/// whole limit, so a run could do six times it (each setup here is under 10⁷, the six
/// are over). Now `train` counts its agent and names itself, and `paper`'s setups share
/// one limit: refused up front when the six are certain to pass it, stopped when their
/// count does.
#[test]
fn train_and_paper_are_bounded_in_their_own_names() {
    let train = json!({"preset": "four-rooms-wall", "set": "A",
        "agent": {"episodes": 2000, "cap": 1000}});
    let (code, _, err) = limited(50_000, "train", &train);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("options-playground: train: the work counted as it ran")
            && err.contains("lower agent.episodes, agent.cap or the world's size"),
        "{err}"
    );
    let learned = json!({"preset": "four-rooms-wall", "set": "A+L",
        "agent": {"episodes": 20, "cap": 100}});
    let (code, _, err) = limited(100, "train", &learned);
    assert_eq!(code, 2);
    assert!(err.starts_with("options-playground: train: "), "{err}");
    let dir = std::env::temp_dir().join(format!("op-paper-limit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let paper = json!({"out_dir": dir.to_str().unwrap(), "change": {"agent": {"episodes": 40}}});
    let (code, _, err) = limited(10_000, "paper", &paper);
    assert_eq!(code, 2);
    assert!(
        err.starts_with(
            "options-playground: paper: the six setups: at least 2.40e4 work units is over the limit of 1e4"
        ),
        "{err}"
    );
    let (code, _, err) = limited(10_000_000, "paper", &paper);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("options-playground: paper: the work counted as it ran")
            && err.contains("run the setups as a sweep"),
        "{err}"
    );
    // Nothing was written: the files come after the work.
    assert!(std::fs::read_dir(&dir).map_or(true, |d| d.count() == 0));
    let (code, out, err) = limited(100_000_000, "paper", &paper);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"claims\""));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 33: the waypoint expert solves a goal MDP per waypoint in every repetition; an
/// experiment charges them (10 units per state each) before its demonstrations. On a
/// 64² room (3 844 states) 16 waypoints are 615 040 units a repetition, far over a limit
/// that the same run without waypoints keeps within.
#[test]
fn the_waypoint_expert_s_goal_solves_are_charged_to_the_experiment() {
    let waypoints: Vec<Value> = (0..16).map(|i| json!([2 + 3 * i, 10])).collect();
    let base = json!({"preset": "open-room", "size": [64, 64], "sets": ["A+BC"],
        "repetitions": 1, "agent": {"episodes": 1, "cap": 50}, "demos": {"count": 2, "cap": 200}});
    let (code, _, err) = limited(400_000, "experiment", &base);
    assert_eq!(code, 0, "{err}");
    let mut planted = base.clone();
    planted["demos"]["waypoints"] = json!(waypoints);
    let (code, out, err) = limited(400_000, "experiment", &planted);
    assert_eq!(code, 2, "{out}");
    assert!(
        err.contains("the work counted as it ran") && err.contains("over the limit of 4e5"),
        "{err}"
    );
}
