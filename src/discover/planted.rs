//! How well found structure matches planted structure (issue 33, "Planted structure"):
//! boundary precision, recall and F1 against the waypoint expert's switch points, and
//! the subgoal-set recovery. `discover` reports them ([`report`]) for a demonstration
//! method, and `learn-options` for L, whenever the demonstrations are the waypoint
//! expert's (a pass over the demonstrations: it needs no `quality`).
//!
//! Decisions (docs/decisions.md):
//! - Boundaries match one to one: a found boundary f matches a planted boundary p when
//!   |f − p| ≤ t (steps), and the measures count a largest such matching (found by a
//!   two-pointer sweep over both sorted lists, which is maximal for windows of one
//!   width; tested against brute force).
//! - Precision = matched / found, recall = matched / planted; a ratio 0/0 is 1 (nothing
//!   found is no false alarm, nothing planted is nothing missed); F1 = 2PR / (P + R),
//!   0 when P + R = 0.
//! - Recovery: a planted cell is recovered when some found subgoal is within r moves of
//!   it (the fewest moves of positive probability from the planted cell to the
//!   subgoal, `Mdp::reach_distances`).
//! - Over many demonstrations the boundary counts are summed before the ratios are taken
//!   (micro-averaged: a long demonstration weighs more). Only boundaries strictly inside
//!   a demonstration count, on both sides: a switch at step 0 (a start on the first
//!   waypoint) or a boundary at its last state is no switch between two pieces.

use crate::mdp::{Mdp, StateId};
use crate::schema::Int;

/// The range of the boundary tolerance and of the recovery radius.
pub const TOLERANCE: Int = Int::between(0, 1000);

crate::schema::params! {
    /// How found structure is matched to the waypoint expert's planted structure.
    pub struct PlantedParams {
        help: "Matching found structure to the waypoint expert's (issue 33): the boundary tolerance and the recovery radius.",
        errors: "",
    }
    /// A found boundary matches a planted switch within this many steps.
    boundary_tolerance: u32 = 2, TOLERANCE.shape(),
        "Waypoint demonstrations only: a found boundary matches a planted switch point within this many steps (boundary F1).";
    /// A planted cell is recovered by a found subgoal within this many moves.
    recovery_radius: u32 = 1, TOLERANCE.shape(),
        "Waypoint demonstrations only: a planted waypoint is recovered when a found subgoal is within this many moves of it.";
}

/// Boundary precision, recall and F1, and the counts they come from.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Boundaries {
    pub matched: usize,
    pub found: usize,
    pub planted: usize,
    pub precision: f64,
    pub recall: f64,
    pub f1: f64,
}

/// The size of a largest one-to-one matching of `found` to `planted` step indices
/// within `t` steps.
pub fn matched(found: &[usize], planted: &[usize], t: usize) -> usize {
    let (mut f, mut p) = (found.to_vec(), planted.to_vec());
    f.sort_unstable();
    p.sort_unstable();
    let (mut i, mut j, mut m) = (0, 0, 0);
    while i < p.len() && j < f.len() {
        if f[j].abs_diff(p[i]) <= t {
            m += 1;
            i += 1;
            j += 1;
        } else if f[j] < p[i] {
            j += 1;
        } else {
            i += 1;
        }
    }
    m
}

/// Boundary precision, recall and F1 of `found` against `planted`, tolerance `t`.
pub fn boundaries(found: &[usize], planted: &[usize], t: usize) -> Boundaries {
    Boundaries::of_counts(matched(found, planted, t), found.len(), planted.len())
}

impl Boundaries {
    /// The ratios of `matched` boundaries of `found` found and `planted` planted (0/0 is
    /// 1; F1 is 0 when both ratios are).
    pub fn of_counts(matched: usize, found: usize, planted: usize) -> Boundaries {
        let ratio = |a: usize, b: usize| if b == 0 { 1.0 } else { a as f64 / b as f64 };
        let (precision, recall) = (ratio(matched, found), ratio(matched, planted));
        let f1 = if precision + recall == 0.0 {
            0.0
        } else {
            2.0 * precision * recall / (precision + recall)
        };
        Boundaries {
            matched,
            found,
            planted,
            precision,
            recall,
            f1,
        }
    }
}

/// How many of `planted` have some of `found` within `r` moves.
pub fn recovered(mdp: &Mdp, found: &[StateId], planted: &[StateId], r: u32) -> usize {
    let dist: Vec<Vec<u32>> = found.iter().map(|&g| mdp.reach_distances(g)).collect();
    planted
        .iter()
        .filter(|p| dist.iter().any(|d| d[p.idx()] <= r))
        .count()
}

/// How well a method's structure matches the planted one, over every demonstration.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Report {
    pub boundary_tolerance: u32,
    pub recovery_radius: u32,
    /// The boundary counts summed over the demonstrations, and their ratios.
    pub boundaries: Boundaries,
    /// Planted waypoints with a found subgoal within the radius, of `planted`.
    pub recovered: usize,
    pub planted: usize,
}

/// The boundaries of one demonstration of `len` steps (`len + 1` states) that count:
/// those strictly inside it.
fn inside(b: &[usize], len: usize) -> Vec<usize> {
    b.iter().copied().filter(|&i| i > 0 && i < len).collect()
}

