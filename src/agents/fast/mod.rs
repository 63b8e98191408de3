//! The fast learning loop: which variant runs for which option set, and what they
//! share.
//!
//! Every variant computes the same function, the rules of
//! [`qlearning`](super::qlearning), draw for draw and bit for bit (tested against
//! [`ReferenceAgent`](super::ReferenceAgent) for every variant and switch combination,
//! natively and under Node); they differ in what they know at compile time:
//!
//! | [`Loop`] | sets | file |
//! |---|---|---|
//! | `AAlone` | A alone (with `Tables::succ`, up to 2¹⁶ states) | `a_alone.rs` |
//! | `Succ` | up to four options without the primitives (H, L, R alone) | `general.rs` |
//! | `Rows4` | other sets of rows of 4 (above 2¹⁶ states) | `general.rs` |
//! | `Fixed8` | rows of 8 with the primitives and the default switches (A∪L, A∪H) | `fixed8.rs` |
//! | `Rows8`, `Rows12`, `Rows16` | other rows of 8, 12, 16: a branch-free pass per row | `general.rs` |
//! | `Any` | wider rows: the list of agreeing options | `general.rs` |
//! | `Macros` | every set holding an open-loop macro (`Tables::has_macros`) | `macros.rs` |
//!
//! A set where some option's initiation set is smaller than its policy's domain
//! (`Tables::init`, `Tables::with_initiation`) runs the same loops but the fixed one of
//! rows of 8 and the succ loop (it runs `Rows8`, `Rows4`), compiled once with `INIT` for
//! every row width and on the portable kernel set whatever the agent's
//! (`Agent::run_init`): Q is kept where the options run, and every
//! maximum, tie mask and availability test is masked with the options that can start
//! in the state (`Tables::avail_bits`, [`masked_max`]). The loops of other sets are
//! compiled as before, `INIT` false.
//!
//! Every loop is generic over a set of row kernels ([`KernelSet`], `lanes`) and is
//! compiled once per set of the build: [`Agent::run`], the one entry point, calls the
//! set the agent holds ([`Kernels`]: the best the CPU has unless told otherwise, see
//! `lanes/sets.rs`) through entry functions compiled with that set's
//! `#[target_feature]`s, into which the loops and kernels are inlined, so LLVM compiles
//! every instruction of the loop for those features (a function that is not inlined
//! would be compiled without them). Which set runs never changes a result: the
//! reference tests run every loop on every set the CPU has.
//!
//! Shared here: the ε-greedy choice on a row ([`choose`]) and the random bits behind a
//! unit float ([`bits`]). Q's 64-byte-aligned storage (`AlignedRows`) is in `agent.rs`
//! with the agent, the row kernels are in `lanes`, the tables' encodings in `tables`
//! and `encodings.rs`.
//!
//! Assumes the invariants `Tables::new` establishes: the loops index without bounds
//! checks (`at!`), each access re-checked by a debug assertion in tests.

use crate::agents::agent::{Agent, Episode};
use crate::agents::lanes::{KernelSet, Kernels, Portable};
use crate::agents::params::AgentParams;
use crate::agents::tables::Tables;
use crate::error::{Error, Result};
use crate::rng::Rng;

/// `$v[$i]` without the bounds check; debug builds assert that `$i` is in range. Every
/// use relies on the invariants of `Tables` (see each loop).
macro_rules! at {
    ($v:expr, $i:expr) => {{
        let i = $i;
        debug_assert!(i < $v.len());
        *unsafe { $v.get_unchecked(i) }
    }};
}

mod a_alone;
pub(crate) mod encodings;
mod fixed8;
mod general;
// Only BPE (src/discover) makes macros, so builds without `discover` (the page's first
// module) leave their loop out.
#[cfg(feature = "discover")]
mod macros;

/// The variants of the learning loop, by the kind of set and the switches
/// ([`Agent::loop_for`]); every one computes the same function, the rules of
/// [`qlearning`](super::qlearning).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Loop {
    /// The set A alone (`a_alone.rs`).
    AAlone,
    /// Up to four options without the primitives (`general.rs`, `run_impl::<SUCC>`).
    Succ,
    /// Rows of 4 otherwise (A or ≤ 4 options on worlds above 2¹⁶ states).
    Rows4,
    /// Rows of 8 with the primitives and the default switches (`fixed8.rs`).
    Fixed8,
    /// Rows of 8, 12, 16 otherwise (the branch-free intra-option pass).
    Rows8,
    Rows12,
    Rows16,
    /// Wider rows (the list of agreeing options).
    Any,
    /// Any set holding an open-loop macro (`macros.rs`), whatever its width and
    /// switches.
    Macros,
}

