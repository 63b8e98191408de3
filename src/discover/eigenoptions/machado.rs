//! Eigenoptions as Machado's code defines them (mcmachado/options, `main.py`
//! `discoverOptions`, `Environment.GridWorld`, `Learning.Learning`).
//!
//! - The graph is over every cell of the grid, walls included: a cell not on the grid's
//!   border has an edge to each 4-neighbour that is not a wall (a wall cell too, so wall
//!   rows are not empty while no row points into a wall: the matrix is not symmetric).
//!   D is the row sums (1 where a row is empty) and the matrix decomposed is
//!   D^{-1/2}(D − W)D^{-1/2} by `numpy.linalg.eig`. Ordered [free, walls] it is block
//!   triangular, [[L, 0], [B, I]] with L the free cells' normalized Laplacian, so its
//!   eigenvalues are L's and 1 per wall, and the eigenvector of L's pair (λ, x) is
//!   (x, y) with y = B x / (λ − 1), scaled to unit norm over every cell. That is how it
//!   is computed here ([`all_cells`]): the free cells' pairs by [`super::super::eigen`],
//!   the wall entries from them. A map whose free cells touch its border is read as
//!   padded by a ring of walls (Machado's format requires that ring).
//! - Every eigenvector counts, the trivial one (λ = 0) first, by ascending eigenvalue.
//! - Each option is the policy of its eigenpurpose r = e\[s′\] − e\[s\] with a terminate
//!   action (value 0), on deterministic moves (a move into a wall stays put) with
//!   γ = 0.9, by his policy iteration ([`policy_iteration`]): in-place evaluation sweeps
//!   over the cells in row-major order until no value changes by more than 0.001, then
//!   improvement by the first best of up, right, down, left, terminate, where an action
//!   within 0.001 of terminate's value terminates; from "up" everywhere, until stable.
//!   Then every cell of value below ε (0, the code's default) terminates.
//! - The destination is an ordinary cell while the options are found (the code sets no
//!   goal then); here an option does not act at the destination, where the episode ends.

use super::super::eigen::{smallest_counted, SolveWork};
use super::super::graph::Graph;
use crate::error::{Error, Result};
use crate::grid::Coord;
use crate::mdp::{Mdp, StateId};
use crate::options::{OptionDef, NO_ACTION};
use crate::plan::ActionSet;

/// Machado's γ for the options' policies.
pub const GAMMA: f64 = 0.9;

/// His evaluation threshold θ and tie margin (both 0.001 in `Learning.py`).
pub const THETA: f64 = 0.001;

/// Machado's actions in his order; `TERMINATE` is the fifth.
pub const UP: u8 = 0;
pub const RIGHT: u8 = 1;
pub const DOWN: u8 = 2;
pub const LEFT: u8 = 3;
pub const TERMINATE: u8 = 4;

/// The grid as Machado's `GridWorld` holds it: row-major cells, walls marked, padded by
/// a wall ring when a free cell is on the border.
#[derive(Clone, Debug, PartialEq)]
pub struct Cells {
    pub width: usize,
    pub height: usize,
    /// Per cell: a wall.
    pub wall: Vec<bool>,
    /// Per cell: the state of a free cell.
    pub state: Vec<Option<StateId>>,
    /// Whether a wall ring was added (cell (r, c) is then the map's (r − 1, c − 1)).
    pub padded: bool,
}

impl Cells {
    /// The cells of `mdp`'s grid.
    pub fn of_mdp(mdp: &Mdp) -> Cells {
        let (w, h) = (mdp.width(), mdp.height());
        let on_border = |c: &Coord| c.row == 0 || c.col == 0 || c.row + 1 == h || c.col + 1 == w;
        let padded = mdp.coords().iter().any(on_border);
        let p = usize::from(padded);
        let (width, height) = (w + 2 * p, h + 2 * p);
        let mut wall = vec![true; width * height];
        let mut state = vec![None; width * height];
        for (s, c) in mdp.coords().iter().enumerate() {
            let i = (c.row + p) * width + c.col + p;
            wall[i] = false;
            state[i] = Some(StateId(s as u32));
        }
        Cells {
            width,
            height,
            wall,
            state,
            padded,
        }
    }

    fn interior(&self, i: usize) -> bool {
        let (r, c) = (i / self.width, i % self.width);
        r != 0 && c != 0 && r + 1 != self.height && c + 1 != self.width
    }

