//! Results as exact integer sums, so that any split of the repetitions (threads, Web
//! Workers, slices merged later) gives bit-identical final numbers.
//!
//! A [`Partial`] holds, per option set and episode, Σ steps, Σ steps² and the number of
//! repetitions whose episode hit the cap, plus Σ |subgoals| over repetitions and, per
//! subgoal, the repetitions whose set held it, and the repetition ranges it covers.
//! For the intervals and paired tests ([`super::intervals`]) it also holds, per set and
//! repetition, that run's metrics as integers ([`SetSums::runs`], keyed by the
//! repetition, so a merge interleaves them by key). Sums of integers do not depend on
//! the order of addition; the final floats ([`Results`]) are computed once from the
//! complete sums, with IEEE operations that are the same natively and in wasm (+ − × ÷
//! and √ are correctly rounded).

use serde::{Deserialize, Serialize};

use super::intervals::{
    bootstrap_sums, holm, sign_flip_p, BOOTSTRAP_RESAMPLES, EXACT_MAX, PERMUTATIONS,
};
use super::spec::{Experiment, MAX_REPETITIONS, SUMMARY_EPISODES};
use crate::error::{Error, Result};
use crate::grid::Coord;
use crate::mdp::StateId;

/// One option set's sums.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetSums {
    pub name: String,
    /// Per episode: Σ over repetitions of the steps taken.
    pub steps: Vec<u64>,
    /// Per episode: Σ of the squared steps.
    pub steps_sq: Vec<u64>,
    /// Per episode: repetitions in which the episode hit the cap.
    pub capped: Vec<u64>,
    /// Σ over repetitions of the number of subgoal options in the set.
    pub subgoals: u64,
    /// Per subgoal: `[state, repetitions whose set holds it]`, sorted by state (so the
    /// runs add up to `subgoals`: a set's subgoals are distinct).
    pub subgoal_runs: Vec<[u64; 2]>,
    /// Per repetition covered, sorted by repetition: `[repetition, Σ steps of the first
    /// SUMMARY_EPISODES episodes, Σ steps of the last SUMMARY_EPISODES, Σ steps of all
    /// episodes, episodes to near-optimal]` (see [`RunTally`]). Absent in partials of
    /// versions before intervals (refused by [`Partial::check`]).
    #[serde(default)]
    pub runs: Vec<[u64; 5]>,
}

crate::de::json_struct!(SetSums {
    name: required,
    steps: required,
    steps_sq: required,
    capped: required,
    subgoals: required,
    subgoal_runs: required,
    runs: default,
});

/// Merges two `runs` lists sorted by repetition (disjoint repetitions).
fn merge_runs(a: &[[u64; 5]], b: &[[u64; 5]]) -> Vec<[u64; 5]> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i][0] < b[j][0]) {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out
}

/// The positions in a [`SetSums::runs`] entry of the metrics, after the repetition.
pub const RUN_FIRST: usize = 1;
pub const RUN_LAST: usize = 2;
pub const RUN_ALL: usize = 3;
pub const RUN_REACH: usize = 4;

/// One run's metrics as its episodes finish: Σ steps of the first and of the last
/// `SUMMARY_EPISODES` episodes (fewer in a shorter run) and of all, and the episodes
/// to near-optimal: the first episode count e ≥ w (w = the experiment's window, at
/// most the episodes) at which the mean of the run's last w episodes is at most
/// `target` (= (1 + reach_within) × the optimal expected steps); episodes + 1 when the
/// run never gets there or no optimum is known.
#[derive(Clone, Debug)]
pub struct RunTally {
    episodes: usize,
    k: usize,
    ring: Vec<u32>,
    /// `target × w`: the trailing sum compared with it.
    limit: f64,
    first: u64,
    last: u64,
    all: u64,
    trailing: u64,
    reach: u64,
}

impl RunTally {
    /// A tally for a run of `episodes`, trailing window `window`, near-optimal at
    /// `target` steps per episode (`None`: not known).
    pub fn new(episodes: u32, window: u32, target: Option<f64>) -> RunTally {
        let e = episodes as usize;
        let w = (window as usize).clamp(1, e.max(1));
        RunTally {
            episodes: e,
            k: (SUMMARY_EPISODES as usize).min(e),
            ring: vec![0; w],
            limit: target.map_or(f64::NEG_INFINITY, |t| t * w as f64),
            first: 0,
            last: 0,
            all: 0,
            trailing: 0,
            reach: 0,
        }
    }

    /// Episode `i` (0-based, in order) took `steps`.
    #[inline]
    pub fn episode(&mut self, i: usize, steps: u32) {
        let x = steps as u64;
        self.all += x;
        if i < self.k {
            self.first += x;
        }
        if i + self.k >= self.episodes {
            self.last += x;
        }
        let w = self.ring.len();
        let slot = &mut self.ring[i % w];
        self.trailing = self.trailing - *slot as u64 + x;
        *slot = steps;
        // (The trailing sum is below 2^53, so exact as a float.)
        if self.reach == 0 && i + 1 >= w && self.trailing as f64 <= self.limit {
            self.reach = i as u64 + 1;
        }
    }

    /// The run's `runs` entry, as repetition `rep`.
    pub fn finish(&self, rep: u32) -> [u64; 5] {
        let reach = if self.reach == 0 {
            self.episodes as u64 + 1
        } else {
            self.reach
        };
        [rep as u64, self.first, self.last, self.all, reach]
    }
}

/// Two `subgoal_runs` lists (sorted by state) as one, adding the runs of a state in both.
fn add_runs(a: &[[u64; 2]], b: &[[u64; 2]]) -> Vec<[u64; 2]> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i][0] < b[j][0]) {
            out.push(a[i]);
            i += 1;
        } else if i == a.len() || b[j][0] < a[i][0] {
            out.push(b[j]);
            j += 1;
        } else {
            out.push([a[i][0], a[i][1] + b[j][1]]);
            i += 1;
            j += 1;
        }
    }
    out
}

impl SetSums {
    pub fn zero(name: &str, episodes: usize) -> SetSums {
        SetSums {
            name: name.to_string(),
            steps: vec![0; episodes],
            steps_sq: vec![0; episodes],
            capped: vec![0; episodes],
            subgoals: 0,
            subgoal_runs: Vec::new(),
            runs: Vec::new(),
        }
    }

    /// Adds one repetition's metrics (a [`RunTally::finish`]).
    pub fn record_run(&mut self, run: [u64; 5]) {
        self.runs = merge_runs(&self.runs, &[run]);
    }

