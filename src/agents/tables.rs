//! An option set compiled into flat arrays for the learning loop.
//!
//! Everything the loop reads per primitive step is a short contiguous slice of a small
//! array (four rooms with A∪L: under 10 KB in all, so L1-resident). The set itself, in
//! the plain form the other encodings are derived from:
//!
//! - Rows have a stride W = O rounded up to a multiple of 4, so a row's maximum is a
//!   fixed, unrolled tree of 4-wide maxima.
//! - `act[s·W + o]`: the action option `o` takes in `s` (u8), or [`NO_ACTION`] where it
//!   cannot run. Primitives take their own action everywhere.
//! - `q_init[s·W + o]`: 0 where `o` can run in `s` (its policy has an action there and
//!   `s` is not the destination), −∞ elsewhere (padding, states outside the policy's
//!   domain, the destination). Q starts as this copy; the −∞ entries are never updated
//!   (no update targets an option where it cannot run). Where every option's
//!   initiation set is its policy's domain (every set but those given initiation sets
//!   of their own, [`Tables::with_initiation`]) these are exactly the slots where the
//!   option can start, so the max of a row is the max over the available options with
//!   no list to walk.
//! - `init`: whether some option's initiation set I is smaller than its policy's
//!   domain. Then Q is kept on the whole domain (intra-option updates reach states
//!   outside I) and `avail_bits[s]` has bit o where o can start in s: the loops mask
//!   the row with it wherever a maximum or the tied maxima are taken (`masked_max`).
//! - `avail[avail_off[s]..avail_off[s+1]]`: the options that can start in `s` (in I,
//!   not the destination).
//! - `intra[intra_off[4s+a]..intra_off[4s+a+1]]`: the options whose policy takes `a`
//!   in `s`, i.e. exactly those an intra-option update of the step (s, a, s′) touches.
//!   The primitive `a` is in that list once, so it is updated once per step.
//! - `stay[s·W + o]`: 1 where option `o` continues on arriving in `s` (β_o(s) = 0):
//!   subgoal options inside their initiation set; never a primitive, never at the
//!   destination. The intra-option target is then a select on one byte.
//! - the MDP's successor table and enter-rewards, copied so the loop owns its data.
//! - `seq[seq_off[o]..seq_off[o+1]]`: the actions of option `o` when it is an open-loop
//!   macro ([`OptionDef::sequence`]), empty for every other option (and `seq_off` empty
//!   for a set without macros). A macro's `act` is [`NO_ACTION`] everywhere, so no
//!   intra-option list holds it and it never `stay`s: its `q_init` and `avail` come
//!   from where it can start (every state but the destination, as its `policy` marks),
//!   and the one loop that runs such sets (`fast/macros.rs`) takes its k-th action at
//!   its k-th step.
//!
//! Derived from these for the fast loops (`fast/encodings.rs`, which says what each
//! holds and who reads it): `act_wide` and `stay_wide` (64-bit lanes), `agree8` and
//! `stay8` (bit masks for rows of 8), `succ` (the successor per state, option and noise
//! slot, for A alone and up to four options without the primitives) and `dir_cut` (the
//! noise sampler as integer cuts on the random bits).
//!
//! Building costs O(S·O).

use crate::error::{Error, Result};
use crate::mdp::start_states;
use crate::mdp::{Mdp, StateId};
use crate::options::{Initiation, OptionDef, NO_ACTION};

use super::fast::encodings::{direction_cuts, lane_words, masks8, successors};
use super::set::MAX_OPTIONS;

/// The kernel sets the learning loop over a compiled set runs on, and the variable
/// that forces one (the loops and kernels are private to `agents`; this is their one
/// public name, for the command line's start-up check and the benchmarks).
pub use super::lanes::{Kernels, KERNELS_ENV};

