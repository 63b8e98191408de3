//! The `schema` stage: every stage's request keys and every parameter type, described
//! from the types themselves ([`crate::schema`]). See `docs/api.md`.

use serde_json::{json, Map, Value};

use super::finish;
use crate::agents::AgentParams;
use crate::demos::DemoParams;
use crate::error::Result;
use crate::experiment::paper::PAPER_SETS;
use crate::experiment::spec::{OPTION_REWARD, RANDOM_SUBGOALS, REPETITIONS, WINDOW};
use crate::experiment::Experiment;
use crate::grid::{MAX_SIDE, MIN_SIDE};
use crate::mdp::{Dynamics, Rewards};
use crate::options::LearnParams;
use crate::plan::PlanParams;
use crate::schema::{described, obj, object_field, type_json, Describe, Field, Int, Num, Shape};

/// The version of the schema document; raised when its form changes.
pub const VERSION: u32 = 1;

/// The built-in worlds, with their help (the names are [`crate::grid::PRESET_NAMES`]).
pub const PRESETS: &[(&str, &str)] = &[
    (
        "four-rooms-wall",
        "The 13×13 four rooms of §4.1, separated by walls with four hallways.",
    ),
    (
        "four-rooms-pond",
        "The 13×13 four rooms of §4.1, separated by ponds instead of walls.",
    ),
    (
        "open-room",
        "One room, outer walls and nothing inside (13×13 unless size says otherwise).",
    ),
    (
        "maze",
        "A maze carved from maze_seed (21×21 unless size says otherwise).",
    ),
];

/// The built-in option sets, with their help (the names are [`SET_NAMES`]).
pub const SETS: &[(&str, &str)] = &[
    ("A", "The four primitive actions only (§4.2)."),
    ("H", "The options of the hand-made subgoals H only (§4.2)."),
    (
        "L",
        "The options of the subgoals learned from the repetition's demonstrations only (§3).",
    ),
    (
        "R",
        "The options of random_subgoals random states only, drawn afresh in every repetition.",
    ),
    ("A+H", "The primitives and the options of H (§4.2)."),
    ("A+L", "The primitives and the learned options (§4.2)."),
    ("A+R", "The primitives and the random options."),
];

/// The scales of the paper's runs.
pub const SCALES: &[(&str, &str)] = &[
    (
        "quick",
        "20 repetitions × 300 episodes per setup, for a first look.",
    ),
    (
        "full",
        "200 repetitions × 3000 episodes per setup, as in §4.2.",
    ),
];

/// The readings of the paper's cell labels.
pub const READINGS: &[(&str, &str)] = &[
    (
        "index",
        "Labels are row-major indices over 13 columns: [47] is (3,8).",
    ),
    (
        "literal",
        "Label [47] is (3,5), left of the hallway, as the figure can also be read.",
    ),
];

/// The range of `seed`.
pub const SEED: Int = Int::worded(
    0,
    crate::rng::MAX_SEED,
    "must be an integer between 0 and 2^53 − 1 = 9007199254740991",
);
/// The range of `threads`.
pub const THREADS: Int = Int::worded(0, 1024, "must be 0 (all cores) to 1024");
/// The range of one entry of a `dbscan` distance matrix (null is ∞).
const DISTANCE: Num = Num {
    min: 0.0,
    max: f64::INFINITY,
    min_open: false,
    max_open: true,
    allowed: "must be ≥ 0",
};

/// A demonstration as requests give it.
pub struct DemonstrationKeys;

impl Describe for DemonstrationKeys {
    const NAME: &'static str = "Demonstration";

    fn help() -> &'static str {
        "One demonstration: step i takes actions[i] in states[i], and the last action leads to final_state."
    }

    fn fields() -> Vec<Field> {
        let state = Int::between(0, u32::MAX as u64).shape();
        vec![
            Field::required(
                "states",
                Shape::List(Box::new(state.clone()), None),
                "The state of every step, in order.",
            ),
            Field::required(
                "actions",
                Shape::List(Box::new(Int::between(0, 3).shape()), None),
                "The action of every step: 0 N, 1 S, 2 E, 3 W.",
            ),
            Field::required(
                "final_state",
                state,
                "The state the last action led to (the destination when the demonstration reached it).",
            ),
            Field::optional(
                "reached",
                Shape::Bool,
                "Ignored: results carry it, so a result's demonstrations can be sent back as they are.",
            ),
        ]
    }
}

