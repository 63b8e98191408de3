//! The sweep schedule of a goal batch: which positions each sweep covers (the growing
//! front, the trailing edge), which sweeps test the stopping rule, the over-relaxed
//! phase and its guards, and when a batch stops (only on a full plain sweep that passes
//! the plain rule).
//!
//! Assumes a batch set up by [`GoalPlanner::prepare`] and ω set
//! ([`GoalPlanner::relaxation`]).

use super::GoalPlanner;

impl GoalPlanner<'_> {
    /// Gauss–Seidel sweeps over the batch, in two phases when the planner
    /// over-relaxes (ω > 1, see [`GoalPlanner::relaxation`]):
    ///
    /// 1. Over-relaxed sweeps (W′ = (1 − ω)·W + ω·backup; states holding one of the
    ///    batch's goals are updated plainly) behind a front [`RELAX_FRONT_SPEED`] layers
    ///    per sweep fast (they need fewer sweeps than a one-layer front takes to cross a
    ///    room), tested every [`TEST_EVERY`]-th sweep with the trailing edge, until one
    ///    passes the stopping rule at [`RELAX_TIGHTER`] times the tolerance; then the
    ///    values are checked to be finite and in [0, c].
    /// 2. Plain sweeps from there, behind a growing front: sweep k covers only the
    ///    states within [`FRONT_LEAD`] + [`FRONT_SPEED`]·k moves of the goals (farther
    ///    ones cannot have a useful value yet: the value wave needs sweeps to travel
    ///    out; after phase 1 the front starts at the last layer). The stopping rule is
    ///    tested only on full sweeps, and a solve stops only on a full plain sweep that
    ///    passes it: the plain rule, whatever phase 1 did.
    ///
    /// If phase 1 runs past [`RELAX_BUDGET_PER_LAYER`]·depth + [`RELAX_BUDGET`] sweeps,
    /// phase 2 starts where it is (`relax_timeouts`); if it leaves values out of range,
    /// the batch starts again from zero with plain sweeps only (`relax_restarts`).
    /// Returns (sweeps, converged).
    pub(super) fn sweep_lanes(&mut self) -> (u32, bool) {
        let m = self.order.len();
        // Corridors (a breadth-first depth well beyond a room's 2·√m) take the faster
        // front: their optimal actions are right early and the values settle along
        // long paths, so covering them sooner saves sweeps.
        let depth = self.layer_end.len();
        let speed = if depth * depth > FRONT_CORRIDOR_RATIO * FRONT_CORRIDOR_RATIO * m {
            FRONT_SPEED_CORRIDORS
        } else {
            FRONT_SPEED
        };
        let max_sweeps = self.params.max_sweeps;
        let budget = RELAX_BUDGET_PER_LAYER * depth as u32 + RELAX_BUDGET;
        let mut relaxing = self.omega > 1.0;
        let mut sweeps = 0;
        // Where the plain phase's front starts: after phase 1, at the last layer.
        let mut front_from = if relaxing { depth } else { 0 };
        let mut plain_sweeps = 0;
        // The trailing edge: positions before `start` have settled (the stopping rule
        // holds there) and are left out, until a full sweep verifies the whole batch.
        let mut start = 0;
        let mut verify = false;
        loop {
            sweeps += 1;
            let end = if relaxing {
                let front = FRONT_LEAD + RELAX_FRONT_SPEED * sweeps as usize;
                self.layer_end.get(front).map_or(m, |&e| e as usize)
            } else {
                plain_sweeps += 1;
                let front = front_from + FRONT_LEAD + speed * plain_sweeps;
                self.layer_end.get(front).map_or(m, |&e| e as usize)
            };
            // The stopping rule is tested on sweeps that reach the last layer, every
            // TEST_EVERY-th one, and it stops only on a full, tested sweep: the plain
            // rule. The other sweeps skip the test's arithmetic.
            let last = sweeps >= max_sweeps;
            if verify || last {
                start = 0;
            }
            let swept_from = start;
            if end == m && (verify || last || sweeps % TEST_EVERY == 0) {
                let (converged, unsettled) = if relaxing {
                    self.sweep::<true, true>(start, end)
                } else {
                    self.sweep::<true, false>(start, end)
                };
                if converged && relaxing {
                    // Phase 2 from here, starting with a full tested sweep.
                    relaxing = false;
                    verify = !self.restart_if_out_of_range();
                    if !verify {
                        front_from = 0;
                    }
                } else {
                    if converged && start == 0 {
                        return (sweeps, true);
                    }
                    // Settled so far: verify on a full sweep next; else move the edge
                    // up to the first state not yet settled.
                    verify = converged;
                    if !converged {
                        start = self.trailing_edge(unsettled);
                    }
                }
            } else if relaxing {
                self.sweep::<false, true>(start, end);
            } else {
                self.sweep::<false, false>(start, end);
            }
            self.positions_swept += (end - swept_from) as u64;
            if last {
                return (sweeps, false);
            }
            if relaxing && sweeps >= budget {
                // Slow: plain sweeps from here (from zero if the values ran away).
                relaxing = false;
                self.relax_timeouts += 1;
                if self.restart_if_out_of_range() {
                    front_from = 0;
                }
                (start, verify) = (0, false);
            }
        }
    }

    /// At the end of an over-relaxed phase: unless every lane's W is finite and in
    /// [0, c] (the range of the exact values; a phase that ran away leaves it), resets
    /// the batch's values to the start of a solve (W = c at each lane's goal, 0
    /// elsewhere) for plain sweeps. Returns whether it did.
    fn restart_if_out_of_range(&mut self) -> bool {
        let (c, m) = (self.c, self.order.len());
        if self.w[..m]
            .iter()
            .all(|w| w.iter().all(|&x| (0.0..=c).contains(&x)))
        {
            return false;
        }
        self.relax_restarts += 1;
        for (w, &goal) in self.w[..m].iter_mut().zip(&self.goal_lane[..m]) {
            for (l, x) in w.iter_mut().enumerate() {
                *x = if goal & (1 << l) != 0 { c } else { 0.0 };
            }
        }
        true
    }

    /// The first position of the layer [`TRAIL_MARGIN`] layers inside the one holding
    /// position `p` (0 near the goals).
    fn trailing_edge(&self, p: usize) -> usize {
        let layer = self.layer_end.partition_point(|&e| e as usize <= p);
        match layer.checked_sub(self.trail_margin) {
            Some(j) if j > 0 => self.layer_end[j - 1] as usize,
            _ => 0,
        }
    }

    /// One Gauss–Seidel sweep over the positions `start..end` of the order. With `TEST`,
    /// returns whether no lane moved by more than the tolerance (the stopping rule), and
    /// the first position where one moved by more than [`TRAIL_SETTLED`] times it (the
    /// order's length if none did); without, skips that test.
    fn sweep<const TEST: bool, const RELAX: bool>(
        &mut self,
        start: usize,
        end: usize,
    ) -> (bool, usize) {
        let m = self.order.len();
        if !TEST {
            self.sweep_range::<false, false, RELAX>(start, end);
            return (false, m);
        }
        // The edge's extra test only up to the first state not yet settled (in a room
        // a few layers from `start`), the plain test after it.
        let (settled_part, unsettled) = self.sweep_range::<true, true, RELAX>(start, end);
        if unsettled == m {
            return (settled_part, m);
        }
        let (rest, _) = self.sweep_range::<true, false, RELAX>(unsettled + 1, end);
        (settled_part && rest, unsettled)
    }

    /// One sweep over the positions `start..end` ([`GoalPlanner::sweep`]); with `EDGE`
    /// it stops after the first state not yet settled and returns its position (else
    /// the order's length). The SIMD sweep where there is one (`sweep_simd.rs`), else
    /// the scalar sweep (`sweep.rs`); the tests can choose the scalar one anywhere.
    #[cfg(all(
        not(test),
        any(
            all(target_arch = "wasm32", target_feature = "simd128"),
            all(target_arch = "x86_64", target_feature = "sse2")
        )
    ))]
    #[inline(always)]
    fn sweep_range<const TEST: bool, const EDGE: bool, const RELAX: bool>(
        &mut self,
        start: usize,
        end: usize,
    ) -> (bool, usize) {
        self.sweep_range_simd::<TEST, EDGE, RELAX>(start, end)
    }

    /// See the other `sweep_range`: the SIMD sweep unless `scalar_sweeps` is set.
    #[cfg(all(
        test,
        any(
            all(target_arch = "wasm32", target_feature = "simd128"),
            all(target_arch = "x86_64", target_feature = "sse2")
        )
    ))]
    #[inline(always)]
    fn sweep_range<const TEST: bool, const EDGE: bool, const RELAX: bool>(
        &mut self,
        start: usize,
        end: usize,
    ) -> (bool, usize) {
        if self.scalar_sweeps {
            self.sweep_range_scalar::<TEST, EDGE, RELAX>(start, end)
        } else {
            self.sweep_range_simd::<TEST, EDGE, RELAX>(start, end)
        }
    }

    /// See the other `sweep_range`: targets without SIMD have the scalar sweep only.
    #[cfg(not(any(
        all(target_arch = "wasm32", target_feature = "simd128"),
        all(target_arch = "x86_64", target_feature = "sse2")
    )))]
    #[inline(always)]
    fn sweep_range<const TEST: bool, const EDGE: bool, const RELAX: bool>(
        &mut self,
        start: usize,
        end: usize,
    ) -> (bool, usize) {
        self.sweep_range_scalar::<TEST, EDGE, RELAX>(start, end)
    }
}

