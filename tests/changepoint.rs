//! Changepoint segmentation (CP, `discover::changepoint`) against independent truth:
//! the run-length recursion against brute-force enumeration of every segmentation,
//! the boundaries against the waypoint expert's planted switches, bad input by name,
//! and the sets in an experiment.

use options_playground::api;
use options_playground::demos::{generate, DemoParams, Waypoints};
use options_playground::discover::changepoint::{self, ChangepointParams};
use options_playground::discover::planted;
use options_playground::grid::Preset;
use options_playground::mdp::{Dynamics, Mdp};
use options_playground::plan::{PlanParams, Planner};
use options_playground::rng::Rng;
use serde_json::{json, Value};

// ---------------------------------------------------------------------------
// The recursion against brute force.

/// m(i, j): the marginal likelihood of steps i..j as one segment, its goal drawn
/// uniformly from the table's `g` goals (the product-partition model's segment
/// likelihood, computed directly from its definition).
fn segment_marginal(table: &[f64], g: usize, i: usize, j: usize) -> f64 {
    (0..g)
        .map(|goal| (i..j).map(|t| table[t * g + goal]).product::<f64>() / g as f64)
        .sum()
}

/// The joint weight of a segmentation of steps 0..n (changepoints `cuts`): its prior
/// H^b (1 − H)^(n−1−b) times the product of its segments' marginals.
fn joint(table: &[f64], g: usize, n: usize, cuts: &[usize], h: f64) -> f64 {
    let b = cuts.len() as i32;
    let mut w = h.powi(b) * (1.0 - h).powi(n as i32 - 1 - b);
    let mut starts = vec![0];
    starts.extend(cuts);
    starts.push(n);
    for s in starts.windows(2) {
        w *= segment_marginal(table, g, s[0], s[1]);
    }
    w
}

/// Every segmentation of steps 0..n: its changepoints, ascending.
fn segmentations(n: usize) -> Vec<Vec<usize>> {
    (0u32..1 << (n - 1))
        .map(|mask| (1..n).filter(|&t| mask >> (t - 1) & 1 == 1).collect())
        .collect()
}

