//! Compression skills by byte-pair encoding of the demonstrations' action sequences
//! (Yunis, Jung, Schmidt & Walter 2023, "Subwords as Skills"; issue 33 §2): repeated
//! merges of the most frequent adjacent pair of tokens, the most frequent merged tokens
//! taken as open-loop macros (a fixed sequence of primitive actions).
//!
//! The method `bpe` and its sets BPE and A+BPE: each macro is an open-loop option
//! ([`OptionDef::open_loop`]: its k-th step takes its k-th action whatever the state),
//! which the agents run as `agents::qlearning` says (SMDP updates alone, never
//! interrupted). Work: one pass over the tokens per merge, O(steps · merges), with a
//! count table of (4 + merges)² pairs.
//!
//! Decisions (docs/decisions.md):
//! - The tokens start as the four primitives, 0..4 in N, S, E, W order; the merge
//!   that makes token 4 + i is the i-th. Pairs are counted over every demonstration's
//!   tokens, overlapping occurrences included (a run `a a a` holds the pair (a, a)
//!   twice), as Sennrich et al.'s BPE counts; a pair never spans two demonstrations.
//! - Ties in a merge go to the pair of the lowest (left, right) token ids. A merge
//!   replaces its pair left to right without overlap (`a a a` → `aa a`).
//! - `merges` merges are made; fewer pairs than that (every demonstration down to one
//!   token) is refused, naming the key.
//! - The macros are the merged tokens (length ≥ 2) most frequent in the final
//!   encoding, at most `k`; ties go to the longer token, then to the earlier merge. A
//!   token that every later merge has absorbed (frequency 0) is not a macro.
//! - Execution: each action is taken as the MDP takes it — a move into a wall leaves
//!   the agent where it is, and the macro goes on with its next action; at the
//!   destination the macro stops.
//! - As an option a macro can start in every state but the destination (as a
//!   primitive), whatever the states the demonstrations used it in.
//! - The segmentation reported for the boundary F1 (`discover::planted`) is the final
//!   encoding's: a boundary at every step where a token begins, the first excepted.
//!   The score of a state is the number of times one of the picked macros begins there
//!   in the final encoding.

use super::Picked;
use crate::demos::Demonstration;
use crate::error::{Error, Result};
use crate::mdp::{Action, Mdp, StateId};
use crate::options::OptionDef;
use crate::schema::Int;

/// The method's row of [`super::METHODS`].
pub const ROW: super::MethodRow = super::MethodRow {
    name: "bpe",
    set: "BPE",
    union: "A+BPE",
    noun: "byte-pair encoding",
    label: "compression skills by byte-pair encoding (Yunis et al. 2023)",
    help: "Compression skills: byte-pair encoding of the demonstrations' action sequences; the most frequent merged tokens become open-loop macros.",
    set_help: "The open-loop macros (fixed action sequences) of the repetition's demonstrations' byte-pair encoding, each startable in every state.",
    union_help: "The primitives and BPE.",
    build: super::Build::Demos(build),
    least_work,
};

/// The range of `bpe.merges`.
pub const MERGES: Int = Int::between(1, 1000);
/// The range of `bpe.k`.
pub const K: Int = Int::between(1, super::MAX_K as u64);

crate::schema::params! {
    /// The byte-pair encoding's parameters, as a request's `bpe` gives them.
    pub struct BpeParams {
        help: "Compression skills (Yunis et al. 2023): the merges of the byte-pair encoding and the macros kept.",
        errors: "bpe.",
    }
    /// Merges made (at most what the demonstrations allow).
    merges: u32 = 10, MERGES.shape(),
        "Merges of the most frequent adjacent pair of tokens; more than the demonstrations allow is refused.";
    /// Macros kept.
    k: u32 = 4, K.shape(),
        "Macros at most: the merged tokens most frequent in the final encoding (ties: the longer, then the earlier merge).";
}

/// The row's build: the macros of one repetition's demonstrations.
fn build(
    mdp: &Mdp,
    demos: &[Demonstration],
    p: &super::DiscoverParams,
    _seed: u64,
    charge: &mut super::Charge,
) -> Result<Picked> {
    p.bpe.validate()?;
    let e = encode_upto(
        &sequences(demos),
        p.bpe.merges as usize,
        p.bpe.k as usize,
        charge,
    )?;
    let mut score = vec![0.0; mdp.n_states()];
    let mut boundaries = Vec::with_capacity(demos.len());
    for (d, toks) in demos.iter().zip(&e.encoded) {
        let mut at = 0;
        let mut cuts = Vec::new();
        for &t in toks {
            if at > 0 {
                cuts.push(at);
            }
            if e.tokens.iter().any(|&(m, _)| m == t) {
                score[d.steps[at].0.idx()] += 1.0;
            }
            at += spell(&e.merges, t).len();
        }
        boundaries.push(cuts);
    }
    let mut picked = Picked::of(Vec::new(), score);
    picked.options = e
        .macros
        .iter()
        .map(|m| OptionDef::open_loop(mdp, m))
        .collect();
    picked.boundaries = Some(boundaries);
    picked.fit = Some(e.report());
    Ok(picked)
}

