//! Exact evaluation of a fixed policy by a dense linear solve, (I − γ P_π) V = r_π,
//! built from the sparse transition lists. It shares no code with value iteration, so
//! tests use it as independent truth. O(S³): meant for small grids.

use crate::error::{Error, Result};
use crate::mdp::{Action, Mdp, StateId};

/// Largest MDP [`policy_value_exact`] accepts.
pub const MAX_EXACT_STATES: usize = 1500;

/// The value of following `policy` forever (until the terminal state), exactly up to
/// rounding: Gaussian elimination with partial pivoting.
pub fn policy_value_exact(mdp: &Mdp, policy: &[Action]) -> Result<Vec<f64>> {
    let n = mdp.n_states();
    if n > MAX_EXACT_STATES {
        return Err(Error::param(
            "n_states",
            n,
            format!("exact evaluation handles at most {MAX_EXACT_STATES} states"),
        ));
    }
    if policy.len() != n {
        return Err(Error::InvalidRequest(format!(
            "policy has {} entries for {n} states",
            policy.len()
        )));
    }
    let g = mdp.gamma();
    let mut a = vec![0.0f64; n * n];
    let mut b = vec![0.0f64; n];
    for s in 0..n {
        a[s * n + s] += 1.0;
        let sid = StateId(s as u32);
        if mdp.is_terminal(sid) {
            continue;
        }
        for (t, p) in mdp.transitions(sid, policy[s]) {
            b[s] += p * mdp.enter_rewards()[t.idx()];
            if !mdp.is_terminal(t) {
                a[s * n + t.idx()] -= g * p;
            }
        }
    }
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .unwrap_or(col);
        if pivot != col {
            for k in 0..n {
                a.swap(col * n + k, pivot * n + k);
            }
            b.swap(col, pivot);
        }
        let d = a[col * n + col];
        for row in col + 1..n {
            let f = a[row * n + col] / d;
            if f != 0.0 {
                for k in col..n {
                    a[row * n + k] -= f * a[col * n + k];
                }
                b[row] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let mut acc = b[row];
        for k in row + 1..n {
            acc -= a[row * n + k] * x[k];
        }
        x[row] = acc / a[row * n + row];
    }
    Ok(x)
}
