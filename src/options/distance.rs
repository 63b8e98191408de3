//! The paper's distance between states (§3.2) and shortest paths among a few of them.
//!
//! Δ(sᵢ, sⱼ) = min_a 1 / T(sᵢ, a, sⱼ), +∞ where no action reaches sⱼ in one step;
//! self-transitions are irrelevant to shortest paths and are left out. With the
//! paper's dynamics (p = 2/3) one grid move costs 1.5, so a DBSCAN radius is really a
//! hop radius (eps = 3 is two moves).
//!
//! The paper runs all-pairs Floyd–Warshall, O(S³). Only the distances among the
//! candidate subgoals L are needed, so [`distances_among`] runs Dijkstra from each
//! member of L over the sparse graph (≤ 4 out-edges per state), stopping as soon as
//! every member is settled: O(|L| · S log S) at worst. [`floyd_warshall`] is kept as
//! the reference the tests compare against.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::error::{try_vec, Result};
use crate::mdp::{Action, Mdp, StateId};

/// The Δ graph: per state, its out-edges (successor, Δ) to other states.
pub struct DeltaGraph {
    edges: Vec<Vec<(u32, f64)>>,
}

impl DeltaGraph {
    /// Builds the graph from the MDP's sparse transitions.
    pub fn new(mdp: &Mdp) -> DeltaGraph {
        let n = mdp.n_states();
        let mut edges = Vec::with_capacity(n);
        for s in 0..n {
            let s = StateId(s as u32);
            let mut out: Vec<(u32, f64)> = Vec::with_capacity(4);
            for a in Action::ALL {
                for (t, p) in mdp.transitions(s, a) {
                    if t == s || p <= 0.0 {
                        continue;
                    }
                    let w = 1.0 / p;
                    match out.iter_mut().find(|e| e.0 == t.0) {
                        Some(e) => e.1 = e.1.min(w),
                        None => out.push((t.0, w)),
                    }
                }
            }
            edges.push(out);
        }
        DeltaGraph { edges }
    }

    /// Δ(s, t) for s ≠ t (+∞ when t is not a one-step successor).
    pub fn delta(&self, s: StateId, t: StateId) -> f64 {
        self.edges[s.idx()]
            .iter()
            .find(|e| e.0 == t.0)
            .map_or(f64::INFINITY, |e| e.1)
    }

    pub fn n_states(&self) -> usize {
        self.edges.len()
    }
}

#[derive(PartialEq)]
struct Entry(f64, u32);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on distance, then state id: a total, deterministic order.
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The shortest-path distances `d[i][j]` from `members[i]` to `members[j]` over the Δ
/// graph (+∞ where unreachable, 0 on the diagonal). The matrix is allocated fallibly:
/// a failure is the crate's error, not an abort.
pub fn distances_among(graph: &DeltaGraph, members: &[StateId]) -> Result<Vec<Vec<f64>>> {
    let n = graph.n_states();
    let mut index = vec![usize::MAX; n];
    for (i, m) in members.iter().enumerate() {
        index[m.idx()] = i;
    }
    let mut dist = vec![f64::INFINITY; n];
    let mut touched: Vec<u32> = Vec::new();
    let mut heap = BinaryHeap::new();
    let mut out = try_vec(members.len(), "the distance matrix among L")?;
    for &src in members {
        let mut row = try_vec(members.len(), "the distance matrix among L")?;
        row.resize(members.len(), f64::INFINITY);
        let mut left = members.len();
        dist[src.idx()] = 0.0;
        touched.push(src.0);
        heap.push(Entry(0.0, src.0));
        while let Some(Entry(d, s)) = heap.pop() {
            if d > dist[s as usize] {
                continue; // stale entry
            }
            let i = index[s as usize];
            if i != usize::MAX && row[i].is_infinite() {
                row[i] = d;
                left -= 1;
                if left == 0 {
                    break;
                }
            }
            for &(t, w) in &graph.edges[s as usize] {
                let nd = d + w;
                if nd < dist[t as usize] {
                    if dist[t as usize].is_infinite() {
                        touched.push(t);
                    }
                    dist[t as usize] = nd;
                    heap.push(Entry(nd, t));
                }
            }
        }
        heap.clear();
        for &t in &touched {
            dist[t as usize] = f64::INFINITY;
        }
        touched.clear();
        out.push(row);
    }
    Ok(out)
}

