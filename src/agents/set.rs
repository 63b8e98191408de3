//! Option sets (§4.1): which options an agent may choose from.
//!
//! The paper compares A (the four primitive actions), H (options to the hand-made
//! subgoals, the hallways), L (options to the subgoals learned from demonstrations) and
//! the unions A∪H, A∪L; this module adds R (options to random subgoals), A∪R, custom
//! sets and (builds with the `discover` feature) the sets of the discovery methods of
//! `crate::discover`: V (visit frequency), DD (diverse density), B (betweenness),
//! E (eigenoptions), C (covering options), each alone and with the primitives (A+V, …).
//! [`SETS`] lists every built-in set once: the paper's and the baselines' rows here,
//! then two per row of [`crate::discover::METHODS`]. A primitive action is the option
//! that runs one step: β = 1 everywhere, it can start in every state.
//!
//! Option indices within a set: the four primitives first (0 N, 1 S, 2 E, 3 W) when the
//! set has them, then one option per subgoal, in the order the subgoals are listed (for
//! L: the learner's order, duplicates removed).

use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::Initiation;

/// The most options one set may hold, primitives included. The learning loop keeps the
/// tied maxima of a Q row in one 64-bit mask.
pub const MAX_OPTIONS: usize = 64;

pub use crate::discover::Method;
use crate::discover::METHODS;

/// One built-in option set, as [`SETS`] lists it.
#[derive(Clone, Copy, Debug)]
pub struct SetRow {
    /// The name requests use (and the page's links).
    pub name: &'static str,
    /// One line on the set.
    pub help: &'static str,
    /// Whether the four primitive actions are in the set.
    pub primitives: bool,
    /// Where its subgoals come from.
    pub source: Source,
}

/// Where a built-in set's subgoals come from (a custom set's are its own).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    None,
    Hand,
    Learned,
    Random,
    Method(Method),
}

/// The paper's sets and the baselines R, A+R; the discovery methods' follow them.
const BASE: [SetRow; 7] = [
    SetRow {
        name: "A",
        help: "The four primitive actions only (§4.2).",
        primitives: true,
        source: Source::None,
    },
    SetRow {
        name: "H",
        help: "The options of the hand-made subgoals H only (§4.2).",
        primitives: false,
        source: Source::Hand,
    },
    SetRow {
        name: "L",
        help: "The options of the subgoals learned from the repetition's demonstrations only (§3).",
        primitives: false,
        source: Source::Learned,
    },
    SetRow {
        name: "R",
        help:
            "The options of random_subgoals random states only, drawn afresh in every repetition.",
        primitives: false,
        source: Source::Random,
    },
    SetRow {
        name: "A+H",
        help: "The primitives and the options of H (§4.2).",
        primitives: true,
        source: Source::Hand,
    },
    SetRow {
        name: "A+L",
        help: "The primitives and the learned options (§4.2).",
        primitives: true,
        source: Source::Learned,
    },
    SetRow {
        name: "A+R",
        help: "The primitives and the random options.",
        primitives: true,
        source: Source::Random,
    },
];

/// How many built-in sets this build has: [`BASE`], then two per discovery method
/// (its set and its union with A) in builds with the `discover` feature.
const N_SETS: usize = BASE.len()
    + if cfg!(feature = "discover") {
        2 * METHODS.len()
    } else {
        0
    };

/// [`BASE`], then each method's set and its union with A, in [`METHODS`]' order.
const ALL: [SetRow; N_SETS] = {
    let mut out = [BASE[0]; N_SETS];
    let mut i = 0;
    while i < N_SETS {
        out[i] = if i < BASE.len() {
            BASE[i]
        } else {
            let m = (i - BASE.len()) / 2;
            let row = &METHODS[m];
            let union = (i - BASE.len()) % 2 == 1;
            SetRow {
                name: if union { row.union } else { row.set },
                help: if union { row.union_help } else { row.set_help },
                primitives: union,
                source: Source::Method(Method::at(m)),
            }
        };
        i += 1;
    }
    out
};

/// Every built-in option set, in the order requests, the schema and the page list
/// them: A, H, L, R, A+H, A+L, A+R, then V, A+V, DD, A+DD, B, A+B, E, A+E, C, A+C, EX,
/// A+EX, BC, A+BC, DDO, A+DDO, CP, A+CP, BPE, A+BPE (the discovery methods' sets, [`crate::discover::METHODS`], in builds with `discover`).
pub const SETS: &[SetRow] = &ALL;