/// A custom option set as requests give it.
pub struct OptionSetKeys;

impl Describe for OptionSetKeys {
    const NAME: &'static str = "OptionSet";

    fn help() -> &'static str {
        "A custom option set: fixed subgoals (the same in every repetition), with or without the primitives."
    }

    fn fields() -> Vec<Field> {
        vec![
            Field::required(
                "name",
                Shape::Text,
                "The set's name in results: 1 to 64 bytes, unique, not a built-in name.",
            ),
            Field::with_default(
                "primitives",
                Shape::Bool,
                json!(bool::default()),
                "Whether the four primitive actions are options of the set too.",
            ),
            Field::with_default(
                "subgoals",
                Shape::List(Box::new(Shape::Cell), None),
                json!(Vec::<[i64; 2]>::default()),
                "The cells of the set's subgoals, one option each: on the grid, not walls, distinct.",
            ),
        ]
    }
}

/// The keys that name the world, which every stage but `dbscan`, `paper-setups`,
/// `paper` and `schema` reads ([`super::World::take`]).
pub fn world_fields() -> Vec<Field> {
    let side = Int::between(MIN_SIDE as i64, MAX_SIDE as u64).shape();
    vec![
        Field::optional(
            "preset",
            Shape::Choice(PRESETS),
            "The world, by name; give either preset or map.",
        ),
        Field::optional(
            "map",
            Shape::List(Box::new(Shape::Text), Some(MAX_SIDE)),
            "The world as ASCII rows instead of a preset: # wall, ~ pond, . free, G destination.",
        ),
        Field::optional(
            "size",
            Shape::List(Box::new(side), Some(2)),
            "[width, height] of the open room or the maze, instead of the preset's own size.",
        ),
        Field::with_default(
            "maze_seed",
            Int::between(0, u64::MAX).shape(),
            json!(u64::default()),
            "Seed of the maze's carving, separate from seed so that reseeding an experiment keeps the maze.",
        ),
        Field::optional(
            "destination",
            Shape::Cell,
            "Moves the destination to this cell: a pond there becomes free, a wall is refused.",
        ),
        object_field::<Dynamics>(
            "dynamics",
            "The moves' noise, the discount and the rewards of the task MDP (§4.1).",
        ),
        Field::optional(
            "subgoals",
            Shape::List(Box::new(Shape::Cell), None),
            "The hand-made subgoals H (§4.2); the four-rooms presets default to their four hallways, other worlds to none.",
        ),
        Field::with_default(
            "seed",
            SEED.shape(),
            json!(super::DEFAULT_SEED),
            "Seed of every random draw of the request; each stage draws from its own stream of it.",
        ),
    ]
}

fn set_shape() -> Shape {
    Shape::OneOf(vec![
        Shape::Choice(SETS),
        Shape::Object(OptionSetKeys::NAME),
    ])
}

fn demonstrations(required: bool, help: &'static str) -> Field {
    let shape = Shape::List(Box::new(Shape::Object(DemonstrationKeys::NAME)), None);
    if required {
        Field::required("demonstrations", shape, help)
    } else {
        Field::optional("demonstrations", shape, help)
    }
}

fn plan_field() -> Field {
    object_field::<PlanParams>(
        "plan",
        "Value iteration of the task MDP, whose optimal policy is the expert (§3).",
    )
}

fn demos_field() -> Field {
    object_field::<DemoParams>(
        "demos",
        "The expert demonstrations drawn from the plan with the request seed (§3).",
    )
}

fn options_field() -> Field {
    object_field::<LearnParams>(
        "options",
        "The parameters of learning options from demonstrations (§3).",
    )
}

