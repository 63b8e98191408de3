//! Planted structure reported by `discover` (with `quality`) and `learn-options` on the
//! waypoint expert's demonstrations (issue 33): each report recomputed here from the
//! result's own demonstrations and subgoals by brute force — the switch points from the
//! states the demonstrations visit, the largest matching by enumeration, the recovery by
//! breadth-first search over the grid.

use options_playground::api;
use options_playground::grid::Preset;
use serde_json::{json, Value};

fn run(stage: &str, req: &Value) -> Value {
    serde_json::from_str(&api::run(stage, &req.to_string()).unwrap()).unwrap()
}

fn err(stage: &str, req: &Value) -> String {
    api::run(stage, &req.to_string()).unwrap_err().to_string()
}

fn cell(v: &Value) -> [u64; 2] {
    [v[0].as_u64().unwrap(), v[1].as_u64().unwrap()]
}

/// The largest one-to-one matching of `found` to `planted` within `t`, by enumeration.
fn best(found: &[usize], planted: &[usize], t: usize, used: &mut Vec<bool>) -> usize {
    let Some((&p, rest)) = planted.split_first() else {
        return 0;
    };
    let mut m = best(found, rest, t, used);
    for j in 0..found.len() {
        if !used[j] && found[j].abs_diff(p) <= t {
            used[j] = true;
            m = m.max(1 + best(found, rest, t, used));
            used[j] = false;
        }
    }
    m
}

/// Per demonstration, its cells (final one included).
fn cells_of(result: &Value) -> Vec<Vec<[u64; 2]>> {
    (result["demonstrations"].as_array().unwrap().iter())
        .map(|d| d["cells"].as_array().unwrap().iter().map(cell).collect())
        .collect()
}

/// The switch points of a demonstration through `waypoints` in order: the index of the
/// first visit of each waypoint after the previous one's, strictly inside.
fn switches(cells: &[[u64; 2]], waypoints: &[[u64; 2]]) -> Vec<usize> {
    let (mut out, mut leg) = (Vec::new(), 0);
    for (i, c) in cells.iter().enumerate() {
        while leg < waypoints.len() && *c == waypoints[leg] {
            if i > 0 && i + 1 < cells.len() {
                out.push(i);
            }
            leg += 1;
        }
    }
    out
}

/// Summed (matched, found, planted) over demonstrations with `found` boundaries each.
fn counts(
    cells: &[Vec<[u64; 2]>],
    found: &[Vec<usize>],
    waypoints: &[[u64; 2]],
    t: usize,
) -> (u64, u64, u64) {
    let (mut m, mut f, mut p) = (0, 0, 0);
    for (d, fd) in cells.iter().zip(found) {
        let fd: Vec<usize> = fd
            .iter()
            .copied()
            .filter(|&i| i > 0 && i + 1 < d.len())
            .collect();
        let sw = switches(d, waypoints);
        m += best(&fd, &sw, t, &mut vec![false; fd.len()]) as u64;
        f += fd.len() as u64;
        p += sw.len() as u64;
    }
    (m, f, p)
}

/// Moves between two open cells of the wall world by breadth-first search.
fn moves(a: [u64; 2], b: [u64; 2]) -> u64 {
    let map = four_rooms_map();
    let open = |r: i64, c: i64| map[r as usize].as_bytes()[c as usize] != b'#';
    let mut dist = vec![vec![u64::MAX; 13]; 13];
    dist[a[0] as usize][a[1] as usize] = 0;
    let mut q = std::collections::VecDeque::from([a]);
    while let Some([r, c]) = q.pop_front() {
        for (dr, dc) in [(-1, 0), (1, 0), (0, 1), (0, -1)] {
            let (nr, nc) = (r as i64 + dr, c as i64 + dc);
            if open(nr, nc) && dist[nr as usize][nc as usize] == u64::MAX {
                dist[nr as usize][nc as usize] = dist[r as usize][c as usize] + 1;
                q.push_back([nr as u64, nc as u64]);
            }
        }
    }
    dist[b[0] as usize][b[1] as usize]
}

fn four_rooms_map() -> Vec<String> {
    let g = Preset::FourRoomsWall.grid(None, 0).unwrap();
    g.to_ascii().lines().map(str::to_string).collect()
}

