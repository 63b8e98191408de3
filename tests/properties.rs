#![cfg(not(target_arch = "wasm32"))]
//! Property tests on small random grids: invariants that follow from the math, checked
//! against independent computations (exact linear solves, the Bellman operator).

use options_playground::demos::{self, DemoParams};
use options_playground::grid::{Cell, Coord, Grid};
use options_playground::mdp::{Action, Dynamics, Mdp, StateId};
use options_playground::plan::{policy_value_exact, PlanParams, Planner};
use proptest::prelude::*;

/// A random grid up to 7×7 with walls and ponds and a destination.
fn grids() -> impl Strategy<Value = Grid> {
    (2usize..=7, 2usize..=7)
        .prop_flat_map(|(w, h)| {
            (
                Just(w),
                Just(h),
                prop::collection::vec(0u8..6, w * h),
                0..w * h,
            )
        })
        .prop_map(|(w, h, codes, dest)| {
            let mut g = Grid::new(w, h).unwrap();
            g.set_destination(g.coord(dest)).unwrap();
            for (i, &code) in codes.iter().enumerate() {
                let cell = match code {
                    0 => Cell::Wall,
                    1 => Cell::Pond,
                    _ => Cell::Free,
                };
                let _ = g.set_cell(g.coord(i), cell); // the destination refuses: fine
            }
            g
        })
}

fn dynamics() -> impl Strategy<Value = Dynamics> {
    (
        prop_oneof![Just(2.0 / 3.0), 0.0f64..=1.0],
        prop_oneof![Just(0.97), 0.0f64..0.99],
    )
        .prop_map(|(p, gamma)| Dynamics {
            p_intended: p,
            gamma,
            ..Dynamics::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn value_iteration_is_a_bellman_fixed_point_and_its_policy_achieves_it(g in grids(), d in dynamics()) {
        let mdp = Mdp::new(&g, d).unwrap();
        let params = PlanParams::default();
        let plan = Planner::solve(&mdp, &params).unwrap();
        prop_assert!(plan.converged);
        // Bellman residual recomputed here from the sparse transitions.
        let r = mdp.enter_rewards();
        let mut worst = 0.0f64;
        for s in 0..mdp.n_states() {
            let sid = StateId(s as u32);
            if mdp.is_terminal(sid) { prop_assert_eq!(plan.v[s], 0.0); continue; }
            let q: Vec<f64> = Action::ALL.iter().map(|&a| {
                mdp.transitions(sid, a).map(|(t, p)| p * (r[t.idx()] + d.gamma * plan.v[t.idx()])).sum()
            }).collect();
            let best = q.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            worst = worst.max((best - plan.v[s]).abs() / plan.v[s].abs().max(1.0));
            // Every action in the optimal set is within the tie tolerance of the best.
            for a in plan.optimal[s].iter() {
                prop_assert!(best - q[a.idx()] <= 1e-6 * best.abs().max(1.0));
            }
            prop_assert!(plan.optimal[s].contains(plan.policy[s]));
            prop_assert_eq!(plan.optimal[s].first(), Some(plan.policy[s]));
        }
        prop_assert!(worst < 1e-8, "relative Bellman residual {}", worst);
        // The greedy policy's exact value (a linear solve) equals V up to what the tie
        // rule allows: the policy may take, in any state, an action up to
        // tie_tolerance·|max Q| below the best, and V has its residual, so in the sup
        // norm |V_π − V| ≤ (tie_tolerance·max|V| + residual)/(1 − γ).
        let exact = policy_value_exact(&mdp, &plan.policy).unwrap();
        let top = plan.v.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let bound = (params.tie_tolerance * top + 1e-8 * top) / (1.0 - d.gamma) + 1e-12 * top;
        for s in 0..mdp.n_states() {
            prop_assert!((exact[s] - plan.v[s]).abs() <= bound,
                "state {}: exact {} vs V {} (bound {})", s, exact[s], plan.v[s], bound);
        }
    }

    #[test]
    fn demonstrations_are_possible_and_start_where_the_destination_is_reachable(g in grids(), seed in 0u64..1000) {
        let mdp = Mdp::new(&g, Dynamics::default()).unwrap();
        let plan = Planner::solve(&mdp, &PlanParams::default()).unwrap();
        let reach = mdp.reach_distances(mdp.destination());
        match demos::generate(&mdp, &plan, &DemoParams { count: 5, cap: 200, ..Default::default() }, seed) {
            Ok(set) => {
                for (i, d) in set.demos.iter().enumerate() {
                    d.validate(&mdp, i).unwrap();
                    prop_assert!(reach[d.steps[0].0.idx()] != u32::MAX);
                    prop_assert!(d.reached(&mdp) || d.len() == 200);
                }
                let n_unreachable = reach.iter().filter(|&&x| x == u32::MAX).count();
                prop_assert_eq!(set.unreachable.len(), n_unreachable);
            }
            Err(e) => {
                // Only a destination nothing can reach is an error.
                prop_assert!(reach.iter().filter(|&&x| x != u32::MAX).count() == 1, "{}", e);
            }
        }
    }

    #[test]
    fn ascii_maps_round_trip(g in grids()) {
        let text = g.to_ascii();
        let back = Grid::from_ascii(&text).unwrap();
        prop_assert_eq!(back.to_ascii(), text);
        prop_assert_eq!(back.destination(), g.destination());
        prop_assert_eq!(back.cell(Coord::new(0, 0)).unwrap(), g.cell(Coord::new(0, 0)).unwrap());
    }
}
