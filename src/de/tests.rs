//! The reader against serde, its plain reference: on every type a request reads, and on
//! values mutated from a valid one (each part replaced by a wrong type, a negative, a
//! fraction, a huge number, an unknown field, a wrong length, …), [`FromJson`] through
//! `api::parse_at` gives what serde's derive through `api::parse_at_serde` gives: the
//! same value or the same message at the same place.

use super::*;
use crate::api::{parse_at, parse_at_serde};
use serde_json::json;
use std::fmt::Debug;

/// What a mutated part is replaced by.
fn replacements() -> Vec<Value> {
    vec![
        json!(null),
        json!(true),
        json!(false),
        json!(0),
        json!(1),
        json!(7),
        json!(-1),
        json!(-9223372036854775808i64),
        json!(4294967295u64),
        json!(4294967296u64),
        json!(9223372036854775808u64),
        json!(18446744073709551615u64),
        json!(1.5),
        json!(2.0),
        json!(-0.0),
        json!(1e300),
        json!(-2.5e-300),
        json!(0.1),
        json!(123456789012345680000.0),
        json!("x"),
        json!(""),
        json!("a \"quoted\"\nline"),
        json!("first"),
        json!("random"),
        json!("greedy"),
        json!([]),
        json!([1]),
        json!([1, 2]),
        json!([1, 2, 3]),
        json!([[1, 2]]),
        json!([1, "x"]),
        json!(["x", 1, 2]),
        json!([[1, 2], [3, -4]]),
        json!({}),
        json!({"bogus": 1}),
        json!({"first": null}),
        json!({"first": 1}),
        json!({"random": null, "first": null}),
    ]
}

/// `v` with one part changed, for every part and every change (the part replaced, an
/// object's field added or removed, a list's element removed, doubled or added).
fn mutations(v: &Value) -> Vec<Value> {
    let mut out: Vec<Value> = replacements();
    match v {
        Value::Object(m) => {
            let mut extra = m.clone();
            extra.insert("bogus".into(), json!(1));
            out.push(Value::Object(extra));
            for (k, x) in m {
                let mut without = m.clone();
                without.remove(k);
                out.push(Value::Object(without));
                for y in mutations(x) {
                    let mut with = m.clone();
                    with.insert(k.clone(), y);
                    out.push(Value::Object(with));
                }
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut without = a.clone();
                without.remove(i);
                out.push(Value::Array(without));
                let mut twice = a.clone();
                twice.insert(i, x.clone());
                out.push(Value::Array(twice));
                for y in mutations(x) {
                    let mut with = a.clone();
                    with[i] = y;
                    out.push(Value::Array(with));
                }
            }
            let mut longer = a.clone();
            longer.push(json!("x"));
            out.push(Value::Array(longer));
        }
        _ => {}
    }
    out
}

/// Both readers on `v`: the same value or the same message.
fn same<T: FromJson + serde::de::DeserializeOwned + PartialEq + Debug>(v: &Value) {
    let fast = parse_at::<T>(v.clone(), "key").map_err(|e| e.message());
    let plain = parse_at_serde::<T>(v.clone(), "key").map_err(|e| e.message());
    assert_eq!(fast, plain, "{} on {v}", std::any::type_name::<T>());
}

/// Both readers on every mutation of `base` (and on `base`, which must read). Returns
/// how many of the values read and how many were refused.
fn agree<T: FromJson + serde::de::DeserializeOwned + PartialEq + Debug>(
    base: Value,
) -> (usize, usize) {
    assert!(
        parse_at::<T>(base.clone(), "key").is_ok(),
        "{} on {base}",
        std::any::type_name::<T>()
    );
    let (mut ok, mut refused) = (0, 0);
    for v in std::iter::once(base.clone()).chain(mutations(&base)) {
        same::<T>(&v);
        if parse_at::<T>(v, "key").is_ok() {
            ok += 1;
        } else {
            refused += 1;
        }
    }
    (ok, refused)
}