    /// Adds one repetition's subgoals (distinct states).
    pub fn record_subgoals(&mut self, goals: &[StateId]) {
        // (Sorted as StateIds here and as usizes in `Results::from_partial`, sorts the
        // crate already has: another element type would add its own copy of the sort
        // to the wasm module, ≈ 4 KB.)
        let mut sorted = goals.to_vec();
        crate::sort::sort(&mut sorted);
        debug_assert!(sorted.windows(2).all(|w| w[0] < w[1]), "subgoals repeat");
        let mine: Vec<[u64; 2]> = sorted.iter().map(|g| [g.0 as u64, 1]).collect();
        self.subgoals += goals.len() as u64;
        self.subgoal_runs = add_runs(&self.subgoal_runs, &mine);
    }

    /// Adds one episode's outcome.
    #[inline]
    pub fn record(&mut self, episode: usize, steps: u32, capped: bool) {
        let x = steps as u64;
        self.steps[episode] += x;
        self.steps_sq[episode] += x * x;
        self.capped[episode] += capped as u64;
    }

    /// Adds another's sums (of other repetitions of the same set).
    pub(crate) fn add(&mut self, o: &SetSums) {
        for (a, b) in self.steps.iter_mut().zip(&o.steps) {
            *a += b;
        }
        for (a, b) in self.steps_sq.iter_mut().zip(&o.steps_sq) {
            *a += b;
        }
        for (a, b) in self.capped.iter_mut().zip(&o.capped) {
            *a += b;
        }
        self.subgoals += o.subgoals;
        self.subgoal_runs = add_runs(&self.subgoal_runs, &o.subgoal_runs);
        self.runs = merge_runs(&self.runs, &o.runs);
    }
}

/// Sums over some repetitions of an experiment.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Partial {
    /// The repetitions covered, as sorted, disjoint, non-adjacent [start, end) ranges.
    pub reps: Vec<[u32; 2]>,
    /// Per set: its sums over every run. Under `held-out` a repetition has one run
    /// per test destination, and run j of repetition r is keyed r × G + j in `runs`
    /// (G test destinations), so the pooled sample is every (repetition, test
    /// destination) pair.
    pub sets: Vec<SetSums>,
    /// Under `held-out`, per test destination in order: its cell and the sets' sums of
    /// its runs alone (keyed by repetition). Empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub goals: Vec<GoalSums>,
}

crate::de::json_struct!(Partial {
    reps: required,
    sets: required,
    goals: default,
});

/// One test destination's sums ([`Partial::goals`]).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSums {
    /// `[row, col]`.
    pub cell: [u64; 2],
    pub sets: Vec<SetSums>,
}

crate::de::json_struct!(GoalSums {
    cell: required,
    sets: required
});

/// The cells of an experiment's test destinations, `[row, col]`.
fn goal_cells(exp: &Experiment) -> Vec<[u64; 2]> {
    if exp.protocol() != super::transfer::Protocol::HeldOut {
        return Vec::new();
    }
    exp.goals()
        .iter()
        .map(|g| [g.cell.row as u64, g.cell.col as u64])
        .collect()
}

impl Partial {
    /// Empty sums for the experiment's sets, covering no repetition.
    pub fn zero(exp: &Experiment) -> Partial {
        let sets: Vec<SetSums> = exp
            .sets
            .iter()
            .map(|s| SetSums::zero(&s.name, exp.agent.episodes as usize))
            .collect();
        Partial {
            reps: Vec::new(),
            goals: goal_cells(exp)
                .into_iter()
                .map(|cell| GoalSums {
                    cell,
                    sets: sets.clone(),
                })
                .collect(),
            sets,
        }
    }

    /// Number of repetitions covered.
    pub fn n_reps(&self) -> u64 {
        self.reps.iter().map(|r| (r[1] - r[0]) as u64).sum()
    }

    /// Checks that a partial (e.g. from JSON) fits the experiment: same sets in the same
    /// order, one entry per episode, ranges inside 0..repetitions, sums within what the
    /// covered repetitions can produce.
    pub fn check(&self, exp: &Experiment) -> Result<()> {
        let cells = goal_cells(exp);
        if self.goals.len() != cells.len()
            || self.goals.iter().zip(&cells).any(|(g, c)| g.cell != *c)
        {
            return Err(Error::InvalidRequest(format!(
                "partial result: its test destinations differ from the request's ({} of them)",
                cells.len()
            )));
        }
        let per = exp.runs_per_rep() as u64;
        self.check_sets(&self.sets, exp, per)?;
        for g in &self.goals {
            self.check_sets(&g.sets, exp, 1)?;
        }
        // The pooled sums are the test destinations' together.
        if !self.goals.is_empty() {
            for (i, s) in self.sets.iter().enumerate() {
                let mut sum = SetSums::zero(&s.name, s.steps.len());
                for g in &self.goals {
                    let mut one = g.sets[i].clone();
                    one.runs.clear();
                    sum.add(&one);
                }
                if sum.steps != s.steps
                    || sum.steps_sq != s.steps_sq
                    || sum.capped != s.capped
                    || sum.subgoals != s.subgoals
                    || sum.subgoal_runs != s.subgoal_runs
                {
                    return Err(Error::InvalidRequest(format!(
                        "partial result: the pooled sums of {:?} are not its test destinations' together",
                        s.name
                    )));
                }
            }
        }
        Ok(())
    }

    /// [`Partial::check`] of one list of sets' sums, `per` runs a repetition.
    fn check_sets(&self, sets: &[SetSums], exp: &Experiment, per: u64) -> Result<()> {
        let bad = |why: String| Err(Error::InvalidRequest(format!("partial result: {why}")));
        if sets.len() != exp.sets.len() || sets.iter().zip(&exp.sets).any(|(a, b)| a.name != b.name)
        {
            return bad("its option sets differ from the request's".into());
        }
        let e = exp.agent.episodes as usize;
        if sets
            .iter()
            .any(|s| s.steps.len() != e || s.steps_sq.len() != e || s.capped.len() != e)
        {
            return bad(format!("it must have {e} entries per episode array"));
        }
        let mut last = None;
        for r in &self.reps {
            if r[0] >= r[1] || r[1] > exp.repetitions || last.is_some_and(|l| r[0] <= l) {
                return bad(format!(
                    "repetition ranges must be sorted, disjoint and within 0..{}",
                    exp.repetitions
                ));
            }
            last = Some(r[1]);
        }
        let n = self.n_reps() * per;
        let cap = exp.agent.cap as u64;
        for s in sets {
            let runs = &s.subgoal_runs;
            let total: u128 = runs.iter().map(|r| r[1] as u128).sum();
            if runs.windows(2).any(|w| w[0][0] >= w[1][0])
                || runs
                    .iter()
                    .any(|r| r[1] == 0 || r[1] > n || r[0] > u32::MAX as u64)
                || total != s.subgoals as u128
            {
                return bad(format!(
                    "the subgoal runs of {:?} are not {n} repetitions' distinct subgoals (sorted by state, each in 1..={n} runs, adding up to Σ |subgoals| = {})",
                    s.name, s.subgoals
                ));
            }
            for i in 0..e {
                let (x, xx, c) = (s.steps[i], s.steps_sq[i], s.capped[i]);
                // n episodes of 0..=cap steps each, c of them exactly cap: Σx ≤ n·cap,
                // c·cap ≤ Σx, x ≤ x² ≤ cap·x term by term, and (Σx)² ≤ n·Σx² (Cauchy–
                // Schwarz, which the standard error's square root relies on). In 128 bits.
                let (x, xx, c, n, cap) = (x as u128, xx as u128, c as u128, n as u128, cap as u128);
                if x > n * cap || c > n || c * cap > x || xx < x || xx > cap * x || x * x > n * xx {
                    return bad(format!(
                        "episode {} of {:?} has sums no {n} repetitions can give (Σ steps {x}, Σ steps² {xx}, capped {c}, cap {cap})",
                        i + 1,
                        s.name
                    ));
                }
            }
            self.check_runs(s, exp, per)?;
        }
        Ok(())
    }

