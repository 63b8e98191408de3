//! The experiment stages: `experiment` (command line: with files), `experiment-slice`
//! (integer sums over a range of repetitions) and `experiment-merge` (slices → what
//! `experiment` gives), and what `train`, `paper` and the sweeps share with them: the
//! request's option sets, its learner and its fingerprint.
//!
//! Keys besides the world's (see `docs/agents.md` for the full reference):
//! - `sets`: `"A"`, `"H"`, `"L"`, `"R"`, `"A+H"`, `"A+L"`, `"A+R"`, or
//!   `{"name", "primitives": bool, "subgoals": [[row, col], …]}`.
//! - `agent`: {alpha, epsilon, cap, episodes, smdp, intra, interruption}.
//! - `repetitions`, `window`, `demos` {count, cap}, `plan` {…}, `option_reward` (c),
//!   `random_subgoals` (|R|), `options` (the options stage's parameters, passed as is
//!   to [`learner_from`]), `threads` (0 = all cores; never changes results).
//! - `experiment-slice`: `reps: [start, end)`; `experiment-merge`: `partials: […]`.

use serde::Serialize;
use serde_json::{Map, Value};

use super::files::{file_stem, plot_files, plot_names, Files};
use super::options::OPTIONS;
use super::request::Request;
use super::request::{default_json, key, opt, raw, request, take, take_opt, with, Flat, Group};
use super::table::SummaryTable;
use super::world::{CELLS, DEMOS, PLAN};
use super::{finish, to_value, World};
use crate::agents::AgentParams;
use crate::agents::SetSpec;
use crate::demos::{DemoParams, Demonstration};
use crate::error::{Error, Result};
use crate::experiment::intervals::IntervalParams;
use crate::experiment::paper::PAPER_SETS;
use crate::experiment::spec::{RepeatParams, SetParams};
use crate::experiment::transfer::TransferParams;
#[cfg(feature = "transfer")]
use crate::experiment::transfer::{switch_goal, test_goals, Protocol, TestGoalsSpec};
use crate::experiment::{check_slice, Experiment, Partial, Results, Runner, WorkCounter};
use crate::mdp::{Mdp, StateId};
use crate::options::{KeptBank, LearnParams};
use crate::plan::PlanParams;
use crate::schema::{obj, Describe, Field, Int, Key, Shape};

/// The range of `threads`.
pub const THREADS: Int = Int::worded(0, 1024, "must be 0 (all cores) to 1024");
/// An option set as requests name it: a built-in name or a custom set.
const SET: Shape = Shape::OneOf(&[
    Shape::Choice(crate::agents::SET_CHOICES),
    Shape::Object(OptionSetKeys::NAME),
]);

/// A custom option set as requests give it.
pub struct OptionSetKeys;

/// The keys of a custom option set.
const OPTION_SET_KEYS: &[Key] = &[
    Key::required(
        "name",
        Shape::Text,
        "The set's name in results: 1 to 64 bytes, unique, not a built-in name.",
    ),
    Key::new(
        "primitives",
        Shape::Bool,
        "Whether the four primitive actions are options of the set too.",
    ),
    Key::new(
        "subgoals",
        CELLS,
        "The cells of the set's subgoals, one option each: on the grid, not walls, distinct.",
    ),
    Key::new(
        "initiation",
        Shape::List(&CELLS, None),
        "Per subgoal, the cells where its option can start, each where the option's policy acts ([] or left out: all of them).",
    ),
];

impl Describe for OptionSetKeys {
    const NAME: &'static str = "OptionSet";

    fn help() -> &'static str {
        "A custom option set: fixed subgoals (the same in every repetition), with or without the primitives."
    }

    fn fields() -> Vec<Field> {
        // The defaults `parse_set` takes (`take` gives `T::default()`).
        let defaults = obj(vec![
            ("primitives", Value::Bool(bool::default())),
            ("subgoals", Value::Array(Vec::new())),
            ("initiation", Value::Array(Vec::new())),
        ]);
        crate::schema::fill(OPTION_SET_KEYS, &defaults)
    }
}

