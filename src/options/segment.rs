//! Subgoal identification (§3.1): rewriting each demonstration as consecutive segments,
//! each consistent with one candidate option.
//!
//! Definitions used throughout:
//! - Option g is *consistent* with step (s, a) when s is in g's initiation set (s can
//!   reach g, s ≠ g, s ≠ destination) and, under [`Consistency::Tied`] (default), a is
//!   one of g's optimal actions at s, or under [`Consistency::Strict`], a is g's
//!   deterministic, tie-broken action ([`ActionSet::first`], N, S, E, W order).
//! - A segment [i, j) with option g covers steps i..j−1 (states sᵢ..s_{j−1} with their
//!   actions) and ends in state s_j; every covered step must be consistent with g.
//!   Because g is not in its own initiation set, a segment can never run *through* g:
//!   it ends at the latest on the step that enters g (where the option terminates). It
//!   may end earlier: the next segment's option takes over (the paper's rewriting
//!   switches options at arbitrary steps).
//! - Fallback: a step with no consistent option (possible when the demonstrated action
//!   is blocked by a wall, or for p ≤ 1/4; under `tied` with p > 1/4 a step that moves
//!   never lacks one: the option of the cell it moves towards is consistent) becomes a
//!   one-step *primitive* segment with no subgoal, reported as such; it adds nothing
//!   to L.
//!
//! Greedy furthest reach (from each segment start take the option that stays
//! consistent longest) gives the fewest segments: consistency runs are closed under
//! taking suffixes, so the furthest end reachable from a later start is never
//! earlier, and the usual exchange argument applies. The tests compare it with an
//! exhaustive minimum over every way of cutting short demonstrations.
//!
//! Cost: O(G · P) to tabulate consistency for G goals and P distinct (state, action)
//! pairs, then O(G · n) per demonstration of n steps.

use serde::{Deserialize, Serialize};

use super::bank::PolicyBank;
use crate::demos::Demonstration;
use crate::mdp::{Action, Mdp, StateId};
use crate::plan::ActionSet;
use crate::rng::Rng;

/// Which of an option's actions count as consistent with a demonstrated one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Consistency {
    /// The demonstrated action is one of the option's optimal actions.
    #[default]
    Tied,
    /// The demonstrated action is the option's deterministic (first optimal) action.
    Strict,
}

impl Consistency {
    #[inline]
    pub fn accepts(self, set: ActionSet, a: Action) -> bool {
        match self {
            Consistency::Tied => set.contains(a),
            Consistency::Strict => set.first() == Some(a),
        }
    }
}

/// How to choose among options that reach equally far.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TieBreak {
    /// The subgoal with the fewest moves from the segment's end state, then the
    /// lowest state id.
    #[default]
    Nearest,
    /// The lowest state id.
    Lowest,
    /// Uniformly at random (stream SEGMENT of the request seed, drawn in order of
    /// demonstrations and segments).
    Random,
}

/// One segment of a demonstration: steps `start..end`, ending in state `end`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Segment {
    pub start: usize,
    pub end: usize,
    /// The option's subgoal; `None` for a primitive one-step fallback.
    pub subgoal: Option<StateId>,
}

/// Consistency of every candidate goal with every demonstrated step.
///
/// The distinct (state, action) pairs of the demonstrations are numbered; per goal a
/// bit set over those pairs says where the goal's option is consistent.
pub struct ConsistencyTable {
    /// The goals, ascending.
    pub goals: Vec<StateId>,
    /// Per demonstration, per step: the pair number.
    pub steps: Vec<Vec<u32>>,
    /// The distinct pairs.
    pub pairs: Vec<(StateId, Action)>,
    words: usize,
    /// goals.len() × words bits.
    bits: Vec<u64>,
}