/// The compiled option set over one MDP.
#[derive(Clone, Debug)]
pub struct Tables {
    pub(crate) n_states: usize,
    /// Number of options O, primitives included.
    pub(crate) n_opt: usize,
    /// 4 when the primitives are options 0..4, else 0.
    pub(crate) n_prim: usize,
    /// Row stride W of `act` and Q: `n_opt` rounded up to a multiple of 4.
    pub(crate) stride: usize,
    pub(crate) act: Vec<u8>,
    pub(crate) q_init: Vec<f64>,
    pub(crate) stay: Vec<u8>,
    /// `act` and `stay` widened to one u64 per entry, for the row kernels, which compare
    /// and select 64-bit lanes (`encodings::lane_words`).
    pub(crate) act_wide: Vec<u64>,
    pub(crate) stay_wide: Vec<u64>,
    /// For rows of 8 (empty otherwise), the masks the kernels of rows of 8 read instead
    /// of the act and stay rows (`intra_row8_masks` of the kernel sets where
    /// `KernelSet::ROWS8`: AVX2, AVX-512): `agree8[4s + a]` has bit o where option o
    /// takes move a in s, `stay8[s]` bit o where o continues in s (`encodings::masks8`).
    /// (Rust 1.89 made the AVX-512 intrinsics stable, hence the crate's `rust-version`.)
    pub(crate) agree8: Vec<u8>,
    pub(crate) stay8: Vec<u8>,
    pub(crate) avail_off: Vec<u32>,
    pub(crate) avail: Vec<u16>,
    /// Whether some option's initiation set is smaller than its policy's domain: then
    /// the loops take maxima and ties over `avail_bits` only.
    pub(crate) init: bool,
    /// Per state, bit o where option o can start (empty unless `init`).
    pub(crate) avail_bits: Vec<u64>,
    pub(crate) intra_off: Vec<u32>,
    pub(crate) intra: Vec<u16>,
    pub(crate) next: Vec<[u32; 4]>,
    /// For the set A alone and for sets of at most four options without the
    /// primitives (H, L or R alone; empty for every other set, and above 2¹⁶ states):
    /// `succ[(4s + o)·4 + slot]`, the state the step goes to when option `o` (the move
    /// `o`, for A) runs in `s` and the noise gives `noise_slot` `slot`; `s` where `o`
    /// cannot run (`encodings::successors`). One load takes the step from s to s′, where
    /// `next[s][direction(a, x)]` first needs the option's action and then selects the
    /// direction. Sets mixing primitives and options have none: for them it measured
    /// slower (A∪L natively; `docs/perf-history.md`).
    pub(crate) succ: Vec<u16>,
    pub(crate) reward: Vec<f64>,
    pub(crate) dest: u32,
    pub(crate) p_intended: f64,
    /// `[keep, k1, k2]`: for the bits `x` of a unit float u, u < p ⟺ x < keep, and the
    /// index k of the unintended direction is (x ≥ k1) + (x ≥ k2)
    /// (`encodings::direction_cuts`).
    pub(crate) dir_cut: [u64; 3],
    pub(crate) gamma: f64,
    pub(crate) starts: Vec<u32>,
    /// The subgoals of the subgoal options, in option order.
    subgoals: Vec<StateId>,
    /// Per option after the primitives: its subgoal, None for an option without one.
    targets: Vec<Option<StateId>>,
    /// The macros' actions (u8, 0..4), option `o`'s at `seq_off[o]..seq_off[o + 1]`;
    /// both empty for a set without macros.
    pub(crate) seq: Vec<u8>,
    pub(crate) seq_off: Vec<u32>,
}

impl Tables {
    /// Compiles the set {primitives if `primitives`} ∪ `options`, each option's
    /// initiation set its policy's domain.
    pub fn new(mdp: &Mdp, primitives: bool, options: &[OptionDef]) -> Result<Tables> {
        Self::with_initiation(mdp, primitives, options, &[])
    }

