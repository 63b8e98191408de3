//! Running an experiment's repetitions, on one thread or several.
//!
//! Random streams (all derived with [`derive_seed`] from the request seed):
//! - repetition r: `rep_seed = derive_seed(seed, [REPETITION, r])`. Its demonstrations
//!   are `demos::generate(…, rep_seed)`, the learner gets `rep_seed`, and R's subgoals
//!   come from the stream (rep_seed, RANDOM_SUBGOALS). So L and A∪L (and R and A∪R)
//!   use the same subgoals within a repetition, as in the paper's comparison.
//! - the agent of set `o` in repetition r: `derive_seed(seed, [AGENT, label(o), r])`,
//!   `label` being FNV-1a of the set's name: start states, exploration and noise.
//!
//! A repetition's numbers depend on nothing else, so any split of the repetitions
//! across threads or Web Workers gives the same sums ([`super::stats`]).
//!
//! Options are built one subgoal at a time and memoised per subgoal for the whole run
//! (as §3 suggests): an option's policy then depends on its subgoal alone, not on which
//! other subgoals it was batched with or which thread built it first.
//!
//! Threads: `std::thread::scope`, repetitions handed out one at a time from an atomic
//! counter (the costs of repetitions vary). On wasm there are no threads: one loop.
//! Each thread keeps the learner's policy bank across its repetitions (a
//! [`KeptBank`]); the caller's own, given to [`Runner::run_kept`], goes to the first
//! thread and comes back, so a caller that runs again (the page's worker, slice after
//! slice) solves no goal twice.
//! Cancellation: the loop checks the cancel flag before every episode.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};

use super::spec::{Experiment, Learner, LEARNER_STATES2_PER_UNIT, LEARNER_UNITS_PER_GOAL_STATE};
use super::stats::{Partial, RunTally, SetSums, Stopped};
use super::transfer::Protocol;
pub use super::work::{Ledger, WorkCounter, DISCOVER_LOWER};
use crate::agents::{
    dedup_subgoals, random_subgoals, Agent, Method, SetSpec, Subgoals, Tables, MAX_OPTIONS,
};
use crate::demos;
use crate::discover::{Build, Charge, Picked};
use crate::error::{Error, Result};
use crate::mdp::start_states;
use crate::mdp::{Mdp, StateId};
use crate::options::KeptBank;
use crate::options::{build_options, Initiation, OptionDef};
use crate::plan::{Plan, Planner};
use crate::rng::{derive_seed, stream, Rng};

/// Cancellation and progress for long runs.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Set it (from any thread) to stop; the run returns [`Error::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// Advanced by the episodes an agent has finished: when one repetition of a set
    /// ends, and within a long one after every [`REPORT_STEPS`] primitive steps (so
    /// threads hardly ever contend on it, and a run of one long repetition still moves).
    pub progress: Option<&'a AtomicU64>,
    /// Called (on the running thread) after each advance of `progress`: how wasm, where
    /// nothing else runs during the call, tells the page.
    pub on_progress: Option<&'a (dyn Fn() + Sync)>,
}

impl std::fmt::Debug for Control<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("cancel", &self.cancel)
            .field("progress", &self.progress)
            .field("on_progress", &self.on_progress.is_some())
            .finish()
    }
}

/// Within a set's repetition, progress is reported after at least this many primitive
/// steps (≈ 10–20 ms of one core's work).
pub const REPORT_STEPS: u64 = 1 << 20;

/// One agent's episodes as they finish ([`Control::tally`]).
pub struct Tally<'c, 'a> {
    ctl: &'c Control<'a>,
    reported: u64,
    steps: u64,
}

impl Tally<'_, '_> {
    /// Episode `e` (0-based) took `steps`: progress advances once REPORT_STEPS steps
    /// have gathered since it last did.
    pub fn episode(&mut self, e: u32, steps: u32) {
        self.steps += steps as u64;
        if self.steps >= REPORT_STEPS {
            self.ctl.advance(e as u64 + 1 - self.reported);
            (self.reported, self.steps) = (e as u64 + 1, 0);
        }
    }

    /// The agent has run `episodes` in all: the rest of them.
    pub fn finish(self, episodes: u32) {
        self.ctl.advance(episodes as u64 - self.reported);
    }
}

impl<'a> Control<'a> {
    /// Whether the run is to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// A tally of one agent's episodes that advances `progress` by the rule of
    /// [`REPORT_STEPS`].
    pub fn tally(&self) -> Tally<'_, 'a> {
        Tally {
            ctl: self,
            reported: 0,
            steps: 0,
        }
    }

    fn advance(&self, episodes: u64) {
        if episodes == 0 {
            return;
        }
        if let Some(p) = self.progress {
            p.fetch_add(episodes, Ordering::Relaxed);
            if let Some(f) = self.on_progress {
                f();
            }
        }
    }
}

/// The most memory the threads of one run hold of their own together (see
/// [`Runner::thread_bytes`]): 2 GB. `threads` is lowered to fit (it never changes
/// results).
pub const MAX_THREADS_BYTES: u64 = 2_000_000_000;

/// The seed of repetition `r`'s demonstrations, learning and random subgoals.
pub fn rep_seed(seed: u64, r: u32) -> u64 {
    derive_seed(seed, &[stream::REPETITION, r as u64])
}

