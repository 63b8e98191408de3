//! The whole of §3: demonstrations in, learned subgoals out.
//!
//! 1. Candidate options: one per state of every component a demonstration visits,
//!    solved once into a [`PolicyBank`] (§3, memoisation).
//! 2. Subgoal identification (§3.1): greedy furthest-reach segmentation of every
//!    demonstration ([`segment`](super::segment)); L is the union of the segments'
//!    subgoals (`set: greedy`, the paper's procedure) or a minimum set of subgoals
//!    that still rewrites every demonstration (`set: exact`, [`cover`](super::cover)),
//!    in which case the demonstrations are re-segmented with L's options only.
//! 3. Reduction (§3.2): Δ shortest paths among L ([`distance`](super::distance)),
//!    DBSCAN ([`dbscan`](super::dbscan)), clusters ranked by size (ties: lowest member
//!    state id), one representative drawn uniformly (stream SELECT) from each of the
//!    top k. Noise points are, by default, clusters of their own (`noise:
//!    singletons`), so a lone subgoal can still be chosen when there are fewer than k
//!    real clusters; `noise: drop` leaves them out. Fewer than k groups give fewer
//!    than k subgoals.
//!
//! Cost: G goal solves (G = states in demonstrated components; each O(S · sweeps)),
//! then O(G · steps) for consistency and segmentation, O(|L| · S log S) for distances
//! and O(|L|²) for DBSCAN. The goal solves dominate by far.

use super::bank::PolicyBank;
use super::cover::min_cover;
use super::dbscan::dbscan;
use super::distance::{distances_among, DeltaGraph};
use super::segment::{segment_all, ConsistencyTable, Segment, TieBreak};
use crate::demos::Demonstration;
use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::plan::PlanParams;
use crate::rng::{stream, Rng};

use super::params::{check_k, LearnParams, Noise, SetMode};
/// The most candidate subgoals L may hold before reduction: 4096. Their Δ distance
/// matrix is part of the result (`distances`), |L|² numbers at ≈ 64 bytes each at the
/// peak (the matrix, its JSON values and its text), so the limit is ≈ 1.1 GB; checked
/// as soon as L is known, before the distances are computed. (16 000 candidates, from
/// 16 000 one-step demonstrations on an open 128×128 world, aborted natively at 7.9 GB
/// and trapped wasm.)
pub const MAX_CANDIDATES: usize = 4096;
/// The most work the goal solves of one `learn-options` call may be estimated at, in
/// state updates: goals to solve × states × a bound on the sweeps of each
/// ([`sweeps_bound`]). 1.5·10^12 is ≈ 10 × every goal of the open 128×128 world at the
/// defaults (15 876² states × 605 sweeps ≈ 1.5·10^11, ≈ 7 s natively), so about a
/// minute or two; γ = 0.999 there (≈ 18 400 sweeps, 4.6·10^12) is over it (one such
/// request did not finish in 400 s). Checked when the goals to solve are known: after
/// the end-state shortcut, which needs only the final states' goals, has failed.
pub const MAX_GOAL_WORK: u64 = 1_500_000_000_000;
/// Peak bytes per entry of the distance matrix among the candidates, for messages.
pub const BYTES_PER_DISTANCE: u64 = 64;

/// Everything learning produced, for display and for building options.
#[derive(Clone, Debug, PartialEq)]
pub struct Learned {
    /// Per demonstration: its segments.
    pub segments: Vec<Vec<Segment>>,
    /// Steps no candidate option is consistent with (primitive segments).
    pub primitive_steps: usize,
    /// L, the subgoals before reduction, ascending.
    pub candidates: Vec<StateId>,
    /// |L| of the greedy segmentation.
    pub greedy_size: usize,
    /// |L| of the minimum cover (exact mode only).
    pub exact_size: Option<usize>,
    /// Whether the exact cover finished within its budget.
    pub proven_optimal: bool,
    /// Branch-and-bound nodes expanded (exact mode).
    pub exact_nodes: u64,
    /// Δ shortest-path distances among the candidates (+∞ where unreachable).
    pub distances: Vec<Vec<f64>>,
    /// Per candidate: its DBSCAN cluster, −1 for noise.
    pub labels: Vec<i32>,
    /// Per candidate: whether it is a DBSCAN core point.
    pub core: Vec<bool>,
    /// DBSCAN clusters (largest first), members ascending.
    pub clusters: Vec<Vec<StateId>>,
    /// The groups the selection ranks: the clusters, plus the noise points as
    /// singletons under `noise: singletons`, by size then lowest member.
    pub ranked: Vec<Vec<StateId>>,
    /// The learned subgoals: one representative of each of the top k groups, in
    /// group order.
    pub chosen: Vec<StateId>,
    /// Goals solved by this call (0 when the bank already held them all).
    pub goals_solved: usize,
}