/// Both readers on every mutation of `T::default()` as a request writes it.
fn agree_default<T>()
where
    T: FromJson + serde::de::DeserializeOwned + serde::Serialize + Default + PartialEq + Debug,
{
    let (ok, refused) = agree::<T>(serde_json::to_value(T::default()).unwrap());
    // The corpus tries both sides: values read and values refused.
    assert!(ok > 0 && refused > 0, "{ok} read, {refused} refused");
}

#[test]
fn scalars_read_as_serde_reads_them() {
    for v in replacements() {
        same::<bool>(&v);
        same::<u32>(&v);
        same::<u64>(&v);
        same::<usize>(&v);
        same::<i64>(&v);
        same::<f64>(&v);
        same::<String>(&v);
        same::<Value>(&v);
        same::<Map<String, Value>>(&v);
        same::<Option<u32>>(&v);
    }
}

#[test]
fn lists_pairs_and_arrays_read_as_serde_reads_them() {
    agree::<Vec<String>>(json!(["a", "b"]));
    agree::<(u32, u32)>(json!([3, 6]));
    agree::<Option<(i64, i64)>>(json!([-3, 6]));
    agree::<Vec<(i64, i64)>>(json!([[1, 2], [3, 4]]));
    agree::<Vec<Vec<(i64, i64)>>>(json!([[[1, 2]], [], [[3, 4], [5, 6]]]));
    agree::<Vec<Vec<Option<f64>>>>(json!([[0, 1.5, null], [2, 0]]));
    agree::<Vec<[usize; 2]>>(json!([[1, 2], [3, 4]]));
    agree::<[u64; 5]>(json!([1, 2, 3, 4, 5]));
    agree::<Vec<[u32; 2]>>(json!([[0, 1]]));
    agree::<Option<Vec<Value>>>(json!(["x", {"name": "y"}]));
    agree::<Map<String, Value>>(json!({"a": 1, "b": [2]}));
}

#[test]
fn parameter_types_read_as_serde_reads_them() {
    agree_default::<crate::agents::AgentParams>();
    agree_default::<crate::plan::PlanParams>();
    agree_default::<crate::demos::DemoParams>();
    agree_default::<crate::options::LearnParams>();
    agree_default::<crate::mdp::Dynamics>();
    agree_default::<crate::mdp::Rewards>();
    agree_default::<crate::experiment::spec::RepeatParams>();
    agree_default::<crate::experiment::spec::SetParams>();
    agree_default::<crate::experiment::intervals::IntervalParams>();
    agree_default::<crate::experiment::transfer::TransferParams>();
    // Non-default choices and a nested type's fields.
    agree::<crate::demos::DemoParams>(json!({"ties": "random", "waypoints": [[1, 2], [3, 4]]}));
    agree::<crate::mdp::Dynamics>(json!({"gamma": 0.5, "rewards": {"free": -1, "pond": -5}}));
}

#[cfg(feature = "discover")]
#[test]
fn discovery_parameter_types_read_as_serde_reads_them() {
    use crate::discover::betweenness::BetweennessParams;
    use crate::discover::bpe::BpeParams;
    use crate::discover::changepoint::ChangepointParams;
    use crate::discover::covering::CoveringParams;
    use crate::discover::ddo::DdoParams;
    use crate::discover::diverse_density::DdParams;
    use crate::discover::eigenoptions::EigenoptionsParams;
    use crate::discover::planted::PlantedParams;
    use crate::discover::DiscoverParams;
    agree_default::<DiscoverParams>();
    agree_default::<DdoParams>();
    agree_default::<BetweennessParams>();
    agree_default::<BpeParams>();
    agree_default::<PlantedParams>();
    agree_default::<DdParams>();
    agree_default::<ChangepointParams>();
    agree_default::<EigenoptionsParams>();
    agree_default::<CoveringParams>();
}