/// The seed of the agent of `set` in repetition `r`.
pub fn agent_seed(seed: u64, set: &SetSpec, r: u32) -> u64 {
    derive_seed(seed, &[stream::AGENT, set.stream_label(), r as u64])
}

/// The subgoals drawn for one repetition.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RepSubgoals {
    pub learned: Vec<StateId>,
    pub random: Vec<StateId>,
    /// Per discovery method ([`crate::discover::METHODS`]) that reads demonstrations
    /// and is behind one of the sets: its pick from the repetition's demonstrations.
    pub picks: Vec<Option<Picked>>,
}

/// An experiment ready to run on one MDP: the expert's plan and the fixed sets' tables
/// are computed once.
pub struct Runner<'a> {
    mdp: &'a Mdp,
    exp: &'a Experiment,
    hand: Vec<StateId>,
    learner: Option<Learner<'a>>,
    plan: Option<Plan>,
    candidates: Vec<StateId>,
    /// Per set: its tables when they are the same in every repetition.
    fixed: Vec<Option<Tables>>,
    /// Under `held-out`, per test destination and set: the fixed sets' tables on the
    /// test destination's MDP (the same options as `fixed`).
    goal_fixed: Vec<Vec<Option<Tables>>>,
    /// Under `held-out`, per test destination: the near-optimal target of its runs,
    /// once computed.
    goal_targets: std::sync::OnceLock<Vec<Option<f64>>>,
    /// Options built so far, by subgoal.
    cache: Mutex<HashMap<StateId, OptionDef>>,
    /// The run's work so far.
    work: WorkCounter,
    /// The near-optimal target of the runs' metrics (see [`Runner::target`]), once
    /// computed.
    target: std::sync::OnceLock<Option<f64>>,
}