/// Learns subgoals from demonstrations (§3), with a policy bank of its own (a caller
/// that learns again on the same transitions keeps one: `KeptBank::learn`).
///
/// ```
/// use options_playground::demos::Demonstration;
/// use options_playground::grid::Grid;
/// use options_playground::mdp::{Action, Dynamics, Mdp, StateId};
/// use options_playground::options::{learn, LearnParams};
///
/// // G . . . .    states 0..5; a walk from state 4 west to the destination G is
/// // # # # # #    one segment of G's own option, so G is the one learned subgoal.
/// let grid = Grid::from_ascii("G....\n#####").unwrap();
/// let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
/// let walk = Demonstration {
///     steps: (1..5).rev().map(|s| (StateId(s), Action::West)).collect(),
///     final_state: StateId(0),
/// };
/// let l = learn(&mdp, &[walk], &LearnParams::default(), 0).unwrap();
/// assert_eq!(l.segments[0].len(), 1);
/// assert_eq!(l.chosen, vec![StateId(0)]);
/// ```
pub fn learn(
    mdp: &Mdp,
    demos: &[Demonstration],
    params: &LearnParams,
    seed: u64,
) -> Result<Learned> {
    params.validate()?;
    let mut bank = PolicyBank::new(mdp, params.c, params.goal_plan)?;
    learn_with(&mut bank, mdp, demos, params, seed)
}

/// The goals a set of demonstrations needs: every state of every component a
/// demonstration visits, ascending.
pub fn needed_goals(mdp: &Mdp, demos: &[Demonstration]) -> Vec<StateId> {
    let comp = mdp.components();
    let mut seen = vec![false; comp.len()];
    for d in demos {
        for s in d.states() {
            seen[comp[s.idx()] as usize] = true;
        }
    }
    (0..mdp.n_states() as u32)
        .filter(|&s| seen[comp[s as usize] as usize])
        .map(StateId)
        .collect()
}

/// The canonical goal groups [`learn_with`] would solve for these demonstrations on top
/// of what `bank` holds: none when the end-state shortcut applies (whose final-state
/// goals this solves, as `learn_with` would), else the missing groups of every goal of
/// the demonstrated components. A caller can solve them elsewhere
/// ([`PolicyBank::solve_packed`], e.g. in other Web Workers) and import them first.
pub fn groups_to_solve(
    bank: &mut PolicyBank,
    mdp: &Mdp,
    demos: &[Demonstration],
    params: &LearnParams,
) -> Result<Vec<usize>> {
    params.validate()?;
    check_inputs(bank, mdp, demos, params)?;
    if end_state_shortcut(bank, mdp, demos, params)?.is_some() {
        return Ok(Vec::new());
    }
    let goals = needed_goals(mdp, demos);
    check_goal_work(mdp, missing_goals(bank, mdp, &goals), params)?;
    Ok(bank.missing_groups(&goals))
}

/// How many goals [`PolicyBank::ensure`] would solve for `goals` (whole canonical
/// groups of them).
fn missing_goals(bank: &PolicyBank, mdp: &Mdp, goals: &[StateId]) -> usize {
    (bank.missing_groups(goals).len() * crate::plan::LANES).min(mdp.n_states())
}

