//! Expert demonstrations (§3 of the paper): the optimal policy of the task MDP, rolled
//! out through the stochastic transitions from uniformly random starts.
//!
//! Choices the paper leaves open, made here:
//! - Starts are drawn uniformly from the states that can reach the destination, never
//!   the destination itself ([`start_states`], which the agents' episodes use too).
//!   States that cannot reach it are reported, not used.
//! - By default the expert follows the planner's deterministic policy: the first optimal
//!   action in N, S, E, W order (see [`crate::plan::Plan::policy`]), so on symmetric
//!   grids its demonstrations prefer N and S over E and W. With `ties: "random"` it
//!   takes one of the tied optimal actions ([`crate::plan::Plan::optimal`]) uniformly
//!   at random at every step instead, from the same stream ([`ExpertTies`]).
//! - A demonstration stops at the destination or after `cap` steps, whichever is first.
//! - The waypoint expert (`waypoints`, issue 33): the demonstration heads for each given
//!   cell in turn, each leg following the first optimal action (N, S, E, W order) of
//!   that cell's goal MDP (value iteration, as a subgoal option is built:
//!   `options::build_options`, c = 50, the default planner), through the same noisy
//!   moves, then the task plan as above. It switches to the next leg at the step it
//!   stands on the current waypoint (a start on the first switches at step 0); being
//!   on a later waypoint first does not count. The destination stays terminal: a noisy
//!   move into it ends the demonstration whatever legs are left, and [`DemoSet`]
//!   records the switches that happened. Draws are as without waypoints (no tie draw
//!   on a leg).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mdp::{sample_direction, start_states, Action, Mdp, StateId};
use crate::plan::Plan;
use crate::rng::{stream, Rng};
use crate::schema::{Int, Shape};

/// The most waypoints of the waypoint expert.
pub const MAX_WAYPOINTS: usize = 16;

/// The waypoint expert's ordered cells (at most [`MAX_WAYPOINTS`]), read as a list of
/// `[row, col]`; none by default (the plain expert).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Waypoints {
    len: u8,
    cells: [[u32; 2]; MAX_WAYPOINTS],
}

impl Waypoints {
    /// The cells `[row, col]`, in order (at most [`MAX_WAYPOINTS`]; more are refused).
    pub fn new(cells: &[[u32; 2]]) -> Result<Waypoints> {
        if cells.len() > MAX_WAYPOINTS {
            return Err(Error::InvalidRequest(format!(
                "demos.waypoints has {} cells; at most {MAX_WAYPOINTS} are allowed",
                cells.len()
            )));
        }
        let mut w = Waypoints {
            len: cells.len() as u8,
            ..Waypoints::default()
        };
        w.cells[..cells.len()].copy_from_slice(cells);
        Ok(w)
    }

    /// The cells, in order.
    pub fn cells(&self) -> &[[u32; 2]] {
        &self.cells[..self.len as usize]
    }

    /// Their states in `mdp`, each checked: inside the grid, not a wall, not the
    /// destination, reachable from every start and able to reach the destination.
    pub fn states(&self, mdp: &Mdp, starts: &[StateId]) -> Result<Vec<StateId>> {
        let bad = |i: usize, [r, c]: [u32; 2], why: String| {
            Error::InvalidRequest(format!("demos.waypoints[{i}] = [{r}, {c}] {why}"))
        };
        let dest = mdp.destination();
        let to_dest = mdp.reach_distances(dest);
        let mut out = Vec::with_capacity(self.len as usize);
        for (i, &[r, c]) in self.cells().iter().enumerate() {
            let (h, w) = (mdp.height(), mdp.width());
            if r as usize >= h || c as usize >= w {
                return Err(bad(i, [r, c], format!("is outside the {h}×{w} grid")));
            }
            let Some(s) = mdp.state_at(crate::grid::Coord::new(r as usize, c as usize)) else {
                return Err(bad(i, [r, c], "is a wall".into()));
            };
            if s == dest {
                return Err(bad(
                    i,
                    [r, c],
                    "is the destination, where a demonstration ends; give cells before it".into(),
                ));
            }
            if to_dest[s.idx()] == u32::MAX {
                return Err(bad(i, [r, c], "cannot reach the destination".into()));
            }
            let to_w = mdp.reach_distances(s);
            if let Some(&from) = starts.iter().find(|&&x| to_w[x.idx()] == u32::MAX) {
                let f = mdp.coord(from);
                return Err(bad(
                    i,
                    [r, c],
                    format!("is unreachable from the start [{}, {}]", f.row, f.col),
                ));
            }
            out.push(s);
        }
        Ok(out)
    }
}

