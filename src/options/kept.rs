//! The policy bank a caller keeps between calls ([`KeptBank`]): the command line for
//! one request, each thread of an experiment for its repetitions, the page's worker for
//! its requests.

use super::bank::PolicyBank;
use super::learn::{learn_with, Learned};
use super::params::LearnParams;
use crate::demos::Demonstration;
use crate::error::Result;
use crate::mdp::Mdp;
use crate::plan::PlanParams;

/// A policy bank that outlives one call, owned by whoever calls again: the command
/// line for one request, each thread of an experiment for its repetitions, the page's
/// worker for its requests. The next call on the same transitions, γ, c and goal-plan
/// parameters reuses it: moving the destination, painting ponds, new demonstrations,
/// other switches or another repetition of an experiment solve no goal twice. Results
/// cannot depend on it (a goal's action sets are a function of the goal alone:
/// [`PolicyBank`]'s canonical batches); only the work does.
///
/// A bank larger than [`KEEP_BANK_BYTES`] is dropped after each call, unless the caller
/// holds it ([`KeptBank::hold`]) while it fills one bank over several calls.
#[derive(Default)]
pub struct KeptBank {
    bank: Option<PolicyBank>,
    held: bool,
}

impl KeptBank {
    /// An empty keeper: the first call builds the bank.
    pub fn new() -> KeptBank {
        KeptBank::default()
    }

    /// Runs `f` with the kept bank when it fits `mdp`, `c` and `goal_plan`, else with a
    /// new one, and keeps the bank afterwards (if at most [`KEEP_BANK_BYTES`]). A
    /// request whose `c` or `goal_plan` is invalid fails here and leaves the kept bank.
    pub fn with<T>(
        &mut self,
        mdp: &Mdp,
        c: f64,
        goal_plan: PlanParams,
        f: impl FnOnce(&mut PolicyBank) -> Result<T>,
    ) -> Result<T> {
        let mut bank = match self.bank.take() {
            Some(bank) if bank.fits(mdp, c, &goal_plan) => bank,
            other => match PolicyBank::new(mdp, c, goal_plan) {
                Ok(bank) => bank,
                Err(e) => {
                    self.bank = other;
                    return Err(e);
                }
            },
        };
        let out = f(&mut bank);
        if self.held || bank.full_bytes() <= KEEP_BANK_BYTES {
            self.bank = Some(bank);
        }
        out
    }

    /// While `on`, keeps the bank between calls whatever its size: for a caller that
    /// fills one bank over several calls and then runs the stage on it (the page's stage
    /// worker importing its helpers' goals at 128², where a bank needs 130 MB). The
    /// stage itself holds the whole bank while it runs, so holding it raises no peak.
    /// Turning it off drops a bank larger than [`KEEP_BANK_BYTES`].
    pub fn hold(&mut self, on: bool) {
        self.held = on;
        if !on
            && self
                .bank
                .as_ref()
                .is_some_and(|b| b.full_bytes() > KEEP_BANK_BYTES)
        {
            self.bank = None;
        }
    }

    /// [`learn`](super::learn::learn) with this bank (reused when it fits, kept afterwards).
    pub fn learn(
        &mut self,
        mdp: &Mdp,
        demos: &[Demonstration],
        params: &LearnParams,
        seed: u64,
    ) -> Result<Learned> {
        params.validate()?;
        self.with(mdp, params.c, params.goal_plan, |bank| {
            learn_with(bank, mdp, demos, params, seed)
        })
    }

    /// Drops the kept bank, so the next call starts cold (benchmarks of the cold
    /// pipeline).
    pub fn clear(&mut self) {
        self.bank = None;
    }

    /// Whether a bank is kept.
    pub fn is_empty(&self) -> bool {
        self.bank.is_none()
    }
}

/// The largest bank a [`KeptBank`] keeps between calls, counted as if every goal were
/// solved: 64 MB (a 90×90 open grid; 64×64 needs 7.4 MB, 128×128 would need 130 MB
/// and is never kept).
pub const KEEP_BANK_BYTES: usize = 64 << 20;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Preset;
    use crate::mdp::{Dynamics, StateId};

    /// A 128² bank (130 MB were it full) is dropped after each call unless it is held;
    /// held, the next call finds the goals the one before solved; released, it goes. A
    /// small bank is kept either way.
    #[test]
    fn a_bank_too_large_to_keep_is_kept_while_held() {
        let open = |side| {
            let grid = Preset::OpenRoom.grid(Some((side, side)), 0).unwrap();
            Mdp::new(&grid, Dynamics::default()).unwrap()
        };
        let solved = |kept: &mut KeptBank, mdp: &Mdp, ensure: bool| {
            kept.with(mdp, 50.0, PlanParams::default(), |bank| {
                if ensure {
                    bank.ensure(mdp, &[StateId(0)])?;
                }
                Ok(bank.solved)
            })
            .unwrap()
        };
        let big = open(128);
        let mut kept = KeptBank::new();
        assert!(solved(&mut kept, &big, true) > 0);
        assert!(kept.is_empty(), "a 128² bank is kept without a hold");
        kept.hold(true);
        let first = solved(&mut kept, &big, true);
        assert!(first > 0);
        assert_eq!(
            solved(&mut kept, &big, false),
            first,
            "the held bank was not kept"
        );
        kept.hold(false);
        assert!(kept.is_empty(), "released, the 128² bank stays");
        assert_eq!(solved(&mut kept, &big, false), 0);
        let small = open(13);
        let first = solved(&mut kept, &small, true);
        kept.hold(true);
        kept.hold(false);
        assert_eq!(solved(&mut kept, &small, false), first);
    }
}
