//! The learning agent's parameters and their limits.

use serde::{Deserialize, Serialize};

use crate::error::{check_f64, Error, Result};

/// Most episodes one agent may run.
pub const MAX_EPISODES: u32 = 100_000;
/// Largest step cap of one episode.
pub const MAX_CAP: u32 = 1_000_000;

/// Q-learning over options (§2.2). Defaults: the paper's ε = 0.1 and the issue's
/// α = 0.1 (the paper gives none), cap 10 000 primitive steps, 3000 episodes (§4.2),
/// SMDP and intra-option updates on, interruption off.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AgentParams {
    /// Step size α, in (0, 1].
    pub alpha: f64,
    /// Exploration rate ε of the ε-greedy choice over the available options, in [0, 1].
    pub epsilon: f64,
    /// Primitive steps after which an episode is cut, 1..=1 000 000.
    pub cap: u32,
    /// Episodes per agent, 1..=100 000.
    pub episodes: u32,
    /// SMDP Q-learning update when an option terminates.
    pub smdp: bool,
    /// Intra-option updates on every primitive step.
    pub intra: bool,
    /// Terminate an option early where continuing is worse than the best choice.
    pub interruption: bool,
}

impl Default for AgentParams {
    fn default() -> Self {
        AgentParams {
            alpha: 0.1,
            epsilon: 0.1,
            cap: 10_000,
            episodes: 3000,
            smdp: true,
            intra: true,
            interruption: false,
        }
    }
}

impl AgentParams {
    /// Whether the update switches are the defaults: intra-option and SMDP updates on,
    /// interruption off (the learning loop has a step compiled for them).
    pub fn default_switches(&self) -> bool {
        self.intra && self.smdp && !self.interruption
    }

    pub fn validate(&self) -> Result<()> {
        check_f64(
            "agent.alpha",
            self.alpha,
            self.alpha > 0.0 && self.alpha <= 1.0,
            "must be in (0, 1]",
        )?;
        check_f64(
            "agent.epsilon",
            self.epsilon,
            (0.0..=1.0).contains(&self.epsilon),
            "must be in [0, 1]",
        )?;
        if !(1..=MAX_CAP).contains(&self.cap) {
            return Err(Error::param(
                "agent.cap",
                self.cap,
                format!("must be between 1 and {MAX_CAP}"),
            ));
        }
        if !(1..=MAX_EPISODES).contains(&self.episodes) {
            return Err(Error::param(
                "agent.episodes",
                self.episodes,
                format!("must be between 1 and {MAX_EPISODES}"),
            ));
        }
        if !self.smdp && !self.intra {
            return Err(Error::InvalidRequest(
                "agent.smdp and agent.intra are both off: the agent would never learn; turn one on"
                    .into(),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_parameters_are_refused() {
        assert!(AgentParams::default().validate().is_ok());
        for p in [
            AgentParams {
                alpha: 0.0,
                ..Default::default()
            },
            AgentParams {
                alpha: 1.5,
                ..Default::default()
            },
            AgentParams {
                alpha: f64::NAN,
                ..Default::default()
            },
            AgentParams {
                epsilon: -0.1,
                ..Default::default()
            },
            AgentParams {
                epsilon: 1.01,
                ..Default::default()
            },
            AgentParams {
                cap: 0,
                ..Default::default()
            },
            AgentParams {
                cap: MAX_CAP + 1,
                ..Default::default()
            },
            AgentParams {
                episodes: 0,
                ..Default::default()
            },
            AgentParams {
                episodes: MAX_EPISODES + 1,
                ..Default::default()
            },
            AgentParams {
                smdp: false,
                intra: false,
                ..Default::default()
            },
        ] {
            assert!(p.validate().is_err(), "{p:?}");
        }
        assert!(AgentParams {
            alpha: 1.0,
            epsilon: 0.0,
            ..Default::default()
        }
        .validate()
        .is_ok());
    }
}