/// The checks [`learn_with`] makes on its bank and demonstrations.
fn check_inputs(
    bank: &PolicyBank,
    mdp: &Mdp,
    demos: &[Demonstration],
    params: &LearnParams,
) -> Result<()> {
    if !bank.fits(mdp, params.c, &params.goal_plan) {
        return Err(Error::InvalidRequest(
            "the policy bank was built for another grid, dynamics, c or goal_plan".into(),
        ));
    }
    if demos.is_empty() {
        return Err(Error::InvalidDemonstration(
            "the demonstration list is empty: give at least one".into(),
        ));
    }
    for (i, d) in demos.iter().enumerate() {
        for s in d.states() {
            mdp.check_state(s.0 as i64)?;
        }
        d.validate(mdp, i)?;
    }
    Ok(())
}

/// [`learn`] with a caller-kept bank (reused across calls on the same world).
pub fn learn_with(
    bank: &mut PolicyBank,
    mdp: &Mdp,
    demos: &[Demonstration],
    params: &LearnParams,
    seed: u64,
) -> Result<Learned> {
    params.validate()?;
    check_inputs(bank, mdp, demos, params)?;
    let before = bank.solved;
    let (goals, table, mut segments) = match end_state_shortcut(bank, mdp, demos, params)? {
        Some(found) => found,
        None => {
            let goals = needed_goals(mdp, demos);
            check_goal_work(mdp, missing_goals(bank, mdp, &goals), params)?;
            bank.ensure(mdp, &goals)?;
            let table = ConsistencyTable::new(mdp, bank, &goals, demos, params.consistency);
            let all: Vec<usize> = (0..goals.len()).collect();
            let mut seg_rng = Rng::stream(seed, &[stream::SEGMENT]);
            let segments = segment_all(mdp, &table, &all, demos, params.tie_break, &mut seg_rng);
            (goals, table, segments)
        }
    };
    let goals_solved = bank.solved - before;
    let mut in_l = vec![false; goals.len()];
    for s in segments.iter().flatten() {
        if let Some(g) = s.subgoal {
            in_l[goals.binary_search(&g).expect("a candidate goal")] = true;
        }
    }
    let greedy: Vec<usize> = (0..goals.len()).filter(|&i| in_l[i]).collect();
    let greedy_size = greedy.len();
    let primitive_steps = segments
        .iter()
        .flatten()
        .filter(|s| s.subgoal.is_none())
        .count();
    let (l_idx, exact_size, proven_optimal, exact_nodes) = match params.set {
        SetMode::Greedy => (greedy, None, false, 0),
        SetMode::Exact => {
            let rows: Vec<&[u64]> = (0..goals.len()).map(|i| table.row(i)).collect();
            let cover = min_cover(&rows, table.pairs.len(), &greedy, params.exact_budget);
            // Re-segment with L's options only (fewest segments given L).
            let mut rng = Rng::stream(seed, &[stream::SEGMENT]);
            segments = segment_all(
                mdp,
                &table,
                &cover.chosen,
                demos,
                params.tie_break,
                &mut rng,
            );
            let n = cover.chosen.len();
            (cover.chosen, Some(n), cover.proven_optimal, cover.nodes)
        }
    };
    check_candidates(l_idx.len())?;
    let candidates: Vec<StateId> = l_idx.iter().map(|&i| goals[i]).collect();
    let Reduced {
        distances,
        labels,
        core,
        clusters,
        ranked,
        chosen,
    } = reduce(mdp, &candidates, params, seed)?;
    Ok(Learned {
        segments,
        primitive_steps,
        candidates,
        greedy_size,
        exact_size,
        proven_optimal,
        exact_nodes,
        distances,
        labels,
        core,
        clusters,
        ranked,
        chosen,
        goals_solved,
    })
}