impl<'a> Runner<'a> {
    /// Checks the experiment and prepares it. `learner` is required when a set is L or
    /// A∪L.
    pub fn new(
        mdp: &'a Mdp,
        hand: &[StateId],
        exp: &'a Experiment,
        learner: Option<Learner<'a>>,
    ) -> Result<Runner<'a>> {
        Runner::counted(WorkCounter::new("experiment"), mdp, hand, exp, learner)
    }

    /// [`Runner::new`] whose work goes to `work`: its refusals then name `work`'s run
    /// (`train`), and its limit may be what earlier runs left (`paper`'s setups). What
    /// the experiment is certain to do is refused against that limit first
    /// ([`Experiment::check_work_in`]).
    pub fn counted(
        work: WorkCounter,
        mdp: &'a Mdp,
        hand: &[StateId],
        exp: &'a Experiment,
        learner: Option<Learner<'a>>,
    ) -> Result<Runner<'a>> {
        exp.validate(hand.len())?;
        exp.check_work_in(mdp, work.place(), work.limit())?;
        let (candidates, _) = start_states(mdp)?;
        if exp.needs_learner() && learner.is_none() {
            return Err(Error::InvalidRequest(
                "option set L needs a learner of options, and none is configured".into(),
            ));
        }
        let plan = if exp.needs_demos() {
            // The expert's plan: a solve, counted as a goal solve.
            work.charge(LEARNER_UNITS_PER_GOAL_STATE * mdp.n_states() as u64)?;
            Some(Planner::solve(mdp, &exp.plan)?)
        } else {
            None
        };
        let mut runner = Runner {
            mdp,
            exp,
            hand: hand.to_vec(),
            learner,
            plan,
            candidates,
            fixed: Vec::new(),
            goal_fixed: vec![Vec::new(); exp.goals().len()],
            goal_targets: std::sync::OnceLock::new(),
            cache: Mutex::new(HashMap::new()),
            work,
            target: std::sync::OnceLock::new(),
        };
        for s in &exp.sets {
            let goals = match &s.subgoals {
                Subgoals::None => Vec::new(),
                Subgoals::Hand => runner.hand.clone(),
                Subgoals::Custom(g) => g.clone(),
                Subgoals::Discovered(m) if !m.per_repetition() => {
                    let (opts, init) = runner.graph_options(*m)?;
                    runner.push_fixed(s.primitives, Some((&opts, &init)))?;
                    continue;
                }
                Subgoals::Learned | Subgoals::Random | Subgoals::Discovered(_) => {
                    runner.push_fixed(s.primitives, None)?;
                    continue;
                }
            };
            let opts = runner.options(&goals)?;
            for (i, (o, init)) in opts.iter().zip(&s.initiation).enumerate() {
                init.check(mdp, o).map_err(|e| {
                    Error::InvalidRequest(format!(
                        "option set {:?}: initiation[{i}]: {}",
                        s.name,
                        e.message()
                    ))
                })?;
            }
            runner.push_fixed(s.primitives, Some((&opts, &s.initiation)))?;
        }
        Ok(runner)
    }

    /// Adds the next set's fixed tables (`opts`: its options and their initiation sets
    /// when they are the same in every repetition), on the world's MDP and on each test
    /// destination's.
    fn push_fixed(
        &mut self,
        primitives: bool,
        opts: Option<(&[OptionDef], &[Initiation])>,
    ) -> Result<()> {
        let Some((opts, init)) = opts else {
            self.fixed.push(None);
            for g in &mut self.goal_fixed {
                g.push(None);
            }
            return Ok(());
        };
        self.fixed.push(Some(Tables::with_initiation(
            self.mdp, primitives, opts, init,
        )?));
        for (g, goal) in self.goal_fixed.iter_mut().zip(self.exp.goals()) {
            let (opts, init) = ending_at(opts, init, &goal.mdp);
            g.push(Some(Tables::with_initiation(
                &goal.mdp, primitives, &opts, &init,
            )?));
        }
        Ok(())
    }

    /// The options of a method built from the world alone (B, E, C), the same in every
    /// repetition, so computed once per experiment (its work charged to the runner's
    /// counter).
    fn graph_options(&self, m: Method) -> Result<(Vec<OptionDef>, Vec<Initiation>)> {
        let Build::World(build) = m.row().build else {
            unreachable!("per-repetition methods are built in tables_of")
        };
        let found = build(self.mdp, &self.exp.discover, &mut |u| self.work.charge(u))?;
        match &found.picked {
            Some(picked) => self.picked_options(picked, &mut |u| self.work.charge(u), false),
            None => Ok((found.options, Vec::new())),
        }
    }

    /// A pick's options: each subgoal's (memoised) option, restricted to the pick's
    /// initiation set where it gives one, with the pick's initiation sets apart from
    /// the policies' domains (`Picked::starts`; empty: none). Charged as
    /// [`Runner::options_charged`].
    fn picked_options(
        &self,
        picked: &Picked,
        charge: &mut Charge,
        alone: bool,
    ) -> Result<(Vec<OptionDef>, Vec<Initiation>)> {
        let mut opts = self.options_charged(&picked.subgoals, charge, alone)?;
        for (o, init) in opts.iter_mut().zip(&picked.initiation) {
            if let Some(init) = init {
                crate::discover::restrict(o, init);
            }
        }
        let mut starts = picked.initiation_sets(&opts);
        if !starts.is_empty() {
            starts.extend(picked.options.iter().map(|_| Initiation::Domain));
        }
        opts.extend(picked.options.iter().cloned());
        Ok((opts, starts))
    }

    /// The picks of the methods that read one repetition's demonstrations (V, DD) and
    /// are behind some set.
    fn demo_picks(
        &self,
        demos: &[crate::demos::Demonstration],
        seed: u64,
        out: &mut RepSubgoals,
        charge: &mut Charge,
    ) -> Result<()> {
        out.picks = vec![None; crate::discover::METHODS.len()];
        for m in Method::all() {
            let Build::Demos(build) = m.row().build else {
                continue;
            };
            let wanted = self
                .exp
                .sets
                .iter()
                .any(|s| s.subgoals == Subgoals::Discovered(m));
            if wanted {
                out.picks[m.index()] =
                    Some(build(self.mdp, demos, &self.exp.discover, seed, charge)?);
            }
        }
        Ok(())
    }

    /// The options to `goals`, in order, each solved alone and memoised (a goal solve
    /// charged to the runner's counter for each one not built before).
    pub fn options(&self, goals: &[StateId]) -> Result<Vec<OptionDef>> {
        self.options_charged(goals, &mut |u| self.work.charge(u), false)
    }

    /// [`Runner::options`], each goal solve charged to `charge`: with `alone`, every
    /// goal's, as a repetition running alone would solve it (so a repetition's count
    /// does not depend on what other repetitions built first), else those not built
    /// before.
    fn options_charged(
        &self,
        goals: &[StateId],
        charge: &mut Charge,
        alone: bool,
    ) -> Result<Vec<OptionDef>> {
        // A goal solve, counted as the learner's are.
        let solve = LEARNER_UNITS_PER_GOAL_STATE * self.mdp.n_states() as u64;
        let mut out = Vec::with_capacity(goals.len());
        for &g in goals {
            let hit = self
                .cache
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .get(&g)
                .cloned();
            if alone || hit.is_none() {
                charge(solve)?;
            }
            let o = match hit {
                Some(o) => o,
                None => {
                    let mut built =
                        build_options(self.mdp, &[g], self.exp.option_reward, self.exp.plan)?;
                    let o = built.pop().expect("one option per subgoal");
                    self.cache
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .insert(g, o.clone());
                    o
                }
            };
            out.push(o);
        }
        Ok(out)
    }

    pub fn experiment(&self) -> &Experiment {
        self.exp
    }

    /// The optimal expected steps per episode: the expected steps to the destination
    /// under the expert's policy (the plan of value iteration), evaluated exactly up
    /// to rounding ([`crate::plan::expected_steps`]), averaged over the start states
    /// (the agents' starts are uniform over them). `None` when the evaluation does not
    /// converge. Its work (a solve of the task plan when the experiment made none, and
    /// the evaluation's sweeps: about a goal solve's) is not charged to the work
    /// counter, so that where a limited run stops does not move (docs/decisions.md).
    pub fn optimal_steps(&self) -> Result<Option<f64>> {
        let solved;
        let plan = match &self.plan {
            Some(p) => p,
            None => {
                solved = Planner::solve(self.mdp, &self.exp.plan)?;
                &solved
            }
        };
        let (steps, _) = crate::plan::expected_steps(self.mdp, &plan.policy);
        Ok(steps.map(|t| {
            let sum: f64 = self.candidates.iter().map(|s| t[s.idx()]).sum();
            sum / self.candidates.len() as f64
        }))
    }

    /// The runs' near-optimal target: (1 + `reach_within`) × [`Runner::optimal_steps`],
    /// computed on first use.
    fn target(&self) -> Result<Option<f64>> {
        if let Some(t) = self.target.get() {
            return Ok(*t);
        }
        let within = self.exp.intervals.reach_within;
        let t = self.optimal_steps()?.map(|o| (1.0 + within) * o);
        Ok(*self.target.get_or_init(|| t))
    }

    /// Under `held-out`, per test destination: its runs' near-optimal target, as
    /// [`Runner::target`] with the test destination's MDP (its expert's plan and start
    /// states), computed on first use; not charged, as [`Runner::optimal_steps`].
    fn goal_targets(&self) -> Result<()> {
        if self.goal_targets.get().is_some() || self.exp.goals().is_empty() {
            return Ok(());
        }
        let within = self.exp.intervals.reach_within;
        let mut out = Vec::with_capacity(self.exp.goals().len());
        for g in self.exp.goals() {
            let plan = Planner::solve(&g.mdp, &self.exp.plan)?;
            let (steps, _) = crate::plan::expected_steps(&g.mdp, &plan.policy);
            let (starts, _) = start_states(&g.mdp)?;
            out.push(steps.map(|t| {
                let sum: f64 = starts.iter().map(|s| t[s.idx()]).sum();
                (1.0 + within) * sum / starts.len() as f64
            }));
        }
        let _ = self.goal_targets.set(out);
        Ok(())
    }

    /// The work counted so far (work units, see [`WorkCounter`]).
    pub fn work_used(&self) -> u64 {
        self.work.used()
    }

    /// Charges `units` of work done outside a run (`train`'s agent) to the runner's
    /// counter: its refusal once the count passes the limit.
    pub fn charge(&self, units: u64) -> Result<()> {
        self.work.charge(units)
    }

    /// Repetition `r`'s learned subgoals (if a set needs them), random ones (if a set
    /// needs them) and the picks of the methods that read demonstrations. `bank` is the
    /// learner's kept policy bank (see [`KeptBank`]). Its work is charged to the
    /// runner's counter.
    pub fn rep_subgoals(&self, r: u32, bank: &mut KeptBank) -> Result<RepSubgoals> {
        self.rep_subgoals_charged(r, bank, &mut |u| self.work.charge(u))
    }

    /// [`Runner::rep_subgoals`], its work charged to `charge` as the repetition's alone:
    /// its demonstrations' steps (and the waypoint expert's goal solves), the learner's goal solves from an empty bank (however
    /// many `bank` spares it), the picks' work.
    fn rep_subgoals_charged(
        &self,
        r: u32,
        bank: &mut KeptBank,
        charge: &mut Charge,
    ) -> Result<RepSubgoals> {
        let seed = rep_seed(self.exp.seed, r);
        let mut out = RepSubgoals::default();
        let demos = match &self.plan {
            Some(plan) => {
                // The waypoint expert solves one goal MDP per waypoint (its legs' options)
                // in every repetition, before it rolls out: charged first.
                let legs = self.exp.demos.waypoints.cells().len() as u64;
                charge(legs * LEARNER_UNITS_PER_GOAL_STATE * self.mdp.n_states() as u64)?;
                let d = demos::generate(self.mdp, plan, &self.exp.demos, seed)?.demos;
                charge(d.iter().map(|d| d.steps.len() as u64 + 1).sum())?;
                Some(d)
            }
            None => None,
        };
        if let Some(d) = &demos {
            self.demo_picks(d, seed, &mut out, charge)?;
        }
        if let (Some(learn), Some(demos), true) = (self.learner, &demos, self.exp.needs_learner()) {
            let (goals, alone) = learn(bank, self.mdp, demos, seed)?;
            let s = self.mdp.n_states() as u64;
            charge(alone * LEARNER_UNITS_PER_GOAL_STATE * s + s * s / LEARNER_STATES2_PER_UNIT)?;
            for g in &goals {
                self.mdp.check_state(g.0 as i64)?;
            }
            out.learned = dedup_subgoals(&goals);
            if out.learned.len() + 4 > MAX_OPTIONS {
                return Err(Error::InvalidRequest(format!(
                    "the learner returned {} subgoals; an option set holds at most {}",
                    out.learned.len(),
                    MAX_OPTIONS - 4
                )));
            }
        }
        if self.exp.sets.iter().any(|s| s.subgoals == Subgoals::Random) {
            let mut rng = Rng::stream(seed, &[stream::RANDOM_SUBGOALS]);
            out.random = random_subgoals(
                &self.candidates,
                self.exp.random_subgoals as usize,
                &mut rng,
            );
        }
        Ok(out)
    }

    /// The subgoals of set `i` in a repetition.
    pub fn subgoals_of(&self, i: usize, goals: &RepSubgoals) -> Vec<StateId> {
        match &self.exp.sets[i].subgoals {
            Subgoals::None => Vec::new(),
            Subgoals::Hand => self.hand.clone(),
            Subgoals::Learned => goals.learned.clone(),
            Subgoals::Random => goals.random.clone(),
            Subgoals::Custom(g) => g.clone(),
            Subgoals::Discovered(_) => match self.pick_of(i, goals) {
                Some(p) => p.subgoals.clone(),
                None => self.fixed[i]
                    .as_ref()
                    .map_or(Vec::new(), |t| t.subgoals().to_vec()),
            },
        }
    }

    /// The repetition's pick of set `i` when its method reads demonstrations (V, DD, or
    /// their unions with A).
    fn pick_of<'g>(&self, i: usize, goals: &'g RepSubgoals) -> Option<&'g Picked> {
        match self.exp.sets[i].subgoals {
            Subgoals::Discovered(m) => goals.picks.get(m.index())?.as_ref(),
            _ => None,
        }
    }

    /// Set `i`'s tables in a repetition (built now for L and R, shared otherwise; the
    /// options built charged to the runner's counter).
    pub fn tables_of(&self, i: usize, goals: &RepSubgoals) -> Result<std::borrow::Cow<'_, Tables>> {
        self.tables_of_charged(i, goals, &mut |u| self.work.charge(u))
    }

    /// [`Runner::tables_of`], the options' goal solves charged to `charge` as the
    /// repetition's alone.
    fn tables_of_charged(
        &self,
        i: usize,
        goals: &RepSubgoals,
        charge: &mut Charge,
    ) -> Result<std::borrow::Cow<'_, Tables>> {
        if let Some(t) = &self.fixed[i] {
            return Ok(std::borrow::Cow::Borrowed(t));
        }
        let (opts, init) = self.rep_options_charged(i, goals, charge)?;
        Ok(std::borrow::Cow::Owned(Tables::with_initiation(
            self.mdp,
            self.exp.sets[i].primitives,
            &opts,
            &init,
        )?))
    }

    /// The options of set `i` in a repetition, when they are not the same in every
    /// repetition (L, R, V, DD and their unions with A), charged as
    /// [`Runner::tables_of_charged`].
    fn rep_options_charged(
        &self,
        i: usize,
        goals: &RepSubgoals,
        charge: &mut Charge,
    ) -> Result<(Vec<OptionDef>, Vec<Initiation>)> {
        let subgoals = self.subgoals_of(i, goals);
        let set = &self.exp.sets[i];
        let others = self
            .pick_of(i, goals)
            .is_some_and(|p| !p.options.is_empty());
        if subgoals.is_empty() && !others && !set.primitives {
            let why = match set.subgoals {
                Subgoals::Learned => {
                    "the learner chose no subgoals (with options.noise = \"drop\" every \
                     candidate may be noise); add the primitives (e.g. \"A+L\") or keep noise points"
                }
                _ => "its method found no subgoal in that repetition's demonstrations; add the primitives (e.g. \"A+DD\")",
            };
            return Err(Error::InvalidRequest(format!(
                "option set {} is empty in a repetition: {why}",
                set.name
            )));
        }
        match self.pick_of(i, goals) {
            Some(p) => self.picked_options(p, charge, true),
            None => Ok((self.options_charged(&subgoals, charge, true)?, Vec::new())),
        }
    }

    /// Runs repetition `r` of every set: its sums, covering `[r, r + 1)`. Its work is
    /// charged to `ledger` as it goes (its agents' steps in batches of
    /// [`REPORT_STEPS`]); a charge over the limit, a cancel or `abandon()` stops it,
    /// and its sums are then dropped whole.
    fn run_rep(
        &self,
        r: u32,
        bank: &mut KeptBank,
        ctl: &Control,
        abandon: &dyn Fn() -> bool,
        ledger: &Ledger,
    ) -> Result<Partial> {
        let charge = &mut |u| ledger.charge(r, u);
        let goals = self.rep_subgoals_charged(r, bank, charge)?;
        let mut acc = Partial::zero(self.exp);
        if self.exp.goals().is_empty() {
            let target = self.target.get().copied().flatten();
            for i in 0..self.exp.sets.len() {
                let tables = self.tables_of_charged(i, &goals, charge)?;
                let run = (r, &*tables, target);
                self.run_agent(i, run, None, &mut acc.sets[i], ctl, abandon, charge)?;
            }
        } else if self.exp.protocol() == Protocol::Switch {
            // Switch: the world's destination, then the switch goal's, one agent's Q.
            let target = self.target.get().copied().flatten();
            let goal = &self.exp.goals()[0];
            for i in 0..self.exp.sets.len() {
                let (tables, after) = match &self.fixed[i] {
                    Some(t) => (
                        std::borrow::Cow::Borrowed(t),
                        std::borrow::Cow::Borrowed(
                            self.goal_fixed[0][i].as_ref().expect("fixed on every goal"),
                        ),
                    ),
                    None => {
                        let (opts, init) = self.rep_options_charged(i, &goals, charge)?;
                        let p = self.exp.sets[i].primitives;
                        let (ended, ended_init) = ending_at(&opts, &init, &goal.mdp);
                        (
                            std::borrow::Cow::Owned(Tables::with_initiation(
                                self.mdp, p, &opts, &init,
                            )?),
                            std::borrow::Cow::Owned(Tables::with_initiation(
                                &goal.mdp,
                                p,
                                &ended,
                                &ended_init,
                            )?),
                        )
                    }
                };
                let run = (r, &*tables, target);
                let sums = &mut acc.sets[i];
                self.run_agent(i, run, Some(&after), sums, ctl, abandon, charge)?;
            }
        } else {
            // Held-out: every set on each test destination, its options as built.
            let n_goals = self.exp.goals().len() as u64;
            let targets = self.goal_targets.get().cloned().unwrap_or_default();
            for i in 0..self.exp.sets.len() {
                let opts = match &self.fixed[i] {
                    Some(_) => None,
                    None => Some(self.rep_options_charged(i, &goals, charge)?),
                };
                for (j, goal) in self.exp.goals().iter().enumerate() {
                    let tables = match (&opts, &self.goal_fixed[j][i]) {
                        (Some((o, init)), _) => {
                            let (ended, ended_init) = ending_at(o, init, &goal.mdp);
                            std::borrow::Cow::Owned(Tables::with_initiation(
                                &goal.mdp,
                                self.exp.sets[i].primitives,
                                &ended,
                                &ended_init,
                            )?)
                        }
                        (None, Some(t)) => std::borrow::Cow::Borrowed(t),
                        (None, None) => unreachable!("a set is fixed or built per repetition"),
                    };
                    let target = targets.get(j).copied().flatten();
                    let episodes = self.exp.agent.episodes as usize;
                    let mut one = SetSums::zero(&self.exp.sets[i].name, episodes);
                    let run = (r, &*tables, target);
                    self.run_agent(i, run, None, &mut one, ctl, abandon, charge)?;
                    acc.goals[j].sets[i].add(&one);
                    one.runs[0][0] = r as u64 * n_goals + j as u64;
                    acc.sets[i].add(&one);
                }
            }
        }
        acc.reps = vec![[r, r + 1]];
        Ok(acc)
    }

    /// One agent of set `i` in repetition `r` on `tables` (its runs' near-optimal
    /// target `target`): its episodes added to `sums`, its run keyed `r`. With `after`
    /// (protocol `switch`), the episodes from `switch_episode` on are on `after`'s task
    /// (the switch goal's), by an agent that starts from the first one's Q.
    #[allow(clippy::too_many_arguments)]
    fn run_agent(
        &self,
        i: usize,
        (r, tables, target): (u32, &Tables, Option<f64>),
        after: Option<&Tables>,
        sums: &mut SetSums,
        ctl: &Control,
        abandon: &dyn Fn() -> bool,
        charge: &mut Charge,
    ) -> Result<()> {
        let set = &self.exp.sets[i];
        let episodes = self.exp.agent.episodes as usize;
        let seed = agent_seed(self.exp.seed, set, r);
        let mut agent = Agent::new(tables, self.exp.agent, seed);
        sums.record_subgoals(tables.subgoals());
        let before = match after {
            Some(_) => self.exp.transfer.switch_episode as usize,
            None => episodes,
        };
        let mut tally = ctl.tally();
        let cancelled = || ctl.cancelled() || abandon();
        if cancelled() {
            return Err(Error::Cancelled);
        }
        let mut steps = 0u64;
        let mut over = None;
        let mut run_tally = RunTally::new(episodes as u32, self.exp.window, target);
        let offset = std::cell::Cell::new(0u32);
        // Checked after every episode too, which stops the run there.
        let mut each = |e: u32, ep: crate::agents::Episode| {
            let e = e + offset.get();
            sums.record(e as usize, ep.steps, !ep.reached);
            run_tally.episode(e as usize, ep.steps);
            tally.episode(e, ep.steps);
            steps += ep.steps as u64;
            if steps >= REPORT_STEPS {
                if let Err(e) = charge(steps) {
                    over = Some(e);
                    return false;
                }
                steps = 0;
            }
            !cancelled()
        };
        let mut run = agent.episodes(before as u32, &mut each);
        if let (Some(t), true) = (after, run == before as u32 && before < episodes) {
            // The switch: the agent moves to the new task with its Q and its stream.
            let mut moved = agent.moved_to(t);
            offset.set(before as u32);
            run += moved.episodes((episodes - before) as u32, &mut each);
        }
        if let Some(e) = over {
            return Err(e);
        }
        charge(steps)?;
        if run < episodes as u32 {
            return Err(Error::Cancelled);
        }
        tally.finish(episodes as u32);
        sums.record_run(run_tally.finish(r));
        Ok(())
    }

    /// The memory one thread of [`Runner::run`] holds of its own, estimated: its sums
    /// (three numbers per episode and set) and, when a set is L or A+L, its learner's
    /// policy bank (half a byte per state and goal).
    pub fn thread_bytes(&self) -> u64 {
        let copies = 1 + self.exp.goals().len() as u64;
        let sums = 24 * copies * self.exp.sets.len() as u64 * self.exp.agent.episodes as u64;
        let s = self.mdp.n_states() as u64;
        let bank = if self.exp.needs_learner() {
            s * s.div_ceil(2)
        } else {
            0
        };
        sums + bank
    }

    /// The threads [`Runner::run`] uses for `n` repetitions when asked for `threads`
    /// (0: all cores): at most the cores, at most what [`MAX_THREADS_BYTES`] holds of
    /// each thread's own memory ([`Runner::thread_bytes`]), at most `n`, at least one;
    /// one on wasm. More threads than cores only add memory (`threads: 1024` once
    /// aborted after 8 s: 1 024 × 38 MB of per-thread sums).
    pub fn threads_for(&self, threads: usize, n: usize) -> usize {
        if cfg!(target_arch = "wasm32") {
            return 1;
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let asked = if threads == 0 { cores } else { threads };
        let fit = (MAX_THREADS_BYTES / self.thread_bytes().max(1)).max(1);
        asked.min(cores).min(fit as usize).clamp(1, n.max(1))
    }

    /// Runs repetitions `reps` on `threads` threads (0: all cores; never more than the
    /// cores nor than [`MAX_THREADS_BYTES`] holds; always one on wasm).
    /// The result does not depend on `threads`. Each thread keeps a policy bank of its
    /// own for the learner, dropped at the end (see [`Runner::run_kept`]).
    pub fn run(&self, reps: Range<u32>, threads: usize, ctl: &Control) -> Result<Partial> {
        self.run_kept(reps, threads, ctl, &mut KeptBank::new())
    }

    /// [`Runner::run`] with the caller's kept policy bank: the first thread uses it (and
    /// keeps what it solves in it), the others keep banks of their own for the run.
    /// A run the work counter stops is refused with its message.
    pub fn run_kept(
        &self,
        reps: Range<u32>,
        threads: usize,
        ctl: &Control,
        bank: &mut KeptBank,
    ) -> Result<Partial> {
        let ran = self.run_reps(reps.clone(), threads, ctl, bank)?;
        if let Some(e) = ran.failure {
            return Err(e);
        }
        let mut total = ran.total;
        total.reps = vec![[reps.start, reps.end]];
        Ok(total)
    }

    /// [`Runner::run_kept`], except that a run the work counter stops gives the sums of
    /// the repetitions it finished, with why it stopped and which repetitions are left
    /// (a later run of those, with a fresh counter, completes it: sums of integers merge
    /// exactly). The repetitions finished are those from the first, in order, whose
    /// work (each counted as if it ran alone) is within the limit: the same on any
    /// number of threads. Refused when it stopped before finishing any.
    pub fn run_resumable(
        &self,
        reps: Range<u32>,
        threads: usize,
        ctl: &Control,
        bank: &mut KeptBank,
    ) -> Result<(Partial, Option<Stopped>)> {
        let ran = self.run_reps(reps.clone(), threads, ctl, bank)?;
        let mut total = ran.total;
        let Some(e) = ran.failure else {
            total.reps = vec![[reps.start, reps.end]];
            return Ok((total, None));
        };
        if !WorkCounter::is_refusal(&e) || ran.done == reps.start {
            return Err(e);
        }
        let why = format!(
            "{}; this run covers repetitions {}..{} of {}..{}: run {}..{} to go on",
            e.message(),
            reps.start,
            ran.done,
            reps.start,
            reps.end,
            ran.done,
            reps.end
        );
        total.reps = vec![[reps.start, ran.done]];
        let remaining = vec![[ran.done, reps.end]];
        Ok((total, Some(Stopped { why, remaining })))
    }

    /// Runs repetitions `reps` on `threads` threads: the sums of the repetitions from
    /// the first that finished within the limit, in order, and why the run stopped
    /// before the others (the failure of the lowest repetition: an error, a cancel, or
    /// the work counter's refusal).
    ///
    /// Every repetition's work goes to one [`Ledger`], each counted as if it ran alone.
    /// A failure at repetition f lets the repetitions below f go on (a run of one
    /// thread would have finished them first) and stops those above; so which
    /// repetitions finish, and which failure is reported, is what one thread meets in
    /// order. A thread starts repetition r only within twice the threads of the first
    /// repetition not yet summed, so that few finished repetitions wait for their sums
    /// to be added in order.
    fn run_reps(
        &self,
        reps: Range<u32>,
        threads: usize,
        ctl: &Control,
        bank: &mut KeptBank,
    ) -> Result<Ran> {
        if reps.start >= reps.end || reps.end > self.exp.repetitions {
            return Err(Error::InvalidRequest(format!(
                "repetition range {}..{} must be non-empty and within 0..{}",
                reps.start, reps.end, self.exp.repetitions
            )));
        }
        // The graph methods' work, counted when the runner was made, may be over already.
        if self.work.passed() {
            return Err(self.work.refusal());
        }
        // Before the threads: every repetition reads them.
        self.target()?;
        self.goal_targets()?;
        let n = (reps.end - reps.start) as usize;
        let threads = self.threads_for(threads, n);
        let ledger = self.work.ledger(reps.clone());
        let order = Order {
            ledger: &ledger,
            ahead: 2 * threads as u32,
            horizon: AtomicU32::new(reps.end),
            next: AtomicU32::new(reps.start),
            end: reps.end,
            state: Mutex::new(Folded {
                folded: reps.start,
                total: Partial::zero(self.exp),
                pending: Vec::new(),
                failures: Vec::new(),
            }),
            moved: Condvar::new(),
        };
        if threads == 1 {
            self.work_through(&order, bank, ctl, false);
        } else {
            // The caller's bank goes to the first thread; the others start their own.
            let banks: Vec<KeptBank> = (0..threads)
                .map(|t| {
                    if t == 0 {
                        std::mem::take(bank)
                    } else {
                        KeptBank::new()
                    }
                })
                .collect();
            let kept: Vec<KeptBank> = std::thread::scope(|sc| {
                let handles: Vec<_> = banks
                    .into_iter()
                    .map(|mut bank| {
                        let order = &order;
                        sc.spawn(move || {
                            self.work_through(order, &mut bank, ctl, true);
                            bank
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                    .collect()
            });
            if let Some(first) = kept.into_iter().next() {
                *bank = first;
            }
        }
        let state = order.state.into_inner().unwrap_or_else(|p| p.into_inner());
        let failure = state
            .failures
            .into_iter()
            .min_by_key(|(r, _)| *r)
            .map(|(_, e)| e);
        Ok(Ran {
            total: state.total,
            done: state.folded,
            failure,
        })
    }

    /// One thread's share of [`Runner::run_reps`]: repetitions from `order` until none
    /// is left below the horizon. `wait`: other threads run too (wait for the sums to
    /// catch up rather than run far ahead).
    fn work_through(&self, order: &Order, bank: &mut KeptBank, ctl: &Control, wait: bool) {
        loop {
            let r = order.next.fetch_add(1, Ordering::Relaxed);
            if r >= order.end || !order.before_horizon(r) {
                return;
            }
            if wait && !order.wait_for(r, ctl) {
                if ctl.cancelled() {
                    order.failed(r, Error::Cancelled);
                }
                return;
            }
            if !order.ledger.may_start(r) {
                // The repetitions before it are over the limit: one of them fails.
                return;
            }
            let abandon = || !order.before_horizon(r);
            match self.run_rep(r, bank, ctl, &abandon, order.ledger) {
                Ok(p) => order.finished(r, p),
                // Stopped because a repetition below failed: nothing of its own.
                Err(Error::Cancelled) if !order.before_horizon(r) && !ctl.cancelled() => {}
                Err(e) => order.failed(r, e),
            }
        }
    }
}

/// `opts` (with their initiation sets `init`, empty: none) as options of the task
/// `mdp` (a test destination's): each as built, except that it ends at `mdp`'s
/// destination, which is terminal there, as every option ends at the world's
/// destination ([`crate::options::OptionDef`]), and cannot start there. With the
/// world's own destination, `opts` and `init` unchanged.
fn ending_at(
    opts: &[OptionDef],
    init: &[Initiation],
    mdp: &Mdp,
) -> (Vec<OptionDef>, Vec<Initiation>) {
    let dest = mdp.destination();
    let d = dest.idx();
    let ended = opts
        .iter()
        .map(|o| {
            let mut o = o.clone();
            o.policy[d] = crate::options::NO_ACTION;
            o.optimal[d] = Default::default();
            o
        })
        .collect();
    let init = init
        .iter()
        .map(|i| match i {
            Initiation::Domain => Initiation::Domain,
            Initiation::States(s) => {
                Initiation::States(s.iter().copied().filter(|&x| x != dest).collect())
            }
        })
        .collect();
    (ended, init)
}

/// The repetitions of one [`Runner::run_reps`] in order: which to hand out next, the
/// lowest repetition that failed so far (the horizon: no repetition from it on is
/// summed), and the sums of the repetitions finished, added in order.
struct Order<'l, 'c> {
    ledger: &'l Ledger<'c>,
    /// How far past the first repetition not yet summed a thread may start one.
    ahead: u32,
    horizon: AtomicU32,
    next: AtomicU32,
    end: u32,
    state: Mutex<Folded>,
    /// Notified when the sums or the horizon move.
    moved: Condvar,
}

/// The sums of a run's repetitions so far.
struct Folded {
    /// The first repetition not summed yet.
    folded: u32,
    total: Partial,
    /// Repetitions finished above `folded`, waiting for the ones before them.
    pending: Vec<(u32, Partial)>,
    /// The repetitions that failed, with why.
    failures: Vec<(u32, Error)>,
}

impl Order<'_, '_> {
    fn lock(&self) -> std::sync::MutexGuard<'_, Folded> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Whether repetition `r` is below every failure so far.
    fn before_horizon(&self, r: u32) -> bool {
        r < self.horizon.load(Ordering::Relaxed)
    }

    /// Waits until `r` is within [`Order::ahead`] of the first repetition not summed:
    /// false when it never will be (a failure below it, or a cancel).
    fn wait_for(&self, r: u32, ctl: &Control) -> bool {
        let mut s = self.lock();
        loop {
            if !self.before_horizon(r) || ctl.cancelled() {
                return false;
            }
            if r < s.folded.saturating_add(self.ahead) {
                return true;
            }
            // (With a timeout: a cancel from outside notifies no one.)
            s = self
                .moved
                .wait_timeout(s, std::time::Duration::from_millis(20))
                .map_or_else(|p| p.into_inner().0, |(g, _)| g);
        }
    }

    /// Repetition `r` failed with `e`: the horizon comes down to it.
    fn failed(&self, r: u32, e: Error) {
        let mut s = self.lock();
        s.failures.push((r, e));
        self.horizon.fetch_min(r, Ordering::Relaxed);
        self.moved.notify_all();
    }

    /// Repetition `r` finished with sums `p`: they are added once every repetition
    /// before it has been, each if the work up to it is within the limit (its count
    /// is then its whole work); the first that is not is the run's failure.
    fn finished(&self, r: u32, p: Partial) {
        let mut s = self.lock();
        s.pending.push((r, p));
        loop {
            let at = s.folded;
            let Some(i) = s.pending.iter().position(|(q, _)| *q == at) else {
                break;
            };
            let (_, p) = s.pending.swap_remove(i);
            if !self.before_horizon(at) {
                break;
            }
            if !self.ledger.fits_through(at) {
                s.failures.push((at, self.ledger.refusal()));
                self.horizon.fetch_min(at, Ordering::Relaxed);
                break;
            }
            s.total.add_sums(&p);
            s.folded = at + 1;
        }
        self.moved.notify_all();
    }
}

/// What [`Runner::run_reps`] gave: the sums of repetitions `start..done` (its `reps`
/// not set), and why it stopped there if `done` is not the end.
struct Ran {
    total: Partial,
    done: u32,
    failure: Option<Error>,
}
