//! Option sets (§4.1): which options an agent may choose from.
//!
//! The paper compares A (the four primitive actions), H (options to the hand-made
//! subgoals, the hallways), L (options to the subgoals learned from demonstrations) and
//! the unions A∪H, A∪L; this module adds R (options to random subgoals), A∪R, custom
//! sets and (builds with the `discover` feature) the sets of the discovery methods of
//! `crate::discover`: V (visit frequency), DD (diverse density), B (betweenness),
//! E (eigenoptions), C (covering options), each alone and with the primitives (A+V, …). A primitive action is the option that runs one step: β = 1 everywhere, it can
//! start in every state.
//!
//! Option indices within a set: the four primitives first (0 N, 1 S, 2 E, 3 W) when the
//! set has them, then one option per subgoal, in the order the subgoals are listed (for
//! L: the learner's order, duplicates removed).

use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};

/// The most options one set may hold, primitives included. The learning loop keeps the
/// tied maxima of a Q row in one 64-bit mask.
pub const MAX_OPTIONS: usize = 64;

/// The names of the built-in sets, as they appear in requests.
pub const SET_NAMES: [&str; 7] = ["A", "H", "L", "R", "A+H", "A+L", "A+R"];

/// The names of the discovery methods' sets ([`Method`]), as requests name them; only
/// in builds with the `discover` feature (every build but a bare `--no-default-features`).
pub const DISCOVERED_SET_NAMES: [&str; 10] =
    ["V", "A+V", "DD", "A+DD", "B", "A+B", "E", "A+E", "C", "A+C"];

/// An option-discovery method of `crate::discover` behind a set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// V: the most visited states of the repetition's demonstrations.
    Visits,
    /// DD: diverse density over the repetition's demonstrations and random walks.
    DiverseDensity,
    /// B: local maxima of betweenness (the same in every repetition).
    Betweenness,
    /// E: eigenoptions (not subgoal options; the same in every repetition).
    Eigen,
    /// C: covering options (the same in every repetition).
    Covering,
}

impl Method {
    /// Whether the method reads the repetition's demonstrations (so its options are
    /// rebuilt in each repetition).
    pub fn per_repetition(self) -> bool {
        matches!(self, Method::Visits | Method::DiverseDensity)
    }
}

/// Where a set's subgoals come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Subgoals {
    /// No subgoal options (the set is A).
    None,
    /// The world's hand-made subgoals (the hallways of the four rooms).
    Hand,
    /// The subgoals learned from each repetition's demonstrations.
    Learned,
    /// Random subgoals, drawn afresh in each repetition.
    Random,
    /// A fixed list.
    Custom(Vec<StateId>),
    /// The options a discovery method finds.
    Discovered(Method),
}

/// An option set as a request names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SetSpec {
    /// The name results are reported under; it also labels the agent's random stream.
    pub name: String,
    /// Whether the four primitive actions are in the set.
    pub primitives: bool,
    pub subgoals: Subgoals,
}

impl SetSpec {
    /// One of the built-in sets ([`SET_NAMES`]).
    pub fn named(name: &str) -> Result<SetSpec> {
        let (primitives, subgoals) = match name {
            "A" => (true, Subgoals::None),
            "H" => (false, Subgoals::Hand),
            "L" => (false, Subgoals::Learned),
            "R" => (false, Subgoals::Random),
            "A+H" => (true, Subgoals::Hand),
            "A+L" => (true, Subgoals::Learned),
            "A+R" => (true, Subgoals::Random),
            _ => match discovered(name) {
                Some(m) => (name.starts_with("A+"), Subgoals::Discovered(m)),
                None => {
                    return Err(Error::InvalidRequest(format!(
                        "unknown option set {name:?}: use one of {} or a custom set {{\"name\", \"primitives\", \"subgoals\"}}",
                        known_names()
                    )))
                }
            },
        };
        Ok(SetSpec {
            name: name.to_string(),
            primitives,
            subgoals,
        })
    }

    /// A custom set. Its subgoals must be states of `mdp` (checked by the caller when
    /// it converts cells to states), distinct, and the set must not be empty.
    pub fn custom(
        name: &str,
        primitives: bool,
        subgoals: Vec<StateId>,
        mdp: &Mdp,
    ) -> Result<SetSpec> {
        if name.is_empty() || name.len() > 64 {
            return Err(Error::InvalidRequest(
                "a custom option set needs a name of 1 to 64 bytes".into(),
            ));
        }
        if SET_NAMES.contains(&name)
            || (cfg!(feature = "discover") && DISCOVERED_SET_NAMES.contains(&name))
        {
            return Err(Error::InvalidRequest(format!(
                "custom option set name {name:?} is taken by a built-in set; pick another"
            )));
        }
        if !primitives && subgoals.is_empty() {
            return Err(Error::InvalidRequest(format!(
                "option set {name:?} is empty: give subgoals or set \"primitives\": true"
            )));
        }
        if subgoals.len() + 4 > MAX_OPTIONS {
            return Err(Error::InvalidRequest(format!(
                "option set {name:?} has {} subgoals; the limit is {}",
                subgoals.len(),
                MAX_OPTIONS - 4
            )));
        }
        for (i, g) in subgoals.iter().enumerate() {
            mdp.check_state(g.0 as i64)?;
            if subgoals[..i].contains(g) {
                return Err(Error::InvalidRequest(format!(
                    "option set {name:?} lists subgoal {} twice",
                    mdp.coord(*g)
                )));
            }
        }
        Ok(SetSpec {
            name: name.to_string(),
            primitives,
            subgoals: Subgoals::Custom(subgoals),
        })
    }