/// On random likelihood tables of 3–7 steps and 1–4 goals: the segment predictives
/// multiply to the segment marginals; P(r_t = r | x_0..t) equals the sum over every
/// segmentation of the first t + 1 steps whose last segment started at t − r, over the
/// sum of all; the MAP changepoints are the best of every segmentation.
#[test]
fn the_run_length_posterior_and_the_map_segmentation_match_brute_force() {
    let mut rng = Rng::new(33);
    for case in 0..300 {
        let n = 3 + rng.below(5) as usize;
        let g = 1 + rng.below(4) as usize;
        let h = [0.05, 0.3, 0.5, 0.8][case % 4];
        // Step likelihoods in (0, 1), some of them far apart so segments matter; every
        // other case from three values, as the model's (optimal, not, at the goal), so
        // that goals tie.
        let palette = [0.9, 0.03, 0.25];
        let table: Vec<f64> = (0..n * g)
            .map(|_| {
                let u = rng.unit();
                if case % 2 == 1 {
                    palette[rng.below(3) as usize]
                } else if rng.below(2) == 0 {
                    0.02 + 0.1 * u
                } else {
                    0.5 + 0.45 * u
                }
            })
            .collect();
        let lp = changepoint::log_predictives_plain(&table, g);
        // (Steps of these tables never fall 1e-30 behind: the pruned version drops no
        // goal here, and differs by rounding alone; on long demonstrations below.)
        let fast = changepoint::log_predictives(&table, g);
        for (a, b) in fast.iter().flatten().zip(lp.iter().flatten()) {
            assert!((a - b).abs() < 1e-13, "case {case}: {a} vs {b}");
        }
        for i in 0..n {
            for j in i..=n {
                let sum: f64 = (i..j).map(|t| lp[i][t - i]).sum();
                let direct = segment_marginal(&table, g, i, j);
                assert!(
                    (sum.exp() - direct).abs() <= 1e-12 * direct,
                    "case {case}: m({i}, {j})"
                );
            }
        }
        let post = changepoint::run_length_posterior(&lp, h);
        assert_eq!(post.len(), n);
        for t in 0..n {
            let mut by_r = vec![0.0; t + 1];
            for cuts in segmentations(t + 1) {
                let start = cuts.last().copied().unwrap_or(0);
                by_r[t - start] += joint(&table, g, t + 1, &cuts, h);
            }
            let z: f64 = by_r.iter().sum();
            assert_eq!(post[t].len(), t + 1);
            for r in 0..=t {
                assert!(
                    (post[t][r] - by_r[r] / z).abs() < 1e-12,
                    "case {case}: t {t} r {r}: {} vs {}",
                    post[t][r],
                    by_r[r] / z
                );
            }
        }
        let all = segmentations(n);
        let weights: Vec<f64> = all.iter().map(|c| joint(&table, g, n, c, h)).collect();
        let best = weights.iter().copied().fold(0.0, f64::max);
        let map = changepoint::map_changepoints(&lp, h);
        let w = joint(&table, g, n, &map, h);
        assert!(
            (w - best).abs() <= 1e-12 * best,
            "case {case}: MAP {map:?} weighs {w}, the best {best}"
        );
        // The same recursion in scaled products, from the fast predictives (the same
        // bits as the one-by-one version's).
        let pred = changepoint::predictives_counted(&table, g, &mut |_| Ok(())).unwrap();
        let one = changepoint::predictives_one_by_one(&table, g, &mut |_| Ok(())).unwrap();
        assert_eq!(bits(&pred), bits(&one), "case {case}");
        let scaled = changepoint::map_changepoints_scaled(&pred, h);
        let ws = joint(&table, g, n, &scaled, h);
        assert!(
            (ws - best).abs() <= 1e-12 * best,
            "case {case}: scaled MAP {scaled:?} weighs {ws}, the best {best}"
        );
        // Unique best (random tables): the same segmentation.
        let argmax = &all[weights.iter().position(|&x| x == best).unwrap()];
        if weights
            .iter()
            .filter(|&&x| (x - best).abs() <= 1e-9 * best)
            .count()
            == 1
        {
            assert_eq!(&map, argmax, "case {case}");
        }
    }
}

// ---------------------------------------------------------------------------
// Boundaries against the waypoint expert's planted switches.

/// CP's boundaries against one seed's planted switches (micro-averaged over its
/// demonstrations): the counts and the F1, within `t` steps.
fn planted_f1(mdp: &Mdp, ways: &[[u32; 2]], seed: u64, t: usize) -> planted::Boundaries {
    let plan = Planner::solve(mdp, &PlanParams::default()).unwrap();
    let params = DemoParams {
        count: 10,
        waypoints: Waypoints::new(ways).unwrap(),
        ..Default::default()
    };
    let set = generate(mdp, &plan, &params, seed).unwrap();
    let found =
        changepoint::segment_all(mdp, &set.demos, &ChangepointParams::default(), &mut |_| {
            Ok(())
        })
        .unwrap();
    // Per demonstration, its switches offset past the previous ones' steps, so that one
    // matching over the concatenation is the sum of the per-demonstration matchings.
    let (mut f, mut p, mut off) = (Vec::new(), Vec::new(), 0);
    for ((cuts, sw), d) in found.iter().zip(&set.switches).zip(&set.demos) {
        f.extend(cuts.iter().map(|c| c + off));
        // A start on the first waypoint switches at step 0, which no segmentation marks
        // (every segmentation starts there).
        p.extend(sw.iter().filter(|&&s| s > 0).map(|s| s + off));
        off += d.len() + 2 * t + 1;
    }
    planted::boundaries(&f, &p, t)
}

fn world(p: Preset, size: Option<(usize, usize)>) -> Mdp {
    Mdp::new(&p.grid(size, 0).unwrap(), Dynamics::default()).unwrap()
}

