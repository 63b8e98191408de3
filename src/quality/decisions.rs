//! The expected decisions between states, exactly: the decision walk as a Markov chain
//! P over the states where decisions end, from each choice's outcome distribution.
//!
//! - A primitive's outcome from s is T(s, a, ·). An option's, from every state of its
//!   initiation set at once, solves (I − Q) H = B over the states where it runs
//!   (Q: moves to states where it continues, B: moves to states where it stops).
//! - P(s, ·) is the mean of the outcomes of the choices at s (one random primitive step
//!   where none can start).
//! - When P is irreducible on the measured states (always with the primitives) every
//!   pair's expected hitting time comes from one fundamental matrix,
//!   Z = (I − P + 1πᵀ)⁻¹: m(s, g) = (Z_gg − Z_sg) / π_g (Kemeny & Snell 1960, §4.4).
//!   Otherwise each target g gets its own solve of (I − P) D = 1 with D(g) = 0, on the
//!   states from which g is reached with probability 1; from the others the pair is
//!   unreachable.
//! - Every answer is checked against the equations it solves: m(s, g) = 1 + Σ_{t ≠ g}
//!   P(s, t) m(t, g), to a relative residual of [`RESIDUAL_MAX`]. The fundamental
//!   matrix divides by π_g, which options can make tiny (a walk that keeps being pulled
//!   back rarely reaches the end of a long corridor: in a maze π spans dozens of orders
//!   of magnitude), and then it is wrong; the targets are then solved one by one. When
//!   that fails the check too, the world gets no exact answer (the caller simulates).

use crate::error::{Error, Result};
use crate::mdp::{Action, Mdp, StateId};
use crate::options::OptionDef;

use super::walk::{choices, Choice};

/// Targets solved one by one (the reducible case) only up to this many states.
const PER_TARGET_MAX_STATES: usize = 128;

/// The largest relative residual of the hitting-time equations an exact answer may
/// leave.
pub const RESIDUAL_MAX: f64 = 1e-6;

/// The mean over ordered pairs (s, g), s ≠ g, of the expected decisions from s until a
/// decision ends in g, among the pairs where that is finite, and how many pairs it is
/// not; `None` when the chain is reducible (a set without primitives) and the world
/// has more than `PER_TARGET_MAX_STATES` (128) states. `states`: the measured states.
pub fn expected_decisions_exact(
    mdp: &Mdp,
    primitives: bool,
    options: &[OptionDef],
    states: &[StateId],
) -> Result<Option<(f64, u64)>> {
    expected_decisions_exact_counted(mdp, primitives, options, states, &mut |_| Ok(()))
}

/// The multiply-adds of [`solve`] on `n` unknowns and `k` right-hand sides.
fn solve_flops(n: usize, k: usize) -> u64 {
    let (n, k) = (n as u64, k as u64);
    n * n * n / 3 + n * n * k + n * n
}

