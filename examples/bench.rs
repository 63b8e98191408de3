//! The native benchmark suite: `cargo run --release --example bench [-- --big]`, or one
//! kernel once: `-- --grid NAME [goals|learn|learn-all]`.
//! Prints a Markdown table; `scripts/bench.mjs` runs the same kernels in wasm.

use std::time::Instant;

use options_playground::bench;

/// Median wall time of one repetition in milliseconds, with enough repetitions to
/// last about `budget_ms`.
fn time(budget_ms: f64, mut f: impl FnMut(u32) -> f64) -> f64 {
    let t = Instant::now();
    f(1);
    let once = t.elapsed().as_secs_f64() * 1e3;
    let reps = ((budget_ms / once.max(1e-3)) as u32).clamp(1, 1000);
    let mut samples: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f(reps.div_ceil(5).max(1)));
            t.elapsed().as_secs_f64() * 1e3 / reps.div_ceil(5).max(1) as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let big = args.iter().any(|a| a == "--big");
    // `--grid NAME`: only the goal solves on that grid, once (for the slow, big grids).
    if let Some(i) = args.iter().position(|a| a == "--grid") {
        let g = &args[i + 1];
        let kernel = args.get(i + 2).map_or("goals", |s| s.as_str());
        let t = Instant::now();
        bench::kernel(kernel, g, 1).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "| {kernel} | {g} | {} | {ms:.0} |",
            bench::states(g).unwrap()
        );
        return;
    }
    println!("| kernel | grid | states | native ms |");
    println!("|---|---|---:|---:|");
    for g in ["four-rooms-pond", "four-rooms-wall"] {
        let ms = time(300.0, |r| bench::plan(g, r).unwrap());
        println!(
            "| value iteration (task, 1e-10) | {g} | {} | {ms:.4} |",
            bench::states(g).unwrap()
        );
    }
    let mut grids = vec![
        "four-rooms-pond",
        "open-16",
        "maze-16",
        "open-32",
        "maze-32",
        "rooms-32",
    ];
    if big {
        grids.extend(["open-64", "maze-64", "rooms-64", "open-128", "maze-128"]);
    }
    for &g in &grids {
        let ms = time(300.0, |r| bench::goal_solves(g, 1e-8, r).unwrap());
        println!(
            "| all goal solves (1e-8) | {g} | {} | {ms:.2} |",
            bench::states(g).unwrap()
        );
    }
    let mut worlds = vec!["four-rooms-pond", "open-32", "maze-32", "pondrooms-32"];
    if big {
        worlds.extend(["open-64", "maze-64", "pondrooms-64", "open-128", "maze-128"]);
    }
    for g in worlds {
        let ms = time(300.0, |r| bench::learn_pipeline(g, false, None, r).unwrap());
        println!(
            "| options pipeline, cold | {g} | {} | {ms:.2} |",
            bench::states(g).unwrap()
        );
    }
    let mut all = vec!["four-rooms-pond", "open-32", "pondrooms-32", "rooms-32"];
    if big {
        all.extend(["pondrooms-64", "rooms-64"]);
    }
    for g in all {
        let ms = time(300.0, |r| bench::learn_pipeline(g, true, None, r).unwrap());
        println!(
            "| options pipeline, every goal solved | {g} | {} | {ms:.2} |",
            bench::states(g).unwrap()
        );
    }
    let mut warm = vec!["four-rooms-pond", "pondrooms-32"];
    if big {
        warm.push("pondrooms-64");
    }
    for g in warm {
        // The first call fills the kept bank; the timed ones reuse it.
        let mut kept = options_playground::options::KeptBank::new();
        let ms = time(300.0, |r| {
            bench::learn_pipeline(g, true, Some(&mut kept), r).unwrap()
        });
        println!(
            "| options pipeline, every goal needed, bank kept from the call before | {g} | {} | {ms:.2} |",
            bench::states(g).unwrap()
        );
    }
    for set in ["A", "A+H", "A+L"] {
        let mut best = 0.0f64;
        for _ in 0..3 {
            let t = Instant::now();
            let steps = bench::agent_steps(set, 10).unwrap();
            best = best.max(steps / t.elapsed().as_secs_f64() / 1e6);
        }
        println!("| Q-learning {set}, M primitive steps/s (best of 3) | four-rooms-pond | 121 | {best:.1} |");
    }
}