/// Waypoints that are detours (the far corners of four rooms, whose destination is
/// the top left; a dead end of a maze), with the paper's noise and the defaults
/// (hazard 0.05, β 4, ties first), within one step: F1 ≥ 0.9 on every seed of 20 and
/// ≥ 0.97 over all of them (measured: worst seeds 0.973 and 0.909, overall 0.995 and
/// 0.994; the misses are starts a step or two from the waypoint, whose short detour
/// the hazard's prior outweighs).
#[test]
fn boundaries_match_the_planted_switches_of_detour_waypoints() {
    let four = world(Preset::FourRoomsWall, None);
    let maze = world(Preset::Maze, Some((15, 11)));
    for (name, mdp, ways) in [
        ("four rooms", &four, vec![[11, 11], [1, 11]]),
        ("maze", &maze, vec![[1, 1]]),
    ] {
        let (mut m, mut f, mut p) = (0, 0, 0);
        for seed in 0..20 {
            let b = planted_f1(mdp, &ways, seed, 1);
            assert!(b.f1 >= 0.9, "{name} seed {seed}: {b:?}");
            (m, f, p) = (m + b.matched, f + b.found, p + b.planted);
        }
        let f1 = 2.0 * m as f64 / (f + p) as f64;
        assert!(
            f1 >= 0.97,
            "{name}: F1 {f1} ({m} of {f} found, {p} planted)"
        );
    }
}

/// Waypoints on the shortest path to the next one are invisible to a goal-directed
/// segmentation: four rooms' west hallway, then the south one, from the top-left room
/// (the shortest way to the south hallway passes the west one), explains both legs by
/// one goal. What the method finds is still mostly right (measured: precision 0.84,
/// recall 0.74, F1 0.79 over 20 seeds); the test holds F1 ≥ 0.75 and precision ≥ 0.8.
#[test]
fn waypoints_on_the_way_to_the_next_are_partly_invisible() {
    let four = world(Preset::FourRoomsWall, None);
    let (mut m, mut f, mut p) = (0, 0, 0);
    for seed in 0..20 {
        let b = planted_f1(&four, &[[6, 2], [10, 6]], seed, 1);
        (m, f, p) = (m + b.matched, f + b.found, p + b.planted);
    }
    let f1 = 2.0 * m as f64 / (f + p) as f64;
    assert!(f1 >= 0.75, "F1 {f1} ({m} of {f} found, {p} planted)");
    assert!(m as f64 / f as f64 >= 0.8, "precision: {m} of {f}");
    assert!(m < p, "some switches are invisible");
}

/// The pruned predictives against the plain ones on whole demonstrations (a 64² maze's
/// hundreds of steps, four rooms' waypoint legs; both tie rules): the same MAP
/// changepoints, its segments' log marginals within 1e-9.
#[test]
fn pruned_predictives_give_the_plain_segmentation() {
    use options_playground::mdp::StateId;
    use options_playground::options::{LearnParams, PolicyBank};
    let maze = world(Preset::Maze, Some((31, 31)));
    let four = world(Preset::FourRoomsWall, None);
    for (mdp, ways) in [(&maze, vec![]), (&four, vec![[11u32, 11u32], [1, 11]])] {
        let plan = Planner::solve(mdp, &PlanParams::default()).unwrap();
        let params = DemoParams {
            count: 6,
            waypoints: Waypoints::new(&ways).unwrap(),
            ..Default::default()
        };
        let demos = generate(mdp, &plan, &params, 5).unwrap().demos;
        let all: Vec<StateId> = (0..mdp.n_states() as u32).map(StateId).collect();
        let mut bank = PolicyBank::new(mdp, 50.0, LearnParams::default().goal_plan).unwrap();
        bank.ensure(mdp, &all).unwrap();
        for ties in [changepoint::Ties::First, changepoint::Ties::Share] {
            let p = ChangepointParams {
                ties,
                ..Default::default()
            };
            for d in &demos {
                let goals = changepoint::visited(d);
                let table = changepoint::likelihoods(&bank, d, &goals, &p);
                let plain = changepoint::log_predictives_plain(&table, goals.len());
                let fast = changepoint::log_predictives(&table, goals.len());
                let map = changepoint::map_changepoints(&plain, p.hazard);
                assert_eq!(map, changepoint::map_changepoints(&fast, p.hazard));
                let pred =
                    changepoint::predictives_counted(&table, goals.len(), &mut |_| Ok(())).unwrap();
                assert_eq!(map, changepoint::map_changepoints_scaled(&pred, p.hazard));
                // The MAP segments' own predictives agree.
                let mut starts = vec![0];
                starts.extend(&map);
                starts.push(d.len());
                for w in starts.windows(2) {
                    let (a, b) = (&plain[w[0]], &fast[w[0]]);
                    let (a, b) = (&a[..w[1] - w[0]], &b[..w[1] - w[0]]);
                    let (a, b): (f64, f64) = (a.iter().sum(), b.iter().sum());
                    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
                }
            }
        }
    }
}