/// The 53 random bits behind [`Rng::unit`]: `unit()` is exactly `unit_of(bits(rng))`.
#[inline(always)]
pub(super) fn bits(rng: &mut Rng) -> u64 {
    rng.next_u64() >> 11
}

/// ε-greedy choice in a state `s` whose Q row is `row` with maximum `m` over the
/// options that can start in `s`, `avail` having their bits (all ones where every
/// option's initiation set is its policy's domain: the row holds −∞ where an option
/// cannot start). Returns an option index, or `n_opt + a` for the random primitive `a`
/// taken where no option can start. `eps_cut` is
/// [`unit_cut`](encodings::unit_cut)`(ε)`: the test u < ε on the unit float's bits.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(in crate::agents) fn choose(
    t: &Tables,
    np: usize,
    row: &[f64],
    m: f64,
    ties: Option<u64>,
    avail: u64,
    rng: &mut Rng,
    eps_cut: u64,
    s: usize,
) -> usize {
    // SAFETY: the portable set runs on every CPU of the architecture.
    unsafe { choose_in::<Portable>(t, np, row, m, ties, avail, rng, eps_cut, s) }
}

/// The maximum of `row` over the options whose bits `avail` has (−∞ if none): the
/// row's maximum for a set with initiation sets of their own (`Tables::init`), where Q
/// is kept outside them.
#[inline(always)]
pub(in crate::agents) fn masked_max(row: &[f64], avail: u64) -> f64 {
    let mut m = f64::NEG_INFINITY;
    for (o, &v) in row.iter().enumerate() {
        if avail >> o & 1 == 1 && v > m {
            m = v;
        }
    }
    m
}

/// [`choose`] with the kernel set `K` (the loops').
///
/// # Safety
/// The CPU has `K`'s features.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn choose_in<K: KernelSet>(
    t: &Tables,
    np: usize,
    row: &[f64],
    m: f64,
    ties: Option<u64>,
    avail: u64,
    rng: &mut Rng,
    eps_cut: u64,
    s: usize,
) -> usize {
    // (A set with the primitives has one available wherever a decision is made; `np`
    // is `t.n_prim`, known at compile time in the loops that fix it.)
    if ties.is_none() && np == 0 && m == f64::NEG_INFINITY {
        return t.n_opt + rng.below(4) as usize;
    }
    if bits(rng) < eps_cut {
        let avail = &t.avail[t.avail_off[s] as usize..t.avail_off[s + 1] as usize];
        return avail[rng.below(avail.len() as u32) as usize] as usize;
    }
    let mut mask = ties.unwrap_or_else(|| K::tie_mask(row, m)) & avail;
    if mask & (mask - 1) != 0 {
        // Tied maxima: the k-th lowest for a uniformly drawn k (from a table for rows
        // of up to 8 options: no loop whose length the branch predictor must guess).
        let k = rng.below(mask.count_ones());
        if mask < 256 {
            return KTH_BIT[mask as usize][k as usize] as usize;
        }
        for _ in 0..k {
            mask &= mask - 1;
        }
    }
    mask.trailing_zeros() as usize
}

/// `KTH_BIT[m][k]`: the position of the k-th lowest set bit of the byte m.
static KTH_BIT: [[u8; 8]; 256] = {
    let mut t = [[0u8; 8]; 256];
    let mut m = 0;
    while m < 256 {
        let (mut k, mut b) = (0, 0);
        while b < 8 {
            if m >> b & 1 == 1 {
                t[m][k] = b as u8;
                k += 1;
            }
            b += 1;
        }
        m += 1;
    }
    t
};