/// §3.2's reduction of candidate subgoals, as [`learn_with`] runs it after the
/// segmentation (and the changepoint method after its own, `discover::changepoint`):
/// Δ shortest paths among `candidates` (distinct, ascending), DBSCAN with
/// `params.eps` and `params.min_points`, the groups ranked by size then lowest member
/// (noise points as singletons under `noise: singletons`), and one representative
/// drawn uniformly (stream SELECT of `seed`) from each of the top `params.k`.
pub(crate) fn reduce(
    mdp: &Mdp,
    candidates: &[StateId],
    params: &LearnParams,
    seed: u64,
) -> Result<Reduced> {
    let distances = distances_among(&DeltaGraph::new(mdp), candidates)?;
    let keys: Vec<u32> = candidates.iter().map(|s| s.0).collect();
    let cl = dbscan(&distances, &keys, params.eps, params.min_points)?;
    let clusters: Vec<Vec<StateId>> = cl
        .clusters
        .iter()
        .map(|m| m.iter().map(|&i| candidates[i]).collect())
        .collect();
    let mut ranked = clusters.clone();
    if params.noise == Noise::Singletons {
        for (i, &label) in cl.labels.iter().enumerate() {
            if label < 0 {
                ranked.push(vec![candidates[i]]);
            }
        }
    }
    crate::sort::sort_by(&mut ranked, |a, b| {
        b.len().cmp(&a.len()).then(a[0].cmp(&b[0]))
    });
    let mut rng = Rng::stream(seed, &[stream::SELECT]);
    let chosen = ranked
        .iter()
        .take(params.k)
        .map(|g| *rng.choose(g))
        .collect();
    Ok(Reduced {
        distances,
        labels: cl.labels,
        core: cl.core,
        clusters,
        ranked,
        chosen,
    })
}

/// What [`reduce`] gives: the fields of [`Learned`] of the same names.
pub(crate) struct Reduced {
    pub distances: Vec<Vec<f64>>,
    pub labels: Vec<i32>,
    pub core: Vec<bool>,
    pub clusters: Vec<Vec<StateId>>,
    pub ranked: Vec<Vec<StateId>>,
    pub chosen: Vec<StateId>,
}

/// A bound on the sweeps one goal solve takes: plain value iteration's contraction,
/// the sweeps until γ^n ≤ `goal_plan.tolerance` (relative), at most `max_sweeps` (the
/// solver's Gauss–Seidel order usually needs far fewer). By repeated multiplication, so
/// the same on every platform.
pub fn sweeps_bound(gamma: f64, plan: &PlanParams) -> u64 {
    let (mut x, mut n) = (1.0f64, 0u64);
    while x > plan.tolerance && n < plan.max_sweeps as u64 {
        x *= gamma;
        n += 1;
    }
    n.max(1)
}

/// Refuses goal solves estimated over [`MAX_GOAL_WORK`]: `n_goals` goal MDPs of the
/// world's states, each within [`sweeps_bound`] sweeps.
pub fn check_goal_work(mdp: &Mdp, n_goals: usize, params: &LearnParams) -> Result<()> {
    let s = mdp.n_states() as u64;
    let sweeps = sweeps_bound(mdp.gamma(), &params.goal_plan);
    let work = (n_goals as u64).saturating_mul(s).saturating_mul(sweeps);
    if work <= MAX_GOAL_WORK {
        return Ok(());
    }
    Err(Error::too_large(
        "learn-options",
        format!(
            "an estimated {work:.2e} state updates ({n_goals} goal MDPs of {s} states, each within ≈ {sweeps} sweeps at γ = {}, goal_plan.tolerance = {})",
            crate::numtext::Num(mdp.gamma()),
            crate::numtext::Sci(params.goal_plan.tolerance)
        ),
        format!("{MAX_GOAL_WORK:.1e} (≈ 10 × every goal of the 128×128 world at the defaults)"),
        "dynamics.gamma, goal_plan.max_sweeps or the world's size",
    ))
}

/// Refuses an L of more than [`MAX_CANDIDATES`] subgoals, before its distance matrix.
pub fn check_candidates(n: usize) -> Result<()> {
    if n <= MAX_CANDIDATES {
        return Ok(());
    }
    let bytes = |n: usize| (n as u64).pow(2) * BYTES_PER_DISTANCE;
    Err(Error::too_large(
        "learn-options",
        format!(
            "L has {n} candidate subgoals, whose distance matrix needs ≈ {}",
            crate::error::bytes_text(bytes(n))
        ),
        format!(
            "{MAX_CANDIDATES} candidates (≈ {})",
            crate::error::bytes_text(bytes(MAX_CANDIDATES))
        ),
        "the number of demonstrations (fewer or shorter ones give fewer candidates)",
    ))
}

