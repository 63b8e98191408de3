//! The learning agent's parameters and their limits.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::schema::{fields_of, Describe, Field, Int, Key, Num, Shape};

/// Most episodes one agent may run.
pub const MAX_EPISODES: u32 = 100_000;
/// Largest step cap of one episode.
pub const MAX_CAP: u32 = 1_000_000;

/// The range of `alpha`.
pub const ALPHA: Num = Num {
    min: 0.0,
    max: 1.0,
    min_open: true,
    max_open: false,
    allowed: "must be in (0, 1]",
};
/// The range of `epsilon`.
pub const EPSILON: Num = Num {
    min: 0.0,
    max: 1.0,
    min_open: false,
    max_open: false,
    allowed: "must be in [0, 1]",
};
/// The range of `cap`.
pub const CAP: Int = Int::between(1, MAX_CAP as u64);
/// The range of `episodes`.
pub const EPISODES: Int = Int::between(1, MAX_EPISODES as u64);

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
        ALPHA.check("agent.alpha", self.alpha)?;
        EPSILON.check("agent.epsilon", self.epsilon)?;
        CAP.check("agent.cap", self.cap)?;
        EPISODES.check("agent.episodes", self.episodes)?;
        if !self.smdp && !self.intra {
            return Err(Error::InvalidRequest(
                "agent.smdp and agent.intra are both off: the agent would never learn; turn one on"
                    .into(),
            ));
        }
        Ok(())
    }
}

/// The keys of [`AgentParams`].
pub const AGENT_KEYS: &[Key] = &[
    Key::new(
        "alpha",
        ALPHA.shape(),
        "Step size α of the Q-learning updates (§2.2; the paper gives no value).",
    ),
    Key::new(
        "epsilon",
        EPSILON.shape(),
        "Exploration rate ε: the share of choices made uniformly among the options available in the state (§4.2).",
    ),
    Key::new(
        "cap",
        CAP.shape(),
        "Primitive steps after which an episode is cut; an option running at the cap is cut without its SMDP update (not in the paper).",
    ),
    Key::new(
        "episodes",
        EPISODES.shape(),
        "Episodes each agent learns for in every repetition (§4.2: 3000).",
    ),
    Key::new(
        "smdp",
        Shape::Bool,
        "SMDP Q-learning update of an option when it terminates, with its discounted return (§2.2).",
    ),
    Key::new(
        "intra",
        Shape::Bool,
        "Intra-option updates: on every primitive step, every option that would have taken that action is updated (§2.2).",
    ),
    Key::new(
        "interruption",
        Shape::Bool,
        "Stop a running option where continuing it is worth less than the best option available there (§2.2, last paragraph).",
    ),
];

impl Describe for AgentParams {
    const NAME: &'static str = "AgentParams";

    fn help() -> &'static str {
        "The learning agent: Q-learning over the options of a set (§2.2), as in the experiments of §4.2."
    }

    fn fields() -> Vec<Field> {
        fields_of::<Self>(AGENT_KEYS)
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