    /// Compiles the set {primitives if `primitives`} ∪ `options`, option i starting
    /// only in `initiation[i]` (its policy's domain where that is
    /// [`Initiation::Domain`], and for every option when `initiation` is empty). An
    /// initiation set must lie in its policy's domain ([`Initiation::check`]).
    pub fn with_initiation(
        mdp: &Mdp,
        primitives: bool,
        options: &[OptionDef],
        initiation: &[Initiation],
    ) -> Result<Tables> {
        let n = mdp.n_states();
        let n_prim = if primitives { 4 } else { 0 };
        let n_opt = n_prim + options.len();
        if n_opt == 0 {
            return Err(Error::InvalidRequest(
                "the option set is empty: it has neither primitives nor subgoal options".into(),
            ));
        }
        if n_opt > MAX_OPTIONS {
            return Err(Error::InvalidRequest(format!(
                "the option set has {n_opt} options; the limit is {MAX_OPTIONS}"
            )));
        }
        for o in options {
            if o.policy.len() != n {
                return Err(Error::InvalidRequest(format!(
                    "an option's policy covers {} states but the MDP has {n}",
                    o.policy.len()
                )));
            }
        }
        if !initiation.is_empty() && initiation.len() != options.len() {
            return Err(Error::InvalidRequest(format!(
                "{} initiation sets for {} options: give one per option or none",
                initiation.len(),
                options.len()
            )));
        }
        for (i, (o, init)) in options.iter().zip(initiation).enumerate() {
            init.check(mdp, o)
                .map_err(|e| Error::InvalidRequest(format!("option {i}: {}", e.message())))?;
        }
        let stride = n_opt.div_ceil(4) * 4;
        let mut act = vec![NO_ACTION; n * stride];
        for s in 0..n {
            let row = &mut act[s * stride..s * stride + n_opt];
            for (o, slot) in row.iter_mut().enumerate().take(n_prim) {
                *slot = o as u8;
            }
            for (i, opt) in options.iter().enumerate() {
                let a = opt.policy[s];
                row[n_prim + i] = if a < 4 && !opt.is_macro() {
                    a
                } else {
                    NO_ACTION
                };
            }
        }
        let macros = cfg!(feature = "discover") && options.iter().any(OptionDef::is_macro);
        let (mut seq, mut seq_off) = (Vec::new(), Vec::new());
        if macros {
            seq_off.extend(std::iter::repeat_n(0, n_prim + 1));
            for o in options {
                seq.extend(o.sequence.iter().map(|a| a.idx() as u8));
                seq_off.push(seq.len() as u32);
            }
        }
        let dest = mdp.destination().0;
        let stay: Vec<u8> = (0..n * stride)
            .map(|i| (i % stride >= n_prim && act[i] != NO_ACTION) as u8)
            .collect();
        let mut avail_off = Vec::with_capacity(n + 1);
        let mut avail = Vec::new();
        let mut intra_off = Vec::with_capacity(4 * n + 1);
        let mut intra = Vec::new();
        avail_off.push(0);
        intra_off.push(0);
        let mut q_init = vec![f64::NEG_INFINITY; n * stride];
        // Whether option o (after the primitives: `options[o - n_prim]`) starts in s,
        // given that its policy has an action there.
        let starts_in = |s: usize, o: usize| {
            o < n_prim
                || initiation
                    .get(o - n_prim)
                    .is_none_or(|i| i.contains(StateId(s as u32)))
        };
        let init = initiation
            .iter()
            .zip(options)
            .any(|(i, o)| !i.is_domain(mdp, o));
        let mut avail_bits = if init { vec![0u64; n] } else { Vec::new() };
        // Where option o can run: where its policy has an action (a macro: where its
        // policy marks it can start).
        let runs = |s: usize, o: usize| {
            act[s * stride + o] != NO_ACTION
                || (o >= n_prim
                    && options[o - n_prim].is_macro()
                    && options[o - n_prim].policy[s] < 4)
        };
        if init && macros {
            return Err(Error::InvalidRequest(
                "a set with open-loop macros takes no initiation sets of its own (a macro starts wherever its policy marks it can)".into(),
            ));
        }
        for s in 0..n {
            let row = &act[s * stride..s * stride + n_opt];
            // Nothing is ever chosen at the terminal destination.
            if s as u32 != dest {
                for o in (0..n_opt).filter(|&o| runs(s, o)) {
                    q_init[s * stride + o] = 0.0;
                    if starts_in(s, o) {
                        avail.push(o as u16);
                        if init {
                            avail_bits[s] |= 1 << o;
                        }
                    }
                }
            }
            avail_off.push(avail.len() as u32);
            for a in 0..4u8 {
                intra.extend((0..n_opt).filter(|&o| row[o] == a).map(|o| o as u16));
                intra_off.push(intra.len() as u32);
            }
        }
        let (starts, _) = start_states(mdp)?;
        let next = mdp.next();
        let succ = if n_opt <= 4 && (n_prim == 4 || n_prim == 0) && n <= 1 << 16 && !macros {
            successors(&act, stride, next)
        } else {
            Vec::new()
        };
        let (agree8, stay8) = if stride == 8 {
            masks8(&act, &stay)
        } else {
            (Vec::new(), Vec::new())
        };
        let (act_wide, stay_wide) = lane_words(&act, &stay);
        Ok(Tables {
            n_states: n,
            n_opt,
            n_prim,
            stride,
            agree8,
            stay8,
            act_wide,
            stay_wide,
            act,
            q_init,
            stay,
            avail_off,
            avail,
            init,
            avail_bits,
            intra_off,
            intra,
            next: next.to_vec(),
            succ,
            reward: mdp.enter_rewards().to_vec(),
            dest,
            p_intended: mdp.dynamics().p_intended,
            dir_cut: direction_cuts(mdp.dynamics().p_intended),
            gamma: mdp.gamma(),
            starts: starts.iter().map(|s| s.0).collect(),
            subgoals: options.iter().filter_map(|o| o.subgoal).collect(),
            targets: options.iter().map(|o| o.subgoal).collect(),
            seq,
            seq_off,
        })
    }

