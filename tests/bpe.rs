//! Compression skills (issue 33 §2) against independent truth: a macro's execution and
//! its SMDP update worked by hand, the learned option-level Q of a tiny SMDP with
//! macros against its exact solution, and the `bpe` method and sets through the API.

use options_playground::agents::{Agent, AgentParams, ReferenceAgent, Tables};
use options_playground::grid::Grid;
use options_playground::mdp::{Action, Dynamics, Mdp, StateId};
use options_playground::options::OptionDef;
use Action::*;

/// The corridor `...G` (states 0, 1, 2, the destination 3), walls all round it but
/// east: each move costs 1, entering G gives 1000; deterministic moves.
fn corridor() -> Mdp {
    let grid = Grid::from_ascii("...G\n####").unwrap();
    let mut dynamics = Dynamics {
        p_intended: 1.0,
        ..Default::default()
    };
    dynamics.rewards.free = -1.0;
    Mdp::new(&grid, dynamics).unwrap()
}

fn smdp_only() -> AgentParams {
    AgentParams {
        alpha: 1.0,
        epsilon: 0.0,
        smdp: true,
        intra: false,
        interruption: false,
        cap: 100,
        episodes: 1,
    }
}

/// The macro N E N E from 0, worked by hand: N into the wall (stay at 0, −1), E to 1
/// (−1), N into the wall (stay, −1), E to 2 (−1), and it ends there after 4 steps with
/// one SMDP update, Q(0, m) = −1 − γ − γ² − γ³ + γ⁴ · max Q(2, ·) = … + 0 (α = 1).
/// With the cap at 3 it is cut after its third step with no update at all.
#[test]
fn a_macro_walks_into_walls_and_gets_one_smdp_update_by_hand() {
    let m = corridor();
    let g = m.gamma();
    let options = [OptionDef::open_loop(&m, &[North, East, North, East])];
    let t = Tables::new(&m, false, &options).unwrap();
    assert!(t.has_macros() && t.macro_actions(0) == [0, 2, 0, 2]);
    assert_eq!(t.option_names(&m), ["[NENE]"]);
    let want = -1.0 - g - g * g - g * g * g;
    let mut fast = Agent::new(&t, smdp_only(), 1);
    let mut slow = ReferenceAgent::new(&m, false, &options, smdp_only(), 1).unwrap();
    // Q(2, m) first: from 2 the macro's N stays (−1) and E enters G (1000), 2 steps.
    for a in [&mut fast as &mut dyn Learner, &mut slow] {
        a.from(StateId(2));
        assert_eq!(a.q(StateId(2)), -1.0 + g * 1000.0);
        let ep = a.from(StateId(0));
        // 4 steps to 2, then the macro again from 2: 2 more, into G.
        assert_eq!((ep.steps, ep.reached), (6, true));
        let want = want + g.powi(4) * (-1.0 + g * 1000.0);
        assert!(
            (a.q(StateId(0)) - want).abs() < 1e-9,
            "{} {want}",
            a.q(StateId(0))
        );
    }
    // Cut by the cap during its run: no SMDP update.
    let params = AgentParams {
        cap: 3,
        ..smdp_only()
    };
    let mut fast = Agent::new(&t, params, 1);
    let ep = fast.episode_from(StateId(0));
    assert_eq!((ep.steps, ep.reached), (3, false));
    assert_eq!(fast.q_at(StateId(0), 0), 0.0);
    // The greedy run takes the same path: 0 0 1 1 then 2 2, into G.
    let r = fast.rollout(StateId(0), 50, 1);
    let states: Vec<u32> = r.steps.iter().map(|(s, _)| s.0).collect();
    assert_eq!(states, vec![0, 0, 1, 1, 2, 2]);
    assert!(r.reached && r.final_state == StateId(3));
}

/// The two agents, for one test body.
trait Learner {
    fn from(&mut self, s: StateId) -> options_playground::agents::Episode;
    fn q(&self, s: StateId) -> f64;
}
impl Learner for Agent<'_> {
    fn from(&mut self, s: StateId) -> options_playground::agents::Episode {
        self.episode_from(s)
    }
    fn q(&self, s: StateId) -> f64 {
        self.q_at(s, 0)
    }
}
impl Learner for ReferenceAgent<'_> {
    fn from(&mut self, s: StateId) -> options_playground::agents::Episode {
        self.episode_from(s)
    }
    fn q(&self, s: StateId) -> f64 {
        self.q_at(s, 0)
    }
}