impl Agent<'_> {
    /// Whether the set A's own step runs: for sets of the four primitives alone (with
    /// their `Tables::succ`, which is built up to 2¹⁶ states).
    pub(super) fn runs_a_alone(t: &Tables) -> bool {
        t.n_prim == 4 && t.n_opt == 4 && t.stride == 4 && !t.succ.is_empty()
    }

    /// Whether the loop for rows of 8 with the primitives and the default switches
    /// fixed at compile time runs ([`Agent::run_fixed8`]).
    /// (Not for a set with initiation sets of their own, which runs the general loop
    /// of rows of 8.)
    fn runs_fixed8(t: &Tables, params: &AgentParams) -> bool {
        t.stride == 8 && t.n_prim == 4 && params.default_switches() && !t.init && !t.has_macros()
    }

    /// Whether the tied maxima of each row are kept (see `Agent::ties`): for the set A
    /// alone, where every step is a decision, and in the loop of rows of 8 with their
    /// kernels (`KernelSet::ROWS8`: the AVX2 and AVX-512 sets), which find them in the
    /// registers beside the maximum for a few instructions. Elsewhere the compare at a
    /// greedy decision is cheaper than keeping them up to date after every update.
    pub(in crate::agents) fn keeps_ties(t: &Tables, params: &AgentParams, k: Kernels) -> bool {
        Self::runs_a_alone(t) || (k.rows8() && Self::runs_fixed8(t, params))
    }

    /// The kernel set the agent's loops run on.
    pub fn kernels(&self) -> Kernels {
        self.kernels
    }

    /// The agent with its loops on the kernel set `k` instead of the process's choice
    /// (tests and benchmarks: every set computes the same results). Refused when this
    /// CPU cannot run `k`.
    pub fn with_kernels(mut self, k: Kernels) -> Result<Self> {
        if !k.available() {
            return Err(Error::InvalidRequest(format!(
                "this CPU cannot run the kernel set {} (it lacks {})",
                k.name(),
                k.missing().join(", ")
            )));
        }
        let (t, w) = (self.t, self.t.stride);
        self.ties = if Self::keeps_ties(t, &self.params, k) {
            (self.q.chunks_exact(w).zip(&self.best))
                .map(|(r, &m)| crate::agents::lanes::tie_mask(r, m))
                .collect()
        } else {
            Vec::new()
        };
        self.kernels = k;
        Ok(self)
    }

    /// The learning loop: see [`qlearning`](super::qlearning) for the rules it
    /// implements.
    /// Runs an episode from `start`, then calls `each` with it and, while that returns
    /// true, runs the next from a start drawn as [`Agent::episode`] draws it. Returns
    /// the last episode. (`each` is a trait object, so the loop is compiled once per
    /// kind of set, not once per caller.)
    pub(in crate::agents) fn run(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        if self.t.init {
            return self.run_init(start, each);
        }
        #[cfg(feature = "discover")]
        if self.t.has_macros() {
            return self.run_macros(start, each);
        }
        let k = self.kernels;
        // Checked where the agent got `k` (`Kernels::chosen`, `with_kernels`).
        debug_assert!(k.available(), "{k:?}");
        // SAFETY (each set): the agent's set is one this CPU runs (checked when the
        // agent took it), and the entry functions have its features.
        // The AVX-512 set's own loops are those of rows of 8; its other loops are the
        // AVX2 set's, compiled without AVX-512 (which made A and H about a cycle per step
        // slower on the development host, an AMD EPYC: `docs/perf-history.md`).
        #[cfg(target_arch = "x86_64")]
        match k {
            Kernels::Avx512 if self.t.stride == 8 => {
                return unsafe { entry::run_avx512(self, start, each) }
            }
            Kernels::Avx512 | Kernels::Avx2 => {
                return unsafe { entry::run_avx2(self, start, each) }
            }
            Kernels::Sse2 => {}
        }
        // SAFETY: the portable set runs on every CPU of the architecture.
        unsafe { self.run_in::<Portable>(start, each) }
    }

    /// The loop for the set `t` on the kernel set `K`, every loop inlined here but the
    /// fixed loop of rows of 8 (a function of its own: `fixed8.rs`).
    ///
    /// # Safety
    /// The CPU has `K`'s features, and the caller is compiled with them.
    #[inline(always)]
    unsafe fn run_in<K: KernelSet>(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        // Monomorphise the common row widths so `row_max` and `tie_mask` unroll fully.
        match Self::loop_for(self.t, &self.params) {
            Loop::AAlone => self.run_a_alone::<K>(start, each),
            Loop::Succ => self.run_impl::<K, true, false, false>(start, 4, true, each),
            Loop::Rows4 => self.run_w::<K, 4>(start, each),
            Loop::Fixed8 => self.run_fixed8_in::<K>(start, each),
            Loop::Rows8 => self.run_w::<K, 8>(start, each),
            Loop::Rows12 => self.run_w::<K, 12>(start, each),
            Loop::Rows16 => self.run_w::<K, 16>(start, each),
            Loop::Any => self.run_any::<K>(start, each),
            #[cfg(feature = "discover")]
            Loop::Macros => self.run_macros(start, each),
            // No macro without `discover` (only BPE makes them): `loop_for` never says so.
            #[cfg(not(feature = "discover"))]
            Loop::Macros => self.run_any::<K>(start, each),
        }
    }

    /// Which loop [`Agent::run`] runs for the set `t` with `params`.
    pub(crate) fn loop_for(t: &Tables, params: &AgentParams) -> Loop {
        if t.has_macros() {
            return Loop::Macros;
        }
        match t.stride {
            4 if Self::runs_a_alone(t) => Loop::AAlone,
            4 if t.n_prim == 0 && !t.succ.is_empty() && !t.init => Loop::Succ,
            4 => Loop::Rows4,
            // Rows of 8 with the primitives and the default switches, the commonest of
            // the paper's sets (A∪L, A∪H), with those fixed at compile time.
            8 if Self::runs_fixed8(t, params) => Loop::Fixed8,
            8 => Loop::Rows8,
            12 => Loop::Rows12,
            16 => Loop::Rows16,
            _ => Loop::Any,
        }
    }

    /// The loops of rows of 8 alone (the general one and the fixed one), for the set
    /// `t` of stride 8, on the kernel set `K`.
    ///
    /// # Safety
    /// As [`Agent::run_in`].
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn run_rows8_in<K: KernelSet>(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        debug_assert!(self.t.stride == 8);
        match Self::loop_for(self.t, &self.params) {
            Loop::Fixed8 => self.run_fixed8_in::<K>(start, each),
            _ => self.run_w::<K, 8>(start, each),
        }
    }

    /// The fixed loop of rows of 8 on the set `K`: its entry function (`fixed8.rs`).
    ///
    /// # Safety
    /// As [`Agent::run_in`].
    #[inline(always)]
    unsafe fn run_fixed8_in<K: KernelSet>(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        #[cfg(target_arch = "x86_64")]
        {
            // Called through an opaque pointer, which keeps the loop a function of its
            // own: rustc drops `#[inline(never)]` from `#[target_feature]` functions.
            type Entry =
                unsafe fn(&mut Agent<'_>, usize, &mut dyn FnMut(Episode) -> bool) -> Episode;
            let entry: Option<Entry> = if K::KERNELS == Kernels::Avx512 {
                Some(entry::fixed8_avx512)
            } else if K::KERNELS == Kernels::Avx2 {
                Some(entry::fixed8_avx2)
            } else {
                None
            };
            if let Some(f) = entry {
                return std::hint::black_box(f)(self, start, each);
            }
        }
        self.run_fixed8(start, each)
    }

    /// A set with initiation sets of its own (`Tables::init`): the general loop with
    /// `INIT`, compiled once, on the portable kernel set, for every width (the row width
    /// read at run time: the branch-free pass up to rows of 16, the list of agreeing
    /// options above), as a function of its own. These sets are not the hot path, and
    /// so the loops of every other set are compiled exactly as they are without it
    /// (inlined beside them, it changed their code), and the page's module stays small.
    #[inline(never)]
    fn run_init(&mut self, start: usize, each: &mut dyn FnMut(Episode) -> bool) -> Episode {
        // (A set with options is never A alone; `loop_for` gives such a set neither the
        // succ loop nor the fixed loop of rows of 8.)
        let w = self.t.stride;
        // SAFETY: the portable set runs on every CPU of the architecture.
        unsafe { self.run_impl::<Portable, false, false, true>(start, w, w <= 16, each) }
    }

    /// Rows wider than 16: the list of agreeing options.
    ///
    /// # Safety
    /// As [`Agent::run_in`].
    #[inline(always)]
    unsafe fn run_any<K: KernelSet>(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        let w = self.t.stride;
        self.run_impl::<K, false, false, false>(start, w, false, each)
    }

    /// Rows of `W` with the branch-free intra-option pass.
    ///
    /// # Safety
    /// As [`Agent::run_in`].
    #[inline(always)]
    unsafe fn run_w<K: KernelSet, const W: usize>(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        self.run_impl::<K, false, false, false>(start, W, true, each)
    }
}

