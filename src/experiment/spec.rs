//! What an experiment is: option sets, agent parameters, repetitions, and the knobs of
//! the per-repetition demonstrations and options; with its limits.

use super::intervals::IntervalParams;
use super::transfer::{Protocol, TestGoal, TransferParams};
use crate::agents::{check_sets, AgentParams, SetSpec, Subgoals, MAX_OPTIONS};
use crate::demos::{DemoParams, Demonstration};
use crate::error::{Error, Result};
use crate::mdp::{Mdp, StateId};
use crate::options::KeptBank;
use crate::plan::PlanParams;
use crate::schema::{Int, Num};

/// Most repetitions of one experiment.
pub const MAX_REPETITIONS: u32 = 10_000;
/// The most work one run may do (an experiment or a slice of one, each of `paper`'s six,
/// a `train`, a `discover` call): 10^11 work units, a unit being one primitive step of
/// the learning loop (≈ 10 ns on one core, so ≈ 15 minutes). A run's agent steps count
/// one unit each, its learner's goal solves [`LEARNER_UNITS_PER_GOAL_STATE`] per goal
/// and state, and the discovery methods what their files say (`work`, `least_work`,
/// the `*_counted` functions of `crate::discover`). What a run is certain to do is
/// checked before it starts ([`Experiment::check_work`]); the rest is counted as it is
/// done (`experiment::work::WorkCounter`), and the run stops once the count passes the
/// limit. A `paper` run's six setups share one limit.
pub const MAX_WORK: u64 = 100_000_000_000;
/// The learner's goal solves in work units per goal solved (from an empty bank) and
/// state of the world
/// (`cargo run --release --example bench_work`: ≈ 3 on open worlds, ≈ 10–20 on the pond
/// rooms, whose solves take more sweeps).
pub const LEARNER_UNITS_PER_GOAL_STATE: u64 = 10;
/// The learner's work besides its goal solves, per call, in work units: states² /
/// this (its policy bank, half a byte per goal and state, counted as made afresh;
/// measured as above, ≈ states² / 43 on the open 128² world, less where the bank is
/// kept).
pub const LEARNER_STATES2_PER_UNIT: u64 = 40;

/// A lower work limit set by tests (0: none); see [`lower_max_work_for_tests`].
static TEST_MAX_WORK: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The work limit of a run: [`MAX_WORK`], or the lower one a test set.
pub fn max_work() -> u64 {
    match TEST_MAX_WORK.load(std::sync::atomic::Ordering::Relaxed) {
        0 => MAX_WORK,
        n => n.min(MAX_WORK),
    }
}

/// For tests only: lowers [`max_work`] for this process (0 restores it; it is never
/// raised), so that tests run the limit's code paths on small worlds. The command line
/// sets it from the environment variable `OPTIONS_PLAYGROUND_TEST_MAX_WORK`.
#[doc(hidden)]
pub fn lower_max_work_for_tests(units: u64) {
    TEST_MAX_WORK.store(units, std::sync::atomic::Ordering::Relaxed);
}

/// [`max_work`] as messages write it, with its time where it is the default.
pub fn max_work_text() -> String {
    let w = max_work();
    if w == MAX_WORK {
        format!("{w:.0e} work units (≈ 15 minutes on one core)")
    } else {
        format!("{w:e} work units (lowered for a test)")
    }
}

/// Largest trailing window of the smoothed curve.
pub const MAX_WINDOW: u32 = 100_000;
/// Episodes at each end that the summary averages (fewer if the run is shorter).
pub const SUMMARY_EPISODES: u32 = 20;
/// The partial sums of squared steps must stay exact in a JSON number: reps·cap² ≤ 2^53.
pub const MAX_EXACT: u64 = 1 << 53;

/// The range of `repetitions`.
pub const REPETITIONS: Int = Int::between(1, MAX_REPETITIONS as u64);
/// The range of `window`.
pub const WINDOW: Int = Int::between(1, MAX_WINDOW as u64);
/// The range of `option_reward`.
pub const OPTION_REWARD: Num = Num {
    min: 0.0,
    max: crate::mdp::MAX_REWARD,
    min_open: true,
    max_open: false,
    allowed: "must be in (0, 1e9]",
};
/// The range of `random_subgoals` (R and A+R stay within [`MAX_OPTIONS`]).
pub const RANDOM_SUBGOALS: Int = Int::between(1, MAX_OPTIONS as u64 - 4);