/// Q* of the corridor's SMDP over {primitives if asked} ∪ the macros, solved here from
/// the corridor's description alone (not the crate's MDP or tables): a macro from s
/// takes its actions in turn (E: one cell right, or G; N, S, W into walls at 0 and W
/// one cell left elsewhere), collecting −1 per move and 1000 on entering G, where it
/// stops; Q*(s, o) = R(s, o) + γᵏ V*(s′), V* = max over the options (0 at G).
fn q_star(macros: &[&[Action]], primitives: bool, g: f64) -> Vec<Vec<f64>> {
    let go = |s: usize, a: Action| match a {
        East => s + 1,
        West => s.saturating_sub(1),
        _ => s,
    };
    let mut seqs: Vec<Vec<Action>> = Vec::new();
    if primitives {
        seqs.extend(Action::ALL.map(|a| vec![a]));
    }
    seqs.extend(macros.iter().map(|m| m.to_vec()));
    // Each option's (return, γᵏ, end) from each state: deterministic, so one path.
    let outcome = |s: usize, seq: &[Action]| {
        let (mut s, mut ret, mut gk) = (s, 0.0, 1.0);
        for &a in seq {
            s = go(s, a);
            ret += gk * if s == 3 { 1000.0 } else { -1.0 };
            gk *= g;
            if s == 3 {
                break;
            }
        }
        (ret, gk, s)
    };
    let mut v = [0.0f64; 4];
    let mut q = vec![vec![0.0; seqs.len()]; 3];
    for _ in 0..10_000 {
        for s in 0..3 {
            for (o, seq) in seqs.iter().enumerate() {
                let (ret, gk, end) = outcome(s, seq);
                q[s][o] = ret + gk * v[end];
            }
        }
        for s in 0..3 {
            v[s] = q[s].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        }
    }
    q
}

/// By hand: with E E among the options, V*(2) = 1000 (E into G), V*(1) = −1 + 1000γ,
/// V*(0) = −1 − γ + 1000γ², and Q*(0, E E) = V*(0), Q*(1, E E) = −1 + 1000γ (it stops
/// at G after one step of its two), Q*(2, N E) = −1 + 1000γ (N into the wall first).
#[test]
fn the_exact_solve_of_the_corridor_with_macros_matches_the_hand_values() {
    let g: f64 = 0.97;
    let q = q_star(&[&[East, East], &[North, East]], true, g);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    assert!(close(q[0][4], -1.0 - g + 1000.0 * g * g), "{}", q[0][4]);
    assert!(close(q[1][4], -1.0 + 1000.0 * g), "{}", q[1][4]);
    assert!(close(q[2][4], 1000.0), "{}", q[2][4]);
    assert!(close(q[2][5], -1.0 + 1000.0 * g), "{}", q[2][5]);
    // N E from 0: N stays (−1), E to 1 (−1), then V*(1).
    assert!(close(q[0][5], -1.0 - g + g * g * (-1.0 + 1000.0 * g)));
}

/// The reference learner (and the fast loop, bit for bit) converges to Q* of the
/// corridor's SMDP with macros, with and without the primitives and intra-option
/// updates on or off: with deterministic moves every target is fixed once V* is, so
/// with α = ½ and every option tried everywhere (ε = 1) the learned values come within
/// 1e-9 of Q*. (With α = 1 a macro's value was right whatever the last update wrote,
/// so learning the macros as Markov options on their first action passed; with α = ½
/// it fails, Q(0, E W) ≈ 932 for 881.)
#[test]
fn the_learners_converge_to_q_star_of_an_smdp_with_macros() {
    let m = corridor();
    // Two on the way to G and three off it, whose values differ from a one-step
    // bootstrap on their first action (which learning them as Markov would give).
    let macros: [&[Action]; 5] = [
        &[East, East],
        &[North, East],
        &[West, East, East, East],
        &[East, West],
        &[South, West, West],
    ];
    let options: Vec<OptionDef> = macros.iter().map(|a| OptionDef::open_loop(&m, a)).collect();
    for primitives in [false, true] {
        let want = q_star(&macros, primitives, m.gamma());
        for intra in [false, true] {
            let params = AgentParams {
                alpha: 0.5,
                epsilon: 1.0,
                cap: 200,
                episodes: 3000,
                smdp: true,
                intra,
                interruption: false,
            };
            let mut slow = ReferenceAgent::new(&m, primitives, &options, params, 5).unwrap();
            slow.episodes(params.episodes, |_, _| true);
            let t = Tables::new(&m, primitives, &options).unwrap();
            let mut fast = Agent::new(&t, params, 5);
            fast.episodes(params.episodes, |_, _| true);
            for s in 0..3u32 {
                for (o, &w) in want[s as usize].iter().enumerate() {
                    let got = slow.q_at(StateId(s), o);
                    assert!(
                        (got - w).abs() <= 1e-9 * w.abs(),
                        "primitives {primitives}, intra {intra}: Q({s}, {o}) = {got}, Q* = {w}"
                    );
                    assert_eq!(got.to_bits(), fast.q_at(StateId(s), o).to_bits());
                }
            }
            // Nothing starts at the destination.
            assert_eq!(slow.q_at(StateId(3), t.n_options() - 1), f64::NEG_INFINITY);
        }
    }
}