    /// Checks one set's per-run metrics: one entry per repetition covered, in order, each
    /// a run of `exp` can give, adding up to the episode sums.
    fn check_runs(&self, s: &SetSums, exp: &Experiment, per: u64) -> Result<()> {
        let e = exp.agent.episodes as u64;
        let k = (SUMMARY_EPISODES as u64).min(e);
        let w = (exp.window as u64).clamp(1, e.max(1));
        let cap = exp.agent.cap as u64;
        if s.steps.len() as u64 != e {
            return Err(Error::InvalidRequest(format!(
                "partial result: it must have {e} entries per episode array"
            )));
        }
        let covered = self
            .reps
            .iter()
            .flat_map(|r| r[0] as u64 * per..r[1] as u64 * per);
        let keys_ok =
            s.runs.len() as u64 == self.n_reps() * per && s.runs.iter().map(|r| r[0]).eq(covered);
        if !keys_ok {
            let covered = match per {
                1 => format!("repetition covered ({})", self.n_reps()),
                _ => format!(
                    "run covered ({} repetitions × {per} test destinations)",
                    self.n_reps()
                ),
            };
            return Err(Error::InvalidRequest(format!(
                "partial result: the runs of {:?} must have one entry per {covered}, in order",
                s.name
            )));
        }
        for r in &s.runs {
            let [rep, first, last, all, reach] = *r;
            let ok = first <= all
                && last <= all
                && all <= e * cap
                && first <= k * cap
                && last <= k * cap
                && ((w..=e).contains(&reach) || reach == e + 1);
            if !ok {
                return Err(Error::InvalidRequest(format!(
                    "partial result: repetition {rep} of {:?} has metrics no run can give (first {first}, last {last}, all {all}, reach {reach}; {e} episodes, cap {cap})",
                    s.name
                )));
            }
        }
        let total = |i: usize| s.runs.iter().map(|r| r[i] as u128).sum::<u128>();
        let k = k as usize;
        let steps = |v: &[u64]| v.iter().map(|&x| x as u128).sum::<u128>();
        let eu = e as usize;
        if total(RUN_ALL) != steps(&s.steps)
            || total(RUN_FIRST) != steps(&s.steps[..k])
            || total(RUN_LAST) != steps(&s.steps[eu - k..])
        {
            return Err(Error::InvalidRequest(format!(
                "partial result: the runs of {:?} do not add up to its episodes' sums of steps",
                s.name
            )));
        }
        Ok(())
    }

    /// Adds the sums of `o` (other repetitions of the same experiment, checked by the
    /// caller) to these, the covered ranges left as they are.
    pub(crate) fn add_sums(&mut self, o: &Partial) {
        for (a, b) in self.sets.iter_mut().zip(&o.sets) {
            a.add(b);
        }
        for (ga, gb) in self.goals.iter_mut().zip(&o.goals) {
            for (a, b) in ga.sets.iter_mut().zip(&gb.sets) {
                a.add(b);
            }
        }
    }

    /// Adds another partial's sums; their repetitions must not overlap.
    pub fn merge(&mut self, o: &Partial) -> Result<()> {
        if self.sets.len() != o.sets.len()
            || self
                .sets
                .iter()
                .zip(&o.sets)
                .any(|(a, b)| a.name != b.name || a.steps.len() != b.steps.len())
            || self.goals.len() != o.goals.len()
            || self
                .goals
                .iter()
                .zip(&o.goals)
                .any(|(a, b)| a.cell != b.cell)
        {
            return Err(Error::InvalidRequest(
                "partial results of different experiments cannot be merged".into(),
            ));
        }
        let mut ranges: Vec<[u32; 2]> = self.reps.iter().chain(&o.reps).copied().collect();
        crate::sort::sort(&mut ranges);
        let mut merged: Vec<[u32; 2]> = Vec::with_capacity(ranges.len());
        for r in ranges {
            match merged.last_mut() {
                Some(l) if r[0] < l[1] => {
                    return Err(Error::InvalidRequest(format!(
                        "partial results overlap: repetitions {}..{} are in two of them",
                        r[0],
                        r[1].min(l[1])
                    )))
                }
                Some(l) if r[0] == l[1] => l[1] = r[1],
                _ => merged.push(r),
            }
        }
        self.add_sums(o);
        self.reps = merged;
        Ok(())
    }
}

/// One `experiment-slice` result: the sums of some repetitions ([`Partial`]), the
/// fingerprint of the request they were computed for, a digest of both, and, for a
/// slice the work counter stopped, why and which repetitions are left
/// ([`Stopped`]). Every merge checks it the same way ([`SliceResult::check`]):
/// `experiment-merge`, `sweep merge` and `sweep status`.
///
/// The digest is FNV-1a (64 bits) of the result's JSON without `digest` and `stopped`,
/// as the stages write it (keys sorted): `{"fingerprint":…,"reps":…,"sets":[…]}`. Any
/// one changed character changes it (each step of FNV-1a is a bijection of the state),
/// so an edited number or range is caught; it is no signature (anyone can compute it
/// again), which is what `sweep merge --verify` is for.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SliceResult {
    pub fingerprint: String,
    pub reps: Vec<[u32; 2]>,
    pub sets: Vec<SetSums>,
    /// Under `held-out`: the test destinations' sums ([`Partial::goals`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub goals: Vec<GoalSums>,
    /// Absent in the results of versions before digests.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub digest: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped: Option<Stopped>,
}

/// Why a slice stopped before all its repetitions, and which are left to run.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stopped {
    pub why: String,
    /// The repetitions not in the result, as sorted disjoint [start, end) ranges.
    pub remaining: Vec<[u32; 2]>,
}

