//! The fast learning loop against the reference, bit for bit: every loop variant
//! ([`Loop`]) × every valid switch combination (smdp, intra, interruption) × several
//! step sizes, exploration rates and caps, on the four rooms (pond, walls), an open
//! room, a maze and a world with ponds, with and without noise, each on every kernel
//! set the CPU runs ([`Kernels::detected`]). Compared: every episode's length and end,
//! the episode after them (the streams continue alike), every Q value's bits, the
//! greedy policy and greedy rollouts.
//!
//! Also run under Node (the wasm build's SIMD kernels): `cargo test --release --target
//! wasm32-unknown-unknown --lib bit_identical`; and by scripts/test.sh under qemu on
//! CPUs without AVX-512 (Haswell) and without AVX2 (Nehalem).

use std::collections::BTreeSet;

use crate::agents::fast::Loop;
use crate::agents::lanes::Kernels;
use crate::agents::{Agent, AgentParams, ReferenceAgent, Tables};
use crate::grid::{Grid, Preset};
use crate::mdp::{Dynamics, Mdp, StateId};
use crate::options::{build_options, Initiation, OptionDef, NO_ACTION};
use crate::plan::PlanParams;

/// The valid switch combinations (smdp, intra, interruption): all but both updates off;
/// the defaults twice, with different (α, ε) (see [`STEP_EXPLORE`]), since they alone
/// run the fixed loop of rows of 8 (with one pair, A∪H on the four rooms ran that loop
/// with ε = 1 only, which never reads the tied maxima its kernels keep).
const SWITCHES: [(bool, bool, bool); 7] = [
    (true, true, false),
    (true, false, false),
    (false, true, false),
    (true, true, true),
    (true, false, true),
    (false, true, true),
    (true, true, false),
];

/// (α, ε) pairs, rotated over the runs: greedy runs (ε = 0) lean on the tie-breaking,
/// ε = 1 on the exploration draws.
const STEP_EXPLORE: [(f64, f64); 5] = [(0.1, 0.1), (0.5, 0.3), (1.0, 0.0), (0.3, 1.0), (0.1, 0.0)];

/// One option set of a test world: whether it has the primitives, its subgoals, and
/// whether to drop `Tables::succ` (as worlds above 2¹⁶ states have none), which sends
/// the set A and sets of up to four options to the general loop of rows of 4.
struct SetCase {
    primitives: bool,
    subgoals: Vec<usize>,
    drop_succ: bool,
}

/// The sets to run on a world whose subgoal pool has `pool` entries: the hand-made
/// subgoals first (H), then the destination, then the other states. Each set name says
/// the loop it is meant for; the loops actually run are recorded and checked.
fn set_cases(pool: usize) -> Vec<SetCase> {
    let prefix = |k: usize| (0..k).collect::<Vec<_>>();
    let mut v = vec![
        // A: the A-alone loop, and the general loop of rows of 4.
        (true, vec![], false),
        (true, vec![], true),
        // One option alone (nothing can start at its subgoal: random primitives), and
        // four alone (H on the four rooms): the succ loop and rows of 4.
        (false, prefix(1), false),
        (false, prefix(1), true),
        (false, prefix(4), false),
        (false, prefix(4), true),
        // Rows of 8 with the primitives: A + 1 option, A∪L-like (two hallways and the
        // destination), A∪H; without them: 5 and 8 options.
        (true, prefix(1), false),
        (true, vec![0, 1, 4], false),
        (true, prefix(4), false),
        (false, prefix(5), false),
        (false, prefix(8), false),
        // Rows of 12 and 16, with and without the primitives.
        (true, prefix(7), false),
        (false, prefix(9), false),
        (true, prefix(12), false),
        (false, prefix(16), false),
        // Wider rows (the list of agreeing options), up to the largest set.
        (true, prefix(13), false),
        (false, prefix(17), false),
        (true, prefix(60), false),
    ];
    v.retain(|(_, g, _)| g.iter().all(|&i| i < pool));
    v.into_iter()
        .map(|(primitives, subgoals, drop_succ)| SetCase {
            primitives,
            subgoals,
            drop_succ,
        })
        .collect()
}

/// The subgoal pool of a world: its hand-made subgoals, the destination, then the even
/// and the odd states (at most 60).
fn pool(mdp: &Mdp, hand: &[StateId]) -> Vec<StateId> {
    let mut pool: Vec<StateId> = hand.to_vec();
    let all = (0..mdp.n_states() as u32).map(StateId);
    for s in std::iter::once(mdp.destination())
        .chain(all.clone().step_by(2))
        .chain(all.skip(1).step_by(2))
    {
        if !pool.contains(&s) {
            pool.push(s);
        }
    }
    pool.truncate(60);
    pool
}

