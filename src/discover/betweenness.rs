//! Subgoals at the local maxima of betweenness centrality (Şimşek & Barto 2009, "Skill
//! characterization based on betweenness", NIPS 21).
//!
//! Computes, on the transition graph ([`super::graph`]), the betweenness of every state
//! v: C(v) = Σ_{s ≠ v ≠ t} σ_st(v) / σ_st over ordered pairs (s, t) with t reachable
//! from s, σ_st the number of shortest paths from s to t and σ_st(v) the number through
//! v, by Brandes' algorithm (2001): one breadth-first search per source, then the
//! dependencies accumulated backwards. O(S·E) time, O(S + E) memory.
//!
//! Decisions the paper leaves open (docs/decisions.md), two of them a request's
//! `betweenness` object ([`BetweennessParams`]):
//! - Unweighted: every edge has length 1 and every pair weight 1 (the paper allows
//!   weights w_st, e.g. by reward; none here).
//! - [`BetweennessParams::pairs`]: unordered pairs by default, networkx's
//!   `betweenness_centrality(G, normalized=False)` on the undirected graph (the numbers
//!   of the library Şimşek & Barto's method is usually run with; tested vertex for
//!   vertex); ordered pairs count each unordered pair twice in the symmetric grid graph
//!   (a constant factor, no change of order, so the same subgoals).
//! - [`BetweennessParams::radius`]: a local maximum is a state whose betweenness beats
//!   every state within r moves of the (undirected) graph, where an equal state with a
//!   lower state id wins (so of a plateau of equals exactly one state qualifies). By
//!   default r = [`NEIGHBOURHOOD`] (2), Şimşek & Barto's maxima over a neighbourhood;
//!   r = 1 compares a state with its neighbours only.
//! - The destination is never a subgoal (its option would end the episode like the
//!   task); it still counts as a neighbour when maxima are found.
//! - The k maxima of highest betweenness are the subgoals (ties: lowest state id);
//!   fewer when the graph has fewer maxima.
//! - Finding, the reason for the default radius: on the paper's four rooms the hallway
//!   cells themselves are not local maxima. A hallway's neighbour carries every pair the
//!   hallway carries but those that end at the hallway, plus in-room pairs, so it scores
//!   a little higher (ordered pairs: (3,5) 3 004, (3,6) 2 922, (3,7) 3 048); the eight
//!   highest maxima over the neighbours are the cells flanking the four hallways
//!   (tests/discover.rs), so r = 1 and k = 4 give the flanks of two hallways. At r = 2,
//!   the smallest radius that does it, k = 4 gives one cell beside each of the four
//!   hallways; at r ≥ 4 fewer than four maxima remain.
//! - Initiation set: the paper's is the states within a local neighbourhood; the
//!   option harness here takes the initiation set to be where the option's policy is
//!   defined, and an option that stopped at the neighbourhood's edge would end where its
//!   subgoal is not yet reached, so the subgoal option's own rule is kept: every state
//!   that can reach the subgoal ([`crate::options::OptionDef`]).

use super::graph::Graph;
use super::{top_k, Picked};
use crate::error::Result;
use crate::mdp::Mdp;
use crate::schema::{Int, Shape};

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "betweenness",
    set: "B",
    union: "A+B",
    noun: "betweenness",
    label: "betweenness (Şimşek & Barto 2009)",
    help: "Betweenness (Simsek & Barto 2009): local maxima of betweenness centrality on the transition graph.",
    set_help: "Options to the local maxima of betweenness (Simsek & Barto 2009), the same in every repetition.",
    union_help: "The primitives and B.",
    build: super::Build::World(build),
    least_work,
};

/// The row's build: the subgoals of the world, with the request's `betweenness`.
fn build(mdp: &Mdp, p: &super::DiscoverParams, charge: &mut super::Charge) -> Result<super::Found> {
    let picked = subgoals_with_counted(mdp, p.k as usize, &p.betweenness, charge)?;
    Ok(super::Found {
        variant: Some(super::named("", &p.betweenness)),
        ..super::Found::picked(picked)
    })
}

/// The row's least work: the betweenness ([`work`]), known from the graph (the
/// neighbourhoods' searches of a radius above 1 come on top).
fn least_work(_: &Mdp, g: &Graph, _: &super::DiscoverParams) -> u64 {
    work(g.len(), g.n_edges())
}

/// Work units per vertex and edge visit of a breadth-first search (Brandes' algorithm,
/// the neighbourhoods of [`local_maxima_within`]; `cargo run --release --example
/// bench_work`).
pub const UNITS_PER_VISIT: f64 = 0.35;

/// The work, in work units (`experiment::spec::MAX_WORK`), of betweenness on a graph
/// of `n` vertices and `edges` directed edges: exactly one breadth-first search and one
/// backward pass per source, each visiting every vertex and edge.
pub fn work(n: usize, edges: usize) -> u64 {
    visits_units(2.0 * n as f64 * (n + edges) as f64)
}