crate::schema::params! {
    /// How often an experiment repeats and how its curves are smoothed: top-level keys
    /// of the experiment requests.
    pub struct RepeatParams {
        help: "How often an experiment repeats and how its curves are smoothed (§4.2).",
        errors: "",
    }
    repetitions: u32 = 200, REPETITIONS.shape(),
        "Independent runs; each draws fresh demonstrations and learns fresh options (§4.2: 200).";
    window: u32 = 20, WINDOW.shape(),
        "Trailing window, in episodes, of the smoothed curve (§4.2: 20).";
}

crate::schema::params! {
    /// How the options of the sets other than L are built: top-level keys of `train`,
    /// the experiments and `discover`.
    pub struct SetParams {
        help: "How the options of the hand-made, random and discovered subgoals are built (§3, §4.2).",
        errors: "",
    }
    option_reward: f64 = 50.0, OPTION_REWARD.shape(),
        "Reward c on entering the subgoal in the goal MDP each option's policy solves (§3: 50).";
    random_subgoals: u32 = 4, RANDOM_SUBGOALS.shape(),
        "How many random subgoals the sets R and A+R have.";
}

/// The learner of subgoals from demonstrations (the options stage, §3): given the
/// policy bank its thread keeps between repetitions (a learner may ignore it), the MDP,
/// one repetition's demonstrations and that repetition's seed, the subgoals of L and
/// how many goals a call with an empty bank solves (for the work counter, which counts
/// each repetition as if it ran alone: the same whatever the bank held).
pub type Learner<'a> =
    &'a (dyn Fn(&mut KeptBank, &Mdp, &[Demonstration], u64) -> Result<(Vec<StateId>, u64)> + Sync);

/// One experiment on one world (the world itself is the caller's: grid, destination,
/// dynamics and hand-made subgoals come with the MDP).
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    pub sets: Vec<SetSpec>,
    pub agent: AgentParams,
    /// Independent runs; each draws fresh demonstrations and learns fresh options.
    pub repetitions: u32,
    /// Trailing window of the smoothed curve (the paper's 20).
    pub window: u32,
    /// The demonstrations of each repetition (paper: 4).
    pub demos: DemoParams,
    /// Value-iteration settings for the expert and for the options' policies.
    pub plan: PlanParams,
    /// The reward c on entering a subgoal in the goal MDP an option's policy solves
    /// (paper: 50).
    pub option_reward: f64,
    /// How many random subgoals R has.
    pub random_subgoals: u32,
    /// The discovery methods of the sets V, DD, B, E and C.
    pub discover: crate::discover::DiscoverParams,
    /// The intervals' level and the near-optimal target ([`super::intervals`]).
    pub intervals: IntervalParams,
    /// The transfer protocol ([`super::transfer`]).
    pub transfer: TransferParams,
    /// The test destinations of the `held-out` protocol, in order; the one switch
    /// goal of `switch`; none under `same-task`.
    pub test_goals: Vec<TestGoal>,
    pub seed: u64,
}

impl Default for Experiment {
    fn default() -> Self {
        let (repeat, set) = (RepeatParams::default(), SetParams::default());
        Experiment {
            sets: ["A", "H", "L", "A+H", "A+L"]
                .iter()
                .map(|n| SetSpec::named(n).expect("built-in"))
                .collect(),
            agent: AgentParams::default(),
            repetitions: repeat.repetitions,
            window: repeat.window,
            demos: DemoParams::default(),
            plan: PlanParams::default(),
            option_reward: set.option_reward,
            random_subgoals: set.random_subgoals,
            discover: crate::discover::DiscoverParams::default(),
            intervals: IntervalParams::default(),
            transfer: TransferParams::default(),
            test_goals: Vec::new(),
            seed: 0,
        }
    }
}

