//! The summary of an `experiment` or `paper` result as a plain-text table, for a person
//! at a terminal (the command line prints it to stderr there; stdout keeps the JSON).

use serde_json::Value;

use crate::experiment::{runs_at, top_subgoals};

/// The rows of one result's option sets: set, first, last, all, capped, mean subgoals,
/// the destination's runs (when the destination is known), the most frequent subgoals.
fn rows(exp: Option<&str>, result: &Value, out: &mut Vec<Vec<String>>) -> Option<()> {
    let reps = result.get("repetitions")?.as_u64()?;
    let dest = result.get("destination").and_then(|d| {
        let d = d.as_array()?;
        Some([d.first()?.as_u64()?, d.get(1)?.as_u64()?])
    });
    for set in result.get("sets")?.as_array()? {
        let m = set.get("summary")?;
        let num = |k: &str| m.get(k).and_then(Value::as_f64);
        let runs: Vec<[u64; 3]> = m
            .get("subgoal_runs")?
            .as_array()?
            .iter()
            .filter_map(|g| {
                let g = g.as_array()?;
                Some([
                    g.first()?.as_u64()?,
                    g.get(1)?.as_u64()?,
                    g.get(2)?.as_u64()?,
                ])
            })
            .collect();
        let mut row = exp.map(str::to_string).into_iter().collect::<Vec<_>>();
        row.push(set.get("name")?.as_str()?.to_string());
        for k in ["first", "last", "all"] {
            row.push(format!("{:.1}", num(k)?));
        }
        row.push(format!("{:.1} %", 100.0 * num("capped_fraction")?));
        row.push(format!("{:.2}", num("mean_subgoals")?));
        if let Some(d) = dest {
            row.push(format!("{}/{reps}", runs_at(&runs, d)));
        }
        row.push(top_subgoals(&runs, 4));
        out.push(row);
    }
    Some(())
}

/// The table for the result `json` of `stage` (`experiment` or `paper`); `None` for
/// another stage or a document without the summaries.
pub fn summary_table(stage: &str, json: &str) -> Option<String> {
    let v = crate::json::parse(json).ok()?;
    let mut body = Vec::new();
    let with_dest;
    let mut head: Vec<&str> = Vec::new();
    match stage {
        "experiment" => {
            with_dest = v.get("destination").is_some();
            rows(None, &v, &mut body)?;
        }
        "paper" => {
            head.push("experiment");
            with_dest = true;
            for e in v.get("experiments")?.as_array()? {
                rows(Some(e.get("id")?.as_str()?), e, &mut body)?;
            }
        }
        _ => return None,
    }
    // The summary's window (20 unless the runs were shorter), from the first set.
    let n = [&v]
        .into_iter()
        .chain(v.get("experiments").and_then(|e| e.get(0)))
        .find_map(|r| {
            r.get("sets")?
                .get(0)?
                .get("summary")?
                .get("summary_episodes")?
                .as_u64()
        })
        .unwrap_or(20);
    let (first, last) = (format!("first {n}"), format!("last {n}"));
    head.extend(["set", &first, &last, "all", "capped", "subgoals"]);
    if with_dest {
        head.push("dest.");
    }
    head.push("most frequent subgoals (runs)");
    let cols = head.len();
    let width: Vec<usize> = (0..cols)
        .map(|c| {
            body.iter()
                .map(|r| r.get(c).map_or(0, |x| x.chars().count()))
                .chain([head[c].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    // Names and the subgoal list read from the left, numbers line up on the right.
    let left = |c: usize| head[c] == "set" || head[c] == "experiment";
    let line = |cells: &[String]| {
        let parts: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(c, x)| {
                if c + 1 == cols {
                    x.clone()
                } else if left(c) {
                    format!("{x:<w$}", w = width[c])
                } else {
                    format!("{x:>w$}", w = width[c])
                }
            })
            .collect();
        parts.join("  ").trim_end().to_string()
    };
    let mut out = line(&head.iter().map(|h| h.to_string()).collect::<Vec<_>>());
    out.push('\n');
    for r in &body {
        out.push_str(&line(r));
        out.push('\n');
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_paper_result_reads_as_an_aligned_table() {
        let json = r#"{"experiments": [{"id": "pond-0", "destination": [1, 1], "repetitions": 20,
            "sets": [
              {"name": "A", "summary": {"summary_episodes": 20, "first": 676.77, "last": 147.83, "all": 462.19,
               "capped_fraction": 0.0038, "mean_subgoals": 0.0, "subgoal_runs": []}},
              {"name": "A+L", "summary": {"first": 32.5, "last": 20.94, "all": 23.06,
               "capped_fraction": 0.0, "mean_subgoals": 2.75,
               "subgoal_runs": [[1, 1, 18], [6, 2, 12], [1, 4, 9], [3, 6, 7], [2, 1, 1]]}}]}]}"#;
        let t = summary_table("paper", json).unwrap();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 3, "{t}");
        assert_eq!(
            lines[0],
            "experiment  set  first 20  last 20    all  capped  subgoals  dest.  most frequent subgoals (runs)"
        );
        assert_eq!(
            lines[1],
            "pond-0      A       676.8    147.8  462.2   0.4 %      0.00   0/20"
        );
        assert_eq!(
            lines[2],
            "pond-0      A+L      32.5     20.9   23.1   0.0 %      2.75  18/20  (1,1) 18, (6,2) 12, (1,4) 9, (3,6) 7"
        );
    }

    #[test]
    fn an_experiment_result_without_a_destination_has_no_destination_column() {
        let json = r#"{"episodes": 5, "repetitions": 2, "sets": [{"name": "A", "summary":
            {"summary_episodes": 5, "first": 10.0, "last": 5.0, "all": 7.25, "capped_fraction": 0.5,
             "mean_subgoals": 0.0, "subgoal_runs": []}}]}"#;
        let t = summary_table("experiment", json).unwrap();
        assert_eq!(
            t,
            "set  first 5  last 5  all  capped  subgoals  most frequent subgoals (runs)\n\
             A       10.0     5.0  7.2  50.0 %      0.00\n"
        );
    }

    #[test]
    fn other_stages_and_other_documents_give_none() {
        assert_eq!(summary_table("train", r#"{"sets": []}"#), None);
        assert_eq!(summary_table("paper", "not json"), None);
        assert_eq!(summary_table("experiment", r#"{"sets": 3}"#), None);
    }
}
