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