    /// Whether the set's subgoals are drawn per repetition (L, R), so its options must
    /// be rebuilt each time.
    pub fn varies(&self) -> bool {
        match self.subgoals {
            Subgoals::Learned | Subgoals::Random => true,
            Subgoals::Discovered(m) => m.per_repetition(),
            _ => false,
        }
    }

    /// The label of the set's random stream: FNV-1a of its name. Two sets with the same
    /// name would share a stream, which is why names must be unique in an experiment.
    pub fn stream_label(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.name.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h
    }
}

/// The method of a discovered set's name, in builds with the `discover` feature.
fn discovered(name: &str) -> Option<Method> {
    if !cfg!(feature = "discover") {
        return None;
    }
    Some(match name.strip_prefix("A+").unwrap_or(name) {
        "V" => Method::Visits,
        "DD" => Method::DiverseDensity,
        "B" => Method::Betweenness,
        "E" => Method::Eigen,
        "C" => Method::Covering,
        _ => return None,
    })
}

/// The set names a request may use in this build, for error messages.
fn known_names() -> String {
    let mut names = SET_NAMES.to_vec();
    if cfg!(feature = "discover") {
        names.extend(DISCOVERED_SET_NAMES);
    }
    names.join(", ")
}

/// Checks a list of sets: not empty, at most 16, names unique, H only where the world
/// has hand-made subgoals.
pub fn check_sets(sets: &[SetSpec], n_hand: usize) -> Result<()> {
    if sets.is_empty() {
        return Err(Error::InvalidRequest(format!(
            "the list of option sets is empty: name at least one of {}",
            known_names()
        )));
    }
    if sets.len() > 16 {
        return Err(Error::InvalidRequest(format!(
            "{} option sets requested; the limit is 16",
            sets.len()
        )));
    }
    for (i, s) in sets.iter().enumerate() {
        if sets[..i].iter().any(|t| t.name == s.name) {
            return Err(Error::InvalidRequest(format!(
                "option set {:?} is listed twice",
                s.name
            )));
        }
        if s.subgoals == Subgoals::Hand && n_hand == 0 && !s.primitives {
            return Err(Error::InvalidRequest(format!(
                "option set {:?} is empty: this world has no hand-made subgoals; give \"subgoals\": [[row, col], …]",
                s.name
            )));
        }
    }
    Ok(())
}

/// `k` distinct random subgoals among `candidates` (all of them if there are fewer),
/// in the order drawn: a partial Fisher–Yates shuffle on a copy.
pub fn random_subgoals(
    candidates: &[StateId],
    k: usize,
    rng: &mut crate::rng::Rng,
) -> Vec<StateId> {
    rng.sample(candidates.to_vec(), k)
}

/// The subgoals in first-seen order, duplicates dropped.
pub fn dedup_subgoals(list: &[StateId]) -> Vec<StateId> {
    let mut out: Vec<StateId> = Vec::with_capacity(list.len());
    for &g in list {
        if !out.contains(&g) {
            out.push(g);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn built_in_names_resolve_and_unknown_names_are_refused() {
        for n in SET_NAMES {
            assert_eq!(SetSpec::named(n).unwrap().name, n);
        }
        assert!(SetSpec::named("A+A").is_err());
        assert!(SetSpec::named("A+L").unwrap().primitives);
        assert!(!SetSpec::named("L").unwrap().primitives);
        for n in DISCOVERED_SET_NAMES {
            let s = SetSpec::named(n).unwrap();
            assert_eq!(s.primitives, n.starts_with("A+"));
            assert!(matches!(s.subgoals, Subgoals::Discovered(_)));
        }
        assert!(SetSpec::named("A+A+V").is_err());
    }

    #[test]
    fn random_subgoals_are_distinct_members_of_the_pool() {
        let pool: Vec<StateId> = (0..30).map(StateId).collect();
        let mut rng = Rng::new(1);
        let g = random_subgoals(&pool, 8, &mut rng);
        assert_eq!(g.len(), 8);
        assert_eq!(dedup_subgoals(&g), g);
        assert_eq!(random_subgoals(&pool[..3], 8, &mut rng).len(), 3);
    }

    #[test]
    fn empty_and_duplicate_set_lists_are_refused() {
        assert!(check_sets(&[], 4).is_err());
        let a = SetSpec::named("A").unwrap();
        assert!(check_sets(&[a.clone(), a.clone()], 4).is_err());
        assert!(check_sets(&[SetSpec::named("H").unwrap()], 0).is_err());
        assert!(check_sets(&[a], 0).is_ok());
    }
}