/// Runs the reference and the fast agent on every kernel set this CPU runs
/// ([`Kernels::detected`]: SSE2, AVX2 and AVX-512 on a CPU with AVX-512; fewer on
/// others, which scripts/test.sh covers under qemu) and asserts they agree bit for bit.
/// Returns the loop the fast agent ran.
#[allow(clippy::too_many_arguments)]
fn compare(
    mdp: &Mdp,
    primitives: bool,
    options: &[OptionDef],
    initiation: &[Initiation],
    t: &Tables,
    params: AgentParams,
    seed: u64,
    label: &str,
) -> Loop {
    let mut slow =
        ReferenceAgent::with_initiation(mdp, primitives, options, initiation, params, seed)
            .unwrap();
    assert_eq!(slow.n_options(), t.n_options());
    let n = params.episodes;
    let mut se = Vec::new();
    assert_eq!(
        slow.episodes(n, |_, ep| {
            se.push(ep);
            true
        }),
        n
    );
    let states = || (0..mdp.n_states() as u32).map(StateId);
    let slow_q: Vec<Vec<f64>> = states()
        .map(|s| (0..t.n_options()).map(|o| slow.q_at(s, o)).collect())
        .collect();
    let slow_kept: Vec<Vec<f64>> = states()
        .map(|s| (0..t.n_options()).map(|o| slow.q_kept(s, o)).collect())
        .collect();
    let rollout_starts: Vec<StateId> = (0..2)
        .map(|k| StateId(t.starts()[(k * 7) % t.starts().len()]))
        .collect();
    let slow_rollouts: Vec<_> = (0..2u64)
        .map(|k| slow.rollout(rollout_starts[k as usize], 200, k))
        .collect();
    let slow_greedy = slow.greedy();
    // The streams continue alike, and so does learning.
    let slow_next = slow.episode();
    for k in Kernels::detected() {
        let label = format!("{label}, kernels {}", k.name());
        let mut fast = Agent::new(t, params, seed).with_kernels(k).unwrap();
        assert_eq!(fast.kernels(), k);
        let mut fe = Vec::new();
        assert_eq!(
            fast.episodes(n, |_, ep| {
                fe.push(ep);
                true
            }),
            n
        );
        if let Some(e) = (0..n as usize).find(|&e| fe[e] != se[e]) {
            panic!(
                "{label}: episode {e} differs: fast {:?}, reference {:?}",
                fe[e], se[e]
            );
        }
        for s in states() {
            for o in 0..t.n_options() {
                let (f, r) = (fast.q_at(s, o), slow_q[s.idx()][o]);
                assert_eq!(
                    f.to_bits(),
                    r.to_bits(),
                    "{label}: Q({}, {o}) fast {f:e}, reference {r:e}",
                    s.0
                );
                let (f, r) = (fast.q_kept(s, o), slow_kept[s.idx()][o]);
                assert_eq!(
                    f.to_bits(),
                    r.to_bits(),
                    "{label}: Q({}, {o}) kept, fast {f:e}, reference {r:e}",
                    s.0
                );
            }
            for o in t.n_options()..t.stride {
                assert_eq!(fast.q_at(s, o), f64::NEG_INFINITY, "{label}: padding");
            }
        }
        assert_eq!(fast.greedy(), slow_greedy, "{label}: greedy policy");
        for k in 0..2u64 {
            assert_eq!(
                fast.rollout(rollout_starts[k as usize], 200, k),
                slow_rollouts[k as usize],
                "{label}: rollout {k}"
            );
        }
        assert_eq!(fast.episode(), slow_next, "{label}: the next episode");
    }
    Agent::loop_for(t, &params)
}

/// Every set of [`set_cases`] on `mdp` × every switch combination; returns the (loop,
/// switches) pairs that ran.
fn check_world(
    name: &str,
    mdp: &Mdp,
    hand: &[StateId],
    episodes: u32,
) -> BTreeSet<(Loop, (bool, bool, bool))> {
    let pool = pool(mdp, hand);
    check_sets(
        name,
        mdp,
        &pool,
        &set_cases(pool.len()),
        episodes,
        no_initiation,
    )
}

/// Every option's initiation set its policy's domain.
fn no_initiation(_: &Mdp, _: &[OptionDef]) -> Vec<Initiation> {
    Vec::new()
}