/// All-pairs shortest paths by Floyd–Warshall (O(S³)): the paper's method, kept as the
/// reference for tests.
pub fn floyd_warshall(graph: &DeltaGraph) -> Vec<Vec<f64>> {
    let n = graph.n_states();
    let mut d = vec![vec![f64::INFINITY; n]; n];
    for (s, row) in d.iter_mut().enumerate() {
        row[s] = 0.0;
        for &(t, w) in &graph.edges[s] {
            row[t as usize] = row[t as usize].min(w);
        }
    }
    for k in 0..n {
        let row_k = d[k].clone();
        for row in d.iter_mut() {
            let dik = row[k];
            if dik.is_infinite() {
                continue;
            }
            for (dij, &dkj) in row.iter_mut().zip(&row_k) {
                let via = dik + dkj;
                if via < *dij {
                    *dij = via;
                }
            }
        }
    }
    d
}

// (proptest is a native-only dev-dependency.)
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::grid::{Grid, Preset};
    use crate::mdp::Dynamics;
    use proptest::prelude::*;

    #[test]
    fn one_move_costs_one_and_a_half_with_the_paper_dynamics() {
        let m = Mdp::new(&Grid::from_ascii("G..\n...").unwrap(), Dynamics::default()).unwrap();
        let g = DeltaGraph::new(&m);
        assert_eq!(g.delta(StateId(0), StateId(1)), 1.5);
        assert_eq!(g.delta(StateId(0), StateId(2)), f64::INFINITY);
        let d = distances_among(&g, &[StateId(0), StateId(2), StateId(5)]).unwrap();
        assert_eq!(d[0], vec![0.0, 3.0, 4.5]);
        assert_eq!(d[2], vec![4.5, 1.5, 0.0]);
    }

    #[test]
    fn walled_off_states_are_infinitely_far() {
        let walled = Grid::from_ascii(crate::grid::fixtures::WALLED_IN).unwrap();
        let m = Mdp::new(&walled, Dynamics::default()).unwrap();
        let d = distances_among(&DeltaGraph::new(&m), &[StateId(0), StateId(1)]).unwrap();
        assert_eq!(d, vec![vec![0.0, f64::INFINITY], vec![f64::INFINITY, 0.0]]);
    }

    #[test]
    fn dijkstra_equals_floyd_warshall_on_the_four_rooms() {
        let m = Mdp::new(
            &Preset::FourRoomsWall.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let g = DeltaGraph::new(&m);
        let all = floyd_warshall(&g);
        let members: Vec<StateId> = (0..m.n_states() as u32).step_by(7).map(StateId).collect();
        let d = distances_among(&g, &members).unwrap();
        for (i, a) in members.iter().enumerate() {
            for (j, b) in members.iter().enumerate() {
                assert_eq!(d[i][j], all[a.idx()][b.idx()]);
            }
        }
    }

    proptest! {
        #[test]
        fn dijkstra_equals_floyd_warshall_on_random_grids(
            cells in proptest::collection::vec(0u8..4, 20),
            p in 0.0f64..=1.0,
            pick in proptest::collection::vec(any::<bool>(), 20),
        ) {
            // A 5×4 grid, about a quarter walls; the first free cell is the destination.
            let mut rows = String::new();
            let mut dest = false;
            for r in 0..4 {
                for c in 0..5 {
                    let ch = if cells[r * 5 + c] == 0 { '#' } else if !dest { dest = true; 'G' } else { '.' };
                    rows.push(ch);
                }
                rows.push('\n');
            }
            prop_assume!(dest);
            let m = Mdp::new(&Grid::from_ascii(&rows).unwrap(), Dynamics { p_intended: p, ..Default::default() }).unwrap();
            let g = DeltaGraph::new(&m);
            let all = floyd_warshall(&g);
            let members: Vec<StateId> = (0..m.n_states() as u32)
                .filter(|&s| pick[s as usize]).map(StateId).collect();
            let d = distances_among(&g, &members).unwrap();
            for (i, a) in members.iter().enumerate() {
                for (j, b) in members.iter().enumerate() {
                    let (x, y) = (d[i][j], all[a.idx()][b.idx()]);
                    prop_assert!(x == y || (x - y).abs() <= 1e-12 * y, "{} vs {}", x, y);
                }
            }
        }
    }
}