/// The stopping rule is tested on every TEST_EVERY-th full sweep only; the sweeps in
/// between skip the test's arithmetic (a subtraction, two absolute values, a multiply,
/// a compare and a bit mask per pair of lanes, a large share of a sweep in wasm). A
/// batch may so stop up to TEST_EVERY − 1 sweeps after the first sweep that passes the
/// rule, never before it: its values are at least as converged as the plain rule's.
pub(super) const TEST_EVERY: u32 = 4;
/// The over-relaxed phase's stopping tolerance, as a fraction of the plain rule's: the
/// plain sweeps that follow then start from values at least as converged as plain
/// sweeps' own would be, so over-relaxation leaves the plain rule's error and action
/// sets (at the tolerance itself a few action sets of large open rooms differed from a
/// 1e-13 solve).
pub(super) const RELAX_TIGHTER: f64 = 0.25;
/// The front's speed in the over-relaxed phase (layers per sweep): over-relaxed sweeps
/// need fewer sweeps than a one-layer front takes to cross a room, so it moves faster
/// than the plain phase's.
pub(super) const RELAX_FRONT_SPEED: usize = 2;
/// The over-relaxed phase of a batch hands over to plain sweeps after
/// RELAX_BUDGET_PER_LAYER·depth + RELAX_BUDGET sweeps (depth: the batch's breadth-first
/// layers), a guard against an ω too large for the batch: an over-relaxed phase that
/// converges takes far fewer.
pub(super) const RELAX_BUDGET_PER_LAYER: u32 = 2;
/// See [`RELAX_BUDGET_PER_LAYER`].
pub(super) const RELAX_BUDGET: u32 = 40;

