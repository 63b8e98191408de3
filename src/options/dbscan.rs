//! DBSCAN (Ester, Kriegel, Sander & Xu 1996) over a precomputed distance matrix, with
//! scikit-learn's semantics for core points, made independent of the input order.
//!
//! - Neighbours: j is a neighbour of i when `min(d(i,j), d(j,i)) ≤ eps`; a point is
//!   always its own neighbour (the diagonal is ignored). For a symmetric matrix — the
//!   Δ distances of a grid are symmetric — this is exactly scikit-learn's
//!   `radius_neighbors` with `metric="precomputed"`; symmetrising by the minimum makes
//!   the relation, and so the clustering, well defined for any input.
//! - Core point: at least `min_points` neighbours, itself included (scikit-learn's
//!   `min_samples`).
//! - Clusters: the connected components of the core points under the neighbour
//!   relation. This is what DBSCAN's expansion computes, and a component does not
//!   depend on the order points are visited in.
//! - Border point (not core, at least one core neighbour): scikit-learn gives it to
//!   whichever cluster reaches it first, which depends on the input order. Here it
//!   joins the cluster of its *nearest* core neighbour; ties go to the cluster whose
//!   smallest core key is smallest.
//! - Noise (not core, no core neighbour): label −1.
//! - Numbering: clusters sorted by size (cores and borders) descending, then by the
//!   smallest key of their members ascending; cluster 0 is the largest.
//!
//! Every tie is broken by the points' *keys* (the state ids in the learning pipeline,
//! the row indices in the `dbscan` stage), never by positions, so permuting the points
//! together with their keys permutes the result and changes nothing else.
//!
//! Cost: O(n²) to read the matrix, plus near-linear union–find.

use crate::error::{Error, Result};

/// The result of [`dbscan`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Clustering {
    /// Per point: its cluster number, or −1 for noise.
    pub labels: Vec<i32>,
    /// Per cluster (in numbering order): its members' point indices, ascending by key.
    pub clusters: Vec<Vec<usize>>,
    /// Per point: whether it is a core point.
    pub core: Vec<bool>,
}

/// Checks a DBSCAN parameter pair.
pub fn check_params(eps: f64, min_points: usize) -> Result<()> {
    if !(eps.is_finite() && eps > 0.0) {
        return Err(Error::param_f64("eps", eps, "must be a finite number > 0"));
    }
    if min_points == 0 {
        return Err(Error::param("min_points", 0, "must be at least 1"));
    }
    Ok(())
}