/// The entry functions of the x86-64 kernel sets above SSE2: each compiled with its
/// set's features (the list `Kernels::features` gives; a test compares them), with the
/// loops inlined into it. Two per set, as the portable set has: every loop, and the
/// fixed loop of rows of 8 on its own (`fixed8.rs` says why).
///
/// # Safety (every function)
/// The CPU has the set's features.
#[cfg(target_arch = "x86_64")]
mod entry {
    use super::{Agent, Episode};
    use crate::agents::lanes::{Avx2Set, Avx512Set};

    macro_rules! entries {
        ($set:ty, $features:literal, $run:ident: $loops:ident, $fixed8:ident) => {
            #[target_feature(enable = $features)]
            pub(super) unsafe fn $run(
                agent: &mut Agent<'_>,
                start: usize,
                each: &mut dyn FnMut(Episode) -> bool,
            ) -> Episode {
                agent.$loops::<$set>(start, each)
            }

            /// (Called through a pointer: `Agent::run_fixed8_in`.)
            #[target_feature(enable = $features)]
            pub(super) unsafe fn $fixed8(
                agent: &mut Agent<'_>,
                start: usize,
                each: &mut dyn FnMut(Episode) -> bool,
            ) -> Episode {
                agent.run_impl::<$set, false, true, false>(start, 8, true, each)
            }
        };
    }