    /// The non-wall 4-neighbours a cell has an edge to (none on the border).
    fn out_edges(&self, i: usize) -> Vec<usize> {
        if !self.interior(i) {
            return Vec::new();
        }
        let w = self.width;
        [i + w, i - w, i + 1, i - 1]
            .into_iter()
            .filter(|&j| !self.wall[j])
            .collect()
    }

    /// The cell a move takes from cell `i` (Machado's `_getNextState`): walls and
    /// blocked moves stay put.
    fn step(&self, i: usize, a: u8) -> usize {
        if self.wall[i] {
            return i;
        }
        let (r, c) = (i / self.width, i % self.width);
        let j = match a {
            UP if r > 0 => i - self.width,
            RIGHT if c + 1 < self.width => i + 1,
            DOWN if r + 1 < self.height => i + self.width,
            LEFT if c > 0 => i - 1,
            _ => i,
        };
        if self.wall[j] {
            i
        } else {
            j
        }
    }
}

/// The `k` eigenpairs of smallest eigenvalue (the trivial one first) of Machado's
/// all-cell matrix that belong to the free cells: eigenvalues and the eigenvectors per
/// cell, unit norm over every cell, the sign that of [`super::super::eigen::smallest`]'s free part.
pub fn all_cells(cells: &Cells, k: usize) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    all_cells_counted(cells, k, &mut crate::discover::uncounted)
}

/// The free cells of Machado's graph (ascending), each cell's vertex among them
/// (`u32::MAX` for a wall), and the graph his free cells' rows make: what
/// [`all_cells`] solves.
pub fn free_graph(cells: &Cells) -> Result<(Vec<usize>, Vec<u32>, Graph)> {
    let free: Vec<usize> = (0..cells.wall.len()).filter(|&i| !cells.wall[i]).collect();
    let mut vertex = vec![u32::MAX; cells.wall.len()];
    for (v, &i) in free.iter().enumerate() {
        vertex[i] = v as u32;
    }
    let edges: Vec<(u32, u32)> = free
        .iter()
        .flat_map(|&i| {
            let vertex = &vertex;
            cells
                .out_edges(i)
                .into_iter()
                .map(move |j| (vertex[i], vertex[j]))
        })
        .collect();
    let g = Graph::from_edges(free.len(), &edges)?;
    Ok((free, vertex, g))
}

/// The least work, in work units, of one [`solve`] over `cells`: one evaluation sweep
/// and one improvement pass (what every policy iteration does at least).
pub fn least_solve_units(cells: &Cells) -> u64 {
    let n = cells.wall.len();
    let units = |per_cell: f64| ((n + 1) as f64 * per_cell * UNITS_PER_CELL).ceil() as u64;
    units(1.0) + units(5.0)
}

/// [`all_cells`], reporting the eigensolve's work in work units to `charge` as it goes.
pub fn all_cells_counted(
    cells: &Cells,
    k: usize,
    charge: &mut crate::discover::Charge,
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let (free, vertex, g) = free_graph(cells)?;
    if k == 0 || k > free.len() {
        return Err(Error::param(
            "k",
            k,
            format!(
                "this world has {} free cells: ask for 1 to that many eigenvectors",
                free.len()
            ),
        ));
    }
    let (n, edges) = (g.len(), g.n_edges());
    let pairs = smallest_counted(&g, k, &mut |w: SolveWork| charge(w.units(n, edges)))?;
    let degree: Vec<f64> = free
        .iter()
        .map(|&i| cells.out_edges(i).len() as f64)
        .collect();
    let mut vectors = Vec::with_capacity(k);
    // The walls' eigenvalue is 1: a vector of eigenvalue 1 has no unique wall part
    // where some wall has edges (on the border none has, and its entries are 0).
    let inner_walls =
        (0..cells.wall.len()).any(|i| cells.wall[i] && !cells.out_edges(i).is_empty());
    for (&lambda, x) in pairs.values.iter().zip(&pairs.vectors) {
        if inner_walls && (lambda - 1.0).abs() < 1e-9 {
            return Err(Error::InvalidRequest(format!(
                "Machado's eigenoptions: eigenvalue {lambda} is that of the walls (1), so its eigenvector has no unique wall part; ask for fewer"
            )));
        }
        let mut e = vec![0.0; cells.wall.len()];
        for (v, &i) in free.iter().enumerate() {
            e[i] = x[v];
        }
        for i in 0..cells.wall.len() {
            if !cells.wall[i] {
                continue;
            }
            let out = cells.out_edges(i);
            if out.is_empty() {
                continue;
            }
            let dw = (out.len() as f64).sqrt();
            let bx: f64 = out
                .iter()
                .map(|&j| -x[vertex[j] as usize] / (dw * degree[vertex[j] as usize].sqrt()))
                .sum();
            e[i] = bx / (lambda - 1.0);
        }
        let norm = e.iter().map(|v| v * v).sum::<f64>().sqrt();
        e.iter_mut().for_each(|v| *v /= norm);
        vectors.push(e);
    }
    Ok((pairs.values, vectors))
}

