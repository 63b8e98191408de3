//! The smallest set of subgoals that rewrites every demonstration (the `exact` set
//! mode of §3.1).
//!
//! Formulation. The paper asks for the smallest set L of options such that every
//! demonstration can be rewritten as consecutive segments, each consistent with an
//! option of L. The number of segments is not part of the objective. With segments
//! that may end at any step (see [`segment`](super::segment)), a demonstration can be
//! rewritten with L if and only if *every step* is consistent with some option of L:
//! a rewriting covers every step by definition; conversely, cutting the demonstration
//! wherever the covering option changes gives a rewriting. So the problem is a
//! minimum set cover: the elements are the distinct demonstrated (state, action) pairs
//! that at least one candidate is consistent with (steps no candidate explains are
//! primitive in every rewriting and are left out), and each candidate subgoal covers
//! the pairs it is consistent with. Set cover is NP-hard, so:
//!
//! Branch and bound, exact within a deterministic node budget (not wall time, so the
//! answer is reproducible): candidates with identical coverage are merged (the lowest
//! state id stands for them), candidates whose coverage is contained in another's are
//! dropped (some minimum cover never needs them), the incumbent starts as the better of
//! the greedy segmentation's L and a greedy set cover, the search branches on the
//! uncovered element with the fewest covering candidates (each of which in order of
//! how many uncovered elements it covers, then state id), and prunes with the bound
//! |chosen| + ⌈uncovered / largest remaining coverage⌉. When the search finishes
//! within the budget the answer is proven minimal; otherwise the best cover found is
//! returned, marked unproven. Among several minimum covers the first found in this
//! fixed order is returned.

/// The result of [`min_cover`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cover {
    /// Indices of the chosen sets, ascending.
    pub chosen: Vec<usize>,
    /// Whether the search finished within its budget (the cover is minimum).
    pub proven_optimal: bool,
    /// Search nodes expanded.
    pub nodes: u64,
}

type Bits = Vec<u64>;

fn popcount(b: &[u64]) -> u32 {
    b.iter().map(|w| w.count_ones()).sum()
}

fn and_count(a: &[u64], b: &[u64]) -> u32 {
    a.iter().zip(b).map(|(x, y)| (x & y).count_ones()).sum()
}

fn subset(a: &[u64], b: &[u64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x & !y == 0)
}

struct Search<'a> {
    sets: &'a [Bits],
    /// Per element: the sets covering it.
    covering: Vec<Vec<usize>>,
    best: Vec<usize>,
    nodes: u64,
    budget: u64,
    aborted: bool,
}

impl Search<'_> {
    fn go(&mut self, uncovered: &mut Bits, chosen: &mut Vec<usize>) {
        let left = popcount(uncovered);
        if left == 0 {
            if chosen.len() < self.best.len() {
                self.best = chosen.clone();
            }
            return;
        }
        if self.nodes >= self.budget {
            self.aborted = true;
            return;
        }
        self.nodes += 1;
        if chosen.len() + 1 >= self.best.len() {
            return; // even one more set cannot beat the incumbent
        }
        let max_gain = self
            .sets
            .iter()
            .map(|s| and_count(s, uncovered))
            .max()
            .unwrap_or(0);
        if max_gain == 0 {
            return;
        }
        let bound = chosen.len() + left.div_ceil(max_gain) as usize;
        if bound >= self.best.len() {
            return;
        }
        // The uncovered element with the fewest covering sets.
        let mut pick = usize::MAX;
        let mut fewest = usize::MAX;
        for (w, &word) in uncovered.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                let e = w * 64 + word.trailing_zeros() as usize;
                word &= word - 1;
                if self.covering[e].len() < fewest {
                    fewest = self.covering[e].len();
                    pick = e;
                }
            }
        }
        let mut options: Vec<(u32, usize)> = self.covering[pick]
            .iter()
            .map(|&s| (and_count(&self.sets[s], uncovered), s))
            .collect();
        crate::sort::sort_by(&mut options, |a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
        for (_, s) in options {
            let saved = uncovered.clone();
            for (u, x) in uncovered.iter_mut().zip(&self.sets[s]) {
                *u &= !x;
            }
            chosen.push(s);
            self.go(uncovered, chosen);
            chosen.pop();
            *uncovered = saved;
            if self.aborted {
                return;
            }
        }
    }
}

