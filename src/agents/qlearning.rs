//! Q-learning over options (§2.2 of the paper; Sutton, Precup & Singh 1999, §3 and §6).
//!
//! One agent learns Q(s, o) over one option set ([`Tables`]) by running episodes:
//!
//! - **Choice.** In state s the agent picks, ε-greedily, among the options that can
//!   start in s: with probability ε uniformly, otherwise greedily with ties broken
//!   uniformly at random. Draws: one unit float for the ε test, then one index for the
//!   random option or (only when the maximum is tied) for the tie.
//! - **Step.** The running option's action a in s is executed through the MDP's noise
//!   ([`sample_direction`], the demonstrations' sampler: one unit float per step),
//!   leading to s′ with reward r = R(s′) (rewards are on entering).
//! - **Intra-option updates** (switch `intra`). For every option o whose policy takes a
//!   in s — the primitive a included, exactly once —
//!   Q(s,o) ← Q(s,o) + α [r + γ U(s′,o) − Q(s,o)] with
//!   U(s′,o) = (1−β_o(s′)) Q(s′,o) + β_o(s′) max_o′ Q(s′,o′), and U = 0 at the
//!   destination. β is 0 or 1 for these options, so U is a select, not a blend.
//! - **SMDP update** (switch `smdp`). When the running option terminates in s′ after k
//!   steps from s₀ with discounted return r = Σᵢ γⁱ r_{t+i+1}:
//!   Q(s₀,o) ← Q(s₀,o) + α [r + γᵏ max_o′ Q(s′,o′) − Q(s₀,o)], the max being 0 at the
//!   destination. γᵏ is built by repeated multiplication (no `powf`). A primitive's
//!   SMDP update is the very update its intra-option update already made, so with
//!   `intra` on it is skipped: a primitive is updated once per step, not twice.
//! - **Interruption** (switch `interruption`, §2.2 last paragraph, Sutton et al. §5):
//!   a running option that would continue in s′ is terminated there when
//!   Q(s′,o) < max_o′ Q(s′,o′), the updates of the step included; it then gets its SMDP
//!   update as if it had terminated, and a new option is chosen.
//!
//! Choices the paper leaves open, made here:
//! - All updates of one step read Q as it was before the step (the intra-option targets
//!   and the SMDP target share one max over s′). Sequential updates would differ only
//!   when s′ = s, and only in the SMDP target.
//! - max over an empty set of options (a state where nothing can start, possible only in
//!   custom sets without primitives) is 0.
//! - Where no option of the set can start, the agent takes one uniformly random
//!   primitive action (one draw), which is nobody's option: it updates nothing by
//!   itself, though intra-option updates still apply to options agreeing with it (none
//!   can, since none can run there). Then it chooses again.
//! - An episode starts in a uniformly random state that can reach the destination (not
//!   the destination), drawn from the agent's stream, and ends at the destination or
//!   after `cap` primitive steps. An option running when the cap hits is cut without an
//!   SMDP update (it did not terminate); its intra-option updates along the way stay.
//! - Q starts at 0 for every (s, o) and is kept in f64: the table is a few KB (L1-resident
//!   either way), f32 would save no time in this latency-bound loop, and f64 keeps the
//!   comparison with the exact option-level solution simple.
//!
//! Cost: per primitive step, one max over the options available in s′ plus one update
//! per agreeing option; per decision, one more scan of the available options.

use crate::demos::sample_direction;
use crate::mdp::{Action, StateId};
use crate::options::NO_ACTION;
use crate::rng::Rng;

use super::lanes::{intra_row, prim_update, row_max, tie_mask};
use super::params::AgentParams;
use super::tables::{direction, noise_slot, unit_cut, Tables};

/// How one episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Episode {
    /// Primitive steps taken (at most the cap).
    pub steps: u32,
    /// Whether the destination was reached (false: the cap cut the episode).
    pub reached: bool,
}

/// One greedy run of a learned agent, for animation.
#[derive(Clone, Debug, PartialEq)]
pub struct Rollout {
    /// Per primitive step: the state it was taken in and the option running (`None`:
    /// the random primitive taken where no option can start).
    pub steps: Vec<(StateId, Option<usize>)>,
    pub final_state: StateId,
    pub reached: bool,
}

/// Q values in 64-byte-aligned storage, used as a slice: a row of 8 (the stride of
/// A∪L and A∪H) is then one cache line, which a 512-bit load reads in one access.
#[derive(Clone, Debug)]
struct AlignedRows {
    lines: Vec<Line>,
    len: usize,
}

#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Line([f64; 8]);

impl From<&[f64]> for AlignedRows {
    fn from(v: &[f64]) -> AlignedRows {
        let mut lines = vec![Line([0.0; 8]); v.len().div_ceil(8)];
        for (line, c) in lines.iter_mut().zip(v.chunks(8)) {
            line.0[..c.len()].copy_from_slice(c);
        }
        AlignedRows {
            lines,
            len: v.len(),
        }
    }
}

impl std::ops::Deref for AlignedRows {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        // SAFETY: `lines` holds 8·lines.len() ≥ len contiguous f64 (a Line is a
        // repr(C) [f64; 8] of size 64, no padding).
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr() as *const f64, self.len) }
    }
}