/// Machado's policy iteration for the eigenpurpose of `e` (per cell) with discount
/// `gamma`: per cell, his action (0 up, 1 right, 2 down, 3 left, 4 terminate), after
/// the "V < ε terminates" rule with ε = 0. Refused when it has not settled within
/// [`super::MAX_SWEEPS`] evaluation sweeps in all (a γ near 1 makes each evaluation
/// long; his code has no bound).
pub fn policy_iteration(cells: &Cells, e: &[f64], gamma: f64) -> Result<Vec<u8>> {
    solve(cells, e, gamma).map(|(pi, _)| pi)
}

/// The action values of every cell under `v` (as [`solve`] returns it): per cell, the
/// values of up, right, down, left, terminate.
pub fn action_values(cells: &Cells, e: &[f64], gamma: f64, v: &[f64]) -> Vec<[f64; 5]> {
    let n = cells.wall.len();
    (0..n)
        .map(|s| {
            let mut q = [0.0; 5];
            for (a, qa) in q.iter_mut().enumerate().take(4) {
                let t = cells.step(s, a as u8);
                *qa = (e[t] - e[s]) + gamma * v[t];
            }
            q[4] = gamma * v[n];
            q
        })
        .collect()
}

/// Work units per cell of one evaluation sweep of [`solve`], and per action of one
/// improvement pass (`cargo run --release --example bench_work`).
pub const UNITS_PER_CELL: f64 = 0.5;

/// [`policy_iteration`] with its values (per cell, then the absorbing state).
pub fn solve(cells: &Cells, e: &[f64], gamma: f64) -> Result<(Vec<u8>, Vec<f64>)> {
    solve_counted(cells, e, gamma, &mut crate::discover::uncounted)
}

/// [`solve`], charging each evaluation sweep and each improvement pass to `charge`
/// before it (besides the bound of [`super::MAX_SWEEPS`] evaluation sweeps in all).
pub fn solve_counted(
    cells: &Cells,
    e: &[f64],
    gamma: f64,
    charge: &mut crate::discover::Charge,
) -> Result<(Vec<u8>, Vec<f64>)> {
    let n = cells.wall.len();
    let units = |per_cell: f64| ((n + 1) as f64 * per_cell * UNITS_PER_CELL).ceil() as u64;
    let (sweep, improve) = (units(1.0), units(5.0));
    // State n is the absorbing state that terminate leads to (value 0 for ever).
    let next = |s: usize, a: u8| -> (usize, f64) {
        if s == n || a == TERMINATE {
            return (n, 0.0);
        }
        let t = cells.step(s, a);
        (t, e[t] - e[s])
    };
    let mut v = vec![0.0f64; n + 2];
    let mut pi = vec![UP; n + 1];
    pi[n] = UP;
    let mut sweeps = 0;
    loop {
        loop {
            sweeps += 1;
            if sweeps > super::MAX_SWEEPS {
                return Err(Error::InvalidRequest(format!(
                    "Machado's policy iteration for an eigenoption did not settle in {} evaluation sweeps: lower eigenoptions.gamma (now {gamma})",
                    super::MAX_SWEEPS
                )));
            }
            charge(sweep)?;
            let mut delta: f64 = 0.0;
            for s in 0..=n {
                let old = v[s];
                let (t, r) = next(s, pi[s]);
                v[s] = r + gamma * v[t];
                delta = delta.max((old - v[s]).abs());
            }
            if delta <= THETA {
                break;
            }
        }
        charge(improve)?;
        let mut stable = true;
        for s in 0..=n {
            let old = pi[s];
            let mut q = [0.0f64; 5];
            for (a, qa) in q.iter_mut().enumerate() {
                let (t, r) = next(s, a as u8);
                *qa = r + gamma * v[t];
            }
            let mut best = 0;
            for a in 1..5 {
                if q[a] > q[best] {
                    best = a;
                }
            }
            if (q[best] - q[TERMINATE as usize]).abs() < THETA {
                best = TERMINATE as usize;
            }
            pi[s] = best as u8;
            if old != pi[s] {
                stable = false;
            }
        }
        if stable {
            break;
        }
    }
    for s in 0..n {
        if v[s] < 0.0 {
            pi[s] = TERMINATE;
        }
    }
    pi.truncate(n);
    v.truncate(n + 1);
    Ok((pi, v))
}