/// The bits of predictives, to compare them exactly.
fn bits(p: &[Vec<f64>]) -> Vec<Vec<u64>> {
    p.iter()
        .map(|r| r.iter().map(|x| x.to_bits()).collect())
        .collect()
}

/// The fast predictives are the one-by-one version's bit for bit, and charge the same
/// work, on whole demonstrations: a 31² and a 64² maze, a slippery open room (many
/// goals leave the class at once), four rooms with waypoints, noisy and deterministic;
/// several seeds, β and both tie rules.
#[test]
fn fast_predictives_are_the_one_by_one_bits() {
    use options_playground::mdp::StateId;
    use options_playground::options::{LearnParams, PolicyBank};
    // The world, its waypoints and the probability of the intended move.
    let slippery = |p: Preset, size, p_intended| {
        let dynamics = Dynamics {
            p_intended,
            ..Default::default()
        };
        Mdp::new(&p.grid(size, 0).unwrap(), dynamics).unwrap()
    };
    let worlds = [
        (world(Preset::Maze, Some((31, 31))), vec![]),
        (world(Preset::Maze, Some((64, 64))), vec![]),
        (
            slippery(Preset::OpenRoom, Some((20, 20)), 0.4),
            vec![[3u32, 17u32]],
        ),
        (world(Preset::FourRoomsWall, None), vec![[11, 11], [1, 11]]),
        (
            slippery(Preset::FourRoomsWall, None, 1.0),
            vec![[6, 2], [10, 6]],
        ),
    ];
    let (mut compared, mut nans_checked) = (0, 0);
    for (w, (mdp, ways)) in worlds.iter().enumerate() {
        let plan = Planner::solve(mdp, &PlanParams::default()).unwrap();
        let all: Vec<StateId> = (0..mdp.n_states() as u32).map(StateId).collect();
        let mut bank = PolicyBank::new(mdp, 50.0, LearnParams::default().goal_plan).unwrap();
        bank.ensure(mdp, &all).unwrap();
        for seed in 0..3 {
            let params = DemoParams {
                count: if w == 1 { 2 } else { 4 },
                waypoints: Waypoints::new(ways).unwrap(),
                ..Default::default()
            };
            let demos = generate(mdp, &plan, &params, seed).unwrap().demos;
            for (beta, ties) in [
                (4.0, changepoint::Ties::First),
                (4.0, changepoint::Ties::Share),
                (1.0, changepoint::Ties::First),
                (12.0, changepoint::Ties::Share),
            ] {
                let p = ChangepointParams {
                    beta,
                    ties,
                    ..Default::default()
                };
                for d in &demos {
                    let goals = changepoint::visited(d);
                    let table = changepoint::likelihoods(&bank, d, &goals, &p);
                    let (mut a, mut b) = (0u64, 0u64);
                    let fast = changepoint::predictives_counted(&table, goals.len(), &mut |u| {
                        a += u;
                        Ok(())
                    })
                    .unwrap();
                    let one = changepoint::predictives_one_by_one(&table, goals.len(), &mut |u| {
                        b += u;
                        Ok(())
                    })
                    .unwrap();
                    assert_eq!(bits(&fast), bits(&one), "world {w} seed {seed} {p:?}");
                    assert_eq!(a, b, "world {w} seed {seed} {p:?}: the work");
                    // A predictive is a probability of a step given where its segment
                    // began: finite and positive, also after a segment's class of tied
                    // goals is empty and its rescales have run for hundreds of steps.
                    let bad = fast
                        .iter()
                        .flatten()
                        .filter(|x| !(x.is_finite() && **x > 0.0))
                        .count();
                    assert_eq!(
                        bad, 0,
                        "world {w} seed {seed} {p:?}: {bad} predictives not in (0, ∞)"
                    );
                    nans_checked += fast.iter().map(|r| r.len()).sum::<usize>();
                    compared += d.len();
                }
            }
        }
    }
    assert!(compared > 10_000, "{compared} steps");
    assert!(nans_checked > compared, "{nans_checked} predictives");
}

