//! The measures against closed forms, against each other's independent computations,
//! and against simulation.

use super::*;
use crate::grid::Grid;
use crate::mdp::Dynamics;
use crate::options::build_options;
use crate::plan::PlanParams;
use crate::rng::Rng;

fn world(map: &str) -> Mdp {
    Mdp::new(&Grid::from_ascii(map).unwrap(), Dynamics::default()).unwrap()
}

fn four_rooms() -> Mdp {
    let grid = crate::grid::Preset::FourRoomsPond.grid(None, 0).unwrap();
    Mdp::new(&grid, Dynamics::default()).unwrap()
}

fn hallways(mdp: &Mdp) -> Vec<OptionDef> {
    let goals: Vec<StateId> = [(3, 6), (6, 2), (7, 9), (10, 6)]
        .iter()
        .map(|&(r, c)| mdp.state_at(crate::grid::Coord { row: r, col: c }).unwrap())
        .collect();
    build_options(mdp, &goals, 50.0, PlanParams::default()).unwrap()
}

#[test]
fn two_cells_take_four_decisions_whatever_the_noise() {
    // From either cell, a decision moves to the other with probability
    // ¼·p + ¾·(1 − p)/3 = ¼ for every p: four decisions on average.
    for p in [2.0 / 3.0, 1.0, 0.4] {
        let grid = Grid::from_ascii("####\n#G.#\n####").unwrap();
        let mdp = Mdp::new(
            &grid,
            Dynamics {
                p_intended: p,
                ..Dynamics::default()
            },
        )
        .unwrap();
        let states = measured_states(&mdp);
        let (mean, unreachable) = expected_decisions_exact(&mdp, true, &[], &states)
            .unwrap()
            .unwrap();
        assert!((mean - 4.0).abs() < 1e-12, "p = {p}: {mean}");
        assert_eq!(unreachable, 0);
    }
}

#[test]
fn a_corridor_of_three_matches_its_hand_solved_times() {
    // L M R: to R, D(L) = 1 + ¾D(L) + ¼D(M), D(M) = 1 + ¼D(L) + ½D(M): D(M) = 8,
    // D(L) = 12; to M, D(L) = 4. The mean over the six ordered pairs is 8.
    let mdp = world("#####\n#G..#\n#####");
    let states = measured_states(&mdp);
    let (mean, _) = expected_decisions_exact(&mdp, true, &[], &states)
        .unwrap()
        .unwrap();
    assert!((mean - 8.0).abs() < 1e-12, "{mean}");
}

#[test]
fn the_fundamental_matrix_agrees_with_solving_each_target() {
    // Two independent computations of every pair's hitting time on the same chain.
    let mdp = four_rooms();
    let states = measured_states(&mdp);
    let n = states.len();
    let opts = hallways(&mdp);
    let p = decisions::tests_support::chain(&mdp, true, &opts, &states);
    let a = decisions::tests_support::fundamental(&p, n);
    let b = decisions::tests_support::per_target(&p, n);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "largest relative difference {worst}");
}

#[test]
fn outcome_distributions_sum_to_one_and_end_where_the_option_stops() {
    let mdp = four_rooms();
    for o in hallways(&mdp) {
        let h = outcome_distributions(&mdp, &o);
        let n = mdp.n_states();
        for s in 0..n {
            let row = &h[s * n..(s + 1) * n];
            let total: f64 = row.iter().sum();
            if o.can_start(StateId(s as u32)) {
                assert!((total - 1.0).abs() < 1e-9, "row {s} sums to {total}");
                for (t, &pr) in row.iter().enumerate() {
                    assert!(
                        pr == 0.0 || o.terminates(StateId(t as u32)),
                        "ends in {t}, where it runs on"
                    );
                }
            } else {
                assert_eq!(total, 0.0);
            }
        }
    }
}

#[test]
fn exact_decisions_agree_with_simulated_walks() {
    // Two rooms joined by a door, with the option to the door and the primitives: the
    // exact mean over pairs, and the mean of many walks between random pairs, within
    // four standard errors. (In four rooms the hallway options pull the walk to the
    // hallways so hard that a room's far corner takes ~10⁵ decisions: exact, but slow
    // to simulate.)
    let mdp = world("#########\n#G..#...#\n#.......#\n#...#...#\n#########");
    let door = mdp.state_at(crate::grid::Coord { row: 2, col: 4 }).unwrap();
    let opts = build_options(&mdp, &[door], 50.0, PlanParams::default()).unwrap();
    let walk = Walk::new(&mdp, true, &opts);
    let (exact, _) = expected_decisions_exact(&mdp, true, &opts, walk.states())
        .unwrap()
        .unwrap();
    let est = walk.pair_estimate(20_000, 1_000_000, u64::MAX, 3);
    assert_eq!(est.capped, 0);
    assert!(
        (est.value - exact).abs() < 4.0 * est.stderr,
        "exact {exact}, simulated {} ± {}",
        est.value,
        est.stderr
    );
    // And the door's option changes the walk: A alone gives another mean.
    let (plain, _) = expected_decisions_exact(&mdp, true, &[], walk.states())
        .unwrap()
        .unwrap();
    assert!((exact - plain).abs() > 1.0, "A∪door {exact} vs A {plain}");
}