impl Experiment {
    /// Checks every limit (see the constants of this module and of `agents`).
    pub fn validate(&self, n_hand: usize) -> Result<()> {
        self.agent.validate()?;
        self.demos.validate()?;
        self.plan.validate()?;
        check_sets(&self.sets, n_hand)?;
        for s in &self.sets {
            if let Subgoals::Custom(g) = &s.subgoals {
                if g.len() + if s.primitives { 4 } else { 0 } > MAX_OPTIONS {
                    return Err(Error::InvalidRequest(format!(
                        "option set {:?} has more than {MAX_OPTIONS} options",
                        s.name
                    )));
                }
            }
        }
        self.repeat_params().validate()?;
        self.set_params().validate()?;
        self.intervals.validate()?;
        self.transfer.validate()?;
        if !super::transfer::TRANSFER {
            if self.transfer.protocol != Protocol::SameTask {
                let name = self.transfer.protocol.name();
                return Err(super::transfer::lacking(&format!("protocol \"{name}\"")));
            }
            if !self.test_goals.is_empty() {
                return Err(super::transfer::lacking("test_goals"));
            }
        }
        match (self.protocol(), self.goals().len()) {
            (Protocol::Switch, 1) if self.transfer.switch_episode > self.agent.episodes => {
                return Err(Error::param(
                    "switch_episode",
                    self.transfer.switch_episode,
                    format!(
                        "must be at most agent.episodes = {} (the switch must fall within the run)",
                        self.agent.episodes
                    ),
                ));
            }
            (Protocol::Switch, 1) => {}
            (Protocol::Switch, _) => {
                return Err(Error::InvalidRequest(
                    "protocol \"switch\" needs switch_goal: a cell [row, col] or {\"draw\": 1}".into(),
                ))
            }
            (Protocol::HeldOut, 0) => {
                return Err(Error::InvalidRequest(
                    "protocol \"held-out\" needs test_goals: a list of cells [[row, col], …] or {\"draw\": k}".into(),
                ))
            }
            (Protocol::SameTask, 1..) => {
                return Err(Error::InvalidRequest(
                    "test_goals is read by protocol \"held-out\" only: give protocol \"held-out\" or leave test_goals out".into(),
                ))
            }
            _ => {}
        }
        // Only the sets of builds with `discover` read it (a build without keeps the
        // default and leaves the methods out).
        #[cfg(feature = "discover")]
        self.discover.validate()?;
        let cap = self.agent.cap as u64;
        let reps = self.runs();
        if reps * cap * cap > MAX_EXACT {
            return Err(Error::param(
                "repetitions × test goals × agent.cap²",
                reps * cap * cap,
                "must be at most 2^53 so that the sums of squared steps stay exact",
            ));
        }
        Ok(())
    }

    /// Refuses an experiment certain to do more than [`max_work`] on `mdp`
    /// ([`Experiment::least_work`]), before anything runs. Only a lower bound can refuse
    /// here: what the work really is (how long episodes are, whether the learner's
    /// end-state shortcut applies, how fast an eigensolve converges) is known only as
    /// the run goes, and is counted then.
    pub fn check_work(&self, mdp: &Mdp) -> Result<()> {
        self.check_work_in(mdp, "experiment", max_work())
    }

    /// [`Experiment::check_work`] for a run of `place` (`train`, `paper`) within
    /// `limit` (at most [`max_work`]: what a `paper` run's earlier setups left).
    pub fn check_work_in(&self, mdp: &Mdp, place: &'static str, limit: u64) -> Result<()> {
        let (least, parts) = self.least_work(mdp)?;
        if least <= limit.min(max_work()) {
            return Ok(());
        }
        Err(Error::too_large(
            place,
            format!(
                "at least {least:.2e} work units ({})",
                parts.join(", plus ")
            ),
            if limit < max_work() {
                format!(
                    "what is left of {} after the setups before it",
                    max_work_text()
                )
            } else {
                max_work_text()
            },
            if place == "train" {
                "agent.episodes (or the world's size)"
            } else {
                "repetitions (or agent.episodes, the sets, the world's size)"
            },
        ))
    }