/// The report of a method whose boundaries per demonstration are `found` (as
/// `Picked::boundaries` counts them) and whose subgoals are `subgoals`, against the
/// waypoint expert's `switches` (per demonstration) and `planted` waypoints; `lens`
/// are the demonstrations' step counts.
pub fn report(
    mdp: &Mdp,
    lens: &[usize],
    found: &[Vec<usize>],
    switches: &[Vec<usize>],
    subgoals: &[StateId],
    planted: &[StateId],
    p: &PlantedParams,
) -> Report {
    let (mut m, mut f, mut q) = (0, 0, 0);
    for (i, &len) in lens.iter().enumerate() {
        let fd = inside(found.get(i).map_or(&[][..], |v| v), len);
        let sw = inside(switches.get(i).map_or(&[][..], |v| v), len);
        m += matched(&fd, &sw, p.boundary_tolerance as usize);
        f += fd.len();
        q += sw.len();
    }
    let b = Boundaries::of_counts(m, f, q);
    let mut distinct = planted.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    Report {
        boundary_tolerance: p.boundary_tolerance,
        recovery_radius: p.recovery_radius,
        boundaries: b,
        recovered: recovered(mdp, subgoals, &distinct, p.recovery_radius),
        planted: distinct.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::Dynamics;

    /// By hand: planted 10, 20, 30; found 9, 12, 31, 50, t = 2 → 9–10 and 31–30 match
    /// (12 is within 2 of 10 only, which 9 took), so 2 of 4 found, 2 of 3 planted:
    /// P = 1/2, R = 2/3, F1 = 2·(1/3)/(7/6) = 4/7.
    #[test]
    fn precision_recall_and_f1_by_hand() {
        let b = boundaries(&[50, 12, 9, 31], &[10, 20, 30], 2);
        assert_eq!((b.matched, b.found, b.planted), (2, 4, 3));
        assert_eq!((b.precision, b.recall), (0.5, 2.0 / 3.0));
        assert!((b.f1 - 4.0 / 7.0).abs() < 1e-15);
        // t = 0: only exact hits; nothing found, nothing planted.
        assert_eq!(boundaries(&[10, 21], &[10, 20], 0).matched, 1);
        let none = boundaries(&[], &[5], 3);
        assert_eq!((none.precision, none.recall, none.f1), (1.0, 0.0, 0.0));
        let empty = boundaries(&[], &[], 3);
        assert_eq!((empty.precision, empty.recall, empty.f1), (1.0, 1.0, 1.0));
    }

    /// Brute force: the largest matching over every assignment of planted boundaries
    /// to distinct found ones (or none), on random small cases.
    #[test]
    fn the_sweep_is_a_largest_matching() {
        fn best(found: &[usize], planted: &[usize], t: usize, used: &mut Vec<bool>) -> usize {
            let Some((&p, rest)) = planted.split_first() else {
                return 0;
            };
            let mut m = best(found, rest, t, used);
            for j in 0..found.len() {
                if !used[j] && found[j].abs_diff(p) <= t {
                    used[j] = true;
                    m = m.max(1 + best(found, rest, t, used));
                    used[j] = false;
                }
            }
            m
        }
        let mut rng = crate::rng::Rng::stream(3, &[1]);
        for _ in 0..2000 {
            let nf = rng.below(6) as usize;
            let np = rng.below(6) as usize;
            let f: Vec<usize> = (0..nf).map(|_| rng.below(20) as usize).collect();
            let p: Vec<usize> = (0..np).map(|_| rng.below(20) as usize).collect();
            let t = rng.below(4) as usize;
            let brute = best(&f, &p, t, &mut vec![false; f.len()]);
            assert_eq!(matched(&f, &p, t), brute, "{f:?} {p:?} t {t}");
        }
    }

    /// A corridor 0..5: planted 1 and 4, found 2: 1 is 1 move away, 4 is 2.
    #[test]
    fn recovery_counts_planted_cells_within_r_moves() {
        let m = Mdp::new(
            &Grid::from_ascii(".....G\n######").unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let planted = [StateId(1), StateId(4)];
        assert_eq!(recovered(&m, &[StateId(2)], &planted, 0), 0);
        assert_eq!(recovered(&m, &[StateId(2)], &planted, 1), 1);
        assert_eq!(recovered(&m, &[StateId(2)], &planted, 2), 2);
        assert_eq!(recovered(&m, &[StateId(1), StateId(4)], &planted, 0), 2);
        assert_eq!(recovered(&m, &[], &planted, 5), 0);
    }

    /// By hand, two demonstrations of 10 and 6 steps: the first's switches 0 (a start
    /// on the waypoint: not counted), 4 and 7, found 3, 8 and 10 (its last state: not
    /// counted): t = 1 matches 3–4 and 8–7; the second's switch 2, found nothing. Summed:
    /// 2 matched of 2 found and 3 planted: P = 1, R = 2/3, F1 = 0.8.
    #[test]
    fn the_report_sums_inner_boundaries_over_demonstrations() {
        let m = Mdp::new(
            &Grid::from_ascii(".....G\n######").unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let p = PlantedParams {
            boundary_tolerance: 1,
            recovery_radius: 0,
        };
        let found = vec![vec![3, 8, 10], vec![]];
        let switches = vec![vec![0, 4, 7], vec![2]];
        let planted = [StateId(1), StateId(4), StateId(1)];
        let r = report(&m, &[10, 6], &found, &switches, &[StateId(4)], &planted, &p);
        assert_eq!(
            (
                r.boundaries.matched,
                r.boundaries.found,
                r.boundaries.planted
            ),
            (2, 2, 3)
        );
        assert_eq!(
            (r.boundaries.precision, r.boundaries.recall),
            (1.0, 2.0 / 3.0)
        );
        assert!((r.boundaries.f1 - 0.8).abs() < 1e-15);
        // The waypoints 1 and 4 (1 listed twice), 4 found exactly.
        assert_eq!((r.recovered, r.planted), (1, 2));
    }
}
