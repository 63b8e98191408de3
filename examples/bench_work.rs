//! The work counter's units against time: `cargo run --release --example bench_work`.
//!
//! A work unit is meant to be one primitive step of the learning loop. This measures,
//! on one thread, the time of a unit in each kind of counted work (agent steps, the
//! learner, each discovery method on a few worlds) and prints it beside the time of a
//! step: a ratio near 1 means the counter's limit (10^11 units) is ≈ the same time
//! whatever the work. The constants the methods' files use come from this table.

use std::time::Instant;

use options_playground::agents::SetSpec;
use options_playground::api::{self, Request};
use options_playground::discover::{
    betweenness, bpe, changepoint, covering, ddo, diverse_density, eigenoptions, visits,
};
use options_playground::experiment::{Control, Experiment, Runner, WorkCounter};
use serde_json::{json, Value};

fn world(v: Value) -> api::World {
    let Value::Object(mut m) = v else {
        unreachable!()
    };
    api::World::take(&mut m).unwrap()
}

/// Seconds and work units of an experiment of `sets` on `w`, one thread.
fn experiment(w: &api::World, sets: &[&str], reps: u32, episodes: u32, cap: u32) -> (f64, u64) {
    let mut exp = Experiment {
        sets: sets.iter().map(|s| SetSpec::named(s).unwrap()).collect(),
        repetitions: reps,
        ..Experiment::default()
    };
    exp.agent.episodes = episodes;
    exp.agent.cap = cap;
    let learner = api::learner_from(&Value::Null).unwrap();
    let t = Instant::now();
    let runner = Runner::new(&w.mdp, &w.hand_subgoals, &exp, Some(&*learner)).unwrap();
    runner.run(0..reps, 1, &Control::default()).unwrap();
    (t.elapsed().as_secs_f64(), runner.work_used())
}

/// A counted run: given the counter's charge, it does its work.
type Counted<'a> = &'a dyn Fn(&mut dyn FnMut(u64) -> options_playground::Result<()>);

fn row(what: &str, secs: f64, units: u64, step_ns: f64) {
    let ns = secs * 1e9 / units.max(1) as f64;
    println!(
        "| {what} | {:.3} s | {units:.3e} | {ns:.2} ns | {:.2} |",
        secs,
        ns / step_ns
    );
}

fn main() {
    println!("| work | time | units | per unit | ÷ step |\n|---|---:|---:|---:|---:|");
    let rooms = world(json!({"preset": "four-rooms-wall"}));
    let (secs, units) = experiment(&rooms, &["A"], 20, 3000, 10000);
    let step_ns = secs * 1e9 / units as f64;
    row("agent steps, A, four rooms", secs, units, step_ns);
    for size in [64, 128] {
        let open = world(json!({"preset": "open-room", "size": [size, size]}));
        let (secs, units) = experiment(&open, &["L"], 8, 1, 1);
        row(
            &format!("learner, L, open {size}² (end-state shortcut)"),
            secs,
            units,
            step_ns,
        );
    }
    let ponds = world(json!({"preset": "four-rooms-pond", "size": [64, 64]}));
    let (secs, units) = experiment(&ponds, &["L"], 2, 1, 1);
    row(
        "learner, L, pond rooms 64² (every goal)",
        secs,
        units,
        step_ns,
    );
    for (name, v) in [
        ("open 64²", json!({"preset": "open-room", "size": [64, 64]})),
        ("maze 64²", json!({"preset": "maze", "size": [64, 64]})),
        ("open 96²", json!({"preset": "open-room", "size": [96, 96]})),
    ] {
        let w = world(v);
        let m = &w.mdp;
        let method = |what: &str, f: Counted| {
            let c = WorkCounter::new("bench");
            let t = Instant::now();
            f(&mut |u| c.charge(u));
            row(
                &format!("{what}, {name}"),
                t.elapsed().as_secs_f64(),
                c.used(),
                step_ns,
            );
        };
        method("betweenness", &|c| {
            betweenness::subgoals_counted(m, 4, c).unwrap();
        });
        method("covering k = 4", &|c| {
            covering::covering_counted(m, 4, c).unwrap();
        });
        method("eigenoptions k = 4", &|c| {
            eigenoptions::eigenoptions_counted(m, 4, c).unwrap();
        });
        let plan = options_playground::plan::Planner::solve(m, &Default::default()).unwrap();
        let demos = options_playground::demos::generate(m, &plan, &Default::default(), 1)
            .unwrap()
            .demos;
        let dd = diverse_density::DdParams {
            walks: 200,
            walk_cap: 2000,
            ..Default::default()
        };
        method("diverse density 200 × 2000", &|c| {
            diverse_density::subgoals_counted(m, &demos, 4, &dd, 1, c).unwrap();
        });
        method("visit frequency", &|c| {
            visits::subgoals_counted(m, &demos, 4, visits::Initiation::Precede, c).unwrap();
        });
        let p = ddo::DdoParams {
            iterations: 100,
            tolerance: 0.0,
            ..Default::default()
        };
        method("DDO k = 4, 100 iterations", &|c| {
            ddo::fit_counted(m, &demos, &p, 1, c).unwrap();
        });
        let fifty = options_playground::demos::generate(
            m,
            &plan,
            &options_playground::demos::DemoParams {
                count: 50,
                ..Default::default()
            },
            1,
        )
        .unwrap()
        .demos;
        method("changepoint, 50 demonstrations", &|c| {
            let found = changepoint::segment_all(m, &fifty, &Default::default(), &mut *c).unwrap();
            changepoint::subgoals(m, &fifty, &found, 4, 1, c).unwrap();
        });
        let seqs = bpe::sequences(&fifty);
        method("BPE 10 merges, 50 demonstrations", &|c| {
            bpe::encode(&seqs, 10, 4, c).unwrap();
        });
    }
}