type Tabulated = (Vec<StateId>, ConsistencyTable, Vec<Vec<Segment>>);

/// The one case the greedy segmentation can be known without solving every goal.
///
/// With `set: greedy` and `tie_break: nearest`: if the option of a demonstration's
/// final state f is consistent with every step of it, no option reaches further (the
/// segment from step 0 covers the whole demonstration), and among all options that
/// reach that far f is the unique nearest to the segment's end state (f itself, 0
/// moves). So the full computation would return exactly one segment with subgoal f.
/// When that holds for every demonstration only their final states are solved — one
/// goal (the destination) when they all reach it, as on every pond-free grid, where
/// the expert's policy is the destination option's. Otherwise `None`: every goal is
/// needed, because the furthest reach from step 0 is then a maximum over all of them.
fn end_state_shortcut(
    bank: &mut PolicyBank,
    mdp: &Mdp,
    demos: &[Demonstration],
    params: &LearnParams,
) -> Result<Option<Tabulated>> {
    if params.set != SetMode::Greedy || params.tie_break != TieBreak::Nearest {
        return Ok(None);
    }
    let mut finals: Vec<StateId> = demos.iter().map(|d| d.final_state).collect();
    crate::sort::sort(&mut finals);
    finals.dedup();
    bank.ensure(mdp, &finals)?;
    let table = ConsistencyTable::new(mdp, bank, &finals, demos, params.consistency);
    let mut segments = Vec::with_capacity(demos.len());
    for (d, demo) in demos.iter().enumerate() {
        let f = finals
            .binary_search(&demo.final_state)
            .expect("listed above");
        if table.run(f, d, 0) < demo.len() {
            return Ok(None);
        }
        segments.push(vec![Segment {
            start: 0,
            end: demo.len(),
            subgoal: Some(demo.final_state),
        }]);
    }
    Ok(Some((finals, table, segments)))
}