/// Machado's action as the project's (N 0, S 1, E 2, W 3), None for terminate.
pub fn project_action(a: u8) -> Option<u8> {
    match a {
        UP => Some(0),
        DOWN => Some(1),
        RIGHT => Some(2),
        LEFT => Some(3),
        _ => None,
    }
}

/// The option of Machado's per-cell policy on `mdp`'s states: it acts where the policy
/// does not terminate, never at the destination.
pub fn option_of(mdp: &Mdp, cells: &Cells, pi: &[u8]) -> OptionDef {
    let n = mdp.n_states();
    let mut policy = vec![NO_ACTION; n];
    let mut optimal = vec![ActionSet::default(); n];
    for (i, st) in cells.state.iter().enumerate() {
        if let (Some(s), Some(a)) = (st, project_action(pi[i])) {
            if *s != mdp.destination() {
                policy[s.idx()] = a;
                optimal[s.idx()] = ActionSet(1 << a);
            }
        }
    }
    OptionDef {
        subgoal: None,
        policy,
        optimal,
        sequence: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::Dynamics;

    /// A corridor of 5 free cells inside walls: the trivial eigenvector is √degree,
    /// (1, √2, √2, √2, 1) / √8 on the free cells; every wall is on the border (no
    /// edges), so 0 there. With a wall inside (the second world), that wall's entry is
    /// √(its free neighbours) on the same scale: y = Bx / (0 − 1).
    #[test]
    fn trivial_vector_over_every_cell_is_root_degree() {
        let grid = Grid::from_ascii("#######\n#G....#\n#######").unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let cells = Cells::of_mdp(&mdp);
        assert!(!cells.padded);
        let (values, vectors) = all_cells(&cells, 2).unwrap();
        assert!(values[0].abs() < 1e-12);
        let e = &vectors[0];
        let r = 8f64.sqrt();
        let free = [1.0, 2f64.sqrt(), 2f64.sqrt(), 2f64.sqrt(), 1.0];
        for (c, want) in free.iter().enumerate() {
            assert!((e[7 + 1 + c].abs() - want / r).abs() < 1e-12, "cell {c}");
        }
        assert!(e
            .iter()
            .enumerate()
            .filter(|&(i, _)| cells.wall[i])
            .all(|(_, x)| *x == 0.0));
        // "#####/#G.##/#...#/#####": the wall (1, 3) is interior with free neighbours
        // (1, 2) and (2, 3); free degrees 2, 2, 2, 3, 1 ((1,1) (1,2) (2,1) (2,2) (2,3)).
        let grid = Grid::from_ascii("#####\n#G.##\n#...#\n#####").unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let cells = Cells::of_mdp(&mdp);
        let e = &all_cells(&cells, 1).unwrap().1[0];
        let d = [2.0f64, 2.0, 2.0, 3.0, 1.0];
        let free = [6, 7, 11, 12, 13];
        // Free part √d, the wall √2 (two free neighbours), over √(Σd + 2) = √12.
        let norm = (d.iter().sum::<f64>() + 2.0).sqrt();
        for (i, &c) in free.iter().enumerate() {
            assert!((e[c].abs() - d[i].sqrt() / norm).abs() < 1e-12, "cell {c}");
        }
        assert!((e[8].abs() - 2f64.sqrt() / norm).abs() < 1e-12);
        assert!(e[8] * e[6] > 0.0, "the same sign as the free part");
    }

    /// On a corridor, an eigenpurpose rising to the east walks east and stops where it
    /// gains less than 0.001 (ties go to terminate).
    #[test]
    fn policy_iteration_climbs_and_terminates_on_small_gains() {
        let grid = Grid::from_ascii("#######\n#G....#\n#######").unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let cells = Cells::of_mdp(&mdp);
        let mut e = vec![0.0; cells.wall.len()];
        for (c, x) in [0.0, 0.1, 0.2, 0.3, 0.3005].iter().enumerate() {
            e[8 + c] = *x;
        }
        let pi = policy_iteration(&cells, &e, GAMMA).unwrap();
        assert_eq!(&pi[8..13], &[RIGHT, RIGHT, RIGHT, TERMINATE, TERMINATE]);
        assert!(pi[..8].iter().all(|&a| a == TERMINATE));
    }
}
