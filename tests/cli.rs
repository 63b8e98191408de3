#![cfg(not(target_arch = "wasm32"))]
//! The command line as a user meets it: JSON in, JSON out, exit 2 with one line on
//! stderr (and nothing on stdout) on bad input.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn cli(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_options-playground"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    // The program may refuse and exit before it has read all of stdin: a broken pipe
    // here is its answer, not a failure of the test.
    if let Err(e) = child.stdin.take().unwrap().write_all(stdin.as_bytes()) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    child.wait_with_output().unwrap()
}

fn rejects(stage: &str, request: &str, expect: &str) {
    let out = cli(&[stage], request);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{request}: {err}");
    assert!(out.stdout.is_empty(), "{request}: stdout must stay empty");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err:?}");
    assert!(
        err.contains(expect),
        "{request}: {err:?} should mention {expect:?}"
    );
}

#[test]
fn plan_reads_stdin_or_a_file_and_prints_one_json_document() {
    let out = cli(&["plan"], r#"{"preset": "four-rooms-pond"}"#);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["policy"].as_array().unwrap().len(), 121);
    let dir = std::env::temp_dir().join(format!("op-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("req.json");
    std::fs::write(&file, r#"{"preset": "four-rooms-pond"}"#).unwrap();
    let from_file = cli(&["plan", file.to_str().unwrap()], "");
    assert_eq!(from_file.stdout, out.stdout);
    rejects("plan", "", "malformed JSON");
    let missing = cli(&["plan", dir.join("missing.json").to_str().unwrap()], "");
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8(missing.stderr)
        .unwrap()
        .contains("cannot read"));
}

#[test]
fn mdp_lists_successors_with_probabilities_that_sum_to_one() {
    let out = cli(&["mdp"], r##"{"map": ["G.#", "..~"]}"##);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["n_states"], 5);
    let states = v["states"].as_array().unwrap();
    // State 4 is the pond at (1,2): entering it costs 10.
    assert_eq!(
        (states[4]["row"].as_u64(), states[4]["col"].as_u64()),
        (Some(1), Some(2))
    );
    assert_eq!(states[4]["reward"], -10.0);
    assert_eq!(states[0]["terminal"], true);
    // Cells name states; the ids stand beside them (the transitions use them).
    assert_eq!(v["destination"], serde_json::json!([0, 0]));
    assert_eq!(v["destination_state"], 0);
    for s in states {
        for a in s["transitions"].as_array().unwrap() {
            let pairs = a.as_array().unwrap();
            assert!(pairs.len() <= 5);
            let total: f64 = pairs.iter().map(|p| p[1].as_f64().unwrap()).sum();
            assert!((total - 1.0).abs() < 1e-12);
        }
    }
    // (0,1) moving E hits the wall: it stays w.p. 2/3 + 1/9 (N is off the grid too).
    let east = &states[1]["transitions"][2];
    let stay = east.as_array().unwrap().iter().find(|p| p[0] == 1).unwrap()[1]
        .as_f64()
        .unwrap();
    assert!((stay - (2.0 / 3.0 + 1.0 / 9.0)).abs() < 1e-15);
}

#[test]
fn every_kind_of_bad_input_is_one_clear_line_and_exit_2() {
    rejects("plan", "{", "malformed JSON");
    rejects("plan", "not json", "malformed JSON");
    rejects("plan", "[]", "must be a JSON object");
    rejects("plan", "{}", "names no world");
    rejects(
        "plan",
        r#"{"preset": "four-rooms-pond", "map": ["G"]}"#,
        "not both",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "size": [0, 13]}"#,
        "grid size 0×13",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "size": [13, 129]}"#,
        "between 2 and 128",
    );
    rejects("plan", r#"{"map": ["G..", ".."]}"#, "row 1 has 2 cells");
    rejects("plan", r#"{"map": ["G.x"]}"#, "unknown character 'x'");
    rejects("plan", r#"{"map": ["...", "..."]}"#, "no destination");
    rejects(
        "plan",
        r#"{"map": ["G.G", "..."]}"#,
        "more than one destination",
    );
    rejects(
        "plan",
        r##"{"map": ["G.#", "..."], "destination": [0, 2]}"##,
        "destination cannot be",
    );
    rejects(
        "plan",
        r##"{"map": ["G.#", "..."], "destination": [5, 0]}"##,
        "outside",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"p_intended": -0.1}}"#,
        "p_intended",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"p_intended": 1.01}}"#,
        "p_intended",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"gamma": 1.0}}"#,
        "gamma",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"gamma": -0.5}}"#,
        "gamma",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"gamma": NaN}}"#,
        "malformed JSON",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"gamma": 1e400}}"#,
        "malformed JSON",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"rewards": {"pond": 1e300}}}"#,
        "pond",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "plan": {"tolerance": 0}}"#,
        "tolerance",
    );
    rejects("demos", r#"{"preset": "open-room", "seed": 2.5}"#, "seed");
    rejects(
        "demos",
        r#"{"preset": "open-room", "seed": 9007199254740992}"#,
        "seed",
    );
    rejects("demos", r#"{"preset": "open-room", "seed": true}"#, "seed");
    rejects(
        "demos",
        r#"{"preset": "open-room", "demos": {"count": 0}}"#,
        "demos.count",
    );
    rejects(
        "demos",
        r#"{"preset": "open-room", "demos": {"cap": 0}}"#,
        "demos.cap",
    );
    rejects(
        "demos",
        r#"{"preset": "open-room", "demos": {"number": 3}}"#,
        "unknown field",
    );
    let walled_in: Vec<&str> = include_str!("data/walled-in.txt").lines().collect();
    rejects(
        "demos",
        &serde_json::json!({ "map": walled_in }).to_string(),
        "walled in",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "speed": 3}"#,
        "unknown key \"speed\"",
    );
    rejects("fly", r#"{"preset": "open-room"}"#, "unknown stage");
    // Refused before any input is read: the file named after it does not exist.
    let out = cli(&["experimnt", "/nonexistent/request.json"], "");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        err.contains("unknown stage \"experimnt\"") && err.contains("experiment"),
        "{err}"
    );
    let version = cli(&["--version"], "");
    assert!(version.status.success());
    assert_eq!(
        String::from_utf8(version.stdout).unwrap().trim(),
        format!("options-playground {}", env!("CARGO_PKG_VERSION"))
    );
    let usage = cli(&[], "");
    assert_eq!(usage.status.code(), Some(2));
}