/// The baseline R: `k` distinct states drawn uniformly (stream RANDOM_SUBGOALS), never
/// the destination (walls are not states). Fewer when the grid has fewer states.
pub fn random_subgoals(mdp: &Mdp, k: usize, seed: u64) -> Result<Vec<StateId>> {
    check_k(k)?;
    let pool: Vec<StateId> = (0..mdp.n_states() as u32)
        .map(StateId)
        .filter(|&s| s != mdp.destination())
        .collect();
    Ok(Rng::stream(seed, &[stream::RANDOM_SUBGOALS]).sample(pool, k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demos::{generate, DemoParams};
    use crate::grid::{Grid, Preset};
    use crate::mdp::{Action, Dynamics};
    use crate::options::segment::Consistency;
    use crate::plan::Planner;

    fn world(p: Preset) -> Mdp {
        Mdp::new(&p.grid(None, 0).unwrap(), Dynamics::default()).unwrap()
    }

    fn demos(mdp: &Mdp, seed: u64) -> Vec<Demonstration> {
        let plan = Planner::solve(mdp, &PlanParams::default()).unwrap();
        generate(mdp, &plan, &DemoParams::default(), seed)
            .unwrap()
            .demos
    }

    #[test]
    fn four_rooms_wall_learns_only_the_destination() {
        // The expert's MDP and the destination's option MDP have the same optimal
        // policy when there are no ponds, so one option explains every demonstration.
        let mdp = world(Preset::FourRoomsWall);
        let l = learn(&mdp, &demos(&mdp, 3), &LearnParams::default(), 3).unwrap();
        assert_eq!(l.candidates, vec![mdp.destination()]);
        assert_eq!(l.chosen, vec![mdp.destination()]);
        assert!(l.segments.iter().all(|s| s.len() == 1));
    }

    #[test]
    fn the_end_state_shortcut_gives_the_full_computation_s_segments() {
        // Against the full computation: every goal solved, every goal segmenting.
        for (preset, size) in [
            (Preset::FourRoomsWall, None),
            (Preset::FourRoomsPond, None),
            (Preset::OpenRoom, Some((9, 7))),
            (Preset::Maze, Some((15, 11))),
        ] {
            let mdp = Mdp::new(&preset.grid(size, 2).unwrap(), Dynamics::default()).unwrap();
            for seed in 0..5 {
                let mut d = demos(&mdp, seed);
                if seed == 4 {
                    // Capped demonstrations end elsewhere than the destination.
                    let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
                    d = generate(
                        &mdp,
                        &plan,
                        &DemoParams {
                            count: 4,
                            cap: 3,
                            ..Default::default()
                        },
                        seed,
                    )
                    .unwrap()
                    .demos;
                }
                let p = LearnParams::default();
                let fast = learn(&mdp, &d, &p, seed).unwrap();
                let goals = needed_goals(&mdp, &d);
                let mut bank = PolicyBank::new(&mdp, p.c, p.goal_plan).unwrap();
                bank.ensure(&mdp, &goals).unwrap();
                let t = ConsistencyTable::new(&mdp, &bank, &goals, &d, p.consistency);
                let all: Vec<usize> = (0..goals.len()).collect();
                let full = segment_all(&mdp, &t, &all, &d, p.tie_break, &mut Rng::new(0));
                assert_eq!(fast.segments, full, "{preset:?} seed {seed}");
                if preset != Preset::FourRoomsPond && seed < 4 {
                    // One goal asked for: its canonical group is solved.
                    assert!(
                        fast.goals_solved <= crate::plan::LANES,
                        "{preset:?}: the shortcut applies"
                    );
                }
            }
        }
    }

    #[test]
    fn exact_set_is_never_larger_than_greedy_and_is_a_valid_rewriting() {
        let mdp = world(Preset::FourRoomsPond);
        for seed in 0..4 {
            let d = demos(&mdp, seed);
            let p = LearnParams {
                set: SetMode::Exact,
                ..Default::default()
            };
            let l = learn(&mdp, &d, &p, seed).unwrap();
            assert!(l.proven_optimal);
            assert!(l.exact_size.unwrap() <= l.greedy_size);
            assert_eq!(l.candidates.len(), l.exact_size.unwrap());
            for (demo, segs) in d.iter().zip(&l.segments) {
                assert_eq!(segs.last().unwrap().end, demo.len());
                for s in segs {
                    let g = s
                        .subgoal
                        .expect("pond demonstrations never need primitives");
                    assert!(l.candidates.contains(&g));
                }
            }
        }
    }

    #[test]
    fn exact_size_equals_a_brute_force_minimum_over_subsets_of_states() {
        // A 4×3 pond world the expert walks round; brute force over all 2^12 subsets
        // of goals: the smallest X such that every step some option explains is
        // explained by an option of X.
        let grid = Grid::from_ascii("G.~.\n..~.\n....").unwrap();
        let mut dynamics = Dynamics::default();
        dynamics.rewards.pond = -1000.0;
        let mdp = Mdp::new(&grid, dynamics).unwrap();
        let n = mdp.n_states();
        let mut bank = PolicyBank::new(&mdp, 50.0, PlanParams::default()).unwrap();
        let goals: Vec<StateId> = (0..n as u32).map(StateId).collect();
        bank.ensure(&mdp, &goals).unwrap();
        for seed in 0..12 {
            let d = demos(&mdp, seed);
            for rule in [Consistency::Tied, Consistency::Strict] {
                let p = LearnParams {
                    set: SetMode::Exact,
                    consistency: rule,
                    goal_plan: PlanParams::default(),
                    ..Default::default()
                };
                let l = learn(&mdp, &d, &p, seed).unwrap();
                let ok = |g: usize, s: StateId, a: Action| {
                    s != mdp.destination()
                        && s != StateId(g as u32)
                        && rule.accepts(bank.set(StateId(g as u32), s).unwrap(), a)
                };
                let steps: Vec<(StateId, Action)> =
                    d.iter().flat_map(|x| x.steps.iter().copied()).collect();
                let need: Vec<_> = steps
                    .iter()
                    .filter(|&&(s, a)| (0..n).any(|g| ok(g, s, a)))
                    .collect();
                let best = (0u32..1 << n)
                    .filter(|m| {
                        need.iter()
                            .all(|&&(s, a)| (0..n).any(|g| m >> g & 1 == 1 && ok(g, s, a)))
                    })
                    .map(|m| m.count_ones() as usize)
                    .min()
                    .unwrap();
                assert_eq!(l.exact_size, Some(best), "seed {seed} {rule:?}");
                assert!(l.proven_optimal);
                let prim = l
                    .segments
                    .iter()
                    .flatten()
                    .filter(|s| s.subgoal.is_none())
                    .count();
                assert_eq!(
                    prim,
                    steps.len() - need.len(),
                    "only unexplainable steps are primitive"
                );
            }
        }
    }

    #[test]
    fn chosen_subgoals_come_from_the_top_groups_and_are_seeded() {
        let mdp = world(Preset::FourRoomsPond);
        let d = demos(&mdp, 11);
        let p = LearnParams::default();
        let a = learn(&mdp, &d, &p, 5).unwrap();
        let again = learn(&mdp, &d, &p, 5).unwrap();
        // The second call may reuse the kept bank: only the work differs.
        assert_eq!(
            a,
            Learned {
                goals_solved: a.goals_solved,
                ..again
            }
        );
        assert_eq!(a.chosen.len(), a.ranked.len().min(4));
        for (g, c) in a.ranked.iter().zip(&a.chosen) {
            assert!(g.contains(c));
        }
        for w in a.ranked.windows(2) {
            assert!(w[0].len() > w[1].len() || (w[0].len() == w[1].len() && w[0][0] < w[1][0]));
        }
        let drop = learn(
            &mdp,
            &d,
            &LearnParams {
                noise: Noise::Drop,
                ..p
            },
            5,
        )
        .unwrap();
        assert_eq!(drop.ranked, drop.clusters);
    }

    #[test]
    fn a_reused_bank_gives_the_same_answer_without_solving_again() {
        let mdp = world(Preset::FourRoomsPond);
        // `lowest` needs every goal (no end-state shortcut).
        let p = LearnParams {
            tie_break: TieBreak::Lowest,
            ..Default::default()
        };
        let mut bank = PolicyBank::new(&mdp, p.c, p.goal_plan).unwrap();
        let first = learn_with(&mut bank, &mdp, &demos(&mdp, 1), &p, 1).unwrap();
        assert_eq!(first.goals_solved, mdp.n_states());
        let second = learn_with(&mut bank, &mdp, &demos(&mdp, 2), &p, 2).unwrap();
        assert_eq!(second.goals_solved, 0);
        let fresh = learn(&mdp, &demos(&mdp, 2), &p, 2).unwrap();
        assert_eq!(
            Learned {
                goals_solved: 0,
                ..fresh
            },
            second
        );
        let other = LearnParams { c: 10.0, ..p };
        assert!(learn_with(&mut bank, &mdp, &demos(&mdp, 2), &other, 2).is_err());
    }

    #[test]
    fn the_kept_bank_changes_nothing_but_the_work() {
        // `lowest` needs every goal (no end-state shortcut), so reuse shows in the count.
        let p = LearnParams {
            tie_break: TieBreak::Lowest,
            ..Default::default()
        };
        let pond = world(Preset::FourRoomsPond);
        let wall = world(Preset::FourRoomsWall);
        // Four rooms with the pond moved and the destination elsewhere: the same
        // transitions as `pond`, so its bank fits.
        let mut g = Preset::FourRoomsPond.grid(None, 0).unwrap();
        g.set_cell(crate::grid::Coord::new(2, 2), crate::grid::Cell::Pond)
            .unwrap();
        g.set_destination(crate::grid::Coord::new(9, 3)).unwrap();
        let moved = Mdp::new(&g, Dynamics::default()).unwrap();
        assert_eq!(moved.next(), pond.next());
        let fresh = |mdp: &Mdp, seed: u64| {
            let mut bank = PolicyBank::new(mdp, p.c, p.goal_plan).unwrap();
            learn_with(&mut bank, mdp, &demos(mdp, seed), &p, seed).unwrap()
        };
        let mut kept = crate::options::KeptBank::new();
        let steps: [(&Mdp, u64, bool); 5] = [
            (&pond, 1, false),
            (&pond, 2, true),
            (&moved, 3, true),
            (&wall, 4, false),
            (&pond, 5, false),
        ];
        for (mdp, seed, reused) in steps {
            let again = kept.learn(mdp, &demos(mdp, seed), &p, seed).unwrap();
            let reference = fresh(mdp, seed);
            assert_eq!(again.goals_solved == 0, reused, "seed {seed}");
            assert_eq!(
                Learned {
                    goals_solved: 0,
                    ..again
                },
                Learned {
                    goals_solved: 0,
                    ..reference
                },
                "seed {seed}"
            );
        }
        // A call without a keeper starts cold every time.
        let p2 = learn(&pond, &demos(&pond, 2), &p, 2).unwrap();
        assert_eq!(p2.goals_solved, pond.n_states());
    }

    #[test]
    fn bad_parameters_and_demonstrations_are_refused() {
        let mdp = world(Preset::FourRoomsPond);
        let d = demos(&mdp, 1);
        let bad = |p: LearnParams| learn(&mdp, &d, &p, 0).unwrap_err().to_string();
        let base = LearnParams::default();
        assert!(bad(LearnParams { k: 0, ..base }).contains("k = 0"));
        assert!(bad(LearnParams { k: 65, ..base }).contains("between 1 and 64"));
        assert!(bad(LearnParams { eps: 0.0, ..base }).contains("eps"));
        assert!(bad(LearnParams {
            eps: f64::NAN,
            ..base
        })
        .contains("eps"));
        assert!(bad(LearnParams {
            min_points: 0,
            ..base
        })
        .contains("min_points"));
        assert!(bad(LearnParams { c: -1.0, ..base }).contains("c ="));
        assert!(learn(&mdp, &[], &base, 0)
            .unwrap_err()
            .to_string()
            .contains("empty"));
        let impossible = Demonstration {
            steps: vec![(StateId(5), Action::East)],
            final_state: StateId(90),
        };
        assert!(learn(&mdp, &[impossible], &base, 0)
            .unwrap_err()
            .to_string()
            .contains("cannot lead"));
        let out_of_range = Demonstration {
            steps: vec![(StateId(5000), Action::East)],
            final_state: StateId(5),
        };
        assert!(matches!(
            learn(&mdp, &[out_of_range], &base, 0),
            Err(Error::StateOutOfRange { .. })
        ));
        let empty = Demonstration {
            steps: vec![],
            final_state: StateId(5),
        };
        assert!(learn(&mdp, &[empty], &base, 0)
            .unwrap_err()
            .to_string()
            .contains("empty"));
    }

    #[test]
    fn random_subgoals_are_distinct_seeded_and_avoid_the_destination() {
        let mdp = world(Preset::FourRoomsWall);
        let r = random_subgoals(&mdp, 64, 9).unwrap();
        assert_eq!(r.len(), 64);
        let mut s = r.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), 64);
        assert!(!r.contains(&mdp.destination()));
        assert_eq!(r, random_subgoals(&mdp, 64, 9).unwrap());
        assert_ne!(r, random_subgoals(&mdp, 64, 10).unwrap());
        assert!(random_subgoals(&mdp, 0, 1).is_err());
        assert!(random_subgoals(&mdp, 65, 1).is_err());
        // A tiny grid has fewer states than k: all of them but the destination.
        let tiny = Mdp::new(&Grid::from_ascii("G.\n..").unwrap(), Dynamics::default()).unwrap();
        assert_eq!(random_subgoals(&tiny, 4, 0).unwrap().len(), 3);
    }
}
