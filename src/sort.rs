//! The crate's one sort: stable, O(n log n), compiled once for every element type.
//!
//! The standard library's sorts are faster but are compiled anew for every element
//! type and comparison; the crate's twenty-odd sorts cost the page's module about 80 KB
//! (30 KB gzip) that way. Here a bottom-up merge sort orders *indices* through a
//! `dyn` comparison, so its code exists once, and a generic few lines move the
//! elements into that order. Being stable, it orders exactly as `slice::sort_by`
//! does; where the standard library's unstable sort was used, equal elements were
//! indistinguishable, so the result is the same too. A test compares both with the
//! standard library's sorts.

use std::cmp::Ordering;

/// Sorts `v` stably by `cmp` (as `slice::sort_by`).
pub fn sort_by<T>(v: &mut [T], mut cmp: impl FnMut(&T, &T) -> Ordering) {
    let order = stable_order(v.len(), &mut |a, b| cmp(&v[a], &v[b]));
    permute(v, &order);
}

/// Sorts `v` stably by `key` (as `slice::sort_by_key`).
pub fn sort_by_key<T, K: Ord>(v: &mut [T], mut key: impl FnMut(&T) -> K) {
    sort_by(v, |a, b| key(a).cmp(&key(b)));
}

/// Sorts `v` (as `slice::sort`).
pub fn sort<T: Ord>(v: &mut [T]) {
    sort_by(v, T::cmp);
}

/// The `k`-th smallest of `v` by `f64::total_cmp` (what `v` sorted would hold at `k`),
/// found by quickselect in O(n) on average; `v` is left reordered. The hot median of
/// the goal planner's relaxation (`plan::goal::relax`), where sorting thousands of
/// shares through [`sort_by`]'s indirection cost more than the solve itself. Falls
/// back to sorting when the partitions stay lopsided, so it is never quadratic.
///
/// Panics if `k >= v.len()`.
pub fn nth_f64(v: &mut [f64], k: usize) -> f64 {
    assert!(k < v.len(), "nth_f64: k = {k} of {} values", v.len());
    let (mut lo, mut hi) = (0, v.len());
    let mut budget = 2 * (usize::BITS - v.len().leading_zeros()) + 4;
    while hi - lo > 1 {
        if budget == 0 {
            sort_by(&mut v[lo..hi], f64::total_cmp);
            return v[k];
        }
        budget -= 1;
        // Median of three as the pivot, then a three-way partition (ties stay together,
        // so equal values cannot make it quadratic): [lo, lt) < p, [lt, gt) = p, [gt, hi) > p.
        let (a, b, c) = (v[lo], v[lo + (hi - lo) / 2], v[hi - 1]);
        let p = if a.total_cmp(&b).is_lt() == b.total_cmp(&c).is_lt() {
            b
        } else if a.total_cmp(&b).is_lt() == a.total_cmp(&c).is_lt() {
            c
        } else {
            a
        };
        let (mut lt, mut i, mut gt) = (lo, lo, hi);
        while i < gt {
            match v[i].total_cmp(&p) {
                Ordering::Less => {
                    v.swap(lt, i);
                    lt += 1;
                    i += 1;
                }
                Ordering::Greater => {
                    gt -= 1;
                    v.swap(i, gt);
                }
                Ordering::Equal => i += 1,
            }
        }
        if k < lt {
            hi = lt;
        } else if k >= gt {
            lo = gt;
        } else {
            return p;
        }
    }
    v[k]
}

/// The indices 0..n in sorted order, equal ones in index order: a bottom-up merge
/// sort of runs of 1, 2, 4, … taken left first on ties.
fn stable_order(n: usize, cmp: &mut dyn FnMut(usize, usize) -> Ordering) -> Vec<usize> {
    let mut from: Vec<usize> = (0..n).collect();
    let mut to = vec![0; n];
    let mut width = 1;
    while width < n {
        for lo in (0..n).step_by(2 * width) {
            let mid = (lo + width).min(n);
            let hi = (lo + 2 * width).min(n);
            let (mut i, mut j) = (lo, mid);
            for slot in &mut to[lo..hi] {
                let take_left = j == hi || (i < mid && cmp(from[i], from[j]) != Ordering::Greater);
                if take_left {
                    *slot = from[i];
                    i += 1;
                } else {
                    *slot = from[j];
                    j += 1;
                }
            }
        }
        std::mem::swap(&mut from, &mut to);
        width *= 2;
    }
    from
}

/// Rearranges `v` so that its element i is the old element `order[i]`, cycle by
/// cycle with swaps.
fn permute<T>(v: &mut [T], order: &[usize]) {
    let mut done = vec![false; v.len()];
    for start in 0..v.len() {
        let mut at = start;
        while !done[at] {
            done[at] = true;
            let next = order[at];
            if next == start {
                break;
            }
            v.swap(at, next);
            at = next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn nth_f64_is_the_element_sorting_puts_there() {
        let mut rng = Rng::stream(6, &[]);
        for n in (1..80).chain([255, 1000, 7200]) {
            for distinct in [2, 7, 1_000_000] {
                let v: Vec<f64> = (0..n)
                    .map(|_| rng.below(distinct) as f64 * 0.5 - 3.0)
                    .chain(if n > 3 {
                        vec![-0.0, 0.0, f64::INFINITY]
                    } else {
                        vec![]
                    })
                    .collect();
                let mut sorted = v.clone();
                sorted.sort_by(f64::total_cmp);
                for k in [
                    0,
                    v.len() / 2,
                    v.len() - 1,
                    rng.below(v.len() as u32) as usize,
                ] {
                    let mut w = v.clone();
                    assert_eq!(
                        nth_f64(&mut w, k).to_bits(),
                        sorted[k].to_bits(),
                        "n {n} k {k}"
                    );
                }
            }
        }
        // Sorted and reversed inputs, the classic bad cases of a first-element pivot.
        let up: Vec<f64> = (0..5000).map(f64::from).collect();
        let down: Vec<f64> = up.iter().rev().copied().collect();
        assert_eq!(nth_f64(&mut up.clone(), 1234), 1234.0);
        assert_eq!(nth_f64(&mut down.clone(), 1234), 1234.0);
    }

    #[test]
    fn orders_as_the_standard_library_stable_sort_does() {
        let mut rng = Rng::stream(5, &[]);
        for n in (0..70).chain([255, 256, 257, 1000, 4097]) {
            // Few distinct keys, so many ties: stability shows in the tags.
            let keys = 1 + rng.below(2 + n as u32 / 3);
            let v: Vec<(u32, usize)> = (0..n).map(|i| (rng.below(keys), i)).collect();
            let mut mine = v.clone();
            sort_by_key(&mut mine, |x| x.0);
            let mut std = v.clone();
            std.sort_by_key(|x| x.0);
            assert_eq!(mine, std, "n = {n}");
            let mut mine = v.clone();
            sort_by(&mut mine, |a, b| b.0.cmp(&a.0));
            let mut std = v.clone();
            std.sort_by_key(|x| std::cmp::Reverse(x.0));
            assert_eq!(mine, std, "n = {n}, descending");
            let mut plain: Vec<u32> = v.iter().map(|x| x.0).collect();
            let mut std_plain = plain.clone();
            sort(&mut plain);
            std_plain.sort_unstable();
            assert_eq!(plain, std_plain);
        }
    }
}