impl ConsistencyTable {
    /// Tabulates consistency from a bank holding every goal of `goals` (ascending).
    pub fn new(
        mdp: &Mdp,
        bank: &PolicyBank,
        goals: &[StateId],
        demos: &[Demonstration],
        rule: Consistency,
    ) -> ConsistencyTable {
        let mut pair_id = std::collections::HashMap::new();
        let mut pairs = Vec::new();
        let steps: Vec<Vec<u32>> = demos
            .iter()
            .map(|d| {
                d.steps
                    .iter()
                    .map(|&(s, a)| {
                        *pair_id.entry((s, a)).or_insert_with(|| {
                            pairs.push((s, a));
                            pairs.len() as u32 - 1
                        })
                    })
                    .collect()
            })
            .collect();
        let words = pairs.len().div_ceil(64);
        let mut bits = vec![0u64; goals.len() * words];
        let dest = mdp.destination();
        for (gi, &g) in goals.iter().enumerate() {
            let row = &mut bits[gi * words..(gi + 1) * words];
            for (p, &(s, a)) in pairs.iter().enumerate() {
                if s == dest || s == g {
                    continue;
                }
                let set = bank.set(g, s).unwrap_or_default();
                if rule.accepts(set, a) {
                    row[p / 64] |= 1 << (p % 64);
                }
            }
        }
        ConsistencyTable {
            goals: goals.to_vec(),
            steps,
            pairs,
            words,
            bits,
        }
    }

    /// Whether goal number `gi` is consistent with pair `p`.
    #[inline]
    pub fn consistent(&self, gi: usize, p: u32) -> bool {
        self.bits[gi * self.words + p as usize / 64] >> (p % 64) & 1 == 1
    }

    /// Goal `gi`'s consistency bit set over the pairs.
    pub fn row(&self, gi: usize) -> &[u64] {
        &self.bits[gi * self.words..(gi + 1) * self.words]
    }

    /// How many steps from `start` of demonstration `d` goal `gi` stays consistent.
    pub fn run(&self, gi: usize, d: usize, start: usize) -> usize {
        self.steps[d][start..]
            .iter()
            .take_while(|&&p| self.consistent(gi, p))
            .count()
    }
}

/// Greedy furthest-reach segmentation of every demonstration, using only the goals
/// whose numbers are in `allowed` (ascending, into `table.goals`).
///
/// The reach of every allowed goal from a segment's start is found at once, over the
/// table turned on its side (`segment_by_columns`): per (state, action) pair, the
/// allowed goals consistent with it as a bit set. From the start, the set of goals still
/// consistent is ANDed with each next step's set until it would be empty; the steps
/// taken are the furthest reach and the last set is exactly the goals that reach that
/// far (in ascending order, as a scan goal by goal lists them). Cost per segment:
/// (reach + 1) · |allowed|/64 word operations. When that side-on table would exceed
/// [`SEGMENT_COLUMNS_BYTES`], the same answer comes from a walk along the demonstration
/// per goal (`segment_goal_by_goal`); a property test checks the two agree.
pub fn segment_all(
    mdp: &Mdp,
    table: &ConsistencyTable,
    allowed: &[usize],
    demos: &[Demonstration],
    tie_break: TieBreak,
    rng: &mut Rng,
) -> Vec<Vec<Segment>> {
    let bytes = table.pairs.len() * allowed.len().div_ceil(64) * 8;
    if bytes <= SEGMENT_COLUMNS_BYTES {
        segment_by_columns(mdp, table, allowed, demos, tie_break, rng)
    } else {
        segment_goal_by_goal(mdp, table, allowed, demos, tie_break, rng)
    }
}

/// The most memory [`segment_all`]'s side-on table may take (64×64 grids with
/// demonstrations of tens of thousands of distinct steps stay below it).
pub const SEGMENT_COLUMNS_BYTES: usize = 32 << 20;

/// The subgoal of a segment ending at step `end` among the `tied` goals that reach
/// that far (ascending), by the tie-break rule.
fn pick(
    mdp: &Mdp,
    table: &ConsistencyTable,
    demo: &Demonstration,
    end: usize,
    tied: &[usize],
    tie_break: TieBreak,
    rng: &mut Rng,
) -> StateId {
    let gi = match tie_break {
        TieBreak::Lowest => tied[0],
        TieBreak::Random => tied[rng.below(tied.len() as u32) as usize],
        TieBreak::Nearest => {
            if tied.len() == 1 {
                tied[0]
            } else {
                // Hop distances from the end state (grid moves are symmetric).
                let hops = mdp.reach_distances(demo.state(end));
                *tied
                    .iter()
                    .min_by_key(|&&gi| (hops[table.goals[gi].idx()], gi))
                    .expect("tied is not empty")
            }
        }
    };
    table.goals[gi]
}