const AGENT: Key = Key::new(
    "agent",
    Shape::Object(AgentParams::NAME),
    "The learning agent of every set (§2.2).",
);
#[cfg(feature = "discover")]
const DISCOVER_KEY: Key = Key::new(
    "discover",
    Shape::Object(crate::discover::DiscoverParams::NAME),
    "The option-discovery methods of the sets V, DD, B, E, C and EX (and their unions with A): the discover stage's keys.",
);
pub(super) const THREADS_KEY: Key = Key::new(
    "threads",
    THREADS.shape(),
    "Threads of the command line's run, 0 for all cores; ignored in wasm and never changes results.",
);
/// The set of a `train` request.
pub(super) const SET_KEY: Key = Key::required("set", SET, "The option set of the agent (§4.2).");
const SETS_KEY: Key = Key::new(
    "sets",
    Shape::List(&SET, Some(16)),
    "The option sets compared, each learning with its own agent (§4.2).",
);
#[cfg(feature = "transfer")]
const TEST_GOALS_KEY: Key = Key::new(
    "test_goals",
    Shape::OneOf(&[CELLS, Shape::Object(DrawKeys::NAME)]),
    "Protocol held-out: test destinations, cells [[row, col], …] (open, reachable, not the destination; at most 64), {\"draw\": k} or a room's {\"room\": R}.",
);

#[cfg(feature = "transfer")]
const SWITCH_GOAL_KEY: Key = Key::new(
    "switch_goal",
    Shape::OneOf(&[Shape::Cell, Shape::Object(DrawKeys::NAME)]),
    "Protocol switch: where the destination moves, a cell [row, col] (open, reachable, not the destination), {\"draw\": 1} or {\"room\": R, \"draw\": 1}.",
);

#[cfg(feature = "transfer")]
/// `{"draw": k}` of `test_goals`.
pub struct DrawKeys;

#[cfg(feature = "transfer")]
const DRAW_KEYS: &[Key] = &[
    Key::new(
        "draw",
        Shape::Int(Int::between(1, crate::experiment::transfer::MAX_TEST_GOALS as u64)),
        "How many test destinations to draw with the seed (stream TEST_GOALS): distinct open cells of the destination's region (or room) besides it.",
    ),
    Key::new(
        "room",
        Shape::OneOf(&[Shape::Int(Int::between(0, u32::MAX as u64)), Shape::Choice(ROOMS)]),
        "Only the cells of this room: its number (rooms are the free cells' parts between the hallways, by first cell) or other; without draw, every cell.",
    ),
];

#[cfg(feature = "transfer")]
/// `room`'s word.
const ROOMS: &[(&str, &str)] = &[(
    "other",
    "Every room but the training destination's (Bacon et al. 2017: a cell of another room).",
)];

#[cfg(feature = "transfer")]
impl Describe for DrawKeys {
    const NAME: &'static str = "TestGoalDraw";

    fn help() -> &'static str {
        "Test destinations drawn with the seed: k distinct open cells of the destination's region (or of one room, or of the other rooms) besides it; a room without draw is every cell of it."
    }

    fn fields() -> Vec<Field> {
        crate::schema::fill(DRAW_KEYS, &obj(vec![]))
    }
}

const OUT_DIR: Key = Key::new(
    "out_dir",
    Shape::Text,
    "Command line only: the folder to write <name>.csv and <name>.svg to.",
);
const FILE_NAME: Key = Key::new(
    "name",
    Shape::Text,
    "The stem of the file names written to out_dir (default experiment): 1 to 64 letters, digits, dashes, underscores or dots.",
);
/// Whether files of `experiment` and `paper` may replace existing ones.
pub(super) const OVERWRITE: Key = Key::new(
    "overwrite",
    Shape::Bool,
    "Command line only: replace files of the same names in out_dir (default false: a request whose files exist is refused before its work). A symbolic link is never written through.",
);
const REP: Shape = Int::between(0, u32::MAX as u64).shape();
const REPS: Key = Key::required(
    "reps",
    Shape::List(&REP, Some(2)),
    "The repetitions [start, end) this slice runs.",
);
const PARTIALS: Key = Key::required(
    "partials",
    Shape::List(&Shape::Any, None),
    "The experiment-slice results of this request, covering every repetition once.",
);

/// The sets an experiment compares when the request names none: the paper's.
fn paper_sets() -> Value {
    Value::from(PAPER_SETS.to_vec())
}

/// A learner of subgoals as the experiment runner takes it (see
/// [`crate::experiment::Learner`]).
pub type BoxedLearner = Box<
    dyn Fn(&mut KeptBank, &Mdp, &[Demonstration], u64) -> Result<(Vec<StateId>, u64)> + Sync + Send,
>;