#[test]
fn slice_sums_read_as_serde_reads_them() {
    let sums = json!({
        "name": "L",
        "steps": [10, 8],
        "steps_sq": [100, 64],
        "capped": [0, 0],
        "subgoals": 2,
        "subgoal_runs": [[3, 1], [7, 1]],
        "runs": [[0, 10, 8, 18, 1]]
    });
    agree::<crate::experiment::SetSums>(sums.clone());
    agree::<crate::experiment::Partial>(json!({"reps": [[0, 1]], "sets": [sums.clone()]}));
    agree::<crate::experiment::Partial>(json!({
        "reps": [[0, 2]],
        "sets": [],
        "goals": [{"cell": [1, 2], "sets": [sums]}]
    }));
}

#[test]
fn demonstrations_and_waypoints_read_as_serde_reads_them() {
    agree::<Vec<crate::api::world::Raw>>(json!([
        {"states": [1, 2], "actions": [0, 3], "final_state": 3},
        {"states": [5], "actions": [1], "final_state": 6, "reached": true, "cells": [[0, 1]]}
    ]));
    agree::<crate::demos::Waypoints>(json!([[1, 2], [3, 4]]));
}

#[test]
fn a_struct_given_as_a_list_reads_as_serde_reads_it() {
    // serde's derive also takes a struct's fields in order, as a list.
    same::<crate::plan::PlanParams>(&json!([]));
    same::<crate::agents::AgentParams>(&json!(["....", "..G"]));
    same::<crate::agents::AgentParams>(&json!([0.5, 0.1, "x", 3]));
    same::<crate::agents::AgentParams>(&json!([0.5, 0.1, 0.9, 3, 4, 5, 6, 7, 8, 9, 10, 11]));
    same::<crate::mdp::Dynamics>(&json!([0.9, 0.9, [1, "x"]]));
    let e = parse_at::<crate::agents::AgentParams>(json!(["....", "..G"]), "agent").unwrap_err();
    assert_eq!(
        e.message(),
        "agent[0]: invalid type: string \"....\", expected a number"
    );
    // A struct with required fields: the search tried no part of the list (an empty
    // one fails), so serde's message and place are the rule.
    for v in [
        json!([[1, 2], []]),
        json!([[1, 2]]),
        json!([[1, 2], [], 3]),
        json!([[1, -2], []]),
        json!([]),
    ] {
        type Goal = crate::experiment::stats::GoalSums;
        let fast = parse_at::<Goal>(v.clone(), "key").map_err(|e| e.message());
        let plain = parse_at_serde::<Goal>(v.clone(), "key").map_err(|e| e.message());
        assert_eq!(fast, plain, "{v}");
    }
    let e = parse_at::<crate::experiment::stats::GoalSums>(json!([[1, 2]]), "key").unwrap_err();
    assert_eq!(
        e.message(),
        "key: invalid length 1, expected struct GoalSums with 2 elements"
    );
}

#[test]
fn a_fault_is_placed_inside_the_value() {
    let e = parse_at::<crate::agents::AgentParams>(json!({"cap": "x"}), "agent").unwrap_err();
    assert_eq!(
        e.message(),
        "agent.cap: invalid type: string \"x\", expected an integer from 0 to 4294967295"
    );
    let e = parse_at::<Vec<Vec<Option<f64>>>>(json!([[1], [2, "y"]]), "distances").unwrap_err();
    assert_eq!(
        e.message(),
        "distances[1][1]: invalid type: string \"y\", expected a number"
    );
    let e = parse_at::<crate::plan::PlanParams>(json!({"bogus": 1}), "plan").unwrap_err();
    assert!(
        e.message()
            .starts_with("plan: unknown field `bogus`, expected "),
        "{}",
        e.message()
    );
    // Two faults: the first in the object's order is told, at its place.
    let e = parse_at::<crate::agents::AgentParams>(json!({"alpha": "a", "cap": "c"}), "agent")
        .unwrap_err();
    assert!(e.message().starts_with("agent.alpha: "), "{}", e.message());
}