/// [`SETS`] as the schema's choices: (name, help).
pub const SET_CHOICES: &[(&str, &str)] = &{
    let mut out = [("", ""); N_SETS];
    let mut i = 0;
    while i < N_SETS {
        out[i] = (ALL[i].name, ALL[i].help);
        i += 1;
    }
    out
};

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
    /// A custom set's initiation sets, one per subgoal (empty: each option starts
    /// anywhere in its policy's domain; see `Tables::with_initiation`).
    pub initiation: Vec<Initiation>,
}

impl SetSpec {
    /// One of the built-in sets ([`SETS`]).
    pub fn named(name: &str) -> Result<SetSpec> {
        let Some(row) = rows().iter().find(|r| r.name == name) else {
            return Err(Error::InvalidRequest(format!(
                "unknown option set {name:?}: use one of {} or a custom set {{\"name\", \"primitives\", \"subgoals\"}}",
                known_names()
            )));
        };
        Ok(SetSpec {
            name: name.to_string(),
            primitives: row.primitives,
            subgoals: match row.source {
                Source::None => Subgoals::None,
                Source::Hand => Subgoals::Hand,
                Source::Learned => Subgoals::Learned,
                Source::Random => Subgoals::Random,
                Source::Method(m) => Subgoals::Discovered(m),
            },
            initiation: Vec::new(),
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
        if rows().iter().any(|r| r.name == name) {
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
            initiation: Vec::new(),
        })
    }

    /// The custom set with an initiation set per subgoal (states of `mdp`), in the
    /// subgoals' order; whether each lies in its option's policy domain is checked
    /// where the options are built.
    pub fn with_initiation(mut self, initiation: Vec<Initiation>, mdp: &Mdp) -> Result<SetSpec> {
        let Subgoals::Custom(goals) = &self.subgoals else {
            return Err(Error::InvalidRequest(format!(
                "option set {:?}: only a custom set takes initiation sets",
                self.name
            )));
        };
        if initiation.len() != goals.len() {
            return Err(Error::InvalidRequest(format!(
                "option set {:?} gives {} initiation sets for {} subgoals: give one per subgoal",
                self.name,
                initiation.len(),
                goals.len()
            )));
        }
        for i in &initiation {
            if let Initiation::States(v) = i {
                for s in v {
                    mdp.check_state(s.0 as i64)?;
                }
            }
        }
        self.initiation = initiation;
        Ok(self)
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

/// The set names a request may use in this build, for error messages.
fn known_names() -> String {
    rows().iter().map(|r| r.name).collect::<Vec<_>>().join(", ")
}

/// [`SETS`] for a search: through `black_box`, a loop over the table rather than one
/// unrolled per row (the page's module is small that way).
fn rows() -> &'static [SetRow] {
    std::hint::black_box(SETS)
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
        // The names and their order are the page's links: never change them.
        let names: Vec<&str> = SETS.iter().map(|r| r.name).collect();
        let all = [
            "A", "H", "L", "R", "A+H", "A+L", "A+R", "V", "A+V", "DD", "A+DD", "B", "A+B", "E",
            "A+E", "C", "A+C", "EX", "A+EX", "BC", "A+BC", "DDO", "A+DDO", "CP", "A+CP", "BPE",
            "A+BPE",
        ];
        // (A build without `discover` has the first seven.)
        let n = if cfg!(feature = "discover") { 27 } else { 7 };
        assert_eq!(names, all[..n]);
        for r in SETS {
            let s = SetSpec::named(r.name).unwrap();
            assert_eq!(s.name, r.name);
            // A set with the primitives is named A or A+X, X being the same set without.
            assert_eq!(s.primitives, r.name == "A" || r.name.starts_with("A+"));
            if let Some(x) = r.name.strip_prefix("A+") {
                assert_eq!(SetSpec::named(x).unwrap().subgoals, s.subgoals);
            }
        }
        assert!(SetSpec::named("A+L").unwrap().primitives);
        assert!(!SetSpec::named("L").unwrap().primitives);
        assert!(SetSpec::named("A+A").is_err());
        assert!(SetSpec::named("A+A+V").is_err());
        let e = SetSpec::named("X").unwrap_err().message();
        assert!(e.contains("use one of A, H, L, R, A+H, A+L, A+R"), "{e}");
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