/// What is wrong with a slice result, in the terms of [`SliceResult::check`] (each
/// caller words it for its place: `partials[3]`, a file).
#[derive(Clone, Debug, PartialEq)]
pub enum SliceProblem {
    /// No digest: a result of an earlier version.
    NoDigest,
    /// Computed for another request (its fingerprint differs).
    Foreign,
    /// Its content is not what its digest was computed of.
    Altered,
    /// Sums or ranges no run of the request can give (the message of [`Partial::check`]).
    Implausible(String),
}

impl std::fmt::Display for SliceProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SliceProblem::NoDigest => f.write_str(
                "has no digest: it was computed by an earlier version of options-playground; run its slice again",
            ),
            SliceProblem::Foreign => {
                f.write_str("was computed for another request (its fingerprint differs)")
            }
            SliceProblem::Altered => f.write_str(
                "does not match its digest: its content was changed after it was computed; run its slice again",
            ),
            SliceProblem::Implausible(m) => f.write_str(m),
        }
    }
}

/// What a slice result's digest is of.
#[derive(Serialize)]
struct Content<'a> {
    fingerprint: &'a str,
    reps: &'a [[u32; 2]],
    sets: &'a [SetSums],
    #[serde(skip_serializing_if = "<[GoalSums]>::is_empty")]
    goals: &'a [GoalSums],
}

impl<'a> Content<'a> {
    fn of(r: &'a SliceResult) -> Content<'a> {
        Content {
            fingerprint: &r.fingerprint,
            reps: &r.reps,
            sets: &r.sets,
            goals: &r.goals,
        }
    }
}

/// The digest of a slice result's content (see [`SliceResult`]).
pub fn slice_digest(
    fingerprint: &str,
    reps: &[[u32; 2]],
    sets: &[SetSums],
    goals: &[GoalSums],
) -> String {
    // Through a Value, as the stages write results: keys sorted.
    let text = serde_json::to_value(Content {
        fingerprint,
        reps,
        sets,
        goals,
    })
    .map(|v| v.to_string())
    .unwrap_or_default();
    digest_of(&text)
}

/// The digest of a slice result's content given as its JSON text (keys sorted, without
/// `digest` and `stopped`): FNV-1a, 64 bits, as 16 hex digits.
pub fn digest_of(content_json: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in content_json.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The checks every merge makes of a slice result before adding it, in this order: it
/// has a `digest`, it was computed for the request of fingerprint `expected` (its own
/// is `fingerprint`), its content (`content_json`, its JSON without digest and stopped)
/// is what its digest was computed of, and its sums `p` are ones its repetitions of
/// `exp` can give ([`Partial::check`]). [`SliceResult::check`] and `experiment-merge`
/// (which reads partials as JSON trees) both call it.
pub fn check_slice(
    p: &Partial,
    fingerprint: &str,
    digest: Option<&str>,
    content_json: impl FnOnce() -> String,
    exp: &Experiment,
    expected: &str,
) -> std::result::Result<(), SliceProblem> {
    let Some(digest) = digest else {
        return Err(SliceProblem::NoDigest);
    };
    if fingerprint != expected {
        return Err(SliceProblem::Foreign);
    }
    if digest != digest_of(&content_json()) {
        return Err(SliceProblem::Altered);
    }
    p.check(exp)
        .map_err(|e| SliceProblem::Implausible(e.message()))
}

impl SliceResult {
    /// The result of a slice's run, with its digest.
    pub fn new(partial: Partial, fingerprint: String, stopped: Option<Stopped>) -> SliceResult {
        let digest = Some(slice_digest(
            &fingerprint,
            &partial.reps,
            &partial.sets,
            &partial.goals,
        ));
        SliceResult {
            fingerprint,
            reps: partial.reps,
            sets: partial.sets,
            goals: partial.goals,
            digest,
            stopped,
        }
    }

    /// Its sums.
    pub fn partial(&self) -> Partial {
        Partial {
            reps: self.reps.clone(),
            sets: self.sets.clone(),
            goals: self.goals.clone(),
        }
    }

    /// The checks every merge makes of a slice result before adding it, in this order:
    /// it has a digest, it was computed for the request of fingerprint `fingerprint`,
    /// its content is what its digest was computed of, and its sums are ones its
    /// repetitions of `exp` can give ([`Partial::check`]).
    pub fn check(
        &self,
        exp: &Experiment,
        fingerprint: &str,
    ) -> std::result::Result<(), SliceProblem> {
        check_slice(
            &self.partial(),
            &self.fingerprint,
            self.digest.as_deref(),
            || {
                let text = serde_json::to_value(Content::of(self)).map(|v| v.to_string());
                text.unwrap_or_default()
            },
            exp,
            fingerprint,
        )
    }
}

/// In how many repetitions a [`Summary::subgoal_runs`] list (`[row, col, runs]`) held
/// the cell `[row, col]` (0 if never).
pub fn runs_at(runs: &[[u64; 3]], cell: [u64; 2]) -> u64 {
    runs.iter()
        .find(|g| [g[0], g[1]] == cell)
        .map_or(0, |g| g[2])
}

/// The first `k` entries of a [`Summary::subgoal_runs`] list as "(row,col) runs, …".
pub fn top_subgoals(runs: &[[u64; 3]], k: usize) -> String {
    let top: Vec<String> = runs
        .iter()
        .take(k)
        .map(|g| format!("({},{}) {}", g[0], g[1], g[2]))
        .collect();
    top.join(", ")
}

/// The summary of one option set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Mean steps over the first `SUMMARY_EPISODES` episodes and repetitions.
    pub first: f64,
    /// Mean steps over the last `SUMMARY_EPISODES` episodes.
    pub last: f64,
    /// Mean steps over all episodes.
    pub all: f64,
    /// Fraction of all episodes that hit the cap.
    pub capped_fraction: f64,
    /// Mean number of subgoal options (|L| for L; fixed for the other sets).
    pub mean_subgoals: f64,
    /// Each subgoal the set held in some repetition, as `[row, col, repetitions]`, most
    /// frequent first (then by row and column): what L (or R) was across the runs, e.g.
    /// how often the destination was one of its subgoals.
    pub subgoal_runs: Vec<[u64; 3]>,
    /// The number of episodes `first` and `last` average.
    pub summary_episodes: u32,
    /// The per-run metrics' means with their intervals and paired tests (see
    /// [`super::intervals`]).
    pub intervals: SetIntervals,
    /// Protocol `switch`: mean steps per episode before the switch (episodes
    /// 0..switch_episode; absent when there are none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub before_switch: Option<f64>,
    /// Protocol `switch`: mean steps per episode from the switch on (absent when the
    /// switch is at the last episode's end).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub after_switch: Option<f64>,
}

/// A metric's mean over the runs, its interval, and how it compares with the other
/// sets' (paired tests, Holm-corrected over the metric's comparisons).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Interval {
    pub mean: f64,
    pub lower: f64,
    pub upper: f64,
    /// Whether the set has the lowest mean of the metric (the first such set).
    pub best: bool,
    /// Whether it differs significantly from A's (null for A, or without a set A).
    pub vs_a: Option<bool>,
    /// Whether it differs significantly from the best set's (null for the best).
    pub vs_best: Option<bool>,
}