/// Every set of `cases` (subgoals as indices into `pool`) × every switch combination;
/// returns the (loop, switches) pairs that ran.
fn check_sets(
    name: &str,
    mdp: &Mdp,
    pool: &[StateId],
    cases: &[SetCase],
    episodes: u32,
    initiation: fn(&Mdp, &[OptionDef]) -> Vec<Initiation>,
) -> BTreeSet<(Loop, (bool, bool, bool))> {
    let built = build_options(mdp, pool, 50.0, PlanParams::default()).unwrap();
    let mut ran = BTreeSet::new();
    for (i, case) in cases.iter().enumerate() {
        let options: Vec<OptionDef> = case.subgoals.iter().map(|&g| built[g].clone()).collect();
        let init = initiation(mdp, &options);
        let mut t = Tables::with_initiation(mdp, case.primitives, &options, &init).unwrap();
        if case.drop_succ {
            t.succ.clear();
        }
        for (c, &(smdp, intra, interruption)) in SWITCHES.iter().enumerate() {
            let (alpha, epsilon) = STEP_EXPLORE[(i + c) % STEP_EXPLORE.len()];
            let params = AgentParams {
                alpha,
                epsilon,
                // Now and then a cap of a few steps, which cuts options while they run.
                cap: if (i + c) % 4 == 3 { 9 } else { 400 },
                episodes,
                smdp,
                intra,
                interruption,
            };
            let label = format!(
                "{name}, set {i} (primitives {}, {} subgoals, stride {}, succ dropped {}, \
                 initiation sets {}), {params:?}",
                case.primitives,
                options.len(),
                t.stride,
                case.drop_succ,
                t.has_initiation_sets()
            );
            let seed = 1000 + 10 * i as u64 + c as u64;
            let lp = compare(
                mdp,
                case.primitives,
                &options,
                &init,
                &t,
                params,
                seed,
                &label,
            );
            ran.insert((lp, (smdp, intra, interruption)));
        }
    }
    ran
}

fn hand_subgoals(mdp: &Mdp, preset: Preset) -> Vec<StateId> {
    preset
        .hand_subgoals(None)
        .iter()
        .map(|&c| mdp.state_at(c).unwrap())
        .collect()
}

fn mdp(grid: &Grid, p_intended: f64) -> Mdp {
    Mdp::new(
        grid,
        Dynamics {
            p_intended,
            ..Default::default()
        },
    )
    .unwrap()
}