#[test]
fn a_refused_value_is_named_by_its_place_in_the_request() {
    rejects(
        "train",
        r#"{"preset": "four-rooms-pond", "set": "A", "agent": {"cap": 1.5}}"#,
        "agent.cap: invalid type: floating point `1.5`, expected an integer from 0 to 4294967295",
    );
    rejects(
        "train",
        r#"{"preset": "four-rooms-pond", "set": "A", "agent": {"episodes": -3}}"#,
        "agent.episodes: invalid value: integer `-3`, expected an integer from 0 to 4294967295",
    );
    rejects(
        "segment",
        r#"{"preset": "four-rooms-wall", "demonstrations": [{"states": [10, 11, 12], "actions": [2, 2, 0], "final_state": 2}, {"states": [10, "x"], "actions": [2, 2], "final_state": 12}]}"#,
        "demonstrations[1].states[1]: invalid type: string \"x\", expected an integer",
    );
    rejects(
        "plan",
        r#"{"preset": "four-rooms-pond", "dynamics": {"rewards": {"pond": "deep"}}}"#,
        "dynamics.rewards.pond: invalid type: string \"deep\", expected a number",
    );
    rejects(
        "mdp",
        r#"{"preset": "four-rooms-pond", "subgoals": [[3, 6], [7]]}"#,
        "subgoals[1]: invalid length 1, expected a pair like [3, 6]",
    );
    rejects(
        "learn-options",
        r#"{"preset": "four-rooms-pond", "options": {"goal_plan": {"tolerance": "tight"}}}"#,
        "options.goal_plan.tolerance: invalid type: string \"tight\", expected a number",
    );
    rejects(
        "learn-options",
        r#"{"preset": "four-rooms-pond", "options": {"tie_break": ["nearest"]}}"#,
        "options.tie_break: invalid type: sequence, expected one of its names, as a string",
    );
    rejects(
        "train",
        r#"{"preset": "four-rooms-pond", "set": "A", "agent": {"speed": 3}}"#,
        "agent: unknown field `speed`, expected one of `alpha`",
    );
    // Counts and sizes are read as 32-bit everywhere, so wasm (32-bit usize) refuses
    // exactly what the native build refuses, with the same words.
    rejects(
        "demos",
        r#"{"preset": "open-room", "demos": {"count": 4294967296}}"#,
        "demos.count: invalid value: integer `4294967296`, expected an integer from 0 to 4294967295",
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "size": [4294967297, 3]}"#,
        "size: invalid value: integer `4294967297`, expected an integer from 0 to 4294967295",
    );
    // A long paste in the wrong place is cut in the message, which stays one short line.
    let out = cli(
        &["plan"],
        &format!(r#"{{"preset": "{}"}}"#, "x".repeat(200_000)),
    );
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("…\" (200000 characters); presets are:") && err.len() < 250,
        "{err}"
    );
    rejects(
        "plan",
        r#"{"preset": "open-room", "dynamics": {"gamma": 1e300}}"#,
        "gamma = 1e300 is out of range",
    );
    // A required field missing is named by serde itself, at its object.
    rejects(
        "segment",
        r#"{"preset": "four-rooms-wall", "demonstrations": [{"states": [10], "final_state": 11}]}"#,
        "demonstrations[0]: missing field `actions`",
    );
    // Two wrong fields: the first in the object's order (serde_json's, sorted) is
    // named at its place. (When serde's errors were placed after the fact, neither
    // field alone was to blame and the object was named; the reader of `src/de` meets
    // the faults in order, docs/decisions.md row 128.)
    rejects(
        "train",
        r#"{"preset": "four-rooms-pond", "set": "A", "agent": {"cap": "x", "alpha": "y"}}"#,
        "agent.alpha: invalid type: string \"y\", expected a number",
    );
    // The wrong element of a long list is found (the last of 2 000 demonstrations).
    let good = r#"{"states": [10, 11], "actions": [2, 2], "final_state": 12}"#;
    let mut demos = vec![good; 1999].join(", ");
    demos.push_str(r#", {"states": [10, 11], "actions": [2, 2.5], "final_state": 12}"#);
    rejects(
        "segment",
        &format!(r#"{{"preset": "four-rooms-wall", "demonstrations": [{demos}]}}"#),
        "demonstrations[1999].actions[1]: invalid type: floating point `2.5`, expected an integer",
    );
}

#[test]
fn demos_report_walled_off_states_and_start_elsewhere() {
    let out = cli(
        &["demos"],
        r##"{"map": ["G.#..", "..#..", "~~#.."], "seed": 4, "demos": {"count": 30}}"##,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The walled-off cells right of the wall, by their cells; the starts are states
    // row-major over non-wall cells: 0 G, 1 (0,1), 2 (0,3), 3 (0,4), 4 (1,0), …
    assert_eq!(
        v["unreachable"],
        serde_json::json!([[0, 3], [0, 4], [1, 3], [1, 4], [2, 3], [2, 4]])
    );
    for d in v["demonstrations"].as_array().unwrap() {
        let first = d["states"][0].as_u64().unwrap();
        assert!([1, 4, 5, 8, 9].contains(&first), "start {first}");
        assert_eq!(d["final_state"], 0);
    }
}

#[test]
fn an_experiment_writes_its_csv_and_svg_where_asked() {
    let dir = std::env::temp_dir().join(format!("op-cli-exp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let base = r#""preset": "four-rooms-wall", "sets": ["A", "A+H"], "repetitions": 2, "seed": 3, "agent": {"episodes": 25, "cap": 500}"#;
    let plain = cli(&["experiment"], &format!("{{{base}}}"));
    assert!(plain.status.success());
    let req = format!(
        r#"{{{base}, "out_dir": {:?}, "name": "walls-2"}}"#,
        dir.join("sub").display().to_string()
    );
    let out = cli(&["experiment"], &req);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut with: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let files = with.as_object_mut().unwrap().remove("files").unwrap();
    // The numbers are those of the same experiment without files.
    let without: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert_eq!(with, without);
    // The result names its destination (four rooms' G is the corner (1,1)), so the
    // terminal table has the column of runs whose L holds it: none for A and A+H.
    assert_eq!(without["destination"], serde_json::json!([1, 1]));
    let table = options_playground::api::summary_table(
        "experiment",
        &String::from_utf8(plain.stdout).unwrap(),
    )
    .unwrap();
    let head: Vec<&str> = table.lines().next().unwrap().split_whitespace().collect();
    assert_eq!(
        head[..10],
        ["set", "first", "20", "last", "20", "all", "reach", "10", "%", "capped"],
        "{table}"
    );
    assert_eq!(head[11], "dest.", "{table}");
    // (The last line is the intervals' footnote.)
    for line in table.lines().skip(1).filter(|l| !l.starts_with("[lower")) {
        assert!(line.contains(" 0/2"), "{table}");
    }
    let csv_path = dir.join("sub/walls-2.csv");
    let svg_path = dir.join("sub/walls-2.svg");
    assert_eq!(
        files,
        serde_json::json!([
            csv_path.display().to_string(),
            svg_path.display().to_string()
        ])
    );
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 25, "a header and one line per episode");
    assert!(lines[0].starts_with("episode,") && lines[0].contains("A+H"));
    // Episode 1's mean for A is the JSON's.
    let mean_a = without["sets"][0]["mean"][0].as_f64().unwrap();
    let first: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!((first[0], first[1]), (1.0, mean_a));
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("walls-2"));
    std::fs::remove_dir_all(&dir).unwrap();

    rejects(
        "experiment",
        &format!(r#"{{{base}, "name": "x"}}"#),
        "give out_dir too",
    );
    rejects(
        "experiment",
        &format!(r#"{{{base}, "out_dir": "/tmp", "name": "../up"}}"#),
        "is not a file name",
    );
    // A folder that cannot be made is refused before the experiment runs: a 10 000-run
    // request would otherwise take minutes.
    let blocker = std::env::temp_dir().join(format!("op-cli-file-{}", std::process::id()));
    std::fs::write(&blocker, "a file").unwrap();
    let started = std::time::Instant::now();
    rejects(
        "experiment",
        &format!(
            r#"{{"preset": "four-rooms-pond", "repetitions": 10000, "out_dir": {:?}}}"#,
            blocker.join("sub").display().to_string()
        ),
        "cannot create",
    );
    assert!(started.elapsed().as_secs() < 30);
    std::fs::remove_file(&blocker).unwrap();
}

#[test]
fn paper_writes_six_experiments_and_a_summary_that_agrees_with_its_json() {
    let dir = std::env::temp_dir().join(format!("op-cli-paper-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let req = serde_json::json!({"scale": "quick", "out_dir": dir.display().to_string(),
        "change": {"sets": ["A", "A+L"], "repetitions": 3, "agent": {"episodes": 12}}});
    let out = cli(&["paper"], &req.to_string());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Not a terminal: stderr stays empty (no progress, no table).
    assert!(out.stderr.is_empty());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let exps = v["experiments"].as_array().unwrap();
    // The reading documented in docs/agents.md: [0] = (1,1), [45] = (3,6), [47] = (3,8).
    let expect = [
        ("pond-0", [1, 1]),
        ("wall-0", [1, 1]),
        ("pond-45", [3, 6]),
        ("wall-45", [3, 6]),
        ("pond-47", [3, 8]),
        ("wall-47", [3, 8]),
    ];
    let ids: Vec<&str> = exps.iter().map(|e| e["id"].as_str().unwrap()).collect();
    let mut want: Vec<&str> = expect.iter().map(|e| e.0).collect();
    let mut got = ids.clone();
    want.sort_unstable();
    got.sort_unstable();
    assert_eq!(got, want);
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    // The experiments' table, then the claims judged on this run (one row per claim).
    let (experiments, claims) = summary
        .split_once("## The paper's claims on this run")
        .expect("the claims' section");
    let rows: Vec<&str> = experiments
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| experiment"))
        .collect();
    assert_eq!(rows.len(), 6 * 2, "{summary}");
    let claim_rows = claims
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| #"))
        .count();
    assert_eq!(claim_rows, 25, "{claims}");
    assert_eq!(v["claims"].as_array().map(Vec::len), Some(25));
    for e in exps {
        let id = e["id"].as_str().unwrap();
        let dest = expect.iter().find(|x| x.0 == id).unwrap().1;
        assert_eq!(e["destination"], serde_json::json!(dest), "{id}");
        assert_eq!(e["repetitions"], 3, "{id}");
        for f in e["files"].as_array().unwrap() {
            assert!(std::path::Path::new(f.as_str().unwrap()).is_file(), "{f}");
        }
        for s in e["sets"].as_array().unwrap() {
            let name = s["name"].as_str().unwrap();
            let runs = s["summary"]["subgoal_runs"].as_array().unwrap();
            // A holds no subgoals; A∪L's destination count is the JSON's own entry.
            let n = runs
                .iter()
                .find(|g| g[0] == dest[0] && g[1] == dest[1])
                .map_or(0, |g| g[2].as_u64().unwrap());
            assert!(name != "A" || runs.is_empty());
            let row = rows
                .iter()
                .find(|r| r.starts_with(&format!("| {id} | {name} |")))
                .unwrap_or_else(|| panic!("no row for {id} {name}"));
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            assert_eq!(cells[9], format!("{n}/3"), "{row}");
        }
    }
    // The terminal table carries the same rows: a header and one line per set.
    let table =
        options_playground::api::summary_table("paper", &String::from_utf8(out.stdout).unwrap())
            .unwrap();
    // (And the intervals' footnote.)
    assert_eq!(table.lines().count(), 1 + 6 * 2 + 1, "{table}");
    assert!(
        table
            .lines()
            .last()
            .unwrap()
            .starts_with("[lower, upper]: 95 %"),
        "{table}"
    );
    for e in exps {
        let id = e["id"].as_str().unwrap();
        for s in e["sets"].as_array().unwrap() {
            let name = s["name"].as_str().unwrap();
            let m = &s["summary"];
            let line = table
                .lines()
                .find(|l| l.split_whitespace().take(2).eq([id, name]))
                .unwrap_or_else(|| panic!("no line for {id} {name}:\n{table}"));
            // Each mean with its interval: `707.7 [623.6, 798.7]`.
            let words: Vec<&str> = line.split_whitespace().collect();
            let cell = |k: &str| {
                let i = &m["intervals"][k];
                format!(
                    "{:.1} [{:.1}, {:.1}]",
                    m[k].as_f64().unwrap(),
                    i["lower"].as_f64().unwrap(),
                    i["upper"].as_f64().unwrap()
                )
            };
            assert!(
                line.contains(&cell("first")) && line.contains(&cell("all")),
                "{line}"
            );
            assert_eq!(
                words[2],
                format!("{:.1}", m["first"].as_f64().unwrap()),
                "{line}"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 19, item 6: stdin was read whole before the size check (a 200 MB request
/// peaked at 207 MB; an endless stdin read until memory ran out). Now at most the limit
/// and one byte are read: an endless stream, written lazily in chunks, is refused with
/// the limit in the message, and the writer meets a closed pipe.
#[test]
fn an_endless_stdin_is_refused_at_the_request_limit() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_options-playground"))
        .args(["plan"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let chunk = vec![b' '; 1 << 16];
        let mut written: u64 = 0;
        // Endless, but bounded here so a regression cannot fill the disk or memory:
        // 4 × the limit.
        while written < 4 * options_playground::api::MAX_REQUEST_BYTES as u64 {
            match stdin.write_all(&chunk) {
                Ok(()) => written += chunk.len() as u64,
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return written,
                Err(e) => panic!("writing stdin: {e}"),
            }
        }
        written
    });
    let out = child.wait_with_output().unwrap();
    let written = writer.join().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty());
    let limit = options_playground::api::MAX_REQUEST_BYTES.to_string();
    assert!(
        err.contains(&format!("over the limit of {limit} bytes")),
        "{err}"
    );
    assert!(
        written < 4 * options_playground::api::MAX_REQUEST_BYTES as u64,
        "the command line read past the limit ({written} bytes)"
    );
    // A file over the limit too (sparse: no bytes written).
    let path = std::env::temp_dir().join(format!("op-big-{}.json", std::process::id()));
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(options_playground::api::MAX_REQUEST_BYTES as u64 + 10)
        .unwrap();
    let out = cli(&["plan", path.to_str().unwrap()], "");
    std::fs::remove_file(&path).unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("over the limit of {limit} bytes")),
        "{err}"
    );
}

/// Issue 27 §5: `maze_seed: -0` was refused while `seed: -0` was accepted (the docs say
/// −0 is 0), and a request starting with a byte order mark got "expected value at line
/// 1 column 1".
#[test]
fn minus_zero_is_zero_for_maze_seed_and_a_bom_is_named() {
    let maze = |seed: &str| {
        let out = cli(
            &["mdp"],
            &format!(r#"{{"preset": "maze", "size": [9, 9], "maze_seed": {seed}}}"#),
        );
        assert!(
            out.status.success(),
            "maze_seed {seed}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    assert_eq!(maze("-0"), maze("0"));
    assert_eq!(maze("-0.0"), maze("0"));
    rejects(
        "mdp",
        r#"{"preset": "maze", "size": [9, 9], "maze_seed": -1}"#,
        "maze_seed",
    );
    rejects(
        "plan",
        "\u{feff}{\"preset\": \"four-rooms-pond\"}",
        "starts with a byte order mark (U+FEFF",
    );
}

/// Issue 27 §4: `experiment` replaced `<name>.csv/.svg` that existed and wrote through a
/// planted symlink (the file it pointed to was overwritten); a read-only `out_dir` was
/// found only after the run. Now an existing file is refused before the work unless
/// `"overwrite": true`, a symlink is never written through (nor replaced), and a folder
/// that cannot be written is refused before the work.
#[test]
fn an_experiment_never_replaces_a_file_unasked_nor_writes_through_a_symlink() {
    let dir = std::env::temp_dir().join(format!("op-cli-clobber-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let req = |extra: &str| {
        format!(
            r#"{{"preset": "four-rooms-wall", "sets": ["A"], "repetitions": 2, "agent": {{"episodes": 5, "cap": 200}},
                 "out_dir": {:?}, "name": "x"{extra}}}"#,
            dir.display().to_string()
        )
    };
    let first = cli(&["experiment"], &req(""));
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let csv = std::fs::read(dir.join("x.csv")).unwrap();
    // Again: refused, naming the file and the way to allow it, the file as it was.
    std::fs::write(dir.join("x.csv"), "mine").unwrap();
    rejects("experiment", &req(""), "x.csv exists");
    rejects("experiment", &req(""), "\"overwrite\": true");
    assert_eq!(std::fs::read(dir.join("x.csv")).unwrap(), b"mine");
    let again = cli(&["experiment"], &req(r#", "overwrite": true"#));
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(std::fs::read(dir.join("x.csv")).unwrap(), csv);
    assert_eq!(again.stdout, first.stdout);
    // A planted symlink: refused with or without overwrite; its target untouched.
    #[cfg(unix)]
    {
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, "precious").unwrap();
        std::fs::remove_file(dir.join("x.svg")).unwrap();
        std::os::unix::fs::symlink(&victim, dir.join("x.svg")).unwrap();
        for extra in ["", r#", "overwrite": true"#] {
            rejects("experiment", &req(extra), "x.svg is a symbolic link");
            assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        }
        assert!(std::fs::symlink_metadata(dir.join("x.svg"))
            .unwrap()
            .file_type()
            .is_symlink());
    }
    std::fs::remove_dir_all(&dir).unwrap();
    // A folder no file can be written to (as root too): refused before 10 000 runs.
    let started = std::time::Instant::now();
    rejects(
        "experiment",
        r#"{"preset": "four-rooms-pond", "repetitions": 10000, "out_dir": "/proc"}"#,
        "cannot write in /proc",
    );
    assert!(started.elapsed().as_secs() < 30);
}