/// [`expected_decisions_exact`], charging each part's multiply-adds (in work units,
/// [`super::UNITS_PER_FLOP`] each) to `charge` before it: the options' outcome solves
/// and the chain, the fundamental matrix and its check, and the per-target solves
/// where they are needed.
pub fn expected_decisions_exact_counted(
    mdp: &Mdp,
    primitives: bool,
    options: &[OptionDef],
    states: &[StateId],
    charge: &mut dyn FnMut(u64) -> Result<()>,
) -> Result<Option<(f64, u64)>> {
    let n = states.len();
    let all = mdp.n_states();
    let chain_flops: u64 = options
        .iter()
        .map(|o| {
            let m = (0..all).filter(|&s| o.can_start(StateId(s as u32))).count();
            solve_flops(m, all) + (all * all) as u64
        })
        .sum::<u64>()
        + (n * all * (options.len() + 4)) as u64;
    charge(super::flop_units(chain_flops))?;
    let p = chain(mdp, primitives, options, states);
    let nn = n as u64;
    // The fundamental matrix's two solves, its check (n³) and the reachability scans.
    let fundamental = solve_flops(n, 1) + solve_flops(n, n) + nn * nn * nn + 4 * nn * nn;
    let per_target = nn * (solve_flops(n, 1) + 3 * nn * nn) + nn * nn * nn;
    // An answer that meets the hitting-time equations, or None.
    let checked = |d: Vec<f64>| (residual(&p, &d, n) <= RESIDUAL_MAX).then_some(d);
    let d = if irreducible(&p, n) {
        charge(super::flop_units(fundamental))?;
        // π too uneven for the fundamental matrix: one solve per target instead (at
        // most EXACT_MAX_STATES here, so within reach).
        match hitting_times_fundamental(&p, n).ok().and_then(checked) {
            Some(d) => Some(d),
            None => {
                charge(super::flop_units(per_target))?;
                checked(hitting_times_per_target(&p, n))
            }
        }
    } else if n <= PER_TARGET_MAX_STATES {
        charge(super::flop_units(per_target + 2 * nn * nn))?;
        checked(hitting_times_per_target(&p, n))
    } else {
        None
    };
    let Some(d) = d else {
        return Ok(None);
    };
    let (mut sum, mut count, mut unreachable) = (0.0, 0u64, 0u64);
    for s in 0..n {
        for g in 0..n {
            if s == g {
                continue;
            }
            match d[s * n + g] {
                x if x.is_finite() => {
                    sum += x;
                    count += 1;
                }
                _ => unreachable += 1,
            }
        }
    }
    Ok(Some((
        if count > 0 {
            sum / count as f64
        } else {
            f64::NAN
        },
        unreachable,
    )))
}

/// Each option's outcome distribution: per start state of its initiation set (state
/// index), the probability of ending in each state. Row-major `[start][end]` over all
/// of the MDP's states; rows outside the initiation set are zero.
pub fn outcome_distributions(mdp: &Mdp, option: &OptionDef) -> Vec<f64> {
    if option.is_macro() {
        return macro_outcomes(mdp, option);
    }
    let n = mdp.n_states();
    let running: Vec<usize> = (0..n)
        .filter(|&s| option.can_start(StateId(s as u32)))
        .collect();
    let m = running.len();
    let mut pos = vec![usize::MAX; n];
    for (i, &s) in running.iter().enumerate() {
        pos[s] = i;
    }
    // (I − Q) H = B, H: m × n.
    let mut a = vec![0.0; m * m];
    let mut b = vec![0.0; m * n];
    for (i, &s) in running.iter().enumerate() {
        a[i * m + i] = 1.0;
        let act = option
            .action(StateId(s as u32))
            .expect("runs where it can start");
        for (t, pr) in mdp.transitions(StateId(s as u32), act) {
            if option.terminates(t) {
                b[i * n + t.idx()] += pr;
            } else {
                a[i * m + pos[t.idx()]] -= pr;
            }
        }
    }
    solve(&mut a, &mut b, m, n);
    let mut out = vec![0.0; n * n];
    for (i, &s) in running.iter().enumerate() {
        out[s * n..(s + 1) * n].copy_from_slice(&b[i * n..(i + 1) * n]);
    }
    out
}

/// [`outcome_distributions`] of an open-loop macro: from each start, the distribution
/// pushed through its actions in turn, the mass that reaches the destination staying
/// there (the macro stops). O(S · L · S) for L actions.
fn macro_outcomes(mdp: &Mdp, option: &OptionDef) -> Vec<f64> {
    let n = mdp.n_states();
    let dest = mdp.destination().idx();
    let mut out = vec![0.0; n * n];
    for s in (0..n).filter(|&s| option.can_start(StateId(s as u32))) {
        let mut at = vec![0.0; n];
        at[s] = 1.0;
        for &a in &option.sequence {
            let mut next = vec![0.0; n];
            next[dest] = at[dest];
            for (u, &pr) in at.iter().enumerate() {
                if pr != 0.0 && u != dest {
                    for (t, q) in mdp.transitions(StateId(u as u32), a) {
                        next[t.idx()] += pr * q;
                    }
                }
            }
            at = next;
        }
        out[s * n..(s + 1) * n].copy_from_slice(&at);
    }
    out
}