fn check(report: &Value, cells: &[Vec<[u64; 2]>], found: &[Vec<usize>], subgoals: &[[u64; 2]]) {
    let waypoints: Vec<[u64; 2]> = report["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(cell)
        .collect();
    let t = report["boundary_tolerance"].as_u64().unwrap() as usize;
    let r = report["recovery_radius"].as_u64().unwrap();
    let (m, f, p) = counts(cells, found, &waypoints, t);
    let b = &report["boundaries"];
    assert_eq!(
        (
            b["matched"].as_u64(),
            b["found"].as_u64(),
            b["planted"].as_u64()
        ),
        (Some(m), Some(f), Some(p)),
        "{report}"
    );
    assert!(p > 0, "the waypoints were passed");
    let (pr, rc) = (
        if f == 0 { 1.0 } else { m as f64 / f as f64 },
        m as f64 / p as f64,
    );
    assert_eq!(b["precision"].as_f64(), Some(pr));
    assert_eq!(b["recall"].as_f64(), Some(rc));
    let recovered = waypoints
        .iter()
        .filter(|w| subgoals.iter().any(|&g| moves(**w, g) <= r))
        .count();
    assert_eq!(report["recovered"].as_u64(), Some(recovered as u64));
    assert_eq!(report["planted"].as_u64(), Some(waypoints.len() as u64));
}

fn request(extra: Value) -> Value {
    let mut r = json!({
        "preset": "four-rooms-wall", "destination": [1, 1], "seed": 7,
        "demos": {"count": 12, "waypoints": [[6, 2], [3, 6]]},
    });
    for (k, v) in extra.as_object().unwrap() {
        r[k] = v.clone();
    }
    r
}

#[test]
fn visit_frequency_boundaries_are_its_subgoal_visits() {
    for tol in [0, 2, 5] {
        let res = run(
            "discover",
            &request(
                json!({"method": "visits", "quality": true, "boundary_tolerance": tol, "recovery_radius": 2}),
            ),
        );
        let cells = cells_of(&res);
        let subgoals: Vec<[u64; 2]> = res["subgoals"]
            .as_array()
            .unwrap()
            .iter()
            .map(cell)
            .collect();
        let found: Vec<Vec<usize>> = (cells.iter())
            .map(|d| (1..d.len()).filter(|&i| subgoals.contains(&d[i])).collect())
            .collect();
        assert_eq!(res["planted"]["boundary_tolerance"], tol);
        check(&res["planted"], &cells, &found, &subgoals);
    }
}

#[test]
fn l_boundaries_are_its_segment_ends() {
    let res = run("learn-options", &request(json!({"recovery_radius": 0})));
    let cells = cells_of(&res);
    let found: Vec<Vec<usize>> = (res["segments"].as_array().unwrap().iter())
        .map(|d| {
            d.as_array()
                .unwrap()
                .iter()
                .map(|g| g["end"].as_u64().unwrap() as usize)
                .collect()
        })
        .collect();
    let chosen: Vec<[u64; 2]> = res["chosen"].as_array().unwrap().iter().map(cell).collect();
    check(&res["planted"], &cells, &found, &chosen);
    // L passes through the hallways the expert was sent through: it finds both.
    assert_eq!(res["planted"]["recovered"], 2, "{}", res["planted"]);
}

#[test]
fn no_report_without_waypoints_or_quality() {
    let plain = json!({"preset": "four-rooms-wall", "destination": [1, 1], "seed": 7, "method": "visits", "quality": true});
    assert!(run("discover", &plain).get("planted").is_none());
    let unasked = run("discover", &request(json!({"method": "visits"})));
    assert!(unasked.get("planted").is_none());
    let plain = json!({"preset": "four-rooms-wall", "destination": [1, 1], "seed": 7});
    assert!(run("learn-options", &plain).get("planted").is_none());
}

#[test]
fn bad_tolerance_or_radius_names_the_key() {
    let e = err(
        "discover",
        &request(json!({"method": "visits", "quality": true, "boundary_tolerance": -1})),
    );
    assert!(e.contains("boundary_tolerance"), "{e}");
    let e = err("learn-options", &request(json!({"recovery_radius": 5000})));
    assert!(e.contains("recovery_radius"), "{e}");
}