/// The options stage's learner (`KeptBank::learn`, §3), configured by the request's
/// `"options"` value (absent or null: the defaults). Its parameters are checked here,
/// before any repetition runs. L is the chosen subgoals (top-k cluster
/// representatives); the bank it is given is the one its thread keeps. With them it
/// gives the goals a call with an empty bank solves ([`goals_alone`]), which the work
/// counter charges whatever the bank spared.
pub fn learner_from(options: &Value) -> Result<BoxedLearner> {
    let params: crate::options::LearnParams = if options.is_null() {
        Default::default()
    } else {
        super::parse_at(options.clone(), "options")?
    };
    params.validate()?;
    Ok(Box::new(
        move |bank: &mut KeptBank, mdp: &Mdp, demos: &[Demonstration], seed: u64| {
            let l = bank.learn(mdp, demos, &params, seed)?;
            let alone = goals_alone(mdp, demos, &params, &l);
            Ok((l.chosen, alone))
        },
    ))
}

/// The goals [`KeptBank::learn`] solves for `demos` from an empty bank, which `l` (its
/// result with any bank) says: the canonical groups of the demonstrations' final states
/// where the end-state shortcut applied (each demonstration one segment to its final
/// state, which only the shortcut gives), else of every state of the demonstrated
/// components ([`crate::options::needed_goals`]).
fn goals_alone(
    mdp: &Mdp,
    demos: &[Demonstration],
    params: &LearnParams,
    l: &crate::options::Learned,
) -> u64 {
    use crate::options::{SetMode, TieBreak};
    let shortcut = params.set == SetMode::Greedy
        && params.tie_break == TieBreak::Nearest
        && l.segments.len() == demos.len()
        && l.segments.iter().zip(demos).all(|(segs, d)| {
            matches!(segs.as_slice(), [one] if one.start == 0 && one.end == d.len() && one.subgoal == Some(d.final_state))
        });
    let goals: Vec<StateId> = if shortcut {
        demos.iter().map(|d| d.final_state).collect()
    } else {
        crate::options::needed_goals(mdp, demos)
    };
    let lanes = crate::plan::LANES;
    let mut groups: Vec<usize> = goals.iter().map(|g| g.idx() / lanes).collect();
    crate::sort::sort(&mut groups);
    groups.dedup();
    (groups.len() * lanes).min(mdp.n_states()) as u64
}

/// Parses one set: a built-in name or a custom `{name, primitives, subgoals}`. `place`
/// is where the set is in the request (`set`, `sets[2]`), for cell errors.
pub(super) fn parse_set(v: Value, w: &World, place: &str) -> Result<SetSpec> {
    match v {
        Value::String(name) => SetSpec::named(&name),
        Value::Object(mut m) => {
            let name: String = take_opt(&mut m, "name")?.ok_or_else(|| {
                Error::InvalidRequest("a custom option set needs a \"name\"".into())
            })?;
            let primitives: bool = take(&mut m, "primitives")?;
            let cells: Vec<(i64, i64)> = take(&mut m, "subgoals")?;
            let starts: Vec<Vec<(i64, i64)>> = take(&mut m, "initiation")?;
            finish(m, "custom option set")?;
            let mut goals = Vec::with_capacity(cells.len());
            for (i, (r, c)) in cells.into_iter().enumerate() {
                let at = w.grid.checked_coord(r, c).map_err(|e| {
                    Error::InvalidRequest(format!("{place}.subgoals[{i}]: {e}"))
                })?;
                match w.mdp.state_at(at) {
                    Some(s) => goals.push(s),
                    None => {
                        return Err(Error::InvalidRequest(format!(
                            "subgoal {at} of option set {name:?} is on a wall"
                        )))
                    }
                }
            }
            let n_goals = goals.len();
            let set = SetSpec::custom(&name, primitives, goals, &w.mdp)?;
            if starts.is_empty() {
                return Ok(set);
            }
            if starts.len() != n_goals {
                return Err(Error::InvalidRequest(format!(
                    "{place}.initiation has {} entries for {n_goals} subgoals: give one per subgoal",
                    starts.len()
                )));
            }
            let mut initiation = Vec::with_capacity(starts.len());
            for (i, cells) in starts.into_iter().enumerate() {
                if cells.is_empty() {
                    initiation.push(crate::options::Initiation::Domain);
                    continue;
                }
                let mut states = Vec::with_capacity(cells.len());
                for (j, (r, c)) in cells.into_iter().enumerate() {
                    let at = w.grid.checked_coord(r, c).map_err(|e| {
                        Error::InvalidRequest(format!("{place}.initiation[{i}][{j}]: {e}"))
                    })?;
                    match w.mdp.state_at(at) {
                        Some(s) => states.push(s),
                        None => {
                            return Err(Error::InvalidRequest(format!(
                                "{place}.initiation[{i}][{j}]: {at} is a wall"
                            )))
                        }
                    }
                }
                initiation.push(crate::options::Initiation::states(states));
            }
            set.with_initiation(initiation, &w.mdp)
        }
        other => Err(Error::InvalidRequest(format!(
            "an option set is a name like \"A+L\" or an object {{\"name\", \"primitives\", \"subgoals\"}}, not {other}"
        ))),
    }
}