impl std::ops::DerefMut for AlignedRows {
    fn deref_mut(&mut self) -> &mut [f64] {
        // SAFETY: as in `deref`, and `&mut self` is unique.
        unsafe { std::slice::from_raw_parts_mut(self.lines.as_mut_ptr() as *mut f64, self.len) }
    }
}

/// Whether the build has AVX-512, whose kernels take rows of 8 (`lanes::avx512`).
const AVX512: bool = cfg!(all(target_arch = "x86_64", target_feature = "avx512f"));

/// The variants of the learning loop, by the kind of set and the switches (see
/// [`Agent::run`]); every one computes the same function, the rules of the module
/// documentation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Loop {
    /// The set A alone (`run_impl::<A_ALONE>`, kept tied maxima, one load per move).
    AAlone,
    /// Up to four options without the primitives (`run_impl::<SUCC>`).
    Succ,
    /// Rows of 4 otherwise (A or ≤ 4 options on worlds above 2¹⁶ states).
    Rows4,
    /// Rows of 8 with the primitives and the default switches (`run_impl::<FIXED>`).
    Fixed8,
    /// Rows of 8, 12, 16 otherwise (the branch-free intra-option pass).
    Rows8,
    Rows12,
    Rows16,
    /// Wider rows (the list of agreeing options).
    Any,
}

/// A Q-learning agent over one compiled option set.
#[derive(Clone, Debug)]
pub struct Agent<'t> {
    t: &'t Tables,
    params: AgentParams,
    /// [`unit_cut`]`(params.epsilon)`.
    eps_cut: u64,
    q: AlignedRows,
    /// Per state, the maximum of its Q row ([`row_max`]; −∞ where no option can start),
    /// refreshed after every update of the row. The learning loop's targets and
    /// decisions read this instead of reducing the row of s′, which takes the reduction
    /// off the step's dependent chain (s → s′ → the choice at s′ → the next s′): it now
    /// follows the update of the state just left, which nothing waits for unless the
    /// agent comes straight back.
    best: Vec<f64>,
    /// Per state, the row's tied maxima ([`tie_mask`] at `best`), kept the same way
    /// ([`Agent::keeps_ties`]), which takes the compare of a row off a greedy
    /// decision's chain; elsewhere they are found at the decision from the row, and
    /// this is empty.
    ties: Vec<u64>,
    rng: Rng,
}

/// The 53 random bits behind [`Rng::unit`]: `unit()` is exactly `unit_of(bits(rng))`.
#[inline(always)]
fn bits(rng: &mut Rng) -> u64 {
    rng.next_u64() >> 11
}

/// ε-greedy choice in a state `s` whose Q row is `row` with maximum `m`. Returns an
/// option index, or `n_opt + a` for the random primitive `a` taken where no option can
/// start. `eps_cut` is [`unit_cut`]`(ε)`: the test u < ε on the unit float's bits.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn choose(
    t: &Tables,
    np: usize,
    row: &[f64],
    m: f64,
    ties: Option<u64>,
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
    let mut mask = ties.unwrap_or_else(|| tie_mask(row, m));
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