/// The greedy loop shared by both ways of finding reaches: from each segment start
/// `i` of demonstration `d`, `furthest(d, i, tied)` returns the furthest reach of the
/// allowed goals and fills `tied` with the goals reaching that far (ascending); a reach
/// of 0 gives a one-step segment without an option.
fn segment_with(
    mdp: &Mdp,
    table: &ConsistencyTable,
    demos: &[Demonstration],
    tie_break: TieBreak,
    rng: &mut Rng,
    mut furthest: impl FnMut(usize, usize, &mut Vec<usize>) -> usize,
) -> Vec<Vec<Segment>> {
    let mut tied: Vec<usize> = Vec::new();
    let mut out = Vec::with_capacity(demos.len());
    for (d, demo) in demos.iter().enumerate() {
        let mut segs = Vec::new();
        let mut i = 0;
        while i < demo.len() {
            tied.clear();
            let best = furthest(d, i, &mut tied);
            let (end, subgoal) = if best == 0 {
                (i + 1, None)
            } else {
                let end = i + best;
                (
                    end,
                    Some(pick(mdp, table, demo, end, &tied, tie_break, rng)),
                )
            };
            segs.push(Segment {
                start: i,
                end,
                subgoal,
            });
            i = end;
        }
        out.push(segs);
    }
    out
}

/// [`segment_all`] over the side-on table.
fn segment_by_columns(
    mdp: &Mdp,
    table: &ConsistencyTable,
    allowed: &[usize],
    demos: &[Demonstration],
    tie_break: TieBreak,
    rng: &mut Rng,
) -> Vec<Vec<Segment>> {
    let words = allowed.len().div_ceil(64);
    // cols[p·words..]: bit j set when goal allowed[j] is consistent with pair p.
    let mut cols = vec![0u64; table.pairs.len() * words];
    for (j, &gi) in allowed.iter().enumerate() {
        for p in 0..table.pairs.len() {
            if table.consistent(gi, p as u32) {
                cols[p * words + j / 64] |= 1 << (j % 64);
            }
        }
    }
    let mut alive = vec![0u64; words];
    let mut next = vec![0u64; words];
    segment_with(mdp, table, demos, tie_break, rng, |d, i, tied| {
        let steps = &table.steps[d];
        alive.fill(!0);
        if !allowed.len().is_multiple_of(64) {
            alive[words - 1] = (1 << (allowed.len() % 64)) - 1;
        }
        let mut k = i;
        while k < steps.len() {
            let col = &cols[steps[k] as usize * words..][..words];
            let mut any = 0;
            for ((x, &a), &c) in next.iter_mut().zip(&alive).zip(col) {
                *x = a & c;
                any |= *x;
            }
            if any == 0 {
                break;
            }
            std::mem::swap(&mut alive, &mut next);
            k += 1;
        }
        if k > i {
            for (w, &bits) in alive.iter().enumerate() {
                let mut b = bits;
                while b != 0 {
                    tied.push(allowed[w * 64 + b.trailing_zeros() as usize]);
                    b &= b - 1;
                }
            }
        }
        k - i
    })
}

/// [`segment_all`] goal by goal: for each segment start, each allowed goal's run along
/// the demonstration ([`ConsistencyTable::run`]). No memory beyond the tied list.
fn segment_goal_by_goal(
    mdp: &Mdp,
    table: &ConsistencyTable,
    allowed: &[usize],
    demos: &[Demonstration],
    tie_break: TieBreak,
    rng: &mut Rng,
) -> Vec<Vec<Segment>> {
    segment_with(mdp, table, demos, tie_break, rng, |d, i, tied| {
        let mut best = 0;
        for &gi in allowed {
            let r = table.run(gi, d, i);
            if r > best {
                best = r;
                tied.clear();
            }
            if r == best && r > 0 {
                tied.push(gi);
            }
        }
        best
    })
}