/// A hash of the request minus the keys that do not change results (`reps`,
/// `threads`, `partials`), so that partial results of different requests are not
/// merged by mistake. serde_json maps are sorted, so the text is canonical. The
/// request is normalised first: a key (or a key of an object like `agent`) written
/// with its default value, or null, is left out as if absent, so writing a default or
/// leaving it out gives the same fingerprint (and a request that writes none hashes as
/// it always did).
pub(crate) fn fingerprint(req: &Map<String, Value>) -> String {
    let mut m = req.clone();
    for k in ["reps", "threads", "partials"] {
        m.remove(k);
    }
    let defaults = obj(Parsed::fields()
        .into_iter()
        .map(|f| (f.name, f.default))
        .collect());
    let m = match strip_defaults(&Value::Object(m), &defaults) {
        Some(v) => v,
        None => Value::Object(Map::new()),
    };
    let text = format!("agents-v1 {m}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// `v` without what equals `default` (`None` when all of it does): null is absent; an
/// object loses the keys equal to the default's (recursively); numbers compare by
/// value (`20` and `20.0`).
fn strip_defaults(v: &Value, default: &Value) -> Option<Value> {
    match (v, default) {
        (Value::Null, _) => None,
        (Value::Object(m), Value::Object(d)) => {
            // Inserted one by one: collecting into a map sorts its pairs first, with a
            // copy of the standard library's stable sort the page's module would carry.
            let mut kept = Map::new();
            for (k, x) in m {
                let y = match d.get(k) {
                    Some(dx) => strip_defaults(x, dx),
                    None if x.is_null() => None,
                    None => Some(x.clone()),
                };
                if let Some(y) = y {
                    kept.insert(k.clone(), y);
                }
            }
            (!kept.is_empty()).then_some(Value::Object(kept))
        }
        (Value::Number(a), Value::Number(b)) if a == b || a.as_f64() == b.as_f64() => None,
        _ if v == default => None,
        _ => Some(v.clone()),
    }
}

request! {
    /// The keys `train` and the experiments share: how every repetition learns.
    pub(super) struct LearningKeys {
        agent: AgentParams = key(&AGENT),
        demos: DemoParams = key(&DEMOS),
        plan: PlanParams = key(&PLAN),
        set: SetParams = Flat::ALL,
        #[cfg(feature = "discover")]
        discover: crate::discover::DiscoverParams = key(&DISCOVER_KEY),
        options: Value = with(&OPTIONS, raw).or(default_json::<LearnParams>),
    }
}

impl LearningKeys {
    /// The experiment of these keys over `sets`, repeated as `repeat` says, seeded by
    /// `seed`.
    pub(super) fn experiment(
        &self,
        sets: Vec<SetSpec>,
        repeat: RepeatParams,
        seed: u64,
    ) -> Experiment {
        Experiment {
            sets,
            agent: self.agent,
            repetitions: repeat.repetitions,
            window: repeat.window,
            demos: self.demos,
            plan: self.plan,
            option_reward: self.set.option_reward,
            random_subgoals: self.set.random_subgoals,
            #[cfg(feature = "discover")]
            discover: self.discover,
            #[cfg(not(feature = "discover"))]
            discover: Experiment::default().discover,
            intervals: Default::default(),
            transfer: Default::default(),
            test_goals: Vec::new(),
            seed,
        }
    }
}

request! {
    /// The keys of an experiment besides the world's.
    pub(super) struct ExperimentKeys {
        sets: Option<Vec<Value>> = opt(&SETS_KEY).or(paper_sets),
        repeat: RepeatParams = Flat::ALL,
        intervals: IntervalParams = Flat::ALL,
        #[cfg(not(feature = "transfer"))]
        lacks_transfer: () = LacksTransfer,
        #[cfg(feature = "transfer")]
        transfer: TransferParams = Flat::ALL,
        #[cfg(not(feature = "transfer"))]
        transfer: TransferParams = Flat::only(&["protocol"]),
        #[cfg(feature = "transfer")]
        test_goals: Option<Value> = opt(&TEST_GOALS_KEY),
        #[cfg(feature = "transfer")]
        switch_goal: Option<Value> = opt(&SWITCH_GOAL_KEY),
        learning: Box<LearningKeys> = Group,
        threads: u32 = key(&THREADS_KEY),
    }
}

/// In a build without feature `transfer` (the page's first module): the refusal of a
/// request with protocol `held-out` or `switch`, or with one of their keys
/// (`switch_episode`, `test_goals`, `switch_goal`), which the build's schema does not
/// list; it names the protocol or the key and says that the build lacks it. Reads
/// nothing: `protocol` is then read as the build's one choice.
#[cfg(not(feature = "transfer"))]
struct LacksTransfer;

#[cfg(not(feature = "transfer"))]
impl super::request::Field<()> for LacksTransfer {
    fn fields(&self, _: &mut Vec<Field>) {}

    fn read(&self, req: &mut Map<String, Value>) -> Result<()> {
        use crate::experiment::transfer::lacking;
        use crate::experiment::transfer::Protocol;
        if let Some(Value::String(p)) = req.get("protocol") {
            if [Protocol::HeldOut, Protocol::Switch]
                .map(Protocol::name)
                .contains(&p.as_str())
            {
                return Err(lacking(&format!("protocol \"{p}\"")));
            }
        }
        for k in ["switch_episode", "test_goals", "switch_goal"] {
            if req.get(k).is_some_and(|v| !v.is_null()) {
                return Err(lacking(k));
            }
        }
        Ok(())
    }
}

request! {
    /// The world and the experiment: what `paper` runs of each setup, and the
    /// requests `experiment-slice` and `experiment-merge` share.
    pub(super) struct Parsed {
        world: Box<World> = Group,
        experiment: Box<ExperimentKeys> = Group,
    }
}

request! {
    /// An `experiment` request.
    pub(super) struct ExperimentRequest {
        parsed: Box<Parsed> = Group,
        out_dir: Option<String> = opt(&OUT_DIR),
        name: Option<String> = opt(&FILE_NAME),
        overwrite: bool = key(&OVERWRITE),
    }
}

request! {
    /// An `experiment-slice` request.
    pub(super) struct SliceRequest {
        parsed: Box<Parsed> = Group,
        reps: Option<(u32, u32)> = opt(&REPS),
    }
}

request! {
    /// An `experiment-merge` request.
    pub(super) struct MergeRequest {
        parsed: Box<Parsed> = Group,
        partials: Option<Vec<Value>> = opt(&PARTIALS),
    }
}

impl Parsed {
    /// The experiment the keys describe.
    pub(super) fn exp(&self) -> Result<Experiment> {
        let k = &self.experiment;
        let sets = match &k.sets {
            Some(v) => v
                .iter()
                .enumerate()
                .map(|(i, s)| parse_set(s.clone(), &self.world, &format!("sets[{i}]")))
                .collect::<Result<Vec<_>>>()?,
            None => PAPER_SETS
                .iter()
                .map(|n| SetSpec::named(n))
                .collect::<Result<_>>()?,
        };
        let mut exp = k.learning.experiment(sets, k.repeat, self.world.seed);
        exp.intervals = k.intervals;
        exp.transfer = k.transfer;
        exp.transfer.validate()?;
        #[cfg(feature = "transfer")]
        if let Some(v) = &k.test_goals {
            if exp.transfer.protocol != Protocol::HeldOut {
                return Err(Error::InvalidRequest(
                    "test_goals is read by protocol \"held-out\" only: give protocol \"held-out\" or leave test_goals out".into(),
                ));
            }
            let spec = TestGoalsSpec::from_json(v)?;
            let w = &self.world;
            exp.test_goals = test_goals(&w.grid, &w.mdp, &w.hand_subgoals, &spec, w.seed, false)?;
        }
        #[cfg(feature = "transfer")]
        if let Some(v) = &k.switch_goal {
            if exp.transfer.protocol != Protocol::Switch {
                return Err(Error::InvalidRequest(
                    "switch_goal is read by protocol \"switch\" only: give protocol \"switch\" or leave switch_goal out".into(),
                ));
            }
            let w = &self.world;
            exp.test_goals = vec![switch_goal(&w.grid, &w.mdp, &w.hand_subgoals, v, w.seed)?];
        }
        Ok(exp)
    }
}

/// An experiment request's world and experiment, checked and built.
pub(crate) struct Run {
    pub(crate) world: World,
    pub(crate) exp: Experiment,
    pub(crate) options: Value,
    threads: usize,
}

impl Run {
    pub(super) fn of(p: Parsed) -> Result<Run> {
        let exp = p.exp()?;
        let threads = THREADS.check("threads", p.experiment.threads)? as usize;
        Ok(Run {
            exp,
            options: p.experiment.learning.options,
            world: *p.world,
            threads,
        })
    }
}

/// Reads and removes the world's and the experiment's keys of `req` (as the
/// experiment stages read them) and builds the experiment.
pub(crate) fn take_experiment(req: &mut Map<String, Value>) -> Result<Run> {
    Run::of(Parsed::take(req)?)
}

/// Runs repetitions `reps` of a parsed request, the learner keeping its policy bank in
/// `bank` (see [`Runner::run_kept`]).
/// Its work goes to `work` ([`Runner::counted`]); the work it did comes back with the
/// sums.
pub(super) fn run_parsed(
    p: &Run,
    reps: Option<(u32, u32)>,
    bank: &mut KeptBank,
    work: WorkCounter,
) -> Result<(Partial, u64)> {
    let learner = learner_from(&p.options)?;
    let runner = Runner::counted(
        work,
        &p.world.mdp,
        &p.world.hand_subgoals,
        &p.exp,
        Some(&*learner),
    )?;
    let (a, b) = reps.unwrap_or((0, p.exp.repetitions));
    let partial = runner.run_kept(a..b, p.threads, &super::progress_control(), bank)?;
    Ok((partial, runner.work_used()))
}

/// The episodes `p` runs over all its repetitions, for progress.
pub(super) fn episodes_of(p: &Run) -> u64 {
    p.exp.runs() * p.exp.sets.len() as u64 * p.exp.agent.episodes as u64
}

/// The `experiment` stage.
///
/// On the command line, `out_dir` (with an optional file stem `name`, default
/// `experiment`) also writes `<name>.csv` and `<name>.svg` there, as the `paper` stage
/// does for its six, and the result gains `files`. The summary comes back as a table
/// for a terminal too.
pub(super) fn experiment_stage(
    req: Map<String, Value>,
    bank: &mut KeptBank,
    files: &mut dyn Files,
) -> Result<(Value, SummaryTable)> {
    let ExperimentRequest {
        parsed,
        out_dir,
        name,
        overwrite,
    } = ExperimentRequest::read(req, "experiment")?;
    let p = Run::of(*parsed)?;
    let stem = match (&out_dir, name) {
        (None, Some(_)) => {
            return Err(Error::InvalidRequest(
                "\"name\" names the files written to \"out_dir\": give out_dir too".into(),
            ))
        }
        (_, Some(n)) => file_stem(n)?,
        (_, None) => "experiment".to_string(),
    };
    let paths = match &out_dir {
        Some(dir) => Some(files.prepare(dir, &plot_names(&stem), overwrite)?),
        None => None,
    };
    super::PROGRESS.expect(episodes_of(&p));
    let (partial, _) = run_parsed(&p, None, bank, WorkCounter::new("experiment"))?;
    let results = Results::from_partial(&p.exp, &partial, p.world.mdp.coords())?;
    let mut out = ExperimentResult::of(&p, &results);
    if paths.is_some() {
        for (name, bytes) in plot_files(&results, &stem, &stem) {
            files.put(&name, bytes);
        }
        out.files = paths;
    }
    Ok((
        to_value(&out)?,
        SummaryTable::of_experiment(&results, destination_of(&p)),
    ))
}

/// The `experiment-slice` stage: integer sums over `reps: [start, end)`, with the
/// request's fingerprint and their digest ([`SliceResult`]). A slice the work counter
/// stops gives the repetitions it finished, with `stopped` (why, and the repetitions
/// left to run in another slice).
pub(super) fn slice_stage(req: Map<String, Value>, bank: &mut KeptBank) -> Result<Value> {
    let fp = fingerprint(&req);
    let r = SliceRequest::read(req, "experiment-slice")?;
    let reps = r.reps.ok_or_else(|| {
        Error::InvalidRequest("an experiment-slice request needs \"reps\": [start, end)".into())
    })?;
    let p = Run::of(*r.parsed)?;
    let learner = learner_from(&p.options)?;
    let runner = Runner::new(
        &p.world.mdp,
        &p.world.hand_subgoals,
        &p.exp,
        Some(&*learner),
    )?;
    let ctl = super::progress_control();
    // (The page's module merges its slices at once: a stopped one is refused there.)
    #[cfg(feature = "all-stages")]
    let (partial, stopped) = runner.run_resumable(reps.0..reps.1, p.threads, &ctl, bank)?;
    #[cfg(not(feature = "all-stages"))]
    let (partial, stopped): (_, Option<crate::experiment::Stopped>) = (
        runner.run_kept(reps.0..reps.1, p.threads, &ctl, bank)?,
        None,
    );
    // Built as a tree, keys sorted, so the digest is of the text as written (what
    // `SliceResult` reads and writes natively).
    let mut v = to_value(&SliceSums {
        partial: &partial,
        fingerprint: fp,
    })?;
    let digest = crate::experiment::digest_of(&v.to_string());
    if let Value::Object(m) = &mut v {
        m.insert("digest".into(), Value::String(digest));
        if let Some(s) = stopped {
            m.insert("stopped".into(), to_value(&s)?);
        }
    }
    Ok(v)
}

/// An `experiment-slice` result's sums and the fingerprint of its request, which its
/// digest is of.
#[derive(Serialize)]
struct SliceSums<'a> {
    #[serde(flatten)]
    partial: &'a Partial,
    fingerprint: String,
}

/// The `experiment-merge` stage: the request plus `partials` → what `experiment` gives.
/// Each partial passes the checks every merge makes ([`SliceResult::check`]: its digest,
/// its fingerprint, sums its repetitions can give); together they must cover every
/// repetition once.
pub(super) fn merge_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let fp = fingerprint(&req);
    let r = MergeRequest::read(req, "experiment-merge")?;
    let partials = r.partials.ok_or_else(|| {
        Error::InvalidRequest("an experiment-merge request needs \"partials\": […]".into())
    })?;
    let p = Run::of(*r.parsed)?;
    p.exp.validate(p.world.hand_subgoals.len())?;
    let mut total = Partial::zero(&p.exp);
    for (i, v) in partials.into_iter().enumerate() {
        let Value::Object(mut m) = v else {
            return Err(Error::InvalidRequest(format!(
                "partials[{i}] is not an object"
            )));
        };
        // Read as a tree: the digest is of its text without `digest` and `stopped`.
        let digest = m.remove("digest");
        m.remove("stopped");
        let content = Value::Object(m.clone());
        let own = match m.remove("fingerprint") {
            Some(Value::String(f)) => f,
            _ => String::new(),
        };
        let part: Partial = super::parse_at(Value::Object(m), &format!("partials[{i}]"))?;
        check_slice(
            &part,
            &own,
            digest.as_ref().and_then(Value::as_str),
            || content.to_string(),
            &p.exp,
            &fp,
        )
        .map_err(|why| Error::InvalidRequest(format!("partials[{i}] {why}")))?;
        total.merge(&part)?;
    }
    let results = Results::from_partial(&p.exp, &total, p.world.mdp.coords())?;
    to_value(&ExperimentResult::of(&p, &results))
}