    /// Whether some option of the set is an open-loop macro. Only BPE (src/discover)
    /// makes macros, so without the `discover` feature (the page's first module) this is
    /// false at compile time and the macro paths are left out of the build.
    pub fn has_macros(&self) -> bool {
        cfg!(feature = "discover") && !self.seq_off.is_empty()
    }

    /// The actions of option `o` when it is an open-loop macro (indices 0..4); empty
    /// for every other option.
    pub fn macro_actions(&self, o: usize) -> &[u8] {
        if !self.has_macros() {
            return &[];
        }
        &self.seq[self.seq_off[o] as usize..self.seq_off[o + 1] as usize]
    }

    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of options, primitives included.
    pub fn n_options(&self) -> usize {
        self.n_opt
    }

    /// Whether options 0..4 are the primitives N, S, E, W.
    pub fn has_primitives(&self) -> bool {
        self.n_prim == 4
    }

    /// The subgoals of the subgoal options among options `n_prim..`, in option order
    /// (all of them, unless the set holds options without a subgoal).
    pub fn subgoals(&self) -> &[StateId] {
        &self.subgoals
    }

    /// Whether some option's initiation set is smaller than its policy's domain.
    pub fn has_initiation_sets(&self) -> bool {
        self.init
    }

    /// Whether option `o` can start in `s` (never at the destination).
    pub fn can_start(&self, s: StateId, o: usize) -> bool {
        self.available(s).contains(&(o as u16))
    }

    /// The options that can start in `s` as bits, for masking a row: all ones where
    /// every initiation set is its policy's domain (the row then holds −∞ wherever an
    /// option cannot start).
    pub(crate) fn avail_mask(&self, s: usize) -> u64 {
        if self.init {
            self.avail_bits[s]
        } else {
            !0
        }
    }

    /// The maximum of Q's row `row` of state `s` over the options that can start there
    /// (−∞ where none can).
    pub(crate) fn row_max(&self, s: usize, row: &[f64]) -> f64 {
        if self.init {
            super::fast::masked_max(row, self.avail_bits[s])
        } else {
            super::lanes::row_max(row)
        }
    }

    /// The options that can start in `s` (none at the destination).
    pub fn available(&self, s: StateId) -> &[u16] {
        &self.avail[self.avail_off[s.idx()] as usize..self.avail_off[s.idx() + 1] as usize]
    }

    /// The options whose policy takes action `a` in `s`.
    pub fn agreeing(&self, s: StateId, a: usize) -> &[u16] {
        let k = 4 * s.idx() + a;
        &self.intra[self.intra_off[k] as usize..self.intra_off[k + 1] as usize]
    }

    /// The action option `o` takes in `s`, or `None` where it cannot run (and for an
    /// open-loop macro, whose action depends on its step: [`Tables::macro_actions`]).
    pub fn action(&self, s: StateId, o: usize) -> Option<usize> {
        let a = self.act[s.idx() * self.stride + o];
        (a != NO_ACTION).then_some(a as usize)
    }

    /// β_o(s) ∈ {0, 1}: whether option `o` terminates on arriving in `s`. Primitives
    /// always do; subgoal options at their subgoal, the destination and wherever they
    /// cannot run. (An open-loop macro ends after its last action or at the
    /// destination, whatever the state: true here.)
    pub fn terminates(&self, s: StateId, o: usize) -> bool {
        o < self.n_prim || self.act[s.idx() * self.stride + o] == NO_ACTION
    }

    /// The states episodes start from (those that can reach the destination, minus it).
    pub fn starts(&self) -> &[u32] {
        &self.starts
    }