// ---------------------------------------------------------------------------
// The stage and the experiment.

fn run(stage: &str, req: Value) -> Result<Value, String> {
    api::run(stage, &req.to_string())
        .map(|t| serde_json::from_str(&t).unwrap())
        .map_err(|e| e.to_string())
}

#[test]
fn out_of_range_parameters_are_refused_naming_the_key() {
    for (cp, key, allowed) in [
        (json!({"hazard": 0.0}), "changepoint.hazard", "(0, 1)"),
        (json!({"hazard": 1.0}), "changepoint.hazard", "(0, 1)"),
        (json!({"hazard": -0.5}), "changepoint.hazard", "(0, 1)"),
        (json!({"beta": 0.0}), "changepoint.beta", "(0, 50]"),
        (json!({"beta": 51.0}), "changepoint.beta", "(0, 50]"),
    ] {
        for (stage, mut req, inner) in [
            (
                "discover",
                json!({"preset": "four-rooms-wall", "method": "changepoint"}),
                false,
            ),
            (
                "experiment",
                json!({"preset": "four-rooms-wall", "sets": ["CP"], "repetitions": 1,
                    "agent": {"episodes": 2, "cap": 50}}),
                true,
            ),
        ] {
            // The experiment reads the discover stage's keys under `discover`.
            if inner {
                req["discover"] = json!({"changepoint": cp});
            } else {
                req["changepoint"] = cp.clone();
            }
            let e = run(stage, req).unwrap_err();
            assert!(e.contains(key) && e.contains(allowed), "{stage} {cp}: {e}");
        }
    }
    let e = run(
        "discover",
        json!({"preset": "four-rooms-wall", "method": "changepoint",
            "changepoint": {"ties": "some"}}),
    )
    .unwrap_err();
    assert!(e.contains("ties") && e.contains("first"), "{e}");
    let direct = changepoint::segment_all(
        &world(Preset::FourRoomsWall, None),
        &[],
        &ChangepointParams {
            beta: f64::NAN,
            ..Default::default()
        },
        &mut |_| Ok(()),
    )
    .unwrap_err()
    .to_string();
    assert!(direct.contains("changepoint.beta"), "{direct}");
}

#[test]
fn the_discover_stage_shows_subgoals_and_the_sets_run_in_an_experiment() {
    let r = run(
        "discover",
        json!({"preset": "four-rooms-wall", "method": "changepoint", "seed": 3, "k": 3,
            "demos": {"count": 12, "waypoints": [[11, 11]]}}),
    )
    .unwrap();
    let subgoals = r["subgoals"].as_array().unwrap();
    assert!(!subgoals.is_empty() && subgoals.len() <= 3, "{r}");
    let slice = run(
        "experiment",
        json!({"preset": "four-rooms-wall", "sets": ["CP", "A+CP"], "repetitions": 2,
            "agent": {"episodes": 5, "cap": 200}}),
    );
    assert!(slice.is_ok(), "{slice:?}");
}