/// The keys an experiment's agents and repetitions share with `train`.
fn agent_fields() -> Vec<Field> {
    let d = Experiment::default();
    vec![
        object_field::<AgentParams>("agent", "The learning agent of every set (§2.2)."),
        demos_field(),
        plan_field(),
        Field::with_default(
            "option_reward",
            OPTION_REWARD.shape(),
            json!(d.option_reward),
            "Reward c on entering the subgoal in the goal MDP each option's policy solves (§3: 50).",
        ),
        Field::with_default(
            "random_subgoals",
            RANDOM_SUBGOALS.shape(),
            json!(d.random_subgoals),
            "How many random subgoals the sets R and A+R have.",
        ),
        options_field(),
    ]
}

/// The keys of an experiment request besides the world's
/// ([`super::agents`]'s `take_experiment`).
fn experiment_fields() -> Vec<Field> {
    let d = Experiment::default();
    let mut f = world_fields();
    f.push(Field::with_default(
        "sets",
        Shape::List(Box::new(set_shape()), Some(16)),
        json!(PAPER_SETS),
        "The option sets compared, each learning with its own agent (§4.2).",
    ));
    let mut shared = agent_fields();
    f.push(shared.remove(0));
    f.push(Field::with_default(
        "repetitions",
        REPETITIONS.shape(),
        json!(d.repetitions),
        "Independent runs; each draws fresh demonstrations and learns fresh options (§4.2: 200).",
    ));
    f.push(Field::with_default(
        "window",
        WINDOW.shape(),
        json!(d.window),
        "Trailing window, in episodes, of the smoothed curve (§4.2: 20).",
    ));
    f.extend(shared);
    f.push(threads_field());
    f
}

fn threads_field() -> Field {
    Field::with_default(
        "threads",
        THREADS.shape(),
        json!(u32::default()),
        "Threads of the command line's run, 0 for all cores; ignored in wasm and never changes results.",
    )
}

fn scale_fields() -> Vec<Field> {
    vec![
        Field::with_default(
            "scale",
            Shape::Choice(SCALES),
            json!(SCALES[0].0),
            "How many repetitions and episodes the six setups of §4.2 run.",
        ),
        Field::with_default(
            "reading",
            Shape::Choice(READINGS),
            json!(READINGS[0].0),
            "How the paper's cell labels are read, which places one of the destinations.",
        ),
    ]
}

fn change_field() -> Field {
    Field::optional(
        "change",
        Shape::Any,
        "A JSON merge patch (RFC 7396) applied to each setup's request, for sensitivity runs.",
    )
}

fn out_dir(required: bool, help: &'static str) -> Field {
    if required {
        Field::required("out_dir", Shape::Text, help)
    } else {
        Field::optional("out_dir", Shape::Text, help)
    }
}

/// The keys of `stage`'s request, in the order the docs list them; `None` for an
/// unknown stage.
pub fn stage_fields(stage: &str) -> Option<Vec<Field>> {
    let with_world = |extra: Vec<Field>| {
        let mut f = world_fields();
        f.extend(extra);
        f
    };
    let learn = LearnParams::fields();
    let learn_field = |name: &str| learn.iter().find(|f| f.name == name).cloned();
    Some(match stage {
        "mdp" => world_fields(),
        "plan" => with_world(vec![plan_field()]),
        "demos" => with_world(vec![plan_field(), demos_field()]),
        "segment" => with_world(vec![
            options_field(),
            demonstrations(true, "The demonstrations to segment."),
        ]),
        "dbscan" => {
            let mut f = vec![Field::required(
                "distances",
                Shape::List(
                    Box::new(Shape::List(Box::new(DISTANCE.shape()), None)),
                    None,
                ),
                "A square matrix of distances among the points, null for ∞.",
            )];
            f.extend(["eps", "min_points", "noise"].iter().filter_map(|n| learn_field(n)));
            f
        }
        "learn-options" => with_world(vec![
            demonstrations(
                false,
                "The demonstrations to learn from; without them, plan and demos generate them with the request seed.",
            ),
            plan_field(),
            demos_field(),
            options_field(),
        ]),
        "train" => {
            let mut f = world_fields();
            f.push(Field::required(
                "set",
                set_shape(),
                "The option set of the agent (§4.2).",
            ));
            f.extend(agent_fields());
            f
        }
        "experiment" => {
            let mut f = experiment_fields();
            f.push(out_dir(
                false,
                "Command line only: the folder to write <name>.csv and <name>.svg to.",
            ));
            f.push(Field::optional(
                "name",
                Shape::Text,
                "The stem of the file names written to out_dir (default experiment): 1 to 64 letters, digits, dashes, underscores or dots.",
            ));
            f
        }
        "experiment-slice" => {
            let mut f = experiment_fields();
            f.push(Field::required(
                "reps",
                Shape::List(Box::new(Int::between(0, u32::MAX as u64).shape()), Some(2)),
                "The repetitions [start, end) this slice runs.",
            ));
            f
        }
        "experiment-merge" => {
            let mut f = experiment_fields();
            f.push(Field::required(
                "partials",
                Shape::List(Box::new(Shape::Any), None),
                "The experiment-slice results of this request, covering every repetition once.",
            ));
            f
        }
        "paper-setups" => {
            let mut f = scale_fields();
            f.push(change_field());
            f
        }
        "paper" => {
            let mut f = scale_fields();
            f.push(out_dir(
                true,
                "The folder to write each setup's CSV and SVG and summary.md to.",
            ));
            f.push(threads_field());
            f.push(change_field());
            f
        }
        "schema" => Vec::new(),
        _ => return None,
    })
}

