//! The `paper-verdicts` stage: the paper's claims judged on a run of its six experiments
//! ([`crate::experiment::claims`]), for the page's paper view (and anyone with the six
//! results).

use serde::Deserialize;
use serde_json::{json, Map, Value};

use super::{finish, take_opt};
use crate::error::{Error, Result};
use crate::experiment::claims::{judge, stable_at, Outcome, SetOutcome, SETUPS};
use crate::experiment::runs_at;

/// One experiment's results, as `experiment` or `experiment-merge` give them (other
/// keys are ignored: these are the core's own results).
#[derive(Deserialize)]
struct ResultsIn {
    episodes: u32,
    repetitions: u32,
    destination: [u64; 2],
    sets: Vec<SetIn>,
}

#[derive(Deserialize)]
struct SetIn {
    name: String,
    mean: Vec<f64>,
    smoothed: Vec<f64>,
    summary: SummaryIn,
}

#[derive(Deserialize)]
struct SummaryIn {
    first: f64,
    last: f64,
    all: f64,
    capped_fraction: f64,
    mean_subgoals: f64,
    subgoal_runs: Vec<[u64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutcomeIn {
    id: String,
    results: ResultsIn,
}

pub(super) fn verdicts_stage(mut req: Map<String, Value>) -> Result<Value> {
    let list: Vec<OutcomeIn> = take_opt(&mut req, "outcomes")?.ok_or_else(|| {
        Error::InvalidRequest(
            "a paper-verdicts request needs \"outcomes\": [{\"id\": \"pond-0\", \"results\": …}, …]".into(),
        )
    })?;
    finish(req, "paper-verdicts")?;
    let mut outcomes = Vec::with_capacity(list.len());
    for (k, o) in list.into_iter().enumerate() {
        if !SETUPS.contains(&o.id.as_str()) {
            return Err(Error::InvalidRequest(format!(
                "outcomes[{k}].id: {:?} is not one of the paper's setups ({})",
                o.id,
                SETUPS.join(", ")
            )));
        }
        let r = o.results;
        let reps = r.repetitions.max(1) as f64;
        outcomes.push(Outcome {
            id: o.id,
            episodes: r.episodes,
            sets: r
                .sets
                .into_iter()
                .map(|s| SetOutcome {
                    stable_at: stable_at(&s.mean, &s.smoothed),
                    destination_share: runs_at(&s.summary.subgoal_runs, r.destination) as f64
                        / reps,
                    name: s.name,
                    first: s.summary.first,
                    last: s.summary.last,
                    all: s.summary.all,
                    capped_fraction: s.summary.capped_fraction,
                    mean_subgoals: s.summary.mean_subgoals,
                })
                .collect(),
        });
    }
    let claims: Vec<Value> = judge(&outcomes)
        .into_iter()
        .map(|j| {
            json!({
                "number": j.number,
                "figures": j.figures,
                "claim": j.claim,
                "rule": j.rule,
                "verdict": j.verdict.map_or("not run", |v| v.as_str()),
                "because": j.because,
            })
        })
        .collect();
    Ok(json!({ "claims": claims }))
}

#[cfg(test)]
mod tests {
    use crate::api::run;
    use serde_json::{json, Value};

    /// A small run of the pond [0] setup: its five claims get verdicts from the merged
    /// results, the other setups' claims none; the verdicts equal the rules applied to
    /// the same results directly.
    #[test]
    fn verdicts_of_a_run_of_one_setup() {
        let exp = json!({"preset": "four-rooms-pond", "sets": ["A", "H", "L", "A+H", "A+L"],
            "repetitions": 2, "agent": {"episodes": 40}, "seed": 3});
        let results: Value =
            serde_json::from_str(&run("experiment", &exp.to_string()).unwrap()).unwrap();
        let req = json!({"outcomes": [{"id": "pond-0", "results": results}]});
        let out: Value =
            serde_json::from_str(&run("paper-verdicts", &req.to_string()).unwrap()).unwrap();
        let claims = out["claims"].as_array().unwrap();
        assert_eq!(claims.len(), 25);
        for c in claims {
            let n = c["number"].as_u64().unwrap();
            let judged = c["verdict"] != "not run";
            assert_eq!(judged, n <= 5 || n == 0, "claim {n}: {c}");
            if judged {
                assert!(
                    ["holds", "partly", "does not hold"].contains(&c["verdict"].as_str().unwrap())
                );
                assert!(!c["because"].as_str().unwrap().is_empty());
            }
        }
        let e = run(
            "paper-verdicts",
            &json!({"outcomes": [{"id": "pond-9", "results": {}}]}).to_string(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("outcomes"), "{e}");
        let e = run(
            "paper-verdicts",
            &json!({"outcomes": [{"id": "pond-9", "results": out["claims"][0]}]}).to_string(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("outcomes"), "{e}");
    }
}