/// Every loop variant with every switch combination it can run with (the loop of rows
/// of 8 with the default switches fixed runs with those alone; its other combinations
/// run in the general loop of rows of 8).
fn all_variants() -> BTreeSet<(Loop, (bool, bool, bool))> {
    use Loop::*;
    let loops = [AAlone, Succ, Rows4, Fixed8, Rows8, Rows12, Rows16, Any];
    loops
        .into_iter()
        .flat_map(|lp| SWITCHES.map(|sw| (lp, sw)))
        .filter(|&(lp, sw)| lp != Fixed8 || sw == (true, true, false))
        .collect()
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_in_the_four_rooms_with_ponds() {
    let preset = Preset::FourRoomsPond;
    let m = mdp(
        &preset.grid(None, 0).unwrap(),
        Dynamics::default().p_intended,
    );
    let ran = check_world("four-rooms-pond", &m, &hand_subgoals(&m, preset), 25);
    let missing: Vec<_> = all_variants().difference(&ran).copied().collect();
    assert!(missing.is_empty(), "not run: {missing:?}");
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_in_the_four_rooms_with_walls() {
    // Deterministic moves (p = 1), so options run to their subgoals undisturbed.
    let preset = Preset::FourRoomsWall;
    let m = mdp(&preset.grid(None, 0).unwrap(), 1.0);
    let ran = check_world("four-rooms-wall", &m, &hand_subgoals(&m, preset), 25);
    let missing: Vec<_> = all_variants().difference(&ran).copied().collect();
    assert!(missing.is_empty(), "not run: {missing:?}");
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_in_an_open_room_and_a_maze() {
    let room = Preset::OpenRoom.grid(Some((8, 7)), 0).unwrap();
    check_world("open-room 8×7", &mdp(&room, 0.8), &[], 25);
    let maze = Preset::Maze.grid(Some((11, 9)), 5).unwrap();
    check_world(
        "maze 11×9",
        &mdp(&maze, Dynamics::default().p_intended),
        &[],
        25,
    );
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_in_a_world_with_ponds() {
    let grid = Grid::from_ascii(
        "....#.....\n\
         .~~.#.~~..\n\
         .~~...~~..\n\
         ....#.....\n\
         ##.###.###\n\
         ...~#....G\n\
         .~~~#.~~..\n\
         ........~.",
    )
    .unwrap();
    let m = mdp(&grid, Dynamics::default().p_intended);
    let ran = check_world("ponds", &m, &[], 25);
    assert!(ran.iter().any(|&(lp, _)| lp == Loop::Any), "{ran:?}");
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_where_options_cannot_start() {
    // The right part is sealed off: options to subgoals there can start nowhere the
    // agent goes. With one reachable subgoal among them, nothing can start at it, so
    // every loop without the primitives takes random primitives there; with the
    // primitives, whole columns of Q stay −∞.
    let grid = Grid::from_ascii(
        "G.~...#.....\n\
         ......#.....\n\
         .~~...#.....\n\
         ......#.....\n\
         ...~..#.....",
    )
    .unwrap();
    let m = mdp(&grid, Dynamics::default().p_intended);
    let reachable = m.state_at(crate::grid::Coord::new(3, 4)).unwrap();
    let sealed: Vec<StateId> = (0..m.n_states() as u32)
        .map(StateId)
        .filter(|&s| m.coord(s).col > 6)
        .collect();
    assert_eq!(sealed.len(), 25);
    let pool: Vec<StateId> = std::iter::once(reachable).chain(sealed).collect();
    let one_and_sealed = |k: usize| (0..=k).collect::<Vec<_>>();
    let cases: Vec<SetCase> = [
        (false, one_and_sealed(3), false),
        (false, one_and_sealed(3), true),
        (false, one_and_sealed(4), false),
        (false, one_and_sealed(8), false),
        (false, one_and_sealed(12), false),
        (false, one_and_sealed(16), false),
        (true, (1..5).collect(), false),
        (true, (1..14).collect(), false),
    ]
    .into_iter()
    .map(|(primitives, subgoals, drop_succ)| SetCase {
        primitives,
        subgoals,
        drop_succ,
    })
    .collect();
    let ran = check_sets("sealed", &m, &pool, &cases, 25, no_initiation);
    use Loop::*;
    for lp in [Succ, Rows4, Fixed8, Rows8, Rows12, Rows16, Any] {
        assert!(ran.iter().any(|&(l, _)| l == lp), "{lp:?} not run: {ran:?}");
    }
}

// Initiation sets apart from the policies' domains (issue 29 §3).

/// The domain of an option's policy: where it has an action, the destination aside.
fn domain(mdp: &Mdp, o: &OptionDef) -> Vec<StateId> {
    (0..mdp.n_states() as u32)
        .map(StateId)
        .filter(|&s| s != mdp.destination() && o.policy[s.idx()] != NO_ACTION)
        .collect()
}

/// Initiation sets by option index j: j % 3 = 0 a point option (one state of its
/// domain), 1 every other state of its domain, 2 the whole domain.
fn mixed_initiation(mdp: &Mdp, options: &[OptionDef]) -> Vec<Initiation> {
    (options.iter().enumerate())
        .map(|(j, o)| {
            let d = domain(mdp, o);
            match j % 3 {
                0 if !d.is_empty() => Initiation::states(vec![d[(7 * j + 3) % d.len()]]),
                1 => Initiation::states(d.into_iter().step_by(2).collect()),
                _ => Initiation::Domain,
            }
        })
        .collect()
}

/// Point options only: each option starts in one state of its domain.
fn point_initiation(mdp: &Mdp, options: &[OptionDef]) -> Vec<Initiation> {
    (options.iter().enumerate())
        .map(|(j, o)| {
            let d = domain(mdp, o);
            if d.is_empty() {
                Initiation::Domain
            } else {
                Initiation::states(vec![d[(5 * j + 1) % d.len()]])
            }
        })
        .collect()
}

/// Every loop a set with options runs, with every switch combination, for sets with
/// initiation sets of their own (the succ loop and the fixed loop of rows of 8 are not
/// among them: such sets run the general loop of rows of 4 and of 8).
fn init_variants() -> BTreeSet<(Loop, (bool, bool, bool))> {
    use Loop::*;
    [Rows4, Rows8, Rows12, Rows16, Any]
        .into_iter()
        .flat_map(|lp| SWITCHES.map(|sw| (lp, sw)))
        .collect()
}

/// The sets of [`set_cases`] that hold options.
fn option_cases(pool: usize) -> Vec<SetCase> {
    let mut v = set_cases(pool);
    v.retain(|c| !c.subgoals.is_empty());
    v
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_with_initiation_sets() {
    let preset = Preset::FourRoomsPond;
    let m = mdp(
        &preset.grid(None, 0).unwrap(),
        Dynamics::default().p_intended,
    );
    let pool = pool(&m, &hand_subgoals(&m, preset));
    let cases = option_cases(pool.len());
    let ran = check_sets(
        "four-rooms-pond, mixed I",
        &m,
        &pool,
        &cases,
        25,
        mixed_initiation,
    );
    let ran_points = check_sets(
        "four-rooms-pond, point I",
        &m,
        &pool,
        &cases,
        25,
        point_initiation,
    );
    let missing: Vec<_> = init_variants().difference(&ran).copied().collect();
    assert!(missing.is_empty(), "not run: {missing:?}");
    let missing: Vec<_> = init_variants().difference(&ran_points).copied().collect();
    assert!(missing.is_empty(), "not run: {missing:?}");
    // Every one of these sets has an initiation set apart from its domain.
    let built = build_options(&m, &pool, 50.0, PlanParams::default()).unwrap();
    for case in &cases {
        let options: Vec<OptionDef> = case.subgoals.iter().map(|&g| built[g].clone()).collect();
        for init in [mixed_initiation, point_initiation] {
            let t = Tables::with_initiation(&m, case.primitives, &options, &init(&m, &options));
            assert!(t.unwrap().has_initiation_sets(), "{:?}", case.subgoals);
        }
    }
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_with_point_options_on_walls_and_ponds() {
    let preset = Preset::FourRoomsWall;
    let m = mdp(&preset.grid(None, 0).unwrap(), 1.0);
    let walls = pool(&m, &hand_subgoals(&m, preset));
    check_sets(
        "four-rooms-wall, point I",
        &m,
        &walls,
        &option_cases(walls.len()),
        25,
        point_initiation,
    );
    let grid = Grid::from_ascii(
        "....#.....\n\
         .~~.#.~~..\n\
         .~~...~~..\n\
         ....#.....\n\
         ##.###.###\n\
         ...~#....G\n\
         .~~~#.~~..\n\
         ........~.",
    )
    .unwrap();
    let m = mdp(&grid, 0.8);
    let ponds = pool(&m, &[]);
    check_sets(
        "ponds, mixed I",
        &m,
        &ponds,
        &option_cases(ponds.len()),
        25,
        mixed_initiation,
    );
}

/// An initiation set that is the whole domain, given explicitly, is no initiation set
/// of its own: the tables, and so every result, are those of `Tables::new`.
#[test]
fn an_initiation_set_equal_to_the_domain_changes_nothing() {
    let preset = Preset::FourRoomsPond;
    let m = mdp(&preset.grid(None, 0).unwrap(), 2.0 / 3.0);
    let hand = hand_subgoals(&m, preset);
    let opts = build_options(&m, &hand, 50.0, PlanParams::default()).unwrap();
    let whole: Vec<Initiation> = opts
        .iter()
        .map(|o| Initiation::states(domain(&m, o)))
        .collect();
    let t = Tables::with_initiation(&m, true, &opts, &whole).unwrap();
    assert!(!t.has_initiation_sets());
    let plain = Tables::new(&m, true, &opts).unwrap();
    assert_eq!(
        (t.q_init.clone(), t.avail.clone()),
        (plain.q_init.clone(), plain.avail.clone())
    );
    let params = AgentParams::default();
    let (mut a, mut b) = (Agent::new(&t, params, 3), Agent::new(&plain, params, 3));
    a.episodes(50, |_, _| true);
    b.episodes(50, |_, _| true);
    assert!(a
        .q
        .iter()
        .zip(b.q.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits()));
}

/// Initiation sets that do not fit are refused, naming the option and the cell.
#[test]
fn initiation_sets_outside_the_domain_or_of_the_wrong_count_are_refused() {
    let preset = Preset::FourRoomsPond;
    let m = mdp(&preset.grid(None, 0).unwrap(), 2.0 / 3.0);
    let hand = hand_subgoals(&m, preset);
    let opts = build_options(&m, &hand, 50.0, PlanParams::default()).unwrap();
    // Option 1's own subgoal is outside its domain.
    let mut init = vec![Initiation::Domain; opts.len()];
    init[1] = Initiation::states(vec![hand[1]]);
    let e = Tables::with_initiation(&m, true, &opts, &init)
        .unwrap_err()
        .message();
    assert!(
        e.contains("option 1") && e.contains(&m.coord(hand[1]).to_string()),
        "{e}"
    );
    let e = Tables::with_initiation(&m, true, &opts, &init[..2])
        .unwrap_err()
        .message();
    assert!(e.contains("2 initiation sets for 4 options"), "{e}");
    init[1] = Initiation::states(vec![StateId(100_000)]);
    assert!(Tables::with_initiation(&m, true, &opts, &init).is_err());
    let params = AgentParams::default();
    assert!(ReferenceAgent::with_initiation(&m, true, &opts, &init, params, 1).is_err());
}

/// The corridor `....G` of the SMDP tests (walls below it: a grid has two rows at
/// least): states 0..4 from the left, the destination 4; each move costs 1, entering
/// the destination gives 1000.
fn corridor(p_intended: f64) -> Mdp {
    let grid = Grid::from_ascii("....G\n#####").unwrap();
    let mut dynamics = Dynamics {
        p_intended,
        ..Default::default()
    };
    dynamics.rewards.free = -1.0;
    Mdp::new(&grid, dynamics).unwrap()
}

/// The corridor's options, written out by hand (moves: 2 east, 3 west), with their
/// initiation sets: "right", to the destination, a point option started at 0 alone;
/// "left", to 0, and "middle", to 2, each started anywhere in its domain.
fn corridor_options() -> (Vec<OptionDef>, Vec<Initiation>) {
    const X: u8 = NO_ACTION;
    let option = |subgoal: u32, policy: [u8; 5]| OptionDef {
        subgoal: Some(StateId(subgoal)),
        policy: policy.to_vec(),
        optimal: vec![crate::plan::ActionSet::default(); 5],
        sequence: Vec::new(),
    };
    let options = vec![
        option(4, [2, 2, 2, 2, X]),
        option(0, [X, 3, 3, 3, X]),
        option(2, [2, 2, X, 3, X]),
    ];
    let init = vec![
        Initiation::states(vec![StateId(0)]),
        Initiation::Domain,
        Initiation::Domain,
    ];
    (options, init)
}

/// Q* of the corridor's SMDP over options, by value iteration written here from the
/// corridor's description alone (not the crate's MDP): Q*(s, o) = E[r + γ U(s′, o)],
/// U = Q*(s′, o) where o continues in s′ (its policy has a move there, s′ not the
/// destination), else V*(s′) = max over the options that can *start* in s′ (0 at the
/// destination). The primitives, when in the set, are options that end after one move
/// and start everywhere. Indexed [state][option], the primitives first; NaN where the
/// option does not run.
fn corridor_q_star(p: f64, gamma: f64, primitives: bool) -> Vec<Vec<f64>> {
    let (options, init) = corridor_options();
    let np = if primitives { 4 } else { 0 };
    let n_opt = np + options.len();
    // (policy in s, continues in s, starts in s)
    let act = |o: usize, s: usize| -> Option<u8> {
        if s == 4 {
            None
        } else if o < np {
            Some(o as u8)
        } else {
            let a = options[o - np].policy[s];
            (a != NO_ACTION).then_some(a)
        }
    };
    let continues = |o: usize, s: usize| o >= np && act(o, s).is_some();
    let starts = |o: usize, s: usize| {
        act(o, s).is_some() && (o < np || init[o - np].contains(StateId(s as u32)))
    };
    // A move in direction d from s: north and south are walls in a corridor of one row.
    let go = |s: usize, d: usize| match d {
        2 => (s + 1).min(4),
        3 => s.saturating_sub(1),
        _ => s,
    };
    let reward = |s: usize| if s == 4 { 1000.0 } else { -1.0 };
    // Where the intended move a goes, with probabilities p and (1 − p)/3 each other way.
    let outcomes = |s: usize, a: usize| {
        (0..4).map(move |d| (go(s, d), if d == a { p } else { (1.0 - p) / 3.0 }))
    };
    let mut q = vec![vec![0.0; n_opt]; 5];
    for _ in 0..20_000 {
        let v: Vec<f64> = (0..5)
            .map(|s| {
                (0..n_opt)
                    .filter(|&o| starts(o, s))
                    .map(|o| q[s][o])
                    .fold(if s == 4 { 0.0 } else { f64::NEG_INFINITY }, f64::max)
            })
            .collect();
        let mut next = q.clone();
        for s in 0..4 {
            for o in 0..n_opt {
                if let Some(a) = act(o, s) {
                    next[s][o] = outcomes(s, a as usize)
                        .map(|(s2, pr)| {
                            let u = if continues(o, s2) { q[s2][o] } else { v[s2] };
                            pr * (reward(s2) + gamma * u)
                        })
                        .sum();
                }
            }
        }
        q = next;
    }
    for (s, row) in q.iter_mut().enumerate() {
        for (o, x) in row.iter_mut().enumerate() {
            if act(o, s).is_none() {
                *x = f64::NAN;
            }
        }
    }
    q
}

/// A point option's Q by hand on the deterministic corridor, against the value
/// iteration above: "right" starts at 0 only, so V*(2) is "left"'s value (back to 0,
/// then right), not right's own from 2, and "middle" from 3 (which ends at 2) is worth
/// −1 + γ V*(2).
#[test]
fn the_corridor_value_iteration_gives_the_hand_computed_point_option_values() {
    let g: f64 = 0.97;
    let q = corridor_q_star(1.0, g, false);
    let right = |k: i32| -(0..k).map(|i| g.powi(i)).sum::<f64>() + 1000.0 * g.powi(k);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
    // Right from s: 3 − s moves of −1, then 1000.
    for s in 0..4 {
        assert!(close(q[s][0], right(3 - s as i32)), "{s}: {}", q[s][0]);
    }
    let v0 = right(3);
    let v2 = -1.0 - g + g * g * v0; // left from 2: two moves back to 0, then right
    assert!(close(q[2][1], v2), "{}", q[2][1]);
    assert!(close(q[3][2], -1.0 + g * v2), "{}", q[3][2]);
    // Middle from 0: two moves to 2, where V* is left's.
    assert!(close(q[0][2], -1.0 - g + g * g * v2), "{}", q[0][2]);
    // Had right started at 2, V*(2) would have been its 2-move value, far above.
    assert!(right(2) > v2 + 1.0);
}

/// The reference learner converges to Q* of the corridor with a point option, on every
/// state where an option runs (inside its initiation set and outside: right's values
/// at 1, 2, 3 are learned by intra-option updates alone, since it starts only at 0);
/// with deterministic moves and α = 1 the learned values are Q* to rounding.
#[test]
fn the_reference_learner_converges_to_q_star_of_an_smdp_with_a_point_option() {
    let (options, init) = corridor_options();
    for primitives in [false, true] {
        let m = corridor(1.0);
        let q_star = corridor_q_star(1.0, m.gamma(), primitives);
        let params = AgentParams {
            alpha: 1.0,
            epsilon: 1.0,
            cap: 200,
            episodes: 3000,
            smdp: true,
            intra: true,
            interruption: false,
        };
        let mut a =
            ReferenceAgent::with_initiation(&m, primitives, &options, &init, params, 7).unwrap();
        a.episodes(params.episodes, |_, _| true);
        let np = if primitives { 4 } else { 0 };
        for s in 0..4 {
            for o in 0..np + 3 {
                let (got, want) = (a.q_kept(StateId(s as u32), o), q_star[s][o]);
                if want.is_nan() {
                    assert_eq!(got, f64::NEG_INFINITY, "{primitives} ({s}, {o})");
                } else {
                    assert!(
                        (got - want).abs() <= 1e-9 * want.abs(),
                        "primitives {primitives}: Q({s}, {o}) = {got}, Q* = {want}"
                    );
                }
            }
        }
        // Right cannot start at 2 (q_at), though its value there is kept (q_kept).
        assert_eq!(a.q_at(StateId(2), np), f64::NEG_INFINITY);
        assert!(a.q_kept(StateId(2), np) > 900.0);
    }
}

/// With noisy moves (p = 0.8) the option values are an expectation over slips; the
/// reference learner, with a step size lowered in stages (Q carried over with
/// `set_q`), comes within 0.5 % of Q* on every kept value.
#[test]
fn the_reference_learner_converges_to_q_star_of_a_noisy_smdp_with_a_point_option() {
    let (options, init) = corridor_options();
    let m = corridor(0.8);
    let q_star = corridor_q_star(0.8, m.gamma(), false);
    let mut q = vec![vec![0.0; 3]; 5];
    for (stage, alpha) in [0.1, 0.03, 0.01, 0.003].into_iter().enumerate() {
        let params = AgentParams {
            alpha,
            epsilon: 1.0,
            cap: 200,
            episodes: 4000,
            smdp: true,
            intra: true,
            interruption: false,
        };
        let seed = 11 + stage as u64;
        let mut a =
            ReferenceAgent::with_initiation(&m, false, &options, &init, params, seed).unwrap();
        for (s, row) in q.iter().enumerate() {
            for (o, &v) in row.iter().enumerate() {
                a.set_q(StateId(s as u32), o, v);
            }
        }
        a.episodes(params.episodes, |_, _| true);
        for (s, row) in q.iter_mut().enumerate() {
            for (o, v) in row.iter_mut().enumerate() {
                *v = a.q_kept(StateId(s as u32), o);
            }
        }
    }
    for s in 0..4 {
        for o in 0..3 {
            let (got, want) = (q[s][o], q_star[s][o]);
            if want.is_nan() {
                assert_eq!(got, f64::NEG_INFINITY);
            } else {
                assert!(
                    (got - want).abs() <= 5e-3 * want.abs(),
                    "Q({s}, {o}) = {got}, Q* = {want}"
                );
            }
        }
    }
}

/// The fast loops equal the reference bit for bit on the corridor with its point
/// option, with and without the primitives, for every switch combination, noisy and
/// not.
#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn fast_loops_are_bit_identical_to_the_reference_on_the_corridor_with_a_point_option() {
    let (options, init) = corridor_options();
    let mut ran = BTreeSet::new();
    for p in [1.0, 0.8] {
        let m = corridor(p);
        for (primitives, drop_succ) in [(false, false), (false, true), (true, false)] {
            let mut t = Tables::with_initiation(&m, primitives, &options, &init).unwrap();
            assert!(t.has_initiation_sets());
            if drop_succ {
                t.succ.clear();
            }
            for (c, &(smdp, intra, interruption)) in SWITCHES.iter().enumerate() {
                let (alpha, epsilon) = STEP_EXPLORE[c % STEP_EXPLORE.len()];
                let params = AgentParams {
                    alpha,
                    epsilon,
                    cap: if c % 3 == 2 { 5 } else { 100 },
                    episodes: 40,
                    smdp,
                    intra,
                    interruption,
                };
                let label = format!("corridor p {p}, primitives {primitives}, {params:?}");
                let seed = 50 + c as u64;
                let lp = compare(&m, primitives, &options, &init, &t, params, seed, &label);
                ran.insert(lp);
            }
        }
    }
    assert_eq!(ran, BTreeSet::from([Loop::Rows4, Loop::Rows8]), "{ran:?}");
}

/// Open-loop macros for the bit-identity tests: one action (a primitive without
/// intra-option updates), short ones, ones that walk into walls, and a long one the
/// small caps cut.
fn macros(mdp: &Mdp, n: usize) -> Vec<OptionDef> {
    use crate::mdp::Action::*;
    let all: [&[crate::mdp::Action]; 8] = [
        &[East, East, South],
        &[North, North],
        &[West, South, West, South],
        &[East],
        &[
            South, South, South, South, South, South, South, South, South, South, South,
        ],
        &[North, East, North, East],
        &[West, West, West, North, North, North],
        &[South, East],
    ];
    (0..n)
        .map(|i| OptionDef::open_loop(mdp, all[i % all.len()]))
        .collect()
}

/// Sets holding macros on `mdp`, each × every switch combination against the
/// reference: macros alone (rows of 4, 8 and wider), with the primitives (the width of
/// A∪L, whose loop without macros is the fixed one; and wider), and beside subgoal
/// options from `pool` with and without the primitives. Every one runs `Loop::Macros`.
fn check_macro_sets(name: &str, mdp: &Mdp, pool: &[StateId], episodes: u32) {
    let built = build_options(mdp, pool, 50.0, PlanParams::default()).unwrap();
    let cases: [(bool, usize, usize); 8] = [
        (false, 1, 0),
        (false, 3, 0),
        (false, 8, 0),
        (true, 1, 0),
        (true, 4, 0),
        (true, 13, 0),
        (true, 2, 2),
        (false, 3, 5),
    ];
    for (i, &(primitives, n_macros, n_goals)) in cases.iter().enumerate() {
        let mut options: Vec<OptionDef> = built.iter().take(n_goals).cloned().collect();
        // Macros after the first subgoal option and at the end: option order is free.
        let ms = macros(mdp, n_macros);
        let at = options.len().min(1);
        options.splice(at..at, ms[..n_macros / 2].iter().cloned());
        options.extend(ms[n_macros / 2..].iter().cloned());
        let t = Tables::new(mdp, primitives, &options).unwrap();
        assert!(t.has_macros());
        for (c, &(smdp, intra, interruption)) in SWITCHES.iter().enumerate() {
            let (alpha, epsilon) = STEP_EXPLORE[(i + c) % STEP_EXPLORE.len()];
            let params = AgentParams {
                alpha,
                epsilon,
                cap: if (i + c) % 4 == 3 { 9 } else { 400 },
                episodes,
                smdp,
                intra,
                interruption,
            };
            let label = format!(
                "{name}, macro set {i} (primitives {primitives}, {n_macros} macros, \
                 {n_goals} subgoals, stride {}), {params:?}",
                t.stride
            );
            let seed = 3000 + 10 * i as u64 + c as u64;
            let lp = compare(mdp, primitives, &options, &[], &t, params, seed, &label);
            assert_eq!(lp, Loop::Macros, "{label}");
        }
    }
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
fn the_macro_loop_is_bit_identical_to_the_reference_on_four_rooms_a_maze_and_ponds() {
    for (name, preset, p) in [
        (
            "four-rooms-pond",
            Preset::FourRoomsPond,
            Dynamics::default().p_intended,
        ),
        ("four-rooms-wall", Preset::FourRoomsWall, 1.0),
    ] {
        let m = mdp(&preset.grid(None, 0).unwrap(), p);
        let pool = pool(&m, &hand_subgoals(&m, preset));
        check_macro_sets(name, &m, &pool, 25);
    }
    let maze = Preset::Maze.grid(Some((11, 9)), 5).unwrap();
    let m = mdp(&maze, Dynamics::default().p_intended);
    check_macro_sets("maze 11×9", &m, &pool(&m, &[]), 25);
    let m = corridor(0.8);
    check_macro_sets("corridor", &m, &pool(&m, &[]), 40);
}

/// A macro in an initiation-set table is refused, by the tables and the reference.
#[test]
fn macros_take_no_initiation_sets_of_their_own() {
    let m = corridor(1.0);
    let (mut options, mut init) = corridor_options();
    options.push(OptionDef::open_loop(&m, &[crate::mdp::Action::East]));
    init.push(Initiation::Domain);
    let e = Tables::with_initiation(&m, true, &options, &init)
        .unwrap_err()
        .message();
    assert!(e.contains("macros"), "{e}");
    init[3] = Initiation::states(vec![StateId(0)]);
    let params = AgentParams::default();
    let e = ReferenceAgent::with_initiation(&m, true, &options, &init, params, 1)
        .unwrap_err()
        .message();
    assert!(e.contains("macro"), "{e}");
}