/// P over the measured states (indices into `states`), row-major.
fn chain(mdp: &Mdp, primitives: bool, options: &[OptionDef], states: &[StateId]) -> Vec<f64> {
    let n = states.len();
    let all = mdp.n_states();
    let mut idx = vec![usize::MAX; all];
    for (i, s) in states.iter().enumerate() {
        idx[s.idx()] = i;
    }
    let outcomes: Vec<Vec<f64>> = options
        .iter()
        .map(|o| outcome_distributions(mdp, o))
        .collect();
    let here = choices(mdp, primitives, options);
    let mut p = vec![0.0; n * n];
    for (i, &s) in states.iter().enumerate() {
        let row = &mut p[i * n..(i + 1) * n];
        let c = &here[s.idx()];
        let primitive = |row: &mut [f64], a: Action, w: f64| {
            for (t, pr) in mdp.transitions(s, a) {
                row[idx[t.idx()]] += w * pr;
            }
        };
        if c.is_empty() {
            for a in Action::ALL {
                primitive(row, a, 0.25);
            }
            continue;
        }
        let w = 1.0 / c.len() as f64;
        for &choice in c {
            match choice {
                Choice::Primitive(a) => primitive(row, a, w),
                Choice::Option(o) => {
                    let h = &outcomes[o][s.idx() * all..(s.idx() + 1) * all];
                    for (t, &pr) in h.iter().enumerate() {
                        if pr != 0.0 {
                            row[idx[t]] += w * pr;
                        }
                    }
                }
            }
        }
    }
    p
}

/// Whether every state reaches every other through P's positive entries.
fn irreducible(p: &[f64], n: usize) -> bool {
    let reach = |forward: bool| {
        let mut seen = vec![false; n];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(i) = stack.pop() {
            for j in 0..n {
                let e = if forward { p[i * n + j] } else { p[j * n + i] };
                if e > 0.0 && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        seen.iter().all(|&x| x)
    };
    reach(true) && reach(false)
}

/// m(s, g) for every pair from the fundamental matrix (irreducible P).
fn hitting_times_fundamental(p: &[f64], n: usize) -> Result<Vec<f64>> {
    // π: πᵀ(I − P) = 0, Σ π = 1 (the last equation replaced by the sum).
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            // Row i of (I − P)ᵀ.
            a[i * n + j] = f64::from(u8::from(i == j)) - p[j * n + i];
        }
    }
    for j in 0..n {
        a[(n - 1) * n + j] = 1.0;
    }
    let mut pi = vec![0.0; n];
    pi[n - 1] = 1.0;
    solve(&mut a, &mut pi, n, 1);
    if pi.iter().any(|&x| x.is_nan() || x <= 0.0) {
        return Err(Error::InvalidRequest(
            "the decision walk's stationary distribution could not be computed".into(),
        ));
    }
    // Z = (I − P + 1πᵀ)⁻¹.
    let mut m = vec![0.0; n * n];
    let mut z = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            m[i * n + j] = f64::from(u8::from(i == j)) - p[i * n + j] + pi[j];
        }
        z[i * n + i] = 1.0;
    }
    solve(&mut m, &mut z, n, n);
    let mut d = vec![0.0; n * n];
    for s in 0..n {
        for g in 0..n {
            if s != g {
                d[s * n + g] = (z[g * n + g] - z[s * n + g]) / pi[g];
            }
        }
    }
    Ok(d)
}

/// The largest relative residual of `d` (row-major, `d[s·n + g]`) in the equations of
/// hitting times, m(s, g) = 1 + Σ_{t ≠ g} P(s, t) m(t, g) for s ≠ g, over the finite
/// entries; infinite if a finite entry leads with positive probability to an infinite
/// one, or an entry is NaN.
pub(super) fn residual(p: &[f64], d: &[f64], n: usize) -> f64 {
    let mut worst: f64 = 0.0;
    for g in 0..n {
        for s in 0..n {
            let m = d[s * n + g];
            if s == g || m == f64::INFINITY {
                continue;
            }
            if m.is_nan() {
                return f64::INFINITY;
            }
            let mut rhs = 1.0;
            for t in 0..n {
                let q = p[s * n + t];
                if t != g && q > 0.0 {
                    rhs += q * d[t * n + g];
                }
            }
            if !rhs.is_finite() {
                return f64::INFINITY;
            }
            worst = worst.max((m - rhs).abs() / m.abs().max(1.0));
        }
    }
    worst
}