/// The row's least work: none is certain (the passes are over the demonstrations).
fn least_work(_: &Mdp, _: &super::Graph, _: &super::DiscoverParams) -> u64 {
    0
}

/// Actions as letters: N, S, E, W.
pub fn letters(actions: &[Action]) -> String {
    actions.iter().map(|a| a.letter()).collect()
}

/// A learned encoding: the merges made, in order, and the macros picked.
#[derive(Clone, Debug, PartialEq)]
pub struct Encoding {
    /// Merge i makes token 4 + i of the pair (left, right).
    pub merges: Vec<(u32, u32)>,
    /// The macros: each merged token's primitive actions, most frequent first.
    pub macros: Vec<Vec<Action>>,
    /// Each macro's token id and its count in the final encoding.
    pub tokens: Vec<(u32, u32)>,
    /// Each sequence's tokens after the merges.
    pub encoded: Vec<Vec<u32>>,
}

impl Encoding {
    /// The `discover` result's account of the encoding: the merges made and the
    /// macros, each as letters with its count in the final encoding.
    pub fn report(&self) -> serde_json::Value {
        let macros: Vec<serde_json::Value> = (self.macros.iter().zip(&self.tokens))
            .map(|(m, &(_, count))| serde_json::json!({"actions": letters(m), "count": count}))
            .collect();
        serde_json::json!({"merges": self.merges.len(), "macros": macros})
    }
}

/// The work, in work units (one per token read in a pass), of [`encode`]: one pass
/// over the tokens per merge and one to count the final tokens.
pub fn work(steps: usize, merges: usize) -> u64 {
    steps as u64 * (merges as u64 + 1)
}

/// The demonstrations' action sequences as tokens 0..4.
pub fn sequences(demos: &[Demonstration]) -> Vec<Vec<u32>> {
    demos
        .iter()
        .map(|d| d.steps.iter().map(|&(_, a)| a.idx() as u32).collect())
        .collect()
}

/// `merges` merges over `seqs` (tokens 0..4), then the `k` most frequent merged
/// tokens as macros. `charge` gets the [`work`] before it is done. Fewer pairs than
/// merges (every sequence down to one token) is refused, naming `bpe.merges`.
pub fn encode(
    seqs: &[Vec<u32>],
    merges: usize,
    k: usize,
    charge: &mut dyn FnMut(u64) -> Result<()>,
) -> Result<Encoding> {
    encode_with(seqs, merges, k, charge, true)
}

/// [`encode`], but where no adjacent pair is left the merges stop there (the encoding
/// then has fewer than `merges`): an experiment's repetition draws its own
/// demonstrations, some of which a request's merges may exhaust.
pub fn encode_upto(
    seqs: &[Vec<u32>],
    merges: usize,
    k: usize,
    charge: &mut dyn FnMut(u64) -> Result<()>,
) -> Result<Encoding> {
    encode_with(seqs, merges, k, charge, false)
}

fn encode_with(
    seqs: &[Vec<u32>],
    merges: usize,
    k: usize,
    charge: &mut dyn FnMut(u64) -> Result<()>,
    exact: bool,
) -> Result<Encoding> {
    MERGES.check_usize("bpe.merges", merges)?;
    K.check_usize("bpe.k", k)?;
    let steps = seqs.iter().map(Vec::len).sum();
    charge(work(steps, merges))?;
    let mut seqs: Vec<Vec<u32>> = seqs.to_vec();
    let mut made: Vec<(u32, u32)> = Vec::with_capacity(merges);
    for i in 0..merges {
        let mut count: std::collections::BTreeMap<(u32, u32), u32> = Default::default();
        for s in &seqs {
            for w in s.windows(2) {
                *count.entry((w[0], w[1])).or_insert(0) += 1;
            }
        }
        // The most frequent; the map's order makes the first maximum the lowest pair.
        let Some((&pair, _)) = count
            .iter()
            .fold(None::<(&(u32, u32), &u32)>, |b, e| match b {
                Some(b) if *b.1 >= *e.1 => Some(b),
                _ => Some(e),
            })
        else {
            if !exact {
                break;
            }
            return Err(fewer(merges, i));
        };
        let new = 4 + i as u32;
        for s in seqs.iter_mut() {
            let mut out = Vec::with_capacity(s.len());
            let mut j = 0;
            while j < s.len() {
                if j + 1 < s.len() && (s[j], s[j + 1]) == pair {
                    out.push(new);
                    j += 2;
                } else {
                    out.push(s[j]);
                    j += 1;
                }
            }
            *s = out;
        }
        made.push(pair);
    }
    let spelled: Vec<Vec<Action>> = (0..made.len())
        .map(|i| spell(&made, 4 + i as u32))
        .collect();
    let mut freq = vec![0u32; made.len()];
    for s in &seqs {
        for &t in s {
            if t >= 4 {
                freq[(t - 4) as usize] += 1;
            }
        }
    }
    let mut order: Vec<usize> = (0..made.len()).filter(|&i| freq[i] > 0).collect();
    order.sort_by(|&a, &b| {
        (freq[b].cmp(&freq[a]))
            .then(spelled[b].len().cmp(&spelled[a].len()))
            .then(a.cmp(&b))
    });
    order.truncate(k);
    Ok(Encoding {
        macros: order.iter().map(|&i| spelled[i].clone()).collect(),
        tokens: order.iter().map(|&i| (4 + i as u32, freq[i])).collect(),
        merges: made,
        encoded: seqs,
    })
}