/// Layers kept behind the innermost one not yet settled when the trailing edge advances
/// (see `GoalPlanner::sweep_lanes`): the layers just inside it are still moving a
/// little, and are swept until they settle too.
pub(super) const TRAIL_MARGIN: usize = 2;

/// A state has settled, for the trailing edge, when its last tested change was at most
/// this fraction of the stopping tolerance: a tenfold margin below the largest fraction
/// at which every tested world still gives a 1e-13 solve's action sets, so the layers
/// left out keep the plain rule's error (test
/// `the_trailing_edge_leaves_the_error_of_the_plain_rule`).
pub(super) const TRAIL_SETTLED: f64 = 0.01;

/// The front of [`GoalPlanner`]'s sweeps: sweep k covers the states within
/// FRONT_LEAD + FRONT_SPEED·k moves of the batch's goals (FRONT_SPEED_CORRIDORS·k in
/// corridor-like batches). States beyond it cannot hold a useful value yet: the value
/// wave needs sweeps to travel out.
pub(super) const FRONT_LEAD: usize = 5;
/// See [`FRONT_LEAD`]. One layer per sweep: with the trailing edge a layer's work is
/// the sweeps between the front's arrival and its settling, which a slow front keeps
/// short; a slower one leaves the far layers waiting.
pub(super) const FRONT_SPEED: usize = 1;
/// The front's speed for a batch whose breadth-first depth exceeds
/// FRONT_CORRIDOR_RATIO·√(states swept) (mazes and corridors; an open room's depth is
/// about 2·√m): along corridors the optimal actions are right early and the values
/// settle along long paths, so covering them sooner saves sweeps; in rooms that speed
/// would cost updates, so they keep [`FRONT_SPEED`].
pub(super) const FRONT_SPEED_CORRIDORS: usize = 3;
/// See [`FRONT_SPEED_CORRIDORS`].
pub(super) const FRONT_CORRIDOR_RATIO: usize = 3;
