//! Throughput of the learning loop and the time of the paper's experiment set.
//!
//! `cargo run --release --example bench_agents [-- --quick] [--threads N] [--paper]`
//!
//! Prints, per option set on `four-rooms-pond`, primitive steps per second on one core
//! over the work of an experiment (10 fresh agents × 3000 episodes each, so the long
//! exploring episodes at the start count as they do in the paper's runs)
//! (wall clock and this thread's on-CPU time, which stays meaningful when the cores
//! are shared), an estimate of the core's clock from a dependent multiply chain and so
//! the cycles per step; a random walk through the same MDP (the simulation alone, no
//! learning) as the floor; and with `--paper` the time of the six paper experiments
//! (`--quick`: 20 × 300; otherwise the full 200 × 3000) on `--threads` threads (2).

use std::time::Instant;

/// This thread's time on a CPU in seconds (`CLOCK_THREAD_CPUTIME_ID`, exact to the
/// nanosecond), so the rates stay meaningful when other jobs share the cores. (The
/// benchmark once read /proc/thread-self/schedstat, which is brought up to date only
/// at scheduler ticks: on the 8 ms of A∪L's work it could only say 2 or 3 ticks.)
fn cpu_seconds() -> Option<f64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec for the call to write.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
}

use options_playground::agents::{Agent, AgentParams, Tables};
use options_playground::grid::{Preset, FOUR_ROOMS_HALLWAYS};
use options_playground::mdp::{Dynamics, Mdp};
use options_playground::options::build_options;
use options_playground::plan::PlanParams;

/// Cycles per second of this core, from a dependent chain of shift, xor and 64-bit
/// multiply (1 + 1 + 3 = 5 cycles per link on every x86-64 core of the last decade,
/// and not foldable by the compiler), timed on-CPU.
fn clock_hz() -> Option<f64> {
    let n = 200_000_000u64;
    let c0 = cpu_seconds()?;
    let mut x = std::hint::black_box(0x9e37_79b9_7f4a_7c15u64);
    for _ in 0..n {
        x = (x ^ (x >> 29)).wrapping_mul(0x2545_f491_4f6c_dd1d);
    }
    std::hint::black_box(x);
    Some(5.0 * n as f64 / (cpu_seconds()? - c0))
}

/// The simulation alone: uniformly random primitive moves through the noise to the
/// destination, same sampler, no Q. Returns on-CPU steps per second.
fn random_walk(mdp: &Mdp) -> Option<f64> {
    use options_playground::mdp::sample_direction;
    use options_playground::mdp::Action;
    use options_playground::rng::Rng;
    let mut rng = Rng::new(5);
    let next = mdp.next();
    let dest = mdp.destination().0;
    let p = mdp.dynamics().p_intended;
    let c0 = cpu_seconds()?;
    let mut steps = 0u64;
    let mut s = 60u32;
    while steps < 200_000_000 {
        let a = Action::ALL[(rng.next_u64() >> 62) as usize];
        s = next[s as usize][sample_direction(a, rng.unit(), p)];
        steps += 1;
        if s == dest {
            s = 60;
        }
    }
    std::hint::black_box(s);
    Some(steps as f64 / (cpu_seconds()? - c0))
}

/// Rounds per set: every round is the same work (the same ten seeds), so the best
/// round is the one the rest of the machine disturbed least.
const ROUNDS: u32 = 7;

fn throughput(name: &str, t: &Tables, episodes: u32, hz: Option<f64>) {
    let params = AgentParams::default();
    let (mut best, mut best_cpu) = (0.0f64, 0.0f64);
    let mut steps = 0u64;
    for _ in 0..ROUNDS {
        let cpu0 = cpu_seconds();
        let start = Instant::now();
        steps = 0;
        for k in 0..10 {
            let mut agent = Agent::new(t, params, 42 + k);
            // As the experiments run them (`Agent::episodes`).
            agent.episodes(episodes, |_, ep| {
                steps += ep.steps as u64;
                true
            });
        }
        let secs = start.elapsed().as_secs_f64();
        best = best.max(steps as f64 / secs);
        if let (Some(a), Some(b)) = (cpu0, cpu_seconds()) {
            best_cpu = best_cpu.max(steps as f64 / (b - a));
        }
    }
    let cycles = hz.map_or(String::new(), |h| {
        format!(", {:.1} cycles/step", h / best_cpu)
    });
    println!(
        "{name:>6}: {:>6.1} M steps/s wall, {:>6.1} M steps/s on-CPU{cycles} (best of {ROUNDS}; 10 fresh agents × {episodes} episodes: {steps} steps, {:.1} per episode)",
        best / 1e6,
        best_cpu / 1e6,
        steps as f64 / (10 * episodes) as f64
    );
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
    let quick = args.iter().any(|a| a == "--quick");
    let episodes = if quick { 1_000 } else { 3_000 };
    let hz = clock_hz();
    if let Some(h) = hz {
        println!(
            "clock: {:.2} GHz (dependent shift-xor-multiply chain, on-CPU)",
            h / 1e9
        );
    }
    if let Some(rw) = random_walk(&mdp) {
        let cycles = hz.map_or(String::new(), |h| format!(", {:.1} cycles/step", h / rw));
        println!(
            "  walk: {:>6.1} M steps/s on-CPU{cycles} (simulation only, no learning)",
            rw / 1e6
        );
    }
    throughput("A", &Tables::new(&mdp, true, &[]).unwrap(), episodes, hz);
    // A stand-in L: two hallways and the destination (what the learner typically finds).
    let l = build_options(
        &mdp,
        &[hall[0], hall[1], mdp.destination()],
        50.0,
        PlanParams::default(),
    )
    .unwrap();
    throughput("A+L", &Tables::new(&mdp, true, &l).unwrap(), episodes, hz);
    throughput("A+H", &Tables::new(&mdp, true, &h).unwrap(), episodes, hz);
    throughput(
        "H",
        &Tables::new(&mdp, false, &h).unwrap(),
        episodes / 10,
        hz,
    );

    if args.iter().any(|a| a == "--paper") {
        let threads: usize = args
            .iter()
            .position(|a| a == "--threads")
            .and_then(|i| args.get(i + 1))
            .and_then(|t| t.parse().ok())
            .unwrap_or(2);
        let dir = std::env::temp_dir().join("bench-agents-paper");
        let req = serde_json::json!({
            "scale": if quick { "quick" } else { "full" },
            "out_dir": dir.display().to_string(),
            "threads": threads,
        });
        let start = Instant::now();
        options_playground::api::run("paper", &req.to_string()).expect("paper stage");
        println!(
            "paper set ({}, {threads} threads): {:.1} s wall; files in {}",
            if quick {
                "quick 20 × 300"
            } else {
                "full 200 × 3000"
            },
            start.elapsed().as_secs_f64(),
            dir.display()
        );
    }
}