#[test]
fn a_set_without_primitives_reports_the_pairs_it_never_stops_at() {
    // H alone: decisions end at the hallways or, where no hallway option starts, after
    // one random step; a state other than those is a target only at the first decision.
    let mdp = four_rooms();
    let opts = hallways(&mdp);
    let states = measured_states(&mdp);
    let (mean, unreachable) = expected_decisions_exact(&mdp, false, &opts, &states)
        .unwrap()
        .unwrap();
    assert!(mean.is_finite() && mean > 0.0);
    assert!(unreachable > 0);
    // By simulation: a walk from a hallway to a room's inner cell never stops there.
    let walk = Walk::new(&mdp, false, &opts);
    let hall = mdp.state_at(crate::grid::Coord { row: 3, col: 6 }).unwrap();
    let inner = mdp.state_at(crate::grid::Coord { row: 2, col: 2 }).unwrap();
    let mut rng = Rng::stream(1, &[]);
    assert_eq!(
        walk.decisions_between(hall, inner, 10_000, &mut walk::Budget(u64::MAX), &mut rng),
        Err(10_000)
    );
}

#[test]
fn cover_time_of_two_cells_is_four_decisions() {
    let mdp = world("####\n#G.#\n####");
    let walk = Walk::new(&mdp, true, &[]);
    let est = cover::cover_time(&walk, 20_000, 1_000_000, u64::MAX, 5);
    assert!(
        (est.value - 4.0).abs() < 4.0 * est.stderr,
        "{} ± {}",
        est.value,
        est.stderr
    );
}

#[test]
fn assess_labels_exact_and_estimated_and_is_seeded() {
    let mdp = four_rooms();
    let opts = hallways(&mdp);
    let q = assess(&mdp, true, &opts, &QualityParams::default(), 7).unwrap();
    assert!(q.decisions.exact && !q.cover_time.exact);
    assert_eq!((q.options, q.primitives), (4, true));
    assert_eq!(
        q,
        assess(&mdp, true, &opts, &QualityParams::default(), 7).unwrap()
    );
    let c = &q.cover_time;
    assert!(c.value > 0.0 && (1..=64).contains(&c.samples) && c.capped == 0);
    // A big world: the expected decisions are estimated, and say so.
    let big = Mdp::new(
        &crate::grid::Preset::OpenRoom
            .grid(Some((20, 20)), 0)
            .unwrap(),
        Dynamics::default(),
    )
    .unwrap();
    let params = QualityParams {
        pair_walks: 50,
        cover_walks: 4,
        ..QualityParams::default()
    };
    let qb = assess(&big, true, &[], &params, 1).unwrap();
    assert!(!qb.decisions.exact && qb.decisions.samples == 50);
}

#[test]
fn the_budget_bounds_walks_that_never_end() {
    // The hallway options alone stop only at the hallways (and nowhere else), so walks
    // to any other cell never end: each is cut at the cap. The budget then stops new
    // walks once its moves are spent: a decision is at least one move, so 1000 moves
    // with a cap of 300 decisions allow four walks at most, none reaching its target.
    let mdp = four_rooms();
    let opts = hallways(&mdp);
    let walk = Walk::new(&mdp, false, &opts);
    let cover = cover::cover_time(&walk, 64, 300, 1000, 3);
    assert!(cover.samples <= 4 && cover.capped == cover.samples && cover.value <= 300.0);
    // With the primitives the walks end well within the cap, so the budget is what
    // limits them: the walks taken are the first ones of the unbudgeted estimate.
    let walk = Walk::new(&mdp, true, &opts);
    let pairs = walk.pair_estimate(10_000, 1_000_000, 5_000, 4);
    assert!(pairs.samples < 10_000 && pairs.capped == 0);
    assert_eq!(
        pairs,
        walk.pair_estimate(pairs.samples, 1_000_000, u64::MAX, 4)
    );
}

#[test]
fn an_uneven_stationary_distribution_falls_back_to_solving_each_target() {
    // A 15 × 15 maze with its betweenness options and the primitives: the options pull
    // the walk back so often that π spans too many orders of magnitude for the
    // fundamental matrix (it fails outright here). One solve per target still meets
    // the hitting-time equations, and that is the answer.
    let grid = crate::grid::Preset::Maze.grid(Some((15, 15)), 0).unwrap();
    let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
    let opts = crate::discover::betweenness::subgoals(&mdp, 4)
        .unwrap()
        .options(&mdp, 50.0, PlanParams::default())
        .unwrap();
    let states = Walk::new(&mdp, true, &opts).states().to_vec();
    let n = states.len();
    let p = decisions::tests_support::chain(&mdp, true, &opts, &states);
    assert!(decisions::tests_support::fundamental_res(&p, n) > decisions::RESIDUAL_MAX);
    let per_target = decisions::tests_support::per_target(&p, n);
    assert!(decisions::residual(&p, &per_target, n) < 1e-12);
    let want = (0..n * n)
        .filter(|i| i / n != i % n)
        .map(|i| per_target[i])
        .sum::<f64>()
        / (n * n - n) as f64;
    let (mean, unreachable) = expected_decisions_exact(&mdp, true, &opts, &states)
        .unwrap()
        .unwrap();
    assert_eq!((mean, unreachable), (want, 0));
    // Where π is even (four rooms with the hallways), the fundamental matrix is kept and
    // meets the equations as closely as the per-target solves.
    let four = four_rooms();
    let hall = hallways(&four);
    let states = Walk::new(&four, true, &hall).states().to_vec();
    let p = decisions::tests_support::chain(&four, true, &hall, &states);
    assert!(decisions::tests_support::fundamental_res(&p, states.len()) < 1e-9);
    // The residual itself: a wrong entry shows.
    let mut bad = decisions::tests_support::per_target(&p, states.len());
    bad[1] *= 1.001;
    assert!(decisions::residual(&p, &bad, states.len()) > 1e-4);
}