// ---------------------------------------------------------------------------
// The method through the API.

fn run(stage: &str, req: serde_json::Value) -> Result<serde_json::Value, String> {
    options_playground::api::run(stage, &req.to_string())
        .map(|t| serde_json::from_str(&t).unwrap())
        .map_err(|e| e.to_string())
}

/// The discover result lists the macros as letters with their counts, each option's
/// actions, and every macro starts everywhere but the destination; the demonstrations
/// it read re-encoded by hand give the same most frequent pair as the first merge's.
#[test]
fn the_discover_stage_lists_the_macros_and_their_counts() {
    use serde_json::json;
    let r = run(
        "discover",
        json!({"preset": "four-rooms-wall", "method": "bpe", "seed": 4,
            "demos": {"count": 20}, "bpe": {"merges": 1, "k": 1}}),
    )
    .unwrap();
    let fit = &r["fit"];
    assert_eq!(fit["merges"], 1);
    let m = &fit["macros"][0];
    let letters = m["actions"].as_str().unwrap().to_string();
    assert_eq!(letters.len(), 2);
    assert_eq!(r["options"][0]["actions"], letters.as_str());
    // The most frequent adjacent pair (overlaps counted), by a count written here.
    let mut count = std::collections::BTreeMap::<(u64, u64), u64>::new();
    for d in r["demonstrations"].as_array().unwrap() {
        let a: Vec<u64> = d["actions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        for w in a.windows(2) {
            *count.entry((w[0], w[1])).or_default() += 1;
        }
    }
    let top = *count.values().max().unwrap();
    let first = count.iter().find(|(_, &c)| c == top).unwrap().0;
    let name = |a: u64| ['N', 'S', 'E', 'W'][a as usize];
    assert_eq!(letters, format!("{}{}", name(first.0), name(first.1)));
    // One merge: the count in the final encoding is at most the pair's count (merging
    // left to right without overlap may take fewer).
    let c = m["count"].as_u64().unwrap();
    assert!(c >= 1 && c <= top, "{c} {top}");
    // Every free cell but the destination is in the macro's initiation list.
    let cells = r["options"][0]["initiation"].as_array().unwrap().len();
    let scores = r["scores"].as_array().unwrap().len();
    assert_eq!(cells, scores - 1);
}

#[test]
fn bad_parameters_are_refused_naming_the_key() {
    use serde_json::json;
    for (bpe, key) in [
        (json!({"merges": 0}), "bpe.merges"),
        (json!({"merges": 1001}), "bpe.merges"),
        (json!({"k": 0}), "bpe.k"),
        (json!({"k": 61}), "bpe.k"),
    ] {
        let e = run(
            "discover",
            json!({"preset": "four-rooms-wall", "method": "bpe", "demos": {"count": 1},
                "bpe": bpe}),
        )
        .unwrap_err();
        assert!(e.contains(key), "{bpe}: {e}");
        let e = run(
            "experiment",
            json!({"preset": "four-rooms-wall", "sets": ["BPE"], "repetitions": 1,
                "demos": {"count": 1}, "agent": {"episodes": 2, "cap": 50},
                "discover": {"bpe": bpe}}),
        )
        .unwrap_err();
        assert!(e.contains(key), "experiment {bpe}: {e}");
    }
    // More merges than the request's demonstrations allow: refused by `discover`; an
    // experiment's repetition, which draws its own, stops merging where no pair is left.
    let e = run(
        "discover",
        json!({"preset": "four-rooms-wall", "method": "bpe", "demos": {"count": 1},
            "bpe": {"merges": 1000}}),
    )
    .unwrap_err();
    assert!(e.contains("bpe.merges is 1000, but after"), "{e}");
    let r = run(
        "experiment",
        json!({"preset": "four-rooms-wall", "sets": ["BPE", "A+BPE"], "repetitions": 2,
            "demos": {"count": 1}, "agent": {"episodes": 2, "cap": 50},
            "discover": {"bpe": {"merges": 1000}}}),
    );
    assert!(r.is_ok(), "{r:?}");
}