/// The refusal of `merges` merges where only `made` were possible.
fn fewer(merges: usize, made: usize) -> Error {
    Error::InvalidRequest(format!(
        "bpe.merges is {merges}, but after {made} merges no adjacent pair of tokens is left in the demonstrations"
    ))
}

/// The `discover` stage's check of a BPE pick (`fit`, from [`Encoding::report`]): the
/// request's demonstrations allowed every merge asked for, else the refusal naming
/// `bpe.merges` (an experiment's repetitions stop early instead: [`encode_upto`]).
pub fn check_merges(fit: Option<&serde_json::Value>, asked: u32) -> Result<()> {
    let made = fit.and_then(|f| f["merges"].as_u64()).unwrap_or(0);
    if made < asked as u64 {
        return Err(fewer(asked as usize, made as usize));
    }
    Ok(())
}

/// Token `t`'s primitive actions under `merges`.
pub fn spell(merges: &[(u32, u32)], t: u32) -> Vec<Action> {
    if t < 4 {
        return vec![Action::ALL[t as usize]];
    }
    let (a, b) = merges[(t - 4) as usize];
    let mut out = spell(merges, a);
    out.extend(spell(merges, b));
    out
}

/// The states a macro visits from `start` under the deterministic moves (`Mdp::step`):
/// `start`, then the state after each action taken. A move into a wall leaves the agent
/// in place and the macro goes on; at the destination it stops.
pub fn execute(mdp: &Mdp, start: StateId, actions: &[Action]) -> Vec<StateId> {
    let mut path = vec![start];
    let mut s = start;
    for &a in actions {
        if s == mdp.destination() {
            break;
        }
        s = mdp.step(s, a);
        path.push(s);
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::Dynamics;
    use Action::*;

    const N_: u32 = 0;
    const S_: u32 = 1;
    const E_: u32 = 2;
    const W_: u32 = 3;

    /// By hand, over E E E S | E E S:
    /// - pairs: (E,E) 3, (E,S) 2 → merge 0: (E,E) = token 4. Sequences: 4 E S | 4 S.
    /// - pairs: (4,E) 1, (E,S) 1, (4,S) 1 → tie at 1, lowest pair (2,1) = (E,S) →
    ///   merge 1: token 5 = E S. Sequences: 4 5 | 4 S.
    /// - pairs: (4,5) 1, (4,S) 1 → lowest (4,1) → merge 2: token 6 = E E S.
    ///   Sequences: 4 5 | 6.
    ///
    /// Final counts: token 4 once, 5 once, 6 once; ties go to the longer: 6 (E E S),
    /// then 4 and 5 (length 2 each) by merge order.
    #[test]
    fn merges_and_macros_match_the_hand_worked_sequence() {
        let seqs = vec![vec![E_, E_, E_, S_], vec![E_, E_, S_]];
        let e = encode(&seqs, 3, 3, &mut |_| Ok(())).unwrap();
        assert_eq!(e.merges, vec![(E_, E_), (E_, S_), (4, S_)]);
        assert_eq!(e.tokens, vec![(6, 1), (4, 1), (5, 1)]);
        assert_eq!(
            e.macros,
            vec![vec![East, East, South], vec![East, East], vec![East, South]]
        );
        // k = 1 keeps the first.
        let one = encode(&seqs, 3, 1, &mut |_| Ok(())).unwrap();
        assert_eq!(one.macros, vec![vec![East, East, South]]);
    }

    /// By hand: N N N → (N,N) counted twice (overlapping), merged left to right: 4 N.
    /// A second merge: (4, N) → 5 = N N N, absorbing token 4 (count 0, no macro).
    #[test]
    fn overlaps_count_merges_do_not_and_absorbed_tokens_are_no_macros() {
        let seqs = vec![vec![N_, N_, N_], vec![W_]];
        let e = encode(&seqs, 2, 5, &mut |_| Ok(())).unwrap();
        assert_eq!(e.merges, vec![(N_, N_), (4, N_)]);
        assert_eq!(e.tokens, vec![(5, 1)]);
        assert_eq!(e.macros, vec![vec![North, North, North]]);
    }

    #[test]
    fn more_merges_than_the_data_allow_are_refused_naming_the_key() {
        let seqs = vec![vec![E_, S_]];
        let e = encode(&seqs, 2, 1, &mut |_| Ok(()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bpe.merges") && e.contains("after 1 merges"),
            "{e}"
        );
        assert!(encode(&seqs, 0, 1, &mut |_| Ok(())).is_err());
        assert!(encode(&seqs, 1, 0, &mut |_| Ok(())).is_err());
        // The work is charged before the merges, and a refusal stops them.
        let mut got = 0;
        encode(&seqs, 1, 1, &mut |u| {
            got += u;
            Ok(())
        })
        .unwrap();
        assert_eq!(got, work(2, 1));
        assert!(encode(&seqs, 1, 1, &mut |_| Err(Error::InvalidRequest(
            "over".into()
        )))
        .is_err());
    }

    /// By hand, on the corridor 0..5 (G at 5): E E E E from 0 | E E from 3. One merge:
    /// (E,E) → token 4; encodings 4 4 | 4; the macro E E, count 3. Boundaries: at step
    /// 2 of the first demonstration (the second token), none in the second. Scores:
    /// the macro begins at 0, 2 and 3.
    #[test]
    fn the_build_gives_macros_boundaries_and_scores_by_hand() {
        use super::super::fixtures::{corridor, demo};
        let m = corridor();
        let demos = [
            demo(&[(0, East), (1, East), (2, East), (3, East)], 4),
            demo(&[(3, East), (4, East)], 5),
        ];
        let mut p = super::super::DiscoverParams::default();
        p.bpe.merges = 1;
        let got = build(&m, &demos, &p, 0, &mut |_| Ok(())).unwrap();
        assert!(got.subgoals.is_empty());
        assert_eq!(got.options, vec![OptionDef::open_loop(&m, &[East, East])]);
        assert_eq!(got.boundaries, Some(vec![vec![2], vec![]]));
        assert_eq!(got.score, vec![1.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
        assert_eq!(
            got.fit,
            Some(serde_json::json!({"merges": 1, "macros": [{"actions": "EE", "count": 3}]}))
        );
        // The macro starts everywhere but the destination.
        let o = &got.options[0];
        assert!((0..5).all(|s| o.can_start(StateId(s))) && !o.can_start(StateId(5)));
        // Bad parameters name their key.
        p.bpe.k = 0;
        let e = build(&m, &demos, &p, 0, &mut |_| Ok(()))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bpe.k"), "{e}");
    }

    /// Where the merges run out, `encode_upto` stops (N N N | W: two merges, not five),
    /// and with no pair at all it has no macro; `encode` refuses both.
    #[test]
    fn encode_upto_stops_where_no_pair_is_left() {
        let seqs = vec![vec![N_, N_, N_], vec![W_]];
        let e = encode_upto(&seqs, 5, 4, &mut |_| Ok(())).unwrap();
        assert_eq!(e.merges, vec![(N_, N_), (4, N_)]);
        assert_eq!(e.macros, vec![vec![North, North, North]]);
        assert_eq!(e.report()["merges"], 2);
        assert!(check_merges(Some(&e.report()), 5).is_err());
        assert!(check_merges(Some(&e.report()), 2).is_ok());
        assert!(encode(&seqs, 5, 4, &mut |_| Ok(())).is_err());
        let single = vec![vec![E_], vec![S_]];
        let e = encode_upto(&single, 3, 4, &mut |_| Ok(())).unwrap();
        assert!(e.merges.is_empty() && e.macros.is_empty());
        assert!(encode(&single, 3, 4, &mut |_| Ok(())).is_err());
    }

    /// A corridor 0 1 2 G(3), a wall above: from 0, N E N E E E stays at 0 (wall),
    /// moves to 1, stays (wall), moves to 2, reaches 3 and stops with one action left.
    #[test]
    fn a_macro_stays_at_a_wall_and_stops_at_the_destination() {
        let m = Mdp::new(
            &Grid::from_ascii("...G\n####").unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let path = execute(&m, StateId(0), &[North, East, North, East, East, East]);
        let ids: Vec<u32> = path.iter().map(|s| s.0).collect();
        assert_eq!(ids, vec![0, 0, 1, 1, 2, 3]);
        // Spelled from the merges, as the macro the agents would run.
        assert_eq!(
            spell(&[(N_, E_), (4, 4)], 5),
            vec![North, East, North, East]
        );
    }
}
