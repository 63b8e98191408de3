//! The learning pipeline of §3, cold (empty policy bank), stage by stage:
//! candidate policies (every goal of the demonstrated components), consistency table
//! and segmentation of 4 demonstrations, Δ distances among L, DBSCAN and selection.
//!
//! `cargo run --release --example bench_options [-- --skip-128] [--reps N]
//! [--only WORLD] [--learn-only]`
//!
//! `--learn-only` times only `learn()` (cold, with its end-state shortcut) and skips
//! the full computation of every goal; `--only` runs one world kind (`open-room`,
//! `maze`, `pond-rooms`, `four-rooms-pond`). `pond-rooms` is an open room with a
//! cross of ponds (reward −50) and four gaps. "reached" counts the demonstrations
//! that reach the destination within the cap.
//!
//! Worlds: four-rooms-pond, and 32×32, 64×64, 128×128 open rooms and mazes (maze seed
//! 1). Each figure is the median over `--reps` runs (default 3; 1 for 128×128).

use std::time::{Duration, Instant};

use options_playground::demos::{generate, DemoParams};
use options_playground::grid::{Cell, Coord, Grid, Preset};
use options_playground::mdp::{Dynamics, Mdp};
use options_playground::options::distance::{distances_among, DeltaGraph};
use options_playground::options::segment::{segment_all, ConsistencyTable};
use options_playground::options::{dbscan, learn, needed_goals, LearnParams, PolicyBank};
use options_playground::plan::{PlanParams, Planner};
use options_playground::rng::Rng;

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// A painted four-rooms: ponds across the middle row and column of an open room, with
/// a gap (hallway) in each of the four arms. Demonstrations avoid the ponds, which
/// the option MDPs do not know about, so no single option explains them and every
/// goal has to be solved.
fn pond_cross(grid: &mut Grid) {
    let (w, h) = (grid.width(), grid.height());
    let (mr, mc) = (h / 2, w / 2);
    for col in 1..w - 1 {
        if col != w / 4 && col != 3 * w / 4 {
            grid.set_cell(Coord::new(mr, col), Cell::Pond).unwrap();
        }
    }
    for row in 1..h - 1 {
        if row != h / 4 && row != 3 * h / 4 && row != mr {
            grid.set_cell(Coord::new(row, mc), Cell::Pond).unwrap();
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let skip_128 = args.iter().any(|a| a == "--skip-128");
    let learn_only = args.iter().any(|a| a == "--learn-only");
    let only: Option<String> = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let mut worlds = vec![("four-rooms-pond", Preset::FourRoomsPond, None)];
    for side in [32, 64, 128] {
        if side == 128 && skip_128 {
            continue;
        }
        worlds.push(("open-room", Preset::OpenRoom, Some((side, side))));
        worlds.push(("maze", Preset::Maze, Some((side, side))));
        worlds.push(("pond-rooms", Preset::OpenRoom, Some((side, side))));
    }
    println!(
        "{:<16} {:>9} {:>6} {:>6} {:>7} {:>11} {:>9} {:>8} {:>8} {:>10} {:>10} {:>6} {:>4} {:>7}",
        "world",
        "size",
        "states",
        "steps",
        "reached",
        "policies",
        "segment",
        "dist",
        "dbscan",
        "full ms",
        "learn ms",
        "solved",
        "|L|",
        "sweeps"
    );
    let params = LearnParams::default();
    for (name, preset, size) in worlds {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let mut grid = preset.grid(size, 1).unwrap();
        if name == "pond-rooms" {
            pond_cross(&mut grid);
        }
        let mut dynamics = Dynamics::default();
        if name == "pond-rooms" {
            // Ponds costly enough that the expert walks round them where it can.
            dynamics.rewards.pond = -50.0;
        }
        let mdp = Mdp::new(&grid, dynamics).unwrap();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        // A cap high enough that demonstrations reach the destination even in a
        // 128×128 maze (the default cap of 1000 stops them half way there): 4·S.
        let demo_params = DemoParams {
            count: 4,
            cap: 4 * mdp.n_states(),
            ..DemoParams::default()
        };
        let demos = generate(&mdp, &plan, &demo_params, 1).unwrap().demos;
        let steps: usize = demos.iter().map(|d| d.len()).sum();
        let reached = demos.iter().filter(|d| d.reached(&mdp)).count();
        let reps = if size.is_some_and(|s| s.0 >= 128) {
            1
        } else {
            reps
        };
        let (mut t_pol, mut t_seg, mut t_dist, mut t_db, mut t_all) =
            (vec![], vec![], vec![], vec![], vec![]);
        let mut l_size = 0;
        let mut solved = 0;
        let mut sweeps = 0.0;
        for _ in 0..reps {
            if learn_only {
                let t5 = Instant::now();
                let learned = learn(&mdp, &demos, &params, 1).unwrap();
                t_all.push(ms(t5.elapsed()));
                solved = learned.goals_solved;
                l_size = learned.candidates.len();
                for v in [&mut t_pol, &mut t_seg, &mut t_dist, &mut t_db] {
                    v.push(f64::NAN);
                }
                continue;
            }
            let t0 = Instant::now();
            let mut bank = PolicyBank::new(&mdp, params.c, params.goal_plan).unwrap();
            let goals = needed_goals(&mdp, &demos);
            bank.ensure(&mdp, &goals).unwrap();
            let t1 = Instant::now();
            let table = ConsistencyTable::new(&mdp, &bank, &goals, &demos, params.consistency);
            let all: Vec<usize> = (0..goals.len()).collect();
            let segs = segment_all(
                &mdp,
                &table,
                &all,
                &demos,
                params.tie_break,
                &mut Rng::new(0),
            );
            let mut l: Vec<_> = segs.iter().flatten().filter_map(|s| s.subgoal).collect();
            l.sort();
            l.dedup();
            let t2 = Instant::now();
            let d = distances_among(&DeltaGraph::new(&mdp), &l).unwrap();
            let t3 = Instant::now();
            let keys: Vec<u32> = l.iter().map(|s| s.0).collect();
            let c = dbscan(&d, &keys, params.eps, params.min_points).unwrap();
            std::hint::black_box(&c);
            let t4 = Instant::now();
            t_pol.push(ms(t1 - t0));
            t_seg.push(ms(t2 - t1));
            t_dist.push(ms(t3 - t2));
            t_db.push(ms(t4 - t3));
            l_size = l.len();
            sweeps = bank.sweeps as f64 / goals.len().div_ceil(4) as f64;
            // The public entry point, cold, end to end (selection included).
            let t5 = Instant::now();
            let learned = learn(&mdp, &demos, &params, 1).unwrap();
            t_all.push(ms(t5.elapsed()));
            solved = learned.goals_solved;
            assert_eq!(learned.candidates, l, "the pipeline above is learn()'s");
        }
        let full: f64 = [&t_pol, &t_seg, &t_dist, &t_db]
            .iter()
            .map(|v| median(v.to_vec()))
            .sum();
        let size_s = size.map_or("13×13".to_string(), |(w, h)| format!("{w}×{h}"));
        println!(
            "{:<16} {:>9} {:>6} {:>6} {:>7} {:>11.1} {:>9.2} {:>8.2} {:>8.3} {:>10.1} {:>10.1} {:>6} {:>4} {:>7.0}",
            name,
            size_s,
            mdp.n_states(),
            steps,
            format!("{reached}/4"),
            median(t_pol),
            median(t_seg),
            median(t_dist),
            median(t_db),
            full,
            median(t_all),
            solved,
            l_size,
            sweeps
        );
    }
}