/// One line of help per stage.
fn stage_help(stage: &str) -> &'static str {
    match stage {
        "mdp" => "The task MDP of a world: states, transitions and rewards (§4.1).",
        "plan" => "Value iteration on the task MDP: values, Q and the optimal actions.",
        "demos" => "Expert demonstrations: the optimal policy rolled out from random starts (§3).",
        "segment" => "Segments demonstrations into options and gives the subgoals L (§3.1).",
        "dbscan" => "DBSCAN on a distance matrix, as the reduction of §3.2 runs it.",
        "learn-options" => {
            "The whole of §3: demonstrations to learned subgoals, with the H and R baselines."
        }
        "train" => "One agent on one option set: repetition 0 of the same experiment (§2.2).",
        "experiment" => "Agents of several option sets over many repetitions: the curves of §4.2.",
        "experiment-slice" => "Some repetitions of an experiment, as exact integer sums to merge.",
        "experiment-merge" => "Merges experiment-slice results into what experiment gives.",
        "paper-setups" => "The requests of the six experiments of §4.2.",
        "paper" => "Runs the six experiments of §4.2 and writes their files (command line only).",
        "schema" => "This description of every stage's request.",
        _ => "",
    }
}

/// The `schema` stage.
pub(super) fn schema_stage(req: Map<String, Value>) -> Result<Value> {
    finish(req, "schema")?;
    let types: Map<String, Value> = [
        type_json::<AgentParams>(),
        type_json::<DemoParams>(),
        type_json::<LearnParams>(),
        type_json::<PlanParams>(),
        type_json::<Dynamics>(),
        type_json::<Rewards>(),
        type_json::<DemonstrationKeys>(),
        type_json::<OptionSetKeys>(),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let stages: Map<String, Value> = super::STAGES
        .iter()
        .map(|&s| {
            let fields = stage_fields(s).unwrap_or_default();
            (s.to_string(), described(stage_help(s), fields))
        })
        .collect();
    Ok(obj(vec![
        ("version", Value::from(VERSION)),
        ("stage_order", json!(super::STAGES)),
        ("types", Value::Object(types)),
        ("stages", Value::Object(stages)),
    ]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::{run, READ_KEYS, STAGES};

    /// A request for `stage` with every described key at its default (or, where it
    /// has none, a value of the right kind), plus `over`, which makes the stage fail
    /// cheaply after it has read every key.
    fn request(stage: &str, over: Value) -> Value {
        let mut m = Map::new();
        for f in stage_fields(stage).unwrap() {
            let v = match (f.name, &f.default) {
                ("preset", _) => json!("four-rooms-wall"),
                ("set", _) => json!("A+L"),
                ("demonstrations", _) => json!([]),
                ("distances", _) => json!([[0.0]]),
                ("reps", _) => json!([0, 1]),
                ("partials", _) => json!([]),
                ("out_dir", _) if stage == "paper" => json!("unused"),
                (_, d) => d.clone(),
            };
            m.insert(f.name.to_string(), v);
        }
        if let Value::Object(o) = over {
            m.extend(o);
        }
        Value::Object(m)
    }

    /// Every stage reads exactly the keys the schema describes: each key it asks the
    /// request for is described, and each described key is asked for. (With every
    /// key at its default, the stage fails where `over` makes it fail: the defaults
    /// parse.)
    #[test]
    fn every_stage_reads_exactly_the_described_keys() {
        let cases: &[(&str, Value, Option<&str>)] = &[
            ("mdp", json!({}), None),
            ("plan", json!({}), None),
            ("demos", json!({}), None),
            (
                "segment",
                json!({}),
                Some("the demonstration list is empty"),
            ),
            ("dbscan", json!({}), None),
            (
                "learn-options",
                json!({"plan": null, "demos": null}),
                Some("the demonstration list is empty"),
            ),
            (
                "train",
                json!({"agent": {"episodes": 0}}),
                Some("agent.episodes = 0"),
            ),
            (
                "experiment",
                json!({"repetitions": 0}),
                Some("repetitions = 0"),
            ),
            (
                "experiment-slice",
                json!({"repetitions": 0}),
                Some("repetitions = 0"),
            ),
            (
                "experiment-merge",
                json!({"repetitions": 0}),
                Some("repetitions = 0"),
            ),
            (
                "paper-setups",
                json!({"change": 5}),
                Some("change must be an object"),
            ),
            (
                "paper",
                json!({"change": 5}),
                Some("change must be an object"),
            ),
            ("schema", json!({}), None),
        ];
        assert_eq!(
            cases.iter().map(|c| c.0).collect::<Vec<_>>(),
            STAGES.to_vec(),
            "a case per stage"
        );
        for (stage, over, fails) in cases {
            let req = request(stage, over.clone());
            READ_KEYS.with(|r| r.borrow_mut().clear());
            let out = run(stage, &req.to_string());
            match (fails, &out) {
                (None, Ok(_)) => {}
                (Some(want), Err(e)) if e.to_string().contains(want) => {}
                _ => panic!("{stage}: {:?} for {req}", out.map(|o| o.len())),
            }
            let mut read: Vec<String> = READ_KEYS.with(|r| r.borrow().clone());
            read.sort();
            read.dedup();
            let mut described: Vec<String> = stage_fields(stage)
                .unwrap()
                .iter()
                .map(|f| f.name.to_string())
                .collect();
            described.sort();
            assert_eq!(read, described, "{stage}: keys read vs described");
        }
    }

    /// The record above sees every key only if every stage removes its keys through
    /// `api::remove` (or `take`, `take_opt`, `take_seed`, which use it).
    #[test]
    fn stages_read_keys_only_through_the_recorded_remove() {
        for (file, text) in [
            ("agents.rs", include_str!("agents.rs")),
            ("options.rs", include_str!("options.rs")),
            ("world.rs", include_str!("world.rs")),
            ("mod.rs", include_str!("mod.rs")),
        ] {
            let direct = text.matches("req.remove(").count();
            let allowed = if file == "mod.rs" { 1 } else { 0 };
            assert_eq!(direct, allowed, "{file}: read keys with super::remove");
        }
    }

    #[test]
    fn the_choice_lists_are_the_accepted_names() {
        fn names(c: &[(&'static str, &'static str)]) -> Vec<&'static str> {
            c.iter().map(|x| x.0).collect()
        }
        assert_eq!(names(PRESETS), crate::grid::PRESET_NAMES.to_vec());
        assert_eq!(names(SETS), crate::agents::SET_NAMES.to_vec());
        for (scale, _) in SCALES {
            let r = run("paper-setups", &json!({ "scale": scale }).to_string());
            assert!(r.is_ok(), "{scale}");
        }
        for (reading, _) in READINGS {
            let r = run("paper-setups", &json!({ "reading": reading }).to_string());
            assert!(r.is_ok(), "{reading}");
        }
        // The defaults are the first of each list, as the stage reads them.
        assert_eq!(
            run("paper-setups", "{}").unwrap(),
            run(
                "paper-setups",
                &json!({"scale": SCALES[0].0, "reading": READINGS[0].0}).to_string()
            )
            .unwrap()
        );
    }
}