/// `visits` vertex and edge visits in work units.
fn visits_units(visits: f64) -> u64 {
    (visits * UNITS_PER_VISIT).ceil() as u64
}

/// Which pairs the betweenness sums over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Pairs {
    /// Ordered pairs (s, t): twice networkx's on a symmetric graph.
    Ordered,
    /// Unordered pairs: half the ordered sum on a symmetric graph, networkx's
    /// `betweenness_centrality(G, normalized=False)` on an undirected graph.
    Unordered,
}

crate::schema::plain_param!(Pairs);
crate::de::choices!(Pairs);

/// `pairs`' values.
pub const PAIRS: &[(&str, &str)] = &[
    (
        "unordered",
        "Over unordered pairs: networkx's betweenness_centrality(G, normalized=False).",
    ),
    (
        "ordered",
        "Over ordered pairs (s, t): twice the unordered scores, the same subgoals.",
    ),
];

/// The largest radius a request may ask for.
pub const MAX_RADIUS: usize = 64;

/// The range of `radius`.
pub const RADIUS: Int = Int::between(1, MAX_RADIUS as u64);

/// The smallest radius at which k = 4 on the four rooms (by walls) gives one subgoal at
/// or beside each of the four hallways (tests/discover.rs): the default.
pub const NEIGHBOURHOOD: usize = 2;

crate::schema::params! {
    /// Betweenness's parameters, as a request's `betweenness` gives them (issue 34,
    /// issue 29 §4): the pairs counted and the neighbourhood of a local maximum.
    pub struct BetweennessParams {
        help: "Betweenness (Simsek & Barto 2009): the pairs counted and the neighbourhood a subgoal is a maximum of.",
        errors: "betweenness.",
    }
    /// The pairs the scores sum over.
    pairs: Pairs = Pairs::Unordered, Shape::Choice(PAIRS),
        "Betweenness only: the pairs of states the scores sum over.";
    /// A subgoal beats every state within this many moves (1: its neighbours). Read as
    /// a `u32`, so that a request reads the same natively and in wasm.
    #[serde(deserialize_with = "crate::de::u32_usize")]
    radius: usize = NEIGHBOURHOOD, RADIUS.shape(),
        "A subgoal's score beats every state's within this many moves (1: its neighbours; 2 gives one subgoal beside each hallway of four rooms).";
}

/// The parameters of a betweenness run (the name the algorithm's tests use).
pub type BetweennessVariant = BetweennessParams;

impl BetweennessParams {
    /// The project's first reading: ordered pairs, maxima over the neighbours.
    pub const PROJECT: BetweennessParams = BetweennessParams {
        pairs: Pairs::Ordered,
        radius: 1,
    };

    /// networkx's scores, maxima over the neighbours.
    pub const NETWORKX: BetweennessParams = BetweennessParams {
        pairs: Pairs::Unordered,
        radius: 1,
    };

    /// Ordered pairs, maxima within [`NEIGHBOURHOOD`] moves.
    pub const NEIGHBOURHOOD: BetweennessParams = BetweennessParams {
        pairs: Pairs::Ordered,
        radius: NEIGHBOURHOOD,
    };
}

/// Betweenness per vertex of `g` (Brandes 2001), over ordered pairs.
pub fn betweenness(g: &Graph) -> Vec<f64> {
    let n = g.len();
    let mut cb = vec![0.0; n];
    let mut sigma = vec![0.0f64; n];
    let mut dist = vec![u32::MAX; n];
    let mut delta = vec![0.0f64; n];
    let mut order = Vec::with_capacity(n);
    for s in 0..n {
        sigma.iter_mut().for_each(|x| *x = 0.0);
        dist.iter_mut().for_each(|x| *x = u32::MAX);
        delta.iter_mut().for_each(|x| *x = 0.0);
        order.clear();
        sigma[s] = 1.0;
        dist[s] = 0;
        order.push(s);
        let mut head = 0;
        while head < order.len() {
            let v = order[head];
            head += 1;
            for &w in g.neighbours(v) {
                let w = w as usize;
                if dist[w] == u32::MAX {
                    dist[w] = dist[v] + 1;
                    order.push(w);
                }
                if dist[w] == dist[v] + 1 {
                    sigma[w] += sigma[v];
                }
            }
        }
        // Backwards through the BFS order, each v collects the dependency of its
        // successors on shortest paths (w with dist[w] = dist[v] + 1), all of which are
        // final by then.
        for &v in order.iter().rev() {
            for &w in g.neighbours(v) {
                let w = w as usize;
                if dist[w] != u32::MAX && dist[w] == dist[v] + 1 {
                    delta[v] += sigma[v] / sigma[w] * (1.0 + delta[w]);
                }
            }
            if v != s {
                cb[v] += delta[v];
            }
        }
    }
    cb
}

/// The vertices that are local maxima of `score` over their (undirected) neighbours,
/// ascending; an equal neighbour with a lower index wins.
pub fn local_maxima(g: &Graph, score: &[f64]) -> Vec<usize> {
    let adj = g.undirected();
    (0..g.len())
        .filter(|&v| {
            adj[v].iter().all(|&u| {
                let u = u as usize;
                score[v] > score[u] || (score[v] == score[u] && v < u)
            })
        })
        .collect()
}