/// m(s, g) target by target: (I − P) D = 1 on the states that reach g almost surely.
fn hitting_times_per_target(p: &[f64], n: usize) -> Vec<f64> {
    let mut d = vec![f64::INFINITY; n * n];
    for g in 0..n {
        // States that can reach g (backwards from g).
        let mut can = vec![false; n];
        let mut stack = vec![g];
        can[g] = true;
        while let Some(j) = stack.pop() {
            for i in 0..n {
                if p[i * n + j] > 0.0 && !can[i] {
                    can[i] = true;
                    stack.push(i);
                }
            }
        }
        // Those that can reach a state that cannot, without passing g, may never get
        // there: their expected time is infinite.
        let mut lost: Vec<bool> = can.iter().map(|&c| !c).collect();
        let mut stack: Vec<usize> = (0..n).filter(|&i| lost[i]).collect();
        while let Some(j) = stack.pop() {
            for i in 0..n {
                if i != g && p[i * n + j] > 0.0 && !lost[i] {
                    lost[i] = true;
                    stack.push(i);
                }
            }
        }
        let live: Vec<usize> = (0..n).filter(|&i| i != g && !lost[i]).collect();
        let k = live.len();
        let mut a = vec![0.0; k * k];
        let mut b = vec![1.0; k];
        for (r, &i) in live.iter().enumerate() {
            for (c, &j) in live.iter().enumerate() {
                a[r * k + c] = f64::from(u8::from(r == c)) - p[i * n + j];
            }
        }
        solve(&mut a, &mut b, k, 1);
        d[g * n + g] = 0.0;
        for (r, &i) in live.iter().enumerate() {
            d[i * n + g] = b[r];
        }
    }
    d
}

/// Solves A X = B in place (A: n × n, row-major; B: n × k, row-major; X into B) by
/// Gaussian elimination with partial pivoting. The systems here are diagonally
/// dominant or the fundamental matrix, both nonsingular.
fn solve(a: &mut [f64], b: &mut [f64], n: usize, k: usize) {
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&x, &y| a[x * n + col].abs().total_cmp(&a[y * n + col].abs()))
            .unwrap_or(col);
        if pivot != col {
            for j in 0..n {
                a.swap(col * n + j, pivot * n + j);
            }
            for j in 0..k {
                b.swap(col * k + j, pivot * k + j);
            }
        }
        let diag = a[col * n + col];
        for row in col + 1..n {
            let f = a[row * n + col] / diag;
            if f == 0.0 {
                continue;
            }
            for j in col..n {
                a[row * n + j] -= f * a[col * n + j];
            }
            for j in 0..k {
                b[row * k + j] -= f * b[col * k + j];
            }
        }
    }
    for col in (0..n).rev() {
        let diag = a[col * n + col];
        for j in 0..k {
            let mut x = b[col * k + j];
            for c in col + 1..n {
                x -= a[col * n + c] * b[c * k + j];
            }
            b[col * k + j] = x / diag;
        }
    }
}

/// The chain and both hitting-time computations, for the tests that compare them.
#[cfg(test)]
pub(super) mod tests_support {
    use super::*;

    pub fn chain(
        mdp: &Mdp,
        primitives: bool,
        options: &[OptionDef],
        states: &[StateId],
    ) -> Vec<f64> {
        super::chain(mdp, primitives, options, states)
    }

    pub fn fundamental(p: &[f64], n: usize) -> Vec<f64> {
        hitting_times_fundamental(p, n).unwrap()
    }

    pub fn per_target(p: &[f64], n: usize) -> Vec<f64> {
        hitting_times_per_target(p, n)
    }

    /// The fundamental matrix's residual, infinite when it fails outright.
    pub fn fundamental_res(p: &[f64], n: usize) -> f64 {
        hitting_times_fundamental(p, n).map_or(f64::INFINITY, |d| residual(p, &d, n))
    }
}