    /// The least work the experiment does on `mdp`, whatever its random draws, in work
    /// units, and its parts (for a message): every episode of every set and repetition
    /// takes at least one step (a start can be next to the destination), and each
    /// discovery method of the sets its least work (its row's `least_work`, of the
    /// variant `discover` names: B's betweenness exactly, the eigensolves of E, C and EX
    /// at their fewest steps, V's and DD's ranking), once for a
    /// method built from the world, per repetition for one rebuilt in each. The
    /// learner's can be a single goal solve (the end-state shortcut), so it counts
    /// nothing here.
    pub fn least_work(&self, mdp: &Mdp) -> Result<(u64, Vec<String>)> {
        let reps = self.repetitions as u64;
        let agents = reps
            .saturating_mul(self.runs_per_rep() as u64)
            .saturating_mul(self.sets.len() as u64)
            .saturating_mul(self.agent.episodes as u64);
        let mut parts = vec![if self.protocol() != Protocol::HeldOut {
            format!(
                "repetitions × sets × agent.episodes, an episode taking at least one step: {agents:.2e}"
            )
        } else {
            format!(
                "repetitions × test goals × sets × agent.episodes, an episode taking at least one step: {agents:.2e}"
            )
        }];
        let mut total = agents;
        let mut methods: Vec<crate::discover::Method> = Vec::new();
        for s in &self.sets {
            if let Subgoals::Discovered(m) = s.subgoals {
                if !methods.contains(&m) {
                    methods.push(m);
                }
            }
        }
        if methods.is_empty() {
            return Ok((total, parts));
        }
        let g = crate::discover::Graph::of_mdp(mdp)?;
        for m in methods {
            let row = m.row();
            let once = (row.least_work)(mdp, &g, &self.discover);
            let w = if row.per_repetition() {
                once.saturating_mul(reps)
            } else {
                once
            };
            total = total.saturating_add(w);
            parts.push(format!("{}: {w:.2e}", row.noun));
        }
        Ok((total, parts))
    }

    /// The agent runs of one set per repetition: one per test destination under
    /// `held-out`, else one.
    pub fn runs_per_rep(&self) -> u32 {
        match self.protocol() {
            Protocol::HeldOut => self.goals().len().max(1) as u32,
            Protocol::SameTask | Protocol::Switch => 1,
        }
    }

    /// The runs of one set over all repetitions (the pooled results' sample):
    /// repetitions × [`Experiment::runs_per_rep`].
    pub fn runs(&self) -> u64 {
        self.repetitions as u64 * self.runs_per_rep() as u64
    }

    /// The experiment's repetitions and window.
    pub fn repeat_params(&self) -> RepeatParams {
        RepeatParams {
            repetitions: self.repetitions,
            window: self.window,
        }
    }

    /// The experiment's option reward and number of random subgoals.
    pub fn set_params(&self) -> SetParams {
        SetParams {
            option_reward: self.option_reward,
            random_subgoals: self.random_subgoals,
        }
    }

    /// The transfer protocol as this build runs it: `same-task` in a build without
    /// feature `transfer` (whose [`Experiment::validate`] refuses any other), so that
    /// the other protocols' code is left out of it.
    pub fn protocol(&self) -> Protocol {
        if super::transfer::TRANSFER {
            self.transfer.protocol
        } else {
            Protocol::SameTask
        }
    }

    /// The test destinations (or the switch goal) as this build reads them: none in a
    /// build without feature `transfer` (see [`Experiment::protocol`]).
    pub fn goals(&self) -> &[TestGoal] {
        if super::transfer::TRANSFER {
            &self.test_goals
        } else {
            &[]
        }
    }

    /// Whether some set needs demonstrations and the learner (L, A+L).
    pub fn needs_learner(&self) -> bool {
        self.sets.iter().any(|s| s.subgoals == Subgoals::Learned)
    }

    /// Whether some set reads each repetition's demonstrations (L, V, DD and their
    /// unions with A).
    pub fn needs_demos(&self) -> bool {
        self.sets.iter().any(|s| match s.subgoals {
            Subgoals::Learned => true,
            Subgoals::Discovered(m) => m.per_repetition(),
            _ => false,
        })
    }
}