impl Serialize for Waypoints {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.cells().serialize(s)
    }
}

impl<'de> Deserialize<'de> for Waypoints {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let cells = Vec::<[u32; 2]>::deserialize(d)?;
        Waypoints::new(&cells).map_err(|e| serde::de::Error::custom(e.message()))
    }
}

impl crate::de::FromJson for Waypoints {
    fn from_json(v: serde_json::Value) -> crate::de::Read<Self> {
        let cells = Vec::<[u32; 2]>::from_json(v)?;
        Waypoints::new(&cells).map_err(|e| crate::de::Fault::new(e.message()))
    }
}

crate::schema::plain_param!(Waypoints);

/// The shape of `waypoints`.
pub const WAYPOINTS: Shape = Shape::List(&Shape::Cell, Some(MAX_WAYPOINTS));

/// The most demonstrations one request may ask for.
pub const MAX_DEMOS: usize = 1000;
/// The largest step cap of one demonstration: 250 000, so that the default count (4)
/// at the largest cap stays within [`MAX_TOTAL_STEPS`].
pub const MAX_CAP: usize = 250_000;
/// The most steps a request may hold over all its demonstrations: 10^6. A step costs
/// ≈ 800 bytes at the peak of the `segment` and `learn-options` results (a one-step
/// segment is a JSON object, a step's state and action are JSON values), so the limit
/// is ≈ 0.8 GB, which fits wasm's 4 GB with room for the policy bank; the 10^7 this
/// was before aborted natively at 7.8 GB and trapped wasm.
pub const MAX_TOTAL_STEPS: usize = 1_000_000;
/// Peak bytes of results per demonstration step (measured on `segment` with one-step
/// segments, the worst case), for the estimate in messages.
pub const BYTES_PER_STEP: u64 = 800;

/// The range of `count`.
pub const COUNT: Int = Int::between(1, MAX_DEMOS as u64);
/// The range of `cap`.
pub const CAP: Int = Int::between(1, MAX_CAP as u64);

/// The values of [`ExpertTies`], with their help.
pub const TIES: &[(&str, &str)] = &[
    (
        "first",
        "The first optimal action in N, S, E, W order, always: a deterministic expert.",
    ),
    (
        "random",
        "One of the tied optimal actions, uniformly at random, at every step where several tie.",
    ),
];

/// Which of its tied optimal actions the expert takes (the paper does not say).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExpertTies {
    /// The first optimal action in N, S, E, W order, always: a deterministic expert.
    #[default]
    First,
    /// One of the optimal actions, uniformly at random, drawn at every step where there
    /// is more than one (one draw before the step's noise draw; none where the optimal
    /// action is unique).
    Random,
}

crate::schema::params! {
    /// How many demonstrations to draw, how long each may run and how the expert breaks
    /// ties.
    pub struct DemoParams {
        help: "The expert demonstrations: the optimal policy of the task MDP rolled out from uniformly random starts (§3).",
        errors: "demos.",
        also: DemoParams::check_total,
    }
    /// Number of demonstrations (paper: not stated per run; default 4).
    #[serde(deserialize_with = "crate::de::u32_usize")]
    count: usize = 4, COUNT.shape(),
        "Number of demonstrations drawn, in each repetition of an experiment (§3; the paper does not say how many).";
    /// Step cap of one demonstration (default 1000).
    #[serde(deserialize_with = "crate::de::u32_usize")]
    cap: usize = 1000, CAP.shape(),
        "Steps after which a demonstration is cut if it has not reached the destination (count × cap ≤ 1 000 000).";
    /// The expert's choice among tied optimal actions (default `first`).
    ties: ExpertTies = ExpertTies::First, Shape::Choice(TIES),
        "Which of its tied optimal actions the expert takes (the paper does not say).";
    /// The waypoint expert's cells (issue 33), none by default.
    waypoints: Waypoints = Waypoints::default(), WAYPOINTS,
        "Cells [row, col] the expert visits in this order before the destination, each leg planned to its cell (the waypoint expert); none: the plain expert.";
}

