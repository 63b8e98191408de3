//! Throughput of the learning loop and the time of the paper's experiment set.
//!
//! `cargo run --release --example bench_agents [-- --quick] [--kernels all|NAME,…]
//! [--threads N] [--paper]`
//!
//! Prints the CPU (from /proc/cpuinfo) and the kernel set the agents run (the best the
//! CPU has, or the one `OPTIONS_PLAYGROUND_KERNELS` names); then, per option set on
//! `four-rooms-pond`, primitive steps per second on one core over the work of an
//! experiment (10 fresh agents × 3000 episodes each, so the long exploring episodes at
//! the start count as they do in the paper's runs) (wall clock and this thread's on-CPU
//! time, which stays meaningful when the cores are shared), an estimate of the core's
//! clock from a dependent multiply chain and so the cycles per step; a random walk
//! through the same MDP (the simulation alone, no learning) as the floor; and with
//! `--paper` the time of the six paper experiments (`--quick`: 20 × 300; otherwise the
//! full 200 × 3000) on `--threads` threads (2).
//!
//! `--kernels all` (or a list such as `sse2,avx2`) measures each of those kernel sets
//! the CPU runs, alternately within every round (set after set, round after round), so
//! all see the same machine load; each line then names its set.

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

use options_playground::agents::tables::{Kernels, KERNELS_ENV};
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

/// One round of an option set on a kernel set: 10 fresh agents × `episodes`. Returns the
/// steps, the wall-clock seconds and the on-CPU seconds.
fn round(t: &Tables, episodes: u32, k: Kernels) -> (u64, f64, Option<f64>) {
    let params = AgentParams::default();
    let cpu0 = cpu_seconds();
    let start = Instant::now();
    let mut steps = 0;
    for seed in 42..52 {
        let mut agent = Agent::new(t, params, seed).with_kernels(k).unwrap();
        // As the experiments run them (`Agent::episodes`).
        agent.episodes(episodes, |_, ep| {
            steps += ep.steps as u64;
            true
        });
    }
    let secs = start.elapsed().as_secs_f64();
    (steps, secs, cpu0.zip(cpu_seconds()).map(|(a, b)| b - a))
}

/// Measures every option set of `sets` on every kernel set of `kernels`, alternately,
/// [`ROUNDS`] rounds, and prints the best round of each (and the range of the on-CPU
/// rates over the rounds).
fn throughput(sets: &[(&str, Tables, u32)], kernels: &[Kernels], hz: Option<f64>) {
    let n = sets.len() * kernels.len();
    let (mut wall, mut cpu) = (vec![Vec::new(); n], vec![Vec::new(); n]);
    let mut steps = vec![0u64; n];
    for _ in 0..ROUNDS {
        for (i, (_, t, episodes)) in sets.iter().enumerate() {
            for (j, &k) in kernels.iter().enumerate() {
                let (st, secs, on_cpu) = round(t, *episodes, k);
                let c = i * kernels.len() + j;
                steps[c] = st;
                wall[c].push(st as f64 / secs);
                if let Some(cs) = on_cpu {
                    cpu[c].push(st as f64 / cs);
                }
            }
        }
    }
    let best = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let least = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    for (i, (name, _, episodes)) in sets.iter().enumerate() {
        for (j, &k) in kernels.iter().enumerate() {
            let c = i * kernels.len() + j;
            let label = if kernels.len() > 1 {
                format!("{name} {:>6}", k.name())
            } else {
                name.to_string()
            };
            let best_cpu = best(&cpu[c]);
            let cycles = hz.map_or(String::new(), |h| {
                format!(", {:.1} cycles/step", h / best_cpu)
            });
            println!(
                "{label:>13}: {:>6.1} M steps/s wall, {:>6.1} M steps/s on-CPU{cycles} (best of {ROUNDS}, rounds {:.1}–{:.1}; 10 fresh agents × {episodes} episodes: {} steps, {:.1} per episode)",
                best(&wall[c]) / 1e6,
                best_cpu / 1e6,
                least(&cpu[c]) / 1e6,
                best_cpu / 1e6,
                steps[c],
                steps[c] as f64 / (10 * episodes) as f64
            );
        }
    }
}

/// The CPU's model name, from /proc/cpuinfo where there is one.
fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// The kernel sets `--kernels` names (`all`: every set the CPU runs), or the one the
/// agents take by default.
fn kernel_sets(args: &[String]) -> Vec<Kernels> {
    let Some(list) = args
        .iter()
        .position(|a| a == "--kernels")
        .map(|i| args.get(i + 1).map_or("", |s| s.as_str()))
    else {
        return vec![Kernels::from_env().unwrap_or_else(|e| fail(&e))];
    };
    if list == "all" {
        return Kernels::detected();
    }
    list.split(',')
        .map(|name| Kernels::by_name(name).unwrap_or_else(|e| fail(&format!("--kernels: {e}"))))
        .collect()
}

fn fail(message: &str) -> ! {
    eprintln!("bench_agents: {message}");
    std::process::exit(2)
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
    let kernels = kernel_sets(&args);
    let names = |ks: &[Kernels]| ks.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ");
    println!(
        "cpu: {}; kernel sets: {} measured, {} by default ({}), this CPU runs {}",
        cpu_name(),
        names(&kernels),
        Kernels::from_env().map_or_else(|e| e, |k| k.name().to_string()),
        match std::env::var(KERNELS_ENV) {
            Ok(v) if !v.trim().is_empty() => format!("{KERNELS_ENV}={v}"),
            _ => "the best this CPU runs".to_string(),
        },
        names(&Kernels::detected()),
    );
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
    // A stand-in L: two hallways and the destination (what the learner typically finds).
    let l = build_options(
        &mdp,
        &[hall[0], hall[1], mdp.destination()],
        50.0,
        PlanParams::default(),
    )
    .unwrap();
    let sets = [
        ("A", Tables::new(&mdp, true, &[]).unwrap(), episodes),
        ("A+L", Tables::new(&mdp, true, &l).unwrap(), episodes),
        ("A+H", Tables::new(&mdp, true, &h).unwrap(), episodes),
        ("H", Tables::new(&mdp, false, &h).unwrap(), episodes / 10),
    ];
    throughput(&sets, &kernels, hz);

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
            "overwrite": true,
        });
        let start = Instant::now();
        // The stage writes its files through a folder, as the command line does.
        let mut folder = options_playground::cli::files::Folder::new();
        let mut bank = options_playground::api::KeptBank::new();
        options_playground::api::run_with_files(&mut bank, "paper", &req.to_string(), &mut folder)
            .expect("paper stage");
        folder.write().expect("the paper's files");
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