/// The vertices whose `score` beats every other vertex within `radius` moves of the
/// (undirected) graph, ascending; an equal vertex with a lower index wins. Radius 1 is
/// [`local_maxima`]. O(S · ball) for balls of that radius.
pub fn local_maxima_within(g: &Graph, score: &[f64], radius: usize) -> Vec<usize> {
    local_maxima_within_counted(g, score, radius, &mut super::uncounted)
        .expect("an uncounted search does not stop")
}

/// [`local_maxima_within`], charging each vertex's search (its vertex and edge visits)
/// to `charge` once it is done: a search visits at most the ball of `radius`.
pub fn local_maxima_within_counted(
    g: &Graph,
    score: &[f64],
    radius: usize,
    charge: &mut super::Charge,
) -> Result<Vec<usize>> {
    let adj = g.undirected();
    let n = g.len();
    let mut dist = vec![usize::MAX; n];
    let mut seen = Vec::new();
    let mut out = Vec::new();
    for v in 0..n {
        for &u in &seen {
            dist[u] = usize::MAX;
        }
        seen.clear();
        dist[v] = 0;
        seen.push(v);
        let mut head = 0;
        let mut wins = true;
        let mut visits = 0usize;
        while head < seen.len() && wins {
            let x = seen[head];
            head += 1;
            if dist[x] == radius {
                continue;
            }
            visits += adj[x].len();
            for &u in &adj[x] {
                let u = u as usize;
                if dist[u] != usize::MAX {
                    continue;
                }
                dist[u] = dist[x] + 1;
                seen.push(u);
                if !(score[v] > score[u] || (score[v] == score[u] && v < u)) {
                    wins = false;
                    break;
                }
            }
        }
        charge(visits_units((visits + seen.len()) as f64))?;
        if wins {
            out.push(v);
        }
    }
    Ok(out)
}

/// The `k` local maxima of betweenness over the neighbours with the highest
/// betweenness over ordered pairs ([`BetweennessParams::PROJECT`]), never the
/// destination. `score` is per state (0 outside the graph).
pub fn subgoals(mdp: &Mdp, k: usize) -> Result<Picked> {
    subgoals_with(mdp, k, &BetweennessParams::PROJECT)
}

/// [`subgoals`], charging its whole [`work`] to `charge` before doing it.
pub fn subgoals_counted(mdp: &Mdp, k: usize, charge: &mut super::Charge) -> Result<Picked> {
    subgoals_with_counted(mdp, k, &BetweennessParams::PROJECT, charge)
}

/// [`subgoals`] with `variant`'s pairs and radius.
pub fn subgoals_with(mdp: &Mdp, k: usize, variant: &BetweennessParams) -> Result<Picked> {
    subgoals_with_counted(mdp, k, variant, &mut super::uncounted)
}

/// [`subgoals_with`], charging the betweenness's [`work`] to `charge` before it, and
/// the neighbourhoods' searches (a radius above 1) as they go.
pub fn subgoals_with_counted(
    mdp: &Mdp,
    k: usize,
    variant: &BetweennessParams,
    charge: &mut super::Charge,
) -> Result<Picked> {
    super::check_k(k)?;
    RADIUS.check_usize("betweenness.radius", variant.radius)?;
    let g = Graph::of_mdp(mdp)?;
    charge(work(g.len(), g.n_edges()))?;
    let mut cb = betweenness(&g);
    if variant.pairs == Pairs::Unordered {
        cb.iter_mut().for_each(|x| *x /= 2.0);
    }
    let mut score = vec![0.0; mdp.n_states()];
    for v in 0..g.len() {
        score[g.state(v).idx()] = cb[v];
    }
    let maxima = if variant.radius == 1 {
        local_maxima(&g, &cb)
    } else {
        local_maxima_within_counted(&g, &cb, variant.radius, charge)?
    };
    let maxima = maxima
        .into_iter()
        .map(|v| g.state(v))
        .filter(|&s| s != mdp.destination());
    let subgoals = top_k(maxima, &score, k);
    Picked::new(subgoals, score, "betweenness")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn star_centre_carries_every_pair_of_leaves() {
        // Centre 0, leaves 1..=4: each ordered pair of leaves (12) passes through 0.
        let e: Vec<_> = (1..5).flat_map(|i| [(0, i), (i, 0)]).collect();
        let g = Graph::from_edges(5, &e).unwrap();
        let cb = betweenness(&g);
        assert_eq!(cb, vec![12.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(local_maxima(&g, &cb), vec![0]);
    }

    #[test]
    fn plateau_of_equal_neighbours_keeps_the_lowest_index() {
        let g = Graph::from_edges(3, &[(0, 1), (1, 0), (1, 2), (2, 1)]).unwrap();
        assert_eq!(local_maxima(&g, &[1.0, 1.0, 0.0]), vec![0]);
    }
}