/// Checks that `d` is a square matrix with entries that are ≥ 0 or +∞ (no NaN).
pub fn check_matrix(d: &[Vec<f64>]) -> Result<()> {
    let n = d.len();
    for (i, row) in d.iter().enumerate() {
        if row.len() != n {
            return Err(Error::InvalidRequest(format!(
                "distance matrix row {i} has {} entries but there are {n} rows: the matrix must be square",
                row.len()
            )));
        }
        for (j, &x) in row.iter().enumerate() {
            if x.is_nan() || x < 0.0 {
                return Err(Error::InvalidRequest(format!(
                    "distance matrix entry [{i}][{j}] = {}: distances must be ≥ 0 (or null for ∞)",
                    crate::numtext::Num(x)
                )));
            }
        }
    }
    Ok(())
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// Clusters `n = keys.len()` points with distances `d` (checked: square, no NaN, no
/// negative entries; +∞ allowed). `keys` must be distinct; they break every tie.
pub fn dbscan(d: &[Vec<f64>], keys: &[u32], eps: f64, min_points: usize) -> Result<Clustering> {
    check_params(eps, min_points)?;
    check_matrix(d)?;
    let n = d.len();
    if keys.len() != n {
        return Err(Error::InvalidRequest(format!(
            "dbscan: {} keys for {n} points",
            keys.len()
        )));
    }
    let dist = |i: usize, j: usize| if i == j { 0.0 } else { d[i][j].min(d[j][i]) };
    let core: Vec<bool> = (0..n)
        .map(|i| (0..n).filter(|&j| dist(i, j) <= eps).count() >= min_points)
        .collect();
    // Core components by union–find; the root is irrelevant, only the partition is used.
    let mut parent: Vec<usize> = (0..n).collect();
    for i in 0..n {
        if !core[i] {
            continue;
        }
        for (j, &core_j) in core.iter().enumerate().skip(i + 1) {
            if core_j && dist(i, j) <= eps {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    // Smallest core key of each component, the component's identity for tie-breaks.
    let mut comp_key = vec![u32::MAX; n];
    let mut root = vec![usize::MAX; n];
    for i in 0..n {
        if core[i] {
            let r = find(&mut parent, i);
            root[i] = r;
            comp_key[r] = comp_key[r].min(keys[i]);
        }
    }
    // Border points join the nearest core's component (ties: smallest component key).
    let mut owner = root.clone();
    for i in 0..n {
        if core[i] {
            continue;
        }
        let mut best: Option<(f64, u32, usize)> = None;
        for j in 0..n {
            if core[j] && dist(i, j) <= eps {
                let cand = (dist(i, j), comp_key[root[j]], root[j]);
                let better = match best {
                    None => true,
                    Some(b) => cand.0 < b.0 || (cand.0 == b.0 && cand.1 < b.1),
                };
                if better {
                    best = Some(cand);
                }
            }
        }
        if let Some((_, _, r)) = best {
            owner[i] = r;
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of_root = vec![usize::MAX; n];
    let mut order: Vec<usize> = (0..n).collect();
    crate::sort::sort_by_key(&mut order, |&i| keys[i]);
    for &i in &order {
        let r = owner[i];
        if r == usize::MAX {
            continue;
        }
        if group_of_root[r] == usize::MAX {
            group_of_root[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[group_of_root[r]].push(i);
    }
    // Members are ascending by key, so the first member holds the smallest key.
    crate::sort::sort_by(&mut groups, |a, b| {
        b.len().cmp(&a.len()).then(keys[a[0]].cmp(&keys[b[0]]))
    });
    let mut labels = vec![-1i32; n];
    for (c, members) in groups.iter().enumerate() {
        for &i in members {
            labels[i] = c as i32;
        }
    }
    Ok(Clustering {
        labels,
        clusters: groups,
        core,
    })
}

// (proptest is a native-only dev-dependency.)
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Points on a line at the given positions; d = |x_i − x_j|.
    fn line(xs: &[f64]) -> Vec<Vec<f64>> {
        xs.iter()
            .map(|a| xs.iter().map(|b| (a - b).abs()).collect())
            .collect()
    }

    fn keys(n: usize) -> Vec<u32> {
        (0..n as u32).collect()
    }

    #[test]
    fn hand_worked_line_has_core_border_and_noise_points() {
        // x: 0 1 2 | 3.5 | 10 11 | 20, eps 1, min_points 3.
        // Neighbour counts (self included): 2, 3, 2, 1, 2, 2, 1. Only x=1 is core, so
        // one cluster {0, 1, 2} with 0 and 2 as borders; 3.5, 10, 11, 20 are noise.
        let d = line(&[0.0, 1.0, 2.0, 3.5, 10.0, 11.0, 20.0]);
        let c = dbscan(&d, &keys(7), 1.0, 3).unwrap();
        assert_eq!(c.core, vec![false, true, false, false, false, false, false]);
        assert_eq!(c.labels, vec![0, 0, 0, -1, -1, -1, -1]);
        assert_eq!(c.clusters, vec![vec![0, 1, 2]]);
        // With min_points 2 every point with a neighbour is core: {0,1,2}, {10,11}.
        let c = dbscan(&d, &keys(7), 1.0, 2).unwrap();
        assert_eq!(c.labels, vec![0, 0, 0, -1, 1, 1, -1]);
        assert_eq!(c.clusters, vec![vec![0, 1, 2], vec![4, 5]]);
        // min_points 1: every point is core; singletons are clusters, sorted by size
        // then smallest member.
        let c = dbscan(&d, &keys(7), 1.0, 1).unwrap();
        assert_eq!(c.labels, vec![0, 0, 0, 2, 1, 1, 3]);
    }

    #[test]
    fn border_point_between_two_clusters_joins_the_nearest_core() {
        // A = {0, 0.4, 0.8} and B = {3, 3.4, 3.8} are clusters of cores (eps 1,
        // min_points 3); x = 1.75 sees 0.8 at 0.95 and nothing else: a border of A.
        let d = line(&[3.0, 3.4, 3.8, 1.75, 0.0, 0.4, 0.8]);
        let c = dbscan(&d, &keys(7), 1.0, 3).unwrap();
        assert!(!c.core[3] && c.core[6]);
        assert_eq!(c.labels[3], c.labels[6]);
        assert_eq!(c.clusters.len(), 2);
        // x = 2 is at exactly 1 from both clusters' end cores (all values exact in
        // binary): the tie goes to the cluster holding the smaller key.
        let xs = [3.0, 3.25, 3.5, 3.75, 4.0, 2.0, 0.0, 0.25, 0.5, 0.75, 1.0];
        let d = line(&xs);
        let mut k: Vec<u32> = vec![10, 11, 12, 13, 14, 20, 0, 1, 2, 3, 4];
        let c = dbscan(&d, &k, 1.0, 4).unwrap();
        assert!(!c.core[5] && c.core[0] && c.core[10]);
        assert_eq!(c.labels[5], c.labels[6], "A holds key 0");
        assert_eq!(c.labels, vec![1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0]);
        k.swap(0, 6);
        let c = dbscan(&d, &k, 1.0, 4).unwrap();
        assert_eq!(c.labels[5], c.labels[0], "B holds key 0");
    }

    #[test]
    fn infinite_distances_separate_points() {
        let inf = f64::INFINITY;
        let d = vec![
            vec![0.0, 1.0, inf],
            vec![1.0, 0.0, inf],
            vec![inf, inf, 0.0],
        ];
        let c = dbscan(&d, &keys(3), 1.5, 2).unwrap();
        assert_eq!(c.labels, vec![0, 0, -1]);
    }

    #[test]
    fn bad_matrices_and_parameters_are_refused() {
        let ok = line(&[0.0, 1.0]);
        assert!(dbscan(&ok, &keys(2), 0.0, 2).is_err());
        assert!(dbscan(&ok, &keys(2), -1.0, 2).is_err());
        assert!(dbscan(&ok, &keys(2), f64::NAN, 2).is_err());
        assert!(dbscan(&ok, &keys(2), 1.0, 0).is_err());
        let ragged = vec![vec![0.0, 1.0], vec![1.0]];
        assert!(dbscan(&ragged, &keys(2), 1.0, 2)
            .unwrap_err()
            .to_string()
            .contains("square"));
        let neg = vec![vec![0.0, -1.0], vec![1.0, 0.0]];
        assert!(dbscan(&neg, &keys(2), 1.0, 2).is_err());
        let nan = vec![vec![0.0, f64::NAN], vec![1.0, 0.0]];
        assert!(dbscan(&nan, &keys(2), 1.0, 2).is_err());
        assert!(dbscan(&[], &[], 1.0, 2).unwrap().clusters.is_empty());
    }

    proptest! {
        #[test]
        fn clustering_is_unchanged_under_permutation(
            pts in proptest::collection::vec((0u8..12, 0u8..12), 1..24),
            perm_seed in any::<u64>(),
            eps in 1u8..4,
            min_points in 1usize..5,
        ) {
            // Integer lattice points with Manhattan distances: many exact ties.
            let n = pts.len();
            let d: Vec<Vec<f64>> = pts.iter().map(|a| pts.iter().map(|b|
                ((a.0 as i32 - b.0 as i32).abs() + (a.1 as i32 - b.1 as i32).abs()) as f64
            ).collect()).collect();
            let k: Vec<u32> = (0..n as u32).map(|i| i * 7 + 3).collect();
            let base = dbscan(&d, &k, eps as f64, min_points).unwrap();
            let mut perm: Vec<usize> = (0..n).collect();
            crate::rng::Rng::new(perm_seed).shuffle(&mut perm);
            // Point p of the permuted input is point perm[p] of the original.
            let d2: Vec<Vec<f64>> = perm.iter().map(|&i| perm.iter().map(|&j| d[i][j]).collect()).collect();
            let k2: Vec<u32> = perm.iter().map(|&i| k[i]).collect();
            let c2 = dbscan(&d2, &k2, eps as f64, min_points).unwrap();
            for (p, &orig) in perm.iter().enumerate() {
                prop_assert_eq!(c2.labels[p], base.labels[orig]);
                prop_assert_eq!(c2.core[p], base.core[orig]);
            }
            let mapped: Vec<Vec<usize>> = c2.clusters.iter()
                .map(|m| m.iter().map(|&p| perm[p]).collect()).collect();
            prop_assert_eq!(mapped, base.clusters);
        }
    }
}