/// A minimum cover of the union of `sets` (bit sets of `n_elements` elements) by as
/// few of them as possible, exact within `budget` search nodes. `incumbent` is a
/// known cover (indices), used as the starting upper bound if it is one. The sets are
/// borrowed (the consistency table's rows), not copied; only those kept after the
/// reduction are.
pub fn min_cover(sets: &[&[u64]], n_elements: usize, incumbent: &[usize], budget: u64) -> Cover {
    let words = n_elements.div_ceil(64);
    let mut universe = vec![0u64; words];
    for s in sets {
        for (u, x) in universe.iter_mut().zip(s.iter()) {
            *u |= x;
        }
    }
    // Reduction: merge identical sets (keep the lowest index), drop strict subsets.
    let mut order: Vec<usize> = (0..sets.len()).filter(|&i| popcount(sets[i]) > 0).collect();
    crate::sort::sort_by(&mut order, |&a, &b| {
        popcount(sets[b]).cmp(&popcount(sets[a])).then(a.cmp(&b))
    });
    let mut kept: Vec<usize> = Vec::new();
    for &i in &order {
        if !kept.iter().any(|&k| subset(sets[i], sets[k])) {
            kept.push(i);
        }
    }
    crate::sort::sort(&mut kept);
    let reduced: Vec<Bits> = kept.iter().map(|&i| sets[i].to_vec()).collect();
    let mut covering = vec![Vec::new(); n_elements];
    for (r, s) in reduced.iter().enumerate() {
        for (e, cov) in covering.iter_mut().enumerate() {
            if s[e / 64] >> (e % 64) & 1 == 1 {
                cov.push(r);
            }
        }
    }
    // Incumbents: the given cover (if it is one) and a greedy set cover.
    let covers = |idx: &[usize]| {
        let mut u = vec![0u64; words];
        for &i in idx {
            for (a, x) in u.iter_mut().zip(sets[i].iter()) {
                *a |= x;
            }
        }
        u == universe
    };
    let mut greedy = Vec::new();
    let mut left = universe.clone();
    while popcount(&left) > 0 {
        let (_, r) = reduced
            .iter()
            .enumerate()
            .map(|(r, s)| (and_count(s, &left), r))
            .max_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)))
            .expect("the universe is the union of the sets");
        for (u, x) in left.iter_mut().zip(&reduced[r]) {
            *u &= !x;
        }
        greedy.push(r);
    }
    // Search in reduced indices; the incumbent is mapped to them when it is smaller.
    let mut best = greedy;
    let mut mapped_incumbent = None;
    if !incumbent.is_empty() && covers(incumbent) && incumbent.len() < best.len() {
        mapped_incumbent = Some(incumbent.to_vec());
    }
    let cap = mapped_incumbent.as_ref().map_or(best.len(), |v| v.len());
    // A sentinel incumbent of length `cap`: the search only records strictly smaller.
    let mut search = Search {
        sets: &reduced,
        covering,
        best: vec![usize::MAX; cap],
        nodes: 0,
        budget,
        aborted: false,
    };
    let mut uncovered = universe.clone();
    search.go(&mut uncovered, &mut Vec::new());
    let mut chosen: Vec<usize> = if search.best.first() != Some(&usize::MAX) {
        search.best.iter().map(|&r| kept[r]).collect()
    } else if let Some(inc) = mapped_incumbent {
        inc
    } else {
        best.iter_mut().map(|r| kept[*r]).collect()
    };
    crate::sort::sort(&mut chosen);
    Cover {
        chosen,
        proven_optimal: !search.aborted,
        nodes: search.nodes,
    }
}

// (proptest is a native-only dev-dependency.)
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn refs(sets: &[Bits]) -> Vec<&[u64]> {
        sets.iter().map(|s| s.as_slice()).collect()
    }

    fn bits(elems: &[usize], n: usize) -> Bits {
        let mut b = vec![0u64; n.div_ceil(64)];
        for &e in elems {
            b[e / 64] |= 1 << (e % 64);
        }
        b
    }

    /// The size of a minimum cover by trying every subset, smallest first.
    fn brute_force(sets: &[Bits], n: usize) -> usize {
        let mut universe = vec![0u64; n.div_ceil(64)];
        for s in sets {
            for (u, x) in universe.iter_mut().zip(s) {
                *u |= x;
            }
        }
        let m = sets.len();
        (0u32..1 << m)
            .filter(|mask| {
                let mut u = vec![0u64; universe.len()];
                for (i, s) in sets.iter().enumerate() {
                    if mask >> i & 1 == 1 {
                        for (a, x) in u.iter_mut().zip(s) {
                            *a |= x;
                        }
                    }
                }
                u == universe
            })
            .map(|mask| mask.count_ones() as usize)
            .min()
            .unwrap()
    }

    #[test]
    fn greedy_set_cover_trap_is_solved_exactly() {
        // Elements 0..6. Greedy takes the big middle set {1,2,3,4} first and then
        // needs two more; the optimum is {0,1,2} ∪ {3,4,5}.
        let n = 6;
        let sets = vec![
            bits(&[0, 1, 2], n),
            bits(&[3, 4, 5], n),
            bits(&[1, 2, 3, 4], n),
            bits(&[0], n),
            bits(&[5], n),
        ];
        let c = min_cover(&refs(&sets), n, &[2, 3, 4], 1000);
        assert_eq!(c.chosen, vec![0, 1]);
        assert!(c.proven_optimal);
    }

    #[test]
    fn a_zero_budget_returns_the_incumbent_unproven() {
        let n = 6;
        let sets = vec![
            bits(&[0, 1, 2], n),
            bits(&[3, 4, 5], n),
            bits(&[1, 2, 3, 4], n),
            bits(&[0], n),
            bits(&[5], n),
        ];
        let c = min_cover(&refs(&sets), n, &[2, 3, 4], 0);
        assert!(!c.proven_optimal);
        assert!(c.chosen.len() <= 3);
    }

    proptest! {
        #[test]
        fn branch_and_bound_matches_brute_force(
            raw in proptest::collection::vec(proptest::collection::vec(0usize..70, 0..12), 1..11),
        ) {
            let n = 70;
            let sets: Vec<Bits> = raw.iter().map(|e| bits(e, n)).collect();
            prop_assume!(sets.iter().any(|s| popcount(s) > 0));
            let all: Vec<usize> = (0..sets.len()).collect();
            let c = min_cover(&refs(&sets), n, &all, 1_000_000);
            prop_assert!(c.proven_optimal);
            prop_assert_eq!(c.chosen.len(), brute_force(&sets, n));
            // It is a cover.
            let mut u = vec![0u64; 2];
            for &i in &c.chosen { for (a, x) in u.iter_mut().zip(&sets[i]) { *a |= x; } }
            let mut want = vec![0u64; 2];
            for s in &sets { for (a, x) in want.iter_mut().zip(s) { *a |= x; } }
            prop_assert_eq!(u, want);
        }
    }
}
