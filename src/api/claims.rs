//! The `paper-verdicts` stage: the paper's claims judged on a run of its six experiments
//! ([`crate::experiment::claims`]), for the page's paper view (and anyone with the six
//! results).

use serde::Serialize;
use serde_json::{Map, Value};

use super::request::{raw, request, with, Request};
use super::to_value;
use crate::error::{Error, Result};
use crate::options::KeptBank;
use crate::schema::{Key, Shape};

const OUTCOMES: Key = Key::required(
    "outcomes",
    Shape::List(&Shape::Any, Some(6)),
    "The six experiments' results, each as {id: pond-0 … wall-47, results: what experiment-merge gave}.",
);
use crate::experiment::claims::{judge, stable_at, Outcome, SetOutcome, SETUPS};
use crate::experiment::runs_at;

/// Reads the results by hand from the request's JSON (they are the core's own output):
/// no derived deserializers, which would cost the page's module more than the rules.
fn field<'a>(v: &'a Value, key: &str, at: &str) -> Result<&'a Value> {
    v.get(key)
        .ok_or_else(|| Error::InvalidRequest(format!("{at}: missing \"{key}\"")))
}

fn number(v: &Value, key: &str, at: &str) -> Result<f64> {
    field(v, key, at)?
        .as_f64()
        .ok_or_else(|| Error::InvalidRequest(format!("{at}.{key}: not a number")))
}

fn numbers(v: &Value, key: &str, at: &str) -> Result<Vec<f64>> {
    let list = field(v, key, at)?
        .as_array()
        .ok_or_else(|| Error::InvalidRequest(format!("{at}.{key}: not a list")))?;
    list.iter()
        .map(|x| {
            x.as_f64()
                .ok_or_else(|| Error::InvalidRequest(format!("{at}.{key}: not a list of numbers")))
        })
        .collect()
}

fn subgoal_runs(v: &Value, at: &str) -> Result<Vec<[u64; 3]>> {
    let bad =
        || Error::InvalidRequest(format!("{at}.subgoal_runs: not a list of [row, col, runs]"));
    let list = field(v, "subgoal_runs", at)?.as_array().ok_or_else(bad)?;
    list.iter()
        .map(|x| {
            let t = x.as_array().filter(|t| t.len() == 3).ok_or_else(bad)?;
            let n = |k: usize| t[k].as_u64().ok_or_else(bad);
            Ok([n(0)?, n(1)?, n(2)?])
        })
        .collect()
}

/// A set's `per_run` (first, last, all: Σ steps per repetition), or None where the
/// result has none (then the claims that pair sets get no verdict).
fn per_run(s: &Value, at: &str) -> Result<Option<[Vec<u64>; 3]>> {
    let Some(v) = s.get("per_run") else {
        return Ok(None);
    };
    let list = |key: &str| -> Result<Vec<u64>> {
        let bad = || {
            Error::InvalidRequest(format!(
                "{at}.per_run.{key}: not a list of whole numbers of steps"
            ))
        };
        field(v, key, &format!("{at}.per_run"))?
            .as_array()
            .ok_or_else(bad)?
            .iter()
            .map(|x| x.as_u64().ok_or_else(bad))
            .collect()
    };
    Ok(Some([list("first")?, list("last")?, list("all")?]))
}

fn outcome(o: &Value, k: usize) -> Result<Outcome> {
    let at = format!("outcomes[{k}]");
    let id = field(o, "id", &at)?.as_str().unwrap_or_default();
    if !SETUPS.contains(&id) {
        return Err(Error::InvalidRequest(format!(
            "{at}.id: {id:?} is not one of the paper's setups ({})",
            SETUPS.join(", ")
        )));
    }
    let r = field(o, "results", &at)?;
    let at = format!("{at}.results");
    let reps = number(r, "repetitions", &at)?.max(1.0);
    let dest = numbers(r, "destination", &at)?;
    let destination = match dest[..] {
        [row, col] => [row as u64, col as u64],
        _ => {
            return Err(Error::InvalidRequest(format!(
                "{at}.destination: not [row, col]"
            )))
        }
    };
    let sets = field(r, "sets", &at)?
        .as_array()
        .ok_or_else(|| Error::InvalidRequest(format!("{at}.sets: not a list")))?;
    let mut out = Vec::with_capacity(sets.len());
    for (j, s) in sets.iter().enumerate() {
        let at = format!("{at}.sets[{j}]");
        let m = field(s, "summary", &at)?;
        let sat = format!("{at}.summary");
        out.push(SetOutcome {
            name: field(s, "name", &at)?
                .as_str()
                .unwrap_or_default()
                .to_string(),
            first: number(m, "first", &sat)?,
            last: number(m, "last", &sat)?,
            all: number(m, "all", &sat)?,
            capped_fraction: number(m, "capped_fraction", &sat)?,
            mean_subgoals: number(m, "mean_subgoals", &sat)?,
            destination_share: runs_at(&subgoal_runs(m, &sat)?, destination) as f64 / reps,
            stable_at: stable_at(&numbers(s, "mean", &at)?, &numbers(s, "smoothed", &at)?),
            runs: per_run(s, &at)?,
        });
    }
    Ok(Outcome {
        id: id.to_string(),
        episodes: number(r, "episodes", &at)? as u32,
        sets: out,
    })
}

request! {
    /// A `paper-verdicts` request.
    pub(super) struct VerdictsRequest {
        outcomes: Value = with(&OUTCOMES, raw),
    }
}

pub(super) fn verdicts_stage(req: Map<String, Value>, _: &mut KeptBank) -> Result<Value> {
    let list = VerdictsRequest::read(req, "paper-verdicts")?.outcomes;
    if list.is_null() {
        return Err(Error::InvalidRequest(
            "a paper-verdicts request needs \"outcomes\": [{\"id\": \"pond-0\", \"results\": …}, …]".into(),
        ));
    }
    let list = list
        .as_array()
        .ok_or_else(|| Error::InvalidRequest("outcomes: not a list".into()))?;
    let outcomes = list
        .iter()
        .enumerate()
        .map(|(k, o)| outcome(o, k))
        .collect::<Result<Vec<_>>>()?;
    let claims = judge(&outcomes)
        .into_iter()
        .map(|j| ClaimJson {
            number: j.number,
            figures: j.figures,
            claim: j.claim,
            rule: j.rule,
            verdict: j.verdict.map_or("not run", |v| v.as_str()),
            because: j.because,
        })
        .collect();
    to_value(&VerdictsResult { claims })
}

/// A `paper-verdicts` result: the paper's claims, each with its verdict on the run.
#[derive(Serialize)]
struct VerdictsResult {
    claims: Vec<ClaimJson>,
}

/// One claim of the paper judged ([`crate::experiment::claims`]).
#[derive(Serialize)]
struct ClaimJson {
    number: u8,
    /// The figures it is about.
    figures: &'static [u8],
    /// The claim, in the paper's words.
    claim: &'static str,
    /// The rule it is judged by.
    rule: &'static str,
    /// holds, partly, does not hold, or not run.
    verdict: &'static str,
    /// The numbers the verdict rests on.
    because: String,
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