    /// A display name per option: N, S, E, W, then `→(r,c)` per subgoal option, `[EES]`
    /// (its actions) per open-loop macro and `o<i>` (its option index) for another
    /// option without a subgoal.
    pub fn option_names(&self, mdp: &Mdp) -> Vec<String> {
        let mut names: Vec<String> = ["N", "S", "E", "W"][..self.n_prim]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for (i, t) in self.targets.iter().enumerate() {
            let seq = self.macro_actions(self.n_prim + i);
            names.push(match t {
                Some(g) => format!("→{}", mdp.coord(*g)),
                None if !seq.is_empty() => {
                    let letters: String = seq
                        .iter()
                        .map(|&a| ['N', 'S', 'E', 'W'][a as usize])
                        .collect();
                    format!("[{letters}]")
                }
                None => format!("o{}", self.n_prim + i),
            });
        }
        names
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::fast::encodings::{noise_slot, unit_of};
    use crate::mdp::sample_direction;
    use crate::mdp::Action;

    fn pond_mdp() -> crate::mdp::Mdp {
        crate::mdp::Mdp::new(
            &crate::grid::Preset::FourRoomsPond.grid(None, 0).unwrap(),
            crate::mdp::Dynamics::default(),
        )
        .unwrap()
    }

    #[test]
    fn succ_is_where_each_move_goes_for_each_noise_slot_for_a_and_options_alone() {
        let mdp = pond_mdp();
        let t = Tables::new(&mdp, true, &[]).unwrap();
        let p = mdp.dynamics().p_intended;
        let cut = direction_cuts(p);
        // One unit float inside each slot's range of bits, through the demos' sampler.
        let xs = [0, cut[0], cut[1], cut[2]];
        for s in 0..mdp.n_states() {
            for a in Action::ALL {
                for (slot, &x) in xs.iter().enumerate() {
                    assert_eq!(noise_slot(&cut, x), slot);
                    let want = mdp.next()[s][sample_direction(a, unit_of(x), p)];
                    assert_eq!(t.succ[4 * (4 * s + a.idx()) + slot] as u32, want);
                }
            }
        }
        assert_eq!(t.succ.len(), 16 * mdp.n_states());
        let h: Vec<_> = crate::grid::FOUR_ROOMS_HALLWAYS
            .iter()
            .map(|&c| mdp.state_at(c).unwrap())
            .collect();
        let opts =
            crate::options::build_options(&mdp, &h, 50.0, crate::plan::PlanParams::default())
                .unwrap();
        // Mixed sets have none; the hallways alone (four options, no primitives) have
        // one per option, the option's own action's successors, and `s` where it
        // cannot run.
        assert!(Tables::new(&mdp, true, &opts).unwrap().succ.is_empty());
        let h = Tables::new(&mdp, false, &opts).unwrap();
        assert_eq!(h.succ.len(), 16 * mdp.n_states());
        for s in 0..mdp.n_states() {
            for (o, opt) in opts.iter().enumerate() {
                for (slot, &x) in xs.iter().enumerate() {
                    let want = match Action::from_index(opt.policy[s] as i64) {
                        Ok(a) if opt.policy[s] < 4 => {
                            mdp.next()[s][sample_direction(a, unit_of(x), p)]
                        }
                        _ => s as u32,
                    };
                    assert_eq!(h.succ[4 * (4 * s + o) + slot] as u32, want, "{s} {o}");
                }
            }
        }
    }

    /// The masks of rows of 8, from the options' policies directly: bit o of
    /// `agree8[4s + a]` where o takes move a in s (a primitive: o = a), bit o of
    /// `stay8[s]` where option o continues in s (it has a move there, as a primitive
    /// never does).
    #[test]
    fn the_masks_of_rows_of_8_say_which_options_take_each_move_and_continue() {
        let mdp = pond_mdp();
        let goals: Vec<_> = [(3, 6), (6, 2), (1, 1)]
            .iter()
            .map(|&(r, c)| mdp.state_at(crate::grid::Coord::new(r, c)).unwrap())
            .collect();
        let opts =
            crate::options::build_options(&mdp, &goals, 50.0, crate::plan::PlanParams::default())
                .unwrap();
        let t = Tables::new(&mdp, true, &opts).unwrap();
        assert_eq!(
            (t.stride, t.agree8.len(), t.stay8.len()),
            (8, 4 * mdp.n_states(), mdp.n_states())
        );
        for s in 0..mdp.n_states() {
            let mut stays = 0u8;
            for (i, opt) in opts.iter().enumerate() {
                stays |= ((opt.policy[s] < 4) as u8) << (4 + i);
            }
            assert_eq!(t.stay8[s], stays, "{s}");
            for a in 0..4u8 {
                let mut agree = 1u8 << a;
                for (i, opt) in opts.iter().enumerate() {
                    agree |= ((opt.policy[s] == a) as u8) << (4 + i);
                }
                assert_eq!(t.agree8[4 * s + a as usize], agree, "{s} {a}");
            }
        }
        // Other widths have none.
        let a = Tables::new(&mdp, true, &[]).unwrap();
        assert!(a.agree8.is_empty() && a.stay8.is_empty());
    }
}