impl<'t> Agent<'t> {
    /// A fresh agent (Q = 0) whose draws all come from `Rng::new(seed)`.
    pub fn new(tables: &'t Tables, params: AgentParams, seed: u64) -> Agent<'t> {
        let rows = || tables.q_init.chunks_exact(tables.stride);
        Agent {
            t: tables,
            params,
            eps_cut: unit_cut(params.epsilon),
            q: AlignedRows::from(&tables.q_init[..]),
            best: rows().map(row_max).collect(),
            ties: if Self::keeps_ties(tables, &params) {
                rows().map(|r| tie_mask(r, row_max(r))).collect()
            } else {
                Vec::new()
            },
            rng: Rng::new(seed),
        }
    }

    pub fn tables(&self) -> &Tables {
        self.t
    }

    /// Whether the set A's own step runs: for sets of the four primitives alone (with
    /// their `Tables::succ`, which is built up to 2¹⁶ states).
    fn runs_a_alone(t: &Tables) -> bool {
        t.n_prim == 4 && t.n_opt == 4 && t.stride == 4 && !t.succ.is_empty()
    }

    /// Whether the loop for rows of 8 with the primitives and the default switches
    /// fixed at compile time runs ([`Agent::run_fixed8`]).
    fn runs_fixed8(t: &Tables, params: &AgentParams) -> bool {
        t.stride == 8 && t.n_prim == 4 && params.default_switches()
    }

    /// Whether the tied maxima of each row are kept (see `Agent::ties`): for the set A
    /// alone, where every step is a decision, and in the loop of rows of 8 with the
    /// AVX-512 kernels, which find them in the register beside the maximum for three
    /// instructions (measured: A∪L +5 %). Elsewhere keeping them costs more than it
    /// saves (SSE2: A∪L 80 → 74 M steps/s).
    fn keeps_ties(t: &Tables, params: &AgentParams) -> bool {
        Self::runs_a_alone(t) || (AVX512 && Self::runs_fixed8(t, params))
    }

    /// Q(s, o); −∞ where `o` cannot start in `s` (and at the destination).
    pub fn q_at(&self, s: StateId, o: usize) -> f64 {
        self.q[s.idx() * self.t.stride + o]
    }

    /// Overwrites Q(s, o) where `o` can start in `s` (tests and warm starts); elsewhere
    /// Q stays −∞ and this does nothing.
    pub fn set_q(&mut self, s: StateId, o: usize, v: f64) {
        let i = s.idx() * self.t.stride + o;
        if self.t.q_init[i] == 0.0 {
            self.q[i] = v;
            let w = self.t.stride;
            let row = &self.q[s.idx() * w..(s.idx() + 1) * w];
            let m = row_max(row);
            self.best[s.idx()] = m;
            if !self.ties.is_empty() {
                self.ties[s.idx()] = tie_mask(row, m);
            }
        }
    }

    /// One episode from a uniformly random start (one draw), learning as it goes.
    pub fn episode(&mut self) -> Episode {
        let s = self.draw_start();
        self.run(s, &mut |_| false)
    }

    /// `n` episodes, each from a uniformly random start: the same as calling
    /// [`Agent::episode`] `n` times, with `each(e, episode)` called after episode e,
    /// which stops the run early by returning false (cancellation). Returns the number
    /// of episodes run. The loop runs from one episode into the next without leaving
    /// its registers, which saves the call, the loads of its tables and a
    /// mispredicted return per episode (measured natively, where A∪L's episodes
    /// average 23 steps: 0.5–1.5 cycles per step, 2–4 %; under Node no slower).
    pub fn episodes(&mut self, n: u32, mut each: impl FnMut(u32, Episode) -> bool) -> u32 {
        if n == 0 {
            return 0;
        }
        let s = self.draw_start();
        let mut e = 0;
        self.run(s, &mut |ep| {
            let go = each(e, ep);
            e += 1;
            go && e < n
        });
        e
    }

    /// A uniformly random start (one draw).
    fn draw_start(&mut self) -> usize {
        let starts = &self.t.starts;
        starts[self.rng.below(starts.len() as u32) as usize] as usize
    }

    /// One episode from `start`, learning as it goes. Starting at the destination is an
    /// episode of 0 steps.
    pub fn episode_from(&mut self, start: StateId) -> Episode {
        if start.0 == self.t.dest {
            return Episode {
                steps: 0,
                reached: true,
            };
        }
        self.run(start.idx(), &mut |_| false)
    }

    /// The learning loop: see the module documentation for the rules it implements.
    /// Runs an episode from `start`, then calls `each` with it and, while that returns
    /// true, runs the next from a start drawn as [`Agent::episode`] draws it. Returns
    /// the last episode. (`each` is a trait object, so the loop is compiled once per
    /// kind of set, not once per caller.)
    fn run(&mut self, start: usize, each: &mut dyn FnMut(Episode) -> bool) -> Episode {
        // Monomorphise the common row widths so `row_max` and `tie_mask` unroll fully.
        match Self::loop_for(self.t, &self.params) {
            Loop::AAlone => self.run_impl::<true, false, false>(start, 4, true, each),
            Loop::Succ => self.run_impl::<false, true, false>(start, 4, true, each),
            Loop::Rows4 => self.run_w::<4>(start, each),
            Loop::Fixed8 => self.run_fixed8(start, each),
            Loop::Rows8 => self.run_w::<8>(start, each),
            Loop::Rows12 => self.run_w::<12>(start, each),
            Loop::Rows16 => self.run_w::<16>(start, each),
            Loop::Any => self.run_any(start, each),
        }
    }

    /// Which loop [`Agent::run`] runs for the set `t` with `params`.
    pub(crate) fn loop_for(t: &Tables, params: &AgentParams) -> Loop {
        match t.stride {
            4 if Self::runs_a_alone(t) => Loop::AAlone,
            4 if t.n_prim == 0 && !t.succ.is_empty() => Loop::Succ,
            4 => Loop::Rows4,
            // Rows of 8 with the primitives and the default switches, the commonest of
            // the paper's sets (A∪L, A∪H), with those fixed at compile time (measured
            // under Node too: A∪L 55.5 → 61.5, A∪H 55.3 → 62.3 M steps/s; 2.8 KB of
            // module).
            8 if Self::runs_fixed8(t, params) => Loop::Fixed8,
            8 => Loop::Rows8,
            12 => Loop::Rows12,
            16 => Loop::Rows16,
            _ => Loop::Any,
        }
    }

    /// The loop of [`run_impl`](Self::run_impl)`::<FIXED>` for rows of 8, in a function
    /// of its own (inlined into `run` beside the general loop of 8, it made both slower).
    #[inline(never)]
    fn run_fixed8(&mut self, start: usize, each: &mut dyn FnMut(Episode) -> bool) -> Episode {
        self.run_impl::<false, false, true>(start, 8, true, each)
    }

    fn run_any(&mut self, start: usize, each: &mut dyn FnMut(Episode) -> bool) -> Episode {
        let w = self.t.stride;
        self.run_impl::<false, false, false>(start, w, false, each)
    }

    fn run_w<const W: usize>(
        &mut self,
        start: usize,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        self.run_impl::<false, false, false>(start, W, true, each)
    }

    /// `full`: do the intra-option updates as one branch-free pass over the whole row
    /// (an update where the option agrees, the old value kept where it does not) instead
    /// of walking the list of agreeing options. Same results; faster for narrow rows,
    /// where the list's varying length costs mispredicted branches. `A_ALONE`: the set
    /// is the four primitives alone ([`Agent::runs_a_alone`]): their tied maxima are kept
    /// per state, and the step drops what a primitive never needs (see below). `SUCC`:
    /// a set of up to four options without the primitives, whose successors come from
    /// `Tables::succ` (A alone uses it too). `FIXED`: the set has the primitives and the
    /// switches are the defaults (intra-option and SMDP updates on, interruption off),
    /// known at compile time so their tests leave the loop, which also frees registers
    /// (measured natively on rows of 8: A∪L +4–5 %).
    #[inline(always)]
    fn run_impl<const A_ALONE: bool, const SUCC: bool, const FIXED: bool>(
        &mut self,
        start: usize,
        w: usize,
        full: bool,
        each: &mut dyn FnMut(Episode) -> bool,
    ) -> Episode {
        let t = self.t;
        let q = &mut self.q[..];
        let best = &mut self.best[..];
        let ties = &mut self.ties[..];
        debug_assert!(!A_ALONE || (ties.len() == t.n_states && w == 4 && t.n_opt == 4));
        // The generator's state as a local, so it lives in registers (through `self` the
        // compiler keeps it in memory: it cannot tell it apart from Q's stores).
        let mut rng_local = self.rng.clone();
        let rng = &mut rng_local;
        let no = t.n_opt;
        debug_assert!(!FIXED || (t.n_prim == 4 && self.params.default_switches()));
        let np = if FIXED || A_ALONE { 4 } else { t.n_prim };
        let dest = t.dest as usize;
        let eps_cut = self.eps_cut;
        let AgentParams {
            alpha,
            cap,
            smdp,
            intra,
            interruption,
            ..
        } = self.params;
        let (smdp, intra, interruption) = if FIXED {
            (true, true, false)
        } else {
            (smdp, intra, interruption)
        };
        let gamma = t.gamma;
        // A primitive's SMDP update duplicates its intra-option one.
        let smdp_prim = smdp && !intra;
        debug_assert!(start < t.n_states && q.len() == t.n_states * w && w == t.stride);
        debug_assert!(best.len() == t.n_states);

        // Unchecked indexing in this loop only. Every index is in range by construction
        // of `Tables` (states < S from the MDP's successor table, options < O ≤ W, actions
        // < 4 where not NO_ACTION, `intra_off` monotone and ending at `intra.len()`), and
        // `q.len() == S·W`, `best.len() == S`; the debug assertions re-check each access
        // in tests.
        macro_rules! at {
            ($v:expr, $i:expr) => {{
                let i = $i;
                debug_assert!(i < $v.len());
                *unsafe { $v.get_unchecked(i) }
            }};
        }
        macro_rules! row {
            ($s:expr) => {{
                let b = $s * w;
                debug_assert!(b + w <= q.len());
                unsafe { q.get_unchecked(b..b + w) }
            }};
        }
        // Re-derives the cached maximum of a row after it was updated (not for A alone,
        // whose step keeps its maxima and ties itself).
        macro_rules! refresh {
            ($s:expr) => {{
                let s = $s;
                debug_assert!(!A_ALONE && s < best.len());
                *unsafe { best.get_unchecked_mut(s) } = row_max(row!(s));
            }};
        }

        let mut s = start;
        // The kept tied maxima of a state, when they are kept.
        // (In the loop of rows of 8 with AVX-512, `Agent::keeps_ties`.)
        let kept = A_ALONE || (FIXED && AVX512);
        debug_assert!(kept != ties.is_empty());
        macro_rules! kept_ties {
            ($s:expr) => {
                if kept {
                    Some(at!(ties, $s))
                } else {
                    None
                }
            };
        }
        // The ε-greedy choice in state `$s`.
        macro_rules! choose_at {
            ($s:expr) => {{
                let s = $s;
                choose(t, np, row!(s), at!(best, s), kept_ties!(s), rng, eps_cut, s)
            }};
        }
        let last = loop {
            let mut cur = choose_at!(s);
            let mut s0 = s;
            let mut ret = 0.0;
            let mut gk = 1.0;
            let mut steps = 0u32;
            let episode = loop {
                let x = bits(rng);
                // For the set A alone and for up to four options without the primitives (H,
                // L, R alone), the successor in one load from `succ`, indexed by where the
                // noise sends the move (which the random bits alone decide): s′ waits for s,
                // the choice and the bits, not for the direction's select; an option's
                // action, loaded beside s′, feeds only the update.
                let (a, s2) = if A_ALONE || (SUCC && cur < no) {
                    debug_assert!(if A_ALONE { cur < 4 } else { np == 0 && w == 4 });
                    let i = s * 4 + cur;
                    let a = if A_ALONE {
                        cur & 3
                    } else {
                        at!(t.act, i) as usize
                    };
                    (a, at!(t.succ, 4 * i + noise_slot(&t.dir_cut, x)) as usize)
                } else {
                    // (With the primitives every choice is an option: cur < no.)
                    let a = if cur < np {
                        cur
                    } else if FIXED || cur < no {
                        at!(t.act, s * w + cur) as usize
                    } else {
                        cur - no
                    };
                    // One load of the successor (indexing the row in place: copying the
                    // row of four out first made the compiler spill it and reload one lane
                    // through a store-forward, on the step's critical chain).
                    let d = direction(&t.dir_cut, a, x);
                    debug_assert!(s < t.next.len() && d < 4);
                    (a, *unsafe { t.next.get_unchecked(s).get_unchecked(d) }
                        as usize)
                };
                debug_assert!(a < 4 && s2 == t.next[s][direction(&t.dir_cut, a, x)] as usize);
                let r = at!(t.reward, s2);
                steps += 1;
                let done = s2 == dest;
                // Ends the episode at the destination or at the cap.
                macro_rules! end_if_over {
                    () => {
                        if done {
                            break Episode {
                                steps,
                                reached: true,
                            };
                        }
                        if steps >= cap {
                            break Episode {
                                steps,
                                reached: false,
                            };
                        }
                    };
                }
                let row2 = s2 * w;
                let m2 = at!(best, s2);
                // max over s′ for the targets: 0 at the destination and where nothing can start
                // (in a set with the primitives nowhere else: they are available everywhere).
                let v2 = if done || (!A_ALONE && np == 0 && m2 == f64::NEG_INFINITY) {
                    0.0
                } else {
                    m2
                };
                if A_ALONE {
                    // A primitive ends after its one step, so its intra-option update and its
                    // SMDP update (return r, γ¹ = γ) are the same update, made once if either
                    // switch is on; there is no return to accumulate and nothing to
                    // interrupt, and every step is a decision.
                    if intra || smdp {
                        debug_assert!(s * 4 + 4 <= q.len() && s < best.len() && s < ties.len());
                        // SAFETY: the row of s is in Q (S·4 entries), best and ties have S;
                        // a < 4.
                        unsafe {
                            let (m, tied) = prim_update(q, s * 4, a, r + gamma * v2, alpha);
                            *best.get_unchecked_mut(s) = m;
                            *ties.get_unchecked_mut(s) = tied;
                        }
                    }
                    end_if_over!();
                    cur = choose_at!(s2);
                    s = s2;
                    continue;
                }
                // Rows of 8: which options continue in s′, as the bits of one byte (the
                // AVX-512 intra-option pass's mask, and the termination test's).
                let stays8 = if AVX512 && w == 8 {
                    at!(t.stay8, s2)
                } else {
                    0
                };
                if intra && full {
                    let rs = s * w;
                    debug_assert!(rs + w <= q.len() && row2 + w <= q.len());
                    // SAFETY: rows of s and s′ are in Q; the act and stay rows have W entries;
                    // a < 4; s < S = best.len().
                    macro_rules! intra_pass {
                        ($prim:literal) => {{
                            unsafe {
                                let m = intra_row::<$prim>(
                                    q,
                                    rs,
                                    row2,
                                    w,
                                    t.act_wide.get_unchecked(rs..rs + w),
                                    t.stay_wide.get_unchecked(row2..row2 + w),
                                    a,
                                    v2,
                                    r,
                                    alpha,
                                    gamma,
                                );
                                debug_assert!(s < best.len() && ties.is_empty());
                                *best.get_unchecked_mut(s) = m;
                            }
                        }};
                    }
                    if AVX512 && w == 8 {
                        #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
                        {
                            let agrees = at!(t.agree8, 4 * s + a);
                            // SAFETY: rows of s and s′ are in Q; agree8 has 4·S entries and
                            // stay8 S (rows of 8); s < S = best.len() (= ties.len() if kept).
                            unsafe {
                                let (m, tied) = super::lanes::intra_row8_masks(
                                    q.as_mut_ptr(),
                                    rs,
                                    row2,
                                    agrees,
                                    stays8,
                                    v2,
                                    r,
                                    alpha,
                                    gamma,
                                );
                                *best.get_unchecked_mut(s) = m;
                                if kept {
                                    *ties.get_unchecked_mut(s) = tied;
                                }
                            }
                        }
                    } else if np == 4 {
                        intra_pass!(true)
                    } else {
                        intra_pass!(false)
                    }
                } else if intra {
                    let k = 4 * s + a;
                    let (lo, hi) = (
                        at!(t.intra_off, k) as usize,
                        at!(t.intra_off, k + 1) as usize,
                    );
                    debug_assert!(lo <= hi && hi <= t.intra.len());
                    for &o in unsafe { t.intra.get_unchecked(lo..hi) } {
                        let o = o as usize;
                        let u = if at!(t.stay, row2 + o) != 0 {
                            at!(q, row2 + o)
                        } else {
                            v2
                        };
                        let i = s * w + o;
                        debug_assert!(i < q.len());
                        let qi = unsafe { q.get_unchecked_mut(i) };
                        *qi += alpha * (r + gamma * u - *qi);
                    }
                    refresh!(s);
                }
                ret += gk * r;
                gk *= gamma;
                let mut term = done
                    || if FIXED && AVX512 && w == 8 {
                        // (cur < 8: with the primitives, every choice is an option.)
                        stays8 >> cur & 1 == 0
                    } else {
                        cur >= no || at!(t.stay, row2 + cur) == 0
                    };
                if interruption && !term {
                    // The row of s′ as updated by this step (it changed if s′ = s).
                    term = at!(q, row2 + cur) < at!(best, s2);
                }
                if term {
                    if (FIXED || cur < no) && (if cur < np { smdp_prim } else { smdp }) {
                        let i = s0 * w + cur;
                        if AVX512 && w == 8 {
                            #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
                            {
                                debug_assert!(i < q.len() && s0 < best.len());
                                // SAFETY: the row of s0 is in Q, cur < 8, s0 < S (= ties.len()
                                // if kept).
                                unsafe {
                                    let (m, tied) = super::lanes::update_lane8(
                                        q.as_mut_ptr(),
                                        s0 * 8,
                                        cur,
                                        ret + gk * v2,
                                        alpha,
                                    );
                                    *best.get_unchecked_mut(s0) = m;
                                    if kept {
                                        *ties.get_unchecked_mut(s0) = tied;
                                    }
                                }
                            }
                        } else {
                            let qi = &mut q[i];
                            *qi += alpha * (ret + gk * v2 - *qi);
                            refresh!(s0);
                        }
                    }
                    end_if_over!();
                    cur = choose_at!(s2);
                    s0 = s2;
                    ret = 0.0;
                    gk = 1.0;
                } else if steps >= cap {
                    break Episode {
                        steps,
                        reached: false,
                    };
                }
                s = s2;
            };
            if !each(episode) {
                break episode;
            }
            // The next episode's start, drawn as `Agent::draw_start` draws it.
            s = at!(t.starts, rng.below(t.starts.len() as u32) as usize) as usize;
        };
        self.rng = rng_local;
        last
    }

    /// The greedy option in each state (first of the tied maxima in option order), `None`
    /// at the destination and where no option can start.
    pub fn greedy(&self) -> Vec<Option<usize>> {
        let w = self.t.stride;
        (0..self.t.n_states)
            .map(|s| {
                let m = self.best[s];
                (m != f64::NEG_INFINITY)
                    .then(|| tie_mask(&self.q[s * w..(s + 1) * w], m).trailing_zeros() as usize)
            })
            .collect()
    }

    /// Runs the greedy policy over options (random ties, no exploration, no learning;
    /// interruption as configured) from `start` for at most `max_steps` steps, with
    /// draws from `Rng::new(seed)`.
    pub fn rollout(&self, start: StateId, max_steps: u32, seed: u64) -> Rollout {
        let t = self.t;
        let q = &self.q[..];
        let mut rng = Rng::new(seed);
        let (no, w, p) = (t.n_opt, t.stride, t.p_intended);
        let mut steps = Vec::new();
        let mut s = start.idx();
        if s == t.dest as usize {
            return Rollout {
                steps,
                final_state: start,
                reached: true,
            };
        }
        let pick = |s: usize, rng: &mut Rng| {
            choose(
                t,
                t.n_prim,
                &q[s * w..(s + 1) * w],
                self.best[s],
                None,
                rng,
                0,
                s,
            )
        };
        let mut cur = pick(s, &mut rng);
        while (steps.len() as u32) < max_steps {
            let a = if cur < no {
                t.act[s * w + cur] as usize
            } else {
                cur - no
            };
            steps.push((StateId(s as u32), (cur < no).then_some(cur)));
            let s2 = t.next[s][sample_direction(Action::ALL[a], rng.unit(), p)] as usize;
            if s2 == t.dest as usize {
                return Rollout {
                    steps,
                    final_state: StateId(s2 as u32),
                    reached: true,
                };
            }
            let mut term = cur < t.n_prim || cur >= no || t.act[s2 * w + cur] == NO_ACTION;
            if !term && self.params.interruption {
                term = q[s2 * w + cur] < self.best[s2];
            }
            if term {
                cur = pick(s2, &mut rng);
            }
            s = s2;
        }
        Rollout {
            steps,
            final_state: StateId(s as u32),
            reached: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mdp::{Dynamics, Mdp};
    use crate::options::build_options;
    use crate::plan::PlanParams;

    fn det(map: &str) -> Mdp {
        let grid = Grid::from_ascii(map).unwrap();
        Mdp::new(
            &grid,
            Dynamics {
                p_intended: 1.0,
                ..Default::default()
            },
        )
        .unwrap()
    }

    fn params(alpha: f64) -> AgentParams {
        AgentParams {
            alpha,
            epsilon: 0.0,
            ..Default::default()
        }
    }

    #[test]
    fn smdp_update_discounts_a_three_step_option_by_hand() {
        // G ~ . . .   states 0..5; the option to G from state 3 walks W three times:
        // rewards 0 (into 2), −10 (into the pond 1), +1000 (into G).
        let mdp = det("G~...\n#####");
        let opts = build_options(&mdp, &[StateId(0)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                intra: false,
                ..params(1.0)
            },
            1,
        );
        let ep = agent.episode_from(StateId(3));
        assert_eq!(
            ep,
            Episode {
                steps: 3,
                reached: true
            }
        );
        let g = 0.97f64;
        let expect = 0.0 + g * -10.0 + g * g * 1000.0;
        assert_eq!(agent.q_at(StateId(3), 0), expect);
        // Only the start state's value moved: SMDP updates happen at termination only.
        assert_eq!(agent.q_at(StateId(2), 0), 0.0);
        assert_eq!(agent.q_at(StateId(1), 0), 0.0);
    }

    #[test]
    fn smdp_update_bootstraps_with_gamma_to_the_k_at_a_subgoal() {
        // Options to the pond 1 and to G. From 4 the option to 1 takes 3 steps (0, 0, −10)
        // and then bootstraps on max Q(1, ·) = Q(1, →G), set beforehand to 500.
        let mdp = det("G~...\n#####");
        let opts =
            build_options(&mdp, &[StateId(1), StateId(0)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                intra: false,
                alpha: 0.5,
                ..params(1.0)
            },
            1,
        );
        agent.set_q(StateId(1), 1, 500.0);
        agent.set_q(StateId(4), 0, 1e6); // make →(0,1) the greedy choice in 4
        agent.episode_from(StateId(4));
        let g = 0.97f64;
        let target = g * g * -10.0 + g * g * g * 500.0;
        assert_eq!(agent.q_at(StateId(4), 0), 1e6 + 0.5 * (target - 1e6));
    }

    #[test]
    fn intra_option_updates_touch_exactly_the_agreeing_options() {
        // A 2×4 room; options to three subgoals plus primitives. Take one step from a
        // state and check which Q(s, ·) entries moved.
        let mdp = det("G...\n....");
        let goals = [StateId(3), StateId(7), StateId(4)];
        let opts = build_options(&mdp, &goals, 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, true, &opts).unwrap();
        let s = StateId(5); // (1,1)
        for a in 0..4 {
            let mut agent = Agent::new(
                &t,
                AgentParams {
                    smdp: false,
                    ..params(0.5)
                },
                3,
            );
            for o in 0..t.n_options() {
                for st in 0..mdp.n_states() {
                    agent.set_q(StateId(st as u32), o, 1.0 + o as f64);
                }
            }
            // Make primitive a the greedy choice at s; run a single step by capping.
            agent.set_q(s, a, 100.0);
            agent.params.cap = 1;
            let before = agent.clone();
            agent.episode_from(s);
            let moved: Vec<usize> = (0..t.n_options())
                .filter(|&o| agent.q_at(s, o) != before.q_at(s, o))
                .collect();
            let expect: Vec<usize> = (0..t.n_options())
                .filter(|&o| t.action(s, o) == Some(a))
                .collect();
            assert_eq!(moved, expect, "action {a}");
            assert!(expect.len() >= 2 || a == 0 || a == 1, "{expect:?}");
            // No other state's row changed.
            for st in (0..mdp.n_states()).filter(|&st| st != s.idx()) {
                for o in 0..t.n_options() {
                    let st = StateId(st as u32);
                    assert_eq!(agent.q_at(st, o).to_bits(), before.q_at(st, o).to_bits());
                }
            }
        }
    }

    #[test]
    fn a_primitive_is_updated_once_per_step() {
        // One step E from (0,1) in "G..": target r + γ max Q(s′) = 0 + γ·0, from Q = 8.
        let mdp = det("G..\n###");
        let t = Tables::new(&mdp, true, &[]).unwrap();
        for (smdp, intra) in [(true, true), (false, true), (true, false)] {
            let mut agent = Agent::new(
                &t,
                AgentParams {
                    smdp,
                    intra,
                    cap: 1,
                    ..params(0.5)
                },
                1,
            );
            agent.set_q(StateId(1), Action::East.idx(), 8.0);
            agent.episode_from(StateId(1));
            assert_eq!(
                agent.q_at(StateId(1), Action::East.idx()),
                4.0,
                "{smdp} {intra}"
            );
        }
    }

    #[test]
    fn where_no_option_can_start_a_random_primitive_is_taken() {
        // The only option's subgoal is state 1, next to G; in state 1 nothing can start,
        // so the agent moves at random there and reaches G with probability 1/4 per try.
        let mdp = det("G...\n####");
        let opts = build_options(&mdp, &[StateId(1)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        assert!(t.available(StateId(1)).is_empty());
        let mut agent = Agent::new(&t, params(0.1), 9);
        for _ in 0..20 {
            assert!(agent.episode().reached);
        }
        // With the subgoal at 2 the option pulls the agent back from 1 every time: G is
        // never reached and the cap ends every episode (no hang).
        let opts = build_options(&mdp, &[StateId(2)], 50.0, PlanParams::default()).unwrap();
        let t = Tables::new(&mdp, false, &opts).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                cap: 500,
                ..params(0.1)
            },
            9,
        );
        assert_eq!(
            agent.episode_from(StateId(3)),
            Episode {
                steps: 500,
                reached: false
            }
        );
    }

    /// FNV-1a over 64-bit words.
    fn fnv(h: &mut u64, x: u64) {
        for b in x.to_le_bytes() {
            *h = (*h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }

    /// Hash of every episode's length and end, the final Q table's bits, the greedy
    /// policy and a few rollouts, over option sets of every row width the loop
    /// specialises (4, 8, the generic path) and every switch combination.
    fn golden_hash() -> u64 {
        use crate::grid::{Preset, FOUR_ROOMS_HALLWAYS};
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut strides = Vec::new();
        for p_intended in [Dynamics::default().p_intended, 1.0] {
            let mdp = Mdp::new(
                &Preset::FourRoomsPond.grid(None, 0).unwrap(),
                Dynamics {
                    p_intended,
                    ..Default::default()
                },
            )
            .unwrap();
            let hall: Vec<StateId> = FOUR_ROOMS_HALLWAYS
                .iter()
                .map(|&c| mdp.state_at(c).unwrap())
                .collect();
            let l = [hall[0], hall[1], mdp.destination()];
            let wide: Vec<StateId> = (0..mdp.n_states() as u32)
                .step_by(7)
                .take(13)
                .map(StateId)
                .collect();
            let pp = PlanParams::default();
            let sets: Vec<(bool, Vec<StateId>, u32)> = vec![
                (true, vec![], 3000),
                (true, hall.clone(), 3000),
                (false, hall.clone(), 300),
                (true, l.to_vec(), 3000),
                (true, wide, 1000),
            ];
            for (prim, goals, episodes) in sets {
                let opts = build_options(&mdp, &goals, 50.0, pp).unwrap();
                let t = Tables::new(&mdp, prim, &opts).unwrap();
                strides.push(t.stride);
                for (smdp, intra, interruption, alpha, epsilon) in [
                    (true, true, false, 0.1, 0.1),
                    (true, false, false, 0.1, 0.1),
                    (false, true, false, 0.1, 0.1),
                    (true, true, true, 0.1, 0.1),
                    (true, false, true, 0.5, 0.3),
                    (false, true, true, 1.0, 0.0),
                ] {
                    let params = AgentParams {
                        alpha,
                        epsilon,
                        smdp,
                        intra,
                        interruption,
                        cap: 2000,
                        episodes,
                    };
                    let mut agent = Agent::new(&t, params, 1234);
                    for _ in 0..episodes {
                        let ep = agent.episode();
                        fnv(&mut h, ep.steps as u64 | (ep.reached as u64) << 32);
                    }
                    for &v in agent.q.iter() {
                        fnv(&mut h, v.to_bits());
                    }
                    for g in agent.greedy() {
                        fnv(&mut h, g.map_or(u64::MAX, |o| o as u64));
                    }
                    for seed in 0..3 {
                        let r = agent.rollout(StateId(t.starts[seed as usize * 5]), 300, seed);
                        fnv(&mut h, r.final_state.0 as u64 | (r.reached as u64) << 32);
                        for (s, o) in r.steps {
                            fnv(&mut h, s.0 as u64 | (o.map_or(99, |o| o as u64) << 32));
                        }
                    }
                }
            }
        }
        assert!(
            [4, 8, 20].iter().all(|w| strides.contains(w)),
            "{strides:?}"
        );
        h
    }

    // Also under Node (the wasm build's SIMD kernels): `cargo test --release --target
    // wasm32-unknown-unknown --lib bit_identical`.
    #[cfg_attr(not(target_arch = "wasm32"), test)]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn results_are_bit_identical_to_the_reference_implementation() {
        // The hash of the loop as it stood before its performance work (commit b78c4c7):
        // every optimisation since must reproduce it bit for bit, natively and in wasm.
        // (Correctness proper is tested against independent references above and in
        // tests/agents.rs.)
        assert_eq!(golden_hash(), 5638044557291864572);
    }

    #[test]
    fn a_run_of_episodes_is_that_many_single_episodes() {
        use crate::grid::{Preset, FOUR_ROOMS_HALLWAYS};
        let mdp = Mdp::new(
            &Preset::FourRoomsPond.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap();
        let hall: Vec<StateId> = FOUR_ROOMS_HALLWAYS
            .iter()
            .map(|&c| mdp.state_at(c).unwrap())
            .collect();
        let wide: Vec<StateId> = (0..mdp.n_states() as u32).step_by(9).map(StateId).collect();
        let pp = PlanParams::default();
        // Every loop `run` dispatches to: A, H alone (succ), rows of 8 fixed and not
        // (interruption), rows of 12 and more.
        for (prim, goals, interruption) in [
            (true, vec![], false),
            (false, hall.clone(), false),
            (true, hall.clone(), false),
            (true, hall.clone(), true),
            (true, wide, false),
        ] {
            let opts = build_options(&mdp, &goals, 50.0, pp).unwrap();
            let t = Tables::new(&mdp, prim, &opts).unwrap();
            let params = AgentParams {
                interruption,
                cap: 3000,
                ..AgentParams::default()
            };
            let q_bits = |a: &Agent| a.q.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            let mut one = Agent::new(&t, params, 77);
            let singles: Vec<Episode> = (0..200).map(|_| one.episode()).collect();
            let mut run = Agent::new(&t, params, 77);
            let mut seen = Vec::new();
            let n = run.episodes(200, |e, ep| {
                assert_eq!(e as usize, seen.len());
                seen.push(ep);
                true
            });
            assert_eq!((n, &seen), (200, &singles), "stride {}", t.stride);
            assert_eq!(q_bits(&run), q_bits(&one));
            // The generator continues where the singles left it.
            assert_eq!(run.episode(), one.episode());
            // Stopped early by `each`: exactly the episodes run so far.
            let mut stopped = Agent::new(&t, params, 77);
            let n = stopped.episodes(200, |e, _| e < 36);
            let mut again = Agent::new(&t, params, 77);
            (0..37).for_each(|_| _ = again.episode());
            assert_eq!(n, 37);
            assert_eq!(q_bits(&stopped), q_bits(&again));
            assert_eq!(stopped.episodes(0, |_, _| true), 0);
            assert_eq!(stopped.episode(), again.episode());
        }
    }

    #[test]
    fn the_cap_cuts_an_episode() {
        let mdp = det("G....\n#####");
        let t = Tables::new(&mdp, true, &[]).unwrap();
        let mut agent = Agent::new(
            &t,
            AgentParams {
                cap: 2,
                ..params(0.1)
            },
            1,
        );
        let ep = agent.episode_from(StateId(4));
        assert_eq!(
            ep,
            Episode {
                steps: 2,
                reached: false
            }
        );
    }
}
