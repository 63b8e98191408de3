//! Throughput of the learning loop and the time of the paper's experiment set.
//!
//! `cargo run --release --example bench_agents [-- --quick] [--threads N] [--skip-paper]`

use std::time::Instant;

/// This thread's time on a CPU in seconds (Linux: /proc/thread-self/schedstat), so the
/// rates stay meaningful when other jobs share the cores. `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

use options_playground::agents::{Agent, AgentParams, Tables};
use options_playground::grid::{Preset, FOUR_ROOMS_HALLWAYS};
use options_playground::mdp::{Dynamics, Mdp};
use options_playground::options::build_options;
use options_playground::plan::PlanParams;

fn throughput(name: &str, t: &Tables, episodes: u32) {
    let params = AgentParams::default();
    let (mut best, mut best_cpu) = (0.0f64, 0.0f64);
    for round in 0..3 {
        let mut agent = Agent::new(t, params, 42 + round);
        let cpu0 = cpu_seconds();
        let start = Instant::now();
        let mut steps = 0u64;
        for _ in 0..episodes {
            steps += agent.episode().steps as u64;
        }
        let secs = start.elapsed().as_secs_f64();
        best = best.max(steps as f64 / secs);
        if let (Some(a), Some(b)) = (cpu0, cpu_seconds()) {
            best_cpu = best_cpu.max(steps as f64 / (b - a));
        }
        if round == 2 {
            println!(
                "{name:>6}: {:>6.1} M steps/s wall, {:>6.1} M steps/s on-CPU (best of 3; {steps} steps, {:.1} steps/episode)",
                best / 1e6,
                best_cpu / 1e6,
                steps as f64 / episodes as f64
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mdp = Mdp::new(
        &Preset::FourRoomsPond.grid(None, 0).unwrap(),
        Dynamics::default(),
    )
    .unwrap();
    let hall: Vec<_> = FOUR_ROOMS_HALLWAYS
        .iter()
        .map(|&c| mdp.state_at(c).unwrap())
        .collect();
    let h = build_options(&mdp, &hall, 50.0, PlanParams::default()).unwrap();
    let episodes = if args.iter().any(|a| a == "--quick") {
        3000
    } else {
        30_000
    };
    throughput("A", &Tables::new(&mdp, true, &[]).unwrap(), episodes);
    // A stand-in L: two hallways and the destination (what the learner typically finds).
    let l = build_options(
        &mdp,
        &[hall[0], hall[1], mdp.destination()],
        50.0,
        PlanParams::default(),
    )
    .unwrap();
    throughput("A+L", &Tables::new(&mdp, true, &l).unwrap(), episodes);
    throughput("A+H", &Tables::new(&mdp, true, &h).unwrap(), episodes);
    throughput("H", &Tables::new(&mdp, false, &h).unwrap(), episodes / 10);
}