crate::schema::plain_param!(ExpertTies);
crate::de::choices!(ExpertTies);

impl DemoParams {
    /// At most [`MAX_TOTAL_STEPS`] steps over all the demonstrations.
    fn check_total(&self) -> Result<()> {
        let total = self.count.saturating_mul(self.cap);
        if total > MAX_TOTAL_STEPS {
            return Err(Error::too_large(
                "demos",
                format!(
                    "count × cap = {total} demonstration steps (≈ {} of results)",
                    crate::error::bytes_text(total as u64 * BYTES_PER_STEP)
                ),
                format!("{MAX_TOTAL_STEPS} steps"),
                "demos.count or demos.cap",
            ));
        }
        Ok(())
    }
}

/// One demonstration: the visited states with the action taken in each, and the state
/// the last action led to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Demonstration {
    pub steps: Vec<(StateId, Action)>,
    pub final_state: StateId,
}

impl Demonstration {
    /// The states visited, the final one included: `steps.len() + 1` states.
    pub fn states(&self) -> impl Iterator<Item = StateId> + '_ {
        self.steps
            .iter()
            .map(|&(s, _)| s)
            .chain(std::iter::once(self.final_state))
    }

    /// State `i` of the trajectory (`i == steps.len()` is the final state).
    pub fn state(&self, i: usize) -> StateId {
        if i < self.steps.len() {
            self.steps[i].0
        } else {
            self.final_state
        }
    }

    pub fn len(&self) -> usize {
        self.steps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Whether the demonstration ended at the destination.
    pub fn reached(&self, mdp: &Mdp) -> bool {
        self.final_state == mdp.destination()
    }

    /// Checks a demonstration that came from outside (a file, a hand-drawn path): it is
    /// not empty, its states and actions are in range (checked when it was built), every
    /// step is possible under T, and it does not continue past the destination.
    pub fn validate(&self, mdp: &Mdp, which: usize) -> Result<()> {
        if self.steps.is_empty() {
            return Err(Error::InvalidDemonstration(format!(
                "demonstration {which} is empty: it needs at least one (state, action) step"
            )));
        }
        for i in 0..self.steps.len() {
            let (s, a) = self.steps[i];
            let t = self.state(i + 1);
            if mdp.is_terminal(s) {
                return Err(Error::InvalidDemonstration(format!(
                    "demonstration {which}, step {i}: state {} is the destination, which is terminal; \
                     the demonstration must end there",
                    s.0
                )));
            }
            if mdp.prob(s, a, t) <= 0.0 {
                let (c, d) = (mdp.coord(s), mdp.coord(t));
                return Err(Error::InvalidDemonstration(format!(
                    "demonstration {which}, step {i}: action {} in state {} at {c} cannot lead to state {} at {d}",
                    a.letter(),
                    s.0,
                    t.0
                )));
            }
        }
        Ok(())
    }

    /// Builds a demonstration from raw numbers (states, actions, final state), checking
    /// ranges and then every step.
    pub fn from_raw(
        mdp: &Mdp,
        which: usize,
        states: &[i64],
        actions: &[i64],
        final_state: i64,
    ) -> Result<Self> {
        if states.len() != actions.len() {
            return Err(Error::InvalidDemonstration(format!(
                "demonstration {which} has {} states but {} actions: give one action per state",
                states.len(),
                actions.len()
            )));
        }
        let mut steps = Vec::with_capacity(states.len());
        for (&s, &a) in states.iter().zip(actions) {
            steps.push((mdp.check_state(s)?, Action::from_index(a)?));
        }
        let d = Demonstration {
            steps,
            final_state: mdp.check_state(final_state)?,
        };
        d.validate(mdp, which)?;
        Ok(d)
    }
}