/// A set's per-run metrics: mean steps per episode over the first and the last
/// `summary_episodes` episodes and over all, the area under the curve (Σ steps over
/// all episodes: `all` × episodes), and the episodes to near-optimal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SetIntervals {
    pub first: Interval,
    pub last: Interval,
    pub all: Interval,
    pub auc: Interval,
    /// The first episode at which the run's trailing mean over `window` episodes is at
    /// most (1 + reach_within) × the optimal expected steps; episodes + 1 for a run that
    /// never gets there.
    pub reach: Interval,
    /// The runs that got there.
    pub reached: u64,
}

/// How the intervals and tests of [`Results`] were computed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IntervalMethod {
    /// "percentile bootstrap".
    pub kind: &'static str,
    pub level: f64,
    pub resamples: u32,
    /// "paired sign-flip permutation test, two-sided, Holm-corrected per metric".
    pub test: &'static str,
    /// Up to this many non-zero differences the test enumerates every sign vector.
    pub exact_up_to: u32,
    /// Random sign vectors beyond (p = (b + 1)/(m + 1)).
    pub permutations: u32,
    /// Significant: Holm-adjusted p below this (1 − level).
    pub alpha: f64,
    pub reach_within: f64,
}

/// One paired comparison of two sets on one metric.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// "first", "last", "all" (also the area under the curve's) or "reach".
    pub metric: &'static str,
    pub set: String,
    pub against: String,
    /// Why it is compared: "A" (each set against A) or "best" (against the set with
    /// the lowest mean).
    pub role: &'static str,
    /// Mean over runs of the set's metric minus the other's.
    pub difference: f64,
    pub p: f64,
    /// Whether p is exact (every sign vector enumerated).
    pub exact: bool,
    /// Holm-adjusted over the metric's comparisons.
    pub p_holm: f64,
    pub significant: bool,
}

/// The results of one option set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SetResult {
    pub name: String,
    /// Per episode: mean steps over the repetitions.
    pub mean: Vec<f64>,
    /// Per episode: the standard error of that mean (0 with one repetition).
    pub stderr: Vec<f64>,
    /// Per episode: the mean over the trailing window of `mean` (shorter at the start).
    pub smoothed: Vec<f64>,
    pub summary: Summary,
    /// Per repetition, its metrics as integers: what the paired tests read, so that a
    /// consumer of the results (the paper's claims, a user's own test) can pair sets.
    pub per_run: PerRun,
}

/// A set's metrics per repetition, in repetition order, as integer step counts: Σ steps
/// over the first and over the last `summary_episodes` episodes and over all, and the
/// episode it first came near-optimal (episodes + 1 for never). Under `held-out` a
/// repetition's entry sums its runs on every test destination (pooled results) or is its
/// one run (per destination), as the intervals take them (decisions row 92).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PerRun {
    pub first: Vec<u64>,
    pub last: Vec<u64>,
    pub all: Vec<u64>,
    pub reach: Vec<u64>,
}

impl PerRun {
    /// The metrics of `s`'s runs, `cluster` consecutive runs (one repetition's) summed.
    fn of(s: &SetSums, cluster: usize) -> PerRun {
        let col = |at: usize| -> Vec<u64> {
            (s.runs.chunks(cluster.max(1)))
                .map(|c| c.iter().map(|r| r[at]).sum())
                .collect()
        };
        PerRun {
            first: col(RUN_FIRST),
            last: col(RUN_LAST),
            all: col(RUN_ALL),
            reach: col(RUN_REACH),
        }
    }

    /// The metric of `METRICS`' position `m`.
    fn metric(&self, m: usize) -> &[u64] {
        [&self.first, &self.last, &self.all, &self.reach][m]
    }
}

/// The results of an experiment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Results {
    pub episodes: u32,
    pub repetitions: u32,
    pub window: u32,
    pub sets: Vec<SetResult>,
    pub intervals: IntervalMethod,
    /// Every paired comparison, by metric (first, last, all, reach), then each set
    /// against A, then against the best.
    pub comparisons: Vec<Comparison>,
    /// The transfer protocol (`same-task`, `held-out`).
    #[serde(skip_serializing_if = "is_same_task")]
    pub protocol: super::transfer::Protocol,
    /// Under `held-out`: the runs pooled in `sets` (repetitions × test destinations).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runs: Option<u64>,
    /// Under `held-out`: the results per test destination, in the request's order
    /// (`sets` pools them).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub goals: Vec<GoalResult>,
    /// Under `switch`: the cell `[row, col]` the destination moves to (given or drawn).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub switch_goal: Option<[u64; 2]>,
}

fn is_same_task(p: &super::transfer::Protocol) -> bool {
    *p == super::transfer::Protocol::SameTask
}

/// One test destination's results under `held-out`: its sets over its runs alone
/// (one per repetition), their intervals and comparisons.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GoalResult {
    /// `[row, col]`.
    pub destination: [u64; 2],
    pub sets: Vec<SetResult>,
    pub comparisons: Vec<Comparison>,
}

/// The metrics tested, with their position in a `runs` entry and the divisor of
/// their mean (per episode).
const METRICS: [(&str, usize); 4] = [
    ("first", RUN_FIRST),
    ("last", RUN_LAST),
    ("all", RUN_ALL),
    ("reach", RUN_REACH),
];