/// An experiment's results as the stages return them, with the destination's cell
/// `[row, col]` (so the result says where its runs went, as `paper`'s do, and the
/// summary table can count the runs whose L holds it).
#[derive(Serialize)]
pub(crate) struct ExperimentResult<'a> {
    #[serde(flatten)]
    results: &'a Results,
    destination: [u64; 2],
    /// The files written to `out_dir` (command line).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) files: Option<Vec<String>>,
    /// A sweep's result of some of the repetitions only: which, of how many.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) partial: Option<Covered>,
}

/// The repetitions a partial result covers.
#[derive(Serialize)]
pub(crate) struct Covered {
    pub(crate) reps: Vec<[u32; 2]>,
    pub(crate) of: u32,
}

impl<'a> ExperimentResult<'a> {
    pub(crate) fn of(p: &Run, results: &'a Results) -> Self {
        ExperimentResult {
            results,
            destination: destination_of(p),
            files: None,
            partial: None,
        }
    }
}

pub(crate) fn destination_of(p: &Run) -> [u64; 2] {
    let d = p.world.mdp.coord(p.world.mdp.destination());
    [d.row as u64, d.col as u64]
}

#[cfg(test)]
mod tests {
    use serde_json::{json, Value};

    /// Every protocol the requests name, with the keys it reads and a request's values
    /// of them.
    const PROTOCOLS: &[(&str, &[&str], &str)] = &[
        ("same-task", &[], "{}"),
        (
            "held-out",
            &["test_goals"],
            r#"{"test_goals": {"draw": 2}}"#,
        ),
        (
            "switch",
            &["switch_episode", "switch_goal"],
            r#"{"switch_episode": 2, "switch_goal": {"draw": 1}}"#,
        ),
    ];