    // Every loop on the AVX2 set.
    entries!(
        Avx2Set,
        "avx,avx2,bmi1,bmi2,lzcnt,popcnt",
        run_avx2: run_in,
        fixed8_avx2
    );
    // The loops of rows of 8 on the AVX-512 set (see `Agent::run`).
    entries!(
        Avx512Set,
        "avx,avx2,bmi1,bmi2,lzcnt,popcnt,avx512f,avx512vl,avx512bw,avx512dq",
        run_avx512: run_rows8_in,
        fixed8_avx512
    );

    #[cfg(test)]
    mod tests {
        use crate::agents::lanes::Kernels;

        /// The entry functions' `#[target_feature]` lists are the features that
        /// dispatch checks before calling them (`Kernels::features`): a feature
        /// compiled in but not checked would run on a CPU without it.
        #[test]
        fn entry_functions_enable_exactly_the_checked_features() {
            let source = include_str!("mod.rs");
            for k in [Kernels::Avx2, Kernels::Avx512] {
                let list = format!("\"{}\",", k.features().join(","));
                assert!(source.contains(&list), "{k:?}: {list} not in fast/mod.rs");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::agents::lanes::Kernels;
    use crate::agents::{Agent, AgentParams, Tables};
    use crate::grid::Preset;
    use crate::mdp::{Dynamics, Mdp};

    /// A new agent runs the process's set; `with_kernels` gives it any set this CPU
    /// runs (the lower ones too) and refuses, naming what is missing, a set it cannot
    /// (on a CPU with every set, scripts/test.sh's qemu runs reach that branch).
    #[test]
    fn an_agent_takes_only_a_kernel_set_the_cpu_runs() {
        let grid = Preset::FourRoomsPond.grid(None, 0).unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let t = Tables::new(&mdp, true, &[]).unwrap();
        let agent = || Agent::new(&t, AgentParams::default(), 1);
        assert_eq!(agent().kernels(), Kernels::chosen());
        for &k in Kernels::ALL {
            match agent().with_kernels(k) {
                Ok(a) => {
                    assert!(k.available());
                    assert_eq!(a.kernels(), k);
                }
                Err(e) => {
                    let e = e.to_string();
                    assert!(!k.available(), "{k:?}: {e}");
                    assert!(e.contains(k.name()) && e.contains(k.missing()[0]), "{e}");
                }
            }
        }
    }
}