/// The demonstrations of one request, and the states no demonstration could start from.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoSet {
    pub demos: Vec<Demonstration>,
    /// States that cannot reach the destination (walled-off pockets).
    pub unreachable: Vec<StateId>,
    /// The waypoint expert's planted subgoals, in order (empty without waypoints).
    pub planted: Vec<StateId>,
    /// Per demonstration, the step index at which each planted subgoal was reached
    /// and the next leg began (fewer than `planted` if the demonstration ended first).
    pub switches: Vec<Vec<usize>>,
}

/// Rolls the expert out `params.count` times. Random draws come from the stream
/// (`seed`, DEMOS): for each demonstration one draw for the start, then one per step
/// (and with [`ExpertTies::Random`] one more before it where the optimal actions tie).
pub fn generate(mdp: &Mdp, plan: &Plan, params: &DemoParams, seed: u64) -> Result<DemoSet> {
    params.validate()?;
    let (starts, unreachable) = start_states(mdp)?;
    let mut rng = Rng::stream(seed, &[stream::DEMOS]);
    let p = mdp.dynamics().p_intended;
    let next = mdp.next();
    let dest = mdp.destination();
    let planted = params.waypoints.states(mdp, &starts)?;
    let legs = if planted.is_empty() {
        Vec::new()
    } else {
        crate::options::build_options(mdp, &planted, 50.0, crate::plan::PlanParams::default())?
    };
    let mut demos = Vec::with_capacity(params.count);
    let mut switches = Vec::with_capacity(if planted.is_empty() { 0 } else { params.count });
    for _ in 0..params.count {
        let mut s = *rng.choose(&starts);
        let mut steps = Vec::new();
        let mut leg = 0;
        let mut switched = Vec::new();
        while s != dest && steps.len() < params.cap {
            while leg < planted.len() && s == planted[leg] {
                switched.push(steps.len());
                leg += 1;
            }
            let on_leg = legs.get(leg).and_then(|o| o.action(s));
            let a = match (on_leg, params.ties) {
                (Some(a), _) => a,
                (None, ties) => match ties {
                    ExpertTies::First => plan.policy[s.idx()],
                    ExpertTies::Random => {
                        let tied = plan.optimal[s.idx()];
                        match tied.len() {
                            0 | 1 => plan.policy[s.idx()],
                            n => tied
                                .iter()
                                .nth(rng.below(n) as usize)
                                .unwrap_or(plan.policy[s.idx()]),
                        }
                    }
                },
            };
            steps.push((s, a));
            s = StateId(next[s.idx()][sample_direction(a, rng.unit(), p)]);
        }
        demos.push(Demonstration {
            steps,
            final_state: s,
        });
        if !planted.is_empty() {
            switches.push(switched);
        }
    }
    Ok(DemoSet {
        demos,
        unreachable,
        planted,
        switches,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Coord, Preset};
    use crate::mdp::Dynamics;
    use crate::plan::{PlanParams, Planner};

    fn pond() -> Mdp {
        Mdp::new(
            &Preset::FourRoomsPond.grid(None, 0).unwrap(),
            Dynamics::default(),
        )
        .unwrap()
    }

    #[test]
    fn demonstrations_follow_the_expert_and_are_valid() {
        let mdp = pond();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        let set = generate(
            &mdp,
            &plan,
            &DemoParams {
                count: 50,
                cap: 1000,
                ..Default::default()
            },
            7,
        )
        .unwrap();
        assert!(set.unreachable.is_empty());
        for (i, d) in set.demos.iter().enumerate() {
            d.validate(&mdp, i).unwrap();
            assert!(d.reached(&mdp), "demo {i} did not reach the destination");
            assert_ne!(d.steps[0].0, mdp.destination());
            for &(s, a) in &d.steps {
                assert_eq!(a, plan.policy[s.idx()]);
            }
        }
        // Same seed, same demonstrations; another seed, others.
        assert_eq!(
            set,
            generate(
                &mdp,
                &plan,
                &DemoParams {
                    count: 50,
                    cap: 1000,
                    ..Default::default()
                },
                7
            )
            .unwrap()
        );
        assert_ne!(
            set,
            generate(
                &mdp,
                &plan,
                &DemoParams {
                    count: 50,
                    cap: 1000,
                    ..Default::default()
                },
                8
            )
            .unwrap()
        );
    }

    #[test]
    fn a_random_expert_takes_every_tied_optimal_action_equally_often() {
        // The wall world with deterministic moves: many shortest paths, so 63 states
        // have two optimal moves.
        let mdp = Mdp::new(
            &Preset::FourRoomsWall.grid(None, 0).unwrap(),
            Dynamics {
                p_intended: 1.0,
                ..Dynamics::default()
            },
        )
        .unwrap();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        let tied: Vec<usize> = (0..mdp.n_states())
            .filter(|&s| s != mdp.destination().idx() && plan.optimal[s].len() >= 2)
            .collect();
        assert!(
            tied.len() >= 10,
            "only {} states with tied moves",
            tied.len()
        );
        let params = DemoParams {
            count: 1000,
            cap: 1000,
            ties: ExpertTies::Random,
            waypoints: Waypoints::default(),
        };
        let set = generate(&mdp, &plan, &params, 3).unwrap();
        // Per state and action: how often the expert took it there.
        let mut counts = vec![[0u32; 4]; mdp.n_states()];
        for (i, d) in set.demos.iter().enumerate() {
            d.validate(&mdp, i).unwrap();
            assert!(d.reached(&mdp));
            for &(s, a) in &d.steps {
                assert!(
                    plan.optimal[s.idx()].contains(a),
                    "state {} took {a:?}",
                    s.0
                );
                counts[s.idx()][a.idx()] += 1;
            }
        }
        // In every state with tied moves visited often, each tied move's share is within
        // 5 binomial standard deviations of 1/n (a false alarm is below 1e-5 per state).
        let mut checked = 0;
        for &s in &tied {
            let total: u32 = counts[s].iter().sum();
            if total < 200 {
                continue;
            }
            checked += 1;
            let n = plan.optimal[s].len() as f64;
            let sd = (total as f64 * (1.0 / n) * (1.0 - 1.0 / n)).sqrt();
            for a in plan.optimal[s].iter() {
                let c = counts[s][a.idx()] as f64;
                assert!(
                    (c - total as f64 / n).abs() < 5.0 * sd,
                    "state {s}: {a:?} {c} of {total}"
                );
            }
        }
        assert!(checked >= 5, "only {checked} tied states visited often");
        // The deterministic expert takes only the first of them; both are reproducible.
        let first = generate(
            &mdp,
            &plan,
            &DemoParams {
                ties: ExpertTies::First,
                ..params
            },
            3,
        )
        .unwrap();
        assert!(first
            .demos
            .iter()
            .flat_map(|d| &d.steps)
            .all(|&(s, a)| a == plan.policy[s.idx()]));
        assert_eq!(set, generate(&mdp, &plan, &params, 3).unwrap());
        assert_ne!(set, first);
    }

    #[test]
    fn at_the_papers_dynamics_no_four_rooms_state_has_tied_moves_so_the_experts_agree() {
        // With p = 2/3 the noise breaks every tie of the four-rooms worlds: the expert's
        // tie rule cannot move the paper's results (no extra draw is ever made).
        for preset in [Preset::FourRoomsPond, Preset::FourRoomsWall] {
            let mdp = Mdp::new(&preset.grid(None, 0).unwrap(), Dynamics::default()).unwrap();
            let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
            for s in 0..mdp.n_states() {
                if s != mdp.destination().idx() {
                    assert_eq!(plan.optimal[s].len(), 1, "{preset:?} state {s}");
                }
            }
            let params = DemoParams {
                count: 200,
                ..DemoParams::default()
            };
            let random = DemoParams {
                ties: ExpertTies::Random,
                ..params
            };
            assert_eq!(
                generate(&mdp, &plan, &params, 11).unwrap(),
                generate(&mdp, &plan, &random, 11).unwrap()
            );
        }
    }

    #[test]
    fn the_expert_ties_switch_reads_first_or_random_and_refuses_anything_else() {
        let read = |v: serde_json::Value| serde_json::from_value::<DemoParams>(v);
        assert_eq!(read(serde_json::json!({})).unwrap().ties, ExpertTies::First);
        assert_eq!(
            read(serde_json::json!({"ties": "random"})).unwrap().ties,
            ExpertTies::Random
        );
        let e = read(serde_json::json!({"ties": "any"}))
            .unwrap_err()
            .to_string();
        assert!(e.contains("first") && e.contains("random"), "{e}");
    }

    #[test]
    fn starts_are_uniform_over_reachable_states() {
        // Chi-square-free check: every one of the 120 starts shows up in 20 000 draws
        // and no count is far from the mean 166.7 (6 sigma ≈ 77).
        let mdp = pond();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        let mut counts = vec![0usize; mdp.n_states()];
        for seed in 0..20 {
            let set = generate(
                &mdp,
                &plan,
                &DemoParams {
                    count: 1000,
                    cap: 1,
                    ..Default::default()
                },
                seed,
            )
            .unwrap();
            for d in &set.demos {
                counts[d.steps[0].0.idx()] += 1;
            }
        }
        assert_eq!(counts[mdp.destination().idx()], 0);
        for (s, &c) in counts.iter().enumerate() {
            if s != mdp.destination().idx() {
                assert!((c as f64 - 20_000.0 / 120.0).abs() < 77.0, "state {s}: {c}");
            }
        }
    }

    #[test]
    fn cap_stops_a_demonstration() {
        let mdp = pond();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        let set = generate(
            &mdp,
            &plan,
            &DemoParams {
                count: 20,
                cap: 3,
                ..Default::default()
            },
            1,
        )
        .unwrap();
        assert!(set.demos.iter().all(|d| d.len() <= 3));
        assert!(set.demos.iter().any(|d| d.len() == 3 && !d.reached(&mdp)));
    }

    #[test]
    fn walled_in_pockets_are_reported_and_a_walled_in_destination_is_an_error() {
        let grid = crate::grid::Grid::from_ascii("..#..\n..#.G\n..#..").unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        let set = generate(&mdp, &plan, &DemoParams::default(), 1).unwrap();
        assert_eq!(set.unreachable.len(), 6);
        for d in &set.demos {
            assert!(mdp.coord(d.steps[0].0).col > 2);
        }
        let grid = crate::grid::Grid::from_ascii("..##\n..#G\n..##").unwrap();
        let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        assert_eq!(
            generate(&mdp, &plan, &DemoParams::default(), 1).unwrap_err(),
            Error::DestinationUnreachable { row: 1, col: 3 }
        );
        let _ = Coord::new(0, 0);
    }

    #[test]
    fn bad_demonstrations_are_rejected_with_the_step_named() {
        let mdp = pond();
        // State 0 is (1,1), the destination; state 1 is (1,2): N stays, E goes to 2.
        assert_eq!(mdp.destination(), StateId(0));
        assert!(Demonstration::from_raw(&mdp, 0, &[1], &[2], 2).is_ok());
        assert!(Demonstration::from_raw(&mdp, 0, &[1], &[0], 1).is_ok());
        assert!(Demonstration::from_raw(&mdp, 0, &[1, 1], &[0, 3], 0).is_ok());
        let e = Demonstration::from_raw(&mdp, 2, &[1], &[2], 40)
            .unwrap_err()
            .to_string();
        assert!(e.contains("demonstration 2, step 0"), "{e}");
        assert!(Demonstration::from_raw(&mdp, 0, &[], &[], 0)
            .unwrap_err()
            .to_string()
            .contains("empty"));
        assert!(matches!(
            Demonstration::from_raw(&mdp, 0, &[999], &[0], 0),
            Err(Error::StateOutOfRange { .. })
        ));
        assert!(matches!(
            Demonstration::from_raw(&mdp, 0, &[0], &[4], 0),
            Err(Error::ActionOutOfRange { .. })
        ));
        assert!(Demonstration::from_raw(&mdp, 0, &[1, 2], &[2], 3).is_err());
        let d = mdp.destination().0 as i64;
        assert!(Demonstration::from_raw(&mdp, 0, &[d], &[0], d)
            .unwrap_err()
            .to_string()
            .contains("terminal"));
    }
}