// (proptest is a native-only dev-dependency.)
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::Dynamics;
    use crate::plan::PlanParams;
    use crate::rng::Rng;
    use proptest::prelude::*;

    /// The fewest segments of demonstration `d` over every way of cutting it, by
    /// enumerating all 2^(n−1) cut sets: a piece is valid when one goal is consistent
    /// with all of its steps, or when it is a single step no goal is consistent with.
    fn exhaustive_minimum(t: &ConsistencyTable, d: usize) -> usize {
        let n = t.steps[d].len();
        let valid = |i: usize, j: usize| {
            (0..t.goals.len()).any(|gi| (i..j).all(|k| t.consistent(gi, t.steps[d][k])))
                || (j == i + 1 && (0..t.goals.len()).all(|gi| !t.consistent(gi, t.steps[d][i])))
        };
        let mut best = usize::MAX;
        for cuts in 0u32..(1 << (n - 1)) {
            let mut start = 0;
            let mut count = 0;
            let mut ok = true;
            for k in 1..=n {
                if k == n || cuts >> (k - 1) & 1 == 1 {
                    if !valid(start, k) {
                        ok = false;
                        break;
                    }
                    count += 1;
                    start = k;
                }
            }
            if ok {
                best = best.min(count);
            }
        }
        best
    }

    fn random_grid(cells: &[u8], w: usize, h: usize) -> Option<Grid> {
        let mut rows = String::new();
        let mut dest = false;
        for r in 0..h {
            for c in 0..w {
                let ch = match cells[r * w + c] {
                    0 => '#',
                    _ if !dest => {
                        dest = true;
                        'G'
                    }
                    _ => '.',
                };
                rows.push(ch);
            }
            rows.push('\n');
        }
        dest.then(|| Grid::from_ascii(&rows).unwrap())
    }

    /// A random walk of `len` steps (possible moves only: the intended one or a slip).
    fn random_demo(mdp: &Mdp, seed: u64, len: usize) -> Option<Demonstration> {
        let mut rng = Rng::new(seed);
        let starts: Vec<u32> = (0..mdp.n_states() as u32)
            .filter(|&s| StateId(s) != mdp.destination())
            .collect();
        if starts.is_empty() {
            return None;
        }
        let mut s = StateId(*rng.choose(&starts));
        let mut steps = Vec::new();
        for _ in 0..len {
            if s == mdp.destination() {
                break;
            }
            let a = Action::ALL[rng.below(4) as usize];
            steps.push((s, a));
            // Mostly the intended move, sometimes a slip to a random direction.
            let dir = if rng.below(3) > 0 {
                a
            } else {
                Action::ALL[rng.below(4) as usize]
            };
            s = mdp.step(s, dir);
        }
        Some(Demonstration {
            steps,
            final_state: s,
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn greedy_segmentation_is_never_longer_than_the_exhaustive_minimum(
            cells in proptest::collection::vec(0u8..5, 16),
            seed in any::<u64>(),
            strict in any::<bool>(),
            p in prop_oneof![Just(2.0 / 3.0), Just(0.9), Just(0.25), Just(0.1)],
        ) {
            let Some(grid) = random_grid(&cells, 4, 4) else { return Ok(()); };
            let mdp = Mdp::new(&grid, Dynamics { p_intended: p, ..Default::default() }).unwrap();
            let Some(demo) = random_demo(&mdp, seed, 10) else { return Ok(()); };
            prop_assume!(!demo.is_empty());
            let goals: Vec<StateId> = (0..mdp.n_states() as u32).map(StateId).collect();
            let mut bank = PolicyBank::new(&mdp, 50.0, PlanParams::default()).unwrap();
            bank.ensure(&mdp, &goals).unwrap();
            let rule = if strict { Consistency::Strict } else { Consistency::Tied };
            let demos = [demo];
            let t = ConsistencyTable::new(&mdp, &bank, &goals, &demos, rule);
            let all: Vec<usize> = (0..goals.len()).collect();
            let segs = segment_all(&mdp, &t, &all, &demos, TieBreak::Nearest, &mut Rng::new(0));
            prop_assert_eq!(segs[0].len(), exhaustive_minimum(&t, 0));
            // The segments tile the demonstration and each is consistent with its option.
            let mut at = 0;
            for s in &segs[0] {
                prop_assert_eq!(s.start, at);
                at = s.end;
                if let Some(g) = s.subgoal {
                    let gi = goals.iter().position(|&x| x == g).unwrap();
                    for k in s.start..s.end {
                        let (st, a) = demos[0].steps[k];
                        prop_assert!(st != g && rule.accepts(bank.set(g, st).unwrap(), a));
                    }
                    prop_assert!(t.run(gi, 0, s.start) >= s.end - s.start);
                }
            }
            prop_assert_eq!(at, demos[0].len());
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn segmentation_equals_the_goal_by_goal_scan(
            cells in proptest::collection::vec(0u8..5, 64),
            seed in any::<u64>(),
            strict in any::<bool>(),
            keep in proptest::collection::vec(any::<bool>(), 64),
            p in prop_oneof![Just(2.0 / 3.0), Just(0.9), Just(1.0)],
        ) {
            let Some(grid) = random_grid(&cells, 8, 8) else { return Ok(()); };
            let mdp = Mdp::new(&grid, Dynamics { p_intended: p, ..Default::default() }).unwrap();
            // Random walks (short segments, many ties) and expert rollouts (long ones).
            let plan = crate::plan::Planner::solve(&mdp, &PlanParams::default()).unwrap();
            let expert = crate::demos::generate(
                &mdp,
                &plan,
                &crate::demos::DemoParams { count: 3, cap: 40, ..Default::default() },
                seed,
            )
            .map(|g| g.demos)
            .unwrap_or_default();
            let demos: Vec<Demonstration> = (0..3)
                .filter_map(|k| random_demo(&mdp, seed.wrapping_add(k), 30))
                .chain(expert)
                .filter(|d| !d.is_empty())
                .collect();
            prop_assume!(!demos.is_empty());
            let goals: Vec<StateId> = (0..mdp.n_states() as u32).map(StateId).collect();
            let mut bank = PolicyBank::new(&mdp, 50.0, PlanParams::default()).unwrap();
            bank.ensure(&mdp, &goals).unwrap();
            let rule = if strict { Consistency::Strict } else { Consistency::Tied };
            let t = ConsistencyTable::new(&mdp, &bank, &goals, &demos, rule);
            // Every goal, and a random subset (as the exact set cover re-segments with).
            let subset: Vec<usize> = (0..goals.len()).filter(|&i| keep[i % 64]).collect();
            for allowed in [(0..goals.len()).collect::<Vec<_>>(), subset] {
                for tb in [TieBreak::Nearest, TieBreak::Lowest, TieBreak::Random] {
                    let fast =
                        segment_by_columns(&mdp, &t, &allowed, &demos, tb, &mut Rng::new(seed));
                    let plain =
                        segment_goal_by_goal(&mdp, &t, &allowed, &demos, tb, &mut Rng::new(seed));
                    prop_assert_eq!(&fast, &plain);
                    // segment_all takes one of them.
                    let chosen = segment_all(&mdp, &t, &allowed, &demos, tb, &mut Rng::new(seed));
                    prop_assert_eq!(chosen, fast);
                }
            }
        }
    }

    #[test]
    fn a_walk_along_a_corridor_is_one_segment_to_its_end() {
        // G . . . . with the walk 4 → 3 → 2 (W, W): options towards 0, 1, 2 are all
        // consistent for both steps; 2 is where the segment ends, so `nearest` picks
        // it, `lowest` the destination 0.
        let grid = Grid::from_ascii(crate::grid::fixtures::CORRIDOR).unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let goals: Vec<StateId> = (0..5).map(StateId).collect();
        let mut bank = PolicyBank::new(&mdp, 50.0, PlanParams::default()).unwrap();
        bank.ensure(&mdp, &goals).unwrap();
        let demos = [Demonstration {
            steps: vec![(StateId(4), Action::West), (StateId(3), Action::West)],
            final_state: StateId(2),
        }];
        let t = ConsistencyTable::new(&mdp, &bank, &goals, &demos, Consistency::Tied);
        let all: Vec<usize> = (0..5).collect();
        let seg = |tb| segment_all(&mdp, &t, &all, &demos, tb, &mut Rng::new(1));
        let one = |g| {
            vec![vec![Segment {
                start: 0,
                end: 2,
                subgoal: Some(StateId(g)),
            }]]
        };
        assert_eq!(seg(TieBreak::Nearest), one(2));
        assert_eq!(seg(TieBreak::Lowest), one(0));
        // Goal 3 is passed through, so it can only cover the first step.
        assert_eq!(t.run(3, 0, 0), 1);
        // A blocked move (North into the wall) has no consistent option: primitive.
        let demos = [Demonstration {
            steps: vec![(StateId(2), Action::North), (StateId(2), Action::West)],
            final_state: StateId(1),
        }];
        let t = ConsistencyTable::new(&mdp, &bank, &goals, &demos, Consistency::Tied);
        let s = segment_all(&mdp, &t, &all, &demos, TieBreak::Nearest, &mut Rng::new(1));
        assert_eq!(
            s[0],
            vec![
                Segment {
                    start: 0,
                    end: 1,
                    subgoal: None
                },
                Segment {
                    start: 1,
                    end: 2,
                    subgoal: Some(StateId(1))
                }
            ]
        );
    }
}