    /// The schema's `protocol` choices (the page's menu; the first module's lists
    /// `same-task` alone) are exactly the protocols whose code is in this build: each
    /// one listed runs, and its result names it; each other is refused, naming it as
    /// one the build lacks. Its keys are listed with it, and refused without it.
    #[test]
    fn the_schema_lists_the_protocols_the_build_runs() {
        let schema: Value =
            serde_json::from_str(&crate::api::run("schema", "{}").unwrap()).unwrap();
        for stage in ["experiment-slice", "experiment-merge"] {
            let fields = schema["stages"][stage]["fields"].as_array().unwrap();
            let field = |k: &str| fields.iter().find(|f| f["name"] == k);
            let listed: Vec<&str> = field("protocol").unwrap()["shape"]["values"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v["value"].as_str().unwrap())
                .collect();
            assert!(listed.contains(&"same-task"), "{listed:?}");
            let known: Vec<&str> = PROTOCOLS.iter().map(|p| p.0).collect();
            assert!(listed.iter().all(|p| known.contains(p)), "{listed:?}");
            for &(name, keys, extra) in PROTOCOLS {
                let on = listed.contains(&name);
                for k in keys {
                    assert_eq!(field(k).is_some(), on, "{stage}: key {k} of {name}");
                }
                if stage != "experiment-slice" {
                    continue;
                }
                let mut req = json!({
                    "preset": "four-rooms-wall", "sets": ["A", "H"], "repetitions": 1,
                    "agent": {"episodes": 4, "cap": 200}, "seed": 3, "protocol": name,
                    "reps": [0, 1],
                });
                let Value::Object(more) = serde_json::from_str(extra).unwrap() else {
                    unreachable!()
                };
                req.as_object_mut().unwrap().extend(more);
                match crate::api::run("experiment-slice", &req.to_string()) {
                    Ok(slice) if on => {
                        // Merged, the results say what ran: the protocol, and held-out's
                        // two test destinations or switch's goal.
                        let mut merge = req.clone();
                        let m = merge.as_object_mut().unwrap();
                        m.remove("reps");
                        m.insert(
                            "partials".into(),
                            json!([serde_json::from_str::<Value>(&slice).unwrap()]),
                        );
                        let out = crate::api::run("experiment-merge", &merge.to_string())
                            .unwrap_or_else(|e| panic!("{name}: {}", e.message()));
                        let out: Value = serde_json::from_str(&out).unwrap();
                        let results = &out;
                        // (Same-task, the paper's, is the one a result leaves unsaid.)
                        let ran = results["protocol"].as_str().unwrap_or("same-task");
                        assert_eq!(ran, name, "{out}");
                        let goals = results["goals"].as_array().map_or(0, |g| g.len());
                        assert_eq!(goals, if name == "held-out" { 2 } else { 0 }, "{name}");
                        assert_eq!(
                            results["switch_goal"].is_array(),
                            name == "switch",
                            "{name}"
                        );
                    }
                    Ok(_) => panic!("protocol {name} ran, but the schema does not list it"),
                    Err(e) if on => {
                        panic!("protocol {name} is listed but refused: {}", e.message())
                    }
                    Err(e) => {
                        let m = e.message();
                        assert!(
                            m.starts_with(&format!("protocol \"{name}\": this module lacks")),
                            "{m}"
                        );
                    }
                }
                // Its keys alone, under the default protocol: read (and refused as
                // same-task's misuse) where the protocol is listed, named as lacking
                // where it is not.
                for k in keys {
                    let mut req = req.clone();
                    let r = req.as_object_mut().unwrap();
                    r.remove("protocol");
                    r.retain(|x, _| !keys.contains(&x.as_str()) || x == k);
                    let m = crate::api::run("experiment-slice", &req.to_string());
                    match m {
                        Err(e) if !on => assert!(
                            e.message().starts_with(&format!("{k}: this module lacks")),
                            "{}",
                            e.message()
                        ),
                        Err(e) => assert!(!e.message().contains("lacks"), "{}", e.message()),
                        Ok(_) if *k == "switch_episode" && on => {}
                        Ok(_) => panic!("{k} without its protocol ran"),
                    }
                }
            }
        }
    }
}