/// FNV-1a of a set's name, the label of its comparisons' random stream.
fn name_label(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The intervals and comparisons of complete sums (checked: every set has `cluster`
/// runs per repetition, `n` in all): per set its [`SetIntervals`], and every
/// comparison. The bootstrap and the paired tests take a repetition's runs together
/// (their sum is one unit: a cluster bootstrap and a sign flip per repetition), since
/// the runs of one repetition share its demonstrations and options; with one run per
/// repetition that is the runs themselves.
fn intervals_of(
    exp: &Experiment,
    p: &[SetSums],
    n: u64,
    cluster: u64,
) -> (Vec<SetIntervals>, Vec<Comparison>, Vec<PerRun>) {
    let level = exp.intervals.level;
    let alpha = 1.0 - level;
    let n = n as f64;
    let e = exp.agent.episodes as usize;
    let k = (SUMMARY_EPISODES as usize).min(e) as f64;
    let per = [k, k, e as f64, 1.0];
    let runs: Vec<PerRun> = p.iter().map(|s| PerRun::of(s, cluster as usize)).collect();
    let cols = |s: usize, m: usize| runs[s].metric(m);
    let flat: Vec<&[u64]> = (0..p.len())
        .flat_map(|s| (0..METRICS.len()).map(move |m| (s, m)))
        .map(|(s, m)| cols(s, m))
        .collect();
    let bounds = bootstrap_sums(&flat, level, exp.seed);
    let total = |s: usize, m: usize| cols(s, m).iter().sum::<u64>();
    let a = p.iter().position(|s| s.name == "A");
    let mut comparisons = Vec::new();
    // Per set and metric: [best, vs_a, vs_best].
    let mut marks = vec![[(false, None, None); 4]; p.len()];
    for (m, &(metric, _)) in METRICS.iter().enumerate() {
        let best = (0..p.len()).min_by_key(|&s| total(s, m)).unwrap_or(0);
        let mut pairs: Vec<(usize, usize, &'static str)> = Vec::new();
        if let Some(a) = a {
            pairs.extend((0..p.len()).filter(|&s| s != a).map(|s| (s, a, "A")));
        }
        // (When A is the best, its comparisons are the ones against the best too.)
        if a != Some(best) {
            pairs.extend(
                (0..p.len())
                    .filter(|&s| s != best && Some(s) != a)
                    .map(|s| (s, best, "best")),
            );
        }
        let tests: Vec<(f64, bool, i64)> = pairs
            .iter()
            .map(|&(x, y, _)| {
                let d: Vec<i64> = cols(x, m)
                    .iter()
                    .zip(cols(y, m))
                    .map(|(&u, &v)| u as i64 - v as i64)
                    .collect();
                let label = crate::rng::derive_seed(
                    m as u64,
                    &[name_label(&p[x].name), name_label(&p[y].name)],
                );
                let (pv, exact) = sign_flip_p(&d, exp.seed, label);
                (pv, exact, d.iter().sum())
            })
            .collect();
        let adjusted = holm(&tests.iter().map(|t| t.0).collect::<Vec<_>>());
        marks[best][m].0 = true;
        for (i, &(x, y, role)) in pairs.iter().enumerate() {
            let significant = adjusted[i] < alpha;
            if role == "A" {
                marks[x][m].1 = Some(significant);
                if x == best {
                    marks[y][m].2 = Some(significant);
                }
                if y == best {
                    marks[x][m].2 = Some(significant);
                }
            } else {
                marks[x][m].2 = Some(significant);
            }
            comparisons.push(Comparison {
                metric,
                set: p[x].name.clone(),
                against: p[y].name.clone(),
                role,
                difference: tests[i].2 as f64 / (n * per[m]),
                p: tests[i].0,
                exact: tests[i].1,
                p_holm: adjusted[i],
                significant,
            });
        }
    }
    let sets = (0..p.len())
        .map(|s| {
            let iv = |m: usize, scale: f64, mark_of: usize| {
                let [lo, hi] = bounds[s * METRICS.len() + m];
                let d = n * scale;
                let (best, vs_a, vs_best) = marks[s][mark_of];
                Interval {
                    mean: total(s, m) as f64 / d,
                    lower: lo as f64 / d,
                    upper: hi as f64 / d,
                    best,
                    vs_a,
                    vs_best,
                }
            };
            let e1 = e as u64 + 1;
            SetIntervals {
                first: iv(0, k, 0),
                last: iv(1, k, 1),
                all: iv(2, e as f64, 2),
                auc: iv(2, 1.0, 2),
                reach: iv(3, 1.0, 3),
                reached: p[s].runs.iter().filter(|r| r[RUN_REACH] != e1).count() as u64,
            }
        })
        .collect();
    (sets, comparisons, runs)
}

fn sum(v: &[u64]) -> u64 {
    v.iter().sum()
}

impl Results {
    /// The final numbers from sums covering every repetition exactly once; `coords`
    /// are the MDP's cells by state ([`crate::mdp::Mdp::coords`]), for the subgoals.
    pub fn from_partial(exp: &Experiment, p: &Partial, coords: &[Coord]) -> Result<Results> {
        if p.reps != [[0, exp.repetitions]] {
            return Err(Error::InvalidRequest(format!(
                "the partial results cover repetitions {:?}, not exactly 0..{}",
                p.reps, exp.repetitions
            )));
        }
        let per = exp.runs_per_rep() as u64;
        let (sets, comparisons) = Results::sets_of(exp, p, &p.sets, per, coords)?;
        let goals = p
            .goals
            .iter()
            .map(|g| {
                let (sets, comparisons) = Results::sets_of(exp, p, &g.sets, 1, coords)?;
                Ok(GoalResult {
                    destination: g.cell,
                    sets,
                    comparisons,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let held_out = exp.protocol() == super::transfer::Protocol::HeldOut;
        Ok(Results {
            episodes: exp.agent.episodes,
            repetitions: exp.repetitions,
            window: exp.window,
            sets,
            intervals: IntervalMethod {
                kind: "percentile bootstrap",
                level: exp.intervals.level,
                resamples: BOOTSTRAP_RESAMPLES as u32,
                test: "paired sign-flip permutation test, two-sided, Holm-corrected per metric",
                exact_up_to: EXACT_MAX as u32,
                permutations: PERMUTATIONS,
                alpha: 1.0 - exp.intervals.level,
                reach_within: exp.intervals.reach_within,
            },
            comparisons,
            protocol: exp.protocol(),
            runs: held_out.then(|| exp.runs()),
            goals,
            switch_goal: (exp.protocol() == super::transfer::Protocol::Switch)
                .then(|| exp.goals().first())
                .flatten()
                .map(|g| [g.cell.row as u64, g.cell.col as u64]),
        })
    }

    /// The results of one list of sets' sums of `p` (the pooled ones or one test
    /// destination's), `per` runs a repetition.
    fn sets_of(
        exp: &Experiment,
        p: &Partial,
        sums: &[SetSums],
        per: u64,
        coords: &[Coord],
    ) -> Result<(Vec<SetResult>, Vec<Comparison>)> {
        let r = exp.repetitions as u64 * per;
        let rf = r as f64;
        let e = exp.agent.episodes as usize;
        let w = (exp.window as usize).min(e);
        let k = (SUMMARY_EPISODES as usize).min(e);
        // (The intervals read one run per repetition of every set.)
        for s in sums {
            p.check_runs(s, exp, per)?;
        }
        let (mut intervals, comparisons, mut per_run) = intervals_of(exp, sums, r, per);
        let switch = (exp.protocol() == super::transfer::Protocol::Switch)
            .then_some(exp.transfer.switch_episode as usize);
        let sets = sums
            .iter()
            .zip(intervals.drain(..).zip(per_run.drain(..)))
            .map(|(s, (intervals, per_run))| {
                let by_state = s
                    .subgoal_runs
                    .iter()
                    .map(|&[g, n]| match coords.get(g as usize) {
                        Some(c) => Ok([c.row as u64, c.col as u64, n]),
                        None => Err(Error::InvalidRequest(format!(
                            "partial result: subgoal state {g} of {:?} is not a state of this world ({} states)",
                            s.name,
                            coords.len()
                        ))),
                    })
                    .collect::<Result<Vec<_>>>()?;
                // Most runs first, then in state order (row-major, as states are numbered):
                // one key (fewer runs, then index) per entry. Runs ≤ MAX_REPETITIONS (the
                // partial is checked) and there are at most 128² states, so keys < 2^28.
                let len = by_state.len();
                let mut keys: Vec<usize> = by_state
                    .iter()
                    .enumerate()
                    .map(|(i, g)| (MAX_REPETITIONS as usize).saturating_sub(g[2] as usize) * len + i)
                    .collect();
                crate::sort::sort(&mut keys);
                let subgoal_runs: Vec<[u64; 3]> = keys.iter().map(|k| by_state[k % len]).collect();
                let mean: Vec<f64> = s.steps.iter().map(|&x| x as f64 / rf).collect();
                let stderr = s
                    .steps
                    .iter()
                    .zip(&s.steps_sq)
                    .map(|(&x, &xx)| {
                        if r < 2 {
                            return 0.0;
                        }
                        // R·Σx² − (Σx)² ≥ 0, exactly, in 128 bits; var = that / (R(R−1)).
                        let num = r as u128 * xx as u128 - x as u128 * x as u128;
                        (num as f64 / (rf * rf * (rf - 1.0))).sqrt()
                    })
                    .collect();
                let mut smoothed = Vec::with_capacity(e);
                let mut acc = 0u64;
                for i in 0..e {
                    acc += s.steps[i];
                    if i >= w {
                        acc -= s.steps[i - w];
                    }
                    let len = (i + 1).min(w) as f64;
                    smoothed.push(acc as f64 / (rf * len));
                }
                let per = |v: &[u64]| sum(v) as f64 / (rf * v.len() as f64);
                Ok(SetResult {
                    name: s.name.clone(),
                    mean,
                    stderr,
                    smoothed,
                    summary: Summary {
                        first: per(&s.steps[..k]),
                        last: per(&s.steps[e - k..]),
                        all: per(&s.steps),
                        capped_fraction: sum(&s.capped) as f64 / (rf * e as f64),
                        mean_subgoals: s.subgoals as f64 / rf,
                        subgoal_runs,
                        summary_episodes: k as u32,
                        intervals,
                        before_switch: switch.and_then(|n| (n > 0).then(|| per(&s.steps[..n]))),
                        after_switch: switch.and_then(|n| (n < e).then(|| per(&s.steps[n..]))),
                    },
                    per_run,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok((sets, comparisons))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::{AgentParams, SetSpec};

    fn exp(reps: u32, episodes: u32) -> Experiment {
        Experiment {
            sets: vec![SetSpec::named("A").unwrap()],
            agent: AgentParams {
                episodes,
                ..Default::default()
            },
            repetitions: reps,
            window: 2,
            ..Default::default()
        }
    }

    /// Records repetition `r` of set 0: its episodes' steps and whether each was capped.
    fn record_rep(p: &mut Partial, e: &Experiment, r: u32, episodes: &[(u32, bool)]) {
        let mut t = RunTally::new(e.agent.episodes, e.window, None);
        for (i, &(x, c)) in episodes.iter().enumerate() {
            p.sets[0].record(i, x, c);
            t.episode(i, x);
        }
        p.sets[0].record_run(t.finish(r));
    }

    #[test]
    fn mean_stderr_and_window_match_a_hand_computation() {
        let e = exp(3, 3);
        let mut p = Partial::zero(&e);
        p.reps = vec![[0, 3]];
        // Episode 0: 1, 2, 3 steps → mean 2, sample var 1, stderr 1/√3.
        for (i, x) in [1, 2, 3].into_iter().enumerate() {
            record_rep(
                &mut p,
                &e,
                i as u32,
                &[(x, i == 2), (4, false), (10, false)],
            );
        }
        let r = Results::from_partial(&e, &p, &[]).unwrap();
        let s = &r.sets[0];
        assert_eq!(s.mean, vec![2.0, 4.0, 10.0]);
        assert_eq!(s.stderr[0], (1.0f64 / 3.0).sqrt());
        assert_eq!(s.stderr[1], 0.0);
        assert_eq!(s.smoothed, vec![2.0, 3.0, 7.0]);
        assert_eq!(s.summary.all, 16.0 / 3.0);
        assert_eq!(s.summary.capped_fraction, 1.0 / 9.0);
    }

    #[test]
    fn sums_no_repetitions_can_give_are_refused() {
        let mut e = exp(3, 1);
        e.agent.cap = 10;
        // Three repetitions of one episode: 4, 4 and 10 (capped) steps, recorded.
        let mut p = Partial::zero(&e);
        p.reps = vec![[0, 3]];
        for (r, (x, capped)) in [(4, false), (4, false), (10, true)].into_iter().enumerate() {
            record_rep(&mut p, &e, r as u32, &[(x, capped)]);
        }
        p.check(&e).unwrap();
        let with = |f: &dyn Fn(&mut SetSums)| {
            let mut q = p.clone();
            f(&mut q.sets[0]);
            q.check(&e)
        };
        // Equal episodes: (Σx)² = n·Σx² exactly, on the boundary, accepted.
        assert!(with(&|s| {
            (s.steps[0], s.steps_sq[0], s.capped[0]) = (12, 48, 0);
            for r in &mut s.runs {
                r[1..4].fill(4);
            }
        })
        .is_ok());
        // Hand-made impossibilities (the last three break only the bound named).
        for (x, xx, c, why) in [
            (31, 310, 3, "Σx > n·cap"),
            (18, 132, 4, "more capped than repetitions"),
            (18, 132, 2, "two capped episodes need 20 steps"),
            (18, 17, 0, "Σx² < Σx"),
            (18, 181, 0, "Σx² > cap·Σx"),
            (18, 107, 0, "(Σx)² = 324 > 3·107"),
        ] {
            let r = with(&|s| (s.steps[0], s.steps_sq[0], s.capped[0]) = (x, xx, c));
            let err = r.expect_err(why).to_string();
            assert!(
                err.contains("episode 1 of \"A\" has sums no 3 repetitions can give"),
                "{err}"
            );
        }
        // A merge of checked partials is a valid total: its standard error is finite.
        let r = Results::from_partial(&e, &p, &[]).unwrap();
        assert!(r.sets[0].stderr[0].is_finite() && r.sets[0].stderr[0] > 0.0);
    }

    #[test]
    fn overlapping_or_incomplete_partials_are_refused() {
        let e = exp(4, 2);
        let zero = [(0, false); 2];
        let mut a = Partial::zero(&e);
        a.reps = vec![[0, 2]];
        record_rep(&mut a, &e, 0, &zero);
        record_rep(&mut a, &e, 1, &zero);
        let mut b = Partial::zero(&e);
        b.reps = vec![[1, 3]];
        assert!(a.clone().merge(&b).is_err());
        b.reps = vec![[2, 3]];
        record_rep(&mut b, &e, 2, &zero);
        a.merge(&b).unwrap();
        assert_eq!(a.reps, vec![[0, 3]]);
        assert!(Results::from_partial(&e, &a, &[]).is_err());
        let mut c = Partial::zero(&e);
        c.reps = vec![[3, 4]];
        record_rep(&mut c, &e, 3, &zero);
        a.merge(&c).unwrap();
        assert_eq!(a.reps, vec![[0, 4]]);
        assert!(Results::from_partial(&e, &a, &[]).is_ok());
    }

    #[test]
    fn subgoal_runs_count_repetitions_per_subgoal_across_any_split() {
        let e = exp(3, 1);
        let g = |v: &[u32]| v.iter().map(|&x| StateId(x)).collect::<Vec<_>>();
        // Repetitions 0, 1, 2 hold {5, 2}, {2}, {7, 5, 2}: state 2 in 3 runs, 5 in 2, 7 in 1.
        let mut whole = Partial::zero(&e);
        whole.reps = vec![[0, 3]];
        for (r, goals) in [g(&[5, 2]), g(&[2]), g(&[7, 5, 2])].into_iter().enumerate() {
            whole.sets[0].record_subgoals(&goals);
            record_rep(&mut whole, &e, r as u32, &[(0, false)]);
        }
        assert_eq!(whole.sets[0].subgoal_runs, vec![[2, 3], [5, 2], [7, 1]]);
        assert_eq!(whole.sets[0].subgoals, 6);
        whole.check(&e).unwrap();
        // The same repetitions in two slices, merged in the other order.
        let (mut a, mut b) = (Partial::zero(&e), Partial::zero(&e));
        a.reps = vec![[0, 2]];
        a.sets[0].record_subgoals(&g(&[5, 2]));
        a.sets[0].record_subgoals(&g(&[2]));
        record_rep(&mut a, &e, 1, &[(0, false)]);
        record_rep(&mut a, &e, 0, &[(0, false)]);
        b.reps = vec![[2, 3]];
        b.sets[0].record_subgoals(&g(&[7, 5, 2]));
        record_rep(&mut b, &e, 2, &[(0, false)]);
        b.merge(&a).unwrap();
        assert_eq!(b, whole);
        // Cells of states 0..8 in a 3-column grid: state s at (s / 3, s % 3). Most
        // frequent first.
        let coords: Vec<Coord> = (0..9)
            .map(|s| Coord {
                row: s / 3,
                col: s % 3,
            })
            .collect();
        let r = Results::from_partial(&e, &whole, &coords).unwrap();
        assert_eq!(
            r.sets[0].summary.subgoal_runs,
            vec![[0, 2, 3], [1, 2, 2], [2, 1, 1]]
        );
        assert_eq!(r.sets[0].summary.mean_subgoals, 2.0);
        // A state the world does not have is refused, not dropped.
        let err = Results::from_partial(&e, &whole, &coords[..6])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("subgoal state 7 of \"A\" is not a state of this world (6 states)"),
            "{err}"
        );
    }

    /// The digest of a result is FNV-1a of its JSON (keys sorted) without `digest`,
    /// computed here by hand; any one number or range changed changes it.
    #[test]
    fn a_slice_result_s_digest_catches_any_change_of_its_content() {
        let e = exp(3, 2);
        let mut p = Partial::zero(&e);
        p.reps = vec![[0, 2]];
        // Repetition 0 takes 7 and 3 steps, repetition 1 none (neither gets near the
        // optimum: reach = episodes + 1 = 3).
        record_rep(&mut p, &e, 0, &[(7, false), (3, false)]);
        record_rep(&mut p, &e, 1, &[(0, false), (0, false)]);
        let r = SliceResult::new(p.clone(), "00ff".into(), None);
        let text = r#"{"fingerprint":"00ff","reps":[[0,2]],"sets":[{"capped":[0,0],"name":"A","runs":[[0,10,10,10,3],[1,0,0,0,3]],"steps":[7,3],"steps_sq":[49,9],"subgoal_runs":[],"subgoals":0}]}"#;
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
        assert_eq!(r.digest, Some(format!("{h:016x}")));
        // Written and read back (as a file or a merge request carries it): unchanged.
        let back: SliceResult = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(back, r);
        assert_eq!(r.check(&e, "00ff"), Ok(()));
        assert_eq!(r.check(&e, "00fe"), Err(SliceProblem::Foreign));
        let mut q = r.clone();
        q.sets[0].steps[0] = 8;
        assert_eq!(q.check(&e, "00ff"), Err(SliceProblem::Altered));
        let mut q = r.clone();
        q.reps = vec![[0, 3]];
        assert_eq!(q.check(&e, "00ff"), Err(SliceProblem::Altered));
        let mut q = r.clone();
        q.digest = None;
        assert_eq!(q.check(&e, "00ff"), Err(SliceProblem::NoDigest));
        // A forger who computes the digest again still meets the plausibility checks.
        let mut q = r.clone();
        q.sets[0].capped[0] = 3;
        q.digest = Some(slice_digest(&q.fingerprint, &q.reps, &q.sets, &q.goals));
        assert!(
            matches!(q.check(&e, "00ff"), Err(SliceProblem::Implausible(m)) if m.contains("episode 1"))
        );
    }

    #[test]
    fn subgoal_runs_no_repetitions_can_give_are_refused() {
        let e = exp(3, 1);
        let mut p = Partial::zero(&e);
        p.reps = vec![[0, 3]];
        for r in 0..3 {
            p.sets[0].record_subgoals(&[StateId(4), StateId(1)]);
            record_rep(&mut p, &e, r, &[(0, false)]);
        }
        p.check(&e).unwrap();
        for (runs, subgoals, why) in [
            (vec![[1, 4], [4, 2]], 6, "a subgoal in 4 of 3 runs"),
            (vec![[4, 3], [1, 3]], 6, "not sorted by state"),
            (vec![[1, 3], [1, 3]], 6, "a state twice"),
            (vec![[1, 3], [4, 0]], 3, "a subgoal in no run"),
            (
                vec![[1, 3], [4, 3]],
                5,
                "runs not adding up to Σ |subgoals|",
            ),
            (
                vec![],
                6,
                "subgoals without runs (a partial from before the runs were kept)",
            ),
        ] {
            let mut q = p.clone();
            q.sets[0].subgoal_runs = runs;
            q.sets[0].subgoals = subgoals;
            let err = q.check(&e).expect_err(why).to_string();
            assert!(
                err.contains("the subgoal runs of \"A\" are not 3 repetitions' distinct subgoals"),
                "{why}: {err}"
            );
        }
    }
}