/// A macro's outcome distribution (the quality measures' exact chain) by hand: E E
/// from 0 on the corridor with p = 0.8, every slip into a wall (N, S; W at 0) staying
/// put. After the first E: 1 w.p. p, 0 w.p. 1 − p. After the second: 2 w.p. p²;
/// 1 w.p. p · 2(1 − p)/3 (slips N, S) + (1 − p) p; 0 w.p. p (1 − p)/3 (slip W) +
/// (1 − p)². From 2 the first E enters G, where the macro stops: G w.p. p + ….
#[test]
fn a_macros_outcome_distribution_matches_the_hand_worked_one() {
    use options_playground::quality::outcome_distributions;
    let grid = Grid::from_ascii("...G\n####").unwrap();
    let p = 0.8;
    let m = Mdp::new(
        &grid,
        Dynamics {
            p_intended: p,
            ..Default::default()
        },
    )
    .unwrap();
    let h = outcome_distributions(&m, &OptionDef::open_loop(&m, &[East, East]));
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    let q = 1.0 - p;
    let from0 = [p * q / 3.0 + q * q, p * 2.0 * q / 3.0 + q * p, p * p, 0.0];
    for (t, &w) in from0.iter().enumerate() {
        assert!(close(h[t], w), "0 → {t}: {} {w}", h[t]);
    }
    // From 2: G w.p. p after one step (then it stops), else 2 (slips N, S) or 1 (W),
    // from which the second E goes on: from 2 to G w.p. p, from 1 to 2 w.p. p.
    let (stay, back) = (2.0 * q / 3.0, q / 3.0);
    let g = p + stay * p;
    let two = stay * stay + back * p;
    let one = 2.0 * stay * back;
    let zero = back * back;
    let row = &h[2 * 4..3 * 4];
    for (t, w) in [zero, one, two, g].into_iter().enumerate() {
        assert!(close(row[t], w), "2 → {t}: {} {w}", row[t]);
    }
    assert!(close(row.iter().sum::<f64>(), 1.0));
    // Nothing starts at G.
    assert!(h[3 * 4..].iter().all(|&x| x == 0.0));
}

/// The discover stage measures the macros without learning too (`quality`): the exact
/// expected decisions through the macros' outcome distributions (above).
#[test]
fn the_quality_measures_run_the_macros() {
    use serde_json::json;
    let r = run(
        "discover",
        json!({"preset": "four-rooms-wall", "method": "bpe", "seed": 2, "quality": true}),
    )
    .unwrap();
    let q = &r["quality"]["with_primitives"];
    assert!(q.is_object(), "{r}");
    assert_eq!(q["options"], 4);
    let d = &q["decisions"];
    assert!(
        d["exact"] == true && d["value"].as_f64().unwrap().is_finite(),
        "{d}"
    );
}

/// The sets BPE and A+BPE run in an experiment, the same with the same seed; the
/// macros' agents reach the destination.
#[test]
fn the_sets_run_in_an_experiment() {
    use serde_json::json;
    let req = json!({"preset": "four-rooms-pond", "sets": ["BPE", "A+BPE", "A"],
        "seed": 8, "repetitions": 2, "agent": {"episodes": 40, "cap": 2000}});
    let a = run("experiment", req.clone()).unwrap();
    assert_eq!(a, run("experiment", req).unwrap());
    let sets: Vec<&str> = a["sets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(sets, ["BPE", "A+BPE", "A"]);
    // Every set's last episode ends before the cap, on average: the agents reach G.
    for s in a["sets"].as_array().unwrap() {
        let last = s["mean"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_f64()
            .unwrap();
        assert!(last < 2000.0, "{}: {last}", s["name"]);
    }
}
